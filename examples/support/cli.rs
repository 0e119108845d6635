//! The shock-tube flags shared by the examples, on the flag parser of
//! `args.rs`, and the named scenes of `scenes.rs` (no dependency).
//!
//! A tool declares the flags it honours ([`declare`] with names from
//! [`SCENE_FLAGS`] and [`RUN_FLAGS`], besides its own), parses, and reads a
//! [`RunConfig`] with [`run_config`] or a whole scene with [`parse_with`].
#![allow(dead_code)]

#[path = "args.rs"]
pub mod args;
#[path = "ranks.rs"]
pub mod ranks;
#[path = "scenes.rs"]
pub mod scenes;

#[allow(unused_imports)]
pub use args::{Args, Spec, fail};
#[allow(unused_imports)]
pub use scenes::{NamedScene, Reference, SceneReport, named_scene, named_scenes, scene_names};

use contact_sph::scene::{
    BoundaryChoice, DEFAULT_CFL, KernelChoice, LimiterChoice, RunConfig, ShockTube, StepChoice, Variant,
};
use contact_sph::{DensityMode, Execution, IndividualSteps, Method, Primitive, Reconstruction, Stepping, Weights};

/// The flags that pick the scene (and `--out`, its final profile).
pub const SCENE_FLAGS: [&str; 10] =
    ["--case", "--left", "--right", "--gamma", "--domain", "--x0", "--t-end", "--n", "--h-factor", "--out"];

/// The run flags a study driver passes to every run it makes (its variants
/// are its own: no `--scheme`, `--limiter`).
pub const STUDY_FLAGS: [&str; 14] = [
    "--h-factor",
    "--lambda",
    "--mu1",
    "--reconstruction",
    "--kernel",
    "--h",
    "--density",
    "--dt",
    "--cfl",
    "--paper",
    "--method",
    "--timestep",
    "--boundary",
    "--threads",
];

/// How [`STUDY_FLAGS`] apply in a study driver.
pub const STUDY_NOTE: &str = "--h-factor replaces every scene's own; --paper sets the time step only;\n\
                              --boundary applies to the tubes (WC has its walls).";

/// The flags that pick how a scene is run (a [`RunConfig`]).
pub const RUN_FLAGS: [&str; 16] = [
    "--scheme",
    "--limiter",
    "--lambda",
    "--mu1",
    "--reconstruction",
    "--kernel",
    "--h",
    "--density",
    "--dt",
    "--cfl",
    "--paper",
    "--method",
    "--timestep",
    "--neighbour-levels",
    "--boundary",
    "--threads",
];

/// Adds the shared flags `names` (from [`SCENE_FLAGS`] and [`RUN_FLAGS`]) to `spec`.
pub fn declare(mut spec: Spec, names: &[&str]) -> Spec {
    for &name in names {
        spec = match name {
            "--case" => spec.value("--case", "NAME", &format!("a named scene: {}", scene_names().join(", "))),
            "--left" => spec.value("--left", "RHO,U,P", "left state of a custom problem"),
            "--right" => spec.value("--right", "RHO,U,P", "right state of a custom problem"),
            "--gamma" => spec.value("--gamma", "G", "ratio of specific heats of a custom problem (default 1.4)"),
            "--domain" => spec.value("--domain", "A,B", "domain of a custom problem"),
            "--x0" => spec.value("--x0", "X", "initial discontinuity of a custom problem"),
            "--t-end" => spec.value("--t-end", "T", "end time (a custom problem needs one)"),
            "--n" => spec.value("--n", "N", "about N particles (a named tube keeps its layout rule)"),
            "--h-factor" => spec.value("--h-factor", "ETA", "eta in h = eta m/rho (default: the scene's)"),
            "--out" => spec.value("--out", "FILE.csv", "write the final profile: x,rho,u,p,e,m,h, sorted by x"),
            "--scheme" => spec.value("--scheme", "NAME", "sph, sph-av or contact (default)"),
            "--limiter" => {
                spec.value("--limiter", "NAME", "contact SPH's: none, minmod, weno5, weno5-ad (default), gradient")
            }
            "--lambda" => spec.value("--lambda", "L", "contact SPH's weight lambda (default 0)"),
            "--mu1" => spec.value("--mu1", "M", "contact SPH's weight mu1 (default 1)"),
            "--reconstruction" => {
                spec.value("--reconstruction", "NAME", "contact SPH's: monotone (default), contact-point, extent")
            }
            "--kernel" => spec.value("--kernel", "NAME", "quintic (default) or cubic"),
            "--h" => spec.value("--h", "RULE", "smoothing lengths adaptive (default) or fixed"),
            "--density" => spec.value("--density", "MODE", "summation or continuity (default: the scheme's)"),
            "--dt" => spec.value("--dt", "DT", "a constant step, or `paper`: the paper's where it gives one"),
            "--cfl" => spec.value("--cfl", "C", &format!("CFL-limited step, Courant number C (default {DEFAULT_CFL})")),
            "--paper" => spec.switch("--paper", "the paper's h0 and time step where it gives them (--dt, --cfl win)"),
            "--method" => spec.value("--method", "NAME", "time stepping: leapfrog (default) or ssp-rk2"),
            "--timestep" => spec.value(
                "--timestep",
                "MODE",
                "global (default: every particle at the smallest step) or individual (power-of-two steps per particle)",
            ),
            "--neighbour-levels" => spec.value(
                "--neighbour-levels",
                "A",
                "individual steps: neighbouring steps within a factor 2^A (default 1)",
            ),
            "--boundary" => spec.value("--boundary", "NAME", "the ends: none, dummy (default), wall, periodic"),
            "--threads" => spec.switch("--threads", "all cores (with the rayon feature)"),
            _ => panic!("no shared flag {name}"),
        };
    }
    spec
}

const LIMITERS: &str = "none|minmod|weno5|weno5-ad|gradient";

/// What the shock-tube flags asked for.
pub struct Options {
    pub scene: NamedScene,
    pub config: RunConfig,
    pub out: Option<String>,
}

/// The run settings of the [`RUN_FLAGS`] given (the rest as `RunConfig::default()`).
pub fn run_config(args: &Args) -> RunConfig {
    let mut config = RunConfig::default();
    let limiter = args.get("--limiter", &format!("one of {LIMITERS}"), LimiterChoice::parse);
    let limiter = limiter.unwrap_or(LimiterChoice::Weno5Ad);
    let schemes = [("sph", Variant::Sph), ("sph-av", Variant::SphAv), ("contact", Variant::Contact(limiter))];
    config.variant = args.choice("--scheme", &schemes).unwrap_or(Variant::Contact(limiter));
    if args.has("--lambda") || args.has("--mu1") {
        let lambda = args.number("--lambda").unwrap_or(config.weights.lambda);
        let mu1 = args.number("--mu1").unwrap_or(config.weights.mu1);
        config.weights = Weights::new(lambda, mu1).unwrap_or_else(|e| fail(&e.to_string()));
    }
    config.reconstruction = args
        .get("--reconstruction", "one of monotone|contact-point|extent", Reconstruction::parse)
        .unwrap_or(config.reconstruction);
    let kernels = [("quintic", KernelChoice::Quintic), ("cubic", KernelChoice::Cubic)];
    config.kernel = args.choice("--kernel", &kernels).unwrap_or(config.kernel);
    config.adaptive_h = args.choice("--h", &[("adaptive", true), ("fixed", false)]).unwrap_or(config.adaptive_h);
    let densities = [("summation", DensityMode::Summation), ("continuity", DensityMode::Continuity)];
    config.density = args.choice("--density", &densities).or(config.density);
    if args.has("--dt") && args.has("--cfl") {
        fail("--dt cannot be combined with --cfl");
    }
    let paper = StepChoice::PaperOrCfl(DEFAULT_CFL);
    if let Some(step) = args.get("--dt", "a finite number or `paper`", |v| match v {
        "paper" => Some(paper),
        _ => v.parse::<f64>().ok().filter(|x| x.is_finite()).map(StepChoice::Fixed),
    }) {
        config.time_step = step;
    } else if let Some(c) = args.number("--cfl") {
        config.time_step = StepChoice::Cfl(c);
    } else if args.has("--paper") {
        config.time_step = paper;
    }
    let methods = [("leapfrog", Method::Leapfrog), ("ssp-rk2", Method::SspRk2)];
    config.method = args.choice("--method", &methods).unwrap_or(config.method);
    let mut individual = IndividualSteps::new();
    if let Some(a) = args.size("--neighbour-levels", 1) {
        individual = individual.with_neighbour_levels(a as u32);
    }
    let steppings = [("global", Stepping::Global), ("individual", Stepping::Individual(individual))];
    config.stepping = args.choice("--timestep", &steppings).unwrap_or(config.stepping);
    let boundaries = [
        ("none", BoundaryChoice::None),
        ("dummy", BoundaryChoice::Dummy),
        ("wall", BoundaryChoice::Wall),
        ("periodic", BoundaryChoice::Periodic),
    ];
    config.boundary = args.choice("--boundary", &boundaries).unwrap_or(config.boundary);
    if args.has("--threads") {
        config.execution = Execution::Parallel;
    }
    config
}

/// The scene and run settings of the shock-tube flags: `--case` (any named
/// scene) or a custom problem, then `--paper`, `--n`, `--t-end`, `--h-factor`.
pub fn parse_with(args: &Args) -> Options {
    let config = run_config(args);
    let state = |flag| args.numbers(flag, 3, "RHO,U,P").map(|v| Primitive::new(v[0], v[1], v[2]));
    let (left, right) = (state("--left"), state("--right"));
    let domain = args.numbers("--domain", 2, "A,B").map(|v| (v[0], v[1]));
    let (gamma, x0, t_end) = (args.number("--gamma"), args.number("--x0"), args.number("--t-end"));
    let mut scene = match args.text("--case") {
        Some(name) => {
            for flag in ["--left", "--right", "--gamma", "--domain", "--x0"] {
                args.refuse(flag, "--case");
            }
            named_scene(name).unwrap_or_else(|e| fail(&format!("--case: {e}")))
        }
        None => {
            fn missing<T>(what: &str) -> T {
                fail(&format!("a custom problem needs {what} (or give --case)"))
            }
            NamedScene::Tube(ShockTube::new(
                "custom",
                left.unwrap_or_else(|| missing("--left")),
                right.unwrap_or_else(|| missing("--right")),
                gamma.unwrap_or(1.4),
                domain.unwrap_or_else(|| missing("--domain")),
                x0.unwrap_or_else(|| missing("--x0")),
                t_end.unwrap_or_else(|| missing("--t-end")),
            ))
        }
    };
    if let NamedScene::Piecewise(s) = &scene {
        args.refuse("--boundary", &format!("--case {} (its walls are part of the scene)", s.name));
    }
    if args.has("--paper") {
        scene = match scene {
            NamedScene::Tube(t) => NamedScene::Tube(t.with_paper_settings()),
            other => other,
        };
    }
    if let Some(n) = args.size("--n", 2) {
        scene = scene.with_particles(n);
    }
    if let Some(t) = t_end {
        scene = scene.with_t_end(t);
    }
    if let Some(eta) = args.number("--h-factor") {
        scene = scene.with_h_factor(eta);
    }
    if let NamedScene::Tube(t) = &scene {
        t.validate().unwrap_or_else(|e| fail(&format!("invalid scene: {e}")));
    }
    Options { scene, config, out: args.text("--out").map(String::from) }
}

fn json_number(x: f64) -> String {
    if x.is_finite() { format!("{x:e}") } else { "null".into() }
}

fn json_option(x: Option<f64>) -> String {
    x.map(json_number).unwrap_or_else(|| "null".into())
}

/// The report as one line of JSON (`null` for a number that is not finite or does not apply).
pub fn report_json(r: &SceneReport) -> String {
    format!(
        concat!(
            "{{\"case\":\"{}\",\"scheme\":\"{}\",\"limiter\":\"{}\",\"n\":{},\"steps\":{},\"updates\":{},\"pair_solves\":{},",
            "\"wall_s\":{},\"l1_rho\":{},\"l1_u\":{},\"l1_p\":{},\"window_n\":{},",
            "\"l1_rho_all\":{},\"l1_u_all\":{},\"l1_p_all\":{},\"tv_ratio\":{},\"shock_x\":{}}}"
        ),
        r.case,
        r.variant.scheme_name(),
        r.variant.limiter_name(),
        r.n,
        r.outcome.steps,
        r.outcome.updates,
        r.outcome.pair_solves,
        json_number(r.outcome.wall_s),
        json_number(r.window.rho),
        json_number(r.window.u),
        json_number(r.window.p),
        r.window.n,
        json_number(r.whole.rho),
        json_number(r.whole.u),
        json_number(r.whole.p),
        json_option(r.tv_ratio),
        json_option(r.shock),
    )
}
