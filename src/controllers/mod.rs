//! Controllers: the [`Controller`] trait and one law per file.

pub mod traits;

pub use traits::{ControlError, Controller, Measurement, Output, ZeroTorque, check_measurement, finite_torque};
