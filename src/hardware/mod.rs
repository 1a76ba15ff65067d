//! The motors behind the motor contract (`crate::actuator`): the MIT mini-cheetah CAN codec,
//! the transports, the CAN driver, the one firmware law, the AK80-6 emulator and the
//! simulated motor.
//!
//! * [`protocol`]: float ↔ fixed-point codec, command frames, special frames, errors.
//! * [`reply`]: reply decoding (6 or 8 bytes), the emulator-side encoder, fault codes.
//! * [`multiturn`]: unwrapping of the 16-bit position across its ±p_max wrap.
//! * [`transport`], [`socketcan_bus`], [`virtual_bus`]: frames on SocketCAN or in process.
//! * [`driver`]: [`driver::CanMotor`], the contract over a transport.
//! * [`firmware`]: the MIT law every simulated motor applies; [`virtual_motor`] (the emulator
//!   behind the codec) and [`sim_motor`] (the runtime's simulated pendulum) use it.
//! * [`backend`]: opening the profile's motor.
//!
//! Sources: `docs/reference.md#can-protocol` (wire format, motor table, wrap-around, test
//! vectors reproduced in the unit tests, bus limits); Ben Katz's motor-control firmware
//! and the DFKI `canmotorlib` Python driver, whose f64 truncating codec is matched bit for
//! bit. See `docs/hardware.md`.

pub mod backend;
pub mod driver;
pub mod faults;
pub mod firmware;
pub mod multiturn;
pub mod protocol;
pub mod reply;
pub mod sim_motor;
pub mod socketcan_bus;
pub mod transport;
pub mod virtual_bus;
pub mod virtual_motor;

pub use multiturn::MultiTurn;
pub use protocol::{
    ENTER_MOTOR_MODE, EXIT_MOTOR_MODE, SET_ZERO, SpecialFrame, ZERO_COMMAND, decode_command, encode_command,
    encode_command_bounded, encode_raw, float_to_uint, uint_to_float,
};
pub use reply::{MotorFault, MotorReply, ProtocolError, decode_reply, decode_reply_from, encode_reply, quantize_reply};
