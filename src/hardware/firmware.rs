//! The MIT firmware law, the one every simulated motor uses (the runtime's simulated motor
//! and the AK80-6 emulator behind the CAN codec).
//!
//! ```text
//! τ(t) = clamp(kp·(p_des − p(t)) + kd·(v_des − v(t)) + τ_ff, ±τ_peak)     in motor mode, else 0
//! ```
//! Ben Katz's firmware evaluates this in its current loop (tens of kHz), i.e. continuously
//! against the moving state, not once per command; so the law is re-evaluated at every stage
//! of the integrator, in substeps of at most [`MAX_SUBSTEP_S`]. A held-per-substep torque would
//! under-report what a stiff PD does between two commands — exactly what the torque bound
//! (`crate::actuator::bound`) must be checked against. The plant is driven with its own clip
//! removed: the only clamp is the motor's peak torque `±τ_peak`, where the drive saturates
//! (`docs/reference.md#can-protocol`).

use crate::actuator::MotorCommand;
use crate::plant::{PendulumParams, Scheme, State, rhs};
use std::cell::Cell;

/// The longest integration substep, s.
pub const MAX_SUBSTEP_S: f64 = 1e-3;

/// What one advance did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advanced {
    /// The state at the end.
    pub x: State,
    /// Largest |τ| the firmware applied at any evaluation, N·m.
    pub peak_abs_torque_nm: f64,
}

/// The actuator: a plant driven through the firmware law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Firmware {
    plant: PendulumParams,
    peak_nm: f64,
    integrator: Scheme,
}

impl Firmware {
    /// `plant` driven by a motor that saturates at `±peak_nm`.
    pub fn new(plant: PendulumParams, peak_nm: f64, integrator: Scheme) -> Self {
        Self { plant, peak_nm, integrator }
    }

    /// The torque applied at `(pos_rad, vel_rad_s)` (motor frame) under `cmd` (`None`: not in
    /// motor mode).
    #[inline]
    pub fn torque_nm(&self, cmd: Option<&MotorCommand>, pos_rad: f64, vel_rad_s: f64) -> f64 {
        cmd.map_or(0.0, |c| c.law_torque_nm(pos_rad, vel_rad_s).clamp(-self.peak_nm, self.peak_nm))
    }

    /// Advance `x` by `dt_s` under `cmd`, plus an external torque `ext_nm` (a kick), in at least
    /// `min_substeps` substeps of at most [`MAX_SUBSTEP_S`]. `pos_offset_rad` is subtracted from
    /// the plant angle to get the motor's position (its zero).
    pub fn advance(
        &self,
        x: &State,
        cmd: Option<&MotorCommand>,
        pos_offset_rad: f64,
        ext_nm: f64,
        dt_s: f64,
        min_substeps: u32,
    ) -> Advanced {
        if dt_s.is_nan() || dt_s <= 0.0 {
            return Advanced { x: *x, peak_abs_torque_nm: 0.0 };
        }
        let n = ((dt_s / MAX_SUBSTEP_S).ceil() as u64).max(u64::from(min_substeps.max(1)));
        let h = dt_s / n as f64;
        let peak = Cell::new(0.0f64);
        let mut x = *x;
        for _ in 0..n {
            let f = |s: &State| {
                let tau = self.torque_nm(cmd, s.theta_rad - pos_offset_rad, s.omega_rad_s);
                peak.set(peak.get().max(tau.abs()));
                rhs(&self.plant, s, tau + ext_nm)
            };
            x = self.integrator.step_with(f, &x, h);
        }
        Advanced { x, peak_abs_torque_nm: peak.get() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plant() -> PendulumParams {
        PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None)
    }

    #[test]
    fn the_plant_clip_is_not_a_hidden_second_clamp() {
        let fw = Firmware::new(plant(), 12.0, Scheme::Rk4);
        let cmd = MotorCommand::torque(5.0);
        let a = fw.advance(&State::DOWN, Some(&cmd), 0.0, 0.0, 0.005, 1);
        assert_eq!(a.peak_abs_torque_nm, 5.0, "5 N·m applied although the plant's limit is 2.5");
        assert_eq!(fw.torque_nm(Some(&MotorCommand::torque(50.0)), 0.0, 0.0), 12.0, "the firmware clamp");
        assert_eq!(fw.torque_nm(None, 0.0, 0.0), 0.0);
    }

    #[test]
    fn the_law_acts_on_the_moving_state() {
        // kd-only at 20 rad/s: −kd·v is re-evaluated as the pendulum brakes.
        let fw = Firmware::new(plant(), 12.0, Scheme::Rk4);
        let cmd = MotorCommand { kd: 0.5, ..MotorCommand::ZERO };
        let a = fw.advance(&State::new(0.0, 20.0), Some(&cmd), 0.0, 0.0, 0.005, 1);
        assert!((a.peak_abs_torque_nm - 10.0).abs() < 1e-9, "{}", a.peak_abs_torque_nm);
        assert!(a.x.omega_rad_s < 20.0);
    }
}
