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

/// A finite number in `[lo, hi]` (`lo_open`/`hi_open` make the ends exclusive), with unit.
pub fn number(
    loc: &dyn Locator,
    field: &str,
    f: &Field<f64>,
    (lo, lo_open): (f64, bool),
    (hi, hi_open): (f64, bool),
    unit: &str,
) -> Result<f64, ConfigError> {
    let v = *f.get_ref();
    let ok = v.is_finite() && if lo_open { v > lo } else { v >= lo } && if hi_open { v < hi } else { v <= hi };
    if ok {
        return Ok(v);
    }
    let range = format!(
        "{lo} {} x {} {hi}{}",
        if lo_open { "<" } else { "≤" },
        if hi_open { "<" } else { "≤" },
        with_unit(unit)
    );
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
