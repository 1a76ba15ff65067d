//! Bar charts of the benchmark criteria across controllers (the reference's
//! `plot_benchmarks.py`): one panel per criterion, one horizontal bar per controller, one colour
//! per input file (so our results and the reference's `benchmark.yml` can share a figure).
//!
//! Counts are shown as a share of the iterations (as the reference's plot does); the frequency
//! on a log axis; infinite swing-up times and "no successful torque limit" are written out
//! instead of drawn.

use super::{PlotError, drawing_err};
use crate::analysis::report::NamedMetrics;
use plotters::coord::Shift;
use plotters::coord::ranged1d::SegmentValue;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One bar: controller, source file index, metrics.
#[derive(Debug, Clone)]
pub struct BarEntry {
    /// Label on the axis.
    pub label: String,
    /// Index of the input file (colour).
    pub source: usize,
    /// The values.
    pub metrics: NamedMetrics,
}

/// (key, title, as share of the iterations, log axis).
const PANELS: [(&str, &str, bool, bool); 8] = [
    ("frequency", "controller frequency [calls/s]", false, true),
    ("swingup_time", "swing-up time [s]", false, false),
    ("energy", "energy [J]", false, false),
    ("smoothness", "smoothness: std of Δτ [N·m]", false, false),
    ("consistency", "consistency [% of random starts]", true, false),
    ("robustness", "robustness [% of pushed runs]", true, false),
    ("sensitivity", "sensitivity [% of modified plants]", true, false),
    ("min_successful_torque", "min. successful torque limit [N·m]", false, false),
];

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

fn value(e: &BarEntry, key: &str, share: bool) -> Option<f64> {
    let v = e.metrics.get(key)?;
    if share {
        let it = e.metrics.get("iterations").filter(|i| *i > 0.0)?;
        Some(100.0 * v / it)
    } else {
        Some(v)
    }
}

/// Draw all panels into a PNG; `sources` names the input files (legend).
pub fn plot_bench(entries: &[BarEntry], sources: &[String], out: &Path) -> Result<(), PlotError> {
    if entries.is_empty() {
        return Err(PlotError::Input("no results to plot".into()));
    }
    let panel_h = (28 * entries.len() as u32 + 90).max(240);
    let root = super::backend(out, (1600, 4 * panel_h + 90)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing_err)?;
    let (head, body) = root.split_vertically(90);
    head.draw(&Text::new("Benchmark criteria", (20, 12), ("sans-serif", 26))).map_err(drawing_err)?;
    for (i, s) in sources.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        let y = 50;
        let x = 20 + 520 * i as i32;
        head.draw(&Rectangle::new([(x, y), (x + 24, y + 18)], c.filled())).map_err(drawing_err)?;
        head.draw(&Text::new(s.clone(), (x + 32, y), ("sans-serif", 17))).map_err(drawing_err)?;
    }
    for (area, panel) in body.split_evenly((4, 2)).iter().zip(PANELS) {
        draw_panel(area, entries, panel)?;
    }
    root.present().map_err(drawing_err)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[BarEntry],
    (key, title, share, log): (&str, &str, bool, bool),
) -> Result<(), PlotError> {
    let vals: Vec<Option<f64>> = entries.iter().map(|e| value(e, key, share)).collect();
    let finite_max = vals.iter().flatten().filter(|v| v.is_finite()).fold(0.0f64, |a, &b| a.max(b));
    let xmax = if share { 112.0 } else { (finite_max * 1.2).max(1e-9) };
    let n = entries.len();
    // segment 0 is at the bottom: list the first entry at the top
    let row = |i: usize| n - 1 - i;
    let labels: Vec<String> = entries.iter().rev().map(|e| e.label.clone()).collect();
    let fmt_y = |s: &SegmentValue<usize>| match s {
        SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => labels.get(*i).cloned().unwrap_or_default(),
        SegmentValue::Last => String::new(),
    };
    let mut builder = ChartBuilder::on(area);
    builder.caption(title, ("sans-serif", 19)).margin(10).x_label_area_size(30).y_label_area_size(190);
    if log {
        let lo = 1.0f64;
        let hi = (finite_max * 3.0).max(10.0);
        let mut chart = builder
            .build_cartesian_2d((lo..hi).log_scale(), (0..(n - 1).max(1)).into_segmented())
            .map_err(drawing_err)?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .light_line_style(TRANSPARENT)
            .y_labels(n)
            .y_label_formatter(&fmt_y)
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(drawing_err)?;
        let bars = vals.iter().enumerate().filter_map(|(i, v)| {
            let v = v.filter(|v| v.is_finite() && *v > lo)?;
            Some(bar(lo, v, row(i), COLOURS[entries[i].source % COLOURS.len()]))
        });
        chart.draw_series(bars).map_err(drawing_err)?;
        return Ok(());
    }
    let mut chart = builder.build_cartesian_2d(0.0..xmax, (0..(n - 1).max(1)).into_segmented()).map_err(drawing_err)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .light_line_style(TRANSPARENT)
        .y_labels(n)
        .y_label_formatter(&fmt_y)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(drawing_err)?;
    let bars = vals.iter().enumerate().filter_map(|(i, v)| {
        let v = v.filter(|v| v.is_finite())?;
        Some(bar(0.0, v, row(i), COLOURS[entries[i].source % COLOURS.len()]))
    });
    chart.draw_series(bars).map_err(drawing_err)?;
    chart.draw_series(notes(&vals, key, share, row)).map_err(drawing_err)?;
    Ok(())
}

/// The value written at the end of each bar (or where an infinite bar would be).
fn notes(
    vals: &[Option<f64>],
    key: &str,
    share: bool,
    row: impl Fn(usize) -> usize,
) -> Vec<Text<'static, (f64, SegmentValue<usize>), String>> {
    let style = TextStyle::from(("sans-serif", 13).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    vals.iter()
        .enumerate()
        .map(|(i, v)| {
            let text = match v {
                None => "n/a".to_string(),
                Some(x) if x.is_infinite() => if key == "min_successful_torque" { "none" } else { "inf" }.to_string(),
                Some(x) if share => format!("{x:.0}"),
                Some(x) => format!("{x:.3}"),
            };
            let x = v.filter(|x| x.is_finite()).unwrap_or(0.0);
            Text::new(text, (x, SegmentValue::CenterOf(row(i))), style.clone())
        })
        .collect()
}

fn bar<X: Clone>(x0: X, x1: X, i: usize, c: RGBColor) -> Rectangle<(X, SegmentValue<usize>)> {
    let mut r = Rectangle::new([(x0, SegmentValue::Exact(i)), (x1, SegmentValue::Exact(i + 1))], c.mix(0.85).filled());
    r.set_margin(4, 4, 0, 0);
    r
}
