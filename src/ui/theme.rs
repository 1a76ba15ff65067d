//! Colours and emphasis; with `NO_COLOR` only bold/reverse remain.

use crate::telemetry::SessionState;
use ratatui::style::{Color, Modifier, Style};

/// The console's styles.
#[derive(Debug, Clone, Copy)]
pub struct Theme {
    color: bool,
}

impl Theme {
    /// Colours on or off.
    pub fn new(color: bool) -> Self {
        Self { color }
    }

    fn fg(&self, c: Color) -> Style {
        if self.color { Style::new().fg(c) } else { Style::new() }
    }

    /// Panel titles.
    pub fn title(&self) -> Style {
        Style::new().add_modifier(Modifier::BOLD)
    }

    /// Secondary text.
    pub fn dim(&self) -> Style {
        if self.color { Style::new().fg(Color::Gray) } else { Style::new() }
    }

    /// Highlighted list row.
    pub fn highlight(&self) -> Style {
        Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD)
    }

    /// A gauge's filled part.
    pub fn gauge(&self, warn: bool) -> Style {
        self.fg(if warn { Color::Yellow } else { Color::Cyan })
    }

    /// The angle trace.
    pub fn angle(&self) -> Style {
        self.fg(Color::Cyan)
    }

    /// The torque trace.
    pub fn torque(&self) -> Style {
        self.fg(Color::Magenta)
    }

    /// The target / limit lines.
    pub fn target(&self) -> Style {
        self.fg(Color::Green)
    }

    /// A passed check.
    pub fn ok(&self) -> Style {
        self.fg(Color::Green).add_modifier(Modifier::BOLD)
    }

    /// The alarm banner.
    pub fn alarm(&self) -> Style {
        let s = Style::new().add_modifier(Modifier::BOLD | Modifier::REVERSED);
        if self.color { Style::new().fg(Color::White).bg(Color::Red).add_modifier(Modifier::BOLD) } else { s }
    }

    /// The state badge in the status bar.
    pub fn state(&self, st: SessionState) -> Style {
        let base = Style::new().add_modifier(Modifier::BOLD | Modifier::REVERSED);
        if !self.color {
            return base;
        }
        let bg = match st {
            SessionState::Disarmed | SessionState::Stopped => Color::Blue,
            SessionState::Armed => Color::Yellow,
            SessionState::Running => Color::Green,
            SessionState::Fault(_) | SessionState::EStop(_) => Color::Red,
        };
        Style::new().fg(Color::Black).bg(bg).add_modifier(Modifier::BOLD)
    }
}

/// The state label shown in the status bar.
pub fn state_label(st: SessionState) -> &'static str {
    match st {
        SessionState::Disarmed => "DISARMED",
        SessionState::Armed => "ARMED",
        SessionState::Running => "RUNNING",
        SessionState::Stopped => "STOPPED",
        SessionState::Fault(_) => "FAULT",
        SessionState::EStop(_) => "E-STOP",
    }
}
