//! The one clamp: a controller's output becomes a motor command here, for the control loop and
//! for the offline replay alike.
//!
//! `None` position/velocity zero kp/kd (as the reference motor loop does), `None` torque is 0,
//! NaN/inf anywhere is refused, and the feed-forward torque is clamped to the torque limit.
//! What the firmware's PD adds is bounded afterwards by [`super::TorqueEnvelope::shape`].

use super::{MotorCommand, TorqueLimit};

/// Motor-side gains used for controllers that ask for a position or velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandGains {
    /// kp, N·m/rad.
    pub kp: f64,
    /// kd, N·m·s/rad.
    pub kd: f64,
    /// The torque limit the feed-forward is clamped to.
    pub torque_limit: TorqueLimit,
}

/// A controller output with NaN or ±inf in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the controller's output is not finite")]
pub struct NonFinite;

/// Turn a controller output (desired position, velocity, torque; each optional) into a clamped
/// motor command.
pub fn command_from_output(
    pos_rad: Option<f64>,
    vel_rad_s: Option<f64>,
    torque_nm: Option<f64>,
    g: &CommandGains,
) -> Result<MotorCommand, NonFinite> {
    let finite = |v: Option<f64>| v.is_none_or(f64::is_finite);
    if !(finite(pos_rad) && finite(vel_rad_s) && finite(torque_nm)) {
        return Err(NonFinite);
    }
    let (pos_rad, kp) = pos_rad.map_or((0.0, 0.0), |p| (p, g.kp));
    let (vel_rad_s, kd) = vel_rad_s.map_or((0.0, 0.0), |v| (v, g.kd));
    let torque_nm = g.torque_limit.clamp(torque_nm.unwrap_or(0.0));
    Ok(MotorCommand { pos_rad, vel_rad_s, kp, kd, torque_nm })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_become_clamped_commands() {
        let g = CommandGains { kp: 3.0, kd: 0.2, torque_limit: TorqueLimit::new(2.5) };
        let c = command_from_output(None, None, Some(9.0), &g).unwrap();
        assert_eq!(c, MotorCommand { torque_nm: 2.5, ..MotorCommand::ZERO });
        assert_eq!(
            command_from_output(Some(1.0), None, None, &g).unwrap(),
            MotorCommand { pos_rad: 1.0, kp: 3.0, ..MotorCommand::ZERO }
        );
        assert_eq!(command_from_output(None, None, Some(f64::NAN), &g), Err(NonFinite));
        assert_eq!(command_from_output(None, Some(f64::INFINITY), None, &g), Err(NonFinite));
    }
}
