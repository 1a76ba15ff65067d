//! The controller interface (reference `AbstractController`, `docs/reference.md#controller-interface`).
//!
//! A controller maps a measurement (position, velocity, torque, time) to a desired position,
//! desired velocity and torque. `None` for position/velocity means pure torque control (the
//! motor-side kp/kd are zeroed); `None` for the torque means "no output, let another
//! controller act" (the reference LQR outside its torque limit). An `Err` means "go safe".

use crate::plant::State;
use thiserror::Error;

/// What a controller sees each tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Measured angle, rad.
    pub pos_rad: f64,
    /// Measured (possibly filtered) velocity, rad/s.
    pub vel_rad_s: f64,
    /// Measured torque, N·m.
    pub torque_nm: f64,
    /// Session time, s.
    pub time_s: f64,
}

impl Measurement {
    /// A measurement of state `x` at time `time_s` with zero measured torque.
    pub fn of_state(x: &State, time_s: f64) -> Self {
        Self { pos_rad: x.theta_rad, vel_rad_s: x.omega_rad_s, torque_nm: 0.0, time_s }
    }
}

/// What a controller asks for.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Output {
    /// Desired position for the motor's PD term, rad (`None`: kp is zeroed).
    pub pos_rad: Option<f64>,
    /// Desired velocity for the motor's PD term, rad/s (`None`: kd is zeroed).
    pub vel_rad_s: Option<f64>,
    /// Feed-forward torque, N·m (`None`: no output, another controller may act).
    pub torque_nm: Option<f64>,
}

impl Output {
    /// Pure torque control.
    #[inline]
    pub const fn torque(torque_nm: f64) -> Self {
        Self { pos_rad: None, vel_rad_s: None, torque_nm: Some(torque_nm) }
    }

    /// No output at all.
    pub const NONE: Output = Output { pos_rad: None, vel_rad_s: None, torque_nm: None };
}

/// Why a controller could not produce an output. Every variant means "go safe".
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// The controller computed a non-finite torque.
    #[error("controller '{controller}' produced a non-finite torque ({value})")]
    NonFinite {
        /// Controller name.
        controller: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The measurement itself was not finite.
    #[error("non-finite measurement (pos {pos_rad}, vel {vel_rad_s})")]
    BadMeasurement {
        /// Measured position.
        pos_rad: f64,
        /// Measured velocity.
        vel_rad_s: f64,
    },
    /// An operator input the controller needs is gone (a gamepad unplugged) or asked to stop.
    #[error("controller '{controller}': {reason}")]
    InputLost {
        /// Controller name.
        controller: &'static str,
        /// What happened, naming the device.
        reason: String,
    },
    /// The controller failed for a reason of its own.
    #[error("controller '{controller}' failed: {reason}")]
    Failed {
        /// Controller name.
        controller: &'static str,
        /// Why.
        reason: &'static str,
    },
}

/// An ellipse {x̄ᵀSx̄ ≤ ρ} around the top, x̄ = [wrap(θ − π), θ̇]: the region of attraction a
/// controller's hand-over relies on (`pendulum roa`, docs/roa.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoaEllipse {
    /// S, row-major.
    pub s: [f64; 4],
    /// The level ρ (after any safety factor).
    pub rho: f64,
}

impl RoaEllipse {
    /// V = x̄ᵀSx̄ at (θ, θ̇).
    #[inline]
    pub fn level(&self, theta_rad: f64, omega_rad_s: f64) -> f64 {
        let (d, v) = (crate::plant::wrap_pi(theta_rad - std::f64::consts::PI), omega_rad_s);
        self.s[0] * d * d + (self.s[1] + self.s[2]) * d * v + self.s[3] * v * v
    }

    /// V ≤ ρ at (θ, θ̇).
    #[inline]
    pub fn contains(&self, theta_rad: f64, omega_rad_s: f64) -> bool {
        self.level(theta_rad, omega_rad_s) <= self.rho
    }

    /// `n` points (θ, θ̇) of the boundary V = ρ, θ around π (not wrapped), closed.
    pub fn boundary(&self, n: usize) -> Vec<(f64, f64)> {
        (0..=n)
            .map(|k| {
                let phi = std::f64::consts::TAU * k as f64 / n.max(1) as f64;
                let (c, s) = (phi.cos(), phi.sin());
                let q = self.s[0] * c * c + (self.s[1] + self.s[2]) * c * s + self.s[3] * s * s;
                let r = if q > 0.0 { (self.rho / q).sqrt() } else { 0.0 };
                (std::f64::consts::PI + r * c, r * s)
            })
            .collect()
    }
}

/// A TVLQR's funnel as the console draws it: at each knot the nominal state x₀ and the ellipse
/// {x̄ᵀSx̄ ≤ ρ}, x̄ = x − x₀ (`pendulum funnel`, docs/funnels.md).
#[derive(Debug, Clone, PartialEq)]
pub struct FunnelTrack {
    /// Nominal (θ, θ̇) per knot.
    pub x0: Vec<(f64, f64)>,
    /// S per knot, row-major.
    pub s: Vec<[f64; 4]>,
    /// ρ per knot.
    pub rho: Vec<f64>,
}

impl FunnelTrack {
    /// The knot whose nominal state is nearest (θ, θ̇) (θ̇ scaled by 0.1 s), if any.
    pub fn nearest_knot(&self, theta_rad: f64, omega_rad_s: f64) -> Option<usize> {
        let d = |(a, b): (f64, f64)| (a - theta_rad).powi(2) + (0.1 * (b - omega_rad_s)).powi(2);
        (0..self.x0.len()).min_by(|&i, &j| d(self.x0[i]).total_cmp(&d(self.x0[j])))
    }

    /// V/ρ at knot k for the state (θ, θ̇) (x̄ a plain difference, as the funnel's).
    pub fn level_ratio(&self, k: usize, theta_rad: f64, omega_rad_s: f64) -> f64 {
        let (d, v) = (theta_rad - self.x0[k].0, omega_rad_s - self.x0[k].1);
        let s = self.s[k];
        (s[0] * d * d + (s[1] + s[2]) * d * v + s[3] * v * v) / self.rho[k]
    }

    /// The ellipse at knot k as `n` boundary points (θ, θ̇), closed.
    pub fn boundary(&self, k: usize, n: usize) -> Vec<(f64, f64)> {
        let e = RoaEllipse { s: self.s[k], rho: self.rho[k] };
        let (c0, c1) = self.x0[k];
        e.boundary(n).into_iter().map(|(a, b)| (a - std::f64::consts::PI + c0, b + c1)).collect()
    }
}

/// One control law. Implementations must not block, allocate or log in [`Controller::control`].
pub trait Controller: Send {
    /// Short name, e.g. `lqr`.
    fn name(&self) -> &'static str;
    /// Reset internal state (counters, integrators) for a run starting at `x0`.
    fn reset(&mut self, x0: &State);
    /// Set the goal state (most controllers: the upright [π, 0]).
    fn set_goal(&mut self, goal: &State);
    /// One tick.
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError>;
    /// Name of the law currently acting (differs from `name` for combined controllers).
    fn active(&self) -> &'static str {
        self.name()
    }
    /// The region-of-attraction ellipse a hand-over of this controller waits for, if any.
    fn roa(&self) -> Option<RoaEllipse> {
        None
    }
    /// The funnel attached to this controller (a TVLQR preset's `funnel`), if any.
    fn funnel(&self) -> Option<std::sync::Arc<FunnelTrack>> {
        None
    }
    /// The gamepad this controller reads, if any (the console shows its state).
    fn gamepad(&self) -> Option<std::sync::Arc<crate::input::GamepadShared>> {
        None
    }
}

/// Reject non-finite measurements before a law sees them.
#[inline]
pub fn check_measurement(m: &Measurement) -> Result<(), ControlError> {
    if m.pos_rad.is_finite() && m.vel_rad_s.is_finite() {
        Ok(())
    } else {
        Err(ControlError::BadMeasurement { pos_rad: m.pos_rad, vel_rad_s: m.vel_rad_s })
    }
}

/// Turn a computed torque into an output, rejecting NaN/inf.
#[inline]
pub fn finite_torque(controller: &'static str, torque_nm: f64) -> Result<f64, ControlError> {
    if torque_nm.is_finite() { Ok(torque_nm) } else { Err(ControlError::NonFinite { controller, value: torque_nm }) }
}

/// The zero-torque controller (`none`): a free pendulum.
#[derive(Debug, Clone, Default)]
pub struct ZeroTorque;

impl Controller for ZeroTorque {
    fn name(&self) -> &'static str {
        "none"
    }
    fn reset(&mut self, _x0: &State) {}
    fn set_goal(&mut self, _goal: &State) {}
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        Ok(Output::torque(0.0))
    }
}
