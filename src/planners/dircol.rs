//! Direct collocation with Hermite–Simpson defects, as Drake's `DirectCollocation` (Hargraves &
//! Paris 1987; reference setup: `docs/reference.md#direct-collocation`), solved by the SQP method of
//! [`super::sqp`].
//!
//! ```text
//! variables:  x_k = [θ_k, θ̇_k], u_k (k = 0 … N−1), one time step h (equal intervals), min_dt ≤ h ≤ max_dt
//! defects:    x_c = ½(x_k + x_{k+1}) + h/8·(f_k − f_{k+1}),  u_c = ½(u_k + u_{k+1})
//!             ẋ_c = −3/(2h)·(x_k − x_{k+1}) − ¼(f_k + f_{k+1}),   ẋ_c − f(x_c, u_c) = 0      (f_k = f(x_k, u_k))
//! bounds:     |u_k| ≤ τmax,  x_0 = start,  x_{N−1} = goal
//! cost:       h·Σ_k w_k·g_k + pos_final·(θ_{N−1} − θ_g)² + vel_final·(θ̇_{N−1} − θ̇_g)²,
//!             g = control·u² + pos·(θ − θ_g)² + vel·(θ̇ − θ̇_g)²,  w = ½, 1, …, 1, ½ (Drake's trapezoid)
//! output:     the cubic Hermite state spline and the first-order-hold input, sampled every output_dt
//! ```
//! The model is the profile's plant without torque clipping (Drake's `PendulumPlant` has no
//! Coulomb friction; here it is smoothed, see [`super::model`]). Lagrangian Hessian blocks of
//! the defects come from central differences of their exact Jacobians.

use super::fddp::{FddpPlanner, FddpSettings};
use super::model::PlanModel;
use super::nlp::{Element, Nlp};
use super::sqp::{SqpSettings, solve};
use super::{IterRecord, Plan, PlanError, PlanProblem, Planner, SolveInfo, check_range};
use crate::plant::Scheme;
use crate::traj::Trajectory;
use nalgebra::{DMatrix, SMatrix, Vector2};

/// Direct-collocation settings (preset keys in `docs/planners.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DircolSettings {
    /// Number of knots N.
    pub n: usize,
    /// Lower bound of the (equal) time step h, s.
    pub min_dt_s: f64,
    /// Upper bound of h, s.
    pub max_dt_s: f64,
    /// Running cost weight of u².
    pub control_cost: f64,
    /// Running cost weight of (θ − θg)².
    pub pos_cost: f64,
    /// Running cost weight of (θ̇ − θ̇g)².
    pub vel_cost: f64,
    /// Final cost weight of (θ − θg)².
    pub pos_cost_final: f64,
    /// Final cost weight of (θ̇ − θ̇g)².
    pub vel_cost_final: f64,
    /// SQP iteration cap.
    pub max_iter: usize,
    /// Convergence tolerance (constraint violation and step).
    pub tolerance: f64,
    /// Sampling step of the output trajectory, s.
    pub output_dt_s: f64,
    /// Start the SQP from a Box-FDDP swing-up (true, the default) or cold, from the straight
    /// line between start and goal with zero torque (as Drake's example is started).
    pub warm_start: bool,
}

impl Default for DircolSettings {
    fn default() -> Self {
        Self {
            n: 21,
            min_dt_s: 0.01,
            max_dt_s: 0.5,
            control_cost: 1.0,
            pos_cost: 1.0,
            vel_cost: 1.0,
            pos_cost_final: 1.0,
            vel_cost_final: 1.0,
            max_iter: 300,
            tolerance: 1e-6,
            output_dt_s: 0.01,
            warm_start: true,
        }
    }
}

/// The direct-collocation planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DircolPlanner {
    /// Plant, start and goal.
    pub problem: PlanProblem,
    /// Settings.
    pub settings: DircolSettings,
}

/// The collocation NLP; variables `[θ_0, θ̇_0, u_0, …, θ_{N−1}, θ̇_{N−1}, u_{N−1}, h]`.
struct Collocation {
    model: PlanModel,
    s: DircolSettings,
    p: PlanProblem,
}

type Local = [f64; 7];

impl Collocation {
    fn h_index(&self) -> usize {
        3 * self.s.n
    }

    fn local(&self, z: &[f64], k: usize) -> Local {
        let mut v = [0.0; 7];
        v[..6].copy_from_slice(&z[3 * k..3 * k + 6]);
        v[6] = z[self.h_index()];
        v
    }

    fn local_idx(&self, k: usize) -> [usize; 7] {
        let b = 3 * k;
        [b, b + 1, b + 2, b + 3, b + 4, b + 5, self.h_index()]
    }

    /// Defect of one interval and its Jacobian with respect to the local variables.
    fn defect(&self, v: &Local) -> (Vector2<f64>, SMatrix<f64, 2, 7>) {
        let (x0, u0, x1, u1, h) = (Vector2::new(v[0], v[1]), v[2], Vector2::new(v[3], v[4]), v[5], v[6]);
        let (f0, a0, b0) = self.model.f_jac(&x0, u0);
        let (f1, a1, b1) = self.model.f_jac(&x1, u1);
        let xc = (x0 + x1) * 0.5 + (f0 - f1) * (h / 8.0);
        let uc = 0.5 * (u0 + u1);
        let xdc = (x0 - x1) * (-1.5 / h) - (f0 + f1) * 0.25;
        let (fc, ac, bc) = self.model.f_jac(&xc, uc);
        let id = nalgebra::Matrix2::<f64>::identity();
        // ∂x_c and ∂ẋ_c with respect to x0, u0, x1, u1, h
        let dxc = [id * 0.5 + a0 * (h / 8.0), id * 0.5 - a1 * (h / 8.0)];
        let dxcu = [b0 * (h / 8.0), b1 * (-h / 8.0)];
        let dxdc = [id * (-1.5 / h) - a0 * 0.25, id * (1.5 / h) - a1 * 0.25];
        let dxdcu = [b0 * -0.25, b1 * -0.25];
        let mut j = SMatrix::<f64, 2, 7>::zeros();
        for side in 0..2 {
            let cx = dxdc[side] - ac * dxc[side];
            let cu = dxdcu[side] - ac * dxcu[side] - bc * 0.5;
            j.fixed_view_mut::<2, 2>(0, 3 * side).copy_from(&cx);
            j.fixed_view_mut::<2, 1>(0, 3 * side + 2).copy_from(&cu);
        }
        let dxc_h = (f0 - f1) / 8.0;
        let dxdc_h = (x0 - x1) * (1.5 / (h * h));
        j.set_column(6, &(dxdc_h - ac * dxc_h));
        (xdc - fc, j)
    }

    /// Trapezoid weight of knot k.
    fn weight(&self, k: usize) -> f64 {
        if k == 0 || k + 1 == self.s.n { 0.5 } else { 1.0 }
    }

    /// (g_k, ∂g/∂(θ, θ̇, u)) of the running cost.
    fn running(&self, th: f64, om: f64, u: f64) -> (f64, [f64; 3]) {
        let (s, g) = (&self.s, &self.p.goal);
        let (eth, eom) = (th - g.theta_rad, om - g.omega_rad_s);
        let val = s.control_cost * u * u + s.pos_cost * eth * eth + s.vel_cost * eom * eom;
        (val, [2.0 * s.pos_cost * eth, 2.0 * s.vel_cost * eom, 2.0 * s.control_cost * u])
    }

    /// Cold start: the straight line from start to goal over T₀ = clamp(4 s, (N−1)·min_dt,
    /// (N−1)·max_dt), constant velocity, zero torque.
    fn line_guess(&self) -> Vec<f64> {
        let n = self.s.n;
        let span = (n - 1) as f64;
        let t0 = 4.0_f64.clamp(span * self.s.min_dt_s, span * self.s.max_dt_s);
        let (a, b) = (self.p.start, self.p.goal);
        let mut z = vec![0.0; 3 * n + 1];
        for k in 0..n {
            let s = k as f64 / span;
            z[3 * k] = a.theta_rad + s * (b.theta_rad - a.theta_rad);
            z[3 * k + 1] = (b.theta_rad - a.theta_rad) / t0;
        }
        let last = 3 * (n - 1);
        (z[1], z[last + 1]) = (a.omega_rad_s, b.omega_rad_s);
        z[3 * n] = t0 / span;
        z
    }

    /// Warm start: a Box-FDDP swing-up over T₀ = clamp(4 s, (N−1)·min_dt, (N−1)·max_dt) with RK4,
    /// sampled at the knots. Far better than a straight line: nearly feasible, within the bounds.
    fn fddp_guess(&self) -> Result<Vec<f64>, PlanError> {
        let n = self.s.n;
        let span = (n - 1) as f64;
        let t0 = 4.0_f64.clamp(span * self.s.min_dt_s, span * self.s.max_dt_s);
        let steps = 200;
        let settings = FddpSettings {
            n: steps,
            dt_s: t0 / steps as f64,
            scheme: Scheme::Rk4,
            running_cost_pos: 0.0,
            running_cost_vel: 0.0,
            running_cost_torque: 0.1,
            final_cost_pos: 1000.0,
            final_cost_vel: 100.0,
            max_iter: 50,
            stop_tolerance: 1e-9,
        };
        let plan = FddpPlanner { problem: self.p, settings }.plan(&mut |_| {})?;
        let h = t0 / span;
        let mut z = vec![0.0; 3 * n + 1];
        for k in 0..n {
            let q = plan.trajectory.sample(k as f64 * h);
            (z[3 * k], z[3 * k + 1], z[3 * k + 2]) = (q.pos_rad, q.vel_rad_s, q.torque_nm);
        }
        let (a, b, last) = (self.p.start, self.p.goal, 3 * (n - 1));
        (z[0], z[1], z[last], z[last + 1]) = (a.theta_rad, a.omega_rad_s, b.theta_rad, b.omega_rad_s);
        z[3 * n] = h;
        Ok(z)
    }
}

impl Nlp for Collocation {
    fn n(&self) -> usize {
        3 * self.s.n + 1
    }
    fn m(&self) -> usize {
        2 * (self.s.n - 1)
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (n, tl) = (self.s.n, self.p.torque_limit_nm());
        let mut lo = vec![f64::NEG_INFINITY; 3 * n + 1];
        let mut hi = vec![f64::INFINITY; 3 * n + 1];
        for k in 0..n {
            (lo[3 * k + 2], hi[3 * k + 2]) = (-tl, tl);
        }
        let (a, b, last) = (self.p.start, self.p.goal, 3 * (n - 1));
        (lo[0], hi[0], lo[1], hi[1]) = (a.theta_rad, a.theta_rad, a.omega_rad_s, a.omega_rad_s);
        (lo[last], hi[last], lo[last + 1], hi[last + 1]) = (b.theta_rad, b.theta_rad, b.omega_rad_s, b.omega_rad_s);
        (lo[3 * n], hi[3 * n]) = (self.s.min_dt_s, self.s.max_dt_s);
        (lo, hi)
    }
    fn f(&self, z: &[f64]) -> f64 {
        let (n, h, g) = (self.s.n, z[self.h_index()], self.p.goal);
        let run: f64 = (0..n).map(|k| self.weight(k) * self.running(z[3 * k], z[3 * k + 1], z[3 * k + 2]).0).sum();
        let (eth, eom) = (z[3 * (n - 1)] - g.theta_rad, z[3 * (n - 1) + 1] - g.omega_rad_s);
        h * run + self.s.pos_cost_final * eth * eth + self.s.vel_cost_final * eom * eom
    }
    fn grad(&self, z: &[f64], out: &mut [f64]) {
        let (n, h, g) = (self.s.n, z[self.h_index()], self.p.goal);
        out.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..n {
            let (val, d) = self.running(z[3 * k], z[3 * k + 1], z[3 * k + 2]);
            let w = self.weight(k);
            (0..3).for_each(|i| out[3 * k + i] = w * h * d[i]);
            out[3 * n] += w * val;
        }
        out[3 * (n - 1)] += 2.0 * self.s.pos_cost_final * (z[3 * (n - 1)] - g.theta_rad);
        out[3 * (n - 1) + 1] += 2.0 * self.s.vel_cost_final * (z[3 * (n - 1) + 1] - g.omega_rad_s);
    }
    fn c(&self, z: &[f64], out: &mut [f64]) {
        for k in 0..self.s.n - 1 {
            let (d, _) = self.defect(&self.local(z, k));
            (out[2 * k], out[2 * k + 1]) = (d[0], d[1]);
        }
    }
    fn jac(&self, z: &[f64]) -> Vec<(usize, usize, f64)> {
        let mut t = Vec::with_capacity(28 * self.s.n);
        for k in 0..self.s.n - 1 {
            let (_, j) = self.defect(&self.local(z, k));
            for (c, &col) in self.local_idx(k).iter().enumerate() {
                t.push((2 * k, col, j[(0, c)]));
                t.push((2 * k + 1, col, j[(1, c)]));
            }
        }
        t
    }
    fn hessian(&self, z: &[f64], lambda: &[f64]) -> Vec<Element> {
        let n = self.s.n;
        let mut out = Vec::with_capacity(2 * n);
        for k in 0..n - 1 {
            let lam = Vector2::new(lambda[2 * k], lambda[2 * k + 1]);
            let v = self.local(z, k);
            let mut h = DMatrix::zeros(7, 7);
            for c in 0..7 {
                let eps = 1e-6 * (1.0 + v[c].abs());
                let (mut vp, mut vm) = (v, v);
                vp[c] += eps;
                vm[c] -= eps;
                let gp = self.defect(&vp).1.transpose() * lam;
                let gm = self.defect(&vm).1.transpose() * lam;
                h.set_column(c, &((gp - gm) / (2.0 * eps)));
            }
            out.push(Element { idx: self.local_idx(k).to_vec(), h: (&h + h.transpose()) * 0.5 });
        }
        let (s, hz) = (&self.s, z[self.h_index()]);
        for k in 0..n {
            let w = self.weight(k);
            let (_, d) = self.running(z[3 * k], z[3 * k + 1], z[3 * k + 2]);
            let mut h = DMatrix::zeros(4, 4);
            let curv = [s.pos_cost, s.vel_cost, s.control_cost];
            for i in 0..3 {
                h[(i, i)] = 2.0 * w * hz * curv[i];
                (h[(i, 3)], h[(3, i)]) = (w * d[i], w * d[i]);
            }
            if k == n - 1 {
                h[(0, 0)] += 2.0 * s.pos_cost_final;
                h[(1, 1)] += 2.0 * s.vel_cost_final;
            }
            out.push(Element { idx: vec![3 * k, 3 * k + 1, 3 * k + 2, 3 * n], h });
        }
        out
    }
}

impl Collocation {
    /// Sample the Hermite state spline and first-order-hold input every `output_dt_s`.
    fn sample(&self, z: &[f64]) -> Result<Trajectory, PlanError> {
        let (n, h) = (self.s.n, z[self.h_index()]);
        let total = h * (n - 1) as f64;
        let rows = (total / self.s.output_dt_s).floor() as usize + 1;
        let mut times: Vec<f64> = (0..rows).map(|i| i as f64 * self.s.output_dt_s).collect();
        if total - times[rows - 1] > 1e-9 {
            times.push(total);
        }
        let (mut pos, mut vel, mut tau) = (Vec::new(), Vec::new(), Vec::new());
        for &t in &times {
            let k = ((t / h).floor() as usize).min(n - 2);
            let s = ((t - k as f64 * h) / h).clamp(0.0, 1.0);
            let (x0, u0) = (Vector2::new(z[3 * k], z[3 * k + 1]), z[3 * k + 2]);
            let (x1, u1) = (Vector2::new(z[3 * k + 3], z[3 * k + 4]), z[3 * k + 5]);
            let (f0, f1) = (self.model.f(&x0, u0), self.model.f(&x1, u1));
            let (h00, h10, h01, h11) = (
                2.0 * s.powi(3) - 3.0 * s * s + 1.0,
                s.powi(3) - 2.0 * s * s + s,
                -2.0 * s.powi(3) + 3.0 * s * s,
                s.powi(3) - s * s,
            );
            let x = x0 * h00 + f0 * (h * h10) + x1 * h01 + f1 * (h * h11);
            pos.push(x[0]);
            vel.push(x[1]);
            tau.push(u0 + s * (u1 - u0));
        }
        Ok(Trajectory::new(times, pos, vel, tau)?)
    }
}

impl Planner for DircolPlanner {
    fn name(&self) -> &'static str {
        "dircol"
    }

    fn plan(&mut self, progress: &mut dyn FnMut(&IterRecord)) -> Result<Plan, PlanError> {
        let s = self.settings;
        check_range("n", s.n as f64, 3.0, 1e5)?;
        check_range("min_dt_s", s.min_dt_s, 1e-6, s.max_dt_s)?;
        check_range("output_dt_s", s.output_dt_s, 1e-5, 1.0)?;
        check_range("torque_limit_nm", self.problem.torque_limit_nm(), 1e-9, f64::MAX)?;
        let nlp = Collocation { model: PlanModel::new(&self.problem.params), s, p: self.problem };
        let sqp = SqpSettings { max_iter: s.max_iter, tolerance: s.tolerance };
        let guess = if s.warm_start { nlp.fddp_guess()? } else { nlp.line_guess() };
        let r = solve(&nlp, guess, &sqp, progress)?;
        let iterations = r.trace.len();
        if !r.converged && r.violation > 1e-4 {
            return Err(PlanError::Infeasible { planner: "dircol", iterations, violation: r.violation });
        }
        let h = r.z[nlp.h_index()];
        let status = if r.converged {
            format!("converged: ‖c‖∞ = {:.1e}, T = {:.4} s (h = {h:.5} s)", r.violation, h * (s.n - 1) as f64)
        } else {
            format!("stopped at max_iter = {} (‖c‖∞ = {:.1e})", s.max_iter, r.violation)
        };
        Ok(Plan {
            trajectory: nlp.sample(&r.z)?,
            cost: r.f,
            iterations,
            trace: r.trace,
            converged: r.converged,
            info: SolveInfo { planner: "dircol", status, dt_s: s.output_dt_s },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::TorqueLimit;
    use crate::plant::PendulumParams;

    fn nlp() -> Collocation {
        let p = PlanProblem::swing_up(PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None), TorqueLimit::new(1.5));
        Collocation { model: PlanModel::new(&p.params), s: DircolSettings { n: 5, ..DircolSettings::default() }, p }
    }

    #[test]
    fn defect_jacobian_and_gradient_match_finite_differences() {
        let c = nlp();
        let v: Local = [0.3, 1.1, 0.4, 0.9, -0.5, -1.0, 0.15];
        let (_, j) = c.defect(&v);
        for col in 0..7 {
            let (mut vp, mut vm) = (v, v);
            vp[col] += 1e-6;
            vm[col] -= 1e-6;
            let num = (c.defect(&vp).0 - c.defect(&vm).0) / 2e-6;
            assert!((j.column(col) - num).amax() < 1e-6, "col {col}: {} vs {num}", j.column(col));
        }
        let z: Vec<f64> = (0..16).map(|i| 0.1 * i as f64 + 0.05).collect();
        let mut g = vec![0.0; 16];
        c.grad(&z, &mut g);
        for i in 0..16 {
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[i] += 1e-6;
            zm[i] -= 1e-6;
            let num = (c.f(&zp) - c.f(&zm)) / 2e-6;
            assert!((g[i] - num).abs() < 1e-5 * (1.0 + num.abs()), "grad {i}: {} vs {num}", g[i]);
        }
    }
}
