//! Background planning for the console: `g` plans a swing-up with a planner preset on the
//! profile's plant in a blocking worker (never on the UI task or the control thread),
//! reports each iteration, checks the plan against the profile's torque and velocity limits,
//! and offers it as a TVLQR controller (`plan:<preset>`) in the controller list. A plan
//! outside the limits is refused: it is never offered to the motor.

use crate::config::Profile;
use crate::controllers::Controller;
use crate::controllers::tvlqr::{Tvlqr, TvlqrWeights};
use crate::planners::preset::{PlanPreset, resolve_plan_preset};
use crate::traj::Trajectory;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

/// Messages from a planning job.
#[derive(Debug)]
pub enum PlanMsg {
    /// Iteration `n` finished with this cost.
    Progress(usize, f64),
    /// The job ended: a trajectory within the limits, or why not.
    Done(Result<Arc<Trajectory>, String>),
}

/// Start planning `preset` for `profile` in a blocking worker thread of `rt`.
pub fn start(rt: &tokio::runtime::Handle, preset: &str, profile: &Profile) -> Receiver<PlanMsg> {
    let (tx, rx) = channel();
    let (preset, profile) = (preset.to_string(), profile.clone());
    rt.spawn_blocking(move || {
        let result = plan(&preset, &profile, &tx);
        let _ = tx.send(PlanMsg::Done(result));
    });
    rx
}

fn plan(preset: &str, profile: &Profile, tx: &Sender<PlanMsg>) -> Result<Arc<Trajectory>, String> {
    let path = resolve_plan_preset(preset)?;
    let preset = PlanPreset::load(&path, &[]).map_err(|e| e.to_string())?;
    let mut progress = |r: &crate::planners::IterRecord| {
        let _ = tx.send(PlanMsg::Progress(r.iteration, r.cost));
    };
    let checked = crate::session::plan_within_limits(&preset, profile, &mut progress).map_err(|e| e.to_string())?;
    match checked.refusal() {
        Some(why) => Err(why),
        None => Ok(Arc::new(checked.plan.trajectory)),
    }
}

/// A TVLQR controller following a planned trajectory (Q diag(10, 1), R 2, Q_f from the LQR).
pub fn tvlqr_along(profile: &Profile, traj: Arc<Trajectory>) -> Result<Box<dyn Controller>, String> {
    let w = TvlqrWeights { q_diag: [10.0, 1.0], r: 2.0, qf_diag: None };
    let mut c = Tvlqr::new(profile.pendulum, profile.torque_limit, traj, w).map_err(|e| e.to_string())?;
    c.set_goal(&crate::plant::State::UPRIGHT);
    Ok(Box::new(c))
}
