//! Several ranks as threads of one process: distributed runs without MPI.

use std::sync::mpsc::{Receiver, Sender, channel};

use super::{CommError, Communicator};

/// Runs a group of ranks as threads of this process, for tests of the
/// distributed logic without MPI.
///
/// [`ThreadGroup::run`] starts one thread per rank and hands each its own
/// [`ThreadComm`]; every ordered pair of ranks has its own channel, so the
/// messages from one rank to another arrive in the order they were sent and
/// the collectives match as long as every rank calls them in the same order.
///
/// ```
/// use contact_sph::comm::{Communicator, ThreadGroup};
///
/// // Every rank sends its rank number to every rank, and sums them.
/// let sums = ThreadGroup::run(3, |comm| {
///     let me = comm.rank() as u8;
///     let got = comm.exchange(vec![vec![me]; comm.size()]).unwrap();
///     assert_eq!(got, vec![vec![0], vec![1], vec![2]]);
///     comm.all_sum_u64(u64::from(me)).unwrap()
/// });
/// assert_eq!(sums, vec![3, 3, 3]);
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct ThreadGroup;

impl ThreadGroup {
    /// Runs `f` on `ranks` scoped threads, each with its own [`ThreadComm`]
    /// (rank `r` of `ranks`), and returns what each returned, indexed by
    /// rank. `ranks == 0` runs nothing and returns an empty `Vec`.
    ///
    /// A rank whose `f` returns (or panics) drops its communicator: from
    /// then on the collectives of the other ranks that need it return
    /// [`CommError::Disconnected`] instead of waiting for it forever.
    ///
    /// # Panics
    ///
    /// If the `f` of one or more ranks panics, `run` waits for every rank to
    /// end and then re-raises the panic of the lowest such rank (with its
    /// own payload, through [`std::panic::resume_unwind`]); the results of
    /// the other ranks are dropped. It also panics if the system cannot
    /// start a thread.
    pub fn run<R: Send, F: Fn(&mut ThreadComm) -> R + Sync>(ranks: usize, f: F) -> Vec<R> {
        let comms = ThreadComm::group(ranks);
        let f = &f;
        let outcomes: Vec<std::thread::Result<R>> = std::thread::scope(|scope| {
            let handles: Vec<_> = comms
                .into_iter()
                .map(|mut comm| {
                    std::thread::Builder::new()
                        .name(format!("rank {}", comm.rank))
                        .spawn_scoped(scope, move || f(&mut comm))
                        .expect("ThreadGroup::run: cannot start a rank thread")
                })
                .collect();
            handles.into_iter().map(|h| h.join()).collect()
        });
        let mut results = Vec::with_capacity(ranks);
        for outcome in outcomes {
            match outcome {
                Ok(r) => results.push(r),
                Err(payload) => std::panic::resume_unwind(payload),
            }
        }
        results
    }
}

/// Which collective a message belongs to (checked on receipt, so that ranks
/// that call the collectives in different orders get an error, not each
/// other's data).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Exchange,
    AllGather,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Exchange => "exchange",
            Kind::AllGather => "all_gather",
        }
    }
}

/// One message between two ranks.
#[derive(Debug)]
struct Message {
    /// The number of the collective on the sending rank (0 for its first).
    seq: u64,
    kind: Kind,
    bytes: Vec<u8>,
}

/// One rank of a [`ThreadGroup`]: the [`Communicator`] that
/// [`ThreadGroup::run`] hands to each rank's thread.
///
/// It holds a channel to and from every other rank. Dropping it (the rank's
/// closure returned or panicked) closes them: the other ranks' collectives
/// then return [`CommError::Disconnected`] naming this rank.
///
/// A collective sends to every other rank before it receives from any
/// (sends never block), so no order of arrival can deadlock it. When some
/// rank is gone, the collective still delivers to and receives from every
/// rank that is not, then returns [`CommError::Disconnected`] with the
/// lowest gone rank: the ranks that remain stay matched with each other.
/// A message that belongs to another collective than the one called (the
/// ranks did not call them in the same order) gives [`CommError::Backend`].
#[derive(Debug)]
pub struct ThreadComm {
    rank: usize,
    size: usize,
    /// `to[r]`: the channel to rank `r`; `None` for this rank and for ranks
    /// found gone.
    to: Vec<Option<Sender<Message>>>,
    /// `from[r]`: the channel from rank `r`; `None` as for `to`.
    from: Vec<Option<Receiver<Message>>>,
    /// The number of collectives this rank has called.
    seq: u64,
}

impl ThreadComm {
    /// The communicators of a group of `ranks` ranks, indexed by rank.
    fn group(ranks: usize) -> Vec<ThreadComm> {
        let mut to: Vec<Vec<Option<Sender<Message>>>> =
            (0..ranks).map(|_| (0..ranks).map(|_| None).collect()).collect();
        let mut from: Vec<Vec<Option<Receiver<Message>>>> =
            (0..ranks).map(|_| (0..ranks).map(|_| None).collect()).collect();
        for s in 0..ranks {
            for d in 0..ranks {
                if s != d {
                    let (tx, rx) = channel();
                    to[s][d] = Some(tx);
                    from[d][s] = Some(rx);
                }
            }
        }
        to.into_iter()
            .zip(from)
            .enumerate()
            .map(|(rank, (to, from))| ThreadComm { rank, size: ranks, to, from, seq: 0 })
            .collect()
    }

    /// One collective: `outgoing(r)` is sent to every other rank `r`, then a
    /// message is received from every other rank; returns the received
    /// bytes indexed by source (the entry of this rank left empty).
    fn collective(
        &mut self,
        kind: Kind,
        mut outgoing: impl FnMut(usize) -> Vec<u8>,
    ) -> Result<Vec<Vec<u8>>, CommError> {
        let seq = self.seq;
        self.seq += 1;
        // The lowest rank found gone, and the first mismatch found.
        let mut gone: Option<usize> = None;
        let mut mismatch: Option<String> = None;
        for (r, to) in self.to.iter_mut().enumerate() {
            if r == self.rank {
                continue;
            }
            let bytes = outgoing(r);
            let sent = match to {
                Some(tx) => tx.send(Message { seq, kind, bytes }).is_ok(),
                None => false,
            };
            if !sent {
                *to = None;
                gone = Some(gone.map_or(r, |g| g.min(r)));
            }
        }
        let mut received: Vec<Vec<u8>> = vec![Vec::new(); self.size];
        for (r, from) in self.from.iter_mut().enumerate() {
            if r == self.rank {
                continue;
            }
            match from.as_ref().map(|rx| rx.recv()) {
                Some(Ok(m)) => {
                    if (m.seq, m.kind) != (seq, kind) && mismatch.is_none() {
                        mismatch = Some(format!(
                            "collective {seq} of rank {}: called {} here, but rank {r} sent for {} (its collective {})",
                            self.rank,
                            kind.name(),
                            m.kind.name(),
                            m.seq
                        ));
                    }
                    received[r] = m.bytes;
                }
                Some(Err(_)) | None => {
                    *from = None;
                    gone = Some(gone.map_or(r, |g| g.min(r)));
                }
            }
        }
        if let Some(rank) = gone {
            return Err(CommError::Disconnected { rank });
        }
        if let Some(m) = mismatch {
            return Err(CommError::Backend(m));
        }
        Ok(received)
    }
}

impl Communicator for ThreadComm {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    /// [`CommError::BufferCount`] (before anything is sent, so that no
    /// other rank receives from this call) unless `send` holds one buffer
    /// per rank.
    fn exchange(&mut self, mut send: Vec<Vec<u8>>) -> Result<Vec<Vec<u8>>, CommError> {
        super::one_buffer_per_rank(&send, self.size)?;
        let own = std::mem::take(&mut send[self.rank]);
        let mut received = self.collective(Kind::Exchange, |r| std::mem::take(&mut send[r]))?;
        received[self.rank] = own;
        Ok(received)
    }

    fn all_gather(&mut self, bytes: Vec<u8>) -> Result<Vec<Vec<u8>>, CommError> {
        let mut received = self.collective(Kind::AllGather, |_| bytes.clone())?;
        received[self.rank] = bytes;
        Ok(received)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The message from `src` to `dst` in round `round`: its length differs
    /// with the pair (empty for some) and its bytes name both.
    fn message(src: usize, dst: usize, round: usize) -> Vec<u8> {
        let len = (src * 3 + dst * 5 + round) % 7;
        (0..len).map(|i| (src * 100 + dst * 10 + i + round) as u8).collect()
    }

    #[test]
    fn no_ranks_runs_nothing() {
        let out: Vec<()> = ThreadGroup::run(0, |_| panic!("no rank should run"));
        assert!(out.is_empty());
    }

    #[test]
    fn ranks_and_sizes() {
        for n in 1..=4 {
            let out = ThreadGroup::run(n, |c| (c.rank(), c.size()));
            assert_eq!(out, (0..n).map(|r| (r, n)).collect::<Vec<_>>());
        }
    }

    #[test]
    fn exchange_delivers_from_the_right_source() {
        for n in 1..=4 {
            let out = ThreadGroup::run(n, |c| {
                let me = c.rank();
                let send = (0..c.size()).map(|d| message(me, d, 0)).collect();
                c.exchange(send).unwrap()
            });
            for (me, got) in out.iter().enumerate() {
                let want: Vec<_> = (0..n).map(|s| message(s, me, 0)).collect();
                assert_eq!(got, &want, "rank {me} of {n}");
            }
        }
    }

    #[test]
    fn exchange_of_empty_buffers() {
        for n in 1..=4 {
            let out = ThreadGroup::run(n, |c| c.exchange(vec![Vec::new(); c.size()]).unwrap());
            assert!(out.iter().all(|got| got.len() == n && got.iter().all(Vec::is_empty)));
        }
    }

    #[test]
    fn exchange_needs_one_buffer_per_rank() {
        let out = ThreadGroup::run(3, |c| {
            let wrong = c.exchange(vec![vec![1]; 2]);
            // The failed call sent nothing: the next one is still matched.
            let right = c.exchange(vec![vec![c.rank() as u8]; 3]);
            (wrong, right)
        });
        for (wrong, right) in out {
            assert_eq!(wrong, Err(CommError::BufferCount { found: 2, ranks: 3 }));
            assert_eq!(right, Ok(vec![vec![0], vec![1], vec![2]]));
        }
    }

    #[test]
    fn all_gather_collects_every_rank() {
        for n in 1..=4 {
            let out = ThreadGroup::run(n, |c| c.all_gather(vec![c.rank() as u8; c.rank()]).unwrap());
            let want: Vec<Vec<u8>> = (0..n).map(|r| vec![r as u8; r]).collect();
            assert!(out.iter().all(|got| got == &want), "{n} ranks: {out:?}");
        }
    }

    #[test]
    fn reductions() {
        for n in 1..=4 {
            let out = ThreadGroup::run(n, |c| {
                let r = c.rank() as f64;
                let min = c.all_min(10.0 - r).unwrap();
                let max = c.all_max(10.0 - r).unwrap();
                let sum = c.all_sum(&[r, 1.0, -2.0 * r]).unwrap();
                let empty = c.all_sum(&[]).unwrap();
                let count = c.all_sum_u64(c.rank() as u64 + 1).unwrap();
                // A NaN on the last rank gives NaN everywhere.
                let last = c.rank() + 1 == c.size();
                let nan_min = c.all_min(if last { f64::NAN } else { r }).unwrap();
                let nan_max = c.all_max(if last { f64::NAN } else { r }).unwrap();
                let none = c.first_failed(false).unwrap();
                let two = c.first_failed(c.rank() >= 2).unwrap();
                (min, max, sum, empty, count, nan_min, nan_max, none, two)
            });
            let m = n as f64;
            for (min, max, sum, empty, count, nan_min, nan_max, none, two) in out {
                assert_eq!(min, 11.0 - m);
                assert_eq!(max, 10.0);
                assert_eq!(sum, vec![m * (m - 1.0) / 2.0, m, -m * (m - 1.0)]);
                assert!(empty.is_empty());
                assert_eq!(count, (n * (n + 1) / 2) as u64);
                assert!(nan_min.is_nan() && nan_max.is_nan());
                assert_eq!(none, None);
                assert_eq!(two, if n > 2 { Some(2) } else { None });
            }
        }
    }

    #[test]
    fn first_failed_is_the_lowest() {
        let out = ThreadGroup::run(4, |c| c.first_failed(c.rank() == 1 || c.rank() == 3).unwrap());
        assert_eq!(out, vec![Some(1); 4]);
        let out = ThreadGroup::run(4, |c| c.first_failed(c.rank() == 2).unwrap());
        assert_eq!(out, vec![Some(2); 4]);
    }

    #[test]
    fn repeated_collectives_stay_matched() {
        for n in 1..=4 {
            let out = ThreadGroup::run(n, |c| {
                let me = c.rank();
                for round in 0..100 {
                    let send = (0..c.size()).map(|d| message(me, d, round)).collect();
                    let got = c.exchange(send).unwrap();
                    let want: Vec<_> = (0..c.size()).map(|s| message(s, me, round)).collect();
                    assert_eq!(got, want, "round {round}");
                    let all = c.all_gather(message(me, me, round)).unwrap();
                    assert_eq!(all, (0..c.size()).map(|s| message(s, s, round)).collect::<Vec<_>>());
                    let sum = c.all_sum_u64((me + round) as u64).unwrap();
                    assert_eq!(sum, (c.size() * (c.size() - 1) / 2 + c.size() * round) as u64);
                    assert_eq!(c.all_max(round as f64 + me as f64).unwrap(), (round + c.size() - 1) as f64);
                }
                c.seq
            });
            assert!(out.iter().all(|&seq| seq == out[0]));
        }
    }

    #[test]
    fn a_rank_that_returns_early_disconnects() {
        for n in 2..=4 {
            let out = ThreadGroup::run(n, |c| {
                if c.rank() == 1 {
                    return Vec::new();
                }
                // Every collective after rank 1 left fails, and none hangs.
                let mut errors = Vec::new();
                for _ in 0..3 {
                    errors.push(c.exchange(vec![vec![1, 2]; c.size()]).unwrap_err());
                    errors.push(c.all_gather(vec![3]).unwrap_err());
                    errors.push(c.all_min(1.0).unwrap_err());
                }
                errors
            });
            for (rank, errors) in out.iter().enumerate() {
                if rank != 1 {
                    assert_eq!(errors.len(), 9);
                    assert!(errors.iter().all(|e| *e == CommError::Disconnected { rank: 1 }), "{errors:?}");
                }
            }
        }
    }

    #[test]
    fn the_others_stay_matched_after_a_rank_left() {
        // Rank 0 leaves; ranks 1 and 2 still exchange with each other (and
        // are told that rank 0 is gone).
        let out = ThreadGroup::run(3, |c| {
            if c.rank() == 0 {
                return None;
            }
            let e = c.exchange(vec![vec![c.rank() as u8]; 3]);
            assert_eq!(e, Err(CommError::Disconnected { rank: 0 }));
            Some(c.all_gather(vec![c.rank() as u8]))
        });
        assert_eq!(out[1], Some(Err(CommError::Disconnected { rank: 0 })));
        assert_eq!(out[2], Some(Err(CommError::Disconnected { rank: 0 })));
    }

    #[test]
    fn a_rank_that_finishes_after_its_last_send_is_received() {
        // Rank 1 takes part in one all_gather and leaves: its message still
        // arrives, the next collective reports it gone.
        let out = ThreadGroup::run(2, |c| {
            let first = c.all_gather(vec![c.rank() as u8]);
            if c.rank() == 1 {
                return (first, None);
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
            (first, Some(c.all_gather(vec![9])))
        });
        assert_eq!(out[0].0, Ok(vec![vec![0], vec![1]]));
        assert_eq!(out[0].1, Some(Err(CommError::Disconnected { rank: 1 })));
        assert_eq!(out[1].0, Ok(vec![vec![0], vec![1]]));
    }

    #[test]
    fn a_panicking_rank_is_reraised_and_does_not_hang_the_others() {
        let result = std::panic::catch_unwind(|| {
            ThreadGroup::run(3, |c| {
                if c.rank() == 2 {
                    panic!("rank 2 fails");
                }
                let e = c.all_gather(vec![1]).unwrap_err();
                assert_eq!(e, CommError::Disconnected { rank: 2 });
            })
        });
        let payload = result.unwrap_err();
        assert_eq!(payload.downcast_ref::<&str>(), Some(&"rank 2 fails"));
    }

    #[test]
    fn a_lent_communicator_is_one() {
        fn total<C: Communicator>(mut c: C) -> u64 {
            c.all_sum_u64(c.rank() as u64).unwrap()
        }
        assert_eq!(ThreadGroup::run(3, |c| total(c)), vec![3; 3]);
    }

    #[test]
    fn collectives_out_of_order_are_an_error() {
        let out =
            ThreadGroup::run(2, |c| if c.rank() == 0 { c.all_gather(vec![1]) } else { c.exchange(vec![vec![2]; 2]) });
        assert!(matches!(&out[0], Err(CommError::Backend(m)) if m.contains("exchange")), "{out:?}");
        assert!(matches!(&out[1], Err(CommError::Backend(m)) if m.contains("all_gather")), "{out:?}");
    }
}
