//! Linearisation ẋ ≈ A·(x − x̄) + B·(τ − τ̄) of the plant at any state (x̄, τ̄).
//!
//! ```text
//! A = [[0, 1], [−m·g·l·cos θ̄ / I, −b / I]]      B = [0, 1/I]ᵀ
//! ```
//! The Coulomb term `sign(θ̇)·F_c` is piecewise constant, so its derivative is zero away from
//! θ̇ = 0 (and undefined there); this is the model the reference's LQR uses.

#![allow(non_snake_case)]

use super::params::PendulumParams;
use super::state::State;
use nalgebra::{Matrix2, Vector2};

/// Jacobians (A, B) of the continuous-time dynamics at state `x` (the torque enters
/// linearly, so (A, B) do not depend on it; the actuator's limit is not part of the model).
pub fn linearize(p: &PendulumParams, x: &State) -> (Matrix2<f64>, Vector2<f64>) {
    let i = p.inertia_kgm2;
    let A = Matrix2::new(0.0, 1.0, -p.mgl() * x.theta_rad.cos() / i, -p.damping_nms / i);
    (A, Vector2::new(0.0, 1.0 / i))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::dynamics::rhs;

    #[test]
    fn matches_central_finite_differences() {
        let p = PendulumParams::new(0.6755, 0.5, 0.35, 0.2, 9.81, Some(0.2));
        let h = 1e-6;
        for &(th, om, tau) in &[(0.3, 1.0, 0.5), (3.0, -2.0, -1.0), (-1.2, 0.7, 1.9)] {
            let x = State::new(th, om);
            let (A, B) = linearize(&p, &x);
            for j in 0..2 {
                let mut xp = x;
                let mut xm = x;
                if j == 0 {
                    xp.theta_rad += h;
                    xm.theta_rad -= h;
                } else {
                    xp.omega_rad_s += h;
                    xm.omega_rad_s -= h;
                }
                let fp = rhs(&p, &xp, tau);
                let fm = rhs(&p, &xm, tau);
                let d0 = (fp.omega_rad_s - fm.omega_rad_s) / (2.0 * h);
                let d1 = (fp.alpha_rad_s2 - fm.alpha_rad_s2) / (2.0 * h);
                assert!((A[(0, j)] - d0).abs() < 1e-6, "A[0,{j}]");
                assert!((A[(1, j)] - d1).abs() < 1e-6, "A[1,{j}] {} vs {d1}", A[(1, j)]);
            }
            let fp = rhs(&p, &x, tau + h).alpha_rad_s2;
            let fm = rhs(&p, &x, tau - h).alpha_rad_s2;
            assert!((B[1] - (fp - fm) / (2.0 * h)).abs() < 1e-6);
            assert_eq!(B[0], 0.0);
        }
    }

    #[test]
    fn upright_is_unstable() {
        let p = PendulumParams::reference_benchmark();
        let (A, _) = linearize(&p, &State::UPRIGHT);
        assert!(A[(1, 0)] > 0.0, "A21 = +mgl/I at the top");
    }
}
