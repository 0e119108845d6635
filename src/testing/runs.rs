//! Running whole systems under test: the first invalid field, and a run that
//! turns a panic into a failure message.

/// The first fluid field of `sys` that is not finite, or a density,
/// pressure, internal energy or smoothing length that is not positive,
/// described for a failure message.
pub fn invalid_field<const D: usize>(sys: &crate::particles::ParticleSystem<D, f64>) -> Option<String> {
    for i in 0..sys.len() {
        if sys.positions()[i].iter().any(|c| !c.is_finite()) {
            return Some(format!("particle {i}: position {:?}", sys.positions()[i].as_slice()));
        }
        if sys.velocities()[i].iter().any(|c| !c.is_finite()) {
            return Some(format!("particle {i}: velocity {:?}", sys.velocities()[i].as_slice()));
        }
        for (name, v) in [
            ("density", sys.densities()[i]),
            ("pressure", sys.pressures()[i]),
            ("internal energy", sys.internal_energies()[i]),
            ("smoothing length", sys.smoothing_lengths()[i]),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Some(format!("particle {i}: {name} {v}"));
            }
        }
    }
    None
}

/// What became of a checked run ([`run_checked`]).
#[derive(Debug)]
pub enum Outcome<const D: usize> {
    /// Every step done; after each, every field finite and $\rho$, $p$, $e$,
    /// $h$ positive. The final state.
    Finished(Box<crate::particles::ParticleSystem<D, f64>>),
    /// The crate refused with a typed error.
    Refused(crate::Error),
    /// What must never happen: a panic, or an invalid field after a step
    /// that reported success.
    Broken(String),
}

/// Runs `steps` steps of `scheme` with `boundary` on `sys` and checks every
/// field after each ([`invalid_field`]), catching panics: the harness of a
/// stress test, whose requirement is that a run finishes or refuses with a
/// typed error, never anything else.
pub fn run_checked<const D: usize, S, B>(
    scheme: S,
    boundary: B,
    sys: crate::particles::ParticleSystem<D, f64>,
    dt: crate::integrator::TimeStep<f64>,
    steps: usize,
) -> Outcome<D>
where
    S: crate::scheme::Scheme<D, f64>,
    B: crate::boundary::BoundaryHandler<D, f64>,
{
    run_checked_with(scheme, boundary, sys, dt, steps, crate::integrator::Stepping::Global)
}

/// [`run_checked`] with global or individual time steps. With individual
/// steps the run goes on until the particles have been updated as often
/// as `steps` global steps would update them (`steps` times the fluid
/// particles, in whole base steps): the same work, a longer time.
pub fn run_checked_with<const D: usize, S, B>(
    scheme: S,
    boundary: B,
    mut sys: crate::particles::ParticleSystem<D, f64>,
    dt: crate::integrator::TimeStep<f64>,
    steps: usize,
    stepping: crate::integrator::Stepping,
) -> Outcome<D>
where
    S: crate::scheme::Scheme<D, f64>,
    B: crate::boundary::BoundaryHandler<D, f64>,
{
    use std::panic::{AssertUnwindSafe, catch_unwind};
    type Checked<const D: usize> = Result<Result<crate::particles::ParticleSystem<D, f64>, String>, crate::Error>;
    let result = catch_unwind(AssertUnwindSafe(move || -> Checked<D> {
        let mut integ = crate::integrator::Integrator::new(scheme, boundary, dt, &mut sys)?.with_stepping(stepping)?;
        if let Some(bad) = invalid_field(&sys) {
            return Ok(Err(format!("after Integrator::new: {bad}")));
        }
        // Global steps update every particle once: this is `steps` steps.
        let work = steps as u64 * sys.len() as u64;
        while integ.stats().particle_updates < work {
            integ.step(&mut sys)?;
            if let Some(bad) = invalid_field(&sys) {
                return Ok(Err(format!("after step {} (t = {:e}): {bad}", integ.stats().steps, integ.time())));
            }
        }
        Ok(Ok(sys))
    }));
    match result {
        Ok(Ok(Ok(sys))) => Outcome::Finished(Box::new(sys)),
        Ok(Ok(Err(msg))) => Outcome::Broken(msg),
        Ok(Err(e)) => Outcome::Refused(e),
        Err(payload) => Outcome::Broken(format!("panic: {}", panic_text(payload.as_ref()))),
    }
}

/// The text of a caught panic.
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_string()
    }
}
