//! The pendulum drawn on a canvas: the rod from the axis to the mass, the upright target.

use super::theme::Theme;
use crate::app::AppState;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;
use ratatui::text::Span;
use ratatui::widgets::Block;
use ratatui::widgets::canvas::{Canvas, Circle, Line};

/// Draw the pendulum at the latest angle.
pub fn render(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    if area.width < 6 || area.height < 4 {
        return;
    }
    let theta = s.latest.pos_rad;
    let (x, y) = (theta.sin(), -theta.cos());
    let (rod, target) = (t.angle().fg.unwrap_or_default(), t.target().fg.unwrap_or_default());
    let canvas = Canvas::default()
        .block(Block::bordered().title(Span::styled(" pendulum ", t.title())))
        .marker(Marker::Braille)
        .x_bounds([-1.25, 1.25])
        .y_bounds([-1.25, 1.25])
        .paint(move |ctx| {
            ctx.draw(&Line { x1: 0.0, y1: 0.0, x2: 0.0, y2: 1.0, color: target });
            ctx.draw(&Line { x1: 0.0, y1: 0.0, x2: x, y2: y, color: rod });
            ctx.draw(&Circle { x, y, radius: 0.12, color: rod });
        });
    f.render_widget(canvas, area);
}
