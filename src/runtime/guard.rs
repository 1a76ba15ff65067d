//! The predictive guard: before a command is sent, the profile's pendulum under the firmware's
//! MIT law (`hardware::firmware`) is rolled forward from the measured state with that command
//! held — its feed-forward fixed, its PD terms acting on the predicted state — over
//! `safety.guard_horizon_s`; if |θ̇| or |θ| would pass its limit within the horizon the session
//! trips `predicted_limit` now, while the runaway can still be braked within the torque limit.
//!
//! ```text
//! x̂₀ = x_measured;  x̂ᵢ₊₁ = step(x̂ᵢ, command, period)  for i < ⌈horizon / period⌉
//! trip if ∃ i: |θ̂̇ᵢ| > max_velocity_rad_s  or  |θ̂ᵢ| > max_position_rad
//! ```
//!
//! The command is held rather than the controller rolled: a controller's state (integrators,
//! trajectory followers, an MPC's plan) cannot be copied without allocating, and the loop
//! never allocates; holding the last command is also exactly what the motor does when the
//! host stops talking. Cost: one RK4 step per period of the horizon (60 at 200 Hz and 0.3 s),
//! allocation free (`cargo bench --bench runtime`, `guard_check`).

use crate::actuator::MotorCommand;
use crate::hardware::firmware::Firmware;
use crate::plant::{PendulumParams, Scheme, State};

/// A predicted crossing: when (s ahead) and the predicted state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Seconds ahead.
    pub ahead_s: f64,
    /// The predicted state then.
    pub state: State,
}

/// The guard.
#[derive(Debug, Clone)]
pub struct Guard {
    firmware: Firmware,
    period_s: f64,
    steps: u32,
    max_velocity_rad_s: f64,
    max_position_rad: f64,
}

impl Guard {
    /// A guard over `horizon_s` (`None` when 0: off).
    pub fn new(
        params: PendulumParams,
        peak_nm: f64,
        period_s: f64,
        horizon_s: f64,
        max_velocity_rad_s: f64,
        max_position_rad: f64,
    ) -> Option<Self> {
        (horizon_s > 0.0).then(|| Self {
            firmware: Firmware::new(params, peak_nm, Scheme::Rk4),
            period_s,
            steps: ((horizon_s / period_s).ceil() as u32).max(1),
            max_velocity_rad_s,
            max_position_rad,
        })
    }

    /// Where `cmd` held from `x` crosses a limit within the horizon, if it does.
    pub fn check(&self, x: &State, cmd: &MotorCommand) -> Option<Prediction> {
        let mut s = *x;
        for i in 1..=self.steps {
            s = self.firmware.advance(&s, Some(cmd), 0.0, 0.0, self.period_s, 1).x;
            if !(s.omega_rad_s.abs() <= self.max_velocity_rad_s && s.theta_rad.abs() <= self.max_position_rad) {
                return Some(Prediction { ahead_s: f64::from(i) * self.period_s, state: s });
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_runaway_torque_is_caught_ahead_and_a_hanging_pendulum_is_not() {
        let p = PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None);
        let g = Guard::new(p, 12.0, 0.005, 0.3, 20.0, 11.0).unwrap();
        let hit = g.check(&State::new(0.0, 16.0), &MotorCommand::torque(10.0)).expect("predicted");
        assert!(hit.ahead_s <= 0.3 && hit.state.omega_rad_s > 20.0, "{hit:?}");
        assert_eq!(g.check(&State::DOWN, &MotorCommand::ZERO), None);
        assert!(Guard::new(p, 12.0, 0.005, 0.0, 20.0, 11.0).is_none(), "0 is off");
    }
}
