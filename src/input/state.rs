//! The gamepad's latest state, written by the reader thread and read by the control loop and
//! the console without locks (atomics; the error text behind a mutex only the reader writes).
//!
//! A stick held still sends no events, so the state is never judged stale by its age: only
//! `connected` (cleared by the reader when the device is gone, a read fails or the thread
//! ends) says whether the values may be used.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::time::Instant;

/// The mapped buttons.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Button {
    /// The first take-over button.
    TakeOverA,
    /// The second take-over button.
    TakeOverB,
    /// The e-stop button.
    Estop,
    /// The hold-to-enable button.
    Enable,
}

impl Button {
    /// Its bit in the button mask of [`GamepadShared::read_live`].
    pub fn bit(self) -> u32 {
        match self {
            Self::TakeOverA => 1,
            Self::TakeOverB => 2,
            Self::Estop => 4,
            Self::Enable => 8,
        }
    }
}

/// The shared state.
#[derive(Debug)]
pub struct GamepadShared {
    name: String,
    stick_bits: AtomicU64,
    buttons: AtomicU32,
    connected: AtomicBool,
    last_event_ns: AtomicU64,
    epoch: Instant,
    error: Mutex<Option<String>>,
}

/// A copy of the state at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct GamepadSnapshot {
    /// The device's name.
    pub name: String,
    /// Whether the device is there and being read.
    pub connected: bool,
    /// The stick, in [−1, 1].
    pub stick: f64,
    /// The take-over buttons.
    pub take_over: [bool; 2],
    /// The e-stop button.
    pub estop: bool,
    /// The hold-to-enable button (false when none is mapped).
    pub enable: bool,
    /// Seconds since the last event (a held stick sends none: this is not staleness).
    pub age_s: f64,
    /// Why the device was lost, once it was.
    pub error: Option<String>,
}

impl GamepadShared {
    /// A disconnected, centred gamepad called `name`.
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            stick_bits: AtomicU64::new(0f64.to_bits()),
            buttons: AtomicU32::new(0),
            connected: AtomicBool::new(false),
            last_event_ns: AtomicU64::new(0),
            epoch: Instant::now(),
            error: Mutex::new(None),
        }
    }

    /// Set the stick.
    pub fn set_stick(&self, v: f64) {
        self.stick_bits.store(v.to_bits(), Ordering::Release);
    }

    /// Press or release a button.
    pub fn set_button(&self, b: Button, pressed: bool) {
        if pressed {
            self.buttons.fetch_or(b.bit(), Ordering::AcqRel);
        } else {
            self.buttons.fetch_and(!b.bit(), Ordering::AcqRel);
        }
    }

    /// Note that an event arrived.
    pub fn touch(&self) {
        self.last_event_ns.store(self.epoch.elapsed().as_nanos() as u64, Ordering::Release);
    }

    /// Mark the device present.
    pub fn set_connected(&self, c: bool) {
        self.connected.store(c, Ordering::Release);
    }

    /// Mark the device lost, with the reason; the stick and buttons are released.
    pub fn lose(&self, why: String) {
        // the reason first, so that whoever sees `connected == false` finds it
        if let Ok(mut e) = self.error.lock() {
            e.get_or_insert(why);
        }
        self.connected.store(false, Ordering::SeqCst);
        self.set_stick(0.0);
        self.buttons.store(0, Ordering::SeqCst);
    }

    /// The stick and the buttons if the device was connected after they were read (they are
    /// loaded first, then liveness: a `true` proves the values were read before any loss).
    #[inline]
    pub fn read_live(&self) -> Option<(f64, u32)> {
        let stick = f64::from_bits(self.stick_bits.load(Ordering::SeqCst));
        let buttons = self.buttons.load(Ordering::SeqCst);
        self.connected.load(Ordering::SeqCst).then_some((stick, buttons))
    }

    /// Whether the device is there and being read.
    #[inline]
    pub fn connected(&self) -> bool {
        self.connected.load(Ordering::Acquire)
    }

    /// The stick.
    #[inline]
    pub fn stick(&self) -> f64 {
        f64::from_bits(self.stick_bits.load(Ordering::Acquire))
    }

    /// Whether `b` is held.
    #[inline]
    pub fn pressed(&self, b: Button) -> bool {
        self.buttons.load(Ordering::Acquire) & b.bit() != 0
    }

    /// Why it was lost (a copy; `None` while connected).
    pub fn error(&self) -> Option<String> {
        self.error.lock().ok().and_then(|e| e.clone())
    }

    /// A copy of everything.
    pub fn snapshot(&self) -> GamepadSnapshot {
        let last = self.last_event_ns.load(Ordering::Acquire);
        GamepadSnapshot {
            name: self.name.clone(),
            connected: self.connected(),
            stick: self.stick(),
            take_over: [self.pressed(Button::TakeOverA), self.pressed(Button::TakeOverB)],
            estop: self.pressed(Button::Estop),
            enable: self.pressed(Button::Enable),
            age_s: (self.epoch.elapsed().as_nanos() as u64).saturating_sub(last) as f64 * 1e-9,
            error: self.error(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn losing_the_device_releases_everything_and_keeps_the_first_reason() {
        let s = GamepadShared::new("pad");
        s.set_connected(true);
        s.set_stick(0.7);
        s.set_button(Button::TakeOverA, true);
        s.set_button(Button::TakeOverB, true);
        assert!(s.pressed(Button::TakeOverA) && s.pressed(Button::TakeOverB));
        s.lose("read error: No such device".into());
        s.lose("reader thread ended".into());
        let snap = s.snapshot();
        assert!(!snap.connected);
        assert_eq!((snap.stick, snap.take_over), (0.0, [false, false]));
        assert_eq!(snap.error.as_deref(), Some("read error: No such device"));
    }
}
