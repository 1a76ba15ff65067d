//! The `[ilqr]` table of an `ilqr_mpc` controller preset (keys in `docs/planners.md`; every
//! key optional, defaults = the reference benchmark's MPC, `docs/reference.md#benchmark-setup`).

use super::ilqr_mpc::IlqrMpcSettings;
use crate::config::ConfigError;
use crate::config::check::{Locator, integer, invalid, number};
use crate::config::raw::Field;
use crate::planners::cost::CostWeights;
use crate::planners::ilqr::Derivatives;
use serde::Deserialize;

/// The raw `[ilqr]` table.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMpc {
    dt_s: Option<Field<f64>>,
    n: Option<Field<i64>>,
    max_iter: Option<Field<i64>>,
    break_cost_redu: Option<Field<f64>>,
    regu_init: Option<Field<f64>>,
    warmup_iter: Option<Field<i64>>,
    n_x: Option<Field<i64>>,
    integrator: Option<Field<String>>,
    line_search: Option<Field<bool>>,
    derivatives: Option<Field<String>>,
    s_cu: Option<Field<f64>>,
    s_cp: Option<Field<f64>>,
    s_cv: Option<Field<f64>>,
    s_cen: Option<Field<f64>>,
    f_cp: Option<Field<f64>>,
    f_cv: Option<Field<f64>>,
    f_cen: Option<Field<f64>>,
}

/// Validate the table into settings.
pub fn mpc_settings(loc: &dyn Locator, raw: &RawMpc) -> Result<IlqrMpcSettings, ConfigError> {
    let d = IlqrMpcSettings::reference_benchmark();
    let real = |name: &str, f: &Option<Field<f64>>, default: f64, lo: (f64, bool), hi: f64| {
        f.as_ref().map_or(Ok(default), |f| number(loc, &format!("ilqr.{name}"), f, lo, (hi, false), ""))
    };
    let int = |name: &str, f: &Option<Field<i64>>, default: usize, lo: i64, hi: i64| {
        f.as_ref().map_or(Ok(default), |f| integer(loc, &format!("ilqr.{name}"), f, lo, hi, "").map(|v| v as usize))
    };
    let w = |name: &str, f: &Option<Field<f64>>, default: f64| real(name, f, default, (0.0, false), 1e12);
    let dw = d.weights;
    let derivatives = match &raw.derivatives {
        None => d.derivatives,
        Some(f) if f.get_ref() == "reference" => Derivatives::Reference,
        Some(f) if f.get_ref() == "consistent" => Derivatives::Consistent,
        Some(f) => {
            return Err(invalid(
                loc,
                "ilqr.derivatives",
                f,
                "is not accepted (accepted: reference, consistent)".into(),
            ));
        }
    };
    let scheme = match &raw.integrator {
        None => d.scheme,
        Some(f) => f.get_ref().parse().map_err(|e: String| invalid(loc, "ilqr.integrator", f, e))?,
    };
    Ok(IlqrMpcSettings {
        dt_s: real("dt_s", &raw.dt_s, d.dt_s, (0.0, true), 1.0)?,
        n: int("n", &raw.n, d.n, 2, 10_000)?,
        max_iter: int("max_iter", &raw.max_iter, d.max_iter, 1, 1000)?,
        break_cost_redu: real("break_cost_redu", &raw.break_cost_redu, d.break_cost_redu, (0.0, false), 1e9)?,
        regu_init: real("regu_init", &raw.regu_init, d.regu_init, (0.01, false), 1e4)?,
        warmup_iter: int("warmup_iter", &raw.warmup_iter, d.warmup_iter, 0, 100_000)?,
        n_x: int("n_x", &raw.n_x, d.n_x, 2, 3)?,
        scheme,
        line_search: raw.line_search.as_ref().map_or(d.line_search, |f| *f.get_ref()),
        derivatives,
        weights: CostWeights {
            s_cu: w("s_cu", &raw.s_cu, dw.s_cu)?,
            s_cp: w("s_cp", &raw.s_cp, dw.s_cp)?,
            s_cv: w("s_cv", &raw.s_cv, dw.s_cv)?,
            s_cen: w("s_cen", &raw.s_cen, dw.s_cen)?,
            f_cp: w("f_cp", &raw.f_cp, dw.f_cp)?,
            f_cv: w("f_cv", &raw.f_cv, dw.f_cv)?,
            f_cen: w("f_cen", &raw.f_cen, dw.f_cen)?,
        },
    })
}
