//! [`Trajectory`]: validated time-indexed columns of position, velocity and torque.
//!
//! Invariants (checked by [`Trajectory::new`], so every `Trajectory` upholds them): all four
//! columns have the same length, there is at least one row, every value is finite and time
//! strictly increases. Sampling between rows lives in [`super::sample`].

use super::error::{Location, TrajError};

/// One row of a trajectory (or one sample between rows).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrajPoint {
    /// Time, s.
    pub time_s: f64,
    /// Pendulum angle, rad (0 = hanging down).
    pub pos_rad: f64,
    /// Angular velocity, rad/s.
    pub vel_rad_s: f64,
    /// Motor torque, N·m.
    pub torque_nm: f64,
}

/// A time-indexed trajectory: columns `time_s`, `pos_rad`, `vel_rad_s`, `torque_nm`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    time_s: Vec<f64>,
    pos_rad: Vec<f64>,
    vel_rad_s: Vec<f64>,
    torque_nm: Vec<f64>,
}

/// Canonical column names, in file order.
pub(crate) const COLUMN_NAMES: [&str; 4] = ["time", "pos", "vel", "torque"];

impl Trajectory {
    /// Builds a trajectory from its columns.
    ///
    /// # Errors
    /// [`TrajError::LengthMismatch`], [`TrajError::Empty`], [`TrajError::NotFinite`] or
    /// [`TrajError::NonIncreasingTime`] (the latter two located by 0-based row; rows are
    /// checked in order, so the first offending row is reported).
    pub fn new(
        time_s: Vec<f64>,
        pos_rad: Vec<f64>,
        vel_rad_s: Vec<f64>,
        torque_nm: Vec<f64>,
    ) -> Result<Self, TrajError> {
        let n = time_s.len();
        if [pos_rad.len(), vel_rad_s.len(), torque_nm.len()].iter().any(|&len| len != n) {
            return Err(TrajError::LengthMismatch {
                time: n,
                pos: pos_rad.len(),
                vel: vel_rad_s.len(),
                torque: torque_nm.len(),
            });
        }
        if n == 0 {
            return Err(TrajError::Empty);
        }
        for row in 0..n {
            let values = [time_s[row], pos_rad[row], vel_rad_s[row], torque_nm[row]];
            if let Some(col) = values.iter().position(|v| !v.is_finite()) {
                return Err(TrajError::NotFinite {
                    at: Location::Row(row),
                    column: COLUMN_NAMES[col].to_owned(),
                    value: values[col].to_string(),
                });
            }
            if row > 0 && time_s[row] <= time_s[row - 1] {
                return Err(TrajError::NonIncreasingTime {
                    at: Location::Row(row),
                    prev_time_s: time_s[row - 1],
                    time_s: time_s[row],
                });
            }
        }
        Ok(Self { time_s, pos_rad, vel_rad_s, torque_nm })
    }

    /// Number of rows (always ≥ 1).
    #[inline]
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Always `false`: a trajectory has at least one row. Provided for API symmetry.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Time column, s (strictly increasing).
    #[inline]
    pub fn time_s(&self) -> &[f64] {
        &self.time_s
    }

    /// Position column, rad.
    #[inline]
    pub fn pos_rad(&self) -> &[f64] {
        &self.pos_rad
    }

    /// Velocity column, rad/s.
    #[inline]
    pub fn vel_rad_s(&self) -> &[f64] {
        &self.vel_rad_s
    }

    /// Torque column, N·m.
    #[inline]
    pub fn torque_nm(&self) -> &[f64] {
        &self.torque_nm
    }

    /// Time of the first row, s.
    #[inline]
    pub fn start_time_s(&self) -> f64 {
        self.time_s[0]
    }

    /// Time of the last row, s.
    #[inline]
    pub fn end_time_s(&self) -> f64 {
        self.time_s[self.len() - 1]
    }

    /// `end_time_s() - start_time_s()`, s (0 for a single row).
    #[inline]
    pub fn duration_s(&self) -> f64 {
        self.end_time_s() - self.start_time_s()
    }

    /// The first time step `time[1] - time[0]`, s, or `None` for fewer than 2 rows.
    /// (Steps need not be uniform; this is the nominal step of uniformly sampled files.)
    #[inline]
    pub fn dt_s(&self) -> Option<f64> {
        match self.time_s.as_slice() {
            [t0, t1, ..] => Some(t1 - t0),
            _ => None,
        }
    }

    /// Row `i`.
    ///
    /// # Panics
    /// If `i >= self.len()`; see [`Trajectory::get`] for a checked version.
    #[inline]
    pub fn row(&self, i: usize) -> TrajPoint {
        TrajPoint {
            time_s: self.time_s[i],
            pos_rad: self.pos_rad[i],
            vel_rad_s: self.vel_rad_s[i],
            torque_nm: self.torque_nm[i],
        }
    }

    /// Row `i`, or `None` if out of range.
    #[inline]
    pub fn get(&self, i: usize) -> Option<TrajPoint> {
        (i < self.len()).then(|| self.row(i))
    }

    /// Iterates over all rows in time order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = TrajPoint> + '_ {
        (0..self.len()).map(|i| self.row(i))
    }

    /// `(pos_rad, vel_rad_s)` of the last row.
    #[inline]
    pub fn final_state(&self) -> (f64, f64) {
        let last = self.len() - 1;
        (self.pos_rad[last], self.vel_rad_s[last])
    }

    /// Largest `|torque|`, N·m.
    pub fn max_abs_torque_nm(&self) -> f64 {
        max_abs(&self.torque_nm)
    }

    /// Largest `|velocity|`, rad/s.
    pub fn max_abs_vel_rad_s(&self) -> f64 {
        max_abs(&self.vel_rad_s)
    }
}

/// Largest absolute value of a (non-empty, finite) slice.
fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |acc: f64, v| acc.max(v.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn three_rows() -> Trajectory {
        Trajectory::new(vec![0.0, 0.5, 1.5], vec![0.0, 1.0, 2.0], vec![1.0, -3.0, 2.0], vec![0.2, -0.7, 0.1]).unwrap()
    }

    #[test]
    fn accessors_and_stats() {
        let t = three_rows();
        assert_eq!(t.len(), 3);
        assert!(!t.is_empty());
        assert_eq!(t.start_time_s(), 0.0);
        assert_eq!(t.end_time_s(), 1.5);
        assert_eq!(t.duration_s(), 1.5);
        assert_eq!(t.dt_s(), Some(0.5));
        assert_eq!(t.final_state(), (2.0, 2.0));
        assert_eq!(t.max_abs_torque_nm(), 0.7);
        assert_eq!(t.max_abs_vel_rad_s(), 3.0);
        let p = t.row(1);
        assert_eq!((p.time_s, p.pos_rad, p.vel_rad_s, p.torque_nm), (0.5, 1.0, -3.0, -0.7));
        assert_eq!(t.get(3), None);
        assert_eq!(t.iter().len(), 3);
        assert_eq!(t.pos_rad(), &[0.0, 1.0, 2.0]);
    }

    #[test]
    fn single_row() {
        let t = Trajectory::new(vec![2.0], vec![1.0], vec![0.0], vec![0.5]).unwrap();
        assert_eq!(t.dt_s(), None);
        assert_eq!(t.duration_s(), 0.0);
    }

    #[test]
    fn rejects_length_mismatch() {
        let e = Trajectory::new(vec![0.0, 1.0], vec![0.0], vec![0.0, 1.0], vec![0.0, 1.0]);
        let msg = e.unwrap_err().to_string();
        assert_eq!(msg, "column lengths differ: time 2, pos 1, vel 2, torque 2");
    }

    #[test]
    fn rejects_empty() {
        let e = Trajectory::new(vec![], vec![], vec![], vec![]).unwrap_err();
        assert!(matches!(e, TrajError::Empty));
    }

    #[test]
    fn rejects_non_finite() {
        let e = Trajectory::new(vec![0.0, 1.0], vec![0.0, 0.0], vec![0.0, f64::NAN], vec![0.0; 2]);
        assert_eq!(e.unwrap_err().to_string(), "row 1: column 'vel' value 'NaN' is not finite");
        let e = Trajectory::new(vec![0.0], vec![f64::INFINITY], vec![0.0], vec![0.0]);
        assert_eq!(e.unwrap_err().to_string(), "row 0: column 'pos' value 'inf' is not finite");
    }

    #[test]
    fn rejects_non_increasing_time() {
        let e = Trajectory::new(vec![0.0, 1.0, 1.0], vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]);
        let msg = e.unwrap_err().to_string();
        assert!(msg.starts_with("row 2: time 1 s is not after previous time 1 s"), "{msg}");
    }
}
