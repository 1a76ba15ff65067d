//! The event log: arm, switches, trips with causes, refusals.

use super::theme::Theme;
use crate::app::AppState;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

/// Draw the newest lines that fit.
pub fn render(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let n = usize::from(area.height.saturating_sub(2));
    let lines: Vec<Line> = s
        .log
        .iter()
        .skip(s.log.len().saturating_sub(n))
        .map(
            |l| if l.contains("TRIP") { Line::from(Span::styled(l.clone(), t.alarm())) } else { Line::from(l.clone()) },
        )
        .collect();
    f.render_widget(Paragraph::new(lines).block(Block::bordered().title(Span::styled(" Events ", t.title()))), area);
}
