//! Integrators and the offline simulator (reference `Simulator`, `docs/reference.md#simulator`).

pub mod simulate;

pub use simulate::{NoHooks, SimError, SimHooks, SimResult, SimSpec, simulate};
