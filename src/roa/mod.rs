//! Region of attraction of the upright LQR by sampling (Najafi, Babuška & Lopes 2016), as the
//! reference's `najafi_based_sampling` computes it, and its check by simulation.
//!
//! ```text
//! V(x̄) = x̄ᵀSx̄,  x̄ = [wrap(θ − π), θ̇]  (S: the LQR's cost-to-go)
//! ρ ← ρ₀ = 100;  for each of n samples:  x̄ ~ uniform in {V ≤ ρ},  x = [π, 0] + x̄,
//!     τ = clip(−K·x̄ + sign(θ̇)·F_c, ±τmax),  ẋ = f(x, τ)  (the full, non-Taylor dynamics),
//!     V̇ = 2·x̄ᵀS·ẋ;  if V̇ > 0: ρ ← V(x̄)
//! ```
//!
//! The samples are drawn as the reference's `sample_from_ellipsoid` draws them, from numpy's
//! legacy global generator (here [`Mt19937`]): per sample `np.random.normal(size=2)` (two
//! `randn`), then `np.random.uniform(0, 1)` (one `rand`), the radius `√u`, the unit vector
//! scaled by it and mapped by `T = (diag(√λ)·Vᵀ)⁻¹` with `(λ, V) = eigh(S/ρ)`; [`eigh2`] follows
//! LAPACK's `dsyevd` on a 2×2 (its `dlaev2` rotation, ascending order), so the eigenvector
//! signs, and with them every sample, are those of numpy.

pub mod closed_loop;
pub mod funnel;
pub mod funnel_sos;
pub mod poly;
pub mod refute;
pub mod sdp;
pub mod sos;
pub mod verify;

pub use verify::{
    GOAL_ANGLE_RAD, GOAL_VEL_RAD_S, HOLD_S, VERIFY_DT_S, VERIFY_TF_S, Verification, simulated_level, verify,
};

use crate::actuator::TorqueLimit;
use crate::controllers::lqr::{Lqr, LqrWeights};
use crate::controllers::riccati::RiccatiError;
use crate::plant::{PendulumParams, ReferencePlant, State};
use crate::rng::Mt19937;
use crate::sim::SimError;
use std::f64::consts::PI;

/// The reference's initial level ρ₀.
pub const RHO0: f64 = 100.0;

/// Why no region could be estimated.
#[derive(Debug, thiserror::Error)]
pub enum RoaError {
    /// The LQR could not be computed.
    #[error("the LQR around the top has no solution: {0}")]
    Riccati(#[from] RiccatiError),
    /// S is not positive definite (no ellipse).
    #[error("the LQR's S = {0:?} is not positive definite (the linearisation is not stabilised)")]
    NotPositive([f64; 4]),
    /// No samples asked for.
    #[error("the number of samples must be ≥ 1")]
    NoSamples,
    /// A verification run failed.
    #[error("verification run: {0}")]
    Sim(#[from] SimError),
}

/// An estimated region {x̄ᵀSx̄ ≤ ρ}.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Level ρ.
    pub rho: f64,
    /// S, row-major.
    pub s: [f64; 4],
    /// The LQR gain K.
    pub k: [f64; 2],
    /// Samples drawn.
    pub samples: usize,
}

/// Eigen-decomposition of the symmetric [[a, b], [b, c]] as LAPACK's `dsyevd` returns it
/// (lower triangle): eigenvalues ascending, eigenvectors as columns of the row-major matrix.
pub fn eigh2(a: f64, b: f64, c: f64) -> ([f64; 2], [f64; 4]) {
    let eps = f64::EPSILON * 0.5;
    // dsteqr: a negligible off-diagonal splits the matrix (identity vectors).
    if b * b <= (eps * eps * a.abs()) * c.abs() + f64::MIN_POSITIVE {
        return if c < a { ([c, a], [0.0, 1.0, 1.0, 0.0]) } else { ([a, c], [1.0, 0.0, 0.0, 1.0]) };
    }
    let (rt1, rt2, cs, sn) = dlaev2(a, b, c);
    // Z = I rotated by (cs, sn): columns [cs, sn] (for rt1) and [−sn, cs] (for rt2).
    let z = [cs, -sn, sn, cs];
    if rt2 < rt1 { ([rt2, rt1], [z[1], z[0], z[3], z[2]]) } else { ([rt1, rt2], z) }
}

/// LAPACK's `dlaev2`: eigenvalues (rt1 of larger modulus) and the unit eigenvector (cs, sn) of rt1.
fn dlaev2(a: f64, b: f64, c: f64) -> (f64, f64, f64, f64) {
    let sm = a + c;
    let df = a - c;
    let adf = df.abs();
    let tb = b + b;
    let ab = tb.abs();
    let (acmx, acmn) = if a.abs() > c.abs() { (a, c) } else { (c, a) };
    let rt = if adf > ab {
        adf * (1.0 + (ab / adf).powi(2)).sqrt()
    } else if adf < ab {
        ab * (1.0 + (adf / ab).powi(2)).sqrt()
    } else {
        ab * 2f64.sqrt()
    };
    let (rt1, rt2, sgn1) = if sm < 0.0 {
        let rt1 = 0.5 * (sm - rt);
        (rt1, (acmx / rt1) * acmn - (b / rt1) * b, -1)
    } else if sm > 0.0 {
        let rt1 = 0.5 * (sm + rt);
        (rt1, (acmx / rt1) * acmn - (b / rt1) * b, 1)
    } else {
        (0.5 * rt, -0.5 * rt, 1)
    };
    let (cs, sgn2) = if df >= 0.0 { (df + rt, 1) } else { (df - rt, -1) };
    let (mut cs1, mut sn1);
    if cs.abs() > ab {
        let ct = -tb / cs;
        sn1 = 1.0 / (1.0 + ct * ct).sqrt();
        cs1 = ct * sn1;
    } else if ab == 0.0 {
        cs1 = 1.0;
        sn1 = 0.0;
    } else {
        let tn = -cs / tb;
        cs1 = 1.0 / (1.0 + tn * tn).sqrt();
        sn1 = tn * cs1;
    }
    if sgn1 == sgn2 {
        let tn = cs1;
        cs1 = -sn1;
        sn1 = tn;
    }
    (rt1, rt2, cs1, sn1)
}

/// The map T = (diag(√λ)·Vᵀ)⁻¹ of the unit disc onto {x̄ᵀMx̄ ≤ ρ}, row-major.
fn disc_to_ellipse(m: &[f64; 4], rho: f64) -> [f64; 4] {
    let (lam, v) = eigh2(m[0] / rho, m[2] / rho, m[3] / rho);
    let (s0, s1) = (lam[0].sqrt(), lam[1].sqrt());
    // A = diag(√λ)·Vᵀ: A[i][j] = √λᵢ·V[j][i].
    let a = [s0 * v[0], s0 * v[2], s1 * v[1], s1 * v[3]];
    let det = a[0] * a[3] - a[1] * a[2];
    [a[3] / det, -a[1] / det, -a[2] / det, a[0] / det]
}

/// A point of the unit disc as the reference's `direct_sphere(2)`: a normal pair normalised,
/// times √u with u uniform in [lo, 1) (`lo` = 0 for the reference).
fn direct_disc(rng: &mut Mt19937, r2_lo: f64, r2_hi: f64) -> [f64; 2] {
    let g = [rng.randn(), rng.randn()];
    let dist = (g[0] * g[0] + g[1] * g[1]).sqrt();
    let rad = (r2_lo + (r2_hi - r2_lo) * rng.rand()).sqrt();
    [g[0] / dist * rad, g[1] / dist * rad]
}

/// The reference's `sample_from_ellipsoid(M, rho)`: uniform in {x̄ᵀMx̄ ≤ ρ}.
pub fn sample_from_ellipsoid(rng: &mut Mt19937, m: &[f64; 4], rho: f64) -> [f64; 2] {
    sample_shell(rng, m, rho, 0.0, 1.0)
}

/// Uniform in {r2_lo·ρ < x̄ᵀMx̄ ≤ r2_hi·ρ} (the area grows with r², so r² is uniform).
pub fn sample_shell(rng: &mut Mt19937, m: &[f64; 4], rho: f64, r2_lo: f64, r2_hi: f64) -> [f64; 2] {
    let t = disc_to_ellipse(m, rho);
    let xy = direct_disc(rng, r2_lo, r2_hi);
    [t[0] * xy[0] + t[1] * xy[1], t[2] * xy[0] + t[3] * xy[1]]
}

/// x̄ᵀMx̄.
pub fn quad_form(m: &[f64; 4], x: &[f64; 2]) -> f64 {
    x[0] * (m[0] * x[0] + m[1] * x[1]) + x[1] * (m[2] * x[0] + m[3] * x[1])
}

/// The clipped LQR of `weights` (its `clip` set) around the top.
pub fn clipped_lqr(params: PendulumParams, limit: TorqueLimit, weights: LqrWeights) -> Result<Lqr, RoaError> {
    let lqr = Lqr::new(params, limit, LqrWeights { clip: true, rho: None, ..weights })?;
    let s = lqr.s();
    let sm = [s[(0, 0)], s[(0, 1)], s[(1, 0)], s[(1, 1)]];
    if !(sm.iter().all(|v| v.is_finite()) && sm[0] > 0.0 && sm[0] * sm[3] - sm[1] * sm[2] > 0.0) {
        return Err(RoaError::NotPositive(sm));
    }
    Ok(lqr)
}

/// Najafi's sampling estimate of ρ as the reference's `najafi_based_sampling(plant, controller,
/// n, rho0 = 100)` after `np.random.seed(seed)`; `plant` is the true (clipping) dynamics.
pub fn najafi(plant: &ReferencePlant, lqr: &Lqr, n: usize, seed: u32) -> Result<Region, RoaError> {
    if n == 0 {
        return Err(RoaError::NoSamples);
    }
    let s = lqr.s();
    let m = [s[(0, 0)], s[(0, 1)], s[(1, 0)], s[(1, 1)]];
    let k = lqr.k();
    let mut rng = Mt19937::new(seed);
    let mut rho = RHO0;
    for _ in 0..n {
        let xb = sample_from_ellipsoid(&mut rng, &m, rho);
        let x = State { theta_rad: PI + xb[0], omega_rad_s: xb[1] };
        let tau = lqr.compute(x.theta_rad, x.omega_rad_s).unwrap_or(0.0);
        let d = plant.rhs(&x, tau);
        let xd = [d.omega_rad_s, d.alpha_rad_s2];
        let v = quad_form(&m, &xb);
        let vdot = 2.0 * (xb[0] * (m[0] * xd[0] + m[1] * xd[1]) + xb[1] * (m[2] * xd[0] + m[3] * xd[1]));
        if vdot > 0.0 {
            rho = v;
        }
    }
    Ok(Region { rho, s: m, k: [k[0], k[1]], samples: n })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigh2_is_an_eigen_decomposition() {
        let (l, v) = eigh2(3.0, 1.0, 2.0);
        assert!(l[0] < l[1]);
        for j in 0..2 {
            let (x, y) = (v[j], v[2 + j]);
            assert!((3.0 * x + y - l[j] * x).abs() < 1e-12);
            assert!((x + 2.0 * y - l[j] * y).abs() < 1e-12);
        }
    }

    #[test]
    fn samples_lie_in_the_ellipse_and_shell() {
        let m = [4.0, 1.0, 1.0, 2.0];
        let mut r = Mt19937::new(3);
        for _ in 0..1000 {
            assert!(quad_form(&m, &sample_from_ellipsoid(&mut r, &m, 0.7)) <= 0.7 * (1.0 + 1e-12));
            let v = quad_form(&m, &sample_shell(&mut r, &m, 0.7, 1.0, 1.2));
            assert!((0.7 * (1.0 - 1e-12)..=0.84 * (1.0 + 1e-12)).contains(&v));
        }
    }

    #[test]
    fn a_degenerate_model_is_an_error() {
        let mut p = PendulumParams::new(0.57288, 0.5, 0.15, 0.0, 9.81, None);
        p.inertia_kgm2 = f64::NAN;
        assert!(clipped_lqr(p, TorqueLimit::new(1.0), LqrWeights::default()).is_err());
    }

    #[test]
    fn zero_samples_is_an_error() {
        let p = PendulumParams::new(0.57288, 0.5, 0.15, 0.0, 9.81, None);
        let lqr = clipped_lqr(p, TorqueLimit::new(1.0), LqrWeights::default()).unwrap();
        assert!(matches!(najafi(&ReferencePlant::new(p, 1.0), &lqr, 0, 0), Err(RoaError::NoSamples)));
    }
}
