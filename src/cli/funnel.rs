//! `pendulum funnel PRESET`: the funnel {x̄ᵀS(t)x̄ ≤ ρ(t)} of a TVLQR preset along its nominal
//! trajectory (`docs/funnels.md`), by the reference's probabilistic method; `--out` writes the
//! reference's funnel CSV, `--verify N` simulates N starts inside the funnel at chosen knots.

use super::CliError;
use super::common::ProfileArgs;
use super::paths::Files;
use crate::analysis::plot::roa::{EllipseCurve, PhasePlot, plot_phase};
use crate::controllers::build::{build_tvlqr, resolve_preset};
use crate::controllers::preset::Preset;
use crate::roa::{self, funnel, funnel_sos};
use clap::{Args, ValueEnum};
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Funnel method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FunnelMethod {
    /// Simulations backwards over the knots (the reference's `TVprobRhoComputation`).
    Probabilistic,
    /// Bilinear SOS alternation per knot (the reference's `TVsosRhoComputation`; needs the
    /// `sos` feature).
    Sos,
}

/// Arguments of `pendulum funnel`.
#[derive(Debug, Clone, Args)]
pub struct FunnelArgs {
    /// A `tvlqr` preset (name or path).
    pub preset: String,
    /// Profile and overrides.
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Method.
    #[arg(long, value_enum, default_value = "probabilistic")]
    pub method: FunnelMethod,
    /// Simulations per knot (≥ 1) [default: 100, the reference's].
    #[arg(long)]
    pub simulations: Option<usize>,
    /// sos: drop the multiplier's coefficients with |c| ≤ C before each ρ step (the
    /// reference's code says 4 but discards the result; default 0, as it computes).
    #[arg(long, value_name = "C", default_value_t = 0.0)]
    pub drop_small_coefficients: f64,
    /// Take the funnel from a stored CSV (ours or the reference's) instead of estimating it,
    /// to verify or plot it; its N columns are N equally spaced knots over the nominal.
    #[arg(long, value_name = "FILE.csv")]
    pub from: Option<PathBuf>,
    /// Seed of the samples (numpy's legacy generator).
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// ρ at the last knot: a number, or `sampling` / `sos-equality` (the top LQR's estimate,
    /// `pendulum roa`; the reference uses sos-equality). Default: sos-equality when this build
    /// has the SDP solver, else sampling.
    #[arg(long)]
    pub rho_final: Option<String>,
    /// Knots: N equally spaced times over the nominal (the reference's N = 60); default: the
    /// nominal's rows.
    #[arg(long, value_name = "N")]
    pub knots: Option<usize>,
    /// Write the funnel CSV (the reference's format).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Simulate N starts inside the funnel at each knot of --verify-knots.
    #[arg(long, value_name = "N")]
    pub verify: Option<usize>,
    /// The knots --verify starts from (default: 0, 20, 40, … as the reference's example).
    #[arg(long, value_delimiter = ',', value_name = "K,K,…")]
    pub verify_knots: Option<Vec<usize>>,
    /// Draw the ellipses along the nominal in the phase plane (θ, θ̇) into a PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Write a JSON summary (`-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// ρ_f and where it came from.
fn rho_final(
    a: &FunnelArgs,
    plant: &crate::plant::ReferencePlant,
    params: &crate::plant::PendulumParams,
    lqr: &crate::controllers::lqr::Lqr,
    limit_nm: f64,
) -> Result<(f64, String), CliError> {
    let default = if cfg!(feature = "sos") { "sos-equality" } else { "sampling" };
    let spec = a.rho_final.clone().unwrap_or_else(|| default.to_string());
    match spec.as_str() {
        "sampling" => {
            let r = roa::najafi(plant, lqr, super::roa::DEFAULT_SAMPLES, 0).map_err(CliError::failed)?;
            Ok((r.rho, format!("sampling ({} samples, seed 0) of the goal LQR", super::roa::DEFAULT_SAMPLES)))
        }
        "sos-equality" => {
            let (s, k) = (lqr.s(), lqr.k());
            let cl =
                roa::sos::ClosedLoop::new(params, limit_nm, [k[0], k[1]], [s[(0, 0)], s[(0, 1)], s[(1, 0)], s[(1, 1)]]);
            let e = roa::sos::equality(&cl).map_err(|e| CliError::failed(format!("--rho-final sos-equality: {e}")))?;
            Ok((e.rho, "sos-equality of the goal LQR".into()))
        }
        other => match other.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok((v, "given".into())),
            _ => Err(CliError::Input(format!(
                "--rho-final '{other}' (accepted: a number > 0, 'sampling' or 'sos-equality')"
            ))),
        },
    }
}

/// `ρ(t₀) = …, S(t₀) = [[…]]` of a funnel.
fn start_line(f: &funnel::Funnel) -> String {
    let s = f.s[0];
    format!("ρ(t₀) = {:.6}, S(t₀) = [[{:.4}, {:.4}], [{:.4}, {:.4}]]", f.rho[0], s[0], s[1], s[2], s[3])
}

/// The reference's number of simulations per knot (`verify_tvlqr_roa.py`).
pub const DEFAULT_SIMULATIONS: usize = 100;

/// Run `pendulum funnel`.
pub fn run(a: &FunnelArgs) -> Result<ExitCode, CliError> {
    Files::new()
        .profile(&a.profile)
        .input("--from", a.from.as_deref())
        .output("--out", a.out.as_deref())
        .output("--json", a.json.as_deref())
        .output("--plot", a.plot.as_deref())
        .check()?;
    if a.from.is_some() && (a.knots.is_some() || a.rho_final.is_some() || a.simulations.is_some()) {
        return Err(CliError::Input(
            "--from takes the funnel as stored: --knots, --rho-final and --simulations do not apply to it".into(),
        ));
    }
    if a.method == FunnelMethod::Sos && a.simulations.is_some() {
        return Err(CliError::Input("--simulations applies to --method probabilistic only".into()));
    }
    if !(a.drop_small_coefficients.is_finite() && a.drop_small_coefficients >= 0.0) {
        return Err(CliError::Input(format!(
            "--drop-small-coefficients {} (accepted: a number ≥ 0)",
            a.drop_small_coefficients
        )));
    }
    let simulations = a.simulations.unwrap_or(DEFAULT_SIMULATIONS);
    if simulations == 0 {
        return Err(CliError::Input("--simulations 0: the number of simulations per knot must be ≥ 1".into()));
    }
    if a.verify == Some(0) {
        return Err(CliError::Input("--verify 0: the number of starts must be ≥ 1".into()));
    }
    let profile = a.profile.load()?;
    let path = resolve_preset(&a.preset, None).map_err(|e| CliError::Input(format!("preset '{}': {e}", a.preset)))?;
    let preset = Preset::load(&path).map_err(|e| CliError::Input(format!("preset '{}': {e}", a.preset)))?;
    let tvlqr = build_tvlqr(&preset, &profile.pendulum, profile.torque_limit)
        .map_err(|e| CliError::Input(format!("preset '{}' on profile '{}': {e}", a.preset, profile.name)))?;
    if a.knots.is_some_and(|n| n < 2) {
        return Err(CliError::Input("--knots: a funnel needs at least 2 knots".into()));
    }
    let stored = match &a.from {
        Some(p) => Some(funnel::Funnel::read_csv(p).map_err(CliError::input)?),
        None => None,
    };
    let n_knots = stored.as_ref().map(|f| f.rho.len()).or(a.knots).unwrap_or_else(|| tvlqr.trajectory().len());
    if n_knots < 2 {
        return Err(CliError::Input(format!(
            "preset '{}': its trajectory has {n_knots} knot(s); a funnel needs at least 2",
            a.preset
        )));
    }
    let knots: Vec<usize> = match &a.verify_knots {
        Some(k) => {
            if let Some(bad) = k.iter().find(|&&k| k >= n_knots) {
                return Err(CliError::Input(format!(
                    "--verify-knots {bad}: the trajectory has knots 0 … {} (accepted: 0 ≤ k < {n_knots})",
                    n_knots - 1
                )));
            }
            k.clone()
        }
        None => (0..n_knots).step_by(20).collect(),
    };
    let plant = profile.reference_plant();
    let limit = profile.torque_limit.lowered(preset.torque_limit_nm).unwrap_or(profile.torque_limit);
    let (f, mut report, mut summary) = match stored {
        Some(mut f) => {
            let nominal = tvlqr.trajectory();
            let (t0, tf) = (nominal.start_time_s(), nominal.end_time_s());
            f.time_s = (0..n_knots).map(|i| t0 + (tf - t0) * i as f64 / (n_knots - 1) as f64).collect();
            let from = a.from.as_deref().map(|p| p.display().to_string()).unwrap_or_default();
            let report = format!(
                "funnel of '{}' on profile '{}' (τmax {} N·m) from {from}, {n_knots} knots over the nominal:\n  \
                 ρ(t₀) = {:.6}, ρ(t_f) = {:.6}, S(t₀) = [[{:.4}, {:.4}], [{:.4}, {:.4}]]",
                a.preset,
                profile.name,
                limit.nm(),
                f.rho[0],
                f.rho[n_knots - 1],
                f.s[0][0],
                f.s[0][1],
                f.s[0][2],
                f.s[0][3]
            );
            let summary = json!({
                "method": "stored",
                "from": from,
                "preset": a.preset,
                "profile": profile.name,
                "torque_limit_nm": limit.nm(),
                "knots": n_knots,
                "time_s": f.time_s,
                "rho": f.rho,
                "S": f.s,
            });
            (f, report, summary)
        }
        None if a.method == FunnelMethod::Sos => {
            let (rho_f, rho_f_source) = rho_final(a, &plant, &profile.pendulum, tvlqr.goal_lqr(), limit.nm())?;
            let rows = tvlqr.trajectory().time_s();
            let (t0, tf) = (rows[0], rows[rows.len() - 1]);
            let time: Vec<f64> = match a.knots {
                Some(n) => (0..n).map(|i| t0 + (tf - t0) * i as f64 / (n - 1) as f64).collect(),
                None => rows.to_vec(),
            };
            let settings =
                funnel_sos::SosFunnelSettings { drop_below: a.drop_small_coefficients, ..Default::default() };
            let started = Instant::now();
            let r = funnel_sos::sos_funnel(&profile.pendulum, &tvlqr, limit.nm(), &time, rho_f, settings)
                .map_err(CliError::failed)?;
            let solve_time_s = started.elapsed().as_secs_f64();
            let f = r.funnel;
            let report = format!(
                "funnel of '{}' on profile '{}' (τmax {} N·m), sos, {n_knots} knots, coefficients |c| ≤ {} dropped:\n  \
                 ρ_f = {:.6} ({rho_f_source})\n  {}\n  \
                 {} passes (Σρ {:?}), {} SDPs, {} failed ρ steps\n  solve time {:.3} s",
                a.preset,
                profile.name,
                limit.nm(),
                a.drop_small_coefficients,
                rho_f,
                start_line(&f),
                r.passes,
                r.sums.iter().map(|s| (s * 1e4).round() / 1e4).collect::<Vec<_>>(),
                r.sdps,
                r.failed_rho_steps,
                solve_time_s
            );
            let summary = json!({
                "method": "sos",
                "preset": a.preset,
                "profile": profile.name,
                "torque_limit_nm": limit.nm(),
                "knots": n_knots,
                "drop_small_coefficients": a.drop_small_coefficients,
                "rho_final": rho_f,
                "rho_final_source": rho_f_source,
                "passes": r.passes,
                "sums": r.sums,
                "sdps": r.sdps,
                "failed_rho_steps": r.failed_rho_steps,
                "time_s": f.time_s,
                "rho": f.rho,
                "S": f.s,
                "solve_time_s": solve_time_s,
            });
            (f, report, summary)
        }
        None => {
            let (rho_f, rho_f_source) = rho_final(a, &plant, &profile.pendulum, tvlqr.goal_lqr(), limit.nm())?;
            let t0 = Instant::now();
            let f =
                funnel::probabilistic(&plant, &tvlqr, a.knots, rho_f, simulations, a.seed).map_err(CliError::failed)?;
            let solve_time_s = t0.elapsed().as_secs_f64();
            let report = format!(
                "funnel of '{}' on profile '{}' (τmax {} N·m), probabilistic, {} knots, {} simulations per knot, seed {}:\n  \
                 ρ_f = {:.6} ({rho_f_source})\n  {}\n  \
                 ρ over the knots: min {:.6}, max {:.6}\n  solve time {:.3} s",
                a.preset,
                profile.name,
                limit.nm(),
                n_knots,
                simulations,
                a.seed,
                rho_f,
                start_line(&f),
                f.rho.iter().copied().fold(f64::INFINITY, f64::min),
                f.rho.iter().copied().fold(0.0, f64::max),
                solve_time_s
            );
            let summary = json!({
                "method": "probabilistic",
                "preset": a.preset,
                "profile": profile.name,
                "torque_limit_nm": limit.nm(),
                "knots": n_knots,
                "simulations": simulations,
                "seed": a.seed,
                "rho_final": rho_f,
                "rho_final_source": rho_f_source,
                "time_s": f.time_s,
                "rho": f.rho,
                "S": f.s,
                "solve_time_s": solve_time_s,
            });
            (f, report, summary)
        }
    };
    if let Some(n) = a.verify {
        let checks =
            funnel::verify_funnel(&plant, &tvlqr, &f, &knots, n, a.seed.wrapping_add(1)).map_err(CliError::failed)?;
        report +=
            &format!("\n  verification ({n} starts per knot, knot by knot to the end, then 5 s under the goal LQR):");
        for c in &checks {
            report += &format!(
                "\n    knot {:>3} (t = {:.3} s): stayed in the funnel {}/{n}, reached the goal {}/{n}",
                c.knot, f.time_s[c.knot], c.stayed, c.reached
            );
        }
        summary["verify"] = json!(
            checks
                .iter()
                .map(|c| json!({"knot": c.knot, "time_s": f.time_s[c.knot], "starts": n,
                "stayed_fraction": c.stayed as f64 / n as f64, "reached_fraction": c.reached as f64 / n as f64}))
                .collect::<Vec<_>>()
        );
    }
    if let Some(out) = &a.plot {
        let x0: Vec<(f64, f64)> = f
            .time_s
            .iter()
            .map(|&t| {
                let p = tvlqr.trajectory().sample(t);
                (p.pos_rad, p.vel_rad_s)
            })
            .collect();
        let curves = (0..f.rho.len())
            .map(|k| EllipseCurve {
                s: f.s[k],
                level: f.rho[k],
                label: format!("funnel, {} knots", f.rho.len()),
                dashed: false,
                center: [x0[k].0, x0[k].1],
            })
            .collect();
        let nominal = tvlqr.trajectory();
        let line = nominal.pos_rad().iter().copied().zip(nominal.vel_rad_s().iter().copied()).collect();
        let plot = PhasePlot {
            title: match &a.from {
                Some(p) => format!("funnel of '{}' ({})", a.preset, p.display()),
                None => format!("funnel of '{}' (probabilistic, {simulations} simulations per knot)", a.preset),
            },
            x_label: "θ [rad]".into(),
            curves,
            lines: vec![(line, "nominal".into())],
            points: Vec::new(),
        };
        plot_phase(&plot, out).map_err(|e| CliError::Failed(format!("--plot {}: {e}", out.display())))?;
        report += &format!("\n  wrote {}", out.display());
    }
    if let Some(out) = &a.out {
        super::paths::write_atomic_with(out, |tmp| std::fs::write(tmp, f.to_csv()))?;
        report += &format!("\n  wrote {}", out.display());
    }
    super::paths::finish_with_report(a.json.as_deref(), &summary, &report)
}
