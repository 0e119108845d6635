//! The flags of `examples/scene.rs` (multi-D scenes), on the flag parser of
//! `args.rs`: [`spec`] declares them, [`parse`] reads them into [`Options`]
//! (one line `error: ...` and exit status 2 for anything it cannot use),
//! and [`Json`] writes the report line.
#![allow(dead_code)]

#[path = "args.rs"]
pub mod args;
#[path = "ranks.rs"]
pub mod ranks;

pub use args::{Args, Spec, fail};

use contact_sph::scene::lattice::LatticeKind;
use contact_sph::scene::{DEFAULT_CFL, DEFAULT_H_FACTOR, KernelChoice, LimiterChoice, ShockTube, cases};
use contact_sph::scheme::Reconstruction;
use contact_sph::{DensityMode, EnergyVariable, IndividualSteps, Primitive, Stepping};

/// The scenes this tool runs.
pub const SCENES: [&str; 7] = ["sod", "rest", "sedov", "noh", "gresho", "square", "kh"];

/// Default particles per unit length along x of a 3D sod tube.
pub const SOD_N_3D: f64 = 60.0;
/// Default particles per unit length of the gas at rest in 2D and 3D.
pub const REST_N: [f64; 2] = [50.0, 20.0];
/// Default particles per unit length of the Sedov blast in 2D and 3D (the 64^2 and 32^3).
pub const SEDOV_N: [f64; 2] = [64.0, 32.0];
/// Default particles per unit length of Noh's implosion on [-1, 1]^D (PySPH's 100^2 in 2D).
pub const NOH_N: [f64; 2] = [50.0, 20.0];
/// Default particles per unit length of the Gresho vortex (64^2).
pub const GRESHO_N: f64 = 64.0;
/// Default particles per unit length of the square test (outside the square) and of kh.
pub const SQUARE_N: f64 = 64.0;
/// The Sedov blast's energy deposit radius in lattice spacings.
pub const SEDOV_DEPOSIT: f64 = 2.5;
/// Default snapshots: one every this many steps.
pub const DEFAULT_EVERY: u64 = 10;

/// Which scene.
#[derive(Clone, Debug)]
pub enum SceneChoice {
    /// A planar shock tube along x, periodic across.
    Sod(ShockTube),
    /// A uniform gas at rest in the unit box.
    Rest,
    /// The Sedov-Taylor blast in the periodic unit box.
    Sedov { energy: f64, rho0: f64, p0: f64 },
    /// Noh's implosion on [-1, 1]^D.
    Noh { p0: f64 },
    /// The Gresho-Chan vortex in the periodic unit square.
    Gresho,
    /// Saitoh and Makino's square test.
    Square { equal_mass: bool },
    /// McNally, Lyra and Passy's Kelvin-Helmholtz problem.
    Kh { equal_mass: bool },
}

impl SceneChoice {
    pub fn word(&self) -> &'static str {
        match self {
            SceneChoice::Sod(_) => "sod",
            SceneChoice::Rest => "rest",
            SceneChoice::Sedov { .. } => "sedov",
            SceneChoice::Noh { .. } => "noh",
            SceneChoice::Gresho => "gresho",
            SceneChoice::Square { .. } => "square",
            SceneChoice::Kh { .. } => "kh",
        }
    }
}

/// The boundary word of `--boundary`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundaryWord {
    Periodic,
    Wall,
    Dummy,
    /// No boundary (noh's).
    Open,
}

impl BoundaryWord {
    pub fn name(&self) -> &'static str {
        match self {
            BoundaryWord::Periodic => "periodic",
            BoundaryWord::Wall => "wall",
            BoundaryWord::Dummy => "dummy",
            BoundaryWord::Open => "open",
        }
    }
}

/// What the flags asked for.
#[derive(Clone, Debug)]
pub struct Options {
    pub scene: SceneChoice,
    pub dim: usize,
    /// Particles per unit length along x.
    pub n: f64,
    pub lattice: LatticeKind,
    pub limiter: LimiterChoice,
    pub kernel: KernelChoice,
    pub reconstruction: Reconstruction,
    pub eta: f64,
    pub cfl: f64,
    /// The gas at rest's gamma (a tube's is in the tube).
    pub gamma: f64,
    /// `None`: the scene's.
    pub t_end: Option<f64>,
    pub boundary: BoundaryWord,
    /// The transverse period of a tube (`None`: `PlanarLayout`'s default).
    pub width: Option<f64>,
    /// `dim` components.
    pub bulk: Option<Vec<f64>>,
    /// Fraction of the spacing, seed.
    pub jitter: (f64, u64),
    pub threads: bool,
    pub energy: EnergyVariable,
    pub stepping: Stepping,
    pub density: Option<DensityMode>,
    pub out: Option<String>,
    pub vtk: Option<String>,
    pub every: u64,
    pub svg: Option<String>,
    /// Ranks of a distributed run (`None`: one process, no halo).
    pub ranks: Option<usize>,
    /// The ranks are MPI's world (else threads of this process).
    pub mpi: bool,
    /// Sums in id order (as every distributed run sums).
    pub by_id: bool,
    /// Rebalance above this imbalance (distributed runs).
    pub rebalance: f64,
}

/// The tool's flags.
pub fn spec() -> Spec {
    let cases = cases::NAMES.join(", ");
    ranks::declare(Spec::new("scene", "Runs one scene in 2D or 3D; one line of JSON on standard output."))
        .value("--scene", "NAME", "sod, rest, sedov, noh, gresho, square or kh; required")
        .value("--dim", "D", "2 (default) or 3")
        .value(
            "--n",
            "N",
            "particles per unit length along x (sod: the 1D tube's own in 2D, 60 in 3D; rest: 50 / 20; sedov: 64 / 32; noh: 50 / 20; gresho, square, kh: 64)",
        )
        .value("--lattice", "KIND", "square, hex (2D), cubic, fcc (3D); default square in 2D, cubic in 3D")
        .value("--limiter", "NAME", "none, minmod, gradient (default), weno5, weno5-ad (WENO: 1D only)")
        .value("--kernel", "NAME", "quintic (default) or cubic")
        .value("--reconstruction", "NAME", "contact SPH's: monotone (default), contact-point, extent")
        .value("--h-factor", "ETA", &format!("eta in h = eta (m/rho)^(1/D) (default {DEFAULT_H_FACTOR})"))
        .value("--cfl", "C", &format!("Courant number of the CFL-limited step (default {DEFAULT_CFL})"))
        .value("--gamma", "G", "ratio of specific heats (sod: the case's; rest: 1.4; sedov, noh, gresho: 5/3)")
        .value("--t-end", "T", "end time (sod: the case's; rest, gresho: 1; sedov: 0.05; noh: 0.6; square, kh: 2)")
        .value(
            "--boundary",
            "NAME",
            "periodic, wall or dummy: rest's enclosure (default periodic); sod's ends (default dummy)",
        )
        .value("--case", "NAME", &format!("sod: the states, domain, x0, gamma and end time of a 1D tube: {cases}"))
        .value("--left", "RHO,U,P", "sod: left state (default T42's; not with --case)")
        .value("--right", "RHO,U,P", "sod: right state (default T42's; not with --case)")
        .value("--x0", "X", "sod: the initial discontinuity (default T42's 0; not with --case)")
        .value("--domain", "A,B", "sod: the tube along x (default T42's -0.6,0.6; not with --case)")
        .value("--width", "W", "sod: the transverse period (default three kernel supports, whole cells)")
        .value("--energy", "E", "sedov: the blast's energy (default 1)")
        .value("--rho0", "RHO", "sedov: the ambient density (default 1)")
        .value("--p0", "P", "sedov, noh: the ambient pressure (default 1e-6)")
        .switch("--equal-mass", "square, kh: the dense region on a finer lattice (about equal masses)")
        .value("--bulk", "VX,VY[,VZ]", "a uniform velocity added to the scene (and its exact solution)")
        .value("--jitter", "F", "displace each particle by up to F lattice spacings per axis, 0 <= F <= 0.5")
        .value("--seed", "S", "seed of the jitter (default 0; needs --jitter)")
        .value("--density", "MODE", "summation (contact SPH's default) or continuity")
        .value("--evolve", "VAR", "the energy variable: internal (default) or total (total energy conserved to round-off)")
        .value("--timestep", "MODE", "global (default: every particle at the smallest step) or individual (power-of-two steps per particle)")
        .value("--spread", "S", "individual steps: the base step at most 2^S times the smallest step (default 10)")
        .switch("--threads", "all cores (with the rayon feature)")
        .value("--out", "FILE.csv", "write the final fluid: x,y[,z],rho,vx,vy[,vz],p,e,m,h, by particle id")
        .value("--vtk", "DIR", "write a VTK series DIR/NAME_NNNNN.vtu and DIR/NAME.pvd (the vtk feature; with --ranks each rank its pieces DIR/NAME_NNNNN_rRRRR.vtu, rank 0 DIR/NAME_NNNNN.pvtu)")
        .value("--every", "K", &format!("a VTK snapshot every K steps (default {DEFAULT_EVERY}; with --vtk)"))
        .value("--svg", "FILE.svg", "draw the final density (2D only): particles coloured by rho")
        .value("--png", "FILE.png", "not available: the examples' plotters has only its SVG backend (use --svg)")
        .note("Progress goes to standard error about once a second; the JSON line to standard output.")
}

/// Reads the flags (fails with exit status 2 on anything unusable).
pub fn parse(args: &Args) -> Options {
    let word = args.text("--scene").unwrap_or_else(|| fail(&format!("--scene is required ({})", SCENES.join(", "))));
    let dim = args.choice("--dim", &[("2", 2usize), ("3", 3)]).unwrap_or(2);
    if !SCENES.contains(&word) {
        fail(&format!("--scene: unknown scene `{word}` (one of {})", SCENES.join("|")));
    }
    if args.has("--png") {
        fail("--png: not available (the examples' plotters is built with its SVG backend only): use --svg FILE.svg");
    }
    let lattice = args.get("--lattice", "one of square|hex|cubic|fcc", LatticeKind::parse).unwrap_or(if dim == 2 {
        LatticeKind::Square
    } else {
        LatticeKind::Cubic
    });
    if !lattice.fits(dim) {
        fail(&format!("--lattice {} does not exist in {dim}D", lattice.name()));
    }
    let limiter = args
        .get("--limiter", "one of none|minmod|gradient|weno5|weno5-ad", LimiterChoice::parse)
        .unwrap_or(LimiterChoice::Gradient);
    let kernels = [("quintic", KernelChoice::Quintic), ("cubic", KernelChoice::Cubic)];
    let kernel = args.choice("--kernel", &kernels).unwrap_or(KernelChoice::Quintic);
    let eta = args.number_where("--h-factor", "a number above 0", |x| x > 0.0).unwrap_or(DEFAULT_H_FACTOR);
    let cfl = args.number_where("--cfl", "a number above 0", |x| x > 0.0).unwrap_or(DEFAULT_CFL);
    let t_end = args.number_where("--t-end", "a number above 0", |x| x > 0.0);
    let boundaries =
        [("periodic", BoundaryWord::Periodic), ("wall", BoundaryWord::Wall), ("dummy", BoundaryWord::Dummy)];
    let boundary = args.choice("--boundary", &boundaries);
    let n = args.number_where("--n", "a number of at least 2", |x| x >= 2.0);
    let gamma = args.number_where("--gamma", "a number above 1", |x| x > 1.0);
    let (scene, n, gamma, boundary) = match word {
        "sod" => {
            let tube = tube(args, gamma, t_end);
            let (a, b) = tube.domain;
            let own = tube.particles().map(|p| p.len() as f64 / (b - a)).unwrap_or(100.0);
            let n = n.unwrap_or(if dim == 2 { own } else { SOD_N_3D });
            let g = tube.gamma;
            (SceneChoice::Sod(tube), n, g, boundary.unwrap_or(BoundaryWord::Dummy))
        }
        _ => {
            for flag in ["--case", "--left", "--right", "--x0", "--domain", "--width"] {
                args.refuse(flag, &format!("--scene {word} (a tube's flag)"));
            }
            if word != "sedov" {
                for flag in ["--energy", "--rho0"] {
                    args.refuse(flag, &format!("--scene {word} (sedov's flag)"));
                }
            }
            if word != "square" && word != "kh" && args.has("--equal-mass") {
                fail(&format!("--equal-mass: --scene {word} has no such choice (square's and kh's flag)"));
            }
            if word == "rest" || word == "gresho" || word == "square" || word == "kh" {
                args.refuse("--p0", &format!("--scene {word} (sedov's and noh's flag)"));
            }
            if word != "rest" && boundary.is_some() {
                fail(&format!(
                    "--boundary: --scene {word} has its own (sedov, gresho, square, kh: periodic; noh: open)"
                ));
            }
            let p0 = args.number_where("--p0", "a number above 0", |x| x > 0.0).unwrap_or(1e-6);
            let g = gamma.unwrap_or(5.0 / 3.0);
            match word {
                "rest" => (
                    SceneChoice::Rest,
                    n.unwrap_or(REST_N[dim - 2]),
                    gamma.unwrap_or(1.4),
                    boundary.unwrap_or(BoundaryWord::Periodic),
                ),
                "sedov" => {
                    let energy = args.number_where("--energy", "a number above 0", |x| x > 0.0).unwrap_or(1.0);
                    let rho0 = args.number_where("--rho0", "a number above 0", |x| x > 0.0).unwrap_or(1.0);
                    (SceneChoice::Sedov { energy, rho0, p0 }, n.unwrap_or(SEDOV_N[dim - 2]), g, BoundaryWord::Periodic)
                }
                "noh" => (SceneChoice::Noh { p0 }, n.unwrap_or(NOH_N[dim - 2]), g, BoundaryWord::Open),
                "square" | "kh" => {
                    if dim != 2 {
                        fail(&format!("--scene {word} is a 2D problem (--dim 2)"));
                    }
                    if args.has("--gamma") {
                        fail(&format!("--gamma: the {word} problem's is 5/3"));
                    }
                    let equal_mass = args.has("--equal-mass");
                    let scene =
                        if word == "kh" { SceneChoice::Kh { equal_mass } } else { SceneChoice::Square { equal_mass } };
                    (scene, n.unwrap_or(SQUARE_N), 5.0 / 3.0, BoundaryWord::Periodic)
                }
                _ => {
                    if dim != 2 {
                        fail("--scene gresho is a 2D problem (--dim 2)");
                    }
                    (SceneChoice::Gresho, n.unwrap_or(GRESHO_N), g, BoundaryWord::Periodic)
                }
            }
        }
    };
    let width = args.number_where("--width", "a number above 0", |x| x > 0.0);
    let shape = if dim == 2 { "VX,VY" } else { "VX,VY,VZ" };
    if !matches!(scene, SceneChoice::Sod(_) | SceneChoice::Rest | SceneChoice::Square { .. }) {
        args.refuse("--bulk", &format!("--scene {word} (scored about a fixed centre)"));
    }
    let bulk = args.numbers("--bulk", dim, shape);
    let jitter = args.number_where("--jitter", "a number in [0, 0.5]", |x| (0.0..=0.5).contains(&x)).unwrap_or(0.0);
    if args.has("--seed") && !args.has("--jitter") {
        fail("--seed needs --jitter");
    }
    let seed = args.count("--seed", 0).unwrap_or(0);
    if args.has("--every") && !args.has("--vtk") {
        fail("--every needs --vtk");
    }
    let every = args.count("--every", 1).unwrap_or(DEFAULT_EVERY);
    let vtk = args.text("--vtk").map(String::from);
    if vtk.is_some() && !cfg!(feature = "vtk") {
        fail("--vtk needs the vtk feature (cargo run --features vtk ...)");
    }
    let ranks::Ranks { ranks, mpi, by_id, rebalance } = ranks::parse(args);
    let svg = args.text("--svg").map(String::from);
    if svg.is_some() && dim != 2 {
        fail("--svg draws 2D scenes only");
    }
    Options {
        scene,
        dim,
        n,
        lattice,
        limiter,
        kernel,
        reconstruction: args
            .get("--reconstruction", "one of monotone|contact-point|extent", Reconstruction::parse)
            .unwrap_or_default(),
        eta,
        cfl,
        gamma,
        t_end,
        boundary,
        width,
        bulk,
        jitter: (jitter, seed),
        threads: args.has("--threads"),
        density: args
            .choice("--density", &[("summation", DensityMode::Summation), ("continuity", DensityMode::Continuity)]),
        energy: args
            .choice("--evolve", &[("internal", EnergyVariable::Internal), ("total", EnergyVariable::Total)])
            .unwrap_or_default(),
        stepping: args
            .choice("--timestep", &[("global", false), ("individual", true)])
            .filter(|&individual| individual)
            .map(|_| {
                let mut steps = IndividualSteps::new();
                if let Some(s) = args.size("--spread", 0) {
                    steps = steps.with_spread(s as u32);
                }
                Stepping::Individual(steps)
            })
            .unwrap_or_default(),
        out: args.text("--out").map(String::from),
        ranks,
        mpi,
        by_id,
        rebalance,
        vtk,
        every,
        svg,
    }
}

/// The tube of `sod`: `--case` (default T42), or T42 with the states,
/// domain, x0 and gamma given; then the end time.
fn tube(args: &Args, gamma: Option<f64>, t_end: Option<f64>) -> ShockTube {
    let state = |flag| args.numbers(flag, 3, "RHO,U,P").map(|v| Primitive::new(v[0], v[1], v[2]));
    let mut tube = match args.text("--case") {
        Some(name) => {
            for flag in ["--left", "--right", "--gamma", "--domain", "--x0"] {
                args.refuse(flag, "--case");
            }
            cases::by_name(name)
                .unwrap_or_else(|| fail(&format!("--case: unknown tube `{name}` (one of {})", cases::NAMES.join(", "))))
        }
        None => {
            let mut t = cases::t42();
            let custom = ["--left", "--right", "--gamma", "--domain", "--x0"].iter().any(|f| args.has(f));
            if custom {
                t.name = "custom".into();
            }
            if let Some(s) = state("--left") {
                t.left = s;
            }
            if let Some(s) = state("--right") {
                t.right = s;
            }
            if let Some(g) = gamma {
                t.gamma = g;
            }
            if let Some(d) = args.numbers("--domain", 2, "A,B") {
                t.domain = (d[0], d[1]);
            }
            if let Some(x0) = args.number("--x0") {
                t.x0 = x0;
            }
            t
        }
    };
    if let Some(t) = t_end {
        tube.t_end = t;
    }
    tube.validate().unwrap_or_else(|e| fail(&format!("invalid tube: {e}")));
    tube
}

/// A JSON number (`null` if not finite).
pub fn json_number(x: f64) -> String {
    if x.is_finite() { format!("{x:e}") } else { "null".into() }
}

/// One line of JSON, built field by field (keys and strings are plain words).
#[derive(Default)]
pub struct Json(Vec<String>);

impl Json {
    pub fn text(mut self, key: &str, v: &str) -> Self {
        let v = v.replace('\\', "\\\\").replace('"', "\\\"");
        self.0.push(format!("\"{key}\":\"{v}\""));
        self
    }

    pub fn int(mut self, key: &str, v: u64) -> Self {
        self.0.push(format!("\"{key}\":{v}"));
        self
    }

    pub fn num(mut self, key: &str, v: f64) -> Self {
        self.0.push(format!("\"{key}\":{}", json_number(v)));
        self
    }

    pub fn line(&self) -> String {
        format!("{{{}}}", self.0.join(","))
    }
}
