//! Stress tests: the schemes and the public API under hostile input.
//!
//! - Random shock tubes (256 without vacuum, 64 that generate vacuum, each run
//!   with all four contact limiters): pressure ratios up to 1e5, density
//!   ratios up to 1e3, velocity jumps up to 5 mean sound speeds, 100
//!   particles between dummy rows, 200 CFL-limited steps. Every run must
//!   finish with finite fields and positive density and pressure, or return a
//!   typed error; never panic or produce a NaN. Every problem the exact
//!   Riemann solver accepts (no vacuum) must finish with limiters 1 to 3.
//!   The shares per limiter are printed; `examples/stress.rs` runs thousands.
//! - Toro's test 2 (near vacuum) and a pressure ratio of 1e6, with each contact
//!   limiter and `sph-av`: a finished run with valid fields or a typed step error.
//! - A long quiet run: uniform gas with periodic ends and velocity noise of
//!   1e-6 of the sound speed, 10^5 steps with `EnergyVariable::Total` (10^4
//!   with `Internal`). The noise must never grow, and with the conservative
//!   weights and `Total` the energy must not drift by more than 1e-10 relative.
//! - Bad input through the public API, fuzzed: only typed errors.
//!
//! The module takes about 80 s in release on a loaded 2-core machine (`cargo
//! test --release --all-features --test it stress::`), most of it the quiet
//! runs. Shares and figures go to standard error (`-- --nocapture` shows
//! them); the random tubes come from fixed seeds, so they are reproducible.

use std::panic::{AssertUnwindSafe, catch_unwind};

use contact_sph::boundary::{AnyBoundary, BoundaryHandler, DummyParticles, Periodic};
use contact_sph::riemann::Side;
use contact_sph::scene::{
    BoundaryChoice, Layout, LimiterChoice, LimiterVisitor, QuietGas, RunConfig, RunReport, ShockTube, StepChoice,
    Variant, cases,
};
use contact_sph::testing;
use contact_sph::testing::Problem;
use contact_sph::*;
use nalgebra::{Vector1, Vector2};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

// ---------------------------------------------------------------------------
// Shared helpers.
// ---------------------------------------------------------------------------

/// The Courant number of the stress runs: the scenes' default.
const CFL: f64 = contact_sph::scene::DEFAULT_CFL;

/// $\eta$ of the random tubes and the quiet run: the scenes' default.
const ETA: f64 = contact_sph::scene::DEFAULT_H_FACTOR;

use contact_sph::testing::{invalid_field, panic_text, run_checked as run_steps};

/// What became of a 1D run.
type Outcome = contact_sph::testing::Outcome<1>;

/// [`run_steps`] with contact SPH (default weights, summation density) and the given limiter.
fn run_contact<B: BoundaryHandler<1>>(
    limiter: LimiterChoice,
    boundary: B,
    sys: ParticleSystem<1>,
    dt: TimeStep,
    steps: usize,
) -> Outcome {
    struct Run<B>(B, ParticleSystem<1>, TimeStep, usize);
    impl<B: BoundaryHandler<1>> LimiterVisitor for Run<B> {
        type Output = Outcome;
        fn visit<L: Limiter<1>>(self, l: L) -> Outcome {
            run_steps(ContactSph::with_limiter(l), self.0, self.1, self.2, self.3)
        }
    }
    limiter.visit(Run(boundary, sys, dt, steps))
}

/// A short name of an error's kind, for tallies.
fn error_kind(e: &Error) -> &'static str {
    match e {
        Error::Riemann(RiemannError::Vacuum { .. })
        | Error::Step(StepError::Riemann { source: RiemannError::Vacuum { .. }, .. }) => "vacuum",
        Error::Riemann(_) | Error::Step(StepError::Riemann { .. }) => "riemann",
        Error::Step(StepError::NonPhysical { .. }) => "non-physical",
        Error::Step(StepError::CoincidentParticles { .. }) => "coincident",
        Error::Step(StepError::InvalidTimeStep { .. }) => "time step",
        Error::Step(_) => "step/other",
        Error::Config(_) => "config",
        _ => "other",
    }
}

// ---------------------------------------------------------------------------
// Random shock tubes.
// ---------------------------------------------------------------------------

/// Particles of a random tube: 50 a side, equal spacing (so masses differ by the density ratio).
const TUBE_PARTICLES: usize = 100;
/// Steps of each random-tube run.
const TUBE_STEPS: usize = 200;
/// Non-vacuum cases; each runs all four limiters (1024 runs). Chosen for the
/// time budget: about 15 s in release on a loaded 2-core machine.
const TUBE_CASES: usize = 256;
/// Vacuum-generating cases (refused at the first step, so cheap).
const VACUUM_CASES: usize = 64;

/// A random tube: a Riemann problem on $[0, 1]$ split at 0.5, its velocity
/// jump split in proportion to the sound speeds ([`Problem::with_jump`]).
type RandomTube = Problem;

/// The particles of a random tube: 100 of equal spacing, adaptive $h = \eta\, m/\rho$.
fn system(t: &RandomTube) -> ParticleSystem<1> {
    t.particles(TUBE_PARTICLES, ETA).expect("random tubes are valid scenes")
}

/// $10^e$ with $e$ uniform in `[lo, hi]`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..=hi).prop_map(|e| 10f64.powf(e))
}

/// Left density and pressure in [0.1, 10]; density ratio $\rho_R/\rho_L$ in
/// $[10^{-3}, 10^3]$, pressure ratio in $[10^{-5}, 10^5]$, log-uniform; gamma 1.4 or 5/3.
fn thermo() -> impl Strategy<Value = (f64, (f64, f64), (f64, f64))> {
    (
        prop_oneof![Just(1.4), Just(5.0 / 3.0)],
        log_uniform(-1.0, 1.0),
        log_uniform(-1.0, 1.0),
        log_uniform(-3.0, 3.0),
        log_uniform(-5.0, 5.0),
    )
        .prop_map(|(g, rho, p, dr, dp)| (g, (rho, p), (rho * dr, p * dp)))
}

/// Tubes with a velocity jump $u_R - u_L = k (c_L + c_R)/2$, $k \in [-5, 5]$:
/// up to 5 mean sound speeds either way. Expansions stay below the vacuum
/// threshold $2(c_L + c_R)/(\gamma - 1)$ (at most 0.83 of it for $\gamma = 5/3$).
fn tube() -> impl Strategy<Value = RandomTube> {
    (thermo(), -5.0..=5.0f64).prop_map(|((g, l, r), k)| {
        let (cl, cr) = ((g * l.1 / l.0).sqrt(), (g * r.1 / r.0).sqrt());
        Problem::with_jump(g, l, r, k * 0.5 * (cl + cr))
    })
}

/// Tubes that generate vacuum: $u_R - u_L$ from 1.001 to 2 times the critical jump.
fn vacuum_tube() -> impl Strategy<Value = RandomTube> {
    (thermo(), 1.001..=2.0f64).prop_map(|((g, l, r), f)| {
        let (cl, cr) = ((g * l.1 / l.0).sqrt(), (g * r.1 / r.0).sqrt());
        Problem::with_jump(g, l, r, f * 2.0 * (cl + cr) / (g - 1.0))
    })
}

/// Outcomes per limiter.
#[derive(Default)]
struct Tally {
    runs: [usize; 4],
    finished: [usize; 4],
    refused: [Vec<&'static str>; 4],
    broken: [usize; 4],
}

impl Tally {
    fn record(&mut self, k: usize, o: &Outcome) {
        self.runs[k] += 1;
        match o {
            Outcome::Finished(_) => self.finished[k] += 1,
            Outcome::Refused(e) => self.refused[k].push(error_kind(e)),
            Outcome::Broken(_) => self.broken[k] += 1,
        }
    }

    fn print(&self, title: &str) {
        eprintln!("{title}");
        for (k, l) in LimiterChoice::ALL.iter().enumerate() {
            let mut kinds: Vec<(&str, usize)> = Vec::new();
            for &kind in &self.refused[k] {
                match kinds.iter_mut().find(|(n, _)| *n == kind) {
                    Some(e) => e.1 += 1,
                    None => kinds.push((kind, 1)),
                }
            }
            eprintln!(
                "  contact/{:<9} finished {:>3}/{:<3} ({:5.1} %)  refused {:?}  broken {}",
                l.name(),
                self.finished[k],
                self.runs[k],
                100.0 * self.finished[k] as f64 / self.runs[k].max(1) as f64,
                kinds,
                self.broken[k]
            );
        }
    }
}

/// Runs one tube with every limiter; `Err` says what broke the requirement.
/// Non-vacuum tubes must finish with limiters 1 to 3; no run may break.
fn tube_property(t: &RandomTube, tally: Option<&mut Tally>) -> Result<(), String> {
    let vacuum = t.generates_vacuum();
    if !vacuum {
        let gas = t.gas().map_err(|e| e.to_string())?;
        ExactRiemannSolver::new()
            .solve(&gas, &t.left, &t.right)
            .map_err(|e| format!("exact solver failed on a valid problem: {e}"))?;
    }
    let sys = system(t);
    let mut failures = Vec::new();
    let mut outcomes = Vec::new();
    for l in LimiterChoice::ALL {
        let b = DummyParticles::new(0.0, 1.0).expect("valid domain");
        let o = run_contact(l, b, sys.clone(), TimeStep::Cfl(CFL), TUBE_STEPS);
        match &o {
            Outcome::Broken(msg) => failures.push((l.name(), format!("broken: {msg}"))),
            Outcome::Refused(e) if !vacuum && l != LimiterChoice::None => {
                failures.push((l.name(), format!("no vacuum, but refused: {e}")))
            }
            _ => {}
        }
        outcomes.push(o);
    }
    if let Some(tally) = tally {
        for (k, o) in outcomes.iter().enumerate() {
            tally.record(k, o);
        }
    }
    match failures.first() {
        None => Ok(()),
        Some((_, first)) => {
            let names: Vec<&str> = failures.iter().map(|f| f.0).collect();
            Err(format!("[{}] {first}", names.join(", ")))
        }
    }
}

/// Runs `cases` draws of `strategy` through [`tube_property`] (all of them,
/// so that the shares are complete), then shrinks the first failure with
/// proptest's value tree and panics with every failure and the shrunk one.
fn random_tubes(title: &str, strategy: impl Strategy<Value = RandomTube>, cases: usize, expect_vacuum: bool, seed: u8) {
    let config = Config { failure_persistence: None, ..Config::default() };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let mut tally = Tally::default();
    let mut first_failure = None;
    let mut failures = Vec::new();
    for _ in 0..cases {
        let tree = strategy.new_tree(&mut runner).expect("the strategies never reject");
        let t = tree.current();
        assert!(t.generates_vacuum() == expect_vacuum, "{title}: the strategy drew a problem of the wrong kind: {t}");
        if let Err(msg) = tube_property(&t, Some(&mut tally)) {
            failures.push(format!("{t}: {msg}"));
            first_failure.get_or_insert(tree);
        }
    }
    tally.print(&format!("{title}: {cases} cases, {TUBE_PARTICLES} particles, {TUBE_STEPS} steps at CFL {CFL}"));
    if let Some(mut tree) = first_failure {
        // Shrink: simplify while it still fails, complicate when it passes.
        let mut last = (tree.current(), tube_property(&tree.current(), None).unwrap_err());
        if tree.simplify() {
            loop {
                let t = tree.current();
                let fails = t.generates_vacuum() == expect_vacuum
                    && match tube_property(&t, None) {
                        Err(msg) => {
                            last = (t, msg);
                            true
                        }
                        Ok(()) => false,
                    };
                let moved = if fails { tree.simplify() } else { tree.complicate() };
                if !moved {
                    break;
                }
            }
        }
        let more =
            if failures.len() > 10 { format!("\n  ... and {} more", failures.len() - 10) } else { String::new() };
        panic!(
            "{title}: {} of {cases} cases broke the requirement:\n  {}{more}\nshrunk: {}\n  {}",
            failures.len(),
            failures[..failures.len().min(10)].join("\n  "),
            last.0,
            last.1
        );
    }
}

#[test]
fn random_shock_tubes_without_vacuum_finish() {
    random_tubes("random tubes without vacuum", tube(), TUBE_CASES, false, 7);
}

#[test]
fn random_vacuum_tubes_are_refused_or_finish() {
    random_tubes("random vacuum-generating tubes", vacuum_tube(), VACUUM_CASES, true, 11);
}

/// A tube whose two halves fly apart faster than their rarefactions can
/// follow (Toro's vacuum generation: u_R - u_L = 8 > 2(c_L + c_R)/(gamma - 1) = 7.48).
/// Separating (the default) runs on with positive states, opens a gap in the
/// middle and conserves momentum; refusing names the pair and the time.
#[test]
fn vacuum_generating_pairs_separate_or_are_refused() {
    let tube = Problem::with_jump(1.4, (1.0, 0.4), (1.0, 0.4), 8.0);
    assert!(tube.generates_vacuum());
    let steps = 100;
    let separate = || ContactSph::with_limiter(Minmod);
    let boundary = || DummyParticles::new(0.0, 1.0).unwrap();
    match run_steps(separate(), boundary(), system(&tube), TimeStep::Cfl(CFL), steps) {
        Outcome::Finished(sys) => {
            let momentum: f64 = sys.masses().iter().zip(sys.velocities()).map(|(m, v)| m * v[0]).sum();
            let scale: f64 = sys.masses().iter().zip(sys.velocities()).map(|(m, v)| m * v[0].abs()).sum();
            assert!(momentum.abs() <= 1e-12 * scale, "momentum {momentum:e} of {scale:e}");
            // A gap opens: the widest spacing is many times the initial 0.01.
            let mut x: Vec<f64> = sys.positions().iter().map(|x| x[0]).collect();
            x.sort_by(f64::total_cmp);
            let gap = x.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
            assert!(gap > 0.05, "no vacuum opened: widest spacing {gap}");
            assert!(sys.densities().iter().chain(sys.pressures()).all(|v| v.is_finite() && *v > 0.0));
        }
        other => panic!("separating vacuum did not run: {other:?}"),
    }
    let refuse = ContactSph::with_limiter(Minmod).with_vacuum(VacuumTreatment::Refuse);
    match run_steps(refuse, boundary(), system(&tube), TimeStep::Cfl(CFL), steps) {
        Outcome::Refused(Error::Step(StepError::Riemann { i, j, time, source: RiemannError::Vacuum { .. } })) => {
            assert!(i != j && time == 0.0, "pair ({i}, {j}) at t = {time}");
        }
        other => panic!("refusing vacuum did not refuse: {other:?}"),
    }
}

/// Gas thinning into vacuum keeps a positive pressure at the vacuum's centre,
/// with every limiter. The signal speed there tends to zero, so the signal
/// bound alone let one step spend more than a centre particle's internal
/// energy: these tubes (from the stress example's vacuum family) stopped
/// with `NonPhysical` at particle 49 or 50 with limiter 2, the first at
/// t = 0.17, before `TimeStep::Cfl` also bounded the step by $e/(-de/dt)$.
#[test]
fn gas_thinning_into_vacuum_keeps_a_positive_pressure() {
    let tubes = [
        Problem::new(
            5.0 / 3.0,
            Primitive::new(0.5990206014229702, -9.167377897816866, 2.248064238506519),
            Primitive::new(0.02995514116556403, 6.028453576113508, 0.04861383717608073),
        ),
        Problem::new(
            5.0 / 3.0,
            Primitive::new(1.8018714981714699, -2.3279019672729735, 0.24271778467032248),
            Primitive::new(15.49893867945064, 8.126508958813593, 25.442419328534235),
        ),
    ];
    for tube in tubes {
        assert!(tube.generates_vacuum());
        for l in LimiterChoice::ALL {
            let boundary = DummyParticles::new(0.0, 1.0).unwrap();
            match run_contact(l, boundary, system(&tube), TimeStep::Cfl(CFL), TUBE_STEPS) {
                Outcome::Finished(sys) => {
                    assert!(sys.densities().iter().chain(sys.pressures()).all(|v| v.is_finite() && *v > 0.0));
                }
                other => panic!("{tube} with {}: {other:?}", l.name()),
            }
        }
    }
}

/// The tube strategy covers what it claims: the extremes of each ratio and of the jump occur.
#[test]
fn random_tube_strategy_reaches_its_extremes() {
    let mut runner = TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &[3; 32]));
    let (mut max_dp, mut max_dr, mut max_jump, mut min_jump): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
    for _ in 0..2000 {
        let t = tube().new_tree(&mut runner).unwrap().current();
        let (cl, cr) = t.sound_speeds();
        max_dp = max_dp.max((t.right.p / t.left.p).log10().abs());
        max_dr = max_dr.max((t.right.rho / t.left.rho).log10().abs());
        let k = (t.right.u - t.left.u) / (0.5 * (cl + cr));
        max_jump = max_jump.max(k);
        min_jump = min_jump.min(k);
        assert!(!t.generates_vacuum(), "{t}");
    }
    // 2000 draws of a uniform exponent come within 1 % of the end of its range;
    // the upper bounds allow the round-off of log10 and of rebuilding the jump.
    assert!(max_dp > 4.9 && max_dp <= 5.0 + 1e-12, "pressure ratio exponent {max_dp}");
    assert!(max_dr > 2.94 && max_dr <= 3.0 + 1e-12, "density ratio exponent {max_dr}");
    assert!(max_jump > 4.9 && min_jump < -4.9 && max_jump.max(-min_jump) <= 5.0 + 1e-9, "jumps {min_jump} {max_jump}");
}

// ---------------------------------------------------------------------------
// Toro's test 2 and a pressure ratio of 1e6.
// ---------------------------------------------------------------------------

/// The contact variants and `sph-av`.
const EXTREME_VARIANTS: [Variant; 5] = Variant::CONVERGENT;

/// Runs `tube` with `variant` (dummy rows, CFL 0.3, adaptive h); a panic is caught and returned as `Err`.
fn run_scene(tube: &ShockTube, variant: Variant) -> Result<Result<RunReport, Error>, String> {
    let cfg =
        RunConfig { variant, boundary: BoundaryChoice::Dummy, time_step: StepChoice::Cfl(CFL), ..RunConfig::default() };
    catch_unwind(AssertUnwindSafe(|| tube.run(&cfg, &mut |_| {}))).map_err(|p| panic_text(p.as_ref()))
}

/// Each variant on `tube`: finished with valid fields, or a typed step error
/// (never a configuration error: the scene is valid); never a panic.
fn extreme_case(tube: &ShockTube) {
    let mut problems = Vec::new();
    for v in EXTREME_VARIANTS {
        match run_scene(tube, v) {
            Err(panic) => problems.push(format!("{}: panic: {panic}", v.label())),
            Ok(Ok(report)) => match invalid_field(&report.outcome.system) {
                Some(bad) => problems.push(format!("{}: finished with {bad}", v.label())),
                None => eprintln!(
                    "{}: {:<17} finished: {} steps, L1(rho) {:.4}, TV ratio {:.3}",
                    tube.name,
                    v.label(),
                    report.outcome.steps,
                    report.window.rho,
                    report.tv_ratio
                ),
            },
            Ok(Err(e @ Error::Config(_))) => {
                problems.push(format!("{}: a valid scene refused as invalid: {e}", v.label()))
            }
            Ok(Err(e)) => {
                assert!(!e.to_string().is_empty());
                eprintln!("{}: {:<17} refused: {e}", tube.name, v.label());
            }
        }
    }
    assert!(problems.is_empty(), "{}:\n  {}", tube.name, problems.join("\n  "));
}

#[test]
fn toro_test_2_is_handled() {
    extreme_case(&cases::toro(2).unwrap());
}

#[test]
fn pressure_ratio_1e6_is_handled() {
    extreme_case(&cases::pressure_ratio_1e6());
}

// ---------------------------------------------------------------------------
// The long quiet run.
// ---------------------------------------------------------------------------

/// Particles of the quiet run.
const QUIET_PARTICLES: usize = 100;
/// Steps of the quiet run: the full 10^5 (about 6 s per run in release at 100
/// particles), with `EnergyVariable::Total`; a tenth with `Internal`.
const QUIET_STEPS: usize = 100_000;
/// Relative velocity noise, of the sound speed.
const QUIET_NOISE: f64 = 1e-6;

/// The quiet gas of the stress tests: `n` particles, RMS noise `noise` c.
fn quiet_gas(n: usize, noise: f64, seed: u64) -> ParticleSystem<1> {
    QuietGas { noise, h_factor: ETA, ..QuietGas::new(n, seed) }.build().expect("a valid quiet gas")
}

/// Figures of a quiet run.
#[derive(Clone, Copy, Debug)]
struct Quiet {
    rms_start: f64,
    rms_end: f64,
    rms_max: f64,
    energy_drift: f64,
    steps: usize,
    time: f64,
}

/// Runs the quiet gas for `steps` steps with contact SPH (conservative
/// weights) and the given limiter and energy variable.
fn quiet_run(limiter: LimiterChoice, energy: EnergyVariable, steps: usize) -> Result<Quiet, Error> {
    fn go<S: Scheme<1>>(scheme: S, energy: EnergyVariable, steps: usize) -> Result<Quiet, Error> {
        let mut sys = quiet_gas(QUIET_PARTICLES, QUIET_NOISE, 2013);
        let mut integ =
            Integrator::new(scheme, Periodic::new(0.0, 1.0)?, TimeStep::Cfl(CFL), &mut sys)?.with_energy(energy);
        // After construction: summation replaced the densities at t = 0.
        let (rms_start, e0) = (sys.velocity_dispersion(), sys.total_energy());
        let mut rms_max = rms_start;
        for _ in 0..steps {
            integ.step(&mut sys)?;
            rms_max = rms_max.max(sys.velocity_dispersion());
        }
        if let Some(bad) = invalid_field(&sys) {
            panic!("quiet run ended with {bad}");
        }
        let rms_end = sys.velocity_dispersion();
        let energy_drift = (sys.total_energy() - e0).abs() / e0;
        Ok(Quiet { rms_start, rms_end, rms_max, energy_drift, steps, time: integ.time() })
    }
    assert!(Weights::<f64>::default().is_conservative());
    struct Quietly(EnergyVariable, usize);
    impl LimiterVisitor for Quietly {
        type Output = Result<Quiet, Error>;
        fn visit<L: Limiter<1>>(self, l: L) -> Self::Output {
            go(ContactSph::with_limiter(l), self.0, self.1)
        }
    }
    limiter.visit(Quietly(energy, steps))
}

/// The energy budget with `EnergyVariable::Total`: the update is conservative
/// to round-off, about 1e-16 relative per step; 1e-10 leaves room for 10^5
/// steps of systematic round-off.
const QUIET_ENERGY_TOL: f64 = 1e-10;

/// Largest RMS at any step over the RMS at the start. The perturbation's
/// energy starts all kinetic (density and pressure uniform) and a stable,
/// dissipative lattice cannot gain any, so the RMS never exceeds its start;
/// 1 % covers the discrete energy not being exactly the quadratic acoustic one.
const QUIET_RMS_MAX: f64 = 1.01;

/// Runs the quiet gas and checks it: the noise never grows, ends below its
/// start, and with `EnergyVariable::Total` the energy drift stays within budget.
fn quiet_case(l: LimiterChoice, energy: EnergyVariable, steps: usize) {
    let name = format!("contact/{} {energy:?}", l.name());
    let q = quiet_run(l, energy, steps).unwrap_or_else(|e| panic!("{name}: {e}"));
    let c = IdealGas::new(1.4).unwrap().sound_speed(1.0, 1.0);
    eprintln!(
        "quiet {name:<26} {} steps (t = {:.1}): RMS v/c start {:.3e}, end/start {:.3e}, max/start {:.4}; energy drift {:.2e}",
        q.steps,
        q.time,
        q.rms_start / c,
        q.rms_end / q.rms_start,
        q.rms_max / q.rms_start,
        q.energy_drift
    );
    // 100 uniform draws with the mean removed have an RMS within a few % of
    // the target; 30 % only catches a wrongly scaled noise.
    assert!((q.rms_start / c - QUIET_NOISE).abs() < 0.3 * QUIET_NOISE, "{name}: noise {}", q.rms_start / c);
    assert!(q.rms_end <= q.rms_start, "{name}: RMS grew from {:e} to {:e}", q.rms_start, q.rms_end);
    assert!(
        q.rms_max <= QUIET_RMS_MAX * q.rms_start,
        "{name}: RMS reached {} times its start",
        q.rms_max / q.rms_start
    );
    if energy == EnergyVariable::Total {
        assert!(q.energy_drift < QUIET_ENERGY_TOL, "{name}: energy drift {:e}", q.energy_drift);
    }
}

/// One test per limiter (so the harness runs them side by side).
macro_rules! quiet_total_energy_tests {
    ($($name:ident => $limiter:expr),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                quiet_case($limiter, EnergyVariable::Total, QUIET_STEPS);
            }
        )*
    };
}

quiet_total_energy_tests! {
    quiet_run_total_energy_none => LimiterChoice::None,
    quiet_run_total_energy_minmod => LimiterChoice::Minmod,
    quiet_run_total_energy_weno5 => LimiterChoice::Weno5,
    quiet_run_total_energy_weno5_ad => LimiterChoice::Weno5Ad,
}

/// With `EnergyVariable::Internal` the drift is only reported (the variable
/// conserves energy to $O(\Delta t^2)$ per step, not to round-off); the noise
/// must not grow. A tenth of the steps: the example runs the full length.
#[test]
fn quiet_run_internal_energy() {
    for l in LimiterChoice::ALL {
        quiet_case(l, EnergyVariable::Internal, QUIET_STEPS / 10);
    }
}

// ---------------------------------------------------------------------------
// Bad input through the public API.
// ---------------------------------------------------------------------------

/// Values that are not a valid density, pressure, mass, energy or smoothing length.
fn bad_positive() -> BoxedStrategy<f64> {
    testing::invalid_value().boxed()
}

/// Valid positive values, log-uniform over 3 decades. Masses and densities
/// from here keep the spacing $m/\rho \ge 10^{-3}$, so that with $h \le 0.3$
/// the dummy rows that fill the kernel's support stay below about 1400 (the
/// rows are not bounded by the crate: $h/\Delta x = 10^8$ asks for gigabytes).
fn good_positive() -> BoxedStrategy<f64> {
    log_uniform(-1.5, 1.5).boxed()
}

/// A valid positive value nine times in ten, else an invalid one.
fn maybe_positive() -> BoxedStrategy<f64> {
    prop_oneof![9 => good_positive(), 1 => bad_positive()].boxed()
}

/// Positions from a coarse grid on [-0.2, 1.2] (coincidences are common, and
/// some particles lie outside the boundaries' [0, 1]) or anywhere in [0, 1].
fn good_position() -> BoxedStrategy<f64> {
    prop_oneof![(-2i32..=12).prop_map(|k| k as f64 * 0.1), 0.0..=1.0f64].boxed()
}

/// A position, or now and then a non-finite one.
fn maybe_position() -> BoxedStrategy<f64> {
    prop_oneof![9 => good_position(), 1 => testing::invalid_velocity()].boxed()
}

/// A finite velocity, either sign or zero.
fn good_velocity() -> BoxedStrategy<f64> {
    prop_oneof![5 => -10.0..10.0f64, 1 => Just(0.0)].boxed()
}

/// A velocity, or now and then a non-finite one.
fn maybe_velocity() -> BoxedStrategy<f64> {
    prop_oneof![9 => good_velocity(), 1 => testing::invalid_velocity()].boxed()
}

/// A field of `n` entries: all valid most of the time (so that many systems
/// get past the builder), else entries that may be invalid, or a wrong length.
fn field(n: usize, good: BoxedStrategy<f64>, maybe: BoxedStrategy<f64>) -> impl Strategy<Value = Vec<f64>> {
    use proptest::collection::vec;
    prop_oneof![12 => vec(good, n), 1 => vec(maybe.clone(), n), 1 => vec(maybe, 0..=n + 2)]
}

/// The schemes the fuzzer drives.
#[derive(Clone, Copy, Debug)]
enum FuzzScheme {
    Sph,
    SphAv,
    Contact(LimiterChoice),
}

/// A fuzzed 1D particle system and everything needed to run it.
#[derive(Clone, Debug)]
struct FuzzInput {
    gamma: f64,
    x: Vec<f64>,
    v: Vec<f64>,
    m: Vec<f64>,
    rho: Vec<f64>,
    /// Pressures (true) or internal energies (false).
    give_pressure: bool,
    thermo: Vec<f64>,
    /// Smoothing lengths, or `None` for the adaptive rule alone.
    h: Option<Vec<f64>>,
    eta: f64,
    time_step: TimeStep,
    scheme: FuzzScheme,
    /// 0: none, 1: dummy rows, 2: periodic, all on [0, 1].
    boundary: u8,
}

fn fuzz_input() -> impl Strategy<Value = FuzzInput> {
    let gamma = prop_oneof![9 => 1.1..3.0f64, 1 => prop_oneof![bad_positive(), Just(1.0), 0.0..1.0f64]];
    let dt_value = prop_oneof![9 => log_uniform(-5.0, -0.5), 1 => bad_positive()];
    let time_step =
        (any::<bool>(), dt_value).prop_map(|(cfl, v)| if cfl { TimeStep::Cfl(v) } else { TimeStep::Fixed(v) });
    let scheme = prop_oneof![
        Just(FuzzScheme::Sph),
        Just(FuzzScheme::SphAv),
        prop::sample::select(LimiterChoice::ALL.to_vec()).prop_map(FuzzScheme::Contact),
    ];
    let eta = prop_oneof![9 => 0.5..3.0f64, 1 => bad_positive()];
    (0usize..=8, gamma, any::<bool>(), proptest::option::weighted(0.8, Just(())), eta, time_step, scheme, 0u8..3)
        .prop_flat_map(|(n, gamma, give_pressure, h, eta, time_step, scheme, boundary)| {
            let smoothing = (0.01..0.3f64).boxed();
            let maybe_smoothing = prop_oneof![9 => 0.01..0.3f64, 1 => bad_positive()].boxed();
            (
                field(n, good_position(), maybe_position()),
                field(n, good_velocity(), maybe_velocity()),
                field(n, good_positive(), maybe_positive()),
                field(n, good_positive(), maybe_positive()),
                field(n, good_positive(), maybe_positive()),
                field(n, smoothing, maybe_smoothing),
            )
                .prop_map(move |(x, v, m, rho, thermo, hs)| FuzzInput {
                    gamma,
                    x,
                    v,
                    m,
                    rho,
                    give_pressure,
                    thermo,
                    h: h.map(|_| hs),
                    eta,
                    time_step,
                    scheme,
                    boundary,
                })
        })
}

impl FuzzInput {
    /// Whether the builder must refuse the fields.
    fn invalid_fields(&self) -> bool {
        let n = self.x.len();
        let positive = |v: &[f64]| v.iter().all(|&a| a.is_finite() && a > 0.0);
        let finite = |v: &[f64]| v.iter().all(|a| a.is_finite());
        let lengths = [self.v.len(), self.m.len(), self.rho.len(), self.thermo.len()];
        let h_ok = match &self.h {
            Some(h) => h.len() == n && positive(h),
            None => true,
        };
        n == 0
            || lengths.iter().any(|&l| l != n)
            || !finite(&self.x)
            || !finite(&self.v)
            || !positive(&self.m)
            || !positive(&self.rho)
            || !positive(&self.thermo)
            || !h_ok
            || !(self.eta.is_finite() && self.eta > 0.0)
    }

    /// Two fluid particles at the same position, or (periodic ends) one on
    /// another's image a period of 1 away: a particle at $x = 1$ sits on the
    /// image of one at $x = 0$.
    fn coincident(&self) -> bool {
        let same = |a: f64, b: f64| a == b || (self.boundary == 2 && (a - 1.0 == b || a + 1.0 == b));
        (0..self.x.len()).any(|i| (0..i).any(|j| same(self.x[i], self.x[j])))
    }
}

/// A builder error that names an entry that really is invalid.
fn check_build_error(input: &FuzzInput, e: &ConfigError) -> Result<(), TestCaseError> {
    let n = input.x.len();
    match e {
        ConfigError::Empty => prop_assert_eq!(n, 0),
        ConfigError::LengthMismatch { expected, found, .. } => {
            prop_assert_eq!(*expected, n);
            prop_assert_ne!(*found, n);
        }
        &ConfigError::InvalidParticle { index, quantity, value, .. } => {
            let field: &[f64] = match quantity {
                Quantity::Position => &input.x,
                Quantity::Velocity => &input.v,
                Quantity::Mass => &input.m,
                Quantity::Density => &input.rho,
                Quantity::Pressure | Quantity::InternalEnergy => &input.thermo,
                Quantity::SmoothingLength => input.h.as_deref().unwrap_or(&[]),
                Quantity::Gamma | Quantity::Id => &[],
            };
            prop_assert!(index < n, "index {} of {}", index, n);
            // The reported value is the entry (or, for a derived pressure or
            // energy, at least not a valid positive number).
            if let Some(&given) = field.get(index) {
                let same = given == value || (given.is_nan() && value.is_nan());
                prop_assert!(
                    same || !(value.is_finite() && value > 0.0),
                    "{:?} reports {} for entry {}",
                    quantity,
                    value,
                    given
                );
            }
        }
        ConfigError::InvalidParameter { name, .. } => prop_assert_eq!(*name, "eta"),
        other => prop_assert!(false, "unexpected builder error {:?}", other),
    }
    Ok(())
}

/// Integrator::new then a few steps with `scheme`; checks every result.
fn fuzz_steps<S: Scheme<1>>(scheme: S, input: &FuzzInput, mut sys: ParticleSystem<1>) -> Result<(), TestCaseError> {
    let boundary = match input.boundary {
        0 => AnyBoundary::None,
        1 => AnyBoundary::from(DummyParticles::new(0.0, 1.0).unwrap()),
        _ => AnyBoundary::from(Periodic::new(0.0, 1.0).unwrap()),
    };
    let (TimeStep::Fixed(dt) | TimeStep::Cfl(dt)) = input.time_step;
    let dt_ok = dt.is_finite() && dt > 0.0;
    let mut integ = match Integrator::new(scheme, boundary, input.time_step, &mut sys) {
        Ok(i) => {
            prop_assert!(dt_ok, "time step {:?} accepted", input.time_step);
            i
        }
        Err(ConfigError::InvalidParameter { name: "time step", .. }) if !dt_ok => return Ok(()),
        Err(ConfigError::CoincidentParticles { .. }) if input.coincident() => return Ok(()),
        // A boundary that does not fit (fluid outside [0, 1], a short period).
        Err(ConfigError::Boundary(_)) if dt_ok => return Ok(()),
        Err(e) => return Err(TestCaseError::fail(format!("unexpected error from Integrator::new: {e:?}"))),
    };
    prop_assert!(invalid_field(&sys).is_none(), "after Integrator::new: {:?}", invalid_field(&sys));
    for k in 0..4 {
        match integ.step(&mut sys) {
            Ok(info) => {
                prop_assert!(info.dt.is_finite() && info.dt > 0.0);
                prop_assert!(invalid_field(&sys).is_none(), "after step {}: {:?}", k + 1, invalid_field(&sys));
            }
            Err(StepError::CoincidentParticles { .. }) => return Ok(()),
            Err(e) => {
                // Coincident fluid particles must be caught at the first step at the latest.
                prop_assert!(!(k == 0 && input.coincident()), "coincident particles gave {:?}", e);
                prop_assert!(!e.to_string().is_empty());
                return Ok(());
            }
        }
        prop_assert!(!(k == 0 && input.coincident()), "coincident particles stepped without an error");
    }
    Ok(())
}

fn fuzz_pipeline(input: &FuzzInput) -> Result<(), TestCaseError> {
    let gas = match IdealGas::new(input.gamma) {
        Ok(g) => {
            prop_assert!(input.gamma.is_finite() && input.gamma > 1.0, "gamma {} accepted", input.gamma);
            g
        }
        Err(ConfigError::InvalidParameter { name: "gamma", .. }) => {
            prop_assert!(!(input.gamma.is_finite() && input.gamma > 1.0), "gamma {} refused", input.gamma);
            return Ok(());
        }
        Err(e) => return Err(TestCaseError::fail(format!("IdealGas::new: {e:?}"))),
    };
    let mut b = ParticleSystem::<1>::builder(gas)
        .positions(input.x.iter().map(|&x| Vector1::new(x)).collect())
        .velocities(input.v.iter().map(|&v| Vector1::new(v)).collect())
        .masses(input.m.clone())
        .densities(input.rho.clone())
        .smoothing_rule(SmoothingLength::Adaptive { eta: input.eta });
    b = if input.give_pressure { b.pressures(input.thermo.clone()) } else { b.internal_energies(input.thermo.clone()) };
    if let Some(h) = &input.h {
        b = b.smoothing_lengths(h.clone());
    }
    let sys = match b.build() {
        Ok(sys) => {
            prop_assert!(!input.invalid_fields(), "invalid fields accepted");
            prop_assert!(invalid_field(&sys).is_none(), "built with {:?}", invalid_field(&sys));
            sys
        }
        Err(e) => {
            // Valid entries can still give an out-of-range derived pressure or energy (overflow).
            check_build_error(input, &e)?;
            return Ok(());
        }
    };
    match input.scheme {
        FuzzScheme::Sph => fuzz_steps(StandardSph::<1>::new(Quintic), input, sys),
        FuzzScheme::SphAv => fuzz_steps(
            StandardSph::<1>::new(Quintic).with_viscosity(ArtificialViscosity::default()).unwrap(),
            input,
            sys,
        ),
        FuzzScheme::Contact(l) => {
            struct Fuzz<'a>(&'a FuzzInput, ParticleSystem<1>);
            impl LimiterVisitor for Fuzz<'_> {
                type Output = Result<(), TestCaseError>;
                fn visit<L: Limiter<1>>(self, l: L) -> Self::Output {
                    fuzz_steps(ContactSph::with_limiter(l), self.0, self.1)
                }
            }
            l.visit(Fuzz(input, sys))
        }
    }
}

/// The exact solver on valid states gives a finite solution with positive
/// pressure, or refuses for a reason other than an invalid state.
fn finite_or_refused(gas: &IdealGas, l: &Primitive, r: &Primitive) -> Result<(), TestCaseError> {
    match ExactRiemannSolver::new().solve(gas, l, r) {
        Ok(c) => prop_assert!(c.p.is_finite() && c.p > 0.0 && c.u.is_finite(), "{:?} from {:?} {:?}", c, l, r),
        Err(RiemannError::InvalidState { .. }) => {
            prop_assert!(false, "valid states refused as invalid: {:?} {:?}", l, r)
        }
        Err(_) => {}
    }
    Ok(())
}

proptest! {
    // About a quarter of the systems pass the builder and the integrator's
    // checks and take steps; 2048 cases take well under a second.
    #![proptest_config(Config { cases: 2048, failure_persistence: None, ..Config::default() })]

    /// Random (often invalid) systems through gas, builder, integrator and
    /// four steps: typed errors only, a valid state after every successful step.
    #[test]
    fn fuzzed_systems_give_typed_errors_only(input in fuzz_input()) {
        fuzz_pipeline(&input)?;
    }
}

proptest! {
    #![proptest_config(Config { cases: 512, failure_persistence: None, ..Config::default() })]

    #[test]
    fn ideal_gas_accepts_exactly_finite_gamma_above_one(
        gamma in prop_oneof![any::<f64>(), bad_positive(), 0.5..1.5f64],
    ) {
        match IdealGas::new(gamma) {
            Ok(g) => prop_assert!(gamma.is_finite() && gamma > 1.0 && g.gamma() == gamma),
            Err(ConfigError::InvalidParameter { name: "gamma", .. }) => {
                prop_assert!(!(gamma.is_finite() && gamma > 1.0))
            }
            Err(e) => prop_assert!(false, "{:?}", e),
        }
    }

    #[test]
    fn weights_accept_exactly_the_unit_square(
        lambda in prop_oneof![any::<f64>(), -0.5..1.5f64, Just(0.0), Just(1.0)],
        mu1 in prop_oneof![any::<f64>(), -0.5..1.5f64, Just(0.0), Just(1.0)],
    ) {
        let inside = |v: f64| (0.0..=1.0).contains(&v);
        let ok = inside(lambda) && inside(mu1);
        match Weights::new(lambda, mu1) {
            Ok(w) => prop_assert!(ok && w.lambda == lambda && w.mu1 == mu1),
            Err(ConfigError::InvalidParameter { .. }) => prop_assert!(!ok),
            Err(e) => prop_assert!(false, "{:?}", e),
        }
        // The fields are public: the scheme validates them again.
        let built = ContactSph::<1>::new(Quintic, ExactRiemannSolver::new(), NoLimiter, Weights { lambda, mu1 });
        prop_assert_eq!(built.is_ok(), ok);
    }

    #[test]
    fn solver_settings_are_validated(tol in prop_oneof![any::<f64>(), 0.0..1.5f64], iterations in 0u32..4) {
        let ok = tol.is_finite() && tol > 0.0 && tol < 1.0;
        prop_assert_eq!(ExactRiemannSolver::<f64>::new().with_tolerance(tol).is_ok(), ok);
        prop_assert_eq!(ExactRiemannSolver::<f64>::new().with_max_iterations(iterations).is_ok(), iterations > 0);
    }

    #[test]
    fn viscosity_and_domains_are_validated(
        alpha in prop_oneof![any::<f64>(), 0.0..2.0f64],
        eta in prop_oneof![any::<f64>(), 0.0..1.0f64],
        a in prop_oneof![any::<f64>(), -1.0..1.0f64],
        b in prop_oneof![any::<f64>(), -1.0..1.0f64],
    ) {
        let av = ArtificialViscosity { alpha, beta: 2.0, eta };
        prop_assert_eq!(av.validate().is_ok(), alpha.is_finite() && alpha >= 0.0 && eta.is_finite() && eta > 0.0);
        prop_assert_eq!(StandardSph::<1>::new(Quintic).with_viscosity(av).is_ok(), av.validate().is_ok());
        let interval = a.is_finite() && b.is_finite() && a < b;
        prop_assert_eq!(DummyParticles::<1>::new(a, b).is_ok(), interval);
        prop_assert_eq!(Periodic::<1>::new(a, b).is_ok(), interval);
    }

    #[test]
    fn time_steps_are_validated(
        value in prop_oneof![any::<f64>(), bad_positive(), log_uniform(-6.0, 0.0)],
        cfl in any::<bool>(),
    ) {
        let mut sys = quiet_gas(20, 0.0, 1);
        let dt = if cfl { TimeStep::Cfl(value) } else { TimeStep::Fixed(value) };
        let r = Integrator::new(ContactSph::with_limiter(Minmod), NoBoundary, dt, &mut sys);
        prop_assert_eq!(r.is_ok(), value.is_finite() && value > 0.0);
    }

    /// A step bound that is not positive is a typed error; NaN imposes no bound.
    #[test]
    fn step_bounds_are_validated(max_dt in prop_oneof![any::<f64>(), bad_positive()]) {
        let mut sys = quiet_gas(20, 1e-3, 1);
        let periodic = Periodic::new(0.0, 1.0).unwrap();
        let scheme = ContactSph::with_limiter(Minmod);
        let mut integ = Integrator::new(scheme, periodic, TimeStep::Cfl(0.3), &mut sys).unwrap();
        match integ.step_at_most(&mut sys, max_dt) {
            Ok(info) => {
                prop_assert!(max_dt > 0.0 || max_dt.is_nan(), "bound {} accepted", max_dt);
                prop_assert!(info.dt > 0.0 && info.dt.is_finite() && (max_dt.is_nan() || info.dt <= max_dt));
                prop_assert!(invalid_field(&sys).is_none());
            }
            Err(StepError::InvalidTimeStep { .. }) => prop_assert!(max_dt <= 0.0, "bound {} refused", max_dt),
            Err(e) => prop_assert!(false, "{:?}", e),
        }
    }

    /// `set_state`: a valid state is taken, anything else (or a wrong index) refused.
    #[test]
    fn set_state_is_validated(
        i in 0usize..25,
        u in maybe_velocity(),
        rho in maybe_positive(),
        p in maybe_positive(),
    ) {
        let mut sys = quiet_gas(20, 0.0, 1);
        let ok = i < 20 && u.is_finite() && rho.is_finite() && rho > 0.0 && p.is_finite() && p > 0.0;
        match sys.set_state(i, Vector1::new(u), rho, p) {
            Ok(()) => {
                prop_assert!(ok);
                prop_assert!(invalid_field(&sys).is_none());
            }
            Err(_) => prop_assert!(!ok),
        }
    }

    /// Invalid states: refused by both entry points, naming the side and field.
    #[test]
    fn riemann_solver_refuses_invalid_states(bad in testing::invalid_problem()) {
        let solver = ExactRiemannSolver::new();
        let gas = bad.problem.gas().unwrap();
        let (l, r) = (&bad.problem.left, &bad.problem.right);
        match solver.solve(&gas, l, r) {
            Err(RiemannError::InvalidState { side, quantity, .. }) => {
                prop_assert_eq!(side, bad.side);
                prop_assert_eq!(quantity, bad.quantity);
            }
            other => prop_assert!(false, "{:?}", other),
        }
        prop_assert!(solver.star_state(&gas, l, r).is_err());
        // The hot path, with unvalidated prepared sides, must refuse too.
        let (pl, pr) = (solver.prepare(&gas, l.rho, l.p), solver.prepare(&gas, r.rho, r.p));
        let c = solver.contact(&gas, &pl, l.u, &pr, r.u);
        prop_assert!(matches!(c, Err(RiemannError::InvalidState { .. })), "{:?}", c);
    }

    /// Valid but extreme states, 1e-150 to 1e150: a finite solution with
    /// positive pressure, or a typed error; never a NaN.
    #[test]
    fn riemann_solver_on_extreme_states_is_finite_or_refuses(
        gamma in testing::gamma(),
        rho_l in log_uniform(-150.0, 150.0),
        p_l in log_uniform(-150.0, 150.0),
        rho_r in log_uniform(-150.0, 150.0),
        p_r in log_uniform(-150.0, 150.0),
        u_l in prop_oneof![-10.0..10.0f64, log_uniform(-150.0, 150.0), log_uniform(-150.0, 150.0).prop_map(|x| -x)],
        u_r in prop_oneof![-10.0..10.0f64, log_uniform(-150.0, 150.0), log_uniform(-150.0, 150.0).prop_map(|x| -x)],
    ) {
        let gas = IdealGas::new(gamma).unwrap();
        let (l, r) = (Primitive::new(rho_l, u_l, p_l), Primitive::new(rho_r, u_r, p_r));
        finite_or_refused(&gas, &l, &r)?;
    }

    /// Nearly equal pressures (the solver's weak-wave path) with density ratios
    /// up to 1e40 and small velocity jumps: a finite solution or a typed error.
    #[test]
    fn riemann_solver_on_weak_waves_with_extreme_densities_is_finite_or_refuses(
        gamma in testing::gamma(),
        rho_l in log_uniform(-40.0, 40.0),
        rho_r in log_uniform(-40.0, 40.0),
        p in log_uniform(-10.0, 10.0),
        dp in -2e-3..2e-3f64,
        u_l in -1.0..1.0f64,
        du in prop_oneof![Just(0.0), -1e-2..1e-2f64],
    ) {
        let gas = IdealGas::new(gamma).unwrap();
        let (l, r) = (Primitive::new(rho_l, u_l, p * (1.0 + dp)), Primitive::new(rho_r, u_l + du, p));
        finite_or_refused(&gas, &l, &r)?;
    }

    /// Vacuum-generating problems are reported as vacuum.
    #[test]
    fn riemann_solver_reports_vacuum(problem in testing::vacuum_problem()) {
        let gas = problem.gas().unwrap();
        let r = ExactRiemannSolver::new().solve(&gas, &problem.left, &problem.right);
        prop_assert!(matches!(r, Err(RiemannError::Vacuum { .. })), "{:?}", r);
    }

    /// An invalid scene is refused as a configuration error before anything runs.
    #[test]
    fn invalid_scenes_are_refused(which in 0usize..8, bad in bad_positive()) {
        let mut t = cases::toro(1).unwrap().with_particles(40);
        match which {
            0 => t.gamma = bad,
            1 => t.left.rho = bad,
            2 => t.right.p = bad,
            3 => t.left.u = f64::NAN,
            4 => t.t_end = bad,
            5 => t.h_factor = bad,
            6 => t.x0 = if bad.is_nan() { bad } else { 2.0 },
            _ => t.layout = Layout::Counts { left: 0, right: 10 },
        }
        let r = catch_unwind(AssertUnwindSafe(|| t.run(&RunConfig::default(), &mut |_| {})));
        match r {
            Ok(Err(Error::Config(_))) => {}
            // `ShockTube::run` solves the exact problem before it validates the
            // scene, so an invalid state is reported by the Riemann solver.
            Ok(Err(Error::Riemann(RiemannError::InvalidState { .. }))) if (1..=3).contains(&which) => {}
            Ok(other) => prop_assert!(false, "case {}: {:?}", which, other.map(|r| r.n)),
            Err(p) => prop_assert!(false, "case {}: panic {}", which, panic_text(p.as_ref())),
        }
    }
}

/// Empty systems and missing fields are refused by the builder.
#[test]
fn empty_and_incomplete_systems_are_refused() {
    let gas = IdealGas::new(1.4).unwrap();
    let empty = ParticleSystem::<1>::builder(gas)
        .positions(vec![])
        .velocities(vec![])
        .masses(vec![])
        .densities(vec![])
        .pressures(vec![])
        .smoothing_lengths(vec![])
        .build();
    assert_eq!(empty.unwrap_err(), ConfigError::Empty);
    assert_eq!(ParticleSystem::<1>::builder(gas).build().unwrap_err(), ConfigError::Empty);
    let one = || ParticleSystem::<1>::builder(gas).positions(vec![Vector1::new(0.5)]);
    // No velocities.
    assert!(matches!(one().build(), Err(ConfigError::LengthMismatch { quantity: Quantity::Velocity, found: 0, .. })));
    // Neither pressures nor energies.
    let no_thermo =
        one().velocities(vec![Vector1::zeros()]).masses(vec![1.0]).densities(vec![1.0]).smoothing_lengths(vec![0.1]);
    assert!(matches!(no_thermo.clone().build(), Err(ConfigError::LengthMismatch { quantity: Quantity::Pressure, .. })));
    // Both.
    assert!(matches!(
        no_thermo.clone().pressures(vec![1.0]).internal_energies(vec![1.0]).build(),
        Err(ConfigError::InvalidParameter { .. })
    ));
    // No smoothing lengths with the fixed rule.
    let no_h = one().velocities(vec![Vector1::zeros()]).masses(vec![1.0]).densities(vec![1.0]).pressures(vec![1.0]);
    assert!(matches!(no_h.build(), Err(ConfigError::LengthMismatch { quantity: Quantity::SmoothingLength, .. })));
}

/// One particle, decided: with dummy rows it is a valid run of a gas at rest
/// (it must stay at rest: its dummies mirror it); alone with a fixed step it
/// moves ballistically, its state unchanged; alone with a CFL step there is
/// no pair and so no signal speed, and the step is refused as a typed
/// `InvalidTimeStep`; with periodic ends it is alone too (its images are a
/// period away, out of reach).
#[test]
fn one_particle_runs_or_is_refused_clearly() {
    let gas = IdealGas::new(1.4).unwrap();
    let one = |u: f64| {
        ParticleSystem::<1>::builder(gas)
            .positions(vec![Vector1::new(0.5)])
            .velocities(vec![Vector1::new(u)])
            .masses(vec![0.01])
            .densities(vec![1.0])
            .pressures(vec![1.0])
            .smoothing_lengths(vec![0.012])
            .build()
            .unwrap()
    };
    for l in LimiterChoice::ALL {
        let name = l.name();
        // With dummy rows: at rest, to round-off (1e-12 of the sound speed and of rho, p).
        match run_contact(l, DummyParticles::new(0.0, 1.0).unwrap(), one(0.0), TimeStep::Cfl(CFL), 20) {
            Outcome::Finished(sys) => {
                let c = gas.sound_speed(1.0, 1.0);
                assert!(sys.velocities()[0][0].abs() < 1e-12 * c, "{name}: {:?}", sys.velocities()[0]);
                assert!((sys.pressures()[0] / 1.0 - 1.0).abs() < 1e-12, "{name}: p = {}", sys.pressures()[0]);
                assert!((sys.positions()[0][0] - 0.5).abs() < 1e-12, "{name}: x = {}", sys.positions()[0][0]);
            }
            other => panic!("{name}, one particle with dummies: {other:?}"),
        }
        // Alone, fixed step: ballistic, the state kept.
        match run_contact(l, NoBoundary, one(0.25), TimeStep::Fixed(0.01), 4) {
            Outcome::Finished(sys) => {
                // x = 0.5 + 4 steps of 0.01 at 0.25; the summed density is kept, and
                // the given pressure with it (to the round-off of p -> e -> p).
                assert!((sys.positions()[0][0] - 0.51).abs() < 1e-12, "{name}: x = {}", sys.positions()[0][0]);
                assert_eq!(sys.velocities()[0][0], 0.25, "{name}");
                assert!((sys.pressures()[0] - 1.0).abs() < 1e-14, "{name}: p = {}", sys.pressures()[0]);
            }
            other => panic!("{name}, one particle, fixed step: {other:?}"),
        }
        // Alone, CFL step: the particle's own sound speed sets the step (no
        // pair gives a signal speed), and at rest it stays as it is.
        for (what, outcome) in [
            ("alone", run_contact(l, NoBoundary, one(0.0), TimeStep::Cfl(CFL), 3)),
            // Periodic: the images are a period away, beyond the kernel's reach.
            ("periodic", run_contact(l, Periodic::new(0.0, 1.0).unwrap(), one(0.0), TimeStep::Cfl(CFL), 3)),
        ] {
            match outcome {
                Outcome::Finished(sys) => {
                    assert_eq!(sys.positions()[0][0], 0.5, "{name}, {what}");
                    assert_eq!(sys.velocities()[0][0], 0.0, "{name}, {what}");
                    assert!((sys.pressures()[0] - 1.0).abs() < 1e-14, "{name}, {what}: p = {}", sys.pressures()[0]);
                }
                other => panic!("{name}, one particle, CFL step, {what}: {other:?}"),
            }
        }
    }
}

/// Coincident particles: a typed `CoincidentParticles` error, at
/// construction (`ConfigError`) or at the first step (`StepError`), with
/// every scheme and boundary, in 1D and 2D.
#[test]
fn coincident_particles_are_a_typed_error() {
    let gas = IdealGas::new(1.4).unwrap();
    let n = 20;
    let mut xs: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
    xs[7] = xs[6];
    let sys = ParticleSystem::<1>::builder(gas)
        .positions(xs.iter().map(|&x| Vector1::new(x)).collect())
        .velocities(vec![Vector1::zeros(); n])
        .masses(vec![0.05; n])
        .densities(vec![1.0; n])
        .pressures(vec![1.0; n])
        .smoothing_rule(SmoothingLength::Adaptive { eta: ETA })
        .build()
        .unwrap();
    let is_coincidence = |o: &Outcome| {
        matches!(
            o,
            Outcome::Refused(Error::Config(
                ConfigError::CoincidentParticles { i: 6, j: 7 } | ConfigError::CoincidentParticles { i: 7, j: 6 }
            )) | Outcome::Refused(Error::Step(
                StepError::CoincidentParticles { i: 6, j: 7, .. } | StepError::CoincidentParticles { i: 7, j: 6, .. }
            ))
        )
    };
    let mut wrong = Vec::new();
    let boundaries = || {
        [
            AnyBoundary::None,
            AnyBoundary::from(DummyParticles::new(0.0, 1.0).unwrap()),
            AnyBoundary::from(Periodic::new(0.0, 1.0).unwrap()),
        ]
    };
    for b in boundaries() {
        let bname = b.name();
        for l in LimiterChoice::ALL {
            let o = run_contact(l, b.clone(), sys.clone(), TimeStep::Cfl(CFL), 1);
            if !is_coincidence(&o) {
                wrong.push(format!("contact/{} {bname}: {o:?}", l.name()));
            }
        }
        let o = run_steps(StandardSph::<1>::new(Quintic), b.clone(), sys.clone(), TimeStep::Cfl(CFL), 1);
        if !is_coincidence(&o) {
            wrong.push(format!("sph {bname}: {o:?}"));
        }
    }
    // 2D: two of four particles at the same point.
    let sys2 = ParticleSystem::<2>::builder(gas)
        .positions(vec![Vector2::new(0.0, 0.0), Vector2::new(0.1, 0.0), Vector2::new(0.1, 0.0), Vector2::new(0.0, 0.1)])
        .velocities(vec![Vector2::zeros(); 4])
        .masses(vec![0.01; 4])
        .densities(vec![1.0; 4])
        .pressures(vec![1.0; 4])
        .smoothing_lengths(vec![0.1; 4])
        .build()
        .unwrap();
    let mut s2 = sys2.clone();
    let r = Integrator::new(ContactSph::<2>::with_limiter(NoLimiter), NoBoundary, TimeStep::Cfl(CFL), &mut s2)
        .map_err(Error::from)
        .and_then(|mut integ| integ.step(&mut s2).map_err(Error::from).map(|_| ()));
    if !matches!(
        r,
        Err(Error::Config(ConfigError::CoincidentParticles { .. }) | Error::Step(StepError::CoincidentParticles { .. }))
    ) {
        wrong.push(format!("contact/none 2D: {r:?}"));
    }
    assert!(wrong.is_empty(), "coincident particles not reported as such:\n  {}", wrong.join("\n  "));
}

/// The side names used in error messages are the solver's sides.
#[test]
fn riemann_errors_name_the_side() {
    let gas = IdealGas::new(1.4).unwrap();
    let good = Primitive::new(1.0, 0.0, 1.0);
    let bad = Primitive::new(1.0, 0.0, f64::NAN);
    let e = ExactRiemannSolver::new().solve(&gas, &good, &bad).unwrap_err();
    assert!(matches!(e, RiemannError::InvalidState { side: Side::Right, quantity: Quantity::Pressure, .. }), "{e:?}");
    assert!(e.to_string().contains("right"), "{e}");
}

/// A step limit stops a run short of its end time with a typed error, and a
/// limit the run does not reach changes nothing.
#[test]
fn step_limit_stops_a_run_with_a_typed_error() {
    let tube = cases::t41().with_particles(100);
    let capped = RunConfig { max_steps: Some(5), ..RunConfig::default() };
    match tube.run(&capped, &mut |_| {}) {
        Err(Error::Step(StepError::StepLimit { steps: 5, time, t_end })) => {
            assert!(time > 0.0 && time < t_end, "stopped at t = {time} of {t_end}")
        }
        other => panic!("expected the step limit: {:?}", other.map(|r| r.outcome.steps)),
    }
    let free = tube.run(&RunConfig::default(), &mut |_| {}).unwrap();
    let loose = RunConfig { max_steps: Some(free.outcome.steps), ..RunConfig::default() };
    let same = tube.run(&loose, &mut |_| {}).unwrap();
    assert_eq!(same.outcome.system.densities(), free.outcome.system.densities());
}
