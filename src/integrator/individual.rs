//! Individual time steps: each particle steps at the largest power-of-two
//! fraction of a base step that its own CFL bound and the time-step limiter
//! allow, and only the pairs with a particle at the end of its step are
//! evaluated (see [`Stepping`]).

use super::checks::physical;
use super::timestep::step_candidate;
use super::{Integrator, Method, TimeStep};
use crate::boundary::BoundaryHandler;
use crate::dim::separation;
use crate::error::StepError;
use crate::particles::{GhostOrigin, ParticleSystem};
use crate::real::{Real, lit, to_f64};
use crate::scheme::pairs::PairLoop;
use crate::scheme::{DensityMode, Impulses, Rates, Schedule, Scheme};
use nalgebra::SVector;
use std::ops::AddAssign;

/// How the particles share the time step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Stepping {
    /// Every particle takes the smallest step of all (the default).
    #[default]
    Global,
    /// Hierarchical individual steps (see [`IndividualSteps`]).
    Individual(IndividualSteps),
}

/// Hierarchical (power-of-two) individual time steps.
///
/// A *base step* $\Delta$ is divided into levels: a particle on level $l$
/// steps by $\Delta / 2^l$, starting and ending its steps on that level's
/// grid, so that all particles meet at the end of every base step. Each
/// particle's level is the coarsest its own bound of [`TimeStep::Cfl`]
/// allows, refined by the time-step limiter of Saitoh and Makino (2009):
/// a particle's step is at most $2^a$ times its neighbours' (`a` =
/// [`neighbour_levels`](IndividualSteps::neighbour_levels)), and an
/// inactive particle whose neighbour starts a step more than $2^a$ times
/// shorter than its own is woken: its step ends now. Without the wake-up,
/// cold gas ahead of a blast wave would sleep through the shock's arrival.
///
/// A step with few active particles evaluates only their pairs (with the
/// weights of [`Schedule`], which keep mass, momentum and, with the
/// conservative weights and [`EnergyVariable::Total`](super::EnergyVariable::Total), total energy
/// conserved to round-off); inactive particles are drifted and predicted
/// for their active neighbours. See `docs/method.md` for the scheme and why
/// it conserves.
///
/// The base step is the smallest particle step at the last
/// synchronisation times the smallest power of two that covers the largest,
/// but at most $2^s$ (`s` = [`spread`](IndividualSteps::spread)): the most
/// constrained particle steps as a global step would, none shorter. A base
/// step that would take more than $2^{s + 10}$ sub-steps (a collapsing
/// step) stops with [`StepError::InvalidTimeStep`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub struct IndividualSteps {
    /// At most this many levels between the base step and the smallest step
    /// when the base step is chosen (default 10: a step range of 1024).
    pub spread: u32,
    /// Neighbouring particles' steps differ by at most $2^a$ (default 2: a
    /// factor 4, Saitoh and Makino's choice).
    pub neighbour_levels: u32,
}

impl Default for IndividualSteps {
    fn default() -> Self {
        Self { spread: 10, neighbour_levels: 1 }
    }
}

impl IndividualSteps {
    /// The defaults (spread 10, neighbour levels 2).
    pub fn new() -> Self {
        Self::default()
    }

    /// With another [`spread`](IndividualSteps::spread) (at most 30).
    pub fn with_spread(mut self, levels: u32) -> Self {
        self.spread = levels.min(30);
        self
    }

    /// With another [`neighbour_levels`](IndividualSteps::neighbour_levels) (at least 1).
    pub fn with_neighbour_levels(mut self, levels: u32) -> Self {
        self.neighbour_levels = levels.max(1);
        self
    }
}

/// The finest level: a base step has $2^{40}$ ticks.
const MAX_LEVEL: u32 = 40;
const TICKS: u64 = 1 << MAX_LEVEL;

/// A step's length in ticks on level `l`.
#[inline(always)]
fn ticks(l: u8) -> u64 {
    TICKS >> l
}

/// The coarsest level whose grid has tick `k` on it.
#[inline(always)]
fn aligned_level(k: u64) -> u8 {
    if k == 0 || k == TICKS { 0 } else { (MAX_LEVEL - k.trailing_zeros()) as u8 }
}

/// The coarsest level whose step $\Delta/2^l$ is at most `dt`, or `None`
/// beyond [`MAX_LEVEL`] (or for a `dt` that is not positive).
fn level_for(base: f64, dt: f64) -> Option<u8> {
    if !(dt > 0.0) {
        return None;
    }
    let (mut l, mut step) = (0u32, base);
    while step > dt {
        step *= 0.5;
        l += 1;
        if l > MAX_LEVEL {
            return None;
        }
    }
    Some(l as u8)
}

/// What the signal pass gathers per particle: the largest signal speed over
/// its pairs and the finest level among its neighbours.
#[derive(Clone, Copy, Debug)]
struct Reach<T> {
    signal: T,
    level: u8,
}

impl<T: Real> AddAssign for Reach<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        if o.signal > self.signal {
            self.signal = o.signal;
        }
        self.level = self.level.max(o.level);
    }
}

/// The finest level a particle's neighbours ask of it.
#[derive(Clone, Copy, Debug, Default)]
struct Floor(u8);

impl AddAssign for Floor {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.0 = self.0.max(o.0);
    }
}

/// The state of individual time stepping, per fluid particle unless noted.
#[derive(Clone, Debug)]
pub(super) struct Hierarchy<const D: usize, T: Real> {
    /// The evaluation at the current time is done: its opening impulses are
    /// in `acc` and the levels are planned for a base step of `planned_base`.
    opened: bool,
    planned_base: f64,
    level: Vec<u8>,
    /// End tick of each step within the current base step.
    end: Vec<u64>,
    /// Each particle's step as limited at its last evaluation.
    step: Vec<f64>,
    /// The [`Schedule`]'s slices, fluid then ghosts.
    active: Vec<bool>,
    last: Vec<f64>,
    planned: Vec<f64>,
    next: Vec<f64>,
    /// State and rates at the last active time; `acc` the impulses since
    /// (its `de` the energy variable's).
    v0: Vec<SVector<T, D>>,
    y0: Vec<T>,
    rho0: Vec<T>,
    rate0: Vec<Rates<D, T>>,
    y_rate0: Vec<T>,
    acc: Vec<Rates<D, T>>,
    out: Vec<Impulses<D, T>>,
    sound: Vec<T>,
    reach: Vec<Reach<T>>,
    reach_loop: PairLoop<Reach<T>>,
    floor: Vec<Floor>,
    floor_loop: PairLoop<Floor>,
    /// Particle updates (active particles summed over evaluations).
    pub(super) updates: u64,
    buffers: EvaluationBuffers,
}

/// Per-particle scratch of one evaluation: each particle's own bound, the
/// new levels, the new step ends, and who was active before the wake-up.
#[derive(Clone, Debug, Default)]
struct EvaluationBuffers {
    want: Vec<f64>,
    levels: Vec<u8>,
    new_next: Vec<f64>,
    was_active: Vec<bool>,
}

impl<const D: usize, T: Real> Default for Hierarchy<D, T> {
    fn default() -> Self {
        Self {
            opened: false,
            planned_base: 0.0,
            level: Vec::new(),
            end: Vec::new(),
            step: Vec::new(),
            active: Vec::new(),
            last: Vec::new(),
            planned: Vec::new(),
            next: Vec::new(),
            v0: Vec::new(),
            y0: Vec::new(),
            rho0: Vec::new(),
            rate0: Vec::new(),
            y_rate0: Vec::new(),
            acc: Vec::new(),
            out: Vec::new(),
            sound: Vec::new(),
            reach: Vec::new(),
            reach_loop: PairLoop::default(),
            floor: Vec::new(),
            floor_loop: PairLoop::default(),
            updates: 0,
            buffers: EvaluationBuffers::default(),
        }
    }
}

impl<const D: usize, T: Real> Hierarchy<D, T> {
    /// Forgets the opening: the next step starts from the system as it is.
    pub(super) fn reset(&mut self) {
        self.opened = false;
    }

    /// Applies a reordering of the fluid to every per-particle array.
    pub(super) fn reorder(&mut self, reorder: &mut crate::particles::order::Reorder) {
        reorder.apply(&mut self.level);
        reorder.apply(&mut self.end);
        reorder.apply(&mut self.step);
        reorder.apply(&mut self.last);
        reorder.apply(&mut self.planned);
        reorder.apply(&mut self.next);
        reorder.apply(&mut self.v0);
        reorder.apply(&mut self.y0);
        reorder.apply(&mut self.rho0);
        reorder.apply(&mut self.rate0);
        reorder.apply(&mut self.y_rate0);
        reorder.apply(&mut self.acc);
    }
}

impl<const D: usize, T: Real, S: Scheme<D, T>, B: BoundaryHandler<D, T>> Integrator<D, S, B, T> {
    /// One base step of individual time steps, at most `max_dt` long: the
    /// sub-steps until every particle has reached its end. Returns the base
    /// step taken.
    pub(super) fn individual_step(
        &mut self,
        sys: &mut ParticleSystem<D, T>,
        cfg: IndividualSteps,
        max_dt: f64,
    ) -> Result<f64, StepError> {
        let TimeStep::Cfl(courant) = self.time_step else {
            return Err(StepError::Unsupported { what: "individual time steps with a fixed step", time: self.time });
        };
        if self.method != Method::Leapfrog {
            return Err(StepError::Unsupported { what: "individual time steps with SSP-RK2", time: self.time });
        }
        let t0 = self.time;
        if !self.hier.opened {
            // The first evaluation: every particle starts a step now.
            self.start_all(sys);
            self.individual_evaluation(sys, cfg, courant, TICKS, t0, At::End { first: Some(max_dt) })?;
        }
        let planned = self.hier.planned_base;
        let base = if planned > max_dt { max_dt } else { planned };
        if !(base.is_finite() && base > 0.0) {
            return Err(StepError::InvalidTimeStep { dt: base, time: t0 });
        }
        // Levels for the base step actually taken (the planned one, unless
        // cut short): each particle's limited step fits it. The planned ends
        // stay in `next`: the next activation's weights correct for them.
        for i in 0..sys.len() {
            let l = level_for(base, self.hier.step[i])
                .ok_or(StepError::InvalidTimeStep { dt: self.hier.step[i], time: t0 })?;
            self.hier.level[i] = l;
            self.hier.end[i] = ticks(l);
        }
        let mut t_prev = t0;
        // A collapsing step would take ever finer levels and sub-steps
        // without end: beyond this many in one base step it is an error.
        let most = 1u64 << (cfg.spread + 10).min(MAX_LEVEL);
        for _ in 0..most {
            let k = self.hier.end[..sys.len()].iter().copied().min().unwrap_or(TICKS);
            let t = tick_time(t0, base, k);
            self.drift_and_predict(sys, t_prev, t)?;
            let at = if k == TICKS { At::End { first: None } } else { At::Within { start: t0, base } };
            self.individual_evaluation(sys, cfg, courant, k, t, at)?;
            if k == TICKS {
                return Ok(base);
            }
            t_prev = t;
        }
        let finest = self.hier.level[..sys.len()].iter().copied().max().unwrap_or(0);
        Err(StepError::InvalidTimeStep { dt: base / 2f64.powi(i32::from(finest)), time: t_prev })
    }

    /// Sets the state at the last active time to the system's, with no
    /// impulse pending: every particle starts a step now.
    fn start_all(&mut self, sys: &ParticleSystem<D, T>) {
        let n = sys.len();
        let h = &mut self.hier;
        let energy = self.energy;
        h.v0.clear();
        h.v0.extend_from_slice(&sys.v[..n]);
        h.y0.clear();
        h.y0.extend((0..n).map(|i| energy.value(sys.e[i], &sys.v[i])));
        h.rho0.clear();
        h.rho0.extend_from_slice(&sys.rho[..n]);
        h.rate0.clear();
        h.rate0.resize(n, Rates::default());
        h.y_rate0.clear();
        h.y_rate0.resize(n, T::zero());
        h.acc.clear();
        h.acc.resize(n, Rates::default());
        h.level.clear();
        h.level.resize(n, 0);
        h.end.clear();
        h.end.resize(n, TICKS);
        h.step.clear();
        h.step.resize(n, 0.0);
        h.last.clear();
        h.last.resize(n, self.time);
        h.planned.clear();
        h.planned.resize(n, self.time);
        h.next.clear();
        h.next.resize(n, self.time);
    }

    /// Drifts every fluid particle from `t_prev` to `t` at its velocity of
    /// the half step (its velocity at its last active time plus the impulses
    /// since), and predicts its velocity, energy and (with continuity
    /// density) density at `t` from its state and rates at its last active
    /// time, as leapfrog predicts the end of a step.
    fn drift_and_predict(&mut self, sys: &mut ParticleSystem<D, T>, t_prev: f64, t: f64) -> Result<(), StepError> {
        let n = sys.len();
        let continuity = self.scheme.density() == DensityMode::Continuity;
        let energy = self.energy;
        let h = &self.hier;
        let dt = lit::<T>(t - t_prev);
        let mut ok = true;
        for i in 0..n {
            let since = lit::<T>(t - h.last[i]);
            sys.x[i] += (h.v0[i] + h.acc[i].dv) * dt;
            sys.v[i] = h.v0[i] + h.rate0[i].dv * since;
            if continuity {
                sys.rho[i] = h.rho0[i] + h.rate0[i].drho * since;
            }
            sys.e[i] = energy.internal(h.y0[i] + h.y_rate0[i] * since, &sys.v[i]);
            ok &= physical(&sys.x[i], &sys.v[i], sys.rho[i], sys.e[i]);
        }
        self.check_if(ok, sys, t)?;
        self.finish_stage(sys, continuity);
        if B::ACTIVE {
            self.boundary.end_step(sys);
        }
        Ok(())
    }

    /// One evaluation at tick `k` (time `t`) of the base step: neighbours and
    /// densities, each active particle's next step (and the wake-up of its
    /// neighbours), the scheduled pair terms, and the kicks. At the end of a
    /// base step every particle is active and the next base step is planned.
    fn individual_evaluation(
        &mut self,
        sys: &mut ParticleSystem<D, T>,
        cfg: IndividualSteps,
        courant: T,
        k: u64,
        t: f64,
        at: At,
    ) -> Result<(), StepError> {
        let n = sys.len();
        self.prepare(sys, t)?;
        {
            let h = &mut self.hier;
            h.active.clear();
            h.active.extend(h.end[..n].iter().map(|&e| e == k));
        }
        self.signal_pass(sys);
        let a = cfg.neighbour_levels as u8;
        // Each particle's own bound of the CFL condition (its energy bound
        // from its rates at its last active time).
        // The evaluation's buffers, kept between evaluations (no allocation
        // per sub-step); an error drops them and the next call makes new ones.
        let mut b = std::mem::take(&mut self.hier.buffers);
        b.want.clear();
        b.want.extend((0..n).map(|i| {
            let r = Rates { signal: self.hier.reach[i].signal, ..self.hier.rate0[i] };
            let (num, den) = step_candidate((T::zero(), T::zero()), sys.h[i], sys.e[i], &r);
            if den > T::zero() { to_f64(courant * (num / den)) } else { f64::INFINITY }
        }));
        b.levels.clear();
        b.levels.extend_from_slice(&self.hier.level);
        b.new_next.clear();
        b.new_next.resize(n, 0.0);
        let EvaluationBuffers { want, levels, new_next, was_active } = &mut b;
        match at {
            At::End { first } => {
                // Plan the next base step from every particle's bound.
                let (lo, hi) = want.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &w| (lo.min(w), hi.max(w)));
                if !(lo.is_finite() && lo > 0.0) {
                    return Err(StepError::InvalidTimeStep { dt: lo, time: t });
                }
                // The smallest bound times a power of two: that particle steps
                // at its bound exactly, as a global step would, and none at less.
                let mut levels_up = 0;
                while levels_up < cfg.spread && lo * 2f64.powi(levels_up as i32) < hi {
                    levels_up += 1;
                }
                let mut base = lo * 2f64.powi(levels_up as i32);
                if let Some(first) = first {
                    base = base.min(first);
                }
                for (l, &w) in levels.iter_mut().zip(want.iter()) {
                    *l = level_for(base, w).ok_or(StepError::InvalidTimeStep { dt: w, time: t })?;
                }
                // The limiter across the whole system: sweeps until no level changes.
                for _ in 0..=MAX_LEVEL {
                    self.floor_pass(sys, levels, None, a);
                    let mut changed = false;
                    for (l, f) in levels.iter_mut().zip(&self.hier.floor) {
                        if f.0 > *l {
                            *l = f.0;
                            changed = true;
                        }
                    }
                    if !changed {
                        break;
                    }
                }
                self.hier.planned_base = base;
                for i in 0..n {
                    self.hier.step[i] = base / 2f64.powi(i32::from(levels[i]));
                    new_next[i] = t + self.hier.step[i];
                }
            }
            At::Within { start, base } => {
                let align = aligned_level(k);
                let own =
                    |i: usize| level_for(base, want[i]).ok_or(StepError::InvalidTimeStep { dt: want[i], time: t });
                for (i, l) in levels.iter_mut().enumerate() {
                    if self.hier.active[i] {
                        let limited = self.hier.reach[i].level.saturating_sub(a);
                        *l = own(i)?.max(limited).max(align);
                    }
                }
                // Wake-up: an inactive particle whose active neighbour now
                // steps more than 2^a times shorter ends its step now.
                was_active.clear();
                was_active.extend_from_slice(&self.hier.active);
                let active = &was_active[..];
                self.floor_pass(sys, levels, Some(active), a);
                for i in 0..n {
                    let floor = self.hier.floor[i].0;
                    if !active[i] && floor > self.hier.level[i] {
                        levels[i] = own(i)?.max(floor).max(align);
                        self.hier.active[i] = true;
                    }
                }
                let h = &mut self.hier;
                for i in 0..n {
                    if h.active[i] {
                        h.end[i] = k + ticks(levels[i]);
                        h.step[i] = base / 2f64.powi(i32::from(levels[i]));
                        new_next[i] = tick_time(start, base, h.end[i]);
                    }
                }
            }
        }
        // The schedule: the planned ends as of the last activation, the new
        // ends; ghosts carry their sources' entries.
        let n_all = sys.x.len();
        let h = &mut self.hier;
        h.level.copy_from_slice(levels);
        h.last.resize(n_all, f64::NEG_INFINITY);
        h.planned.resize(n_all, f64::INFINITY);
        h.next.resize(n_all, f64::INFINITY);
        h.active.resize(n_all, false);
        let (planned, next) = (&mut h.planned[..n], &mut h.next[..n]);
        for (((p, nx), &active), &new) in planned.iter_mut().zip(next).zip(&h.active[..n]).zip(new_next.iter()) {
            if active {
                *p = *nx;
                *nx = new;
            }
        }
        for (g, origin) in sys.ghost_origins().iter().enumerate() {
            let slot = n + g;
            let (active, last, planned, next) = match *origin {
                GhostOrigin::Image { source, .. } => {
                    let s = source as usize;
                    (h.active[s], h.last[s], h.planned[s], h.next[s])
                }
                // Individual steps are refused in distributed runs: no remote ghosts here.
                GhostOrigin::Fixed { .. } | GhostOrigin::Remote { .. } => {
                    (false, f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY)
                }
            };
            (h.active[slot], h.last[slot], h.planned[slot], h.next[slot]) = (active, last, planned, next);
        }
        h.out.resize(n, Impulses::default());
        let schedule = Schedule::new(t, &h.active, &h.last, &h.planned, &h.next);
        self.scheme.scheduled_rates(sys, &self.nbrs, self.exec, &schedule, &mut h.out)?;
        self.stats.pair_evaluations += count_scheduled(&self.nbrs, &h.active);
        self.stats.evaluations += 1;
        self.individual_kicks(sys, t)?;
        // From now on the planned end of each step is its end.
        let h = &mut self.hier;
        h.planned[..n].copy_from_slice(&h.next[..n]);
        if matches!(at, At::End { .. }) {
            self.hier.opened = true;
        }
        self.hier.buffers = b;
        Ok(())
    }

    /// The signal pass: each particle's largest signal speed over its pairs
    /// (floored by its own sound speed, as the schemes do) and its
    /// neighbours' finest level.
    fn signal_pass(&mut self, sys: &ParticleSystem<D, T>) {
        let all = sys.all();
        let n = sys.len();
        let gas = *sys.gas();
        let h = &mut self.hier;
        h.sound.clear();
        h.sound.extend((0..all.x.len()).map(|i| gas.sound_speed(all.rho[i], all.p[i])));
        let level_of = |i: usize, level: &[u8]| {
            if i < n {
                level[i]
            } else {
                match sys.ghost_origins()[i - n] {
                    GhostOrigin::Image { source, .. } => level[source as usize],
                    GhostOrigin::Fixed { .. } | GhostOrigin::Remote { .. } => 0,
                }
            }
        };
        h.reach.resize(n, Reach { signal: T::zero(), level: 0 });
        let (sound, level) = (&h.sound, &h.level);
        let three = lit::<T>(3.0);
        // Infallible closures: the loop's error path is never taken.
        let _ = h.reach_loop.run(
            self.exec,
            &self.nbrs,
            &mut h.reach,
            |i| Reach { signal: sound[i], level: level[i] },
            |pr| {
                let (i, j) = (pr.i, pr.j);
                let (_, e) = separation(&(all.x[j] - all.x[i]));
                let approach = (all.v[i] - all.v[j]).dot(&e);
                let signal = sound[i] + sound[j] + three * if approach > T::zero() { approach } else { T::zero() };
                Ok((Reach { signal, level: level_of(j, level) }, Reach { signal, level: level[i] }))
            },
        );
    }

    /// The levels neighbours ask of each particle, $l\_j - a$ over its
    /// neighbours $j$ (only the `active` ones, if given), into `floor`.
    fn floor_pass(&mut self, sys: &ParticleSystem<D, T>, levels: &[u8], active: Option<&[bool]>, a: u8) {
        let n = sys.len();
        let origins = sys.ghost_origins();
        let source = |j: usize| {
            if j < n {
                Some(j)
            } else {
                match origins[j - n] {
                    GhostOrigin::Image { source, .. } => Some(source as usize),
                    GhostOrigin::Fixed { .. } | GhostOrigin::Remote { .. } => None,
                }
            }
        };
        let h = &mut self.hier;
        h.floor.resize(n, Floor(0));
        let _ = h.floor_loop.run(
            self.exec,
            &self.nbrs,
            &mut h.floor,
            |_| Floor(0),
            |pr| {
                let (i, j) = (pr.i, pr.j);
                let Some(sj) = source(j) else { return Ok((Floor(0), Floor(0))) };
                let asks = |from: usize| match active {
                    Some(act) if !act[from] => Floor(0),
                    _ => Floor(levels[from].saturating_sub(a)),
                };
                Ok((asks(sj), asks(i)))
            },
        );
    }

    /// The kicks of one evaluation: an active particle's step closes (its
    /// state at `t`) and the next opens; an inactive one takes its share of
    /// its active neighbours' pair terms.
    fn individual_kicks(&mut self, sys: &mut ParticleSystem<D, T>, t: f64) -> Result<(), StepError> {
        let n = sys.len();
        let continuity = self.scheme.density() == DensityMode::Continuity;
        let energy = self.energy;
        let gas = *sys.gas();
        let h = &mut self.hier;
        let mut ok = true;
        let mut updates = 0u64;
        for i in 0..n {
            let w = &h.out[i];
            let v_pred = sys.v[i];
            let impulse = |r: &Rates<D, T>| Rates { de: energy.rate(r, &v_pred), ..*r };
            if h.active[i] {
                let close = impulse(&w.close);
                let v = h.v0[i] + h.acc[i].dv + close.dv;
                let y = h.y0[i] + h.acc[i].de + close.de;
                let rho = if continuity { h.rho0[i] + h.acc[i].drho + close.drho } else { sys.rho[i] };
                let e = energy.internal(y, &v);
                h.v0[i] = v;
                h.y0[i] = y;
                h.rho0[i] = rho;
                h.rate0[i] = w.rate;
                h.y_rate0[i] = energy.rate(&w.rate, &v_pred);
                h.acc[i] = impulse(&w.open);
                h.last[i] = t;
                sys.v[i] = v;
                sys.e[i] = e;
                sys.rho[i] = rho;
                sys.p[i] = gas.pressure(rho, e);
                ok &= physical(&sys.x[i], &v, rho, e);
                updates += 1;
            } else {
                let mut both = w.close;
                both += w.open;
                let both = impulse(&both);
                let acc = &mut h.acc[i];
                acc.dv += both.dv;
                acc.de += both.de;
                acc.drho += both.drho;
            }
        }
        h.updates += updates;
        self.check_if(ok, sys, t)?;
        self.finish_stage(sys, continuity);
        if B::ACTIVE {
            self.boundary.update_states(sys, t).map_err(|source| StepError::Boundary { source, time: t })?;
        }
        Ok(())
    }
}

/// The time of tick `k` of a base step of length `base` from `t0`: exact at
/// both ends (a power-of-two fraction of `base` is exact).
#[inline(always)]
fn tick_time(t0: f64, base: f64, k: u64) -> f64 {
    if k == TICKS { t0 + base } else { t0 + base * (k as f64 / TICKS as f64) }
}

/// Where in a base step an evaluation is.
#[derive(Clone, Copy, Debug)]
enum At {
    /// At its end, where every particle is active; `first` bounds the next
    /// base step at the first evaluation of a run.
    End { first: Option<f64> },
    /// Within the base step from `start` of length `base`.
    Within { start: f64, base: f64 },
}

/// Pairs with an active particle (what the scheduled pair loop evaluated).
fn count_scheduled<T: Real>(nbrs: &crate::particles::Neighbours<T>, active: &[bool]) -> u64 {
    nbrs.pairs().filter(|pr| active[pr.i] || active[pr.j]).count() as u64
}

#[cfg(test)]
mod tests {
    use super::{MAX_LEVEL, TICKS, aligned_level, level_for, tick_time, ticks};

    #[test]
    fn a_level_is_the_coarsest_whose_step_fits() {
        assert_eq!(level_for(1.0, 1.0), Some(0));
        assert_eq!(level_for(1.0, 2.0), Some(0));
        assert_eq!(level_for(1.0, 0.5), Some(1));
        assert_eq!(level_for(1.0, 0.49), Some(2));
        assert_eq!(level_for(1.0, 0.26), Some(2));
        assert_eq!(level_for(0.3, 0.3 / 1024.0), Some(10));
        assert_eq!(level_for(1.0, 0.0), None);
        assert_eq!(level_for(1.0, f64::NAN), None);
        assert_eq!(level_for(1.0, 2f64.powi(-(MAX_LEVEL as i32) - 1)), None);
        for l in 0..MAX_LEVEL as u8 {
            // The step of the level fits, the next coarser one does not.
            let dt = 0.7 * 2f64.powi(-i32::from(l));
            let got = level_for(1.0, dt).unwrap();
            assert!(2f64.powi(-i32::from(got)) <= dt && (got == 0 || 2f64.powi(1 - i32::from(got)) > dt));
        }
    }

    #[test]
    fn a_tick_lies_on_the_grids_of_its_aligned_level_and_finer() {
        assert_eq!(aligned_level(0), 0);
        assert_eq!(aligned_level(TICKS), 0);
        assert_eq!(aligned_level(TICKS / 2), 1);
        assert_eq!(aligned_level(3 * TICKS / 4), 2);
        assert_eq!(aligned_level(1), MAX_LEVEL as u8);
        for k in [1, 6, 1 << 20, 3 << 30, TICKS - 4] {
            let l = aligned_level(k);
            assert_eq!(k % ticks(l), 0, "tick {k} on level {l}");
            assert_ne!(k % (2 * ticks(l)), 0, "tick {k} also on level {}", l - 1);
        }
        // Both ends of a base step are exact.
        assert_eq!(tick_time(0.1, 0.3, 0), 0.1);
        assert_eq!(tick_time(0.1, 0.3, TICKS), 0.1 + 0.3);
        assert_eq!(tick_time(0.0, 0.3, TICKS / 4), 0.075);
    }
}
