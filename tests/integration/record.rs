//! Recordings: the .rrd read back by the real Rerun SDK (Python), kill -9 leaves readable
//! files with the expected prefix, the CSV keeps the reference format, replay.

use crate::repo;
use crate::tools::{Tool, require, rerun_python_path};
use pendulum::config::Profile;
use pendulum::record::{Recorder, RecorderConfig, RecordingMeta, RecordingReader};
use pendulum::telemetry::{SessionState, Telemetry};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// The venv's python with rerun-sdk 0.36.3, or None when the user opted out (`crate::tools`).
fn rerun_python(test: &str) -> Option<PathBuf> {
    require(Tool::RerunSdk, test).then(rerun_python_path)
}

fn check_rrd(python: &Path, rrd: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![repo("tests/python/check_rrd.py").display().to_string(), rrd.display().to_string()];
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = Command::new(python).args(&args).output().unwrap();
    assert!(o.status.success(), "check_rrd.py {args:?}:\n{}", text(&o));
    serde_json::from_slice(o.stdout.trim_ascii()).unwrap()
}

fn read_rows(path: &Path) -> (Vec<pendulum::record::RecordedRow>, u64) {
    let mut r = RecordingReader::open(path).unwrap();
    let rows: Vec<_> = (&mut r).map(Result::unwrap).collect();
    (rows, r.partial_lines)
}

#[test]
fn rrd_reads_back_with_the_rerun_sdk() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, csv, json) = (dir.path().join("s.rrd"), dir.path().join("s.csv"), dir.path().join("s.json"));
    let p = |x: &PathBuf| x.to_str().unwrap().to_string();
    let o = pendulum(&[
        "run",
        "--fast",
        "--controller",
        "energy-shaping-lqr",
        "--duration",
        "5",
        "--record",
        &p(&rrd),
        "--csv",
        &p(&csv),
        "--json",
        &p(&json),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(summary["recording"]["dropped_samples"], 0);
    let n = summary["samples"].as_u64().unwrap();
    assert_eq!(n, 1005, "arm, start, 1000 running ticks, stop, disarm, and the final disabled sample");
    let (rows, partial) = read_rows(&csv);
    assert_eq!((rows.len() as u64, partial), (n, 0));
    let Some(python) = rerun_python("record::rrd_reads_back_with_the_rerun_sdk") else { return };
    let hash = Profile::builtin_sim(&[]).unwrap().hash();
    let out = check_rrd(&python, &rrd, &["--csv", &p(&csv), "--exact", "--hash", &hash]);
    assert_eq!(out["rows"].as_u64(), Some(n), "{out}");
    assert_eq!(out["compared_rows"].as_u64(), Some(n), "{out}");
    // A clean shutdown writes the footer: the CLI from the same wheel verifies the file.
    let rerun = python.with_file_name("rerun");
    let v = Command::new(&rerun).args(["rrd", "verify", &p(&rrd)]).output().unwrap();
    assert!(v.status.success(), "rerun rrd verify:\n{}", text(&v));
}

#[test]
fn kill_9_leaves_readable_files_with_the_prefix() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, csv) = (dir.path().join("k.rrd"), dir.path().join("k.csv"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_pendulum"))
        .args(["run", "--controller", "energy-shaping-lqr", "--duration", "30", "--record"])
        .args([&rrd, Path::new("--csv"), &csv])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    assert!(line.starts_with("running"), "{line}");
    let started = Instant::now();
    std::thread::sleep(Duration::from_millis(1500));
    let elapsed = started.elapsed().as_secs_f64();
    child.kill().unwrap(); // SIGKILL: no handler, no flush, no footer
    child.wait().unwrap();
    let (rows, _) = read_rows(&csv);
    let expected = ((elapsed - 0.3) * 200.0) as usize;
    assert!(rows.len() >= expected, "{} CSV rows after {elapsed:.2} s, expected ≥ {expected}", rows.len());
    assert!(rows.len() <= ((elapsed + 0.5) * 200.0) as usize, "{} rows", rows.len());
    assert!(rows.windows(2).all(|w| w[1].time_s > w[0].time_s && w[1].tick == w[0].tick.map(|t| t + 1)));
    assert_eq!(rows[0].tick, Some(0));
    let Some(python) = rerun_python("record::kill_9_leaves_readable_files_with_the_prefix") else { return };
    let min = expected.to_string();
    let out = check_rrd(&python, &rrd, &["--csv", csv.to_str().unwrap(), "--min-rows", &min]);
    assert!(out["rows"].as_u64().unwrap() as usize >= expected, "{out}");
}

#[test]
fn csv_has_the_reference_format() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("r.csv");
    let o = pendulum(&[
        "run",
        "--fast",
        "--controller",
        "energy-shaping",
        "--duration",
        "1",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let body = std::fs::read_to_string(&csv).unwrap();
    let mut lines = body.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..4],
        ["time", "position", "velocity", "torque"],
        "the reference's data_measured.csv columns first"
    );
    let is_e18 = |s: &str| {
        let (m, e) = s.split_once('e').unwrap_or(("", ""));
        let m = m.strip_prefix('-').unwrap_or(m);
        m.len() == 20
            && m.as_bytes()[1] == b'.'
            && m.bytes().filter(u8::is_ascii_digit).count() == 19
            && (e.starts_with('+') || e.starts_with('-'))
            && e.len() == 3
    };
    let mut reference_text = String::from("time,position,velocity,torque\n");
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), header.len(), "{l}");
        assert!(f[..10].iter().all(|v| is_e18(v)), "%.18e numbers: {l}");
        reference_text.push_str(&f[..4].join(","));
        reference_text.push('\n');
    }
    // The first four columns are a data_measured.csv the trajectory reader accepts as is.
    let t = pendulum::traj::parse_csv(&reference_text, "r.csv").unwrap();
    assert_eq!(t.len(), 205, "204 ticks and the final sample after the disable");
}

#[test]
fn replay_summarises_the_reference_measurement() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("r.json");
    let file = repo("data/reference/measured/energy_shaping.csv");
    let o = pendulum(&["replay", file.to_str().unwrap(), "--json", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let s = &v["summary"];
    assert_eq!(s["samples"], 4000);
    assert!((s["rate_hz"].as_f64().unwrap() - 200.0).abs() < 0.5, "{s}");
    assert!((s["duration_s"].as_f64().unwrap() - 19.996).abs() < 0.01, "{s}");
    assert!((s["max_abs_torque_nm"].as_f64().unwrap() - 1.4901).abs() < 1e-3, "{s}");
    assert!(s["swing_up_time_s"].as_f64().is_some(), "the measured run swings up: {s}");
    // Re-running a controller compares with the measured torque (the file has no commands).
    let bench = repo("profiles/dfki-bench.toml");
    let args = ["replay", file.to_str().unwrap(), "--controller", "energy-shaping-lqr", "--profile"];
    let o = pendulum(&[&args[..], &[bench.to_str().unwrap(), "--json", json.to_str().unwrap()]].concat());
    assert_eq!(o.status.code(), Some(1), "measured torque differs from the model's command: {}", text(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["replay"]["rows"], 4000);
    assert_eq!(v["replay"]["against"], "torque");
}

#[test]
fn replay_reproduces_a_recording_and_flags_a_changed_controller() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, csv) = (dir.path().join("s.rrd"), dir.path().join("s.csv"));
    let o = pendulum(&[
        "run",
        "--fast",
        "--controller",
        "energy-shaping-lqr",
        "--duration",
        "4",
        "--record",
        rrd.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // An .rrd replays through the CSV next to it.
    let o = pendulum(&["replay", rrd.to_str().unwrap(), "--controller", "energy-shaping-lqr"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("on 800 rows against the recorded des_torque: max |Δτ| 0.000e0 N·m"), "{}", text(&o));
    let o = pendulum(&["replay", csv.to_str().unwrap(), "--controller", "energy-shaping"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("first difference: line "), "{}", text(&o));
    let o = pendulum(&["replay", dir.path().join("none.rrd").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("reads the CSV recorded next to it"), "{}", text(&o));
}

#[test]
fn recorder_counts_gaps_as_dropped_samples() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("g.csv");
    let cfg = RecorderConfig { csv: Some(csv.clone()), ..RecorderConfig::default() };
    let meta = RecordingMeta::new(&Profile::builtin_sim(&[]).unwrap(), "none");
    let mut rec = Recorder::open(&cfg, &meta).unwrap();
    for tick in [0u64, 1, 2, 6, 7] {
        let t = Telemetry { tick, time_s: tick as f64 * 0.005, state: SessionState::Running, ..Default::default() };
        rec.push(&t);
    }
    let s = rec.finish(None);
    assert_eq!((s.samples, s.dropped_samples, s.running_samples), (5, 3, 5));
    assert_eq!(read_rows(&csv).0.len(), 5);
}

#[test]
fn rerun_connect_streams_to_a_live_server_and_survives_a_dead_one() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, csv, json) = (dir.path().join("f.rrd"), dir.path().join("f.csv"), dir.path().join("f.json"));
    let p = |x: &PathBuf| x.to_str().unwrap().to_string();
    // Nobody listens on the port: the files are complete anyway and the run ends promptly.
    let dead = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().to_string();
    let args = ["run", "--fast", "--duration", "1", "--record", &p(&rrd), "--csv", &p(&csv), "--json", &p(&json)];
    let t0 = Instant::now();
    let o = pendulum(&[&args[..], &["--rerun-connect", &dead]].concat());
    assert!(o.status.success(), "{}", text(&o));
    assert!(t0.elapsed() < Duration::from_secs(20), "a dead viewer must not stall the run");
    assert_eq!(read_rows(&csv).0.len(), 205);
    let Some(python) = rerun_python("record::rerun_connect_streams_to_a_live_server_and_survives_a_dead_one") else {
        return;
    };
    check_rrd(&python, &rrd, &["--csv", &p(&csv), "--exact"]);
    // A real gRPC server (the wheel's `rerun`, saving what it receives) gets every sample.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port().to_string();
    let live = dir.path().join("live.rrd");
    let mut server = Command::new(python.with_file_name("rerun"))
        .args(["--bind", "127.0.0.1", "--port", &port, "--save", &p(&live)])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let addr = format!("127.0.0.1:{port}");
    let up = (0..200).any(|_| {
        std::thread::sleep(Duration::from_millis(50));
        std::net::TcpStream::connect(&addr).is_ok()
    });
    assert!(up, "rerun server did not listen on {addr}");
    let o = pendulum(&[&args[..], &["--rerun-connect", &addr]].concat());
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["recording"]["live_delivered"], true, "{v}");
    std::thread::sleep(Duration::from_millis(500));
    let _ = Command::new("kill").args(["-INT", &server.id().to_string()]).status();
    std::thread::sleep(Duration::from_millis(500));
    let _ = server.kill();
    server.wait().unwrap();
    let out = check_rrd(&python, &live, &["--csv", &p(&csv), "--exact"]);
    assert_eq!(out["rows"], 205, "{out}");
}

/// A virtual-backend session records its pre-flight, the preset's text and the software's
/// version and commit as static documents of the `.rrd`.
#[test]
fn a_virtual_session_records_its_preflight_preset_and_software() {
    let Some(py) = rerun_python("a_virtual_session_records_its_preflight_preset_and_software") else { return };
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("v.rrd");
    let o = pendulum(&[
        "run",
        "--fast",
        "--controller",
        "energy-shaping-lqr",
        "--duration",
        "1",
        "--set",
        "motor.backend=virtual",
        "--record",
        rrd.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let commit = env!("CARGO_PKG_VERSION");
    check_rrd(
        &py,
        &rrd,
        &[
            "--doc",
            "meta/preflight",
            "\"name\": \"motor answers\"",
            "--doc",
            "meta/preflight",
            "\"overridden\": false",
            "--doc",
            "meta/preset",
            "kind = \"energy_shaping_lqr\"",
            "--doc",
            "meta/info",
            "* backend: virtual",
            "--doc",
            "meta/info",
            &format!("software: pendulum {commit} ("),
        ],
    );
}

/// `pendulum replay --model`: a recording made on a 20 % heavier pendulum fails the profile's
/// shadow model and matches a profile with the right mass; a matched recording matches.
#[test]
fn replay_checks_a_recording_against_a_profiles_model() {
    let dir = tempfile::tempdir().unwrap();
    let (heavy, ok) = (dir.path().join("heavy.csv"), dir.path().join("ok.csv"));
    for (csv, set) in [(&heavy, "sim.mass_kg=0.6875"), (&ok, "sim.seed=0")] {
        let o = pendulum(&[
            "run",
            "--controller",
            "energy-shaping-lqr",
            "--duration",
            "5",
            "--fast",
            "--set",
            set,
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
    }
    let check = |csv: &Path, set: &[&str]| -> serde_json::Value {
        let mut args = vec!["replay", csv.to_str().unwrap(), "--model", "--json", "-"];
        args.extend_from_slice(set);
        let o = pendulum(&args);
        assert!(o.status.success(), "{}", text(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["model"].clone()
    };
    let m = check(&heavy, &[]);
    assert!(m["max_rms_rad"].as_f64().unwrap() > 0.02 && !m["warned_at_s"].is_null(), "{m}");
    let m = check(&heavy, &["--set", "pendulum.mass_kg=0.6875"]);
    assert!(m["max_rms_rad"].as_f64().unwrap() < 0.005 && m["warned_at_s"].is_null(), "{m}");
    let m = check(&ok, &[]);
    assert!(m["max_rms_rad"].as_f64().unwrap() < 0.005 && m["windows"].as_u64().unwrap() >= 19, "{m}");
}
