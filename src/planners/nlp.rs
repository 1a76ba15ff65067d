//! The nonlinear program the SQP method solves (`min f(z) s.t. c(z) = 0, lo ≤ z ≤ hi`) and
//! the Hessian elements it is assembled from; shared by the SQP driver ([`super::sqp`]), its
//! QP step ([`super::qpstep`]) and the problems that implement it ([`super::dircol`]).

use nalgebra::DMatrix;

/// A Hessian element: a dense block over a few variables.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Global indices of the block's variables.
    pub idx: Vec<usize>,
    /// The (symmetric) block.
    pub h: DMatrix<f64>,
}

/// A nonlinear program with equality constraints and simple bounds.
pub trait Nlp {
    /// Number of variables.
    fn n(&self) -> usize;
    /// Number of equality constraints.
    fn m(&self) -> usize;
    /// Lower and upper bounds of every variable.
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// Objective.
    fn f(&self, z: &[f64]) -> f64;
    /// Gradient of the objective.
    fn grad(&self, z: &[f64], g: &mut [f64]);
    /// Constraint values.
    fn c(&self, z: &[f64], c: &mut [f64]);
    /// Constraint Jacobian as (row, col, value) triplets.
    fn jac(&self, z: &[f64]) -> Vec<(usize, usize, f64)>;
    /// Elements of the Lagrangian Hessian ∇²f + Σλᵢ∇²cᵢ.
    fn hessian(&self, z: &[f64], lambda: &[f64]) -> Vec<Element>;
}

/// The largest absolute entry.
pub fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}
