//! Time derivatives of sampled signals, `numpy.gradient(f, t)` (the default `edge_order=1`), as
//! the reference's `model/system_identification.py` differentiates position and velocity:
//!
//! ```text
//! interior   f'_i = a·f_{i−1} + b·f_i + c·f_{i+1},   h₁ = t_i − t_{i−1},  h₂ = t_{i+1} − t_i
//!            a = −h₂/(h₁(h₁+h₂)),  b = (h₂ − h₁)/(h₁h₂),  c = h₁/(h₂(h₁+h₂))   (second order)
//! uniform    f'_i = (f_{i+1} − f_{i−1}) / (2h)         (numpy's branch when every step is equal)
//! edges      f'_0 = (f_1 − f_0)/h,  f'_{n−1} = (f_{n−1} − f_{n−2})/h   (first order)
//! ```

use super::error::{IdentError, check_finite};

/// `numpy.gradient(f, t)`.
///
/// # Errors
/// [`IdentError::Length`] for columns of different lengths, [`IdentError::TooShort`] below two
/// samples, [`IdentError::Time`] for time that does not increase, [`IdentError::NotFinite`].
pub fn gradient(f: &[f64], t: &[f64]) -> Result<Vec<f64>, IdentError> {
    let n = t.len();
    if f.len() != n {
        return Err(IdentError::Length { column: "the signal", len: f.len(), expected: n });
    }
    if n < 2 {
        return Err(IdentError::TooShort {
            parameter: "samples",
            value: n.to_string(),
            min: 2,
            len: n,
            why: "a derivative needs two samples",
        });
    }
    check_increasing(t)?;
    check_finite("the signal", f)?;
    let dx: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mut out = vec![0.0; n];
    if dx.iter().all(|&d| d == dx[0]) {
        let h = dx[0];
        for i in 1..n - 1 {
            out[i] = (f[i + 1] - f[i - 1]) / (2.0 * h);
        }
    } else {
        for i in 1..n - 1 {
            let (h1, h2) = (dx[i - 1], dx[i]);
            let a = -h2 / (h1 * (h1 + h2));
            let b = (h2 - h1) / (h1 * h2);
            let c = h1 / (h2 * (h1 + h2));
            out[i] = a * f[i - 1] + b * f[i] + c * f[i + 1];
        }
    }
    out[0] = (f[1] - f[0]) / dx[0];
    out[n - 1] = (f[n - 1] - f[n - 2]) / dx[n - 2];
    Ok(out)
}

/// Refuse non-finite or non-increasing time.
pub fn check_increasing(t: &[f64]) -> Result<(), IdentError> {
    check_finite("time", t)?;
    for (i, w) in t.windows(2).enumerate() {
        if w[1] <= w[0] {
            return Err(IdentError::Time { index: i + 1, prev_s: w[0], time_s: w[1] });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quadratic_is_differentiated_exactly_inside_on_any_grid() {
        let t = [0.0, 0.1, 0.25, 0.3, 0.5];
        let f: Vec<f64> = t.iter().map(|x| 3.0 * x * x - x).collect();
        let g = gradient(&f, &t).unwrap();
        for i in 1..4 {
            assert!((g[i] - (6.0 * t[i] - 1.0)).abs() < 1e-12, "{i}: {}", g[i]);
        }
        assert!((g[0] - (f[1] - f[0]) / 0.1).abs() < 1e-12);
    }

    #[test]
    fn bad_time_is_located() {
        let e = gradient(&[0.0, 1.0, 2.0], &[0.0, 0.1, 0.1]).unwrap_err().to_string();
        assert!(e.starts_with("sample 2: time 0.1 s does not increase"), "{e}");
    }
}
