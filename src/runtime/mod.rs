//! The session runtime.

pub mod motor;
