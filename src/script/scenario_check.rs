//! Validation of scenario files: raw span-carrying values → [`super::scenario`] types, with
//! `file:line:column`, the field and the accepted range in every message.

use super::scenario::{Asserts, SESSION_STATES, StateCondition, Step};
use super::scenario_raw::{RawAsserts, RawCondition, RawStep, RawStepTable};
use crate::config::check::Bound;
use crate::config::check::{Locator, invalid, number};
use crate::config::raw::Field;
use crate::config::{ConfigError, SourceText};
use crate::plant::State;
use crate::telemetry::Fault;
use std::path::Path;

/// Locates spans in the scenario's source.
pub(super) struct Loc<'a>(pub(super) &'a SourceText);
impl Locator for Loc<'_> {
    fn locate(&self, _field: &str, span: &std::ops::Range<usize>) -> String {
        self.0.locate(span)
    }
    fn file(&self) -> &str {
        &self.0.name
    }
}

pub(super) fn state(loc: &Loc<'_>, field: &str, f: &Field<[f64; 2]>) -> Result<State, ConfigError> {
    crate::config::check::state(loc, field, f)
}

pub(super) fn step(loc: &Loc<'_>, i: usize, f: &Field<RawStep>, dir: &Path) -> Result<Step, ConfigError> {
    let field = format!("steps[{i}]");
    match f.get_ref() {
        RawStep::Name(n) => match n.as_str() {
            "arm" => Ok(Step::Arm),
            "start" => Ok(Step::Start),
            "stop" => Ok(Step::Stop),
            "disarm" => Ok(Step::Disarm),
            "estop" => Ok(Step::EStop),
            "reset" => Ok(Step::Reset),
            _ => Err(ConfigError::Invalid {
                location: loc.0.locate(&f.span()),
                field,
                value: format!("{n:?}"),
                reason: "is not a step (accepted: \"arm\", \"start\", \"stop\", \"disarm\", \"estop\", \"reset\", or a table with one of run_for, until, perturb, switch)".into(),
            }),
        },
        RawStep::Table(t) => table_step(loc, &field, f, t, dir),
    }
}

pub(super) fn table_step(
    loc: &Loc<'_>,
    field: &str,
    f: &Field<RawStep>,
    t: &RawStepTable,
    dir: &Path,
) -> Result<Step, ConfigError> {
    let keys = [t.run_for.is_some(), t.until.is_some(), t.perturb.is_some(), t.switch.is_some()];
    if keys.iter().filter(|k| **k).count() != 1 {
        return Err(ConfigError::Invalid {
            location: loc.0.locate(&f.span()),
            field: field.to_string(),
            value: "{…}".into(),
            reason: "must have exactly one key (accepted: run_for, until, perturb, switch)".into(),
        });
    }
    if let Some(s) = &t.run_for {
        return Ok(Step::RunFor(number(
            loc,
            &format!("{field}.run_for"),
            s,
            Bound::Closed(0.0),
            Bound::Closed(86_400.0),
            "s",
        )?));
    }
    if let Some(u) = &t.until {
        let name = format!("{field}.until");
        let c = u.get_ref();
        let cond = condition(loc, &name, u)?;
        let hold_s = c.hold_s.as_ref().map_or(Ok(0.0), |h| {
            number(loc, &format!("{name}.hold_s"), h, Bound::Closed(0.0), Bound::Closed(86_400.0), "s")
        })?;
        let timeout = req(loc, &format!("{name}.timeout_s"), u, &c.timeout_s)?;
        let timeout_s =
            number(loc, &format!("{name}.timeout_s"), timeout, Bound::Open(0.0), Bound::Closed(86_400.0), "s")?;
        reject(loc, &name, &c.time_s, "time_s", "hold_s, timeout_s")?;
        return Ok(Step::Until { cond, hold_s, timeout_s });
    }
    if let Some(p) = &t.perturb {
        let name = format!("{field}.perturb");
        let tq = req(loc, &format!("{name}.torque_nm"), p, &p.get_ref().torque_nm)?;
        let du = req(loc, &format!("{name}.duration_s"), p, &p.get_ref().duration_s)?;
        return Ok(Step::Perturb {
            torque_nm: number(
                loc,
                &format!("{name}.torque_nm"),
                tq,
                Bound::Closed(-100.0),
                Bound::Closed(100.0),
                "N·m",
            )?,
            duration_s: number(loc, &format!("{name}.duration_s"), du, Bound::Open(0.0), Bound::Closed(60.0), "s")?,
        });
    }
    match &t.switch {
        Some(s) => Ok(Step::Switch(relative(dir, s.get_ref()))),
        None => unreachable_step(loc, field, f),
    }
}

pub(super) fn unreachable_step(loc: &Loc<'_>, field: &str, f: &Field<RawStep>) -> Result<Step, ConfigError> {
    Err(ConfigError::Invalid {
        location: loc.0.locate(&f.span()),
        field: field.to_string(),
        value: "{…}".into(),
        reason: "is empty (accepted: run_for, until, perturb, switch)".into(),
    })
}

/// A required key of a sub-table: missing → located at the table.
pub(super) fn req<'a, T, U>(
    loc: &Loc<'_>,
    field: &str,
    table: &Field<U>,
    f: &'a Option<Field<T>>,
) -> Result<&'a Field<T>, ConfigError> {
    f.as_ref().ok_or_else(|| ConfigError::Invalid {
        location: loc.0.locate(&table.span()),
        field: field.to_string(),
        value: "(missing)".into(),
        reason: "is required".into(),
    })
}

pub(super) fn reject<T>(
    loc: &Loc<'_>,
    name: &str,
    f: &Option<Field<T>>,
    key: &str,
    allowed: &str,
) -> Result<(), ConfigError> {
    match f {
        Some(v) => Err(ConfigError::Invalid {
            location: loc.0.locate(&v.span()),
            field: format!("{name}.{key}"),
            value: "…".into(),
            reason: format!("is not used here (accepted besides the condition keys: {allowed})"),
        }),
        None => Ok(()),
    }
}

/// The condition keys common to `until`, `upright_by` and `final_state`.
pub(super) fn condition(loc: &Loc<'_>, name: &str, f: &Field<RawCondition>) -> Result<StateCondition, ConfigError> {
    let c = f.get_ref();
    let tol = |key: &str, v: &Option<Field<f64>>| {
        v.as_ref()
            .map(|v| number(loc, &format!("{name}.{key}"), v, Bound::Open(0.0), Bound::Closed(100.0), ""))
            .transpose()
    };
    let session = match &c.session {
        Some(s) if !SESSION_STATES.contains(&s.get_ref().as_str()) => {
            let why = format!("is not a session state (accepted: {})", SESSION_STATES.join(", "));
            return Err(invalid(loc, &format!("{name}.session"), s, why));
        }
        s => s.as_ref().map(|s| s.get_ref().clone()),
    };
    let cond = StateCondition {
        target: c
            .state
            .as_ref()
            .map(|s| state(loc, &format!("{name}.state"), s))
            .transpose()?
            .unwrap_or(State::UPRIGHT),
        pos_tol_rad: tol("pos_tol_rad", &c.pos_tol_rad)?,
        vel_tol_rad_s: tol("vel_tol_rad_s", &c.vel_tol_rad_s)?,
        session,
        motor_enabled: c.motor_enabled.as_ref().map(|m| *m.get_ref()),
    };
    if cond.pos_tol_rad.is_none()
        && cond.vel_tol_rad_s.is_none()
        && cond.session.is_none()
        && cond.motor_enabled.is_none()
    {
        return Err(ConfigError::Invalid {
            location: loc.0.locate(&f.span()),
            field: name.to_string(),
            value: "{…}".into(),
            reason:
                "has no condition (accepted: pos_tol_rad, vel_tol_rad_s, session, motor_enabled; state is the target)"
                    .into(),
        });
    }
    Ok(cond)
}

pub(super) fn asserts(loc: &Loc<'_>, a: Option<&RawAsserts>) -> Result<Asserts, ConfigError> {
    let Some(a) = a else { return Ok(Asserts::default()) };
    let trip = match &a.trip {
        Some(t) if Fault::from_cause(t.get_ref()).is_none() => {
            let names = Fault::ALL.iter().map(|f| f.as_str()).collect::<Vec<_>>().join(", ");
            return Err(invalid(loc, "assert.trip", t, format!("is not a trip cause (accepted: {names})")));
        }
        t => t.as_ref().map(|t| t.get_ref().clone()),
    };
    let no_trips = a.no_trips.as_ref().is_some_and(|n| *n.get_ref());
    if let (true, Some(t)) = (no_trips, &a.trip) {
        return Err(invalid(
            loc,
            "assert.trip",
            t,
            "contradicts 'assert.no_trips = true' (accepted: one of them)".into(),
        ));
    }
    let upright_by = match &a.upright_by {
        Some(u) => {
            let t = req(loc, "assert.upright_by.time_s", u, &u.get_ref().time_s)?;
            let time_s = number(loc, "assert.upright_by.time_s", t, Bound::Closed(0.0), Bound::Closed(86_400.0), "s")?;
            reject(loc, "assert.upright_by", &u.get_ref().timeout_s, "timeout_s", "time_s")?;
            Some((time_s, condition(loc, "assert.upright_by", u)?))
        }
        None => None,
    };
    Ok(Asserts {
        max_abs_torque_nm: a
            .max_abs_torque_nm
            .as_ref()
            .map(|f| number(loc, "assert.max_abs_torque_nm", f, Bound::Closed(0.0), Bound::Closed(1000.0), "N·m"))
            .transpose()?,
        max_shadow_rms_rad: a
            .max_shadow_rms_rad
            .as_ref()
            .map(|f| number(loc, "assert.max_shadow_rms_rad", f, Bound::Open(0.0), Bound::Closed(10.0), "rad"))
            .transpose()?,
        shadow_warning: a.shadow_warning.as_ref().map(|f| *f.get_ref()),
        upright_by,
        no_trips,
        trip,
        final_state: a.final_state.as_ref().map(|f| condition(loc, "assert.final_state", f)).transpose()?,
    })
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
