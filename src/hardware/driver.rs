//! The AK80-6 driver: a [`Motor`] backend over any [`CanTransport`].
//!
//! Per exchange (against `docs/reference.md#known-pitfalls`): drain stale frames, send the command, wait up to the
//! reply timeout for a reply whose frame id is the variant's reply id **and** whose `data[0]`
//! is this motor's id; other frames are skipped and counted. No reply → [`HwError::NoReply`]
//! (the runtime counts consecutive misses and trips). A non-zero error code in an 8-byte
//! reply → [`HwError::MotorFault`]. Positions are unwrapped across the ±p_max encoding
//! ([`MultiTurn`]).
//!
//! Safe sequences (the reference drivers learned them the hard way, `docs/reference.md#known-pitfalls`):
//! * enable: zero command (defuses a stored non-zero command), `FF…FC`, then a zero command
//!   again (kp 0, kd 0, τ 0) whose reply seeds the multi-turn tracker. Enabling does **not**
//!   re-zero the encoder (the reference drivers do); zeroing is [`CanMotor::set_zero`].
//! * disable: zero command, then `FF…FD` — never exit with a non-zero stored command.
//!   Idempotent; both frames are sent even if the first gets no reply; like enable, each
//!   waits at least 250 ms for its reply.
//! * zero: `FF…FE` with a 2 s reply timeout, then verify |p| < 0.5° (up to 3 attempts).

use super::multiturn::MultiTurn;
use super::protocol::{ENTER_MOTOR_MODE, EXIT_MOTOR_MODE, SET_ZERO, ZERO_COMMAND, encode_command_bounded};
use super::reply::{MotorReply, decode_reply};
use super::transport::{CanTransport, Frame};
use crate::actuator::{HwError, LinkStats, Motor, MotorCommand, MotorSpec, MotorState};
use std::time::{Duration, Instant};

/// The AK80-6 over CAN.
#[derive(Debug)]
pub struct CanMotor<T: CanTransport> {
    bus: T,
    spec: MotorSpec,
    motor_id: u8,
    reply_timeout: Duration,
    multiturn: MultiTurn,
    /// Whole turns taken off the reported angle by `unwind`, rad.
    unwound_rad: f64,
    /// The last reported angle, rad.
    last_pos_rad: f64,
    enabled: bool,
    stats: LinkStats,
}

/// |p| accepted after zeroing, rad (0.5°).
const ZERO_TOLERANCE_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// The reply timeout of the enable sequence (at least; the profile's timeout if longer).
const ENABLE_REPLY_TIMEOUT: Duration = Duration::from_millis(250);

impl<T: CanTransport> CanMotor<T> {
    /// A driver for motor `motor_id` of variant `spec` (axis direction as in `spec`).
    pub fn new(bus: T, spec: MotorSpec, motor_id: u8, reply_timeout: Duration) -> Self {
        Self {
            bus,
            spec,
            motor_id,
            reply_timeout,
            multiturn: MultiTurn::new(),
            unwound_rad: 0.0,
            last_pos_rad: 0.0,
            enabled: false,
            stats: LinkStats::default(),
        }
    }

    /// The counters.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    /// The transport (tests).
    pub fn bus_mut(&mut self) -> &mut T {
        &mut self.bus
    }

    fn reply_frame_id(&self) -> u16 {
        self.spec.reply_id.frame_id(self.motor_id)
    }

    /// Send one 8-byte payload and wait for this motor's reply.
    fn transact(&mut self, data: &[u8; 8], timeout: Duration) -> Result<MotorReply, HwError> {
        self.stats.stale += self.bus.drain()? as u64;
        self.bus.send(&Frame::new(u16::from(self.motor_id), data))?;
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let Some(f) = self.bus.recv(left)? else {
                self.stats.missed += 1;
                return Err(HwError::NoReply);
            };
            if f.id != self.reply_frame_id() && f.id != u16::from(self.motor_id) {
                continue;
            }
            match decode_reply(f.payload(), &self.spec) {
                Ok(r) if r.motor_id == self.motor_id => return Ok(r),
                Ok(_) => self.stats.wrong_id += 1,
                Err(_) => self.stats.malformed += 1,
            }
        }
    }

    fn state_of(&mut self, r: &MotorReply, sent: Instant) -> Result<MotorState, HwError> {
        let pos_rad = self.multiturn.update(r.raw_pos, &self.spec) - self.unwound_rad;
        self.last_pos_rad = pos_rad;
        if let Some(code) = r.error_code.filter(|&c| c != 0) {
            return Err(HwError::MotorFault(code));
        }
        Ok(MotorState {
            pos_rad,
            vel_rad_s: r.vel_rad_s,
            torque_nm: r.torque_nm,
            temperature_c: r.temperature_c,
            error_code: r.error_code,
            round_trip_s: sent.elapsed().as_secs_f64(),
        })
    }

    /// Read the motor's state without entering motor mode: one zero command (kp, kd, τ all 0),
    /// which the firmware answers with its state and, outside motor mode, ignores (in motor
    /// mode it replaces a stored command with zero — the safe side).
    pub fn read(&mut self) -> Result<MotorState, HwError> {
        self.read_within(self.reply_timeout.max(ENABLE_REPLY_TIMEOUT))
    }

    fn read_within(&mut self, timeout: Duration) -> Result<MotorState, HwError> {
        let sent = Instant::now();
        let r = self.transact(&ZERO_COMMAND, timeout)?;
        self.state_of(&r, sent)
    }

    /// Whether the driver has the motor in motor mode.
    pub fn is_enabled(&self) -> bool {
        self.enabled
    }

    /// The variant.
    pub fn spec(&self) -> &MotorSpec {
        &self.spec
    }

    /// Set the encoder zero at the current pose and verify it (motor must be disabled).
    pub fn zero(&mut self) -> Result<(), HwError> {
        if self.enabled {
            return Err(HwError::Refused("refusing to zero while the motor is enabled".into()));
        }
        for _ in 0..3 {
            self.transact(&SET_ZERO, Duration::from_secs(2))?;
            let r = self.transact(&ZERO_COMMAND, self.reply_timeout)?;
            if r.pos_rad.abs() < ZERO_TOLERANCE_RAD {
                self.multiturn.reset();
                self.unwound_rad = 0.0;
                return Ok(());
            }
        }
        Err(HwError::Refused("the motor did not confirm the new zero (|p| ≥ 0.5° after 3 attempts)".into()))
    }
}

impl<T: CanTransport> Motor for CanMotor<T> {
    fn enable(&mut self) -> Result<(), HwError> {
        // The enable sequence runs once, before any torque: it may wait longer than a control
        // tick for the first replies (a motor, or an emulator, answering its first frames late
        // made the old sequence fail within the 2 ms loop timeout).
        let t = self.reply_timeout.max(ENABLE_REPLY_TIMEOUT);
        self.transact(&ZERO_COMMAND, t)?;
        self.transact(&ENTER_MOTOR_MODE, t)?;
        self.multiturn.reset();
        let sent = Instant::now();
        let r = self.transact(&ZERO_COMMAND, t)?;
        self.state_of(&r, sent)?;
        self.enabled = true;
        Ok(())
    }

    fn exchange(&mut self, cmd: &MotorCommand) -> Result<MotorState, HwError> {
        if !self.enabled {
            // Disarmed: a zero command (ignored outside motor mode, and a safe zero if the
            // motor was left in it) so the loop still sees the pendulum; never `cmd`.
            return self.read_within(self.reply_timeout);
        }
        let sent = Instant::now();
        let r = self.transact(&encode_command_bounded(cmd, &self.spec), self.reply_timeout)?;
        self.stats.exchanges += 1;
        self.state_of(&r, sent)
    }

    fn link_stats(&self) -> LinkStats {
        self.stats
    }

    fn unwind(&mut self) -> Result<i64, HwError> {
        if self.enabled {
            return Err(HwError::Refused("refusing to unwind while the motor is enabled".into()));
        }
        let turns = (self.last_pos_rad / std::f64::consts::TAU).round() as i64;
        self.unwound_rad += turns as f64 * std::f64::consts::TAU;
        self.last_pos_rad -= turns as f64 * std::f64::consts::TAU;
        Ok(turns)
    }

    fn set_zero(&mut self) -> Result<(), HwError> {
        self.zero()
    }

    fn disable(&mut self) -> Result<(), HwError> {
        // Like enable, the sequence waits for its replies longer than a tick (the motor has
        // just been sent zero torque; what matters now is that the exit is confirmed).
        self.enabled = false;
        let t = self.reply_timeout.max(ENABLE_REPLY_TIMEOUT);
        let zero = self.transact(&ZERO_COMMAND, t);
        let exit = self.transact(&EXIT_MOTOR_MODE, t);
        zero.and(exit).map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hardware::faults::FaultPlan;
    use crate::hardware::virtual_bus::virtual_bus;
    use crate::hardware::virtual_motor::{Clocking, VirtualMotor};
    use crate::plant::{PendulumParams, State};
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};

    fn spec() -> MotorSpec {
        MotorSpec::by_name("ak80-6-v1p1").unwrap().clone()
    }

    /// A driver on an in-process bus with an emulated motor in a thread.
    fn rig(
        faults: FaultPlan,
        stored: MotorCommand,
    ) -> (CanMotor<crate::hardware::virtual_bus::VirtualBusEnd>, Arc<AtomicBool>, std::thread::JoinHandle<VirtualMotor>)
    {
        let (host, mut dev) = virtual_bus();
        let stop = Arc::new(AtomicBool::new(false));
        let s2 = stop.clone();
        let mut vm = VirtualMotor::new(spec(), 1, PendulumParams::reference_benchmark(), State::new(0.3, 0.0))
            .with_faults(faults)
            .with_stored_command(stored);
        let h = std::thread::spawn(move || {
            vm.serve(&mut dev, Clocking::Lockstep { dt_s: 0.005 }, &s2).unwrap();
            vm
        });
        (CanMotor::new(host, spec(), 1, Duration::from_millis(50)), stop, h)
    }

    #[test]
    fn enable_defuses_a_stored_command_and_exchanges_track_the_pendulum() {
        let dangerous = MotorCommand { pos_rad: 0.0, vel_rad_s: 0.0, kp: 0.0, kd: 0.0, torque_nm: 5.0 };
        let (mut m, stop, h) = rig(FaultPlan::default(), dangerous);
        m.enable().unwrap();
        let s = m.exchange(&MotorCommand::ZERO).unwrap();
        assert!((s.pos_rad - 0.3).abs() < 1e-2, "reports the pendulum angle {}", s.pos_rad);
        for _ in 0..100 {
            m.exchange(&MotorCommand::torque(0.0)).unwrap();
        }
        m.disable().unwrap();
        m.disable().unwrap();
        stop.store(true, Ordering::Relaxed);
        let vm = h.join().unwrap();
        assert!(!vm.motor_mode());
        assert!(vm.stored_command().torque_nm.abs() < 0.01, "left with a zero command");
        assert_eq!(m.stats().missed, 0);
    }

    #[test]
    fn injected_faults_are_counted_not_hidden() {
        let faults =
            FaultPlan { drop_every: 7, wrong_id_every: 5, corrupt_every: 11, late_every: 13, ..Default::default() };
        let (mut m, stop, h) = rig(faults, MotorCommand::ZERO);
        // enable may hit an injected fault on one of its three frames: retry like an operator
        while m.enable().is_err() {}
        let mut errors = 0;
        for _ in 0..200 {
            if m.exchange(&MotorCommand::ZERO).is_err() {
                errors += 1;
            }
        }
        let st = m.stats();
        assert!(errors > 0 && st.missed > 0, "dropped replies surface as NoReply: {st:?}");
        // A late reply is counted as stale only when its successor is already queued at the
        // next drain; when the emulator's second send races the driver's drain, the successor
        // is read as the next reply instead (replies carry no sequence number), so `stale` is
        // not asserted: it depends on thread timing.
        assert!(st.wrong_id > 0 && st.malformed > 0, "{st:?}");
        stop.store(true, Ordering::Relaxed);
        h.join().unwrap();
    }

    #[test]
    fn silence_and_error_codes() {
        let (mut m, stop, h) =
            rig(FaultPlan { error_code_after: Some((10, 2)), ..Default::default() }, MotorCommand::ZERO);
        m.enable().unwrap();
        let mut fault = None;
        for _ in 0..20 {
            if let Err(e) = m.exchange(&MotorCommand::ZERO) {
                fault = Some(e);
                break;
            }
        }
        assert_eq!(fault, Some(HwError::MotorFault(2)), "OVER_CURRENT reaches the runtime");
        stop.store(true, Ordering::Relaxed);
        h.join().unwrap();
        let (mut m, stop, h) = rig(FaultPlan { silence_after: Some(5), ..Default::default() }, MotorCommand::ZERO);
        m.enable().unwrap();
        m.exchange(&MotorCommand::ZERO).unwrap();
        assert_eq!(m.exchange(&MotorCommand::ZERO), Err(HwError::NoReply));
        assert!(m.disable().is_err(), "disable reports the silent motor but still sent both frames");
        stop.store(true, Ordering::Relaxed);
        h.join().unwrap();
    }

    #[test]
    fn zeroing_is_verified() {
        let (mut m, stop, h) = rig(FaultPlan::default(), MotorCommand::ZERO);
        m.zero().unwrap();
        m.enable().unwrap();
        let s = m.exchange(&MotorCommand::ZERO).unwrap();
        assert!(s.pos_rad.abs() < ZERO_TOLERANCE_RAD);
        assert!(m.zero().is_err(), "no zeroing while enabled");
        stop.store(true, Ordering::Relaxed);
        h.join().unwrap();
    }
}
