//! Runs one shock tube and reports, as one line of JSON on standard output.
//!
//! ```text
//! cargo run --release --example shock_tube -- --case T42 --scheme contact --limiter weno5-ad
//! cargo run --release --example shock_tube -- --left 1,0,1 --right 0.125,0,0.1 --gamma 1.4 \
//!     --domain -0.5,0.5 --x0 0 --t-end 0.2 --n 400 --scheme sph-av --out profile.csv
//! cargo run --release --example shock_tube -- --help
//! ```
//!
//! Flags (every one optional but `--case` or the custom problem):
//! - `--case NAME`: a named scene (T41 ... T45, T43g3, T42each, Toro1 ... Toro5,
//!   WC); or a custom problem: `--left RHO,U,P --right RHO,U,P --gamma G --domain A,B --x0 X --t-end T`
//! - `--n N`: about N particles (a named scene keeps its layout rule); `--t-end T`
//! - `--scheme sph|sph-av|contact`, `--limiter none|minmod|weno5|weno5-ad|gradient`
//! - `--lambda L --mu1 M`: contact SPH weights; `--reconstruction monotone|contact-point|extent`
//! - `--kernel quintic|cubic`, `--h-factor ETA` ($h = \eta\, m/\rho$), `--h fixed|adaptive`
//! - `--density summation|continuity`
//! - `--dt DT`, `--cfl C`, or `--dt paper` (the paper's step where it gives one)
//! - `--method leapfrog|ssp-rk2`: the time-stepping method (default leapfrog)
//! - `--timestep global|individual`: one step for all particles (default) or
//!   power-of-two individual steps (`Stepping::Individual`; leapfrog and a CFL step only),
//!   `--neighbour-levels A`: their limiter's factor $2^A$ between neighbours (default 1)
//! - `--paper`: the paper's $h_0$ and time step where it gives them
//! - `--boundary none|dummy|wall|periodic` (WC has its walls)
//! - `--threads` (all cores, with the `rayon` feature)
//! - `--out FILE.csv`: the final profile, header `x,rho,u,p,e,m,h`, sorted by x
//! - `--ranks N`: a distributed run (`ShockTube::run_distributed`) on N
//!   ranks, threads of this process; with `--mpi` (feature `mpi`) the ranks
//!   of the MPI job (`mpirun -np N ... --mpi --ranks N`). The tube's boundary
//!   (dummy particles, walls, periodic ends) as in one process; rank 0
//!   gathers the profile and writes the CSV and the JSON line, which gains
//!   `ranks`, `comm`, `bytes_per_step`, `exchanges_per_step`, `imbalance`,
//!   `halo_fraction` and `rebalances`. Tubes only (not WC); global steps.
//!   `--rebalance X`: decompose again above X times the mean count
//! - `--sum-order storage|id` (default storage): `id` sums in id order, as
//!   a distributed run does, so one process's CSV equals the MPI run's byte
//!   for byte
//!
//! The JSON line has `case, scheme, limiter, n, steps, updates` (particle
//! updates), `pair_solves, wall_s,
//! l1_rho, l1_u, l1_p, window_n`, the same errors over the whole domain, the
//! density's total variation against the exact one, and the shock position.
//! WC has no exact solution: its errors and total variation are against a
//! grid reference (4000 cells), its `shock_x` is `null`. `wall_s` times the
//! run alone. A bad flag or an invalid scene prints a message and exits with
//! status 2.

#[path = "support/cli.rs"]
mod cli;

use contact_sph::scene::{DistributedOutcome, profile_rows, write_csv};
use contact_sph::{Error, SumOrder};

fn main() {
    let spec = cli::Spec::new("shock_tube", "Runs one shock tube; one line of JSON on standard output.");
    let spec = cli::ranks::declare(cli::declare(cli::declare(spec, &cli::SCENE_FLAGS), &cli::RUN_FLAGS));
    let args = spec.parse_env();
    let mut opts = cli::parse_with(&args);
    let ranks = cli::ranks::parse(&args);
    if ranks.by_id {
        opts.config.sum_order = SumOrder::ById;
    }
    let reference = opts.scene.reference().unwrap_or_else(|e| cli::fail(&format!("no reference: {e}")));
    let (report, spread) = if ranks.ranks.is_some() {
        let cli::NamedScene::Tube(tube) = &opts.scene else {
            cli::fail("--ranks: shock tubes only (WC runs between its walls in one process)")
        };
        let run = |comm: &mut dyn contact_sph::comm::Communicator| -> Result<_, Error> {
            let (report, spread) = tube.run_distributed(comm, &opts.config, ranks.rebalance, &mut ())?;
            Ok((report.map(cli::SceneReport::from), spread))
        };
        match ranks.run(&run) {
            // An MPI rank other than 0: rank 0 reports.
            None => return,
            Some(Err(e)) => cli::fail(&format!("run failed: {e}")),
            Some(Ok((report, spread))) => (report.expect("rank 0 has the report"), Some(spread)),
        }
    } else {
        match opts.scene.run(&opts.config, &reference, &mut |_| {}) {
            Ok(r) => (r, None),
            Err(e) => cli::fail(&format!("run failed: {e}")),
        }
    };
    if let Some(path) = &opts.out {
        let file = std::fs::File::create(path).unwrap_or_else(|e| cli::fail(&format!("cannot write {path}: {e}")));
        write_csv(&profile_rows(&report.outcome.system), std::io::BufWriter::new(file))
            .unwrap_or_else(|e| cli::fail(&format!("cannot write {path}: {e}")));
    }
    let json = cli::report_json(&report);
    match spread {
        None => println!("{json}"),
        Some(d) => println!("{},{}}}", json.trim_end_matches('}'), spread_json(&d, ranks.mpi)),
    }
}

/// The distributed run's fields of the JSON line.
fn spread_json(d: &DistributedOutcome<1>, mpi: bool) -> String {
    format!(
        "\"ranks\":{},\"comm\":\"{}\",\"bytes_per_step\":{},\"exchanges_per_step\":{},\"imbalance\":{},\"halo_fraction\":{},\"rebalances\":{}",
        d.ranks,
        if mpi { "mpi" } else { "threads" },
        d.bytes_per_step,
        d.exchanges_per_step,
        d.imbalance,
        d.halo_fraction,
        d.rebalances
    )
}
