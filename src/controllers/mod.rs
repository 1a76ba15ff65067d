//! Controllers: the [`Controller`] trait and one law per file (`docs/reference.md#controllers`).
//!
//! | kind | file | law |
//! |---|---|---|
//! | `open_loop` | [`open_loop`] | play a trajectory back |
//! | `pid` | [`pid`] | PID on the trajectory error + feed-forward |
//! | `tvlqr` | [`tvlqr`] | time-varying LQR along a trajectory, then LQR |
//! | `gravity_compensation` | [`gravity_compensation`] | τ = m·g·l·sin θ |
//! | `energy_shaping` | [`energy_shaping`] | τ = −k·θ̇·(E − E_des) + b·θ̇ with a kick |
//! | `lqr` | [`lqr`] | τ = −K·δ, no output beyond the limit |
//! | `energy_shaping_lqr` | [`energy_shaping_lqr`] | energy shaping until LQR can act |
//! | `open_loop_lqr` | [`open_loop_lqr`] | open loop until LQR can act |
//! | `combined` | [`combined`] | A until a condition, then B |
//! | `ilqr_mpc` | [`ilqr_mpc`] | iLQR model-predictive control |
//! | `sac` | [`sac`] | a learned SAC policy ([`mlp`], [`policy_file`]) |
//! | `ddpg` | [`ddpg`] | a learned DDPG policy |
//! | `gamepad` | [`gamepad`] | the operator's stick, LQR on both shoulder buttons |
//!
//! Presets (`controllers/*.toml`) are read by [`preset`] and turned into controllers by
//! [`build`].

pub mod build;
pub mod combined;
pub mod ddpg;
pub mod energy_shaping;
pub mod energy_shaping_lqr;
pub mod gamepad;
pub mod gravity_compensation;
pub mod ilqr_mpc;
pub mod lqr;
pub mod mlp;
pub mod observation;
pub mod open_loop;
pub mod open_loop_lqr;
pub mod pid;
pub mod playback;
pub mod policy_file;
pub mod preset;
mod preset_mpc;
mod preset_policy;
pub mod riccati;
pub mod sac;
pub mod traits;
pub mod tvlqr;

pub use build::{BuildError, build_controller, resolve_preset};
pub use preset::{Kind, Preset, PresetSpec};
pub use traits::{
    ControlError, Controller, FunnelTrack, Measurement, Output, RoaEllipse, ZeroTorque, check_measurement,
    finite_torque,
};
