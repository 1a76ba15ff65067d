//! Angle wrapping exactly as the reference: `wrap(a) = (a + π) mod 2π − π` with a floored
//! modulo (Python `%`), so the result lies in `[−π, π)`.

use std::f64::consts::PI;

/// Wrap an angle into `[−π, π)` like the reference's `(a + π) % (2π) − π`.
#[inline]
pub fn wrap_pi(angle_rad: f64) -> f64 {
    (angle_rad + PI).rem_euclid(2.0 * PI) - PI
}

/// Numpy's `sign`: −1, 0 or +1 (0 for ±0, NaN for NaN).
#[inline]
pub fn sign0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x * 0.0 // keeps NaN, maps ±0 to ±0 (which compares equal to 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_matches_python_floored_modulo() {
        assert_eq!(wrap_pi(0.0), 0.0);
        assert!((wrap_pi(PI) - (-PI)).abs() < 1e-15, "π maps to −π like Python");
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_pi(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        assert!((wrap_pi(7.0) - (7.0 - 2.0 * PI)).abs() < 1e-12);
    }

    #[test]
    fn sign_of_zero_is_zero() {
        assert_eq!(sign0(0.0), 0.0);
        assert_eq!(sign0(-0.0), 0.0);
        assert_eq!(sign0(2.0), 1.0);
        assert_eq!(sign0(-1e-300), -1.0);
        assert!(sign0(f64::NAN).is_nan());
    }
}
