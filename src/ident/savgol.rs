//! Savitzky–Golay smoothing, `scipy.signal.savgol_filter(x, window, polyorder, mode='nearest')`
//! as the reference's `utilities/filters/savitzky_golay.py` calls it:
//!
//! ```text
//! c      = the least-norm solution of A·c = e₀,  A_kj = u_j^k,  u_j = j/h,  j = −h … h,  h = (window−1)/2
//! y[i]   = Σ_j c_j · x[clamp(i + j, 0, n−1)]          (mode 'nearest': the edge samples repeat)
//! ```
//! `c` are the weights that evaluate, at the window's centre, the least-squares polynomial of
//! degree `polyorder` through the window (scipy's `savgol_coeffs`, which solves the same
//! system with `lstsq` on unscaled positions; scaling by `h` leaves `c` unchanged and keeps the
//! Vandermonde matrix well conditioned). Solved with a QR factorisation of `Aᵀ`:
//! `Aᵀ = Q·R ⇒ c = Q·R⁻ᵀ·e₀`. The delay of the equivalent causal filter is `h·dt`.

use super::error::{IdentError, bad, check_finite};
use nalgebra::{DMatrix, DVector};

/// The highest accepted polynomial order.
pub const MAX_POLYORDER: usize = 20;

/// The weights of a `window`-point, degree-`polyorder` smoothing (`savgol_coeffs`).
///
/// # Errors
/// [`IdentError::Parameter`] naming `window` (even, or 0) or `polyorder` (≥ window, or above
/// [`MAX_POLYORDER`]).
pub fn savgol_coeffs(window: usize, polyorder: usize) -> Result<Vec<f64>, IdentError> {
    if window == 0 || window.is_multiple_of(2) {
        return Err(bad(
            "window",
            window,
            "an odd number of samples, window ≥ 1 (the window is centred on each sample)",
        ));
    }
    if polyorder >= window || polyorder > MAX_POLYORDER {
        return Err(bad(
            "polyorder",
            polyorder,
            format!("0 ≤ polyorder < window ({window}) and polyorder ≤ {MAX_POLYORDER}"),
        ));
    }
    let h = (window / 2) as f64;
    let scale = if h > 0.0 { h } else { 1.0 };
    let at = DMatrix::from_fn(window, polyorder + 1, |j, k| ((j as f64 - h) / scale).powi(k as i32));
    let qr = at.qr();
    let mut e0 = DVector::zeros(polyorder + 1);
    e0[0] = 1.0;
    let u = qr
        .r()
        .transpose()
        .solve_lower_triangular(&e0)
        .ok_or_else(|| bad("polyorder", polyorder, "an order the window's positions determine"))?;
    Ok((qr.q() * u).iter().copied().collect())
}

/// Smooth `x` (`savgol_filter(..., mode='nearest')`).
///
/// # Errors
/// As [`savgol_coeffs`], and [`IdentError::TooShort`] when the window is longer than the signal,
/// [`IdentError::NotFinite`] for a bad sample.
pub fn savgol(x: &[f64], window: usize, polyorder: usize) -> Result<Vec<f64>, IdentError> {
    let c = savgol_coeffs(window, polyorder)?;
    if window > x.len() {
        return Err(IdentError::TooShort {
            parameter: "window",
            value: window.to_string(),
            min: window,
            len: x.len(),
            why: "the Savitzky–Golay window must fit in the signal",
        });
    }
    check_finite("the signal", x)?;
    let n = x.len() as isize;
    let h = (window / 2) as isize;
    Ok((0..n)
        .map(|i| c.iter().enumerate().map(|(j, cj)| cj * x[(i + j as isize - h).clamp(0, n - 1) as usize]).sum::<f64>())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn five_point_quadratic_weights_are_the_classic_ones() {
        let c = savgol_coeffs(5, 2).unwrap();
        let expect = [-3.0, 12.0, 17.0, 12.0, -3.0].map(|v| v / 35.0);
        for (a, b) in c.iter().zip(expect) {
            assert!((a - b).abs() < 1e-14, "{c:?}");
        }
    }

    #[test]
    fn polynomials_up_to_the_order_pass_unchanged_inside() {
        let x: Vec<f64> = (0..40).map(|i| 0.5 - 0.2 * i as f64 + 0.01 * (i * i) as f64).collect();
        let y = savgol(&x, 9, 2).unwrap();
        for i in 4..36 {
            assert!((x[i] - y[i]).abs() < 1e-10, "{i}");
        }
    }

    #[test]
    fn even_windows_long_windows_and_high_orders_are_refused() {
        assert!(savgol(&[0.0; 10], 4, 2).unwrap_err().to_string().starts_with("window = 4"));
        assert!(savgol(&[0.0; 10], 11, 2).unwrap_err().to_string().contains("has 10"));
        assert!(savgol(&[0.0; 10], 5, 5).unwrap_err().to_string().starts_with("polyorder = 5"));
    }
}
