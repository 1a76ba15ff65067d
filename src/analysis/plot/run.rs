//! Time series of a run: position, velocity and torque over time, measured (solid) and, when the
//! CSV has `des_*` columns, desired (dashed) — the reference's `swingup_*.pdf` /
//! `plot_timeseries`.
//!
//! Accepted CSVs: ours (`time,pos,vel,torque[,des_pos,des_vel,des_tau,...]`), trajectory files
//! and the reference's measured data (`time,position,velocity,torque`). Files without desired
//! columns are read with [`crate::traj::read_csv`] (with its located error messages); the
//! others by column name (`meas_*` and `des_*` accepted; `des_time` if present, else `time`;
//! empty or non-numeric cells are gaps).

use super::{PlotError, drawing_err};
use crate::traj::read_csv;
use plotters::prelude::*;
use std::path::Path;

/// The series of one run (desired ones may be absent).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunSeries {
    /// Time, s.
    pub time_s: Vec<f64>,
    /// Measured [position, velocity, torque].
    pub measured: [Vec<f64>; 3],
    /// Time of the desired samples, s.
    pub des_time_s: Vec<f64>,
    /// Desired [position, velocity, torque] (empty when absent).
    pub desired: [Vec<f64>; 3],
}

const NAMES: [[&str; 3]; 4] = [
    ["time", "meas_time", "t"],
    ["pos", "position", "meas_pos"],
    ["vel", "velocity", "meas_vel"],
    ["torque", "tau", "meas_tau"],
];
const DES: [&str; 4] = ["des_time", "des_pos", "des_vel", "des_tau"];

/// Read a run CSV.
pub fn load_run(path: &Path) -> Result<RunSeries, PlotError> {
    let text = std::fs::read_to_string(path).map_err(|e| PlotError::Input(format!("{}: {e}", path.display())))?;
    let header: Vec<String> =
        text.lines().next().unwrap_or_default().split(',').map(|h| h.trim().to_ascii_lowercase()).collect();
    if !header.iter().any(|h| h.starts_with("des_")) {
        let t = read_csv(path).map_err(|e| PlotError::Input(e.to_string()))?;
        let measured = [t.pos_rad().to_vec(), t.vel_rad_s().to_vec(), t.torque_nm().to_vec()];
        return Ok(RunSeries { time_s: t.time_s().to_vec(), measured, ..Default::default() });
    }
    let find = |names: &[&str]| header.iter().position(|h| names.contains(&h.as_str()));
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split(',').collect();
        for (i, col) in cols.iter_mut().enumerate() {
            col.push(cells.get(i).and_then(|c| c.trim().parse().ok()).unwrap_or(f64::NAN));
        }
    }
    let take = |i: Option<usize>| i.map(|i| cols[i].clone()).unwrap_or_default();
    let time_i = find(&NAMES[0]).ok_or_else(|| PlotError::Input(format!("{}: no 'time' column", path.display())))?;
    let des_time = find(&[DES[0]]).unwrap_or(time_i);
    Ok(RunSeries {
        time_s: take(Some(time_i)),
        measured: [take(find(&NAMES[1])), take(find(&NAMES[2])), take(find(&NAMES[3]))],
        des_time_s: take(Some(des_time)),
        desired: [take(find(&[DES[1]])), take(find(&[DES[2]])), take(find(&[DES[3]]))],
    })
}

fn finite_points(t: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
    t.iter().zip(v).filter(|(a, b)| a.is_finite() && b.is_finite()).map(|(&a, &b)| (a, b)).collect()
}

fn range(series: &[&[(f64, f64)]], pick: impl Fn(&(f64, f64)) -> f64) -> (f64, f64) {
    let (lo, hi) = series
        .iter()
        .flat_map(|s| s.iter())
        .map(pick)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad, hi + pad)
}

/// Draw the three panels of `run` into a PNG.
pub fn plot_run(run: &RunSeries, title: &str, out: &Path) -> Result<(), PlotError> {
    let root = super::backend(out, (1200, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing_err)?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(drawing_err)?;
    let panels = root.split_evenly((3, 1));
    let labels = ["position [rad]", "velocity [rad/s]", "torque [N·m]"];
    for (k, area) in panels.iter().enumerate() {
        let meas = finite_points(&run.time_s, &run.measured[k]);
        let des = finite_points(&run.des_time_s, &run.desired[k]);
        let (x0, x1) = range(&[&meas, &des], |p| p.0);
        let (y0, y1) = range(&[&meas, &des], |p| p.1);
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(if k == 2 { 40 } else { 22 })
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(drawing_err)?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(labels[k]).label_style(("sans-serif", 15)).light_line_style(RGBColor(235, 235, 235));
        if k == 2 {
            mesh.x_desc("time [s]");
        }
        mesh.draw().map_err(drawing_err)?;
        let blue = RGBColor(31, 119, 180);
        let red = RGBColor(214, 39, 40);
        chart
            .draw_series(LineSeries::new(meas, blue.stroke_width(2)))
            .map_err(drawing_err)?
            .label("measured")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], blue.stroke_width(2)));
        if !des.is_empty() {
            chart
                .draw_series(DashedLineSeries::new(des, 8, 5, red.stroke_width(2)))
                .map_err(drawing_err)?
                .label("desired")
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], red.stroke_width(2)));
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .draw()
                .map_err(drawing_err)?;
        }
    }
    root.present().map_err(drawing_err)
}
