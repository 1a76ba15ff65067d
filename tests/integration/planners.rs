//! Planners end to end: every shipped planner preset swings the built-in sim pendulum
//! (m 0.57288, l 0.5, b 0.1, τmax 2.5) from [0, 0] to [π, 0] within 0.05 rad / 0.1 rad/s,
//! respects the torque limit, replays open loop with RK4, and is followed by TVLQR to the top;
//! the iLQR-MPC swings up and holds; bad presets are rejected with file:line:field.

use pendulum::config::{Override, Profile, SourceText};
use pendulum::controllers::build_controller;
use pendulum::controllers::tvlqr::{Tvlqr, TvlqrWeights};
use pendulum::planners::preset::PlanPreset;
use pendulum::planners::{Plan, check_limits, replay_open_loop};
use pendulum::plant::{Scheme, State, wrap_pi};
use pendulum::sim::{NoHooks, SimSpec, simulate};
use std::f64::consts::PI;
use std::sync::Arc;

fn plan(preset: &str, sets: &[&str]) -> (Profile, PlanPreset, Plan) {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let overrides: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    let preset = PlanPreset::load(&crate::repo(&format!("planners/{preset}.toml")), &overrides).unwrap();
    let plan = preset.planner(&profile.pendulum, profile.torque_limit).unwrap().plan(&mut |_| {}).unwrap();
    (profile, preset, plan)
}

fn errors(th: f64, om: f64) -> (f64, f64) {
    (wrap_pi(th - PI).abs(), om.abs())
}

/// Plan, check the final state, the limits and the RK4 replay; returns the replay error.
fn check(preset: &str, sets: &[&str]) -> (Profile, Plan, (f64, f64)) {
    let (profile, p, plan) = plan(preset, sets);
    let (th, om) = plan.trajectory.final_state();
    let (e_th, e_om) = errors(th, om);
    assert!(e_th < 0.05 && e_om < 0.1, "{preset}: plan ends at [{th}, {om}]");
    let tl = p.torque_limit_nm.unwrap_or(profile.torque_limit.nm());
    assert!(
        plan.trajectory.max_abs_torque_nm() <= tl + 1e-9,
        "{preset}: max |τ| {}",
        plan.trajectory.max_abs_torque_nm()
    );
    let limits = check_limits(&plan.trajectory, profile.torque_limit.nm(), profile.safety.max_velocity_rad_s);
    assert!(limits.within_limits, "{preset}: {limits:?}");
    let x = replay_open_loop(&profile.pendulum, &plan.trajectory);
    let replay = errors(x.theta_rad, x.omega_rad_s);
    eprintln!("{preset}: plan error [{e_th:.2e}, {e_om:.2e}], RK4 replay error [{:.2e}, {:.2e}]", replay.0, replay.1);
    (profile, plan, replay)
}

/// TVLQR along the plan, then the goal LQR: at the top 5 s after the plan ends, and stays.
fn tvlqr_follows(profile: &Profile, plan: &Plan, name: &str) {
    let traj = Arc::new(plan.trajectory.clone());
    let w = TvlqrWeights { q_diag: [10.0, 1.0], r: 2.0, qf_diag: None };
    let mut c = Tvlqr::new(profile.pendulum, profile.torque_limit, traj.clone(), w).unwrap();
    let spec = SimSpec { t0_s: 0.0, tf_s: traj.end_time_s() + 5.0, dt_s: 0.01, integrator: Scheme::Rk4 };
    let r = simulate(&profile.reference_plant(), State::DOWN, &spec, &mut c, &mut NoHooks).unwrap();
    let n = r.len();
    for x in &r.states[n - 100..] {
        let (e_th, e_om) = errors(x.theta_rad, x.omega_rad_s);
        assert!(e_th < 0.05 && e_om < 0.1, "{name}: TVLQR does not hold the top: {x:?}");
    }
    assert!(r.max_abs_torque_nm() <= profile.torque_limit.nm() + 1e-12);
}

#[test]
fn ilqr_two_state_swings_up_replays_and_is_followed() {
    let (profile, plan, replay) = check("ilqr-swingup", &[]);
    assert!(replay.0 < 0.05 && replay.1 < 0.1, "same model and integrator: {replay:?}");
    assert!(plan.cost_trace().windows(2).all(|w| w[1] <= w[0]), "the cost never increases");
    assert_eq!(plan.regularization_trace().len(), plan.iterations);
    tvlqr_follows(&profile, &plan, "ilqr-swingup");
}

#[test]
fn ilqr_three_state_swings_up() {
    let (profile, plan, replay) = check("ilqr3-swingup", &[]);
    assert!(replay.0 < 0.05 && replay.1 < 0.1, "{replay:?}");
    tvlqr_follows(&profile, &plan, "ilqr3-swingup");
}

#[test]
fn ilqr_reference_settings_reproduce_the_reference_result() {
    // derivatives "reference", full steps, f_cv 1: the reference's N = 300 example ends at
    // [3.138122, 0.532481] with cost 0.389342 (drake) / 0.390331 (sympy)
    let sets = ["plan.derivatives=\"reference\"", "plan.line_search=false", "plan.f_cv=1.0"];
    let (_, _, plan) = plan("ilqr-swingup", &sets);
    let (th, om) = plan.trajectory.final_state();
    assert!((th - 3.138122).abs() < 1e-3 && (om - 0.532481).abs() < 5e-3, "[{th}, {om}]");
    assert!((plan.cost - 0.3896).abs() < 2e-3, "{}", plan.cost);
}

#[test]
fn box_fddp_swings_up_within_its_bound_and_is_followed() {
    let (profile, plan, replay) = check("boxfddp-swingup", &[]);
    // planned with Crocoddyl's semi-implicit Euler: the RK4 replay drifts near the unstable top
    assert!(replay.0 < 0.1 && replay.1 < 0.3, "{replay:?}");
    tvlqr_follows(&profile, &plan, "boxfddp-swingup");
    let (_, _, replay) = check("boxfddp-swingup", &["plan.integrator=\"rk4\""]);
    assert!(replay.0 < 0.05 && replay.1 < 0.1, "planned with RK4: {replay:?}");
    let (_, tight, _) = check("boxfddp-swingup", &["plan.integrator=\"rk4\"", "plan.torque_limit_nm=1.5"]);
    assert!(tight.trajectory.max_abs_torque_nm() > 1.5 - 1e-9, "the bound is active");
}

#[test]
fn dircol_swings_up_and_is_followed() {
    let (profile, plan, replay) = check("dircol-swingup", &[]);
    assert!(plan.converged, "{}", plan.info.status);
    assert!(replay.0 < 0.1 && replay.1 < 0.3, "FOH input replayed as ZOH at 0.01 s: {replay:?}");
    tvlqr_follows(&profile, &plan, "dircol-swingup");
}

#[test]
fn ilqr_mpc_swings_up_and_holds_with_the_benchmark_parameters() {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let (mut c, _) = build_controller("ilqr-mpc", &profile).unwrap();
    let spec = SimSpec { t0_s: 0.0, tf_s: 10.0, dt_s: 0.02, integrator: Scheme::Rk4 };
    let r = simulate(&profile.reference_plant(), State::DOWN, &spec, c.as_mut(), &mut NoHooks).unwrap();
    let near = |x: &State| errors(x.theta_rad, x.omega_rad_s).0 < 0.1 && x.omega_rad_s.abs() < 0.1;
    let first = r.states.iter().position(near).expect("reaches the top");
    assert!(r.time_s[first] < 5.0, "up at {} s", r.time_s[first]);
    assert!(r.states[first..].iter().all(near), "holds until 10 s");
    assert!(r.max_abs_torque_nm() <= 2.5);
}

#[test]
fn every_shipped_planner_preset_loads() {
    let profile = Profile::builtin_sim(&[]).unwrap();
    for e in std::fs::read_dir(crate::repo("planners")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let preset = PlanPreset::load(&p, &[]).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            preset.planner(&profile.pendulum, profile.torque_limit).unwrap();
        }
    }
}

#[test]
fn bad_planner_presets_name_file_line_and_field() {
    for (file, needle) in [
        ("unknown_key.toml", "unknown_key.toml:5:1: unknown field `f_cpp`"),
        ("key_of_other_kind.toml", "key_of_other_kind.toml:4:12: 'max_dt_s' = … is not used by kind 'ilqr'"),
        ("unknown_kind.toml", "unknown_kind.toml:1:8: 'kind' = \"shooting\" is not a planner kind"),
        ("n_out_of_range.toml", "n_out_of_range.toml:2:5: 'n' = 1 is out of range (accepted: 3 ≤ x ≤ 2000)"),
        ("missing_dt.toml", "missing_dt.toml: missing required field 'dt_s'"),
        ("max_below_min.toml", "max_below_min.toml:4:12: 'max_dt_s' = 0.1 is below 'min_dt_s' = 0.2"),
        ("bad_integrator.toml", "bad_integrator.toml:4:14: 'integrator' = \"midpoint\" is not an integration scheme"),
        ("negative_weight.toml", "negative_weight.toml:4:18: 'final_cost_pos' = -1.0 is out of range"),
    ] {
        let path = crate::repo(&format!("tests/invalid_planners/{file}"));
        let e = PlanPreset::load(&path, &[]).unwrap_err().to_string();
        assert!(e.contains(needle), "{file}: {e}");
    }
    let src = SourceText::inline("p.toml", "kind = \"ilqr\"\nn = 300\ndt_s = 0.01\n");
    let e = PlanPreset::from_source(&src, "p.toml".as_ref(), &["plan.n=1".parse().unwrap()]).unwrap_err().to_string();
    assert!(e.starts_with("--set plan.n=1: 'n' = 1 is out of range"), "{e}");
}

#[test]
fn dircol_solves_n100_where_snopt_fails() {
    let (profile, plan, _) = check("dircol-n100", &[]);
    assert!(plan.converged, "{}", plan.info.status);
    tvlqr_follows(&profile, &plan, "dircol-n100");
}

#[test]
fn plan_cli_writes_csv_and_json_and_rejects_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, json) = (dir.path().join("p.csv"), dir.path().join("p.json"));
    let run = |args: &[&str]| std::process::Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap();
    let o = run(&["plan", "boxfddp-swingup", "-q", "-o", csv.to_str().unwrap(), "--json", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let traj = pendulum::traj::read_csv(&csv).unwrap();
    assert_eq!(traj.len(), 301);
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in [
        "within_limits",
        "max_abs_torque_nm",
        "max_abs_vel_rad_s",
        "final_state",
        "cost",
        "iterations",
        "solve_time_s",
        "converged",
    ] {
        assert!(v.get(key).is_some(), "{key} missing: {v}");
    }
    assert_eq!(v["kind"], "fddp");
    assert_eq!(v["within_limits"], true);
    let o = run(&["plan", "boxfddp-swingup", "--set", "plan.n=0", "-o", csv.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--set plan.n=0: 'n' = 0 is out of range"));
    let o = run(&["plan", "no-such-preset"]);
    assert_eq!(o.status.code(), Some(2));
    // a torque limit the profile cannot give is bad input too
    let o = run(&["plan", "boxfddp-swingup", "--set", "plan.torque_limit_nm=3.0", "-o", csv.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Started cold from the straight line with zero torque (as Drake's example starts), direct
/// collocation still converges for N = 20, 50 and 100 (Drake/SNOPT fails at 100), and at N = 20
/// lands on the example's T = 3.8 s.
#[test]
fn dircol_converges_from_a_cold_start() {
    use pendulum::config::Override;
    use pendulum::planners::preset::PlanPreset;
    let profile = pendulum::config::Profile::builtin_sim(&[]).unwrap();
    for n in [20, 50, 100] {
        let sets: Vec<Override> =
            [format!("plan.n={n}"), "plan.warm_start=false".into()].iter().map(|s| s.parse().unwrap()).collect();
        let preset = PlanPreset::load(&crate::repo("planners/dircol-swingup.toml"), &sets).unwrap();
        let plan = preset.planner(&profile.pendulum, profile.torque_limit).unwrap().plan(&mut |_| {}).unwrap();
        assert!(plan.converged, "N {n}: {}", plan.info.status);
        let t = plan.trajectory.time_s();
        if n == 20 {
            assert!((t[t.len() - 1] - 3.8).abs() < 0.01, "T = {}", t[t.len() - 1]);
        }
    }
}
