//! pendulum — operator console and toolkit for the torque-limited simple pendulum bench.
//!
//! The crate is a library plus the `pendulum` binary. Every layer lives in its own module:
//! the pure plant model ([`plant`]), integrators and the offline simulator ([`sim`]),
//! trajectory files ([`traj`]), typed profiles and presets ([`config`]), controllers
//! ([`controllers`]), the CAN protocol and motor specs ([`hardware`]), the benchmark,
//! leaderboards and plots ([`analysis`]) and the command-line front end ([`cli`]).
//! See `docs/ARCHITECTURE.md` for the data flow.

pub mod actuator;
pub mod analysis;
pub mod app;
pub mod cli;
pub mod config;
pub mod controllers;
pub mod hardware;
pub mod planners;
pub mod plant;
pub mod record;
pub mod runtime;
pub mod script;
pub mod session;
pub mod sim;
pub mod telemetry;
pub mod traj;
pub mod ui;
