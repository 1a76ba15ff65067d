//! `pendulum preflight [--controller P] [--duration S]`: the pre-flight checks of
//! `crate::session::run_preflight` on the profile's motor, as a table (name, pass/fail, the
//! measured value, the bound) or JSON (`{"checks": [{"name", "pass", "value", "bound"}, …],
//! "pass": bool}`). Exit 0 iff every check passes. The motor is only read, never enabled.

use super::CliError;
use super::common::is_stdout;
use super::motor_tools::ToolArgs;
use super::paths::{Files, write_json_atomic};
use crate::config::MotorBackend;
use crate::session::{BringUpMotor, PreflightInputs, choose_backend, run_preflight};
use clap::Args;
use std::process::ExitCode;

/// Arguments of `pendulum preflight`.
#[derive(Debug, Clone, Args)]
pub struct PreflightArgs {
    /// Profile, backend flags and `--json`.
    #[command(flatten)]
    pub tool: ToolArgs,
    /// Also check this controller preset (builds; its trajectory within the limits).
    #[arg(long)]
    pub controller: Option<String>,
    /// The planned session length, s (for the recording's size).
    #[arg(long, default_value_t = 600.0, value_parser = super::common::parse_seconds)]
    pub duration: f64,
    /// Do not check the recording directory (the session will not record).
    #[arg(long)]
    pub no_record: bool,
}

/// Run `pendulum preflight`.
pub fn run(a: &PreflightArgs) -> Result<ExitCode, CliError> {
    let t = &a.tool;
    Files::new().profile(&t.profile).output("--json", t.json.as_deref()).check()?;
    let profile = t.profile.load()?;
    let backend = choose_backend(&profile, t.hardware, t.sim).map_err(CliError::Input)?;
    if backend == MotorBackend::Can {
        super::common::confirm_hardware(&profile)?;
    }
    let inputs = PreflightInputs {
        controller: a.controller.clone(),
        recording_dir: (!a.no_record).then(|| profile.recording.directory.clone()),
        duration_s: a.duration,
    };
    // a motor that cannot be opened (no interface, no bus) still gets its table and JSON
    let (p, disabled) = match BringUpMotor::open(&profile, backend, None) {
        Ok(mut motor) => {
            let p = run_preflight(&mut motor, &profile, &inputs);
            (p, motor.close().disabled)
        }
        Err(e @ crate::session::SessionError::Bus { .. }) => {
            (crate::session::preflight_unopened(&profile, backend, &e.to_string()), true)
        }
        Err(e) => return Err(CliError::failed(e)),
    };
    let text = p.table();
    if t.json.as_deref().is_some_and(is_stdout) {
        errln!("{}", text.trim_end());
    } else {
        outln!("{}", text.trim_end());
    }
    if let Some(path) = &t.json {
        let mut v = serde_json::to_value(&p).map_err(CliError::failed)?;
        v["motor_disabled"] = serde_json::json!(disabled);
        write_json_atomic(path, &v)?;
    }
    Ok(if p.pass && disabled { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}
