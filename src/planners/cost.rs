//! The reference iLQR problem functions (`trajectory_optimization/ilqr/pendulum.py`,
//! `docs/reference.md#ilqr-problem`):
//! the 2-state [θ, θ̇] and 3-state [cos θ, sin θ, θ̇] formulations, their discrete dynamics
//! and their stage and final costs with exact gradients and Hessians.
//!
//! ```text
//! n_x = 2:  l(x, u) = Cu·u² + Cp·(θ − θg + ε)² + Cv·(θ̇ − θ̇g + ε)² + Cen·(E(x) − E(g) + ε)²
//!           E(x) = ½·m·(l·θ̇)² + m·g·l·(1 − cos θ)
//! n_x = 3:  l(x, u) = Cu·u² + Cp·((c − cg + ε)² + (s − sg + ε)²) + Cv·(θ̇ − θ̇g + ε)² + Cen·(E − E(g) + ε)²
//!           E(x) = ½·m·(l·θ̇)² + m·g·l·(1 − c)
//! final costs: the same without the Cu term, with the final weights (fCp, fCv, fCen);  ε = 1e-6
//! ```
//! The 3-state dynamics map to θ = atan2(s, c), take one 2-state step and map back; the angle
//! in the 2-state cost is not wrapped (the reference MPC wraps the measurement to [0, 2π)).

#![allow(non_snake_case)]

use super::model::PlanModel;
use crate::plant::{PendulumParams, Scheme, State};
use nalgebra::{SMatrix, SVector, Vector2};

/// The reference's offset inside every squared term.
pub const EPS: f64 = 1e-6;

/// Weights of the reference cost (names as in the presets).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostWeights {
    /// Stage control weight Cu.
    pub s_cu: f64,
    /// Stage position weight Cp.
    pub s_cp: f64,
    /// Stage velocity weight Cv.
    pub s_cv: f64,
    /// Stage energy weight Cen.
    pub s_cen: f64,
    /// Final position weight.
    pub f_cp: f64,
    /// Final velocity weight.
    pub f_cv: f64,
    /// Final energy weight.
    pub f_cen: f64,
}

/// Derivatives of a stage cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageDerivs<const NX: usize> {
    /// ∂l/∂x.
    pub lx: SVector<f64, NX>,
    /// ∂l/∂u.
    pub lu: f64,
    /// ∂²l/∂x².
    pub lxx: SMatrix<f64, NX, NX>,
    /// ∂²l/∂u∂x.
    pub lux: SVector<f64, NX>,
    /// ∂²l/∂u².
    pub luu: f64,
}

/// A discrete optimal-control problem with one control: dynamics, costs and state mapping.
pub trait Formulation<const NX: usize>: Send {
    /// x_{k+1} = f(x_k, u_k).
    fn step(&self, x: &SVector<f64, NX>, u: f64) -> SVector<f64, NX>;
    /// (f, ∂f/∂x, ∂f/∂u).
    fn step_jac(&self, x: &SVector<f64, NX>, u: f64) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>, SVector<f64, NX>);
    /// Stage cost l(x, u).
    fn stage(&self, x: &SVector<f64, NX>, u: f64) -> f64;
    /// Derivatives of the stage cost.
    fn stage_derivs(&self, x: &SVector<f64, NX>, u: f64) -> StageDerivs<NX>;
    /// Final cost l_f(x).
    fn terminal(&self, x: &SVector<f64, NX>) -> f64;
    /// (∂l_f/∂x, ∂²l_f/∂x²).
    fn terminal_derivs(&self, x: &SVector<f64, NX>) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>);
    /// The problem's state for a pendulum state.
    fn encode(&self, s: &State) -> SVector<f64, NX>;
    /// The pendulum angle (in (−π, π] for the 3-state form) and velocity.
    fn decode(&self, x: &SVector<f64, NX>) -> State;
    /// Change the goal (the MPC and `set_goal`).
    fn set_goal(&mut self, goal: &State);
}

/// The reference pendulum problem with `NX` = 2 or 3 states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefPendulum<const NX: usize> {
    model: PlanModel,
    scheme: Scheme,
    dt_s: f64,
    w: CostWeights,
    ml2: f64,
    mgl: f64,
    goal: SVector<f64, NX>,
    e_goal: f64,
}

/// The 2-state formulation [θ, θ̇].
pub type RefPendulum2 = RefPendulum<2>;
/// The 3-state formulation [cos θ, sin θ, θ̇].
pub type RefPendulum3 = RefPendulum<3>;

impl<const NX: usize> RefPendulum<NX> {
    /// The problem for plant `p`, step `dt_s`, scheme and weights, with the goal [π, 0].
    pub fn new(p: &PendulumParams, scheme: Scheme, dt_s: f64, w: CostWeights) -> Self {
        assert!(NX == 2 || NX == 3, "only the 2- and 3-state formulations exist");
        let mut s = Self {
            model: PlanModel::new(p),
            scheme,
            dt_s,
            w,
            ml2: p.mass_kg * p.length_m * p.length_m,
            mgl: p.mgl(),
            goal: SVector::zeros(),
            e_goal: 0.0,
        };
        s.goal = s.enc(&State::UPRIGHT);
        s.e_goal = s.energy(&s.goal).0;
        s
    }

    fn enc(&self, st: &State) -> SVector<f64, NX> {
        let mut x = SVector::zeros();
        if NX == 2 {
            x[0] = st.theta_rad;
            x[1] = st.omega_rad_s;
        } else {
            x[0] = st.theta_rad.cos();
            x[1] = st.theta_rad.sin();
            x[2] = st.omega_rad_s;
        }
        x
    }

    /// (E, ∇E, ∇²E) in the problem's coordinates.
    fn energy(&self, x: &SVector<f64, NX>) -> (f64, SVector<f64, NX>, SMatrix<f64, NX, NX>) {
        let v = x[NX - 1];
        let mut g = SVector::zeros();
        let mut h = SMatrix::zeros();
        g[NX - 1] = self.ml2 * v;
        h[(NX - 1, NX - 1)] = self.ml2;
        let pot = if NX == 2 {
            g[0] = self.mgl * x[0].sin();
            h[(0, 0)] = self.mgl * x[0].cos();
            self.mgl * (1.0 - x[0].cos())
        } else {
            g[0] = -self.mgl;
            self.mgl * (1.0 - x[0])
        };
        (0.5 * self.ml2 * v * v + pot, g, h)
    }

    /// Per-coordinate weights of the squared terms.
    fn diag(&self, cp: f64, cv: f64) -> SVector<f64, NX> {
        let mut d = SVector::repeat(cp);
        d[NX - 1] = cv;
        d
    }

    fn state_cost(&self, x: &SVector<f64, NX>, cp: f64, cv: f64, cen: f64) -> f64 {
        let d = self.diag(cp, cv);
        let r = x - self.goal;
        let e = self.energy(x).0 - self.e_goal + EPS;
        (0..NX).map(|i| d[i] * (r[i] + EPS).powi(2)).sum::<f64>() + cen * e * e
    }

    fn state_derivs(
        &self,
        x: &SVector<f64, NX>,
        cp: f64,
        cv: f64,
        cen: f64,
    ) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>) {
        let d = self.diag(cp, cv);
        let r = x - self.goal;
        let (en, ge, he) = self.energy(x);
        let e = en - self.e_goal + EPS;
        let mut g = ge * (2.0 * cen * e);
        let mut h = (ge * ge.transpose() + he * e) * (2.0 * cen);
        for i in 0..NX {
            g[i] += 2.0 * d[i] * (r[i] + EPS);
            h[(i, i)] += 2.0 * d[i];
        }
        (g, h)
    }

    /// The 2-state step and its Jacobians at (θ, θ̇).
    fn step2(&self, x: &Vector2<f64>, u: f64) -> (Vector2<f64>, nalgebra::Matrix2<f64>, Vector2<f64>) {
        self.model.step_jac(self.scheme, x, u, self.dt_s)
    }
}

impl<const NX: usize> Formulation<NX> for RefPendulum<NX> {
    fn step(&self, x: &SVector<f64, NX>, u: f64) -> SVector<f64, NX> {
        if NX == 2 {
            let y = self.model.step(self.scheme, &Vector2::new(x[0], x[1]), u, self.dt_s);
            self.enc(&State::new(y[0], y[1]))
        } else {
            let y = self.model.step(self.scheme, &Vector2::new(x[1].atan2(x[0]), x[2]), u, self.dt_s);
            self.enc(&State::new(y[0], y[1]))
        }
    }

    fn step_jac(&self, x: &SVector<f64, NX>, u: f64) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>, SVector<f64, NX>) {
        let mut A = SMatrix::<f64, NX, NX>::zeros();
        let mut B = SVector::<f64, NX>::zeros();
        if NX == 2 {
            let (y, a, b) = self.step2(&Vector2::new(x[0], x[1]), u);
            A.fixed_view_mut::<2, 2>(0, 0).copy_from(&a);
            B.fixed_view_mut::<2, 1>(0, 0).copy_from(&b);
            return (self.enc(&State::new(y[0], y[1])), A, B);
        }
        let (c, s) = (x[0], x[1]);
        let r2 = c * c + s * s;
        let (y, a, b) = self.step2(&Vector2::new(s.atan2(c), x[2]), u);
        // D_in: ∂(θ, θ̇)/∂(c, s, θ̇);  D_out: ∂(cos θ', sin θ', θ̇')/∂(θ', θ̇')
        let din = SMatrix::<f64, 2, 3>::new(-s / r2, c / r2, 0.0, 0.0, 0.0, 1.0);
        let dout = SMatrix::<f64, 3, 2>::new(-y[0].sin(), 0.0, y[0].cos(), 0.0, 0.0, 1.0);
        let a3 = dout * a * din;
        let b3 = dout * b;
        A.copy_from_slice(a3.as_slice());
        B.copy_from_slice(b3.as_slice());
        (self.enc(&State::new(y[0], y[1])), A, B)
    }

    fn stage(&self, x: &SVector<f64, NX>, u: f64) -> f64 {
        self.w.s_cu * u * u + self.state_cost(x, self.w.s_cp, self.w.s_cv, self.w.s_cen)
    }

    fn stage_derivs(&self, x: &SVector<f64, NX>, u: f64) -> StageDerivs<NX> {
        let (lx, lxx) = self.state_derivs(x, self.w.s_cp, self.w.s_cv, self.w.s_cen);
        StageDerivs { lx, lu: 2.0 * self.w.s_cu * u, lxx, lux: SVector::zeros(), luu: 2.0 * self.w.s_cu }
    }

    fn terminal(&self, x: &SVector<f64, NX>) -> f64 {
        self.state_cost(x, self.w.f_cp, self.w.f_cv, self.w.f_cen)
    }

    fn terminal_derivs(&self, x: &SVector<f64, NX>) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>) {
        self.state_derivs(x, self.w.f_cp, self.w.f_cv, self.w.f_cen)
    }

    fn encode(&self, s: &State) -> SVector<f64, NX> {
        self.enc(s)
    }

    fn decode(&self, x: &SVector<f64, NX>) -> State {
        if NX == 2 { State::new(x[0], x[1]) } else { State::new(x[1].atan2(x[0]), x[2]) }
    }

    fn set_goal(&mut self, goal: &State) {
        self.goal = self.enc(goal);
        self.e_goal = self.energy(&self.goal).0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: CostWeights =
        CostWeights { s_cu: 0.3, s_cp: 2.0, s_cv: 0.7, s_cen: 1.5, f_cp: 9.0, f_cv: 3.0, f_cen: 4.0 };

    fn fd_check<const NX: usize>(f: &RefPendulum<NX>, x: SVector<f64, NX>, u: f64) {
        let h = 1e-6;
        let d = f.stage_derivs(&x, u);
        let (gx, hx) = f.terminal_derivs(&x);
        let (_, A, B) = f.step_jac(&x, u);
        for j in 0..NX {
            let mut e = SVector::<f64, NX>::zeros();
            e[j] = h;
            let num = (f.stage(&(x + e), u) - f.stage(&(x - e), u)) / (2.0 * h);
            assert!((d.lx[j] - num).abs() < 1e-5 * (1.0 + num.abs()), "lx[{j}] {} vs {num}", d.lx[j]);
            let num = (f.terminal(&(x + e)) - f.terminal(&(x - e))) / (2.0 * h);
            assert!((gx[j] - num).abs() < 1e-5 * (1.0 + num.abs()), "lfx[{j}]");
            let num = (f.stage_derivs(&(x + e), u).lx - f.stage_derivs(&(x - e), u).lx) / (2.0 * h);
            assert!((d.lxx.column(j) - num).amax() < 1e-4, "lxx col {j}");
            let num = (f.terminal_derivs(&(x + e)).0 - f.terminal_derivs(&(x - e)).0) / (2.0 * h);
            assert!((hx.column(j) - num).amax() < 1e-4, "lfxx col {j}");
            let num = (f.step(&(x + e), u) - f.step(&(x - e), u)) / (2.0 * h);
            assert!((A.column(j) - num).amax() < 1e-6, "A col {j}: {} vs {num}", A.column(j));
        }
        let num = (f.step(&x, u + h) - f.step(&x, u - h)) / (2.0 * h);
        assert!((B - num).amax() < 1e-7, "B");
        assert!((d.lu - 2.0 * W.s_cu * u).abs() < 1e-12);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let p = PendulumParams::reference_benchmark();
        let f2 = RefPendulum2::new(&p, Scheme::Rk4, 0.02, W);
        let f3 = RefPendulum3::new(&p, Scheme::Rk4, 0.02, W);
        for &(th, om, u) in &[(0.4, 1.3, 0.8), (2.9, -0.6, -1.1), (-1.0, 3.0, 0.0)] {
            fd_check(&f2, f2.encode(&State::new(th, om)), u);
            fd_check(&f3, f3.encode(&State::new(th, om)), u);
        }
    }

    #[test]
    fn goal_costs_are_tiny_and_formulations_agree_on_dynamics() {
        let p = PendulumParams::reference_benchmark();
        let f2 = RefPendulum2::new(&p, Scheme::Rk4, 0.01, W);
        let f3 = RefPendulum3::new(&p, Scheme::Rk4, 0.01, W);
        assert!(f2.terminal(&f2.encode(&State::UPRIGHT)) < 1e-9);
        assert!(f3.terminal(&f3.encode(&State::UPRIGHT)) < 1e-9);
        let s = State::new(1.0, 0.5);
        let a = f2.decode(&f2.step(&f2.encode(&s), 0.7));
        let b = f3.decode(&f3.step(&f3.encode(&s), 0.7));
        assert!((a.theta_rad - b.theta_rad).abs() < 1e-12 && (a.omega_rad_s - b.omega_rad_s).abs() < 1e-12);
    }
}
