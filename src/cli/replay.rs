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
    /// Check the recording against the profile's model: the shadow model's residual
    /// (`docs/safety.md#the-shadow-model`) over the recorded states and commands.
    #[arg(long)]
    pub model: bool,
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
    // `--json -` owns stdout: the text goes to stderr then
    let to_stderr = a.json.as_deref().is_some_and(super::common::is_stdout);
    let say = |text: &str| {
        if to_stderr {
            errln!("{}", text.trim_end());
        } else {
            outln!("{}", text.trim_end());
        }
    };
    say(&summary_text(&s));
    if let Some(d) = &diff {
        say(&diff_text(a.controller.as_deref().unwrap_or(""), d));
    }
    let model = if a.model {
        let profile = a.profile.load()?;
        let m = model_check(csv.as_deref().unwrap_or(&a.file), &profile).map_err(CliError::input)?;
        say(&format!(
            "  model '{}' (hash {}): shadow RMS residual max {:.4} rad over {} windows (bound {} rad){}",
            profile.name,
            profile.hash(),
            m.max_rms_rad,
            m.windows,
            profile.safety.shadow_warn_rad,
            m.warned_at_s
                .map_or_else(|| ": the recording matches".to_string(), |t| format!(": MISMATCH from t = {t:.3} s"))
        ));
        Some(m)
    } else {
        None
    };
    if let Some(p) = &a.json {
        write_json_atomic(p, &json!({ "summary": s, "replay": diff, "controller": a.controller, "model": model }))?;
    }
    Ok(match diff {
        Some(d) if d.rows_beyond > 0 => ExitCode::FAILURE,
        _ => ExitCode::SUCCESS,
    })
}

/// The shadow model over a recording.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ModelCheck {
    /// The largest RMS residual, rad.
    pub max_rms_rad: f64,
    /// Comparison windows completed.
    pub windows: u64,
    /// When the RMS first passed the profile's bound, s.
    pub warned_at_s: Option<f64>,
}

/// Run the profile's shadow model over a recording: row k's state is predicted from row
/// k − 1's with the command of row k − 2 (a row's `des_*`, `kp`, `kd` are sent at the next
/// tick and act over the period after it); a row whose motor was disabled applies none.
fn model_check(
    csv: &std::path::Path,
    profile: &crate::config::Profile,
) -> Result<ModelCheck, crate::record::RecordError> {
    use crate::actuator::MotorCommand;
    let cfg = SessionConfig::from_profile(profile);
    let l = &profile.safety;
    let mut shadow = crate::runtime::shadow::Shadow::new(
        profile.pendulum,
        cfg.peak_torque_nm,
        cfg.period_s,
        l.shadow_window_s,
        l.shadow_warn_rad,
    );
    let mut check = ModelCheck { max_rms_rad: 0.0, windows: 0, warned_at_s: None };
    let (mut prev, mut prev2): (Option<crate::record::RecordedRow>, Option<crate::record::RecordedRow>) = (None, None);
    for row in crate::record::RecordingReader::open(csv)? {
        let row = row?;
        let applied = prev2
            .as_ref()
            .filter(|r| {
                prev.as_ref().is_none_or(|p| p.motor_enabled.unwrap_or(true)) && r.motor_enabled.unwrap_or(true)
            })
            .map(|r| MotorCommand {
                pos_rad: r.des_pos_rad.unwrap_or(0.0),
                vel_rad_s: r.des_vel_rad_s.unwrap_or(0.0),
                kp: r.kp.unwrap_or(0.0),
                kd: r.kd.unwrap_or(0.0),
                torque_nm: r.des_torque_nm.unwrap_or(r.torque_nm),
            });
        let x = crate::plant::State::new(row.pos_rad, row.vel_rad_s);
        if shadow.update(Some(&x), applied.as_ref()).is_some() && check.warned_at_s.is_none() {
            check.warned_at_s = Some(row.time_s);
        }
        check.max_rms_rad = check.max_rms_rad.max(shadow.rms_rad());
        check.windows = shadow.windows();
        prev2 = prev.take();
        prev = Some(row);
    }
    Ok(check)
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

fn summary_text(s: &ReplaySummary) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(o, "{}: {} samples over {:.3} s ({:.1} Hz)", s.file, s.samples, s.duration_s, s.rate_hz);
    let _ = write!(o, "  max |τ| measured {:.4} N·m", s.max_abs_torque_nm);
    match s.max_abs_des_torque_nm {
        Some(d) => {
            let _ = writeln!(o, ", commanded {d:.4} N·m");
        }
        None => {
            let _ = writeln!(o);
        }
    }
    match s.swing_up_time_s {
        Some(t) => {
            let _ = writeln!(o, "  swing-up (|θ − π| ≤ 0.1 rad, |θ̇| ≤ 1 rad/s) at t = {t:.3} s");
        }
        None => {
            let _ = writeln!(o, "  never upright (|θ − π| ≤ 0.1 rad, |θ̇| ≤ 1 rad/s)");
        }
    }
    let _ = writeln!(o, "  final θ = {:.6} rad, θ̇ = {:.6} rad/s", s.final_state[0], s.final_state[1]);
    let list = |v: &[(f64, String)]| v.iter().map(|(t, x)| format!("{x}@{t:.3}s")).collect::<Vec<_>>().join(", ");
    if !s.state_changes.is_empty() {
        let _ = writeln!(o, "  states: {}", list(&s.state_changes));
    }
    if !s.controllers.is_empty() {
        let _ = writeln!(o, "  controllers: {}", list(&s.controllers));
    }
    if !s.trips.is_empty() {
        let _ = writeln!(o, "  trips: {}", list(&s.trips));
    }
    if s.partial_lines > 0 {
        let _ = writeln!(o, "  (skipped a partial last line: the writer was killed)");
    }
    o
}

fn diff_text(name: &str, d: &ReplayDiff) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "replayed '{name}' on {} rows against the recorded {}: max |Δτ| {:.3e} N·m, mean {:.3e} N·m, {} rows beyond {:.1e} N·m",
        d.rows, d.against, d.max_abs_diff_nm, d.mean_abs_diff_nm, d.rows_beyond, d.tolerance_nm
    );
    if let Some((line, t, rec, rep)) = d.first_beyond {
        let _ =
            writeln!(o, "  first difference: line {line}, t = {t:.6} s: recorded {rec:.6} N·m, replayed {rep:.6} N·m");
    }
    o
}
