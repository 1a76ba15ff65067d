//! Soft actor-critic (Haarnoja et al. 2018), as stable-baselines3's `SAC` with its defaults,
//! which the reference trains with (`reinforcement_learning/sac/sac.py`).
//!
//! ```text
//! actor:    obs → H → H → (μ, log σ), log σ clipped to [−20, 2];  a = tanh(μ + σ·ε)
//! log π(a|s) = Σ[−ε²/2 − log σ − log √(2π)] − log(1 − a² + 1e-6)
//! critics:  Q₁, Q₂: [obs, a] → H → H → 1, with Polyak-averaged targets Q̄₁, Q̄₂ (τ)
//! y = r + γ(1 − done)·(min Q̄(s′, a′) − α·log π(a′|s′)),  a′ ~ π(·|s′)
//! L_Q = ½ Σᵢ mean (Qᵢ(s, a) − y)²
//! L_π = mean (α·log π(ã|s) − min Qᵢ(s, ã)),  ã ~ π(·|s) (reparameterised)
//! L_α = −mean (log α · (log π(ã|s) + H̄)),  H̄ = −1 (−dim a)
//! ```
//!
//! One gradient step per environment step after `learning_starts` uniform-random steps; Adam
//! at one learning rate for actor, critics and α; α starts at 1. The order within an update is
//! SB3's: α's loss (with ã drawn before the critics move), the critics, the actor (against the
//! updated critics), then the targets.

use super::net::{Adam, Init, Net, OutAct, ScalarAdam};
use super::replay::{Batch, critic_input};
use crate::controllers::mlp::Mlp;
use crate::rng::Mt19937;
use nalgebra::DMatrix;

/// SAC's hyper-parameters (defaults: SB3's, as the reference).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SacConfig {
    /// Hidden width of actor and critics (SB3: 256).
    pub hidden: usize,
    /// Adam's learning rate (3e-4).
    pub learning_rate: f32,
    /// Batch size (256).
    pub batch_size: usize,
    /// Discount γ (0.99).
    pub gamma: f32,
    /// Polyak τ (0.005).
    pub tau: f32,
    /// Uniform-random steps before learning (100).
    pub learning_starts: usize,
    /// Replay capacity (1 000 000).
    pub buffer_size: usize,
    /// DDPG only: the actor's learning rate (`learning_rate` is the critic's).
    pub actor_learning_rate: f32,
}

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            hidden: 256,
            learning_rate: 3e-4,
            batch_size: 256,
            gamma: 0.99,
            tau: 0.005,
            learning_starts: 100,
            buffer_size: 1_000_000,
            actor_learning_rate: 5e-4,
        }
    }
}

const LOG_STD_MIN: f32 = -20.0;
const LOG_STD_MAX: f32 = 2.0;
const TARGET_ENTROPY: f32 = -1.0;
const HALF_LN_2PI: f32 = 0.918_938_5;

/// What one update measured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SacStats {
    /// L_Q.
    pub critic_loss: f32,
    /// L_π.
    pub actor_loss: f32,
    /// α after the update.
    pub alpha: f32,
    /// −mean log π (the policy's entropy estimate).
    pub entropy: f32,
}

/// The learner.
#[derive(Debug, Clone)]
pub struct SacAgent {
    cfg: SacConfig,
    actor: Net,
    q: [Net; 2],
    q_target: [Net; 2],
    actor_opt: Adam,
    q_opt: [Adam; 2],
    log_alpha: f32,
    alpha_opt: ScalarAdam,
    rng: Mt19937,
}

/// A squashed-Gaussian sample and its log-probability, per column.
struct Sampled {
    a: DMatrix<f32>,
    logp: Vec<f32>,
    eps: Vec<f32>,
    std: Vec<f32>,
    clipped: Vec<bool>,
}

impl SacAgent {
    /// A fresh agent for observations `width` wide, seeded.
    pub fn new(width: usize, cfg: SacConfig, seed: u32) -> Self {
        let mut rng = Mt19937::new(seed);
        let h = cfg.hidden;
        let actor = Net::new(&[width, h, h, 2], OutAct::Linear, Init::Torch, &mut rng);
        let q = [
            Net::new(&[width + 1, h, h, 1], OutAct::Linear, Init::Torch, &mut rng),
            Net::new(&[width + 1, h, h, 1], OutAct::Linear, Init::Torch, &mut rng),
        ];
        let lr = cfg.learning_rate;
        Self {
            cfg,
            actor_opt: Adam::new(&actor, lr, 1e-8),
            q_opt: [Adam::new(&q[0], lr, 1e-8), Adam::new(&q[1], lr, 1e-8)],
            q_target: q.clone(),
            actor,
            q,
            log_alpha: 0.0,
            alpha_opt: ScalarAdam::new(lr),
            rng,
        }
    }

    /// Its configuration.
    pub fn config(&self) -> &SacConfig {
        &self.cfg
    }

    fn sample(&mut self, out: &DMatrix<f32>) -> Sampled {
        let n = out.ncols();
        let mut s = Sampled {
            a: DMatrix::zeros(1, n),
            logp: vec![0.0; n],
            eps: vec![0.0; n],
            std: vec![0.0; n],
            clipped: vec![false; n],
        };
        for c in 0..n {
            let (mu, ls_raw) = (out[(0, c)], out[(1, c)]);
            let ls = ls_raw.clamp(LOG_STD_MIN, LOG_STD_MAX);
            let std = ls.exp();
            let eps = self.rng.randn() as f32;
            let a = (mu + std * eps).tanh();
            s.a[(0, c)] = a;
            s.logp[c] = -0.5 * eps * eps - ls - HALF_LN_2PI - (1.0 - a * a + 1e-6).ln();
            s.eps[c] = eps;
            s.std[c] = std;
            s.clipped[c] = ls_raw != ls;
        }
        s
    }

    /// An action for one observation: a sample, or tanh(μ) when `deterministic`.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> f32 {
        let x = DMatrix::from_column_slice(obs.len(), 1, obs);
        let out = self.actor.forward(&x);
        if deterministic { out[(0, 0)].tanh() } else { self.sample(&out).a[(0, 0)] }
    }

    /// One gradient step on `b`.
    pub fn update(&mut self, b: &Batch) -> SacStats {
        let n = b.obs.ncols();
        let inv_n = 1.0 / n as f32;
        let alpha = self.log_alpha.exp();
        // the policy at s (for α and, after the critics, the actor)
        let actor_tape = self.actor.forward_tape(&b.obs);
        let pi = self.sample(actor_tape.output());
        let mean_logp = pi.logp.iter().sum::<f32>() * inv_n;
        // α
        let g_alpha = -(mean_logp + TARGET_ENTROPY);
        self.alpha_opt.step(&mut self.log_alpha, g_alpha);
        // critics' target
        let next_out = self.actor.forward(&b.next_obs);
        let next = self.sample(&next_out);
        let xn = critic_input(&b.next_obs, &next.a);
        let (t1, t2) = (self.q_target[0].forward(&xn), self.q_target[1].forward(&xn));
        let y: Vec<f32> = (0..n)
            .map(|c| {
                b.reward[c] + self.cfg.gamma * (1.0 - b.done[c]) * (t1[(0, c)].min(t2[(0, c)]) - alpha * next.logp[c])
            })
            .collect();
        // critics
        let x = critic_input(&b.obs, &b.action);
        let mut critic_loss = 0.0;
        for i in 0..2 {
            let tape = self.q[i].forward_tape(&x);
            let q = tape.output();
            let d = DMatrix::from_fn(1, n, |_, c| (q[(0, c)] - y[c]) * inv_n);
            critic_loss += 0.5 * (0..n).map(|c| (q[(0, c)] - y[c]).powi(2)).sum::<f32>() * inv_n;
            let (g, _) = self.q[i].backward(&tape, &d, false);
            self.q_opt[i].step(&mut self.q[i], &g);
        }
        // actor, against the updated critics
        let xa = critic_input(&b.obs, &pi.a);
        let tapes = [self.q[0].forward_tape(&xa), self.q[1].forward_tape(&xa)];
        let use_first: Vec<bool> = (0..n).map(|c| tapes[0].output()[(0, c)] <= tapes[1].output()[(0, c)]).collect();
        let mut dq_da = vec![0f32; n];
        for (i, tape) in tapes.iter().enumerate() {
            let d = DMatrix::from_fn(1, n, |_, c| if use_first[c] == (i == 0) { 1.0 } else { 0.0 });
            let (_, dx) = self.q[i].backward(tape, &d, true);
            let dx = dx.expect("asked");
            let row = dx.nrows() - 1;
            for (c, v) in dq_da.iter_mut().enumerate() {
                *v += dx[(row, c)];
            }
        }
        let mut actor_loss = 0.0;
        let mut d_out = DMatrix::zeros(2, n);
        for c in 0..n {
            let a = pi.a[(0, c)];
            let minq = tapes[0].output()[(0, c)].min(tapes[1].output()[(0, c)]);
            actor_loss += (alpha * pi.logp[c] - minq) * inv_n;
            let one_m_a2 = 1.0 - a * a;
            // dL/du = α·d(−log(1 − a² + 1e-6))/du − dQ/da·da/du, du/dμ = 1, du/dlog σ = σε
            let dl_du = (alpha * 2.0 * a * one_m_a2 / (one_m_a2 + 1e-6) - dq_da[c] * one_m_a2) * inv_n;
            d_out[(0, c)] = dl_du;
            d_out[(1, c)] = if pi.clipped[c] { 0.0 } else { dl_du * pi.std[c] * pi.eps[c] - alpha * inv_n };
        }
        let (g, _) = self.actor.backward(&actor_tape, &d_out, false);
        self.actor_opt.step(&mut self.actor, &g);
        // targets
        for i in 0..2 {
            self.q[i].polyak_into(&mut self.q_target[i], self.cfg.tau);
        }
        SacStats { critic_loss, actor_loss, alpha: self.log_alpha.exp(), entropy: -mean_logp }
    }

    /// Whether every weight is finite.
    pub fn is_finite(&self) -> bool {
        self.actor.is_finite() && self.q.iter().all(Net::is_finite) && self.log_alpha.is_finite()
    }

    /// The actor as the controllers' policy network.
    pub fn policy(&self) -> Mlp {
        self.actor.to_policy()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::replay::Replay;

    #[test]
    fn the_exported_policy_computes_the_actor_and_updates_are_seeded_and_finite() {
        let cfg = SacConfig { hidden: 16, batch_size: 32, ..SacConfig::default() };
        let mut agent = SacAgent::new(3, cfg, 5);
        let obs = [0.3f32, -0.8, 1.5];
        let mlp = agent.policy();
        let want = agent.act(&obs, true);
        assert!((mlp.heads(&obs).mu.tanh() - want).abs() < 1e-6);
        let mut rng = Mt19937::new(2);
        let mut replay = Replay::new(3, 1000);
        for k in 0..200 {
            let o = [(k as f32 * 0.1).cos(), (k as f32 * 0.1).sin(), 0.5];
            replay.push(o, (k as f32 * 0.3).sin(), (k as f32 * 0.1).cos(), o, k % 50 == 49);
        }
        let run = |mut a: SacAgent, mut rng: Mt19937| {
            let s: Vec<SacStats> = (0..20).map(|_| a.update(&replay.sample(32, &mut rng))).collect();
            (a.policy(), s)
        };
        let (p1, s1) = run(agent.clone(), rng.clone());
        let (p2, s2) = run(agent.clone(), rng.clone());
        assert_eq!((p1, &s1), (p2, &s2), "seeded: bit-identical");
        assert!(s1.iter().all(|s| s.critic_loss.is_finite() && s.actor_loss.is_finite() && s.alpha > 0.0));
        let _ = agent.update(&replay.sample(32, &mut rng));
        assert!(agent.is_finite());
    }
}
