//! A session's recording: the recorder thread fed by the control loop's sample queue, started
//! with the session's metadata and the rule that a recording failing mid-session stops the
//! session (the e-stop latch with cause `recording`); finished after the session with its
//! report, errors printed.

use crate::config::Profile;
use crate::record::{self, Recorder, RecorderConfig, RecorderSummary, RecordingMeta};
use crate::runtime::{EStopLatch, SessionBuilder};
use crate::telemetry::SessionReport;
use std::thread::JoinHandle;

/// A running recording.
pub struct Recording(JoinHandle<Recorder>);

/// Start recording `builder`'s session to `sinks` (with no sinks it still counts the samples
/// for the summary): `queue` samples of buffer, `grant` after each written sample (a fast
/// run's credit clock), the `latch` tripped if a file sink fails.
pub fn start_recording(
    builder: &mut SessionBuilder,
    sinks: &RecorderConfig,
    meta: &RecordingMeta,
    queue: usize,
    grant: Option<Box<dyn Fn() + Send>>,
    latch: &EStopLatch,
) -> Result<Recording, String> {
    let rec = Recorder::open(sinks, meta).map_err(|e| e.to_string())?;
    let rx = builder.recorder(queue);
    let on_failure = latch.clone();
    record::spawn(rx, rec, grant, Box::new(move || on_failure.trip_recording()))
        .map(Recording)
        .map_err(|e| format!("cannot start the recorder thread: {e}"))
}

/// The metadata every recording carries: the profile (and its hash), the controller, the
/// backend and the command line.
pub fn session_meta(profile: &Profile, controller: &str, backend: &str) -> RecordingMeta {
    RecordingMeta::new(profile, controller)
        .with("backend", backend)
        .with("command", std::env::args().collect::<Vec<_>>().join(" "))
}

impl Recording {
    /// Wait for the recorder to drain, log the session's report into it and close the files;
    /// write errors go to stderr (and are in the summary).
    pub fn finish(self, report: &SessionReport) -> Result<RecorderSummary, String> {
        let rec = self.0.join().map_err(|_| "the recorder thread panicked".to_string())?;
        let done = rec.finish(Some(report));
        for e in &done.errors {
            errln_safe(&format!("recording error: {e}"));
        }
        Ok(done)
    }
}

/// A line on stderr that never panics (a closed stderr is ignored).
fn errln_safe(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{line}");
}
