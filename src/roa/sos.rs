//! SOS estimates of the upright LQR's region of attraction, as the reference's
//! `SOSequalityConstrained` and `SOSlineSearch` (`controllers/lqr/roa/sos.py`, with
//! `rhoVerification` of `roa/utils.py`) pose them (Tedrake, *Underactuated Robotics*, §9.3).
//!
//! ```text
//! x̄ = [θ − π, θ̇],  ū = −K·x̄,  T(x̄₀) = −x̄₀ + x̄₀³/6 − x̄₀⁵/120 + x̄₀⁷/5040   (sin θ, order 7 at π)
//! f(x̄, u) = [x̄₁, (u − b·x̄₁ − m·g·l·T)/I],  V = x̄ᵀSx̄,  V̇(u) = ∇V·f(x̄, u)
//! three input cases: u = −τmax where ū ≤ −τmax, u = ū in between, u = +τmax where ū ≥ τmax
//!
//! line search (basic formulation), for a fixed ρ: find SOS λ₁…λ₇ of degree 6 with
//!   −V̇(−τ) + λ₁(V − ρ) + λ₂(τ + ū)                 − ε|x̄|²   SOS
//!   −V̇(ū)  + λ₃(V − ρ) + λ₄(−τ − ū) + λ₅(ū − τ)    − ε|x̄|²   SOS      (ε = 1e-9)
//!   −V̇(+τ) + λ₆(V − ρ) + λ₇(τ − ū)                 − ε|x̄|²   SOS
//!   bisection of ρ on [0, 100], 20 steps
//!
//! equality-constrained formulation: max ρ over free λa, λb, λc of degree 4, SOS λ₁…λ₄ of degree 4:
//!   (x̄ᵀx̄)²(V − ρ) + λa·V̇(−τ) + λ₁(τ + ū)                 SOS
//!   (x̄ᵀx̄)²(V − ρ) + λb·V̇(ū)  + λ₂(−τ − ū) + λ₃(ū − τ)    SOS
//!   (x̄ᵀx̄)²(V − ρ) + λc·V̇(+τ) + λ₄(τ − ū)                 SOS,   ρ ≥ 0
//! ```
//!
//! The model is the reference's: no Coulomb friction (the SOS programs have none), inertia I
//! of the profile (the reference writes m·l², the same for a point mass). The one difference:
//! the reference's line search returns the last *tested* midpoint, which may be one that
//! failed; [`line_search`] returns the last one that was verified, and reports both.

pub use super::closed_loop::{BISECTIONS, ClosedLoop, EPSILON, RHO_MAX};
use super::poly::{LinPoly, Poly};
use super::refute::{Refutation, refute};
use super::sdp::{SdpError, SdpStatus, SosProgram};

/// Why an SOS estimate failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SosError {
    /// No solver, or the solver refused the data.
    #[error(transparent)]
    Sdp(#[from] SdpError),
    /// The equality-constrained SDP has no solution.
    #[error("the SOS program (equality-constrained) is infeasible (solver: {0}); no region could be certified")]
    Infeasible(String),
    /// No ρ of the line search could be verified.
    #[error(
        "the line search verified no ρ in (0, {RHO_MAX}]: the smallest tested, {0:.3e}, failed (solver: {1}); the region is smaller than the bisection resolves, or the closed loop is not stable"
    )]
    NothingVerified(f64, String),
}

/// A solved SOS estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct SosEstimate {
    /// ρ (for the line search: the last verified level).
    pub rho: f64,
    /// The line search's last tested midpoint (what the reference returns); ρ for the other.
    pub rho_last_tested: f64,
    /// SDPs solved.
    pub sdps: usize,
    /// Interior-point iterations, all SDPs.
    pub iterations: u32,
    /// Size of the (last) program: decision variables, equations, Gram sizes.
    pub n_vars: usize,
    /// See `n_vars`.
    pub n_equalities: usize,
    /// See `n_vars`.
    pub gram_sizes: Vec<usize>,
    /// The line search's screen: the least refuting level found, and the SDPs it spared.
    pub refutation: Option<Refutation>,
    /// See `refutation`.
    pub refuted: usize,
}

/// The reference's `rhoVerification(rho)`: the program for a fixed ρ.
pub fn verification_program(cl: &ClosedLoop, rho: f64) -> SosProgram {
    let mut prog = SosProgram::new();
    let lam: Vec<LinPoly> = (0..7).map(|_| prog.sos_poly(6)).collect();
    let [tpu, mtmu, umt, tmu] = cl.bounds();
    let v_rho = cl.v.sub(&Poly::constant(rho));
    let eps = Poly::var(0).pow(2).add(&Poly::var(1).pow(2)).scale(-EPSILON);
    let q1 = LinPoly::known(&cl.vdot_minus.scale(-1.0).add(&eps)).plus(&lam[0].mul(&v_rho)).plus(&lam[1].mul(&tpu));
    let q2 = LinPoly::known(&cl.vdot.scale(-1.0).add(&eps))
        .plus(&lam[2].mul(&v_rho))
        .plus(&lam[3].mul(&mtmu))
        .plus(&lam[4].mul(&umt));
    let q3 = LinPoly::known(&cl.vdot_plus.scale(-1.0).add(&eps)).plus(&lam[5].mul(&v_rho)).plus(&lam[6].mul(&tmu));
    for q in [q1, q2, q3] {
        prog.add_sos(&q);
    }
    prog
}

/// The verification of one ρ: verified iff the SDP solved to full accuracy.
#[derive(Debug, Clone)]
pub struct Verdict {
    /// How the SDP ended.
    pub status: SdpStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// The program (for its sizes).
    pub program: SosProgram,
}

impl Verdict {
    /// ρ is certified.
    pub fn verified(&self) -> bool {
        self.status == SdpStatus::Solved
    }
}

/// The reference's `rhoVerification(rho)`.
pub fn verify_rho(cl: &ClosedLoop, rho: f64) -> Result<Verdict, SosError> {
    let program = verification_program(cl, rho);
    let sol = program.solve()?;
    Ok(Verdict { status: sol.status, iterations: sol.iterations, program })
}

/// The reference's `SOSlineSearch`: bisection of ρ on [0, 100], 20 steps. With `screen`, a
/// midpoint at or above a refuting level ([`refute`]) is decided infeasible without its SDP
/// (what the SDP must answer in exact arithmetic); the bisection visits the same midpoints.
pub fn line_search(cl: &ClosedLoop, screen: bool) -> Result<SosEstimate, SosError> {
    let refutation = if screen { refute(cl, cl.s) } else { None };
    let mut refuted = 0;
    let mut sdps = 0;
    let (mut lo, mut hi) = (0.0, RHO_MAX);
    let mut last = 0.0;
    let mut iterations = 0;
    let mut size = None;
    let mut last_status = SdpStatus::Solved;
    for _ in 0..BISECTIONS {
        last = lo + (hi - lo) / 2.0;
        if refutation.is_some_and(|r| last >= r.level) {
            refuted += 1;
            hi = last;
            last_status = SdpStatus::Infeasible;
            continue;
        }
        sdps += 1;
        let v = verify_rho(cl, last)?;
        iterations += v.iterations;
        size.get_or_insert((v.program.n_vars(), v.program.n_equalities(), v.program.gram_sizes()));
        if v.verified() {
            lo = last;
        } else {
            hi = last;
        }
        last_status = v.status;
    }
    if lo == 0.0 {
        return Err(SosError::NothingVerified(last, last_status.to_string()));
    }
    let (n_vars, n_equalities, gram_sizes) = size.unwrap_or_default();
    Ok(SosEstimate {
        rho: lo,
        rho_last_tested: last,
        sdps,
        iterations,
        n_vars,
        n_equalities,
        gram_sizes,
        refutation,
        refuted,
    })
}

/// The reference's `SOSequalityConstrained` program; the variable of ρ is returned with it.
pub fn equality_program(cl: &ClosedLoop) -> (SosProgram, usize) {
    let mut prog = SosProgram::new();
    let rho = prog.new_var();
    let free: Vec<LinPoly> = (0..3).map(|_| prog.free_poly(4)).collect();
    let lam: Vec<LinPoly> = (0..4).map(|_| prog.sos_poly(4)).collect();
    let [tpu, mtmu, umt, tmu] = cl.bounds();
    let r2 = Poly::var(0).pow(2).add(&Poly::var(1).pow(2)).pow(2);
    let base = LinPoly::known(&r2.mul(&cl.v)).plus(&LinPoly::var_times(rho, &r2.scale(-1.0)));
    let p1 = base.clone().plus(&free[0].mul(&cl.vdot_minus)).plus(&lam[0].mul(&tpu));
    let p2 = base.clone().plus(&free[1].mul(&cl.vdot)).plus(&lam[1].mul(&mtmu)).plus(&lam[2].mul(&umt));
    let p3 = base.plus(&free[2].mul(&cl.vdot_plus)).plus(&lam[3].mul(&tmu));
    for p in [p1, p2, p3] {
        prog.add_sos(&p);
    }
    prog.add_nonneg(rho);
    prog.minimise(rho, -1.0);
    (prog, rho)
}

/// The reference's `SOSequalityConstrained`: the largest ρ of the equality-constrained program.
pub fn equality(cl: &ClosedLoop) -> Result<SosEstimate, SosError> {
    let (prog, rho_var) = equality_program(cl);
    let sol = prog.solve()?;
    match sol.status {
        SdpStatus::Solved => Ok(SosEstimate {
            rho: sol.z[rho_var],
            rho_last_tested: sol.z[rho_var],
            sdps: 1,
            iterations: sol.iterations,
            n_vars: prog.n_vars(),
            n_equalities: prog.n_equalities(),
            gram_sizes: prog.gram_sizes(),
            refutation: None,
            refuted: 0,
        }),
        SdpStatus::Infeasible => Err(SosError::Infeasible("primal infeasible".into())),
        SdpStatus::Other(s) => Err(SosError::Infeasible(s)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::PendulumParams;

    fn loop_1nm() -> ClosedLoop {
        // The reference's case: S and K of Q diag(10, 1), R 1 on m 0.57288, l 0.5, b 0.15.
        let p = PendulumParams::new(0.57288, 0.5, 0.15, 0.0, 9.81, None);
        let lqr = crate::roa::clipped_lqr(
            p,
            crate::actuator::TorqueLimit::new(1.0),
            crate::controllers::lqr::LqrWeights::default(),
        )
        .unwrap();
        let (s, k) = (lqr.s(), lqr.k());
        ClosedLoop::new(&p, 1.0, [k[0], k[1]], [s[(0, 0)], s[(0, 1)], s[(1, 0)], s[(1, 1)]])
    }

    #[test]
    fn the_refuting_point_violates_the_condition_just_above_the_sos_level() {
        let cl = loop_1nm();
        let r = refute(&cl, cl.s).unwrap();
        // The reference's SOS levels at 1 N·m are 0.58889–0.58891: the pointwise bound sits at
        // or above them, and close (SOS is nearly tight for this 2-state system).
        assert!(r.level >= 0.5888 && r.level < 0.62, "level {}", r.level);
        let x = r.point;
        assert!((cl.v.eval(x) - r.level).abs() < 1e-9 * r.level.max(1.0));
        let u = cl.u_bar.eval(x);
        let vdot = if u <= -1.0 {
            cl.vdot_minus.eval(x)
        } else if u >= 1.0 {
            cl.vdot_plus.eval(x)
        } else {
            cl.vdot.eval(x)
        };
        assert!(vdot > -EPSILON * (x[0] * x[0] + x[1] * x[1]), "V̇ {vdot} at {x:?}");
    }

    #[test]
    fn the_polynomials_are_the_closed_loop_near_the_top() {
        let cl = loop_1nm();
        // V̇ at a point equals ∇V·f with the true sine to the Taylor error (|x̄₀|⁹/9! ≈ 0 at 0.1).
        let p = PendulumParams::new(0.57288, 0.5, 0.15, 0.0, 9.81, None);
        let x = [0.1, -0.2];
        let u = cl.u_bar.eval(x);
        let f1 = (u - 0.15 * x[1] - p.mass_kg * 9.81 * 0.5 * (std::f64::consts::PI + x[0]).sin()) / p.inertia_kgm2;
        let want = cl.v.deriv(0).eval(x) * x[1] + cl.v.deriv(1).eval(x) * f1;
        assert!((cl.vdot.eval(x) - want).abs() < 1e-10, "{} vs {want}", cl.vdot.eval(x));
        assert_eq!(cl.vdot.degree(), 8);
        // The program sizes: 7 multipliers of 10 monomials, 3 constraints of 15.
        let prog = verification_program(&cl, 0.5);
        assert_eq!(prog.gram_sizes(), vec![10, 10, 10, 10, 10, 10, 10, 15, 15, 15]);
        let (prog, _) = equality_program(&cl);
        assert_eq!(prog.gram_sizes()[..4], [6, 6, 6, 6]);
    }
}
