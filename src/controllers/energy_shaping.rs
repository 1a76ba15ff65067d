//! Energy-shaping swing-up (reference `EnergyShapingController`, `docs/reference.md#energy-shaping`;
//! Åström & Furuta 2000).
//!
//! ```text
//! E(θ, θ̇) = ½·m·(l·θ̇)² + m·g·l·(1 − cos θ),   E_des = E(goal) = 2·m·g·l for [π, 0]
//! τ = τmax                              if |θ| < 0.05 and |θ̇| < 0.05   (the "kick", raw θ)
//! τ = −k·θ̇·(E − E_des) + b·θ̇            otherwise
//! τ = clip(τ, ±τmax)                   (τmax: the actuator's limit, `actuator::TorqueLimit`)
//! ```
//! The energy uses m·l² and no Coulomb term, as the reference. The kick tests the raw angle,
//! so at θ = 2π there is no kick (reference behaviour, kept).

use super::traits::{ControlError, Controller, Measurement, Output, check_measurement, finite_torque};
use crate::actuator::TorqueLimit;
use crate::plant::{PendulumParams, State, total_energy_j};

/// The energy-shaping controller.
#[derive(Debug, Clone)]
pub struct EnergyShaping {
    params: PendulumParams,
    limit: TorqueLimit,
    k: f64,
    desired_energy_j: f64,
}

impl EnergyShaping {
    /// With energy gain `k` for the controller's model `params` and torque limit `limit`.
    pub fn new(params: PendulumParams, limit: TorqueLimit, k: f64) -> Self {
        let p = PendulumParams { coulomb_nm: 0.0, inertia_kgm2: params.mass_kg * params.length_m.powi(2), ..params };
        Self { params: p, limit, k, desired_energy_j: total_energy_j(&p, &State::UPRIGHT) }
    }

    /// The law, already clipped.
    #[inline]
    pub fn compute(&self, pos_rad: f64, vel_rad_s: f64) -> f64 {
        let tau = if pos_rad.abs() < 0.05 && vel_rad_s.abs() < 0.05 {
            self.limit.nm()
        } else {
            let e = total_energy_j(&self.params, &State::new(pos_rad, vel_rad_s));
            -self.k * vel_rad_s * (e - self.desired_energy_j) + self.params.damping_nms * vel_rad_s
        };
        self.limit.clamp(tau)
    }

    /// The energy the law drives towards, J.
    pub fn desired_energy_j(&self) -> f64 {
        self.desired_energy_j
    }
}

impl Controller for EnergyShaping {
    fn name(&self) -> &'static str {
        "energy_shaping"
    }
    fn reset(&mut self, _x0: &State) {}
    fn set_goal(&mut self, goal: &State) {
        self.desired_energy_j = total_energy_j(&self.params, goal);
    }
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        Ok(Output::torque(finite_torque("energy_shaping", self.compute(m.pos_rad, m.vel_rad_s))?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kicks_at_rest_and_pumps_energy() {
        let c = EnergyShaping::new(PendulumParams::reference_benchmark(), TorqueLimit::new(2.5), 1.0);
        assert_eq!(c.compute(0.0, 0.0), 2.5, "kick");
        assert_eq!(c.compute(2.0 * std::f64::consts::PI, 0.0), 0.0, "no kick at 2π (raw angle)");
        // below the goal energy, torque has the sign of θ̇ (adds energy)
        assert!(c.compute(0.5, 1.0) > 0.0);
        assert!(c.compute(0.5, -1.0) < 0.0);
    }
}
