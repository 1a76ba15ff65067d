//! Scripted sessions: run a [`Scenario`] headless on the session runtime and check it.
//!
//! The control thread is the runtime's own ([`SessionBuilder`]); this module only supervises
//! it: it consumes every sample (writing the recording, tracking the assertions, walking the
//! steps) and queues the steps' commands. In fast mode the loop runs on a credit clock with a
//! window of one tick ([`crate::runtime::credit`]): tick `k + 1` starts only after the
//! supervisor has seen sample `k`, so a scenario gives the same samples on every run and every
//! machine. Paced mode (requested by the scenario, or on hardware) runs in real time and the
//! supervisor reacts within a few milliseconds. SIGINT/SIGTERM/SIGHUP trip the e-stop and
//! abort the remaining steps.

pub mod checks;
pub mod junit;
pub mod scenario;
mod scenario_check;
mod scenario_load;
pub mod scenario_raw;
mod steps;

pub use checks::{Check, Tracker};

use crate::config::MotorBackend;
use crate::config::Profile;
use crate::controllers::{Controller, build_controller};
use crate::record::{Recorder, RecorderConfig, RecorderSummary, RecordingMeta};
use crate::runtime::{Credits, SessionBuilder, SessionConfig, SessionHandle, credit_clock};
use crate::script::scenario::{Mode, ProfileRef, Scenario, Step};
use crate::telemetry::{SessionReport, Telemetry};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};
use steps::Steps;
use thiserror::Error;

/// Why a scenario could not be run (as opposed to: ran and failed a check).
#[derive(Debug, Error)]
pub enum ScriptError {
    /// Bad input: profile, presets, steps that the backend cannot do.
    #[error("{0}")]
    Input(String),
    /// The session or the recording could not start.
    #[error("{0}")]
    Failed(String),
}

/// How to run a scenario.
#[derive(Debug, Clone, Default)]
pub struct ScriptOptions {
    /// Where the recording goes.
    pub recorder: RecorderConfig,
    /// Use the simulated motor even if the profile's backend is `can`.
    pub sim: bool,
    /// Drive the real motor of a "can" profile (`--hardware`; without it such a profile is
    /// refused).
    pub hardware: bool,
    /// Stop on these signals (shared with the caller's handler); `None`: no signal handling.
    pub signal: Option<Arc<AtomicUsize>>,
    /// Arm even if the pre-flight (can and virtual backends) fails; recorded.
    pub override_preflight: bool,
}

/// The result of a scenario.
#[derive(Debug, Clone)]
pub struct ScriptOutcome {
    /// Scenario name.
    pub name: String,
    /// Fast or paced.
    pub mode: Mode,
    /// Every check: the steps, then the assertions, then the motor's final state.
    pub checks: Vec<Check>,
    /// The session's report.
    pub report: SessionReport,
    /// The recording's summary.
    pub recording: RecorderSummary,
    /// Wall time, s.
    pub wall_s: f64,
    /// Profile name and hash.
    pub profile: (String, String),
    /// The pre-flight run before arming (can and virtual backends) and whether its failures
    /// were overridden.
    pub preflight: Option<(crate::session::Preflight, bool)>,
}

impl ScriptOutcome {
    /// Whether every check holds.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }
}

fn input(e: impl std::fmt::Display) -> ScriptError {
    ScriptError::Input(e.to_string())
}

/// Load the scenario's profile with its overrides.
pub fn load_profile(sc: &Scenario) -> Result<Profile, ScriptError> {
    let r = match &sc.profile {
        ProfileRef::Builtin => Profile::builtin_sim(&sc.set),
        ProfileRef::Path(p) => Profile::load(p, &sc.set),
    };
    r.map_err(|e| ScriptError::Input(format!("{}: profile: {e}", sc.path.display())))
}

/// Everything a session needs, built and checked before it starts.
struct Prepared {
    profile: Profile,
    controller: Box<dyn Controller>,
    switches: Vec<Box<dyn Controller>>,
    motor: crate::session::OpenedMotor,
    preflight: Option<(crate::session::Preflight, bool)>,
    mode: Mode,
}

fn prepare(sc: &Scenario, opts: &ScriptOptions) -> Result<Prepared, ScriptError> {
    let profile = load_profile(sc)?;
    let at = |e: &dyn std::fmt::Display| ScriptError::Input(format!("{}: {e}", sc.path.display()));
    let (controller, _) = build_controller(&sc.controller, &profile).map_err(|e| at(&e))?;
    let mut switches = Vec::new();
    for s in &sc.steps {
        if let Step::Switch(name) = s {
            switches.push(build_controller(name, &profile).map_err(|e| at(&e))?.0);
        }
    }
    let backend = crate::session::choose_backend(&profile, opts.hardware, opts.sim).map_err(|e| at(&e))?;
    let perturbs = sc.steps.iter().any(|s| matches!(s, Step::Perturb { .. }));
    if backend == MotorBackend::Can && (sc.x0.is_some() || perturbs || sc.mode == Some(Mode::Fast)) {
        return Err(at(
            &"'x0', 'perturb' and mode \"fast\" need the simulated motor (the profile's backend is \"can\")",
        ));
    }
    if backend == MotorBackend::Virtual && perturbs {
        return Err(at(&"'perturb' needs the simulated motor (the profile's backend is \"virtual\")"));
    }
    if backend == MotorBackend::Virtual && profile.virtual_.realtime && sc.mode == Some(Mode::Fast) {
        return Err(at(&"mode \"fast\" needs an emulator in lockstep ('virtual.realtime' = true runs on wall time)"));
    }
    let inputs = crate::session::PreflightInputs {
        controller: (sc.controller != "none").then(|| sc.controller.clone()),
        recording_dir: None, // the command line checked its outputs before anything ran
        duration_s: sc.max_duration_s,
    };
    let cleared = crate::session::open_checked(&profile, backend, sc.x0, &inputs, opts.override_preflight).map_err(
        |e| match e {
            crate::session::PreflightRefusal::Open(crate::session::SessionError::Sim(e)) => input(e),
            e => ScriptError::Failed(format!("{}: {e}", sc.path.display())),
        },
    )?;
    let preflight = cleared.preflight.map(|p| (p, cleared.overridden));
    let motor = cleared.opened;
    let mode = match backend {
        MotorBackend::Can => Mode::Paced,
        MotorBackend::Virtual if profile.virtual_.realtime => Mode::Paced,
        _ => sc.mode.unwrap_or(Mode::Fast),
    };
    Ok(Prepared { profile, controller, switches, motor, preflight, mode })
}

/// Run `sc` to the end and check it.
pub fn run_scenario(sc: &Scenario, opts: &ScriptOptions) -> Result<ScriptOutcome, ScriptError> {
    let mut p = prepare(sc, opts)?;
    // a signal during the pre-flight ends the scenario there, before anything is armed
    if let Some(sig) = opts.signal.as_ref().map(|s| s.load(std::sync::atomic::Ordering::SeqCst)).filter(|s| *s != 0) {
        let disabled = p.motor.motor.disable();
        return Err(ScriptError::Failed(format!(
            "stopped before arming: signal {sig} during the pre-flight; the motor was never enabled by this scenario{}",
            match disabled {
                Ok(()) => ", and is disabled".to_string(),
                Err(e) => format!(" (its disable was not confirmed: {e})"),
            }
        )));
    }
    let cfg = SessionConfig::from_profile(&p.profile);
    let max_ticks = cfg.ticks_for(sc.max_duration_s) + 1;
    let mut builder = SessionBuilder::new(SessionConfig { max_ticks: Some(max_ticks), ..cfg });
    let mut credits = None;
    if p.mode == Mode::Fast {
        let (clock, c) = credit_clock(1);
        builder = builder.clock(Box::new(clock));
        credits = Some(c);
    }
    let rx = builder.recorder(1 << 16);
    let meta = RecordingMeta::new(&p.profile, &sc.controller)
        .with("scenario", format!("{} ({})", sc.name, sc.path.display()))
        .with("mode", if p.mode == Mode::Fast { "fast" } else { "paced" })
        .with("backend", p.motor.backend.as_str());
    let meta = match crate::session::preset_text(&sc.controller) {
        Some(text) => meta.with("preset", text),
        None => meta,
    };
    let meta = match &p.preflight {
        Some((pf, overridden)) => meta.with(
            "preflight",
            serde_json::to_string_pretty(
                &serde_json::json!({"checks": pf.checks, "pass": pf.pass, "overridden": overridden}),
            )
            .unwrap_or_default(),
        ),
        None => meta,
    };
    let mut rec = Recorder::open(&opts.recorder, &meta).map_err(|e| ScriptError::Failed(e.to_string()))?;
    let mut tracker = Tracker::new(&sc.asserts);
    let mut steps = Steps::new(sc.steps.clone(), p.switches);
    let started = Instant::now();
    let handle = builder
        .perturber(p.motor.perturber)
        .spawn(p.motor.motor, p.controller)
        .map_err(|e| ScriptError::Failed(e.to_string()))?;
    supervise(&handle, &rx, credits.as_ref(), opts, &mut rec, &mut tracker, &mut steps);
    let report = handle.join().map_err(|e| ScriptError::Failed(e.to_string()))?;
    let emulator = p.motor.emulator.and_then(crate::session::emulator_end);
    if !steps.is_done() {
        steps.abort("the session ended before this step (max_duration_s or a panic)");
    }
    let mut checks = steps.checks(&report);
    checks.extend(tracker.checks(&report));
    checks.push(Check::new(
        "motor disabled at the end",
        report.motor_disabled,
        format!("final session state {}", report.state.as_str()),
    ));
    if let Some((pf, overridden)) = &p.preflight {
        let detail = match (pf.pass, overridden) {
            (true, _) => format!("{} checks pass", pf.checks.len()),
            (false, true) => format!("OVERRIDDEN: {}", pf.failures().join("; ")),
            (false, false) => pf.failures().join("; "),
        };
        checks.insert(0, Check::new("pre-flight", pf.pass || *overridden, detail));
    }
    if let Some(e) = emulator {
        checks.push(Check::new(
            "emulator left disabled",
            !e.motor_mode && e.command_zero,
            format!(
                "motor mode {}, stored command {}, {} frames, peak |τ| {:.3} N·m",
                if e.motor_mode { "ON" } else { "off" },
                if e.command_zero { "zero" } else { "NON-ZERO" },
                e.frames,
                e.peak_abs_torque_nm
            ),
        ));
    }
    let recording = rec.finish(Some(&report));
    for e in &recording.errors {
        checks.push(Check::new("recording", false, e.clone()));
    }
    Ok(ScriptOutcome {
        name: sc.name.clone(),
        mode: p.mode,
        checks,
        report,
        recording,
        wall_s: started.elapsed().as_secs_f64(),
        profile: (p.profile.name.clone(), p.profile.hash()),
        preflight: p.preflight,
    })
}

/// Consume every sample until the session ends: record it, track the assertions, walk the
/// steps; in fast mode grant the next tick only after that.
fn supervise(
    handle: &SessionHandle,
    rx: &Receiver<Telemetry>,
    credits: Option<&Credits>,
    opts: &ScriptOptions,
    rec: &mut Recorder,
    tracker: &mut Tracker,
    steps: &mut Steps,
) {
    let wait = if credits.is_some() { Duration::from_secs(2) } else { Duration::from_millis(10) };
    loop {
        match rx.recv_timeout(wait) {
            Ok(t) => {
                rec.push(&t);
                if rec.has_failed() && !handle.estop_latch().is_tripped() {
                    // A session whose record is lost is stopped (fault `recording`).
                    handle.estop_latch().trip_recording();
                }
                tracker.on(&t);
                let cmds =
                    if signalled(opts, handle) { steps.abort("aborted by a signal") } else { steps.on_sample(&t) };
                send_all(handle, cmds);
            }
            // Fast mode: a tick that published nothing (a caught panic) still needs a credit.
            Err(RecvTimeoutError::Timeout) if !handle.is_finished() => rec.poll(),
            Err(_) => break,
        }
        if let Some(c) = credits {
            c.grant(1);
        }
    }
}

fn signalled(opts: &ScriptOptions, handle: &SessionHandle) -> bool {
    let Some(sig) = &opts.signal else { return false };
    match sig.load(Ordering::SeqCst) {
        0 => false,
        s => {
            handle.estop_latch().trip_signal(s as i32);
            true
        }
    }
}

fn send_all(handle: &SessionHandle, cmds: Vec<crate::runtime::Command>) {
    for c in cmds {
        // A closed queue means the session has ended; the checks report what was not applied.
        let _ = handle.send(c);
    }
}
