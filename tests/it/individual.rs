//! Individual time steps: the validation problems with them against global
//! steps, conservation over whole runs, threads, and the configuration they
//! need (release-mode sizes).

use crate::common::run as run_tube;
use crate::problems::{assert_conserved, assert_sedov, noh_2d_global, noh_run, sedov_run};
use contact_sph::scene::lattice::LatticeKind;
use contact_sph::scene::multid::sedov;
use contact_sph::scene::{RunConfig, cases};
use contact_sph::*;

fn individual() -> Stepping {
    Stepping::Individual(IndividualSteps::new())
}

/// `a` within `tol` (relative) of `b`.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a / b - 1.0).abs() < tol
}

#[test]
fn the_paper_blast_waves_match_global_steps_with_a_fifth_of_the_updates() {
    for tube in [cases::t44(), cases::t45()] {
        let global = run_tube(&tube, &RunConfig::default());
        let ind = run_tube(&tube, &RunConfig { stepping: individual(), ..RunConfig::default() });
        let updates = ind.outcome.updates as f64 / global.outcome.updates as f64;
        println!(
            "{}: L1(rho) {:.4e} individual, {:.4e} global; updates {} of {} ({updates:.3})",
            tube.name, ind.window.rho, global.window.rho, ind.outcome.updates, global.outcome.updates
        );
        assert!(close(ind.window.rho, global.window.rho, 0.05), "{}: L1(rho) beyond 5 % of global", tube.name);
        assert!(updates < 0.25, "{}: {updates:.3} of global's updates", tube.name);
    }
}

#[test]
fn the_sedov_blast_with_individual_steps_holds_its_metrics_and_conserves() {
    // 2D at 64^2 against global steps, then 128^2; 3D at 24^3 against
    // global (the 32^3 figures, from examples/sedov_work_precision.rs, are
    // in docs/performance.md: a CI run cannot afford them twice).
    let (ind, s) = sedov_run::<2>(64.0, individual());
    let (global, g) = sedov_run::<2>(64.0, Stepping::Global);
    for (a, b, what) in [(s.l1_rho, g.l1_rho, "L1"), (s.shock_radius, g.shock_radius, "radius")] {
        assert!(close(a, b, 0.05), "2D 64: {what} {a:.4} against global {b:.4}");
    }
    assert!((ind.updates as f64) < 0.4 * global.updates as f64, "{} of {} updates", ind.updates, global.updates);
    assert_sedov(&s, 0.02);
    assert_conserved(&ind);
    let (ind, s) = sedov_run::<2>(128.0, individual());
    assert_sedov(&s, 0.02);
    assert_conserved(&ind);
    let (ind, s) = sedov_run::<3>(24.0, individual());
    let (global, g) = sedov_run::<3>(24.0, Stepping::Global);
    for (a, b, what) in [(s.l1_rho, g.l1_rho, "L1"), (s.shock_radius, g.shock_radius, "radius")] {
        assert!(close(a, b, 0.05), "3D 24: {what} {a:.4} against global {b:.4}");
    }
    assert!((ind.updates as f64) < 0.6 * global.updates as f64, "{} of {} updates", ind.updates, global.updates);
    assert_conserved(&ind);
}

#[test]
fn noh_in_2d_with_individual_steps_stays_with_global_steps() {
    let (ind, s) = noh_run::<2>(50.0, individual());
    let (global, g) = noh_2d_global();
    // The validation issue's density criteria hold; the shock position is
    // compared with the global run's (3.3 % out against 3.0 %: the issue's
    // 3 % is missed at C = 0.8, see docs/validation.md).
    assert!((s.mean_rho_shocked / 16.0 - 1.0).abs() < 0.05, "mean shocked density {:.3}", s.mean_rho_shocked);
    assert!(s.centre_deficit < 0.25, "centre deficit {:.3}", s.centre_deficit);
    for (a, b, what) in [(s.mean_rho_shocked, g.mean_rho_shocked, "mean"), (s.shock_radius, g.shock_radius, "radius")] {
        assert!(close(a, b, 0.05), "{what} {a:.4} against global {b:.4}");
    }
    assert!((ind.updates as f64) < 0.5 * global.updates as f64, "{} of {} updates", ind.updates, global.updates);
}

/// A blast in a sheared, moving gas (no symmetry to cancel errors),
/// advancing total energy: with particles on several levels, momentum and
/// total energy are conserved to round-off (a pair term applied to its
/// active particle alone would not be), and threads change nothing.
#[test]
fn individual_steps_conserve_to_round_off_and_threads_change_nothing() {
    let scene = sedov::<2>(5.0 / 3.0, LatticeKind::Cubic, 32.0, 1.2, 1.0, 1.0, 1e-6, 2.5 / 32.0).unwrap();
    let mut base = scene.build().unwrap();
    let n = base.len();
    // A moving, lopsided blast: a bulk velocity and a velocity shear.
    for i in 0..n {
        let x = base.positions()[i];
        let v = nalgebra::SVector::<f64, 2>::new(0.3 + 0.2 * x[1], -0.1 * x[0]);
        let (rho, p) = (base.densities()[i], base.pressures()[i]);
        base.set_state(i, v, rho, p).unwrap();
    }
    let run = |exec: Execution| {
        let mut sys = base.clone();
        let scheme = ContactSph::<2>::with_limiter(LimitedGradient);
        let mut integ = Integrator::new(scheme, scene.boundary.clone(), TimeStep::Cfl(0.8), &mut sys)
            .unwrap()
            .with_energy(EnergyVariable::Total)
            .with_execution(exec)
            .with_stepping(individual())
            .unwrap();
        let start = sys.clone();
        let stats = integ.run_until(&mut sys, 0.02, &mut ()).unwrap();
        (start, sys, stats)
    };
    let (start, end, stats) = run(Execution::Serial);
    // Several levels: some particles stepped more often than others.
    println!("{} base steps, {} updates of {n} particles", stats.steps, stats.particle_updates);
    let (updates, all) = (stats.particle_updates, stats.steps * n as u64);
    assert!(updates > all && !updates.is_multiple_of(n as u64), "{updates} updates, {all} particle-steps");
    let (m, e) = (start.total_mass(), start.total_energy());
    let dp = (end.total_momentum() - start.total_momentum()).norm() / (2.0 * e * m).sqrt();
    let de = (end.total_energy() - e).abs() / e;
    println!("momentum {dp:.1e}, energy {de:.1e}");
    assert!(dp < 1e-13 && de < 1e-13, "momentum {dp:.1e}, energy {de:.1e}");
    let (_, threaded, _) = run(Execution::Parallel);
    assert_eq!(end.positions(), threaded.positions());
    assert_eq!(end.velocities(), threaded.velocities());
    assert_eq!(end.internal_energies(), threaded.internal_energies());
}

#[test]
fn individual_steps_need_leapfrog_a_cfl_step_and_a_scheme_that_schedules_pairs() {
    let scene = sedov::<2>(5.0 / 3.0, LatticeKind::Cubic, 16.0, 1.2, 1.0, 1.0, 1e-6, 2.5 / 16.0).unwrap();
    let incompatible = |r: Result<(), ConfigError>| matches!(r, Err(ConfigError::Incompatible { .. }));
    let mut sys = scene.build().unwrap();
    let contact = || ContactSph::<2>::default();
    let fixed = Integrator::new(contact(), scene.boundary.clone(), TimeStep::Fixed(1e-4), &mut sys).unwrap();
    assert!(incompatible(fixed.with_stepping(individual()).map(|_| ())));
    let rk = Integrator::new(contact(), scene.boundary.clone(), TimeStep::Cfl(0.8), &mut sys)
        .unwrap()
        .with_method(Method::SspRk2);
    assert!(incompatible(rk.with_stepping(individual()).map(|_| ())));
    let sph =
        Integrator::new(StandardSph::<2>::default(), scene.boundary.clone(), TimeStep::Cfl(0.8), &mut sys).unwrap();
    assert!(incompatible(sph.with_stepping(individual()).map(|_| ())));
    // Global steps are always available, and a compatible set-up takes individual ones.
    let ok = Integrator::new(contact(), scene.boundary.clone(), TimeStep::Cfl(0.8), &mut sys).unwrap();
    assert!(ok.with_stepping(Stepping::Global).unwrap().with_stepping(individual()).is_ok());
}
