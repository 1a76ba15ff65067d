//! Box-FDDP: feasibility-driven DDP with control bounds (Mastalli et al., "Crocoddyl: an
//! efficient and versatile framework for multi-contact optimal control", ICRA 2020, and
//! Mastalli et al., "A feasibility-driven approach to control-limited DDP", Autonomous Robots
//! 2022), following Crocoddyl's `SolverFDDP` / `SolverBoxFDDP` (`docs/reference.md#fddp` for the problem).
//!
//! ```text
//! problem:  min Σ_t dt·(½w_p(θ_t−θ_g)² + ½w_v(θ̇_t−θ̇_g)² + ½w_u u_t²) + ½W_p(θ_N−θ_g)² + ½W_v(θ̇_N−θ̇_g)²
//!           x_{t+1} = f(x_t, u_t) (semi-implicit Euler at dt, as Crocoddyl),  |u_t| ≤ τmax
//! gaps:     f̄_0 = x̂_0 − x_0,  f̄_{t+1} = f(x_t, u_t) − x_{t+1}   (multiple shooting: may be infeasible)
//! backward: V_N = l_f, V_x,N += V_xx,N·f̄_N;  Q terms as DDP;  k = clamp(−Q_u/(Q_uu+μ), bounds − u_t)
//!           (box QP), K = −Q_ux/(Q_uu+μ) or 0 if clamped;  V_xx += μI;  V_x,t += V_xx,t·f̄_t
//! forward:  û_t = clamp(u_t + αk_t + K_t(x̂_t − x_t)),  x̂_{t+1} = f(x̂_t, û_t) − (1 − α)·f̄_{t+1}
//! expected: ΔJ(α) = α(d₁ + ½αd₂), d₁ = −ΣQ_u k − ΣV_x·f̄ + Σf̄·V_xx(x̂ − x), d₂ = −Σk Q_uu k + Σf̄·V_xx f̄ − 2(…)
//! accept:   ΔJ_exp ≥ 0: ΔJ > 0.1·ΔJ_exp;  ΔJ_exp < 0 (closing gaps may cost): ΔJ < 2·ΔJ_exp
//! μ: ×10 when α ≤ 0.01, ÷10 when α > 0.5, in [1e-9, 1e9];  stop when feasible and |d₁ + ½d₂| < tol
//! ```
//! The bound makes this BoxFDDP; the reference's example runs plain FDDP and exceeds the limit
//! (4.48 N·m against 2). Differences from the reference: the dynamics are the profile's plant
//! (the reference's URDF gives Pinocchio a joint inertia of 2·m·l² and no damping); the output
//! has N + 1 rows at t = k·dt (the reference stretches N rows over N·dt).
use super::boxqp::solve_box_qp;
use super::model::PlanModel;
use super::{IterRecord, Plan, PlanError, PlanProblem, Planner, SolveInfo, check_range, knots_to_trajectory};
use crate::actuator::TorqueLimit;
use crate::plant::{Scheme, State};
use nalgebra::{Matrix2, Vector2};

/// Box-FDDP settings (preset keys in `docs/planners.md`; defaults are Crocoddyl's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FddpSettings {
    /// Number of steps (controls); N + 1 knots.
    pub n: usize,
    /// Step, s.
    pub dt_s: f64,
    /// Discretisation (Crocoddyl's Euler is semi-implicit).
    pub scheme: Scheme,
    /// Running weight of the position residual (cost ½·w·r²·dt).
    pub running_cost_pos: f64,
    /// Running weight of the velocity residual.
    pub running_cost_vel: f64,
    /// Running weight of the torque (½·w·u²·dt).
    pub running_cost_torque: f64,
    /// Final weight of the position residual (½·w·r²).
    pub final_cost_pos: f64,
    /// Final weight of the velocity residual.
    pub final_cost_vel: f64,
    /// Iteration cap.
    pub max_iter: usize,
    /// Stop when the expected improvement |d₁ + ½d₂| is below this (and the trajectory is feasible).
    pub stop_tolerance: f64,
}

impl Default for FddpSettings {
    fn default() -> Self {
        Self {
            n: 150,
            dt_s: 0.04,
            scheme: Scheme::SemiImplicitEuler,
            running_cost_pos: 1e-5,
            running_cost_vel: 1e-5,
            running_cost_torque: 1e-4,
            final_cost_pos: 1e10,
            final_cost_vel: 1e10,
            max_iter: 100,
            stop_tolerance: 1e-9,
        }
    }
}

const REG_MIN: f64 = 1e-9;
const REG_MAX: f64 = 1e9;
const REG_FACTOR: f64 = 10.0;
const TH_ACCEPT: f64 = 0.1;
const TH_ACCEPT_NEG: f64 = 2.0;
const TH_GRAD: f64 = 1e-12;
const STEPS: [f64; 10] = [1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625, 0.0078125, 0.00390625, 0.001953125];

/// The Box-FDDP planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FddpPlanner {
    /// Plant, start and goal.
    pub problem: PlanProblem,
    /// Settings.
    pub settings: FddpSettings,
}

/// Solver state (multiple-shooting iterate, gaps, value function, gains).
struct Fddp {
    model: PlanModel,
    s: FddpSettings,
    x0: Vector2<f64>,
    goal: Vector2<f64>,
    limit: TorqueLimit,
    xs: Vec<Vector2<f64>>,
    us: Vec<f64>,
    fs: Vec<Vector2<f64>>,
    vx: Vec<Vector2<f64>>,
    vxx: Vec<Matrix2<f64>>,
    ks: Vec<f64>,
    gains: Vec<Vector2<f64>>,
    xs_try: Vec<Vector2<f64>>,
    us_try: Vec<f64>,
    feasible: bool,
    reg: f64,
    cost: f64,
    dg: f64,
    dq: f64,
    /// |expected improvement of the full step| (Crocoddyl's stopping criterion).
    stop: f64,
}

impl Fddp {
    fn new(problem: &PlanProblem, s: FddpSettings) -> Self {
        let x0 = problem.start.to_vector();
        let n = s.n;
        let mut f = Self {
            model: PlanModel::new(&problem.params),
            s,
            x0,
            goal: problem.goal.to_vector(),
            limit: problem.torque_limit,
            xs: vec![x0; n + 1],
            us: vec![0.0; n],
            fs: vec![Vector2::zeros(); n + 1],
            vx: vec![Vector2::zeros(); n + 1],
            vxx: vec![Matrix2::zeros(); n + 1],
            ks: vec![0.0; n],
            gains: vec![Vector2::zeros(); n],
            xs_try: vec![x0; n + 1],
            us_try: vec![0.0; n],
            feasible: false,
            reg: REG_MIN,
            cost: 0.0,
            dg: 0.0,
            dq: 0.0,
            stop: 0.0,
        };
        f.cost = f.total_cost(&f.xs, &f.us);
        f.update_gaps();
        f
    }

    fn running(&self, x: &Vector2<f64>, u: f64) -> f64 {
        let r = x - self.goal;
        0.5 * self.s.dt_s
            * (self.s.running_cost_pos * r[0] * r[0]
                + self.s.running_cost_vel * r[1] * r[1]
                + self.s.running_cost_torque * u * u)
    }

    fn terminal(&self, x: &Vector2<f64>) -> f64 {
        let r = x - self.goal;
        0.5 * (self.s.final_cost_pos * r[0] * r[0] + self.s.final_cost_vel * r[1] * r[1])
    }

    fn total_cost(&self, xs: &[Vector2<f64>], us: &[f64]) -> f64 {
        let stage: f64 = xs.iter().zip(us).map(|(x, &u)| self.running(x, u)).sum();
        stage + xs.last().map_or(0.0, |x| self.terminal(x))
    }

    fn step(&self, x: &Vector2<f64>, u: f64) -> Vector2<f64> {
        self.model.step(self.s.scheme, x, u, self.s.dt_s)
    }

    fn update_gaps(&mut self) {
        self.fs[0] = self.x0 - self.xs[0];
        for t in 0..self.us.len() {
            self.fs[t + 1] = self.step(&self.xs[t], self.us[t]) - self.xs[t + 1];
        }
        if self.feasible {
            self.fs.iter_mut().for_each(|f| *f = Vector2::zeros());
        }
    }

    fn gap_norm(&self) -> f64 {
        self.fs.iter().fold(0.0, |m: f64, f| m.max(f.amax()))
    }

    /// Backward pass; false when Q_uu + μ is not positive.
    fn backward(&mut self) -> bool {
        let (s, n) = (self.s, self.us.len());
        let r = self.xs[n] - self.goal;
        self.vxx[n] = Matrix2::new(s.final_cost_pos, 0.0, 0.0, s.final_cost_vel) + Matrix2::identity() * self.reg;
        self.vx[n] = Vector2::new(s.final_cost_pos * r[0], s.final_cost_vel * r[1]) + self.vxx[n] * self.fs[n];
        (self.dg, self.dq, self.stop) =
            (-self.vx[n].dot(&self.fs[n]), self.fs[n].dot(&(self.vxx[n] * self.fs[n])), 0.0);
        for t in (0..n).rev() {
            let (x, u) = (self.xs[t], self.us[t]);
            let (_, a, b) = self.model.step_jac(s.scheme, &x, u, s.dt_s);
            let r = x - self.goal;
            let (vx, vxx) = (self.vx[t + 1], self.vxx[t + 1]);
            let vxx_a = vxx * a;
            let qx = Vector2::new(s.running_cost_pos * r[0], s.running_cost_vel * r[1]) * s.dt_s + a.transpose() * vx;
            let qu = s.running_cost_torque * s.dt_s * u + b.dot(&vx);
            let qxx = Matrix2::new(s.running_cost_pos, 0.0, 0.0, s.running_cost_vel) * s.dt_s + a.transpose() * vxx_a;
            let qux = vxx_a.transpose() * b;
            let quu = s.running_cost_torque * s.dt_s + b.dot(&(vxx * b));
            let Some(sol) = solve_box_qp(quu + self.reg, qu, -self.limit.nm() - u, self.limit.nm() - u) else {
                return false;
            };
            let k = sol.delta;
            let gain = if sol.clamped { Vector2::zeros() } else { qux * (-1.0 / (quu + self.reg)) };
            let mut v_xx = qxx + gain * gain.transpose() * quu + gain * qux.transpose() + qux * gain.transpose();
            v_xx = (v_xx + v_xx.transpose()) * 0.5 + Matrix2::identity() * self.reg;
            self.vx[t] = qx + gain * (quu * k + qu) + qux * k + v_xx * self.fs[t];
            self.vxx[t] = v_xx;
            self.ks[t] = k;
            self.gains[t] = gain;
            self.dg += -qu * k - self.vx[t].dot(&self.fs[t]);
            self.dq += -k * quu * k + self.fs[t].dot(&(v_xx * self.fs[t]));
        }
        self.stop = (self.dg + 0.5 * self.dq).abs();
        true
    }

    /// Forward pass with step α into the `_try` buffers; returns the trial cost.
    fn forward(&mut self, alpha: f64) -> f64 {
        let closed = self.feasible || alpha == 1.0;
        self.xs_try[0] = if closed { self.x0 } else { self.x0 - self.fs[0] * (1.0 - alpha) };
        for t in 0..self.us.len() {
            let dx = self.xs_try[t] - self.xs[t];
            let u = self.limit.clamp(self.us[t] + alpha * self.ks[t] + self.gains[t].dot(&dx));
            self.us_try[t] = u;
            let next = self.step(&self.xs_try[t], u);
            self.xs_try[t + 1] = if closed { next } else { next - self.fs[t + 1] * (1.0 - alpha) };
        }
        self.total_cost(&self.xs_try, &self.us_try)
    }

    /// The expected improvement (d₁, d₂) after a forward pass.
    fn expected(&self) -> (f64, f64) {
        if self.feasible {
            return (self.dg, self.dq);
        }
        let dv: f64 = (0..self.xs.len()).map(|t| self.fs[t].dot(&(self.vxx[t] * (self.xs_try[t] - self.xs[t])))).sum();
        (self.dg + dv, self.dq - 2.0 * dv)
    }

    fn iterate(&mut self, iteration: usize) -> Result<IterRecord, PlanError> {
        while !self.backward() {
            if self.reg >= REG_MAX {
                return Err(PlanError::Diverged {
                    planner: "fddp",
                    iteration,
                    what: "Q_uu (regulariser at its maximum)",
                });
            }
            self.reg = (self.reg * REG_FACTOR).min(REG_MAX);
        }
        let mut rec = IterRecord { iteration, cost: self.cost, ..IterRecord::default() };
        for &alpha in &STEPS {
            let trial = self.forward(alpha);
            let (d1, d2) = self.expected();
            let expected = alpha * (d1 + 0.5 * d2 * alpha);
            let dv = self.cost - trial;
            let accept = trial.is_finite()
                && (d1 < TH_GRAD
                    || if expected >= 0.0 { dv > TH_ACCEPT * expected } else { dv < TH_ACCEPT_NEG * expected });
            if accept {
                (rec.reduction, rec.reduction_ratio, rec.step) =
                    (dv, dv / expected.abs().max(f64::MIN_POSITIVE), alpha);
                std::mem::swap(&mut self.xs, &mut self.xs_try);
                std::mem::swap(&mut self.us, &mut self.us_try);
                self.feasible = self.feasible || alpha == 1.0;
                self.cost = trial;
                self.update_gaps();
                break;
            }
        }
        if rec.step > 0.5 {
            self.reg = (self.reg / REG_FACTOR).max(REG_MIN);
        } else if rec.step <= 0.01 {
            self.reg = (self.reg * REG_FACTOR).min(REG_MAX);
        }
        (rec.cost, rec.regularization, rec.infeasibility) = (self.cost, self.reg, self.gap_norm());
        if !self.cost.is_finite() {
            return Err(PlanError::Diverged { planner: "fddp", iteration, what: "cost" });
        }
        Ok(rec)
    }
}

impl Planner for FddpPlanner {
    fn name(&self) -> &'static str {
        "fddp"
    }

    fn plan(&mut self, progress: &mut dyn FnMut(&IterRecord)) -> Result<Plan, PlanError> {
        check_range("dt_s", self.settings.dt_s, 1e-5, 1.0)?;
        check_range("n", self.settings.n as f64, 1.0, 1e6)?;
        check_range("torque_limit_nm", self.problem.torque_limit_nm(), 1e-9, f64::MAX)?;
        let mut solver = Fddp::new(&self.problem, self.settings);
        let mut trace = Vec::with_capacity(self.settings.max_iter);
        let mut status = format!("stopped at max_iter = {}", self.settings.max_iter);
        let mut converged = false;
        for it in 1..=self.settings.max_iter {
            let rec = solver.iterate(it)?;
            progress(&rec);
            trace.push(rec);
            if solver.feasible && solver.stop < self.settings.stop_tolerance {
                status = format!(
                    "converged: expected improvement {:.3e} < {:.1e}, feasible",
                    solver.stop, self.settings.stop_tolerance
                );
                converged = true;
                break;
            }
        }
        let states: Vec<State> = solver.xs.iter().map(|x| State::new(x[0], x[1])).collect();
        let trajectory = knots_to_trajectory(&states, &solver.us, self.settings.dt_s)?;
        Ok(Plan {
            trajectory,
            cost: solver.cost,
            iterations: trace.len(),
            trace,
            converged,
            info: SolveInfo { planner: "fddp", status, dt_s: self.settings.dt_s },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::PendulumParams;
    use std::f64::consts::PI;

    fn plan(torque_limit_nm: f64, scheme: Scheme) -> Plan {
        let params = PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None);
        let settings = FddpSettings {
            n: 300,
            dt_s: 0.01,
            scheme,
            running_cost_pos: 0.0,
            running_cost_vel: 0.0,
            running_cost_torque: 0.1,
            final_cost_pos: 1000.0,
            final_cost_vel: 1.0,
            ..FddpSettings::default()
        };
        FddpPlanner { problem: PlanProblem::swing_up(params, TorqueLimit::new(torque_limit_nm)), settings }
            .plan(&mut |_| {})
            .unwrap()
    }

    #[test]
    fn swings_up_with_an_active_bound() {
        for scheme in [Scheme::SemiImplicitEuler, Scheme::Rk4] {
            let p = plan(1.5, scheme);
            let (th, om) = p.trajectory.final_state();
            assert!((th - PI).abs() < 0.05 && om.abs() < 0.1, "{scheme}: {th} {om}");
            let max = p.trajectory.max_abs_torque_nm();
            assert!(max <= 1.5 && max > 1.5 - 1e-9, "{scheme}: the bound is active and respected ({max})");
            assert!(p.trace.iter().all(|r| r.step > 0.0), "{scheme}: every iteration made progress");
            assert!(p.trace.windows(2).all(|w| w[1].cost <= w[0].cost + 1e-12), "feasible from the start: monotone");
        }
    }

    #[test]
    fn closes_gaps_of_an_infeasible_warm_start() {
        let params = PendulumParams::reference_benchmark();
        let s = FddpSettings {
            n: 100,
            dt_s: 0.02,
            final_cost_pos: 1000.0,
            final_cost_vel: 10.0,
            ..FddpSettings::default()
        };
        let mut f = Fddp::new(&PlanProblem::swing_up(params, TorqueLimit::new(2.5)), s);
        for (t, x) in f.xs.iter_mut().enumerate() {
            *x = Vector2::new(PI * t as f64 / 100.0, 0.0); // a straight line: not a solution of the dynamics
        }
        f.update_gaps();
        assert!(f.gap_norm() > 0.01);
        let mut closed_at = None;
        for it in 1..=100 {
            let rec = f.iterate(it).unwrap();
            if closed_at.is_none() && f.feasible {
                closed_at = Some(it);
                assert!(rec.infeasibility == 0.0);
            }
        }
        assert!(closed_at.is_some(), "the gaps close");
        assert!((f.xs[100] - Vector2::new(PI, 0.0)).amax() < 0.1, "{}", f.xs[100]);
    }
}
