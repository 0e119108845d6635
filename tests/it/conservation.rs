//! Conservation of mass, momentum and total energy by the symmetric forms.
//!
//! An isolated system (free ends, no ghosts) run through a strong shock tube:
//! with the conservative weights (lambda = 0, mu1 = 1) and the total-energy
//! variable, momentum and energy change only by round-off. The budget is
//! relative 1e-12 of the run's momentum and energy scales over the whole run
//! (a few hundred steps of 1e-16 round-off each), with either time-stepping
//! method.

use contact_sph::scene::cases;
use contact_sph::*;

const TOL: f64 = 1e-12;

struct Totals {
    mass: f64,
    momentum: f64,
    energy: f64,
    /// Sum of m |v|, the scale of momentum.
    gross_momentum: f64,
}

fn totals(sys: &ParticleSystem<1>) -> Totals {
    let gross = sys.masses().iter().zip(sys.velocities()).map(|(m, v)| m * v[0].abs()).sum();
    Totals {
        mass: sys.total_mass(),
        momentum: sys.total_momentum()[0],
        energy: sys.total_energy(),
        gross_momentum: gross,
    }
}

const METHODS: [Method; 2] = [Method::Leapfrog, Method::SspRk2];

/// Runs T42's states at 200 particles, free ends, to t = 0.1 with the default
/// method; returns the totals before and after.
fn run<S: Scheme<1>>(scheme: S, energy: EnergyVariable) -> (Totals, Totals) {
    run_with(scheme, energy, Method::default())
}

fn run_with<S: Scheme<1>>(scheme: S, energy: EnergyVariable, method: Method) -> (Totals, Totals) {
    let tube = cases::t42().with_particles(200).with_h_factor(1.5).with_t_end(0.1);
    let mut sys = tube.build::<f64>(SmoothingLength::Adaptive { eta: 1.5 }).unwrap();
    let mut integ = Integrator::new(scheme, NoBoundary, TimeStep::Cfl(0.3), &mut sys)
        .unwrap()
        .with_energy(energy)
        .with_method(method);
    // After construction: with summation density the integrator replaces the
    // densities (and so the internal energies) at t = 0.
    let before = totals(&sys);
    integ.run_until(&mut sys, tube.t_end, &mut ()).unwrap();
    (before, totals(&sys))
}

fn assert_conserved(name: &str, (a, b): (Totals, Totals)) {
    assert_eq!(a.mass, b.mass, "{name}: mass changed");
    let dp = (b.momentum - a.momentum).abs() / b.gross_momentum;
    let de = (b.energy - a.energy).abs() / a.energy;
    assert!(dp < TOL, "{name}: momentum drift {dp:e} (relative to sum m|v|)");
    assert!(de < TOL, "{name}: energy drift {de:e}");
}

fn contact<L: Limiter<1>>(limiter: L, weights: Weights) -> ContactSph<1, f64, L> {
    ContactSph::new(Quintic, ExactRiemannSolver::new(), limiter, weights).unwrap()
}

#[test]
fn contact_sph_conserves_with_conservative_weights() {
    let w = Weights::conservative();
    assert!(w.is_conservative());
    let total = EnergyVariable::Total;
    for m in METHODS {
        assert_conserved(&format!("contact/none {m:?}"), run_with(contact(NoLimiter, w), total, m));
        assert_conserved(&format!("contact/minmod {m:?}"), run_with(contact(Minmod, w), total, m));
        assert_conserved(&format!("contact/weno5 {m:?}"), run_with(contact(Weno5Minmod, w), total, m));
        assert_conserved(&format!("contact/weno5-ad {m:?}"), run_with(contact(AntiDiffusiveWeno, w), total, m));
    }
}

#[test]
fn contact_sph_conserves_with_continuity_density_too() {
    for m in METHODS {
        let s = contact(Minmod, Weights::conservative()).with_density(DensityMode::Continuity);
        assert_conserved(&format!("contact/minmod continuity {m:?}"), run_with(s, EnergyVariable::Total, m));
    }
}

#[test]
fn standard_sph_conserves_in_both_forms() {
    for form in [SphForm::Arithmetic, SphForm::Variational] {
        for m in METHODS {
            let s =
                StandardSph::<1>::new(Quintic).with_form(form).with_viscosity(ArtificialViscosity::default()).unwrap();
            assert_conserved(&format!("sph-av {form:?} {m:?}"), run_with(s, EnergyVariable::Total, m));
        }
    }
}

#[test]
fn non_conservative_weights_do_not_conserve() {
    // lambda > 0 adds lambda p_i sum_j V_j grad W_ij, which is not antisymmetric:
    // the drift must be far above round-off, or the test above proves nothing.
    let (a, b) = run(contact(Minmod, Weights::new(1.0, 0.0).unwrap()), EnergyVariable::Total);
    let dp = (b.momentum - a.momentum).abs() / b.gross_momentum;
    assert!(dp > 1e-6, "lambda = 1 momentum drift only {dp:e}");
    // mu1 < 1 with lambda = 0 keeps momentum but not energy.
    let (a, b) = run(contact(Minmod, Weights::new(0.0, 0.0).unwrap()), EnergyVariable::Total);
    let dp = (b.momentum - a.momentum).abs() / b.gross_momentum;
    let de = (b.energy - a.energy).abs() / a.energy;
    assert!(dp < TOL, "lambda = 0, mu1 = 0: momentum drift {dp:e}");
    assert!(de > 1e-6, "lambda = 0, mu1 = 0: energy drift only {de:e}");
}

#[test]
fn internal_energy_variable_conserves_momentum_but_energy_only_to_time_accuracy() {
    // The default energy variable trades exact energy conservation for
    // positivity (see EnergyVariable); momentum is still exact.
    let (a, b) = run(contact(Minmod, Weights::conservative()), EnergyVariable::Internal);
    let dp = (b.momentum - a.momentum).abs() / b.gross_momentum;
    let de = (b.energy - a.energy).abs() / a.energy;
    assert!(dp < TOL, "momentum drift {dp:e}");
    assert!(de < 1e-3, "energy drift {de:e} larger than the time discretisation explains");
}
