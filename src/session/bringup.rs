//! Bring-up of the profile's motor outside a session: one handle over the three backends
//! that the `motor` tools and `preflight` drive, with the safe sequences of the driver and
//! one promise — **no tool leaves the motor enabled**: every operation that enables it
//! disables it on every path (error, interrupt, and [`Drop`] on a panic), and
//! [`BringUpMotor::close`] reports what the motor (or, on the virtual backend, the emulator
//! itself) says afterwards.
//!
//! * `read` — the state without entering motor mode (the MIT firmware answers any frame;
//!   outside motor mode it ignores the command): id, position, velocity, torque, and the
//!   temperature and error code where the variant's 8-byte reply carries them.
//! * `hold` — enable (zero command, enter, zero command), zero-torque exchanges for a time,
//!   then disable (zero command, exit).
//! * `zero` — refuse while |θ̇| is above a threshold, set the zero, verify |θ| < 0.5°.
//! * `profile_link` — the reference's performance profiler: N zero-torque exchanges as fast
//!   as the link allows; rate, round-trip p50/p99/max, missed replies.

use super::motor::{EmulatorEnd, SessionError, emulator_end, open_virtual_motor};
use crate::actuator::{HwError, LinkStats, Motor, MotorCommand, MotorSpec, MotorState};
use crate::config::{MotorBackend, Profile};
use crate::hardware::backend::open_can_motor;
use crate::hardware::driver::CanMotor;
use crate::hardware::sim_motor::{Perturber, SimMotor};
use crate::hardware::socketcan_bus::SocketCanBus;
use crate::hardware::virtual_bus::VirtualBusEnd;
use crate::hardware::virtual_motor::VirtualMotor;
use crate::plant::State;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

enum Link {
    Can(CanMotor<SocketCanBus>),
    Virtual(CanMotor<VirtualBusEnd>, JoinHandle<VirtualMotor>),
    Sim(SimMotor, Perturber),
}

/// The profile's motor for the bring-up tools.
pub struct BringUpMotor {
    link: Option<Link>,
    backend: MotorBackend,
    spec: MotorSpec,
    can_id: u8,
    enabled: bool,
}

/// What is known of the motor after the tool closed it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Closed {
    /// The disable sequence was answered (the driver's view).
    pub disabled: bool,
    /// The emulator's own account (virtual backend only).
    pub emulator: Option<EmulatorEnd>,
    /// The link counters.
    pub link: LinkStats,
}

/// What `hold` saw.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct HoldReport {
    /// Zero-torque exchanges answered.
    pub exchanges: u64,
    /// Exchanges without a reply.
    pub missed: u64,
    /// Stopped early by a signal.
    pub interrupted: bool,
    /// The last reply.
    pub last: Option<MotorState>,
}

/// What `profile_link` measured.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct LinkProfile {
    /// Exchanges sent.
    pub exchanges: u64,
    /// Of which unanswered.
    pub missed: u64,
    /// Answered exchanges per second of wall time.
    pub rate_hz: f64,
    /// Round trip, s.
    pub round_trip_p50_s: f64,
    /// Round trip, s.
    pub round_trip_p99_s: f64,
    /// Round trip, s.
    pub round_trip_max_s: f64,
    /// Stopped early by a signal.
    pub interrupted: bool,
}

/// The |θ̇| above which `zero` refuses, rad/s.
pub const ZERO_MAX_VELOCITY_RAD_S: f64 = 0.05;
/// How far from a whole turn `unwind` may find the pendulum, rad.
pub const UNWIND_MAX_OFFSET_RAD: f64 = 0.05;
/// Reads (10 ms apart) that must all be at rest before `zero`.
pub const ZERO_REST_READS: usize = 5;
/// The spread of those reads' positions accepted, rad.
pub const ZERO_MAX_SPREAD_RAD: f64 = 0.005;

impl BringUpMotor {
    /// Open the profile's motor on `backend` (from [`super::choose_backend`]); a simulated or
    /// virtual pendulum starts at `x0` (the profile's `sim.x0` when `None`).
    pub fn open(profile: &Profile, backend: MotorBackend, x0: Option<State>) -> Result<Self, SessionError> {
        let mut spec =
            profile.motor_spec().ok_or_else(|| SessionError::UnknownModel(profile.motor.model.clone()))?.clone();
        spec.axis_direction = profile.motor.direction;
        let x0 = x0.unwrap_or(profile.sim.x0);
        let link = match backend {
            MotorBackend::Can => Link::Can(open_can_motor(profile).map_err(|source| SessionError::Bus {
                source,
                can_id: profile.motor.can_id,
                interface: profile.motor.interface.clone(),
            })?),
            MotorBackend::Virtual => {
                let (m, emulator) = open_virtual_motor(profile, x0)?;
                Link::Virtual(m, emulator)
            }
            MotorBackend::Sim => {
                let sim = SimMotor::from_profile(profile)?.with_state(x0);
                let kick = sim.perturber();
                Link::Sim(sim, kick)
            }
        };
        Ok(Self { link: Some(link), backend, spec, can_id: profile.motor.can_id, enabled: false })
    }

    /// The backend.
    pub fn backend(&self) -> MotorBackend {
        self.backend
    }

    /// The motor variant (with the profile's axis direction).
    pub fn spec(&self) -> &MotorSpec {
        &self.spec
    }

    /// The motor's CAN id.
    pub fn can_id(&self) -> u8 {
        self.can_id
    }

    fn motor(&mut self) -> &mut dyn Motor {
        match self.link.as_mut().expect("open until closed") {
            Link::Can(m) => m,
            Link::Virtual(m, _) => m,
            Link::Sim(m, _) => m,
        }
    }

    /// The link counters so far.
    pub fn link_stats(&mut self) -> LinkStats {
        self.motor().link_stats()
    }

    /// The motor's state without entering motor mode (the simulated motor has no such read:
    /// it is enabled for one zero exchange and disabled again).
    pub fn read(&mut self) -> Result<MotorState, HwError> {
        match self.link.as_mut().expect("open until closed") {
            Link::Can(m) => m.read(),
            Link::Virtual(m, _) => m.read(),
            Link::Sim(m, _) => {
                let r = m.enable().and_then(|()| m.exchange(&MotorCommand::ZERO));
                let d = m.disable();
                let s = r?;
                d?;
                Ok(s)
            }
        }
    }

    /// Enter motor mode with the driver's safe sequence.
    pub fn enable(&mut self) -> Result<(), HwError> {
        self.enabled = true; // a failed enable may have half-entered: disable on every path
        self.motor().enable()
    }

    /// One exchange (motor enabled).
    pub fn exchange(&mut self, cmd: &MotorCommand) -> Result<MotorState, HwError> {
        self.motor().exchange(cmd)
    }

    /// The disable sequence (zero command, exit motor mode); idempotent.
    pub fn disable(&mut self) -> Result<(), HwError> {
        let r = self.motor().disable();
        if r.is_ok() {
            self.enabled = false;
        }
        r
    }

    /// Enable, exchange zero torque every `period_s` for `hold_s` (or until `stop`), calling
    /// `on_reply` with each reply, then disable — on every path.
    pub fn hold(
        &mut self,
        hold_s: f64,
        period_s: f64,
        stop: &AtomicBool,
        on_reply: &mut dyn FnMut(&MotorState),
    ) -> Result<HoldReport, HwError> {
        let result = self.enable().and_then(|()| {
            let mut report = HoldReport::default();
            let start = Instant::now();
            let mut next = start;
            while start.elapsed().as_secs_f64() < hold_s {
                if stop.load(Ordering::Relaxed) {
                    report.interrupted = true;
                    break;
                }
                match self.exchange(&MotorCommand::ZERO) {
                    Ok(s) => {
                        report.exchanges += 1;
                        report.last = Some(s);
                        on_reply(&s);
                    }
                    Err(HwError::NoReply) => report.missed += 1,
                    Err(e) => return Err(e),
                }
                next += Duration::from_secs_f64(period_s);
                std::thread::sleep(next.saturating_duration_since(Instant::now()));
            }
            Ok(report)
        });
        // an unanswered disable is reported by `close` (which tries again), not here: the
        // hold's replies stay the result
        let _ = self.disable();
        result
    }

    /// Set the encoder zero at the current pose, refusing while the pendulum moves; returns
    /// the position read after zeroing.
    pub fn zero(&mut self) -> Result<MotorState, HwError> {
        // at rest means still over a while, not one reading at a turning point of a swing
        let mut reads = Vec::with_capacity(ZERO_REST_READS);
        for i in 0..ZERO_REST_READS {
            if i > 0 {
                std::thread::sleep(Duration::from_millis(10));
            }
            reads.push(self.read()?);
        }
        let vmax = reads.iter().fold(0.0_f64, |m, s| m.max(s.vel_rad_s.abs()));
        let (lo, hi) =
            reads.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| (l.min(s.pos_rad), h.max(s.pos_rad)));
        if vmax > ZERO_MAX_VELOCITY_RAD_S || hi - lo > ZERO_MAX_SPREAD_RAD {
            return Err(HwError::Refused(format!(
                "refusing to zero while the pendulum moves: over {ZERO_REST_READS} reads max |θ̇| = {vmax:.3} rad/s, θ \
                 spread {:.4} rad (accepted: ≤ {ZERO_MAX_VELOCITY_RAD_S} rad/s and ≤ {ZERO_MAX_SPREAD_RAD} rad; wait \
                 until it hangs still)",
                hi - lo
            )));
        }
        match self.link.as_mut().expect("open until closed") {
            Link::Can(m) => m.set_zero()?,
            Link::Virtual(m, _) => m.set_zero()?,
            Link::Sim(..) => {
                return Err(HwError::Refused(
                    "the simulated motor has no encoder to zero (use a can or virtual profile)".into(),
                ));
            }
        }
        let after = self.read()?;
        if after.vel_rad_s.abs() > ZERO_MAX_VELOCITY_RAD_S {
            return Err(HwError::Refused(format!(
                "the zero was set, but the pendulum moved meanwhile (|θ̇| = {:.3} rad/s): zero it again at rest",
                after.vel_rad_s.abs()
            )));
        }
        Ok(after)
    }

    /// Unwind for good, from a fresh process: the driver's turn count lives only as long as
    /// the process, so a lasting unwind is a zero set at a rest that lies whole turns from the
    /// current zero (|θ − 2πk| ≤ 0.05 rad, k ≠ 0). Refused while moving, off a whole turn
    /// (`zero` is the tool for that), within ±π of zero, and on the simulated motor.
    /// Returns the turns taken off and the state after.
    pub fn unwind(&mut self) -> Result<(i64, MotorState), HwError> {
        let before = self.read()?;
        let turns = (before.pos_rad / std::f64::consts::TAU).round() as i64;
        if turns == 0 {
            return Err(HwError::Refused(format!(
                "nothing to unwind: θ = {:+.4} rad is within ±π of zero",
                before.pos_rad
            )));
        }
        let off = before.pos_rad - turns as f64 * std::f64::consts::TAU;
        if off.abs() > UNWIND_MAX_OFFSET_RAD {
            return Err(HwError::Refused(format!(
                "θ = {:+.4} rad is {off:+.4} rad from {turns} whole turn(s) (accepted: within ±{UNWIND_MAX_OFFSET_RAD} \
                 rad; `pendulum motor zero` sets the zero at any rest)",
                before.pos_rad
            )));
        }
        if matches!(self.link, Some(Link::Sim(..))) {
            return Err(HwError::Refused(
                "the simulated motor has no encoder to re-zero (its turns end with the process)".into(),
            ));
        }
        let after = self.zero()?;
        Ok((turns, after))
    }

    /// `n` zero-torque exchanges as fast as the link allows (enabled for the run, disabled
    /// afterwards on every path).
    pub fn profile_link(&mut self, n: u64, stop: &AtomicBool) -> Result<LinkProfile, HwError> {
        let result = self.enable().and_then(|()| {
            let mut rtt = Vec::with_capacity(n.min(1 << 24) as usize);
            let mut p = LinkProfile::default();
            let start = Instant::now();
            for _ in 0..n {
                if stop.load(Ordering::Relaxed) {
                    p.interrupted = true;
                    break;
                }
                p.exchanges += 1;
                match self.exchange(&MotorCommand::ZERO) {
                    Ok(s) => rtt.push(s.round_trip_s),
                    Err(HwError::NoReply) => p.missed += 1,
                    Err(e) => return Err(e),
                }
            }
            let wall_s = start.elapsed().as_secs_f64();
            rtt.sort_by(f64::total_cmp);
            let q = |f: f64| rtt.get(((rtt.len() as f64 - 1.0) * f).round() as usize).copied().unwrap_or(f64::NAN);
            p.rate_hz = if wall_s > 0.0 { rtt.len() as f64 / wall_s } else { f64::NAN };
            (p.round_trip_p50_s, p.round_trip_p99_s) = (q(0.5), q(0.99));
            p.round_trip_max_s = rtt.last().copied().unwrap_or(f64::NAN);
            Ok(p)
        });
        let _ = self.disable(); // as in `hold`: `close` reports an unanswered disable
        result
    }

    /// Disable (again: idempotent), release the bus and report what is known afterwards.
    pub fn close(mut self) -> Closed {
        let disabled = self.disable().is_ok();
        let link = self.link_stats();
        let mut closed = Closed { disabled, emulator: None, link };
        if let Some(Link::Virtual(driver, emulator)) = self.link.take() {
            drop(driver); // closes the bus: the emulator returns
            closed.emulator = emulator_end(emulator);
        }
        closed
    }

    /// Hand the motor to a session (after the pre-flight checks).
    pub fn into_opened(mut self) -> super::OpenedMotor {
        let backend = self.backend;
        match self.link.take().expect("open until closed") {
            Link::Can(m) => super::OpenedMotor { motor: Box::new(m), perturber: None, backend, emulator: None },
            Link::Virtual(m, e) => {
                super::OpenedMotor { motor: Box::new(m), perturber: None, backend, emulator: Some(e) }
            }
            Link::Sim(m, k) => super::OpenedMotor { motor: Box::new(m), perturber: Some(k), backend, emulator: None },
        }
    }
}

impl Drop for BringUpMotor {
    fn drop(&mut self) {
        if self.enabled && self.link.is_some() {
            let _ = self.motor().disable();
        }
    }
}
