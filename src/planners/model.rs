//! The planning model: the pendulum's equation of motion without torque clipping, its
//! discretisations and their exact Jacobians (hand-derived, checked against finite
//! differences in the tests).
//!
//! ```text
//! θ̈ = (u − m·g·l·sin θ − b·θ̇ − F_c·(2/π)·atan(θ̇/ε_c)) / I          ε_c = 0.01 rad/s
//! euler:                x' = x + dt·f(x, u)
//! semi_implicit_euler:  θ̇' = θ̇ + dt·θ̈(x, u),  θ' = θ + dt·θ̇'        (Crocoddyl's IntegratedActionModelEuler)
//! rk4:                  classic RK4, u held over the step (the reference iLQR's `rungekutta`)
//! ```
//! Planners never rely on clipping: the torque limit is a constraint or a box on the
//! controls. The Coulomb term is smoothed so that it has a derivative; the reference iLQR uses
//! `atan(1e8·θ̇)`, whose slope of 6·10⁷ at rest makes its derivatives useless (and the
//! reference's Drake and Crocoddyl models drop Coulomb friction altogether).

#![allow(non_snake_case)]

use crate::plant::{PendulumParams, Scheme};
use nalgebra::{Matrix2, Vector2};
use std::f64::consts::FRAC_2_PI;

/// Velocity scale of the smoothed Coulomb friction, rad/s.
pub const COULOMB_SMOOTHING_RAD_S: f64 = 0.01;

/// The continuous planning model ẋ = f(x, u) with x = [θ, θ̇].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanModel {
    mgl: f64,
    b: f64,
    fc: f64,
    inv_i: f64,
}

impl PlanModel {
    /// The model of a plant (its torque limit is ignored here).
    pub fn new(p: &PendulumParams) -> Self {
        Self { mgl: p.mgl(), b: p.damping_nms, fc: p.coulomb_nm, inv_i: 1.0 / p.inertia_kgm2 }
    }

    /// θ̈ at (θ, θ̇, u).
    #[inline]
    pub fn accel(&self, th: f64, om: f64, u: f64) -> f64 {
        let coulomb = self.fc * FRAC_2_PI * (om / COULOMB_SMOOTHING_RAD_S).atan();
        (u - self.mgl * th.sin() - self.b * om - coulomb) * self.inv_i
    }

    /// (∂θ̈/∂θ, ∂θ̈/∂θ̇, ∂θ̈/∂u).
    #[inline]
    pub fn accel_partials(&self, th: f64, om: f64) -> (f64, f64, f64) {
        let s = om / COULOMB_SMOOTHING_RAD_S;
        let dcoulomb = self.fc * FRAC_2_PI / (COULOMB_SMOOTHING_RAD_S * (1.0 + s * s));
        (-self.mgl * th.cos() * self.inv_i, -(self.b + dcoulomb) * self.inv_i, self.inv_i)
    }

    /// f(x, u).
    #[inline]
    pub fn f(&self, x: &Vector2<f64>, u: f64) -> Vector2<f64> {
        Vector2::new(x[1], self.accel(x[0], x[1], u))
    }

    /// (f, ∂f/∂x, ∂f/∂u).
    #[inline]
    pub fn f_jac(&self, x: &Vector2<f64>, u: f64) -> (Vector2<f64>, Matrix2<f64>, Vector2<f64>) {
        let (a_th, a_om, a_u) = self.accel_partials(x[0], x[1]);
        (self.f(x, u), Matrix2::new(0.0, 1.0, a_th, a_om), Vector2::new(0.0, a_u))
    }

    /// One discrete step.
    #[inline]
    pub fn step(&self, scheme: Scheme, x: &Vector2<f64>, u: f64, dt: f64) -> Vector2<f64> {
        match scheme {
            Scheme::Euler => x + self.f(x, u) * dt,
            Scheme::SemiImplicitEuler => {
                let v = x[1] + dt * self.accel(x[0], x[1], u);
                Vector2::new(x[0] + dt * v, v)
            }
            Scheme::Rk4 => {
                let k1 = self.f(x, u);
                let k2 = self.f(&(x + k1 * (dt / 2.0)), u);
                let k3 = self.f(&(x + k2 * (dt / 2.0)), u);
                let k4 = self.f(&(x + k3 * dt), u);
                x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
            }
        }
    }

    /// One discrete step with its Jacobians (x', ∂x'/∂x, ∂x'/∂u).
    pub fn step_jac(
        &self,
        scheme: Scheme,
        x: &Vector2<f64>,
        u: f64,
        dt: f64,
    ) -> (Vector2<f64>, Matrix2<f64>, Vector2<f64>) {
        match scheme {
            Scheme::Euler => {
                let (f, A, B) = self.f_jac(x, u);
                (x + f * dt, Matrix2::identity() + A * dt, B * dt)
            }
            Scheme::SemiImplicitEuler => {
                let (a_th, a_om, a_u) = self.accel_partials(x[0], x[1]);
                let v = x[1] + dt * self.accel(x[0], x[1], u);
                let dv = [dt * a_th, 1.0 + dt * a_om, dt * a_u];
                let A = Matrix2::new(1.0 + dt * dv[0], dt * dv[1], dv[0], dv[1]);
                (Vector2::new(x[0] + dt * v, v), A, Vector2::new(dt * dv[2], dv[2]))
            }
            Scheme::Rk4 => self.rk4_jac(x, u, dt),
        }
    }

    /// RK4 with the Jacobians propagated through the stages.
    fn rk4_jac(&self, x: &Vector2<f64>, u: f64, dt: f64) -> (Vector2<f64>, Matrix2<f64>, Vector2<f64>) {
        let (k1, A1, B1) = self.f_jac(x, u);
        let (dk1x, dk1u) = (A1, B1);
        let x2 = x + k1 * (dt / 2.0);
        let (k2, A2, B2) = self.f_jac(&x2, u);
        let dk2x = A2 * (Matrix2::identity() + dk1x * (dt / 2.0));
        let dk2u = A2 * dk1u * (dt / 2.0) + B2;
        let x3 = x + k2 * (dt / 2.0);
        let (k3, A3, B3) = self.f_jac(&x3, u);
        let dk3x = A3 * (Matrix2::identity() + dk2x * (dt / 2.0));
        let dk3u = A3 * dk2u * (dt / 2.0) + B3;
        let x4 = x + k3 * dt;
        let (k4, A4, B4) = self.f_jac(&x4, u);
        let dk4x = A4 * (Matrix2::identity() + dk3x * dt);
        let dk4u = A4 * dk3u * dt + B4;
        let xn = x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0);
        let Fx = Matrix2::identity() + (dk1x + (dk2x + dk3x) * 2.0 + dk4x) * (dt / 6.0);
        let Fu = (dk1u + (dk2u + dk3u) * 2.0 + dk4u) * (dt / 6.0);
        (xn, Fx, Fu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> PlanModel {
        PlanModel::new(&PendulumParams::new(0.57288, 0.5, 0.1, 0.05, 9.81, None))
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let m = model();
        let h = 1e-6;
        for scheme in [Scheme::Euler, Scheme::SemiImplicitEuler, Scheme::Rk4] {
            for &(th, om, u) in &[(0.3, 1.0, 0.5), (3.0, -2.0, -1.0), (-1.2, 0.004, 1.9)] {
                let x = Vector2::new(th, om);
                let (xn, A, B) = m.step_jac(scheme, &x, u, 0.02);
                assert!((xn - m.step(scheme, &x, u, 0.02)).amax() < 1e-15);
                for j in 0..2 {
                    let mut e = Vector2::zeros();
                    e[j] = h;
                    let d = (m.step(scheme, &(x + e), u, 0.02) - m.step(scheme, &(x - e), u, 0.02)) / (2.0 * h);
                    assert!((A.column(j) - d).amax() < 1e-6, "{scheme} A col {j}: {} vs {d}", A.column(j));
                }
                let d = (m.step(scheme, &x, u + h, 0.02) - m.step(scheme, &x, u - h, 0.02)) / (2.0 * h);
                assert!((B - d).amax() < 1e-7, "{scheme} B");
            }
        }
    }

    #[test]
    fn rk4_matches_the_simulator_without_clipping() {
        let p = PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None);
        let m = PlanModel::new(&p);
        let x = crate::plant::State::new(1.0, -0.5);
        let sim = crate::plant::Scheme::Rk4.step(&p, &x, 1.2, 0.01);
        let ours = m.step(Scheme::Rk4, &x.to_vector(), 1.2, 0.01);
        assert!((ours - sim.to_vector()).amax() < 1e-14);
    }

    #[test]
    fn parses_scheme_names() {
        assert_eq!("rk4".parse::<Scheme>(), Ok(Scheme::Rk4));
        assert_eq!("semi_implicit_euler".parse::<Scheme>(), Ok(Scheme::SemiImplicitEuler));
        assert!("midpoint".parse::<Scheme>().is_err());
    }
}
