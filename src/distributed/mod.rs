//! Distributed runs: one part of the particles on each rank, the same
//! answer on any number of ranks.
//!
//! A run over several ranks (MPI processes, or threads of one process for
//! tests) splits the particles among them by a
//! [`Decomposition`]; each rank steps its own
//! particles with the ordinary [`Integrator`], whose
//! boundary is the rank's [`Halo`]: copies of the other ranks' particles
//! within reach, exchanged at each point where the serial engine updates
//! ghosts, so that every stage (summed densities, reconstruction and
//! limiter, pair terms, the time step) sees the neighbourhood it would see
//! in one process. Between steps, particles that moved into another rank's
//! domain move there, with what leapfrog keeps of them.
//!
//! # The same bits on any number of ranks
//! Floating-point sums depend on their order. A distributed run sums in id
//! order ([`SumOrder::ById`]): every pair is
//! evaluated with the particle of smaller id first and every particle adds
//! its terms in increasing id of the partner, so a particle's result depends
//! only on its neighbourhood, which the halo makes complete. The time step
//! is the smallest over the ranks of each rank's own (a minimum, exact in
//! any order). So 1, 2, 3 or 4 ranks give bitwise the same particles, and
//! so does [`SingleProcess`](crate::comm::SingleProcess) (the one-rank run
//! goes through the same code). Against a plain serial
//! [`Integrator`] with [`SumOrder::ById`]
//! and the same box boundary, the results are the same too (the images and
//! dummy particles are made with the same arithmetic); see the tests.
//!
//! # Failures
//! A rank whose step fails (a negative pressure, a vacuum) reports its own
//! error; it also joins the next exchange with its failure flagged, so every
//! other rank stops there with [`StepError::RankFailed`] naming it. No rank
//! waits for ever.
//!
//! The same holds while [`Distributed::new`] builds the run: a rank whose
//! own input fails there (a particle the integrator refuses, a scheme
//! parameter) returns that error, and every other rank returns
//! [`BoundaryError::RankFailed`] (inside [`Error::Config`]) at its next
//! exchange.
//!
//! # Faults caught on every rank
//! - more ranks than particles, or a decomposition that leaves a domain
//!   empty: [`DecompError`](crate::decomp::DecompError) `TooFewParticles` or
//!   `EmptyDomain`;
//! - a domain narrower than the halo's reach, so that a halo would pass
//!   through the neighbouring domain: [`BoundaryError::HaloBeyondNeighbour`];
//! - a particle that moved in one step beyond the halo's reach of its
//!   rank's domain (more than one domain away): [`StepError::Jumped`] on
//!   its rank, [`StepError::RankFailed`] on the others.
//!
//! # Rebalancing
//! With [`Distributed::with_rebalancing`], after every step the ranks
//! compare their particle counts; when the largest count exceeds the mean
//! by the threshold, the particles are decomposed again and move to their
//! new owners (with leapfrog's kept rates, as in a migration). The result
//! does not change by a bit: sums are in id order, whichever rank holds a
//! particle.
//!
//! # Boundaries
//! The halo takes any box boundary ([`Halo::for_box`]): periodic ends,
//! reflecting (and moving) walls and dummy particles, imaged and placed
//! with the one-process arithmetic and order keys, so they give the same
//! bits too.
//!
//! # Not yet
//! Individual time steps and SSP-RK2 are not available in distributed runs
//! ([`ConfigError::Incompatible`]).

mod codec;
mod halo;

pub use halo::Halo;

use crate::comm::Communicator;
use crate::decomp::Decomposition;
use crate::error::{BoundaryError, CommError, ConfigError, Error, StepError};
use crate::integrator::{Integrator, Observer, RunStats, StepInfo, SumOrder, TimeStep};
use crate::particles::ParticleSystem;
use crate::real::{Real, to_f64};
use crate::scheme::{Rates, Scheme};
use codec::{Reader, Writer};
use halo::{read_state, write_state};
use nalgebra::SVector;

/// One rank's part of a distributed run: its integrator (whose boundary is
/// the rank's [`Halo`]) and the decomposition.
#[derive(Debug)]
pub struct Distributed<const D: usize, S, C: Communicator, P, T: Real = f64> {
    integ: Integrator<D, S, Halo<D, C, T>, T>,
    decomp: P,
    /// Rebalance when the largest count over the mean exceeds this.
    threshold: f64,
    rebalances: u64,
    step_limit: u64,
}

/// Totals over all ranks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Totals<const D: usize> {
    /// Particles.
    pub particles: u64,
    /// Total mass.
    pub mass: f64,
    /// Total momentum.
    pub momentum: SVector<f64, D>,
    /// Total energy, internal plus kinetic.
    pub energy: f64,
    /// Largest particle count of a rank over the mean (1 is perfect balance).
    pub imbalance: f64,
}

impl<const D: usize, S, C, P, T> Distributed<D, S, C, P, T>
where
    S: Scheme<D, T>,
    C: Communicator,
    P: Decomposition<D, T>,
    T: Real,
{
    /// Collective: decomposes the particles that every rank holds in `sys`
    /// (each its own share, in any split: all on rank 0, or each rank a
    /// part; ids must be distinct across ranks, see
    /// [`ParticleSystemBuilder::ids`](crate::particles::ParticleSystemBuilder::ids)),
    /// moves each to its owner, and builds the rank's integrator with sums
    /// in id order.
    pub fn new(
        scheme: S,
        mut halo: Halo<D, C, T>,
        mut decomp: P,
        time_step: TimeStep<T>,
        sys: &mut ParticleSystem<D, T>,
    ) -> Result<Self, Error> {
        decomp.decompose(halo.comm(), sys.positions(), None)?;
        let me = halo.comm().rank();
        let (keep, payloads) = leaving(sys, &decomp, me, |w, _| w.u64(0));
        let received = halo.collective(payloads).map_err(|e| Error::Config(ConfigError::Boundary(e)))?;
        sys.retain_fluid(&keep);
        // From here on a failure of this rank alone reaches the others
        // through the halo's drop (see `Halo::set_armed`).
        halo.set_armed(true);
        for (rank, m) in received.iter().enumerate() {
            let mut r = Reader::new(m, rank);
            while !r.is_done() {
                let (id, state, _) = read_arrival::<D, T>(&mut r)?;
                sys.push_fluid(state, id);
            }
        }
        halo.set_armed(false);
        if let Some(rank) = halo.comm().first_failed(sys.is_empty())? {
            return Err(crate::decomp::DecompError::EmptyDomain { rank }.into());
        }
        halo.set_domains(domain_boxes(&decomp));
        halo.set_armed(true);
        let mut integ = Integrator::new(scheme, halo, time_step, sys)?.with_sum_order(SumOrder::ById, sys)?;
        integ.boundary_mut().set_armed(false);
        Ok(Self { integ, decomp, threshold: f64::INFINITY, rebalances: 0, step_limit: u64::MAX })
    }

    /// Rebalances the ranks after any step that leaves the largest particle
    /// count above `threshold` times the mean (at least 1; infinite, the
    /// default, never). One small all-gather per step compares the counts.
    pub fn with_rebalancing(mut self, threshold: f64) -> Result<Self, ConfigError> {
        if !(threshold >= 1.0) {
            return Err(ConfigError::InvalidParameter {
                name: "rebalancing threshold",
                value: threshold,
                requirement: "at least 1",
            });
        }
        self.threshold = threshold;
        Ok(self)
    }

    /// How each rank's integrator evaluates: threads inside every rank
    /// (`Execution::Parallel` with the `rayon` feature), the same bits.
    pub fn with_execution(mut self, exec: crate::parallel::Execution) -> Self {
        self.integ = self.integ.with_execution(exec);
        self
    }

    /// The time-stepping method of every rank (see [`Method`](crate::integrator::Method)):
    /// leapfrog only, for now. SSP-RK2 ends its step with the neighbour
    /// search and density sum of the new state, which particles migrating
    /// between ranks afterwards invalidate, and repeating that search is not
    /// idempotent (the summed density moves $h$): it is
    /// [`ConfigError::Incompatible`].
    pub fn with_method(mut self, method: crate::integrator::Method) -> Result<Self, ConfigError> {
        if method != crate::integrator::Method::Leapfrog {
            return Err(ConfigError::Incompatible {
                what: "SSP-RK2 in a distributed run",
                reason: "its last stage's neighbours would be stale after particles migrate: use leapfrog",
            });
        }
        self.integ = self.integ.with_method(method);
        Ok(self)
    }

    /// The energy variable of every rank (see [`EnergyVariable`](crate::integrator::EnergyVariable)).
    pub fn with_energy(mut self, energy: crate::integrator::EnergyVariable) -> Self {
        self.integ = self.integ.with_energy(energy);
        self
    }

    /// Stops with [`StepError::StepLimit`] after `steps` steps short of the end time.
    pub fn with_step_limit(mut self, steps: u64) -> Self {
        self.step_limit = steps;
        self
    }

    /// The rebalancings so far.
    pub fn rebalances(&self) -> u64 {
        self.rebalances
    }

    /// The rank's integrator.
    pub fn integrator(&self) -> &Integrator<D, S, Halo<D, C, T>, T> {
        &self.integ
    }

    /// The decomposition.
    pub fn decomposition(&self) -> &P {
        &self.decomp
    }

    /// The rank's halo (its communicator, bytes sent).
    pub fn halo(&mut self) -> &mut Halo<D, C, T> {
        self.integ.boundary_mut()
    }

    /// The current time.
    pub fn time(&self) -> f64 {
        self.integ.time()
    }

    /// Collective: one step on every rank, at most `max_dt` long, then the
    /// particles that left this rank's domain move to their owners.
    pub fn step_at_most(&mut self, sys: &mut ParticleSystem<D, T>, max_dt: f64) -> Result<StepInfo, StepError> {
        let done = self.integ.step_at_most(sys, max_dt).and_then(|info| {
            self.migrate(sys, info.time)?;
            self.rebalance_if_needed(sys, info.time)?;
            Ok(info)
        });
        done.map_err(|e| self.failed(e))
    }

    /// Decomposes again and migrates if the counts are out of balance.
    fn rebalance_if_needed(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), StepError> {
        if self.threshold == f64::INFINITY {
            return Ok(());
        }
        let comm = self.integ.boundary_mut().comm();
        let counts = comm.all_gather((sys.len() as u64).to_le_bytes().to_vec());
        let counts = counts
            .map_err(|source| StepError::Communication { source, time })?
            .iter()
            .map(|b| b.get(..8).and_then(|b| b.try_into().ok()).map_or(0, u64::from_le_bytes))
            .collect::<Vec<_>>();
        if crate::decomp::imbalance(&counts) <= self.threshold {
            return Ok(());
        }
        let comm = self.integ.boundary_mut().comm();
        self.decomp
            .decompose(comm, sys.positions(), None)
            .map_err(|source| StepError::Decomposition { source, time })?;
        let boxes = domain_boxes(&self.decomp);
        self.integ.boundary_mut().set_domains(boxes);
        self.rebalances += 1;
        self.migrate(sys, time)
    }

    /// Collective: steps until `t_end` (the last step shortened to land on
    /// it), calling `observer` after every step with this rank's part.
    pub fn run_until<O: Observer<D, T> + ?Sized>(
        &mut self,
        sys: &mut ParticleSystem<D, T>,
        t_end: f64,
        observer: &mut O,
    ) -> Result<RunStats, StepError> {
        let start = self.integ.stats();
        let tol = 1e-12 * t_end.abs().max(1e-300);
        if !(t_end.is_finite() && t_end >= self.time() - tol) {
            return Err(StepError::InvalidEndTime { t_end, time: self.time() });
        }
        while self.time() < t_end - tol {
            // Every rank takes the same steps, so every rank stops here alike.
            if self.integ.stats().steps - start.steps >= self.step_limit {
                return Err(StepError::StepLimit { steps: self.step_limit, time: self.time(), t_end });
            }
            let info = self.step_at_most(sys, t_end - self.time())?;
            observer
                .observe(sys, &info)
                .map_err(|source| self.failed(StepError::Output { source, time: info.time }))?;
        }
        let now = self.integ.stats();
        Ok(RunStats {
            steps: now.steps - start.steps,
            pair_evaluations: now.pair_evaluations - start.pair_evaluations,
            evaluations: now.evaluations - start.evaluations,
            particle_updates: now.particle_updates - start.particle_updates,
        })
    }

    /// Collective: takes `steps` steps.
    pub fn run_steps(&mut self, sys: &mut ParticleSystem<D, T>, steps: u64) -> Result<(), StepError> {
        for _ in 0..steps {
            self.step_at_most(sys, f64::INFINITY)?;
        }
        Ok(())
    }

    /// Collective: mass, momentum and energy summed over the ranks (in rank
    /// order), the particle count and the load imbalance.
    pub fn totals(&mut self, sys: &ParticleSystem<D, T>) -> Result<Totals<D>, CommError> {
        let comm = self.integ.boundary_mut().comm();
        let momentum = sys.total_momentum();
        let mut local = vec![to_f64(sys.total_mass()), to_f64(sys.total_energy())];
        local.extend(momentum.iter().map(|&c| to_f64(c)));
        let sums = comm.all_sum(&local)?;
        let particles = comm.all_sum_u64(sys.len() as u64)?;
        let largest = comm.all_max(sys.len() as f64)?;
        let mean = particles as f64 / comm.size() as f64;
        Ok(Totals {
            particles,
            mass: sums[0],
            energy: sums[1],
            momentum: SVector::from_iterator(sums[2..].iter().copied()),
            imbalance: if mean > 0.0 { largest / mean } else { 1.0 },
        })
    }

    /// Collective: every rank's particles gathered on rank 0, sorted by id
    /// (`None` on the other ranks): for profiles and CSV files.
    #[allow(clippy::type_complexity)]
    pub fn gather(
        &mut self,
        sys: &ParticleSystem<D, T>,
    ) -> Result<Option<Vec<(u64, crate::particles::GhostParticle<D, T>)>>, CommError> {
        let mut w = Writer::default();
        for i in 0..sys.len() {
            w.u64(sys.ids()[i]);
            write_state(&mut w, &sys.particle(i));
        }
        let comm = self.integ.boundary_mut().comm();
        let all = comm.all_gather(w.0)?;
        if comm.rank() != 0 {
            return Ok(None);
        }
        let mut out = Vec::new();
        for (rank, m) in all.iter().enumerate() {
            let mut r = Reader::new(m, rank);
            while !r.is_done() {
                let id = r.u64()?;
                out.push((id, read_state(&mut r)?));
            }
        }
        out.sort_by_key(|p| p.0);
        Ok(Some(out))
    }

    /// Collective: [`gather`](Self::gather) as a particle system on rank 0
    /// (fluid only, in id order, with `sys`'s gas and smoothing rule).
    pub fn gather_system(&mut self, sys: &ParticleSystem<D, T>) -> Result<Option<ParticleSystem<D, T>>, Error> {
        let Some(all) = self.gather(sys)? else { return Ok(None) };
        let mut out = ParticleSystem::empty(*sys.gas(), sys.smoothing_rule())?;
        for (id, p) in all {
            out.push_fluid(p, id);
        }
        Ok(Some(out))
    }

    /// Moves the particles that left this rank's domain to their owners.
    fn migrate(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), StepError> {
        let me = self.integ.boundary_mut().comm().rank();
        let halo = self.integ.boundary_mut();
        for (x, &id) in sys.positions().iter().zip(sys.ids()) {
            let to = self.decomp.owner(x);
            if to != me && !halo.within_reach(me, to) {
                return Err(StepError::Jumped { id, from: me, to, time });
            }
        }
        let integ = &self.integ;
        let (keep, payloads) = leaving(sys, &self.decomp, me, |w, i| write_carried(w, integ.carried(i)));
        let received =
            self.integ.boundary_mut().collective(payloads).map_err(|source| StepError::Boundary { source, time })?;
        let mut arrivals = Vec::new();
        for (rank, m) in received.iter().enumerate() {
            let mut r = Reader::new(m, rank);
            while !r.is_done() {
                match read_arrival::<D, T>(&mut r) {
                    Ok(a) => arrivals.push(a),
                    Err(source) => return Err(self.failed(StepError::Communication { source, time })),
                }
            }
        }
        self.integ.move_particles(sys, &keep, arrivals);
        Ok(())
    }

    /// This rank's step failed with `e`: unless another rank's failure is
    /// the cause, the other ranks are told at the next exchange.
    fn failed(&mut self, e: StepError) -> StepError {
        match e {
            StepError::Boundary { source: BoundaryError::RankFailed { rank }, time } => {
                StepError::RankFailed { rank, time }
            }
            other => {
                self.integ.boundary_mut().fail_step();
                other
            }
        }
    }
}

/// Every domain's box, if the decomposition has boxes.
fn domain_boxes<const D: usize, T: Real, P: Decomposition<D, T>>(decomp: &P) -> Option<Vec<([f64; D], [f64; D])>> {
    (0..decomp.domains()).map(|r| decomp.bounds(r)).collect()
}

/// Which particles stay (by the decomposition), and for each rank the
/// records of those leaving for it: id, state and what `carry` adds.
fn leaving<const D: usize, T: Real, P: Decomposition<D, T>>(
    sys: &ParticleSystem<D, T>,
    decomp: &P,
    me: usize,
    carry: impl Fn(&mut Writer, usize),
) -> (Vec<bool>, Vec<Vec<u8>>) {
    let mut out: Vec<Writer> = (0..decomp.domains().max(1)).map(|_| Writer::default()).collect();
    let mut keep = Vec::with_capacity(sys.len());
    for i in 0..sys.len() {
        let owner = decomp.owner(&sys.positions()[i]);
        let stays = owner == me || owner >= out.len();
        keep.push(stays);
        if !stays {
            let w = &mut out[owner];
            w.u64(sys.ids()[i]);
            write_state(w, &sys.particle(i));
            carry(w, i);
        }
    }
    (keep, out.into_iter().map(|w| w.0).collect())
}

/// Leapfrog's kept rates of a moving particle.
fn write_carried<const D: usize, T: Real>(w: &mut Writer, (r, energy): (Rates<D, T>, T)) {
    w.u64(1);
    w.real(r.drho);
    w.vector(&r.dv);
    w.real(r.de);
    w.real(r.signal);
    w.real(energy);
}

/// An arriving particle: id, state and carried rates (none at the start).
fn read_arrival<const D: usize, T: Real>(r: &mut Reader<'_>) -> Result<crate::integrator::Arrival<D, T>, CommError> {
    let id = r.u64()?;
    let state = read_state(r)?;
    // The initial distribution carries no rates (flag 0); a step's migration does.
    let mut carried = (Rates::default(), T::zero());
    if r.u64()? == 1 {
        carried.0.drho = r.real()?;
        carried.0.dv = r.vector()?;
        carried.0.de = r.real()?;
        carried.0.signal = r.real()?;
        carried.1 = r.real()?;
    }
    Ok((id, state, carried))
}
