//! Replay: summarise a recording and re-run a controller against its measurements offline.
//!
//! One streaming pass over the CSV ([`RecordingReader`]): the summary (duration, rate,
//! max |τ|, swing-up time, state changes, trips, controllers) and, with a controller, its
//! output on every recorded measurement compared with the recorded command. Rows of our
//! recordings count only in the `running` state; each running segment resets the controller
//! at its first measured state and its time starts at 0, exactly as the control loop does, so
//! an unchanged deterministic controller reproduces `des_torque` to the last bit. A file
//! without a `des_torque` column (the reference's `data_measured.csv`) is compared with its
//! measured `torque` instead, and every row counts as running.
//!
//! An `.rrd` is replayed through the CSV written next to it (same stem): decoding `.rrd` in
//! Rust needs rerun's decoder features, which the console does not build.

use super::RecordError;
use super::read::{RecordedRow, RecordingReader};
use crate::actuator::{CommandGains, command_from_output};
use crate::controllers::{Controller, Measurement};
use crate::plant::{State, wrap_pi};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Upright for the swing-up time: within this of π (wrapped), rad …
pub const SWING_UP_POS_TOL_RAD: f64 = 0.1;
/// … and slower than this, rad/s.
pub const SWING_UP_VEL_TOL_RAD_S: f64 = 1.0;

/// What a recording holds.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ReplaySummary {
    /// The CSV read.
    pub file: String,
    /// Rows.
    pub samples: u64,
    /// Last − first time, s.
    pub duration_s: f64,
    /// (rows − 1) / duration, Hz.
    pub rate_hz: f64,
    /// max |measured torque|, N·m.
    pub max_abs_torque_nm: f64,
    /// max |commanded torque|, N·m (None without the column).
    pub max_abs_des_torque_nm: Option<f64>,
    /// First time upright (see [`SWING_UP_POS_TOL_RAD`]), s.
    pub swing_up_time_s: Option<f64>,
    /// Final [θ, θ̇].
    pub final_state: [f64; 2],
    /// (time, new state) for every change of the `state` column.
    pub state_changes: Vec<(f64, String)>,
    /// (time, cause) for every fault that appears.
    pub trips: Vec<(f64, String)>,
    /// (time, controller) for every change of the `controller` column.
    pub controllers: Vec<(f64, String)>,
    /// A killed writer's partial last line (skipped).
    pub partial_lines: u64,
}

/// How a replayed controller compares with the recording.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ReplayDiff {
    /// Column compared with: `des_torque` or `torque`.
    pub against: String,
    /// Rows compared.
    pub rows: u64,
    /// max |replayed − recorded|, N·m.
    pub max_abs_diff_nm: f64,
    /// mean |replayed − recorded|, N·m.
    pub mean_abs_diff_nm: f64,
    /// Rows beyond the tolerance.
    pub rows_beyond: u64,
    /// The tolerance, N·m.
    pub tolerance_nm: f64,
    /// First row beyond it: (line, time, recorded, replayed).
    pub first_beyond: Option<(u64, f64, f64, f64)>,
}

/// The CSV to read for `path` (`x.rrd` → `x.csv`).
pub fn csv_for(path: &Path) -> Result<PathBuf, RecordError> {
    if path.extension().is_some_and(|e| e == "rrd") {
        let csv = path.with_extension("csv");
        if csv.is_file() {
            return Ok(csv);
        }
        return Err(RecordError::Io(format!(
            "{}: replaying an .rrd reads the CSV recorded next to it, but {} does not exist (record with --csv {})",
            path.display(),
            csv.display(),
            csv.display()
        )));
    }
    Ok(path.to_path_buf())
}

struct Diff {
    controller: Box<dyn Controller>,
    gains: CommandGains,
    d: ReplayDiff,
    sum: f64,
    segment_start_s: Option<f64>,
}

impl Diff {
    fn on(&mut self, r: &RecordedRow, running: bool) {
        if !running {
            self.segment_start_s = None;
            return;
        }
        let start = *self.segment_start_s.get_or_insert_with(|| {
            self.controller.reset(&State::new(r.pos_rad, r.vel_rad_s));
            r.time_s
        });
        let m = Measurement {
            pos_rad: r.pos_rad,
            vel_rad_s: r.vel_rad_s,
            torque_nm: r.torque_nm,
            time_s: r.time_s - start,
        };
        let replayed = match self.controller.control(&m) {
            Ok(out) => command_from_output(out.pos_rad, out.vel_rad_s, out.torque_nm, &self.gains)
                .map_or(f64::NAN, |c| c.torque_nm),
            Err(_) => f64::NAN,
        };
        let recorded = r.des_torque_nm.unwrap_or(r.torque_nm);
        let diff = (replayed - recorded).abs();
        let diff = if diff.is_nan() { f64::INFINITY } else { diff };
        self.d.rows += 1;
        self.sum += diff;
        self.d.max_abs_diff_nm = self.d.max_abs_diff_nm.max(diff);
        if diff > self.d.tolerance_nm {
            self.d.rows_beyond += 1;
            self.d.first_beyond.get_or_insert((r.line, r.time_s, recorded, replayed));
        }
    }
}

/// Summarise `path` (CSV, or an `.rrd` through its CSV) and, with `controller`, compare its
/// outputs (clamped like the loop with `gains`) with the recorded commands.
pub fn replay(
    path: &Path,
    controller: Option<(Box<dyn Controller>, CommandGains)>,
    tolerance_nm: f64,
) -> Result<(ReplaySummary, Option<ReplayDiff>), RecordError> {
    if !(tolerance_nm.is_finite() && tolerance_nm >= 0.0) {
        return Err(RecordError::Format(format!(
            "tolerance {tolerance_nm} N·m is not a finite number ≥ 0 (accepted: 0 ≤ x < ∞ N·m)"
        )));
    }
    let csv = csv_for(path)?;
    let mut reader = RecordingReader::open(&csv)?;
    let mut s = ReplaySummary { file: csv.display().to_string(), ..ReplaySummary::default() };
    let mut diff = controller.map(|(controller, gains)| Diff {
        controller,
        gains,
        d: ReplayDiff { tolerance_nm, ..ReplayDiff::default() },
        sum: 0.0,
        segment_start_s: None,
    });
    let (mut first_t, mut last_t) = (None, 0.0);
    let (mut state, mut ctrl, mut fault) = (None::<String>, None::<String>, None::<String>);
    for row in &mut reader {
        let r = row?;
        first_t.get_or_insert(r.time_s);
        last_t = r.time_s;
        s.samples += 1;
        s.max_abs_torque_nm = s.max_abs_torque_nm.max(r.torque_nm.abs());
        if let Some(d) = r.des_torque_nm {
            s.max_abs_des_torque_nm = Some(s.max_abs_des_torque_nm.unwrap_or(0.0).max(d.abs()));
        }
        if s.swing_up_time_s.is_none()
            && wrap_pi(r.pos_rad - PI).abs() <= SWING_UP_POS_TOL_RAD
            && r.vel_rad_s.abs() <= SWING_UP_VEL_TOL_RAD_S
        {
            s.swing_up_time_s = Some(r.time_s);
        }
        changed(&mut state, r.state.as_ref(), r.time_s, &mut s.state_changes);
        changed(&mut ctrl, r.controller.as_ref(), r.time_s, &mut s.controllers);
        changed(&mut fault, r.fault.as_ref(), r.time_s, &mut s.trips);
        s.final_state = [r.pos_rad, r.vel_rad_s];
        if let Some(d) = &mut diff {
            d.on(&r, r.state.as_deref().is_none_or(|st| st == "running"));
        }
    }
    s.partial_lines = reader.partial_lines;
    s.duration_s = last_t - first_t.unwrap_or(0.0);
    s.rate_hz = if s.duration_s > 0.0 { (s.samples - 1) as f64 / s.duration_s } else { 0.0 };
    let has_des = s.max_abs_des_torque_nm.is_some();
    Ok((
        s,
        diff.map(|mut d| {
            d.d.mean_abs_diff_nm = if d.d.rows > 0 { d.sum / d.d.rows as f64 } else { 0.0 };
            d.d.against = if has_des { "des_torque" } else { "torque" }.into();
            d.d
        }),
    ))
}

fn changed(prev: &mut Option<String>, now: Option<&String>, t: f64, log: &mut Vec<(f64, String)>) {
    if let Some(v) = now
        && prev.as_ref() != Some(v)
    {
        // Bounded: a recording has a handful of state changes; cap pathological files.
        if log.len() < 10_000 {
            log.push((t, v.clone()));
        }
        *prev = Some(v.clone());
    }
    if now.is_none() {
        *prev = None;
    }
}
