//! One run of each benchmark check (reference `SP/analysis/benchmark.py`, `docs/reference.md#criteria`).
//!
//! Every run starts with `controller.reset(x0)` (the reference's `init(x0)`; the goal [π, 0]
//! is set once when the controller is built), integrates the plant with RK4 (the reference
//! ignores its integrator argument) and tests, after each step,
//!
//! ```text
//! in_goal(x) ⇔ |wrap(θ − π)| < 0.1  ∧  |θ̇| < 0.1          (strict, wrap = (a + π) mod 2π − π)
//! ```
//!
//! * **touch** (the reference's success): the first step whose resulting state is in the goal
//!   region; the pendulum need not stay there. Its time is the time at the *start* of that step,
//!   i.e. Σ dt over the steps before it — one dt short of the state's own time, as the reference's
//!   `swingup_time += dt` for every step before success.
//! * **stay** (this project's stricter variant): the first step of the final unbroken stretch of
//!   in-goal states that lasts until the end of the run; a run whose last state is outside the
//!   region has no stay. Same time convention, so `stay ≥ touch` and they agree when the
//!   pendulum never leaves the region once there.
//!
//! [`regular_execution`] always runs `int(max_time/dt)` steps (1000) and adds the energy and
//! smoothness criteria; [`episode`] is the loop of the consistency, robustness, sensitivity and
//! torque-limit checks: it stops at the first touch (reference semantics) unless the stay variant
//! is wanted, and otherwise once the accumulated time reaches its limit (`t ≥ max_time`).
//! A controller error ends a run as a failure and is counted, never hidden.

use super::npmath::diff_std;
use crate::controllers::{Controller, Measurement};
use crate::plant::{PendulumParams, ReferencePlant, Scheme, State, total_energy_j, wrap_pi};

/// Half-widths of the goal region, [rad, rad/s] (the reference's `epsilon`).
pub const GOAL_EPS: [f64; 2] = [0.1, 0.1];

/// True when `x` is in the benchmark's goal region around [π, 0].
#[inline]
pub fn in_goal(x: &State) -> bool {
    wrap_pi(x.theta_rad - std::f64::consts::PI).abs() < GOAL_EPS[0] && x.omega_rad_s.abs() < GOAL_EPS[1]
}

/// Where a run first touched the goal region and where its final stay began.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GoalTracker {
    /// Start time of the step that first reached the goal region, s.
    pub touch_s: Option<f64>,
    /// Start time of the step that began the final stretch inside the region, s.
    pub stay_s: Option<f64>,
}

impl GoalTracker {
    /// Record the state reached by the step that started at `t_start_s`.
    #[inline]
    pub fn observe(&mut self, t_start_s: f64, x: &State) {
        if in_goal(x) {
            self.touch_s.get_or_insert(t_start_s);
            self.stay_s.get_or_insert(t_start_s);
        } else {
            self.stay_s = None;
        }
    }
}

/// The result of one run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOutcome {
    /// Touch and stay times.
    pub goal: GoalTracker,
    /// Steps taken.
    pub steps: usize,
    /// The controller returned an error (the run counts as failed).
    pub controller_error: bool,
}

impl RunOutcome {
    /// The reference's success: the goal region was reached at least once.
    pub fn touched(&self) -> bool {
        self.goal.touch_s.is_some() && !self.controller_error
    }
    /// The strict success: inside the goal region from some step until the end.
    pub fn stayed(&self) -> bool {
        self.goal.stay_s.is_some() && !self.controller_error
    }
}

/// One controller call: the commanded torque (`None` = no output = 0), or `None` on error.
#[inline]
fn command(c: &mut dyn Controller, x: &State, t: f64) -> Option<f64> {
    c.control(&Measurement::of_state(x, t)).ok().map(|o| o.torque_nm.unwrap_or(0.0))
}

/// The regular execution from [0, 0]: touch/stay, energy and smoothness.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RegularOutcome {
    /// Touch/stay and steps.
    pub run: RunOutcome,
    /// Σ over steps of |E(x_{k+1}) − E(zero-torque step from x_k)|, J.
    pub energy_j: f64,
    /// Population standard deviation of the differences of the un-clipped commands, N·m.
    pub smoothness_nm: f64,
}

/// Inputs shared by all runs of one benchmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSetup {
    /// The simulated plant (its torque limit clips inside the dynamics).
    pub plant: ReferencePlant,
    /// Step, s.
    pub dt_s: f64,
    /// Duration of a run, s (`max_time`).
    pub max_time_s: f64,
}

/// `check_regular_execution`: `int(max_time/dt)` steps from [0, 0], all of them recorded.
///
/// Energy: the reference steps a second simulator from the same state with zero torque and sums
/// the absolute differences of the (point-mass) total energies after the step. Smoothness:
/// `std(diff(τ))` over the commands as the controller gave them (before clipping).
pub fn regular_execution(setup: &RunSetup, c: &mut dyn Controller) -> RegularOutcome {
    let steps = (setup.max_time_s / setup.dt_s) as usize;
    let p = &setup.plant;
    let mut out = RegularOutcome::default();
    let mut taus = Vec::with_capacity(steps);
    let (mut x, mut t) = (State::DOWN, 0.0);
    c.reset(&x);
    for _ in 0..steps {
        let Some(tau) = command(c, &x, t) else {
            out.run.controller_error = true;
            break;
        };
        taus.push(tau);
        let free = p.step(Scheme::Rk4, &x, 0.0, setup.dt_s);
        let next = p.step(Scheme::Rk4, &x, tau, setup.dt_s);
        out.energy_j += (total_energy_j(&p.params, &next) - total_energy_j(&p.params, &free)).abs();
        out.run.goal.observe(t, &next);
        out.run.steps += 1;
        x = next;
        t += setup.dt_s;
    }
    out.smoothness_nm = diff_std(&taus);
    out
}

/// How one [`episode`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeSpec {
    /// Plant to integrate (the sensitivity check passes a modified one).
    pub plant: ReferencePlant,
    /// Start state.
    pub x0: State,
    /// Step, s.
    pub dt_s: f64,
    /// Stop once the accumulated time reaches this, s.
    pub limit_s: f64,
    /// Clip the command to ±this before the step (the reduced-torque check; ∞ otherwise).
    pub clip_nm: f64,
    /// Stop at the first touch (reference) or run to the limit (needed for the stay variant).
    pub stop_at_touch: bool,
}

/// The loop of `check_consistency`, `check_robustness`, `check_sensitivity` and
/// `check_reduced_torque_limit`. `push(t, touched)` returns the external torque added to the
/// command before the step at time `t` (robustness), given whether the goal was touched yet.
pub fn episode(spec: &EpisodeSpec, c: &mut dyn Controller, push: &mut dyn FnMut(f64, bool) -> f64) -> RunOutcome {
    let mut out = RunOutcome::default();
    let (mut x, mut t) = (spec.x0, 0.0);
    c.reset(&x);
    loop {
        let Some(tau) = command(c, &x, t) else {
            out.controller_error = true;
            break;
        };
        let applied = tau.clamp(-spec.clip_nm, spec.clip_nm) + push(t, out.goal.touch_s.is_some());
        let next = spec.plant.step(Scheme::Rk4, &x, applied, spec.dt_s);
        out.goal.observe(t, &next);
        out.steps += 1;
        x = next;
        t += spec.dt_s;
        if (spec.stop_at_touch && out.goal.touch_s.is_some()) || t >= spec.limit_s {
            break;
        }
    }
    out
}

/// Start times of the robustness check's four pushes: `linspace(0, 0.8·max_time, 4)`.
pub fn perturbation_times(max_time_s: f64) -> [f64; 4] {
    let stop = 0.8 * max_time_s;
    let step = stop / 3.0;
    [0.0, step, 2.0 * step, stop]
}

/// The robustness check's pushes: from the first step with `t > times[i]` (strict, so the first
/// starts at the second step), a torque drawn once from U[−2, 2] N·m is added for 100 steps.
/// Draws happen only while the goal is untouched come from `draw_main` (the reference's stream);
/// later ones (needed only by the stay variant) from `draw_aux`.
#[derive(Debug, Clone)]
pub struct Pushes {
    times_s: [f64; 4],
    counter: usize,
    step_in_push: usize,
    torque_nm: f64,
}

/// Steps per push (1 s at the reference's dt of 0.01 s: the reference counts steps, not time).
pub const PUSH_STEPS: usize = 100;

impl Pushes {
    /// For a run of `max_time_s`.
    pub fn new(max_time_s: f64) -> Self {
        Self { times_s: perturbation_times(max_time_s), counter: 0, step_in_push: 0, torque_nm: 0.0 }
    }

    /// The push at time `t`; `draw()` is called once at the first step of each push.
    pub fn at(&mut self, t: f64, draw: impl FnOnce() -> f64) -> f64 {
        if self.counter >= self.times_s.len() || !(t > self.times_s[self.counter] || self.step_in_push > 0) {
            return 0.0;
        }
        if self.step_in_push == 0 {
            self.torque_nm = draw() * 4.0 - 2.0;
        }
        self.step_in_push += 1;
        if self.step_in_push >= PUSH_STEPS {
            self.counter += 1;
            self.step_in_push = 0;
        }
        self.torque_nm
    }
}

/// `modify_pendulum_parameter`: `(p + r₁·0.1)·(r₂·1.0 + 0.5)` with two fresh draws.
pub fn modify_parameter(p: f64, mut draw: impl FnMut() -> f64) -> f64 {
    let shifted = p + draw() * 0.1;
    shifted * (draw() * 1.0 + 0.5)
}

/// The sensitivity check's plant: m, l, b, F_c and I each modified (in that order, 10 draws);
/// gravity and torque limit unchanged.
pub fn modified_plant(base: &ReferencePlant, mut draw: impl FnMut() -> f64) -> ReferencePlant {
    ReferencePlant { params: modified_params(&base.params, &mut draw), ..*base }
}

fn modified_params(base: &PendulumParams, mut draw: impl FnMut() -> f64) -> PendulumParams {
    let mass_kg = modify_parameter(base.mass_kg, &mut draw);
    let length_m = modify_parameter(base.length_m, &mut draw);
    let damping_nms = modify_parameter(base.damping_nms, &mut draw);
    let coulomb_nm = modify_parameter(base.coulomb_nm, &mut draw);
    let inertia_kgm2 = modify_parameter(base.inertia_kgm2, &mut draw);
    PendulumParams { mass_kg, length_m, damping_nms, coulomb_nm, inertia_kgm2, ..*base }
}

/// `check_speed`: calls per second over `states` (time 0), best of `passes` timed passes.
///
/// Each pass resets the controller and times one call per state, like the reference's single
/// pass over 1000 random states; taking the fastest pass filters out scheduler noise.
pub fn controller_frequency_hz(c: &mut dyn Controller, states: &[State], passes: usize) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..passes.max(1) {
        c.reset(&State::DOWN);
        let start = std::time::Instant::now();
        for x in states {
            std::hint::black_box(c.control(&Measurement::of_state(std::hint::black_box(x), 0.0)).ok());
        }
        best = best.min(start.elapsed().as_secs_f64());
    }
    if best > 0.0 { states.len() as f64 / best } else { f64::INFINITY }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn goal_region_is_strict_and_wraps() {
        assert!(in_goal(&State::new(PI, 0.0)));
        assert!(in_goal(&State::new(-PI + 0.05, 0.05)));
        assert!(in_goal(&State::new(3.0 * PI - 0.05, -0.05)));
        assert!(!in_goal(&State::new(PI + 0.1, 0.0)));
        assert!(!in_goal(&State::new(PI, 0.1)));
    }

    #[test]
    fn tracker_touch_and_stay() {
        let (up, down) = (State::UPRIGHT, State::DOWN);
        let mut g = GoalTracker::default();
        for (t, x) in [(0.0, down), (0.1, up), (0.2, down), (0.3, up), (0.4, up)] {
            g.observe(t, &x);
        }
        assert_eq!(g.touch_s, Some(0.1));
        assert_eq!(g.stay_s, Some(0.3));
        g.observe(0.5, &down);
        assert_eq!(g.stay_s, None);
    }

    #[test]
    fn pushes_start_after_zero_and_last_100_steps() {
        let mut p = Pushes::new(10.0);
        assert_eq!(p.at(0.0, || panic!("no push at t = 0")), 0.0);
        let mut draws = 0;
        let mut n = 0;
        let mut t = 0.01;
        while t < 2.0 {
            if p.at(t, || {
                draws += 1;
                1.0
            }) != 0.0
            {
                n += 1;
            }
            t += 0.01;
        }
        assert_eq!((draws, n), (1, PUSH_STEPS));
        assert_eq!(perturbation_times(10.0), [0.0, 8.0 / 3.0, 16.0 / 3.0, 8.0]);
    }

    #[test]
    fn modified_parameter_formula() {
        let mut r = [0.5, 0.25].into_iter();
        let v = modify_parameter(1.0, || r.next().unwrap_or(0.0));
        assert!((v - 1.05 * 0.75).abs() < 1e-15);
    }
}
