//! Spectral thresholding, the reference's `utilities/filters/fast_fourier_transform.py`:
//!
//! ```text
//! scipy_fft (relative)   w = scipy.fftpack.rfft(x)            [X₀, Re X₁, Im X₁, Re X₂, …]
//!                        w_i ← 0 where w_i² < max_i(w_i²) / smooth_freq
//!                        y = scipy.fftpack.irfft(w)
//! fast_fourier_transform X = numpy.fft.fft(x),  PSD_k = |X_k|²/n
//! (absolute PSD)         X_k ← 0 where PSD_k ≤ psd_min
//!                        y = Re numpy.fft.ifft(X)
//! ```
//! The relative form thresholds the real and imaginary parts of the packed real transform
//! separately, exactly as the reference does (so a component can keep its real part and lose
//! its imaginary one). The reference identifies with `smooth_freq` 200 for velocities and 50
//! for torques, and uses PSD bounds 30 (position), 100 (velocity) and 300 (torque).

use super::error::{IdentError, bad, check_finite};
use super::fft::{dft, dft_real};
use nalgebra::Complex;

/// `scipy_fft(x, smooth_freq)`: keep the packed coefficients whose square is at least
/// `1/smooth_freq` of the largest.
///
/// # Errors
/// [`IdentError::Parameter`] naming `smooth_freq` unless `1 ≤ smooth_freq < ∞` (below 1 nothing
/// would be kept), [`IdentError::NotFinite`] for a bad sample.
pub fn fft_relative(x: &[f64], smooth_freq: f64) -> Result<Vec<f64>, IdentError> {
    if !(smooth_freq.is_finite() && smooth_freq >= 1.0) {
        return Err(bad(
            "smooth_freq",
            smooth_freq,
            "1 ≤ smooth_freq, finite (the kept share of the peak power is 1/smooth_freq)",
        ));
    }
    check_finite("the signal", x)?;
    let mut w = pack(&dft_real(x));
    let max = w.iter().map(|v| v * v).fold(0.0, f64::max);
    let threshold = max / smooth_freq;
    for v in w.iter_mut() {
        if *v * *v < threshold {
            *v = 0.0;
        }
    }
    Ok(unpack_inverse(&w))
}

/// The PSD form: keep the frequencies with `|X_k|²/n > psd_min`.
///
/// # Errors
/// [`IdentError::Parameter`] naming `psd_min` unless `0 ≤ psd_min < ∞`,
/// [`IdentError::NotFinite`] for a bad sample.
pub fn fft_psd(x: &[f64], psd_min: f64) -> Result<Vec<f64>, IdentError> {
    if !(psd_min.is_finite() && psd_min >= 0.0) {
        return Err(bad("psd_min", psd_min, "0 ≤ psd_min, finite (in the signal's unit² per sample)"));
    }
    check_finite("the signal", x)?;
    let n = x.len() as f64;
    let mut spectrum = dft_real(x);
    for c in spectrum.iter_mut() {
        if c.norm_sqr() / n <= psd_min {
            *c = Complex::new(0.0, 0.0);
        }
    }
    Ok(dft(&spectrum, true).iter().map(|c| c.re).collect())
}

/// `scipy.fftpack.rfft`'s packing of a real signal's transform.
fn pack(spectrum: &[Complex<f64>]) -> Vec<f64> {
    (0..spectrum.len())
        .map(|i| {
            let k = i.div_ceil(2);
            if i == 0 {
                spectrum[0].re
            } else if i % 2 == 1 {
                spectrum[k].re
            } else {
                spectrum[k].im
            }
        })
        .collect()
}

/// `scipy.fftpack.irfft`: the real signal of a packed transform.
fn unpack_inverse(w: &[f64]) -> Vec<f64> {
    let n = w.len();
    let mut full = vec![Complex::new(0.0, 0.0); n];
    if n == 0 {
        return Vec::new();
    }
    full[0] = Complex::new(w[0], 0.0);
    for (i, &v) in w.iter().enumerate().skip(1) {
        let k = i.div_ceil(2);
        if i % 2 == 1 {
            full[k].re = v;
        } else {
            full[k].im = v;
        }
    }
    for k in 1..n.div_ceil(2) {
        full[n - k] = full[k].conj();
    }
    dft(&full, true).iter().map(|c| c.re).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pure_tone_survives_and_noise_below_it_goes() {
        let n = 200;
        let tone: Vec<f64> = (0..n).map(|i| (2.0 * std::f64::consts::PI * 5.0 * i as f64 / n as f64).sin()).collect();
        let noisy: Vec<f64> =
            tone.iter().enumerate().map(|(i, v)| v + 0.01 * ((i * 7919) % 13) as f64 / 13.0).collect();
        let y = fft_relative(&noisy, 100.0).unwrap();
        assert!(y.iter().zip(&tone).all(|(a, b)| (a - b).abs() < 0.02));
        let y = fft_psd(&noisy, 1.0).unwrap();
        assert!(y.iter().zip(&tone).all(|(a, b)| (a - b).abs() < 0.02));
        for odd in [7usize, 8] {
            let x: Vec<f64> = (0..odd).map(|i| i as f64).collect();
            let back = unpack_inverse(&pack(&dft_real(&x)));
            assert!(back.iter().zip(&x).all(|(a, b)| (a - b).abs() < 1e-12), "n = {odd}");
        }
    }

    #[test]
    fn thresholds_outside_their_range_are_named() {
        assert!(fft_relative(&[1.0, 2.0], 0.5).unwrap_err().to_string().starts_with("smooth_freq"));
        assert!(fft_psd(&[1.0, 2.0], -1.0).unwrap_err().to_string().starts_with("psd_min"));
    }
}
