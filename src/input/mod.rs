//! Operator input devices: the gamepad of the `gamepad` controller (reference
//! `controllers/gamepad/gamepad.py`), read from a Linux input device through the `evdev` crate
//! on a thread of its own.
//!
//! | file | job |
//! |---|---|
//! | [`mapping`] | which axis and buttons mean what; the stick's normalisation and dead zone |
//! | [`state`] | the latest stick and buttons, shared lock-free with the control thread, and the device's liveness |
//! | [`device`] | finding and opening the device, and the reader thread |

pub mod device;
pub mod mapping;
pub mod state;

pub use device::{GamepadError, open_gamepad};
pub use mapping::{AxisRange, GamepadMapping};
pub use state::{GamepadShared, GamepadSnapshot};
