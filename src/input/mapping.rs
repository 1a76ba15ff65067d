//! The gamepad's mapping (preset keys `axis`, `take_over`, `estop_button`, `dead_zone`,
//! `scale`, `invert`) and how one input event changes the state.
//!
//! ```text
//! v = 2·(raw − min)/(max − min) − 1                    (the device's own range; the reference: 2·(raw/255 − 0.5))
//! s = 0 if |v| ≤ dead_zone, else sign(v)·(|v| − dead_zone)/(1 − dead_zone)
//! stick = clip(±scale·s, ±1)                            (− when inverted)
//! ```

use super::state::GamepadShared;
use evdev::{AbsoluteAxisCode, EventSummary, InputEvent, KeyCode};

/// An axis's raw range (from the device's absinfo).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AxisRange {
    /// Raw minimum.
    pub min: i32,
    /// Raw maximum.
    pub max: i32,
}

/// What the gamepad's controls mean.
#[derive(Debug, Clone, PartialEq)]
pub struct GamepadMapping {
    /// The torque axis.
    pub axis: AbsoluteAxisCode,
    /// The two buttons that, held together, hand the pendulum to LQR.
    pub take_over: [KeyCode; 2],
    /// A button that trips the e-stop, if any.
    pub estop: Option<KeyCode>,
    /// A hold-to-enable (dead-man) button, if any: the stick gives torque only while it is held.
    pub enable: Option<KeyCode>,
    /// Dead zone around the centre, as a fraction of the half range.
    pub dead_zone: f64,
    /// Gain on the stick (the result is clipped to ±1).
    pub scale: f64,
    /// Reverse the axis.
    pub invert: bool,
}

impl Default for GamepadMapping {
    /// The left stick's X axis and the shoulder buttons, as the kernel names them for most pads
    /// (Xbox, PlayStation, 8BitDo, Logitech in XInput mode).
    fn default() -> Self {
        Self {
            axis: AbsoluteAxisCode::ABS_X,
            take_over: [KeyCode::BTN_TL, KeyCode::BTN_TR],
            estop: None,
            enable: None,
            dead_zone: 0.05,
            scale: 1.0,
            invert: false,
        }
    }
}

impl GamepadMapping {
    /// The stick value in [−1, 1] for raw value `raw` of an axis with `range`.
    pub fn normalise(&self, raw: i32, range: AxisRange) -> f64 {
        let span = f64::from(range.max) - f64::from(range.min);
        if span <= 0.0 {
            return 0.0;
        }
        let v = (2.0 * (f64::from(raw) - f64::from(range.min)) / span - 1.0).clamp(-1.0, 1.0);
        let dz = self.dead_zone;
        let s = if v.abs() <= dz { 0.0 } else { v.signum() * (v.abs() - dz) / (1.0 - dz) };
        let s = if self.invert { -s } else { s };
        (self.scale * s).clamp(-1.0, 1.0)
    }

    /// Apply one event from the device to `shared`.
    pub fn apply(&self, ev: &InputEvent, range: AxisRange, shared: &GamepadShared) {
        match ev.destructure() {
            EventSummary::AbsoluteAxis(_, code, value) if code == self.axis => {
                shared.set_stick(self.normalise(value, range))
            }
            EventSummary::Key(_, code, value) => {
                use super::state::Button;
                let pressed = value != 0;
                let mapped = [
                    (Some(self.take_over[0]), Button::TakeOverA),
                    (Some(self.take_over[1]), Button::TakeOverB),
                    (self.estop, Button::Estop),
                    (self.enable, Button::Enable),
                ];
                let mut any = false;
                for (k, b) in mapped {
                    if k == Some(code) {
                        shared.set_button(b, pressed);
                        any = true;
                    }
                }
                if !any {
                    return;
                }
            }
            _ => return,
        }
        shared.touch();
    }
}

/// An axis code from its kernel name (`ABS_X`, `ABS_RZ`, …).
pub fn parse_axis(name: &str) -> Option<AbsoluteAxisCode> {
    name.parse().ok()
}

/// A button code from its kernel name (`BTN_TL`, `BTN_PINKIE`, …).
pub fn parse_button(name: &str) -> Option<KeyCode> {
    name.parse().ok().filter(|_| name.starts_with("BTN_") || name.starts_with("KEY_"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use evdev::{AbsoluteAxisEvent, EventType, KeyEvent};

    const RANGE: AxisRange = AxisRange { min: 0, max: 255 };

    #[test]
    fn the_stick_is_normalised_with_its_dead_zone_scale_and_sign() {
        let m = GamepadMapping::default();
        assert_eq!(m.normalise(0, RANGE), -1.0);
        assert_eq!(m.normalise(255, RANGE), 1.0);
        // 128 of 0..255 is 0.0039 off centre: inside the 5 % dead zone
        assert_eq!(m.normalise(128, RANGE), 0.0);
        // just outside: rescaled so that the output starts at 0
        let v = 2.0 * (140.0 / 255.0) - 1.0;
        assert!((m.normalise(140, RANGE) - (v - 0.05) / 0.95).abs() < 1e-12);
        let signed = AxisRange { min: -32768, max: 32767 };
        assert!((m.normalise(16384, signed) - ((2.0 * 49152.0 / 65535.0 - 1.0) - 0.05) / 0.95).abs() < 1e-12);
        let m2 = GamepadMapping { invert: true, scale: 2.0, ..m };
        assert_eq!(m2.normalise(255, RANGE), -1.0, "inverted, clipped at 1");
        assert!((m2.normalise(64, RANGE) - (-2.0 * m.normalise(64, RANGE)).clamp(-1.0, 1.0)).abs() < 1e-12);
        assert_eq!(m.normalise(5, AxisRange { min: 3, max: 3 }), 0.0, "an empty range gives no torque");
    }

    #[test]
    fn events_update_the_stick_and_the_mapped_buttons_only() {
        let m = GamepadMapping { estop: Some(KeyCode::BTN_SOUTH), ..GamepadMapping::default() };
        let s = GamepadShared::new("pad");
        s.set_connected(true);
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, 255), RANGE, &s);
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_Y, 0), RANGE, &s);
        m.apply(&KeyEvent::new(KeyCode::BTN_TL, 1), RANGE, &s);
        let snap = s.snapshot();
        assert_eq!((snap.stick, snap.take_over[0], snap.take_over[1], snap.estop), (1.0, true, false, false));
        m.apply(&KeyEvent::new(KeyCode::BTN_TR, 1), RANGE, &s);
        m.apply(&KeyEvent::new(KeyCode::BTN_SOUTH, 1), RANGE, &s);
        m.apply(&InputEvent::new(EventType::KEY.0, KeyCode::BTN_TL.0, 0), RANGE, &s);
        let snap = s.snapshot();
        assert_eq!((snap.take_over[0], snap.take_over[1], snap.estop), (false, true, true));
        assert_eq!(parse_axis("ABS_RZ"), Some(AbsoluteAxisCode::ABS_RZ));
        assert_eq!(parse_button("BTN_PINKIE"), Some(KeyCode::BTN_PINKIE));
        assert_eq!(parse_button("BTN_NOPE"), None);
        assert_eq!(parse_axis("X"), None);
    }
}
