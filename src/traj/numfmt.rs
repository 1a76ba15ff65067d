//! numpy-compatible `%.18e` number formatting (the default of `np.savetxt`).
//!
//! Rust's `{:.18e}` already produces the correctly rounded 19 significant digits
//! (ties to even, like glibc's `printf`), but writes the exponent as `e-2`; C/numpy write
//! `e-02` (explicit sign, at least two digits). [`write_e18`] fixes the exponent without
//! allocating; non-finite values are written as C does: `nan`, `inf`, `-inf`.

use std::fmt::{self, Write};

/// Longest `{:.18e}` output: `-1.` + 18 digits + `e-324` = 26 bytes.
const BUF_LEN: usize = 32;

/// A fixed-size stack buffer implementing [`fmt::Write`].
struct StackBuf {
    buf: [u8; BUF_LEN],
    len: usize,
}

impl Write for StackBuf {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        let dst = self.buf.get_mut(self.len..end).ok_or(fmt::Error)?;
        dst.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// `x` for a message: as Rust writes it when that is short (`0.25`, `86400`, `0.00001`),
/// otherwise in exponent form (`1e-300`, `1.7976931348623157e308`), never 300 digits.
pub fn fmt_short(x: f64) -> String {
    let plain = format!("{x}");
    if plain.len() <= 12 { plain } else { format!("{x:e}") }
}

/// Writes `x` exactly as C's `printf("%.18e", x)` / numpy's `np.savetxt` default would,
/// e.g. `1.000000000000000021e-02`, `-1.457236591136279458e-03`, `0.000000000000000000e+00`.
///
/// Does not allocate.
pub fn write_e18<W: Write + ?Sized>(out: &mut W, x: f64) -> fmt::Result {
    if x.is_nan() {
        return out.write_str("nan");
    }
    if x.is_infinite() {
        return out.write_str(if x > 0.0 { "inf" } else { "-inf" });
    }
    let mut buf = StackBuf { buf: [0; BUF_LEN], len: 0 };
    write!(buf, "{x:.18e}")?;
    let text = std::str::from_utf8(&buf.buf[..buf.len]).map_err(|_| fmt::Error)?;
    let (mantissa, exp) = text.split_once('e').ok_or(fmt::Error)?;
    let (sign, digits) = match exp.strip_prefix('-') {
        Some(digits) => ('-', digits),
        None => ('+', exp),
    };
    out.write_str(mantissa)?;
    out.write_char('e')?;
    out.write_char(sign)?;
    if digits.len() < 2 {
        out.write_char('0')?;
    }
    out.write_str(digits)
}

/// Formats `x` like numpy's `%.18e`; see [`write_e18`].
pub fn fmt_e18(x: f64) -> String {
    let mut s = String::with_capacity(BUF_LEN);
    // Writing to a String cannot fail, and `write_e18` only fails if its buffer overflows,
    // which the longest possible output (26 bytes) cannot do.
    let _ = write_e18(&mut s, x);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lines copied verbatim from `data/reference/`.
    const REFERENCE_LINES: [&str; 4] = [
        "1.000000000000000021e-02,1.108570526375588685e-05,2.214202638840802057e-03,3.425741334545984867e-02",
        "8.088577937574676469e+00,3.141592653589793560e+00,0.000000000000000000e+00,-8.252663860463538281e-01",
        "0.000000000000000000e+00,-1.457236591136279458e-03,5.494505494505830256e-02,-1.318681318681313996e-02",
        "1.999630165100097656e+01,-1.569589532310979507e+01,1.021978021978021900e+00,7.692307692307700506e-01",
    ];

    #[test]
    fn reference_lines_round_trip() {
        for line in REFERENCE_LINES {
            for field in line.split(',') {
                let x: f64 = field.parse().unwrap();
                assert_eq!(fmt_e18(x), field);
            }
        }
    }

    #[test]
    fn task_examples() {
        assert_eq!(fmt_e18(0.01), "1.000000000000000021e-02");
        assert_eq!(fmt_e18(0.0), "0.000000000000000000e+00");
        let x: f64 = "-1.457236591136279458e-03".parse().unwrap();
        assert_eq!(fmt_e18(x), "-1.457236591136279458e-03");
    }

    #[test]
    fn exponent_widths_and_specials() {
        assert_eq!(fmt_e18(-0.0), "-0.000000000000000000e+00");
        assert_eq!(fmt_e18(1.0), "1.000000000000000000e+00");
        assert_eq!(fmt_e18(1e100), "1.000000000000000016e+100");
        assert_eq!(fmt_e18(1e-100), "1.000000000000000020e-100");
        assert_eq!(fmt_e18(5e-324), "4.940656458412465442e-324");
        assert_eq!(fmt_e18(f64::MAX), "1.797693134862315708e+308");
        assert_eq!(fmt_e18(f64::NAN), "nan");
        assert_eq!(fmt_e18(f64::INFINITY), "inf");
        assert_eq!(fmt_e18(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn ties_round_to_even_like_printf() {
        // Exact decimal expansions with 20 significant digits ending in 5
        // (checked against Python's '%.18e', which matches glibc printf).
        // 2^46 + 1/64 = 70368744177664.015625 and 2^46 + 3/64 = 70368744177664.046875.
        let base = 2f64.powi(46);
        assert_eq!(fmt_e18(base + 1.0 / 64.0), "7.036874417766401562e+13");
        assert_eq!(fmt_e18(base + 3.0 / 64.0), "7.036874417766404688e+13");
    }

    #[test]
    fn write_e18_appends() {
        let mut s = String::from("x=");
        write_e18(&mut s, 2.5).unwrap();
        assert_eq!(s, "x=2.500000000000000000e+00");
    }
}
