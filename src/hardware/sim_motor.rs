//! The simulated pendulum behind the motor contract (`crate::actuator::Motor`).
//!
//! Each exchange is one loop period: the motor replies with its current state (optionally
//! quantised like the CAN reply and delayed by `reply_delay_ticks` periods), then applies the
//! firmware's MIT law for the period ([`super::firmware`]: re-evaluated at every integrator
//! stage, substeps of at most 1 ms and at least the profile's `substeps`, clamped only at the
//! variant's peak torque — the plant's own torque limit is *not* applied, so a dry run shows what
//! the motor would really do). Outside motor mode commands are ignored (τ = 0), as the
//! firmware does. Every command and enable/disable lands in a shared [`MotorLog`], with the
//! largest |τ| applied; a [`FaultPlan`] (the emulator's) loses replies or reports an error
//! code.

use super::faults::FaultPlan;
use super::firmware::Firmware;
use crate::actuator::{HwError, Motor, MotorCommand, MotorSpec, MotorState};
use crate::config::Profile;
use crate::hardware::quantize_reply;
use crate::plant::State;
use std::collections::VecDeque;
use std::sync::{Arc, Mutex, PoisonError};

/// One thing the simulated motor saw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotorEvent {
    /// `enable()`.
    Enable,
    /// A command, and whether it was applied (motor enabled).
    Command {
        /// The command.
        cmd: MotorCommand,
        /// False when ignored outside motor mode.
        applied: bool,
    },
    /// `disable()`.
    Disable,
}

/// How many events a [`MotorLog`] keeps (the first ones; later ones are only counted). The
/// buffer is allocated once, with the motor: the control path never allocates.
pub const MOTOR_LOG_CAPACITY: usize = 32_768;

#[derive(Debug)]
struct LogInner {
    events: Vec<MotorEvent>,
    not_kept: u64,
    peak_abs_torque_nm: f64,
}

/// The shared log of a simulated motor: the first [`MOTOR_LOG_CAPACITY`] events, a count of
/// the rest, and the largest torque applied.
#[derive(Debug, Clone)]
pub struct MotorLog(Arc<Mutex<LogInner>>);

impl Default for MotorLog {
    fn default() -> Self {
        let inner = LogInner { events: Vec::with_capacity(MOTOR_LOG_CAPACITY), not_kept: 0, peak_abs_torque_nm: 0.0 };
        Self(Arc::new(Mutex::new(inner)))
    }
}

impl MotorLog {
    fn lock(&self) -> std::sync::MutexGuard<'_, LogInner> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }
    fn push(&self, e: MotorEvent) {
        self.record(e, 0.0);
    }
    /// One event and the peak torque of the period it started (one lock per exchange).
    fn record(&self, e: MotorEvent, peak_abs_torque_nm: f64) {
        let mut log = self.lock();
        if log.events.len() < MOTOR_LOG_CAPACITY {
            log.events.push(e);
        } else {
            log.not_kept += 1;
        }
        log.peak_abs_torque_nm = log.peak_abs_torque_nm.max(peak_abs_torque_nm);
    }
    /// Events after the first [`MOTOR_LOG_CAPACITY`], counted but not kept.
    pub fn not_kept(&self) -> u64 {
        self.lock().not_kept
    }
    /// A copy of everything so far.
    pub fn events(&self) -> Vec<MotorEvent> {
        self.lock().events.clone()
    }
    /// The largest |τ| the firmware law applied at any integrator evaluation so far, N·m.
    pub fn peak_abs_torque_nm(&self) -> f64 {
        self.lock().peak_abs_torque_nm
    }
    /// The commands only.
    pub fn commands(&self) -> Vec<MotorCommand> {
        self.events()
            .into_iter()
            .filter_map(|e| if let MotorEvent::Command { cmd, .. } = e { Some(cmd) } else { None })
            .collect()
    }
}

/// The simulated motor and pendulum.
#[derive(Debug)]
pub struct SimMotor {
    firmware: Firmware,
    spec: &'static MotorSpec,
    substeps: u32,
    period_s: f64,
    quantize: bool,
    x: State,
    cmd: MotorCommand,
    enabled: bool,
    exchanges: u64,
    delayed: VecDeque<MotorState>,
    delay_ticks: usize,
    kicks: Perturber,
    kick: Kick,
    faults: FaultPlan,
    log: MotorLog,
    noise: Option<(crate::config::SimNoise, crate::rng::Mt19937)>,
    disturbance_nm: f64,
}

/// An external torque for a number of periods.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Kick {
    torque_nm: f64,
    ticks_left: u64,
}

/// A handle that kicks the simulated pendulum: an external torque for a duration, applied by
/// the motor's own thread from its next period on. Only the simulated motor has one — the
/// motor contract has no such method, so nothing can "perturb" real hardware.
#[derive(Debug, Clone, Default)]
pub struct Perturber {
    pending: Arc<Mutex<Option<(f64, f64)>>>,
}

impl Perturber {
    /// Push with `torque_nm` for `duration_s`.
    pub fn kick(&self, torque_nm: f64, duration_s: f64) {
        *self.pending.lock().unwrap_or_else(PoisonError::into_inner) = Some((torque_nm, duration_s));
    }
    /// The kick requested since the last call, if any (never blocks: a contended lock waits
    /// for the next period).
    fn take(&self) -> Option<(f64, f64)> {
        self.pending.try_lock().ok().and_then(|mut p| p.take())
    }
}

impl SimMotor {
    /// The profile's simulated motor (`[sim]`, `[pendulum]`, `[loop]`), starting at its `x0`.
    pub fn from_profile(profile: &Profile) -> Result<Self, HwError> {
        let spec = profile.motor_spec().ok_or_else(|| HwError::UnknownMotor(profile.motor.model.clone()))?;
        let s = &profile.sim;
        Ok(Self {
            // the simulated plant: the profile's pendulum, or `[sim]`'s mismatched one
            firmware: Firmware::new(s.plant.unwrap_or(profile.pendulum), spec.peak_torque_nm, s.integrator),
            spec,
            substeps: s.substeps.max(1),
            period_s: profile.loop_.period_s(),
            quantize: s.quantize,
            x: s.x0,
            cmd: MotorCommand::ZERO,
            enabled: false,
            exchanges: 0,
            delayed: VecDeque::with_capacity(s.reply_delay_ticks as usize + 1),
            delay_ticks: s.reply_delay_ticks as usize,
            kicks: Perturber::default(),
            kick: Kick::default(),
            faults: FaultPlan::default(),
            log: MotorLog::default(),
            noise: s.noise.map(|n| (n, crate::rng::Mt19937::new(n.seed))),
            disturbance_nm: 0.0,
        })
    }

    /// Add sensor noise and a random disturbance (replaces the profile's).
    pub fn with_noise(mut self, noise: crate::config::SimNoise) -> Self {
        self.noise = Some((noise, crate::rng::Mt19937::new(noise.seed)));
        self
    }
    /// Start at `x0` instead of the profile's.
    pub fn with_state(mut self, x0: State) -> Self {
        self.x = x0;
        self
    }
    /// The handle that kicks this pendulum (clone it before handing the motor to a session).
    pub fn perturber(&self) -> Perturber {
        self.kicks.clone()
    }
    /// Inject faults.
    pub fn with_faults(mut self, faults: FaultPlan) -> Self {
        self.faults = faults;
        self
    }
    /// The shared log (clone it before handing the motor to a session).
    pub fn log(&self) -> MotorLog {
        self.log.clone()
    }
    /// The true plant state.
    pub fn state(&self) -> State {
        self.x
    }

    /// The command the firmware acts on (`None` outside motor mode).
    fn active(&self) -> Option<&MotorCommand> {
        self.enabled.then_some(&self.cmd)
    }

    /// What the host reads for the current state (noisy and quantised when configured).
    fn reply_now(&mut self) -> MotorState {
        let t = self.firmware.torque_nm(self.active(), self.x.theta_rad, self.x.omega_rad_s);
        let (mut p, mut v, mut t) = (self.x.theta_rad, self.x.omega_rad_s, t);
        if let Some((n, rng)) = &mut self.noise {
            p += n.pos_rad * rng.randn();
            v += n.vel_rad_s * rng.randn();
        }
        if self.quantize {
            let (qp, qv, qt) = quantize_reply(p, v, t, self.spec);
            // The 16-bit position wraps; keep the multi-turn angle as the host unwraps it.
            let wrap_rad = 65536.0 * self.spec.pos_lsb_rad();
            p = qp + ((p - qp) / wrap_rad).round() * wrap_rad;
            (v, t) = (qv, qt);
        }
        MotorState {
            pos_rad: p,
            vel_rad_s: v,
            torque_nm: t,
            // only 8-byte replies carry them (a fault's error code forces one, as on the emulator)
            temperature_c: (self.spec.reply_len == 8).then_some(25.0),
            error_code: (self.spec.reply_len == 8).then_some(0),
            round_trip_s: 0.0,
        }
    }

    /// One period under the held command; returns the largest |τ| applied in it.
    fn advance(&mut self) -> f64 {
        if let Some((torque_nm, duration_s)) = self.kicks.take() {
            self.kick = Kick { torque_nm, ticks_left: (duration_s / self.period_s).round() as u64 };
        }
        if let Some((n, rng)) = &mut self.noise {
            self.disturbance_nm = n.disturbance_nm * rng.randn();
        }
        let ext = self.disturbance_nm + if self.kick.ticks_left > 0 { self.kick.torque_nm } else { 0.0 };
        self.kick.ticks_left = self.kick.ticks_left.saturating_sub(1);
        let a = self.firmware.advance(&self.x, self.active(), 0.0, ext, self.period_s, self.substeps);
        self.x = a.x;
        a.peak_abs_torque_nm
    }
}

impl Motor for SimMotor {
    fn enable(&mut self) -> Result<(), HwError> {
        self.enabled = true;
        self.log.push(MotorEvent::Enable);
        Ok(())
    }

    fn exchange(&mut self, cmd: &MotorCommand) -> Result<MotorState, HwError> {
        let event = MotorEvent::Command { cmd: *cmd, applied: self.enabled };
        let now = self.reply_now();
        if self.delayed.is_empty() {
            self.delayed.extend(std::iter::repeat_n(now, self.delay_ticks));
        }
        self.delayed.push_back(now);
        let mut reply = self.delayed.pop_front().unwrap_or(now);
        if self.enabled {
            self.cmd = *cmd;
        }
        let peak = self.advance();
        self.log.record(event, peak);
        self.exchanges += 1;
        let n = self.exchanges;
        if self.faults.reply_lost(n) {
            return Err(HwError::NoReply);
        }
        if let Some(code) = self.faults.error_code(n) {
            reply.error_code = Some(code);
        }
        Ok(reply)
    }

    fn disable(&mut self) -> Result<(), HwError> {
        self.enabled = false;
        self.cmd = MotorCommand::ZERO;
        self.log.push(MotorEvent::Disable);
        Ok(())
    }

    fn unwind(&mut self) -> Result<i64, HwError> {
        if self.enabled {
            return Err(HwError::Refused("refusing to unwind while the motor is enabled".into()));
        }
        // the simulated pendulum's angle is the reported one: the same pose, whole turns fewer
        let turns = (self.x.theta_rad / std::f64::consts::TAU).round() as i64;
        self.x.theta_rad -= turns as f64 * std::f64::consts::TAU;
        for r in self.delayed.iter_mut() {
            r.pos_rad -= turns as f64 * std::f64::consts::TAU;
        }
        Ok(turns)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(set: &[&str]) -> Profile {
        let o: Vec<_> = set.iter().map(|s| s.parse().unwrap()).collect();
        Profile::builtin_sim(&o).unwrap()
    }

    #[test]
    fn ignores_commands_until_enabled_and_logs_them() {
        let mut m = SimMotor::from_profile(&profile(&[])).unwrap();
        let log = m.log();
        let r = m.exchange(&MotorCommand::torque(1.0)).unwrap();
        assert_eq!(r.pos_rad, 0.0);
        assert_eq!(m.state(), State::new(0.0, 0.0), "a disabled motor applies no torque");
        m.enable().unwrap();
        m.exchange(&MotorCommand::torque(1.0)).unwrap();
        assert!(m.state().omega_rad_s > 0.0);
        m.disable().unwrap();
        m.disable().unwrap();
        let ev = log.events();
        assert_eq!(ev.len(), 5);
        assert_eq!(ev[0], MotorEvent::Command { cmd: MotorCommand::torque(1.0), applied: false });
        assert_eq!(ev[1], MotorEvent::Enable);
        assert_eq!(ev[4], MotorEvent::Disable);
    }

    #[test]
    fn matches_the_integrator_for_pure_torque() {
        let p = profile(&[]);
        let mut m = SimMotor::from_profile(&p).unwrap().with_state(State::new(1.0, 0.0));
        m.enable().unwrap();
        let r = m.exchange(&MotorCommand::torque(0.3)).unwrap();
        assert_eq!(r.pos_rad, 1.0, "the reply is the state before the period");
        let mut expect = State::new(1.0, 0.0);
        for _ in 0..5 {
            expect = crate::plant::Scheme::Rk4.step(&p.pendulum, &expect, 0.3, p.loop_.period_s() / 5.0);
        }
        assert_eq!(m.state(), expect, "five 1 ms RK4 substeps of the 5 ms period");
    }

    #[test]
    fn delay_quantisation_and_faults() {
        let p = profile(&["sim.reply_delay_ticks=2", "sim.quantize=true"]);
        let mut m = SimMotor::from_profile(&p).unwrap().with_state(State::new(30.0, 0.0)).with_faults(FaultPlan {
            silence_after: Some(5),
            error_code_after: Some((4, 6)),
            ..FaultPlan::default()
        });
        m.enable().unwrap();
        let first = m.exchange(&MotorCommand::ZERO).unwrap();
        assert!((first.pos_rad - 30.0).abs() < 1e-3, "multi-turn position survives the 16-bit wrap: {}", first.pos_rad);
        assert_eq!(m.exchange(&MotorCommand::ZERO).unwrap().pos_rad, first.pos_rad);
        assert_eq!(m.exchange(&MotorCommand::ZERO).unwrap().pos_rad, first.pos_rad, "two ticks of delay");
        assert_eq!(m.exchange(&MotorCommand::ZERO).unwrap().error_code, Some(6));
        assert_eq!(m.exchange(&MotorCommand::ZERO), Err(HwError::NoReply));
    }

    #[test]
    fn the_log_is_bounded_and_never_reallocates() {
        let mut m = SimMotor::from_profile(&profile(&[])).unwrap();
        let log = m.log();
        let cap = log.lock().events.capacity();
        for _ in 0..(MOTOR_LOG_CAPACITY + 1000) {
            m.exchange(&MotorCommand::ZERO).unwrap();
        }
        assert_eq!(log.events().len(), MOTOR_LOG_CAPACITY);
        assert_eq!(log.not_kept(), 1000);
        assert_eq!(log.lock().events.capacity(), cap, "allocated once, with the motor");
    }

    #[test]
    fn kd_only_command_damps() {
        let p = profile(&[]);
        let energy = |kd: f64| {
            let mut m = SimMotor::from_profile(&p).unwrap().with_state(State::new(0.0, 5.0));
            m.enable().unwrap();
            for _ in 0..200 {
                m.exchange(&MotorCommand { kd, ..MotorCommand::ZERO }).unwrap();
            }
            crate::plant::total_energy_j(&p.pendulum, &m.state())
        };
        assert!(energy(0.5) < 0.2 * energy(0.0), "{} vs {}", energy(0.5), energy(0.0));
    }
}
