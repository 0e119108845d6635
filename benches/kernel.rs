//! Kernel evaluation and the neighbour search.
//!
//! - `w_and_dw_dr_1d`: $W$ and $\partial W/\partial r$ together for the
//!   quintic and the cubic spline in 1D, over a batch of 10 000 seeded random
//!   $(r, h)$ with $h \in [0.5, 2)$ and $r$ uniform inside the support (where
//!   the pairs of the neighbour search are): throughput per evaluation.
//! - `neighbours_1d`: `Neighbours::update` with the quintic kernel on a line
//!   of N = 1e3, 1e4, 1e5 particles, spacing dx = 1/N with a seeded jitter
//!   of +-0.1 dx, h = 1.2 dx (reach 3.6 dx: three partners on each side).
//!   The structure is reused between iterations, as the integrator reuses it
//!   between steps, so this is the steady-state cost (the sort finds the
//!   order already right): throughput per particle.
//!
//! `cargo bench --bench kernel`; the file takes about 15 s.

use std::hint::black_box;

use contact_sph::particles::Neighbours;
use contact_sph::{CubicSpline, Execution, IdealGas, Kernel, ParticleSystem, Quintic};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector1;

#[path = "support/common.rs"]
mod common;
use common::Rng;

const BATCH: usize = 10_000;

/// `BATCH` pairs `(r, h)` with h in [0.5, 2) and r in [0, support * h).
fn batch(support: f64, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = Rng::new(seed);
    (0..BATCH)
        .map(|_| {
            let h = 0.5 + 1.5 * rng.uniform();
            (support * h * rng.uniform(), h)
        })
        .collect()
}

fn evaluate<K: Kernel<1>>(kernel: &K, inputs: &[(f64, f64)]) -> f64 {
    let mut sum = 0.0;
    for &(r, h) in inputs {
        let (w, dw) = kernel.w_and_dw_dr(r, h);
        sum += w + dw;
    }
    sum
}

fn kernels(c: &mut Criterion) {
    let mut group = c.benchmark_group("w_and_dw_dr_1d");
    group.throughput(Throughput::Elements(BATCH as u64));
    let quintic = batch(Kernel::<1>::support(&Quintic), 1);
    let cubic = batch(Kernel::<1>::support(&CubicSpline), 2);
    group.bench_function("quintic", |b| b.iter(|| evaluate(&Quintic, black_box(&quintic))));
    group.bench_function("cubic", |b| b.iter(|| evaluate(&CubicSpline, black_box(&cubic))));
    group.finish();
}

/// A jittered uniform line of `n` particles on [0, 1), h = 1.2 dx.
fn line(n: usize) -> ParticleSystem<1> {
    let dx = 1.0 / n as f64;
    let mut rng = Rng::new(n as u64);
    let x: Vec<Vector1<f64>> =
        (0..n).map(|i| Vector1::new((i as f64 + 0.5 + 0.2 * (rng.uniform() - 0.5)) * dx)).collect();
    ParticleSystem::<1>::builder(IdealGas::new(1.4).expect("gamma 1.4 is valid"))
        .positions(x)
        .velocities(vec![Vector1::zeros(); n])
        .masses(vec![dx; n])
        .densities(vec![1.0; n])
        .pressures(vec![1.0; n])
        .smoothing_lengths(vec![1.2 * dx; n])
        .build()
        .expect("a valid line")
}

fn neighbour_search(c: &mut Criterion) {
    let mut group = c.benchmark_group("neighbours_1d");
    for n in [1_000, 10_000, 100_000] {
        let sys = line(n);
        let mut nbrs = Neighbours::new();
        nbrs.update(&sys, &Quintic, Execution::Serial).expect("no coincident particles");
        // Partners within 3.6 dx: with a jitter of +-0.1 dx, exactly the three
        // nearest on each side.
        assert_eq!(nbrs.pair_count(), 3 * n - 6);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("quintic", n), &sys, |b, sys| {
            b.iter(|| {
                nbrs.update(black_box(sys), &Quintic, Execution::Serial).expect("no coincident particles");
                nbrs.pair_count()
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = common::quick();
    targets = kernels, neighbour_search
}
criterion_main!(benches);
