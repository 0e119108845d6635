//! Run time against error: for each variant and resolution, the wall time of
//! the solve and the L1 errors, on T42, T44 and T45 (or the scenes named).
//!
//! ```text
//! cargo run --release --example work_precision                 # N = 200 ... 12800, T42 T44 T45
//! cargo run --release --example work_precision -- --cases T41,T42 --max-n 3200 --out DIR
//! ```
//!
//! Writes `work_precision.csv` (scene, variant, n, steps, pair_solves, wall_s,
//! l1_rho, l1_u, l1_p) and one `<scene>_work_precision.svg` per scene: L1(rho)
//! against wall time, log-log, one line per variant. A variant that reaches a
//! given accuracy further left is the faster way to it. Progress goes to
//! standard error. Other shock-tube flags (--cfl, --h-factor, --threads, ...)
//! apply to every run.

#[path = "support/cli.rs"]
mod cli;
#[path = "support/plot.rs"]
mod plot;

use contact_sph::scene::{Variant, cases};
use std::io::Write;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut names = "T42,T44,T45".to_string();
    let mut out_dir = "out/work_precision".to_string();
    let mut max_n = 12_800usize;
    let mut rest = vec!["--case".to_string(), "T42".to_string()];
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().unwrap_or_else(|| cli::fail(&format!("{a} needs a value")));
        match a.as_str() {
            "--cases" => names = value(),
            "--out" => out_dir = value(),
            "--max-n" => max_n = value().parse().unwrap_or_else(|_| cli::fail("--max-n needs a count")),
            _ => rest.push(a.clone()),
        }
    }
    let base = cli::parse(&rest).unwrap_or_else(|e| cli::fail(&e));
    std::fs::create_dir_all(&out_dir).unwrap_or_else(|e| cli::fail(&format!("cannot create {out_dir}: {e}")));
    let csv_path = format!("{out_dir}/work_precision.csv");
    let mut csv =
        std::fs::File::create(&csv_path).unwrap_or_else(|e| cli::fail(&format!("cannot write {csv_path}: {e}")));
    writeln!(csv, "scene,variant,n,steps,pair_solves,wall_s,l1_rho,l1_u,l1_p").expect("write csv");
    let variants = Variant::CONVERGENT;
    let sizes: Vec<usize> =
        std::iter::successors(Some(200usize), |n| Some(n * 2)).take_while(|&n| n <= max_n).collect();
    for name in names.split(',') {
        let tube = cases::by_name(name).unwrap_or_else(|| cli::fail(&format!("unknown scene {name}")));
        let mut curves = Vec::new();
        for (k, variant) in variants.iter().enumerate() {
            let mut points = Vec::new();
            for &n in &sizes {
                let mut cfg = base.config;
                cfg.variant = *variant;
                eprint!("{name} {} N = {n} ... ", variant.label());
                let _ = std::io::stderr().flush();
                match tube.clone().with_particles(n).run(&cfg, &mut |_| {}) {
                    Ok(r) => {
                        eprintln!("{:.2} s, L1(rho) {:.3e}", r.outcome.wall_s, r.window.rho);
                        writeln!(
                            csv,
                            "{name},{},{},{},{},{},{},{},{}",
                            variant.label(),
                            r.n,
                            r.outcome.steps,
                            r.outcome.pair_solves,
                            r.outcome.wall_s,
                            r.window.rho,
                            r.window.u,
                            r.window.p
                        )
                        .expect("write csv");
                        points.push((r.outcome.wall_s, r.window.rho));
                    }
                    Err(e) => eprintln!("failed: {e}"),
                }
            }
            curves.push(plot::Curve { label: variant.label(), points, colour: k + 1, markers: true });
        }
        let svg = format!("{out_dir}/{name}_work_precision.svg");
        if let Err(e) = plot::loglog(
            &svg,
            &format!("{name}: L1(rho) against wall time"),
            "wall time of the solve [s]",
            "L1(rho)",
            &curves,
        ) {
            eprintln!("could not draw {svg}: {e}");
        }
    }
    eprintln!("table in {csv_path}, diagrams in {out_dir}/");
}
