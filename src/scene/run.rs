//! Running a scene with a scheme chosen at run time.
//!
//! The examples and the tests pick schemes, limiters, kernels and boundaries
//! from flags. [`Variant`] and the other choices here are plain enums; a
//! `match` turns them into one statically dispatched instantiation each, so
//! the pair loop never pays for the choice.

use super::compare::ErrorNorms;
use super::{ShockTube, shock_position, total_variation};
use crate::boundary::{AnyBoundary, BoundaryHandler, DummyParticles, Periodic, ReflectingWall};
use crate::comm::Communicator;
use crate::distributed::Halo;
use crate::error::{ConfigError, Error, OutputError};
use crate::integrator::{EnergyVariable, Integrator, Method, Observer, StepInfo, Stepping, TimeStep};
use crate::kernel::{CubicSpline, Kernel, Quintic};
use crate::limiter::{AntiDiffusiveWeno, LimitedGradient, Limiter, Minmod, NoLimiter, Weno5Minmod};
use crate::parallel::Execution;
use crate::particles::{ParticleSystem, SmoothingLength};
use crate::real::Real;
use crate::riemann::ExactRiemannSolver;
use crate::scheme::{
    ArtificialViscosity, ContactSph, DensityMode, Reconstruction, Scheme, SphForm, StandardSph, Weights,
};
use std::time::Instant;

/// The limiters of contact SPH, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LimiterChoice {
    /// First order, [`NoLimiter`].
    None,
    /// Limiter 1, [`Minmod`].
    Minmod,
    /// Limiter 2, [`Weno5Minmod`].
    Weno5,
    /// Limiter 3, [`AntiDiffusiveWeno`].
    Weno5Ad,
    /// The limited least-squares gradient, [`LimitedGradient`].
    Gradient,
}

impl LimiterChoice {
    /// The paper's four, in its order (first order and limiters 1 to 3).
    pub const ALL: [LimiterChoice; 4] =
        [LimiterChoice::None, LimiterChoice::Minmod, LimiterChoice::Weno5, LimiterChoice::Weno5Ad];

    /// Every choice: the paper's four and the limited gradient.
    pub const EVERY: [LimiterChoice; 5] = [
        LimiterChoice::None,
        LimiterChoice::Minmod,
        LimiterChoice::Weno5,
        LimiterChoice::Weno5Ad,
        LimiterChoice::Gradient,
    ];

    /// The command-line name: `none`, `minmod`, `weno5`, `weno5-ad`, `gradient`.
    pub fn name(&self) -> &'static str {
        match self {
            LimiterChoice::None => "none",
            LimiterChoice::Minmod => "minmod",
            LimiterChoice::Weno5 => "weno5",
            LimiterChoice::Weno5Ad => "weno5-ad",
            LimiterChoice::Gradient => "gradient",
        }
    }

    /// Parses a command-line name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::EVERY.into_iter().find(|l| l.name() == s)
    }

    /// Runs `visitor` with the limiter this choice names: the one place where
    /// a run-time choice becomes a static limiter type (so the scheme built
    /// from it is still statically dispatched).
    pub fn visit<const D: usize, T: Real, V: LimiterVisitor<D, T>>(self, visitor: V) -> V::Output {
        match self {
            LimiterChoice::None => visitor.visit(NoLimiter),
            LimiterChoice::Minmod => visitor.visit(Minmod),
            LimiterChoice::Weno5 => visitor.visit(Weno5Minmod),
            LimiterChoice::Weno5Ad => visitor.visit(AntiDiffusiveWeno),
            LimiterChoice::Gradient => visitor.visit(LimitedGradient),
        }
    }
}

/// Code generic over the limiter type, run by [`LimiterChoice::visit`] with
/// the limiter a choice names (a closure cannot be generic, a trait method can).
pub trait LimiterVisitor<const D: usize = 1, T: Real = f64> {
    /// What the visit returns.
    type Output;
    /// Runs with `limiter`.
    fn visit<L: Limiter<D, T>>(self, limiter: L) -> Self::Output;
}

/// A scheme: conventional SPH with or without artificial viscosity, or contact SPH with a limiter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    /// Standard SPH without artificial viscosity.
    Sph,
    /// Standard SPH with Monaghan's artificial viscosity.
    SphAv,
    /// Contact SPH with the given limiter.
    Contact(LimiterChoice),
}

impl Variant {
    /// The paper's six variants: sph, sph-av, contact with no limiter and with limiters 1, 2, 3.
    pub const ALL: [Variant; 6] = [
        Variant::Sph,
        Variant::SphAv,
        Variant::Contact(LimiterChoice::None),
        Variant::Contact(LimiterChoice::Minmod),
        Variant::Contact(LimiterChoice::Weno5),
        Variant::Contact(LimiterChoice::Weno5Ad),
    ];

    /// Every variant but standard SPH without viscosity, which fails on the
    /// blast waves: the five that the performance and stress studies compare.
    pub const CONVERGENT: [Variant; 5] = [
        Variant::SphAv,
        Variant::Contact(LimiterChoice::None),
        Variant::Contact(LimiterChoice::Minmod),
        Variant::Contact(LimiterChoice::Weno5),
        Variant::Contact(LimiterChoice::Weno5Ad),
    ];

    /// The scheme's name: `sph`, `sph-av` or `contact`.
    pub fn scheme_name(&self) -> &'static str {
        match self {
            Variant::Sph => "sph",
            Variant::SphAv => "sph-av",
            Variant::Contact(_) => "contact",
        }
    }

    /// The limiter's name (`-` for the conventional schemes).
    pub fn limiter_name(&self) -> &'static str {
        match self {
            Variant::Contact(l) => l.name(),
            _ => "-",
        }
    }

    /// A short label such as `contact/minmod`.
    pub fn label(&self) -> String {
        match self {
            Variant::Contact(l) => format!("contact/{}", l.name()),
            v => v.scheme_name().to_string(),
        }
    }
}

/// The kernels, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum KernelChoice {
    /// [`Quintic`], support $3h$.
    Quintic,
    /// [`CubicSpline`], support $2h$.
    Cubic,
}

/// The boundaries of a 1D domain, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BoundaryChoice {
    /// Free ends.
    None,
    /// Dummy particles beyond both ends.
    Dummy,
    /// Reflecting walls at rest at both ends.
    Wall,
    /// Periodic ends.
    Periodic,
}

impl BoundaryChoice {
    /// The handler for the domain $\[a, b\]$.
    pub fn handler(&self, (a, b): (f64, f64)) -> Result<AnyBoundary<1, f64>, ConfigError> {
        Ok(match self {
            BoundaryChoice::None => AnyBoundary::None,
            BoundaryChoice::Dummy => DummyParticles::new(a, b)?.into(),
            BoundaryChoice::Wall => ReflectingWall::new(a, b)?.into(),
            BoundaryChoice::Periodic => Periodic::new(a, b)?.into(),
        })
    }
}

/// How the time step is chosen for a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepChoice {
    /// The paper's constant step where it gives one, else CFL with this number.
    PaperOrCfl(f64),
    /// A constant step.
    Fixed(f64),
    /// CFL-limited with this Courant number.
    Cfl(f64),
}

/// Everything that picks how a scene is run, besides the scene itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunConfig {
    /// The scheme.
    pub variant: Variant,
    /// The kernel.
    pub kernel: KernelChoice,
    /// Weights of contact SPH.
    pub weights: Weights<f64>,
    /// How far contact SPH's reconstruction reaches.
    pub reconstruction: Reconstruction,
    /// The density mode; `None` keeps each scheme's default (summation for
    /// contact SPH, continuity for conventional SPH).
    pub density: Option<DensityMode>,
    /// Artificial viscosity of `sph-av`.
    pub viscosity: ArtificialViscosity<f64>,
    /// The equations of conventional SPH.
    pub sph_form: SphForm,
    /// The time step.
    pub time_step: StepChoice,
    /// The time-stepping method.
    pub method: Method,
    /// Global or individual time steps.
    pub stepping: Stepping,
    /// The order of every particle's sums (storage order by default; by id
    /// for results that do not depend on it, [`SumOrder`](crate::SumOrder)).
    pub sum_order: crate::SumOrder,
    /// The energy variable advanced: internal (the default) or total (total
    /// energy conserved to round-off with the conservative weights).
    pub energy: EnergyVariable,
    /// Smoothing lengths adaptive ($h = \eta m/\rho$) or fixed at their initial values.
    pub adaptive_h: bool,
    /// The boundary.
    pub boundary: BoundaryChoice,
    /// Serial or parallel loops.
    pub execution: Execution,
    /// Stop with [`StepError::StepLimit`](crate::StepError::StepLimit) after
    /// this many steps short of the end time (`None`: no limit).
    pub max_steps: Option<u64>,
}

/// The default Courant number of the scenes, $C$ in
/// $\Delta t = C \min\_i h\_i / v^{sig}\_i$ (and the energy bound of [`TimeStep::Cfl`]).
///
/// The signal speed $v^{sig}$ of a pair is $c\_i + c\_j$ plus three times the
/// approach speed, about twice a grid code's $|u| + c$, and $h = \eta\\,
/// m/\rho$ is $1.2$ particle spacings: $C = 0.8$ is an acoustic Courant
/// number $c\\,\Delta t/\Delta x$ of about 0.5. Bisection (`examples/cfl_sweep.rs`,
/// `docs/performance.md`) finds every contact variant stable on the paper's
/// tests with the default leapfrog up to $C \ge 1.48$ (T41 with limiter 1 is
/// the tightest; with SSP-RK2, $C \ge 1.63$, measured with the own-extent
/// reconstruction); 0.8 keeps a factor 1.85 from the tightest limit.
pub const DEFAULT_CFL: f64 = 0.8;

impl Default for RunConfig {
    /// Contact SPH with limiter 3, quintic kernel, conservative weights, the
    /// scheme's density default, CFL [`DEFAULT_CFL`], leapfrog, adaptive $h$, dummy particles.
    fn default() -> Self {
        Self {
            variant: Variant::Contact(LimiterChoice::Weno5Ad),
            kernel: KernelChoice::Quintic,
            weights: Weights::default(),
            reconstruction: Reconstruction::default(),
            density: None,
            viscosity: ArtificialViscosity::default(),
            sph_form: SphForm::Variational,
            time_step: StepChoice::Cfl(DEFAULT_CFL),
            method: Method::default(),
            stepping: Stepping::default(),
            sum_order: crate::SumOrder::default(),
            energy: EnergyVariable::default(),
            adaptive_h: true,
            boundary: BoundaryChoice::Dummy,
            execution: Execution::Serial,
            max_steps: None,
        }
    }
}

/// What a run did, and the state it ended in.
#[derive(Clone, Debug)]
pub struct RunOutcome<const D: usize = 1, T: Real = f64> {
    /// The state at $t = 0$ as the integrator starts from it (with summation
    /// density: the summed densities).
    pub initial: ParticleSystem<D, T>,
    /// The final state.
    pub system: ParticleSystem<D, T>,
    /// Steps taken.
    pub steps: u64,
    /// Pair interactions evaluated (every pair, every evaluation; with
    /// individual steps, the pairs with an active particle).
    pub pair_solves: u64,
    /// Particle updates (see [`StepInfo::updates`]).
    pub updates: u64,
    /// Evaluations of the right-hand side (see [`RunStats::evaluations`](crate::RunStats::evaluations)).
    pub evaluations: u64,
    /// Wall-clock seconds of the time stepping alone.
    pub wall_s: f64,
    /// The scheme's name.
    pub scheme: String,
}

/// Runs `sys` to `t_end` with a scheme and a boundary of your own, calling
/// `progress` after every step: the runner of [`simulate`] for parts the
/// choices of [`RunConfig`] do not name (your own limiter, solver or
/// kernel, or a scheme composed by hand). Of `cfg` only the run's settings
/// are used (`method`, `stepping`, `energy`, `adaptive_h`, `execution`, `max_steps`);
/// the scheme is `scheme` and the boundary `boundary`. The wall time covers
/// the stepping only.
pub fn simulate_with<const D: usize, T: Real, S: Scheme<D, T>, B: BoundaryHandler<D, T>>(
    scheme: S,
    boundary: B,
    sys: ParticleSystem<D, T>,
    t_end: f64,
    dt: TimeStep<T>,
    cfg: &RunConfig,
    progress: &mut dyn FnMut(&StepInfo),
) -> Result<RunOutcome<D, T>, Error> {
    let mut watch = |_: &ParticleSystem<D, T>, info: &StepInfo| progress(info);
    simulate_with_observer(scheme, boundary, sys, t_end, dt, cfg, &mut watch)
}

/// [`simulate_with`] with an [`Observer`] of the system after every step
/// (a VTK series, a probe, a closure `FnMut(&ParticleSystem, &StepInfo)`);
/// an observer's error stops the run as
/// [`StepError::Output`](crate::StepError::Output).
pub fn simulate_with_observer<const D: usize, T: Real, S: Scheme<D, T>, B: BoundaryHandler<D, T>>(
    scheme: S,
    boundary: B,
    mut sys: ParticleSystem<D, T>,
    t_end: f64,
    dt: TimeStep<T>,
    cfg: &RunConfig,
    observer: &mut dyn Observer<D, T>,
) -> Result<RunOutcome<D, T>, Error> {
    /// `run_until` takes a sized observer.
    struct Forward<'a, const D: usize, T: Real>(&'a mut dyn Observer<D, T>);
    impl<const D: usize, T: Real> Observer<D, T> for Forward<'_, D, T> {
        fn observe(&mut self, sys: &ParticleSystem<D, T>, info: &StepInfo) -> Result<(), OutputError> {
            self.0.observe(sys, info)
        }
    }
    if !cfg.adaptive_h {
        sys.set_smoothing_rule(SmoothingLength::Fixed)?;
    }
    let name = scheme.name();
    let mut integ = Integrator::new(scheme, boundary, dt, &mut sys)?
        .with_execution(cfg.execution)
        .with_method(cfg.method)
        .with_energy(cfg.energy)
        .with_step_limit(cfg.max_steps.unwrap_or(u64::MAX))
        .with_stepping(cfg.stepping)?
        .with_sum_order(cfg.sum_order, &mut sys)?;
    let initial = sys.clone();
    let start = Instant::now();
    let stats = integ.run_until(&mut sys, t_end, &mut Forward(observer))?;
    let wall_s = start.elapsed().as_secs_f64();
    Ok(RunOutcome {
        initial,
        system: sys,
        steps: stats.steps,
        pair_solves: stats.pair_evaluations,
        updates: stats.particle_updates,
        evaluations: stats.evaluations,
        wall_s,
        scheme: name,
    })
}

/// Runs `sys` to `t_end` with the scheme and boundary of `cfg`, calling
/// `progress` after every step. The wall time covers the stepping only.
/// For parts of your own, [`simulate_with`]; to watch the system itself,
/// [`simulate_observed`].
pub fn simulate<const D: usize, T: Real, B: BoundaryHandler<D, T>>(
    sys: ParticleSystem<D, T>,
    boundary: B,
    t_end: f64,
    dt: TimeStep<T>,
    cfg: &RunConfig,
    progress: &mut dyn FnMut(&StepInfo),
) -> Result<RunOutcome<D, T>, Error> {
    let mut watch = |_: &ParticleSystem<D, T>, info: &StepInfo| progress(info);
    simulate_observed(sys, boundary, t_end, dt, cfg, &mut watch)
}

/// [`simulate`] with an [`Observer`] of the system after every step (a VTK
/// series, a probe of the state, a closure `FnMut(&ParticleSystem,
/// &StepInfo)`); an observer's error stops the run as
/// [`StepError::Output`](crate::StepError::Output).
pub fn simulate_observed<const D: usize, T: Real, B: BoundaryHandler<D, T>>(
    sys: ParticleSystem<D, T>,
    boundary: B,
    t_end: f64,
    dt: TimeStep<T>,
    cfg: &RunConfig,
    observer: &mut dyn Observer<D, T>,
) -> Result<RunOutcome<D, T>, Error> {
    /// The run, waiting for its scheme.
    struct Run<'a, const D: usize, T: Real, B> {
        sys: ParticleSystem<D, T>,
        boundary: B,
        t_end: f64,
        dt: TimeStep<T>,
        cfg: &'a RunConfig,
        observer: &'a mut dyn Observer<D, T>,
    }
    impl<const D: usize, T: Real, B: BoundaryHandler<D, T>> SchemeTask<D, T> for Run<'_, D, T, B> {
        type Output = RunOutcome<D, T>;
        fn run<S: Scheme<D, T>>(self, scheme: S) -> Result<RunOutcome<D, T>, Error> {
            simulate_with_observer(scheme, self.boundary, self.sys, self.t_end, self.dt, self.cfg, self.observer)
        }
    }
    with_scheme(cfg, Run { sys, boundary, t_end, dt, cfg, observer })
}

/// What to do with the scheme a [`RunConfig`] names, once [`with_scheme`]
/// has built it as a concrete type.
pub(crate) trait SchemeTask<const D: usize, T: Real> {
    /// What the task gives.
    type Output;
    /// Does the task with `scheme`.
    fn run<S: Scheme<D, T>>(self, scheme: S) -> Result<Self::Output, Error>;
}

/// Builds the scheme `cfg` names (variant, kernel, limiter, weights,
/// reconstruction, density) and hands it to `task`: one statically
/// dispatched instantiation per choice.
pub(crate) fn with_scheme<const D: usize, T: Real, W: SchemeTask<D, T>>(
    cfg: &RunConfig,
    task: W,
) -> Result<W::Output, Error> {
    fn with_kernel<const D: usize, T: Real, W: SchemeTask<D, T>, K: Kernel<D, T> + 'static>(
        cfg: &RunConfig,
        task: W,
        kernel: K,
    ) -> Result<W::Output, Error> {
        match cfg.variant {
            Variant::Sph | Variant::SphAv => {
                let mut s = StandardSph::<D, T, K>::new(kernel).with_form(cfg.sph_form);
                if cfg.variant == Variant::SphAv {
                    s = s.with_viscosity(cfg.viscosity.cast())?;
                }
                if let Some(d) = cfg.density {
                    s = s.with_density(d);
                }
                task.run(s)
            }
            Variant::Contact(l) => l.visit(WithLimiter { task, kernel, cfg }),
        }
    }
    struct WithLimiter<'a, W, K> {
        task: W,
        kernel: K,
        cfg: &'a RunConfig,
    }
    impl<const D: usize, T: Real, W: SchemeTask<D, T>, K: Kernel<D, T>> LimiterVisitor<D, T> for WithLimiter<'_, W, K> {
        type Output = Result<W::Output, Error>;
        fn visit<L: Limiter<D, T>>(self, limiter: L) -> Self::Output {
            let cfg = self.cfg;
            let s = ContactSph::new(self.kernel, ExactRiemannSolver::new(), limiter, cfg.weights.cast())?
                .with_reconstruction(cfg.reconstruction);
            let s = match cfg.density {
                Some(d) => s.with_density(d),
                None => s,
            };
            self.task.run(s)
        }
    }
    match cfg.kernel {
        KernelChoice::Quintic => with_kernel(cfg, task, Quintic),
        KernelChoice::Cubic => with_kernel(cfg, task, CubicSpline),
    }
}

/// The comparison of a shock-tube run with the exact solution.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The scene's name.
    pub case: String,
    /// The variant run.
    pub variant: Variant,
    /// Fluid particles.
    pub n: usize,
    /// Steps, pair solves, wall time and the final state.
    pub outcome: RunOutcome,
    /// L1 errors over the window (the domain inset by 10% at each end).
    pub window: ErrorNorms,
    /// L1 errors over the whole domain.
    pub whole: ErrorNorms,
    /// Total variation of the density over the window, over that of the exact solution at the same points.
    pub tv_ratio: f64,
    /// Position of the right-moving shock, where the exact solution has one.
    pub shock: Option<f64>,
}

impl ShockTube {
    /// The time step a [`StepChoice`] gives for this scene.
    pub fn time_step(&self, choice: StepChoice) -> TimeStep<f64> {
        match choice {
            StepChoice::PaperOrCfl(c) => self.paper_dt.map(TimeStep::Fixed).unwrap_or(TimeStep::Cfl(c)),
            StepChoice::Fixed(dt) => TimeStep::Fixed(dt),
            StepChoice::Cfl(c) => TimeStep::Cfl(c),
        }
    }

    /// Runs the tube with `cfg` and compares the result with the exact solution.
    pub fn run(&self, cfg: &RunConfig, progress: &mut dyn FnMut(&StepInfo)) -> Result<RunReport, Error> {
        let sys = self.build::<f64>(SmoothingLength::Adaptive { eta: self.h_factor })?;
        let boundary = cfg.boundary.handler(self.domain)?;
        let outcome = simulate(sys, boundary, self.t_end, self.time_step(cfg.time_step), cfg, progress)?;
        self.report(cfg.variant, outcome)
    }

    /// Runs the tube with a scheme of your own (and the boundary, time step
    /// and run settings of `cfg`: see [`simulate_with`]) and compares the
    /// result with the exact solution. The report's `variant` is `cfg`'s,
    /// its scheme name the scheme's own.
    pub fn run_with<S: Scheme<1>>(
        &self,
        scheme: S,
        cfg: &RunConfig,
        progress: &mut dyn FnMut(&StepInfo),
    ) -> Result<RunReport, Error> {
        let sys = self.build::<f64>(SmoothingLength::Adaptive { eta: self.h_factor })?;
        let boundary = cfg.boundary.handler(self.domain)?;
        let outcome = simulate_with(scheme, boundary, sys, self.t_end, self.time_step(cfg.time_step), cfg, progress)?;
        self.report(cfg.variant, outcome)
    }

    /// Collective: runs the tube over the ranks of `comm` with `cfg` (its
    /// boundary on the ranks' halo: dummy particles, walls and periodic
    /// ends work as in one process), rebalancing above `rebalance` (see
    /// [`simulate_distributed`](super::simulate_distributed)), and on rank 0
    /// compares the gathered result with the exact solution. Every rank
    /// calls it with the same arguments; rank 0 builds the particles. The
    /// result equals [`ShockTube::run`] with
    /// [`SumOrder::ById`](crate::SumOrder::ById) bit for bit. Rank 0 gets
    /// `Some` report, the others `None`; every rank gets the run's
    /// communication figures (their `outcome` taken into the report).
    pub fn run_distributed<C: Communicator>(
        &self,
        comm: C,
        cfg: &RunConfig,
        rebalance: f64,
        observer: &mut dyn Observer<1>,
    ) -> Result<(Option<RunReport>, super::DistributedOutcome<1>), Error> {
        let rule = SmoothingLength::Adaptive { eta: self.h_factor };
        let sys = if comm.rank() == 0 { self.build::<f64>(rule)? } else { ParticleSystem::empty(self.gas()?, rule)? };
        let halo = match cfg.boundary.handler(self.domain)? {
            AnyBoundary::None => Halo::new(comm),
            AnyBoundary::Box(b) => Halo::for_box(comm, &b)?,
        };
        let dt = self.time_step(cfg.time_step);
        let mut run = super::simulate_distributed(halo, sys, self.t_end, dt, cfg, rebalance, observer)?;
        let report = run.outcome.take().map(|outcome| self.report(cfg.variant, outcome)).transpose()?;
        Ok((report, run))
    }

    /// Scores a finished run against the exact solution.
    fn report(&self, variant: Variant, outcome: RunOutcome) -> Result<RunReport, Error> {
        let exact = self.exact()?;
        let n = outcome.system.len();
        let prof = super::profile(&outcome.system);
        let window = ErrorNorms::measure(&prof, &exact, self.t_end, self.window());
        let whole = ErrorNorms::measure(&prof, &exact, self.t_end, self.domain);
        let exact_prof: Vec<_> = prof.iter().map(|&(x, _)| (x, exact.at(x, self.t_end))).collect();
        let tv_ratio =
            total_variation(&prof, self.window(), |s| s.rho) / total_variation(&exact_prof, self.window(), |s| s.rho);
        let shock = shock_position(&prof, &exact);
        Ok(RunReport { case: self.name.clone(), variant, n, outcome, window, whole, tv_ratio, shock })
    }
}
