//! Teleoperation with a gamepad (reference `GamepadController`,
//! `controllers/gamepad/gamepad_controller.py`): the operator drives the torque with a stick.
//!
//! ```text
//! u = stick·τmax                                        (stick ∈ [−1, 1]: crate::input)
//! both take-over buttons held → u = LQR(θ, θ̇) (0 where LQR does not fit τmax, as the reference's None)
//! |θ̇| > max_vel (10 rad/s) → u = 0
//! ```
//!
//! The stick is read on the `gamepad` thread; this controller only loads the latest value. A
//! device that is gone (unplugged, a read error, the reader's end) fails the control call at once
//! (`ControlError::InputLost`, naming the device and the reason), so the session stops the motor
//! (zero torque, disable) and records why; the last stick value is never used. The optional
//! e-stop button fails it the same way. The stick gives torque only once it has been seen in
//! its dead zone since the start (a thumb resting on it, or a trigger axis mapped by mistake,
//! which rests at −1, gives none). With an `enable_button` mapped, the stick acts only while that
//! button is held (a dead-man switch: a pad out of radio range that still reports its last values
//! gives no torque once the operator lets go). The swing-up time is recorded by the session for every
//! controller (`LoopStats::swingup_time_s`, the reference's criterion).

use super::lqr::Lqr;
use super::traits::{ControlError, Controller, Measurement, Output, check_measurement};
use crate::actuator::TorqueLimit;
use crate::input::GamepadShared;
use crate::input::state::Button;
use crate::plant::State;
use std::sync::Arc;

/// The reference's velocity cut-off, rad/s.
pub const MAX_VEL_RAD_S: f64 = 10.0;

/// The gamepad controller.
#[derive(Debug)]
pub struct Gamepad {
    pad: Arc<GamepadShared>,
    lqr: Lqr,
    limit: TorqueLimit,
    max_vel_rad_s: f64,
    /// Whether the stick has been centred since the last reset.
    centred: bool,
    /// Whether a hold-to-enable button is mapped.
    needs_enable: bool,
}

impl Gamepad {
    /// Drive with `pad`, hand over to `lqr`, cut off above `max_vel_rad_s`.
    pub fn new(pad: Arc<GamepadShared>, lqr: Lqr, limit: TorqueLimit, max_vel_rad_s: f64) -> Self {
        Self { pad, lqr, limit, max_vel_rad_s, centred: false, needs_enable: false }
    }

    /// Require the mapped hold-to-enable button for stick torque (a dead-man switch).
    pub fn with_enable_button(mut self, needed: bool) -> Self {
        self.needs_enable = needed;
        self
    }

    /// The shared state (for the console).
    pub fn pad(&self) -> &Arc<GamepadShared> {
        &self.pad
    }
}

impl Controller for Gamepad {
    fn name(&self) -> &'static str {
        "gamepad"
    }
    fn reset(&mut self, x0: &State) {
        self.lqr.reset(x0);
        self.centred = false;
    }
    fn set_goal(&mut self, goal: &State) {
        self.lqr.set_goal(goal);
    }
    fn control(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        check_measurement(m)?;
        let Some((stick, buttons)) = self.pad.read_live() else {
            let why = self.pad.error().unwrap_or_else(|| "not connected".into());
            return Err(ControlError::InputLost {
                controller: "gamepad",
                reason: format!("{}: {why}", self.pad.snapshot().name),
            });
        };
        let held = |b: Button| buttons & b.bit() != 0;
        if held(Button::Estop) {
            return Err(ControlError::InputLost {
                controller: "gamepad",
                reason: "the gamepad's e-stop button was pressed".into(),
            });
        }
        // the stick acts only once it has been seen centred since the start: a resting thumb or
        // a trigger mapped by mistake (resting at −1) gives no torque
        self.centred |= stick == 0.0;
        // with a hold-to-enable button mapped, the stick acts only while it is held
        let enabled = !self.needs_enable || held(Button::Enable);
        let mut u = if self.centred && enabled { stick * self.limit.nm() } else { 0.0 };
        if held(Button::TakeOverA) && held(Button::TakeOverB) {
            u = self.lqr.control(m)?.torque_nm.unwrap_or(0.0);
        }
        if m.vel_rad_s.abs() > self.max_vel_rad_s {
            u = 0.0;
        }
        Ok(Output::torque(self.limit.clamp(u)))
    }
    fn gamepad(&self) -> Option<Arc<GamepadShared>> {
        Some(Arc::clone(&self.pad))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::lqr::LqrWeights;
    use crate::input::GamepadMapping;
    use crate::input::mapping::AxisRange;
    use crate::plant::PendulumParams;
    use evdev::{AbsoluteAxisCode, AbsoluteAxisEvent, KeyCode, KeyEvent};

    const RANGE: AxisRange = AxisRange { min: -32768, max: 32767 };

    fn setup() -> (Gamepad, Arc<GamepadShared>, GamepadMapping) {
        let pad = Arc::new(GamepadShared::new("test pad"));
        pad.set_connected(true);
        setup_with(pad)
    }

    /// A controller on `pad`, reset and shown a centred stick.
    fn setup_with(pad: Arc<GamepadShared>) -> (Gamepad, Arc<GamepadShared>, GamepadMapping) {
        let p = PendulumParams::new(0.57288, 0.5, 0.1, 0.0, 9.81, None);
        let limit = TorqueLimit::new(1.0);
        let lqr = Lqr::new(p, limit, LqrWeights { q_diag: [10.0, 1.0], r: 1.0, rho: None, clip: false }).expect("lqr");
        let mut c = Gamepad::new(Arc::clone(&pad), lqr, limit, MAX_VEL_RAD_S);
        c.reset(&State::DOWN);
        c.control(&at(0.0, 0.0)).expect("connected"); // the stick is seen centred
        (c, pad, GamepadMapping::default())
    }

    fn at(pos: f64, vel: f64) -> Measurement {
        Measurement { pos_rad: pos, vel_rad_s: vel, torque_nm: 0.0, time_s: 0.0 }
    }

    fn tau(c: &mut Gamepad, m: Measurement) -> f64 {
        c.control(&m).expect("ok").torque_nm.expect("a torque")
    }

    #[test]
    fn the_stick_drives_the_torque_and_a_held_stick_stays_valid() {
        let (mut c, pad, m) = setup();
        // off centre from the start: no torque until it has been centred once
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, 32767), RANGE, &pad);
        let mut fresh = Gamepad::new(std::sync::Arc::clone(&pad), c.lqr.clone(), TorqueLimit::new(1.0), MAX_VEL_RAD_S);
        fresh.reset(&State::DOWN);
        assert_eq!(tau(&mut fresh, at(0.0, 0.0)), 0.0, "off centre at the start");
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, 0), RANGE, &pad);
        assert_eq!(tau(&mut fresh, at(0.0, 0.0)), 0.0);
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, 32767), RANGE, &pad);
        assert_eq!(tau(&mut fresh, at(0.0, 0.0)), 1.0, "centred once: it acts");
        assert_eq!(tau(&mut c, at(0.0, 0.0)), 1.0);
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, -16384), RANGE, &pad);
        let want = m.normalise(-16384, RANGE);
        assert!((tau(&mut c, at(0.0, 0.0)) - want).abs() < 1e-12);
        // no event for a while: still the same value (a held stick is not stale)
        std::thread::sleep(std::time::Duration::from_millis(30));
        assert!((tau(&mut c, at(0.0, 0.0)) - want).abs() < 1e-12);
        // the dead zone
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, 600), RANGE, &pad);
        assert_eq!(tau(&mut c, at(0.0, 0.0)), 0.0);
    }

    #[test]
    fn both_shoulders_hand_over_to_lqr_and_speed_cuts_off() {
        let (mut c, pad, m) = setup();
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, 32767), RANGE, &pad);
        m.apply(&KeyEvent::new(KeyCode::BTN_TL, 1), RANGE, &pad);
        assert_eq!(tau(&mut c, at(3.0, 0.0)), 1.0, "one button is not a take-over");
        m.apply(&KeyEvent::new(KeyCode::BTN_TR, 1), RANGE, &pad);
        let near = at(std::f64::consts::PI + 0.05, 0.0);
        let mut lqr = c.lqr.clone();
        let want = lqr.control(&near).expect("ok").torque_nm.expect("LQR fits near the top");
        assert_eq!(tau(&mut c, near), want);
        // far from the top LQR does not fit the limit: zero, as the reference's None
        assert_eq!(tau(&mut c, at(0.5, 0.0)), 0.0);
        m.apply(&KeyEvent::new(KeyCode::BTN_TR, 0), RANGE, &pad);
        assert_eq!(tau(&mut c, at(3.0, 10.5)), 0.0, "above 10 rad/s: no torque");
        assert_eq!(tau(&mut c, at(3.0, -9.9)), 1.0);
    }

    #[test]
    fn with_a_hold_to_enable_button_the_stick_acts_only_while_it_is_held() {
        let (c, pad, _) = setup();
        let mut c = c.with_enable_button(true);
        let m = GamepadMapping { enable: Some(KeyCode::BTN_SOUTH), ..GamepadMapping::default() };
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, 32767), RANGE, &pad);
        assert_eq!(tau(&mut c, at(0.0, 0.0)), 0.0, "not held: no torque");
        m.apply(&KeyEvent::new(KeyCode::BTN_SOUTH, 1), RANGE, &pad);
        assert_eq!(tau(&mut c, at(0.0, 0.0)), 1.0);
        m.apply(&KeyEvent::new(KeyCode::BTN_SOUTH, 0), RANGE, &pad);
        assert_eq!(tau(&mut c, at(0.0, 0.0)), 0.0, "released: no torque, the stick still at full");
    }

    #[test]
    fn a_lost_device_or_the_estop_button_fails_at_once_and_never_reuses_the_stick() {
        let (mut c, pad, m) = setup();
        m.apply(&AbsoluteAxisEvent::new(AbsoluteAxisCode::ABS_X, 32767), RANGE, &pad);
        assert_eq!(tau(&mut c, at(0.0, 0.0)), 1.0);
        pad.lose("read error: No such device (os error 19)".into());
        let e = c.control(&at(0.0, 0.0)).unwrap_err().to_string();
        assert!(e.contains("test pad") && e.contains("No such device"), "{e}");
        let (mut c, pad, _) = setup();
        let m = GamepadMapping { estop: Some(KeyCode::BTN_SOUTH), ..GamepadMapping::default() };
        m.apply(&KeyEvent::new(KeyCode::BTN_SOUTH, 1), RANGE, &pad);
        assert!(c.control(&at(0.0, 0.0)).unwrap_err().to_string().contains("e-stop button"));
    }
}
