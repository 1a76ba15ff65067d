//! Assertions of a scenario, evaluated online (one sample at a time, nothing stored).

use crate::plant::wrap_pi;
use crate::script::scenario::{Asserts, StateCondition};
use crate::telemetry::{EventKind, SessionReport, Telemetry};
use serde::Serialize;

/// One checked statement: a JUnit test case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// What was checked, e.g. `assert.max_abs_torque_nm ≤ 2.5`.
    pub name: String,
    /// Whether it holds.
    pub passed: bool,
    /// The measured value or why it failed.
    pub message: String,
}

impl Check {
    /// A check with its verdict.
    pub fn new(name: impl Into<String>, passed: bool, message: impl Into<String>) -> Self {
        Self { name: name.into(), passed, message: message.into() }
    }
}

/// Whether sample `t` satisfies `c`.
pub fn holds(c: &StateCondition, t: &Telemetry) -> bool {
    let pos = c.pos_tol_rad.is_none_or(|tol| wrap_pi(t.pos_rad - c.target.theta_rad).abs() <= tol);
    let vel = c.vel_tol_rad_s.is_none_or(|tol| (t.vel_rad_s - c.target.omega_rad_s).abs() <= tol);
    let session = c.session.as_deref().is_none_or(|s| s == t.state.as_str());
    let motor = c.motor_enabled.is_none_or(|m| m == t.motor_enabled);
    pos && vel && session && motor
}

/// Describe a condition for messages.
pub fn describe(c: &StateCondition) -> String {
    let mut parts = Vec::new();
    if let Some(tol) = c.pos_tol_rad {
        parts.push(format!("|θ − {:.4}| ≤ {tol} rad", c.target.theta_rad));
    }
    if let Some(tol) = c.vel_tol_rad_s {
        parts.push(format!("|θ̇ − {:.4}| ≤ {tol} rad/s", c.target.omega_rad_s));
    }
    if let Some(s) = &c.session {
        parts.push(format!("session {s}"));
    }
    if let Some(m) = c.motor_enabled {
        parts.push(format!("motor {}", if m { "enabled" } else { "disabled" }));
    }
    parts.join(", ")
}

/// Running state of the `[assert]` table.
#[derive(Debug, Clone)]
pub struct Tracker {
    asserts: Asserts,
    max_abs_torque_nm: f64,
    max_shadow_rms_rad: f64,
    upright_at: Option<f64>,
    last: Option<Telemetry>,
}

impl Tracker {
    /// Track `asserts`.
    pub fn new(asserts: &Asserts) -> Self {
        Self { asserts: asserts.clone(), max_abs_torque_nm: 0.0, max_shadow_rms_rad: 0.0, upright_at: None, last: None }
    }

    /// Look at one sample.
    pub fn on(&mut self, t: &Telemetry) {
        self.max_abs_torque_nm = self.max_abs_torque_nm.max(t.torque_nm.abs()).max(t.des_torque_nm.abs());
        self.max_shadow_rms_rad = self.max_shadow_rms_rad.max(t.shadow_rms_rad);
        if self.upright_at.is_none()
            && let Some((by, c)) = &self.asserts.upright_by
            && t.time_s <= *by + 1e-9
            && holds(c, t)
        {
            self.upright_at = Some(t.time_s);
        }
        self.last = Some(*t);
    }

    /// The checks after the session.
    pub fn checks(&self, report: &SessionReport) -> Vec<Check> {
        let a = &self.asserts;
        let mut out = Vec::new();
        if let Some(lim) = a.max_abs_torque_nm {
            let m = self.max_abs_torque_nm;
            out.push(Check::new(
                format!("assert.max_abs_torque_nm ≤ {lim}"),
                m <= lim,
                format!("max |τ| = {m:.6} N·m"),
            ));
        }
        if let Some(lim) = a.max_shadow_rms_rad {
            let m = self.max_shadow_rms_rad;
            out.push(Check::new(
                format!("assert.max_shadow_rms_rad ≤ {lim}"),
                m <= lim,
                format!("max shadow-model RMS residual = {m:.5} rad"),
            ));
        }
        if let Some(want) = a.shadow_warning {
            let warning = report.events.iter().find(|e| matches!(e.kind, EventKind::ShadowWarning(..)));
            let msg = warning.map_or_else(
                || "no shadow-model warning".to_string(),
                |e| format!("shadow-model warning at t = {:.3} s", e.time_s),
            );
            out.push(Check::new(format!("assert.shadow_warning = {want}"), warning.is_some() == want, msg));
        }
        if let Some((by, c)) = &a.upright_by {
            let msg = self.upright_at.map_or_else(
                || format!("not within {} by t = {by} s", describe(c)),
                |t| format!("within {} at t = {t:.3} s", describe(c)),
            );
            out.push(Check::new(format!("assert.upright_by {by} s"), self.upright_at.is_some(), msg));
        }
        let trips: Vec<String> = report
            .events
            .iter()
            .filter_map(|e| match e.kind {
                EventKind::Trip(f) => Some(format!("{} at t = {:.3} s", f.as_str(), e.time_s)),
                _ => None,
            })
            .collect();
        if a.no_trips {
            let msg = if trips.is_empty() { "no trips".to_string() } else { format!("trips: {}", trips.join(", ")) };
            out.push(Check::new("assert.no_trips", trips.is_empty(), msg));
        }
        if let Some(want) = &a.trip {
            let found = trips.iter().any(|t| t.split(' ').next() == Some(want.as_str()));
            let msg = if trips.is_empty() { "no trips".to_string() } else { format!("trips: {}", trips.join(", ")) };
            out.push(Check::new(format!("assert.trip = {want}"), found, msg));
        }
        if let Some(c) = &a.final_state {
            let (ok, msg) = match &self.last {
                Some(t) => (
                    holds(c, t),
                    format!(
                        "final θ = {:.4} rad, θ̇ = {:.4} rad/s, session {}, motor {} (want {})",
                        t.pos_rad,
                        t.vel_rad_s,
                        t.state.as_str(),
                        if t.motor_enabled { "enabled" } else { "disabled" },
                        describe(c)
                    ),
                ),
                None => (false, "no samples".to_string()),
            };
            out.push(Check::new("assert.final_state", ok, msg));
        }
        out
    }
}
