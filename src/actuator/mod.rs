//! The motor contract's leaf: the MIT-mode command and the torque bound every command obeys.
//!
//! Everything here is pure and depends on nothing else in the crate, so the controllers'
//! runtime, the simulated motor, the CAN driver and the profile checks share one definition
//! of a command and one argument for why the torque the motor applies stays under the limit
//! ([`bound`], `docs/safety.md#the-torque-bound`).

pub mod bound;
mod command;

pub use bound::{BoundError, TorqueEnvelope};
pub use command::MotorCommand;
