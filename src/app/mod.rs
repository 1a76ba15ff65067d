//! The console's application state and its pure update function (no I/O here).
//!
//! Events in ([`AppEvent`]: keys, telemetry ticks, session events), actions out
//! ([`Action`]: commands for the session). The view ([`crate::ui::render`]) is a pure function
//! of [`AppState`]. The e-stop does not wait for this: the input task trips the latch first.

pub mod app_state;
pub mod history;
pub mod keys;
pub mod update;

pub use app_state::{
    AppState, Channel, Confirm, Mode, PreflightView, PresetEntry, ProfileSummary, TuneView, WINDOWS_S,
};
pub use update::{Action, AppEvent, update};
