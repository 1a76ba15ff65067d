//! Scenarios: every shipped scenario passes through the real binary (exit code, JUnit), fast
//! mode is deterministic, failures and malformed files give the right exit codes and messages.

use crate::repo;
use pendulum::script::scenario::{Mode, Scenario, Step};
use pendulum::script::{ScriptOptions, run_scenario};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn toml_files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(repo(dir))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

fn script(path: &Path, extra: &[&str]) -> Output {
    pendulum(&[&["script", path.to_str().unwrap()], extra].concat())
}

#[test]
fn every_shipped_scenario_passes_with_junit() {
    let files = toml_files("tests/scenarios");
    assert!(files.len() >= 4);
    let dir = tempfile::tempdir().unwrap();
    for f in files {
        let junit = dir.path().join("j.xml");
        let o = script(&f, &["--junit", junit.to_str().unwrap(), "--no-record"]);
        assert!(o.status.success(), "{}:\n{}", f.display(), text(&o));
        let xml = std::fs::read_to_string(&junit).unwrap();
        let sc = Scenario::load(&f).unwrap();
        assert!(xml.contains("failures=\"0\"") && !xml.contains("<failure"), "{xml}");
        assert!(xml.matches("<testcase ").count() > sc.steps.len(), "one testcase per step and assertion: {xml}");
    }
}

#[test]
fn the_shipped_scenarios_cover_the_required_cases() {
    let load = |n: &str| Scenario::load(&repo(&format!("tests/scenarios/{n}.toml"))).unwrap();
    let s = load("swing_up_energy_shaping_lqr");
    assert_eq!(s.controller, "energy-shaping-lqr");
    assert!(s.asserts.no_trips && s.asserts.upright_by.is_some());
    assert!(load("perturbation_recovery").steps.iter().any(|s| matches!(s, Step::Perturb { .. })));
    let e = load("estop_mid_swing");
    assert!(e.steps.contains(&Step::EStop) && e.steps.contains(&Step::Reset));
    assert_eq!(e.asserts.trip.as_deref(), Some("estop"));
    assert_eq!(load("velocity_limit_trip").asserts.trip.as_deref(), Some("velocity_limit"));
}

#[test]
fn fast_mode_is_deterministic_and_records() {
    let dir = tempfile::tempdir().unwrap();
    let f = repo("tests/scenarios/perturbation_recovery.toml");
    let mut runs = Vec::new();
    for i in 0..2 {
        let csv = dir.path().join(format!("{i}.csv"));
        let json = dir.path().join(format!("{i}.json"));
        let rrd = dir.path().join(format!("{i}.rrd"));
        let o = script(
            &f,
            &["--csv", csv.to_str().unwrap(), "--json", json.to_str().unwrap(), "--record", rrd.to_str().unwrap()],
        );
        assert!(o.status.success(), "{}", text(&o));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(v["passed"], true);
        assert_eq!(v["recording"]["dropped_samples"], 0);
        assert!(std::fs::metadata(&rrd).unwrap().len() > 10_000);
        // Everything but the wall-clock timing columns (period_error, compute, round_trip).
        let body = std::fs::read_to_string(&csv).unwrap();
        let stable: Vec<String> = body.lines().map(|l| l.split(',').take(14).collect::<Vec<_>>().join(",")).collect();
        runs.push(stable);
    }
    assert!(runs[0].len() > 500);
    assert_eq!(runs[0], runs[1], "the same scenario gives the same samples");
}

#[test]
fn a_failing_assertion_exits_1_with_a_junit_failure() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("too_fast.toml");
    std::fs::write(
        &f,
        "controller = \"energy-shaping-lqr\"\nsteps = [\"arm\", \"start\", { run_for = 1.0 }]\n[assert]\nupright_by = { time_s = 0.5, pos_tol_rad = 0.1 }\nno_trips = true\n",
    )
    .unwrap();
    let junit = dir.path().join("j.xml");
    let o = script(&f, &["--junit", junit.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("FAIL assert.upright_by 0.5 s"), "{}", text(&o));
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert_eq!(xml.matches("<failure").count(), 1, "{xml}");
}

#[test]
fn a_paced_scenario_runs_in_real_time() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("paced.toml");
    std::fs::write(&f, "mode = \"paced\"\ncontroller = \"lqr\"\nx0 = [3.1, 0.0]\nsteps = [\"arm\", \"start\", { run_for = 0.4 }, \"stop\"]\n[assert]\nno_trips = true\n").unwrap();
    let sc = Scenario::load(&f).unwrap();
    assert_eq!(sc.mode, Some(Mode::Paced));
    let t0 = std::time::Instant::now();
    let out = run_scenario(&sc, &ScriptOptions::default()).unwrap();
    assert!(out.passed(), "{:?}", out.checks);
    assert!(t0.elapsed().as_secs_f64() >= 0.4, "paced runs take real time");
    assert!(out.recording.samples >= 80, "{}", out.recording.samples);
}

#[test]
fn every_invalid_scenario_is_rejected_with_its_message() {
    let files = toml_files("tests/invalid_scenarios");
    assert!(files.len() >= 5);
    for path in files {
        let body = std::fs::read_to_string(&path).unwrap();
        let expect = body.lines().next().unwrap().strip_prefix("# expect: ").expect("a '# expect:' first line");
        let msg = Scenario::load(&path).expect_err(&format!("{} must be rejected", path.display())).to_string();
        assert!(msg.contains(expect), "{}:\n  got:      {msg}\n  expected: …{expect}…", path.display());
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        assert!(msg.starts_with(&format!("{}:", path.display())) && msg.contains(&name), "file:line:column: {msg}");
        let o = script(&path, &[]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    }
}
