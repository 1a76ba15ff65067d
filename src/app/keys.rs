//! Key bindings as data: defaults, optionally patched from a TOML file (`[keys] arm = "a"`).
//!
//! Space and Esc are the e-stop on every screen; they are not in the map and cannot be
//! bound to anything else, and `estop` cannot be rebound.

use crossterm::event::KeyCode;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Operator actions that keys trigger.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Binding {
    /// Enable the motor (zero torque).
    Arm,
    /// Start the loaded controller.
    Start,
    /// Load the selected controller (confirm while running).
    Load,
    /// Stop the controller (zero torque, motor stays enabled).
    Stop,
    /// Disable the motor.
    Disarm,
    /// Clear a latched fault or e-stop (only at rest).
    Reset,
    /// Select the previous controller.
    Up,
    /// Select the next controller.
    Down,
    /// Push the simulated pendulum forwards.
    KickPlus,
    /// Push the simulated pendulum backwards.
    KickMinus,
    /// Show or hide the help overlay.
    Help,
    /// Stop, disarm and quit.
    Quit,
    /// Plan a swing-up in the background (offered as a TVLQR controller).
    Plan,
    /// Show or hide the pre-flight checks.
    Preflight,
    /// Subtract whole turns from the angle (disarmed, at rest; confirmed).
    Unwind,
    /// Set the encoder zero (disarmed, at rest; confirmed; CAN backends).
    Zero,
    /// Scroll the event log back.
    LogUp,
    /// Scroll the event log forward (to the newest).
    LogDown,
    /// Cycle the upper chart's signal.
    Channel,
    /// Cycle the charts' time window.
    Window,
    /// Freeze or resume the charts.
    Pause,
    /// Open or close the live-tuning editor of the loaded preset (disarmed).
    Tune,
}

const NAMES: [(&str, Binding, &str); 22] = [
    ("arm", Binding::Arm, "a"),
    ("start", Binding::Start, "s"),
    ("load", Binding::Load, "enter"),
    ("stop", Binding::Stop, "x"),
    ("disarm", Binding::Disarm, "d"),
    ("reset", Binding::Reset, "r"),
    ("up", Binding::Up, "up"),
    ("down", Binding::Down, "down"),
    ("kick_plus", Binding::KickPlus, "p"),
    ("kick_minus", Binding::KickMinus, "o"),
    ("help", Binding::Help, "?"),
    ("quit", Binding::Quit, "q"),
    ("plan", Binding::Plan, "g"),
    ("preflight", Binding::Preflight, "f"),
    ("unwind", Binding::Unwind, "u"),
    ("zero", Binding::Zero, "z"),
    ("log_up", Binding::LogUp, "pageup"),
    ("log_down", Binding::LogDown, "pagedown"),
    ("channel", Binding::Channel, "c"),
    ("window", Binding::Window, "w"),
    ("pause", Binding::Pause, "."),
    ("tune", Binding::Tune, "t"),
];

impl Binding {
    /// The name used in key files.
    pub fn name(self) -> &'static str {
        NAMES.iter().find(|n| n.1 == self).map_or("?", |n| n.0)
    }
}

/// Is this key an e-stop key (Space or Esc)?
pub fn is_estop(code: KeyCode) -> bool {
    matches!(code, KeyCode::Char(' ') | KeyCode::Esc)
}

/// The key map.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyMap {
    keys: BTreeMap<Binding, KeyCode>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyFile {
    keys: BTreeMap<String, String>,
}

/// Parse a key name: a single character, or enter, up, down, left, right, tab, backspace, f1…f12.
pub fn parse_key(s: &str) -> Option<KeyCode> {
    let lower = s.to_ascii_lowercase();
    Some(match lower.as_str() {
        "enter" => KeyCode::Enter,
        "up" => KeyCode::Up,
        "down" => KeyCode::Down,
        "left" => KeyCode::Left,
        "right" => KeyCode::Right,
        "tab" => KeyCode::Tab,
        "backspace" => KeyCode::Backspace,
        "pageup" => KeyCode::PageUp,
        "pagedown" => KeyCode::PageDown,
        "space" | "esc" | "escape" => return None,
        f if f.starts_with('f') && f.len() > 1 => KeyCode::F(f[1..].parse().ok().filter(|n| (1..=12).contains(n))?),
        _ => {
            let mut chars = s.chars();
            let c = chars.next()?;
            if chars.next().is_some() || c == ' ' {
                return None;
            }
            KeyCode::Char(c)
        }
    })
}

/// How a key is shown.
pub fn key_label(code: KeyCode) -> String {
    match code {
        KeyCode::Enter => "⏎".into(),
        KeyCode::Up => "↑".into(),
        KeyCode::Down => "↓".into(),
        KeyCode::Char(c) => c.to_string(),
        KeyCode::F(n) => format!("F{n}"),
        KeyCode::PageUp => "PgUp".into(),
        KeyCode::PageDown => "PgDn".into(),
        other => format!("{other:?}"),
    }
}

impl Default for KeyMap {
    fn default() -> Self {
        let keys = NAMES.iter().filter_map(|(_, b, k)| parse_key(k).map(|code| (*b, code))).collect();
        Self { keys }
    }
}

impl KeyMap {
    /// The binding of a key, if any (`k`/`j` also move the selection).
    pub fn binding(&self, code: KeyCode) -> Option<Binding> {
        self.keys.iter().find(|(_, c)| **c == code).map(|(b, _)| *b).or(match code {
            KeyCode::Char('k') => Some(Binding::Up),
            KeyCode::Char('j') => Some(Binding::Down),
            _ => None,
        })
    }

    /// The key of a binding.
    pub fn key(&self, b: Binding) -> String {
        self.keys.get(&b).map_or_else(|| "-".into(), |c| key_label(*c))
    }

    /// Defaults patched by a key file; errors name the file and the entry.
    pub fn load(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let file: KeyFile = toml::from_str(&text).map_err(|e| format!("{}: {}", path.display(), e.message().trim()))?;
        let mut map = Self::default();
        for (name, key) in &file.keys {
            if name == "estop" {
                return Err(format!(
                    "{}: 'keys.estop' cannot be rebound: Space and Esc are always the e-stop",
                    path.display()
                ));
            }
            let Some(&(_, b, _)) = NAMES.iter().find(|n| n.0 == name) else {
                let names = NAMES.iter().map(|n| n.0).collect::<Vec<_>>().join(", ");
                return Err(format!("{}: unknown action 'keys.{name}' (accepted: {names})", path.display()));
            };
            let code = parse_key(key).ok_or_else(|| {
                format!("{}: 'keys.{name}' = \"{key}\" is not a usable key (one character, enter, up, down, left, right, tab, backspace, f1–f12; not space/esc)", path.display())
            })?;
            map.keys.insert(b, code);
        }
        let mut seen = std::collections::HashMap::new();
        for (b, c) in &map.keys {
            if let Some(other) = seen.insert(*c, *b) {
                return Err(format!(
                    "{}: '{}' and '{}' are both bound to {}",
                    path.display(),
                    other.name(),
                    b.name(),
                    key_label(*c)
                ));
            }
        }
        Ok(map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_patches() {
        let m = KeyMap::default();
        assert_eq!(m.binding(KeyCode::Char('a')), Some(Binding::Arm));
        assert_eq!(m.binding(KeyCode::Char(' ')), None, "space is not a binding: it is the e-stop");
        assert!(is_estop(KeyCode::Esc) && is_estop(KeyCode::Char(' ')));
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("k.toml");
        std::fs::write(&f, "[keys]\narm = \"A\"\n").unwrap();
        assert_eq!(KeyMap::load(&f).unwrap().binding(KeyCode::Char('A')), Some(Binding::Arm));
        for (text, needle) in [
            ("[keys]\nestop = \"e\"\n", "cannot be rebound"),
            ("[keys]\narm = \"space\"\n", "not a usable key"),
            ("[keys]\nfly = \"f\"\n", "unknown action 'keys.fly'"),
            ("[keys]\narm = \"s\"\n", "both bound to s"),
        ] {
            std::fs::write(&f, text).unwrap();
            let e = KeyMap::load(&f).unwrap_err();
            assert!(e.contains(needle), "{e}");
        }
    }
}
