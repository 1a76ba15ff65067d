//! Forward and inverse dynamics of the pendulum (`docs/reference.md#dynamics`).
//!
//! ```text
//! θ̈ = (τ − m·g·l·sin θ − b·θ̇ − sign(θ̇)·F_c) / I      (forward)
//! τ  = I·θ̈ + m·g·l·sin θ + b·θ̇ + sign(θ̇)·F_c          (inverse)
//! ```
//! Pure physics: τ is the torque at the shaft. The reference plant's clip to its τmax is
//! [`super::ReferencePlant`]'s, the actuator's limit `actuator::TorqueLimit`'s.
//! The gravity term uses m·g·l even when a different inertia is given, as the reference does.

use super::angle::sign0;
use super::params::PendulumParams;
use super::state::{State, StateDerivative};

/// Angular acceleration θ̈ for the given state and shaft torque.
#[inline]
pub fn forward_dynamics(p: &PendulumParams, theta_rad: f64, omega_rad_s: f64, torque_nm: f64) -> f64 {
    (torque_nm - p.mgl() * theta_rad.sin() - p.damping_nms * omega_rad_s - sign0(omega_rad_s) * p.coulomb_nm)
        / p.inertia_kgm2
}

/// The torque that produces `alpha_rad_s2` at the given state.
#[inline]
pub fn inverse_dynamics(p: &PendulumParams, theta_rad: f64, omega_rad_s: f64, alpha_rad_s2: f64) -> f64 {
    alpha_rad_s2 * p.inertia_kgm2
        + p.mgl() * theta_rad.sin()
        + p.damping_nms * omega_rad_s
        + sign0(omega_rad_s) * p.coulomb_nm
}

/// The right-hand side ẋ = f(x, τ) used by the integrators.
#[inline]
pub fn rhs(p: &PendulumParams, x: &State, torque_nm: f64) -> StateDerivative {
    StateDerivative {
        omega_rad_s: x.omega_rad_s,
        alpha_rad_s2: forward_dynamics(p, x.theta_rad, x.omega_rad_s, torque_nm),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plant() -> PendulumParams {
        PendulumParams::new(0.57288, 0.5, 0.1, 0.3, 9.81, None)
    }

    #[test]
    fn inverse_of_forward_is_identity() {
        let p = plant();
        for &(th, om, tau) in &[(0.3, 1.2, 0.7), (-2.0, -0.4, -2.4), (3.0, 0.0, 1.0), (10.0, 5.0, 0.0)] {
            let acc = forward_dynamics(&p, th, om, tau);
            let back = inverse_dynamics(&p, th, om, acc);
            assert!((back - tau).abs() < 1e-12, "θ={th} ω={om}: {back} != {tau}");
        }
    }

    #[test]
    fn coulomb_friction_opposes_motion_and_vanishes_at_rest() {
        let p = plant();
        let i = p.inertia_kgm2;
        // at θ = 0 with zero torque and tiny velocity, only friction acts
        let up = forward_dynamics(&p, 0.0, 1e-9, 0.0);
        let down = forward_dynamics(&p, 0.0, -1e-9, 0.0);
        assert!((up + p.coulomb_nm / i).abs() < 1e-6, "positive ω → negative friction torque");
        assert!((down - p.coulomb_nm / i).abs() < 1e-6, "negative ω → positive friction torque");
        assert_eq!(forward_dynamics(&p, 0.0, 0.0, 0.0), 0.0, "sign(0) = 0: no stiction model");
    }

    #[test]
    fn gravity_uses_mgl_even_with_explicit_inertia() {
        let p = PendulumParams::new(1.0, 0.5, 0.0, 0.0, 9.81, Some(0.2));
        let acc = forward_dynamics(&p, std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        assert!((acc + 1.0 * 9.81 * 0.5 / 0.2).abs() < 1e-12);
    }
}
