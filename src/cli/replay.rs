//! `pendulum replay FILE.csv|FILE.rrd [--controller PRESET]`: summarise a recording and
//! re-run a controller against its measurements (see [`crate::record::replay`]).
//!
//! Exit code 0, or 1 with `--controller` when a row differs by more than `--tolerance`
//! (a regression check for controller changes); 2 for unreadable input.

use super::CliError;
use super::common::ProfileArgs;
use super::paths::{Files, write_json_atomic};
use crate::config::check::finite_number;
use crate::controllers::build_controller;
use crate::record::replay::{ReplayDiff, ReplaySummary, csv_for, replay};
use crate::runtime::SessionConfig;
use clap::Args;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `pendulum replay`.
#[derive(Debug, Clone, Args)]
pub struct ReplayArgs {
    /// A recording: our CSV, the reference's data_measured.csv, or an .rrd (through its CSV).
    pub file: PathBuf,
    /// Re-run this controller preset against the recorded measurements.
    #[arg(long)]
    pub controller: Option<String>,
    /// Profile (model and torque limit of the replayed controller).
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Rows whose torque differs by more than this count as different, N·m (finite, ≥ 0).
    #[arg(long, default_value = "1e-9", value_parser = parse_tolerance, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// Write the summary (and the comparison) as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// Run `pendulum replay`.
pub fn run(a: &ReplayArgs) -> Result<ExitCode, CliError> {
    let csv = csv_for(&a.file).ok();
    Files::new()
        .input("FILE (the recording)", Some(&a.file))
        .input("the CSV of FILE", csv.as_deref())
        .profile(&a.profile)
        .controller("--controller", a.controller.as_deref().unwrap_or("none"))
        .output("--json", a.json.as_deref())
        .check()?;
    let controller = match &a.controller {
        Some(name) => {
            let profile = a.profile.load()?;
            let (c, _) = build_controller(name, &profile).map_err(CliError::input)?;
            Some((c, SessionConfig::from_profile(&profile).gains))
        }
        None => None,
    };
    let (s, diff) = replay(&a.file, controller, a.tolerance).map_err(CliError::input)?;
    print_summary(&s);
    if let Some(d) = &diff {
        print_diff(a.controller.as_deref().unwrap_or(""), d);
    }
    if let Some(p) = &a.json {
        write_json_atomic(p, &json!({ "summary": s, "replay": diff, "controller": a.controller }))?;
    }
    Ok(match diff {
        Some(d) if d.rows_beyond > 0 => ExitCode::FAILURE,
        _ => ExitCode::SUCCESS,
    })
}

/// A torque tolerance: a finite number ≥ 0, N·m.
pub fn parse_tolerance(s: &str) -> Result<f64, String> {
    const ACCEPTED: &str = "(accepted: a finite tolerance 0 ≤ x N·m)";
    match finite_number(s) {
        Ok(v) if v >= 0.0 => Ok(v),
        Ok(_) => Err(format!("'{s}' is negative {ACCEPTED}")),
        Err(why) => Err(format!("'{s}' {why} {ACCEPTED}")),
    }
}

fn print_summary(s: &ReplaySummary) {
    outln!("{}: {} samples over {:.3} s ({:.1} Hz)", s.file, s.samples, s.duration_s, s.rate_hz);
    out!("  max |τ| measured {:.4} N·m", s.max_abs_torque_nm);
    match s.max_abs_des_torque_nm {
        Some(d) => outln!(", commanded {d:.4} N·m"),
        None => outln!(),
    }
    match s.swing_up_time_s {
        Some(t) => outln!("  swing-up (|θ − π| ≤ 0.1 rad, |θ̇| ≤ 1 rad/s) at t = {t:.3} s"),
        None => outln!("  never upright (|θ − π| ≤ 0.1 rad, |θ̇| ≤ 1 rad/s)"),
    }
    outln!("  final θ = {:.6} rad, θ̇ = {:.6} rad/s", s.final_state[0], s.final_state[1]);
    let list = |v: &[(f64, String)]| v.iter().map(|(t, x)| format!("{x}@{t:.3}s")).collect::<Vec<_>>().join(", ");
    if !s.state_changes.is_empty() {
        outln!("  states: {}", list(&s.state_changes));
    }
    if !s.controllers.is_empty() {
        outln!("  controllers: {}", list(&s.controllers));
    }
    if !s.trips.is_empty() {
        outln!("  trips: {}", list(&s.trips));
    }
    if s.partial_lines > 0 {
        outln!("  (skipped a partial last line: the writer was killed)");
    }
}

fn print_diff(name: &str, d: &ReplayDiff) {
    outln!(
        "replayed '{name}' on {} rows against the recorded {}: max |Δτ| {:.3e} N·m, mean {:.3e} N·m, {} rows beyond {:.1e} N·m",
        d.rows,
        d.against,
        d.max_abs_diff_nm,
        d.mean_abs_diff_nm,
        d.rows_beyond,
        d.tolerance_nm
    );
    if let Some((line, t, rec, rep)) = d.first_beyond {
        outln!("  first difference: line {line}, t = {t:.6} s: recorded {rec:.6} N·m, replayed {rep:.6} N·m");
    }
}
