//! Motor variants as data: the MIT-mode encoding ranges, axis sign and reply framing of each
//! supported CubeMars / T-Motor firmware.
//!
//! The shipped variants live in `hardware/motors/*.toml` and are compiled into the binary with
//! `include_str!`, so the console works from any directory. Values follow the Python driver
//! (DFKI `canmotorlib`) column of the motor table in `docs/reference.md#motor-variants`; the bus-rate
//! limit follows `docs/reference.md#bus-limits` (classical CAN, 11-bit IDs, worst-case bit stuffing).

use std::sync::OnceLock;

use serde::Deserialize;

/// Length of every host → motor frame, bytes (special frames included).
pub const COMMAND_LEN: usize = 8;

/// Bit rate of the bench bus, bit/s (classical CAN, 1 Mbit/s).
pub const CAN_BITRATE_BPS: f64 = 1_000_000.0;

/// Worst-case length of a classical CAN frame with an 11-bit ID and `data_len` data bytes,
/// including bit stuffing and the 3-bit intermission: `47 + 8n + floor((33 + 8n) / 4)`
/// (`docs/reference.md#bus-limits`).
pub const fn worst_case_frame_bits(data_len: usize) -> usize {
    47 + 8 * data_len + (33 + 8 * data_len) / 4
}

/// The shipped motor files, `(file name, contents)`, in display order.
const SHIPPED: [(&str, &str); 5] = [
    ("ak80-6-v1p1.toml", include_str!("../../hardware/motors/ak80-6-v1p1.toml")),
    ("ak80-6-v1.toml", include_str!("../../hardware/motors/ak80-6-v1.toml")),
    ("ak80-6-v2.toml", include_str!("../../hardware/motors/ak80-6-v2.toml")),
    ("ak80-9-v1p1.toml", include_str!("../../hardware/motors/ak80-9-v1p1.toml")),
    ("ak10-9-v1p1.toml", include_str!("../../hardware/motors/ak10-9-v1p1.toml")),
];

/// Which CAN identifier the motor's replies carry (the motor ID is always in `data[0]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReplyId {
    /// Replies are sent on ID 0 (`CAN_MASTER`, Ben Katz firmware).
    Zero,
    /// Replies are sent on the motor's own ID (some V2 minor versions).
    Own,
}

impl ReplyId {
    /// The CAN identifier a reply of motor `motor_id` arrives on.
    pub fn frame_id(self, motor_id: u8) -> u16 {
        match self {
            Self::Zero => 0,
            Self::Own => u16::from(motor_id),
        }
    }
}

/// One motor/firmware variant: encoding ranges (symmetric, `-max..=max`; gains `0..=max`),
/// axis sign and reply framing.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    /// Short identifier, e.g. `ak80-6-v1p1`.
    pub name: String,
    /// One-line human description.
    pub description: String,
    /// Position range `±p_max_rad`, rad (16-bit field).
    pub p_max_rad: f64,
    /// Velocity range `±v_max_rad_s`, rad/s (12-bit field).
    pub v_max_rad_s: f64,
    /// Torque range `±t_max_nm`, N·m (12-bit field, command and reply).
    pub t_max_nm: f64,
    /// Position gain range `0..=kp_max`, N·m/rad (12-bit field).
    pub kp_max: f64,
    /// Velocity gain range `0..=kd_max`, N·m·s/rad (12-bit field).
    pub kd_max: f64,
    /// `+1` or `-1`: multiplies position, velocity and torque on the way in and out.
    pub axis_direction: i8,
    /// Reply payload length in bytes: 6 (Ben Katz style) or 8 (with temperature and error).
    pub reply_len: u8,
    /// Which CAN identifier replies arrive on.
    pub reply_id: ReplyId,
    /// Peak torque the motor can deliver, N·m (at most `t_max_nm`, the encoding range). A
    /// profile's torque limit must not exceed it, and the simulated firmware saturates at it.
    pub peak_torque_nm: f64,
    /// Rated (continuous) torque, N·m, where known: the thermal RMS check's default.
    #[serde(default)]
    pub rated_torque_nm: Option<f64>,
}

/// Why a motor spec was rejected.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The TOML text does not parse, or has an unknown, missing or mistyped key.
    #[error("motor spec: {0}")]
    Parse(#[from] toml::de::Error),
    /// The `name` key is empty.
    #[error("motor spec: 'name' must not be empty")]
    EmptyName,
    /// A range or rating is not a positive finite number.
    #[error("motor spec '{name}': '{field}' = {value} is out of range (accepted: 0 < x ≤ 10000)")]
    NotPositive {
        /// The spec's name.
        name: String,
        /// The offending key.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// `axis_direction` is neither +1 nor -1.
    #[error("motor spec '{name}': 'axis_direction' = {value} must be +1 or -1")]
    AxisDirection {
        /// The spec's name.
        name: String,
        /// Its value.
        value: i8,
    },
    /// A torque figure above the one that must bound it.
    #[error("motor spec '{name}': '{field}' = {value} must not exceed '{above}'")]
    Order {
        /// The spec's name.
        name: String,
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The field that bounds it.
        above: &'static str,
    },
    /// `reply_len` is neither 6 nor 8.
    #[error("motor spec '{name}': 'reply_len' = {value} must be 6 or 8")]
    ReplyLen {
        /// The spec's name.
        name: String,
        /// Its value.
        value: u8,
    },
}

impl MotorSpec {
    /// Parse and validate one motor spec from TOML text.
    pub fn from_toml(text: &str) -> Result<Self, SpecError> {
        let spec: Self = toml::from_str(text)?;
        spec.validate()?;
        Ok(spec)
    }

    /// Check ranges (positive, finite), axis direction (±1) and reply length (6 or 8).
    pub fn validate(&self) -> Result<(), SpecError> {
        const MAX_RANGE: f64 = 10_000.0;
        if self.name.trim().is_empty() {
            return Err(SpecError::EmptyName);
        }
        let ranges = [
            ("p_max_rad", self.p_max_rad),
            ("v_max_rad_s", self.v_max_rad_s),
            ("t_max_nm", self.t_max_nm),
            ("kp_max", self.kp_max),
            ("kd_max", self.kd_max),
            ("peak_torque_nm", self.peak_torque_nm),
        ];
        let rated = self.rated_torque_nm.map(|t| ("rated_torque_nm", t));
        for (field, value) in ranges.into_iter().chain(rated) {
            // The upper bound keeps the codec's fixed-point scaling finite.
            if !(value.is_finite() && value > 0.0 && value <= MAX_RANGE) {
                let name = self.name.clone();
                return Err(SpecError::NotPositive { name, field, value });
            }
        }
        if self.peak_torque_nm > self.t_max_nm {
            let name = self.name.clone();
            return Err(SpecError::Order {
                name,
                field: "peak_torque_nm",
                value: self.peak_torque_nm,
                above: "t_max_nm",
            });
        }
        if let Some(rated) = self.rated_torque_nm.filter(|r| *r > self.peak_torque_nm) {
            let name = self.name.clone();
            return Err(SpecError::Order { name, field: "rated_torque_nm", value: rated, above: "peak_torque_nm" });
        }
        if !matches!(self.axis_direction, 1 | -1) {
            let name = self.name.clone();
            return Err(SpecError::AxisDirection { name, value: self.axis_direction });
        }
        if !matches!(self.reply_len, 6 | 8) {
            let name = self.name.clone();
            return Err(SpecError::ReplyLen { name, value: self.reply_len });
        }
        Ok(())
    }

    /// Every shipped motor variant, parsed once.
    ///
    /// # Panics
    /// If a shipped file is invalid. That is a build defect, caught by the unit tests.
    pub fn all() -> &'static [MotorSpec] {
        static ALL: OnceLock<Vec<MotorSpec>> = OnceLock::new();
        ALL.get_or_init(|| {
            SHIPPED
                .iter()
                .map(|(file, text)| match Self::from_toml(text) {
                    Ok(spec) => spec,
                    Err(e) => panic!("shipped hardware/motors/{file} is invalid: {e}"),
                })
                .collect()
        })
    }

    /// The shipped variant called `name` (ASCII case-insensitive).
    pub fn by_name(name: &str) -> Option<&'static MotorSpec> {
        Self::all().iter().find(|s| s.name.eq_ignore_ascii_case(name))
    }

    /// The names of all shipped variants, in display order.
    pub fn names() -> Vec<&'static str> {
        Self::all().iter().map(|s| s.name.as_str()).collect()
    }

    /// `axis_direction` as a float factor (+1.0 or -1.0).
    pub fn axis(&self) -> f64 {
        f64::from(self.axis_direction)
    }

    /// Position resolution, rad per LSB of the 16-bit field.
    pub fn pos_lsb_rad(&self) -> f64 {
        2.0 * self.p_max_rad / f64::from(u16::MAX)
    }

    /// Velocity resolution, rad/s per LSB of the 12-bit field.
    pub fn vel_lsb_rad_s(&self) -> f64 {
        2.0 * self.v_max_rad_s / 4095.0
    }

    /// Torque resolution, N·m per LSB of the 12-bit field.
    pub fn torque_lsb_nm(&self) -> f64 {
        2.0 * self.t_max_nm / 4095.0
    }

    /// Wire time of one command plus its reply at 1 Mbit/s with worst-case bit stuffing, s.
    pub fn exchange_time_s(&self) -> f64 {
        let bits = worst_case_frame_bits(COMMAND_LEN) + worst_case_frame_bits(self.reply_len.into());
        bits as f64 / CAN_BITRATE_BPS
    }

    /// Bus-limited exchange rate for this motor alone on the bus, Hz (4000 Hz with 6-byte
    /// replies, ≈3704 Hz with 8-byte replies; `docs/reference.md#bus-limits`). A hard upper bound at 100 % bus load.
    pub fn max_exchange_rate_hz(&self) -> f64 {
        1.0 / self.exchange_time_s()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_file_loads_and_validates() {
        assert_eq!(MotorSpec::all().len(), SHIPPED.len());
        for (file, text) in SHIPPED {
            let spec = MotorSpec::from_toml(text).expect(file);
            assert_eq!(format!("{}.toml", spec.name), file, "file name matches 'name'");
        }
        let names = MotorSpec::names();
        let mut dedup = names.clone();
        dedup.sort_unstable();
        dedup.dedup();
        assert_eq!(dedup.len(), names.len(), "names are unique");
    }

    #[test]
    fn table_1_5_python_column() {
        // (name, P, V, T, axis, reply_len)
        let table = [
            ("ak80-6-v1", 95.5, 45.0, 18.0, -1, 6),
            ("ak80-6-v1p1", 12.5, 22.5, 12.0, -1, 6),
            ("ak80-6-v2", 12.5, 76.0, 12.0, 1, 8),
            ("ak80-9-v1p1", 12.5, 22.5, 18.0, 1, 6),
            ("ak10-9-v1p1", 12.5, 50.0, 65.0, -1, 8),
        ];
        for (name, p, v, t, axis, len) in table {
            let s = MotorSpec::by_name(name).expect(name);
            assert_eq!((s.p_max_rad, s.v_max_rad_s, s.t_max_nm), (p, v, t), "{name}");
            assert_eq!((s.kp_max, s.kd_max), (500.0, 5.0), "{name}");
            assert_eq!((s.axis_direction, s.reply_len), (axis, len), "{name}");
        }
        let v1p1 = MotorSpec::by_name("AK80-6-V1P1").expect("case-insensitive");
        assert_eq!(v1p1.rated_torque_nm, Some(6.0));
        assert_eq!(v1p1.reply_id, ReplyId::Zero);
        assert_eq!(MotorSpec::by_name("ak10-9-v1p1").map(|s| s.reply_id), Some(ReplyId::Own));
        assert!(MotorSpec::by_name("ak80-64").is_none());
    }

    #[test]
    fn bus_rate_limits_section_5() {
        assert_eq!(worst_case_frame_bits(8), 135);
        assert_eq!(worst_case_frame_bits(6), 115);
        let v1p1 = MotorSpec::by_name("ak80-6-v1p1").expect("shipped");
        assert!((v1p1.exchange_time_s() - 250e-6).abs() < 1e-15);
        assert!((v1p1.max_exchange_rate_hz() - 4000.0).abs() < 1e-9);
        let ak10 = MotorSpec::by_name("ak10-9-v1p1").expect("shipped");
        assert!((ak10.exchange_time_s() - 270e-6).abs() < 1e-15);
        assert!((ak10.max_exchange_rate_hz() - 1e6 / 270.0).abs() < 1e-9);
        assert!((ak10.max_exchange_rate_hz() - 3703.7).abs() < 0.01);
    }

    #[test]
    fn resolutions_match_section_1_2() {
        let s = MotorSpec::by_name("ak80-6-v1p1").expect("shipped");
        assert!((s.pos_lsb_rad() - 0.381e-3).abs() < 1e-6);
        assert!((s.vel_lsb_rad_s() - 0.0110).abs() < 1e-4);
        assert!((s.torque_lsb_nm() - 5.86e-3).abs() < 1e-5);
        let v2 = MotorSpec::by_name("ak80-6-v2").expect("shipped");
        assert!((v2.vel_lsb_rad_s() - 0.0371).abs() < 1e-4);
        assert_eq!(ReplyId::Own.frame_id(3), 3);
        assert_eq!(ReplyId::Zero.frame_id(3), 0);
    }

    fn with(replace: &str, by: &str) -> String {
        let base = SHIPPED[0].1;
        assert!(base.contains(replace), "fixture key {replace} present");
        base.replace(replace, by)
    }

    #[test]
    fn invalid_specs_are_rejected_with_their_value() {
        let bad_axis = with("axis_direction = -1", "axis_direction = 2");
        let e = MotorSpec::from_toml(&bad_axis).expect_err("axis 2");
        assert!(e.to_string().contains("'axis_direction' = 2"), "{e}");
        let bad_len = with("reply_len = 6", "reply_len = 7");
        let e = MotorSpec::from_toml(&bad_len).expect_err("len 7");
        assert!(e.to_string().contains("'reply_len' = 7 must be 6 or 8"), "{e}");
        let bad_range = with("p_max_rad = 12.5", "p_max_rad = -12.5");
        let e = MotorSpec::from_toml(&bad_range).expect_err("negative range");
        assert!(e.to_string().contains("'p_max_rad' = -12.5"), "{e}");
        let huge = with("p_max_rad = 12.5", "p_max_rad = 1e308");
        let e = MotorSpec::from_toml(&huge).expect_err("a range the codec cannot scale");
        assert!(e.to_string().contains("accepted: 0 < x ≤ 10000"), "{e}");
        let nan = with("kd_max = 5.0", "kd_max = nan");
        assert!(matches!(MotorSpec::from_toml(&nan), Err(SpecError::NotPositive { .. })));
        let unknown = format!("{}\nbogus = 1\n", SHIPPED[0].1);
        let e = MotorSpec::from_toml(&unknown).expect_err("unknown key");
        assert!(e.to_string().contains("bogus"), "{e}");
        let bad_id = with("reply_id = \"zero\"", "reply_id = \"master\"");
        assert!(matches!(MotorSpec::from_toml(&bad_id), Err(SpecError::Parse(_))));
        let no_name = with("name = \"ak80-6-v1p1\"", "name = \"  \"");
        assert!(matches!(MotorSpec::from_toml(&no_name), Err(SpecError::EmptyName)));
    }
}
