//! Energies as the reference defines them (`docs/reference.md#energies`). Note: the kinetic energy uses the
//! point-mass inertia m·l², not `inertia_kgm2` — kept for comparability with the reference's
//! energy-shaping controller and benchmark.
//!
//! ```text
//! E_pot = m·g·l·(1 − cos θ)     E_kin = ½·m·(l·θ̇)²     E = E_pot + E_kin
//! ```

use super::params::PendulumParams;
use super::state::State;

/// Potential energy, J (0 hanging down, 2·m·g·l upright).
#[inline]
pub fn potential_energy_j(p: &PendulumParams, theta_rad: f64) -> f64 {
    p.mgl() * (1.0 - theta_rad.cos())
}

/// Kinetic energy ½·m·(l·θ̇)², J.
#[inline]
pub fn kinetic_energy_j(p: &PendulumParams, omega_rad_s: f64) -> f64 {
    let v = p.length_m * omega_rad_s;
    0.5 * p.mass_kg * v * v
}

/// Total energy, J.
#[inline]
pub fn total_energy_j(p: &PendulumParams, x: &State) -> f64 {
    potential_energy_j(p, x.theta_rad) + kinetic_energy_j(p, x.omega_rad_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upright_energy_is_two_mgl() {
        let p = PendulumParams::reference_benchmark();
        assert!((total_energy_j(&p, &State::UPRIGHT) - 2.0 * p.mgl()).abs() < 1e-12);
        assert_eq!(total_energy_j(&p, &State::DOWN), 0.0);
        assert!((kinetic_energy_j(&p, 2.0) - 0.5 * 0.57288 * 1.0).abs() < 1e-12);
    }
}
