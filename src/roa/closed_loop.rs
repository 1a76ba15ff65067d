//! The reference's polynomial model of the LQR's closed loop around the top, shared by the SOS
//! programs (`sos.rs`) and the counterexample screen (`refute.rs`):
//!
//! ```text
//! x̄ = [θ − π, θ̇],  ū = −K·x̄,  T(x̄₀) = −x̄₀ + x̄₀³/6 − x̄₀⁵/120 + x̄₀⁷/5040   (sin θ, order 7 at π)
//! f(x̄, u) = [x̄₁, (u − b·x̄₁ − m·g·l·T)/I],  V = x̄ᵀSx̄,  V̇(u) = ∇V·f(x̄, u)
//! ```
//!
//! (`controllers/lqr/roa/sos.py` and `utils.py` of the reference; no Coulomb friction, as there.)

use super::poly::Poly;
use crate::plant::PendulumParams;

/// The reference's ε in `rhoVerification` (written `10e-10`).
pub const EPSILON: f64 = 1e-9;
/// The line search's bracket [0, RHO_MAX].
pub const RHO_MAX: f64 = 100.0;
/// The line search's number of bisections.
pub const BISECTIONS: usize = 20;

/// The closed loop's polynomials around the top.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    /// V = x̄ᵀSx̄.
    pub v: Poly,
    /// ū = −K·x̄.
    pub u_bar: Poly,
    /// V̇ with u = ū.
    pub vdot: Poly,
    /// V̇ with u = −τmax.
    pub vdot_minus: Poly,
    /// V̇ with u = +τmax.
    pub vdot_plus: Poly,
    /// τmax, N·m.
    pub torque_limit_nm: f64,
    /// S, row-major.
    pub s: [f64; 4],
}

impl ClosedLoop {
    /// The polynomials for the LQR (K, S row-major) on `params` with limit τmax.
    pub fn new(params: &PendulumParams, torque_limit_nm: f64, k: [f64; 2], s: [f64; 4]) -> Self {
        let x0 = Poly::var(0);
        let x1 = Poly::var(1);
        let t_sin = x0
            .scale(-1.0)
            .add(&x0.pow(3).scale(1.0 / 6.0))
            .sub(&x0.pow(5).scale(1.0 / 120.0))
            .add(&x0.pow(7).scale(1.0 / 5040.0));
        let u_bar = x0.scale(-k[0]).sub(&x1.scale(k[1]));
        let mgl = params.mass_kg * params.gravity_m_s2 * params.length_m;
        let inertia = params.inertia_kgm2;
        let accel = |u: &Poly| u.sub(&x1.scale(params.damping_nms)).sub(&t_sin.scale(mgl)).scale(1.0 / inertia);
        let v = x0.pow(2).scale(s[0]).add(&x0.mul(&x1).scale(s[1] + s[2])).add(&x1.pow(2).scale(s[3]));
        let (dv0, dv1) = (v.deriv(0), v.deriv(1));
        let vdot_of = |u: &Poly| dv0.mul(&x1).add(&dv1.mul(&accel(u)));
        Self {
            vdot: vdot_of(&u_bar),
            vdot_minus: vdot_of(&Poly::constant(-torque_limit_nm)),
            vdot_plus: vdot_of(&Poly::constant(torque_limit_nm)),
            v,
            u_bar,
            torque_limit_nm,
            s,
        }
    }

    /// (τ + ū, −τ − ū, ū − τ, τ − ū): the saturation boundaries as the reference writes them.
    pub fn bounds(&self) -> [Poly; 4] {
        let t = Poly::constant(self.torque_limit_nm);
        [t.add(&self.u_bar), t.add(&self.u_bar).scale(-1.0), self.u_bar.sub(&t), t.sub(&self.u_bar)]
    }
}
