//! The CSV sink: the reference's `data_measured.csv` columns first, then ours.
//!
//! ```text
//! time,position,velocity,torque,des_position,des_velocity,des_torque,kp,kd,energy,
//! state,fault,controller,tick,period_error,compute,round_trip,missed_replies,motor_enabled,
//! shadow_residual,shadow_rms,vel_filt
//! ```
//! Numbers are written like numpy's `%.18e` ([`crate::traj::write_e18`]), so the reference's
//! plotting code (pandas/numpy, by column name) reads the first four columns unchanged. Rows
//! go into a 64 KiB `BufWriter` that the recorder flushes every [`super::BATCH_S`] and on
//! events; after a `kill -9` the file ends with whole rows up to the last flush (at most a
//! partial last line, which [`super::read::RecordingReader`] skips).

use super::RecordError;
use crate::telemetry::Telemetry;
use crate::traj::write_e18;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// The header line (without the newline).
pub const HEADER: &str = "time,position,velocity,torque,des_position,des_velocity,des_torque,kp,kd,energy,\
state,fault,controller,tick,period_error,compute,round_trip,missed_replies,motor_enabled,shadow_residual,shadow_rms,vel_filt";

/// An incrementally written recording CSV.
pub struct CsvSink {
    out: BufWriter<Box<dyn Write + Send>>,
    line: String,
    path: String,
}

impl CsvSink {
    /// Create (truncate) `path` — `-` is standard output — and write the header.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let name = path.display().to_string();
        let out: Box<dyn Write + Send> = if path.as_os_str() == "-" {
            Box::new(std::io::stdout())
        } else {
            Box::new(File::create(path).map_err(|e| RecordError::Io(format!("{name}: cannot create: {e}")))?)
        };
        let mut sink =
            Self { out: BufWriter::with_capacity(64 * 1024, out), line: String::with_capacity(512), path: name };
        sink.write_raw(HEADER)?;
        sink.flush()?;
        Ok(sink)
    }

    fn write_raw(&mut self, text: &str) -> Result<(), RecordError> {
        let r = self.out.write_all(text.as_bytes()).and_then(|()| self.out.write_all(b"\n"));
        r.map_err(|e| RecordError::Io(format!("{}: cannot write: {e}", self.path)))
    }

    /// Append one row.
    pub fn push(&mut self, t: &Telemetry) -> Result<(), RecordError> {
        let mut line = std::mem::take(&mut self.line);
        line.clear();
        format_row(&mut line, t);
        let r = self.write_raw(&line);
        self.line = line;
        r
    }

    /// Push the buffer to the file.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        self.out.flush().map_err(|e| RecordError::Io(format!("{}: cannot write: {e}", self.path)))
    }
}

/// One CSV row of `t` (no newline).
pub fn format_row(line: &mut String, t: &Telemetry) {
    use std::fmt::Write as _;
    for v in [
        t.time_s,
        t.pos_rad,
        t.vel_rad_s,
        t.torque_nm,
        t.des_pos_rad,
        t.des_vel_rad_s,
        t.des_torque_nm,
        t.kp,
        t.kd,
        t.energy_j,
    ] {
        // Writing to a String cannot fail.
        let _ = write_e18(line, v);
        line.push(',');
    }
    let fault = t.state.fault().map_or("", |f| f.as_str());
    let _ = write!(line, "{},{fault},{},{},", t.state.as_str(), t.controller, t.tick);
    for v in [t.period_error_s, t.compute_s, t.round_trip_s] {
        let _ = write_e18(line, v);
        line.push(',');
    }
    let _ = write!(line, "{},{},", t.missed_replies, u8::from(t.motor_enabled));
    let _ = write_e18(line, t.shadow_residual_rad);
    line.push(',');
    let _ = write_e18(line, t.shadow_rms_rad);
    line.push(',');
    let _ = write_e18(line, t.vel_est_rad_s);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_has_every_column() {
        let mut line = String::new();
        let t = Telemetry { tick: 3, time_s: 0.015, pos_rad: 0.5, controller: "lqr", ..Default::default() };
        format_row(&mut line, &t);
        assert_eq!(line.split(',').count(), HEADER.split(',').count());
        assert!(line.starts_with("1.499999999999999944e-02,5.000000000000000000e-01,"), "{line}");
        assert!(line.contains(",disarmed,,lqr,3,"), "{line}");
    }
}
