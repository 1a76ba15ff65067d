//! What the console shows: profile, presets, the latest telemetry, histories, the event log.

use super::history::Series;
use super::keys::KeyMap;
use crate::config::Profile;
use crate::plant::{State, total_energy_j};
use crate::telemetry::{LoopStats, SessionState, Telemetry};
use std::collections::VecDeque;

/// Simulation or hardware.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The simulated motor.
    Sim,
    /// The real motor over CAN.
    Hardware,
    /// The AK80-6 emulator behind the real driver (the CAN path, no hardware).
    Virtual,
}

/// The profile facts the console shows.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileSummary {
    /// Name.
    pub name: String,
    /// Content hash.
    pub hash: String,
    /// m, kg.
    pub mass_kg: f64,
    /// l, m.
    pub length_m: f64,
    /// b, N·m·s/rad.
    pub damping_nms: f64,
    /// F_c, N·m.
    pub coulomb_nm: f64,
    /// τmax, N·m.
    pub torque_limit_nm: f64,
    /// Velocity trip, rad/s.
    pub max_velocity_rad_s: f64,
    /// Position trip, rad.
    pub max_position_rad: f64,
    /// The shadow model's warning bound, rad.
    pub shadow_warn_rad: f64,
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Motor model.
    pub motor: String,
    /// CAN interface.
    pub interface: String,
    /// Goal energy 2·m·g·l, J.
    pub goal_energy_j: f64,
}

impl ProfileSummary {
    /// From a validated profile.
    pub fn of(p: &Profile) -> Self {
        Self {
            name: p.name.clone(),
            hash: p.hash(),
            mass_kg: p.pendulum.mass_kg,
            length_m: p.pendulum.length_m,
            damping_nms: p.pendulum.damping_nms,
            coulomb_nm: p.pendulum.coulomb_nm,
            torque_limit_nm: p.torque_limit.nm(),
            max_velocity_rad_s: p.safety.max_velocity_rad_s,
            max_position_rad: p.safety.max_position_rad,
            shadow_warn_rad: p.safety.shadow_warn_rad,
            rate_hz: p.loop_.rate_hz,
            motor: p.motor.model.clone(),
            interface: p.motor.interface.clone(),
            goal_energy_j: total_energy_j(&p.pendulum, &State::UPRIGHT),
        }
    }
}

/// One selectable controller.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetEntry {
    /// Preset name (file stem).
    pub name: String,
    /// Kind.
    pub kind: String,
    /// One-line description.
    pub description: String,
}

/// A question waiting for y/n.
#[derive(Debug, Clone, PartialEq)]
pub enum Confirm {
    /// Arm the real motor.
    Arm,
    /// Switch to this preset while running.
    Switch(String),
    /// Take this many whole turns off the angle.
    Unwind(i64),
    /// Set the encoder zero here.
    Zero,
}

/// Everything the view needs.
#[derive(Debug, Clone)]
pub struct AppState {
    /// SIM or HW.
    pub mode: Mode,
    /// Profile facts.
    pub profile: ProfileSummary,
    /// Selectable presets.
    pub presets: Vec<PresetEntry>,
    /// Highlighted preset.
    pub selected: usize,
    /// The preset loaded into the session.
    pub loaded: String,
    /// While a load is being built: the preset that stays loaded if it fails.
    pub loading_from: Option<String>,
    /// Latest sample.
    pub latest: Telemetry,
    /// Latest loop statistics.
    pub stats: LoopStats,
    /// Angle history, rad.
    pub angle: Series,
    /// Torque history (commanded), N·m.
    pub torque: Series,
    /// Torque history (measured, the motor's reply), N·m.
    pub torque_measured: Series,
    /// Velocity history, rad/s.
    pub velocity: Series,
    /// Energy history, J.
    pub energy: Series,
    /// Tracking error θ − θ_des history (0 when the law sets no position), rad.
    pub tracking: Series,
    /// Loop timing history: start lateness, µs.
    pub timing: Series,
    /// The shadow model's residual history, rad.
    pub shadow: Series,
    /// What the upper chart shows.
    pub channel: Channel,
    /// The charts' time window, s.
    pub window_s: f64,
    /// The charts are frozen (the gauges stay live).
    pub paused: bool,
    /// The live-tuning editor of the loaded preset (while disarmed).
    pub tune: Option<TuneView>,
    /// Phase portrait (θ wrapped, θ̇) of the last seconds.
    pub phase: VecDeque<(f64, f64)>,
    /// Event log, newest last.
    pub log: VecDeque<String>,
    /// Lines scrolled back from the newest (0: follow the newest).
    pub log_scroll: usize,
    /// The session's whole log (refusals, hand-overs, kicks, trips), for the summary.
    pub history: Vec<String>,
    /// Pending confirmation.
    pub confirm: Option<Confirm>,
    /// Help overlay shown.
    pub help: bool,
    /// Recording file and its size in bytes.
    pub recording: Option<(String, u64)>,
    /// Key bindings.
    pub keys: KeyMap,
    /// Use colours (false with NO_COLOR).
    pub color: bool,
    /// Quit requested.
    pub quitting: bool,
    /// A running planning job: (planner preset, iteration, cost).
    pub planning: Option<(String, usize, f64)>,
    /// The planner preset `g` runs.
    pub planner: String,
    /// The pre-flight run before the session (can and virtual backends).
    pub preflight: Option<PreflightView>,
    /// The pre-flight overlay is shown (at start on can and virtual, then with its key).
    pub show_preflight: bool,
    /// The region-of-attraction ellipse of the loaded controller's hand-over, if it has one.
    pub roa: Option<crate::controllers::RoaEllipse>,
    /// The loaded TVLQR's funnel, if its preset has one.
    pub funnel: Option<std::sync::Arc<crate::controllers::FunnelTrack>>,
    /// The loaded gamepad controller's device state, if it is one.
    pub gamepad: Option<std::sync::Arc<crate::input::GamepadShared>>,
}

impl AppState {
    /// The funnel knot of the acting TVLQR's desired state and V/ρ there, while it acts.
    pub fn funnel_slice(&self) -> Option<(usize, f64)> {
        let f = self.funnel.as_ref()?;
        let x = &self.latest;
        if x.controller != "tvlqr" || !x.state.is_running() {
            return None;
        }
        let k = f.nearest_knot(x.des_pos_rad, x.des_vel_rad_s)?;
        Some((k, f.level_ratio(k, x.pos_rad, x.vel_rad_s)))
    }
}

/// The live-tuning editor: the loaded preset's numeric keys, the edits so far and the value
/// being typed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TuneView {
    /// The preset.
    pub preset: String,
    /// Its numeric keys as in the file: (path, value).
    pub fields: Vec<(String, f64)>,
    /// Edited keys: (path, new value), in the order made.
    pub edits: Vec<(String, f64)>,
    /// The highlighted key.
    pub selected: usize,
    /// The value being typed.
    pub buffer: String,
    /// The last message (a bad number, an applied or saved preset).
    pub message: String,
}

impl TuneView {
    /// The current value of field `i` (edited or as in the file).
    pub fn value(&self, i: usize) -> Option<f64> {
        let (path, v) = self.fields.get(i)?;
        Some(self.edits.iter().rev().find(|e| &e.0 == path).map_or(*v, |e| e.1))
    }
}

/// The pre-flight as the console shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct PreflightView {
    /// (pass, name, value, bound) per check.
    pub checks: Vec<(bool, String, String, String)>,
    /// Every check passed.
    pub pass: bool,
    /// `--override-preflight`: arming is allowed despite failures (recorded).
    pub overridden: bool,
}

impl PreflightView {
    /// Arming is refused: a check failed and the operator did not override.
    pub fn blocks_arm(&self) -> bool {
        !self.pass && !self.overridden
    }
}

/// Seconds of history kept for the charts (the longest window).
pub const HISTORY_S: f64 = 30.0;
/// The charts' time windows, s (the window key cycles them).
pub const WINDOWS_S: [f64; 3] = [5.0, 10.0, 30.0];

/// The signal of the upper chart (the lower one is the torque, commanded and measured).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// θ mod 2π, rad.
    Angle,
    /// θ̇, rad/s.
    Velocity,
    /// Total energy, J, against the goal's.
    Energy,
    /// θ − θ_des of a law that sets a position, rad.
    Tracking,
    /// The loop's start lateness, µs.
    Timing,
    /// The shadow model's residual θ − θ̂, rad.
    Shadow,
}

impl Channel {
    /// The next channel (the channel key cycles them).
    pub fn next(self) -> Self {
        match self {
            Channel::Angle => Channel::Velocity,
            Channel::Velocity => Channel::Energy,
            Channel::Energy => Channel::Tracking,
            Channel::Tracking => Channel::Timing,
            Channel::Timing => Channel::Shadow,
            Channel::Shadow => Channel::Angle,
        }
    }
    /// The chart's title.
    pub fn title(self) -> &'static str {
        match self {
            Channel::Angle => "θ mod 2π [rad]",
            Channel::Velocity => "θ̇ [rad/s]",
            Channel::Energy => "E [J]",
            Channel::Tracking => "θ − θ_des [rad]",
            Channel::Timing => "loop lateness [µs]",
            Channel::Shadow => "model residual θ − θ̂ [rad]",
        }
    }
}
/// Event log length on screen.
pub const LOG_LINES: usize = 200;
/// Log lines kept for the summary.
pub const HISTORY_LINES: usize = 10_000;

impl AppState {
    /// A fresh console state.
    pub fn new(mode: Mode, profile: ProfileSummary, presets: Vec<PresetEntry>, loaded: &str) -> Self {
        let selected = presets.iter().position(|p| p.name == loaded).unwrap_or(0);
        Self {
            mode,
            profile,
            presets,
            selected,
            loaded: loaded.to_string(),
            loading_from: None,
            latest: Telemetry::default(),
            stats: LoopStats::default(),
            angle: Series::new(HISTORY_S, 2048),
            torque: Series::new(HISTORY_S, 2048),
            torque_measured: Series::new(HISTORY_S, 2048),
            velocity: Series::new(HISTORY_S, 2048),
            energy: Series::new(HISTORY_S, 2048),
            tracking: Series::new(HISTORY_S, 2048),
            timing: Series::new(HISTORY_S, 2048),
            shadow: Series::new(HISTORY_S, 2048),
            channel: Channel::Angle,
            window_s: 10.0,
            paused: false,
            tune: None,
            phase: VecDeque::with_capacity(512),
            log: VecDeque::with_capacity(LOG_LINES),
            log_scroll: 0,
            history: Vec::new(),
            confirm: None,
            help: false,
            recording: None,
            keys: KeyMap::default(),
            color: true,
            quitting: false,
            planning: None,
            planner: "ilqr-swingup".into(),
            preflight: None,
            show_preflight: false,
            roa: None,
            funnel: None,
            gamepad: None,
        }
    }

    /// A load failed: the session keeps the preset it had (the list's ▶ and the status bar say
    /// so again), and the reason is logged.
    pub fn load_failed(&mut self, line: String) {
        if let Some(prev) = self.loading_from.take() {
            self.loaded = prev;
        }
        self.log_line(line);
    }

    /// A load succeeded.
    pub fn load_done(&mut self) {
        self.loading_from = None;
    }

    /// Append a log line (the screen's is bounded; the summary's history up to
    /// [`HISTORY_LINES`]).
    pub fn log_line(&mut self, line: String) {
        if self.log.len() == LOG_LINES {
            self.log.pop_front();
        }
        if self.history.len() < HISTORY_LINES {
            self.history.push(line.clone());
        }
        self.log.push_back(line);
    }

    /// The session state.
    pub fn session_state(&self) -> SessionState {
        self.latest.state
    }

    /// The highlighted preset's name.
    pub fn selected_name(&self) -> Option<&str> {
        self.presets.get(self.selected).map(|p| p.name.as_str())
    }
}
