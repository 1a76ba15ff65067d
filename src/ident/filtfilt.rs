//! Zero-phase filtering: `scipy.signal.filtfilt(b, a, x)` with its defaults (`method='pad'`,
//! `padtype='odd'`, `padlen = 3·max(len(a), len(b))`), as the reference's
//! `utilities/filters/butterworth.py` (`data_filter`) and `model/system_identification.py` use it.
//!
//! ```text
//! ext  = [2x₀ − x[padlen…1],  x,  2x_{n−1} − x[n−2…n−1−padlen]]     odd extension, both ends
//! fwd  = lfilter(b, a, ext, zi = lfilter_zi·ext₀)
//! bwd  = lfilter(b, a, reverse(fwd), zi = lfilter_zi·fwd_last)
//! y    = reverse(bwd)[padlen … padlen+n]
//! ```
//! The combined filter has zero phase and twice the order. The input needs more than `padlen`
//! samples (13 for a third-order filter), as scipy requires.

use super::butterworth::Butterworth;
use super::error::{IdentError, check_finite};
use super::iir::{IirCoeffs, IirFilter, require_steady};

/// `scipy.signal.filtfilt(b, a, x)` (default odd padding).
///
/// # Errors
/// [`IdentError::TooShort`] when `x` has at most `padlen` samples, [`IdentError::NotFinite`]
/// for a NaN or infinite sample, [`IdentError::Parameter`] for a filter with a pole at z = 1.
pub fn filtfilt(c: &IirCoeffs, x: &[f64]) -> Result<Vec<f64>, IdentError> {
    let pad = 3 * c.taps();
    let n = x.len();
    if n <= pad {
        return Err(IdentError::TooShort {
            parameter: "order",
            value: (c.taps() - 1).to_string(),
            min: pad + 1,
            len: n,
            why: "zero-phase filtering pads 3·(order + 1) samples at each end, mirrored from inside the signal",
        });
    }
    check_finite("the signal", x)?;
    require_steady(c)?;
    let mut ext = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
    ext.extend_from_slice(x);
    ext.extend((0..pad).map(|j| 2.0 * x[n - 1] - x[n - 2 - j]));
    IirFilter::settled_at(*c, ext[0]).run_in_place(&mut ext);
    ext.reverse();
    IirFilter::settled_at(*c, ext[0]).run_in_place(&mut ext);
    ext.reverse();
    ext.truncate(pad + n);
    ext.drain(..pad);
    Ok(ext)
}

/// Zero-phase Butterworth low-pass (`data_filter(x, order, cutoff)` of the reference).
///
/// # Errors
/// As [`filtfilt`].
pub fn butter_filtfilt(spec: &Butterworth, x: &[f64]) -> Result<Vec<f64>, IdentError> {
    filtfilt(&spec.coefficients(), x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_passes_unchanged() {
        let c = Butterworth::new(3, 0.2).unwrap().coefficients();
        let flat = filtfilt(&c, &[1.5; 40]).unwrap();
        assert!(flat.iter().all(|v| (v - 1.5).abs() < 1e-12), "{flat:?}");
    }

    #[test]
    fn a_short_signal_is_refused_with_the_length_it_needs() {
        let c = Butterworth::new(3, 0.2).unwrap().coefficients();
        let e = filtfilt(&c, &[0.0; 12]).unwrap_err().to_string();
        assert!(e.contains("at least 13 samples") && e.contains("has 12"), "{e}");
        assert!(filtfilt(&c, &[0.0; 13]).is_ok());
    }
}
