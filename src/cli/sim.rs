//! `pendulum sim`: an offline, as-fast-as-possible closed-loop simulation.
//!
//! The output CSV (`time,pos,vel,torque`, `%.18e`) has one row per step in the reference
//! simulator's convention: the **initial state is not a row**; row k holds the time and state
//! *after* step k and the controller's (un-clipped) torque applied during that step. The JSON
//! summary has `samples`, `final_state` ([θ, θ̇]) and `max_abs_torque_nm`, among others.

use super::CliError;
use super::common::{ProfileArgs, parse_state};
use super::paths::{Files, write_atomic_with, write_json_atomic};
use crate::config::check::Bound;
use crate::config::check::{finite_number, fmt_sig, range_text};
use crate::controllers::build_controller;
use crate::plant::{PendulumParams, Scheme, State};
use crate::sim::simulate::MAX_STEPS;
use crate::sim::{NoHooks, SimResult, SimSpec, simulate};
use crate::traj::{Trajectory, write_csv};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `pendulum sim`.
#[derive(Debug, Clone, Args)]
pub struct SimArgs {
    /// Profile and overrides.
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Controller: a preset name (file stem in controllers/), a preset path, or `none`.
    #[arg(long, default_value = "none")]
    pub controller: String,
    /// Initial state THETA,OMEGA in rad, rad/s (default: the profile's sim.theta0_rad, sim.omega0_rad_s).
    #[arg(long, value_parser = parse_state, allow_hyphen_values = true)]
    pub x0: Option<State>,
    /// Final time, s (the loop runs while t ≤ tf, as the reference; 0 < tf ≤ 1e6).
    #[arg(long, default_value = "10", value_parser = parse_tf, allow_negative_numbers = true)]
    pub tf: f64,
    /// Time step, s (0.00001 ≤ dt ≤ 0.1, and dt ≤ tf).
    #[arg(long, default_value = "0.01", value_parser = parse_dt, allow_negative_numbers = true)]
    pub dt: f64,
    /// Scheme: rk4 or euler (default: the profile's).
    #[arg(long)]
    pub integrator: Option<Scheme>,
    /// Write the run as CSV (time,pos,vel,torque).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write a JSON summary.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// Run `pendulum sim`.
pub fn run(a: &SimArgs) -> Result<ExitCode, CliError> {
    Files::new()
        .profile(&a.profile)
        .controller("--controller", &a.controller)
        .output("--out", a.out.as_deref())
        .output("--json", a.json.as_deref())
        .check()?;
    check_span(a.dt, a.tf)?;
    let profile = a.profile.load()?;
    check_resolution(&profile.pendulum, &profile.name, a.dt)?;
    let (mut controller, _) = build_controller(&a.controller, &profile).map_err(CliError::input)?;
    let x0 = a.x0.unwrap_or(profile.sim.x0);
    let spec =
        SimSpec { t0_s: 0.0, tf_s: a.tf, dt_s: a.dt, integrator: a.integrator.unwrap_or(profile.sim.integrator) };
    let result =
        simulate(&profile.reference_plant(), x0, &spec, controller.as_mut(), &mut NoHooks).map_err(CliError::failed)?;
    if let Some(path) = &a.out {
        let traj = to_trajectory(&result)?;
        write_atomic_with(path, |tmp| write_csv(tmp, &traj))?;
    }
    let fin = result.final_state();
    let summary = json!({
        "profile": profile.name,
        "profile_hash": profile.hash(),
        "controller": a.controller,
        "integrator": spec.integrator.as_str(),
        "dt_s": spec.dt_s,
        "tf_s": spec.tf_s,
        "x0": [x0.theta_rad, x0.omega_rad_s],
        "samples": result.len(),
        "final_state": [fin.theta_rad, fin.omega_rad_s],
        "max_abs_torque_nm": result.max_abs_torque_nm(),
        "initial_state_is_first_row": false,
    });
    if let Some(path) = &a.json {
        write_json_atomic(path, &summary)?;
    }
    let line = format!(
        "{} steps of {} s with '{}' on profile '{}': final θ = {:.6} rad, θ̇ = {:.6} rad/s, max |τ| = {:.4} N·m",
        result.len(),
        spec.dt_s,
        a.controller,
        profile.name,
        fin.theta_rad,
        fin.omega_rad_s,
        result.max_abs_torque_nm()
    );
    // `--json -` or `--out -` own stdout: the line goes to stderr then
    let stdout_taken = [a.json.as_deref(), a.out.as_deref()].into_iter().flatten().any(super::common::is_stdout);
    if stdout_taken {
        errln!("{line}");
    } else {
        outln!("{line}");
    }
    Ok(ExitCode::SUCCESS)
}

/// The accepted step, s (the profile's plant may need a smaller one, see [`check_resolution`]).
pub const DT_RANGE_S: (f64, f64) = (1e-5, 0.1);
/// The accepted final time, s.
pub const TF_MAX_S: f64 = 1e6;

fn seconds(s: &str, what: &str, range: &str, ok: impl Fn(f64) -> bool) -> Result<f64, String> {
    match finite_number(s) {
        Ok(v) if ok(v) => Ok(v),
        Ok(_) => Err(format!("'{s}' is out of range for {what} (accepted: {range})")),
        Err(why) => Err(format!("'{s}' {why} (accepted for {what}: {range})")),
    }
}

/// `--dt`: a finite step in [`DT_RANGE_S`].
pub fn parse_dt(s: &str) -> Result<f64, String> {
    let (lo, hi) = DT_RANGE_S;
    seconds(s, "the time step", &range_text(Bound::Closed(lo), Bound::Closed(hi), "s"), |v| (lo..=hi).contains(&v))
}

/// `--tf`: a finite final time, 0 < tf ≤ [`TF_MAX_S`].
pub fn parse_tf(s: &str) -> Result<f64, String> {
    seconds(s, "the final time", &range_text(Bound::Open(0.0), Bound::Closed(TF_MAX_S), "s"), |v| {
        v > 0.0 && v <= TF_MAX_S
    })
}

/// The step must fit in the span at least once, and the run within [`MAX_STEPS`].
fn check_span(dt: f64, tf: f64) -> Result<(), CliError> {
    if dt > tf {
        return Err(CliError::Input(format!(
            "--dt {dt} is longer than --tf {tf} (accepted: dt ≤ tf, so the run has at least one step)"
        )));
    }
    let steps = tf / dt;
    if steps > MAX_STEPS as f64 {
        return Err(CliError::Input(format!(
            "--tf {tf} / --dt {dt} is {steps:.3e} steps (accepted: at most {MAX_STEPS} steps in one offline run)"
        )));
    }
    Ok(())
}

/// The step must resolve the plant: `dt·ω ≤ 0.5` with `ω = √(m·g·l/J)` the small-angle
/// natural frequency (about 12 steps per period), and `dt·b/J ≤ 1` (the viscous time
/// constant). A coarser step makes both integrators blow up or turn the run into noise.
pub fn check_resolution(p: &PendulumParams, profile: &str, dt: f64) -> Result<(), CliError> {
    let omega = (p.mgl() / p.inertia_kgm2).sqrt();
    let rate = p.damping_nms / p.inertia_kgm2;
    let max_dt = (0.5 / omega).min(1.0 / rate);
    if dt <= max_dt {
        return Ok(());
    }
    Err(CliError::Input(format!(
        "--dt {dt} s is too coarse for profile '{profile}': its natural frequency √(m·g·l/J) is {} rad/s and \
         its damping rate b/J {} 1/s (accepted: dt ≤ {} s, i.e. dt·ω ≤ 0.5 and dt·b/J ≤ 1)",
        fmt_sig(omega),
        fmt_sig(rate),
        fmt_sig(max_dt)
    )))
}

/// The run as a trajectory (rows after each step).
pub fn to_trajectory(r: &SimResult) -> Result<Trajectory, CliError> {
    Trajectory::new(
        r.time_s.clone(),
        r.states.iter().map(|x| x.theta_rad).collect(),
        r.states.iter().map(|x| x.omega_rad_s).collect(),
        r.torque_nm.clone(),
    )
    .map_err(|e| CliError::Failed(format!("the simulation diverged: {e}")))
}
