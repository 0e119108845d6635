//! Contact SPH: the scheme of Zhang, Tian, Kuo and Chen (2013).

use super::pairs::PairLoop;
use super::{DensityMode, Impulses, Rates, Schedule, Scheme, SlopeShare, Weights, bounded};
use crate::dim::{particle_radius, separation};
use crate::error::{ConfigError, StepError};
use crate::gas::IdealGas;
use crate::kernel::{Kernel, Quintic};
use crate::limiter::{Limiter, Line, NoLimiter, Scratch, Stencil};
use crate::parallel::{CHUNK, Execution, for_each_chunk_mut, for_each_chunk_pair_mut, for_each_chunk_triple_mut};
use crate::particles::{GhostOrigin, Neighbours, Pair, ParticleSystem};
use crate::real::{Real, lit};
use crate::riemann::{ExactRiemannSolver, RiemannError, RiemannSolver, vacuum_contact};
use nalgebra::SVector;
use std::marker::PhantomData;

/// Contact SPH (section 3 of the paper): conventional SPH with the particle
/// pressures and velocities replaced by the contact solution of a Riemann
/// problem between each pair of interacting particles.
///
/// For a pair $(i, j)$, with $\hat e\_{ij} = (x\_j - x\_i)/r\_{ij}$,
/// $v^R\_i = v\_i \cdot \hat e\_{ij}$ and $F\_{ij} = \partial W/\partial r\\,(r\_{ij}, h\_{ij}) \le 0$
/// (the paper's $W\'\_{ij}/h$):
/// $$\frac{d\rho\_i}{dt} = 2\rho\_i \sum\_j \frac{m\_j}{\rho\_j} (v^\*\_{ij} - v^R\_i) F\_{ij} \quad (3.1)$$
/// $$\frac{dv\_i}{dt} = 2 \sum\_j \frac{m\_j}{\rho\_i\rho\_j} (p^\*\_{ij} - \lambda p\_i)\\, \hat e\_{ij} F\_{ij} \quad (3.2)$$
/// $$\frac{de\_i}{dt} = 2 \sum\_j \frac{m\_j (\mu\_1 p^\*\_{ij} + \mu\_2 p\_i)}{\rho\_i\rho\_j} (v^\*\_{ij} - v^R\_i) F\_{ij} \quad (3.3)$$
/// (3.2 written with $\nabla\_i W\_{ij} = -\hat e\_{ij} F\_{ij}$).
///
/// $p^\*\_{ij}$, $v^\*\_{ij}$ solve the Riemann problem on the axis $\hat e\_{ij}$
/// whose left state is $i$'s and right state $j$'s, reconstructed to the
/// contact point $A\_{ij}$ by the [`Limiter`]; one solve serves both particles
/// ($p^\*\_{ji} = p^\*\_{ij}$, $v^\*\_{ji} = -v^\*\_{ij}$).
///
/// # The contact point and reconstruction
/// $A\_{ij}$ divides the segment from $i$ to $j$ in proportion to the particle
/// radii, $x\_A = x\_i + (x\_j - x\_i)\\, R\_i/(R\_i + R\_j)$, with $R = m/(2\rho)$ in 1D
/// (the radius of the $D$-ball of volume $m/\rho$ in general). Each side's
/// density, pressure and normal velocity is the Taylor expansion (eq. 3.8) of
/// its particle towards $A\_{ij}$, then bounded to the interval between the two
/// particles' values, by default more tightly to the interval between its
/// particle's value and the pair's linear interpolant at $A\_{ij}$ (how far and
/// how bounded: [`Reconstruction`]): the reconstruction never makes a new
/// extremum between the pair, and density and pressure stay positive by
/// construction, so the solver never sees an unphysical state. For linear
/// data the bounds are inactive. Bounded states can still separate
/// faster than their rarefactions fill the gap: such a pair is solved again
/// from the particles' own states, and what then still generates vacuum is
/// handled as [`VacuumTreatment`] says.
///
/// # Cost of what is off
/// With [`NoLimiter`] no slopes are computed and each particle's
/// Riemann-solver data ([`RiemannSolver::prepare`]) is computed once per
/// evaluation rather than per pair. Only $p^\*$ and $v^\*$ are asked of the
/// solver, never the star densities.
///
/// # References
/// X. Zhang, H. Tian, L. Kuo, W. Chen, *A contact SPH method with high-order
/// limiters for simulation of inviscid compressible flows*, Commun. Comput.
/// Phys. 14 (2013) 425-442: eqs. 3.1 to 3.3, 3.7, 3.8.
#[derive(Clone, Debug)]
pub struct ContactSph<
    const D: usize,
    T: Real = f64,
    L = NoLimiter,
    K = Quintic,
    R: RiemannSolver<T> = ExactRiemannSolver<T>,
> {
    kernel: K,
    solver: R,
    limiter: L,
    weights: Weights<T>,
    density: DensityMode,
    reconstruction: Reconstruction,
    vacuum: VacuumTreatment,
    work: ContactWork<D, T, R::Side>,
}

/// How far each particle's Taylor expansion (eq. 3.8) reaches towards the
/// contact point $A\_{ij}$ of a pair, and how the result is bounded.
///
/// Eq. 3.7 holds on the particle's own extent, $(x\_{s-1/2}, x\_{s+1/2})$, while
/// $A\_{ij}$ of a distant partner lies beyond it. Every reading bounds each side
/// to the interval between the two particles' values, so it makes no new
/// extremum between the pair. Measured on the paper's scenes and Toro's tests
/// (`docs/method.md`, section 1): [`Monotone`](Reconstruction::Monotone) has
/// the lowest errors and oscillations on the shock tubes (T41, T42, Toro 1
/// and 2), [`ContactPoint`](Reconstruction::ContactPoint) the lowest errors
/// on the blast waves (T44, T45: 3 to 11 % below `Monotone`) and is the only
/// second-order reading on smooth flow.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Reconstruction {
    /// All the way to $A\_{ij}$, each side then bounded between its particle's
    /// value and the pair's linear interpolant at $A\_{ij}$,
    /// $q\_i + \frac{R\_i}{R\_i + R\_j}(q\_j - q\_i)$. The two intervals meet there,
    /// so the reconstructed states keep the order of the particles' values:
    /// the Riemann jump keeps its sign and is never larger than the
    /// particles' jump, and a distant pair can never anti-diffuse. On linear
    /// data the bound is inactive; at a smooth extremum or strong curvature
    /// it clips, so the scheme is first order on smooth flow, as with
    /// [`OwnExtent`](Reconstruction::OwnExtent), though at least as accurate
    /// (a third of its error on a coarse sound wave, the same on a fine one).
    /// T42, limiter 2: L1(rho) 1.84e-3 against 2.46e-3 with `OwnExtent` and
    /// 2.65e-3 with `ContactPoint`, at the lowest total variation of the three.
    #[default]
    Monotone,
    /// All the way to $A\_{ij}$, bounded by the two particles' values only:
    /// the jump vanishes to second order on smooth data for every pair, and
    /// the scheme converges at second order on a smooth sound wave (given
    /// enough neighbours for the kernel sums, $\eta \gtrsim 2$), at the price
    /// of more ringing at discontinuities (T41's density total variation
    /// 1.08 to 1.15 times the exact one against 1.05 with `Monotone`).
    ContactPoint,
    /// To $A\_{ij}$, but at most the particle's radius: for a distant partner
    /// the state at the edge of the particle's extent (eq. 3.7 read
    /// literally). The Riemann jump of a distant pair keeps a first-order
    /// part on smooth data, which damps oscillations; first order on smooth
    /// flow.
    OwnExtent,
}

impl Reconstruction {
    /// Every reading, in the order of the command-line tools' help.
    pub const ALL: [Reconstruction; 3] =
        [Reconstruction::Monotone, Reconstruction::ContactPoint, Reconstruction::OwnExtent];

    /// The command-line name: `monotone`, `contact-point`, `extent`.
    pub fn name(&self) -> &'static str {
        match self {
            Reconstruction::Monotone => "monotone",
            Reconstruction::ContactPoint => "contact-point",
            Reconstruction::OwnExtent => "extent",
        }
    }

    /// Parses a command-line name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.name() == s)
    }
}

/// What a pair does whose Riemann problem generates vacuum, i.e. whose
/// states separate faster than their rarefactions can fill the gap
/// (Toro, eq. 4.40, fails).
///
/// This happens in SPH even when the flow's own Riemann problem does not
/// generate vacuum: summation density smooths a density jump over the
/// kernel's support, so a particle next to a strong rarefaction can carry a
/// lower sound speed than the gas it samples. A reconstructed pair that
/// generates vacuum is first solved again from the particles' own states
/// (first order); only when those generate vacuum too does this choice apply.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum VacuumTreatment {
    /// Use the exact solution's vacuum (Toro, section 4.6): $p^\* = 0$, and for
    /// $v^\*$ the middle of the vacuum between the two fronts
    /// $u\_L + 2c\_L/(\gamma - 1)$ and $u\_R - 2c\_R/(\gamma - 1)$
    /// ([`vacuum_contact`](crate::riemann::vacuum_contact)). The pair then
    /// exerts no pressure on its particles, as two separated gases do not.
    #[default]
    Separate,
    /// Stop the step with [`StepError::Riemann`] naming the pair, the time
    /// and the vacuum condition.
    Refuse,
}

/// What the pair loop reads of one particle, in one record: a pair touches
/// two records instead of eight arrays.
#[derive(Clone, Copy, Debug)]
struct PairParticle<const D: usize, T: Real> {
    x: SVector<T, D>,
    v: SVector<T, D>,
    m: T,
    rho: T,
    p: T,
    inv_rho: T,
    sound: T,
    radius: T,
}

impl<const D: usize, T: Real> PairParticle<D, T> {
    /// A record to size the buffer with; every entry is overwritten before use.
    fn placeholder() -> Self {
        let z = T::zero();
        Self { x: SVector::zeros(), v: SVector::zeros(), m: z, rho: z, p: z, inv_rho: z, sound: z, radius: z }
    }
}

/// Per-evaluation buffers, kept between calls so that a step allocates nothing.
#[derive(Clone, Debug)]
struct ContactWork<const D: usize, T: Real, S> {
    radius: Vec<T>,
    particles: Vec<PairParticle<D, T>>,
    sides: Vec<S>,
    values: Vec<T>,
    slopes: Vec<SVector<T, D>>,
    line_x: Vec<T>,
    line_faces: Vec<T>,
    scratch: Scratch<D, T>,
    volumes: Vec<T>,
    pairs: PairLoop<Rates<D, T>>,
    scheduled: PairLoop<Impulses<D, T>>,
    /// Individual steps: the fluid particles in a scheduled pair (whose slopes are read).
    needed: Vec<Mark>,
    needed_mask: Vec<bool>,
    mark_loop: PairLoop<Mark>,
}

/// Whether a particle takes part in a scheduled pair.
#[derive(Clone, Copy, Debug, Default)]
struct Mark(bool);

// Marks combine by "or", the sum of this monoid.
#[allow(clippy::suspicious_op_assign_impl)]
impl std::ops::AddAssign for Mark {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.0 |= o.0;
    }
}

impl<const D: usize, T: Real, S> Default for ContactWork<D, T, S> {
    fn default() -> Self {
        Self {
            radius: Vec::new(),
            particles: Vec::new(),
            sides: Vec::new(),
            values: Vec::new(),
            slopes: Vec::new(),
            line_x: Vec::new(),
            line_faces: Vec::new(),
            scratch: Scratch::default(),
            volumes: Vec::new(),
            pairs: PairLoop::default(),
            scheduled: PairLoop::default(),
            needed: Vec::new(),
            needed_mask: Vec::new(),
            mark_loop: PairLoop::default(),
        }
    }
}

/// Number of reconstructed fields: density, pressure and the $D$ velocity components.
const fn field_count(d: usize) -> usize {
    2 + d
}
const RHO: usize = 0;
const P: usize = 1;
const V: usize = 2;

impl<const D: usize, T: Real, L, K, R: RiemannSolver<T>> ContactSph<D, T, L, K, R> {
    /// Contact SPH from its parts, with density by summation (eq. 2.9).
    ///
    /// Summation is the default because the paper's continuity equation 3.1
    /// is not consistent across shocks: it changes a particle's density at the
    /// contact velocity $v^\*$ while the particle moves at its own velocity, so
    /// density and particle spacing part ways in a shock. On T42 the plateau
    /// behind the shock converges to $\rho = 0.249$ (exact 0.2656) as $N$ goes
    /// from 600 to 2400; with summation it is 0.2656. See `docs/method.md`.
    pub fn new(kernel: K, solver: R, limiter: L, weights: Weights<T>) -> Result<Self, ConfigError> {
        weights.validate()?;
        Ok(Self {
            kernel,
            solver,
            limiter,
            weights,
            density: DensityMode::Summation,
            reconstruction: Reconstruction::default(),
            vacuum: VacuumTreatment::default(),
            work: ContactWork::default(),
        })
    }

    /// Chooses how density is obtained (eq. 3.1 or summation, eq. 2.9).
    pub fn with_density(mut self, density: DensityMode) -> Self {
        self.density = density;
        self
    }

    /// Chooses how far the reconstruction reaches.
    pub fn with_reconstruction(mut self, reconstruction: Reconstruction) -> Self {
        self.reconstruction = reconstruction;
        self
    }

    /// Chooses what a vacuum-generating pair does (default: separate).
    pub fn with_vacuum(mut self, vacuum: VacuumTreatment) -> Self {
        self.vacuum = vacuum;
        self
    }

    /// The weights.
    pub fn weights(&self) -> Weights<T> {
        self.weights
    }

    /// The Riemann solver.
    pub fn solver(&self) -> &R {
        &self.solver
    }

    /// The limiter.
    pub fn limiter(&self) -> &L {
        &self.limiter
    }
}

impl<const D: usize, T: Real> ContactSph<D, T> {
    /// Contact SPH with the defaults (quintic kernel, exact solver,
    /// conservative weights, summation density) and the limiter `limiter`:
    /// `ContactSph::<1>::with_limiter(Minmod)`. The other parts change with
    /// [`with_kernel`](ContactSph::with_kernel),
    /// [`with_solver`](ContactSph::with_solver) and
    /// [`with_weights`](ContactSph::with_weights).
    ///
    /// ```
    /// use contact_sph::{ContactSph, CubicSpline, Minmod, Scheme};
    ///
    /// let scheme = ContactSph::<2>::with_limiter(Minmod).with_kernel(CubicSpline);
    /// assert_eq!(scheme.name(), "contact/minmod");
    /// ```
    pub fn with_limiter<L>(limiter: L) -> ContactSph<D, T, L> {
        ContactSph::<D, T>::default().replace_limiter(limiter)
    }
}

impl<const D: usize, T: Real> Default for ContactSph<D, T> {
    /// First-order contact SPH: no limiter, quintic kernel, exact solver,
    /// conservative weights, summation density.
    fn default() -> Self {
        Self {
            kernel: Quintic,
            solver: ExactRiemannSolver::new(),
            limiter: NoLimiter,
            weights: Weights::default(),
            density: DensityMode::Summation,
            reconstruction: Reconstruction::default(),
            vacuum: VacuumTreatment::default(),
            work: ContactWork::default(),
        }
    }
}

impl<const D: usize, T: Real, L, K, R: RiemannSolver<T>> ContactSph<D, T, L, K, R> {
    /// The same scheme with another kernel.
    pub fn with_kernel<K2>(self, kernel: K2) -> ContactSph<D, T, L, K2, R> {
        let Self { solver, limiter, weights, density, reconstruction, vacuum, .. } = self;
        ContactSph { kernel, solver, limiter, weights, density, reconstruction, vacuum, work: ContactWork::default() }
    }

    /// The same scheme with another Riemann solver.
    pub fn with_solver<R2: RiemannSolver<T>>(self, solver: R2) -> ContactSph<D, T, L, K, R2> {
        let Self { kernel, limiter, weights, density, reconstruction, vacuum, .. } = self;
        ContactSph { kernel, solver, limiter, weights, density, reconstruction, vacuum, work: ContactWork::default() }
    }

    /// The same scheme with another limiter.
    pub fn replace_limiter<L2>(self, limiter: L2) -> ContactSph<D, T, L2, K, R> {
        let Self { kernel, solver, weights, density, reconstruction, vacuum, .. } = self;
        ContactSph { kernel, solver, limiter, weights, density, reconstruction, vacuum, work: ContactWork::default() }
    }

    /// The same scheme with the weights $\lambda, \mu\_1$ of eqs. 3.2 and 3.3
    /// (validated).
    pub fn with_weights(mut self, weights: Weights<T>) -> Result<Self, ConfigError> {
        weights.validate()?;
        self.weights = weights;
        Ok(self)
    }
}

impl<const D: usize, T: Real, L: Limiter<D, T>, K: Kernel<D, T>, R: RiemannSolver<T> + Sync> ContactSph<D, T, L, K, R> {
    /// Slopes of density, pressure and velocity for every particle (skipped
    /// entirely when the limiter needs none).
    fn reconstruct(&mut self, sys: &ParticleSystem<D, T>, nbrs: &Neighbours<T>, exec: Execution, only: bool) {
        let all = sys.all();
        let n_all = all.x.len();
        let nf = field_count(D);
        let w = &mut self.work;
        w.values.resize(n_all * nf, T::zero());
        for_each_chunk_mut(exec, &mut w.values, CHUNK * nf, |start, out| {
            let first = start / nf;
            for (k, row) in out.chunks_mut(nf).enumerate() {
                let i = first + k;
                row[RHO] = all.rho[i];
                row[P] = all.p[i];
                for d in 0..D {
                    row[V + d] = all.v[i][d];
                }
            }
        });
        w.slopes.clear();
        w.slopes.resize(n_all * nf, SVector::zeros());
        let line = if D == 1 {
            // Positions in line order and the faces between neighbours (each
            // at the contact point of the pair), in chunks on all threads.
            let order = nbrs.sorted_order();
            let radius = &w.radius;
            w.line_x.resize(order.len(), T::zero());
            for_each_chunk_mut(exec, &mut w.line_x, CHUNK, |start, out| {
                for (k, slot) in out.iter_mut().enumerate() {
                    *slot = all.x[order[start + k] as usize][0];
                }
            });
            let line_x = &w.line_x;
            w.line_faces.resize(order.len().saturating_sub(1), T::zero());
            for_each_chunk_mut(exec, &mut w.line_faces, CHUNK, |start, out| {
                for (k, slot) in out.iter_mut().enumerate() {
                    let s = start + k;
                    let (a, b) = (order[s] as usize, order[s + 1] as usize);
                    let share = radius[a] / (radius[a] + radius[b]);
                    *slot = line_x[s] + (line_x[s + 1] - line_x[s]) * share;
                }
            });
            Some(Line::new(order, &w.line_x, &w.line_faces))
        } else {
            None
        };
        w.volumes.resize(n_all, T::zero());
        for_each_chunk_mut(exec, &mut w.volumes, CHUNK, |start, out| {
            for (k, v) in out.iter_mut().enumerate() {
                *v = all.m[start + k] / all.rho[start + k];
            }
        });
        let needed = only.then_some(&w.needed_mask[..]);
        let stencil = Stencil::new(all.x, &w.radius, &w.volumes, all.h, sys.len(), nbrs, exec)
            .with_line(line)
            .with_needed(needed);
        self.limiter.slopes(&stencil, nf, &w.values, &mut w.slopes, &mut w.scratch);
        ghost_slopes::<D, T>(sys, nf, &mut w.slopes);
    }
}

impl<const D: usize, T: Real, L: Limiter<D, T>, K: Kernel<D, T>, R: RiemannSolver<T> + Sync> Scheme<D, T>
    for ContactSph<D, T, L, K, R>
{
    type Kernel = K;

    fn kernel(&self) -> &K {
        &self.kernel
    }

    fn density(&self) -> DensityMode {
        self.density
    }

    fn name(&self) -> String {
        format!("contact/{}", self.limiter.name())
    }

    fn validate(&self) -> Result<(), ConfigError> {
        self.weights.validate()?;
        self.limiter.validate()
    }

    fn rates(
        &mut self,
        sys: &ParticleSystem<D, T>,
        nbrs: &Neighbours<T>,
        exec: Execution,
        time: f64,
        out: &mut [Rates<D, T>],
    ) -> Result<(), StepError> {
        self.rates_sharing(sys, nbrs, exec, time, out, &mut |_, _, _| Ok(()))
    }

    fn rates_sharing(
        &mut self,
        sys: &ParticleSystem<D, T>,
        nbrs: &Neighbours<T>,
        exec: Execution,
        time: f64,
        out: &mut [Rates<D, T>],
        share: &mut SlopeShare<'_, D, T>,
    ) -> Result<(), StepError> {
        self.prepare_pairs(sys, nbrs, exec, None);
        if L::NEEDS_SLOPES {
            share(sys, field_count(D), &mut self.work.slopes)?;
        }
        let (terms, (pairs, _)) = self.pair_terms(sys, time);
        pairs.run(exec, nbrs, out, |i| terms.init(i), |pr| terms.pair(pr))
    }

    fn supports_individual_steps(&self) -> bool {
        true
    }

    fn scheduled_rates(
        &mut self,
        sys: &ParticleSystem<D, T>,
        nbrs: &Neighbours<T>,
        exec: Execution,
        schedule: &Schedule<'_>,
        out: &mut [Impulses<D, T>],
    ) -> Result<(), StepError> {
        self.prepare_pairs(sys, nbrs, exec, Some(schedule));
        let (terms, (_, pairs)) = self.pair_terms(sys, schedule.time);
        pairs.run_some(
            exec,
            nbrs,
            out,
            |i| Impulses::from_rate(terms.init(i)),
            |pr| match schedule.weights::<T>(pr.i, pr.j) {
                None => Ok(None),
                Some(w) => {
                    let (ci, cj) = terms.pair(pr)?;
                    Ok(Some((Impulses::weighted(ci, w), Impulses::weighted(cj, w))))
                }
            },
        )
    }
}

impl<const D: usize, T: Real, L: Limiter<D, T>, K: Kernel<D, T>, R: RiemannSolver<T> + Sync> ContactSph<D, T, L, K, R> {
    /// The per-particle records of the pair loop (and, without slopes, the
    /// solver's sides), in one pass in chunks on all threads like the pair
    /// loop (a pass on one thread would cap the threaded speed-up); then the
    /// slopes, if the limiter needs them (with a `schedule`, only those of
    /// the particles in its pairs).
    fn prepare_pairs(
        &mut self,
        sys: &ParticleSystem<D, T>,
        nbrs: &Neighbours<T>,
        exec: Execution,
        schedule: Option<&Schedule<'_>>,
    ) {
        let all = sys.all();
        let gas = *sys.gas();
        let n_all = all.x.len();
        let record = |i: usize| {
            let (rho, p) = (all.rho[i], all.p[i]);
            let radius = particle_radius::<T, D>(all.m[i] / rho);
            let sound = gas.sound_speed(rho, p);
            PairParticle { x: all.x[i], v: all.v[i], m: all.m[i], rho, p, inv_rho: T::one() / rho, sound, radius }
        };
        {
            let w = &mut self.work;
            w.radius.resize(n_all, T::zero());
            w.particles.resize(n_all, PairParticle::placeholder());
            if L::NEEDS_SLOPES {
                for_each_chunk_pair_mut(exec, &mut w.radius, &mut w.particles, CHUNK, |start, radii, records| {
                    for (k, (radius, slot)) in radii.iter_mut().zip(records).enumerate() {
                        *slot = record(start + k);
                        *radius = slot.radius;
                    }
                });
            } else {
                let solver = &self.solver;
                // Sized with a placeholder side; every entry is overwritten below.
                w.sides.resize(n_all, solver.prepare(&gas, T::one(), T::one()));
                let slices = (&mut w.radius[..], &mut w.particles[..], &mut w.sides[..]);
                for_each_chunk_triple_mut(exec, slices, CHUNK, |start, radii, records, sides| {
                    for k in 0..radii.len() {
                        let i = start + k;
                        records[k] = record(i);
                        radii[k] = records[k].radius;
                        sides[k] = solver.prepare(&gas, records[k].rho, records[k].p);
                    }
                });
            }
        }
        if L::NEEDS_SLOPES {
            if let Some(schedule) = schedule {
                self.mark_needed(sys, nbrs, exec, schedule);
            }
            self.reconstruct(sys, nbrs, exec, schedule.is_some());
        }
    }

    /// Marks the fluid particles of the scheduled pairs (a ghost's source
    /// for the ghost) in `needed_mask`.
    fn mark_needed(
        &mut self,
        sys: &ParticleSystem<D, T>,
        nbrs: &Neighbours<T>,
        exec: Execution,
        schedule: &Schedule<'_>,
    ) {
        let n = sys.len();
        let origins = sys.ghost_origins();
        let w = &mut self.work;
        w.needed.resize(n, Mark(false));
        // Infallible: the loop's error path is unused.
        let _ = w.mark_loop.run_some(
            exec,
            nbrs,
            &mut w.needed,
            |_| Mark(false),
            |pr| Ok((schedule.active[pr.i] || schedule.active[pr.j]).then_some((Mark(true), Mark(true)))),
        );
        w.needed_mask.clear();
        w.needed_mask.extend(w.needed.iter().map(|m| m.0));
        if origins.is_empty() {
            return;
        }
        // A ghost in a scheduled pair reads its source's slopes.
        for pr in nbrs.pairs() {
            if pr.j >= n
                && (schedule.active[pr.i] || schedule.active[pr.j])
                && let GhostOrigin::Image { source, .. } = origins[pr.j - n]
            {
                w.needed_mask[source as usize] = true;
            }
        }
    }

    /// What the pair terms read, borrowed from the prepared buffers, and the
    /// buffers of the two pair loops (over all pairs, over the scheduled ones).
    fn pair_terms<'a>(
        &'a mut self,
        sys: &'a ParticleSystem<D, T>,
        time: f64,
    ) -> (PairTerms<'a, D, T, L, R>, PairLoops<'a, D, T>) {
        let w = &mut self.work;
        let terms = PairTerms {
            particles: &w.particles,
            sides: &w.sides,
            slopes: &w.slopes,
            solver: &self.solver,
            gas: sys.gas(),
            own_extent: self.reconstruction == Reconstruction::OwnExtent,
            monotone: self.reconstruction == Reconstruction::Monotone,
            continuity: self.density == DensityMode::Continuity,
            vacuum: self.vacuum,
            weights: (self.weights.lambda, self.weights.mu1, self.weights.mu2()),
            time,
            limiter: PhantomData,
        };
        (terms, (&mut w.pairs, &mut w.scheduled))
    }
}

/// The buffers of the loop over all pairs and of the scheduled one.
type PairLoops<'a, const D: usize, T> = (&'a mut PairLoop<Rates<D, T>>, &'a mut PairLoop<Impulses<D, T>>);

/// The pair terms of eqs. 3.1 to 3.3, with what they read: one code for the
/// loop over all pairs and for the active pairs of individual time steps.
struct PairTerms<'a, const D: usize, T: Real, L, R: RiemannSolver<T>> {
    particles: &'a [PairParticle<D, T>],
    sides: &'a [R::Side],
    slopes: &'a [SVector<T, D>],
    solver: &'a R,
    gas: &'a IdealGas<T>,
    own_extent: bool,
    monotone: bool,
    continuity: bool,
    vacuum: VacuumTreatment,
    /// $\lambda$, $\mu\_1$, $\mu\_2$.
    weights: (T, T, T),
    time: f64,
    limiter: PhantomData<L>,
}

impl<const D: usize, T: Real, L: Limiter<D, T>, R: RiemannSolver<T>> PairTerms<'_, D, T, L, R> {
    /// A particle's sums before its pairs: its own sound speed floors the
    /// signal speed (see `StandardSph`).
    #[inline(always)]
    fn init(&self, i: usize) -> Rates<D, T> {
        Rates { signal: self.particles[i].sound, ..Rates::default() }
    }

    /// The pair's contributions to $i$ and to $j$.
    #[inline(always)]
    fn pair(&self, pr: &Pair<T>) -> Result<(Rates<D, T>, Rates<D, T>), StepError> {
        let (i, j, f) = (pr.i, pr.j, pr.dw);
        let (particles, sides, slopes, solver, gas) = (self.particles, self.sides, self.slopes, self.solver, self.gas);
        let (own_extent, monotone, continuity, vacuum, time) =
            (self.own_extent, self.monotone, self.continuity, self.vacuum, self.time);
        let (lambda, mu1, mu2) = self.weights;
        let (two, three) = (lit::<T>(2.0), lit::<T>(3.0));
        let nf = field_count(D);
        let (a, b) = (&particles[i], &particles[j]);
        let d = b.x - a.x;
        let (r, e) = separation(&d);
        let (ui, uj) = (a.v.dot(&e), b.v.dot(&e));
        let contact = if L::NEEDS_SLOPES {
            // Taylor expansion of each particle towards A_ij (eq. 3.8), as far
            // as the reconstruction says, then bounded (`Reconstruction`).
            let inv_sum = T::one() / (a.radius + b.radius);
            let share_i = a.radius * inv_sum;
            let (reach_i, reach_j) = (r * share_i, r * b.radius * inv_sum);
            let to_a_i = e * if own_extent { reach_i.min(a.radius) } else { reach_i };
            let to_a_j = -e * if own_extent { reach_j.min(b.radius) } else { reach_j };
            let meet = |qi: T, qj: T| monotone.then(|| qi + share_i * (qj - qi));
            let states = |xl: T, xr: T, qi: T, qj: T| pair_states(xl, xr, qi, qj, meet(qi, qj));
            let (si, sj) = (&slopes[i * nf..(i + 1) * nf], &slopes[j * nf..(j + 1) * nf]);
            let (rho_l, rho_r) = states(a.rho + si[RHO].dot(&to_a_i), b.rho + sj[RHO].dot(&to_a_j), a.rho, b.rho);
            let (p_l, p_r) = states(a.p + si[P].dot(&to_a_i), b.p + sj[P].dot(&to_a_j), a.p, b.p);
            let mut du_l = T::zero();
            let mut du_r = T::zero();
            for k in 0..D {
                du_l += e[k] * si[V + k].dot(&to_a_i);
                du_r += e[k] * sj[V + k].dot(&to_a_j);
            }
            let (u_l, u_r) = states(ui + du_l, uj + du_r, ui, uj);
            let left = solver.prepare(gas, rho_l, p_l);
            let right = solver.prepare(gas, rho_r, p_r);
            match solver.contact(gas, &left, u_l, &right, u_r) {
                Err(RiemannError::Vacuum { .. }) => {
                    let (left, right) = (solver.prepare(gas, a.rho, a.p), solver.prepare(gas, b.rho, b.p));
                    solver.contact(gas, &left, ui, &right, uj)
                }
                other => other,
            }
        } else {
            solver.contact(gas, &sides[i], ui, &sides[j], uj)
        };
        let c = match contact {
            Ok(c) => c,
            Err(RiemannError::Vacuum { .. }) if vacuum == VacuumTreatment::Separate => {
                vacuum_contact(gas, (ui, a.sound), (uj, b.sound))
            }
            Err(source) => return Err(StepError::Riemann { i, j, time, source }),
        };
        let two_f = two * f;
        let k_ij = two_f * a.inv_rho * b.inv_rho;
        let (dvi, dvj) = (c.u - ui, uj - c.u);
        let approach = ui - uj;
        let signal = a.sound + b.sound + three * if approach > T::zero() { approach } else { T::zero() };
        let to_i = Rates {
            drho: if continuity { two_f * a.rho * b.m * b.inv_rho * dvi } else { T::zero() },
            dv: e * (k_ij * b.m * (c.p - lambda * a.p)),
            de: k_ij * b.m * (mu1 * c.p + mu2 * a.p) * dvi,
            signal,
        };
        let to_j = Rates {
            drho: if continuity { two_f * b.rho * a.m * a.inv_rho * dvj } else { T::zero() },
            dv: e * (-k_ij * a.m * (c.p - lambda * b.p)),
            de: k_ij * a.m * (mu1 * c.p + mu2 * b.p) * dvj,
            signal,
        };
        Ok((to_i, to_j))
    }
}

/// Each ghost's slopes from its source's, transformed as the ghost is: a
/// gradient's component along a mirrored axis changes sign, and so does a
/// velocity component along it (field $V + k$ for axis $k$), whose gradient
/// is then mirrored too. Periodic images keep their source's slopes; a
/// ghost with a state of its own (a dummy particle) has none; a copy of
/// another rank's particle gets its slopes from that rank.
fn ghost_slopes<const D: usize, T: Real>(sys: &ParticleSystem<D, T>, nf: usize, slopes: &mut [SVector<T, D>]) {
    let n = sys.len();
    let (fluid, ghosts) = slopes.split_at_mut(n * nf);
    for (k, origin) in sys.ghost_origins().iter().enumerate() {
        let out = &mut ghosts[k * nf..(k + 1) * nf];
        match *origin {
            GhostOrigin::Image { source, mirrored } => {
                image_slopes(&fluid[source as usize * nf..(source as usize + 1) * nf], mirrored, out)
            }
            GhostOrigin::Fixed { .. } => out.iter_mut().for_each(|s| *s = SVector::zeros()),
            // Its owner's slopes arrive after this (`BoundaryHandler::share_slopes`).
            GhostOrigin::Remote { .. } => {}
        }
    }
}

/// An image's slopes `out` from its source's `src` (one gradient per
/// field): see [`image_slope`].
fn image_slopes<const D: usize, T: Real>(src: &[SVector<T, D>], mirrored: u8, out: &mut [SVector<T, D>]) {
    for (f, (slot, g)) in out.iter_mut().zip(src).enumerate() {
        *slot = image_slope(*g, f, mirrored);
    }
}

/// The slope of field `f` of an image mirrored across the planes normal to
/// the axes set in `mirrored`, from its source's `g`: the component along a
/// mirrored axis changes sign, and the whole gradient too where the field
/// is the velocity component along a mirrored axis. A distributed run's
/// halo sends its images' slopes through this.
pub(crate) fn image_slope<const D: usize, T: Real>(mut g: SVector<T, D>, f: usize, mirrored: u8) -> SVector<T, D> {
    for axis in 0..D {
        if mirrored & (1 << axis) != 0 {
            g[axis] = -g[axis];
        }
    }
    let flips = f >= V && mirrored & (1 << (f - V)) != 0;
    if flips { -g } else { g }
}

/// The two sides' reconstructed states `xl` (of particle $i$, value `qi`) and
/// `xr` (of $j$, value `qj`), each bounded between its particle's value and
/// `meet`, the pair's linear interpolant at $A\_{ij}$
/// ([`Reconstruction::Monotone`]), or without it the other particle's value.
/// Both sides share one `meet`, so bounded states cannot cross.
#[inline(always)]
fn pair_states<T: Real>(xl: T, xr: T, qi: T, qj: T, meet: Option<T>) -> (T, T) {
    let (far_l, far_r) = match meet {
        Some(m) => (m, m),
        None => (qj, qi),
    };
    (bounded(xl, qi, far_l), bounded(xr, qj, far_r))
}

#[cfg(test)]
mod tests {
    use super::pair_states;

    #[test]
    fn monotone_states_keep_the_particles_order_and_linear_data() {
        let values: [f64; 6] = [-2.0, -0.5, 0.0, 0.3, 1.0, 4.0];
        let shares: [f64; 4] = [0.1, 0.25, 0.5, 0.8];
        let trials: [f64; 8] = [-10.0, -1.0, -0.2, 0.0, 0.4, 0.9, 2.5, 10.0];
        for &qi in &values {
            for &qj in &values {
                for &s in &shares {
                    let meet = qi + s * (qj - qi);
                    for &xl in &trials {
                        for &xr in &trials {
                            let (l, r) = pair_states(xl, xr, qi, qj, Some(meet));
                            // Never a reversed jump, never a larger one, each side on its part.
                            assert!((r - l) * (qj - qi) >= 0.0, "{qi} {qj} {s}: {l} {r}");
                            assert!((r - l).abs() <= (qj - qi).abs());
                            assert!((l - qi) * (meet - l) >= 0.0 && (r - qj) * (meet - r) >= 0.0);
                            // Without the interpolant: each side between the two values.
                            let (l, r) = pair_states(xl, xr, qi, qj, None);
                            let (lo, hi) = (qi.min(qj), qi.max(qj));
                            assert!((lo..=hi).contains(&l) && (lo..=hi).contains(&r));
                        }
                    }
                    // Linear data: both expansions reach the interpolant; untouched.
                    assert_eq!(pair_states(meet, meet, qi, qj, Some(meet)), (meet, meet));
                }
            }
        }
    }
}
