//! `pendulum leaderboard [PRESET...]`: the reference's simulation and robustness leaderboards.
//!
//! Definitions: [`crate::analysis::leaderboard`]. Default presets: the reference leaderboard's
//! entries as shipped presets (`controllers/leaderboard-*.toml`, each with its entry's own
//! controller torque limit), so the table can be set beside the reference's; `--all` ranks
//! every shipped preset. Default plant: the built-in sim profile with the leaderboard's
//! `sim_parameters.py` changes (F_c 0.093 N·m, τmax 2.0 N·m); `--profile` replaces it, `--set`
//! adjusts either.
//! Writes `simulation_leaderboard.{md,csv}`, `robustness_leaderboard.{md,csv}` and each run as
//! `data/<preset>/sim_swingup.csv` under `--out-dir`, and prints the Markdown tables;
//! `--markdown FILE` (`-` = stdout, then nothing else goes there) writes both tables as one
//! Markdown text, the form `docs/benchmarks.md` embeds.
//!
//! A leaderboard preset that is only a part of another (the TVLQR inside
//! `leaderboard-ilqr-tvlqr-lqr`: a `first`/`second` of a `combined` leaderboard preset) is not
//! an entry of the default set.

use super::CliError;
use super::bench::{preset_factory, with_threads};
use super::common::ProfileArgs;
use crate::analysis::leaderboard::{RobustEntry, RunData, SimEntry, robustness_tables, sim_metrics, simulation_tables};
use crate::analysis::progress::Progress;
use crate::analysis::{BenchConfig, run_benchmark};
use crate::config::{Override, Profile};
use crate::controllers::build::{list_presets, resolve_preset};
use crate::controllers::preset::{Kind, Preset, PresetSpec};
use crate::plant::{Scheme, State};
use crate::sim::{NoHooks, SimSpec, simulate};
use crate::traj::{Trajectory, write_csv};
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The leaderboard's plant changes to the built-in profile (`leaderboard/simulation/sim_parameters.py`).
pub const LEADERBOARD_OVERRIDES: [&str; 2] = ["pendulum.coulomb_nm=0.093", "pendulum.torque_limit_nm=2.0"];

/// Arguments of `pendulum leaderboard`.
#[derive(Debug, Clone, Args)]
pub struct LeaderboardArgs {
    /// Presets to rank (default: the reference leaderboard's entries, leaderboard-*).
    #[arg(value_name = "PRESET")]
    pub presets: Vec<String>,
    /// Rank every shipped preset instead of the reference leaderboard's entries.
    #[arg(long, conflicts_with = "presets")]
    pub all: bool,
    /// Profile and overrides (default: built-in sim profile with F_c 0.093, τmax 2.0).
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Runs per robustness check.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub iterations: u32,
    /// Seed of the robustness checks' random numbers.
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub threads: Option<u32>,
    /// Output directory.
    #[arg(long, default_value = "leaderboard")]
    pub out_dir: PathBuf,
    /// Also write both tables as one Markdown text (`-` = stdout).
    #[arg(long, value_name = "FILE.md")]
    pub markdown: Option<PathBuf>,
}

fn load_profile(a: &ProfileArgs) -> Result<Profile, CliError> {
    let mut overrides = Vec::new();
    if a.profile.is_none() {
        for o in LEADERBOARD_OVERRIDES {
            overrides.push(o.parse::<Override>().map_err(CliError::failed)?);
        }
    }
    for s in &a.set {
        overrides.push(s.parse::<Override>().map_err(CliError::input)?);
    }
    Profile::load_or_builtin(a.profile.as_deref(), &overrides).map_err(CliError::input)
}

/// The prefix of the presets that reproduce the reference leaderboard's entries.
pub const LEADERBOARD_PREFIX: &str = "leaderboard-";

fn preset_names(given: &[String], all: bool) -> Vec<String> {
    if !given.is_empty() {
        return given.to_vec();
    }
    let stem = |p: &Path| p.file_stem().map(|s| s.to_string_lossy().into_owned());
    let names: Vec<String> = list_presets().iter().filter_map(|p| stem(p)).collect();
    if all {
        // teleoperation needs an operator (and a device): not an entry of an automatic ranking
        let operated = |n: &String| {
            resolve_preset(n, None).ok().and_then(|p| Preset::load(&p).ok()).is_some_and(|p| p.kind == Kind::Gamepad)
        };
        let (skipped, names): (Vec<String>, Vec<String>) = names.into_iter().partition(operated);
        if !skipped.is_empty() {
            eprintln!("leaderboard --all: left out {} (operated by hand)", skipped.join(", "));
        }
        return names;
    }
    let entries: Vec<String> = names.into_iter().filter(|n| n.starts_with(LEADERBOARD_PREFIX)).collect();
    let mut parts = Vec::new();
    for name in &entries {
        let Ok(path) = resolve_preset(name, None) else { continue };
        if let Ok(Preset { spec: PresetSpec::Combined { first, second, .. }, .. }) = Preset::load(&path) {
            for sub in [first, second] {
                parts.extend(resolve_preset(&sub, path.parent()).ok().and_then(|p| stem(&p)));
            }
        }
    }
    entries.into_iter().filter(|n| !parts.contains(n)).collect()
}

fn description(name: &str) -> String {
    if name == "none" {
        return "zero torque".into();
    }
    resolve_preset(name, None).ok().and_then(|p| Preset::load(&p).ok()).map(|p| p.description).unwrap_or_default()
}

/// Run `pendulum leaderboard`.
pub fn run(a: &LeaderboardArgs) -> Result<ExitCode, CliError> {
    super::paths::Files::new().profile(&a.profile).output("--markdown", a.markdown.as_deref()).check()?;
    let profile = load_profile(&a.profile)?;
    let names = preset_names(&a.presets, a.all);
    let factories = names.iter().map(|n| preset_factory(n, &profile)).collect::<Result<Vec<_>, _>>()?;
    let cfg = BenchConfig {
        iterations: a.iterations as usize,
        seed: a.seed,
        stay: false,
        speed: false,
        ..BenchConfig::reference(profile.reference_plant())
    };
    std::fs::create_dir_all(&a.out_dir).map_err(|e| CliError::Failed(format!("{}: {e}", a.out_dir.display())))?;
    let mut sim = Vec::new();
    let mut robust = Vec::new();
    for f in &factories {
        let mut c = (f.make)().map_err(CliError::failed)?;
        let traj = swingup(&profile, c.as_mut())?;
        let dir = a.out_dir.join("data").join(&f.name);
        std::fs::create_dir_all(&dir).map_err(|e| CliError::Failed(format!("{}: {e}", dir.display())))?;
        write_csv(dir.join("sim_swingup.csv"), &traj).map_err(CliError::failed)?;
        let data = RunData {
            time_s: traj.time_s(),
            pos_rad: traj.pos_rad(),
            vel_rad_s: traj.vel_rad_s(),
            torque_nm: traj.torque_nm(),
        };
        sim.push(SimEntry { name: f.name.clone(), description: description(&f.name), metrics: sim_metrics(&data) });
        let progress = Progress::shown(&format!("leaderboard {:<20}", f.name), cfg.total_runs());
        let result = with_threads(a.threads, || run_benchmark(&cfg, f.make.as_ref(), &progress));
        progress.finish();
        let result = result?.map_err(CliError::failed)?;
        robust.push(RobustEntry { name: f.name.clone(), result });
    }
    let (sim_md, sim_csv) = simulation_tables(&sim);
    let (rob_md, rob_csv) = robustness_tables(&robust);
    write(&a.out_dir, "simulation_leaderboard.md", &sim_md)?;
    write(&a.out_dir, "simulation_leaderboard.csv", &sim_csv)?;
    write(&a.out_dir, "robustness_leaderboard.md", &rob_md)?;
    write(&a.out_dir, "robustness_leaderboard.csv", &rob_csv)?;
    if !a.markdown.as_deref().is_some_and(super::common::is_stdout) {
        outln!("## Simulation leaderboard\n\n{sim_md}\n## Robustness leaderboard\n\n{rob_md}");
    }
    if let Some(path) = &a.markdown {
        let md = format!("Simulation leaderboard:\n\n{sim_md}\nRobustness leaderboard:\n\n{rob_md}");
        super::paths::write_atomic(path, md.as_bytes())?;
    }
    errln!(
        "wrote {0}/simulation_leaderboard.{{md,csv}}, {0}/robustness_leaderboard.{{md,csv}} and each run as \
         {0}/data/<preset>/sim_swingup.csv ({1} presets)",
        a.out_dir.display(),
        factories.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// The leaderboard run: `int(tf/dt)` = 1000 steps of 0.01 s from [0, 0] (`simulate_and_animate`).
fn swingup(profile: &Profile, c: &mut dyn crate::controllers::Controller) -> Result<Trajectory, CliError> {
    let (dt, tf) = (0.01, 10.0);
    let steps = (tf / dt) as usize;
    let spec = SimSpec { t0_s: 0.0, tf_s: (steps as f64 - 0.5) * dt, dt_s: dt, integrator: Scheme::Rk4 };
    let r = simulate(&profile.reference_plant(), State::DOWN, &spec, c, &mut NoHooks).map_err(CliError::failed)?;
    super::sim::to_trajectory(&r)
}

fn write(dir: &Path, name: &str, text: &str) -> Result<(), CliError> {
    let p = dir.join(name);
    std::fs::write(&p, text).map_err(|e| CliError::Failed(format!("{}: cannot write: {e}", p.display())))
}
