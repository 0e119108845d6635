//! How the time step is chosen: a fixed step, or the CFL condition with an
//! energy bound.

use super::Integrator;
use crate::boundary::BoundaryHandler;
use crate::error::StepError;
use crate::particles::ParticleSystem;
use crate::real::{Real, lit, to_f64};
use crate::scheme::{Rates, Scheme};

/// How the time step is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeStep<T: Real = f64> {
    /// A constant step (the paper's runs).
    Fixed(T),
    /// $\Delta t = C \min\_i \min\big(h\_i / v^{sig}\_i,\\; e\_i / \max(0, -de\_i/dt)\big)$,
    /// with $v^{sig}\_i$ the largest signal speed over particle $i$'s pairs,
    /// $c\_i + c\_j + 3 \max(0, -v\_{ij} \cdot \hat x\_{ij})$. The second bound
    /// (only for a particle whose internal energy falls) keeps one step from
    /// spending more than the fraction $C$ of a particle's internal energy:
    /// the signal speed of a gas expanding into vacuum tends to zero and
    /// would not limit its expansion. It binds only there; on the paper's
    /// scenes the steps are the signal speeds'.
    Cfl(T),
}

impl<const D: usize, T: Real, S: Scheme<D, T>, B: BoundaryHandler<D, T>> Integrator<D, S, B, T> {
    /// The step size from the first stage's rates.
    pub(super) fn step_size(&self, sys: &ParticleSystem<D, T>, limit: f64) -> Result<T, StepError> {
        let dt = match self.time_step {
            TimeStep::Fixed(dt) => dt,
            TimeStep::Cfl(courant) => {
                // The smallest h / v_sig or e / (-de/dt) over the particles
                // (see `step_candidate`): from the candidates leapfrog's second kick left
                // per chunk, merged in chunk order, or from a pass over all.
                let (num, den) = if self.cfl_kept {
                    self.chunks.iter().fold((T::zero(), T::zero()), |acc, c| cfl_min(acc, c.step.0, c.step.1))
                } else {
                    let n = sys.len();
                    let particles = self.rates.iter().zip(&sys.h[..n]).zip(&sys.e[..n]);
                    particles.fold((T::zero(), T::zero()), |acc, ((r, &h), &e)| step_candidate(acc, h, e, r))
                };
                // No bound at all (a rank of a distributed run left with no
                // particle): only `limit` bounds the step; the other ranks'
                // steps are the smaller.
                if den > T::zero() { courant * (num / den) } else { lit(f64::INFINITY) }
            }
        };
        let dt = if to_f64(dt) > limit { lit(limit) } else { dt };
        if !(dt.is_finite() && dt > T::zero()) {
            return Err(StepError::InvalidTimeStep { dt: to_f64(dt), time: self.time });
        }
        Ok(dt)
    }
}

/// What a kick found in one chunk: whether every particle is [`physical`],
/// and the chunk's step candidate, the pair $(a, b)$ of its smallest bound
/// $a/b$ of [`TimeStep::Cfl`] (see [`step_candidate`]; zeros when not kept).
#[derive(Clone, Copy, Debug)]
pub(super) struct ChunkSummary<T> {
    pub(super) physical: bool,
    pub(super) step: (T, T),
}

/// The running step candidate `(a, b)` with the smallest $a/b$ over the
/// bounds with $b > 0$ (a smoothing length over a signal speed, or an energy
/// over its rate of fall), updated with one more. Compared by the quotients
/// themselves (and equal quotients by $a$, then $b$), the choice is the
/// minimum of one value per bound, whatever the order of the updates: so
/// merging chunk candidates gives the serial loop's choice, and the
/// smallest step over the ranks of a distributed run is the one-process
/// step to the bit. (Cross products $h\, b \< a\, s$ would save the divisions
/// but round differently from the quotients, so that two particles of
/// equal quotient could win in one order and lose in another.)
#[inline(always)]
pub(super) fn cfl_min<T: Real>((a, b): (T, T), h: T, s: T) -> (T, T) {
    if !(s > T::zero()) {
        return (a, b);
    }
    if b == T::zero() {
        return (h, s);
    }
    let (q, best) = (h / s, a / b);
    if q < best || (q == best && (h < a || (h == a && s < b))) { (h, s) } else { (a, b) }
}

/// [`cfl_min`] with particle $i$'s two bounds of [`TimeStep::Cfl`]: the
/// signal one $h\_i / v^{sig}\_i$, then, if its internal energy falls, the
/// energy one $e\_i / (-de\_i/dt)$ (as the pair $(e\_i, -de\_i/dt)$).
#[inline(always)]
pub(super) fn step_candidate<const D: usize, T: Real>(acc: (T, T), h: T, e: T, r: &Rates<D, T>) -> (T, T) {
    let acc = cfl_min(acc, h, r.signal);
    if r.de < T::zero() { cfl_min(acc, e, -r.de) } else { acc }
}

#[cfg(test)]
mod tests {
    use super::{cfl_min, step_candidate};
    use crate::scheme::Rates;

    /// The claim `step_size` rests on: folding the per-chunk candidates in
    /// chunk order gives the candidate of the serial fold over all particles,
    /// ties (equal h/s) and particles without a signal included.
    #[test]
    fn chunk_merged_cfl_candidate_is_the_serial_one() {
        // h/s ratios with ties across chunk boundaries and zero signals.
        let hs: Vec<(f64, f64)> = (0..50)
            .map(|i| {
                let h = 1.0 + (i % 7) as f64 * 0.25;
                let s = if i % 11 == 0 { 0.0 } else { 2.0 * h / (1.0 + (i % 5) as f64) };
                (h, s)
            })
            .collect();
        let serial = hs.iter().fold((0.0, 0.0), |acc, &(h, s)| cfl_min(acc, h, s));
        for chunk in [1, 3, 7, 16, 50] {
            let merged = hs
                .chunks(chunk)
                .map(|c| c.iter().fold((0.0, 0.0), |acc, &(h, s)| cfl_min(acc, h, s)))
                .fold((0.0, 0.0), |acc, (h, s)| cfl_min(acc, h, s));
            assert_eq!(merged, serial, "chunks of {chunk}");
        }
        assert!(serial.1 > 0.0);
        // The ties are real: every index i = 0 (mod 5) with a signal has
        // h/s = 1/2 exactly, with different h and s; the one of smallest h
        // (index 35: h = 1, s = 2; index 0 has no signal) is kept.
        let best = serial.0 / serial.1;
        assert!(hs.iter().filter(|&&(h, s)| s > 0.0 && h / s == best).count() > 1);
        assert_eq!(serial, hs[35]);
        // In any order: reversed, and interleaved as two ranks would hold them.
        let reversed = hs.iter().rev().fold((0.0, 0.0), |acc, &(h, s)| cfl_min(acc, h, s));
        let (even, odd): (Vec<_>, Vec<_>) = hs.iter().enumerate().partition(|(i, _)| i % 2 == 0);
        let part =
            |p: &[(usize, &(f64, f64))]| p.iter().rev().fold((0.0, 0.0), |acc, &(_, &(h, s))| cfl_min(acc, h, s));
        let (a, b) = (part(&even), part(&odd));
        assert_eq!(reversed, serial);
        assert_eq!(cfl_min(b, a.0, a.1), serial);
    }

    /// Cross products and quotients disagree on some pairs: a candidate the
    /// cross product ranks first has the larger quotient. The quotient
    /// decides, in either order.
    #[test]
    fn the_quotient_decides_where_cross_products_round_the_other_way() {
        let mut found = 0;
        for i in 1..2000u32 {
            let (h1, s1) = (1.0 + f64::from(i) * 1e-3, 3.0 + f64::from(i % 17) * 0.1);
            let (h2, s2) = (h1 * (1.0 + f64::EPSILON), s1 * (1.0 + f64::EPSILON));
            if (h1 * s2 < h2 * s1) != (h1 / s1 < h2 / s2) && h1 / s1 != h2 / s2 {
                found += 1;
                let want = if h1 / s1 < h2 / s2 { (h1, s1) } else { (h2, s2) };
                assert_eq!(cfl_min(cfl_min((0.0, 0.0), h1, s1), h2, s2), want);
                assert_eq!(cfl_min(cfl_min((0.0, 0.0), h2, s2), h1, s1), want);
            }
        }
        assert!(found > 0, "no pair where the cross product ranks the other way");
    }

    /// The same through `step_candidate`, which the kicks and the serial pass
    /// call: with energy bounds among the signal ones (some winning, some
    /// rising energies that must be skipped), chunk merging still gives the
    /// serial candidate.
    #[test]
    fn chunk_merged_step_candidate_is_the_serial_one() {
        let particles: Vec<(f64, f64, Rates<1, f64>)> = (0..60)
            .map(|i| {
                let h = 1.0 + (i % 7) as f64 * 0.25;
                let signal = if i % 11 == 0 { 0.0 } else { 2.0 * h / (1.0 + (i % 5) as f64) };
                // Falling energies with e / (-de) from 0.2 to 3, and rising ones.
                let de = if i % 3 == 0 { -(1.0 + (i % 4) as f64) } else { 0.5 };
                let e = 0.2 + (i % 13) as f64 * 0.2;
                (h, e, Rates { de, signal, ..Rates::default() })
            })
            .collect();
        let fold = |ps: &[(f64, f64, Rates<1, f64>)]| {
            ps.iter().fold((0.0, 0.0), |acc, (h, e, r)| step_candidate(acc, *h, *e, r))
        };
        let serial = fold(&particles);
        // An energy bound wins here (the signal bounds are 1/2 at the least).
        assert!(serial.0 / serial.1 < 0.5, "{serial:?}");
        let smallest = particles
            .iter()
            .flat_map(|(h, e, r)| {
                let signal = (r.signal > 0.0).then(|| h / r.signal);
                let energy = (r.de < 0.0).then(|| e / -r.de);
                signal.into_iter().chain(energy)
            })
            .fold(f64::INFINITY, f64::min);
        assert_eq!(serial.0 / serial.1, smallest);
        for chunk in [1, 4, 9, 16, 60] {
            let merged = particles.chunks(chunk).map(fold).fold((0.0, 0.0), |acc, (a, b)| cfl_min(acc, a, b));
            assert_eq!(merged, serial, "chunks of {chunk}");
        }
    }
}
