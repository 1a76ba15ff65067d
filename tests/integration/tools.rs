//! The external tools some tests need: tmux (console end-to-end), the vcan VM (SocketCAN), the
//! Rerun SDK venv (`.rrd` read-back) and the SDP solver (the `sos` feature, on OpenBLAS).
//!
//! A test asks with [`require`]. Present: it runs. Absent: the test **fails**, naming the tool
//! and the command that installs it — unless `PENDULUM_SKIP` lists the tool (comma-separated
//! names, or `all`): that explicit opt-out skips the test, and the skip is appended to the file
//! named by `PENDULUM_SKIP_LOG`, which `.ci/test` prints in its closing summary. Whether `CI`
//! is set plays no part: a green run means the tests ran, or the user said which not to run.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A tool outside the Rust toolchain that a test needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tool {
    /// tmux, to drive the console like a person.
    Tmux,
    /// qemu-system-x86_64 and a Debian kernel with vcan, to run the SocketCAN tests.
    VcanVm,
    /// A Python with `rerun-sdk==0.36.3`, to read `.rrd` files back with the real SDK.
    RerunSdk,
    /// The SDP solver: the cargo feature `sos` (clarabel's PSD cones on Debian's OpenBLAS).
    Sos,
}

impl Tool {
    /// The name `PENDULUM_SKIP` uses.
    pub fn name(self) -> &'static str {
        match self {
            Tool::Tmux => "tmux",
            Tool::VcanVm => "vcan",
            Tool::RerunSdk => "rerun",
            Tool::Sos => "sos",
        }
    }
    /// How to get it.
    pub fn install_hint(self) -> &'static str {
        match self {
            Tool::Tmux => "install it with `apt-get install tmux` (or run .ci/run, which installs everything)",
            Tool::VcanVm => "run `sudo hardware/vcan-vm/setup.sh` (qemu-system-x86, a Debian kernel with vcan)",
            Tool::RerunSdk => {
                "create the venv with `python3 -m venv ~/.cache/pendulum-venv && \
                 ~/.cache/pendulum-venv/bin/pip install 'rerun-sdk[datafusion]==0.36.3'` \
                 (or set PENDULUM_RERUN_PYTHON)"
            }
            Tool::Sos => {
                "install `apt-get install libopenblas-dev libgfortran-12-dev` and build the tests with \
                 `--features sos` (.ci/test does when the libraries are there)"
            }
        }
    }
    /// Why it is unavailable, or `Ok` when it is there.
    fn check(self) -> Result<(), String> {
        match self {
            Tool::Tmux => have("tmux").then_some(()).ok_or_else(|| "tmux is not installed".into()),
            Tool::VcanVm => {
                if !have("qemu-system-x86_64") {
                    return Err("qemu-system-x86_64 is not installed".into());
                }
                let kernel = std::fs::read_dir("/boot")
                    .is_ok_and(|d| d.flatten().any(|e| e.file_name().to_string_lossy().starts_with("vmlinuz")));
                kernel.then_some(()).ok_or_else(|| "no kernel in /boot for the VM".into())
            }
            Tool::RerunSdk => {
                let p = rerun_python_path();
                let ok = Command::new(&p)
                    .args(["-c", "import rerun, sys; sys.exit(0 if rerun.__version__.startswith('0.36.3') else 1)"])
                    .output()
                    .is_ok_and(|o| o.status.success());
                ok.then_some(()).ok_or_else(|| format!("no rerun-sdk 0.36.3 at {}", p.display()))
            }
            Tool::Sos => cfg!(feature = "sos")
                .then_some(())
                .ok_or_else(|| "the tests were built without the `sos` feature".into()),
        }
    }
}

fn have(cmd: &str) -> bool {
    Command::new("sh").arg("-c").arg(format!("command -v {cmd}")).output().is_ok_and(|o| o.status.success())
}

/// The Python that should have rerun-sdk: `PENDULUM_RERUN_PYTHON`, or the venv `.ci/run` makes.
pub fn rerun_python_path() -> PathBuf {
    std::env::var_os("PENDULUM_RERUN_PYTHON").map(PathBuf::from).unwrap_or_else(|| {
        Path::new(&std::env::var("HOME").unwrap_or_default()).join(".cache/pendulum-venv/bin/python")
    })
}

/// Whether `PENDULUM_SKIP` (comma-separated tool names, or `all`) opts out of `tool`.
fn opted_out(skip: &str, tool: Tool) -> bool {
    skip.split(',').map(str::trim).any(|s| s == "all" || s == tool.name())
}

/// True when `tool` is there. When it is missing: panics naming it and its install command,
/// or — if `PENDULUM_SKIP` opts out of it — logs the skip of `test` and returns false.
pub fn require(tool: Tool, test: &str) -> bool {
    let Err(why) = tool.check() else { return true };
    let skip = std::env::var("PENDULUM_SKIP").unwrap_or_default();
    assert!(
        opted_out(&skip, tool),
        "{test} needs {}: {why}; {}. To skip it on purpose, set PENDULUM_SKIP={}",
        tool.name(),
        tool.install_hint(),
        tool.name()
    );
    let line = format!("{test}: {} ({why})", tool.name());
    eprintln!("SKIPPED {line}");
    if let Some(log) = std::env::var_os("PENDULUM_SKIP_LOG") {
        let mut f = std::fs::OpenOptions::new().create(true).append(true).open(log).unwrap();
        writeln!(f, "{line}").unwrap();
    }
    false
}

#[test]
fn opt_out_names_tools_or_all() {
    assert!(opted_out("tmux", Tool::Tmux));
    assert!(opted_out("rerun, vcan", Tool::VcanVm));
    assert!(opted_out("all", Tool::RerunSdk));
    assert!(!opted_out("", Tool::Tmux));
    assert!(!opted_out("tmuxx,rerun", Tool::Tmux));
}
