//! One tick of the control loop, owned by the control thread.
//!
//! ```text
//! e-stop latch → commands (scheduled, then queued) → exchange(command computed last tick)
//!   → overrun, limit and thermal checks → controller (Running only) or stop step
//!   → torque bound (shape) → next command → sample
//! ```
//! The reply to the command sent at tick k is the state at session time k·period (the motor
//! reports, then the command acts for one period). Outside `Running` the command is zero
//! torque; a missed reply also yields zero torque (stale input is never acted on). A trip
//! replaces the pending command with zero torque and starts the [`StopSequence`]. Every
//! command leaves through [`crate::actuator::TorqueEnvelope::shape`], against the last reply
//! and how many periods old it is, so the firmware's PD cannot push past the limit.

use super::clock::TickTiming;
use super::command::Command;
use super::config::SessionConfig;
use super::estop::EStopLatch;
use super::safety::{StopSequence, StopStep, ThermalEstimate, ThermalStatus, check_reply};
use crate::actuator::{HwError, Motor, MotorCommand, MotorState, command_from_output};
use crate::controllers::{ControlError, Controller, Measurement};
use crate::plant::{State, total_energy_j};
use crate::telemetry::{EventKind, Fault, SessionEvent, SessionState, Telemetry};
use std::collections::VecDeque;
use std::sync::mpsc::{Receiver, TryRecvError};

/// How many events a session keeps for its report (allocated when the session starts).
pub const EVENT_CAPACITY: usize = 4096;

/// Whether the loop goes on after a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
// A sample moves by value once per tick; boxing it would allocate in the loop, which never
// allocates.
#[allow(clippy::large_enum_variant)]
pub enum Flow {
    /// Keep ticking; here is the tick's sample.
    Continue(Telemetry),
    /// Leave the loop (Quit, closed channel, tick limit).
    Exit,
}

/// The loop's state: motor, controller, state machine, pending command.
pub struct Runner {
    pub(super) cfg: SessionConfig,
    pub(super) motor: Box<dyn Motor>,
    pub(super) controller: Box<dyn Controller>,
    pub(super) estop: EStopLatch,
    pub(super) rx: Receiver<Command>,
    pub(super) schedule: VecDeque<(u64, Command)>,
    pub(super) state: SessionState,
    pub(super) motor_enabled: bool,
    pub(super) pending: MotorCommand,
    pub(super) last_sent: Option<MotorCommand>,
    /// The last disable sequence was answered.
    pub(super) disable_confirmed: bool,
    /// The shadow model of the profile's pendulum.
    pub(super) shadow: super::shadow::Shadow,
    /// The command in force over the last period (`None`: the motor was not enabled).
    pub(super) in_force: Option<MotorCommand>,
    /// The predictive guard (`None`: `safety.guard_horizon_s` = 0).
    pub(super) guard: Option<super::guard::Guard>,
    /// The controllers' velocity estimate (`[estimation]`).
    pub(super) estimator: super::estimate::Estimator,
    /// Its latest value, rad/s.
    pub(super) vel_est_rad_s: f64,
    pub(super) stop: Option<StopSequence>,
    pub(super) thermal: ThermalEstimate,
    pub(super) disable_after_exchange: bool,
    pub(super) reset_controller: bool,
    pub(super) last: MotorState,
    pub(super) missed: u32,
    pub(super) overruns_in_row: u32,
    pub(super) tick: u64,
    pub(super) run_start_tick: u64,
    pub(super) events: Vec<SessionEvent>,
    pub(super) events_not_kept: u64,
    pub(super) trip_state: Option<(f64, f64)>,
    pub(super) quit: bool,
    /// The simulated motor's kick handle, when the motor is simulated.
    pub(super) perturber: Option<crate::hardware::sim_motor::Perturber>,
    /// Live event subscriber (the console's log); full queue → the event is only kept locally.
    pub(super) event_tx: Option<std::sync::mpsc::SyncSender<SessionEvent>>,
}

impl Runner {
    /// A runner in `Disarmed` with the motor disabled.
    pub fn new(
        cfg: SessionConfig,
        motor: Box<dyn Motor>,
        controller: Box<dyn Controller>,
        estop: EStopLatch,
        rx: Receiver<Command>,
        mut schedule: Vec<(u64, Command)>,
    ) -> Self {
        schedule.sort_by_key(|(tick, _)| *tick);
        Self {
            cfg,
            motor,
            controller,
            estop,
            rx,
            schedule: schedule.into(),
            state: SessionState::Disarmed,
            motor_enabled: false,
            pending: MotorCommand::ZERO,
            last_sent: None,
            stop: None,
            thermal: ThermalEstimate::new(&cfg.limits, cfg.period_s),
            disable_after_exchange: false,
            reset_controller: false,
            last: MotorState::default(),
            missed: 0,
            disable_confirmed: true,
            shadow: super::shadow::Shadow::new(
                cfg.params,
                cfg.peak_torque_nm,
                cfg.period_s,
                cfg.limits.shadow_window_s,
                cfg.limits.shadow_warn_rad,
            ),
            in_force: None,
            estimator: super::estimate::Estimator::new(cfg.estimation, cfg.params, cfg.peak_torque_nm, cfg.period_s),
            vel_est_rad_s: 0.0,
            guard: super::guard::Guard::new(
                cfg.params,
                cfg.peak_torque_nm,
                cfg.period_s,
                cfg.limits.guard_horizon_s,
                cfg.limits.max_velocity_rad_s,
                cfg.limits.max_position_rad,
            ),
            overruns_in_row: 0,
            tick: 0,
            run_start_tick: 0,
            events: Vec::with_capacity(EVENT_CAPACITY),
            events_not_kept: 0,
            trip_state: None,
            quit: false,
            perturber: None,
            event_tx: None,
        }
    }

    /// Session time of tick `k`, s.
    pub(super) fn time_of(&self, k: u64) -> f64 {
        k as f64 * self.cfg.period_s
    }

    pub(super) fn log(&mut self, kind: EventKind) {
        let event = SessionEvent { tick: self.tick, time_s: self.time_of(self.tick), kind };
        if let Some(tx) = &self.event_tx {
            let _ = tx.try_send(event.clone());
        }
        // Allocated once: a session that logs more keeps the first events and counts the rest
        // (the live subscriber above still sees every one).
        if self.events.len() < EVENT_CAPACITY {
            self.events.push(event);
        } else {
            self.events_not_kept += 1;
        }
    }

    /// Run one tick.
    pub fn tick(&mut self, timing: &TickTiming) -> Flow {
        if self.estop.is_tripped() && self.state.fault().is_none() {
            self.trip(self.estop.cause());
        }
        self.apply_commands();
        if self.quit || self.cfg.max_ticks.is_some_and(|n| self.tick >= n) {
            return Flow::Exit;
        }
        let was_enabled = self.motor_enabled;
        let reply = self.exchange();
        let measured = reply.map(|m| State::new(m.pos_rad, m.vel_rad_s));
        if let Some(rms) = self.shadow.update(measured.as_ref(), self.in_force.as_ref()) {
            self.log(EventKind::ShadowWarning(rms, self.cfg.limits.shadow_warn_rad));
        }
        self.vel_est_rad_s = self.estimator.update(measured.as_ref(), self.in_force.as_ref());
        self.in_force = if was_enabled { self.last_sent } else { None };
        if self.disable_after_exchange {
            self.disable_after_exchange = false;
            self.disable_motor();
        }
        self.check_overrun(timing);
        if let Some(f) = reply.filter(|_| self.motor_enabled).and_then(|m| check_reply(&self.cfg.limits, &m)) {
            self.trip(f);
        }
        self.check_thermal(reply.as_ref());
        let next = self.next_command(reply.is_some());
        self.pending = self.cfg.envelope.shape(&next, self.last.pos_rad, self.last.vel_rad_s, self.missed);
        self.check_prediction(reply.is_some());
        let sample = self.sample(timing);
        self.tick += 1;
        Flow::Continue(sample)
    }

    /// Drain the schedule (entries due by this tick), then the queue.
    fn apply_commands(&mut self) {
        while self.schedule.front().is_some_and(|(t, _)| *t <= self.tick) {
            if let Some((_, cmd)) = self.schedule.pop_front() {
                self.apply(cmd);
            }
        }
        loop {
            match self.rx.try_recv() {
                Ok(cmd) => self.apply(cmd),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    // Every handle is gone: nobody can stop the session any more.
                    if self.schedule.is_empty() {
                        self.quit = true;
                    }
                    break;
                }
            }
        }
    }

    /// Exchange the pending command; `None` when no usable reply came back.
    fn exchange(&mut self) -> Option<MotorState> {
        let cmd = self.pending;
        self.last_sent = Some(cmd);
        match self.motor.exchange(&cmd) {
            Ok(m) => {
                self.missed = 0;
                self.last = m;
                Some(m)
            }
            Err(HwError::MotorFault(code)) => {
                self.last.error_code = Some(code); // the reply's other fields are not trusted
                self.trip(Fault::MotorError(code));
                None
            }
            Err(_) => {
                self.missed = self.missed.saturating_add(1);
                if self.motor_enabled && self.missed >= self.cfg.limits.max_missed_replies {
                    self.trip(Fault::MissedReplies);
                }
                None
            }
        }
    }

    /// The thermal estimate takes the torque the motor reports (the command when no reply).
    fn check_thermal(&mut self, reply: Option<&MotorState>) {
        let torque_nm = reply.map_or(self.last_sent.map_or(0.0, |c| c.torque_nm), |m| m.torque_nm);
        match self.thermal.update(if self.motor_enabled { torque_nm } else { 0.0 }) {
            ThermalStatus::Ok => {}
            ThermalStatus::Warning(rms) => self.log(EventKind::ThermalWarning(rms)),
            ThermalStatus::Trip(_) if self.motor_enabled => self.trip(Fault::Thermal),
            ThermalStatus::Trip(_) => {}
        }
    }

    fn check_overrun(&mut self, timing: &TickTiming) {
        if !timing.overrun {
            self.overruns_in_row = 0;
            return;
        }
        self.overruns_in_row = self.overruns_in_row.saturating_add(1);
        if self.motor_enabled && self.overruns_in_row > self.cfg.limits.max_overruns {
            self.trip(Fault::Overrun);
        }
    }

    /// Latch `fault` (the first cause wins), zero the pending command, start the stop.
    pub(super) fn trip(&mut self, fault: Fault) {
        if self.state.fault().is_some() {
            return;
        }
        self.state = match fault {
            Fault::EStop | Fault::Signal(_) => SessionState::EStop(fault),
            other => SessionState::Fault(other),
        };
        self.log(EventKind::Trip(fault));
        self.trip_state = Some((self.last.pos_rad, self.last.vel_rad_s));
        let l = &self.cfg.limits;
        let bound = match fault {
            Fault::VelocityLimit => format!("|θ̇| ≤ {} rad/s", l.max_velocity_rad_s),
            Fault::PositionLimit => format!("|θ| ≤ {:.4} rad", l.max_position_rad),
            Fault::MissedReplies => format!("< {} missed replies in a row", l.max_missed_replies),
            Fault::Overrun => format!("< {} overruns in a row", l.max_overruns),
            Fault::Thermal => format!("RMS torque ≤ {} N·m over {} s", l.rms_torque_limit_nm, l.rms_window_s),
            Fault::MotorError(code) => format!("error code 0 (got {code})"),
            other => other.to_string(),
        };
        self.log(EventKind::TripState(self.last.pos_rad, self.last.vel_rad_s, bound));
        self.pending = MotorCommand::ZERO;
        self.disable_after_exchange = false;
        self.stop = self.motor_enabled.then(|| StopSequence::new(&self.cfg.limits, self.cfg.period_s));
    }

    /// The command for the next tick.
    fn next_command(&mut self, have_reply: bool) -> MotorCommand {
        if self.state.is_running() && have_reply {
            let cmd = self.run_controller();
            if self.state.is_running() {
                return cmd;
            }
        }
        match self.stop.as_mut().map(StopSequence::next_step) {
            Some(StopStep::Send(cmd)) => cmd,
            Some(StopStep::Disable) => {
                self.stop = None;
                self.disable_motor();
                MotorCommand::ZERO
            }
            None => MotorCommand::ZERO,
        }
    }

    fn run_controller(&mut self) -> MotorCommand {
        // the controllers see the estimated velocity (`[estimation]`; `raw` is the reply's)
        let x = State::new(self.last.pos_rad, self.vel_est_rad_s);
        if self.reset_controller {
            self.reset_controller = false;
            self.run_start_tick = self.tick;
            self.controller.reset(&x);
        }
        let m = Measurement {
            pos_rad: x.theta_rad,
            vel_rad_s: x.omega_rad_s,
            torque_nm: self.last.torque_nm,
            time_s: self.time_of(self.tick - self.run_start_tick),
        };
        let result = match self.controller.control(&m) {
            Ok(out) => command_from_output(out.pos_rad, out.vel_rad_s, out.torque_nm, &self.cfg.gains)
                .map_err(|_| Fault::ControllerNonFinite),
            Err(ControlError::NonFinite { .. }) => Err(Fault::ControllerNonFinite),
            Err(e) => {
                // the reason (e.g. which gamepad was lost) goes into the event log
                self.log(EventKind::ControllerFailed(e.to_string()));
                Err(Fault::ControllerError)
            }
        };
        result.unwrap_or_else(|fault| {
            self.trip(fault);
            MotorCommand::ZERO
        })
    }

    pub(super) fn disable_motor(&mut self) {
        self.disable_confirmed = match self.motor.disable() {
            Ok(()) => true,
            Err(e) => {
                self.log(EventKind::MotorCallFailed(e.to_string()));
                false
            }
        };
        if self.motor_enabled {
            self.motor_enabled = false;
            self.log(EventKind::MotorDisabled);
        }
    }

    /// The sample after the shutdown (zero torque sent, motor disabled): the last row of every
    /// recording, so the stop is recorded however the session ended.
    pub(super) fn final_sample(&self) -> Telemetry {
        Telemetry { motor_enabled: self.motor_enabled, ..self.sample(&TickTiming::default()) }
    }

    fn sample(&self, timing: &TickTiming) -> Telemetry {
        let m = &self.last;
        let c = &self.pending;
        Telemetry {
            tick: self.tick,
            time_s: self.time_of(self.tick),
            pos_rad: m.pos_rad,
            vel_rad_s: m.vel_rad_s,
            torque_nm: m.torque_nm,
            des_pos_rad: c.pos_rad,
            des_vel_rad_s: c.vel_rad_s,
            des_torque_nm: c.torque_nm,
            kp: c.kp,
            kd: c.kd,
            energy_j: total_energy_j(&self.cfg.params, &State::new(m.pos_rad, m.vel_rad_s)),
            controller: self.controller.active(),
            state: self.state,
            motor_enabled: self.motor_enabled,
            missed_replies: self.missed,
            period_error_s: timing.lateness_s,
            compute_s: 0.0,
            round_trip_s: m.round_trip_s,
            link: self.motor.link_stats(),
            temperature_c: m.temperature_c,
            motor_error_code: m.error_code,
            vel_est_rad_s: self.vel_est_rad_s,
            shadow_residual_rad: self.shadow.residual_rad(),
            shadow_rms_rad: self.shadow.rms_rad(),
        }
    }

    /// The predictive guard on the command about to be sent (running, with a fresh reply).
    fn check_prediction(&mut self, have_reply: bool) {
        if !(have_reply && self.state.is_running() && self.motor_enabled) {
            return;
        }
        let x = State::new(self.last.pos_rad, self.last.vel_rad_s);
        if let Some(p) = self.guard.as_ref().and_then(|g| g.check(&x, &self.pending)) {
            self.trip(Fault::PredictedLimit);
            let l = self.cfg.limits;
            self.log(EventKind::TripState(
                p.state.theta_rad,
                p.state.omega_rad_s,
                format!(
                    "predicted {:.3} s ahead: |θ̇| ≤ {} rad/s, |θ| ≤ {:.4} rad",
                    p.ahead_s, l.max_velocity_rad_s, l.max_position_rad
                ),
            ));
            // the trip replaced the command with zero and started the stop sequence
            let next = self.next_command(true);
            self.pending = self.cfg.envelope.shape(&next, self.last.pos_rad, self.last.vel_rad_s, self.missed);
        }
    }

    /// After a panic inside a tick: latch `Panic` and count the tick.
    pub fn on_panic(&mut self) {
        self.trip(Fault::Panic);
        self.tick += 1;
    }

    /// Every exit path: zero torque to an enabled motor, then disable (always).
    pub fn shutdown(&mut self) {
        if self.motor_enabled {
            self.last_sent = Some(MotorCommand::ZERO);
            if let Err(e) = self.motor.exchange(&MotorCommand::ZERO) {
                self.log(EventKind::MotorCallFailed(e.to_string()));
            }
        }
        self.disable_motor();
    }
}
