//! Open-loop playback (reference `OpenLoopController`, `docs/reference.md#open-loop`).
//!
//! ```text
//! while the trajectory lasts:  (pos, vel, τ) = desired point   (motor-side PD may act)
//! afterwards:                  (None, None, 0)
//! ```
//! Default indexing is by time ([`Playback::Time`]); `playback = "rows"` counts calls like the
//! reference.

use super::playback::{Follower, Playback};
use super::traits::{ControlError, Controller, Measurement, Output, check_measurement};
use crate::plant::State;
use crate::traj::Trajectory;
use std::sync::Arc;

/// The open-loop controller.
#[derive(Debug, Clone)]
pub struct OpenLoop {
    follower: Follower,
}

impl OpenLoop {
    /// Play `traj` back.
    pub fn new(traj: Arc<Trajectory>, playback: Playback) -> Self {
        Self { follower: Follower::new(traj, playback) }
    }
}

impl Controller for OpenLoop {
    fn name(&self) -> &'static str {
        "open_loop"
    }
    fn reset(&mut self, _x0: &State) {
        self.follower.reset();
    }
    fn set_goal(&mut self, _goal: &State) {}
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        Ok(match self.follower.next(m.time_s) {
            Some((p, _)) => {
                Output { pos_rad: Some(p.pos_rad), vel_rad_s: Some(p.vel_rad_s), torque_nm: Some(p.torque_nm) }
            }
            None => Output::torque(0.0),
        })
    }
}
