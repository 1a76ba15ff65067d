//! Reading recordings back: our CSV and the reference's `data_measured.csv`, row by row.
//!
//! The header must name `time`, `position` (or `pos`), `velocity` (or `vel`) and `torque`
//! (or `tau`); every other column of [`super::csv_sink::HEADER`] is optional and read by
//! name, unknown columns are ignored (the reference's plotting scripts do the same). A last
//! line without its newline is what a killed writer leaves behind: it is skipped and counted
//! in [`RecordingReader::partial_lines`], not reported as an error. Numbers must be finite and
//! time must not go backwards; either is an error naming the file and line. Rows stream one at a time,
//! so a 10-minute 4 kHz recording never sits in memory.

use super::RecordError;
use crate::traj::numfmt::fmt_short;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

/// One recorded row. Optional fields are `None` when the file has no such column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecordedRow {
    /// 1-based line number in the file.
    pub line: u64,
    /// Session time, s.
    pub time_s: f64,
    /// Measured position, rad.
    pub pos_rad: f64,
    /// Measured velocity, rad/s.
    pub vel_rad_s: f64,
    /// Measured torque, N·m.
    pub torque_nm: f64,
    /// Desired position, rad.
    pub des_pos_rad: Option<f64>,
    /// Desired velocity, rad/s.
    pub des_vel_rad_s: Option<f64>,
    /// Desired (commanded) torque, N·m.
    pub des_torque_nm: Option<f64>,
    /// Total energy, J.
    pub energy_j: Option<f64>,
    /// Session state (`running`, `fault`, …).
    pub state: Option<String>,
    /// Fault cause, if latched.
    pub fault: Option<String>,
    /// Acting controller.
    pub controller: Option<String>,
    /// Tick number.
    pub tick: Option<u64>,
    /// The command's kp, N·m/rad.
    pub kp: Option<f64>,
    /// The command's kd, N·m·s/rad.
    pub kd: Option<f64>,
    /// The motor was enabled after this tick.
    pub motor_enabled: Option<bool>,
}

const REQUIRED: [(&[&str], &str); 4] = [
    (&["time"], "time"),
    (&["position", "pos"], "position"),
    (&["velocity", "vel"], "velocity"),
    (&["torque", "tau"], "torque"),
];
const OPTIONAL: [&str; 11] = [
    "des_position",
    "des_velocity",
    "des_torque",
    "energy",
    "state",
    "fault",
    "controller",
    "tick",
    "kp",
    "kd",
    "motor_enabled",
];

/// A streaming reader of a recording CSV.
pub struct RecordingReader {
    input: BufReader<File>,
    name: String,
    line_no: u64,
    buf: String,
    required: [usize; 4],
    optional: [Option<usize>; OPTIONAL.len()],
    n_fields: usize,
    names: Vec<String>,
    last_time_s: Option<f64>,
    /// Lines without a final newline that were skipped (0 or 1).
    pub partial_lines: u64,
}

impl RecordingReader {
    /// Open `path` and read its header.
    pub fn open(path: &Path) -> Result<Self, RecordError> {
        let name = path.display().to_string();
        let file = File::open(path).map_err(|e| RecordError::Io(format!("{name}: cannot read: {e}")))?;
        let mut r = Self {
            input: BufReader::with_capacity(64 * 1024, file),
            name,
            line_no: 0,
            buf: String::new(),
            required: [0; 4],
            optional: [None; OPTIONAL.len()],
            n_fields: 0,
            names: Vec::new(),
            last_time_s: None,
            partial_lines: 0,
        };
        let header = r.next_line()?.ok_or_else(|| r.bad(1, "empty file (expected a header line)".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_ascii_lowercase()).collect();
        for (slot, (aliases, label)) in r.required.iter_mut().zip(REQUIRED) {
            *slot = names.iter().position(|n| aliases.contains(&n.as_str())).ok_or_else(|| {
                RecordError::Format(format!(
                    "{}:1: no '{label}' column (found: {}; a recording needs time,position,velocity,torque)",
                    r.name,
                    names.join(", ")
                ))
            })?;
        }
        for (slot, want) in r.optional.iter_mut().zip(OPTIONAL) {
            *slot = names.iter().position(|n| n == want);
        }
        r.n_fields = names.len();
        r.names = names;
        Ok(r)
    }

    fn bad(&self, line: u64, what: String) -> RecordError {
        RecordError::Format(format!("{}:{line}: {what}", self.name))
    }

    /// The next complete line, without its newline.
    fn next_line(&mut self) -> Result<Option<String>, RecordError> {
        loop {
            self.buf.clear();
            let n = self.input.read_line(&mut self.buf).map_err(|e| self.bad(self.line_no + 1, e.to_string()))?;
            if n == 0 {
                return Ok(None);
            }
            self.line_no += 1;
            if !self.buf.ends_with('\n') {
                self.partial_lines += 1;
                return Ok(None);
            }
            let text = self.buf.trim_end_matches(['\n', '\r']).trim_start_matches('\u{feff}');
            if !text.trim().is_empty() {
                return Ok(Some(text.to_string()));
            }
        }
    }

    /// The next row, `None` at the end.
    pub fn next_row(&mut self) -> Result<Option<RecordedRow>, RecordError> {
        let Some(text) = self.next_line()? else {
            return Ok(None);
        };
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        let line = self.line_no;
        if fields.len() != self.n_fields {
            return Err(self.bad(line, format!("{} fields, the header has {}", fields.len(), self.n_fields)));
        }
        let num = |i: usize| -> Result<f64, RecordError> {
            let v = fields[i].parse::<f64>().map_err(|_| self.bad(line, format!("'{}' is not a number", fields[i])))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(self.bad(line, format!("column '{}' value '{}' is not finite", self.names[i], fields[i])))
            }
        };
        let opt_num = |k: usize| self.optional[k].map(num).transpose();
        let opt_text = |k: usize| self.optional[k].map(|i| fields[i].to_string()).filter(|s| !s.is_empty());
        let time_s = num(self.required[0])?;
        if let Some(prev) = self.last_time_s
            && time_s < prev
        {
            return Err(self.bad(
                line,
                format!(
                    "time {} s is before the previous row's {} s (a recording's time never goes backwards)",
                    fmt_short(time_s),
                    fmt_short(prev)
                ),
            ));
        }
        let row = RecordedRow {
            line,
            time_s,
            pos_rad: num(self.required[1])?,
            vel_rad_s: num(self.required[2])?,
            torque_nm: num(self.required[3])?,
            des_pos_rad: opt_num(0)?,
            des_vel_rad_s: opt_num(1)?,
            des_torque_nm: opt_num(2)?,
            energy_j: opt_num(3)?,
            state: opt_text(4),
            fault: opt_text(5),
            controller: opt_text(6),
            tick: opt_num(7)?.map(|t| t as u64),
            kp: opt_num(8)?,
            kd: opt_num(9)?,
            motor_enabled: opt_num(10)?.map(|v| v != 0.0),
        };
        self.last_time_s = Some(time_s);
        Ok(Some(row))
    }
}

impl Iterator for RecordingReader {
    type Item = Result<RecordedRow, RecordError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.next_row().transpose()
    }
}
