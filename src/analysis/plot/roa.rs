//! A region of attraction in the phase plane: the ellipses {x̄ᵀSx̄ ≤ level} around the top,
//! x̄ = [θ − π, θ̇] (the reference's `roa/plot.py` draws the estimate's ellipse the same way),
//! with marked points (a counterexample of the SOS screen).

use super::{PlotError, drawing_err};
use plotters::prelude::*;
use std::path::Path;

/// One ellipse to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct EllipseCurve {
    /// S, row-major.
    pub s: [f64; 4],
    /// The level.
    pub level: f64,
    /// Legend text.
    pub label: String,
    /// Dashed (a check) rather than solid (an estimate).
    pub dashed: bool,
}

/// The boundary x̄ᵀSx̄ = level as (x̄₀, x̄₁) points, closed.
fn boundary(e: &EllipseCurve, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as f64 / n as f64;
            let (c, s) = (phi.cos(), phi.sin());
            let q = e.s[0] * c * c + (e.s[1] + e.s[2]) * c * s + e.s[3] * s * s;
            let r = if q > 0.0 { (e.level / q).sqrt() } else { 0.0 };
            (r * c, r * s)
        })
        .collect()
}

/// Draw the ellipses and points ((x̄₀, x̄₁), label) into a PNG.
pub fn plot_roa(
    curves: &[EllipseCurve],
    points: &[([f64; 2], String)],
    title: &str,
    out: &Path,
) -> Result<(), PlotError> {
    if curves.iter().any(|c| !(c.level.is_finite() && c.level > 0.0 && c.s.iter().all(|v| v.is_finite()))) {
        return Err(PlotError::Input("an ellipse to plot has a non-positive or non-finite level".into()));
    }
    let lines: Vec<Vec<(f64, f64)>> = curves.iter().map(|c| boundary(c, 1440)).collect();
    let all = lines.iter().flatten().copied().chain(points.iter().map(|(p, _)| (p[0], p[1])));
    let (mut x, mut y) = (0.0f64, 0.0f64);
    for (a, b) in all {
        x = x.max(a.abs());
        y = y.max(b.abs());
    }
    let (x, y) = ((x * 1.15).max(1e-3), (y * 1.15).max(1e-3));
    let root = super::backend(out, (900, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing_err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(-x..x, -y..y)
        .map_err(drawing_err)?;
    chart
        .configure_mesh()
        .x_desc("θ − π [rad]")
        .y_desc("θ̇ [rad/s]")
        .label_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(drawing_err)?;
    let colours = [RGBColor(31, 119, 180), RGBColor(44, 160, 44), RGBColor(255, 127, 14), RGBColor(148, 103, 189)];
    for (k, (curve, line)) in curves.iter().zip(lines).enumerate() {
        let colour = colours[k % colours.len()];
        let style = colour.stroke_width(2);
        let anno = if curve.dashed {
            chart.draw_series(DashedLineSeries::new(line, 10, 6, style)).map_err(drawing_err)?
        } else {
            chart.draw_series(LineSeries::new(line, style)).map_err(drawing_err)?
        };
        anno.label(curve.label.clone()).legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
    }
    let red = RGBColor(214, 39, 40);
    for (p, label) in points {
        chart
            .draw_series(std::iter::once(Cross::new((p[0], p[1]), 7, red.stroke_width(2))))
            .map_err(drawing_err)?
            .label(label.clone())
            .legend(move |(x, y)| Cross::new((x + 10, y), 5, red.stroke_width(2)));
    }
    chart
        .draw_series(std::iter::once(Circle::new((0.0, 0.0), 4, BLACK.filled())))
        .map_err(drawing_err)?
        .label("the top [π, 0]")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(drawing_err)?;
    root.present().map_err(drawing_err)
}
