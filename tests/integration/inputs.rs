//! Inputs at the edge, through the real binary: an output never destroys an input, numbers
//! and files outside physical bounds are refused with the field, line and range (exit 2),
//! one `--set` sets one field, a recording must be finite and in time order, a scenario must
//! assert something.

use crate::repo;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Exit code 2 and every needle in the output.
fn refused(args: &[&str], needles: &[&str]) -> String {
    let o = pendulum(args);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}:\n{t}");
    for n in needles {
        assert!(t.contains(n), "{args:?}: missing {n:?} in:\n{t}");
    }
    t
}

fn copy(dir: &Path, from: &str, name: &str) -> (PathBuf, Vec<u8>) {
    let p = dir.join(name);
    std::fs::copy(repo(from), &p).unwrap();
    let body = std::fs::read(&p).unwrap();
    (p, body)
}

/// A recording made by `pendulum sim` (time,pos,vel,torque).
fn recording(dir: &Path) -> (PathBuf, Vec<u8>) {
    let p = dir.join("r.csv");
    let o = pendulum(&["sim", "--tf", "0.5", "--x0", "1,0", "--out", s(&p)]);
    assert!(o.status.success(), "{}", text(&o));
    let body = std::fs::read(&p).unwrap();
    (p, body)
}

#[test]
fn an_output_naming_an_input_is_refused_and_the_input_kept() {
    let dir = tempfile::tempdir().unwrap();
    let (rec, rec_body) = recording(dir.path());
    refused(&["replay", s(&rec), "--json", s(&rec)], &["--json", "FILE (the recording)", "same file"]);
    assert_eq!(std::fs::read(&rec).unwrap(), rec_body);

    let (sc, sc_body) = copy(dir.path(), "tests/scenarios/estop_mid_swing.toml", "s.toml");
    refused(&["script", s(&sc), "--junit", s(&sc)], &["--junit", "FILE (the scenario)"]);
    assert_eq!(std::fs::read(&sc).unwrap(), sc_body);

    let (prof, prof_body) = copy(dir.path(), "profiles/sim.toml", "p.toml");
    refused(&["sim", "--profile", s(&prof), "--out", s(&prof)], &["--out", "--profile"]);
    assert_eq!(std::fs::read(&prof).unwrap(), prof_body);

    // Another spelling of the same file, and a trajectory the preset reads.
    let (ctl, ctl_body) = copy(dir.path(), "controllers/lqr.toml", "c.toml");
    let dotted = dir.path().join(".").join("c.toml");
    refused(&["sim", "--controller", s(&ctl), "--json", s(&dotted)], &["--json", "--controller"]);
    assert_eq!(std::fs::read(&ctl).unwrap(), ctl_body);
    let preset = dir.path().join("follow.toml");
    std::fs::write(&preset, "kind = \"open_loop\"\ntrajectory = \"r.csv\"\n").unwrap();
    refused(&["sim", "--controller", s(&preset), "--out", s(&rec)], &["--out", "r.csv"]);
    assert_eq!(std::fs::read(&rec).unwrap(), rec_body);

    // Two outputs on one (new) file.
    let new = dir.path().join("new.csv");
    refused(&["sim", "--out", s(&new), "--json", s(&new)], &["--json", "--out", "one output would overwrite"]);
    assert!(!new.exists(), "nothing ran");
    let (plan, _) = copy(dir.path(), "planners/dircol-n21.toml", "plan.toml");
    refused(&["plan", s(&plan), "-o", s(&plan), "-q"], &["-o/--out", "PRESET"]);
}

/// The JSON summary and the CSV replace the old file by a rename: a reader that has the old
/// file open keeps reading it whole (a truncating write would change it under the reader).
#[test]
fn small_outputs_are_replaced_whole() {
    use std::io::Read;
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("s.json");
    let csv = dir.path().join("s.csv");
    std::fs::write(&json, "old json").unwrap();
    std::fs::write(&csv, "old csv").unwrap();
    let (mut old_json, mut old_csv) = (std::fs::File::open(&json).unwrap(), std::fs::File::open(&csv).unwrap());
    let o = pendulum(&["sim", "--tf", "0.1", "--json", s(&json), "--out", s(&csv)]);
    assert!(o.status.success(), "{}", text(&o));
    let (mut a, mut b) = (String::new(), String::new());
    old_json.read_to_string(&mut a).unwrap();
    old_csv.read_to_string(&mut b).unwrap();
    assert_eq!((a.as_str(), b.as_str()), ("old json", "old csv"), "the old files were replaced, not rewritten");
    assert!(std::fs::read_to_string(&csv).unwrap().starts_with("time,pos,vel,torque\n"));
    std::fs::remove_file(&csv).unwrap();
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["samples"], 11);
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().map(|e| e.file_name()).collect();
    assert_eq!(names.len(), 1, "no temporary file left: {names:?}");
}

#[test]
fn run_outputs_naming_inputs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (ctl, body) = copy(dir.path(), "controllers/lqr.toml", "c.toml");
    refused(&["run", "--fast", "--duration", "0.1", "--controller", s(&ctl), "--csv", s(&ctl)], &["--csv"]);
    assert_eq!(std::fs::read(&ctl).unwrap(), body);
    let f = dir.path().join("f");
    refused(&["run", "--fast", "--duration", "0.1", "--csv", s(&f), "--record", s(&f)], &["--record", "--csv"]);
}

#[test]
fn replay_tolerance_is_finite_and_not_negative() {
    let dir = tempfile::tempdir().unwrap();
    let (rec, _) = recording(dir.path());
    for (arg, why) in [
        ("--tolerance=nan", "is not a finite number"),
        ("--tolerance=inf", "is not a finite number"),
        ("--tolerance=-1", "is negative"),
        ("--tolerance=1e309", "is out of the f64 range"),
    ] {
        refused(&["replay", s(&rec), "--controller", "none", arg], &[why, "finite tolerance 0 ≤ x N·m"]);
    }
    refused(&["replay", s(&rec), "--tolerance", "-1"], &["is negative"]);
    let o = pendulum(&["replay", s(&rec), "--tolerance", "0"]);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn one_set_sets_one_field() {
    refused(&["sim", "--set", "pendulum.mass_kg=1\nmotor.kp=500"], &["control character U+000A", "its own --set"]);
    refused(&["sim", "--set", "pendulum.mass_kg=1\r\n[motor]\r\nkp=500"], &["control character U+000D"]);
}

#[test]
fn degenerate_physics_is_refused_naming_the_field_and_range() {
    for (set, field, range) in [
        ("pendulum.mass_kg=5e-324", "'pendulum.mass_kg' = 5e-324", "0.001 ≤ x ≤ 100 kg"),
        ("pendulum.length_m=5e-324", "'pendulum.length_m' = 5e-324", "0.001 ≤ x ≤ 10 m"),
        ("pendulum.inertia_kgm2=1e-300", "'pendulum.inertia_kgm2' = 1e-300", "0.000001 ≤ x ≤ 100 kg·m²"),
        ("pendulum.gravity_m_s2=1e-300", "'pendulum.gravity_m_s2' = 1e-300", "0.1 ≤ x ≤ 100 m/s²"),
    ] {
        refused(&["sim", "--set", set], &[field, range]);
    }
    refused(&["sim", "--dt", "1e6"], &["'1e6' is out of range for the time step", "0.00001 ≤ x ≤ 0.1 s"]);
    refused(&["sim", "--dt", "5", "--tf", "1"], &["0.00001 ≤ x ≤ 0.1 s"]);
    refused(&["sim", "--dt", "0.1", "--tf", "0.05"], &["--dt 0.1 is longer than --tf 0.05"]);
    refused(&["sim", "--integrator", "euler", "--dt", "1"], &["0.00001 ≤ x ≤ 0.1 s"]);
    // A legal step that does not resolve a stiffer (legal) plant.
    refused(
        &["sim", "--dt", "0.1", "--set", "pendulum.inertia_kgm2=0.05"],
        &["too coarse", "natural frequency", "dt ≤ 0.06670 s"],
    );
}

#[test]
fn degenerate_trajectory_files_are_refused_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("follow.toml");
    std::fs::write(&preset, "kind = \"open_loop\"\ntrajectory = \"t.csv\"\n").unwrap();
    let csv = dir.path().join("t.csv");
    for (body, needle) in [
        ("time,pos,vel,torque\n0,0,0,0\n", "t.csv:1: 1 data row, a trajectory file needs at least 2"),
        ("time,pos,vel,torque\n-1,0,0,0\n0,0,0,0\n", "t.csv:2: time -1 s is negative"),
        ("time,pos,vel,torque\n0,0,0,0\n1e-300,0,0,0\n", "t.csv:3: time 1e-300 s is only 1e-300 s after"),
        ("time,pos,vel,torque\n0,0,0,0\n1,0,0,1e308\n", "t.csv:3: column 'torque' value '1e308' is out of range"),
    ] {
        std::fs::write(&csv, body).unwrap();
        refused(&["sim", "--controller", s(&preset)], &[needle]);
    }
}

#[test]
fn unclear_errors_say_what_is_wrong() {
    let t = refused(&["sim", "--dt", "-0.01"], &["'-0.01' is out of range for the time step", "0.00001 ≤ x ≤ 0.1"]);
    assert!(!t.contains("unexpected argument"), "{t}");
    refused(&["sim", "--tf", "-1"], &["'-1' is out of range for the final time"]);
    refused(&["sim", "--dt", "1e309"], &["'1e309' is out of the f64 range"]);
    let t =
        refused(&["sim", "--set", "pendulum.mass_kg=1e309"], &["'pendulum.mass_kg' = 1e309 is out of the f64 range"]);
    assert!(!t.contains("invalid type"), "{t}");
    // An open range is not printed as the 309 digits of f64::MAX.
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("p.toml");
    std::fs::write(&preset, "kind = \"gravity_compensation\"\ntorque_limit_nm = -1.0\n").unwrap();
    let t = refused(&["sim", "--controller", s(&preset)], &["'torque_limit_nm' = -1.0", "x > 0 N·m, no upper bound"]);
    assert!(!t.contains("1797693134862315"), "{t}");
    // A duplicate key is named.
    let prof = dir.path().join("dup.toml");
    let body = std::fs::read_to_string(repo("profiles/sim.toml")).unwrap();
    std::fs::write(&prof, body.replace("length_m = 0.5\n", "length_m = 0.5\nmass_kg = 1.0\n")).unwrap();
    refused(&["sim", "--profile", s(&prof)], &["dup.toml:11:1: duplicate key 'pendulum.mass_kg'"]);
}

#[test]
fn replay_refuses_non_finite_values_and_time_going_backwards() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.csv");
    for (body, needle) in [
        ("time,pos,vel,torque\n0,0,0,0\n0.01,0,0,inf\n", "bad.csv:3: column 'torque' value 'inf' is not finite"),
        ("time,pos,vel,torque\n0,nan,0,0\n", "bad.csv:2: column 'pos' value 'nan' is not finite"),
        (
            "time,pos,vel,torque\n0,0,0,0\n0.02,0,0,0\n0.01,0,0,0\n",
            "bad.csv:4: time 0.01 s is before the previous row's 0.02 s",
        ),
    ] {
        std::fs::write(&f, body).unwrap();
        refused(&["replay", s(&f)], &[needle]);
    }
}

#[test]
fn a_scenario_without_assertions_is_malformed() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("nothing.toml");
    std::fs::write(&f, "controller = \"lqr\"\nsteps = [\"arm\", \"start\", { run_for = 0.1 }, \"stop\"]\n").unwrap();
    refused(&["script", s(&f)], &["nothing.toml: missing required field 'assert'", "at least one assertion"]);
}
