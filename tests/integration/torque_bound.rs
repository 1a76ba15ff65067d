//! The torque bound end to end: |applied torque| ≤ the profile's limit at every firmware
//! evaluation (≤ 1 ms substeps) of every tick, for controllers, motor-side gains, start
//! states and trips — on the runtime's simulated motor and through the CAN driver and codec
//! to the AK80-6 emulator, which applies the *decoded* command. Plus one test per way the
//! limit used to be exceeded: unbounded gains, the damped stop at speed, a limit above the
//! motor's peak, quantisation, and the thermal (RMS) rating.

use pendulum::actuator::MotorSpec;
use pendulum::config::Profile;
use pendulum::controllers::build_controller;
use pendulum::hardware::driver::CanMotor;
use pendulum::hardware::sim_motor::SimMotor;
use pendulum::hardware::virtual_bus::virtual_bus;
use pendulum::hardware::virtual_motor::{Clocking, VirtualMotor};
use pendulum::plant::State;
use pendulum::runtime::{Command, SessionBuilder, SessionConfig};
use pendulum::telemetry::{EventKind, Fault, SessionReport};
use proptest::prelude::*;
use std::process::Command as Proc;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

fn profile(set: &[String]) -> Result<Profile, String> {
    let o: Vec<_> = set.iter().map(|s| s.parse().unwrap()).collect();
    Profile::builtin_sim(&o).map_err(|e| e.to_string())
}

/// The schedule: arm, start, then an e-stop at `estop_at` (if any), quit at `quit_at`.
fn session(cfg: SessionConfig, estop_at: Option<u64>, quit_at: u64) -> SessionBuilder {
    let mut b = SessionBuilder::new(SessionConfig { max_ticks: Some(quit_at + 10), ..cfg })
        .fast()
        .at(0, Command::Arm)
        .at(1, Command::Start)
        .at(quit_at, Command::Quit);
    if let Some(k) = estop_at {
        b = b.at(k, Command::EStop);
    }
    b
}

/// A session on the simulated motor; returns the report and the largest |τ| it applied.
fn on_sim(p: &Profile, x0: State, controller: &str, estop_at: Option<u64>, ticks: u64) -> (SessionReport, f64) {
    let motor = SimMotor::from_profile(p).unwrap().with_state(x0);
    let log = motor.log();
    let (c, _) = build_controller(controller, p).unwrap();
    let report = session(SessionConfig::from_profile(p), estop_at, ticks).spawn(Box::new(motor), c).unwrap();
    (report.join().unwrap(), log.peak_abs_torque_nm())
}

/// The same session through the CAN driver and codec to the emulator on the in-process bus.
fn on_emulator(p: &Profile, x0: State, controller: &str, estop_at: Option<u64>, ticks: u64) -> (SessionReport, f64) {
    let spec = p.motor_spec().unwrap().clone();
    let (host, mut dev) = virtual_bus();
    let stop = Arc::new(AtomicBool::new(false));
    let s2 = stop.clone();
    let dt_s = p.loop_.period_s();
    let mut vm = VirtualMotor::new(spec.clone(), p.motor.can_id, p.pendulum, x0);
    let emulator = std::thread::spawn(move || {
        vm.serve(&mut dev, Clocking::Lockstep { dt_s }, &s2).unwrap();
        vm
    });
    let motor = CanMotor::new(host, spec, p.motor.can_id, Duration::from_millis(500));
    let (c, _) = build_controller(controller, p).unwrap();
    let report = session(SessionConfig::from_profile(p), estop_at, ticks).spawn(Box::new(motor), c).unwrap();
    let report = report.join().unwrap();
    stop.store(true, Ordering::Relaxed);
    let vm = emulator.join().unwrap();
    assert!(!vm.motor_mode(), "the emulator ends out of motor mode");
    (report, vm.peak_abs_torque_nm())
}

const CONTROLLERS: [&str; 6] = ["gravity-compensation", "pid", "energy-shaping-lqr", "lqr", "tvlqr", "energy-shaping"];

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random controllers, accepted motor-side gains, start states (up to 26 rad/s, above the
    /// 20 rad/s trip) and e-stops: the firmware never applies more than the limit.
    #[test]
    fn applied_torque_never_exceeds_the_limit(
        which in 0usize..CONTROLLERS.len(), share in 0.0f64..0.99, kd_part in 0.0f64..1.0,
        theta in -6.0f64..6.0, omega in -26.0f64..26.0, estop in proptest::option::of(5u64..300),
        limit in 0.5f64..3.0, quantize in any::<bool>(), delay in 0u32..3, emulator in any::<bool>(),
    ) {
        let mut set = vec![
            format!("pendulum.torque_limit_nm={limit}"), format!("sim.quantize={quantize}"),
            format!("sim.reply_delay_ticks={delay}"), "safety.stop_damping_s=0.5".to_string(),
            "safety.stop_damping_kd=0.05".to_string(),
        ];
        // Motor-side gains up to what the bound accepts at the speed limit (the rest is refused,
        // tested below): a share of the allowed PD spread, split between kp and kd.
        let env = profile(&set).unwrap().torque_envelope();
        let (dp, dv) = env.spread(20.0, 0);
        let allowed = (0.8 * limit - env.torque_lsb_nm) * share;
        set.push(format!("motor.kp={}", (1.0 - kd_part) * allowed / dp));
        set.push(format!("motor.kd={}", kd_part * allowed / dv));
        let p = profile(&set).unwrap();
        let x0 = State::new(theta, omega);
        let run = if emulator { on_emulator } else { on_sim };
        let (report, peak) = run(&p, x0, CONTROLLERS[which], estop, 400);
        prop_assert!(report.motor_disabled);
        prop_assert!(peak <= limit + 1e-9, "{}: peak {peak} > limit {limit} ({:?})", CONTROLLERS[which], report.fault);
    }
}

#[test]
fn motor_side_gains_that_cannot_be_bounded_are_refused_by_name() {
    for (set, field) in
        [(["motor.kp=500", "motor.kd=5"], "'motor.kp' = 500"), (["motor.kp=50", "motor.kd=0"], "'motor.kp' = 50")]
    {
        let err = profile(&set.map(String::from)).unwrap_err();
        assert!(err.contains(field) && err.contains("torque limit 2.5 N·m"), "{err}");
    }
    let o = Proc::new(env!("CARGO_BIN_EXE_pendulum"))
        .args(["run", "--fast", "--duration", "3", "--controller", "gravity-compensation", "--x0", "1,0"])
        .args(["--set", "motor.kp=500", "--set", "motor.kd=5"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "refused before anything is armed: {err}");
    assert!(err.contains("--set motor.kp=500") && err.contains("'motor.kp' = 500"), "{err}");
}

#[test]
fn accepted_gains_stay_under_the_limit_where_the_plant_clip_used_to_hide_them() {
    // Gravity compensation at 1 rad with a stiff (but boundable) kp pulling to 0: the PD term
    // alone would ask ≈ kp·1 rad; only the shaping keeps the firmware's torque at the limit.
    let p = profile(&["motor.kp=5".into(), "motor.kd=0.1".into()]).unwrap();
    for run in [on_sim, on_emulator] {
        let (report, peak) = run(&p, State::new(1.0, 0.0), "gravity-compensation", None, 600);
        assert!(report.motor_disabled);
        assert!(peak <= 2.5 + 1e-9 && peak > 2.0, "peak {peak}");
        assert!(report.last.torque_nm.abs() <= 2.5 + 1e-9, "measured torque is the applied one");
    }
}

#[test]
fn the_damped_stop_after_a_velocity_trip_obeys_the_limit() {
    // 25 rad/s start: the velocity trip fires on the first reply, the kd 0.5 stop would ask
    // −12.5 N·m (the motor's whole peak) before the bound.
    let p = profile(&[]).unwrap();
    for run in [on_sim, on_emulator] {
        let (report, peak) = run(&p, State::new(0.0, 25.0), "energy-shaping-lqr", None, 400);
        assert_eq!(report.fault, Some(Fault::VelocityLimit));
        assert!(report.motor_disabled);
        assert!(peak <= 2.5 + 1e-9, "peak {peak} during the stop");
        assert!(peak > 1.5, "the stop still brakes hard: {peak}");
    }
}

#[test]
fn a_limit_above_the_motors_peak_is_refused() {
    let err = profile(&["motor.model=ak80-6-v1".into(), "pendulum.torque_limit_nm=15".into()]).unwrap_err();
    assert!(err.contains("above the ak80-6-v1 peak of 12 N·m"), "{err}");
    assert!(profile(&["motor.model=ak80-6-v1".into(), "pendulum.torque_limit_nm=12".into()]).is_ok());
    for spec in MotorSpec::all() {
        assert!(spec.peak_torque_nm <= spec.t_max_nm, "{}", spec.name);
    }
}

#[test]
fn a_command_at_the_limit_is_decoded_at_or_below_it() {
    // Through the driver and the emulator (axis −1): +2.5 N·m used to arrive as 2.50549 N·m.
    let p = profile(&[]).unwrap();
    let spec = p.motor_spec().unwrap().clone();
    let (host, mut dev) = virtual_bus();
    let stop = Arc::new(AtomicBool::new(false));
    let s2 = stop.clone();
    let mut vm = VirtualMotor::new(spec.clone(), 1, p.pendulum, State::DOWN);
    let emulator = std::thread::spawn(move || {
        vm.serve(&mut dev, Clocking::Lockstep { dt_s: 0.005 }, &s2).unwrap();
        vm
    });
    use pendulum::actuator::Motor;
    let mut m = CanMotor::new(host, spec, 1, Duration::from_millis(500));
    m.enable().unwrap();
    m.exchange(&pendulum::actuator::MotorCommand::torque(2.5)).unwrap();
    m.exchange(&pendulum::actuator::MotorCommand::torque(-2.5)).unwrap();
    m.disable().unwrap();
    stop.store(true, Ordering::Relaxed);
    let vm = emulator.join().unwrap();
    let peak = vm.peak_abs_torque_nm();
    assert!(peak <= 2.5 && peak > 2.49, "decoded and applied: {peak}");
    let o = Proc::new(env!("CARGO_BIN_EXE_pendulum")).args(["motor", "encode", "0", "0", "0", "0", "2.5"]).output();
    let bytes = String::from_utf8(o.unwrap().stdout).unwrap();
    assert!(bytes.trim().ends_with("06 55"), "the driver's bytes round towards zero: {bytes}");
    let o = Proc::new(env!("CARGO_BIN_EXE_pendulum"))
        .args(["motor", "encode", "--reference", "0", "0", "0", "0", "2.5"])
        .output();
    assert!(String::from_utf8(o.unwrap().stdout).unwrap().trim().ends_with("06 54"), "the reference's bytes");
}

#[test]
fn an_rms_torque_above_the_rating_warns_then_trips() {
    // Holding 2.5 N·m (gravity compensation at 1.5 rad asks 2.8) against a lowered 1.5 N·m
    // rating over a 1 s window: a warning, then the thermal trip, recorded like any trip.
    let set = ["safety.rms_torque_limit_nm=1.5".to_string(), "safety.rms_window_s=1".to_string()];
    let p = profile(&set).unwrap();
    let (report, _) = on_sim(&p, State::new(1.5, 0.0), "gravity-compensation", None, 2000);
    assert_eq!(report.fault, Some(Fault::Thermal), "{:?}", report.events);
    assert!(report.motor_disabled);
    let warn = report.events.iter().position(|e| matches!(e.kind, EventKind::ThermalWarning(_)));
    let trip = report.events.iter().position(|e| e.kind == EventKind::Trip(Fault::Thermal));
    assert!(warn.is_some() && warn < trip, "{:?}", report.events);
    let err = profile(&["safety.rms_torque_limit_nm=7".to_string()]).unwrap_err();
    assert!(err.contains("rms_torque_limit_nm") && err.contains("≤ 6"), "the AK80-6 rating bounds it: {err}");
    let (quiet, _) = on_sim(&profile(&[]).unwrap(), State::new(1.5, 0.0), "gravity-compensation", None, 2000);
    assert_eq!(quiet.fault, None, "2.5 N·m held is far below the 6 N·m rating");
}

/// One firmware law for both simulators: the runtime's simulated motor and the CAN emulator
/// give the same trajectory for the same (decoded) command stream.
#[test]
fn the_simulated_motor_and_the_emulator_follow_one_law() {
    use pendulum::actuator::{Motor, MotorCommand};
    use pendulum::hardware::transport::Frame;
    use pendulum::hardware::{ENTER_MOTOR_MODE, decode_command, encode_command_bounded};
    let p = profile(&[]).unwrap();
    let spec = p.motor_spec().unwrap().clone();
    let x0 = State::new(0.4, -1.0);
    let mut sim = SimMotor::from_profile(&p).unwrap().with_state(x0);
    let mut emu = VirtualMotor::new(spec.clone(), 1, p.pendulum, x0);
    let mut out = Vec::new();
    emu.handle(&Frame::new(1, &ENTER_MOTOR_MODE), &mut out);
    sim.enable().unwrap();
    for k in 0..600 {
        let t = k as f64 * 0.005;
        let cmd =
            MotorCommand { pos_rad: (2.0 * t).sin(), vel_rad_s: 0.0, kp: 3.0, kd: 0.05, torque_nm: (5.0 * t).cos() };
        let bytes = encode_command_bounded(&cmd, &spec);
        out.clear();
        emu.handle(&Frame::new(1, &bytes), &mut out);
        emu.advance(p.loop_.period_s());
        sim.exchange(&decode_command(&bytes, &spec)).unwrap();
        let (a, b) = (sim.state(), emu.state());
        assert!(
            (a.theta_rad - b.theta_rad).abs() < 1e-12 && (a.omega_rad_s - b.omega_rad_s).abs() < 1e-12,
            "tick {k}: sim {a:?} vs emulator {b:?}"
        );
    }
    assert!((sim.state().theta_rad - x0.theta_rad).abs() > 0.1, "the command stream moved the pendulum");
}
