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
}

impl<C> Default for PairLoop<C> {
    fn default() -> Self {
        Self { spills: Vec::new() }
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
}
