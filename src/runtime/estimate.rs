//! Online velocity estimation for the controllers (`[estimation]` of the profile); the raw
//! measurement is still what the safety checks, the shadow model and the recordings use, and
//! the estimate is recorded beside it (`vel_filt`, the reference's column name).
//!
//! | `velocity` | estimate |
//! |---|---|
//! | `raw` (default) | the reply's velocity |
//! | `running_mean` | the reference motor loop's filter (`controllers/motor_control_loop.py`): the mean of the previous `window` replies' velocities, *not* the current one (it computes the mean before recording the new reply), 0 before the first |
//! | `lowpass` | first order, `y ← y + α·(v − y)`, α = 1 − e^(−2π·f_c·dt), started at the first reply |
//! | `kalman` | an extended Kalman filter on the profile's pendulum under the MIT law with the command in force: predict x̂⁻ = f(x̂, u) (the firmware's RK4 step), P⁻ = F·P·Fᵀ + Q·dt with F = I + A·dt, A the Jacobian of the closed loop at the **current estimate** each tick (the swing-up crosses the whole circle, so a fixed linearisation about the goal would be wrong away from it); update with both measured θ and θ̇ (R = diag(σ_θ², σ_θ̇²)) |
//!
//! Allocation free: the running mean's ring is a fixed array of [`MAX_WINDOW`].

use crate::actuator::MotorCommand;
use crate::config::Estimation;
pub use crate::config::estimation::MAX_WINDOW;
use crate::hardware::firmware::Firmware;
use crate::plant::{PendulumParams, Scheme, State};
use nalgebra::{Matrix2, Vector2};

/// The running estimator.
#[derive(Debug, Clone)]
pub struct Estimator {
    kind: Estimation,
    period_s: f64,
    ring: [f64; MAX_WINDOW],
    len: usize,
    next: usize,
    y: Option<f64>,
    firmware: Firmware,
    params: PendulumParams,
    x: Option<Vector2<f64>>,
    p: Matrix2<f64>,
}

impl Estimator {
    /// An estimator of `kind` at `period_s` on the model `params` (motor peak `peak_nm`).
    pub fn new(kind: Estimation, params: PendulumParams, peak_nm: f64, period_s: f64) -> Self {
        Self {
            kind,
            period_s,
            ring: [0.0; MAX_WINDOW],
            len: 0,
            next: 0,
            y: None,
            firmware: Firmware::new(params, peak_nm, Scheme::Rk4),
            params,
            x: None,
            p: Matrix2::identity(),
        }
    }

    /// The velocity for the controller after a reply (`None`: no reply this tick) with
    /// `applied` in force over the last period.
    pub fn update(&mut self, reply: Option<&State>, applied: Option<&MotorCommand>) -> f64 {
        match self.kind {
            Estimation::Raw => reply.map_or(0.0, |x| x.omega_rad_s),
            Estimation::RunningMean { window } => {
                let w = window.clamp(1, MAX_WINDOW);
                let mean =
                    if self.len == 0 { 0.0 } else { self.ring[..self.len].iter().sum::<f64>() / self.len as f64 };
                if let Some(x) = reply {
                    self.ring[self.next] = x.omega_rad_s;
                    self.next = (self.next + 1) % w;
                    self.len = (self.len + 1).min(w);
                }
                mean
            }
            Estimation::Lowpass { cutoff_hz } => {
                let alpha = 1.0 - (-std::f64::consts::TAU * cutoff_hz * self.period_s).exp();
                if let Some(x) = reply {
                    let y = self.y.map_or(x.omega_rad_s, |y| y + alpha * (x.omega_rad_s - y));
                    self.y = Some(y);
                }
                self.y.unwrap_or(0.0)
            }
            Estimation::Kalman { q_pos, q_vel, r_pos, r_vel } => {
                self.kalman(reply, applied, [q_pos, q_vel, r_pos, r_vel])
            }
        }
    }

    fn kalman(&mut self, reply: Option<&State>, applied: Option<&MotorCommand>, c: [f64; 4]) -> f64 {
        let [q_pos, q_vel, r_pos, r_vel] = c;
        let Some(x) = self.x else {
            if let Some(z) = reply {
                self.x = Some(Vector2::new(z.theta_rad, z.omega_rad_s));
                self.p = Matrix2::new(r_pos * r_pos, 0.0, 0.0, r_vel * r_vel);
            }
            return reply.map_or(0.0, |z| z.omega_rad_s);
        };
        let dt = self.period_s;
        // predict with the model and the command in force
        let s = self.firmware.advance(&State::new(x[0], x[1]), applied, 0.0, 0.0, dt, 1).x;
        let (kp, kd) = applied.map_or((0.0, 0.0), |u| (u.kp, u.kd));
        let p = &self.params;
        let a = Matrix2::new(
            0.0,
            1.0,
            (-p.mgl() * x[0].cos() - kp) / p.inertia_kgm2,
            (-p.damping_nms - kd) / p.inertia_kgm2,
        );
        let f = Matrix2::identity() + a * dt;
        let mut pm = f * self.p * f.transpose() + Matrix2::new(q_pos * dt, 0.0, 0.0, q_vel * dt);
        let mut xm = Vector2::new(s.theta_rad, s.omega_rad_s);
        if let Some(z) = reply {
            let r = Matrix2::new(r_pos * r_pos, 0.0, 0.0, r_vel * r_vel);
            if let Some(inv) = (pm + r).try_inverse() {
                let k = pm * inv;
                xm += k * (Vector2::new(z.theta_rad, z.omega_rad_s) - xm);
                pm = (Matrix2::identity() - k) * pm;
            }
        }
        self.x = Some(xm);
        self.p = pm;
        xm[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> PendulumParams {
        PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None)
    }

    #[test]
    fn the_running_mean_is_the_references_lagged_mean() {
        let mut e = Estimator::new(Estimation::RunningMean { window: 3 }, p(), 12.0, 0.005);
        let v = |w: f64| State::new(0.0, w);
        assert_eq!(e.update(Some(&v(1.0)), None), 0.0, "0 before the first reply");
        assert_eq!(e.update(Some(&v(2.0)), None), 1.0, "the mean of the previous replies only");
        assert_eq!(e.update(Some(&v(3.0)), None), 1.5);
        assert_eq!(e.update(Some(&v(4.0)), None), 2.0);
        assert_eq!(e.update(Some(&v(5.0)), None), 3.0, "the window slides: mean(2, 3, 4)");
    }

    #[test]
    fn lowpass_and_kalman_smooth_noise_and_follow_the_plant() {
        let fw = Firmware::new(p(), 12.0, Scheme::Rk4);
        let mut rng = crate::rng::Mt19937::new(3);
        let mut x = State::new(1.0, 0.0);
        let mut lp = Estimator::new(Estimation::Lowpass { cutoff_hz: 10.0 }, p(), 12.0, 0.005);
        let kf = Estimation::Kalman { q_pos: 1e-6, q_vel: 1e-2, r_pos: 0.001, r_vel: 0.2 };
        let mut kalman = Estimator::new(kf, p(), 12.0, 0.005);
        let (mut raw_err, mut lp_err, mut kf_err) = (0.0, 0.0, 0.0);
        for k in 0..2000 {
            x = fw.advance(&x, None, 0.0, 0.0, 0.005, 1).x;
            let z = State::new(x.theta_rad + 0.001 * rng.randn(), x.omega_rad_s + 0.2 * rng.randn());
            let a = lp.update(Some(&z), None);
            let b = kalman.update(Some(&z), None);
            if k > 200 {
                raw_err += (z.omega_rad_s - x.omega_rad_s).powi(2);
                lp_err += (a - x.omega_rad_s).powi(2);
                kf_err += (b - x.omega_rad_s).powi(2);
            }
        }
        assert!(kf_err < 0.5 * raw_err, "the Kalman filter removes noise: {kf_err} vs {raw_err}");
        assert!(lp_err < raw_err, "the low-pass too: {lp_err} vs {raw_err}");
    }
}
