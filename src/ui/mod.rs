//! The view: `render(&AppState, &mut Frame)`, one panel per file, pure (no I/O).
//!
//! Layout (80×24 and up): controllers and profile on the left; on the right a banner when
//! latched, the live gauges, the angle and torque charts with the pendulum drawing (and a
//! phase portrait from 110 columns), and the event log; key hints and the status bar at the
//! bottom. Colours are plain ANSI (readable on dark and light terminals) and are dropped
//! entirely with `NO_COLOR`.

mod charts;
mod gauges;
mod log;
mod overlay;
mod pendulum;
mod side;
mod status;
pub mod theme;

use crate::app::AppState;
use crate::app::update::banner;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout};

/// Draw the whole console.
pub fn render(f: &mut Frame, s: &AppState) {
    let t = theme::Theme::new(s.color);
    let area = f.area();
    let ban = banner(s.session_state(), s.latest.motor_enabled);
    // the status bar first: on a tiny terminal it is what remains (the state must show)
    let [ban_row, main, hints, status_row] = Layout::vertical([
        Constraint::Length(u16::from(ban.is_some())),
        Constraint::Min(0),
        Constraint::Length(u16::from(area.height >= 3)),
        Constraint::Length(1),
    ])
    .areas(area);
    if let Some(text) = &ban {
        overlay::banner(f, ban_row, text, &t); // full width: the whole sentence at 80 columns
    }
    if main.height < 6 {
        status::render(f, status_row, s, &t);
        return;
    }
    let left_w = if area.width >= 110 { 34 } else { 26 };
    let [left, right] = Layout::horizontal([Constraint::Length(left_w), Constraint::Min(30)]).areas(main);
    side::render(f, left, s, &t);
    let log_h = if main.height >= 30 { 8 } else { 4 };
    let [gauges_row, mid, log_row] =
        Layout::vertical([Constraint::Length(6), Constraint::Min(4), Constraint::Length(log_h)]).areas(right);
    gauges::render(f, gauges_row, s, &t);
    charts::render_mid(f, mid, s, &t);
    log::render(f, log_row, s, &t);
    status::hints(f, hints, s, &t);
    status::render(f, status_row, s, &t);
    if s.tune.is_some() {
        overlay::tune(f, area, s, &t);
    }
    if s.show_preflight {
        overlay::preflight(f, area, s, &t);
    }
    if s.help {
        overlay::help(f, area, s, &t);
    }
    if let Some(c) = &s.confirm {
        overlay::confirm(f, area, c, s, &t);
    }
}

#[cfg(test)]
mod tests;
