//! The real SocketCAN path, inside the small QEMU VM of `hardware/vcan-vm/` (this machine's
//! kernel has no CAN). The outer test boots the VM and runs this same test binary inside it
//! with `--ignored`; the inner tests talk to `pendulum virtual-motor` over `vcan0`.
//! Without the VM tooling the outer test skips loudly, and fails when `CI=true`.

use pendulum::hardware::MotorSpec;
use pendulum::hardware::driver::CanMotor;
use pendulum::hardware::protocol::MotorCommand;
use pendulum::hardware::socketcan_bus::SocketCanBus;
use pendulum::runtime::motor::Motor;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn vm_script() -> std::path::PathBuf {
    crate::repo("hardware/vcan-vm/run-in-vcan-vm.sh")
}

fn vm_available() -> Result<(), String> {
    let have = |cmd: &str| {
        Command::new("sh").arg("-c").arg(format!("command -v {cmd}")).output().is_ok_and(|o| o.status.success())
    };
    if !have("qemu-system-x86_64") {
        return Err("qemu-system-x86_64 is missing (run hardware/vcan-vm/setup.sh)".into());
    }
    if !std::fs::read_dir("/boot")
        .is_ok_and(|d| d.flatten().any(|e| e.file_name().to_string_lossy().starts_with("vmlinuz")))
    {
        return Err("no kernel in /boot (run hardware/vcan-vm/setup.sh)".into());
    }
    Ok(())
}

#[test]
fn socketcan_path_inside_the_vcan_vm() {
    if let Err(why) = vm_available() {
        assert!(std::env::var("CI").as_deref() != Ok("true"), "CI=true but the vcan VM is unavailable: {why}");
        eprintln!("SKIPPED socketcan_path_inside_the_vcan_vm: {why}");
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
    assert!(text.contains("4 passed"), "all inner tests ran:\n{text}");
}

fn bin() -> String {
    std::env::var("PENDULUM_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_pendulum").into())
}

/// A running `pendulum virtual-motor`; killed when dropped (a failing test leaves none behind).
struct Emulator {
    child: Option<Child>,
    log: std::sync::Arc<std::sync::Mutex<String>>,
    reader: Option<std::thread::JoinHandle<()>>,
}

impl Emulator {
    /// Send SIGTERM, wait, and return its stderr.
    fn stop(mut self) -> String {
        if let Some(mut c) = self.child.take() {
            let _ = Command::new("kill").args(["-TERM", &c.id().to_string()]).status();
            let _ = c.wait();
        }
        if let Some(r) = self.reader.take() {
            let _ = r.join();
        }
        self.log.lock().unwrap().clone()
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Start the emulator and wait until it serves (the large debug binary can take about a
/// second to start inside the TCG VM, so a fixed settling time is not enough).
fn virtual_motor(extra: &[&str]) -> Emulator {
    use std::io::BufRead;
    let mut child = Command::new(bin())
        .args(["virtual-motor", "--iface", "vcan0", "--duration", "60"])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let log = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let sink = std::sync::Arc::clone(&log);
    let reader = std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr).lines().map_while(Result::ok) {
            eprintln!("{line}");
            if line.contains("serving") {
                let _ = ready_tx.send(());
            }
            let mut l = sink.lock().unwrap();
            l.push_str(&line);
            l.push('\n');
        }
    });
    ready_rx.recv_timeout(Duration::from_secs(20)).expect("the virtual motor did not start serving");
    Emulator { child: Some(child), log, reader: Some(reader) }
}

fn spec() -> MotorSpec {
    MotorSpec::by_name("ak80-6-v1p1").unwrap().clone()
}

#[test]
#[ignore = "runs inside the vcan VM (see socketcan_path_inside_the_vcan_vm)"]
fn inside_vm_driver_exchanges_with_the_virtual_motor() {
    let vm = virtual_motor(&[]);
    let bus = SocketCanBus::open("vcan0", &[0, 1]).unwrap();
    let mut m = CanMotor::new(bus, spec(), 1, Duration::from_millis(50));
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
    drop(vm);
}

#[test]
#[ignore = "runs inside the vcan VM (see socketcan_path_inside_the_vcan_vm)"]
fn inside_vm_faults_surface_over_socketcan() {
    let vm = virtual_motor(&["--drop-every", "4", "--error-after", "60:3"]);
    let bus = SocketCanBus::open("vcan0", &[0, 1]).unwrap();
    let mut m = CanMotor::new(bus, spec(), 1, Duration::from_millis(20));
    while m.enable().is_err() {}
    let mut missed = 0;
    let mut fault = None;
    for _ in 0..100 {
        match m.exchange(&MotorCommand::ZERO) {
            Ok(_) => {}
            Err(pendulum::runtime::motor::HwError::NoReply) => missed += 1,
            Err(e) => {
                fault = Some(e);
                break;
            }
        }
    }
    assert!(missed > 0, "dropped replies are reported");
    assert_eq!(fault, Some(pendulum::runtime::motor::HwError::MotorFault(3)), "OVER_VOLTAGE arrives");
    let _ = m.disable();
    drop(vm);
}

const CAN_PROFILE: [&str; 4] = ["--set", "motor.backend=can", "--set", "motor.interface=vcan0"];

/// Stop the emulator (SIGTERM) and return what it printed: its final stored command.
fn stop_emulator(vm: Emulator) -> String {
    vm.stop()
}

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
