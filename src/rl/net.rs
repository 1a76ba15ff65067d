//! Trainable perceptrons for the learners: dense layers on `nalgebra` matrices (its GEMM is
//! `matrixmultiply`'s, SIMD-dispatched at run time), hand-written backpropagation and Adam.
//!
//! A batch is a matrix with one sample per column. For layer l, z = W·x + b; hidden layers use
//! ReLU, the output layer `Linear`, `Tanh` or `Relu`. Backward, from dL/dy:
//!
//! ```text
//! δ = dL/dy ⊙ act'(·);   dW = δ·xᵀ;   db = Σ_columns δ;   dL/dx = Wᵀ·δ (⊙ relu'(x) below)
//! Adam: m ← β₁m + (1−β₁)g;  v ← β₂v + (1−β₂)g²;  p ← p − lr·m̂/(√v̂ + ε),  m̂ = m/(1−β₁ᵗ), v̂ = v/(1−β₂ᵗ)
//! ```
//!
//! Initialisation: PyTorch's `nn.Linear` default, U(±1/√fan_in) for weights and biases
//! (stable-baselines3), or Keras's default, Glorot-uniform weights U(±√(6/(fan_in+fan_out)))
//! and zero biases (the reference's DDPG).

use crate::controllers::mlp::{Layers, Mlp};
use crate::rng::Mt19937;
use nalgebra::{DMatrix, DVector};

/// A matrix in PyTorch's row-major layout.
fn row_major(m: &DMatrix<f32>) -> Vec<f32> {
    m.transpose().as_slice().to_vec()
}

/// One dense layer: `w` is `[out, in]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Dense {
    /// Weights.
    pub w: DMatrix<f32>,
    /// Biases.
    pub b: DVector<f32>,
}

/// The output layer's activation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutAct {
    /// None.
    Linear,
    /// tanh.
    Tanh,
    /// ReLU.
    Relu,
}

/// How weights start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Init {
    /// PyTorch's default.
    Torch,
    /// Keras's default; the last layer's weights uniform in ±`last` if given (the reference's
    /// DDPG actor: 3e-3).
    Keras {
        /// The last layer's weight bound.
        last: Option<f32>,
    },
}

/// A perceptron.
#[derive(Debug, Clone, PartialEq)]
pub struct Net {
    /// Layers, input first.
    pub layers: Vec<Dense>,
    /// The output activation.
    pub out: OutAct,
}

/// What a forward pass keeps for the backward one: each layer's input and the output.
#[derive(Debug, Clone)]
pub struct Tape {
    xs: Vec<DMatrix<f32>>,
    y: DMatrix<f32>,
}

impl Tape {
    /// The output.
    pub fn output(&self) -> &DMatrix<f32> {
        &self.y
    }
}

/// Gradients, one per parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Grads {
    /// dL/dW per layer.
    pub w: Vec<DMatrix<f32>>,
    /// dL/db per layer.
    pub b: Vec<DVector<f32>>,
}

fn uniform(rng: &mut Mt19937, bound: f32) -> f32 {
    ((rng.rand() * 2.0 - 1.0) as f32) * bound
}

impl Net {
    /// A net of layer widths `sizes` (input first).
    pub fn new(sizes: &[usize], out: OutAct, init: Init, rng: &mut Mt19937) -> Self {
        let n = sizes.len() - 1;
        let layers = (0..n)
            .map(|l| {
                let (fan_in, fan_out) = (sizes[l], sizes[l + 1]);
                let (wb, bb) = match init {
                    Init::Torch => {
                        let k = 1.0 / (fan_in as f32).sqrt();
                        (k, k)
                    }
                    Init::Keras { last } => {
                        let g = (6.0 / (fan_in + fan_out) as f32).sqrt();
                        (if l == n - 1 { last.unwrap_or(g) } else { g }, 0.0)
                    }
                };
                let w = DMatrix::from_fn(fan_out, fan_in, |_, _| uniform(rng, wb));
                let b = DVector::from_fn(fan_out, |_, _| if bb > 0.0 { uniform(rng, bb) } else { 0.0 });
                Dense { w, b }
            })
            .collect();
        Self { layers, out }
    }

    /// Input width.
    pub fn n_in(&self) -> usize {
        self.layers[0].w.ncols()
    }

    fn affine(l: &Dense, x: &DMatrix<f32>) -> DMatrix<f32> {
        let mut z = &l.w * x;
        for mut col in z.column_iter_mut() {
            col += &l.b;
        }
        z
    }

    fn activate(z: &mut DMatrix<f32>, act: OutAct) {
        match act {
            OutAct::Linear => {}
            OutAct::Relu => z.apply(|v| *v = v.max(0.0)),
            OutAct::Tanh => z.apply(|v| *v = v.tanh()),
        }
    }

    /// The outputs for a batch.
    pub fn forward(&self, x: &DMatrix<f32>) -> DMatrix<f32> {
        self.forward_tape(x).y
    }

    /// The outputs, keeping what the backward pass needs.
    pub fn forward_tape(&self, x: &DMatrix<f32>) -> Tape {
        let mut xs = Vec::with_capacity(self.layers.len());
        let mut h = x.clone();
        for (i, l) in self.layers.iter().enumerate() {
            let mut z = Self::affine(l, &h);
            Self::activate(&mut z, if i + 1 == self.layers.len() { self.out } else { OutAct::Relu });
            xs.push(h);
            h = z;
        }
        Tape { xs, y: h }
    }

    /// Gradients of the loss given dL/dy, and dL/dx if asked.
    pub fn backward(&self, tape: &Tape, d_out: &DMatrix<f32>, need_dx: bool) -> (Grads, Option<DMatrix<f32>>) {
        let mut d = d_out.clone();
        match self.out {
            OutAct::Linear => {}
            OutAct::Tanh => d.zip_apply(&tape.y, |g, y| *g *= 1.0 - y * y),
            OutAct::Relu => d.zip_apply(&tape.y, |g, y| *g *= f32::from(u8::from(y > 0.0))),
        }
        let n = self.layers.len();
        let mut gw = vec![DMatrix::zeros(0, 0); n];
        let mut gb = vec![DVector::zeros(0); n];
        for l in (0..n).rev() {
            let x = &tape.xs[l];
            gw[l] = &d * x.transpose();
            gb[l] = d.column_sum();
            if l > 0 || need_dx {
                let mut dx = self.layers[l].w.tr_mul(&d);
                if l > 0 {
                    dx.zip_apply(x, |g, h| *g *= f32::from(u8::from(h > 0.0)));
                }
                d = dx;
            }
        }
        (Grads { w: gw, b: gb }, need_dx.then_some(d))
    }

    /// target ← τ·self + (1 − τ)·target, parameter by parameter.
    pub fn polyak_into(&self, target: &mut Net, tau: f32) {
        for (t, s) in target.layers.iter_mut().zip(&self.layers) {
            t.w.zip_apply(&s.w, |t, s| *t = tau * s + (1.0 - tau) * *t);
            t.b.zip_apply(&s.b, |t, s| *t = tau * s + (1.0 - tau) * *t);
        }
    }

    /// This net as the controllers' policy network: it must be an actor n_in → H → H → 1 or 2,
    /// whose first output is μ and whose second, if any, is SAC's log-std head.
    pub fn to_policy(&self) -> Mlp {
        let l = &self.layers;
        let row = |k: usize| l[2].w.row(k).iter().copied().collect::<Vec<f32>>();
        Mlp::new(Layers {
            n_in: self.n_in(),
            hidden: l[0].w.nrows(),
            w1: row_major(&l[0].w),
            b1: l[0].b.iter().copied().collect(),
            w2: row_major(&l[1].w),
            b2: l[1].b.iter().copied().collect(),
            w_mu: row(0),
            b_mu: l[2].b[0],
            log_std: (l[2].w.nrows() == 2).then(|| (row(1), l[2].b[1])),
        })
        .expect("an actor's shapes are a policy's")
    }

    /// Whether every parameter is finite.
    pub fn is_finite(&self) -> bool {
        self.layers.iter().all(|l| l.w.iter().chain(l.b.iter()).all(|v| v.is_finite()))
    }
}

/// Adam (PyTorch's and Keras's update; ε differs: 1e-8 and 1e-7).
#[derive(Debug, Clone)]
pub struct Adam {
    lr: f32,
    eps: f32,
    t: i32,
    m: Grads,
    v: Grads,
}

const BETA1: f32 = 0.9;
const BETA2: f32 = 0.999;

impl Adam {
    /// For the parameters of `net`.
    pub fn new(net: &Net, lr: f32, eps: f32) -> Self {
        let zeros = Grads {
            w: net.layers.iter().map(|l| DMatrix::zeros(l.w.nrows(), l.w.ncols())).collect(),
            b: net.layers.iter().map(|l| DVector::zeros(l.b.len())).collect(),
        };
        Self { lr, eps, t: 0, m: zeros.clone(), v: zeros }
    }

    /// One step along `g`.
    pub fn step(&mut self, net: &mut Net, g: &Grads) {
        self.t += 1;
        let c1 = 1.0 - BETA1.powi(self.t);
        let c2 = 1.0 - BETA2.powi(self.t);
        let (lr, eps) = (self.lr, self.eps);
        let update = |p: &mut [f32], m: &mut [f32], v: &mut [f32], g: &[f32]| {
            for (((p, m), v), g) in p.iter_mut().zip(m.iter_mut()).zip(v.iter_mut()).zip(g) {
                *m = BETA1 * *m + (1.0 - BETA1) * g;
                *v = BETA2 * *v + (1.0 - BETA2) * g * g;
                *p -= lr * (*m / c1) / ((*v / c2).sqrt() + eps);
            }
        };
        for (l, layer) in net.layers.iter_mut().enumerate() {
            update(layer.w.as_mut_slice(), self.m.w[l].as_mut_slice(), self.v.w[l].as_mut_slice(), g.w[l].as_slice());
            update(layer.b.as_mut_slice(), self.m.b[l].as_mut_slice(), self.v.b[l].as_mut_slice(), g.b[l].as_slice());
        }
    }
}

/// Adam on one scalar (SAC's log α).
#[derive(Debug, Clone, Copy)]
pub struct ScalarAdam {
    lr: f32,
    t: i32,
    m: f32,
    v: f32,
}

impl ScalarAdam {
    /// At learning rate `lr`.
    pub fn new(lr: f32) -> Self {
        Self { lr, t: 0, m: 0.0, v: 0.0 }
    }

    /// One step of `p` along `g` (ε 1e-8).
    pub fn step(&mut self, p: &mut f32, g: f32) {
        self.t += 1;
        self.m = BETA1 * self.m + (1.0 - BETA1) * g;
        self.v = BETA2 * self.v + (1.0 - BETA2) * g * g;
        let mh = self.m / (1.0 - BETA1.powi(self.t));
        let vh = self.v / (1.0 - BETA2.powi(self.t));
        *p -= self.lr * mh / (vh.sqrt() + 1e-8);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Backpropagation against central finite differences of L = Σ c ⊙ y.
    #[test]
    fn backward_matches_finite_differences_for_every_activation() {
        for out in [OutAct::Linear, OutAct::Tanh, OutAct::Relu] {
            let mut rng = Mt19937::new(3);
            let net = Net::new(&[3, 7, 5, 2], out, Init::Torch, &mut rng);
            let x = DMatrix::from_fn(3, 4, |i, j| ((i * 4 + j) as f32 * 0.37).sin());
            let c = DMatrix::from_fn(2, 4, |i, j| ((i * 3 + j) as f32 * 0.51).cos());
            let loss = |n: &Net, x: &DMatrix<f32>| f64::from(n.forward(x).component_mul(&c).sum());
            let tape = net.forward_tape(&x);
            let (g, dx) = net.backward(&tape, &c, true);
            let h = 1e-2f32;
            for l in 0..3 {
                for k in [0, net.layers[l].w.len() / 2, net.layers[l].w.len() - 1] {
                    let (mut p, mut m) = (net.clone(), net.clone());
                    p.layers[l].w.as_mut_slice()[k] += h;
                    m.layers[l].w.as_mut_slice()[k] -= h;
                    let fd = (loss(&p, &x) - loss(&m, &x)) / (2.0 * f64::from(h));
                    let an = f64::from(g.w[l].as_slice()[k]);
                    assert!((fd - an).abs() < 2e-3 * (1.0 + fd.abs()), "{out:?} layer {l} w[{k}]: {an} vs {fd}");
                }
                let (mut p, mut m) = (net.clone(), net.clone());
                p.layers[l].b[0] += h;
                m.layers[l].b[0] -= h;
                let fd = (loss(&p, &x) - loss(&m, &x)) / (2.0 * f64::from(h));
                assert!((fd - f64::from(g.b[l][0])).abs() < 2e-3 * (1.0 + fd.abs()), "{out:?} layer {l} b");
            }
            let dx = dx.expect("asked");
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[(1, 2)] += h;
            xm[(1, 2)] -= h;
            let fd = (loss(&net, &xp) - loss(&net, &xm)) / (2.0 * f64::from(h));
            assert!((fd - f64::from(dx[(1, 2)])).abs() < 2e-3 * (1.0 + fd.abs()), "{out:?} dx");
        }
    }

    #[test]
    fn adam_minimises_a_regression_and_polyak_averages() {
        let mut rng = Mt19937::new(1);
        let mut net = Net::new(&[1, 16, 1], OutAct::Linear, Init::Torch, &mut rng);
        let mut opt = Adam::new(&net, 1e-2, 1e-8);
        let x = DMatrix::from_fn(1, 64, |_, j| j as f32 / 32.0 - 1.0);
        let y = x.map(|v| v * v);
        let mse = |n: &Net| (n.forward(&x) - &y).map(|e| e * e).mean();
        let before = mse(&net);
        for _ in 0..500 {
            let tape = net.forward_tape(&x);
            let d = (tape.output() - &y) * (2.0 / 64.0);
            let (g, _) = net.backward(&tape, &d, false);
            opt.step(&mut net, &g);
        }
        let after = mse(&net);
        assert!(after < 0.05 * before, "MSE {before} → {after}");
        let mut target = Net::new(&[1, 16, 1], OutAct::Linear, Init::Torch, &mut rng);
        let t0 = target.layers[0].w[(3, 0)];
        net.polyak_into(&mut target, 0.25);
        let want = 0.25 * net.layers[0].w[(3, 0)] + 0.75 * t0;
        assert!((target.layers[0].w[(3, 0)] - want).abs() < 1e-7);
        let mut a = 3.0f32;
        let mut sa = ScalarAdam::new(0.1);
        for _ in 0..200 {
            let g = 2.0 * a;
            sa.step(&mut a, g);
        }
        assert!(a.abs() < 0.1, "{a}");
    }
}
