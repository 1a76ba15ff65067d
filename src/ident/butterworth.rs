//! Digital low-pass Butterworth design, the steps of `scipy.signal.butter(order, cutoff)`
//! (reference `utilities/filters/butterworth.py`, `data_filter`):
//!
//! ```text
//! analog prototype (buttap):  p_k = −exp(iπ·m/(2N)),  m = −N+1, −N+3, …, N−1,  no zeros, gain 1
//! pre-warp (fs = 2):          ω = 4·tan(π·W/2)               W = cutoff / Nyquist, 0 < W < 1
//! low-pass (lp2lp_zpk):       p_k ← ω·p_k,  k = ω^N
//! bilinear (bilinear_zpk):    z_k = (4 + p_k)/(4 − p_k),  N zeros at −1,  k ← k·Re(1/Π(4 − p_k))
//! polynomials (zpk2tf):       b = k·(z + 1)^N (binomial coefficients),  a = Re Π (z − z_k)
//! ```
//! The arithmetic follows scipy's order, so coefficients agree to rounding (≈ 1e-16).
//! Orders 1 … [`MAX_ORDER`]: higher orders in transfer-function form lose accuracy at low
//! cutoffs (scipy itself recommends second-order sections there).

use super::error::{IdentError, bad};
use super::iir::{IirCoeffs, MAX_ORDER, MAX_TAPS};
use nalgebra::Complex;

/// A low-pass Butterworth specification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Butterworth {
    /// Filter order N (1 … [`MAX_ORDER`]).
    pub order: usize,
    /// Cutoff as a fraction of the Nyquist frequency, 0 < W < 1 (0.2 at 200 Hz sampling is 20 Hz).
    pub cutoff: f64,
}

impl Butterworth {
    /// The accepted cutoff range, as text.
    pub const CUTOFF_RANGE: &'static str = "0 < cutoff < 1, a fraction of the Nyquist frequency";

    /// A checked specification.
    ///
    /// # Errors
    /// [`IdentError::Parameter`] naming `order` (outside 1 … 8) or `cutoff` (outside (0, 1)).
    pub fn new(order: usize, cutoff: f64) -> Result<Self, IdentError> {
        if !(1..=MAX_ORDER).contains(&order) {
            return Err(bad("order", order, format!("1 ≤ order ≤ {MAX_ORDER}")));
        }
        if !(cutoff > 0.0 && cutoff < 1.0) {
            return Err(bad("cutoff", cutoff, Self::CUTOFF_RANGE));
        }
        Ok(Self { order, cutoff })
    }

    /// The transfer function `(b, a)` of `scipy.signal.butter(order, cutoff)`.
    pub fn coefficients(&self) -> IirCoeffs {
        let n = self.order;
        let warped = 4.0 * (std::f64::consts::PI * self.cutoff / 2.0).tan();
        let mut poles = [Complex::new(0.0, 0.0); MAX_ORDER];
        let fs2 = Complex::new(4.0, 0.0);
        let mut denominator = Complex::new(1.0, 0.0);
        for (k, p) in poles.iter_mut().take(n).enumerate() {
            let m = -(n as f64) + 1.0 + 2.0 * k as f64;
            let theta = std::f64::consts::PI * m / (2.0 * n as f64);
            let analog = -Complex::new(theta.cos(), theta.sin()) * warped;
            denominator *= fs2 - analog;
            *p = (fs2 + analog) / (fs2 - analog);
        }
        let gain = warped.powi(n as i32) * (Complex::new(1.0, 0.0) / denominator).re;
        // a = poly(p): successive convolution with (1, −p_k), complex, then the real part
        let mut a = [Complex::new(0.0, 0.0); MAX_TAPS];
        a[0] = Complex::new(1.0, 0.0);
        for (k, p) in poles.iter().take(n).enumerate() {
            for j in (1..=k + 1).rev() {
                a[j] -= a[j - 1] * p;
            }
        }
        let mut b = [0.0; MAX_TAPS];
        let mut binomial = 1.0;
        for (j, bj) in b.iter_mut().take(n + 1).enumerate() {
            *bj = gain * binomial;
            binomial = binomial * (n - j) as f64 / (j + 1) as f64;
        }
        let mut a_re = [0.0; MAX_TAPS];
        for (re, c) in a_re.iter_mut().zip(a) {
            *re = c.re;
        }
        IirCoeffs::from_normalised(b, a_re, n + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn third_order_at_a_fifth_of_nyquist_is_scipys() {
        // scipy.signal.butter(3, 0.2)
        let c = Butterworth::new(3, 0.2).unwrap().coefficients();
        let b = [0.018098933007514428, 0.05429679902254328, 0.05429679902254328, 0.018098933007514428];
        let a = [1.0, -1.7600418803431688, 1.182893262037831, -0.27805991763454646];
        for (x, y) in c.b().iter().zip(b).chain(c.a().iter().zip(a)) {
            assert!((x - y).abs() < 1e-15, "{x} vs {y}");
        }
        assert!((c.dc_gain() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_orders_and_cutoffs_are_named() {
        for (o, w, name) in [(0, 0.2, "order"), (9, 0.2, "order"), (3, 0.0, "cutoff"), (3, 1.0, "cutoff")] {
            let e = Butterworth::new(o, w).unwrap_err().to_string();
            assert!(e.starts_with(name), "{e}");
        }
        assert!(Butterworth::new(3, f64::NAN).is_err());
    }
}
