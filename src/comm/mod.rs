//! Communication between the ranks of a distributed run.
//!
//! A [`Communicator`] is the only thing the distributed engine knows of the
//! other ranks: two collective operations on bytes, [`exchange`]
//! (each rank sends its own buffer to every other rank) and [`all_gather`]
//! (every rank receives every rank's buffer), and reductions built on them.
//! Every operation is *collective*: all ranks call it, in the same order.
//!
//! Implementations:
//! - [`SingleProcess`]: one rank, always compiled, so that a serial run and
//!   a one-rank run go through the same code;
//! - [`ThreadGroup`]: several ranks as threads of one process, for tests of
//!   the distributed logic without MPI;
//! - `MpiCommunicator` (the `mpi` feature): the ranks of an MPI job.
//!
//! [`exchange`]: Communicator::exchange
//! [`all_gather`]: Communicator::all_gather

#[cfg(feature = "mpi")]
mod mpi;
mod single;
mod threads;

#[cfg(feature = "mpi")]
pub use mpi::MpiCommunicator;
pub use single::SingleProcess;
pub use threads::{ThreadComm, ThreadGroup};

pub use crate::error::CommError;

/// The ranks of a distributed run, as the engine sees them.
///
/// The two required operations move bytes; every record the engine sends
/// is encoded by it (little-endian scalars), so an implementation needs to
/// know nothing of particles. Both are collective: every rank of the group
/// calls them, in the same order, or the run deadlocks (the engine makes
/// sure of that, also when a rank fails: see [`StepError::RankFailed`](crate::StepError::RankFailed)).
pub trait Communicator {
    /// This rank, in `0..size()`.
    fn rank(&self) -> usize;

    /// The number of ranks.
    fn size(&self) -> usize;

    /// All-to-all exchange: `send[r]` goes to rank `r` (`send` holds one
    /// buffer per rank, this rank's own included); returns, indexed by
    /// source rank, what every rank sent to this one (this rank's own
    /// buffer comes back unchanged). Empty buffers are allowed.
    fn exchange(&mut self, send: Vec<Vec<u8>>) -> Result<Vec<Vec<u8>>, CommError>;

    /// All-gather: every rank's `bytes`, indexed by rank, on every rank.
    fn all_gather(&mut self, bytes: Vec<u8>) -> Result<Vec<Vec<u8>>, CommError>;

    /// The smallest of every rank's `x` (a NaN anywhere gives NaN).
    fn all_min(&mut self, x: f64) -> Result<f64, CommError> {
        Ok(self.gather_f64(&[x])?.iter().map(|v| v[0]).fold(f64::INFINITY, nan_min))
    }

    /// The largest of every rank's `x` (a NaN anywhere gives NaN).
    fn all_max(&mut self, x: f64) -> Result<f64, CommError> {
        Ok(-self.gather_f64(&[-x])?.iter().map(|v| v[0]).fold(f64::INFINITY, nan_min))
    }

    /// Element-wise sums of every rank's `x` (all of one length), added in
    /// rank order: the same bits on every rank and in every run.
    fn all_sum(&mut self, x: &[f64]) -> Result<Vec<f64>, CommError> {
        let all = self.gather_f64(x)?;
        let mut sum = vec![0.0; x.len()];
        for v in &all {
            for (s, &a) in sum.iter_mut().zip(v) {
                *s += a;
            }
        }
        Ok(sum)
    }

    /// The sum of every rank's count.
    fn all_sum_u64(&mut self, x: u64) -> Result<u64, CommError> {
        let all = self.all_gather(x.to_le_bytes().to_vec())?;
        let mut sum = 0u64;
        for (rank, b) in all.iter().enumerate() {
            if b.len() != 8 {
                return Err(CommError::Malformed { rank, bytes: b.len(), record: 8 });
            }
            sum += u64::from_le_bytes(bytes8(b));
        }
        Ok(sum)
    }

    /// The lowest rank whose `failed` is true, if any: how the ranks agree
    /// that a step failed somewhere.
    fn first_failed(&mut self, failed: bool) -> Result<Option<usize>, CommError> {
        let all = self.all_gather(vec![u8::from(failed)])?;
        Ok(all.iter().position(|b| b.first() == Some(&1)))
    }

    /// Every rank's `x`, indexed by rank (the provided reductions use it).
    fn gather_f64(&mut self, x: &[f64]) -> Result<Vec<Vec<f64>>, CommError> {
        let bytes = x.iter().flat_map(|v| v.to_le_bytes()).collect();
        let all = self.all_gather(bytes)?;
        all.iter()
            .enumerate()
            .map(|(rank, b)| {
                if b.len() != 8 * x.len() {
                    return Err(CommError::Malformed { rank, bytes: b.len(), record: 8 * x.len().max(1) });
                }
                Ok(b.chunks_exact(8).map(f64_le).collect())
            })
            .collect()
    }
}

/// A communicator lent: code that takes a `C: Communicator` by value also
/// takes `&mut comm` (the [`ThreadComm`] that [`ThreadGroup::run`] lends to
/// each rank, say). Every method is forwarded, the provided ones too, so an
/// implementation's own reductions are kept.
impl<C: Communicator + ?Sized> Communicator for &mut C {
    fn rank(&self) -> usize {
        (**self).rank()
    }

    fn size(&self) -> usize {
        (**self).size()
    }

    fn exchange(&mut self, send: Vec<Vec<u8>>) -> Result<Vec<Vec<u8>>, CommError> {
        (**self).exchange(send)
    }

    fn all_gather(&mut self, bytes: Vec<u8>) -> Result<Vec<Vec<u8>>, CommError> {
        (**self).all_gather(bytes)
    }

    fn all_min(&mut self, x: f64) -> Result<f64, CommError> {
        (**self).all_min(x)
    }

    fn all_max(&mut self, x: f64) -> Result<f64, CommError> {
        (**self).all_max(x)
    }

    fn all_sum(&mut self, x: &[f64]) -> Result<Vec<f64>, CommError> {
        (**self).all_sum(x)
    }

    fn all_sum_u64(&mut self, x: u64) -> Result<u64, CommError> {
        (**self).all_sum_u64(x)
    }

    fn first_failed(&mut self, failed: bool) -> Result<Option<usize>, CommError> {
        (**self).first_failed(failed)
    }

    fn gather_f64(&mut self, x: &[f64]) -> Result<Vec<Vec<f64>>, CommError> {
        (**self).gather_f64(x)
    }
}

/// [`CommError::BufferCount`] unless `send` holds one buffer for each of
/// `ranks` ranks: every implementation's check before it sends anything.
pub(crate) fn one_buffer_per_rank(send: &[Vec<u8>], ranks: usize) -> Result<(), CommError> {
    if send.len() == ranks { Ok(()) } else { Err(CommError::BufferCount { found: send.len(), ranks }) }
}

/// `min` that keeps a NaN.
fn nan_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.min(b) }
}

/// The first 8 bytes of `b` (which holds at least 8).
fn bytes8(b: &[u8]) -> [u8; 8] {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[..8]);
    a
}

/// A little-endian `f64` from 8 bytes.
fn f64_le(b: &[u8]) -> f64 {
    f64::from_le_bytes(bytes8(b))
}
