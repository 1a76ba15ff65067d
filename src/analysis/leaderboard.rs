//! The reference's two leaderboards (`docs/reference.md#leaderboards`, `SP/analysis/leaderboard.py`,
//! `leaderboard/simulation/`, `leaderboard/robustness/`).
//!
//! **Simulation leaderboard.** One 10 s swing-up per controller on the leaderboard plant
//! (m 0.57288, l 0.5, b 0.10, F_c 0.093, τmax 2.0, dt 0.01, RK4, from [0, 0], `int(tf/dt)` =
//! 1000 recorded steps), scored from the recorded (time, θ, θ̇, τ) with the first n − 1 samples:
//!
//! ```text
//! swingup_time    time of the start of the last contiguous run of samples with
//!                 |mod(θ, 2π) − π| < 0.02 and |θ̇| < 0.2 (has_to_stay; see below)
//! max_tau         max |τ|                       energy          Σ |Δθ_i · τ_i|
//! integ_tau       Σ |τ_i|·Δt_i                  tau_cost        Σ τ_i²·Δt_i        (R = 1)
//! tau_smoothness  std(diff(τ[:−1]))             velocity_cost   Σ θ̇_i²·Δt_i        (Q = 1)
//! success = swingup_time < T[−1]
//! score   = success · (1 − Σ_k w_k · metric_k / norm_k)
//! w    = {swingup_time 0.2, max_tau 0.1, energy 0.1, integ_tau 0.1, tau_cost 0.1, tau_smoothness 0.2, velocity_cost 0.2}
//! norm = {10, 2, 100, 20, 40, 4, 100}
//! ```
//!
//! `has_to_stay` exactly as the reference: with `n` the sorted indices inside the region, walk
//! from `n[len−2]` down to `n[1]` while `n[i] + 1 == n[i+1]`, keeping the last such `n[i]`;
//! otherwise (or with fewer than three indices) the index is the last sample, i.e. a failure.
//! The run does not have to reach the end of the data, and `n[0]` is never chosen.
//!
//! **Robustness leaderboard.** The benchmark's consistency, robustness, sensitivity and
//! torque-limit checks (100 iterations, no speed check, so the draws start with the consistency
//! starts), scored
//! `0.25·consistency/it + 0.25·robustness/it + 0.25·sensitivity/it + 0.25·(10 − min_successful_torque)/10`
//! (−∞ when no torque limit succeeds, as the reference's formula gives).

use super::benchmark::BenchResult;
use super::npmath::diff_std;
use std::f64::consts::PI;
use std::fmt::Write;

/// Weights of the simulation score, in the order of [`SimMetrics::values`].
pub const WEIGHTS: [f64; 7] = [0.2, 0.1, 0.1, 0.1, 0.1, 0.2, 0.2];
/// Normalisations of the simulation score, same order.
pub const NORMALISATION: [f64; 7] = [10.0, 2.0, 100.0, 20.0, 40.0, 4.0, 100.0];
/// Goal region of the leaderboard's swing-up time, [rad, rad/s].
pub const SWINGUP_EPS: [f64; 2] = [2e-2, 2e-1];

/// A recorded run: one sample per step.
#[derive(Debug, Clone, Copy)]
pub struct RunData<'a> {
    /// Time, s.
    pub time_s: &'a [f64],
    /// Angle, rad.
    pub pos_rad: &'a [f64],
    /// Velocity, rad/s.
    pub vel_rad_s: &'a [f64],
    /// Torque, N·m.
    pub torque_nm: &'a [f64],
}

/// `get_swingup_time(data, eps, has_to_stay)`; NaN for empty data.
pub fn swingup_time(d: &RunData<'_>, eps: [f64; 2], has_to_stay: bool) -> f64 {
    let Some(last) = d.time_s.len().checked_sub(1) else {
        return f64::NAN;
    };
    let n: Vec<usize> = (0..d.time_s.len())
        .filter(|&i| (d.pos_rad[i].rem_euclid(2.0 * PI) - PI).abs() < eps[0] && d.vel_rad_s[i].abs() < eps[1])
        .collect();
    let mut index = last;
    if has_to_stay {
        for i in (1..n.len().saturating_sub(1)).rev() {
            if n[i] + 1 == n[i + 1] {
                index = n[i];
            } else {
                break;
            }
        }
    } else if let Some(&first) = n.first() {
        index = first;
    }
    d.time_s[index]
}

/// The seven metrics and the score of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimMetrics {
    /// swingup_time < T[−1].
    pub success: bool,
    /// s.
    pub swingup_time: f64,
    /// N·m.
    pub max_tau: f64,
    /// J.
    pub energy: f64,
    /// N·m·s.
    pub integ_tau: f64,
    /// N²·m²·s.
    pub tau_cost: f64,
    /// N·m.
    pub tau_smoothness: f64,
    /// rad²/s.
    pub velocity_cost: f64,
    /// The "RealAI" score.
    pub score: f64,
}

impl SimMetrics {
    /// Metric values in the order of [`WEIGHTS`].
    pub fn values(&self) -> [f64; 7] {
        [
            self.swingup_time,
            self.max_tau,
            self.energy,
            self.integ_tau,
            self.tau_cost,
            self.tau_smoothness,
            self.velocity_cost,
        ]
    }
}

/// Score one recorded run (at least two samples).
pub fn sim_metrics(d: &RunData<'_>) -> SimMetrics {
    let n = d.time_s.len();
    let m = n.saturating_sub(1);
    let dt = |i: usize| d.time_s[i + 1] - d.time_s[i];
    let sum = |f: &dyn Fn(usize) -> f64| (0..m).map(f).sum::<f64>();
    let swingup = swingup_time(d, SWINGUP_EPS, true);
    let mut out = SimMetrics {
        success: n > 0 && swingup < d.time_s[n - 1],
        swingup_time: swingup,
        max_tau: d.torque_nm.iter().fold(0.0, |a, t| a.max(t.abs())),
        energy: sum(&|i| ((d.pos_rad[i + 1] - d.pos_rad[i]) * d.torque_nm[i]).abs()),
        integ_tau: sum(&|i| d.torque_nm[i].abs() * dt(i)),
        tau_cost: sum(&|i| d.torque_nm[i] * dt(i) * d.torque_nm[i]),
        tau_smoothness: diff_std(&d.torque_nm[..m]),
        velocity_cost: sum(&|i| d.vel_rad_s[i] * dt(i) * d.vel_rad_s[i]),
        score: 0.0,
    };
    let penalty: f64 = out.values().iter().zip(WEIGHTS).zip(NORMALISATION).map(|((v, w), n)| w * v / n).sum();
    out.score = if out.success { 1.0 - penalty } else { 0.0 };
    out
}

/// The robustness leaderboard's score of a benchmark result.
pub fn robustness_score(r: &BenchResult) -> f64 {
    let it = f64::from(r.iterations);
    0.25 * f64::from(r.consistency) / it
        + 0.25 * f64::from(r.robustness) / it
        + 0.25 * f64::from(r.sensitivity) / it
        + 0.25 * (10.0 - r.min_successful_torque) / 10.0
}

/// One row of the simulation leaderboard.
#[derive(Debug, Clone)]
pub struct SimEntry {
    /// Preset name.
    pub name: String,
    /// Preset description.
    pub description: String,
    /// Metrics and score.
    pub metrics: SimMetrics,
}

const SIM_HEADER: [&str; 11] = [
    "Controller",
    "Short Controller Description",
    "Swingup Success",
    "Swingup Time [s]",
    "Energy [J]",
    "Max. Torque [Nm]",
    "Integrated Torque [Nms]",
    "Torque Cost [N²m²]",
    "Torque Smoothness [Nm]",
    "Velocity Cost [m²/s²]",
    "RealAI Score",
];

fn sorted_by<T>(rows: &[T], key: impl Fn(&T) -> f64) -> Vec<&T> {
    let mut v: Vec<&T> = rows.iter().collect();
    v.sort_by(|a, b| key(b).total_cmp(&key(a)));
    v
}

fn sim_cells(e: &SimEntry, full: bool) -> Vec<String> {
    let m = &e.metrics;
    let r = |x: f64, d: usize| if full { format!("{x}") } else { format!("{x:.d$}") };
    vec![
        e.name.clone(),
        e.description.clone(),
        format!("{}/1", u8::from(m.success)),
        r(m.swingup_time, 2),
        r(m.energy, 2),
        r(m.max_tau, 2),
        r(m.integ_tau, 2),
        r(m.tau_cost, 2),
        r(m.tau_smoothness, 3),
        r(m.velocity_cost, 2),
        r(m.score, 3),
    ]
}

/// One row of the robustness leaderboard.
#[derive(Debug, Clone)]
pub struct RobustEntry {
    /// Preset name.
    pub name: String,
    /// The benchmark result (consistency, robustness, sensitivity, torque limits).
    pub result: BenchResult,
}

const ROBUST_HEADER: [&str; 6] = [
    "Controller",
    "Consistency [%]",
    "Robustness [%]",
    "Sensitivity [%]",
    "Min. Torque [Nm]",
    "Overall Robustness Score",
];

fn robust_cells(e: &RobustEntry, full: bool) -> Vec<String> {
    let r = &e.result;
    let pct = |n: u32| format!("{:.0}", 100.0 * f64::from(n) / f64::from(r.iterations));
    let score = robustness_score(r);
    vec![
        e.name.clone(),
        pct(r.consistency),
        pct(r.robustness),
        pct(r.sensitivity),
        format!("{}", r.min_successful_torque),
        if full { format!("{score}") } else { format!("{score:.3}") },
    ]
}

fn markdown(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
    for r in rows {
        let cells: Vec<String> = r.iter().map(|c| c.replace('|', "\\|")).collect();
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
    s
}

fn csv_field(f: &str) -> String {
    if f.contains([',', '"', '\n']) { format!("\"{}\"", f.replace('"', "\"\"")) } else { f.to_string() }
}

fn csv(header: &[&str], rows: &[Vec<String>]) -> String {
    let line = |cells: Vec<String>| cells.iter().map(|c| csv_field(c)).collect::<Vec<_>>().join(",") + "\n";
    let mut s = line(header.iter().map(|h| h.to_string()).collect());
    for r in rows {
        s += &line(r.clone());
    }
    s
}

/// The simulation leaderboard as (Markdown, CSV), sorted by score (best first).
pub fn simulation_tables(entries: &[SimEntry]) -> (String, String) {
    let sorted = sorted_by(entries, |e| e.metrics.score);
    let md: Vec<_> = sorted.iter().map(|e| sim_cells(e, false)).collect();
    let full: Vec<_> = sorted.iter().map(|e| sim_cells(e, true)).collect();
    (markdown(&SIM_HEADER, &md), csv(&SIM_HEADER, &full))
}

/// The robustness leaderboard as (Markdown, CSV), sorted by score (best first).
pub fn robustness_tables(entries: &[RobustEntry]) -> (String, String) {
    let sorted = sorted_by(entries, |e| robustness_score(&e.result));
    let md: Vec<_> = sorted.iter().map(|e| robust_cells(e, false)).collect();
    let full: Vec<_> = sorted.iter().map(|e| robust_cells(e, true)).collect();
    (markdown(&ROBUST_HEADER, &md), csv(&ROBUST_HEADER, &full))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(pos: &[f64], vel: &[f64]) -> (Vec<f64>, Vec<f64>) {
        ((0..pos.len()).map(|i| 0.01 * (i + 1) as f64).collect(), vel.to_vec())
    }

    #[test]
    fn swingup_time_has_to_stay_quirks() {
        let up = PI;
        let pos = [0.0, up, 0.0, up, up, up, 0.0];
        let (t, vel) = data(&pos, &[0.0; 7]);
        let tau = [0.0; 7];
        let d = RunData { time_s: &t, pos_rad: &pos, vel_rad_s: &vel, torque_nm: &tau };
        assert_eq!(swingup_time(&d, SWINGUP_EPS, false), t[1], "first entry");
        assert_eq!(swingup_time(&d, SWINGUP_EPS, true), t[3], "last contiguous run, need not reach the end");
        let pos2 = [0.0, up, up, 0.0];
        let (t2, vel2) = data(&pos2, &[0.0; 4]);
        let d2 = RunData { time_s: &t2, pos_rad: &pos2, vel_rad_s: &vel2, torque_nm: &tau[..4] };
        assert_eq!(swingup_time(&d2, SWINGUP_EPS, true), t2[3], "a run of two gives the last sample");
        assert!(!sim_metrics(&d2).success);
    }

    #[test]
    fn metrics_of_a_constant_torque() {
        let t = [0.0, 0.5, 1.0];
        let pos = [0.0, 1.0, 3.0];
        let vel = [2.0, 2.0, 2.0];
        let tau = [1.0, -1.0, 5.0];
        let m = sim_metrics(&RunData { time_s: &t, pos_rad: &pos, vel_rad_s: &vel, torque_nm: &tau });
        assert_eq!((m.max_tau, m.energy, m.integ_tau, m.tau_cost, m.velocity_cost), (5.0, 3.0, 1.0, 1.0, 4.0));
        assert_eq!(m.tau_smoothness, 0.0, "std of one difference");
        assert_eq!(m.score, 0.0, "no swing-up, no score");
    }
}
