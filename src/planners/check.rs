//! Limit checks and open-loop replay of a planned trajectory.
//!
//! [`check_limits`] compares a trajectory with the profile's torque limit
//! (`pendulum.torque_limit_nm`) and velocity envelope (`safety.max_velocity_rad_s`): a plan
//! that fails it must not be handed to a controller on hardware. [`replay_open_loop`] plays
//! the torque column through the simulator's RK4 (zero-order hold at each row's step) from the
//! first row's state, to show how far the plan is from what the plant really does.

use crate::plant::{PendulumParams, Scheme, State};
use crate::traj::Trajectory;
use serde::Serialize;

/// Slack for rounding when comparing with a limit.
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// The result of checking a trajectory against the limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LimitCheck {
    /// Both limits hold on every row.
    pub within_limits: bool,
    /// Largest |torque|, N·m.
    pub max_abs_torque_nm: f64,
    /// Largest |velocity|, rad/s.
    pub max_abs_vel_rad_s: f64,
    /// The torque limit checked against, N·m.
    pub torque_limit_nm: f64,
    /// The velocity limit checked against, rad/s.
    pub velocity_limit_rad_s: f64,
}

/// Check `traj` against a torque and a velocity limit.
pub fn check_limits(traj: &Trajectory, torque_limit_nm: f64, velocity_limit_rad_s: f64) -> LimitCheck {
    let max_abs_torque_nm = traj.max_abs_torque_nm();
    let max_abs_vel_rad_s = traj.max_abs_vel_rad_s();
    LimitCheck {
        within_limits: max_abs_torque_nm <= torque_limit_nm + LIMIT_TOLERANCE
            && max_abs_vel_rad_s <= velocity_limit_rad_s + LIMIT_TOLERANCE,
        max_abs_torque_nm,
        max_abs_vel_rad_s,
        torque_limit_nm,
        velocity_limit_rad_s,
    }
}

/// Simulate the torque column open loop with RK4 (each row's torque held until the next row)
/// on `params`, from the first row's state; returns the state at the last row's time.
pub fn replay_open_loop(params: &PendulumParams, traj: &Trajectory) -> State {
    let first = traj.row(0);
    let mut x = State::new(first.pos_rad, first.vel_rad_s);
    let t = traj.time_s();
    for k in 0..traj.len() - 1 {
        x = Scheme::Rk4.step(params, &x, traj.torque_nm()[k], t[k + 1] - t[k]);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_torque_and_velocity() {
        let t = Trajectory::new(vec![0.0, 1.0], vec![0.0, 1.0], vec![0.0, 3.0], vec![2.0, -2.5]).unwrap();
        assert!(check_limits(&t, 2.5, 3.0).within_limits);
        assert!(!check_limits(&t, 2.4, 3.0).within_limits);
        let c = check_limits(&t, 2.5, 2.9);
        assert!(!c.within_limits);
        assert_eq!((c.max_abs_torque_nm, c.max_abs_vel_rad_s), (2.5, 3.0));
    }

    #[test]
    fn replay_of_a_free_fall_matches_the_simulator() {
        let p = PendulumParams::reference_benchmark();
        let mut x = State::new(1.0, 0.0);
        let (mut pos, mut vel) = (vec![x.theta_rad], vec![0.0]);
        for _ in 0..10 {
            x = Scheme::Rk4.step(&p, &x, 0.0, 0.01);
            pos.push(x.theta_rad);
            vel.push(x.omega_rad_s);
        }
        let t = Trajectory::new((0..11).map(|k| k as f64 * 0.01).collect(), pos, vel, vec![0.0; 11]).unwrap();
        assert_eq!(replay_open_loop(&p, &t), x);
    }
}
