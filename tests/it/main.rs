//! The integration tests, one binary with a module per layer.
//!
//! Heavy simulation tests assume a release build: run them with the README's
//! command, `cargo test --release --all-features`.

mod boundary;
mod common;
mod conservation;
mod contact;
mod integrator;
mod kernel;
mod limiter;
mod neighbours;
mod resources;
mod riemann;
mod sph;
mod stress;
