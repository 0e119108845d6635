//! Sums in id order: a particle's result depends only on its neighbourhood,
//! not on the storage order nor on which other particles are held (what a
//! rank of a distributed run sees), bitwise.

use contact_sph::nalgebra::Vector2;
use contact_sph::*;

/// A 2D blast on a `n` x `n` lattice of [0, 1]^2, and with `blob` a second,
/// quiet lattice far away (no pair with the first), listed first so that
/// every id and index of the blast differs from the plain system's.
fn blast(n: usize, blob: bool) -> ParticleSystem<2> {
    let gas = IdealGas::new(5.0 / 3.0).unwrap();
    let dx = 1.0 / n as f64;
    let mut x = Vec::new();
    let mut p = Vec::new();
    let mut ids = Vec::new();
    if blob {
        for a in 0..8 {
            for b in 0..8 {
                x.push(Vector2::new(5.0 + (a as f64 + 0.5) * dx, (b as f64 + 0.5) * dx));
                p.push(1.0);
                ids.push(1_000_000 + (8 * a + b) as u64);
            }
        }
    }
    for a in 0..n {
        for b in 0..n {
            let xi = Vector2::new((a as f64 + 0.5) * dx, (b as f64 + 0.5) * dx);
            let r = (xi - Vector2::new(0.5, 0.5)).norm();
            x.push(xi);
            p.push(if r < 0.15 { 20.0 } else { 1.0 });
            ids.push((n * a + b) as u64);
        }
    }
    let len = x.len();
    ParticleSystem::<2>::builder(gas)
        .positions(x)
        .velocities(vec![Vector2::zeros(); len])
        .masses(vec![dx * dx; len])
        .densities(vec![1.0; len])
        .pressures(p)
        .ids(ids)
        .smoothing_rule(SmoothingLength::Adaptive { eta: 1.2 })
        .build()
        .unwrap()
}

/// The state of every particle of the blast after `steps` steps, sorted by id.
fn run<L: Limiter<2> + Clone>(limiter: L, blob: bool, order: SumOrder, exec: Execution, steps: u64) -> Vec<[f64; 6]> {
    let mut sys = blast(40, blob);
    let scheme = ContactSph::<2>::with_limiter(limiter);
    let mut integ = Integrator::new(scheme, NoBoundary, TimeStep::Fixed(4e-4), &mut sys)
        .unwrap()
        .with_execution(exec)
        .with_sum_order(order, &mut sys)
        .unwrap();
    integ.run_steps(&mut sys, steps, &mut ()).unwrap();
    let mut out: Vec<(u64, [f64; 6])> = (0..sys.len())
        .filter(|&i| sys.ids()[i] < 1_000_000)
        .map(|i| {
            let (x, v) = (sys.positions()[i], sys.velocities()[i]);
            (sys.ids()[i], [x[0], x[1], v[0], v[1], sys.densities()[i], sys.internal_energies()[i]])
        })
        .collect();
    out.sort_by_key(|r| r.0);
    out.into_iter().map(|r| r.1).collect()
}

fn differing(a: &[[f64; 6]], b: &[[f64; 6]]) -> usize {
    a.iter().zip(b).filter(|(x, y)| x.iter().zip(y.iter()).any(|(p, q)| p.to_bits() != q.to_bits())).count()
}

#[test]
fn sums_in_id_order_do_not_depend_on_storage_or_on_far_particles() {
    for exec in [Execution::Serial, Execution::Parallel] {
        let plain = run(LimitedGradient, false, SumOrder::ById, Execution::Serial, 12);
        let with_blob = run(LimitedGradient, true, SumOrder::ById, exec, 12);
        assert_eq!(plain.len(), 1600);
        assert_eq!(differing(&plain, &with_blob), 0, "{exec:?}: limited gradient");
        let plain = run(Minmod, false, SumOrder::ById, Execution::Serial, 12);
        let with_blob = run(Minmod, true, SumOrder::ById, exec, 12);
        assert_eq!(differing(&plain, &with_blob), 0, "{exec:?}: minmod per axis");
    }
    // The same runs summed in storage order differ in the last bits (what
    // makes the test above mean something), and agree to round-off.
    let plain = run(LimitedGradient, false, SumOrder::Storage, Execution::Serial, 12);
    let with_blob = run(LimitedGradient, true, SumOrder::Storage, Execution::Serial, 12);
    let moved = differing(&plain, &with_blob);
    println!("storage order: {moved} of 1600 particles differ in some bit with the far blob");
    assert!(moved > 0, "storage-order sums did not change with the particle set: the test would not see a fault");
    // One step in either order: the same terms, added in another order, so
    // round-off apart (a term dropped, doubled or given to the wrong side
    // would show at the size of the terms). Compared away from the free
    // edges of the lattice, by more than two kernel supports: at a free edge
    // the least-squares fit is nearly singular and its regularisation (and
    // the limiter's switches) turn round-off into differences of 1e-8 to
    // 1e-5 within one step; over many steps these spread (2.0e-6 after 12).
    let storage = run(LimitedGradient, false, SumOrder::Storage, Execution::Serial, 1);
    let by_id = run(LimitedGradient, false, SumOrder::ById, Execution::Serial, 1);
    let interior = |k: &usize| (8..32).contains(&(k / 40)) && (8..32).contains(&(k % 40));
    let worst = (0..storage.len())
        .filter(interior)
        .flat_map(|k| (0..6).map(move |f| (k, f)))
        .map(|(k, f)| (storage[k][f] - by_id[k][f]).abs() / storage[k][f].abs().max(1.0))
        .fold(0.0, f64::max);
    println!("one step, storage against id order, interior: largest relative difference {worst:.1e}");
    assert!(worst < 1e-12, "{worst:.1e}");
}

#[test]
fn sums_in_id_order_refuse_individual_steps_and_duplicate_ids() {
    let mut sys = blast(8, false);
    let integ =
        Integrator::new(ContactSph::<2>::with_limiter(LimitedGradient), NoBoundary, TimeStep::Cfl(0.3), &mut sys)
            .unwrap()
            .with_stepping(Stepping::Individual(IndividualSteps::default()))
            .unwrap();
    assert!(matches!(integ.with_sum_order(SumOrder::ById, &mut sys), Err(ConfigError::Incompatible { .. })));
    let gas = IdealGas::new(1.4).unwrap();
    let built = ParticleSystem::<2>::builder(gas)
        .positions(vec![Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0)])
        .velocities(vec![Vector2::zeros(); 2])
        .masses(vec![1.0; 2])
        .densities(vec![1.0; 2])
        .pressures(vec![1.0; 2])
        .smoothing_lengths(vec![1.0; 2])
        .ids(vec![7, 7])
        .build();
    assert!(matches!(built, Err(ConfigError::InvalidParticle { index: 1, quantity: Quantity::Id, .. })), "{built:?}");
}
