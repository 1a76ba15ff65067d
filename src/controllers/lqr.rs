//! Infinite-horizon LQR around a goal (reference `LQRController`, `docs/reference.md#lqr`).
//!
//! ```text
//! A = [[0, 1], [−m·g·l·cos θ_g / I, −b/I]],  B = [0, 1/I]ᵀ,  (K, S) = CARE(A, B, Q, R)
//! δ = [wrap(θ − θ_g), θ̇ − θ̇_g]
//! u = −K·δ + sign(θ̇)·F_c
//! output: None if |u| > τmax   (or, with ρ from a region of attraction: None if δᵀSδ > ρ)
//!         clip(u, ±τmax) in "clip" mode (used for region-of-attraction sampling)
//! ```
//! "No output" lets a combined controller hand over to another law. Unlike the reference,
//! K and S are computed at construction for the upright goal (its `get_control_output` fails
//! before `set_goal`).

#![allow(non_snake_case)]

use super::riccati::{Care, RiccatiError, solve_care};
use super::traits::{ControlError, Controller, Measurement, Output, check_measurement, finite_torque};
use crate::actuator::TorqueLimit;
use crate::plant::angle::sign0;
use crate::plant::{PendulumParams, State, linearize, wrap_pi};
use nalgebra::{Matrix2, RowVector2};

/// LQR weights and options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrWeights {
    /// Diagonal of Q.
    pub q_diag: [f64; 2],
    /// R (scalar).
    pub r: f64,
    /// Optional region-of-attraction level: no output outside {δᵀSδ ≤ ρ}.
    pub rho: Option<f64>,
    /// Clip to the torque limit instead of returning no output.
    pub clip: bool,
}

impl Default for LqrWeights {
    fn default() -> Self {
        Self { q_diag: [10.0, 1.0], r: 1.0, rho: None, clip: false }
    }
}

/// The LQR controller.
#[derive(Debug, Clone)]
pub struct Lqr {
    params: PendulumParams,
    limit: TorqueLimit,
    weights: LqrWeights,
    goal: State,
    care: Care,
}

impl Lqr {
    /// An LQR for the upright goal of `params` (the controller's model), its output limited
    /// to `limit`.
    pub fn new(params: PendulumParams, limit: TorqueLimit, weights: LqrWeights) -> Result<Self, RiccatiError> {
        let care = Self::solve(&params, &weights, &State::UPRIGHT)?;
        Ok(Self { params, limit, weights, goal: State::UPRIGHT, care })
    }

    fn solve(p: &PendulumParams, w: &LqrWeights, goal: &State) -> Result<Care, RiccatiError> {
        let (A, B) = linearize(p, goal);
        solve_care(&A, &B, &Matrix2::new(w.q_diag[0], 0.0, 0.0, w.q_diag[1]), w.r)
    }

    /// The gain K (u = −K·δ).
    pub fn k(&self) -> RowVector2<f64> {
        self.care.K
    }

    /// The cost-to-go matrix S.
    pub fn s(&self) -> Matrix2<f64> {
        self.care.S
    }

    /// The goal.
    pub fn goal(&self) -> State {
        self.goal
    }

    /// Wrapped error δ to the goal.
    #[inline]
    pub fn delta(&self, pos_rad: f64, vel_rad_s: f64) -> [f64; 2] {
        [wrap_pi(pos_rad - self.goal.theta_rad), vel_rad_s - self.goal.omega_rad_s]
    }

    /// The law: `Some(u)` inside the region where LQR acts, `None` outside.
    #[inline]
    pub fn compute(&self, pos_rad: f64, vel_rad_s: f64) -> Option<f64> {
        let d = self.delta(pos_rad, vel_rad_s);
        let K = &self.care.K;
        let u = -(K[0] * d[0] + K[1] * d[1]) + sign0(vel_rad_s) * self.params.coulomb_nm;
        if self.weights.clip {
            return Some(self.limit.clamp(u));
        }
        match self.weights.rho {
            Some(rho) => {
                let S = &self.care.S;
                let v = S[(0, 0)] * d[0] * d[0] + 2.0 * S[(0, 1)] * d[0] * d[1] + S[(1, 1)] * d[1] * d[1];
                (v <= rho).then_some(u)
            }
            None => (u.abs() <= self.limit.nm()).then_some(u),
        }
    }
}

impl Controller for Lqr {
    fn name(&self) -> &'static str {
        "lqr"
    }
    fn reset(&mut self, _x0: &State) {}
    fn set_goal(&mut self, goal: &State) {
        if let Ok(care) = Self::solve(&self.params, &self.weights, goal) {
            self.care = care;
            self.goal = *goal;
        }
    }
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        match self.compute(m.pos_rad, m.vel_rad_s) {
            Some(u) => Ok(Output::torque(finite_torque("lqr", u)?)),
            None => Ok(Output::NONE),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn no_output_beyond_the_torque_limit() {
        let p = PendulumParams::reference_benchmark();
        let mut c = Lqr::new(p, TorqueLimit::new(2.5), LqrWeights::default()).unwrap();
        let near = c.control(&Measurement { pos_rad: PI - 0.05, ..Default::default() }).unwrap();
        assert!(near.torque_nm.is_some_and(|u| u > 0.0), "pushes back toward π");
        let far = c.control(&Measurement { pos_rad: PI - 1.0, ..Default::default() }).unwrap();
        assert_eq!(far, Output::NONE);
        // angle wrapping: −π is the same goal
        let wrapped = c.compute(-PI + 0.05, 0.0).unwrap();
        assert!((wrapped - c.compute(PI + 0.05, 0.0).unwrap()).abs() < 1e-12);
    }

    #[test]
    fn rho_and_clip_modes() {
        let p = PendulumParams::reference_benchmark();
        let rho = Lqr::new(p, TorqueLimit::new(2.5), LqrWeights { rho: Some(0.5), ..Default::default() }).unwrap();
        assert!(rho.compute(PI + 0.01, 0.0).is_some());
        assert!(rho.compute(PI + 0.5, 0.0).is_none());
        let clip = Lqr::new(p, TorqueLimit::new(2.5), LqrWeights { clip: true, ..Default::default() }).unwrap();
        assert_eq!(clip.compute(PI - 1.5, 0.0), Some(2.5));
    }

    #[test]
    fn rejects_nan_measurements() {
        let mut c =
            Lqr::new(PendulumParams::reference_benchmark(), TorqueLimit::new(2.5), LqrWeights::default()).unwrap();
        assert!(c.control(&Measurement { pos_rad: f64::NAN, ..Default::default() }).is_err());
    }
}
