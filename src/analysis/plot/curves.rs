//! Learning curves of a training run (`curves.csv` from `pendulum train`, `docs/training.md`):
//! the training and evaluation returns, the share of evaluation episodes ending in the goal
//! (with the validation passes marked), and the critic's loss (log scale) over environment steps.

use super::{PlotError, drawing_err};
use plotters::prelude::*;
use std::path::Path;

/// The columns plotted, by name.
pub const COLUMNS: [&str; 6] =
    ["step", "train_return", "eval_mean_return", "eval_goal_fraction", "eval_passed", "critic_loss"];

/// A curve file's columns (step, train return, eval return, goal fraction, passed, critic loss).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Curves {
    /// One row per evaluation, in [`COLUMNS`] order.
    pub rows: Vec<[f64; 6]>,
}

/// Read `curves.csv` (located errors: file, line, column).
pub fn load_curves(path: &Path) -> Result<Curves, PlotError> {
    let p = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| PlotError::Input(format!("{p}: {e}")))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let idx: Vec<usize> = COLUMNS
        .iter()
        .map(|c| {
            header.iter().position(|h| h == c).ok_or_else(|| {
                PlotError::Input(format!(
                    "{p}:1: no column '{c}' (a learning curve from `pendulum train` has {})",
                    COLUMNS.join(", ")
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let mut row = [0.0; 6];
        for (k, &i) in idx.iter().enumerate() {
            let cell = cells.get(i).copied().unwrap_or("");
            row[k] = cell.trim().parse().map_err(|_| {
                PlotError::Input(format!("{p}:{}: column '{}' = '{cell}' is not a number", n + 2, COLUMNS[k]))
            })?;
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(PlotError::Input(format!("{p}: no evaluation rows (the run stopped before its first evaluation)")));
    }
    Ok(Curves { rows })
}

fn span(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        v.filter(|x| x.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// Draw the curves into `out` (PNG).
pub fn plot_curves(c: &Curves, title: &str, out: &Path) -> Result<(), PlotError> {
    let root = super::backend(out, (1200, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing_err)?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(drawing_err)?;
    let panels = root.split_evenly((3, 1));
    let x = span(c.rows.iter().map(|r| r[0]));
    let blue = RGBColor(31, 119, 180);
    let red = RGBColor(214, 39, 40);
    let green = RGBColor(44, 160, 44);
    let series = |k: usize| c.rows.iter().filter(|r| r[k].is_finite()).map(|r| (r[0], r[k])).collect::<Vec<_>>();
    // returns
    let y = span(c.rows.iter().flat_map(|r| [r[1], r[2]]));
    let mut ch = ChartBuilder::on(&panels[0])
        .margin(8)
        .x_label_area_size(22)
        .y_label_area_size(70)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(drawing_err)?;
    ch.configure_mesh().y_desc("return").label_style(("sans-serif", 15)).draw().map_err(drawing_err)?;
    ch.draw_series(LineSeries::new(series(1), blue.stroke_width(2)))
        .map_err(drawing_err)?
        .label("training (last 10 episodes)")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], blue.stroke_width(2)));
    ch.draw_series(LineSeries::new(series(2), red.stroke_width(2)))
        .map_err(drawing_err)?
        .label("evaluation (deterministic)")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], red.stroke_width(2)));
    ch.configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(drawing_err)?;
    // goal share, passes marked
    let mut ch = ChartBuilder::on(&panels[1])
        .margin(8)
        .x_label_area_size(22)
        .y_label_area_size(70)
        .build_cartesian_2d(x.0..x.1, -0.05..1.05)
        .map_err(drawing_err)?;
    ch.configure_mesh().y_desc("episodes in the goal").label_style(("sans-serif", 15)).draw().map_err(drawing_err)?;
    ch.draw_series(LineSeries::new(series(3), green.stroke_width(2))).map_err(drawing_err)?;
    ch.draw_series(c.rows.iter().filter(|r| r[4] > 0.5).map(|r| Circle::new((r[0], r[3]), 6, red.filled())))
        .map_err(drawing_err)?;
    // critic loss, log scale
    let losses: Vec<(f64, f64)> = series(5).into_iter().filter(|p| p.1 > 0.0).collect();
    let ly = span(losses.iter().map(|p| p.1.log10()));
    let mut ch = ChartBuilder::on(&panels[2])
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x.0..x.1, ly.0..ly.1)
        .map_err(drawing_err)?;
    ch.configure_mesh()
        .y_desc("log10 critic loss")
        .x_desc("environment steps")
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(drawing_err)?;
    ch.draw_series(LineSeries::new(losses.iter().map(|p| (p.0, p.1.log10())), blue.stroke_width(2)))
        .map_err(drawing_err)?;
    root.present().map_err(drawing_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_are_read_by_column_name_and_bad_cells_are_located() {
        let dir = tempfile::tempdir().expect("tempdir");
        let p = dir.path().join("curves.csv");
        std::fs::write(
            &p,
            format!(
                "{}\n1000,5,-10.5,-20,0.0,0,3.0e0,1,0.5,0.1,600,590\n2000,6,NaN,-5,1.0,1,1.0e0,1,0.5,0.1,600,590\n",
                crate::rl::run::CURVE_HEADER
            ),
        )
        .expect("write");
        let c = load_curves(&p).expect("reads");
        assert_eq!(c.rows.len(), 2);
        assert_eq!(c.rows[1][4], 1.0);
        assert!(c.rows[1][1].is_nan());
        let png = dir.path().join("c.png");
        plot_curves(&c, "t", &png).expect("draws");
        assert!(std::fs::metadata(&png).expect("written").len() > 1000);
        std::fs::write(&p, format!("{}\n1000,5,x,-20,0.0,0,3.0e0,1,0.5,0.1,600,590\n", crate::rl::run::CURVE_HEADER))
            .expect("write");
        let e = load_curves(&p).unwrap_err().to_string();
        assert!(e.ends_with("curves.csv:2: column 'train_return' = 'x' is not a number"), "{e}");
        std::fs::write(&p, "step,foo\n1,2\n").expect("write");
        assert!(load_curves(&p).unwrap_err().to_string().contains("no column 'train_return'"));
    }
}
