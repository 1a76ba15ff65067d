//! A learned SAC swing-up policy (reference `SacController`, `controllers/sac/sac_controller.py`),
//! evaluated as a plain forward pass of its actor ([`super::mlp`]).
//!
//! ```text
//! (obs, σ) = observe(θ, θ̇)                                  (super::observation; θ wrapped)
//! (μ, log s) = actor(obs),   s = exp(clip(log s, −20, 2))    (SB3's LOG_STD_MIN/MAX)
//! a = tanh(μ)                        deterministic (the default)
//! a = tanh(μ + s·ε),  ε ~ N(0, 1)    sampling, seeded (SB3's `predict`, as the reference calls it)
//! τ = σ·a·τmax;   |θ| < 1e-4 and |θ̇| < 1e-4 → τ = τmax       (the reference's at-rest kick)
//! ```
//!
//! The model is a stable-baselines3 zip or our checkpoint ([`super::policy_file`]). Deliberate
//! difference: the reference's `model.predict(obs)` *samples*; our default is the mean, as SB3
//! uses for evaluation. `deterministic = false` samples with a seeded Mersenne Twister, re-seeded
//! at every reset, so a sampled run is reproducible.

use super::mlp::Mlp;
use super::observation::{StateRepresentation, observe};
use super::traits::{ControlError, Controller, Measurement, Output, check_measurement, finite_torque};
use crate::actuator::TorqueLimit;
use crate::plant::State;
use crate::rng::Mt19937;
use std::sync::Arc;

/// SB3's bounds of the log standard deviation.
pub const LOG_STD_RANGE: (f32, f32) = (-20.0, 2.0);

/// How a SAC policy is evaluated (the preset's keys).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SacSettings {
    /// The left/right symmetry (the reference's default: true).
    pub symmetry: bool,
    /// tanh of the mean (true) or a seeded sample (false).
    pub deterministic: bool,
    /// The sampling seed.
    pub seed: u32,
    /// The observation.
    pub representation: StateRepresentation,
}

impl Default for SacSettings {
    fn default() -> Self {
        Self { symmetry: true, deterministic: true, seed: 0, representation: StateRepresentation::Two }
    }
}

/// The SAC controller.
#[derive(Debug, Clone)]
pub struct Sac {
    actor: Arc<Mlp>,
    limit: TorqueLimit,
    settings: SacSettings,
    rng: Mt19937,
}

impl Sac {
    /// A controller of `actor` (which must have a log-std head if it samples, and the
    /// representation's input width) scaled to `limit`.
    pub fn new(actor: Arc<Mlp>, limit: TorqueLimit, settings: SacSettings) -> Self {
        debug_assert_eq!(actor.n_in(), settings.representation.width());
        Self { actor, limit, settings, rng: Mt19937::new(settings.seed) }
    }

    /// The torque at (θ, θ̇), N·m (draws one sample when sampling).
    #[inline]
    pub fn torque(&mut self, theta_rad: f64, omega_rad_s: f64) -> f64 {
        let tau_max = self.limit.nm();
        if theta_rad.abs() < 1e-4 && omega_rad_s.abs() < 1e-4 {
            return tau_max;
        }
        let s = self.settings;
        let (obs, sign) = observe(theta_rad, omega_rad_s, s.representation, true, s.symmetry);
        let heads = self.actor.heads(&obs[..s.representation.width()]);
        let a = match (s.deterministic, heads.log_std) {
            (false, Some(ls)) => {
                let std = ls.clamp(LOG_STD_RANGE.0, LOG_STD_RANGE.1).exp();
                (heads.mu + std * self.rng.randn() as f32).tanh()
            }
            _ => heads.mu.tanh(),
        };
        f64::from(a * sign) * tau_max
    }
}

impl Controller for Sac {
    fn name(&self) -> &'static str {
        "sac"
    }
    fn reset(&mut self, _x0: &State) {
        self.rng = Mt19937::new(self.settings.seed);
    }
    fn set_goal(&mut self, _goal: &State) {}
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let tau = finite_torque("sac", self.torque(m.pos_rad, m.vel_rad_s))?;
        Ok(Output::torque(self.limit.clamp(tau)))
    }
}
