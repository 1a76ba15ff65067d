//! What the control loop publishes, as plain data: one tick's sample ([`Telemetry`]), the loop
//! statistics, the session state and fault causes, the event log and the final report.
//!
//! A leaf: the runtime produces these, the recorder, the console and the scripts consume
//! them, and none of those has to depend on another for the types.

mod event;
mod report;
mod sample;
mod session_state;

pub use event::{EventKind, SessionEvent};
pub use report::SessionReport;
pub use sample::{LoopStats, Telemetry, is_swung_up};
pub use session_state::{Fault, SessionState};
