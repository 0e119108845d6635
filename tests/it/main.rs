//! The integration tests, one binary with a module per layer.
//!
//! Heavy simulation tests assume a release build: run them with the README's
//! command, `cargo test --release --features rayon,proptest,vtk`.

mod api;
mod boundary;
mod common;
mod conservation;
mod contact;
mod distributed;
mod f32;
mod individual;
mod integrator;
mod kernel;
mod kh;
mod limiter;
mod limiter_md;
mod multid;
mod neighbours;
mod problems;
mod resources;
mod riemann;
mod sph;
// Draws its tubes with `contact_sph::testing`: needs the `proptest` feature.
#[cfg(feature = "proptest")]
mod stress;
mod sum_order;
