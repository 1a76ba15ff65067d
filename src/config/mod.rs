//! Typed configuration: bench profiles (`profiles/*.toml`) and `--set` overrides.
//!
//! Files are parsed into raw serde types (`deny_unknown_fields`, every value with its span),
//! overrides are merged in, and the result is validated into [`Profile`]. Every error names
//! the file, line and column (or the override), the field, the value and the accepted range.

pub mod check;
pub mod error;
pub mod estimation;
pub mod overrides;
pub mod profile;
pub mod raw;
pub mod source;
pub mod virtual_section;

pub use error::ConfigError;
pub use estimation::Estimation;
pub use overrides::Override;
pub use profile::{
    BUILTIN_SIM_PROFILE, ConsoleConfig, LoopConfig, MotorBackend, MotorConfig, Profile, RecordingConfig, SafetyLimits,
    SimMotorConfig, SimNoise,
};
pub use source::SourceText;
pub use virtual_section::VirtualConfig;
