//! The learned controllers (`kind = "sac"`, `kind = "ddpg"`): the reference's own SAC model
//! (data/models/sac_model.zip) loaded from its stable-baselines3 zip gives the torques, means and
//! log-stds of an independent numpy forward pass (data/golden/sac/{forward,heads}.csv, made by
//! generate.py without torch), swings up and holds the reference's training pendulum, deterministic
//! or sampling (seeded, reproducible); a DDPG checkpoint written by numpy alone
//! (data/golden/ddpg/) gives the reference `ddpg_controller`'s torques in both state
//! representations; bad models and presets are refused with the file, tensor or key named.

use crate::repo;
use pendulum::actuator::TorqueLimit;
use pendulum::controllers::ddpg::Ddpg;
use pendulum::controllers::mlp::Mlp;
use pendulum::controllers::observation::StateRepresentation;
use pendulum::controllers::policy_file::{self, Algorithm};
use pendulum::controllers::sac::{Sac, SacSettings};
use std::process::{Command, Output};
use std::sync::Arc;

fn actor(path: &str) -> Arc<Mlp> {
    Arc::new(policy_file::load(&repo(path)).unwrap().mlp)
}

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn the_reference_sac_model_gives_the_torques_of_an_independent_forward_pass() {
    let actor = actor("data/models/sac_model.zip");
    let golden = std::fs::read_to_string(repo("data/golden/sac/forward.csv")).unwrap();
    let mut n = 0;
    for line in golden.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let mut sac = Sac::new(Arc::clone(&actor), TorqueLimit::new(v[2]), SacSettings::default());
        let tau = sac.torque(v[0], v[1]);
        // float32 throughout, as torch; summation order differs from numpy's
        assert!((tau - v[3]).abs() <= 1e-5 * v[2], "θ {} θ̇ {}: {tau} vs numpy's {}", v[0], v[1], v[3]);
        n += 1;
    }
    assert!(n >= 50, "{n} states");
}

#[test]
fn the_reference_sac_model_gives_the_reference_controllers_own_outputs() {
    // outputs.csv: the unmodified SacController with torch + SB3 (reference_timing/README.md)
    let actor = actor("data/models/sac_model.zip");
    let golden = std::fs::read_to_string(repo("data/golden/sac/reference_timing/outputs.csv")).unwrap();
    let mut n = 0;
    for line in golden.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let mut sac = Sac::new(Arc::clone(&actor), TorqueLimit::new(1.5), SacSettings::default());
        let tau = sac.torque(v[0], v[1]);
        assert!((tau - v[2]).abs() <= 1e-6 * 1.5 + 1e-6, "θ {} θ̇ {}: {tau} vs the reference's {}", v[0], v[1], v[2]);
        let h = actor.heads(&[v[6] as f32, v[7] as f32]);
        assert!((f64::from(h.mu.tanh()) - v[3]).abs() <= 1e-6, "tanh μ {} vs {}", h.mu.tanh(), v[3]);
        let ls = f64::from(h.log_std.unwrap().clamp(-20.0, 2.0));
        assert!((ls - v[4]).abs() <= 1e-5, "log σ {ls} vs {}", v[4]);
        n += 1;
    }
    assert!(n >= 20, "{n} states");
}

#[test]
fn the_reference_sac_models_log_std_head_matches_numpy_for_sampling() {
    let actor = actor("data/models/sac_model.zip");
    let golden = std::fs::read_to_string(repo("data/golden/sac/heads.csv")).unwrap();
    let mut n = 0;
    for line in golden.lines().skip(1) {
        let v: Vec<f32> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let h = actor.heads(&[v[0], v[1]]);
        assert!((h.mu - v[2]).abs() <= 1e-5 * (1.0 + v[2].abs()), "μ at {:?}: {} vs {}", &v[..2], h.mu, v[2]);
        let ls = h.log_std.unwrap();
        assert!((ls - v[3]).abs() <= 1e-5 * (1.0 + v[3].abs()), "log σ at {:?}: {ls} vs {}", &v[..2], v[3]);
        n += 1;
    }
    assert!(n >= 50, "{n} states");
}

#[test]
fn sampling_is_seeded_reproducible_and_spread_as_the_squashed_gaussian() {
    let actor = actor("data/models/sac_model.zip");
    let limit = TorqueLimit::new(1.5);
    let sampling = |seed| SacSettings { deterministic: false, seed, ..SacSettings::default() };
    let draw = |seed: u32, k: usize| {
        let mut c = Sac::new(Arc::clone(&actor), limit, sampling(seed));
        (0..k).map(|_| c.torque(0.8, -1.0)).collect::<Vec<f64>>()
    };
    assert_eq!(draw(7, 50), draw(7, 50), "same seed, same samples");
    assert_ne!(draw(7, 50), draw(8, 50), "another seed, other samples");
    // the samples' median is tanh(μ)·τmax (tanh is monotonic), their spread is σ's
    let mut det = Sac::new(Arc::clone(&actor), limit, SacSettings::default());
    let mean_tau = det.torque(0.8, -1.0);
    let mut s = draw(1, 4001);
    s.sort_by(f64::total_cmp);
    let h = actor.heads(&[0.8, -1.0]);
    let std = f64::from(h.log_std.unwrap().clamp(-20.0, 2.0).exp());
    assert!(std > 0.01, "a policy with spread to test: σ = {std}");
    let median = s[2000];
    let q16 = s[(0.1587 * 4000.0) as usize];
    let mu = f64::from(h.mu);
    assert!((median - mean_tau).abs() < 0.05 * 1.5, "median {median} vs tanh(μ)·τmax {mean_tau}");
    let expect_q16 = (mu - std).tanh() * 1.5;
    assert!((q16 - expect_q16).abs() < 0.05 * 1.5, "16th percentile {q16} vs tanh(μ − σ)·τmax {expect_q16}");
    assert!(s.iter().all(|t| t.abs() <= 1.5), "within the limit");
}

#[test]
fn a_ddpg_checkpoint_gives_the_reference_controllers_torques_in_both_representations() {
    let golden = std::fs::read_to_string(repo("data/golden/ddpg/forward.csv")).unwrap();
    let a3 = actor("data/golden/ddpg/fixture.safetensors");
    let a2 = actor("data/golden/ddpg/fixture2.safetensors");
    let mut n = 0;
    for line in golden.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let (a, rep) = if v[0] == 3.0 { (&a3, StateRepresentation::Three) } else { (&a2, StateRepresentation::Two) };
        let c = Ddpg::new(Arc::clone(a), TorqueLimit::new(v[3]), rep, false);
        let tau = c.torque(v[1], v[2]);
        assert!((tau - v[4]).abs() <= 1e-5 * v[3], "rep {} θ {} θ̇ {}: {tau} vs numpy's {}", v[0], v[1], v[2], v[4]);
        n += 1;
    }
    assert!(n >= 70, "{n} states");
    let loaded = policy_file::load(&repo("data/golden/ddpg/fixture.safetensors")).unwrap();
    assert_eq!((loaded.algorithm, loaded.state_representation), (Algorithm::Ddpg, Some(3)));
}

/// `pendulum sim` of `preset` (a name or a path) for 10 s on the reference's training pendulum
/// (the built-in profile: m 0.57288, l 0.5, b 0.1; τ ≤ 1.5 N·m, dt 0.01 s), checked to stay
/// within 0.1 rad of the top at under 0.5 rad/s from `hold_from_s` on and within 1.5 N·m
/// throughout; its CSV.
pub fn swings_up_and_holds_the_training_pendulum(preset: &str, hold_from_s: f64) -> String {
    let o =
        pendulum(&["sim", "--controller", preset, "--set", "pendulum.torque_limit_nm=1.5", "--tf", "10", "--out", "-"]);
    assert!(o.status.success(), "{preset}: {}", text(&o));
    let csv = String::from_utf8_lossy(&o.stdout).into_owned();
    let rows: Vec<Vec<f64>> =
        csv.lines().skip(1).map(|l| l.split(',').take(4).map(|c| c.parse().unwrap()).collect()).collect();
    let held = rows.iter().filter(|r| r[0] >= hold_from_s).all(|r| {
        let d = (r[1] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        (d.abs() - std::f64::consts::PI).abs() < 0.1 && r[2].abs() < 0.5
    });
    assert!(held, "{preset}: not at the top from {hold_from_s} s on: {:?}", rows.last());
    assert!(rows.iter().all(|r| r[3].abs() <= 1.5 + 1e-12), "{preset}: the 1.5 N·m bound");
    csv
}

#[test]
fn the_reference_sac_policy_swings_up_and_holds_its_training_pendulum() {
    swings_up_and_holds_the_training_pendulum("sac-reference", 8.0);
}

#[test]
fn bad_models_and_sac_presets_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let e = policy_file::load(&repo("data/funnel/dircol-n60.csv")).unwrap_err().to_string();
    assert!(e.contains("dircol-n60.csv") && e.contains("neither a stable-baselines3 zip nor"), "{e}");
    let write = |name: &str, body: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let model = repo("data/models/sac_model.zip");
    let ddpg = repo("data/golden/ddpg/fixture.safetensors");
    let (m, d) = (model.display(), ddpg.display());
    for (body, needle) in [
        (format!("kind = \"sac\"\nmodel = \"{m}\"\nstate_representation = 4\n"), "'state_representation'"),
        (
            format!("kind = \"sac\"\nmodel = \"{m}\"\nstate_representation = 3\n"),
            "has 2 inputs, but the preset's state_representation is 3",
        ),
        (format!("kind = \"sac\"\nmodel = \"{m}\"\nseed = 3\n"), "'seed' = 3 is used only with deterministic = false"),
        (
            format!("kind = \"sac\"\nmodel = \"{m}\"\ndeterministic = false\nseed = -1\n"),
            "accepted: 0 ≤ x ≤ 4294967295",
        ),
        (
            format!("kind = \"ddpg\"\nmodel = \"{m}\"\nstate_representation = 2\n"),
            "is a SAC model; kind \"ddpg\" needs a DDPG checkpoint",
        ),
        (
            format!("kind = \"sac\"\nmodel = \"{d}\"\nstate_representation = 3\n"),
            "is a DDPG model; use kind = \"ddpg\"",
        ),
        (format!("kind = \"ddpg\"\nmodel = \"{d}\"\nstate_representation = 2\n"), "has 3 inputs"),
        (format!("kind = \"ddpg\"\nmodel = \"{d}\"\ndeterministic = false\n"), "a DDPG policy is deterministic"),
        ("kind = \"sac\"\n".to_string(), "'model'"),
        ("kind = \"sac\"\nmodel = \"missing.zip\"\n".to_string(), "missing.zip"),
    ] {
        let p = write("p.toml", &body);
        let o = pendulum(&["sim", "--controller", p.to_str().unwrap(), "--tf", "0.1"]);
        assert_eq!(o.status.code(), Some(2), "{body}: {}", text(&o));
        assert!(text(&o).contains(needle), "{body}: {}", text(&o));
    }
    // a valid DDPG preset runs, within its limit
    let p = write("ok.toml", &format!("kind = \"ddpg\"\nmodel = \"{d}\"\ntorque_limit_nm = 0.8\n"));
    let o = pendulum(&["sim", "--controller", p.to_str().unwrap(), "--tf", "0.5", "--out", "-"]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = String::from_utf8_lossy(&o.stdout);
    let taus: Vec<f64> = csv.lines().skip(1).map(|l| l.split(',').nth(3).unwrap().parse().unwrap()).collect();
    assert!(taus.len() > 10 && taus.iter().all(|t| t.abs() <= 0.8 + 1e-12) && taus.iter().any(|t| t.abs() > 0.1));
}

#[test]
fn a_sampling_sac_preset_swings_up_reproducibly() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("sac-sampling.toml");
    let m = repo("data/models/sac_model.zip");
    std::fs::write(&p, format!("kind = \"sac\"\nmodel = \"{}\"\ndeterministic = false\nseed = 11\n", m.display()))
        .unwrap();
    // sampling: held from 9 s on (a noisier arrival than the mean's), and the same run twice
    let run = || swings_up_and_holds_the_training_pendulum(p.to_str().unwrap(), 9.0);
    assert_eq!(run(), run(), "a seeded sampling run is reproducible");
}
