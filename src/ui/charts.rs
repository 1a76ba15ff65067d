//! Time series of angle and torque over the last seconds, the pendulum drawing and the
//! phase portrait.

use super::pendulum;
use super::theme::Theme;
use crate::app::{AppState, Channel};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::symbols::Marker;
use ratatui::text::Span;
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Map an angle into [−π/2, 3π/2): bottom (0) and top (π) both away from the edges.
fn chart_angle(theta: f64) -> f64 {
    (theta + FRAC_PI_2).rem_euclid(TAU) - FRAC_PI_2
}

/// Draw the middle row.
pub fn render_mid(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let draw_w = (area.height * 2 + 2).min(area.width / 3);
    let phase_w = if area.width >= 90 { area.width / 4 } else { 0 };
    let [charts, drawing, phase] =
        Layout::horizontal([Constraint::Min(20), Constraint::Length(draw_w), Constraint::Length(phase_w)]).areas(area);
    let [angle_area, torque_area] =
        Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(charts);
    angle_chart(f, angle_area, s, t);
    torque_chart(f, torque_area, s, t);
    pendulum::render(f, drawing, s, t);
    if phase_w > 0 {
        phase_portrait(f, phase, s, t);
    }
}

/// The angle axis: [−π/2, 3π/2] with down (0) and up (π) away from the edges.
const ANGLE_AXIS: [f64; 2] = [-FRAC_PI_2, 3.0 * FRAC_PI_2];
const ANGLE_LABELS: [&str; 5] = ["-π/2", "0", "π/2", "π", "3π/2"];
/// Fewer labels when the chart has fewer rows than labels (they are spaced evenly).
const ANGLE_LABELS_SHORT: [&str; 3] = ["-π/2", "π/2", "3π/2"];

fn angle_labels(area: Rect) -> Vec<&'static str> {
    if area.height >= 7 { ANGLE_LABELS.to_vec() } else { ANGLE_LABELS_SHORT.to_vec() }
}

fn angle_chart(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let w = s.window_s;
    let title = format!(" {} {}s{} ", s.channel.title(), w, if s.paused { " PAUSED" } else { "" });
    let block = Block::bordered().title(Span::styled(title, t.title()));
    if s.channel != Channel::Angle {
        let (series, style) = match s.channel {
            Channel::Velocity => (&s.velocity, t.angle()),
            Channel::Energy => (&s.energy, t.angle()),
            Channel::Tracking => (&s.tracking, t.angle()),
            Channel::Shadow => (&s.shadow, t.angle()),
            _ => (&s.timing, t.dim()),
        };
        let pts = series.points_within(w);
        let b = series.bounds_within(w);
        let (lo, hi) = series.range_within(w).unwrap_or((-1.0, 1.0));
        let (lo, hi) = if s.channel == Channel::Energy {
            (lo.min(0.0), hi.max(s.profile.goal_energy_j * 1.1))
        } else {
            let m = lo.abs().max(hi.abs()).max(1e-3) * 1.1;
            (-m, m)
        };
        let goal = [(b[0], s.profile.goal_energy_j), (b[1], s.profile.goal_energy_j)];
        let mut data =
            vec![Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(style).data(&pts)];
        if s.channel == Channel::Energy {
            data.push(
                Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(t.target()).data(&goal),
            );
        }
        let chart = Chart::new(data)
            .legend_position(None)
            .block(block)
            .x_axis(Axis::default().bounds(b))
            .y_axis(Axis::default().bounds([lo, hi]).labels([format!("{lo:.2}"), format!("{hi:.2}")]));
        f.render_widget(chart, area);
        return;
    }
    let pts: Vec<(f64, f64)> = s.angle.points_within(w).into_iter().map(|(x, y)| (x, chart_angle(y))).collect();
    let b = s.angle.bounds_within(w);
    let target = [(b[0], PI), (b[1], PI)];
    let data = vec![
        Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(t.target()).data(&target),
        Dataset::default().name("θ").marker(Marker::Braille).graph_type(GraphType::Line).style(t.angle()).data(&pts),
    ];
    let chart = Chart::new(data)
        .legend_position(None)
        .block(block)
        .x_axis(Axis::default().bounds(b))
        .y_axis(Axis::default().bounds(ANGLE_AXIS).labels(angle_labels(area)));
    f.render_widget(chart, area);
}

fn torque_chart(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let pts = s.torque.points_within(s.window_s);
    let meas = s.torque_measured.points_within(s.window_s);
    let b = s.torque.bounds_within(s.window_s);
    let lim = s.profile.torque_limit_nm;
    let (hi, lo) = ([(b[0], lim), (b[1], lim)], [(b[0], -lim), (b[1], -lim)]);
    let data = vec![
        Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(t.target()).data(&hi),
        Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(t.target()).data(&lo),
        Dataset::default().name("meas").marker(Marker::Braille).graph_type(GraphType::Line).style(t.dim()).data(&meas),
        Dataset::default().name("cmd").marker(Marker::Braille).graph_type(GraphType::Line).style(t.torque()).data(&pts),
    ];
    let title = vec![
        Span::styled(" τ [N·m] ", t.title()),
        Span::styled("cmd", t.torque()),
        Span::raw(" / "),
        Span::styled("meas ", t.dim()),
    ];
    let chart = Chart::new(data)
        .legend_position(None)
        .block(Block::bordered().title(ratatui::text::Line::from(title)))
        .x_axis(Axis::default().bounds(b))
        .y_axis(Axis::default().bounds([-lim * 1.1, lim * 1.1]).labels([format!("{:.1}", -lim), format!("{lim:.1}")]));
    f.render_widget(chart, area);
}

fn phase_portrait(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let pts: Vec<(f64, f64)> = s.phase.iter().map(|&(a, v)| (chart_angle(a), v)).collect();
    let vmax = s.profile.max_velocity_rad_s.min(12.0);
    let goal = [(PI, 0.0)];
    // the hand-over's region of attraction {x̄ᵀSx̄ ≤ ρ}, drawn around the top
    let ellipse: Vec<(f64, f64)> = s.roa.map(|e| e.boundary(96)).unwrap_or_default();
    let mut data = vec![
        Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(t.target()).data(&ellipse),
        Dataset::default().marker(Marker::Braille).graph_type(GraphType::Scatter).style(t.angle()).data(&pts),
        Dataset::default().marker(Marker::Block).graph_type(GraphType::Scatter).style(t.target()).data(&goal),
    ];
    if ellipse.is_empty() {
        data.remove(0);
    }
    // the acting TVLQR's funnel slice around its desired state
    let slice = s.funnel_slice();
    let funnel: Vec<(f64, f64)> = match (slice, &s.funnel) {
        (Some((k, _)), Some(f)) => f.boundary(k, 96).into_iter().map(|(a, v)| (chart_angle(a), v)).collect(),
        _ => Vec::new(),
    };
    if !funnel.is_empty() {
        data.insert(
            0,
            Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(t.torque()).data(&funnel),
        );
    }
    let title = match (slice, s.roa.is_some()) {
        (Some((k, _)), _) => format!(" phase θ/θ̇ ◯ funnel {k} "),
        (None, true) => " phase θ/θ̇ ◯ RoA ".to_string(),
        _ => " phase θ/θ̇ ".to_string(),
    };
    let chart = Chart::new(data)
        .block(Block::bordered().title(Span::styled(title, t.title())))
        .x_axis(Axis::default().bounds(ANGLE_AXIS).labels(ANGLE_LABELS))
        .y_axis(Axis::default().bounds([-vmax, vmax]).labels([format!("{:.0}", -vmax), format!("{vmax:.0}")]));
    f.render_widget(chart, area);
}
