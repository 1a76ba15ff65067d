//! MIT mini-cheetah reply frames: decoding (host side), encoding (emulator side), fault codes.
//!
//! Protocol (`docs/reference.md#reply-frame`): `data[0]` is the motor ID, then `p:16 | v:12 | τ:12` MSB
//! first on the same ranges as the command (the third field is labelled "current" in every
//! driver but is output torque in N·m). Ben Katz-style firmware (AK80-6 V1/V1.1) sends DLC 6;
//! newer firmware (AK10-9 V1.1, V2) sends DLC 8 with `byte6 = temperature + 40 °C` and
//! `byte7 = error code` (cubemars_driver_node). Bytes 6–7 are decoded only when the DLC is 8.
//! The axis direction is applied on the way back, as in the DFKI Python driver.
//!
//! Pure functions: no I/O, no allocation.

use std::fmt;

use super::protocol::{float_to_uint, uint_to_float};
use crate::actuator::MotorSpec;

/// Why a reply frame was not accepted (malformed, misrouted, or carrying a fault).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ProtocolError {
    /// The reply payload is neither 6 nor 8 bytes long.
    #[error("reply length '{len}' bytes is not one of the accepted 6 or 8")]
    BadLength {
        /// The received payload length (DLC).
        len: usize,
    },
    /// The reply's `data[0]` names a different motor than the one addressed.
    #[error("reply from motor '{got}', expected motor '{expected}'")]
    WrongMotorId {
        /// The motor ID that was addressed.
        expected: u8,
        /// The motor ID found in `data[0]`.
        got: u8,
    },
    /// An 8-byte reply carries a non-zero error code.
    #[error("motor '{motor_id}' reports fault {fault}")]
    MotorFault {
        /// The motor that reported it.
        motor_id: u8,
        /// The decoded error code.
        fault: MotorFault,
    },
}

/// Offset of the temperature byte: °C = `byte6 - 40`.
const TEMPERATURE_OFFSET_C: f64 = 40.0;

/// Error code of an 8-byte reply (cubemars_driver_node `ErrorCode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotorFault {
    /// 0: no fault.
    NoFault,
    /// 1: motor winding over-temperature.
    MotorOverTemp,
    /// 2: over-current.
    OverCurrent,
    /// 3: supply over-voltage.
    OverVoltage,
    /// 4: supply under-voltage.
    UnderVoltage,
    /// 5: encoder fault.
    EncoderFault,
    /// 6: MOSFET over-temperature.
    MosfetOverTemp,
    /// 7: motor stall.
    MotorStall,
    /// Any other code.
    Unknown(u8),
}

impl MotorFault {
    /// Decode an error byte.
    pub fn from_code(code: u8) -> Self {
        match code {
            0 => Self::NoFault,
            1 => Self::MotorOverTemp,
            2 => Self::OverCurrent,
            3 => Self::OverVoltage,
            4 => Self::UnderVoltage,
            5 => Self::EncoderFault,
            6 => Self::MosfetOverTemp,
            7 => Self::MotorStall,
            other => Self::Unknown(other),
        }
    }

    /// The error byte.
    pub fn code(self) -> u8 {
        match self {
            Self::NoFault => 0,
            Self::MotorOverTemp => 1,
            Self::OverCurrent => 2,
            Self::OverVoltage => 3,
            Self::UnderVoltage => 4,
            Self::EncoderFault => 5,
            Self::MosfetOverTemp => 6,
            Self::MotorStall => 7,
            Self::Unknown(code) => code,
        }
    }

    /// Whether this is an actual fault (anything but [`MotorFault::NoFault`]).
    pub fn is_fault(self) -> bool {
        self != Self::NoFault
    }
}

impl fmt::Display for MotorFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Self::NoFault => "NO_FAULT",
            Self::MotorOverTemp => "MOTOR_OVER_TEMP",
            Self::OverCurrent => "OVER_CURRENT",
            Self::OverVoltage => "OVER_VOLTAGE",
            Self::UnderVoltage => "UNDER_VOLTAGE",
            Self::EncoderFault => "ENCODER_FAULT",
            Self::MosfetOverTemp => "MOSFET_OVER_TEMP",
            Self::MotorStall => "MOTOR_STALL",
            Self::Unknown(_) => "UNKNOWN",
        };
        write!(f, "{name} (code {})", self.code())
    }
}

/// A decoded reply in the host frame (axis direction applied).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorReply {
    /// The replying motor's CAN ID (`data[0]`).
    pub motor_id: u8,
    /// Position, rad (wraps every 65536 LSB beyond the range; see [`super::multiturn`]).
    pub pos_rad: f64,
    /// Velocity, rad/s.
    pub vel_rad_s: f64,
    /// Output torque, N·m.
    pub torque_nm: f64,
    /// Temperature, °C (8-byte replies only).
    pub temperature_c: Option<f64>,
    /// Raw error code (8-byte replies only); see [`MotorReply::fault`].
    pub error_code: Option<u8>,
    /// The raw 16-bit position code as sent, before scaling and axis direction.
    pub raw_pos: u16,
}

impl MotorReply {
    /// The decoded error code, `None` for a 6-byte reply (which cannot report faults).
    pub fn fault(&self) -> Option<MotorFault> {
        self.error_code.map(MotorFault::from_code)
    }

    /// `Err` if the reply carries a non-zero error code.
    pub fn check_fault(&self) -> Result<(), ProtocolError> {
        match self.fault() {
            Some(fault) if fault.is_fault() => Err(ProtocolError::MotorFault { motor_id: self.motor_id, fault }),
            _ => Ok(()),
        }
    }
}

/// The raw `(p, v, τ)` codes of a reply payload (at least 6 bytes).
fn unpack_reply(d: &[u8; 8]) -> (u16, u16, u16) {
    let b = |i: usize| u16::from(d[i]);
    let p = (b(1) << 8) | b(2);
    let v = (b(3) << 4) | (b(4) >> 4);
    let t = ((b(4) & 0xF) << 8) | b(5);
    (p, v, t)
}

/// Scale raw reply codes to host-frame `(pos, vel, torque)`.
fn reply_to_physical(p: u16, v: u16, t: u16, spec: &MotorSpec) -> (f64, f64, f64) {
    let d = spec.axis();
    (
        d * uint_to_float(p.into(), -spec.p_max_rad, spec.p_max_rad, 16),
        d * uint_to_float(v.into(), -spec.v_max_rad_s, spec.v_max_rad_s, 12),
        d * uint_to_float(t.into(), -spec.t_max_nm, spec.t_max_nm, 12),
    )
}

/// Decode a 6- or 8-byte reply payload. Any other length is an error; never panics.
///
/// The motor ID is reported, not checked: use [`decode_reply_from`] to reject another
/// motor's reply.
pub fn decode_reply(data: &[u8], spec: &MotorSpec) -> Result<MotorReply, ProtocolError> {
    let len = data.len();
    if len != 6 && len != 8 {
        return Err(ProtocolError::BadLength { len });
    }
    let mut d = [0u8; 8];
    d[..len].copy_from_slice(data);
    let (p, v, t) = unpack_reply(&d);
    let (pos_rad, vel_rad_s, torque_nm) = reply_to_physical(p, v, t, spec);
    let long = len == 8;
    Ok(MotorReply {
        motor_id: d[0],
        pos_rad,
        vel_rad_s,
        torque_nm,
        temperature_c: long.then(|| f64::from(d[6]) - TEMPERATURE_OFFSET_C),
        error_code: long.then_some(d[7]),
        raw_pos: p,
    })
}

/// Decode a reply and check that `data[0]` is `expected_id`.
pub fn decode_reply_from(expected_id: u8, data: &[u8], spec: &MotorSpec) -> Result<MotorReply, ProtocolError> {
    let reply = decode_reply(data, spec)?;
    if reply.motor_id != expected_id {
        return Err(ProtocolError::WrongMotorId { expected: expected_id, got: reply.motor_id });
    }
    Ok(reply)
}

/// Position code as the Ben Katz firmware packs it: truncation toward zero, no clamp, then the
/// low 16 bits, so positions beyond `±p_max` wrap every 65536 LSB
/// (`docs/reference.md#position-wrap-around`).
fn wrapped_pos_code(motor_pos_rad: f64, spec: &MotorSpec) -> u16 {
    let span = 2.0 * spec.p_max_rad;
    let code = ((motor_pos_rad + spec.p_max_rad) * f64::from(u16::MAX) / span) as i64;
    code.rem_euclid(1 << 16) as u16
}

/// Encode a reply the way the motor would (for the emulator): host-frame values in, payload
/// and its length (`spec.reply_len`, 6 or 8) out, so `decode_reply(encode_reply(x)) ≈ x`
/// within one LSB. Velocity and torque are clamped; position wraps like the firmware's.
/// Temperature (°C) and error code are written only for 8-byte replies.
pub fn encode_reply(
    motor_id: u8,
    pos_rad: f64,
    vel_rad_s: f64,
    torque_nm: f64,
    temperature_c: f64,
    error_code: u8,
    spec: &MotorSpec,
) -> ([u8; 8], usize) {
    let d = spec.axis();
    let p = wrapped_pos_code(d * pos_rad, spec);
    let v = float_to_uint(d * vel_rad_s, -spec.v_max_rad_s, spec.v_max_rad_s, 12);
    let t = float_to_uint(d * torque_nm, -spec.t_max_nm, spec.t_max_nm, 12);
    let mut out = [0u8; 8];
    out[0] = motor_id;
    out[1] = (p >> 8) as u8;
    out[2] = p as u8;
    out[3] = (v >> 4) as u8;
    out[4] = (((v & 0xF) << 4) | (t >> 8)) as u8;
    out[5] = t as u8;
    if spec.reply_len == 8 {
        // Saturating cast: out-of-range temperatures stick at 0 or 255 (−40 / 215 °C).
        out[6] = (temperature_c + TEMPERATURE_OFFSET_C).round() as u8;
        out[7] = error_code;
        (out, 8)
    } else {
        (out, 6)
    }
}

/// What the host would read for a motor state: encode then decode a reply, returning the
/// quantised host-frame `(pos, vel, torque)`.
pub fn quantize_reply(pos_rad: f64, vel_rad_s: f64, torque_nm: f64, spec: &MotorSpec) -> (f64, f64, f64) {
    let (bytes, _) = encode_reply(0, pos_rad, vel_rad_s, torque_nm, 0.0, 0, spec);
    let (p, v, t) = unpack_reply(&bytes);
    reply_to_physical(p, v, t, spec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v1p1() -> &'static MotorSpec {
        MotorSpec::by_name("ak80-6-v1p1").expect("shipped spec")
    }

    /// `docs/reference.md#reply-vectors`: reply bytes → (raw p, v, i) and the Python driver's doubles for AXIS −1.
    #[allow(clippy::type_complexity)]
    #[rustfmt::skip]
    const TABLE_4_4: [(&[u8], (u16, u16, u16), (f64, f64, f64)); 8] = [
        (&[0x01, 0x7F, 0xFF, 0x7F, 0xF7, 0xFF], (32767, 2047, 2047),
            (0.0001907377737087046, 0.005494505494507251, 0.00293040293040292)),
        (&[0x01, 0x00, 0x00, 0x00, 0x00, 0x00], (0, 0, 0), (12.5, 22.5, 12.0)),
        (&[0x01, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF], (65535, 4095, 4095), (-12.5, -22.5, -12.0)),
        (&[0x01, 0x80, 0x00, 0x80, 0x08, 0x00], (32768, 2048, 2048),
            (-0.0001907377737087046, -0.005494505494507251, -0.00293040293040292)),
        (&[0x01, 0x85, 0x20, 0x80, 0x07, 0xFF], (34080, 2048, 2047),
            (-0.5006866559853513, -0.005494505494507251, 0.00293040293040292)),
        (&[0x02, 0x89, 0xD0, 0x8C, 0x48, 0x45], (35280, 2244, 2117),
            (-0.9584573128862441, -2.1593406593406606, -0.40732600732600766)),
        (&[0x01, 0x4C, 0xCD, 0x5A, 0x3A, 0x1C], (19661, 1443, 2588),
            (4.999809262226291, 6.642857142857142, -3.167765567765567)),
        (&[0x01, 0xA0, 0x00, 0x9C, 0x5E, 0x98, 0x3C, 0x00], (40960, 2501, 3736),
            (-3.1252384222171354, -4.983516483516482, -9.895970695970696)),
    ];

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12
    }

    #[test]
    fn section_4_4_axis_minus_one() {
        for (bytes, raw, (p, v, t)) in TABLE_4_4 {
            let r = decode_reply(bytes, v1p1()).expect("valid length");
            let mut d = [0u8; 8];
            d[..bytes.len()].copy_from_slice(bytes);
            assert_eq!(unpack_reply(&d), raw, "{bytes:02X?}");
            assert_eq!(r.raw_pos, raw.0);
            assert_eq!(r.motor_id, bytes[0]);
            assert!(close(r.pos_rad, p) && close(r.vel_rad_s, v) && close(r.torque_nm, t), "{r:?}");
        }
    }

    #[test]
    fn section_4_4_axis_plus_one_negates() {
        let plus = MotorSpec { axis_direction: 1, ..v1p1().clone() };
        for (bytes, _, (p, v, t)) in TABLE_4_4 {
            let r = decode_reply(bytes, &plus).expect("valid length");
            assert!(close(r.pos_rad, -p) && close(r.vel_rad_s, -v) && close(r.torque_nm, -t));
        }
    }

    #[test]
    fn six_and_eight_byte_extras() {
        let short = decode_reply(TABLE_4_4[4].0, v1p1()).expect("6 bytes");
        assert_eq!((short.temperature_c, short.error_code, short.fault()), (None, None, None));
        assert!(short.check_fault().is_ok());
        let long = decode_reply(TABLE_4_4[7].0, v1p1()).expect("8 bytes");
        assert_eq!(long.temperature_c, Some(20.0));
        assert_eq!(long.error_code, Some(0));
        assert_eq!(long.fault(), Some(MotorFault::NoFault));
        assert!(long.check_fault().is_ok());
        let hot = [0x03, 0xA0, 0x00, 0x9C, 0x5E, 0x98, 0xA0, 0x06];
        let r = decode_reply(&hot, v1p1()).expect("8 bytes");
        assert_eq!(r.temperature_c, Some(120.0));
        let e = r.check_fault().expect_err("fault 6");
        assert_eq!(e, ProtocolError::MotorFault { motor_id: 3, fault: MotorFault::MosfetOverTemp });
        assert_eq!(e.to_string(), "motor '3' reports fault MOSFET_OVER_TEMP (code 6)");
    }

    #[test]
    fn v2_reply_spot_check() {
        let v2 = MotorSpec::by_name("ak80-6-v2").expect("shipped");
        let r = decode_reply(&[0x02, 0x89, 0xD0, 0x8C, 0x48, 0x45], v2).expect("6 bytes");
        assert!(close(r.vel_rad_s, 7.293772893772896), "{}", r.vel_rad_s);
    }

    #[test]
    fn bad_lengths_and_wrong_motor() {
        for len in [0usize, 1, 2, 3, 4, 5, 7] {
            let e = decode_reply(&[0u8; 8][..len], v1p1()).expect_err("bad length");
            assert_eq!(e, ProtocolError::BadLength { len });
            assert!(e.to_string().contains(&format!("'{len}'")) && e.to_string().contains("6 or 8"));
        }
        let e = decode_reply_from(1, TABLE_4_4[5].0, v1p1()).expect_err("reply of motor 2");
        assert_eq!(e, ProtocolError::WrongMotorId { expected: 1, got: 2 });
        assert!(decode_reply_from(2, TABLE_4_4[5].0, v1p1()).is_ok());
    }

    #[test]
    fn fault_codes() {
        let names = [
            "NO_FAULT",
            "MOTOR_OVER_TEMP",
            "OVER_CURRENT",
            "OVER_VOLTAGE",
            "UNDER_VOLTAGE",
            "ENCODER_FAULT",
            "MOSFET_OVER_TEMP",
            "MOTOR_STALL",
        ];
        for (code, name) in (0u8..).zip(names) {
            let f = MotorFault::from_code(code);
            assert_eq!(f.code(), code);
            assert_eq!(f.to_string(), format!("{name} (code {code})"));
            assert_eq!(f.is_fault(), code != 0);
        }
        assert_eq!(MotorFault::from_code(42), MotorFault::Unknown(42));
        assert_eq!(MotorFault::Unknown(42).to_string(), "UNKNOWN (code 42)");
    }

    #[test]
    fn encode_reply_matches_the_table_and_length() {
        // The bus's own reply from bgkatz/motorcontrol issue #9 (motor 1, raw 34080/2048/2047) re-encodes exactly.
        let (bytes, _, (p, v, t)) = TABLE_4_4[4];
        let (out, len) = encode_reply(1, p, v, t, 0.0, 0, v1p1());
        assert_eq!(&out[..len], bytes);
        let ak10 = MotorSpec::by_name("ak10-9-v1p1").expect("shipped");
        let (out, len) = encode_reply(5, 0.0, 0.0, 0.0, 20.4, 7, ak10);
        assert_eq!((len, out[0], out[6], out[7]), (8, 5, 60, 7));
        let r = decode_reply(&out[..len], ak10).expect("8 bytes");
        assert_eq!((r.temperature_c, r.fault()), (Some(20.0), Some(MotorFault::MotorStall)));
    }

    #[test]
    fn quantize_is_what_the_host_reads() {
        let s = v1p1();
        let (p, v, t) = quantize_reply(1.0, -2.0, 0.3, s);
        let (bytes, len) = encode_reply(9, 1.0, -2.0, 0.3, 0.0, 0, s);
        let r = decode_reply(&bytes[..len], s).expect("valid");
        assert_eq!((p, v, t), (r.pos_rad, r.vel_rad_s, r.torque_nm));
        assert!((p - 1.0).abs() <= s.pos_lsb_rad() && (v + 2.0).abs() <= s.vel_lsb_rad_s());
        // Velocity and torque clamp; position wraps like the firmware (+12.6 reads ≈ −12.40).
        let (p, v, t) = quantize_reply(12.6, 99.0, -99.0, &MotorSpec { axis_direction: 1, ..s.clone() });
        assert_eq!((v, t), (22.5, -12.0));
        assert!((p - (12.6 - 25.000381)).abs() < 1e-3, "{p}");
    }

    proptest! {
        #[test]
        fn decode_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..=8), idx in 0usize..5) {
            let s = &MotorSpec::all()[idx];
            match decode_reply(&bytes, s) {
                Ok(r) => {
                    prop_assert!(bytes.len() == 6 || bytes.len() == 8);
                    prop_assert_eq!(r.temperature_c.is_some(), bytes.len() == 8);
                    prop_assert!(r.pos_rad.abs() <= s.p_max_rad && r.vel_rad_s.abs() <= s.v_max_rad_s);
                    prop_assert!(r.torque_nm.abs() <= s.t_max_nm);
                }
                Err(e) => prop_assert_eq!(e, ProtocolError::BadLength { len: bytes.len() }),
            }
        }

        #[test]
        fn reply_round_trip_within_one_lsb(
            idx in 0usize..5, id in any::<u8>(), pos in -1.0f64..=1.0, vel in -1.0f64..=1.0,
            tau in -1.0f64..=1.0, temp in -40.0f64..215.0, err in any::<u8>(),
        ) {
            let s = &MotorSpec::all()[idx];
            let (pos, vel, tau) = (pos * s.p_max_rad, vel * s.v_max_rad_s, tau * s.t_max_nm);
            let (bytes, len) = encode_reply(id, pos, vel, tau, temp, err, s);
            prop_assert_eq!(len, usize::from(s.reply_len));
            let r = decode_reply(&bytes[..len], s).expect("valid length");
            let slack = 1.0 + 1e-9;
            prop_assert_eq!(r.motor_id, id);
            prop_assert!((r.pos_rad - pos).abs() <= s.pos_lsb_rad() * slack);
            prop_assert!((r.vel_rad_s - vel).abs() <= s.vel_lsb_rad_s() * slack);
            prop_assert!((r.torque_nm - tau).abs() <= s.torque_lsb_nm() * slack);
            if len == 8 {
                prop_assert!((r.temperature_c.expect("8 bytes") - temp).abs() <= 0.5);
                prop_assert_eq!(r.error_code, Some(err));
            }
        }
    }
}
