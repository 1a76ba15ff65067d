//! The reference toolkit's plant model (`simple_pendulum/model/pendulum_plant.py`,
//! `docs/reference.md#plant`): the physical parameters plus the torque clip its
//! `forward_dynamics` applies before the equation of motion,
//!
//! ```text
//! θ̈ = (clip(τ, −τmax, +τmax) − m·g·l·sin θ − b·θ̇ − sign(θ̇)·F_c) / I
//! ```
//!
//! This clip belongs to the *model* the offline simulator and the benchmark integrate, as in
//! the reference; the limit a controller or the motor loop obeys is `actuator::TorqueLimit`,
//! which a preset may set lower than the plant's (the reference's leaderboard entries do).

use super::dynamics::rhs;
use super::integrate::Scheme;
use super::params::PendulumParams;
use super::state::{State, StateDerivative};

/// The reference's `PendulumPlant`: physics plus its own torque clip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePlant {
    /// The physical parameters.
    pub params: PendulumParams,
    /// The plant's τmax, N·m (`f64::INFINITY` for none).
    pub torque_limit_nm: f64,
}

impl ReferencePlant {
    /// A plant with these parameters and this clip.
    pub fn new(params: PendulumParams, torque_limit_nm: f64) -> Self {
        Self { params, torque_limit_nm }
    }

    /// The reference benchmark's plant (`benchmark_controller.py`): its parameters, τmax 2.5 N·m.
    pub fn reference_benchmark() -> Self {
        Self::new(PendulumParams::reference_benchmark(), 2.5)
    }

    /// The commanded torque after the plant's clip (NaN stays NaN).
    #[inline]
    pub fn clip(&self, torque_nm: f64) -> f64 {
        torque_nm.clamp(-self.torque_limit_nm, self.torque_limit_nm)
    }

    /// ẋ = f(x, clip(τ)).
    #[inline]
    pub fn rhs(&self, x: &State, torque_nm: f64) -> StateDerivative {
        rhs(&self.params, x, self.clip(torque_nm))
    }

    /// One step with τ held over `dt_s`, clipped as the reference's dynamics clip it.
    #[inline]
    pub fn step(&self, scheme: Scheme, x: &State, torque_nm: f64, dt_s: f64) -> State {
        scheme.step(&self.params, x, self.clip(torque_nm), dt_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_is_clipped_to_the_plant_limit() {
        let p = ReferencePlant::reference_benchmark();
        let x = State::new(0.4, 0.2);
        let at_limit = p.rhs(&x, 2.5);
        assert_eq!(p.rhs(&x, 100.0), at_limit);
        assert_eq!(p.rhs(&x, -100.0), p.rhs(&x, -2.5));
        assert_ne!(p.rhs(&x, 2.4), at_limit);
        // the physics alone does not clip
        assert_ne!(rhs(&p.params, &x, 100.0), at_limit);
    }

    #[test]
    fn clipping_once_equals_clipping_at_every_stage() {
        // the reference clips inside f, at each of RK4's four stages; τ is held, so once suffices
        let p = ReferencePlant::reference_benchmark();
        let x = State::new(2.0, -1.0);
        let staged = Scheme::Rk4.step_with(|s| p.rhs(s, 7.0), &x, 0.01);
        assert_eq!(p.step(Scheme::Rk4, &x, 7.0, 0.01), staged);
    }
}
