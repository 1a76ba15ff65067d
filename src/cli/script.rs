//! `pendulum script FILE`: run a scenario headless and check its assertions.
//!
//! Exit code 0 iff every check holds, 1 if one fails (or the session cannot run), 2 for a
//! malformed scenario (the message names the file, line, column and field). `--junit` writes
//! one test case per check, `--json` the outcome, `--record`/`--csv` the recording.

use super::CliError;
use super::paths::{Files, write_atomic, write_json_atomic};
use crate::script::scenario::{Mode, ProfileRef, Scenario, Step};
use crate::script::{ScriptError, ScriptOptions, ScriptOutcome, junit::junit_xml, run_scenario};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

/// Arguments of `pendulum script`.
#[derive(Debug, Clone, Args)]
pub struct ScriptArgs {
    /// The scenario (TOML).
    pub file: PathBuf,
    /// Recording sinks.
    #[command(flatten)]
    pub rec: super::common::RecordArgs,
    /// Arm even if the pre-flight checks (can and virtual backends) fail; recorded.
    #[arg(long)]
    pub override_preflight: bool,
    /// Write the outcome as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write JUnit XML (one test case per check).
    #[arg(long, value_name = "FILE.xml")]
    pub junit: Option<PathBuf>,
    /// Drive the real motor of a profile whose backend is "can" (asks for a confirmation on
    /// a terminal). Without it such a profile is refused.
    #[arg(long)]
    pub hardware: bool,
    /// Use the simulated motor even if the profile's backend is "can".
    #[arg(long)]
    pub sim: bool,
}

/// Run `pendulum script`.
pub fn run(a: &ScriptArgs) -> Result<ExitCode, CliError> {
    let sc = Scenario::load(&a.file).map_err(CliError::input)?;
    scenario_files(a, &sc).check()?;
    let signal = Arc::new(AtomicUsize::new(0));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM, signal_hook::consts::SIGHUP] {
        signal_hook::flag::register_usize(sig, Arc::clone(&signal), sig as usize).map_err(CliError::failed)?;
    }
    let profile = crate::script::load_profile(&sc).map_err(|e| CliError::Input(e.to_string()))?;
    let backend = crate::session::choose_backend(&profile, a.hardware, a.sim).map_err(CliError::Input)?;
    if backend == crate::config::MotorBackend::Can {
        super::common::confirm_hardware(&profile)?;
    }
    // A can or virtual session is recorded unless asked not to (checked writable before anything runs).
    let rec = a.rec.or_default(&profile, backend != crate::config::MotorBackend::Sim, &sc.name)?;
    super::paths::Files::new().record(&rec).check()?;
    let opts = ScriptOptions {
        recorder: rec.sinks(Some(sc.max_duration_s)),
        hardware: a.hardware,
        sim: a.sim,
        signal: Some(signal),
        override_preflight: a.override_preflight,
    };
    let out = run_scenario(&sc, &opts).map_err(|e| match e {
        ScriptError::Input(m) => CliError::Input(m),
        ScriptError::Failed(m) => CliError::Failed(m),
    })?;
    print_outcome(&out);
    if let Some(p) = &a.junit {
        write_atomic(p, junit_xml(&out.name, &out.checks, out.wall_s).as_bytes())?;
    }
    if let Some(p) = &a.json {
        write_json_atomic(p, &outcome_json(&out))?;
    }
    Ok(if out.passed() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

/// The scenario, every file it reads (profile, controller, switched-to presets) and the
/// outputs, for the overlap check.
fn scenario_files(a: &ScriptArgs, sc: &Scenario) -> Files {
    let profile = match &sc.profile {
        ProfileRef::Path(p) => Some(p.as_path()),
        ProfileRef::Builtin => None,
    };
    let files = Files::new()
        .input("FILE (the scenario)", Some(&a.file))
        .input("the scenario's profile", profile)
        .controller("the scenario's controller", &sc.controller);
    let files = sc.steps.iter().fold(files, |f, st| match st {
        Step::Switch(name) => f.controller("the scenario's switch step", name),
        _ => f,
    });
    files.output("--json", a.json.as_deref()).output("--junit", a.junit.as_deref()).record(&a.rec)
}

fn print_outcome(out: &ScriptOutcome) {
    let mode = if out.mode == Mode::Fast { "fast" } else { "paced" };
    outln!(
        "scenario '{}' ({mode}, profile '{}' {}): {} samples, {:.2} s session time in {:.2} s",
        out.name,
        out.profile.0,
        out.profile.1,
        out.recording.samples,
        out.report.last.time_s,
        out.wall_s
    );
    for c in &out.checks {
        outln!("  {} {}: {}", if c.passed { "PASS" } else { "FAIL" }, c.name, c.message);
    }
    let failed = out.checks.iter().filter(|c| !c.passed).count();
    outln!("{} of {} checks passed", out.checks.len() - failed, out.checks.len());
}

fn outcome_json(out: &ScriptOutcome) -> serde_json::Value {
    let r = &out.report;
    json!({
        "scenario": out.name,
        "mode": if out.mode == Mode::Fast { "fast" } else { "paced" },
        "passed": out.passed(),
        "checks": out.checks,
        "profile": out.profile.0,
        "profile_hash": out.profile.1,
        "final_state": [r.last.pos_rad, r.last.vel_rad_s],
        "session_state": r.state.as_str(),
        "fault": r.fault.map(|f| f.as_str()),
        "events": r.events,
        "recording": out.recording,
        "loop": r.stats,
        "wall_s": out.wall_s,
        "preflight": super::common::preflight_json(out.preflight.as_ref().map(|p| &p.0), out.preflight.as_ref().is_some_and(|p| p.1)),
        "software": format!("{} ({})", env!("CARGO_PKG_VERSION"), env!("PENDULUM_GIT_COMMIT")),
    })
}
