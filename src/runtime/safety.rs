//! The safety envelope: limit checks, the torque clamp, and the stop sequence after a trip.
//!
//! * Checks on every reply while the motor is enabled: |θ̇| ≤ `max_velocity_rad_s`,
//!   |θ| ≤ `max_position_rad` (multi-turn), no motor error code.
//! * Every controller output becomes a command here: `None` position/velocity zero kp/kd (as
//!   the reference motor loop), `None` torque is 0, NaN/inf anywhere trips, and the torque is
//!   clamped to the profile's torque limit.
//! * After a trip: one zero command (kp = kd = τ = 0), then `stop_damping_s` of damping
//!   (kp 0, kd = `stop_damping_kd`, desired velocity 0, τ 0), then disable.
//! * Every command sent — the controller's and the stop's — is then shaped by the torque
//!   bound (`crate::actuator::bound`), so feed-forward plus the firmware's PD stays within the
//!   limit over the whole period; at speed the damped stop brakes at the limit, not at kd·|v|.
//! * A first-order thermal estimate of the RMS torque ([`ThermalEstimate`]) warns at 90 % of
//!   `rms_torque_limit_nm` and trips above it.

use crate::actuator::{MotorCommand, MotorState};
use crate::config::SafetyLimits;
use crate::telemetry::Fault;

/// The trip caused by a reply, if any (velocity first, then position, then motor code).
pub fn check_reply(limits: &SafetyLimits, m: &MotorState) -> Option<Fault> {
    // Written so that NaN trips as well.
    let vel_ok = m.vel_rad_s.abs() <= limits.max_velocity_rad_s;
    if !vel_ok {
        return Some(Fault::VelocityLimit);
    }
    let pos_ok = m.pos_rad.abs() <= limits.max_position_rad;
    if !pos_ok {
        return Some(Fault::PositionLimit);
    }
    match m.error_code {
        Some(code) if code != 0 => Some(Fault::MotorError(code)),
        _ => None,
    }
}

/// First-order thermal estimate of the RMS torque: the mean square follows τ² with the time
/// constant `rms_window_s` (`m ← m + (τ² − m)·dt/window`), as a winding's temperature rise
/// follows its I²R losses. Allocation-free, one multiply-add per tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalEstimate {
    mean_square_nm2: f64,
    alpha: f64,
    limit_nm: f64,
    warned: bool,
}

/// What the thermal estimate says after a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ThermalStatus {
    /// Below the warning share.
    Ok,
    /// It just crossed the warning share (reported once until it falls back below 80 %).
    Warning(f64),
    /// Above the limit.
    Trip(f64),
}

impl ThermalEstimate {
    /// An estimate for `limits` at `period_s`.
    pub fn new(limits: &SafetyLimits, period_s: f64) -> Self {
        Self {
            mean_square_nm2: 0.0,
            alpha: (period_s / limits.rms_window_s).min(1.0),
            limit_nm: limits.rms_torque_limit_nm,
            warned: false,
        }
    }
    /// The RMS torque estimate, N·m.
    pub fn rms_nm(&self) -> f64 {
        self.mean_square_nm2.sqrt()
    }
    /// Feed one period's applied torque.
    pub fn update(&mut self, torque_nm: f64) -> ThermalStatus {
        let t2 = if torque_nm.is_finite() { torque_nm * torque_nm } else { self.limit_nm * self.limit_nm * 4.0 };
        self.mean_square_nm2 += (t2 - self.mean_square_nm2) * self.alpha;
        let rms = self.rms_nm();
        if rms > self.limit_nm {
            return ThermalStatus::Trip(rms);
        }
        if rms < 0.8 * self.limit_nm {
            self.warned = false;
        }
        if !self.warned && rms >= crate::config::profile::RMS_WARNING_SHARE * self.limit_nm {
            self.warned = true;
            return ThermalStatus::Warning(rms);
        }
        ThermalStatus::Ok
    }
}

/// What the stop sequence wants this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StopStep {
    /// Send this command.
    Send(MotorCommand),
    /// The sequence is over: disable the motor.
    Disable,
}

/// Zero torque, then kd-only damping for a number of ticks, then disable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopSequence {
    zero_sent: bool,
    damping_ticks_left: u64,
    damping_kd: f64,
}

impl StopSequence {
    /// A stop with `stop_damping_s` of damping at `period_s`.
    pub fn new(limits: &SafetyLimits, period_s: f64) -> Self {
        Self {
            zero_sent: false,
            damping_ticks_left: (limits.stop_damping_s / period_s).round() as u64,
            damping_kd: limits.stop_damping_kd,
        }
    }
    /// The next step.
    pub fn next_step(&mut self) -> StopStep {
        if !self.zero_sent {
            self.zero_sent = true;
            StopStep::Send(MotorCommand::ZERO)
        } else if self.damping_ticks_left > 0 {
            self.damping_ticks_left -= 1;
            StopStep::Send(MotorCommand { kd: self.damping_kd, ..MotorCommand::ZERO })
        } else {
            StopStep::Disable
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> SafetyLimits {
        SafetyLimits {
            max_velocity_rad_s: 10.0,
            max_position_rad: 5.0,
            max_missed_replies: 3,
            reply_timeout_s: 0.002,
            max_overruns: 2,
            stop_damping_kd: 0.5,
            stop_damping_s: 0.02,
            rms_torque_limit_nm: 2.0,
            rms_window_s: 1.0,
            shadow_window_s: 0.25,
            shadow_warn_rad: 0.02,
            guard_horizon_s: 0.0,
        }
    }

    #[test]
    fn reply_checks() {
        let l = limits();
        let ok = MotorState { pos_rad: 4.9, vel_rad_s: -9.9, ..Default::default() };
        assert_eq!(check_reply(&l, &ok), None);
        assert_eq!(check_reply(&l, &MotorState { vel_rad_s: 10.5, ..ok }), Some(Fault::VelocityLimit));
        assert_eq!(check_reply(&l, &MotorState { pos_rad: -5.5, ..ok }), Some(Fault::PositionLimit));
        assert_eq!(check_reply(&l, &MotorState { vel_rad_s: f64::NAN, ..ok }), Some(Fault::VelocityLimit));
        assert_eq!(check_reply(&l, &MotorState { error_code: Some(2), ..ok }), Some(Fault::MotorError(2)));
        assert_eq!(check_reply(&l, &MotorState { error_code: Some(0), ..ok }), None);
    }

    #[test]
    fn thermal_estimate_warns_then_trips_and_recovers() {
        let mut t = ThermalEstimate::new(&limits(), 0.01);
        assert_eq!(t.update(1.0), ThermalStatus::Ok);
        let mut saw_warning = None;
        let mut tripped = None;
        for k in 0..2000 {
            match t.update(3.0) {
                ThermalStatus::Warning(rms) => saw_warning = saw_warning.or(Some((k, rms))),
                ThermalStatus::Trip(rms) => {
                    tripped = Some((k, rms));
                    break;
                }
                ThermalStatus::Ok => {}
            }
        }
        let (kw, rw) = saw_warning.expect("a warning before the trip");
        let (kt, rt) = tripped.expect("3 N·m held against a 2 N·m rating trips");
        assert!(kw < kt && rw >= 1.8 && rt > 2.0, "{kw} {rw} {kt} {rt}");
        // about one window (1 s = 100 ticks) of 3 N·m reaches 2 N·m RMS: −ln(1 − 4/9)·100 ≈ 59
        assert!((50..70).contains(&kt), "{kt}");
        for _ in 0..1000 {
            t.update(0.0);
        }
        assert!(t.rms_nm() < 0.05, "{}", t.rms_nm());
    }

    #[test]
    fn stop_sequence_zero_damp_disable() {
        let mut s = StopSequence::new(&limits(), 0.01);
        assert_eq!(s.next_step(), StopStep::Send(MotorCommand::ZERO));
        let damp = StopStep::Send(MotorCommand { kd: 0.5, ..MotorCommand::ZERO });
        assert_eq!(s.next_step(), damp);
        assert_eq!(s.next_step(), damp);
        assert_eq!(s.next_step(), StopStep::Disable);
    }
}
