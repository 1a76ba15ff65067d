//! Rolling windows of the live signals for the charts (fixed capacity, no growth).

use std::collections::VecDeque;

/// (time, value) points of one signal over the last `window_s` seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    points: VecDeque<(f64, f64)>,
    window_s: f64,
    capacity: usize,
}

impl Series {
    /// A window of `window_s` holding at most `capacity` points.
    pub fn new(window_s: f64, capacity: usize) -> Self {
        Self { points: VecDeque::with_capacity(capacity), window_s, capacity }
    }

    /// Add a point; drops points older than the window or beyond the capacity.
    pub fn push(&mut self, time_s: f64, value: f64) {
        if self.points.back().is_some_and(|(t, _)| time_s < *t) {
            self.points.clear(); // time went backwards: a new session
        }
        self.points.push_back((time_s, value));
        while self.points.len() > self.capacity || self.points.front().is_some_and(|(t, _)| *t < time_s - self.window_s)
        {
            self.points.pop_front();
        }
    }

    /// The points, oldest first.
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.points.iter().copied().collect()
    }

    /// The points of the last `window_s` (at most the series' own window), oldest first.
    pub fn points_within(&self, window_s: f64) -> Vec<(f64, f64)> {
        let [start, _] = self.bounds_within(window_s);
        self.points.iter().copied().filter(|(t, _)| *t >= start).collect()
    }

    /// [t_start, t_end] of the last `window_s` (at most the series' own window).
    pub fn bounds_within(&self, window_s: f64) -> [f64; 2] {
        let w = window_s.min(self.window_s);
        let end = self.points.back().map_or(w, |p| p.0.max(w));
        [end - w, end]
    }

    /// The (min, max) of the values in the last `window_s`, if any.
    pub fn range_within(&self, window_s: f64) -> Option<(f64, f64)> {
        let pts = self.points_within(window_s);
        let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
    }

    /// [t_start, t_end] of the window ending at the newest point.
    pub fn bounds(&self) -> [f64; 2] {
        let end = self.points.back().map_or(self.window_s, |p| p.0.max(self.window_s));
        [end - self.window_s, end]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_window() {
        let mut s = Series::new(1.0, 10);
        for i in 0..30 {
            s.push(i as f64 * 0.1, i as f64);
        }
        let p = s.points();
        assert!(p.len() <= 11 && p.first().unwrap().0 >= 1.9 - 1e-9);
        s.push(0.0, 1.0);
        assert_eq!(s.points().len(), 1, "a new session clears");
    }
}
