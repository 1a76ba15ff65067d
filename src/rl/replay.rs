//! The replay buffer: a ring of transitions (obs, action, reward, next obs, done), sampled
//! uniformly with replacement (SB3's `ReplayBuffer.sample`, the reference DDPG's
//! `ReplayBuffer.sample_batch`) into column-per-sample matrices.

use super::env::Obs;
use crate::rng::Mt19937;
use nalgebra::{DMatrix, DVector};

/// A sampled batch.
#[derive(Debug, Clone)]
pub struct Batch {
    /// Observations, `[width, n]`.
    pub obs: DMatrix<f32>,
    /// Actions, `[1, n]`.
    pub action: DMatrix<f32>,
    /// Rewards.
    pub reward: DVector<f32>,
    /// Next observations.
    pub next_obs: DMatrix<f32>,
    /// 1 where the episode ended.
    pub done: DVector<f32>,
}

/// The buffer.
#[derive(Debug, Clone)]
pub struct Replay {
    width: usize,
    cap: usize,
    next: usize,
    obs: Vec<Obs>,
    action: Vec<f32>,
    reward: Vec<f32>,
    next_obs: Vec<Obs>,
    done: Vec<bool>,
}

impl Replay {
    /// A buffer of `cap` transitions of observations `width` wide.
    pub fn new(width: usize, cap: usize) -> Self {
        Self { width, cap, next: 0, obs: vec![], action: vec![], reward: vec![], next_obs: vec![], done: vec![] }
    }

    /// Transitions held.
    pub fn len(&self) -> usize {
        self.obs.len()
    }

    /// Whether it is empty.
    pub fn is_empty(&self) -> bool {
        self.obs.is_empty()
    }

    /// Add a transition (overwriting the oldest when full).
    pub fn push(&mut self, obs: Obs, action: f32, reward: f32, next_obs: Obs, done: bool) {
        if self.obs.len() < self.cap {
            self.obs.push(obs);
            self.action.push(action);
            self.reward.push(reward);
            self.next_obs.push(next_obs);
            self.done.push(done);
        } else {
            let i = self.next;
            (self.obs[i], self.action[i], self.reward[i], self.next_obs[i], self.done[i]) =
                (obs, action, reward, next_obs, done);
        }
        self.next = (self.next + 1) % self.cap;
    }

    /// `n` transitions drawn uniformly.
    pub fn sample(&self, n: usize, rng: &mut Mt19937) -> Batch {
        let idx: Vec<usize> = (0..n).map(|_| ((rng.rand() * self.len() as f64) as usize).min(self.len() - 1)).collect();
        let w = self.width;
        Batch {
            obs: DMatrix::from_fn(w, n, |r, c| self.obs[idx[c]][r]),
            action: DMatrix::from_fn(1, n, |_, c| self.action[idx[c]]),
            reward: DVector::from_fn(n, |c, _| self.reward[idx[c]]),
            next_obs: DMatrix::from_fn(w, n, |r, c| self.next_obs[idx[c]][r]),
            done: DVector::from_fn(n, |c, _| f32::from(u8::from(self.done[idx[c]]))),
        }
    }
}

/// Stack observations and actions into a critic input `[width + 1, n]`.
pub fn critic_input(obs: &DMatrix<f32>, action: &DMatrix<f32>) -> DMatrix<f32> {
    let (w, n) = obs.shape();
    DMatrix::from_fn(w + 1, n, |r, c| if r < w { obs[(r, c)] } else { action[(0, c)] })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ring_overwrites_the_oldest_and_samples_what_it_holds() {
        let mut r = Replay::new(2, 3);
        for k in 0..5 {
            r.push([k as f32, 0.0, 0.0], k as f32, k as f32, [0.0; 3], k == 4);
        }
        assert_eq!(r.len(), 3);
        let mut rng = Mt19937::new(0);
        let b = r.sample(50, &mut rng);
        assert!(b.action.iter().all(|a| [2.0, 3.0, 4.0].contains(a)), "{:?}", b.action);
        assert!(b.obs.row(0).iter().zip(b.action.iter()).all(|(o, a)| o == a));
        assert!(b.done.iter().zip(b.action.iter()).all(|(d, a)| (*d == 1.0) == (*a == 4.0)));
        let x = critic_input(&b.obs, &b.action);
        assert_eq!(x.shape(), (3, 50));
        assert_eq!(x[(2, 7)], b.action[(0, 7)]);
    }
}
