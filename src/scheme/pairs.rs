//! The pair loop: one evaluation per unordered pair, applied to both particles.

use crate::error::StepError;
use crate::parallel::Execution;
use crate::particles::{Neighbours, Pair};
use crate::real::Real;
use std::ops::AddAssign;

/// Per-chunk leftovers of a pair loop: contributions to particles of later
/// chunks, and the chunk's first error.
#[derive(Clone, Debug)]
pub(crate) struct Spill<C> {
    items: Vec<(u32, C)>,
    error: Option<StepError>,
}

impl<C> Default for Spill<C> {
    fn default() -> Self {
        Self { items: Vec::new(), error: None }
    }
}

/// Reusable buffers of the pair loop.
#[derive(Clone, Debug)]
pub(crate) struct PairLoop<C> {
    spills: Vec<Spill<C>>,
    /// With sums in key order: each chunk's pair contributions, in pair
    /// order (`None` for a skipped pair), and its first error.
    kept: Vec<Kept<C>>,
}

/// One chunk's kept pair contributions (`None` for a skipped pair) and its first error.
type Kept<C> = (Vec<Option<(C, C)>>, Option<StepError>);

impl<C> Default for PairLoop<C> {
    fn default() -> Self {
        Self { spills: Vec::new(), kept: Vec::new() }
    }
}

impl<C: Copy + AddAssign + Send + Sync> PairLoop<C> {
    /// Accumulates into `out` (one entry per fluid particle, zeroed first):
    /// `init(i)` for every fluid particle, then for every pair $(i, j)$ the two
    /// contributions `pair(&Pair { i, j, .. }) = (to_i, to_j)`; `to_j` is dropped when $j$ is
    /// a ghost (the one-sided interaction of boundary particles).
    ///
    /// The neighbours' chunks of particles run independently (on several threads
    /// with [`Execution::Parallel`]); a chunk adds what falls outside it after
    /// all chunks are done, in chunk order. The result does not depend on the
    /// number of threads. The first error in pair order is returned.
    pub fn run<T: Real, I, P>(
        &mut self,
        exec: Execution,
        nbrs: &Neighbours<T>,
        out: &mut [C],
        init: I,
        pair: P,
    ) -> Result<(), StepError>
    where
        I: Fn(usize) -> C + Sync,
        P: Fn(&Pair<T>) -> Result<(C, C), StepError> + Sync,
    {
        self.run_some(exec, nbrs, out, init, |pr| pair(pr).map(Some))
    }

    /// [`run`](Self::run) for the pairs that `pair` does not skip: a pair
    /// whose result is `Ok(None)` contributes nothing (the active-set loops of
    /// individual time steps).
    pub fn run_some<T: Real, I, P>(
        &mut self,
        exec: Execution,
        nbrs: &Neighbours<T>,
        out: &mut [C],
        init: I,
        pair: P,
    ) -> Result<(), StepError>
    where
        I: Fn(usize) -> C + Sync,
        P: Fn(&Pair<T>) -> Result<Option<(C, C)>, StepError> + Sync,
    {
        if nbrs.keyed().is_some() {
            return self.run_keyed(exec, nbrs, out, init, pair);
        }
        let n_fluid = out.len();
        let len = nbrs.chunk_len();
        self.spills.resize_with(nbrs.chunks.len(), Spill::default);
        let body = |c: usize, local: &mut [C], spill: &mut Spill<C>| {
            let chunk = &nbrs.chunks[c];
            spill.items.clear();
            spill.error = None;
            for (k, slot) in local.iter_mut().enumerate() {
                *slot = init(chunk.start + k);
            }
            for i in chunk.start..chunk.end {
                for pr in chunk.pairs_of(i) {
                    let j = pr.j;
                    match pair(&pr) {
                        Ok(Some((ci, cj))) => {
                            local[i - chunk.start] += ci;
                            if j >= chunk.start && j < chunk.end {
                                local[j - chunk.start] += cj;
                            } else if j < n_fluid {
                                spill.items.push((j as u32, cj));
                            }
                        }
                        Ok(None) => {}
                        Err(e) => {
                            spill.error = Some(e);
                            return;
                        }
                    }
                }
            }
        };
        match exec {
            #[cfg(feature = "rayon")]
            Execution::Parallel => {
                use rayon::prelude::*;
                out.par_chunks_mut(len)
                    .zip(self.spills.par_iter_mut())
                    .enumerate()
                    .for_each(|(c, (local, spill))| body(c, local, spill));
            }
            _ => {
                for (c, (local, spill)) in out.chunks_mut(len).zip(self.spills.iter_mut()).enumerate() {
                    body(c, local, spill);
                }
            }
        }
        for spill in &mut self.spills {
            if let Some(e) = spill.error.take() {
                return Err(e);
            }
        }
        for spill in &self.spills {
            for &(j, c) in &spill.items {
                out[j as usize] += c;
            }
        }
        Ok(())
    }

    /// [`run_some`](Self::run_some) with sums in key order (see
    /// `particles::keyed`): every pair is evaluated with its particle of
    /// smaller key first, and kept; then each particle adds its terms in
    /// increasing key of the partner. Twice the memory traffic of the
    /// storage-order loop, and a result that depends only on each
    /// particle's neighbourhood.
    fn run_keyed<T: Real, I, P>(
        &mut self,
        exec: Execution,
        nbrs: &Neighbours<T>,
        out: &mut [C],
        init: I,
        pair: P,
    ) -> Result<(), StepError>
    where
        I: Fn(usize) -> C + Sync,
        P: Fn(&Pair<T>) -> Result<Option<(C, C)>, StepError> + Sync,
    {
        let Some(order) = nbrs.keyed() else {
            return Ok(());
        };
        let keys = &order.keys;
        self.kept.resize_with(nbrs.chunks.len(), || (Vec::new(), None));
        let evaluate = |c: usize, (kept, error): &mut Kept<C>| {
            let chunk = &nbrs.chunks[c];
            kept.clear();
            *error = None;
            for i in chunk.start..chunk.end {
                for pr in chunk.pairs_of(i) {
                    let result = if keys[pr.j] < keys[pr.i] {
                        pair(&Pair { i: pr.j, j: pr.i, ..pr }).map(|r| r.map(|(cj, ci)| (ci, cj)))
                    } else {
                        pair(&pr)
                    };
                    match result {
                        Ok(r) => kept.push(r),
                        Err(e) => {
                            *error = Some(e);
                            return;
                        }
                    }
                }
            }
        };
        for_each_indexed_mut(exec, &mut self.kept, evaluate);
        for (_, error) in &mut self.kept {
            if let Some(e) = error.take() {
                return Err(e);
            }
        }
        let kept = &self.kept;
        crate::parallel::for_each_chunk_mut(exec, out, crate::parallel::CHUNK, |start, local| {
            for (k, slot) in local.iter_mut().enumerate() {
                let i = start + k;
                let mut sum = init(i);
                let entries = &order.entries[order.offsets[i] as usize..order.offsets[i + 1] as usize];
                for inc in entries {
                    if let Some((ci, cj)) = kept[inc.chunk as usize].0[(inc.slot >> 1) as usize] {
                        sum += if inc.slot & 1 == 0 { ci } else { cj };
                    }
                }
                *slot = sum;
            }
        });
        Ok(())
    }
}

/// Runs `f(k, item)` on every item, serially or in parallel.
fn for_each_indexed_mut<I: Send, F: Fn(usize, &mut I) + Sync + Send>(exec: Execution, items: &mut [I], f: F) {
    match exec {
        #[cfg(feature = "rayon")]
        Execution::Parallel => {
            use rayon::prelude::*;
            items.par_iter_mut().enumerate().for_each(|(k, it)| f(k, it))
        }
        _ => items.iter_mut().enumerate().for_each(|(k, it)| f(k, it)),
    }
}
