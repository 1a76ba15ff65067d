//! Planner presets (`planners/*.toml`): a `kind` (`ilqr`, `dircol`, `fddp`; the aliases
//! `direct_collocation` and `box_fddp` are accepted), start and goal, and the kind's settings.
//! Keys another kind uses are rejected, unknown keys too, and every error names
//! `file:line:column` (or the `--set plan.KEY=VALUE` argument), the field and the accepted range.
//! Every key and default is listed in `docs/planners.md`.

use super::cost::CostWeights;
use super::dircol::{DircolPlanner, DircolSettings};
use super::fddp::{FddpPlanner, FddpSettings};
use super::ilqr::{Derivatives, IlqrPlanner, IlqrSettings, ValueUpdate};
use super::ilqr_keys::{IlqrValues, WEIGHT_MAX};
use super::{PlanProblem, Planner};
use crate::actuator::TorqueLimit;
use crate::config::check::Bound;
use crate::config::check::{Locator, integer, invalid, number, required};
use crate::config::raw::Field;
use crate::config::{ConfigError, Override, SourceText};
use crate::plant::{PendulumParams, Scheme, State};
use serde::Deserialize;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

macro_rules! raw_plan {
    ($($field:ident : $ty:ty),* $(,)?) => {
        #[derive(Debug, Default, Deserialize)]
        #[serde(deny_unknown_fields)]
        struct RawPlan { $(#[serde(default)] $field: Option<Field<$ty>>,)* }
        impl RawPlan {
            fn merge(&mut self, o: RawPlan) -> Vec<&'static str> {
                let mut set = Vec::new();
                $(if o.$field.is_some() { self.$field = o.$field; set.push(stringify!($field)); })*
                set
            }
            fn set_keys(&self) -> Vec<(&'static str, Range<usize>)> {
                let mut v = Vec::new();
                $(if let Some(f) = &self.$field { v.push((stringify!($field), f.span())); })*
                v
            }
        }
    };
}

raw_plan!(
    kind: String, description: String, start: [f64; 2], goal: [f64; 2], torque_limit_nm: f64,
    n: i64, dt_s: f64, integrator: String, max_iter: i64,
    n_x: i64, break_cost_redu: f64, regu_init: f64, line_search: bool, derivatives: String, init_torque_nm: f64,
    value_update: String, bounded: bool, init_seed: i64,
    s_cu: f64, s_cp: f64, s_cv: f64, s_cen: f64, f_cp: f64, f_cv: f64, f_cen: f64,
    min_dt_s: f64, max_dt_s: f64, control_cost: f64, pos_cost: f64, vel_cost: f64,
    pos_cost_final: f64, vel_cost_final: f64, tolerance: f64, output_dt_s: f64, warm_start: bool,
    running_cost_pos: f64, running_cost_vel: f64, running_cost_torque: f64,
    final_cost_pos: f64, final_cost_vel: f64, stop_tolerance: f64,
);

/// The planner kinds (the names scripts rely on).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanKind {
    /// `ilqr`
    Ilqr,
    /// `dircol` (alias `direct_collocation`)
    Dircol,
    /// `fddp` (alias `box_fddp`)
    Fddp,
}

const COMMON: [&str; 5] = ["kind", "description", "start", "goal", "torque_limit_nm"];
const ILQR_KEYS: &[&str] = &[
    "n",
    "dt_s",
    "integrator",
    "max_iter",
    "n_x",
    "break_cost_redu",
    "regu_init",
    "line_search",
    "derivatives",
    "init_torque_nm",
    "value_update",
    "bounded",
    "init_seed",
    "s_cu",
    "s_cp",
    "s_cv",
    "s_cen",
    "f_cp",
    "f_cv",
    "f_cen",
];
const DIRCOL_KEYS: &[&str] = &[
    "n",
    "min_dt_s",
    "max_dt_s",
    "control_cost",
    "pos_cost",
    "vel_cost",
    "pos_cost_final",
    "vel_cost_final",
    "max_iter",
    "tolerance",
    "output_dt_s",
    "warm_start",
];
const FDDP_KEYS: &[&str] = &[
    "n",
    "dt_s",
    "integrator",
    "running_cost_pos",
    "running_cost_vel",
    "running_cost_torque",
    "final_cost_pos",
    "final_cost_vel",
    "max_iter",
    "stop_tolerance",
];
const KINDS: [(&str, PlanKind, &[&str]); 5] = [
    ("ilqr", PlanKind::Ilqr, ILQR_KEYS),
    ("dircol", PlanKind::Dircol, DIRCOL_KEYS),
    ("direct_collocation", PlanKind::Dircol, DIRCOL_KEYS),
    ("fddp", PlanKind::Fddp, FDDP_KEYS),
    ("box_fddp", PlanKind::Fddp, FDDP_KEYS),
];

impl PlanKind {
    /// The canonical name.
    pub fn as_str(self) -> &'static str {
        match self {
            PlanKind::Ilqr => "ilqr",
            PlanKind::Dircol => "dircol",
            PlanKind::Fddp => "fddp",
        }
    }
}

/// What a validated preset asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanSpec {
    /// iLQR.
    Ilqr {
        /// 2 or 3 states.
        n_x: usize,
        /// Discretisation.
        scheme: Scheme,
        /// Step, s.
        dt_s: f64,
        /// Cost weights.
        weights: CostWeights,
        /// Solver settings.
        settings: IlqrSettings,
    },
    /// Direct collocation.
    Dircol(DircolSettings),
    /// Box-FDDP.
    Fddp(FddpSettings),
}

/// A validated planner preset.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanPreset {
    /// File stem.
    pub name: String,
    /// Where it came from.
    pub path: PathBuf,
    /// Kind.
    pub kind: PlanKind,
    /// One-line description.
    pub description: String,
    /// Start state.
    pub start: State,
    /// Goal state.
    pub goal: State,
    /// Torque bound of the plan (≤ the profile's), N·m; `None` = the profile's.
    pub torque_limit_nm: Option<f64>,
    /// The settings.
    pub spec: PlanSpec,
}

struct Loc<'a> {
    src: &'a SourceText,
    from_override: HashMap<&'static str, String>,
}

impl Locator for Loc<'_> {
    fn locate(&self, field: &str, span: &Range<usize>) -> String {
        self.from_override.get(field).map_or_else(|| self.src.locate(span), |o| format!("--set {o}"))
    }
    fn file(&self) -> &str {
        &self.src.name
    }
}

impl PlanPreset {
    /// Load and validate a preset file with `plan.KEY=VALUE` overrides.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<Self, ConfigError> {
        Self::from_source(&SourceText::read(path)?, path, overrides)
    }

    /// Validate preset text (`path` names the preset) with `plan.KEY=VALUE` overrides.
    pub fn from_source(src: &SourceText, path: &Path, overrides: &[Override]) -> Result<Self, ConfigError> {
        let mut raw: RawPlan = src.parse()?;
        let mut from_override = HashMap::new();
        for o in overrides {
            let patch: RawPlan = toml::from_str(&format!("{} = {}", o.key, o.value_text()?))
                .map_err(|e| ConfigError::BadOverride { text: o.text.clone(), reason: e.message().trim().into() })?;
            for key in raw.merge(patch) {
                from_override.insert(key, o.text.clone());
            }
        }
        let loc = Loc { src, from_override };
        let kind_f = required(&loc, "kind", &raw.kind, "one of ilqr, dircol, fddp")?;
        let Some(&(_, kind, allowed)) = KINDS.iter().find(|k| k.0 == kind_f.get_ref()) else {
            let reason = "is not a planner kind (accepted: ilqr, dircol (direct_collocation), fddp (box_fddp))";
            return Err(invalid(&loc, "kind", kind_f, reason.into()));
        };
        for (key, span) in raw.set_keys() {
            if !COMMON.contains(&key) && !allowed.contains(&key) {
                return Err(ConfigError::Invalid {
                    location: loc.locate(key, &span),
                    field: key.into(),
                    value: "…".into(),
                    reason: format!("is not used by kind '{}' (its keys: {})", kind.as_str(), allowed.join(", ")),
                });
            }
        }
        let state = |field: &'static str, f: &Option<Field<[f64; 2]>>, default: State| match f {
            None => Ok(default),
            Some(f) => crate::config::check::state(&loc, field, f),
        };
        let torque_limit_nm =
            raw.torque_limit_nm.as_ref().map(|f| num(&loc, "torque_limit_nm", f, Bound::Open(0.0), 1e3)).transpose()?;
        let spec = match kind {
            PlanKind::Ilqr => ilqr_spec(&loc, &raw)?,
            PlanKind::Dircol => PlanSpec::Dircol(dircol_spec(&loc, &raw)?),
            PlanKind::Fddp => PlanSpec::Fddp(fddp_spec(&loc, &raw)?),
        };
        Ok(PlanPreset {
            name: path.file_stem().map_or_else(|| "plan".into(), |s| s.to_string_lossy().into_owned()),
            path: path.to_path_buf(),
            kind,
            description: raw.description.as_ref().map_or_else(String::new, |d| d.get_ref().clone()),
            start: state("start", &raw.start, State::DOWN)?,
            goal: state("goal", &raw.goal, State::UPRIGHT)?,
            torque_limit_nm,
            spec,
        })
    }

    /// The planning problem on `params` within `limit` (the preset's torque limit if lower; it
    /// must not be higher).
    pub fn problem(&self, params: &PendulumParams, limit: TorqueLimit) -> Result<PlanProblem, ConfigError> {
        let torque_limit = limit.lowered(self.torque_limit_nm).map_err(|e| ConfigError::Invalid {
            location: self.path.display().to_string(),
            field: "torque_limit_nm".into(),
            value: e.asked_nm.to_string(),
            reason: e.to_string(),
        })?;
        Ok(PlanProblem { params: *params, torque_limit, start: self.start, goal: self.goal })
    }

    /// The planner for `params` within `limit`.
    pub fn planner(&self, params: &PendulumParams, limit: TorqueLimit) -> Result<Box<dyn Planner>, ConfigError> {
        let problem = self.problem(params, limit)?;
        Ok(match self.spec {
            PlanSpec::Ilqr { n_x, scheme, dt_s, weights, settings } => {
                Box::new(IlqrPlanner { problem, n_x, scheme, dt_s, weights, settings })
            }
            PlanSpec::Dircol(settings) => Box::new(DircolPlanner { problem, settings }),
            PlanSpec::Fddp(settings) => Box::new(FddpPlanner { problem, settings }),
        })
    }
}

fn num(loc: &Loc<'_>, field: &str, f: &Field<f64>, lo: Bound, hi: f64) -> Result<f64, ConfigError> {
    number(loc, field, f, lo, Bound::Closed(hi), "")
}

fn opt(loc: &Loc<'_>, field: &str, f: &Option<Field<f64>>, default: f64, lo: f64, hi: f64) -> Result<f64, ConfigError> {
    f.as_ref().map_or(Ok(default), |f| num(loc, field, f, Bound::Closed(lo), hi))
}

fn opt_pos(loc: &Loc<'_>, field: &str, f: &Option<Field<f64>>, default: f64, hi: f64) -> Result<f64, ConfigError> {
    f.as_ref().map_or(Ok(default), |f| num(loc, field, f, Bound::Open(0.0), hi))
}

fn count(
    loc: &Loc<'_>,
    field: &str,
    f: &Option<Field<i64>>,
    default: usize,
    lo: i64,
    hi: i64,
) -> Result<usize, ConfigError> {
    f.as_ref().map_or(Ok(default), |f| integer(loc, field, f, lo, hi, "").map(|v| v as usize))
}

fn scheme(loc: &Loc<'_>, f: &Option<Field<String>>, default: Scheme) -> Result<Scheme, ConfigError> {
    f.as_ref().map_or(Ok(default), |f| f.get_ref().parse().map_err(|e: String| invalid(loc, "integrator", f, e)))
}

fn ilqr_spec(loc: &Loc<'_>, raw: &RawPlan) -> Result<PlanSpec, ConfigError> {
    let d = IlqrSettings::default();
    let v = IlqrValues::planner_default().parse(loc, "", &crate::planners::ilqr_keys::ilqr_keys!(raw))?;
    let settings = IlqrSettings {
        n: v.n,
        max_iter: v.max_iter,
        break_cost_redu: v.break_cost_redu,
        regu_init: v.regu_init,
        line_search: v.line_search,
        derivatives: v.derivatives,
        init_torque_nm: opt(loc, "init_torque_nm", &raw.init_torque_nm, d.init_torque_nm, -1e3, 1e3)?,
        // `derivatives = "reference"` is the reference's sympy solver unless a key says otherwise
        value_update: match (&raw.value_update, v.derivatives) {
            (None, Derivatives::Reference) => ValueUpdate::Sympy,
            _ => v.value_update,
        },
        bounded: if raw.bounded.is_none() { v.derivatives != Derivatives::Reference } else { v.bounded },
        init_seed: if raw.init_seed.is_none() && v.derivatives == Derivatives::Reference {
            Some(0)
        } else {
            v.init_seed
        },
    };
    let dt_s = num(loc, "dt_s", required(loc, "dt_s", &raw.dt_s, "the step in s, e.g. 0.01")?, Bound::Open(0.0), 1.0)?;
    Ok(PlanSpec::Ilqr { n_x: v.n_x, scheme: v.scheme, dt_s, weights: v.weights, settings })
}

fn dircol_spec(loc: &Loc<'_>, raw: &RawPlan) -> Result<DircolSettings, ConfigError> {
    let d = DircolSettings::default();
    let w = |field: &str, f: &Option<Field<f64>>, default: f64| opt(loc, field, f, default, 0.0, WEIGHT_MAX);
    let s = DircolSettings {
        n: count(loc, "n", &raw.n, d.n, 3, 2000)?,
        min_dt_s: opt_pos(loc, "min_dt_s", &raw.min_dt_s, d.min_dt_s, 10.0)?,
        max_dt_s: opt_pos(loc, "max_dt_s", &raw.max_dt_s, d.max_dt_s, 10.0)?,
        control_cost: w("control_cost", &raw.control_cost, d.control_cost)?,
        pos_cost: w("pos_cost", &raw.pos_cost, d.pos_cost)?,
        vel_cost: w("vel_cost", &raw.vel_cost, d.vel_cost)?,
        pos_cost_final: w("pos_cost_final", &raw.pos_cost_final, d.pos_cost_final)?,
        vel_cost_final: w("vel_cost_final", &raw.vel_cost_final, d.vel_cost_final)?,
        max_iter: count(loc, "max_iter", &raw.max_iter, d.max_iter, 1, 100_000)?,
        tolerance: opt_pos(loc, "tolerance", &raw.tolerance, d.tolerance, 1e-2)?,
        output_dt_s: opt_pos(loc, "output_dt_s", &raw.output_dt_s, d.output_dt_s, 1.0)?,
        warm_start: raw.warm_start.as_ref().map_or(d.warm_start, |f| *f.get_ref()),
    };
    if let Some(f) = &raw.max_dt_s
        && s.max_dt_s < s.min_dt_s
    {
        return Err(invalid(
            loc,
            "max_dt_s",
            f,
            format!("is below 'min_dt_s' = {} (accepted: x ≥ min_dt_s)", s.min_dt_s),
        ));
    }
    Ok(s)
}

fn fddp_spec(loc: &Loc<'_>, raw: &RawPlan) -> Result<FddpSettings, ConfigError> {
    let d = FddpSettings::default();
    let w = |field: &str, f: &Option<Field<f64>>, default: f64| opt(loc, field, f, default, 0.0, WEIGHT_MAX);
    Ok(FddpSettings {
        n: count(loc, "n", &raw.n, d.n, 1, 100_000)?,
        dt_s: opt_pos(loc, "dt_s", &raw.dt_s, d.dt_s, 1.0)?,
        scheme: scheme(loc, &raw.integrator, d.scheme)?,
        running_cost_pos: w("running_cost_pos", &raw.running_cost_pos, d.running_cost_pos)?,
        running_cost_vel: w("running_cost_vel", &raw.running_cost_vel, d.running_cost_vel)?,
        running_cost_torque: opt_pos(
            loc,
            "running_cost_torque",
            &raw.running_cost_torque,
            d.running_cost_torque,
            WEIGHT_MAX,
        )?,
        final_cost_pos: w("final_cost_pos", &raw.final_cost_pos, d.final_cost_pos)?,
        final_cost_vel: w("final_cost_vel", &raw.final_cost_vel, d.final_cost_vel)?,
        max_iter: count(loc, "max_iter", &raw.max_iter, d.max_iter, 1, 100_000)?,
        stop_tolerance: opt_pos(loc, "stop_tolerance", &raw.stop_tolerance, d.stop_tolerance, 1.0)?,
    })
}

/// The directories searched for planner preset names, in order (the bundled presets come last).
pub fn plan_preset_dirs() -> Vec<PathBuf> {
    crate::bundle::search_dirs("planners")
}

/// Find a planner preset by name (file stem) or path.
pub fn resolve_plan_preset(name_or_path: &str) -> Result<PathBuf, String> {
    if name_or_path.contains('/') || name_or_path.ends_with(".toml") {
        return Ok(PathBuf::from(name_or_path));
    }
    if let Some(p) = crate::bundle::find("planners", name_or_path, "toml") {
        return Ok(p);
    }
    let names: Vec<String> = crate::bundle::catalogue("planners", "toml").into_iter().map(|f| f.name).collect();
    let searched = plan_preset_dirs().iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(", ");
    Err(format!(
        "no planner preset '{name_or_path}' (searched {searched}, the bundled presets; available: {})",
        names.join(", ")
    ))
}
