//! `pendulum train sac|ddpg`: short seeded runs through the CLI (reproducible returns, losses
//! and weights, no NaN, the files written), bad inputs named, and the shipped policies
//! (controllers/sac.toml, controllers/ddpg.toml, trained by `pendulum train`) swinging up and
//! holding the training pendulum.

use crate::repo;
use std::path::Path;
use std::process::{Command, Output};

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).current_dir(repo(".")).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

const TINY: &str = "[pendulum]\ntorque_limit_nm = 1.5\ndamping_nms = 0.1\n[environment]\ndt_s = 0.05\nmax_steps = 48\n\
                    state_representation = 3\nrandom_init = \"everywhere\"\n[agent]\nhidden = 16\nbatch_size = 32\n\
                    learning_starts = 50\n[run]\nsteps = 500\neval_every = 250\neval_episodes = 2\nseed = 3\n";

/// The curve without its wall-clock columns.
fn curve(dir: &Path) -> Vec<String> {
    let t = std::fs::read_to_string(dir.join("curves.csv")).unwrap();
    t.lines().map(|l| l.split(',').take(10).collect::<Vec<_>>().join(",")).collect()
}

#[test]
fn short_seeded_training_runs_are_reproducible_and_write_loadable_policies() {
    let dir = tempfile::tempdir().unwrap();
    for (learner, extra) in [("sac", ""), ("ddpg", "algorithm = \"ddpg\"\n")] {
        let preset = dir.path().join(format!("{learner}.toml"));
        // learning_starts is SAC's: the DDPG preset leaves it out
        let body = if learner == "ddpg" { TINY.replace("learning_starts = 50\n", "") } else { TINY.to_string() };
        std::fs::write(&preset, format!("{extra}{body}")).unwrap();
        let run = |out: &str| {
            let out = dir.path().join(out);
            let o = pendulum(&["train", learner, preset.to_str().unwrap(), "--out", out.to_str().unwrap()]);
            assert!(o.status.success(), "{learner}: {}", text(&o));
            out
        };
        let (a, b) = (run(&format!("{learner}-a")), run(&format!("{learner}-b")));
        let (ca, cb) = (curve(&a), curve(&b));
        assert_eq!(ca, cb, "{learner}: the same seed gives the same curve");
        assert_eq!(ca.len(), 3, "{learner}: header and two evaluations: {ca:?}");
        for row in &ca[1..] {
            assert!(!row.contains("NaN") && !row.contains("inf"), "{learner}: {row}");
        }
        for f in ["best.safetensors", "final.safetensors", "latest.safetensors", "run.toml"] {
            assert!(a.join(f).is_file(), "{learner}: {f}");
        }
        let loaded = pendulum::controllers::policy_file::load(&a.join("final.safetensors")).unwrap();
        assert_eq!(loaded.state_representation, Some(3));
        assert_eq!(loaded.metadata.get("seed").map(String::as_str), Some("3"));
        assert_eq!(
            std::fs::read(a.join("final.safetensors")).unwrap().len(),
            std::fs::read(b.join("final.safetensors")).unwrap().len()
        );
        assert_eq!(
            loaded.mlp,
            pendulum::controllers::policy_file::load(&b.join("final.safetensors")).unwrap().mlp,
            "{learner}: the same weights"
        );
    }
}

#[test]
fn bad_training_inputs_are_named_and_nothing_is_trained() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.toml");
    for (body, args, needle) in [
        ("[agent]\nhidden = 9999\n", vec![], "'agent.hidden' = 9999 is out of range (accepted: 1 ≤ x ≤ 512)"),
        ("[environment]\nreward = \"fun\"\n", vec![], "accepted: continuous, discrete"),
        ("algorithm = \"ddpg\"\n", vec![], "does not match `pendulum train sac`"),
        ("[run]\nsteps = 10\n", vec!["--steps", "0"], "--steps 0"),
        ("[agent]\nactor_learning_rate = 0.1\n", vec![], "is DDPG's"),
    ] {
        std::fs::write(&p, body).unwrap();
        let out = dir.path().join("out");
        let mut a = vec!["train", "sac", p.to_str().unwrap(), "--out", out.to_str().unwrap()];
        a.extend(args);
        let o = pendulum(&a);
        assert_eq!(o.status.code(), Some(2), "{body}: {}", text(&o));
        assert!(text(&o).contains(needle), "{body}: {}", text(&o));
        assert!(!out.join("final.safetensors").exists());
    }
    let o = pendulum(&["train", "sac", "no-such-preset"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("no-such-preset"), "{}", text(&o));
}

#[test]
fn the_shipped_learned_policies_swing_up_and_hold_the_training_pendulum() {
    for preset in ["sac", "ddpg"] {
        crate::sac::swings_up_and_holds_the_training_pendulum(preset, 7.0);
        // the record of the run that made it: the validation criterion passed
        let record = std::fs::read_to_string(repo(&format!("data/models/{preset}/run.toml"))).unwrap();
        assert!(record.lines().any(|l| l.starts_with("passed_at = ") && !l.contains("never")), "{preset}: {record}");
    }
}

#[test]
fn the_curves_stream_to_rerun_and_plot_as_png() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("sac.toml");
    std::fs::write(&preset, TINY).unwrap();
    let (out, rrd) = (dir.path().join("run"), dir.path().join("curves.rrd"));
    let o = pendulum(&[
        "train",
        "sac",
        preset.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--record",
        rrd.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(std::fs::metadata(&rrd).unwrap().len() > 500, "the recording holds the curve");
    let png = dir.path().join("curves.png");
    let o = pendulum(&["plot", "curves", out.join("curves.csv").to_str().unwrap(), "--out", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "step,x\n1,2\n").unwrap();
    let o = pendulum(&["plot", "curves", bad.to_str().unwrap(), "--out", png.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("bad.csv:1: no column 'train_return'"), "{}", text(&o));
    // the real Rerun CLI reads the file back
    if !crate::tools::require(crate::tools::Tool::RerunSdk, "train::the_curves_stream_to_rerun_and_plot_as_png") {
        return;
    }
    let rerun = crate::tools::rerun_python_path().with_file_name("rerun");
    let v = Command::new(&rerun).args(["rrd", "print", rrd.to_str().unwrap()]).output().unwrap();
    assert!(v.status.success(), "rerun rrd print:\n{}", text(&v));
    assert!(String::from_utf8_lossy(&v.stdout).contains("eval/return"), "{}", text(&v));
}
