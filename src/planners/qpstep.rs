//! The QP step of the SQP method ([`super::sqp`]).
//!
//! ```text
//! Newton phase (‖c‖∞ < 1e-2):  P = ∇²L + ρ·(JᵀJ + Σ_active eᵢeᵢᵀ) + δI, sparse (upper triplets),
//!     QP  min ½dᵀPd + ∇fᵀd  s.t.  ∇c·d = −c,  lo − z ≤ d ≤ hi − z  by the active-set KKT solver of
//!     [`super::kkt`]; the added term is constant on the QP's feasible set (the exact SQP step);
//!     ρ ×10 (≤ 1e6), then δ ×10 (≤ 1e-2), while the KKT inertia is wrong (the retries reuse
//!     the AMD orderings); the QP's λ is returned less its augmented part ρ·J·d (= −ρc), so the
//!     next ∇²L uses the multipliers of the NLP
//! otherwise (or if that fails): each Hessian element made PSD by clipping its eigenvalues, the
//!     same QP by the KKT solver; if that fails too, the elastic QP  ∇c·d − p + q = −c,  p, q ≥ 0,
//!     cost + 1e3·Σ(p + q)  by clarabel (interior point; always feasible)
//! ```

use super::PlanError;
use super::kkt::{BoundedQp, Orderings, QpFail};
use super::nlp::{Element, Nlp, norm_inf};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

const DELTA: f64 = 1e-8;

/// The QP step at z (ρ: the augmented-Lagrangian weight, carried between iterations).
pub(super) fn qp_step(
    nlp: &dyn Nlp,
    z: &[f64],
    c: &[f64],
    g: &[f64],
    lambda: &[f64],
    rho: &mut f64,
    iteration: usize,
) -> Result<QpStep, PlanError> {
    let (n, m) = (nlp.n(), nlp.m());
    let mut jac: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
    for (r, col, v) in nlp.jac(z) {
        jac[r].push((col, v));
    }
    *rho = (*rho * 0.1).max(1e-6);
    // the exact-Hessian (Newton) phase only near feasibility; the elastic phase's multipliers
    // make the Lagrangian Hessian a poor model far from it
    let elements = nlp.hessian(z, lambda);
    if norm_inf(c) < NEWTON_PHASE
        && let Some(step) = newton_step(nlp, z, c, g, &jac, &elements, rho)
    {
        return Ok(step);
    }
    let p = convexified(&elements, n);
    let (lo, hi) = nlp.bounds();
    let dlo: Vec<f64> = (0..n).map(|i| lo[i] - z[i]).collect();
    let dhi: Vec<f64> = (0..n).map(|i| hi[i] - z[i]).collect();
    let t = upper_triplets(&p);
    if let Ok((d, lam)) = (BoundedQp { p: &t, jac: &jac, g, c, lo: &dlo, hi: &dhi }).solve() {
        return Ok((d, lam, 0.0));
    }
    solve_qp(nlp, z, c, g, &jac, to_csc(&p, n + 2 * m), iteration)
}

/// The Newton-phase step by the sparse active-set KKT solver; None if it fails.
fn newton_step(
    nlp: &dyn Nlp,
    z: &[f64],
    c: &[f64],
    g: &[f64],
    jac: &[Vec<(usize, f64)>],
    elements: &[Element],
    rho: &mut f64,
) -> Option<QpStep> {
    let n = nlp.n();
    let (lo, hi) = nlp.bounds();
    let mut h = Vec::new();
    for e in elements {
        for (a, &i) in e.idx.iter().enumerate() {
            for (b, &j) in e.idx.iter().enumerate().filter(|&(_, &j)| i <= j) {
                h.push((i, j, e.h[(a, b)]));
            }
        }
    }
    let mut aug = Vec::new();
    for row in jac {
        for &(i, vi) in row {
            aug.extend(row.iter().filter(|&&(j, _)| i <= j).map(|&(j, vj)| (i, j, vi * vj)));
        }
    }
    aug.extend((0..n).filter(|&i| (z[i] - lo[i]).abs() < 1e-6 || (hi[i] - z[i]).abs() < 1e-6).map(|i| (i, i, 1.0)));
    let dlo: Vec<f64> = (0..n).map(|i| lo[i] - z[i]).collect();
    let dhi: Vec<f64> = (0..n).map(|i| hi[i] - z[i]).collect();
    let mut delta = DELTA;
    let mut orderings = Orderings::default();
    loop {
        let r = *rho;
        let p: Vec<_> = h
            .iter()
            .copied()
            .chain(aug.iter().map(|&(i, j, v)| (i, j, r * v)))
            .chain((0..n).map(|i| (i, i, delta)))
            .collect();
        let qp = BoundedQp { p: &p, jac, g, c, lo: &dlo, hi: &dhi };
        match qp.solve_cached(&mut orderings) {
            Ok((d, mut lam)) => {
                // the QP's λ holds the augmented term ρ·J·d (= −ρc): remove it for ∇²L
                for (l, row) in lam.iter_mut().zip(jac) {
                    *l += r * row.iter().map(|&(j, v)| v * d[j]).sum::<f64>();
                }
                return Some((d, lam, 0.0));
            }
            Err(QpFail::Inertia) if *rho < RHO_MAX => *rho = (*rho * 10.0).min(RHO_MAX),
            Err(QpFail::Inertia) if delta < DELTA_MAX => delta *= 10.0,
            Err(_) => return None,
        }
    }
}

/// The nonzero upper-triangle entries of a dense symmetric matrix.
fn upper_triplets(p: &DMatrix<f64>) -> Vec<(usize, usize, f64)> {
    let n = p.nrows();
    (0..n)
        .flat_map(|j| (0..=j).map(move |i| (i, j)))
        .filter(|&(i, j)| p[(i, j)] != 0.0)
        .map(|(i, j)| (i, j, p[(i, j)]))
        .collect()
}

fn to_csc(p: &DMatrix<f64>, nv: usize) -> CscMatrix<f64> {
    let n = p.nrows();
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..=j {
            if p[(i, j)] != 0.0 {
                rows.push(i);
                cols.push(j);
                vals.push(p[(i, j)]);
            }
        }
    }
    CscMatrix::new_from_triplets(nv, nv, rows, cols, vals)
}

/// The fallback far from a solution: every element made positive semidefinite by clipping its
/// negative eigenvalues (a sparsity-preserving convexification), plus δI.
fn convexified(elements: &[Element], n: usize) -> DMatrix<f64> {
    let mut p = DMatrix::<f64>::identity(n, n) * DELTA;
    for e in elements {
        let eig = nalgebra::SymmetricEigen::new(e.h.clone());
        let d = DMatrix::from_diagonal(&eig.eigenvalues.map(|l| l.max(0.0)));
        let h = &eig.eigenvectors * d * eig.eigenvectors.transpose();
        for (a, &i) in e.idx.iter().enumerate() {
            for (b, &j) in e.idx.iter().enumerate() {
                p[(i, j)] += h[(a, b)];
            }
        }
    }
    p
}

/// Constraint violation below which the exact Hessian is tried.
const NEWTON_PHASE: f64 = 1e-2;

/// Cap of the augmented-Lagrangian weight before a diagonal shift is used instead.
const RHO_MAX: f64 = 1e6;
/// Cap of the diagonal (Levenberg) shift before the element-wise convexification is used.
const DELTA_MAX: f64 = 1e-2;

/// Weight of the elastic slacks: the QP is always feasible (SNOPT's elastic mode).
const ELASTIC: f64 = 1e3;

/// A QP step: the primal step, λ of the linearised constraints, and ‖c + ∇c·d‖₁ (elastic residual).
type QpStep = (Vec<f64>, Vec<f64>, f64);

/// Triplets (row, col, value) and right-hand sides of the QP's constraint rows.
#[derive(Default)]
struct Rows {
    t: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
}

impl Rows {
    fn push(&mut self, entries: &[(usize, f64)], rhs: f64) {
        let r = self.b.len();
        self.t.extend(entries.iter().map(|&(c, v)| (r, c, v)));
        self.b.push(rhs);
    }
}

/// The QP's constraint matrix and right-hand side: (A, b, number of equality rows).
fn qp_rows(nlp: &dyn Nlp, z: &[f64], c: &[f64], jac: &[Vec<(usize, f64)>]) -> (CscMatrix<f64>, Vec<f64>, usize) {
    let (n, m) = (nlp.n(), nlp.m());
    let nv = n + 2 * m;
    let (lo, hi) = nlp.bounds();
    let mut rows = Rows::default();
    for (r, e) in jac.iter().enumerate() {
        let mut e = e.clone();
        e.push((n + r, -1.0));
        e.push((n + m + r, 1.0));
        rows.push(&e, -c[r]);
    }
    for i in (0..n).filter(|&i| lo[i] == hi[i]) {
        rows.push(&[(i, 1.0)], 0.0);
    }
    let n_eq = rows.b.len();
    for i in (0..n).filter(|&i| lo[i] < hi[i]) {
        if hi[i].is_finite() {
            rows.push(&[(i, 1.0)], hi[i] - z[i]);
        }
        if lo[i].is_finite() {
            rows.push(&[(i, -1.0)], z[i] - lo[i]);
        }
    }
    for j in n..nv {
        rows.push(&[(j, -1.0)], 0.0);
    }
    let n_rows = rows.b.len();
    let (r, cidx, v) = rows.t.into_iter().fold((Vec::new(), Vec::new(), Vec::new()), |mut acc, (a, b, x)| {
        acc.0.push(a);
        acc.1.push(b);
        acc.2.push(x);
        acc
    });
    (CscMatrix::new_from_triplets(n_rows, nv, r, cidx, v), rows.b, n_eq)
}

fn solve_qp(
    nlp: &dyn Nlp,
    z: &[f64],
    c: &[f64],
    g: &[f64],
    jac: &[Vec<(usize, f64)>],
    p: CscMatrix<f64>,
    iteration: usize,
) -> Result<QpStep, PlanError> {
    let (n, m) = (nlp.n(), nlp.m());
    let mut q = g.to_vec();
    q.extend(std::iter::repeat_n(ELASTIC, 2 * m));
    let (a, b, n_eq) = qp_rows(nlp, z, c, jac);
    let n_rows = b.len();
    let cones = [SupportedConeT::ZeroConeT(n_eq), SupportedConeT::NonnegativeConeT(n_rows - n_eq)];
    let qp_err = |status: String| PlanError::Qp { iteration, status };
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .map_err(|e| qp_err(e.to_string()))?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| qp_err(e.to_string()))?;
    solver.solve();
    match solver.solution.status {
        // an inexact step is still a direction; the line search judges it
        SolverStatus::Solved
        | SolverStatus::AlmostSolved
        | SolverStatus::InsufficientProgress
        | SolverStatus::MaxIterations => {}
        s => return Err(qp_err(format!("{s:?}"))),
    }
    let x = &solver.solution.x;
    let residual = (0..m).map(|r| (x[n + r] - x[n + m + r]).abs()).sum();
    Ok((x[..n].to_vec(), solver.solution.z[..m].to_vec(), residual))
}
