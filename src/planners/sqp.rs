//! A sparse SQP method for `min f(z) s.t. c(z) = 0, lo ≤ z ≤ hi` (Nocedal & Wright,
//! "Numerical Optimization", 2nd ed., ch. 18: line-search SQP; filter of Fletcher & Leyffer).
//!
//! ```text
//! QP:     min_d ½dᵀH̃d + ∇fᵀd  s.t.  ∇c·d = −c,  lo − z ≤ d ≤ hi − z  (step in [`super::qpstep`]:
//!         sparse KKT + primal–dual active set [`super::kkt`]; clarabel's elastic QP
//!         `∇c·d − p + q = −c`, p, q ≥ 0, weight 1e3 only as a fallback)
//! H̃:     ∇²L + ρ·(JᵀJ + Σ_active bounds eᵢeᵢᵀ) + δI — the exact Lagrangian Hessian made positive
//!         definite by an augmented-Lagrangian term that is constant on the QP's feasible set (so
//!         the step is the exact SQP step), ρ raised until the KKT inertia is right (then a
//!         shift δ ≤ 1e-2); where none is, each element is made PSD by clipping its eigenvalues
//! search: backtracking with a filter on (‖c‖₁, f) (Wächter & Biegler 2005; Armijo on f once nearly
//!         feasible), and when the full step is rejected a second-order correction (Maratos effect),
//!         then a pure feasibility step ∇c·d̂ = −c (ends stalls at tiny α near the solution)
//! stop:   ‖c‖∞ ≤ tol and |∇fᵀd| ≤ tol·(1 + |f|)  (the predicted decrease of the QP step)
//! ```
//! Variables with `lo = hi` are fixed (an equality row in the QP). Why our own SQP on clarabel
//! rather than a packaged NLP solver: see `docs/planners.md`.

use super::nlp::{Nlp, norm_inf};
use super::qpstep::qp_step;
use super::{IterRecord, PlanError};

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

fn norm1(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum()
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
                // then a pure feasibility step from z: ∇c(z)·d̂ = −c(z), the shortest in the QP metric
                if let Ok((dfeas, _, _)) = qp_step(self.nlp, &pt.z, &pt.c, &g0, self.lambda, rho, self.it) {
                    let t = self.eval(&pt.z, &dfeas, 1.0);
                    if let Some(f_type) = self.accept(pt, &t, 1.0, filter) {
                        return Ok((t, 1.0, f_type));
                    }
                }
            }
            alpha *= 0.5;
        }
        Ok((self.eval(&pt.z, d, alpha), alpha, false))
    }
}
