//! Sum-of-squares programs as semidefinite programs, solved by clarabel's PSD cones.
//!
//! A polynomial p(x̄) is SOS iff p = m(x̄)ᵀ·Q·m(x̄) for some Q ⪰ 0 (Parrilo 2000), m a monomial
//! basis. Each SOS polynomial of the program (a multiplier, or a constraint "p is SOS") gets a
//! Gram matrix Q whose upper triangle is a block of decision variables, and each constraint
//! "p is SOS" becomes the linear equations coeff_α(p) = Σ_{mᵢmⱼ = α} Qᵢⱼ, one per monomial α.
//! In clarabel's form (min cᵀz s.t. Az + s = b, s ∈ K) the equations are a zero cone, ρ ≥ 0 a
//! non-negative cone, and each Gram matrix a `PSDTriangleConeT`, whose vector is the upper
//! triangle column by column with the off-diagonal entries times √2.
//!
//! Needs the `sos` feature (clarabel's `sdp-openblas`, Debian's `libopenblas-dev`); without it
//! [`SosProgram::solve`] returns [`SdpError::NotBuilt`].

use super::poly::{LinPoly, LinTerm, Mono, mono_mul, monomials_up_to, newton_basis};
use std::collections::BTreeMap;

/// Why an SDP gave no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SdpError {
    /// This binary was built without the SDP solver.
    #[error(
        "this build has no SDP solver: rebuild with `--features sos` (needs Debian's OpenBLAS: apt-get install libopenblas-dev libgfortran-12-dev)"
    )]
    NotBuilt,
    /// clarabel refused the problem data.
    #[error("the SDP solver refused the problem: {0}")]
    Setup(String),
}

/// How the solver ended.
#[derive(Debug, Clone, PartialEq)]
pub enum SdpStatus {
    /// Solved to the solver's full accuracy.
    Solved,
    /// Primal infeasible (also at reduced accuracy): no polynomials satisfy the constraints.
    Infeasible,
    /// Anything else (reduced accuracy, iteration limit, numerical trouble), as clarabel names it.
    Other(String),
}

impl std::fmt::Display for SdpStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SdpStatus::Solved => f.write_str("solved"),
            SdpStatus::Infeasible => f.write_str("infeasible"),
            SdpStatus::Other(s) => write!(f, "{s}"),
        }
    }
}

/// The solver's answer.
#[derive(Debug, Clone)]
pub struct SdpSolution {
    /// How it ended.
    pub status: SdpStatus,
    /// The decision variables.
    pub z: Vec<f64>,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// A Gram matrix: `size` basis monomials, variables `first ..` (upper triangle, column-major).
#[derive(Debug, Clone)]
struct Gram {
    first: usize,
    basis: Vec<Mono>,
}

impl Gram {
    /// Index of the variable Qᵢⱼ (i ≤ j).
    fn var(&self, i: usize, j: usize) -> usize {
        self.first + j * (j + 1) / 2 + i
    }

    /// m(x̄)ᵀ·Q·m(x̄) as a linear polynomial in the Gram variables.
    fn poly(&self) -> LinPoly {
        let mut terms = Vec::new();
        for j in 0..self.basis.len() {
            for i in 0..=j {
                let coef = if i == j { 1.0 } else { 2.0 };
                terms.push(LinTerm { mono: mono_mul(self.basis[i], self.basis[j]), var: Some(self.var(i, j)), coef });
            }
        }
        LinPoly { terms }
    }
}

/// A sum-of-squares program over polynomials in x̄.
#[derive(Debug, Clone, Default)]
pub struct SosProgram {
    n_vars: usize,
    grams: Vec<Gram>,
    /// Equations Σ aᵢzᵢ = b.
    equalities: Vec<(Vec<(usize, f64)>, f64)>,
    nonneg: Vec<usize>,
    cost: Vec<(usize, f64)>,
}

impl SosProgram {
    /// An empty program.
    pub fn new() -> Self {
        Self::default()
    }

    /// A new scalar decision variable.
    pub fn new_var(&mut self) -> usize {
        self.n_vars += 1;
        self.n_vars - 1
    }

    /// A free polynomial of degree ≤ d (one variable per monomial), as Drake's `NewFreePolynomial`.
    pub fn free_poly(&mut self, d: u32) -> LinPoly {
        let mut terms = Vec::new();
        for m in monomials_up_to(d) {
            let v = self.new_var();
            terms.push(LinTerm { mono: m, var: Some(v), coef: 1.0 });
        }
        LinPoly { terms }
    }

    fn new_gram(&mut self, basis: Vec<Mono>) -> Gram {
        let n = basis.len();
        let g = Gram { first: self.n_vars, basis };
        self.n_vars += n * (n + 1) / 2;
        self.grams.push(g.clone());
        g
    }

    /// An SOS polynomial of degree d: a Gram matrix over all monomials of degree ≤ d/2, as
    /// Drake's `NewSosPolynomial(vars, d)`.
    pub fn sos_poly(&mut self, d: u32) -> LinPoly {
        self.new_gram(monomials_up_to(d / 2)).poly()
    }

    /// Constrain p to be SOS (a Gram matrix over its [`newton_basis`], and the coefficient
    /// equations), as Drake's `AddSosConstraint`.
    pub fn add_sos(&mut self, p: &LinPoly) {
        let gram = self.new_gram(newton_basis(&p.support()));
        let diff = p
            .clone()
            .plus(&LinPoly { terms: gram.poly().terms.iter().map(|t| LinTerm { coef: -t.coef, ..*t }).collect() });
        let mut rows: BTreeMap<Mono, (BTreeMap<usize, f64>, f64)> = BTreeMap::new();
        for t in &diff.terms {
            let row = rows.entry(t.mono).or_default();
            match t.var {
                Some(v) => *row.0.entry(v).or_insert(0.0) += t.coef,
                None => row.1 -= t.coef,
            }
        }
        for (_, (a, b)) in rows {
            let a: Vec<(usize, f64)> = a.into_iter().filter(|(_, c)| *c != 0.0).collect();
            if !a.is_empty() || b != 0.0 {
                self.equalities.push((a, b));
            }
        }
    }

    /// Constrain z ≥ 0.
    pub fn add_nonneg(&mut self, var: usize) {
        self.nonneg.push(var);
    }

    /// Minimise Σ cᵢzᵢ (add to the cost).
    pub fn minimise(&mut self, var: usize, c: f64) {
        self.cost.push((var, c));
    }

    /// Number of decision variables.
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Sizes of the Gram matrices, in the order they were made.
    pub fn gram_sizes(&self) -> Vec<usize> {
        self.grams.iter().map(|g| g.basis.len()).collect()
    }

    /// Number of coefficient equations.
    pub fn n_equalities(&self) -> usize {
        self.equalities.len()
    }

    /// Solve with clarabel.
    #[cfg(feature = "sos")]
    pub fn solve(&self) -> Result<SdpSolution, SdpError> {
        use clarabel::algebra::CscMatrix;
        use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
        let n = self.n_vars;
        let (mut ri, mut ci, mut vals, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut cones = Vec::new();
        for (row, (a, rhs)) in self.equalities.iter().enumerate() {
            for &(v, c) in a {
                ri.push(row);
                ci.push(v);
                vals.push(c);
            }
            b.push(*rhs);
        }
        if !self.equalities.is_empty() {
            cones.push(SupportedConeT::ZeroConeT(self.equalities.len()));
        }
        for &v in &self.nonneg {
            ri.push(b.len());
            ci.push(v);
            vals.push(-1.0);
            b.push(0.0);
        }
        if !self.nonneg.is_empty() {
            cones.push(SupportedConeT::NonnegativeConeT(self.nonneg.len()));
        }
        let sqrt2 = std::f64::consts::SQRT_2;
        for g in &self.grams {
            let k = g.basis.len();
            for j in 0..k {
                for i in 0..=j {
                    ri.push(b.len());
                    ci.push(g.var(i, j));
                    vals.push(if i == j { -1.0 } else { -sqrt2 });
                    b.push(0.0);
                }
            }
            cones.push(SupportedConeT::PSDTriangleConeT(k));
        }
        let a = CscMatrix::new_from_triplets(b.len(), n, ri, ci, vals);
        let p = CscMatrix::zeros((n, n));
        let mut q = vec![0.0; n];
        for &(v, c) in &self.cost {
            q[v] += c;
        }
        let settings =
            DefaultSettingsBuilder::default().verbose(false).build().map_err(|e| SdpError::Setup(e.to_string()))?;
        let mut solver =
            DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| SdpError::Setup(format!("{e:?}")))?;
        solver.solve();
        let status = match solver.solution.status {
            SolverStatus::Solved => SdpStatus::Solved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => SdpStatus::Infeasible,
            s => SdpStatus::Other(format!("{s:?}")),
        };
        Ok(SdpSolution { status, z: solver.solution.x.clone(), iterations: solver.solution.iterations })
    }

    /// Without the `sos` feature there is no solver.
    #[cfg(not(feature = "sos"))]
    pub fn solve(&self) -> Result<SdpSolution, SdpError> {
        Err(SdpError::NotBuilt)
    }
}

#[cfg(all(test, feature = "sos"))]
mod tests {
    use super::*;
    use crate::roa::poly::Poly;

    #[test]
    fn a_square_sum_is_feasible_and_a_negative_polynomial_is_not() {
        let x = Poly::var(0);
        let y = Poly::var(1);
        // (x² − y)² + y² ≥ 0 is SOS.
        let p = x.mul(&x).sub(&y).pow(2).add(&y.mul(&y));
        let mut prog = SosProgram::new();
        prog.add_sos(&LinPoly::known(&p));
        assert_eq!(prog.solve().unwrap().status, SdpStatus::Solved);
        // x² − 1 is negative at 0: not SOS.
        let mut prog = SosProgram::new();
        prog.add_sos(&LinPoly::known(&x.mul(&x).sub(&Poly::constant(1.0))));
        assert_eq!(prog.solve().unwrap().status, SdpStatus::Infeasible);
    }

    #[test]
    fn the_largest_gamma_under_a_quartic_is_its_minimum() {
        // max γ s.t. x⁴ − 3x² + 1 − γ SOS: the minimum of x⁴ − 3x² + 1 is 1 − 9/4 = −1.25.
        let x = Poly::var(0);
        let p = x.pow(4).sub(&x.pow(2).scale(3.0)).add(&Poly::constant(1.0));
        let mut prog = SosProgram::new();
        let g = prog.new_var();
        prog.add_sos(&LinPoly::known(&p).plus(&LinPoly::var_times(g, &Poly::constant(-1.0))));
        prog.minimise(g, -1.0);
        let s = prog.solve().unwrap();
        assert_eq!(s.status, SdpStatus::Solved);
        assert!((s.z[g] + 1.25).abs() < 1e-6, "γ = {}", s.z[g]);
    }
}
