//! Particle storage: the state of the gas, and nothing about how it evolves.
//!
//! [`ParticleSystem`] keeps one array per field (structure of arrays):
//! positions, velocities, masses, densities, specific internal energies,
//! pressures and smoothing lengths. The first [`len`](ParticleSystem::len)
//! particles are the fluid; after them come the *ghost* particles that a
//! [`BoundaryHandler`](crate::boundary::BoundaryHandler) places near walls or
//! periodic ends. Ghosts are neighbours of the fluid (in density sums,
//! reconstruction and Riemann pairs) but are never integrated.
//!
//! Pressure and internal energy are kept consistent through the gas's equation
//! of state; the density is either integrated (continuity equation) or summed
//! from the neighbours, as the scheme chooses.

pub(crate) mod keyed;
mod neighbours;
pub(crate) mod order;
pub mod reference;
mod tree;

pub use neighbours::{Neighbours, Pair};

use crate::dim::{assert_supported, root_d};
use crate::error::{ConfigError, Quantity};
use crate::gas::IdealGas;
use crate::real::{Real, lit, to_f64};
use nalgebra::SVector;

/// How smoothing lengths evolve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SmoothingLength<T: Real = f64> {
    /// Each particle keeps its initial $h\_i$.
    Fixed,
    /// $h\_i = \eta \\, (m\_i / \rho\_i)^{1/D}$, updated whenever the density changes
    /// (in 1D, $\eta$ times the particle's own spacing).
    Adaptive {
        /// The factor $\eta > 0$.
        eta: T,
    },
}

impl<T: Real> SmoothingLength<T> {
    /// Checks an adaptive rule's $\eta$: positive and finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        match *self {
            SmoothingLength::Adaptive { eta } if !(eta.is_finite() && eta > T::zero()) => {
                Err(ConfigError::InvalidParameter {
                    name: "eta",
                    value: to_f64(eta),
                    requirement: "positive and finite",
                })
            }
            _ => Ok(()),
        }
    }
}

/// The particles of one simulation, stored as structure of arrays, generic over
/// the dimension `D` (1, 2 or 3) and the scalar `T` (default `f64`).
///
/// Build one with [`ParticleSystem::builder`]; every field is validated.
///
/// ```
/// use contact_sph::{IdealGas, ParticleSystem};
/// use nalgebra::Vector1;
///
/// let gas = IdealGas::new(1.4).unwrap();
/// let x: Vec<Vector1<f64>> = (0..10).map(|i| Vector1::new(0.1 * i as f64 + 0.05)).collect();
/// let sys = ParticleSystem::<1>::builder(gas)
///     .positions(x)
///     .velocities(vec![Vector1::zeros(); 10])
///     .masses(vec![0.1; 10])
///     .densities(vec![1.0; 10])
///     .pressures(vec![1.0; 10])
///     .smoothing_lengths(vec![0.15; 10])
///     .build()
///     .unwrap();
/// assert_eq!(sys.len(), 10);
/// assert!((sys.internal_energies()[0] - 2.5).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct ParticleSystem<const D: usize, T: Real = f64> {
    gas: IdealGas<T>,
    smoothing: SmoothingLength<T>,
    n_fluid: usize,
    pub(crate) x: Vec<SVector<T, D>>,
    pub(crate) v: Vec<SVector<T, D>>,
    pub(crate) m: Vec<T>,
    pub(crate) rho: Vec<T>,
    pub(crate) e: Vec<T>,
    pub(crate) p: Vec<T>,
    pub(crate) h: Vec<T>,
    /// Stable identity of each fluid particle (its index at build time),
    /// kept through any reordering.
    pub(crate) id: Vec<u64>,
    /// Where each ghost's state comes from, in ghost order.
    pub(crate) ghost_origin: Vec<GhostOrigin>,
}

/// Where a ghost particle's state comes from: what a reconstruction needs
/// to give the ghost its source's slopes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GhostOrigin {
    /// An image of fluid particle `source`: the same state, mirrored across
    /// the planes normal to the axes whose bit is set in `mirrored` (bit $k$
    /// for axis $k$), shifted otherwise. Its slopes are the source's,
    /// mirrored the same way.
    Image {
        /// The fluid particle it images.
        source: u32,
        /// Bit $k$ set: mirrored across a plane normal to axis $k$.
        mirrored: u8,
    },
    /// A particle with a state of its own (a dummy particle holding the
    /// initial state): zero slopes.
    Fixed {
        /// Its order key for sums in id order (`SumOrder::ById`): distinct
        /// among the ghosts and from the fluid's keys (`id << 9`, with the
        /// low 9 bits for images), and the same wherever the ghost is made.
        /// The crate's dummy particles set the top bit, then their source's
        /// id and the planes they mirror.
        key: u64,
    },
    /// A copy of a particle that another rank of a distributed run owns
    /// (or of an image of one): its state and slopes come from that rank.
    Remote {
        /// The particle's order key (its id and image code): the place of
        /// its terms in its neighbours' sums, the same on every rank.
        key: u64,
    },
}

/// Builds a [`ParticleSystem`]; see there for an example.
///
/// Positions, velocities, masses, densities and smoothing lengths (or a
/// [`SmoothingLength::Adaptive`] rule) are required, and exactly one of
/// pressures and internal energies.
#[derive(Clone, Debug)]
pub struct ParticleSystemBuilder<const D: usize, T: Real = f64> {
    gas: IdealGas<T>,
    x: Option<Vec<SVector<T, D>>>,
    v: Option<Vec<SVector<T, D>>>,
    m: Option<Vec<T>>,
    rho: Option<Vec<T>>,
    e: Option<Vec<T>>,
    p: Option<Vec<T>>,
    h: Option<Vec<T>>,
    ids: Option<Vec<u64>>,
    smoothing: SmoothingLength<T>,
}

impl<const D: usize, T: Real> ParticleSystemBuilder<D, T> {
    /// Particle positions (their count sets the system's size).
    pub fn positions(mut self, x: Vec<SVector<T, D>>) -> Self {
        self.x = Some(x);
        self
    }
    /// Particle velocities.
    pub fn velocities(mut self, v: Vec<SVector<T, D>>) -> Self {
        self.v = Some(v);
        self
    }
    /// Particle masses ($> 0$).
    pub fn masses(mut self, m: Vec<T>) -> Self {
        self.m = Some(m);
        self
    }
    /// Densities ($> 0$).
    pub fn densities(mut self, rho: Vec<T>) -> Self {
        self.rho = Some(rho);
        self
    }
    /// Pressures ($> 0$); internal energies follow from the equation of state.
    pub fn pressures(mut self, p: Vec<T>) -> Self {
        self.p = Some(p);
        self
    }
    /// Specific internal energies ($> 0$); pressures follow from the equation of state.
    pub fn internal_energies(mut self, e: Vec<T>) -> Self {
        self.e = Some(e);
        self
    }
    /// Smoothing lengths ($> 0$), kept fixed unless a rule is set.
    pub fn smoothing_lengths(mut self, h: Vec<T>) -> Self {
        self.h = Some(h);
        self
    }
    /// Stable particle ids (default: the index, `0..n`): distinct and below
    /// $2^{54}$. A distributed run gives each rank its particles with their
    /// global ids; sums in id order ([`SumOrder::ById`](crate::integrator::SumOrder::ById))
    /// read them.
    pub fn ids(mut self, ids: Vec<u64>) -> Self {
        self.ids = Some(ids);
        self
    }
    /// The smoothing-length rule. With [`SmoothingLength::Adaptive`] the
    /// initial lengths may be omitted: they follow from masses and densities.
    pub fn smoothing_rule(mut self, rule: SmoothingLength<T>) -> Self {
        self.smoothing = rule;
        self
    }

    /// Validates every field and builds the system.
    pub fn build(self) -> Result<ParticleSystem<D, T>, ConfigError> {
        assert_supported::<D>();
        let x = self.x.ok_or(ConfigError::Empty)?;
        let n = x.len();
        if n == 0 {
            return Err(ConfigError::Empty);
        }
        let need = |q: Quantity, len: Option<usize>| match len {
            Some(l) if l == n => Ok(()),
            Some(l) => Err(ConfigError::LengthMismatch { quantity: q, expected: n, found: l }),
            None => Err(ConfigError::LengthMismatch { quantity: q, expected: n, found: 0 }),
        };
        need(Quantity::Velocity, self.v.as_ref().map(Vec::len))?;
        need(Quantity::Mass, self.m.as_ref().map(Vec::len))?;
        need(Quantity::Density, self.rho.as_ref().map(Vec::len))?;
        let (v, m, rho) = (self.v.unwrap_or_default(), self.m.unwrap_or_default(), self.rho.unwrap_or_default());
        for (i, xi) in x.iter().enumerate() {
            check_vector(i, Quantity::Position, xi)?;
        }
        for (i, vi) in v.iter().enumerate() {
            check_vector(i, Quantity::Velocity, vi)?;
        }
        check_positive(Quantity::Mass, &m)?;
        check_positive(Quantity::Density, &rho)?;
        let gas = self.gas;
        let (e, p) = match (self.e, self.p) {
            (Some(_), Some(_)) => {
                return Err(ConfigError::InvalidParameter {
                    name: "pressures and internal_energies",
                    value: f64::NAN,
                    requirement: "give exactly one of the two",
                });
            }
            (None, None) => {
                return Err(ConfigError::LengthMismatch { quantity: Quantity::Pressure, expected: n, found: 0 });
            }
            (Some(e), None) => {
                need(Quantity::InternalEnergy, Some(e.len()))?;
                check_positive(Quantity::InternalEnergy, &e)?;
                let p = e.iter().zip(&rho).map(|(&e, &r)| gas.pressure(r, e)).collect::<Vec<_>>();
                check_positive(Quantity::Pressure, &p)?;
                (e, p)
            }
            (None, Some(p)) => {
                need(Quantity::Pressure, Some(p.len()))?;
                check_positive(Quantity::Pressure, &p)?;
                let e = p.iter().zip(&rho).map(|(&p, &r)| gas.internal_energy(r, p)).collect::<Vec<_>>();
                check_positive(Quantity::InternalEnergy, &e)?;
                (e, p)
            }
        };
        let h = match (self.h, self.smoothing) {
            (Some(h), _) => {
                need(Quantity::SmoothingLength, Some(h.len()))?;
                h
            }
            (None, SmoothingLength::Adaptive { eta }) => {
                m.iter().zip(&rho).map(|(&m, &r)| adaptive_h::<T, D>(eta, m, r)).collect()
            }
            (None, SmoothingLength::Fixed) => {
                return Err(ConfigError::LengthMismatch { quantity: Quantity::SmoothingLength, expected: n, found: 0 });
            }
        };
        self.smoothing.validate()?;
        check_positive(Quantity::SmoothingLength, &h)?;
        let id = match self.ids {
            None => (0..n as u64).collect(),
            Some(ids) => {
                if ids.len() != n {
                    return Err(ConfigError::LengthMismatch { quantity: Quantity::Id, expected: n, found: ids.len() });
                }
                check_ids(&ids)?;
                ids
            }
        };
        Ok(ParticleSystem {
            gas,
            smoothing: self.smoothing,
            n_fluid: n,
            x,
            v,
            m,
            rho,
            e,
            p,
            h,
            id,
            ghost_origin: Vec::new(),
        })
    }
}

/// The largest id a particle may have: the sums' keys keep 9 bits below it.
pub const MAX_ID: u64 = (1 << 54) - 1;

fn check_ids(ids: &[u64]) -> Result<(), ConfigError> {
    if let Some(index) = ids.iter().position(|&id| id > MAX_ID) {
        return Err(ConfigError::InvalidParticle {
            index,
            quantity: Quantity::Id,
            value: ids[index] as f64,
            requirement: "at most 2^54 - 1",
        });
    }
    let mut sorted: Vec<(u64, usize)> = ids.iter().copied().zip(0..).collect();
    sorted.sort_unstable();
    match sorted.windows(2).find(|w| w[0].0 == w[1].0) {
        None => Ok(()),
        Some(w) => Err(ConfigError::InvalidParticle {
            index: w[1].1.max(w[0].1),
            quantity: Quantity::Id,
            value: w[0].0 as f64,
            requirement: "distinct from every other particle's id",
        }),
    }
}

fn check_positive<T: Real>(quantity: Quantity, values: &[T]) -> Result<(), ConfigError> {
    match values.iter().position(|&v| !(v.is_finite() && v > T::zero())) {
        None => Ok(()),
        Some(index) => Err(ConfigError::InvalidParticle {
            index,
            quantity,
            value: to_f64(values[index]),
            requirement: "positive and finite",
        }),
    }
}

fn check_vector<T: Real, const D: usize>(
    index: usize,
    quantity: Quantity,
    v: &SVector<T, D>,
) -> Result<(), ConfigError> {
    match v.iter().find(|c| !c.is_finite()) {
        None => Ok(()),
        Some(&c) => Err(ConfigError::InvalidParticle { index, quantity, value: to_f64(c), requirement: "finite" }),
    }
}

/// $\eta (m / \rho)^{1/D}$.
#[inline]
pub(crate) fn adaptive_h<T: Real, const D: usize>(eta: T, m: T, rho: T) -> T {
    eta * root_d::<T, D>(m / rho)
}

impl<const D: usize, T: Real> ParticleSystem<D, T> {
    /// Starts a builder for a system of the gas `gas`.
    pub fn builder(gas: IdealGas<T>) -> ParticleSystemBuilder<D, T> {
        ParticleSystemBuilder {
            gas,
            x: None,
            v: None,
            m: None,
            rho: None,
            e: None,
            p: None,
            h: None,
            ids: None,
            smoothing: SmoothingLength::Fixed,
        }
    }

    /// A system with no particles: the part of a rank of a distributed run
    /// that starts with none of them ([`crate::distributed`]); the builder
    /// refuses an empty system.
    pub fn empty(gas: IdealGas<T>, smoothing: SmoothingLength<T>) -> Result<Self, ConfigError> {
        smoothing.validate()?;
        Ok(ParticleSystem {
            gas,
            smoothing,
            n_fluid: 0,
            x: Vec::new(),
            v: Vec::new(),
            m: Vec::new(),
            rho: Vec::new(),
            e: Vec::new(),
            p: Vec::new(),
            h: Vec::new(),
            id: Vec::new(),
            ghost_origin: Vec::new(),
        })
    }

    /// The gas.
    pub fn gas(&self) -> &IdealGas<T> {
        &self.gas
    }

    /// The smoothing-length rule.
    pub fn smoothing_rule(&self) -> SmoothingLength<T> {
        self.smoothing
    }

    /// Changes the smoothing-length rule (from the next density update on;
    /// the current lengths stay). An adaptive rule's $\eta$ must be positive
    /// and finite.
    pub fn set_smoothing_rule(&mut self, rule: SmoothingLength<T>) -> Result<(), ConfigError> {
        rule.validate()?;
        self.smoothing = rule;
        Ok(())
    }

    /// Number of fluid particles.
    pub fn len(&self) -> usize {
        self.n_fluid
    }

    /// True only for a system made by [`ParticleSystem::empty`]: a built
    /// system has at least one particle.
    pub fn is_empty(&self) -> bool {
        self.n_fluid == 0
    }

    /// Number of ghost (boundary) particles after the fluid.
    pub fn ghost_count(&self) -> usize {
        self.x.len() - self.n_fluid
    }

    /// Fluid positions.
    pub fn positions(&self) -> &[SVector<T, D>] {
        &self.x[..self.n_fluid]
    }
    /// Fluid velocities.
    pub fn velocities(&self) -> &[SVector<T, D>] {
        &self.v[..self.n_fluid]
    }
    /// Fluid masses.
    pub fn masses(&self) -> &[T] {
        &self.m[..self.n_fluid]
    }
    /// Fluid densities.
    pub fn densities(&self) -> &[T] {
        &self.rho[..self.n_fluid]
    }
    /// Fluid specific internal energies.
    pub fn internal_energies(&self) -> &[T] {
        &self.e[..self.n_fluid]
    }
    /// Fluid pressures.
    pub fn pressures(&self) -> &[T] {
        &self.p[..self.n_fluid]
    }
    /// Fluid smoothing lengths.
    pub fn smoothing_lengths(&self) -> &[T] {
        &self.h[..self.n_fluid]
    }
    /// The stable identity of each fluid particle: its index when the
    /// system was built, whatever order the particles are stored in now.
    pub fn ids(&self) -> &[u64] {
        &self.id
    }
    /// Where each ghost's state comes from, in ghost order.
    pub fn ghost_origins(&self) -> &[GhostOrigin] {
        &self.ghost_origin
    }

    /// Read access to every particle, fluid then ghosts.
    pub fn all(&self) -> AllParticles<'_, D, T> {
        AllParticles { x: &self.x, v: &self.v, m: &self.m, rho: &self.rho, e: &self.e, p: &self.p, h: &self.h }
    }

    /// Write access to the ghost particles, for a boundary handler.
    pub fn ghosts_mut(&mut self) -> Ghosts<'_, D, T> {
        Ghosts { sys: self }
    }

    /// Total mass $\sum\_i m\_i$ of the fluid.
    pub fn total_mass(&self) -> T {
        self.masses().iter().fold(T::zero(), |a, &m| a + m)
    }

    /// Total momentum $\sum\_i m\_i v\_i$ of the fluid.
    pub fn total_momentum(&self) -> SVector<T, D> {
        self.masses().iter().zip(self.velocities()).fold(SVector::zeros(), |a, (&m, v)| a + v * m)
    }

    /// The mass-weighted RMS of the fluid's velocity about its mean,
    /// $\sqrt{\sum\_i m\_i |v\_i - \bar v|^2 / M}$ with $\bar v = \sum\_i m\_i v\_i / M$:
    /// the velocity noise a quiet run must not amplify.
    pub fn velocity_dispersion(&self) -> T {
        let total = self.total_mass();
        let mean = self.total_momentum() / total;
        let spread =
            self.masses().iter().zip(self.velocities()).fold(T::zero(), |a, (&m, v)| a + m * (v - mean).norm_squared());
        (spread / total).sqrt()
    }

    /// Total energy $\sum\_i m\_i (e\_i + |v\_i|^2 / 2)$ of the fluid.
    pub fn total_energy(&self) -> T {
        let half = lit::<T>(0.5);
        (0..self.n_fluid).fold(T::zero(), |a, i| a + self.m[i] * (self.e[i] + half * self.v[i].norm_squared()))
    }

    /// Applies the adaptive smoothing-length rule to the fluid, if set.
    pub(crate) fn update_smoothing_lengths(&mut self) {
        if let SmoothingLength::Adaptive { eta } = self.smoothing {
            for i in 0..self.n_fluid {
                self.h[i] = adaptive_h::<T, D>(eta, self.m[i], self.rho[i]);
            }
        }
    }

    /// Sets the fluid state of particle `i` (used by scenes to perturb a built system).
    ///
    /// Densities, pressures and smoothing lengths must stay positive: the
    /// function validates and refuses otherwise.
    pub fn set_state(&mut self, i: usize, velocity: SVector<T, D>, rho: T, p: T) -> Result<(), ConfigError> {
        if i >= self.n_fluid {
            return Err(ConfigError::InvalidParameter {
                name: "particle index",
                value: i as f64,
                requirement: "below the number of fluid particles",
            });
        }
        check_vector(i, Quantity::Velocity, &velocity)?;
        for (q, val) in [(Quantity::Density, rho), (Quantity::Pressure, p)] {
            if !(val.is_finite() && val > T::zero()) {
                return Err(ConfigError::InvalidParticle {
                    index: i,
                    quantity: q,
                    value: to_f64(val),
                    requirement: "positive and finite",
                });
            }
        }
        self.v[i] = velocity;
        self.rho[i] = rho;
        self.p[i] = p;
        self.e[i] = self.gas.internal_energy(rho, p);
        if let SmoothingLength::Adaptive { eta } = self.smoothing {
            self.h[i] = adaptive_h::<T, D>(eta, self.m[i], rho);
        }
        Ok(())
    }
}

/// Read-only view of all particles, fluid first, then ghosts.
#[derive(Clone, Copy, Debug)]
pub struct AllParticles<'a, const D: usize, T: Real = f64> {
    /// Positions.
    pub x: &'a [SVector<T, D>],
    /// Velocities.
    pub v: &'a [SVector<T, D>],
    /// Masses.
    pub m: &'a [T],
    /// Densities.
    pub rho: &'a [T],
    /// Specific internal energies.
    pub e: &'a [T],
    /// Pressures.
    pub p: &'a [T],
    /// Smoothing lengths.
    pub h: &'a [T],
}

/// One ghost particle's full state, as a boundary handler writes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GhostParticle<const D: usize, T: Real = f64> {
    /// Position.
    pub x: SVector<T, D>,
    /// Velocity.
    pub v: SVector<T, D>,
    /// Mass.
    pub m: T,
    /// Density.
    pub rho: T,
    /// Specific internal energy.
    pub e: T,
    /// Pressure.
    pub p: T,
    /// Smoothing length.
    pub h: T,
}

/// Write access to the ghost section of a [`ParticleSystem`], together with
/// read access to the fluid.
#[derive(Debug)]
pub struct Ghosts<'a, const D: usize, T: Real = f64> {
    sys: &'a mut ParticleSystem<D, T>,
}

impl<const D: usize, T: Real> Ghosts<'_, D, T> {
    /// Read access to the fluid (and current ghosts).
    pub fn system(&self) -> &ParticleSystem<D, T> {
        self.sys
    }

    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.sys.ghost_count()
    }

    /// True when there are no ghosts.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Removes every ghost (keeping the arrays' capacity).
    pub fn clear(&mut self) {
        let n = self.sys.n_fluid;
        let s = &mut *self.sys;
        s.x.truncate(n);
        s.v.truncate(n);
        s.m.truncate(n);
        s.rho.truncate(n);
        s.e.truncate(n);
        s.p.truncate(n);
        s.h.truncate(n);
        s.ghost_origin.clear();
    }

    /// Keeps the first `k` ghosts, dropping the rest.
    pub fn truncate(&mut self, k: usize) {
        let n = self.sys.n_fluid + k;
        let s = &mut *self.sys;
        s.x.truncate(n);
        s.v.truncate(n);
        s.m.truncate(n);
        s.rho.truncate(n);
        s.e.truncate(n);
        s.p.truncate(n);
        s.h.truncate(n);
        s.ghost_origin.truncate(k);
    }

    /// Appends a ghost.
    pub fn push(&mut self, g: GhostParticle<D, T>, origin: GhostOrigin) {
        let s = &mut *self.sys;
        s.ghost_origin.push(origin);
        s.x.push(g.x);
        s.v.push(g.v);
        s.m.push(g.m);
        s.rho.push(g.rho);
        s.e.push(g.e);
        s.p.push(g.p);
        s.h.push(g.h);
    }

    /// Overwrites ghost `k` (counted from 0 among the ghosts).
    pub fn set(&mut self, k: usize, g: GhostParticle<D, T>) {
        let i = self.sys.n_fluid + k;
        let s = &mut *self.sys;
        s.x[i] = g.x;
        s.v[i] = g.v;
        s.m[i] = g.m;
        s.rho[i] = g.rho;
        s.e[i] = g.e;
        s.p[i] = g.p;
        s.h[i] = g.h;
    }

    /// Ghost `k`'s state.
    pub fn get(&self, k: usize) -> GhostParticle<D, T> {
        fluid_or_ghost(self.sys, self.sys.n_fluid + k)
    }
}

/// The state of any particle as a [`GhostParticle`] record.
pub(crate) fn fluid_or_ghost<const D: usize, T: Real>(s: &ParticleSystem<D, T>, i: usize) -> GhostParticle<D, T> {
    GhostParticle { x: s.x[i], v: s.v[i], m: s.m[i], rho: s.rho[i], e: s.e[i], p: s.p[i], h: s.h[i] }
}

impl<const D: usize, T: Real> ParticleSystem<D, T> {
    /// Fluid particle `i`'s full state as a record (used by boundary handlers
    /// to build mirror images).
    pub fn particle(&self, i: usize) -> GhostParticle<D, T> {
        fluid_or_ghost(self, i)
    }

    /// Positions of fluid particles, mutable, for boundary handlers that wrap
    /// periodic coordinates at the end of a step.
    pub fn fluid_positions_mut(&mut self) -> &mut [SVector<T, D>] {
        &mut self.x[..self.n_fluid]
    }
}

impl<const D: usize, T: Real> ParticleSystem<D, T> {
    /// Drops the ghosts and keeps the fluid particles whose `keep` is true,
    /// in order (a distributed run's particles leaving for other ranks).
    pub(crate) fn retain_fluid(&mut self, keep: &[bool]) {
        self.ghosts_mut().clear();
        retain_vec(&mut self.x, keep);
        retain_vec(&mut self.v, keep);
        retain_vec(&mut self.m, keep);
        retain_vec(&mut self.rho, keep);
        retain_vec(&mut self.e, keep);
        retain_vec(&mut self.p, keep);
        retain_vec(&mut self.h, keep);
        retain_vec(&mut self.id, keep);
        self.n_fluid = self.x.len();
    }

    /// Appends a fluid particle (arriving from another rank), after dropping
    /// the ghosts.
    pub(crate) fn push_fluid(&mut self, p: GhostParticle<D, T>, id: u64) {
        self.ghosts_mut().clear();
        self.x.push(p.x);
        self.v.push(p.v);
        self.m.push(p.m);
        self.rho.push(p.rho);
        self.e.push(p.e);
        self.p.push(p.p);
        self.h.push(p.h);
        self.id.push(id);
        self.n_fluid += 1;
    }
}

/// Keeps the entries of `v` whose flag is true.
pub(crate) fn retain_vec<A>(v: &mut Vec<A>, flags: &[bool]) {
    let mut it = flags.iter();
    v.retain(|_| *it.next().unwrap_or(&true));
}
