//! `pendulum run`: a whole headless session on the control thread — arm, run for the
//! duration, stop, disable — paced in real time, or unpaced with `--fast`.
//!
//! The session is scheduled by tick (arm at 0, start at 1, stop after `duration`, disarm,
//! quit), so a fast run and a paced run of the same inputs give the same samples. SIGINT,
//! SIGTERM and SIGHUP trip the e-stop latch (cause `signal`); once the stop sequence has
//! disabled the motor (or on a second signal) the session quits. Exit code 0 on a clean run,
//! 1 on a fault, 2 on bad input. Samples stream to the recorder thread ([`crate::record`]):
//! `--record FILE.rrd` and/or `--rerun-connect ADDR` (Rerun) and `--csv FILE` (the reference's
//! `time,position,velocity,torque` columns, then ours), flushed every 50 ms, so a killed run
//! leaves readable files. A fast run uses a credit clock, so the recorder never drops.

use super::CliError;
use super::common::{ProfileArgs, RecordArgs, parse_seconds, parse_state};
use super::paths::write_json_atomic;
use crate::config::{MotorBackend, Profile};
use crate::controllers::build_controller;
use crate::plant::State;
use crate::record::RecorderSummary;
use crate::runtime::{Command, EStopLatch, SessionBuilder, SessionConfig, SessionHandle, credit_clock};
use crate::session;
use crate::telemetry::SessionReport;
use clap::Args;
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// Arguments of `pendulum run`.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Profile and overrides.
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Controller: a preset name (file stem in controllers/), a preset path, or `none`.
    #[arg(long, default_value = "none")]
    pub controller: String,
    /// How long the controller runs, s.
    #[arg(long, default_value = "10", value_parser = parse_seconds)]
    pub duration: f64,
    /// No real-time pacing: run on simulated time as fast as possible.
    #[arg(long)]
    pub fast: bool,
    /// Initial state THETA,OMEGA of the simulated pendulum (default: the profile's sim.theta0_rad, sim.omega0_rad_s).
    #[arg(long, value_parser = parse_state, allow_hyphen_values = true)]
    pub x0: Option<State>,
    /// Drive the real motor of a profile whose backend is "can" (asks for a confirmation on
    /// a terminal). Without it such a profile is refused.
    #[arg(long)]
    pub hardware: bool,
    /// Use the simulated motor even if the profile's backend is "can".
    #[arg(long)]
    pub sim: bool,
    /// Write a JSON summary.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Arm even if the pre-flight checks (can and virtual backends) fail; recorded.
    #[arg(long)]
    pub override_preflight: bool,
    /// Recording sinks.
    #[command(flatten)]
    pub rec: RecordArgs,
}

/// Recorder queue length (a full queue drops samples and counts them).
const RECORDER_CAPACITY: usize = 8192;

/// Run `pendulum run`.
pub fn run(a: &RunArgs) -> Result<ExitCode, CliError> {
    // `--json -` or `--csv -` take stdout: the command's own lines go to stderr then.
    let quiet_stdout = a.rec.to_stdout() || a.json.as_deref().is_some_and(super::common::is_stdout);
    super::paths::Files::new()
        .profile(&a.profile)
        .controller("--controller", &a.controller)
        .output("--json", a.json.as_deref())
        .record(&a.rec)
        .check()?;
    let profile = a.profile.load()?;
    let (controller, _) = build_controller(&a.controller, &profile).map_err(CliError::input)?;
    let x0 = a.x0.unwrap_or(profile.sim.x0);
    let backend = session::choose_backend(&profile, a.hardware, a.sim).map_err(CliError::Input)?;
    let on_hardware = backend == MotorBackend::Can;
    if on_hardware && (a.fast || a.x0.is_some()) {
        return Err(CliError::Input(
            "--fast and --x0 need the simulated motor (the profile's backend is \"can\"; add --sim)".into(),
        ));
    }
    if a.fast && backend == MotorBackend::Virtual && profile.virtual_.realtime {
        return Err(CliError::Input(
            "--fast needs the virtual motor in lockstep ('virtual.realtime' = true runs on wall time)".into(),
        ));
    }
    if on_hardware {
        super::common::confirm_hardware(&profile)?;
    }
    // A can or virtual session is recorded unless asked not to (checked writable before anything runs).
    let rec = a.rec.or_default(&profile, backend != MotorBackend::Sim, &a.controller)?;
    super::paths::Files::new().record(&rec).check()?;
    // Signals are caught from before the pre-flight on: one that arrives while the bus is being
    // opened and checked ends the run there, before anything is armed.
    let signal = Arc::new(AtomicUsize::new(0));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM, signal_hook::consts::SIGHUP] {
        signal_hook::flag::register_usize(sig, Arc::clone(&signal), sig as usize).map_err(CliError::failed)?;
    }
    let cleared = super::common::open_for_session(
        &profile,
        backend,
        Some(x0),
        &a.controller,
        &rec,
        a.duration,
        a.override_preflight,
    )?;
    let preflight = super::common::preflight_json(cleared.preflight.as_ref(), cleared.overridden);
    let opened = cleared.opened;
    if let sig @ 1.. = signal.load(Ordering::SeqCst) {
        return stopped_before_arming(a, &profile, backend, opened, preflight, sig);
    }
    let cfg = SessionConfig::from_profile(&profile);
    let n = cfg.ticks_for(a.duration);
    let mut builder = SessionBuilder::new(SessionConfig { max_ticks: Some(n + 16), ..cfg })
        .at(0, Command::Arm)
        .at(1, Command::Start)
        .at(n + 1, Command::Stop)
        .at(n + 2, Command::Disarm)
        .at(n + 4, Command::Quit);
    let mut grant: Option<Box<dyn Fn() + Send>> = None;
    if a.fast {
        let (clock, credits) = credit_clock(RECORDER_CAPACITY / 2);
        builder = builder.clock(Box::new(clock));
        grant = Some(Box::new(move || credits.grant(1)));
    }
    let mut meta = session::session_meta(&profile, &a.controller, backend.as_str());
    if !preflight.is_null() {
        meta = meta.with("preflight", serde_json::to_string_pretty(&preflight).unwrap_or_default());
    }
    let latch = EStopLatch::new();
    let recording =
        session::start_recording(&mut builder, &rec.sinks(Some(a.duration)), &meta, RECORDER_CAPACITY, grant, &latch)
            .map_err(CliError::Failed)?;
    let handle = builder
        .estop_latch(latch)
        .perturber(opened.perturber)
        .spawn(opened.motor, controller)
        .map_err(CliError::failed)?;
    say(
        quiet_stdout,
        format!(
            "running '{}' on profile '{}' for {} s at {} Hz{} (pid {})",
            a.controller,
            profile.name,
            a.duration,
            profile.loop_.rate_hz,
            if a.fast { ", fast" } else { "" },
            std::process::id()
        ),
    );
    let _ = std::io::stdout().flush();
    // a paced run is silent for its whole duration otherwise: a bar on stderr (hidden when
    // stderr is not a terminal, cleared at the end)
    let progress = (!a.fast).then(|| crate::analysis::progress::Progress::shown("session ticks", n as usize + 4));
    supervise(&handle, &signal, progress.as_ref());
    if let Some(p) = &progress {
        p.finish();
    }
    let report = handle.join().map_err(CliError::failed)?;
    let recorded = recording.finish(&report).map_err(CliError::Failed)?;
    let emulator = opened.emulator.and_then(session::emulator_end);
    let mut summary = summary_json(a, &profile, x0, &report, &recorded);
    summary["backend"] = json!(backend.as_str());
    summary["preflight"] = preflight;
    summary["emulator"] = json!(emulator);
    summary["software"] = json!(format!("{} ({})", env!("CARGO_PKG_VERSION"), env!("PENDULUM_GIT_COMMIT")));
    if let Some(path) = &a.json {
        write_json_atomic(path, &summary)?;
    }
    if !recorded.errors.is_empty() {
        errln!(
            "failed session: the recording failed ({}); the session was stopped, motor disabled: {}",
            recorded.errors.join("; "),
            report.motor_disabled
        );
        return Ok(ExitCode::FAILURE);
    }
    print_outcome(&report, recorded.samples as usize, quiet_stdout)
}

/// A signal came during the pre-flight: disable the motor (it was never armed), say so, write
/// the summary, exit 1.
fn stopped_before_arming(
    a: &RunArgs,
    profile: &crate::config::Profile,
    backend: MotorBackend,
    mut opened: session::OpenedMotor,
    preflight: serde_json::Value,
    sig: usize,
) -> Result<ExitCode, CliError> {
    let disabled = opened.motor.disable();
    drop(opened.motor);
    let emulator = opened.emulator.and_then(session::emulator_end);
    errln!(
        "stopped before arming: signal {sig} during the pre-flight; the motor was never enabled by this run{}",
        match &disabled {
            Ok(()) => ", and is disabled".to_string(),
            Err(e) => format!(" (its disable was not confirmed: {e})"),
        }
    );
    if let Some(path) = &a.json {
        let summary = json!({
            "controller": a.controller,
            "profile": profile.name,
            "backend": backend.as_str(),
            "fault": "signal",
            "signal": sig,
            "armed": false,
            "motor_disabled": disabled.is_ok(),
            "preflight": preflight,
            "emulator": emulator,
            "software": format!("{} ({})", env!("CARGO_PKG_VERSION"), env!("PENDULUM_GIT_COMMIT")),
        });
        write_json_atomic(path, &summary)?;
    }
    Ok(ExitCode::FAILURE)
}

/// Poll signals and the session; quit once a tripped session has disabled the motor.
fn supervise(handle: &SessionHandle, signal: &AtomicUsize, progress: Option<&crate::analysis::progress::Progress>) {
    let latch: EStopLatch = handle.estop_latch();
    let mut signalled = false;
    let mut quit_sent = false;
    while !handle.is_finished() {
        let sig = signal.swap(0, Ordering::SeqCst);
        if sig != 0 {
            if signalled {
                // A second signal: quit now (the loop still sends zero torque and disables).
                let _ = handle.send(Command::Quit);
            }
            latch.trip_signal(sig as i32);
            signalled = true;
        }
        let t = handle.latest();
        if let Some(p) = progress {
            p.set(t.tick as usize);
        }
        if !quit_sent && t.state.fault().is_some() && !t.motor_enabled {
            let _ = handle.send(Command::Quit);
            quit_sent = true;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// A line for the operator: stdout, or stderr when stdout carries `-` output.
fn say(to_stderr: bool, line: String) {
    if to_stderr {
        errln!("{line}");
    } else {
        outln!("{line}");
    }
}

/// Why a session without a fault still did not do its job: its scheduled arm or start was
/// refused (the motor did not answer the enable sequence, …), with the motor call's error.
fn refusal(report: &SessionReport) -> Option<String> {
    use crate::telemetry::EventKind;
    let (name, why) = report.events.iter().find_map(|e| match &e.kind {
        EventKind::Refused(n, why) if matches!(*n, "arm" | "start") => Some((*n, *why)),
        _ => None,
    })?;
    let call = report.events.iter().find_map(|e| match &e.kind {
        EventKind::MotorCallFailed(m) => Some(format!(" ({m})")),
        _ => None,
    });
    Some(format!("{name} refused: {why}{}", call.unwrap_or_default()))
}

fn print_outcome(report: &SessionReport, samples: usize, quiet_stdout: bool) -> Result<ExitCode, CliError> {
    let s = &report.stats;
    let fin = &report.last;
    if !report.disable_confirmed {
        errln!(
            "WARNING: the motor did not answer the disable sequence (the frames were sent): check that it is out \
             of motor mode (`pendulum motor status`, or power it off)"
        );
    }
    if let (None, Some(why)) = (report.fault, refusal(report)) {
        errln!("failed session: {why}; the controller never ran; motor disabled: {}", report.motor_disabled);
        return Ok(ExitCode::FAILURE);
    }
    match report.fault {
        None => {
            say(
                quiet_stdout,
                format!(
                    "clean run: {samples} samples, final θ = {:.6} rad, θ̇ = {:.6} rad/s; jitter p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs; motor disabled",
                    fin.pos_rad,
                    fin.vel_rad_s,
                    s.jitter_p50_s * 1e6,
                    s.jitter_p99_s * 1e6,
                    s.jitter_max_s * 1e6
                ),
            );
            Ok(ExitCode::SUCCESS)
        }
        Some(f) => {
            let (pos, vel) = report.trip_state.unwrap_or((fin.pos_rad, fin.vel_rad_s));
            errln!(
                "fault: {f} at θ = {pos:.6} rad, θ̇ = {vel:.6} rad/s (the state at the trip); final θ = {:.6} rad, \
                 θ̇ = {:.6} rad/s; motor disabled: {}",
                fin.pos_rad,
                fin.vel_rad_s,
                report.motor_disabled
            );
            Ok(ExitCode::FAILURE)
        }
    }
}

fn summary_json(
    a: &RunArgs,
    profile: &Profile,
    x0: State,
    r: &SessionReport,
    rec: &RecorderSummary,
) -> serde_json::Value {
    let s = &r.stats;
    let trips: Vec<_> = r.events.iter().filter(|e| matches!(e.kind, crate::telemetry::EventKind::Trip(_))).collect();
    json!({
        "profile": profile.name,
        "profile_hash": profile.hash(),
        "controller": a.controller,
        "rate_hz": profile.loop_.rate_hz,
        "duration_s": a.duration,
        "fast": a.fast,
        "x0": [x0.theta_rad, x0.omega_rad_s],
        "samples": rec.samples,
        "running_samples": rec.running_samples,
        "final_state": [r.last.pos_rad, r.last.vel_rad_s],
        "swingup_time_s": s.swingup_time_s,
        "controller_failure": r.events.iter().find_map(|e| match &e.kind {
            crate::telemetry::EventKind::ControllerFailed(m) => Some(m.clone()),
            _ => None,
        }),
        "fault": r.fault.map(|f| f.as_str()),
        "fault_detail": r.fault.map(|f| f.to_string()),
        "trip_state": r.trip_state.map(|(p, v)| [p, v]),
        "refused": refusal(r),
        "events_not_kept": r.events_not_kept,
        "trips": trips,
        "session_state": r.state.as_str(),
        "motor_disabled": r.motor_disabled,
        "disable_confirmed": r.disable_confirmed,
        "last_command_torque_nm": r.last_command.map_or(0.0, |c| c.torque_nm),
        "dropped_samples": rec.dropped_samples.max(s.dropped_samples),
        "recording": rec,
        "recording_failed": !rec.errors.is_empty(),
        "loop": s,
        "link": r.last.link,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::MotorCommand;
    use crate::actuator::{HwError, Motor, MotorState};

    /// A motor that never answers the enable sequence.
    struct Silent;
    impl Motor for Silent {
        fn enable(&mut self) -> Result<(), HwError> {
            Err(HwError::NoReply)
        }
        fn exchange(&mut self, _cmd: &MotorCommand) -> Result<MotorState, HwError> {
            Err(HwError::NotEnabled)
        }
        fn disable(&mut self) -> Result<(), HwError> {
            Ok(())
        }
    }

    #[test]
    fn a_session_whose_arm_is_refused_fails_by_name() {
        let profile = Profile::builtin_sim(&[]).unwrap();
        let report = SessionBuilder::new(SessionConfig::from_profile(&profile))
            .fast()
            .at(0, Command::Arm)
            .at(1, Command::Start)
            .at(20, Command::Quit)
            .spawn(Box::new(Silent), Box::new(crate::controllers::ZeroTorque))
            .unwrap()
            .join()
            .unwrap();
        assert_eq!(report.fault, None, "no trip: the motor was never enabled");
        let why = refusal(&report).expect("named");
        assert!(why.starts_with("arm refused: the motor did not enable (no reply from the motor)"), "{why}");
        assert_eq!(print_outcome(&report, 20, false).unwrap(), ExitCode::FAILURE, "never a clean run");
    }
}
