//! `pendulum controllers`: list the presets with kind and description, and check that each
//! builds against the profile (a bad preset is reported with file, line and field).

use super::CliError;
use super::common::ProfileArgs;
use crate::controllers::build::{build_from_preset, list_presets};
use crate::controllers::preset::Preset;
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
    outln!("{:<22} {:<22} description", "preset", "kind");
    outln!("{:<22} {:<22} zero torque (built in)", "none", "none");
    for path in list_presets() {
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        match Preset::load(&path)
            .map_err(|e| e.to_string())
            .and_then(|p| build_from_preset(&p, &profile.pendulum, 0).map(|_| p).map_err(|e| e.to_string()))
        {
            Ok(p) => outln!("{:<22} {:<22} {}", p.name, p.kind.as_str(), p.description),
            Err(e) => {
                bad += 1;
                outln!("{stem:<22} {:<22} {e}", "ERROR");
            }
        }
    }
    if bad > 0 {
        return Err(CliError::Input(format!("{bad} preset(s) failed to load")));
    }
    Ok(ExitCode::SUCCESS)
}
