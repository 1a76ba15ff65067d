//! The operator's commands to the control thread (applied in [`super::apply`]).

use crate::controllers::Controller;
use std::fmt;

/// An operator command to the control thread.
pub enum Command {
    /// Disarmed → Armed: enable the motor (zero torque).
    Arm,
    /// Armed/Stopped → Running: reset the controller at the measured state and let it act.
    Start,
    /// Running → Stopped: zero torque, motor stays enabled.
    Stop,
    /// Armed/Running/Stopped → Disarmed: zero torque, then disable.
    Disarm,
    /// Trip the e-stop (same as [`super::SessionHandle::estop`], but through the queue).
    EStop,
    /// Fault/EStop → Disarmed, only with the motor disabled and the pendulum at rest.
    Reset,
    /// Replace the controller between two ticks; `String` is the name recorded in the log.
    SwitchController(Box<dyn Controller>, String),
    /// Simulated motor only: an external torque, N·m, for a duration, s.
    Perturb(f64, f64),
    /// Disarmed (or latched) with the motor disabled and the pendulum at rest: subtract whole
    /// turns from the reported angle (the pose is unchanged).
    Unwind,
    /// Disarmed (or latched) with the motor disabled and the pendulum at rest: set the
    /// encoder zero here (CAN backends).
    Zero,
    /// End the session: zero torque, disable, exit the thread.
    Quit,
}

impl Command {
    /// Short name for the event log.
    pub fn name(&self) -> &'static str {
        match self {
            Command::Arm => "arm",
            Command::Start => "start",
            Command::Stop => "stop",
            Command::Disarm => "disarm",
            Command::EStop => "estop",
            Command::Reset => "reset",
            Command::SwitchController(..) => "switch_controller",
            Command::Perturb(..) => "perturb",
            Command::Unwind => "unwind",
            Command::Zero => "zero",
            Command::Quit => "quit",
        }
    }
}

impl fmt::Debug for Command {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Command::SwitchController(_, name) => write!(f, "SwitchController({name})"),
            Command::Perturb(t, d) => write!(f, "Perturb({t} N·m, {d} s)"),
            other => f.write_str(other.name()),
        }
    }
}
