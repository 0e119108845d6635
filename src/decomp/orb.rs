//! Orthogonal recursive bisection.

use super::{DecompError, Decomposition};
use crate::comm::Communicator;
use crate::error::CommError;
use crate::real::{Real, to_f64};
use nalgebra::SVector;
use std::collections::VecDeque;
use std::ops::Range;

/// Weights are quantised to this many parts of the largest weight before
/// they are summed (as integers, exactly).
const WEIGHT_SCALE: f64 = (1u64 << 40) as f64;

/// One cut of an [`Orb`]: a plane normal to a coordinate axis that splits
/// the region of a group of ranks between its lower and its upper half.
#[derive(Clone, Debug, PartialEq)]
pub struct Cut {
    /// The axis the plane is normal to (`0..D`).
    pub axis: usize,
    /// The plane's coordinate: a point with `x[axis] < value` (compared as
    /// `f64`) goes to the lower group, any other to the upper one.
    pub value: f64,
    /// The ranks of the lower group (`ranks.len() / 2` of them).
    pub lower: Range<usize>,
    /// The ranks of the upper group.
    pub upper: Range<usize>,
}

/// Where one side of a cut leads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Child {
    /// A group of one rank: the owner.
    Rank(usize),
    /// A group of several ranks, cut again by the cut of this index.
    Node(usize),
}

/// Orthogonal recursive bisection: a [`Decomposition`] into one
/// axis-aligned box per rank, with equal counts (or weights) of particles
/// (see the [module docs](super) for the algorithm and why).
///
/// The ranks `0..P` are split into a lower group of `P / 2` ranks and an
/// upper group of the rest, and the group's particles are cut by a plane
/// normal to the longest axis of their global bounding box, where the weight
/// below is the lower group's share of the group's weight; both groups
/// recurse until each holds one rank. The plane lies midway between two
/// coordinates present (or, for two adjacent floating-point numbers, at
/// the upper one), so no particle lies on it. The cuts depend only on the
/// global multiset of positions and weights: bitwise the same on every rank
/// and for any initial distribution of the particles.
///
/// `weights: None` counts particles, exactly as weights all 1 do (also when
/// other ranks pass weights). Weights are compared to 2^-40 of the largest.
///
/// A group may end up without particles only when the particles cannot be
/// separated: many coinciding positions, or weights so uneven that one
/// particle outweighs a whole group's share. Every point of space still has
/// exactly one owner.
///
/// ```
/// use contact_sph::comm::SingleProcess;
/// use contact_sph::decomp::{Decomposition, Orb};
/// use contact_sph::nalgebra::Vector2;
///
/// let positions: Vec<Vector2<f64>> = (0..100).map(|i| Vector2::new(i as f64, 0.5 * i as f64)).collect();
/// let mut orb = Orb::new();
/// orb.decompose(&mut SingleProcess, &positions, None).unwrap();
/// assert_eq!(orb.domains(), 1); // one rank: no cuts, rank 0 owns everything
/// assert!(orb.cuts().is_empty());
/// assert_eq!(orb.owner(&Vector2::new(1e9, -1e9)), 0);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Orb<const D: usize> {
    /// The cuts, breadth first from the root (the cut of all ranks).
    cuts: Vec<Cut>,
    /// For each cut, where its lower and upper sides lead.
    children: Vec<[Child; 2]>,
    /// The communicator size at the last decomposition.
    domains: usize,
}

impl<const D: usize> Orb<D> {
    /// An ORB that has not decomposed yet (rank 0 owns everything).
    pub fn new() -> Self {
        Self::default()
    }

    /// `"orb"`, for reports.
    pub fn name(&self) -> &'static str {
        "orb"
    }

    /// The number of domains: the communicator size at the last
    /// decomposition, 0 before.
    pub fn domains(&self) -> usize {
        self.domains
    }

    /// The cuts of the last decomposition, breadth first from the cut of
    /// all ranks (`P - 1` of them for `P` ranks).
    pub fn cuts(&self) -> &[Cut] {
        &self.cuts
    }

    /// The rank owning a point at `x`: the cut tree walked from the root,
    /// `O(log P)`. Every point has an owner (a NaN coordinate goes to the
    /// upper side of its cut); before the first decomposition it is rank 0.
    pub fn owner<T: Real>(&self, x: &SVector<T, D>) -> usize {
        let mut node = 0;
        loop {
            let (Some(cut), Some(children)) = (self.cuts.get(node), self.children.get(node)) else {
                return 0;
            };
            let lower = x.get(cut.axis).is_some_and(|&v| to_f64(v) < cut.value);
            match children[usize::from(!lower)] {
                Child::Rank(r) => return r,
                // Child nodes come after their parents, so the walk ends.
                Child::Node(k) if k > node => node = k,
                Child::Node(_) => return 0,
            }
        }
    }

    /// The box `rank` owns, as (lower corner, upper corner): a point `x`
    /// is owned by `rank` exactly when `lower[a] <= x[a] < upper[a]` on
    /// every axis `a` (unbounded sides are infinite). `None` for a rank
    /// outside `0..domains()` (before the first decomposition rank 0 owns
    /// all space).
    ///
    /// Halo selection is a box-distance test against these boxes.
    pub fn bounds(&self, rank: usize) -> Option<([f64; D], [f64; D])> {
        let mut lo = [f64::NEG_INFINITY; D];
        let mut hi = [f64::INFINITY; D];
        if self.cuts.is_empty() {
            return (rank == 0 && self.domains <= 1).then_some((lo, hi));
        }
        let mut node = 0;
        loop {
            let (cut, children) = (self.cuts.get(node)?, self.children.get(node)?);
            let side = if cut.lower.contains(&rank) {
                *hi.get_mut(cut.axis)? = cut.value;
                0
            } else if cut.upper.contains(&rank) {
                *lo.get_mut(cut.axis)? = cut.value;
                1
            } else {
                return None;
            };
            match children[side] {
                Child::Rank(r) => return (r == rank).then_some((lo, hi)),
                Child::Node(k) if k > node => node = k,
                Child::Node(_) => return None,
            }
        }
    }
}

impl<const D: usize, T: Real> Decomposition<D, T> for Orb<D> {
    fn name(&self) -> &'static str {
        Orb::name(self)
    }

    fn bounds(&self, rank: usize) -> Option<([f64; D], [f64; D])> {
        Orb::bounds(self, rank)
    }

    fn decompose<C: Communicator>(
        &mut self,
        comm: &mut C,
        positions: &[SVector<T, D>],
        weights: Option<&[f64]>,
    ) -> Result<(), DecompError> {
        crate::dim::assert_supported::<D>();
        let ranks = comm.size();
        if ranks == 0 {
            return Err(DecompError::NoRanks);
        }

        // Check the input, and agree (in the same reduction) on failures,
        // the total count and the largest weight.
        let local_error = check(positions, weights);
        let local_max_weight = match weights {
            Some(w) if local_error.is_none() => w.iter().copied().fold(0.0, f64::max),
            _ => 1.0,
        };
        let failed = if local_error.is_some() { comm.rank() as u64 } else { u64::MAX };
        let (sums, mins) = reduce(comm, &[positions.len() as u128], &[failed, !key(local_max_weight)])?;
        if mins[0] != u64::MAX {
            let rank = usize::try_from(mins[0]).unwrap_or(usize::MAX);
            return Err(local_error.unwrap_or(DecompError::RankFailed { rank }));
        }
        let particles = u64::try_from(sums[0]).unwrap_or(u64::MAX);
        if particles < ranks as u64 {
            return Err(DecompError::TooFewParticles { ranks, particles });
        }
        let max_weight = from_key(!mins[1]);

        // Coordinates as f64 (exact for f32 and f64) and integer weights.
        let xs: Vec<[f64; D]> = positions.iter().map(|x| std::array::from_fn(|a| to_f64(x[a]))).collect();
        let q: Vec<u128> = match weights {
            Some(w) => w.iter().map(|&w| quantise(w, max_weight)).collect(),
            None => vec![quantise(1.0, max_weight); xs.len()],
        };

        let tree = Tree::new(ranks);
        let nodes = tree.ranks.len();
        let mut cuts = Vec::with_capacity(nodes);
        let mut lo_box = vec![[f64::NEG_INFINITY; D]; nodes];
        let mut hi_box = vec![[f64::INFINITY; D]; nodes];
        // The node each local particle is in; `DONE` once at a leaf.
        let mut at = vec![if nodes > 0 { 0 } else { DONE }; xs.len()];

        let mut start = 0;
        while start < nodes {
            let depth = tree.depth[start];
            let end = (start..nodes).find(|&k| tree.depth[k] != depth).unwrap_or(nodes);
            let shares: Vec<(usize, usize)> =
                (start..end).map(|k| (tree.ranks[k].len() / 2, tree.ranks[k].len())).collect();
            let level = Level::<D>::new(comm, &xs, &q, &at, start..end, &shares)?;
            for (j, node) in (start..end).enumerate() {
                let range = &tree.ranks[node];
                let nl = range.len() / 2;
                let (lower, upper) = (range.start..range.start + nl, range.start + nl..range.end);
                let (axis, value) = match level.cut(j) {
                    Some(cut) => cut,
                    // No particles: any plane inside the region will do.
                    None => (0, 0.0f64.max(lo_box[node][0]).min(hi_box[node][0])),
                };
                for (side, child) in tree.children[node].iter().enumerate() {
                    if let Child::Node(k) = *child {
                        lo_box[k] = lo_box[node];
                        hi_box[k] = hi_box[node];
                        if side == 0 {
                            hi_box[k][axis] = value;
                        } else {
                            lo_box[k][axis] = value;
                        }
                    }
                }
                cuts.push(Cut { axis, value, lower, upper });
            }
            // Move the particles of this level to the next.
            for (x, node) in xs.iter().zip(at.iter_mut()) {
                if (start..end).contains(node) {
                    let cut = &cuts[*node];
                    let side = usize::from(!(x[cut.axis] < cut.value));
                    *node = match tree.children[*node][side] {
                        Child::Rank(_) => DONE,
                        Child::Node(k) => k,
                    };
                }
            }
            start = end;
        }

        self.cuts = cuts;
        self.children = tree.children;
        self.domains = ranks;
        Ok(())
    }

    fn owner(&self, x: &SVector<T, D>) -> usize {
        Orb::owner(self, x)
    }

    fn domains(&self) -> usize {
        self.domains
    }
}

/// The state of a particle that has reached a group of one rank.
const DONE: usize = usize::MAX;

/// The first invalid input of this rank, if any.
fn check<T: Real, const D: usize>(positions: &[SVector<T, D>], weights: Option<&[f64]>) -> Option<DecompError> {
    for (index, x) in positions.iter().enumerate() {
        if let Some((axis, &v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Some(DecompError::NonFinitePosition { index, axis, value: to_f64(v) });
        }
    }
    let w = weights?;
    if w.len() != positions.len() {
        return Some(DecompError::WeightCount { expected: positions.len(), found: w.len() });
    }
    let (index, &value) = w.iter().enumerate().find(|(_, w)| !(**w > 0.0 && w.is_finite()))?;
    Some(DecompError::InvalidWeight { index, value })
}

/// A weight as an integer multiple of `max / 2^40` (at least 1), the same
/// on every rank for the same weight.
fn quantise(w: f64, max: f64) -> u128 {
    // Both positive and finite, so no NaN; `as` saturates.
    ((w / max * WEIGHT_SCALE).round().clamp(1.0, WEIGHT_SCALE) as u128).max(1)
}

/// An order-preserving key of a finite `f64`: `a < b` exactly when
/// `key(a) < key(b)` (-0 and +0 share a key). Finite values never have the
/// keys 0 or `u64::MAX`.
fn key(x: f64) -> u64 {
    let b = (x + 0.0).to_bits();
    if b >> 63 == 1 { !b } else { b | 1 << 63 }
}

/// The `f64` of a key.
fn from_key(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

/// A plane strictly above `a` and at most `b` (`a < b`): their midpoint, or
/// `b` when no number lies between them.
fn between(a: f64, b: f64) -> f64 {
    let s = a + b;
    let m = if s.is_finite() { 0.5 * s } else { 0.5 * a + 0.5 * b };
    if m > a && m <= b { m } else { b }
}

/// Element-wise over all ranks, in one all-gather: the sums of `sums` and
/// the minima of `mins`. Integers, so exact and independent of the order of
/// the ranks (a maximum is the minimum of the complement).
fn reduce<C: Communicator>(comm: &mut C, sums: &[u128], mins: &[u64]) -> Result<(Vec<u128>, Vec<u64>), CommError> {
    let len = 16 * sums.len() + 8 * mins.len();
    let mut bytes = Vec::with_capacity(len);
    sums.iter().for_each(|s| bytes.extend_from_slice(&s.to_le_bytes()));
    mins.iter().for_each(|m| bytes.extend_from_slice(&m.to_le_bytes()));
    let all = comm.all_gather(bytes)?;
    let mut s = vec![0u128; sums.len()];
    let mut m = vec![u64::MAX; mins.len()];
    for (rank, b) in all.iter().enumerate() {
        if b.len() != len {
            return Err(CommError::Malformed { rank, bytes: b.len(), record: len.max(1) });
        }
        let (bs, bm) = b.split_at(16 * sums.len());
        for (acc, c) in s.iter_mut().zip(bs.chunks_exact(16)) {
            let mut a = [0u8; 16];
            a.copy_from_slice(c);
            *acc = acc.saturating_add(u128::from_le_bytes(a));
        }
        for (acc, c) in m.iter_mut().zip(bm.chunks_exact(8)) {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            *acc = (*acc).min(u64::from_le_bytes(a));
        }
    }
    Ok((s, m))
}

/// The shape of the cut tree for a number of ranks (the same for every
/// decomposition with that many): groups breadth first.
struct Tree {
    /// The ranks of each group of two or more.
    ranks: Vec<Range<usize>>,
    /// The depth of each group (the root's is 0); non-decreasing.
    depth: Vec<usize>,
    /// Where the lower and upper halves of each group lead.
    children: Vec<[Child; 2]>,
}

impl Tree {
    fn new(ranks: usize) -> Self {
        let mut tree = Tree { ranks: Vec::new(), depth: Vec::new(), children: Vec::new() };
        let mut queue = VecDeque::new();
        let mut pushed = 0;
        if ranks >= 2 {
            queue.push_back((0..ranks, 0));
            pushed = 1;
        }
        while let Some((range, depth)) = queue.pop_front() {
            let mid = range.start + range.len() / 2;
            let mut child = |r: Range<usize>| {
                if r.len() == 1 {
                    Child::Rank(r.start)
                } else {
                    queue.push_back((r, depth + 1));
                    pushed += 1;
                    Child::Node(pushed - 1)
                }
            };
            let children = [child(range.start..mid), child(mid..range.end)];
            tree.ranks.push(range);
            tree.depth.push(depth);
            tree.children.push(children);
        }
        tree
    }
}

/// The groups of one depth of the tree, cut together: their global sizes
/// and bounding boxes, and this rank's particles of each, sorted along the
/// group's cutting axis.
struct Level<const D: usize> {
    /// Per group: the global weight, count, cutting axis and the search
    /// bounds (keys) of the quantile.
    groups: Vec<Group>,
    /// Per group: the keys along its axis of this rank's particles, sorted,
    /// and the prefix sums of their weights (one longer).
    local: Vec<(Vec<u64>, Vec<u128>)>,
}

/// A group's global numbers and its quantile, once found.
struct Group {
    /// The ranks of the lower group and of the whole group.
    lower: u128,
    ranks: u128,
    weight: u128,
    count: u128,
    axis: usize,
    /// Key bounds of the bisection; equal once the quantile is found.
    lo: u64,
    hi: u64,
    /// Of the final quantile: weight and count strictly below and at or
    /// below, the next larger key present and the next smaller one.
    below: (u128, u128),
    at_or_below: (u128, u128),
    next: u64,
    prev: u64,
}

impl<const D: usize> Level<D> {
    /// Collective: the groups `nodes` (all of one depth; `shares` holds
    /// the ranks of each one's lower half and of the whole), with their
    /// quantiles found.
    fn new<C: Communicator>(
        comm: &mut C,
        xs: &[[f64; D]],
        q: &[u128],
        at: &[usize],
        nodes: Range<usize>,
        shares: &[(usize, usize)],
    ) -> Result<Self, CommError> {
        let m = nodes.len();
        // Weight, count and bounding box.
        let mut sums = vec![0u128; 2 * m];
        let mut mins = vec![u64::MAX; 2 * m * D];
        for ((x, &w), &node) in xs.iter().zip(q).zip(at) {
            if !nodes.contains(&node) {
                continue;
            }
            let j = node - nodes.start;
            sums[j] += w;
            sums[m + j] += 1;
            for (a, &v) in x.iter().enumerate() {
                let k = key(v);
                mins[j * D + a] = mins[j * D + a].min(k);
                mins[(m + j) * D + a] = mins[(m + j) * D + a].min(!k);
            }
        }
        let (sums, mins) = reduce(comm, &sums, &mins)?;
        let groups: Vec<Group> = (0..m)
            .map(|j| {
                let (weight, count) = (sums[j], sums[m + j]);
                let (kmin, kmax) = (|a: usize| mins[j * D + a], |a: usize| !mins[(m + j) * D + a]);
                let mut axis = 0;
                let mut longest = f64::NEG_INFINITY;
                for a in 0..D {
                    let extent = from_key(kmax(a)) - from_key(kmin(a));
                    if count > 0 && extent > longest {
                        (axis, longest) = (a, extent);
                    }
                }
                let (lo, hi) = if count > 0 { (kmin(axis), kmax(axis)) } else { (0, 0) };
                let (lower, ranks) = shares[j];
                Group {
                    lower: lower as u128,
                    ranks: ranks as u128,
                    weight,
                    count,
                    axis,
                    lo,
                    hi,
                    below: (0, 0),
                    at_or_below: (0, 0),
                    next: 0,
                    prev: 0,
                }
            })
            .collect();

        // This rank's particles of each group, sorted along its axis.
        let mut keyed: Vec<Vec<(u64, u128)>> = vec![Vec::new(); m];
        for ((x, &w), &node) in xs.iter().zip(q).zip(at) {
            if nodes.contains(&node) {
                let j = node - nodes.start;
                keyed[j].push((key(x[groups[j].axis]), w));
            }
        }
        let local = keyed
            .into_iter()
            .map(|mut v| {
                v.sort_unstable();
                let mut prefix = Vec::with_capacity(v.len() + 1);
                prefix.push(0u128);
                let mut acc = 0u128;
                for &(_, w) in &v {
                    acc += w;
                    prefix.push(acc);
                }
                (v.into_iter().map(|(k, _)| k).collect(), prefix)
            })
            .collect();
        let mut level = Level { groups, local };
        level.find_quantiles(comm)?;
        Ok(level)
    }

    /// This rank's weight and count of group `j` with keys at most `k`.
    fn at_or_below(&self, j: usize, k: u64) -> (u128, u128) {
        let (keys, prefix) = &self.local[j];
        let i = keys.partition_point(|&x| x <= k);
        (prefix[i], i as u128)
    }

    /// Collective: bisection over the keys for the smallest coordinate
    /// whose weight at or below reaches the lower group's share, then the
    /// weights around it and its neighbours present.
    fn find_quantiles<C: Communicator>(&mut self, comm: &mut C) -> Result<(), CommError> {
        let m = self.groups.len();
        while self.groups.iter().any(|g| g.lo < g.hi) {
            let mids: Vec<u64> = self.groups.iter().map(|g| g.lo + (g.hi - g.lo) / 2).collect();
            let local: Vec<u128> = (0..m)
                .map(|j| if self.groups[j].lo < self.groups[j].hi { self.at_or_below(j, mids[j]).0 } else { 0 })
                .collect();
            let (sums, _) = reduce(comm, &local, &[])?;
            for (g, (&mid, &w)) in self.groups.iter_mut().zip(mids.iter().zip(&sums)) {
                if g.lo < g.hi {
                    if g.reaches_share(w) {
                        g.hi = mid;
                    } else {
                        g.lo = mid + 1;
                    }
                }
            }
        }
        let mut sums = vec![0u128; 4 * m];
        let mut mins = vec![u64::MAX; 2 * m];
        for (j, g) in self.groups.iter().enumerate() {
            if g.count == 0 {
                continue;
            }
            let k = g.lo;
            let (keys, _) = &self.local[j];
            let (w_le, c_le) = self.at_or_below(j, k);
            let (w_lt, c_lt) = if k > 0 { self.at_or_below(j, k - 1) } else { (0, 0) };
            sums[4 * j..4 * j + 4].copy_from_slice(&[w_lt, c_lt, w_le, c_le]);
            // c_le, c_lt are indices into keys: the first key above k and the last below.
            let (i_le, i_lt) = (c_le as usize, c_lt as usize);
            mins[2 * j] = keys.get(i_le).copied().unwrap_or(u64::MAX);
            mins[2 * j + 1] = if i_lt > 0 { !keys[i_lt - 1] } else { u64::MAX };
        }
        let (sums, mins) = reduce(comm, &sums, &mins)?;
        for (j, g) in self.groups.iter_mut().enumerate() {
            g.below = (sums[4 * j], sums[4 * j + 1]);
            g.at_or_below = (sums[4 * j + 2], sums[4 * j + 3]);
            g.next = mins[2 * j];
            g.prev = !mins[2 * j + 1];
        }
        Ok(())
    }

    /// The cut (axis, coordinate) of group `j`; `None` for a group without
    /// particles.
    fn cut(&self, j: usize) -> Option<(usize, f64)> {
        let g = self.groups.get(j)?;
        if g.count == 0 {
            return None;
        }
        let (nl, n) = (g.lower, g.ranks);
        let upper = n - nl;
        let target = g.weight.saturating_mul(nl);
        // (infeasible, distance from the share), smaller is better.
        let score = |(w, c): (u128, u128)| {
            let feasible = c >= nl && g.count - c >= upper;
            (!feasible, w.saturating_mul(n).abs_diff(target))
        };
        let k = from_key(g.lo);
        // Cut just above the quantile (it goes lower) or just below it.
        let above = (g.next != u64::MAX).then(|| (score(g.at_or_below), between(k, from_key(g.next))));
        let below = (g.prev != 0).then(|| (score(g.below), between(from_key(g.prev), k)));
        let value = match (above, below) {
            (Some(a), Some(b)) => {
                if b.0 < a.0 {
                    b.1
                } else {
                    a.1
                }
            }
            (Some(a), None) => a.1,
            (None, Some(b)) => b.1,
            // All the group's particles coincide: they cannot be split.
            (None, None) => k,
        };
        Some((g.axis, value))
    }
}

impl Group {
    /// Whether a weight below a cut reaches the lower group's share
    /// (`weight * lower / ranks`), decided in integers.
    fn reaches_share(&self, w: u128) -> bool {
        w.saturating_mul(self.ranks) >= self.weight.saturating_mul(self.lower)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comm::{SingleProcess, ThreadGroup};
    use crate::decomp::{domain_counts, imbalance};

    /// SplitMix64: a small deterministic generator for the point sets.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }

        /// Uniform in [0, 1).
        fn uniform(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn lattice<const D: usize>(side: usize) -> Vec<SVector<f64, D>> {
        let n = side.pow(D as u32);
        (0..n)
            .map(|mut i| {
                SVector::from_fn(|_, _| {
                    let c = i % side;
                    i /= side;
                    (c as f64 + 0.5) / side as f64
                })
            })
            .collect()
    }

    fn random<const D: usize>(n: usize, seed: u64) -> Vec<SVector<f64, D>> {
        let mut rng = Rng(seed);
        (0..n).map(|_| SVector::from_fn(|_, _| 2.0 * rng.uniform() - 1.0)).collect()
    }

    /// Half the points in a tiny cluster, the rest spread over a large box.
    fn clustered<const D: usize>(n: usize, seed: u64) -> Vec<SVector<f64, D>> {
        let mut rng = Rng(seed);
        (0..n)
            .map(|i| {
                let scale = if i % 2 == 0 { 1e-6 } else { 100.0 };
                SVector::from_fn(|_, _| 3.0 + scale * rng.uniform())
            })
            .collect()
    }

    /// How the points are handed to the ranks before the decomposition.
    #[derive(Clone, Copy, Debug)]
    enum Split {
        AllOnFirst,
        AllOnLast,
        RoundRobin,
        Blocks,
        Reversed,
    }

    const SPLITS: [Split; 5] = [Split::AllOnFirst, Split::AllOnLast, Split::RoundRobin, Split::Blocks, Split::Reversed];

    /// The indices of the points rank `rank` of `ranks` holds.
    fn share(split: Split, n: usize, ranks: usize, rank: usize) -> Vec<usize> {
        let block = |i: usize| i * ranks / n.max(1);
        match split {
            Split::AllOnFirst => {
                if rank == 0 {
                    (0..n).collect()
                } else {
                    Vec::new()
                }
            }
            Split::AllOnLast => {
                if rank == ranks - 1 {
                    (0..n).collect()
                } else {
                    Vec::new()
                }
            }
            Split::RoundRobin => (0..n).filter(|i| i % ranks == rank).collect(),
            Split::Blocks => (0..n).filter(|&i| block(i) == rank).collect(),
            Split::Reversed => (0..n).rev().filter(|&i| block(n - 1 - i) == rank).collect(),
        }
    }

    /// Every rank's decomposition and the global counts per domain.
    fn run<const D: usize>(
        ranks: usize,
        points: &[SVector<f64, D>],
        weights: Option<&[f64]>,
        split: Split,
    ) -> Vec<(Orb<D>, Vec<u64>)> {
        ThreadGroup::run(ranks, |comm| {
            let idx = share(split, points.len(), ranks, comm.rank());
            let pos: Vec<_> = idx.iter().map(|&i| points[i]).collect();
            let w: Option<Vec<f64>> = weights.map(|w| idx.iter().map(|&i| w[i]).collect());
            let mut orb = Orb::new();
            orb.decompose(comm, &pos, w.as_deref()).unwrap();
            let counts = domain_counts(comm, &orb, &pos).unwrap();
            (orb, counts)
        })
    }

    /// The cuts, bit for bit.
    fn bits<const D: usize>(orb: &Orb<D>) -> Vec<(usize, u64, Range<usize>, Range<usize>)> {
        orb.cuts().iter().map(|c| (c.axis, c.value.to_bits(), c.lower.clone(), c.upper.clone())).collect()
    }

    /// Decomposes `points` on `ranks` ranks in every split and checks the
    /// invariants; counts within `tolerance` of the ideal. Returns the
    /// decomposition and its counts.
    fn check<const D: usize>(points: &[SVector<f64, D>], ranks: usize, tolerance: f64) -> (Orb<D>, Vec<u64>) {
        let n = points.len();
        let reference = run(ranks, points, None, Split::AllOnFirst).swap_remove(0);
        for split in SPLITS {
            for (rank, (orb, counts)) in run(ranks, points, None, split).iter().enumerate() {
                assert_eq!(bits(orb), bits(&reference.0), "{D}D, {ranks} ranks, {split:?}, rank {rank}");
                assert_eq!(counts, &reference.1);
            }
        }
        let (orb, counts) = reference;
        assert_eq!(orb.domains(), ranks);
        assert_eq!(orb.cuts().len(), ranks - 1);
        assert_eq!(counts.iter().sum::<u64>(), n as u64);
        let ideal = n as f64 / ranks as f64;
        for &c in &counts {
            assert!((c as f64 - ideal).abs() <= tolerance, "{D}D, {ranks} ranks: counts {counts:?}, ideal {ideal}");
        }
        for x in points {
            let owner = orb.owner(x);
            assert!(owner < ranks);
            // Exactly one box holds the point, the owner's.
            let holders: Vec<usize> = (0..ranks).filter(|&r| inside(&orb.bounds(r).unwrap(), x)).collect();
            assert_eq!(holders, vec![owner]);
            for cut in orb.cuts() {
                assert_ne!(x[cut.axis], cut.value, "a particle on a cut");
            }
        }
        (orb, counts)
    }

    fn inside<const D: usize>((lo, hi): &([f64; D], [f64; D]), x: &SVector<f64, D>) -> bool {
        (0..D).all(|a| lo[a] <= x[a] && x[a] < hi[a])
    }

    #[test]
    fn keys_preserve_order() {
        let values = [f64::MIN, -1e300, -1.0, -f64::MIN_POSITIVE, -5e-324, 0.0, 5e-324, 1.0, 1e300, f64::MAX];
        for w in values.windows(2) {
            assert!(key(w[0]) < key(w[1]));
        }
        for v in values {
            assert_eq!(from_key(key(v)), v);
            assert!(key(v) != 0 && key(v) != u64::MAX);
        }
        assert_eq!(key(-0.0), key(0.0));
        let a = 1.0f64;
        let b = f64::from_bits(a.to_bits() + 1);
        assert_eq!(between(a, b), b);
        assert_eq!(between(1.0, 2.0), 1.5);
        assert_eq!(between(-f64::MAX, f64::MAX), 0.0);
        assert_eq!(between(f64::MAX / 2.0, f64::MAX), 0.75 * f64::MAX);
    }

    #[test]
    fn tree_shape() {
        let t = Tree::new(5);
        assert_eq!(t.ranks, vec![0..5, 0..2, 2..5, 3..5]);
        assert_eq!(t.depth, vec![0, 1, 1, 2]);
        assert_eq!(t.children[0], [Child::Node(1), Child::Node(2)]);
        assert_eq!(t.children[1], [Child::Rank(0), Child::Rank(1)]);
        assert_eq!(t.children[2], [Child::Rank(2), Child::Node(3)]);
        assert_eq!(t.children[3], [Child::Rank(3), Child::Rank(4)]);
        assert_eq!(Tree::new(1).ranks.len(), 0);
        assert_eq!(Tree::new(7).ranks.len(), 6);
    }

    #[test]
    fn single_process_owns_everything() {
        let points = random::<3>(200, 1);
        let mut orb = Orb::new();
        assert_eq!(Decomposition::<3>::domains(&orb), 0);
        assert_eq!(orb.owner(&points[0]), 0);
        orb.decompose(&mut SingleProcess, &points, None).unwrap();
        assert_eq!(orb.domains(), 1);
        assert_eq!(Decomposition::<3>::name(&orb), "orb");
        assert!(orb.cuts().is_empty());
        assert!(points.iter().all(|x| orb.owner(x) == 0));
        assert_eq!(orb.owner(&SVector::<f64, 3>::new(1e30, -1e30, f64::NAN)), 0);
        assert_eq!(orb.bounds(0), Some(([f64::NEG_INFINITY; 3], [f64::INFINITY; 3])));
        assert_eq!(orb.bounds(1), None);
        assert_eq!(domain_counts(&mut SingleProcess, &orb, &points).unwrap(), vec![200]);
        // One rank in a thread group too.
        let r = run(1, &points, None, Split::RoundRobin);
        assert!(r[0].0.cuts().is_empty());
        assert_eq!(r[0].1, vec![200]);
    }

    #[test]
    fn lattices() {
        for ranks in [2, 3, 4] {
            check(&lattice::<1>(1000), ranks, 1.0);
            check(&lattice::<2>(40), ranks, 40.0);
            check(&lattice::<3>(12), ranks, 144.0);
        }
    }

    #[test]
    fn random_points() {
        for (seed, ranks) in [(1, 2), (2, 3), (3, 4), (4, 5), (5, 7)] {
            check(&random::<1>(1001, seed), ranks, 1.0);
            check(&random::<2>(1001, seed), ranks, 1.0);
            check(&random::<3>(1001, seed), ranks, 1.0);
            check(&clustered::<3>(600, seed), ranks, 1.0);
        }
    }

    #[test]
    fn lattice_imbalance_16_cubed() {
        let points = lattice::<3>(16);
        for ranks in [2, 3, 4, 5, 6, 8] {
            let (orb, counts) = check(&points, ranks, 256.0);
            let imb = imbalance(&counts);
            println!(
                "16^3 lattice on {ranks} ranks: counts {counts:?}, imbalance {imb:.4}, cuts {:?}",
                orb.cuts().iter().map(|c| (c.axis, c.value)).collect::<Vec<_>>()
            );
            // 16 planes of 256 split evenly in two; 3 ranks: 5 of 16 planes
            // below (1280), the 2816 above halved (1408 = 1.031 of the mean).
            let bound = match ranks {
                2 | 4 | 8 => 1.0,
                3 => 1408.0 / (4096.0 / 3.0),
                _ => 1.1,
            };
            assert!(imb <= bound, "{ranks} ranks: imbalance {imb}");
        }
    }

    #[test]
    fn f32_positions_cut_like_their_f64_values() {
        let points = random::<2>(500, 9);
        let p32: Vec<SVector<f32, 2>> = points.iter().map(|x| x.map(|v| v as f32)).collect();
        let p64: Vec<SVector<f64, 2>> = p32.iter().map(|x| x.map(f64::from)).collect();
        let (reference, _) = check(&p64, 3, 1.0);
        let r = ThreadGroup::run(3, |comm| {
            let idx = share(Split::RoundRobin, p32.len(), 3, comm.rank());
            let pos: Vec<_> = idx.iter().map(|&i| p32[i]).collect();
            let mut orb = Orb::new();
            orb.decompose(comm, &pos, None).unwrap();
            (domain_counts(comm, &orb, &pos).unwrap(), orb)
        });
        for (counts, orb) in &r {
            assert_eq!(bits(orb), bits(&reference));
            assert!(counts.iter().all(|&c| c == 166 || c == 167));
            assert!(p32.iter().zip(&p64).all(|(a, b)| orb.owner(a) == reference.owner(b)));
        }
    }

    #[test]
    fn weights_move_the_cut() {
        // 100 points at 0.5, 1.5, ...; weight 3 on the lower half: the
        // halves of the weight 200 meet after 33 points (99), not 50.
        let points: Vec<SVector<f64, 1>> = (0..100).map(|i| SVector::from([i as f64 + 0.5])).collect();
        let weights: Vec<f64> = (0..100).map(|i| if i < 50 { 3.0 } else { 1.0 }).collect();
        for split in SPLITS {
            let unweighted = run(2, &points, None, split);
            assert_eq!(unweighted[0].0.cuts()[0].value, 50.0);
            let ones = run(2, &points, Some(&vec![1.0; 100]), split);
            assert_eq!(bits(&ones[0].0), bits(&unweighted[0].0));
            for (orb, counts) in run(2, &points, Some(&weights), split) {
                assert_eq!(orb.cuts()[0].value, 33.0);
                assert_eq!(counts, vec![33, 67]);
            }
        }
        // 3D random points, weight 3 on half of them: the weight per domain
        // is balanced to within a few particles' weight, the counts are not.
        let points = random::<3>(1200, 11);
        let weights: Vec<f64> = points.iter().map(|x| if x[0] < 0.0 { 3.0 } else { 1.0 }).collect();
        let total: f64 = weights.iter().sum();
        for ranks in [2, 3, 4] {
            let reference = run(ranks, &points, Some(&weights), Split::AllOnFirst).swap_remove(0).0;
            for split in SPLITS {
                for (orb, _) in run(ranks, &points, Some(&weights), split) {
                    assert_eq!(bits(&orb), bits(&reference), "{ranks} ranks, {split:?}");
                }
            }
            let mut work = vec![0.0; ranks];
            for (x, w) in points.iter().zip(&weights) {
                work[reference.owner(x)] += w;
            }
            let ideal = total / ranks as f64;
            assert!(work.iter().all(|w| (w - ideal).abs() <= 6.0), "{ranks} ranks: work {work:?}, ideal {ideal}");
            let unweighted = run(ranks, &points, None, Split::Blocks).swap_remove(0).0;
            assert_ne!(bits(&unweighted), bits(&reference));
        }
    }

    #[test]
    fn coinciding_particles_do_not_break_it() {
        // All ten at one point: they cannot be split, but every rank agrees.
        let points = vec![SVector::<f64, 2>::new(0.25, -1.0); 10];
        let r = run(4, &points, None, Split::RoundRobin);
        for (orb, counts) in &r {
            assert_eq!(bits(orb), bits(&r[0].0));
            assert_eq!(counts.iter().sum::<u64>(), 10);
        }
        // Two values with many ties in 1D: 7 at 0, 3 at 1 on 2 ranks.
        let points: Vec<SVector<f64, 1>> = (0..10).map(|i| SVector::from([if i < 7 { 0.0 } else { 1.0 }])).collect();
        let r = run(2, &points, None, Split::Reversed);
        assert_eq!(r[0].0.cuts()[0].value, 0.5);
        assert_eq!(r[0].1, vec![7, 3]);
    }

    #[test]
    fn every_point_of_space_has_one_owner() {
        let points = random::<3>(300, 21);
        let (orb, _) = check(&points, 5, 1.0);
        let mut rng = Rng(5);
        for _ in 0..2000 {
            let x = SVector::<f64, 3>::from_fn(|_, _| 1e3 * (rng.uniform() - 0.5));
            let holders: Vec<usize> = (0..5).filter(|&r| inside(&orb.bounds(r).unwrap(), &x)).collect();
            assert_eq!(holders, vec![orb.owner(&x)]);
        }
        assert!(orb.owner(&SVector::<f64, 3>::repeat(f64::NAN)) < 5);
        assert_eq!(orb.bounds(5), None);
    }

    #[test]
    fn too_few_particles() {
        let points = random::<2>(4, 3);
        let r = ThreadGroup::run(5, |comm| {
            let pos: Vec<_> = points.get(comm.rank()).copied().into_iter().collect();
            Orb::new().decompose(comm, &pos, None)
        });
        assert!(r.iter().all(|e| *e == Err(DecompError::TooFewParticles { ranks: 5, particles: 4 })));
        let empty: Vec<SVector<f64, 2>> = Vec::new();
        assert_eq!(
            Orb::new().decompose(&mut SingleProcess, &empty, None),
            Err(DecompError::TooFewParticles { ranks: 1, particles: 0 })
        );
        // Exactly as many particles as ranks: one each.
        let points = random::<2>(5, 4);
        let r = run(5, &points, None, Split::AllOnLast);
        assert_eq!(r[0].1, vec![1; 5]);
    }

    #[test]
    fn invalid_positions_fail_on_every_rank() {
        let points = random::<3>(30, 8);
        let r = ThreadGroup::run(3, |comm| {
            let mut pos: Vec<_> = share(Split::RoundRobin, 30, 3, comm.rank()).iter().map(|&i| points[i]).collect();
            if comm.rank() == 1 {
                pos[2][1] = f64::NAN;
            }
            if comm.rank() == 2 {
                pos[0][2] = f64::INFINITY;
            }
            let mut orb = Orb::new();
            (orb.decompose(comm, &pos, None), orb.domains())
        });
        assert_eq!(r[0], (Err(DecompError::RankFailed { rank: 1 }), 0));
        assert!(matches!(r[1].0, Err(DecompError::NonFinitePosition { index: 2, axis: 1, value }) if value.is_nan()));
        assert_eq!(r[2].0, Err(DecompError::NonFinitePosition { index: 0, axis: 2, value: f64::INFINITY }));
    }

    #[test]
    fn invalid_weights_fail_on_every_rank() {
        let points = random::<2>(20, 8);
        let r = ThreadGroup::run(2, |comm| {
            let pos: Vec<_> = share(Split::Blocks, 20, 2, comm.rank()).iter().map(|&i| points[i]).collect();
            let w = vec![1.0; if comm.rank() == 0 { pos.len() - 1 } else { pos.len() }];
            Orb::new().decompose(comm, &pos, Some(&w))
        });
        assert_eq!(r[0], Err(DecompError::WeightCount { expected: 10, found: 9 }));
        assert_eq!(r[1], Err(DecompError::RankFailed { rank: 0 }));
        for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            let mut w = vec![1.0; 20];
            w[7] = bad;
            let e = Orb::new().decompose(&mut SingleProcess, &points, Some(&w));
            assert!(
                matches!(e, Err(DecompError::InvalidWeight { index: 7, value }) if value.to_bits() == bad.to_bits())
            );
        }
    }

    #[test]
    fn an_error_keeps_the_last_decomposition() {
        let points = random::<2>(100, 2);
        let r = ThreadGroup::run(2, |comm| {
            let pos: Vec<_> = share(Split::RoundRobin, 100, 2, comm.rank()).iter().map(|&i| points[i]).collect();
            let mut orb = Orb::new();
            orb.decompose(comm, &pos, None).unwrap();
            let before = orb.clone();
            let bad = orb.decompose(comm, &pos, Some(&[1.0]));
            (bad.is_err(), before == orb, orb.domains())
        });
        assert!(r.iter().all(|&(err, same, domains)| err && same && domains == 2));
        // Redecomposing the same Orb on another communicator size.
        let mut orb = r.into_iter().map(|_| Orb::<2>::new()).next().unwrap();
        orb.decompose(&mut SingleProcess, &points, None).unwrap();
        assert_eq!((orb.domains(), orb.cuts().len()), (1, 0));
    }

    #[test]
    fn imbalance_is_max_over_mean() {
        assert_eq!(imbalance(&[]), 1.0);
        assert_eq!(imbalance(&[0, 0]), 1.0);
        assert_eq!(imbalance(&[3]), 1.0);
        assert_eq!(imbalance(&[1, 3]), 1.5);
        assert_eq!(imbalance(&[u64::MAX, u64::MAX]), 1.0);
    }
}
