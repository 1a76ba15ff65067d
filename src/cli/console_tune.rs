//! Live tuning of the loaded preset from the console: its numeric keys (top level, one table
//! deep, and the elements of number arrays such as `q_diag`) are listed, edited while
//! disarmed, validated exactly like the file (the edited TOML goes through the preset parser
//! and the controller build), applied by switching the session's controller before the next
//! arm, recorded in the log as a diff against the file, and can be saved as a new preset
//! (`controllers/<name>-tuned.toml` in the working directory, found before the bundled ones).

use crate::config::SourceText;
use crate::controllers::Controller;
use crate::controllers::build::{build_from_preset, resolve_preset};
use crate::controllers::preset::Preset;
use std::path::{Path, PathBuf};

/// The preset being tuned.
#[derive(Debug, Clone)]
pub struct Tunable {
    /// The preset's name.
    pub name: String,
    /// Where it was found (anchors its relative trajectory paths).
    pub path: PathBuf,
    /// Its parsed text.
    table: toml::Table,
}

/// One numeric key: its dotted path (`lqr.q_diag[0]`) and value.
pub type Field = (String, f64);

impl Tunable {
    /// Load the preset `name` (a bundled, user or working-directory preset).
    pub fn load(name: &str) -> Result<Self, String> {
        let path = resolve_preset(name, None).map_err(|e| e.to_string())?;
        let src = SourceText::read(&path).map_err(|e| e.to_string())?;
        let table: toml::Table = src.text.parse().map_err(|e: toml::de::Error| format!("{}: {e}", path.display()))?;
        Ok(Self { name: name.to_string(), path, table })
    }

    /// Its numeric keys, in file order of tables then keys.
    pub fn fields(&self) -> Vec<Field> {
        let mut out = Vec::new();
        collect(&self.table, "", &mut out);
        out
    }

    /// The text with `edits` applied (each path must be one of [`Tunable::fields`]).
    pub fn edited_text(&self, edits: &[Field]) -> Result<String, String> {
        let mut t = self.table.clone();
        for (path, v) in edits {
            set(&mut t, path, *v).ok_or_else(|| format!("'{path}' is not a numeric key of '{}'", self.name))?;
        }
        toml::to_string(&t).map_err(|e| e.to_string())
    }

    /// Validate and build the edited preset for `profile`, as a file would be.
    pub fn build(&self, edits: &[Field], profile: &crate::config::Profile) -> Result<Box<dyn Controller>, String> {
        let text = self.edited_text(edits)?;
        let src = SourceText::inline(&format!("{} (tuned)", self.path.display()), &text);
        let preset = Preset::from_source(&src, &self.path).map_err(|e| e.to_string())?;
        let mut c =
            build_from_preset(&preset, &profile.pendulum, profile.torque_limit, 0).map_err(|e| e.to_string())?;
        c.set_goal(&crate::plant::State::UPRIGHT);
        Ok(c)
    }

    /// Save the edited preset as `dir/controllers/<name>-tuned.toml` (atomic, never over an
    /// existing file: `-tuned-2`, …); relative trajectory paths are made absolute.
    pub fn save(&self, edits: &[Field], dir: &Path) -> Result<PathBuf, String> {
        let header = format!("# '{}' tuned in the console (edits: {})\n", self.name, describe(edits));
        self.save_as(edits, dir, &format!("{}-tuned", self.name), &header)
    }

    /// Save the edited preset as `dir/controllers/<stem>.toml` (atomic, never over an existing
    /// file: `<stem>-2`, …) with `header` (comment lines) on top; relative trajectory paths are
    /// made absolute. The saved text must load as a preset again.
    pub fn save_as(&self, edits: &[Field], dir: &Path, stem: &str, header: &str) -> Result<PathBuf, String> {
        let mut t = self.table.clone();
        for (path, v) in edits {
            set(&mut t, path, *v).ok_or_else(|| format!("'{path}' is not a numeric key"))?;
        }
        if let Some(toml::Value::String(traj)) = t.get_mut("trajectory")
            && Path::new(traj.as_str()).is_relative()
        {
            let base = self.path.parent().unwrap_or(Path::new("."));
            *traj = base.join(&*traj).display().to_string();
        }
        let text = header.to_string() + &toml::to_string(&t).map_err(|e| e.to_string())?;
        let out_dir = dir.join("controllers");
        std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
        let path = (1..)
            .map(|n| out_dir.join(if n == 1 { format!("{stem}.toml") } else { format!("{stem}-{n}.toml") }))
            .find(|p| !p.exists())
            .unwrap_or_else(|| out_dir.join(format!("{stem}.toml")));
        Preset::from_source(&SourceText::inline(&path.display().to_string(), &text), &path)
            .map_err(|e| format!("the saved preset would not load: {e}"))?;
        let tmp = path.with_extension("toml.tmp");
        std::fs::write(&tmp, text)
            .and_then(|()| std::fs::rename(&tmp, &path))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(path)
    }
}

/// `k 1 → 1.5, lqr.q_diag[0] 10 → 20` style.
pub fn describe(edits: &[Field]) -> String {
    edits.iter().map(|(p, v)| format!("{p} = {v}")).collect::<Vec<_>>().join(", ")
}

fn collect(t: &toml::Table, prefix: &str, out: &mut Vec<Field>) {
    for (k, v) in t {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Integer(i) => out.push((path, *i as f64)),
            toml::Value::Float(f) => out.push((path, *f)),
            toml::Value::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    match e {
                        toml::Value::Integer(x) => out.push((format!("{path}[{i}]"), *x as f64)),
                        toml::Value::Float(x) => out.push((format!("{path}[{i}]"), *x)),
                        _ => {}
                    }
                }
            }
            toml::Value::Table(inner) if prefix.is_empty() => collect(inner, &path, out),
            _ => {}
        }
    }
}

fn number(old: &toml::Value, v: f64) -> Option<toml::Value> {
    match old {
        toml::Value::Integer(_) if v.fract() == 0.0 && v.abs() < 9.0e15 => Some(toml::Value::Integer(v as i64)),
        toml::Value::Integer(_) | toml::Value::Float(_) => Some(toml::Value::Float(v)),
        _ => None,
    }
}

fn set(t: &mut toml::Table, path: &str, v: f64) -> Option<()> {
    let (head, index) = match path.split_once('[') {
        Some((h, rest)) => (h, Some(rest.trim_end_matches(']').parse::<usize>().ok()?)),
        None => (path, None),
    };
    let mut parts: Vec<&str> = head.split('.').collect();
    let last = parts.pop()?;
    let mut table = t;
    for p in parts {
        table = table.get_mut(p)?.as_table_mut()?;
    }
    let slot = table.get_mut(last)?;
    let slot = match index {
        Some(i) => slot.as_array_mut()?.get_mut(i)?,
        None => slot,
    };
    *slot = number(slot, v)?;
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_edits_validates_and_saves_a_preset() {
        let t = Tunable::load("lqr").unwrap();
        let fields = t.fields();
        assert!(
            fields.iter().any(|(p, _)| p == "q_diag[0]") || fields.iter().any(|(p, _)| p.ends_with("q_diag[0]")),
            "{fields:?}"
        );
        let profile = crate::config::Profile::builtin_sim(&[]).unwrap();
        let r_key = fields.iter().find(|(p, _)| p.ends_with('r') && !p.contains('[')).map(|f| f.0.clone()).unwrap();
        assert!(t.build(&[(r_key.clone(), 2.0)], &profile).is_ok());
        let bad = t.build(&[(r_key.clone(), -1.0)], &profile).err().expect("validated like the file");
        assert!(bad.contains(&r_key) || bad.contains("r'"), "{bad}");
        let dir = tempfile::tempdir().unwrap();
        let saved = t.save(&[(r_key.clone(), 2.0)], dir.path()).unwrap();
        assert!(saved.ends_with("controllers/lqr-tuned.toml"));
        let again = Preset::load(&saved).unwrap();
        assert_eq!(again.kind.as_str(), "lqr");
        assert!(std::fs::read_to_string(&saved).unwrap().contains(&format!("{r_key} = 2")));
        assert!(t.save(&[], dir.path()).unwrap().ends_with("lqr-tuned-2.toml"), "never over an existing file");
    }
}
