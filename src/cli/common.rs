//! Arguments shared by subcommands: `--profile`, `--set`, and value parsers.

use super::CliError;
use crate::config::{Override, Profile};
use crate::plant::State;
use clap::Args;
use std::path::PathBuf;

/// `--profile FILE` and repeatable `--set section.key=VALUE`.
#[derive(Debug, Clone, Default, Args)]
pub struct ProfileArgs {
    /// Bench profile (TOML). Default: the built-in simulation profile (profiles/sim.toml).
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
    /// Override one profile field, validated like the file, e.g. --set pendulum.mass_kg=0.6755.
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
}

impl ProfileArgs {
    /// Load and validate the profile with its overrides.
    pub fn load(&self) -> Result<Profile, CliError> {
        let overrides =
            self.set.iter().map(|s| s.parse::<Override>()).collect::<Result<Vec<_>, _>>().map_err(CliError::input)?;
        Profile::load_or_builtin(self.profile.as_deref(), &overrides).map_err(CliError::input)
    }
}

/// `--record FILE.rrd`, `--rerun-connect ADDR`, `--csv FILE` and `--no-rrd-footer`, shared by
/// every command that records a session (run, script, console).
#[derive(Debug, Clone, Default, Args)]
pub struct RecordArgs {
    /// Write a Rerun recording.
    #[arg(long, value_name = "FILE.rrd")]
    pub record: Option<PathBuf>,
    /// Stream the recording live to a Rerun viewer (HOST:PORT or rerun+http://HOST:PORT/proxy).
    #[arg(long, value_name = "ADDR")]
    pub rerun_connect: Option<String>,
    /// Write every sample as CSV (reference `data_measured.csv` columns first; `-`: stdout).
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Leave out the .rrd footer (default for sessions over 600 s: its index grows in memory;
    /// add it later with `rerun rrd optimize`).
    #[arg(long)]
    pub no_rrd_footer: bool,
    /// Do not record a hardware session (by default it goes to the profile's
    /// `recording.directory`, as a timestamped .rrd and .csv).
    #[arg(long)]
    pub no_record: bool,
}

impl RecordArgs {
    /// Whether a recording goes to stdout (`--csv -`): the command's own lines then go to stderr.
    pub fn to_stdout(&self) -> bool {
        self.csv.as_deref().is_some_and(is_stdout)
    }

    /// These sinks, or — for a session that records by default (the can and virtual
    /// backends) with no sink given and no `--no-record` — a timestamped `.rrd` and `.csv` in
    /// the profile's `recording.directory` (created; a name taken gets `-2`, `-3`, …).
    pub fn or_default(
        &self,
        profile: &crate::config::Profile,
        by_default: bool,
        controller: &str,
    ) -> Result<Self, CliError> {
        let given = self.record.is_some() || self.csv.is_some() || self.rerun_connect.is_some();
        if !by_default || given || self.no_record {
            return Ok(self.clone());
        }
        let dir = &profile.recording.directory;
        std::fs::create_dir_all(dir).map_err(|e| {
            CliError::Input(format!("recording.directory {}: cannot create: {e} (or --no-record)", dir.display()))
        })?;
        let safe: String =
            controller.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
        let base = format!("{}-{safe}", crate::session::timestamp_utc());
        let taken = |s: &str| dir.join(format!("{s}.rrd")).exists() || dir.join(format!("{s}.csv")).exists();
        let stem = (1..)
            .map(|n| if n == 1 { base.clone() } else { format!("{base}-{n}") })
            .find(|s| !taken(s))
            .unwrap_or(base);
        Ok(Self {
            record: Some(dir.join(format!("{stem}.rrd"))),
            csv: Some(dir.join(format!("{stem}.csv"))),
            ..self.clone()
        })
    }

    /// The recorder's sinks for a session of at most `duration_s` (None: unbounded). The
    /// footer is left out of sessions that may run longer than `FOOTER_MAX_SESSION_S`.
    pub fn sinks(&self, duration_s: Option<f64>) -> crate::record::RecorderConfig {
        let long = duration_s.is_none_or(|d| d > crate::record::FOOTER_MAX_SESSION_S);
        crate::record::RecorderConfig {
            rrd: self.record.clone(),
            connect: self.rerun_connect.clone(),
            csv: self.csv.clone(),
            no_rrd_footer: self.no_rrd_footer || long,
        }
    }
}

/// Whether an output path means standard output (`-`).
pub fn is_stdout(path: &std::path::Path) -> bool {
    path.as_os_str() == "-"
}

/// Parse `THETA,OMEGA` (rad, rad/s).
pub fn parse_state(s: &str) -> Result<State, String> {
    let bad = || format!("'{s}' is not THETA,OMEGA (two finite numbers in rad and rad/s, e.g. 0,0 or 3.1,0)");
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let a: f64 = a.trim().parse().map_err(|_| bad())?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    crate::config::check::state_from(a, b).map_err(|why| format!("'{s}' {why}"))
}

/// Parse a positive, finite number of seconds.
pub fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 1e6 => Ok(v),
        _ => Err(format!("'{s}' is not a duration in seconds (accepted: 0 < x ≤ 1e6)")),
    }
}

/// Open the session's motor after its pre-flight (can and virtual backends; see
/// `crate::session::open_checked`): the checks are printed to stderr, a failure refuses with
/// exit 1 unless `override_failures`. The recording directory checked is the one the
/// session's files go to.
pub fn open_for_session(
    profile: &crate::config::Profile,
    backend: crate::config::MotorBackend,
    x0: Option<crate::plant::State>,
    controller: &str,
    rec: &RecordArgs,
    duration_s: f64,
    override_failures: bool,
) -> Result<crate::session::Cleared, CliError> {
    use crate::session::{PreflightInputs, PreflightRefusal, open_checked};
    let file = rec.record.as_ref().or(rec.csv.as_ref()).filter(|p| !is_stdout(p));
    let inputs = PreflightInputs {
        controller: (controller != "none").then(|| controller.to_string()),
        recording_dir: file.map(|f| {
            f.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new(".")).to_path_buf()
        }),
        duration_s,
    };
    match open_checked(profile, backend, x0, &inputs, override_failures) {
        Ok(c) => {
            if let Some(p) = &c.preflight {
                errln!("{}", p.table().trim_end());
                if c.overridden {
                    errln!("pre-flight failures OVERRIDDEN by --override-preflight (recorded)");
                }
            }
            Ok(c)
        }
        Err(PreflightRefusal::Failed(p)) => {
            errln!("{}", p.table().trim_end());
            Err(CliError::Failed(PreflightRefusal::Failed(p).to_string()))
        }
        Err(e) => Err(CliError::Failed(e.to_string())),
    }
}

/// The pre-flight and how the virtual motor was left, for JSON summaries and recordings.
pub fn preflight_json(c: Option<&crate::session::Preflight>, overridden: bool) -> serde_json::Value {
    match c {
        Some(p) => serde_json::json!({"checks": p.checks, "pass": p.pass, "overridden": overridden}),
        None => serde_json::Value::Null,
    }
}

/// On a terminal, ask the operator to confirm driving the real motor of `profile` (anything
/// but `yes` refuses); off a terminal, `--hardware` alone is the confirmation.
pub fn confirm_hardware(profile: &crate::config::Profile) -> Result<(), CliError> {
    use std::io::{BufRead, IsTerminal, Write};
    if !(std::io::stdin().is_terminal() && std::io::stderr().is_terminal()) {
        return Ok(());
    }
    let mut err = std::io::stderr();
    let _ = write!(
        err,
        "About to drive the REAL motor ({} id {} on {}, profile '{}'). Clear the swing radius. Type yes to continue: ",
        profile.motor.model, profile.motor.can_id, profile.motor.interface, profile.name
    );
    let _ = err.flush();
    let mut line = String::new();
    let _ = std::io::stdin().lock().read_line(&mut line);
    if line.trim() == "yes" { Ok(()) } else { Err(CliError::Input("not confirmed: nothing was armed".into())) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hardware_session_is_recorded_by_default() {
        let dir = tempfile::tempdir().unwrap();
        let set = format!("recording.directory={:?}", dir.path().join("rec").display().to_string());
        let profile = crate::config::Profile::builtin_sim(&[set.parse().unwrap()]).unwrap();
        let none = RecordArgs::default();
        let rec = none.or_default(&profile, true, "energy-shaping-lqr").unwrap();
        let (rrd, csv) = (rec.record.unwrap(), rec.csv.unwrap());
        assert!(rrd.starts_with(dir.path().join("rec")) && rrd.extension().is_some_and(|x| x == "rrd"), "{rrd:?}");
        assert!(csv.to_string_lossy().ends_with("-energy-shaping-lqr.csv"), "{csv:?}");
        assert!(dir.path().join("rec").is_dir(), "the directory is created");
        assert_eq!(none.or_default(&profile, false, "x").unwrap().record, None, "sim sessions: only when asked");
        let opted_out = RecordArgs { no_record: true, ..RecordArgs::default() };
        assert_eq!(opted_out.or_default(&profile, true, "x").unwrap().csv, None);
        let given = RecordArgs { csv: Some("mine.csv".into()), ..RecordArgs::default() };
        let r = given.or_default(&profile, true, "x").unwrap();
        assert_eq!((r.csv.as_deref(), r.record.as_deref()), (Some(std::path::Path::new("mine.csv")), None));
    }

    #[test]
    fn parses_states_and_durations() {
        assert_eq!(parse_state("0.5, -1"), Ok(State::new(0.5, -1.0)));
        assert!(parse_state("1").unwrap_err().contains("THETA,OMEGA"));
        assert!(parse_state("nan,0").is_err());
        assert!(parse_state("1e9,0").unwrap_err().contains("accepted"));
        assert_eq!(parse_seconds("10"), Ok(10.0));
        assert!(parse_seconds("-1").is_err());
        assert!(parse_seconds("0").is_err());
    }
}
