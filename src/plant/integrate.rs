//! The fixed-step integration schemes, one enum for the simulator, the simulated motors and
//! the planners: explicit Euler and classic RK4 exactly as the reference simulator
//! (`docs/reference.md#integrators`), and the semi-implicit Euler Crocoddyl integrates with.
//!
//! The torque is held constant over the step (zero-order hold). The reference clips it inside
//! its dynamics, at every RK4 stage; with τ held that is the same number at every stage, so
//! [`super::ReferencePlant::step`] clips once before the step, bit-for-bit the same:
//!
//! ```text
//! Euler:               x' = x + dt·f(x, τ)
//! semi-implicit Euler: θ̇' = θ̇ + dt·θ̈(x, τ),  θ' = θ + dt·θ̇'
//! RK4:                 k1 = f(x), k2 = f(x + dt/2·k1), k3 = f(x + dt/2·k2), k4 = f(x + dt·k3)
//!                      x' = x + dt·(k1 + 2·(k2 + k3) + k4)/6
//! ```
//! The order of floating-point operations follows the reference so that results agree to
//! the last bits.

use crate::plant::{PendulumParams, State, StateDerivative, rhs};
use serde::Serialize;
use std::fmt;
use std::str::FromStr;

/// A fixed-step integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Explicit Euler.
    Euler,
    /// Semi-implicit (symplectic) Euler, as Crocoddyl integrates.
    SemiImplicitEuler,
    /// Classic fourth-order Runge–Kutta (the reference's `runge_kutta`, its default).
    #[default]
    Rk4,
}

impl Scheme {
    /// One step of the plant with torque held over `dt_s`.
    #[inline]
    pub fn step(self, p: &PendulumParams, x: &State, torque_nm: f64, dt_s: f64) -> State {
        self.step_with(|s| rhs(p, s, torque_nm), x, dt_s)
    }

    /// One step of any right-hand side `f` (used for approximated or mismatched plants).
    #[inline]
    pub fn step_with(self, f: impl Fn(&State) -> StateDerivative, x: &State, dt_s: f64) -> State {
        match self {
            Scheme::Euler => x.advanced(&f(x), dt_s),
            Scheme::SemiImplicitEuler => {
                let omega_rad_s = x.omega_rad_s + dt_s * f(x).alpha_rad_s2;
                State::new(x.theta_rad + dt_s * omega_rad_s, omega_rad_s)
            }
            Scheme::Rk4 => {
                let h = dt_s / 2.0;
                let k1 = f(x);
                let k2 = f(&x.advanced(&k1, h));
                let k3 = f(&x.advanced(&k2, h));
                let k4 = f(&x.advanced(&k3, dt_s));
                let slope = StateDerivative {
                    omega_rad_s: (k1.omega_rad_s + 2.0 * (k2.omega_rad_s + k3.omega_rad_s) + k4.omega_rad_s) / 6.0,
                    alpha_rad_s2: (k1.alpha_rad_s2 + 2.0 * (k2.alpha_rad_s2 + k3.alpha_rad_s2) + k4.alpha_rad_s2) / 6.0,
                };
                x.advanced(&slope, dt_s)
            }
        }
    }

    /// The name used on the command line and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Scheme::Euler => "euler",
            Scheme::SemiImplicitEuler => "semi_implicit_euler",
            Scheme::Rk4 => "rk4",
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Scheme {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "rk4" | "runge_kutta" => Ok(Scheme::Rk4),
            "euler" => Ok(Scheme::Euler),
            "semi_implicit_euler" => Ok(Scheme::SemiImplicitEuler),
            _ => Err("is not an integration scheme (accepted: euler, semi_implicit_euler, rk4, runge_kutta)".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::total_energy_j;
    use std::f64::consts::PI;

    fn free(p: PendulumParams) -> PendulumParams {
        PendulumParams { damping_nms: 0.0, coulomb_nm: 0.0, ..p }
    }

    #[test]
    fn rk4_conserves_energy_of_the_undamped_pendulum() {
        let p = free(PendulumParams::reference_benchmark());
        let mut x = State::new(2.0, 0.0);
        let e0 = total_energy_j(&p, &x);
        let mut max_err: f64 = 0.0;
        for _ in 0..10_000 {
            x = Scheme::Rk4.step(&p, &x, 0.0, 1e-3);
            max_err = max_err.max((total_energy_j(&p, &x) - e0).abs());
        }
        assert!(max_err < 1e-6, "energy drift {max_err} J over 10 s");
    }

    #[test]
    fn small_angle_period_matches_theory() {
        let p = free(PendulumParams::reference_benchmark());
        let expected = 2.0 * PI * (p.length_m / p.gravity_m_s2).sqrt();
        let dt = 1e-4;
        let mut x = State::new(1e-3, 0.0);
        let mut t = 0.0;
        let mut crossings = Vec::new();
        while crossings.len() < 3 {
            let next = Scheme::Rk4.step(&p, &x, 0.0, dt);
            if x.theta_rad > 0.0 && next.theta_rad <= 0.0 {
                // linear interpolation of the downward zero crossing
                crossings.push(t + dt * x.theta_rad / (x.theta_rad - next.theta_rad));
            }
            x = next;
            t += dt;
        }
        let period = crossings[2] - crossings[1];
        assert!(((period - expected) / expected).abs() < 1e-3, "{period} vs {expected}");
    }

    #[test]
    fn euler_is_first_order() {
        let p = PendulumParams::reference_benchmark();
        let x = State::new(0.5, 0.1);
        let f = rhs(&p, &x, 0.3);
        let y = Scheme::Euler.step(&p, &x, 0.3, 0.01);
        assert_eq!(y, State::new(0.5 + 0.01 * f.omega_rad_s, 0.1 + 0.01 * f.alpha_rad_s2));
    }

    #[test]
    fn parses_names() {
        assert_eq!("rk4".parse::<Scheme>(), Ok(Scheme::Rk4));
        assert_eq!("runge_kutta".parse::<Scheme>(), Ok(Scheme::Rk4));
        assert_eq!("euler".parse::<Scheme>(), Ok(Scheme::Euler));
        assert!("midpoint".parse::<Scheme>().unwrap_err().contains("accepted"));
    }
}
