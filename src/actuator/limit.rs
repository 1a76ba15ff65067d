//! The actuator's torque limit τmax and its clamp, `clamp(τ) = min(max(τ, −τmax), +τmax)`: the
//! one limit the controllers (the reference's controllers clip their own output to it), the
//! planners' torque bound and the motor loop's command share.
//!
//! It is not a parameter of the pendulum: the profile sets it (`[pendulum] torque_limit_nm`,
//! at most the motor's peak), a controller or planner preset may lower it, never raise it
//! ([`TorqueLimit::lowered`]). The reference model's own clip is `plant::ReferencePlant`'s.

use serde::Serialize;

/// A torque limit τmax > 0, N·m (possibly `+∞`: no limit).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize)]
#[serde(transparent)]
pub struct TorqueLimit {
    nm: f64,
}

/// A preset asked for a torque limit above the profile's.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("is above the profile's limit (accepted: 0 < x ≤ {limit_nm} N·m)")]
pub struct LimitAbove {
    /// The preset's value, N·m.
    pub asked_nm: f64,
    /// The profile's limit, N·m.
    pub limit_nm: f64,
}

impl TorqueLimit {
    /// No limit (`+∞`): the linear models and the unconstrained examples.
    pub const NONE: Self = Self { nm: f64::INFINITY };

    /// A limit of `nm` N·m. The callers validate it (profile and preset checks, planner
    /// settings); a NaN or non-positive value here is a programming error.
    pub fn new(nm: f64) -> Self {
        debug_assert!(nm > 0.0, "torque limit {nm} must be > 0");
        Self { nm }
    }

    /// τmax, N·m.
    #[inline]
    pub fn nm(self) -> f64 {
        self.nm
    }

    /// Clamp a torque to ±τmax (NaN stays NaN: callers refuse non-finite outputs).
    #[inline]
    pub fn clamp(self, torque_nm: f64) -> f64 {
        torque_nm.clamp(-self.nm, self.nm)
    }

    /// True when |τ| is at or beyond the limit (within `tolerance_nm`).
    #[inline]
    pub fn saturates(self, torque_nm: f64, tolerance_nm: f64) -> bool {
        torque_nm.abs() >= self.nm - tolerance_nm
    }

    /// This limit lowered to a preset's `asked_nm`; asking above it is refused.
    pub fn lowered(self, asked_nm: Option<f64>) -> Result<Self, LimitAbove> {
        match asked_nm {
            Some(asked_nm) if asked_nm > self.nm => Err(LimitAbove { asked_nm, limit_nm: self.nm }),
            Some(nm) => Ok(Self::new(nm)),
            None => Ok(self),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamps_and_lowers() {
        let l = TorqueLimit::new(2.5);
        assert_eq!(l.clamp(9.0), 2.5);
        assert_eq!(l.clamp(-9.0), -2.5);
        assert_eq!(l.clamp(1.0), 1.0);
        assert!(l.clamp(f64::NAN).is_nan());
        assert_eq!(l.lowered(Some(1.0)).unwrap().nm(), 1.0);
        assert_eq!(l.lowered(None).unwrap(), l);
        assert_eq!(l.lowered(Some(3.0)), Err(LimitAbove { asked_nm: 3.0, limit_nm: 2.5 }));
        assert_eq!(TorqueLimit::NONE.clamp(1e300), 1e300);
    }
}
