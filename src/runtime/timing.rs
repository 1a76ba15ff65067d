//! Loop timing statistics: fixed-bin histograms and their accumulator.
//!
//! Every tick the loop builds one [`crate::telemetry::Telemetry`] (plain `Copy` data, no allocation), stores it
//! as the latest value (a `Mutex` taken with `try_lock`, so a slow reader never blocks the
//! loop) and offers it to the recorder through a bounded channel with `try_send`: a full
//! queue drops the sample and counts it in `dropped_samples`. Loop timing goes into fixed
//! 1 µs-bin histograms (allocated once), from which p50/p99/max are read.

use crate::telemetry::LoopStats;

/// Bins of 1 µs from 0 to 20 ms; larger values land in the last bin (max is exact).
const BINS: usize = 20_000;
const BIN_S: f64 = 1e-6;

/// A fixed-bin histogram of durations (no allocation after construction).
#[derive(Debug, Clone)]
pub struct Histogram {
    bins: Box<[u32]>,
    count: u64,
    max_s: f64,
}

impl Default for Histogram {
    fn default() -> Self {
        Self { bins: vec![0; BINS].into_boxed_slice(), count: 0, max_s: 0.0 }
    }
}

impl Histogram {
    /// Add one duration, s.
    #[inline]
    pub fn record(&mut self, value_s: f64) {
        let v = value_s.max(0.0);
        let i = ((v / BIN_S) as usize).min(BINS - 1);
        self.bins[i] = self.bins[i].saturating_add(1);
        self.count += 1;
        self.max_s = self.max_s.max(v);
    }
    /// The q-quantile (0 ≤ q ≤ 1), s, to 1 µs (upper bin edge); 0 when empty.
    pub fn quantile_s(&self, q: f64) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0u64;
        for (i, &n) in self.bins.iter().enumerate() {
            seen += u64::from(n);
            if seen >= rank {
                return ((i + 1) as f64 * BIN_S).min(self.max_s);
            }
        }
        self.max_s
    }
    /// Largest value recorded, s.
    pub fn max_s(&self) -> f64 {
        self.max_s
    }
    /// Number of values.
    pub fn count(&self) -> u64 {
        self.count
    }
}

/// Accumulates [`LoopStats`] in the loop.
#[derive(Debug, Clone, Default)]
pub struct StatsAccumulator {
    /// Start lateness.
    pub jitter: Histogram,
    /// Tick body time.
    pub compute: Histogram,
    /// Overrun ticks.
    pub overruns: u64,
    /// Dropped recorder samples.
    pub dropped_samples: u64,
    /// Real-time scheduling obtained.
    pub realtime: bool,
    /// First swing-up (see [`LoopStats::swingup_time_s`]).
    pub swingup_time_s: Option<f64>,
}

impl StatsAccumulator {
    /// The snapshot after `wall_s` seconds of running.
    pub fn snapshot(&self, wall_s: f64) -> LoopStats {
        let ticks = self.jitter.count();
        LoopStats {
            ticks,
            rate_hz: if wall_s > 0.0 { ticks as f64 / wall_s } else { 0.0 },
            jitter_p50_s: self.jitter.quantile_s(0.5),
            jitter_p99_s: self.jitter.quantile_s(0.99),
            jitter_max_s: self.jitter.max_s(),
            compute_p50_s: self.compute.quantile_s(0.5),
            compute_p99_s: self.compute.quantile_s(0.99),
            compute_max_s: self.compute.max_s(),
            overruns: self.overruns,
            dropped_samples: self.dropped_samples,
            realtime: self.realtime,
            swingup_time_s: self.swingup_time_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_quantiles() {
        let mut h = Histogram::default();
        for us in 1..=100 {
            h.record(us as f64 * 1e-6 - 0.5e-6);
        }
        assert_eq!(h.count(), 100);
        assert!((h.quantile_s(0.5) - 50e-6).abs() < 1e-9);
        assert!((h.quantile_s(0.99) - 99e-6).abs() < 1e-9);
        assert!((h.max_s() - 99.5e-6).abs() < 1e-12);
        h.record(1.0);
        assert_eq!(h.max_s(), 1.0);
        assert_eq!(Histogram::default().quantile_s(0.5), 0.0);
    }
}
