//! # contact-sph
//!
//! Contact smoothed particle hydrodynamics for inviscid compressible flow:
//! SPH in which every interacting pair of particles solves a 1D Riemann
//! problem at its contact point, after X. Zhang, H. Tian, L. Kuo and W. Chen,
//! *A contact SPH method with high-order limiters for simulation of inviscid
//! compressible flows*, Commun. Comput. Phys. 14 (2013) 425-442.
//!
//! The crate is built from four trait families, each a type parameter of the
//! scheme, so the innermost loop is statically dispatched and a stage that a
//! scene does not use costs nothing:
//!
//! | trait | implementations | off |
//! |---|---|---|
//! | [`Kernel`] | [`Quintic`] (the paper's), [`CubicSpline`] | - |
//! | [`RiemannSolver`] | [`ExactRiemannSolver`] (Toro, ch. 4) | - |
//! | [`Limiter`] | [`Minmod`], [`Weno5Minmod`], [`AntiDiffusiveWeno`] (limiters 1, 2, 3; in 2D and 3D [`Minmod`] per axis), [`LimitedGradient`] (any D) | [`NoLimiter`]: no slopes computed |
//! | [`BoundaryHandler`] | [`boundary::DummyParticles`], [`boundary::ReflectingWall`], [`boundary::Periodic`], composed per axis in any D by [`boundary::BoxBoundary`] | [`NoBoundary`]: no boundary work |
//!
//! Data, physics and time are kept apart: a [`ParticleSystem`] holds the
//! particles (structure of arrays, generic over dimension `D` and scalar
//! `T`), a [`Scheme`] ([`ContactSph`] or the conventional [`StandardSph`])
//! turns them into time derivatives, and the [`Integrator`] owns time
//! (kick-drift-kick leapfrog, one evaluation per step, or SSP-RK2; one step
//! for all particles or [individual power-of-two steps](Stepping::Individual)).
//! [`scene`] holds the paper's test cases, multi-dimensional scenes on
//! lattices ([`scene::multid`]), the standard multi-D problems with their
//! exact solutions ([`scene::Sedov`], [`scene::Noh`], [`scene::Gresho`], the
//! square test, Kelvin-Helmholtz with its linear theory
//! [`scene::ShearLayer`]) and the comparison with exact solutions
//! ([`scene::ErrorNorms`], [`scene::radial`]).
//!
//! # A first shock tube
//!
//! The paper's T42 (Sod's problem, 600 particles) with limiter 3, compared
//! with the exact solution:
//!
//! ```
//! use contact_sph::scene::{cases, LimiterChoice, RunConfig, Variant};
//!
//! let tube = cases::t42();
//! let cfg = RunConfig { variant: Variant::Contact(LimiterChoice::Weno5Ad), ..RunConfig::default() };
//! let report = tube.run(&cfg, &mut |_| {}).unwrap();
//! assert!(report.window.rho < 4e-3); // L1 error of density over the window
//! println!("{} steps, L1(rho) = {:.2e}", report.outcome.steps, report.window.rho);
//! ```
//!
//! # Building the pieces yourself
//!
//! The same kind of run from the parts: particles, a scheme, a boundary and
//! an integrator.
//!
//! ```
//! use contact_sph::boundary::DummyParticles;
//! use contact_sph::*;
//! use contact_sph::nalgebra::Vector1;
//!
//! // 200 particles: a Sod tube on [0, 1], equal spacing, h = 1.2 m / rho.
//! let gas = IdealGas::new(1.4).unwrap();
//! let n = 200;
//! let dx = 1.0 / n as f64;
//! let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dx).collect();
//! let (rho, p): (Vec<f64>, Vec<f64>) = x.iter().map(|&x| if x < 0.5 { (1.0, 1.0) } else { (0.125, 0.1) }).unzip();
//! let mut sys = ParticleSystem::<1>::builder(gas)
//!     .positions(x.iter().map(|&x| Vector1::new(x)).collect())
//!     .velocities(vec![Vector1::zeros(); n])
//!     .masses(rho.iter().map(|r| r * dx).collect())
//!     .densities(rho)
//!     .pressures(p)
//!     .smoothing_rule(SmoothingLength::Adaptive { eta: 1.2 })
//!     .build()
//!     .unwrap();
//!
//! // Contact SPH with the quintic kernel, the exact solver and minmod (limiter 1).
//! let scheme = ContactSph::<1>::with_limiter(Minmod);
//! let walls = DummyParticles::new(0.0, 1.0).unwrap();
//! let mut integrator = Integrator::new(scheme, walls, TimeStep::Cfl(0.3), &mut sys).unwrap();
//! let stats = integrator.run_until(&mut sys, 0.1, &mut ()).unwrap();
//! assert!(stats.steps > 0 && sys.densities().iter().all(|&r| r > 0.0));
//! ```
//!
//! # Composing a scheme
//!
//! Kernels, solvers and limiters are traits: bring your own. `examples/custom_scheme.rs`
//! plugs a van Leer limiter and an HLLC solver written in the example into
//! [`ContactSph`] with the cubic kernel, and checks the solver with the
//! crate's public property-test invariants (the `proptest` feature,
//! [`testing`](crate#features)). A line limiter is a [`limiter::LineLimiter`]
//! wrapped in [`limiter::OnLine`]; a solver implements [`RiemannSolver`]'s
//! `prepare` (what it wants to know of one side, computed once per particle
//! when it can be) and `contact` (the pair's $p^\*$ and $u^\*$).
//!
//! # Conventions
//! - $h$ is the smoothing length; the kernel's support is `support()` $h$
//!   ($3h$ quintic, $2h$ cubic); pairs use $h\_{ij} = (h\_i + h\_j)/2$.
//! - A pair $(i, j)$ is a Riemann problem on the axis from $i$ to $j$; the
//!   left state is $i$'s. See [`riemann`] and [`scheme::ContactSph`].
//! - Errors are data: [`ConfigError`] before a run, [`StepError`] during one
//!   (naming the particle, the quantity and the time), [`RiemannError`] from a
//!   solver, joined in [`Error`]. Library code never panics on bad input and
//!   never returns a NaN as a result.
//!
//! # Features
//! - `rayon`: the pair and particle loops run on all cores
//!   ([`Execution::Parallel`]); the results are bitwise those of one thread.
//! - `proptest`: public strategies for Riemann problems and invariant checks
//!   for any [`RiemannSolver`] (`contact_sph::testing`).
//! - `vtk`: VTK output (`.vtu` files and a `.pvd` series) in [`output`].
//! - `mpi`: distributed runs over MPI ([`comm`]'s `MpiCommunicator`, through
//!   the `mpi` crate; needs an MPI library and libclang). Without it,
//!   [`distributed`] runs on [`comm::SingleProcess`] or on threads
//!   ([`comm::ThreadGroup`]), with the same results.
//!
//! The longer story, with the validation figures and the performance
//! measurements, is in the repository's `docs/`.
#![deny(missing_docs)]
#![forbid(unsafe_code)]
// `!(x > 0.0)` is how the crate says "not positive, or NaN": the negated
// comparison is the point, and `partial_cmp` would hide it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod boundary;
pub mod comm;
pub mod decomp;
pub mod dim;
pub mod distributed;
pub mod error;
pub mod gas;
pub mod integrator;
pub mod kernel;
pub mod limiter;
pub mod output;
pub mod parallel;
pub mod particles;
pub mod real;
pub mod riemann;
pub mod scene;
pub mod scheme;
#[cfg(feature = "proptest")]
pub mod testing;

/// The README's code, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

/// nalgebra, whose `SVector` is the crate's point and vector type: use this
/// re-export to get the version the crate's API is built on.
pub use nalgebra;
/// proptest, whose strategies [`testing`] returns (with the `proptest` feature).
#[cfg(feature = "proptest")]
pub use proptest;

pub use boundary::{BoundaryHandler, NoBoundary};
pub use error::{BoundaryError, CommError, ConfigError, Error, Quantity, StepError};
pub use gas::{IdealGas, Primitive};
pub use integrator::{
    EnergyVariable, IndividualSteps, Integrator, Method, Observer, RunStats, StepInfo, Stepping, SumOrder, TimeStep,
};
pub use kernel::{CubicSpline, Kernel, Quintic, RadialShape};
pub use limiter::{AntiDiffusiveWeno, LimitedGradient, Limiter, Minmod, NoLimiter, Weno5Minmod};
pub use parallel::Execution;
pub use particles::{ParticleSystem, SmoothingLength};
pub use real::Real;
pub use riemann::{Contact, ExactRiemannSolver, RiemannError, RiemannSampler, RiemannSolver, StarState};
pub use scheme::{
    ArtificialViscosity, ContactSph, DensityMode, Reconstruction, Scheme, SlopeShare, SphForm, StandardSph,
    VacuumTreatment, Weights,
};
