//! The policy network of the learned controllers: a two-hidden-layer ReLU perceptron with a
//! mean head and, for SAC, a log-standard-deviation head (SB3's `Actor`: `latent_pi`, `mu`,
//! `log_std`; the reference's Keras DDPG actor has the same body and a tanh output).
//!
//! ```text
//! h₁ = relu(W₁·obs + b₁)        (n_in → H)
//! h₂ = relu(W₂·h₁ + b₂)         (H → H)
//! μ  = w_μ·h₂ + b_μ,   log σ = w_σ·h₂ + b_σ
//! ```
//!
//! The forward pass allocates nothing (stack buffers of [`MAX_HIDDEN`]) and is safe Rust. W₂ is
//! stored by columns, and the second layer is computed as a sum of the columns of the *active*
//! first-layer units only (`h₁ⱼ > 0`), four at a time: ReLU leaves about half of them at zero, so
//! this halves the dominant H² multiply-adds without changing the result beyond float32
//! summation order. The loops are compiled twice, for the portable x86-64 baseline and for
//! AVX2 (x86-64-v3), and the `pulp` crate picks one at run time (its `Arch::dispatch`: CPU
//! detection once, at load).

/// Widest hidden layer a policy may have (the reference's is 256).
pub const MAX_HIDDEN: usize = 512;
/// Widest observation (the 3-dimensional state representation [cos θ, sin θ, θ̇]).
pub const MAX_INPUT: usize = 3;

/// The layers of a policy in PyTorch's layout (weights `[out, in]`, row-major).
#[derive(Debug, Clone, PartialEq)]
pub struct Layers {
    /// Observation width (2 or 3).
    pub n_in: usize,
    /// Hidden width.
    pub hidden: usize,
    /// W₁, `[hidden, n_in]`.
    pub w1: Vec<f32>,
    /// b₁, `[hidden]`.
    pub b1: Vec<f32>,
    /// W₂, `[hidden, hidden]`.
    pub w2: Vec<f32>,
    /// b₂, `[hidden]`.
    pub b2: Vec<f32>,
    /// w_μ, `[hidden]`.
    pub w_mu: Vec<f32>,
    /// b_μ.
    pub b_mu: f32,
    /// (w_σ, b_σ) of SAC's log-std head, if the policy has one.
    pub log_std: Option<(Vec<f32>, f32)>,
}

/// Why a set of layers is not a policy.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShapeError {
    /// A width out of range.
    #[error("{what} = {value} (accepted: {accepted})")]
    Width {
        /// Which width.
        what: &'static str,
        /// Its value.
        value: usize,
        /// The accepted range.
        accepted: &'static str,
    },
    /// A tensor of the wrong length.
    #[error("{tensor} has {len} values (expected {expected})")]
    Length {
        /// Which tensor.
        tensor: &'static str,
        /// Its length.
        len: usize,
        /// The length the widths imply.
        expected: usize,
    },
    /// A weight that is NaN or infinite.
    #[error("{tensor} holds a non-finite value")]
    NonFinite {
        /// Which tensor.
        tensor: &'static str,
    },
}

/// A policy network ready for allocation-free evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    n_in: usize,
    hidden: usize,
    w1: Vec<f32>,
    b1: Vec<f32>,
    /// W₂ by columns: column j (the weights fed by h₁ⱼ) is `w2_cols[j·H .. (j+1)·H]`.
    w2_cols: Vec<f32>,
    b2: Vec<f32>,
    w_mu: Vec<f32>,
    b_mu: f32,
    log_std: Option<(Vec<f32>, f32)>,
    /// The instruction set the forward pass runs on (detected once).
    arch: Arch,
}

/// `pulp::Arch` with equality (every detection on one machine gives the same).
#[derive(Debug, Clone, Copy)]
struct Arch(pulp::Arch);

impl PartialEq for Arch {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The heads' outputs for one observation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heads {
    /// μ (before any squashing).
    pub mu: f32,
    /// log σ (unclipped), when the policy has that head.
    pub log_std: Option<f32>,
}

impl Mlp {
    /// Check the widths, lengths and values of `l` and lay them out for evaluation.
    pub fn new(l: Layers) -> Result<Self, ShapeError> {
        if !(1..=MAX_INPUT).contains(&l.n_in) {
            return Err(ShapeError::Width { what: "input width", value: l.n_in, accepted: "1..=3" });
        }
        if !(1..=MAX_HIDDEN).contains(&l.hidden) {
            return Err(ShapeError::Width { what: "hidden width", value: l.hidden, accepted: "1..=512" });
        }
        let (n, h) = (l.n_in, l.hidden);
        let mut checks: Vec<(&'static str, &[f32], usize)> =
            vec![("W1", &l.w1, h * n), ("b1", &l.b1, h), ("W2", &l.w2, h * h), ("b2", &l.b2, h), ("w_mu", &l.w_mu, h)];
        if let Some((w, _)) = &l.log_std {
            checks.push(("w_log_std", w, h));
        }
        for (tensor, v, expected) in checks {
            if v.len() != expected {
                return Err(ShapeError::Length { tensor, len: v.len(), expected });
            }
            if !v.iter().all(|x| x.is_finite()) {
                return Err(ShapeError::NonFinite { tensor });
            }
        }
        if !l.b_mu.is_finite() {
            return Err(ShapeError::NonFinite { tensor: "b_mu" });
        }
        if l.log_std.as_ref().is_some_and(|(_, b)| !b.is_finite()) {
            return Err(ShapeError::NonFinite { tensor: "b_log_std" });
        }
        let mut w2_cols = vec![0f32; h * h];
        for i in 0..h {
            for j in 0..h {
                w2_cols[j * h + i] = l.w2[i * h + j];
            }
        }
        Ok(Self {
            n_in: n,
            hidden: h,
            w1: l.w1,
            b1: l.b1,
            w2_cols,
            b2: l.b2,
            w_mu: l.w_mu,
            b_mu: l.b_mu,
            log_std: l.log_std,
            arch: Arch(pulp::Arch::new()),
        })
    }

    /// The layers back in PyTorch's layout (for saving a checkpoint).
    pub fn layers(&self) -> Layers {
        let h = self.hidden;
        let mut w2 = vec![0f32; h * h];
        for j in 0..h {
            for i in 0..h {
                w2[i * h + j] = self.w2_cols[j * h + i];
            }
        }
        Layers {
            n_in: self.n_in,
            hidden: h,
            w1: self.w1.clone(),
            b1: self.b1.clone(),
            w2,
            b2: self.b2.clone(),
            w_mu: self.w_mu.clone(),
            b_mu: self.b_mu,
            log_std: self.log_std.clone(),
        }
    }

    /// Observation width.
    pub fn n_in(&self) -> usize {
        self.n_in
    }

    /// Hidden width.
    pub fn hidden(&self) -> usize {
        self.hidden
    }

    /// Whether the policy has a log-std head (SAC).
    pub fn has_log_std(&self) -> bool {
        self.log_std.is_some()
    }

    /// Evaluate both heads at `obs` (length [`Mlp::n_in`]); allocation-free.
    #[inline]
    pub fn heads(&self, obs: &[f32]) -> Heads {
        let (n, h) = (self.n_in, self.hidden);
        debug_assert_eq!(obs.len(), n);
        // layer 1, and the list of its active units
        let mut h1 = [0f32; MAX_HIDDEN];
        let mut active = [0u16; MAX_HIDDEN];
        let mut n_active = 0;
        for (i, (w, b)) in self.w1.chunks_exact(n).zip(&self.b1).take(h).enumerate() {
            let z = w.iter().zip(obs).fold(*b, |s, (w, x)| s + w * x);
            // branch-free (whether a unit is active is unpredictable): always write, count if active
            h1[i] = z.max(0.0);
            active[n_active] = i as u16;
            n_active += usize::from(z > 0.0);
        }
        self.arch.0.dispatch(Layer2 { m: self, h1: &h1, active: &active[..n_active] })
    }
}

/// Layer 2 and the heads, generic over the instruction set (`pulp`): the active columns of W₂
/// stream through z₂ (in L1) four at a time, each read once and contiguously.
struct Layer2<'a> {
    m: &'a Mlp,
    h1: &'a [f32; MAX_HIDDEN],
    active: &'a [u16],
}

impl pulp::WithSimd for Layer2<'_> {
    type Output = Heads;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Heads {
        let Layer2 { m, h1, active } = self;
        let h = m.hidden;
        let col = |j: u16| &m.w2_cols[usize::from(j) * h..(usize::from(j) + 1) * h];
        let mut z2 = [0f32; MAX_HIDDEN];
        z2[..h].copy_from_slice(&m.b2);
        let (zv, zt) = S::as_mut_simd_f32s(&mut z2[..h]);
        let mut quads = active.chunks_exact(4);
        for q in &mut quads {
            let x = |k: usize| simd.splat_f32s(h1[usize::from(q[k])]);
            let (xa, xb, xc, xd) = (x(0), x(1), x(2), x(3));
            let (ca, _) = S::as_simd_f32s(col(q[0]));
            let (cb, _) = S::as_simd_f32s(col(q[1]));
            let (cc, _) = S::as_simd_f32s(col(q[2]));
            let (cd, _) = S::as_simd_f32s(col(q[3]));
            for ((((z, a), b), c), d) in zv.iter_mut().zip(ca).zip(cb).zip(cc).zip(cd) {
                let t = simd.mul_add_e_f32s(*a, xa, *z);
                let t = simd.mul_add_e_f32s(*b, xb, t);
                let t = simd.mul_add_e_f32s(*c, xc, t);
                *z = simd.mul_add_e_f32s(*d, xd, t);
            }
        }
        for &j in quads.remainder() {
            let x = simd.splat_f32s(h1[usize::from(j)]);
            let (c, _) = S::as_simd_f32s(col(j));
            for (z, c) in zv.iter_mut().zip(c) {
                *z = simd.mul_add_e_f32s(*c, x, *z);
            }
        }
        let t0 = h - zt.len();
        for (k, z) in zt.iter_mut().enumerate() {
            for &j in active {
                *z += col(j)[t0 + k] * h1[usize::from(j)];
            }
        }
        let z2 = &z2[..h];
        let mu = dot_relu(simd, &m.w_mu, z2) + m.b_mu;
        let log_std = m.log_std.as_ref().map(|(w, b)| dot_relu(simd, w, z2) + b);
        Heads { mu, log_std }
    }
}

/// Σ wᵢ·relu(zᵢ) in SIMD vectors.
#[inline(always)]
fn dot_relu<S: pulp::Simd>(simd: S, w: &[f32], z: &[f32]) -> f32 {
    let (wv, wt) = S::as_simd_f32s(w);
    let (zv, zt) = S::as_simd_f32s(z);
    let zero = simd.splat_f32s(0.0);
    let mut acc = zero;
    for (w, z) in wv.iter().zip(zv) {
        acc = simd.mul_add_e_f32s(*w, simd.max_f32s(*z, zero), acc);
    }
    simd.reduce_sum_f32s(acc) + wt.iter().zip(zt).map(|(w, z)| w * z.max(0.0)).sum::<f32>()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layers(n_in: usize, hidden: usize, seed: u32) -> Layers {
        let mut rng = crate::rng::Mt19937::new(seed);
        let mut v = |k: usize| (0..k).map(|_| (rng.rand() as f32 - 0.5) * 0.6).collect::<Vec<f32>>();
        let (w1, b1, w2, b2, w_mu) = (v(hidden * n_in), v(hidden), v(hidden * hidden), v(hidden), v(hidden));
        let tail = v(hidden + 2);
        Layers { n_in, hidden, w1, b1, w2, b2, w_mu, b_mu: tail[0], log_std: Some((tail[2..].to_vec(), tail[1])) }
    }

    /// The textbook dense forward pass in f64, for comparison.
    fn dense(l: &Layers, obs: &[f32]) -> (f64, f64) {
        let (n, h) = (l.n_in, l.hidden);
        let h1: Vec<f64> = (0..h)
            .map(|i| {
                (f64::from(l.b1[i]) + (0..n).map(|k| f64::from(l.w1[i * n + k]) * f64::from(obs[k])).sum::<f64>())
                    .max(0.0)
            })
            .collect();
        let h2: Vec<f64> = (0..h)
            .map(|i| (f64::from(l.b2[i]) + (0..h).map(|j| f64::from(l.w2[i * h + j]) * h1[j]).sum::<f64>()).max(0.0))
            .collect();
        let head = |w: &[f32], b: f32| f64::from(b) + w.iter().zip(&h2).map(|(w, x)| f64::from(*w) * x).sum::<f64>();
        let (ws, bs) = l.log_std.as_ref().map_or((&l.w_mu, l.b_mu), |(w, b)| (w, *b));
        (head(&l.w_mu, l.b_mu), head(ws, bs))
    }

    #[test]
    fn the_sparse_forward_pass_equals_the_dense_one_for_odd_and_even_widths() {
        for (n_in, hidden) in [(2, 256), (3, 64), (2, 37), (3, 1)] {
            let l = layers(n_in, hidden, hidden as u32);
            let m = Mlp::new(l.clone()).expect("valid");
            for k in 0..50 {
                let obs: Vec<f32> = (0..n_in).map(|i| ((k * 7 + i * 3) % 11) as f32 * 0.4 - 2.0).collect();
                let got = m.heads(&obs);
                let (mu, ls) = dense(&l, &obs);
                assert!(
                    (f64::from(got.mu) - mu).abs() < 1e-4 * (1.0 + mu.abs()),
                    "{n_in}×{hidden} mu {} vs {mu}",
                    got.mu
                );
                let gl = f64::from(got.log_std.expect("has a log-std head"));
                assert!((gl - ls).abs() < 1e-4 * (1.0 + ls.abs()), "log std {gl} vs {ls}");
            }
        }
    }

    #[test]
    fn layers_round_trip_and_bad_shapes_are_named() {
        let l = layers(2, 16, 3);
        assert_eq!(Mlp::new(l.clone()).expect("valid").layers(), l);
        let mut bad = l.clone();
        bad.w2.pop();
        assert_eq!(Mlp::new(bad).unwrap_err().to_string(), "W2 has 255 values (expected 256)");
        let mut bad = l.clone();
        bad.b1[3] = f32::NAN;
        assert_eq!(Mlp::new(bad).unwrap_err().to_string(), "b1 holds a non-finite value");
        let mut bad = l;
        bad.n_in = 4;
        assert!(Mlp::new(bad).unwrap_err().to_string().starts_with("input width = 4 (accepted: 1..=3)"));
    }
}
