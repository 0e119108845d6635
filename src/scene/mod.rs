//! Scenes: shock tubes, the paper's named cases, and comparison with the exact solution.
//!
//! A [`ShockTube`] describes a 1D Riemann problem on a finite domain and how to
//! lay particles on it; [`ShockTube::build`] makes the [`ParticleSystem`].
//! [`cases`] holds the paper's tests T41 to T45 and T43g3 and Toro's tests 1
//! to 5. [`ErrorNorms`] and [`ExactProfile`] measure a run against the exact solution.

mod acoustic;
pub mod analysis;
pub mod cases;
mod compare;
mod distributed_run;
mod exact;
mod gresho;
mod kelvin_helmholtz;
pub mod lattice;
pub mod multid;
mod noh;
mod piecewise;
mod quiet;
pub mod radial;
pub mod reference;
mod run;
mod sedov;
pub mod square;

pub use acoustic::AcousticWave;
pub use compare::{ErrorNorms, shock_position, total_variation};
pub use distributed_run::{DistributedOutcome, simulate_distributed};
pub use exact::{ExactProfile, ExactSolution, ExactState, PlanarRiemann};
pub use gresho::Gresho;
pub use kelvin_helmholtz::{
    KH_SEED_AMPLITUDE, KH_WAVENUMBER, LayerBounds, ShearLayer, ShearMode, kelvin_helmholtz, linear_growth_rate,
    mode_amplitude,
};
pub use noh::Noh;
pub use piecewise::PiecewiseScene;
pub use quiet::QuietGas;
pub use run::{
    BoundaryChoice, DEFAULT_CFL, KernelChoice, LimiterChoice, LimiterVisitor, RunConfig, RunOutcome, RunReport,
    StepChoice, Variant, simulate, simulate_observed, simulate_with, simulate_with_observer,
};
pub use sedov::Sedov;

use crate::error::{ConfigError, Quantity};
use crate::gas::{IdealGas, Primitive};
use crate::particles::{ParticleSystem, SmoothingLength};
use crate::real::{Real, lit, to_f64};
use nalgebra::SVector;

/// How particles are laid on the two sides of the initial discontinuity.
/// Particles sit at the centres of equal cells on each side, so the first
/// and last are half a spacing from the domain's ends and $x\_0$ falls on a
/// cell boundary. Each particle's mass is $\rho \Delta x$ of its side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Layout {
    /// `n` particles with one spacing over the whole domain.
    Uniform {
        /// Total number of particles.
        n: usize,
    },
    /// `left` particles evenly on the left of $x\_0$, `right` on the right.
    Counts {
        /// Particles left of $x\_0$.
        left: usize,
        /// Particles right of $x\_0$.
        right: usize,
    },
    /// `left` particles evenly on the left; on the right the spacing that
    /// gives the same mass, $\rho\_L \Delta x\_L / \rho\_R$, rounded to fill the side.
    EqualMass {
        /// Particles left of $x\_0$.
        left: usize,
    },
}

impl Layout {
    /// Particle counts on the left and right for a domain split at `x0`.
    pub fn counts(&self, tube: &ShockTube) -> (usize, usize) {
        let (a, b) = tube.domain;
        match *self {
            Layout::Uniform { n } => {
                let dx = (b - a) / n as f64;
                let left = ((tube.x0 - a) / dx).round() as usize;
                (left, n.saturating_sub(left))
            }
            Layout::Counts { left, right } => (left, right),
            Layout::EqualMass { left } => {
                let m = tube.left.rho * (tube.x0 - a) / left as f64;
                let dx_r = m / tube.right.rho;
                (left, ((b - tube.x0) / dx_r).round().max(1.0) as usize)
            }
        }
    }

    /// The same rule with about `n` particles in all, each side's count
    /// scaled in proportion.
    pub fn scaled(&self, n: usize, tube: &ShockTube) -> Layout {
        let (l, r) = self.counts(tube);
        let total = (l + r).max(1) as f64;
        let scale = |k: usize| ((k as f64 * n as f64 / total).round() as usize).max(1);
        match *self {
            Layout::Uniform { .. } => Layout::Uniform { n },
            Layout::Counts { .. } => Layout::Counts { left: scale(l), right: scale(r) },
            Layout::EqualMass { .. } => Layout::EqualMass { left: scale(l) },
        }
    }
}

/// A 1D Riemann problem on a finite domain, with its particle layout.
#[derive(Clone, Debug, PartialEq)]
pub struct ShockTube {
    /// A name for reports.
    pub name: String,
    /// State left of $x\_0$.
    pub left: Primitive<f64>,
    /// State right of $x\_0$.
    pub right: Primitive<f64>,
    /// Ratio of specific heats.
    pub gamma: f64,
    /// The domain $\[a, b\]$.
    pub domain: (f64, f64),
    /// The initial discontinuity.
    pub x0: f64,
    /// End time.
    pub t_end: f64,
    /// Particle layout.
    pub layout: Layout,
    /// $\eta$ in $h = \eta\\, m/\rho$ (the particle's own spacing times $\eta$).
    pub h_factor: f64,
    /// The paper's constant time step, where it gives one.
    pub paper_dt: Option<f64>,
    /// The paper's $h\_0 / \Delta x$, where it gives one.
    pub paper_h_factor: Option<f64>,
}

impl ShockTube {
    /// A shock tube with the default layout (uniform, 400 particles), the
    /// default $\eta$, no paper settings.
    pub fn new(
        name: impl Into<String>,
        left: Primitive<f64>,
        right: Primitive<f64>,
        gamma: f64,
        domain: (f64, f64),
        x0: f64,
        t_end: f64,
    ) -> Self {
        Self {
            name: name.into(),
            left,
            right,
            gamma,
            domain,
            x0,
            t_end,
            layout: Layout::Uniform { n: 400 },
            h_factor: DEFAULT_H_FACTOR,
            paper_dt: None,
            paper_h_factor: None,
        }
    }

    /// With this layout.
    pub fn with_layout(mut self, layout: Layout) -> Self {
        self.layout = layout;
        self
    }

    /// With about `n` particles in all, keeping the layout rule.
    pub fn with_particles(mut self, n: usize) -> Self {
        self.layout = self.layout.scaled(n, &self);
        self
    }

    /// A gas in one uniform state on `domain`: the tube with the same state
    /// on both sides, `n` particles at the centres of equal cells (masses
    /// $\rho\\,\Delta x$), no end time of its own (1). The scenes of gas at
    /// rest, reflection and piston start from it.
    pub fn uniform(state: Primitive<f64>, gamma: f64, domain: (f64, f64), n: usize) -> Self {
        let mid = 0.5 * (domain.0 + domain.1);
        Self::new("uniform", state, state, gamma, domain, mid, 1.0).with_layout(Layout::Uniform { n })
    }

    /// With this $\eta$.
    pub fn with_h_factor(mut self, eta: f64) -> Self {
        self.h_factor = eta;
        self
    }

    /// With the paper's $h\_0/\Delta x$ where it gives one (the time step is a
    /// run setting: [`StepChoice::PaperOrCfl`]).
    pub fn with_paper_settings(mut self) -> Self {
        if let Some(eta) = self.paper_h_factor {
            self.h_factor = eta;
        }
        self
    }

    /// With this end time.
    pub fn with_t_end(mut self, t_end: f64) -> Self {
        self.t_end = t_end;
        self
    }

    /// Checks the description: states valid, gamma above 1, $a \< x\_0 \< b$,
    /// positive end time and factor, at least one particle a side.
    pub fn validate(&self) -> Result<(), ConfigError> {
        IdealGas::new(self.gamma)?;
        for (name, s) in [("left", &self.left), ("right", &self.right)] {
            if let Some((q, v)) = s.invalid_field() {
                return Err(ConfigError::InvalidParameter {
                    name: if name == "left" { "left state" } else { "right state" },
                    value: v,
                    requirement: match q {
                        Quantity::Velocity => "velocity finite",
                        _ => "density and pressure positive and finite",
                    },
                });
            }
        }
        let (a, b) = self.domain;
        if !(a.is_finite() && b.is_finite() && a < self.x0 && self.x0 < b) {
            return Err(ConfigError::InvalidParameter {
                name: "x0",
                value: self.x0,
                requirement: "strictly inside a finite domain [a, b]",
            });
        }
        for (name, v) in [("t_end", self.t_end), ("h_factor", self.h_factor)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::InvalidParameter { name, value: v, requirement: "positive and finite" });
            }
        }
        let (l, r) = self.layout.counts(self);
        if l == 0 || r == 0 {
            return Err(ConfigError::InvalidParameter {
                name: "particle count",
                value: l.min(r) as f64,
                requirement: "at least one particle on each side",
            });
        }
        Ok(())
    }

    /// The gas.
    pub fn gas<T: Real>(&self) -> Result<IdealGas<T>, ConfigError> {
        IdealGas::new(lit(self.gamma))
    }

    /// Positions, masses and states of the particles, as `f64`:
    /// `(x, m, state)` per particle, left to right.
    pub fn particles(&self) -> Result<Vec<(f64, f64, Primitive<f64>)>, ConfigError> {
        self.validate()?;
        let (a, b) = self.domain;
        let (nl, nr) = self.layout.counts(self);
        let mut out = Vec::with_capacity(nl + nr);
        for (n, lo, hi, s) in [(nl, a, self.x0, self.left), (nr, self.x0, b, self.right)] {
            let dx = (hi - lo) / n as f64;
            for k in 0..n {
                out.push((lo + (k as f64 + 0.5) * dx, s.rho * dx, s));
            }
        }
        Ok(out)
    }

    /// The particle system at $t = 0$, with smoothing lengths
    /// $h = \eta\\, m / \rho$ and the given rule for how they evolve: the
    /// $\eta$ of an [`Adaptive`](SmoothingLength::Adaptive) rule, or the
    /// tube's [`h_factor`](ShockTube::h_factor) for fixed lengths.
    pub fn build<T: Real>(&self, rule: SmoothingLength<T>) -> Result<ParticleSystem<1, T>, ConfigError> {
        rule.validate()?;
        let parts = self.particles()?;
        let eta = match rule {
            SmoothingLength::Adaptive { eta } => to_f64(eta),
            SmoothingLength::Fixed => self.h_factor,
        };
        ParticleSystem::<1, T>::builder(self.gas()?)
            .positions(parts.iter().map(|&(x, _, _)| SVector::<T, 1>::new(lit(x))).collect())
            .velocities(parts.iter().map(|&(_, _, s)| SVector::<T, 1>::new(lit(s.u))).collect())
            .masses(parts.iter().map(|&(_, m, _)| lit(m)).collect())
            .densities(parts.iter().map(|&(_, _, s)| lit(s.rho)).collect())
            .pressures(parts.iter().map(|&(_, _, s)| lit(s.p)).collect())
            .smoothing_lengths(parts.iter().map(|&(_, m, s)| lit(eta * m / s.rho)).collect())
            .smoothing_rule(rule)
            .build()
    }

    /// The exact solution of the tube's Riemann problem.
    pub fn exact(&self) -> Result<ExactProfile, crate::Error> {
        ExactProfile::new(self)
    }

    /// The window over which accuracy is measured: the domain inset by 10% of
    /// its length at each end.
    pub fn window(&self) -> (f64, f64) {
        let (a, b) = self.domain;
        let l = b - a;
        (a + 0.1 * l, b - 0.1 * l)
    }
}

/// The default $\eta$ in $h = \eta\\, m/\rho$ (quintic kernel: a support of
/// $3.6$ particle spacings). Measured with limiter 1 (`docs/validation.md`):
/// $\eta = 1$ has lower L1(rho) on T41 and T45 (by 15 % and 18 %) but lets
/// T42's density oscillate (total variation 1.30 times the exact, against
/// 1.16) at a higher T42 error, and from 1.5 up every error grows (T42:
/// 3.2e-3 at 1.5 against 2.0e-3); wider kernels lower T42's total variation
/// only by letting particles pair at its contact.
pub const DEFAULT_H_FACTOR: f64 = 1.2;

/// `f64` view of a 1D system's fluid: positions and primitive states, sorted by position.
pub fn profile<T: Real>(sys: &ParticleSystem<1, T>) -> Vec<(f64, Primitive<f64>)> {
    let mut out: Vec<(f64, Primitive<f64>)> = (0..sys.len())
        .map(|i| {
            (
                to_f64(sys.positions()[i][0]),
                Primitive::new(to_f64(sys.densities()[i]), to_f64(sys.velocities()[i][0]), to_f64(sys.pressures()[i])),
            )
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// One fluid particle's state, as written to CSV profiles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileRow {
    /// Position.
    pub x: f64,
    /// Density.
    pub rho: f64,
    /// Velocity.
    pub u: f64,
    /// Pressure.
    pub p: f64,
    /// Specific internal energy.
    pub e: f64,
    /// Mass.
    pub m: f64,
    /// Smoothing length.
    pub h: f64,
}

/// Every fluid particle of a 1D system, sorted by position.
pub fn profile_rows<T: Real>(sys: &ParticleSystem<1, T>) -> Vec<ProfileRow> {
    let mut rows: Vec<ProfileRow> = (0..sys.len())
        .map(|i| ProfileRow {
            x: to_f64(sys.positions()[i][0]),
            rho: to_f64(sys.densities()[i]),
            u: to_f64(sys.velocities()[i][0]),
            p: to_f64(sys.pressures()[i]),
            e: to_f64(sys.internal_energies()[i]),
            m: to_f64(sys.masses()[i]),
            h: to_f64(sys.smoothing_lengths()[i]),
        })
        .collect();
    rows.sort_by(|a, b| a.x.total_cmp(&b.x));
    rows
}

/// Writes rows as CSV with the header `x,rho,u,p,e,m,h`.
pub fn write_csv(rows: &[ProfileRow], mut out: impl std::io::Write) -> std::io::Result<()> {
    writeln!(out, "x,rho,u,p,e,m,h")?;
    for r in rows {
        writeln!(out, "{},{},{},{},{},{},{}", r.x, r.rho, r.u, r.p, r.e, r.m, r.h)?;
    }
    Ok(())
}
