//! The files the binary carries: the shipped controller and planner presets, profiles and the
//! trajectories they follow, so an installed `pendulum` (`cargo install --path .`, a copy on
//! the bench PC) works from any directory.
//!
//! A bundled file has the path `{BUNDLE_ROOT}/<repository path>` (e.g.
//! `<bundled>/controllers/lqr.toml`); relative paths inside a bundled preset
//! (`../data/reference/trajectories/ilqr.csv`) resolve inside the bundle. Files on disk come
//! first: the working directory, then the user's configuration directory
//! ([`user_dir`]); the bundle last. `tests/integration/bundle.rs` checks that every shipped
//! preset, profile and trajectory is bundled.

use std::path::{Component, Path, PathBuf};

/// The root of bundled paths.
pub const BUNDLE_ROOT: &str = "<bundled>";

/// `(repository path, contents)` of every bundled file.
pub const FILES: [(&str, &str); 60] = [
    ("controllers/energy-shaping-lqr.toml", include_str!("../controllers/energy-shaping-lqr.toml")),
    ("controllers/energy-shaping-near-lqr.toml", include_str!("../controllers/energy-shaping-near-lqr.toml")),
    ("controllers/energy-shaping-roa-lqr.toml", include_str!("../controllers/energy-shaping-roa-lqr.toml")),
    ("controllers/energy-shaping.toml", include_str!("../controllers/energy-shaping.toml")),
    ("controllers/gravity-compensation.toml", include_str!("../controllers/gravity-compensation.toml")),
    ("controllers/ilqr-mpc.toml", include_str!("../controllers/ilqr-mpc.toml")),
    ("controllers/leaderboard-dircol-tvlqr-lqr.toml", include_str!("../controllers/leaderboard-dircol-tvlqr-lqr.toml")),
    ("controllers/leaderboard-dircol-tvlqr.toml", include_str!("../controllers/leaderboard-dircol-tvlqr.toml")),
    (
        "controllers/leaderboard-energy-shaping-lqr.toml",
        include_str!("../controllers/leaderboard-energy-shaping-lqr.toml"),
    ),
    ("controllers/leaderboard-ilqr-tvlqr-lqr.toml", include_str!("../controllers/leaderboard-ilqr-tvlqr-lqr.toml")),
    ("controllers/leaderboard-ilqr-tvlqr.toml", include_str!("../controllers/leaderboard-ilqr-tvlqr.toml")),
    ("controllers/lqr.toml", include_str!("../controllers/lqr.toml")),
    ("controllers/lqr-clipped.toml", include_str!("../controllers/lqr-clipped.toml")),
    ("controllers/open-loop-ddp.toml", include_str!("../controllers/open-loop-ddp.toml")),
    ("controllers/open-loop-dircol.toml", include_str!("../controllers/open-loop-dircol.toml")),
    ("controllers/open-loop-lqr.toml", include_str!("../controllers/open-loop-lqr.toml")),
    ("controllers/open-loop-rows.toml", include_str!("../controllers/open-loop-rows.toml")),
    ("controllers/open-loop.toml", include_str!("../controllers/open-loop.toml")),
    ("controllers/pid-ddp.toml", include_str!("../controllers/pid-ddp.toml")),
    ("controllers/pid-dircol.toml", include_str!("../controllers/pid-dircol.toml")),
    ("controllers/pid.toml", include_str!("../controllers/pid.toml")),
    ("controllers/sysid-excitation.toml", include_str!("../controllers/sysid-excitation.toml")),
    ("controllers/sac-reference.toml", include_str!("../controllers/sac-reference.toml")),
    ("controllers/sac.toml", include_str!("../controllers/sac.toml")),
    ("controllers/sac-lqr.toml", include_str!("../controllers/sac-lqr.toml")),
    ("controllers/ddpg-lqr.toml", include_str!("../controllers/ddpg-lqr.toml")),
    ("controllers/gamepad.toml", include_str!("../controllers/gamepad.toml")),
    ("controllers/ddpg.toml", include_str!("../controllers/ddpg.toml")),
    ("planners/train/sac.toml", include_str!("../planners/train/sac.toml")),
    ("planners/train/ddpg.toml", include_str!("../planners/train/ddpg.toml")),
    ("planners/train/sac-reference.toml", include_str!("../planners/train/sac-reference.toml")),
    ("planners/train/ddpg-reference.toml", include_str!("../planners/train/ddpg-reference.toml")),
    ("controllers/sac-reference-sampling.toml", include_str!("../controllers/sac-reference-sampling.toml")),
    ("controllers/tvlqr-dircol-n60.toml", include_str!("../controllers/tvlqr-dircol-n60.toml")),
    ("controllers/tvlqr-ddp.toml", include_str!("../controllers/tvlqr-ddp.toml")),
    ("controllers/tvlqr-dircol.toml", include_str!("../controllers/tvlqr-dircol.toml")),
    ("controllers/tvlqr-lqr.toml", include_str!("../controllers/tvlqr-lqr.toml")),
    ("controllers/tvlqr-roa-lqr.toml", include_str!("../controllers/tvlqr-roa-lqr.toml")),
    ("controllers/tvlqr.toml", include_str!("../controllers/tvlqr.toml")),
    ("planners/boxfddp-swingup.toml", include_str!("../planners/boxfddp-swingup.toml")),
    ("planners/dircol-n100.toml", include_str!("../planners/dircol-n100.toml")),
    ("planners/dircol-n21.toml", include_str!("../planners/dircol-n21.toml")),
    ("planners/dircol-n50.toml", include_str!("../planners/dircol-n50.toml")),
    ("planners/dircol-n60.toml", include_str!("../planners/dircol-n60.toml")),
    ("planners/dircol-swingup.toml", include_str!("../planners/dircol-swingup.toml")),
    ("planners/ilqr-n1000.toml", include_str!("../planners/ilqr-n1000.toml")),
    ("planners/ilqr-swingup.toml", include_str!("../planners/ilqr-swingup.toml")),
    ("planners/ilqr3-swingup.toml", include_str!("../planners/ilqr3-swingup.toml")),
    ("planners/leaderboard-dircol.toml", include_str!("../planners/leaderboard-dircol.toml")),
    ("planners/leaderboard-ilqr.toml", include_str!("../planners/leaderboard-ilqr.toml")),
    ("profiles/dfki-bench.toml", include_str!("../profiles/dfki-bench.toml")),
    ("profiles/sim.toml", include_str!("../profiles/sim.toml")),
    ("data/reference/trajectories/ddp.csv", include_str!("../data/reference/trajectories/ddp.csv")),
    (
        "data/reference/trajectories/direct_collocation.csv",
        include_str!("../data/reference/trajectories/direct_collocation.csv"),
    ),
    ("data/reference/trajectories/ilqr.csv", include_str!("../data/reference/trajectories/ilqr.csv")),
    ("data/leaderboard/leaderboard-dircol.csv", include_str!("../data/leaderboard/leaderboard-dircol.csv")),
    ("data/leaderboard/leaderboard-ilqr.csv", include_str!("../data/leaderboard/leaderboard-ilqr.csv")),
    ("data/sysid/excitation.csv", include_str!("../data/sysid/excitation.csv")),
    ("data/funnel/dircol-n60.csv", include_str!("../data/funnel/dircol-n60.csv")),
    ("data/funnel/tvlqr-dircol-n60-funnel.csv", include_str!("../data/funnel/tvlqr-dircol-n60-funnel.csv")),
];

/// The user's configuration directory for `kind` (`controllers`, `planners`, `profiles`):
/// `$PENDULUM_HOME/<kind>`, else `$XDG_CONFIG_HOME/pendulum/<kind>`, else
/// `~/.config/pendulum/<kind>`.
pub fn user_dir(kind: &str) -> Option<PathBuf> {
    if let Some(home) = std::env::var_os("PENDULUM_HOME") {
        return Some(Path::new(&home).join(kind));
    }
    if let Some(xdg) = std::env::var_os("XDG_CONFIG_HOME").filter(|v| !v.is_empty()) {
        return Some(Path::new(&xdg).join("pendulum").join(kind));
    }
    std::env::var_os("HOME").map(|h| Path::new(&h).join(".config").join("pendulum").join(kind))
}

/// The directories searched for a `kind` of file by name, in order (the bundle comes after).
pub fn search_dirs(kind: &str) -> Vec<PathBuf> {
    let mut dirs = vec![PathBuf::from(kind)];
    dirs.extend(user_dir(kind));
    dirs
}

/// The bundled path of the repository file `rel`.
pub fn bundled_path(rel: &str) -> PathBuf {
    Path::new(BUNDLE_ROOT).join(rel)
}

/// Whether `path` is inside the bundle.
pub fn is_bundled(path: &Path) -> bool {
    path.starts_with(BUNDLE_ROOT)
}

/// Bundled binary files (learned models the bundled presets load), `(repository path, bytes)`.
pub const BINARY_FILES: [(&str, &[u8]); 3] = [
    ("data/models/sac_model.zip", include_bytes!("../data/models/sac_model.zip")),
    ("data/models/sac/best.safetensors", include_bytes!("../data/models/sac/best.safetensors")),
    ("data/models/ddpg/best.safetensors", include_bytes!("../data/models/ddpg/best.safetensors")),
];

/// The bytes of a bundled binary `path` (`..` components resolved), if it is one.
pub fn read_bytes(path: &Path) -> Option<&'static [u8]> {
    let key = bundle_key(path)?;
    BINARY_FILES.iter().find(|(p, _)| *p == key).map(|(_, bytes)| *bytes)
}

/// The contents of a bundled `path` (`..` components resolved), if it is one.
pub fn read(path: &Path) -> Option<&'static str> {
    let key = bundle_key(path)?;
    FILES.iter().find(|(p, _)| *p == key).map(|(_, text)| *text)
}

/// The repository path a bundled `path` names (`..` resolved), if it is inside the bundle.
fn bundle_key(path: &Path) -> Option<String> {
    let rest = path.strip_prefix(BUNDLE_ROOT).ok()?;
    let mut parts: Vec<String> = Vec::new();
    for c in rest.components() {
        match c {
            Component::Normal(s) => parts.push(s.to_string_lossy().into_owned()),
            Component::ParentDir => {
                parts.pop();
            }
            _ => {}
        }
    }
    Some(parts.join("/"))
}

/// The bundled files of `kind` (a top-level folder) with extension `ext`, as `(stem, path)`.
pub fn list(kind: &str, ext: &str) -> Vec<(String, PathBuf)> {
    FILES
        .iter()
        .filter_map(|(p, _)| {
            let rest = p.strip_prefix(kind)?.strip_prefix('/')?;
            let stem = rest.strip_suffix(ext)?.strip_suffix('.')?;
            (!stem.contains('/')).then(|| (stem.to_string(), bundled_path(p)))
        })
        .collect()
}

/// Where a file found by name comes from, in precedence order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Origin {
    /// `./<kind>/` in the working directory.
    WorkingDir,
    /// The user's configuration directory ([`user_dir`]).
    User,
    /// Compiled into the binary.
    Bundled,
}

impl Origin {
    /// How `pendulum controllers` names it.
    pub fn as_str(self) -> &'static str {
        match self {
            Origin::WorkingDir => "working dir",
            Origin::User => "user config",
            Origin::Bundled => "bundled",
        }
    }
}

/// A file of the catalogue: the copy that wins, and the copies it shadows.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// File stem.
    pub name: String,
    /// The winning copy.
    pub path: PathBuf,
    /// Where it comes from.
    pub origin: Origin,
    /// Lower-precedence copies of the same name.
    pub shadows: Vec<(Origin, PathBuf)>,
}

/// Every `kind` file with extension `ext`, by name: the working directory's first, then the
/// user's, then the bundled ones; a name found twice lists what it shadows.
pub fn catalogue(kind: &str, ext: &str) -> Vec<Found> {
    let mut all: Vec<(String, Origin, PathBuf)> = Vec::new();
    let disk = [(Some(PathBuf::from(kind)), Origin::WorkingDir), (user_dir(kind), Origin::User)];
    for (dir, origin) in disk {
        let Some(entries) = dir.and_then(|d| std::fs::read_dir(d).ok()) else { continue };
        for e in entries.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == ext)
                && let Some(stem) = p.file_stem().map(|s| s.to_string_lossy().into_owned())
            {
                all.push((stem, origin, p));
            }
        }
    }
    all.extend(list(kind, ext).into_iter().map(|(n, p)| (n, Origin::Bundled, p)));
    all.sort_by(|a, b| (&a.0, a.1).cmp(&(&b.0, b.1)));
    let mut out: Vec<Found> = Vec::new();
    for (name, origin, path) in all {
        match out.last_mut() {
            Some(f) if f.name == name => f.shadows.push((origin, path)),
            _ => out.push(Found { name, path, origin, shadows: Vec::new() }),
        }
    }
    out
}

/// The `kind` file called `name` (without extension), by precedence.
pub fn find(kind: &str, name: &str, ext: &str) -> Option<PathBuf> {
    let file = format!("{name}.{ext}");
    search_dirs(kind)
        .into_iter()
        .map(|d| d.join(&file))
        .find(|p| p.is_file())
        .or_else(|| Some(bundled_path(&format!("{kind}/{file}"))).filter(|p| read(p).is_some()))
}

/// Whether `path` names a file on disk or in the bundle.
pub fn exists(path: &Path) -> bool {
    path.is_file() || read(path).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_resolve_inside_the_bundle() {
        let p = bundled_path("controllers/tvlqr.toml");
        assert!(is_bundled(&p) && read(&p).is_some());
        let traj = p.parent().unwrap().join("../data/reference/trajectories/ilqr.csv");
        assert!(read(&traj).is_some_and(|t| t.starts_with("time")), "{}", traj.display());
        assert!(read(Path::new("controllers/tvlqr.toml")).is_none(), "a disk path is not bundled");
        assert!(list("controllers", "toml").iter().any(|(n, _)| n == "lqr"));
    }
}
