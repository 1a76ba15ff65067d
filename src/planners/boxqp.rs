//! The box-constrained QP of one control, as used by box-DDP (Tassa, Mansard & Todorov 2014,
//! "Control-limited differential dynamic programming") and Box-FDDP (Mastalli et al. 2020):
//!
//! ```text
//! min_δ  ½·h·δ² + g·δ   s.t.  lo ≤ δ ≤ hi        →  δ = clamp(−g/h, lo, hi)
//! ```
//! With a single control the projected-Newton solution is exact in one step; a clamped
//! control has no feedback (its gain row is zero), which is what keeps the forward pass
//! inside the bounds to first order.

/// Solution of the one-dimensional box QP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxQp {
    /// The minimiser δ.
    pub delta: f64,
    /// True when δ sits on a bound.
    pub clamped: bool,
}

/// Solve `min ½·h·δ² + g·δ, lo ≤ δ ≤ hi`; `None` when `h ≤ 0` (not convex: raise the
/// regularisation).
#[inline]
pub fn solve_box_qp(h: f64, g: f64, lo: f64, hi: f64) -> Option<BoxQp> {
    if !(h > 0.0 && h.is_finite() && g.is_finite()) {
        return None;
    }
    let free = -g / h;
    let delta = free.clamp(lo, hi);
    Some(BoxQp { delta, clamped: delta != free })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamps_and_flags() {
        assert_eq!(solve_box_qp(2.0, -2.0, -5.0, 5.0), Some(BoxQp { delta: 1.0, clamped: false }));
        assert_eq!(solve_box_qp(2.0, -20.0, -5.0, 5.0), Some(BoxQp { delta: 5.0, clamped: true }));
        assert_eq!(solve_box_qp(1.0, 3.0, -1.0, 1.0), Some(BoxQp { delta: -1.0, clamped: true }));
        assert_eq!(solve_box_qp(0.0, 1.0, -1.0, 1.0), None);
        assert_eq!(solve_box_qp(-1.0, 1.0, -1.0, 1.0), None);
    }
}
