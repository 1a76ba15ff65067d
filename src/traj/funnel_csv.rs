//! The funnel CSV of the reference toolkit (`utilities/process_data.py`, `saveFunnel` /
//! `getEllipseFromCsv`): a TVLQR's time-varying region of attraction {x̄ᵀS(t)x̄ ≤ ρ(t)} at N knots.
//!
//! ```text
//! rho,S_t
//! ρ_0,…,ρ_{N−1}                 then S₁₁, S₁₂, S₂₁, S₂₂ per knot, one row each
//! ```
//!
//! Values in numpy's `%.18e` ([`fmt_e18`]); column j of rows 2–5 is S(t_j) row-major. The
//! knot times are not in the file: they are those of the nominal the funnel belongs to.

use super::numfmt::fmt_e18;
use std::path::Path;

/// A funnel file that cannot be used: the file and what is wrong (with line and column).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {msg}")]
pub struct FunnelFileError {
    /// The file.
    pub path: String,
    /// What is wrong.
    pub msg: String,
}

/// A funnel: ρ and S (row-major) at each knot of the nominal trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Funnel {
    /// Knot times, s (not in the CSV: they are the trajectory's).
    pub time_s: Vec<f64>,
    /// ρ per knot.
    pub rho: Vec<f64>,
    /// S per knot, row-major.
    pub s: Vec<[f64; 4]>,
}

/// S is symmetric-positive-definite enough for an ellipse (finite, S₁₁ > 0, det > 0).
pub fn positive(s: &[f64; 4]) -> bool {
    s.iter().all(|v| v.is_finite()) && s[0] > 0.0 && s[0] * s[3] - s[1] * s[2] > 0.0
}

impl Funnel {
    /// The reference's funnel CSV text.
    pub fn to_csv(&self) -> String {
        let row = |vals: Vec<f64>| vals.into_iter().map(fmt_e18).collect::<Vec<_>>().join(",");
        let mut out = String::from("rho,S_t\n");
        out += &row(self.rho.clone());
        out.push('\n');
        for i in 0..4 {
            out += &row(self.s.iter().map(|s| s[i]).collect());
            out.push('\n');
        }
        out
    }

    /// Read a funnel CSV (ours or the reference's); `time_s` is left empty (knot times are the
    /// trajectory's). Errors name the line and column.
    pub fn read_csv(path: &Path) -> Result<Funnel, FunnelFileError> {
        let p = path.display().to_string();
        if let Some(text) = crate::bundle::read(path) {
            return Self::parse(&p, text);
        }
        let text =
            std::fs::read_to_string(path).map_err(|e| FunnelFileError { path: p.clone(), msg: e.to_string() })?;
        Self::parse(&p, &text)
    }

    /// Parse funnel CSV text (`name` for messages).
    pub fn parse(name: &str, text: &str) -> Result<Funnel, FunnelFileError> {
        let err = |msg: String| FunnelFileError { path: name.to_string(), msg };
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        match lines.next() {
            Some((_, h)) if h.trim().trim_start_matches('\u{feff}') == "rho,S_t" => {}
            Some((i, h)) => return Err(err(format!("line {}: header '{h}' (accepted: 'rho,S_t')", i + 1))),
            None => return Err(err("empty file (accepted: a header 'rho,S_t' and 5 rows)".into())),
        }
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for (i, line) in lines {
            if rows.len() == 5 {
                return Err(err(format!("line {}: more than 5 data rows (accepted: ρ, S₁₁, S₁₂, S₂₁, S₂₂)", i + 1)));
            }
            let row = line
                .split(',')
                .enumerate()
                .map(|(j, c)| {
                    c.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                        err(format!("line {}, column {}: '{}' is not a finite number", i + 1, j + 1, c.trim()))
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            if let Some(first) = rows.first()
                && row.len() != first.len()
            {
                return Err(err(format!("line {}: {} values, the ρ row has {}", i + 1, row.len(), first.len())));
            }
            rows.push(row);
        }
        if rows.len() != 5 {
            return Err(err(format!("{} data rows (accepted: 5 — ρ, S₁₁, S₁₂, S₂₁, S₂₂)", rows.len())));
        }
        let n = rows[0].len();
        if n < 2 {
            return Err(err(format!("{n} knot(s) (accepted: ≥ 2)")));
        }
        if let Some(k) = rows[0].iter().position(|r| *r <= 0.0) {
            return Err(err(format!("line 2, column {}: ρ = {} (accepted: ρ > 0)", k + 1, rows[0][k])));
        }
        let s: Vec<[f64; 4]> = (0..n).map(|k| [rows[1][k], rows[2][k], rows[3][k], rows[4][k]]).collect();
        if let Some(k) = s.iter().position(|m| !positive(m)) {
            return Err(err(format!("column {}: S = {:?} is not positive definite", k + 1, s[k])));
        }
        Ok(Funnel { time_s: Vec::new(), rho: rows.swap_remove(0), s })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_is_the_references_format_and_reads_back() {
        assert_eq!(fmt_e18(2.9394), "2.939400000000000013e+00"); // Python: "%.18e" % 2.9394
        let f = Funnel { time_s: vec![], rho: vec![2.9, 1.5], s: vec![[30.27, 1.0, 1.0, 2.0], [7.8, 1.0, 1.0, 0.23]] };
        let text = f.to_csv();
        assert!(text.starts_with("rho,S_t\n2.899999999999999911e+00,1.500000000000000000e+00\n"), "{text}");
        assert_eq!(Funnel::parse("f", &text).unwrap(), f);
    }

    #[test]
    fn bad_funnel_files_name_line_and_column() {
        let e = |t: &str| Funnel::parse("f.csv", t).unwrap_err().to_string();
        assert!(e("").contains("empty file"));
        assert!(e("rho,S\n").contains("line 1: header 'rho,S'"));
        assert!(e("rho,S_t\n1,2\n1,x\n").contains("line 3, column 2: 'x'"));
        assert!(e("rho,S_t\n1,2\n1\n").contains("line 3: 1 values, the ρ row has 2"));
        assert!(e("rho,S_t\n1,-2\n1,1\n0,0\n0,0\n1,1\n").contains("column 2: ρ = -2"));
        assert!(e("rho,S_t\n1,2\n1,1\n0,0\n0,0\n1,-1\n").contains("column 2: S"));
        assert!(e("rho,S_t\n1,2\n1,1\n").contains("2 data rows"));
    }
}
