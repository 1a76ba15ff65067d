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
