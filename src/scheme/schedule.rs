//! What a scheme needs to know of individual time steps: which particles are
//! active at an evaluation, and the intervals that weigh each pair's terms.

use super::Rates;
use crate::real::{Real, lit};
use std::ops::AddAssign;

/// The particles' time steps at one evaluation with individual time steps
/// (see [`Integrator::with_stepping`](crate::Integrator::with_stepping)):
/// a read-only view, one entry per particle, fluid then ghosts (a ghost
/// carries its source's entries; a fixed ghost, such as a dummy particle,
/// is never active and never limits a pair).
///
/// A pair is evaluated when at least one of its particles is active, and its
/// terms are applied to both particles with the same two weights (so that
/// the pair's exchanges of momentum and energy cancel exactly, whichever
/// particle is active):
/// $$w^-\_{ij} = (t - t\_a) - \tfrac12 (\min(t^p\_i, t^p\_j) - t\_a), \qquad
///   w^+\_{ij} = \tfrac12 (\min(t^n\_i, t^n\_j) - t),$$
/// with $t\_a = \max(t^l\_i, t^l\_j)$ the pair's previous evaluation ($t^l$: a
/// particle's last active time), $t^p$ the end of its current step as it was
/// planned when the step began (for an active particle: of the step it ends
/// now) and $t^n$ the end of its step from now. $w^-$ closes the interval
/// since the pair's last evaluation and $w^+$ opens the next: each pair's
/// terms are integrated by the trapezoidal rule over the intervals between
/// its evaluations (the leapfrog of one particle when all steps are equal).
/// When a step ends earlier than planned (a particle woken by the time-step
/// limiter, a base step cut short to land on an end time), $w^-$ takes back
/// what the last $w^+$ gave too much, so the weights of every pair still sum
/// to the time elapsed.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct Schedule<'a> {
    /// The time of the evaluation.
    pub time: f64,
    /// Whether each particle ends (and starts) a step now.
    pub active: &'a [bool],
    /// $t^l$: each particle's last active time before now.
    pub last: &'a [f64],
    /// $t^p$: the end of each particle's current step (for an active
    /// particle: the step it ends now) as planned when the step began.
    pub planned: &'a [f64],
    /// $t^n$: the end of each particle's step from now (for an inactive
    /// particle, of its current step).
    pub next: &'a [f64],
}

impl<'a> Schedule<'a> {
    /// The view of `time` over slices of equal length.
    ///
    /// # Panics
    /// If the slices' lengths differ (the integrator builds them).
    pub fn new(time: f64, active: &'a [bool], last: &'a [f64], planned: &'a [f64], next: &'a [f64]) -> Self {
        let n = active.len();
        assert!(last.len() == n && planned.len() == n && next.len() == n, "schedule slices differ in length");
        Self { time, active, last, planned, next }
    }

    /// The weights $(w^-\_{ij}, w^+\_{ij})$ of the pair, or `None` when neither
    /// particle is active (the pair is not evaluated).
    #[inline(always)]
    pub fn weights<T: Real>(&self, i: usize, j: usize) -> Option<(T, T)> {
        if !(self.active[i] || self.active[j]) {
            return None;
        }
        let t = self.time;
        let t_a = self.last[i].max(self.last[j]);
        let close = (t - t_a) - 0.5 * (self.planned[i].min(self.planned[j]) - t_a);
        let open = 0.5 * (self.next[i].min(self.next[j]) - t);
        Some((lit(close), lit(open)))
    }
}

/// What one evaluation with individual time steps gives a fluid particle:
/// its rates (complete only for an active particle, whose pairs are all
/// evaluated) and the pair terms weighted by [`Schedule::weights`], as
/// impulses (rate times time) that close the last interval and open the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impulses<const D: usize, T: Real = f64> {
    /// $\sum\_j$ of the pair terms: the rates of an active particle.
    pub rate: Rates<D, T>,
    /// $\sum\_j w^-\_{ij}$ times the pair terms.
    pub close: Rates<D, T>,
    /// $\sum\_j w^+\_{ij}$ times the pair terms.
    pub open: Rates<D, T>,
}

impl<const D: usize, T: Real> Impulses<D, T> {
    /// One pair's contribution `c` to a particle, with the pair's weights.
    #[inline(always)]
    pub fn weighted(c: Rates<D, T>, (close, open): (T, T)) -> Self {
        Self { rate: c, close: c.scaled(close), open: c.scaled(open) }
    }

    /// The start of a particle's sums: `rate` alone (its own signal speed).
    pub fn from_rate(rate: Rates<D, T>) -> Self {
        Self { rate, close: Rates::default(), open: Rates::default() }
    }
}

impl<const D: usize, T: Real> Default for Impulses<D, T> {
    fn default() -> Self {
        Self::from_rate(Rates::default())
    }
}

impl<const D: usize, T: Real> AddAssign for Impulses<D, T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.rate += o.rate;
        self.close += o.close;
        self.open += o.open;
    }
}

#[cfg(test)]
mod tests {
    use super::Schedule;

    /// Two particles stepping through a script of evaluations: at each, the
    /// particles that end a step now and the ends of their new steps.
    /// Returns each evaluation's weights of the pair and the weights' sum.
    fn run(script: &[(f64, [Option<f64>; 2])]) -> (Vec<(f64, f64)>, f64) {
        let (mut last, mut planned, mut next) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let mut out = Vec::new();
        for &(t, ends) in script {
            let active = [ends[0].is_some(), ends[1].is_some()];
            for k in 0..2 {
                if let Some(end) = ends[k] {
                    planned[k] = next[k];
                    next[k] = end;
                }
            }
            let s = Schedule::new(t, &active, &last, &planned, &next);
            if let Some(w) = s.weights::<f64>(0, 1) {
                out.push(w);
            }
            for k in 0..2 {
                if active[k] {
                    last[k] = t;
                }
                planned[k] = next[k];
            }
        }
        let sum = out.iter().map(|(c, o)| c + o).sum();
        (out, sum)
    }

    #[test]
    fn equal_steps_are_leapfrog() {
        let (w, sum) =
            run(&[(0.0, [Some(0.5), Some(0.5)]), (0.5, [Some(1.0), Some(1.0)]), (1.0, [Some(1.5), Some(1.5)])]);
        assert_eq!(w, vec![(0.0, 0.25), (0.25, 0.25), (0.25, 0.25)]);
        // The last opening (0.25) reaches past t = 1.
        assert_eq!(sum, 1.25);
    }

    #[test]
    fn a_finer_partner_integrates_the_pair_on_its_steps() {
        // i at 1/4, j at 1: the pair is evaluated at every quarter.
        let q = [Some(0.25), Some(0.5), Some(0.75), Some(1.0)];
        let script = [
            (0.0, [q[0], Some(1.0)]),
            (0.25, [q[1], None]),
            (0.5, [q[2], None]),
            (0.75, [q[3], None]),
            (1.0, [Some(1.0), Some(1.0)]),
        ];
        let (w, sum) = run(&script);
        assert_eq!(w[0], (0.0, 0.125));
        for &(c, o) in &w[1..4] {
            assert_eq!((c, o), (0.125, 0.125));
        }
        assert_eq!(w[4].0, 0.125);
        assert_eq!(sum, 1.0);
    }

    #[test]
    fn an_early_end_takes_back_the_opening_it_was_given() {
        // Both planned to step to 1; j is woken at 1/2 (by a third
        // particle) and steps on by 1/4. The opening of 1/2 at t = 0 covered
        // [0, 1/2] already: nothing more is closed at 1/2.
        let script = [
            (0.0, [Some(1.0), Some(1.0)]),
            (0.5, [None, Some(0.75)]),
            (0.75, [None, Some(1.0)]),
            (1.0, [Some(1.0), Some(1.0)]),
        ];
        let (w, sum) = run(&script);
        assert_eq!(w, vec![(0.0, 0.5), (0.0, 0.125), (0.125, 0.125), (0.125, 0.0)]);
        assert_eq!(sum, 1.0);
        // A base step cut short: both planned to 1, both end at 1/2.
        let script = [(0.0, [Some(1.0), Some(1.0)]), (0.5, [Some(0.5), Some(0.5)])];
        let (w, sum) = run(&script);
        assert_eq!(w, vec![(0.0, 0.5), (0.0, 0.0)]);
        assert_eq!(sum, 0.5);
    }

    #[test]
    fn inactive_pairs_are_not_evaluated() {
        let s = Schedule::new(0.5, &[false, false], &[0.0, 0.0], &[1.0, 1.0], &[1.0, 1.0]);
        assert_eq!(s.weights::<f64>(0, 1), None);
    }
}
