//! One MIT-mode command in physical units.

/// An MIT-mode command in physical units (host frame, before the axis sign).
///
/// The firmware applies `τ = kp·(p_des − p) + kd·(v_des − v) + τ_ff` continuously until the
/// next command arrives (`docs/reference.md#can-protocol`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotorCommand {
    /// Desired position, rad.
    pub pos_rad: f64,
    /// Desired velocity, rad/s.
    pub vel_rad_s: f64,
    /// Position gain, N·m/rad.
    pub kp: f64,
    /// Velocity gain, N·m·s/rad.
    pub kd: f64,
    /// Feed-forward torque, N·m.
    pub torque_nm: f64,
}

impl MotorCommand {
    /// All five fields zero: encodes to the protocol's zero command.
    pub const ZERO: Self = Self { pos_rad: 0.0, vel_rad_s: 0.0, kp: 0.0, kd: 0.0, torque_nm: 0.0 };

    /// Pure feed-forward torque, no gains.
    pub fn torque(torque_nm: f64) -> Self {
        Self { torque_nm, ..Self::ZERO }
    }

    /// The torque the firmware's law gives at `(pos_rad, vel_rad_s)`, before its clamp.
    #[inline]
    pub fn law_torque_nm(&self, pos_rad: f64, vel_rad_s: f64) -> f64 {
        self.kp * (self.pos_rad - pos_rad) + self.kd * (self.vel_rad_s - vel_rad_s) + self.torque_nm
    }
}
