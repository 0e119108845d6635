//! Serial or multi-threaded execution of the chunked loops.
//!
//! Every loop over particles or pairs is split into chunks of a fixed number
//! of particles ([`CHUNK`]), whatever the number of threads. Each chunk
//! accumulates in a fixed order, and what a chunk contributes to particles of
//! other chunks is added afterwards in chunk order. So the results are
//! bitwise the same with one thread or many: threads only change which chunk
//! runs where.

/// Fluid particles per chunk. A constant, so that the order of floating-point
/// additions never depends on the number of threads.
pub const CHUNK: usize = 1024;

/// Fluid particles per chunk of the pair loops in `d` dimensions: [`CHUNK`]
/// in 1D and 2D, `PAIR_CHUNK_3D` in 3D.
///
/// A pair whose second particle lies in a later chunk keeps its
/// contribution in the chunk's spill buffer until every chunk is done (so
/// that the sums do not depend on the threads). In 3D a chunk of [`CHUNK`]
/// particles is a cube about ten spacings wide, and a large share of its
/// pairs cross its faces: larger chunks have less face per particle.
/// Measured on the 3D planar Sod at 116,380 particles (cubic spline,
/// $\eta = 1.5$, limited gradient, six steps): peak memory 9.1 KB a
/// particle with [`CHUNK`], 5.4 KB with 8 [`CHUNK`], and 5 to 13 % less
/// time (`docs/performance.md`, section 10).
pub const fn pair_chunk(d: usize) -> usize {
    if d >= 3 { PAIR_CHUNK_3D } else { CHUNK }
}

const PAIR_CHUNK_3D: usize = 8 * CHUNK;

/// How the chunked loops run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Execution {
    /// One thread.
    #[default]
    Serial,
    /// All threads of rayon's global pool (with the `rayon` feature; without
    /// it, the same as [`Execution::Serial`]).
    Parallel,
}

/// Runs `f` on every item, serially or in parallel.
pub(crate) fn for_each_mut<I: Send, F: Fn(&mut I) + Sync + Send>(exec: Execution, items: &mut [I], f: F) {
    match exec {
        #[cfg(feature = "rayon")]
        Execution::Parallel => {
            use rayon::prelude::*;
            items.par_iter_mut().for_each(f)
        }
        _ => items.iter_mut().for_each(f),
    }
}

/// Runs `f(k, chunk, item)` on the `k`-th chunk of `chunk_len` elements of
/// `data` together with `items[k]`, serially or in parallel.
pub(crate) fn for_each_zip_mut<A: Send, B: Send, F: Fn(usize, &mut [A], &mut B) + Sync + Send>(
    exec: Execution,
    data: &mut [A],
    chunk_len: usize,
    items: &mut [B],
    f: F,
) {
    match exec {
        #[cfg(feature = "rayon")]
        Execution::Parallel => {
            use rayon::prelude::*;
            data.par_chunks_mut(chunk_len).zip(items.par_iter_mut()).enumerate().for_each(|(k, (c, b))| f(k, c, b))
        }
        _ => data.chunks_mut(chunk_len).zip(items.iter_mut()).enumerate().for_each(|(k, (c, b))| f(k, c, b)),
    }
}

/// Runs `f(start, chunk)` on every chunk of `chunk_len` elements of `data`
/// (`start` the index of the chunk's first element), serially or in parallel.
pub(crate) fn for_each_chunk_mut<A: Send, F: Fn(usize, &mut [A]) + Sync + Send>(
    exec: Execution,
    data: &mut [A],
    chunk_len: usize,
    f: F,
) {
    match exec {
        #[cfg(feature = "rayon")]
        Execution::Parallel => {
            use rayon::prelude::*;
            data.par_chunks_mut(chunk_len).enumerate().for_each(|(k, c)| f(k * chunk_len, c))
        }
        _ => data.chunks_mut(chunk_len).enumerate().for_each(|(k, c)| f(k * chunk_len, c)),
    }
}

/// [`for_each_chunk_mut`] over two slices of the same length at once.
pub(crate) fn for_each_chunk_pair_mut<A: Send, B: Send, F: Fn(usize, &mut [A], &mut [B]) + Sync + Send>(
    exec: Execution,
    a: &mut [A],
    b: &mut [B],
    chunk_len: usize,
    f: F,
) {
    debug_assert_eq!(a.len(), b.len());
    match exec {
        #[cfg(feature = "rayon")]
        Execution::Parallel => {
            use rayon::prelude::*;
            a.par_chunks_mut(chunk_len)
                .zip(b.par_chunks_mut(chunk_len))
                .enumerate()
                .for_each(|(k, (ca, cb))| f(k * chunk_len, ca, cb))
        }
        _ => a
            .chunks_mut(chunk_len)
            .zip(b.chunks_mut(chunk_len))
            .enumerate()
            .for_each(|(k, (ca, cb))| f(k * chunk_len, ca, cb)),
    }
}

/// [`for_each_chunk_mut`] over three slices of the same length at once.
pub(crate) fn for_each_chunk_triple_mut<A: Send, B: Send, C: Send, F>(
    exec: Execution,
    (a, b, c): (&mut [A], &mut [B], &mut [C]),
    chunk_len: usize,
    f: F,
) where
    F: Fn(usize, &mut [A], &mut [B], &mut [C]) + Sync + Send,
{
    debug_assert!(a.len() == b.len() && b.len() == c.len());
    match exec {
        #[cfg(feature = "rayon")]
        Execution::Parallel => {
            use rayon::prelude::*;
            a.par_chunks_mut(chunk_len)
                .zip(b.par_chunks_mut(chunk_len))
                .zip(c.par_chunks_mut(chunk_len))
                .enumerate()
                .for_each(|(k, ((ca, cb), cc))| f(k * chunk_len, ca, cb, cc))
        }
        _ => a
            .chunks_mut(chunk_len)
            .zip(b.chunks_mut(chunk_len))
            .zip(c.chunks_mut(chunk_len))
            .enumerate()
            .for_each(|(k, ((ca, cb), cc))| f(k * chunk_len, ca, cb, cc)),
    }
}
