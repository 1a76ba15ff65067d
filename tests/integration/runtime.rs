//! The session runtime on the simulated motor: state transitions, every trip and its safe
//! stop, e-stop latency, fast/paced determinism, and signals delivered to the real binary.

use crate::repo;
use pendulum::actuator::{HwError, Motor, MotorCommand, MotorState};
use pendulum::config::Profile;
use pendulum::controllers::{ControlError, Controller, Measurement, Output, ZeroTorque};
use pendulum::hardware::faults::FaultPlan;
use pendulum::hardware::sim_motor::{MotorEvent, SimMotor};
use pendulum::plant::State;
use pendulum::runtime::{Clock, Command, EStopLatch, ScriptedClock, SessionBuilder, SessionConfig};
use pendulum::telemetry::{EventKind, Fault, SessionReport, SessionState, Telemetry};
use std::f64::consts::PI;
use std::io::{BufRead, BufReader};
use std::process::{Command as Proc, Stdio};

fn profile(set: &[&str]) -> Profile {
    let o: Vec<_> = set.iter().map(|s| s.parse().unwrap()).collect();
    Profile::builtin_sim(&o).unwrap()
}

/// A test controller: constant torque, then a misbehaviour from tick `at` of the run on.
struct Misbehave {
    torque_nm: f64,
    at: u64,
    what: &'static str,
    n: u64,
}

impl Misbehave {
    fn new(torque_nm: f64, at: u64, what: &'static str) -> Box<Self> {
        Box::new(Self { torque_nm, at, what, n: 0 })
    }
}

impl Controller for Misbehave {
    fn name(&self) -> &'static str {
        "misbehave"
    }
    fn reset(&mut self, _x0: &State) {
        self.n = 0;
    }
    fn set_goal(&mut self, _goal: &State) {}
    fn control(&mut self, _m: &Measurement) -> Result<Output, ControlError> {
        self.n += 1;
        if self.n <= self.at {
            return Ok(Output::torque(self.torque_nm));
        }
        match self.what {
            "nan" => Ok(Output::torque(f64::NAN)),
            "error" => Err(ControlError::Failed { controller: "misbehave", reason: "test" }),
            "panic" => panic!("test panic in the controller"),
            _ => Ok(Output::torque(self.torque_nm)),
        }
    }
}

struct Run {
    report: SessionReport,
    samples: Vec<Telemetry>,
    motor: Vec<MotorEvent>,
}

fn run(
    p: &Profile,
    x0: State,
    c: Box<dyn Controller>,
    faults: FaultPlan,
    clock: Option<Box<dyn Clock>>,
    schedule: Vec<(u64, Command)>,
) -> Run {
    let motor = SimMotor::from_profile(p).unwrap().with_state(x0).with_faults(faults);
    let log = motor.log();
    let cfg = SessionConfig { max_ticks: Some(20_000), ..SessionConfig::from_profile(p) };
    let mut b = SessionBuilder::new(cfg);
    b = match clock {
        Some(c) => b.clock(c),
        None => b.fast(),
    };
    for (t, cmd) in schedule {
        b = b.at(t, cmd);
    }
    let rx = b.recorder(30_000);
    let report = b.spawn(Box::new(motor), c).unwrap().join().unwrap();
    Run { report, samples: rx.try_iter().collect(), motor: log.events() }
}

fn basic(quit_at: u64) -> Vec<(u64, Command)> {
    vec![(0, Command::Arm), (1, Command::Start), (quit_at, Command::Quit)]
}

fn trip_tick(r: &Run) -> u64 {
    r.report.events.iter().find(|e| matches!(e.kind, EventKind::Trip(_))).expect("a trip").tick
}

fn refused(r: &Run, name: &str) -> bool {
    r.report.events.iter().any(|e| matches!(e.kind, EventKind::Refused(n, _) if n == name))
}

fn accepted(r: &Run, name: &str) -> bool {
    r.report.events.iter().any(|e| matches!(e.kind, EventKind::Accepted(n) if n == name))
}

/// After the trip: the next command is all zero, no later command has torque or kp, and the
/// motor is disabled after them and never enabled again; the state is latched.
fn assert_safe_stop(r: &Run, fault: Fault) {
    assert_eq!(r.report.fault, Some(fault), "{:?}", r.report.events);
    let k = trip_tick(r) as usize;
    let cmds: Vec<(usize, MotorCommand)> = r
        .motor
        .iter()
        .enumerate()
        .filter_map(|(i, e)| if let MotorEvent::Command { cmd, .. } = e { Some((i, *cmd)) } else { None })
        .collect();
    assert_eq!(cmds[k + 1].1, MotorCommand::ZERO, "zero torque right after the trip");
    for (_, c) in &cmds[k + 1..] {
        assert!(c.torque_nm == 0.0 && c.kp == 0.0, "{c:?}");
    }
    let first_disable = r.motor.iter().position(|e| *e == MotorEvent::Disable).expect("disabled");
    assert!(first_disable > cmds[k + 1].0, "zero torque, then disable");
    assert!(!r.motor[first_disable..].contains(&MotorEvent::Enable), "not re-enabled");
    assert!(r.report.motor_disabled);
    assert!(matches!(r.report.state, SessionState::Fault(_) | SessionState::EStop(_)));
    assert!(r.samples.iter().skip(k).all(|s| s.state == r.report.state), "latched");
}

fn latched_schedule(quit_at: u64) -> Vec<(u64, Command)> {
    let mut s = basic(quit_at);
    s.push((quit_at - 2, Command::Arm));
    s.push((quit_at - 1, Command::Start));
    s
}

#[test]
fn velocity_limit_trips_and_latches() {
    let p = profile(&["safety.max_velocity_rad_s=3"]);
    let r = run(&p, State::new(1.5, 0.0), Box::new(ZeroTorque), FaultPlan::default(), None, latched_schedule(600));
    assert_safe_stop(&r, Fault::VelocityLimit);
    assert!(refused(&r, "arm") && refused(&r, "start"));
}

#[test]
fn position_limit_trips() {
    let p = profile(&["safety.max_position_rad=1.0"]);
    let r = run(&p, State::new(0.0, 5.0), Box::new(ZeroTorque), FaultPlan::default(), None, latched_schedule(600));
    assert_safe_stop(&r, Fault::PositionLimit);
    assert!(r.samples[trip_tick(&r) as usize].pos_rad > 1.0);
}

#[test]
fn nan_torque_trips() {
    let r = run(
        &profile(&[]),
        State::DOWN,
        Misbehave::new(0.5, 20, "nan"),
        FaultPlan::default(),
        None,
        latched_schedule(600),
    );
    assert_safe_stop(&r, Fault::ControllerNonFinite);
    assert_eq!(trip_tick(&r), 21);
}

#[test]
fn controller_error_trips() {
    let r = run(
        &profile(&[]),
        State::DOWN,
        Misbehave::new(0.5, 20, "error"),
        FaultPlan::default(),
        None,
        latched_schedule(600),
    );
    assert_safe_stop(&r, Fault::ControllerError);
}

#[test]
fn controller_panic_trips() {
    let r = run(
        &profile(&[]),
        State::DOWN,
        Misbehave::new(0.5, 20, "panic"),
        FaultPlan::default(),
        None,
        latched_schedule(600),
    );
    assert_safe_stop(&r, Fault::Panic);
}

#[test]
fn missed_replies_trip_after_the_budget() {
    let p = profile(&["safety.max_missed_replies=5"]);
    let faults = FaultPlan { silence_after: Some(31), ..Default::default() };
    let r = run(&p, State::DOWN, Misbehave::new(0.5, 1000, ""), faults, None, latched_schedule(600));
    assert_safe_stop(&r, Fault::MissedReplies);
    assert_eq!(trip_tick(&r), 34, "the fifth consecutive miss");
    assert_eq!(
        r.motor.iter().filter(|e| matches!(e, MotorEvent::Command { cmd, .. } if cmd.torque_nm != 0.0)).count(),
        29,
        "a missed reply means zero torque"
    );
}

#[test]
fn motor_error_code_trips() {
    let faults = FaultPlan { error_code_after: Some((31, 2)), ..Default::default() };
    let r = run(&profile(&[]), State::DOWN, Misbehave::new(0.5, 1000, ""), faults, None, latched_schedule(600));
    assert_safe_stop(&r, Fault::MotorError(2));
    assert_eq!(trip_tick(&r), 30);
}

#[test]
fn overruns_beyond_the_budget_trip() {
    let p = profile(&["safety.max_overruns=3"]);
    let clock: Box<dyn Clock> = Box::new(ScriptedClock::late_from(40, 0.004));
    let r =
        run(&p, State::DOWN, Misbehave::new(0.5, 1000, ""), FaultPlan::default(), Some(clock), latched_schedule(600));
    assert_safe_stop(&r, Fault::Overrun);
    assert_eq!(trip_tick(&r), 43, "the fourth consecutive overrun");
}

#[test]
fn reset_needs_rest_then_arming_works_again() {
    let p = profile(&["safety.max_velocity_rad_s=3", "safety.stop_damping_s=5", "safety.stop_damping_kd=2"]);
    let mut s = basic(2000);
    s.extend([(100, Command::Reset), (300, Command::Arm), (1800, Command::Reset), (1810, Command::Arm)]);
    let r = run(&p, State::new(1.5, 0.0), Box::new(ZeroTorque), FaultPlan::default(), None, s);
    assert!(trip_tick(&r) < 100);
    assert!(refused(&r, "reset") && refused(&r, "arm"), "refused while the stop runs");
    assert!(accepted(&r, "reset"));
    assert_eq!(r.samples[1805].state, SessionState::Disarmed);
    assert_eq!(r.samples[1815].state, SessionState::Armed);
    assert_eq!(r.report.fault, None);
    assert_eq!(r.motor.iter().filter(|e| **e == MotorEvent::Enable).count(), 2);
}

#[test]
fn every_state_transition() {
    let s = vec![
        (0, Command::Start),
        (0, Command::Arm),
        (5, Command::Start),
        (20, Command::Stop),
        (25, Command::Stop),
        (30, Command::Start),
        (40, Command::Disarm),
        (45, Command::Reset),
        (50, Command::Arm),
        (60, Command::Disarm),
        (70, Command::Quit),
    ];
    let r = run(&profile(&[]), State::DOWN, Misbehave::new(0.3, 10_000, ""), FaultPlan::default(), None, s);
    use SessionState::*;
    let at = |t: usize| r.samples[t].state;
    assert_eq!(
        (at(0), at(4), at(5), at(19), at(20), at(29), at(30), at(39)),
        (Armed, Armed, Running, Running, Stopped, Stopped, Running, Running)
    );
    assert_eq!((at(40), at(49), at(50), at(60)), (Disarmed, Disarmed, Armed, Disarmed));
    assert!(refused(&r, "start") && refused(&r, "stop") && refused(&r, "reset"));
    assert!(r.samples[41..50].iter().all(|s| !s.motor_enabled));
    // Disarm while running: one zero command, then disable.
    let disables: Vec<usize> =
        r.motor.iter().enumerate().filter(|(_, e)| **e == MotorEvent::Disable).map(|(i, _)| i).collect();
    assert_eq!(r.motor[disables[0] - 1], MotorEvent::Command { cmd: MotorCommand::ZERO, applied: true });
    assert_eq!(r.report.fault, None);
    assert!(r.report.motor_disabled);
    assert_eq!(r.samples.len(), 71, "70 ticks and the final sample after the shutdown");
    let last = r.samples.last().unwrap();
    assert!(!last.motor_enabled && last.tick == 70, "{last:?}");
}

#[test]
fn switching_the_controller_is_atomic_and_recorded() {
    let s = vec![
        (0, Command::Arm),
        (1, Command::Start),
        (10, Command::SwitchController(Misbehave::new(-0.7, 1000, ""), "minus".into())),
        (20, Command::Quit),
    ];
    let r = run(&profile(&[]), State::DOWN, Misbehave::new(0.7, 1000, ""), FaultPlan::default(), None, s);
    assert_eq!(r.samples[9].des_torque_nm, 0.7);
    assert_eq!(r.samples[10].des_torque_nm, -0.7, "the switch takes effect in its tick");
    assert!(r.report.events.iter().any(|e| e.tick == 10 && e.kind == EventKind::Switched("minus".into())));
}

#[test]
fn estop_command_zeroes_the_same_tick_and_latches() {
    let mut s = latched_schedule(600);
    s.push((50, Command::EStop));
    let r = run(&profile(&[]), State::DOWN, Misbehave::new(0.5, 10_000, ""), FaultPlan::default(), None, s);
    assert_safe_stop(&r, Fault::EStop);
    assert_eq!(trip_tick(&r), 50);
    let cmds: Vec<_> = r
        .motor
        .iter()
        .filter_map(|e| if let MotorEvent::Command { cmd, .. } = e { Some(*cmd) } else { None })
        .collect();
    assert_eq!(cmds[49].torque_nm, 0.5);
    assert_eq!(cmds[50], MotorCommand::ZERO);
}

#[test]
fn estop_latch_latency_is_one_tick() {
    let p = profile(&[]);
    let motor = SimMotor::from_profile(&p).unwrap();
    let log = motor.log();
    let b = SessionBuilder::new(SessionConfig::from_profile(&p))
        .at(0, Command::Arm)
        .at(1, Command::Start)
        .at(100_000, Command::Quit);
    let h = b.spawn(Box::new(motor), Misbehave::new(0.5, 1_000_000, "")).unwrap();
    while h.latest().tick < 10 {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let requested_after = h.latest().tick;
    h.estop();
    while h.latest().motor_enabled || h.latest().state.fault().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    h.send(Command::Quit).unwrap();
    let report = h.join().unwrap();
    let k = report.events.iter().find(|e| e.kind == EventKind::Trip(Fault::EStop)).unwrap().tick;
    // No upper bound here (that would be a wall-clock assertion); see the exact test below.
    assert!(k > requested_after, "{k} after {requested_after}");
    let cmds = log.commands();
    assert_eq!(cmds[k as usize - 1].torque_nm, 0.5);
    assert_eq!(cmds[k as usize], MotorCommand::ZERO, "the tick that sees the request sends zero torque");
}

/// Trips the latch from inside exchange number `at`, i.e. during tick `at`, after that
/// tick's latch check: the request is exactly one tick old when tick `at + 1` starts.
struct TripDuringExchange {
    inner: SimMotor,
    latch: EStopLatch,
    at: u64,
    n: u64,
}

impl Motor for TripDuringExchange {
    fn enable(&mut self) -> Result<(), HwError> {
        self.inner.enable()
    }
    fn exchange(&mut self, cmd: &MotorCommand) -> Result<MotorState, HwError> {
        if self.n == self.at {
            self.latch.trip();
        }
        self.n += 1;
        self.inner.exchange(cmd)
    }
    fn disable(&mut self) -> Result<(), HwError> {
        self.inner.disable()
    }
}

#[test]
fn estop_request_is_answered_by_the_next_tick_exactly() {
    let p = profile(&[]);
    let inner = SimMotor::from_profile(&p).unwrap();
    let log = inner.log();
    let latch = EStopLatch::new();
    let motor = TripDuringExchange { inner, latch: latch.clone(), at: 30, n: 0 };
    let b = SessionBuilder::new(SessionConfig::from_profile(&p)).fast().estop_latch(latch);
    let b = b.at(0, Command::Arm).at(1, Command::Start).at(400, Command::Quit);
    let report = b.spawn(Box::new(motor), Misbehave::new(0.5, 1_000_000, "")).unwrap().join().unwrap();
    let k = report.events.iter().find(|e| e.kind == EventKind::Trip(Fault::EStop)).unwrap().tick;
    assert_eq!(k, 31, "requested during tick 30, seen by tick 31");
    let cmds = log.commands();
    assert_eq!(cmds[30].torque_nm, 0.5);
    assert_eq!(cmds[31], MotorCommand::ZERO, "tick 31 commands zero torque");
    assert!(cmds[31..].iter().all(|c| c.torque_nm == 0.0));
    assert_eq!(log.events().last(), Some(&MotorEvent::Disable));
}

fn physics(s: &[Telemetry]) -> Vec<[f64; 8]> {
    s.iter()
        .map(|t| {
            [t.time_s, t.pos_rad, t.vel_rad_s, t.torque_nm, t.des_pos_rad, t.des_vel_rad_s, t.des_torque_nm, t.energy_j]
        })
        .collect()
}

#[test]
fn fast_runs_are_identical_and_match_a_paced_run() {
    let p = profile(&[]);
    let make = || pendulum::controllers::build_controller("energy-shaping", &p).unwrap().0;
    let fast = |_| run(&p, State::new(0.3, 0.0), make(), FaultPlan::default(), None, basic(40));
    let (a, b) = (fast(0), fast(1));
    assert_eq!(a.samples.len(), 41, "40 ticks and the final sample");
    assert_eq!(physics(&a.samples), physics(&b.samples));
    let paced = run(
        &p,
        State::new(0.3, 0.0),
        make(),
        FaultPlan::default(),
        Some(Box::new(pendulum::runtime::RealClock::new(0.005))),
        basic(40),
    );
    assert_eq!(physics(&a.samples), physics(&paced.samples), "0.2 s at 200 Hz, paced vs fast");
    let states = |r: &Run| r.samples.iter().map(|s| s.state).collect::<Vec<_>>();
    assert_eq!(states(&a), states(&paced));
    assert!(a.samples.iter().any(|s| s.des_torque_nm != 0.0));
}

// ---- the real binary ----

fn pendulum(args: &[&str]) -> std::process::Output {
    Proc::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

#[test]
fn cli_run_fast_clean_and_faulted() {
    let dir = tempfile::tempdir().unwrap();
    let (json, csv) = (dir.path().join("r.json"), dir.path().join("r.csv"));
    let o = pendulum(&[
        "run",
        "--fast",
        "--duration",
        "2",
        "--x0",
        "0.5,0",
        "--controller",
        "gravity-compensation",
        "--json",
        json.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(v["fault"].is_null());
    assert_eq!(v["running_samples"], 400);
    // Two free ticks before the first command (arm, start) leave a slow drift; a free
    // pendulum from 0.5 rad would be near -0.5 rad by now.
    let (th, om) = (v["final_state"][0].as_f64().unwrap(), v["final_state"][1].as_f64().unwrap());
    assert!((th - 0.5).abs() < 0.15 && om.abs() < 0.2, "gravity compensation holds: {th} {om}");
    assert_eq!(v["motor_disabled"], true);
    assert_eq!(v["dropped_samples"], 0);
    let body = std::fs::read_to_string(&csv).unwrap();
    assert!(
        body.starts_with("time,position,velocity,torque,des_position,des_velocity,des_torque,"),
        "the reference data_measured.csv columns, then ours"
    );
    assert_eq!(body.lines().count(), v["samples"].as_u64().unwrap() as usize + 1);

    let o = pendulum(&[
        "run",
        "--fast",
        "--duration",
        "5",
        "--x0",
        "2,0",
        "--set",
        "safety.max_velocity_rad_s=3",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["fault"], "velocity_limit");
    assert_eq!(v["last_command_torque_nm"], 0.0);
}

#[test]
fn cli_run_on_a_can_profile_needs_the_bus_or_sim() {
    let profile = repo("profiles/dfki-bench.toml");
    // A can profile without --hardware is refused, naming the flag (hardware is never a default).
    let o = pendulum(&["run", "--duration", "0.1", "--profile", profile.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("add --hardware") && err.contains("--sim"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("s.toml");
    let body = format!(
        "profile = {:?}\ncontroller = \"lqr\"\nsteps = [\"arm\", {{ run_for = 0.1 }}]\n[assert]\nno_trips = true\n",
        profile.to_str().unwrap()
    );
    std::fs::write(&sc, body).unwrap();
    let o = pendulum(&["script", sc.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("add --hardware"));
    let o = pendulum(&["run", "--fast", "--hardware", "--duration", "0.1", "--profile", profile.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("need the simulated motor"));
    // a CAN interface that does not exist: a clear failure naming it, nothing armed
    let o = pendulum(&[
        "run",
        "--hardware",
        "--duration",
        "0.1",
        "--profile",
        profile.to_str().unwrap(),
        "--set",
        "motor.interface=nocan7",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("nocan7") && err.contains("motor 1"), "{err}");
    let o = pendulum(&["run", "--fast", "--duration", "0.1", "--sim", "--profile", profile.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

fn signal_run(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("r.json");
    let mut child = Proc::new(env!("CARGO_BIN_EXE_pendulum"))
        .args([
            "run",
            "--duration",
            "30",
            "--controller",
            "energy-shaping",
            "--x0",
            "0.2,0",
            "--json",
            json.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    assert!(line.starts_with("running"), "{line}");
    let k = Proc::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
    assert!(k.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(1), "{signal}: exits non-zero, not killed");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["fault"], "signal", "{signal}");
    assert_eq!(v["motor_disabled"], true);
    assert_eq!(v["last_command_torque_nm"], 0.0);
    assert_eq!(v["session_state"], "estop");
}

#[test]
fn sigterm_stops_the_session_safely() {
    signal_run("TERM");
}

#[test]
fn sighup_stops_the_session_safely() {
    signal_run("HUP");
}

#[test]
fn sigint_stops_the_session_safely() {
    signal_run("INT");
}

/// A recording that fails mid-run (a file-size limit) is a failed session: the session is
/// stopped with fault `recording`, the motor ends disabled, the exit code is 1 and the JSON
/// says so — never "clean run".
#[test]
fn a_recording_that_fails_mid_run_stops_the_session_and_fails_it() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, json) = (dir.path().join("s.csv"), dir.path().join("s.json"));
    let cmd = format!(
        "ulimit -f 100; exec {} run --controller energy-shaping-lqr --duration 30 --fast --csv {} --json {}",
        env!("CARGO_BIN_EXE_pendulum"),
        csv.display(),
        json.display()
    );
    let o = Proc::new("sh").args(["-c", &cmd]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "a failed session, not a kill by SIGXFSZ: {err}");
    assert!(err.contains("the recording failed"), "{err}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(s["recording_failed"], true, "{s}");
    assert_eq!(s["fault"], "recording", "{s}");
    assert_eq!(s["motor_disabled"], true);
    assert!(s["running_samples"].as_u64().unwrap() < 6000, "stopped early: {s}");
}

/// Kicks reach only a simulated motor, through its own handle: with the handle the pendulum
/// moves; without one (a real motor has none) `Perturb` is refused.
#[test]
fn perturb_needs_the_simulated_motors_handle() {
    let p = profile(&[]);
    let kick = |with_handle: bool| {
        let motor = SimMotor::from_profile(&p).unwrap();
        let handle = motor.perturber();
        let mut b = SessionBuilder::new(SessionConfig::from_profile(&p))
            .fast()
            .at(0, Command::Arm)
            .at(2, Command::Perturb(1.0, 0.1))
            .at(60, Command::Quit);
        if with_handle {
            b = b.perturber(Some(handle));
        }
        b.spawn(Box::new(motor), Box::new(ZeroTorque)).unwrap().join().unwrap()
    };
    let kicked = kick(true);
    assert!(accepted_in(&kicked, "perturb") && kicked.last.pos_rad.abs() > 0.01, "{:?}", kicked.last);
    let refused = kick(false);
    assert!(refused.events.iter().any(|e| matches!(e.kind, EventKind::Refused("perturb", _))), "{:?}", refused.events);
    assert_eq!(refused.last.pos_rad, 0.0);
}

fn accepted_in(r: &SessionReport, name: &str) -> bool {
    r.events.iter().any(|e| matches!(e.kind, EventKind::Accepted(n) if n == name))
}

/// The position-limit trap: a pendulum hanging still two turns out (4π, beyond the 3.5π
/// default limit) trips on every arm; an unwind while disarmed takes the turns off (the pose
/// is unchanged), after which arming works. Unwinding is refused while the motor is enabled.
#[test]
fn unwind_frees_a_pendulum_resting_beyond_the_position_limit() {
    let p = profile(&[]);
    let x0 = State::new(4.0 * PI, 0.0);
    let trapped = run(&p, x0, Box::new(ZeroTorque), FaultPlan::default(), None, basic(20));
    assert_eq!(trapped.report.fault, Some(Fault::PositionLimit), "4π is beyond max_position_rad");
    let schedule =
        vec![(2, Command::Unwind), (5, Command::Arm), (6, Command::Unwind), (10, Command::Disarm), (12, Command::Quit)];
    let r = run(&p, x0, Box::new(ZeroTorque), FaultPlan::default(), None, schedule);
    assert_eq!(r.report.fault, None, "{:?}", r.report.events);
    let unwound: Vec<_> = r
        .report
        .events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::Unwound(turns, from, to) => Some((*turns, *from, *to)),
            _ => None,
        })
        .collect();
    assert_eq!(unwound.len(), 1, "{:?}", r.report.events);
    let (turns, from, to) = unwound[0];
    assert_eq!(turns, 2);
    assert!((from - 4.0 * PI).abs() < 1e-9 && to.abs() < 1e-9, "{from} → {to}");
    assert!(accepted(&r, "arm"), "arming works after the unwind");
    assert!(refused(&r, "unwind"), "the second unwind (motor enabled) is refused");
    let last = r.samples.last().unwrap();
    assert!(last.pos_rad.abs() < 1e-6, "the reported angle stays unwound: {}", last.pos_rad);
}

#[test]
fn unwind_and_zero_are_refused_while_the_pendulum_moves() {
    let p = profile(&[]);
    let r = run(
        &p,
        State::new(4.0 * PI, 1.0),
        Box::new(ZeroTorque),
        FaultPlan::default(),
        None,
        vec![(2, Command::Unwind), (3, Command::Zero), (6, Command::Quit)],
    );
    assert!(refused(&r, "unwind") && refused(&r, "zero"), "{:?}", r.report.events);
    assert!(
        r.report.events.iter().any(|e| matches!(e.kind, EventKind::Refused("unwind", "the pendulum is not at rest")))
    );
    // the simulated motor has no encoder to zero
    let r = run(
        &p,
        State::new(0.0, 0.0),
        Box::new(ZeroTorque),
        FaultPlan::default(),
        None,
        vec![(2, Command::Zero), (4, Command::Quit)],
    );
    assert!(refused(&r, "zero"));
}

/// The simulated motor's sensor noise and disturbance: reproducible from the seed, and enough
/// that an unpowered pendulum released at the top falls (without them it would balance there).
#[test]
fn simulated_noise_is_seeded_and_a_balanced_unpowered_pendulum_falls() {
    let quiet = profile(&[]);
    let noisy =
        profile(&["sim.noise_pos_rad=0.001", "sim.noise_vel_rad_s=0.02", "sim.disturbance_nm=0.02", "sim.seed=7"]);
    let top = State::new(PI, 0.0);
    let schedule = || vec![(3000, Command::Quit)];
    let still = run(&quiet, top, Box::new(ZeroTorque), FaultPlan::default(), None, schedule());
    assert!((still.samples.last().unwrap().pos_rad - PI).abs() < 1e-9, "noiseless: stays balanced");
    let a = run(&noisy, top, Box::new(ZeroTorque), FaultPlan::default(), None, schedule());
    let b = run(&noisy, top, Box::new(ZeroTorque), FaultPlan::default(), None, schedule());
    assert_eq!(a.samples.last().unwrap().pos_rad, b.samples.last().unwrap().pos_rad, "same seed, same run");
    assert!(a.samples.iter().any(|s| (s.pos_rad - PI).abs() > 1.0), "the disturbance tips it over");
    let bad = Profile::builtin_sim(&["sim.noise_pos_rad=-1".parse().unwrap()]).unwrap_err().to_string();
    assert!(bad.contains("'sim.noise_pos_rad' = -1"), "{bad}");
}

/// The predictive guard trips a run bound for the velocity limit before the plain limit
/// does, and leaves a clean energy-shaping + LQR swing-up alone.
#[test]
fn the_predictive_guard_trips_ahead_of_the_limit_and_not_a_clean_swing_up() {
    let es = || pendulum::controllers::build_controller("energy-shaping", &profile(&[])).unwrap().0;
    let plain = profile(&["safety.max_velocity_rad_s=3.0"]);
    let guarded = profile(&["safety.max_velocity_rad_s=3.0", "safety.guard_horizon_s=0.3"]);
    let a = run(&plain, State::DOWN, es(), FaultPlan::default(), None, basic(4000));
    let b = run(&guarded, State::DOWN, es(), FaultPlan::default(), None, basic(4000));
    assert_eq!(a.report.fault, Some(Fault::VelocityLimit));
    assert_eq!(b.report.fault, Some(Fault::PredictedLimit), "{:?}", b.report.events);
    let (ta, tb) = (trip_tick(&a), trip_tick(&b));
    assert!(tb < ta, "the guard trips first: tick {tb} vs {ta}");
    let peak = |r: &Run| r.samples.iter().fold(0.0_f64, |m, s| m.max(s.vel_rad_s.abs()));
    assert!(peak(&b) < 3.0, "guarded, the velocity never reaches the limit: {}", peak(&b));
    assert!(
        b.report.events.iter().any(|e| matches!(&e.kind, EventKind::TripState(_, _, why) if why.contains("predicted")))
    );
    assert_safe_stop(&b, Fault::PredictedLimit);
    // a clean swing-up and balance with the default limits and the guard on
    let esl = pendulum::controllers::build_controller("energy-shaping-lqr", &profile(&[])).unwrap().0;
    let clean =
        run(&profile(&["safety.guard_horizon_s=0.3"]), State::DOWN, esl, FaultPlan::default(), None, basic(3000));
    assert_eq!(clean.report.fault, None, "{:?}", clean.report.events);
    let last = clean.samples.last().unwrap();
    assert!((last.pos_rad - PI).abs() < 0.1, "it swung up: {}", last.pos_rad);
}

/// `[estimation]`: the controllers see the estimate, the recording keeps both. The running
/// mean is the reference motor loop's (the previous 10 replies, not the current one); a
/// Kalman filter swings up and balances on a noisy velocity.
#[test]
fn online_velocity_estimates_are_recorded_beside_the_raw_reply() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    let noisy = ["--set", "sim.noise_vel_rad_s=0.05", "--set", "sim.noise_pos_rad=0.001"];
    let run = |est: &str| {
        let set = format!("estimation.velocity={est}");
        let mut args = vec!["run", "--controller", "energy-shaping-lqr", "--duration", "8", "--fast", "--set", &set];
        args.extend(noisy);
        args.extend(["--csv", csv.to_str().unwrap(), "--json", "-"]);
        let o = Proc::new(env!("CARGO_BIN_EXE_pendulum")).args(&args).output().unwrap();
        assert!(o.status.success(), "{est}: {}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let rows = pendulum::record::RecordingReader::open(&csv).unwrap().map(Result::unwrap).collect::<Vec<_>>();
        (j, rows, std::fs::read_to_string(&csv).unwrap())
    };
    let (_, _, text) = run("running_mean");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (iv, ie) =
        (header.iter().position(|h| *h == "velocity").unwrap(), header.iter().position(|h| *h == "vel_filt").unwrap());
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[iv].parse().unwrap(), f[ie].parse().unwrap())
        })
        .collect();
    for i in 11..rows.len() - 1 {
        let mean = rows[i - 10..i].iter().map(|r| r.0).sum::<f64>() / 10.0;
        assert!(
            (rows[i].1 - mean).abs() < 1e-12,
            "row {i}: vel_filt {} vs the mean of the previous 10 {mean}",
            rows[i].1
        );
    }
    let (j, _, _) = run("kalman");
    assert!(j["fault"].is_null(), "{j}");
    let fin = j["final_state"][0].as_f64().unwrap();
    assert!((fin - PI).abs() < 0.1, "the Kalman-fed swing-up balances: {fin}");
}
