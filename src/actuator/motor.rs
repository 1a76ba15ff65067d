//! The motor contract the control loop drives: one MIT-mode exchange per tick.
//!
//! A backend (the simulated pendulum `hardware::sim_motor`, the AK80-6 over CAN
//! `hardware::driver`) takes one [`MotorCommand`] per loop period and answers with the
//! measured [`MotorState`]. The loop owns the period; a backend never sleeps for pacing.
//! `disable` must be idempotent and safe from any state, because every exit path of the loop
//! calls it. Simulation-only abilities (kicks) are handles of the simulated motor, not
//! methods here.

use super::MotorCommand;
use thiserror::Error;

/// Bus-level failures.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BusError {
    /// The controller went bus-off (too many errors); it restarts if `restart-ms` is set.
    #[error("CAN bus-off")]
    BusOff,
    /// Frames are not acknowledged: no powered node on the bus (motor off, wiring).
    #[error("CAN frames not acknowledged (is the motor powered and the bus terminated?)")]
    NoAck,
    /// The transmit queue is full (ENOBUFS), typically because nothing acknowledges.
    #[error("CAN transmit queue full (ENOBUFS): nothing acknowledges the frames")]
    TxQueueFull,
    /// Another error frame from the controller.
    #[error("CAN error frame: {0}")]
    ErrorFrame(String),
    /// The peer of a virtual bus is gone.
    #[error("the bus is closed")]
    Closed,
    /// An OS error on the socket.
    #[error("CAN socket error on '{iface}': {message}")]
    Io {
        /// Interface name.
        iface: String,
        /// OS message.
        message: String,
    },
}

/// What the motor reported in reply to one command (host frame, after the axis sign).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct MotorState {
    /// Multi-turn position, rad.
    pub pos_rad: f64,
    /// Velocity, rad/s.
    pub vel_rad_s: f64,
    /// Measured torque, N·m.
    pub torque_nm: f64,
    /// Temperature, °C, when the reply carries it.
    pub temperature_c: Option<f64>,
    /// The motor's error code, when the reply carries it (0: no fault).
    pub error_code: Option<u8>,
    /// Time from sending the command to receiving the reply, s.
    pub round_trip_s: f64,
}

/// Why an exchange with the motor failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum HwError {
    /// No reply within the reply timeout.
    #[error("no reply from the motor")]
    NoReply,
    /// The motor reported a fault code (see `hardware::MotorFault`).
    #[error("the motor reported error code {0}")]
    MotorFault(u8),
    /// The bus or transport failed.
    #[error("bus error: {0}")]
    Bus(#[from] BusError),
    /// The motor answered, but not as the operation needs (e.g. a zero that did not take).
    #[error("{0}")]
    Refused(String),
    /// The profile names a motor variant that is not shipped.
    #[error("unknown motor '{0}'")]
    UnknownMotor(String),
    /// The motor is not enabled (not in motor mode).
    #[error("the motor is not enabled")]
    NotEnabled,
}

/// Counters of the link to a motor over a bus (all zero for a motor without one).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct LinkStats {
    /// Completed exchanges.
    pub exchanges: u64,
    /// Exchanges without a valid reply in time.
    pub missed: u64,
    /// Stale frames drained before a send (late replies).
    pub stale: u64,
    /// Replies of another motor id.
    pub wrong_id: u64,
    /// Frames that did not decode (bad length).
    pub malformed: u64,
}

/// A motor backend: the simulated pendulum or the real motor.
pub trait Motor: Send {
    /// Enter motor mode (the firmware starts applying commands).
    fn enable(&mut self) -> Result<(), HwError>;
    /// Send one command and return the reply.
    fn exchange(&mut self, cmd: &MotorCommand) -> Result<MotorState, HwError>;
    /// Leave motor mode. Idempotent and safe to call from any state.
    fn disable(&mut self) -> Result<(), HwError>;
    /// Subtract whole turns from the reported angle, so that it reads within ±π of zero
    /// (disabled, at rest: the callers check); returns the turns removed. The physical pose
    /// is unchanged: only the multi-turn count moves. Default: refused.
    fn unwind(&mut self) -> Result<i64, HwError> {
        Err(HwError::Refused("this motor cannot unwind".into()))
    }
    /// Set the encoder zero at the current pose and verify it (disabled, at rest). Default:
    /// refused (a motor without an encoder to zero).
    fn set_zero(&mut self) -> Result<(), HwError> {
        Err(HwError::Refused("this motor has no encoder to zero".into()))
    }
    /// The link's counters so far (a copy; cheap enough for every tick).
    fn link_stats(&self) -> LinkStats {
        LinkStats::default()
    }
}

impl<M: Motor + ?Sized> Motor for Box<M> {
    fn enable(&mut self) -> Result<(), HwError> {
        (**self).enable()
    }
    fn exchange(&mut self, cmd: &MotorCommand) -> Result<MotorState, HwError> {
        (**self).exchange(cmd)
    }
    fn disable(&mut self) -> Result<(), HwError> {
        (**self).disable()
    }
    fn link_stats(&self) -> LinkStats {
        (**self).link_stats()
    }
}
