//! The iLQR keys, one parser for both users: an `ilqr` planner preset (`planners/*.toml`) and
//! the `[ilqr]` table of an `ilqr_mpc` controller preset. Each user supplies its defaults
//! (the planner's `IlqrSettings::default`, the MPC's reference benchmark); the ranges and
//! the messages are the same. Keys: `docs/planners.md`.

use super::cost::CostWeights;
use super::ilqr::{Derivatives, ValueUpdate};
use crate::config::ConfigError;
use crate::config::check::Bound;
use crate::config::check::{Locator, integer, invalid, number};
use crate::config::raw::Field;
use crate::plant::Scheme;

/// The largest cost weight accepted.
pub const WEIGHT_MAX: f64 = 1e12;

/// The raw iLQR keys of a file, by reference (the planner preset has them at top level, the
/// MPC preset in its `[ilqr]` table).
pub struct IlqrKeys<'a> {
    /// `n`
    pub n: &'a Option<Field<i64>>,
    /// `max_iter`
    pub max_iter: &'a Option<Field<i64>>,
    /// `break_cost_redu`
    pub break_cost_redu: &'a Option<Field<f64>>,
    /// `regu_init`
    pub regu_init: &'a Option<Field<f64>>,
    /// `line_search`
    pub line_search: &'a Option<Field<bool>>,
    /// `derivatives`
    pub derivatives: &'a Option<Field<String>>,
    /// `value_update`
    pub value_update: &'a Option<Field<String>>,
    /// `bounded`
    pub bounded: &'a Option<Field<bool>>,
    /// `init_seed`
    pub init_seed: &'a Option<Field<i64>>,
    /// `n_x`
    pub n_x: &'a Option<Field<i64>>,
    /// `integrator`
    pub integrator: &'a Option<Field<String>>,
    /// `s_cu`, `s_cp`, `s_cv`, `s_cen`, `f_cp`, `f_cv`, `f_cen`
    pub weights: [&'a Option<Field<f64>>; 7],
}

/// The validated iLQR keys.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlqrValues {
    /// States N.
    pub n: usize,
    /// Iteration cap (per tick for the MPC).
    pub max_iter: usize,
    /// Stop when the expected reduction is at most this.
    pub break_cost_redu: f64,
    /// Initial regulariser.
    pub regu_init: f64,
    /// Backtracking line search.
    pub line_search: bool,
    /// Stage-derivative scaling.
    pub derivatives: Derivatives,
    /// The value-function update.
    pub value_update: ValueUpdate,
    /// Plan within the torque limit.
    pub bounded: bool,
    /// numpy's `seed(S); randn·1e-4` initial guess.
    pub init_seed: Option<u32>,
    /// 2 or 3 states.
    pub n_x: usize,
    /// Discretisation.
    pub scheme: Scheme,
    /// Cost weights.
    pub weights: CostWeights,
}

impl IlqrValues {
    /// The defaults of an `ilqr` planner preset: [`super::ilqr::IlqrSettings::default`], two
    /// states, RK4, all weights 0.
    pub fn planner_default() -> Self {
        let d = super::ilqr::IlqrSettings::default();
        Self {
            n: d.n,
            max_iter: d.max_iter,
            break_cost_redu: d.break_cost_redu,
            regu_init: d.regu_init,
            line_search: d.line_search,
            derivatives: d.derivatives,
            value_update: d.value_update,
            bounded: d.bounded,
            init_seed: d.init_seed,
            n_x: 2,
            scheme: Scheme::Rk4,
            weights: CostWeights { s_cu: 0.0, s_cp: 0.0, s_cv: 0.0, s_cen: 0.0, f_cp: 0.0, f_cv: 0.0, f_cen: 0.0 },
        }
    }

    /// Validate `k` (field names prefixed with `prefix`, e.g. `"ilqr."`), each absent key
    /// taking its value from `self`.
    pub fn parse(&self, loc: &dyn Locator, prefix: &str, k: &IlqrKeys<'_>) -> Result<Self, ConfigError> {
        let name = |n: &str| format!("{prefix}{n}");
        let int = |n: &str, f: &Option<Field<i64>>, default: usize, lo: i64, hi: i64| {
            f.as_ref().map_or(Ok(default), |f| integer(loc, &name(n), f, lo, hi, "").map(|v| v as usize))
        };
        let real = |n: &str, f: &Option<Field<f64>>, default: f64, lo: f64, hi: f64| {
            f.as_ref().map_or(Ok(default), |f| number(loc, &name(n), f, Bound::Closed(lo), Bound::Closed(hi), ""))
        };
        let derivatives = match k.derivatives {
            None => self.derivatives,
            Some(f) => match f.get_ref().as_str() {
                "consistent" => Derivatives::Consistent,
                "reference" => Derivatives::Reference,
                _ => {
                    let why = "is not accepted (accepted: consistent, reference)".to_string();
                    return Err(invalid(loc, &name("derivatives"), f, why));
                }
            },
        };
        let value_update = match k.value_update {
            None => self.value_update,
            Some(f) => match f.get_ref().as_str() {
                "exact" => ValueUpdate::Exact,
                "sympy" => ValueUpdate::Sympy,
                "drake" => ValueUpdate::Drake,
                _ => {
                    let why = "is not accepted (accepted: exact, sympy, drake)".to_string();
                    return Err(invalid(loc, &name("value_update"), f, why));
                }
            },
        };
        let scheme = match k.integrator {
            None => self.scheme,
            Some(f) => f.get_ref().parse().map_err(|e: String| invalid(loc, &name("integrator"), f, e))?,
        };
        let w = self.weights;
        let [s_cu, s_cp, s_cv, s_cen, f_cp, f_cv, f_cen] = k.weights;
        let weight = |n: &str, f: &Option<Field<f64>>, d: f64| real(n, f, d, 0.0, WEIGHT_MAX);
        Ok(Self {
            n: int("n", k.n, self.n, 2, 100_000)?,
            max_iter: int("max_iter", k.max_iter, self.max_iter, 1, 100_000)?,
            break_cost_redu: real("break_cost_redu", k.break_cost_redu, self.break_cost_redu, 0.0, 1e9)?,
            regu_init: real("regu_init", k.regu_init, self.regu_init, 0.01, 1e4)?,
            line_search: k.line_search.as_ref().map_or(self.line_search, |f| *f.get_ref()),
            derivatives,
            value_update,
            bounded: k.bounded.as_ref().map_or(self.bounded, |f| *f.get_ref()),
            init_seed: match k.init_seed {
                Some(f) => Some(integer(loc, &name("init_seed"), f, 0, i64::from(u32::MAX), "")? as u32),
                None => self.init_seed,
            },
            n_x: int("n_x", k.n_x, self.n_x, 2, 3)?,
            scheme,
            weights: CostWeights {
                s_cu: weight("s_cu", s_cu, w.s_cu)?,
                s_cp: weight("s_cp", s_cp, w.s_cp)?,
                s_cv: weight("s_cv", s_cv, w.s_cv)?,
                s_cen: weight("s_cen", s_cen, w.s_cen)?,
                f_cp: weight("f_cp", f_cp, w.f_cp)?,
                f_cv: weight("f_cv", f_cv, w.f_cv)?,
                f_cen: weight("f_cen", f_cen, w.f_cen)?,
            },
        })
    }
}

/// The [`IlqrKeys`] of a raw struct that has all the iLQR fields under their key names.
macro_rules! ilqr_keys {
    ($raw:expr) => {
        $crate::planners::ilqr_keys::IlqrKeys {
            n: &$raw.n,
            max_iter: &$raw.max_iter,
            break_cost_redu: &$raw.break_cost_redu,
            regu_init: &$raw.regu_init,
            line_search: &$raw.line_search,
            derivatives: &$raw.derivatives,
            value_update: &$raw.value_update,
            bounded: &$raw.bounded,
            init_seed: &$raw.init_seed,
            n_x: &$raw.n_x,
            integrator: &$raw.integrator,
            weights: [&$raw.s_cu, &$raw.s_cp, &$raw.s_cv, &$raw.s_cen, &$raw.f_cp, &$raw.f_cv, &$raw.f_cen],
        }
    };
}
pub(crate) use ilqr_keys;
