//! Funnels of a TVLQR: a region of attraction {x̄ᵀS(t)x̄ ≤ ρ(t)} around each knot of its nominal
//! trajectory, x̄ = x − x₀(t), estimated by simulation as the reference's
//! `TVprobRhoComputation` (`controllers/tvlqr/roa/probabilistic.py`; Reist, Preiswerk &
//! Tedrake, *Feedback-motion-planning with simulation-based LQR-trees*, IJRR 2016):
//!
//! ```text
//! ρ_k ← 1000 for every knot,  ρ_{N−1} ← ρ_f  (the top LQR's estimate)
//! for k = N−2 … 0:  n times:
//!     x̄ ~ uniform in {x̄ᵀS_k x̄ ≤ ρ_k} (sample_from_ellipsoid),  x = x₀(t_k) + x̄
//!     simulate t_k → t_{k+1} (RK4, dt 0.001 s, the TVLQR, the true plant)
//!     if x̄_{k+1}ᵀ S_{k+1} x̄_{k+1} > ρ_{k+1}:  ρ_k ← min(ρ_k, x̄ᵀS_k x̄)
//! ```
//!
//! (The reference counts consecutive successes to stop a knot early; its counter is not reset
//! between knots, so every knot runs all n simulations but the first, which can stop at its
//! n-th — the same as running n. It is run as n here.)
//!
//! The funnel file is the reference's `saveFunnel` CSV: a header line `rho,S_t`, then five
//! rows of N comma-separated values in C's `%.18e` — ρ per knot, then S₁₁, S₁₂, S₂₁, S₂₂ per
//! knot (column j of rows 2–5 is S(t_j) row-major).

use super::{RoaError, quad_form, sample_from_ellipsoid};
use crate::controllers::tvlqr::Tvlqr;
use crate::plant::{ReferencePlant, Scheme, State, wrap_pi};
use crate::rng::Mt19937;
use crate::sim::{NoHooks, SimSpec, simulate};
use crate::traj::funnel_csv::positive;
pub use crate::traj::{Funnel, FunnelFileError};
use std::f64::consts::PI;

/// The reference's initial level at every knot.
pub const RHO_INIT: f64 = 1000.0;
/// The reference's integration step between knots, s.
pub const KNOT_DT_S: f64 = 0.001;

/// Why a funnel could not be estimated, written or read.
#[derive(Debug, thiserror::Error)]
pub enum FunnelError {
    /// A funnel needs at least two knots.
    #[error("the nominal trajectory has {0} knot(s); a funnel needs at least 2")]
    TooShort(usize),
    /// ρ_f must be a positive level.
    #[error("the final level ρ_f = {0} is not a level (accepted: 0 < ρ_f < ∞)")]
    BadRhoFinal(f64),
    /// No simulations asked for.
    #[error("the number of simulations per knot must be ≥ 1")]
    NoSimulations,
    /// S at a knot is not positive definite.
    #[error("S at knot {knot} = {s:?} is not positive definite (no ellipse)")]
    NotPositive {
        /// The knot.
        knot: usize,
        /// S there, row-major.
        s: [f64; 4],
    },
    /// A simulation failed.
    #[error(transparent)]
    Roa(#[from] RoaError),
    /// An SOS step could not be solved (or the binary has no SDP solver).
    #[error("SOS funnel: {0}")]
    Sos(String),
    /// The funnel file is unusable.
    #[error(transparent)]
    File(#[from] FunnelFileError),
}

/// x − x₀ at a knot, as the reference subtracts (no wrapping).
fn offset(x: &State, x0: &State) -> [f64; 2] {
    [x.theta_rad - x0.theta_rad, x.omega_rad_s - x0.omega_rad_s]
}

/// Simulate `tvlqr` from state `x` at trajectory time `t0` to `t1`; the last state.
fn segment(plant: &ReferencePlant, tvlqr: &Tvlqr, x: State, t0: f64, t1: f64) -> Result<State, RoaError> {
    let spec = SimSpec { t0_s: t0, tf_s: t1, dt_s: KNOT_DT_S, integrator: Scheme::Rk4 };
    let mut c = tvlqr.clone();
    c.set_start_time_s(t0);
    let r = simulate(plant, x, &spec, &mut c, &mut NoHooks)?;
    Ok(r.states.last().copied().unwrap_or(x))
}

/// Knot times, nominal states and S (row-major) of a TVLQR.
type Knots = (Vec<f64>, Vec<State>, Vec<[f64; 4]>);

/// S of the TVLQR at time `t` (linear between its rows).
pub(super) fn s_at(tvlqr: &Tvlqr, t: f64) -> [f64; 4] {
    let time = tvlqr.trajectory().time_s();
    let s = tvlqr.s_knots();
    let i = time.partition_point(|&x| x <= t).clamp(1, time.len() - 1);
    let w = ((t - time[i - 1]) / (time[i] - time[i - 1])).clamp(0.0, 1.0);
    let (a, b) = (s[i - 1], s[i]);
    [
        a[(0, 0)] + w * (b[(0, 0)] - a[(0, 0)]),
        a[(0, 1)] + w * (b[(0, 1)] - a[(0, 1)]),
        a[(1, 0)] + w * (b[(1, 0)] - a[(1, 0)]),
        a[(1, 1)] + w * (b[(1, 1)] - a[(1, 1)]),
    ]
}

/// The nominal state at time `t`.
pub(super) fn nominal_at(tvlqr: &Tvlqr, t: f64) -> State {
    let p = tvlqr.trajectory().sample(t);
    State { theta_rad: p.pos_rad, omega_rad_s: p.vel_rad_s }
}

/// The knots: the nominal's rows, or `n` equally spaced times over it (`np.linspace`, as the
/// reference's `extract_trajectory(N)`), with the nominal state and S there.
fn knots(tvlqr: &Tvlqr, n: Option<usize>) -> Result<Knots, FunnelError> {
    let rows = tvlqr.trajectory().time_s();
    if rows.len() < 2 || tvlqr.s_knots().len() != rows.len() {
        return Err(FunnelError::TooShort(rows.len()));
    }
    let time: Vec<f64> = match n {
        None => rows.to_vec(),
        Some(n) if n < 2 => return Err(FunnelError::TooShort(n)),
        Some(n) => {
            let (t0, tf) = (rows[0], rows[rows.len() - 1]);
            (0..n).map(|i| t0 + (tf - t0) * i as f64 / (n - 1) as f64).collect()
        }
    };
    let states: Vec<State> = time.iter().map(|&t| nominal_at(tvlqr, t)).collect();
    let s: Vec<[f64; 4]> = time.iter().map(|&t| s_at(tvlqr, t)).collect();
    if let Some(k) = s.iter().position(|m| !positive(m)) {
        return Err(FunnelError::NotPositive { knot: k, s: s[k] });
    }
    Ok((time, states, s))
}

/// The reference's probabilistic funnel over `knot_count` equally spaced knots (`None`: the
/// nominal's rows): `n` simulations per knot, backwards from ρ_{N−1} = `rho_final`, samples from
/// `Mt19937::new(seed)`.
pub fn probabilistic(
    plant: &ReferencePlant,
    tvlqr: &Tvlqr,
    knot_count: Option<usize>,
    rho_final: f64,
    n: usize,
    seed: u32,
) -> Result<Funnel, FunnelError> {
    if !(rho_final.is_finite() && rho_final > 0.0) {
        return Err(FunnelError::BadRhoFinal(rho_final));
    }
    if n == 0 {
        return Err(FunnelError::NoSimulations);
    }
    let (time, x0, s) = knots(tvlqr, knot_count)?;
    let nk = time.len();
    let mut rho = vec![RHO_INIT; nk];
    rho[nk - 1] = rho_final;
    let mut rng = Mt19937::new(seed);
    for k in (0..nk - 1).rev() {
        for _ in 0..n {
            let xb = sample_from_ellipsoid(&mut rng, &s[k], rho[k]);
            let x = State { theta_rad: x0[k].theta_rad + xb[0], omega_rad_s: x0[k].omega_rad_s + xb[1] };
            let end = segment(plant, tvlqr, x, time[k], time[k + 1])?;
            if quad_form(&s[k + 1], &offset(&end, &x0[k + 1])) > rho[k + 1] {
                rho[k] = rho[k].min(quad_form(&s[k], &xb));
            }
        }
    }
    Ok(Funnel { time_s: time, rho, s })
}

/// What became of the starts drawn inside the funnel at one knot.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotCheck {
    /// The knot.
    pub knot: usize,
    /// Starts.
    pub n: usize,
    /// Starts that stayed inside the funnel at every later knot.
    pub stayed: usize,
    /// Starts that reached and held the goal (after the trajectory, under the goal LQR).
    pub reached: usize,
}

/// Simulate `n` starts uniform inside the funnel at each of `at` knots (from
/// `Mt19937::new(seed)`) knot by knot to the end, then 3 s more under the TVLQR's goal LQR;
/// count those inside every later ellipse and those at the goal (as `verify`'s goal test).
pub fn verify_funnel(
    plant: &ReferencePlant,
    tvlqr: &Tvlqr,
    funnel: &Funnel,
    at: &[usize],
    n: usize,
    seed: u32,
) -> Result<Vec<KnotCheck>, FunnelError> {
    let time = &funnel.time_s;
    if time.len() != funnel.rho.len() || time.len() < 2 {
        return Err(FunnelError::TooShort(time.len().min(funnel.rho.len())));
    }
    let x0: Vec<State> = time.iter().map(|&t| nominal_at(tvlqr, t)).collect();
    let mut rng = Mt19937::new(seed);
    let mut out = Vec::new();
    for &k in at.iter().filter(|&&k| k < time.len()) {
        let mut check = KnotCheck { knot: k, n, stayed: 0, reached: 0 };
        for _ in 0..n {
            let xb = sample_from_ellipsoid(&mut rng, &funnel.s[k], funnel.rho[k]);
            let mut x = State { theta_rad: x0[k].theta_rad + xb[0], omega_rad_s: x0[k].omega_rad_s + xb[1] };
            let mut inside = true;
            for j in k + 1..time.len() {
                x = segment(plant, tvlqr, x, time[j - 1], time[j])?;
                inside &= quad_form(&funnel.s[j], &offset(&x, &x0[j])) <= funnel.rho[j];
            }
            if inside {
                check.stayed += 1;
            }
            let xb_end = [wrap_pi(x.theta_rad - PI), x.omega_rad_s];
            if super::verify::reaches_goal(plant, tvlqr.goal_lqr(), xb_end)? {
                check.reached += 1;
            }
        }
        out.push(check);
    }
    Ok(out)
}
