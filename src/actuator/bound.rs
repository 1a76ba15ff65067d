//! The torque bound: the torque the motor applies never exceeds the limit, over the whole
//! control period, feed-forward and firmware PD together.
//!
//! The firmware applies `τ(t) = kp·(p_des − p(t)) + kd·(v_des − v(t)) + τ_ff` continuously
//! between two commands, so clamping `τ_ff` alone bounds nothing once `kp` or `kd` is non-zero:
//! the state moves while the command is held. The argument (`docs/safety.md#the-torque-bound`):
//!
//! 1. A command computed from the reply at time `t_m` is sent at the next tick (within `T`) and
//!    acts until the next command replaces it, one period later or, when that tick waits for a
//!    reply, `t_reply` later: at most `H = (1 + d)·T + (1 + n)·max(T, t_reply)` after `t_m`
//!    (`T` the period, `d` the reply delay in periods, `n` replies missed since, `t_reply` the
//!    reply timeout). Deadline overruns lengthen it; they trip after `safety.max_overruns`.
//! 2. While `|τ| ≤ L`, the plant's acceleration is at most
//!    `a = μ·(L + m·g·l + b·(|v| + 1) + F_c)/I` (μ = [`MODEL_MARGIN`] covers a plant heavier or
//!    more damped than its profile), so during `H` the state stays in
//!    `|p − p_m| ≤ |v_m|·H + a·H²/2 + ε_p` and `|v − v_m| ≤ a·H + ε_v`, where `ε_p`, `ε_v` are the
//!    measurement and setpoint quantisation.
//! 3. Over that box the PD term lies within `c ± w`, with `c = kp·(p_des − p_m) + kd·(v_des − v_m)`
//!    and `w = kp·(|v_m|·H + a·H²/2 + ε_p) + kd·(a·H + ε_v) + ε_τ`.
//! 4. [`TorqueEnvelope::shape`] makes `|c + τ_ff| ≤ L − w`: it clamps the requested total
//!    `c + τ_ff` to `±(L − w)`, pulls the setpoints towards the measured state until
//!    `|c| ≤ L − w`, and gives `τ_ff` the difference (so `|τ_ff| ≤ 2(L − w)`). The gains reach
//!    the motor rounded to their 12-bit codes, which changes `c` by up to one gain LSB times
//!    the error it multiplies; that is taken off `L − w` first.
//!    So `|τ(t)| ≤ L` on the whole box, hence (by continuity, the first time `|τ|` would pass `L`
//!    the state is still inside the box) for the whole of `H`.
//! 5. That needs `w < L`. Gains whose `w` at the envelope's speed limit exceeds
//!    [`GAIN_SHARE`]·L are refused when the profile loads ([`TorqueEnvelope::check_gains`]);
//!    at run time (after a trip above the speed limit, or with replies missing) the gains are
//!    scaled down until `w = GAIN_SHARE·L`.
//!
//! 6. A reply velocity at the edge of the variant's range is saturated (the true speed may be
//!    higher), so the box of step 2 is unknown: the `kd` term is then replaced by its value at
//!    the measured state, sent as feed-forward (the sign of a brake is still right, and
//!    within one horizon the speed cannot reverse from there).
//!
//! With `kp = kd = 0` the bound is the plain clamp `|τ_ff| ≤ L`. The encoder then rounds the
//! torque field towards zero (`hardware::protocol::encode_command_bounded`), so the decoded
//! command never exceeds what was shaped here.

use super::MotorCommand;

/// Factor on the model's acceleration bound (a plant up to this much "faster" than its
/// profile is still covered).
pub const MODEL_MARGIN: f64 = 1.5;

/// The largest share of the limit the firmware PD's spread over one horizon may take; the
/// rest is left to the feed-forward torque.
pub const GAIN_SHARE: f64 = 0.8;

/// Motor-side gains that cannot be bounded inside the safety envelope.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "(kp {kp} N·m/rad, kd {kd} N·m·s/rad) lets the firmware's PD term swing by ±{spread_nm:.3} N·m \
     within one control horizon at the speed limit {speed_rad_s} rad/s, more than {share:.0} % of the \
     torque limit {limit_nm} N·m (accepted: kp·{dp_rad:.4} + kd·{dv_rad_s:.4} ≤ {allowed_nm:.3})"
)]
pub struct BoundError {
    /// The position gain.
    pub kp: f64,
    /// The velocity gain.
    pub kd: f64,
    /// The PD term's half-width over the horizon, N·m.
    pub spread_nm: f64,
    /// The speed limit it was evaluated at, rad/s.
    pub speed_rad_s: f64,
    /// The torque limit, N·m.
    pub limit_nm: f64,
    /// [`GAIN_SHARE`] in percent.
    pub share: f64,
    /// The position spread kp multiplies, rad.
    pub dp_rad: f64,
    /// The velocity spread kd multiplies, rad/s.
    pub dv_rad_s: f64,
    /// The largest allowed spread, N·m.
    pub allowed_nm: f64,
}

/// The plant and link figures the bound needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueEnvelope {
    /// The limit |τ| stays under, N·m.
    pub limit_nm: f64,
    /// m·g·l, N·m.
    pub mgl_nm: f64,
    /// Moment of inertia, kg·m².
    pub inertia_kgm2: f64,
    /// Viscous friction, N·m·s/rad.
    pub damping_nms: f64,
    /// Coulomb friction, N·m.
    pub coulomb_nm: f64,
    /// The control period, s.
    pub period_s: f64,
    /// Reply delay, periods (the simulated motor's; 0 on the bench).
    pub delay_periods: u32,
    /// Reply timeout, s.
    pub reply_timeout_s: f64,
    /// Position quantum of a reply and of a setpoint, rad.
    pub pos_lsb_rad: f64,
    /// Velocity quantum, rad/s.
    pub vel_lsb_rad_s: f64,
    /// Torque quantum, N·m.
    pub torque_lsb_nm: f64,
    /// The variant's velocity range `±v_max`, rad/s: a reply at its edge is saturated.
    pub vel_range_rad_s: f64,
    /// Position-gain quantum, N·m/rad (the motor applies the gain rounded to its code).
    pub kp_lsb: f64,
    /// Velocity-gain quantum, N·m·s/rad.
    pub kd_lsb: f64,
}

impl TorqueEnvelope {
    /// The horizon a command computed from a reply `stale` periods old may act for, s.
    pub fn horizon_s(&self, stale: u32) -> f64 {
        let wait_s = self.period_s.max(self.reply_timeout_s);
        f64::from(1 + self.delay_periods) * self.period_s + f64::from(1 + stale) * wait_s
    }

    /// `(Δp, Δv)`: how far position and velocity may move from a measurement at `speed_rad_s`
    /// within the horizon, quantisation included.
    pub fn spread(&self, speed_rad_s: f64, stale: u32) -> (f64, f64) {
        let h = self.horizon_s(stale);
        let a0 = (self.limit_nm + self.mgl_nm + self.coulomb_nm) / self.inertia_kgm2;
        let a = MODEL_MARGIN * (a0 + self.damping_nms * (speed_rad_s + 1.0 + a0 * h) / self.inertia_kgm2);
        let dv = a * h + 2.0 * self.vel_lsb_rad_s;
        let dp = speed_rad_s * h + 0.5 * a * h * h + 2.0 * self.pos_lsb_rad;
        (dp, dv)
    }

    /// Half-width of the firmware PD term over the horizon, N·m.
    pub fn pd_spread_nm(&self, kp: f64, kd: f64, speed_rad_s: f64, stale: u32) -> f64 {
        if kp == 0.0 && kd == 0.0 {
            return 0.0;
        }
        let (dp, dv) = self.spread(speed_rad_s, stale);
        kp * dp + kd * dv + self.torque_lsb_nm
    }

    /// Refuse gains whose PD spread at the envelope's speed limit takes more than
    /// [`GAIN_SHARE`] of the limit. Returns the spread when accepted.
    pub fn check_gains(&self, kp: f64, kd: f64, max_speed_rad_s: f64) -> Result<f64, BoundError> {
        let w = self.pd_spread_nm(kp, kd, max_speed_rad_s, 0);
        let allowed = GAIN_SHARE * self.limit_nm;
        if w.is_finite() && w <= allowed {
            return Ok(w);
        }
        let (dp, dv) = self.spread(max_speed_rad_s, 0);
        Err(BoundError {
            kp,
            kd,
            spread_nm: w,
            speed_rad_s: max_speed_rad_s,
            limit_nm: self.limit_nm,
            share: GAIN_SHARE * 100.0,
            dp_rad: dp,
            dv_rad_s: dv,
            allowed_nm: allowed,
        })
    }

    /// The command to send instead of `cmd`, given the last measured `(pos_rad, vel_rad_s)`,
    /// `stale` periods old: the applied torque stays within ±limit over the whole horizon.
    pub fn shape(&self, cmd: &MotorCommand, pos_rad: f64, vel_rad_s: f64, stale: u32) -> MotorCommand {
        let all = [cmd.pos_rad, cmd.vel_rad_s, cmd.kp, cmd.kd, cmd.torque_nm, pos_rad, vel_rad_s];
        if !all.iter().all(|v| v.is_finite()) || cmd.kp < 0.0 || cmd.kd < 0.0 {
            return MotorCommand::ZERO;
        }
        let limit = self.limit_nm;
        let speed = vel_rad_s.abs();
        let (mut kp, mut kd, mut ff) = (cmd.kp, cmd.kd, cmd.torque_nm);
        if speed >= self.vel_range_rad_s - 2.0 * self.vel_lsb_rad_s && kd > 0.0 {
            ff += kd * (cmd.vel_rad_s - vel_rad_s);
            kd = 0.0;
        }
        let mut w = self.pd_spread_nm(kp, kd, speed, stale);
        let allowed = GAIN_SHARE * limit;
        if w > allowed {
            let s = (allowed - self.torque_lsb_nm).max(0.0) / (w - self.torque_lsb_nm);
            (kp, kd) = (kp * s, kd * s);
            w = self.pd_spread_nm(kp, kd, speed, stale).min(allowed);
        }
        let (p_des, v_des) = (cmd.pos_rad, cmd.vel_rad_s);
        let asked = kp * (p_des - pos_rad) + kd * (v_des - vel_rad_s) + ff;
        let room0 = (limit - w).max(0.0);
        let (p_des, v_des, _) = fit(kp, kd, p_des, v_des, pos_rad, vel_rad_s, room0);
        // The gains reach the motor rounded to their codes: up to one LSB each, times the error
        // they multiply over the horizon, which the feed-forward can no longer offset.
        let (dp, dv) = self.spread(speed, stale);
        // A zero gain is sent as code 0, exactly.
        let lsb_if = |gain: f64, lsb: f64| if gain > 0.0 { lsb } else { 0.0 };
        let quant = lsb_if(kp, self.kp_lsb) * ((p_des - pos_rad).abs() + dp)
            + lsb_if(kd, self.kd_lsb) * ((v_des - vel_rad_s).abs() + dv);
        let room = (room0 - quant).max(0.0);
        let (p_des, v_des, c) = fit(kp, kd, p_des, v_des, pos_rad, vel_rad_s, room);
        // What the controller asked in total, clamped; the feed-forward takes the difference.
        let total = asked.clamp(-room, room);
        let torque_nm = if total == asked && c + ff == asked { ff } else { total - c };
        MotorCommand { pos_rad: p_des, vel_rad_s: v_des, kp, kd, torque_nm }
    }
}

/// Pull the setpoints towards the measured state until the PD centre fits in `±room`;
/// returns the setpoints and the centre.
fn fit(kp: f64, kd: f64, p_des: f64, v_des: f64, pos_rad: f64, vel_rad_s: f64, room: f64) -> (f64, f64, f64) {
    let c = kp * (p_des - pos_rad) + kd * (v_des - vel_rad_s);
    if c.abs() <= room {
        return (p_des, v_des, c);
    }
    let s = room / c.abs();
    // Exactly ±room, so a command without feed-forward keeps τ_ff = 0.
    (pos_rad + s * (p_des - pos_rad), vel_rad_s + s * (v_des - vel_rad_s), room.copysign(c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The built-in sim profile's figures (m 0.57288 kg, l 0.5 m, b 0.1, 200 Hz, AK80-6 V1.1).
    fn env() -> TorqueEnvelope {
        TorqueEnvelope {
            limit_nm: 2.5,
            mgl_nm: 0.57288 * 9.81 * 0.5,
            inertia_kgm2: 0.57288 * 0.25,
            damping_nms: 0.1,
            coulomb_nm: 0.0,
            period_s: 0.005,
            delay_periods: 0,
            reply_timeout_s: 0.002,
            pos_lsb_rad: 25.0 / 65535.0,
            vel_lsb_rad_s: 90.0 / 4095.0,
            torque_lsb_nm: 24.0 / 4095.0,
            vel_range_rad_s: 45.0,
            kp_lsb: 500.0 / 4095.0,
            kd_lsb: 5.0 / 4095.0,
        }
    }

    #[test]
    fn torque_only_is_the_plain_clamp() {
        let e = env();
        assert_eq!(e.shape(&MotorCommand::torque(9.0), 1.0, 3.0, 0), MotorCommand::torque(2.5));
        assert_eq!(e.shape(&MotorCommand::torque(-1.0), 1.0, 3.0, 0), MotorCommand::torque(-1.0));
        assert_eq!(e.shape(&MotorCommand::torque(f64::NAN), 1.0, 3.0, 0), MotorCommand::ZERO);
    }

    #[test]
    fn unboundable_gains_are_refused_and_moderate_ones_accepted() {
        let e = env();
        let err = e.check_gains(500.0, 5.0, 20.0).unwrap_err();
        assert!(err.to_string().contains("kp 500 N·m/rad, kd 5 N·m·s/rad"), "{err}");
        assert!(e.check_gains(50.0, 0.0, 20.0).is_err(), "pid with motor.kp=50");
        let w = e.check_gains(3.0, 0.1, 20.0).unwrap();
        assert!(w < 2.0, "{w}");
        assert_eq!(e.check_gains(0.0, 0.0, 20.0), Ok(0.0));
    }

    #[test]
    fn the_damped_stop_at_speed_brakes_at_the_limit() {
        // A kd-only stop at 20 rad/s: kd 0.5 would ask −10 N·m.
        let e = env();
        let s = e.shape(&MotorCommand { kd: 0.5, ..MotorCommand::ZERO }, 3.0, 20.0, 0);
        let w = e.pd_spread_nm(s.kp, s.kd, 20.0, 0);
        let centre = s.law_torque_nm(3.0, 20.0);
        assert!(centre < 0.0 && centre.abs() + w <= 2.5 + 1e-12, "{s:?} centre {centre} w {w}");
        assert!(centre.abs() > 1.5, "still brakes hard: {centre}");
    }

    #[test]
    fn a_saturated_velocity_reply_brakes_by_feed_forward() {
        let e = TorqueEnvelope { vel_range_rad_s: 22.5, ..env() };
        let s = e.shape(&MotorCommand { kd: 0.5, ..MotorCommand::ZERO }, 0.0, 22.5, 0);
        assert_eq!((s.kp, s.kd), (0.0, 0.0), "{s:?}");
        assert!(s.torque_nm < -2.0 && s.torque_nm >= -2.5, "{s:?}");
    }

    proptest! {
        /// Over the box of reachable states, the shaped command's law never exceeds the limit.
        #[test]
        fn shaped_law_within_limit_on_the_box(
            p in -12.0f64..12.0, v in -30.0f64..30.0, pd in -20.0f64..20.0, vd in -40.0f64..40.0,
            kp in 0.0f64..500.0, kd in 0.0f64..5.0, ff in -18.0f64..18.0, stale in 0u32..4,
            corner in 0usize..4,
        ) {
            let e = env();
            let s = e.shape(&MotorCommand { pos_rad: pd, vel_rad_s: vd, kp, kd, torque_nm: ff }, p, v, stale);
            let (dp, dv) = e.spread(v.abs(), stale);
            let (sp, sv) = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)][corner];
            let tau = s.law_torque_nm(p + sp * dp, v + sv * dv);
            prop_assert!(tau.abs() <= 2.5 + 1e-9, "{s:?}: {tau}");
        }
    }
}
