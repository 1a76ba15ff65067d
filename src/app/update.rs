//! The pure update: (state, event) → state', actions. Keys are interpreted here except the
//! e-stop, which the input task has already sent straight to the latch.

use super::app_state::{AppState, Confirm, Mode, PreflightView};
use super::keys::{Binding, is_estop};
use crate::plant::wrap_pi;
use crate::runtime::config::DEFAULT_REST_VELOCITY_RAD_S;
use crate::telemetry::{EventKind, LoopStats, SessionEvent, SessionState, Telemetry};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Inputs of the update.
#[derive(Debug, Clone)]
// Events are built and consumed at once (≤ 30 ticks a second); boxing the large Tick would add
// an allocation per frame for nothing.
#[allow(clippy::large_enum_variant)]
pub enum AppEvent {
    /// A key press.
    Key(KeyEvent),
    /// The latest telemetry and statistics (≤ 30 per second).
    Tick(Telemetry, LoopStats),
    /// An entry of the session's event log.
    Session(SessionEvent),
    /// The recording file grew to this size.
    Recording(u64),
    /// A planning job finished iteration `n` with this cost.
    PlanProgress(usize, f64),
    /// A planning job ended: the controller entry it offers, or why it failed.
    PlanDone(Result<String, String>),
}

/// What the console asks the session to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Arm.
    Arm,
    /// Start.
    Start,
    /// Stop.
    Stop,
    /// Disarm.
    Disarm,
    /// Reset a latched fault.
    Reset,
    /// E-stop (already latched by the input task; sent again as a command).
    EStop,
    /// Load this preset.
    Load(String),
    /// External torque pulse (sim), N·m for s.
    Kick(f64, f64),
    /// Stop, disarm and leave.
    Quit,
    /// Start a planning job with this planner preset.
    Plan(String),
    /// Take whole turns off the angle.
    Unwind,
    /// Set the encoder zero.
    Zero,
    /// Open the tuning editor for the loaded preset (the console reads the file).
    TuneOpen,
    /// Validate, build and switch to the loaded preset with these edits.
    TuneApply(String, Vec<(String, f64)>),
    /// Save the loaded preset with these edits as a new preset file.
    TuneSave(String, Vec<(String, f64)>),
}

/// Kick torque and duration (simulation).
pub const KICK: (f64, f64) = (0.8, 0.15);

/// Apply one event.
pub fn update(s: &mut AppState, ev: AppEvent) -> Vec<Action> {
    match ev {
        AppEvent::Key(k) => on_key(s, k),
        AppEvent::Tick(t, stats) => {
            on_tick(s, t, stats);
            Vec::new()
        }
        AppEvent::Session(e) => {
            s.log_line(describe(&e));
            Vec::new()
        }
        AppEvent::PlanProgress(n, cost) => {
            if let Some(p) = &mut s.planning {
                (p.1, p.2) = (n, cost);
            }
            Vec::new()
        }
        AppEvent::PlanDone(result) => {
            let planner = s.planning.take().map_or_else(String::new, |p| p.0);
            match result {
                Ok(entry) => {
                    if !s.presets.iter().any(|p| p.name == entry) {
                        s.presets.push(super::app_state::PresetEntry {
                            name: entry.clone(),
                            kind: "tvlqr".into(),
                            description: format!("TVLQR along the trajectory planned by '{planner}'"),
                        });
                    }
                    s.log_line(format!("plan ready: '{entry}' (select it and load)"));
                }
                Err(why) => s.log_line(format!("plan '{planner}' failed: {why}")),
            }
            Vec::new()
        }
        AppEvent::Recording(bytes) => {
            if let Some(r) = &mut s.recording {
                r.1 = bytes;
            }
            Vec::new()
        }
    }
}

fn on_tick(s: &mut AppState, t: Telemetry, stats: LoopStats) {
    if t.state.is_running() && s.latest.state.is_running() && t.controller != s.latest.controller {
        s.log_line(format!("{:7.2} s  hand-over {} → {}", t.time_s, s.latest.controller, t.controller));
    }
    s.latest = t;
    s.stats = stats;
    if s.paused {
        return; // the gauges read `latest`; the charts and the phase portrait stay as they were
    }
    s.angle.push(t.time_s, t.pos_rad);
    s.torque.push(t.time_s, t.des_torque_nm);
    s.torque_measured.push(t.time_s, t.torque_nm);
    s.velocity.push(t.time_s, t.vel_rad_s);
    s.energy.push(t.time_s, t.energy_j);
    s.tracking
        .push(t.time_s, if t.kp > 0.0 || t.des_pos_rad != 0.0 { wrap_pi(t.pos_rad - t.des_pos_rad) } else { 0.0 });
    s.timing.push(t.time_s, t.period_error_s * 1e6);
    s.shadow.push(t.time_s, t.shadow_residual_rad);
    if s.phase.len() == 300 {
        s.phase.pop_front();
    }
    s.phase.push_back((wrap_pi(t.pos_rad), t.vel_rad_s));
}

fn on_key(s: &mut AppState, k: KeyEvent) -> Vec<Action> {
    if is_estop(k.code) {
        s.confirm = None;
        return vec![Action::EStop];
    }
    if k.code == KeyCode::Char('c') && k.modifiers.contains(KeyModifiers::CONTROL) {
        s.quitting = true;
        return vec![Action::EStop, Action::Quit];
    }
    if s.tune.is_some() && s.confirm.is_none() {
        return on_tune_key(s, k);
    }
    if s.show_preflight && s.confirm.is_none() && s.keys.binding(k.code) != Some(Binding::Arm) {
        s.show_preflight = false; // a modal: any key closes it (the e-stop keys act above)
        return Vec::new();
    }
    if let Some(c) = s.confirm.take() {
        return match (k.code, c) {
            (KeyCode::Char('y' | 'Y'), Confirm::Arm) => vec![Action::Arm],
            (KeyCode::Char('y' | 'Y'), Confirm::Switch(name)) => load(s, name),
            (KeyCode::Char('y' | 'Y'), Confirm::Unwind(_)) => vec![Action::Unwind],
            (KeyCode::Char('y' | 'Y'), Confirm::Zero) => vec![Action::Zero],
            _ => {
                s.log_line("cancelled".into());
                Vec::new()
            }
        };
    }
    let Some(b) = s.keys.binding(k.code) else { return Vec::new() };
    on_binding(s, b)
}

fn load(s: &mut AppState, name: String) -> Vec<Action> {
    // the first of overlapping loads remembers what the session really has
    if s.loading_from.is_none() {
        s.loading_from = Some(s.loaded.clone());
    }
    s.loaded = name.clone();
    vec![Action::Load(name)]
}

fn on_binding(s: &mut AppState, b: Binding) -> Vec<Action> {
    let state = s.session_state();
    match b {
        Binding::Up => s.selected = s.selected.saturating_sub(1),
        Binding::Down => s.selected = (s.selected + 1).min(s.presets.len().saturating_sub(1)),
        Binding::Help => s.help = !s.help,
        Binding::Tune if state != SessionState::Disarmed => {
            s.log_line("tune: disarm first (presets are tuned while disarmed, applied on the next arm)".into());
        }
        Binding::Tune if s.loaded == "none" || s.loaded.starts_with("plan:") => {
            s.log_line(format!("tune: '{}' is not a preset file", s.loaded));
        }
        Binding::Tune => return vec![Action::TuneOpen],
        Binding::Channel => s.channel = s.channel.next(),
        Binding::Window => {
            let i = super::app_state::WINDOWS_S.iter().position(|w| *w == s.window_s).unwrap_or(0);
            s.window_s = super::app_state::WINDOWS_S[(i + 1) % super::app_state::WINDOWS_S.len()];
        }
        Binding::Pause => s.paused = !s.paused,
        Binding::LogUp => s.log_scroll = (s.log_scroll + 3).min(s.log.len().saturating_sub(1)),
        Binding::LogDown => s.log_scroll = s.log_scroll.saturating_sub(3),
        Binding::Plan if s.planning.is_some() => s.log_line("a plan is already running".into()),
        Binding::Plan => {
            s.planning = Some((s.planner.clone(), 0, f64::NAN));
            s.log_line(format!("planning with '{}' …", s.planner));
            return vec![Action::Plan(s.planner.clone())];
        }
        Binding::Unwind | Binding::Zero if s.latest.motor_enabled || state.is_running() => {
            s.log_line(format!("{}: disarm first (the motor must be disabled)", b.name()));
        }
        Binding::Unwind | Binding::Zero if s.latest.vel_rad_s.abs() >= DEFAULT_REST_VELOCITY_RAD_S => {
            s.log_line(format!(
                "{}: wait until the pendulum is at rest (|θ̇| < {DEFAULT_REST_VELOCITY_RAD_S} rad/s)",
                b.name()
            ));
        }
        Binding::Unwind => {
            let turns = (s.latest.pos_rad / std::f64::consts::TAU).round() as i64;
            if turns == 0 {
                s.log_line("unwind: nothing to unwind (θ within ±π of zero)".into());
            } else {
                s.confirm = Some(Confirm::Unwind(turns));
            }
        }
        Binding::Zero if s.mode == Mode::Sim => s.log_line("zero: the simulated motor has no encoder to zero".into()),
        Binding::Zero => s.confirm = Some(Confirm::Zero),
        Binding::Preflight if s.preflight.is_none() => {
            s.log_line("no pre-flight: the simulated motor has no bench to check".into())
        }
        Binding::Preflight => s.show_preflight = !s.show_preflight,
        Binding::Arm if s.preflight.as_ref().is_some_and(PreflightView::blocks_arm) => {
            let failed = s.preflight.as_ref().map_or(0, |p| p.checks.iter().filter(|c| !c.0).count());
            s.show_preflight = true;
            s.log_line(format!(
                "arm refused: {failed} pre-flight check(s) failed (see the pre-flight screen; restart with \
                 --override-preflight to arm anyway, recorded)"
            ));
        }
        Binding::Arm if s.mode == Mode::Hardware => {
            s.confirm = Some(Confirm::Arm);
        }
        Binding::Arm => return vec![Action::Arm],
        Binding::Start => return vec![Action::Start],
        Binding::Stop => return vec![Action::Stop],
        Binding::Disarm => return vec![Action::Disarm],
        Binding::Load => {
            let Some(name) = s.selected_name().map(str::to_string) else { return Vec::new() };
            if name == s.loaded {
                s.log_line(format!("'{name}' is already loaded"));
            } else if state.is_running() {
                s.confirm = Some(Confirm::Switch(name));
            } else {
                return load(s, name);
            }
        }
        Binding::Reset => {
            if state.fault().is_none() {
                s.log_line("reset: nothing latched".into());
            } else if s.latest.vel_rad_s.abs() >= DEFAULT_REST_VELOCITY_RAD_S || s.latest.motor_enabled {
                s.log_line(format!(
                    "reset refused: wait until the pendulum is at rest (|θ̇| < {DEFAULT_REST_VELOCITY_RAD_S} rad/s)"
                ));
            } else {
                return vec![Action::Reset];
            }
        }
        Binding::KickPlus | Binding::KickMinus if s.mode != Mode::Sim => {
            s.log_line("kicks exist only in simulation".into());
        }
        Binding::KickPlus | Binding::KickMinus => {
            let torque_nm = if b == Binding::KickPlus { KICK.0 } else { -KICK.0 };
            s.log_line(format!("{:7.2} s  kick {torque_nm:+.2} N·m for {} s", s.latest.time_s, KICK.1));
            return vec![Action::Kick(torque_nm, KICK.1)];
        }
        Binding::Quit => {
            s.quitting = true;
            return match state {
                SessionState::Running => vec![Action::Stop, Action::Disarm, Action::Quit],
                SessionState::Armed | SessionState::Stopped => vec![Action::Disarm, Action::Quit],
                _ => vec![Action::Quit],
            };
        }
    }
    Vec::new()
}

/// Keys inside the tuning editor: ↑/↓ (k/j) select, digits . - e type a value, ⏎ sets it,
/// Backspace deletes, A applies (validated and built like the file, switched in before the
/// next arm), W saves as a new preset, the tune key closes. The e-stop keys act above.
fn on_tune_key(s: &mut AppState, k: KeyEvent) -> Vec<Action> {
    let disarmed = s.session_state() == SessionState::Disarmed;
    let Some(t) = s.tune.as_mut() else { return Vec::new() };
    match k.code {
        KeyCode::Up | KeyCode::Char('k') => t.selected = t.selected.saturating_sub(1),
        KeyCode::Down | KeyCode::Char('j') => t.selected = (t.selected + 1).min(t.fields.len().saturating_sub(1)),
        KeyCode::Char(c @ ('0'..='9' | '.' | '-' | '+' | 'e' | 'E')) => t.buffer.push(c),
        KeyCode::Backspace => {
            t.buffer.pop();
        }
        KeyCode::Enter => match t.buffer.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => {
                if let Some((path, _)) = t.fields.get(t.selected) {
                    t.message = format!("{path} = {v} (A applies, W saves)");
                    t.edits.retain(|e| &e.0 != path); // one edit per key: the last one typed
                    t.edits.push((path.clone(), v));
                }
                t.buffer.clear();
            }
            _ => t.message = format!("'{}' is not a finite number", t.buffer),
        },
        KeyCode::Char('A') if !disarmed => t.message = "disarm first: edits are applied while disarmed".into(),
        KeyCode::Char('A') if t.edits.is_empty() => t.message = "nothing edited".into(),
        KeyCode::Char('A') => {
            t.message = "validating and building…".into();
            return vec![Action::TuneApply(t.preset.clone(), t.edits.clone())];
        }
        KeyCode::Char('W') => return vec![Action::TuneSave(t.preset.clone(), t.edits.clone())],
        _ if s.keys.binding(k.code) == Some(Binding::Tune) => s.tune = None,
        _ => {}
    }
    Vec::new()
}

/// One log line for a session event.
pub fn describe(e: &SessionEvent) -> String {
    let what = match &e.kind {
        EventKind::Accepted(c) => c.to_string(),
        EventKind::Refused(c, why) => format!("{c} refused: {why}"),
        EventKind::Switched(name) => format!("controller → {name}"),
        EventKind::Trip(f) => format!("TRIP: {}", f.as_str()),
        EventKind::MotorEnabled => "motor enabled".into(),
        EventKind::MotorDisabled => "motor disabled".into(),
        EventKind::MotorCallFailed(m) => format!("motor call failed: {m}"),
        EventKind::ThermalWarning(rms) => format!("WARNING: RMS torque {rms:.2} N·m nears the thermal limit"),
        EventKind::Unwound(turns, from, to) => format!("unwound {turns} turn(s): θ {from:+.3} → {to:+.3} rad"),
        EventKind::Zeroed(at) => format!("zero set (was θ {at:+.4} rad)"),
        EventKind::ShadowWarning(rms, bound) => format!(
            "WARNING: shadow model RMS residual {rms:.3} rad > {bound} rad: the pendulum does not match the profile"
        ),
        EventKind::TripState(pos, vel, bound) => format!("  at θ {pos:+.3} rad, θ̇ {vel:+.3} rad/s (bound {bound})"),
        EventKind::ControllerFailed(m) => format!("CONTROLLER: {m}"),
    };
    format!("{:7.2} s  {what}", e.time_s)
}

/// The banner text of a latched state, if any. While the stop sequence still has the motor
/// enabled (zero torque, then the damped stop) it says so: "disabled" only once it is.
pub fn banner(state: SessionState, motor_enabled: bool) -> Option<String> {
    let motor = if motor_enabled { "stopping, motor still enabled" } else { "motor disabled" };
    match state {
        SessionState::EStop(f) => Some(format!("E-STOP ({}) — {motor}. Press r at rest to reset.", f.as_str())),
        SessionState::Fault(f) => Some(format!("FAULT: {} — {motor}. Press r at rest to reset.", f.as_str())),
        _ => None,
    }
}

#[cfg(test)]
mod banner_tests {
    use super::*;
    use crate::telemetry::Fault;

    #[test]
    fn the_banner_says_disabled_only_once_it_is() {
        let e = SessionState::EStop(Fault::EStop);
        assert!(banner(e, true).unwrap().contains("stopping, motor still enabled"));
        assert!(banner(e, false).unwrap().contains("motor disabled"));
        assert_eq!(banner(SessionState::Running, true), None);
    }
}
