//! Range checks that produce [`ConfigError::Invalid`] with the accepted range spelled out.

use super::error::ConfigError;
use super::raw::Field;

/// Where a value came from, for messages.
pub trait Locator {
    /// Location string of the field `field` with the given span.
    fn locate(&self, field: &str, span: &std::ops::Range<usize>) -> String;
    /// Name of the file (for missing fields).
    fn file(&self) -> &str;
}

/// Build the `Invalid` error for a field.
pub fn invalid<T: std::fmt::Debug>(loc: &dyn Locator, field: &str, f: &Field<T>, reason: String) -> ConfigError {
    ConfigError::Invalid {
        location: loc.locate(field, &f.span()),
        field: field.to_string(),
        value: format!("{:?}", f.get_ref()),
        reason,
    }
}

/// A name or description: printable text only. A control character (an ANSI escape such as
/// U+001B, a NUL, U+FFFE) would reach the operator's terminal or a JUnit file raw.
pub fn text(loc: &dyn Locator, field: &str, f: &Option<Field<String>>) -> Result<Option<String>, ConfigError> {
    let Some(f) = f else { return Ok(None) };
    match f.get_ref().chars().find(|c| c.is_control() || matches!(c, '\u{FFFE}' | '\u{FFFF}')) {
        Some(c) => Err(invalid(
            loc,
            field,
            f,
            format!("contains the control character U+{:04X} (accepted: printable text)", c as u32),
        )),
        None => Ok(Some(f.get_ref().clone())),
    }
}

/// The largest |θ| (rad) and |θ̇| (rad/s) a state written in a file or on the command line
/// may have.
pub const STATE_BOUND: f64 = 100.0;

/// `[θ, θ̇]` as a state, or why not (finite, within [`STATE_BOUND`]): the one check of a
/// state for profiles' `x0`, presets' conditions, scenarios and `--x0`.
pub fn state_from(theta_rad: f64, omega_rad_s: f64) -> Result<crate::plant::State, String> {
    let ok = |v: f64| v.is_finite() && v.abs() <= STATE_BOUND;
    if ok(theta_rad) && ok(omega_rad_s) {
        Ok(crate::plant::State::new(theta_rad, omega_rad_s))
    } else {
        Err(format!("is not a state (accepted: [θ, θ̇] with |θ| ≤ {STATE_BOUND} rad, |θ̇| ≤ {STATE_BOUND} rad/s)"))
    }
}

/// A `[θ, θ̇]` field as a state.
pub fn state(loc: &dyn Locator, field: &str, f: &Field<[f64; 2]>) -> Result<crate::plant::State, ConfigError> {
    let [a, b] = *f.get_ref();
    state_from(a, b).map_err(|why| invalid(loc, field, f, why))
}

/// A required field.
pub fn required<'a, T>(
    loc: &dyn Locator,
    field: &str,
    f: &'a Option<Field<T>>,
    hint: &str,
) -> Result<&'a Field<T>, ConfigError> {
    f.as_ref().ok_or_else(|| ConfigError::Missing {
        path: loc.file().to_string(),
        field: field.to_string(),
        hint: hint.to_string(),
    })
}

/// One end of an accepted range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// The end itself is accepted (`≤`, `≥`).
    Closed(f64),
    /// Only values strictly inside (`<`, `>`).
    Open(f64),
    /// No bound on this side (any finite value).
    Unbounded,
}

impl Bound {
    /// Whether `v` is on the accepted side of this bound taken as a lower bound.
    pub fn admits_from_below(self, v: f64) -> bool {
        match self {
            Bound::Closed(lo) => v >= lo,
            Bound::Open(lo) => v > lo,
            Bound::Unbounded => true,
        }
    }
    /// Whether `v` is on the accepted side of this bound taken as an upper bound.
    pub fn admits_from_above(self, v: f64) -> bool {
        match self {
            Bound::Closed(hi) => v <= hi,
            Bound::Open(hi) => v < hi,
            Bound::Unbounded => true,
        }
    }
}

/// A finite number between `lo` and `hi`, with unit.
pub fn number(
    loc: &dyn Locator,
    field: &str,
    f: &Field<f64>,
    lo: Bound,
    hi: Bound,
    unit: &str,
) -> Result<f64, ConfigError> {
    let v = *f.get_ref();
    if v.is_finite() && lo.admits_from_below(v) && hi.admits_from_above(v) {
        return Ok(v);
    }
    let range = range_text(lo, hi, unit);
    let what = if v.is_finite() { "is out of range" } else { "is not a finite number" };
    Err(invalid(loc, field, f, format!("{what} (accepted: {range})")))
}

/// An integer in `[lo, hi]`.
pub fn integer(
    loc: &dyn Locator,
    field: &str,
    f: &Field<i64>,
    lo: i64,
    hi: i64,
    unit: &str,
) -> Result<i64, ConfigError> {
    let v = *f.get_ref();
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(invalid(loc, field, f, format!("is out of range (accepted: {lo} ≤ x ≤ {hi}{})", with_unit(unit))))
    }
}

fn with_unit(unit: &str) -> String {
    if unit.is_empty() { String::new() } else { format!(" {unit}") }
}

/// `text` as a finite `f64`, or why not: not a number, not finite (`nan`, `inf`), or beyond
/// the `f64` range (`1e309`, which Rust reads as infinity).
pub fn finite_number(text: &str) -> Result<f64, &'static str> {
    let t = text.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) if v.is_nan() || t.to_ascii_lowercase().contains("inf") => Err("is not a finite number"),
        Ok(_) => Err("is out of the f64 range (|x| ≤ 1.8e308)"),
        Err(_) => Err("is not a number"),
    }
}

/// A bound for a message: as written when short (`0.1`, `86400`, `0.00001`), otherwise in
/// exponent form (`1e-300`, `1.7976931348623157e308`), never a 300-digit number.
pub fn fmt_bound(x: f64) -> String {
    crate::traj::numfmt::fmt_short(x)
}

/// `x` with 4 significant digits: `7.497`, `0.06670`, `1.000e-5`, `3.162e6`.
pub fn fmt_sig(x: f64) -> String {
    let a = x.abs();
    if !(1e-3..1e6).contains(&a) {
        return if a == 0.0 { "0".into() } else { format!("{x:.3e}") };
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// The accepted range `lo ≤ x ≤ hi` (`<` for open ends) with its unit: "x > 0 N·m, no upper
/// bound" when `hi` is unbounded, "any finite number" when both are.
pub fn range_text(lo: Bound, hi: Bound, unit: &str) -> String {
    let u = with_unit(unit);
    match (lo, hi) {
        (Bound::Unbounded, Bound::Unbounded) => format!("any finite number{u}"),
        (Bound::Closed(l) | Bound::Open(l), Bound::Unbounded) => {
            let op = if matches!(lo, Bound::Open(_)) { ">" } else { "≥" };
            format!("x {op} {}{u}, no upper bound", fmt_bound(l))
        }
        (Bound::Unbounded, Bound::Closed(h) | Bound::Open(h)) => {
            let op = if matches!(hi, Bound::Open(_)) { "<" } else { "≤" };
            format!("x {op} {}{u}", fmt_bound(h))
        }
        (Bound::Closed(l) | Bound::Open(l), Bound::Closed(h) | Bound::Open(h)) => {
            let lo_op = if matches!(lo, Bound::Open(_)) { "<" } else { "≤" };
            let hi_op = if matches!(hi, Bound::Open(_)) { "<" } else { "≤" };
            format!("{} {lo_op} x {hi_op} {}{u}", fmt_bound(l), fmt_bound(h))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_bounds_read_well() {
        assert_eq!(finite_number(" 2.5 "), Ok(2.5));
        assert_eq!(finite_number("1e309"), Err("is out of the f64 range (|x| ≤ 1.8e308)"));
        assert_eq!(finite_number("-inf"), Err("is not a finite number"));
        assert_eq!(finite_number("NaN"), Err("is not a finite number"));
        assert_eq!(finite_number("x"), Err("is not a number"));
        assert_eq!(fmt_sig(7.49661), "7.497");
        assert_eq!(fmt_sig(0.0667), "0.06670");
        assert_eq!(fmt_sig(1e-5), "1.000e-5");
        assert_eq!(fmt_sig(1234.5678), "1235");
        assert_eq!(fmt_bound(0.1), "0.1");
        assert_eq!(fmt_bound(1e-5), "0.00001");
        assert_eq!(fmt_bound(1e9), "1000000000");
        assert_eq!(fmt_bound(1e-300), "1e-300");
        assert_eq!(fmt_bound(-f64::MAX), "-1.7976931348623157e308");
        assert_eq!(range_text(Bound::Open(0.0), Bound::Unbounded, "N·m"), "x > 0 N·m, no upper bound");
        assert_eq!(range_text(Bound::Closed(1e-5), Bound::Closed(0.1), "s"), "0.00001 ≤ x ≤ 0.1 s");
    }
}
