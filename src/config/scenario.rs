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

use super::check::{invalid, number};
use super::error::ConfigError;
use super::overrides::Override;
use super::raw::Field;
use super::scenario_check::{Loc, asserts, state, step};
use super::scenario_raw::RawScenario;
use super::source::SourceText;
use crate::plant::State;
use std::path::{Path, PathBuf};

/// Session states a condition may name.
pub const SESSION_STATES: [&str; 6] = ["disarmed", "armed", "running", "stopped", "fault", "estop"];
/// Trip causes an assertion may name.
pub const TRIPS: [&str; 10] = [
    "estop",
    "velocity_limit",
    "position_limit",
    "controller_non_finite",
    "controller_error",
    "missed_replies",
    "overrun",
    "motor_error",
    "signal",
    "panic",
];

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

impl Scenario {
    /// Load and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::from_source(&SourceText::read(path)?, path)
    }

    /// Validate scenario text; `path` anchors relative profile and preset paths.
    pub fn from_source(src: &SourceText, path: &Path) -> Result<Self, ConfigError> {
        let raw: RawScenario = src.parse().map_err(|e| with_line(src, e))?;
        let loc = Loc(src);
        let dir = path.parent().unwrap_or(Path::new("."));
        let controller = raw.controller.as_ref().map_or_else(|| "none".to_string(), |c| relative(dir, c.get_ref()));
        let steps = match &raw.steps {
            Some(s) => {
                s.get_ref().iter().enumerate().map(|(i, st)| step(&loc, i, st, dir)).collect::<Result<_, _>>()?
            }
            None => Vec::new(),
        };
        let sc = Scenario {
            name: super::check::text(&loc, "name", &raw.name)?.unwrap_or_else(|| {
                path.file_stem().map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned())
            }),
            path: path.to_path_buf(),
            description: super::check::text(&loc, "description", &raw.description)?.unwrap_or_default(),
            profile: profile_ref(raw.profile.as_ref(), dir),
            set: overrides(&loc, raw.set.as_ref())?,
            controller,
            x0: raw.x0.as_ref().map(|f| state(&loc, "x0", f)).transpose()?,
            mode: mode(&loc, raw.mode.as_ref())?,
            max_duration_s: raw
                .max_duration_s
                .as_ref()
                .map_or(Ok(600.0), |f| number(&loc, "max_duration_s", f, (0.0, true), (86_400.0, false), "s"))?,
            steps,
            asserts: asserts(&loc, raw.asserts.as_ref())?,
        };
        if sc.asserts == Asserts::default() {
            return Err(ConfigError::Missing {
                path: src.name.clone(),
                field: "assert".into(),
                hint: "at least one assertion in [assert]: max_abs_torque_nm, upright_by, no_trips = true, trip or \
                       final_state; a scenario without one would pass whatever the session does"
                    .into(),
            });
        }
        Ok(sc)
    }
}

/// Name the source line of a parse error, so a wrong type names its key.
fn with_line(src: &SourceText, e: ConfigError) -> ConfigError {
    match e {
        ConfigError::Parse { location, message } => {
            let line = location.rsplit(':').nth(1).and_then(|l| l.parse::<usize>().ok());
            let text = line.and_then(|l| src.text.lines().nth(l.saturating_sub(1))).map(str::trim);
            let message = match text {
                Some(t) if !t.is_empty() => format!("{message} (in `{t}`)"),
                _ => message,
            };
            ConfigError::Parse { location, message }
        }
        other => other,
    }
}

/// `name` resolved against `dir` when it is a relative path (a bare name stays a name).
pub(super) fn relative(dir: &Path, name: &str) -> String {
    let p = Path::new(name);
    if (name.contains('/') || name.ends_with(".toml")) && p.is_relative() {
        dir.join(p).display().to_string()
    } else {
        name.to_string()
    }
}

fn profile_ref(f: Option<&Field<String>>, dir: &Path) -> ProfileRef {
    match f.map(|f| f.get_ref().as_str()) {
        None | Some("builtin") => ProfileRef::Builtin,
        Some(name) if name.contains('/') || name.ends_with(".toml") => {
            ProfileRef::Path(PathBuf::from(relative(dir, name)))
        }
        Some(name) => {
            let candidates = [PathBuf::from("profiles"), Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles")];
            let found = candidates.iter().map(|d| d.join(format!("{name}.toml"))).find(|p| p.is_file());
            ProfileRef::Path(found.unwrap_or_else(|| PathBuf::from("profiles").join(format!("{name}.toml"))))
        }
    }
}

fn overrides(loc: &Loc<'_>, f: Option<&Field<Vec<Field<String>>>>) -> Result<Vec<Override>, ConfigError> {
    let Some(list) = f else { return Ok(Vec::new()) };
    list.get_ref()
        .iter()
        .map(|s| {
            s.get_ref().parse::<Override>().map_err(|e| invalid(loc, "set", s, format!("is not an override: {e}")))
        })
        .collect()
}

fn mode(loc: &Loc<'_>, f: Option<&Field<String>>) -> Result<Option<Mode>, ConfigError> {
    match f.map(|f| (f, f.get_ref().as_str())) {
        None => Ok(None),
        Some((_, "fast")) => Ok(Some(Mode::Fast)),
        Some((_, "paced")) => Ok(Some(Mode::Paced)),
        Some((f, _)) => Err(invalid(loc, "mode", f, "is not a mode (accepted: \"fast\", \"paced\")".into())),
    }
}
