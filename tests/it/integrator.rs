//! The time-stepping methods: their order in time, their agreement on the
//! paper's tests, and `Integrator::refresh`.

use crate::common::{rate, run};
use contact_sph::boundary::Periodic;
use contact_sph::scene::{AcousticWave, LimiterChoice, RunConfig, ShockTube, StepChoice, Variant, cases};
use contact_sph::*;

const METHODS: [Method; 2] = [Method::Leapfrog, Method::SspRk2];

/// The final state of a sound wave of 100 particles run for one period with
/// the fixed step `1 / steps` and fixed smoothing lengths. (With adaptive
/// $h = \eta m/\rho$ the smoothing length of an evaluation is set from the
/// densities summed at the one before, a lag of one evaluation: a
/// first-order time error of its own, which brings the observed rates of
/// this test down to 1.4 to 1.9 for both methods at errors of 1e-8 to 1e-7.)
fn wave(method: Method, variant: Variant, steps: u32) -> ParticleSystem<1> {
    let wave = AcousticWave::new(100);
    let cfg = RunConfig {
        variant,
        method,
        time_step: StepChoice::Fixed(wave.t_end() / f64::from(steps)),
        adaptive_h: false,
        ..RunConfig::default()
    };
    wave.run(&cfg, &mut |_| {}).unwrap().system
}

/// Mean |difference| of density and velocity, particle by particle.
fn distance(a: &ParticleSystem<1>, b: &ParticleSystem<1>) -> f64 {
    let d: f64 = (0..a.len())
        .map(|i| (a.densities()[i] - b.densities()[i]).abs() + (a.velocities()[i][0] - b.velocities()[i][0]).abs())
        .sum();
    d / a.len() as f64
}

#[test]
fn both_methods_are_second_order_in_time() {
    // The same particles and the same spatial scheme at three step sizes,
    // against a run with a 16 times smaller step: the spatial error cancels
    // and what is left is the time error, which must fall as dt^2. The steps
    // are 1 to 1/4 of the step at the default Courant number (C = 0.83 to 0.21).
    for variant in [Variant::Contact(LimiterChoice::None), Variant::Contact(LimiterChoice::Weno5Ad)] {
        for m in METHODS {
            let reference = wave(m, variant, 6400);
            let errors: Vec<f64> = [200, 400, 800].map(|s| distance(&wave(m, variant, s), &reference)).to_vec();
            let rates = [rate(errors[0], errors[1], 200, 400), rate(errors[1], errors[2], 400, 800)];
            eprintln!("{variant:?} {m:?}: time errors {errors:?}, rates {rates:.2?}");
            assert!(rates.iter().all(|&r| r >= 1.9), "{variant:?} {m:?}: rates {rates:?}");
        }
    }
}

#[test]
fn leapfrog_matches_ssp_rk2_on_the_paper_tests() {
    // The same scene at the same Courant number: the methods differ in their
    // time error only, which at the default CFL is small against the
    // spatial one. Their density errors agree within 5 %, and leapfrog
    // evaluates the pairs half as often.
    for tube in [cases::t41(), cases::t42().with_particles(300), cases::t45().with_particles(400)] {
        for l in [LimiterChoice::None, LimiterChoice::Weno5] {
            let cfg = |method| RunConfig { variant: Variant::Contact(l), method, ..RunConfig::default() };
            let lf = run(&tube, &cfg(Method::Leapfrog));
            let rk = run(&tube, &cfg(Method::SspRk2));
            let ratio = lf.window.rho / rk.window.rho;
            let per_step = |r: &scene::RunReport| r.outcome.pair_solves as f64 / r.outcome.steps as f64;
            eprintln!(
                "{} {}: L1(rho) leapfrog {:.4e}, ssp-rk2 {:.4e} (ratio {ratio:.4}); pair solves per step {:.0} vs {:.0}",
                tube.name,
                l.name(),
                lf.window.rho,
                rk.window.rho,
                per_step(&lf),
                per_step(&rk)
            );
            assert!((ratio - 1.0).abs() < 0.05, "{} {}: ratio {ratio}", tube.name, l.name());
            assert!(
                per_step(&lf) < 0.55 * per_step(&rk),
                "{} {}: leapfrog not one evaluation per step",
                tube.name,
                l.name()
            );
        }
    }
}

#[test]
fn refresh_makes_the_next_step_see_a_state_changed_by_hand() {
    // Periodic gas at rest: nothing moves. Then the middle particle's
    // pressure is raised by hand. After `refresh` the next step starts from
    // that state, so its first kick already pushes the neighbours apart and
    // they move within the step. Leapfrog without `refresh` would start the
    // step from the kept rates of the old state (zero) and move nothing in it.
    let gas = || {
        let mut sys = ShockTube::uniform(Primitive::new(1.0, 0.0, 1.0), 1.4, (0.0, 1.0), 50)
            .build::<f64>(SmoothingLength::Adaptive { eta: 1.2 })
            .unwrap();
        let integ = Integrator::new(
            ContactSph::<1, f64, _>::with_limiter(Minmod),
            Periodic::new(0.0, 1.0).unwrap(),
            TimeStep::Fixed(1e-3),
            &mut sys,
        )
        .unwrap();
        (sys, integ)
    };
    let i = 25;
    for refresh in [true, false] {
        let (mut sys, mut integ) = gas();
        integ.run_steps(&mut sys, 3, &mut ()).unwrap();
        assert!(sys.velocities().iter().all(|v| v[0].abs() < 1e-12), "gas at rest stays at rest");
        let (rho, p) = (sys.densities()[i], sys.pressures()[i]);
        sys.set_state(i, nalgebra::Vector1::new(0.0), rho, 10.0 * p).unwrap();
        if refresh {
            integ.refresh();
        }
        let before = sys.positions().to_vec();
        integ.step(&mut sys).unwrap();
        let moved = (before[i + 1][0] - sys.positions()[i + 1][0]).abs();
        if refresh {
            assert!(moved > 1e-7, "after refresh the neighbour moved only {moved:e}");
        } else {
            assert_eq!(moved, 0.0, "without refresh leapfrog's first kick uses the kept rates");
        }
        assert!(sys.velocities()[i + 1][0] > 0.0, "the neighbour is pushed away by the end of the step");
    }
}
