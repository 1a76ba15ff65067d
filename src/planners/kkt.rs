//! An equality-constrained QP with simple bounds, solved by a primal–dual active set
//! (Hintermüller, Ito & Kunisch 2002) on the sparse KKT system, factored by clarabel's QDLDL
//! (LDLᵀ, AMD ordering — for collocation the system is block-banded with one dense row, h):
//!
//! ```text
//! QP:    min_d ½dᵀPd + gᵀd   s.t.  J·d = −c,  lo ≤ d ≤ hi        (lo = hi: a fixed variable)
//! pass:  fix the working set W at its bounds, factor K = [P_FF  J_Fᵀ; J_F  −εI] (ε = 1e-9,
//!        quasidefinite), require n_F positive pivots (the reduced Hessian is positive definite:
//!        else `QpFail::Inertia`, the caller raises its regularisation), solve with two steps of
//!        iterative refinement against ε = 0; bound multipliers μ = (Pd + g + Jᵀλ)_W
//! update: add the free variables that violate a bound, free the bounds whose μ has the wrong
//!        sign; stop when W does not change (at most 30 passes)
//! ```

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};

/// Why a QP solve failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpFail {
    /// The reduced Hessian is not positive definite on the working set.
    Inertia,
    /// The factorisation or the solve broke down, or the active set did not settle.
    Numerical,
}

/// The QP data; `p` holds upper-triangle triplets (row ≤ col, duplicates summed).
pub struct BoundedQp<'a> {
    /// Hessian, upper triangle.
    pub p: &'a [(usize, usize, f64)],
    /// Constraint Jacobian by rows: (column, value).
    pub jac: &'a [Vec<(usize, f64)>],
    /// Linear term.
    pub g: &'a [f64],
    /// Constraint values (J·d = −c).
    pub c: &'a [f64],
    /// Lower bounds of d.
    pub lo: &'a [f64],
    /// Upper bounds of d.
    pub hi: &'a [f64],
}

/// AMD orderings by working set, kept across solves whose P and J share their patterns.
#[derive(Debug, Default)]
pub struct Orderings(Vec<(Vec<Bound>, Vec<usize>)>);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bound {
    Free,
    Lower,
    Upper,
}

const EPS: f64 = 1e-9;
const TOL: f64 = 1e-10;
const PASSES: usize = 30;

/// One KKT system over the free variables: (upper-triangle matrix without ε, right-hand side).
struct System {
    k: CscMatrix<f64>,
    rhs: Vec<f64>,
    map: Vec<usize>,
    nf: usize,
}

impl BoundedQp<'_> {
    fn n(&self) -> usize {
        self.g.len()
    }

    fn fixed_value(&self, w: Bound, i: usize) -> f64 {
        if w == Bound::Upper { self.hi[i] } else { self.lo[i] }
    }

    /// The initial working set: fixed variables and bounds active at d = 0.
    fn initial(&self) -> Vec<Bound> {
        (0..self.n())
            .map(|i| {
                if self.lo[i] >= -TOL {
                    Bound::Lower
                } else if self.hi[i] <= TOL {
                    Bound::Upper
                } else {
                    Bound::Free
                }
            })
            .collect()
    }

    /// Assemble K and its right-hand side with the working set moved to the right.
    fn system(&self, w: &[Bound]) -> System {
        let (n, m) = (self.n(), self.c.len());
        let mut map = vec![usize::MAX; n];
        let mut nf = 0;
        for i in (0..n).filter(|&i| w[i] == Bound::Free) {
            map[i] = nf;
            nf += 1;
        }
        let dw = |i: usize| self.fixed_value(w[i], i);
        let mut rhs = vec![0.0; nf + m];
        let cap = self.p.len() + self.jac.iter().map(Vec::len).sum::<usize>() + nf + m;
        let (mut ri, mut ci, mut v) = (Vec::with_capacity(cap), Vec::with_capacity(cap), Vec::with_capacity(cap));
        let mut push = |r: usize, c: usize, x: f64| {
            ri.push(r);
            ci.push(c);
            v.push(x);
        };
        for i in 0..n {
            if map[i] != usize::MAX {
                rhs[map[i]] = -self.g[i];
                push(map[i], map[i], 0.0);
            }
        }
        for &(i, j, x) in self.p {
            match (map[i] != usize::MAX, map[j] != usize::MAX) {
                (true, true) => push(map[i], map[j], x),
                (true, false) => rhs[map[i]] -= x * dw(j),
                (false, true) => rhs[map[j]] -= x * dw(i),
                (false, false) => {}
            }
        }
        for (r, row) in self.jac.iter().enumerate() {
            rhs[nf + r] = -self.c[r];
            push(nf + r, nf + r, 0.0);
            for &(j, x) in row {
                if map[j] == usize::MAX {
                    rhs[nf + r] -= x * dw(j);
                } else {
                    push(map[j], nf + r, x);
                }
            }
        }
        System { k: csc_from_triplets(nf + m, &ri, &ci, &v), rhs, map, nf }
    }

    /// Solve K·x = rhs (quasidefinite shift −εI on the constraint block, refined against ε = 0);
    /// `perm`: a fill-reducing ordering of this pattern if known, else AMD's is returned in it.
    fn solve_system(s: &System, perm: &mut Option<Vec<usize>>) -> Result<Vec<f64>, QpFail> {
        let dim = s.rhs.len();
        let mut k = s.k.clone();
        for col in 0..dim {
            let last = k.colptr[col + 1] - 1; // the diagonal is the last entry of an upper column
            k.nzval[last] += if col < s.nf { 0.0 } else { -EPS };
        }
        let mut builder = QDLDLSettingsBuilder::default();
        builder.regularize_enable(false);
        if let Some(p) = perm {
            builder.perm(p.clone());
        }
        let settings = builder.build().map_err(|_| QpFail::Numerical)?;
        let mut f = QDLDLFactorisation::new(&k, Some(settings)).map_err(|_| QpFail::Inertia)?;
        if perm.is_none() {
            *perm = Some(f.perm.clone());
        }
        if f.positive_inertia() != s.nf {
            return Err(QpFail::Inertia);
        }
        let mut x = s.rhs.clone();
        f.solve(&mut x);
        for _ in 0..2 {
            let mut r = s.rhs.clone();
            sym_mul_sub(&s.k, &x, &mut r);
            f.solve(&mut r);
            x.iter_mut().zip(&r).for_each(|(a, b)| *a += b);
        }
        if x.iter().all(|v| v.is_finite()) { Ok(x) } else { Err(QpFail::Numerical) }
    }

    /// Solve the QP: (d, λ) with Pd + g + Jᵀλ = μ on the active bounds.
    pub fn solve(&self) -> Result<(Vec<f64>, Vec<f64>), QpFail> {
        self.solve_cached(&mut Orderings::default())
    }

    /// [`Self::solve`], reusing the AMD orderings of earlier solves with the same sparsity
    /// pattern (the caller's retries with another regularisation).
    pub fn solve_cached(&self, cache: &mut Orderings) -> Result<(Vec<f64>, Vec<f64>), QpFail> {
        let (n, m) = (self.n(), self.c.len());
        let mut w = self.initial();
        for _ in 0..PASSES {
            let s = self.system(&w);
            let at = cache.0.iter().position(|(cw, _)| *cw == w);
            let mut perm = at.map(|a| cache.0[a].1.clone());
            let x = Self::solve_system(&s, &mut perm)?;
            if let (None, Some(p)) = (at, perm) {
                cache.0.push((w.clone(), p));
            }
            let d: Vec<f64> =
                (0..n).map(|i| if s.map[i] == usize::MAX { self.fixed_value(w[i], i) } else { x[s.map[i]] }).collect();
            let lambda = x[s.nf..s.nf + m].to_vec();
            if !self.update(&mut w, &d, &lambda) {
                return Ok((d, lambda));
            }
        }
        Err(QpFail::Numerical)
    }

    /// The primal–dual active-set update; returns whether W changed.
    fn update(&self, w: &mut [Bound], d: &[f64], lambda: &[f64]) -> bool {
        let n = self.n();
        let mut grad = self.g.to_vec();
        for &(i, j, x) in self.p {
            grad[i] += x * d[j];
            if i != j {
                grad[j] += x * d[i];
            }
        }
        for (row, l) in self.jac.iter().zip(lambda) {
            row.iter().for_each(|&(j, x)| grad[j] += x * l);
        }
        let mut changed = false;
        for i in (0..n).filter(|&i| self.lo[i] < self.hi[i]) {
            let scale = TOL * (1.0 + grad[i].abs().max(1.0));
            let next = match w[i] {
                Bound::Free if d[i] < self.lo[i] - TOL => Bound::Lower,
                Bound::Free if d[i] > self.hi[i] + TOL => Bound::Upper,
                Bound::Lower if grad[i] < -scale => Bound::Free,
                Bound::Upper if grad[i] > scale => Bound::Free,
                b => b,
            };
            changed |= next != w[i];
            w[i] = next;
        }
        changed
    }
}

/// A square CSC matrix from triplets, duplicates summed: a counting sort by column, then each
/// (short) column sorted by row — far cheaper than a comparison sort of all the triplets.
fn csc_from_triplets(dim: usize, ri: &[usize], ci: &[usize], v: &[f64]) -> CscMatrix<f64> {
    let mut colptr = vec![0; dim + 1];
    for &c in ci {
        colptr[c + 1] += 1;
    }
    for c in 0..dim {
        colptr[c + 1] += colptr[c];
    }
    let mut next = colptr.clone();
    let mut entries = vec![(0, 0.0); v.len()];
    for ((&r, &c), &x) in ri.iter().zip(ci).zip(v) {
        entries[next[c]] = (r, x);
        next[c] += 1;
    }
    let (mut rowval, mut nzval) = (Vec::with_capacity(v.len()), Vec::with_capacity(v.len()));
    let mut out = vec![0; dim + 1];
    for c in 0..dim {
        let col = &mut entries[colptr[c]..colptr[c + 1]];
        col.sort_unstable_by_key(|e| e.0);
        for &(r, x) in col.iter() {
            if let Some(last) = nzval.last_mut().filter(|_| rowval.len() > out[c] && rowval.last() == Some(&r)) {
                *last += x;
            } else {
                rowval.push(r);
                nzval.push(x);
            }
        }
        out[c + 1] = rowval.len();
    }
    CscMatrix::new(dim, dim, out, rowval, nzval)
}

/// r ← r − K·x for a symmetric K stored as its upper triangle.
fn sym_mul_sub(k: &CscMatrix<f64>, x: &[f64], r: &mut [f64]) {
    for col in 0..k.n {
        for p in k.colptr[col]..k.colptr[col + 1] {
            let (row, v) = (k.rowval[p], k.nzval[p]);
            r[row] -= v * x[col];
            if row != col {
                r[col] -= v * x[row];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_qp_matches_the_hand_solution() {
        // min ½(d0² + d1² + d2²) − d0 − 3 d1  s.t. d0 + d1 + d2 = 1, d1 ≤ 0.5, d2 fixed at 0 → d = [0.5, 0.5, 0]
        let p = [(0, 0, 1.0), (1, 1, 1.0), (2, 2, 1.0)];
        let jac = vec![vec![(0, 1.0), (1, 1.0), (2, 1.0)]];
        let qp = BoundedQp {
            p: &p,
            jac: &jac,
            g: &[-1.0, -3.0, 0.0],
            c: &[-1.0],
            lo: &[-10.0, -10.0, 0.0],
            hi: &[10.0, 0.5, 0.0],
        };
        let (d, lambda) = qp.solve().unwrap();
        for (a, b) in d.iter().zip([0.5, 0.5, 0.0]) {
            assert!((a - b).abs() < 1e-9, "{d:?}");
        }
        assert!((lambda[0] - 0.5).abs() < 1e-9, "{lambda:?}");
        // an indefinite reduced Hessian is reported
        let p = [(0, 0, -1.0), (1, 1, 1.0), (2, 2, 1.0)];
        let qp = BoundedQp { p: &p, jac: &[], g: &[0.0; 3], c: &[], lo: &[-1.0; 3], hi: &[1.0; 3] };
        assert_eq!(qp.solve().unwrap_err(), QpFail::Inertia);
    }
}
