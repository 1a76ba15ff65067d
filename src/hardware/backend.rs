//! Opening the profile's real motor: SocketCAN on `motor.interface`, the driver for
//! `motor.model` with the profile's axis direction, CAN id and reply timeout.

use super::driver::CanMotor;
use super::socketcan_bus::SocketCanBus;
use crate::actuator::BusError;
use crate::config::Profile;
use std::time::Duration;

/// The AK80-6 of `profile` over SocketCAN.
pub fn open_can_motor(profile: &Profile) -> Result<CanMotor<SocketCanBus>, BusError> {
    let mut spec = profile
        .motor_spec()
        .ok_or_else(|| BusError::ErrorFrame(format!("unknown motor model '{}'", profile.motor.model)))?
        .clone();
    spec.axis_direction = profile.motor.direction;
    let id = profile.motor.can_id;
    let reply_id = spec.reply_id.frame_id(id);
    let bus = SocketCanBus::open(&profile.motor.interface, &[reply_id, u16::from(id)])?;
    Ok(CanMotor::new(bus, spec, id, Duration::from_secs_f64(profile.safety.reply_timeout_s)))
}
