//! Errors of the configuration layer.

use thiserror::Error;

/// Everything that can be wrong with a profile, preset or override.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// File path.
        path: String,
        /// OS error.
        source: std::io::Error,
    },
    /// TOML syntax, a wrong type or an unknown key.
    #[error("{location}: {message}")]
    Parse {
        /// `file:line:column`.
        location: String,
        /// What the TOML parser reported.
        message: String,
    },
    /// A value outside its accepted range.
    #[error("{location}: '{field}' = {value} {reason}")]
    Invalid {
        /// `file:line:column` or `--set key=value`.
        location: String,
        /// Dotted field name, e.g. `pendulum.mass_kg`.
        field: String,
        /// The offending value as written.
        value: String,
        /// Why it is rejected, including the accepted range.
        reason: String,
    },
    /// A required field is absent.
    #[error("{path}: missing required field '{field}' ({hint})")]
    Missing {
        /// File path.
        path: String,
        /// Dotted field name.
        field: String,
        /// What is expected.
        hint: String,
    },
    /// A malformed `--set` argument.
    #[error("--set {text}: {reason}")]
    BadOverride {
        /// The argument as given.
        text: String,
        /// What is wrong.
        reason: String,
    },
}
