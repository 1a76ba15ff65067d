//! Trajectory optimisation (`docs/reference.md#planners`): the [`Planner`] trait and one algorithm per file.
//!
//! | kind | file | method |
//! |---|---|---|
//! | `ilqr` | [`ilqr`] | iterative LQR (reference costs, 2- or 3-state), box-constrained controls, line search |
//! | `dircol` | [`dircol`] + [`sqp`] | Hermite–Simpson direct collocation solved by SQP (clarabel QPs, ℓ₁ merit) |
//! | `fddp` | [`fddp`] | Box-FDDP (Mastalli et al. 2020), feasibility-driven DDP with control bounds |
//!
//! Every plan respects the torque limit by construction (bounds inside the optimiser, never a
//! clip applied afterwards) and is checked again by [`check::check_limits`] before anyone may
//! follow it. Presets (`planners/*.toml`) are read by [`preset`]; `pendulum plan` runs them.

pub mod boxqp;
pub mod check;
pub mod cost;
pub mod dircol;
pub mod fddp;
pub mod ilqr;
pub mod ilqr_keys;
pub mod kkt;
pub mod model;
pub mod nlp;
pub mod preset;
pub mod qpstep;
pub mod sqp;

use crate::actuator::TorqueLimit;
use crate::plant::{PendulumParams, State};
use crate::traj::{TrajError, Trajectory};
use thiserror::Error;

pub use check::{LimitCheck, check_limits, replay_open_loop};

/// Start, goal and plant of a planning problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanProblem {
    /// The plant model.
    pub params: PendulumParams,
    /// The bound on every control (the profile's limit, or a preset's lower one).
    pub torque_limit: TorqueLimit,
    /// Start state.
    pub start: State,
    /// Goal state.
    pub goal: State,
}

impl PlanProblem {
    /// The swing-up [0, 0] → [π, 0] of `params` with controls within `torque_limit`.
    pub fn swing_up(params: PendulumParams, torque_limit: TorqueLimit) -> Self {
        Self { params, torque_limit, start: State::DOWN, goal: State::UPRIGHT }
    }

    /// The control bound, N·m.
    pub fn torque_limit_nm(&self) -> f64 {
        self.torque_limit.nm()
    }
}

/// What one iteration did (the reference's cost, regulariser and reduction traces).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IterRecord {
    /// 1-based iteration number.
    pub iteration: usize,
    /// Cost after the iteration (the previous cost if the step was rejected).
    pub cost: f64,
    /// Regulariser after the iteration (0 for methods without one).
    pub regularization: f64,
    /// Actual cost reduction of the trial step (≤ 0: rejected).
    pub reduction: f64,
    /// Actual / expected reduction (0 when rejected).
    pub reduction_ratio: f64,
    /// Accepted step length (0: rejected).
    pub step: f64,
    /// Constraint violation or dynamic gaps (∞-norm) after the iteration.
    pub infeasibility: f64,
}

/// How the solve ended.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveInfo {
    /// Planner kind.
    pub planner: &'static str,
    /// Human-readable status, e.g. "converged: expected reduction 3e-7 ≤ 1e-6".
    pub status: String,
    /// Nominal knot step of the plan, s.
    pub dt_s: f64,
}

/// A planned trajectory with its solve history.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The trajectory in the reference CSV layout (time, pos, vel, torque).
    pub trajectory: Trajectory,
    /// Final cost.
    pub cost: f64,
    /// One record per iteration.
    pub trace: Vec<IterRecord>,
    /// Iterations run.
    pub iterations: usize,
    /// True when the method's stopping test was met (not just the iteration cap).
    pub converged: bool,
    /// How it ended.
    pub info: SolveInfo,
}

impl Plan {
    /// The cost trace (initial cost not included).
    pub fn cost_trace(&self) -> Vec<f64> {
        self.trace.iter().map(|r| r.cost).collect()
    }
    /// The regulariser trace.
    pub fn regularization_trace(&self) -> Vec<f64> {
        self.trace.iter().map(|r| r.regularization).collect()
    }
    /// The reduction trace.
    pub fn reduction_trace(&self) -> Vec<f64> {
        self.trace.iter().map(|r| r.reduction).collect()
    }
}

/// Why planning failed.
#[derive(Debug, Error)]
pub enum PlanError {
    /// A setting is outside its accepted range.
    #[error("'{field}' = {value} {reason}")]
    BadSetting {
        /// Setting name (as in the presets).
        field: &'static str,
        /// The value.
        value: String,
        /// Why, with the accepted range.
        reason: String,
    },
    /// The iterates became non-finite.
    #[error("{planner}: diverged at iteration {iteration} (non-finite {what})")]
    Diverged {
        /// Planner kind.
        planner: &'static str,
        /// Iteration.
        iteration: usize,
        /// What became non-finite.
        what: &'static str,
    },
    /// The QP subproblem could not be solved.
    #[error("dircol: QP subproblem failed at SQP iteration {iteration}: {status}")]
    Qp {
        /// SQP iteration.
        iteration: usize,
        /// Solver status.
        status: String,
    },
    /// No feasible solution was found.
    #[error("{planner}: no feasible solution after {iterations} iterations (constraint violation {violation:.3e})")]
    Infeasible {
        /// Planner kind.
        planner: &'static str,
        /// Iterations run.
        iterations: usize,
        /// Final ∞-norm of the constraint violation.
        violation: f64,
    },
    /// The result is not a valid trajectory.
    #[error("the planned trajectory is invalid: {0}")]
    Trajectory(#[from] TrajError),
}

/// A trajectory optimiser.
pub trait Planner {
    /// The kind name (`ilqr`, `dircol`, `fddp`).
    fn name(&self) -> &'static str;
    /// Solve; `progress` is called after every iteration.
    fn plan(&mut self, progress: &mut dyn FnMut(&IterRecord)) -> Result<Plan, PlanError>;
}

/// Check that a setting is finite and within `[lo, hi]`.
pub(crate) fn check_range(field: &'static str, v: f64, lo: f64, hi: f64) -> Result<(), PlanError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(PlanError::BadSetting {
            field,
            value: v.to_string(),
            reason: format!(
                "is out of range (accepted: {})",
                crate::config::check::range_text(
                    crate::config::check::Bound::Closed(lo),
                    crate::config::check::Bound::Closed(hi),
                    ""
                )
            ),
        })
    }
}

/// Build the reference CSV layout from knot states and controls (`states.len() = controls.len() + 1`):
/// time k·dt, and the last control repeated on the final row (the reference writes 0 there).
pub(crate) fn knots_to_trajectory(states: &[State], controls: &[f64], dt_s: f64) -> Result<Trajectory, TrajError> {
    let n = states.len();
    let time = (0..n).map(|k| k as f64 * dt_s).collect();
    let mut torque: Vec<f64> = controls.to_vec();
    torque.push(controls.last().copied().unwrap_or(0.0));
    torque.truncate(n);
    Trajectory::new(time, unwrap_angles(states), states.iter().map(|s| s.omega_rad_s).collect(), torque)
}

/// Angles made continuous (the 3-state form decodes into (−π, π]).
fn unwrap_angles(states: &[State]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(states.len());
    for s in states {
        let th = match out.last() {
            Some(&prev) => prev + crate::plant::wrap_pi(s.theta_rad - prev),
            None => s.theta_rad,
        };
        out.push(th);
    }
    out
}
