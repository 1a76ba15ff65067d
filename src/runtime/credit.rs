//! A credit clock for unpaced runs that must not lose samples.
//!
//! A fast (unpaced) loop produces samples far faster than a recorder can write them, so the
//! bounded recorder queue would overflow and drop. [`CreditClock`] runs on simulated time like
//! [`crate::runtime::FastClock`] but lets a tick start only when the consumer has granted a
//! credit: with a window of `w` credits the loop is at most `w` samples ahead of the consumer
//! (choose `w` below the queue capacity and nothing is ever dropped). With `w = 1` the loop and
//! the consumer run in lock step, which lets a script supervisor look at sample `k` and queue a
//! command that the loop applies at tick `k + 1` — deterministically. Dropping [`Credits`]
//! releases the loop to run free. Paced (real-time) runs never use this clock.

use super::clock::{Clock, TickTiming};
use std::sync::mpsc::{Receiver, Sender, channel};

/// The loop's side: waits for a credit before each tick.
#[derive(Debug)]
pub struct CreditClock {
    rx: Receiver<()>,
}

/// The consumer's side: grants ticks.
#[derive(Debug, Clone)]
pub struct Credits {
    tx: Sender<()>,
}

/// A credit clock with `window` credits granted up front.
pub fn credit_clock(window: usize) -> (CreditClock, Credits) {
    let (tx, rx) = channel();
    let credits = Credits { tx };
    credits.grant(window);
    (CreditClock { rx }, credits)
}

impl Credits {
    /// Let `n` more ticks start.
    pub fn grant(&self, n: usize) {
        for _ in 0..n {
            // A closed clock means the loop has ended: nothing to grant.
            let _ = self.tx.send(());
        }
    }
}

impl Clock for CreditClock {
    fn wait_tick(&mut self) -> TickTiming {
        // Err: every `Credits` is gone, so run free.
        let _ = self.rx.recv();
        TickTiming::default()
    }
    fn is_paced(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn credits_gate_ticks() {
        let (mut clock, credits) = credit_clock(2);
        clock.wait_tick();
        clock.wait_tick();
        let t = std::thread::spawn(move || {
            clock.wait_tick();
            clock
        });
        credits.grant(1);
        let mut clock = t.join().unwrap();
        drop(credits);
        assert_eq!(clock.wait_tick(), TickTiming::default(), "free-running once the credits are gone");
        assert!(!clock.is_paced());
    }
}
