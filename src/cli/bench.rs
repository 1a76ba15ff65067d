//! `pendulum bench PRESET...`: the reference benchmark's eight criteria for each preset.
//!
//! Definitions, RNG order and the strict `_stay` variants: [`crate::analysis::benchmark`].
//! The plant is the profile's `[pendulum]` (default: the built-in sim profile, i.e. the reference
//! benchmark example's m 0.57288, l 0.5, b 0.10, F_c 0, τmax 2.5). Results go to stdout as a table
//! and, on request, to a TOML (`--out`) and a JSON (`--json`) file with the reference's keys,
//! and to Markdown (`--markdown`: the deterministic criteria only, optionally beside stored
//! results given with `--compare`; `docs/benchmarks.md` embeds this output). With any of them
//! `-` (stdout), the table goes to stderr.

use super::CliError;
use super::common::{ProfileArgs, is_stdout, parse_seconds};
use super::paths::{Files, write_atomic, write_json_atomic};
use crate::analysis::benchmark::ControllerFactory;
use crate::analysis::progress::Progress;
use crate::analysis::report::{BenchReport, Compared, read_results, to_json, to_markdown, to_toml};
use crate::analysis::{BenchConfig, BenchResult, run_benchmark};
use crate::config::Profile;
use crate::controllers::build::{build_from_preset, resolve_preset};
use crate::controllers::preset::Preset;
use crate::controllers::{Controller, ZeroTorque};
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `pendulum bench`.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Controller presets: names (file stems in controllers/), paths, or `none`.
    #[arg(required = true, value_name = "PRESET")]
    pub presets: Vec<String>,
    /// Profile and overrides (the simulated plant and the controllers' model).
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Time step, s.
    #[arg(long, default_value = "0.01", value_parser = parse_seconds, allow_hyphen_values = true)]
    pub dt: f64,
    /// Duration of a run, s (the torque-limit check runs 10× as long).
    #[arg(long, default_value = "10", value_parser = parse_seconds, allow_hyphen_values = true)]
    pub max_time: f64,
    /// Runs per check (the reference's published table used 100).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub iterations: u32,
    /// Seed of the random numbers (as numpy's `np.random.seed`).
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Skip the strict `_stay` variants; runs then stop at the first touch like the reference.
    #[arg(long)]
    pub no_stay: bool,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub threads: Option<u32>,
    /// Write the results as TOML.
    #[arg(long, value_name = "FILE.toml")]
    pub out: Option<PathBuf>,
    /// Write the results as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write the deterministic criteria as Markdown tables (no `frequency`; `-` = stdout).
    #[arg(long, value_name = "FILE.md")]
    pub markdown: Option<PathBuf>,
    /// A stored result for the Markdown: `PRESET=FILE` sets it beside that preset's row,
    /// `FILE` adds it as a row of its own (our .toml/.json or a reference benchmark.yml).
    #[arg(long, value_name = "[PRESET=]FILE", requires = "markdown")]
    pub compare: Vec<String>,
}

/// `--compare [PRESET=]FILE`: `PRESET=` only when the part before `=` is not a path.
fn parse_compare(arg: &str) -> (Option<&str>, &Path) {
    match arg.split_once('=') {
        Some((preset, file)) if !preset.is_empty() && !preset.contains('/') => (Some(preset), Path::new(file)),
        _ => (None, Path::new(arg)),
    }
}

fn load_compared(args: &[String], presets: &[String]) -> Result<Vec<Compared>, CliError> {
    let mut out = Vec::new();
    for arg in args {
        let (preset, file) = parse_compare(arg);
        if let Some(p) = preset
            && !presets.iter().any(|n| n == p)
        {
            return Err(CliError::Input(format!(
                "--compare {arg}: '{p}' is not one of the presets benchmarked (accepted: PRESET=FILE with PRESET \
                 among {}, or FILE alone)",
                presets.join(", ")
            )));
        }
        let stored = read_results(file).map_err(|e| CliError::Input(format!("--compare {arg}: {e}")))?;
        out.extend(stored.into_iter().map(|m| Compared { preset: preset.map(str::to_string), stored: m }));
    }
    Ok(out)
}

/// A display name and a factory of fresh controllers for one preset argument.
pub struct PresetFactory {
    /// Name used in tables and files (the argument, or the file stem of a path).
    pub name: String,
    /// Builds a controller with the goal set.
    pub make: Box<ControllerFactory<'static>>,
}

/// Resolve, load and test-build a preset (`none` = zero torque); errors are bad input.
pub fn preset_factory(arg: &str, profile: &Profile) -> Result<PresetFactory, CliError> {
    if arg == "none" {
        let make = || -> Result<Box<dyn Controller>, String> { Ok(Box::new(ZeroTorque)) };
        return Ok(PresetFactory { name: "none".into(), make: Box::new(make) });
    }
    let path = resolve_preset(arg, None).map_err(CliError::input)?;
    let preset = Preset::load(&path).map_err(CliError::input)?;
    let (model, limit) = (profile.pendulum, profile.torque_limit);
    build_from_preset(&preset, &model, limit, 0).map_err(CliError::input)?;
    let name = if arg.contains('/') || arg.ends_with(".toml") { stem(&path) } else { arg.to_string() };
    let make = move || build_from_preset(&preset, &model, limit, 0).map_err(|e| e.to_string());
    Ok(PresetFactory { name, make: Box::new(make) })
}

fn stem(p: &Path) -> String {
    p.file_stem().map_or_else(|| p.display().to_string(), |s| s.to_string_lossy().into_owned())
}

/// Run `pendulum bench`.
pub fn run(a: &BenchArgs) -> Result<ExitCode, CliError> {
    let files = a.presets.iter().fold(Files::new().profile(&a.profile), |f, p| f.controller("PRESET", p));
    let files = a.compare.iter().fold(files, |f, c| f.input("--compare", Some(parse_compare(c).1)));
    let outputs = [("--out", &a.out), ("--json", &a.json), ("--markdown", &a.markdown)];
    outputs.iter().fold(files, |f, (l, p)| f.output(l, p.as_deref())).check()?;
    let to_stderr = outputs.iter().any(|(_, p)| p.as_deref().is_some_and(is_stdout));
    let profile = a.profile.load()?;
    let factories = a.presets.iter().map(|p| preset_factory(p, &profile)).collect::<Result<Vec<_>, _>>()?;
    let names: Vec<String> = factories.iter().map(|f| f.name.clone()).collect();
    let compared = load_compared(&a.compare, &names)?;
    let cfg = BenchConfig {
        plant: profile.reference_plant(),
        dt_s: a.dt,
        max_time_s: a.max_time,
        iterations: a.iterations as usize,
        seed: a.seed,
        stay: !a.no_stay,
        speed: true,
    };
    cfg.validate().map_err(CliError::input)?;
    let results = with_threads(a.threads, || bench_all(&cfg, &factories, to_stderr))??;
    let report = BenchReport { profile: profile.name.clone(), profile_hash: profile.hash(), config: cfg, results };
    if let Some(path) = &a.out {
        write_atomic(path, to_toml(&report).as_bytes())?;
    }
    if let Some(path) = &a.json {
        write_json_atomic(path, &to_json(&report))?;
    }
    if let Some(path) = &a.markdown {
        write_atomic(path, to_markdown(&report, &compared).as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Run `f` on a rayon pool of `threads` workers (default: the global pool).
pub fn with_threads<R: Send>(threads: Option<u32>, f: impl FnOnce() -> R + Send) -> Result<R, CliError> {
    match threads {
        None => Ok(f()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n as usize).build().map_err(CliError::failed)?;
            Ok(pool.install(f))
        }
    }
}

fn bench_all(
    cfg: &BenchConfig,
    factories: &[PresetFactory],
    to_stderr: bool,
) -> Result<Vec<(String, BenchResult)>, CliError> {
    let line = |s: String| if to_stderr { errln!("{s}") } else { outln!("{s}") };
    header(cfg.stay).into_iter().for_each(line);
    let mut out = Vec::with_capacity(factories.len());
    let start = Instant::now();
    for f in factories {
        let t0 = Instant::now();
        let progress = Progress::shown(&format!("bench {:<20}", f.name), cfg.total_runs());
        let r = run_benchmark(cfg, f.make.as_ref(), &progress);
        progress.finish();
        let r = r.map_err(CliError::failed)?;
        line(row(&f.name, &r, t0.elapsed().as_secs_f64()));
        out.push((f.name.clone(), r));
    }
    errln!(
        "{} preset(s), {} iterations each, in {:.3} s",
        factories.len(),
        cfg.iterations,
        start.elapsed().as_secs_f64()
    );
    Ok(out)
}

/// The live table's header and separator (one `---|` per column).
fn header(stay: bool) -> [String; 2] {
    let mut cols = vec![
        "preset",
        "frequency [Hz]",
        "swing-up [s]",
        "energy [J]",
        "smoothness [N·m]",
        "consistency",
        "robustness",
        "sensitivity",
        "torque limits",
        "min τ [N·m]",
    ];
    if stay {
        cols.extend(["swing-up stay [s]", "cons./rob./sens. stay", "min τ stay"]);
    }
    cols.push("wall [s]");
    [format!("| {} |", cols.join(" | ")), format!("|{}", "---|".repeat(cols.len()))]
}

fn row(name: &str, r: &BenchResult, wall_s: f64) -> String {
    let stay = r.stay.map_or(String::new(), |s| {
        format!(
            " | {:.4} | {}/{}/{} | {}",
            s.swingup_time_stay,
            s.consistency_stay,
            s.robustness_stay,
            s.sensitivity_stay,
            s.min_successful_torque_stay
        )
    });
    format!(
        "| {name} | {:.0} | {:.4} | {:.6} | {:.6} | {} | {} | {} | {} | {}{stay} | {wall_s:.3} |",
        r.frequency,
        r.swingup_time,
        r.energy,
        r.smoothness,
        r.consistency,
        r.robustness,
        r.sensitivity,
        r.reduced_torque_limit,
        r.min_successful_torque
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_separator_has_one_cell_per_header() {
        for stay in [false, true] {
            let [h, sep] = header(stay);
            assert_eq!(h.matches(" | ").count() + 1, sep.matches("---|").count(), "{h}\n{sep}");
        }
    }

    #[test]
    fn compare_arguments() {
        assert_eq!(parse_compare("tvlqr=a/b.yml"), (Some("tvlqr"), Path::new("a/b.yml")));
        assert_eq!(parse_compare("a/b.yml"), (None, Path::new("a/b.yml")));
        assert_eq!(parse_compare("dir/x=y.yml"), (None, Path::new("dir/x=y.yml")));
    }
}
