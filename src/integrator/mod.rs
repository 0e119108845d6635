//! Time stepping: the integrator owns time.
//!
//! [`Integrator`] advances a [`ParticleSystem`] with any [`Scheme`] and
//! [`BoundaryHandler`] by one of two second-order methods ([`Method`]):
//! - **leapfrog** (kick-drift-kick with a predicted velocity, the default):
//!   one evaluation of the right-hand side $L$ per step. With $a^n = L(y^n)$
//!   kept from the end of the previous step,
//!   $$v^{n+1/2} = v^n + \tfrac{\Delta t}{2} a^n,\quad
//!   x^{n+1} = x^n + \Delta t\\, v^{n+1/2},\quad
//!   a^{n+1} = L(x^{n+1}, v^n + \Delta t\\, a^n),\quad
//!   v^{n+1} = v^{n+1/2} + \tfrac{\Delta t}{2} a^{n+1},$$
//!   and the energy (and the density, with [`DensityMode::Continuity`])
//!   kicked like $v$. The rates at the end of a step are the next step's
//!   first kick, so a step costs one neighbour search, one density pass and
//!   one set of pair solves.
//! - **SSP-RK2** (Heun's method in Shu-Osher form), two evaluations per step:
//!   $$y^{(1)} = y^n + \Delta t\\, L(y^n), \qquad
//!   y^{n+1} = \tfrac12 y^n + \tfrac12 \left(y^{(1)} + \Delta t\\, L(y^{(1)})\right).$$
//!   Each stage is a forward-Euler step and the result a convex combination
//!   of them, so whatever bound forward Euler keeps under a CFL limit
//!   (positivity, no new extrema) the method keeps too.
//!
//! Leapfrog is not strong-stability-preserving, but the Riemann solver's
//! dissipation keeps it stable: on the paper's scenes its density errors are
//! within 3 % of SSP-RK2's at the same Courant number (mostly below them)
//! at half the cost per step, and every random stress tube finishes. Its
//! largest stable Courant number is lower (1.5 to 3.5 on the paper's scenes
//! against SSP-RK2's 1.6 to 6), but higher per evaluation of the right-hand
//! side, which is what a step costs (`docs/performance.md`, section 4). Both
//! are second order in time (measured: 2.0 on a sound wave with fixed $h$;
//! adaptive $h$ lags one evaluation behind the density, a first-order error
//! of its own at the $10^{-7}$ level there).
//!
//! The state advanced is positions, velocities, densities (with
//! [`DensityMode::Continuity`]) and an energy variable: the specific internal
//! energy by default, or the specific total energy, which makes the update of
//! $\sum\_i m\_i (e\_i + |v\_i|^2/2)$ exactly conservative whenever the scheme's
//! rates are ([`EnergyVariable`] weighs the two); the total momentum is
//! conserved exactly by both methods whenever the rates conserve it.
//!
//! # One evaluation
//! The passes of the method, in order:
//! 1. boundary: ghost positions;
//! 2. neighbours: every pair within the kernel's support;
//! 3. density: summation (eq. 2.9), if the scheme sums it; then pressures from the equation of state;
//! 4. boundary: ghost states;
//! 5. the scheme's rates (its own reconstruction and pair fluxes).
//!
//! Whenever an observer sees the system between steps it is consistent:
//! summed densities, pressures and ghosts belong to the positions and
//! energies it holds. The integrator assumes that it alone changes the
//! system between steps; after changing it by hand, call
//! [`Integrator::refresh`].

mod checks;
mod energy;
mod evaluation;
mod individual;
mod leapfrog;
mod observer;
mod ssp_rk2;
mod timestep;

pub use energy::EnergyVariable;
pub use individual::{IndividualSteps, Stepping};
pub use observer::{Observer, RunStats, StepInfo};
pub use timestep::TimeStep;

use crate::boundary::{BoundaryHandler, NoBoundary};
use crate::error::{ConfigError, StepError};
use crate::kernel::Kernel;
use crate::parallel::Execution;
use crate::particles::order::Reorder;
use crate::particles::{Neighbours, ParticleSystem};
use crate::real::{Real, to_f64};
use crate::scheme::pairs::PairLoop;
use crate::scheme::{DensityMode, Rates, Scheme};
use individual::Hierarchy;
use leapfrog::HalfStep;
use nalgebra::SVector;
use timestep::ChunkSummary;

/// The time-stepping method of an [`Integrator`] (see the [module docs](self)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// Kick-drift-kick leapfrog with a predicted velocity: one evaluation per step.
    #[default]
    Leapfrog,
    /// The strong-stability-preserving Runge-Kutta method of order 2: two
    /// evaluations per step, each stage a forward-Euler step.
    SspRk2,
}

impl Method {
    /// Evaluations of the right-hand side (neighbour search, density pass,
    /// pair solves) per step, in the steady state.
    pub const fn evaluations_per_step(self) -> usize {
        match self {
            Method::Leapfrog => 1,
            Method::SspRk2 => 2,
        }
    }
}

/// The order in which each particle adds its pair terms (densities,
/// slopes, rates).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SumOrder {
    /// In the order the pair loops meet the pairs (by chunks of storage):
    /// the fastest. The bits then depend on the storage order and on which
    /// particles are stored, not only on each particle's neighbourhood
    /// (still the same for any number of threads).
    #[default]
    Storage,
    /// Every pair evaluated with the particle of smaller id first, and every
    /// particle's terms added in increasing id of the partner (an image
    /// after its source, by where it lies): each particle's bits then depend
    /// only on its neighbourhood, whatever the storage order or the other
    /// particles held. Distributed runs use it, so that any number of ranks
    /// gives the bits of one. It keeps every pair's terms until all are
    /// evaluated: more memory traffic (`docs/performance.md`).
    ById,
}

/// Advances a particle system in time with a scheme and a boundary.
#[derive(Debug)]
pub struct Integrator<const D: usize, S, B = NoBoundary, T: Real = f64> {
    scheme: S,
    boundary: B,
    time_step: TimeStep<T>,
    exec: Execution,
    energy: EnergyVariable,
    method: Method,
    stepping: Stepping,
    sum_order: SumOrder,
    hier: Hierarchy<D, T>,
    step_limit: u64,
    time: f64,
    stats: RunStats,
    /// Passes 1 to 4 are done for the current state.
    fresh: bool,
    /// `rates` (and `energy_rate`) are the current state's, for leapfrog's first kick.
    rates_fresh: bool,
    nbrs: Neighbours<T>,
    rates: Vec<Rates<D, T>>,
    x0: Vec<SVector<T, D>>,
    v0: Vec<SVector<T, D>>,
    rho0: Vec<T>,
    energy0: Vec<T>,
    energy1: Vec<T>,
    energy_rate: Vec<T>,
    half: Vec<HalfStep<D, T>>,
    /// What each chunk's kick found (see [`ChunkSummary`]).
    chunks: Vec<ChunkSummary<T>>,
    /// `chunks` holds the CFL candidates of the current rates.
    cfl_kept: bool,
    density_loop: PairLoop<T>,
    rho_sum: Vec<T>,
    /// 2D/3D: the fluid is put back in space order every this many steps (0: never).
    reorder_every: u64,
    /// Until the first step: the densities, smoothing lengths and pressures
    /// given, so that another sum order can redo the initial summation
    /// from them (with summation density).
    given: Option<(Vec<T>, Vec<T>, Vec<T>)>,
    reorder: Reorder,
}

/// A particle arriving from another rank: its id, state and kept rates
/// (with the energy variable's).
pub(crate) type Arrival<const D: usize, T> = (u64, crate::particles::GhostParticle<D, T>, (Rates<D, T>, T));

/// Steps between reorderings of the fluid in space order (2D and 3D).
pub const DEFAULT_REORDER_INTERVAL: u64 = 20;

impl<const D: usize, T: Real, S: Scheme<D, T>, B: BoundaryHandler<D, T>> Integrator<D, S, B, T> {
    /// An integrator at time 0. Initialises the boundary's ghosts on `sys`
    /// and checks the scheme and the time step.
    ///
    /// In 2D and 3D it also puts the fluid in space order (and keeps it so,
    /// [`with_reordering`](Integrator::with_reordering)): consecutive
    /// particles are then close, which the neighbour search and the pair
    /// loops need to run at the speed of memory. Particle `i` of the system
    /// is then not the `i`-th the builder got: [`ParticleSystem::ids`] names
    /// each, and [`ParticleSystem::sort_by_id`] restores the builder's order.
    pub fn new(
        scheme: S,
        mut boundary: B,
        time_step: TimeStep<T>,
        sys: &mut ParticleSystem<D, T>,
    ) -> Result<Self, ConfigError> {
        let (TimeStep::Fixed(v) | TimeStep::Cfl(v)) = time_step;
        if !(v.is_finite() && v > T::zero()) {
            return Err(ConfigError::InvalidParameter {
                name: "time step",
                value: to_f64(v),
                requirement: "positive and finite",
            });
        }
        scheme.validate()?;
        let mut reorder = Reorder::default();
        if D > 1 {
            reorder.morton(sys);
            if !reorder.is_identity() {
                sys.apply_order(&mut reorder);
            }
        }
        if B::ACTIVE {
            boundary.init(sys, scheme.kernel().support()).map_err(ConfigError::Boundary)?;
        }
        let mut integrator = Self {
            scheme,
            boundary,
            time_step,
            exec: Execution::Serial,
            energy: EnergyVariable::default(),
            method: Method::default(),
            stepping: Stepping::default(),
            sum_order: SumOrder::default(),
            hier: Hierarchy::default(),
            step_limit: u64::MAX,
            time: 0.0,
            stats: RunStats::default(),
            fresh: false,
            rates_fresh: false,
            nbrs: Neighbours::new(),
            rates: Vec::new(),
            x0: Vec::new(),
            v0: Vec::new(),
            rho0: Vec::new(),
            energy0: Vec::new(),
            energy1: Vec::new(),
            energy_rate: Vec::new(),
            half: Vec::new(),
            chunks: Vec::new(),
            cfl_kept: false,
            density_loop: PairLoop::default(),
            rho_sum: Vec::new(),
            reorder_every: DEFAULT_REORDER_INTERVAL,
            reorder,
            given: None,
        };
        if integrator.scheme.density() == DensityMode::Summation {
            let n = sys.len();
            integrator.given = Some((sys.rho[..n].to_vec(), sys.h[..n].to_vec(), sys.p[..n].to_vec()));
            integrator.initial_summation(sys)?;
        }
        Ok(integrator)
    }

    /// In 2D and 3D, puts the fluid back in space order (Morton order of the
    /// positions) every `steps` steps, 0 for never; the default is
    /// [`DEFAULT_REORDER_INTERVAL`]. The order at construction is always a
    /// space order: see [`Integrator::new`].
    pub fn with_reordering(mut self, steps: u64) -> Self {
        self.reorder_every = steps;
        self
    }

    /// Runs the loops on one thread or all (the results are the same).
    pub fn with_execution(mut self, exec: Execution) -> Self {
        self.exec = exec;
        self
    }

    /// Chooses the energy variable advanced (see [`EnergyVariable`]).
    pub fn with_energy(mut self, energy: EnergyVariable) -> Self {
        self.energy = energy;
        self
    }

    /// Chooses the time-stepping method (see [`Method`]).
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// The time-stepping method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Chooses global or individual time steps (see [`Stepping`]).
    ///
    /// Individual steps need the CFL time step, the leapfrog method and a
    /// scheme that evaluates scheduled pairs
    /// ([`Scheme::supports_individual_steps`]: contact SPH does);
    /// otherwise [`ConfigError::Incompatible`].
    pub fn with_stepping(mut self, stepping: Stepping) -> Result<Self, ConfigError> {
        if let Stepping::Individual(_) = stepping {
            let refuse = |reason| Err(ConfigError::Incompatible { what: "individual time steps", reason });
            if !matches!(self.time_step, TimeStep::Cfl(_)) {
                return refuse("they need the CFL time step, not a fixed one");
            }
            if self.method != Method::Leapfrog {
                return refuse("they need the leapfrog method");
            }
            if !self.scheme.supports_individual_steps() {
                return refuse("the scheme does not evaluate scheduled pairs");
            }
            if self.sum_order != SumOrder::Storage {
                return refuse("they sum in storage order");
            }
        }
        self.stepping = stepping;
        self.hier.reset();
        Ok(self)
    }

    /// Global or individual time steps.
    pub fn stepping(&self) -> Stepping {
        self.stepping
    }

    /// Chooses the order of every particle's sums (see [`SumOrder`]).
    /// [`SumOrder::ById`] needs global time steps
    /// ([`ConfigError::Incompatible`] otherwise). Call it before the first
    /// step: with summation density the initial densities of `sys` are
    /// summed again in the new order (the pressures given at construction
    /// kept, as [`Integrator::new`] does), from the state as given, with the
    /// boundary initialised again
    /// ([`BoundaryHandler::init`]).
    pub fn with_sum_order(mut self, order: SumOrder, sys: &mut ParticleSystem<D, T>) -> Result<Self, ConfigError> {
        if order != SumOrder::Storage && matches!(self.stepping, Stepping::Individual(_)) {
            return Err(ConfigError::Incompatible {
                what: "sums in id order",
                reason: "individual time steps sum in storage order",
            });
        }
        self.sum_order = order;
        if order == SumOrder::Storage {
            self.nbrs.order_by_storage();
        }
        self.fresh = false;
        self.rates_fresh = false;
        if self.scheme.density() == DensityMode::Summation
            && let Some((rho, h, p)) = &self.given
            && rho.len() == sys.len()
        {
            // From the state as given: the summed densities of the first
            // order would otherwise leak into the smoothing lengths.
            let n = sys.len();
            sys.rho[..n].copy_from_slice(rho);
            sys.h[..n].copy_from_slice(h);
            sys.p[..n].copy_from_slice(p);
            // And the ghosts: dummy particles took their sources' summed
            // states, whose bits depend on the first order's ghost order.
            if B::ACTIVE {
                self.boundary.init(sys, self.scheme.kernel().support()).map_err(ConfigError::Boundary)?;
            }
            self.initial_summation(sys)?;
        }
        Ok(self)
    }

    /// The order of every particle's sums.
    pub fn sum_order(&self) -> SumOrder {
        self.sum_order
    }

    /// Forgets what the integrator keeps between steps (the neighbour
    /// pairs, summed densities, ghosts and leapfrog's rates), so that the
    /// next step starts from the system as it is. Call it after changing the
    /// system by hand between steps (a state set with
    /// [`ParticleSystem::set_state`], moved particles).
    pub fn refresh(&mut self) {
        self.fresh = false;
        self.rates_fresh = false;
        self.hier.reset();
    }

    /// Stops [`run_until`](Integrator::run_until) with
    /// [`StepError::StepLimit`] once it has taken `steps` steps short of its
    /// end time: a guard against a run whose time step collapses (an unstable
    /// scheme can grind on with ever smaller steps instead of failing).
    pub fn with_step_limit(mut self, steps: u64) -> Self {
        self.step_limit = steps;
        self
    }

    /// Current time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Totals so far.
    pub fn stats(&self) -> RunStats {
        self.stats
    }

    /// The scheme.
    pub fn scheme(&self) -> &S {
        &self.scheme
    }

    /// The neighbour pairs of the last evaluation.
    pub fn neighbours(&self) -> &Neighbours<T> {
        &self.nbrs
    }

    /// One step of the configured method, at most `max_dt` long.
    pub fn step_at_most(&mut self, sys: &mut ParticleSystem<D, T>, max_dt: f64) -> Result<StepInfo, StepError> {
        let t = self.time;
        self.given = None;
        if D > 1
            && self.reorder_every > 0
            && self.stats.steps > 0
            && self.stats.steps.is_multiple_of(self.reorder_every)
        {
            self.reorder_in_space(sys);
        }
        if let Stepping::Individual(cfg) = self.stepping {
            let updates = self.hier.updates;
            let pairs = self.nbrs.pair_count();
            let dt = self.individual_step(sys, cfg, max_dt)?;
            self.fresh = false;
            self.rates_fresh = false;
            self.time = t + dt;
            self.stats.steps += 1;
            let updates = self.hier.updates - updates;
            self.stats.particle_updates += updates;
            return Ok(StepInfo { step: self.stats.steps, time: self.time, dt, pairs, updates });
        }
        if !self.fresh {
            self.rates_fresh = false;
            self.prepare(sys, t)?;
        }
        if !self.rates_fresh {
            self.evaluate(sys, t)?;
            self.fill_energy_rate(sys);
            self.cfl_kept = false;
        }
        self.fresh = false;
        self.rates_fresh = false;
        let pairs = self.nbrs.pair_count();
        let dt = self.step_size(sys, max_dt)?;
        let dt = if B::ACTIVE { self.agreed(dt)? } else { dt };
        match self.method {
            Method::Leapfrog => self.leapfrog(sys, t, dt)?,
            Method::SspRk2 => self.ssp_rk2(sys, t, dt)?,
        }
        self.time = t + to_f64(dt);
        self.stats.steps += 1;
        let updates = sys.len() as u64;
        self.stats.particle_updates += updates;
        Ok(StepInfo { step: self.stats.steps, time: self.time, dt: to_f64(dt), pairs, updates })
    }
    /// What fluid particle `i` carries when it moves to another rank
    /// besides its state: leapfrog's kept rates (default ones before the
    /// first step, when there are none yet).
    pub(crate) fn carried(&self, i: usize) -> (Rates<D, T>, T) {
        (self.rates.get(i).copied().unwrap_or_default(), self.energy_rate.get(i).copied().unwrap_or(T::zero()))
    }

    /// Moves particles between this rank and others: keeps the fluid whose
    /// `keep` is true and appends `arrivals` (state, id, carried rates), with
    /// the kept rates moved along; the ghosts and neighbours are rebuilt by
    /// the next evaluation, as after a drift.
    pub(crate) fn move_particles(
        &mut self,
        sys: &mut ParticleSystem<D, T>,
        keep: &[bool],
        arrivals: Vec<Arrival<D, T>>,
    ) {
        let n = sys.len();
        let (with_rates, with_energy) = (self.rates.len() == n, self.energy_rate.len() == n);
        if with_rates {
            crate::particles::retain_vec(&mut self.rates, keep);
        }
        if with_energy {
            crate::particles::retain_vec(&mut self.energy_rate, keep);
        }
        sys.retain_fluid(keep);
        for (id, state, (rates, energy_rate)) in arrivals {
            sys.push_fluid(state, id);
            if with_rates {
                self.rates.push(rates);
            }
            if with_energy {
                self.energy_rate.push(energy_rate);
            }
        }
        if !with_rates {
            self.rates_fresh = false;
        }
        self.cfl_kept = false;
    }

    /// The boundary (a distributed run's halo).
    pub(crate) fn boundary_mut(&mut self) -> &mut B {
        &mut self.boundary
    }

    /// The step every part of the run takes ([`BoundaryHandler::agree_time_step`]).
    fn agreed(&mut self, dt: T) -> Result<T, StepError> {
        let time = self.time;
        let agreed =
            self.boundary.agree_time_step(to_f64(dt)).map_err(|source| StepError::Boundary { source, time })?;
        // The same value back when nothing was agreed: no round trip through f64.
        Ok(if agreed == to_f64(dt) { dt } else { crate::real::lit(agreed) })
    }

    /// Puts the fluid back in space order, with the rates kept for
    /// leapfrog's next kick; the next evaluation rebuilds ghosts,
    /// neighbours and densities.
    fn reorder_in_space(&mut self, sys: &mut ParticleSystem<D, T>) {
        self.reorder.morton(sys);
        if !self.reorder.is_identity() {
            sys.apply_order(&mut self.reorder);
            let n = sys.len();
            if self.rates.len() == n {
                self.reorder.apply(&mut self.rates);
            }
            if self.energy_rate.len() == n {
                self.reorder.apply(&mut self.energy_rate);
            }
            self.hier.reorder(&mut self.reorder);
        }
        // The step then starts with a fresh evaluation, whether or not the
        // order changed: its density sum with the smoothing lengths of the
        // last one is one more step of the density-h iteration, and a run's
        // result must not depend on whether its particles happened to be in
        // order already (nor may the ranks of a distributed run, which
        // reorder each its own particles, evaluate at different steps).
        self.fresh = false;
        self.cfl_kept = false;
    }

    /// One step of the configured size.
    pub fn step(&mut self, sys: &mut ParticleSystem<D, T>) -> Result<StepInfo, StepError> {
        self.step_at_most(sys, f64::INFINITY)
    }

    /// Steps until `t_end` (the last step shortened to land on it), calling
    /// `observer` after every step.
    ///
    /// `t_end` must be finite and not before the current time
    /// ([`StepError::InvalidEndTime`] otherwise); at the current time (within
    /// a relative $10^{-12}$) it takes no step.
    pub fn run_until(
        &mut self,
        sys: &mut ParticleSystem<D, T>,
        t_end: f64,
        observer: &mut impl Observer<D, T>,
    ) -> Result<RunStats, StepError> {
        let start = self.stats;
        // Stop within a relative 1e-12 of t_end rather than take a sliver of a step.
        let tol = 1e-12 * t_end.abs().max(1e-300);
        if !(t_end.is_finite() && t_end >= self.time - tol) {
            return Err(StepError::InvalidEndTime { t_end, time: self.time });
        }
        while self.time < t_end - tol {
            if self.stats.steps - start.steps >= self.step_limit {
                return Err(StepError::StepLimit { steps: self.step_limit, time: self.time, t_end });
            }
            let info = self.step_at_most(sys, t_end - self.time)?;
            observer.observe(sys, &info).map_err(|source| StepError::Output { source, time: info.time })?;
        }
        Ok(self.stats_since(start))
    }

    /// Takes `steps` steps, calling `observer` after every step (the
    /// counterpart of [`run_until`](Integrator::run_until) for a fixed count).
    pub fn run_steps(
        &mut self,
        sys: &mut ParticleSystem<D, T>,
        steps: u64,
        observer: &mut impl Observer<D, T>,
    ) -> Result<RunStats, StepError> {
        let start = self.stats;
        for _ in 0..steps {
            let info = self.step(sys)?;
            observer.observe(sys, &info).map_err(|source| StepError::Output { source, time: info.time })?;
        }
        Ok(self.stats_since(start))
    }

    /// What was done since the totals were `start`.
    fn stats_since(&self, start: RunStats) -> RunStats {
        RunStats {
            steps: self.stats.steps - start.steps,
            pair_evaluations: self.stats.pair_evaluations - start.pair_evaluations,
            evaluations: self.stats.evaluations - start.evaluations,
            particle_updates: self.stats.particle_updates - start.particle_updates,
        }
    }
}
