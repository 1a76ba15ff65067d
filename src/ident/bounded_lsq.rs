//! Linear least squares with simple bounds, exactly:
//!
//! ```text
//! minimise ½‖Φ·p − y‖²   subject to   lo_i ≤ p_i ≤ hi_i      (±∞ for no bound)
//! ```
//! The reference (`model/system_identification.py`) hands this problem to
//! `scipy.optimize.least_squares(..., bounds=...)`, a trust-region reflective iteration that stops
//! at a tolerance. Here it is solved by an *exhaustive active-set* method, which is exact and
//! cheap for the few parameters of a pendulum model:
//!
//! 1. one Householder QR, `Φ = Q·R` (`R` is p×p), so `‖Φp − y‖² = ‖R·p − Qᵀy‖² + const` and every
//!    sub-problem below costs O(p³), independent of the number of samples;
//! 2. for every assignment of each bounded parameter to *free*, *at its lower bound* or *at its
//!    upper bound* (at most 3^k for k bounded parameters: 24 for the pendulum's J, F_v, F_c ≥ 0
//!    and |offset| ≤ 1), fix the clamped ones and solve the unconstrained problem in the free
//!    ones (a QR of the p×|free| block of `R`);
//! 3. keep the feasible candidate (free values within their bounds) of least cost.
//!
//! Why this is the optimum: with Φ of full column rank the objective is strictly convex, so the
//! constrained minimiser p* is unique. Its active set A (the bounds it touches, each at one end)
//! is one of the enumerated assignments, and for that assignment the sub-problem's unique
//! minimiser is p* itself (fixing A at p*'s values leaves a strictly convex problem whose
//! unconstrained minimum is p*, since the constraints not in A are inactive there). Every other
//! feasible candidate is a feasible point, so its cost is not below p*'s. No step sizes,
//! tolerances or iteration limits are involved, and the result satisfies the KKT conditions to
//! rounding (checked in the tests). The cost of Φ being ill conditioned is reported, not hidden:
//! [`LsqFit::condition`] is cond₂(Φ) = cond₂(R), from the singular values of R (working on R keeps
//! that conditioning; the normal equations would square it).

use super::error::IdentError;
use nalgebra::{DMatrix, DVector};

/// The most parameters enumerated (3^10 = 59 049 tiny solves at worst).
pub const MAX_PARAMS: usize = 10;
/// Above this condition number the regressor is treated as rank deficient.
pub const MAX_CONDITION: f64 = 1e12;

/// The solution and what it took.
#[derive(Debug, Clone, PartialEq)]
pub struct LsqFit {
    /// The parameters.
    pub p: Vec<f64>,
    /// Per parameter: `-1` at its lower bound, `1` at its upper bound, `0` free.
    pub active: Vec<i8>,
    /// ½‖Φp − y‖².
    pub cost: f64,
    /// cond₂(Φ).
    pub condition: f64,
    /// The upper-triangular factor R of Φ = QR (p×p), for covariances.
    pub r: DMatrix<f64>,
}

/// Solve `min ½‖Φp − y‖²` with `bounds[i] = (lo, hi)` (use `f64::INFINITY` for none).
///
/// # Errors
/// [`IdentError::Parameter`] for mismatched sizes, more than [`MAX_PARAMS`] parameters, fewer
/// rows than parameters or crossed bounds; [`IdentError::NotExcited`] when cond(Φ) exceeds
/// [`MAX_CONDITION`] (the parameters are not determined by the data).
pub fn solve_bounded(
    phi: &DMatrix<f64>,
    y: &DVector<f64>,
    bounds: &[(f64, f64)],
    hint: &'static str,
) -> Result<LsqFit, IdentError> {
    let (n, p) = phi.shape();
    let bad =
        |what: &'static str, v: String, acc: String| IdentError::Parameter { parameter: what, value: v, accepted: acc };
    if p == 0 || p > MAX_PARAMS || bounds.len() != p {
        return Err(bad("parameters", p.to_string(), format!("1 … {MAX_PARAMS}, one bound pair each")));
    }
    if y.len() != n || n < p {
        return Err(bad("samples", n.to_string(), format!("at least {p} rows, one measurement per row")));
    }
    if let Some((lo, hi)) = bounds.iter().find(|(lo, hi)| lo.is_nan() || hi.is_nan() || lo > hi) {
        return Err(bad("bounds", format!("[{lo}, {hi}]"), "lo ≤ hi".into()));
    }
    let qr = phi.clone().qr();
    let r = qr.r();
    let mut qty = y.clone();
    qr.q_tr_mul(&mut qty);
    let c = qty.rows(0, p).into_owned();
    let sv = r.clone().singular_values();
    let (smax, smin) = (sv.max(), sv.min());
    let condition = if smin > 0.0 { smax / smin } else { f64::INFINITY };
    if condition.is_nan() || condition > MAX_CONDITION {
        return Err(IdentError::NotExcited { condition, max: MAX_CONDITION, hint });
    }
    // the part of the residual outside Φ's column space, common to every candidate
    let outside = (y.norm_squared() - c.norm_squared()).max(0.0);
    let states: Vec<Vec<i8>> = bounds
        .iter()
        .map(|&(lo, hi)| {
            let mut s = vec![0];
            if lo.is_finite() {
                s.push(-1);
            }
            if hi.is_finite() && hi != lo {
                s.push(1);
            }
            s
        })
        .collect();
    let total: usize = states.iter().map(Vec::len).product();
    let mut best: Option<(f64, Vec<f64>, Vec<i8>)> = None;
    let mut choice = vec![0usize; p];
    for _ in 0..total {
        let active: Vec<i8> = (0..p).map(|i| states[i][choice[i]]).collect();
        if let Some((cost, x)) = candidate(&r, &c, bounds, &active)
            && best.as_ref().is_none_or(|(b, _, _)| cost < *b)
        {
            best = Some((cost, x, active));
        }
        for i in 0..p {
            choice[i] += 1;
            if choice[i] < states[i].len() {
                break;
            }
            choice[i] = 0;
        }
    }
    // The all-free candidate clamped is always feasible when some bound is finite, and the
    // all-free candidate is feasible when none is: a best candidate always exists.
    let (cost_r, p_best, active) = best.ok_or(IdentError::NotExcited { condition, max: MAX_CONDITION, hint })?;
    Ok(LsqFit { p: p_best, active, cost: 0.5 * (cost_r + outside), condition, r })
}

/// The sub-problem with `active` parameters at their bounds: `(‖R·p − c‖², p)` if feasible.
fn candidate(r: &DMatrix<f64>, c: &DVector<f64>, bounds: &[(f64, f64)], active: &[i8]) -> Option<(f64, Vec<f64>)> {
    let p = active.len();
    let mut x = vec![0.0; p];
    let free: Vec<usize> = (0..p).filter(|&i| active[i] == 0).collect();
    let mut rhs = c.clone();
    for i in 0..p {
        x[i] = match active[i] {
            -1 => bounds[i].0,
            1 => bounds[i].1,
            _ => continue,
        };
        rhs -= r.column(i) * x[i];
    }
    if !free.is_empty() {
        let block = r.select_columns(free.iter());
        let sol = block.svd(true, true).solve(&rhs, 0.0).ok()?;
        for (k, &i) in free.iter().enumerate() {
            let v = sol[k];
            if !v.is_finite() || v < bounds[i].0 || v > bounds[i].1 {
                return None;
            }
            x[i] = v;
        }
    }
    let residual = r * DVector::from_column_slice(&x) - c;
    Some((residual.norm_squared(), x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(seed: u64) -> (DMatrix<f64>, DVector<f64>) {
        let mut s = seed;
        let mut next = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let phi = DMatrix::from_fn(40, 4, |_, _| next());
        let y = DVector::from_fn(40, |_, _| 2.0 * next());
        (phi, y)
    }

    #[test]
    fn the_solution_satisfies_the_kkt_conditions() {
        let bounds = [(0.0, f64::INFINITY), (-0.1, 0.1), (f64::NEG_INFINITY, f64::INFINITY), (0.0, 0.05)];
        for seed in 0..50 {
            let (phi, y) = problem(seed);
            let fit = solve_bounded(&phi, &y, &bounds, "").unwrap();
            let x = DVector::from_column_slice(&fit.p);
            let grad = phi.transpose() * (&phi * &x - &y);
            for i in 0..4 {
                let (lo, hi) = bounds[i];
                assert!(fit.p[i] >= lo && fit.p[i] <= hi);
                match fit.active[i] {
                    0 => assert!(grad[i].abs() < 1e-10, "seed {seed}: free gradient {}", grad[i]),
                    -1 => assert!(grad[i] >= -1e-10, "seed {seed}: at lower bound, gradient {}", grad[i]),
                    _ => assert!(grad[i] <= 1e-10, "seed {seed}: at upper bound, gradient {}", grad[i]),
                }
            }
        }
    }

    #[test]
    fn without_bounds_it_is_ordinary_least_squares() {
        let (phi, y) = problem(3);
        let free = [(f64::NEG_INFINITY, f64::INFINITY); 4];
        let fit = solve_bounded(&phi, &y, &free, "").unwrap();
        let ols = phi.clone().svd(true, true).solve(&y, 0.0).unwrap();
        for i in 0..4 {
            assert!((fit.p[i] - ols[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn dependent_columns_are_refused() {
        let phi = DMatrix::from_fn(10, 2, |i, _| i as f64);
        let y = DVector::from_element(10, 1.0);
        let e = solve_bounded(&phi, &y, &[(0.0, 1.0); 2], "record more motion").unwrap_err().to_string();
        assert!(e.contains("does not excite") && e.contains("record more motion"), "{e}");
    }
}
