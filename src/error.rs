//! Errors, as data.
//!
//! Each domain has its own enum, and every variant carries what a user needs to
//! act on it (which particle, which quantity, which value, at what time):
//!
//! - [`RiemannError`]: a Riemann problem that has
//!   no solution or could not be solved;
//! - [`ConfigError`]: a particle system, scene or parameter set that is invalid
//!   before anything runs;
//! - [`StepError`]: a time step that failed (a density or pressure became
//!   non-physical, a pair of particles coincided, a Riemann problem failed).
//!
//! [`Error`] joins the three for callers that do not care which domain failed.
//! Values are reported as `f64` whatever the scalar type, so the error types are
//! not generic.

use crate::riemann::RiemannError;

/// A physical quantity or particle field, as named in errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Particle position.
    Position,
    /// Velocity.
    Velocity,
    /// Particle mass.
    Mass,
    /// Mass density.
    Density,
    /// Pressure.
    Pressure,
    /// Specific internal energy.
    InternalEnergy,
    /// Smoothing length.
    SmoothingLength,
    /// Ratio of specific heats.
    Gamma,
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Mass => "mass",
            Quantity::Density => "density",
            Quantity::Pressure => "pressure",
            Quantity::InternalEnergy => "specific internal energy",
            Quantity::SmoothingLength => "smoothing length",
            Quantity::Gamma => "gamma",
        })
    }
}

/// A configuration that is invalid before anything runs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A particle field holds a value outside its valid range.
    #[error("particle {index}: {quantity} = {value} is invalid ({requirement})")]
    InvalidParticle {
        /// Index of the particle.
        index: usize,
        /// The offending field.
        quantity: Quantity,
        /// Its value.
        value: f64,
        /// What the value must satisfy.
        requirement: &'static str,
    },
    /// Two particle fields have different lengths.
    #[error("{quantity} has {found} entries, expected {expected}")]
    LengthMismatch {
        /// The field whose length is wrong.
        quantity: Quantity,
        /// The number of particles (the length of the position array).
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// The system has no particles.
    #[error("the particle system is empty")]
    Empty,
    /// Two particles sit at the same position, so the axis between them is undefined.
    #[error("particles {i} and {j} coincide")]
    CoincidentParticles {
        /// First particle.
        i: usize,
        /// Second particle.
        j: usize,
    },
    /// A scalar parameter is outside its valid range.
    #[error("parameter {name} = {value} is invalid ({requirement})")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A boundary does not fit the particles it bounds.
    #[error("invalid boundary: {reason}")]
    InvalidBoundary {
        /// What is wrong, with the numbers.
        reason: String,
    },
}

/// A time step that could not be completed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// A density, pressure or internal energy became non-positive or non-finite,
    /// or another field became non-finite.
    #[error("at t = {time}: particle {particle} has {quantity} = {value}")]
    NonPhysical {
        /// Index of the particle.
        particle: usize,
        /// The offending quantity.
        quantity: Quantity,
        /// Its value after the failed stage.
        value: f64,
        /// The time at the start of the failed step.
        time: f64,
    },
    /// The Riemann problem between two particles failed.
    #[error("at t = {time}: Riemann problem between particles {i} and {j}: {source}")]
    Riemann {
        /// Left particle of the pair.
        i: usize,
        /// Right particle of the pair.
        j: usize,
        /// The time at the start of the failed step.
        time: f64,
        /// What the solver reported.
        source: RiemannError,
    },
    /// Two particles came to the same position.
    #[error("at t = {time}: particles {i} and {j} coincide")]
    CoincidentParticles {
        /// First particle.
        i: usize,
        /// Second particle.
        j: usize,
        /// The time at the start of the failed step.
        time: f64,
    },
    /// The time step is not a positive finite number.
    #[error("at t = {time}: time step {dt} is not positive and finite")]
    InvalidTimeStep {
        /// The rejected step.
        dt: f64,
        /// The time at which it was requested.
        time: f64,
    },
    /// A run reached its step limit before its end time
    /// ([`Integrator::with_step_limit`](crate::integrator::Integrator::with_step_limit)):
    /// usually a time step that has collapsed.
    #[error("at t = {time}: step limit of {steps} steps reached before t_end = {t_end}")]
    StepLimit {
        /// The limit.
        steps: u64,
        /// The time reached.
        time: f64,
        /// The end time asked for.
        t_end: f64,
    },
    /// A boundary could not be updated.
    #[error("at t = {time}: boundary update failed: {reason}")]
    Boundary {
        /// What went wrong.
        reason: String,
        /// The time of the failed update.
        time: f64,
    },
}

/// Any error of the crate.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A Riemann problem failed.
    #[error(transparent)]
    Riemann(#[from] RiemannError),
    /// A configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A time step failed.
    #[error(transparent)]
    Step(#[from] StepError),
}
