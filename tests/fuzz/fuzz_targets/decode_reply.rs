//! Coverage-guided fuzz target for the CAN codec (see `tests/fuzz/README.md`).
//!
//! The input is taken three ways, for every shipped motor variant:
//! 1. as one reply payload of any length: [`decode_reply`] / [`decode_reply_from`] must never
//!    panic, accept exactly the 6- and 8-byte payloads, and return finite values within the
//!    variant's ranges that re-encode to within one LSB;
//! 2. as a stream of 8-byte command frames: [`SpecialFrame::parse`] and [`decode_command`]
//!    (in range, re-encode within one code per field), plus `parse` on the whole input;
//! 3. as a stream of `reply_len`-byte replies whose raw positions feed the driver's
//!    [`MultiTurn`] unwrapper: each step moves by the signed 16-bit difference, the offset
//!    stays a whole number of wraps, and the position in rad is finite and, before any wrap,
//!    equal to the single-reply decode.

#![no_main]

use libfuzzer_sys::fuzz_target;
use pendulum::hardware::multiturn::{PERIOD_COUNTS, counts_to_rad};
use pendulum::actuator::MotorSpec;
use pendulum::hardware::{MultiTurn, ProtocolError, SpecialFrame, decode_command, decode_reply, decode_reply_from, encode_command, encode_reply};

/// Relative slack for "within one LSB" comparisons (rounding of the scaling itself).
const SLACK: f64 = 1.0 + 1e-9;

fn within(x: f64, min: f64, max: f64) -> bool {
    x.is_finite() && (min..=max).contains(&x)
}

fn check_reply(data: &[u8], spec: &MotorSpec) {
    let len = data.len();
    let reply = match decode_reply(data, spec) {
        Ok(r) => r,
        Err(e) => {
            assert_eq!(e, ProtocolError::BadLength { len }, "{data:02X?}");
            assert!(len != 6 && len != 8, "valid length rejected: {data:02X?}");
            assert!(!e.to_string().is_empty());
            assert_eq!(decode_reply_from(0, data, spec), Err(e));
            return;
        }
    };
    assert!(len == 6 || len == 8, "accepted length {len}");
    assert_eq!(reply.motor_id, data[0]);
    assert_eq!(reply.raw_pos, u16::from_be_bytes([data[1], data[2]]));
    assert!(within(reply.pos_rad, -spec.p_max_rad, spec.p_max_rad), "{}: {reply:?}", spec.name);
    assert!(within(reply.vel_rad_s, -spec.v_max_rad_s, spec.v_max_rad_s), "{}: {reply:?}", spec.name);
    assert!(within(reply.torque_nm, -spec.t_max_nm, spec.t_max_nm), "{}: {reply:?}", spec.name);
    if len == 8 {
        let temp = reply.temperature_c.expect("8-byte reply has a temperature");
        assert!(within(temp, -40.0, 215.0), "{temp}");
        assert_eq!(reply.error_code, Some(data[7]));
        let fault = reply.fault().expect("8-byte reply has an error code");
        assert_eq!(fault.code(), data[7]);
        assert_eq!(reply.check_fault().is_err(), data[7] != 0);
        assert!(!fault.to_string().is_empty());
    } else {
        assert_eq!((reply.temperature_c, reply.error_code, reply.fault()), (None, None, None));
        assert!(reply.check_fault().is_ok());
    }

    // Routing: the own ID is accepted, any other is rejected as a wrong motor.
    assert_eq!(decode_reply_from(data[0], data, spec), Ok(reply));
    let other = data[0].wrapping_add(1);
    assert_eq!(
        decode_reply_from(other, data, spec),
        Err(ProtocolError::WrongMotorId { expected: other, got: data[0] })
    );

    // The emulator's encoder takes the decoded values back to within one LSB.
    let temp = reply.temperature_c.unwrap_or(0.0);
    let (bytes, out_len) = encode_reply(
        reply.motor_id,
        reply.pos_rad,
        reply.vel_rad_s,
        reply.torque_nm,
        temp,
        reply.error_code.unwrap_or(0),
        spec,
    );
    assert_eq!(out_len, usize::from(spec.reply_len));
    let again = decode_reply(&bytes[..out_len], spec).expect("encoder output has a valid length");
    assert_eq!(again.motor_id, reply.motor_id);
    assert!((again.pos_rad - reply.pos_rad).abs() <= spec.pos_lsb_rad() * SLACK, "{reply:?} → {again:?}");
    assert!((again.vel_rad_s - reply.vel_rad_s).abs() <= spec.vel_lsb_rad_s() * SLACK, "{reply:?} → {again:?}");
    assert!((again.torque_nm - reply.torque_nm).abs() <= spec.torque_lsb_nm() * SLACK, "{reply:?} → {again:?}");
    if let (Some(t0), Some(t1)) = (reply.temperature_c, again.temperature_c) {
        assert_eq!(t0, t1, "whole degrees survive the round trip");
        assert_eq!(again.error_code, reply.error_code);
    }
}

/// The five raw fields of a command frame, independently of the crate (`p:16 | v:12 | kp:12 |
/// kd:12 | t:12`, MSB first).
fn command_codes(d: &[u8; 8]) -> [u32; 5] {
    let b = |i: usize| u32::from(d[i]);
    [
        (b(0) << 8) | b(1),
        (b(2) << 4) | (b(3) >> 4),
        ((b(3) & 0xF) << 8) | b(4),
        (b(5) << 4) | (b(6) >> 4),
        ((b(6) & 0xF) << 8) | b(7),
    ]
}

fn check_command(frame: &[u8; 8], spec: &MotorSpec) {
    let special = SpecialFrame::parse(frame);
    if let Some(s) = special {
        assert_eq!(&s.bytes(), frame);
    } else {
        assert!(frame[..7] != [0xFF; 7] || !(0xFC..=0xFE).contains(&frame[7]), "missed a special frame");
    }
    let cmd = decode_command(frame, spec);
    assert!(within(cmd.pos_rad, -spec.p_max_rad, spec.p_max_rad), "{}: {cmd:?}", spec.name);
    assert!(within(cmd.vel_rad_s, -spec.v_max_rad_s, spec.v_max_rad_s), "{}: {cmd:?}", spec.name);
    assert!(within(cmd.kp, 0.0, spec.kp_max), "{}: {cmd:?}", spec.name);
    assert!(within(cmd.kd, 0.0, spec.kd_max), "{}: {cmd:?}", spec.name);
    assert!(within(cmd.torque_nm, -spec.t_max_nm, spec.t_max_nm), "{}: {cmd:?}", spec.name);

    // Re-encoding never yields a special frame and loses at most one code per field (the
    // truncating codec), except the torque of a saturated frame, lowered by up to 3 codes so
    // it cannot alias enter/exit/zero.
    let again = encode_command(&cmd, spec);
    assert_eq!(SpecialFrame::parse(&again), None, "{frame:02X?} re-encodes to a special frame");
    let (orig, re) = (command_codes(frame), command_codes(&again));
    for (i, (o, r)) in orig.into_iter().zip(re).enumerate() {
        let slack = if i == 4 && frame[..7] == [0xFF; 7] { 4 } else { 1 };
        assert!(r <= o && o - r <= slack, "{}: field {i} of {frame:02X?} → {again:02X?}", spec.name);
    }
}

fn check_multiturn(data: &[u8], spec: &MotorSpec) {
    let mut turns = MultiTurn::new();
    let mut prev: Option<(u16, i64)> = None;
    for chunk in data.chunks(usize::from(spec.reply_len)) {
        let Ok(reply) = decode_reply(chunk, spec) else {
            continue;
        };
        // A reply from motor 0 stands for a re-zero: the driver forgets its history.
        if reply.motor_id == 0 {
            turns.reset();
            assert_eq!(turns, MultiTurn::new());
            prev = None;
        }
        let raw = reply.raw_pos;
        let before = turns;
        let counts = turns.update_counts(raw);
        let mut replay = before;
        let pos_rad = replay.update(raw, spec);
        assert_eq!(replay, turns, "update and update_counts agree");
        assert_eq!(pos_rad, counts_to_rad(counts, spec));
        assert!(pos_rad.is_finite());
        assert_eq!(turns.last_raw, Some(raw));
        assert_eq!((counts - i64::from(raw)).rem_euclid(PERIOD_COUNTS), 0, "offset is whole wraps");
        assert_eq!(turns.turns_offset_counts, counts - i64::from(raw));
        assert_eq!(turns.wraps() * PERIOD_COUNTS, turns.turns_offset_counts);
        match prev {
            None => assert_eq!(counts, i64::from(raw), "first sample taken as-is"),
            Some((raw_prev, counts_prev)) => {
                let step = i64::from((raw as i16).wrapping_sub(raw_prev as i16));
                assert_eq!(counts - counts_prev, step, "moves by the shortest signed step");
                assert!((-32_768..=32_767).contains(&step));
            }
        }
        if turns.turns_offset_counts == 0 {
            assert_eq!(pos_rad, reply.pos_rad, "no wrap yet: the plain decode");
        }
        prev = Some((raw, counts));
    }
}

fuzz_target!(|data: &[u8]| {
    if let Some(s) = SpecialFrame::parse(data) {
        assert_eq!(&s.bytes()[..], data);
    }
    for spec in MotorSpec::all() {
        check_reply(data, spec);
        for chunk in data.chunks_exact(8) {
            let frame: &[u8; 8] = chunk.try_into().expect("chunks_exact(8)");
            check_command(frame, spec);
        }
        check_multiturn(data, spec);
    }
});
