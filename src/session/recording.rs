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
    let meta = RecordingMeta::new(profile, controller)
        .with("backend", backend)
        .with("command", std::env::args().collect::<Vec<_>>().join(" "));
    match preset_text(controller) {
        Some(text) => meta.with("preset", text),
        None => meta,
    }
}

/// The resolved text of a controller preset (bundled or on disk), for the record.
pub fn preset_text(controller: &str) -> Option<String> {
    if controller == "none" {
        return None;
    }
    let path = crate::controllers::build::resolve_preset(controller, None).ok()?;
    crate::bundle::read(&path).map(str::to_string).or_else(|| std::fs::read_to_string(&path).ok())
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

/// The current UTC time as `YYYYMMDD-HHMMSS`, for recording names.
pub fn timestamp_utc() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    format_utc(secs)
}

/// `YYYYMMDD-HHMMSS` of `secs` since the Unix epoch (proleptic Gregorian, H. Hinnant's
/// days-to-civil algorithm).
fn format_utc(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}{month:02}{day:02}-{:02}{:02}{:02}", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::format_utc;

    #[test]
    fn utc_stamps() {
        assert_eq!(format_utc(0), "19700101-000000");
        assert_eq!(format_utc(951_782_400), "20000229-000000");
        assert_eq!(format_utc(1_797_382_923), "20261216-010203");
    }
}
