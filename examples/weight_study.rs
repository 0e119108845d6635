//! The weights study: L1(rho) of contact SPH on the paper's tests over a grid
//! of lambda and mu1 (eqs. 3.2, 3.3), to choose the defaults.
//!
//! ```text
//! cargo run --release --example weight_study -- --cases T41,T42,T45 --limiter weno5-ad
//! ```
//!
//! For each (lambda, mu1) on the grid {0, 0.25, 0.5, 0.75, 1}^2 it prints the
//! L1 error of density over the window and the density's total variation over
//! the exact one, per scene, and the geometric mean of L1(rho) over the
//! scenes relative to the conservative weights (lambda = 0, mu1 = 1). Other
//! shock-tube flags (--h-factor, --cfl, --kernel, --boundary, ...) apply to
//! every run.
//!
//! The conservative weights run first; every other run of a scene may take at
//! most ten times their steps (no cap if they failed) and is reported as
//! "stalled" beyond that. (The
//! non-conservative corners, mu1 = 0 on the blast wave, would otherwise creep
//! towards the end time with ever smaller steps for hours.)

#[path = "support/cli.rs"]
mod cli;

use contact_sph::Weights;
use contact_sph::scene::{LimiterChoice, Variant, cases};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut names = "T41,T42,T45".to_string();
    let mut rest = vec!["--case".to_string(), "T42".to_string()];
    let mut limiter = LimiterChoice::Weno5Ad;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--cases" => names = it.next().cloned().unwrap_or_else(|| cli::fail("--cases needs a list")),
            "--limiter" => {
                let v = it.next().unwrap_or_else(|| cli::fail("--limiter needs a value"));
                limiter = LimiterChoice::parse(v).unwrap_or_else(|| cli::fail(&format!("unknown limiter {v}")));
            }
            _ => rest.push(a.clone()),
        }
    }
    let base = cli::parse(&rest).unwrap_or_else(|e| cli::fail(&e));
    let h_override = rest.iter().any(|a| a == "--h-factor").then_some(base.tube.h_factor);
    let scenes: Vec<_> = names
        .split(',')
        .map(|n| cases::by_name(n).unwrap_or_else(|| cli::fail(&format!("unknown scene {n}"))))
        .map(|t| match h_override {
            Some(eta) => t.with_h_factor(eta),
            None => t,
        })
        .collect();
    let grid = [0.0, 0.25, 0.5, 0.75, 1.0];
    let mut reference: Option<Vec<f64>> = None;
    // Steps of each scene's conservative run, to cap the others at ten times.
    let mut reference_steps: Vec<Option<u64>> = vec![None; scenes.len()];
    print!("{:>6} {:>5}", "lambda", "mu1");
    for s in &scenes {
        print!(" {:>10} {:>6}", format!("{}", s.name), "TV");
    }
    println!(" {:>9}", "gmean/ref");
    let mut rows = Vec::new();
    for &lambda in &grid {
        for &mu1 in grid.iter().rev() {
            let mut cfg = base.config;
            cfg.variant = Variant::Contact(limiter);
            cfg.weights = Weights::new(lambda, mu1).expect("grid weights are valid");
            let mut l1 = Vec::new();
            print!("{lambda:>6} {mu1:>5}");
            for (k, s) in scenes.iter().enumerate() {
                cfg.max_steps = reference_steps[k].map(|n| 10 * n);
                match s.run(&cfg, &mut |_| {}) {
                    Ok(r) => {
                        print!(" {:>10.3e} {:>6.3}", r.window.rho, r.tv_ratio);
                        l1.push(r.window.rho);
                        if lambda == 0.0 && mu1 == 1.0 {
                            reference_steps[k] = Some(r.outcome.steps);
                        }
                    }
                    Err(contact_sph::Error::Step(contact_sph::StepError::StepLimit { .. })) => {
                        print!(" {:>10} {:>6}", "stalled", "-");
                        l1.push(f64::NAN);
                    }
                    Err(_) => {
                        print!(" {:>10} {:>6}", "failed", "-");
                        l1.push(f64::NAN);
                    }
                }
            }
            if lambda == 0.0 && mu1 == 1.0 {
                reference = Some(l1.clone());
            }
            rows.push((lambda, mu1, l1));
            println!();
        }
    }
    if let Some(r) = reference {
        println!("\ngeometric mean of L1(rho) relative to lambda = 0, mu1 = 1:");
        for (lambda, mu1, l1) in rows {
            let g = (l1.iter().zip(&r).map(|(a, b)| (a / b).ln()).sum::<f64>() / l1.len() as f64).exp();
            println!("{lambda:>6} {mu1:>5} {g:>9.3}");
        }
    }
}
