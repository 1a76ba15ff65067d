//! The motor contract, a leaf: the [`Motor`] trait with its command, reply and errors, the
//! motor variants' ranges ([`MotorSpec`]), the torque limit ([`TorqueLimit`]), the one clamp that turns a controller's output
//! into a command ([`command_from_output`]) and the torque bound every command obeys
//! ([`bound`], `docs/safety.md#the-torque-bound`).
//!
//! It depends only on the plant leaf, so the runtime, the simulated motor, the CAN driver,
//! the offline replay and the profile checks share one definition of each.

pub mod bound;
mod clamp;
mod command;
mod limit;
mod motor;
pub mod spec;

pub use bound::{BoundError, TorqueEnvelope};
pub use clamp::{CommandGains, NonFinite, command_from_output};
pub use command::MotorCommand;
pub use limit::{LimitAbove, TorqueLimit};
pub use motor::{BusError, HwError, LinkStats, Motor, MotorState};
pub use spec::{MotorSpec, ReplyId, SpecError};
