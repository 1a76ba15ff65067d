//! The motor abstraction the control loop drives: one MIT-mode exchange per tick.
//!
//! A backend (the simulated pendulum in [`crate::sim::motor`], the AK80-6 over CAN later)
//! takes one [`MotorCommand`] per loop period and answers with the measured [`MotorState`].
//! The loop owns the period; a backend never sleeps for pacing. `disable` must be idempotent
//! and safe from any state, because every exit path of the loop calls it.

use crate::hardware::MotorCommand;
use thiserror::Error;

/// What the motor reported in reply to one command (host frame, after the axis sign).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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
    Bus(String),
    /// The motor is not enabled (not in motor mode).
    #[error("the motor is not enabled")]
    NotEnabled,
}

/// A motor backend: the simulated pendulum or the real motor.
pub trait Motor: Send {
    /// Enter motor mode (the firmware starts applying commands).
    fn enable(&mut self) -> Result<(), HwError>;
    /// Send one command and return the reply.
    fn exchange(&mut self, cmd: &MotorCommand) -> Result<MotorState, HwError>;
    /// Leave motor mode. Idempotent and safe to call from any state.
    fn disable(&mut self) -> Result<(), HwError>;
    /// Apply an external torque of `torque_nm` for `duration_s` (simulation only).
    ///
    /// Returns false when the backend cannot perturb (real hardware).
    fn perturb(&mut self, _torque_nm: f64, _duration_s: f64) -> bool {
        false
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
    fn perturb(&mut self, torque_nm: f64, duration_s: f64) -> bool {
        (**self).perturb(torque_nm, duration_s)
    }
}
