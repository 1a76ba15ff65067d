//! PID tracking of a trajectory with optional feed-forward (reference `PIDController`, `docs/reference.md#pid`).
//!
//! ```text
//! while the trajectory lasts: (θ_d, θ̇_d) = desired point, ff = τ_d if feed_forward else 0
//! afterwards:                 (θ_d, θ̇_d) = last desired point, ff = 0
//! e_k = wrap(θ_d − θ);  τ = ff + Kp·e_k + Ki·Σe·Δt + Kd·(e_k − e_{k−1})/Δt   (D from the 3rd call)
//! ```
//! Δt is the trajectory's row spacing in `rows` playback (the reference), and the time since
//! the previous call in `time` playback. Unlike the reference (which appends every error to a
//! list, so each call gets slower), the integral is a running sum: O(1) per call. No clipping
//! here; the runtime clamps to the torque limit.

use super::playback::{Follower, Playback};
use super::traits::{ControlError, Controller, Measurement, Output, check_measurement, finite_torque};
use crate::plant::{State, wrap_pi};
use crate::traj::Trajectory;
use std::sync::Arc;

/// PID gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    /// Proportional gain, N·m/rad.
    pub kp: f64,
    /// Integral gain, N·m/(rad·s).
    pub ki: f64,
    /// Derivative gain, N·m·s/rad.
    pub kd: f64,
    /// Add the trajectory torque as feed-forward.
    pub feed_forward: bool,
}

/// The PID trajectory follower.
#[derive(Debug, Clone)]
pub struct Pid {
    gains: PidGains,
    follower: Follower,
    playback: Playback,
    traj_dt_s: f64,
    calls: u64,
    err_sum: f64,
    last_err: f64,
    last_time_s: f64,
    last_des: (f64, f64),
}

impl Pid {
    /// Follow `traj` with `gains`.
    pub fn new(traj: Arc<Trajectory>, playback: Playback, gains: PidGains) -> Self {
        let traj_dt_s = traj.dt_s().unwrap_or(0.01);
        let first = traj.row(0);
        Self {
            gains,
            follower: Follower::new(traj, playback),
            playback,
            traj_dt_s,
            calls: 0,
            err_sum: 0.0,
            last_err: 0.0,
            last_time_s: 0.0,
            last_des: (first.pos_rad, first.vel_rad_s),
        }
    }
}

impl Controller for Pid {
    fn name(&self) -> &'static str {
        "pid"
    }
    fn reset(&mut self, _x0: &State) {
        self.follower.reset();
        self.calls = 0;
        self.err_sum = 0.0;
        self.last_err = 0.0;
    }
    fn set_goal(&mut self, _goal: &State) {}
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let ff = match self.follower.next(m.time_s) {
            Some((p, _)) => {
                self.last_des = (p.pos_rad, p.vel_rad_s);
                if self.gains.feed_forward { p.torque_nm } else { 0.0 }
            }
            None => 0.0,
        };
        let dt = match self.playback {
            Playback::Rows => self.traj_dt_s,
            Playback::Time if self.calls == 0 => self.traj_dt_s,
            Playback::Time => (m.time_s - self.last_time_s).max(1e-9),
        };
        let e = wrap_pi(self.last_des.0 - m.pos_rad);
        self.calls += 1;
        self.err_sum += e;
        let g = &self.gains;
        let d = if self.calls > 2 { g.kd * (e - self.last_err) / dt } else { 0.0 };
        self.last_err = e;
        self.last_time_s = m.time_s;
        let tau = ff + g.kp * e + g.ki * self.err_sum * dt + d;
        Ok(Output {
            pos_rad: Some(self.last_des.0),
            vel_rad_s: Some(self.last_des.1),
            torque_nm: Some(finite_torque("pid", tau)?),
        })
    }
}
