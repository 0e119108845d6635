//! The distributed-run flags that `scene` and `shock_tube` share, and
//! running a closure on the ranks they ask for: threads of this process
//! (`contact_sph::comm::ThreadGroup`), or with `--mpi` the ranks of the MPI
//! job this process is one of. A child module of each tool's flag module
//! (it reads flags with the parent's `args`).

use super::args::{Args, Spec, fail};
use contact_sph::Error;
use contact_sph::comm::{Communicator, ThreadGroup};

/// How a run is spread over ranks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ranks {
    /// Ranks of a distributed run (`None`: one process, no halo).
    pub ranks: Option<usize>,
    /// The ranks are MPI's world (else threads of this process).
    pub mpi: bool,
    /// Sums in id order (as every distributed run sums).
    pub by_id: bool,
    /// Rebalance above this imbalance (distributed runs).
    pub rebalance: f64,
}

/// Adds the flags to `spec`.
pub fn declare(spec: Spec) -> Spec {
    spec.value("--ranks", "N", "a distributed run on N ranks (threads of this process, or MPI's with --mpi)")
        .switch("--mpi", "the ranks are the MPI job's (the mpi feature; run under mpirun -np N with --ranks N)")
        .value(
            "--rebalance",
            "X",
            "distributed: rebalance when the largest rank holds X times the mean (default never)",
        )
        .value(
            "--sum-order",
            "ORDER",
            "storage (default) or id: every particle's sums in id order, as distributed runs sum",
        )
}

/// Reads the flags (a message and exit status 2 for a combination that
/// cannot run).
pub fn parse(args: &Args) -> Ranks {
    let ranks = args.size("--ranks", 1);
    let mpi = args.has("--mpi");
    if mpi && ranks.is_none() {
        fail("--mpi needs --ranks N, the world size mpirun starts");
    }
    if mpi && !cfg!(feature = "mpi") {
        fail("--mpi needs the mpi feature (cargo build --features mpi ...)");
    }
    if ranks.is_none() && args.has("--rebalance") {
        fail("--rebalance needs --ranks");
    }
    let rebalance = args.number_where("--rebalance", "a number of at least 1", |x| x >= 1.0).unwrap_or(f64::INFINITY);
    if ranks.is_some() && args.text("--timestep") == Some("individual") {
        fail("--ranks: distributed runs step globally (--timestep global)");
    }
    let by_id = args.choice("--sum-order", &[("storage", false), ("id", true)]).unwrap_or(false);
    Ranks { ranks, mpi, by_id, rebalance }
}

/// The closure a distributed run is: one rank's part, given its communicator.
pub type RankRun<'a, R> = &'a (dyn Fn(&mut dyn Communicator) -> Result<R, Error> + Sync);

impl Ranks {
    /// `run` on every rank: rank 0's result, or with threads the first
    /// error that is a rank's own (not another rank's failure reported);
    /// `None` on the other MPI ranks (an error there is printed and ends
    /// the process with status 2, as on rank 0).
    pub fn run<R: Send>(&self, run: RankRun<'_, R>) -> Option<Result<R, Error>> {
        let ranks = self.ranks.expect("a distributed run has --ranks");
        if self.mpi { mpi_world(ranks, run) } else { Some(first_error(ThreadGroup::run(ranks, |comm| run(comm)))) }
    }
}

/// Rank 0's result, or the first error that is a rank's own.
fn first_error<R>(results: Vec<Result<R, Error>>) -> Result<R, Error> {
    use contact_sph::{BoundaryError, ConfigError, StepError};
    let echo = |e: &Error| {
        matches!(
            e,
            Error::Step(StepError::RankFailed { .. })
                | Error::Step(StepError::Boundary { source: BoundaryError::RankFailed { .. }, .. })
                | Error::Config(ConfigError::Boundary(BoundaryError::RankFailed { .. }))
        )
    };
    let own = results.iter().position(|r| r.as_ref().is_err_and(|e| !echo(e)));
    results.into_iter().nth(own.unwrap_or(0)).expect("at least one rank")
}

/// `run` on this process's rank of MPI's world (of `ranks` ranks): rank
/// 0's result, `None` elsewhere.
#[cfg(feature = "mpi")]
fn mpi_world<R>(ranks: usize, run: RankRun<'_, R>) -> Option<Result<R, Error>> {
    let mut comm =
        contact_sph::comm::MpiCommunicator::init_expecting(ranks).unwrap_or_else(|e| fail(&format!("--mpi: {e}")));
    let rank = comm.rank();
    let result = run(&mut comm);
    if rank == 0 {
        return Some(result);
    }
    if let Err(e) = result {
        fail(&format!("rank {rank}: {e}"));
    }
    None
}

/// Without the `mpi` feature `--mpi` is refused when the flags are read.
#[cfg(not(feature = "mpi"))]
fn mpi_world<R>(_: usize, _: RankRun<'_, R>) -> Option<Result<R, Error>> {
    unreachable!("--mpi is refused without the mpi feature")
}
