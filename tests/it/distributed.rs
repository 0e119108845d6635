//! Distributed runs on threads: 1 to 4 ranks give the bits of one process.

use contact_sph::comm::{Communicator, SingleProcess, ThreadGroup};
use contact_sph::decomp::Orb;
use contact_sph::distributed::{Distributed, Halo};
use contact_sph::nalgebra::SVector;
use contact_sph::particles::GhostParticle;
use contact_sph::*;

type State<const D: usize> = Vec<(u64, GhostParticle<D>)>;

/// A blast in the periodic unit box on an `n`^D lattice, the whole gas
/// moving at `drift` (so that particles cross from rank to rank); only the
/// particles for which `pick(id)` holds.
fn blast<const D: usize>(n: usize, drift: SVector<f64, D>, pick: impl Fn(u64) -> bool) -> ParticleSystem<D> {
    let gas = IdealGas::new(5.0 / 3.0).unwrap();
    let dx = 1.0 / n as f64;
    let count = n.pow(D as u32);
    let (mut x, mut p, mut ids) = (Vec::new(), Vec::new(), Vec::new());
    for id in 0..count {
        if !pick(id as u64) {
            continue;
        }
        let mut xi = SVector::<f64, D>::zeros();
        let mut rest = id;
        for axis in 0..D {
            xi[axis] = ((rest % n) as f64 + 0.5) * dx;
            rest /= n;
        }
        let r = (xi - SVector::repeat(0.5)).norm();
        x.push(xi);
        p.push(if r < 0.2 { 10.0 } else { 1.0 });
        ids.push(id as u64);
    }
    if x.is_empty() {
        return ParticleSystem::empty(gas, SmoothingLength::Adaptive { eta: 1.2 }).unwrap();
    }
    let len = x.len();
    ParticleSystem::<D>::builder(gas)
        .positions(x)
        .velocities(vec![drift; len])
        .masses(vec![dx.powi(D as i32); len])
        .densities(vec![1.0; len])
        .pressures(p)
        .ids(ids)
        .smoothing_rule(SmoothingLength::Adaptive { eta: 1.2 })
        .build()
        .unwrap()
}

fn halo<const D: usize, C: Communicator>(comm: C) -> Halo<D, C> {
    (0..D).fold(Halo::new(comm), |h, axis| h.periodic(axis, 0.0, 1.0).unwrap())
}

/// `steps` steps of the blast on the ranks of `comm`, the particles first
/// spread round robin; rank 0 returns every particle, sorted by id.
fn run_on<const D: usize, C: Communicator, L: Limiter<D> + Clone>(
    comm: C,
    limiter: L,
    n: usize,
    drift: SVector<f64, D>,
    steps: u64,
) -> Option<(State<D>, distributed::Totals<D>, distributed::Totals<D>)> {
    let (rank, size) = (comm.rank() as u64, comm.size() as u64);
    let mut sys = blast::<D>(n, drift, |id| id % size == rank);
    let scheme = ContactSph::<D>::with_limiter(limiter);
    let mut run = Distributed::new(scheme, halo::<D, C>(comm), Orb::new(), TimeStep::Cfl(0.3), &mut sys).unwrap();
    let before = run.totals(&sys).unwrap();
    run.run_steps(&mut sys, steps).unwrap();
    let after = run.totals(&sys).unwrap();
    run.gather(&sys).unwrap().map(|all| (all, before, after))
}

/// The same blast in one process with the serial periodic boundary and sums in id order.
fn serial<const D: usize, L: Limiter<D> + Clone>(limiter: L, n: usize, drift: SVector<f64, D>, steps: u64) -> State<D> {
    let mut sys = blast::<D>(n, drift, |_| true);
    let b = boundary::Periodic::cube(SVector::zeros(), SVector::repeat(1.0)).unwrap();
    let mut integ = Integrator::new(ContactSph::<D>::with_limiter(limiter), b, TimeStep::Cfl(0.3), &mut sys)
        .unwrap()
        .with_sum_order(SumOrder::ById, &mut sys)
        .unwrap();
    integ.run_steps(&mut sys, steps, &mut ()).unwrap();
    let mut out: State<D> = (0..sys.len()).map(|i| (sys.ids()[i], sys.particle(i))).collect();
    out.sort_by_key(|p| p.0);
    out
}

fn bits<const D: usize>(p: &GhostParticle<D>) -> Vec<u64> {
    let mut b: Vec<u64> = p.x.iter().chain(p.v.iter()).map(|c| c.to_bits()).collect();
    b.extend([p.rho, p.e, p.p, p.h].map(f64::to_bits));
    b
}

fn differing<const D: usize>(a: &State<D>, b: &State<D>) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|(x, y)| x.0 != y.0 || bits(&x.1) != bits(&y.1)).count()
}

fn check<const D: usize, L: Limiter<D> + Copy + Send + Sync>(limiter: L, n: usize, drift: SVector<f64, D>, steps: u64) {
    let reference = serial::<D, L>(limiter, n, drift, steps);
    let (one, ..) = run_on::<D, _, L>(SingleProcess, limiter, n, drift, steps).unwrap();
    assert_eq!(differing(&reference, &one), 0, "{D}D: one rank against the serial integrator");
    for ranks in 2..=4 {
        let results = ThreadGroup::run(ranks, |comm| run_on::<D, _, L>(comm, limiter, n, drift, steps));
        let (all, before, after) = results.into_iter().next().flatten().unwrap();
        let moved = differing(&reference, &all);
        println!(
            "{D}D, {ranks} ranks: {moved} of {} particles differ; imbalance {:.3}; energy {:.3e} -> {:.3e}",
            all.len(),
            after.imbalance,
            before.energy,
            after.energy
        );
        assert_eq!(moved, 0, "{D}D on {ranks} ranks");
        assert_eq!(before.particles, after.particles);
        assert!(((after.mass - before.mass) / before.mass).abs() < 1e-14);
    }
}

#[test]
fn a_2d_blast_on_one_to_four_ranks_gives_the_bits_of_one_process() {
    check::<2, _>(LimitedGradient, 24, SVector::<f64, 2>::new(0.7, 0.3), 25);
}

#[test]
fn a_2d_blast_with_minmod_per_axis_on_ranks_gives_the_same_bits() {
    check::<2, _>(Minmod, 20, SVector::<f64, 2>::new(-0.5, 0.9), 15);
}

#[test]
fn a_3d_blast_on_one_to_four_ranks_gives_the_bits_of_one_process() {
    check::<3, _>(LimitedGradient, 10, SVector::<f64, 3>::new(0.6, -0.4, 0.3), 10);
}

#[test]
fn a_1d_tube_on_one_to_four_ranks_gives_the_bits_of_one_process() {
    check::<1, _>(Weno5Minmod, 200, SVector::<f64, 1>::new(0.8), 40);
    check::<1, _>(NoLimiter, 120, SVector::<f64, 1>::new(-0.8), 40);
}
