//! Iterative LQR with box-constrained controls (reference `ilqr.py` / `ilqr_sympy.py`,
//! `docs/reference.md#ilqr-solver`;
//! the algorithm of Li & Todorov 2004 with the control bounds of Tassa et al. 2014).
//!
//! ```text
//! J(x, u) = Σ_{i=0}^{N−2} l(x_i, u_i) / N + l_f(x_{N−1})          (N = number of states, as the reference)
//! backward: V = l_f;  for n = N−2 … 0:
//!     Q_x = s·l_x + AᵀV_x,  Q_u = s·l_u + BᵀV_x,  Q_xx = s·l_xx + AᵀV_xxA,  Q_ux = BᵀV_xxA,  Q_uu = s·l_uu + BᵀV_xxB
//!     k = clamp(−Q_u/(Q_uu + μ), −τmax − u_n, τmax − u_n);  K = −Q_ux/(Q_uu + μ), or 0 when k is clamped
//!     exact (default):  V_x = Q_x + KQ_uu k + KQ_u + Q_uxᵀk,   V_xx = Q_xx + KQ_uuKᵀ + KQ_ux + Q_uxᵀKᵀ
//!     sympy:            V_x = Q_x − KQ_uu k,                  V_xx = Q_xx − KQ_uuKᵀ
//!     drake:            V_x = Q_x + KQ_u + ½(Q_uxᵀk + KQ_uu k), V_xx as exact
//!     expected reduction += −Q_u k − ½ k Q_uu k
//! forward (step α):  û_n = clamp(u_n + α·k_n + K_n·(x̂_n − x_n), ±τmax),  x̂_{n+1} = f(x̂_n, û_n)
//! accept if J(x̂, û) < J: μ ← 0.7·μ, else μ ← 2·μ;  μ ∈ [0.01, 10⁴];  stop when expected reduction ≤ break
//! ```
//! Q_uu in the value updates and the expected reduction is the unregularised one, as in the
//! reference. The two reference solvers differ only in the value update
//! (`ilqr_sympy.py: V_terms` and `ilqr.py: _V_terms`); both equal the exact one only at μ = 0.
//!
//! Differences from the reference by default, each a setting: (1) a backtracking line search
//! α ∈ {1, ½, …, 2⁻⁹} (`line_search`, default on; off = the reference's full steps); (2) the
//! torque bound is a box on k (above) and a clamp in the forward pass, so every iterate is a
//! feasible rollout within ±τmax (`bounded`; the reference has no limits); (3) the value
//! update is the exact one for any (k, K) (Tassa et al.; `value_update = "sympy"` or
//! `"drake"` for the reference's); (4) `s` scales the stage derivatives: `s = 1/N`
//! (`derivatives = "consistent"`, default) makes the backward pass model the cost J actually
//! evaluated, `s = 1` (`"reference"`) is the reference's mismatch; (5) the initial controls
//! are a constant `init_torque_nm` (`init_seed = S`: the reference's
//! `np.random.seed(S); randn(N−1)·1e-4`, bit for bit, `crate::rng`). A planner preset with
//! `derivatives = "reference"` takes the reference's sympy solver for every one of these
//! (full steps excepted: `line_search` stays its own key).

use super::boxqp::solve_box_qp;
use super::cost::{CostWeights, Formulation, RefPendulum2, RefPendulum3};
use super::{IterRecord, Plan, PlanError, PlanProblem, Planner, SolveInfo, check_range, knots_to_trajectory};
use crate::actuator::TorqueLimit;
use crate::plant::{Scheme, State};
use nalgebra::{SMatrix, SVector};

/// Regulariser schedule of the reference.
pub const REGU_MIN: f64 = 0.01;
/// Upper clamp of the regulariser.
pub const REGU_MAX: f64 = 1e4;
/// Line-search step lengths tried in order.
pub const STEPS: [f64; 10] = [1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625, 0.0078125, 0.00390625, 0.001953125];

/// How the stage-cost derivatives are scaled in the backward pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Derivatives {
    /// By 1/N, consistent with the evaluated cost.
    #[default]
    Consistent,
    /// Unscaled, as the reference (its backward pass models Σ l + l_f, its cost Σ l/N + l_f).
    Reference,
}

/// The value-function update of the backward pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ValueUpdate {
    /// The exact update for the gains used (Tassa et al. 2012).
    #[default]
    Exact,
    /// The reference's sympy solver (`ilqr_sympy.py`).
    Sympy,
    /// The reference's drake solver (`ilqr.py`).
    Drake,
}

impl ValueUpdate {
    /// The preset spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            ValueUpdate::Exact => "exact",
            ValueUpdate::Sympy => "sympy",
            ValueUpdate::Drake => "drake",
        }
    }
}

/// iLQR settings (preset keys in `docs/planners.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlqrSettings {
    /// Number of states N (N − 1 controls).
    pub n: usize,
    /// Iteration cap.
    pub max_iter: usize,
    /// Stop when the expected reduction is at most this.
    pub break_cost_redu: f64,
    /// Initial regulariser.
    pub regu_init: f64,
    /// Backtracking line search (off: full steps only, as the reference).
    pub line_search: bool,
    /// Stage-derivative scaling.
    pub derivatives: Derivatives,
    /// Initial constant control, N·m.
    pub init_torque_nm: f64,
    /// The value-function update.
    pub value_update: ValueUpdate,
    /// Bound the controls by the torque limit (off: unbounded, as the reference).
    pub bounded: bool,
    /// `Some(S)`: the initial controls are numpy's `seed(S); randn(N−1)·1e-4` instead of
    /// the constant.
    pub init_seed: Option<u32>,
}

impl Default for IlqrSettings {
    fn default() -> Self {
        Self {
            n: 300,
            max_iter: 100,
            break_cost_redu: 1e-6,
            regu_init: 100.0,
            line_search: true,
            derivatives: Derivatives::Consistent,
            init_torque_nm: 1e-4,
            value_update: ValueUpdate::Exact,
            bounded: true,
            init_seed: None,
        }
    }
}

/// Outcome of one iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The record for the trace.
    pub record: IterRecord,
    /// Expected reduction of the full step.
    pub expected: f64,
}

/// An iLQR solver with preallocated buffers (iterating does not allocate).
#[derive(Debug, Clone)]
pub struct Ilqr<const NX: usize, F: Formulation<NX>> {
    /// The problem.
    pub problem: F,
    settings: IlqrSettings,
    limit: TorqueLimit,
    x0: SVector<f64, NX>,
    xs: Vec<SVector<f64, NX>>,
    us: Vec<f64>,
    xs_new: Vec<SVector<f64, NX>>,
    us_new: Vec<f64>,
    ks: Vec<f64>,
    gains: Vec<SVector<f64, NX>>,
    cost: f64,
    regu: f64,
}

impl<const NX: usize, F: Formulation<NX>> Ilqr<NX, F> {
    /// A solver for `problem` from `start`, controls bounded by `limit` (`TorqueLimit::NONE`:
    /// unbounded).
    pub fn new(problem: F, settings: IlqrSettings, start: &State, limit: TorqueLimit) -> Result<Self, PlanError> {
        check_range("n", settings.n as f64, 2.0, 1e6)?;
        check_range("break_cost_redu", settings.break_cost_redu, f64::MIN, f64::MAX)?;
        check_range("regu_init", settings.regu_init, REGU_MIN, REGU_MAX)?;
        if limit != TorqueLimit::NONE {
            check_range("torque_limit_nm", limit.nm(), 1e-9, f64::MAX)?;
        }
        check_range("init_torque_nm", settings.init_torque_nm, -limit.nm(), limit.nm())?;
        let n = settings.n;
        let x0 = problem.encode(start);
        let mut s = Self {
            problem,
            settings,
            limit,
            x0,
            xs: vec![x0; n],
            us: match settings.init_seed {
                None => vec![settings.init_torque_nm; n - 1],
                Some(seed) => randn_controls(seed, n - 1, limit),
            },
            xs_new: vec![x0; n],
            us_new: vec![0.0; n - 1],
            ks: vec![0.0; n - 1],
            gains: vec![SVector::zeros(); n - 1],
            cost: 0.0,
            regu: settings.regu_init,
        };
        s.rollout();
        Ok(s)
    }

    /// Settings.
    pub fn settings(&self) -> &IlqrSettings {
        &self.settings
    }

    /// Set the start state (the measured state in MPC); call [`Ilqr::rollout`] after.
    pub fn set_start(&mut self, start: &State) {
        self.x0 = self.problem.encode(start);
    }

    /// Drop the first control and repeat the last (the reference's `shift`), then roll out.
    pub fn shift(&mut self) {
        self.us.rotate_left(1);
        let n = self.us.len();
        if n >= 2 {
            self.us[n - 1] = self.us[n - 2];
        }
        self.rollout();
    }

    /// Replace the controls (clamped to the bound) and roll out.
    pub fn set_controls(&mut self, us: &[f64]) {
        for (dst, src) in self.us.iter_mut().zip(us.iter().chain(std::iter::repeat(&0.0))) {
            *dst = self.limit.clamp(*src);
        }
        self.rollout();
    }

    /// Restart from `None` controls: the reference's random guess when `init_seed` is set
    /// (drawn afresh from the seed), else zero; then roll out.
    pub fn restart_controls(&mut self) {
        match self.settings.init_seed {
            Some(seed) => {
                let us = randn_controls(seed, self.us.len(), self.limit);
                self.set_controls(&us);
            }
            None => self.set_controls(&[]),
        }
    }

    /// Reset the regulariser to its initial value.
    pub fn reset_regularization(&mut self) {
        self.regu = self.settings.regu_init;
    }

    /// Roll the current controls out from the start and evaluate the cost.
    pub fn rollout(&mut self) {
        self.xs[0] = self.x0;
        for i in 0..self.us.len() {
            self.xs[i + 1] = self.problem.step(&self.xs[i], self.us[i]);
        }
        self.cost = self.cost_of(&self.xs, &self.us);
    }

    fn cost_of(&self, xs: &[SVector<f64, NX>], us: &[f64]) -> f64 {
        let n = xs.len() as f64;
        let stage: f64 = xs.iter().zip(us).map(|(x, &u)| self.problem.stage(x, u) / n).sum();
        stage + xs.last().map_or(0.0, |x| self.problem.terminal(x))
    }

    /// Current cost.
    pub fn cost(&self) -> f64 {
        self.cost
    }
    /// Current regulariser.
    pub fn regularization(&self) -> f64 {
        self.regu
    }
    /// Current states.
    pub fn states(&self) -> &[SVector<f64, NX>] {
        &self.xs
    }
    /// Current controls (N − 1).
    pub fn controls(&self) -> &[f64] {
        &self.us
    }

    /// Backward pass; `None` when Q_uu + μ is not positive (the iteration is rejected).
    fn backward(&mut self) -> Option<(f64, f64)> {
        let s = match self.settings.derivatives {
            Derivatives::Consistent => 1.0 / self.xs.len() as f64,
            Derivatives::Reference => 1.0,
        };
        let tl = self.limit.nm();
        let Some(last) = self.xs.last() else { return Some((0.0, 0.0)) };
        let (mut vx, mut vxx) = self.problem.terminal_derivs(last);
        let (mut dg, mut dq) = (0.0, 0.0);
        for n in (0..self.us.len()).rev() {
            let (x, u) = (self.xs[n], self.us[n]);
            let (_, a, b) = self.problem.step_jac(&x, u);
            let d = self.problem.stage_derivs(&x, u);
            let vxx_a: SMatrix<f64, NX, NX> = vxx * a;
            let qx = d.lx * s + a.transpose() * vx;
            let qu = d.lu * s + b.dot(&vx);
            let qxx = d.lxx * s + a.transpose() * vxx_a;
            let qux = d.lux * s + vxx_a.transpose() * b;
            let quu = d.luu * s + b.dot(&(vxx * b));
            let sol = solve_box_qp(quu + self.regu, qu, -tl - u, tl - u)?;
            let k = sol.delta;
            let gain = if sol.clamped { SVector::zeros() } else { qux * (-1.0 / (quu + self.regu)) };
            match self.settings.value_update {
                ValueUpdate::Exact => {
                    vx = qx + gain * (quu * k + qu) + qux * k;
                    vxx = qxx + gain * gain.transpose() * quu + gain * qux.transpose() + qux * gain.transpose();
                    vxx = (vxx + vxx.transpose()) * 0.5;
                }
                ValueUpdate::Sympy => {
                    vx = qx - gain * (quu * k);
                    vxx = qxx - gain * (gain.transpose() * quu);
                }
                ValueUpdate::Drake => {
                    vx = qx + gain * qu + (qux * k + gain * (quu * k)) * 0.5;
                    vxx = qxx + qux * gain.transpose() + gain * qux.transpose() + gain * (gain.transpose() * quu);
                }
            }
            self.ks[n] = k;
            self.gains[n] = gain;
            dg += qu * k;
            dq += k * quu * k;
        }
        Some((dg, dq))
    }

    /// Forward pass with step α into the `_new` buffers; returns the trial cost.
    fn forward(&mut self, alpha: f64) -> f64 {
        self.xs_new[0] = self.x0;
        for n in 0..self.us.len() {
            let dx = self.xs_new[n] - self.xs[n];
            let u = self.limit.clamp(self.us[n] + alpha * self.ks[n] + self.gains[n].dot(&dx));
            self.us_new[n] = u;
            self.xs_new[n + 1] = self.problem.step(&self.xs_new[n], u);
        }
        self.cost_of(&self.xs_new, &self.us_new)
    }

    /// One iteration: backward pass, forward pass(es), accept or reject, regulariser update.
    pub fn iterate(&mut self, iteration: usize) -> Result<Step, PlanError> {
        let mut rec = IterRecord { iteration, cost: self.cost, ..IterRecord::default() };
        let mut expected = f64::INFINITY;
        if let Some((dg, dq)) = self.backward() {
            expected = -(dg + 0.5 * dq);
            let steps: &[f64] = if self.settings.line_search { &STEPS } else { &STEPS[..1] };
            for &alpha in steps {
                let trial = self.forward(alpha);
                rec.reduction = self.cost - trial;
                if rec.reduction > 0.0 && trial.is_finite() {
                    let exp_alpha = -(alpha * dg + 0.5 * alpha * alpha * dq);
                    rec.reduction_ratio = rec.reduction / exp_alpha.abs();
                    rec.step = alpha;
                    std::mem::swap(&mut self.xs, &mut self.xs_new);
                    std::mem::swap(&mut self.us, &mut self.us_new);
                    self.cost = trial;
                    break;
                }
            }
        }
        self.regu = if rec.step > 0.0 { self.regu * 0.7 } else { self.regu * 2.0 }.clamp(REGU_MIN, REGU_MAX);
        rec.cost = self.cost;
        rec.regularization = self.regu;
        if !self.cost.is_finite() {
            return Err(PlanError::Diverged { planner: "ilqr", iteration, what: "cost" });
        }
        Ok(Step { record: rec, expected })
    }

    /// Iterate up to `max_iter` times; returns (trace, converged, status).
    pub fn solve(
        &mut self,
        progress: &mut dyn FnMut(&IterRecord),
    ) -> Result<(Vec<IterRecord>, bool, String), PlanError> {
        let mut trace = Vec::with_capacity(self.settings.max_iter);
        for it in 1..=self.settings.max_iter {
            let step = self.iterate(it)?;
            progress(&step.record);
            trace.push(step.record);
            if step.expected <= self.settings.break_cost_redu {
                let status = format!(
                    "converged: expected reduction {:.3e} ≤ {:.3e}",
                    step.expected, self.settings.break_cost_redu
                );
                return Ok((trace, true, status));
            }
        }
        Ok((trace, false, format!("stopped at max_iter = {}", self.settings.max_iter)))
    }

    /// The current iterate as pendulum states.
    pub fn decoded_states(&self) -> Vec<State> {
        self.xs.iter().map(|x| self.problem.decode(x)).collect()
    }
}

/// numpy's `seed(S); randn(n)·1e-4` (the reference's initial guess), within `limit`.
fn randn_controls(seed: u32, n: usize, limit: TorqueLimit) -> Vec<f64> {
    let mut rng = crate::rng::Mt19937::new(seed);
    (0..n).map(|_| limit.clamp(rng.randn() * 0.0001)).collect()
}

/// The iLQR planner: the reference problem in the 2- or 3-state formulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlqrPlanner {
    /// Plant, start and goal.
    pub problem: PlanProblem,
    /// 2 ([θ, θ̇]) or 3 ([cos θ, sin θ, θ̇]).
    pub n_x: usize,
    /// Discretisation.
    pub scheme: Scheme,
    /// Step, s.
    pub dt_s: f64,
    /// Cost weights.
    pub weights: CostWeights,
    /// Solver settings.
    pub settings: IlqrSettings,
}

impl Planner for IlqrPlanner {
    fn name(&self) -> &'static str {
        "ilqr"
    }

    fn plan(&mut self, progress: &mut dyn FnMut(&IterRecord)) -> Result<Plan, PlanError> {
        check_range("dt_s", self.dt_s, 1e-5, 1.0)?;
        match self.n_x {
            2 => self.run(RefPendulum2::new(&self.problem.params, self.scheme, self.dt_s, self.weights), progress),
            3 => self.run(RefPendulum3::new(&self.problem.params, self.scheme, self.dt_s, self.weights), progress),
            n => Err(PlanError::BadSetting { field: "n_x", value: n.to_string(), reason: "is not 2 or 3".into() }),
        }
    }
}

impl IlqrPlanner {
    fn run<const NX: usize, F: Formulation<NX>>(
        &self,
        mut f: F,
        progress: &mut dyn FnMut(&IterRecord),
    ) -> Result<Plan, PlanError> {
        f.set_goal(&self.problem.goal);
        let limit = if self.settings.bounded { self.problem.torque_limit } else { TorqueLimit::NONE };
        let mut solver = Ilqr::new(f, self.settings, &self.problem.start, limit)?;
        let (trace, converged, status) = solver.solve(progress)?;
        let trajectory = knots_to_trajectory(&solver.decoded_states(), solver.controls(), self.dt_s)?;
        Ok(Plan {
            trajectory,
            cost: solver.cost(),
            iterations: trace.len(),
            trace,
            converged,
            info: SolveInfo { planner: "ilqr", status, dt_s: self.dt_s },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::PendulumParams;

    fn planner(n_x: usize, n: usize, w: CostWeights) -> IlqrPlanner {
        let params = PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None);
        IlqrPlanner {
            problem: PlanProblem::swing_up(params, TorqueLimit::new(2.5)),
            n_x,
            scheme: Scheme::Rk4,
            dt_s: 0.01,
            weights: w,
            settings: IlqrSettings { n, ..IlqrSettings::default() },
        }
    }

    const REF_N300: CostWeights =
        CostWeights { s_cu: 0.1, s_cp: 0.0, s_cv: 0.0, s_cen: 0.0, f_cp: 1000.0, f_cv: 1.0, f_cen: 0.0 };

    #[test]
    fn n300_swings_up_within_the_limit() {
        let mut p = planner(2, 300, CostWeights { f_cv: 100.0, ..REF_N300 });
        let plan = p.plan(&mut |_| {}).unwrap();
        let (th, om) = plan.trajectory.final_state();
        eprintln!(
            "cost {} iters {} final {th} {om} max tau {}",
            plan.cost,
            plan.iterations,
            plan.trajectory.max_abs_torque_nm()
        );
        assert!((th - std::f64::consts::PI).abs() < 0.05 && om.abs() < 0.1, "{th} {om}");
        assert!(plan.trajectory.max_abs_torque_nm() <= 2.5);
        assert!(plan.trace.windows(2).all(|w| w[1].cost <= w[0].cost), "monotone cost");
    }
}
