//! The standard multi-D problems against their exact solutions: the Sedov
//! blast, Noh's implosion and the Gresho vortex (release-mode sizes).

use contact_sph::nalgebra::SVector;
use contact_sph::scene::lattice::LatticeKind;
use contact_sph::scene::multid::{Scene, gresho, noh, sedov, square_test};
use contact_sph::scene::radial::{GreshoScore, NohScore, SedovScore};
use contact_sph::scene::square::{PressureWatch, inside_fraction};
use contact_sph::scene::{
    Gresho, LimiterChoice, Noh, RunConfig, RunOutcome, Sedov, Variant, simulate, simulate_observed,
};
use contact_sph::scheme::Reconstruction;
use contact_sph::*;

const GAMMA: f64 = 5.0 / 3.0;

fn run<const D: usize>(scene: &Scene<D>, cfg: &RunConfig) -> RunOutcome<D> {
    let sys = scene.build().unwrap();
    simulate(sys, scene.boundary.clone(), scene.t_end, TimeStep::Cfl(scene::DEFAULT_CFL), cfg, &mut |_| {}).unwrap()
}

fn gradient() -> RunConfig {
    RunConfig { variant: Variant::Contact(LimiterChoice::Gradient), ..RunConfig::default() }
}

/// The Sedov blast at `n` per unit length, advancing total energy: the
/// outcome and its score.
pub(crate) fn sedov_run<const D: usize>(n: f64, stepping: Stepping) -> (RunOutcome<D>, SedovScore) {
    let scene = sedov::<D>(GAMMA, LatticeKind::Cubic, n, 1.2, 1.0, 1.0, 1e-6, 2.5 / n).unwrap();
    let cfg = RunConfig { energy: EnergyVariable::Total, stepping, ..gradient() };
    let out = run(&scene, &cfg);
    let blast = Sedov::<D>::new(GAMMA, 1.0, 1.0, SVector::repeat(0.5)).unwrap();
    let score = SedovScore::measure(&out.system, &blast, scene.t_end, &Quintic);
    println!("sedov {D}D n = {n} {stepping:?}: {} steps, {} updates, {score:?}", out.steps, out.updates);
    (out, score)
}

/// Mass, momentum and total energy of the run's start and end agree to
/// round-off (relative to the totals; momentum against $\sqrt{2 E M}$).
pub(crate) fn assert_conserved<const D: usize>(out: &RunOutcome<D>) {
    let (a, b) = (&out.initial, &out.system);
    let (m, e) = (a.total_mass(), a.total_energy());
    let dm = (b.total_mass() - m).abs() / m;
    let dp = (b.total_momentum() - a.total_momentum()).norm() / (2.0 * e * m).sqrt();
    let de = (b.total_energy() - e).abs() / e;
    println!("relative change of mass {dm:.1e}, momentum {dp:.1e}, energy {de:.1e}");
    assert!(dm < 1e-13 && dp < 1e-12 && de < 1e-10, "{dm:.1e} {dp:.1e} {de:.1e}");
}

/// The checks every Sedov run must pass: shock radius within `radius_tol`
/// of the exact, binned peak at least 90 % of the smoothed exact profile's,
/// anisotropy below 2 %, pressure positive.
pub(crate) fn assert_sedov(s: &SedovScore, radius_tol: f64) {
    let dr = s.shock_radius / s.exact_radius - 1.0;
    assert!(dr.abs() < radius_tol, "shock radius {:.4} against {:.4} ({dr:+.3})", s.shock_radius, s.exact_radius);
    assert!(
        s.binned_peak >= 0.9 * s.smoothed_exact_peak,
        "binned peak {:.3} below 90 % of the smoothed exact {:.3}",
        s.binned_peak,
        s.smoothed_exact_peak
    );
    assert!(s.anisotropy < 0.02, "anisotropy {:.3}", s.anisotropy);
    assert!(s.min_p > 0.0 && s.l1_rho.is_finite(), "min p {:.2e}, L1 {}", s.min_p, s.l1_rho);
}

#[test]
fn the_sedov_blast_in_2d_matches_the_similarity_solution_and_conserves() {
    for n in [64.0, 128.0] {
        let (out, score) = sedov_run::<2>(n, Stepping::Global);
        assert_sedov(&score, 0.02);
        assert_conserved(&out);
    }
}

#[test]
fn the_sedov_blast_in_3d_matches_the_similarity_solution_and_conserves() {
    let (out, score) = sedov_run::<3>(32.0, Stepping::Global);
    assert_sedov(&score, 0.03);
    assert_conserved(&out);
}

#[test]
fn the_sedov_deposit_holds_exactly_the_blast_energy() {
    // Cold gas: the total energy at t = 0 is the deposit plus p0 V / (gamma - 1).
    let (n, p0) = (40.0, 1e-6);
    let scene = sedov::<2>(GAMMA, LatticeKind::Cubic, n, 1.2, 0.7, 1.0, p0, 2.5 / n).unwrap();
    let sys = scene.build().unwrap();
    let ambient = p0 / (GAMMA - 1.0);
    let e = sys.total_energy() - ambient;
    assert!((e - 0.7).abs() < 1e-12, "deposited {e}");
    // A radius that holds no particle is refused.
    assert!(sedov::<2>(GAMMA, LatticeKind::Cubic, n, 1.2, 1.0, 1.0, p0, 1e-4).is_err());
}

/// Noh's implosion at `n` per unit length with the limited gradient: the final state and its score.
pub(crate) fn noh_run<const D: usize>(n: f64, stepping: Stepping) -> (RunOutcome<D>, NohScore) {
    let scene = noh::<D>(GAMMA, LatticeKind::Cubic, n, 1.2, 1e-6).unwrap();
    let out = run(&scene, &RunConfig { stepping, ..gradient() });
    let s = NohScore::measure(&out.system, &Noh::<D>::new(GAMMA, 1.0, 1.0, SVector::zeros()), scene.t_end);
    println!("noh {D}D n = {n} {stepping:?}: {} steps, {} updates, {s:?}", out.steps, out.updates);
    (out, s)
}

/// The checks of Noh's implosion in 2D: mean shocked density within 5 %
/// of 16, central deficit below 25 %, shock within 3 %.
fn assert_noh_2d(s: &NohScore) {
    assert!((s.mean_rho_shocked / 16.0 - 1.0).abs() < 0.05, "mean shocked density {:.3}", s.mean_rho_shocked);
    assert!(s.centre_deficit < 0.25, "centre deficit {:.3}", s.centre_deficit);
    let dr = s.shock_radius / s.exact_radius - 1.0;
    assert!(dr.abs() < 0.03, "shock radius {:.4} ({dr:+.3})", s.shock_radius);
}

/// Noh 2D at PySPH's set-up (100 by 100 on $[-1, 1]^2$) with global steps,
/// run once for the tests that need it.
pub(crate) fn noh_2d_global() -> &'static (RunOutcome<2>, NohScore) {
    static RUN: std::sync::OnceLock<(RunOutcome<2>, NohScore)> = std::sync::OnceLock::new();
    RUN.get_or_init(|| noh_run::<2>(50.0, Stepping::Global))
}

#[test]
fn noh_in_2d_reaches_the_post_shock_density() {
    let (_, s) = noh_2d_global();
    assert_noh_2d(s);
}

#[test]
fn noh_in_3d_runs_to_its_end() {
    let (out, s) = noh_run::<3>(12.0, Stepping::Global);
    assert!(out.system.pressures().iter().all(|p| *p > 0.0));
    // Coarse (a shock radius of 1.2 spacings), but compressed well past the inflow's 4x.
    assert!(s.mean_rho_shocked > 16.0, "mean shocked density {:.3}", s.mean_rho_shocked);
}

/// The Gresho vortex at `n` per unit length with the limited gradient and
/// the contact-point reconstruction: L1(v_phi) and the relative energy change.
fn gresho_run(n: f64) -> (f64, f64) {
    let scene = gresho(GAMMA, LatticeKind::Square, n, 1.2).unwrap();
    let cfg = RunConfig { reconstruction: Reconstruction::ContactPoint, ..gradient() };
    let out = run(&scene, &cfg);
    let s = GreshoScore::measure(&out.system, &Gresho::new(SVector::repeat(0.5)));
    let e0 = out.initial.total_energy();
    let drift = (out.system.total_energy() - e0) / e0;
    println!("gresho n = {n}: {} steps, {s:?}, energy drift {drift:.1e}", out.steps);
    (s.l1_vphi, drift)
}

#[test]
fn the_gresho_vortex_is_second_order_limited_and_beats_mfm_at_64() {
    let (coarse, _) = gresho_run(32.0);
    let (fine, drift) = gresho_run(64.0);
    // SWIFT's GIZMO-MFM: 0.074 at 64^2 (PySPH's GSPH 0.094).
    assert!(fine < 0.074, "L1(v_phi) {fine:.4} at 64^2");
    let order = (coarse / fine).log2();
    assert!(order >= 1.0, "observed order {order:.2} from 32^2 to 64^2");
    assert!(drift.abs() < 1e-4, "energy drift {drift:.1e}");
}

/// The square test at `n` per unit length with a bulk velocity, to `t_end`:
/// the final state, the built initial state (for the dense particles' ids)
/// and the largest relative pressure deviation after t = 0.1.
fn square_run(
    n: f64,
    equal_mass: bool,
    bulk: SVector<f64, 2>,
    t_end: f64,
    cfg: &RunConfig,
) -> (ParticleSystem<2>, ParticleSystem<2>, f64) {
    let scene = square_test(LatticeKind::Square, n, 1.2, equal_mass).unwrap().with_bulk_velocity(bulk);
    let sys = scene.build().unwrap();
    let initial = sys.clone();
    let mut watch = PressureWatch::new(0.1, 2.5);
    let dt = TimeStep::Cfl(scene::DEFAULT_CFL);
    let out = simulate_observed(sys, scene.boundary.clone(), t_end, dt, cfg, &mut watch).unwrap();
    (out.system, initial, watch.worst)
}

#[test]
fn the_square_test_with_continuity_density_keeps_its_pressure_and_its_shape() {
    // Equal spacing and the continuity equation: the density jump is never
    // smoothed, so no pressure blip starts the square's surface moving. With
    // summation density (the default) pressure strays by 19 % after t = 0.1
    // and an eighth of the square leaves it (docs/validation.md, section 8).
    let cfg = RunConfig { density: Some(DensityMode::Continuity), ..gradient() };
    let bulk = SVector::<f64, 2>::new(142.3, -31.4);
    let (end, initial, p_dev) = square_run(48.0, false, bulk, 2.0, &cfg);
    let inside = inside_fraction(&initial, &end, 2.5, bulk, 2.0);
    println!("square, continuity density, moving: pressure deviation after t = 0.1 {p_dev:.1e}, inside {inside:.4}");
    assert!(p_dev < 0.05, "pressure strays by {p_dev:.3}");
    assert!(inside >= 0.95, "{inside:.3} of the dense particles inside");
}

#[test]
fn the_square_test_is_galilean_invariant() {
    // Summation density: the square's surface is unstable, so round-off
    // differences between the frames grow; compared at t = 0.1, before they
    // have (1e-5 relative at t = 2, docs/validation.md).
    let t = 0.1;
    let (mut rest, _, _) = square_run(24.0, false, SVector::zeros(), t, &gradient());
    rest.sort_by_id();
    // The gas moved: velocities of order 0.1 at the corners.
    assert!(rest.velocities().iter().map(|v| v.norm()).fold(0.0, f64::max) > 1e-2);
    // The largest co-moving difference of position, velocity and relative density.
    let differences = |bulk: SVector<f64, 2>| {
        let (mut moving, _, _) = square_run(24.0, false, bulk, t, &gradient());
        moving.sort_by_id();
        (0..rest.len()).fold(0.0f64, |worst, i| {
            let d = moving.positions()[i] - bulk * t - rest.positions()[i];
            let dx = d.map(|c| c - c.round()).norm();
            let dv = (moving.velocities()[i] - bulk - rest.velocities()[i]).norm();
            let drho = (moving.densities()[i] - rest.densities()[i]).abs() / rest.densities()[i];
            worst.max(dx).max(dv).max(drho)
        })
    };
    let bulk = SVector::<f64, 2>::new(142.3, -31.4);
    let (fast, slow) = (differences(bulk), differences(bulk / 100.0));
    println!("co-moving differences at t = {t}: {fast:.1e} at the bulk velocity, {slow:.1e} at a hundredth of it");
    // A frame-dependent term (a signal speed or a time step reading |v|)
    // would differ at order one and at both speeds alike; round-off shrinks
    // with the digits the bulk velocity takes from every velocity (measured
    // 3e-10 at the bulk velocity, 6e-15 at a hundredth of it).
    assert!(fast < 1e-9, "{fast:.1e}");
    assert!(slow < fast / 10.0, "{slow:.1e} against {fast:.1e}: not round-off of the bulk velocity");
}
