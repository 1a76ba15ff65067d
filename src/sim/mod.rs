//! Integrators and the offline simulator (reference `Simulator`, `docs/reference.md#simulator`).

pub mod firmware;
pub mod integrator;
pub mod motor;
pub mod simulate;

pub use integrator::Integrator;
pub use simulate::{NoHooks, SimError, SimHooks, SimResult, SimSpec, simulate};
