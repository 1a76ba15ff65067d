//! The control thread and its handle.
//!
//! [`SessionBuilder::spawn`] starts a named OS thread that owns the clock, the motor and the
//! controller. Each tick runs inside `catch_unwind`: a panic latches `Fault::Panic` and the
//! stop sequence still runs (a second panic leaves the loop). Whatever ends the loop — Quit,
//! all handles dropped, the tick limit, repeated panics — the motor is commanded zero torque
//! and disabled before the thread returns its [`SessionReport`].

use super::clock::{Clock, FastClock, RealClock};
use super::command::Command;
use super::config::SessionConfig;
use super::estop::EStopLatch;
use super::tick::{Flow, Runner};
use super::timing::StatsAccumulator;
use crate::actuator::Motor;
use crate::controllers::Controller;
use crate::telemetry::{LoopStats, SessionEvent, SessionReport, Telemetry};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender, TrySendError};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use thiserror::Error;

/// Why the runtime could not do what was asked.
#[derive(Debug, Error)]
pub enum RuntimeError {
    /// The control thread could not be started.
    #[error("cannot start the control thread: {0}")]
    Spawn(std::io::Error),
    /// The control thread is gone.
    #[error("the control thread has exited")]
    Closed,
    /// The control thread died outside its panic guard.
    #[error("the control thread panicked")]
    ThreadPanicked,
}

/// Sets up a session before its thread starts.
pub struct SessionBuilder {
    cfg: SessionConfig,
    clock: Box<dyn Clock>,
    schedule: Vec<(u64, Command)>,
    recorder: Option<SyncSender<Telemetry>>,
    events: Option<SyncSender<SessionEvent>>,
    estop: EStopLatch,
    perturber: Option<crate::hardware::sim_motor::Perturber>,
}

impl SessionBuilder {
    /// A paced session (real clock at the configured period).
    pub fn new(cfg: SessionConfig) -> Self {
        let clock = Box::new(RealClock::new(cfg.period_s));
        Self {
            cfg,
            clock,
            schedule: Vec::new(),
            recorder: None,
            events: None,
            estop: EStopLatch::new(),
            perturber: None,
        }
    }
    /// Run unpaced on simulated time.
    pub fn fast(self) -> Self {
        self.clock(Box::new(FastClock))
    }
    /// Use this clock.
    pub fn clock(mut self, clock: Box<dyn Clock>) -> Self {
        self.clock = clock;
        self
    }
    /// Apply `cmd` at the start of tick `tick` (deterministic in fast and paced runs).
    pub fn at(mut self, tick: u64, cmd: Command) -> Self {
        self.schedule.push((tick, cmd));
        self
    }
    /// Use this e-stop latch (e.g. shared with a signal watcher).
    pub fn estop_latch(mut self, latch: EStopLatch) -> Self {
        self.estop = latch;
        self
    }
    /// Subscribe a recorder: every sample, through a queue of `capacity`, never blocking.
    pub fn recorder(&mut self, capacity: usize) -> Receiver<Telemetry> {
        let (tx, rx) = mpsc::sync_channel(capacity);
        self.recorder = Some(tx);
        rx
    }
    /// Subscribe to the event log live (arm, switch, trips, …), through a queue of `capacity`.
    pub fn events(&mut self, capacity: usize) -> Receiver<SessionEvent> {
        let (tx, rx) = mpsc::sync_channel(capacity);
        self.events = Some(tx);
        rx
    }
    /// Let `Command::Perturb` kick the simulated pendulum through this handle.
    pub fn perturber(mut self, p: Option<crate::hardware::sim_motor::Perturber>) -> Self {
        self.perturber = p;
        self
    }
    /// Start the control thread with `motor` and `controller`.
    pub fn spawn(self, motor: Box<dyn Motor>, controller: Box<dyn Controller>) -> Result<SessionHandle, RuntimeError> {
        let (tx, rx) = mpsc::channel();
        let shared = Shared::default();
        let mut runner = Runner::new(self.cfg, motor, controller, self.estop.clone(), rx, self.schedule);
        runner.event_tx = self.events;
        runner.perturber = self.perturber;
        let (out, clock, recorder) = (shared.clone(), self.clock, self.recorder);
        let thread = std::thread::Builder::new()
            .name("pendulum-control".into())
            .spawn(move || run_loop(runner, clock, recorder, out))
            .map_err(RuntimeError::Spawn)?;
        let stop_budget_s = self.cfg.limits.stop_damping_s + 2.0;
        Ok(SessionHandle { tx, estop: self.estop, shared, thread: Some(thread), stop_budget_s })
    }
}

#[derive(Clone, Default)]
struct Shared {
    latest: Arc<Mutex<Telemetry>>,
    stats: Arc<Mutex<LoopStats>>,
}

/// The operator's side of a running session.
///
/// Dropping it without [`SessionHandle::join`] — an early return on an error, or a panic
/// unwinding through the code that owns it — trips the e-stop and waits (up to the stop's
/// duration plus 2 s) until the loop has run its stop sequence and disabled the motor: no path
/// out of a command leaves the motor enabled behind a still-running control thread.
pub struct SessionHandle {
    tx: Sender<Command>,
    estop: EStopLatch,
    shared: Shared,
    thread: Option<JoinHandle<SessionReport>>,
    stop_budget_s: f64,
}

impl Drop for SessionHandle {
    fn drop(&mut self) {
        let Some(thread) = self.thread.take() else { return };
        if thread.is_finished() {
            let _ = thread.join();
            return;
        }
        self.estop.trip();
        let deadline = Instant::now() + Duration::from_secs_f64(self.stop_budget_s);
        while !thread.is_finished() && Instant::now() < deadline {
            let t = self.latest();
            if t.state.fault().is_some() && !t.motor_enabled {
                let _ = self.tx.send(Command::Quit);
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        if thread.is_finished() {
            let _ = thread.join();
        }
    }
}

impl SessionHandle {
    /// Trip the e-stop latch (the loop reacts in its next tick).
    pub fn estop(&self) {
        self.estop.trip();
    }
    /// The latch, for other threads (signal watchers, key handlers).
    pub fn estop_latch(&self) -> EStopLatch {
        self.estop.clone()
    }
    /// Queue a command for the next tick.
    pub fn send(&self, cmd: Command) -> Result<(), RuntimeError> {
        self.tx.send(cmd).map_err(|_| RuntimeError::Closed)
    }
    /// The latest sample.
    pub fn latest(&self) -> Telemetry {
        *self.shared.latest.lock().unwrap_or_else(PoisonError::into_inner)
    }
    /// The latest loop statistics (refreshed a few times per second).
    pub fn stats(&self) -> LoopStats {
        *self.shared.stats.lock().unwrap_or_else(PoisonError::into_inner)
    }
    /// Whether the control thread has ended.
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(JoinHandle::is_finished)
    }
    /// Drop the command queue and wait for the thread to end: the loop finishes its
    /// schedule (entries given to [`SessionBuilder::at`]) and then quits.
    pub fn join(mut self) -> Result<SessionReport, RuntimeError> {
        let thread = self.thread.take().ok_or(RuntimeError::ThreadPanicked)?;
        // Close the queue (a fresh, never-used sender replaces ours so `Drop` stays valid).
        self.tx = mpsc::channel().0;
        thread.join().map_err(|_| RuntimeError::ThreadPanicked)
    }
}

/// Publish to the latest-value slot without ever blocking the loop.
fn publish(shared: &Shared, recorder: Option<&SyncSender<Telemetry>>, acc: &mut StatsAccumulator, s: Telemetry) {
    if let Ok(mut slot) = shared.latest.try_lock() {
        *slot = s;
    }
    if let Some(tx) = recorder {
        match tx.try_send(s) {
            Ok(()) | Err(TrySendError::Disconnected(_)) => {}
            Err(TrySendError::Full(_)) => acc.dropped_samples += 1,
        }
    }
}

fn run_loop(
    mut runner: Runner,
    mut clock: Box<dyn Clock>,
    recorder: Option<SyncSender<Telemetry>>,
    shared: Shared,
) -> SessionReport {
    let mut acc = StatsAccumulator {
        realtime: runner.cfg.realtime && super::realtime::try_realtime().is_ok(),
        ..Default::default()
    };
    let stats_every = ((0.25 / runner.cfg.period_s) as u64).max(1);
    let mut last = Telemetry::default();
    let mut panics = 0u32;
    let started = Instant::now();
    loop {
        let timing = clock.wait_tick();
        let t0 = Instant::now();
        match catch_unwind(AssertUnwindSafe(|| runner.tick(&timing))) {
            Ok(Flow::Continue(mut s)) => {
                s.compute_s = t0.elapsed().as_secs_f64();
                acc.jitter.record(timing.lateness_s);
                acc.compute.record(s.compute_s);
                acc.overruns += u64::from(timing.overrun);
                if acc.swingup_time_s.is_none()
                    && s.state == crate::telemetry::SessionState::Running
                    && crate::telemetry::is_swung_up(s.pos_rad, s.vel_rad_s)
                {
                    acc.swingup_time_s = Some(s.time_s);
                }
                publish(&shared, recorder.as_ref(), &mut acc, s);
                last = s;
            }
            Ok(Flow::Exit) => break,
            Err(_) => {
                panics += 1;
                if panics > 1 || catch_unwind(AssertUnwindSafe(|| runner.on_panic())).is_err() {
                    break;
                }
            }
        }
        if runner.tick.is_multiple_of(stats_every)
            && let Ok(mut slot) = shared.stats.try_lock()
        {
            *slot = acc.snapshot(started.elapsed().as_secs_f64());
        }
    }
    finish(runner, acc, last, started, &shared, recorder.as_ref())
}

fn finish(
    mut runner: Runner,
    acc: StatsAccumulator,
    mut last: Telemetry,
    started: Instant,
    shared: &Shared,
    recorder: Option<&SyncSender<Telemetry>>,
) -> SessionReport {
    let shutdown_ok = catch_unwind(AssertUnwindSafe(|| runner.shutdown())).is_ok();
    if !shutdown_ok {
        // The motor code itself panics: one last attempt to leave motor mode.
        let _ = catch_unwind(AssertUnwindSafe(|| runner.motor.disable()));
    }
    // The stop is recorded whichever way the loop ended (a Quit right after a trip leaves no
    // tick to sample it): one last sample with the latched state and the motor's final mode.
    // Off the tick path, so it may wait (briefly) for room in the recorder's queue.
    if let Some(tx) = recorder
        && let Ok(s) = catch_unwind(AssertUnwindSafe(|| runner.final_sample()))
    {
        let s = Telemetry { motor_enabled: !shutdown_ok || runner.motor_enabled, ..s };
        // Wait for room (a recorder drains ≥ 1 kHz), but never for ever: a consumer that stopped
        // reading must not hang the session's end (the motor is already disabled here).
        let until = Instant::now() + Duration::from_secs(1);
        let mut pending = (s.tick >= last.tick).then_some(s);
        while let Some(sample) = pending.take() {
            match tx.try_send(sample) {
                Err(TrySendError::Full(back)) if Instant::now() < until => {
                    pending = Some(back);
                    std::thread::sleep(Duration::from_millis(1));
                }
                _ => {}
            }
        }
    }
    let stats = acc.snapshot(started.elapsed().as_secs_f64());
    *shared.stats.lock().unwrap_or_else(PoisonError::into_inner) = stats;
    last.motor_enabled = false;
    last.state = runner.state;
    *shared.latest.lock().unwrap_or_else(PoisonError::into_inner) = last;
    SessionReport {
        last,
        state: runner.state,
        fault: runner.state.fault(),
        motor_disabled: shutdown_ok && !runner.motor_enabled,
        disable_confirmed: shutdown_ok && runner.disable_confirmed,
        last_command: runner.last_sent,
        stats,
        events: std::mem::take(&mut runner.events),
        events_not_kept: runner.events_not_kept,
        trip_state: runner.trip_state,
    }
}
