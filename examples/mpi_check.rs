//! The collectives of `comm::MpiCommunicator` on a real MPI world: the
//! checks of the `comm::threads` unit tests, on every rank.
//!
//! ```text
//! cargo build --release --features mpi --example mpi_check
//! mpirun -np 4 target/release/examples/mpi_check --ranks 4
//! ```
//!
//! Flags:
//! - `--ranks N` (required): the world size expected. Any other size is an
//!   error (an Open MPI binary started by another MPI's launcher runs N
//!   copies with a world of one rank each);
//! - `--big`: also exchanges and gathers messages of more than 1 GiB (the
//!   pieces of `exchange` and the rounds of `all_gather`); needs about
//!   4 GiB of memory per rank, so run it with `-np 2`.
//!
//! Rank 0 prints `mpi_check: N ranks ok` when every check passed on every
//! rank. Each failed check is printed on standard error by its rank; then
//! every rank exits with code 1 (2 for a usage error, 3 for a world of the
//! wrong size), so `mpirun` fails too.

use std::fmt::Display;
use std::process::ExitCode;

use contact_sph::comm::{CommError, Communicator, MpiCommunicator};

/// The message from `src` to `dst` in round `round`: its length differs
/// with the pair (empty for some) and its bytes name both.
fn message(src: usize, dst: usize, round: usize) -> Vec<u8> {
    let len = (src * 3 + dst * 5 + round) % 7;
    (0..len).map(|i| (src * 100 + dst * 10 + i + round) as u8).collect()
}

/// The failed checks of this rank.
struct Checks {
    rank: usize,
    failed: usize,
}

impl Checks {
    fn check(&mut self, ok: bool, what: impl Display) {
        if !ok {
            eprintln!("mpi_check: rank {}: FAILED: {what}", self.rank);
            self.failed += 1;
        }
    }

    /// The value of `r`, or `None` (a failed check) if it is an error.
    fn ok<T>(&mut self, r: Result<T, CommError>, what: &str) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(e) => {
                self.check(false, format_args!("{what}: {e}"));
                None
            }
        }
    }
}

fn check_all(c: &mut MpiCommunicator, k: &mut Checks, big: bool) {
    let (me, n) = (c.rank(), c.size());
    k.check(me < n, format_args!("rank {me} of {n}"));

    // exchange: buffers of different lengths (some empty) from the right source.
    let send = (0..n).map(|d| message(me, d, 0)).collect();
    if let Some(got) = k.ok(c.exchange(send), "exchange") {
        let want: Vec<_> = (0..n).map(|s| message(s, me, 0)).collect();
        k.check(got == want, format_args!("exchange: got {got:?}, want {want:?}"));
    }
    if let Some(got) = k.ok(c.exchange(vec![Vec::new(); n]), "exchange of empty buffers") {
        k.check(got.len() == n && got.iter().all(Vec::is_empty), format_args!("exchange of empty buffers: {got:?}"));
    }
    // A wrong buffer count fails before sending: the next exchange still matches.
    let wrong = c.exchange(vec![vec![1]; n + 1]);
    k.check(wrong == Err(CommError::BufferCount { found: n + 1, ranks: n }), format_args!("wrong count: {wrong:?}"));
    if let Some(got) = k.ok(c.exchange(vec![vec![me as u8]; n]), "exchange after a wrong count") {
        let want: Vec<Vec<u8>> = (0..n).map(|s| vec![s as u8]).collect();
        k.check(got == want, format_args!("exchange after a wrong count: {got:?}"));
    }
    // A message beyond the eager limit of shared memory and TCP (rendezvous).
    let long = |s: usize, d: usize| -> Vec<u8> { (0..(3 << 20) + s + d).map(|i| (i * 7 + s * 3 + d) as u8).collect() };
    if let Some(got) = k.ok(c.exchange((0..n).map(|d| long(me, d)).collect()), "exchange of 3 MiB") {
        k.check((0..n).all(|s| got[s] == long(s, me)), "exchange of 3 MiB: wrong bytes");
    }

    // all_gather, of rank-dependent lengths (rank 0's empty).
    if let Some(all) = k.ok(c.all_gather(vec![me as u8; me]), "all_gather") {
        let want: Vec<Vec<u8>> = (0..n).map(|r| vec![r as u8; r]).collect();
        k.check(all == want, format_args!("all_gather: got {all:?}, want {want:?}"));
    }
    if let Some(all) = k.ok(c.all_gather(Vec::new()), "all_gather of nothing") {
        k.check(all.len() == n && all.iter().all(Vec::is_empty), format_args!("all_gather of nothing: {all:?}"));
    }

    // The reductions.
    let (r, m) = (me as f64, n as f64);
    let min = k.ok(c.all_min(10.0 - r), "all_min");
    k.check(min == Some(11.0 - m), format_args!("all_min: {min:?}"));
    let max = k.ok(c.all_max(10.0 - r), "all_max");
    k.check(max == Some(10.0), format_args!("all_max: {max:?}"));
    let inf = k.ok(c.all_min(if me == 0 { f64::NEG_INFINITY } else { r }), "all_min of -inf");
    k.check(inf == Some(f64::NEG_INFINITY), format_args!("all_min of -inf: {inf:?}"));
    let sum = k.ok(c.all_sum(&[r, 1.0, -2.0 * r]), "all_sum");
    k.check(sum == Some(vec![m * (m - 1.0) / 2.0, m, -m * (m - 1.0)]), format_args!("all_sum: {sum:?}"));
    let empty = k.ok(c.all_sum(&[]), "all_sum of nothing");
    k.check(empty == Some(Vec::new()), format_args!("all_sum of nothing: {empty:?}"));
    let count = k.ok(c.all_sum_u64(me as u64 + 1), "all_sum_u64");
    k.check(count == Some((n * (n + 1) / 2) as u64), format_args!("all_sum_u64: {count:?}"));
    for nan_rank in [0, n - 1] {
        let x = if me == nan_rank { f64::NAN } else { r };
        let lo = k.ok(c.all_min(x), "all_min with a NaN");
        k.check(lo.is_some_and(f64::is_nan), format_args!("all_min with a NaN on rank {nan_rank}: {lo:?}"));
        let hi = k.ok(c.all_max(x), "all_max with a NaN");
        k.check(hi.is_some_and(f64::is_nan), format_args!("all_max with a NaN on rank {nan_rank}: {hi:?}"));
    }
    let none = k.ok(c.first_failed(false), "first_failed");
    k.check(none == Some(None), format_args!("first_failed(false): {none:?}"));
    let two = k.ok(c.first_failed(me >= 2), "first_failed");
    k.check(two == Some((n > 2).then_some(2)), format_args!("first_failed(rank >= 2): {two:?}"));
    let lowest = k.ok(c.first_failed(me % 2 == 1), "first_failed");
    k.check(lowest == Some((n > 1).then_some(1)), format_args!("first_failed(odd ranks): {lowest:?}"));

    // Repeated collectives stay matched.
    for round in 0..100 {
        let send = (0..n).map(|d| message(me, d, round)).collect();
        if let Some(got) = k.ok(c.exchange(send), "exchange in a loop") {
            let want: Vec<_> = (0..n).map(|s| message(s, me, round)).collect();
            k.check(got == want, format_args!("round {round}: exchange got {got:?}, want {want:?}"));
        }
        if let Some(all) = k.ok(c.all_gather(message(me, me, round)), "all_gather in a loop") {
            let want: Vec<_> = (0..n).map(|s| message(s, s, round)).collect();
            k.check(all == want, format_args!("round {round}: all_gather got {all:?}, want {want:?}"));
        }
        let sum = k.ok(c.all_sum_u64((me + round) as u64), "all_sum_u64 in a loop");
        k.check(sum == Some((n * (n - 1) / 2 + n * round) as u64), format_args!("round {round}: sum {sum:?}"));
        let max = k.ok(c.all_max((round + me) as f64), "all_max in a loop");
        k.check(max == Some((round + n - 1) as f64), format_args!("round {round}: max {max:?}"));
    }

    if big {
        // Rank 0 sends 1 GiB + 5 bytes to rank 1 (two pieces); rank 1 gathers
        // 1.25 GiB (more than one all_gather round on 2 ranks).
        let huge = |len: usize| -> Vec<u8> { (0..len).map(|i| (i % 251) as u8).collect() };
        let len = (1 << 30) + 5;
        let mut send = vec![Vec::new(); n];
        if me == 0 && n > 1 {
            send[1] = huge(len);
        }
        if let Some(got) = k.ok(c.exchange(send), "exchange of 1 GiB") {
            let ok = if me == 1 { got[0] == huge(len) } else { got.iter().all(Vec::is_empty) };
            k.check(ok, "exchange of 1 GiB: wrong bytes");
        }
        let glen = 5 << 28;
        if let Some(all) =
            k.ok(c.all_gather(if me == 1 { huge(glen) } else { vec![me as u8] }), "all_gather of 1.25 GiB")
        {
            let ok = (0..n).all(|r| if r == 1 { all[r] == huge(glen) } else { all[r] == vec![r as u8] });
            k.check(ok, "all_gather of 1.25 GiB: wrong bytes");
        }
    }
}

/// The value of `--ranks`, and whether `--big` was given.
fn parse_args() -> Result<(usize, bool), String> {
    let mut ranks = None;
    let mut big = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--ranks" => {
                let v = args.next().ok_or("--ranks needs a value")?;
                ranks = Some(v.parse::<usize>().map_err(|e| format!("--ranks {v}: {e}"))?);
            }
            "--big" => big = true,
            other => return Err(format!("unknown argument '{other}'")),
        }
    }
    match ranks {
        Some(0) => Err("--ranks must be at least 1".to_string()),
        Some(r) => Ok((r, big)),
        None => Err("--ranks N is required (the world size expected)".to_string()),
    }
}

fn main() -> ExitCode {
    let (ranks, big) = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("mpi_check: {e}\nusage: mpirun -np N mpi_check --ranks N [--big]");
            return ExitCode::from(2);
        }
    };
    let mut comm = match MpiCommunicator::init_expecting(ranks) {
        Ok(c) => c,
        Err(e @ CommError::WorldSize { .. }) => {
            eprintln!("mpi_check: {e} (is this binary started by the launcher of the MPI it was built with?)");
            return ExitCode::from(3);
        }
        Err(e) => {
            eprintln!("mpi_check: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut checks = Checks { rank: comm.rank(), failed: 0 };
    check_all(&mut comm, &mut checks, big);
    // Every rank learns whether any rank failed, and all exit alike.
    let verdict = comm.first_failed(checks.failed > 0);
    let code = match verdict {
        Ok(None) => {
            if comm.rank() == 0 {
                println!("mpi_check: {} ranks ok", comm.size());
            }
            ExitCode::SUCCESS
        }
        Ok(Some(r)) => {
            if comm.rank() == 0 {
                eprintln!("mpi_check: checks failed (rank {r} is the lowest that failed)");
            }
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("mpi_check: rank {}: {e}", comm.rank());
            ExitCode::FAILURE
        }
    };
    // Finalises MPI before the process exits.
    drop(comm);
    code
}
