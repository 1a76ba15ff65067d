//! Fault injection, one plan for both simulated motors: the AK80-6 emulator applies it to the
//! frames it answers (dropped, late, corrupted, wrong-id replies, silence, an error code), the
//! runtime's simulated motor to its exchanges (a reply the driver would reject — dropped,
//! late, corrupted or misaddressed — is a missed reply there). Counts are 1-based.

/// Faults to inject, counted in frames received by the emulator, or exchanges of the simulated
/// motor (1-based).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultPlan {
    /// Drop every k-th reply (0: never).
    pub drop_every: u64,
    /// From this frame on, never reply (bus silence).
    pub silence_after: Option<u64>,
    /// Hold back every k-th reply and send it together with the next one (a late reply).
    pub late_every: u64,
    /// Every k-th reply is cut to 3 bytes (corrupted).
    pub corrupt_every: u64,
    /// Every k-th reply carries another motor's id in `data[0]`.
    pub wrong_id_every: u64,
    /// From frame N on, report this error code (forces 8-byte replies).
    pub error_code_after: Option<(u64, u8)>,
}

impl FaultPlan {
    /// Whether the motor is silent from exchange/frame `n` on.
    pub fn silent(&self, n: u64) -> bool {
        self.silence_after.is_some_and(|s| n >= s)
    }
    /// Whether the reply to exchange `n` never reaches the driver in a usable form.
    pub fn reply_lost(&self, n: u64) -> bool {
        self.silent(n)
            || [self.drop_every, self.late_every, self.corrupt_every, self.wrong_id_every].iter().any(|&k| every(k, n))
    }
    /// The error code the reply to exchange/frame `n` carries, if any.
    pub fn error_code(&self, n: u64) -> Option<u8> {
        self.error_code_after.filter(|(from, _)| n >= *from).map(|(_, code)| code)
    }
}

/// Every `k`-th (`k = 0`: never).
pub fn every(k: u64, n: u64) -> bool {
    k > 0 && n.is_multiple_of(k)
}
