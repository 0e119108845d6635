//! Runs one scene in two or three dimensions and reports, as one line of
//! JSON on standard output: the multi-D counterpart of `shock_tube`.
//!
//! ```text
//! cargo run --release --example scene -- --scene sod --dim 2 --n 100
//! cargo run --release --example scene -- --scene sod --dim 3 --n 40 --lattice cubic --limiter minmod
//! cargo run --release --example scene -- --scene sod --case Toro2 --lattice hex --svg sod.svg
//! cargo run --release --example scene -- --scene rest --dim 2 --boundary wall --t-end 0.5 --jitter 0.1 --seed 7
//! cargo run --release --features vtk --example scene -- --scene sod --dim 3 --vtk out/sod3d --every 20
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
//! - `sedov`, `noh`, `gresho`, `square`, `kh`: the next issue's; refused ("not yet", exit 2).
//!
//! Flags (all but `--scene` optional):
//! - `--dim 2|3` (default 2); `--n N`: particles per unit length along $x$
//!   (sod: the 1D tube's own in 2D, T42: 500; 60 in 3D; rest: 50 in 2D, 20 in 3D)
//! - `--lattice square|hex|cubic|fcc` (default square in 2D, cubic in 3D;
//!   hex is 2D, fcc 3D; a lattice that does not fit the dimension is an error)
//! - `--limiter none|minmod|gradient|weno5|weno5-ad` (default gradient; the
//!   WENO limiters are 1D only and come back as the library's typed error)
//! - `--kernel quintic|cubic` (default quintic), `--h-factor ETA` ($h = \eta (m/\rho)^{1/D}$, default 1.2),
//!   `--cfl C` (default 0.8), `--gamma G`, `--t-end T`, `--boundary periodic|wall|dummy`
//! - `--width W` (sod's transverse period), `--bulk VX,VY[,VZ]` (a uniform
//!   velocity added to the scene and to its exact solution), `--jitter F`
//!   and `--seed S` (each particle displaced by up to F spacings per axis)
//! - `--threads` (`Execution::Parallel`, all cores with the `rayon` feature)
//! - `--out FILE.csv`: the final fluid, `output::write_csv` (header
//!   `x,y[,z],rho,vx,vy[,vz],p,e,m,h`, rows by particle id)
//! - `--vtk DIR --every K`: `output::vtk::VtkSeries` (feature `vtk`):
//!   `DIR/NAME_NNNNN.vtu` at $t = 0$, every K steps (default 10) and at the
//!   end, indexed by `DIR/NAME.pvd`
//! - `--svg FILE.svg` (2D only): the particles coloured by density, and for
//!   sod the density against $x$ with the exact profile (`--png` is refused:
//!   the examples' plotters has its SVG backend only)
//!
//! Every run uses the library's defaults for what no flag sets
//! (`scene::simulate` with `RunConfig::default()`: contact SPH with the
//! exact Riemann solver, summation density, adaptive $h$, leapfrog), so
//! `ns_per_pair` is the real default cost. With `--vtk` the run goes through
//! an `Integrator` built as `simulate` builds it, with the series as its
//! observer (`simulate` has no observer of the system), and `wall_s`
//! includes the writing.
//!
//! The JSON line has `scene` (`sod` or `rest`), `name` (the scene's, e.g.
//! `T42-2d`), `dim`, `lattice`, `limiter`, `kernel`, `h_factor`, `boundary`,
//! `n` (per unit length), `n_particles` (fluid), `t_end`, `steps`,
//! `pair_solves`, `wall_s` (the time stepping alone), `ns_per_pair`
//! (`wall_s / pair_solves` in ns) and the scene's metrics:
//! - sod: `case`, `l1_rho`, `l1_v` (mean $|v - v\_{exact}|$), `l1_p` against
//!   the exact planar solution over the particles whose $x$ lies in the 1D
//!   tool's window (the domain inset by 10 % of its length at each end,
//!   moved by the bulk velocity's $x$ times $t$), `window_n` (particles in
//!   it), and `max_transverse_over_c`: the largest $|v\_\perp| / c$ over the
//!   fluid ($v\_\perp$ the velocity's $y$, $z$ components less the bulk's;
//!   $c$ each particle's sound speed).
//! - rest: `max_v_over_c`, the largest $|v - v\_{bulk}| / c$ over the fluid,
//!   and `max_rho_dev`, the largest $|\rho - 1|$.
//!
//! Progress (step, $t$, $\Delta t$, pairs) goes to standard error about once
//! a second of wall time. A bad flag, a bad value, a WENO limiter in 2D or
//! 3D, or a failed run prints one line `error: ...` and exits with status 2.

#[path = "support/scene_cli.rs"]
mod scene_cli;

use contact_sph::boundary::{BoxBoundary, Wall};
use contact_sph::nalgebra::SVector;
use contact_sph::scene::multid::{Enclosure, PlanarLayout, Scene, planar_tube, rest};
use contact_sph::scene::{ErrorNorms, KernelChoice, RunConfig, Variant, simulate};
use contact_sph::{Execution, Kernel, ParticleSystem, StepInfo, TimeStep};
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
        SceneChoice::Rest => {
            let enclosure = match o.boundary {
                BoundaryWord::Periodic => Enclosure::Periodic,
                BoundaryWord::Wall => Enclosure::Walls,
                BoundaryWord::Dummy => Enclosure::Dummy,
            };
            let mut scene = rest::<D>(o.gamma, o.lattice, o.n, enclosure, o.eta, o.jitter).unwrap_or_else(|e| bad(e));
            if let Some(t) = o.t_end {
                scene.t_end = t;
            }
            scene
        }
    }
}

fn run<const D: usize>(o: &Options) {
    let mut scene = build_scene::<D>(o);
    let bulk: SVector<f64, D> = o.bulk.as_ref().map(|b| SVector::from_column_slice(b)).unwrap_or_else(SVector::zeros);
    if o.bulk.is_some() {
        scene = scene.with_bulk_velocity(bulk);
    }
    let sys = scene.build().unwrap_or_else(|e| fail(&format!("invalid scene: {e}")));
    let n_particles = sys.len();
    let cfg = RunConfig {
        variant: Variant::Contact(o.limiter),
        kernel: o.kernel,
        execution: if o.threads { Execution::Parallel } else { Execution::Serial },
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
    let Scene { name, boundary, t_end, exact, .. } = scene;
    let dt = TimeStep::Cfl(o.cfl);
    let mut progress = Progress::new(&name);
    let result = match &o.vtk {
        Some(dir) => simulate_to_vtk(sys, boundary, t_end, dt, &cfg, dir, &name, o.every, &mut progress),
        None => simulate(sys, boundary, t_end, dt, &cfg, &mut |info: &StepInfo| progress.tick(info)),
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
        .text("boundary", o.boundary.name())
        .num("n", o.n)
        .int("n_particles", n_particles as u64)
        .num("t_end", t_end)
        .int("steps", outcome.steps)
        .int("pair_solves", outcome.pair_solves)
        .num("wall_s", outcome.wall_s)
        .num("ns_per_pair", outcome.wall_s / outcome.pair_solves as f64 * 1e9);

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
    }

    if let Some(path) = &o.svg {
        let exact = exact.as_deref();
        let profile_exact = match (&o.scene, exact) {
            (SceneChoice::Sod(tube), Some(ex)) => {
                let (a, b) = tube.domain;
                Some(
                    (0..=2000)
                        .map(|k| {
                            let x = a + (b - a) * k as f64 / 2000.0;
                            let mut p = SVector::<f64, D>::zeros();
                            p[0] = x;
                            (x, ex.state(&p, t_end).rho)
                        })
                        .collect::<Vec<_>>(),
                )
            }
            _ => None,
        };
        let points: Vec<(f64, f64, f64)> =
            (0..sys.len()).map(|i| (sys.positions()[i][0], sys.positions()[i][1], sys.densities()[i])).collect();
        let (lo, hi) = box_of::<D>(o, sys);
        let title = format!("{name}, {} lattice, {}, t = {t_end}", o.lattice.name(), o.limiter.name());
        density_svg(path, &title, &points, lo, hi, o.n, window, profile_exact.as_deref())
            .unwrap_or_else(|e| fail(&format!("cannot write {path}: {e}")));
    }
    println!("{}", json.line());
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

#[cfg(feature = "vtk")]
mod vtk_run {
    //! The run with a VTK series as its observer: an `Integrator` built as
    //! `scene::simulate` builds it (the same scheme from the same choices).
    use super::Progress;
    use contact_sph::boundary::BoundaryHandler;
    use contact_sph::output::OutputError;
    use contact_sph::output::vtk::VtkSeries;
    use contact_sph::scene::{KernelChoice, LimiterVisitor, RunConfig, RunOutcome};
    use contact_sph::{
        ContactSph, CubicSpline, Error, ExactRiemannSolver, Integrator, Kernel, Limiter, Observer, ParticleSystem,
        Quintic, Scheme, StepInfo, TimeStep,
    };
    use std::time::Instant;

    struct Watch<'a> {
        series: VtkSeries,
        progress: &'a mut Progress,
    }

    impl<const D: usize> Observer<D> for Watch<'_> {
        fn observe(&mut self, sys: &ParticleSystem<D>, info: &StepInfo) -> Result<(), OutputError> {
            self.progress.tick(info);
            self.series.observe(sys, info)
        }
    }

    struct Run<'a, const D: usize, B> {
        sys: ParticleSystem<D>,
        boundary: B,
        t_end: f64,
        dt: TimeStep,
        cfg: &'a RunConfig,
        watch: Watch<'a>,
        every: u64,
    }

    impl<const D: usize, B: BoundaryHandler<D>> Run<'_, D, B> {
        fn with_scheme<S: Scheme<D>>(self, scheme: S) -> Result<RunOutcome<D>, Error> {
            let Run { mut sys, boundary, t_end, dt, cfg, mut watch, every } = self;
            let name = scheme.name();
            let mut integ = Integrator::new(scheme, boundary, dt, &mut sys)?
                .with_execution(cfg.execution)
                .with_method(cfg.method)
                .with_step_limit(cfg.max_steps.unwrap_or(u64::MAX));
            let initial = sys.clone();
            let start = Instant::now();
            watch.series.write(&sys, 0.0)?;
            let stats = integ.run_until(&mut sys, t_end, &mut watch)?;
            if !stats.steps.is_multiple_of(every) {
                watch.series.write(&sys, integ.time())?;
            }
            let wall_s = start.elapsed().as_secs_f64();
            Ok(RunOutcome {
                initial,
                system: sys,
                steps: stats.steps,
                pair_solves: stats.pair_evaluations,
                wall_s,
                scheme: name,
            })
        }
    }

    struct WithKernel<'a, const D: usize, B, K> {
        run: Run<'a, D, B>,
        kernel: K,
    }

    impl<const D: usize, B: BoundaryHandler<D>, K: Kernel<D>> LimiterVisitor<D> for WithKernel<'_, D, B, K> {
        type Output = Result<RunOutcome<D>, Error>;
        fn visit<L: Limiter<D>>(self, limiter: L) -> Self::Output {
            let cfg = self.run.cfg;
            let s = ContactSph::new(self.kernel, ExactRiemannSolver::new(), limiter, cfg.weights)?
                .with_reconstruction(cfg.reconstruction);
            let s = match cfg.density {
                Some(d) => s.with_density(d),
                None => s,
            };
            self.run.with_scheme(s)
        }
    }

    /// Runs contact SPH with `cfg`'s limiter and kernel, writing the series
    /// `dir/name_NNNNN.vtu` at the start, every `every` steps and at the end.
    #[allow(clippy::too_many_arguments)]
    pub fn simulate_to_vtk<const D: usize, B: BoundaryHandler<D>>(
        sys: ParticleSystem<D>,
        boundary: B,
        t_end: f64,
        dt: TimeStep,
        cfg: &RunConfig,
        dir: &str,
        name: &str,
        every: u64,
        progress: &mut Progress,
    ) -> Result<RunOutcome<D>, Error> {
        let contact_sph::scene::Variant::Contact(limiter) = cfg.variant else {
            unreachable!("the scene tool runs contact SPH")
        };
        let series = VtkSeries::new(dir, name, every)?;
        let run = Run { sys, boundary, t_end, dt, cfg, watch: Watch { series, progress }, every };
        match cfg.kernel {
            KernelChoice::Quintic => limiter.visit(WithKernel { run, kernel: Quintic }),
            KernelChoice::Cubic => limiter.visit(WithKernel { run, kernel: CubicSpline }),
        }
    }
}

#[cfg(feature = "vtk")]
use vtk_run::simulate_to_vtk;

/// Without the `vtk` feature `--vtk` is refused when the flags are read.
#[cfg(not(feature = "vtk"))]
#[allow(clippy::too_many_arguments)]
fn simulate_to_vtk<const D: usize>(
    _: ParticleSystem<D>,
    _: BoxBoundary<D>,
    _: f64,
    _: TimeStep,
    _: &RunConfig,
    _: &str,
    _: &str,
    _: u64,
    _: &mut Progress,
) -> Result<contact_sph::scene::RunOutcome<D>, contact_sph::Error> {
    unreachable!("--vtk is refused without the vtk feature")
}

/// Viridis, sampled at nine points and interpolated linearly: `s` in [0, 1].
fn viridis(s: f64) -> plotters::style::RGBColor {
    const P: [(f64, f64, f64); 9] = [
        (68.0, 1.0, 84.0),
        (71.0, 44.0, 122.0),
        (59.0, 81.0, 139.0),
        (44.0, 113.0, 142.0),
        (33.0, 144.0, 141.0),
        (39.0, 173.0, 129.0),
        (92.0, 200.0, 99.0),
        (170.0, 220.0, 50.0),
        (253.0, 231.0, 37.0),
    ];
    let s = if s.is_finite() { s.clamp(0.0, 1.0) } else { 0.0 } * (P.len() - 1) as f64;
    let k = (s.floor() as usize).min(P.len() - 2);
    let f = s - k as f64;
    let mix = |a: f64, b: f64| (a + f * (b - a)).round() as u8;
    plotters::style::RGBColor(mix(P[k].0, P[k + 1].0), mix(P[k].1, P[k + 1].1), mix(P[k].2, P[k + 1].2))
}

/// The picture: particles at `(x, y)` coloured by density on the box
/// `lo`..`hi` with a colour bar, and for a tube (`profile`: the exact
/// density along x) the density of every particle against x beneath it,
/// the scoring window's ends dashed.
#[allow(clippy::too_many_arguments)]
fn density_svg(
    path: &str,
    title: &str,
    points: &[(f64, f64, f64)],
    lo: (f64, f64),
    hi: (f64, f64),
    n: f64,
    window: Option<(f64, f64)>,
    profile: Option<&[(f64, f64)]>,
) -> Result<(), String> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let (lx, ly) = (hi.0 - lo.0, hi.1 - lo.1);
    let plot_w = 900.0;
    // Keep the aspect ratio while the box is not too thin or too tall.
    let plot_h = (plot_w * ly / lx).clamp(140.0, 900.0);
    let map_h = plot_h as u32 + 90;
    let prof_h = if profile.is_some() { 340 } else { 0 };
    let width = plot_w as u32 + 220;
    let root = SVGBackend::new(path, (width, map_h + prof_h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (map_area, prof_area) = root.split_vertically(map_h);
    let (map_area, bar_area) = map_area.split_horizontally(plot_w as u32 + 90);

    let (rmin, rmax) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.2), b.max(p.2)));
    let span = (rmax - rmin).max(1e-12 * rmax.abs().max(1.0));
    let colour = |r: f64| viridis((r - rmin) / span);

    let mut chart = ChartBuilder::on(&map_area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(lo.0..hi.0, lo.1..hi.1)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().disable_mesh().x_desc("x").y_desc("y").draw().map_err(|e| err(&e))?;
    // Half the spacing in pixels (the smaller of the two scales), at least a pixel.
    let px = (plot_w / lx).min(plot_h / ly) / n;
    let radius = (0.5 * px).ceil().clamp(1.0, 8.0) as i32;
    chart
        .draw_series(points.iter().map(|&(x, y, r)| Circle::new((x, y), radius, colour(r).filled())))
        .map_err(|e| err(&e))?;

    // The colour bar.
    let mut bar = ChartBuilder::on(&bar_area)
        .margin_top(40)
        .margin_bottom(40)
        .margin_right(10)
        .y_label_area_size(70)
        .caption("rho", ("sans-serif", 15))
        .build_cartesian_2d(0.0..1.0, rmin..rmin + span)
        .map_err(|e| err(&e))?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    let steps = 100;
    bar.draw_series((0..steps).map(|k| {
        let (a, b) = (rmin + span * k as f64 / steps as f64, rmin + span * (k + 1) as f64 / steps as f64);
        Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b)).filled())
    }))
    .map_err(|e| err(&e))?;

    if let Some(exact) = profile {
        let ymax = exact.iter().map(|p| p.1).fold(rmax, f64::max);
        let ymin = exact.iter().map(|p| p.1).fold(rmin, f64::min);
        let pad = 0.05 * (ymax - ymin).max(1e-12);
        let mut chart = ChartBuilder::on(&prof_area)
            .caption("density along x: every particle, and the exact planar solution", ("sans-serif", 15))
            .margin(10)
            .margin_right(110)
            .x_label_area_size(30)
            .y_label_area_size(55)
            .build_cartesian_2d(lo.0..hi.0, (ymin - pad)..(ymax + pad))
            .map_err(|e| err(&e))?;
        chart.configure_mesh().light_line_style(WHITE).x_desc("x").y_desc("rho").draw().map_err(|e| err(&e))?;
        let red = RGBColor(214, 39, 40);
        chart.draw_series(points.iter().map(|&(x, _, r)| Circle::new((x, r), 1, red.filled()))).map_err(|e| err(&e))?;
        chart.draw_series(LineSeries::new(exact.iter().copied(), BLACK.stroke_width(1))).map_err(|e| err(&e))?;
        if let Some((a, b)) = window {
            for x in [a, b] {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(x, ymin - pad), (x, ymax + pad)],
                        4,
                        4,
                        RGBColor(120, 120, 120).into(),
                    ))
                    .map_err(|e| err(&e))?;
            }
        }
    }
    root.present().map_err(|e| err(&e))
}
