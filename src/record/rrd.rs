//! The Rerun sink: the only file of the crate that imports `rerun`.
//!
//! Samples are buffered column-wise for one batch (≤ [`super::BATCH_S`] of session time or wall
//! time, whichever comes first) and sent with `send_columns`, one chunk per entity, on the
//! timelines `tick` (sequence) and `session_time` (duration). The batcher's flush tick is
//! [`FLUSH_TICK`] (50 ms instead of rerun's 200 ms, unless `RERUN_FLUSH_TICK_SECS` is set), so
//! after a `kill -9` the file holds everything up to about 100 ms before the kill. The file
//! writer writes each chunk straight to the file (no user-space buffer, no fsync). The footer
//! (a chunk index written at close) is optional: its index stays in memory for the whole
//! session (~1.5 KB per chunk, ~0.35 MB per minute at any rate), so very long sessions skip it.
//!
//! Entity tree (SI units: rad, rad/s, N·m, J, s):
//! `/state/theta`, `/state/omega`, `/desired/theta`, `/desired/omega`, `/torque/measured`,
//! `/torque/desired`, `/energy`, `/timing/period_error`, `/timing/compute`,
//! `/timing/round_trip`, `/recorder/dropped` (cumulative, logged when it changes), `/pendulum/rod` (LineStrips2D) and
//! `/pendulum/bob` (Points2D) at ≤ 50 Hz, `/events` (TextLog: state changes, trips, controller
//! switches, the session event log) and static `/meta/info`, `/meta/profile`, `/meta/summary`.

use super::{RecordError, RecordingMeta};
use crate::telemetry::Telemetry;
use rerun::log::ChunkBatcherConfig;
use rerun::sink::{FileSink, GrpcSink, LogSink};
use rerun::{LineStrips2D, Points2D, RecordingStream, RecordingStreamBuilder, Scalars, TextDocument, TextLog};
use rerun::{TimeColumn, external::re_uri::ProxyUri};
use std::path::Path;
use std::time::Duration;

/// The batcher flush tick used unless `RERUN_FLUSH_TICK_SECS` overrides it.
pub const FLUSH_TICK: Duration = Duration::from_millis(50);

/// Rerun's in-flight limit (its default is 100 MiB); beyond it the recorder thread waits.
pub const MAX_BYTES_IN_FLIGHT: u64 = 16 << 20;

/// Scalar series: entity path and how to read it from a sample.
/// Reads one scalar from a sample.
type Getter = fn(&Telemetry) -> f64;

const SERIES: [(&str, Getter); 13] = [
    ("state/theta", |t| t.pos_rad),
    ("state/omega", |t| t.vel_rad_s),
    ("desired/theta", |t| t.des_pos_rad),
    ("desired/omega", |t| t.des_vel_rad_s),
    ("torque/measured", |t| t.torque_nm),
    ("torque/desired", |t| t.des_torque_nm),
    ("energy", |t| t.energy_j),
    ("timing/period_error", |t| t.period_error_s),
    ("timing/compute", |t| t.compute_s),
    ("timing/round_trip", |t| t.round_trip_s),
    ("shadow/residual", |t| t.shadow_residual_rad),
    ("shadow/rms", |t| t.shadow_rms_rad),
    ("state/omega_estimate", |t| t.vel_est_rad_s),
];

/// Draw the pendulum at most this often (session time), s.
const DRAW_EVERY_S: f64 = 0.02;

/// A Rerun recording stream to a file and/or a live viewer.
pub struct RrdSink {
    rec: RecordingStream,
    ticks: Vec<i64>,
    times: Vec<f64>,
    columns: Vec<Vec<f64>>,
    last_dropped: Option<u64>,
    length_m: f32,
    last_draw_s: f64,
}

fn err(e: impl std::fmt::Display) -> RecordError {
    RecordError::Rerun(e.to_string())
}

/// The batcher configuration: rerun's default with a 50 ms tick (the environment wins).
pub fn batcher_config() -> ChunkBatcherConfig {
    let base = ChunkBatcherConfig {
        flush_tick: FLUSH_TICK,
        max_bytes_in_flight: MAX_BYTES_IN_FLIGHT,
        ..ChunkBatcherConfig::DEFAULT
    };
    base.apply_env().unwrap_or(base)
}

impl RrdSink {
    /// Open the sinks: `path` (an `.rrd` file, with the footer index if `footer`) and/or
    /// `connect` (`rerun+http://HOST:PORT/proxy` or `HOST:PORT`).
    pub fn open(
        path: Option<&Path>,
        connect: Option<&str>,
        footer: bool,
        meta: &RecordingMeta,
    ) -> Result<Self, RecordError> {
        let builder = RecordingStreamBuilder::new("pendulum")
            .recording_id(meta.recording_id.clone())
            .batcher_config(batcher_config());
        let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
        if let Some(p) = path {
            let opts = rerun::sink::FileSinkOptions { write_footer: footer };
            sinks.push(Box::new(
                FileSink::with_options(p, opts).map_err(|e| RecordError::Io(format!("{}: {e}", p.display())))?,
            ));
        }
        if let Some(addr) = connect {
            let uri: ProxyUri = proxy_url(addr).parse().map_err(|e| RecordError::Connect(format!("{addr}: {e}")))?;
            sinks.push(Box::new(GrpcSink::new(uri)));
        }
        let rec = builder.set_sinks(sinks).map_err(err)?;
        let n = SERIES.len();
        let sink = Self {
            rec,
            ticks: Vec::with_capacity(1024),
            times: Vec::with_capacity(1024),
            columns: vec![Vec::with_capacity(1024); n],
            last_dropped: None,
            length_m: meta.length_m as f32,
            last_draw_s: f64::NEG_INFINITY,
        };
        sink.log_meta(meta)?;
        Ok(sink)
    }

    fn log_meta(&self, meta: &RecordingMeta) -> Result<(), RecordError> {
        let info = format!(
            "# pendulum recording\n\n* software: pendulum {}\n* profile: `{}` (hash `{}`)\n* controller: `{}`\n* rate: {} Hz\n{}",
            meta.software_version,
            meta.profile_name,
            meta.profile_hash,
            meta.controller,
            meta.rate_hz,
            meta.extra
                .iter()
                .filter(|(_, v)| !v.contains('\n'))
                .map(|(k, v)| format!("* {k}: {v}\n"))
                .collect::<String>()
        );
        self.rec.log_static("meta/info", &TextDocument::from_markdown(info)).map_err(err)?;
        // multi-line values (the preset's text, the pre-flight as JSON) get a document each
        for (k, v) in meta.extra.iter().filter(|(_, v)| v.contains('\n')) {
            self.rec.log_static(format!("meta/{k}"), &TextDocument::new(v.as_str())).map_err(err)?;
        }
        let profile = format!(
            "profile `{}`, hash `{}`\n\n```json\n{}\n```\n",
            meta.profile_name, meta.profile_hash, meta.profile_json
        );
        self.rec.log_static("meta/profile", &TextDocument::from_markdown(profile)).map_err(err)?;
        let pivot = LineStrips2D::new([[[-1.2 * self.length_m, 0.0], [1.2 * self.length_m, 0.0]]]);
        self.rec.log_static("pendulum/ground", &pivot).map_err(err)?;
        Ok(())
    }

    /// Buffer one sample (and draw the pendulum at ≤ 50 Hz); `dropped` is the running count of
    /// samples lost before this one.
    pub fn push(&mut self, t: &Telemetry, dropped: u64) -> Result<(), RecordError> {
        self.ticks.push(t.tick as i64);
        self.times.push(t.time_s);
        for ((_, get), col) in SERIES.iter().zip(self.columns.iter_mut()) {
            col.push(get(t));
        }
        if self.last_dropped != Some(dropped) {
            self.last_dropped = Some(dropped);
            self.set_time(t.tick, t.time_s);
            self.rec.log("recorder/dropped", &Scalars::single(dropped as f64)).map_err(err)?;
        }
        if t.time_s - self.last_draw_s >= DRAW_EVERY_S - 1e-12 {
            self.last_draw_s = t.time_s;
            self.draw(t)?;
        }
        Ok(())
    }

    fn set_time(&self, tick: u64, time_s: f64) {
        self.rec.set_time_sequence("tick", tick as i64);
        self.rec.set_duration_secs("session_time", time_s);
    }

    /// The pendulum in the plane: θ = 0 hangs down, the pivot at the origin, y up.
    fn draw(&self, t: &Telemetry) -> Result<(), RecordError> {
        self.set_time(t.tick, t.time_s);
        let (s, c) = (t.pos_rad as f32).sin_cos();
        let bob = [self.length_m * s, -self.length_m * c];
        self.rec.log("pendulum/rod", &LineStrips2D::new([[[0.0, 0.0], bob]])).map_err(err)?;
        self.rec.log("pendulum/bob", &Points2D::new([bob]).with_radii([0.04])).map_err(err)
    }

    /// A text log entry at a sample's time (`level`: INFO, WARN, ERROR).
    pub fn text(&self, tick: u64, time_s: f64, level: &str, text: &str) -> Result<(), RecordError> {
        self.set_time(tick, time_s);
        self.rec.log("events", &TextLog::new(text.to_string()).with_level(level.to_string())).map_err(err)
    }

    /// Send the buffered columns (one chunk per entity).
    pub fn send_batch(&mut self) -> Result<(), RecordError> {
        if self.ticks.is_empty() {
            return Ok(());
        }
        let index = || {
            [
                TimeColumn::new_sequence("tick", self.ticks.iter().copied()),
                TimeColumn::new_duration_secs("session_time", self.times.iter().copied()),
            ]
        };
        for ((path, _), col) in SERIES.iter().zip(&self.columns) {
            let cols = Scalars::new(col.iter().copied()).columns_of_unit_batches().map_err(err)?;
            self.rec.send_columns(*path, index(), cols).map_err(err)?;
        }
        self.ticks.clear();
        self.times.clear();
        self.columns.iter_mut().for_each(Vec::clear);
        Ok(())
    }

    /// Start a flush of the pipeline without waiting.
    pub fn flush_async(&self) {
        let _ = self.rec.flush_async();
    }

    /// Flush and wait up to `timeout` (events, shutdown).
    pub fn flush(&self, timeout: Duration) -> Result<(), RecordError> {
        self.rec.flush_with_timeout(timeout).map_err(err)
    }

    /// Log a static markdown document (e.g. the summary).
    pub fn document(&self, path: &str, markdown: &str) -> Result<(), RecordError> {
        self.rec.log_static(path, &TextDocument::from_markdown(markdown.to_string())).map_err(err)
    }

    /// Send what is buffered, flush, and close the stream (the footer is written on drop).
    pub fn close(mut self) -> Result<(), RecordError> {
        self.send_batch()?;
        let r = self.flush(Duration::from_secs(10));
        drop(self.rec);
        r
    }
}

/// `HOST:PORT` → `rerun+http://HOST:PORT/proxy`; full URLs are kept.
pub fn proxy_url(addr: &str) -> String {
    if addr.contains("://") { addr.to_string() } else { format!("rerun+http://{addr}/proxy") }
}
