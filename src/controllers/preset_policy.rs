//! The keys of the learned controllers' presets (`kind = "sac"` and `kind = "ddpg"`,
//! `docs/controllers.md#learned-policies`): `model` (an SB3 SAC zip or our checkpoint, relative
//! to the preset), `deterministic`, `seed`, `symmetry`, `state_representation`.

use super::observation::StateRepresentation;
use super::sac::SacSettings;
use crate::config::ConfigError;
use crate::config::check::{Locator, integer, invalid, required};
use crate::config::raw::Field;
use std::path::{Path, PathBuf};

/// The raw keys (borrowed from the preset's table).
pub struct RawPolicy<'a> {
    /// `model`.
    pub model: &'a Option<Field<String>>,
    /// `symmetry`.
    pub symmetry: &'a Option<Field<bool>>,
    /// `deterministic`.
    pub deterministic: &'a Option<Field<bool>>,
    /// `seed`.
    pub seed: &'a Option<Field<i64>>,
    /// `state_representation`.
    pub state_representation: &'a Option<Field<i64>>,
}

/// A validated learned-policy preset.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicySpec {
    /// The model file.
    pub model: PathBuf,
    /// How it is evaluated (for DDPG: `deterministic` is always true, `seed` unused).
    pub settings: SacSettings,
}

/// Validate the keys of a `sac` (`ddpg = false`) or `ddpg` preset.
pub fn policy_spec(loc: &dyn Locator, raw: &RawPolicy<'_>, ddpg: bool, base: &Path) -> Result<PolicySpec, ConfigError> {
    let hint = if ddpg {
        "a pendulum DDPG checkpoint (.safetensors, from `pendulum train ddpg`), relative to the preset file"
    } else {
        "a stable-baselines3 SAC zip or a pendulum SAC checkpoint (.safetensors), relative to the preset file"
    };
    let f = required(loc, "model", raw.model, hint)?;
    let m = Path::new(f.get_ref());
    let deterministic = raw.deterministic.as_ref().is_none_or(|d| *d.get_ref());
    if ddpg && let Some(d) = raw.deterministic.as_ref().filter(|d| !*d.get_ref()) {
        return Err(invalid(
            loc,
            "deterministic",
            d,
            "= false: a DDPG policy is deterministic (accepted: true)".into(),
        ));
    }
    if ddpg && let Some(s) = raw.seed {
        return Err(invalid(loc, "seed", s, "is for a sampling SAC policy (a DDPG policy is deterministic)".into()));
    }
    if deterministic && let Some(s) = raw.seed {
        return Err(invalid(loc, "seed", s, "is used only with deterministic = false (sampling)".into()));
    }
    let seed = match raw.seed {
        Some(s) => integer(loc, "seed", s, 0, i64::from(u32::MAX), "")? as u32,
        None => 0,
    };
    let representation = match raw.state_representation {
        Some(s) => StateRepresentation::from_int(*s.get_ref()).ok_or_else(|| {
            invalid(
                loc,
                "state_representation",
                s,
                "is not a representation (accepted: 2 = [θ, θ̇], 3 = [cos θ, sin θ, θ̇])".into(),
            )
        })?,
        // the reference's defaults: SAC 2, DDPG 3
        None if ddpg => StateRepresentation::Three,
        None => StateRepresentation::Two,
    };
    Ok(PolicySpec {
        model: if m.is_absolute() { m.to_path_buf() } else { base.join(m) },
        settings: SacSettings {
            symmetry: raw.symmetry.as_ref().map_or(!ddpg, |s| *s.get_ref()),
            deterministic,
            seed,
            representation,
        },
    })
}
