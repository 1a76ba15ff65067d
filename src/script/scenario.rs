//! Scenarios (`tests/scenarios/*.toml` and user files): a scripted session with assertions.
//!
//! ```toml
//! name = "swing-up"
//! profile = "builtin"                 # or a profile name (profiles/NAME.toml) or a path
//! set = ["pendulum.damping_nms=0.1"]  # optional overrides, like --set
//! controller = "energy-shaping-lqr"   # a preset name or a path relative to this file
//! x0 = [0.0, 0.0]                     # initial state of the simulated pendulum
//! mode = "fast"                       # fast (default in sim) | paced (always on hardware)
//! steps = [
//!   "arm", "start",
//!   { until = { pos_tol_rad = 0.1, vel_tol_rad_s = 0.5, hold_s = 1.0, timeout_s = 15.0 } },
//!   { perturb = { torque_nm = 1.0, duration_s = 0.1 } },
//!   { run_for = 3.0 },
//!   { switch = "lqr" }, "estop", "reset", "stop", "disarm",
//! ]
//! [assert]
//! max_abs_torque_nm = 2.5
//! upright_by = { time_s = 10.0, pos_tol_rad = 0.1 }
//! no_trips = true                     # or: trip = "velocity_limit"
//! final_state = { state = [3.141592653589793, 0.0], pos_tol_rad = 0.1, vel_tol_rad_s = 0.5 }
//! ```
//! Unknown keys, wrong types and out-of-range values are rejected with `file:line:column`,
//! the field and the accepted range, like profiles; so is a scenario without any assertion.

//!
//! The types are here; `scenario_load` reads and validates the files ([`Scenario::load`]).

use crate::config::Override;
use crate::plant::State;
use std::path::PathBuf;

/// Session states a condition may name.
pub const SESSION_STATES: [&str; 6] = ["disarmed", "armed", "running", "stopped", "fault", "estop"];

/// Fast (unpaced, lock step, deterministic) or paced (real time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Simulated time, as fast as possible.
    Fast,
    /// Real time.
    Paced,
}

/// A condition on the sampled state.
#[derive(Debug, Clone, PartialEq)]
pub struct StateCondition {
    /// Target state (default: upright [π, 0]).
    pub target: State,
    /// Angle tolerance (wrapped difference), rad.
    pub pos_tol_rad: Option<f64>,
    /// Velocity tolerance, rad/s.
    pub vel_tol_rad_s: Option<f64>,
    /// Session state name (one of [`SESSION_STATES`]).
    pub session: Option<String>,
    /// Motor enable flag.
    pub motor_enabled: Option<bool>,
}

/// One step of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// Enable the motor.
    Arm,
    /// Let the controller act.
    Start,
    /// Zero torque, motor enabled.
    Stop,
    /// Zero torque, then disable.
    Disarm,
    /// Trip the e-stop.
    EStop,
    /// Clear a latched fault (motor disabled, at rest).
    Reset,
    /// Keep going, s.
    RunFor(f64),
    /// Wait until `cond` has held for `hold_s`; fail after `timeout_s`.
    Until {
        /// The condition.
        cond: StateCondition,
        /// How long it must hold, s.
        hold_s: f64,
        /// Give up after, s.
        timeout_s: f64,
    },
    /// External torque pulse (sim only).
    Perturb {
        /// N·m.
        torque_nm: f64,
        /// s.
        duration_s: f64,
    },
    /// Switch to this preset (resolved name or path).
    Switch(String),
}

impl Step {
    /// Short label for reports, e.g. `run_for 2 s`.
    pub fn label(&self) -> String {
        match self {
            Step::Arm => "arm".into(),
            Step::Start => "start".into(),
            Step::Stop => "stop".into(),
            Step::Disarm => "disarm".into(),
            Step::EStop => "estop".into(),
            Step::Reset => "reset".into(),
            Step::RunFor(s) => format!("run_for {s} s"),
            Step::Until { timeout_s, .. } => format!("until (timeout {timeout_s} s)"),
            Step::Perturb { torque_nm, duration_s } => format!("perturb {torque_nm} N·m for {duration_s} s"),
            Step::Switch(p) => format!("switch to {p}"),
        }
    }
}

/// The `[assert]` table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Asserts {
    /// max(|τ measured|, |τ commanded|) ≤ this, N·m.
    pub max_abs_torque_nm: Option<f64>,
    /// The shadow model's RMS residual stays ≤ this, rad.
    pub max_shadow_rms_rad: Option<f64>,
    /// The shadow model warns (`Some(true)`), or never does (`Some(false)`).
    pub shadow_warning: Option<bool>,
    /// Upright within the condition's tolerances at some time ≤ the given time, s.
    pub upright_by: Option<(f64, StateCondition)>,
    /// No trip at all.
    pub no_trips: bool,
    /// This trip occurs.
    pub trip: Option<String>,
    /// The last sample satisfies this.
    pub final_state: Option<StateCondition>,
}

/// Where the profile comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ProfileRef {
    /// The built-in simulation profile.
    Builtin,
    /// A profile file.
    Path(PathBuf),
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Source file.
    pub path: PathBuf,
    /// One line.
    pub description: String,
    /// Profile.
    pub profile: ProfileRef,
    /// Overrides.
    pub set: Vec<Override>,
    /// Controller preset (name, or a path resolved against the scenario's directory).
    pub controller: String,
    /// Initial simulated state.
    pub x0: Option<State>,
    /// Requested mode (None: fast in sim, paced on hardware).
    pub mode: Option<Mode>,
    /// Backstop on session time, s.
    pub max_duration_s: f64,
    /// Steps.
    pub steps: Vec<Step>,
    /// Assertions.
    pub asserts: Asserts,
}
