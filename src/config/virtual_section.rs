//! `[virtual]`: the AK80-6 firmware emulator of `motor.backend = "virtual"` — the real driver
//! and codec on an in-process CAN bus — and the faults it injects, so that every link fault
//! can be rehearsed without hardware. Counts are 1-based frames received by the emulator.
//!
//! | key | unit | default | accepted |
//! |---|---|---|---|
//! | `drop_every`, `late_every`, `corrupt_every`, `wrong_id_every` | frames | 0 (never) | 0 ≤ k ≤ 10⁹ |
//! | `silence_after` | frame | none | 1 ≤ n ≤ 10⁹: no reply from frame n on |
//! | `error_code`, `error_code_after` | —, frame | none | code 1–255 from frame 1 ≤ n ≤ 10⁹ (both or neither) |
//! | `watchdog_ms` | ms | 0 (off) | 0–10 000: the firmware's command timeout |
//! | `realtime` | — | false | the physics advance with wall time (true) or one loop period per command (false) |

use super::check::{Locator, integer, invalid};
use super::error::ConfigError;
use super::raw::{Field, RawVirtual};
use serde::Serialize;

/// The validated `[virtual]` section.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct VirtualConfig {
    /// Drop every k-th reply (0: never).
    pub drop_every: u64,
    /// Hold back every k-th reply and send it with the next (0: never).
    pub late_every: u64,
    /// Cut every k-th reply to 3 bytes (0: never).
    pub corrupt_every: u64,
    /// Put another motor's id into every k-th reply (0: never).
    pub wrong_id_every: u64,
    /// No reply from this frame on.
    pub silence_after: Option<u64>,
    /// From frame N on, replies carry this error code: (N, code).
    pub error_code_after: Option<(u64, u8)>,
    /// The firmware's command watchdog, ms (0: off).
    pub watchdog_ms: u64,
    /// Advance the physics with wall time instead of one loop period per command.
    pub realtime: bool,
}

/// Largest frame count accepted.
const MAX_FRAMES: i64 = 1_000_000_000;

/// Validate `[virtual]`.
pub fn validate_virtual(loc: &dyn Locator, v: &RawVirtual) -> Result<VirtualConfig, ConfigError> {
    let every = |field: &str, f: &Option<Field<i64>>| {
        f.as_ref().map_or(Ok(0), |f| integer(loc, &format!("virtual.{field}"), f, 0, MAX_FRAMES, "frames"))
    };
    let frame = |field: &str, f: &Option<Field<i64>>| {
        f.as_ref().map(|f| integer(loc, &format!("virtual.{field}"), f, 1, MAX_FRAMES, "frame")).transpose()
    };
    let error_code_after = match (&v.error_code, frame("error_code_after", &v.error_code_after)?) {
        (None, None) => None,
        (Some(c), Some(n)) => Some((n as u64, integer(loc, "virtual.error_code", c, 1, 255, "")? as u8)),
        (Some(c), None) => {
            return Err(invalid(
                loc,
                "virtual.error_code",
                c,
                "needs 'virtual.error_code_after' (the frame it starts at)".into(),
            ));
        }
        (None, Some(_)) => {
            let f = v.error_code_after.as_ref().expect("parsed above");
            return Err(invalid(loc, "virtual.error_code_after", f, "needs 'virtual.error_code' (1–255)".into()));
        }
    };
    Ok(VirtualConfig {
        drop_every: every("drop_every", &v.drop_every)? as u64,
        late_every: every("late_every", &v.late_every)? as u64,
        corrupt_every: every("corrupt_every", &v.corrupt_every)? as u64,
        wrong_id_every: every("wrong_id_every", &v.wrong_id_every)? as u64,
        silence_after: frame("silence_after", &v.silence_after)?.map(|n| n as u64),
        error_code_after,
        watchdog_ms: v
            .watchdog_ms
            .as_ref()
            .map_or(Ok(0), |f| integer(loc, "virtual.watchdog_ms", f, 0, 10_000, "ms"))? as u64,
        realtime: v.realtime.as_ref().is_some_and(|f| *f.get_ref()),
    })
}
