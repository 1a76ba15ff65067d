//! `[estimation]`: how the controllers see the velocity (the runtime's `estimate` module does
//! it; the raw reply is still what the safety checks and the recordings use).
//!
//! | key | default | accepted |
//! |---|---|---|
//! | `velocity` | `"raw"` | `raw`, `running_mean`, `lowpass`, `kalman` |
//! | `window` | 10 | 1 ≤ n ≤ 64 (running_mean: replies averaged, the reference's 10) |
//! | `cutoff_hz` | 20 | 0 < f ≤ 10 000 (lowpass) |
//! | `kalman_q_pos`, `kalman_q_vel` | 1e-6, 1e-2 | 0 < q ≤ 1e6 (process noise densities, rad²/s, rad²/s³) |
//! | `kalman_r_pos`, `kalman_r_vel` | 0.001, 0.05 | 0 < σ ≤ 100 (measurement σ, rad, rad/s) |

use super::check::{Bound, Locator, integer, invalid, number};
use super::error::ConfigError;
use super::raw::{Field, RawEstimation};

/// The longest running mean.
pub const MAX_WINDOW: usize = 64;

/// The estimator's settings (validated in the profile).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "velocity")]
pub enum Estimation {
    /// The reply's velocity.
    Raw,
    /// The reference's running mean over the previous `window` replies.
    RunningMean {
        /// Samples, 1…[`MAX_WINDOW`].
        window: usize,
    },
    /// A first-order low-pass.
    Lowpass {
        /// Cut-off, Hz.
        cutoff_hz: f64,
    },
    /// An extended Kalman filter on the plant model.
    Kalman {
        /// Process noise spectral density of θ, rad²/s.
        q_pos: f64,
        /// Process noise spectral density of θ̇, rad²/s³.
        q_vel: f64,
        /// Measurement σ of θ, rad.
        r_pos: f64,
        /// Measurement σ of θ̇, rad/s.
        r_vel: f64,
    },
}

/// Validate `[estimation]`.
pub fn validate_estimation(loc: &dyn Locator, e: &RawEstimation) -> Result<Estimation, ConfigError> {
    let num = |field: &str, f: &Option<Field<f64>>, d: f64, hi: f64| {
        f.as_ref()
            .map_or(Ok(d), |f| number(loc, &format!("estimation.{field}"), f, Bound::Open(0.0), Bound::Closed(hi), ""))
    };
    Ok(match e.velocity.as_ref().map(|f| (f.get_ref().as_str(), f)) {
        None | Some(("raw", _)) => Estimation::Raw,
        Some(("running_mean", _)) => Estimation::RunningMean {
            window: e
                .window
                .as_ref()
                .map_or(Ok(10), |f| integer(loc, "estimation.window", f, 1, MAX_WINDOW as i64, "replies"))?
                as usize,
        },
        Some(("lowpass", _)) => Estimation::Lowpass { cutoff_hz: num("cutoff_hz", &e.cutoff_hz, 20.0, 10_000.0)? },
        Some(("kalman", _)) => Estimation::Kalman {
            q_pos: num("kalman_q_pos", &e.kalman_q_pos, 1e-6, 1e6)?,
            q_vel: num("kalman_q_vel", &e.kalman_q_vel, 1e-2, 1e6)?,
            r_pos: num("kalman_r_pos", &e.kalman_r_pos, 0.001, 100.0)?,
            r_vel: num("kalman_r_vel", &e.kalman_r_vel, 0.05, 100.0)?,
        },
        Some((_, f)) => {
            let why = "is not an estimator (accepted: \"raw\", \"running_mean\", \"lowpass\", \"kalman\")";
            return Err(invalid(loc, "estimation.velocity", f, why.into()));
        }
    })
}
