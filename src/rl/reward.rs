//! The training environment's rewards (reference `SimplePendulumEnv.swingup_reward`,
//! `simulation/gym_environment.py`), evaluated at the state *after* a step with the applied
//! torque τ (N·m):
//!
//! ```text
//! p  = θ mod 2π ∈ [0, 2π),   d = |((θ_target − p) + π) mod 2π − π|,   v = clip(θ̇, ±8)
//! continuous                  −d
//! discrete                    1 if d < ε_θ else 0
//! soft_binary                 exp(−d² / (2·0.25²))
//! soft_binary_with_repellor   exp(−d² / (2·0.25²)) − exp(−p² / (2·0.25²))
//! open_ai_gym                 −d² − 0.1·(θ̇_target − v)² − 0.001·τ²
//! open_ai_gym_red_torque      −d² − 0.1·(θ̇_target − v)² − 0.01·τ²
//! ```
//!
//! The repellor uses p itself (not its distance to 0 on the circle), as the reference does: it
//! repels from θ = 0⁺ only, not from θ = 2π⁻.

use std::f64::consts::{PI, TAU};

/// The velocity bound of the environment's observation space, rad/s.
pub const VEL_BOUND_RAD_S: f64 = 8.0;
/// The soft rewards' width, rad.
pub const SOFT_WIDTH_RAD: f64 = 0.25;

/// A reward function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RewardType {
    /// −d.
    Continuous,
    /// 1 inside the target's position tolerance.
    Discrete,
    /// A Gaussian bump at the target.
    SoftBinary,
    /// The bump minus one at θ = 0.
    SoftBinaryWithRepellor,
    /// The classic gym Pendulum cost, torque weight 0.001.
    OpenAiGym,
    /// The same with torque weight 0.01.
    OpenAiGymRedTorque,
}

/// The names used in files, with their types.
pub const REWARD_NAMES: [(&str, RewardType); 6] = [
    ("continuous", RewardType::Continuous),
    ("discrete", RewardType::Discrete),
    ("soft_binary", RewardType::SoftBinary),
    ("soft_binary_with_repellor", RewardType::SoftBinaryWithRepellor),
    ("open_ai_gym", RewardType::OpenAiGym),
    ("open_ai_gym_red_torque", RewardType::OpenAiGymRedTorque),
];

impl RewardType {
    /// From its name.
    pub fn from_name(name: &str) -> Option<Self> {
        REWARD_NAMES.iter().find(|(n, _)| *n == name).map(|(_, r)| *r)
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        REWARD_NAMES.iter().find(|(_, r)| *r == self).map_or("?", |(n, _)| n)
    }
}

/// Position distance to the target on the circle, as the reference computes it.
#[inline]
pub fn position_distance_rad(theta_rad: f64, target_rad: f64) -> f64 {
    let p = theta_rad.rem_euclid(TAU);
    ((target_rad - p) + PI).rem_euclid(TAU) - PI
}

/// The reward at state (θ, θ̇) after applying τ; `target` = (θ, θ̇), `eps_pos_rad` the
/// discrete reward's tolerance.
#[inline]
pub fn reward(
    kind: RewardType,
    theta_rad: f64,
    omega_rad_s: f64,
    torque_nm: f64,
    target: (f64, f64),
    eps_pos_rad: f64,
) -> f64 {
    let p = theta_rad.rem_euclid(TAU);
    let d = position_distance_rad(theta_rad, target.0).abs();
    let v = omega_rad_s.clamp(-VEL_BOUND_RAD_S, VEL_BOUND_RAD_S);
    let bump = |x: f64| (-x * x / (2.0 * SOFT_WIDTH_RAD * SOFT_WIDTH_RAD)).exp();
    match kind {
        RewardType::Continuous => -d,
        RewardType::Discrete => f64::from(u8::from(d < eps_pos_rad)),
        RewardType::SoftBinary => bump(d),
        RewardType::SoftBinaryWithRepellor => bump(d) - bump(p),
        RewardType::OpenAiGym => -d * d - 0.1 * (target.1 - v).powi(2) - 0.001 * torque_nm * torque_nm,
        RewardType::OpenAiGymRedTorque => -d * d - 0.1 * (target.1 - v).powi(2) - 0.01 * torque_nm * torque_nm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: (f64, f64) = (PI, 0.0);

    #[test]
    fn every_reward_follows_the_reference_definition() {
        // at the top, at rest, no torque
        assert_eq!(reward(RewardType::Continuous, PI, 0.0, 0.0, T, 0.1), 0.0);
        assert_eq!(reward(RewardType::Discrete, PI + 0.05, 0.0, 0.0, T, 0.1), 1.0);
        assert_eq!(reward(RewardType::Discrete, PI + 0.15, 0.0, 0.0, T, 0.1), 0.0);
        assert_eq!(reward(RewardType::SoftBinary, PI, 0.0, 0.0, T, 0.1), 1.0);
        // d = 0.25 → exp(−0.5)
        assert!((reward(RewardType::SoftBinary, PI - 0.25, 3.0, 1.0, T, 0.1) - (-0.5f64).exp()).abs() < 1e-15);
        // −3π ≡ π: the distance is taken on the circle
        assert!(reward(RewardType::Continuous, -3.0 * PI, 0.0, 0.0, T, 0.1).abs() < 1e-12);
        // the repellor: −1 + bump(π) at the bottom; at 2π⁻ it does not repel (p is near 2π)
        let bottom = reward(RewardType::SoftBinaryWithRepellor, 0.0, 0.0, 0.0, T, 0.1);
        assert!((bottom - (-1.0 + (-PI * PI / 0.125).exp())).abs() < 1e-15, "{bottom}");
        let below = reward(RewardType::SoftBinaryWithRepellor, -1e-3, 0.0, 0.0, T, 0.1);
        assert!(below.abs() < 1e-6, "θ = −0.001 ≡ 2π − 0.001: no repellor: {below}");
        // gym costs: d = π/2, v clipped at 8, τ = 2
        let g = reward(RewardType::OpenAiGym, PI / 2.0, 10.0, 2.0, T, 0.1);
        assert!((g - (-(PI / 2.0).powi(2) - 0.1 * 64.0 - 0.004)).abs() < 1e-12, "{g}");
        let r = reward(RewardType::OpenAiGymRedTorque, PI / 2.0, -10.0, 2.0, T, 0.1);
        assert!((r - (-(PI / 2.0).powi(2) - 0.1 * 64.0 - 0.04)).abs() < 1e-12, "{r}");
        for (n, t) in REWARD_NAMES {
            assert_eq!(RewardType::from_name(n), Some(t));
            assert_eq!(t.name(), n);
        }
    }
}
