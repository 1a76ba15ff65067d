//! `pendulum motor status|enable|disable|zero|profile`: bring-up tools on the profile's motor
//! (`docs/hardware.md#bring-up`). On a `backend = "can"` profile they need `--hardware` (and
//! a confirmation on a terminal), as every command that drives the motor; the virtual and
//! simulated backends need none. Every tool ends with the motor out of motor mode and says
//! so; SIGINT, SIGTERM and SIGHUP stop a running `enable --hold` or `profile` early, and the
//! disable sequence still runs.

use super::CliError;
use super::common::{ProfileArgs, confirm_hardware, is_stdout};
use super::paths::{Files, write_json_atomic};
use crate::config::MotorBackend;
use crate::session::{BringUpMotor, Closed, choose_backend};
use clap::Args;
use serde_json::{Value, json};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// What every motor tool takes.
#[derive(Debug, Clone, Args)]
pub struct ToolArgs {
    /// Profile and overrides.
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Drive the real motor of a `backend = "can"` profile (asks for a confirmation on a terminal).
    #[arg(long)]
    pub hardware: bool,
    /// Use the simulated motor even if the profile's backend is "can".
    #[arg(long)]
    pub sim: bool,
    /// Write the result as JSON (`-`: stdout; the text lines then go to stderr).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// A tool's session: the motor, where lines go, the stop flag.
struct Tool {
    motor: BringUpMotor,
    quiet: bool,
    stop: Arc<AtomicBool>,
    period_s: f64,
}

impl Tool {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn open(a: &ToolArgs) -> Result<Self, CliError> {
        Files::new().profile(&a.profile).output("--json", a.json.as_deref()).check()?;
        let profile = a.profile.load()?;
        let backend = choose_backend(&profile, a.hardware, a.sim).map_err(CliError::Input)?;
        if backend == MotorBackend::Can {
            confirm_hardware(&profile)?;
        }
        let stop = Arc::new(AtomicBool::new(false));
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM, signal_hook::consts::SIGHUP] {
            signal_hook::flag::register(sig, stop.clone()).map_err(CliError::failed)?;
        }
        let motor = BringUpMotor::open(&profile, backend, None).map_err(CliError::failed)?;
        Ok(Self { motor, quiet: a.json.as_deref().is_some_and(is_stdout), stop, period_s: profile.loop_.period_s() })
    }

    fn say(&self, line: &str) {
        if self.quiet {
            errln!("{line}");
        } else {
            outln!("{line}");
        }
    }

    fn who(&self) -> String {
        format!("{} id {} ({})", self.motor.spec().name, self.motor.can_id(), self.motor.backend().as_str())
    }

    /// Close the motor, say how it was left, write the JSON; exit 0 iff `ok` and disabled.
    fn finish(self, a: &ToolArgs, ok: bool, mut result: Value) -> Result<ExitCode, CliError> {
        let quiet = self.quiet;
        let closed = self.motor.close();
        let line = left_line(&closed);
        if quiet {
            errln!("{line}");
        } else {
            outln!("{line}");
        }
        result["motor_disabled"] = json!(closed.disabled);
        result["closed"] = serde_json::to_value(closed).map_err(CliError::failed)?;
        if let Some(path) = &a.json {
            write_json_atomic(path, &result)?;
        }
        Ok(if ok && closed.disabled { ExitCode::SUCCESS } else { ExitCode::FAILURE })
    }
}

fn left_line(c: &Closed) -> String {
    let emu = c.emulator.map_or_else(String::new, |e| emulator_line(&e));
    let link = format!(
        "link: {} exchanges, {} missed, {} late, {} wrong id, {} malformed",
        c.link.exchanges, c.link.missed, c.link.stale, c.link.wrong_id, c.link.malformed
    );
    if c.disabled {
        format!("motor out of motor mode (disable sequence answered){emu}; {link}")
    } else {
        format!("WARNING: the disable sequence was not answered{emu}; check the motor; {link}")
    }
}

/// How the emulator was left, for the closing line of a tool or session.
pub fn emulator_line(e: &crate::session::EmulatorEnd) -> String {
    format!(
        "; the emulator reports motor mode {}, stored command {}",
        if e.motor_mode { "ON" } else { "off" },
        if e.command_zero { "zero" } else { "NON-ZERO" }
    )
}

fn state_line(s: &crate::actuator::MotorState) -> String {
    let mut line = format!(
        "θ {:+.4} rad  θ̇ {:+.4} rad/s  τ {:+.3} N·m  round trip {:.2} ms",
        s.pos_rad,
        s.vel_rad_s,
        s.torque_nm,
        s.round_trip_s * 1e3
    );
    if let Some(t) = s.temperature_c {
        line += &format!("  temperature {t:.0} °C");
    }
    if let Some(e) = s.error_code {
        line += &format!("  error code {e}");
    }
    line
}

fn state_json(s: &crate::actuator::MotorState) -> Value {
    serde_json::to_value(s).unwrap_or(Value::Null)
}

/// `pendulum motor status`.
pub fn status(a: &ToolArgs) -> Result<ExitCode, CliError> {
    let mut t = Tool::open(a)?;
    let who = t.who();
    match t.motor.read() {
        Ok(s) => {
            t.say(&format!("{who}: {}", state_line(&s)));
            let v = json!({"tool": "status", "motor": who, "ok": true, "state": state_json(&s)});
            t.finish(a, true, v)
        }
        Err(e) => {
            let what = match e {
                crate::actuator::HwError::MotorFault(code) => {
                    format!("answered with error code {code} (a motor fault)")
                }
                _ => format!("no answer: {e}"),
            };
            t.say(&format!("{who}: {what}"));
            t.finish(a, false, json!({"tool": "status", "motor": who, "ok": false, "error": e.to_string()}))
        }
    }
}

/// `pendulum motor enable --hold S`.
pub fn enable(a: &ToolArgs, hold_s: f64) -> Result<ExitCode, CliError> {
    let mut t = Tool::open(a)?;
    let who = t.who();
    t.say(&format!("{who}: enabling, holding zero torque for {hold_s} s"));
    let quiet = t.quiet;
    let mut last_print = std::time::Instant::now() - std::time::Duration::from_secs(1);
    let mut print = |s: &crate::actuator::MotorState| {
        if last_print.elapsed().as_secs_f64() >= 0.1 {
            last_print = std::time::Instant::now();
            if quiet {
                errln!("  {}", state_line(s));
            } else {
                outln!("  {}", state_line(s));
            }
        }
    };
    let stop = t.stop.clone();
    let period_s = t.period_s();
    match t.motor.hold(hold_s, period_s, &stop, &mut print) {
        Ok(r) => {
            t.say(&format!(
                "{who}: {} zero-torque exchanges, {} missed{}",
                r.exchanges,
                r.missed,
                if r.interrupted { " (interrupted)" } else { "" }
            ));
            // interrupted: the hold did not run its course (exit 1, as `profile` and `run`)
            let v = json!({"tool": "enable", "motor": who, "ok": !r.interrupted, "hold": r});
            t.finish(a, !r.interrupted, v)
        }
        Err(e) => {
            t.say(&format!("{who}: enable failed: {e}"));
            t.finish(a, false, json!({"tool": "enable", "motor": who, "ok": false, "error": e.to_string()}))
        }
    }
}

/// `pendulum motor disable`.
pub fn disable(a: &ToolArgs) -> Result<ExitCode, CliError> {
    let mut t = Tool::open(a)?;
    let who = t.who();
    match t.motor.disable() {
        Ok(()) => {
            t.say(&format!("{who}: disable sequence sent and answered (zero command, exit motor mode)"));
            t.finish(a, true, json!({"tool": "disable", "motor": who, "ok": true}))
        }
        Err(e) => {
            t.say(&format!("{who}: the motor did not answer the disable sequence: {e}"));
            t.finish(a, false, json!({"tool": "disable", "motor": who, "ok": false, "error": e.to_string()}))
        }
    }
}

/// `pendulum motor zero`.
pub fn zero(a: &ToolArgs) -> Result<ExitCode, CliError> {
    let mut t = Tool::open(a)?;
    let who = t.who();
    match t.motor.zero() {
        Ok(s) => {
            t.say(&format!("{who}: zero set and verified: {}", state_line(&s)));
            t.finish(a, true, json!({"tool": "zero", "motor": who, "ok": true, "state": state_json(&s)}))
        }
        Err(e) => {
            t.say(&format!("{who}: zero not set: {e}"));
            t.finish(a, false, json!({"tool": "zero", "motor": who, "ok": false, "error": e.to_string()}))
        }
    }
}

/// `pendulum motor unwind`.
pub fn unwind(a: &ToolArgs) -> Result<ExitCode, CliError> {
    let mut t = Tool::open(a)?;
    let who = t.who();
    match t.motor.unwind() {
        Ok((turns, s)) => {
            t.say(&format!("{who}: unwound {turns} turn(s) (zero set at the rest): {}", state_line(&s)));
            t.finish(
                a,
                true,
                json!({"tool": "unwind", "motor": who, "ok": true, "turns": turns, "state": state_json(&s)}),
            )
        }
        Err(e) => {
            t.say(&format!("{who}: not unwound: {e}"));
            t.finish(a, false, json!({"tool": "unwind", "motor": who, "ok": false, "error": e.to_string()}))
        }
    }
}

/// `pendulum motor profile --exchanges N`.
pub fn profile(a: &ToolArgs, exchanges: u64) -> Result<ExitCode, CliError> {
    let mut t = Tool::open(a)?;
    let who = t.who();
    let stop = t.stop.clone();
    match t.motor.profile_link(exchanges, &stop) {
        Ok(p) => {
            t.say(&format!(
                "{who}: {} exchanges, {} missed, {:.0} Hz; round trip p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs{}",
                p.exchanges,
                p.missed,
                p.rate_hz,
                p.round_trip_p50_s * 1e6,
                p.round_trip_p99_s * 1e6,
                p.round_trip_max_s * 1e6,
                if p.interrupted { " (interrupted)" } else { "" }
            ));
            // missed replies are the measurement, not a failure; a link that never answers is
            let ok = p.missed < p.exchanges && !p.interrupted;
            t.finish(a, ok, json!({"tool": "profile", "motor": who, "ok": ok, "profile": p}))
        }
        Err(e) => {
            t.say(&format!("{who}: profiling failed: {e}"));
            t.finish(a, false, json!({"tool": "profile", "motor": who, "ok": false, "error": e.to_string()}))
        }
    }
}

/// Parse `--hold`.
pub fn parse_hold(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 3600.0 => Ok(v),
        _ => Err(format!("'{s}' is not a hold time in seconds (accepted: 0 < S ≤ 3600)")),
    }
}
