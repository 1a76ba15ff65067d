//! What a finished session reports.

use super::{Fault, LoopStats, SessionEvent, SessionState, Telemetry};
use crate::actuator::MotorCommand;

/// What a finished session reports.
#[derive(Debug, Clone)]
pub struct SessionReport {
    /// The last sample.
    pub last: Telemetry,
    /// Final state.
    pub state: SessionState,
    /// The latched cause, if any.
    pub fault: Option<Fault>,
    /// Whether the motor ended disabled (always true unless `disable` failed).
    pub motor_disabled: bool,
    /// The motor answered the last disable sequence (false: the frames were sent but a silent
    /// motor or bus did not confirm them).
    pub disable_confirmed: bool,
    /// The last command sent to the motor.
    pub last_command: Option<MotorCommand>,
    /// Loop statistics.
    pub stats: LoopStats,
    /// Everything that happened.
    pub events: Vec<SessionEvent>,
    /// Events after the first `runtime::EVENT_CAPACITY`, counted but not kept.
    pub events_not_kept: u64,
    /// The measured state when the session tripped (θ rad, θ̇ rad/s), if it did.
    pub trip_state: Option<(f64, f64)>,
}
