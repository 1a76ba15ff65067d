//! The training environment (reference `SimplePendulumEnv`, `simulation/gym_environment.py`),
//! with the reference's semantics:
//!
//! * `step(a)`: τ = a·τmax (the action is in [−1, 1], the reference's `scale_action`); one
//!   integrator step of dt on the reference plant (which clips τ to τmax); the reward
//!   ([`super::reward`]) at the new state with the unclipped τ; `done` when the step count
//!   *before* this step exceeds `max_steps`, so an episode has `max_steps + 2` steps.
//! * `reset`: `False` → [0, 0]; `start_vicinity` → θ, θ̇ uniform in ±π/10; `everywhere` →
//!   θ uniform in ±π, θ̇ uniform in ±1 (two `np.random.rand()` draws each, in that order).
//! * observation: representation 2 is [(θ + 6π) mod 12π − 6π, clip(θ̇, ±8)], representation 3
//!   [cos θ, sin θ, clip(θ̇, ±8)], float32.
//! * goal: |d(θ)| < ε_θ and |θ̇_target − clip(θ̇, ±8)| < ε_θ̇, from the observation
//!   (representation 3 recovers θ with atan2).
//! * validation criterion: the mean return exceeds the limit and more than 90 % of the
//!   final observations are in the goal.

use super::reward::{RewardType, VEL_BOUND_RAD_S, position_distance_rad, reward};
use crate::controllers::observation::StateRepresentation;
use crate::plant::{ReferencePlant, Scheme, State};
use crate::rng::Mt19937;
use std::f64::consts::{PI, TAU};

/// How an episode starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RandomInit {
    /// At rest at the bottom, [0, 0] (the reference's string "False").
    Rest,
    /// θ, θ̇ uniform in ±π/10.
    StartVicinity,
    /// θ uniform in ±π, θ̇ uniform in ±1 rad/s.
    Everywhere,
}

impl RandomInit {
    /// The names used in files (the reference's strings).
    pub const NAMES: [(&'static str, RandomInit); 3] = [
        ("False", RandomInit::Rest),
        ("start_vicinity", RandomInit::StartVicinity),
        ("everywhere", RandomInit::Everywhere),
    ];

    /// From its name.
    pub fn from_name(n: &str) -> Option<Self> {
        Self::NAMES.iter().find(|(k, _)| *k == n).map(|(_, v)| *v)
    }
}

/// The environment's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvSettings {
    /// The plant and its torque limit.
    pub plant: ReferencePlant,
    /// Step, s.
    pub dt_s: f64,
    /// Integrator.
    pub scheme: Scheme,
    /// Steps before `done` (the episode has two more).
    pub max_steps: usize,
    /// Reward.
    pub reward: RewardType,
    /// Observation.
    pub representation: StateRepresentation,
    /// Target (θ, θ̇); θ is taken mod 2π.
    pub target: (f64, f64),
    /// Goal tolerances (θ, θ̇).
    pub target_epsilon: (f64, f64),
    /// The training episodes' start.
    pub random_init: RandomInit,
    /// The validation criterion's return limit.
    pub validation_limit: f64,
}

/// An observation (the first `width` entries used).
pub type Obs = [f32; 3];

/// One step's outcome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The observation after the step.
    pub obs: Obs,
    /// The reward.
    pub reward: f64,
    /// Whether the episode is over.
    pub done: bool,
}

/// The environment.
#[derive(Debug, Clone)]
pub struct PendulumEnv {
    s: EnvSettings,
    state: State,
    step_count: usize,
}

impl PendulumEnv {
    /// An environment at rest.
    pub fn new(mut s: EnvSettings) -> Self {
        s.target.0 = s.target.0.rem_euclid(TAU);
        Self { s, state: State::new(0.0, 0.0), step_count: 0 }
    }

    /// Its settings.
    pub fn settings(&self) -> &EnvSettings {
        &self.s
    }

    /// The observation width.
    pub fn obs_width(&self) -> usize {
        self.s.representation.width()
    }

    /// The state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Start an episode as `init` says, drawing from `rng`.
    pub fn reset(&mut self, init: RandomInit, rng: &mut Mt19937) -> Obs {
        let x = match init {
            RandomInit::Rest => State::new(0.0, 0.0),
            RandomInit::StartVicinity => {
                let r = PI / 10.0;
                let th = rng.rand() * 2.0 * r - r;
                State::new(th, rng.rand() * 2.0 * r - r)
            }
            RandomInit::Everywhere => {
                let th = rng.rand() * 2.0 * PI - PI;
                State::new(th, rng.rand() * 2.0 - 1.0)
            }
        };
        self.reset_to(x)
    }

    /// Start an episode at `x`.
    pub fn reset_to(&mut self, x: State) -> Obs {
        self.step_count = 0;
        self.state = x;
        self.observe(&x)
    }

    /// Apply action `a` (τ = a·τmax) for one step.
    pub fn step(&mut self, action: f64) -> Step {
        let tau = self.s.plant.torque_limit_nm * action;
        self.state = self.s.plant.step(self.s.scheme, &self.state, tau, self.s.dt_s);
        let x = self.state;
        let r = reward(self.s.reward, x.theta_rad, x.omega_rad_s, tau, self.s.target, self.s.target_epsilon.0);
        let done = self.step_count > self.s.max_steps;
        self.step_count += 1;
        Step { obs: self.observe(&x), reward: r, done }
    }

    /// The observation of `x`.
    pub fn observe(&self, x: &State) -> Obs {
        let v = x.omega_rad_s.clamp(-VEL_BOUND_RAD_S, VEL_BOUND_RAD_S) as f32;
        match self.s.representation {
            StateRepresentation::Two => {
                // θ is stored as float32 first, then wrapped with Python floats (numpy 1.x
                // promotes the scalar to float64 and rounds once on the way back)
                let th = f64::from(x.theta_rad as f32);
                [((th + 6.0 * PI).rem_euclid(12.0 * PI) - 6.0 * PI) as f32, v, 0.0]
            }
            StateRepresentation::Three => [x.theta_rad.cos() as f32, x.theta_rad.sin() as f32, v],
        }
    }

    /// Whether observation `o` is in the goal region.
    pub fn is_goal(&self, o: &Obs) -> bool {
        let (th, v) = match self.s.representation {
            StateRepresentation::Two => (f64::from(o[0]), f64::from(o[1])),
            StateRepresentation::Three => (f64::from(o[1]).atan2(f64::from(o[0])), f64::from(o[2])),
        };
        let d = position_distance_rad(th, self.s.target.0).abs();
        let dv = self.s.target.1 - v.clamp(-VEL_BOUND_RAD_S, VEL_BOUND_RAD_S);
        d < self.s.target_epsilon.0 && dv.abs() < self.s.target_epsilon.1
    }

    /// The reference's validation criterion over episode returns and final observations.
    pub fn validation_passed(&self, returns: &[f64], final_in_goal: &[bool]) -> bool {
        if returns.is_empty() {
            return false;
        }
        let mean = returns.iter().sum::<f64>() / returns.len() as f64;
        let goal = final_in_goal.iter().filter(|g| **g).count() as f64 / returns.len() as f64;
        mean > self.s.validation_limit && goal > 0.9
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::PendulumParams;

    fn settings(rep: StateRepresentation) -> EnvSettings {
        EnvSettings {
            plant: ReferencePlant::new(PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None), 1.5),
            dt_s: 0.01,
            scheme: Scheme::Rk4,
            max_steps: 1000,
            reward: RewardType::SoftBinaryWithRepellor,
            representation: rep,
            target: (PI, 0.0),
            target_epsilon: (0.1, 0.1),
            random_init: RandomInit::Rest,
            validation_limit: -150.0,
        }
    }

    #[test]
    fn an_episode_has_max_steps_plus_two_steps_as_the_reference() {
        let mut env = PendulumEnv::new(settings(StateRepresentation::Three));
        let mut rng = Mt19937::new(0);
        env.reset(RandomInit::Rest, &mut rng);
        let mut n = 0;
        loop {
            n += 1;
            if env.step(0.3).done {
                break;
            }
        }
        assert_eq!(n, 1002);
    }

    #[test]
    fn steps_resets_and_observations_follow_the_reference() {
        let mut env = PendulumEnv::new(settings(StateRepresentation::Two));
        // the reset draws numpy's rand() in order: θ then θ̇ (seed 0: 0.5488135, 0.71518937)
        let mut rng = Mt19937::new(0);
        let o = env.reset(RandomInit::Everywhere, &mut rng);
        assert!((f64::from(o[0]) - (0.5488135039273248 * TAU - PI)).abs() < 1e-6, "{o:?}");
        assert!((f64::from(o[1]) - (0.7151893663724195 * 2.0 - 1.0)).abs() < 1e-6, "{o:?}");
        // the step is the plant's RK4 with τ = a·τmax, clipped by the plant
        let x0 = State::new(1.0, -2.0);
        env.reset_to(x0);
        let s = env.step(2.0);
        let want = env.settings().plant.step(Scheme::Rk4, &x0, 3.0, 0.01);
        assert_eq!(env.state(), want);
        let r = reward(RewardType::SoftBinaryWithRepellor, want.theta_rad, want.omega_rad_s, 3.0, (PI, 0.0), 0.1);
        assert_eq!(s.reward, r);
        // representation 2 wraps at ±6π and clips θ̇ at 8
        let o = env.observe(&State::new(7.0 * PI, 9.0));
        assert!((f64::from(o[0]) - (-5.0 * PI)).abs() < 1e-5 && o[1] == 8.0, "{o:?}");
        // goal, both representations
        assert!(env.is_goal(&env.observe(&State::new(PI + 0.05, 0.05))));
        assert!(!env.is_goal(&env.observe(&State::new(PI + 0.05, 0.2))));
        let env3 = PendulumEnv::new(settings(StateRepresentation::Three));
        assert!(env3.is_goal(&env3.observe(&State::new(-PI + 0.05, -0.05))));
        // validation: mean above the limit and more than 90 % in the goal
        assert!(env.validation_passed(&[-100.0, -120.0], &[true, true]));
        assert!(!env.validation_passed(&[-100.0, -220.0], &[true, true]));
        assert!(!env.validation_passed(&[0.0; 10], &[true, true, true, true, true, true, true, true, true, false]));
    }
}
