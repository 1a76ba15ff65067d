//! The recorder: one consumer of the telemetry queue feeding the Rerun and CSV sinks.

use super::csv_sink::CsvSink;
use super::live::Live;
use super::rrd::RrdSink;
use super::{BATCH_S, RecordError, RecordingMeta};
use crate::telemetry::{EventKind, SessionReport, SessionState, Telemetry};
use serde::Serialize;
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Where a recording goes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecorderConfig {
    /// `.rrd` file.
    pub rrd: Option<PathBuf>,
    /// Live viewer address (`HOST:PORT` or `rerun+http://HOST:PORT/proxy`).
    pub connect: Option<String>,
    /// CSV file.
    pub csv: Option<PathBuf>,
    /// Leave out the `.rrd` footer (its chunk index grows with the session; add it later with
    /// `rerun rrd optimize`).
    pub no_rrd_footer: bool,
}

/// Sessions longer than this skip the `.rrd` footer by default (its index would exceed
/// ~200 MiB of memory), s.
pub const FOOTER_MAX_SESSION_S: f64 = 600.0;

impl RecorderConfig {
    /// Whether anything is recorded.
    pub fn is_empty(&self) -> bool {
        self.rrd.is_none() && self.connect.is_none() && self.csv.is_none()
    }
}

/// What a finished recording reports.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RecorderSummary {
    /// Samples written.
    pub samples: u64,
    /// Samples in the `running` state.
    pub running_samples: u64,
    /// Samples the queue could not take (the larger of the tick gaps seen and the loop's count).
    pub dropped_samples: u64,
    /// Batches sent.
    pub batches: u64,
    /// The `.rrd` file, if any.
    pub rrd: Option<String>,
    /// The CSV file, if any.
    pub csv: Option<String>,
    /// The live viewer address, if any.
    pub live: Option<String>,
    /// Samples the live viewer's queue could not take (the files still have them).
    pub live_dropped_samples: u64,
    /// Whether the live stream finished flushing within 2 s of the end.
    pub live_delivered: bool,
    /// Write errors (a sink that fails is closed; the other one goes on).
    pub errors: Vec<String>,
}

/// Consumes samples and writes them to the sinks.
pub struct Recorder {
    rrd: Option<RrdSink>,
    csv: Option<CsvSink>,
    live: Option<Live>,
    summary: RecorderSummary,
    next_tick: Option<u64>,
    prev: Option<(SessionState, &'static str)>,
    batch_start_s: f64,
    batch_len: usize,
    last_flush: Instant,
}

impl Recorder {
    /// Whether a file sink has failed (a dead live viewer does not count).
    pub fn has_failed(&self) -> bool {
        !self.summary.errors.is_empty()
    }

    /// Open the sinks of `cfg` (the live viewer on its own thread, see [`super::live`]).
    pub fn open(cfg: &RecorderConfig, meta: &RecordingMeta) -> Result<Self, RecordError> {
        let rrd = cfg.rrd.as_deref().map(|p| RrdSink::open(Some(p), None, !cfg.no_rrd_footer, meta)).transpose()?;
        let csv = cfg.csv.as_deref().map(CsvSink::create).transpose()?;
        let live = cfg.connect.as_deref().map(|a| Live::start(a, meta)).transpose()?;
        let summary = RecorderSummary {
            rrd: cfg.rrd.as_ref().map(|p| p.display().to_string()),
            csv: cfg.csv.as_ref().map(|p| p.display().to_string()),
            live: cfg.connect.clone(),
            ..RecorderSummary::default()
        };
        Ok(Self::with_sinks(rrd, csv, live, summary))
    }

    fn with_sinks(rrd: Option<RrdSink>, csv: Option<CsvSink>, live: Option<Live>, summary: RecorderSummary) -> Self {
        Self {
            rrd,
            csv,
            live,
            summary,
            next_tick: None,
            prev: None,
            batch_start_s: 0.0,
            batch_len: 0,
            last_flush: Instant::now(),
        }
    }

    /// Close a failing sink and remember why.
    fn check(&mut self, r: Result<(), RecordError>, which: &str) {
        if let Err(e) = r {
            self.summary.errors.push(format!("{which}: {e}"));
            match which {
                "rrd" => self.rrd = None,
                _ => self.csv = None,
            }
        }
    }

    fn text(&mut self, t: &Telemetry, level: &str, msg: &str) {
        if let Some(r) = &self.rrd {
            let res = r.text(t.tick, t.time_s, level, msg);
            self.check(res, "rrd");
        }
    }

    /// Write one sample.
    pub fn push(&mut self, t: &Telemetry) {
        if let Some(n) = self.next_tick
            && t.tick > n
        {
            self.summary.dropped_samples += t.tick - n;
            let msg = format!("recorder: {} samples dropped before tick {} (queue full)", t.tick - n, t.tick);
            self.text(t, "WARN", &msg);
        }
        self.next_tick = Some(t.tick + 1);
        if let Some(l) = &mut self.live {
            l.push(t);
        }
        let changed = self.note_changes(t);
        if let Some(c) = &mut self.csv {
            let r = c.push(t);
            self.check(r, "csv");
        }
        if let Some(r) = &mut self.rrd {
            let res = r.push(t, self.summary.dropped_samples);
            self.check(res, "rrd");
        }
        self.summary.samples += 1;
        self.summary.running_samples += u64::from(t.state.is_running());
        if self.batch_len == 0 {
            self.batch_start_s = t.time_s;
        }
        self.batch_len += 1;
        if changed {
            self.flush_now();
        } else if t.time_s - self.batch_start_s >= BATCH_S - 1e-9 || self.last_flush.elapsed().as_secs_f64() >= BATCH_S
        {
            self.send_batch();
        }
    }

    /// State changes and controller switches as text entries; true if the state changed.
    fn note_changes(&mut self, t: &Telemetry) -> bool {
        let prev = self.prev.replace((t.state, t.controller));
        let (state_changed, ctrl_changed) = match prev {
            None => (true, false),
            Some((s, c)) => (s != t.state, c != t.controller),
        };
        if state_changed {
            let (level, msg) = match t.state.fault() {
                Some(f) => (
                    "ERROR",
                    format!("{} ({f}) at θ = {:.4} rad, θ̇ = {:.4} rad/s", t.state.as_str(), t.pos_rad, t.vel_rad_s),
                ),
                None => ("INFO", format!("state: {}", t.state.as_str())),
            };
            self.text(t, level, &msg);
        }
        if ctrl_changed {
            self.text(t, "INFO", &format!("controller: {}", t.controller));
        }
        state_changed
    }

    /// Call when no sample came for a while: keeps the files ≤ one batch old.
    pub fn poll(&mut self) {
        if self.batch_len > 0 && self.last_flush.elapsed().as_secs_f64() >= BATCH_S {
            self.send_batch();
        }
    }

    fn send_batch(&mut self) {
        self.summary.batches += 1;
        if let Some(r) = &mut self.rrd {
            let res = r.send_batch();
            if res.is_ok() && self.summary.batches.is_multiple_of(2) {
                r.flush_async();
            }
            self.check(res, "rrd");
        }
        if let Some(c) = &mut self.csv {
            let res = c.flush();
            self.check(res, "csv");
        }
        self.batch_len = 0;
        self.last_flush = Instant::now();
    }

    /// Send and flush everything now (blocking up to 1 s for the `.rrd`).
    pub fn flush_now(&mut self) {
        self.send_batch();
        if let Some(r) = &self.rrd {
            // A live viewer that is gone must not stop the recording: only file errors count.
            let _ = r.flush(Duration::from_secs(1));
        }
    }

    /// Log the session's event log and a summary, flush, and close the files.
    pub fn finish(mut self, report: Option<&SessionReport>) -> RecorderSummary {
        if let Some(rep) = report {
            self.summary.dropped_samples = self.summary.dropped_samples.max(rep.stats.dropped_samples);
        }
        self.send_batch();
        if let Some(r) = self.rrd.take() {
            let res = log_report(&r, report, &self.summary).and_then(|()| r.close());
            self.check(res, "rrd");
        }
        if let Some(mut c) = self.csv.take() {
            let res = c.flush();
            self.check(res, "csv");
        }
        if let Some(l) = self.live.take() {
            self.summary.live_dropped_samples = l.dropped;
            self.summary.live_delivered = l.close(Duration::from_secs(2));
        }
        self.summary
    }

    /// The summary so far.
    pub fn summary(&self) -> &RecorderSummary {
        &self.summary
    }
}

fn log_report(r: &RrdSink, report: Option<&SessionReport>, s: &RecorderSummary) -> Result<(), RecordError> {
    let mut md =
        format!("# session summary\n\n* samples recorded: {}\n* samples dropped: {}\n", s.samples, s.dropped_samples);
    if let Some(rep) = report {
        for e in &rep.events {
            let (level, text) = match &e.kind {
                EventKind::Trip(f) => ("ERROR", format!("trip: {f}")),
                EventKind::Refused(c, why) => ("WARN", format!("refused {c}: {why}")),
                other => ("DEBUG", format!("{other:?}").to_lowercase()),
            };
            r.text(e.tick, e.time_s, level, &format!("event log: {text}"))?;
        }
        let st = &rep.stats;
        md.push_str(&format!(
            "* final state: {}{}\n* ticks: {}, rate {:.1} Hz, overruns {}\n* jitter p50/p99/max: {:.1}/{:.1}/{:.1} µs\n* compute p50/p99/max: {:.1}/{:.1}/{:.1} µs\n* motor disabled: {}\n",
            rep.state.as_str(),
            rep.fault.map_or(String::new(), |f| format!(" ({f})")),
            st.ticks,
            st.rate_hz,
            st.overruns,
            st.jitter_p50_s * 1e6,
            st.jitter_p99_s * 1e6,
            st.jitter_max_s * 1e6,
            st.compute_p50_s * 1e6,
            st.compute_p99_s * 1e6,
            st.compute_max_s * 1e6,
            rep.motor_disabled
        ));
    }
    r.document("meta/summary", &md)
}

/// Run a recorder on its own thread until every sender of `rx` is gone.
///
/// `after_each` runs after each sample is written (a fast run grants its credit clock the next
/// tick there); `on_failure` runs once, when a file sink first fails: the caller stops the
/// session there (a session whose record is lost is a failed session).
pub fn spawn(
    rx: Receiver<Telemetry>,
    mut rec: Recorder,
    after_each: Option<Box<dyn Fn() + Send>>,
    on_failure: Box<dyn Fn() + Send>,
) -> std::io::Result<JoinHandle<Recorder>> {
    std::thread::Builder::new().name("pendulum-recorder".into()).spawn(move || {
        let mut reported = false;
        loop {
            match rx.recv_timeout(Duration::from_millis(10)) {
                Ok(t) => {
                    rec.push(&t);
                    if let Some(f) = &after_each {
                        f();
                    }
                }
                Err(RecvTimeoutError::Timeout) => rec.poll(),
                Err(RecvTimeoutError::Disconnected) => break,
            }
            if !reported && rec.has_failed() {
                reported = true;
                on_failure();
            }
        }
        rec
    })
}
