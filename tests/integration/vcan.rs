//! The real SocketCAN path, inside the small QEMU VM of `hardware/vcan-vm/` (this machine's
//! kernel has no CAN). The outer test boots the VM and runs this same test binary inside it
//! with `--ignored`; the inner tests talk to `pendulum virtual-motor` over `vcan0`.
//! Without the VM tooling the outer test fails, unless opted out (`crate::tools`).

use pendulum::actuator::{Motor, MotorCommand, MotorSpec};
use pendulum::hardware::driver::CanMotor;
use pendulum::hardware::socketcan_bus::SocketCanBus;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn vm_script() -> std::path::PathBuf {
    crate::repo("hardware/vcan-vm/run-in-vcan-vm.sh")
}

#[test]
fn socketcan_path_inside_the_vcan_vm() {
    if !crate::tools::require(crate::tools::Tool::VcanVm, "vcan::socketcan_path_inside_the_vcan_vm") {
        return;
    }
    let me = std::env::current_exe().unwrap();
    let out = Command::new(vm_script())
        .arg(&me)
        .args(["--ignored", "--test-threads", "1", "--nocapture", "vcan::inside_vm"])
        .env("PENDULUM_BIN", env!("CARGO_BIN_EXE_pendulum"))
        .env("VCAN_VM_TIMEOUT", "600")
        .output()
        .unwrap();
    let text = format!("{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    println!("{text}");
    assert!(out.status.success(), "tests inside the VM failed:\n{text}");
    assert!(text.contains("6 passed"), "all inner tests ran:\n{text}");
}

fn bin() -> String {
    std::env::var("PENDULUM_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_pendulum").into())
}

/// The emulator as a child process, once it says it is serving; its stderr is collected.
struct Emulator {
    child: Child,
    log: std::sync::mpsc::Receiver<String>,
}

fn virtual_motor(extra: &[&str]) -> Emulator {
    use std::io::BufRead;
    let mut child = Command::new(bin())
        .args(["virtual-motor", "--iface", "vcan0", "--duration", "120"])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, log) = std::sync::mpsc::channel();
    let stderr = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let first = log.recv_timeout(Duration::from_secs(60)).expect("the emulator starts");
    assert!(first.contains("serving"), "{first}");
    Emulator { child, log }
}

/// Stop the emulator (SIGTERM) and return what it printed: its final stored command.
fn stop_emulator(mut vm: Emulator) -> String {
    let _ = Command::new("kill").args(["-TERM", &vm.child.id().to_string()]).status();
    let _ = vm.child.wait();
    vm.log.iter().collect::<Vec<_>>().join("\n")
}

fn spec() -> MotorSpec {
    MotorSpec::by_name("ak80-6-v1p1").unwrap().clone()
}

#[test]
#[ignore = "runs inside the vcan VM (see socketcan_path_inside_the_vcan_vm)"]
fn inside_vm_driver_exchanges_with_the_virtual_motor() {
    let vm = virtual_motor(&[]);
    let bus = SocketCanBus::open("vcan0", &[0, 1]).unwrap();
    let mut m = CanMotor::new(bus, spec(), 1, Duration::from_millis(500));
    m.enable().unwrap();
    let n = 500;
    let mut rtt = Vec::with_capacity(n);
    let t0 = Instant::now();
    for _ in 0..n {
        let s = m.exchange(&MotorCommand { kd: 0.1, ..MotorCommand::ZERO }).unwrap();
        rtt.push(s.round_trip_s);
    }
    let rate = n as f64 / t0.elapsed().as_secs_f64();
    rtt.sort_by(f64::total_cmp);
    println!(
        "vcan exchange (inside the emulated VM): {rate:.0} Hz, round trip p50 {:.0} µs, p99 {:.0} µs",
        rtt[n / 2] * 1e6,
        rtt[n * 99 / 100] * 1e6
    );
    m.disable().unwrap();
    assert_eq!(m.stats().missed, 0);
    let log = stop_emulator(vm);
    assert!(log.contains("motor mode off"), "{log}");
}

#[test]
#[ignore = "runs inside the vcan VM (see socketcan_path_inside_the_vcan_vm)"]
fn inside_vm_faults_surface_over_socketcan() {
    let vm = virtual_motor(&["--drop-every", "4", "--error-after", "60:3"]);
    let bus = SocketCanBus::open("vcan0", &[0, 1]).unwrap();
    let mut m = CanMotor::new(bus, spec(), 1, Duration::from_millis(100));
    while m.enable().is_err() {}
    let mut missed = 0;
    let mut fault = None;
    for _ in 0..100 {
        match m.exchange(&MotorCommand::ZERO) {
            Ok(_) => {}
            Err(pendulum::actuator::HwError::NoReply) => missed += 1,
            Err(e) => {
                fault = Some(e);
                break;
            }
        }
    }
    assert!(missed > 0, "dropped replies are reported");
    assert_eq!(fault, Some(pendulum::actuator::HwError::MotorFault(3)), "OVER_VOLTAGE arrives");
    let _ = m.disable();
    stop_emulator(vm);
}

/// The sim profile on the CAN backend; timing budgets widened because the VM's CPU is
/// emulated (this checks the SocketCAN path, not real-time performance).
const CAN_PROFILE: [&str; 16] = [
    "--hardware",
    // Hardware sessions record by default (into ./recordings); these VM runs need no files.
    "--no-record",
    "--set",
    "motor.backend=can",
    "--set",
    "motor.interface=vcan0",
    "--set",
    "safety.reply_timeout_ms=100",
    "--set",
    "safety.max_missed_replies=50",
    "--set",
    "safety.max_overruns=100000",
    "--set",
    "loop.rate_hz=100",
    // A 100 ms reply timeout lets the state move far within one held command: the torque bound
    // refuses the default stop kd 0.5 there (±4.9 N·m of PD spread against a 2.5 N·m limit).
    "--set",
    "safety.stop_damping_kd=0.1",
];

#[test]
#[ignore = "runs inside the vcan VM (see socketcan_path_inside_the_vcan_vm)"]
fn inside_vm_whole_session_swings_up_over_socketcan() {
    let vm = virtual_motor(&[]);
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("s.json");
    let out = Command::new(bin())
        .args(["run", "--controller", "energy-shaping-lqr", "--duration", "6", "--json", json.to_str().unwrap()])
        .args(CAN_PROFILE)
        .output()
        .unwrap();
    let log = stop_emulator(vm);
    println!("{}{}\n{log}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    println!("session over vcan: fault {}, final {}, loop {}", s["fault"], s["final_state"], s["loop"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(s["fault"].is_null());
    assert_eq!(s["motor_disabled"], true);
    assert!(
        log.contains("motor mode off") && log.contains("τ 0.00"),
        "the emulator ends disabled with a zero command: {log}"
    );
}

#[test]
#[ignore = "runs inside the vcan VM (see socketcan_path_inside_the_vcan_vm)"]
fn inside_vm_sigterm_disables_the_motor_over_socketcan() {
    let vm = virtual_motor(&[]);
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("s.json");
    let child = Command::new(bin())
        .args(["run", "--controller", "energy-shaping", "--duration", "30", "--json", json.to_str().unwrap()])
        .args(CAN_PROFILE)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
    let out = child.wait_with_output().unwrap();
    let log = stop_emulator(vm);
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(s["fault"], "signal");
    assert_eq!(s["motor_disabled"], true);
    assert!(log.contains("motor mode off") && log.contains("τ 0.00"), "{log}");
}

/// What a whole-process loss leaves on the bench: `kill -9` of a running session. Without a
/// firmware command timeout the motor stays in motor mode holding the last command (gravity
/// compensation's feed-forward at 1 rad); with the emulator's `--watchdog-ms` the firmware
/// zeroes kp, kd and τ by itself. `docs/safety.md` says which the AK80-6 has.
#[test]
#[ignore = "runs inside the vcan VM (see socketcan_path_inside_the_vcan_vm)"]
fn inside_vm_sigkill_leaves_the_last_command_unless_the_firmware_times_out() {
    let held = |watchdog_ms: &str| {
        let vm = virtual_motor(&["--watchdog-ms", watchdog_ms, "--set", "sim.theta0_rad=1.0"]);
        let mut child = Command::new(bin())
            // held at 1 rad, off the zero: the pre-flight fails and is overridden (recorded)
            .args(["run", "--controller", "gravity-compensation", "--duration", "30", "--override-preflight"])
            .args(CAN_PROFILE)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(2500));
        child.kill().unwrap(); // SIGKILL: no shutdown path runs
        let _ = child.wait();
        std::thread::sleep(Duration::from_millis(500));
        stop_emulator(vm)
    };
    let without = held("0");
    println!("kill -9, no firmware timeout: {without}");
    assert!(without.contains("motor mode ON"), "the motor is left enabled: {without}");
    assert!(!without.contains("τ 0.0000") && !without.contains("τ -0.0000"), "holding a torque: {without}");
    let with = held("100");
    println!("kill -9, 100 ms firmware timeout: {with}");
    assert!(with.contains("kp 0.000 kd 0.000 τ 0.0000"), "the firmware's own timeout zeroed it: {with}");
}

/// The gamepad end to end with a real kernel input device: a virtual pad made through uinput
/// (the VM loads `uinput` and `evdev`) moved by the test while a `run` session on the
/// emulated motor follows the stick over SocketCAN; unplugging the pad (destroying the uinput
/// device) ends the session at once with zero torque, the motor disabled and the device named.
#[test]
#[ignore = "runs inside the vcan VM (see socketcan_path_inside_the_vcan_vm)"]
fn inside_vm_gamepad_drives_the_motor_and_its_unplugging_stops_it() {
    use evdev::uinput::VirtualDevice;
    use evdev::{AbsInfo, AbsoluteAxisCode, AbsoluteAxisEvent, AttributeSet, KeyCode, UinputAbsSetup};
    let mut keys = AttributeSet::<KeyCode>::new();
    for k in [KeyCode::BTN_TL, KeyCode::BTN_TR, KeyCode::BTN_SOUTH] {
        keys.insert(k);
    }
    let axis = UinputAbsSetup::new(AbsoluteAxisCode::ABS_X, AbsInfo::new(0, -32768, 32767, 16, 128, 0));
    let mut pad = VirtualDevice::builder()
        .unwrap()
        .name("Pendulum Test Pad")
        .with_keys(&keys)
        .unwrap()
        .with_absolute_axis(&axis)
        .unwrap()
        .build()
        .unwrap();
    let node = pad.enumerate_dev_nodes_blocking().unwrap().find_map(Result::ok).unwrap();
    let dir = tempfile::tempdir().unwrap();
    // auto-selection: a touch device with ABS_X is not taken for a gamepad; a second pad is
    // ambiguous and refused before arming
    let mut touch_keys = AttributeSet::<KeyCode>::new();
    touch_keys.insert(KeyCode::BTN_TOUCH);
    let mut touch = VirtualDevice::builder()
        .unwrap()
        .name("Pendulum Test Touchpad")
        .with_keys(&touch_keys)
        .unwrap()
        .with_absolute_axis(&UinputAbsSetup::new(AbsoluteAxisCode::ABS_X, AbsInfo::new(500, 0, 1000, 0, 0, 0)))
        .unwrap()
        .build()
        .unwrap();
    let auto = dir.path().join("auto.toml");
    std::fs::write(&auto, "kind = \"gamepad\"\n").unwrap();
    touch.enumerate_dev_nodes_blocking().unwrap().find_map(Result::ok).unwrap(); // its node is there
    let o = Command::new(bin())
        .args(["run", "--controller", auto.to_str().unwrap(), "--duration", "0.3", "--fast"])
        .output()
        .unwrap();
    assert!(o.status.success(), "auto picks the pad, not the touchpad: {}", String::from_utf8_lossy(&o.stderr));
    let mut second = VirtualDevice::builder()
        .unwrap()
        .name("Pendulum Second Pad")
        .with_keys(&keys)
        .unwrap()
        .with_absolute_axis(&axis)
        .unwrap()
        .build()
        .unwrap();
    second.enumerate_dev_nodes_blocking().unwrap().find_map(Result::ok).unwrap();
    std::thread::sleep(Duration::from_millis(200)); // and readable (udev-less: devtmpfs)
    let o = Command::new(bin())
        .args(["run", "--controller", auto.to_str().unwrap(), "--duration", "0.3", "--fast"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("more than one gamepad") && err.contains("Pendulum Second Pad"), "{err}");
    drop((touch, second));
    let preset = dir.path().join("pad.toml");
    std::fs::write(&preset, format!("kind = \"gamepad\"\ndevice = \"{}\"\ntorque_limit_nm = 0.8\n", node.display()))
        .unwrap();
    let (json, csv) = (dir.path().join("s.json"), dir.path().join("s.csv"));
    let vm = virtual_motor(&[]);
    let child = Command::new(bin())
        .args(["run", "--controller", preset.to_str().unwrap(), "--duration", "30"])
        .args(["--json", json.to_str().unwrap(), "--csv", csv.to_str().unwrap()])
        .args(CAN_PROFILE)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stick =
        |pad: &mut VirtualDevice, v: i32| pad.emit(&[*AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, v)]).unwrap();
    std::thread::sleep(Duration::from_millis(2500)); // pre-flight, arm, start
    stick(&mut pad, 32767); // full right: +0.8 N·m
    std::thread::sleep(Duration::from_millis(700));
    stick(&mut pad, -16384); // half left (outside the dead zone)
    std::thread::sleep(Duration::from_millis(700));
    drop(pad); // unplugged
    let out = child.wait_with_output().unwrap();
    let log = stop_emulator(vm);
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert_eq!(s["fault"], "controller_error", "{s}");
    let failure = s["controller_failure"].as_str().unwrap_or_default().to_string();
    assert!(failure.contains("Pendulum Test Pad"), "the device is named: {failure}");
    assert_eq!(s["motor_disabled"], true, "{s}");
    assert_eq!(s["last_command_torque_nm"], 0.0, "{s}");
    assert!(log.contains("motor mode off") && log.contains("τ 0.00"), "{log}");
    // the commanded torque followed the stick: +0.8, then −0.8·(0.5 − 0.05)/0.95 ≈ −0.379
    let rows: Vec<(String, f64)> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[10].to_string(), c[6].parse().unwrap())
        })
        .collect();
    let running: Vec<f64> = rows.iter().filter(|(st, _)| st == "running").map(|(_, t)| *t).collect();
    let near = |x: f64| running.iter().filter(|t| (*t - x).abs() < 0.01).count();
    assert!(near(0.8) > 50, "full stick: +0.8 N·m for ~0.7 s ({} samples)", near(0.8));
    let half = -0.8 * (16384.0 / 32767.5 - 0.05) / 0.95;
    assert!(near(half) > 50, "half stick: {half:.3} N·m ({} samples)", near(half));
    assert!(running.iter().all(|t| t.abs() <= 0.8 + 1e-9), "never beyond the preset's 0.8 N·m");
}
