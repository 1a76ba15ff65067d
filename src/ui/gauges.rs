//! Live gauges: angle against the upright target, velocity against its trip, torque
//! against the limit, energy against the goal energy.
//!
//! One angle convention everywhere: θ is the motor's unwrapped angle, 0 hanging down, in
//! radians with the same quantity in degrees; the gauge fills as θ nears upright (any turn),
//! and `top` is the signed distance to the nearest upright, `|θ| lim` the position trip.

use super::theme::Theme;
use crate::app::AppState;
use crate::plant::wrap_pi;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::Span;
use ratatui::widgets::{Block, LineGauge};

/// Draw the gauges block.
pub fn render(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let block = Block::bordered().title(Span::styled(" Live ", t.title()));
    let inner = block.inner(area);
    f.render_widget(block, area);
    let rows = Layout::vertical([Constraint::Length(1); 4]).split(inner);
    let x = &s.latest;
    let p = &s.profile;
    let to_top = wrap_pi(x.pos_rad - std::f64::consts::PI);
    let items = [
        (
            1.0 - to_top.abs() / std::f64::consts::PI,
            format!(
                "θ {:+.3} rad ({:+.0}°) top {:+.0}° |θ| lim {:.1}",
                x.pos_rad,
                x.pos_rad.to_degrees(),
                to_top.to_degrees(),
                p.max_position_rad
            ),
            x.pos_rad.abs() > 0.9 * p.max_position_rad,
        ),
        (
            x.vel_rad_s.abs() / p.max_velocity_rad_s,
            format!("θ̇ {:+6.2} rad/s  trip {:.0}", x.vel_rad_s, p.max_velocity_rad_s),
            x.vel_rad_s.abs() > 0.8 * p.max_velocity_rad_s,
        ),
        (
            x.des_torque_nm.abs() / p.torque_limit_nm,
            format!("τ cmd {:+5.2} meas {:+5.2} / {:.2} N·m", x.des_torque_nm, x.torque_nm, p.torque_limit_nm),
            x.des_torque_nm.abs() >= 0.99 * p.torque_limit_nm,
        ),
        (
            x.energy_j / p.goal_energy_j,
            format!("E {:5.2} / {:.2} J", x.energy_j, p.goal_energy_j),
            x.energy_j > 1.2 * p.goal_energy_j,
        ),
    ];
    for (row, (ratio, label, warn)) in rows.iter().zip(items) {
        let g = LineGauge::default()
            .ratio(if ratio.is_finite() { ratio.clamp(0.0, 1.0) } else { 0.0 })
            .label(label)
            .filled_style(t.gauge(warn))
            .unfilled_style(t.dim())
            .filled_symbol("█")
            .unfilled_symbol("░");
        f.render_widget(g, *row);
    }
}
