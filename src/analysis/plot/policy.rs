//! The policy of a controller over the state space (the reference's `plot_policy`): the torque
//! commanded at each (θ, θ̇) of a grid over θ ∈ [−π, π] × θ̇ ∈ [−8, 8] rad/s, as a heatmap.
//!
//! Each cell is one call at time 0 on a freshly reset controller, so time-indexed controllers
//! show their policy at the start of their trajectory. A blue–white–red scale spans ±τmax; cells
//! where the controller gives no torque (an LQR outside its region) are grey, errors black.

use super::{PlotError, drawing_err};
use crate::controllers::{Controller, Measurement};
use crate::plant::State;
use plotters::prelude::*;
use std::f64::consts::PI;
use std::path::Path;

/// Commanded torques on a grid (row-major: velocity rows, position columns).
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyGrid {
    /// Cell centres in θ, rad.
    pub pos_rad: Vec<f64>,
    /// Cell centres in θ̇, rad/s.
    pub vel_rad_s: Vec<f64>,
    /// `Some(Some(τ))` a torque, `Some(None)` no output, `None` a controller error.
    pub torque_nm: Vec<Option<Option<f64>>>,
}

/// Evaluate the policy on an `n_pos × n_vel` grid over [−π, π] × [−vel_max, vel_max].
pub fn policy_grid(c: &mut dyn Controller, n_pos: usize, n_vel: usize, vel_max: f64) -> PolicyGrid {
    let centres = |n: usize, lo: f64, hi: f64| -> Vec<f64> {
        (0..n).map(|i| lo + (hi - lo) * (i as f64 + 0.5) / n as f64).collect()
    };
    let pos = centres(n_pos, -PI, PI);
    let vel = centres(n_vel, -vel_max, vel_max);
    let mut torque = Vec::with_capacity(n_pos * n_vel);
    for &v in &vel {
        for &p in &pos {
            let x = State::new(p, v);
            c.reset(&x);
            torque.push(c.control(&Measurement::of_state(&x, 0.0)).ok().map(|o| o.torque_nm));
        }
    }
    PolicyGrid { pos_rad: pos, vel_rad_s: vel, torque_nm: torque }
}

/// Blue (−limit) – white (0) – red (+limit).
pub fn diverging(tau: f64, limit: f64) -> RGBColor {
    let s = (tau / limit).clamp(-1.0, 1.0);
    let lerp = |a: u8, b: u8, t: f64| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
    let (white, red, blue) = ((247, 247, 247), (178, 24, 43), (33, 102, 172));
    let (to, t) = if s >= 0.0 { (red, s) } else { (blue, -s) };
    RGBColor(lerp(white.0, to.0, t), lerp(white.1, to.1, t), lerp(white.2, to.2, t))
}

fn cell_colour(v: Option<Option<f64>>, limit: f64) -> RGBColor {
    match v {
        Some(Some(t)) => diverging(t, limit),
        Some(None) => RGBColor(190, 190, 190),
        None => BLACK,
    }
}

/// Draw the heatmap with a colour bar into a PNG.
pub fn plot_policy(grid: &PolicyGrid, limit_nm: f64, title: &str, out: &Path) -> Result<(), PlotError> {
    let root = super::backend(out, (1100, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing_err)?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(drawing_err)?;
    let (main, bar) = root.split_horizontally(940);
    let vmax = grid.vel_rad_s.last().map_or(8.0, |v| v.abs() * 1.0) + half_step(&grid.vel_rad_s);
    let mut chart = ChartBuilder::on(&main)
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(-PI..PI, -vmax..vmax)
        .map_err(drawing_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("position θ [rad]  (0 down, ±π up)")
        .y_desc("velocity dθ/dt [rad/s]")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(drawing_err)?;
    let (hp, hv) = (half_step(&grid.pos_rad), half_step(&grid.vel_rad_s));
    let n_pos = grid.pos_rad.len();
    let cells = grid.torque_nm.iter().enumerate().map(|(i, &v)| {
        let (p, q) = (grid.pos_rad[i % n_pos], grid.vel_rad_s[i / n_pos]);
        Rectangle::new([(p - hp, q - hv), (p + hp, q + hv)], cell_colour(v, limit_nm).filled())
    });
    chart.draw_series(cells).map_err(drawing_err)?;
    colour_bar(&bar, limit_nm)
}

fn half_step(v: &[f64]) -> f64 {
    if v.len() >= 2 { (v[1] - v[0]) / 2.0 } else { 0.5 }
}

fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, limit: f64) -> Result<(), PlotError> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(12)
        .margin_bottom(62)
        .margin_right(10)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..1.0, -limit..limit)
        .map_err(drawing_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("torque [N·m]")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(drawing_err)?;
    let n = 200;
    let step = 2.0 * limit / f64::from(n);
    let bands = (0..n).map(|i| {
        let lo = -limit + step * f64::from(i);
        Rectangle::new([(0.0, lo), (1.0, lo + step)], diverging(lo + step / 2.0, limit).filled())
    });
    chart.draw_series(bands).map_err(drawing_err)?;
    let (_, h) = area.dim_in_pixel();
    let note = ("sans-serif", 14).into_font();
    area.draw(&Rectangle::new([(20, h as i32 - 40), (36, h as i32 - 24)], RGBColor(190, 190, 190).filled()))
        .map_err(drawing_err)?;
    area.draw(&Text::new("no output", (42, h as i32 - 40), note)).map_err(drawing_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::ZeroTorque;

    #[test]
    fn grid_and_colours() {
        let g = policy_grid(&mut ZeroTorque, 4, 3, 8.0);
        assert_eq!(g.torque_nm.len(), 12);
        assert!(g.torque_nm.iter().all(|t| *t == Some(Some(0.0))));
        assert!((g.pos_rad[0] + PI * 3.0 / 4.0).abs() < 1e-12);
        assert_eq!(diverging(0.0, 2.0), RGBColor(247, 247, 247));
        assert_eq!(diverging(5.0, 2.0), RGBColor(178, 24, 43));
        assert_eq!(diverging(-2.0, 2.0), RGBColor(33, 102, 172));
    }
}
