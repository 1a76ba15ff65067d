//! A training run: the environment loop, periodic evaluation with the reference's validation
//! criterion (early stop), learning curves and checkpoints.
//!
//! SAC (SB3's `learn` with the reference's `EvalCallback`): `learning_starts` uniform-random
//! actions, then one sampled action and one gradient step per environment step; every
//! `eval_every` steps, `eval_episodes` deterministic episodes from `eval_init`. The run stops
//! early when their returns and final states pass the environment's validation criterion;
//! the best evaluation's policy is kept.

use super::env::{PendulumEnv, RandomInit};
use super::replay::Replay;
use super::sac::{SacAgent, SacStats};
use super::settings::TrainSettings;
use crate::controllers::mlp::Mlp;
use crate::rng::Mt19937;
use std::time::Instant;

/// One evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Mean return.
    pub mean_return: f64,
    /// Fraction of episodes ending in the goal.
    pub goal_fraction: f64,
    /// Whether the validation criterion passed.
    pub passed: bool,
}

/// A row of the learning curve (one per evaluation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveRow {
    /// Environment steps so far.
    pub step: usize,
    /// Episodes finished.
    pub episodes: usize,
    /// Mean return of the last ten training episodes.
    pub train_return: f64,
    /// The evaluation.
    pub eval: Evaluation,
    /// Mean statistics of the updates since the last row.
    pub stats: SacStats,
    /// Environment steps per second (wall).
    pub steps_per_s: f64,
    /// Gradient updates per second (wall).
    pub updates_per_s: f64,
}

/// The curve's CSV header.
pub const CURVE_HEADER: &str = "step,episodes,train_return,eval_mean_return,eval_goal_fraction,eval_passed,critic_loss,actor_loss,alpha,entropy,steps_per_s,updates_per_s";

impl CurveRow {
    /// As a CSV line.
    pub fn csv(&self) -> String {
        format!(
            "{},{},{:.6},{:.6},{:.4},{},{:.6e},{:.6e},{:.6e},{:.6},{:.1},{:.1}",
            self.step,
            self.episodes,
            self.train_return,
            self.eval.mean_return,
            self.eval.goal_fraction,
            u8::from(self.eval.passed),
            self.stats.critic_loss,
            self.stats.actor_loss,
            self.stats.alpha,
            self.stats.entropy,
            self.steps_per_s,
            self.updates_per_s
        )
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The learning curve.
    pub curve: Vec<CurveRow>,
    /// The best evaluation's policy (or the last, if no evaluation ran).
    pub best: Mlp,
    /// The step of the best evaluation.
    pub best_step: usize,
    /// The last policy.
    pub last: Mlp,
    /// The step at which the validation criterion passed, if it did.
    pub passed_at: Option<usize>,
    /// Environment steps taken.
    pub steps: usize,
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// A weight became NaN or infinite.
    #[error("training diverged at step {0}: a weight is not finite (lower agent.learning_rate)")]
    Diverged(usize),
    /// The caller stopped it (Ctrl-C); the outcome so far is kept.
    #[error("stopped at step {}", .0.steps)]
    Stopped(Box<Outcome>),
}

/// Evaluate a policy deterministically over `episodes` episodes: episode k starts as
/// `init(k)` and lasts until `done` (SAC's evaluation) or `max_steps` steps (the DDPG trainer's
/// own loop), whichever comes first.
pub fn evaluate(
    env: &mut PendulumEnv,
    act: &mut dyn FnMut(&[f32]) -> f32,
    episodes: usize,
    init: &dyn Fn(usize) -> RandomInit,
    max_steps: Option<usize>,
    rng: &mut Mt19937,
) -> Evaluation {
    let w = env.obs_width();
    let mut returns = Vec::with_capacity(episodes);
    let mut goals = Vec::with_capacity(episodes);
    for k in 0..episodes {
        let mut obs = env.reset(init(k), rng);
        let mut ret = 0.0;
        for _ in 0..max_steps.unwrap_or(usize::MAX) {
            let s = env.step(f64::from(act(&obs[..w])));
            ret += s.reward;
            obs = s.obs;
            if s.done {
                break;
            }
        }
        returns.push(ret);
        goals.push(env.is_goal(&obs));
    }
    let passed = env.validation_passed(&returns, &goals);
    Evaluation {
        mean_return: returns.iter().sum::<f64>() / episodes as f64,
        goal_fraction: goals.iter().filter(|g| **g).count() as f64 / episodes as f64,
        passed,
    }
}

/// One evaluation of a run, as a learner reports it to its [`RunLog`].
pub(super) struct EvalPoint {
    /// Environment steps so far.
    pub step: usize,
    /// Gradient updates so far.
    pub updates: usize,
    /// The evaluation.
    pub eval: Evaluation,
    /// Mean update statistics since the last evaluation.
    pub stats: SacStats,
    /// Whether the run's stop criterion passed.
    pub stop: bool,
}

/// What both learners keep as a run goes: the training returns, the curve, the best
/// evaluation's policy, the step the stop criterion passed at.
pub(super) struct RunLog {
    returns: Vec<f64>,
    curve: Vec<CurveRow>,
    best: Mlp,
    best_step: usize,
    best_return: f64,
    passed_at: Option<usize>,
    t0: Instant,
}

impl RunLog {
    /// An empty log whose best policy is, until an evaluation, `initial`.
    pub(super) fn new(initial: Mlp) -> Self {
        Self {
            returns: Vec::new(),
            curve: Vec::new(),
            best: initial,
            best_step: 0,
            best_return: f64::NEG_INFINITY,
            passed_at: None,
            t0: Instant::now(),
        }
    }

    /// A training episode ended with return `ret`.
    pub(super) fn episode(&mut self, ret: f64) {
        self.returns.push(ret);
    }

    /// Episodes so far and the last one's return (NaN before the first).
    pub(super) fn episodes(&self) -> (usize, f64) {
        (self.returns.len(), self.returns.last().copied().unwrap_or(f64::NAN))
    }

    /// Record evaluation `e`; hand its row and `policy` to `on_row`. Returns whether the run
    /// stops here (`e.stop`), in which case `policy` is the one kept.
    pub(super) fn record(&mut self, e: EvalPoint, policy: Mlp, on_row: &mut dyn FnMut(&CurveRow, &Mlp)) -> bool {
        let EvalPoint { step, updates, eval, stats, stop } = e;
        let elapsed = self.t0.elapsed().as_secs_f64().max(1e-9);
        let recent = &self.returns[self.returns.len().saturating_sub(10)..];
        let row = CurveRow {
            step,
            episodes: self.returns.len(),
            train_return: if recent.is_empty() { f64::NAN } else { recent.iter().sum::<f64>() / recent.len() as f64 },
            eval,
            stats,
            steps_per_s: step as f64 / elapsed,
            updates_per_s: updates as f64 / elapsed,
        };
        on_row(&row, &policy);
        self.curve.push(row);
        if stop || eval.mean_return > self.best_return {
            (self.best, self.best_step, self.best_return) = (policy, step, eval.mean_return);
        }
        if stop {
            self.passed_at = Some(step);
        }
        stop
    }

    /// The outcome after `steps` steps, with the last policy `last`.
    pub(super) fn outcome(self, last: Mlp, steps: usize) -> Outcome {
        Outcome {
            curve: self.curve,
            best: self.best,
            best_step: self.best_step,
            last,
            passed_at: self.passed_at,
            steps,
        }
    }
}

/// Train SAC as `s` says. `on_row` sees each curve row (progress, checkpoints) and the current
/// policy; `on_step` each step (step, episodes, last return); `stop` is polled every step.
pub fn train_sac(
    s: &TrainSettings,
    on_row: &mut dyn FnMut(&CurveRow, &Mlp),
    on_step: &mut dyn FnMut(usize, usize, f64),
    stop: &dyn Fn() -> bool,
) -> Result<Outcome, TrainError> {
    let mut env = PendulumEnv::new(s.env.clone());
    let mut eval_env = PendulumEnv::new(s.env.clone());
    let w = env.obs_width();
    let mut rng = Mt19937::new(s.seed);
    let mut eval_rng = Mt19937::new(s.seed.wrapping_add(1));
    let mut agent = SacAgent::new(w, s.agent, s.seed.wrapping_add(2));
    let mut replay = Replay::new(w, s.agent.buffer_size);
    let mut log = RunLog::new(agent.policy());
    let mut obs = env.reset(s.env.random_init, &mut rng);
    let mut episode_return = 0.0;
    let mut acc = (SacStats::default(), 0usize);
    let mut updates = 0usize;
    let mut step = 0;
    while step < s.steps {
        if stop() {
            return Err(TrainError::Stopped(Box::new(log.outcome(agent.policy(), step))));
        }
        let a =
            if step < s.agent.learning_starts { (rng.rand() * 2.0 - 1.0) as f32 } else { agent.act(&obs[..w], false) };
        let st = env.step(f64::from(a));
        replay.push(obs, a, st.reward as f32, st.obs, st.done);
        episode_return += st.reward;
        obs = st.obs;
        if st.done {
            log.episode(episode_return);
            episode_return = 0.0;
            obs = env.reset(s.env.random_init, &mut rng);
        }
        // SB3 samples with replacement from whatever the buffer holds once learning starts
        if step >= s.agent.learning_starts && !replay.is_empty() {
            let b = replay.sample(s.agent.batch_size, &mut rng);
            let st = agent.update(&b);
            updates += 1;
            acc.0.critic_loss += st.critic_loss;
            acc.0.actor_loss += st.actor_loss;
            acc.0.alpha = st.alpha;
            acc.0.entropy += st.entropy;
            acc.1 += 1;
        }
        step += 1;
        let (episodes, last_return) = log.episodes();
        on_step(step, episodes, last_return);
        if step % s.eval_every == 0 || step == s.steps {
            if !agent.is_finite() {
                return Err(TrainError::Diverged(step));
            }
            let eval = evaluate(
                &mut eval_env,
                &mut |o| agent.act(o, true),
                s.eval_episodes,
                &|_| s.eval_init,
                None,
                &mut eval_rng,
            );
            let n = acc.1.max(1) as f32;
            let stats = SacStats {
                critic_loss: acc.0.critic_loss / n,
                actor_loss: acc.0.actor_loss / n,
                alpha: acc.0.alpha,
                entropy: acc.0.entropy / n,
            };
            acc = (SacStats::default(), 0);
            let stop_now = match s.reward_threshold {
                Some(t) => eval.mean_return > t,
                None => eval.passed,
            };
            if log.record(EvalPoint { step, updates, eval, stats, stop: stop_now }, agent.policy(), on_row) {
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
    fn a_short_seeded_run_is_reproducible_finite_and_its_critic_loss_falls() {
        let text = "[pendulum]\ntorque_limit_nm = 1.5\ndamping_nms = 0.1\n[environment]\nmax_steps = 98\n\
                    state_representation = 3\nrandom_init = \"everywhere\"\n\
                    [agent]\nhidden = 16\nbatch_size = 32\nlearning_starts = 50\n[run]\nsteps = 600\neval_every = 200\neval_episodes = 2\nseed = 4\n";
        let s = TrainSettings::from_source(&SourceText { name: "t".into(), text: text.into() }).expect("valid");
        let run = || train_sac(&s, &mut |_, _| {}, &mut |_, _, _| {}, &|| false).expect("runs");
        let (a, b) = (run(), run());
        // everything but the wall-clock rates
        let key = |o: &Outcome| {
            o.curve.iter().map(|r| (r.step, r.episodes, r.train_return, r.eval, r.stats)).collect::<Vec<_>>()
        };
        assert_eq!(key(&a), key(&b), "seeded: the same curve");
        assert_eq!(a.last, b.last, "seeded: the same weights");
        assert_eq!(a.curve.len(), 3);
        assert!(a.curve.iter().all(|r| r.stats.critic_loss.is_finite() && r.eval.mean_return.is_finite()));
        let (first, last) = (a.curve[0].stats.critic_loss, a.curve[2].stats.critic_loss);
        assert!(last < first, "critic loss {first} → {last}");
    }
}
