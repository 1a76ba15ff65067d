//! The shadow model: the profile's pendulum driven by the MIT law of the firmware
//! (`hardware::firmware`, the same law the simulated motor and the emulator apply), integrated
//! alongside the session with the commands actually sent, to tell the operator when the real
//! pendulum stops matching its profile.
//!
//! ```text
//! every window of W ticks:  x̂ ← x_measured (resync)
//! each tick k:              x̂ ← step(x̂, command in force over [k−1, k], period)
//!                           r_k = wrap(θ_k − θ̂_k)                     (the residual, rad)
//! at the window's end:      push |r|;  RMS = √(mean of the last 8 window-end residuals)
//!                           RMS > safety.shadow_warn_rad → a shadow_warning event (once,
//!                           re-armed when it falls below half the bound)
//! ```
//!
//! One step per tick is compared over a window rather than tick by tick: a 20 % mass error
//! changes the torque's acceleration by ≈ 2 rad/s² during a swing-up, ≈ 10⁻⁴ rad/s per tick
//! — below the MIT velocity step — but ≈ 0.07 rad of angle over 0.25 s, far above the
//! quantisation's drift (≈ 0.005 rad). A missed reply resyncs. Allocation free.

use crate::actuator::MotorCommand;
use crate::hardware::firmware::Firmware;
use crate::plant::{PendulumParams, Scheme, State, wrap_pi};

/// Window-end residuals in the RMS.
pub const SHADOW_WINDOWS: usize = 8;

/// The shadow model's state.
#[derive(Debug, Clone)]
pub struct Shadow {
    firmware: Firmware,
    period_s: f64,
    window_ticks: u32,
    warn_rad: f64,
    x_hat: Option<State>,
    in_window: u32,
    residual_rad: f64,
    ends: [f64; SHADOW_WINDOWS],
    n_ends: usize,
    next_end: usize,
    rms_rad: f64,
    warned: bool,
    windows: u64,
}

impl Shadow {
    /// A shadow of `params` on a motor saturating at `peak_nm`, compared every `window_s`,
    /// warning above `warn_rad` RMS.
    pub fn new(params: PendulumParams, peak_nm: f64, period_s: f64, window_s: f64, warn_rad: f64) -> Self {
        Self {
            firmware: Firmware::new(params, peak_nm, Scheme::Rk4),
            period_s,
            window_ticks: ((window_s / period_s).round() as u32).max(1),
            warn_rad,
            x_hat: None,
            in_window: 0,
            residual_rad: 0.0,
            ends: [0.0; SHADOW_WINDOWS],
            n_ends: 0,
            next_end: 0,
            rms_rad: 0.0,
            warned: false,
            windows: 0,
        }
    }

    /// The latest residual θ − θ̂, rad.
    pub fn residual_rad(&self) -> f64 {
        self.residual_rad
    }

    /// Comparison windows completed.
    pub fn windows(&self) -> u64 {
        self.windows
    }

    /// The RMS of the last window-end residuals, rad.
    pub fn rms_rad(&self) -> f64 {
        self.rms_rad
    }

    /// A new measurement (`None`: no reply this tick) after the period in which `applied`
    /// was in force (`None`: the motor was not enabled). Returns `Some(rms)` when the RMS
    /// crosses the warning bound.
    pub fn update(&mut self, measured: Option<&State>, applied: Option<&MotorCommand>) -> Option<f64> {
        let Some(x) = measured else {
            self.x_hat = None; // resync on the next reply
            return None;
        };
        let Some(x_hat) = self.x_hat else {
            self.x_hat = Some(*x);
            self.in_window = 0;
            return None;
        };
        let next = self.firmware.advance(&x_hat, applied, 0.0, 0.0, self.period_s, 1).x;
        self.residual_rad = wrap_pi(x.theta_rad - next.theta_rad);
        self.in_window += 1;
        if self.in_window < self.window_ticks {
            self.x_hat = Some(next);
            return None;
        }
        self.windows += 1;
        self.ends[self.next_end] = self.residual_rad;
        self.next_end = (self.next_end + 1) % SHADOW_WINDOWS;
        self.n_ends = (self.n_ends + 1).min(SHADOW_WINDOWS);
        let sum: f64 = self.ends[..self.n_ends].iter().map(|r| r * r).sum();
        self.rms_rad = (sum / self.n_ends as f64).sqrt();
        self.x_hat = Some(*x);
        self.in_window = 0;
        if !self.warned && self.rms_rad > self.warn_rad {
            self.warned = true;
            return Some(self.rms_rad);
        }
        if self.warned && self.rms_rad < 0.5 * self.warn_rad {
            self.warned = false;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_matched_model_has_no_residual_and_a_heavier_pendulum_warns() {
        let p = PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None);
        let heavy = PendulumParams { mass_kg: p.mass_kg * 1.2, inertia_kgm2: p.inertia_kgm2 * 1.2, ..p };
        let cmd = MotorCommand::torque(2.0);
        for (plant, warns) in [(p, false), (heavy, true)] {
            let fw = Firmware::new(plant, 12.0, Scheme::Rk4);
            let mut shadow = Shadow::new(p, 12.0, 0.005, 0.25, 0.02);
            let mut x = State::DOWN;
            let mut warned = false;
            for _ in 0..400 {
                warned |= shadow.update(Some(&x), Some(&cmd)).is_some();
                x = fw.advance(&x, Some(&cmd), 0.0, 0.0, 0.005, 1).x;
            }
            assert_eq!(warned, warns, "rms {}", shadow.rms_rad());
            if !warns {
                assert!(shadow.rms_rad() < 1e-12, "{}", shadow.rms_rad());
            }
        }
    }
}
