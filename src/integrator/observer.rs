//! What a run reports: each step's summary, the totals, and observers.

use crate::error::OutputError;
use crate::particles::ParticleSystem;
use crate::real::Real;

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Steps completed so far (this one included).
    pub step: u64,
    /// Time after the step.
    pub time: f64,
    /// The step's $\Delta t$.
    pub dt: f64,
    /// Interacting pairs at the evaluation that set the step's size.
    pub pairs: usize,
    /// Particle updates in the step: every fluid particle with global
    /// steps; with individual steps, the steps the particles ended in it
    /// (a particle on level $l$ ends $2^l$ in a base step).
    pub updates: u64,
}

/// Totals of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunStats {
    /// Steps taken.
    pub steps: u64,
    /// Pair interactions evaluated (every pair, every evaluation; with
    /// individual steps, the pairs with an active particle).
    pub pair_evaluations: u64,
    /// Particle updates (see [`StepInfo::updates`]).
    pub particle_updates: u64,
    /// Evaluations of the right-hand side (neighbour search, densities,
    /// pair terms): one per leapfrog step and two per SSP-RK2 step with
    /// global steps, one per sub-step (a time at which some particle ends a
    /// step) with individual steps.
    pub evaluations: u64,
}

/// Something that watches a run after every step. It may fail (an output
/// file that cannot be written): the run then stops with
/// [`StepError::Output`](crate::StepError::Output).
///
/// Closures `FnMut(&ParticleSystem, &StepInfo)` are observers that never
/// fail; the writers of [`output`](crate::output) are fallible ones.
pub trait Observer<const D: usize, T: Real = f64> {
    /// Called after every step with the consistent state.
    fn observe(&mut self, sys: &ParticleSystem<D, T>, info: &StepInfo) -> Result<(), OutputError>;
}

impl<const D: usize, T: Real> Observer<D, T> for () {
    #[inline(always)]
    fn observe(&mut self, _: &ParticleSystem<D, T>, _: &StepInfo) -> Result<(), OutputError> {
        Ok(())
    }
}

impl<const D: usize, T: Real, F: FnMut(&ParticleSystem<D, T>, &StepInfo)> Observer<D, T> for F {
    fn observe(&mut self, sys: &ParticleSystem<D, T>, info: &StepInfo) -> Result<(), OutputError> {
        self(sys, info);
        Ok(())
    }
}
