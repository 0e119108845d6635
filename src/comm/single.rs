//! One rank: the communicator of a serial run.

use super::{CommError, Communicator};

/// The communicator of a run with one rank (rank 0 of 1).
///
/// Every collective returns at once: [`exchange`](Communicator::exchange)
/// hands back its one buffer, [`all_gather`](Communicator::all_gather) its
/// one message. A serial run and a one-rank distributed run go through the
/// same engine code with it.
///
/// ```
/// use contact_sph::comm::{Communicator, SingleProcess};
///
/// let mut comm = SingleProcess;
/// assert_eq!((comm.rank(), comm.size()), (0, 1));
/// assert_eq!(comm.exchange(vec![vec![1, 2]]).unwrap(), vec![vec![1, 2]]);
/// assert_eq!(comm.all_sum(&[1.5, 2.0]).unwrap(), vec![1.5, 2.0]);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SingleProcess;

impl Communicator for SingleProcess {
    fn rank(&self) -> usize {
        0
    }

    fn size(&self) -> usize {
        1
    }

    /// Returns `send` itself; [`CommError::BufferCount`] unless it holds
    /// exactly one buffer.
    fn exchange(&mut self, send: Vec<Vec<u8>>) -> Result<Vec<Vec<u8>>, CommError> {
        super::one_buffer_per_rank(&send, 1)?;
        Ok(send)
    }

    fn all_gather(&mut self, bytes: Vec<u8>) -> Result<Vec<Vec<u8>>, CommError> {
        Ok(vec![bytes])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_rank() {
        let c = SingleProcess;
        assert_eq!(c.rank(), 0);
        assert_eq!(c.size(), 1);
    }

    #[test]
    fn exchange_returns_its_one_buffer() {
        let mut c = SingleProcess;
        assert_eq!(c.exchange(vec![vec![1, 2, 3]]).unwrap(), vec![vec![1, 2, 3]]);
        assert_eq!(c.exchange(vec![vec![]]).unwrap(), vec![Vec::<u8>::new()]);
    }

    #[test]
    fn exchange_needs_exactly_one_buffer() {
        let mut c = SingleProcess;
        assert_eq!(c.exchange(vec![]), Err(CommError::BufferCount { found: 0, ranks: 1 }));
        assert_eq!(c.exchange(vec![vec![1], vec![2]]), Err(CommError::BufferCount { found: 2, ranks: 1 }));
    }

    #[test]
    fn all_gather_and_reductions() {
        let mut c = SingleProcess;
        assert_eq!(c.all_gather(vec![7, 8]).unwrap(), vec![vec![7, 8]]);
        assert_eq!(c.all_gather(vec![]).unwrap(), vec![Vec::<u8>::new()]);
        assert_eq!(c.all_min(2.5).unwrap(), 2.5);
        assert_eq!(c.all_max(-2.5).unwrap(), -2.5);
        assert!(c.all_min(f64::NAN).unwrap().is_nan());
        assert!(c.all_max(f64::NAN).unwrap().is_nan());
        assert_eq!(c.all_min(f64::INFINITY).unwrap(), f64::INFINITY);
        assert_eq!(c.all_max(f64::NEG_INFINITY).unwrap(), f64::NEG_INFINITY);
        assert_eq!(c.all_sum(&[1.0, -2.0, 0.5]).unwrap(), vec![1.0, -2.0, 0.5]);
        assert_eq!(c.all_sum(&[]).unwrap(), Vec::<f64>::new());
        assert_eq!(c.all_sum_u64(u64::MAX).unwrap(), u64::MAX);
        assert_eq!(c.first_failed(false).unwrap(), None);
        assert_eq!(c.first_failed(true).unwrap(), Some(0));
    }
}
