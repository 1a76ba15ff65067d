//! `pendulum controllers`: list the presets with kind, source and description, and check that
//! each builds against the profile (a bad preset is reported with file, line and field).
//! Presets come from `./controllers/`, then the user's configuration directory, then the ones
//! bundled in the binary; a name found twice uses the first and says what it shadows.

use super::CliError;
use super::common::ProfileArgs;
use crate::controllers::build::build_from_preset;
use crate::controllers::preset::{Kind, Preset};
use clap::Args;
use std::process::ExitCode;

/// Arguments of `pendulum controllers`.
#[derive(Debug, Clone, Args)]
pub struct ControllersArgs {
    /// Profile and overrides (the controllers' model).
    #[command(flatten)]
    pub profile: ProfileArgs,
}

/// Run `pendulum controllers`.
pub fn run(a: &ControllersArgs) -> Result<ExitCode, CliError> {
    let profile = a.profile.load()?;
    let mut bad = 0;
    outln!("{:<32} {:<20} {:<12} description", "preset", "kind", "source");
    outln!("{:<32} {:<20} {:<12} zero torque", "none", "none", "built in");
    for found in crate::bundle::catalogue("controllers", "toml") {
        let source = found.origin.as_str();
        match Preset::load(&found.path).map_err(|e| e.to_string()).and_then(|p| {
            // a gamepad preset is validated, not built: its device is opened by the session
            // that uses it (and is refused there, before arming, when it is absent)
            if p.kind == Kind::Gamepad {
                return Ok(p);
            }
            build_from_preset(&p, &profile.pendulum, profile.torque_limit, 0).map(|_| p).map_err(|e| e.to_string())
        }) {
            Ok(p) if p.kind == Kind::Gamepad => outln!(
                "{:<32} {:<20} {source:<12} {} (its device is opened when a session loads it)",
                p.name,
                p.kind.as_str(),
                p.description
            ),
            Ok(p) => outln!("{:<32} {:<20} {source:<12} {}", p.name, p.kind.as_str(), p.description),
            Err(e) => {
                bad += 1;
                outln!("{:<32} {:<20} {source:<12} {e}", found.name, "ERROR");
            }
        }
        for (origin, path) in &found.shadows {
            outln!(
                "{:<32} {:<20} {:<12} {} (shadowed by the {source} copy above)",
                "",
                "",
                origin.as_str(),
                path.display()
            );
        }
    }
    if bad > 0 {
        return Err(CliError::Input(format!("{bad} preset(s) failed to load")));
    }
    Ok(ExitCode::SUCCESS)
}
