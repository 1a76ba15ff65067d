//! `pendulum console`: the operator's terminal UI (ratatui + crossterm on tokio).
//!
//! Tasks: the control thread (owned by the runtime) drives the motor; this task reads keys,
//! renders at ≤ 30 fps from the latest telemetry, and sends commands. Space/Esc trip the
//! e-stop latch *before* the key reaches the application state, so the e-stop never waits
//! for rendering. SIGHUP (lost SSH session), SIGTERM and SIGINT trip the latch with the
//! signal as the cause. Every exit path — `q`, Ctrl-C, a signal, an error, a panic of the UI
//! — joins the session, which ends with the motor commanded to zero torque and disabled; the
//! terminal is restored, and a summary is printed (and written with `--summary FILE`).

use super::CliError;
use super::common::ProfileArgs;
use super::console_plan::{self, PlanMsg};
use super::paths::write_json_atomic;
use crate::app::keys::{KeyMap, is_estop};
use crate::app::{Action, AppEvent, AppState, Mode, PreflightView, PresetEntry, ProfileSummary, TuneView, update};
use crate::config::MotorBackend;
use crate::config::Profile;
use crate::controllers::build::{build_controller, list_presets};
use crate::controllers::preset::Preset;
use crate::runtime::{Command, EStopLatch, SessionBuilder, SessionConfig, SessionHandle};
use crate::telemetry::{SessionEvent, SessionReport};
use crate::traj::Trajectory;
use clap::Args;
use crossterm::event::{Event, EventStream, KeyEventKind};
use futures::StreamExt;
use serde_json::json;
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use std::collections::HashMap;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::mpsc::Receiver;
use std::time::Duration;

/// Arguments of `pendulum console`.
#[derive(Debug, Clone, Default, Args)]
pub struct ConsoleArgs {
    /// Profile and overrides.
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Drive the real motor of a profile whose backend is "can" (arming asks for a
    /// confirmation). Without it (or `--sim`) such a profile is refused.
    #[arg(long)]
    pub hardware: bool,
    /// Use the simulated motor even if the profile's backend is "can".
    #[arg(long)]
    pub sim: bool,
    /// The controller loaded at start (default: energy-shaping-lqr).
    #[arg(long)]
    pub controller: Option<String>,
    /// Patch the key bindings from this TOML file (`[keys] arm = "a"`).
    #[arg(long, value_name = "FILE")]
    pub keys: Option<PathBuf>,
    /// Write the session summary (JSON) here on every exit path.
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// Recording sinks (as `pendulum run`; the .rrd footer is left out, the session being unbounded).
    #[command(flatten)]
    pub rec: super::common::RecordArgs,
    /// Allow arming although pre-flight checks (can and virtual backends) failed; recorded.
    #[arg(long)]
    pub override_preflight: bool,
    /// The planner preset the `g` key runs (planners/*.toml).
    #[arg(long, default_value = "ilqr-swingup")]
    pub planner: String,
}

/// Why the UI loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Exit {
    Quit,
    Signal(i32),
    InputClosed,
}

/// Run the console.
pub fn run(a: &ConsoleArgs) -> Result<ExitCode, CliError> {
    // Refuse before anything starts: without a controlling terminal (`setsid … < /dev/null`)
    // crossterm cannot read keys, and the e-stop key would be dead.
    let no_tty = if !std::io::stdout().is_terminal() {
        Some("stdout is not a TTY")
    } else if std::fs::File::open("/dev/tty").is_err() {
        Some("there is no controlling terminal (/dev/tty cannot be opened)")
    } else {
        None
    };
    if let Some(why) = no_tty {
        return Err(CliError::Input(format!(
            "pendulum console needs a terminal, but {why}. For headless sessions use \
             `pendulum run --controller PRESET --duration S` or `pendulum script FILE`."
        )));
    }
    let planner = crate::planners::preset::resolve_plan_preset(&a.planner).ok();
    super::paths::Files::new()
        .profile(&a.profile)
        .controller("--controller", a.controller.as_deref().unwrap_or("energy-shaping-lqr"))
        .input("--keys", a.keys.as_deref())
        .input("--planner", planner.as_deref())
        .output("--summary", a.summary.as_deref())
        .record(&a.rec)
        .check()?;
    let mut profile = a.profile.load()?;
    let mode = mode_of(&profile, a.hardware, a.sim)?;
    // A dry run should not teach that a balanced pendulum stays up unpowered: the simulated
    // motor gets sensor noise and a small disturbance unless the profile sets `sim.noise_*`.
    let default_noise = mode == Mode::Sim && profile.sim.noise.is_none();
    if default_noise {
        profile.sim.noise = Some(crate::config::SimNoise::CONSOLE_DEFAULT);
    }
    let keys = match &a.keys {
        Some(p) => KeyMap::load(p).map_err(CliError::Input)?,
        None => KeyMap::default(),
    };
    let (presets, skipped) = preset_entries();
    let initial = a.controller.clone().unwrap_or_else(|| "energy-shaping-lqr".into());
    let (controller, _) = build_controller(&initial, &profile).map_err(CliError::input)?;
    let (initial_roa, initial_funnel, initial_pad) = (controller.roa(), controller.funnel(), controller.gamepad());
    let backend = crate::session::choose_backend(&profile, a.hardware, a.sim).map_err(CliError::Input)?;
    // A can or virtual session is recorded unless asked not to (checked writable before anything runs).
    let rec = a.rec.or_default(&profile, mode != Mode::Sim, &initial)?;
    super::paths::Files::new().record(&rec).check()?;
    // The pre-flight runs before the session exists (the motor is only read); its verdict
    // gates the arm key inside the console, where the operator sees it.
    let inputs = crate::session::PreflightInputs {
        controller: Some(initial.clone()).filter(|c| c != "none"),
        recording_dir: rec
            .record
            .as_ref()
            .or(rec.csv.as_ref())
            .and_then(|f| f.parent())
            .map(|d| if d.as_os_str().is_empty() { std::path::PathBuf::from(".") } else { d.to_path_buf() }),
        duration_s: 600.0,
    };
    let cleared = crate::session::open_checked(&profile, backend, None, &inputs, true)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    let opened = cleared.opened;
    let preflight = cleared.preflight.map(|p| PreflightView {
        checks: p.checks.iter().map(|c| (c.pass, c.name.to_string(), c.value.clone(), c.bound.clone())).collect(),
        pass: p.pass,
        overridden: a.override_preflight && !p.pass,
    });
    let mut builder = SessionBuilder::new(SessionConfig::from_profile(&profile));
    let events = builder.events(1024);
    let latch = EStopLatch::new();
    let mut meta = crate::session::session_meta(&profile, &initial, backend.as_str());
    if let Some(p) = &preflight {
        let checks: Vec<_> = p
            .checks
            .iter()
            .map(|c| serde_json::json!({"name": c.1, "pass": c.0, "value": c.2, "bound": c.3}))
            .collect();
        meta = meta.with(
            "preflight",
            serde_json::to_string_pretty(
                &serde_json::json!({"checks": checks, "pass": p.pass, "overridden": p.overridden}),
            )
            .unwrap_or_default(),
        );
    }
    let recorder = crate::session::start_recording(&mut builder, &rec.sinks(None), &meta, 8192, None, &latch)
        .map_err(CliError::Failed)?;
    let handle = builder
        .estop_latch(latch.clone())
        .perturber(opened.perturber)
        .spawn(opened.motor, controller)
        .map_err(CliError::failed)?;
    let mut state = AppState::new(mode, ProfileSummary::of(&profile), presets, &initial);
    state.keys = keys;
    state.roa = initial_roa;
    state.funnel = initial_funnel;
    state.gamepad = initial_pad;
    state.color = std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
    state.planner = a.planner.clone();
    if default_noise {
        let n = crate::config::SimNoise::CONSOLE_DEFAULT;
        state.log_line(format!(
            "sim: sensor noise σ {} rad, {} rad/s and a {} N·m disturbance (console default; set sim.noise_pos_rad, \
             sim.noise_vel_rad_s, sim.disturbance_nm to change, 0 for none)",
            n.pos_rad, n.vel_rad_s, n.disturbance_nm
        ));
    }
    state.show_preflight = preflight.is_some();
    if let Some(p) = &preflight {
        state.log_line(match (p.pass, p.overridden) {
            (true, _) => "pre-flight: all checks pass".into(),
            (false, true) => "pre-flight FAILED, overridden (--override-preflight, recorded)".into(),
            (false, false) => "pre-flight FAILED: arming refused (f shows the checks)".into(),
        });
    }
    state.preflight = preflight;
    for s in skipped {
        state.log_line(s);
    }
    state.recording = rec.record.as_ref().or(rec.csv.as_ref()).map(|p| (p.display().to_string(), 0));
    let exit = run_ui(&mut state, &handle, &events, &latch, &profile);
    let extra = json!({
        "backend": backend.as_str(),
        "preflight": state.preflight.as_ref().map(|p| json!({
            "checks": p.checks.iter().map(|c| json!({"name": c.1, "pass": c.0, "value": c.2, "bound": c.3})).collect::<Vec<_>>(),
            "pass": p.pass,
            "overridden": p.overridden,
        })),
        "software": format!("{} ({})", env!("CARGO_PKG_VERSION"), env!("PENDULUM_GIT_COMMIT")),
        "log": state.history,
    });
    finish(handle, exit, a, recorder, extra, opened.emulator)
}

/// The console asks for its confirmation when arming on hardware (in the UI).
fn mode_of(profile: &Profile, hardware: bool, sim: bool) -> Result<Mode, CliError> {
    Ok(match crate::session::choose_backend(profile, hardware, sim).map_err(CliError::Input)? {
        MotorBackend::Can => Mode::Hardware,
        MotorBackend::Virtual => Mode::Virtual,
        MotorBackend::Sim => Mode::Sim,
    })
}

/// The selectable presets; presets that fail to load are listed in the log instead.
fn preset_entries() -> (Vec<PresetEntry>, Vec<String>) {
    let (mut ok, mut bad) = (Vec::new(), Vec::new());
    for path in list_presets() {
        match Preset::load(&path) {
            Ok(p) => ok.push(PresetEntry { name: p.name, kind: p.kind.as_str().into(), description: p.description }),
            Err(e) => bad.push(format!("preset skipped: {e}")),
        }
    }
    (ok, bad)
}

/// Run the UI on a tokio runtime; a panic in it still reaches `finish` (after e-stop).
fn run_ui(
    state: &mut AppState,
    handle: &SessionHandle,
    events: &Receiver<SessionEvent>,
    latch: &EStopLatch,
    profile: &Profile,
) -> Result<Exit, String> {
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().map_err(|e| e.to_string())?;
    let mut terminal = init_terminal().map_err(|e| format!("cannot set up the terminal: {e}"))?;
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        rt.block_on(ui_loop(&mut terminal, state, handle, events, latch, profile))
    }));
    // The terminal may be gone (a killed tmux, a dropped SSH link): restoring it must not panic.
    // ratatui's `Terminal` reports a failed `show_cursor` from its `Drop` with `eprintln!`,
    // which panics on a dead stderr; so when showing the cursor fails, it is never dropped.
    if terminal.show_cursor().is_err() {
        std::mem::forget(terminal);
    } else {
        drop(terminal);
    }
    let _ = ratatui::try_restore();
    match result {
        Ok(r) => r,
        Err(_) => {
            latch.trip();
            Err("the console panicked; the motor was e-stopped".into())
        }
    }
}

/// Raw mode and the alternate screen, with a panic hook that restores the terminal without
/// ever panicking itself. (`ratatui::init`'s hook reports a failed restore with `eprintln!`,
/// which panics on a dead terminal; a panic inside the hook aborts the process before the
/// session is joined — the motor would be left to its last command.)
fn init_terminal() -> std::io::Result<ratatui::DefaultTerminal> {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let _ = ratatui::try_restore();
        previous(info);
    }));
    crossterm::terminal::enable_raw_mode()?;
    crossterm::execute!(std::io::stdout(), crossterm::terminal::EnterAlternateScreen)?;
    ratatui::Terminal::new(ratatui::backend::CrosstermBackend::new(std::io::stdout()))
}

async fn ui_loop(
    term: &mut ratatui::DefaultTerminal,
    state: &mut AppState,
    handle: &SessionHandle,
    events: &Receiver<SessionEvent>,
    latch: &EStopLatch,
    profile: &Profile,
) -> Result<Exit, String> {
    use tokio::signal::unix::{SignalKind, signal};
    let sig = |k: SignalKind| signal(k).map_err(|e| e.to_string());
    let (mut hup, mut term_sig, mut int) =
        (sig(SignalKind::hangup())?, sig(SignalKind::terminate())?, sig(SignalKind::interrupt())?);
    let mut input = EventStream::new();
    let mut frame = tokio::time::interval(Duration::from_millis(33));
    frame.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut quit_at: Option<tokio::time::Instant> = None;
    let mut jobs = Jobs { build_budget_s: profile.console.build_budget_s, ..Jobs::default() };
    loop {
        tokio::select! {
            _ = frame.tick() => {
                while let Ok(e) = events.try_recv() {
                    update(state, AppEvent::Session(e));
                }
                jobs.poll(state);
                if let Some(cmd) = jobs.poll_build(state)
                    && handle.send(cmd).is_err()
                {
                    state.log_line("the control loop has ended".into());
                }
                if let Some((file, _)) = &state.recording {
                    let bytes = std::fs::metadata(file).map_or(0, |m| m.len());
                    update(state, AppEvent::Recording(bytes));
                }
                update(state, AppEvent::Tick(handle.latest(), handle.stats()));
                term.draw(|f| crate::ui::render(f, state)).map_err(|e| e.to_string())?;
                if quit_at.is_some_and(|t| tokio::time::Instant::now() >= t || !state.latest.motor_enabled) {
                    return Ok(Exit::Quit);
                }
            }
            ev = input.next() => match ev {
                Some(Ok(Event::Key(k))) if k.kind == KeyEventKind::Press => {
                    if is_estop(k.code) {
                        latch.trip(); // straight to the loop, before any state or rendering
                    }
                    for action in update(state, AppEvent::Key(k)) {
                        if perform(action, handle, state, profile, &mut jobs) && quit_at.is_none() {
                            quit_at = Some(tokio::time::Instant::now() + Duration::from_secs(2));
                        }
                    }
                }
                Some(Ok(_)) => {}
                Some(Err(_)) | None => {
                    latch.trip();
                    return Ok(Exit::InputClosed);
                }
            },
            _ = hup.recv() => return Ok(signalled(latch, SIGHUP)),
            _ = term_sig.recv() => return Ok(signalled(latch, SIGTERM)),
            _ = int.recv() => return Ok(signalled(latch, SIGINT)),
        }
    }
}

fn signalled(latch: &EStopLatch, sig: i32) -> Exit {
    latch.trip_signal(sig);
    Exit::Signal(sig)
}

type Built = Result<Box<dyn crate::controllers::Controller>, String>;

/// A controller being built off the UI task (a TVLQR solve along a long trajectory takes
/// seconds): the key and signal task never waits for it.
struct Build {
    name: String,
    rx: Receiver<Built>,
    started: std::time::Instant,
}

/// Background planning jobs, the trajectories they produced, and the controller being built
/// (given up after `build_budget_s`, the profile's `console.build_budget_s`).
#[derive(Default)]
struct Jobs {
    running: Option<Receiver<PlanMsg>>,
    planned: HashMap<String, Arc<Trajectory>>,
    building: Option<Build>,
    build_budget_s: f64,
}

impl Jobs {
    /// Build `name` on a worker thread; a newer request replaces an older one.
    fn start_build(&mut self, name: String, profile: &Profile, state: &mut AppState) {
        let (profile, planned, n) = (profile.clone(), self.planned.get(&name).cloned(), name.clone());
        self.start_build_with(name, state, move || match planned {
            Some(traj) => console_plan::tvlqr_along(&profile, traj),
            None => build_controller(&n, &profile).map(|(c, _)| c).map_err(|e| e.to_string()),
        });
    }

    /// Build with `build` on a worker thread under the name (the log's label) `name`.
    fn start_build_with(&mut self, name: String, state: &mut AppState, build: impl FnOnce() -> Built + Send + 'static) {
        let (tx, rx) = std::sync::mpsc::channel();
        let spawned = std::thread::Builder::new().name("pendulum-build".into()).spawn(move || {
            let _ = tx.send(build());
        });
        match spawned {
            Ok(_) => {
                state.log_line(format!("building '{name}'…"));
                self.building = Some(Build { name, rx, started: std::time::Instant::now() });
            }
            Err(e) => state.load_failed(format!("cannot load '{name}': {e}")),
        }
    }

    /// Hand a finished build to the session, or give up on one over its budget (its thread
    /// is left to end on its own; its result is dropped).
    fn poll_build(&mut self, state: &mut AppState) -> Option<Command> {
        let b = self.building.as_ref()?;
        match b.rx.try_recv() {
            Ok(Ok(c)) => {
                state.roa = c.roa();
                state.funnel = c.funnel();
                state.gamepad = c.gamepad();
                state.load_done();
                let cmd = Command::SwitchController(c, b.name.clone());
                self.building = None;
                return Some(cmd);
            }
            Ok(Err(e)) => state.load_failed(format!("cannot load '{}': {e}", b.name)),
            Err(std::sync::mpsc::TryRecvError::Empty) if b.started.elapsed().as_secs_f64() <= self.build_budget_s => {
                return None;
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => state.load_failed(format!(
                "cannot load '{}': building it took longer than {} s (console.build_budget_s); abandoned",
                b.name, self.build_budget_s
            )),
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                state.load_failed(format!("cannot load '{}': the build failed", b.name));
            }
        }
        self.building = None;
        None
    }

    /// Forward what the running job reported.
    fn poll(&mut self, state: &mut AppState) {
        let Some(rx) = &self.running else { return };
        while let Ok(msg) = rx.try_recv() {
            match msg {
                PlanMsg::Progress(n, cost) => {
                    update(state, AppEvent::PlanProgress(n, cost));
                }
                PlanMsg::Done(result) => {
                    let planner = state.planning.as_ref().map_or_else(String::new, |p| p.0.clone());
                    let entry = format!("plan:{planner}");
                    let done = result.map(|traj| {
                        self.planned.insert(entry.clone(), traj);
                        entry
                    });
                    update(state, AppEvent::PlanDone(done));
                    self.running = None;
                    return;
                }
            }
        }
    }
}

/// Send one action to the session; returns true for Quit.
fn perform(action: Action, handle: &SessionHandle, state: &mut AppState, profile: &Profile, jobs: &mut Jobs) -> bool {
    let cmd = match action {
        Action::Arm => Command::Arm,
        Action::Start => Command::Start,
        Action::Stop => Command::Stop,
        Action::Disarm => Command::Disarm,
        Action::Reset => Command::Reset,
        Action::EStop => Command::EStop,
        Action::Kick(t, d) => Command::Perturb(t, d),
        Action::Unwind => Command::Unwind,
        Action::Zero => Command::Zero,
        Action::Quit => return true,
        Action::Plan(preset) => {
            jobs.running = Some(console_plan::start(&tokio::runtime::Handle::current(), &preset, profile));
            return false;
        }
        Action::Load(name) => {
            jobs.start_build(name, profile, state);
            return false;
        }
        Action::TuneOpen => {
            match super::console_tune::Tunable::load(&state.loaded) {
                Ok(t) => {
                    let fields = t.fields();
                    if fields.is_empty() {
                        state.log_line(format!("tune: '{}' has no numeric keys", state.loaded));
                    } else {
                        state.tune = Some(TuneView { preset: t.name, fields, ..TuneView::default() });
                    }
                }
                Err(e) => state.log_line(format!("tune: {e}")),
            }
            return false;
        }
        Action::TuneApply(preset, edits) => {
            let label = format!("{preset} (tuned: {})", super::console_tune::describe(&edits));
            let p = profile.clone();
            jobs.start_build_with(label, state, move || {
                super::console_tune::Tunable::load(&preset).and_then(|t| t.build(&edits, &p))
            });
            return false;
        }
        Action::TuneSave(preset, edits) => {
            let saved = super::console_tune::Tunable::load(&preset)
                .and_then(|t| t.save(&edits, &std::env::current_dir().unwrap_or_default()));
            let line = match saved {
                Ok(path) => format!("tune: saved as {} (load it by name next time)", path.display()),
                Err(e) => format!("tune: not saved: {e}"),
            };
            if let Some(t) = state.tune.as_mut() {
                t.message = line.clone();
            }
            state.log_line(line);
            return false;
        }
    };
    if handle.send(cmd).is_err() {
        state.log_line("the control loop has ended".into());
    }
    false
}

/// Join the session (the motor ends disabled), print and write the summary.
fn finish(
    handle: SessionHandle,
    exit: Result<Exit, String>,
    a: &ConsoleArgs,
    recorder: crate::session::Recording,
    extra: serde_json::Value,
    emulator: Option<std::thread::JoinHandle<crate::hardware::virtual_motor::VirtualMotor>>,
) -> Result<ExitCode, CliError> {
    if matches!(exit, Ok(Exit::InputClosed) | Err(_)) {
        handle.estop(); // the operator's terminal is gone or the UI failed: stop the motor
    }
    let _ = handle.send(Command::Quit);
    let report = handle.join().map_err(CliError::failed)?;
    let recording_failed = !recorder.finish(&report).map_err(CliError::Failed)?.errors.is_empty();
    let mut summary = summary_json(&report, &exit);
    summary["recording_failed"] = json!(recording_failed);
    for (k, v) in extra.as_object().into_iter().flatten() {
        summary[k] = v.clone();
    }
    summary["emulator"] = json!(emulator.and_then(crate::session::emulator_end));
    if let Some(path) = &a.summary {
        write_json_atomic(path, &summary)?;
    }
    // The terminal may be gone (SIGHUP): never panic on a dead stdout.
    let _ = writeln!(
        std::io::stdout(),
        "session ended ({}): state {}, fault {}, motor disabled: {}, {} events",
        summary["exit"].as_str().unwrap_or("?"),
        report.state.as_str(),
        report.fault.map_or("none", |f| f.as_str()),
        report.motor_disabled,
        report.events.len()
    );
    match exit {
        Ok(Exit::Quit) if report.fault.is_none() && !recording_failed => Ok(ExitCode::SUCCESS),
        Ok(_) => Ok(ExitCode::from(1)),
        Err(e) => Err(CliError::Failed(e)),
    }
}

fn summary_json(r: &SessionReport, exit: &Result<Exit, String>) -> serde_json::Value {
    let exit = match exit {
        Ok(Exit::Quit) => "quit".to_string(),
        Ok(Exit::Signal(s)) => format!("signal {s}"),
        Ok(Exit::InputClosed) => "input closed".into(),
        Err(e) => format!("error: {e}"),
    };
    json!({
        "exit": exit,
        "state": r.state.as_str(),
        "fault": r.fault.map(|f| f.as_str()),
        "motor_disabled": r.motor_disabled,
        "last_command_torque_nm": r.last_command.map(|c| c.torque_nm),
        "final_state": [r.last.pos_rad, r.last.vel_rad_s],
        "swingup_time_s": r.stats.swingup_time_s,
        "events": r.events.iter().map(crate::app::update::describe).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> AppState {
        let p = Profile::builtin_sim(&[]).unwrap();
        AppState::new(Mode::Sim, ProfileSummary::of(&p), Vec::new(), "none")
    }

    #[test]
    fn a_build_over_its_budget_is_abandoned_without_waiting() {
        let (tx, rx) = std::sync::mpsc::channel::<Built>();
        let started = std::time::Instant::now() - Duration::from_secs_f64(2.1);
        let building = Some(Build { name: "slow".into(), rx, started });
        let mut jobs = Jobs { building, build_budget_s: 2.0, ..Jobs::default() };
        let mut s = state();
        let t0 = std::time::Instant::now();
        assert!(jobs.poll_build(&mut s).is_none());
        assert!(t0.elapsed() < Duration::from_millis(100), "polling never blocks");
        assert!(jobs.building.is_none());
        assert!(s.log.iter().any(|l| l.contains("took longer than 2 s (console.build_budget_s)")), "{:?}", s.log);
        drop(tx);
    }

    /// Build `name` on the built-in profile as the console does, polling until it is handed over.
    fn build_and_wait(name: &str) -> (Command, AppState) {
        let mut jobs = Jobs { build_budget_s: 20.0, ..Jobs::default() };
        let mut s = state();
        jobs.start_build(name.into(), &Profile::builtin_sim(&[]).unwrap(), &mut s);
        let end = std::time::Instant::now() + Duration::from_secs(20);
        loop {
            if let Some(c) = jobs.poll_build(&mut s) {
                return (c, s);
            }
            assert!(std::time::Instant::now() < end, "{:?}", s.log);
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    #[test]
    fn a_build_is_handed_over_when_done_and_never_blocks_before() {
        let (cmd, s) = build_and_wait("lqr");
        assert!(matches!(cmd, Command::SwitchController(_, ref n) if n == "lqr"), "{cmd:?}");
        assert_eq!(s.roa, None, "plain lqr has no hand-over region");
    }

    #[test]
    fn a_roa_gated_preset_brings_its_ellipse_to_the_console() {
        let (_, s) = build_and_wait("energy-shaping-roa-lqr");
        assert!(s.funnel.is_none());
        let e = s.roa.expect("the inside_roa hand-over's ellipse");
        assert!((e.rho - 0.8 * 3.6).abs() < 0.05, "ρ after the 0.8 factor: {}", e.rho);
        assert!(e.contains(std::f64::consts::PI, 0.0) && !e.contains(0.0, 0.0));
    }

    #[test]
    fn a_tvlqr_preset_with_a_funnel_brings_it_to_the_console() {
        let (_, s) = build_and_wait("tvlqr-dircol-n60");
        let f = s.funnel.as_ref().expect("the preset's funnel");
        assert_eq!((f.x0.len(), f.rho.len(), f.s.len()), (60, 60, 60));
        assert_eq!(f.x0[0], (0.0, 0.0));
        assert!((f.x0[59].0 - std::f64::consts::PI).abs() < 1e-6, "{:?}", f.x0[59]);
    }
}
