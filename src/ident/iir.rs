//! IIR filters in the transposed direct form II, as `scipy.signal.lfilter` runs them, and the
//! steady-state initial conditions of `scipy.signal.lfilter_zi`.
//!
//! ```text
//! y[n]     = b₀·x[n] + z₀
//! z_i      = z_{i+1} + b_{i+1}·x[n] − a_{i+1}·y[n]      i = 0 … taps−3
//! z_{last} = b_{taps−1}·x[n] − a_{taps−1}·y[n]           (a₀ = 1 after normalisation)
//! ```
//! `zi` solves `zi = A·zi + B` with `A = companion(a)ᵀ`, `B = b[1:] − a[1:]·b₀`: the state in
//! which a constant input 1 gives the constant output `Σb/Σa` (scipy's `_signaltools.py`, solved
//! the same way: a pivoted elimination of `I − A`).
//!
//! Coefficients live in fixed arrays of [`MAX_TAPS`], so [`IirFilter::step`] is allocation free
//! and usable on a control loop.

use super::error::{IdentError, bad};

/// The highest filter order (Butterworth designs are limited to it).
pub const MAX_ORDER: usize = 8;
/// Coefficients per polynomial at [`MAX_ORDER`].
pub const MAX_TAPS: usize = MAX_ORDER + 1;

/// Numerator `b` and denominator `a` of a digital filter, `a₀ = 1`, both `taps` long.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IirCoeffs {
    b: [f64; MAX_TAPS],
    a: [f64; MAX_TAPS],
    taps: usize,
}

impl IirCoeffs {
    /// `b` and `a` (padded with zeros to a common length, then divided by `a₀`).
    ///
    /// # Errors
    /// [`IdentError::Parameter`] for empty or longer than [`MAX_TAPS`] polynomials, `a₀ = 0`
    /// or a non-finite coefficient.
    pub fn new(b: &[f64], a: &[f64]) -> Result<Self, IdentError> {
        let taps = b.len().max(a.len());
        if b.is_empty() || a.is_empty() || taps > MAX_TAPS {
            return Err(bad("taps", taps, format!("1 ≤ taps ≤ {MAX_TAPS} coefficients in b and in a")));
        }
        if b.iter().chain(a).any(|v| !v.is_finite()) {
            return Err(bad("coefficients", "a non-finite value", "finite numbers"));
        }
        if a[0] == 0.0 {
            return Err(bad("a[0]", 0, "a[0] ≠ 0"));
        }
        let mut c = Self { b: [0.0; MAX_TAPS], a: [0.0; MAX_TAPS], taps };
        for (i, v) in b.iter().enumerate() {
            c.b[i] = v / a[0];
        }
        for (i, v) in a.iter().enumerate() {
            c.a[i] = v / a[0];
        }
        Ok(c)
    }

    /// Already normalised coefficients (`a₀ = 1`, `taps ≤ MAX_TAPS`, entries past `taps` zero).
    pub(crate) fn from_normalised(b: [f64; MAX_TAPS], a: [f64; MAX_TAPS], taps: usize) -> Self {
        Self { b, a, taps: taps.clamp(1, MAX_TAPS) }
    }

    /// The numerator.
    pub fn b(&self) -> &[f64] {
        &self.b[..self.taps]
    }

    /// The denominator (`a₀ = 1`).
    pub fn a(&self) -> &[f64] {
        &self.a[..self.taps]
    }

    /// Coefficients per polynomial (order + 1).
    pub fn taps(&self) -> usize {
        self.taps
    }

    /// The DC gain `Σb / Σa` (infinite for a pole at z = 1).
    pub fn dc_gain(&self) -> f64 {
        self.b().iter().sum::<f64>() / self.a().iter().sum::<f64>()
    }

    /// `scipy.signal.lfilter_zi(b, a)`: the state (`taps − 1` values, the rest 0) of the step
    /// response's steady state for a unit input, solving `(I − A)·zi = B` by Gaussian
    /// elimination with partial pivoting (as scipy's `linalg.solve`). `None` for a pole at
    /// z = 1 (`I − A` singular).
    pub fn steady_state(&self) -> Option<[f64; MAX_ORDER]> {
        let (a, b) = (self.a(), self.b());
        let mut zi = [0.0; MAX_ORDER];
        let n = self.taps - 1;
        if n == 0 {
            return Some(zi);
        }
        // I − companion(a)ᵀ: first column 1 + a₁, a₂, …; −1 on the superdiagonal.
        let mut m = [[0.0; MAX_ORDER]; MAX_ORDER];
        for i in 0..n {
            m[i][i] = 1.0;
            m[i][0] += a[i + 1];
            if i + 1 < n {
                m[i][i + 1] = -1.0;
            }
            zi[i] = b[i + 1] - a[i + 1] * b[0];
        }
        for col in 0..n {
            let pivot = (col..n).max_by(|&x, &y| m[x][col].abs().total_cmp(&m[y][col].abs()))?;
            if m[pivot][col] == 0.0 || !m[pivot][col].is_finite() {
                return None;
            }
            m.swap(col, pivot);
            zi.swap(col, pivot);
            for row in col + 1..n {
                let (above, below) = m.split_at_mut(row);
                let (pivot_row, target) = (&above[col], &mut below[0]);
                let f = target[col] / pivot_row[col];
                if f != 0.0 {
                    for (t, p) in target[col..n].iter_mut().zip(&pivot_row[col..n]) {
                        *t -= f * p;
                    }
                    zi[row] -= f * zi[col];
                }
            }
        }
        for row in (0..n).rev() {
            let mut v = zi[row];
            for k in row + 1..n {
                v -= m[row][k] * zi[k];
            }
            zi[row] = v / m[row][row];
        }
        zi.iter().all(|v| v.is_finite()).then_some(zi)
    }
}

/// A running filter: coefficients and the delay state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IirFilter {
    c: IirCoeffs,
    z: [f64; MAX_ORDER],
}

impl IirFilter {
    /// The filter at rest (zero state: `lfilter` without `zi`).
    pub fn new(c: IirCoeffs) -> Self {
        Self { c, z: [0.0; MAX_ORDER] }
    }

    /// The filter in the steady state of a constant input `x0` (`lfilter_zi · x0`); at rest
    /// when the filter has a pole at z = 1.
    pub fn settled_at(c: IirCoeffs, x0: f64) -> Self {
        let mut f = Self::new(c);
        if let Some(zi) = c.steady_state() {
            for (z, zi) in f.z.iter_mut().zip(zi) {
                *z = zi * x0;
            }
        }
        f
    }

    /// Filter one sample (allocation free).
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        let (b, a, n) = (&self.c.b, &self.c.a, self.c.taps);
        let y = self.z[0] + b[0] * x;
        if n > 1 {
            for i in 0..n - 2 {
                self.z[i] = self.z[i + 1] + x * b[i + 1] - y * a[i + 1];
            }
            self.z[n - 2] = x * b[n - 1] - y * a[n - 1];
        }
        y
    }

    /// Filter `data` in place.
    pub fn run_in_place(&mut self, data: &mut [f64]) {
        for v in data.iter_mut() {
            *v = self.step(*v);
        }
    }
}

/// `scipy.signal.lfilter(b, a, x)` from rest.
pub fn lfilter(c: &IirCoeffs, x: &[f64]) -> Vec<f64> {
    let mut f = IirFilter::new(*c);
    x.iter().map(|&v| f.step(v)).collect()
}

/// Refuse a filter whose `a₀` normalisation left it unusable for a steady start.
pub(crate) fn require_steady(c: &IirCoeffs) -> Result<[f64; MAX_ORDER], IdentError> {
    c.steady_state().ok_or_else(|| bad("a", "a polynomial with Σa = 0", "a filter without a pole at z = 1"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_settled_filter_passes_a_constant_unchanged_in_dc_gain() {
        let c = IirCoeffs::new(&[0.2, 0.3, 0.1], &[1.0, -0.5, 0.1]).unwrap();
        let mut f = IirFilter::settled_at(c, 2.0);
        for _ in 0..10 {
            assert!((f.step(2.0) - 2.0 * c.dc_gain()).abs() < 1e-14);
        }
    }

    #[test]
    fn coefficients_are_normalised_and_checked() {
        let c = IirCoeffs::new(&[2.0], &[2.0, 1.0]).unwrap();
        assert_eq!(c.b(), &[1.0, 0.0]);
        assert_eq!(c.a(), &[1.0, 0.5]);
        assert!(IirCoeffs::new(&[1.0], &[0.0, 1.0]).unwrap_err().to_string().contains("a[0]"));
        assert!(IirCoeffs::new(&[1.0; 10], &[1.0]).unwrap_err().to_string().contains("taps"));
    }

    #[test]
    fn a_first_order_recursion_matches_its_formula() {
        let alpha = 0.3;
        let c = IirCoeffs::new(&[alpha], &[1.0, alpha - 1.0]).unwrap();
        let x = [1.0, 2.0, -1.0, 0.5];
        let y = lfilter(&c, &x);
        let mut prev = 0.0;
        for (xi, yi) in x.iter().zip(&y) {
            prev = alpha * xi + (1.0 - alpha) * prev;
            assert!((prev - yi).abs() < 1e-15);
        }
    }
}
