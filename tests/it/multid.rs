//! Contact SPH in 2D and 3D against exact solutions: gas at rest stays at
//! rest in periodic and closed boxes, planar shock tubes match the 1D run at
//! the same spacing (aligned with the lattice and along its diagonal), a gas
//! driven into a wall at an angle reflects as the exact solution says, and a
//! periodic box conserves mass, momentum and energy to round-off.

use contact_sph::boundary::{BoxBoundary, Wall};
use contact_sph::nalgebra::{SVector, Vector2};
use contact_sph::riemann::{ExactRiemannSolver, RiemannSampler};
use contact_sph::scene::lattice::{Lattice, LatticeKind, Region, Shape};
use contact_sph::scene::multid::{Enclosure, PlanarLayout, Scene, periodic_tube_2d, planar_tube, rest};
use contact_sph::scene::{
    DEFAULT_CFL, ErrorNorms, ExactProfile, ExactState, LimiterChoice, RunConfig, ShockTube, Variant, cases, simulate,
};
use contact_sph::*;

/// The largest $|v|/c$ over the fluid.
fn max_mach<const D: usize>(sys: &ParticleSystem<D>) -> f64 {
    let gas = *sys.gas();
    (0..sys.len())
        .map(|i| sys.velocities()[i].norm() / gas.sound_speed(sys.densities()[i], sys.pressures()[i]))
        .fold(0.0, f64::max)
}

/// The largest transverse speed (all but the first axis) over $c$.
fn max_transverse_mach<const D: usize>(sys: &ParticleSystem<D>) -> f64 {
    let gas = *sys.gas();
    (0..sys.len())
        .map(|i| {
            let v = sys.velocities()[i];
            let vt = (1..D).map(|k| v[k] * v[k]).sum::<f64>().sqrt();
            vt / gas.sound_speed(sys.densities()[i], sys.pressures()[i])
        })
        .fold(0.0, f64::max)
}

/// Steps a gas at rest `steps` times and returns the largest $|v|/c$ seen.
fn rest_run<const D: usize, L: Limiter<D>, K: Kernel<D> + 'static>(
    limiter: L,
    kernel: K,
    scene: &Scene<D>,
    steps: usize,
    cfl: f64,
) -> f64 {
    let mut sys = scene.build().unwrap();
    let scheme = ContactSph::<D>::with_limiter(limiter).with_kernel(kernel);
    let mut integ = Integrator::new(scheme, scene.boundary.clone(), TimeStep::Cfl(cfl), &mut sys).unwrap();
    let mut worst = 0.0f64;
    for _ in 0..steps {
        // A run that grows until a particle crosses a wall is as far from rest as can be.
        if integ.step(&mut sys).is_err() {
            return f64::INFINITY;
        }
        worst = worst.max(max_mach(&sys));
    }
    worst
}

#[test]
fn gas_at_rest_stays_at_rest_in_2d() {
    // 10,000 steps in a periodic box and in a walled box, on both 2D
    // lattices, with the reconstruction of each kind. (Dummy particles are
    // frozen at t = 0, so round-off in the fluid next to them is not
    // mirrored back: 5.6e-9 after 10,000 steps, see docs/boundaries.md.)
    for (kind, enclosure) in [
        (LatticeKind::Square, Enclosure::Periodic),
        (LatticeKind::Square, Enclosure::Walls),
        (LatticeKind::Hexagonal, Enclosure::Periodic),
    ] {
        let scene = rest::<2>(1.4, kind, 12.0, enclosure, 1.2, (0.0, 0)).unwrap();
        let m = rest_run(LimitedGradient, Quintic, &scene, 10_000, DEFAULT_CFL);
        assert!(m < 1e-10, "{kind:?} {enclosure:?}: |v|/c reached {m:.2e}");
    }
    let scene = rest::<2>(1.4, LatticeKind::Square, 12.0, Enclosure::Walls, 1.2, (0.0, 0)).unwrap();
    let m = rest_run(Minmod, Quintic, &scene, 10_000, DEFAULT_CFL);
    assert!(m < 1e-10, "minmod, walls: |v|/c reached {m:.2e}");
}

#[test]
fn gas_at_rest_stays_at_rest_in_3d() {
    // The default quintic at eta 1.2 and CFL 0.8. (The cubic spline at the same
    // CFL is not stable over such runs: see `the_cubic_spline_needs_a_smaller_step_in_3d`.)
    // The fcc box needs 10 per unit length: at 8 the quintic's reach exceeds half the period.
    for (kind, n, gamma) in
        [(LatticeKind::Cubic, 8.0, 5.0 / 3.0), (LatticeKind::Fcc, 10.0, 5.0 / 3.0), (LatticeKind::Cubic, 8.0, 1.4)]
    {
        let scene = rest::<3>(gamma, kind, n, Enclosure::Periodic, 1.2, (0.0, 0)).unwrap();
        let m = rest_run(LimitedGradient, Quintic, &scene, 1_000, DEFAULT_CFL);
        assert!(m < 1e-10, "{kind:?}, gamma {gamma}, periodic: |v|/c reached {m:.2e}");
    }
}

#[test]
fn gas_at_rest_stays_at_rest_in_a_walled_3d_box() {
    for gamma in [1.4, 5.0 / 3.0] {
        let scene = rest::<3>(gamma, LatticeKind::Cubic, 8.0, Enclosure::Walls, 1.2, (0.0, 0)).unwrap();
        let m = rest_run(LimitedGradient, Quintic, &scene, 1_000, DEFAULT_CFL);
        assert!(m < 1e-10, "gamma {gamma}, walls: |v|/c reached {m:.2e}");
    }
}

/// Measured (`docs/boundaries.md`): the cubic spline at eta 1.2 in a walled
/// 3D box at rest stays near 1e-15 for about 700 steps at CFL 0.8, then grows
/// about 5 % a step, as a time-step instability does (at CFL 0.6 it stays
/// quiet); the quintic is quiet at 0.8. Both halves are checked, so that the
/// test fails if either changes.
#[test]
fn the_cubic_spline_needs_a_smaller_step_in_3d() {
    let scene = rest::<3>(1.4, LatticeKind::Cubic, 8.0, Enclosure::Walls, 1.2, (0.0, 0)).unwrap();
    let unstable = rest_run(LimitedGradient, CubicSpline, &scene, 1_000, DEFAULT_CFL);
    assert!(unstable > 1e-6, "cubic spline at CFL {DEFAULT_CFL}: |v|/c only {unstable:.2e}");
    let stable = rest_run(LimitedGradient, CubicSpline, &scene, 1_000, 0.6);
    assert!(stable < 1e-10, "cubic spline at CFL 0.6: |v|/c reached {stable:.2e}");
}

#[test]
fn a_jittered_gas_at_rest_is_not_at_rest() {
    // The check above can fail: noise in the positions sets the gas moving.
    let scene = rest::<2>(1.4, LatticeKind::Square, 12.0, Enclosure::Periodic, 1.2, (0.1, 7)).unwrap();
    let m = rest_run(LimitedGradient, Quintic, &scene, 200, DEFAULT_CFL);
    assert!(m > 1e-6, "jittered gas: |v|/c only {m:.2e}");
}

/// L1 errors of a run of `tube` in 1D at `n` particles per unit length.
fn run_1d(tube: &ShockTube, n: f64, cfg: &RunConfig) -> ErrorNorms {
    let len = tube.domain.1 - tube.domain.0;
    let t = tube.clone().with_particles((len * n).round() as usize);
    t.run(cfg, &mut |_| {}).unwrap().window
}

/// A planar run of `tube` in D on `kind`: its L1 errors over the 1D
/// window and the largest transverse speed over $c$.
fn run_planar<const D: usize>(tube: &ShockTube, kind: LatticeKind, n: f64, cfg: &RunConfig) -> (ErrorNorms, f64) {
    let layout = PlanarLayout { kind, n, width: None, jitter: (0.0, 0), eta: 1.2, support: 3.0 };
    let scene = planar_tube::<D>(tube, &layout).unwrap();
    let sys = scene.build().unwrap();
    let out = simulate(sys, scene.boundary.clone(), scene.t_end, TimeStep::Cfl(DEFAULT_CFL), cfg, &mut |_| {}).unwrap();
    let (a, b) = tube.window();
    let e =
        ErrorNorms::of(&out.system, scene.exact.as_ref().unwrap().as_ref(), scene.t_end, |x| x[0] >= a && x[0] <= b);
    (e, max_transverse_mach(&out.system))
}

fn contact(choice: LimiterChoice) -> RunConfig {
    RunConfig { variant: Variant::Contact(choice), ..RunConfig::default() }
}

/// Planar Sod (T42's states) in D: L1(rho) at most 1.1 times the 1D run's at
/// the same spacing for each limiter, the limiters ranked as in 1D, and no
/// transverse motion.
fn planar_sod_matches_1d<const D: usize>(kind: LatticeKind, n: f64) {
    let tube = cases::t42();
    let mut errors = Vec::new();
    for choice in [LimiterChoice::None, LimiterChoice::Minmod, LimiterChoice::Gradient] {
        let cfg = contact(choice);
        let one = run_1d(&tube, n, &cfg);
        let (md, transverse) = run_planar::<D>(&tube, kind, n, &cfg);
        println!(
            "{D}D {kind:?} {}: L1 rho {:.3e} (1D {:.3e}), transverse {transverse:.1e}",
            choice.name(),
            md.rho,
            one.rho
        );
        assert!(
            md.rho <= 1.1 * one.rho,
            "{D}D {kind:?} {}: L1 rho {:.3e} against 1D {:.3e}",
            choice.name(),
            md.rho,
            one.rho
        );
        assert!(
            md.p <= 1.1 * one.p.max(1e-3),
            "{D}D {kind:?} {}: L1 p {:.3e} against 1D {:.3e}",
            choice.name(),
            md.p,
            one.p
        );
        assert!(transverse < 1e-12, "{D}D {kind:?} {}: transverse |v|/c {transverse:.2e}", choice.name());
        errors.push((choice.name(), md.rho));
    }
    // Each reconstruction below first order.
    for &(name, e) in &errors[1..] {
        assert!(e < 0.9 * errors[0].1, "{D}D {kind:?} {name}: {e:.3e} not below first order {:.3e}", errors[0].1);
    }
}

#[test]
fn planar_sod_on_a_square_lattice_matches_1d() {
    planar_sod_matches_1d::<2>(LatticeKind::Square, 100.0);
}

#[test]
fn planar_sod_on_a_hexagonal_lattice_matches_1d() {
    planar_sod_matches_1d::<2>(LatticeKind::Hexagonal, 100.0);
}

#[test]
fn planar_sod_on_a_cubic_lattice_matches_1d() {
    planar_sod_matches_1d::<3>(LatticeKind::Cubic, 40.0);
}

#[test]
fn sod_along_the_lattice_diagonal_matches_the_aligned_run() {
    // Period 1.2 along the tube: the waves of the two interfaces of the
    // periodic tube do not meet before t = 0.2.
    let tube = cases::t42();
    for choice in [LimiterChoice::None, LimiterChoice::Gradient] {
        let cfg = contact(choice);
        let run = |diagonal: bool| {
            let scene = periodic_tube_2d(&tube, 1.2, diagonal, LatticeKind::Square, 50.0, 1.2).unwrap();
            let sys = scene.build().unwrap();
            let out =
                simulate(sys, scene.boundary.clone(), 0.2, TimeStep::Cfl(DEFAULT_CFL), &cfg, &mut |_| {}).unwrap();
            ErrorNorms::of(&out.system, scene.exact.as_ref().unwrap().as_ref(), 0.2, |_| true)
        };
        let (aligned, diagonal) = (run(false), run(true));
        println!("{}: aligned {:.3e}, diagonal {:.3e}", choice.name(), aligned.rho, diagonal.rho);
        assert!(
            diagonal.rho <= 1.25 * aligned.rho,
            "{}: diagonal L1 rho {:.3e} against aligned {:.3e}",
            choice.name(),
            diagonal.rho,
            aligned.rho
        );
    }
}

#[test]
fn a_periodic_box_conserves_mass_momentum_and_energy() {
    // The periodic Sod tube along the diagonal: every pair crosses the box's
    // faces, edges and corners somewhere; with the conservative weights and
    // the total-energy variable the totals change by round-off only.
    let scene = periodic_tube_2d(&cases::t42(), 1.2, true, LatticeKind::Square, 30.0, 1.2).unwrap();
    fn totals<const D: usize>(s: &ParticleSystem<D>) -> (f64, SVector<f64, D>, f64) {
        (s.total_mass(), s.total_momentum(), s.total_energy())
    }
    fn run<L: Limiter<2>>(limiter: L, scene: &Scene<2>) -> (ParticleSystem<2>, (f64, SVector<f64, 2>, f64)) {
        let mut sys = scene.build().unwrap();
        let scheme = ContactSph::<2>::with_limiter(limiter);
        let mut integ = Integrator::new(scheme, scene.boundary.clone(), TimeStep::Cfl(DEFAULT_CFL), &mut sys)
            .unwrap()
            .with_energy(EnergyVariable::Total);
        // After `new`: the densities the integrator starts from (summed).
        let start = totals(&sys);
        integ.run_until(&mut sys, 0.2, &mut ()).unwrap();
        (sys, start)
    }
    for (choice, (sys, (m0, p0, e0))) in [("minmod", run(Minmod, &scene)), ("gradient", run(LimitedGradient, &scene))] {
        let s = &sys;
        let scale = (2.0 * e0 * m0).sqrt(); // a momentum scale
        // Masses never change; the totals are summed in another order after
        // the reordering in space, so they agree to the round-off of a sum.
        let (dm, dp, de) =
            ((s.total_mass() - m0) / m0, (s.total_momentum() - p0).norm() / scale, (s.total_energy() - e0) / e0);
        println!("{choice}: relative change of mass {dm:.1e}, momentum {dp:.1e}, energy {de:.1e}");
        assert!(dm.abs() < 1e-13 && dp < 1e-12 && de.abs() < 1e-12, "{choice}: {dm:.1e} {dp:.1e} {de:.1e}");
        // Not conserved trivially: the gas moved.
        assert!(s.velocity_dispersion() > 0.01);
    }
}

#[test]
fn a_gas_driven_into_a_wall_at_an_angle_reflects() {
    // Gas moving at (-0.5, 0.5), 45 degrees to the axes, onto a wall at
    // x = 0, periodic in y: the normal motion is stopped by a reflected
    // shock, the tangential speed stays (inviscid), as the 1D problem of the
    // gas against its mirror image (1, +0.5, 1) | (1, -0.5, 1) at x = 0
    // says. A wall at x = 1 releases a rarefaction that stays right of
    // x = 0.5 until t = 0.2. (At a normal speed of 1 the particles next to
    // the wall cross it in 2D: see docs/boundaries.md.)
    let (n, width, t_end) = (100.0, 0.12, 0.2);
    let gamma = 1.4;
    let v0 = Vector2::new(-0.5, 0.5);
    let (lo, hi) = (SVector::<f64, 2>::new(0.0, 0.0), SVector::<f64, 2>::new(1.0, width));
    let lattice = Lattice::new(LatticeKind::Square, lo, hi, n);
    let boundary = BoxBoundary::new()
        .walls(0, Some(Wall::at_rest(0.0)), Some(Wall::at_rest(1.0)))
        .unwrap()
        .periodic(1, 0.0, width)
        .unwrap();
    let scene = Scene {
        name: "oblique-wall".into(),
        gamma,
        lo,
        hi,
        regions: vec![Region::uniform(Shape::Everywhere, lattice, ExactState::new(1.0, v0, 1.0))],
        boundary,
        t_end,
        eta: 1.2,
        exact: None,
    };
    let gas = IdealGas::new(gamma).unwrap();
    let incoming = Primitive { rho: 1.0, u: 0.5, p: 1.0 };
    let mirrored = Primitive { rho: 1.0, u: -0.5, p: 1.0 };
    let profile =
        ExactProfile::from_solution(ExactRiemannSolver::new().solution(&gas, &incoming, &mirrored).unwrap(), 0.0);
    let exact = |x: &SVector<f64, 2>, t: f64| {
        let q = profile.at(x[0], t);
        ExactState::new(q.rho, Vector2::new(q.u, v0[1]), q.p)
    };
    let star = profile.at(1e-9, t_end);
    for choice in [LimiterChoice::None, LimiterChoice::Gradient] {
        let out = simulate(
            scene.build().unwrap(),
            scene.boundary.clone(),
            t_end,
            TimeStep::Cfl(DEFAULT_CFL),
            &contact(choice),
            &mut |_| {},
        )
        .unwrap();
        let s = &out.system;
        let e = ErrorNorms::of(s, &exact, t_end, |x| x[0] <= 0.5);
        // The plateau between the wall and the shock, away from both.
        // The shock: where the exact density drops back to 1.
        let shock_x = (0..5000).map(|k| k as f64 * 1e-4).find(|&x| profile.at(x, t_end).rho < 1.0 + 1e-9).unwrap();
        let plateau: Vec<usize> = (0..s.len())
            .filter(|&i| s.positions()[i][0] > 0.25 * shock_x && s.positions()[i][0] < 0.7 * shock_x)
            .collect();
        let mean = |f: &dyn Fn(usize) -> f64| plateau.iter().map(|&i| f(i)).sum::<f64>() / plateau.len() as f64;
        let (rho, vx, vy) =
            (mean(&|i| s.densities()[i]), mean(&|i| s.velocities()[i][0]), mean(&|i| s.velocities()[i][1]));
        println!(
            "{}: shock at {shock_x:.3}, plateau rho {rho:.4} (exact {:.4}), vx {vx:.2e}, vy {vy:.6}, L1 rho {:.3e} u {:.3e}",
            choice.name(),
            star.rho,
            e.rho,
            e.u
        );
        assert!(!plateau.is_empty());
        assert!((rho / star.rho - 1.0).abs() < 0.02, "{}: plateau density {rho} against {}", choice.name(), star.rho);
        assert!(vx.abs() < 0.02, "{}: normal velocity {vx} on the plateau", choice.name());
        assert!((vy - v0[1]).abs() < 1e-3, "{}: tangential velocity {vy}", choice.name());
        assert!(e.rho < 0.03, "{}: L1 rho {:.3e}", choice.name(), e.rho);
    }
}
