//! Gradients fitted over the neighbours, and the multi-dimensional limiters
//! built on them: the limited gradient and minmod per axis.

use super::{Limiter, Scratch, Stencil, minmod};
use crate::error::ConfigError;
use crate::parallel::{CHUNK, for_each_chunk_mut};
use crate::particles::Pair;
use crate::real::{Real, lit};
use crate::scheme::pairs::PairLoop;
use nalgebra::{SMatrix, SVector};
use std::ops::AddAssign;

/// Fields fitted together; more are done in groups of this many (the
/// contact scheme reconstructs $2 + D \le 5$).
const GROUP: usize = 5;

/// A limited least-squares gradient (for any dimension): the fitted
/// gradient $g\_i$ of each field (see "The fit" below), scaled by the
/// largest $\phi\_i \in \[0, 1\]$ that keeps the value it gives at every contact
/// point within the range of the particle and its neighbours (the bound of
/// Barth and Jespersen 1989):
/// $$\phi\_i = \min\_j \phi\_{ij}, \quad
/// \phi\_{ij} = \begin{cases}
///   \min\big(1, (f^{\max}\_i - f\_i)/\delta\_{ij}\big) & \delta\_{ij} > 0,\\\\
///   \min\big(1, (f^{\min}\_i - f\_i)/\delta\_{ij}\big) & \delta\_{ij} \< 0,\\\\
///   1 & \delta\_{ij} = 0,
/// \end{cases}
/// \qquad \delta\_{ij} = g\_i \cdot (x\_{A\_{ij}} - x\_i),$$
/// $f^{\min}\_i$, $f^{\max}\_i$ the smallest and largest value over $i$ and its
/// neighbours, $A\_{ij}$ the pair's contact point. The reconstruction then
/// makes no new extremum at any contact point, and is exact for linear
/// fields (where no bound is active). This is the reconstruction of the
/// meshless Godunov codes (GIZMO's MFM, SWIFT's GIZMO schemes, GSPH codes),
/// fed here to eqs. 3.1 to 3.3 unchanged. In 1D it is the same fit over the
/// kernel's neighbours (not the paper's line limiters).
///
/// # The fit
/// For particle $i$ with neighbours $j$, $\Delta\_{ij} = x\_j - x\_i$,
/// $r\_{ij} = |\Delta\_{ij}|$, $F\_{ij} = \partial W/\partial r\\,(r\_{ij}, h\_{ij})$
/// and the weights $w\_{ij} = V\_j |F\_{ij}| / r\_{ij}$ ($V = m/\rho$), the
/// gradient $g\_i$ of a field $f$ minimises
/// $\sum\_j w\_{ij} (f\_j - f\_i - g\_i \cdot \Delta\_{ij})^2$:
/// $$g\_i = M\_i^{-1} \sum\_j w\_{ij} (f\_j - f\_i)\\, \Delta\_{ij}, \qquad
///   M\_i = \sum\_j w\_{ij}\\, \Delta\_{ij} \Delta\_{ij}^T .$$
/// It is exact for linear fields on any arrangement whose neighbours span
/// the $D$ dimensions (then $M\_i$ is invertible), and it is the corrected SPH
/// gradient: $w\_{ij} \Delta\_{ij} = V\_j \nabla\_j W\_{ij}$, so $M\_i$ is the
/// correction matrix of the kernel gradient and $g\_i$ the first-order
/// consistent SPH gradient. A particle whose neighbours do not span every
/// axis (a single row) gets $M\_i$ regularised by $10^{-8}$ of its mean
/// eigenvalue: no slope along the missing axis, the others exact to
/// $10^{-8}$.
///
/// Each pair adds to both particles in one evaluation ($w\_{ji} \Delta\_{ji}
/// \Delta\_{ji}^T$ and $w\_{ji}(f\_i - f\_j)\Delta\_{ji} = w\_{ji}(f\_j - f\_i)\Delta\_{ij}$),
/// as every pair loop of the crate does.
///
/// Cost: two pair passes besides the scheme's (the fit and the bound), and a
/// $D \times D$ inverse per particle.
///
/// # Reference
/// T. J. Barth, D. C. Jespersen, *The design and application of upwind
/// schemes on unstructured meshes*, AIAA paper 89-0366 (1989).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LimitedGradient;

impl<const D: usize, T: Real> Limiter<D, T> for LimitedGradient {
    fn name(&self) -> &'static str {
        "gradient"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }

    fn slopes(
        &self,
        stencil: &Stencil<'_, D, T>,
        fields: usize,
        values: &[T],
        slopes: &mut [SVector<T, D>],
        scratch: &mut Scratch<D, T>,
    ) {
        let b = &mut scratch.gradient;
        for first in (0..fields).step_by(GROUP) {
            let group = Group { first, len: GROUP.min(fields - first), fields };
            b.fit(stencil, group, values, slopes);
            b.bound(stencil, group, values, slopes);
        }
    }
}

/// Which fields a pass handles: `len` of them from `first`, of `fields` per particle.
#[derive(Clone, Copy, Debug)]
struct Group {
    first: usize,
    len: usize,
    fields: usize,
}

impl Group {
    /// Field `k` of the group of particle `i` in `values`.
    #[inline(always)]
    fn at<T: Copy>(&self, values: &[T], i: usize, k: usize) -> T {
        values[i * self.fields + self.first + k]
    }

    #[inline(always)]
    fn slot(&self, i: usize, k: usize) -> usize {
        i * self.fields + self.first + k
    }
}

/// One particle's sums over its pairs: the moment matrix, the right-hand
/// sides of the fit, and each field's range.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FitSums<const D: usize, T: Real> {
    m: SMatrix<T, D, D>,
    b: [SVector<T, D>; GROUP],
    lo: [T; GROUP],
    hi: [T; GROUP],
}

impl<const D: usize, T: Real> AddAssign for FitSums<D, T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.m += o.m;
        for k in 0..GROUP {
            self.b[k] += o.b[k];
            self.lo[k] = self.lo[k].min(o.lo[k]);
            self.hi[k] = self.hi[k].max(o.hi[k]);
        }
    }
}

impl<const D: usize, T: Real> FitSums<D, T> {
    /// Nothing summed yet; the range starts as the particle's own value.
    fn own(own: [T; GROUP]) -> Self {
        Self { m: SMatrix::zeros(), b: [SVector::zeros(); GROUP], lo: own, hi: own }
    }
}

/// The nearest neighbour on each side of each axis, within the cone of
/// half-angle 45 degrees about it: `(r^2, tie, index)`, compared by `r^2`,
/// then by `tie` (the index, or with sums in key order the key, so that the
/// choice on a lattice does not depend on the storage order).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Nearest<const D: usize, T: Real> {
    r2: [[T; 2]; D],
    tie: [[u64; 2]; D],
    index: [[u32; 2]; D],
}

impl<const D: usize, T: Real> Nearest<D, T> {
    fn none() -> Self {
        Self {
            r2: [[T::max_value().unwrap_or(lit(f64::MAX)); 2]; D],
            tie: [[u64::MAX; 2]; D],
            index: [[u32::MAX; 2]; D],
        }
    }

    /// Offers neighbour `j` (tie-break `tie`) at `delta` (from the particle
    /// to `j`, `r2 = |delta|^2`).
    #[inline(always)]
    fn offer(&mut self, delta: &SVector<T, D>, r2: T, j: u32, tie: u64) {
        let two = lit::<T>(2.0);
        for k in 0..D {
            if two * delta[k] * delta[k] >= r2 {
                let side = usize::from(delta[k] < T::zero());
                self.keep(k, side, r2, tie, j);
            }
        }
    }

    #[inline(always)]
    fn keep(&mut self, k: usize, side: usize, r2: T, tie: u64, j: u32) {
        if r2 < self.r2[k][side] || (r2 == self.r2[k][side] && tie < self.tie[k][side]) {
            self.r2[k][side] = r2;
            self.tie[k][side] = tie;
            self.index[k][side] = j;
        }
    }
}

impl<const D: usize, T: Real> AddAssign for Nearest<D, T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        for k in 0..D {
            for side in 0..2 {
                self.keep(k, side, o.r2[k][side], o.tie[k][side], o.index[k][side]);
            }
        }
    }
}

/// The fit's sums together with the nearest neighbours per axis (minmod).
#[derive(Clone, Copy, Debug)]
pub(crate) struct AxisSums<const D: usize, T: Real> {
    fit: FitSums<D, T>,
    near: Nearest<D, T>,
}

impl<const D: usize, T: Real> AddAssign for AxisSums<D, T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.fit += o.fit;
        self.near += o.near;
    }
}

/// The smallest bound $\phi$ of each field over a particle's pairs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct MinPhi<T: Real>([T; GROUP]);

impl<T: Real> AddAssign for MinPhi<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        for k in 0..GROUP {
            self.0[k] = self.0[k].min(o.0[k]);
        }
    }
}

/// The buffers of the multi-dimensional limiters, kept in [`Scratch`].
#[derive(Clone, Debug)]
pub(crate) struct Buffers<const D: usize, T: Real> {
    fit: Vec<FitSums<D, T>>,
    fit_loop: PairLoop<FitSums<D, T>>,
    axis: Vec<AxisSums<D, T>>,
    axis_loop: PairLoop<AxisSums<D, T>>,
    phi: Vec<MinPhi<T>>,
    phi_loop: PairLoop<MinPhi<T>>,
}

impl<const D: usize, T: Real> Default for Buffers<D, T> {
    fn default() -> Self {
        Self {
            fit: Vec::new(),
            fit_loop: PairLoop::default(),
            axis: Vec::new(),
            axis_loop: PairLoop::default(),
            phi: Vec::new(),
            phi_loop: PairLoop::default(),
        }
    }
}

/// A pair's geometry: $\Delta\_{ij}$, $r^2$, and the fit weights
/// $(w\_{ij}, w\_{ji})$ of eq. (the module docs).
#[inline(always)]
fn geometry<const D: usize, T: Real>(stencil: &Stencil<'_, D, T>, pr: &Pair<T>) -> (SVector<T, D>, T, T, T) {
    let delta = stencil.positions[pr.j] - stencil.positions[pr.i];
    let r2 = delta.norm_squared();
    let over_r = pr.dw.abs() / r2.sqrt();
    (delta, r2, stencil.volumes[pr.j] * over_r, stencil.volumes[pr.i] * over_r)
}

/// The fit's contributions of one pair to $i$ and to $j$.
#[inline(always)]
fn fit_pair<const D: usize, T: Real>(
    group: Group,
    values: &[T],
    pr: &Pair<T>,
    delta: &SVector<T, D>,
    (w_i, w_j): (T, T),
) -> (FitSums<D, T>, FitSums<D, T>) {
    let outer = delta * delta.transpose();
    let (mut fi, mut fj) = ([T::zero(); GROUP], [T::zero(); GROUP]);
    for k in 0..group.len {
        fi[k] = group.at(values, pr.i, k);
        fj[k] = group.at(values, pr.j, k);
    }
    let mut to_i = FitSums::own(fj);
    let mut to_j = FitSums::own(fi);
    to_i.m = outer * w_i;
    to_j.m = outer * w_j;
    for k in 0..group.len {
        let df = fj[k] - fi[k];
        to_i.b[k] = delta * (w_i * df);
        to_j.b[k] = delta * (w_j * df);
    }
    (to_i, to_j)
}

/// Runs a pair loop whose contributions cannot fail, over the pairs with a
/// particle whose slopes are needed ([`Stencil::is_needed`]).
fn accumulate<C, I, P, const D: usize, T: Real>(
    looper: &mut PairLoop<C>,
    stencil: &Stencil<'_, D, T>,
    out: &mut [C],
    init: I,
    pair: P,
) where
    C: Copy + AddAssign + Send + Sync,
    I: Fn(usize) -> C + Sync,
    P: Fn(&Pair<T>) -> (C, C) + Sync,
{
    let (exec, nbrs) = (stencil.execution, stencil.neighbours);
    let all = stencil.needed.is_none();
    // One loop for both cases (the pair function inlines into it); the
    // pair function is infallible, so the loop's only error path is unused.
    let _ = looper.run_some(exec, nbrs, out, init, |pr| {
        Ok((all || stencil.is_needed(pr.i) || stencil.is_needed(pr.j)).then(|| pair(pr)))
    });
}

/// $M^{-1}$ of a symmetric positive semi-definite $D \times D$ moment matrix,
/// by cofactors, regularised by $10^{-8}$ of its mean eigenvalue when it is
/// (nearly) singular.
pub(crate) fn moment_inverse<const D: usize, T: Real>(m: &SMatrix<T, D, D>) -> SMatrix<T, D, D> {
    let trace = m.trace();
    if !(trace > T::zero()) {
        return SMatrix::zeros();
    }
    let mean = trace / lit::<T>(D as f64);
    let det = determinant(m);
    let well = det > lit::<T>(1e-10) * crate::dim::pow_d::<T, D>(mean);
    let a = if well { *m } else { m + SMatrix::<T, D, D>::identity() * (lit::<T>(1e-8) * mean) };
    let det = if well { det } else { determinant(&a) };
    let inv_det = T::one() / det;
    let mut out = SMatrix::<T, D, D>::zeros();
    match D {
        1 => out[(0, 0)] = inv_det,
        2 => {
            out[(0, 0)] = a[(1, 1)] * inv_det;
            out[(1, 1)] = a[(0, 0)] * inv_det;
            out[(0, 1)] = -a[(0, 1)] * inv_det;
            out[(1, 0)] = -a[(1, 0)] * inv_det;
        }
        _ => {
            for r in 0..3 {
                for c in 0..3 {
                    // The cofactor of (c, r): the inverse is the adjugate over the determinant.
                    let (r1, r2) = ((c + 1) % 3, (c + 2) % 3);
                    let (c1, c2) = ((r + 1) % 3, (r + 2) % 3);
                    out[(r, c)] = (a[(r1, c1)] * a[(r2, c2)] - a[(r1, c2)] * a[(r2, c1)]) * inv_det;
                }
            }
        }
    }
    out
}

fn determinant<const D: usize, T: Real>(a: &SMatrix<T, D, D>) -> T {
    match D {
        1 => a[(0, 0)],
        2 => a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)],
        _ => {
            a[(0, 0)] * (a[(1, 1)] * a[(2, 2)] - a[(1, 2)] * a[(2, 1)])
                - a[(0, 1)] * (a[(1, 0)] * a[(2, 2)] - a[(1, 2)] * a[(2, 0)])
                + a[(0, 2)] * (a[(1, 0)] * a[(2, 1)] - a[(1, 1)] * a[(2, 0)])
        }
    }
}

impl<const D: usize, T: Real> Buffers<D, T> {
    /// The unlimited fitted gradients of the group's fields into `slopes`
    /// (fluid particles), and each field's range into `self.fit`.
    fn fit(&mut self, stencil: &Stencil<'_, D, T>, group: Group, values: &[T], slopes: &mut [SVector<T, D>]) {
        let n = stencil.n_fluid;
        self.fit.resize(n, FitSums::own([T::zero(); GROUP]));
        let own = |i: usize| {
            let mut f = [T::zero(); GROUP];
            for (k, slot) in f.iter_mut().enumerate().take(group.len) {
                *slot = group.at(values, i, k);
            }
            FitSums::own(f)
        };
        accumulate(&mut self.fit_loop, stencil, &mut self.fit, own, |pr| {
            let (delta, _, w_i, w_j) = geometry(stencil, pr);
            fit_pair(group, values, pr, &delta, (w_i, w_j))
        });
        let sums = &self.fit;
        for_each_chunk_mut(stencil.execution, &mut slopes[..n * group.fields], CHUNK * group.fields, |start, out| {
            let first = start / group.fields;
            for (k, row) in out.chunks_mut(group.fields).enumerate() {
                let s = &sums[first + k];
                let inv = moment_inverse(&s.m);
                for f in 0..group.len {
                    row[group.first + f] = inv * s.b[f];
                }
            }
        });
    }

    /// Scales each fitted gradient by Barth and Jespersen's $\phi\_i$.
    fn bound(&mut self, stencil: &Stencil<'_, D, T>, group: Group, values: &[T], slopes: &mut [SVector<T, D>]) {
        let n = stencil.n_fluid;
        self.phi.resize(n, MinPhi([T::one(); GROUP]));
        let (fit, radii) = (&self.fit, stencil.radii);
        let grads: &[SVector<T, D>] = slopes;
        accumulate(
            &mut self.phi_loop,
            stencil,
            &mut self.phi,
            |_| MinPhi([T::one(); GROUP]),
            |pr| {
                let (i, j) = (pr.i, pr.j);
                let delta = stencil.positions[j] - stencil.positions[i];
                let share_i = radii[i] / (radii[i] + radii[j]);
                let (to_a_i, to_a_j) = (delta * share_i, delta * (share_i - T::one()));
                let (mut pi, mut pj) = ([T::one(); GROUP], [T::one(); GROUP]);
                // Either side may be a ghost (with sums in key order the
                // pair comes in either orientation): only fluid sides are bounded.
                for k in 0..group.len {
                    if i < n {
                        let fi = group.at(values, i, k);
                        let g = grads[group.slot(i, k)];
                        let rounding = rounding_of(&g, &to_a_i);
                        pi[k] = barth_jespersen(g.dot(&to_a_i), fit[i].lo[k] - fi, fit[i].hi[k] - fi, rounding);
                    }
                    if j < n {
                        let fj = group.at(values, j, k);
                        let g = grads[group.slot(j, k)];
                        let rounding = rounding_of(&g, &to_a_j);
                        pj[k] = barth_jespersen(g.dot(&to_a_j), fit[j].lo[k] - fj, fit[j].hi[k] - fj, rounding);
                    }
                }
                (MinPhi(pi), MinPhi(pj))
            },
        );
        let phi = &self.phi;
        for_each_chunk_mut(stencil.execution, &mut slopes[..n * group.fields], CHUNK * group.fields, |start, out| {
            let first = start / group.fields;
            for (k, row) in out.chunks_mut(group.fields).enumerate() {
                for f in 0..group.len {
                    row[group.first + f] *= phi[first + k].0[f];
                }
            }
        });
    }

    /// Minmod per axis (see [`Minmod`](super::Minmod)): the fit, the nearest
    /// neighbour on each side of each axis, and the limited derivatives.
    pub(crate) fn axis_minmod(
        &mut self,
        stencil: &Stencil<'_, D, T>,
        fields: usize,
        values: &[T],
        slopes: &mut [SVector<T, D>],
    ) {
        for first in (0..fields).step_by(GROUP) {
            let group = Group { first, len: GROUP.min(fields - first), fields };
            self.axis_pass(stencil, group, values, slopes);
        }
    }

    fn axis_pass(&mut self, stencil: &Stencil<'_, D, T>, group: Group, values: &[T], slopes: &mut [SVector<T, D>]) {
        let n = stencil.n_fluid;
        let empty = AxisSums { fit: FitSums::own([T::zero(); GROUP]), near: Nearest::none() };
        self.axis.resize(n, empty);
        let own = |i: usize| {
            let mut f = [T::zero(); GROUP];
            for (k, slot) in f.iter_mut().enumerate().take(group.len) {
                *slot = group.at(values, i, k);
            }
            AxisSums { fit: FitSums::own(f), near: Nearest::none() }
        };
        let keys = stencil.neighbours.keyed().map(|o| &o.keys[..]);
        let tie = |j: usize| keys.map_or(j as u64, |k| k[j]);
        accumulate(&mut self.axis_loop, stencil, &mut self.axis, own, |pr| {
            let (delta, r2, w_i, w_j) = geometry(stencil, pr);
            let (fit_i, fit_j) = fit_pair(group, values, pr, &delta, (w_i, w_j));
            let (mut near_i, mut near_j) = (Nearest::none(), Nearest::none());
            near_i.offer(&delta, r2, pr.j as u32, tie(pr.j));
            near_j.offer(&(-delta), r2, pr.i as u32, tie(pr.i));
            (AxisSums { fit: fit_i, near: near_i }, AxisSums { fit: fit_j, near: near_j })
        });
        let (sums, x) = (&self.axis, stencil.positions);
        for_each_chunk_mut(stencil.execution, &mut slopes[..n * group.fields], CHUNK * group.fields, |start, out| {
            let first = start / group.fields;
            for (k, row) in out.chunks_mut(group.fields).enumerate() {
                let i = first + k;
                let s = &sums[i];
                let inv = moment_inverse(&s.fit.m);
                for f in 0..group.len {
                    let g = inv * s.fit.b[f];
                    let fi = group.at(values, i, f);
                    let mut limited = SVector::<T, D>::zeros();
                    for axis in 0..D {
                        let [up, down] = s.near.index[axis];
                        if up == u32::MAX || down == u32::MAX {
                            continue;
                        }
                        // The one-sided divided difference along the axis, with the
                        // fitted gradient's part across it taken out.
                        let along = |j: u32| {
                            let j = j as usize;
                            let d = x[j] - x[i];
                            let across = g.dot(&d) - g[axis] * d[axis];
                            (group.at(values, j, f) - fi - across) / d[axis]
                        };
                        limited[axis] = minmod(along(up), along(down));
                    }
                    row[group.first + f] = limited;
                }
            }
        });
    }
}

/// How far $\delta\_{ij} = g\_i \cdot (x\_A - x\_i)$ may pass the bound and
/// still count as on it: $10^3 \epsilon |g\_i| |x\_A - x\_i|$ ($\epsilon$ the
/// scalar's machine epsilon: $2 \cdot 10^{-13}$ in `f64`). The fit is exact
/// for linear fields only to rounding, and at a particle whose value is the
/// extreme of its neighbourhood (an edge of the cloud) a $\delta$ that should
/// be zero comes out as $\pm 10^{-17}$: without the allowance that rounding
/// alone would set $\phi = 0$ and flatten a linear field there.
#[inline(always)]
fn rounding_of<const D: usize, T: Real>(g: &SVector<T, D>, to_a: &SVector<T, D>) -> T {
    lit::<T>(1e3) * T::default_epsilon() * g.norm() * to_a.norm()
}

/// Barth and Jespersen's $\phi$ for an extrapolated change `delta` and the
/// allowed range `[lo, hi]` of the change (`lo <= 0 <= hi`), a change
/// within `rounding` of the range counting as inside it.
#[inline(always)]
fn barth_jespersen<T: Real>(delta: T, lo: T, hi: T, rounding: T) -> T {
    if delta - hi > rounding {
        hi / delta
    } else if lo - delta > rounding {
        lo / delta
    } else {
        T::one()
    }
}
