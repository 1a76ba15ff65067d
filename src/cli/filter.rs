//! `pendulum filter FILE.csv --method M [params] -o OUT.csv`: one of the reference's filters
//! ([`crate::ident`]) on chosen columns of a trajectory CSV.
//!
//! Input and output are the trajectory format (`crate::traj`: `time,pos,vel,torque` or the
//! reference's `time,position,velocity,torque`; written as `time,pos,vel,torque`, `%.18e`).
//! `--column` (repeatable: `vel` (default), `pos`, `torque`, `all`) picks what is filtered; the
//! other columns are copied. The valid moving average is shorter by `window − 1` rows: each
//! output row is one window, and its unfiltered columns (time included) are the window's
//! centre, the mean of its one or two middle samples (the reference's example averages the time
//! vector with the same filter, which on a uniform grid is the same). A parameter the method does
//! not take is refused, as is a missing one it needs.

use super::CliError;
use super::common::is_stdout;
use super::paths::{Files, write_atomic_with};
use crate::ident::{Butterworth, Filter, Form};
use crate::traj::{Trajectory, read_csv, write_csv};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `pendulum filter`.
#[derive(Debug, Clone, Args)]
pub struct FilterArgs {
    /// Input CSV (time,pos,vel,torque or the reference's time,position,velocity,torque).
    #[arg(value_name = "FILE.csv")]
    pub file: PathBuf,
    /// The filter.
    #[arg(long, value_enum)]
    pub method: Method,
    /// Column to filter, repeatable (default: vel).
    #[arg(long = "column", value_enum, value_name = "COLUMN")]
    pub columns: Vec<Column>,
    /// butterworth: filter order, 1 … 8 (default 3; zero phase doubles it).
    #[arg(long, allow_hyphen_values = true)]
    pub order: Option<i64>,
    /// butterworth: cutoff as a fraction of the Nyquist frequency, 0 < W < 1 (default 0.2).
    #[arg(long, allow_hyphen_values = true)]
    pub cutoff: Option<f64>,
    /// moving-average, savgol: window, samples (moving-average default 10; savgol: odd, required).
    #[arg(long, allow_hyphen_values = true)]
    pub window: Option<i64>,
    /// moving-average: valid (n − window + 1 rows), realtime (last window incl. the current
    /// sample) or previous (the motor loop's: the samples before the current one).
    #[arg(long, value_enum)]
    pub form: Option<FormArg>,
    /// savgol: polynomial order, 0 ≤ polyorder < window (required).
    #[arg(long, allow_hyphen_values = true)]
    pub polyorder: Option<i64>,
    /// lowpass: smoothing factor, 0 < alpha ≤ 1 (1 = unfiltered; required).
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: Option<f64>,
    /// fft: keep the coefficients whose square is ≥ 1/smooth-freq of the largest (default 100).
    #[arg(long, allow_hyphen_values = true)]
    pub smooth_freq: Option<f64>,
    /// fft: instead, keep the frequencies with PSD |X|²/n above this (the reference's 30 pos, 100 vel, 300 torque).
    #[arg(long, allow_hyphen_values = true)]
    pub psd_min: Option<f64>,
    /// Output CSV (`-`: stdout).
    #[arg(short = 'o', long = "out", value_name = "OUT.csv", default_value = "-")]
    pub out: PathBuf,
}

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Zero-phase Butterworth low-pass (scipy's filtfilt with odd padding).
    Butterworth,
    /// Moving average.
    MovingAverage,
    /// Savitzky–Golay, mode 'nearest'.
    Savgol,
    /// Spectral thresholding (relative, or PSD with --psd-min).
    Fft,
    /// Causal first-order low-pass.
    Lowpass,
}

/// `--column`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Column {
    /// Position.
    #[value(alias = "position")]
    Pos,
    /// Velocity.
    #[value(alias = "velocity")]
    Vel,
    /// Torque.
    #[value(alias = "tau")]
    Torque,
    /// Position, velocity and torque.
    All,
}

/// `--form`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormArg {
    /// Whole windows only.
    Valid,
    /// Causal, including the current sample.
    Realtime,
    /// Causal, the samples before the current one.
    Previous,
}

impl Method {
    fn name(self) -> &'static str {
        match self {
            Method::Butterworth => "butterworth",
            Method::MovingAverage => "moving-average",
            Method::Savgol => "savgol",
            Method::Fft => "fft",
            Method::Lowpass => "lowpass",
        }
    }

    /// The parameter flags this method takes.
    fn params(self) -> &'static [&'static str] {
        match self {
            Method::Butterworth => &["--order", "--cutoff"],
            Method::MovingAverage => &["--window", "--form"],
            Method::Savgol => &["--window", "--polyorder"],
            Method::Fft => &["--smooth-freq", "--psd-min"],
            Method::Lowpass => &["--alpha"],
        }
    }
}

/// Run `pendulum filter`.
pub fn run(a: &FilterArgs) -> Result<ExitCode, CliError> {
    Files::new().input("FILE", Some(&a.file)).output("--out", Some(&a.out)).check()?;
    let filter = build(a)?;
    let traj = read_csv(&a.file).map_err(CliError::input)?;
    let picked = picked(&a.columns);
    let mut cols = [traj.pos_rad().to_vec(), traj.vel_rad_s().to_vec(), traj.torque_nm().to_vec()];
    let mut time = traj.time_s().to_vec();
    let names = ["pos", "vel", "torque"];
    let mut filtered = Vec::new();
    for (k, col) in cols.iter_mut().enumerate() {
        if picked[k] {
            *col = filter.apply(col).map_err(|e| CliError::Input(format!("--method {}: {e}", a.method.name())))?;
            filtered.push(names[k]);
        }
    }
    if let Filter::MovingAverage { window, form: Form::Valid } = filter {
        time = centres(&time, window);
        for (k, col) in cols.iter_mut().enumerate() {
            if !picked[k] {
                *col = centres(col, window);
            }
        }
    }
    let [pos, vel, torque] = cols;
    let rows = time.len();
    let out =
        Trajectory::new(time, pos, vel, torque).map_err(|e| CliError::Failed(format!("the filtered data: {e}")))?;
    write_atomic_with(&a.out, |tmp| write_csv(tmp, &out))?;
    let line = format!(
        "{}: {} filtered with {} → {} ({rows} rows)",
        a.file.display(),
        filtered.join(", "),
        filter.describe(),
        a.out.display()
    );
    if is_stdout(&a.out) {
        errln!("{line}");
    } else {
        outln!("{line}");
    }
    Ok(ExitCode::SUCCESS)
}

/// Which of [pos, vel, torque] to filter.
fn picked(columns: &[Column]) -> [bool; 3] {
    if columns.is_empty() {
        return [false, true, false];
    }
    let mut p = [false; 3];
    for c in columns {
        match c {
            Column::Pos => p[0] = true,
            Column::Vel => p[1] = true,
            Column::Torque => p[2] = true,
            Column::All => p = [true; 3],
        }
    }
    p
}

/// The centre of each whole window: the mean of its one or two middle samples.
fn centres(x: &[f64], window: usize) -> Vec<f64> {
    let (lo, hi) = ((window - 1) / 2, window / 2);
    (0..=x.len().saturating_sub(window)).map(|k| 0.5 * (x[k + lo] + x[k + hi])).collect()
}

/// The filter the flags describe.
fn build(a: &FilterArgs) -> Result<Filter, CliError> {
    let given: [(&str, bool); 8] = [
        ("--order", a.order.is_some()),
        ("--cutoff", a.cutoff.is_some()),
        ("--window", a.window.is_some()),
        ("--form", a.form.is_some()),
        ("--polyorder", a.polyorder.is_some()),
        ("--alpha", a.alpha.is_some()),
        ("--smooth-freq", a.smooth_freq.is_some()),
        ("--psd-min", a.psd_min.is_some()),
    ];
    let m = a.method;
    if let Some((flag, _)) = given.iter().find(|(f, g)| *g && !m.params().contains(f)) {
        return Err(CliError::Input(format!(
            "{flag} is not a parameter of --method {} (accepted: {})",
            m.name(),
            m.params().join(", ")
        )));
    }
    let method_err = |e: crate::ident::IdentError| CliError::Input(format!("--method {}: {e}", m.name()));
    let required = |flag: &str, what: &str| CliError::Input(format!("--method {} needs {flag} ({what})", m.name()));
    Ok(match m {
        Method::Butterworth => {
            let order = count("--order", a.order.unwrap_or(3))?;
            Filter::Butterworth(Butterworth::new(order, a.cutoff.unwrap_or(0.2)).map_err(method_err)?)
        }
        Method::MovingAverage => Filter::MovingAverage {
            window: count("--window", a.window.unwrap_or(10))?,
            form: match a.form.unwrap_or(FormArg::Valid) {
                FormArg::Valid => Form::Valid,
                FormArg::Realtime => Form::Realtime,
                FormArg::Previous => Form::Previous,
            },
        },
        Method::Savgol => Filter::SavGol {
            window: count("--window", a.window.ok_or_else(|| required("--window", "an odd number of samples"))?)?,
            polyorder: count(
                "--polyorder",
                a.polyorder.ok_or_else(|| required("--polyorder", "0 ≤ polyorder < window"))?,
            )?,
        },
        Method::Fft => match (a.smooth_freq, a.psd_min) {
            (Some(_), Some(_)) => {
                return Err(CliError::Input(
                    "--smooth-freq and --psd-min are two thresholds of --method fft (accepted: one of them)".into(),
                ));
            }
            (_, Some(psd_min)) => Filter::Psd { psd_min },
            (s, None) => Filter::Fft { smooth_freq: s.unwrap_or(100.0) },
        },
        Method::Lowpass => Filter::LowPass { alpha: a.alpha.ok_or_else(|| required("--alpha", "0 < alpha ≤ 1"))? },
    })
}

/// A non-negative count flag.
fn count(flag: &str, v: i64) -> Result<usize, CliError> {
    usize::try_from(v).map_err(|_| CliError::Input(format!("{flag} {v} is negative (accepted: a count ≥ 0)")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centres_are_the_middle_samples() {
        assert_eq!(centres(&[0.0, 1.0, 2.0, 3.0], 3), vec![1.0, 2.0]);
        assert_eq!(centres(&[0.0, 1.0, 2.0, 3.0], 2), vec![0.5, 1.5, 2.5]);
        assert_eq!(centres(&[0.0, 1.0], 1), vec![0.0, 1.0]);
    }
}
