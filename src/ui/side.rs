//! Left column: the controller list and the profile summary.

use super::theme::Theme;
use crate::app::keys::Binding;
use crate::app::{AppState, Mode};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, List, ListItem, ListState, Paragraph};

/// Draw the left column.
pub fn render(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let prof_h = if area.height >= 20 { 9 } else { 6 };
    let [list_area, prof_area] = Layout::vertical([Constraint::Min(4), Constraint::Length(prof_h)]).areas(area);
    controllers(f, list_area, s, t);
    profile(f, prof_area, s, t);
}

fn controllers(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let items: Vec<ListItem> = s
        .presets
        .iter()
        .map(|p| {
            let mark = if p.name == s.loaded { "▶ " } else { "  " };
            ListItem::new(Line::from(vec![Span::raw(mark), Span::raw(p.name.clone())]))
        })
        .collect();
    let title = match &s.planning {
        Some((_, n, _)) => format!(" planning… it {n} "),
        None => format!(" Controllers ({} load) ", s.keys.key(Binding::Load)),
    };
    let list = List::new(items)
        .block(Block::bordered().title(Span::styled(title, t.title())))
        .highlight_style(t.highlight())
        .highlight_symbol("›");
    let mut st = ListState::default().with_selected(Some(s.selected));
    f.render_stateful_widget(list, area, &mut st);
}

fn profile(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let p = &s.profile;
    let mode = match s.mode {
        Mode::Sim => "SIM".to_string(),
        Mode::Hardware => format!("HW {}", p.interface),
        Mode::Virtual => "VIRTUAL CAN".to_string(),
    };
    let mut lines = vec![
        Line::from(vec![Span::styled(format!("{mode} "), t.title()), Span::raw(p.name.clone())]),
        Line::from(format!("m {:.4} kg  l {:.3} m", p.mass_kg, p.length_m)),
        Line::from(format!("b {:.3}  Fc {:.3}", p.damping_nms, p.coulomb_nm)),
        Line::from(format!("τmax {:.2} N·m  {:.0} Hz", p.torque_limit_nm, p.rate_hz)),
    ];
    if area.height >= 9 {
        lines.push(Line::from(format!("trip |θ̇| {:.1}  |θ| {:.1}", p.max_velocity_rad_s, p.max_position_rad)));
        lines.push(Line::from(p.motor.clone()));
        lines.push(Line::from(Span::styled(format!("hash {}", p.hash), t.dim())));
    }
    f.render_widget(Paragraph::new(lines).block(Block::bordered().title(Span::styled(" Profile ", t.title()))), area);
}
