//! The learned SAC controller (`kind = "sac"`): the reference's own model
//! (data/models/sac_model.zip) loaded from its stable-baselines3 zip gives the torques of an
//! independent numpy forward pass (data/golden/sac/forward.csv, made by generate.py without
//! torch), swings up and holds the reference's training pendulum, and bad models and presets
//! are refused with the file, tensor or key named.

use crate::repo;
use pendulum::actuator::TorqueLimit;
use pendulum::controllers::sac::{Actor, Sac};
use std::process::{Command, Output};
use std::sync::Arc;

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn the_reference_sac_model_gives_the_torques_of_an_independent_forward_pass() {
    let actor = Arc::new(Actor::load_sb3_zip(&repo("data/models/sac_model.zip")).unwrap());
    let golden = std::fs::read_to_string(repo("data/golden/sac/forward.csv")).unwrap();
    let mut n = 0;
    for line in golden.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let sac = Sac::new(Arc::clone(&actor), TorqueLimit::new(v[2]), true);
        let tau = sac.torque(v[0], v[1]);
        // float32 throughout, as torch; summation order differs from numpy's
        assert!((tau - v[3]).abs() <= 1e-5 * v[2], "θ {} θ̇ {}: {tau} vs numpy's {}", v[0], v[1], v[3]);
        n += 1;
    }
    assert!(n >= 50, "{n} states");
}

#[test]
fn the_reference_sac_policy_swings_up_and_holds_its_training_pendulum() {
    // m 0.57288, l 0.5, b 0.1 (the built-in profile), τ ≤ 1.5 N·m, dt 0.01 s
    let o = pendulum(&[
        "sim",
        "--controller",
        "sac-reference",
        "--set",
        "pendulum.torque_limit_nm=1.5",
        "--tf",
        "10",
        "--out",
        "-",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = String::from_utf8_lossy(&o.stdout);
    let rows: Vec<Vec<f64>> =
        csv.lines().skip(1).map(|l| l.split(',').take(4).map(|c| c.parse().unwrap()).collect()).collect();
    let held = rows.iter().filter(|r| r[0] >= 8.0).all(|r| {
        let d = (r[1] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        (d.abs() - std::f64::consts::PI).abs() < 0.1 && r[2].abs() < 0.5
    });
    assert!(held, "not at the top over the last 2 s: {:?}", rows.last());
    assert!(rows.iter().all(|r| r[3].abs() <= 1.5 + 1e-12), "the preset's 1.5 N·m bound");
}

#[test]
fn bad_models_and_sac_presets_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let e = Actor::load_sb3_zip(&repo("data/funnel/dircol-n60.csv")).unwrap_err().to_string();
    assert!(e.contains("dircol-n60.csv") && e.contains("not a stable-baselines3 zip"), "{e}");
    let write = |name: &str, body: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let model = repo("data/models/sac_model.zip");
    for (body, needle) in [
        (format!("kind = \"sac\"\nmodel = \"{}\"\ndeterministic = false\n", model.display()), "'deterministic'"),
        (
            format!("kind = \"sac\"\nmodel = \"{}\"\nstate_representation = 3\n", model.display()),
            "'state_representation'",
        ),
        ("kind = \"sac\"\n".to_string(), "'model'"),
        ("kind = \"sac\"\nmodel = \"missing.zip\"\n".to_string(), "missing.zip"),
    ] {
        let p = write("p.toml", &body);
        let o = pendulum(&["sim", "--controller", p.to_str().unwrap(), "--tf", "0.1"]);
        assert_eq!(o.status.code(), Some(2), "{body}: {}", text(&o));
        assert!(text(&o).contains(needle), "{body}: {}", text(&o));
    }
}
