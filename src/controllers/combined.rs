//! A generic combined controller (reference `CombinedController`, `docs/reference.md#combined-controller`):
//! controller A acts until a condition holds, then B; optionally back to A when another condition holds.
//! Switching rules are data ([`Condition`]), chosen in the preset file.
//!
//! ```text
//! each call:  if A active and to_b(m):          B becomes active
//!             if B active and to_a(m) (if any): A becomes active
//!             output of the active controller   (the inactive one is also run if compute_both)
//! ```

use super::traits::{ControlError, Controller, Measurement, Output, RoaEllipse, check_measurement};
use crate::plant::{State, wrap_pi};

/// A switching condition on the measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Condition {
    /// |wrap(θ − θ*)| < pos_tol and |θ̇ − θ̇*| < vel_tol.
    Near {
        /// Target state.
        state: State,
        /// rad
        pos_tol_rad: f64,
        /// rad/s
        vel_tol_rad_s: f64,
    },
    /// The negation of `Near`.
    Far {
        /// Target state.
        state: State,
        /// rad
        pos_tol_rad: f64,
        /// rad/s
        vel_tol_rad_s: f64,
    },
    /// Session time ≥ `time_s`.
    After {
        /// s
        time_s: f64,
    },
    /// Inside the LQR's region of attraction: x̄ᵀ·S·x̄ ≤ ρ with x̄ = [wrap(θ − π), θ̇]
    /// (`pendulum roa` estimates ρ; the preset gives it with its safety factor applied). `S` is
    /// the second part's LQR cost-to-go, filled in when the preset is built (`None`: not yet —
    /// never holds).
    InsideRoa {
        /// The level ρ after the safety factor.
        rho: f64,
        /// S row-major.
        s: Option<[f64; 4]>,
    },
}

impl Condition {
    /// Does the condition hold for this measurement?
    #[inline]
    pub fn holds(&self, m: &Measurement) -> bool {
        let near = |s: &State, p: f64, v: f64| {
            wrap_pi(m.pos_rad - s.theta_rad).abs() < p && (m.vel_rad_s - s.omega_rad_s).abs() < v
        };
        match self {
            Condition::Near { state, pos_tol_rad, vel_tol_rad_s } => near(state, *pos_tol_rad, *vel_tol_rad_s),
            Condition::Far { state, pos_tol_rad, vel_tol_rad_s } => !near(state, *pos_tol_rad, *vel_tol_rad_s),
            Condition::After { time_s } => m.time_s >= *time_s,
            Condition::InsideRoa { rho, s } => {
                s.is_some_and(|s| RoaEllipse { s, rho: *rho }.contains(m.pos_rad, m.vel_rad_s))
            }
        }
    }
}

/// A then B (then maybe A again).
pub struct Combined {
    a: Box<dyn Controller>,
    b: Box<dyn Controller>,
    to_b: Condition,
    to_a: Option<Condition>,
    compute_both: bool,
    b_active: bool,
    switches: u32,
}

impl Combined {
    /// Build from two controllers and the rules.
    pub fn new(
        a: Box<dyn Controller>,
        b: Box<dyn Controller>,
        to_b: Condition,
        to_a: Option<Condition>,
        compute_both: bool,
    ) -> Self {
        Self { a, b, to_b, to_a, compute_both, b_active: false, switches: 0 }
    }

    /// How many switches happened since reset.
    pub fn switches(&self) -> u32 {
        self.switches
    }
}

impl Controller for Combined {
    fn name(&self) -> &'static str {
        "combined"
    }
    fn reset(&mut self, x0: &State) {
        self.a.reset(x0);
        self.b.reset(x0);
        self.b_active = false;
        self.switches = 0;
    }
    fn set_goal(&mut self, goal: &State) {
        self.a.set_goal(goal);
        self.b.set_goal(goal);
    }
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let switch = if self.b_active { self.to_a.is_some_and(|c| c.holds(m)) } else { self.to_b.holds(m) };
        if switch {
            self.b_active = !self.b_active;
            self.switches += 1;
        }
        let (active, inactive) = if self.b_active { (&mut self.b, &mut self.a) } else { (&mut self.a, &mut self.b) };
        if self.compute_both {
            inactive.control(m)?;
        }
        active.control(m)
    }
    fn active(&self) -> &'static str {
        if self.b_active { self.b.active() } else { self.a.active() }
    }
    fn funnel(&self) -> Option<std::sync::Arc<super::traits::FunnelTrack>> {
        self.a.funnel().or_else(|| self.b.funnel())
    }
    fn roa(&self) -> Option<RoaEllipse> {
        match self.to_b {
            Condition::InsideRoa { rho, s: Some(s) } => Some(RoaEllipse { s, rho }),
            _ => self.a.roa().or_else(|| self.b.roa()),
        }
    }
}
