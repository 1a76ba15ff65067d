//! The real binary driven in tmux like a person (send-keys, capture-pane): select energy
//! shaping + LQR, arm, watch the angle reach the top, e-stop, quit; and a killed tmux
//! session (SIGHUP) mid-run. Needs tmux (`crate::tools`: missing → fail, unless opted out).

use crate::tools::{Tool, require};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

struct Tmux {
    sock: String,
}

impl Tmux {
    fn start(test: &str, cmd: &str) -> Option<Self> {
        if !require(Tool::Tmux, test) {
            return None;
        }
        let sock = format!("pendulum-e2e-{}-{}", std::process::id(), rand_suffix());
        let t = Self { sock };
        let shell = format!("{cmd}; echo __EXIT:$?; sleep 60");
        let ok = t.cmd(&[
            "-f",
            "/dev/null",
            "new-session",
            "-d",
            "-s",
            "e",
            "-x",
            "100",
            "-y",
            "30",
            "-e",
            "TERM=xterm-256color",
            &shell,
        ]);
        assert!(ok, "tmux new-session failed");
        Some(t)
    }
    fn cmd(&self, args: &[&str]) -> bool {
        Command::new("tmux").arg("-L").arg(&self.sock).args(args).status().is_ok_and(|s| s.success())
    }
    fn keys(&self, keys: &[&str]) {
        for k in keys {
            assert!(self.cmd(&["send-keys", "-t", "e", k]));
            std::thread::sleep(Duration::from_millis(150));
        }
    }
    fn screen(&self) -> String {
        let o =
            Command::new("tmux").arg("-L").arg(&self.sock).args(["capture-pane", "-p", "-t", "e"]).output().unwrap();
        String::from_utf8_lossy(&o.stdout).into_owned()
    }
    /// Poll the screen (no fixed sleeps) until `pred` holds or `timeout_s` passes.
    fn wait(&self, what: &str, timeout_s: u64, pred: impl Fn(&str) -> bool) -> String {
        let end = Instant::now() + Duration::from_secs(timeout_s);
        loop {
            let s = self.screen();
            if pred(&s) {
                return s;
            }
            assert!(Instant::now() < end, "timed out waiting for {what}; screen:\n{s}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        self.cmd(&["kill-server"]);
    }
}

fn rand_suffix() -> u128 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() % 1_000_000)
}

fn summary(path: &Path, timeout_s: u64, stderr: &Path) -> serde_json::Value {
    let end = Instant::now() + Duration::from_secs(timeout_s);
    loop {
        if let Ok(text) = std::fs::read_to_string(path)
            && let Ok(v) = serde_json::from_str(&text)
        {
            return v;
        }
        let err = std::fs::read_to_string(stderr).unwrap_or_default();
        assert!(Instant::now() < end, "no session summary at {}; stderr:\n{err}", path.display());
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn upright(screen: &str) -> bool {
    screen.lines().any(|l| l.contains("θ +3.14") || l.contains("θ -3.14") || l.contains("θ +3.13"))
}

#[test]
fn operator_swings_up_with_energy_shaping_lqr_then_estops() {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("summary.json");
    let (rrd, csv) = (dir.path().join("s.rrd"), dir.path().join("s.csv"));
    let cmd = format!(
        "{} console --controller lqr --summary {} --record {} --csv {}",
        env!("CARGO_BIN_EXE_pendulum"),
        sum.display(),
        rrd.display(),
        csv.display()
    );
    let Some(t) = Tmux::start("console::operator_swings_up_with_energy_shaping_lqr_then_estops", &cmd) else { return };
    t.wait("the console", 20, |s| s.contains("DISARMED"));
    // move the selection (›) up to energy shaping + LQR, reading the screen like a person
    for _ in 0..30 {
        if t.screen().lines().any(|l| l.contains("›") && l.contains("energy-shaping-lqr")) {
            break;
        }
        t.keys(&["Up"]);
    }
    t.keys(&["Enter"]);
    t.wait("the controller switch", 5, |s| s.contains("controller → energy-shaping-lqr"));
    t.keys(&["a"]);
    t.wait("ARMED", 5, |s| s.contains(" ARMED "));
    t.keys(&["s"]);
    t.wait("RUNNING", 5, |s| s.contains(" RUNNING "));
    let top = t.wait("the angle at the top", 30, upright);
    assert!(top.contains("(lqr)"), "LQR balances at the top:\n{top}");
    t.keys(&["Space"]);
    let es = t.wait("E-STOP", 5, |s| s.contains("E-STOP (estop) — motor disabled"));
    assert!(es.lines().last().unwrap_or("").contains("E-STOP"), "status bar shows E-STOP:\n{es}");
    t.keys(&["q"]);
    t.wait("exit", 10, |s| s.contains("__EXIT:"));
    let s = summary(&sum, 5, Path::new("/dev/null"));
    assert_eq!(s["motor_disabled"], true, "{s}");
    assert_eq!(s["fault"], "estop");
    assert_eq!(s["last_command_torque_nm"], 0.0);
    let events = s["events"].to_string();
    assert!(events.contains("controller → energy-shaping-lqr") && events.contains("TRIP: estop"), "{events}");
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert!(rows > 200, "the session was recorded as CSV ({rows} lines)");
    assert!(std::fs::metadata(&rrd).unwrap().len() > 10_000, "and as .rrd");
}

#[test]
fn killing_the_terminal_mid_run_disables_the_motor() {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("summary.json");
    let err = dir.path().join("stderr.txt");
    let csv = dir.path().join("s.csv");
    let cmd = format!(
        "{} console --summary {} --csv {} 2>{}",
        env!("CARGO_BIN_EXE_pendulum"),
        sum.display(),
        csv.display(),
        err.display()
    );
    let Some(t) = Tmux::start("console::killing_the_terminal_mid_run_disables_the_motor", &cmd) else { return };
    t.wait("the console", 20, |s| s.contains("DISARMED"));
    t.keys(&["a", "s"]);
    t.wait("RUNNING", 5, |s| s.contains(" RUNNING "));
    assert!(t.cmd(&["kill-server"]), "kill the tmux server: the pty closes, the console gets SIGHUP");
    let s = summary(&sum, 15, &err);
    assert_eq!(s["motor_disabled"], true, "{s}");
    let fault = s["fault"].as_str().unwrap_or_default().to_string();
    assert!(fault == "signal" || fault == "estop", "latched as an e-stop: {s}");
    assert_eq!(s["last_command_torque_nm"], 0.0);
    // The recording ends with the stop: the latched state and the motor disabled.
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let last: Vec<&str> = text.lines().last().unwrap().split(',').collect();
    assert_eq!(last[col("state")], "estop", "{last:?}");
    assert_eq!(last[col("motor_enabled")], "0", "the last row shows the motor disabled: {last:?}");
}

#[test]
fn without_a_terminal_it_points_to_run_and_script() {
    let o = Command::new(env!("CARGO_BIN_EXE_pendulum")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("not a TTY") && err.contains("pendulum run") && err.contains("pendulum script"), "{err}");
}

#[test]
fn planning_runs_in_the_background_and_its_trajectory_can_be_followed() {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("summary.json");
    let cmd = format!("{} console --summary {}", env!("CARGO_BIN_EXE_pendulum"), sum.display());
    let Some(t) = Tmux::start("console::planning_runs_in_the_background_and_its_trajectory_can_be_followed", &cmd)
    else {
        return;
    };
    t.wait("the console", 20, |s| s.contains("DISARMED"));
    t.keys(&["g"]);
    t.wait("the plan", 60, |s| s.contains("plan ready: 'plan:ilqr-swingup'"));
    for _ in 0..40 {
        if t.screen().lines().any(|l| l.contains("›") && l.contains("plan:ilqr-swingup")) {
            break;
        }
        t.keys(&["Down"]);
    }
    t.keys(&["Enter", "a", "s"]);
    t.wait("RUNNING the planned trajectory", 5, |s| s.contains(" RUNNING ") && s.contains("(tvlqr)"));
    t.wait("the angle at the top", 30, upright);
    t.keys(&["q"]);
    t.wait("exit", 10, |s| s.contains("__EXIT:0"));
    let s = summary(&sum, 5, Path::new("/dev/null"));
    assert_eq!(s["motor_disabled"], true);
    assert!(s["fault"].is_null(), "{s}");
}

/// A real pty whose other end goes away (no stderr redirect), 20 times in a row: the console
/// never aborts, and every time the summary says the motor ended disabled.
#[test]
fn losing_the_pty_disables_the_motor_every_time() {
    let dir = tempfile::tempdir().unwrap();
    for i in 0..20 {
        let sum = dir.path().join(format!("s{i}.json"));
        let o = Command::new("python3")
            .arg(crate::repo("tests/python/pty_hangup.py"))
            .args([env!("CARGO_BIN_EXE_pendulum"), sum.to_str().unwrap()])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&o.stdout);
        let r: serde_json::Value = serde_json::from_str(text.trim())
            .unwrap_or_else(|e| panic!("run {i}: {e}: {text}{}", String::from_utf8_lossy(&o.stderr)));
        assert_eq!(r["seen"], true, "run {i}: the console came up: {r}");
        assert_eq!(r["exited"], true, "run {i}: the console ended: {r}");
        assert!(r["signal"].is_null(), "run {i}: killed by a signal (abort is 6): {r}");
        assert_eq!(r["summary"]["motor_disabled"], true, "run {i}: {r}");
    }
}

/// Without a controlling terminal the console refuses before a session starts.
#[test]
fn without_a_controlling_terminal_the_console_refuses() {
    let o = Command::new("setsid")
        .args(["-w", env!("CARGO_BIN_EXE_pendulum"), "console"])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("needs a terminal"), "{err}");
}

/// The position-limit trap, as an operator meets it: hanging still two turns out (4π, beyond
/// the 3.5π default), the arm trips with θ, θ̇ and the bound in the log; reset, unwind (with
/// its confirmation), and the next arm holds.
#[test]
fn an_operator_unwinds_a_pendulum_trapped_beyond_the_position_limit() {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("summary.json");
    let cmd = format!(
        "{} console --controller lqr --set sim.theta0_rad=12.566370614359172 --set sim.disturbance_nm=0 --summary {}",
        env!("CARGO_BIN_EXE_pendulum"),
        sum.display()
    );
    let test = "console::an_operator_unwinds_a_pendulum_trapped_beyond_the_position_limit";
    let Some(t) = Tmux::start(test, &cmd) else { return };
    t.wait("the console", 20, |s| s.contains("DISARMED"));
    t.keys(&["a"]);
    let s = t.wait("the trip", 5, |s| s.contains("TRIP: position_limit"));
    assert!(s.contains("at θ +12.566 rad") && s.contains("(bound |θ| ≤ 10.99"), "{s}");
    t.wait("the stop", 5, |s| s.contains("motor disabled. Press r"));
    t.keys(&["r"]);
    t.wait("disarmed again", 5, |s| s.contains(" DISARMED "));
    t.keys(&["u"]);
    t.wait("the confirmation", 5, |s| s.contains("take 2 whole turn(s)"));
    t.keys(&["y"]);
    t.wait("the unwind", 5, |s| s.contains("unwound 2 turn(s)"));
    t.keys(&["a"]);
    t.wait("armed", 5, |s| s.contains(" ARMED "));
    t.keys(&["q"]);
    t.wait("exit", 10, |s| s.contains("__EXIT:"));
    let s = summary(&sum, 5, Path::new("/dev/null"));
    assert_eq!(s["motor_disabled"], true, "{s}");
}

/// The event log as an operator reads it: the hand-over from energy shaping to LQR and a kick
/// with its size appear with their times, PgUp scrolls back, and the whole log is copied into
/// the summary.
#[test]
fn the_event_log_shows_hand_overs_and_kicks_scrolls_and_lands_in_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("summary.json");
    let cmd = format!(
        "{} console --controller energy-shaping-lqr --summary {}",
        env!("CARGO_BIN_EXE_pendulum"),
        sum.display()
    );
    let test = "console::the_event_log_shows_hand_overs_and_kicks_scrolls_and_lands_in_the_summary";
    let Some(t) = Tmux::start(test, &cmd) else { return };
    t.wait("the console", 20, |s| s.contains("DISARMED"));
    t.keys(&["a", "s"]);
    t.wait("the hand-over", 20, |s| s.contains("hand-over energy_shaping → lqr"));
    t.keys(&["p"]);
    t.wait("the kick", 5, |s| s.contains("kick +0.80 N·m for 0.15 s"));
    t.keys(&["PageUp"]);
    t.wait("scrolled back", 5, |s| s.contains("Events (−3 lines"));
    t.keys(&["PageDown", "q"]);
    t.wait("exit", 10, |s| s.contains("__EXIT:"));
    let s = summary(&sum, 5, Path::new("/dev/null"));
    let log: Vec<String> = s["log"].as_array().unwrap().iter().map(|l| l.as_str().unwrap().to_string()).collect();
    assert!(log.iter().any(|l| l.contains("hand-over energy_shaping → lqr")), "{log:?}");
    assert!(log.iter().any(|l| l.contains("kick +0.80 N·m")), "{log:?}");
    assert!(log.iter().any(|l| l.contains("arm")), "{log:?}");
}

/// Live tuning as an operator does it: open the editor on the loaded LQR, set R to 2, apply
/// (validated and built like the file, switched in while disarmed, recorded), save it as a new
/// preset, close and arm; a bad value is refused in the editor.
#[test]
fn an_operator_tunes_the_loaded_preset_applies_and_saves_it() {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("summary.json");
    let cmd = format!(
        "cd {} && {} console --controller lqr --summary {}",
        dir.path().display(),
        env!("CARGO_BIN_EXE_pendulum"),
        sum.display()
    );
    let test = "console::an_operator_tunes_the_loaded_preset_applies_and_saves_it";
    let Some(t) = Tmux::start(test, &cmd) else { return };
    t.wait("the console", 20, |s| s.contains("DISARMED"));
    t.keys(&["t"]);
    t.wait("the editor", 5, |s| s.contains("Tune 'lqr'") && s.contains("q_diag[0]"));
    // the keys of lqr.toml in order: q_diag[0], q_diag[1], r
    t.keys(&["Down", "Down", "-", "1", "Enter", "A"]);
    t.wait("the refusal", 10, |s| s.contains("cannot load 'lqr (tuned: r = -1)'"));
    t.keys(&["2", "Enter", "A"]);
    t.wait("the tuned controller", 10, |s| s.contains("controller → lqr (tuned:") && s.contains("r = 2"));
    t.keys(&["W"]);
    t.wait("saved", 5, |s| s.contains("saved as"));
    assert!(dir.path().join("controllers/lqr-tuned.toml").is_file());
    t.keys(&["t", "a"]);
    t.wait("armed", 5, |s| s.contains(" ARMED "));
    t.keys(&["q"]);
    t.wait("exit", 10, |s| s.contains("__EXIT:"));
    let s = summary(&sum, 5, Path::new("/dev/null"));
    let log = s["log"].to_string();
    assert!(log.contains("controller → lqr (tuned: r = 2)"), "the diff against the file is recorded: {log}");
    let saved = std::fs::read_to_string(dir.path().join("controllers/lqr-tuned.toml")).unwrap();
    assert!(saved.contains("r = 2"), "{saved}");
}
