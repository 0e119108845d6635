//! Wall time against error on the 3D Sedov blast, with global and with
//! individual time steps: regenerates `docs/performance.md`, section 12
//! (its table and `docs/img/sedov3d_work_precision.svg`).
//!
//! ```text
//! cargo run --release --example sedov_work_precision -- --sizes 16,24,32,48 && \
//!     cp out/sedov_work_precision/sedov3d_work_precision.svg docs/img/
//! ```
//!
//! The blast of the validation issue: gamma 5/3, E = 1 in a unit periodic
//! box of density 1 and pressure 1e-6, t = 0.05, on a cubic lattice of N per
//! unit length; contact SPH with the limited gradient, the quintic kernel
//! at eta 1.2, CFL 0.8, total energy advanced. At each N both step modes
//! run one after the other, so their ratio is of one moment of the machine.
//! The error is L1(rho) of the particles over r < 1.2 R against the
//! similarity solution (`scene::radial::SedovScore`).
//!
//! Prints a Markdown table (N, mode, steps, evaluations, particle updates, wall time,
//! L1(rho), shock radius error, energy drift) and writes
//! `sedov3d_work_precision.csv` and `sedov3d_work_precision.svg` to `--out`
//! (default `out/sedov_work_precision`): L1(rho) against wall time, log-log,
//! with the peers' points at 32^3 and 64^3 (SWIFT's SPHENIX and GIZMO-MFM,
//! one thread, as measured on this kind of machine for issue 15, not in the
//! same run). `--threads` runs the loops on all cores (`rayon` feature).

#[path = "support/args.rs"]
mod args;
#[path = "support/plot.rs"]
mod plot;

use args::{Spec, fail};
use contact_sph::nalgebra::SVector;
use contact_sph::scene::lattice::LatticeKind;
use contact_sph::scene::multid::sedov;
use contact_sph::scene::radial::SedovScore;
use contact_sph::scene::{LimiterChoice, RunConfig, Sedov, Variant, simulate};
use contact_sph::{EnergyVariable, Execution, IndividualSteps, Quintic, Stepping, TimeStep};
use std::io::Write;

const GAMMA: f64 = 5.0 / 3.0;

/// The peers' (wall s, L1) points: SWIFT on one thread, from issue 15's figures.
const PEERS: [(&str, f64, f64); 3] =
    [("SWIFT SPHENIX 32^3", 7.6, 0.463), ("SWIFT SPHENIX 64^3", 71.0, 0.388), ("SWIFT GIZMO-MFM 32^3", 87.0, 0.359)];

fn main() {
    let spec = Spec::new("sedov_work_precision", "Wall time against L1(rho) on the 3D Sedov blast, both step modes.")
        .value("--sizes", "LIST", "particles per unit length, comma-separated (default 16,24,32)")
        .value("--out", "DIR", "where the table and diagram go (default out/sedov_work_precision)")
        .switch("--threads", "all cores (with the rayon feature)");
    let args = spec.parse_env();
    let sizes: Vec<f64> = args
        .list("--sizes")
        .unwrap_or(vec!["16", "24", "32"])
        .iter()
        .map(|s| s.parse::<f64>().ok().filter(|n| *n >= 8.0).unwrap_or_else(|| fail(&format!("--sizes: {s}"))))
        .collect();
    let out_dir = args.text("--out").unwrap_or("out/sedov_work_precision").to_string();
    std::fs::create_dir_all(&out_dir).unwrap_or_else(|e| fail(&format!("cannot create {out_dir}: {e}")));
    let csv_path = format!("{out_dir}/sedov3d_work_precision.csv");
    let mut csv = std::fs::File::create(&csv_path).unwrap_or_else(|e| fail(&format!("cannot write {csv_path}: {e}")));
    writeln!(csv, "n,mode,steps,updates,pair_solves,wall_s,l1_rho,radius_error,energy_drift").expect("write csv");
    let modes = [("global", Stepping::Global), ("individual", Stepping::Individual(IndividualSteps::new()))];
    let mut curves: Vec<plot::Curve> = modes
        .iter()
        .enumerate()
        .map(|(k, (name, _))| plot::Curve {
            label: format!("contact SPH, {name} steps"),
            points: vec![],
            colour: k + 1,
            markers: true,
        })
        .collect();
    println!("| N | steps | evaluations | particle updates | wall s | L1(rho) | shock radius | energy drift |");
    println!("|---|---|---|---|---|---|---|---|");
    for &n in &sizes {
        for (k, (name, stepping)) in modes.iter().enumerate() {
            let scene = sedov::<3>(GAMMA, LatticeKind::Cubic, n, 1.2, 1.0, 1.0, 1e-6, 2.5 / n)
                .unwrap_or_else(|e| fail(&e.to_string()));
            let cfg = RunConfig {
                variant: Variant::Contact(LimiterChoice::Gradient),
                energy: EnergyVariable::Total,
                stepping: *stepping,
                execution: if args.has("--threads") { Execution::Parallel } else { Execution::Serial },
                ..RunConfig::default()
            };
            let sys = scene.build().unwrap_or_else(|e| fail(&e.to_string()));
            eprint!("{n}^3 {name} ... ");
            let _ = std::io::stderr().flush();
            let out = simulate(sys, scene.boundary.clone(), scene.t_end, TimeStep::Cfl(0.8), &cfg, &mut |_| {})
                .unwrap_or_else(|e| fail(&format!("{n}^3 {name}: {e}")));
            let blast = Sedov::<3>::new(GAMMA, 1.0, 1.0, SVector::repeat(0.5)).unwrap_or_else(|e| fail(&e.to_string()));
            let s = SedovScore::measure(&out.system, &blast, scene.t_end, &Quintic);
            let radius = s.shock_radius / s.exact_radius - 1.0;
            let drift = (out.system.total_energy() - out.initial.total_energy()) / out.initial.total_energy();
            eprintln!("{:.2} s, L1(rho) {:.4}", out.wall_s, s.l1_rho);
            println!(
                "| {n}^3 {name} | {} | {} | {:.3e} | {:.2} | {:.4} | {:+.2} % | {drift:.1e} |",
                out.steps,
                out.evaluations,
                out.updates as f64,
                out.wall_s,
                s.l1_rho,
                100.0 * radius
            );
            writeln!(
                csv,
                "{n},{name},{},{},{},{},{},{radius},{drift}",
                out.steps, out.updates, out.pair_solves, out.wall_s, s.l1_rho
            )
            .expect("write csv");
            curves[k].points.push((out.wall_s, s.l1_rho));
        }
    }
    for (k, (label, wall, l1)) in PEERS.iter().enumerate() {
        curves.push(plot::Curve {
            label: format!("{label} (not side by side)"),
            points: vec![(*wall, *l1)],
            colour: k + 3,
            markers: true,
        });
    }
    let svg = format!("{out_dir}/sedov3d_work_precision.svg");
    if let Err(e) = plot::loglog(
        &svg,
        "Sedov 3D, t = 0.05: L1(rho) against wall time",
        "wall time [s]",
        "L1(rho), r < 1.2 R",
        &curves,
    ) {
        eprintln!("could not draw {svg}: {e}");
    }
    eprintln!("table in {csv_path}, diagram in {svg}");
}
