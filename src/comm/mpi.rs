//! The ranks of an MPI job, through rsmpi (the `mpi` feature).

use std::marker::PhantomData;

use mpi::Count;
use mpi::collective::SystemOperation;
use mpi::datatype::PartitionMut;
use mpi::environment::{Threading, Universe};
use mpi::topology::{Rank, SimpleCommunicator};
use mpi::traits::{Communicator as _, CommunicatorCollectives, Destination, Source};

use super::{CommError, Communicator};

/// The tag of the point-to-point messages of [`exchange`](Communicator::exchange).
const EXCHANGE_TAG: mpi::Tag = 17;

/// The largest point-to-point message [`exchange`](Communicator::exchange)
/// sends (1 GiB, below MPI's `int` counts): a longer buffer goes as
/// several messages of this length and a last, shorter one (possibly
/// empty), which tells the receiver that the buffer is complete.
const CHUNK: usize = 1 << 30;

/// The ranks of an MPI job (the `mpi` feature), through
/// [rsmpi](https://docs.rs/mpi/0.8).
///
/// It owns MPI: [`init`](Self::init) initialises the library, dropping the
/// communicator finalises it (and MPI cannot be initialised again in that
/// process). It works on its own duplicate of `MPI_COMM_WORLD`, so its
/// messages never match those of other code in the process.
///
/// - [`exchange`](Communicator::exchange) is point-to-point: every buffer
///   to another rank is sent by a non-blocking send (as pieces of at most
///   1 GiB), then each rank's message is received by a matched probe, so no
///   count needs to be exchanged first and no length limit applies;
/// - [`all_gather`](Communicator::all_gather) is `MPI_Allgather` of the
///   lengths, then `MPI_Allgatherv` of the bytes (in several rounds if the
///   total exceeds MPI's `int` counts: every rank knows every length, so all
///   agree on the rounds);
/// - [`all_min`](Communicator::all_min), [`all_max`](Communicator::all_max),
///   [`all_sum_u64`](Communicator::all_sum_u64) and
///   [`first_failed`](Communicator::first_failed) are one `MPI_Allreduce`
///   each (a NaN anywhere still gives NaN);
///   [`all_sum`](Communicator::all_sum) is the provided one, which adds in
///   rank order (`MPI_SUM`'s order is the library's).
///
/// MPI is initialised with `MPI_THREAD_FUNNELED`: the communicator is
/// neither `Send` nor `Sync`, so every MPI call is made by the thread that
/// initialised it, while other threads (rayon's) may compute.
///
/// ```compile_fail
/// fn send<T: Send>() {}
/// send::<contact_sph::comm::MpiCommunicator>();
/// ```
///
/// # Errors
///
/// A second [`init`](Self::init) in one process gives
/// [`CommError::Backend`]; a world of another size than
/// [`init_expecting`](Self::init_expecting) asked for gives
/// [`CommError::WorldSize`]. Inside the collectives MPI's own errors are
/// not returned: rsmpi 0.8 does not report them, and MPI's default error
/// handler (`MPI_ERRORS_ARE_FATAL`) ends the whole job, which is also what
/// happens to the other ranks when one dies.
///
/// ```no_run
/// use contact_sph::comm::{Communicator, MpiCommunicator};
///
/// // `mpirun -np 4 my_program`
/// let mut comm = MpiCommunicator::init_expecting(4)?;
/// let total = comm.all_sum_u64(100)?;
/// assert_eq!(total, 400);
/// # Ok::<(), contact_sph::CommError>(())
/// ```
pub struct MpiCommunicator {
    // Declared before `universe`, so that it is freed before MPI is finalised.
    comm: SimpleCommunicator,
    rank: usize,
    size: usize,
    /// Finalises MPI when dropped.
    _universe: Universe,
    /// Not `Send` (nor `Sync`) with any MPI library (Open MPI's handles are
    /// pointers, MPICH's integers): MPI is initialised `FUNNELED`.
    _not_send: PhantomData<*const ()>,
}

impl std::fmt::Debug for MpiCommunicator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpiCommunicator").field("rank", &self.rank).field("size", &self.size).finish_non_exhaustive()
    }
}

impl MpiCommunicator {
    /// Initialises MPI and returns this process's rank of the world.
    ///
    /// # Errors
    ///
    /// [`CommError::Backend`] if MPI is already initialised in this process
    /// (by an earlier `init`, even one since dropped, or by other code), or
    /// the world's rank or size is out of range.
    pub fn init() -> Result<Self, CommError> {
        let (universe, _threading) = mpi::initialize_with_threading(Threading::Funneled).ok_or_else(|| {
            CommError::Backend(
                "MPI is already initialised (or finalised) in this process: MpiCommunicator::init can succeed once"
                    .to_string(),
            )
        })?;
        let comm = universe.world().duplicate();
        let rank = usize::try_from(comm.rank()).map_err(|_| backend(format!("MPI rank {}", comm.rank())))?;
        let size = usize::try_from(comm.size()).map_err(|_| backend(format!("MPI world size {}", comm.size())))?;
        if rank >= size {
            return Err(backend(format!("MPI rank {rank} of a world of {size}")));
        }
        Ok(Self { comm, rank, size, _universe: universe, _not_send: PhantomData })
    }

    /// [`init`](Self::init), and checks that the world has `ranks` ranks.
    ///
    /// A launcher that does not match the MPI library (an Open MPI binary
    /// under MPICH's `mpiexec`, say) starts `ranks` independent processes
    /// with a world of one rank each: every one of them would compute the
    /// whole problem. This check stops that at once.
    ///
    /// # Errors
    ///
    /// Those of [`init`](Self::init), and [`CommError::WorldSize`] if the
    /// world has another size (MPI is finalised again then).
    pub fn init_expecting(ranks: usize) -> Result<Self, CommError> {
        let comm = Self::init()?;
        check_world_size(ranks, comm.size)?;
        Ok(comm)
    }

    /// The rank of `r` (below the world's size, which is an MPI `int`).
    fn mpi_rank(r: usize) -> Rank {
        // `r < size`, and `size` came from MPI as an `int`.
        Rank::try_from(r).unwrap_or(Rank::MAX)
    }

    /// `op` of `[a, b]` over all ranks, element-wise.
    fn all_reduce2(&self, a: f64, b: f64, op: SystemOperation) -> [f64; 2] {
        let send = [a, b];
        let mut recv = [0.0f64; 2];
        self.comm.all_reduce_into(&send[..], &mut recv[..], op);
        recv
    }
}

/// [`CommError::WorldSize`] unless `found == expected`.
fn check_world_size(expected: usize, found: usize) -> Result<(), CommError> {
    if found == expected { Ok(()) } else { Err(CommError::WorldSize { expected, found }) }
}

fn backend(what: String) -> CommError {
    CommError::Backend(what)
}

/// The pieces `buf` is sent as: full chunks, then one shorter (possibly empty).
fn chunks(buf: &[u8], chunk: usize) -> impl Iterator<Item = &[u8]> {
    let full = buf.len() / chunk;
    (0..=full).map(move |i| &buf[i * chunk..((i + 1) * chunk).min(buf.len())])
}

/// The rounds of an all-gather of messages of lengths `lens` on `ranks`
/// ranks: in round `k`, rank `r` sends its bytes `k * per_round ..` (at most
/// `per_round` of them), so that no round's total exceeds `i32::MAX`.
/// Returns `(per_round, rounds)`.
fn gather_rounds(lens: &[usize], ranks: usize) -> (usize, usize) {
    let per_round = (i32::MAX as usize / ranks.max(1)).max(1);
    let longest = lens.iter().copied().max().unwrap_or(0);
    (per_round, longest.div_ceil(per_round))
}

/// A length or offset of at most `i32::MAX` (as [`gather_rounds`] makes
/// them) as an MPI count.
fn count(n: usize) -> Result<Count, CommError> {
    Count::try_from(n).map_err(|_| backend(format!("{n} elements exceed MPI's int counts")))
}

impl Communicator for MpiCommunicator {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    /// [`CommError::BufferCount`] (before anything is sent) unless `send`
    /// holds one buffer per rank.
    fn exchange(&mut self, mut send: Vec<Vec<u8>>) -> Result<Vec<Vec<u8>>, CommError> {
        super::one_buffer_per_rank(&send, self.size)?;
        let me = self.rank;
        let own = std::mem::take(&mut send[me]);
        let mut received: Vec<Vec<u8>> = vec![Vec::new(); self.size];
        let comm = &self.comm;
        mpi::request::scope(|scope| {
            let mut requests = Vec::new();
            for (r, buf) in send.iter().enumerate() {
                if r == me {
                    continue;
                }
                let dest = comm.process_at_rank(Self::mpi_rank(r));
                for piece in chunks(buf, CHUNK) {
                    requests.push(dest.immediate_send_with_tag(scope, piece, EXCHANGE_TAG));
                }
            }
            for (r, into) in received.iter_mut().enumerate() {
                if r == me {
                    continue;
                }
                let source = comm.process_at_rank(Self::mpi_rank(r));
                loop {
                    let (piece, _status) = source.receive_vec_with_tag::<u8>(EXCHANGE_TAG);
                    let last = piece.len() < CHUNK;
                    if into.is_empty() {
                        *into = piece;
                    } else {
                        into.extend_from_slice(&piece);
                    }
                    if last {
                        break;
                    }
                }
            }
            for request in requests {
                request.wait_without_status();
            }
        });
        received[me] = own;
        Ok(received)
    }

    fn all_gather(&mut self, bytes: Vec<u8>) -> Result<Vec<Vec<u8>>, CommError> {
        let len = bytes.len() as u64;
        let mut lens64 = vec![0u64; self.size];
        self.comm.all_gather_into(&len, &mut lens64[..]);
        // Every rank has the same `lens`, so every rank takes the same branch
        // below and none is left waiting in a collective.
        let lens: Vec<usize> = lens64
            .iter()
            .map(|&l| usize::try_from(l))
            .collect::<Result<_, _>>()
            .map_err(|_| backend("a rank's all_gather message does not fit this rank's memory".to_string()))?;
        let mut out: Vec<Vec<u8>> = lens.iter().map(|&l| Vec::with_capacity(l)).collect();
        let (per_round, rounds) = gather_rounds(&lens, self.size);
        for k in 0..rounds {
            let start = |l: usize| (k * per_round).min(l);
            let counts: Vec<usize> = lens.iter().map(|&l| (start(l) + per_round).min(l) - start(l)).collect();
            let total: usize = counts.iter().sum();
            let mut displs = Vec::with_capacity(self.size);
            let mut at = 0usize;
            for &c in &counts {
                displs.push(count(at)?);
                at += c;
            }
            let counts_mpi: Vec<Count> = counts.iter().map(|&c| count(c)).collect::<Result<_, _>>()?;
            let mine = &bytes[start(bytes.len())..start(bytes.len()) + counts[self.rank]];
            let mut buf = vec![0u8; total];
            {
                let mut partition = PartitionMut::new(&mut buf[..], &counts_mpi[..], &displs[..]);
                self.comm.all_gather_varcount_into(mine, &mut partition);
            }
            let mut at = 0usize;
            for (o, &c) in out.iter_mut().zip(&counts) {
                o.extend_from_slice(&buf[at..at + c]);
                at += c;
            }
        }
        // This rank's own message, unchanged (and without a copy).
        out[self.rank] = bytes;
        Ok(out)
    }

    /// One `MPI_Allreduce` of `[x, NaN flag]` with `MPI_MIN`: the minimum
    /// of the numbers, and NaN if any rank's `x` is NaN.
    fn all_min(&mut self, x: f64) -> Result<f64, CommError> {
        let nan = x.is_nan();
        let [m, flag] =
            self.all_reduce2(if nan { f64::INFINITY } else { x }, if nan { -1.0 } else { 0.0 }, SystemOperation::min());
        Ok(if flag < 0.0 { f64::NAN } else { m })
    }

    /// One `MPI_Allreduce` of `[x, NaN flag]` with `MPI_MAX`: the maximum
    /// of the numbers, and NaN if any rank's `x` is NaN.
    fn all_max(&mut self, x: f64) -> Result<f64, CommError> {
        let nan = x.is_nan();
        let [m, flag] = self.all_reduce2(
            if nan { f64::NEG_INFINITY } else { x },
            if nan { 1.0 } else { 0.0 },
            SystemOperation::max(),
        );
        Ok(if flag > 0.0 { f64::NAN } else { m })
    }

    /// One `MPI_Allreduce` with `MPI_SUM` on `u64` (exact: integers; a sum
    /// beyond `u64::MAX` wraps).
    fn all_sum_u64(&mut self, x: u64) -> Result<u64, CommError> {
        let mut sum = 0u64;
        self.comm.all_reduce_into(&x, &mut sum, SystemOperation::sum());
        Ok(sum)
    }

    /// One `MPI_Allreduce` with `MPI_MIN` of this rank's number if it
    /// failed (the world's size if not).
    fn first_failed(&mut self, failed: bool) -> Result<Option<usize>, CommError> {
        let mine = if failed { self.rank as u64 } else { self.size as u64 };
        let mut lowest = 0u64;
        self.comm.all_reduce_into(&mine, &mut lowest, SystemOperation::min());
        Ok(usize::try_from(lowest).ok().filter(|&r| r < self.size))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_size_check() {
        assert_eq!(check_world_size(4, 4), Ok(()));
        assert_eq!(check_world_size(4, 1), Err(CommError::WorldSize { expected: 4, found: 1 }));
    }

    #[test]
    fn chunks_end_with_a_short_piece() {
        let lens = |buf: &[u8], c| chunks(buf, c).map(<[u8]>::len).collect::<Vec<_>>();
        assert_eq!(lens(&[], 4), vec![0]);
        assert_eq!(lens(&[0; 3], 4), vec![3]);
        assert_eq!(lens(&[0; 4], 4), vec![4, 0]);
        assert_eq!(lens(&[0; 9], 4), vec![4, 4, 1]);
        let buf: Vec<u8> = (0..10).collect();
        assert_eq!(chunks(&buf, 4).flatten().copied().collect::<Vec<_>>(), buf);
    }

    #[test]
    fn gather_rounds_fit_int_counts() {
        assert_eq!(gather_rounds(&[0, 0], 2), (i32::MAX as usize / 2, 0));
        assert_eq!(gather_rounds(&[5, 0, 3], 3).1, 1);
        let (per, rounds) = gather_rounds(&[3 << 30, 0], 2);
        assert!(per * 2 <= i32::MAX as usize);
        assert_eq!(rounds, (3usize << 30).div_ceil(per));
    }

    /// The one test of this binary that initialises MPI (a process can do
    /// it once): a world of one rank when run without a launcher.
    #[test]
    fn a_world_of_one() {
        let mut c = match MpiCommunicator::init() {
            Ok(c) => c,
            Err(e) => panic!("MPI init: {e}"),
        };
        assert!(matches!(MpiCommunicator::init(), Err(CommError::Backend(_))));
        assert!(matches!(MpiCommunicator::init_expecting(1), Err(CommError::Backend(_))));
        if c.size() != 1 {
            return; // run under a launcher: examples/mpi_check covers that
        }
        assert_eq!(c.rank(), 0);
        assert_eq!(c.exchange(vec![vec![1, 2, 3]]).unwrap(), vec![vec![1, 2, 3]]);
        assert_eq!(c.exchange(vec![vec![]; 2]), Err(CommError::BufferCount { found: 2, ranks: 1 }));
        assert_eq!(c.all_gather(vec![4, 5]).unwrap(), vec![vec![4, 5]]);
        assert_eq!(c.all_gather(vec![]).unwrap(), vec![Vec::<u8>::new()]);
        assert_eq!(c.all_min(2.0).unwrap(), 2.0);
        assert_eq!(c.all_max(-2.0).unwrap(), -2.0);
        assert!(c.all_min(f64::NAN).unwrap().is_nan());
        assert!(c.all_max(f64::NAN).unwrap().is_nan());
        assert_eq!(c.all_sum(&[1.0, 2.0]).unwrap(), vec![1.0, 2.0]);
        assert_eq!(c.all_sum_u64(7).unwrap(), 7);
        assert_eq!(c.first_failed(false).unwrap(), None);
        assert_eq!(c.first_failed(true).unwrap(), Some(0));
        assert!(format!("{c:?}").contains("rank: 0"));
    }
}
