//! Progress of the benchmark's runs (and of a paced `run`'s ticks): a counter the worker threads bump, drawn as a bar on
//! stderr by `indicatif` (hidden when stderr is not a terminal, rate-limited, cleared when
//! done so it never stays in the scrollback between the table's rows).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Finished and expected runs.
#[derive(Debug)]
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A counter expecting `total` runs, drawn nowhere.
    pub fn new(total: usize) -> Self {
        Self { bar: ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::hidden()) }
    }
    /// A counter drawn as a bar labelled `label` on stderr (when it is a terminal).
    pub fn shown(label: &str, total: usize) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template("{msg} [{bar:30}] {pos:>6}/{len} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("#-");
        bar.set_style(style);
        bar.set_message(label.to_string());
        Self { bar }
    }
    /// One more run finished.
    #[inline]
    pub fn tick(&self) {
        self.bar.inc(1);
    }
    /// Set the count (a session's tick).
    pub fn set(&self, done: usize) {
        self.bar.set_position(done as u64);
    }
    /// Expect `n` more runs.
    pub fn add_total(&self, n: usize) {
        self.bar.inc_length(n as u64);
    }
    /// (done, total).
    pub fn counts(&self) -> (usize, usize) {
        (self.bar.position() as usize, self.bar.length().unwrap_or(0) as usize)
    }
    /// Remove the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts() {
        let p = Progress::new(4);
        p.tick();
        p.add_total(4);
        assert_eq!(p.counts(), (1, 8));
        p.finish();
    }
}
