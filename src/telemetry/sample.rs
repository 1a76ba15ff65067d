//! One tick's sample and the loop statistics: plain `Copy` data the control loop publishes.

use super::session_state::SessionState;
use serde::Serialize;

/// One tick's sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Telemetry {
    /// Tick number (0-based).
    pub tick: u64,
    /// Session time (tick × period), s.
    pub time_s: f64,
    /// Measured position, rad.
    pub pos_rad: f64,
    /// Measured velocity, rad/s.
    pub vel_rad_s: f64,
    /// Measured torque, N·m.
    pub torque_nm: f64,
    /// Desired position of the next command, rad.
    pub des_pos_rad: f64,
    /// Desired velocity of the next command, rad/s.
    pub des_vel_rad_s: f64,
    /// Feed-forward torque of the next command after the clamp, N·m.
    pub des_torque_nm: f64,
    /// kp of the next command.
    pub kp: f64,
    /// kd of the next command.
    pub kd: f64,
    /// Total energy of the measured state, J.
    pub energy_j: f64,
    /// The acting controller (`active()` of the current controller).
    pub controller: &'static str,
    /// Session state after this tick.
    pub state: SessionState,
    /// Whether the motor is enabled after this tick.
    pub motor_enabled: bool,
    /// Consecutive missed replies.
    pub missed_replies: u32,
    /// How late this tick started, s.
    pub period_error_s: f64,
    /// Time spent in the tick body, s.
    pub compute_s: f64,
    /// Motor round trip of this tick's exchange, s.
    pub round_trip_s: f64,
    /// The motor link's counters (all zero for the simulated motor).
    pub link: crate::actuator::LinkStats,
    /// The motor's temperature, °C, where its reply carries it (8-byte replies).
    pub temperature_c: Option<f64>,
    /// The motor's error code, where its reply carries it (8-byte replies).
    pub motor_error_code: Option<u8>,
    /// The controllers' velocity estimate (`[estimation]`; the reply's with `raw`), rad/s.
    pub vel_est_rad_s: f64,
    /// The shadow model's residual θ − θ̂, rad (`runtime::shadow`).
    pub shadow_residual_rad: f64,
    /// Its RMS over the last windows, rad.
    pub shadow_rms_rad: f64,
}

/// Loop statistics: a snapshot published by the loop.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct LoopStats {
    /// Ticks run.
    pub ticks: u64,
    /// Measured tick rate (ticks / wall time), Hz.
    pub rate_hz: f64,
    /// Median start lateness, s.
    pub jitter_p50_s: f64,
    /// 99th percentile start lateness, s.
    pub jitter_p99_s: f64,
    /// Largest start lateness, s.
    pub jitter_max_s: f64,
    /// Median tick body time, s.
    pub compute_p50_s: f64,
    /// 99th percentile tick body time, s.
    pub compute_p99_s: f64,
    /// Largest tick body time, s.
    pub compute_max_s: f64,
    /// Ticks that overran their deadline.
    pub overruns: u64,
    /// Samples the recorder queue could not take.
    pub dropped_samples: u64,
    /// Whether the control thread runs with real-time (SCHED_FIFO) scheduling.
    pub realtime: bool,
    /// The session time at which the pendulum first came within 0.15 rad and 0.05 rad/s of
    /// the top while running (the reference gamepad controller's swing-up time), s.
    pub swingup_time_s: Option<f64>,
}

/// The reference `GamepadController`'s swing-up criterion: |wrap(θ + π)| < 0.15 rad and
/// |θ̇| < 0.05 rad/s.
pub fn is_swung_up(pos_rad: f64, vel_rad_s: f64) -> bool {
    let th = (pos_rad + 2.0 * std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    th.abs() < 0.15 && vel_rad_s.abs() < 0.05
}
