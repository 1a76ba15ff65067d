//! Composition: what `run`, `console`, `script` and `plan` share — opening the profile's
//! motor (with the simulated motor's kick handle), recording a session (a failing recording
//! stops it) and planning within the profile's limits.
//! The layers below know nothing of each other's wiring; the front ends above stay thin.

mod hardware;
mod motor;
mod plan;
mod recording;

pub use hardware::drives_hardware;
pub use motor::{OpenedMotor, SessionError, open_motor};
pub use plan::{CheckedPlan, PlanFailure, plan_within_limits};
pub use recording::{Recording, session_meta, start_recording, timestamp_utc};
