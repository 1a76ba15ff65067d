//! pendulum — operator console and toolkit for the torque-limited simple pendulum bench.
//!
//! The crate is a library plus the `pendulum` binary, in layers; a module imports only from
//! the layers below it (checked by `tests/integration/layering.rs`; `docs/ARCHITECTURE.md`
//! has the table and the data flows):
//!
//! | layer | modules |
//! |---|---|
//! | leaves | [`bundle`] (the files the binary carries), [`rng`] (numpy's legacy random streams), [`plant`] (model, integrators), [`traj`] (trajectory files), [`actuator`] (the motor contract, motor variants, the clamp and the torque bound), [`telemetry`] (what the loop publishes), [`config`] (the configuration toolkit and the profile) |
//! | core | [`ident`] (filters and system identification), [`planners`], [`controllers`] (with their presets), [`sim`] (the offline simulator), [`roa`] (the LQR's region of attraction by sampling) |
//! | I/O | [`hardware`] (codec, transports, driver, firmware law, emulator, simulated motor), [`record`] (Rerun and CSV sinks, replay) |
//! | runtime | [`runtime`] (the control thread, clocks, state machine, safety, e-stop) |
//! | session | [`session`] (choosing and opening the profile's motor, bring-up and pre-flight, recording, planning within limits) |
//! | top | [`script`], [`analysis`], [`app`], [`ui`], [`cli`] |

pub mod actuator;
pub mod analysis;
pub mod app;
pub mod bundle;
pub mod cli;
pub mod config;
pub mod controllers;
pub mod hardware;
pub mod ident;
pub mod input;
pub mod planners;
pub mod plant;
pub mod record;
pub mod rl;
pub mod rng;
pub mod roa;
pub mod runtime;
pub mod script;
pub mod session;
pub mod sim;
pub mod telemetry;
pub mod traj;
pub mod ui;
