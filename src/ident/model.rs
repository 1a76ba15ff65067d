//! The identified model, the reference's `model/system_identification.py` (`analyse_plant`):
//!
//! ```text
//! τ = J·q̈ + m·cₓ·(g·sin q) + F_v·q̇ + F_c·atan(100·q̇) + offset
//!   = φ(q, q̇, q̈)·p,   φ = [q̈, g·sin q, q̇, atan(100·q̇), 1],   p = [J, m·cₓ, F_v, F_c, offset]
//! ```
//! with the reference's bounds `J ≥ 0`, `F_v ≥ 0`, `F_c ≥ 0`, `−1 ≤ offset ≤ 1` N·m (its literal
//! ±1.000000001) and `m·cₓ` free. `atan(100·q̇)` is a smooth Coulomb friction: it reaches ±π/2
//! for |q̇| ≫ 0.01 rad/s, so the equivalent `sign(q̇)` friction of the plant
//! (`pendulum.coulomb_nm`) is `F_c·π/2` ([`ModelParams::coulomb_sign_nm`]).

/// The slope of the smooth Coulomb term, s/rad.
pub const FRICTION_SLOPE_S_RAD: f64 = 100.0;
/// The reference's `earth.gravity`, m/s².
pub const STANDARD_GRAVITY_M_S2: f64 = 9.81;
/// Parameter names in regressor order, as the reference prints them.
pub const PARAM_NAMES: [&str; 5] = ["J", "m*cx", "Fv", "Fc", "offset"];
/// The regressor's terms, as the reference prints them.
pub const TERM_NAMES: [&str; 5] = ["qdotdot", "g*sin(q)", "qdot", "atan(100*qdot)", "1"];
/// `(lower, upper)` bound of each parameter.
pub const BOUNDS: [(f64, f64); 5] =
    [(0.0, f64::INFINITY), (f64::NEG_INFINITY, f64::INFINITY), (0.0, f64::INFINITY), (0.0, f64::INFINITY), (-1.0, 1.0)];

/// The model's five parameters (or a quantity per parameter, e.g. standard errors).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ModelParams {
    /// J, kg·m².
    pub inertia_kgm2: f64,
    /// m·cₓ, kg·m (mass times the distance of the centre of mass from the axis).
    pub mass_com_kgm: f64,
    /// F_v, N·m·s/rad.
    pub damping_nms: f64,
    /// F_c, N·m (coefficient of atan(100·q̇)).
    pub coulomb_nm: f64,
    /// offset, N·m.
    pub torque_offset_nm: f64,
}

impl ModelParams {
    /// From `[J, m·cₓ, F_v, F_c, offset]`.
    pub fn from_array(p: [f64; 5]) -> Self {
        Self { inertia_kgm2: p[0], mass_com_kgm: p[1], damping_nms: p[2], coulomb_nm: p[3], torque_offset_nm: p[4] }
    }

    /// `[J, m·cₓ, F_v, F_c, offset]`.
    pub fn to_array(&self) -> [f64; 5] {
        [self.inertia_kgm2, self.mass_com_kgm, self.damping_nms, self.coulomb_nm, self.torque_offset_nm]
    }

    /// The model's torque, N·m.
    pub fn torque_nm(&self, pos_rad: f64, vel_rad_s: f64, acc_rad_s2: f64, gravity_m_s2: f64) -> f64 {
        regressor_row(pos_rad, vel_rad_s, acc_rad_s2, gravity_m_s2)
            .iter()
            .zip(self.to_array())
            .map(|(a, b)| a * b)
            .sum()
    }

    /// The `sign(q̇)` friction with the same force at speed: `F_c·π/2`, N·m.
    pub fn coulomb_sign_nm(&self) -> f64 {
        self.coulomb_nm * std::f64::consts::FRAC_PI_2
    }
}

/// One row of the regressor φ.
#[inline]
pub fn regressor_row(pos_rad: f64, vel_rad_s: f64, acc_rad_s2: f64, gravity_m_s2: f64) -> [f64; 5] {
    [acc_rad_s2, pos_rad.sin() * gravity_m_s2, vel_rad_s, (FRICTION_SLOPE_S_RAD * vel_rad_s).atan(), 1.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_torque_is_the_regressor_times_the_parameters() {
        let p = ModelParams::from_array([0.06, 0.1, 0.05, 0.18, -0.07]);
        let tau = p.torque_nm(0.5, 1.0, 2.0, 9.81);
        let expect = 0.06 * 2.0 + 0.1 * 9.81 * 0.5f64.sin() + 0.05 + 0.18 * 100f64.atan() - 0.07;
        assert!((tau - expect).abs() < 1e-15);
        assert_eq!(ModelParams::from_array(p.to_array()), p);
    }
}
