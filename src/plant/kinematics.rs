//! Forward and inverse kinematics of the tip (`docs/reference.md#kinematics`): `x = l·sin θ`, `y = −l·cos θ`
//! (y up, origin at the axis), and `θ = atan2(x/l, y/(−l))`.

use super::params::PendulumParams;

/// Tip position (x_m, y_m) for the angle θ.
#[inline]
pub fn forward_kinematics(p: &PendulumParams, theta_rad: f64) -> (f64, f64) {
    (p.length_m * theta_rad.sin(), -p.length_m * theta_rad.cos())
}

/// The angle whose tip is at (x_m, y_m), in (−π, π].
#[inline]
pub fn inverse_kinematics(p: &PendulumParams, x_m: f64, y_m: f64) -> f64 {
    (x_m / p.length_m).atan2(y_m / -p.length_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let p = PendulumParams::reference_benchmark();
        for &th in &[0.0, 0.5, -1.0, 2.5, -3.0] {
            let (x, y) = forward_kinematics(&p, th);
            assert!((inverse_kinematics(&p, x, y) - th).abs() < 1e-12);
        }
        let (x, y) = forward_kinematics(&p, 0.0);
        assert!(x.abs() < 1e-15 && (y + 0.5).abs() < 1e-15, "θ = 0 hangs down");
    }
}
