//! A model of the step time of a distributed 3D run on many ranks, from
//! figures measured on one machine: prints weak- and strong-scaling tables
//! (parallel efficiency on 16 to 4096 ranks, 1e6 to 1e9 particles).
//!
//! ```text
//! cargo run --release --example scaling_model -- --t-pp 7.8e-5 --bytes-per-copy 273 --exchanges 7.1
//! ```
//!
//! The model (`docs/performance.md`, "Distributed runs", has the measured
//! inputs and the tables). A rank owns $n = N/P$ particles in a cube of
//! side $L = n^{1/3}$ lattice spacings; its halo is every particle within
//! the reach $d$ (in spacings, `--reach`: 3.6 for the quintic at
//! $\eta = 1.2$ on uniform gas, 5.4 measured on the 3D Sedov blast, whose
//! hot centre raises the largest h a rank's halo test uses) of the cube: $H(n) = (L + 2d)^3 - L^3$ copies (the box
//! test of `distributed::Halo`, corners included). One step costs
//! $$T\_P = n\\, t\_{pp} \big(1 + \kappa\\, H(n)/n\big) +
//!   E \big((P - 1)\\, \alpha + b\\, H(n) / \beta\big),$$
//! the first term the particle work (`--t-pp` a particle-step on one core,
//! $\kappa$ = `--duplicate` the fraction of a copy's pair work done again on
//! the receiving rank: its pairs with the rank's own particles, evaluated
//! there as on the sender), the second the $E$ exchanges per step
//! (`--exchanges`), each a message to every other rank (the current halo
//! sends one to every rank, empty or not: latency $\alpha$, `--latency`)
//! and the halo's $b$ bytes per copy (`--bytes-per-copy`) at bandwidth
//! $\beta$ (`--bandwidth`). The efficiency is $E\_P = N t\_{pp} / (P\\, T\_P)$.
//!
//! Flags (all optional; defaults in brackets): `--t-pp S` [7.8e-5],
//! `--bytes-per-copy B` [273], `--exchanges E` [7.1], `--duplicate K` [0.05],
//! `--reach D` [5.4], `--latency S` [2e-6], `--bandwidth B/S` [1e10].

#[path = "support/args.rs"]
mod args;

use args::Spec;

/// The model's inputs.
struct Model {
    t_pp: f64,
    bytes_per_copy: f64,
    exchanges: f64,
    duplicate: f64,
    reach: f64,
    latency: f64,
    bandwidth: f64,
}

impl Model {
    /// Halo copies of a rank owning `n` particles: the shell of depth
    /// `reach` around its cube.
    fn halo(&self, n: f64) -> f64 {
        let side = n.cbrt();
        (side + 2.0 * self.reach).powi(3) - n
    }

    /// The step time on `ranks` ranks for `total` particles.
    fn step(&self, total: f64, ranks: f64) -> f64 {
        let n = total / ranks;
        let halo = if ranks > 1.0 { self.halo(n) } else { 0.0 };
        let work = n * self.t_pp * (1.0 + self.duplicate * halo / n);
        let comm = if ranks > 1.0 {
            self.exchanges * ((ranks - 1.0) * self.latency + self.bytes_per_copy * halo / self.bandwidth)
        } else {
            0.0
        };
        work + comm
    }

    fn efficiency(&self, total: f64, ranks: f64) -> f64 {
        total * self.t_pp / (ranks * self.step(total, ranks))
    }
}

fn main() {
    let spec = Spec::new("scaling_model", "The step time of a distributed 3D run on 16 to 4096 ranks, modelled.")
        .value("--t-pp", "S", "seconds per particle-step on one core (measured) [7.8e-5]")
        .value("--bytes-per-copy", "B", "bytes sent per halo copy per step (measured) [273]")
        .value("--exchanges", "E", "collective exchanges per step (measured) [7.1]")
        .value("--duplicate", "K", "fraction of a halo copy's pair work done again (measured) [0.05]")
        .value("--reach", "D", "halo depth in lattice spacings [5.4]")
        .value("--latency", "S", "network latency per message [2e-6]")
        .value("--bandwidth", "B/S", "network bandwidth per rank [1e10]");
    let a = spec.parse_env();
    let num = |name: &str, default: f64| a.number_where(name, "a number above 0", |x| x > 0.0).unwrap_or(default);
    let m = Model {
        t_pp: num("--t-pp", 7.8e-5),
        bytes_per_copy: num("--bytes-per-copy", 273.0),
        exchanges: num("--exchanges", 7.1),
        duplicate: a.number_where("--duplicate", "a number of at least 0", |x| x >= 0.0).unwrap_or(0.05),
        reach: num("--reach", 5.4),
        latency: num("--latency", 2e-6),
        bandwidth: num("--bandwidth", 1e10),
    };
    let ranks = [16.0, 64.0, 256.0, 1024.0, 4096.0];
    println!("weak scaling: efficiency at n particles per rank");
    print!("{:>12}", "n \\ P");
    ranks.iter().for_each(|p| print!("{p:>9}"));
    println!("{:>12}", "halo/n");
    for n in [1e4, 1e5, 1e6] {
        print!("{n:>12.0e}");
        ranks.iter().for_each(|&p| print!("{:>9.3}", m.efficiency(n * p, p)));
        println!("{:>12.3}", m.halo(n) / n);
    }
    println!("strong scaling: efficiency for N particles in total (step time in s)");
    print!("{:>12}", "N \\ P");
    ranks.iter().for_each(|p| print!("{p:>20}"));
    println!();
    for total in [1e6, 1e7, 1e8, 1e9] {
        print!("{total:>12.0e}");
        for &p in &ranks {
            print!("{:>9.3} ({:>8.3})", m.efficiency(total, p), m.step(total, p));
        }
        println!();
    }
}
