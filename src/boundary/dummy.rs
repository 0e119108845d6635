//! Dummy particles: fixed rows beyond the ends, holding the initial state.

use super::BoundaryHandler;
use crate::error::{ConfigError, StepError};
use crate::particles::{GhostParticle, ParticleSystem, SmoothingLength, adaptive_h};
use crate::real::{Real, lit, to_f64};
use nalgebra::SVector;

/// The paper's boundary (its abstract and section 4): "several lines of dummy
/// particles placed outside the walls, assigned according to the initial
/// configuration". In 1D, rows of fixed particles beyond each end of
/// $[a, b]$, continuing the spacing of the fluid's end particle
/// ($\Delta x = m/\rho$) with its mass, state and smoothing length.
///
/// The number of rows follows from the kernel's support $k$: enough that the
/// end particle's support, allowing its smoothing length to grow by half, is
/// filled, $\lceil 1.5\, k h / \Delta x \rceil$. A fixed number can be asked
/// for with [`DummyParticles::with_rows`]; too few for the support is an
/// error, as is a fluid particle outside $[a, b]$.
///
/// Dummy particles never change after $t = 0$: they keep the density right
/// at the ends (no particle deficiency in sums and gradients) and act like
/// the undisturbed gas beyond them, which is right for a shock tube until a
/// wave reaches its end. Rows whose end state moves ($u \ne 0$) move with it,
/// $x(t) = x(0) + u t$, as that gas would: rows held still would let the end
/// particles run into them (inflow) or away from them (outflow). The paper's
/// tests start at rest at both ends, where the rows stand still.
#[derive(Clone, Debug, PartialEq)]
pub struct DummyParticles<T: Real = f64> {
    a: T,
    b: T,
    rows: Option<usize>,
    /// The fluid particle whose state each ghost holds (the end it continues).
    sources: Vec<usize>,
    /// Each ghost's position at $t = 0$.
    start: Vec<T>,
    /// Whether any row moves.
    moving: bool,
}

impl<T: Real> DummyParticles<T> {
    /// Dummy rows beyond both ends of the domain $[a, b]$.
    pub fn new(a: T, b: T) -> Result<Self, ConfigError> {
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(ConfigError::InvalidBoundary {
                reason: format!("domain [{}, {}] is not a finite interval", to_f64(a), to_f64(b)),
            });
        }
        Ok(Self { a, b, rows: None, sources: Vec::new(), start: Vec::new(), moving: false })
    }

    /// Asks for exactly `rows` rows at each end.
    pub fn with_rows(mut self, rows: usize) -> Self {
        self.rows = Some(rows);
        self
    }
}

/// The rows needed so that `h` grown by half, times the support, is filled at spacing `dx`.
pub(crate) fn rows_needed<T: Real>(support: T, h: T, dx: T) -> usize {
    let need = to_f64(lit::<T>(1.5) * support * h / dx).ceil();
    need.max(1.0) as usize
}

/// The fluid particles with the smallest and largest coordinate.
pub(crate) fn end_particles<T: Real>(sys: &ParticleSystem<1, T>) -> (usize, usize) {
    let x = sys.positions();
    let mut lo = 0;
    let mut hi = 0;
    for i in 1..x.len() {
        if x[i][0] < x[lo][0] {
            lo = i;
        }
        if x[i][0] > x[hi][0] {
            hi = i;
        }
    }
    (lo, hi)
}

/// Checks that every fluid particle lies in `[a, b]`.
pub(crate) fn check_inside<T: Real>(sys: &ParticleSystem<1, T>, a: T, b: T) -> Result<(), ConfigError> {
    let (lo, hi) = end_particles(sys);
    let (xl, xh) = (sys.positions()[lo][0], sys.positions()[hi][0]);
    if xl < a || xh > b {
        return Err(ConfigError::InvalidBoundary {
            reason: format!(
                "the fluid spans [{}, {}], beyond the walls at {} and {}",
                to_f64(xl),
                to_f64(xh),
                to_f64(a),
                to_f64(b)
            ),
        });
    }
    Ok(())
}

impl<T: Real> BoundaryHandler<1, T> for DummyParticles<T> {
    fn name(&self) -> &'static str {
        "dummy"
    }

    fn init(&mut self, sys: &mut ParticleSystem<1, T>, support: T) -> Result<(), ConfigError> {
        check_inside(sys, self.a, self.b)?;
        let (lo, hi) = end_particles(sys);
        let mut ghosts = Vec::new();
        self.sources.clear();
        self.start.clear();
        self.moving = false;
        for (end, wall, dir) in [(lo, self.a, -T::one()), (hi, self.b, T::one())] {
            let g = sys.particle(end);
            let dx = g.m / g.rho;
            let need = rows_needed(support, g.h, dx);
            let rows = match self.rows {
                Some(r) if r < need => {
                    return Err(ConfigError::InvalidBoundary {
                        reason: format!(
                            "{r} dummy rows do not fill the kernel support at x = {} ({need} needed for h = {}, spacing {})",
                            to_f64(wall),
                            to_f64(g.h),
                            to_f64(dx)
                        ),
                    });
                }
                Some(r) => r,
                None => need,
            };
            // Continue the end particle's spacing beyond the wall.
            for k in 0..rows {
                let x = g.x[0] + dir * dx * lit::<T>((k + 1) as f64);
                ghosts.push(GhostParticle { x: SVector::<T, 1>::new(x), ..g });
                self.sources.push(end);
                self.start.push(x);
            }
            self.moving |= g.v[0] != T::zero();
        }
        let mut gm = sys.ghosts_mut();
        gm.clear();
        for g in ghosts {
            gm.push(g);
        }
        Ok(())
    }

    #[inline]
    fn update_positions(&mut self, sys: &mut ParticleSystem<1, T>, time: f64) -> Result<(), StepError> {
        if self.moving {
            let t = lit::<T>(time);
            let mut ghosts = sys.ghosts_mut();
            for (k, &x0) in self.start.iter().enumerate() {
                let g = ghosts.get(k);
                ghosts.set(k, GhostParticle { x: SVector::<T, 1>::new(x0 + g.v[0] * t), ..g });
            }
        }
        Ok(())
    }

    /// At $t = 0$ the rows take their end particle's state as the integrator
    /// starts from it (with summation density, the summed density and the
    /// internal energy that keeps the given pressure), and the smoothing
    /// length the system's rule gives for that density, which is what the end
    /// particle itself takes from the next density update on: so the rows
    /// continue the fluid exactly. Afterwards they never change.
    fn update_states(&mut self, sys: &mut ParticleSystem<1, T>, time: f64) -> Result<(), StepError> {
        if time == 0.0 {
            let rule = sys.smoothing_rule();
            let mut ghosts = sys.ghosts_mut();
            for (k, &end) in self.sources.iter().enumerate() {
                let x = ghosts.get(k).x;
                let g = ghosts.system().particle(end);
                let h = match rule {
                    SmoothingLength::Adaptive { eta } => adaptive_h::<T, 1>(eta, g.m, g.rho),
                    SmoothingLength::Fixed => g.h,
                };
                ghosts.set(k, GhostParticle { x, h, ..g });
            }
        }
        Ok(())
    }
}
