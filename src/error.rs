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
//! - [`BoundaryError`]: a boundary that does not fit its particles, or a
//!   particle that left the domain during a run (wrapped by
//!   [`ConfigError::Boundary`] before a run and [`StepError::Boundary`] during one).
//!
//! [`Error`] joins them for callers that do not care which domain failed.
//! Values are reported as `f64` whatever the scalar type, so the error types are
//! not generic. An error that crosses from one domain to another is wrapped
//! as its own variant, never turned into a string.
//!
//! This module is a leaf but for [`Error`]'s wrapping of the decomposition's
//! [`DecompError`](crate::decomp::DecompError): it imports nothing else from the rest of the crate, so
//! the layers above it (gas, Riemann solvers, particles, boundaries, schemes,
//! the integrator) read bottom-up.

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
    /// A particle's stable id.
    Id,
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
            Quantity::Id => "id",
        })
    }
}

/// One side of a Riemann problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The left state (particle i of a pair).
    Left,
    /// The right state (particle j of a pair).
    Right,
}

impl std::fmt::Display for Side {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Side::Left => "left",
            Side::Right => "right",
        })
    }
}

/// Why a Riemann problem has no (computed) solution.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RiemannError {
    /// A density or pressure is not positive and finite, or a velocity is not finite.
    #[error("invalid {side} state: {quantity} = {value}")]
    InvalidState {
        /// Which side.
        side: Side,
        /// Which quantity.
        quantity: Quantity,
        /// Its value.
        value: f64,
    },
    /// The states separate so fast that vacuum forms between them: the pressure
    /// positivity condition $u\_R - u\_L \< 2 (c\_L + c\_R) / (\gamma - 1)$ (Toro,
    /// eq. 4.40) fails.
    #[error(
        "vacuum: u_R - u_L = {velocity_jump} reaches the critical jump 2(c_L + c_R)/(gamma - 1) = {critical_jump} (by {excess})",
        excess = velocity_jump - critical_jump
    )]
    Vacuum {
        /// $u\_R - u\_L$.
        velocity_jump: f64,
        /// $2 (c\_L + c\_R) / (\gamma - 1)$.
        critical_jump: f64,
    },
    /// The solution is not representable in the scalar type (the contact
    /// velocity overflows for states with velocities of order $10^{150}$).
    #[error("the solution overflows (p* = {p_star})")]
    Overflow {
        /// The star pressure reached.
        p_star: f64,
    },
    /// Newton's iteration did not reach the tolerance.
    #[error("no convergence after {iterations} iterations (last relative change {last_change})")]
    NoConvergence {
        /// Iterations done.
        iterations: u32,
        /// The last relative change of $p^\*$.
        last_change: f64,
    },
}

/// Two particles at the same position, as the neighbour search finds them:
/// the axis between them is undefined.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("particles {i} and {j} coincide")]
pub struct Coincident {
    /// First particle.
    pub i: usize,
    /// Second particle.
    pub j: usize,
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
    /// A part of a scheme that does not work in this dimension (a 1D-only
    /// limiter in 2D, say).
    #[error("{what} is not available in {dim}D")]
    Unsupported {
        /// The part, by name.
        what: &'static str,
        /// The dimension asked for.
        dim: usize,
    },
    /// Two parts of a configuration that do not work together.
    #[error("{what}: {reason}")]
    Incompatible {
        /// What was asked for.
        what: &'static str,
        /// Why it cannot be had.
        reason: &'static str,
    },
    /// A boundary does not fit the particles it bounds.
    #[error("boundary: {0}")]
    Boundary(#[from] BoundaryError),
    /// Preparing the initial state (the first neighbour search and density
    /// sum) failed for a reason that is not a configuration error of its own.
    #[error("preparing the initial state: {0}")]
    InitialState(Box<StepError>),
}

/// Writing output failed: which file, and the I/O error's kind and message.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("writing {path}: {message}")]
pub struct OutputError {
    /// The file (or directory) written.
    pub path: String,
    /// The I/O error's kind.
    pub kind: std::io::ErrorKind,
    /// The I/O error's message.
    pub message: String,
}

impl OutputError {
    /// The error of writing `path`.
    pub fn io(path: impl AsRef<std::path::Path>, e: &std::io::Error) -> Self {
        Self { path: path.as_ref().display().to_string(), kind: e.kind(), message: e.to_string() }
    }
}

/// The side of an axis a boundary face closes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Face {
    /// The face at the axis's lower end.
    Lower,
    /// The face at the axis's upper end.
    Upper,
}

impl std::fmt::Display for Face {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Face::Lower => "lower",
            Face::Upper => "upper",
        })
    }
}

/// A boundary that does not fit its particles, or a particle that left the
/// domain a boundary keeps. Each variant names the boundary (`"periodic"`,
/// `"wall"`, `"dummy"`), the axis (0 is $x$) and the numbers.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BoundaryError {
    /// An interval of a boundary is not finite, or its ends are not in order.
    #[error("{boundary} boundary on axis {axis}: [{lo}, {hi}] is not a finite interval with lo < hi")]
    InvalidInterval {
        /// The boundary's name.
        boundary: &'static str,
        /// The axis.
        axis: usize,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// A wall's position or velocity is not finite.
    #[error("{boundary} wall on axis {axis} ({face}): position {position}, velocity {velocity} must be finite")]
    InvalidWall {
        /// The boundary's name.
        boundary: &'static str,
        /// The axis.
        axis: usize,
        /// Which end.
        face: Face,
        /// Position at $t = 0$.
        position: f64,
        /// Velocity.
        velocity: f64,
    },
    /// A boundary was given no face to act on.
    #[error("{boundary} boundary on axis {axis}: no wall given")]
    NoWall {
        /// The boundary's name.
        boundary: &'static str,
        /// The axis.
        axis: usize,
    },
    /// The axis does not exist in this dimension, or is already bounded.
    #[error("axis {axis} cannot take a {boundary} boundary in {dim}D ({reason})")]
    InvalidAxis {
        /// The boundary's name.
        boundary: &'static str,
        /// The axis asked for.
        axis: usize,
        /// The dimension.
        dim: usize,
        /// Why: `"no such axis"` or `"axis already bounded"`.
        reason: &'static str,
    },
    /// A fluid particle lies outside the domain the boundary keeps (before a run).
    #[error("{boundary} boundary: particle {particle} at {position} on axis {axis} is outside [{lo}, {hi}]")]
    Outside {
        /// The boundary's name.
        boundary: &'static str,
        /// The particle.
        particle: usize,
        /// The axis.
        axis: usize,
        /// Its coordinate on that axis.
        position: f64,
        /// The domain's lower end on that axis.
        lo: f64,
        /// The domain's upper end on that axis.
        hi: f64,
    },
    /// A fluid particle crossed a wall during a run.
    #[error("{boundary} boundary: particle {particle} at {position} on axis {axis} crossed the {face} wall at {wall}")]
    Crossed {
        /// The boundary's name.
        boundary: &'static str,
        /// The particle.
        particle: usize,
        /// The axis.
        axis: usize,
        /// Which wall.
        face: Face,
        /// Its coordinate on that axis.
        position: f64,
        /// The wall's position at that time.
        wall: f64,
    },
    /// A periodic interval is too short for the kernel: a particle would
    /// meet its own image.
    #[error("periodic boundary on axis {axis}: period {period} is not longer than twice the kernel's reach {reach}")]
    PeriodTooShort {
        /// The axis.
        axis: usize,
        /// The period.
        period: f64,
        /// The largest kernel support radius.
        reach: f64,
    },
    /// Fewer dummy rows were asked for than the kernel's support needs.
    #[error("dummy boundary on axis {axis} ({face}): {rows} rows do not fill the kernel support ({needed} needed)")]
    TooFewRows {
        /// The axis.
        axis: usize,
        /// Which end.
        face: Face,
        /// Rows asked for.
        rows: usize,
        /// Rows needed.
        needed: usize,
    },
    /// Another rank of a distributed run failed; its own error is reported there.
    #[error("rank {rank} failed")]
    RankFailed {
        /// The (lowest) failed rank.
        rank: usize,
    },
    /// The halo exchange of a distributed run failed.
    #[error("halo exchange: {0}")]
    Communication(CommError),
    /// A domain of a distributed run is narrower than the halo's reach, so
    /// a halo would pass through it into the domain beyond: the same on
    /// every rank (every rank knows every domain and the reach). Fewer
    /// ranks, or more particles per rank, make the domains wider.
    #[error(
        "rank {rank}'s domain is {width} wide along axis {axis}, less than the halo's reach {reach}: use fewer ranks"
    )]
    HaloBeyondNeighbour {
        /// The rank whose domain is too narrow.
        rank: usize,
        /// The axis along which it is.
        axis: usize,
        /// Its width along that axis (within the particles' extent).
        width: f64,
        /// The halo's reach: the kernel support times the largest smoothing length.
        reach: f64,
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
    /// A boundary could not be updated (a particle crossed a wall, or left
    /// the domain).
    #[error("at t = {time}: {source}")]
    Boundary {
        /// What went wrong.
        source: BoundaryError,
        /// The time of the failed update.
        time: f64,
    },
    /// An observer failed (an output file could not be written).
    #[error("at t = {time}: {source}")]
    Output {
        /// What failed.
        source: OutputError,
        /// The time of the step observed.
        time: f64,
    },
    /// A stage that the run's configuration does not provide.
    #[error("{what} is not available (t = {time})")]
    Unsupported {
        /// What was asked for.
        what: &'static str,
        /// Time of the evaluation.
        time: f64,
    },
    /// The run was asked to end at a time that is not finite, or before
    /// the time it has reached.
    #[error("cannot run to t = {t_end} from t = {time}")]
    InvalidEndTime {
        /// The end time asked for.
        t_end: f64,
        /// The time the integrator is at.
        time: f64,
    },
    /// Communication between the ranks of a distributed run failed.
    #[error("at t = {time}: {source}")]
    Communication {
        /// What failed.
        source: CommError,
        /// The time of the failed step.
        time: f64,
    },
    /// In a distributed run, a particle moved in one step from its rank's
    /// domain into one beyond the halo's reach of it (more than one domain
    /// away): a step far longer than the CFL bound allows, as a fixed time
    /// step can be. The particle's neighbourhood on its new rank was never
    /// exchanged, so the run stops.
    #[error("at t = {time}: particle {id} jumped from rank {from}'s domain to rank {to}'s, beyond the halo")]
    Jumped {
        /// The particle's id.
        id: u64,
        /// The rank it left.
        from: usize,
        /// The rank whose domain it reached.
        to: usize,
        /// The end time of the step.
        time: f64,
    },
    /// The rebalancing of a distributed run could not decompose the particles.
    #[error("at t = {time}: rebalancing: {source}")]
    Decomposition {
        /// What failed.
        source: crate::decomp::DecompError,
        /// The time of the rebalancing.
        time: f64,
    },
    /// Another rank of a distributed run failed this step; its own error is
    /// reported there. Every rank stops with an error, none waits.
    #[error("at t = {time}: rank {rank} failed")]
    RankFailed {
        /// The (lowest) failed rank.
        rank: usize,
        /// The time of the failed step.
        time: f64,
    },
}

/// A failure of the communication between ranks ([`crate::comm`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum CommError {
    /// A collective operation was called with one buffer per rank, but not
    /// as many buffers as ranks.
    #[error("{found} buffers for {ranks} ranks")]
    BufferCount {
        /// Buffers given.
        found: usize,
        /// Ranks of the communicator.
        ranks: usize,
    },
    /// A message could not be decoded (its length does not fit its records).
    #[error("message from rank {rank} of {bytes} bytes does not hold whole records of {record} bytes")]
    Malformed {
        /// The sending rank.
        rank: usize,
        /// The message length.
        bytes: usize,
        /// The record length expected.
        record: usize,
    },
    /// Another rank of the group is gone (a thread of a [`ThreadGroup`](crate::comm::ThreadGroup) ended or panicked).
    #[error("rank {rank} is gone")]
    Disconnected {
        /// The missing rank.
        rank: usize,
    },
    /// The process runs under a launcher with another world size than asked for.
    #[error("expected {expected} ranks, the world has {found}")]
    WorldSize {
        /// Ranks asked for.
        expected: usize,
        /// Ranks of the world.
        found: usize,
    },
    /// The communication backend reported an error.
    #[error("communication backend: {0}")]
    Backend(String),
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
    /// A boundary does not fit (outside a configuration or a step).
    #[error(transparent)]
    Boundary(#[from] BoundaryError),
    /// Output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Communication between ranks failed.
    #[error(transparent)]
    Comm(#[from] CommError),
    /// The particles could not be shared among the ranks.
    #[error(transparent)]
    Decomposition(#[from] crate::decomp::DecompError),
}
