//! The SOS funnel of a TVLQR, as the reference's `TVsosRhoComputation` (controllers/tvlqr/roa/
//! sos.py, with `TVmultSearch` and `TVrhoSearch` of utils.py): a bilinear alternation between a
//! multiplier step and a ρ step at each knot, on a Taylor model of the dynamics around the
//! nominal.
//!
//! ```text
//! at knot i (t_i → t_{i+1}, dt):  x̄ = x − x₀(t_i),  ū = −K(t_i)·x̄,  c = cos θ₀, s = sin θ₀
//!   sin(θ₀ + x̄₀) − s ≈ c·x̄₀ − s·x̄₀²/2 − c·x̄₀³/6 + s·x̄₀⁴/24 + c·x̄₀⁵/120     (Taylor order 5)
//!   f(x̄, u) = [x̄₁, (u − b·x̄₁ − m·g·l·(sin(θ₀ + x̄₀) − s)) / I]           (u relative to u₀)
//!   V = x̄ᵀS_i x̄,  Ṡ = (S_{i+1} − S_i)/dt,  V̇(u) = ∇V·f(x̄, u) + x̄ᵀṠx̄
//!   cases: u = u₋ = −τ − u₀ where ū ≤ u₋, u = ū between, u = u₊ = τ − u₀ where ū ≥ u₊
//!   ρ̇ = (ρ_{i+1} − ρ_i)/dt
//! multiplier step (ρ fixed): min γ ≤ 0 over a free h (degree 4) and SOS λ₁…λ₄ (degree 4) with
//!   γ − V̇(u₋) + ρ̇ − h(V − ρ_i) + λ₁(ū − u₋)                  SOS
//!   γ − V̇(ū)  + ρ̇ − h(V − ρ_i) + λ₂(u₋ − ū) + λ₃(ū − u₊)    SOS
//!   γ − V̇(u₊) + ρ̇ − h(V − ρ_i) + λ₄(u₊ − ū)                  SOS
//!   (infeasible: ρ_i ← 0.8·ρ_i, again)
//! ρ step (h fixed): max ρ_i ≥ 0, the same three with γ = 0 and new λ's
//! initial ρ(t) = ρ_f·exp(2(t − t_N)/t_N); passes of both steps over the knots (backwards)
//! until Σρ decreases by less than 10 % of the previous Σρ
//! ```
//!
//! The reference's quirks: it calls `h.RemoveTermsWithSmallCoefficients(4)` before the ρ step
//! and discards the result (drake returns a new polynomial), so it uses h as solved — our
//! default; [`SosFunnelSettings::drop_below`] = 4 applies the dropping the line seems meant
//! to do. It retries a failed ρ step forever with the same data; here the level of the
//! multiplier step is kept and the failure counted.

use super::funnel::{Funnel, FunnelError, nominal_at, s_at};
use super::poly::{LinPoly, Poly};
use super::sdp::{SdpError, SdpStatus, SosProgram};
use crate::controllers::tvlqr::Tvlqr;
use crate::plant::PendulumParams;

/// Settings of the SOS funnel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SosFunnelSettings {
    /// Drop the multiplier's coefficients with |c| ≤ this before the ρ step (the reference's
    /// line says 4 but discards the result, i.e. 0).
    pub drop_below: f64,
    /// Passes at most.
    pub max_passes: usize,
    /// Shrinks of a knot's ρ (×0.8) before its multiplier step is given up.
    pub max_shrinks: usize,
}

impl Default for SosFunnelSettings {
    fn default() -> Self {
        Self { drop_below: 0.0, max_passes: 10, max_shrinks: 60 }
    }
}

/// A solved SOS funnel and how it went.
#[derive(Debug, Clone, PartialEq)]
pub struct SosFunnel {
    /// The funnel.
    pub funnel: Funnel,
    /// Passes made.
    pub passes: usize,
    /// SDPs solved.
    pub sdps: usize,
    /// ρ steps that failed (their knot kept the multiplier step's level).
    pub failed_rho_steps: usize,
    /// Σρ after each pass.
    pub sums: Vec<f64>,
}

/// The polynomials of one knot.
struct KnotModel {
    v: Poly,
    vdot: [Poly; 3],
    /// (ū − u₋, u₋ − ū, ū − u₊, u₊ − ū).
    bounds: [Poly; 4],
    dt: f64,
}

fn knot_model(p: &PendulumParams, tvlqr: &Tvlqr, limit_nm: f64, t_i: f64, t_next: f64) -> KnotModel {
    let (x0, x1) = (Poly::var(0), Poly::var(1));
    let th0 = nominal_at(tvlqr, t_i).theta_rad;
    let (s, c) = th0.sin_cos();
    let dsin = x0
        .scale(c)
        .sub(&x0.pow(2).scale(s / 2.0))
        .sub(&x0.pow(3).scale(c / 6.0))
        .add(&x0.pow(4).scale(s / 24.0))
        .add(&x0.pow(5).scale(c / 120.0));
    let k = tvlqr.gain_at_time(t_i);
    let u0 = tvlqr.trajectory().sample(t_i).torque_nm;
    let u_bar = x0.scale(-k[0]).sub(&x1.scale(k[1]));
    let (u_minus, u_plus) = (Poly::constant(-limit_nm - u0), Poly::constant(limit_nm - u0));
    let mgl = p.mass_kg * p.gravity_m_s2 * p.length_m;
    let accel = |u: &Poly| u.sub(&x1.scale(p.damping_nms)).sub(&dsin.scale(mgl)).scale(1.0 / p.inertia_kgm2);
    let (si, sn) = (s_at(tvlqr, t_i), s_at(tvlqr, t_next));
    let dt = t_next - t_i;
    let quad = |m: [f64; 4]| x0.pow(2).scale(m[0]).add(&x0.mul(&x1).scale(m[1] + m[2])).add(&x1.pow(2).scale(m[3]));
    let v = quad(si);
    let sdot = [(sn[0] - si[0]) / dt, (sn[1] - si[1]) / dt, (sn[2] - si[2]) / dt, (sn[3] - si[3]) / dt];
    let vdot_t = quad(sdot);
    let (dv0, dv1) = (v.deriv(0), v.deriv(1));
    let vdot = |u: &Poly| dv0.mul(&x1).add(&dv1.mul(&accel(u))).add(&vdot_t);
    KnotModel {
        vdot: [vdot(&u_minus), vdot(&u_bar), vdot(&u_plus)],
        bounds: [u_bar.sub(&u_minus), u_minus.sub(&u_bar), u_bar.sub(&u_plus), u_plus.sub(&u_bar)],
        v,
        dt,
    }
}

/// The three constraints, given the part `base` common to them (as a function of the case's V̇).
fn constraints(m: &KnotModel, prog: &mut SosProgram, base: &dyn Fn(&Poly) -> LinPoly) {
    let lam: Vec<LinPoly> = (0..4).map(|_| prog.sos_poly(4)).collect();
    let [a, b, c, d] = &m.bounds;
    let q1 = base(&m.vdot[0]).plus(&lam[0].mul(a));
    let q2 = base(&m.vdot[1]).plus(&lam[1].mul(b)).plus(&lam[2].mul(c));
    let q3 = base(&m.vdot[2]).plus(&lam[3].mul(d));
    for q in [q1, q2, q3] {
        prog.add_sos(&q);
    }
}

/// The multiplier step at a knot: h, or `None` when infeasible.
fn multiplier_step(m: &KnotModel, rho_i: f64, rho_next: f64) -> Result<Option<Poly>, SdpError> {
    let mut prog = SosProgram::new();
    let neg_gamma = prog.new_var(); // γ = −g ≤ 0
    prog.add_nonneg(neg_gamma);
    prog.minimise(neg_gamma, -1.0); // min γ = max g
    let h = prog.free_poly(4);
    let rho_dot = (rho_next - rho_i) / m.dt;
    let hv = h.mul(&m.v.sub(&Poly::constant(rho_i)));
    let base = |vdot: &Poly| {
        LinPoly::known(&vdot.scale(-1.0).add(&Poly::constant(rho_dot)))
            .plus(&LinPoly::var_times(neg_gamma, &Poly::constant(-1.0)))
            .plus(&LinPoly { terms: hv.terms.iter().map(|t| super::poly::LinTerm { coef: -t.coef, ..*t }).collect() })
    };
    constraints(m, &mut prog, &base);
    let sol = prog.solve()?;
    Ok((sol.status == SdpStatus::Solved).then(|| h.evaluate(&sol.z)))
}

/// The ρ step at a knot with h fixed: the largest ρ_i, or `None` when infeasible.
fn rho_step(m: &KnotModel, h: &Poly, rho_next: f64) -> Result<Option<f64>, SdpError> {
    let mut prog = SosProgram::new();
    let rho = prog.new_var();
    prog.add_nonneg(rho);
    prog.minimise(rho, -1.0);
    // −V̇ + (ρ_{i+1} − ρ_i)/dt − h·V + ρ_i·h
    let coef = h.add(&Poly::constant(-1.0 / m.dt));
    let base = |vdot: &Poly| {
        LinPoly::known(&vdot.scale(-1.0).add(&Poly::constant(rho_next / m.dt)).sub(&h.mul(&m.v)))
            .plus(&LinPoly::var_times(rho, &coef))
    };
    constraints(m, &mut prog, &base);
    let sol = prog.solve()?;
    Ok((sol.status == SdpStatus::Solved).then(|| sol.z[rho]))
}

/// h with its small coefficients dropped (the reference's quirk when `drop_below` = 4).
fn drop_small(h: &Poly, below: f64) -> Poly {
    Poly { terms: h.terms.iter().filter(|(_, c)| c.abs() > below).map(|(&m, &c)| (m, c)).collect() }
}

/// The reference's SOS funnel over the knots `time_s` (at least 2), ending at `rho_final`.
pub fn sos_funnel(
    params: &PendulumParams,
    tvlqr: &Tvlqr,
    limit_nm: f64,
    time_s: &[f64],
    rho_final: f64,
    settings: SosFunnelSettings,
) -> Result<SosFunnel, FunnelError> {
    let n = time_s.len();
    if n < 2 {
        return Err(FunnelError::TooShort(n));
    }
    if !(rho_final.is_finite() && rho_final > 0.0) {
        return Err(FunnelError::BadRhoFinal(rho_final));
    }
    let (t0, tf) = (time_s[0], time_s[n - 1]);
    let span = tf - t0;
    let mut rho: Vec<f64> = time_s.iter().map(|t| rho_final * (2.0 * (t - tf) / span.max(1e-12)).exp()).collect();
    let models: Vec<KnotModel> =
        (0..n - 1).map(|i| knot_model(params, tvlqr, limit_nm, time_s[i], time_s[i + 1])).collect();
    let sdp = |e: SdpError| FunnelError::Sos(e.to_string());
    let (mut sdps, mut failed, mut passes) = (0, 0, 0);
    let mut sums = Vec::new();
    let mut prev = f64::INFINITY;
    while passes < settings.max_passes {
        passes += 1;
        let mut hs: Vec<Poly> = vec![Poly::default(); n - 1];
        for i in (0..n - 1).rev() {
            let mut shrinks = 0;
            loop {
                sdps += 1;
                if let Some(h) = multiplier_step(&models[i], rho[i], rho[i + 1]).map_err(sdp)? {
                    hs[i] = drop_small(&h, settings.drop_below);
                    break;
                }
                shrinks += 1;
                if shrinks > settings.max_shrinks {
                    return Err(FunnelError::Sos(format!(
                        "the multiplier step at knot {i} stayed infeasible after {} shrinks of ρ (ρ = {:.3e})",
                        settings.max_shrinks, rho[i]
                    )));
                }
                rho[i] *= 0.8;
            }
        }
        for i in (0..n - 1).rev() {
            sdps += 1;
            match rho_step(&models[i], &hs[i], rho[i + 1]).map_err(sdp)? {
                Some(r) => rho[i] = r,
                None => failed += 1,
            }
        }
        let sum: f64 = rho.iter().sum();
        sums.push(sum);
        if (prev - sum) / prev < 0.1 {
            break;
        }
        prev = sum;
    }
    let s = time_s.iter().map(|&t| s_at(tvlqr, t)).collect();
    Ok(SosFunnel { funnel: Funnel { time_s: time_s.to_vec(), rho, s }, passes, sdps, failed_rho_steps: failed, sums })
}
