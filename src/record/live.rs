//! The live viewer stream (`--rerun-connect`), isolated from the files.
//!
//! Rerun's gRPC sink blocks its forwarding thread while the viewer is unreachable, and every
//! sink of a stream shares that thread: a dead viewer would stall the `.rrd` as well. So the
//! live stream is its own Rerun stream on its own thread (an [`RrdSink`] to the viewer, batched
//! like the files, with the state changes as text), fed through a bounded queue with `try_send`: when the viewer cannot keep up, samples are
//! dropped *for the viewer only* and counted; the files never wait for it. At the end it gets
//! a couple of seconds to flush and is then left behind.

use super::rrd::RrdSink;
use super::{BATCH_S, RecordError, RecordingMeta};
use crate::telemetry::Telemetry;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Samples queued for the viewer (≈ 4 s at 4 kHz).
const LIVE_QUEUE: usize = 16_384;

/// The live stream's handle.
pub struct Live {
    tx: Option<SyncSender<Telemetry>>,
    thread: JoinHandle<()>,
    /// Samples the viewer's queue could not take.
    pub dropped: u64,
}

impl Live {
    /// Connect to `addr` (`HOST:PORT` or `rerun+http://HOST:PORT/proxy`) on a new thread.
    pub fn start(addr: &str, meta: &RecordingMeta) -> Result<Self, RecordError> {
        let rec = RrdSink::open(None, Some(addr), false, meta)?;
        let (tx, rx) = sync_channel(LIVE_QUEUE);
        let thread = std::thread::Builder::new()
            .name("pendulum-live".into())
            .spawn(move || drain(rx, rec))
            .map_err(|e| RecordError::Io(format!("cannot start the live stream thread: {e}")))?;
        Ok(Self { tx: Some(tx), thread, dropped: 0 })
    }

    /// Offer one sample; never blocks.
    pub fn push(&mut self, t: &Telemetry) {
        if let Some(tx) = &self.tx
            && let Err(TrySendError::Full(_)) = tx.try_send(*t)
        {
            self.dropped += 1;
        }
    }

    /// Close the queue and give the stream up to `wait` to flush; true if it finished.
    pub fn close(mut self, wait: Duration) -> bool {
        drop(self.tx.take());
        let until = Instant::now() + wait;
        while !self.thread.is_finished() && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(10));
        }
        self.thread.is_finished()
    }
}

/// Stream every sample to the viewer, a batch every [`BATCH_S`]; errors (a viewer that is
/// gone) only end the stream, never the session or its files.
fn drain(rx: Receiver<Telemetry>, mut rrd: RrdSink) {
    let mut last_batch = Instant::now();
    let mut prev_state = None;
    loop {
        let ok = match rx.recv_timeout(Duration::from_millis(10)) {
            Ok(t) => {
                let changed = prev_state.replace(t.state) != Some(t.state);
                let text = if changed { rrd.text(t.tick, t.time_s, "INFO", t.state.as_str()) } else { Ok(()) };
                text.and_then(|()| rrd.push(&t, 0)).is_ok()
            }
            Err(RecvTimeoutError::Timeout) => true,
            Err(RecvTimeoutError::Disconnected) => break,
        };
        if !ok {
            return;
        }
        if last_batch.elapsed().as_secs_f64() >= BATCH_S {
            last_batch = Instant::now();
            if rrd.send_batch().is_err() {
                return;
            }
        }
    }
    let _ = rrd.send_batch();
    let _ = rrd.close();
}
