//! TVLQR funnels (`pendulum funnel`): the reference's probabilistic method on the funnel
//! example's nominal (controllers/tvlqr-dircol-n60.toml), the funnel CSV in the reference's
//! format read back, S(t₀) against the reference's own TVLQR on the same nominal
//! (data/golden/funnel/reference_tvlqr_s.json), the verification, and bad inputs.

use crate::repo;
use serde_json::Value;
use std::process::{Command, Output};

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

const EXAMPLE: [&str; 5] =
    ["tvlqr-dircol-n60", "--set", "pendulum.damping_nms=0.15", "--set", "pendulum.torque_limit_nm=2"];

fn funnel_json(extra: &[&str]) -> Value {
    let mut args = vec!["funnel"];
    args.extend_from_slice(&EXAMPLE);
    if !extra.contains(&"--rho-final") {
        args.extend_from_slice(&["--rho-final", "sampling"]); // runs without the SDP solver
    }
    args.extend_from_slice(&["--json", "-"]);
    args.extend_from_slice(extra);
    let o = pendulum(&args);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// C's `%.18e` as the reference's `saveFunnel` writes it.
fn is_c_exp18(cell: &str) -> bool {
    let (mant, exp) = cell.split_once('e').unwrap_or(("", ""));
    let mant = mant.strip_prefix('-').unwrap_or(mant);
    let digits = mant.split_once('.').map(|(a, b)| a.len() == 1 && b.len() == 18).unwrap_or(false);
    digits && (exp.starts_with('+') || exp.starts_with('-')) && exp.len() == 3
}

#[test]
fn the_funnel_csv_is_the_references_format_and_matches_the_json() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("Probfunnel0.05-60.csv");
    let j = funnel_json(&["--out", csv.to_str().unwrap()]);
    assert_eq!(j["knots"], 60);
    let rho = floats(&j["rho"]);
    assert_eq!(rho.len(), 60);
    assert_eq!(rho[59], j["rho_final"].as_f64().unwrap(), "the last knot holds ρ_f");
    assert!(rho.iter().all(|r| *r > 0.0 && *r <= 1000.0), "{rho:?}");
    let body = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = body.lines().collect();
    assert_eq!(lines[0], "rho,S_t");
    assert_eq!(lines.len(), 6);
    for (i, line) in lines[1..].iter().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 60, "row {i}");
        assert!(cells.iter().all(|c| is_c_exp18(c)), "row {i}: {line}");
        let vals: Vec<f64> = cells.iter().map(|c| c.parse().unwrap()).collect();
        let want: Vec<f64> = if i == 0 {
            rho.clone()
        } else {
            j["S"].as_array().unwrap().iter().map(|s| s[i - 1].as_f64().unwrap()).collect()
        };
        // %.18e keeps every bit of a double.
        assert_eq!(vals, want, "row {i}");
    }
    // The same seed gives the same funnel; another seed another one.
    assert_eq!(funnel_json(&[])["rho"], j["rho"]);
    assert_ne!(funnel_json(&["--seed", "1"])["rho"], j["rho"]);
}

#[test]
fn s_along_the_funnel_is_the_references_tvlqr() {
    let j = funnel_json(&["--simulations", "1"]);
    let golden: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("data/golden/funnel/reference_tvlqr_s.json")).unwrap())
            .unwrap();
    // Measured: ≤ 1e-3 relative over the first 40 knots (4.9e-5 at t₀); towards the end ours
    // departs on purpose (Q_f = S of the goal LQR; the reference's comes from the bottom).
    for k in 0..40 {
        let (ours, theirs) = (floats(&j["S"][k]), floats(&golden["S"][k]));
        for (a, b) in ours.iter().zip(&theirs) {
            assert!((a - b).abs() <= 1e-3 * b.abs().max(0.1), "knot {k}: {ours:?} vs {theirs:?}");
        }
    }
    let last = floats(&j["S"][59]);
    assert!((last[0] - floats(&golden["Qf"])[0]).abs() > 1.0, "our Q_f is the top LQR's: {last:?}");
}

#[test]
fn more_simulations_shrink_the_funnel_until_its_starts_hold() {
    // The probabilistic funnel is only as good as its samples: with 100 per knot a third of
    // the starts at knot 0 leave it (measured 33/50 stay); with 1000 it is 50× smaller and all hold.
    let coarse = funnel_json(&["--verify", "30", "--verify-knots", "0"]);
    let fine = funnel_json(&["--simulations", "1000", "--verify", "30", "--verify-knots", "0,20,40"]);
    let (r0c, r0f) = (floats(&coarse["rho"])[0], floats(&fine["rho"])[0]);
    assert!(r0f < r0c * 0.2, "ρ₀ {r0f} (1000) vs {r0c} (100)");
    for v in fine["verify"].as_array().unwrap() {
        assert!(v["stayed_fraction"].as_f64().unwrap() >= 0.95, "{v}");
        assert!(v["reached_fraction"].as_f64().unwrap() >= 0.95, "{v}");
    }
    assert!(coarse["verify"][0]["stayed_fraction"].as_f64().unwrap() < 1.0, "{}", coarse["verify"]);
}

#[test]
fn funnel_bad_inputs_are_named() {
    let check = |args: &[&str], needle: &str| {
        let o = pendulum(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(needle), "{args:?}: {}", text(&o));
    };
    check(&["funnel", "lqr"], "accepted: a 'tvlqr' preset");
    check(&["funnel", "tvlqr-dircol-n60", "--knots", "1"], "at least 2 knots");
    check(&["funnel", "tvlqr-dircol-n60", "--rho-final=-1"], "accepted: a number > 0");
    check(&["funnel", "tvlqr-dircol-n60", "--rho-final", "abc"], "'sampling' or 'sos-equality'");
    check(&["funnel", "tvlqr-dircol-n60", "--simulations", "0"], "must be ≥ 1");
    check(&["funnel", "tvlqr-dircol-n60", "--verify", "5", "--verify-knots", "60"], "accepted: 0 ≤ k < 60");
    // A trajectory of one row cannot make a funnel.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("one.csv"), "time,pos,vel,torque\n0,0,0,0\n").unwrap();
    let preset = dir.path().join("one.toml");
    std::fs::write(&preset, "kind = \"tvlqr\"\ntrajectory = \"one.csv\"\n").unwrap();
    let o = pendulum(&["funnel", preset.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

#[test]
fn the_probabilistic_funnel_is_the_references_up_to_its_q_f() {
    // data/golden/funnel/reference_probabilistic.json: the reference's TVprobRhoComputation on
    // the same nominal, np.random.seed(0), 100 simulations, ρ_f from its SOSequalityConstrained.
    let golden: Value = serde_json::from_str(
        &std::fs::read_to_string(repo("data/golden/funnel/reference_probabilistic.json")).unwrap(),
    )
    .unwrap();
    let rho_f = golden["rho_final"].as_f64().unwrap().to_string();
    let ours = floats(&funnel_json(&["--rho-final", &rho_f])["rho"]);
    let theirs = floats(&golden["rho"]);
    // The same samples, the same simulations, the same decisions: equal to ~1e-15 over knots
    // 0–53 (measured). The last knots differ because S(t) near the end does (our Q_f is the
    // goal LQR's S, the reference's the bottom's): not compared.
    for k in 0..=53 {
        assert!((ours[k] - theirs[k]).abs() <= 1e-9 * theirs[k], "knot {k}: {} vs {}", ours[k], theirs[k]);
    }
    assert_eq!(ours[59], theirs[59]);
}

#[test]
fn the_funnel_plot_is_written_and_a_preset_names_its_bad_funnel_file() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("funnel.png");
    let mut args = vec!["funnel"];
    args.extend_from_slice(&EXAMPLE);
    args.extend_from_slice(&["--rho-final", "sampling", "--simulations", "5", "--plot", png.to_str().unwrap()]);
    let o = pendulum(&args);
    assert!(o.status.success(), "{}", text(&o));
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000, "{} bytes", bytes.len());
    // A tvlqr preset's `funnel` file is read when the preset is built; a bad one is named.
    std::fs::write(dir.path().join("bad.csv"), "rho,S_t\n1,2\n1,x\n").unwrap();
    let nominal = repo("data/funnel/dircol-n60.csv");
    let preset = dir.path().join("with-funnel.toml");
    std::fs::write(
        &preset,
        format!("kind = \"tvlqr\"\ntrajectory = \"{}\"\nfunnel = \"bad.csv\"\n", nominal.display()),
    )
    .unwrap();
    let o = pendulum(&["sim", "--controller", preset.to_str().unwrap(), "--tf", "1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("bad.csv: line 3, column 2: 'x'"), "{}", text(&o));
}

#[test]
fn a_stored_funnel_is_verified_as_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("f.csv");
    let made = funnel_json(&["--simulations", "300", "--out", csv.to_str().unwrap()]);
    let mut args = vec!["funnel"];
    args.extend_from_slice(&EXAMPLE);
    args.extend_from_slice(&["--from", csv.to_str().unwrap(), "--verify", "20", "--verify-knots", "40", "--json", "-"]);
    let o = pendulum(&args);
    assert!(o.status.success(), "{}", text(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["method"], "stored");
    assert_eq!(j["rho"], made["rho"]);
    assert_eq!(j["S"], made["S"]);
    for (a, b) in floats(&j["time_s"]).iter().zip(floats(&made["time_s"])) {
        assert!((a - b).abs() < 1e-12, "60 knots over the 60-row nominal are its rows: {a} vs {b}");
    }
    assert_eq!(j["verify"][0]["knot"], 40);
    // The bundled preset's own funnel (1000 simulations) holds where it was verified.
    let mut args = vec!["funnel"];
    args.extend_from_slice(&EXAMPLE);
    let bundled = repo("data/funnel/tvlqr-dircol-n60-funnel.csv");
    args.extend_from_slice(&["--from", bundled.to_str().unwrap(), "--verify", "50", "--json", "-"]);
    let o = pendulum(&args);
    assert!(o.status.success(), "{}", text(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    for v in j["verify"].as_array().unwrap() {
        assert!(v["reached_fraction"].as_f64().unwrap() >= 0.95, "{v}");
    }
    // --from takes the funnel as it is; a bad file names its line and column.
    let o = pendulum(&["funnel", "tvlqr-dircol-n60", "--from", csv.to_str().unwrap(), "--knots", "10"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--from takes the funnel as stored"), "{}", text(&o));
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "rho,S_t\n1,2\n1,x\n").unwrap();
    let o = pendulum(&["funnel", "tvlqr-dircol-n60", "--from", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("line 3, column 2: 'x'"), "{}", text(&o));
}

#[test]
fn the_sos_funnel_certifies_knots_whose_starts_hold() {
    if !crate::tools::require(crate::tools::Tool::Sos, "the_sos_funnel_certifies_knots_whose_starts_hold") {
        return;
    }
    // The reference's 60 knots (1372 SDPs: 19 s in a release build, about a minute here).
    // Coarser knots certify less: the constraints hold at the knots' instants only, with
    // Ṡ and ρ̇ as finite differences (12 knots: 18/20 starts at knot 0 reach the goal).
    // ρ_f as the reference's example takes it (its SOSequalityConstrained of the top LQR).
    let golden: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("data/golden/funnel/reference_sos.json")).unwrap()).unwrap();
    let rho_f = golden["rho_final"].as_f64().unwrap().to_string();
    let j = funnel_json(&["--method", "sos", "--rho-final", &rho_f, "--verify", "20"]);
    assert_eq!(j["method"], "sos");
    assert_eq!(j["knots"], 60);
    let rho = floats(&j["rho"]);
    assert_eq!(rho[59], j["rho_final"].as_f64().unwrap());
    assert!(rho.iter().all(|r| *r > 0.0), "{rho:?}");
    assert!(j["passes"].as_u64().unwrap() >= 1 && j["sdps"].as_u64().unwrap() >= 118, "{j}");
    assert_eq!(j["failed_rho_steps"], 0, "{j}");
    // The reference's own TVsosRhoComputation on this nominal (data/golden/funnel/
    // reference_sos.json; drake + CSDP, 165 s): measured +1.8 % at knots 0–30, where S(t) is
    // the same; towards the end S differs (our Q_f), and so does ρ (−13 … +16 %).
    let theirs = floats(&golden["rho"]);
    for k in 0..=30 {
        let r = rho[k] / theirs[k];
        assert!((0.95..1.05).contains(&r), "knot {k}: {} vs the reference's {}", rho[k], theirs[k]);
    }
    for v in j["verify"].as_array().unwrap() {
        assert!(v["reached_fraction"].as_f64().unwrap() >= 0.95, "{v}");
    }
    // The reference's coefficient dropping is a setting; bad settings are named.
    let o = pendulum(&["funnel", "tvlqr-dircol-n60", "--method", "sos", "--simulations", "10"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--simulations applies to --method probabilistic only"), "{}", text(&o));
    let o = pendulum(&["funnel", "tvlqr-dircol-n60", "--method", "sos", "--drop-small-coefficients=-1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("accepted: a number ≥ 0"), "{}", text(&o));
}
