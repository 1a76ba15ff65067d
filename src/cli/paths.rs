//! Input and output files of a command: refuse an output that would overwrite an input (or
//! another output) before anything runs, and write small outputs atomically.
//!
//! Two paths name the same file when their canonical forms are equal, or, both existing, they
//! are the same inode (a hard link). An output that does not exist yet is compared as its
//! parent directory's canonical form plus its file name, so `./x.json` and `x.json` match but
//! a new file never equals an input. [`write_atomic_with`] writes to a temporary file in the
//! target's directory and renames it over the target, so a failed or interrupted write leaves
//! the old file (or none), never a truncated one.

use super::CliError;
use super::common::{ProfileArgs, RecordArgs, is_stdout};
use crate::controllers::build::resolve_preset;
use crate::controllers::preset::{Preset, PresetSpec};
use std::fmt::Display;
use std::fs;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Refuse when an output names the same file as an input or as another output. Labels are
/// the flags as the user wrote them (`--json`, `--csv`, `FILE`); the error names both flags
/// and the path and is bad input (exit 2).
pub fn refuse_overlap(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<(), CliError> {
    let ins: Vec<_> = inputs.iter().map(|(l, p)| (*l, *p, Identity::of(p))).collect();
    let outs: Vec<_> = outputs.iter().map(|(l, p)| (*l, *p, Identity::of(p))).collect();
    for (i, (out_label, out_path, out_id)) in outs.iter().enumerate() {
        if let Some((in_label, _, _)) = ins.iter().find(|(_, _, id)| id.same(out_id)) {
            return Err(CliError::Input(format!(
                "{out_label} {} is the same file as {in_label}: writing it would destroy the input \
                 (accepted: an output path that is none of the command's input files)",
                out_path.display()
            )));
        }
        if let Some((first_label, _, _)) = outs[..i].iter().find(|(_, _, id)| id.same(out_id)) {
            return Err(CliError::Input(format!(
                "{out_label} {} is the same file as {first_label}: one output would overwrite the other \
                 (accepted: a separate file for each output)",
                out_path.display()
            )));
        }
    }
    Ok(())
}

/// Where a path points, for comparison.
struct Identity {
    /// The canonical path (of the file, or of its parent plus the file name).
    path: Option<PathBuf>,
    /// (device, inode) of an existing file.
    inode: Option<(u64, u64)>,
}

impl Identity {
    fn of(p: &Path) -> Self {
        use std::os::unix::fs::MetadataExt;
        let inode = fs::metadata(p).ok().map(|m| (m.dev(), m.ino()));
        let path = fs::canonicalize(p).ok().or_else(|| {
            let name = p.file_name()?;
            let parent = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            match fs::canonicalize(parent) {
                Ok(dir) => Some(dir.join(name)),
                // Neither the file nor its directory exists: compare the normalised absolute path.
                Err(_) => Some(lexical_absolute(p)),
            }
        });
        Self { path, inode }
    }

    fn same(&self, other: &Identity) -> bool {
        matches!((&self.path, &other.path), (Some(a), Some(b)) if a == b)
            || matches!((self.inode, other.inode), (Some(a), Some(b)) if a == b)
    }
}

/// `p` made absolute against the working directory, `.` and `..` removed lexically.
fn lexical_absolute(p: &Path) -> PathBuf {
    let base = if p.is_absolute() { PathBuf::new() } else { std::env::current_dir().unwrap_or_default() };
    let mut out = PathBuf::new();
    for c in base.join(p).components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// The files a controller argument reads: the preset, the trajectories it follows and, for a
/// combined preset, its sub-presets' files. Empty for `none`; a preset that cannot be found
/// or parsed contributes what could be resolved (loading it later reports the error).
pub fn controller_files(name_or_path: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if name_or_path != "none" {
        collect_preset_files(name_or_path, None, 0, &mut out);
    }
    out
}

fn collect_preset_files(name: &str, relative_to: Option<&Path>, depth: u32, out: &mut Vec<PathBuf>) {
    let Ok(path) = resolve_preset(name, relative_to) else { return };
    if depth > 4 || out.contains(&path) {
        return;
    }
    out.push(path.clone());
    let Ok(preset) = Preset::load(&path) else { return };
    match &preset.spec {
        PresetSpec::OpenLoop { trajectory, .. }
        | PresetSpec::Pid { trajectory, .. }
        | PresetSpec::OpenLoopLqr { trajectory, .. } => out.push(trajectory.clone()),
        PresetSpec::Tvlqr { trajectory, funnel, .. } => {
            out.push(trajectory.clone());
            out.extend(funnel.iter().cloned());
        }
        PresetSpec::Combined { first, second, .. } => {
            for sub in [first, second] {
                collect_preset_files(sub, path.parent(), depth + 1, out);
            }
        }
        _ => {}
    }
}

/// The inputs and outputs of one command, checked together with [`Files::check`].
///
/// ```ignore
/// Files::new().profile(&a.profile).controller("--controller", &a.controller)
///     .output("--json", a.json.as_deref()).record(&a.rec).check()?;
/// ```
#[derive(Debug, Default)]
pub struct Files {
    inputs: Vec<(String, PathBuf)>,
    outputs: Vec<(String, PathBuf)>,
}

impl Files {
    /// No files yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// An input file (ignored when `None`).
    pub fn input(mut self, label: &str, path: Option<&Path>) -> Self {
        if let Some(p) = path {
            self.inputs.push((label.to_string(), p.to_path_buf()));
        }
        self
    }

    /// The `--profile` file, if any.
    pub fn profile(self, p: &ProfileArgs) -> Self {
        self.input("--profile", p.profile.as_deref())
    }

    /// Every file a controller argument reads (see [`controller_files`]).
    pub fn controller(mut self, label: &str, name_or_path: &str) -> Self {
        for (i, p) in controller_files(name_or_path).into_iter().enumerate() {
            let l = if i == 0 { label.to_string() } else { format!("{label} {name_or_path}'s file {}", p.display()) };
            self.inputs.push((l, p));
        }
        self
    }

    /// An output file (ignored when `None`).
    pub fn output(mut self, label: &str, path: Option<&Path>) -> Self {
        if let Some(p) = path {
            self.outputs.push((label.to_string(), p.to_path_buf()));
        }
        self
    }

    /// The recording outputs `--record` and `--csv`.
    pub fn record(self, r: &RecordArgs) -> Self {
        self.output("--record", r.record.as_deref()).output("--csv", r.csv.as_deref())
    }

    /// [`refuse_overlap`] on everything added; `-` (stdout) is refused where it cannot work
    /// (the binary `.rrd`).
    pub fn check(&self) -> Result<(), CliError> {
        if self.outputs.iter().any(|(l, p)| l == "--record" && is_stdout(p)) {
            return Err(CliError::Input(
                "--record - is not accepted: a .rrd is a binary file (accepted: a file path; for a live stream use \
                 --rerun-connect ADDR)"
                    .into(),
            ));
        }
        let ins: Vec<(&str, &Path)> = self.inputs.iter().map(|(l, p)| (l.as_str(), p.as_path())).collect();
        let outs: Vec<(&str, &Path)> = self.outputs.iter().map(|(l, p)| (l.as_str(), p.as_path())).collect();
        refuse_overlap(&ins, &outs)?;
        for (label, path) in &self.outputs {
            writable(label, path)?;
        }
        Ok(())
    }
}

/// Refuse an output that cannot be written, before anything runs (a session must not be
/// armed and run only to lose its summary): its directory must exist and take a new file.
fn writable(label: &str, path: &Path) -> Result<(), CliError> {
    if is_stdout(path) {
        return Ok(());
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let probe = dir.join(format!(".pendulum-probe-{}", std::process::id()));
    match fs::OpenOptions::new().write(true).create_new(true).open(&probe) {
        Ok(_) => {
            let _ = fs::remove_file(&probe);
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(()),
        Err(e) => Err(CliError::Input(format!(
            "{label} {}: cannot write there ({e}); nothing was run (accepted: a path in an existing, writable \
             directory, or - for stdout)",
            path.display()
        ))),
    }
}

/// Write `path` atomically: `write` fills a temporary file in the same directory, which then
/// replaces `path` by a rename (keeping the old file's permissions). A symbolic link is
/// followed, so the file it points to is replaced, not the link. On any failure the temporary
/// file is removed and `path` is untouched.
pub fn write_atomic_with<E: Display>(path: &Path, write: impl FnOnce(&Path) -> Result<(), E>) -> Result<(), CliError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    if is_stdout(path) {
        return write_to_stdout(write);
    }
    let fail = |e: &dyn Display| CliError::Failed(format!("{}: cannot write: {e}", path.display()));
    let is_link = fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    let target =
        if is_link { fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()) } else { path.to_path_buf() };
    let name = target.file_name().ok_or_else(|| fail(&"not a file name"))?;
    let dir = target.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{}.{}-{n}.tmp", name.to_string_lossy(), std::process::id()));
    fs::OpenOptions::new().write(true).create_new(true).open(&tmp).map_err(|e| fail(&e))?;
    let result = write(&tmp)
        .map_err(|e| fail(&e))
        .and_then(|()| {
            if let Ok(m) = fs::metadata(&target) {
                fs::set_permissions(&tmp, m.permissions()).map_err(|e| fail(&e))?;
            }
            fs::File::open(&tmp).and_then(|f| f.sync_all()).map_err(|e| fail(&e))
        })
        .and_then(|()| fs::rename(&tmp, &target).map_err(|e| fail(&e)));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// `-`: write through a private temporary file, then copy it to stdout (a closed stdout is
/// not an error of the command).
fn write_to_stdout<E: Display>(write: impl FnOnce(&Path) -> Result<(), E>) -> Result<(), CliError> {
    use std::io::Write as _;
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = std::env::temp_dir().join(format!("pendulum-{}-{n}.out", std::process::id()));
    let fail = |e: &dyn Display| CliError::Failed(format!("-: cannot write: {e}"));
    fs::OpenOptions::new().write(true).create_new(true).open(&tmp).map_err(|e| fail(&e))?;
    let written = write(&tmp).map_err(|e| fail(&e)).and_then(|()| fs::read(&tmp).map_err(|e| fail(&e)));
    let _ = fs::remove_file(&tmp);
    let bytes = written?;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(&bytes).and_then(|()| out.flush());
    Ok(())
}

/// Write `bytes` to `path` atomically (see [`write_atomic_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    write_atomic_with(path, |tmp| fs::write(tmp, bytes))
}

/// Write a JSON value (pretty, with a final newline) to `path` atomically.
pub fn write_json_atomic(path: &Path, value: &serde_json::Value) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value).map_err(CliError::failed)?;
    write_atomic(path, (text + "\n").as_bytes())
}

/// Write `summary` to `--json FILE|-` (if given) and print `report`: to stderr when the JSON
/// goes to stdout, so that stdout stays parseable.
pub fn finish_with_report(
    json: Option<&std::path::Path>,
    summary: &serde_json::Value,
    report: &str,
) -> Result<std::process::ExitCode, CliError> {
    if let Some(path) = json {
        write_json_atomic(path, summary)?;
    }
    if json.is_some_and(is_stdout) {
        errln!("{report}");
    } else {
        outln!("{report}");
    }
    Ok(std::process::ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_equal_to_an_input_is_refused_naming_both_flags() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.csv");
        fs::write(&input, "x").unwrap();
        let dotted = dir.path().join(".").join("sub").join("..").join("in.csv");
        fs::create_dir(dir.path().join("sub")).unwrap();
        let e = refuse_overlap(&[("FILE", &input)], &[("--json", &dotted)]).unwrap_err();
        let msg = e.to_string();
        assert_eq!(e.exit_code(), 2);
        assert!(msg.contains("--json") && msg.contains("FILE") && msg.contains("same file"), "{msg}");
        let link = dir.path().join("hard.csv");
        fs::hard_link(&input, &link).unwrap();
        assert!(refuse_overlap(&[("FILE", &input)], &[("--json", &link)]).is_err(), "a hard link is the same file");
        let new = dir.path().join("new.json");
        refuse_overlap(&[("FILE", &input)], &[("--json", &new)]).unwrap();
    }

    #[test]
    fn two_outputs_naming_one_new_file_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("f");
        let b = dir.path().join("sub").join("..").join("f");
        fs::create_dir(dir.path().join("sub")).unwrap();
        let msg = refuse_overlap(&[], &[("--csv", &a), ("--record", &b)]).unwrap_err().to_string();
        assert!(msg.starts_with("--record") && msg.contains("--csv"), "{msg}");
        let missing_dir = dir.path().join("nope").join("f");
        let msg = refuse_overlap(&[], &[("--csv", &missing_dir), ("--json", &missing_dir)]).unwrap_err().to_string();
        assert!(msg.contains("--csv"), "{msg}");
    }

    #[test]
    fn controller_files_include_the_trajectory() {
        let files = controller_files("tvlqr");
        assert_eq!(files.len(), 2, "{files:?}");
        assert!(files[1].ends_with("ilqr.csv"), "{files:?}");
        assert!(controller_files("none").is_empty());
    }

    #[test]
    fn atomic_writes_replace_and_leave_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.json");
        fs::write(&p, "old").unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "new");
        let e = write_atomic_with(&p, |_| Err("boom")).unwrap_err();
        assert!(e.to_string().contains("boom"));
        assert_eq!(fs::read_to_string(&p).unwrap(), "new", "a failed write keeps the old file");
        let names: Vec<_> = fs::read_dir(dir.path()).unwrap().flatten().map(|e| e.file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink(&p, &link).unwrap();
        write_atomic(&link, b"via link").unwrap();
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(fs::read_to_string(&p).unwrap(), "via link");
    }
}
