//! Plan within the profile's limits: run a planner preset on the profile's plant and check
//! the result against the profile's torque and velocity limits. A plan outside them is never
//! offered to the motor (`pendulum plan` does not write it, the console does not list it).

use crate::config::Profile;
use crate::planners::preset::PlanPreset;
use crate::planners::{IterRecord, LimitCheck, Plan, check_limits};
use std::time::Instant;

/// A finished plan, its limit check and how long the solve took.
pub struct CheckedPlan {
    /// The plan.
    pub plan: Plan,
    /// The profile's limits against the plan.
    pub limits: LimitCheck,
    /// Wall time of the solve, s.
    pub solve_time_s: f64,
}

impl CheckedPlan {
    /// Why the plan must not be used, or `None` when it is within the limits.
    pub fn refusal(&self) -> Option<String> {
        let l = &self.limits;
        (!l.within_limits).then(|| {
            format!(
                "the plan is outside the profile's limits (max |τ| {:.4} N·m of {}, max |θ̇| {:.3} rad/s of {}): refused",
                l.max_abs_torque_nm, l.torque_limit_nm, l.max_abs_vel_rad_s, l.velocity_limit_rad_s
            )
        })
    }
}

/// Why no plan came out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanFailure {
    /// The preset does not fit the profile (e.g. a torque limit above the profile's).
    #[error("{0}")]
    Preset(String),
    /// The solver failed.
    #[error("{0}")]
    Solve(String),
}

/// Plan `preset` on `profile`'s plant, reporting each iteration to `progress`.
pub fn plan_within_limits(
    preset: &PlanPreset,
    profile: &Profile,
    progress: &mut dyn FnMut(&IterRecord),
) -> Result<CheckedPlan, PlanFailure> {
    let mut planner =
        preset.planner(&profile.pendulum, profile.torque_limit).map_err(|e| PlanFailure::Preset(e.to_string()))?;
    let started = Instant::now();
    let plan = planner.plan(progress).map_err(|e| PlanFailure::Solve(e.to_string()))?;
    let solve_time_s = started.elapsed().as_secs_f64();
    let limits = check_limits(&plan.trajectory, profile.torque_limit.nm(), profile.safety.max_velocity_rad_s);
    Ok(CheckedPlan { plan, limits, solve_time_s })
}
