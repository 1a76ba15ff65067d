//! The real binary: help, `sim` outputs, and input errors with exit code 2.

use std::process::{Command, Output};

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn help_lists_the_subcommands() {
    let o = pendulum(&["--help"]);
    assert!(o.status.success());
    let t = text(&o);
    for sub in ["sim", "controllers"] {
        assert!(t.contains(sub), "{t}");
    }
}

#[test]
fn sim_writes_csv_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let json = dir.path().join("run.json");
    let o = pendulum(&[
        "sim",
        "--controller",
        "gravity-compensation",
        "--x0",
        "1.0,0",
        "--tf",
        "10",
        "--dt",
        "0.01",
        "--integrator",
        "rk4",
        "--out",
        csv.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(summary["samples"], 1001);
    let fin = summary["final_state"].as_array().unwrap();
    assert!((fin[0].as_f64().unwrap() - 1.0).abs() < 1e-6);
    let mgl_sin = 0.57288 * 9.81 * 0.5 * 1.0f64.sin();
    assert!((summary["max_abs_torque_nm"].as_f64().unwrap() - mgl_sin).abs() < 1e-6);
    let body = std::fs::read_to_string(&csv).unwrap();
    let mut lines = body.lines();
    assert_eq!(lines.next(), Some("time,pos,vel,torque"));
    assert_eq!(lines.clone().count(), 1001);
    assert!(lines.next().unwrap().starts_with("1.000000000000000021e-02,"), "first row is after the first step");
    let traj = pendulum::traj::read_csv(&csv).unwrap();
    assert_eq!(traj.len(), 1001);
}

#[test]
fn bad_input_is_named_and_exits_2() {
    for (args, needle) in [
        (
            vec!["sim", "--set", "pendulum.mass_kg=-1"],
            "--set pendulum.mass_kg=-1: 'pendulum.mass_kg' = -1.0 is out of range",
        ),
        (vec!["sim", "--set", "pendulum.mass"], "expected section.key=VALUE"),
        (vec!["sim", "--controller", "nope"], "no controller preset 'nope'"),
        (vec!["sim", "--x0", "abc"], "is not THETA,OMEGA"),
        (vec!["sim", "--dt", "0"], "is out of range for the time step"),
        (
            vec!["sim", "--integrator", "midpoint"],
            "invalid value 'midpoint' for '--integrator <INTEGRATOR>': is not an integration scheme",
        ),
        (vec!["sim", "--profile", "/nonexistent.toml"], "/nonexistent.toml: cannot read"),
    ] {
        let o = pendulum(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(needle), "{args:?}: {}", text(&o));
    }
}

#[test]
fn controllers_lists_every_kind() {
    let o = pendulum(&["controllers"]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    for kind in [
        "open_loop",
        "pid",
        "tvlqr",
        "gravity_compensation",
        "energy_shaping",
        "lqr",
        "energy_shaping_lqr",
        "open_loop_lqr",
        "combined",
    ] {
        assert!(t.contains(kind), "{kind} missing:\n{t}");
    }
}

/// A closed stdout (`pendulum run … | true`) does not panic the command mid-session: the
/// session runs to its end and the motor ends disabled (the JSON says so).
#[test]
fn a_closed_stdout_does_not_end_a_session_with_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("s.json");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_pendulum"))
        .args(["run", "--controller", "energy-shaping-lqr", "--duration", "1", "--json", json.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away at once, as `| true` does
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "no panic (101) on the closed pipes");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(s["motor_disabled"], true);
    assert!(s["running_samples"].as_u64().unwrap() >= 199, "{s}");
    for args in [&["controllers"][..], &["motor", "encode", "0", "0", "0", "0", "1"]] {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_pendulum"))
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(c.stdout.take());
        drop(c.stderr.take());
        assert_ne!(c.wait().unwrap().code(), Some(101), "{args:?} panicked on a closed stdout");
    }
}

/// A TVLQR preset whose trajectory has a 1e12 s gap between two rows used to integrate the
/// Riccati equation for ever (and freeze the console's e-stop): now it is refused at once.
#[test]
fn a_tvlqr_nominal_with_a_huge_gap_is_refused_quickly() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("gap.csv"), "time,pos,vel,torque\n0,0,0,0\n1e12,3.14,0,0\n").unwrap();
    let preset = dir.path().join("gap.toml");
    std::fs::write(&preset, "kind = \"tvlqr\"\ntrajectory = \"gap.csv\"\nq_diag = [10.0, 1.0]\nr = 2.0\n").unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_pendulum"))
        .args(["sim", "--controller", preset.to_str().unwrap(), "--tf", "1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("at most 3600 s"), "{err}");
}

/// An installed binary in an empty directory finds the bundled presets, and the trajectories
/// they follow; a file of the working directory shadows a bundled one, visibly.
#[test]
fn an_installed_binary_finds_its_bundled_presets() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_pendulum"))
            .args(args)
            .current_dir(dir.path())
            .env("PENDULUM_HOME", dir.path().join("no-such-home"))
            .output()
            .unwrap()
    };
    let o = run(&["controllers"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", String::from_utf8_lossy(&o.stderr));
    for name in ["energy-shaping-lqr", "tvlqr", "pid", "ilqr-mpc"] {
        let line = out.lines().find(|l| l.starts_with(&format!("{name} "))).unwrap_or_else(|| panic!("{name}: {out}"));
        assert!(line.contains("bundled"), "{line}");
    }
    let o = run(&["sim", "--controller", "tvlqr", "--tf", "1"]);
    assert!(o.status.success(), "the bundled trajectory loads: {}", String::from_utf8_lossy(&o.stderr));
    let o = run(&["plan", "ilqr-swingup", "--quiet", "-o", "p.csv"]);
    assert!(o.status.success(), "bundled planner presets: {}", String::from_utf8_lossy(&o.stderr));
    std::fs::create_dir(dir.path().join("controllers")).unwrap();
    std::fs::write(dir.path().join("controllers/lqr.toml"), "kind = \"lqr\"\ndescription = \"mine\"\n").unwrap();
    let out = String::from_utf8_lossy(&run(&["controllers"]).stdout).into_owned();
    let line = out.lines().find(|l| l.starts_with("lqr ")).unwrap();
    assert!(line.contains("working dir") && line.contains("mine"), "{line}");
    assert!(out.contains("(shadowed by the working dir copy above)"), "{out}");
}

/// `-` means stdout for every `--json`, `--out` and `--csv` (no file named `-` appears), and
/// the command's own lines move to stderr then.
#[test]
fn a_dash_writes_to_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).current_dir(dir.path()).output().unwrap()
    };
    let o = run(&["run", "--fast", "--duration", "0.2", "--controller", "lqr", "--json", "-"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is the JSON summary");
    assert_eq!(v["motor_disabled"], true);
    assert!(String::from_utf8_lossy(&o.stderr).contains("clean run"));
    let o = run(&["sim", "--tf", "0.5", "--out", "-"]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).starts_with("time,"), "{o:?}");
    let o = run(&["run", "--fast", "--duration", "0.2", "--csv", "-"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && out.starts_with("time,position"), "{out}");
    assert_eq!(out.lines().count(), 1 + 45, "header + 44 ticks + the final sample");
    let o = run(&["run", "--fast", "--duration", "0.2", "--record", "-"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.path().join("-").exists(), "no file named '-'");
}

/// An output that cannot be written is refused before anything runs (not after the session),
/// and a fault line reports the state at the trip, not the final state.
#[test]
fn unwritable_outputs_are_refused_first_and_trips_report_their_state() {
    let o = pendulum(&["run", "--fast", "--duration", "2", "--json", "/nonexistent-dir/x.json"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("running"), "nothing ran: {}", text(&o));
    assert!(text(&o).contains("--json /nonexistent-dir/x.json: cannot write there"), "{}", text(&o));
    let o = pendulum(&["run", "--fast", "--duration", "2", "--x0", "0,25"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("velocity_limit at θ = 0.000000 rad, θ̇ = 25.000000 rad/s (the state at the trip)"), "{err}");
}

/// `--json -` owns stdout: `sim`, `plan` and `replay` print their text lines to stderr then, so
/// stdout parses as one JSON document.
#[test]
fn json_to_stdout_is_json_alone() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("r.csv");
    let run = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap_or_else(|e| {
            panic!("{args:?}: stdout is not one JSON document: {e}: {}", String::from_utf8_lossy(&o.stdout))
        })
    };
    let j = run(&["sim", "--controller", "tvlqr-roa-lqr", "--tf", "12", "--json", "-"]);
    assert!(
        (j["final_state"][0].as_f64().unwrap() - std::f64::consts::PI).abs() < 0.05,
        "the RoA-gated TVLQR preset balances: {j}"
    );
    let out = dir.path().join("p.csv");
    run(&["plan", "ilqr-swingup", "--json", "-", "-o", out.to_str().unwrap()]);
    assert!(
        std::process::Command::new(env!("CARGO_BIN_EXE_pendulum"))
            .args(["run", "--controller", "lqr", "--duration", "0.2", "--fast", "--csv", csv.to_str().unwrap()])
            .status()
            .unwrap()
            .success()
    );
    run(&["replay", csv.to_str().unwrap(), "--json", "-"]);
}
