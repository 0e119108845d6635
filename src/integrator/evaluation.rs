//! One evaluation of the right-hand side, passes 1 to 5 (see the module
//! docs): boundary positions, neighbours, densities and pressures, boundary
//! states, the scheme's rates.

use super::{Integrator, SumOrder};
use crate::boundary::BoundaryHandler;
use crate::error::{ConfigError, StepError};
use crate::parallel::{CHUNK, for_each_chunk_triple_mut};
use crate::particles::{ParticleSystem, SmoothingLength, adaptive_h};
use crate::real::Real;
use crate::scheme::{DensityMode, Rates, Scheme, summation_density};
use nalgebra::SVector;

impl<const D: usize, T: Real, S: Scheme<D, T>, B: BoundaryHandler<D, T>> Integrator<D, S, B, T> {
    /// With summation density, the densities at $t = 0$ are the sums, not the
    /// builder's. The pressures given are kept and the internal energies
    /// follow from them: recomputing the pressures from the summed densities
    /// instead would put a spurious pressure jump wherever the summation
    /// smooths the density (at an initial discontinuity), and that launches
    /// acoustic noise from the first step.
    pub(super) fn initial_summation(&mut self, sys: &mut ParticleSystem<D, T>) -> Result<(), ConfigError> {
        let step_to_config = |e: StepError| match e {
            StepError::CoincidentParticles { i, j, .. } => ConfigError::CoincidentParticles { i, j },
            StepError::Boundary { source, .. } => ConfigError::Boundary(source),
            other => ConfigError::InitialState(Box::new(other)),
        };
        let pressures: Vec<T> = sys.p[..sys.len()].to_vec();
        self.prepare(sys, 0.0).map_err(step_to_config)?;
        let gas = *sys.gas();
        for (i, &p) in pressures.iter().enumerate() {
            sys.e[i] = gas.internal_energy(sys.rho[i], p);
            sys.p[i] = p;
        }
        if B::ACTIVE {
            self.boundary.update_states(sys, 0.0).map_err(ConfigError::Boundary)?;
        }
        self.fresh = true;
        Ok(())
    }

    /// Passes 1 to 4 of an evaluation: ghosts, neighbours, densities and pressures.
    pub(super) fn prepare(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), StepError> {
        if B::ACTIVE {
            self.boundary.update_positions(sys, time).map_err(|source| StepError::Boundary { source, time })?;
        }
        self.nbrs.update(sys, self.scheme.kernel(), self.exec).map_err(|c| StepError::CoincidentParticles {
            i: c.i,
            j: c.j,
            time,
        })?;
        if self.sum_order == SumOrder::ById {
            self.nbrs.order_by_keys(sys.len(), |keys| sys.order_keys(keys));
        }
        if self.scheme.density() == DensityMode::Summation {
            self.rho_sum.resize(sys.len(), T::zero());
            summation_density(
                self.scheme.kernel(),
                sys,
                &self.nbrs,
                self.exec,
                &mut self.density_loop,
                &mut self.rho_sum,
            )?;
        }
        self.settle(sys);
        if B::ACTIVE {
            self.boundary.update_states(sys, time).map_err(|source| StepError::Boundary { source, time })?;
        }
        Ok(())
    }

    /// The end of pass 3, in chunks on all threads: the summed densities
    /// (with summation density) and the smoothing lengths they give, then
    /// the pressures from the equation of state.
    fn settle(&self, sys: &mut ParticleSystem<D, T>) {
        let n = sys.len();
        let summed = (self.scheme.density() == DensityMode::Summation).then_some(&self.rho_sum[..]);
        let eta = match sys.smoothing_rule() {
            SmoothingLength::Adaptive { eta } if summed.is_some() => Some(eta),
            _ => None,
        };
        let gas = *sys.gas();
        let (m, e) = (&sys.m[..n], &sys.e[..n]);
        let slices = (&mut sys.rho[..n], &mut sys.h[..n], &mut sys.p[..n]);
        for_each_chunk_triple_mut(self.exec, slices, CHUNK, |start, rho, h, p| {
            for k in 0..rho.len() {
                let i = start + k;
                if let Some(sum) = summed {
                    rho[k] = sum[i];
                }
                if let Some(eta) = eta {
                    h[k] = adaptive_h::<T, D>(eta, m[i], rho[k]);
                }
                p[k] = gas.pressure(rho[k], e[i]);
            }
        });
    }

    /// Pass 5: the scheme's rates, counted.
    pub(super) fn evaluate(&mut self, sys: &ParticleSystem<D, T>, time: f64) -> Result<(), StepError> {
        self.rates.resize(sys.len(), Rates::default());
        if B::ACTIVE {
            let boundary = &mut self.boundary;
            let mut share = |sys: &ParticleSystem<D, T>, fields: usize, slopes: &mut [SVector<T, D>]| {
                boundary.share_slopes(sys, fields, slopes).map_err(|source| StepError::Boundary { source, time })
            };
            self.scheme.rates_sharing(sys, &self.nbrs, self.exec, time, &mut self.rates, &mut share)?;
        } else {
            self.scheme.rates(sys, &self.nbrs, self.exec, time, &mut self.rates)?;
        }
        self.stats.pair_evaluations += self.nbrs.pair_count() as u64;
        self.stats.evaluations += 1;
        Ok(())
    }
}
