//! Command-line parsing shared by the examples (no dependency: a handful of flags).
#![allow(dead_code)]

use contact_sph::gas::Primitive;
use contact_sph::scene::{
    BoundaryChoice, KernelChoice, LimiterChoice, RunConfig, RunReport, ShockTube, StepChoice, Variant, cases,
};
use contact_sph::{DensityMode, Execution, Method, Reconstruction, Weights};

/// What the flags asked for.
pub struct Options {
    pub tube: ShockTube,
    pub config: RunConfig,
    pub out: Option<String>,
    pub extra: Vec<(String, String)>,
}

/// Prints `message` and exits with status 2.
pub fn fail(message: &str) -> ! {
    eprintln!("error: {message}");
    std::process::exit(2)
}

fn number(flag: &str, v: &str) -> Result<f64, String> {
    v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| format!("{flag}: `{v}` is not a finite number"))
}

fn triple(flag: &str, v: &str) -> Result<Primitive<f64>, String> {
    let parts: Vec<&str> = v.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("{flag}: expected RHO,U,P, got `{v}`"));
    }
    Ok(Primitive::new(number(flag, parts[0])?, number(flag, parts[1])?, number(flag, parts[2])?))
}

fn pair(flag: &str, v: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = v.split(',').collect();
    if parts.len() != 2 {
        return Err(format!("{flag}: expected A,B, got `{v}`"));
    }
    Ok((number(flag, parts[0])?, number(flag, parts[1])?))
}

/// Parses the shock-tube flags; flags in `allowed_extra` are passed through.
pub fn parse_with(args: &[String], allowed_extra: &[&str]) -> Result<Options, String> {
    let mut case: Option<String> = None;
    let (mut left, mut right, mut gamma, mut domain, mut x0, mut t_end) = (None, None, None, None, None, None);
    let mut n: Option<usize> = None;
    let mut scheme = "contact".to_string();
    let mut limiter = LimiterChoice::Weno5Ad;
    let mut config = RunConfig::default();
    let (mut lambda, mut mu1) = (config.weights.lambda, config.weights.mu1);
    let mut h_factor: Option<f64> = None;
    let mut out = None;
    let mut extra = Vec::new();
    let mut paper = false;
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        if flag == "--threads" {
            config.execution = Execution::Parallel;
            continue;
        }
        if flag == "--paper" {
            paper = true;
            config.time_step = StepChoice::PaperOrCfl(contact_sph::scene::DEFAULT_CFL);
            continue;
        }
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--case" => case = Some(value.clone()),
            "--left" => left = Some(triple(flag, value)?),
            "--right" => right = Some(triple(flag, value)?),
            "--gamma" => gamma = Some(number(flag, value)?),
            "--domain" => domain = Some(pair(flag, value)?),
            "--x0" => x0 = Some(number(flag, value)?),
            "--t-end" => t_end = Some(number(flag, value)?),
            "--n" => {
                n = Some(
                    value
                        .parse()
                        .ok()
                        .filter(|&k| k >= 2)
                        .ok_or_else(|| format!("--n: `{value}` is not a count >= 2"))?,
                )
            }
            "--scheme" => scheme = value.clone(),
            "--limiter" => {
                limiter = LimiterChoice::parse(value)
                    .ok_or_else(|| format!("--limiter: unknown `{value}` (none|minmod|weno5|weno5-ad)"))?
            }
            "--lambda" => lambda = number(flag, value)?,
            "--mu1" => mu1 = number(flag, value)?,
            "--kernel" => {
                config.kernel = match value.as_str() {
                    "quintic" => KernelChoice::Quintic,
                    "cubic" => KernelChoice::Cubic,
                    _ => return Err(format!("--kernel: unknown `{value}` (quintic|cubic)")),
                }
            }
            "--h-factor" => h_factor = Some(number(flag, value)?),
            "--h" => {
                config.adaptive_h = match value.as_str() {
                    "adaptive" => true,
                    "fixed" => false,
                    _ => return Err(format!("--h: unknown `{value}` (fixed|adaptive)")),
                }
            }
            "--density" => {
                config.density = Some(match value.as_str() {
                    "summation" => DensityMode::Summation,
                    "continuity" => DensityMode::Continuity,
                    _ => return Err(format!("--density: unknown `{value}` (summation|continuity)")),
                })
            }
            "--dt" => {
                config.time_step = if value == "paper" {
                    StepChoice::PaperOrCfl(contact_sph::scene::DEFAULT_CFL)
                } else {
                    StepChoice::Fixed(number(flag, value)?)
                }
            }
            "--cfl" => config.time_step = StepChoice::Cfl(number(flag, value)?),
            "--method" => {
                config.method = match value.as_str() {
                    "leapfrog" => Method::Leapfrog,
                    "ssp-rk2" => Method::SspRk2,
                    _ => return Err(format!("--method: unknown `{value}` (leapfrog|ssp-rk2)")),
                }
            }
            "--boundary" => {
                config.boundary = match value.as_str() {
                    "none" => BoundaryChoice::None,
                    "dummy" => BoundaryChoice::Dummy,
                    "wall" => BoundaryChoice::Wall,
                    "periodic" => BoundaryChoice::Periodic,
                    _ => return Err(format!("--boundary: unknown `{value}` (none|dummy|wall|periodic)")),
                }
            }
            "--reconstruction" => {
                config.reconstruction = match value.as_str() {
                    "monotone" => Reconstruction::Monotone,
                    "contact-point" => Reconstruction::ContactPoint,
                    "extent" => Reconstruction::OwnExtent,
                    _ => return Err(format!("--reconstruction: unknown `{value}` (monotone|contact-point|extent)")),
                }
            }
            "--out" => out = Some(value.clone()),
            f if allowed_extra.contains(&f) => extra.push((f.to_string(), value.clone())),
            _ => return Err(format!("unknown flag {flag}")),
        }
    }
    config.variant = match scheme.as_str() {
        "sph" => Variant::Sph,
        "sph-av" => Variant::SphAv,
        "contact" => Variant::Contact(limiter),
        _ => return Err(format!("--scheme: unknown `{scheme}` (sph|sph-av|contact)")),
    };
    config.weights = Weights::new(lambda, mu1).map_err(|e| e.to_string())?;
    let mut tube = match case {
        Some(name) => {
            if left.is_some() || right.is_some() || gamma.is_some() || domain.is_some() || x0.is_some() {
                return Err("--case cannot be combined with --left/--right/--gamma/--domain/--x0".into());
            }
            cases::by_name(&name)
                .ok_or_else(|| format!("--case: unknown scene `{name}` (one of {})", cases::NAMES.join(", ")))?
        }
        None => {
            let missing = |what: &str| format!("a custom problem needs {what} (or give --case)");
            ShockTube::new(
                "custom",
                left.ok_or_else(|| missing("--left"))?,
                right.ok_or_else(|| missing("--right"))?,
                gamma.unwrap_or(1.4),
                domain.ok_or_else(|| missing("--domain"))?,
                x0.ok_or_else(|| missing("--x0"))?,
                t_end.ok_or_else(|| missing("--t-end"))?,
            )
        }
    };
    if paper {
        tube = tube.with_paper_settings();
    }
    if let Some(n) = n {
        tube = tube.with_particles(n);
    }
    if let Some(t) = t_end {
        tube = tube.with_t_end(t);
    }
    if let Some(eta) = h_factor {
        tube = tube.with_h_factor(eta);
    }
    tube.validate().map_err(|e| format!("invalid scene: {e}"))?;
    Ok(Options { tube, config, out, extra })
}

/// Parses the shock-tube flags.
pub fn parse(args: &[String]) -> Result<Options, String> {
    parse_with(args, &[])
}

fn json_number(x: f64) -> String {
    if x.is_finite() { format!("{x:e}") } else { "null".into() }
}

/// The report as one line of JSON.
pub fn report_json(r: &RunReport) -> String {
    format!(
        concat!(
            "{{\"case\":\"{}\",\"scheme\":\"{}\",\"limiter\":\"{}\",\"n\":{},\"steps\":{},\"pair_solves\":{},",
            "\"wall_s\":{},\"l1_rho\":{},\"l1_u\":{},\"l1_p\":{},\"window_n\":{},",
            "\"l1_rho_all\":{},\"l1_u_all\":{},\"l1_p_all\":{},\"tv_ratio\":{},\"shock_x\":{}}}"
        ),
        r.case,
        r.variant.scheme_name(),
        r.variant.limiter_name(),
        r.n,
        r.outcome.steps,
        r.outcome.pair_solves,
        json_number(r.outcome.wall_s),
        json_number(r.window.rho),
        json_number(r.window.u),
        json_number(r.window.p),
        r.window.n,
        json_number(r.whole.rho),
        json_number(r.whole.u),
        json_number(r.whole.p),
        json_number(r.tv_ratio),
        r.shock.map(json_number).unwrap_or_else(|| "null".into()),
    )
}
