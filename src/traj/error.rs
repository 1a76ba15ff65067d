//! [`TrajError`]: everything that can go wrong building, reading or writing a trajectory.
//!
//! CSV errors carry a [`Location`] (`file:line`, 1-based) so messages read like compiler
//! diagnostics, e.g. `data/x.csv:7: column 'vel' value 'nan' is not finite`. Errors from
//! [`Trajectory::new`](super::Trajectory::new) carry a 0-based row index instead.

use super::numfmt::fmt_short;
use std::fmt;
use std::path::PathBuf;

/// Where in the input an error was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// A line of a named CSV source (file path or caller-chosen name), 1-based.
    Line {
        /// The file path or source name given to the reader.
        source_name: String,
        /// 1-based line number.
        line: u64,
    },
    /// A 0-based row index of in-memory columns (from `Trajectory::new`).
    Row(usize),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Line { source_name, line } => write!(f, "{source_name}:{line}"),
            Self::Row(row) => write!(f, "row {row}"),
        }
    }
}

/// Column names accepted in a CSV header (case-insensitive, surrounding spaces ignored).
pub const ACCEPTED_COLUMNS: &str = "time|des_time, pos|position|des_pos, \
     vel|velocity|des_vel, torque|tau|des_tau";

/// An invalid trajectory, a malformed CSV source, or an I/O failure.
#[derive(Debug, thiserror::Error)]
pub enum TrajError {
    /// Reading or writing a file failed.
    #[error("{}: {op} failed: {source}", path.display())]
    Io {
        /// The file that could not be read or written.
        path: PathBuf,
        /// `"read"` or `"write"`.
        op: &'static str,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The source is empty or contains only whitespace.
    #[error("{at}: file is empty (expected a header such as 'time,pos,vel,torque')")]
    EmptyFile {
        /// Always line 1 of the source.
        at: Location,
    },
    /// The first line is data, not column names.
    #[error(
        "{at}: missing header: first line '{first_line}' contains only numbers \
             (expected a header such as 'time,pos,vel,torque')"
    )]
    MissingHeader {
        /// The header line.
        at: Location,
        /// The offending first line, fields re-joined with ','.
        first_line: String,
    },
    /// A required column is absent from the header.
    #[error("{at}: missing required column '{column}' (found: {found})")]
    MissingColumn {
        /// The header line.
        at: Location,
        /// Canonical name of the missing column (`time`, `pos`, `vel` or `torque`).
        column: &'static str,
        /// The header fields that were present, comma separated.
        found: String,
    },
    /// A header field is not one of [`ACCEPTED_COLUMNS`].
    #[error("{at}: unknown column '{column}' (accepted: {ACCEPTED_COLUMNS})")]
    UnknownColumn {
        /// The header line.
        at: Location,
        /// The header field as written.
        column: String,
    },
    /// Two header fields name the same quantity (e.g. `pos` and `position`).
    #[error("{at}: duplicate column '{column}' (same quantity as '{first}')")]
    DuplicateColumn {
        /// The header line.
        at: Location,
        /// The second header field, as written.
        column: String,
        /// The first header field naming the same quantity, as written.
        first: String,
    },
    /// A data row has a different number of fields than the header.
    #[error("{at}: expected {expected} fields, got {got}")]
    RaggedRow {
        /// The offending line.
        at: Location,
        /// Number of header fields.
        expected: usize,
        /// Number of fields on this line.
        got: usize,
    },
    /// A field is not a floating-point number.
    #[error("{at}: column '{column}' value '{value}' is not a number")]
    BadNumber {
        /// The offending line.
        at: Location,
        /// Column name as written in the header.
        column: String,
        /// The field text.
        value: String,
    },
    /// A value is NaN or infinite.
    #[error("{at}: column '{column}' value '{value}' is not finite")]
    NotFinite {
        /// The offending line or row.
        at: Location,
        /// Column name (as written in the header, or canonical for in-memory data).
        column: String,
        /// The value as written (CSV) or formatted (in-memory).
        value: String,
    },
    /// Time does not strictly increase from one row to the next.
    #[error(
        "{at}: time {} s is not after previous time {} s (time must strictly increase)",
        fmt_short(*.time_s),
        fmt_short(*.prev_time_s)
    )]
    NonIncreasingTime {
        /// The offending line or row.
        at: Location,
        /// Time of the previous row, s.
        prev_time_s: f64,
        /// Time of this row, s.
        time_s: f64,
    },
    /// The source has a header but no data rows.
    #[error("{at}: header only, no data rows")]
    NoDataRows {
        /// The header line.
        at: Location,
    },
    /// A file with fewer rows than a trajectory needs.
    #[error("{at}: {rows} data row, a trajectory file needs at least {min} (accepted: ≥ {min} rows)")]
    TooFewRows {
        /// The header line.
        at: Location,
        /// Data rows found.
        rows: usize,
        /// Rows required.
        min: usize,
    },
    /// A negative time in a file.
    #[error("{at}: time {} s is negative (accepted: times ≥ 0 s)", fmt_short(*.time_s))]
    NegativeTime {
        /// The offending line.
        at: Location,
        /// The time, s.
        time_s: f64,
    },
    /// Two rows closer in time than any sampled trajectory has them.
    #[error(
        "{at}: time {} s is only {} s after previous time {} s (accepted: steps ≥ {min_s:e} s)",
        fmt_short(*.time_s),
        fmt_short(*.step_s),
        fmt_short(*.prev_time_s)
    )]
    StepTooSmall {
        /// The offending line.
        at: Location,
        /// Time of the previous row, s.
        prev_time_s: f64,
        /// Time of this row, s.
        time_s: f64,
        /// The difference, s.
        step_s: f64,
        /// The smallest accepted step, s.
        min_s: f64,
    },
    /// A torque no pendulum actuator delivers.
    #[error("{at}: column '{column}' value '{value}' is out of range (accepted: |τ| ≤ {max_nm} N·m)")]
    TorqueOutOfRange {
        /// The offending line.
        at: Location,
        /// Column name as written in the header.
        column: String,
        /// The field text.
        value: String,
        /// The bound, N·m.
        max_nm: f64,
    },
    /// The CSV reader rejected the input (should not happen for UTF-8 text).
    #[error("{at}: malformed CSV: {detail}")]
    Malformed {
        /// Where the reader stopped.
        at: Location,
        /// The reader's message.
        detail: String,
    },
    /// In-memory columns have different lengths.
    #[error("column lengths differ: time {time}, pos {pos}, vel {vel}, torque {torque}")]
    LengthMismatch {
        /// Length of the time column.
        time: usize,
        /// Length of the position column.
        pos: usize,
        /// Length of the velocity column.
        vel: usize,
        /// Length of the torque column.
        torque: usize,
    },
    /// In-memory columns have no rows.
    #[error("trajectory has no rows (at least 1 is required)")]
    Empty,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn location_display() {
        let at = Location::Line { source_name: "data/x.csv".into(), line: 7 };
        assert_eq!(at.to_string(), "data/x.csv:7");
        assert_eq!(Location::Row(3).to_string(), "row 3");
    }

    #[test]
    fn message_style() {
        let at = Location::Line { source_name: "data/x.csv".into(), line: 7 };
        let e = TrajError::NotFinite { at, column: "vel".into(), value: "nan".into() };
        assert_eq!(e.to_string(), "data/x.csv:7: column 'vel' value 'nan' is not finite");
    }

    #[test]
    fn error_is_reasonably_small() {
        assert!(std::mem::size_of::<TrajError>() <= 128);
    }
}
