//! placeholder
use super::model::Scheme;
use super::{IterRecord, Plan, PlanError, PlanProblem, Planner};

/// Box-FDDP settings (preset keys in `docs/planners.md`; defaults are Crocoddyl's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FddpSettings {
    /// Number of steps (controls); N + 1 knots.
    pub n: usize,
    /// Step, s.
    pub dt_s: f64,
    /// Discretisation (Crocoddyl's Euler is semi-implicit).
    pub scheme: Scheme,
    /// Running weight of the position residual (cost ½·w·r²·dt).
    pub running_cost_pos: f64,
    /// Running weight of the velocity residual.
    pub running_cost_vel: f64,
    /// Running weight of the torque (½·w·u²·dt).
    pub running_cost_torque: f64,
    /// Final weight of the position residual (½·w·r²).
    pub final_cost_pos: f64,
    /// Final weight of the velocity residual.
    pub final_cost_vel: f64,
    /// Iteration cap.
    pub max_iter: usize,
    /// Stop when Σ|Q_u|² is below this (and the trajectory is feasible).
    pub stop_tolerance: f64,
}

impl Default for FddpSettings {
    fn default() -> Self {
        Self {
            n: 150,
            dt_s: 0.04,
            scheme: Scheme::SemiImplicitEuler,
            running_cost_pos: 1e-5,
            running_cost_vel: 1e-5,
            running_cost_torque: 1e-4,
            final_cost_pos: 1e10,
            final_cost_vel: 1e10,
            max_iter: 100,
            stop_tolerance: 1e-9,
        }
    }
}

/// The Box-FDDP planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FddpPlanner {
    /// Plant, start and goal.
    pub problem: PlanProblem,
    /// Settings.
    pub settings: FddpSettings,
}

impl Planner for FddpPlanner {
    fn name(&self) -> &'static str {
        "fddp"
    }
    fn plan(&mut self, _progress: &mut dyn FnMut(&IterRecord)) -> Result<Plan, PlanError> {
        Err(PlanError::Infeasible { planner: "fddp", iterations: 0, violation: f64::NAN })
    }
}
