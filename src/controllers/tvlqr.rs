//! Time-varying LQR along a nominal trajectory (reference `TVLQRController`, `docs/reference.md#tvlqr`).
//!
//! Finite-horizon Riccati equation, solved backwards along the nominal (x₀(t), u₀(t)) with the
//! controller's model linearised at each instant (A(t), B(t)):
//!
//! ```text
//! −Ṡ = AᵀS + SA − S·B·R⁻¹·Bᵀ·S + Q,   S(t_f) = Q_f,   K(t) = R⁻¹·B(t)ᵀ·S(t)
//! during the trajectory:  τ = u₀(t) − K(t)·[wrap(θ − θ₀(t)), θ̇ − θ̇₀(t)]
//! afterwards:             τ = −K_lqr·[wrap(θ − θ_g), θ̇ − θ̇_g]      (hand-over to the goal LQR)
//! τ = clip(τ, ±τmax)
//! ```
//! Integration: RK4 with at most 1 ms substeps between knots; K is stored at the knots and
//! interpolated linearly.
//!
//! **Deliberate fix of the reference:** its terminal Q_f and its post-trajectory gain come
//! from drake's *default* pendulum (m 1, l 0.5, b 0.1) linearised at the *bottom* (it wraps
//! π + π to 0), giving K = [0.931, 1.115], which cannot stabilise the top. Here both come
//! from the LQR of the controller's own model at the goal (Q_f = S_lqr unless `qf_diag` is
//! given). The reference's affine term k₀(t) (non-zero only for dynamically inconsistent
//! nominals) is not computed: planners here produce consistent trajectories.

#![allow(non_snake_case)]

use super::lqr::{Lqr, LqrWeights};
use super::playback::{Follower, Playback};
use super::riccati::{RiccatiError, riccati_rk4_step};
use super::traits::{ControlError, Controller, FunnelTrack, Measurement, Output, check_measurement, finite_torque};
use crate::actuator::TorqueLimit;
use crate::plant::{PendulumParams, State, linearize, wrap_pi};
use crate::traj::Trajectory;
use nalgebra::{Matrix2, Vector2};
use std::sync::Arc;

/// TVLQR weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TvlqrWeights {
    /// Diagonal of Q.
    pub q_diag: [f64; 2],
    /// R.
    pub r: f64,
    /// Diagonal of Q_f; `None` = S of the goal LQR.
    pub qf_diag: Option<[f64; 2]>,
}

/// The TVLQR controller.
#[derive(Debug, Clone)]
pub struct Tvlqr {
    limit: TorqueLimit,
    follower: Follower,
    gains: Vec<[f64; 2]>,
    s_knots: Vec<Matrix2<f64>>,
    goal_lqr: Lqr,
    funnel: Option<Arc<FunnelTrack>>,
}

impl Tvlqr {
    /// Solve the Riccati equation along `traj` (always indexed by time) for the model
    /// `params`; outputs are limited to `limit`.
    pub fn new(
        params: PendulumParams,
        limit: TorqueLimit,
        traj: Arc<Trajectory>,
        w: TvlqrWeights,
    ) -> Result<Self, RiccatiError> {
        let goal_lqr = Lqr::new(params, limit, LqrWeights { q_diag: w.q_diag, r: w.r, rho: None, clip: true })?;
        let Qf = match w.qf_diag {
            Some(d) => Matrix2::new(d[0], 0.0, 0.0, d[1]),
            None => goal_lqr.s(),
        };
        let (gains, s_knots) = solve_along(&params, &traj, &w, Qf)?;
        Ok(Self { limit, follower: Follower::new(traj, Playback::Time), gains, s_knots, goal_lqr, funnel: None })
    }

    /// S(t) at the knots.
    pub fn s_knots(&self) -> &[Matrix2<f64>] {
        &self.s_knots
    }

    /// K(t) at the knots.
    pub fn gains(&self) -> &[[f64; 2]] {
        &self.gains
    }

    /// The hand-over LQR.
    pub fn goal_lqr(&self) -> &Lqr {
        &self.goal_lqr
    }

    /// The nominal trajectory (its rows are the knots of `s_knots` and `gains`).
    pub fn trajectory(&self) -> &Trajectory {
        self.follower.trajectory()
    }

    /// Attach a funnel (its N knots are N equally spaced times over the nominal, as
    /// `pendulum funnel --knots N` and the reference's `extract_trajectory(N)` make them).
    pub fn attach_funnel(&mut self, f: &crate::traj::Funnel) {
        let traj = self.follower.trajectory();
        let (t0, tf, n) = (traj.start_time_s(), traj.end_time_s(), f.rho.len());
        let x0 = (0..n)
            .map(|i| {
                let p = traj.sample(t0 + (tf - t0) * i as f64 / (n.max(2) - 1) as f64);
                (p.pos_rad, p.vel_rad_s)
            })
            .collect();
        self.funnel = Some(Arc::new(FunnelTrack { x0, s: f.s.clone(), rho: f.rho.clone() }));
    }

    /// Follow the nominal from its time `t_s` on (the first call after each reset is at `t_s`),
    /// to simulate from a knot as the reference's time-indexed TVLQR does.
    pub fn set_start_time_s(&mut self, t_s: f64) {
        self.follower.set_start_s(t_s);
    }

    /// K at nominal time `t_s` (linear between the knots).
    pub fn gain_at_time(&self, t_s: f64) -> [f64; 2] {
        let time = self.follower.trajectory().time_s();
        let idx = time.partition_point(|&x| x <= t_s).saturating_sub(1);
        self.gain_at(idx, t_s)
    }

    fn gain_at(&self, idx: usize, t_s: f64) -> [f64; 2] {
        let time = self.follower.trajectory().time_s();
        if idx + 1 >= time.len() {
            return self.gains[time.len() - 1];
        }
        let s = ((t_s - time[idx]) / (time[idx + 1] - time[idx])).clamp(0.0, 1.0);
        let (a, b) = (self.gains[idx], self.gains[idx + 1]);
        [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]
    }
}

fn lin_at(p: &PendulumParams, traj: &Trajectory, t: f64) -> (Matrix2<f64>, Vector2<f64>) {
    let q = traj.sample(t);
    linearize(p, &State::new(q.pos_rad, q.vel_rad_s))
}

type Solved = (Vec<[f64; 2]>, Vec<Matrix2<f64>>);

/// The longest nominal TVLQR accepts, s: 3.6 M Riccati substeps, a few seconds of work
/// (a 2 M-row, 2 000 s trajectory builds in about 2 s). Bounds the build of any preset.
pub const MAX_NOMINAL_S: f64 = 3600.0;

fn solve_along(
    p: &PendulumParams,
    traj: &Trajectory,
    w: &TvlqrWeights,
    Qf: Matrix2<f64>,
) -> Result<Solved, RiccatiError> {
    if !(w.r.is_finite() && w.r > 0.0) {
        return Err(RiccatiError::BadR(w.r));
    }
    let model = *p;
    let Q = Matrix2::new(w.q_diag[0], 0.0, 0.0, w.q_diag[1]);
    let time = traj.time_s();
    let n = time.len();
    let duration_s = time.last().copied().unwrap_or(0.0) - time.first().copied().unwrap_or(0.0);
    if duration_s.is_nan() || duration_s > MAX_NOMINAL_S {
        return Err(RiccatiError::TooLong { duration_s, max_s: MAX_NOMINAL_S });
    }
    let mut s_knots = vec![Qf; n];
    let mut S = Qf;
    for i in (0..n.saturating_sub(1)).rev() {
        let h_total = time[i + 1] - time[i];
        let sub = (h_total / 1e-3).ceil().max(1.0) as usize;
        let h = h_total / sub as f64;
        for j in (0..sub).rev() {
            let t_start = time[i] + h * j as f64;
            let end = lin_at(&model, traj, t_start + h);
            let mid = lin_at(&model, traj, t_start + h / 2.0);
            let start = lin_at(&model, traj, t_start);
            S = riccati_rk4_step((&end.0, &end.1), (&mid.0, &mid.1), (&start.0, &start.1), &Q, w.r, &S, h);
        }
        if !S.iter().all(|v| v.is_finite()) {
            return Err(RiccatiError::NoConvergence);
        }
        s_knots[i] = S;
    }
    let gains = (0..n)
        .map(|i| {
            let (_, B) = lin_at(&model, traj, time[i]);
            let K = B.transpose() * s_knots[i] / w.r;
            [K[0], K[1]]
        })
        .collect();
    Ok((gains, s_knots))
}

impl Controller for Tvlqr {
    fn name(&self) -> &'static str {
        "tvlqr"
    }
    fn funnel(&self) -> Option<Arc<FunnelTrack>> {
        self.funnel.clone()
    }
    fn reset(&mut self, _x0: &State) {
        self.follower.reset();
    }
    fn set_goal(&mut self, goal: &State) {
        self.goal_lqr.set_goal(goal);
    }
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let (tau, des) = match self.follower.next(m.time_s) {
            Some((p, idx)) => {
                let k = self.gain_at(idx, p.time_s);
                let dx = [wrap_pi(m.pos_rad - p.pos_rad), m.vel_rad_s - p.vel_rad_s];
                (p.torque_nm - (k[0] * dx[0] + k[1] * dx[1]), (p.pos_rad, p.vel_rad_s))
            }
            None => {
                let last = self.follower.last_row();
                (self.goal_lqr.compute(m.pos_rad, m.vel_rad_s).unwrap_or(0.0), (last.pos_rad, last.vel_rad_s))
            }
        };
        let tau = self.limit.clamp(finite_torque("tvlqr", tau)?);
        Ok(Output { pos_rad: Some(des.0), vel_rad_s: Some(des.1), torque_nm: Some(tau) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nominal_with_a_huge_gap_is_refused_not_integrated() {
        let p = PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None);
        let traj = Trajectory::new(vec![0.0, 1e12], vec![0.0, 3.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
        let traj = Arc::new(traj);
        let w = TvlqrWeights { q_diag: [10.0, 1.0], r: 1.0, qf_diag: None };
        let Err(e) = Tvlqr::new(p, TorqueLimit::new(2.5), traj, w) else { panic!("refused") };
        assert!(matches!(e, RiccatiError::TooLong { .. }) && e.to_string().contains("at most 3600 s"), "{e}");
    }

    use std::f64::consts::PI;

    #[test]
    fn s_converges_to_the_lqr_s_on_a_long_upright_trajectory() {
        let p = PendulumParams::reference_benchmark();
        let n = 2001;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let traj = Trajectory::new(t, vec![PI; n], vec![0.0; n], vec![0.0; n]).unwrap();
        let w = TvlqrWeights { q_diag: [10.0, 1.0], r: 1.0, qf_diag: Some([1.0, 1.0]) };
        let c = Tvlqr::new(p, TorqueLimit::new(2.5), Arc::new(traj), w).unwrap();
        let lqr_s = c.goal_lqr().s();
        assert!((c.s_knots()[0] - lqr_s).amax() < 1e-6, "{} vs {lqr_s}", c.s_knots()[0]);
        assert!((c.s_knots()[n - 1] - Matrix2::identity()).amax() < 1e-12, "S(tf) = Qf");
        let k0 = c.gains()[0];
        assert!((k0[0] - c.goal_lqr().k()[0]).abs() < 1e-6);
    }
}
