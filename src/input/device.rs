//! Finding and opening the gamepad (`evdev`), and the reader thread.
//!
//! `device` is a path (`/dev/input/eventN`, `/dev/input/by-id/…`), a device name as the kernel
//! reports it (`evtest` lists them), or absent: the one gamepad-like device with the mapped axis
//! and buttons — it has a gamepad or joystick button (`BTN_SOUTH`, `BTN_TRIGGER`) and the
//! take-over buttons, and is not a touch, pointer or accelerometer device (a touchpad or a pad's
//! motion-sensor node also has `ABS_X`). More than one candidate is refused, listing them. The
//! reader runs on a thread named `gamepad`, off the control thread: it polls the device
//! (non-blocking, every 2 ms), applies each event to the shared state, and marks the device
//! lost at once when a read fails (unplugged: ENODEV) or when the thread ends for any reason
//! (a guard's `Drop`). It stops when the controller that owns the state is gone.

use super::mapping::{AxisRange, GamepadMapping};
use super::state::GamepadShared;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Weak};
use std::time::Duration;

/// How to reach the input devices when permission is missing.
pub const PERMISSION_FIX: &str = "reading /dev/input/event* needs the `input` group (sudo usermod -aG input $USER, then log in again) or the udev rule hardware/udev/70-pendulum-gamepad.rules (sudo cp it to /etc/udev/rules.d/ && sudo udevadm control --reload && sudo udevadm trigger)";

/// Why the gamepad could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum GamepadError {
    /// No device matched.
    #[error(
        "no gamepad {wanted} among the input devices this user can open (found: {found}); plug it in, or {PERMISSION_FIX}"
    )]
    NotFound {
        /// What was asked for.
        wanted: String,
        /// The devices seen, `path "name"`.
        found: String,
    },
    /// The device exists but may not be opened.
    #[error("{path}: permission denied; {PERMISSION_FIX}")]
    Permission {
        /// The device.
        path: String,
    },
    /// The device has no such axis.
    #[error("{path} (\"{name}\") has no axis {axis} (its axes: {axes})")]
    NoAxis {
        /// The device.
        path: String,
        /// Its name.
        name: String,
        /// The axis asked for.
        axis: String,
        /// The axes it has.
        axes: String,
    },
    /// More than one gamepad-like device: the preset must name one.
    #[error("more than one gamepad could be meant ({found}); name one with the preset key `device` (a path or a name)")]
    Ambiguous {
        /// The candidates, `path "name"`.
        found: String,
    },
    /// The axis cannot move (its range is a single value).
    #[error("{path} (\"{name}\"): axis {axis} has the empty range [{min}, {max}]")]
    DegenerateAxis {
        /// The device.
        path: String,
        /// Its name.
        name: String,
        /// The axis.
        axis: String,
        /// Its minimum.
        min: i32,
        /// Its maximum.
        max: i32,
    },
    /// Another I/O failure.
    #[error("{path}: {source}")]
    Io {
        /// The device.
        path: String,
        /// The error.
        source: std::io::Error,
    },
}

fn has_axis(d: &evdev::Device, m: &GamepadMapping) -> bool {
    d.supported_absolute_axes().is_some_and(|a| a.contains(m.axis))
}

/// A gamepad or joystick with the mapping's axis and buttons, not a touch, pointer or
/// motion-sensor device.
fn is_gamepad_like(d: &evdev::Device, m: &GamepadMapping) -> bool {
    use evdev::{KeyCode, PropType};
    let Some(keys) = d.supported_keys() else { return false };
    let pad_button = keys.contains(KeyCode::BTN_SOUTH) || keys.contains(KeyCode::BTN_TRIGGER);
    let sensor = d.properties().contains(PropType::ACCELEROMETER)
        || d.properties().contains(PropType::POINTER)
        || keys.contains(KeyCode::BTN_TOUCH);
    has_axis(d, m) && pad_button && !sensor && m.take_over.iter().all(|k| keys.contains(*k))
}

fn open_path(p: &Path) -> Result<evdev::Device, GamepadError> {
    evdev::Device::open(p).map_err(|e| {
        if e.kind() == std::io::ErrorKind::PermissionDenied {
            GamepadError::Permission { path: p.display().to_string() }
        } else {
            GamepadError::Io { path: p.display().to_string(), source: e }
        }
    })
}

/// Find the device `device` names (see the module docs).
fn find(device: Option<&str>, m: &GamepadMapping) -> Result<(PathBuf, evdev::Device), GamepadError> {
    if let Some(p) = device.filter(|d| d.starts_with('/')) {
        let p = PathBuf::from(p);
        return Ok((p.clone(), open_path(&p)?));
    }
    let mut all: Vec<(PathBuf, evdev::Device)> = evdev::enumerate().collect();
    all.sort_by(|a, b| a.0.cmp(&b.0));
    let list = |v: &[&(PathBuf, evdev::Device)]| {
        let v: Vec<String> =
            v.iter().map(|(p, d)| format!("{} \"{}\"", p.display(), d.name().unwrap_or("?"))).collect();
        if v.is_empty() { "none".to_string() } else { v.join(", ") }
    };
    let found = || list(&all.iter().collect::<Vec<_>>());
    let candidates: Vec<usize> = all
        .iter()
        .enumerate()
        .filter(|(_, (_, d))| match device {
            Some(name) => d.name() == Some(name),
            None => is_gamepad_like(d, m),
        })
        .map(|(i, _)| i)
        .collect();
    if device.is_none() && candidates.len() > 1 {
        let c: Vec<&(PathBuf, evdev::Device)> = candidates.iter().map(|i| &all[*i]).collect();
        return Err(GamepadError::Ambiguous { found: list(&c) });
    }
    let pick = candidates.first().copied();
    match pick {
        Some(i) => Ok(all.into_iter().nth(i).expect("the index exists")),
        None => {
            // devices that exist but could not be opened: say so
            let nodes = std::fs::read_dir("/dev/input")
                .map(|r| r.flatten().filter(|e| e.file_name().to_string_lossy().starts_with("event")).count())
                .unwrap_or(0);
            if all.is_empty() && nodes > 0 {
                return Err(GamepadError::Permission { path: format!("/dev/input/event* ({nodes} devices)") });
            }
            let wanted = match device {
                Some(n) => format!("named \"{n}\""),
                None => format!("with axis {:?} and buttons {:?}", m.axis, m.take_over),
            };
            Err(GamepadError::NotFound { wanted, found: found() })
        }
    }
}

/// Ends the reader: marks the device lost whatever the reason.
struct LoseOnExit(Weak<GamepadShared>);

impl Drop for LoseOnExit {
    fn drop(&mut self) {
        if let Some(s) = self.0.upgrade() {
            s.lose(if std::thread::panicking() {
                "the gamepad reader panicked".into()
            } else {
                "the gamepad reader ended".into()
            });
        }
    }
}

/// Open the gamepad and start its reader; the state is connected and holds the device's
/// current stick and buttons.
pub fn open_gamepad(device: Option<&str>, mapping: &GamepadMapping) -> Result<Arc<GamepadShared>, GamepadError> {
    let (path, mut dev) = find(device, mapping)?;
    let p = path.display().to_string();
    let name = dev.name().unwrap_or("?").to_string();
    let io = |source| GamepadError::Io { path: p.clone(), source };
    let absinfo: Vec<(evdev::AbsoluteAxisCode, evdev::AbsInfo)> = dev.get_absinfo().map_err(io)?.collect();
    let Some(info) = absinfo.iter().find(|(c, _)| *c == mapping.axis).map(|(_, i)| *i) else {
        let axes: Vec<String> = absinfo.iter().map(|(c, _)| format!("{c:?}")).collect();
        return Err(GamepadError::NoAxis { path: p, name, axis: format!("{:?}", mapping.axis), axes: axes.join(", ") });
    };
    let (lo, hi) = (info.minimum(), info.maximum());
    if lo == hi {
        return Err(GamepadError::DegenerateAxis {
            path: p,
            name,
            axis: format!("{:?}", mapping.axis),
            min: lo,
            max: hi,
        });
    }
    // a range reported upside down reads as the same range, inverted
    let mut mapping = mapping.clone();
    if lo > hi {
        mapping.invert = !mapping.invert;
    }
    let range = AxisRange { min: lo.min(hi), max: lo.max(hi) };
    let mapping = &mapping;
    let shared = Arc::new(GamepadShared::new(&format!("{name} ({p})")));
    shared.set_stick(mapping.normalise(info.value(), range));
    if let Ok(keys) = dev.get_key_state() {
        use super::state::Button;
        shared.set_button(Button::TakeOverA, keys.contains(mapping.take_over[0]));
        shared.set_button(Button::TakeOverB, keys.contains(mapping.take_over[1]));
        shared.set_button(Button::Estop, mapping.estop.is_some_and(|k| keys.contains(k)));
        shared.set_button(Button::Enable, mapping.enable.is_some_and(|k| keys.contains(k)));
    }
    dev.set_nonblocking(true).map_err(io)?;
    shared.set_connected(true);
    let weak = Arc::downgrade(&shared);
    let m = mapping.clone();
    std::thread::Builder::new()
        .name("gamepad".into())
        .spawn(move || {
            let _guard = LoseOnExit(weak.clone());
            loop {
                let Some(s) = weak.upgrade() else { return };
                match dev.fetch_events() {
                    Ok(events) => {
                        for ev in events {
                            m.apply(&ev, range, &s);
                        }
                    }
                    Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted) => {}
                    Err(e) => {
                        s.lose(format!("read error: {e}"));
                        return;
                    }
                }
                drop(s);
                std::thread::sleep(Duration::from_millis(2));
            }
        })
        .map_err(|e| GamepadError::Io { path: path.display().to_string(), source: e })?;
    Ok(shared)
}
