//! Riccati equations for the 2-state, 1-input pendulum (nalgebra has none).
//!
//! * **CARE** `AᵀS + SA − S·B·R⁻¹·Bᵀ·S + Q = 0`: the matrix sign function of the Hamiltonian
//!   `H = [[A, −BR⁻¹Bᵀ], [−Q, −Aᵀ]]` (Roberts 1971, determinant scaling) gives the stable
//!   invariant subspace `[I; S]` without needing a stabilising start; two Newton–Kleinman
//!   steps (Kleinman 1968: Lyapunov solves by Kronecker vectorisation) polish it to machine
//!   precision. `K = R⁻¹BᵀS`.
//! * **Differential Riccati** `−Ṡ = AᵀS + SA − S·B·R⁻¹·Bᵀ·S + Q` for the finite-horizon
//!   (time-varying) LQR, integrated backwards with RK4 by [`riccati_rk4_step`].

#![allow(non_snake_case)]

use nalgebra::{Matrix2, Matrix4, RowVector2, SMatrix, Vector2, Vector4};
use thiserror::Error;

/// Why a Riccati solve failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RiccatiError {
    /// The sign iteration met a singular matrix (eigenvalues on the imaginary axis).
    #[error("the Hamiltonian has eigenvalues on the imaginary axis: (A, B) not stabilisable or Q not detectable")]
    Singular,
    /// No convergence.
    #[error("the Riccati iteration did not converge")]
    NoConvergence,
    /// R must be positive.
    #[error("R = {0} must be > 0")]
    BadR(f64),
    /// A nominal so long that integrating the Riccati equation along it (≤ 1 ms substeps)
    /// would not finish in reasonable time.
    #[error(
        "the trajectory spans {duration_s:.6e} s between its first and last row; TVLQR integrates \
         the Riccati equation in ≤ 1 ms substeps along it (accepted: at most {max_s} s)"
    )]
    TooLong {
        /// The trajectory's duration, s.
        duration_s: f64,
        /// The accepted maximum, s.
        max_s: f64,
    },
}

/// Solution of the CARE.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Care {
    /// Cost-to-go matrix S (symmetric, positive definite).
    pub S: Matrix2<f64>,
    /// Gain K = R⁻¹BᵀS, so u = −K·δx.
    pub K: RowVector2<f64>,
}

/// Residual ‖AᵀS + SA − SBR⁻¹BᵀS + Q‖_max.
pub fn care_residual(A: &Matrix2<f64>, B: &Vector2<f64>, Q: &Matrix2<f64>, r: f64, S: &Matrix2<f64>) -> f64 {
    let G = B * B.transpose() / r;
    (A.transpose() * S + S * A - S * G * S + Q).amax()
}

/// Solve the continuous algebraic Riccati equation.
pub fn solve_care(A: &Matrix2<f64>, B: &Vector2<f64>, Q: &Matrix2<f64>, r: f64) -> Result<Care, RiccatiError> {
    if !(r.is_finite() && r > 0.0) {
        return Err(RiccatiError::BadR(r));
    }
    let G = B * B.transpose() / r;
    let mut H = Matrix4::zeros();
    H.fixed_view_mut::<2, 2>(0, 0).copy_from(A);
    H.fixed_view_mut::<2, 2>(0, 2).copy_from(&(-G));
    H.fixed_view_mut::<2, 2>(2, 0).copy_from(&(-Q));
    H.fixed_view_mut::<2, 2>(2, 2).copy_from(&(-A.transpose()));
    let W = matrix_sign(H)?;
    // (W + I)·[I; S] = 0  →  [W12; W22 + I]·S = −[W11 + I; W21]
    let mut M = SMatrix::<f64, 4, 2>::zeros();
    M.fixed_view_mut::<2, 2>(0, 0).copy_from(&W.fixed_view::<2, 2>(0, 2));
    M.fixed_view_mut::<2, 2>(2, 0).copy_from(&(W.fixed_view::<2, 2>(2, 2) + Matrix2::identity()));
    let mut N = SMatrix::<f64, 4, 2>::zeros();
    N.fixed_view_mut::<2, 2>(0, 0).copy_from(&(W.fixed_view::<2, 2>(0, 0) + Matrix2::identity()));
    N.fixed_view_mut::<2, 2>(2, 0).copy_from(&W.fixed_view::<2, 2>(2, 0));
    let MtM = M.transpose() * M;
    let mut S = -(MtM.try_inverse().ok_or(RiccatiError::Singular)? * M.transpose() * N);
    S = (S + S.transpose()) * 0.5;
    for _ in 0..3 {
        S = newton_kleinman_step(A, B, Q, r, &S)?;
    }
    let K = B.transpose() * S / r;
    Ok(Care { S, K })
}

/// Matrix sign function by the scaled Newton iteration Z ← (cZ + (cZ)⁻¹)/2.
fn matrix_sign(mut Z: Matrix4<f64>) -> Result<Matrix4<f64>, RiccatiError> {
    for _ in 0..100 {
        let det = Z.determinant();
        if !det.is_finite() || det == 0.0 {
            return Err(RiccatiError::Singular);
        }
        let c = det.abs().powf(-0.25);
        let inv = (Z * c).try_inverse().ok_or(RiccatiError::Singular)?;
        let next = (Z * c + inv) * 0.5;
        let change = (next - Z).amax();
        Z = next;
        if change <= 1e-13 * Z.amax() {
            return Ok(Z);
        }
    }
    Err(RiccatiError::NoConvergence)
}

/// One Newton–Kleinman step: K = R⁻¹BᵀS, solve (A−BK)ᵀP + P(A−BK) = −(Q + KᵀRK).
fn newton_kleinman_step(
    A: &Matrix2<f64>,
    B: &Vector2<f64>,
    Q: &Matrix2<f64>,
    r: f64,
    S: &Matrix2<f64>,
) -> Result<Matrix2<f64>, RiccatiError> {
    let K = B.transpose() * S / r;
    let Acl = A - B * K;
    let rhs = -(Q + K.transpose() * K * r);
    solve_lyapunov(&Acl, &rhs)
}

/// Solve AᵀP + PA = C for symmetric P by Kronecker vectorisation (4×4 LU).
pub fn solve_lyapunov(A: &Matrix2<f64>, C: &Matrix2<f64>) -> Result<Matrix2<f64>, RiccatiError> {
    let At = A.transpose();
    let I = Matrix2::<f64>::identity();
    // vec(AᵀP + PA) = (I ⊗ Aᵀ + Aᵀ ⊗ I)·vec(P)   (column-major vec)
    let L: Matrix4<f64> = I.kronecker(&At) + At.kronecker(&I);
    let c = Vector4::new(C[(0, 0)], C[(1, 0)], C[(0, 1)], C[(1, 1)]);
    let p = L.lu().solve(&c).ok_or(RiccatiError::Singular)?;
    let P = Matrix2::new(p[0], p[2], p[1], p[3]);
    Ok((P + P.transpose()) * 0.5)
}

/// Time derivative of S in the differential Riccati equation (forward time).
#[inline]
pub fn riccati_rhs(A: &Matrix2<f64>, B: &Vector2<f64>, Q: &Matrix2<f64>, r: f64, S: &Matrix2<f64>) -> Matrix2<f64> {
    let G = B * B.transpose() / r;
    -(A.transpose() * S + S * A - S * G * S + Q)
}

/// One RK4 step of the differential Riccati equation **backwards** in time by `h_s`, with the
/// linearisation given at the end (t), mid (t − h/2) and start (t − h) of the step.
pub fn riccati_rk4_step(
    lin_end: (&Matrix2<f64>, &Vector2<f64>),
    lin_mid: (&Matrix2<f64>, &Vector2<f64>),
    lin_start: (&Matrix2<f64>, &Vector2<f64>),
    Q: &Matrix2<f64>,
    r: f64,
    S: &Matrix2<f64>,
    h_s: f64,
) -> Matrix2<f64> {
    // integrate dS/dτ = −Ṡ in reversed time τ = t_end − t
    let f = |lin: (&Matrix2<f64>, &Vector2<f64>), S: &Matrix2<f64>| -riccati_rhs(lin.0, lin.1, Q, r, S);
    let k1 = f(lin_end, S);
    let k2 = f(lin_mid, &(S + k1 * (h_s / 2.0)));
    let k3 = f(lin_mid, &(S + k2 * (h_s / 2.0)));
    let k4 = f(lin_start, &(S + k3 * h_s));
    let next = S + (k1 + (k2 + k3) * 2.0 + k4) * (h_s / 6.0);
    (next + next.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{PendulumParams, State, linearize};

    fn upright(p: &PendulumParams) -> (Matrix2<f64>, Vector2<f64>) {
        linearize(p, &State::UPRIGHT)
    }

    #[test]
    fn gain_matches_the_closed_form() {
        // `docs/reference.md#lqr`: K₁ = mgl + sqrt((mgl)² + q1/r), independent of I
        for (m, l, b, i, q1, q2, r) in [
            (0.57288, 0.5, 0.1, None, 10.0, 1.0, 1.0),
            (1.0, 0.5, 0.1, Some(0.139625), 10.0, 1.0, 1.0),
            (0.6755, 0.5, 0.35, None, 3.0, 0.5, 2.0),
        ] {
            let p = PendulumParams::new(m, l, b, 0.0, 9.81, i);
            let (A, B) = upright(&p);
            let care = solve_care(&A, &B, &Matrix2::new(q1, 0.0, 0.0, q2), r).unwrap();
            let mgl = p.mgl();
            let k1 = mgl + (mgl * mgl + q1 / r).sqrt();
            assert!((care.K[0] - k1).abs() < 1e-9, "K1 {} vs {k1}", care.K[0]);
            assert!(care_residual(&A, &B, &Matrix2::new(q1, 0.0, 0.0, q2), r, &care.S) < 1e-9);
        }
    }

    #[test]
    fn matches_the_published_pendulum_gain() {
        // `docs/reference.md#lqr`: m 0.5, l 0.5, b 0.1, Q diag(10, 1), R 1 → K = [6.45434, 1.51975]
        let p = PendulumParams::new(0.5, 0.5, 0.1, 0.0, 9.81, None);
        let (A, B) = upright(&p);
        let care = solve_care(&A, &B, &Matrix2::new(10.0, 0.0, 0.0, 1.0), 1.0).unwrap();
        assert!((care.K[0] - 6.45434).abs() < 1e-5 && (care.K[1] - 1.51975).abs() < 1e-5, "{}", care.K);
    }

    #[test]
    fn agrees_with_backward_riccati_integration() {
        // independent iterative solution: integrate the differential Riccati equation to steady state
        let p = PendulumParams::reference_benchmark();
        let (A, B) = upright(&p);
        let Q = Matrix2::new(10.0, 0.0, 0.0, 1.0);
        let care = solve_care(&A, &B, &Q, 1.0).unwrap();
        let mut S = Matrix2::zeros();
        for _ in 0..20_000 {
            S = riccati_rk4_step((&A, &B), (&A, &B), (&A, &B), &Q, 1.0, &S, 1e-3);
        }
        assert!((S - care.S).amax() < 1e-8, "{S} vs {}", care.S);
    }

    #[test]
    fn closed_loop_is_stable_and_lyapunov_solves() {
        let p = PendulumParams::reference_benchmark();
        let (A, B) = upright(&p);
        let care = solve_care(&A, &B, &Matrix2::new(10.0, 0.0, 0.0, 1.0), 1.0).unwrap();
        let Acl = A - B * care.K;
        for ev in Acl.complex_eigenvalues().iter() {
            assert!(ev.re < 0.0);
        }
        let C = Matrix2::new(-1.0, 0.2, 0.2, -3.0);
        let P = solve_lyapunov(&Acl, &C).unwrap();
        assert!((Acl.transpose() * P + P * Acl - C).amax() < 1e-12);
        assert_eq!(solve_care(&A, &B, &Matrix2::identity(), 0.0), Err(RiccatiError::BadR(0.0)));
    }
}
