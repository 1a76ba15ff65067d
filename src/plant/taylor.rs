//! The Taylor-approximated plant of order n: sin θ in the gravity term is replaced by its
//! Taylor polynomial around a centre θ₀ (the reference's `PendulumPlantApprox`, which uses
//! drake's `TaylorExpand(sin θ, around π, order)`; used by region-of-attraction work).
//!
//! ```text
//! sin(θ₀ + δ) ≈ Σ_{k=0}^{n} sin(θ₀ + k·π/2) · δᵏ / k!
//! ```

use super::angle::sign0;
use super::params::PendulumParams;
use super::state::{State, StateDerivative};
use std::f64::consts::FRAC_PI_2;

/// A plant whose gravity term is a Taylor polynomial of `order` around `center_rad`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorPlant {
    /// The plant parameters.
    pub params: PendulumParams,
    /// Expansion point θ₀, rad.
    pub center_rad: f64,
    /// Polynomial order n (0 = constant).
    pub order: u32,
}

impl TaylorPlant {
    /// A Taylor plant of `order` around `center_rad`.
    pub fn new(params: PendulumParams, center_rad: f64, order: u32) -> Self {
        Self { params, center_rad, order }
    }

    /// The Taylor polynomial of sin around the centre, evaluated at θ.
    pub fn approx_sin(&self, theta_rad: f64) -> f64 {
        let delta = theta_rad - self.center_rad;
        let mut term = 1.0; // δᵏ / k!
        let mut sum = 0.0;
        for k in 0..=self.order {
            if k > 0 {
                term *= delta / f64::from(k);
            }
            sum += (self.center_rad + f64::from(k) * FRAC_PI_2).sin() * term;
        }
        sum
    }

    /// θ̈ with the approximated gravity term (shaft torque, as [`super::forward_dynamics`]).
    pub fn forward_dynamics(&self, theta_rad: f64, omega_rad_s: f64, torque_nm: f64) -> f64 {
        let p = &self.params;
        (torque_nm
            - p.mgl() * self.approx_sin(theta_rad)
            - p.damping_nms * omega_rad_s
            - sign0(omega_rad_s) * p.coulomb_nm)
            / p.inertia_kgm2
    }

    /// ẋ = f̃(x, τ).
    pub fn rhs(&self, x: &State, torque_nm: f64) -> StateDerivative {
        StateDerivative {
            omega_rad_s: x.omega_rad_s,
            alpha_rad_s2: self.forward_dynamics(x.theta_rad, x.omega_rad_s, torque_nm),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn order_seven_around_pi_matches_the_sos_polynomial() {
        // the reference's SOS code uses sin(π + x) ≈ −x + x³/6 − x⁵/120 + x⁷/5040
        let t = TaylorPlant::new(PendulumParams::reference_benchmark(), PI, 7);
        for &x in &[0.1f64, -0.5, 1.0] {
            let poly = -x + x * x * x / 6.0 - x.powi(5) / 120.0 + x.powi(7) / 5040.0;
            assert!((t.approx_sin(PI + x) - poly).abs() < 1e-12);
        }
    }

    #[test]
    fn error_shrinks_with_order() {
        let p = PendulumParams::reference_benchmark();
        let exact = (PI + 0.8f64).sin();
        let mut last = f64::INFINITY;
        for n in [1, 3, 5, 7, 9] {
            let err = (TaylorPlant::new(p, PI, n).approx_sin(PI + 0.8) - exact).abs();
            assert!(err < last, "order {n}: {err}");
            last = err;
        }
        assert!(last < 1e-6);
    }

    #[test]
    fn high_order_dynamics_approach_exact() {
        let p = PendulumParams::reference_benchmark();
        let t = TaylorPlant::new(p, PI, 15);
        let a = t.forward_dynamics(2.5, 0.3, 0.4);
        let b = crate::plant::forward_dynamics(&p, 2.5, 0.3, 0.4);
        assert!((a - b).abs() < 1e-9);
    }
}
