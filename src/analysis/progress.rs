//! A progress counter shared by the benchmark's worker threads, and a bar drawn on stderr.
//!
//! Workers only bump an atomic counter ([`Progress::tick`]); a separate thread redraws the bar
//! every 100 ms while stderr is a terminal, so the hot loops never touch the terminal.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// Finished and expected runs.
#[derive(Debug, Default)]
pub struct Progress {
    done: AtomicUsize,
    total: AtomicUsize,
    finished: AtomicBool,
}

impl Progress {
    /// A counter expecting `total` runs.
    pub fn new(total: usize) -> Self {
        Self { done: AtomicUsize::new(0), total: AtomicUsize::new(total), finished: AtomicBool::new(false) }
    }
    /// One more run finished.
    #[inline]
    pub fn tick(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }
    /// Expect `n` more runs.
    pub fn add_total(&self, n: usize) {
        self.total.fetch_add(n, Ordering::Relaxed);
    }
    /// (done, total).
    pub fn counts(&self) -> (usize, usize) {
        (self.done.load(Ordering::Relaxed), self.total.load(Ordering::Relaxed))
    }
    /// Stop the bar (it draws a last frame and a newline).
    pub fn finish(&self) {
        self.finished.store(true, Ordering::Relaxed);
    }
    fn is_finished(&self) -> bool {
        self.finished.load(Ordering::Relaxed)
    }
}

/// One frame of the bar, e.g. `bench energy-shaping-lqr [########----------]  412/1209`.
pub fn render(label: &str, done: usize, total: usize, width: usize) -> String {
    let total = total.max(1);
    let filled = (done.min(total) * width) / total;
    format!("{label} [{}{}] {done:>6}/{total}", "#".repeat(filled), "-".repeat(width - filled))
}

/// Run `work` while a bar for `progress` is drawn on stderr (only if stderr is a terminal).
pub fn with_bar<R: Send>(label: &str, progress: &Progress, work: impl FnOnce() -> R + Send) -> R {
    if !std::io::stderr().is_terminal() {
        return work();
    }
    std::thread::scope(|s| {
        let drawer = s.spawn(|| {
            let mut err = std::io::stderr();
            loop {
                let last = progress.is_finished();
                let (d, t) = progress.counts();
                let _ = write!(err, "\r{}", render(label, d, t, 30));
                if last {
                    let _ = writeln!(err);
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
        });
        let r = work();
        progress.finish();
        let _ = drawer.join();
        r
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_and_counts() {
        let p = Progress::new(4);
        p.tick();
        p.add_total(4);
        assert_eq!(p.counts(), (1, 8));
        assert_eq!(render("x", 2, 4, 4), "x [##--]      2/4");
        assert_eq!(with_bar("y", &p, || 7), 7);
    }
}
