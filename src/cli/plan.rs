//! `pendulum plan PRESET`: run a planner preset (`planners/*.toml`) on a profile's plant.
//!
//! Progress goes to stderr, one line per iteration. The trajectory is written in the reference
//! CSV layout (`time,pos,vel,torque`, `%.18e`) to `-o FILE` or `data/trajectories/<preset>.csv`,
//! **only if** it is within the profile's torque limit (`pendulum.torque_limit_nm`) and velocity
//! envelope (`safety.max_velocity_rad_s`); otherwise the exit code is 1 and only the JSON is
//! written. `--set plan.KEY=VALUE` overrides a preset key; other `--set` arguments override the
//! profile. The JSON summary is described in `docs/planners.md`.

use super::CliError;
use super::common::ProfileArgs;
use super::paths::{Files, write_atomic_with, write_json_atomic};
use crate::config::Override;
use crate::planners::preset::{PlanPreset, resolve_plan_preset};
use crate::planners::{IterRecord, Plan, replay_open_loop};
use crate::plant::wrap_pi;
use crate::traj::write_csv;
use clap::Args;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `pendulum plan`.
#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// Planner preset: a name (file stem in planners/) or a path.
    pub preset: String,
    /// Profile and overrides (`--set plan.KEY=VALUE` overrides the preset instead).
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Output CSV (default: `data/trajectories/<preset>.csv`).
    #[arg(short = 'o', long = "out", value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write a JSON summary.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// No per-iteration progress on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// Run `pendulum plan`.
pub fn run(a: &PlanArgs) -> Result<ExitCode, CliError> {
    let (plan_sets, profile_sets): (Vec<String>, Vec<String>) =
        a.profile.set.iter().cloned().partition(|s| s.trim_start().starts_with("plan."));
    let profile = ProfileArgs { profile: a.profile.profile.clone(), set: profile_sets }.load()?;
    let overrides =
        plan_sets.iter().map(|s| s.parse::<Override>()).collect::<Result<Vec<_>, _>>().map_err(CliError::input)?;
    let path = resolve_plan_preset(&a.preset).map_err(CliError::Input)?;
    let preset = PlanPreset::load(&path, &overrides).map_err(CliError::input)?;
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from(format!("data/trajectories/{}.csv", preset.name)));
    Files::new()
        .profile(&a.profile)
        .input("PRESET", Some(&path))
        .output(if a.out.is_some() { "-o/--out" } else { "the default output" }, Some(&out))
        .output("--json", a.json.as_deref())
        .check()?;
    let quiet = a.quiet;
    let mut progress = |r: &IterRecord| {
        if !quiet {
            errln!(
                "{} {:>4}: cost {:.6e}  reduction {:+.3e}  step {:.4}  regu {:.3e}  infeasibility {:.2e}",
                preset.kind.as_str(),
                r.iteration,
                r.cost,
                r.reduction,
                r.step,
                r.regularization,
                r.infeasibility
            );
        }
    };
    let checked = crate::session::plan_within_limits(&preset, &profile, &mut progress).map_err(|e| match e {
        crate::session::PlanFailure::Preset(why) => CliError::Input(why),
        crate::session::PlanFailure::Solve(why) => CliError::Failed(why),
    })?;
    let (plan, limits, solve_time_s) = (&checked.plan, &checked.limits, checked.solve_time_s);
    let summary = summary(&preset, &profile, plan, solve_time_s, limits, &out);
    if let Some(path) = &a.json {
        write_json_atomic(path, &summary)?;
    }
    if let Some(why) = checked.refusal() {
        return Err(CliError::Failed(format!("{why}; not written")));
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| CliError::Failed(format!("{}: cannot create: {e}", dir.display())))?;
    }
    write_atomic_with(&out, |tmp| write_csv(tmp, &plan.trajectory))?;
    let (th, om) = plan.trajectory.final_state();
    let line = format!(
        "{}: {} iterations in {:.4} s, cost {:.6}, final θ = {th:.6} rad, θ̇ = {om:.6} rad/s, max |τ| = {:.4} N·m → {}",
        preset.name,
        plan.iterations,
        solve_time_s,
        plan.cost,
        limits.max_abs_torque_nm,
        out.display()
    );
    // `--json -` owns stdout: the line goes to stderr then
    if a.json.as_deref().is_some_and(super::common::is_stdout) {
        errln!("{line}");
    } else {
        outln!("{line}");
    }
    Ok(ExitCode::SUCCESS)
}

fn summary(
    preset: &PlanPreset,
    profile: &crate::config::Profile,
    plan: &Plan,
    solve_time_s: f64,
    limits: &crate::planners::LimitCheck,
    out: &std::path::Path,
) -> serde_json::Value {
    let traj = &plan.trajectory;
    let (th, om) = traj.final_state();
    let replay = replay_open_loop(&profile.pendulum, traj);
    let goal = preset.goal;
    json!({
        "preset": preset.name,
        "kind": preset.kind.as_str(),
        "profile": profile.name,
        "profile_hash": profile.hash(),
        "start": [preset.start.theta_rad, preset.start.omega_rad_s],
        "goal": [goal.theta_rad, goal.omega_rad_s],
        "converged": plan.converged,
        "status": plan.info.status,
        "iterations": plan.iterations,
        "cost": plan.cost,
        "solve_time_s": solve_time_s,
        "final_state": [th, om],
        "final_error": [wrap_pi(th - goal.theta_rad).abs(), (om - goal.omega_rad_s).abs()],
        "replay_rk4_final_state": [replay.theta_rad, replay.omega_rad_s],
        "replay_rk4_error": [wrap_pi(replay.theta_rad - goal.theta_rad).abs(), (replay.omega_rad_s - goal.omega_rad_s).abs()],
        "within_limits": limits.within_limits,
        "max_abs_torque_nm": limits.max_abs_torque_nm,
        "max_abs_vel_rad_s": limits.max_abs_vel_rad_s,
        "torque_limit_nm": limits.torque_limit_nm,
        "velocity_limit_rad_s": limits.velocity_limit_rad_s,
        "rows": traj.len(),
        "duration_s": traj.duration_s(),
        "dt_s": plan.info.dt_s,
        "output": if limits.within_limits { json!(out.display().to_string()) } else { serde_json::Value::Null },
        "trace": {
            "cost": plan.cost_trace(),
            "regularization": plan.regularization_trace(),
            "reduction": plan.reduction_trace(),
        },
    })
}
