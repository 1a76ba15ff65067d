//! Moving averages, the reference's `utilities/filters/running_mean.py` and the velocity
//! filter of `controllers/motor_control_loop.py`:
//!
//! ```text
//! valid     y[k] = mean(x[k … k+N−1]),          k = 0 … n−N       (data_filter: cumsum differences)
//! realtime  y[i] = mean(x[max(0, i−N+1) … i])                      (data_filter_realtime_1: a list
//!                                                                     of the last N samples)
//! previous  y[i] = mean(x[max(0, i−N) … i−1]),  y[0] = 0           (the motor loop's
//!                                                                     np.mean(meas_vel[max(0, i-10):i]))
//! ```
//! The valid form has `n − N + 1` samples (the window must fit in the signal); the other two
//! are causal and as long as the input. [`RunningMean`] keeps the last N samples in a ring
//! allocated once at construction, so its `step` is allocation free; the running sum is
//! re-added from the ring every N steps, so rounding never accumulates past one window.

use super::error::{IdentError, bad, check_finite};

/// Which moving average.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// `n − N + 1` means of whole windows (no partial windows).
    Valid,
    /// Causal: the mean of the last N samples including the current one.
    Realtime,
    /// Causal: the mean of the N samples before the current one (0 for the first).
    Previous,
}

impl Form {
    /// The name used on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Form::Valid => "valid",
            Form::Realtime => "realtime",
            Form::Previous => "previous",
        }
    }
}

/// The mean of the last `window` samples pushed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunningMean {
    ring: Vec<f64>,
    head: usize,
    len: usize,
    sum: f64,
}

impl RunningMean {
    /// An empty mean over up to `window` samples.
    ///
    /// # Errors
    /// [`IdentError::Parameter`] naming `window` when it is 0.
    pub fn new(window: usize) -> Result<Self, IdentError> {
        if window == 0 {
            return Err(bad("window", 0, "window ≥ 1 sample"));
        }
        Ok(Self { ring: vec![0.0; window], head: 0, len: 0, sum: 0.0 })
    }

    /// Push a sample and return the mean of the last `window` (fewer at the start).
    #[inline]
    pub fn push(&mut self, x: f64) -> f64 {
        let n = self.ring.len();
        if self.len == n {
            self.sum -= self.ring[self.head];
        } else {
            self.len += 1;
        }
        self.ring[self.head] = x;
        self.sum += x;
        self.head += 1;
        if self.head == n {
            self.head = 0;
            // re-add from the ring: bounded rounding however long the signal
            self.sum = self.ring[..self.len].iter().sum();
        }
        self.mean()
    }

    /// The current mean (0 before the first sample).
    pub fn mean(&self) -> f64 {
        if self.len == 0 { 0.0 } else { self.sum / self.len as f64 }
    }
}

/// The moving average of `x` over `window` samples in the given form.
///
/// # Errors
/// [`IdentError::Parameter`] for `window = 0`, [`IdentError::TooShort`] when the valid form's
/// window is longer than the signal, [`IdentError::NotFinite`] for a bad sample.
pub fn moving_average(x: &[f64], window: usize, form: Form) -> Result<Vec<f64>, IdentError> {
    let mut mean = RunningMean::new(window)?;
    check_finite("the signal", x)?;
    Ok(match form {
        Form::Valid => {
            if window > x.len() {
                return Err(IdentError::TooShort {
                    parameter: "window",
                    value: window.to_string(),
                    min: window,
                    len: x.len(),
                    why: "the valid moving average needs one whole window",
                });
            }
            let mut out = Vec::with_capacity(x.len() + 1 - window);
            for (i, &v) in x.iter().enumerate() {
                let m = mean.push(v);
                if i + 1 >= window {
                    out.push(m);
                }
            }
            out
        }
        Form::Realtime => x.iter().map(|&v| mean.push(v)).collect(),
        Form::Previous => x
            .iter()
            .map(|&v| {
                let before = mean.mean();
                mean.push(v);
                before
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_forms_on_a_short_signal() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(moving_average(&x, 2, Form::Valid).unwrap(), vec![1.5, 2.5, 3.5]);
        assert_eq!(moving_average(&x, 2, Form::Realtime).unwrap(), vec![1.0, 1.5, 2.5, 3.5]);
        assert_eq!(moving_average(&x, 2, Form::Previous).unwrap(), vec![0.0, 1.0, 1.5, 2.5]);
        assert_eq!(moving_average(&x, 4, Form::Valid).unwrap(), vec![2.5]);
    }

    #[test]
    fn a_window_longer_than_the_signal_or_zero_is_refused() {
        let e = moving_average(&[1.0, 2.0], 3, Form::Valid).unwrap_err().to_string();
        assert!(e.starts_with("window = 3") && e.contains("has 2"), "{e}");
        assert!(moving_average(&[1.0], 0, Form::Realtime).unwrap_err().to_string().starts_with("window"));
    }

    #[test]
    fn a_long_run_does_not_drift() {
        let mut m = RunningMean::new(7).unwrap();
        for i in 0..100_000 {
            m.push(1e6 + (i % 13) as f64 * 0.1);
        }
        let tail: f64 = (100_000 - 7..100_000).map(|i| 1e6 + (i % 13) as f64 * 0.1).sum::<f64>() / 7.0;
        assert!((m.mean() - tail).abs() < 1e-9);
    }
}
