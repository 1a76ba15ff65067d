//! From a preset (file or name) and a profile to a ready controller.
//!
//! Name lookup: a value containing `/` or ending in `.toml` is a path; otherwise it is a
//! preset name searched as `<dir>/<name>.toml` in `./controllers`, `$PENDULUM_HOME/controllers`
//! and the source tree's `controllers/`. The built-in `none` is the zero-torque controller.
//! The controller's model is the profile's `[pendulum]`, with the preset's torque limit if
//! it is lower. The goal is set to the upright [π, 0].

use super::combined::{Combined, Condition};
use super::energy_shaping::EnergyShaping;
use super::energy_shaping_lqr::EnergyShapingLqr;
use super::gravity_compensation::GravityCompensation;
use super::lqr::Lqr;
use super::open_loop::OpenLoop;
use super::open_loop_lqr::OpenLoopLqr;
use super::pid::Pid;
use super::riccati::RiccatiError;
use super::traits::{Controller, ZeroTorque};
use super::tvlqr::Tvlqr;
use crate::actuator::TorqueLimit;
use crate::config::{ConfigError, Profile};
use crate::controllers::preset::{Preset, PresetSpec};
use crate::plant::{PendulumParams, State};
use crate::traj::{TrajError, Trajectory, read_csv};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use thiserror::Error;

/// Why a controller could not be built.
#[derive(Debug, Error)]
pub enum BuildError {
    /// No preset with that name.
    #[error("no controller preset '{name}' (searched {searched}; available: {available})")]
    NotFound {
        /// Requested name.
        name: String,
        /// Directories searched.
        searched: String,
        /// Names found.
        available: String,
    },
    /// The preset file is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Its trajectory file is invalid.
    #[error("preset '{preset}': {source}")]
    Trajectory {
        /// Preset name.
        preset: String,
        /// The trajectory error (with file and line).
        source: TrajError,
    },
    /// The LQR problem has no solution.
    #[error("preset '{preset}': {source}")]
    Riccati {
        /// Preset name.
        preset: String,
        /// Why.
        source: RiccatiError,
    },
    /// The preset's torque limit exceeds the profile's.
    #[error("{path}: 'torque_limit_nm' = {} {source}", source.asked_nm)]
    TorqueLimit {
        /// Preset file.
        path: String,
        /// The values.
        source: crate::actuator::LimitAbove,
    },
    /// The MPC's solver could not be set up, or the preset is not of the kind a tool needs.
    #[error("preset '{preset}': {reason}")]
    Planner {
        /// Preset name.
        preset: String,
        /// Why.
        reason: String,
    },
    /// Its learned model is unreadable or does not fit the preset.
    #[error("preset '{preset}': {source}")]
    Policy {
        /// Preset name.
        preset: String,
        /// The model error (with file and tensor).
        source: super::policy_file::PolicyError,
    },
    /// The gamepad could not be opened.
    #[error("preset '{preset}': {source}")]
    Gamepad {
        /// Preset name.
        preset: String,
        /// Why (naming the device and the fix).
        source: crate::input::GamepadError,
    },
    /// Combined presets nested too deeply (or a cycle).
    #[error("preset '{0}': combined presets nest deeper than 4 levels (a cycle?)")]
    TooDeep(String),
}

/// The directories searched for preset names, in order (the bundled presets come last).
pub fn preset_dirs() -> Vec<PathBuf> {
    crate::bundle::search_dirs("controllers")
}

/// Every preset, by name: the working directory's `controllers/`, then the user's, then the
/// bundled ones (a name found twice: the first wins, see [`crate::bundle::catalogue`]).
pub fn list_presets() -> Vec<PathBuf> {
    crate::bundle::catalogue("controllers", "toml").into_iter().map(|f| f.path).collect()
}

/// Find a preset by name or path (`relative_to`: directory of a referring preset).
pub fn resolve_preset(name_or_path: &str, relative_to: Option<&Path>) -> Result<PathBuf, BuildError> {
    if name_or_path.contains('/') || name_or_path.ends_with(".toml") {
        let p = Path::new(name_or_path);
        return Ok(match relative_to {
            Some(dir) if p.is_relative() => dir.join(p),
            _ => p.to_path_buf(),
        });
    }
    let beside = relative_to.map(|d| d.join(format!("{name_or_path}.toml"))).filter(|p| crate::bundle::exists(p));
    if let Some(p) = beside.or_else(|| crate::bundle::find("controllers", name_or_path, "toml")) {
        return Ok(p);
    }
    let mut dirs: Vec<PathBuf> = relative_to.map(Path::to_path_buf).into_iter().collect();
    dirs.extend(preset_dirs());
    let available = crate::bundle::catalogue("controllers", "toml").into_iter().map(|f| f.name).collect::<Vec<_>>();
    Err(BuildError::NotFound {
        name: name_or_path.into(),
        searched: format!(
            "{}, the bundled presets",
            dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(", ")
        ),
        available: format!("none, {}", available.join(", ")),
    })
}

/// Build the controller named `name_or_path` (`none` = zero torque) for `profile`.
pub fn build_controller(
    name_or_path: &str,
    profile: &Profile,
) -> Result<(Box<dyn Controller>, Option<Preset>), BuildError> {
    if name_or_path == "none" {
        return Ok((Box::new(ZeroTorque), None));
    }
    let path = resolve_preset(name_or_path, None)?;
    let preset = Preset::load(&path)?;
    let c = build_from_preset(&preset, &profile.pendulum, profile.torque_limit, 0)?;
    Ok((c, Some(preset)))
}

/// The TVLQR of a `tvlqr` preset (its concrete type, for the funnel tools), on `model` with the
/// profile's `limit` (lowered by the preset's own).
pub fn build_tvlqr(preset: &Preset, model: &PendulumParams, limit: TorqueLimit) -> Result<Tvlqr, BuildError> {
    let PresetSpec::Tvlqr { trajectory, weights, .. } = &preset.spec else {
        return Err(BuildError::Planner {
            preset: preset.name.clone(),
            reason: format!("is of kind '{}' (accepted: a 'tvlqr' preset)", preset.kind.as_str()),
        });
    };
    let limit = limit
        .lowered(preset.torque_limit_nm)
        .map_err(|source| BuildError::TorqueLimit { path: preset.path.display().to_string(), source })?;
    Tvlqr::new(*model, limit, load_traj(preset, trajectory)?, *weights)
        .map_err(|source| BuildError::Riccati { preset: preset.name.clone(), source })
}

/// Read a learned preset's model and check that it fits the kind and the representation.
fn load_policy(
    preset: &Preset,
    spec: &super::preset_policy::PolicySpec,
    algorithm: super::policy_file::Algorithm,
) -> Result<Arc<super::mlp::Mlp>, BuildError> {
    use super::policy_file::{Algorithm, PolicyError};
    let err = |msg: String| BuildError::Policy {
        preset: preset.name.clone(),
        source: PolicyError::File { path: spec.model.display().to_string(), msg },
    };
    let loaded = super::policy_file::load(&spec.model)
        .map_err(|source| BuildError::Policy { preset: preset.name.clone(), source })?;
    if loaded.algorithm != algorithm {
        return Err(err(match algorithm {
            Algorithm::Ddpg => {
                "is a SAC model; kind \"ddpg\" needs a DDPG checkpoint (from `pendulum train ddpg`)".into()
            }
            Algorithm::Sac => "is a DDPG model; use kind = \"ddpg\"".into(),
        }));
    }
    let s = spec.settings;
    if loaded.mlp.n_in() != s.representation.width() {
        return Err(err(format!(
            "has {} inputs, but the preset's state_representation is {} (accepted: {} for this model)",
            loaded.mlp.n_in(),
            s.representation.width(),
            loaded.mlp.n_in()
        )));
    }
    Ok(Arc::new(loaded.mlp))
}

fn load_traj(preset: &Preset, path: &Path) -> Result<Arc<Trajectory>, BuildError> {
    read_csv(path).map(Arc::new).map_err(|source| BuildError::Trajectory { preset: preset.name.clone(), source })
}

/// Build a controller from a validated preset with the model `model` and the profile's torque
/// limit `limit` (the preset's `torque_limit_nm` may lower it).
pub fn build_from_preset(
    preset: &Preset,
    model: &PendulumParams,
    limit: TorqueLimit,
    depth: u32,
) -> Result<Box<dyn Controller>, BuildError> {
    if depth > 4 {
        return Err(BuildError::TooDeep(preset.name.clone()));
    }
    let p = *model;
    let limit = limit
        .lowered(preset.torque_limit_nm)
        .map_err(|source| BuildError::TorqueLimit { path: preset.path.display().to_string(), source })?;
    let riccati = |source| BuildError::Riccati { preset: preset.name.clone(), source };
    let mut c: Box<dyn Controller> = match &preset.spec {
        PresetSpec::OpenLoop { trajectory, playback } => {
            Box::new(OpenLoop::new(load_traj(preset, trajectory)?, *playback))
        }
        PresetSpec::Pid { trajectory, playback, gains } => {
            Box::new(Pid::new(load_traj(preset, trajectory)?, *playback, *gains))
        }
        PresetSpec::Tvlqr { trajectory, weights, funnel } => {
            let mut c = Tvlqr::new(p, limit, load_traj(preset, trajectory)?, *weights).map_err(riccati)?;
            if let Some(path) = funnel {
                let f = crate::traj::Funnel::read_csv(path)
                    .map_err(|e| BuildError::Planner { preset: preset.name.clone(), reason: format!("funnel: {e}") })?;
                c.attach_funnel(&f);
            }
            Box::new(c)
        }
        PresetSpec::GravityCompensation => Box::new(GravityCompensation::new(&p)),
        PresetSpec::EnergyShaping { k } => Box::new(EnergyShaping::new(p, limit, *k)),
        PresetSpec::Lqr { weights } => Box::new(Lqr::new(p, limit, *weights).map_err(riccati)?),
        PresetSpec::EnergyShapingLqr { k, lqr } => Box::new(EnergyShapingLqr::new(
            EnergyShaping::new(p, limit, *k),
            Lqr::new(p, limit, *lqr).map_err(riccati)?,
        )),
        PresetSpec::OpenLoopLqr { trajectory, playback, lqr } => Box::new(OpenLoopLqr::new(
            OpenLoop::new(load_traj(preset, trajectory)?, *playback),
            Lqr::new(p, limit, *lqr).map_err(riccati)?,
        )),
        PresetSpec::Sac(spec) => {
            let actor = load_policy(preset, spec, super::policy_file::Algorithm::Sac)?;
            Box::new(super::sac::Sac::new(actor, limit, spec.settings))
        }
        PresetSpec::Ddpg(spec) => {
            let actor = load_policy(preset, spec, super::policy_file::Algorithm::Ddpg)?;
            Box::new(super::ddpg::Ddpg::new(actor, limit, spec.settings.representation, spec.settings.symmetry))
        }
        PresetSpec::Gamepad { device, mapping, max_vel_rad_s, lqr } => {
            let pad = crate::input::open_gamepad(device.as_deref(), mapping)
                .map_err(|source| BuildError::Gamepad { preset: preset.name.clone(), source })?;
            Box::new(
                super::gamepad::Gamepad::new(pad, Lqr::new(p, limit, *lqr).map_err(riccati)?, limit, *max_vel_rad_s)
                    .with_enable_button(mapping.enable.is_some()),
            )
        }
        PresetSpec::IlqrMpc { settings } => Box::new(
            super::ilqr_mpc::IlqrMpc::new(&p, limit, *settings)
                .map_err(|e| BuildError::Planner { preset: preset.name.clone(), reason: e.to_string() })?,
        ),
        PresetSpec::Combined { first, second, to_b, to_a, compute_both } => {
            let dir = preset.path.parent();
            let sub = |name: &str| -> Result<Box<dyn Controller>, BuildError> {
                let sp = Preset::load(&resolve_preset(name, dir)?)?;
                build_from_preset(&sp, &p, limit, depth + 1)
            };
            // an `inside_roa` hand-over takes S from the second part's LQR
            let fill = |c: Condition| -> Result<Condition, BuildError> {
                let Condition::InsideRoa { rho, .. } = c else { return Ok(c) };
                let sp = Preset::load(&resolve_preset(second, dir)?)?;
                let weights = match &sp.spec {
                    PresetSpec::Lqr { weights } => *weights,
                    _ => {
                        return Err(BuildError::Planner {
                            preset: preset.name.clone(),
                            reason: format!(
                                "'inside_roa' needs an lqr second part ('{second}' is of kind '{}')",
                                sp.kind.as_str()
                            ),
                        });
                    }
                };
                let s = Lqr::new(p, limit.lowered(sp.torque_limit_nm).unwrap_or(limit), weights).map_err(riccati)?.s();
                Ok(Condition::InsideRoa { rho, s: Some([s[(0, 0)], s[(0, 1)], s[(1, 0)], s[(1, 1)]]) })
            };
            let (to_b, to_a) = (fill(*to_b)?, to_a.map(fill).transpose()?);
            Box::new(Combined::new(sub(first)?, sub(second)?, to_b, to_a, *compute_both))
        }
    };
    c.set_goal(&State::UPRIGHT);
    Ok(c)
}
