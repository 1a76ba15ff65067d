//! Raw, span-carrying serde shapes of a scenario file (see [`super::scenario`]).

use crate::config::raw::Field;
use serde::de::value::MapAccessDeserializer;
use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use std::fmt;

/// The whole file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    /// Name (default: the file stem).
    pub name: Option<Field<String>>,
    /// One line.
    pub description: Option<Field<String>>,
    /// `builtin`, a profile name (`profiles/NAME.toml`) or a path relative to the scenario.
    pub profile: Option<Field<String>>,
    /// Profile overrides, like `--set`.
    pub set: Option<Field<Vec<Field<String>>>>,
    /// Controller preset (name or path relative to the scenario).
    pub controller: Option<Field<String>>,
    /// Initial state of the simulated pendulum, [θ, θ̇].
    pub x0: Option<Field<[f64; 2]>>,
    /// `fast` or `paced`.
    pub mode: Option<Field<String>>,
    /// Backstop on session time, s.
    pub max_duration_s: Option<Field<f64>>,
    /// The steps, in order.
    pub steps: Option<Field<Vec<Field<RawStep>>>>,
    /// `[assert]`.
    #[serde(rename = "assert")]
    pub asserts: Option<RawAsserts>,
}

/// A state condition: `state` ([θ, θ̇], default upright) within tolerances, a session state,
/// the motor's enable flag.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCondition {
    /// Target [θ, θ̇].
    pub state: Option<Field<[f64; 2]>>,
    /// |θ − θ*| (wrapped to ±π) tolerance, rad.
    pub pos_tol_rad: Option<Field<f64>>,
    /// |θ̇ − θ̇*| tolerance, rad/s.
    pub vel_tol_rad_s: Option<Field<f64>>,
    /// Session state name.
    pub session: Option<Field<String>>,
    /// Motor enabled or not.
    pub motor_enabled: Option<Field<bool>>,
    /// `until` only: the condition must hold this long, s.
    pub hold_s: Option<Field<f64>>,
    /// `until` only: give up after this long, s.
    pub timeout_s: Option<Field<f64>>,
    /// `upright_by` only: by this session time, s.
    pub time_s: Option<Field<f64>>,
}

/// `perturb = { torque_nm, duration_s }`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPerturb {
    /// External torque, N·m.
    pub torque_nm: Option<Field<f64>>,
    /// Duration, s.
    pub duration_s: Option<Field<f64>>,
}

/// A step written as a table: exactly one key.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStepTable {
    /// Keep going for this long, s.
    pub run_for: Option<Field<f64>>,
    /// Wait for a condition.
    pub until: Option<Field<RawCondition>>,
    /// External torque pulse (sim).
    pub perturb: Option<Field<RawPerturb>>,
    /// Switch to this controller preset.
    pub switch: Option<Field<String>>,
}

/// A step: a bare name (`"arm"`) or a one-key table (`{ run_for = 2.0 }`).
#[derive(Debug)]
pub enum RawStep {
    /// `"arm"`, `"start"`, …
    Name(String),
    /// `{ key = value }`.
    Table(Box<RawStepTable>),
}

impl<'de> Deserialize<'de> for RawStep {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawStep;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(
                    "a step: \"arm\", \"start\", \"stop\", \"disarm\", \"estop\", \"reset\" or a table with one of \
                     run_for, until, perturb, switch",
                )
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<RawStep, E> {
                Ok(RawStep::Name(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<RawStep, A::Error> {
                RawStepTable::deserialize(MapAccessDeserializer::new(m)).map(|t| RawStep::Table(Box::new(t)))
            }
        }
        d.deserialize_any(V)
    }
}

/// `[assert]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAsserts {
    /// max(|τ measured|, |τ commanded|) ≤ this, N·m.
    pub max_abs_torque_nm: Option<Field<f64>>,
    /// The shadow model's RMS residual stays ≤ this, rad.
    pub max_shadow_rms_rad: Option<Field<f64>>,
    /// The shadow model warns (true) or never does (false).
    pub shadow_warning: Option<Field<bool>>,
    /// Upright (within tolerances) at some time ≤ `time_s`.
    pub upright_by: Option<Field<RawCondition>>,
    /// No trip at all.
    pub no_trips: Option<Field<bool>>,
    /// This trip occurs (a fault cause, e.g. `velocity_limit`).
    pub trip: Option<Field<String>>,
    /// The last sample satisfies this condition.
    pub final_state: Option<Field<RawCondition>>,
}
