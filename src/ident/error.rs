//! [`IdentError`]: every way a filter or an identification can refuse its input.
//!
//! Messages name the parameter (as the `pendulum filter` / `pendulum sysid` flags spell it,
//! without the dashes), the value given and the accepted range, e.g.
//! `cutoff = 1.2 is out of range (accepted: 0 < cutoff < 1, a fraction of the Nyquist frequency)`.

/// A refused filter parameter, signal or recording.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentError {
    /// A parameter outside its accepted range.
    #[error("{parameter} = {value} is out of range (accepted: {accepted})")]
    Parameter {
        /// The parameter's name (`cutoff`, `window`, …).
        parameter: &'static str,
        /// The value given, as text.
        value: String,
        /// The accepted range, as text.
        accepted: String,
    },
    /// The signal is shorter than the parameter needs.
    #[error("{parameter} = {value} needs at least {min} samples, the signal has {len} ({why})")]
    TooShort {
        /// The parameter that sets the length needed.
        parameter: &'static str,
        /// Its value, as text.
        value: String,
        /// Samples needed.
        min: usize,
        /// Samples given.
        len: usize,
        /// Why that many.
        why: &'static str,
    },
    /// A column with another length than the time column.
    #[error("column '{column}' has {len} samples, 'time' has {expected} (accepted: columns of equal length)")]
    Length {
        /// The column.
        column: &'static str,
        /// Its length.
        len: usize,
        /// The time column's length.
        expected: usize,
    },
    /// A NaN or infinite sample.
    #[error("sample {index}: {column} = {value} is not finite (accepted: finite numbers)")]
    NotFinite {
        /// The column.
        column: &'static str,
        /// 0-based sample index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Time that does not increase.
    #[error("sample {index}: time {time_s} s does not increase after {prev_s} s (accepted: strictly increasing time)")]
    Time {
        /// 0-based sample index.
        index: usize,
        /// The previous time, s.
        prev_s: f64,
        /// This time, s.
        time_s: f64,
    },
    /// The regressor has (numerically) dependent columns: the data cannot tell the
    /// parameters apart.
    #[error(
        "the data does not excite the model: the regressor's condition number is {condition} \
         (accepted: below {max:e}); {hint}"
    )]
    NotExcited {
        /// The condition number found.
        condition: f64,
        /// The largest accepted.
        max: f64,
        /// What to record instead.
        hint: &'static str,
    },
    /// A profile snippet cannot represent the identified parameters.
    #[error("cannot write a [pendulum] profile: {0}")]
    Profile(String),
}

/// Shorthand for [`IdentError::Parameter`].
pub(crate) fn bad(parameter: &'static str, value: impl std::fmt::Display, accepted: impl Into<String>) -> IdentError {
    IdentError::Parameter { parameter, value: value.to_string(), accepted: accepted.into() }
}

/// Refuse a NaN or infinite sample of `column`.
pub(crate) fn check_finite(column: &'static str, x: &[f64]) -> Result<(), IdentError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(IdentError::NotFinite { column, index, value: x[index] }),
        None => Ok(()),
    }
}
