//! Motor hardware: the MIT mini-cheetah CAN protocol and the supported motor variants.
//!
//! * [`motors`]: [`MotorSpec`], one per firmware variant, loaded from `hardware/motors/*.toml`
//!   (compiled in), with the bus-rate limit of `docs/reference.md#bus-limits`.
//! * [`protocol`]: float ↔ fixed-point codec, command frames, special frames, errors.
//! * [`reply`]: reply decoding (6 or 8 bytes), the emulator-side encoder, fault codes.
//! * [`multiturn`]: unwrapping of the 16-bit position across its ±p_max wrap.
//!
//! Sources: `docs/reference.md#can-protocol` (wire format, motor table, wrap-around, test
//! vectors reproduced in the unit tests, bus limits); Ben Katz's motor-control firmware
//! and the DFKI `canmotorlib` Python driver, whose f64 truncating codec is matched bit for
//! bit. Everything here is pure: transports and the driver live elsewhere. See
//! `docs/hardware.md`.

pub mod backend;
pub mod driver;
pub mod motors;
pub mod multiturn;
pub mod protocol;
pub mod reply;
pub mod socketcan_bus;
pub mod transport;
pub mod virtual_bus;
pub mod virtual_motor;

pub use motors::{MotorSpec, ReplyId, SpecError};
pub use multiturn::MultiTurn;
pub use protocol::{
    ENTER_MOTOR_MODE, EXIT_MOTOR_MODE, MotorCommand, ProtocolError, SET_ZERO, SpecialFrame, ZERO_COMMAND,
    decode_command, encode_command, encode_raw, float_to_uint, uint_to_float,
};
pub use reply::{MotorFault, MotorReply, decode_reply, decode_reply_from, encode_reply, quantize_reply};
