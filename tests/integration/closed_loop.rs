//! Closed-loop behaviour of the controllers in the reference benchmark setup
//! (`docs/reference.md#benchmark-setup`:
//! m 0.57288, l 0.5, b 0.10, τmax 2.5, dt 0.01, RK4) — the built-in sim profile.

use pendulum::config::Profile;
use pendulum::controllers::build_controller;
use pendulum::plant::{Scheme, State, wrap_pi};
use pendulum::sim::{NoHooks, SimResult, SimSpec, simulate};
use pendulum::traj::read_csv;
use std::f64::consts::PI;

fn run(controller: &str, x0: State, tf: f64) -> SimResult {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let (mut c, _) = build_controller(controller, &profile).unwrap();
    let spec = SimSpec { t0_s: 0.0, tf_s: tf, dt_s: 0.01, integrator: Scheme::Rk4 };
    simulate(&profile.reference_plant(), x0, &spec, c.as_mut(), &mut NoHooks).unwrap()
}

fn near_top(x: &State, pos: f64, vel: f64) -> bool {
    wrap_pi(x.theta_rad - PI).abs() < pos && x.omega_rad_s.abs() < vel
}

#[test]
fn energy_shaping_lqr_swings_up_and_stays() {
    let r = run("energy-shaping-lqr", State::DOWN, 10.0);
    let first = r.states.iter().position(|x| near_top(x, 0.1, 0.1)).expect("reaches the top");
    let t_up = r.time_s[first];
    assert!(t_up < 5.0, "swing-up at {t_up} s");
    assert!(r.states[first..].iter().all(|x| near_top(x, 0.1, 0.1)), "stays within 0.1 rad / 0.1 rad/s until 10 s");
    assert!(r.torque_nm.iter().all(|t| t.abs() <= 2.5 + 1e-12), "never commands beyond the limit");
}

#[test]
fn lqr_holds_from_point_two_off_the_top() {
    for sign in [-1.0, 1.0] {
        let r = run("lqr", State::new(PI + sign * 0.2, 0.0), 5.0);
        assert!(r.torque_nm.iter().all(|t| t.abs() <= 2.5));
        let fin = r.final_state();
        assert!(near_top(&fin, 1e-4, 1e-4), "{fin:?}");
    }
}

#[test]
fn tvlqr_tracks_the_reference_trajectories_and_holds() {
    // The ddp trajectory was planned by Crocoddyl on a URDF whose joint inertia is 2·m·l²
    // (`docs/reference.md#fddp`), so it is not a solution of this plant: TVLQR deviates more but still arrives.
    for (preset, file, tol) in
        [("tvlqr", "ilqr", 0.1), ("tvlqr-dircol", "direct_collocation", 0.1), ("tvlqr-ddp", "ddp", 0.6)]
    {
        let traj = read_csv(crate::repo(&format!("data/reference/trajectories/{file}.csv"))).unwrap();
        let tf = traj.end_time_s() + 5.0;
        let r = run(preset, State::DOWN, tf);
        let mut max_err: f64 = 0.0;
        for (t, x) in r.time_s.iter().zip(&r.states) {
            if *t <= traj.end_time_s() {
                max_err = max_err.max(wrap_pi(x.theta_rad - traj.sample(*t).pos_rad).abs());
            }
        }
        assert!(max_err < tol, "{preset}: max tracking error {max_err} rad");
        let n = r.len();
        let last_second = &r.states[n - 100..];
        assert!(last_second.iter().all(|x| near_top(x, 0.01, 0.01)), "{preset} holds the top: {:?}", r.final_state());
    }
}

#[test]
fn gravity_compensation_keeps_a_released_pendulum_still() {
    let r = run("gravity-compensation", State::new(1.0, 0.0), 5.0);
    assert!(r.states.iter().all(|x| x.omega_rad_s.abs() < 0.01), "|θ̇| < 0.01 rad/s for 5 s");
    assert!((r.final_state().theta_rad - 1.0).abs() < 1e-3);
}

#[test]
fn pid_follows_the_trajectory() {
    let traj = read_csv(crate::repo("data/reference/trajectories/ilqr.csv")).unwrap();
    let r = run("pid", State::DOWN, traj.end_time_s());
    let mut max_err: f64 = 0.0;
    for (t, x) in r.time_s.iter().zip(&r.states) {
        max_err = max_err.max(wrap_pi(x.theta_rad - traj.sample(*t).pos_rad).abs());
    }
    assert!(max_err < 0.1, "max tracking error {max_err} rad");
    // without feedback (open loop) the same trajectory drifts further
    let open = run("open-loop", State::DOWN, traj.end_time_s());
    assert!(open.final_state().theta_rad > 3.0, "the nominal torques alone reach the top region");
}

#[test]
fn combined_switches_to_lqr_and_holds() {
    let r = run("tvlqr-lqr", State::DOWN, 15.0);
    assert!(near_top(&r.final_state(), 1e-3, 1e-3), "{:?}", r.final_state());
}

#[test]
fn dfki_bench_profile_cannot_swing_up_in_simulation() {
    // b 0.35 with a 1.0 N·m limit: the viscous loss exceeds the available torque (docs/controllers.md)
    let profile = Profile::load(&crate::repo("profiles/dfki-bench.toml"), &[]).unwrap();
    let (mut c, _) = build_controller("energy-shaping-lqr", &profile).unwrap();
    let spec = SimSpec { t0_s: 0.0, tf_s: 20.0, dt_s: 0.005, integrator: Scheme::Rk4 };
    let r = simulate(&profile.reference_plant(), State::DOWN, &spec, c.as_mut(), &mut NoHooks).unwrap();
    assert!(!r.states.iter().any(|x| near_top(x, 0.1, 0.1)));
    let max_angle = r.states.iter().map(|x| wrap_pi(x.theta_rad).abs()).fold(0.0, f64::max);
    assert!(max_angle < 1.0, "stalls well below the top: {max_angle} rad");
}

/// iLQR-MPC swings up and holds with the benchmark parameters, in the reference's and in the
/// consistent-derivatives mode.
#[test]
fn ilqr_mpc_swings_up_and_holds_with_the_benchmark_parameters() {
    use pendulum::actuator::TorqueLimit;
    use pendulum::controllers::Controller;
    use pendulum::controllers::ilqr_mpc::{IlqrMpc, IlqrMpcSettings};
    use pendulum::planners::ilqr::Derivatives;
    use pendulum::plant::{ReferencePlant, Scheme, State, wrap_pi};
    use pendulum::sim::{NoHooks, SimSpec, simulate};
    use std::f64::consts::PI;
    let p = ReferencePlant::reference_benchmark();
    for (name, s) in [
        ("reference", IlqrMpcSettings::reference_benchmark()),
        (
            "consistent",
            IlqrMpcSettings {
                derivatives: Derivatives::Consistent,
                line_search: true,
                ..IlqrMpcSettings::reference_benchmark()
            },
        ),
    ] {
        let mut c = IlqrMpc::new(&p.params, TorqueLimit::new(p.torque_limit_nm), s).unwrap();
        c.set_goal(&State::UPRIGHT);
        let spec = SimSpec { t0_s: 0.0, tf_s: 10.0, dt_s: 0.02, integrator: Scheme::Rk4 };
        let r = simulate(&p, State::DOWN, &spec, &mut c, &mut NoHooks).unwrap();
        let near = |x: &State| wrap_pi(x.theta_rad - PI).abs() < 0.1 && x.omega_rad_s.abs() < 0.1;
        let first = r.states.iter().position(near).expect("reaches the top");
        assert!(r.time_s[first] < 5.0, "{name}: up at {} s", r.time_s[first]);
        assert!(r.states[first..].iter().all(near), "{name}: holds");
        assert!(r.max_abs_torque_nm() <= 2.5);
    }
}

/// The RoA-gated hand-over: energy shaping hands over to LQR only inside 0.8·ρ of the LQR's
/// estimated region of attraction (`pendulum roa`), and the swing-up balances.
#[test]
fn the_roa_gated_hand_over_happens_inside_the_ellipse_and_balances() {
    use pendulum::controllers::build_controller;
    use pendulum::controllers::lqr::{Lqr, LqrWeights};
    use pendulum::plant::{Scheme, State, wrap_pi};
    use pendulum::sim::{NoHooks, SimSpec, simulate};
    use std::f64::consts::PI;
    let profile = pendulum::config::Profile::builtin_sim(&[]).unwrap();
    let (mut c, _) = build_controller("energy-shaping-roa-lqr", &profile).unwrap();
    let spec = SimSpec { t0_s: 0.0, tf_s: 12.0, dt_s: 0.005, integrator: Scheme::Rk4 };
    let r = simulate(&profile.reference_plant(), State::DOWN, &spec, c.as_mut(), &mut NoHooks).unwrap();
    let s = Lqr::new(profile.pendulum, profile.torque_limit, LqrWeights::default()).unwrap().s();
    let v = |x: &State| {
        let d = [wrap_pi(x.theta_rad - PI), x.omega_rad_s];
        s[(0, 0)] * d[0] * d[0] + 2.0 * s[(0, 1)] * d[0] * d[1] + s[(1, 1)] * d[1] * d[1]
    };
    let fin = r.final_state();
    assert!(wrap_pi(fin.theta_rad - PI).abs() < 0.05 && fin.omega_rad_s.abs() < 0.1, "balanced: {fin:?}");
    // energy shaping's torque is ±τmax or the energy law; the LQR's is small near the top: the
    // first sample where the commanded torque follows -K·x̄ is the hand-over
    let k = Lqr::new(profile.pendulum, profile.torque_limit, LqrWeights::default()).unwrap().k();
    // the torque of step i is computed from the state before it (x0, then states[i − 1]); the
    // first step whose torque is the LQR's law is the hand-over, and it is inside 0.8·ρ
    let before = |i: usize| if i == 0 { State::DOWN } else { r.states[i - 1] };
    let lqr_law = |x: &State| (-(k[0] * wrap_pi(x.theta_rad - PI) + k[1] * x.omega_rad_s)).clamp(-2.5, 2.5);
    // (an unsaturated match: energy shaping also commands ±τmax)
    let first = (0..r.len())
        .find(|&i| lqr_law(&before(i)).abs() < 2.4 && (r.torque_nm[i] - lqr_law(&before(i))).abs() < 1e-9)
        .expect("a hand-over");
    assert!(v(&before(first)) <= 0.8 * 3.6054486251495943 + 1e-9, "inside the ellipse: V = {}", v(&before(first)));
    assert!(
        v(&before(first)) > 0.5,
        "not long after it entered (energy shaping carried it in): V = {}",
        v(&before(first))
    );
}

#[test]
fn an_inside_roa_switch_needs_its_rho_and_an_lqr_second_part() {
    let dir = tempfile::tempdir().unwrap();
    let profile = pendulum::config::Profile::builtin_sim(&[]).unwrap();
    let write = |name: &str, body: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let no_rho = write(
        "a.toml",
        "kind = \"combined\"\nfirst = \"energy-shaping\"\nsecond = \"lqr-clipped\"\n[switch]\nwhen = \"inside_roa\"\n",
    );
    let e = pendulum::controllers::build_controller(no_rho.to_str().unwrap(), &profile).err().unwrap().to_string();
    assert!(e.contains("switch.rho"), "{e}");
    let not_lqr = write(
        "b.toml",
        "kind = \"combined\"\nfirst = \"lqr\"\nsecond = \"energy-shaping\"\n[switch]\nwhen = \"inside_roa\"\nrho = 1.0\n",
    );
    let e = pendulum::controllers::build_controller(not_lqr.to_str().unwrap(), &profile).err().unwrap().to_string();
    assert!(e.contains("needs an lqr second part"), "{e}");
    let bad_factor = write(
        "c.toml",
        "kind = \"combined\"\nfirst = \"lqr\"\nsecond = \"lqr-clipped\"\n[switch]\nwhen = \"inside_roa\"\nrho = 1.0\nrho_factor = 1.5\n",
    );
    let e = pendulum::controllers::build_controller(bad_factor.to_str().unwrap(), &profile).err().unwrap().to_string();
    assert!(e.contains("switch.rho_factor") && e.contains("1.5"), "{e}");
}
