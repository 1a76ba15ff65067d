//! Causal first-order low-pass (exponential smoothing), the reference's
//! `utilities/filters/low_pass.py` (`online_filter`):
//!
//! ```text
//! y[i] = α·x[i] + (1 − α)·y[i−1],   y[−1] = 0,   0 < α ≤ 1   (α = 1: unfiltered)
//! ```
//! The reference initialises its output with zeros and means this recursion (its line
//! multiplies the whole output array and raises); it equals
//! `scipy.signal.lfilter([α], [1, α − 1], x)`. The time constant is `dt·(1 − α)/α`.
//! [`LowPass::step`] is allocation free (one `f64` of state) for use on a control loop.

use super::error::{IdentError, bad, check_finite};

/// The accepted α, as text.
pub const ALPHA_RANGE: &str = "0 < alpha ≤ 1 (1 = unfiltered)";

/// A running first-order low-pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass {
    alpha: f64,
    y: f64,
}

impl LowPass {
    /// A filter with smoothing factor `alpha`, starting from `y[−1] = 0` like the reference.
    ///
    /// # Errors
    /// [`IdentError::Parameter`] naming `alpha` outside (0, 1].
    pub fn new(alpha: f64) -> Result<Self, IdentError> {
        if !(alpha > 0.0 && alpha <= 1.0) {
            return Err(bad("alpha", alpha, ALPHA_RANGE));
        }
        Ok(Self { alpha, y: 0.0 })
    }

    /// Start from `y[−1] = y0` instead (e.g. the first sample, to skip the start transient).
    pub fn starting_at(mut self, y0: f64) -> Self {
        self.y = y0;
        self
    }

    /// Filter one sample.
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        self.y = self.alpha * x + (1.0 - self.alpha) * self.y;
        self.y
    }

    /// The last output.
    pub fn value(&self) -> f64 {
        self.y
    }
}

/// The whole signal through a fresh [`LowPass`].
///
/// # Errors
/// [`IdentError::Parameter`] for a bad `alpha`, [`IdentError::NotFinite`] for a bad sample.
pub fn lowpass(x: &[f64], alpha: f64) -> Result<Vec<f64>, IdentError> {
    let mut f = LowPass::new(alpha)?;
    check_finite("the signal", x)?;
    Ok(x.iter().map(|&v| f.step(v)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_one_is_unfiltered_and_bad_alphas_are_named() {
        assert_eq!(lowpass(&[1.0, -2.0], 1.0).unwrap(), vec![1.0, -2.0]);
        for a in [0.0, -0.1, 1.5, f64::NAN] {
            assert!(lowpass(&[1.0], a).unwrap_err().to_string().starts_with("alpha"));
        }
        let y = lowpass(&[1.0, 1.0], 0.5).unwrap();
        assert_eq!(y, vec![0.5, 0.75]);
    }
}
