//! The offline simulate loop, with the reference's step-count semantics (`docs/reference.md#step-semantics`):
//!
//! ```text
//! t = t0; x = x0
//! while t <= tf:  τ = controller(x, t);  x = step(x, τ + perturbation(t, x), dt);  t += dt;  record(t, x, τ)
//! ```
//! Time accumulates by repeated f64 addition exactly like the reference, so the number of steps
//! matches it (tf 10, dt 0.01 → 1001 steps). As in the reference, the initial state is **not**
//! recorded, each record holds the state after the step, and the recorded torque is the
//! controller's un-clipped command (the plant clips inside the dynamics: [`ReferencePlant`]).
//! A controller that returns no torque (`None`) applies zero torque; an `Err` aborts the run.
//!
//! Hooks: [`SimHooks::perturbation_nm`] adds an external torque (e.g. the benchmark's
//! random pushes); [`SimHooks::plant`] may swap the plant at any time (model mismatch: the
//! controller keeps its own model).

use crate::controllers::{ControlError, Controller, Measurement};
use crate::plant::{ReferencePlant, Scheme, State};
use thiserror::Error;

/// Inputs of one simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSpec {
    /// Start time, s.
    pub t0_s: f64,
    /// Final time, s (the loop runs while t ≤ tf).
    pub tf_s: f64,
    /// Step, s.
    pub dt_s: f64,
    /// Integration scheme.
    pub integrator: Scheme,
}

/// A simulated run: one entry per step (initial state not included).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimResult {
    /// Initial state (not part of the records).
    pub x0: State,
    /// Time after each step, s.
    pub time_s: Vec<f64>,
    /// State after each step.
    pub states: Vec<State>,
    /// Commanded (un-clipped) controller torque of each step, N·m.
    pub torque_nm: Vec<f64>,
}

impl SimResult {
    /// Number of steps.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }
    /// True when no step was taken.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
    /// The last state (x0 if no step was taken).
    pub fn final_state(&self) -> State {
        self.states.last().copied().unwrap_or(self.x0)
    }
    /// Largest |commanded torque|.
    pub fn max_abs_torque_nm(&self) -> f64 {
        self.torque_nm.iter().fold(0.0, |m, t| m.max(t.abs()))
    }
}

/// Why a simulation could not run or stopped.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// dt must be positive and finite.
    #[error("'dt' = {0} s must be finite and > 0")]
    BadStep(f64),
    /// Times must be finite with tf ≥ t0.
    #[error("'tf' = {tf_s} s must be finite and ≥ 't0' = {t0_s} s")]
    BadSpan {
        /// Start time.
        t0_s: f64,
        /// Final time.
        tf_s: f64,
    },
    /// Too many steps for one offline run.
    #[error("{steps} steps requested; the offline simulator accepts at most {max}")]
    TooManySteps {
        /// Requested.
        steps: f64,
        /// Allowed.
        max: usize,
    },
    /// The controller failed at time `time_s`.
    #[error("at t = {time_s:.6} s: {source}")]
    Controller {
        /// When.
        time_s: f64,
        /// What the controller reported.
        source: ControlError,
    },
}

/// Extension points of the simulate loop; the defaults do nothing.
pub trait SimHooks {
    /// External torque added to the controller's command before the step, N·m.
    fn perturbation_nm(&mut self, _time_s: f64, _x: &State) -> f64 {
        0.0
    }
    /// The plant to integrate at `time_s` (default: the base plant).
    fn plant(&mut self, _time_s: f64, base: &ReferencePlant) -> ReferencePlant {
        *base
    }
}

/// Hooks that do nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHooks;
impl SimHooks for NoHooks {}

/// Upper bound on offline steps (about 1.6 GB of records would be absurd for a CLI run).
pub const MAX_STEPS: usize = 50_000_000;

/// Run a closed-loop simulation. The controller is `reset(x0)` first; its goal must be set.
pub fn simulate(
    plant: &ReferencePlant,
    x0: State,
    spec: &SimSpec,
    controller: &mut dyn Controller,
    hooks: &mut dyn SimHooks,
) -> Result<SimResult, SimError> {
    if !(spec.dt_s.is_finite() && spec.dt_s > 0.0) {
        return Err(SimError::BadStep(spec.dt_s));
    }
    if !(spec.t0_s.is_finite() && spec.tf_s.is_finite() && spec.tf_s >= spec.t0_s) {
        return Err(SimError::BadSpan { t0_s: spec.t0_s, tf_s: spec.tf_s });
    }
    let estimate = (spec.tf_s - spec.t0_s) / spec.dt_s + 2.0;
    if estimate > MAX_STEPS as f64 {
        return Err(SimError::TooManySteps { steps: estimate, max: MAX_STEPS });
    }
    let n = estimate as usize;
    let mut out = SimResult {
        x0,
        time_s: Vec::with_capacity(n),
        states: Vec::with_capacity(n),
        torque_nm: Vec::with_capacity(n),
    };
    controller.reset(&x0);
    let (mut t, mut x) = (spec.t0_s, x0);
    while t <= spec.tf_s {
        let cmd = controller
            .control(&Measurement::of_state(&x, t))
            .map_err(|source| SimError::Controller { time_s: t, source })?;
        let tau = cmd.torque_nm.unwrap_or(0.0);
        let applied = tau + hooks.perturbation_nm(t, &x);
        let p = hooks.plant(t, plant);
        x = p.step(spec.integrator, &x, applied, spec.dt_s);
        t += spec.dt_s;
        out.time_s.push(t);
        out.states.push(x);
        out.torque_nm.push(tau);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::ZeroTorque;
    use crate::plant::PendulumParams;

    fn run(tf: f64, dt: f64) -> SimResult {
        let p = ReferencePlant::reference_benchmark();
        let spec = SimSpec { t0_s: 0.0, tf_s: tf, dt_s: dt, integrator: Scheme::Rk4 };
        simulate(&p, State::new(1.0, 0.0), &spec, &mut ZeroTorque, &mut NoHooks).unwrap()
    }

    #[test]
    fn step_counts_match_the_reference() {
        // `docs/reference.md#step-semantics`: accumulated float time decides the count
        assert_eq!(run(10.0, 0.01).len(), 1001);
        assert_eq!(run(5.0, 0.01).len(), 501);
        assert_eq!(run(5.0, 0.001).len(), 5000);
        assert_eq!(run(20.0, 0.005).len(), 4000);
        let r = run(10.0, 0.01);
        assert_eq!(r.time_s[0], 0.01);
        assert!((r.time_s[1000] - 10.00999999999983).abs() < 1e-12);
    }

    #[test]
    fn perturbation_and_plant_swap_hooks_act() {
        struct Push;
        impl SimHooks for Push {
            fn perturbation_nm(&mut self, t: f64, _x: &State) -> f64 {
                if t < 0.5 { 1.0 } else { 0.0 }
            }
        }
        struct Heavy;
        impl SimHooks for Heavy {
            fn plant(&mut self, _t: f64, base: &ReferencePlant) -> ReferencePlant {
                let params = PendulumParams { mass_kg: base.params.mass_kg * 2.0, ..base.params };
                ReferencePlant { params, ..*base }
            }
        }
        let p = ReferencePlant::reference_benchmark();
        let spec = SimSpec { t0_s: 0.0, tf_s: 1.0, dt_s: 0.01, integrator: Scheme::Rk4 };
        let base = simulate(&p, State::DOWN, &spec, &mut ZeroTorque, &mut NoHooks).unwrap();
        let pushed = simulate(&p, State::DOWN, &spec, &mut ZeroTorque, &mut Push).unwrap();
        assert_eq!(base.final_state(), State::DOWN, "a hanging pendulum stays down");
        assert!(pushed.states.iter().any(|x| x.theta_rad.abs() > 0.1), "the push moves it");
        assert!(pushed.torque_nm.iter().all(|&t| t == 0.0), "records hold the controller's torque");
        let x0 = State::new(1.0, 0.0);
        let a = simulate(&p, x0, &spec, &mut ZeroTorque, &mut NoHooks).unwrap();
        let b = simulate(&p, x0, &spec, &mut ZeroTorque, &mut Heavy).unwrap();
        assert_ne!(a.final_state(), b.final_state(), "mass change alters the damped motion");
    }

    #[test]
    fn rejects_bad_specs() {
        let p = ReferencePlant::reference_benchmark();
        let mut spec = SimSpec { t0_s: 0.0, tf_s: 1.0, dt_s: 0.0, integrator: Scheme::Rk4 };
        let e = simulate(&p, State::DOWN, &spec, &mut ZeroTorque, &mut NoHooks).unwrap_err();
        assert!(e.to_string().contains("'dt' = 0"));
        spec.dt_s = 0.01;
        spec.tf_s = -1.0;
        assert!(matches!(
            simulate(&p, State::DOWN, &spec, &mut ZeroTorque, &mut NoHooks),
            Err(SimError::BadSpan { .. })
        ));
    }
}
