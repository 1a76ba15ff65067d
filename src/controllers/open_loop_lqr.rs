//! Open loop with LQR stabilisation (reference `OpenLoopAndLQRController`, `docs/reference.md#open-loop-and-lqr`):
//! every call evaluates the LQR first; if it has an output it acts, otherwise the open-loop
//! controller is called (its row counter advances only when it is called). Unlike the
//! reference, `set_goal` reaches the inner LQR (the reference's is a no-op, so its LQR has
//! no gain unless set by hand).

use super::lqr::Lqr;
use super::open_loop::OpenLoop;
use super::traits::{ControlError, Controller, Measurement, Output, check_measurement};
use crate::plant::State;

/// Open loop until the LQR can act.
#[derive(Debug, Clone)]
pub struct OpenLoopLqr {
    open_loop: OpenLoop,
    lqr: Lqr,
    lqr_active: bool,
}

impl OpenLoopLqr {
    /// Combine the two.
    pub fn new(open_loop: OpenLoop, lqr: Lqr) -> Self {
        Self { open_loop, lqr, lqr_active: false }
    }
}

impl Controller for OpenLoopLqr {
    fn name(&self) -> &'static str {
        "open_loop_lqr"
    }
    fn reset(&mut self, x0: &State) {
        self.open_loop.reset(x0);
        self.lqr_active = false;
    }
    fn set_goal(&mut self, goal: &State) {
        self.lqr.set_goal(goal);
    }
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let out = self.lqr.control(m)?;
        self.lqr_active = out.torque_nm.is_some();
        if self.lqr_active { Ok(out) } else { self.open_loop.control(m) }
    }
    fn active(&self) -> &'static str {
        if self.lqr_active { "lqr" } else { "open_loop" }
    }
}
