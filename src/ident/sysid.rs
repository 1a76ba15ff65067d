//! System identification of the pendulum from one recording, the reference's
//! `model/system_identification.py` (`filter_data`, then `analyse_plant`):
//!
//! ```text
//! q̇   = gradient(q, t)                                   ("vel_grad_butter": position differentiated, unfiltered)
//! q̈   = filtfilt(butter(3, 0.1), gradient(filtfilt(butter(3, 0.2), v_meas), t))   ("acc_grad_2butter")
//! τ_f = filtfilt(butter(3, 0.1), τ_meas)                   ("tau_butter")
//! p   = argmin ½‖Φ·p − τ_f‖²  within the bounds,  Φ rows φ(q, q̇, q̈) of [`super::model`]
//! ```
//! The chain is the reference's (`gradient` is `numpy.gradient`, the filters scipy's defaults:
//! odd padding of 3·(order+1) samples). One deviation is offered, not the default:
//! [`Velocity::Filtered`] low-passes the differentiated position with the velocity filter
//! (what the reference's name `vel_grad_butter` announces and its code does not do); the
//! unfiltered derivative of a noisy position biases F_c low and F_v high (errors in the
//! regressor: docs/identification.md). The bounded least squares is [`super::bounded_lsq`],
//! exact where the reference iterates. Fit quality: RMS residual against the filtered and the
//! raw torque, R² of the filtered torque, cond₂(Φ) and the standard errors
//! `σ·√diag((ΦᵀΦ)⁻¹)` with `σ² = ‖r‖²/(n − 5)`. Those treat the residuals as white; after a
//! 0.1-Nyquist low-pass they are strongly correlated, so the standard errors are lower bounds
//! (roughly √(1/0.1) ≈ 3× too small), useful to compare runs, not as confidence intervals.

use super::bounded_lsq::solve_bounded;
use super::butterworth::Butterworth;
use super::error::{IdentError, bad, check_finite};
use super::filtfilt::butter_filtfilt;
use super::gradient::{check_increasing, gradient};
use super::model::{BOUNDS, ModelParams, regressor_row};
use nalgebra::{DMatrix, DVector};

/// The measured velocity's low-pass (`vel_butter`).
pub const VELOCITY_FILTER: Butterworth = Butterworth { order: 3, cutoff: 0.2 };
/// The acceleration's low-pass (`acc_grad_2butter`).
pub const ACCELERATION_FILTER: Butterworth = Butterworth { order: 3, cutoff: 0.1 };
/// The torque's low-pass (`tau_butter`).
pub const TORQUE_FILTER: Butterworth = Butterworth { order: 3, cutoff: 0.1 };
/// The fewest samples: the filters' odd padding needs 3·(3 + 1) + 1.
pub const MIN_SAMPLES: usize = 13;

/// What to record when the data cannot tell the parameters apart.
const EXCITE_HINT: &str = "record swings of both signs over a range of speeds and accelerations, e.g. \
                           `pendulum run --controller sysid-excitation --csv FILE`";

/// Where the regressor's q̇ comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Velocity {
    /// `gradient(q, t)`, unfiltered: the reference's `vel_grad_butter`.
    #[default]
    Gradient,
    /// `filtfilt(butter(3, 0.2), gradient(q, t))`.
    Filtered,
}

impl Velocity {
    /// The name on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Velocity::Gradient => "gradient",
            Velocity::Filtered => "filtered",
        }
    }
}

/// The identification's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// g of the regressor, m/s² (0 < g ≤ 100).
    pub gravity_m_s2: f64,
    /// The regressor's q̇.
    pub velocity: Velocity,
}

impl Default for Options {
    /// The reference's: g 9.81, unfiltered position derivative.
    fn default() -> Self {
        Self { gravity_m_s2: super::model::STANDARD_GRAVITY_M_S2, velocity: Velocity::Gradient }
    }
}

/// The measured columns of one run.
#[derive(Debug, Clone, Copy)]
pub struct Recording<'a> {
    /// Time, s (strictly increasing).
    pub time_s: &'a [f64],
    /// Measured position, rad.
    pub pos_rad: &'a [f64],
    /// Measured velocity, rad/s.
    pub vel_rad_s: &'a [f64],
    /// Measured torque, N·m.
    pub torque_nm: &'a [f64],
}

/// The regressor's signals and the model's prediction, sample by sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Signals {
    /// q̇ of the regressor: the position differentiated (and filtered with
    /// [`Velocity::Filtered`]), rad/s.
    pub vel_rad_s: Vec<f64>,
    /// The measured velocity low-passed, rad/s.
    pub vel_filtered_rad_s: Vec<f64>,
    /// q̈ of the regressor, rad/s².
    pub acc_rad_s2: Vec<f64>,
    /// The filtered torque fitted, N·m.
    pub torque_filtered_nm: Vec<f64>,
    /// The identified model's torque, N·m.
    pub torque_predicted_nm: Vec<f64>,
}

/// How well the model fits.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FitQuality {
    /// Samples fitted.
    pub samples: usize,
    /// RMS of filtered − predicted torque, N·m.
    pub rms_residual_nm: f64,
    /// RMS of raw measured − predicted torque, N·m.
    pub rms_residual_raw_nm: f64,
    /// 1 − SS_res/SS_tot of the filtered torque.
    pub r_squared: f64,
    /// cond₂ of the regressor Φ.
    pub condition_number: f64,
}

/// The result of [`identify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The parameters.
    pub params: ModelParams,
    /// Their standard errors (white-residual approximation: see the module doc).
    pub std_errors: ModelParams,
    /// Per parameter: −1 at its lower bound, 1 at its upper bound, 0 inside.
    pub at_bound: [i8; 5],
    /// Fit quality.
    pub quality: FitQuality,
    /// The filtered signals and the prediction.
    pub signals: Signals,
}

/// Identify `[J, m·cₓ, F_v, F_c, offset]` from `rec`.
///
/// # Errors
/// [`IdentError::Length`], [`IdentError::TooShort`] (fewer than [`MIN_SAMPLES`]),
/// [`IdentError::NotFinite`], [`IdentError::Time`] for bad columns, [`IdentError::Parameter`]
/// for a gravity outside (0, 100] m/s², [`IdentError::NotExcited`] for data that does not
/// determine the parameters.
pub fn identify(rec: &Recording<'_>, options: &Options) -> Result<Identification, IdentError> {
    let gravity_m_s2 = options.gravity_m_s2;
    if !(gravity_m_s2 > 0.0 && gravity_m_s2 <= 100.0) {
        return Err(bad("gravity_m_s2", gravity_m_s2, "0 < g ≤ 100 m/s²"));
    }
    check(rec)?;
    let t = rec.time_s;
    let vel_filtered = butter_filtfilt(&VELOCITY_FILTER, rec.vel_rad_s)?;
    let vel = match options.velocity {
        Velocity::Gradient => gradient(rec.pos_rad, t)?,
        Velocity::Filtered => butter_filtfilt(&VELOCITY_FILTER, &gradient(rec.pos_rad, t)?)?,
    };
    let acc = butter_filtfilt(&ACCELERATION_FILTER, &gradient(&vel_filtered, t)?)?;
    let torque = butter_filtfilt(&TORQUE_FILTER, rec.torque_nm)?;
    let n = t.len();
    let phi = DMatrix::from_fn(n, 5, |i, j| regressor_row(rec.pos_rad[i], vel[i], acc[i], gravity_m_s2)[j]);
    let y = DVector::from_column_slice(&torque);
    let fit = solve_bounded(&phi, &y, &BOUNDS, EXCITE_HINT)?;
    let p = [fit.p[0], fit.p[1], fit.p[2], fit.p[3], fit.p[4]];
    let params = ModelParams::from_array(p);
    let predicted: Vec<f64> = (0..n).map(|i| params.torque_nm(rec.pos_rad[i], vel[i], acc[i], gravity_m_s2)).collect();
    let ss_res: f64 = torque.iter().zip(&predicted).map(|(a, b)| (a - b).powi(2)).sum();
    let ss_raw: f64 = rec.torque_nm.iter().zip(&predicted).map(|(a, b)| (a - b).powi(2)).sum();
    let mean = torque.iter().sum::<f64>() / n as f64;
    let ss_tot: f64 = torque.iter().map(|v| (v - mean).powi(2)).sum();
    let sigma2 = ss_res / (n - 5).max(1) as f64;
    let mut se = [0.0; 5];
    if let Some(r_inv) = fit.r.clone().try_inverse() {
        for (i, s) in se.iter_mut().enumerate() {
            *s = (sigma2 * r_inv.row(i).norm_squared()).sqrt();
        }
    }
    let mut at_bound = [0i8; 5];
    at_bound.copy_from_slice(&fit.active);
    Ok(Identification {
        params,
        std_errors: ModelParams::from_array(se),
        at_bound,
        quality: FitQuality {
            samples: n,
            rms_residual_nm: (ss_res / n as f64).sqrt(),
            rms_residual_raw_nm: (ss_raw / n as f64).sqrt(),
            r_squared: if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { 0.0 },
            condition_number: fit.condition,
        },
        signals: Signals {
            vel_rad_s: vel,
            vel_filtered_rad_s: vel_filtered,
            acc_rad_s2: acc,
            torque_filtered_nm: torque,
            torque_predicted_nm: predicted,
        },
    })
}

/// Equal lengths, enough samples, finite values, increasing time.
fn check(rec: &Recording<'_>) -> Result<(), IdentError> {
    let n = rec.time_s.len();
    for (column, c) in [("position", rec.pos_rad), ("velocity", rec.vel_rad_s), ("torque", rec.torque_nm)] {
        if c.len() != n {
            return Err(IdentError::Length { column, len: c.len(), expected: n });
        }
        check_finite(column, c)?;
    }
    if n < MIN_SAMPLES {
        return Err(IdentError::TooShort {
            parameter: "samples",
            value: n.to_string(),
            min: MIN_SAMPLES,
            len: n,
            why: "the third-order zero-phase filters pad 12 samples at each end",
        });
    }
    check_increasing(rec.time_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exact model response: the fit must return the parameters it was made with.
    #[test]
    fn noise_free_data_of_the_model_gives_its_parameters_back() {
        let truth = ModelParams::from_array([0.06, 0.1, 0.05, 0.0, 0.02]);
        let n = 2000;
        let dt = 0.005;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let q: Vec<f64> = t.iter().map(|t| 0.8 * (1.3 * t).sin() + 0.4 * (3.1 * t).sin()).collect();
        let v: Vec<f64> = t.iter().map(|t| 0.8 * 1.3 * (1.3 * t).cos() + 0.4 * 3.1 * (3.1 * t).cos()).collect();
        let a: Vec<f64> = t.iter().map(|t| -0.8 * 1.69 * (1.3 * t).sin() - 0.4 * 9.61 * (3.1 * t).sin()).collect();
        let tau: Vec<f64> = (0..n).map(|i| truth.torque_nm(q[i], v[i], a[i], 9.81)).collect();
        let id = identify(&Recording { time_s: &t, pos_rad: &q, vel_rad_s: &v, torque_nm: &tau }, &Options::default())
            .unwrap();
        let got = id.params.to_array();
        for (k, (g, w)) in got.iter().zip(truth.to_array()).enumerate() {
            assert!((g - w).abs() < 2e-3 * (1.0 + w.abs()), "{k}: {g} vs {w}");
        }
        assert_eq!(id.at_bound[3], -1, "F_c = 0 sits on its bound");
        assert!(id.quality.r_squared > 0.999);
    }

    #[test]
    fn a_resting_pendulum_is_refused_as_not_exciting() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        let z = vec![0.0; 100];
        let e = identify(&Recording { time_s: &t, pos_rad: &z, vel_rad_s: &z, torque_nm: &z }, &Options::default())
            .unwrap_err();
        assert!(matches!(e, IdentError::NotExcited { .. }), "{e}");
        assert!(
            identify(
                &Recording { time_s: &t[..5], pos_rad: &z[..5], vel_rad_s: &z[..5], torque_nm: &z[..5] },
                &Options::default()
            )
            .unwrap_err()
            .to_string()
            .contains("at least 13")
        );
    }
}
