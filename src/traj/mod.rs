//! Typed trajectories and their CSV files.
//!
//! * [`Trajectory`] — validated columns `time_s`, `pos_rad`, `vel_rad_s`, `torque_nm`
//!   (equal lengths, ≥ 1 row, finite, strictly increasing time) with summary statistics;
//! * [`Trajectory::sample`] / [`TrajCursor`] — sampling at any time (Hermite position and
//!   velocity, linear torque; rules in [`sample`]);
//! * [`read_csv`] / [`parse_csv`] / [`write_csv`] / [`to_csv_string`] — the DFKI reference
//!   CSV formats, written byte-compatibly with numpy's `%.18e` ([`fmt_e18`]);
//! * [`TrajError`] — every failure, located as `file:line`;
//! * [`Funnel`] — the reference's funnel CSV (ρ and S per knot of a TVLQR's nominal).
//!
//! File formats, sampling rules and error messages are described in `docs/trajectories.md`.

pub mod csv_io;
pub mod error;
pub mod funnel_csv;
pub mod numfmt;
pub mod sample;
pub mod trajectory;

pub use csv_io::{parse_csv, read_csv, to_csv_string, write_csv, write_csv_to};
pub use error::{ACCEPTED_COLUMNS, Location, TrajError};
pub use funnel_csv::{Funnel, FunnelFileError};
pub use numfmt::{fmt_e18, write_e18};
pub use sample::TrajCursor;
pub use trajectory::{TrajPoint, Trajectory};
