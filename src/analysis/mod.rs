//! Analysis: the controller benchmark, the leaderboards and the plots (`docs/reference.md#benchmark`, `#leaderboards`).
//!
//! * [`criteria`] — one run of each benchmark check, the goal test, touch vs stay.
//! * [`benchmark`] — the eight criteria over many seeded runs, in parallel.
//! * [`npmath`] — numpy's reductions, for reproducible means (its RNG is `crate::rng`).
//! * [`leaderboard`] — the reference's simulation and robustness leaderboards.
//! * [`plot`] — PNG plots of runs, policies and benchmark results.
//! * [`report`] — benchmark files (TOML, JSON; the reference's YAML for reading).
//! * [`progress`] — the progress bar.

pub mod benchmark;
pub mod criteria;
pub mod leaderboard;
pub mod npmath;
pub mod plot;
pub mod progress;
pub mod report;

pub use benchmark::{BenchConfig, BenchError, BenchResult, StayResult, TORQUE_LIMITS_NM, run_benchmark};
