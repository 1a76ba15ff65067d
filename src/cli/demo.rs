//! The headless demo (`pendulum` with no subcommand, until the console lands): swing the
//! built-in simulated pendulum up with energy shaping + LQR and print what happened.

use super::CliError;
use super::common::ProfileArgs;
use crate::controllers::build_controller;
use crate::plant::{State, total_energy_j, wrap_pi};
use crate::sim::{NoHooks, SimSpec, simulate};
use clap::Args;
use std::process::ExitCode;

/// Arguments of the demo.
#[derive(Debug, Clone, Default, Args)]
pub struct DemoArgs {
    /// Profile and overrides.
    #[command(flatten)]
    pub profile: ProfileArgs,
}

/// Run the demo.
pub fn run(a: &DemoArgs) -> Result<ExitCode, CliError> {
    let profile = a.profile.load()?;
    let (mut c, _) = build_controller("energy-shaping-lqr", &profile).map_err(CliError::input)?;
    let spec = SimSpec { t0_s: 0.0, tf_s: 10.0, dt_s: profile.loop_.period_s(), integrator: profile.sim.integrator };
    let r = simulate(&profile.pendulum, State::DOWN, &spec, c.as_mut(), &mut NoHooks).map_err(CliError::failed)?;
    outln!("pendulum — headless demo on profile '{}' (hash {})", profile.name, profile.hash());
    outln!("energy shaping + LQR from [0, 0], {} steps of {:.4} s (RK4):", r.len(), spec.dt_s);
    let up = r
        .states
        .iter()
        .position(|x| wrap_pi(x.theta_rad - std::f64::consts::PI).abs() < 0.1 && x.omega_rad_s.abs() < 0.1);
    for k in (0..r.len()).step_by((r.len() / 10).max(1)) {
        let x = r.states[k];
        let bar = "#".repeat(((wrap_pi(x.theta_rad).abs() / std::f64::consts::PI) * 40.0) as usize);
        outln!(
            "  t {:5.2} s  θ {:7.3} rad  E {:6.3} J  |{bar:<40}|",
            r.time_s[k],
            x.theta_rad,
            total_energy_j(&profile.pendulum, &x)
        );
    }
    match up {
        Some(k) => outln!("reached the top (|Δθ| < 0.1 rad, |θ̇| < 0.1 rad/s) at t = {:.2} s", r.time_s[k]),
        None => outln!("did not reach the top"),
    }
    outln!(
        "try: pendulum sim --controller tvlqr --tf 10 --out run.csv   |   pendulum controllers   |   pendulum --help"
    );
    Ok(ExitCode::SUCCESS)
}
