//! A learned DDPG swing-up policy (reference `ddpg_controller`, `controllers/ddpg/ddpg_controller.py`),
//! evaluated as a plain forward pass of its actor ([`super::mlp`], our checkpoint format).
//!
//! ```text
//! (obs, σ) = observe(θ, θ̇)            (super::observation; θ not wrapped, as the reference)
//! τ = clip(σ·tanh(μ(obs))·τmax, ±τmax)
//! ```
//!
//! The reference's default representation is 3 ([cos θ, sin θ, clip(θ̇, ±8)]); it has no
//! symmetry and no at-rest kick (our `symmetry` key defaults to false), and its policy is
//! deterministic.

use super::mlp::Mlp;
use super::observation::{StateRepresentation, observe};
use super::traits::{ControlError, Controller, Measurement, Output, check_measurement, finite_torque};
use crate::actuator::TorqueLimit;
use crate::plant::State;
use std::sync::Arc;

/// The DDPG controller.
#[derive(Debug, Clone)]
pub struct Ddpg {
    actor: Arc<Mlp>,
    limit: TorqueLimit,
    representation: StateRepresentation,
    symmetry: bool,
}

impl Ddpg {
    /// A controller of `actor` (input width of `representation`) scaled to `limit`.
    pub fn new(actor: Arc<Mlp>, limit: TorqueLimit, representation: StateRepresentation, symmetry: bool) -> Self {
        debug_assert_eq!(actor.n_in(), representation.width());
        Self { actor, limit, representation, symmetry }
    }

    /// The torque at (θ, θ̇), N·m.
    #[inline]
    pub fn torque(&self, theta_rad: f64, omega_rad_s: f64) -> f64 {
        let (obs, sign) = observe(theta_rad, omega_rad_s, self.representation, false, self.symmetry);
        let a = self.actor.heads(&obs[..self.representation.width()]).mu.tanh();
        f64::from(a * sign) * self.limit.nm()
    }
}

impl Controller for Ddpg {
    fn name(&self) -> &'static str {
        "ddpg"
    }
    fn reset(&mut self, _x0: &State) {}
    fn set_goal(&mut self, _goal: &State) {}
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let tau = finite_torque("ddpg", self.torque(m.pos_rad, m.vel_rad_s))?;
        Ok(Output::torque(self.limit.clamp(tau)))
    }
}
