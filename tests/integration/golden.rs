//! Golden runs computed with a transcription of the reference simulator (data/golden/).

use crate::repo;
use pendulum::config::Profile;
use pendulum::controllers::build_controller;
use pendulum::plant::{PendulumParams, ReferencePlant, Scheme, State};
use pendulum::sim::{NoHooks, SimSpec, simulate};
use pendulum::traj::read_csv;

fn check(file: &str, plant: PendulumParams, x0: State, controller: &str, integrator: Scheme) {
    let golden = read_csv(repo(&format!("data/golden/{file}"))).unwrap();
    let profile = Profile::builtin_sim(&[]).unwrap();
    let (mut c, _) = build_controller(controller, &profile).unwrap();
    let spec = SimSpec { t0_s: 0.0, tf_s: 5.0, dt_s: 0.01, integrator };
    let plant = ReferencePlant::new(plant, 2.5);
    let r = simulate(&plant, x0, &spec, c.as_mut(), &mut NoHooks).unwrap();
    assert_eq!(r.len(), golden.len(), "{file}: step count");
    for (k, g) in golden.iter().enumerate() {
        assert!((r.time_s[k] - g.time_s).abs() < 1e-12, "{file} row {k} time");
        assert!(
            (r.states[k].theta_rad - g.pos_rad).abs() < 1e-12,
            "{file} row {k}: θ {} vs {}",
            r.states[k].theta_rad,
            g.pos_rad
        );
        assert!((r.states[k].omega_rad_s - g.vel_rad_s).abs() < 1e-12, "{file} row {k}: θ̇");
        assert!((r.torque_nm[k] - g.torque_nm).abs() < 1e-12, "{file} row {k}: τ");
    }
}

#[test]
fn free_fall_matches_the_reference_simulator() {
    let plant = PendulumParams::new(0.57288, 0.5, 0.10, 0.05, 9.81, None);
    check("free_fall_rk4.csv", plant, State::new(1.0, 0.0), "none", Scheme::Rk4);
    check("free_fall_euler.csv", plant, State::new(1.0, 0.0), "none", Scheme::Euler);
}

#[test]
fn gravity_compensation_matches_the_reference_simulator() {
    let plant = PendulumParams::new(0.57288, 0.5, 0.10, 0.0, 9.81, None);
    check("gravity_compensation_rk4.csv", plant, State::new(1.0, 0.5), "gravity-compensation", Scheme::Rk4);
}

/// One column of a golden CSV of the unmodified reference toolkit (`data/golden/toolkit/`).
fn toolkit_column(file: &str, column: &str) -> Vec<Option<f64>> {
    let text = std::fs::read_to_string(repo(&format!("data/golden/toolkit/{file}"))).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == column).unwrap_or_else(|| panic!("{file}: no column {column}"));
    lines.map(|l| l.split(',').nth(i).and_then(|v| v.parse().ok())).collect()
}

/// The iLQR of `pendulum plan ilqr-n1000 --set pendulum.damping_nms=0.15 --set plan.f_cv=1
/// --set plan.derivatives="reference" --set plan.line_search=false` (plus `value_update`).
fn reference_ilqr(value_update: &str) -> pendulum::planners::Plan {
    use pendulum::planners::preset::PlanPreset;
    let profile = Profile::builtin_sim(&["pendulum.damping_nms=0.15".parse().unwrap()]).unwrap();
    let sets: Vec<pendulum::config::Override> = [
        "plan.f_cv=1",
        "plan.derivatives=\"reference\"",
        "plan.line_search=false",
        &format!("plan.value_update=\"{value_update}\""),
    ]
    .iter()
    .map(|s| s.parse().unwrap())
    .collect();
    let preset = PlanPreset::load(&repo("planners/ilqr-n1000.toml"), &sets).unwrap();
    preset.planner(&profile.pendulum, profile.torque_limit).unwrap().plan(&mut |_| {}).unwrap()
}

/// iLQR in reference mode equals the reference's sympy solver, and with
/// `value_update = "drake"` its drake solver, in cost after every iteration (N 1000,
/// 100 iterations, b 0.15, f_cv 1, the same randn·1e-4 initial guess from seed 0).
#[test]
fn ilqr_reference_modes_equal_the_reference_solvers_at_every_iteration() {
    for (variant, update) in [("sympy", "sympy"), ("drake", "drake")] {
        let file = format!("ilqr_{variant}_iterations.csv");
        let golden = toolkit_column(&file, "cost");
        let plan = reference_ilqr(update);
        assert_eq!(plan.trace.len() + 1, golden.len(), "{variant}: iteration count (row 0 is the initial cost)");
        let (mut worst, mut worst_abs): (f64, f64) = (0.0, 0.0);
        for (r, g) in plan.trace.iter().zip(&golden[1..]) {
            let g = g.unwrap();
            let err = (r.cost - g).abs() / g.abs().max(1.0);
            worst = worst.max(err);
            worst_abs = worst_abs.max((r.cost - g).abs());
            assert!(
                (r.cost - g).abs() <= 1e-10,
                "{variant} iteration {}: cost {} vs the reference's {g}",
                r.iteration,
                r.cost
            );
        }
        let regu = toolkit_column(&file, "regu_out");
        for (r, g) in plan.trace.iter().zip(&regu[1..]) {
            assert!((r.regularization - g.unwrap()).abs() <= 1e-12, "{variant} iteration {}: μ", r.iteration);
        }
        eprintln!(
            "{variant}: final cost {} (reference {}), worst difference {worst:.1e} relative, {worst_abs:.1e} absolute",
            plan.cost,
            golden.last().unwrap().unwrap()
        );
    }
}

/// The reference's initial guess `np.random.seed(0); np.random.randn(N − 1)·1e-4`, bit for bit.
#[test]
fn the_ilqr_initial_guess_is_numpys_randn() {
    let golden = toolkit_column("ilqr_sympy_trajectory.csv", "u_init_Nm");
    let mut rng = pendulum::rng::Mt19937::new(0);
    let ours: Vec<f64> = (0..golden.len() - 1).map(|_| rng.randn() * 0.0001).collect();
    for (k, (a, g)) in ours.iter().zip(&golden).enumerate() {
        assert_eq!(Some(*a), *g, "u_init[{k}]");
    }
}
