//! Recordings: every telemetry sample to a Rerun `.rrd` file (and/or a live viewer) and to a
//! CSV in the reference's `data_measured.csv` format, written incrementally.
//!
//! The control thread offers each sample to a bounded queue with `try_send` and never blocks;
//! a full queue drops the sample and counts it (`LoopStats::dropped_samples`). The recorder
//! thread ([`spawn`]) drains the queue into a [`Recorder`], which notices gaps in the tick
//! numbers, reports them in the recording (`/recorder/dropped`, a warning in `/events`) and in
//! its [`RecorderSummary`]. It sends a batch every [`BATCH_S`] (session or wall time), flushes
//! the CSV with it, starts a Rerun flush every other batch, and flushes right away (blocking,
//! in the recorder thread, never in the loop) on every state change: arm, start, stop, trip,
//! e-stop. Memory stays bounded: one batch of columns plus the queue.
//!
//! `src/record/rrd.rs` is the only file in the crate that imports `rerun`. See
//! `docs/recording.md` for the entity tree, the CSV columns and the crash behaviour.

pub mod csv_sink;
pub mod live;
pub mod read;
mod recorder;
pub mod replay;
pub mod rrd;

pub use read::{RecordedRow, RecordingReader};
pub use recorder::{FOOTER_MAX_SESSION_S, Recorder, RecorderConfig, RecorderSummary, spawn};

use crate::config::Profile;
use thiserror::Error;

/// One batch spans at most this much session time (and wall time), s.
pub const BATCH_S: f64 = 0.05;

/// Why a recording could not be written or read.
#[derive(Debug, Error)]
pub enum RecordError {
    /// A file could not be created, written or read.
    #[error("{0}")]
    Io(String),
    /// The Rerun SDK refused.
    #[error("rerun: {0}")]
    Rerun(String),
    /// `--rerun-connect` is not a usable address.
    #[error("--rerun-connect {0} (expected HOST:PORT or rerun+http://HOST:PORT/proxy)")]
    Connect(String),
    /// A recording file is malformed.
    #[error("{0}")]
    Format(String),
}

/// Static facts about a recording, written once at its start.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecordingMeta {
    /// Rerun recording id.
    pub recording_id: String,
    /// `pendulum` version and the git commit it was built from.
    pub software_version: String,
    /// Profile name.
    pub profile_name: String,
    /// [`Profile::hash`].
    pub profile_hash: String,
    /// The validated profile as JSON (what the hash covers).
    pub profile_json: String,
    /// Controller preset name.
    pub controller: String,
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Pendulum length for the drawing, m.
    pub length_m: f64,
    /// More `key: value` lines (scenario, backend, command line).
    pub extra: Vec<(String, String)>,
}

impl RecordingMeta {
    /// The metadata of a session on `profile` with `controller`.
    pub fn new(profile: &Profile, controller: &str) -> Self {
        let stamp = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_millis());
        Self {
            recording_id: format!("pendulum-{stamp}-{}", std::process::id()),
            software_version: format!("{} ({})", env!("CARGO_PKG_VERSION"), env!("PENDULUM_GIT_COMMIT")),
            profile_name: profile.name.clone(),
            profile_hash: profile.hash(),
            profile_json: serde_json::to_string_pretty(profile).unwrap_or_default(),
            controller: controller.to_string(),
            rate_hz: profile.loop_.rate_hz,
            length_m: profile.pendulum.length_m,
            extra: Vec::new(),
        }
    }

    /// Add a `key: value` line.
    pub fn with(mut self, key: &str, value: impl Into<String>) -> Self {
        self.extra.push((key.to_string(), value.into()));
        self
    }
}
