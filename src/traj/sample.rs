//! Sampling a [`Trajectory`] at any time: [`Trajectory::sample`] (binary search, O(log n))
//! and [`TrajCursor`] (O(1) amortised for monotone time, for real-time control loops).
//!
//! Rules, on the segment `t_i ≤ t < t_{i+1}` with `h = t_{i+1} − t_i`, `s = (t − t_i)/h`:
//!
//! * **torque** — linear (first-order hold) between the two knots;
//! * **position** — cubic Hermite through the knot positions, slopes = knot velocities;
//! * **velocity** — cubic Hermite through the knot velocities, slopes = finite-difference
//!   accelerations: at interior knots the derivative of the parabola through the knot and its
//!   two neighbours (the central difference `(v_{k+1} − v_{k−1})/2h` on a uniform grid), at
//!   the first/last knot the one-sided second-order difference (`(−3v_0 + 4v_1 − v_2)/2h`),
//!   and `(v_1 − v_0)/h` for a two-row trajectory. Velocity therefore depends only on the
//!   velocity column (measured files need not have consistent position and velocity), and
//!   is **not** the derivative of the position curve.
//!
//! At a knot the knot row is returned exactly. Before the start the first row is held, after
//! the end the last row is held (velocity is held too, not zeroed); a NaN time holds the first
//! row. The returned [`TrajPoint::time_s`] is always the requested time. Neither sampler
//! allocates.

use super::trajectory::{TrajPoint, Trajectory};

/// A cursor walks forward at most this many knots per call before binary searching.
const MAX_WALK: usize = 8;

impl Trajectory {
    /// The trajectory at time `t_s` (s); see the [module docs](self) for the rules.
    /// O(log n), no allocation.
    pub fn sample(&self, t_s: f64) -> TrajPoint {
        eval_segment(self, segment_index(self.time_s(), t_s), t_s)
    }
}

/// Sampler for monotonically increasing query times: remembers the current segment, so a
/// control loop ticking through a trajectory costs O(1) amortised per sample.
///
/// Results are identical to [`Trajectory::sample`]. Times may also jump backwards or far
/// ahead, and the cursor may be used with a different trajectory; it then falls back to a
/// binary search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TrajCursor {
    idx: usize,
}

impl TrajCursor {
    /// A cursor at the start of any trajectory.
    pub const fn new() -> Self {
        Self { idx: 0 }
    }

    /// Index of the knot that starts the current segment.
    pub const fn index(&self) -> usize {
        self.idx
    }

    /// Moves the cursor back to the first knot.
    pub fn reset(&mut self) {
        self.idx = 0;
    }

    /// The trajectory at time `t_s` (s), advancing the cursor. Same result as
    /// [`Trajectory::sample`]; no allocation.
    pub fn sample(&mut self, traj: &Trajectory, t_s: f64) -> TrajPoint {
        let time = traj.time_s();
        // Backwards in time, a NaN query, or an index from a longer trajectory: search.
        if t_s.is_nan() || self.idx >= time.len() || t_s < time[self.idx] {
            self.idx = segment_index(time, t_s);
        } else {
            let mut walked = 0;
            while self.idx + 1 < time.len() && time[self.idx + 1] <= t_s {
                self.idx += 1;
                walked += 1;
                if walked == MAX_WALK {
                    self.idx += segment_index(&time[self.idx..], t_s);
                    break;
                }
            }
        }
        eval_segment(traj, self.idx, t_s)
    }
}

/// Index of the last knot with `time[k] ≤ t`, or 0 if there is none (t before start, NaN).
#[inline]
fn segment_index(time: &[f64], t_s: f64) -> usize {
    time.partition_point(|&tk| tk <= t_s).saturating_sub(1)
}

/// Evaluates segment `i` (the last knot with `time[i] ≤ t`, or 0 before the start) at `t_s`.
fn eval_segment(traj: &Trajectory, i: usize, t_s: f64) -> TrajPoint {
    let time = traj.time_s();
    // At/before knot i (also NaN), or at/after the last knot: hold knot i exactly.
    if t_s.is_nan() || t_s <= time[i] || i + 1 >= time.len() {
        return TrajPoint { time_s: t_s, ..traj.row(i) };
    }
    let (pos, vel, torque) = (traj.pos_rad(), traj.vel_rad_s(), traj.torque_nm());
    let h = time[i + 1] - time[i];
    let s = (t_s - time[i]) / h;
    let a0 = fd_accel(time, vel, i);
    let a1 = fd_accel(time, vel, i + 1);
    TrajPoint {
        time_s: t_s,
        pos_rad: hermite(s, h, pos[i], vel[i], pos[i + 1], vel[i + 1]),
        vel_rad_s: hermite(s, h, vel[i], a0, vel[i + 1], a1),
        torque_nm: lerp(torque[i], torque[i + 1], s),
    }
}

/// Linear interpolation, clamped to the knot values so rounding never leaves their hull.
#[inline]
fn lerp(y0: f64, y1: f64, s: f64) -> f64 {
    (y0 + s * (y1 - y0)).clamp(y0.min(y1), y0.max(y1))
}

/// Cubic Hermite on the unit segment: value `y0`/`y1` and slope (per second) `m0`/`m1` at
/// `s = 0`/`1`, segment length `h` seconds.
#[inline]
fn hermite(s: f64, h: f64, y0: f64, m0: f64, y1: f64, m1: f64) -> f64 {
    let one_minus = 1.0 - s;
    let h00 = (1.0 + 2.0 * s) * one_minus * one_minus;
    let h10 = s * one_minus * one_minus;
    let h01 = s * s * (3.0 - 2.0 * s);
    let h11 = -s * s * one_minus;
    h00 * y0 + h01 * y1 + h * (h10 * m0 + h11 * m1)
}

/// Finite-difference acceleration at knot `k` (needs ≥ 2 knots): derivative at `t_k` of the
/// parabola through three neighbouring knots (central inside, one-sided at the ends), or
/// the plain difference for a two-knot trajectory.
fn fd_accel(time: &[f64], vel: &[f64], k: usize) -> f64 {
    let n = time.len();
    if n == 2 {
        return (vel[1] - vel[0]) / (time[1] - time[0]);
    }
    // Three knots j, j+1, j+2 containing k.
    let j = k.saturating_sub(1).min(n - 3);
    let h0 = time[j + 1] - time[j];
    let h1 = time[j + 2] - time[j + 1];
    let d0 = (vel[j + 1] - vel[j]) / h0;
    let d1 = (vel[j + 2] - vel[j + 1]) / h1;
    match k - j {
        0 => ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1),
        1 => (h1 * d0 + h0 * d1) / (h0 + h1),
        _ => ((2.0 * h1 + h0) * d1 - h1 * d0) / (h0 + h1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn traj(time: &[f64], f: impl Fn(f64) -> [f64; 3]) -> Trajectory {
        let rows: Vec<[f64; 3]> = time.iter().map(|&t| f(t)).collect();
        let col = |c: usize| rows.iter().map(|r| r[c]).collect();
        Trajectory::new(time.to_vec(), col(0), col(1), col(2)).unwrap()
    }

    /// p(t) = t³ − 2t² + 0.5t + 1, v = p', torque = 3t − 1 (linear).
    fn cubic(t: f64) -> [f64; 3] {
        [t * t * t - 2.0 * t * t + 0.5 * t + 1.0, 3.0 * t * t - 4.0 * t + 0.5, 3.0 * t - 1.0]
    }

    const UNEVEN: [f64; 6] = [-1.0, -0.7, 0.0, 0.1, 0.8, 2.0];

    #[test]
    fn knots_are_returned_exactly() {
        let tr = traj(&UNEVEN, |t| [t.sin(), t.cos(), t * t]);
        let mut cursor = TrajCursor::new();
        for i in 0..tr.len() {
            assert_eq!(tr.sample(tr.time_s()[i]), tr.row(i));
            assert_eq!(cursor.sample(&tr, tr.time_s()[i]), tr.row(i));
        }
    }

    #[test]
    fn cubic_is_reproduced_between_knots() {
        let tr = traj(&UNEVEN, cubic);
        for k in 0..=300 {
            let t = -1.0 + 3.0 * f64::from(k) / 300.0;
            let p = tr.sample(t);
            let [pos, vel, torque] = cubic(t);
            assert!((p.pos_rad - pos).abs() < 1e-12, "pos at {t}: {} vs {pos}", p.pos_rad);
            // Velocity is a quadratic: the parabola-based accelerations are exact for it.
            assert!((p.vel_rad_s - vel).abs() < 1e-12, "vel at {t}: {} vs {vel}", p.vel_rad_s);
            assert!((p.torque_nm - torque).abs() < 1e-12);
        }
    }

    #[test]
    fn torque_is_linear_between_knots() {
        let tr = traj(&[0.0, 1.0, 3.0], |t| [0.0, 0.0, if t == 1.0 { 2.0 } else { -1.0 }]);
        assert_eq!(tr.sample(0.25).torque_nm, -0.25);
        assert_eq!(tr.sample(0.5).torque_nm, 0.5);
        assert_eq!(tr.sample(2.0).torque_nm, 0.5);
        assert_eq!(tr.sample(2.5).torque_nm, -0.25);
    }

    #[test]
    fn two_rows_use_plain_difference() {
        // pos = t + t²/2 has velocity 1 + t; a quadratic and a line are reproduced exactly.
        let tr = traj(&[0.0, 2.0], |t| [t + 0.5 * t * t, 1.0 + t, 0.0]);
        let p = tr.sample(0.5);
        assert!((p.pos_rad - 0.625).abs() < 1e-15);
        assert!((p.vel_rad_s - 1.5).abs() < 1e-15);
    }

    #[test]
    fn holds_end_values_outside_range() {
        let tr = traj(&UNEVEN, cubic);
        let before = tr.sample(-5.0);
        assert_eq!(before, TrajPoint { time_s: -5.0, ..tr.row(0) });
        let after = tr.sample(10.0);
        assert_eq!(after, TrajPoint { time_s: 10.0, ..tr.row(5) });
        let nan = tr.sample(f64::NAN);
        assert_eq!(nan.pos_rad, tr.row(0).pos_rad);
        let single = traj(&[1.0], cubic);
        assert_eq!(single.sample(3.0), TrajPoint { time_s: 3.0, ..single.row(0) });
        assert_eq!(single.sample(0.0).pos_rad, single.row(0).pos_rad);
    }

    #[test]
    fn cursor_matches_binary_search() {
        let time: Vec<f64> = (0..200).map(|k| f64::from(k) * 0.01 + (f64::from(k) * 0.37).sin() * 1e-3).collect();
        let tr = traj(&time, |t| [t.sin(), t.cos(), (3.0 * t).sin()]);
        let mut cursor = TrajCursor::new();
        // Slow ticks, a big jump forward, a jump backwards, then past the end.
        let ticks = (0..150).map(|k| -0.05 + f64::from(k) * 0.002).chain([1.5, 1.503, 0.2, 0.2004, 5.0, 6.0]);
        for t in ticks {
            assert_eq!(cursor.sample(&tr, t), tr.sample(t), "t = {t}");
        }
        assert_eq!(cursor.index(), tr.len() - 1);
        // A shorter trajectory with the same cursor.
        let short = traj(&[0.0, 1.0], cubic);
        assert_eq!(cursor.sample(&short, 0.5), short.sample(0.5));
        cursor.reset();
        assert_eq!(cursor.index(), 0);
    }

    proptest! {
        #[test]
        fn sampling_is_finite_and_torque_in_hull(
            rows in prop::collection::vec((1e-3f64..2.0, -10.0f64..10.0, -20.0f64..20.0, -5.0f64..5.0), 1..40),
            queries in prop::collection::vec(-0.2f64..1.2, 1..40),
        ) {
            let mut t = -1.0;
            let mut cols = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
            for &(dt, pos, vel, tau) in &rows {
                t += dt;
                for (col, v) in cols.iter_mut().zip([t, pos, vel, tau]) {
                    col.push(v);
                }
            }
            let [time, pos, vel, tau] = cols;
            let lo = tau.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = tau.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let tr = Trajectory::new(time, pos, vel, tau).unwrap();
            let (t0, span) = (tr.start_time_s(), tr.duration_s());
            let mut cursor = TrajCursor::new();
            let mut sorted = queries.clone();
            sorted.sort_by(f64::total_cmp);
            for &q in &sorted {
                let t = t0 + q * span;
                let p = tr.sample(t);
                prop_assert!(p.pos_rad.is_finite() && p.vel_rad_s.is_finite() && p.torque_nm.is_finite());
                prop_assert!(lo <= p.torque_nm && p.torque_nm <= hi, "torque {} outside [{lo}, {hi}]", p.torque_nm);
                prop_assert_eq!(cursor.sample(&tr, t), p);
            }
        }
    }
}
