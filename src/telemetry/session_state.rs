//! Session states and fault causes.
//!
//! ```text
//! Disarmed --Arm--> Armed --Start--> Running --Stop--> Stopped --Start--> Running
//!    ^                |                 |                 |
//!    +----Disarm------+-----------------+-----------------+
//! any --trip--> Fault(cause) / EStop  --Reset (motor disabled, at rest)--> Disarmed
//! ```
//! Fault and EStop are latched: every command but `Reset` (and `Quit`) is refused there.

use serde::Serialize;
use std::fmt;

/// Why the session tripped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fault {
    /// The operator's e-stop (latch or command).
    EStop,
    /// |θ̇| above `safety.max_velocity_rad_s`.
    VelocityLimit,
    /// |θ| (multi-turn) above `safety.max_position_rad`.
    PositionLimit,
    /// The controller produced NaN or ±inf.
    ControllerNonFinite,
    /// The controller returned an error.
    ControllerError,
    /// `safety.max_missed_replies` consecutive exchanges without a reply.
    MissedReplies,
    /// More than `safety.max_overruns` consecutive deadline overruns.
    Overrun,
    /// The motor reported this error code.
    MotorError(u8),
    /// The process received this signal (SIGINT, SIGTERM, SIGHUP).
    Signal(i32),
    /// A panic inside the loop (controller or motor code).
    Panic,
    /// The RMS torque over the thermal window exceeded `safety.rms_torque_limit_nm`.
    Thermal,
    /// A recording sink failed mid-session (disk full, file size limit, I/O error): a session
    /// whose record is lost is stopped.
    Recording,
    /// The predictive guard saw a velocity or position limit crossed within its horizon.
    PredictedLimit,
}

impl Fault {
    /// Every cause once (variants with a payload with payload 0), in declaration order: the
    /// names scenarios accept come from here, so a new cause is accepted without editing a
    /// table elsewhere. `Fault::position` does not compile until a new variant is listed.
    pub const ALL: [Fault; 13] = [
        Fault::EStop,
        Fault::VelocityLimit,
        Fault::PositionLimit,
        Fault::ControllerNonFinite,
        Fault::ControllerError,
        Fault::MissedReplies,
        Fault::Overrun,
        Fault::MotorError(0),
        Fault::Signal(0),
        Fault::Panic,
        Fault::Thermal,
        Fault::Recording,
        Fault::PredictedLimit,
    ];

    /// The index of this cause in [`Fault::ALL`] (used by the test that checks the list).
    #[cfg_attr(not(test), allow(dead_code))]
    const fn position(self) -> usize {
        match self {
            Fault::EStop => 0,
            Fault::VelocityLimit => 1,
            Fault::PositionLimit => 2,
            Fault::ControllerNonFinite => 3,
            Fault::ControllerError => 4,
            Fault::MissedReplies => 5,
            Fault::Overrun => 6,
            Fault::MotorError(_) => 7,
            Fault::Signal(_) => 8,
            Fault::Panic => 9,
            Fault::Thermal => 10,
            Fault::Recording => 11,
            Fault::PredictedLimit => 12,
        }
    }

    /// The cause called `name` (as [`Fault::as_str`] spells it).
    pub fn from_cause(name: &str) -> Option<Fault> {
        Self::ALL.iter().copied().find(|f| f.as_str() == name)
    }

    /// The snake_case cause used in JSON summaries, e.g. `velocity_limit`.
    pub fn as_str(self) -> &'static str {
        match self {
            Fault::EStop => "estop",
            Fault::VelocityLimit => "velocity_limit",
            Fault::PositionLimit => "position_limit",
            Fault::ControllerNonFinite => "controller_non_finite",
            Fault::ControllerError => "controller_error",
            Fault::MissedReplies => "missed_replies",
            Fault::Overrun => "overrun",
            Fault::MotorError(_) => "motor_error",
            Fault::Signal(_) => "signal",
            Fault::Panic => "panic",
            Fault::Thermal => "thermal",
            Fault::Recording => "recording",
            Fault::PredictedLimit => "predicted_limit",
        }
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::MotorError(code) => write!(f, "motor_error (code {code})"),
            Fault::Signal(sig) => write!(f, "signal ({sig})"),
            other => f.write_str(other.as_str()),
        }
    }
}

/// The session state machine (latched faults).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SessionState {
    /// Motor disabled.
    #[default]
    Disarmed,
    /// Motor enabled, zero torque.
    Armed,
    /// The controller acts.
    Running,
    /// The controller stopped; motor enabled, zero torque.
    Stopped,
    /// Tripped: zero torque, damping stop, disable; latched until `Reset`.
    Fault(Fault),
    /// E-stopped (the cause is `Fault::EStop` or `Fault::Signal`); latched until `Reset`.
    EStop(Fault),
}

impl SessionState {
    /// Short name, e.g. `running`, `fault`.
    pub fn as_str(self) -> &'static str {
        match self {
            SessionState::Disarmed => "disarmed",
            SessionState::Armed => "armed",
            SessionState::Running => "running",
            SessionState::Stopped => "stopped",
            SessionState::Fault(_) => "fault",
            SessionState::EStop(_) => "estop",
        }
    }
    /// The latched cause, if any.
    pub fn fault(self) -> Option<Fault> {
        match self {
            SessionState::Fault(f) | SessionState::EStop(f) => Some(f),
            _ => None,
        }
    }
    /// Whether the motor may be commanded non-zero torque in this state.
    pub fn is_running(self) -> bool {
        self == SessionState::Running
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_cause_is_listed_once_and_round_trips() {
        for (i, f) in Fault::ALL.iter().enumerate() {
            assert_eq!(f.position(), i, "{f:?} is listed at its position");
            assert_eq!(Fault::from_cause(f.as_str()), Some(*f));
        }
        assert_eq!(Fault::from_cause("thermal"), Some(Fault::Thermal));
        assert_eq!(Fault::from_cause("nope"), None);
    }
}
