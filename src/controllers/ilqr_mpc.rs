//! iLQR model-predictive control (reference `iLQRMPCController`, `docs/reference.md#ilqr-mpc`).
//!
//! ```text
//! reset(x0):  u ← iLQR from x0 with `warmup_iter` iterations (the reference: 500, regulariser 100)
//! each tick:  x ← [θ mod 2π, θ̇] (n_x = 2) or [cos θ, sin θ, θ̇] (n_x = 3)
//!             u ← shift(u) (drop the first control, repeat the last), roll out from x
//!             up to `max_iter` iLQR iterations from regulariser `regu_init` (stop when the
//!             expected reduction ≤ `break_cost_redu`);  τ = clamp(u₀, ±τmax)
//! ```
//! The solver is [`crate::planners::ilqr::Ilqr`]: its buffers are allocated once, so a tick
//! does not allocate. Controls are box-constrained inside the solver, so u₀ is always within
//! the limit. The solve runs on the control thread (a 50-step horizon with one iteration takes
//! well under the 20 ms period; figures in `docs/planners.md`); publishing the policy from a
//! separate solver thread with an expiry is not implemented.

use super::traits::{ControlError, Controller, Measurement, Output, check_measurement, finite_torque};
use crate::actuator::TorqueLimit;
use crate::planners::PlanError;
use crate::planners::cost::{CostWeights, Formulation, RefPendulum2, RefPendulum3};
use crate::planners::ilqr::{Derivatives, Ilqr, IlqrSettings, ValueUpdate};
use crate::plant::{PendulumParams, Scheme, State};
use std::f64::consts::TAU;

/// MPC settings (preset keys in `docs/planners.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlqrMpcSettings {
    /// Model step, s.
    pub dt_s: f64,
    /// Horizon in states N.
    pub n: usize,
    /// iLQR iterations per tick.
    pub max_iter: usize,
    /// Stop a tick's iterations when the expected reduction is at most this.
    pub break_cost_redu: f64,
    /// Regulariser at the start of every tick (the reference: 100).
    pub regu_init: f64,
    /// Iterations of the initial solve in `reset`.
    pub warmup_iter: usize,
    /// 2 or 3 states.
    pub n_x: usize,
    /// Discretisation.
    pub scheme: Scheme,
    /// Weights.
    pub weights: CostWeights,
    /// Line search in each iteration.
    pub line_search: bool,
    /// Stage-derivative scaling.
    pub derivatives: Derivatives,
    /// The value-function update.
    pub value_update: ValueUpdate,
    /// `Some(S)`: the initial guess is numpy's `seed(S); randn·1e-4` (the reference seeds
    /// before `init`); `None`: the constant 1e-4 N·m.
    pub init_seed: Option<u32>,
    /// Plan within the torque limit (false: unbounded plans, as the reference; the output is
    /// clamped either way).
    pub bounded: bool,
}

impl IlqrMpcSettings {
    /// The iLQR keys of these settings (the defaults of a preset's `[ilqr]` table).
    pub fn ilqr_values(&self) -> crate::planners::ilqr_keys::IlqrValues {
        crate::planners::ilqr_keys::IlqrValues {
            n: self.n,
            max_iter: self.max_iter,
            break_cost_redu: self.break_cost_redu,
            regu_init: self.regu_init,
            line_search: self.line_search,
            derivatives: self.derivatives,
            value_update: self.value_update,
            bounded: self.bounded,
            init_seed: self.init_seed,
            n_x: self.n_x,
            scheme: self.scheme,
            weights: self.weights,
        }
    }

    /// The reference benchmark's MPC: dt 0.02, N 50, 1 iteration, break 0.1, sCu 30, sCp 10,
    /// sCv 1, sCen 1, fCp 10, fCv 1, fCen 80, RK4, n_x 2, reference derivatives, full steps.
    pub fn reference_benchmark() -> Self {
        Self {
            dt_s: 0.02,
            n: 50,
            max_iter: 1,
            break_cost_redu: 0.1,
            regu_init: 100.0,
            warmup_iter: 500,
            n_x: 2,
            scheme: Scheme::Rk4,
            weights: CostWeights { s_cu: 30.0, s_cp: 10.0, s_cv: 1.0, s_cen: 1.0, f_cp: 10.0, f_cv: 1.0, f_cen: 80.0 },
            line_search: false,
            derivatives: Derivatives::Reference,
            value_update: ValueUpdate::Exact,
            init_seed: None,
            bounded: true,
        }
    }
}

#[derive(Debug, Clone)]
enum Solver {
    Two(Box<Ilqr<2, RefPendulum2>>),
    Three(Box<Ilqr<3, RefPendulum3>>),
}

/// The iLQR-MPC controller.
#[derive(Debug, Clone)]
pub struct IlqrMpc {
    settings: IlqrMpcSettings,
    limit: TorqueLimit,
    solver: Solver,
    goal: State,
}

impl IlqrMpc {
    /// An MPC for the model `params`; `limit` bounds the planned controls and the output.
    pub fn new(params: &PendulumParams, limit: TorqueLimit, s: IlqrMpcSettings) -> Result<Self, PlanError> {
        let ilqr = IlqrSettings {
            n: s.n,
            max_iter: s.max_iter,
            break_cost_redu: s.break_cost_redu,
            regu_init: s.regu_init,
            line_search: s.line_search,
            derivatives: s.derivatives,
            init_torque_nm: 1e-4,
            value_update: s.value_update,
            bounded: s.bounded,
            init_seed: s.init_seed,
        };
        let plan_limit = if s.bounded { limit } else { TorqueLimit::NONE };
        let solver = match s.n_x {
            2 => Solver::Two(Box::new(Ilqr::new(
                RefPendulum2::new(params, s.scheme, s.dt_s, s.weights),
                ilqr,
                &State::DOWN,
                plan_limit,
            )?)),
            3 => Solver::Three(Box::new(Ilqr::new(
                RefPendulum3::new(params, s.scheme, s.dt_s, s.weights),
                ilqr,
                &State::DOWN,
                plan_limit,
            )?)),
            n => {
                return Err(PlanError::BadSetting {
                    field: "n_x",
                    value: n.to_string(),
                    reason: "is not 2 or 3".into(),
                });
            }
        };
        Ok(Self { settings: s, limit, solver, goal: State::UPRIGHT })
    }

    /// The planned controls of the current horizon.
    pub fn controls(&self) -> &[f64] {
        match &self.solver {
            Solver::Two(s) => s.controls(),
            Solver::Three(s) => s.controls(),
        }
    }

    /// One MPC update from state `x` (no allocation); returns the first control.
    pub fn update(&mut self, x: &State) -> Result<f64, PlanError> {
        let (max_iter, brk) = (self.settings.max_iter, self.settings.break_cost_redu);
        match &mut self.solver {
            Solver::Two(s) => tick(s, &State::new(x.theta_rad.rem_euclid(TAU), x.omega_rad_s), max_iter, brk),
            Solver::Three(s) => tick(s, x, max_iter, brk),
        }
    }
}

fn tick<const NX: usize, F: Formulation<NX>>(
    s: &mut Ilqr<NX, F>,
    x: &State,
    max_iter: usize,
    brk: f64,
) -> Result<f64, PlanError> {
    s.set_start(x);
    s.shift();
    s.reset_regularization();
    for it in 1..=max_iter {
        if s.iterate(it)?.expected <= brk {
            break;
        }
    }
    Ok(s.controls().first().copied().unwrap_or(0.0))
}

fn warm_up<const NX: usize, F: Formulation<NX>>(s: &mut Ilqr<NX, F>, x0: &State, iters: usize) {
    s.set_start(x0);
    s.restart_controls();
    s.reset_regularization();
    for it in 1..=iters {
        match s.iterate(it) {
            Ok(step) if step.expected > 1e-6 => {}
            _ => break,
        }
    }
}

impl Controller for IlqrMpc {
    fn name(&self) -> &'static str {
        "ilqr_mpc"
    }
    fn reset(&mut self, x0: &State) {
        let iters = self.settings.warmup_iter;
        match &mut self.solver {
            Solver::Two(s) => warm_up(s, &State::new(x0.theta_rad.rem_euclid(TAU), x0.omega_rad_s), iters),
            Solver::Three(s) => warm_up(s, x0, iters),
        }
    }
    fn set_goal(&mut self, goal: &State) {
        self.goal = *goal;
        match &mut self.solver {
            Solver::Two(s) => s.problem.set_goal(goal),
            Solver::Three(s) => s.problem.set_goal(goal),
        }
    }
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let u = self
            .update(&State::new(m.pos_rad, m.vel_rad_s))
            .map_err(|_| ControlError::Failed { controller: "ilqr_mpc", reason: "the iLQR iterate diverged" })?;
        Ok(Output::torque(self.limit.clamp(finite_torque("ilqr_mpc", u)?)))
    }
}
