//! The session event log: what happened, at which tick.

use super::session_state::Fault;
use serde::Serialize;

/// What happened in a session, for the log.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A command was applied.
    Accepted(&'static str),
    /// A command was refused in the current state.
    Refused(&'static str, &'static str),
    /// The controller was switched to this name.
    Switched(String),
    /// A trip with its cause.
    Trip(Fault),
    /// The motor was enabled.
    MotorEnabled,
    /// The motor was disabled.
    MotorDisabled,
    /// A motor call failed (message).
    MotorCallFailed(String),
    /// The RMS (thermal) torque estimate passed the warning share of its limit, N·m.
    ThermalWarning(f64),
    /// Whole turns were taken off the reported angle: (turns, angle before, after), rad.
    Unwound(i64, f64, f64),
    /// The encoder zero was set at this reported angle, rad.
    Zeroed(f64),
    /// Right after a trip: the measured state then (θ rad, θ̇ rad/s) and the bound that
    /// tripped, as text (e.g. `|θ̇| ≤ 20 rad/s`).
    TripState(f64, f64, String),
    /// The shadow model's RMS residual passed its bound: (RMS, bound), rad.
    ShadowWarning(f64, f64),
    /// The controller failed (its message, e.g. the lost gamepad); a trip follows.
    ControllerFailed(String),
}

/// One entry in the session event log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SessionEvent {
    /// Tick number.
    pub tick: u64,
    /// Session time, s.
    pub time_s: f64,
    /// What happened.
    pub kind: EventKind,
}
