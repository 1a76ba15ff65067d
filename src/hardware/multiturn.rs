//! Multi-turn unwrapping of the 16-bit reply position (`docs/reference.md#position-wrap-around`).
//!
//! Ben Katz firmware reports its multi-turn angle without clamping and truncates the code to
//! 16 bits, so beyond `±p_max` the reported position wraps every 65536 LSB (25.000381 rad at
//! ±12.5, not 8π). The host unwraps in raw counts by accumulating
//! `(raw_now as i16).wrapping_sub(raw_prev as i16)`, which is valid while the motor moves less
//! than half a period (12.5 rad at ±12.5) between two samples. Check on the bench that the
//! CubeMars firmware wraps rather than clamps.

use crate::actuator::MotorSpec;

/// Counts per wrap of the 16-bit position field.
pub const PERIOD_COUNTS: i64 = 1 << 16;

/// Unwraps successive raw position codes into a continuous multi-turn position.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MultiTurn {
    /// The previous raw position code, `None` before the first sample.
    pub last_raw: Option<u16>,
    /// Unwrapped counts minus the current raw code: a multiple of [`PERIOD_COUNTS`].
    pub turns_offset_counts: i64,
}

impl MultiTurn {
    /// A fresh unwrapper: the first sample is taken as-is (offset 0).
    pub fn new() -> Self {
        Self::default()
    }

    /// Forget the history (e.g. after re-zeroing the motor).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Feed one raw code, get the unwrapped position in counts (`0..=65535` on the first
    /// sample, unbounded afterwards).
    pub fn update_counts(&mut self, raw_now: u16) -> i64 {
        if let Some(raw_prev) = self.last_raw {
            let delta = i64::from((raw_now as i16).wrapping_sub(raw_prev as i16));
            let unwrapped = i64::from(raw_prev) + self.turns_offset_counts + delta;
            self.turns_offset_counts = unwrapped - i64::from(raw_now);
        }
        self.last_raw = Some(raw_now);
        i64::from(raw_now) + self.turns_offset_counts
    }

    /// Feed one raw code ([`super::reply::MotorReply::raw_pos`]), get the unwrapped position in
    /// the host frame, rad (axis direction applied). Equals the single-reply position while
    /// no wrap has occurred.
    pub fn update(&mut self, raw_now: u16, spec: &MotorSpec) -> f64 {
        let counts = self.update_counts(raw_now);
        counts_to_rad(counts, spec)
    }

    /// Whole wraps accumulated so far (positive: the raw code wrapped upwards).
    pub fn wraps(&self) -> i64 {
        self.turns_offset_counts.div_euclid(PERIOD_COUNTS)
    }
}

/// Unwrapped counts to a host-frame position, rad (the reply scaling, extended linearly).
pub fn counts_to_rad(counts: i64, spec: &MotorSpec) -> f64 {
    let span = 2.0 * spec.p_max_rad;
    spec.axis() * ((counts as f64) * span / f64::from(u16::MAX) - spec.p_max_rad)
}

/// Length of one wrap of the position field, rad (25.000381 rad at ±12.5).
pub fn period_rad(spec: &MotorSpec) -> f64 {
    PERIOD_COUNTS as f64 * 2.0 * spec.p_max_rad / f64::from(u16::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hardware::reply::{decode_reply, encode_reply};

    fn spec(name: &str) -> &'static MotorSpec {
        MotorSpec::by_name(name).expect("shipped spec")
    }

    #[test]
    fn period_is_25_000381_rad() {
        assert!((period_rad(spec("ak80-6-v1p1")) - 25.000381).abs() < 1e-6);
    }

    #[test]
    fn raw_counts_unwrap_across_the_boundary() {
        let mut m = MultiTurn::new();
        assert_eq!(m.update_counts(65_000), 65_000);
        assert_eq!(m.update_counts(200), 65_736);
        assert_eq!(m.update_counts(65_500), 65_500);
        assert_eq!(m.update_counts(100), 65_636);
        assert_eq!(m.wraps(), 1);
        assert_eq!(m.update_counts(30_000), 95_536);
        assert_eq!(m.update_counts(60_000), 125_536);
        assert_eq!(m.update_counts(10_000), 141_072);
        assert_eq!(m.wraps(), 2);
        m.reset();
        assert_eq!(m.update_counts(10), 10);
        assert_eq!(m.update_counts(65_530), -6);
        assert_eq!(m.wraps(), -1);
    }

    /// Spin forwards through several wraps, then back past the start, through the emulator
    /// encoding (which wraps like the firmware) and the host decoder.
    fn spin_through_wraps(spec: &MotorSpec) {
        let lsb = spec.pos_lsb_rad();
        let mut m = MultiTurn::new();
        let forward = (0..=800).map(|i| f64::from(i) * 0.1); // 0 → 80 rad, 3+ wraps
        let back = (0..=1400).map(|i| 80.0 - f64::from(i) * 0.1); // 80 → −60 rad
        for truth in forward.chain(back) {
            let (bytes, len) = encode_reply(1, truth, 0.0, 0.0, 25.0, 0, spec);
            let reply = decode_reply(&bytes[..len], spec).expect("valid length");
            let unwrapped = m.update(reply.raw_pos, spec);
            assert!((unwrapped - truth).abs() <= 1.5 * lsb, "{truth}: got {unwrapped}");
            if truth.abs() < spec.p_max_rad - lsb {
                assert!((reply.pos_rad - unwrapped).abs() < 1e-9, "no wrap yet at {truth}");
            }
        }
        assert_ne!(m.wraps(), 0, "crossed the boundary");
    }

    #[test]
    fn unwraps_several_wraps_both_directions_and_signs() {
        spin_through_wraps(spec("ak80-6-v1p1")); // axis −1
        spin_through_wraps(spec("ak80-6-v2")); // axis +1, 8-byte replies
    }

    #[test]
    fn first_sample_equals_the_plain_decode() {
        let s = spec("ak80-6-v1p1");
        let reply = decode_reply(&[0x01, 0x85, 0x20, 0x80, 0x07, 0xFF], s).expect("6 bytes");
        let mut m = MultiTurn::new();
        assert_eq!(m.update(reply.raw_pos, s), reply.pos_rad);
    }
}
