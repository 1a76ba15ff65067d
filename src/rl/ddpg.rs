//! Deep deterministic policy gradient (Lillicrap et al. 2016), as the reference's Keras trainer
//! (`reinforcement_learning/ddpg/{ddpg,agent,models,noise}.py`).
//!
//! ```text
//! actor:  obs → 256 → 256 → tanh (last layer's weights uniform ±3e-3, Keras init elsewhere)
//! critic: obs → 16 → 32,  a → 32,  concat → 256 → 256 → 1 (ReLU inside)
//! y = r + γ·Q̄(s′, μ̄(s′))            (no done mask, as the reference)
//! L_Q = mean (Q(s, a) − y)²;   L_μ = −mean Q(s, μ(s));   targets: Polyak τ after every update
//! exploration: a = μ(s) + x,  x ← x + θ(0 − x)dt + σ√dt·N(0, 1)  (OU; θ 0.15, σ 0.2, dt 0.01)
//! ```
//!
//! Episodes start as `environment.random_init` (the reference: everywhere) and last `max_steps`
//! steps, with one update per step once the buffer holds a batch; Adam (ε 1e-7, Keras) at the
//! actor's and the critic's rates. Every `run.eval_every` steps (at an episode's end) the
//! reference's validation: `eval_episodes` deterministic episodes, those with index ≤ n/2
//! from rest and the others from `start_vicinity`, judged by the validation criterion.

use super::env::{PendulumEnv, RandomInit};
use super::net::{Adam, Init, Net, OutAct};
use super::replay::{Batch, Replay};
use super::run::{CurveRow, EvalPoint, Outcome, RunLog, TrainError, evaluate};
use super::sac::SacStats;
use super::settings::TrainSettings;
use crate::controllers::mlp::Mlp;
use crate::rng::Mt19937;
use nalgebra::DMatrix;

/// The OU process's parameters (the reference's `OUActionNoise` as its trainer builds it).
const OU_THETA: f64 = 0.15;
const OU_SIGMA: f64 = 0.2;
const OU_DT: f64 = 1e-2;

/// The reference's two-branch critic.
#[derive(Debug, Clone)]
struct Critic {
    state: Net,
    action: Net,
    head: Net,
}

impl Critic {
    fn new(width: usize, hidden: usize, rng: &mut Mt19937) -> Self {
        let init = Init::Keras { last: None };
        Self {
            state: Net::new(&[width, 16, 32], OutAct::Relu, init, rng),
            action: Net::new(&[1, 32], OutAct::Relu, init, rng),
            head: Net::new(&[64, hidden, hidden, 1], OutAct::Linear, init, rng),
        }
    }

    fn forward(&self, s: &DMatrix<f32>, a: &DMatrix<f32>) -> DMatrix<f32> {
        self.head.forward(&concat(&self.state.forward(s), &self.action.forward(a)))
    }

    /// One step of L = mean over columns of (dL/dQ given) and the gradient with respect to a.
    fn step(
        &mut self,
        s: &DMatrix<f32>,
        a: &DMatrix<f32>,
        d_q: &dyn Fn(&DMatrix<f32>) -> DMatrix<f32>,
        opt: Option<&mut [Adam; 3]>,
    ) -> (DMatrix<f32>, DMatrix<f32>) {
        let ts = self.state.forward_tape(s);
        let ta = self.action.forward_tape(a);
        let th = self.head.forward_tape(&concat(ts.output(), ta.output()));
        let d = d_q(th.output());
        let (gh, dx) = self.head.backward(&th, &d, true);
        let dx = dx.expect("asked");
        let (gs, _) = self.state.backward(&ts, &dx.rows(0, 32).into_owned(), false);
        let (ga, da) = self.action.backward(&ta, &dx.rows(32, 32).into_owned(), true);
        if let Some(o) = opt {
            o[0].step(&mut self.state, &gs);
            o[1].step(&mut self.action, &ga);
            o[2].step(&mut self.head, &gh);
        }
        (th.output().clone(), da.expect("asked"))
    }

    fn polyak_into(&self, t: &mut Critic, tau: f32) {
        self.state.polyak_into(&mut t.state, tau);
        self.action.polyak_into(&mut t.action, tau);
        self.head.polyak_into(&mut t.head, tau);
    }

    fn is_finite(&self) -> bool {
        self.state.is_finite() && self.action.is_finite() && self.head.is_finite()
    }
}

fn concat(a: &DMatrix<f32>, b: &DMatrix<f32>) -> DMatrix<f32> {
    let (ra, n) = a.shape();
    DMatrix::from_fn(ra + b.nrows(), n, |r, c| if r < ra { a[(r, c)] } else { b[(r - ra, c)] })
}

/// The learner.
#[derive(Debug, Clone)]
pub struct DdpgAgent {
    actor: Net,
    actor_target: Net,
    critic: Critic,
    critic_target: Critic,
    actor_opt: Adam,
    critic_opt: [Adam; 3],
    gamma: f32,
    tau: f32,
}

impl DdpgAgent {
    /// A fresh agent (hidden width, critic and actor learning rates), seeded.
    pub fn new(width: usize, hidden: usize, critic_lr: f32, actor_lr: f32, gamma: f32, tau: f32, seed: u32) -> Self {
        let mut rng = Mt19937::new(seed);
        let actor = Net::new(&[width, hidden, hidden, 1], OutAct::Tanh, Init::Keras { last: Some(3e-3) }, &mut rng);
        let critic = Critic::new(width, hidden, &mut rng);
        let adam = |n: &Net, lr| Adam::new(n, lr, 1e-7);
        Self {
            actor_opt: adam(&actor, actor_lr),
            critic_opt: [
                adam(&critic.state, critic_lr),
                adam(&critic.action, critic_lr),
                adam(&critic.head, critic_lr),
            ],
            actor_target: actor.clone(),
            critic_target: critic.clone(),
            actor,
            critic,
            gamma,
            tau,
        }
    }

    /// μ(obs).
    pub fn act(&self, obs: &[f32]) -> f32 {
        self.actor.forward(&DMatrix::from_column_slice(obs.len(), 1, obs))[(0, 0)]
    }

    /// One update on `b`: (critic loss, actor loss).
    pub fn update(&mut self, b: &Batch) -> (f32, f32) {
        let n = b.obs.ncols();
        let inv_n = 1.0 / n as f32;
        let a_next = self.actor_target.forward(&b.next_obs);
        let q_next = self.critic_target.forward(&b.next_obs, &a_next);
        let y: Vec<f32> = (0..n).map(|c| b.reward[c] + self.gamma * q_next[(0, c)]).collect();
        let mut critic_loss = 0.0;
        let (q, _) = self.critic.step(
            &b.obs,
            &b.action,
            &|q| DMatrix::from_fn(1, n, |_, c| 2.0 * (q[(0, c)] - y[c]) * inv_n),
            Some(&mut self.critic_opt),
        );
        for c in 0..n {
            critic_loss += (q[(0, c)] - y[c]).powi(2) * inv_n;
        }
        let ta = self.actor.forward_tape(&b.obs);
        let (qa, da) = self.critic.step(&b.obs, ta.output(), &|_| DMatrix::from_element(1, n, -inv_n), None);
        let (g, _) = self.actor.backward(&ta, &da, false);
        self.actor_opt.step(&mut self.actor, &g);
        self.actor.polyak_into(&mut self.actor_target, self.tau);
        self.critic.polyak_into(&mut self.critic_target, self.tau);
        (critic_loss, -qa.mean())
    }

    /// Whether every weight is finite.
    pub fn is_finite(&self) -> bool {
        self.actor.is_finite() && self.critic.is_finite()
    }

    /// The actor as the controllers' policy network (μ head, no log-std).
    pub fn policy(&self) -> Mlp {
        self.actor.to_policy()
    }
}

/// Train DDPG as `s` says (its agent keys: hidden, learning_rate = the critic's,
/// actor_learning_rate, batch_size, gamma, tau, buffer_size).
pub fn train_ddpg(
    s: &TrainSettings,
    on_row: &mut dyn FnMut(&CurveRow, &Mlp),
    stop: &dyn Fn() -> bool,
) -> Result<Outcome, TrainError> {
    let mut env = PendulumEnv::new(s.env.clone());
    let mut eval_env = PendulumEnv::new(s.env.clone());
    let w = env.obs_width();
    let mut rng = Mt19937::new(s.seed);
    let mut eval_rng = Mt19937::new(s.seed.wrapping_add(1));
    let c = s.agent;
    let mut agent =
        DdpgAgent::new(w, c.hidden, c.learning_rate, c.actor_learning_rate, c.gamma, c.tau, s.seed.wrapping_add(2));
    let mut replay = Replay::new(w, c.buffer_size);
    let mut noise = 0.0f64;
    let (mut step, mut updates, mut next_eval) = (0usize, 0usize, s.eval_every);
    let mut log = RunLog::new(agent.policy());
    let mut acc = (0f32, 0f32, 0usize);
    while step < s.steps {
        let mut obs = env.reset(s.env.random_init, &mut rng);
        let mut ret = 0.0;
        for _ in 0..s.env.max_steps {
            if stop() {
                return Err(TrainError::Stopped(Box::new(log.outcome(agent.policy(), step))));
            }
            noise += OU_THETA * (0.0 - noise) * OU_DT + OU_SIGMA * OU_DT.sqrt() * rng.randn();
            let a = agent.act(&obs[..w]) + noise as f32;
            let st = env.step(f64::from(a));
            replay.push(obs, a, st.reward as f32, st.obs, st.done);
            ret += st.reward;
            if replay.len() >= c.batch_size {
                let (lq, lmu) = agent.update(&replay.sample(c.batch_size, &mut rng));
                (acc.0, acc.1, acc.2) = (acc.0 + lq, acc.1 + lmu, acc.2 + 1);
                updates += 1;
            }
            step += 1;
            obs = st.obs;
            if st.done || step >= s.steps {
                break;
            }
        }
        log.episode(ret);
        if step >= next_eval || step >= s.steps {
            next_eval = (step / s.eval_every + 1) * s.eval_every;
            if !agent.is_finite() {
                return Err(TrainError::Diverged(step));
            }
            // the reference's validation: episodes with index ≤ n/2 from rest, the others nearby
            let reps = s.eval_episodes;
            let init =
                |k: usize| if k as f64 <= reps as f64 / 2.0 { RandomInit::Rest } else { RandomInit::StartVicinity };
            let eval =
                evaluate(&mut eval_env, &mut |o| agent.act(o), reps, &init, Some(s.env.max_steps), &mut eval_rng);
            let k = acc.2.max(1) as f32;
            let stats = SacStats { critic_loss: acc.0 / k, actor_loss: acc.1 / k, alpha: 0.0, entropy: 0.0 };
            acc = (0.0, 0.0, 0);
            if log.record(EvalPoint { step, updates, eval, stats, stop: eval.passed }, agent.policy(), on_row) {
                break;
            }
        }
    }
    Ok(log.outcome(agent.policy(), step))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SourceText;

    #[test]
    fn a_short_seeded_ddpg_run_is_reproducible_and_finite_and_its_policy_is_the_actor() {
        let text = "algorithm = \"ddpg\"\n[pendulum]\ntorque_limit_nm = 1.5\n[environment]\nmax_steps = 100\n\
                    state_representation = 3\n[agent]\nhidden = 16\nbatch_size = 16\n[run]\nsteps = 400\neval_every = 200\neval_episodes = 2\n";
        let s = TrainSettings::from_source(&SourceText { name: "t".into(), text: text.into() }).expect("valid");
        let run = || train_ddpg(&s, &mut |_, _| {}, &|| false).expect("runs");
        let (a, b) = (run(), run());
        // everything but the wall-clock rates
        let key = |o: &Outcome| {
            o.curve.iter().map(|r| (r.step, r.episodes, r.train_return, r.eval, r.stats)).collect::<Vec<_>>()
        };
        assert_eq!(key(&a), key(&b), "seeded: the same curve");
        assert_eq!(a.last, b.last);
        assert_eq!(a.curve.len(), 2);
        assert!(a.curve.iter().all(|r| r.stats.critic_loss.is_finite()));
        let agent = DdpgAgent::new(3, 8, 1e-3, 5e-4, 0.99, 0.005, 1);
        let o = [0.2f32, 0.9, -1.0];
        assert!((agent.policy().heads(&o).mu.tanh() - agent.act(&o)).abs() < 1e-6);
    }
}
