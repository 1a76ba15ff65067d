//! The session runtime: the real-time control thread, its clocks, the arming state machine,
//! the safety envelope, the e-stop latch and telemetry.
//!
//! One named OS thread owns the period, the [`crate::actuator::Motor`] and the controller. Each tick:
//! e-stop latch → operator commands → exchange with the motor (the command computed last
//! tick) → limit checks → controller → torque clamp → telemetry. The same loop runs paced
//! ([`RealClock`], absolute deadlines) for sessions and unpaced ([`FastClock`], simulated
//! time) for tests and batch runs, with identical samples for identical inputs. See
//! `docs/safety.md` for the state machine, the trips and the exit paths.
//!
//! ```no_run
//! use pendulum::runtime::{Command, SessionBuilder, SessionConfig};
//! # fn demo(profile: &pendulum::config::Profile) -> Result<(), Box<dyn std::error::Error>> {
//! let cfg = SessionConfig::from_profile(profile);
//! let motor = Box::new(pendulum::hardware::sim_motor::SimMotor::from_profile(profile)?);
//! let controller = Box::new(pendulum::controllers::ZeroTorque);
//! let session = SessionBuilder::new(cfg)
//!     .fast()
//!     .at(0, Command::Arm)
//!     .at(1, Command::Start)
//!     .at(200, Command::Quit)
//!     .spawn(motor, controller)?;
//! let report = session.join()?;
//! assert!(report.motor_disabled);
//! # Ok(()) }
//! ```

mod apply;
pub mod clock;
mod command;
pub mod config;
pub mod credit;
pub mod estimate;
pub mod estop;
pub mod guard;
pub mod realtime;
pub mod safety;
pub mod session;
pub mod shadow;
pub mod tick;
pub mod timing;

pub use clock::{Clock, FastClock, RealClock, ScriptedClock, TickTiming};
pub use command::Command;
pub use config::SessionConfig;
pub use credit::{Credits, credit_clock};
pub use estop::EStopLatch;
pub use session::{RuntimeError, SessionBuilder, SessionHandle};
pub use tick::EVENT_CAPACITY;
