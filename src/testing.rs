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
//! - **Checks** that any [`RiemannSolver<f64>`] can be run through, each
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
//!     vacuum is reported as [`RiemannError::Vacuum`].
//!
//! # Tolerances
//! Every check that compares numbers takes an explicit relative tolerance
//! `rel_tol`. Pressures and densities are compared relative to the larger of
//! the two values, $|a - b| \le \text{rel\_tol} \max(|a|, |b|)$. Velocities
//! have no scale of their own ($u^*$ may be zero), so they are compared
//! relative to the problem's velocity scale
//! $V = |u_L| + |u_R| + c_L + c_R$ ([`Problem::velocity_scale`]). Allow for
//! the solver's own accuracy: the crate's tests run the exact solver (relative
//! tolerance $10^{-10}$ on $p^*$) with `rel_tol` $= 10^{-8}$, and the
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

use proptest::prelude::*;

use crate::error::{ConfigError, Quantity};
use crate::gas::{IdealGas, Primitive};
use crate::riemann::{RiemannError, RiemannSolver, Side, StarState};

/// Relative margin by which [`non_vacuum_problem`] stays below the vacuum
/// threshold: $u_R - u_L \le (1 - 0.05) \cdot 2 (c_L + c_R)/(\gamma - 1)$.
///
/// Closer to the threshold $p^*$ falls as $(1 - \Delta u / \Delta u_{crit})^{2\gamma/(\gamma-1)}$
/// and loses relative accuracy to the cancellation in the two-rarefaction
/// numerator; 5 % keeps $p^*/p_K$ above $10^{-30}$ for $\gamma \ge 1.1$.
pub const NON_VACUUM_MARGIN: f64 = 0.05;

/// Relative margin by which [`vacuum_problem`] exceeds the vacuum threshold:
/// $u_R - u_L \ge (1 + 10^{-6}) \cdot 2 (c_L + c_R)/(\gamma - 1)$, far above
/// the round-off of building the velocities from their mean and jump.
pub const VACUUM_MARGIN: f64 = 1e-6;

/// Largest $|u|/c$ of the states of [`problem`], and largest compression
/// $-(u_R - u_L)/(c_L + c_R)$ of [`non_vacuum_problem`] over two.
const MACH: f64 = 3.0;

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
    /// jump $u_R - u_L$ = `du`, split in proportion to the sound speeds:
    /// $u_L = -\Delta u\, c_L/(c_L + c_R)$, $u_R = \Delta u\, c_R/(c_L + c_R)$, so
    /// that both sides move at the same Mach number $|\Delta u|/(c_L + c_R)$ in
    /// the frame of the tube's ends (the Riemann problem is the same in any
    /// Galilean frame; this one treats both ends alike).
    pub fn with_jump(gamma: f64, (rho_l, p_l): (f64, f64), (rho_r, p_r): (f64, f64), du: f64) -> Self {
        let (cl, cr) = ((gamma * p_l / rho_l).sqrt(), (gamma * p_r / rho_r).sqrt());
        let s = du / (cl + cr);
        Self::new(gamma, Primitive::new(rho_l, -s * cl, p_l), Primitive::new(rho_r, s * cr, p_r))
    }

    /// The problem as a shock tube on $[0, 1]$ split at 0.5, `n` particles
    /// of equal spacing (so masses differ by the density ratio), ending at
    /// `t_end`.
    pub fn shock_tube(&self, n: usize, t_end: f64) -> crate::scene::ShockTube {
        crate::scene::ShockTube::new("random", self.left, self.right, self.gamma, (0.0, 1.0), 0.5, t_end)
            .with_layout(crate::scene::Layout::Uniform { n })
    }

    /// The particles of [`shock_tube`](Problem::shock_tube) with adaptive
    /// $h = \eta\, m/\rho$.
    pub fn particles(&self, n: usize, eta: f64) -> Result<crate::particles::ParticleSystem<1, f64>, ConfigError> {
        self.shock_tube(n, 1.0).with_h_factor(eta).build(crate::particles::SmoothingLength::Adaptive { eta })
    }

    /// The gas; fails if $\gamma$ is not finite and greater than 1.
    pub fn gas(&self) -> Result<IdealGas<f64>, ConfigError> {
        IdealGas::new(self.gamma)
    }

    /// The sound speeds $(c_L, c_R)$, $c = \sqrt{\gamma p / \rho}$.
    pub fn sound_speeds(&self) -> (f64, f64) {
        (sound_speed(self.gamma, &self.left), sound_speed(self.gamma, &self.right))
    }

    /// The velocity jump $u_R - u_L$.
    pub fn velocity_jump(&self) -> f64 {
        self.right.u - self.left.u
    }

    /// The critical velocity jump $2 (c_L + c_R) / (\gamma - 1)$ at which
    /// vacuum forms (Toro, eq. 4.40).
    pub fn critical_jump(&self) -> f64 {
        let (cl, cr) = self.sound_speeds();
        2.0 * (cl + cr) / (self.gamma - 1.0)
    }

    /// Whether the states separate fast enough to leave vacuum between them:
    /// $u_R - u_L \ge 2 (c_L + c_R) / (\gamma - 1)$.
    pub fn generates_vacuum(&self) -> bool {
        self.velocity_jump() >= self.critical_jump()
    }

    /// The velocity scale the checks compare velocities with,
    /// $V = |u_L| + |u_R| + c_L + c_R$.
    pub fn velocity_scale(&self) -> f64 {
        let (cl, cr) = self.sound_speeds();
        self.left.u.abs() + self.right.u.abs() + cl + cr
    }

    /// The problem seen in a mirror: sides swapped and velocities negated.
    /// Its solution is $p^*$ unchanged, $u^* \to -u^*$ and
    /// $\rho^*_L \leftrightarrow \rho^*_R$.
    pub fn mirrored(&self) -> Self {
        Self { gamma: self.gamma, left: self.right.mirrored(), right: self.left.mirrored() }
    }

    /// The problem seen from a frame moving at $-w$: $w$ added to both
    /// velocities. Its solution is $u^* \to u^* + w$, the rest unchanged.
    pub fn shifted(&self, w: f64) -> Self {
        let shift = |s: &Primitive<f64>| Primitive::new(s.rho, s.u + w, s.p);
        Self { gamma: self.gamma, left: shift(&self.left), right: shift(&self.right) }
    }

    /// The problem with both densities and pressures multiplied by $k$. Sound
    /// speeds are unchanged, so its solution is $p^* \to k p^*$,
    /// $\rho^*_K \to k \rho^*_K$ and the same $u^*$.
    pub fn scaled(&self, k: f64) -> Self {
        let scale = |s: &Primitive<f64>| Primitive::new(k * s.rho, s.u, k * s.p);
        Self { gamma: self.gamma, left: scale(&self.left), right: scale(&self.right) }
    }

    /// The problem with the velocity jump $u_L - u_R$ increased by $\delta$,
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

fn sound_speed(gamma: f64, s: &Primitive<f64>) -> f64 {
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

// ---------------------------------------------------------------------------
// Strategies.
// ---------------------------------------------------------------------------

/// $10^e$ with $e$ uniform in `[lo, hi]`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..=hi).prop_map(|e| 10f64.powf(e))
}

/// Ratios of specific heats: the common 1.4 (air) and 5/3 (monatomic gas),
/// and anything in $[1.1, 3]$.
pub fn gamma() -> impl Strategy<Value = f64> {
    prop_oneof![Just(1.4), Just(5.0 / 3.0), 1.1..=3.0f64]
}

/// Densities, log-uniform in $[10^{-3}, 10^3]$.
pub fn density() -> impl Strategy<Value = f64> {
    log_uniform(-3.0, 3.0)
}

/// Pressures, log-uniform in $[10^{-3}, 10^4]$.
pub fn pressure() -> impl Strategy<Value = f64> {
    log_uniform(-3.0, 4.0)
}

/// Any valid problem: [`gamma`], each side's density and pressure from
/// [`density`] and [`pressure`] and its velocity a uniform multiple of its
/// own sound speed in $[-3c, 3c]$. Some of these problems generate vacuum.
pub fn problem() -> impl Strategy<Value = Problem> {
    let side = || (density(), pressure(), -MACH..=MACH);
    (gamma(), side(), side()).prop_map(|(gamma, (rl, pl, ml), (rr, pr, mr))| {
        let state = |rho: f64, p: f64, mach: f64| Primitive::new(rho, mach * (gamma * p / rho).sqrt(), p);
        Problem::new(gamma, state(rl, pl, ml), state(rr, pr, mr))
    })
}

/// Problems with the velocity jump $u_R - u_L = m (c_L + c_R)$ for a given
/// multiple $m$ drawn by `jump` (from $\gamma$ and a uniform $t \in [0, 1]$
/// and a flag), and a mean velocity up to $1.5 (c_L + c_R)$ either way.
fn problem_with_jump(jump: fn(f64, f64, bool) -> f64) -> impl Strategy<Value = Problem> {
    (gamma(), density(), pressure(), density(), pressure(), 0.0..=1.0f64, any::<bool>(), -1.5..=1.5f64).prop_map(
        move |(gamma, rl, pl, rr, pr, t, flag, mean)| {
            let (cl, cr) = ((gamma * pl / rl).sqrt(), (gamma * pr / rr).sqrt());
            let du = jump(gamma, t, flag) * (cl + cr);
            let w = mean * (cl + cr);
            Problem::new(gamma, Primitive::new(rl, w - 0.5 * du, pl), Primitive::new(rr, w + 0.5 * du, pr))
        },
    )
}

/// Problems whose star region exists: as [`problem`] for the thermodynamic
/// states, with a velocity jump $u_R - u_L$ either compressive, down to
/// $-6 (c_L + c_R)$ (strong shocks), or expansive, up to
/// $(1 - $[`NON_VACUUM_MARGIN`]$) \cdot 2 (c_L + c_R)/(\gamma - 1)$ (strong
/// rarefactions short of vacuum), half of the time each.
pub fn non_vacuum_problem() -> impl Strategy<Value = Problem> {
    problem_with_jump(
        |gamma, t, compressive| {
            if compressive { -2.0 * MACH * t } else { (1.0 - NON_VACUUM_MARGIN) * 2.0 / (gamma - 1.0) * t }
        },
    )
}

/// Problems that generate vacuum: $u_R - u_L$ between
/// $(1 + $[`VACUUM_MARGIN`]$)$ and 4 times the critical jump
/// $2 (c_L + c_R)/(\gamma - 1)$ (Toro, eq. 4.40).
pub fn vacuum_problem() -> impl Strategy<Value = Problem> {
    problem_with_jump(|gamma, t, _| 2.0 / (gamma - 1.0) * (1.0 + VACUUM_MARGIN + (3.0 - VACUUM_MARGIN) * t))
}

/// A relative perturbation: zero a tenth of the time, else $\pm 10^e$ with $e$
/// uniform in $[-14, -1]$, from round-off to 10 %.
fn perturbation() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        9 => (-14.0..=-1.0f64, any::<bool>()).prop_map(|(e, negative)| if negative { -10f64.powf(e) } else { 10f64.powf(e) }),
    ]
}

/// Nearly equal neighbours, the common case in contact SPH: a left state as
/// in [`problem`], and a right state whose density and pressure differ from
/// it by relative perturbations and whose velocity differs by a perturbation
/// times the sound speed, each zero or $\pm 10^e$ with $e \in [-14, -1]$.
pub fn near_equal_problem() -> impl Strategy<Value = Problem> {
    (gamma(), density(), pressure(), -MACH..=MACH, perturbation(), perturbation(), perturbation()).prop_map(
        |(gamma, rho, p, mach, d_rho, d_p, d_u)| {
            let c = (gamma * p / rho).sqrt();
            let left = Primitive::new(rho, mach * c, p);
            let right = Primitive::new(rho * (1.0 + d_rho), left.u + d_u * c, p * (1.0 + d_p));
            Problem::new(gamma, left, right)
        },
    )
}

/// Values that are not a valid density or pressure: NaN, $\pm\infty$,
/// $\pm 0$, and negative numbers from $-10^{-300}$ to $-10^{300}$.
pub fn invalid_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        log_uniform(-300.0, 300.0).prop_map(|x| -x),
    ]
}

/// Values that are not a valid velocity: NaN and $\pm\infty$.
pub fn invalid_velocity() -> impl Strategy<Value = f64> {
    prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)]
}

/// A [`problem`] with one field of one side replaced by an invalid value
/// ([`invalid_value`] for a density or pressure, [`invalid_velocity`] for a
/// velocity), and which field that is.
pub fn invalid_problem() -> impl Strategy<Value = InvalidProblem> {
    let quantity = prop_oneof![Just(Quantity::Density), Just(Quantity::Pressure), Just(Quantity::Velocity)];
    let side = prop_oneof![Just(Side::Left), Just(Side::Right)];
    (problem(), side, quantity, invalid_value(), invalid_velocity()).prop_map(
        |(mut problem, side, quantity, bad, bad_u)| {
            let s = match side {
                Side::Left => &mut problem.left,
                Side::Right => &mut problem.right,
            };
            match quantity {
                Quantity::Density => s.rho = bad,
                Quantity::Pressure => s.p = bad,
                _ => s.u = bad_u,
            }
            InvalidProblem { problem, side, quantity }
        },
    )
}

// ---------------------------------------------------------------------------
// Checks any solver should pass.
// ---------------------------------------------------------------------------

/// One named check with its tolerance: builds failures and compares numbers.
struct Check {
    name: &'static str,
    rel_tol: f64,
}

impl Check {
    fn new(name: &'static str, rel_tol: f64) -> Result<Self, CheckFailure> {
        let check = Self { name, rel_tol };
        if rel_tol.is_finite() && rel_tol >= 0.0 {
            Ok(check)
        } else {
            Err(check.fail(format!("the tolerance {rel_tol:e} is not finite and non-negative")))
        }
    }

    fn fail(&self, message: String) -> CheckFailure {
        CheckFailure { check: self.name, message }
    }

    /// A transformation parameter must be positive and finite: a zero or NaN
    /// factor or step would make a check pass or fail for the wrong reason.
    fn positive(&self, name: &str, x: f64) -> Result<(), CheckFailure> {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err(self.fail(format!("{name} = {x:e} is not positive and finite")))
        }
    }

    /// $|got - expected| \le$ `rel_tol` $\cdot$ `scale`.
    fn close(&self, what: &str, got: f64, expected: f64, scale: f64, problem: &Problem) -> Result<(), CheckFailure> {
        let diff = (got - expected).abs();
        if diff <= self.rel_tol * scale {
            return Ok(());
        }
        Err(self.fail(format!(
            "{what} = {got:e}, expected {expected:e}: difference {diff:.3e} exceeds {:e} x scale {scale:.3e}, on the problem {problem}",
            self.rel_tol
        )))
    }

    /// Relative comparison, for positive quantities (pressures, densities).
    fn close_rel(&self, what: &str, got: f64, expected: f64, problem: &Problem) -> Result<(), CheckFailure> {
        self.close(what, got, expected, got.abs().max(expected.abs()), problem)
    }

    /// The star state of `problem`, which must exist and be physical:
    /// positive finite $p^*$ and densities, finite $u^*$.
    fn star<S: RiemannSolver<f64>>(&self, solver: &S, problem: &Problem) -> Result<StarState<f64>, CheckFailure> {
        let gas = problem.gas().map_err(|e| self.fail(format!("{e}, on the problem {problem}")))?;
        let s = solver
            .star_state(&gas, &problem.left, &problem.right)
            .map_err(|e| self.fail(format!("the solver failed ({e}) on the problem {problem}")))?;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if positive(s.p) && s.u.is_finite() && positive(s.rho_l) && positive(s.rho_r) {
            Ok(s)
        } else {
            Err(self.fail(format!("non-physical star state {s:?} on the problem {problem}")))
        }
    }

    /// Compares two star states field by field, velocities relative to `v_scale`.
    fn same_star(
        &self,
        got: &StarState<f64>,
        expected: &StarState<f64>,
        v_scale: f64,
        problem: &Problem,
    ) -> Result<(), CheckFailure> {
        self.close_rel("p*", got.p, expected.p, problem)?;
        self.close("u*", got.u, expected.u, v_scale, problem)?;
        self.close_rel("rho*_L", got.rho_l, expected.rho_l, problem)?;
        self.close_rel("rho*_R", got.rho_r, expected.rho_r, problem)
    }
}

/// Mirror symmetry: the problem with sides swapped and velocities negated
/// ([`Problem::mirrored`]) has the same $p^*$, the opposite $u^*$ and the star
/// densities swapped. This is the convention that lets one solve serve both
/// particles of a pair.
pub fn check_mirror_symmetry<S: RiemannSolver<f64>>(
    solver: &S,
    problem: &Problem,
    rel_tol: f64,
) -> Result<(), CheckFailure> {
    let check = Check::new("mirror symmetry", rel_tol)?;
    let s = check.star(solver, problem)?;
    let m = check.star(solver, &problem.mirrored())?;
    let expected = StarState { p: s.p, u: -s.u, rho_l: s.rho_r, rho_r: s.rho_l };
    check.same_star(&m, &expected, problem.velocity_scale(), problem)
}

/// Galilean invariance: adding `shift` $= w$ to both velocities
/// ([`Problem::shifted`]) leaves $p^*$ and the star densities unchanged and
/// gives $u^* + w$. Velocities are compared relative to the larger velocity
/// scale of the two problems.
pub fn check_galilean_invariance<S: RiemannSolver<f64>>(
    solver: &S,
    problem: &Problem,
    shift: f64,
    rel_tol: f64,
) -> Result<(), CheckFailure> {
    let check = Check::new("Galilean invariance", rel_tol)?;
    if !shift.is_finite() {
        return Err(check.fail(format!("the shift {shift:e} is not finite")));
    }
    let moved = problem.shifted(shift);
    let s = check.star(solver, problem)?;
    let g = check.star(solver, &moved)?;
    let expected = StarState { u: s.u + shift, ..s };
    check.same_star(&g, &expected, problem.velocity_scale().max(moved.velocity_scale()), problem)
}

/// Scale invariance: multiplying both densities and pressures by `factor`
/// $= k > 0$ ([`Problem::scaled`]) keeps the sound speeds, so $p^* \to k p^*$,
/// $\rho^*_K \to k \rho^*_K$ and $u^*$ is unchanged.
pub fn check_scale_invariance<S: RiemannSolver<f64>>(
    solver: &S,
    problem: &Problem,
    factor: f64,
    rel_tol: f64,
) -> Result<(), CheckFailure> {
    let check = Check::new("scale invariance", rel_tol)?;
    check.positive("the factor", factor)?;
    let s = check.star(solver, problem)?;
    let k = check.star(solver, &problem.scaled(factor))?;
    let expected = StarState { p: factor * s.p, u: s.u, rho_l: factor * s.rho_l, rho_r: factor * s.rho_r };
    check.same_star(&k, &expected, problem.velocity_scale(), problem)
}

/// Equal states give themselves back: for each side $K$ of `problem`, the
/// problem $(K, K)$ has $p^* = p_K$, $u^* = u_K$ and $\rho^*_L = \rho^*_R =
/// \rho_K$ (velocity compared relative to $|u_K| + c_K$).
pub fn check_equal_states<S: RiemannSolver<f64>>(
    solver: &S,
    problem: &Problem,
    rel_tol: f64,
) -> Result<(), CheckFailure> {
    let check = Check::new("equal states", rel_tol)?;
    for s in [problem.left, problem.right] {
        let equal = Problem::new(problem.gamma, s, s);
        let star = check.star(solver, &equal)?;
        let expected = StarState { p: s.p, u: s.u, rho_l: s.rho, rho_r: s.rho };
        check.same_star(&star, &expected, s.u.abs() + sound_speed(problem.gamma, &s), &equal)?;
    }
    Ok(())
}

/// Monotonicity: $p^*$ strictly increases with the velocity jump $u_L - u_R$,
/// since the pressure function $f(p) = f_L(p) + f_R(p) + u_R - u_L$ increases
/// in $p$ (Toro, section 4.3.1). The problem with $u_L - u_R$ increased by
/// `delta` ([`Problem::compressed`]) must have a larger $p^*$.
///
/// There is no tolerance: the increase is about $\delta / f'(p^*)$, and
/// `delta` should be large enough for it to stand above the solver's error
/// (a percent of [`Problem::velocity_scale`] is ample for a tolerance of
/// $10^{-10}$).
pub fn check_monotonicity<S: RiemannSolver<f64>>(
    solver: &S,
    problem: &Problem,
    delta: f64,
) -> Result<(), CheckFailure> {
    let check = Check::new("monotonicity", 0.0)?;
    check.positive("delta", delta)?;
    let s = check.star(solver, problem)?;
    let c = check.star(solver, &problem.compressed(delta))?;
    if c.p > s.p {
        Ok(())
    } else {
        Err(check.fail(format!(
            "increasing u_L - u_R by {delta:e} took p* from {:e} to {:e}, on the problem {problem}",
            s.p, c.p
        )))
    }
}

/// The entry points agree: [`RiemannSolver::contact`] on prepared sides,
/// [`RiemannSolver::solve`] and [`RiemannSolver::star_state`] give the same
/// $p^*$ and $u^*$, and the reversed pair on the same prepared sides (the
/// second particle's view, $(R, -u_R)$ on the left and $(L, -u_L)$ on the
/// right) gives $p^*$ and $-u^*$.
pub fn check_entry_points_agree<S: RiemannSolver<f64>>(
    solver: &S,
    problem: &Problem,
    rel_tol: f64,
) -> Result<(), CheckFailure> {
    let check = Check::new("entry points agree", rel_tol)?;
    let star = check.star(solver, problem)?;
    let gas = problem.gas().map_err(|e| check.fail(e.to_string()))?;
    let (l, r) = (&problem.left, &problem.right);
    let v = problem.velocity_scale();
    let solved =
        solver.solve(&gas, l, r).map_err(|e| check.fail(format!("solve failed ({e}) on the problem {problem}")))?;
    check.close_rel("p* of solve", solved.p, star.p, problem)?;
    check.close("u* of solve", solved.u, star.u, v, problem)?;
    let (side_l, side_r) = (solver.prepare(&gas, l.rho, l.p), solver.prepare(&gas, r.rho, r.p));
    for (what, reversed) in [("contact", false), ("contact on the reversed pair", true)] {
        let got = if reversed {
            solver.contact(&gas, &side_r, -r.u, &side_l, -l.u)
        } else {
            solver.contact(&gas, &side_l, l.u, &side_r, r.u)
        };
        let got = got.map_err(|e| check.fail(format!("{what} failed ({e}) on the problem {problem}")))?;
        let expected_u = if reversed { -star.u } else { star.u };
        check.close_rel(&format!("p* of {what}"), got.p, star.p, problem)?;
        check.close(&format!("u* of {what}"), got.u, expected_u, v, problem)?;
    }
    Ok(())
}

/// Invalid input is refused: [`RiemannSolver::solve`] returns
/// [`RiemannError::InvalidState`] naming the side, the quantity and the value
/// of `case` (the provided `solve` validates with
/// [`validate_states`](crate::riemann::validate_states)), and
/// [`RiemannSolver::contact`] on the prepared sides returns `InvalidState`
/// naming the same side: the trait requires it to refuse an invalid state
/// rather than return a solution, but leaves open which quantity it blames
/// when a bad value has already spoilt the prepared data.
pub fn check_rejects_invalid_state<S: RiemannSolver<f64>>(
    solver: &S,
    case: &InvalidProblem,
) -> Result<(), CheckFailure> {
    let check = Check::new("rejects invalid state", 0.0)?;
    let problem = &case.problem;
    let gas = problem.gas().map_err(|e| check.fail(e.to_string()))?;
    let (l, r) = (&problem.left, &problem.right);
    let expected = format!("{} {} = {:e}", case.side, case.quantity, case.value());
    let same_value = |v: f64| v == case.value() || (v.is_nan() && case.value().is_nan());
    match solver.solve(&gas, l, r) {
        Err(RiemannError::InvalidState { side, quantity, value })
            if side == case.side && quantity == case.quantity && same_value(value) => {}
        other => return Err(check.fail(format!("solve gave {other:?}, expected invalid {expected}, on {problem}"))),
    }
    let (side_l, side_r) = (solver.prepare(&gas, l.rho, l.p), solver.prepare(&gas, r.rho, r.p));
    match solver.contact(&gas, &side_l, l.u, &side_r, r.u) {
        Err(RiemannError::InvalidState { side, .. }) if side == case.side => Ok(()),
        other => Err(check.fail(format!("contact gave {other:?}, expected invalid {expected}, on {problem}"))),
    }
}

/// Checks only an exact solver passes: the star state obeys the exact wave
/// relations, and vacuum is reported.
///
/// An approximate solver (HLLC, two-shock, two-rarefaction, PVRS) fails these
/// by design: its star state is not on the exact Hugoniot or isentrope.
pub mod exact {
    use super::{Check, CheckFailure, Problem};
    use crate::gas::Primitive;
    use crate::riemann::{RiemannError, RiemannSolver, Side, StarState};

    /// The star state satisfies the wave relations on both sides.
    ///
    /// For side $K$ with $\tau = 1/\rho$, $e = p / ((\gamma - 1)\rho)$ and
    /// $\sigma = -1$ on the left, $+1$ on the right:
    /// - if $p^* > p_K$ the wave is a shock, and the Rankine-Hugoniot
    ///   conditions with the shock speed eliminated must hold: the Hugoniot
    ///   $e^*_K - e_K = \tfrac12 (p^* + p_K)(\tau_K - \tau^*_K)$ and the
    ///   velocity jump $\sigma (u^* - u_K) = \sqrt{(p^* - p_K)(\tau_K - \tau^*_K)}$;
    /// - otherwise it is a rarefaction, across which the entropy and the
    ///   Riemann invariant carried through the fan are constant:
    ///   $p^*/(\rho^*_K)^\gamma = p_K/\rho_K^\gamma$ and
    ///   $u^* - \sigma \frac{2 c^*_K}{\gamma - 1} = u_K - \sigma \frac{2 c_K}{\gamma - 1}$.
    ///
    /// Together with $p$ and $u$ continuous across the contact these determine
    /// the star state, so an exact solver passes and any other fails. The
    /// entropy ratio is compared relative to 1, the energy relation relative to
    /// the sum of the magnitudes of its terms, and the velocity relations
    /// relative to $V^* = |u_L| + |u_R| + c_L + c_R + |u^*| + c^*_L + c^*_R$
    /// (plus $\frac{2}{\gamma - 1}(c_K + c^*_K)$ for the invariant, where the
    /// sound speeds carry that weight). $V^*$ covers both sides because $u^*$
    /// inherits the error of $p^*$ through either wave: an error $\delta p$
    /// moves it by up to $\max_K f_K'(p^*)\,\delta p$, and $p^* f_K'(p^*)$ is
    /// of the order of side $K$'s own velocity scale.
    pub fn check_wave_relations<S: RiemannSolver<f64>>(
        solver: &S,
        problem: &Problem,
        rel_tol: f64,
    ) -> Result<(), CheckFailure> {
        let check = Check::new("exact wave relations", rel_tol)?;
        let star = check.star(solver, problem)?;
        let c_star = |rho: f64| (problem.gamma * star.p / rho).sqrt();
        let v_scale = problem.velocity_scale() + star.u.abs() + c_star(star.rho_l) + c_star(star.rho_r);
        side_relations(&check, problem, &star, Side::Left, v_scale)?;
        side_relations(&check, problem, &star, Side::Right, v_scale)
    }

    /// The relations of [`check_wave_relations`] on one side, velocities
    /// compared relative to `v_scale`.
    fn side_relations(
        check: &Check,
        problem: &Problem,
        star: &StarState<f64>,
        side: Side,
        v_scale: f64,
    ) -> Result<(), CheckFailure> {
        let g = problem.gamma;
        let s: &Primitive<f64> = problem.state(side);
        let (rho_star, sigma) = match side {
            Side::Left => (star.rho_l, -1.0),
            Side::Right => (star.rho_r, 1.0),
        };
        let c = super::sound_speed(g, s);
        let c_star = (g * star.p / rho_star).sqrt();
        if star.p > s.p {
            let (tau, tau_star) = (1.0 / s.rho, 1.0 / rho_star);
            let (e, e_star) = (s.p * tau / (g - 1.0), star.p * tau_star / (g - 1.0));
            let work = 0.5 * (star.p + s.p) * (tau - tau_star);
            let e_scale = e + e_star + 0.5 * (star.p + s.p) * (tau + tau_star);
            check.close(&format!("{side} shock: e*_K - e_K"), e_star - e, work, e_scale, problem)?;
            let jump = ((star.p - s.p) * (tau - tau_star)).max(0.0).sqrt();
            check.close(&format!("{side} shock: |u* - u_K|"), sigma * (star.u - s.u), jump, v_scale, problem)
        } else {
            let entropy_ratio = (star.p / s.p) / (rho_star / s.rho).powf(g);
            check.close(&format!("{side} rarefaction: entropy ratio"), entropy_ratio, 1.0, 1.0, problem)?;
            let k = 2.0 / (g - 1.0);
            let invariant = |u: f64, c: f64| u - sigma * k * c;
            let ri_scale = v_scale + k * (c + c_star);
            check.close(
                &format!("{side} rarefaction: Riemann invariant"),
                invariant(star.u, c_star),
                invariant(s.u, c),
                ri_scale,
                problem,
            )
        }
    }

    /// A problem that generates vacuum ([`Problem::generates_vacuum`]) gives
    /// [`RiemannError::Vacuum`] with the velocity jump $u_R - u_L$ and the
    /// critical jump $2 (c_L + c_R)/(\gamma - 1)$ of the problem, each within
    /// `rel_tol`. (An approximate solver may legitimately return a small
    /// positive $p^*$ instead.)
    pub fn check_reports_vacuum<S: RiemannSolver<f64>>(
        solver: &S,
        problem: &Problem,
        rel_tol: f64,
    ) -> Result<(), CheckFailure> {
        let check = Check::new("reports vacuum", rel_tol)?;
        if !problem.generates_vacuum() {
            return Err(check.fail(format!("the problem {problem} does not generate vacuum")));
        }
        let gas = problem.gas().map_err(|e| check.fail(e.to_string()))?;
        match solver.solve(&gas, &problem.left, &problem.right) {
            Err(RiemannError::Vacuum { velocity_jump, critical_jump }) => {
                check.close_rel("velocity jump", velocity_jump, problem.velocity_jump(), problem)?;
                check.close_rel("critical jump", critical_jump, problem.critical_jump(), problem)
            }
            other => Err(check.fail(format!("expected vacuum, the solver gave {other:?}, on the problem {problem}"))),
        }
    }
}

/// The first fluid field of `sys` that is not finite, or a density,
/// pressure, internal energy or smoothing length that is not positive,
/// described for a failure message.
pub fn invalid_field<const D: usize>(sys: &crate::particles::ParticleSystem<D, f64>) -> Option<String> {
    for i in 0..sys.len() {
        if sys.positions()[i].iter().any(|c| !c.is_finite()) {
            return Some(format!("particle {i}: position {:?}", sys.positions()[i].as_slice()));
        }
        if sys.velocities()[i].iter().any(|c| !c.is_finite()) {
            return Some(format!("particle {i}: velocity {:?}", sys.velocities()[i].as_slice()));
        }
        for (name, v) in [
            ("density", sys.densities()[i]),
            ("pressure", sys.pressures()[i]),
            ("internal energy", sys.internal_energies()[i]),
            ("smoothing length", sys.smoothing_lengths()[i]),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Some(format!("particle {i}: {name} {v}"));
            }
        }
    }
    None
}

/// What became of a checked run ([`run_checked`]).
#[derive(Debug)]
pub enum Outcome<const D: usize> {
    /// Every step done; after each, every field finite and $\rho$, $p$, $e$,
    /// $h$ positive. The final state.
    Finished(Box<crate::particles::ParticleSystem<D, f64>>),
    /// The crate refused with a typed error.
    Refused(crate::Error),
    /// What must never happen: a panic, or an invalid field after a step
    /// that reported success.
    Broken(String),
}

/// Runs `steps` steps of `scheme` with `boundary` on `sys` and checks every
/// field after each ([`invalid_field`]), catching panics: the harness of a
/// stress test, whose requirement is that a run finishes or refuses with a
/// typed error, never anything else.
pub fn run_checked<const D: usize, S, B>(
    scheme: S,
    boundary: B,
    mut sys: crate::particles::ParticleSystem<D, f64>,
    dt: crate::integrator::TimeStep<f64>,
    steps: usize,
) -> Outcome<D>
where
    S: crate::scheme::Scheme<D, f64>,
    B: crate::boundary::BoundaryHandler<D, f64>,
{
    use std::panic::{AssertUnwindSafe, catch_unwind};
    type Checked<const D: usize> = Result<Result<crate::particles::ParticleSystem<D, f64>, String>, crate::Error>;
    let result = catch_unwind(AssertUnwindSafe(move || -> Checked<D> {
        let mut integ = crate::integrator::Integrator::new(scheme, boundary, dt, &mut sys)?;
        if let Some(bad) = invalid_field(&sys) {
            return Ok(Err(format!("after Integrator::new: {bad}")));
        }
        for k in 0..steps {
            integ.step(&mut sys)?;
            if let Some(bad) = invalid_field(&sys) {
                return Ok(Err(format!("after step {} (t = {:e}): {bad}", k + 1, integ.time())));
            }
        }
        Ok(Ok(sys))
    }));
    match result {
        Ok(Ok(Ok(sys))) => Outcome::Finished(Box::new(sys)),
        Ok(Ok(Err(msg))) => Outcome::Broken(msg),
        Ok(Err(e)) => Outcome::Refused(e),
        Err(payload) => Outcome::Broken(format!("panic: {}", panic_text(payload.as_ref()))),
    }
}

/// The text of a caught panic.
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_string()
    }
}
