//! One filter with its parameters, applied to a signal: what `pendulum filter --method` runs.
//!
//! | method | parameters | reference |
//! |---|---|---|
//! | [`Filter::Butterworth`] | order, cutoff | `butterworth.py` (`filtfilt`, zero phase) |
//! | [`Filter::LowPass`] | alpha | `low_pass.py` (causal, first order) |
//! | [`Filter::MovingAverage`] | window, form | `running_mean.py`, `motor_control_loop.py` |
//! | [`Filter::SavGol`] | window, polyorder | `savitzky_golay.py` (`mode='nearest'`) |
//! | [`Filter::Fft`] | smooth_freq | `fast_fourier_transform.py` (`scipy_fft`) |
//! | [`Filter::Psd`] | psd_min | `fast_fourier_transform.py` (`fast_fourier_transform`) |

use super::butterworth::Butterworth;
use super::error::IdentError;
use super::filtfilt::butter_filtfilt;
use super::lowpass::lowpass;
use super::moving_average::{Form, moving_average};
use super::savgol::savgol;
use super::spectral::{fft_psd, fft_relative};

/// A filter and its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Filter {
    /// Zero-phase Butterworth low-pass.
    Butterworth(Butterworth),
    /// First-order causal low-pass `y = α·x + (1 − α)·y₋₁`.
    LowPass {
        /// Smoothing factor, 0 < α ≤ 1.
        alpha: f64,
    },
    /// Moving average.
    MovingAverage {
        /// Samples per window.
        window: usize,
        /// Valid, realtime or previous.
        form: Form,
    },
    /// Savitzky–Golay.
    SavGol {
        /// Odd window length, samples.
        window: usize,
        /// Polynomial order, < window.
        polyorder: usize,
    },
    /// Relative spectral threshold.
    Fft {
        /// Keep coefficients with a square ≥ max/smooth_freq.
        smooth_freq: f64,
    },
    /// Absolute PSD threshold.
    Psd {
        /// Keep frequencies with |X|²/n > psd_min.
        psd_min: f64,
    },
}

impl Filter {
    /// Filter `x` (the valid moving average returns `n − window + 1` samples, the rest `n`).
    ///
    /// # Errors
    /// The filter's own ([`IdentError`] naming the parameter).
    pub fn apply(&self, x: &[f64]) -> Result<Vec<f64>, IdentError> {
        match *self {
            Filter::Butterworth(spec) => butter_filtfilt(&spec, x),
            Filter::LowPass { alpha } => lowpass(x, alpha),
            Filter::MovingAverage { window, form } => moving_average(x, window, form),
            Filter::SavGol { window, polyorder } => savgol(x, window, polyorder),
            Filter::Fft { smooth_freq } => fft_relative(x, smooth_freq),
            Filter::Psd { psd_min } => fft_psd(x, psd_min),
        }
    }

    /// The method and its parameters, as the command line spells them.
    pub fn describe(&self) -> String {
        match *self {
            Filter::Butterworth(b) => format!("butterworth (zero phase), order {}, cutoff {}", b.order, b.cutoff),
            Filter::LowPass { alpha } => format!("lowpass (causal, first order), alpha {alpha}"),
            Filter::MovingAverage { window, form } => format!("moving-average ({}), window {window}", form.as_str()),
            Filter::SavGol { window, polyorder } => format!("savgol (nearest), window {window}, polyorder {polyorder}"),
            Filter::Fft { smooth_freq } => format!("fft, smooth-freq {smooth_freq}"),
            Filter::Psd { psd_min } => format!("fft (PSD threshold), psd-min {psd_min}"),
        }
    }
}
