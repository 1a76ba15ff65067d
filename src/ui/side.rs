//! Left column: the controller list, the gamepad's state while a gamepad controller is loaded,
//! and the profile summary.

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
    let pad_h = if s.gamepad.is_some() { 6 } else { 0 };
    let [list_area, pad_area, prof_area] =
        Layout::vertical([Constraint::Min(4), Constraint::Length(pad_h), Constraint::Length(prof_h)]).areas(area);
    controllers(f, list_area, s, t);
    if let Some(pad) = &s.gamepad {
        gamepad(f, pad_area, &pad.snapshot(), t);
    }
    profile(f, prof_area, s, t);
}

/// The gamepad: connected or lost (with why), the stick as a bar, the buttons, the age of the
/// last event (a held stick sends none: age is not staleness).
fn gamepad(f: &mut Frame, area: Rect, g: &crate::input::GamepadSnapshot, t: &Theme) {
    let status = if g.connected {
        Span::styled("connected", t.ok())
    } else {
        Span::styled(format!("LOST: {}", g.error.as_deref().unwrap_or("not connected")), t.alarm())
    };
    let width = 11usize;
    let pos = (((g.stick + 1.0) / 2.0) * (width - 1) as f64).round().clamp(0.0, (width - 1) as f64) as usize;
    let bar: String = (0..width)
        .map(|i| {
            if i == pos {
                '●'
            } else if i == width / 2 {
                '┼'
            } else {
                '─'
            }
        })
        .collect();
    let on = |b: bool| if b { "■" } else { "□" };
    let take = g.take_over[0] && g.take_over[1];
    let lines = vec![
        Line::from(status),
        Line::from(format!("stick {bar} {:+.2}", g.stick)),
        Line::from(vec![
            Span::raw(format!("take-over {} {}", on(g.take_over[0]), on(g.take_over[1]))),
            Span::styled(if take { "  LQR" } else { "" }, t.target()),
            Span::styled(if g.estop { "  E-STOP" } else { "" }, t.alarm()),
            Span::styled(if g.enable { "  ENABLED" } else { "" }, t.ok()),
        ]),
        Line::from(Span::styled(format!("last event {:.1} s ago", g.age_s), t.dim())),
    ];
    let name: String = g.name.chars().take(area.width.saturating_sub(14) as usize).collect();
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(Span::styled(format!(" Gamepad {name} "), t.title()))),
        area,
    );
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
