//! Regions of attraction in the phase plane: ellipses {x̄ᵀSx̄ ≤ level} around their centres
//! (the top for the LQR's, x̄ = [θ − π, θ̇], as the reference's `lqr/roa/plot.py` draws them;
//! each knot of a nominal for a TVLQR funnel, as its `tvlqr/roa/plot.py` `plotFunnel`), with
//! lines (the nominal) and marked points (a counterexample of the SOS screen).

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
    /// The centre (x̄ = 0 there).
    pub center: [f64; 2],
}

/// What a phase-plane plot shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PhasePlot {
    /// Title.
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// The ellipses (one legend entry per distinct label, first kept).
    pub curves: Vec<EllipseCurve>,
    /// Lines (points, legend text).
    pub lines: Vec<(Vec<(f64, f64)>, String)>,
    /// Marked points (point, legend text).
    pub points: Vec<([f64; 2], String)>,
}

/// The boundary x̄ᵀSx̄ = level as (x̄₀, x̄₁) points around the curve's centre, closed.
fn boundary(e: &EllipseCurve, n: usize) -> Vec<(f64, f64)> {
    // RoaEllipse draws around the top [π, 0]; shift its points to the centre
    let ellipse = crate::controllers::RoaEllipse { s: e.s, rho: e.level };
    ellipse.boundary(n).into_iter().map(|(a, b)| (a - std::f64::consts::PI + e.center[0], b + e.center[1])).collect()
}

/// Draw the ellipses and points ((x̄₀, x̄₁), label) around the top into a PNG.
pub fn plot_roa(
    curves: &[EllipseCurve],
    points: &[([f64; 2], String)],
    title: &str,
    out: &Path,
) -> Result<(), PlotError> {
    let plot = PhasePlot {
        title: title.into(),
        x_label: "θ − π [rad]".into(),
        curves: curves.to_vec(),
        lines: Vec::new(),
        points: points.to_vec(),
    };
    plot_phase(&plot, out)
}

/// Draw a phase-plane plot into a PNG.
pub fn plot_phase(plot: &PhasePlot, out: &Path) -> Result<(), PlotError> {
    let (curves, points, title) = (&plot.curves, &plot.points, plot.title.as_str());
    if curves.iter().any(|c| !(c.level.is_finite() && c.level > 0.0 && c.s.iter().all(|v| v.is_finite()))) {
        return Err(PlotError::Input("an ellipse to plot has a non-positive or non-finite level".into()));
    }
    let lines: Vec<Vec<(f64, f64)>> = curves.iter().map(|c| boundary(c, 1440)).collect();
    let all = lines
        .iter()
        .flatten()
        .copied()
        .chain(plot.lines.iter().flat_map(|(l, _)| l.iter().copied()))
        .chain(points.iter().map(|(p, _)| (p[0], p[1])));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (a, b) in all.filter(|(a, b)| a.is_finite() && b.is_finite()) {
        (x0, x1, y0, y1) = (x0.min(a), x1.max(a), y0.min(b), y1.max(b));
    }
    if !x0.is_finite() {
        return Err(PlotError::Input("nothing to plot".into()));
    }
    let pad = |lo: f64, hi: f64| ((hi - lo) * 0.08).max(1e-3);
    let (px, py) = (pad(x0, x1), pad(y0, y1));
    let (x0, x1, y0, y1) = (x0 - px, x1 + px, y0 - py, y1 + py);
    let root = super::backend(out, (900, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing_err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(drawing_err)?;
    chart
        .configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc("θ̇ [rad/s]")
        .label_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(drawing_err)?;
    let colours = [RGBColor(31, 119, 180), RGBColor(44, 160, 44), RGBColor(255, 127, 14), RGBColor(148, 103, 189)];
    let mut labels: Vec<&str> = Vec::new();
    for (curve, line) in curves.iter().zip(lines) {
        let k = labels.iter().position(|l| *l == curve.label).unwrap_or(labels.len());
        let colour = colours[k % colours.len()];
        let style = colour.stroke_width(if curves.len() > 8 { 1 } else { 2 });
        let anno = if curve.dashed {
            chart.draw_series(DashedLineSeries::new(line, 10, 6, style)).map_err(drawing_err)?
        } else {
            chart.draw_series(LineSeries::new(line, style)).map_err(drawing_err)?
        };
        if k == labels.len() {
            labels.push(&curve.label);
            anno.label(curve.label.clone()).legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
        }
    }
    for (line, label) in &plot.lines {
        let style = BLACK.stroke_width(2);
        chart
            .draw_series(LineSeries::new(line.iter().copied(), style))
            .map_err(drawing_err)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
    }
    let red = RGBColor(214, 39, 40);
    for (p, label) in points {
        chart
            .draw_series(std::iter::once(Cross::new((p[0], p[1]), 7, red.stroke_width(2))))
            .map_err(drawing_err)?
            .label(label.clone())
            .legend(move |(x, y)| Cross::new((x + 10, y), 5, red.stroke_width(2)));
    }
    if plot.lines.is_empty() {
        chart
            .draw_series(std::iter::once(Circle::new((0.0, 0.0), 4, BLACK.filled())))
            .map_err(drawing_err)?
            .label("the top [π, 0]")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
    }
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
