//! `pendulum train sac|ddpg [PRESET]`: train a learned swing-up policy on the reference's gym
//! environment (`src/rl/`, `docs/training.md`) and write its checkpoints and learning curve.
//!
//! The output directory gets `curves.csv` (a row per evaluation, written as it goes),
//! `latest.safetensors` (each evaluation's policy), `best.safetensors` (the best evaluation's,
//! or the one that passed the validation criterion), `final.safetensors` and `run.toml` (the
//! preset text, the command, the outcome). Ctrl-C stops the run and keeps what was written.

use super::CliError;
use crate::controllers::policy_file::{self, Algorithm};
use crate::rl::run::{CURVE_HEADER, train_sac};
use crate::rl::settings::TrainSettings;
use clap::{Args, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Learner {
    /// Soft actor-critic (stable-baselines3's, the reference's).
    Sac,
    /// Deep deterministic policy gradient (the reference's Keras trainer).
    Ddpg,
}

/// Arguments of `pendulum train`.
#[derive(Debug, Clone, Args)]
pub struct TrainArgs {
    /// The learner.
    #[arg(value_enum)]
    pub learner: Learner,
    /// A training preset: a name in `planners/train/` or a path [default: the learner's
    /// reference example, `sac-reference` or `ddpg-reference`].
    pub preset: Option<String>,
    /// Environment steps in all (overrides the preset's `run.steps`).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Seed (overrides the preset's `run.seed`).
    #[arg(long)]
    pub seed: Option<u32>,
    /// Output directory (created; files in it are replaced).
    #[arg(long, default_value = "train-out")]
    pub out: PathBuf,
    /// Also stream the learning curves to a Rerun recording (`.rrd`), one point per evaluation
    /// on the timeline `step`.
    #[arg(long, value_name = "FILE.rrd")]
    pub record: Option<PathBuf>,
}

/// The learning curve as Rerun scalars (`train/return`, `eval/return`, `eval/goal_fraction`,
/// `loss/critic`, `loss/actor`, `sac/alpha`), on the timeline `step`.
struct CurveStream(rerun::RecordingStream);

impl CurveStream {
    fn open(path: &Path) -> Result<Self, CliError> {
        rerun::RecordingStreamBuilder::new("pendulum-train")
            .save(path)
            .map(Self)
            .map_err(|e| CliError::Input(format!("--record {}: {e}", path.display())))
    }

    fn log(&self, row: &crate::rl::run::CurveRow) -> Result<(), String> {
        self.0.set_time_sequence("step", row.step as i64);
        let values = [
            ("train/return", row.train_return),
            ("eval/return", row.eval.mean_return),
            ("eval/goal_fraction", row.eval.goal_fraction),
            ("loss/critic", f64::from(row.stats.critic_loss)),
            ("loss/actor", f64::from(row.stats.actor_loss)),
            ("sac/alpha", f64::from(row.stats.alpha)),
        ];
        // α is SAC's; a DDPG row carries 0 there
        for (path, v) in values.into_iter().filter(|(p, v)| v.is_finite() && !(*p == "sac/alpha" && *v == 0.0)) {
            self.0.log(path, &rerun::Scalars::single(v)).map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

/// A path as given, or a name in `planners/train/` (the working directory's, the user's, then
/// the bundled ones).
fn preset_path(name: &str) -> PathBuf {
    if name.contains('/') || name.ends_with(".toml") {
        PathBuf::from(name)
    } else {
        crate::bundle::find("planners/train", name, "toml")
            .unwrap_or_else(|| PathBuf::from(format!("planners/train/{name}.toml")))
    }
}

/// Run `pendulum train`.
pub fn run(a: &TrainArgs) -> Result<ExitCode, CliError> {
    let default = match a.learner {
        Learner::Sac => "sac-reference",
        Learner::Ddpg => "ddpg-reference",
    };
    let path = preset_path(a.preset.as_deref().unwrap_or(default));
    let text = crate::config::SourceText::read(&path).map_err(CliError::input)?;
    let mut s = TrainSettings::from_source(&text).map_err(CliError::input)?;
    let want = match a.learner {
        Learner::Sac => Algorithm::Sac,
        Learner::Ddpg => Algorithm::Ddpg,
    };
    if s.algorithm != want {
        return Err(CliError::Input(
            format!(
                "{}: algorithm = {:?} does not match `pendulum train {:?}`",
                path.display(),
                s.algorithm,
                a.learner
            )
            .to_lowercase(),
        ));
    }
    if let Some(n) = a.steps {
        if n == 0 {
            return Err(CliError::Input("--steps 0: at least one step (accepted: 1 ≤ N)".into()));
        }
        s.steps = n;
    }
    if let Some(seed) = a.seed {
        s.seed = seed;
    }
    std::fs::create_dir_all(&a.out).map_err(|e| CliError::Input(format!("--out {}: {e}", a.out.display())))?;
    let stream = a.record.as_deref().map(CurveStream::open).transpose()?;
    let curves_path = a.out.join("curves.csv");
    let mut curves =
        std::fs::File::create(&curves_path).map_err(|e| CliError::Input(format!("{}: {e}", curves_path.display())))?;
    writeln!(curves, "{CURVE_HEADER}").map_err(|e| CliError::failed(format!("{}: {e}", curves_path.display())))?;
    // the command as a user types it (argv[0] is wherever the binary happens to be)
    let command = std::iter::once("pendulum".to_string()).chain(std::env::args().skip(1)).collect::<Vec<_>>().join(" ");
    let provenance = |step: usize| {
        vec![
            ("command", command.clone()),
            ("preset", path.display().to_string()),
            ("seed", s.seed.to_string()),
            ("step", step.to_string()),
            ("made_by", format!("pendulum {}", env!("CARGO_PKG_VERSION"))),
        ]
    };
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop)).map_err(CliError::failed)?;
    }
    let bar = indicatif::ProgressBar::with_draw_target(Some(s.steps as u64), indicatif::ProgressDrawTarget::stderr());
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:25}] {pos}/{len} steps {per_sec} {elapsed}/{eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("#-"),
    );
    let algo = s.algorithm;
    let mut write_err: Option<String> = None;
    let last_eval = std::cell::RefCell::new(String::from("eval —"));
    let t0 = std::time::Instant::now();
    // each evaluation: the curve's row, the Rerun stream, the latest policy, a line on stderr
    let mut on_row = |row: &crate::rl::run::CurveRow, policy: &crate::controllers::mlp::Mlp| {
        if let Err(e) = writeln!(curves, "{}", row.csv()) {
            write_err.get_or_insert(format!("{}: {e}", curves_path.display()));
        }
        if let Some(Err(e)) = stream.as_ref().map(|s| s.log(row)) {
            write_err.get_or_insert(format!("--record: {e}"));
        }
        let latest = a.out.join("latest.safetensors");
        if let Err(e) = policy_file::save_checkpoint(&latest, policy, algo, &provenance(row.step)) {
            write_err.get_or_insert(e.to_string());
        }
        *last_eval.borrow_mut() = format!(
            "eval {:.1} goal {:.0}%{}",
            row.eval.mean_return,
            100.0 * row.eval.goal_fraction,
            if row.eval.passed { " PASSED" } else { "" }
        );
        let alpha = if algo == Algorithm::Sac { format!("  α {:.3}", row.stats.alpha) } else { String::new() };
        eprintln!(
            "step {:>8}  episodes {:>5}  return {:>9.2}  {}  critic {:.3e}{alpha}  {:.0} steps/s  {:.0} updates/s",
            row.step,
            row.episodes,
            row.train_return,
            last_eval.borrow(),
            row.stats.critic_loss,
            row.steps_per_s,
            row.updates_per_s
        );
        bar.set_position(row.step as u64);
    };
    let stopped_by_signal = || stop.load(Ordering::Relaxed);
    let outcome = match algo {
        Algorithm::Sac => train_sac(
            &s,
            &mut on_row,
            &mut |step, episodes, ret| {
                if step % 100 == 0 {
                    bar.set_position(step as u64);
                    bar.set_message(format!("sac ep {episodes} return {ret:.1} | {}", last_eval.borrow()));
                }
            },
            &stopped_by_signal,
        ),
        Algorithm::Ddpg => crate::rl::ddpg::train_ddpg(&s, &mut on_row, &stopped_by_signal),
    };
    bar.finish_and_clear();
    if let Some(s) = &stream {
        let _ = s.0.flush_blocking();
    }
    if let Some(e) = write_err {
        return Err(CliError::Failed(format!("writing the run's files: {e}")));
    }
    let (o, stopped) = match outcome {
        Ok(o) => (o, false),
        // Ctrl-C/SIGTERM: what was learned so far is written all the same, and the record says so
        Err(crate::rl::run::TrainError::Stopped(o)) => (*o, true),
        Err(e) => {
            eprintln!("{e}; the last evaluation's policy is in {}", a.out.join("latest.safetensors").display());
            return Ok(ExitCode::from(1));
        }
    };
    let save = |name: &str, m: &crate::controllers::mlp::Mlp, step: usize| {
        policy_file::save_checkpoint(&a.out.join(name), m, algo, &provenance(step)).map_err(CliError::failed)
    };
    save("best.safetensors", &o.best, o.best_step)?;
    save("final.safetensors", &o.last, o.steps)?;
    let wall = t0.elapsed().as_secs_f64();
    let summary = format!(
        "# pendulum train: the run's record\ncommand = {command:?}\npreset = {:?}\nseed = {}\nsteps = {}\nstopped_by_signal = {stopped}\nwall_s = {wall:.1}\nbest_step = {}\npassed_at = {}\n\n# the preset as read\n{}",
        path.display().to_string(),
        s.seed,
        o.steps,
        o.best_step,
        o.passed_at.map_or("\"never\"".into(), |p| p.to_string()),
        text.text.lines().map(|l| format!("# {l}")).collect::<Vec<_>>().join("\n")
    );
    write_file(&a.out.join("run.toml"), &summary)?;
    if stopped {
        eprintln!(
            "stopped at step {}: best ({}), final and run.toml written to {}",
            o.steps,
            o.best_step,
            a.out.display()
        );
        return Ok(ExitCode::from(1));
    }
    println!(
        "trained {} steps in {wall:.1} s; validation {}; best evaluation at step {} → {}",
        o.steps,
        o.passed_at.map_or("not passed".into(), |p| format!("passed at step {p}")),
        o.best_step,
        a.out.join("best.safetensors").display()
    );
    Ok(ExitCode::SUCCESS)
}

fn write_file(p: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(p, text).map_err(|e| CliError::Failed(format!("{}: {e}", p.display())))
}
