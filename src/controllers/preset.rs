//! Controller presets (`controllers/*.toml`): a `kind`, its gains and, for trajectory
//! followers, a trajectory file (relative to the preset file, or absolute). Keys that the kind
//! does not use are rejected, so a typo never silently changes behaviour.

use super::combined::Condition;
use super::lqr::LqrWeights;
use super::pid::PidGains;
use super::playback::Playback;
use super::tvlqr::TvlqrWeights;
use crate::config::check::Bound;
use crate::config::check::{Locator, invalid, number, required};
use crate::config::raw::Field;
use crate::config::{ConfigError, SourceText};
use crate::plant::State;
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCondition {
    when: Option<Field<String>>,
    state: Option<Field<[f64; 2]>>,
    pos_tol_rad: Option<Field<f64>>,
    vel_tol_rad_s: Option<Field<f64>>,
    time_s: Option<Field<f64>>,
    rho: Option<Field<f64>>,
    rho_factor: Option<Field<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPreset {
    kind: Option<Field<String>>,
    description: Option<Field<String>>,
    torque_limit_nm: Option<Field<f64>>,
    k: Option<Field<f64>>,
    q_diag: Option<Field<[f64; 2]>>,
    r: Option<Field<f64>>,
    qf_diag: Option<Field<[f64; 2]>>,
    funnel: Option<Field<String>>,
    model: Option<Field<String>>,
    symmetry: Option<Field<bool>>,
    deterministic: Option<Field<bool>>,
    state_representation: Option<Field<i64>>,
    seed: Option<Field<i64>>,
    device: Option<Field<String>>,
    axis: Option<Field<String>>,
    take_over: Option<Field<[String; 2]>>,
    estop_button: Option<Field<String>>,
    enable_button: Option<Field<String>>,
    dead_zone: Option<Field<f64>>,
    scale: Option<Field<f64>>,
    invert: Option<Field<bool>>,
    max_vel_rad_s: Option<Field<f64>>,
    rho: Option<Field<f64>>,
    clip: Option<Field<bool>>,
    kp: Option<Field<f64>>,
    ki: Option<Field<f64>>,
    kd: Option<Field<f64>>,
    feed_forward: Option<Field<bool>>,
    trajectory: Option<Field<String>>,
    playback: Option<Field<String>>,
    first: Option<Field<String>>,
    second: Option<Field<String>>,
    switch: Option<RawCondition>,
    switch_back: Option<RawCondition>,
    compute_both: Option<Field<bool>>,
    ilqr: Option<super::preset_mpc::RawMpc>,
}

/// The controller kinds (the names scripts rely on).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `open_loop`
    OpenLoop,
    /// `pid`
    Pid,
    /// `tvlqr`
    Tvlqr,
    /// `gravity_compensation`
    GravityCompensation,
    /// `energy_shaping`
    EnergyShaping,
    /// `lqr`
    Lqr,
    /// `energy_shaping_lqr`
    EnergyShapingLqr,
    /// `open_loop_lqr`
    OpenLoopLqr,
    /// `combined`
    Combined,
    /// `ilqr_mpc`
    IlqrMpc,
    /// `sac`
    Sac,
    /// `ddpg`
    Ddpg,
    /// `gamepad`
    Gamepad,
}

const KINDS: [(&str, Kind, &[&str]); 13] = [
    ("open_loop", Kind::OpenLoop, &["trajectory", "playback"]),
    ("pid", Kind::Pid, &["trajectory", "playback", "kp", "ki", "kd", "feed_forward"]),
    ("tvlqr", Kind::Tvlqr, &["trajectory", "q_diag", "r", "qf_diag", "funnel"]),
    ("gravity_compensation", Kind::GravityCompensation, &[]),
    ("energy_shaping", Kind::EnergyShaping, &["k"]),
    ("lqr", Kind::Lqr, &["q_diag", "r", "rho", "clip"]),
    ("energy_shaping_lqr", Kind::EnergyShapingLqr, &["k", "q_diag", "r", "rho"]),
    ("open_loop_lqr", Kind::OpenLoopLqr, &["trajectory", "playback", "q_diag", "r", "rho"]),
    ("combined", Kind::Combined, &["first", "second", "switch", "switch_back", "compute_both"]),
    ("ilqr_mpc", Kind::IlqrMpc, &["ilqr"]),
    ("sac", Kind::Sac, &["model", "symmetry", "deterministic", "seed", "state_representation"]),
    ("ddpg", Kind::Ddpg, &["model", "symmetry", "deterministic", "state_representation"]),
    (
        "gamepad",
        Kind::Gamepad,
        &[
            "device",
            "axis",
            "take_over",
            "estop_button",
            "enable_button",
            "dead_zone",
            "scale",
            "invert",
            "max_vel_rad_s",
            "q_diag",
            "r",
        ],
    ),
];

impl Kind {
    /// The name used in files.
    pub fn as_str(self) -> &'static str {
        KINDS.iter().find(|k| k.1 == self).map_or("?", |k| k.0)
    }
}

/// What a validated preset asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum PresetSpec {
    /// Open loop.
    OpenLoop {
        /// Trajectory file.
        trajectory: PathBuf,
        /// Indexing.
        playback: Playback,
    },
    /// PID.
    Pid {
        /// Trajectory file.
        trajectory: PathBuf,
        /// Indexing.
        playback: Playback,
        /// Gains.
        gains: PidGains,
    },
    /// TVLQR.
    Tvlqr {
        /// Trajectory file.
        trajectory: PathBuf,
        /// Weights.
        weights: TvlqrWeights,
        /// Its funnel (`pendulum funnel --out`), shown in the console; relative to the preset.
        funnel: Option<PathBuf>,
    },
    /// Gravity compensation.
    GravityCompensation,
    /// Energy shaping.
    EnergyShaping {
        /// Energy gain.
        k: f64,
    },
    /// LQR.
    Lqr {
        /// Weights.
        weights: LqrWeights,
    },
    /// Energy shaping + LQR.
    EnergyShapingLqr {
        /// Energy gain.
        k: f64,
        /// LQR weights.
        lqr: LqrWeights,
    },
    /// Open loop + LQR.
    OpenLoopLqr {
        /// Trajectory file.
        trajectory: PathBuf,
        /// Indexing.
        playback: Playback,
        /// LQR weights.
        lqr: LqrWeights,
    },
    /// Combined.
    Combined {
        /// Preset name/path of A.
        first: String,
        /// Preset name/path of B.
        second: String,
        /// Condition A → B.
        to_b: Condition,
        /// Condition B → A (None: never back).
        to_a: Option<Condition>,
        /// Run the inactive one too.
        compute_both: bool,
    },
    /// iLQR model-predictive control.
    IlqrMpc {
        /// Settings.
        settings: super::ilqr_mpc::IlqrMpcSettings,
    },
    /// A learned SAC policy.
    Sac(super::preset_policy::PolicySpec),
    /// A learned DDPG policy.
    Ddpg(super::preset_policy::PolicySpec),
    /// Gamepad teleoperation.
    Gamepad {
        /// The device: a path, a name, or `None` (the first with the axis).
        device: Option<String>,
        /// Axis and buttons.
        mapping: crate::input::GamepadMapping,
        /// The velocity cut-off, rad/s.
        max_vel_rad_s: f64,
        /// The take-over LQR.
        lqr: LqrWeights,
    },
}

/// A validated controller preset.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    /// File stem.
    pub name: String,
    /// Where it came from.
    pub path: PathBuf,
    /// Kind.
    pub kind: Kind,
    /// One-line description.
    pub description: String,
    /// Torque limit of the controller (≤ the profile's), N·m.
    pub torque_limit_nm: Option<f64>,
    /// Parameters.
    pub spec: PresetSpec,
}

struct Loc<'a>(&'a SourceText);
impl Locator for Loc<'_> {
    fn locate(&self, _field: &str, span: &std::ops::Range<usize>) -> String {
        self.0.locate(span)
    }
    fn file(&self) -> &str {
        &self.0.name
    }
}

impl Preset {
    /// Load and validate a preset file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::from_source(&SourceText::read(path)?, path)
    }

    /// Validate preset text; `path` anchors relative trajectory paths.
    pub fn from_source(src: &SourceText, path: &Path) -> Result<Self, ConfigError> {
        let raw: RawPreset = src.parse()?;
        let loc = Loc(src);
        let kind_f = required(
            &loc,
            "kind",
            &raw.kind,
            "one of open_loop, pid, tvlqr, gravity_compensation, energy_shaping, lqr, energy_shaping_lqr, open_loop_lqr, combined, ilqr_mpc, sac, ddpg, gamepad",
        )?;
        let Some(&(_, kind, allowed)) = KINDS.iter().find(|k| k.0 == kind_f.get_ref()) else {
            let names = KINDS.iter().map(|k| k.0).collect::<Vec<_>>().join(", ");
            return Err(invalid(&loc, "kind", kind_f, format!("is not a controller kind (accepted: {names})")));
        };
        check_keys(&loc, &raw, kind, allowed)?;
        let base = path.parent().unwrap_or(Path::new("."));
        let spec = build_spec(&loc, &raw, kind, base)?;
        let torque_limit_nm = match &raw.torque_limit_nm {
            Some(f) => Some(number(&loc, "torque_limit_nm", f, Bound::Open(0.0), Bound::Unbounded, "N·m")?),
            None => None,
        };
        Ok(Preset {
            name: path.file_stem().map_or_else(|| "preset".into(), |s| s.to_string_lossy().into_owned()),
            path: path.to_path_buf(),
            kind,
            description: crate::config::check::text(&loc, "description", &raw.description)?.unwrap_or_default(),
            torque_limit_nm,
            spec,
        })
    }
}

fn set_keys(raw: &RawPreset) -> Vec<(&'static str, std::ops::Range<usize>)> {
    let mut v = Vec::new();
    macro_rules! key {
        ($($f:ident),*) => { $(if let Some(x) = &raw.$f { v.push((stringify!($f), x.span())); })* };
    }
    key!(
        k,
        q_diag,
        r,
        qf_diag,
        funnel,
        rho,
        clip,
        kp,
        ki,
        kd,
        feed_forward,
        trajectory,
        playback,
        first,
        second,
        compute_both,
        model,
        symmetry,
        deterministic,
        seed,
        state_representation,
        device,
        axis,
        take_over,
        estop_button,
        enable_button,
        dead_zone,
        scale,
        invert,
        max_vel_rad_s
    );
    for (name, c) in [("switch", &raw.switch), ("switch_back", &raw.switch_back)] {
        if let Some(c) = c {
            v.push((name, c.when.as_ref().map_or(0..0, |w| w.span())));
        }
    }
    if raw.ilqr.is_some() {
        v.push(("ilqr", 0..0));
    }
    v
}

fn check_keys(loc: &Loc<'_>, raw: &RawPreset, kind: Kind, allowed: &[&str]) -> Result<(), ConfigError> {
    for (key, span) in set_keys(raw) {
        if !allowed.contains(&key) {
            let keys = if allowed.is_empty() { "none".to_string() } else { allowed.join(", ") };
            return Err(ConfigError::Invalid {
                location: loc.0.locate(&span),
                field: key.into(),
                value: "…".into(),
                reason: format!("is not used by kind '{}' (its keys: {keys})", kind.as_str()),
            });
        }
    }
    Ok(())
}

fn build_spec(loc: &Loc<'_>, raw: &RawPreset, kind: Kind, base: &Path) -> Result<PresetSpec, ConfigError> {
    let traj = || -> Result<PathBuf, ConfigError> {
        let f = required(loc, "trajectory", &raw.trajectory, "a trajectory CSV, relative to the preset file")?;
        let p = Path::new(f.get_ref());
        Ok(if p.is_absolute() { p.to_path_buf() } else { base.join(p) })
    };
    let playback = || -> Result<Playback, ConfigError> {
        raw.playback
            .as_ref()
            .map_or(Ok(Playback::Time), |f| f.get_ref().parse().map_err(|e: String| invalid(loc, "playback", f, e)))
    };
    Ok(match kind {
        Kind::OpenLoop => PresetSpec::OpenLoop { trajectory: traj()?, playback: playback()? },
        Kind::Pid => PresetSpec::Pid { trajectory: traj()?, playback: playback()?, gains: pid_gains(loc, raw)? },
        Kind::Tvlqr => {
            let lqr = lqr_weights(loc, raw, [10.0, 1.0], 2.0)?;
            let qf_diag = raw.qf_diag.as_ref().map(|f| diag(loc, "qf_diag", f)).transpose()?;
            let funnel = raw.funnel.as_ref().map(|f| {
                let p = Path::new(f.get_ref());
                if p.is_absolute() { p.to_path_buf() } else { base.join(p) }
            });
            PresetSpec::Tvlqr {
                trajectory: traj()?,
                weights: TvlqrWeights { q_diag: lqr.q_diag, r: lqr.r, qf_diag },
                funnel,
            }
        }
        Kind::GravityCompensation => PresetSpec::GravityCompensation,
        Kind::EnergyShaping => PresetSpec::EnergyShaping { k: gain(loc, "k", &raw.k, 1.0)? },
        Kind::Lqr => PresetSpec::Lqr { weights: lqr_weights(loc, raw, [10.0, 1.0], 1.0)? },
        Kind::EnergyShapingLqr => PresetSpec::EnergyShapingLqr {
            k: gain(loc, "k", &raw.k, 1.0)?,
            lqr: lqr_weights(loc, raw, [10.0, 1.0], 1.0)?,
        },
        Kind::OpenLoopLqr => PresetSpec::OpenLoopLqr {
            trajectory: traj()?,
            playback: playback()?,
            lqr: lqr_weights(loc, raw, [10.0, 1.0], 1.0)?,
        },
        Kind::Combined => combined_spec(loc, raw)?,
        Kind::IlqrMpc => PresetSpec::IlqrMpc {
            settings: super::preset_mpc::mpc_settings(
                loc,
                raw.ilqr.as_ref().unwrap_or(&super::preset_mpc::RawMpc::default()),
            )?,
        },
        Kind::Sac | Kind::Ddpg => {
            let policy = super::preset_policy::RawPolicy {
                model: &raw.model,
                symmetry: &raw.symmetry,
                deterministic: &raw.deterministic,
                seed: &raw.seed,
                state_representation: &raw.state_representation,
            };
            let spec = super::preset_policy::policy_spec(loc, &policy, kind == Kind::Ddpg, base)?;
            if kind == Kind::Ddpg { PresetSpec::Ddpg(spec) } else { PresetSpec::Sac(spec) }
        }
        Kind::Gamepad => gamepad_spec(loc, raw)?,
    })
}

fn gamepad_spec(loc: &Loc<'_>, raw: &RawPreset) -> Result<PresetSpec, ConfigError> {
    use crate::input::mapping::{parse_axis, parse_button};
    let d = crate::input::GamepadMapping::default();
    let button = |field: &str, f: &Field<String>| {
        parse_button(f.get_ref()).ok_or_else(|| {
            invalid(loc, field, f, "is not an input button (accepted: kernel names such as BTN_TL, BTN_TR, BTN_SOUTH, BTN_PINKIE; `evtest` lists a pad's)".into())
        })
    };
    let axis = match &raw.axis {
        None => d.axis,
        Some(f) => parse_axis(f.get_ref()).ok_or_else(|| {
            invalid(
                loc,
                "axis",
                f,
                "is not an absolute axis (accepted: kernel names such as ABS_X, ABS_Y, ABS_RX, ABS_RZ)".into(),
            )
        })?,
    };
    let take_over = match &raw.take_over {
        None => d.take_over,
        Some(f) => {
            let [a, b] = f.get_ref();
            let parse = |n: &String| {
                parse_button(n).ok_or_else(|| {
                    invalid(
                        loc,
                        "take_over",
                        f,
                        format!("names '{n}', not an input button (accepted: kernel names such as BTN_TL, BTN_TR)"),
                    )
                })
            };
            [parse(a)?, parse(b)?]
        }
    };
    let estop = raw.estop_button.as_ref().map(|f| button("estop_button", f)).transpose()?;
    if take_over[0] == take_over[1]
        && let Some(f) = &raw.take_over
    {
        return Err(invalid(loc, "take_over", f, "names one button twice (accepted: two different buttons)".into()));
    }
    if let (Some(e), Some(f)) = (estop, &raw.estop_button)
        && take_over.contains(&e)
    {
        return Err(invalid(
            loc,
            "estop_button",
            f,
            "is also a take-over button (accepted: a button of its own)".into(),
        ));
    }
    let enable = raw.enable_button.as_ref().map(|f| button("enable_button", f)).transpose()?;
    if let (Some(e), Some(f)) = (enable, &raw.enable_button)
        && (take_over.contains(&e) || estop == Some(e))
    {
        return Err(invalid(
            loc,
            "enable_button",
            f,
            "is also a take-over or the e-stop button (accepted: a button of its own)".into(),
        ));
    }
    let mapping = crate::input::GamepadMapping {
        axis,
        take_over,
        enable,
        estop,
        dead_zone: raw
            .dead_zone
            .as_ref()
            .map_or(Ok(d.dead_zone), |f| number(loc, "dead_zone", f, Bound::Closed(0.0), Bound::Open(1.0), ""))?,
        scale: raw
            .scale
            .as_ref()
            .map_or(Ok(d.scale), |f| number(loc, "scale", f, Bound::Open(0.0), Bound::Closed(10.0), ""))?,
        invert: raw.invert.as_ref().is_some_and(|f| *f.get_ref()),
    };
    let device = match &raw.device {
        Some(f) if f.get_ref().trim().is_empty() => {
            return Err(invalid(
                loc,
                "device",
                f,
                "is empty (accepted: a path such as /dev/input/event5, a device name, or no key for the first gamepad)"
                    .into(),
            ));
        }
        f => f.as_ref().map(|f| f.get_ref().clone()),
    };
    Ok(PresetSpec::Gamepad {
        device,
        mapping,
        max_vel_rad_s: raw.max_vel_rad_s.as_ref().map_or(Ok(super::gamepad::MAX_VEL_RAD_S), |f| {
            number(loc, "max_vel_rad_s", f, Bound::Open(0.0), Bound::Closed(100.0), "rad/s")
        })?,
        lqr: lqr_weights(loc, raw, [10.0, 1.0], 1.0)?,
    })
}

fn gain(loc: &Loc<'_>, field: &str, f: &Option<Field<f64>>, default: f64) -> Result<f64, ConfigError> {
    f.as_ref().map_or(Ok(default), |f| number(loc, field, f, Bound::Closed(0.0), Bound::Closed(1e6), ""))
}

fn diag(loc: &Loc<'_>, field: &str, f: &Field<[f64; 2]>) -> Result<[f64; 2], ConfigError> {
    let d = *f.get_ref();
    if d.iter().all(|v| v.is_finite() && *v >= 0.0) && d.iter().any(|v| *v > 0.0) {
        Ok(d)
    } else {
        Err(invalid(
            loc,
            field,
            f,
            "must be two finite weights ≥ 0, not both 0 (accepted: [q1, q2], 0 ≤ qi < ∞)".into(),
        ))
    }
}

fn lqr_weights(loc: &Loc<'_>, raw: &RawPreset, q_default: [f64; 2], r_default: f64) -> Result<LqrWeights, ConfigError> {
    let q_diag = raw.q_diag.as_ref().map_or(Ok(q_default), |f| diag(loc, "q_diag", f))?;
    let r = raw.r.as_ref().map_or(Ok(r_default), |f| number(loc, "r", f, Bound::Open(0.0), Bound::Closed(1e9), ""))?;
    let rho = raw.rho.as_ref().map(|f| number(loc, "rho", f, Bound::Open(0.0), Bound::Unbounded, "")).transpose()?;
    Ok(LqrWeights { q_diag, r, rho, clip: raw.clip.as_ref().is_some_and(|c| *c.get_ref()) })
}

fn pid_gains(loc: &Loc<'_>, raw: &RawPreset) -> Result<PidGains, ConfigError> {
    Ok(PidGains {
        kp: gain(loc, "kp", &raw.kp, 0.0)?,
        ki: gain(loc, "ki", &raw.ki, 0.0)?,
        kd: gain(loc, "kd", &raw.kd, 0.0)?,
        feed_forward: raw.feed_forward.as_ref().is_none_or(|f| *f.get_ref()),
    })
}

fn condition(loc: &Loc<'_>, section: &str, c: &RawCondition) -> Result<Condition, ConfigError> {
    let field = format!("{section}.when");
    let when = required(loc, &field, &c.when, "\"near\", \"far\", \"after\" or \"inside_roa\"")?;
    let tol = |name: &str, f: &Option<Field<f64>>, default: f64| {
        f.as_ref().map_or(Ok(default), |f| {
            number(loc, &format!("{section}.{name}"), f, Bound::Open(0.0), Bound::Closed(100.0), "")
        })
    };
    let state =
        c.state.as_ref().map_or(Ok(State::UPRIGHT), |s| crate::config::check::state(loc, "condition.state", s))?;
    let (pos_tol_rad, vel_tol_rad_s) =
        (tol("pos_tol_rad", &c.pos_tol_rad, 0.1)?, tol("vel_tol_rad_s", &c.vel_tol_rad_s, 0.1)?);
    match when.get_ref().as_str() {
        "near" => Ok(Condition::Near { state, pos_tol_rad, vel_tol_rad_s }),
        "far" => Ok(Condition::Far { state, pos_tol_rad, vel_tol_rad_s }),
        "after" => {
            let t = required(loc, &format!("{section}.time_s"), &c.time_s, "s")?;
            Ok(Condition::After {
                time_s: number(loc, &format!("{section}.time_s"), t, Bound::Closed(0.0), Bound::Closed(1e9), "s")?,
            })
        }
        "inside_roa" => {
            let r = required(loc, &format!("{section}.rho"), &c.rho, "the level ρ from `pendulum roa`")?;
            let rho = number(loc, &format!("{section}.rho"), r, Bound::Open(0.0), Bound::Closed(1e6), "")?;
            let factor = c.rho_factor.as_ref().map_or(Ok(0.8), |f| {
                number(loc, &format!("{section}.rho_factor"), f, Bound::Open(0.0), Bound::Closed(1.0), "")
            })?;
            Ok(Condition::InsideRoa { rho: rho * factor, s: None })
        }
        _ => Err(invalid(
            loc,
            &field,
            when,
            "is not a condition (accepted: \"near\", \"far\", \"after\", \"inside_roa\")".into(),
        )),
    }
}

fn combined_spec(loc: &Loc<'_>, raw: &RawPreset) -> Result<PresetSpec, ConfigError> {
    let first = required(loc, "first", &raw.first, "a preset name or path")?.get_ref().clone();
    let second = required(loc, "second", &raw.second, "a preset name or path")?.get_ref().clone();
    let to_b = match &raw.switch {
        Some(c) => condition(loc, "switch", c)?,
        None => {
            return Err(ConfigError::Missing {
                path: loc.0.name.clone(),
                field: "switch".into(),
                hint: "a [switch] table".into(),
            });
        }
    };
    let to_a = raw.switch_back.as_ref().map(|c| condition(loc, "switch_back", c)).transpose()?;
    Ok(PresetSpec::Combined {
        first,
        second,
        to_b,
        to_a,
        compute_both: raw.compute_both.as_ref().is_some_and(|c| *c.get_ref()),
    })
}
