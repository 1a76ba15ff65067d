//! Pre-flight checks before a session drives the motor (`pendulum preflight`, and `run`,
//! `script` and the console before the first arm on the can and virtual backends). Each
//! check has a name, a verdict, the measured value and the bound it was held to; the whole
//! passes iff every check passes.
//!
//! | check | passes when |
//! |---|---|
//! | `interface` | the CAN interface is up, at 1 Mbit/s where it reports a bitrate (vcan has none); the in-process bus and the simulated motor always |
//! | `motor answers` | the profile's CAN id replies within the enable timeout |
//! | `variant plausible` | ten reads at rest decode inside the variant's ranges (none at a range edge), positions agree within 0.02 rad, \|θ̇\| < 0.05 rad/s |
//! | `at rest near zero` | \|θ\| ≤ 0.1 rad and \|θ̇\| < 0.05 rad/s (hanging still at the zero) |
//! | `position limit` | \|θ\| < `safety.max_position_rad` |
//! | `profile within variant` | torque limit ≤ peak, `max_velocity_rad_s` ≤ v_max, kp ≤ kp_max, kd ≤ kd_max |
//! | `controller` | the `--controller` preset builds, and a trajectory it follows stays within the torque and velocity limits |
//! | `link round trip` | p99 of the reads' round trips < the loop period |
//! | `real-time scheduling` | SCHED_FIFO obtained on a probe thread when `loop.realtime` asks for it |
//! | `recording space` | the recording directory is writable with room for the session's recording |
//! | `motor command timeout` | always passes: reports the firmware's own command timeout, or that it has none |

use super::BringUpMotor;
use crate::config::{MotorBackend, Profile};
use crate::controllers::build::{build_controller, resolve_preset};
use crate::controllers::preset::{Preset, PresetSpec};
use crate::planners::check_limits;
use std::path::{Path, PathBuf};

/// One check.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Check {
    /// Name (stable, for scripts).
    pub name: &'static str,
    /// Verdict.
    pub pass: bool,
    /// What was measured.
    pub value: String,
    /// What it was held to.
    pub bound: String,
}

/// The result of all checks.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Preflight {
    /// The checks, in order.
    pub checks: Vec<Check>,
    /// True iff every check passed.
    pub pass: bool,
}

impl Preflight {
    /// The checks as a table, one per line (`PASS name  value   [bound]`), and the verdict.
    pub fn table(&self) -> String {
        let w = self.checks.iter().map(|c| c.name.chars().count()).max().unwrap_or(0);
        let mut s = String::new();
        for c in &self.checks {
            s += &format!("{} {:<w$}  {}   [{}]\n", if c.pass { "PASS" } else { "FAIL" }, c.name, c.value, c.bound);
        }
        s += if self.pass { "pre-flight: all checks pass\n" } else { "pre-flight: FAILED\n" };
        s
    }

    /// The failed checks, one line each.
    pub fn failures(&self) -> Vec<String> {
        self.checks.iter().filter(|c| !c.pass).map(|c| format!("{}: {} ({})", c.name, c.value, c.bound)).collect()
    }
}

/// What the checks are run for.
#[derive(Debug, Clone, Default)]
pub struct PreflightInputs {
    /// The controller preset the session will run (`None`: not checked).
    pub controller: Option<String>,
    /// Where the recording goes (`None`: the session records nothing).
    pub recording_dir: Option<PathBuf>,
    /// The session's length, s, for the recording's size.
    pub duration_s: f64,
}

/// Reads taken at rest.
pub const REST_READS: usize = 10;
/// |θ̇| accepted at rest, rad/s.
pub const REST_VELOCITY_RAD_S: f64 = 0.05;
/// |θ| accepted as "near zero", rad.
pub const NEAR_ZERO_RAD: f64 = 0.1;
/// Spread of the rest positions accepted, rad.
pub const POSITION_SPREAD_RAD: f64 = 0.02;
/// Bytes a sample takes in an `.rrd` plus a CSV (generous).
pub const RECORDING_BYTES_PER_SAMPLE: f64 = 400.0;

fn check(name: &'static str, pass: bool, value: impl Into<String>, bound: impl Into<String>) -> Check {
    Check { name, pass, value: value.into(), bound: bound.into() }
}

/// Run every check on `m` (disabled before and after: the checks only read).
pub fn run_preflight(m: &mut BringUpMotor, profile: &Profile, inputs: &PreflightInputs) -> Preflight {
    let mut checks = vec![interface(profile, m.backend())];
    let first = m.read();
    checks.push(match &first {
        Ok(s) => check(
            "motor answers",
            true,
            format!("id {} replied in {:.2} ms", m.can_id(), s.round_trip_s * 1e3),
            "a reply with the profile's id",
        ),
        Err(e) => check("motor answers", false, format!("id {}: {e}", m.can_id()), "a reply with the profile's id"),
    });
    let reads: Vec<_> = if first.is_ok() { (0..REST_READS).map(|_| m.read()).collect() } else { Vec::new() };
    checks.push(plausible(m, &reads));
    let states: Vec<_> = reads.iter().filter_map(|r| r.as_ref().ok()).collect();
    // the checks below need every read: one answer in ten says nothing about rest or the link
    let last = if states.len() == REST_READS { states.last().copied() } else { None };
    checks.push(match last {
        Some(s) => check(
            "at rest near zero",
            s.pos_rad.abs() <= NEAR_ZERO_RAD && s.vel_rad_s.abs() < REST_VELOCITY_RAD_S,
            format!("θ {:+.4} rad, θ̇ {:+.4} rad/s", s.pos_rad, s.vel_rad_s),
            format!(
                "|θ| ≤ {NEAR_ZERO_RAD} rad, |θ̇| < {REST_VELOCITY_RAD_S} rad/s (zero it with `pendulum motor zero`)"
            ),
        ),
        None => {
            check("at rest near zero", false, format!("{} of {REST_READS} reads answered", states.len()), "every read")
        }
    });
    checks.push(match last {
        Some(s) => check(
            "position limit",
            s.pos_rad.abs() < profile.safety.max_position_rad,
            format!("|θ| {:.4} rad", s.pos_rad.abs()),
            format!("< safety.max_position_rad = {:.4} rad", profile.safety.max_position_rad),
        ),
        None => {
            check("position limit", false, format!("{} of {REST_READS} reads answered", states.len()), "every read")
        }
    });
    checks.push(within_variant(profile, m));
    if let Some(c) = &inputs.controller {
        checks.push(controller(profile, c));
    }
    checks.push(round_trip(profile, &states));
    checks.push(realtime(profile));
    checks.push(recording_space(profile, inputs));
    checks.push(command_timeout(profile, m.backend()));
    let pass = checks.iter().all(|c| c.pass);
    Preflight { checks, pass }
}

/// The pre-flight of a motor that could not even be opened (e.g. no such CAN interface): the
/// interface check and a failed `motor answers` with the reason.
pub fn preflight_unopened(profile: &Profile, backend: MotorBackend, why: &str) -> Preflight {
    let checks = vec![
        interface(profile, backend),
        check("motor answers", false, format!("not opened: {why}"), "a reply with the profile's id"),
    ];
    Preflight { checks, pass: false }
}

fn interface(profile: &Profile, backend: MotorBackend) -> Check {
    const NAME: &str = "interface";
    match backend {
        MotorBackend::Sim => check(NAME, true, "the simulated motor (no bus)", "—"),
        MotorBackend::Virtual => check(NAME, true, "the in-process virtual bus", "—"),
        MotorBackend::Can => {
            let iface = &profile.motor.interface;
            let bound = format!("{iface} up, at 1 Mbit/s where it reports a bitrate");
            let flags = std::fs::read_to_string(format!("/sys/class/net/{iface}/flags"));
            let up = flags.ok().and_then(|f| u32::from_str_radix(f.trim().trim_start_matches("0x"), 16).ok());
            match up {
                None => check(NAME, false, format!("{iface}: no such interface"), bound),
                Some(f) if f & 1 == 0 => check(
                    NAME,
                    false,
                    format!("{iface} is down (sudo ip link set {iface} up type can bitrate 1000000)"),
                    bound,
                ),
                Some(_) => match bitrate(iface) {
                    Some(b) => check(NAME, b == 1_000_000, format!("{iface} up at {b} bit/s"), bound),
                    None => check(NAME, true, format!("{iface} up (no bitrate reported: vcan)"), bound),
                },
            }
        }
    }
}

/// The bitrate `ip -details -json link show` reports for a CAN interface.
fn bitrate(iface: &str) -> Option<u64> {
    let out =
        std::process::Command::new("ip").args(["-details", "-json", "link", "show", "dev", iface]).output().ok()?;
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    v.get(0)?.get("linkinfo")?.get("info_data")?.get("bittiming")?.get("bitrate")?.as_u64()
}

fn plausible(m: &BringUpMotor, reads: &[Result<crate::actuator::MotorState, crate::actuator::HwError>]) -> Check {
    const NAME: &str = "variant plausible";
    let spec = m.spec();
    let bound = format!(
        "{REST_READS} reads decode inside {} (|p| < {}, |v| < {}, |τ| < {}), spread ≤ {POSITION_SPREAD_RAD} rad, |θ̇| < \
         {REST_VELOCITY_RAD_S}",
        spec.name, spec.p_max_rad, spec.v_max_rad_s, spec.t_max_nm
    );
    if reads.is_empty() {
        return check(NAME, false, "no reading", bound);
    }
    if let Some(Err(e)) = reads.iter().find(|r| r.is_err()) {
        let bad = reads.iter().filter(|r| r.is_err()).count();
        return check(NAME, false, format!("{bad} of {} reads failed: {e}", reads.len()), bound);
    }
    let s: Vec<_> = reads.iter().filter_map(|r| r.as_ref().ok()).collect();
    let edge = s.iter().any(|x| {
        x.pos_rad.abs() >= spec.p_max_rad || x.vel_rad_s.abs() >= spec.v_max_rad_s || x.torque_nm.abs() >= spec.t_max_nm
    });
    let (lo, hi) =
        s.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x.pos_rad), hi.max(x.pos_rad)));
    let vmax = s.iter().fold(0.0_f64, |m, x| m.max(x.vel_rad_s.abs()));
    let pass = !edge && hi - lo <= POSITION_SPREAD_RAD && vmax < REST_VELOCITY_RAD_S;
    let value = format!(
        "{} reads, spread {:.4} rad, max |θ̇| {vmax:.4} rad/s{}",
        s.len(),
        hi - lo,
        if edge { ", a value at a range edge (another variant?)" } else { "" }
    );
    check(NAME, pass, value, bound)
}

fn within_variant(profile: &Profile, m: &BringUpMotor) -> Check {
    let spec = m.spec();
    let (tl, v, kp, kd) =
        (profile.torque_limit.nm(), profile.safety.max_velocity_rad_s, profile.motor.kp, profile.motor.kd);
    let pass = tl <= spec.peak_torque_nm && v <= spec.v_max_rad_s && kp <= spec.kp_max && kd <= spec.kd_max;
    check(
        "profile within variant",
        pass,
        format!("τmax {tl} N·m, v {v} rad/s, kp {kp}, kd {kd}"),
        format!(
            "≤ {} N·m, ≤ {} rad/s, ≤ {}, ≤ {} ({})",
            spec.peak_torque_nm, spec.v_max_rad_s, spec.kp_max, spec.kd_max, spec.name
        ),
    )
}

fn controller(profile: &Profile, name: &str) -> Check {
    const NAME: &str = "controller";
    let bound = "builds; a followed trajectory within the torque and velocity limits";
    if let Err(e) = build_controller(name, profile) {
        return check(NAME, false, format!("'{name}': {e}"), bound);
    }
    let traj = resolve_preset(name, None).ok().and_then(|p| Preset::load(&p).ok()).and_then(|p| match &p.spec {
        PresetSpec::OpenLoop { trajectory, .. }
        | PresetSpec::Pid { trajectory, .. }
        | PresetSpec::Tvlqr { trajectory, .. }
        | PresetSpec::OpenLoopLqr { trajectory, .. } => Some(trajectory.clone()),
        _ => None,
    });
    let Some(path) = traj else { return check(NAME, true, format!("'{name}' builds"), bound) };
    match crate::traj::read_csv(&path) {
        Ok(t) => {
            let l = check_limits(&t, profile.torque_limit.nm(), profile.safety.max_velocity_rad_s);
            check(
                NAME,
                l.within_limits,
                format!(
                    "'{name}' builds; its trajectory: max |τ| {:.3} N·m, max |θ̇| {:.3} rad/s",
                    l.max_abs_torque_nm, l.max_abs_vel_rad_s
                ),
                format!("≤ {} N·m, ≤ {} rad/s", l.torque_limit_nm, l.velocity_limit_rad_s),
            )
        }
        Err(e) => check(NAME, false, format!("{}: {e}", path.display()), bound),
    }
}

fn round_trip(profile: &Profile, states: &[&crate::actuator::MotorState]) -> Check {
    const NAME: &str = "link round trip";
    let period = profile.loop_.period_s();
    let bound = format!("p99 < the loop period {:.3} ms", period * 1e3);
    if states.len() < REST_READS {
        return check(NAME, false, format!("{} of {REST_READS} reads answered", states.len()), bound);
    }
    let mut rtt: Vec<f64> = states.iter().map(|s| s.round_trip_s).collect();
    rtt.sort_by(f64::total_cmp);
    let p99 = rtt[((rtt.len() as f64 - 1.0) * 0.99).round() as usize];
    check(NAME, p99 < period, format!("p99 {:.3} ms over {} reads", p99 * 1e3, rtt.len()), bound)
}

fn realtime(profile: &Profile) -> Check {
    const NAME: &str = "real-time scheduling";
    if !profile.loop_.realtime {
        return check(NAME, true, "not asked (loop.realtime = false)", "SCHED_FIFO when loop.realtime");
    }
    let got = std::thread::spawn(crate::runtime::realtime::try_realtime)
        .join()
        .unwrap_or_else(|_| Err("probe panicked".into()));
    match got {
        Ok(()) => check(NAME, true, "SCHED_FIFO obtained", "SCHED_FIFO when loop.realtime"),
        Err(e) => check(
            NAME,
            false,
            format!("refused: {e} (needs CAP_SYS_NICE: sudo setcap cap_sys_nice+ep $(which pendulum))"),
            "SCHED_FIFO when loop.realtime",
        ),
    }
}

fn recording_space(profile: &Profile, inputs: &PreflightInputs) -> Check {
    const NAME: &str = "recording space";
    let Some(dir) = &inputs.recording_dir else {
        return check(NAME, true, "not recording", "—");
    };
    let need = profile.loop_.rate_hz * inputs.duration_s * RECORDING_BYTES_PER_SAMPLE;
    let bound = format!(
        "{} writable, ≥ {:.1} MB free ({} s at {} Hz)",
        dir.display(),
        need / 1e6,
        inputs.duration_s,
        profile.loop_.rate_hz
    );
    if let Err(e) = std::fs::create_dir_all(dir) {
        return check(NAME, false, format!("{}: {e}", dir.display()), bound);
    }
    let probe = dir.join(format!(".preflight-{}", std::process::id()));
    if let Err(e) = std::fs::write(&probe, b"") {
        return check(NAME, false, format!("{} is not writable: {e}", dir.display()), bound);
    }
    let _ = std::fs::remove_file(&probe);
    match free_bytes(dir) {
        Some(free) => check(NAME, free as f64 >= need, format!("{:.1} MB free", free as f64 / 1e6), bound),
        None => check(NAME, true, "writable (free space unknown)", bound),
    }
}

/// Free bytes for an unprivileged user on the filesystem of `dir`.
fn free_bytes(dir: &Path) -> Option<u64> {
    let s = rustix::fs::statvfs(dir).ok()?;
    Some(s.f_bavail.saturating_mul(s.f_frsize))
}

fn command_timeout(profile: &Profile, backend: MotorBackend) -> Check {
    const NAME: &str = "motor command timeout";
    let value = match backend {
        MotorBackend::Virtual if profile.virtual_.watchdog_ms > 0 => {
            format!(
                "the emulated firmware zeroes the command after {} ms without a frame",
                profile.virtual_.watchdog_ms
            )
        }
        MotorBackend::Sim => "none (simulated motor)".into(),
        _ => format!(
            "none: the {} firmware keeps its last command; the host's reply timeout ({} ms) and stop sequence guard it",
            profile.motor.model,
            profile.safety.reply_timeout_s * 1e3
        ),
    };
    check(NAME, true, value, "reported")
}

/// A session's motor after its pre-flight.
pub struct Cleared {
    /// The motor, ready for the session.
    pub opened: super::OpenedMotor,
    /// The pre-flight (`None` on the simulated motor: there is no bench to check).
    pub preflight: Option<Preflight>,
    /// The operator armed despite failed checks (`--override-preflight`).
    pub overridden: bool,
}

/// The pre-flight failed and was not overridden: nothing was armed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PreflightRefusal {
    /// Some checks failed.
    #[error(
        "pre-flight failed, nothing was armed (the motor is disabled): {}; fix them, or add --override-preflight \
         to arm anyway (recorded)",
        .0.failures().join("; ")
    )]
    Failed(Preflight),
    /// The motor could not be opened.
    #[error("{0}")]
    Open(#[from] super::SessionError),
}

/// Open the profile's motor on `backend` for a session: on the can and virtual backends the
/// pre-flight runs first and a failure refuses (the motor closed, disabled) unless
/// `override_failures`; the simulated motor opens directly.
pub fn open_checked(
    profile: &Profile,
    backend: MotorBackend,
    x0: Option<crate::plant::State>,
    inputs: &PreflightInputs,
    override_failures: bool,
) -> Result<Cleared, PreflightRefusal> {
    if backend == MotorBackend::Sim {
        return Ok(Cleared { opened: super::open_motor(profile, backend, x0)?, preflight: None, overridden: false });
    }
    let mut m = match BringUpMotor::open(profile, backend, x0) {
        Ok(m) => m,
        Err(e @ super::SessionError::Bus { .. }) => {
            return Err(PreflightRefusal::Failed(preflight_unopened(profile, backend, &e.to_string())));
        }
        Err(e) => return Err(e.into()),
    };
    let p = run_preflight(&mut m, profile, inputs);
    if !p.pass && !override_failures {
        m.close();
        return Err(PreflightRefusal::Failed(p));
    }
    let overridden = !p.pass;
    Ok(Cleared { opened: m.into_opened(), preflight: Some(p), overridden })
}
