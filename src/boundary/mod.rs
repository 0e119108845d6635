//! Boundaries: the ghost particles a scheme sees beyond the fluid's edges.
//!
//! A [`BoundaryHandler`] places ghost particles (after the fluid in the
//! [`ParticleSystem`]) and keeps them up to date. Ghosts take part in density
//! sums, reconstruction and Riemann pairs as neighbours of the fluid, but are
//! never integrated: a pair of a fluid particle and a ghost updates only the
//! fluid particle. Each ghost records where it comes from
//! ([`GhostOrigin`](crate::particles::GhostOrigin)), so a reconstruction can
//! give it its source's slopes, transformed as the ghost is.
//!
//! The integrator calls, in order, at every evaluation:
//! [`update_positions`](BoundaryHandler::update_positions) (before the
//! neighbour search), then [`update_states`](BoundaryHandler::update_states)
//! (once the fluid densities and pressures are known); and after every full
//! step [`end_step`](BoundaryHandler::end_step).
//!
//! # Boundaries in any dimension
//! Every boundary acts on the axis-aligned faces of a box, each axis on its
//! own: open, periodic ([`Periodic`]), closed by reflecting walls
//! ([`ReflectingWall`], mirror particles, a wall may move along its normal)
//! or by the paper's dummy particles ([`DummyParticles`], fixed particles
//! holding the initial state). [`BoxBoundary`] composes them, one rule per
//! axis (a tube with walls at its ends and periodic across, say). Where
//! faces meet, at edges and corners, the images compose too: a particle near
//! two faces has an image across each and one across both (the mirror of a
//! mirror, the periodic image of a mirror image), so every fluid particle
//! sees a full neighbourhood.
//!
//! Which particles get an image: particle $j$ at distance $d\_j$ from a face
//! can only pair with a fluid particle $i$ through that face if
//! $d\_j + d\_i \< k (h\_i + h\_j)/2$, with $k$ the kernel's support. The handler
//! takes $H$, the largest $h\_i$ of the fluid within $k \max h$ of the face,
//! and images $j$ when $d\_j \< k (h\_j + H)/2$: every image that can interact,
//! and, where $h$ is small near the faces (a blast wave in a periodic box),
//! not the slab that the largest $h$ anywhere would ask for.
//!
//! # Cost when off
//! [`NoBoundary`] is zero-sized and has `ACTIVE = false`: the integrator
//! skips every boundary call at compile time.

pub(crate) mod domain;
mod dummy;
mod periodic;
mod wall;

pub use crate::error::{BoundaryError, Face};
pub use domain::BoxBoundary;
pub use dummy::DummyParticles;
pub use periodic::Periodic;
pub use wall::{ReflectingWall, Wall};

use crate::particles::ParticleSystem;
use crate::real::Real;
use nalgebra::SVector;

/// Supplies and updates the ghost particles near a domain's edges.
pub trait BoundaryHandler<const D: usize, T: Real = f64> {
    /// False only for a handler that does nothing; the integrator then never calls it.
    const ACTIVE: bool = true;

    /// A short name for reports.
    fn name(&self) -> &'static str;

    /// Checks the configuration against the fluid and creates the ghosts of
    /// the initial state. `support` is the kernel's support radius in units of
    /// $h$ (ghosts must fill it).
    fn init(&mut self, sys: &mut ParticleSystem<D, T>, support: T) -> Result<(), BoundaryError>;

    /// Moves the ghosts with the fluid (before each neighbour search), at
    /// time `time`.
    fn update_positions(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError>;

    /// Sets the ghosts' states from the fluid's (after densities and pressures are known).
    fn update_states(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError>;

    /// After a full time step (periodic axes wrap positions here).
    fn end_step(&mut self, _sys: &mut ParticleSystem<D, T>) {}

    /// Completes the ghosts' slopes after the scheme's reconstruction:
    /// `slopes` holds `fields` gradients per particle, fluid then ghosts,
    /// with the fluid's and the images' filled. A distributed run's halo
    /// fills those of its copies of other ranks' particles here; a local
    /// boundary has nothing to do.
    fn share_slopes(
        &mut self,
        _sys: &ParticleSystem<D, T>,
        _fields: usize,
        _slopes: &mut [SVector<T, D>],
    ) -> Result<(), BoundaryError> {
        Ok(())
    }

    /// The time step all parts of the run take, given this part's `dt`: `dt`
    /// itself, or in a distributed run the smallest over the ranks.
    fn agree_time_step(&mut self, dt: f64) -> Result<f64, BoundaryError> {
        Ok(dt)
    }
}

/// A boundary chosen at run time (a command-line flag): an enum that is
/// itself a [`BoundaryHandler`]. The dispatch is once per evaluation, never
/// per pair. For a scene with no boundary, [`NoBoundary`] is cheaper still:
/// it compiles the boundary stage out.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyBoundary<const D: usize = 1, T: Real = f64> {
    /// Free ends.
    None,
    /// Any composition of periodic axes, walls and dummy particles.
    Box(BoxBoundary<D, T>),
}

impl<const D: usize, T: Real, B: Into<BoxBoundary<D, T>>> From<B> for AnyBoundary<D, T> {
    fn from(b: B) -> Self {
        AnyBoundary::Box(b.into())
    }
}

impl<const D: usize, T: Real> BoundaryHandler<D, T> for AnyBoundary<D, T> {
    fn name(&self) -> &'static str {
        match self {
            AnyBoundary::None => "none",
            AnyBoundary::Box(b) => b.name(),
        }
    }

    fn init(&mut self, sys: &mut ParticleSystem<D, T>, support: T) -> Result<(), BoundaryError> {
        match self {
            AnyBoundary::None => Ok(()),
            AnyBoundary::Box(b) => b.init(sys, support),
        }
    }

    fn update_positions(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError> {
        match self {
            AnyBoundary::None => Ok(()),
            AnyBoundary::Box(b) => b.update_positions(sys, time),
        }
    }

    fn update_states(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError> {
        match self {
            AnyBoundary::None => Ok(()),
            AnyBoundary::Box(b) => b.update_states(sys, time),
        }
    }

    fn end_step(&mut self, sys: &mut ParticleSystem<D, T>) {
        if let AnyBoundary::Box(b) = self {
            b.end_step(sys)
        }
    }
}

/// No boundary: free ends. Zero-sized; every call compiles to nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoBoundary;

impl<const D: usize, T: Real> BoundaryHandler<D, T> for NoBoundary {
    const ACTIVE: bool = false;

    fn name(&self) -> &'static str {
        "none"
    }

    #[inline(always)]
    fn init(&mut self, _: &mut ParticleSystem<D, T>, _: T) -> Result<(), BoundaryError> {
        Ok(())
    }

    #[inline(always)]
    fn update_positions(&mut self, _: &mut ParticleSystem<D, T>, _: f64) -> Result<(), BoundaryError> {
        Ok(())
    }

    #[inline(always)]
    fn update_states(&mut self, _: &mut ParticleSystem<D, T>, _: f64) -> Result<(), BoundaryError> {
        Ok(())
    }
}

/// The named boundaries are [`BoxBoundary`]s built one way: each converts
/// into one (to compose with others) and is a handler through it.
macro_rules! box_boundary_newtype {
    ($($name:ident),*) => {$(
        impl<const D: usize, T: Real> From<$name<D, T>> for BoxBoundary<D, T> {
            fn from(b: $name<D, T>) -> Self {
                b.0
            }
        }

        impl<const D: usize, T: Real> $name<D, T> {
            /// Composes this boundary with another acting on other axes.
            pub fn and(self, other: impl Into<BoxBoundary<D, T>>) -> Result<BoxBoundary<D, T>, BoundaryError> {
                self.0.and(other)
            }
        }

        impl<const D: usize, T: Real> BoundaryHandler<D, T> for $name<D, T> {
            fn name(&self) -> &'static str {
                self.0.name()
            }

            fn init(&mut self, sys: &mut ParticleSystem<D, T>, support: T) -> Result<(), BoundaryError> {
                self.0.init(sys, support)
            }

            fn update_positions(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError> {
                self.0.update_positions(sys, time)
            }

            fn update_states(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError> {
                self.0.update_states(sys, time)
            }

            fn end_step(&mut self, sys: &mut ParticleSystem<D, T>) {
                self.0.end_step(sys)
            }
        }
    )*};
}

box_boundary_newtype!(Periodic, ReflectingWall, DummyParticles);
