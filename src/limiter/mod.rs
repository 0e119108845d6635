//! Limiters: the slope reconstruction of contact SPH (section 3.3 of the paper).
//!
//! A [`Limiter`] gives each particle $s$ a limited slope $\delta f / \Delta s$
//! of every reconstructed field (density, pressure, velocity). The scheme
//! then extrapolates each particle of a pair $(i, j)$ to their contact point
//! $A\_{ij}$ by the Taylor expansion of eqs. 3.7 and 3.8,
//! $$f\_L = f\_i + \frac{\delta f\_i}{\Delta s\_i} \cdot (x\_A - x\_i), \qquad
//!   f\_R = f\_j + \frac{\delta f\_j}{\Delta s\_j} \cdot (x\_A - x\_j),$$
//! and solves the Riemann problem between $f\_L$ and $f\_R$.
//!
//! # Conventions (1D)
//! - The particles are taken in order of position, $s - 1$, $s$, $s + 1$
//!   being neighbours on the line (not the pair partner).
//! - The interface $x\_{s+1/2}$ between $s$ and $s + 1$ is their contact point:
//!   it divides the segment in proportion to the particles' radii $m/(2\rho)$,
//!   so on a uniform, equal-mass line it is the midpoint.
//!   $\Delta s = x\_{s+1/2} - x\_{s-1/2}$ is the particle's extent.
//! - All differences are divided differences, so the limiters are correct on
//!   unequal spacing (the paper's T41 and T43 have a 4:1 jump); on uniform
//!   spacing each formula is the paper's. See each implementation.
//! - WENO interface values follow the paper's superscripts (eqs. 3.11,
//!   3.12): $f^+\_{s+1/2}$ is the value at $x\_{s+1/2}$ seen from particle $s$
//!   (its stencil centred on $s$), $f^-\_{s+1/2}$ the value seen from $s + 1$.
//!   This is the reverse of the usual WENO notation.
//! - The ends of the line (no neighbour on one side) get zero slope.
//!
//! # Cost when off
//! [`NoLimiter`] has `NEEDS_SLOPES = false`: the scheme then computes no
//! slopes at all, uses each particle's own state in every pair, and prepares
//! each particle's Riemann-solver data once per evaluation instead of once
//! per pair.
//!
//! # More dimensions
//! The trait takes a [`Stencil`], a view of the particles (positions,
//! radii, volumes, smoothing lengths) and of their neighbour pairs, besides
//! the 1D line. In $D > 1$:
//! - [`Minmod`] limits each axis's derivative by the minmod of the one-sided
//!   differences to the nearest neighbour on each side along the axis
//!   (eqs. 3.14, 3.15; see its docs for the divided difference chosen);
//! - [`LimitedGradient`] fits a gradient that is exact for linear fields on
//!   any arrangement and scales it so that no contact point sees a new
//!   extremum (Barth and Jespersen's bound), as the meshless Godunov codes do;
//! - the WENO limiters are 1D only: in $D > 1$ they are refused by
//!   [`Limiter::validate`] (`docs/method.md` has the multi-dimensional form
//!   measured against the limited gradient).
//!
//! A limiter fills the slopes of the fluid particles; the scheme gives each
//! ghost its source's slopes, mirrored as the ghost is
//! ([`GhostOrigin`](crate::particles::GhostOrigin)).
//!
//! # Implementations
//! - [`NoLimiter`]: first order (the paper's "contact SPH without limiter").
//! - [`Minmod`]: limiter 1, eq. 3.9.
//! - [`Weno5Minmod`]: limiter 2, eq. 3.10.
//! - [`AntiDiffusiveWeno`]: limiter 3, eqs. 3.11 to 3.13.
//! - [`LimitedGradient`]: a least-squares gradient with Barth and
//!   Jespersen's bound, for any dimension.

mod anti_diffusive_weno;
mod gradient;
mod minmod;
mod weno;
mod weno5_minmod;

pub use anti_diffusive_weno::AntiDiffusiveWeno;
pub use gradient::LimitedGradient;
pub use minmod::Minmod;
pub use weno::weno5_interface;
pub use weno5_minmod::Weno5Minmod;

use crate::error::ConfigError;
use crate::parallel::{CHUNK, Execution, for_each_chunk_mut, for_each_zip_mut};
use crate::particles::Neighbours;
use crate::real::Real;
use nalgebra::SVector;

/// $\mathrm{minmod}(a, b)$: the argument of smaller magnitude if both have
/// the same sign, else zero.
#[inline(always)]
pub fn minmod<T: Real>(a: T, b: T) -> T {
    if a * b <= T::zero() {
        T::zero()
    } else if a.abs() < b.abs() {
        a
    } else {
        b
    }
}

/// Three-argument minmod: the argument of smallest magnitude if all three have
/// the same sign, else zero.
#[inline(always)]
pub fn minmod3<T: Real>(a: T, b: T, c: T) -> T {
    minmod(a, minmod(b, c))
}

/// What a limiter sees of the particles: every particle (the fluid first,
/// then the ghosts) and the interacting pairs.
///
/// Built with [`Stencil::new`] (and [`Stencil::with_line`] in 1D); new
/// fields may be added, so it cannot be built as a literal.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct Stencil<'a, const D: usize, T: Real = f64> {
    /// Positions of all particles (fluid and ghosts).
    pub positions: &'a [SVector<T, D>],
    /// Radii of all particles, which place each pair's contact point: the
    /// radius of the $D$-ball of the particle's volume ($m/(2\rho)$ in 1D).
    pub radii: &'a [T],
    /// Volumes $m/\rho$ of all particles.
    pub volumes: &'a [T],
    /// Smoothing lengths of all particles.
    pub smoothing_lengths: &'a [T],
    /// The number of fluid particles (the first `n_fluid`); the rest are ghosts.
    pub n_fluid: usize,
    /// The interacting pairs.
    pub neighbours: &'a Neighbours<T>,
    /// In 1D: the particles in order of position, and their interfaces.
    pub line: Option<Line<'a, T>>,
    /// Whether the limiter may use several threads (results must not depend on it).
    pub execution: Execution,
    /// The fluid particles whose slopes are read (`None`: all of them). With
    /// individual time steps only the active particles and their
    /// neighbours are; a limiter may skip the others' slopes (their values
    /// are then unspecified) but must give the needed ones exactly as if all
    /// were.
    pub needed: Option<&'a [bool]>,
}

impl<'a, const D: usize, T: Real> Stencil<'a, D, T> {
    /// A stencil without a line. Every slice has one entry per particle
    /// (fluid then ghosts); `n_fluid` counts the fluid.
    pub fn new(
        positions: &'a [SVector<T, D>],
        radii: &'a [T],
        volumes: &'a [T],
        smoothing_lengths: &'a [T],
        n_fluid: usize,
        neighbours: &'a Neighbours<T>,
        execution: Execution,
    ) -> Self {
        Self { positions, radii, volumes, smoothing_lengths, n_fluid, neighbours, line: None, execution, needed: None }
    }

    /// The same stencil asking only for the slopes of the fluid particles
    /// marked in `needed` (one entry per fluid particle).
    pub fn with_needed(self, needed: Option<&'a [bool]>) -> Self {
        Self { needed, ..self }
    }

    /// Whether particle `i`'s slopes are read (a ghost's never are: its
    /// slopes are its source's).
    #[inline(always)]
    pub fn is_needed(&self, i: usize) -> bool {
        match self.needed {
            None => i < self.n_fluid,
            Some(mask) => i < self.n_fluid && mask[i],
        }
    }

    /// The same stencil with a line (or none).
    pub fn with_line(self, line: Option<Line<'a, T>>) -> Self {
        Self { line, ..self }
    }
}

/// The particles of a 1D system in order of position.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct Line<'a, T: Real = f64> {
    /// Particle indices in order of position.
    pub order: &'a [u32],
    /// Positions in that order.
    pub x: &'a [T],
    /// Interface positions: `faces[s]` is $x\_{s+1/2}$, between `x[s]` and `x[s + 1]`.
    pub faces: &'a [T],
}

impl<'a, T: Real> Line<'a, T> {
    /// A line of `order.len()` points; `x` has as many entries and `faces`
    /// one fewer.
    pub fn new(order: &'a [u32], x: &'a [T], faces: &'a [T]) -> Self {
        Self { order, x, faces }
    }
}

/// Reusable buffers a limiter may use, lent by the scheme so that a step
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct Scratch<const D: usize = 1, T: Real = f64> {
    /// Values in line order.
    values: Vec<T>,
    /// Slopes in line order.
    line_slopes: Vec<T>,
    /// Anything else.
    extra: Vec<T>,
    /// Buffers of the pieces of a parallel line.
    pieces: Vec<Piece<T>>,
    /// The multi-dimensional limiters' pair sums.
    pub(crate) gradient: gradient::Buffers<D, T>,
}

/// One piece of a line limited in parallel.
#[derive(Clone, Debug)]
struct Piece<T: Real> {
    slopes: Vec<T>,
    extra: Vec<T>,
}

impl<T: Real> Default for Piece<T> {
    fn default() -> Self {
        Self { slopes: Vec::new(), extra: Vec::new() }
    }
}

impl<const D: usize, T: Real> Default for Scratch<D, T> {
    fn default() -> Self {
        Self {
            values: Vec::new(),
            line_slopes: Vec::new(),
            extra: Vec::new(),
            pieces: Vec::new(),
            gradient: gradient::Buffers::default(),
        }
    }
}

impl<const D: usize, T: Real> Scratch<D, T> {
    /// A buffer for a limiter of one's own (kept between steps, so it
    /// allocates only while it grows).
    pub fn buffer(&mut self) -> &mut Vec<T> {
        &mut self.extra
    }
}

/// A slope limiter for reconstruction in `D` dimensions.
pub trait Limiter<const D: usize, T: Real = f64>: Copy + Send + Sync + std::fmt::Debug {
    /// False for a limiter that reconstructs nothing (first order): the
    /// scheme then skips the slope pass entirely.
    const NEEDS_SLOPES: bool = true;

    /// A short name for reports.
    fn name(&self) -> &'static str;

    /// Whether the limiter works in `D` dimensions (and with its
    /// parameters): a scheme refuses a limiter that does not, with
    /// [`ConfigError::Unsupported`].
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Computes the slopes of `fields` fields for every fluid particle (it
    /// may fill the ghosts' too; the scheme then sets those from their
    /// sources). `values` holds `fields` values per particle, fluid and
    /// ghosts (particle-major: `values[i * fields + k]`); `slopes` receives
    /// the gradients in the same layout.
    fn slopes(
        &self,
        stencil: &Stencil<'_, D, T>,
        fields: usize,
        values: &[T],
        slopes: &mut [SVector<T, D>],
        scratch: &mut Scratch<D, T>,
    );
}

/// A limiter on the particles of a line, in order of position: the form of
/// the paper's three limiters. Wrap one in [`OnLine`] to use it as a
/// [`Limiter<1>`](Limiter).
pub trait LineLimiter<T: Real = f64>: Copy + Send + Sync + std::fmt::Debug {
    /// A short name for reports.
    fn name(&self) -> &'static str;

    /// Slopes $\delta f\_s / \Delta s$ for every point of `line`. `values`
    /// holds `fields` values per point in line order; `slopes` receives the
    /// slopes in the same layout. `extra` is a reusable buffer.
    fn line_slopes(&self, line: &Line<'_, T>, fields: usize, values: &[T], slopes: &mut [T], extra: &mut Vec<T>);

    /// How many points on each side a point's slope depends on (3 for the
    /// WENO5 limiters, 1 for minmod). Parallel runs cut the line into
    /// overlapping pieces this wide at each cut, so that every slope comes
    /// out bitwise as on the whole line; a distributed run's halo holds
    /// three points beyond each end of a rank's domain, so a limiter that
    /// reaches further gives slopes there that differ from one process's.
    const REACH: usize = 3;
}

/// Runs a [`LineLimiter`] as a [`Limiter<1>`](Limiter): gathers each field in
/// order of position, computes the slopes on the line, and scatters them back.
/// Without a line (never the case in 1D) the slopes are zero.
pub fn line_limiter_slopes<const D: usize, T: Real, L: LineLimiter<T>>(
    limiter: &L,
    stencil: &Stencil<'_, D, T>,
    fields: usize,
    values: &[T],
    slopes: &mut [SVector<T, D>],
    scratch: &mut Scratch<D, T>,
) {
    let Some(line) = stencil.line else {
        slopes.iter_mut().for_each(|s| *s = SVector::zeros());
        return;
    };
    let n = line.order.len();
    // The values in line order, gathered in chunks on all threads.
    scratch.values.resize(n * fields, T::zero());
    for_each_chunk_mut(stencil.execution, &mut scratch.values, CHUNK * fields, |start, out| {
        let first = start / fields;
        for (s, row) in out.chunks_mut(fields).enumerate() {
            let i = line.order[first + s] as usize;
            row.copy_from_slice(&values[i * fields..(i + 1) * fields]);
        }
    });
    scratch.line_slopes.clear();
    scratch.line_slopes.resize(n * fields, T::zero());
    let pieces = n.div_ceil(CHUNK);
    if stencil.execution == Execution::Serial || pieces < 2 {
        limiter.line_slopes(&line, fields, &scratch.values, &mut scratch.line_slopes, &mut scratch.extra);
    } else {
        // Pieces of CHUNK points, each computed on a sub-line that overlaps its
        // neighbours by more than the limiter's reach (its first and last points
        // are not the piece's, so their end treatment never matters).
        let halo = L::REACH + 1;
        scratch.pieces.resize_with(pieces, Piece::default);
        let values = &scratch.values;
        for_each_zip_mut(
            Execution::Parallel,
            &mut scratch.line_slopes,
            CHUNK * fields,
            &mut scratch.pieces,
            |k, out, piece| {
                let lo = k * CHUNK;
                let hi = (lo + CHUNK).min(n);
                let (a, b) = (lo.saturating_sub(halo), (hi + halo).min(n));
                let sub = Line { order: &line.order[a..b], x: &line.x[a..b], faces: &line.faces[a..b - 1] };
                piece.slopes.clear();
                piece.slopes.resize((b - a) * fields, T::zero());
                limiter.line_slopes(&sub, fields, &values[a * fields..b * fields], &mut piece.slopes, &mut piece.extra);
                out.copy_from_slice(&piece.slopes[(lo - a) * fields..(hi - a) * fields]);
            },
        );
    }
    let line_slopes = &scratch.line_slopes;
    let ranks = stencil.neighbours.ranks();
    if line.order.as_ptr() == stencil.neighbours.sorted_order().as_ptr() && ranks.len() * fields == slopes.len() {
        // The line is the neighbour search's sorted order (the contact
        // scheme's case), whose inverse the search keeps: gather each
        // particle's slopes from its rank, in chunks on all threads. Any
        // other line (`Line` is public) is scattered by its own order.
        for_each_chunk_mut(stencil.execution, slopes, CHUNK * fields, |start, out| {
            let first = start / fields;
            for (k, row) in out.chunks_mut(fields).enumerate() {
                let s = ranks[first + k] as usize;
                for (f, slot) in row.iter_mut().enumerate() {
                    *slot = along_x(line_slopes[s * fields + f]);
                }
            }
        });
    } else {
        for (s, &i) in line.order.iter().enumerate() {
            let i = i as usize;
            for k in 0..fields {
                slopes[i * fields + k] = along_x(line_slopes[s * fields + k]);
            }
        }
    }
}

/// The slope `d` along the line, as a vector (the line is the $x$ axis).
#[inline(always)]
fn along_x<const D: usize, T: Real>(d: T) -> SVector<T, D> {
    let mut v = SVector::zeros();
    v[0] = d;
    v
}

/// Makes any [`LineLimiter`] a [`Limiter<1>`](Limiter): the way to plug a
/// line limiter of one's own into [`ContactSph`](crate::ContactSph).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OnLine<L>(pub L);

impl<T: Real, L: LineLimiter<T>> Limiter<1, T> for OnLine<L> {
    fn name(&self) -> &'static str {
        self.0.name()
    }

    fn slopes(
        &self,
        stencil: &Stencil<'_, 1, T>,
        fields: usize,
        values: &[T],
        slopes: &mut [SVector<T, 1>],
        scratch: &mut Scratch<1, T>,
    ) {
        line_limiter_slopes(&self.0, stencil, fields, values, slopes, scratch)
    }
}

/// The paper's limiters 2 and 3 are line limiters: 1D limiters directly,
/// refused in more dimensions (see the module docs).
macro_rules! line_limiters {
    ($($l:ty),*) => {$(
        impl<const D: usize, T: Real> Limiter<D, T> for $l {
            fn name(&self) -> &'static str {
                LineLimiter::<T>::name(self)
            }

            fn validate(&self) -> Result<(), ConfigError> {
                if D == 1 {
                    Ok(())
                } else {
                    Err(ConfigError::Unsupported { what: LineLimiter::<T>::name(self), dim: D })
                }
            }

            fn slopes(
                &self,
                stencil: &Stencil<'_, D, T>,
                fields: usize,
                values: &[T],
                slopes: &mut [SVector<T, D>],
                scratch: &mut Scratch<D, T>,
            ) {
                line_limiter_slopes(self, stencil, fields, values, slopes, scratch)
            }
        }
    )*};
}

line_limiters!(Weno5Minmod, AntiDiffusiveWeno);

/// First order: no reconstruction, each particle's own state in every pair
/// (the paper's "contact SPH without limiter"). Zero-sized, and the slope
/// pass is compiled out (`NEEDS_SLOPES = false`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoLimiter;

impl<const D: usize, T: Real> Limiter<D, T> for NoLimiter {
    const NEEDS_SLOPES: bool = false;

    fn name(&self) -> &'static str {
        "none"
    }

    fn slopes(&self, _: &Stencil<'_, D, T>, _: usize, _: &[T], slopes: &mut [SVector<T, D>], _: &mut Scratch<D, T>) {
        slopes.iter_mut().for_each(|s| *s = SVector::zeros());
    }
}

/// Divided difference $(f\_b - f\_a) / (x\_b - x\_a)$ of field `k` between line points `a` and `b`.
#[inline(always)]
pub(crate) fn divided<T: Real>(line: &Line<'_, T>, fields: usize, values: &[T], a: usize, b: usize, k: usize) -> T {
    (values[b * fields + k] - values[a * fields + k]) / (line.x[b] - line.x[a])
}
