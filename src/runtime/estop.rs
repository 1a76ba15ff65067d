//! The e-stop latch: an atomic flag the control loop checks first in every tick.
//!
//! Any thread (a key handler, a signal watcher, a test) trips it with a store; it never passes
//! through the UI's state or a queue, so the loop reacts in the next tick (within one period).
//! A signal number may be stored with it so the recorded cause is `signal`, not `estop`. Only
//! the loop clears it, on an accepted `Reset`.

use crate::telemetry::Fault;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// A cloneable handle to the e-stop latch.
#[derive(Debug, Clone, Default)]
pub struct EStopLatch {
    tripped: Arc<AtomicBool>,
    signal: Arc<AtomicI32>,
    recording: Arc<AtomicBool>,
}

impl EStopLatch {
    /// A fresh, untripped latch.
    pub fn new() -> Self {
        Self::default()
    }
    /// Trip the e-stop (cause `estop`).
    pub fn trip(&self) {
        self.tripped.store(true, Ordering::SeqCst);
    }
    /// Trip the e-stop because signal `sig` arrived (cause `signal`).
    pub fn trip_signal(&self, sig: i32) {
        self.signal.store(sig, Ordering::SeqCst);
        self.tripped.store(true, Ordering::SeqCst);
    }
    /// Trip the e-stop because the recording failed (cause `recording`).
    pub fn trip_recording(&self) {
        self.recording.store(true, Ordering::SeqCst);
        self.tripped.store(true, Ordering::SeqCst);
    }
    /// Whether it is tripped.
    pub fn is_tripped(&self) -> bool {
        self.tripped.load(Ordering::SeqCst)
    }
    /// The cause to record when tripped.
    pub fn cause(&self) -> Fault {
        if self.recording.load(Ordering::SeqCst) {
            return Fault::Recording;
        }
        match self.signal.load(Ordering::SeqCst) {
            0 => Fault::EStop,
            sig => Fault::Signal(sig),
        }
    }
    /// Clear the latch (the loop does this on an accepted reset).
    pub fn clear(&self) {
        self.signal.store(0, Ordering::SeqCst);
        self.recording.store(false, Ordering::SeqCst);
        self.tripped.store(false, Ordering::SeqCst);
    }
}
