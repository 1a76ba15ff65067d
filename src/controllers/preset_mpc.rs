//! The `[ilqr]` table of an `ilqr_mpc` controller preset (keys in `docs/planners.md`; every
//! key optional, defaults = the reference benchmark's MPC, `docs/reference.md#benchmark-setup`).

use super::ilqr_mpc::IlqrMpcSettings;
use crate::config::ConfigError;
use crate::config::check::Bound;
use crate::config::check::{Locator, integer, number};
use crate::config::raw::Field;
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
    value_update: Option<Field<String>>,
    bounded: Option<Field<bool>>,
    init_seed: Option<Field<i64>>,
    s_cu: Option<Field<f64>>,
    s_cp: Option<Field<f64>>,
    s_cv: Option<Field<f64>>,
    s_cen: Option<Field<f64>>,
    f_cp: Option<Field<f64>>,
    f_cv: Option<Field<f64>>,
    f_cen: Option<Field<f64>>,
}

/// Validate the table into settings (the iLQR keys through the planners' one parser).
pub fn mpc_settings(loc: &dyn Locator, raw: &RawMpc) -> Result<IlqrMpcSettings, ConfigError> {
    let d = IlqrMpcSettings::reference_benchmark();
    let v = d.ilqr_values().parse(loc, "ilqr.", &crate::planners::ilqr_keys::ilqr_keys!(raw))?;
    let dt_s = raw
        .dt_s
        .as_ref()
        .map_or(Ok(d.dt_s), |f| number(loc, "ilqr.dt_s", f, Bound::Open(0.0), Bound::Closed(1.0), "s"))?;
    let warmup_iter = raw
        .warmup_iter
        .as_ref()
        .map_or(Ok(d.warmup_iter), |f| integer(loc, "ilqr.warmup_iter", f, 0, 100_000, "").map(|v| v as usize))?;
    Ok(IlqrMpcSettings {
        dt_s,
        n: v.n,
        max_iter: v.max_iter,
        break_cost_redu: v.break_cost_redu,
        regu_init: v.regu_init,
        warmup_iter,
        n_x: v.n_x,
        scheme: v.scheme,
        line_search: v.line_search,
        derivatives: v.derivatives,
        value_update: v.value_update,
        weights: v.weights,
        init_seed: v.init_seed,
        bounded: v.bounded,
    })
}
