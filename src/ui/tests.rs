//! Snapshot tests of the rendered screens (TestBackend + insta), per state, at 80×24 and
//! 140×45, including the e-stop and fault banners.

use super::render;
use crate::app::{AppEvent, AppState, Confirm, Mode, PresetEntry, ProfileSummary, update};
use crate::config::Profile;
use crate::telemetry::{EventKind, Fault, LoopStats, SessionEvent, SessionState, Telemetry};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

fn app(mode: Mode) -> AppState {
    let mut profile = ProfileSummary::of(&Profile::builtin_sim(&[]).unwrap());
    profile.hash = "0123456789abcdef".into(); // profile edits must not churn the screens
    let presets = ["energy-shaping-lqr", "lqr", "tvlqr", "pid", "gravity-compensation"]
        .iter()
        .map(|n| PresetEntry { name: n.to_string(), kind: "k".into(), description: String::new() })
        .collect();
    let mut s = AppState::new(mode, profile, presets, "energy-shaping-lqr");
    s.color = false;
    s
}

/// Feed a deterministic swing-up-like history ending in `state`.
fn feed(s: &mut AppState, state: SessionState, seconds: f64) {
    let stats = LoopStats { ticks: 1000, rate_hz: 200.0, jitter_p99_s: 42e-6, ..Default::default() };
    let n = (seconds * 30.0) as usize;
    for i in 0..=n {
        let t = i as f64 / 30.0;
        let th = std::f64::consts::PI * (1.0 - (-t / 1.5).exp()) * (1.0 + 0.2 * (3.0 * t).sin() * (-t).exp());
        let tel = Telemetry {
            tick: (t * 200.0) as u64,
            time_s: t,
            pos_rad: th,
            vel_rad_s: 0.3 * (-t).exp(),
            des_torque_nm: 2.5 * (2.0 * t).sin() * (-t / 2.0).exp(),
            energy_j: 5.62 * th / std::f64::consts::PI,
            controller: "lqr",
            state,
            motor_enabled: !matches!(state, SessionState::Disarmed | SessionState::Fault(_) | SessionState::EStop(_)),
            round_trip_s: 5e-6,
            ..Default::default()
        };
        update(s, AppEvent::Tick(tel, stats));
    }
    for (i, kind) in
        [EventKind::MotorEnabled, EventKind::Accepted("arm"), EventKind::Accepted("start")].into_iter().enumerate()
    {
        update(s, AppEvent::Session(SessionEvent { tick: i as u64, time_s: i as f64 * 0.01, kind }));
    }
}

fn snap(s: &AppState, w: u16, h: u16) -> String {
    let mut term = Terminal::new(TestBackend::new(w, h)).unwrap();
    term.draw(|f| render(f, s)).unwrap();
    format!("{}", term.backend())
}

macro_rules! screens {
    ($($name:ident => $setup:expr;)*) => {$(
        #[test]
        fn $name() {
            let s: AppState = $setup;
            insta::assert_snapshot!(concat!(stringify!($name), "_80x24"), snap(&s, 80, 24));
            insta::assert_snapshot!(concat!(stringify!($name), "_120x40"), snap(&s, 120, 40));
            insta::assert_snapshot!(concat!(stringify!($name), "_140x45"), snap(&s, 140, 45));
        }
    )*};
}

screens! {
    disarmed => app(Mode::Sim);
    armed_hardware_confirm => { let mut s = app(Mode::Hardware); feed(&mut s, SessionState::Disarmed, 0.5); s.confirm = Some(Confirm::Arm); s };
    running => { let mut s = app(Mode::Sim); feed(&mut s, SessionState::Running, 6.0); s.recording = Some(("session.rrd".into(), 1_234_567)); s };
    estop => { let mut s = app(Mode::Sim); feed(&mut s, SessionState::EStop(Fault::EStop), 3.0); s };
    fault => {
        let mut s = app(Mode::Sim);
        feed(&mut s, SessionState::Fault(Fault::VelocityLimit), 3.0);
        update(&mut s, AppEvent::Session(SessionEvent { tick: 600, time_s: 3.0, kind: EventKind::Trip(Fault::VelocityLimit) }));
        s
    };
    help => { let mut s = app(Mode::Sim); s.help = true; s };
    energy_channel_5s_paused => { let mut s = app(Mode::Sim); feed(&mut s, SessionState::Running, 6.0); s.channel = crate::app::Channel::Energy; s.window_s = 5.0; s.paused = true; s };
    tuning => {
        let mut s = app(Mode::Sim);
        s.tune = Some(crate::app::TuneView {
            preset: "lqr".into(),
            fields: vec![("q_diag[0]".into(), 10.0), ("q_diag[1]".into(), 1.0), ("r".into(), 1.0)],
            edits: vec![("r".into(), 2.0)],
            selected: 2,
            buffer: "2.5".into(),
            message: "r = 2 (A applies, W saves)".into(),
        });
        s
    };
    preflight_failed => { let mut s = app(Mode::Virtual); s.preflight = Some(failed_preflight()); s.show_preflight = true; s };
    running_roa => { let mut s = app(Mode::Sim); s.roa = Some(roa_ellipse()); feed(&mut s, SessionState::Running, 6.0); s };
}

/// The ellipse of controllers/energy-shaping-roa-lqr.toml (0.8·ρ of `pendulum roa` on its LQR).
fn roa_ellipse() -> crate::controllers::RoaEllipse {
    crate::controllers::RoaEllipse { s: [7.64, 1.008, 1.008, 0.2348], rho: 2.88 }
}

#[test]
fn the_status_bar_and_phase_portrait_follow_the_tvlqr_funnel() {
    let mut s = app(Mode::Sim);
    s.funnel = Some(std::sync::Arc::new(crate::controllers::FunnelTrack {
        x0: vec![(0.0, 0.0), (1.5, 3.0), (3.0, 0.0)],
        s: vec![[5.0, 0.2, 0.2, 0.2]; 3],
        rho: vec![0.4, 0.3, 2.0],
    }));
    let tick = |s: &mut AppState, pos: f64, des: (f64, f64), controller: &'static str| {
        let tel = Telemetry {
            time_s: 1.0,
            pos_rad: pos,
            vel_rad_s: des.1,
            des_pos_rad: des.0,
            des_vel_rad_s: des.1,
            controller,
            state: SessionState::Running,
            motor_enabled: true,
            ..Default::default()
        };
        update(s, AppEvent::Tick(tel, LoopStats::default()));
    };
    tick(&mut s, 1.6, (1.5, 3.0), "tvlqr"); // 0.1 rad off knot 1: V/ρ = 5·0.01/0.3 = 0.17
    let screen = snap(&s, 140, 45);
    assert!(screen.contains("IN funnel@1 V/ρ 0.17"), "{screen}");
    assert!(screen.contains("◯ funnel 1"), "{screen}");
    tick(&mut s, 2.0, (1.5, 3.0), "tvlqr"); // 0.5 rad off: V/ρ = 5·0.25/0.3 = 4.2
    assert!(snap(&s, 140, 45).contains("OUT OF FUNNEL@1 V/ρ 4.2"));
    tick(&mut s, 3.1, (1.5, 3.0), "lqr"); // after the hand-over: no funnel
    assert!(!snap(&s, 140, 45).contains("funnel"));
}

#[test]
fn the_status_bar_says_whether_the_state_is_inside_the_region() {
    let mut s = app(Mode::Sim);
    s.roa = Some(roa_ellipse());
    feed(&mut s, SessionState::Running, 6.0); // ends 0.06 rad short of the top, at rest
    let screen = snap(&s, 140, 45);
    assert!(screen.contains("IN RoA V/ρ 0.01"), "{screen}");
    assert!(screen.contains("◯ RoA"), "the phase portrait names the ellipse");
    feed(&mut s, SessionState::Running, 0.0); // one sample at the bottom
    let screen = snap(&s, 140, 45);
    assert!(screen.contains("out of RoA V/ρ 25.5"), "{screen}");
    s.roa = None;
    assert!(!snap(&s, 140, 45).contains("RoA"), "nothing without a region");
}

fn failed_preflight() -> crate::app::PreflightView {
    let row =
        |pass, name: &str, value: &str, bound: &str| (pass, name.to_string(), value.to_string(), bound.to_string());
    crate::app::PreflightView {
        checks: vec![
            row(true, "interface", "the in-process virtual bus", "—"),
            row(true, "motor answers", "id 1 replied in 0.10 ms", "a reply with the profile's id"),
            row(false, "at rest near zero", "θ +1.0000 rad, θ̇ +0.0000 rad/s", "|θ| ≤ 0.1 rad, |θ̇| < 0.05 rad/s"),
        ],
        pass: false,
        overridden: false,
    }
}

#[test]
fn a_failed_preflight_refuses_the_arm_key_until_overridden() {
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    let key = |c| AppEvent::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
    let mut s = app(Mode::Virtual);
    s.preflight = Some(failed_preflight());
    s.show_preflight = true;
    assert!(update(&mut s, key('x')).is_empty() && !s.show_preflight, "any key closes the pre-flight screen");
    assert!(update(&mut s, key('a')).is_empty(), "arm refused");
    assert!(s.show_preflight && s.log.back().is_some_and(|l| l.contains("arm refused")), "{:?}", s.log.back());
    s.show_preflight = false;
    s.preflight.as_mut().unwrap().overridden = true;
    assert_eq!(update(&mut s, key('a')), vec![crate::app::Action::Arm], "overridden: the virtual motor arms");
}

#[test]
fn channel_window_and_pause_keys() {
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    let key = |c| AppEvent::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
    let mut s = app(Mode::Sim);
    feed(&mut s, SessionState::Running, 2.0);
    update(&mut s, key('c'));
    assert_eq!(s.channel, crate::app::Channel::Velocity);
    update(&mut s, key('w'));
    assert_eq!(s.window_s, 30.0);
    update(&mut s, key('.'));
    assert!(s.paused);
    let frozen = s.angle.points();
    feed(&mut s, SessionState::Running, 3.0);
    assert_eq!(s.angle.points(), frozen, "paused: the charts keep their data");
    assert!(s.latest.time_s > 2.9, "the gauges stay live");
    assert!(snap(&s, 80, 24).contains("PAUSED"));
}

#[test]
fn a_tiny_terminal_still_shows_the_state() {
    let mut s = app(Mode::Hardware);
    feed(&mut s, SessionState::EStop(Fault::EStop), 1.0);
    let screen = snap(&s, 20, 5);
    assert!(screen.contains("E-STOP"), "{screen}");
    let mut s = app(Mode::Sim);
    feed(&mut s, SessionState::Running, 1.0);
    assert!(snap(&s, 20, 5).contains("RUNNING"), "{}", snap(&s, 20, 5));
}

#[test]
fn banners_and_help_lines_are_whole_at_80_and_120_columns() {
    for w in [80, 120] {
        let mut s = app(Mode::Sim);
        feed(&mut s, SessionState::Fault(Fault::VelocityLimit), 3.0);
        let screen = snap(&s, w, 24);
        assert!(screen.contains("Press r at rest to reset."), "{w}: {screen}");
        let mut s = app(Mode::Hardware);
        s.help = true;
        let screen = snap(&s, w, 24).replace(['│', '"'], " ");
        let flat: String = screen.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(flat.contains("(confirm on hardware)"), "{w}: {screen}");
    }
}

#[test]
fn status_bar_shows_the_state() {
    let mut s = app(Mode::Sim);
    feed(&mut s, SessionState::EStop(Fault::EStop), 1.0);
    let screen = snap(&s, 80, 24);
    let last = screen.lines().last().unwrap();
    assert!(last.contains("E-STOP"), "{last}");
    assert!(screen.contains("E-STOP (estop) — motor disabled"), "banner shown");
}

#[test]
fn the_side_panel_shows_the_gamepad_and_its_loss() {
    let mut s = app(Mode::Sim);
    let pad = std::sync::Arc::new(crate::input::GamepadShared::new("Test Pad (/dev/input/event7)"));
    pad.set_connected(true);
    pad.set_stick(0.5);
    pad.set_button(crate::input::state::Button::TakeOverA, true);
    pad.set_button(crate::input::state::Button::TakeOverB, true);
    s.gamepad = Some(std::sync::Arc::clone(&pad));
    feed(&mut s, SessionState::Running, 1.0);
    for (w, h) in [(80, 24), (140, 45)] {
        let screen = snap(&s, w, h);
        assert!(screen.contains("Gamepad Test Pad"), "{w}×{h}:\n{screen}");
        assert!(
            screen.contains("connected") && screen.contains("+0.50") && screen.contains("LQR"),
            "{w}×{h}:\n{screen}"
        );
    }
    pad.lose("read error: No such device (os error 19)".into());
    let screen = snap(&s, 140, 45);
    assert!(screen.contains("LOST: read error: No such device"), "{screen}");
    assert!(screen.contains("+0.00") && !screen.contains("  LQR"), "released on loss:\n{screen}");
    s.gamepad = None;
    assert!(!snap(&s, 140, 45).contains("Gamepad"));
}

#[test]
fn a_failed_load_leaves_the_loaded_preset_marked() {
    let mut s = app(Mode::Sim);
    feed(&mut s, SessionState::Disarmed, 0.5);
    s.selected = 1; // lqr
    let actions = update(&mut s, AppEvent::Key(crossterm::event::KeyEvent::from(crossterm::event::KeyCode::Enter)));
    assert!(matches!(actions.as_slice(), [crate::app::Action::Load(n)] if n == "lqr"), "{actions:?}");
    assert_eq!(s.loaded, "lqr");
    s.load_failed("cannot load 'lqr': no gamepad".into());
    assert_eq!(s.loaded, "energy-shaping-lqr", "the session's preset is marked again");
    assert!(snap(&s, 140, 45).contains("▶ energy-shaping-lqr"));
}
