//! The learned controllers' observation of the measured state (reference
//! `SacController.get_observation`, `ddpg_controller.get_observation`, and the training
//! environment's `get_observation`, `simulation/gym_environment.py`).
//!
//! ```text
//! representation 2:  obs = [θ', clip(θ̇, ±20)]              θ' = mod(θ + π, 2π) − π (SAC) or θ (DDPG)
//! representation 3:  obs = [cos θ, sin θ, clip(θ̇, ±8)]
//! symmetry:          σ = sign(mod(θ + π, 2π) − π);  obs₀ ← σ·obs₀, obs₁ ← σ·obs₁;  action ← σ·action
//! ```
//!
//! Symmetry flips the *first two* entries, as the reference does: for representation 2 that is
//! the mirror image (θ, θ̇) → (−θ, −θ̇); for representation 3 it flips cos θ and sin θ but not θ̇,
//! which is the reference's behaviour, kept for fidelity (train without symmetry there).

use std::f64::consts::{PI, TAU};

/// The velocity clip of representation 2, rad/s.
pub const VEL_CLIP_2_RAD_S: f64 = 20.0;
/// The velocity clip of representation 3, rad/s.
pub const VEL_CLIP_3_RAD_S: f64 = 8.0;

/// How the state is presented to a policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateRepresentation {
    /// [θ, θ̇].
    Two,
    /// [cos θ, sin θ, θ̇].
    Three,
}

impl StateRepresentation {
    /// From the preset's or checkpoint's integer.
    pub fn from_int(n: i64) -> Option<Self> {
        match n {
            2 => Some(Self::Two),
            3 => Some(Self::Three),
            _ => None,
        }
    }

    /// The observation's width.
    pub fn width(self) -> usize {
        match self {
            Self::Two => 2,
            Self::Three => 3,
        }
    }
}

/// θ wrapped into [−π, π) as numpy's `mod(θ + π, 2π) − π`.
#[inline]
pub fn wrap_rad(theta_rad: f64) -> f64 {
    (theta_rad + PI).rem_euclid(TAU) - PI
}

/// The observation (first [`StateRepresentation::width`] entries used) and the symmetry sign
/// σ ∈ {−1, 0, 1} (1 without symmetry). `wrap` wraps θ in representation 2 (SAC does, DDPG not).
#[inline]
pub fn observe(
    theta_rad: f64,
    omega_rad_s: f64,
    rep: StateRepresentation,
    wrap: bool,
    symmetry: bool,
) -> ([f32; 3], f32) {
    let mut obs = match rep {
        StateRepresentation::Two => [
            (if wrap { wrap_rad(theta_rad) } else { theta_rad }) as f32,
            omega_rad_s.clamp(-VEL_CLIP_2_RAD_S, VEL_CLIP_2_RAD_S) as f32,
            0.0,
        ],
        StateRepresentation::Three => [
            theta_rad.cos() as f32,
            theta_rad.sin() as f32,
            omega_rad_s.clamp(-VEL_CLIP_3_RAD_S, VEL_CLIP_3_RAD_S) as f32,
        ],
    };
    let sign = if symmetry {
        let w = wrap_rad(theta_rad);
        if w > 0.0 {
            1.0
        } else if w < 0.0 {
            -1.0
        } else {
            0.0
        }
    } else {
        1.0
    };
    obs[0] *= sign;
    obs[1] *= sign;
    (obs, sign)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observations_follow_the_reference_definitions() {
        // representation 2, SAC: wrapped, clipped, mirrored for θ < 0
        let (o, s) = observe(-0.5 - TAU, -30.0, StateRepresentation::Two, true, true);
        assert_eq!(s, -1.0);
        assert!((f64::from(o[0]) - 0.5).abs() < 1e-6 && o[1] == 20.0, "{o:?}");
        // numpy's mod maps π to −π, so sign(θ') = −1 at θ = π
        assert_eq!(observe(PI, 0.0, StateRepresentation::Two, true, true).1, -1.0);
        // sign(0) = 0 (numpy), which zeroes the observation and the action
        assert_eq!(observe(0.0, 1.0, StateRepresentation::Two, true, true), ([0.0, 0.0, 0.0], 0.0));
        // DDPG representation 2 does not wrap
        let (o, _) = observe(7.0, 1.0, StateRepresentation::Two, false, false);
        assert_eq!(o[0], 7.0);
        // representation 3 clips at 8 and, with symmetry, flips cos and sin only
        let (o, s) = observe(-1.0, 9.0, StateRepresentation::Three, true, true);
        assert_eq!(s, -1.0);
        assert!(
            (f64::from(o[0]) + 1f64.cos()).abs() < 1e-6 && (f64::from(o[1]) - 1f64.sin()).abs() < 1e-6 && o[2] == 8.0
        );
    }
}
