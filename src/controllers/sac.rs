//! A learned SAC swing-up policy (reference `SacController`, `controllers/sac/sac_controller.py`),
//! loaded from a stable-baselines3 zip and evaluated as a plain forward pass.
//!
//! ```text
//! θw = mod(θ + π, 2π) − π ∈ [−π, π) (numpy's, as the reference),  obs = [θw, clip(θ̇, ±20)] (float32),  σ = sign(θw) with symmetry (else 1)
//! a = σ·tanh(mu(relu(W₂·relu(W₁·σ·obs + b₁) + b₂)))        (SB3's deterministic action)
//! τ = a·τmax;   |θ| < 1e-4 and |θ̇| < 1e-4 → τ = τmax        (the reference's at-rest kick)
//! ```
//!
//! The actor is `latent_pi` 2→256→256 (ReLU) and `mu` 256→1, read from `policy.pth` inside the
//! zip (a PyTorch checkpoint, read by the `pytorch-reader` crate). Deliberate difference: the
//! reference calls `model.predict(obs)`, which *samples* the squashed Gaussian
//! (tanh(μ + σ·ε)); this controller uses its mean (deterministic), as SB3 does for evaluation.
//! Only the 2-dimensional state representation of the reference's model is supported.

use super::traits::{ControlError, Controller, Measurement, Output, check_measurement, finite_torque};
use crate::actuator::TorqueLimit;
use crate::plant::State;
use std::io::Read;
use std::path::Path;
use std::sync::Arc;

/// Hidden width of the reference's actor.
pub const HIDDEN: usize = 256;
/// The observation's velocity clip, rad/s (the reference's observation space).
pub const VEL_CLIP_RAD_S: f64 = 20.0;

/// Why a model could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    /// The file is unreadable or not an SB3 zip.
    #[error("{path}: {msg}")]
    File {
        /// The file.
        path: String,
        /// What is wrong.
        msg: String,
    },
    /// A tensor is missing or of the wrong shape or type.
    #[error("{path}: tensor '{tensor}': {msg}")]
    Tensor {
        /// The file.
        path: String,
        /// The tensor.
        tensor: String,
        /// What is wrong.
        msg: String,
    },
}

/// The actor's weights (row-major), shared by clones of the controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Actor {
    w1: Vec<f32>,
    b1: Vec<f32>,
    w2: Vec<f32>,
    b2: Vec<f32>,
    w_mu: Vec<f32>,
    b_mu: f32,
}

impl Actor {
    /// Read the actor from a stable-baselines3 SAC zip.
    pub fn load_sb3_zip(path: &Path) -> Result<Self, PolicyError> {
        let p = path.display().to_string();
        let file_err = |msg: String| PolicyError::File { path: p.clone(), msg };
        // a bundled preset's model is compiled into the binary (crate::bundle)
        let bytes = match crate::bundle::read_bytes(path) {
            Some(b) => b.to_vec(),
            None => std::fs::read(path).map_err(|e| file_err(e.to_string()))?,
        };
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes))
            .map_err(|e| file_err(format!("not a stable-baselines3 zip: {e}")))?;
        let mut pth = Vec::new();
        zip.by_name("policy.pth")
            .map_err(|e| file_err(format!("no policy.pth in the zip ({e}); is it a stable-baselines3 model?")))?
            .read_to_end(&mut pth)
            .map_err(|e| file_err(e.to_string()))?;
        // pytorch-reader reads a checkpoint's tensors from a file: a private temporary copy
        let tmp = std::env::temp_dir().join(format!("pendulum-policy-{}-{:p}.pth", std::process::id(), &pth));
        std::fs::write(&tmp, &pth).map_err(|e| file_err(format!("temporary copy: {e}")))?;
        let reader = pytorch_reader::PytorchReader::new(&tmp);
        let _ = std::fs::remove_file(&tmp);
        let reader = reader.map_err(|e| file_err(format!("policy.pth: {e}")))?;
        let tensor = |name: &str, shape: &[usize]| -> Result<Vec<f32>, PolicyError> {
            let terr = |msg: String| PolicyError::Tensor { path: p.clone(), tensor: name.to_string(), msg };
            let t = reader.get(name).ok_or_else(|| terr("missing (a SAC actor has latent_pi.0/2 and mu)".into()))?;
            if t.shape() != shape {
                return Err(terr(format!("shape {:?} (accepted: {shape:?})", t.shape())));
            }
            if t.dtype() != pytorch_reader::DType::F32 {
                return Err(terr(format!("dtype {:?} (accepted: F32)", t.dtype())));
            }
            let bytes = t.read().map_err(|e| terr(e.to_string()))?;
            Ok(bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
        };
        Ok(Self {
            w1: tensor("actor.latent_pi.0.weight", &[HIDDEN, 2])?,
            b1: tensor("actor.latent_pi.0.bias", &[HIDDEN])?,
            w2: tensor("actor.latent_pi.2.weight", &[HIDDEN, HIDDEN])?,
            b2: tensor("actor.latent_pi.2.bias", &[HIDDEN])?,
            w_mu: tensor("actor.mu.weight", &[1, HIDDEN])?,
            b_mu: tensor("actor.mu.bias", &[1])?[0],
        })
    }

    /// The deterministic action tanh(μ(obs)) ∈ (−1, 1); no allocation.
    #[inline]
    pub fn action(&self, obs: [f32; 2]) -> f32 {
        let mut h1 = [0f32; HIDDEN];
        for (i, h) in h1.iter_mut().enumerate() {
            *h = (self.w1[2 * i] * obs[0] + self.w1[2 * i + 1] * obs[1] + self.b1[i]).max(0.0);
        }
        let mut mu = self.b_mu;
        for i in 0..HIDDEN {
            let row = &self.w2[i * HIDDEN..(i + 1) * HIDDEN];
            // eight partial sums, so that the compiler can keep them in one SIMD register
            let mut acc = [0f32; 8];
            for (w, x) in row.chunks_exact(8).zip(h1.chunks_exact(8)) {
                for k in 0..8 {
                    acc[k] += w[k] * x[k];
                }
            }
            let z = acc.iter().sum::<f32>() + self.b2[i];
            mu += self.w_mu[i] * z.max(0.0);
        }
        mu.tanh()
    }
}

/// The SAC controller.
#[derive(Debug, Clone)]
pub struct Sac {
    actor: Arc<Actor>,
    limit: TorqueLimit,
    symmetry: bool,
}

impl Sac {
    /// A controller of `actor` scaled to `limit`.
    pub fn new(actor: Arc<Actor>, limit: TorqueLimit, symmetry: bool) -> Self {
        Self { actor, limit, symmetry }
    }

    /// The torque at (θ, θ̇), N·m.
    #[inline]
    pub fn torque(&self, theta_rad: f64, omega_rad_s: f64) -> f64 {
        let tau_max = self.limit.nm();
        if theta_rad.abs() < 1e-4 && omega_rad_s.abs() < 1e-4 {
            return tau_max;
        }
        let wrapped = (theta_rad + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        let obs = [wrapped as f32, omega_rad_s.clamp(-VEL_CLIP_RAD_S, VEL_CLIP_RAD_S) as f32];
        let sign = if self.symmetry { (wrapped as f32).signum() * f32::from(wrapped != 0.0) } else { 1.0 };
        let a = self.actor.action([obs[0] * sign, obs[1] * sign]) * sign;
        f64::from(a) * tau_max
    }
}

impl Controller for Sac {
    fn name(&self) -> &'static str {
        "sac"
    }
    fn reset(&mut self, _x0: &State) {}
    fn set_goal(&mut self, _goal: &State) {}
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let tau = finite_torque("sac", self.torque(m.pos_rad, m.vel_rad_s))?;
        Ok(Output::torque(self.limit.clamp(tau)))
    }
}
