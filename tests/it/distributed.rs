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
        // Not `powi`, whose rounding may differ between two inlined copies.
        .masses(vec![(0..D).fold(1.0, |m, _| m * dx); len])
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
    let b = boundary::Periodic::cube(SVector::zeros(), SVector::repeat(1.0)).unwrap();
    let scheme = ContactSph::<D>::with_limiter(limiter);
    one_process(scheme, b, TimeStep::Cfl(0.3), blast::<D>(n, drift, |_| true), steps)
}

/// `steps` steps of `sys` in one process with `boundary` and sums in id
/// order: every particle, sorted by id.
fn one_process<const D: usize, S: Scheme<D>, B: BoundaryHandler<D>>(
    scheme: S,
    boundary: B,
    dt: TimeStep,
    mut sys: ParticleSystem<D>,
    steps: u64,
) -> State<D> {
    let mut integ =
        Integrator::new(scheme, boundary, dt, &mut sys).unwrap().with_sum_order(SumOrder::ById, &mut sys).unwrap();
    integ.run_steps(&mut sys, steps, &mut ()).unwrap();
    by_id(&sys)
}

/// Every particle of `sys`, sorted by id.
fn by_id<const D: usize>(sys: &ParticleSystem<D>) -> State<D> {
    let mut out: State<D> = (0..sys.len()).map(|i| (sys.ids()[i], sys.particle(i))).collect();
    out.sort_by_key(|p| p.0);
    out
}

fn bits<const D: usize>(p: &GhostParticle<D>) -> Vec<u64> {
    let mut b: Vec<u64> = p.x.iter().chain(p.v.iter()).map(|c| c.to_bits()).collect();
    b.extend([p.m, p.rho, p.e, p.p, p.h].map(f64::to_bits));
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
    check::<3, _>(LimitedGradient, 14, SVector::<f64, 3>::new(0.6, -0.4, 0.3), 10);
}

#[test]
fn a_1d_tube_on_one_to_four_ranks_gives_the_bits_of_one_process() {
    check::<1, _>(Weno5Minmod, 200, SVector::<f64, 1>::new(0.8), 40);
    check::<1, _>(NoLimiter, 120, SVector::<f64, 1>::new(-0.8), 40);
}

/// A 1D periodic gas at uniform pressure moving at `v`: `n` particles of
/// equal mass, the left half of the box `contrast` times denser than the
/// right (a moving contact); only the particles for which `pick(id)` holds.
fn contact_1d(n: usize, contrast: f64, v: f64, pick: impl Fn(u64) -> bool) -> ParticleSystem<1> {
    let gas = IdealGas::new(1.4).unwrap();
    let left = ((n as f64) * contrast / (1.0 + contrast)).round() as usize;
    let (dl, dr) = (0.5 / left as f64, 0.5 / (n - left) as f64);
    let (mut x, mut rho, mut ids) = (Vec::new(), Vec::new(), Vec::new());
    for id in 0..n {
        if pick(id as u64) {
            let xi = if id < left { (id as f64 + 0.5) * dl } else { 0.5 + ((id - left) as f64 + 0.5) * dr };
            x.push(SVector::<f64, 1>::new(xi));
            rho.push(if id < left { contrast } else { 1.0 });
            ids.push(id as u64);
        }
    }
    if x.is_empty() {
        return ParticleSystem::empty(gas, SmoothingLength::Adaptive { eta: 1.2 }).unwrap();
    }
    let len = x.len();
    ParticleSystem::<1>::builder(gas)
        .positions(x)
        .velocities(vec![SVector::<f64, 1>::new(v); len])
        .masses(vec![0.5 / (n - left) as f64; len])
        .densities(rho)
        .pressures(vec![1.0; len])
        .ids(ids)
        .smoothing_rule(SmoothingLength::Adaptive { eta: 1.2 })
        .build()
        .unwrap()
}

/// The moving contact on the ranks of `comm` until `t_end`, rebalancing
/// above `threshold`: rank 0's particles (sorted by id), the rebalancings,
/// and the largest imbalance seen after a step.
fn contact_run<C: Communicator>(comm: C, threshold: f64, t_end: f64) -> (Option<State<1>>, u64, f64) {
    let (rank, size) = (comm.rank() as u64, comm.size() as u64);
    let mut sys = contact_1d(240, 2.0, 1.0, |id| id % size == rank);
    let mut run = Distributed::new(
        ContactSph::<1>::with_limiter(Minmod),
        halo::<1, C>(comm),
        Orb::new(),
        TimeStep::Cfl(0.3),
        &mut sys,
    )
    .unwrap()
    .with_rebalancing(threshold)
    .unwrap();
    let mut worst: f64 = 1.0;
    while run.time() < t_end {
        run.step_at_most(&mut sys, t_end - run.time()).unwrap();
        worst = worst.max(run.totals(&sys).unwrap().imbalance);
    }
    (run.gather(&sys).unwrap(), run.rebalances(), worst)
}

#[test]
fn rebalancing_keeps_the_counts_even_and_the_bits_unchanged() {
    let t_end = 0.25;
    let fixed = ThreadGroup::run(3, |comm| contact_run(comm, f64::INFINITY, t_end));
    let rebalanced = ThreadGroup::run(3, |comm| contact_run(comm, 1.05, t_end));
    let (fixed_state, never, drifted) = (fixed[0].0.clone().unwrap(), fixed[0].1, fixed[0].2);
    let (state, rebalances, worst) = (rebalanced[0].0.clone().unwrap(), rebalanced[0].1, rebalanced[0].2);
    println!(
        "fixed domains: imbalance up to {drifted:.3}; rebalanced above 1.05: {rebalances} times, imbalance up to {worst:.3}"
    );
    assert_eq!(never, 0);
    // The denser half drifts into the next domain: without rebalancing the
    // counts part, with it they stay within the threshold.
    assert!(drifted > 1.2, "the contact did not unbalance the ranks: {drifted}");
    assert!(rebalances > 0 && worst <= 1.05, "{rebalances} rebalancings, imbalance {worst}");
    assert!(rebalanced.iter().all(|r| r.1 == rebalances), "every rank rebalances together");
    assert_eq!(differing(&fixed_state, &state), 0, "rebalancing changed the result");
}

#[test]
fn a_domain_narrower_than_the_halo_is_the_same_error_on_every_rank() {
    // 4 ranks on 8 particles: domains 0.25 wide, the quintic's reach 3h = 0.45.
    let results = ThreadGroup::run(4, |comm| {
        let (rank, size) = (comm.rank() as u64, comm.size() as u64);
        let mut sys = blast::<1>(8, SVector::zeros(), |id| id % size == rank);
        build_error(comm, &mut sys)
    });
    for e in &results {
        let Some(Error::Config(ConfigError::Boundary(BoundaryError::HaloBeyondNeighbour { width, reach, .. }))) = e
        else {
            panic!("expected HaloBeyondNeighbour, got {e:?}")
        };
        assert!(width < reach);
        assert_eq!(e, &results[0]);
    }
}

#[test]
fn a_particle_jumping_beyond_the_halo_stops_every_rank() {
    // A fixed step of 0.3 at speed 1 carries every particle across more than
    // one domain of 0.25.
    let results = ThreadGroup::run(4, |comm| {
        let (rank, size) = (comm.rank() as u64, comm.size() as u64);
        let me = comm.rank();
        let mut sys = contact_1d(200, 1.0, 1.0, |id| id % size == rank);
        let mut run = Distributed::new(
            ContactSph::<1>::with_limiter(NoLimiter),
            halo::<1, _>(comm),
            Orb::new(),
            TimeStep::Fixed(0.3),
            &mut sys,
        )
        .unwrap();
        (me, run.step_at_most(&mut sys, f64::INFINITY).err())
    });
    for (me, e) in results {
        match e {
            Some(StepError::Jumped { from, to, .. }) => assert!(from == me && to != me),
            other => panic!("rank {me}: expected Jumped, got {other:?}"),
        }
    }
}

/// The error, if any, of building a first-order 1D run of `sys` on `comm`'s ranks.
fn build_error<C: Communicator>(comm: C, sys: &mut ParticleSystem<1>) -> Option<Error> {
    let scheme = ContactSph::<1>::with_limiter(NoLimiter);
    Distributed::new(scheme, halo::<1, _>(comm), Orb::new(), TimeStep::Cfl(0.3), sys).err()
}

/// A custom decomposition that gives every particle to rank 0.
#[derive(Debug)]
struct AllOnRankZero(usize);

impl decomp::Decomposition<1> for AllOnRankZero {
    fn name(&self) -> &'static str {
        "all on rank 0"
    }
    fn decompose<C: Communicator>(
        &mut self,
        comm: &mut C,
        _: &[SVector<f64, 1>],
        _: Option<&[f64]>,
    ) -> Result<(), decomp::DecompError> {
        self.0 = comm.size();
        Ok(())
    }
    fn owner(&self, _: &SVector<f64, 1>) -> usize {
        0
    }
    fn domains(&self) -> usize {
        self.0
    }
}

#[test]
fn an_empty_domain_and_too_many_ranks_are_errors_on_every_rank() {
    let empty = ThreadGroup::run(3, |comm| {
        let (rank, size) = (comm.rank() as u64, comm.size() as u64);
        let mut sys = blast::<1>(60, SVector::zeros(), |id| id % size == rank);
        let run = Distributed::new(
            ContactSph::<1>::with_limiter(NoLimiter),
            halo::<1, _>(comm),
            AllOnRankZero(0),
            TimeStep::Cfl(0.3),
            &mut sys,
        );
        run.err()
    });
    assert!(
        empty.iter().all(|e| *e == Some(Error::Decomposition(decomp::DecompError::EmptyDomain { rank: 1 }))),
        "{empty:?}"
    );
    let too_many = ThreadGroup::run(4, |comm| {
        let mut sys = blast::<1>(3, SVector::zeros(), |id| id as usize == comm.rank());
        build_error(comm, &mut sys)
    });
    let want = Error::Decomposition(decomp::DecompError::TooFewParticles { ranks: 4, particles: 3 });
    assert!(too_many.iter().all(|e| *e == Some(want.clone())), "{too_many:?}");
}

#[test]
fn a_rank_failing_while_the_run_is_built_stops_every_rank() {
    // Rank 1 alone asks for a negative CFL number; it fails inside
    // `Distributed::new`, after the others have gone on to the halo exchange.
    let results = ThreadGroup::run(3, |comm| {
        let (rank, size) = (comm.rank() as u64, comm.size() as u64);
        let mut sys = blast::<2>(12, SVector::zeros(), |id| id % size == rank);
        let cfl = if rank == 1 { -0.3 } else { 0.3 };
        Distributed::new(
            ContactSph::<2>::with_limiter(NoLimiter),
            halo::<2, _>(comm),
            Orb::new(),
            TimeStep::Cfl(cfl),
            &mut sys,
        )
        .err()
    });
    assert!(
        matches!(results[1], Some(Error::Config(ConfigError::InvalidParameter { name: "time step", .. }))),
        "{:?}",
        results[1]
    );
    for r in [0, 2] {
        assert_eq!(results[r], Some(Error::Config(ConfigError::Boundary(BoundaryError::RankFailed { rank: 1 }))));
    }
}

#[cfg(feature = "rayon")]
#[test]
fn threads_inside_every_rank_give_the_same_bits() {
    let d = SVector::<f64, 2>::new(0.7, 0.3);
    let reference = serial::<2, _>(LimitedGradient, 24, d, 10);
    let results = ThreadGroup::run(2, |comm| {
        let (rank, size) = (comm.rank() as u64, comm.size() as u64);
        let mut sys = blast::<2>(24, d, |id| id % size == rank);
        let scheme = ContactSph::<2>::with_limiter(LimitedGradient);
        let mut run = Distributed::new(scheme, halo::<2, _>(comm), Orb::new(), TimeStep::Cfl(0.3), &mut sys)
            .unwrap()
            .with_execution(Execution::Parallel);
        run.run_steps(&mut sys, 10).unwrap();
        run.gather(&sys).unwrap()
    });
    assert_eq!(differing(&reference, results[0].as_ref().unwrap()), 0);
}

/// The 2D Sedov scene (every particle on rank 0 at the start, the blast
/// where the four domains meet): after 12 steps on 1 to 4 ranks, the bits
/// of one process. It caught the time step's tie between bounds of equal
/// quotient (`cfl_min`), which one process and several ranks used to break apart.
#[test]
fn the_2d_sedov_scene_on_four_ranks_gives_the_bits_of_one_process() {
    use contact_sph::scene::lattice::LatticeKind;
    let scene =
        scene::multid::sedov::<2>(5.0 / 3.0, LatticeKind::Square, 32.0, 1.2, 1.0, 1.0, 1e-6, 2.5 / 32.0).unwrap();
    let sys0 = scene.build().unwrap();
    let b = boundary::Periodic::cube(SVector::zeros(), SVector::repeat(1.0)).unwrap().into();
    same_bits_on_ranks(&sys0, b, || ContactSph::<2>::with_limiter(LimitedGradient), TimeStep::Cfl(0.8), 12);
}

/// Runs `sys0` for `steps` steps with the scheme `make()` builds, in one
/// process with `boundary` and sums in id order, and on 1 to 4 ranks (every
/// particle on rank 0 at the start) with a halo for the same box; every
/// particle must have the same bits, and mass the same total.
fn same_bits_on_ranks<const D: usize, S: Scheme<D> + Send>(
    sys0: &ParticleSystem<D>,
    boundary: boundary::BoxBoundary<D>,
    make: impl Fn() -> S + Sync,
    dt: TimeStep,
    steps: u64,
) {
    let reference = one_process(make(), boundary.clone(), dt, sys0.clone(), steps);
    let mass0: f64 = sys0.masses().iter().sum();
    let run = |comm: &mut dyn Communicator| {
        let mut sys = if comm.rank() == 0 {
            sys0.clone()
        } else {
            ParticleSystem::empty(*sys0.gas(), sys0.smoothing_rule()).unwrap()
        };
        let halo = Halo::for_box(comm, &boundary).unwrap();
        let mut run = Distributed::new(make(), halo, Orb::new(), dt, &mut sys).unwrap();
        run.run_steps(&mut sys, steps).unwrap();
        let totals = run.totals(&sys).unwrap();
        (run.gather(&sys).unwrap(), totals)
    };
    for ranks in 1..=4 {
        let results =
            if ranks == 1 { vec![run(&mut SingleProcess)] } else { ThreadGroup::run(ranks, |mut comm| run(&mut comm)) };
        let (all, totals) = results.into_iter().next().unwrap();
        let all = all.unwrap();
        let moved = differing(&reference, &all);
        println!(
            "{D}D {}, {ranks} ranks: {moved} of {} particles differ; imbalance {:.3}",
            boundary.name(),
            all.len(),
            totals.imbalance
        );
        assert_eq!(moved, 0, "{D}D {} on {ranks} ranks", boundary.name());
        // Every particle kept its mass (the bits above): the ranks' total
        // differs from one sum only by the grouping of the reduction.
        assert_eq!(all.len(), sys0.len());
        assert!(((totals.mass - mass0) / mass0).abs() < 1e-12, "mass {} against {mass0}", totals.mass);
    }
}

/// The paper's T41 between its dummy particles, with the paper's WENO5
/// limiter: the dummies of each end live on the rank that held their
/// sources at the start, and reach the others through the halo.
#[test]
fn the_paper_t41_tube_between_dummy_particles_on_one_to_four_ranks_gives_the_bits_of_one_process() {
    let tube = scene::cases::t41();
    let sys0 = tube.build::<f64>(SmoothingLength::Adaptive { eta: tube.h_factor }).unwrap();
    let (a, b) = tube.domain;
    let dummies = boundary::DummyParticles::<1>::new(a, b).unwrap().into();
    same_bits_on_ranks(&sys0, dummies, || ContactSph::<1>::with_limiter(AntiDiffusiveWeno), TimeStep::Cfl(0.3), 60);
}

/// T42 pushed by a piston: a reflecting wall moving in at 0.5 on the left,
/// one at rest on the right; mirror images across ranks.
#[test]
fn a_tube_pushed_by_a_piston_on_one_to_four_ranks_gives_the_bits_of_one_process() {
    use boundary::{ReflectingWall, Wall};
    let tube = scene::cases::t42();
    let sys0 = tube.build::<f64>(SmoothingLength::Adaptive { eta: tube.h_factor }).unwrap();
    let (a, b) = tube.domain;
    let walls = ReflectingWall::<1>::with_walls(Some(Wall::moving(a, 0.5)), Some(Wall::at_rest(b))).unwrap().into();
    same_bits_on_ranks(&sys0, walls, || ContactSph::<1>::with_limiter(Weno5Minmod), TimeStep::Cfl(0.3), 60);
}

/// A 2D blast in a box closed by walls along x (the lower one a piston)
/// and dummy particles along y: images of dummies across the walls at the
/// corners, on ranks that cut through both.
#[test]
fn a_2d_blast_between_walls_and_dummies_on_one_to_four_ranks_gives_the_bits_of_one_process() {
    use boundary::{DummyParticles, ReflectingWall, Wall};
    let sys0 = blast::<2>(24, SVector::zeros(), |_| true);
    let walls = ReflectingWall::<2>::on_axis(0, Some(Wall::moving(0.0, 0.3)), Some(Wall::at_rest(1.0))).unwrap();
    let b = walls.and(DummyParticles::<2>::on_axis(1, 0.0, 1.0).unwrap()).unwrap();
    // 45 steps: the ranks reorder their particles in space at steps 20
    // and 40, each its own way, without a collective step out of line.
    same_bits_on_ranks(&sys0, b, || ContactSph::<2>::with_limiter(LimitedGradient), TimeStep::Cfl(0.3), 45);
}

/// A 3D blast drifting along a periodic z between walls on x and y: the
/// mirror of a mirror at the edges, periodic images of mirror images.
#[test]
fn a_3d_blast_between_walls_on_one_to_four_ranks_gives_the_bits_of_one_process() {
    use boundary::{Periodic, ReflectingWall};
    let sys0 = blast::<3>(14, SVector::<f64, 3>::new(0.0, 0.0, 0.5), |_| true);
    let walls = ReflectingWall::<3>::on_axis(0, Some(boundary::Wall::at_rest(0.0)), Some(boundary::Wall::at_rest(1.0)))
        .unwrap()
        .and(
            ReflectingWall::<3>::on_axis(1, Some(boundary::Wall::at_rest(0.0)), Some(boundary::Wall::at_rest(1.0)))
                .unwrap(),
        )
        .unwrap()
        .and(Periodic::<3>::along(2, 0.0, 1.0).unwrap())
        .unwrap();
    same_bits_on_ranks(&sys0, walls, || ContactSph::<3>::with_limiter(LimitedGradient), TimeStep::Cfl(0.3), 8);
}

/// Every rank writes its own particles as a VTK piece and rank 0 the
/// master file: read back through vtkio (master, then its pieces), the
/// pieces hold every particle once, with the gathered run's positions and
/// densities.
#[cfg(feature = "vtk")]
#[test]
fn every_rank_writes_its_piece_and_the_master_file_opens_them_as_one_grid() {
    use contact_sph::integrator::Observer;
    use contact_sph::output::vtk::{VtkSeries, vtkio};
    let dir = std::env::temp_dir().join(format!("contact-sph-pieces-{}", std::process::id()));
    let ranks = 3;
    let results = ThreadGroup::run(ranks, |comm| {
        let (rank, size) = (comm.rank(), comm.size());
        let mut sys = blast::<2>(16, SVector::<f64, 2>::new(0.5, 0.2), |id| id % size as u64 == rank as u64);
        let scheme = ContactSph::<2>::with_limiter(LimitedGradient);
        let mut run = Distributed::new(scheme, halo::<2, _>(comm), Orb::new(), TimeStep::Cfl(0.3), &mut sys).unwrap();
        let mut series = VtkSeries::pieces(&dir, "blast", 2, rank, size).unwrap();
        for _ in 0..4 {
            let info = run.step_at_most(&mut sys, f64::INFINITY).unwrap();
            series.observe(&sys, &info).unwrap();
        }
        (sys.len(), run.gather(&sys).unwrap())
    });
    let gathered = results[0].1.clone().unwrap();
    let counts: Vec<usize> = results.iter().map(|r| r.0).collect();
    let mut vtk = vtkio::Vtk::import(dir.join("blast_00001.pvtu")).expect("rank 0 wrote the master file");
    vtk.load_all_pieces().expect("the master file's pieces load");
    let vtkio::model::DataSet::UnstructuredGrid { pieces, .. } = vtk.data else { panic!("an unstructured grid") };
    assert_eq!(pieces.len(), ranks);
    let mut seen = Vec::new();
    for (rank, piece) in pieces.into_iter().enumerate() {
        let piece = piece.into_loaded_piece_data(None).unwrap();
        let points: Vec<f64> = piece.points.cast_into().unwrap();
        let array = |name: &str| -> vtkio::model::IOBuffer {
            piece
                .data
                .point
                .iter()
                .find_map(|a| match a {
                    vtkio::model::Attribute::DataArray(d) if d.name == name => Some(d.data.clone()),
                    _ => None,
                })
                .unwrap_or_else(|| panic!("no {name} array"))
        };
        let ids: Vec<u64> = array("id").cast_into().unwrap();
        let rho: Vec<f64> = array("rho").cast_into().unwrap();
        assert_eq!(ids.len(), counts[rank], "rank {rank}'s piece holds its particles");
        for (k, id) in ids.iter().enumerate() {
            seen.push((*id, [points[3 * k], points[3 * k + 1], points[3 * k + 2]], rho[k]));
        }
    }
    seen.sort_by_key(|s| s.0);
    assert_eq!(seen.len(), gathered.len());
    for ((id, x, rho), (gid, g)) in seen.iter().zip(&gathered) {
        assert_eq!(id, gid);
        assert_eq!([x[0], x[1], x[2]], [g.x[0], g.x[1], 0.0]);
        assert_eq!(*rho, g.rho);
    }
    let index = std::fs::read_to_string(dir.join("blast.pvd")).unwrap();
    assert_eq!(index.matches(".pvtu").count(), 2, "{index}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Toro's test 5 through `ShockTube::run_distributed` (the paper's dummy
/// particles, WENO5-AD): the gas streams across the ranks until one is left
/// with no particle, and the profile is still one process's, bit for bit.
#[test]
fn a_shock_tube_that_empties_a_rank_gives_the_bits_of_one_process() {
    use contact_sph::scene::{RunConfig, cases};
    let tube = cases::toro(5).unwrap();
    let cfg = RunConfig { sum_order: SumOrder::ById, ..RunConfig::default() };
    let serial = tube.run(&cfg, &mut |_| {}).unwrap();
    let results = ThreadGroup::run(2, |comm| tube.run_distributed(comm, &cfg, f64::INFINITY, &mut ()).unwrap());
    let (report, spread) = &results[0];
    let report = report.as_ref().expect("rank 0 has the report");
    assert!(results[1].0.is_none());
    println!("Toro 5 on 2 ranks: imbalance {} at the end, {} bytes a step", spread.imbalance, spread.bytes_per_step);
    assert!(spread.imbalance > 1.9, "no rank was emptied: imbalance {}", spread.imbalance);
    assert_eq!(report.outcome.steps, serial.outcome.steps);
    let (a, b) = (&serial.outcome.system, &report.outcome.system);
    assert_eq!(a.len(), b.len());
    assert_eq!(differing(&by_id(a), &by_id(b)), 0);
    assert_eq!(report.window.rho.to_bits(), serial.window.rho.to_bits());
}
