//! The big stress run: regenerates the "example" rows of the table in
//! `docs/validation.md`, section "6. Stress tests", and the numbers given
//! below it for Toro's test 2, the pressure ratio of 10^6 and the long quiet run:
//!
//! ```text
//! cargo run --release --example stress
//! ```
//!
//! Thousands of random shock tubes per contact limiter, Toro's test 2 and a
//! pressure ratio of 10^6, and the long quiet run (the full-length versions
//! of the checks in `tests/it/stress.rs`). Other settings (`--help` lists the flags):
//!
//! ```text
//! cargo run --release --example stress -- --cases 500 --quiet-steps 10000
//! cargo run --release --example stress -- --density continuity --quiet-steps 0
//! ```
//!
//! Flags (all optional):
//! - `--cases N`: random tubes without vacuum (default 2000), each run with
//!   all four contact limiters; `--vacuum-cases N`: vacuum-generating tubes
//!   (default N/4)
//! - `--seed S`: seed of the random tubes (default 2013)
//! - `--density summation|continuity`: contact SPH's density (default
//!   summation, the crate's default)
//! - `--timestep global|individual`: the random tubes' time steps (default
//!   global; with individual steps each tube runs its 200 base steps)
//! - `--quiet-steps N`: steps of the quiet run (default 100000; 0 skips it),
//!   `--quiet-particles N` (default 100)
//! - `--skip-tubes`, `--skip-extremes`
//!
//! # Random tubes
//! Drawn as in the test: $\gamma$ 1.4 or 5/3; left $\rho$ and $p$
//! log-uniform in [0.1, 10]; density ratio log-uniform in $[10^{-3}, 10^3]$,
//! pressure ratio in $[10^{-5}, 10^5]$; velocity jump $u_R - u_L = k (c_L + c_R)/2$
//! with $k$ uniform in $[-5, 5]$, split so that each side moves at the Mach
//! number $|u_R - u_L|/(c_L + c_R)$. Vacuum-generating tubes have a jump of
//! 1.001 to 2 times the critical $2(c_L + c_R)/(\gamma - 1)$. Each tube: 100
//! particles of equal spacing on [0, 1] split at 0.5, adaptive $h = 1.2\, m/\rho$,
//! dummy rows, 200 steps at CFL 0.3. A run *finishes* if every step succeeds
//! and every field is finite with $\rho, p > 0$ after each; it is *refused*
//! on a typed error; anything else (a panic, a NaN after a successful step)
//! is *broken*. The requirement: no run broken, and every tube without vacuum
//! finishes with limiters 1 to 3; the violations are listed.
//!
//! # Quiet run
//! Uniform gas ($\rho = p = 1$, $\gamma = 1.4$) with periodic ends, velocity
//! noise of RMS $10^{-6} c$ (uniform, seeded, zero mean), CFL 0.3, each limiter
//! with the conservative weights and each energy variable: the RMS velocity
//! (start, end, largest) and the relative drift of the total energy.
//!
//! Results go to standard output, progress to standard error.

#[path = "support/args.rs"]
mod args;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

use contact_sph::boundary::{BoundaryHandler, DummyParticles, Periodic};
use contact_sph::scene::{
    BoundaryChoice, DEFAULT_CFL, DEFAULT_H_FACTOR, LimiterChoice, LimiterVisitor, QuietGas, RunConfig, StepChoice,
    Variant, cases,
};
use contact_sph::testing::{Problem, invalid_field, panic_text, run_checked_with};
use contact_sph::*;

const CFL: f64 = DEFAULT_CFL;
const ETA: f64 = DEFAULT_H_FACTOR;
const TUBE_PARTICLES: usize = 100;
const TUBE_STEPS: usize = 200;

/// The command line.
struct Options {
    cases: usize,
    vacuum_cases: Option<usize>,
    seed: u64,
    density: DensityMode,
    stepping: Stepping,
    quiet_steps: usize,
    quiet_particles: usize,
    tubes: bool,
    extremes: bool,
}

fn parse() -> Options {
    let args =
        args::Spec::new("stress", "Random shock tubes per contact limiter, two extreme tubes, the long quiet run.")
            .value("--cases", "N", "random tubes without vacuum (default 2000)")
            .value("--vacuum-cases", "N", "vacuum-generating tubes (default a quarter of --cases)")
            .value("--seed", "S", "seed of the random tubes (default 2013)")
            .value("--density", "MODE", "contact SPH's density: summation (default) or continuity")
            .value("--timestep", "MODE", "the random tubes' steps: global (default) or individual (200 base steps)")
            .value("--quiet-steps", "N", "steps of the quiet run (default 100000; 0 skips it)")
            .value("--quiet-particles", "N", "particles of the quiet run (default 100, at least 10)")
            .switch("--skip-tubes", "no random tubes")
            .switch("--skip-extremes", "no Toro 2 and pressure ratio 1e6")
            .parse_env();
    let densities = [("summation", DensityMode::Summation), ("continuity", DensityMode::Continuity)];
    Options {
        cases: args.size("--cases", 0).unwrap_or(2000),
        vacuum_cases: args.size("--vacuum-cases", 0),
        seed: args.count("--seed", 0).unwrap_or(2013),
        density: args.choice("--density", &densities).unwrap_or(DensityMode::Summation),
        stepping: args
            .choice(
                "--timestep",
                &[("global", Stepping::Global), ("individual", Stepping::Individual(IndividualSteps::new()))],
            )
            .unwrap_or_default(),
        quiet_steps: args.size("--quiet-steps", 0).unwrap_or(100_000),
        quiet_particles: args.size("--quiet-particles", 0).unwrap_or(100).max(10),
        tubes: !args.has("--skip-tubes"),
        extremes: !args.has("--skip-extremes"),
    }
}

/// SplitMix64.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// What became of a 1D run.
type Outcome = contact_sph::testing::Outcome<1>;

/// `TUBE_STEPS` checked steps at the default CFL.
fn run_steps<S: Scheme<1>, B: BoundaryHandler<1>>(
    scheme: S,
    boundary: B,
    sys: ParticleSystem<1>,
    stepping: Stepping,
) -> Outcome {
    run_checked_with(scheme, boundary, sys, TimeStep::Cfl(CFL), TUBE_STEPS, stepping)
}

fn run_contact(l: LimiterChoice, density: DensityMode, stepping: Stepping, sys: ParticleSystem<1>) -> Outcome {
    struct Run(DensityMode, Stepping, ParticleSystem<1>);
    impl LimiterVisitor for Run {
        type Output = Outcome;
        fn visit<L: Limiter<1>>(self, l: L) -> Outcome {
            let b = DummyParticles::new(0.0, 1.0).expect("valid domain");
            run_steps(ContactSph::with_limiter(l).with_density(self.0), b, self.2, self.1)
        }
    }
    l.visit(Run(density, stepping, sys))
}

/// A random tube: a Riemann problem on [0, 1] split at 0.5.
type RandomTube = Problem;

/// One random tube; `vacuum` chooses the vacuum-generating family.
fn draw(rng: &mut Rng, vacuum: bool) -> Problem {
    let gamma = if rng.next_u64() & 1 == 0 { 1.4 } else { 5.0 / 3.0 };
    let rho_l = 10f64.powf(rng.uniform(-1.0, 1.0));
    let p_l = 10f64.powf(rng.uniform(-1.0, 1.0));
    let rho_r = rho_l * 10f64.powf(rng.uniform(-3.0, 3.0));
    let p_r = p_l * 10f64.powf(rng.uniform(-5.0, 5.0));
    let (cl, cr) = ((gamma * p_l / rho_l).sqrt(), (gamma * p_r / rho_r).sqrt());
    let du = if vacuum {
        rng.uniform(1.001, 2.0) * 2.0 * (cl + cr) / (gamma - 1.0)
    } else {
        rng.uniform(-5.0, 5.0) * 0.5 * (cl + cr)
    };
    Problem::with_jump(gamma, (rho_l, p_l), (rho_r, p_r), du)
}

/// The particles of a random tube: equal spacing, adaptive $h = \eta\, m/\rho$.
fn system(t: &RandomTube) -> ParticleSystem<1> {
    t.particles(TUBE_PARTICLES, ETA).expect("random tubes are valid scenes")
}

/// The time in a step error, if it has one.
fn error_time(e: &Error) -> Option<f64> {
    match e {
        Error::Step(
            StepError::NonPhysical { time, .. }
            | StepError::Riemann { time, .. }
            | StepError::CoincidentParticles { time, .. }
            | StepError::InvalidTimeStep { time, .. }
            | StepError::Boundary { time, .. },
        ) => Some(*time),
        _ => None,
    }
}

fn error_kind(e: &Error) -> &'static str {
    match e {
        Error::Step(StepError::Riemann { source: RiemannError::Vacuum { .. }, .. }) => "vacuum",
        Error::Step(StepError::Riemann { .. }) => "riemann",
        Error::Step(StepError::NonPhysical { .. }) => "non-physical",
        Error::Step(StepError::CoincidentParticles { .. }) => "coincident",
        Error::Step(StepError::InvalidTimeStep { .. }) => "time step",
        Error::Step(_) => "step (other)",
        Error::Config(_) => "config",
        _ => "other",
    }
}

#[derive(Default)]
struct Tally {
    runs: usize,
    finished: usize,
    broken: usize,
    refused: Vec<(&'static str, usize)>,
}

impl Tally {
    fn record(&mut self, o: &Outcome) {
        self.runs += 1;
        match o {
            Outcome::Finished(_) => self.finished += 1,
            Outcome::Broken(_) => self.broken += 1,
            Outcome::Refused(e) => {
                let kind = error_kind(e);
                match self.refused.iter_mut().find(|(k, _)| *k == kind) {
                    Some(entry) => entry.1 += 1,
                    None => self.refused.push((kind, 1)),
                }
            }
        }
    }
}

/// Runs `n` tubes of one family; prints the shares and the violations.
fn tube_family(title: &str, n: usize, vacuum: bool, opts: &Options, rng: &mut Rng) {
    let start = Instant::now();
    let mut tallies: [Tally; 4] = Default::default();
    let mut violations = Vec::new();
    let (mut at_start, mut expansive) = (0, 0);
    for case in 0..n {
        let t = draw(rng, vacuum);
        assert_eq!(t.generates_vacuum(), vacuum, "the draw gave the wrong family: {t}");
        let sys = system(&t);
        let mut failed: Vec<&str> = Vec::new();
        let mut first = None;
        for (k, l) in LimiterChoice::ALL.into_iter().enumerate() {
            let o = run_contact(l, opts.density, opts.stepping, sys.clone());
            let violation = match &o {
                Outcome::Broken(msg) => Some(format!("broken: {msg}")),
                Outcome::Refused(e) if !vacuum && l != LimiterChoice::None => Some(format!("refused: {e}")),
                _ => None,
            };
            if let Some(v) = violation {
                failed.push(l.name());
                if first.is_none() {
                    if let Outcome::Refused(e) = &o {
                        at_start += usize::from(error_time(e) == Some(0.0));
                    }
                    first = Some(v);
                }
            }
            tallies[k].record(&o);
        }
        if let Some(first) = first {
            expansive += usize::from(t.right.u > t.left.u);
            violations.push(format!("#{case} {t}: [{}] {first}", failed.join(", ")));
        }
        if (case + 1) % 100 == 0 || case + 1 == n {
            eprintln!(
                "{title}: {}/{n} cases, {} violations, {:.0} s",
                case + 1,
                violations.len(),
                start.elapsed().as_secs_f64()
            );
        }
    }
    println!(
        "\n## {title}: {n} cases, {TUBE_PARTICLES} particles, {TUBE_STEPS} steps at CFL {CFL}, density {:?}, seed {}",
        opts.density, opts.seed
    );
    println!("{:<18} {:>9} {:>8} {:>7}  refused by kind", "variant", "finished", "share", "broken");
    for (k, l) in LimiterChoice::ALL.into_iter().enumerate() {
        let t = &tallies[k];
        println!(
            "contact/{:<10} {:>4}/{:<4} {:>7.2}% {:>7}  {:?}",
            l.name(),
            t.finished,
            t.runs,
            100.0 * t.finished as f64 / t.runs.max(1) as f64,
            t.broken,
            t.refused
        );
    }
    if violations.is_empty() {
        println!(
            "requirement met: no run broken{}",
            if vacuum { "" } else { ", every tube finished with limiters 1 to 3" }
        );
    } else {
        println!("{} violations ({} expansive, u_R > u_L; {} failed at t = 0):", violations.len(), expansive, at_start);
        for v in &violations {
            println!("  {v}");
        }
    }
    eprintln!("{title}: {:.0} s", start.elapsed().as_secs_f64());
}

fn extremes(opts: &Options) {
    let variants = Variant::CONVERGENT;
    println!("\n## Toro's test 2 and a pressure ratio of 1e6 (400 particles, dummy rows, CFL {CFL}, adaptive h)");
    for tube in [cases::toro(2).unwrap(), cases::pressure_ratio_1e6()] {
        for v in variants {
            eprintln!("{} {}", tube.name, v.label());
            let density = match v {
                Variant::Contact(_) => Some(opts.density),
                _ => None,
            };
            let cfg = RunConfig {
                variant: v,
                boundary: BoundaryChoice::Dummy,
                time_step: StepChoice::Cfl(CFL),
                density,
                ..RunConfig::default()
            };
            let line = match catch_unwind(AssertUnwindSafe(|| tube.run(&cfg, &mut |_| {}))) {
                Err(p) => format!("BROKEN: panic: {}", panic_text(p.as_ref())),
                Ok(Err(e)) => format!("refused: {e}"),
                Ok(Ok(r)) => match invalid_field(&r.outcome.system) {
                    Some(bad) => format!("BROKEN: finished with {bad}"),
                    None => format!(
                        "finished: {} steps to t = {:.4e}, L1(rho) {:.4}, density TV ratio {:.3}",
                        r.outcome.steps, tube.t_end, r.window.rho, r.tv_ratio
                    ),
                },
            };
            println!("{:<9} {:<17} {line}", tube.name, v.label());
        }
    }
}

fn quiet_run<S: Scheme<1>>(scheme: S, energy: EnergyVariable, opts: &Options, label: &str) -> Result<String, Error> {
    let mut sys = QuietGas { h_factor: ETA, ..QuietGas::new(opts.quiet_particles, 2013) }.build()?;
    let mut integ =
        Integrator::new(scheme, Periodic::new(0.0, 1.0)?, TimeStep::Cfl(CFL), &mut sys)?.with_energy(energy);
    let (rms0, e0, p_scale) =
        (sys.velocity_dispersion(), sys.total_energy(), sys.total_mass() * sys.velocity_dispersion());
    let mut rms_max = rms0;
    let start = Instant::now();
    for k in 0..opts.quiet_steps {
        integ.step(&mut sys)?;
        rms_max = rms_max.max(sys.velocity_dispersion());
        if (k + 1) % 20_000 == 0 {
            eprintln!("quiet {label}: {} steps, {:.0} s", k + 1, start.elapsed().as_secs_f64());
        }
    }
    let c = IdealGas::new(1.4).unwrap().sound_speed(1.0, 1.0);
    Ok(format!(
        "t = {:8.2}  RMS v/c start {:.3e}  end/start {:.3e}  max/start {:.4}  energy drift {:.2e}  momentum drift {:.2e}  ({:.1} s){}",
        integ.time(),
        rms0 / c,
        sys.velocity_dispersion() / rms0,
        rms_max / rms0,
        (sys.total_energy() - e0).abs() / e0,
        sys.total_momentum()[0].abs() / p_scale,
        start.elapsed().as_secs_f64(),
        invalid_field(&sys).map(|b| format!("  BROKEN: {b}")).unwrap_or_default()
    ))
}

fn quiet(opts: &Options) {
    println!(
        "\n## Quiet run: {} particles, periodic, noise 1e-6 c, {} steps at CFL {CFL}, conservative weights, density {:?}",
        opts.quiet_particles, opts.quiet_steps, opts.density
    );
    println!("(momentum drift: |sum m v| over (total mass x initial RMS velocity); it starts at zero)");
    for l in LimiterChoice::ALL {
        for energy in [EnergyVariable::Total, EnergyVariable::Internal] {
            let label = format!("contact/{} {energy:?}", l.name());
            struct Quiet<'a>(DensityMode, EnergyVariable, &'a Options, &'a str);
            impl LimiterVisitor for Quiet<'_> {
                type Output = Result<String, Error>;
                fn visit<L: Limiter<1>>(self, l: L) -> Self::Output {
                    quiet_run(ContactSph::with_limiter(l).with_density(self.0), self.1, self.2, self.3)
                }
            }
            let r = l.visit(Quiet(opts.density, energy, opts, &label));
            match r {
                Ok(line) => println!("{label:<27} {line}"),
                Err(e) => println!("{label:<27} refused: {e}"),
            }
        }
    }
}

fn main() {
    let opts = parse();
    let start = Instant::now();
    let mut rng = Rng(opts.seed);
    if opts.tubes {
        tube_family("random tubes without vacuum", opts.cases, false, &opts, &mut rng);
        let nv = opts.vacuum_cases.unwrap_or(opts.cases / 4);
        tube_family("random vacuum-generating tubes", nv, true, &opts, &mut rng);
    }
    if opts.extremes {
        extremes(&opts);
    }
    if opts.quiet_steps > 0 {
        quiet(&opts);
    }
    eprintln!("total {:.0} s", start.elapsed().as_secs_f64());
}
