//! Reading and validating scenario files into [`Scenario`].

use super::scenario::{Asserts, Mode, ProfileRef, Scenario};
use super::scenario_check::{Loc, asserts, relative, state, step};
use super::scenario_raw::RawScenario;
use crate::config::check::Bound;
use crate::config::check::{invalid, number, text};
use crate::config::raw::Field;
use crate::config::{ConfigError, Override, SourceText};
use std::path::{Path, PathBuf};

impl Scenario {
    /// Load and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::from_source(&SourceText::read(path)?, path)
    }

    /// Validate scenario text; `path` anchors relative profile and preset paths.
    pub fn from_source(src: &SourceText, path: &Path) -> Result<Self, ConfigError> {
        let raw: RawScenario = src.parse().map_err(|e| with_line(src, e))?;
        let loc = Loc(src);
        let dir = path.parent().unwrap_or(Path::new("."));
        let controller = raw.controller.as_ref().map_or_else(|| "none".to_string(), |c| relative(dir, c.get_ref()));
        let steps = match &raw.steps {
            Some(s) => {
                s.get_ref().iter().enumerate().map(|(i, st)| step(&loc, i, st, dir)).collect::<Result<_, _>>()?
            }
            None => Vec::new(),
        };
        let sc = Scenario {
            name: text(&loc, "name", &raw.name)?.unwrap_or_else(|| {
                path.file_stem().map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned())
            }),
            path: path.to_path_buf(),
            description: text(&loc, "description", &raw.description)?.unwrap_or_default(),
            profile: profile_ref(raw.profile.as_ref(), dir),
            set: overrides(&loc, raw.set.as_ref())?,
            controller,
            x0: raw.x0.as_ref().map(|f| state(&loc, "x0", f)).transpose()?,
            mode: mode(&loc, raw.mode.as_ref())?,
            max_duration_s: raw.max_duration_s.as_ref().map_or(Ok(600.0), |f| {
                number(&loc, "max_duration_s", f, Bound::Open(0.0), Bound::Closed(86_400.0), "s")
            })?,
            steps,
            asserts: asserts(&loc, raw.asserts.as_ref())?,
        };
        if sc.asserts == Asserts::default() {
            return Err(ConfigError::Missing {
                path: src.name.clone(),
                field: "assert".into(),
                hint: "at least one assertion in [assert]: max_abs_torque_nm, max_shadow_rms_rad, shadow_warning, \
                       upright_by, no_trips = true, trip or final_state; a scenario without one would pass whatever the session does"
                    .into(),
            });
        }
        Ok(sc)
    }
}

/// Name the source line of a parse error, so a wrong type names its key.
fn with_line(src: &SourceText, e: ConfigError) -> ConfigError {
    match e {
        ConfigError::Parse { location, message } => {
            let line = location.rsplit(':').nth(1).and_then(|l| l.parse::<usize>().ok());
            let text = line.and_then(|l| src.text.lines().nth(l.saturating_sub(1))).map(str::trim);
            let message = match text {
                Some(t) if !t.is_empty() => format!("{message} (in `{t}`)"),
                _ => message,
            };
            ConfigError::Parse { location, message }
        }
        other => other,
    }
}

fn profile_ref(f: Option<&Field<String>>, dir: &Path) -> ProfileRef {
    match f.map(|f| f.get_ref().as_str()) {
        None | Some("builtin") => ProfileRef::Builtin,
        Some(name) if name.contains('/') || name.ends_with(".toml") => {
            ProfileRef::Path(PathBuf::from(relative(dir, name)))
        }
        Some(name) => ProfileRef::Path(
            crate::bundle::find("profiles", name, "toml")
                .unwrap_or_else(|| PathBuf::from("profiles").join(format!("{name}.toml"))),
        ),
    }
}

fn overrides(loc: &Loc<'_>, f: Option<&Field<Vec<Field<String>>>>) -> Result<Vec<Override>, ConfigError> {
    let Some(list) = f else { return Ok(Vec::new()) };
    list.get_ref()
        .iter()
        .map(|s| {
            s.get_ref().parse::<Override>().map_err(|e| invalid(loc, "set", s, format!("is not an override: {e}")))
        })
        .collect()
}

fn mode(loc: &Loc<'_>, f: Option<&Field<String>>) -> Result<Option<Mode>, ConfigError> {
    match f.map(|f| (f, f.get_ref().as_str())) {
        None => Ok(None),
        Some((_, "fast")) => Ok(Some(Mode::Fast)),
        Some((_, "paced")) => Ok(Some(Mode::Paced)),
        Some((f, _)) => Err(invalid(loc, "mode", f, "is not a mode (accepted: \"fast\", \"paced\")".into())),
    }
}
