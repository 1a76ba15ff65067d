//! Overlays: the latched-state banner, the help screen and confirmations.

use super::theme::Theme;
use crate::app::keys::Binding;
use crate::app::{AppState, Confirm};
use ratatui::Frame;
use ratatui::layout::{Constraint, Flex, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Wrap};

/// A full-width alarm line.
pub fn banner(f: &mut Frame, area: Rect, text: &str, t: &Theme) {
    f.render_widget(Paragraph::new(Line::from(Span::styled(format!(" {text} "), t.alarm()))).style(t.alarm()), area);
}

/// A centred box `w_box` wide, as tall as `lines` need once wrapped to its inner width.
fn wrapped_box(area: Rect, w_box: u16, lines: &[Line]) -> Rect {
    let inner = usize::from(w_box.saturating_sub(2)).max(1);
    let rows: usize = lines.iter().map(|l| l.width().div_ceil(inner).max(1)).sum();
    centered(area, w_box, rows as u16 + 2)
}

fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let [row] = Layout::vertical([Constraint::Length(h.min(area.height))]).flex(Flex::Center).areas(area);
    let [cell] = Layout::horizontal([Constraint::Length(w.min(area.width))]).flex(Flex::Center).areas(row);
    cell
}

/// The help overlay.
pub fn help(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let k = |b| s.keys.key(b);
    let rows = [
        ("Space / Esc", "E-STOP (always; cannot be rebound)".to_string()),
        (&*k(Binding::Up), format!("/ {} or k/j: select a controller", k(Binding::Down))),
        (&*k(Binding::Load), "load the selected controller (confirm while running)".into()),
        (&*k(Binding::Arm), "arm: enable the motor at zero torque (confirm on hardware)".into()),
        (&*k(Binding::Start), "start the loaded controller".into()),
        (&*k(Binding::Stop), "stop: zero torque, motor stays enabled".into()),
        (&*k(Binding::Disarm), "disarm: disable the motor".into()),
        (&*k(Binding::Reset), "reset a latched fault / e-stop (only at rest)".into()),
        (&*k(Binding::KickPlus), format!("/ {}: kick the simulated pendulum ±", k(Binding::KickMinus))),
        (&*k(Binding::Plan), format!("plan a swing-up with '{}' in the background (offered as plan:…)", s.planner)),
        (&*k(Binding::Quit), "stop, disarm and quit".into()),
        (&*k(Binding::Preflight), "show / hide the pre-flight checks (can, virtual)".into()),
        (&*k(Binding::Unwind), "unwind: take whole turns off θ (disarmed, at rest; confirm)".into()),
        (&*k(Binding::Zero), "zero: set the encoder zero here (disarmed, at rest; confirm; CAN)".into()),
        (&*k(Binding::LogUp), format!("/ {}: scroll the event log back / forward", k(Binding::LogDown))),
        (
            &*k(Binding::Channel),
            format!(
                "/ {} / {}: chart signal (θ, θ̇, E, tracking, timing, model residual) / window / pause",
                k(Binding::Window),
                k(Binding::Pause)
            ),
        ),
        (&*k(Binding::Tune), "tune the loaded preset's numbers (disarmed; applied on the next arm)".into()),
        (&*k(Binding::Help), "show / hide this help".into()),
    ];
    let lines: Vec<Line> = rows
        .iter()
        .map(|(key, what)| Line::from(vec![Span::styled(format!("{key:>12}  "), t.title()), Span::raw(what.clone())]))
        .collect();
    // every line whole: as wide as the screen allows, wrapped below it
    let w_box = area.width.min(86);
    let r = wrapped_box(area, w_box, &lines);
    f.render_widget(Clear, r);
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(Span::styled(" Keys ", t.title()))),
        r,
    );
}

/// The pre-flight checks: one line per check, failures first in the alarm colour.
pub fn preflight(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let Some(p) = &s.preflight else { return };
    let w = p.checks.iter().map(|c| c.1.chars().count()).max().unwrap_or(0);
    let mut lines: Vec<Line> = p
        .checks
        .iter()
        .map(|(pass, name, value, bound)| {
            let verdict = if *pass { Span::styled("PASS ", t.ok()) } else { Span::styled("FAIL ", t.alarm()) };
            Line::from(vec![
                verdict,
                Span::styled(format!("{name:<w$}  "), t.title()),
                Span::raw(format!("{value}  [{bound}]")),
            ])
        })
        .collect();
    lines.push(Line::from(""));
    lines.push(Line::from(Span::styled(
        match (p.pass, p.overridden) {
            (true, _) => "all checks pass: arming allowed".to_string(),
            (false, true) => "checks FAILED, overridden by --override-preflight (recorded): arming allowed".to_string(),
            (false, false) => "checks FAILED: arming refused (fix, or restart with --override-preflight)".to_string(),
        },
        if p.pass { t.ok() } else { t.alarm() },
    )));
    lines.push(Line::from(Span::styled(
        format!("any key closes this; {} shows it again; Space/Esc: E-STOP", s.keys.key(Binding::Preflight)),
        t.title(),
    )));
    let w_box = area.width.saturating_sub(4).max(40);
    let r = wrapped_box(area, w_box, &lines);
    f.render_widget(Clear, r);
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(Span::styled(" Pre-flight ", t.title()))),
        r,
    );
}

/// The live-tuning editor of the loaded preset.
pub fn tune(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let Some(v) = &s.tune else { return };
    let mut lines: Vec<Line> = v
        .fields
        .iter()
        .enumerate()
        .map(|(i, (path, file))| {
            let now = v.value(i).unwrap_or(*file);
            let edited = now != *file;
            let mark = if i == v.selected { "›" } else { " " };
            let value = if edited { format!("{now}  (file: {file})") } else { format!("{now}") };
            let style = if i == v.selected { t.highlight() } else { ratatui::style::Style::new() };
            Line::from(vec![Span::styled(format!("{mark} {path:<18} "), style), Span::raw(value)])
        })
        .collect();
    lines.push(Line::from(""));
    lines.push(Line::from(format!("new value: {}▏", v.buffer)));
    if !v.message.is_empty() {
        lines.push(Line::from(Span::styled(v.message.clone(), t.title())));
    }
    lines.push(Line::from(Span::styled(
        format!(
            "↑/↓ select, digits ⏎ set, A apply (validated, before the next arm), W save as a new preset, {} close; Space/Esc: E-STOP",
            s.keys.key(Binding::Tune)
        ),
        t.dim(),
    )));
    let w_box = area.width.saturating_sub(4).clamp(40, 90);
    let r = wrapped_box(area, w_box, &lines);
    f.render_widget(Clear, r);
    let title = format!(" Tune '{}' (disarmed) ", v.preset);
    f.render_widget(
        Paragraph::new(lines).wrap(Wrap { trim: false }).block(Block::bordered().title(Span::styled(title, t.title()))),
        r,
    );
}

/// A y/n confirmation.
pub fn confirm(f: &mut Frame, area: Rect, c: &Confirm, s: &AppState, t: &Theme) {
    let q = match c {
        Confirm::Arm => format!(
            "Arm the REAL motor ({} on {})? It will be enabled at zero torque. If this program dies \
             (kill -9, a host crash), the motor keeps its last command: keep the hardware e-stop in reach.",
            s.profile.motor, s.profile.interface
        ),
        Confirm::Switch(name) => format!("Switch the running controller to '{name}' now?"),
        Confirm::Unwind(turns) => format!(
            "Unwind: take {turns} whole turn(s) off the angle (θ {:+.3} → {:+.3} rad)? The pendulum does not move; \
             the change is recorded.",
            s.latest.pos_rad,
            s.latest.pos_rad - *turns as f64 * std::f64::consts::TAU
        ),
        Confirm::Zero => format!(
            "Set the encoder zero here (θ {:+.4} rad becomes 0)? Only with the pendulum hanging still; recorded.",
            s.latest.pos_rad
        ),
    };
    let r = centered(area, 60, 8);
    f.render_widget(Clear, r);
    let text = vec![
        Line::from(q),
        Line::from(""),
        Line::from(Span::styled("y: yes    any other key: no    Space/Esc: E-STOP", t.title())),
    ];
    f.render_widget(
        Paragraph::new(text)
            .wrap(Wrap { trim: true })
            .block(Block::bordered().title(Span::styled(" Confirm ", t.alarm()))),
        r,
    );
}
