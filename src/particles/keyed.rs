//! Sums in the order of the neighbours' keys: results that do not depend on
//! how the particles are stored, nor on which other particles are present.
//!
//! A pair loop normally adds each pair's contribution to a particle in the
//! order it meets the pair (by chunks of storage), which depends on the
//! storage order and on the particle set: the same particle sums the same
//! terms in another order after a reordering, or on a rank of a distributed
//! run that holds other particles around it, and floating-point addition is
//! not associative. With keys ([`Neighbours::order_by_keys`]) every pair is
//! evaluated with the particle of smaller key first (the pair terms are not
//! bitwise antisymmetric) and every particle adds its terms in increasing key
//! of the partner: the bits then depend only on the particle's neighbourhood.

use super::{GhostOrigin, Neighbours, ParticleSystem};
use crate::real::Real;

/// One pair as seen from one of its particles: the partner's key and where
/// the pair's contributions are kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Incident {
    /// The partner's key.
    pub key: u64,
    /// The pair's chunk.
    pub chunk: u32,
    /// The pair's place among its chunk's partners, times 2, plus 1 when
    /// the particle is the pair's second (`j`).
    pub slot: u32,
}

/// The keys and, for every fluid particle, its pairs sorted by partner key.
#[derive(Clone, Debug, Default)]
pub(crate) struct KeyedOrder {
    /// Every particle's key, fluid then ghosts.
    pub keys: Vec<u64>,
    /// `entries[offsets[i]..offsets[i + 1]]` are fluid particle `i`'s pairs.
    pub offsets: Vec<u32>,
    pub entries: Vec<Incident>,
    /// Scratch of the build: the next free entry of each particle.
    next: Vec<u32>,
}

/// Bits of a key below the particle id: the image code.
pub(crate) const IMAGE_BITS: u32 = 9;

/// The bit above every fluid particle's key and its images': set in the
/// keys of dummy particles (which also carry their source's id).
pub(crate) const FIXED_KEYS: u64 = 1 << 63;

/// A fluid particle's key: its id, with image code 0.
pub(crate) fn particle_key(id: u64) -> u64 {
    id << IMAGE_BITS
}

/// The key of an image of a particle of key `source` at `image`, the
/// particle itself at `x`: per axis 3 bits, whether the image lies below,
/// at or above the source and whether it is mirrored. Images of one
/// particle in different places get different keys, and the key is the
/// same wherever the image was made (on any rank).
pub(crate) fn image_key<const D: usize, T: Real>(
    source: u64,
    x: &nalgebra::SVector<T, D>,
    image: &nalgebra::SVector<T, D>,
    mirrored: u8,
) -> u64 {
    let mut code = 0u64;
    for axis in 0..D {
        let side = if image[axis] > x[axis] {
            1
        } else if image[axis] < x[axis] {
            2
        } else {
            0
        };
        let mirror = u64::from(mirrored >> axis & 1);
        code |= (side + 3 * mirror) << (3 * axis);
    }
    source | code
}

impl<const D: usize, T: Real> ParticleSystem<D, T> {
    /// Every particle's key for [`Neighbours::order_by_keys`]: fluid
    /// particles by id, images by their source's id and where they lie,
    /// dummies and copies held for another rank by the key they carry.
    pub(crate) fn order_keys(&self, keys: &mut Vec<u64>) {
        let n = self.len();
        keys.clear();
        keys.extend(self.id.iter().map(|&id| particle_key(id)));
        for (k, origin) in self.ghost_origin.iter().enumerate() {
            keys.push(match *origin {
                GhostOrigin::Image { source, mirrored } => {
                    let s = source as usize;
                    image_key(particle_key(self.id[s]), &self.x[s], &self.x[n + k], mirrored)
                }
                GhostOrigin::Remote { key } | GhostOrigin::Fixed { key } => key,
            });
        }
    }
}

impl<T: Real> Neighbours<T> {
    /// From now until [`Neighbours::order_by_storage`], every pair loop
    /// sums in the order of `keys` (one per particle, fluid then ghosts, as
    /// of the last [`update`](Neighbours::update); distinct within a
    /// neighbourhood). Call it after every update.
    pub(crate) fn order_by_keys(&mut self, n_fluid: usize, fill: impl FnOnce(&mut Vec<u64>)) {
        let order = self.keyed.get_or_insert_with(KeyedOrder::default);
        fill(&mut order.keys);
        let keys = &order.keys;
        order.offsets.clear();
        order.offsets.resize(n_fluid + 1, 0);
        for chunk in &self.chunks {
            for i in chunk.start..chunk.end {
                let k = i - chunk.start;
                order.offsets[i + 1] += chunk.offsets[k + 1] - chunk.offsets[k];
                for &j in &chunk.partners[chunk.offsets[k] as usize..chunk.offsets[k + 1] as usize] {
                    if (j as usize) < n_fluid {
                        order.offsets[j as usize + 1] += 1;
                    }
                }
            }
        }
        for i in 0..n_fluid {
            order.offsets[i + 1] += order.offsets[i];
        }
        let total = order.offsets[n_fluid] as usize;
        order.entries.clear();
        order.entries.resize(total, Incident { key: 0, chunk: 0, slot: 0 });
        let next = &mut order.next;
        next.clear();
        next.extend_from_slice(&order.offsets[..n_fluid]);
        for (c, chunk) in self.chunks.iter().enumerate() {
            for i in chunk.start..chunk.end {
                let k = i - chunk.start;
                for q in chunk.offsets[k] as usize..chunk.offsets[k + 1] as usize {
                    let j = chunk.partners[q] as usize;
                    let slot = 2 * q as u32;
                    order.entries[next[i] as usize] = Incident { key: keys[j], chunk: c as u32, slot };
                    next[i] += 1;
                    if j < n_fluid {
                        order.entries[next[j] as usize] = Incident { key: keys[i], chunk: c as u32, slot: slot + 1 };
                        next[j] += 1;
                    }
                }
            }
        }
        for i in 0..n_fluid {
            order.entries[order.offsets[i] as usize..order.offsets[i + 1] as usize].sort_unstable();
        }
    }

    /// Back to sums in storage order (the default).
    pub(crate) fn order_by_storage(&mut self) {
        self.keyed = None;
    }

    /// The keyed order, if set.
    pub(crate) fn keyed(&self) -> Option<&KeyedOrder> {
        self.keyed.as_ref()
    }
}
