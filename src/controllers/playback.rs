//! Playing a trajectory back: which row (or which instant) is "desired" at each call.
//!
//! * [`Playback::Time`] (default in this project): the desired point is the trajectory
//!   sampled at the time since the controller's first call after `reset` (Hermite state,
//!   linear torque). Robust when the loop rate differs from the trajectory's sampling.
//! * [`Playback::Rows`] (the reference's behaviour): call k returns row k and ignores time;
//!   at any loop rate other than the trajectory's it plays too fast or too slow.
//!
//! After the end both return `None` (the caller decides what "after the end" means).

use crate::traj::{TrajCursor, TrajPoint, Trajectory};
use std::sync::Arc;

/// How a trajectory is indexed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Playback {
    /// By time since the first call (default).
    #[default]
    Time,
    /// By call count, as the reference.
    Rows,
}

impl std::str::FromStr for Playback {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "time" => Ok(Playback::Time),
            "rows" => Ok(Playback::Rows),
            other => Err(format!("unknown playback '{other}' (accepted: \"time\", \"rows\")")),
        }
    }
}

/// Walks a shared trajectory call by call.
#[derive(Debug, Clone)]
pub struct Follower {
    traj: Arc<Trajectory>,
    playback: Playback,
    counter: usize,
    cursor: TrajCursor,
    t_origin_s: Option<f64>,
    /// Trajectory time of the first call after a reset (`None`: the trajectory's start).
    start_s: Option<f64>,
}

impl Follower {
    /// A follower at the start of `traj`.
    pub fn new(traj: Arc<Trajectory>, playback: Playback) -> Self {
        Self { traj, playback, counter: 0, cursor: TrajCursor::new(), t_origin_s: None, start_s: None }
    }

    /// Back to the start.
    pub fn reset(&mut self) {
        self.counter = 0;
        self.cursor.reset();
        self.t_origin_s = None;
    }

    /// Play back from trajectory time `t_s` on ([`Playback::Time`]): the first call after each
    /// reset is at `t_s` of the trajectory (used to simulate from a knot; kept across resets).
    pub fn set_start_s(&mut self, t_s: f64) {
        self.start_s = Some(t_s);
    }

    /// The trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.traj
    }

    /// Trajectory-relative time of a call at session time `time_s`.
    #[inline]
    pub fn relative_time_s(&mut self, time_s: f64) -> f64 {
        let origin = *self.t_origin_s.get_or_insert(time_s);
        time_s - origin + self.start_s.unwrap_or_else(|| self.traj.start_time_s())
    }

    /// The desired point for this call (advances the row counter), `None` after the end.
    /// Also returns the segment index of the point (for gain interpolation).
    #[inline]
    pub fn next(&mut self, time_s: f64) -> Option<(TrajPoint, usize)> {
        match self.playback {
            Playback::Rows => {
                let k = self.counter;
                self.counter += 1;
                self.traj.get(k).map(|p| (p, k))
            }
            Playback::Time => {
                let t = self.relative_time_s(time_s);
                if t > self.traj.end_time_s() {
                    return None;
                }
                let p = self.cursor.sample(&self.traj, t);
                Some((p, self.cursor.index()))
            }
        }
    }

    /// The last row.
    pub fn last_row(&self) -> TrajPoint {
        self.traj.row(self.traj.len() - 1)
    }
}
