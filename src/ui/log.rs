//! The event log: arm, switches, trips with causes, refusals.

use super::theme::Theme;
use crate::app::AppState;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

/// Draw the newest lines that fit, or older ones when scrolled back (PgUp/PgDn).
pub fn render(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let n = usize::from(area.height.saturating_sub(2));
    let end = s.log.len().saturating_sub(s.log_scroll.min(s.log.len()));
    let title = if s.log_scroll > 0 {
        format!(" Events (−{} lines; {} for the newest) ", s.log_scroll, s.keys.key(crate::app::keys::Binding::LogDown))
    } else {
        " Events ".to_string()
    };
    let lines: Vec<Line> = s
        .log
        .iter()
        .take(end)
        .skip(end.saturating_sub(n))
        .map(
            |l| if l.contains("TRIP") { Line::from(Span::styled(l.clone(), t.alarm())) } else { Line::from(l.clone()) },
        )
        .collect();
    f.render_widget(Paragraph::new(lines).block(Block::bordered().title(Span::styled(title, t.title()))), area);
}
