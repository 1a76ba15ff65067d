//! Opening the profile's motor: the AK80-6 over SocketCAN on `motor.interface`, the AK80-6
//! firmware emulator on an in-process CAN bus behind the same driver and codec (the virtual
//! backend), or the simulated pendulum (with its [`Perturber`], which only a simulated motor
//! has).

use crate::actuator::{BusError, HwError, Motor, MotorSpec};
use crate::config::{MotorBackend, Profile};
use crate::hardware::backend::open_can_motor;
use crate::hardware::driver::CanMotor;
use crate::hardware::faults::FaultPlan;
use crate::hardware::sim_motor::{Perturber, SimMotor};
use crate::hardware::virtual_bus::{VirtualBusEnd, virtual_bus};
use crate::hardware::virtual_motor::{Clocking, VirtualMotor};
use crate::plant::State;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::thread::JoinHandle;
use std::time::Duration;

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
    /// The profile names a motor variant that does not exist.
    #[error("unknown motor model '{0}'")]
    UnknownModel(String),
    /// The emulator thread could not start.
    #[error("the virtual motor could not start: {0}")]
    Emulator(String),
}

/// A motor ready for a session, and what it is.
pub struct OpenedMotor {
    /// The motor.
    pub motor: Box<dyn Motor>,
    /// The kick handle of a simulated motor (`None` on the CAN backends).
    pub perturber: Option<Perturber>,
    /// Which backend it is.
    pub backend: MotorBackend,
    /// The emulator of the virtual backend: it runs until the driver's end of its bus is
    /// dropped, then returns its final state (motor mode, stored command) for checks.
    pub emulator: Option<JoinHandle<VirtualMotor>>,
}

/// How the emulator of the virtual backend was left when its bus closed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EmulatorEnd {
    /// The emulated firmware is still in motor mode.
    pub motor_mode: bool,
    /// Its stored command is zero: kp = kd = 0 and |τ_ff| below one torque LSB.
    pub command_zero: bool,
    /// Frames it received.
    pub frames: u64,
    /// The largest |τ| its firmware applied, N·m.
    pub peak_abs_torque_nm: f64,
}

/// Wait for the emulator to return (its bus must be closed: the driver dropped) and say how
/// it was left.
pub fn emulator_end(emulator: JoinHandle<VirtualMotor>) -> Option<EmulatorEnd> {
    let vm = emulator.join().ok()?;
    let c = vm.stored_command();
    let lsb_nm = 2.0 * vm.spec().t_max_nm / 4095.0;
    Some(EmulatorEnd {
        motor_mode: vm.motor_mode(),
        command_zero: c.kp == 0.0 && c.kd == 0.0 && c.torque_nm.abs() <= lsb_nm,
        frames: vm.frames(),
        peak_abs_torque_nm: vm.peak_abs_torque_nm(),
    })
}

/// The profile's motor on `backend` (from [`super::choose_backend`]); a simulated or virtual
/// pendulum starts at `x0` (the profile's `sim.x0` when `None`).
pub fn open_motor(profile: &Profile, backend: MotorBackend, x0: Option<State>) -> Result<OpenedMotor, SessionError> {
    let x0 = x0.unwrap_or(profile.sim.x0);
    match backend {
        MotorBackend::Can => {
            let m = open_can_motor(profile).map_err(|source| SessionError::Bus {
                source,
                can_id: profile.motor.can_id,
                interface: profile.motor.interface.clone(),
            })?;
            Ok(OpenedMotor { motor: Box::new(m), perturber: None, backend, emulator: None })
        }
        MotorBackend::Virtual => {
            let (m, emulator) = open_virtual_motor(profile, x0)?;
            Ok(OpenedMotor { motor: Box::new(m), perturber: None, backend, emulator: Some(emulator) })
        }
        MotorBackend::Sim => {
            let sim = SimMotor::from_profile(profile)?.with_state(x0);
            let perturber = Some(sim.perturber());
            Ok(OpenedMotor { motor: Box::new(sim), perturber, backend, emulator: None })
        }
    }
}

/// The profile's driver on an in-process bus whose other end an emulated AK80-6 serves (its
/// `[virtual]` faults and watchdog; physics one loop period per command unless `realtime`).
pub fn open_virtual_motor(
    profile: &Profile,
    x0: State,
) -> Result<(CanMotor<VirtualBusEnd>, JoinHandle<VirtualMotor>), SessionError> {
    let mut spec: MotorSpec =
        profile.motor_spec().ok_or_else(|| SessionError::UnknownModel(profile.motor.model.clone()))?.clone();
    spec.axis_direction = profile.motor.direction;
    let v = &profile.virtual_;
    let faults = FaultPlan {
        drop_every: v.drop_every,
        silence_after: v.silence_after,
        late_every: v.late_every,
        corrupt_every: v.corrupt_every,
        wrong_id_every: v.wrong_id_every,
        error_code_after: v.error_code_after,
    };
    let id = profile.motor.can_id;
    // the emulated pendulum: the profile's, or `[sim]`'s mismatched one
    let plant = profile.sim.plant.unwrap_or(profile.pendulum);
    let mut vm = VirtualMotor::new(spec.clone(), id, plant, x0).with_faults(faults);
    if v.watchdog_ms > 0 {
        vm = vm.with_watchdog(Duration::from_millis(v.watchdog_ms));
    }
    let clocking = if v.realtime { Clocking::RealTime } else { Clocking::Lockstep { dt_s: profile.loop_.period_s() } };
    let (host, mut device) = virtual_bus();
    let emulator = std::thread::Builder::new()
        .name("virtual-ak80-6".into())
        .spawn(move || {
            // ends when the driver's end is dropped (the bus closes)
            let _ = vm.serve(&mut device, clocking, &Arc::new(AtomicBool::new(false)));
            vm
        })
        .map_err(|e| SessionError::Emulator(e.to_string()))?;
    let timeout = Duration::from_secs_f64(profile.safety.reply_timeout_s);
    Ok((CanMotor::new(host, spec, id, timeout), emulator))
}
