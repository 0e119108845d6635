//! Domain decomposition: which rank owns which particles.
//!
//! A distributed run splits space into one *domain* per rank; each rank
//! advances the fluid particles whose positions lie in its domain and
//! receives copies of the particles near its domain's surface from the
//! ranks next to it (the halo). A [`Decomposition`] is the rule that maps a
//! point of space to its owning rank: it is chosen collectively from the
//! particles of every rank ([`Decomposition::decompose`]) and is afterwards
//! a pure function of the position ([`Decomposition::owner`]), the same on
//! every rank. Every point of space has exactly one owner, also a point far
//! outside the particles, so a particle that moves out of the box the
//! particles filled at the last decomposition still has a home.
//!
//! # Orthogonal recursive bisection
//!
//! The one implementation, [`Orb`], cuts space recursively by planes normal
//! to a coordinate axis: the ranks `0..P` split into a lower group of
//! `P / 2` ranks and an upper group of the rest, the group's particles are
//! cut by a plane normal to the longest axis of their bounding box at the
//! weighted quantile that gives each group its share of the work, and each
//! group recurses until it holds one rank. Why ORB:
//!
//! - **Balance with any particle distribution.** The cuts are quantiles of
//!   the particles, not of space, so a shock-compressed shell, a void or a
//!   clustered region are split into equal shares just as a uniform lattice
//!   is: the counts (or weights) per rank differ from the ideal share by
//!   about one particle (a fraction of a lattice plane when many particles
//!   share a coordinate: 1.031 times the mean on a 16^3 lattice on 3 ranks,
//!   exactly the mean on 2 and 4).
//! - **Boxes.** Every domain is an axis-aligned box ([`Orb::bounds`]), so
//!   whether a particle lies within a kernel radius of another domain is a
//!   box-distance test, and the halo is just the particles in a slab along
//!   the box faces.
//! - **Cheap.** A decomposition costs one small collective reduction to
//!   check the input and `ceil(log2 P)` levels of at most 66 each (all the
//!   groups of a level are cut together, so that number does not grow with
//!   `P`), and `owner` walks the tree of cuts in `O(log P)`; the
//!   decomposition can be recomputed whenever the particles have moved
//!   enough to unbalance the ranks.
//!
//! A space-filling-curve split (Morton or Hilbert order cut into `P`
//! contiguous segments) balances counts just as well, but a segment of the
//! curve is a union of many small cells with a ragged surface: more surface
//! per volume means more halo particles to send every step, and the halo
//! selection needs a cell-by-cell test instead of one box.
//!
//! # How the ranks agree
//!
//! Every rank computes every cut of the tree, from the same reduced
//! numbers: bounding boxes by exact minima and maxima, and weights summed as
//! integers (weights are quantised relative to the largest weight of all
//! ranks, to 2^-40 of it, then summed exactly), so no floating-point sum
//! depends on the order of the ranks or on which rank holds which particle.
//! The quantile is found exactly, by bisection over the ordered bit
//! patterns of the `f64` coordinates (at most 64 steps): the smallest
//! coordinate present whose weight at or below reaches the lower group's
//! share. One more reduction gives the weights just below and at it and the
//! coordinates present next to it, and the cut goes midway into the gap on
//! whichever side of it brings the weight below closer to the share. So no
//! particle lies on a cut and rounding cannot move a particle across it.
//! Before any of that, the ranks agree on whether every rank's input is
//! valid, so an invalid particle on one rank makes every rank return an
//! error rather than leave the others waiting. The cuts are therefore a function of the global multiset of
//! positions and weights alone: bitwise the same on every rank, for any
//! initial distribution of the particles over the ranks, and in every run.

mod orb;
pub use orb::{Cut, Orb};

use crate::comm::Communicator;
use crate::error::CommError;
use crate::real::Real;
use nalgebra::SVector;

/// Why a decomposition could not be computed.
///
/// The input is checked on every rank and the ranks agree on the outcome
/// before any cut is computed: a rank whose own input is invalid returns the
/// error naming its particle, every other rank returns
/// [`DecompError::RankFailed`], and none waits for the others.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DecompError {
    /// Fewer particles in total than ranks: some domain would be empty.
    #[error("{particles} particles cannot be shared among {ranks} ranks")]
    TooFewParticles {
        /// The number of ranks.
        ranks: usize,
        /// The number of particles on all ranks together.
        particles: u64,
    },
    /// A domain owns no particle (a decomposition that is not [`Orb`], whose
    /// domains are never empty, can leave one so); every rank returns it.
    #[error("rank {rank}'s domain holds no particle")]
    EmptyDomain {
        /// The (lowest) rank with an empty domain.
        rank: usize,
    },
    /// A position component is NaN or infinite.
    #[error("particle {index} (on this rank): position component {axis} = {value} is not finite")]
    NonFinitePosition {
        /// The particle's index in this rank's `positions`.
        index: usize,
        /// The offending component.
        axis: usize,
        /// Its value.
        value: f64,
    },
    /// `weights` does not hold one weight per position.
    #[error("{found} weights for {expected} positions")]
    WeightCount {
        /// The number of positions on this rank.
        expected: usize,
        /// The number of weights given.
        found: usize,
    },
    /// A weight is not positive and finite.
    #[error("particle {index} (on this rank): weight {value} is not positive and finite")]
    InvalidWeight {
        /// The particle's index in this rank's `weights`.
        index: usize,
        /// Its weight.
        value: f64,
    },
    /// Another rank's input is invalid; that rank reports its own error.
    #[error("rank {rank} passed invalid particles")]
    RankFailed {
        /// The (lowest) rank whose input is invalid.
        rank: usize,
    },
    /// The communicator has no ranks.
    #[error("the communicator has no ranks")]
    NoRanks,
    /// The communication between the ranks failed.
    #[error("communication: {0}")]
    Comm(#[from] CommError),
}

/// Which rank owns which part of space.
pub trait Decomposition<const D: usize, T: Real = f64> {
    /// A short name for reports.
    fn name(&self) -> &'static str;

    /// Collective: chooses the domains from the fluid positions held by every rank
    /// (each rank passes its own), with `weights` one per position (work per particle; all 1
    /// for counts) or None for counts. Afterwards `owner` answers on every rank the same way.
    ///
    /// On an error the previous decomposition (if any) is kept, and every
    /// rank returns an error.
    fn decompose<C: Communicator>(
        &mut self,
        comm: &mut C,
        positions: &[SVector<T, D>],
        weights: Option<&[f64]>,
    ) -> Result<(), DecompError>;

    /// The rank owning a particle at `x` (a pure function of x once decomposed; every
    /// point of space has exactly one owner, also outside the particles' bounding box).
    fn owner(&self, x: &SVector<T, D>) -> usize;

    /// The number of domains (the communicator size at the last decompose; 0 before).
    fn domains(&self) -> usize;

    /// The box `rank` owns, as (lower corner, upper corner), if the domains
    /// are boxes (unbounded sides infinite). A distributed run uses them to
    /// check that no domain is narrower than the halo and that no particle
    /// jumps beyond it; without boxes (`None`, the default) neither check
    /// is made.
    fn bounds(&self, rank: usize) -> Option<([f64; D], [f64; D])> {
        let _ = rank;
        None
    }
}

/// The load imbalance of per-rank counts (or work): the largest over the
/// mean, 1 when perfectly balanced.
///
/// An empty slice or all zeros count as balanced (1).
///
/// ```
/// use contact_sph::decomp::imbalance;
///
/// assert_eq!(imbalance(&[100, 100, 100]), 1.0);
/// assert_eq!(imbalance(&[50, 100, 150]), 1.5);
/// ```
pub fn imbalance(counts: &[u64]) -> f64 {
    let total: u128 = counts.iter().map(|&c| u128::from(c)).sum();
    let max = counts.iter().copied().max().unwrap_or(0);
    if total == 0 {
        return 1.0;
    }
    max as f64 * counts.len() as f64 / total as f64
}

/// Collective: the number of particles each domain owns, over all ranks
/// (each rank passes its own positions), indexed by rank of
/// `decomposition.domains()`; exact, the same on every rank.
///
/// With [`imbalance`] this is the balance report of a decomposition.
pub fn domain_counts<C, Dc, const D: usize, T>(
    comm: &mut C,
    decomposition: &Dc,
    positions: &[SVector<T, D>],
) -> Result<Vec<u64>, CommError>
where
    C: Communicator,
    Dc: Decomposition<D, T>,
    T: Real,
{
    let n = decomposition.domains().max(1);
    let mut local = vec![0u64; n];
    for x in positions {
        if let Some(c) = local.get_mut(decomposition.owner(x)) {
            *c += 1;
        }
    }
    let bytes = local.iter().flat_map(|c| c.to_le_bytes()).collect();
    let all = comm.all_gather(bytes)?;
    let mut sum = vec![0u64; n];
    for (rank, b) in all.iter().enumerate() {
        if b.len() != 8 * n {
            return Err(CommError::Malformed { rank, bytes: b.len(), record: 8 * n });
        }
        for (s, c) in sum.iter_mut().zip(b.chunks_exact(8)) {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            *s = s.saturating_add(u64::from_le_bytes(a));
        }
    }
    Ok(sum)
}
