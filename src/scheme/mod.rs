//! Schemes: how a particle system's state becomes time derivatives.
//!
//! A [`Scheme`] turns the particles and their neighbour pairs into rates
//! $d\rho\_i/dt$, $dv\_i/dt$, $de\_i/dt$ for every fluid particle; the
//! [integrator](crate::integrator) owns time and calls it once per evaluation
//! (one per leapfrog step, two per SSP-RK2 step).
//!
//! Every scheme evaluates each unordered pair once and applies the result to
//! both particles (with opposite signs where the physics is antisymmetric),
//! so momentum and energy balance pair by pair; a pair with a ghost
//! particle updates only the fluid particle.
//!
//! # Implementations
//! - [`StandardSph`]: conventional SPH (eqs. 2.9 or 2.12, 2.14, 2.16), with
//!   optional Monaghan artificial viscosity: the paper's "standard SPH" and
//!   "SPH with artificial viscosity".
//! - [`ContactSph`]: the paper's contact SPH (eqs. 3.1 to 3.3), generic over
//!   kernel, Riemann solver and limiter.

mod contact;
pub(crate) mod pairs;
mod schedule;
mod standard;
mod weights;

pub(crate) use contact::image_slope;
pub use contact::{ContactSph, Reconstruction, VacuumTreatment};
pub use schedule::{Impulses, Schedule};
pub use standard::{ArtificialViscosity, SphForm, StandardSph};
pub use weights::Weights;

use crate::error::{ConfigError, StepError};
use crate::kernel::Kernel;
use crate::parallel::Execution;
use crate::particles::{Neighbours, ParticleSystem};
use crate::real::Real;
use nalgebra::SVector;
use pairs::PairLoop;
use std::ops::AddAssign;

/// How the density is obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DensityMode {
    /// Integrated from the continuity equation (eq. 2.12, or 3.1 in contact SPH).
    Continuity,
    /// Summed over the neighbours at every evaluation, $\rho\_i = \sum\_j m\_j W\_{ij}$ (eq. 2.9).
    Summation,
}

/// The time derivatives of one fluid particle, as a scheme accumulates them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates<const D: usize, T: Real = f64> {
    /// $d\rho/dt$ (used with [`DensityMode::Continuity`]).
    pub drho: T,
    /// $dv/dt$.
    pub dv: SVector<T, D>,
    /// $de/dt$, the specific internal energy's rate.
    pub de: T,
    /// The largest signal speed over the particle's pairs, for the CFL condition.
    pub signal: T,
}

impl<const D: usize, T: Real> Default for Rates<D, T> {
    fn default() -> Self {
        Self { drho: T::zero(), dv: SVector::zeros(), de: T::zero(), signal: T::zero() }
    }
}

impl<const D: usize, T: Real> Rates<D, T> {
    /// The rates times `w` (a time, for an impulse), without a signal speed.
    #[inline(always)]
    pub fn scaled(&self, w: T) -> Self {
        Self { drho: self.drho * w, dv: self.dv * w, de: self.de * w, signal: T::zero() }
    }
}

impl<const D: usize, T: Real> AddAssign for Rates<D, T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.drho += o.drho;
        self.dv += o.dv;
        self.de += o.de;
        if o.signal > self.signal {
            self.signal = o.signal;
        }
    }
}

/// A way of computing time derivatives from the particles.
pub trait Scheme<const D: usize, T: Real = f64> {
    /// The smoothing kernel.
    type Kernel: Kernel<D, T>;

    /// The kernel (the integrator needs its support for the neighbour search).
    fn kernel(&self) -> &Self::Kernel;

    /// How densities are obtained.
    fn density(&self) -> DensityMode;

    /// A short description for reports, such as `contact/weno5-ad`.
    fn name(&self) -> String;

    /// Checks the scheme's parts before a run (the integrator calls it): a
    /// part that does not work in `D` dimensions is
    /// [`ConfigError::Unsupported`].
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Fills `out` (one entry per fluid particle) with the rates of the
    /// current state. Densities (summed, if the scheme sums them), pressures,
    /// ghosts and `nbrs` are up to date when this is called. `time` is only
    /// for error reports.
    fn rates(
        &mut self,
        sys: &ParticleSystem<D, T>,
        nbrs: &Neighbours<T>,
        exec: Execution,
        time: f64,
        out: &mut [Rates<D, T>],
    ) -> Result<(), StepError>;

    /// [`rates`](Scheme::rates), with `share` called on the per-particle
    /// slopes (`fields` gradients per particle, fluid then ghosts) once they
    /// are reconstructed and before any pair reads them: a distributed run
    /// completes there the slopes of its copies of other ranks' particles
    /// ([`BoundaryHandler::share_slopes`](crate::BoundaryHandler::share_slopes)).
    ///
    /// The default calls [`rates`](Scheme::rates) and never `share`: right
    /// for a scheme whose pair terms read no slopes. A scheme that
    /// reconstructs with slopes must call `share`, or a distributed run
    /// would give other ranks' particles none.
    fn rates_sharing(
        &mut self,
        sys: &ParticleSystem<D, T>,
        nbrs: &Neighbours<T>,
        exec: Execution,
        time: f64,
        out: &mut [Rates<D, T>],
        share: &mut SlopeShare<'_, D, T>,
    ) -> Result<(), StepError> {
        let _ = share;
        self.rates(sys, nbrs, exec, time, out)
    }

    /// Whether the scheme implements [`scheduled_rates`](Scheme::scheduled_rates),
    /// which individual time steps need.
    fn supports_individual_steps(&self) -> bool {
        false
    }

    /// The rates and weighted pair terms of one evaluation with individual
    /// time steps: like [`rates`](Scheme::rates), but only the pairs with an
    /// active particle are evaluated, and each pair's two contributions go
    /// to both particles as [`Impulses::weighted`] with the pair's
    /// [`Schedule::weights`]. `out` holds one entry per fluid particle.
    ///
    /// The default refuses ([`StepError::Unsupported`]); a scheme that
    /// implements it says so in
    /// [`supports_individual_steps`](Scheme::supports_individual_steps).
    fn scheduled_rates(
        &mut self,
        sys: &ParticleSystem<D, T>,
        nbrs: &Neighbours<T>,
        exec: Execution,
        schedule: &Schedule<'_>,
        out: &mut [Impulses<D, T>],
    ) -> Result<(), StepError> {
        let _ = (sys, nbrs, exec, out);
        Err(StepError::Unsupported { what: "individual time steps with this scheme", time: schedule.time })
    }
}

/// What [`Scheme::rates_sharing`] calls on the reconstructed slopes:
/// `(system, fields per particle, slopes of every particle)`.
pub type SlopeShare<'a, const D: usize, T> =
    dyn FnMut(&ParticleSystem<D, T>, usize, &mut [SVector<T, D>]) -> Result<(), StepError> + 'a;

/// Density by summation (eq. 2.9), $\rho\_i = \sum\_j m\_j W(r\_{ij}, h\_{ij})$,
/// the particle's own term $m\_i W(0, h\_i)$ included. Writes the fluid
/// densities into `rho`.
pub(crate) fn summation_density<const D: usize, T: Real, K: Kernel<D, T>>(
    kernel: &K,
    sys: &ParticleSystem<D, T>,
    nbrs: &Neighbours<T>,
    exec: Execution,
    work: &mut PairLoop<T>,
    rho: &mut [T],
) -> Result<(), StepError> {
    let all = sys.all();
    work.run(
        exec,
        nbrs,
        rho,
        |i| all.m[i] * kernel.w(T::zero(), all.h[i]),
        |pr| Ok((all.m[pr.j] * pr.w, all.m[pr.i] * pr.w)),
    )
}

/// `x` bounded to the closed interval between `a` and `b`, in either order.
#[inline(always)]
pub(crate) fn bounded<T: Real>(x: T, a: T, b: T) -> T {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}
