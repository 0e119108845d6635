//! Neighbour search: every pair of particles closer than the kernel support.

use super::ParticleSystem;
use super::tree::{LEAF, Tree, key_frame, morton_key, point_gap2};
use crate::dim::separation;
use crate::error::Coincident;
use crate::kernel::Kernel;
use crate::parallel::{Execution, for_each_mut, pair_chunk};
use crate::real::{Real, lit};
use nalgebra::SVector;

/// The interacting pairs of a particle system, with their kernel values.
///
/// A pair $(i, j)$ interacts when $r\_{ij} \< k\\, h\_{ij}$, with $k$ the kernel's
/// support in units of $h$ and $h\_{ij} = (h\_i + h\_j)/2$. Each unordered pair is
/// stored once, as $(i, j)$ with $i$ a fluid particle (pairs of two ghosts are
/// never needed): in 1D $i$ is the one further left, unless that one is a
/// ghost; in 2D and 3D $i \< j$. The pairs are grouped by $i$ in chunks of
/// [`pair_chunk`](crate::parallel::pair_chunk) fluid particles; the scheme applies each
/// pair to both particles.
///
/// The search evaluates the kernel for each pair it finds, $W(r\_{ij}, h\_{ij})$
/// and $\partial W/\partial r$, while the pair's geometry is at hand: the
/// density sum and the scheme's pair loop then read them instead of each
/// evaluating the kernel again.
///
/// - In 1D the particles are kept sorted by position (an insertion sort,
///   linear for the nearly sorted order of one step after the last) and each
///   particle scans its sorted neighbourhood.
/// - In 2D and 3D a bounding-volume hierarchy over leaves of 32 particles
///   (fluid particles in index order, which the integrator keeps in Morton
///   order; ghosts sorted by Morton key), each node bounding its particles'
///   largest $h$, so that the candidates follow the local $h$ even where $h$
///   varies tenfold.
///
/// Both are linear in the number of particles, and give exactly the pairs of
/// [`brute_force_pairs`](crate::particles::reference::brute_force_pairs) (a property test checks it).
#[derive(Clone, Debug)]
pub struct Neighbours<T: Real = f64> {
    pub(crate) chunks: Vec<PairChunk<T>>,
    /// Fluid particles per chunk (the last may hold fewer).
    chunk_len: usize,
    /// 1D: every particle's index, sorted by position.
    order: Vec<u32>,
    /// 1D: the place of each particle in `order`.
    rank: Vec<u32>,
    /// 1D: positions in `order`, so that the scans read memory in sequence.
    sorted_x: Vec<T>,
    /// 1D: position of the nearest ghost before each place in `order`.
    ghost_behind: Vec<T>,
    /// 2D/3D: the tree over the fluid's leaves (runs of consecutive indices).
    fluid_tree: Tree<T>,
    /// 2D/3D: the tree over the ghosts' leaves (runs of `ghost_order`).
    ghost_tree: Tree<T>,
    /// 2D/3D: ghost indices in Morton order of position, with their keys.
    ghost_keys: Vec<(u64, u32)>,
    ghost_order: Vec<u32>,
    /// Sums in key order, if asked for (see `keyed`).
    pub(crate) keyed: Option<super::keyed::KeyedOrder>,
}

impl<T: Real> Default for Neighbours<T> {
    fn default() -> Self {
        Self {
            chunks: Vec::new(),
            chunk_len: pair_chunk(1),
            order: Vec::new(),
            rank: Vec::new(),
            sorted_x: Vec::new(),
            ghost_behind: Vec::new(),
            fluid_tree: Tree::default(),
            ghost_tree: Tree::default(),
            ghost_keys: Vec::new(),
            ghost_order: Vec::new(),
            keyed: None,
        }
    }
}

/// One interacting pair as the pair loops see it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Pair<T: Real = f64> {
    /// First particle (a fluid particle), $i \< j$.
    pub i: usize,
    /// Second particle (fluid or ghost).
    pub j: usize,
    /// $W(r\_{ij}, h\_{ij})$.
    pub w: T,
    /// $\partial W / \partial r\\,(r\_{ij}, h\_{ij})$.
    pub dw: T,
}

impl<T: Real> Pair<T> {
    /// The pair $(i, j)$ with its kernel values.
    pub fn new(i: usize, j: usize, w: T, dw: T) -> Self {
        Self { i, j, w, dw }
    }
}

/// The pairs whose first particle lies in one chunk of fluid particles.
#[derive(Clone, Debug)]
pub(crate) struct PairChunk<T: Real> {
    /// First fluid particle of the chunk.
    pub start: usize,
    /// One past the last.
    pub end: usize,
    /// `partners[offsets[i - start]..offsets[i - start + 1]]` are the $j$ of particle $i$.
    pub offsets: Vec<u32>,
    /// Partner indices.
    pub partners: Vec<u32>,
    /// $W$ of each pair, aligned with `partners`.
    pub w: Vec<T>,
    /// $\partial W/\partial r$ of each pair, aligned with `partners`.
    pub dw: Vec<T>,
    /// A coincident pair found while building, if any.
    coincident: Option<(usize, usize)>,
    /// Exact distance tests made while building (candidates).
    tests: u64,
    /// 2D/3D scratch: the candidate leaves of one leaf, and the walk's stack.
    leaves: Vec<u32>,
    stack: Vec<(u32, u32)>,
}

impl<T: Real> Default for PairChunk<T> {
    fn default() -> Self {
        Self {
            start: 0,
            end: 0,
            offsets: Vec::new(),
            partners: Vec::new(),
            w: Vec::new(),
            dw: Vec::new(),
            coincident: None,
            tests: 0,
            leaves: Vec::new(),
            stack: Vec::new(),
        }
    }
}

impl<T: Real> PairChunk<T> {
    /// The pairs of particle `i` (which must lie in the chunk), in order.
    #[inline(always)]
    pub fn pairs_of(&self, i: usize) -> impl Iterator<Item = Pair<T>> + '_ {
        let k = i - self.start;
        let range = self.offsets[k] as usize..self.offsets[k + 1] as usize;
        range.map(move |q| Pair { i, j: self.partners[q] as usize, w: self.w[q], dw: self.dw[q] })
    }
}

/// Shared read-only inputs of the search.
struct Geometry<'a, const D: usize, T: Real> {
    x: &'a [SVector<T, D>],
    h: &'a [T],
    support: T,
    h_max: T,
}

impl<const D: usize, T: Real> Geometry<'_, D, T> {
    /// Whether $(i, j)$ interact, and whether they coincide.
    #[inline(always)]
    fn test(&self, i: usize, j: usize) -> (bool, bool) {
        let r2 = (self.x[j] - self.x[i]).norm_squared();
        let reach = self.support * lit::<T>(0.5) * (self.h[i] + self.h[j]);
        (r2 < reach * reach, r2 == T::zero())
    }
}

impl<T: Real> Neighbours<T> {
    /// An empty neighbour structure; [`Neighbours::update`] fills it.
    pub fn new() -> Self {
        Self::default()
    }

    /// Fluid particles per chunk of pairs, as of the last update.
    pub(crate) fn chunk_len(&self) -> usize {
        self.chunk_len
    }

    /// Number of interacting pairs.
    pub fn pair_count(&self) -> usize {
        self.chunks.iter().map(|c| c.partners.len()).sum()
    }

    /// Every interacting pair, in the order the scheme visits them.
    pub fn pairs(&self) -> impl Iterator<Item = Pair<T>> + '_ {
        self.chunks.iter().flat_map(|c| (c.start..c.end).flat_map(move |i| c.pairs_of(i)))
    }

    /// 1D only: all particles (fluid and ghosts) sorted by position, as of the last update.
    pub(crate) fn sorted_order(&self) -> &[u32] {
        &self.order
    }

    /// 1D only: each particle's place in [`Neighbours::sorted_order`].
    pub(crate) fn ranks(&self) -> &[u32] {
        &self.rank
    }

    /// Finds the pairs of `sys` within the support of `kernel`, and their kernel values.
    ///
    /// Fails if two particles coincide (the axis between them is undefined).
    pub fn update<const D: usize, K: Kernel<D, T>>(
        &mut self,
        sys: &ParticleSystem<D, T>,
        kernel: &K,
        exec: Execution,
    ) -> Result<(), Coincident> {
        let support = kernel.support();
        let n_all = sys.x.len();
        let n_fluid = sys.len();
        let h_max = sys.h.iter().fold(T::zero(), |a, &h| if h > a { h } else { a });
        let geo = Geometry { x: &sys.x, h: &sys.h, support, h_max };
        let len = pair_chunk(D);
        self.chunk_len = len;
        let n_chunks = n_fluid.div_ceil(len);
        self.chunks.resize_with(n_chunks, PairChunk::default);
        for (c, chunk) in self.chunks.iter_mut().enumerate() {
            chunk.start = c * len;
            chunk.end = ((c + 1) * len).min(n_fluid);
        }
        if D == 1 {
            self.sort_1d(&geo, n_all);
            self.ghost_behind.clear();
            let mut last = -T::max_value().unwrap_or(lit(f64::MAX));
            for (&j, &x) in self.order.iter().zip(&self.sorted_x) {
                self.ghost_behind.push(last);
                if j as usize >= n_fluid {
                    last = x;
                }
            }
            let line = SortedLine {
                order: &self.order,
                rank: &self.rank,
                x: &self.sorted_x,
                ghost_behind: &self.ghost_behind,
                n_fluid,
            };
            for_each_mut(exec, &mut self.chunks, |chunk| {
                chunk.fill(&geo, kernel, |i, out| scan_sorted(&geo, &line, i, out))
            });
        } else {
            self.build_trees(exec, &geo, n_fluid, n_all);
            let trees = Trees { fluid: &self.fluid_tree, ghosts: &self.ghost_tree, ghost_order: &self.ghost_order };
            for_each_mut(exec, &mut self.chunks, |chunk| chunk.fill_from_trees(&geo, kernel, &trees));
        }
        match self.chunks.iter().find_map(|c| c.coincident) {
            Some((i, j)) => Err(Coincident { i, j }),
            None => Ok(()),
        }
    }

    /// Keeps `order` sorted by x: insertion sort (linear when nearly sorted),
    /// with a full sort if the order was far off.
    fn sort_1d<const D: usize>(&mut self, geo: &Geometry<'_, D, T>, n_all: usize) {
        let key = |i: u32| geo.x[i as usize][0];
        if self.order.len() != n_all {
            self.order.clear();
            self.order.extend(0..n_all as u32);
            self.order.sort_unstable_by(|&a, &b| key(a).partial_cmp(&key(b)).unwrap_or(std::cmp::Ordering::Equal));
        } else {
            let mut moves = 0usize;
            let budget = 8 * n_all + 64;
            let o = &mut self.order;
            for s in 1..o.len() {
                let cur = o[s];
                let kc = key(cur);
                let mut t = s;
                while t > 0 && key(o[t - 1]) > kc {
                    o[t] = o[t - 1];
                    t -= 1;
                    moves += 1;
                }
                o[t] = cur;
                if moves > budget {
                    o.sort_unstable_by(|&a, &b| key(a).partial_cmp(&key(b)).unwrap_or(std::cmp::Ordering::Equal));
                    break;
                }
            }
        }
        self.rank.resize(n_all, 0);
        self.sorted_x.clear();
        for (s, &i) in self.order.iter().enumerate() {
            self.rank[i as usize] = s as u32;
            self.sorted_x.push(key(i));
        }
    }

    /// The two trees of the 2D/3D search: the fluid's over runs of
    /// consecutive indices, the ghosts' over runs of their Morton order.
    fn build_trees<const D: usize>(&mut self, exec: Execution, geo: &Geometry<'_, D, T>, n_fluid: usize, n_all: usize) {
        let leaf_of = |indices: &dyn Fn(usize) -> usize, from: usize, to: usize| {
            let first = indices(from);
            let (mut lo, mut hi, mut h) = (geo.x[first], geo.x[first], geo.h[first]);
            for s in from + 1..to {
                let i = indices(s);
                lo = lo.inf(&geo.x[i]);
                hi = hi.sup(&geo.x[i]);
                h = h.max(geo.h[i]);
            }
            (lo, hi, h)
        };
        let fluid = |s: usize| s;
        self.fluid_tree
            .build::<D>(exec, n_fluid.div_ceil(LEAF), |k| leaf_of(&fluid, k * LEAF, ((k + 1) * LEAF).min(n_fluid)));
        let (lo, inv) = key_frame::<D, T>(geo.x[n_fluid..n_all].iter().copied());
        self.ghost_keys.clear();
        self.ghost_keys.extend((n_fluid..n_all).map(|j| (morton_key(&geo.x[j], &lo, &inv), j as u32)));
        self.ghost_keys.sort_unstable();
        self.ghost_order.clear();
        self.ghost_order.extend(self.ghost_keys.iter().map(|&(_, j)| j));
        let n_ghosts = n_all - n_fluid;
        let order = &self.ghost_order;
        let ghost = |s: usize| order[s] as usize;
        self.ghost_tree
            .build::<D>(exec, n_ghosts.div_ceil(LEAF), |k| leaf_of(&ghost, k * LEAF, ((k + 1) * LEAF).min(n_ghosts)));
    }

    /// Exact distance tests the last update made (the search's candidates),
    /// against [`pair_count`](Neighbours::pair_count) pairs found: a
    /// measure of how well the search bounds its work.
    pub fn candidate_tests(&self) -> u64 {
        self.chunks.iter().map(|c| c.tests).sum()
    }
}

/// The 2D/3D search's trees and the ghosts' order.
struct Trees<'a, T: Real> {
    fluid: &'a Tree<T>,
    ghosts: &'a Tree<T>,
    ghost_order: &'a [u32],
}

/// Tags a ghost leaf in a candidate list.
const GHOST_LEAF: u32 = 1 << 31;

impl<T: Real> PairChunk<T> {
    /// Rebuilds the chunk's lists with `scan(i, out)`, which pushes the
    /// partners $j > i$ of particle $i$ and reports a coincident partner, and
    /// evaluates the kernel for each pair found.
    fn fill<const D: usize, K: Kernel<D, T>>(
        &mut self,
        geo: &Geometry<'_, D, T>,
        kernel: &K,
        scan: impl Fn(usize, &mut Vec<u32>) -> Option<usize>,
    ) {
        self.offsets.clear();
        self.partners.clear();
        self.w.clear();
        self.dw.clear();
        self.coincident = None;
        self.offsets.push(0);
        let half = lit::<T>(0.5);
        for i in self.start..self.end {
            let first = self.partners.len();
            if let Some(j) = scan(i, &mut self.partners) {
                self.coincident.get_or_insert((i, j));
            }
            for &j in &self.partners[first..] {
                let j = j as usize;
                let (r, _) = separation(&(geo.x[j] - geo.x[i]));
                let (w, dw) = kernel.w_and_dw_dr(r, half * (geo.h[i] + geo.h[j]));
                self.w.push(w);
                self.dw.push(dw);
            }
            self.offsets.push(self.partners.len() as u32);
        }
    }
}

impl<T: Real> PairChunk<T> {
    /// Rebuilds the chunk's lists from the trees: leaf by leaf, the leaves
    /// near it, then particle by particle the particles of those leaves.
    fn fill_from_trees<const D: usize, K: Kernel<D, T>>(
        &mut self,
        geo: &Geometry<'_, D, T>,
        kernel: &K,
        trees: &Trees<'_, T>,
    ) {
        self.offsets.clear();
        self.partners.clear();
        self.w.clear();
        self.dw.clear();
        self.coincident = None;
        self.tests = 0;
        self.offsets.push(0);
        let half = lit::<T>(0.5);
        let reach_of = |h: T| geo.support * half * h;
        let n_fluid = geo.x.len() - trees.ghost_order.len();
        let mut leaf = self.start / LEAF;
        while leaf * LEAF < self.end {
            let (lo, hi, h_leaf) = trees.fluid.leaf::<D>(leaf);
            self.leaves.clear();
            trees.fluid.leaves_near(&lo, &hi, h_leaf, geo.support, leaf, 0, &mut self.stack, &mut self.leaves);
            trees.ghosts.leaves_near(&lo, &hi, h_leaf, geo.support, 0, GHOST_LEAF, &mut self.stack, &mut self.leaves);
            for i in leaf * LEAF..((leaf + 1) * LEAF).min(self.end) {
                let xi = geo.x[i];
                for &tagged in &self.leaves {
                    let ghost = tagged & GHOST_LEAF != 0;
                    let b = (tagged & !GHOST_LEAF) as usize;
                    let (blo, bhi, bh) = if ghost { trees.ghosts.leaf::<D>(b) } else { trees.fluid.leaf::<D>(b) };
                    let reach = reach_of(geo.h[i] + bh);
                    if point_gap2(&xi, &blo, &bhi) >= reach * reach {
                        continue;
                    }
                    let (from, to) = if ghost {
                        (b * LEAF, ((b + 1) * LEAF).min(trees.ghost_order.len()))
                    } else {
                        ((b * LEAF).max(i + 1), ((b + 1) * LEAF).min(n_fluid))
                    };
                    for s in from..to {
                        let j = if ghost { trees.ghost_order[s] as usize } else { s };
                        self.tests += 1;
                        let r2 = (geo.x[j] - xi).norm_squared();
                        let reach = reach_of(geo.h[i] + geo.h[j]);
                        if r2 < reach * reach {
                            self.partners.push(j as u32);
                            let (w, dw) = kernel.w_and_dw_dr(r2.sqrt(), half * (geo.h[i] + geo.h[j]));
                            self.w.push(w);
                            self.dw.push(dw);
                        }
                        if r2 == T::zero() {
                            self.coincident.get_or_insert((i, j));
                        }
                    }
                }
                self.offsets.push(self.partners.len() as u32);
            }
            leaf += 1;
        }
    }
}

/// 1D: the particles in order of position.
struct SortedLine<'a, T> {
    order: &'a [u32],
    rank: &'a [u32],
    x: &'a [T],
    /// Position of the nearest ghost before each place in order (minus
    /// infinity if none).
    ghost_behind: &'a [T],
    n_fluid: usize,
}

fn scan_sorted<const D: usize, T: Real>(
    geo: &Geometry<'_, D, T>,
    line: &SortedLine<'_, T>,
    i: usize,
    out: &mut Vec<u32>,
) -> Option<usize> {
    let s = line.rank[i] as usize;
    let xi = line.x[s];
    let reach = geo.support * lit::<T>(0.5) * (geo.h[i] + geo.h_max);
    let n_fluid = line.n_fluid;
    let mut coincident = None;
    let mut visit = |j: usize| {
        let (inside, same) = geo.test(i, j);
        if inside {
            out.push(j as u32);
        }
        if same {
            coincident = Some(j);
        }
    };
    // Every partner further along the line belongs to i; a fluid partner behind
    // it finds i in its own forward scan, so behind it only ghosts are taken,
    // and only when a ghost is within reach at all.
    for (&x, &j) in line.x[s + 1..].iter().zip(&line.order[s + 1..]) {
        if x - xi >= reach {
            break;
        }
        visit(j as usize);
    }
    if xi - line.ghost_behind[s] < reach {
        for (&x, &j) in line.x[..s].iter().rev().zip(line.order[..s].iter().rev()) {
            if xi - x >= reach {
                break;
            }
            if j as usize >= n_fluid {
                visit(j as usize);
            }
        }
    }
    coincident
}
