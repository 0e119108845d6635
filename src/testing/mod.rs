//! Property-based testing of Riemann solvers, your own included (cargo
//! feature `proptest`).
//!
//! Two halves:
//!
//! - **Strategies** ([proptest](https://docs.rs/proptest) generators) of
//!   Riemann problems: [`problem`] (any valid pair of states),
//!   [`non_vacuum_problem`] (the star region exists), [`vacuum_problem`] (it
//!   does not), [`near_equal_problem`] (neighbouring particles, the common
//!   case in contact SPH), and [`invalid_problem`] (one field of one side is
//!   NaN, infinite, zero or negative).
//! - **Checks** that any [`RiemannSolver<f64>`](crate::riemann::RiemannSolver) can be run through, each
//!   returning `Ok(())` or a [`CheckFailure`] that says what differed, by how
//!   much, on which problem. They come in two groups:
//!   - invariances every sensible solver has, approximate ones (HLLC, PVRS,
//!     two-rarefaction, ...) included, because they follow from the symmetries
//!     of the Euler equations and not from the exact solution:
//!     [`check_mirror_symmetry`], [`check_galilean_invariance`],
//!     [`check_scale_invariance`], [`check_equal_states`],
//!     [`check_monotonicity`], [`check_entry_points_agree`] and
//!     [`check_rejects_invalid_state`];
//!   - checks only an exact solver passes, in the submodule [`exact`]: the
//!     star state satisfies the Rankine-Hugoniot conditions across each shock
//!     and the isentrope and Riemann invariant across each rarefaction, and
//!     vacuum is reported as [`RiemannError::Vacuum`](crate::riemann::RiemannError::Vacuum).
//!
//! # Tolerances
//! Every check that compares numbers takes an explicit relative tolerance
//! `rel_tol`. Pressures and densities are compared relative to the larger of
//! the two values, $|a - b| \le \text{rel\\\_tol} \max(|a|, |b|)$. Velocities
//! have no scale of their own ($u^\*$ may be zero), so they are compared
//! relative to the problem's velocity scale
//! $V = |u\_L| + |u\_R| + c\_L + c\_R$ ([`Problem::velocity_scale`]). Allow for
//! the solver's own accuracy: the crate's tests run the exact solver (relative
//! tolerance $10^{-10}$ on $p^\*$) with `rel_tol` $= 10^{-8}$, and the
//! closed-form two-rarefaction solver below passes with $10^{-9}$.
//!
//! [`CheckFailure`] implements [`std::error::Error`], so inside `proptest!`
//! a failed check is a failed case with `?`.
//!
//! # Example
//! A two-rarefaction solver (Toro, eq. 4.46) is exact only when both waves are
//! rarefactions. It has all the invariances, but not the exact wave relations
//! across a shock:
//!
//! ```
//! use contact_sph::riemann::{Contact, ExactRiemannSolver, RiemannError, RiemannSolver};
//! use contact_sph::testing::{self, Problem};
//! use contact_sph::{IdealGas, Primitive};
//! use proptest::prelude::*;
//!
//! /// Toro's two-rarefaction approximation.
//! struct TwoRarefaction;
//!
//! #[derive(Clone, Copy)]
//! struct Side {
//!     c: f64,
//!     p: f64,
//! }
//!
//! impl RiemannSolver for TwoRarefaction {
//!     type Side = Side;
//!
//!     fn prepare(&self, gas: &IdealGas, rho: f64, p: f64) -> Side {
//!         Side { c: gas.sound_speed(rho, p), p }
//!     }
//!
//!     fn contact(&self, gas: &IdealGas, l: &Side, u_l: f64, r: &Side, u_r: f64) -> Result<Contact, RiemannError> {
//!         let g = gas.gamma();
//!         let z = (g - 1.0) / (2.0 * g);
//!         let (du, critical) = (u_r - u_l, 2.0 * (l.c + r.c) / (g - 1.0));
//!         if du >= critical {
//!             return Err(RiemannError::Vacuum { velocity_jump: du, critical_jump: critical });
//!         }
//!         let num = l.c + r.c - 0.5 * (g - 1.0) * du;
//!         let p = (num / (l.c / l.p.powf(z) + r.c / r.p.powf(z))).powf(1.0 / z);
//!         // Eq. 4.9 with both sides on the isentrope.
//!         let f = |s: &Side| 2.0 * s.c / (g - 1.0) * ((p / s.p).powf(z) - 1.0);
//!         Ok(Contact { p, u: 0.5 * (u_l + u_r) + 0.5 * (f(r) - f(l)) })
//!     }
//! }
//!
//! proptest! {
//!     #![proptest_config(ProptestConfig::with_cases(200))]
//!     // In a test file this function carries #[test].
//!     fn two_rarefaction_has_the_invariances(
//!         problem in testing::non_vacuum_problem(),
//!         shift in -10.0..10.0f64,
//!         factor in 1e-3..1e3f64,
//!         delta in 0.01..1.0f64,
//!     ) {
//!         let tol = 1e-9;
//!         testing::check_mirror_symmetry(&TwoRarefaction, &problem, tol)?;
//!         testing::check_galilean_invariance(&TwoRarefaction, &problem, shift * problem.velocity_scale(), tol)?;
//!         testing::check_scale_invariance(&TwoRarefaction, &problem, factor, tol)?;
//!         testing::check_equal_states(&TwoRarefaction, &problem, tol)?;
//!         testing::check_monotonicity(&TwoRarefaction, &problem, delta * problem.velocity_scale())?;
//!         testing::check_entry_points_agree(&TwoRarefaction, &problem, tol)?;
//!     }
//! }
//! # two_rarefaction_has_the_invariances();
//!
//! // Toro's test 1: a rarefaction to the left, a shock to the right.
//! let sod = Problem::new(1.4, Primitive::new(1.0, 0.0, 1.0), Primitive::new(0.125, 0.0, 0.1));
//! assert!(testing::exact::check_wave_relations(&ExactRiemannSolver::new(), &sod, 1e-8).is_ok());
//! assert!(testing::exact::check_wave_relations(&TwoRarefaction, &sod, 1e-8).is_err());
//! ```

mod checks;
pub mod exact;
mod runs;
mod strategies;

pub use checks::{
    check_entry_points_agree, check_equal_states, check_galilean_invariance, check_mirror_symmetry, check_monotonicity,
    check_rejects_invalid_state, check_scale_invariance,
};
pub use runs::{Outcome, invalid_field, panic_text, run_checked, run_checked_with};
pub use strategies::{
    density, gamma, invalid_problem, invalid_value, invalid_velocity, near_equal_problem, non_vacuum_problem, pressure,
    problem, vacuum_problem,
};

use crate::error::{ConfigError, Quantity};
use crate::gas::{IdealGas, Primitive};
use crate::riemann::Side;

/// Relative margin by which [`non_vacuum_problem`] stays below the vacuum
/// threshold: $u\_R - u\_L \le (1 - 0.05) \cdot 2 (c\_L + c\_R)/(\gamma - 1)$.
///
/// Closer to the threshold $p^\*$ falls as $(1 - \Delta u / \Delta u\_{crit})^{2\gamma/(\gamma-1)}$
/// and loses relative accuracy to the cancellation in the two-rarefaction
/// numerator; 5 % keeps $p^\*/p\_K$ above $10^{-30}$ for $\gamma \ge 1.1$.
pub const NON_VACUUM_MARGIN: f64 = 0.05;

/// Relative margin by which [`vacuum_problem`] exceeds the vacuum threshold:
/// $u\_R - u\_L \ge (1 + 10^{-6}) \cdot 2 (c\_L + c\_R)/(\gamma - 1)$, far above
/// the round-off of building the velocities from their mean and jump.
pub const VACUUM_MARGIN: f64 = 1e-6;

/// Largest $|u|/c$ of the states of [`problem`], and largest compression
/// $-(u\_R - u\_L)/(c\_L + c\_R)$ of [`non_vacuum_problem`] over two.
pub(super) const MACH: f64 = 3.0;

/// A Riemann problem of an ideal gas: the left and right states and $\gamma$.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Problem {
    /// The ratio of specific heats, $\gamma > 1$.
    pub gamma: f64,
    /// The left state.
    pub left: Primitive<f64>,
    /// The right state.
    pub right: Primitive<f64>,
}

impl std::fmt::Display for Problem {
    /// Shortest round-trip digits, so that a failure can be pasted back in.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (l, r) = (&self.left, &self.right);
        write!(
            f,
            "gamma = {:?}, left (rho, u, p) = ({:?}, {:?}, {:?}), right = ({:?}, {:?}, {:?})",
            self.gamma, l.rho, l.u, l.p, r.rho, r.u, r.p
        )
    }
}

impl Problem {
    /// The problem with states `left`, `right` and ratio of specific heats `gamma`.
    pub fn new(gamma: f64, left: Primitive<f64>, right: Primitive<f64>) -> Self {
        Self { gamma, left, right }
    }

    /// The problem with the given densities and pressures and the velocity
    /// jump $u\_R - u\_L$ = `du`, split in proportion to the sound speeds:
    /// $u\_L = -\Delta u\\, c\_L/(c\_L + c\_R)$, $u\_R = \Delta u\\, c\_R/(c\_L + c\_R)$, so
    /// that both sides move at the same Mach number $|\Delta u|/(c\_L + c\_R)$ in
    /// the frame of the tube's ends (the Riemann problem is the same in any
    /// Galilean frame; this one treats both ends alike).
    pub fn with_jump(gamma: f64, (rho_l, p_l): (f64, f64), (rho_r, p_r): (f64, f64), du: f64) -> Self {
        let (cl, cr) = ((gamma * p_l / rho_l).sqrt(), (gamma * p_r / rho_r).sqrt());
        let s = du / (cl + cr);
        Self::new(gamma, Primitive::new(rho_l, -s * cl, p_l), Primitive::new(rho_r, s * cr, p_r))
    }

    /// The problem as a shock tube on $\[0, 1\]$ split at 0.5, `n` particles
    /// of equal spacing (so masses differ by the density ratio), ending at
    /// `t_end`.
    pub fn shock_tube(&self, n: usize, t_end: f64) -> crate::scene::ShockTube {
        crate::scene::ShockTube::new("random", self.left, self.right, self.gamma, (0.0, 1.0), 0.5, t_end)
            .with_layout(crate::scene::Layout::Uniform { n })
    }

    /// The particles of [`shock_tube`](Problem::shock_tube) with adaptive
    /// $h = \eta\\, m/\rho$.
    pub fn particles(&self, n: usize, eta: f64) -> Result<crate::particles::ParticleSystem<1, f64>, ConfigError> {
        self.shock_tube(n, 1.0).with_h_factor(eta).build(crate::particles::SmoothingLength::Adaptive { eta })
    }

    /// The gas; fails if $\gamma$ is not finite and greater than 1.
    pub fn gas(&self) -> Result<IdealGas<f64>, ConfigError> {
        IdealGas::new(self.gamma)
    }

    /// The sound speeds $(c\_L, c\_R)$, $c = \sqrt{\gamma p / \rho}$.
    pub fn sound_speeds(&self) -> (f64, f64) {
        (sound_speed(self.gamma, &self.left), sound_speed(self.gamma, &self.right))
    }

    /// The velocity jump $u\_R - u\_L$.
    pub fn velocity_jump(&self) -> f64 {
        self.right.u - self.left.u
    }

    /// The critical velocity jump $2 (c\_L + c\_R) / (\gamma - 1)$ at which
    /// vacuum forms (Toro, eq. 4.40).
    pub fn critical_jump(&self) -> f64 {
        let (cl, cr) = self.sound_speeds();
        2.0 * (cl + cr) / (self.gamma - 1.0)
    }

    /// Whether the states separate fast enough to leave vacuum between them:
    /// $u\_R - u\_L \ge 2 (c\_L + c\_R) / (\gamma - 1)$.
    pub fn generates_vacuum(&self) -> bool {
        self.velocity_jump() >= self.critical_jump()
    }

    /// The velocity scale the checks compare velocities with,
    /// $V = |u\_L| + |u\_R| + c\_L + c\_R$.
    pub fn velocity_scale(&self) -> f64 {
        let (cl, cr) = self.sound_speeds();
        self.left.u.abs() + self.right.u.abs() + cl + cr
    }

    /// The problem seen in a mirror: sides swapped and velocities negated.
    /// Its solution is $p^\*$ unchanged, $u^\* \to -u^\*$ and
    /// $\rho^\*\_L \leftrightarrow \rho^\*\_R$.
    pub fn mirrored(&self) -> Self {
        Self { gamma: self.gamma, left: self.right.mirrored(), right: self.left.mirrored() }
    }

    /// The problem seen from a frame moving at $-w$: $w$ added to both
    /// velocities. Its solution is $u^\* \to u^\* + w$, the rest unchanged.
    pub fn shifted(&self, w: f64) -> Self {
        let shift = |s: &Primitive<f64>| Primitive::new(s.rho, s.u + w, s.p);
        Self { gamma: self.gamma, left: shift(&self.left), right: shift(&self.right) }
    }

    /// The problem with both densities and pressures multiplied by $k$. Sound
    /// speeds are unchanged, so its solution is $p^\* \to k p^\*$,
    /// $\rho^\*\_K \to k \rho^\*\_K$ and the same $u^\*$.
    pub fn scaled(&self, k: f64) -> Self {
        let scale = |s: &Primitive<f64>| Primitive::new(k * s.rho, s.u, k * s.p);
        Self { gamma: self.gamma, left: scale(&self.left), right: scale(&self.right) }
    }

    /// The problem with the velocity jump $u\_L - u\_R$ increased by $\delta$,
    /// split evenly between the sides.
    pub fn compressed(&self, delta: f64) -> Self {
        let left = Primitive::new(self.left.rho, self.left.u + 0.5 * delta, self.left.p);
        let right = Primitive::new(self.right.rho, self.right.u - 0.5 * delta, self.right.p);
        Self { gamma: self.gamma, left, right }
    }

    /// The state of `side`.
    pub fn state(&self, side: Side) -> &Primitive<f64> {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }
}

pub(super) fn sound_speed(gamma: f64, s: &Primitive<f64>) -> f64 {
    (gamma * s.p / s.rho).sqrt()
}

/// A problem with exactly one invalid field, and which one it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvalidProblem {
    /// The problem; all its other fields are valid.
    pub problem: Problem,
    /// The side holding the invalid field.
    pub side: Side,
    /// The invalid field: [`Quantity::Density`], [`Quantity::Pressure`] or
    /// [`Quantity::Velocity`].
    pub quantity: Quantity,
}

impl InvalidProblem {
    /// The invalid value itself.
    pub fn value(&self) -> f64 {
        let s = self.problem.state(self.side);
        match self.quantity {
            Quantity::Density => s.rho,
            Quantity::Pressure => s.p,
            _ => s.u,
        }
    }
}

/// A failed check: which check, and a message with the numbers and the problem.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{check}: {message}")]
pub struct CheckFailure {
    /// The check that failed, e.g. `"mirror symmetry"`.
    pub check: &'static str,
    /// What differed, by how much, on which problem.
    pub message: String,
}
