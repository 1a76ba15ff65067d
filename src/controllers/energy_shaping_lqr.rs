//! Energy shaping with LQR stabilisation (reference `EnergyShapingAndLQRController`,
//! `docs/reference.md#energy-shaping-and-lqr`).
//!
//! ```text
//! u = LQR(θ, θ̇)             (None iff |−K·δ + sign(θ̇)·F_c| > τmax, or δᵀSδ > ρ)
//! u is Some → LQR acts, otherwise energy shaping acts   (stateless: re-decided every call)
//! ```
//! The swing-up time (first entry into |wrap(θ+π)| < 0.2, |θ̇| < 0.1) is stored as a plain
//! number; the reference stores a reference to the simulator's clock, which then reports the
//! final time instead.

use super::energy_shaping::EnergyShaping;
use super::lqr::Lqr;
use super::traits::{ControlError, Controller, Measurement, Output, check_measurement, finite_torque};
use crate::plant::{State, wrap_pi};

/// Energy shaping until the LQR can act.
#[derive(Debug, Clone)]
pub struct EnergyShapingLqr {
    energy: EnergyShaping,
    lqr: Lqr,
    lqr_active: bool,
    swingup_time_s: Option<f64>,
}

impl EnergyShapingLqr {
    /// Combine the two laws.
    pub fn new(energy: EnergyShaping, lqr: Lqr) -> Self {
        Self { energy, lqr, lqr_active: false, swingup_time_s: None }
    }

    /// When the pendulum first came near the top, s.
    pub fn swingup_time_s(&self) -> Option<f64> {
        self.swingup_time_s
    }
}

impl Controller for EnergyShapingLqr {
    fn name(&self) -> &'static str {
        "energy_shaping_lqr"
    }
    fn reset(&mut self, _x0: &State) {
        self.swingup_time_s = None;
        self.lqr_active = false;
    }
    fn set_goal(&mut self, goal: &State) {
        self.energy.set_goal(goal);
        self.lqr.set_goal(goal);
    }
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        if self.swingup_time_s.is_none()
            && wrap_pi(m.pos_rad + std::f64::consts::PI).abs() < 0.2
            && m.vel_rad_s.abs() < 0.1
        {
            self.swingup_time_s = Some(m.time_s);
        }
        let (tau, lqr) = match self.lqr.compute(m.pos_rad, m.vel_rad_s) {
            Some(u) => (u, true),
            None => (self.energy.compute(m.pos_rad, m.vel_rad_s), false),
        };
        self.lqr_active = lqr;
        Ok(Output::torque(finite_torque("energy_shaping_lqr", tau)?))
    }
    fn active(&self) -> &'static str {
        if self.lqr_active { "lqr" } else { "energy_shaping" }
    }
}
