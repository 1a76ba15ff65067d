//! Opening the profile's motor: the AK80-6 over SocketCAN on `motor.interface`, or the
//! simulated pendulum (with its [`Perturber`], which only a simulated motor has).

use crate::actuator::{BusError, HwError, Motor};
use crate::config::{MotorBackend, Profile};
use crate::hardware::backend::open_can_motor;
use crate::hardware::sim_motor::{Perturber, SimMotor};
use crate::plant::State;

/// Why a session could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SessionError {
    /// The CAN interface could not be opened.
    #[error("{source} (motor {can_id} on {interface})")]
    Bus {
        /// The bus error.
        source: BusError,
        /// The motor's CAN id.
        can_id: u8,
        /// The interface.
        interface: String,
    },
    /// The simulated motor could not be built from the profile.
    #[error("{0}")]
    Sim(#[from] HwError),
}

/// A motor ready for a session, and what it is.
pub struct OpenedMotor {
    /// The motor.
    pub motor: Box<dyn Motor>,
    /// The kick handle of a simulated motor (`None` on hardware).
    pub perturber: Option<Perturber>,
    /// Which backend it is.
    pub backend: MotorBackend,
}

/// The profile's real motor when `hardware`, else its simulated motor starting at `x0` (the
/// profile's `sim.x0` when `None`).
pub fn open_motor(profile: &Profile, hardware: bool, x0: Option<State>) -> Result<OpenedMotor, SessionError> {
    if hardware {
        let m = open_can_motor(profile).map_err(|source| SessionError::Bus {
            source,
            can_id: profile.motor.can_id,
            interface: profile.motor.interface.clone(),
        })?;
        return Ok(OpenedMotor { motor: Box::new(m), perturber: None, backend: MotorBackend::Can });
    }
    let sim = SimMotor::from_profile(profile)?.with_state(x0.unwrap_or(profile.sim.x0));
    let perturber = Some(sim.perturber());
    Ok(OpenedMotor { motor: Box::new(sim), perturber, backend: MotorBackend::Sim })
}
