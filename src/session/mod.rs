//! Composition: what `run`, `console`, `script`, `plan`, the `motor` tools and `preflight`
//! share — choosing and opening the profile's motor (the simulated motor with its kick handle,
//! the virtual AK80-6 behind the real driver, or the bench's), recording a session (a failing recording
//! stops it) and planning within the profile's limits.
//! The layers below know nothing of each other's wiring; the front ends above stay thin.

mod bringup;
mod hardware;
mod motor;
mod plan;
mod preflight;
mod recording;

pub use bringup::{BringUpMotor, Closed, HoldReport, LinkProfile, ZERO_MAX_VELOCITY_RAD_S};
pub use hardware::{choose_backend, drives_hardware};
pub use motor::{EmulatorEnd, OpenedMotor, SessionError, emulator_end, open_motor, open_virtual_motor};
pub use plan::{CheckedPlan, PlanFailure, plan_within_limits};
pub use preflight::{
    Check, Cleared, Preflight, PreflightInputs, PreflightRefusal, open_checked, preflight_unopened, run_preflight,
};
pub use recording::{Recording, preset_text, session_meta, start_recording, timestamp_utc};
