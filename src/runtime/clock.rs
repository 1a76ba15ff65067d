//! Loop clocks: a real clock with absolute deadlines and a fast (simulated) clock.
//!
//! The real clock keeps `next += period` (absolute deadlines, no drift), sleeps until
//! [`SPIN_MARGIN_S`] before the deadline and spins the rest. A tick that starts more than
//! half a period after its deadline is an *overrun*; a tick more than a whole period late
//! re-anchors the schedule (missed deadlines are skipped, not bunched up). The fast clock does
//! not pace at all and never overruns: the loop runs as fast as it can on simulated time, so
//! for the same inputs it produces the same samples as a paced run. [`ScriptedClock`] reports
//! chosen ticks as late, to test the overrun trip.

use std::time::{Duration, Instant};

/// Sleep until this long before a deadline, then spin, s.
pub const SPIN_MARGIN_S: f64 = 100e-6;

/// Timing of one tick's start.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickTiming {
    /// How late the tick started after its deadline, s (≥ 0; 0 on a fast clock).
    pub lateness_s: f64,
    /// The tick started so late that it counts as an overrun.
    pub overrun: bool,
}

/// What paces the loop.
pub trait Clock: Send {
    /// Block until the next tick's deadline (the first call starts the schedule).
    fn wait_tick(&mut self) -> TickTiming;
    /// Whether this clock paces in real time (overruns are only meaningful then).
    fn is_paced(&self) -> bool;
}

/// Real time with absolute deadlines and a sleep-then-spin wait.
#[derive(Debug, Clone)]
pub struct RealClock {
    period: Duration,
    next: Option<Instant>,
}

impl RealClock {
    /// A clock ticking every `period_s` seconds.
    pub fn new(period_s: f64) -> Self {
        Self { period: Duration::from_secs_f64(period_s), next: None }
    }
}

impl Clock for RealClock {
    fn wait_tick(&mut self) -> TickTiming {
        let deadline = match self.next {
            None => Instant::now(),
            Some(n) => n,
        };
        let margin = Duration::from_secs_f64(SPIN_MARGIN_S);
        loop {
            let now = Instant::now();
            if now >= deadline {
                break;
            }
            let left = deadline - now;
            if left > margin {
                std::thread::sleep(left - margin);
            } else {
                std::hint::spin_loop();
            }
        }
        let now = Instant::now();
        let late = now.saturating_duration_since(deadline);
        // Absolute deadlines; after a stall longer than a period, re-anchor instead of bursting.
        self.next = Some(if late > self.period { now + self.period } else { deadline + self.period });
        TickTiming { lateness_s: late.as_secs_f64(), overrun: late > self.period / 2 }
    }
    fn is_paced(&self) -> bool {
        true
    }
}

/// No pacing: simulated time only.
#[derive(Debug, Clone, Copy, Default)]
pub struct FastClock;

impl Clock for FastClock {
    fn wait_tick(&mut self) -> TickTiming {
        TickTiming::default()
    }
    fn is_paced(&self) -> bool {
        false
    }
}

/// A test clock: no pacing, and every tick from `late_from_tick` on reports `lateness_s`
/// (an overrun when `overrun` is set).
#[derive(Debug, Clone, Copy)]
pub struct ScriptedClock {
    /// First late tick (0-based).
    pub late_from_tick: u64,
    /// Reported lateness of late ticks, s.
    pub lateness_s: f64,
    tick: u64,
}

impl ScriptedClock {
    /// Ticks from `late_from_tick` on are reported `lateness_s` late, as overruns.
    pub fn late_from(late_from_tick: u64, lateness_s: f64) -> Self {
        Self { late_from_tick, lateness_s, tick: 0 }
    }
}

impl Clock for ScriptedClock {
    fn wait_tick(&mut self) -> TickTiming {
        let late = self.tick >= self.late_from_tick;
        self.tick += 1;
        if late { TickTiming { lateness_s: self.lateness_s, overrun: true } } else { TickTiming::default() }
    }
    fn is_paced(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_clock_never_overruns() {
        let mut c = FastClock;
        assert!(!c.is_paced());
        assert_eq!(c.wait_tick(), TickTiming::default());
    }

    #[test]
    fn scripted_clock_reports_late_ticks() {
        let mut c = ScriptedClock::late_from(2, 0.01);
        assert!(!c.wait_tick().overrun);
        assert!(!c.wait_tick().overrun);
        let t = c.wait_tick();
        assert!(t.overrun && t.lateness_s == 0.01);
    }

    #[test]
    fn real_clock_paces_with_absolute_deadlines() {
        let mut c = RealClock::new(1e-3);
        let start = Instant::now();
        for _ in 0..11 {
            c.wait_tick();
        }
        // Ten periods after the first tick; only a lower bound (no wall-clock upper bound).
        assert!(start.elapsed() >= Duration::from_millis(10));
    }
}
