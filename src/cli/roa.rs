//! `pendulum roa PRESET`: the region of attraction {x̄ᵀSx̄ ≤ ρ} of an LQR preset around the top
//! on the profile's pendulum (`docs/roa.md`), by Najafi's sampling as the reference's
//! `najafi_based_sampling`, or by the reference's SOS programs (`sos-line-search`,
//! `sos-equality`, solved by clarabel); `--verify N` simulates N starts inside and N in the
//! shell ρ < V ≤ 1.2ρ and finds the largest simulation-verified level. `--json FILE|-` writes method, rho, S (row-major), K, solve_time_s, and
//! samples (sampling) or the SDP sizes (SOS).

use super::CliError;
use super::common::ProfileArgs;
use super::paths::Files;
use crate::analysis::plot::roa::{EllipseCurve, plot_roa};
use crate::controllers::lqr::LqrWeights;
use crate::controllers::{Preset, PresetSpec, resolve_preset};
use crate::roa::{self, GOAL_ANGLE_RAD, GOAL_VEL_RAD_S, HOLD_S, VERIFY_DT_S, VERIFY_TF_S, sos};
use clap::{Args, ValueEnum};
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Samples of the sampling method unless `--samples` says otherwise.
pub const DEFAULT_SAMPLES: usize = 10_000;

/// Estimation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Najafi's sampling (the reference's `najafi_based_sampling`).
    Sampling,
    /// Bisection of ρ with an SOS verification per level (the reference's `SOSlineSearch`).
    SosLineSearch,
    /// One SDP, the equality-constrained formulation (the reference's `SOSequalityConstrained`).
    SosEquality,
}

impl Method {
    /// The name on the command line and in the JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Sampling => "sampling",
            Method::SosLineSearch => "sos-line-search",
            Method::SosEquality => "sos-equality",
        }
    }
}

/// Arguments of `pendulum roa`.
#[derive(Debug, Clone, Args)]
pub struct RoaArgs {
    /// An `lqr` preset (name or path), or a `combined` preset whose second part is one.
    pub preset: String,
    /// Profile and overrides.
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Method.
    #[arg(long, value_enum, default_value = "sampling")]
    pub method: Method,
    /// Number of samples (≥ 1; sampling only) [default: 10000].
    #[arg(long)]
    pub samples: Option<usize>,
    /// Seed of numpy's legacy generator (np.random.seed).
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Simulate N starts inside the ellipse and N in the shell ρ < V ≤ 1.2ρ.
    #[arg(long, value_name = "N")]
    pub verify: Option<usize>,
    /// sos-line-search: solve every midpoint's SDP, also those a counterexample point of the
    /// Taylor model already refutes (the reference's way; slower, same midpoints).
    #[arg(long)]
    pub no_screen: bool,
    /// Store ρ in a copy of PRESET (a `combined` preset whose `[switch] when = "inside_roa"`):
    /// `controllers/<PRESET>-roa.toml` in the working directory (never over a file; found
    /// before the bundled presets), its `rho_factor` kept.
    #[arg(long)]
    pub save_preset: bool,
    /// Draw the ellipse (and, with --verify, the simulated level; for the line search the
    /// screen's counterexample) in the phase plane into a PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Write a JSON summary (`-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// The LQR weights of a preset: its own, or its `combined` second part's.
fn lqr_weights(name: &str, depth: u32) -> Result<(LqrWeights, Option<f64>), CliError> {
    let path = resolve_preset(name, None).map_err(|e| CliError::Input(format!("preset '{name}': {e}")))?;
    let preset = Preset::load(&path).map_err(|e| CliError::Input(format!("preset '{name}': {e}")))?;
    match &preset.spec {
        PresetSpec::Lqr { weights } => Ok((*weights, preset.torque_limit_nm)),
        PresetSpec::Combined { second, .. } if depth == 0 => {
            let dir = path.parent().map(std::path::Path::to_path_buf);
            let second_path = resolve_preset(second, dir.as_deref())
                .map_err(|e| CliError::Input(format!("preset '{name}': second part '{second}': {e}")))?;
            let (w, lim) = lqr_weights(&second_path.display().to_string(), 1)
                .map_err(|e| CliError::Input(format!("preset '{name}' (combined): {e}")))?;
            Ok((w, lim.or(preset.torque_limit_nm)))
        }
        _ => Err(CliError::Input(format!(
            "preset '{name}' is of kind '{}' (accepted: an 'lqr' preset, or a 'combined' preset whose second part is 'lqr')",
            preset.kind.as_str()
        ))),
    }
}

/// Write ρ into a copy of the combined preset (`--save-preset`).
/// The preset `--save-preset` will copy: it must have a `[switch] rho`.
fn preset_to_save(a: &RoaArgs) -> Result<super::console_tune::Tunable, CliError> {
    let t = super::console_tune::Tunable::load(&a.preset)
        .map_err(|e| CliError::Input(format!("preset '{}': {e}", a.preset)))?;
    if !t.fields().iter().any(|(k, _)| k == "switch.rho") {
        return Err(CliError::Input(format!(
            "--save-preset: preset '{}' has no [switch] rho (accepted: a combined preset whose [switch] when = \"inside_roa\")",
            a.preset
        )));
    }
    Ok(t)
}

/// Write ρ into a copy of the combined preset (`--save-preset`).
fn save_preset(
    a: &RoaArgs,
    t: &super::console_tune::Tunable,
    profile: &str,
    limit_nm: f64,
    rho: f64,
) -> Result<std::path::PathBuf, CliError> {
    let stem = t.path.file_stem().map_or_else(|| a.preset.clone(), |s| s.to_string_lossy().into_owned());
    let header = format!(
        "# '{}' with rho from `pendulum roa {} --method {}` on profile '{profile}' (τmax {limit_nm} N·m): ρ = {rho}\n",
        a.preset,
        a.preset,
        a.method.as_str()
    );
    let dir = std::env::current_dir().map_err(|e| CliError::Failed(format!("--save-preset: {e}")))?;
    t.save_as(&[("switch.rho".into(), rho)], &dir, &format!("{stem}-roa"), &header)
        .map_err(|e| CliError::Failed(format!("--save-preset: {e}")))
}

/// Run `pendulum roa`.
pub fn run(a: &RoaArgs) -> Result<ExitCode, CliError> {
    Files::new().profile(&a.profile).output("--json", a.json.as_deref()).output("--plot", a.plot.as_deref()).check()?;
    let samples = match (a.method, a.samples) {
        (Method::Sampling, None) => DEFAULT_SAMPLES,
        (Method::Sampling, Some(0)) => {
            return Err(CliError::Input("--samples 0: the number of samples must be ≥ 1".into()));
        }
        (Method::Sampling, Some(n)) => n,
        (m, Some(_)) => {
            return Err(CliError::Input(format!("--samples applies to --method sampling only (not {})", m.as_str())));
        }
        (_, None) => 0,
    };
    if a.verify == Some(0) {
        return Err(CliError::Input("--verify 0: the number of starts must be ≥ 1".into()));
    }
    let profile = a.profile.load()?;
    let (weights, preset_limit) = lqr_weights(&a.preset, 0)?;
    // checked before anything is computed, saved at the end
    let to_save = if a.save_preset { Some(preset_to_save(a)?) } else { None };
    let limit = profile
        .torque_limit
        .lowered(preset_limit)
        .map_err(|e| CliError::Input(format!("preset '{}': torque_limit_nm {e}", a.preset)))?;
    let lqr = roa::clipped_lqr(profile.pendulum, limit, weights)
        .map_err(|e| CliError::Input(format!("preset '{}' on profile '{}': {e}", a.preset, profile.name)))?;
    let plant = profile.reference_plant();
    let t0 = Instant::now();
    let mut screen_point = None;
    let (region, method_json, method_line) = match a.method {
        Method::Sampling => {
            let region = roa::najafi(&plant, &lqr, samples, a.seed).map_err(CliError::input)?;
            let line = format!("sampling, {} samples, seed {}", region.samples, a.seed);
            (region, json!({"samples": samples, "seed": a.seed}), line)
        }
        Method::SosLineSearch | Method::SosEquality => {
            let (s, k) = (lqr.s(), lqr.k());
            let sm = [s[(0, 0)], s[(0, 1)], s[(1, 0)], s[(1, 1)]];
            let cl = sos::ClosedLoop::new(&profile.pendulum, limit.nm(), [k[0], k[1]], sm);
            let est =
                if a.method == Method::SosEquality { sos::equality(&cl) } else { sos::line_search(&cl, !a.no_screen) }
                    .map_err(|e| match e {
                        sos::SosError::Sdp(_) => CliError::failed(format!("--method {}: {e}", a.method.as_str())),
                        _ => CliError::failed(format!(
                            "preset '{}' on profile '{}', --method {}: {e}",
                            a.preset,
                            profile.name,
                            a.method.as_str()
                        )),
                    })?;
            let mut line = format!(
                "{}, {} SDP(s) of {} variables, {} equations, Gram sizes {:?} (clarabel, {} iterations)",
                a.method.as_str(),
                est.sdps,
                est.n_vars,
                est.n_equalities,
                est.gram_sizes,
                est.iterations
            );
            if a.method == Method::SosLineSearch {
                line += &format!(
                    "\n  last verified rho {:.10}; last tested midpoint {:.10} (the reference returns that one)",
                    est.rho, est.rho_last_tested
                );
                screen_point = est.refutation.map(|r| (r.point, r.level));
                if let Some(r) = est.refutation {
                    line += &format!(
                        "\n  screen: V̇ ≥ 0 at x̄ = [{:.6}, {:.6}] (V = {:.10}) refutes every ρ ≥ that; {} of {} midpoints decided without an SDP",
                        r.point[0],
                        r.point[1],
                        r.level,
                        est.refuted,
                        sos::BISECTIONS
                    );
                }
            }
            if profile.pendulum.coulomb_nm != 0.0 {
                line += &format!(
                    "\n  note: the SOS model has no Coulomb friction (as the reference's); the profile's F_c = {} N·m is left out (--verify simulates it)",
                    profile.pendulum.coulomb_nm
                );
            }
            let extra = json!({
                "rho_last_tested": est.rho_last_tested,
                "sdps": est.sdps,
                "iterations": est.iterations,
                "solver": "clarabel",
                "screen": est.refutation.map(|r| json!({"rho_upper": r.level, "point": r.point, "refuted_midpoints": est.refuted})),
                "program": {"variables": est.n_vars, "equations": est.n_equalities, "gram_sizes": est.gram_sizes},
            });
            (roa::Region { rho: est.rho, s: sm, k: [k[0], k[1]], samples: 0 }, extra, line)
        }
    };
    let solve_time_s = t0.elapsed().as_secs_f64();
    let s = region.s;
    let mut report = format!(
        "region of attraction of '{}' on profile '{}' (τmax {} N·m), {method_line}:\n  \
         rho = {:.10}\n  S = [[{:.10}, {:.10}], [{:.10}, {:.10}]]\n  K = [{:.10}, {:.10}]\n  solve time {:.4} s",
        a.preset,
        profile.name,
        limit.nm(),
        region.rho,
        s[0],
        s[1],
        s[2],
        s[3],
        region.k[0],
        region.k[1],
        solve_time_s
    );
    let mut summary = json!({
        "method": a.method.as_str(),
        "preset": a.preset,
        "profile": profile.name,
        "torque_limit_nm": limit.nm(),
        "rho": region.rho,
        "S": region.s,
        "K": region.k,
        "solve_time_s": solve_time_s,
    });
    if let (Some(obj), Some(extra)) = (summary.as_object_mut(), method_json.as_object()) {
        obj.extend(extra.clone());
    }
    if let Some(n) = a.verify {
        let v = roa::verify(&plant, &lqr, &region, n, a.seed.wrapping_add(1)).map_err(CliError::failed)?;
        report += &format!(
            "\n  verification ({n} starts each, RK4 dt {VERIFY_DT_S} s, {VERIFY_TF_S} s; goal |wrap(θ−π)| < {GOAL_ANGLE_RAD} rad \
             and |θ̇| < {GOAL_VEL_RAD_S} rad/s over the last {HOLD_S} s):\n    inside V ≤ ρ: {}/{n} = {:.4}\n    shell ρ < V ≤ 1.2ρ: {}/{n} = {:.4}",
            v.inside_ok,
            v.inside_fraction(),
            v.shell_ok,
            v.shell_fraction()
        );
        let level = roa::simulated_level(&plant, &lqr, &region, n, a.seed.wrapping_add(2)).map_err(CliError::failed)?;
        report += &format!(
            "\n    simulated level: all {n} fixed starts of {{V ≤ L}} reach the goal up to L = {level:.6} = {:.3}·ρ (area ∝ L)",
            level / region.rho
        );
        summary["verify"] = json!({
            "simulated_level": level,
            "simulated_level_over_rho": level / region.rho,
            "starts": n,
            "seed": a.seed.wrapping_add(1),
            "dt_s": VERIFY_DT_S,
            "tf_s": VERIFY_TF_S,
            "integrator": "rk4",
            "goal": {"angle_rad": GOAL_ANGLE_RAD, "velocity_rad_s": GOAL_VEL_RAD_S, "hold_s": HOLD_S},
            "inside_fraction": v.inside_fraction(),
            "shell_fraction": v.shell_fraction(),
        });
    }
    if let Some(out) = &a.plot {
        let mut curves = vec![EllipseCurve {
            s: region.s,
            level: region.rho,
            label: format!("{}: ρ = {:.5}", a.method.as_str(), region.rho),
            dashed: false,
            center: [0.0, 0.0],
        }];
        if let Some(level) = summary["verify"]["simulated_level"].as_f64().filter(|l| *l > 0.0) {
            curves.push(EllipseCurve {
                s: region.s,
                level,
                label: format!("simulated level L = {level:.5}"),
                dashed: true,
                center: [0.0, 0.0],
            });
        }
        let points: Vec<([f64; 2], String)> =
            screen_point.map(|(p, v)| (p, format!("V̇ ≥ 0 on the Taylor model (V = {v:.5})"))).into_iter().collect();
        let title = format!("region of attraction of '{}' (τmax {} N·m)", a.preset, limit.nm());
        plot_roa(&curves, &points, &title, out)
            .map_err(|e| CliError::Failed(format!("--plot {}: {e}", out.display())))?;
        report += &format!("\n  wrote {}", out.display());
    }
    if let Some(t) = &to_save {
        let path = save_preset(a, t, &profile.name, limit.nm(), region.rho)?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        report += &format!("\n  saved ρ to {} (load it as '{name}')", path.display());
        summary["saved_preset"] = json!(path.display().to_string());
    }
    super::paths::finish_with_report(a.json.as_deref(), &summary, &report)
}
