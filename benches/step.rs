//! Whole time steps, per variant and size. (The pairs that show a scene pays
//! only for the stages it uses are timed by `examples/step_cost.rs --skip`,
//! alternately and best-of, which the noise of a shared machine needs.)
//!
//! The scene is T42 (Sod) with the crate's defaults, run 40 steps before
//! timing so the profile has a rarefaction, a contact and a shock.

use contact_sph::boundary::DummyParticles;
use contact_sph::limiter::Limiter;
use contact_sph::scene::cases;
use contact_sph::*;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::time::Duration;

fn system(n: usize) -> ParticleSystem<1> {
    let tube = cases::t42().with_particles(n);
    tube.build::<f64>(SmoothingLength::Adaptive { eta: tube.h_factor }).expect("valid scene")
}

fn warmed<S: Scheme<1>, B: BoundaryHandler<1>>(
    scheme: S,
    boundary: B,
    n: usize,
) -> (ParticleSystem<1>, Integrator<1, S, B>) {
    let mut sys = system(n);
    let mut integ = Integrator::new(scheme, boundary, TimeStep::Cfl(0.3), &mut sys).expect("valid set-up");
    for _ in 0..40 {
        integ.step(&mut sys).expect("step");
    }
    (sys, integ)
}

fn dummies() -> DummyParticles {
    DummyParticles::new(-0.6, 0.6).expect("valid domain")
}

fn contact<L: Limiter<1>>(l: L) -> ContactSph<1, f64, L> {
    ContactSph::new(Quintic, ExactRiemannSolver::new(), l, Weights::default()).expect("valid weights")
}

fn bench_one<S: Scheme<1>, B: BoundaryHandler<1>>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    label: &str,
    n: usize,
    scheme: S,
    boundary: B,
) {
    let (mut sys, mut integ) = warmed(scheme, boundary, n);
    c.throughput(Throughput::Elements(integ.neighbours().pair_count() as u64));
    c.bench_with_input(BenchmarkId::new(label, n), &n, |b, _| b.iter(|| integ.step(&mut sys).expect("step")));
}

/// A whole step per variant at N = 1e3, 1e4, 1e5; throughput in interacting pairs.
fn steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.sample_size(10).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_millis(500));
    for n in [1_000, 10_000, 100_000] {
        bench_one(&mut g, "contact-none", n, contact(NoLimiter), dummies());
        bench_one(&mut g, "contact-minmod", n, contact(Minmod), dummies());
        bench_one(&mut g, "contact-weno5", n, contact(Weno5Minmod), dummies());
        bench_one(&mut g, "contact-weno5-ad", n, contact(AntiDiffusiveWeno), dummies());
        let av = StandardSph::<1>::new(Quintic)
            .with_form(SphForm::Variational)
            .with_viscosity(ArtificialViscosity::default())
            .expect("valid");
        bench_one(&mut g, "sph-av", n, av, dummies());
    }
    g.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
