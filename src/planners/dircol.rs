//! placeholder
use super::{IterRecord, Plan, PlanError, PlanProblem, Planner};

/// Direct-collocation settings (preset keys in `docs/planners.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DircolSettings {
    /// Number of knots N.
    pub n: usize,
    /// Lower bound of the (equal) time step h, s.
    pub min_dt_s: f64,
    /// Upper bound of h, s.
    pub max_dt_s: f64,
    /// Running cost weight of u².
    pub control_cost: f64,
    /// Running cost weight of (θ − θg)².
    pub pos_cost: f64,
    /// Running cost weight of (θ̇ − θ̇g)².
    pub vel_cost: f64,
    /// Final cost weight of (θ − θg)².
    pub pos_cost_final: f64,
    /// Final cost weight of (θ̇ − θ̇g)².
    pub vel_cost_final: f64,
    /// SQP iteration cap.
    pub max_iter: usize,
    /// Convergence tolerance (KKT and constraint violation).
    pub tolerance: f64,
    /// Sampling step of the output trajectory, s.
    pub output_dt_s: f64,
}

impl Default for DircolSettings {
    fn default() -> Self {
        Self {
            n: 21,
            min_dt_s: 0.01,
            max_dt_s: 0.5,
            control_cost: 1.0,
            pos_cost: 1.0,
            vel_cost: 1.0,
            pos_cost_final: 1.0,
            vel_cost_final: 1.0,
            max_iter: 200,
            tolerance: 1e-8,
            output_dt_s: 0.01,
        }
    }
}

/// The direct-collocation planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DircolPlanner {
    /// Plant, start and goal.
    pub problem: PlanProblem,
    /// Settings.
    pub settings: DircolSettings,
}

impl Planner for DircolPlanner {
    fn name(&self) -> &'static str {
        "dircol"
    }
    fn plan(&mut self, _progress: &mut dyn FnMut(&IterRecord)) -> Result<Plan, PlanError> {
        Err(PlanError::Infeasible { planner: "dircol", iterations: 0, violation: f64::NAN })
    }
}
