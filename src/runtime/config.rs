//! The loop's settings, taken from a validated profile.

use crate::actuator::{CommandGains, TorqueEnvelope};
use crate::config::{Profile, SafetyLimits};
use crate::plant::PendulumParams;

/// Below this |θ̇| the pendulum counts as at rest for a reset, rad/s.
pub const DEFAULT_REST_VELOCITY_RAD_S: f64 = 0.05;

/// Everything the control loop needs from the profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SessionConfig {
    /// Loop period, s.
    pub period_s: f64,
    /// The safety envelope.
    pub limits: SafetyLimits,
    /// Motor-side gains and the torque clamp.
    pub gains: CommandGains,
    /// The torque bound every command sent is shaped by (firmware PD + feed-forward).
    pub envelope: TorqueEnvelope,
    /// The pendulum model (for the energy in telemetry).
    pub params: PendulumParams,
    /// A reset needs |θ̇| below this, rad/s.
    pub rest_velocity_rad_s: f64,
    /// Leave the loop after this many ticks (a backstop for batch runs).
    pub max_ticks: Option<u64>,
    /// Ask for SCHED_FIFO scheduling of the control thread.
    pub realtime: bool,
    /// The motor's peak torque (the shadow model's firmware clamp), N·m.
    pub peak_torque_nm: f64,
    /// The controllers' velocity estimate.
    pub estimation: crate::config::Estimation,
}

impl SessionConfig {
    /// The settings of `profile`.
    pub fn from_profile(profile: &Profile) -> Self {
        Self {
            period_s: profile.loop_.period_s(),
            limits: profile.safety,
            gains: CommandGains { kp: profile.motor.kp, kd: profile.motor.kd, torque_limit: profile.torque_limit },
            envelope: profile.torque_envelope(),
            params: profile.pendulum,
            rest_velocity_rad_s: DEFAULT_REST_VELOCITY_RAD_S,
            max_ticks: None,
            realtime: profile.loop_.realtime,
            peak_torque_nm: profile.motor_spec().map_or(profile.torque_limit.nm(), |s| s.peak_torque_nm),
            estimation: profile.estimation,
        }
    }

    /// The tick count of `duration_s` at this rate (rounded).
    pub fn ticks_for(&self, duration_s: f64) -> u64 {
        (duration_s / self.period_s).round() as u64
    }
}
