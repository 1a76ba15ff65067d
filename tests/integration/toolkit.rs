//! Against the unmodified reference toolkit: the goldens of `data/golden/toolkit/` (written by
//! its own code, `generate.py`) for the simulator, every model-based controller's first calls
//! at twenty states, the LQR gains and the iLQR-MPC in both of the reference's solvers.
//! (The benchmark's criteria at seed 0 are in `analysis.rs`, the iLQR's iterations in
//! `golden.rs`.) TVLQR is not compared call by call: this project's TVLQR deliberately
//! differs (its goal LQR and terminal cost are the controller's own model at the top, not
//! drake's default pendulum at the bottom; `docs/controllers.md#tvlqr`).

use crate::repo;
use pendulum::actuator::TorqueLimit;
use pendulum::controllers::energy_shaping::EnergyShaping;
use pendulum::controllers::energy_shaping_lqr::EnergyShapingLqr;
use pendulum::controllers::gravity_compensation::GravityCompensation;
use pendulum::controllers::ilqr_mpc::{IlqrMpc, IlqrMpcSettings};
use pendulum::controllers::lqr::{Lqr, LqrWeights};
use pendulum::controllers::open_loop::OpenLoop;
use pendulum::controllers::open_loop_lqr::OpenLoopLqr;
use pendulum::controllers::pid::{Pid, PidGains};
use pendulum::controllers::playback::Playback;
use pendulum::controllers::{ControlError, Controller, Measurement, Output};
use pendulum::planners::ilqr::ValueUpdate;
use pendulum::plant::{PendulumParams, ReferencePlant, Scheme, State};
use pendulum::sim::{NoHooks, SimSpec, simulate};
use std::collections::HashMap;
use std::sync::Arc;

/// A golden CSV as rows of column → text.
fn rows(file: &str) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(repo(&format!("data/golden/toolkit/{file}"))).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    lines.map(|l| header.iter().cloned().zip(l.split(',').map(str::to_string)).collect()).collect()
}

fn num(r: &HashMap<String, String>, col: &str) -> f64 {
    r[col].parse().unwrap_or_else(|_| panic!("{col} = {}", r[col]))
}

/// `None` for the reference's Python `None`.
fn opt(r: &HashMap<String, String>, col: &str) -> Option<f64> {
    (r[col] != "None").then(|| num(r, col))
}

fn params(m: f64, l: f64, b: f64, g: f64) -> PendulumParams {
    PendulumParams::new(m, l, b, 0.0, g, None)
}

fn ilqr_trajectory() -> Arc<pendulum::traj::Trajectory> {
    Arc::new(pendulum::traj::read_csv(repo("data/reference/trajectories/ilqr.csv")).unwrap())
}

/// Call `c` with every row's measurement in order (calls absent from the file, e.g. the
/// open loop's 20–994, are made with the reference's state sequence `STATES[k mod 20]` and
/// time k·dt) and compare the outputs with `tol`.
fn compare(file: &str, c: &mut dyn Controller, tol: f64, compare_pd: bool) {
    let golden = rows(file);
    let by_call: HashMap<usize, &HashMap<String, String>> =
        golden.iter().map(|r| (r["call"].parse::<usize>().unwrap(), r)).collect();
    let last = *by_call.keys().max().unwrap();
    let states: Vec<(f64, f64)> =
        (0..20).map(|k| (num(by_call[&k], "meas_pos_rad"), num(by_call[&k], "meas_vel_rad_per_s"))).collect();
    let dt = num(by_call[&1], "meas_time_s");
    c.set_goal(&State::UPRIGHT);
    for k in 0..=last {
        let (pos, vel) = states[k % 20];
        let m = Measurement { pos_rad: pos, vel_rad_s: vel, torque_nm: 0.0, time_s: k as f64 * dt };
        let out: Result<Output, ControlError> = c.control(&m);
        let Some(r) = by_call.get(&k) else { continue };
        let out = out.unwrap_or_else(|e| panic!("{file} call {k}: {e}"));
        let want = opt(r, "des_tau_Nm");
        match (out.torque_nm, want) {
            (Some(a), Some(b)) => assert!((a - b).abs() <= tol, "{file} call {k} (θ {pos}, θ̇ {vel}): τ {a} vs {b}"),
            (None, None) => {}
            (a, b) => panic!("{file} call {k} (θ {pos}, θ̇ {vel}): τ {a:?} vs {b:?}"),
        }
        if compare_pd {
            for (got, col) in [(out.pos_rad, "des_pos_rad"), (out.vel_rad_s, "des_vel_rad_per_s")] {
                match (got, opt(r, col)) {
                    (Some(a), Some(b)) => assert!((a - b).abs() <= tol, "{file} call {k}: {col} {a} vs {b}"),
                    (None, None) => {}
                    (a, b) => panic!("{file} call {k}: {col} {a:?} vs {b:?}"),
                }
            }
        }
    }
}

#[test]
fn the_simulator_matches_the_reference_simulator() {
    let plant = ReferencePlant::new(PendulumParams::new(0.57288, 0.5, 0.10, 0.05, 9.81, None), 2.5);
    struct Ask(f64);
    impl Controller for Ask {
        fn name(&self) -> &'static str {
            "ask"
        }
        fn reset(&mut self, _: &State) {}
        fn set_goal(&mut self, _: &State) {}
        fn control(&mut self, _: &Measurement) -> Result<Output, ControlError> {
            Ok(Output::torque(self.0))
        }
    }
    for (file, scheme, ask) in [
        ("sim_free_euler.csv", Scheme::Euler, 0.0),
        ("sim_free_rk4.csv", Scheme::Rk4, 0.0),
        ("sim_clipped_5Nm_rk4.csv", Scheme::Rk4, 5.0),
    ] {
        let spec = SimSpec { t0_s: 0.0, tf_s: 5.0, dt_s: 0.01, integrator: scheme };
        let r = simulate(&plant, State::new(1.0, 0.0), &spec, &mut Ask(ask), &mut NoHooks).unwrap();
        let golden = rows(file);
        assert_eq!(r.len(), golden.len(), "{file}: steps");
        for (k, g) in golden.iter().enumerate() {
            assert_eq!(r.time_s[k], num(g, "time_s"), "{file} step {k}: accumulated time, bit for bit");
            assert!((r.states[k].theta_rad - num(g, "pos_rad")).abs() < 1e-12, "{file} step {k}: θ");
            assert!((r.states[k].omega_rad_s - num(g, "vel_rad_per_s")).abs() < 1e-12, "{file} step {k}: θ̇");
            assert_eq!(r.torque_nm[k], num(g, "tau_cmd_Nm"), "{file} step {k}: the commanded torque is recorded");
        }
    }
}

#[test]
fn the_model_based_controllers_match_the_reference_call_by_call() {
    let tl = TorqueLimit::new;
    let lqr = |p: PendulumParams, limit: f64| Lqr::new(p, tl(limit), LqrWeights::default()).unwrap();
    compare(
        "controller_energy_shaping.csv",
        &mut EnergyShaping::new(params(0.57288, 0.5, 0.15, 9.81), tl(2.0), 1.0),
        1e-12,
        true,
    );
    compare("controller_lqr.csv", &mut lqr(params(0.57288, 0.5, 0.15, 9.81), 2.0), 1e-9, true);
    let es = EnergyShaping::new(params(0.57288, 0.5, 0.10, 9.81), tl(1.5), 1.0);
    compare(
        "controller_energy_shaping_lqr.csv",
        &mut EnergyShapingLqr::new(es, lqr(params(0.57288, 0.5, 0.10, 9.81), 1.5)),
        1e-9,
        true,
    );
    // the reference returns the integer 0 for des_pos/des_vel of gravity compensation (pure
    // torque control here): only τ is compared
    compare(
        "controller_gravity_compensation.csv",
        &mut GravityCompensation::new(&params(0.546, 0.4, 0.0, 9.81)),
        1e-12,
        false,
    );
    compare("controller_open_loop.csv", &mut OpenLoop::new(ilqr_trajectory(), Playback::Rows), 0.0, true);
    let gains = PidGains { kp: 1.0, ki: 1.0, kd: 1.0, feed_forward: true };
    compare("controller_pid.csv", &mut Pid::new(ilqr_trajectory(), Playback::Rows, gains), 1e-12, true);
    let ol = OpenLoop::new(ilqr_trajectory(), Playback::Rows);
    compare(
        "controller_open_loop_lqr.csv",
        &mut OpenLoopLqr::new(ol, lqr(params(0.57288, 0.5, 0.10, 9.81), 2.5)),
        1e-9,
        true,
    );
}

#[test]
fn the_lqr_gains_match_scipys_riccati_solution() {
    for r in rows("controller_lqr_gains.csv") {
        let b = if r["controller"] == "lqr" { 0.15 } else { 0.10 };
        let c = Lqr::new(params(0.57288, 0.5, b, 9.81), TorqueLimit::new(2.0), LqrWeights::default()).unwrap();
        let (k, s) = (c.k(), c.s());
        for (got, col) in [
            (k[0], "K_pos_Nm_per_rad"),
            (k[1], "K_vel_Nm_s_per_rad"),
            (s[(0, 0)], "S_00"),
            (s[(0, 1)], "S_01"),
            (s[(1, 1)], "S_11"),
        ] {
            assert!((got - num(&r, col)).abs() < 1e-9, "{} {col}: {got} vs {}", r["controller"], num(&r, col));
        }
    }
}

#[test]
fn the_ilqr_mpc_matches_both_reference_solvers() {
    for (file, update) in
        [("controller_ilqr_mpc_sympy.csv", ValueUpdate::Sympy), ("controller_ilqr_mpc_drake.csv", ValueUpdate::Drake)]
    {
        let s = IlqrMpcSettings {
            value_update: update,
            init_seed: Some(0),
            bounded: false,
            break_cost_redu: 0.1,
            ..IlqrMpcSettings::reference_benchmark()
        };
        let mut c = IlqrMpc::new(&params(0.57288, 0.5, 0.15, 9.81), TorqueLimit::new(2.0), s).unwrap();
        c.set_goal(&State::UPRIGHT);
        c.reset(&State::DOWN);
        compare(file, &mut c, 1e-9, true);
    }
}
