//! `pendulum sim`: an offline, as-fast-as-possible closed-loop simulation.
//!
//! The output CSV (`time,pos,vel,torque`, `%.18e`) has one row per step in the reference
//! simulator's convention: the **initial state is not a row**; row k holds the time and state
//! *after* step k and the controller's (un-clipped) torque applied during that step. The JSON
//! summary has `samples`, `final_state` ([θ, θ̇]) and `max_abs_torque_nm`, among others.

use super::CliError;
use super::common::{ProfileArgs, parse_seconds, parse_state, write_json};
use crate::controllers::build_controller;
use crate::plant::State;
use crate::sim::{Integrator, NoHooks, SimResult, SimSpec, simulate};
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
    /// Initial state THETA,OMEGA in rad, rad/s (default: the profile's `[sim]` x0).
    #[arg(long, value_parser = parse_state, allow_hyphen_values = true)]
    pub x0: Option<State>,
    /// Final time, s (the loop runs while t ≤ tf, as the reference).
    #[arg(long, default_value = "10", value_parser = parse_seconds)]
    pub tf: f64,
    /// Time step, s.
    #[arg(long, default_value = "0.01", value_parser = parse_seconds)]
    pub dt: f64,
    /// Integrator: rk4 or euler (default: the profile's).
    #[arg(long)]
    pub integrator: Option<Integrator>,
    /// Write the run as CSV (time,pos,vel,torque).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write a JSON summary.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// Run `pendulum sim`.
pub fn run(a: &SimArgs) -> Result<ExitCode, CliError> {
    let profile = a.profile.load()?;
    let (mut controller, _) = build_controller(&a.controller, &profile).map_err(CliError::input)?;
    let x0 = a.x0.unwrap_or(profile.sim.x0);
    let spec =
        SimSpec { t0_s: 0.0, tf_s: a.tf, dt_s: a.dt, integrator: a.integrator.unwrap_or(profile.sim.integrator) };
    let result = simulate(&profile.pendulum, x0, &spec, controller.as_mut(), &mut NoHooks).map_err(CliError::failed)?;
    if let Some(path) = &a.out {
        write_csv(path, &to_trajectory(&result)?).map_err(CliError::failed)?;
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
        write_json(path, &summary)?;
    }
    println!(
        "{} steps of {} s with '{}' on profile '{}': final θ = {:.6} rad, θ̇ = {:.6} rad/s, max |τ| = {:.4} N·m",
        result.len(),
        spec.dt_s,
        a.controller,
        profile.name,
        fin.theta_rad,
        fin.omega_rad_s,
        result.max_abs_torque_nm()
    );
    Ok(ExitCode::SUCCESS)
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
