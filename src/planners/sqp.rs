//! A sparse SQP method for `min f(z) s.t. c(z) = 0, lo ≤ z ≤ hi` (Nocedal & Wright,
//! "Numerical Optimization", 2nd ed., ch. 18: line-search SQP; filter of Fletcher & Leyffer).
//!
//! ```text
//! QP:     min_d ½dᵀH̃d + ∇fᵀd + ρ·Σ(p + q)  s.t.  ∇c·d − p + q = −c,  p, q ≥ 0,  lo − z ≤ d ≤ hi − z
//!         (clarabel, interior point; the elastic slacks p, q keep it feasible far from a solution)
//! H̃:     ∇²L + ρ·(JᵀJ + Σ_active bounds eᵢeᵢᵀ) + δI — the exact Lagrangian Hessian made positive
//!         definite by an augmented-Lagrangian term that is constant on the QP's feasible set (so
//!         the step is the exact SQP step), ρ raised until a Cholesky factorisation succeeds;
//!         (then a shift δ ≤ 1e-2); where none does, each element is made PSD by clipping its eigenvalues
//! search: backtracking with a filter on (‖c‖₁, f) (Wächter & Biegler 2005; Armijo on f once nearly
//!         feasible), and a second-order correction when the full step is rejected (Maratos effect)
//! stop:   ‖c‖∞ ≤ tol and |∇fᵀd| ≤ tol·(1 + |f|)  (the predicted decrease of the QP step)
//! ```
//! Variables with `lo = hi` are fixed (an equality row in the QP). Why our own SQP on clarabel
//! rather than a packaged NLP solver: see `docs/planners.md`.

use super::{IterRecord, PlanError};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

/// A Hessian element: a dense block over a few variables.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Global indices of the block's variables.
    pub idx: Vec<usize>,
    /// The (symmetric) block.
    pub h: DMatrix<f64>,
}

/// A nonlinear program with equality constraints and simple bounds.
pub trait Nlp {
    /// Number of variables.
    fn n(&self) -> usize;
    /// Number of equality constraints.
    fn m(&self) -> usize;
    /// Lower and upper bounds of every variable.
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// Objective.
    fn f(&self, z: &[f64]) -> f64;
    /// Gradient of the objective.
    fn grad(&self, z: &[f64], g: &mut [f64]);
    /// Constraint values.
    fn c(&self, z: &[f64], c: &mut [f64]);
    /// Constraint Jacobian as (row, col, value) triplets.
    fn jac(&self, z: &[f64]) -> Vec<(usize, usize, f64)>;
    /// Elements of the Lagrangian Hessian ∇²f + Σλᵢ∇²cᵢ.
    fn hessian(&self, z: &[f64], lambda: &[f64]) -> Vec<Element>;
}

/// SQP settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SqpSettings {
    /// Iteration cap.
    pub max_iter: usize,
    /// Feasibility and step tolerance.
    pub tolerance: f64,
}

/// The result of an SQP solve.
#[derive(Debug, Clone, PartialEq)]
pub struct SqpResult {
    /// Final iterate.
    pub z: Vec<f64>,
    /// Final objective.
    pub f: f64,
    /// Final ‖c‖∞.
    pub violation: f64,
    /// Met the stopping test.
    pub converged: bool,
    /// One record per iteration.
    pub trace: Vec<IterRecord>,
}

const ARMIJO: f64 = 1e-4;
const DELTA: f64 = 1e-8;

fn norm1(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum()
}
fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// The QP Hessian `P = ∇²L + ρ·(JᵀJ + Σ_active eᵢeᵢᵀ) + δI` (upper triangle), padded to `nv` columns.
///
/// On `∇c·d = −c` and on the active bounds the added term is constant, so the QP step is the exact
/// SQP step; ρ grows until P is positive definite (Cholesky test), which happens for some ρ
/// whenever the Lagrangian Hessian is positive definite on that subspace (Finsler's lemma).
/// If ρ reaches its cap (far from a solution, or with large multipliers) the element-wise
/// convexification is used instead.
fn regularized(
    nlp: &dyn Nlp,
    z: &[f64],
    lambda: &[f64],
    jac: &[Vec<(usize, f64)>],
    nv: usize,
    rho: &mut f64,
    force_convex: bool,
) -> CscMatrix<f64> {
    let n = nlp.n();
    let (lo, hi) = nlp.bounds();
    let mut h = DMatrix::<f64>::zeros(n, n);
    let elements = nlp.hessian(z, lambda);
    for e in &elements {
        for (a, &i) in e.idx.iter().enumerate() {
            for (b, &j) in e.idx.iter().enumerate() {
                h[(i, j)] += e.h[(a, b)];
            }
        }
    }
    let mut jtj = DMatrix::<f64>::zeros(n, n);
    for row in jac {
        for &(i, vi) in row {
            for &(j, vj) in row {
                jtj[(i, j)] += vi * vj;
            }
        }
    }
    for i in (0..n).filter(|&i| (z[i] - lo[i]).abs() < 1e-6 || (hi[i] - z[i]).abs() < 1e-6) {
        jtj[(i, i)] += 1.0;
    }
    *rho = (*rho * 0.1).max(1e-6);
    if force_convex {
        return to_csc(&convexified(&elements, n), nv);
    }
    let mut delta = DELTA;
    let p = loop {
        let mut p = &h + &jtj * *rho;
        (0..n).for_each(|i| p[(i, i)] += delta);
        if p.clone().cholesky().is_some() {
            break p;
        }
        if *rho < RHO_MAX {
            *rho = (*rho * 10.0).min(RHO_MAX);
        } else if delta < DELTA_MAX {
            delta *= 10.0;
        } else {
            break convexified(&elements, n);
        }
    };
    to_csc(&p, nv)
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

/// The elastic QP step: variables [d, p, q], `∇c·d − p + q = −c`, `p, q ≥ 0`, cost + ρ·Σ(p + q).
fn qp_step(
    nlp: &dyn Nlp,
    z: &[f64],
    c: &[f64],
    g: &[f64],
    lambda: &[f64],
    rho: &mut f64,
    iteration: usize,
) -> Result<QpStep, PlanError> {
    let (n, m) = (nlp.n(), nlp.m());
    let nv = n + 2 * m;
    let mut jac: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
    for (r, col, v) in nlp.jac(z) {
        jac[r].push((col, v));
    }
    // the exact-Hessian (Newton) phase only near feasibility; the elastic phase's multipliers
    // make the Lagrangian Hessian a poor model far from it
    let newton = norm_inf(c) < NEWTON_PHASE;
    let mut out = solve_qp(nlp, z, c, g, &jac, regularized(nlp, z, lambda, &jac, nv, rho, !newton), iteration);
    if out.is_err() && newton {
        // the exact Hessian with a large ρ can be too ill-conditioned for the interior point
        out = solve_qp(nlp, z, c, g, &jac, regularized(nlp, z, lambda, &jac, nv, rho, true), iteration);
    }
    out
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

/// Filter margins and the Armijo constant of the f-type steps (Wächter & Biegler 2005).
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_F: f64 = 1e-5;

/// The filter: pairs (θ = ‖c‖₁, f) that later iterates must improve on.
#[derive(Default)]
struct Filter(Vec<(f64, f64)>);

impl Filter {
    fn acceptable(&self, theta: f64, f: f64) -> bool {
        self.0.iter().all(|&(tj, fj)| theta < (1.0 - GAMMA_THETA) * tj || f < fj - GAMMA_F * tj)
    }
    fn add(&mut self, theta: f64, f: f64) {
        self.0.retain(|&(tj, fj)| tj < theta || fj < f);
        self.0.push(((1.0 - GAMMA_THETA) * theta, f - GAMMA_F * theta));
    }
}

/// The current iterate.
struct Point {
    z: Vec<f64>,
    f: f64,
    c: Vec<f64>,
}

/// Solve the NLP from `z0` (which must satisfy the bounds).
pub fn solve(
    nlp: &dyn Nlp,
    z0: Vec<f64>,
    s: &SqpSettings,
    progress: &mut dyn FnMut(&IterRecord),
) -> Result<SqpResult, PlanError> {
    let (n, m) = (nlp.n(), nlp.m());
    let mut c = vec![0.0; m];
    nlp.c(&z0, &mut c);
    let mut pt = Point { f: nlp.f(&z0), z: z0, c };
    let (mut g, mut lambda, mut rho) = (vec![0.0; n], vec![0.0; m], 1.0);
    let theta_max = (10.0 * norm1(&pt.c)).max(1.0);
    let theta_min = 1e-4 * norm1(&pt.c).max(1.0);
    let mut filter = Filter::default();
    let mut trace = Vec::with_capacity(s.max_iter);
    for it in 1..=s.max_iter {
        nlp.grad(&pt.z, &mut g);
        let (d, lam, _) = qp_step(nlp, &pt.z, &pt.c, &g, &lambda, &mut rho, it)?;
        lambda = lam;
        let viol = norm_inf(&pt.c);
        let gd: f64 = g.iter().zip(&d).map(|(a, b)| a * b).sum();
        if viol <= s.tolerance && (gd.abs() <= s.tolerance * (1.0 + pt.f.abs()) || norm_inf(&d) <= 1e-12) {
            return Ok(SqpResult { z: pt.z, f: pt.f, violation: viol, converged: true, trace });
        }
        let ctx = Search { nlp, theta_max, theta_min, gd, lambda: &lambda, it };
        let (next, alpha, f_type) = ctx.run(&pt, &d, &filter, &mut rho)?;
        let theta = norm1(&pt.c);
        if !f_type {
            filter.add(theta, pt.f);
        }
        let rec = IterRecord {
            iteration: it,
            cost: next.f,
            regularization: rho,
            reduction: pt.f - next.f,
            reduction_ratio: (pt.f - next.f) / (alpha * gd).abs().max(f64::MIN_POSITIVE),
            step: alpha,
            infeasibility: norm_inf(&next.c),
        };
        progress(&rec);
        trace.push(rec);
        pt = next;
        if !pt.f.is_finite() {
            return Err(PlanError::Diverged { planner: "dircol", iteration: it, what: "cost" });
        }
    }
    let violation = norm_inf(&pt.c);
    Ok(SqpResult { z: pt.z, f: pt.f, violation, converged: false, trace })
}

/// One filter line search.
struct Search<'a> {
    nlp: &'a dyn Nlp,
    theta_max: f64,
    theta_min: f64,
    gd: f64,
    lambda: &'a [f64],
    it: usize,
}

impl Search<'_> {
    fn eval(&self, z: &[f64], step: &[f64], alpha: f64) -> Point {
        let (lo, hi) = self.nlp.bounds();
        let zt: Vec<f64> = (0..z.len()).map(|i| (z[i] + alpha * step[i]).clamp(lo[i], hi[i])).collect();
        let mut c = vec![0.0; self.nlp.m()];
        self.nlp.c(&zt, &mut c);
        Point { f: self.nlp.f(&zt), z: zt, c }
    }

    /// Is the trial acceptable? Returns Some(f_type) if so.
    fn accept(&self, pt: &Point, t: &Point, alpha: f64, filter: &Filter) -> Option<bool> {
        let (theta, theta_t) = (norm1(&pt.c), norm1(&t.c));
        if !t.f.is_finite() || theta_t > self.theta_max || !filter.acceptable(theta_t, t.f) {
            return None;
        }
        // IPOPT's switching condition: the step promises a decrease of f that dominates θ
        let f_type = self.gd < 0.0 && (theta <= self.theta_min || alpha * (-self.gd).powf(2.3) > theta.powf(1.1));
        if f_type {
            return (t.f <= pt.f + ARMIJO * alpha * self.gd).then_some(true);
        }
        (theta_t <= (1.0 - GAMMA_THETA) * theta || t.f <= pt.f - GAMMA_F * theta).then_some(false)
    }

    /// Backtracking from α = 1 with a second-order correction of the full step.
    fn run(&self, pt: &Point, d: &[f64], filter: &Filter, rho: &mut f64) -> Result<(Point, f64, bool), PlanError> {
        let mut alpha = 1.0;
        for k in 0..40 {
            let t = self.eval(&pt.z, d, alpha);
            if let Some(f_type) = self.accept(pt, &t, alpha, filter) {
                return Ok((t, alpha, f_type));
            }
            if k == 0 && norm1(&t.c) >= norm1(&pt.c) {
                // against the Maratos effect: d̂ with ∇c(z + d)·d̂ = −c(z + d)
                let g0 = vec![0.0; pt.z.len()];
                if let Ok((dhat, _, _)) = qp_step(self.nlp, &t.z, &t.c, &g0, self.lambda, rho, self.it) {
                    let soc = self.eval(&t.z, &dhat, 1.0);
                    if let Some(f_type) = self.accept(pt, &soc, 1.0, filter) {
                        return Ok((soc, 1.0, f_type));
                    }
                }
            }
            alpha *= 0.5;
        }
        Ok((self.eval(&pt.z, d, alpha), alpha, false))
    }
}
