//! A point that refutes a level: where the Taylor model's Lyapunov condition fails inside
//! {V ≤ ρ}, no SOS certificate of ρ can exist, so the line search need not solve that SDP.
//!
//! ```text
//! if λ SOS certify ρ (sos.rs), then at every x̄ with V(x̄) ≤ ρ, in the saturation case c(x̄):
//!     −V̇_c(x̄) ≥ λ(x̄)·(ρ − V) + λ'(x̄)·(bound terms ≥ 0) + ε|x̄|² ≥ ε|x̄|²
//! so one x̄ with V̇_c(x̄) > −ε|x̄|² and V(x̄) ≤ ρ proves the SDP infeasible (exactly).
//! ```
//!
//! The search walks 720 rays x̄ = r·d (d on the ellipse V = 1), each out to V = 100, on a
//! geometric grid of r (V from 1e-6, 600 steps), and bisects the first failing step down to
//! 1e-12 in r. Along a ray V = r², ū = r·ū(d), and each V̇ is a polynomial in r of degree 8
//! (evaluated by Horner's rule). The least failing V over all rays is an upper bound on every
//! certifiable ρ; it is a real counterexample, so a coarse grid can only make it less tight.

use super::closed_loop::{ClosedLoop, EPSILON, RHO_MAX};
use super::poly::Poly;

/// Rays searched.
pub const RAYS: usize = 720;
/// Grid steps per ray.
pub const STEPS: usize = 600;
/// Smallest V on the grid.
const V_MIN: f64 = 1e-6;

/// The least level at which the condition fails, and the point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refutation {
    /// V at the point: no ρ ≥ this can be certified.
    pub level: f64,
    /// The point x̄ = [θ − π, θ̇].
    pub point: [f64; 2],
}

/// Coefficients of p(r·d) in powers of r.
fn along(p: &Poly, d: [f64; 2]) -> Vec<f64> {
    let mut c = vec![0.0; p.degree() as usize + 1];
    for (&(i, j), &k) in &p.terms {
        c[(i + j) as usize] += k * d[0].powi(i as i32) * d[1].powi(j as i32);
    }
    c
}

fn horner(c: &[f64], r: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, k| acc * r + k)
}

/// The least failing level on one ray (d with V(d) = 1), if any below [`RHO_MAX`].
fn ray(cl: &ClosedLoop, d: [f64; 2]) -> Option<f64> {
    let vd = [along(&cl.vdot, d), along(&cl.vdot_minus, d), along(&cl.vdot_plus, d)];
    let u_d = cl.u_bar.eval(d);
    let d2 = d[0] * d[0] + d[1] * d[1];
    let fails = |r: f64| {
        let u = r * u_d;
        let c = if u <= -cl.torque_limit_nm {
            &vd[1]
        } else if u >= cl.torque_limit_nm {
            &vd[2]
        } else {
            &vd[0]
        };
        horner(c, r) > -EPSILON * r * r * d2
    };
    let ratio = (RHO_MAX / V_MIN).powf(1.0 / STEPS as f64).sqrt();
    let mut prev = 0.0;
    let mut r = V_MIN.sqrt();
    for _ in 0..=STEPS {
        if fails(r) {
            let (mut lo, mut hi) = (prev, r);
            while hi - lo > 1e-12 * hi {
                let mid = 0.5 * (lo + hi);
                if fails(mid) { hi = mid } else { lo = mid }
            }
            return Some(hi * hi);
        }
        prev = r;
        r *= ratio;
    }
    None
}

/// The least level, over [`RAYS`] rays, at which the condition fails (`None`: none below 100).
pub fn refute(cl: &ClosedLoop, s: [f64; 4]) -> Option<Refutation> {
    let mut best: Option<Refutation> = None;
    for k in 0..RAYS {
        let phi = 2.0 * std::f64::consts::PI * k as f64 / RAYS as f64;
        let u = [phi.cos(), phi.sin()];
        let v_u = s[0] * u[0] * u[0] + (s[1] + s[2]) * u[0] * u[1] + s[3] * u[1] * u[1];
        let d = [u[0] / v_u.sqrt(), u[1] / v_u.sqrt()];
        if let Some(level) = ray(cl, d)
            && best.is_none_or(|b| level < b.level)
        {
            let r = level.sqrt();
            best = Some(Refutation { level, point: [r * d[0], r * d[1]] });
        }
    }
    best
}
