//! `pendulum virtual-motor --iface vcan0 [--profile P]`: the emulated AK80-6 with its
//! pendulum on a real (v)CAN interface, so a whole session can be dry-run over SocketCAN.
//! Runs in real time until `--duration` passes or it is interrupted (SIGINT/SIGTERM).

use super::CliError;
use super::common::{ProfileArgs, parse_seconds};
use crate::hardware::faults::FaultPlan;
use crate::hardware::socketcan_bus::SocketCanBus;
use crate::hardware::virtual_motor::{Clocking, VirtualMotor};
use clap::Args;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Arguments of `pendulum virtual-motor`.
#[derive(Debug, Clone, Args)]
pub struct VirtualMotorArgs {
    /// Profile (pendulum, motor variant, CAN id, initial state) and overrides.
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// The CAN interface to serve (default: the profile's motor.interface).
    #[arg(long)]
    pub iface: Option<String>,
    /// Stop after this many seconds (default: run until interrupted).
    #[arg(long, value_parser = parse_seconds)]
    pub duration: Option<f64>,
    /// Drop every k-th reply.
    #[arg(long, default_value_t = 0)]
    pub drop_every: u64,
    /// Stop replying after N frames (bus silence).
    #[arg(long)]
    pub silence_after: Option<u64>,
    /// Hold back every k-th reply and send it late.
    #[arg(long, default_value_t = 0)]
    pub late_every: u64,
    /// Corrupt every k-th reply (3-byte payload).
    #[arg(long, default_value_t = 0)]
    pub corrupt_every: u64,
    /// Put another motor's id into every k-th reply.
    #[arg(long, default_value_t = 0)]
    pub wrong_id_every: u64,
    /// Report error code CODE from frame N on, as N:CODE (e.g. 100:2 for OVER_CURRENT).
    #[arg(long, value_parser = parse_error_after)]
    pub error_after: Option<(u64, u8)>,
    /// Firmware command watchdog in ms (0: off).
    #[arg(long, default_value_t = 0)]
    pub watchdog_ms: u64,
}

fn parse_error_after(s: &str) -> Result<(u64, u8), String> {
    let bad = || format!("'{s}' is not N:CODE (frame count and error code 0–255, e.g. 100:2)");
    let (n, c) = s.split_once(':').ok_or_else(bad)?;
    Ok((n.trim().parse().map_err(|_| bad())?, c.trim().parse().map_err(|_| bad())?))
}

/// Run `pendulum virtual-motor`.
pub fn run(a: &VirtualMotorArgs) -> Result<ExitCode, CliError> {
    let profile = a.profile.load()?;
    let spec = profile.motor_spec().ok_or_else(|| CliError::Input("unknown motor model".into()))?;
    let mut spec = spec.clone();
    spec.axis_direction = profile.motor.direction;
    let iface = a.iface.clone().unwrap_or_else(|| profile.motor.interface.clone());
    let mut bus = SocketCanBus::open(&iface, &[u16::from(profile.motor.can_id)]).map_err(CliError::failed)?;
    let faults = FaultPlan {
        drop_every: a.drop_every,
        silence_after: a.silence_after,
        late_every: a.late_every,
        corrupt_every: a.corrupt_every,
        wrong_id_every: a.wrong_id_every,
        error_code_after: a.error_after,
    };
    let mut vm =
        VirtualMotor::new(spec.clone(), profile.motor.can_id, profile.pendulum, profile.sim.x0).with_faults(faults);
    if a.watchdog_ms > 0 {
        vm = vm.with_watchdog(Duration::from_millis(a.watchdog_ms));
    }
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM, signal_hook::consts::SIGHUP] {
        signal_hook::flag::register(sig, stop.clone()).map_err(CliError::failed)?;
    }
    if let Some(d) = a.duration {
        let s = stop.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs_f64(d));
            s.store(true, Ordering::Relaxed);
        });
    }
    errln!("virtual {} (id {}) on {iface}: serving", spec.name, profile.motor.can_id);
    vm.serve(&mut bus, Clocking::RealTime, &stop).map_err(CliError::failed)?;
    let c = vm.stored_command();
    errln!(
        "virtual motor: {} frames served, final θ = {:.4} rad, motor mode {}, stored command kp {:.3} kd {:.3} τ {:.4}",
        vm.frames(),
        vm.state().theta_rad,
        if vm.motor_mode() { "ON" } else { "off" },
        c.kp,
        c.kd,
        c.torque_nm
    );
    Ok(ExitCode::SUCCESS)
}
