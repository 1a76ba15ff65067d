//! An emulator of the AK80-6 firmware (Ben Katz's mini-cheetah firmware,
//! `docs/reference.md#firmware-behaviour`) driving a simulated pendulum — the bench without the bench.
//!
//! Behaviour emulated:
//! * every frame with the motor's id gets exactly one reply (6 or 8 bytes per the variant,
//!   `data[0]` = motor id, frame id 0 or the own id per `reply_id`), packed **before** the
//!   new command is applied, so it shows the state the command was computed from;
//! * `FF…FC` enters motor mode, `FF…FD` leaves it, `FF…FE` sets the zero at the current pose;
//!   outside motor mode commands are replied to but ignored; the last command is **kept**
//!   across exit/enter (the old firmware's dangerous habit, which the driver must defuse);
//! * the motor law `τ = kp·(p_des − p) + kd·(v_des − v) + τ_ff`, clamped at the motor's peak torque, integrated
//!   with the plant through the one firmware law of [`crate::hardware::firmware`] (RK4, ≤ 1 ms
//!   substeps, the law re-evaluated at every stage); the largest |τ| applied is kept
//!   ([`VirtualMotor::peak_abs_torque_nm`]); replies are quantised by the real encoding and the
//!   position wraps every 65536 counts like the firmware's;
//! * an optional command watchdog: no frame for `timeout` in motor mode → kp, kd, τ_ff = 0;
//! * fault injection ([`FaultPlan`]): dropped, late, corrupted or wrong-id replies, silence,
//!   an error code.
//!
//! Time: [`Clocking::Lockstep`] advances the physics by a fixed `dt` after each command frame
//! (deterministic, for tests and the in-process bus); [`Clocking::RealTime`] advances by the
//! elapsed wall time (for `pendulum virtual-motor` on a (v)CAN interface).

use super::faults::{FaultPlan, every};
use super::protocol::{SpecialFrame, decode_command};
use super::reply::encode_reply;
use super::transport::{CanTransport, Frame};
use crate::actuator::{BusError, MotorCommand, MotorSpec};
use crate::hardware::firmware::Firmware;
use crate::plant::{PendulumParams, Scheme, State};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How the emulator's physics advance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Clocking {
    /// A fixed step after each command frame.
    Lockstep {
        /// Step, s.
        dt_s: f64,
    },
    /// The elapsed wall time between frames.
    RealTime,
}

/// The emulated motor with its pendulum.
#[derive(Debug, Clone)]
pub struct VirtualMotor {
    spec: MotorSpec,
    motor_id: u8,
    firmware: Firmware,
    x: State,
    zero_offset_rad: f64,
    motor_mode: bool,
    cmd: MotorCommand,
    frames: u64,
    faults: FaultPlan,
    held_back: Option<Frame>,
    watchdog: Option<Duration>,
    last_frame: Option<Instant>,
    peak_abs_torque_nm: f64,
}

impl VirtualMotor {
    /// A motor of variant `spec` with CAN id `motor_id` driving `plant` from state `x0`.
    /// The actuator saturates at the variant's peak torque (the plant's own limit is not used).
    pub fn new(spec: MotorSpec, motor_id: u8, plant: PendulumParams, x0: State) -> Self {
        Self {
            firmware: Firmware::new(plant, spec.peak_torque_nm, Scheme::Rk4),
            spec,
            motor_id,
            x: x0,
            zero_offset_rad: 0.0,
            motor_mode: false,
            cmd: MotorCommand::ZERO,
            frames: 0,
            faults: FaultPlan::default(),
            held_back: None,
            watchdog: None,
            last_frame: None,
            peak_abs_torque_nm: 0.0,
        }
    }

    /// Inject faults.
    pub fn with_faults(mut self, faults: FaultPlan) -> Self {
        self.faults = faults;
        self
    }

    /// Enable the command watchdog.
    pub fn with_watchdog(mut self, timeout: Duration) -> Self {
        self.watchdog = Some(timeout);
        self
    }

    /// Preload a stored command (as left by a previous session: the stale-command hazard).
    pub fn with_stored_command(mut self, cmd: MotorCommand) -> Self {
        self.cmd = cmd;
        self
    }

    /// The pendulum's true state (host frame, absolute angle).
    pub fn state(&self) -> State {
        self.x
    }

    /// True in motor mode.
    pub fn motor_mode(&self) -> bool {
        self.motor_mode
    }

    /// The stored command.
    pub fn stored_command(&self) -> MotorCommand {
        self.cmd
    }

    /// The variant it emulates.
    pub fn spec(&self) -> &MotorSpec {
        &self.spec
    }

    /// Frames received so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The largest |τ| the firmware applied at any integrator evaluation so far, N·m.
    pub fn peak_abs_torque_nm(&self) -> f64 {
        self.peak_abs_torque_nm
    }

    /// The torque the firmware applies at state `x`.
    fn motor_torque(&self, x: &State) -> f64 {
        let cmd = self.motor_mode.then_some(&self.cmd);
        self.firmware.torque_nm(cmd, x.theta_rad - self.zero_offset_rad, x.omega_rad_s)
    }

    /// Advance the physics by `dt_s` (RK4, ≤ 1 ms substeps; the motor law acts inside).
    pub fn advance(&mut self, dt_s: f64) {
        let cmd = self.motor_mode.then_some(&self.cmd);
        let a = self.firmware.advance(&self.x, cmd, self.zero_offset_rad, 0.0, dt_s, 1);
        self.x = a.x;
        self.peak_abs_torque_nm = self.peak_abs_torque_nm.max(a.peak_abs_torque_nm);
    }

    /// The reply to the current state (before a new command is applied).
    fn reply(&self) -> Frame {
        let p = self.x.theta_rad - self.zero_offset_rad;
        let tau = self.motor_torque(&self.x);
        let mut spec = self.spec.clone();
        let err = match self.faults.error_code_after {
            Some((n, code)) if self.frames >= n => {
                spec.reply_len = 8;
                code
            }
            _ => 0,
        };
        let (bytes, len) = encode_reply(self.motor_id, p, self.x.omega_rad_s, tau, 25.0, err, &spec);
        Frame::new(self.spec.reply_id.frame_id(self.motor_id), &bytes[..len])
    }

    /// Handle one received frame; the replies to send (0, 1 or 2 frames) go to `out`.
    pub fn handle(&mut self, frame: &Frame, out: &mut Vec<Frame>) {
        if u16::from(self.motor_id) != frame.id || frame.len != 8 {
            return;
        }
        self.frames += 1;
        let mut reply = self.reply();
        match SpecialFrame::parse(frame.payload()) {
            Some(SpecialFrame::EnterMotorMode) => self.motor_mode = true,
            Some(SpecialFrame::ExitMotorMode) => self.motor_mode = false,
            Some(SpecialFrame::SetZero) => {
                self.zero_offset_rad = self.x.theta_rad;
                reply = self.reply();
            }
            None if self.motor_mode => self.cmd = decode_command(&frame.data, &self.spec),
            None => {}
        }
        self.inject(reply, out);
    }

    fn inject(&mut self, mut reply: Frame, out: &mut Vec<Frame>) {
        let (f, n) = (&self.faults, self.frames);
        if f.silent(n) || every(f.drop_every, n) {
            return;
        }
        if every(f.corrupt_every, n) {
            reply.len = 3;
        }
        if every(f.wrong_id_every, n) {
            reply.data[0] = self.motor_id.wrapping_add(1);
        }
        if every(f.late_every, n) {
            self.held_back = Some(reply);
            return;
        }
        if let Some(late) = self.held_back.take() {
            out.push(late);
        }
        out.push(reply);
    }

    /// Apply the watchdog rule for a gap since the last frame.
    fn watchdog_check(&mut self, now: Instant) {
        if let (Some(limit), Some(last)) = (self.watchdog, self.last_frame)
            && self.motor_mode
            && now.duration_since(last) > limit
        {
            self.cmd = MotorCommand { kp: 0.0, kd: 0.0, torque_nm: 0.0, ..self.cmd };
        }
    }

    /// Serve a transport until `stop` is set or the bus closes.
    pub fn serve<T: CanTransport>(
        &mut self,
        bus: &mut T,
        clocking: Clocking,
        stop: &Arc<AtomicBool>,
    ) -> Result<(), BusError> {
        let mut out = Vec::with_capacity(2);
        let mut last = Instant::now();
        while !stop.load(Ordering::Relaxed) {
            let got = match bus.recv(Duration::from_millis(1)) {
                Err(BusError::Closed) => return Ok(()),
                other => other?,
            };
            let now = Instant::now();
            // the watchdog is the host going quiet in wall time, in either clocking
            self.watchdog_check(now);
            if clocking == Clocking::RealTime {
                self.advance(now.duration_since(last).as_secs_f64());
                last = now;
            }
            let Some(frame) = got else { continue };
            self.last_frame = Some(now);
            out.clear();
            self.handle(&frame, &mut out);
            for r in &out {
                bus.send(r)?;
            }
            if let Clocking::Lockstep { dt_s } = clocking
                && frame.id == u16::from(self.motor_id)
                && SpecialFrame::parse(frame.payload()).is_none()
            {
                self.advance(dt_s);
            }
        }
        Ok(())
    }
}
