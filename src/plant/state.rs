//! The state x = [θ, θ̇] and its time derivative.

use serde::Serialize;
use std::f64::consts::PI;

/// Pendulum state: angle (0 = hanging down, π = upright) and angular velocity.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct State {
    /// Angle θ, rad.
    pub theta_rad: f64,
    /// Angular velocity θ̇, rad/s.
    pub omega_rad_s: f64,
}

/// Time derivative of a [`State`]: [θ̇, θ̈].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StateDerivative {
    /// θ̇, rad/s.
    pub omega_rad_s: f64,
    /// θ̈, rad/s².
    pub alpha_rad_s2: f64,
}

impl State {
    /// A state from angle and velocity.
    #[inline]
    pub const fn new(theta_rad: f64, omega_rad_s: f64) -> Self {
        Self { theta_rad, omega_rad_s }
    }

    /// The upright equilibrium [π, 0].
    pub const UPRIGHT: State = State::new(PI, 0.0);

    /// The hanging equilibrium [0, 0].
    pub const DOWN: State = State::new(0.0, 0.0);

    /// `self + h·d`, the Euler/RK stage update.
    #[inline]
    pub fn advanced(&self, d: &StateDerivative, h: f64) -> State {
        State::new(self.theta_rad + h * d.omega_rad_s, self.omega_rad_s + h * d.alpha_rad_s2)
    }

    /// True when both components are finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.theta_rad.is_finite() && self.omega_rad_s.is_finite()
    }

    /// As an nalgebra vector (for the linear-algebra code).
    #[inline]
    pub fn to_vector(&self) -> nalgebra::Vector2<f64> {
        nalgebra::Vector2::new(self.theta_rad, self.omega_rad_s)
    }
}
