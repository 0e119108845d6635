//! Running a scene over the ranks of a communicator.

use super::run::{RunConfig, RunOutcome, SchemeTask, with_scheme};
use crate::comm::Communicator;
use crate::decomp::Orb;
use crate::distributed::{Distributed, Halo};
use crate::error::{ConfigError, Error};
use crate::integrator::{Observer, Stepping, TimeStep};
use crate::particles::{ParticleSystem, SmoothingLength};
use crate::real::Real;
use crate::scheme::Scheme;
use std::time::Instant;

/// What a distributed run did: rank 0's gathered outcome and the run's
/// communication and balance.
#[derive(Clone, Debug)]
pub struct DistributedOutcome<const D: usize, T: Real = f64> {
    /// On rank 0: the run as [`RunOutcome`], its initial and final systems
    /// gathered from every rank in id order, its counts summed over the
    /// ranks (a pair whose particles live on two ranks is evaluated, and
    /// counted, on both); `None` on every other rank.
    pub outcome: Option<RunOutcome<D, T>>,
    /// The number of ranks.
    pub ranks: usize,
    /// Bytes all ranks sent to one another per step (halo exchanges,
    /// migrations and rebalancings), over the run.
    pub bytes_per_step: f64,
    /// Collective exchanges per step (each a message to every other rank).
    pub exchanges_per_step: f64,
    /// The largest particle count of a rank over the mean, at the end.
    pub imbalance: f64,
    /// The halo copies held by all ranks over the particles they own, at the end.
    pub halo_fraction: f64,
    /// The rebalancings during the run.
    pub rebalances: u64,
}

/// Collective: runs `sys` to `t_end` over the ranks of `halo`'s
/// communicator, with the scheme and run settings of `cfg` and the domains
/// of an [`Orb`] rebalanced above `rebalance` (see
/// [`Distributed::with_rebalancing`]; infinite for never), calling
/// `observer` after every step on every rank with the rank's own particles
/// (a [`VtkSeries::pieces`](crate::output) writes each rank's piece; a
/// closure `|sys, info| ...` reports progress). An observer's error on one
/// rank stops every rank.
///
/// Every rank passes its own share of the particles (any split, ids
/// distinct across ranks: all on rank 0 and none elsewhere will do) and
/// the same `cfg`, `t_end`, `dt` and halo settings. Sums are in id order
/// (`cfg.sum_order` is not used), so the result equals, bit for bit, a
/// serial run of [`simulate`](super::simulate) with
/// [`SumOrder::ById`](crate::SumOrder::ById) and the box boundary the
/// halo's axes describe. Individual time steps are
/// [`ConfigError::Incompatible`]. The wall time covers the stepping alone
/// (on rank 0; every rank waits for the slowest at each exchange).
pub fn simulate_distributed<const D: usize, T: Real, C: Communicator>(
    halo: Halo<D, C, T>,
    sys: ParticleSystem<D, T>,
    t_end: f64,
    dt: TimeStep<T>,
    cfg: &RunConfig,
    rebalance: f64,
    observer: &mut dyn Observer<D, T>,
) -> Result<DistributedOutcome<D, T>, Error> {
    /// The run, waiting for its scheme.
    struct Run<'a, const D: usize, T: Real, C: Communicator> {
        halo: Halo<D, C, T>,
        sys: ParticleSystem<D, T>,
        t_end: f64,
        dt: TimeStep<T>,
        cfg: &'a RunConfig,
        rebalance: f64,
        observer: &'a mut dyn Observer<D, T>,
    }
    impl<const D: usize, T: Real, C: Communicator> SchemeTask<D, T> for Run<'_, D, T, C> {
        type Output = DistributedOutcome<D, T>;
        fn run<S: Scheme<D, T>>(self, scheme: S) -> Result<DistributedOutcome<D, T>, Error> {
            let Run { halo, mut sys, t_end, dt, cfg, rebalance, observer } = self;
            if cfg.stepping != Stepping::Global {
                return Err(ConfigError::Incompatible {
                    what: "individual time steps",
                    reason: "distributed runs step globally",
                }
                .into());
            }
            if !cfg.adaptive_h {
                sys.set_smoothing_rule(SmoothingLength::Fixed)?;
            }
            let name = scheme.name();
            let mut run = Distributed::new(scheme, halo, Orb::new(), dt, &mut sys)?
                .with_execution(cfg.execution)
                .with_method(cfg.method)?
                .with_energy(cfg.energy)
                .with_step_limit(cfg.max_steps.unwrap_or(u64::MAX))
                .with_rebalancing(rebalance)?;
            let initial = run.gather_system(&sys)?;
            let (sent_before, exchanges_before) = (run.halo().bytes_sent(), run.halo().exchanges());
            let start = Instant::now();
            let stats = run.run_until(&mut sys, t_end, observer)?;
            let wall_s = start.elapsed().as_secs_f64();
            let sent = run.halo().bytes_sent() - sent_before;
            let exchanges = run.halo().exchanges() - exchanges_before;
            let remote = run.halo().remote_count() as u64;
            let comm = run.halo().comm();
            let ranks = comm.size();
            let bytes = comm.all_sum_u64(sent)?;
            let halo_copies = comm.all_sum_u64(remote)?;
            let pair_solves = comm.all_sum_u64(stats.pair_evaluations)?;
            let updates = comm.all_sum_u64(stats.particle_updates)?;
            let totals = run.totals(&sys)?;
            let system = run.gather_system(&sys)?;
            let outcome = initial.zip(system).map(|(initial, system)| RunOutcome {
                initial,
                system,
                steps: stats.steps,
                pair_solves,
                updates,
                evaluations: stats.evaluations,
                wall_s,
                scheme: name,
            });
            Ok(DistributedOutcome {
                outcome,
                ranks,
                bytes_per_step: bytes as f64 / stats.steps.max(1) as f64,
                exchanges_per_step: exchanges as f64 / stats.steps.max(1) as f64,
                imbalance: totals.imbalance,
                halo_fraction: halo_copies as f64 / totals.particles.max(1) as f64,
                rebalances: run.rebalances(),
            })
        }
    }
    with_scheme(cfg, Run { halo, sys, t_end, dt, cfg, rebalance, observer })
}
