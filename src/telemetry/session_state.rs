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
}

impl Fault {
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
