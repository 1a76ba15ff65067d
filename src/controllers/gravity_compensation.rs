//! Gravity compensation (reference `GravityCompController`, `docs/reference.md#gravity-compensation`):
//! `τ = m·g·l·sin θ` — the pendulum feels weightless and stays where it is released
//! (up to friction). Like the reference, it outputs desired position and velocity 0 (not
//! "absent"), so motor-side kp/kd from the profile apply on hardware (0 in shipped profiles).

use super::traits::{ControlError, Controller, Measurement, Output, check_measurement, finite_torque};
use crate::plant::{PendulumParams, State};

/// The gravity-compensation controller.
#[derive(Debug, Clone)]
pub struct GravityCompensation {
    mgl: f64,
}

impl GravityCompensation {
    /// For the controller's model `params`.
    pub fn new(params: &PendulumParams) -> Self {
        Self { mgl: params.mgl() }
    }
}

impl Controller for GravityCompensation {
    fn name(&self) -> &'static str {
        "gravity_compensation"
    }
    fn reset(&mut self, _x0: &State) {}
    fn set_goal(&mut self, _goal: &State) {}
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let tau = finite_torque("gravity_compensation", self.mgl * m.pos_rad.sin())?;
        Ok(Output { pos_rad: Some(0.0), vel_rad_s: Some(0.0), torque_nm: Some(tau) })
    }
}
