//! Runs one scene in two or three dimensions and reports, as one line of
//! JSON on standard output: the multi-D counterpart of `shock_tube`.
//!
//! ```text
//! cargo run --release --example scene -- --scene sod --dim 2 --n 100
//! cargo run --release --example scene -- --scene sod --dim 3 --n 40 --lattice cubic --limiter minmod
//! cargo run --release --example scene -- --scene sod --case Toro2 --lattice hex --svg sod.svg
//! cargo run --release --example scene -- --scene rest --dim 2 --boundary wall --t-end 0.5 --jitter 0.1 --seed 7
//! cargo run --release --features vtk --example scene -- --scene sod --dim 3 --vtk out/sod3d --every 20
//! cargo run --release --example scene -- --scene sedov --dim 3 --evolve total
//! cargo run --release --example scene -- --scene gresho --reconstruction contact-point --svg gresho.svg
//! cargo run --release --example scene -- --help
//! ```
//!
//! Scenes (`--scene`, required):
//! - `sod`: a 1D shock tube laid out along $x$ (`scene::multid::planar_tube`):
//!   the tube's states on one lattice of equal spacing (masses $\rho V$),
//!   periodic across with period `--width` (default: three kernel supports
//!   of $h = \eta\\,\Delta$, in whole cells, as `PlanarLayout` decides), its
//!   ends closed by `--boundary` (default dummy particles; `periodic` makes
//!   the tube a ring whose second discontinuity at the ends sends waves into
//!   the window, scored all the same). States, domain, $x\_0$, $\gamma$ and
//!   end time are T42's unless `--case NAME` names another 1D tube (T41 ...
//!   T45, T43g3, T42each, Toro1 ... Toro5) or `--left --right --x0 --domain
//!   --gamma` change T42's (not with `--case`).
//! - `rest`: a uniform gas at rest, $\rho = p = 1$, in the unit box
//!   (`scene::multid::rest`), enclosed by `--boundary` (default periodic),
//!   end time 1.
//! - `sedov`: the Sedov-Taylor blast (`scene::multid::sedov`): $\rho\_0$
//!   (`--rho0`, default 1) and $p\_0$ (`--p0`, default $10^{-6}$) in the
//!   periodic unit box, energy `--energy` (default 1) in the particles within
//!   2.5 spacings of the centre, $\gamma = 5/3$, end time 0.05; `--n`
//!   default 64 in 2D, 32 in 3D.
//! - `noh`: Noh's implosion (`scene::multid::noh`) on $\[-1, 1\]^D$ with open
//!   faces, inflow speed 1, $p\_0$ = `--p0`, end time 0.6; `--n` default 50
//!   (PySPH's 100 by 100) in 2D, 20 in 3D.
//! - `gresho`: the Gresho-Chan vortex (`scene::multid::gresho`, 2D only) in
//!   the periodic unit square, end time 1; `--n` default 64.
//! - `square`: the square test of Saitoh and Makino (`scene::multid::square_test`,
//!   2D only): density 4 inside a centred square of side 1/2, 1 outside,
//!   pressure 2.5, periodic, end time 2; `--equal-mass` puts the square on
//!   a lattice refined twice per axis; `--bulk` moves it; `--n` default 64.
//! - `kh`: McNally, Lyra and Passy's Kelvin-Helmholtz problem
//!   (`scene::kelvin_helmholtz`, 2D only): smooth shear layers at
//!   $y = 1/4, 3/4$, densities 1 and 2, seeded mode $k = 4\pi$, end time 2;
//!   `--equal-mass` puts the dense band on a lattice $\sqrt2$ finer; `--n` default 64.
//!
//! Flags (all but `--scene` optional):
//! - `--dim 2|3` (default 2); `--n N`: particles per unit length along $x$
//!   (sod: the 1D tube's own in 2D, T42: 500; 60 in 3D; rest: 50 in 2D, 20 in 3D)
//! - `--lattice square|hex|cubic|fcc` (default square in 2D, cubic in 3D;
//!   hex is 2D, fcc 3D; a lattice that does not fit the dimension is an error)
//! - `--limiter none|minmod|gradient|weno5|weno5-ad` (default gradient; the
//!   WENO limiters are 1D only and come back as the library's typed error)
//! - `--reconstruction monotone|contact-point|extent` (contact SPH's reach
//!   and bound, `scheme::Reconstruction`; default monotone)
//! - `--density summation|continuity` (default: contact SPH's, summation)
//! - `--evolve internal|total`: the energy variable (`EnergyVariable`;
//!   total conserves total energy to round-off)
//! - `--timestep global|individual`: one step for all particles (default)
//!   or power-of-two individual steps (`Stepping::Individual`); `--spread S`:
//!   their base step at most $2^S$ times the smallest step (default 10)
//! - `--kernel quintic|cubic` (default quintic), `--h-factor ETA` ($h = \eta (m/\rho)^{1/D}$, default 1.2),
//!   `--cfl C` (default 0.8), `--gamma G`, `--t-end T`, `--boundary periodic|wall|dummy`
//! - `--width W` (sod's transverse period), `--bulk VX,VY[,VZ]` (a uniform
//!   velocity added to the scene and to its exact solution), `--jitter F`
//!   and `--seed S` (each particle displaced by up to F spacings per axis)
//! - `--threads` (`Execution::Parallel`, all cores with the `rayon` feature;
//!   in a distributed run, threads inside every rank)
//! - `--ranks N`: a distributed run (`scene::simulate_distributed`) on N
//!   ranks, threads of this process; with `--mpi` (feature `mpi`) the ranks
//!   of the MPI job (`mpirun -np N ... --mpi --ranks N`; another world size
//!   is an error). Rank 0 holds every particle at the start, writes the CSV
//!   (gathered, rows by id) and the JSON line. Every boundary (periodic,
//!   walls, dummy particles); global steps only
//! - `--rebalance X` (with `--ranks`): decompose again whenever the largest
//!   rank holds more than X times the mean
//! - `--sum-order storage|id` (default storage): `id` sums every particle's
//!   terms in id order, as a distributed run does, so the CSV of a
//!   one-process run equals a distributed run's byte for byte
//! - `--out FILE.csv`: the final fluid, `output::write_csv` (header
//!   `x,y[,z],rho,vx,vy[,vz],p,e,m,h`, rows by particle id)
//! - `--vtk DIR --every K`: `output::vtk::VtkSeries` (feature `vtk`):
//!   `DIR/NAME_NNNNN.vtu` at $t = 0$, every K steps (default 10) and at the
//!   end, indexed by `DIR/NAME.pvd`; with `--ranks` every rank writes its
//!   own particles, `DIR/NAME_NNNNN_rRRRR.vtu`, and rank 0 the master files
//!   `DIR/NAME_NNNNN.pvtu` (`VtkSeries::pieces`) that ParaView opens
//! - `--svg FILE.svg` (2D only): the particles coloured by density, and
//!   beneath them every particle against the exact solution: sod's density
//!   against $x$, sedov's and noh's density against the radius, gresho's
//!   $v\_\varphi$ against the radius (`--png` is refused:
//!   the examples' plotters has its SVG backend only)
//!
//! Every run uses the library's defaults for what no flag sets
//! (`scene::simulate` with `RunConfig::default()`: contact SPH with the
//! exact Riemann solver, summation density, adaptive $h$, leapfrog), so
//! `ns_per_pair` is the real default cost. With `--vtk` the run is
//! `scene::simulate_observed` with the series as its observer, and `wall_s`
//! includes the writing.
//!
//! The JSON line has `scene`, `name` (the scene's, e.g.
//! `T42-2d`), `dim`, `lattice`, `limiter`, `kernel`, `h_factor`, `reconstruction`, `boundary`,
//! `n` (per unit length), `n_particles` (fluid), `t_end`, `steps`,
//! `pair_solves`, `updates` (particle updates), `evaluations`, `timestep`, `wall_s` (the time stepping alone), `ns_per_pair`
//! (`wall_s / pair_solves` in ns), `sum_order`, for a distributed run `ranks`,
//! `comm` (threads or mpi), `bytes_per_step` and `exchanges_per_step` (all
//! ranks together), `imbalance` (largest rank over the mean, at the end),
//! `halo_fraction` (halo copies over owned particles) and `rebalances`
//! (its `pair_solves` sums the ranks', a pair across two ranks counted on
//! both), and the scene's metrics:
//! - sod: `case`, `l1_rho`, `l1_v` (mean $|v - v\_{exact}|$), `l1_p` against
//!   the exact planar solution over the particles whose $x$ lies in the 1D
//!   tool's window (the domain inset by 10 % of its length at each end,
//!   moved by the bulk velocity's $x$ times $t$), `window_n` (particles in
//!   it), and `max_transverse_over_c`: the largest $|v\_\perp| / c$ over the
//!   fluid ($v\_\perp$ the velocity's $y$, $z$ components less the bulk's;
//!   $c$ each particle's sound speed).
//! - rest: `max_v_over_c`, the largest $|v - v\_{bulk}| / c$ over the fluid,
//!   and `max_rho_dev`, the largest $|\rho - 1|$.
//! - sedov (`scene::radial::SedovScore`): `shock_radius` (half maximum of
//!   the radially binned density, bins of one spacing), `exact_radius`,
//!   `radius_error` (relative), `binned_peak`, `smoothed_exact_peak` (the
//!   exact profile smoothed by the run's kernel at the peak bin's $h$),
//!   `l1_rho` (mean $|\rho - \rho\_{exact}|$ over $r < 1.2 R$),
//!   `anisotropy` (spread of the shock radius over 16 sectors), `min_p`.
//! - noh (`NohScore`): `mean_rho_shocked` (over $0.25$ to $0.9 R\_s$),
//!   `exact_rho_shocked`, `centre_rho` and `centre_deficit` (within
//!   $0.25 R\_s$), `shock_radius`, `exact_radius`, `radius_error`.
//! - gresho (`GreshoScore`): `l1_vphi` and `l1_p` over $r < 0.5$, `vortex_n`.
//! - square: `l1_rho` against the advected square, `p_dev_end` and
//!   `max_p_dev_after_0_1` (the largest $|p - 2.5|/2.5$ at the end, and
//!   over every step from $t = 0.1$; not with `--vtk`), `inside_fraction`
//!   (of the particles that started in the square, those inside the
//!   advected square at the end).
//! - kh: `mode_amplitude` (McNally et al.'s $M$), `linear_amplitude` (the
//!   linearised equations' $M$ for the same seed at the end time),
//!   `amplitude_ratio`, `linear_growth_rate` (the eigenmode's, 2.82).
//! - every scene: `energy_drift`, the relative change of total energy.
//!
//! Progress (step, $t$, $\Delta t$, pairs) goes to standard error about once
//! a second of wall time. A bad flag, a bad value, a WENO limiter in 2D or
//! 3D, or a failed run prints one line `error: ...` and exits with status 2.

#[path = "support/picture.rs"]
mod picture;
#[path = "support/scene_cli.rs"]
mod scene_cli;

use contact_sph::boundary::{BoxBoundary, Wall};
use contact_sph::distributed::Halo;
use contact_sph::nalgebra::SVector;
use contact_sph::output::OutputError;
use contact_sph::scene::multid::{Enclosure, PlanarLayout, Scene, gresho, noh, planar_tube, rest, sedov, square_test};
use contact_sph::scene::radial::{GreshoScore, NohScore, SedovScore, azimuthal_samples, samples};
use contact_sph::scene::square::{PressureWatch, inside_fraction};
use contact_sph::scene::{DistributedOutcome, RunOutcome, simulate_distributed};
use contact_sph::scene::{
    ErrorNorms, ExactSolution, Gresho, KH_SEED_AMPLITUDE, KernelChoice, Noh, RunConfig, Sedov, ShearLayer, Variant,
    kelvin_helmholtz, linear_growth_rate, mode_amplitude, simulate_observed,
};
use contact_sph::{Execution, Kernel, ParticleSystem, StepInfo, SumOrder, TimeStep};
use picture::{Panel, density_svg, radial_panel};
use scene_cli::{BoundaryWord, Json, Options, SceneChoice, fail};
use std::time::{Duration, Instant};

fn main() {
    let args = scene_cli::spec().parse_env();
    let opts = scene_cli::parse(&args);
    match opts.dim {
        2 => run::<2>(&opts),
        3 => run::<3>(&opts),
        d => fail(&format!("--dim {d}: 2 or 3")),
    }
}

/// Prints a progress line on standard error about once a second.
struct Progress {
    name: String,
    last: Instant,
}

impl Progress {
    fn new(name: &str) -> Self {
        Self { name: name.to_string(), last: Instant::now() }
    }

    fn tick(&mut self, info: &StepInfo) {
        if self.last.elapsed() >= Duration::from_secs(1) {
            eprintln!(
                "{}: step {} t = {:.6} dt = {:.3e} pairs {}",
                self.name, info.step, info.time, info.dt, info.pairs
            );
            self.last = Instant::now();
        }
    }
}

/// The kernel's support in units of $h$.
fn support<const D: usize>(kernel: KernelChoice) -> f64 {
    match kernel {
        KernelChoice::Quintic => Kernel::<D, f64>::support(&contact_sph::Quintic),
        KernelChoice::Cubic => Kernel::<D, f64>::support(&contact_sph::CubicSpline),
    }
}

/// The scene the options describe, before the bulk velocity.
fn build_scene<const D: usize>(o: &Options) -> Scene<D> {
    let bad = |e: contact_sph::Error| -> ! { fail(&format!("invalid scene: {e}")) };
    match &o.scene {
        SceneChoice::Sod(tube) => {
            let layout = PlanarLayout {
                kind: o.lattice,
                n: o.n,
                width: o.width,
                jitter: o.jitter,
                eta: o.eta,
                support: support::<D>(o.kernel),
            };
            let mut scene = planar_tube::<D>(tube, &layout).unwrap_or_else(|e| bad(e));
            if o.boundary != BoundaryWord::Dummy {
                // planar_tube closes x by dummy particles: the other ends instead, periodic across as it is.
                let (a, b) = tube.domain;
                let ends = BoxBoundary::<D>::new();
                let ends = match o.boundary {
                    BoundaryWord::Wall => ends.walls(0, Some(Wall::at_rest(a)), Some(Wall::at_rest(b))),
                    _ => ends.periodic(0, a, b),
                };
                let mut boundary = ends.unwrap_or_else(|e| bad(e.into()));
                for axis in 1..D {
                    boundary =
                        boundary.periodic(axis, scene.lo[axis], scene.hi[axis]).unwrap_or_else(|e| bad(e.into()));
                }
                scene.boundary = boundary;
            }
            scene
        }
        SceneChoice::Sedov { energy, rho0, p0 } => {
            let radius = scene_cli::SEDOV_DEPOSIT / o.n;
            let mut scene =
                sedov::<D>(o.gamma, o.lattice, o.n, o.eta, *energy, *rho0, *p0, radius).unwrap_or_else(|e| bad(e));
            if let Some(t) = o.t_end {
                scene.t_end = t;
            }
            scene
        }
        SceneChoice::Noh { p0 } => {
            let mut scene = noh::<D>(o.gamma, o.lattice, o.n, o.eta, *p0).unwrap_or_else(|e| bad(e));
            if let Some(t) = o.t_end {
                scene.t_end = t;
            }
            scene
        }
        SceneChoice::Kh { equal_mass } => {
            let mut scene =
                as_dim::<D>(kelvin_helmholtz(o.lattice, o.n, o.eta, *equal_mass).unwrap_or_else(|e| bad(e)));
            if let Some(t) = o.t_end {
                scene.t_end = t;
            }
            scene
        }
        SceneChoice::Square { equal_mass } => {
            let mut scene = as_dim::<D>(square_test(o.lattice, o.n, o.eta, *equal_mass).unwrap_or_else(|e| bad(e)));
            if let Some(t) = o.t_end {
                scene.t_end = t;
            }
            scene
        }
        SceneChoice::Gresho => {
            let scene = gresho(o.gamma, o.lattice, o.n, o.eta).unwrap_or_else(|e| bad(e));
            // gresho is 2D only (the flags refuse --dim 3): the same scene, typed for D.
            let mut scene = as_dim::<D>(scene);
            if let Some(t) = o.t_end {
                scene.t_end = t;
            }
            scene
        }
        SceneChoice::Rest => {
            let enclosure = match o.boundary {
                BoundaryWord::Periodic => Enclosure::Periodic,
                BoundaryWord::Wall => Enclosure::Walls,
                BoundaryWord::Dummy | BoundaryWord::Open => Enclosure::Dummy,
            };
            let mut scene = rest::<D>(o.gamma, o.lattice, o.n, enclosure, o.eta, o.jitter).unwrap_or_else(|e| bad(e));
            if let Some(t) = o.t_end {
                scene.t_end = t;
            }
            scene
        }
    }
}

/// A 2D scene as a `Scene<D>` when `D` is 2 (the tool's `run` is generic
/// over D; the flags make sure a 2D-only scene meets D = 2 alone).
fn as_dim<const D: usize>(scene: Scene<2>) -> Scene<D> {
    let boxed: Box<dyn std::any::Any> = Box::new(scene);
    *boxed.downcast::<Scene<D>>().unwrap_or_else(|_| fail("this scene is 2D only (--dim 2)"))
}

fn run<const D: usize>(o: &Options) {
    let mut scene = build_scene::<D>(o);
    let bulk: SVector<f64, D> = o.bulk.as_ref().map(|b| SVector::from_column_slice(b)).unwrap_or_else(SVector::zeros);
    if o.bulk.is_some() {
        scene = scene.with_bulk_velocity(bulk);
    }
    let sys = scene.build().unwrap_or_else(|e| fail(&format!("invalid scene: {e}")));
    let n_particles = sys.len();
    // The square test scores the pressure after t = 0.1 at every step, and the
    // dense particles of the initial state (as built) at the end.
    let is_square = matches!(o.scene, SceneChoice::Square { .. });
    let mut pressure = PressureWatch::new(0.1, 2.5);
    let built = if is_square { Some(sys.clone()) } else { None };
    let cfg = RunConfig {
        variant: Variant::Contact(o.limiter),
        kernel: o.kernel,
        execution: if o.threads { Execution::Parallel } else { Execution::Serial },
        energy: o.energy,
        stepping: o.stepping,
        reconstruction: o.reconstruction,
        density: o.density,
        sum_order: if o.by_id { SumOrder::ById } else { SumOrder::Storage },
        ..RunConfig::default()
    };
    // Open the outputs before the run, so that a path that cannot be written fails at once.
    let csv = o.out.as_ref().map(|path| {
        let file = std::fs::File::create(path).unwrap_or_else(|e| fail(&format!("cannot write {path}: {e}")));
        (path, std::io::BufWriter::new(file))
    });
    if let Some(path) = &o.svg {
        std::fs::File::create(path).unwrap_or_else(|e| fail(&format!("cannot write {path}: {e}")));
    }
    let centre = (scene.lo + scene.hi) * 0.5;
    let Scene { name, boundary, t_end, exact, .. } = scene;
    let dt = TimeStep::Cfl(o.cfl);
    let mut progress = Progress::new(&name);
    let mut spread = None;
    let result = if o.ranks.is_some() {
        match distributed(o, sys, &boundary, t_end, dt, &cfg, &name) {
            Some(Ok((outcome, d))) => {
                spread = Some(d);
                Ok(outcome)
            }
            Some(Err(e)) => Err(e),
            // An MPI rank other than 0: rank 0 reports.
            None => return,
        }
    } else {
        open_series(o, &name, None, &sys).and_then(|vtk| {
            let pressure = if is_square { Some(&mut pressure) } else { None };
            let mut watch = Watch { progress: Some(&mut progress), pressure, vtk, every: o.every, t_end };
            simulate_observed(sys, boundary, t_end, dt, &cfg, &mut watch)
        })
    };
    let outcome = result.unwrap_or_else(|e| fail(&e.to_string()));
    eprintln!("{name}: done, {} steps to t = {t_end} in {:.3} s", outcome.steps, outcome.wall_s);
    let sys = &outcome.system;

    if let Some((path, file)) = csv {
        contact_sph::output::write_csv(sys, file).unwrap_or_else(|e| fail(&format!("cannot write {path}: {e}")));
    }

    let mut json = Json::default()
        .text("scene", o.scene.word())
        .text("name", &name)
        .int("dim", D as u64)
        .text("lattice", o.lattice.name())
        .text("limiter", o.limiter.name())
        .text(
            "kernel",
            match o.kernel {
                KernelChoice::Quintic => "quintic",
                KernelChoice::Cubic => "cubic",
            },
        )
        .num("h_factor", o.eta)
        .text("reconstruction", o.reconstruction.name())
        .text("boundary", o.boundary.name())
        .num("n", o.n)
        .int("n_particles", n_particles as u64)
        .num("t_end", t_end)
        .int("steps", outcome.steps)
        .int("pair_solves", outcome.pair_solves)
        .int("updates", outcome.updates)
        .int("evaluations", outcome.evaluations)
        .text("timestep", if matches!(o.stepping, contact_sph::Stepping::Global) { "global" } else { "individual" })
        .num("wall_s", outcome.wall_s)
        .num("ns_per_pair", outcome.wall_s / outcome.pair_solves as f64 * 1e9)
        .text("sum_order", if o.by_id || o.ranks.is_some() { "id" } else { "storage" });
    if let Some(d) = &spread {
        json = json
            .int("ranks", d.ranks as u64)
            .text("comm", if o.mpi { "mpi" } else { "threads" })
            .num("bytes_per_step", d.bytes_per_step)
            .num("exchanges_per_step", d.exchanges_per_step)
            .num("imbalance", d.imbalance)
            .num("halo_fraction", d.halo_fraction)
            .int("rebalances", d.rebalances);
    }

    let gas = *sys.gas();
    let speed_ratio = |perp_only: bool| {
        (0..sys.len())
            .map(|i| {
                let dv = sys.velocities()[i] - bulk;
                let v2: f64 = (if perp_only { 1 } else { 0 }..D).map(|k| dv[k] * dv[k]).sum();
                v2.sqrt() / gas.sound_speed(sys.densities()[i], sys.pressures()[i])
            })
            .fold(0.0, f64::max)
    };
    let mut window = None;
    match &o.scene {
        SceneChoice::Sod(tube) => {
            let shift = bulk[0] * t_end;
            let w = tube.window();
            let w = (w.0 + shift, w.1 + shift);
            window = Some(w);
            let exact = exact.as_deref().expect("a planar tube has its exact solution");
            let e = ErrorNorms::of(sys, exact, t_end, |x| x[0] >= w.0 && x[0] <= w.1);
            json = json
                .text("case", &tube.name)
                .num("l1_rho", e.rho)
                .num("l1_v", e.u)
                .num("l1_p", e.p)
                .int("window_n", e.n as u64)
                .num("max_transverse_over_c", speed_ratio(true));
        }
        SceneChoice::Rest => {
            let dev = sys.densities().iter().map(|r| (r - 1.0).abs()).fold(0.0, f64::max);
            json = json.num("max_v_over_c", speed_ratio(false)).num("max_rho_dev", dev);
        }
        SceneChoice::Sedov { energy, rho0, .. } => {
            let blast = Sedov::<D>::new(o.gamma, *energy, *rho0, centre).unwrap_or_else(|e| fail(&e.to_string()));
            let m = match o.kernel {
                KernelChoice::Quintic => SedovScore::measure(sys, &blast, t_end, &contact_sph::Quintic),
                KernelChoice::Cubic => SedovScore::measure(sys, &blast, t_end, &contact_sph::CubicSpline),
            };
            json = json
                .num("shock_radius", m.shock_radius)
                .num("exact_radius", m.exact_radius)
                .num("radius_error", m.shock_radius / m.exact_radius - 1.0)
                .num("binned_peak", m.binned_peak)
                .num("smoothed_exact_peak", m.smoothed_exact_peak)
                .num("l1_rho", m.l1_rho)
                .num("anisotropy", m.anisotropy)
                .num("min_p", m.min_p);
        }
        SceneChoice::Noh { .. } => {
            let m = NohScore::measure(sys, &Noh::<D>::new(o.gamma, 1.0, 1.0, centre), t_end);
            json = json
                .num("mean_rho_shocked", m.mean_rho_shocked)
                .num("exact_rho_shocked", m.exact_rho_shocked)
                .num("centre_rho", m.centre_rho)
                .num("centre_deficit", m.centre_deficit)
                .num("shock_radius", m.shock_radius)
                .num("exact_radius", m.exact_radius)
                .num("radius_error", m.shock_radius / m.exact_radius - 1.0);
        }
        SceneChoice::Square { .. } => {
            let e =
                ErrorNorms::of(sys, exact.as_deref().expect("the square test has its exact solution"), t_end, |_| true);
            let built = built.as_ref().expect("kept for the square test");
            // The 2D system as such (D is 2 here: the flags refuse --dim 3).
            let (b2, s2): (&dyn std::any::Any, &dyn std::any::Any) = (built, sys);
            let (b2, s2) = (b2.downcast_ref::<ParticleSystem<2>>(), s2.downcast_ref::<ParticleSystem<2>>());
            let (b2, s2) = b2.zip(s2).unwrap_or_else(|| fail("the square test is 2D only"));
            let bulk2 = SVector::<f64, 2>::new(bulk[0], bulk[1]);
            json = json.num("l1_rho", e.rho).num("p_dev_end", PressureWatch::deviation(sys, 2.5));
            if o.ranks.is_none() {
                json = json.num("max_p_dev_after_0_1", pressure.worst);
            }
            json = json.num("inside_fraction", inside_fraction(b2, s2, 2.5, bulk2, t_end));
        }
        SceneChoice::Kh { .. } => {
            let s2: &dyn std::any::Any = sys;
            let s2 = s2.downcast_ref::<ParticleSystem<2>>().unwrap_or_else(|| fail("kh is 2D only"));
            let linear = ShearLayer::mcnally()
                .linear_amplitude(KH_SEED_AMPLITUDE, &[t_end], 512)
                .unwrap_or_else(|e| fail(&e.to_string()))[0];
            let m = mode_amplitude(s2);
            json = json
                .num("mode_amplitude", m)
                .num("linear_amplitude", linear)
                .num("amplitude_ratio", m / linear)
                .num("linear_growth_rate", linear_growth_rate());
        }
        SceneChoice::Gresho => {
            let m = GreshoScore::measure(sys, &Gresho::new(SVector::<f64, 2>::repeat(0.5)));
            json = json.num("l1_vphi", m.l1_vphi).num("l1_p", m.l1_p).int("vortex_n", m.n as u64);
        }
    }
    json = json
        .num("energy_drift", (sys.total_energy() - outcome.initial.total_energy()) / outcome.initial.total_energy());

    if let Some(path) = &o.svg {
        let panel = profile_panel::<D>(o, sys, exact.as_deref(), t_end, centre, window);
        let points: Vec<(f64, f64, f64)> =
            (0..sys.len()).map(|i| (sys.positions()[i][0], sys.positions()[i][1], sys.densities()[i])).collect();
        let (lo, hi) = box_of::<D>(o, sys);
        let title = format!("{name}, {} lattice, {}, t = {t_end}", o.lattice.name(), o.limiter.name());
        density_svg(path, &title, &points, lo, hi, o.n, panel.as_ref())
            .unwrap_or_else(|e| fail(&format!("cannot write {path}: {e}")));
    }
    println!("{}", json.line());
}

/// Runs the scene on `--ranks` ranks (`scene::simulate_distributed`): MPI's
/// world with `--mpi`, else threads of this process, rank 0 holding every
/// particle at the start; with `--vtk` every rank writes its pieces. Rank
/// 0's outcome (gathered in id order) and the run's figures; `None` on the
/// other MPI ranks.
#[allow(clippy::type_complexity)]
fn distributed<const D: usize>(
    o: &Options,
    sys: ParticleSystem<D>,
    boundary: &BoxBoundary<D>,
    t_end: f64,
    dt: TimeStep,
    cfg: &RunConfig,
    name: &str,
) -> Option<Result<(RunOutcome<D>, DistributedOutcome<D>), contact_sph::Error>> {
    let run = |comm: &mut dyn contact_sph::comm::Communicator| -> Result<DistributedOutcome<D>, contact_sph::Error> {
        let (rank, size) = (comm.rank(), comm.size());
        let share = if rank == 0 {
            sys.clone()
        } else {
            ParticleSystem::empty(*sys.gas(), sys.smoothing_rule()).expect("the scene's gas and smoothing rule")
        };
        let vtk = open_series(o, name, Some((rank, size)), &share)?;
        let mut progress = Progress::new(name);
        let progress = if rank == 0 { Some(&mut progress) } else { None };
        let mut watch = Watch { progress, pressure: None, vtk, every: o.every, t_end };
        let halo = Halo::for_box(comm, boundary)?;
        simulate_distributed(halo, share, t_end, dt, cfg, o.rebalance, &mut watch)
    };
    let ranks = scene_cli::ranks::Ranks { ranks: o.ranks, mpi: o.mpi, by_id: o.by_id, rebalance: o.rebalance };
    Some(ranks.run(&run)?.map(|mut d| {
        let outcome = d.outcome.take().expect("rank 0 gathers the outcome");
        (outcome, d)
    }))
}

/// The profile panel of a scene: sod's density against x; sedov's and
/// noh's density against the radius; gresho's azimuthal velocity against
/// the radius. Rest has none.
fn profile_panel<const D: usize>(
    o: &Options,
    sys: &ParticleSystem<D>,
    exact: Option<&(dyn ExactSolution<D> + Send + Sync)>,
    t: f64,
    centre: SVector<f64, D>,
    window: Option<(f64, f64)>,
) -> Option<Panel> {
    let exact = exact?;
    let rho_along = |r: f64| {
        let mut p = centre;
        p[0] += r;
        exact.state(&p, t).rho
    };
    let density = samples(sys, &centre).into_iter().map(|p| (p.r, p.rho));
    let caption = "density against radius: every particle, and the exact solution";
    Some(match &o.scene {
        SceneChoice::Sod(tube) => {
            let (a, b) = tube.domain;
            let at_x = |x: f64| {
                let mut p = SVector::<f64, D>::zeros();
                p[0] = x;
                exact.state(&p, t).rho
            };
            Panel {
                caption: "density along x: every particle, and the exact planar solution".into(),
                x_label: "x",
                y_label: "rho",
                x_range: (a, b),
                points: (0..sys.len()).map(|i| (sys.positions()[i][0], sys.densities()[i])).collect(),
                exact: (0..=2000).map(|k| a + (b - a) * k as f64 / 2000.0).map(|x| (x, at_x(x))).collect(),
                marks: window.map(|(a, b)| vec![a, b]).unwrap_or_default(),
            }
        }
        SceneChoice::Sedov { .. } => radial_panel(caption, "rho", 0.5, density, rho_along),
        SceneChoice::Noh { .. } => radial_panel(caption, "rho", 0.4, density, rho_along),
        SceneChoice::Gresho => {
            let vortex = Gresho::new(SVector::<f64, 2>::new(centre[0], centre[1]));
            let points = azimuthal_samples(sys, &vortex).into_iter().map(|(r, v, _)| (r, v));
            radial_panel(
                "azimuthal velocity against radius: every particle, and the exact vortex",
                "v_phi",
                0.5,
                points,
                Gresho::v_phi,
            )
        }
        SceneChoice::Square { .. } => {
            let points = (0..sys.len()).map(|i| (sys.positions()[i][0], sys.densities()[i])).collect();
            Panel {
                caption: "density of every particle against x, and the exact profile along y = 1/2".into(),
                x_label: "x",
                y_label: "rho",
                x_range: (0.0, 1.0),
                points,
                exact: (0..=2000).map(|k| k as f64 / 2000.0).map(|x| (x, rho_along(x - centre[0]))).collect(),
                marks: Vec::new(),
            }
        }
        SceneChoice::Rest | SceneChoice::Kh { .. } => return None,
    })
}

/// The box the picture shows: the particles' extent, padded by half a spacing.
fn box_of<const D: usize>(o: &Options, sys: &ParticleSystem<D>) -> ((f64, f64), (f64, f64)) {
    let pad = 0.5 / o.n;
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for p in sys.positions() {
        x = (x.0.min(p[0]), x.1.max(p[0]));
        y = (y.0.min(p[1]), y.1.max(p[1]));
    }
    ((x.0 - pad, y.0 - pad), (x.1 + pad, y.1 + pad))
}

/// What a run reports as it goes: progress (on rank 0), the square test's
/// pressure, and VTK snapshots every `every` steps and at the end.
struct Watch<'a> {
    progress: Option<&'a mut Progress>,
    pressure: Option<&'a mut PressureWatch>,
    vtk: Option<Series>,
    every: u64,
    t_end: f64,
}

impl<const D: usize> contact_sph::Observer<D> for Watch<'_> {
    fn observe(&mut self, sys: &ParticleSystem<D>, info: &StepInfo) -> Result<(), OutputError> {
        if let Some(p) = self.progress.as_deref_mut() {
            p.tick(info);
        }
        if let Some(p) = self.pressure.as_deref_mut() {
            p.observe(sys, info)?;
        }
        let last = info.time >= self.t_end * (1.0 - 1e-12);
        match &mut self.vtk {
            Some(series) if last || info.step.is_multiple_of(self.every) => series.write(sys, info.time),
            _ => Ok(()),
        }
    }
}

/// The `--vtk` series (`None` without the flag) with its first snapshot,
/// `sys` at $t = 0$: one process's, or with `piece` (rank, ranks) this
/// rank's pieces (`output::vtk::VtkSeries::pieces`).
#[cfg(feature = "vtk")]
fn open_series<const D: usize>(
    o: &Options,
    name: &str,
    piece: Option<(usize, usize)>,
    sys: &ParticleSystem<D>,
) -> Result<Option<Series>, contact_sph::Error> {
    let Some(dir) = &o.vtk else { return Ok(None) };
    let mut series = match piece {
        None => Series::new(dir, name, o.every)?,
        Some((rank, ranks)) => Series::pieces(dir, name, o.every, rank, ranks)?,
    };
    series.write(sys, 0.0)?;
    Ok(Some(series))
}

#[cfg(feature = "vtk")]
type Series = contact_sph::output::vtk::VtkSeries;

/// Without the `vtk` feature `--vtk` is refused when the flags are read.
#[cfg(not(feature = "vtk"))]
fn open_series<const D: usize>(
    _: &Options,
    _: &str,
    _: Option<(usize, usize)>,
    _: &ParticleSystem<D>,
) -> Result<Option<Series>, contact_sph::Error> {
    Ok(None)
}

/// No series without the `vtk` feature.
#[cfg(not(feature = "vtk"))]
enum Series {}

#[cfg(not(feature = "vtk"))]
impl Series {
    fn write<const D: usize>(&mut self, _: &ParticleSystem<D>, _: f64) -> Result<(), OutputError> {
        match *self {}
    }
}
