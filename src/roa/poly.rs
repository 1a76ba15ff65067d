//! Polynomials in the two shifted states x̄ = (x̄₀, x̄₁) = (θ − π, θ̇), for the SOS programs.
//!
//! [`Poly`] has real coefficients; [`LinPoly`] has coefficients that are affine in the decision
//! variables of an SOS program (`c(x̄) + Σₖ zₖ·pₖ(x̄)`), which is all the reference's programs
//! need: every product in them has one known factor. [`newton_basis`] is the monomial basis a
//! Gram matrix of an SOS polynomial needs (Reznick's half Newton polytope: a monomial m can occur
//! in a square-sum decomposition of p only if 2m lies in the convex hull of p's exponents), as
//! Drake's `ConstructMonomialBasis` chooses it for `AddSosConstraint`.

use std::collections::BTreeMap;

/// A monomial x̄₀^i·x̄₁^j as its exponents (i, j).
pub type Mono = (u32, u32);

/// The product of two monomials.
pub fn mono_mul(a: Mono, b: Mono) -> Mono {
    (a.0 + b.0, a.1 + b.1)
}

/// A polynomial with real coefficients (zero terms are dropped).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Poly {
    /// Coefficient of each monomial.
    pub terms: BTreeMap<Mono, f64>,
}

impl Poly {
    /// The constant `c`.
    pub fn constant(c: f64) -> Self {
        Self::monomial((0, 0), c)
    }

    /// `c·m`.
    pub fn monomial(m: Mono, c: f64) -> Self {
        let mut p = Self::default();
        p.add_term(m, c);
        p
    }

    /// x̄ᵢ (i = 0 or 1).
    pub fn var(i: usize) -> Self {
        Self::monomial(if i == 0 { (1, 0) } else { (0, 1) }, 1.0)
    }

    fn add_term(&mut self, m: Mono, c: f64) {
        if c == 0.0 {
            return;
        }
        let e = self.terms.entry(m).or_insert(0.0);
        *e += c;
        if *e == 0.0 {
            self.terms.remove(&m);
        }
    }

    /// self + other.
    pub fn add(&self, other: &Poly) -> Poly {
        let mut out = self.clone();
        for (m, c) in &other.terms {
            out.add_term(*m, *c);
        }
        out
    }

    /// self − other.
    pub fn sub(&self, other: &Poly) -> Poly {
        self.add(&other.scale(-1.0))
    }

    /// k·self.
    pub fn scale(&self, k: f64) -> Poly {
        let mut out = Poly::default();
        for (m, c) in &self.terms {
            out.add_term(*m, c * k);
        }
        out
    }

    /// self·other.
    pub fn mul(&self, other: &Poly) -> Poly {
        let mut out = Poly::default();
        for (ma, ca) in &self.terms {
            for (mb, cb) in &other.terms {
                out.add_term(mono_mul(*ma, *mb), ca * cb);
            }
        }
        out
    }

    /// selfⁿ.
    pub fn pow(&self, n: u32) -> Poly {
        (0..n).fold(Poly::constant(1.0), |acc, _| acc.mul(self))
    }

    /// ∂self/∂x̄ᵢ.
    pub fn deriv(&self, i: usize) -> Poly {
        let mut out = Poly::default();
        for (&(a, b), &c) in &self.terms {
            if i == 0 && a > 0 {
                out.add_term((a - 1, b), c * f64::from(a));
            } else if i == 1 && b > 0 {
                out.add_term((a, b - 1), c * f64::from(b));
            }
        }
        out
    }

    /// Value at x̄.
    pub fn eval(&self, x: [f64; 2]) -> f64 {
        self.terms.iter().map(|(&(a, b), c)| c * x[0].powi(a as i32) * x[1].powi(b as i32)).sum()
    }

    /// Total degree (0 for the zero polynomial).
    pub fn degree(&self) -> u32 {
        self.terms.keys().map(|m| m.0 + m.1).max().unwrap_or(0)
    }
}

/// One term of a [`LinPoly`]: `coef·m`, times decision variable `var` (or 1 when `None`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinTerm {
    /// The monomial.
    pub mono: Mono,
    /// The decision variable multiplying it (`None`: a known coefficient).
    pub var: Option<usize>,
    /// The coefficient.
    pub coef: f64,
}

/// A polynomial whose coefficients are affine in decision variables, as a list of terms
/// (repeated (monomial, variable) pairs add up).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinPoly {
    /// The terms.
    pub terms: Vec<LinTerm>,
}

impl LinPoly {
    /// A known polynomial.
    pub fn known(p: &Poly) -> Self {
        Self { terms: p.terms.iter().map(|(&mono, &coef)| LinTerm { mono, var: None, coef }).collect() }
    }

    /// `z·p` for decision variable z.
    pub fn var_times(var: usize, p: &Poly) -> Self {
        Self { terms: p.terms.iter().map(|(&mono, &coef)| LinTerm { mono, var: Some(var), coef }).collect() }
    }

    /// self + other.
    pub fn plus(mut self, other: &LinPoly) -> Self {
        self.terms.extend_from_slice(&other.terms);
        self
    }

    /// self·p for a known p.
    pub fn mul(&self, p: &Poly) -> Self {
        let mut terms = Vec::with_capacity(self.terms.len() * p.terms.len());
        for t in &self.terms {
            for (&m, &c) in &p.terms {
                terms.push(LinTerm { mono: mono_mul(t.mono, m), var: t.var, coef: t.coef * c });
            }
        }
        Self { terms }
    }

    /// The monomials with a term (known or not), sorted.
    pub fn support(&self) -> Vec<Mono> {
        let mut s: Vec<Mono> = self.terms.iter().filter(|t| t.coef != 0.0).map(|t| t.mono).collect();
        s.sort_unstable();
        s.dedup();
        s
    }

    /// Total degree of the support.
    pub fn degree(&self) -> u32 {
        self.support().iter().map(|m| m.0 + m.1).max().unwrap_or(0)
    }

    /// The known polynomial this is once the decision variables take the values `z`.
    pub fn evaluate(&self, z: &[f64]) -> Poly {
        let mut p = Poly::default();
        for t in &self.terms {
            let k = t.var.map_or(1.0, |v| z[v]);
            p.add_term(t.mono, t.coef * k);
        }
        p
    }
}

/// All monomials of total degree ≤ d, ordered by degree, then by descending power of x̄₀
/// (1, x̄₀, x̄₁, x̄₀², x̄₀x̄₁, x̄₁², …).
pub fn monomials_up_to(d: u32) -> Vec<Mono> {
    (0..=d).flat_map(|k| (0..=k).rev().map(move |i| (i, k - i))).collect()
}

/// The convex hull of points (Andrew's monotone chain), counter-clockwise, no collinear points.
fn hull(points: &[Mono]) -> Vec<(i64, i64)> {
    let mut p: Vec<(i64, i64)> = points.iter().map(|&(a, b)| (i64::from(a), i64::from(b))).collect();
    p.sort_unstable();
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (i64, i64), a: (i64, i64), b: (i64, i64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut lower: Vec<(i64, i64)> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<(i64, i64)> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Whether the point q lies in the convex polygon `h` (counter-clockwise; a segment or a point
/// when it has fewer than 3 vertices).
fn in_hull(h: &[(i64, i64)], q: (i64, i64)) -> bool {
    match h.len() {
        0 => false,
        1 => h[0] == q,
        2 => {
            let (a, b) = (h[0], h[1]);
            let cross = (b.0 - a.0) * (q.1 - a.1) - (b.1 - a.1) * (q.0 - a.0);
            cross == 0 && q.0 >= a.0.min(b.0) && q.0 <= a.0.max(b.0) && q.1 >= a.1.min(b.1) && q.1 <= a.1.max(b.1)
        }
        n => (0..n).all(|i| {
            let (a, b) = (h[i], h[(i + 1) % n]);
            (b.0 - a.0) * (q.1 - a.1) - (b.1 - a.1) * (q.0 - a.0) >= 0
        }),
    }
}

/// The monomial basis of a Gram matrix for an SOS polynomial with this support: the monomials
/// m with 2m in the convex hull of the support (in [`monomials_up_to`] order).
pub fn newton_basis(support: &[Mono]) -> Vec<Mono> {
    let h = hull(support);
    let d = support.iter().map(|m| m.0 + m.1).max().unwrap_or(0);
    monomials_up_to(d / 2).into_iter().filter(|&(a, b)| in_hull(&h, (2 * i64::from(a), 2 * i64::from(b)))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_derivatives_and_values_agree() {
        let x = Poly::var(0);
        let y = Poly::var(1);
        let p = x.mul(&x).add(&y.scale(3.0)).sub(&Poly::constant(1.0)); // x² + 3y − 1
        let q = p.mul(&x); // x³ + 3xy − x
        let at = [0.7, -1.3];
        assert!((q.eval(at) - p.eval(at) * at[0]).abs() < 1e-12);
        assert!((q.deriv(0).eval(at) - (3.0 * 0.49 + 3.0 * at[1] - 1.0)).abs() < 1e-12);
        assert!((q.deriv(1).eval(at) - 3.0 * at[0]).abs() < 1e-12);
        assert_eq!(q.degree(), 3);
        assert_eq!(x.add(&y).pow(2).terms.get(&(1, 1)), Some(&2.0));
    }

    #[test]
    fn a_linear_polynomial_evaluates_to_its_known_value() {
        let x = Poly::var(0);
        let lp = LinPoly::var_times(0, &x).plus(&LinPoly::known(&Poly::constant(2.0))).mul(&x); // (z0·x + 2)·x
        let p = lp.evaluate(&[5.0]);
        assert_eq!(p, Poly::monomial((2, 0), 5.0).add(&Poly::monomial((1, 0), 2.0)));
        assert_eq!(lp.support(), vec![(1, 0), (2, 0)]);
    }

    #[test]
    fn the_newton_basis_halves_the_hull() {
        assert_eq!(monomials_up_to(2), vec![(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]);
        // x⁴ + y⁴ + 1: the full triangle, all monomials of degree ≤ 2.
        assert_eq!(newton_basis(&[(0, 0), (4, 0), (0, 4)]).len(), 6);
        // x⁴ + x²y² (no constant, no y⁴): only x² and xy.
        assert_eq!(newton_basis(&[(4, 0), (2, 2)]), vec![(2, 0), (1, 1)]);
        // x¹²…, x⁶y⁶, y⁶ and a constant: j ≤ 3 and i + j ≤ 6 (22 monomials).
        let b = newton_basis(&[(0, 0), (12, 0), (6, 6), (0, 6)]);
        assert_eq!(b.len(), 22);
        assert!(b.iter().all(|&(i, j)| j <= 3 && i + j <= 6));
    }
}
