//! Operator commands applied at the start of a tick (so each is atomic within one tick).
//!
//! Transitions: Arm (Disarmed → Armed, enables the motor), Start (Armed/Stopped → Running,
//! the controller is reset at the first measured state), Stop (Running → Stopped, zero
//! torque), Disarm (Armed/Running/Stopped → Disarmed: one zero command, then disable),
//! Reset (Fault/EStop → Disarmed, only once the stop sequence has disabled the motor and
//! |θ̇| is below `rest_velocity_rad_s`; also clears the e-stop latch). Anything else in a
//! latched state is refused and logged.

use super::command::Command;
use super::tick::Runner;
use crate::actuator::MotorCommand;
use crate::plant::State;
use crate::telemetry::{EventKind, Fault, SessionState};

impl Runner {
    /// Apply one command in the current state.
    pub(super) fn apply(&mut self, cmd: Command) {
        let name = cmd.name();
        let outcome = match cmd {
            Command::Arm => self.arm(),
            Command::Start => self.start(),
            Command::Stop => self.stop_running(),
            Command::Disarm => self.disarm(),
            Command::EStop => {
                self.trip(Fault::EStop);
                Ok(())
            }
            Command::Reset => self.reset(),
            Command::SwitchController(c, label) => {
                self.controller = c;
                self.controller.set_goal(&State::UPRIGHT);
                if self.state.is_running() {
                    self.reset_controller = true;
                }
                self.log(EventKind::Switched(label));
                Ok(())
            }
            Command::Perturb(torque_nm, duration_s) => match &self.perturber {
                Some(p) => {
                    p.kick(torque_nm, duration_s);
                    Ok(())
                }
                None => Err("the motor cannot be perturbed"),
            },
            Command::Unwind => self.unwind(),
            Command::Zero => self.zero(),
            Command::Quit => {
                self.quit = true;
                Ok(())
            }
        };
        match outcome {
            Ok(()) => self.log(EventKind::Accepted(name)),
            Err(why) => self.log(EventKind::Refused(name, why)),
        }
    }

    fn arm(&mut self) -> Result<(), &'static str> {
        if self.state != SessionState::Disarmed {
            return Err("arm needs the disarmed state");
        }
        match self.motor.enable() {
            Ok(()) => {
                self.motor_enabled = true;
                self.state = SessionState::Armed;
                self.pending = MotorCommand::ZERO;
                self.missed = 0;
                self.log(EventKind::MotorEnabled);
                Ok(())
            }
            Err(e) => {
                self.log(EventKind::MotorCallFailed(e.to_string()));
                Err("the motor did not enable")
            }
        }
    }

    fn start(&mut self) -> Result<(), &'static str> {
        match self.state {
            SessionState::Armed | SessionState::Stopped => {
                self.state = SessionState::Running;
                self.reset_controller = true;
                Ok(())
            }
            _ => Err("start needs the armed or stopped state"),
        }
    }

    fn stop_running(&mut self) -> Result<(), &'static str> {
        if !self.state.is_running() {
            return Err("stop needs the running state");
        }
        self.state = SessionState::Stopped;
        self.pending = MotorCommand::ZERO;
        Ok(())
    }

    fn disarm(&mut self) -> Result<(), &'static str> {
        match self.state {
            SessionState::Armed | SessionState::Running | SessionState::Stopped => {
                self.state = SessionState::Disarmed;
                self.pending = MotorCommand::ZERO;
                self.disable_after_exchange = true;
                Ok(())
            }
            _ => Err("disarm needs the armed, running or stopped state"),
        }
    }

    /// Unwind and zero need the motor disabled (disarmed or latched) and the pendulum at rest.
    fn still_and_disabled(&self) -> Result<(), &'static str> {
        if self.motor_enabled || self.stop.is_some() || self.state.is_running() {
            return Err("the motor is enabled (disarm first)");
        }
        // NaN velocity is not at rest either
        let at_rest = self.last.vel_rad_s.abs() < self.cfg.rest_velocity_rad_s;
        if !at_rest {
            return Err("the pendulum is not at rest");
        }
        Ok(())
    }

    fn unwind(&mut self) -> Result<(), &'static str> {
        self.still_and_disabled()?;
        let before = self.last.pos_rad;
        match self.motor.unwind() {
            Ok(0) => Err("nothing to unwind (within ±π of zero)"),
            Ok(turns) => {
                self.last.pos_rad -= turns as f64 * std::f64::consts::TAU;
                self.log(EventKind::Unwound(turns, before, self.last.pos_rad));
                Ok(())
            }
            Err(e) => {
                self.log(EventKind::MotorCallFailed(e.to_string()));
                Err("the motor refused to unwind")
            }
        }
    }

    fn zero(&mut self) -> Result<(), &'static str> {
        self.still_and_disabled()?;
        let before = self.last.pos_rad;
        match self.motor.set_zero() {
            Ok(()) => {
                self.last.pos_rad = 0.0;
                self.log(EventKind::Zeroed(before));
                Ok(())
            }
            Err(e) => {
                self.log(EventKind::MotorCallFailed(e.to_string()));
                Err("the motor refused to zero")
            }
        }
    }

    fn reset(&mut self) -> Result<(), &'static str> {
        if self.state.fault().is_none() {
            return Err("nothing to reset");
        }
        if self.motor_enabled || self.stop.is_some() {
            return Err("the stop sequence is still running");
        }
        // NaN velocity is not at rest either.
        let at_rest = self.last.vel_rad_s.abs() < self.cfg.rest_velocity_rad_s;
        if !at_rest {
            return Err("the pendulum is not at rest");
        }
        self.estop.clear();
        self.state = SessionState::Disarmed;
        self.pending = MotorCommand::ZERO;
        self.missed = 0;
        self.overruns_in_row = 0;
        Ok(())
    }
}
