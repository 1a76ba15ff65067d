//! `pendulum plot run|policy|bench`: PNG plots of a run, a controller's policy, benchmark results.
//!
//! * `plot run FILE.csv` — position, velocity, torque over time (desired dashed when present).
//! * `plot policy PRESET` — torque heatmap over θ ∈ [−π, π] × θ̇ ∈ [−8, 8] rad/s.
//! * `plot bench FILE...` — bar charts of the criteria from `pendulum bench` TOML/JSON files or
//!   the reference's `benchmark.yml` files.
//! * `plot curves FILE.csv` — the learning curves of a `pendulum train` run.

use super::CliError;
use super::bench::preset_factory;
use super::common::ProfileArgs;
use super::paths::Files;
use crate::analysis::plot::PlotError;
use crate::analysis::plot::bench::{BarEntry, plot_bench};
use crate::analysis::plot::policy::{plot_policy, policy_grid};
use crate::analysis::plot::run::{load_run, plot_run};
use crate::analysis::report::read_results;
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `pendulum plot`.
#[derive(Debug, Clone, Args)]
pub struct PlotArgs {
    /// What to plot.
    #[command(subcommand)]
    pub what: PlotKind,
}

/// The plots.
#[derive(Debug, Clone, Subcommand)]
pub enum PlotKind {
    /// Time series of a run CSV (ours, a trajectory, or the reference's data_measured.csv).
    Run {
        /// The CSV file.
        file: PathBuf,
        /// Output PNG (default: the CSV's path with .png).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Title (default: the CSV's path).
        #[arg(long)]
        title: Option<String>,
    },
    /// A controller's torque over the state space.
    Policy {
        /// Preset name or path (or `none`).
        preset: String,
        /// Profile and overrides (the controller's model).
        #[command(flatten)]
        profile: ProfileArgs,
        /// Grid cells per axis.
        #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(2..=2000))]
        resolution: u32,
        /// Velocity range ±V, rad/s.
        #[arg(long, default_value = "8", value_parser = parse_velocity)]
        vel_max: f64,
        /// Output PNG (default: policy_PRESET.png).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Learning curves of a training run (`curves.csv` from `pendulum train`).
    Curves {
        /// The curves CSV.
        file: PathBuf,
        /// Output PNG (default: the CSV's path with .png).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Title (default: the CSV's path).
        #[arg(long)]
        title: Option<String>,
    },
    /// Bar charts of benchmark results (TOML/JSON from `pendulum bench`, or benchmark.yml).
    Bench {
        /// Result files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output PNG.
        #[arg(long, default_value = "benchmarks.png")]
        out: PathBuf,
    },
}

fn parse_velocity(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 1000.0 => Ok(v),
        _ => Err(format!("'{s}' is not a velocity range (accepted: 0 < x ≤ 1000 rad/s)")),
    }
}

fn plot_err(e: PlotError) -> CliError {
    match e {
        PlotError::Input(m) => CliError::Input(m),
        PlotError::Drawing(m) => CliError::Failed(m),
    }
}

/// Run `pendulum plot`.
pub fn run(a: &PlotArgs) -> Result<ExitCode, CliError> {
    let out = match &a.what {
        PlotKind::Run { file, out, title } => {
            Files::new().input("FILE", Some(file)).output("--out", out.as_deref()).check()?;
            let series = load_run(file).map_err(plot_err)?;
            let out = out.clone().unwrap_or_else(|| file.with_extension("png"));
            let title = title.clone().unwrap_or_else(|| file.display().to_string());
            plot_run(&series, &title, &out).map_err(plot_err)?;
            out
        }
        PlotKind::Curves { file, out, title } => {
            Files::new().input("FILE", Some(file)).output("--out", out.as_deref()).check()?;
            let curves = crate::analysis::plot::curves::load_curves(file).map_err(plot_err)?;
            let out = out.clone().unwrap_or_else(|| file.with_extension("png"));
            let title = title.clone().unwrap_or_else(|| format!("learning curves: {}", file.display()));
            crate::analysis::plot::curves::plot_curves(&curves, &title, &out).map_err(plot_err)?;
            out
        }
        PlotKind::Policy { preset, profile, resolution, vel_max, out } => {
            Files::new().profile(profile).controller("PRESET", preset).output("--out", out.as_deref()).check()?;
            let profile = profile.load()?;
            let f = preset_factory(preset, &profile)?;
            let mut c = (f.make)().map_err(CliError::failed)?;
            let n = *resolution as usize;
            let grid = policy_grid(c.as_mut(), n, n, *vel_max);
            let out = out.clone().unwrap_or_else(|| PathBuf::from(format!("policy_{}.png", f.name)));
            let title = format!("policy of '{}' (τmax {} N·m, t = 0)", f.name, profile.torque_limit.nm());
            plot_policy(&grid, profile.torque_limit.nm(), &title, &out).map_err(plot_err)?;
            out
        }
        PlotKind::Bench { files, out } => {
            files.iter().fold(Files::new(), |f, p| f.input("FILE", Some(p))).output("--out", Some(out)).check()?;
            let (entries, sources) = bench_entries(files)?;
            plot_bench(&entries, &sources, out).map_err(plot_err)?;
            out.clone()
        }
    };
    outln!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// Read all files; YAML files (one controller each) share one legend entry per directory parent.
fn bench_entries(files: &[PathBuf]) -> Result<(Vec<BarEntry>, Vec<String>), CliError> {
    let mut sources: Vec<String> = Vec::new();
    let mut entries = Vec::new();
    for f in files {
        let is_yaml = f.extension().is_some_and(|e| e == "yml" || e == "yaml");
        let source = if is_yaml {
            let grand = f.parent().and_then(Path::parent).unwrap_or(Path::new("."));
            format!("reference benchmark.yml ({})", grand.display())
        } else {
            f.display().to_string()
        };
        let idx = sources.iter().position(|s| *s == source).unwrap_or_else(|| {
            sources.push(source);
            sources.len() - 1
        });
        for m in read_results(f).map_err(CliError::Input)? {
            entries.push(BarEntry { label: m.name.clone(), source: idx, metrics: m });
        }
    }
    Ok((entries, sources))
}
