//! Filters and system identification, the reference's `utilities/filters/` and
//! `model/system_identification.py` (docs/identification.md).
//!
//! * filters — [`filtfilt()`] (zero-phase, scipy's odd padding) of [`butterworth`] designs
//!   (`scipy.signal.butter`) on [`iir`] (`lfilter`, `lfilter_zi`); [`lowpass`] (first-order,
//!   causal); [`moving_average`] (valid and real-time forms); [`savgol`] (Savitzky–Golay,
//!   `mode='nearest'`); [`spectral`] thresholds on the [`fft`]; [`method`] picks one by name;
//!   [`gradient`] is `numpy.gradient`. The online forms ([`iir::IirFilter`],
//!   [`lowpass::LowPass`], [`moving_average::RunningMean`]) step without allocating.
//! * identification — [`model`] (τ = J·q̈ + m·cₓ·g·sin q + F_v·q̇ + F_c·atan(100·q̇) + offset),
//!   [`sysid`] (the reference's filter chain and the fit), [`bounded_lsq`] (exact bounded least
//!   squares), [`snippet`] (the result as a `[pendulum]` profile section).
//!
//! Pure functions of their inputs; every bad parameter is an [`IdentError`] naming it.

pub mod bounded_lsq;
pub mod butterworth;
pub mod error;
pub mod fft;
pub mod filtfilt;
pub mod gradient;
pub mod iir;
pub mod lowpass;
pub mod method;
pub mod model;
pub mod moving_average;
pub mod savgol;
pub mod snippet;
pub mod spectral;
pub mod sysid;

pub use butterworth::Butterworth;
pub use error::IdentError;
pub use filtfilt::{butter_filtfilt, filtfilt};
pub use method::Filter;
pub use model::ModelParams;
pub use moving_average::Form;
pub use sysid::{Identification, Options, Recording, Velocity, identify};
