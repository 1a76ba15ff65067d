//! Composition: what `run`, `console` and `script` share to set up a session — opening the
//! profile's motor (with the simulated motor's kick handle). The layers below know nothing of
//! each other's wiring; the front ends above stay thin.

mod motor;

pub use motor::{OpenedMotor, SessionError, open_motor};
