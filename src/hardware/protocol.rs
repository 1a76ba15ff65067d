//! MIT mini-cheetah command frames: fixed-point codec, command packing, special frames.
//!
//! Protocol (`docs/reference.md#command-frame`): the host sends an 8-byte frame on the motor's 11-bit
//! CAN ID, packed MSB first as `p:16 | v:12 | kp:12 | kd:12 | t_ff:12`; the firmware computes
//! `tau = kp*(p_des - p) + kd*(v_des - v) + t_ff`. Floats map to unsigned fields by
//! *truncation* `trunc((x - min) * (2^bits - 1) / (max - min))` after clamping, in f64, which
//! reproduces the DFKI Python driver (`canmotorlib`) bit for bit. Ben Katz's firmware and the
//! C++ driver use f32 and differ by 1 LSB on a few inputs (`docs/reference.md#boundary-vectors`).
//!
//! Everything here is pure: no I/O, no allocation. Replies are in [`super::reply`].

pub use crate::actuator::spec::{CAN_BITRATE_BPS, COMMAND_LEN, worst_case_frame_bits};
use crate::actuator::{MotorCommand, MotorSpec};

/// Enter motor mode (gate driver on). The stored command is *not* reset by old firmware.
pub const ENTER_MOTOR_MODE: [u8; 8] = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC];

/// Exit motor mode (back to rest/menu). Send [`ZERO_COMMAND`] first.
pub const EXIT_MOTOR_MODE: [u8; 8] = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD];

/// Set the current position as zero (may write flash; slow).
pub const SET_ZERO: [u8; 8] = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE];

/// The all-zero command (p = v = kp = kd = τ = 0) for every symmetric range: 0 is not exactly
/// representable, so the fields are the midpoint codes `0x7FFF`, `0x7FF`, `0`, `0`, `0x7FF`.
pub const ZERO_COMMAND: [u8; 8] = [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF];

/// Largest torque code that keeps a command distinct from the special frames when every other
/// field is saturated (codes `0xFFC..=0xFFE` would read as enter/exit/zero).
const MAX_SAFE_TORQUE_CODE: u32 = 0xFFB;

/// One of the three special frames (`docs/reference.md#special-frames`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpecialFrame {
    /// `FF FF FF FF FF FF FF FC`.
    EnterMotorMode,
    /// `FF FF FF FF FF FF FF FD`.
    ExitMotorMode,
    /// `FF FF FF FF FF FF FF FE`.
    SetZero,
}

impl SpecialFrame {
    /// The frame's 8 bytes.
    pub fn bytes(self) -> [u8; 8] {
        match self {
            Self::EnterMotorMode => ENTER_MOTOR_MODE,
            Self::ExitMotorMode => EXIT_MOTOR_MODE,
            Self::SetZero => SET_ZERO,
        }
    }

    /// Recognise a special frame (what the firmware does before unpacking a command).
    pub fn parse(data: &[u8]) -> Option<Self> {
        match data {
            [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, last] => match last {
                0xFC => Some(Self::EnterMotorMode),
                0xFD => Some(Self::ExitMotorMode),
                0xFE => Some(Self::SetZero),
                _ => None,
            },
            _ => None,
        }
    }
}

/// Largest code of a `bits`-wide field (`2^bits - 1`), `bits` limited to 32.
fn field_max(bits: u32) -> u32 {
    ((1u64 << bits.min(32)) - 1) as u32
}

/// Map `x` in `[min, max]` to a `bits`-wide code by clamping then truncating (`docs/reference.md#scaling`).
///
/// Bit-exact with the Python reference `int(((x - min) * (2^bits - 1)) / (max - min))` for
/// in-range inputs. NaN is treated as 0.0 (then clamped), so a NaN never becomes a saturated
/// torque; callers should still reject non-finite values before they reach the codec.
pub fn float_to_uint(x: f64, min: f64, max: f64, bits: u32) -> u32 {
    let x = if x.is_nan() { 0.0 } else { x };
    let x = x.max(min).min(max);
    let range = field_max(bits);
    // `as` truncates toward zero and saturates (NaN → 0), like Python's `int()` in range.
    let code = ((x - min) * f64::from(range) / (max - min)) as u32;
    code.min(range)
}

/// Map a `bits`-wide code back to `[min, max]`: `code * (max - min) / (2^bits - 1) + min`.
pub fn uint_to_float(code: u32, min: f64, max: f64, bits: u32) -> f64 {
    f64::from(code) * (max - min) / f64::from(field_max(bits)) + min
}

/// Pack the five raw fields MSB first into 8 bytes (`docs/reference.md#command-frame`).
fn pack_command(p: u32, v: u32, kp: u32, kd: u32, t: u32) -> [u8; 8] {
    let (p, v, kp, kd, t) = (p & 0xFFFF, v & 0xFFF, kp & 0xFFF, kd & 0xFFF, t & 0xFFF);
    [
        (p >> 8) as u8,
        p as u8,
        (v >> 4) as u8,
        (((v & 0xF) << 4) | (kp >> 8)) as u8,
        kp as u8,
        (kd >> 4) as u8,
        (((kd & 0xF) << 4) | (t >> 8)) as u8,
        t as u8,
    ]
}

/// Unpack the five raw fields `(p, v, kp, kd, t)` of a command frame.
fn unpack_command(d: &[u8; 8]) -> (u32, u32, u32, u32, u32) {
    let b = |i: usize| u32::from(d[i]);
    let p = (b(0) << 8) | b(1);
    let v = (b(2) << 4) | (b(3) >> 4);
    let kp = ((b(3) & 0xF) << 8) | b(4);
    let kd = (b(5) << 4) | (b(6) >> 4);
    let t = ((b(6) & 0xF) << 8) | b(7);
    (p, v, kp, kd, t)
}

/// Encode a command in the *motor* frame, without applying `axis_direction` (table B of
/// `docs/reference.md#command-vectors`
/// for a `+1` spec). Values outside the spec's ranges are clamped.
///
/// The one deviation from the Python reference: if every other field is saturated and the
/// torque code would be `0xFFC..=0xFFE`, the frame would read as a special frame (enter, exit
/// or set zero), so the torque code is lowered to `0xFFB` (at most 3 LSB).
pub fn encode_raw(cmd: &MotorCommand, spec: &MotorSpec) -> [u8; 8] {
    let p = float_to_uint(cmd.pos_rad, -spec.p_max_rad, spec.p_max_rad, 16);
    let v = float_to_uint(cmd.vel_rad_s, -spec.v_max_rad_s, spec.v_max_rad_s, 12);
    let kp = float_to_uint(cmd.kp, 0.0, spec.kp_max, 12);
    let kd = float_to_uint(cmd.kd, 0.0, spec.kd_max, 12);
    let mut t = float_to_uint(cmd.torque_nm, -spec.t_max_nm, spec.t_max_nm, 12);
    let frame = pack_command(p, v, kp, kd, t);
    if SpecialFrame::parse(&frame).is_some() {
        t = MAX_SAFE_TORQUE_CODE;
        return pack_command(p, v, kp, kd, t);
    }
    frame
}

/// Encode a command given in the host frame: position, velocity and torque are multiplied by
/// `axis_direction` (gains are not), then clamped and packed (table A of
/// `docs/reference.md#command-vectors` for the V1.1 spec).
pub fn encode_command(cmd: &MotorCommand, spec: &MotorSpec) -> [u8; 8] {
    let d = spec.axis();
    let motor_frame =
        MotorCommand { pos_rad: d * cmd.pos_rad, vel_rad_s: d * cmd.vel_rad_s, torque_nm: d * cmd.torque_nm, ..*cmd };
    encode_raw(&motor_frame, spec)
}

/// Encode a command for the motor the way the driver does: [`encode_command`], except that the
/// torque field is rounded **towards zero in decoded value**, so the torque the motor decodes
/// never exceeds the one requested in magnitude (and keeps its sign). Truncation in code space
/// (the reference's rule) can land one LSB *above* the request once `axis_direction` is −1:
/// +2.5 N·m on the V1.1 ranges becomes code 1620, which decodes to −2.50549 N·m. Gains are
/// already rounded down by truncation from 0; position and velocity keep the reference rule
/// (their error is part of the torque bound's quantisation margin).
pub fn encode_command_bounded(cmd: &MotorCommand, spec: &MotorSpec) -> [u8; 8] {
    let mut frame = encode_command(cmd, spec);
    let (p, v, kp, kd, mut t) = unpack_command(&frame);
    let d = spec.axis();
    let want = cmd.torque_nm.clamp(-spec.t_max_nm, spec.t_max_nm);
    let want = if want.is_nan() { 0.0 } else { want };
    let decoded = |t: u32| d * uint_to_float(t, -spec.t_max_nm, spec.t_max_nm, 12);
    // Step towards the code of zero torque until the decoded value is no larger than the
    // request and on its side of zero (at most two steps: truncation errs by < 1 LSB).
    let zero_code = float_to_uint(0.0, -spec.t_max_nm, spec.t_max_nm, 12);
    while t != zero_code && (decoded(t).abs() > want.abs() || decoded(t) * want < 0.0) {
        t = if t > zero_code { t - 1 } else { t + 1 };
    }
    if t != unpack_command(&frame).4 {
        frame = pack_command(p, v, kp, kd, t.min(MAX_SAFE_TORQUE_CODE));
    }
    frame
}

/// Decode a command frame the way the motor does (for the virtual motor), returning it in the
/// host frame (axis direction applied), so `decode_command(encode_command(c))` is `c` clamped
/// and quantised down by less than one LSB per field. Special frames are not recognised here:
/// check [`SpecialFrame::parse`] first.
pub fn decode_command(data: &[u8; 8], spec: &MotorSpec) -> MotorCommand {
    let (p, v, kp, kd, t) = unpack_command(data);
    let d = spec.axis();
    MotorCommand {
        pos_rad: d * uint_to_float(p, -spec.p_max_rad, spec.p_max_rad, 16),
        vel_rad_s: d * uint_to_float(v, -spec.v_max_rad_s, spec.v_max_rad_s, 12),
        kp: uint_to_float(kp, 0.0, spec.kp_max, 12),
        kd: uint_to_float(kd, 0.0, spec.kd_max, 12),
        torque_nm: d * uint_to_float(t, -spec.t_max_nm, spec.t_max_nm, 12),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v1p1() -> &'static MotorSpec {
        MotorSpec::by_name("ak80-6-v1p1").expect("shipped spec")
    }

    /// The V1.1 ranges with `axis_direction = +1` (table B of
    /// `docs/reference.md#command-vectors`, `#boundary-vectors`).
    fn v1p1_plus() -> MotorSpec {
        MotorSpec { axis_direction: 1, ..v1p1().clone() }
    }

    /// `(p, v, kp, kd, τ)` as in the reference vectors' tables.
    type Input = (f64, f64, f64, f64, f64);
    type Row = (Input, (u32, u32, u32, u32, u32), [u8; 8]);

    fn cmd((pos_rad, vel_rad_s, kp, kd, torque_nm): Input) -> MotorCommand {
        MotorCommand { pos_rad, vel_rad_s, kp, kd, torque_nm }
    }

    /// `docs/reference.md#command-vectors`, table A: AK80-6 V1.1, AXIS_DIRECTION = −1 (what the Python driver sends).
    // The vectors' input is the literal −3.14159, not π.
    #[allow(clippy::approx_constant)]
    #[rustfmt::skip]
    const TABLE_A: [Row; 10] = [
        ((0.0, 0.0, 0.0, 0.0, 0.0), (32767, 2047, 0, 0, 2047), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF]),
        ((0.0, 0.0, 0.0, 0.0, 1.5), (32767, 2047, 0, 0, 1791), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x06, 0xFF]),
        ((0.0, 0.0, 0.0, 0.0, -1.5), (32767, 2047, 0, 0, 2303), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x08, 0xFF]),
        ((1.0, 0.0, 50.0, 1.0, 0.0), (30146, 2047, 409, 819, 2047), [0x75, 0xC2, 0x7F, 0xF1, 0x99, 0x33, 0x37, 0xFF]),
        ((-3.14159, 2.0, 10.0, 0.5, -0.75), (41002, 1865, 81, 409, 2175), [0xA0, 0x2A, 0x74, 0x90, 0x51, 0x19, 0x98, 0x7F]),
        ((0.0, 5.0, 0.0, 2.0, 0.0), (32767, 1592, 0, 1638, 2047), [0x7F, 0xFF, 0x63, 0x80, 0x00, 0x66, 0x67, 0xFF]),
        ((12.5, 22.5, 500.0, 5.0, 12.0), (0, 0, 4095, 4095, 0), [0x00, 0x00, 0x00, 0x0F, 0xFF, 0xFF, 0xF0, 0x00]),
        ((-12.5, -22.5, 0.0, 0.0, -12.0), (65535, 4095, 0, 0, 4095), [0xFF, 0xFF, 0xFF, 0xF0, 0x00, 0x00, 0x0F, 0xFF]),
        ((20.0, 30.0, 600.0, 6.0, 15.0), (0, 0, 4095, 4095, 0), [0x00, 0x00, 0x00, 0x0F, 0xFF, 0xFF, 0xF0, 0x00]),
        ((0.0, 0.0, 0.0, 0.1, 0.01), (32767, 2047, 0, 81, 2045), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x05, 0x17, 0xFD]),
    ];

    /// `docs/reference.md#command-vectors`, table B: same ranges, AXIS_DIRECTION = +1 (pure wire encoding).
    #[allow(clippy::approx_constant)]
    #[rustfmt::skip]
    const TABLE_B: [Row; 10] = [
        ((0.0, 0.0, 0.0, 0.0, 0.0), (32767, 2047, 0, 0, 2047), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF]),
        ((0.0, 0.0, 0.0, 0.0, 1.5), (32767, 2047, 0, 0, 2303), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x08, 0xFF]),
        ((0.0, 0.0, 0.0, 0.0, -1.5), (32767, 2047, 0, 0, 1791), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x06, 0xFF]),
        ((1.0, 0.0, 50.0, 1.0, 0.0), (35388, 2047, 409, 819, 2047), [0x8A, 0x3C, 0x7F, 0xF1, 0x99, 0x33, 0x37, 0xFF]),
        ((-3.14159, 2.0, 10.0, 0.5, -0.75), (24532, 2229, 81, 409, 1919), [0x5F, 0xD4, 0x8B, 0x50, 0x51, 0x19, 0x97, 0x7F]),
        ((0.0, 5.0, 0.0, 2.0, 0.0), (32767, 2502, 0, 1638, 2047), [0x7F, 0xFF, 0x9C, 0x60, 0x00, 0x66, 0x67, 0xFF]),
        ((12.5, 22.5, 500.0, 5.0, 12.0), (65535, 4095, 4095, 4095, 4095), [0xFF; 8]),
        ((-12.5, -22.5, 0.0, 0.0, -12.0), (0, 0, 0, 0, 0), [0x00; 8]),
        ((20.0, 30.0, 600.0, 6.0, 15.0), (65535, 4095, 4095, 4095, 4095), [0xFF; 8]),
        ((0.0, 0.0, 0.0, 0.1, 0.01), (32767, 2047, 0, 81, 2049), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x05, 0x18, 0x01]),
    ];

    fn check_table(table: &[Row], encode: impl Fn(&MotorCommand) -> [u8; 8]) {
        for (i, &(input, raw, bytes)) in table.iter().enumerate() {
            let got = encode(&cmd(input));
            assert_eq!(got, bytes, "row {i} {input:?}: {got:02X?}");
            assert_eq!(unpack_command(&got), raw, "row {i} raw");
        }
    }

    #[test]
    fn bounded_encoding_never_decodes_above_the_request() {
        for spec in MotorSpec::all() {
            // The zero code (midpoint) decodes to −½ LSB: the protocol's smallest torque.
            let zero_nm = decode_command(&ZERO_COMMAND, spec).torque_nm.abs();
            for i in -4000..=4000 {
                let tau = f64::from(i) * spec.t_max_nm / 4000.0;
                let got = decode_command(&encode_command_bounded(&MotorCommand::torque(tau), spec), spec).torque_nm;
                if got.abs() <= zero_nm + 1e-12 {
                    continue;
                }
                assert!(got.abs() <= tau.abs() + 1e-12, "{} τ {tau}: decoded {got}", spec.name);
                assert!(got * tau >= 0.0, "{} τ {tau}: sign of {got}", spec.name);
                assert!((got - tau).abs() <= spec.torque_lsb_nm() + 1e-12, "{} τ {tau}: {got}", spec.name);
            }
        }
        // The known case: +2.5 N·m on AK80-6 V1.1 (axis −1) decodes to −2.50549 N·m exactly.
        let v = v1p1();
        let exact = decode_command(&encode_command(&MotorCommand::torque(2.5), v), v).torque_nm;
        assert!((exact - 2.50549).abs() < 1e-5, "{exact}");
        let bounded = decode_command(&encode_command_bounded(&MotorCommand::torque(2.5), v), v).torque_nm;
        assert!(bounded <= 2.5 && bounded > 2.49, "{bounded}");
    }

    #[test]
    fn table_a_axis_minus_one() {
        check_table(&TABLE_A, |c| encode_command(c, v1p1()));
    }

    #[test]
    fn table_b_axis_plus_one() {
        let plus = v1p1_plus();
        check_table(&TABLE_B, |c| encode_command(c, &plus));
        check_table(&TABLE_B, |c| encode_raw(c, v1p1()));
    }

    #[test]
    fn section_4_3_f64_boundary_vectors() {
        let plus = v1p1_plus();
        #[rustfmt::skip]
        let rows: [(Input, [u8; 8]); 4] = [
            ((1.528, 0.0, 0.0, 0.0, 0.0), [0x8F, 0xA4, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF]),
            ((-3.472, 0.0, 0.0, 0.0, 0.0), [0x5C, 0x71, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF]),
            ((0.0, 0.0, 0.0, 0.0, -10.4), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x01, 0x10]),
            ((0.0, 0.0, 0.0, 0.0, 10.4), [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x0E, 0xEE]),
        ];
        for (input, bytes) in rows {
            assert_eq!(encode_command(&cmd(input), &plus), bytes, "{input:?}");
        }
        assert_eq!(float_to_uint(1.528, -12.5, 12.5, 16), 36772, "f64, not f32 (36773)");
        assert_eq!(float_to_uint(-10.4, -12.0, 12.0, 12), 272, "f64, not f32 (273)");
        // With AXIS −1: τ = +10.4 → 272, p = 1.528 → 28762.
        let tau = encode_command(&MotorCommand::torque(10.4), v1p1());
        assert_eq!(unpack_command(&tau).4, 272);
        let pos = encode_command(&MotorCommand { pos_rad: 1.528, ..MotorCommand::ZERO }, v1p1());
        assert_eq!(unpack_command(&pos).0, 28762);
        assert_eq!(&pos[..2], &[0x70, 0x5A]);
    }

    #[test]
    fn v2_velocity_spot_check() {
        let v2 = MotorSpec::by_name("ak80-6-v2").expect("shipped");
        let damping = MotorCommand { vel_rad_s: 5.0, kd: 2.0, ..MotorCommand::ZERO };
        assert_eq!(encode_command(&damping, v2), [0x7F, 0xFF, 0x88, 0x60, 0x00, 0x66, 0x67, 0xFF]);
    }

    #[test]
    fn zero_command_for_every_shipped_spec() {
        for spec in MotorSpec::all() {
            assert_eq!(encode_command(&MotorCommand::ZERO, spec), ZERO_COMMAND, "{}", spec.name);
            assert_eq!(encode_raw(&MotorCommand::ZERO, spec), ZERO_COMMAND, "{}", spec.name);
        }
    }

    #[test]
    fn endpoints_never_wrap() {
        // The old cubemars bug scaled by 2^bits and sent −max for +max: check the extremes.
        assert_eq!(float_to_uint(12.5, -12.5, 12.5, 16), 65535);
        assert_eq!(float_to_uint(-12.5, -12.5, 12.5, 16), 0);
        assert_eq!(float_to_uint(1e300, -12.5, 12.5, 16), 65535);
        assert_eq!(float_to_uint(f64::NEG_INFINITY, -12.0, 12.0, 12), 0);
        assert_eq!(float_to_uint(f64::INFINITY, 0.0, 500.0, 12), 4095);
        assert_eq!(float_to_uint(-3.0, 0.0, 500.0, 12), 0, "negative gain clamps to 0");
        assert_eq!(float_to_uint(f64::NAN, -12.0, 12.0, 12), 2047, "NaN → 0 N·m, not −max");
        assert_eq!(float_to_uint(f64::NAN, 0.0, 5.0, 12), 0, "NaN gain → 0");
        assert_eq!(float_to_uint(3.0, 1.0, 1.0, 12), 0, "degenerate range does not panic");
        assert_eq!(float_to_uint(1.0, 0.0, 1.0, 32), u32::MAX);
        assert_eq!(uint_to_float(65535, -12.5, 12.5, 16), 12.5);
        assert_eq!(uint_to_float(0, -12.5, 12.5, 16), -12.5);
        assert_eq!(uint_to_float(4095, 0.0, 500.0, 12), 500.0);
        for spec in MotorSpec::all() {
            let big = MotorCommand { pos_rad: 1e9, vel_rad_s: 1e9, kp: 1e9, kd: 1e9, torque_nm: 1e9 };
            let back = decode_command(&encode_command(&big, spec), spec);
            assert_eq!(back.pos_rad, spec.p_max_rad, "{}", spec.name);
            assert_eq!(back.vel_rad_s, spec.v_max_rad_s, "{}", spec.name);
            assert_eq!((back.kp, back.kd), (spec.kp_max, spec.kd_max), "{}", spec.name);
            assert_eq!(back.torque_nm, spec.t_max_nm, "{}", spec.name);
        }
    }

    #[test]
    fn special_frames() {
        assert_eq!(SpecialFrame::parse(&ENTER_MOTOR_MODE), Some(SpecialFrame::EnterMotorMode));
        assert_eq!(SpecialFrame::parse(&EXIT_MOTOR_MODE), Some(SpecialFrame::ExitMotorMode));
        assert_eq!(SpecialFrame::parse(&SET_ZERO), Some(SpecialFrame::SetZero));
        for f in [SpecialFrame::EnterMotorMode, SpecialFrame::ExitMotorMode, SpecialFrame::SetZero] {
            assert_eq!(SpecialFrame::parse(&f.bytes()), Some(f));
        }
        assert_eq!(SpecialFrame::parse(&[0xFF; 8]), None);
        assert_eq!(SpecialFrame::parse(&ZERO_COMMAND), None);
        assert_eq!(SpecialFrame::parse(&SET_ZERO[..7]), None);
    }

    #[test]
    fn saturated_command_never_aliases_a_special_frame() {
        let plus = v1p1_plus();
        let lsb = plus.torque_lsb_nm();
        for code in 0xFFCu32..=0xFFE {
            let torque_nm = uint_to_float(code, -12.0, 12.0, 12) + 0.25 * lsb;
            let c = MotorCommand { pos_rad: 12.5, vel_rad_s: 22.5, kp: 500.0, kd: 5.0, torque_nm };
            let frame = encode_command(&c, &plus);
            assert_eq!(SpecialFrame::parse(&frame), None, "code {code:#X}");
            assert_eq!(frame, [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFB]);
            // Same on an axis −1 motor, where host −max is motor +max.
            let neg = MotorCommand { pos_rad: -12.5, vel_rad_s: -22.5, torque_nm: -torque_nm, ..c };
            assert_eq!(SpecialFrame::parse(&encode_command(&neg, v1p1())), None);
        }
    }

    fn clamp_cmd(c: &MotorCommand, s: &MotorSpec) -> MotorCommand {
        MotorCommand {
            pos_rad: c.pos_rad.clamp(-s.p_max_rad, s.p_max_rad),
            vel_rad_s: c.vel_rad_s.clamp(-s.v_max_rad_s, s.v_max_rad_s),
            kp: c.kp.clamp(0.0, s.kp_max),
            kd: c.kd.clamp(0.0, s.kd_max),
            torque_nm: c.torque_nm.clamp(-s.t_max_nm, s.t_max_nm),
        }
    }

    proptest! {
        #[test]
        fn command_round_trip_within_one_lsb(
            spec_idx in 0usize..5,
            pos in -30.0f64..30.0, vel in -100.0f64..100.0, kp in -50.0f64..600.0,
            kd in -1.0f64..6.0, tau in -80.0f64..80.0,
        ) {
            let s = &MotorSpec::all()[spec_idx];
            let c = MotorCommand { pos_rad: pos * s.p_max_rad / 12.5, vel_rad_s: vel, kp, kd, torque_nm: tau };
            let frame = encode_command(&c, s);
            let back = decode_command(&frame, s);
            let want = clamp_cmd(&c, s);
            let slack = 1.0 + 1e-9;
            // A saturated frame may have its torque lowered by ≤ 3 LSB to avoid a special frame.
            let t_lsbs = if frame[..7] == [0xFF; 7] { 4.0 } else { 1.0 };
            prop_assert!((back.pos_rad - want.pos_rad).abs() <= s.pos_lsb_rad() * slack);
            prop_assert!((back.vel_rad_s - want.vel_rad_s).abs() <= s.vel_lsb_rad_s() * slack);
            prop_assert!((back.kp - want.kp).abs() <= s.kp_max / 4095.0 * slack);
            prop_assert!((back.kd - want.kd).abs() <= s.kd_max / 4095.0 * slack);
            prop_assert!((back.torque_nm - want.torque_nm).abs() <= t_lsbs * s.torque_lsb_nm() * slack);
            prop_assert_eq!(SpecialFrame::parse(&frame), None);
        }

        /// Truncation makes decode → encode lose up to one code per field (the decoded value
        /// can land a hair below its code): the virtual motor must not re-encode commands.
        #[test]
        fn decode_then_encode_loses_at_most_one_code(
            bytes in proptest::array::uniform8(any::<u8>()), idx in 0usize..5,
        ) {
            prop_assume!(bytes[..7] != [0xFF; 7]);
            let s = &MotorSpec::all()[idx];
            let again = encode_command(&decode_command(&bytes, s), s);
            let (a, b) = (unpack_command(&bytes), unpack_command(&again));
            for (orig, re) in [(a.0, b.0), (a.1, b.1), (a.2, b.2), (a.3, b.3), (a.4, b.4)] {
                prop_assert!(orig == re || orig == re + 1, "{bytes:02X?} → {again:02X?}");
            }
        }
    }
}
