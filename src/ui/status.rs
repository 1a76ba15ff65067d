//! The status bar (state, controller, loop rate and jitter, motor round trip and misses,
//! recording, session time) and the key-hint line.

use super::theme::{Theme, state_label};
use crate::app::keys::Binding;
use crate::app::{AppState, Mode};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

fn human_bytes(b: u64) -> String {
    match b {
        b if b >= 1 << 20 => format!("{:.1} MB", b as f64 / f64::from(1 << 20)),
        b if b >= 1 << 10 => format!("{:.0} kB", b as f64 / 1024.0),
        b => format!("{b} B"),
    }
}

/// Draw the status bar (compact below 100 columns).
pub fn render(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let x = &s.latest;
    let st = &s.stats;
    let rec = match &s.recording {
        Some((file, size)) if area.width >= 120 => format!("rec {file} {}", human_bytes(*size)),
        Some((_, size)) => format!("rec {}", human_bytes(*size)),
        None => "rec off".into(),
    };
    // the loaded preset always; the acting law (e.g. lqr after the hand-over) while running
    let ctrl = if x.state.is_running() && x.controller != s.loaded {
        format!(" {} ({}) ", s.loaded, x.controller)
    } else {
        format!(" {} ", s.loaded)
    };
    let sep = || Span::styled("│", t.dim());
    let (badge, badge_style) = match s.mode {
        Mode::Sim => (" SIM ".to_string(), t.title()),
        Mode::Virtual => (" VIRTUAL ".to_string(), t.title()),
        Mode::Hardware => (format!(" HARDWARE {} ", s.profile.interface), t.alarm()),
    };
    // narrowest first: the state, then the badge, then the preset (a 20-column terminal still
    // shows the state)
    if area.width < 40 {
        let line = Line::from(vec![
            Span::styled(format!(" {} ", state_label(x.state)), t.state(x.state)),
            Span::styled(badge, badge_style),
        ]);
        f.render_widget(Paragraph::new(line), area);
        return;
    }
    let line = Line::from(vec![
        Span::styled(format!(" {} ", state_label(x.state)), t.state(x.state)),
        Span::styled(badge, badge_style),
        Span::raw(ctrl),
        sep(),
        Span::raw(format!(" {:.0}Hz j99 {:.0}µs ", st.rate_hz, st.jitter_p99_s * 1e6)),
        sep(),
        Span::raw(format!(" rt {:.0}µs miss {} ", x.round_trip_s * 1e6, x.missed_replies)),
        Span::raw(link_text(&x.link)),
        Span::raw(motor_text(x.temperature_c, x.motor_error_code)),
        roa_span(s, t),
        if x.shadow_rms_rad > s.profile.shadow_warn_rad {
            Span::styled(format!(" MODEL MISMATCH {:.3}rad ", x.shadow_rms_rad), t.alarm())
        } else {
            Span::styled(format!("model {:.3}rad ", x.shadow_rms_rad), t.dim())
        },
        sep(),
        Span::raw(format!(" {rec} ")),
        sep(),
        Span::raw(format!(" t {:.1}s", x.time_s)),
    ]);
    f.render_widget(Paragraph::new(line), area);
}

/// Draw the key hints (kicks only listed from 90 columns; all keys are in the help).
pub fn hints(f: &mut Frame, area: Rect, s: &AppState, t: &Theme) {
    let k = |b| s.keys.key(b);
    let mut text = format!(
        " {} arm {} start {} load {} stop {} disarm {} reset ",
        k(Binding::Arm),
        k(Binding::Start),
        k(Binding::Load),
        k(Binding::Stop),
        k(Binding::Disarm),
        k(Binding::Reset),
    );
    if area.width >= 90 {
        text += &format!("{}/{} kick {} plan ", k(Binding::KickPlus), k(Binding::KickMinus), k(Binding::Plan));
    }
    if s.preflight.is_some() && area.width >= 100 {
        text += &format!("{} pre-flight ", k(Binding::Preflight));
    }
    text += &format!("{} quit {} help", k(Binding::Quit), k(Binding::Help));
    let line = Line::from(vec![Span::styled(" Space/Esc E-STOP ", t.alarm()), Span::styled(text, t.dim())]);
    f.render_widget(Paragraph::new(line), area);
}

/// Inside or outside the acting TVLQR's funnel, or the loaded hand-over's region of attraction,
/// with V/ρ (nothing without either).
/// V/ρ of a state outside its ellipse: one decimal, `>99` far out.
fn outside_ratio(ratio: f64) -> String {
    if ratio < 100.0 { format!("{ratio:.1}") } else { ">99".into() }
}

fn roa_span(s: &AppState, t: &Theme) -> Span<'static> {
    if let Some((k, ratio)) = s.funnel_slice() {
        return if ratio <= 1.0 {
            Span::styled(format!("IN funnel@{k} V/ρ {ratio:.2} "), t.target())
        } else {
            Span::styled(format!("OUT OF FUNNEL@{k} V/ρ {} ", outside_ratio(ratio)), t.alarm())
        };
    }
    let Some(e) = s.roa else { return Span::raw("") };
    let ratio = e.level(s.latest.pos_rad, s.latest.vel_rad_s) / e.rho;
    if ratio <= 1.0 {
        Span::styled(format!("IN RoA V/ρ {ratio:.2} "), t.target())
    } else {
        Span::styled(format!("out of RoA V/ρ {} ", outside_ratio(ratio)), t.dim())
    }
}

/// The motor's own temperature and error code, where its replies carry them.
fn motor_text(temperature_c: Option<f64>, error_code: Option<u8>) -> String {
    let mut s = String::new();
    if let Some(t) = temperature_c {
        s += &format!("{t:.0}°C ");
    }
    match error_code {
        Some(0) => s += "err 0 ",
        Some(e) => s += &format!("ERR {e} "),
        None => {}
    }
    s
}

/// The link's missed, late and bad replies over the session, on a motor with a bus only.
fn link_text(l: &crate::actuator::LinkStats) -> String {
    if l.exchanges == 0 {
        return String::new();
    }
    format!("link {}/{} late {} bad {} ", l.missed, l.exchanges, l.stale, l.wrong_id + l.malformed)
}

#[cfg(test)]
mod link_tests {
    use super::link_text;
    use crate::actuator::LinkStats;

    #[test]
    fn link_counters_show_only_for_a_motor_on_a_bus() {
        assert_eq!(link_text(&LinkStats::default()), "");
        let l = LinkStats { exchanges: 1000, missed: 3, stale: 1, wrong_id: 2, malformed: 1 };
        assert_eq!(link_text(&l), "link 3/1000 late 1 bad 3 ");
        assert_eq!(super::motor_text(None, None), "", "6-byte replies carry neither");
        assert_eq!(super::motor_text(Some(41.6), Some(2)), "42°C ERR 2 ");
    }
}
