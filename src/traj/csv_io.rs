//! Reading and writing trajectory CSV files.
//!
//! Reading accepts the DFKI reference formats — `time,pos,vel,torque` (trajectory files) and
//! `time,position,velocity,torque` (measured data) — plus the aliases in
//! [`ACCEPTED_COLUMNS`](super::ACCEPTED_COLUMNS), in any column order, case-insensitive, with
//! spaces around fields. Values may use any Rust `f64` syntax (`1`, `.5`, `2e-3`,
//! `1.000000000000000021e-02`). A file also has to be a physical trajectory: at least
//! [`MIN_ROWS`] rows, times ≥ 0 that increase by at least [`MIN_STEP_S`], torques within
//! ±[`MAX_ABS_TORQUE_NM`]. Every rejection is a [`TrajError`] naming `file:line`.
//!
//! Writing always produces `time,pos,vel,torque` with numbers formatted like numpy's
//! `np.savetxt` default `%.18e`, so re-writing a numpy-written file is byte-identical.

use std::fmt;
use std::path::Path;

use csv::{ReaderBuilder, StringRecord, Trim};

use super::error::{Location, TrajError};
use super::numfmt::write_e18;
use super::trajectory::{COLUMN_NAMES, Trajectory};

/// A trajectory file has at least this many data rows (sampling needs a segment).
pub const MIN_ROWS: usize = 2;
/// The smallest time step between rows of a file, s (10× finer than any controller samples).
pub const MIN_STEP_S: f64 = 1e-6;
/// The largest |torque| in a file, N·m (two orders above any pendulum motor's peak).
pub const MAX_ABS_TORQUE_NM: f64 = 1000.0;

/// Header names (compared ASCII case-insensitively) and the quantity each maps to
/// (index into `[time, pos, vel, torque]`).
/// Keep in sync with [`ACCEPTED_COLUMNS`](super::ACCEPTED_COLUMNS).
const ALIASES: [(&str, usize); 11] = [
    ("time", 0),
    ("des_time", 0),
    ("pos", 1),
    ("position", 1),
    ("des_pos", 1),
    ("vel", 2),
    ("velocity", 2),
    ("des_vel", 2),
    ("torque", 3),
    ("tau", 3),
    ("des_tau", 3),
];

/// Reads a trajectory CSV file; errors are located as `path:line`.
///
/// # Errors
/// [`TrajError::Io`] if the file cannot be read (or is not UTF-8), otherwise any error
/// of [`parse_csv`].
pub fn read_csv(path: impl AsRef<Path>) -> Result<Trajectory, TrajError> {
    let path = path.as_ref();
    if let Some(text) = crate::bundle::read(path) {
        return parse_csv(text, &path.display().to_string());
    }
    let text =
        std::fs::read_to_string(path).map_err(|source| TrajError::Io { path: path.to_owned(), op: "read", source })?;
    parse_csv(&text, &path.display().to_string())
}

/// Parses trajectory CSV text; `source_name` (usually the path) prefixes error messages.
///
/// # Errors
/// [`TrajError::EmptyFile`], [`TrajError::MissingHeader`], [`TrajError::MissingColumn`],
/// [`TrajError::UnknownColumn`], [`TrajError::DuplicateColumn`], [`TrajError::RaggedRow`],
/// [`TrajError::BadNumber`], [`TrajError::NotFinite`], [`TrajError::NonIncreasingTime`],
/// [`TrajError::NegativeTime`], [`TrajError::StepTooSmall`], [`TrajError::TorqueOutOfRange`],
/// [`TrajError::NoDataRows`], [`TrajError::TooFewRows`] or [`TrajError::Malformed`].
pub fn parse_csv(text: &str, source_name: &str) -> Result<Trajectory, TrajError> {
    let at = |line: u64| Location::Line { source_name: source_name.to_owned(), line };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(TrajError::EmptyFile { at: at(1) });
    }
    let mut reader =
        ReaderBuilder::new().has_headers(false).flexible(true).trim(Trim::All).from_reader(text.as_bytes());
    let mut record = StringRecord::new();
    let malformed = |e: csv::Error| TrajError::Malformed {
        at: at(e.position().map_or(1, csv::Position::line)),
        detail: e.to_string(),
    };
    if !reader.read_record(&mut record).map_err(malformed)? {
        return Err(TrajError::EmptyFile { at: at(1) });
    }
    let header_line = line_of(&record);
    let header = Header::parse(&record, || at(header_line))?;
    let mut columns: [Vec<f64>; 4] = Default::default();
    while reader.read_record(&mut record).map_err(malformed)? {
        let line = line_of(&record);
        let row = header.parse_row(&record, || at(line))?;
        check_row(&row, columns[0].last().copied(), || at(line), &header.names[3], &record[header.field_of[3]])?;
        for (column, value) in columns.iter_mut().zip(row) {
            column.push(value);
        }
    }
    match columns[0].len() {
        0 => return Err(TrajError::NoDataRows { at: at(header_line) }),
        rows if rows < MIN_ROWS => return Err(TrajError::TooFewRows { at: at(header_line), rows, min: MIN_ROWS }),
        _ => {}
    }
    let [time_s, pos_rad, vel_rad_s, torque_nm] = columns;
    // Every row was checked above, so this cannot fail; kept as the single source of truth.
    Trajectory::new(time_s, pos_rad, vel_rad_s, torque_nm)
}

/// The file bounds of one row `[time, pos, vel, torque]` after the row before it (at `prev`).
fn check_row(
    row: &[f64; 4],
    prev: Option<f64>,
    at: impl Fn() -> Location,
    torque_name: &str,
    torque_text: &str,
) -> Result<(), TrajError> {
    let time_s = row[0];
    if time_s < 0.0 {
        return Err(TrajError::NegativeTime { at: at(), time_s });
    }
    if let Some(prev_time_s) = prev {
        if time_s <= prev_time_s {
            return Err(TrajError::NonIncreasingTime { at: at(), prev_time_s, time_s });
        }
        let step_s = time_s - prev_time_s;
        if step_s < MIN_STEP_S {
            return Err(TrajError::StepTooSmall { at: at(), prev_time_s, time_s, step_s, min_s: MIN_STEP_S });
        }
    }
    if row[3].abs() > MAX_ABS_TORQUE_NM {
        let (column, value) = (torque_name.to_owned(), torque_text.to_owned());
        return Err(TrajError::TorqueOutOfRange { at: at(), column, value, max_nm: MAX_ABS_TORQUE_NM });
    }
    Ok(())
}

/// 1-based line number where `record` starts.
fn line_of(record: &StringRecord) -> u64 {
    record.position().map_or(1, csv::Position::line)
}

/// The header: which field holds each quantity, and its name as written.
struct Header {
    /// Field index of `[time, pos, vel, torque]`.
    field_of: [usize; 4],
    /// Header names as written, by quantity.
    names: [String; 4],
    /// Number of header fields.
    n_fields: usize,
}

impl Header {
    fn parse(record: &StringRecord, at: impl Fn() -> Location) -> Result<Self, TrajError> {
        if record.iter().all(|field| field.parse::<f64>().is_ok()) {
            let first_line = record.iter().collect::<Vec<_>>().join(",");
            return Err(TrajError::MissingHeader { at: at(), first_line });
        }
        let mut slots: [Option<(usize, &str)>; 4] = [None; 4];
        for (field, name) in record.iter().enumerate() {
            let kind = ALIASES
                .iter()
                .find(|(alias, _)| alias.eq_ignore_ascii_case(name))
                .map(|&(_, kind)| kind)
                .ok_or_else(|| TrajError::UnknownColumn { at: at(), column: name.to_owned() })?;
            if let Some((_, first)) = slots[kind] {
                return Err(TrajError::DuplicateColumn { at: at(), column: name.to_owned(), first: first.to_owned() });
            }
            slots[kind] = Some((field, name));
        }
        let mut field_of = [0; 4];
        let mut names: [String; 4] = Default::default();
        for (kind, slot) in slots.iter().enumerate() {
            let &(field, name) = slot.as_ref().ok_or_else(|| TrajError::MissingColumn {
                at: at(),
                column: COLUMN_NAMES[kind],
                found: record.iter().collect::<Vec<_>>().join(", "),
            })?;
            field_of[kind] = field;
            names[kind] = name.to_owned();
        }
        Ok(Self { field_of, names, n_fields: record.len() })
    }

    /// Parses one data record into `[time, pos, vel, torque]`, each finite.
    fn parse_row(&self, record: &StringRecord, at: impl Fn() -> Location) -> Result<[f64; 4], TrajError> {
        if record.len() != self.n_fields {
            return Err(TrajError::RaggedRow { at: at(), expected: self.n_fields, got: record.len() });
        }
        let mut row = [0.0; 4];
        for (kind, value) in row.iter_mut().enumerate() {
            let text = &record[self.field_of[kind]];
            let bad = |finite: bool| {
                let (at, column, value) = (at(), self.names[kind].clone(), text.to_owned());
                if finite {
                    TrajError::BadNumber { at, column, value }
                } else {
                    TrajError::NotFinite { at, column, value }
                }
            };
            *value = text.parse::<f64>().map_err(|_| bad(true))?;
            if !value.is_finite() {
                return Err(bad(false));
            }
        }
        Ok(row)
    }
}

/// Writes `traj` as CSV text (header `time,pos,vel,torque`, numbers as `%.18e`, `\n` line
/// ends) to any [`fmt::Write`].
///
/// # Errors
/// Only if `out` fails.
pub fn write_csv_to<W: fmt::Write + ?Sized>(out: &mut W, traj: &Trajectory) -> fmt::Result {
    out.write_str(&COLUMN_NAMES.join(","))?;
    out.write_char('\n')?;
    for p in traj.iter() {
        write_e18(out, p.time_s)?;
        for value in [p.pos_rad, p.vel_rad_s, p.torque_nm] {
            out.write_char(',')?;
            write_e18(out, value)?;
        }
        out.write_char('\n')?;
    }
    Ok(())
}

/// `traj` as CSV text, byte-compatible with `np.savetxt(f, data, delimiter=",",
/// header="time,pos,vel,torque", comments="")`.
pub fn to_csv_string(traj: &Trajectory) -> String {
    // 4 fields of ≤ 26 bytes + separators per row; reference values need 24–25.
    let mut text = String::with_capacity(32 + traj.len() * 4 * 26);
    // Writing to a String cannot fail.
    let _ = write_csv_to(&mut text, traj);
    text
}

/// Writes `traj` to `path` in the format of [`to_csv_string`], replacing any existing file.
///
/// # Errors
/// [`TrajError::Io`] if the file cannot be written.
pub fn write_csv(path: impl AsRef<Path>, traj: &Trajectory) -> Result<(), TrajError> {
    let path = path.as_ref();
    std::fs::write(path, to_csv_string(traj)).map_err(|source| TrajError::Io {
        path: path.to_owned(),
        op: "write",
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traj::ACCEPTED_COLUMNS;
    use std::f64::consts::PI;

    fn reference_path(rel: &str) -> String {
        format!("{}/data/reference/{rel}", env!("CARGO_MANIFEST_DIR"))
    }

    fn load(rel: &str) -> Trajectory {
        read_csv(reference_path(rel)).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Parses `text` as `x.csv` and returns the error message.
    fn err(text: &str) -> String {
        parse_csv(text, "x.csv").unwrap_err().to_string()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn reference_ilqr_loads() {
        let t = load("trajectories/ilqr.csv");
        assert_eq!(t.len(), 1000);
        assert_eq!(t.start_time_s(), 0.0);
        assert!(close(t.end_time_s(), 9.99, 1e-12));
        assert!(close(t.dt_s().unwrap(), 0.01, 1e-15));
        let (pos, vel) = t.final_state();
        assert!(close(pos, 3.138914, 1e-6) && close(vel, 0.436846, 1e-6), "{pos} {vel}");
    }

    #[test]
    fn reference_direct_collocation_loads() {
        let t = load("trajectories/direct_collocation.csv");
        assert_eq!(t.len(), 1000);
        assert!(close(t.end_time_s(), 8.088578, 1e-6));
        let (pos, vel) = t.final_state();
        assert!(close(pos, PI, 1e-12) && vel == 0.0, "{pos} {vel}");
    }

    #[test]
    fn reference_ddp_loads() {
        let t = load("trajectories/ddp.csv");
        assert_eq!(t.len(), 3000);
        assert_eq!(t.end_time_s(), 6.0);
    }

    #[test]
    fn reference_measured_files_load() {
        for (name, rows) in [("energy_shaping", 4000), ("ilqr", 1000), ("direct_collocation", 1170), ("ddp", 3000)] {
            let t = load(&format!("measured/{name}.csv"));
            assert_eq!(t.len(), rows, "{name}");
            assert_eq!(t.start_time_s(), 0.0, "{name}");
        }
        assert!(close(load("measured/energy_shaping.csv").end_time_s(), 19.9963, 1e-4));
    }

    #[test]
    fn reference_trajectories_round_trip_byte_identical() {
        for name in ["ilqr", "direct_collocation", "ddp"] {
            let path = reference_path(&format!("trajectories/{name}.csv"));
            let original = std::fs::read_to_string(&path).unwrap();
            let written = to_csv_string(&read_csv(&path).unwrap());
            assert!(written == original, "{name}: re-written text differs");
        }
    }

    #[test]
    fn reference_measured_data_lines_round_trip() {
        let path = reference_path("measured/energy_shaping.csv");
        let original = std::fs::read_to_string(&path).unwrap();
        let written = to_csv_string(&read_csv(&path).unwrap());
        let (_, original_rows) = original.split_once('\n').unwrap();
        let (header, written_rows) = written.split_once('\n').unwrap();
        assert_eq!(header, "time,pos,vel,torque");
        assert!(written_rows == original_rows);
    }

    #[test]
    fn write_then_read_file() {
        let t = load("trajectories/ilqr.csv");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        write_csv(&path, &t).unwrap();
        assert_eq!(read_csv(&path).unwrap(), t);
    }

    #[test]
    fn accepts_spaces_aliases_order_and_float_syntax() {
        let text = "\u{feff} des_tau , TIME,velocity, des_pos\r\n\
                    -1, 0, .5, 1e-3\r\n\
                    \r\n\
                    +2.5E+00, 1., 2, 0.000000000000000000e+00\r\n";
        let t = parse_csv(text, "x.csv").unwrap();
        assert_eq!(t.time_s(), &[0.0, 1.0]);
        assert_eq!(t.pos_rad(), &[1e-3, 0.0]);
        assert_eq!(t.vel_rad_s(), &[0.5, 2.0]);
        assert_eq!(t.torque_nm(), &[-1.0, 2.5]);
        let t = parse_csv("time, pos, vel, tau\n0,1,2,3\n1,1,2,3\n", "x.csv").unwrap();
        assert_eq!(t.row(0).torque_nm, 3.0);
        let t = parse_csv("des_time,des_pos,des_vel,des_tau\n0,0,0,0\n1,1,2,3", "x.csv").unwrap();
        assert_eq!(t.final_state(), (1.0, 2.0));
    }

    #[test]
    fn accepted_columns_text_lists_every_alias() {
        let listed: Vec<&str> = ACCEPTED_COLUMNS.split([',', '|']).map(str::trim).collect();
        let mut aliases: Vec<&str> = ALIASES.iter().map(|(a, _)| *a).collect();
        let mut sorted = listed.clone();
        sorted.sort_unstable();
        aliases.sort_unstable();
        assert_eq!(sorted, aliases);
    }

    #[test]
    fn error_empty_file() {
        assert_eq!(err(""), "x.csv:1: file is empty (expected a header such as 'time,pos,vel,torque')");
        assert!(err(" \n\n").starts_with("x.csv:1: file is empty"));
    }

    #[test]
    fn error_missing_header() {
        let msg = err("0.0,1.0,2.0,3.0\n0.1,1.0,2.0,3.0\n");
        assert!(msg.starts_with("x.csv:1: missing header: first line '0.0,1.0,2.0,3.0'"), "{msg}");
    }

    #[test]
    fn error_missing_column() {
        let msg = err("time,pos,torque\n0,1,2\n");
        assert_eq!(msg, "x.csv:1: missing required column 'vel' (found: time, pos, torque)");
    }

    #[test]
    fn error_unknown_column() {
        let msg = err("time,pos,speed,torque\n0,1,2,3\n");
        assert!(msg.starts_with("x.csv:1: unknown column 'speed' (accepted: time|des_time,"), "{msg}");
        assert!(msg.contains("torque|tau|des_tau"), "{msg}");
    }

    #[test]
    fn error_duplicate_column() {
        let msg = err("time,pos,vel,torque,position\n0,1,2,3,4\n");
        assert_eq!(msg, "x.csv:1: duplicate column 'position' (same quantity as 'pos')");
    }

    #[test]
    fn error_ragged_row() {
        let msg = err("time,pos,vel,torque\n0,1,2,3\n0.1,1,2\n");
        assert_eq!(msg, "x.csv:3: expected 4 fields, got 3");
        let msg = err("time,pos,vel,torque\n0,1,2,3,\n");
        assert_eq!(msg, "x.csv:2: expected 4 fields, got 5");
    }

    #[test]
    fn error_bad_number() {
        let msg = err("time,pos,vel,torque\n0,1,2,3\n0.1,1,2,3\n0.2,1,2x,3\n");
        assert_eq!(msg, "x.csv:4: column 'vel' value '2x' is not a number");
        let msg = err("time,position,velocity,torque\n0,,2,3\n");
        assert_eq!(msg, "x.csv:2: column 'position' value '' is not a number");
    }

    #[test]
    fn error_not_finite() {
        let text = "time,pos,vel,torque\n0,0,0,0\n0.01,0,0,0\n0.02,0,0,0\n0.03,0,0,0\n0.04,0,0,0\n0.05,0,nan,0\n";
        assert_eq!(err(text), "x.csv:7: column 'vel' value 'nan' is not finite");
        let msg = err("time,pos,vel,tau\n0,0,0,-inf\n");
        assert_eq!(msg, "x.csv:2: column 'tau' value '-inf' is not finite");
    }

    #[test]
    fn error_non_increasing_time() {
        let msg = err("time,pos,vel,torque\n0,0,0,0\n0.5,0,0,0\n0.25,0,0,0\n");
        assert_eq!(msg, "x.csv:4: time 0.25 s is not after previous time 0.5 s (time must strictly increase)");
        let msg = err("time,pos,vel,torque\n0,0,0,0\n0,0,0,0\n");
        assert!(msg.starts_with("x.csv:3: time 0 s is not after previous time 0 s"), "{msg}");
    }

    #[test]
    fn error_not_a_physical_trajectory() {
        assert_eq!(
            err("time,pos,vel,torque\n0,0,0,0\n"),
            "x.csv:1: 1 data row, a trajectory file needs at least 2 (accepted: ≥ 2 rows)"
        );
        assert_eq!(
            err("time,pos,vel,torque\n-1,0,0,0\n0,0,0,0\n"),
            "x.csv:2: time -1 s is negative (accepted: times ≥ 0 s)"
        );
        assert_eq!(
            err("time,pos,vel,torque\n0,0,0,0\n1e-300,0,0,0\n"),
            "x.csv:3: time 1e-300 s is only 1e-300 s after previous time 0 s (accepted: steps ≥ 1e-6 s)"
        );
        assert_eq!(
            err("time,pos,vel,tau\n0,0,0,0\n1,0,0,-1e308\n"),
            "x.csv:3: column 'tau' value '-1e308' is out of range (accepted: |τ| ≤ 1000 N·m)"
        );
        parse_csv("time,pos,vel,torque\n0,0,0,-1000\n0.000001,0,0,1000\n", "x.csv").unwrap();
    }

    #[test]
    fn error_no_data_rows() {
        assert_eq!(err("time,pos,vel,torque\n"), "x.csv:1: header only, no data rows");
    }

    #[test]
    fn error_io_names_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing.csv");
        let msg = read_csv(&path).unwrap_err().to_string();
        assert!(msg.starts_with(&format!("{}: read failed: ", path.display())), "{msg}");
        let msg = write_csv(dir.path(), &load("trajectories/ilqr.csv")).unwrap_err().to_string();
        assert!(msg.contains("write failed"), "{msg}");
    }
}
