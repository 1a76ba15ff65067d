//! Regions of attraction checked by simulation: starts drawn in the ellipse (and in the shell
//! just outside it) are simulated on the true plant — sin θ, the clip, friction, RK4 — under
//! the clipped LQR, and a start succeeds if it reaches and holds the goal; and the largest
//! level of the same ellipse family at which every one of a fixed set of starts succeeds.
//!
//! ```text
//! success:  |wrap(θ − π)| < 0.05 rad and |θ̇| < 0.1 rad/s at every step of the last 0.5 s of 5 s
//! simulated level L:  x̄ᵢ = √L·T·uᵢ for n fixed draws uᵢ of the unit disc;  L doubles from ρ
//!                     while all succeed (to ≤ 100), then 12 bisections between pass and fail
//! ```

use super::{Region, RoaError, sample_shell};
use crate::controllers::lqr::Lqr;
use crate::plant::{ReferencePlant, Scheme, State, wrap_pi};
use crate::rng::Mt19937;
use crate::sim::{NoHooks, SimSpec, simulate};
use std::f64::consts::PI;

/// The goal region of the verification: |wrap(θ − π)| < 0.05 rad and |θ̇| < 0.1 rad/s at every
/// step of the last [`HOLD_S`] of the run.
pub const GOAL_ANGLE_RAD: f64 = 0.05;
/// See [`GOAL_ANGLE_RAD`].
pub const GOAL_VEL_RAD_S: f64 = 0.1;
/// See [`GOAL_ANGLE_RAD`].
pub const HOLD_S: f64 = 0.5;
/// Length of a verification run, s.
pub const VERIFY_TF_S: f64 = 5.0;
/// Step of a verification run (RK4), s.
pub const VERIFY_DT_S: f64 = 0.005;

/// Fractions of starts that reached and stayed in the goal region.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// Starts per set.
    pub n: usize,
    /// Successes among the starts inside {V ≤ ρ}.
    pub inside_ok: usize,
    /// Successes among the starts in the shell ρ < V ≤ 1.2ρ.
    pub shell_ok: usize,
}

impl Verification {
    /// Fraction inside.
    pub fn inside_fraction(&self) -> f64 {
        self.inside_ok as f64 / self.n as f64
    }
    /// Fraction in the shell.
    pub fn shell_fraction(&self) -> f64 {
        self.shell_ok as f64 / self.n as f64
    }
}

/// Simulate `n` starts uniform inside the region and `n` in the shell ρ < V ≤ 1.2ρ on `plant`
/// (RK4, [`VERIFY_DT_S`], [`VERIFY_TF_S`]) under the clipped `lqr`; starts drawn from
/// `Mt19937::new(seed)`, alternately inside and in the shell.
pub fn verify(
    plant: &ReferencePlant,
    lqr: &Lqr,
    region: &Region,
    n: usize,
    seed: u32,
) -> Result<Verification, RoaError> {
    let mut rng = Mt19937::new(seed);
    let mut out = Verification { n, inside_ok: 0, shell_ok: 0 };
    for _ in 0..n {
        for shell in [false, true] {
            let (lo, hi) = if shell { (1.0, 1.2) } else { (0.0, 1.0) };
            let xb = sample_shell(&mut rng, &region.s, region.rho, lo, hi);
            if reaches_goal(plant, lqr, xb)? {
                if shell {
                    out.shell_ok += 1;
                } else {
                    out.inside_ok += 1;
                }
            }
        }
    }
    Ok(out)
}

/// Whether the start x̄ = [θ − π, θ̇] reaches and holds the goal under the clipped `lqr`.
pub fn reaches_goal(plant: &ReferencePlant, lqr: &Lqr, xb: [f64; 2]) -> Result<bool, RoaError> {
    let spec = SimSpec { t0_s: 0.0, tf_s: VERIFY_TF_S, dt_s: VERIFY_DT_S, integrator: Scheme::Rk4 };
    let x0 = State { theta_rad: PI + xb[0], omega_rad_s: xb[1] };
    let mut c = lqr.clone();
    let r = simulate(plant, x0, &spec, &mut c, &mut NoHooks)?;
    let t_end = r.time_s.last().copied().unwrap_or(0.0);
    Ok(r.time_s
        .iter()
        .zip(&r.states)
        .filter(|(t, _)| **t >= t_end - HOLD_S - 1e-9)
        .all(|(_, s)| wrap_pi(s.theta_rad - PI).abs() < GOAL_ANGLE_RAD && s.omega_rad_s.abs() < GOAL_VEL_RAD_S))
}

/// Largest level tried by [`simulated_level`].
pub const SIM_LEVEL_MAX: f64 = 100.0;

/// The largest level L of the ellipse family {x̄ᵀSx̄ ≤ L} at which all of `n` fixed starts
/// (uniform in the unit disc, from `Mt19937::new(seed)`, mapped by √L) reach the goal: doubling
/// from `region.rho` while all pass (up to [`SIM_LEVEL_MAX`]), then 12 bisections (halving
/// below ρ if ρ itself fails). Returns 0 when even the smallest level tried fails.
pub fn simulated_level(
    plant: &ReferencePlant,
    lqr: &Lqr,
    region: &Region,
    n: usize,
    seed: u32,
) -> Result<f64, RoaError> {
    let mut rng = Mt19937::new(seed);
    let unit: Vec<[f64; 2]> = (0..n).map(|_| sample_shell(&mut rng, &region.s, 1.0, 0.0, 1.0)).collect();
    let all_pass = |level: f64| -> Result<bool, RoaError> {
        let k = level.sqrt();
        for u in &unit {
            if !reaches_goal(plant, lqr, [k * u[0], k * u[1]])? {
                return Ok(false);
            }
        }
        Ok(true)
    };
    let (mut pass, mut fail) = (0.0, f64::INFINITY);
    let mut level = region.rho.min(SIM_LEVEL_MAX);
    for _ in 0..40 {
        if all_pass(level)? {
            pass = level;
            if level >= SIM_LEVEL_MAX {
                return Ok(level);
            }
            level = (2.0 * level).min(SIM_LEVEL_MAX);
        } else {
            fail = level;
            if pass > 0.0 {
                break;
            }
            level *= 0.5;
        }
        if pass > 0.0 && fail.is_finite() {
            break;
        }
    }
    if pass == 0.0 {
        return Ok(0.0);
    }
    for _ in 0..12 {
        let mid = 0.5 * (pass + fail);
        if all_pass(mid)? { pass = mid } else { fail = mid }
    }
    Ok(pass)
}
