//! `pendulum sysid FILE.csv`: identify J, m·cₓ, F_v, F_c and the torque offset from one
//! recording ([`crate::ident::sysid`], the reference's `model/system_identification.py`).
//!
//! Reads our recordings (`pendulum run --csv`), trajectory files and the reference's
//! `data_measured.csv` by column name ([`crate::record::read::RecordingReader`]: `time`,
//! `position|pos`, `velocity|vel`, `torque|tau`; other columns ignored); every row is used. The
//! profile (`--profile`, `--set`; default the built-in) gives the gravity of the regressor and,
//! for `--profile-out`, the torque limit. Outputs: the parameters on stdout (stderr when a
//! `-` output takes stdout), `--json` (the parameters, their standard errors and the fit
//! quality), `--profile-out` (a `[pendulum]` section, [`crate::ident::snippet`]) and `--plot`
//! (measured, filtered and predicted torque, and the residual).

use super::CliError;
use super::common::{ProfileArgs, is_stdout};
use super::paths::{Files, write_atomic, write_json_atomic};
use crate::analysis::plot::{PlotError, backend, drawing_err};
use crate::ident::model::{PARAM_NAMES, TERM_NAMES};
use crate::ident::snippet::{profile_snippet, sci};
use crate::ident::sysid::{ACCELERATION_FILTER, TORQUE_FILTER, VELOCITY_FILTER};
use crate::ident::{Identification, Options, Recording, Velocity, identify};
use crate::record::read::RecordingReader;
use clap::Args;
use plotters::prelude::*;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `pendulum sysid`.
#[derive(Debug, Clone, Args)]
pub struct SysidArgs {
    /// Recording CSV: ours, a trajectory file, or the reference's data_measured.csv.
    #[arg(value_name = "FILE.csv")]
    pub file: PathBuf,
    /// Profile and overrides (gravity of the model; torque limit of --profile-out).
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Write the parameters, standard errors and fit quality as JSON (`-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write a `[pendulum]` profile section with the identified parameters (`-`: stdout).
    #[arg(long, value_name = "FILE.toml")]
    pub profile_out: Option<PathBuf>,
    /// The regressor's velocity: gradient (the reference's: the position differentiated,
    /// unfiltered) or filtered (that derivative low-passed, butterworth 3, 0.2; less biased
    /// friction when the position is noisy).
    #[arg(long, value_enum, default_value = "gradient")]
    pub velocity: VelocityArg,
    /// Plot measured vs predicted torque and the residual (PNG).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

/// `--velocity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum VelocityArg {
    /// The position differentiated (the reference's).
    Gradient,
    /// The position differentiated, then low-passed.
    Filtered,
}

/// The columns of a recording.
#[derive(Debug, Default)]
struct Columns {
    time_s: Vec<f64>,
    pos_rad: Vec<f64>,
    vel_rad_s: Vec<f64>,
    torque_nm: Vec<f64>,
}

/// Run `pendulum sysid`.
pub fn run(a: &SysidArgs) -> Result<ExitCode, CliError> {
    if a.plot.as_deref().is_some_and(is_stdout) {
        return Err(CliError::Input("--plot - is not accepted: a PNG is a binary file (accepted: a file path)".into()));
    }
    Files::new()
        .input("FILE", Some(&a.file))
        .profile(&a.profile)
        .output("--json", a.json.as_deref())
        .output("--profile-out", a.profile_out.as_deref())
        .output("--plot", a.plot.as_deref())
        .check()?;
    let profile = a.profile.load()?;
    let cols = read(&a.file)?;
    let rec = Recording {
        time_s: &cols.time_s,
        pos_rad: &cols.pos_rad,
        vel_rad_s: &cols.vel_rad_s,
        torque_nm: &cols.torque_nm,
    };
    let g = profile.pendulum.gravity_m_s2;
    let velocity = match a.velocity {
        VelocityArg::Gradient => Velocity::Gradient,
        VelocityArg::Filtered => Velocity::Filtered,
    };
    let id = identify(&rec, &Options { gravity_m_s2: g, velocity })
        .map_err(|e| CliError::Input(format!("{}: {e}", a.file.display())))?;
    let source = a.file.display().to_string();
    if let Some(path) = &a.profile_out {
        let text = profile_snippet(&id.params, g, profile.torque_limit.nm(), &source, &profile.name)
            .map_err(|e| CliError::Input(format!("--profile-out: {e}")))?;
        write_atomic(path, text.as_bytes())?;
    }
    if let Some(path) = &a.plot {
        // written in place, as `pendulum plot` does: the PNG encoder picks the format by extension
        plot(&id, &cols.time_s, &cols.torque_nm, &source, path)
            .map_err(|e| CliError::Failed(format!("--plot {}: {e}", path.display())))?;
    }
    if let Some(path) = &a.json {
        write_json_atomic(path, &summary(&id, &cols, &source, g, velocity))?;
    }
    let to_stdout = [a.json.as_deref(), a.profile_out.as_deref()].into_iter().flatten().any(is_stdout);
    let report = report(&id, &cols, &source);
    if to_stdout {
        errln!("{report}");
    } else {
        outln!("{report}");
    }
    Ok(ExitCode::SUCCESS)
}

/// Every row of the file.
fn read(path: &Path) -> Result<Columns, CliError> {
    let mut r = RecordingReader::open(path).map_err(CliError::input)?;
    let mut c = Columns::default();
    while let Some(row) = r.next_row().map_err(CliError::input)? {
        c.time_s.push(row.time_s);
        c.pos_rad.push(row.pos_rad);
        c.vel_rad_s.push(row.vel_rad_s);
        c.torque_nm.push(row.torque_nm);
    }
    Ok(c)
}

const UNITS: [&str; 5] = ["kg·m²", "kg·m", "N·m·s/rad", "N·m", "N·m"];
const KEYS: [&str; 5] = ["inertia_kgm2", "mass_com_kgm", "damping_nms", "coulomb_nm", "torque_offset_nm"];

/// The text report: the parameters as the reference prints them, then the fit.
fn report(id: &Identification, c: &Columns, source: &str) -> String {
    let p = id.params.to_array();
    let se = id.std_errors.to_array();
    let span = c.time_s.last().unwrap_or(&0.0) - c.time_s.first().unwrap_or(&0.0);
    let mut s = format!("{source}: {} samples over {span:.3} s\n", id.quality.samples);
    for i in 0..5 {
        let bound = match id.at_bound[i] {
            -1 => "  (at its lower bound)",
            1 => "  (at its upper bound)",
            _ => "",
        };
        s += &format!(
            "{:10} = {} {:9} ± {}{bound}\n",
            PARAM_NAMES[i],
            sci(p[i], 3, true),
            UNITS[i],
            sci(se[i], 1, false)
        );
    }
    let eq: Vec<String> = PARAM_NAMES.iter().zip(TERM_NAMES).map(|(p, t)| format!("{p} * {t}")).collect();
    s += &format!("tau = {}\n", eq.join(" + "));
    s += &format!(
        "RMS residual {:.4} N·m (raw torque {:.4} N·m), R² {:.4}, condition number {}",
        id.quality.rms_residual_nm,
        id.quality.rms_residual_raw_nm,
        id.quality.r_squared,
        sci(id.quality.condition_number, 3, false)
    );
    s
}

/// The JSON summary.
fn summary(id: &Identification, c: &Columns, source: &str, g: f64, velocity: Velocity) -> serde_json::Value {
    let p = id.params.to_array();
    let se = id.std_errors.to_array();
    let butter =
        |b: crate::ident::Butterworth| format!("butterworth order {}, cutoff {} (zero phase)", b.order, b.cutoff);
    let mut v = json!({
        "file": source,
        "samples": id.quality.samples,
        "duration_s": c.time_s.last().unwrap_or(&0.0) - c.time_s.first().unwrap_or(&0.0),
        "model": "tau = J*qdd + m*cx*g*sin(q) + Fv*qd + Fc*atan(100*qd) + offset",
        "gravity_m_s2": g,
        "velocity": velocity.as_str(),
        "coulomb_sign_equivalent_nm": id.params.coulomb_sign_nm(),
        "at_bound": PARAM_NAMES.iter().zip(id.at_bound).filter(|(_, b)| *b != 0).map(|(n, _)| *n).collect::<Vec<_>>(),
        "standard_errors": KEYS.iter().zip(se).map(|(k, v)| (k.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "rms_residual_nm": id.quality.rms_residual_nm,
        "rms_residual_raw_nm": id.quality.rms_residual_raw_nm,
        "r_squared": id.quality.r_squared,
        "condition_number": id.quality.condition_number,
        "filters": {
            "velocity": match velocity {
                Velocity::Gradient => "gradient of the position (unfiltered)".to_string(),
                Velocity::Filtered => format!("gradient of the position, {}", butter(VELOCITY_FILTER)),
            },
            "acceleration": format!("{} of the measured velocity, its gradient, then {}", butter(VELOCITY_FILTER), butter(ACCELERATION_FILTER)),
            "torque": butter(TORQUE_FILTER),
        },
    });
    for (k, x) in KEYS.iter().zip(p) {
        v[*k] = json!(x);
    }
    v
}

/// Measured (raw and filtered) and predicted torque over time, and the residual.
fn plot(id: &Identification, t: &[f64], raw: &[f64], title: &str, out: &Path) -> Result<(), PlotError> {
    let filtered = &id.signals.torque_filtered_nm;
    let predicted = &id.signals.torque_predicted_nm;
    let residual: Vec<f64> = filtered.iter().zip(predicted).map(|(a, b)| a - b).collect();
    let root = backend(out, (1200, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing_err)?;
    let root = root.titled(&format!("system identification: {title}"), ("sans-serif", 22)).map_err(drawing_err)?;
    let (top, bottom) = root.split_vertically(520);
    let (t0, t1) = (t.first().copied().unwrap_or(0.0), t.last().copied().unwrap_or(1.0).max(1e-9));
    let span = |series: &[&[f64]]| {
        let (lo, hi) = series
            .iter()
            .flat_map(|s| s.iter())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
        let pad = ((hi - lo) * 0.05).max(1e-3);
        (lo - pad, hi + pad)
    };
    // the range of the fitted curves: the raw torque's spikes (±15 N·m on the reference's run) are cut
    let (f0, f1) = span(&[filtered, predicted]);
    let (y0, y1) = (f0 - 0.3 * (f1 - f0), f1 + 0.3 * (f1 - f0));
    let mut chart = ChartBuilder::on(&top)
        .margin(8)
        .x_label_area_size(22)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, y0..y1)
        .map_err(drawing_err)?;
    chart
        .configure_mesh()
        .y_desc("torque [N·m]")
        .label_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(drawing_err)?;
    let grey = RGBColor(170, 170, 170);
    let blue = RGBColor(31, 119, 180);
    let red = RGBColor(214, 39, 40);
    let pts = |v: &[f64]| t.iter().copied().zip(v.iter().copied()).collect::<Vec<_>>();
    for (series, colour, label, width) in [
        (raw, grey, "measured", 1),
        (filtered.as_slice(), blue, "measured, filtered (fitted)", 2),
        (predicted.as_slice(), red, "model", 2),
    ] {
        chart
            .draw_series(LineSeries::new(pts(series), colour.stroke_width(width)))
            .map_err(drawing_err)?
            .label(label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(drawing_err)?;
    let (r0, r1) = span(&[&residual]);
    let mut chart = ChartBuilder::on(&bottom)
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, r0..r1)
        .map_err(drawing_err)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc("residual [N·m]")
        .label_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(drawing_err)?;
    chart.draw_series(LineSeries::new(pts(&residual), blue.stroke_width(1))).map_err(drawing_err)?;
    root.present().map_err(drawing_err)
}
