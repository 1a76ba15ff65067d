//! Bench bring-up on the virtual backend (the AK80-6 emulator behind the real driver and
//! codec): every motor tool, every pre-flight check, every injected fault giving a clear,
//! named failure with the motor left disabled (the emulator's own account), and bad inputs.

use serde_json::Value;
use std::process::{Command, Output};

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// `args` on the virtual backend with `--json -` and these overrides; (exit code, JSON, all text).
fn tool(args: &[&str], set: &[&str]) -> (i32, Value, String) {
    let mut v: Vec<&str> = args.to_vec();
    v.extend(["--set", "motor.backend=virtual", "--json", "-"]);
    for s in set {
        v.extend(["--set", s]);
    }
    let o = pendulum(&v);
    let json = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&o)));
    (o.status.code().unwrap_or(-1), json, text(&o))
}

/// The emulator says it was left out of motor mode with a zero command.
fn left_disabled(j: &Value, what: &str) {
    let e = &j["closed"]["emulator"];
    assert_eq!(e["motor_mode"], false, "{what}: the emulator is still in motor mode: {j}");
    assert_eq!(e["command_zero"], true, "{what}: a non-zero stored command: {j}");
}

#[test]
fn every_tool_works_on_the_virtual_backend_and_leaves_the_motor_disabled() {
    let (code, j, t) = tool(&["motor", "status"], &[]);
    assert_eq!(code, 0, "{t}");
    assert!(t.contains("ak80-6-v1p1 id 1 (virtual)") && t.contains("round trip"), "{t}");
    assert!(j["state"]["pos_rad"].as_f64().unwrap().abs() < 1e-3 && j["motor_disabled"] == true, "{j}");
    left_disabled(&j, "status");
    assert_eq!(j["closed"]["emulator"]["frames"].as_u64(), Some(3), "a read and the disable's two frames: {j}");

    let (code, j, t) = tool(&["motor", "enable", "--hold", "0.2"], &[]);
    assert_eq!(code, 0, "{t}");
    let n = j["hold"]["exchanges"].as_u64().unwrap();
    assert!((30..=45).contains(&n), "0.2 s at the profile's 200 Hz: {n}");
    assert!(t.contains("motor out of motor mode"), "every tool says how it left the motor: {t}");
    left_disabled(&j, "enable");

    let (code, j, t) = tool(&["motor", "disable"], &[]);
    assert_eq!(code, 0, "{t}");
    left_disabled(&j, "disable");

    // hanging still one turn around: at rest, but not at the zero
    let (code, j, t) = tool(&["motor", "zero"], &["sim.theta0_rad=6.283185307179586"]);
    assert_eq!(code, 0, "{t}");
    assert!(j["state"]["pos_rad"].as_f64().unwrap().abs() < 0.5_f64.to_radians(), "verified zero: {j}");
    left_disabled(&j, "zero");

    let (code, j, t) = tool(&["motor", "profile", "--exchanges", "500"], &[]);
    assert_eq!(code, 0, "{t}");
    let p = &j["profile"];
    assert_eq!(p["exchanges"], 500);
    assert!(p["rate_hz"].as_f64().unwrap() > 0.0 && p["round_trip_p99_s"].as_f64().unwrap() > 0.0, "{p}");
    assert!(p["round_trip_p50_s"].as_f64().unwrap() <= p["round_trip_p99_s"].as_f64().unwrap(), "{p}");
    left_disabled(&j, "profile");
}

#[test]
fn zero_is_refused_while_the_pendulum_moves() {
    let (code, j, t) = tool(&["motor", "zero"], &["sim.omega0_rad_s=1.0"]);
    assert_eq!(code, 1, "{t}");
    assert!(t.contains("refusing to zero while the pendulum moves") && t.contains("≤ 0.05 rad/s"), "{t}");
    left_disabled(&j, "zero refused");
    // released at 0.5 rad: θ̇ = 0 at the first read (a turning point), but it swings
    let (code, _, t) = tool(&["motor", "zero"], &["sim.theta0_rad=0.5"]);
    assert_eq!(code, 1, "one reading at a turning point is not rest: {t}");
    assert!(t.contains("over 5 reads"), "{t}");
}

#[test]
fn status_names_an_error_code_as_an_answer_not_silence() {
    let (code, j, t) =
        tool(&["motor", "status"], &["motor.model=ak80-6-v2", "virtual.error_code=1", "virtual.error_code_after=1"]);
    assert_eq!(code, 1, "{t}");
    assert!(t.contains("answered with error code 1"), "{t}");
    assert_eq!(j["ok"], false);
}

#[test]
fn a_bus_that_cannot_be_opened_still_gets_a_preflight_table() {
    let o = pendulum(&[
        "preflight",
        "--set",
        "motor.backend=can",
        "--set",
        "motor.interface=nosuchcan9",
        "--hardware",
        "--json",
        "-",
    ]);
    let j: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&o)));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert_eq!(j["pass"], false);
    let c = &j["checks"];
    assert_eq!(c[0]["name"], "interface");
    assert_eq!(c[0]["pass"], false);
    assert!(c[0]["value"].as_str().unwrap().contains("nosuchcan9"), "{c}");
    assert_eq!(c[1]["name"], "motor answers");
    assert!(text(&o).contains("FAIL interface"), "{}", text(&o));
}

#[test]
fn every_preflight_check_passes_on_a_healthy_virtual_bench() {
    let (code, j, t) = tool(&["preflight", "--controller", "tvlqr", "--no-record"], &[]);
    assert_eq!(code, 0, "{t}");
    let names: Vec<&str> = j["checks"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    for want in [
        "interface",
        "motor answers",
        "variant plausible",
        "at rest near zero",
        "position limit",
        "profile within variant",
        "controller",
        "link round trip",
        "real-time scheduling",
        "recording space",
        "motor command timeout",
    ] {
        assert!(names.contains(&want), "{want} missing: {names:?}");
    }
    for c in j["checks"].as_array().unwrap() {
        assert!(c["value"].as_str().is_some_and(|v| !v.is_empty()) && c["bound"].is_string(), "{c}");
    }
    assert_eq!(j["pass"], true);
    assert_eq!(j["motor_disabled"], true);
}

/// The named check fails (and only checks the fault can explain), with the value saying why.
fn preflight_fails(set: &[&str], check: &str, says: &str) {
    let (code, j, t) = tool(&["preflight", "--no-record"], set);
    assert_eq!(code, 1, "{set:?}: {t}");
    assert_eq!(j["pass"], false, "{set:?}");
    let c = j["checks"].as_array().unwrap().iter().find(|c| c["name"] == check).unwrap();
    assert_eq!(c["pass"], false, "{set:?}: {check} should fail: {j}");
    assert!(c["value"].as_str().unwrap().contains(says), "{set:?}: {c}");
    assert!(t.contains(&format!("FAIL {check}")), "{set:?}: the table names it: {t}");
}

#[test]
fn each_injected_fault_fails_a_named_preflight_check() {
    preflight_fails(&["virtual.silence_after=1"], "motor answers", "no reply from the motor");
    preflight_fails(&["virtual.error_code=2", "virtual.error_code_after=1"], "motor answers", "error code 2");
    for fault in ["virtual.drop_every=3", "virtual.corrupt_every=3", "virtual.wrong_id_every=3", "virtual.late_every=3"]
    {
        preflight_fails(&[fault], "variant plausible", "reads failed: no reply from the motor");
    }
    preflight_fails(&["sim.theta0_rad=1.0"], "at rest near zero", "θ +0.9");
    preflight_fails(&["sim.theta0_rad=0.05", "sim.omega0_rad_s=0.5"], "variant plausible", "max |θ̇|");
    preflight_fails(&["safety.max_position_rad=0.5", "sim.theta0_rad=0.6"], "position limit", "|θ| 0.5");
}

#[test]
fn a_failed_preflight_refuses_the_session_and_nothing_is_armed() {
    for set in [&["virtual.drop_every=2"][..], &["sim.theta0_rad=1.0"][..], &["virtual.silence_after=5"][..]] {
        let mut args = vec!["run", "--controller", "gravity-compensation", "--duration", "0.5", "--no-record"];
        args.extend(["--set", "motor.backend=virtual"]);
        for s in set {
            args.extend(["--set", s]);
        }
        let o = pendulum(&args);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(1), "{set:?}: {t}");
        assert!(
            t.contains("pre-flight failed, nothing was armed") && t.contains("--override-preflight"),
            "{set:?}: {t}"
        );
    }
}

#[test]
fn an_overridden_preflight_is_recorded_and_the_session_still_ends_disabled() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("s.rrd");
    let o = pendulum(&[
        "run",
        "--controller",
        "gravity-compensation",
        "--duration",
        "0.5",
        "--fast",
        "--set",
        "motor.backend=virtual",
        "--set",
        "sim.theta0_rad=1.0",
        "--override-preflight",
        "--record",
        rrd.to_str().unwrap(),
        "--json",
        "-",
    ]);
    let j: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&o)));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(j["backend"], "virtual");
    assert_eq!(j["preflight"]["pass"], false);
    assert_eq!(j["preflight"]["overridden"], true);
    assert!(j["software"].as_str().is_some_and(|s| s.contains('(')), "version and commit: {}", j["software"]);
    assert_eq!(j["emulator"]["motor_mode"], false, "{j}");
    assert_eq!(j["emulator"]["command_zero"], true, "{j}");
    assert_eq!(j["motor_disabled"], true);
    // the .rrd's own metadata, read back with the Rerun SDK, is in `record.rs`
    assert!(rrd.metadata().unwrap().len() > 0);
}

#[test]
fn link_faults_during_a_virtual_session_trip_and_disable() {
    // silence after the pre-flight's reads: the session trips on missed replies
    let o = pendulum(&[
        "run",
        "--no-record",
        "--controller",
        "energy-shaping-lqr",
        "--duration",
        "3",
        "--fast",
        "--set",
        "motor.backend=virtual",
        "--set",
        "virtual.silence_after=200",
        "--json",
        "-",
    ]);
    let j: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&o)));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert_eq!(j["fault"], "missed_replies", "{j}");
    assert_eq!(j["motor_disabled"], true);
    assert_eq!(j["emulator"]["motor_mode"], false, "the stop's exit frame reached the emulator: {j}");
    // an error code reported mid-session trips as a motor fault
    let o = pendulum(&[
        "run",
        "--no-record",
        "--controller",
        "energy-shaping-lqr",
        "--duration",
        "3",
        "--fast",
        "--set",
        "motor.backend=virtual",
        "--set",
        "motor.model=ak80-6-v2",
        "--set",
        "virtual.error_code=2",
        "--set",
        "virtual.error_code_after=100",
        "--json",
        "-",
    ]);
    let j: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&o)));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(j["fault_detail"].as_str().unwrap().contains("2"), "{j}");
    assert_eq!(j["emulator"]["motor_mode"], false, "{j}");
}

#[test]
fn bad_backend_and_fault_inputs_name_the_field_and_range() {
    let cases: [(&[&str], &str); 5] = [
        (&["motor.backend=usb"], "(accepted: \"sim\", \"can\", \"virtual\")"),
        (&["virtual.drop_every=-1"], "'virtual.drop_every' = -1"),
        (&["virtual.error_code=300", "virtual.error_code_after=1"], "'virtual.error_code' = 300"),
        (&["virtual.error_code=3"], "needs 'virtual.error_code_after'"),
        (&["virtual.watchdog_ms=99999"], "'virtual.watchdog_ms' = 99999"),
    ];
    for (set, says) in cases {
        let mut args = vec!["motor", "status"];
        for s in set {
            args.extend(["--set", s]);
        }
        let o = pendulum(&args);
        assert_eq!(o.status.code(), Some(2), "{set:?}: {}", text(&o));
        assert!(text(&o).contains(says), "{set:?}: {}", text(&o));
    }
    // --hardware on a virtual profile is refused, naming the backend
    let o = pendulum(&["motor", "status", "--hardware", "--set", "motor.backend=virtual"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("has \"virtual\""), "{}", text(&o));
    // a can profile needs --hardware for every tool
    for t in ["status", "enable", "disable", "zero", "profile"] {
        let o = pendulum(&["motor", t, "--set", "motor.backend=can"]);
        assert_eq!(o.status.code(), Some(2), "{t}");
        assert!(text(&o).contains("add --hardware"), "{t}: {}", text(&o));
    }
    let o = pendulum(&["preflight", "--set", "motor.backend=can"]);
    assert!(o.status.code() == Some(2) && text(&o).contains("add --hardware"), "{}", text(&o));
}

#[test]
fn a_virtual_session_is_recorded_by_default_unless_opted_out() {
    let dir = tempfile::tempdir().unwrap();
    let set = format!("recording.directory={:?}", dir.path().join("rec").display().to_string());
    // --override-preflight: this test is about the recording, and on a loaded 2-core machine the
    // virtual link's round-trip check (p99 < 5 ms) can fail and refuse the run
    let args = [
        "run",
        "--controller",
        "lqr",
        "--duration",
        "0.2",
        "--fast",
        "--set",
        "motor.backend=virtual",
        "--set",
        &set,
        "--override-preflight",
    ];
    let o = pendulum(&args);
    assert!(o.status.success(), "{}", text(&o));
    let names = |d: &std::path::Path| -> Vec<String> {
        std::fs::read_dir(d)
            .map(|r| r.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect())
            .unwrap_or_default()
    };
    let first = names(&dir.path().join("rec"));
    assert!(
        first.iter().any(|n| n.ends_with("-lqr.rrd")) && first.iter().any(|n| n.ends_with("-lqr.csv")),
        "{first:?}"
    );
    // the same second again: a new name, nothing overwritten
    let again = pendulum(&args);
    assert!(again.status.success(), "{}", text(&again));
    assert_eq!(names(&dir.path().join("rec")).len(), 4, "{:?}", names(&dir.path().join("rec")));
    let dir2 = tempfile::tempdir().unwrap();
    let set2 = format!("recording.directory={:?}", dir2.path().join("rec").display().to_string());
    let o = pendulum(&[
        "run",
        "--controller",
        "lqr",
        "--duration",
        "0.2",
        "--fast",
        "--set",
        "motor.backend=virtual",
        "--set",
        &set2,
        "--no-record",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(names(&dir2.path().join("rec")).is_empty(), "--no-record opts out");
}

#[test]
fn motor_unwind_rezeros_at_a_whole_turn_rest_and_refuses_otherwise() {
    // hanging still one turn out
    let (code, j, t) = tool(&["motor", "unwind"], &["sim.theta0_rad=6.283185307179586"]);
    assert_eq!(code, 0, "{t}");
    assert_eq!(j["turns"], 1, "{j}");
    assert!(j["state"]["pos_rad"].as_f64().unwrap().abs() < 0.5_f64.to_radians(), "{j}");
    left_disabled(&j, "unwind");
    let (code, _, t) = tool(&["motor", "unwind"], &[]);
    assert_eq!(code, 1);
    assert!(t.contains("nothing to unwind"), "{t}");
    let (code, _, t) = tool(&["motor", "unwind"], &["sim.theta0_rad=6.5"]);
    assert_eq!(code, 1, "{t}");
    assert!(t.contains("from 1 whole turn(s)") && t.contains("`pendulum motor zero`"), "{t}");
}

#[test]
fn a_signal_during_the_preflight_stops_the_run_before_arming() {
    // Every second reply dropped makes the pre-flight slow (each lost read waits out the reply
    // timeout); SIGTERM arrives while it runs. The run must not arm: it ends with exit 1, a
    // summary saying so, and the emulator's own account of a motor out of motor mode with a
    // zero command.
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("s.json");
    let child = Command::new(env!("CARGO_BIN_EXE_pendulum"))
        .args(["run", "--controller", "energy-shaping", "--duration", "5", "--no-record", "--override-preflight"])
        .args(["--set", "motor.backend=virtual", "--set", "virtual.drop_every=2", "--json", json.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(400));
    let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let s: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    if s["armed"] == false {
        assert!(err.contains("stopped before arming: signal 15 during the pre-flight"), "{err}");
        assert_eq!(s["fault"], "signal");
    } else {
        // A fast machine finished the pre-flight first: then the session's own stop applies.
        assert_eq!(s["fault"], "signal", "{s}");
    }
    assert_eq!(s["emulator"]["motor_mode"], false, "{s}");
    assert_eq!(s["emulator"]["command_zero"], true, "{s}");
}
