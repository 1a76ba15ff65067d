//! `pendulum motor encode|decode`: the MIT command and reply codecs, for bench debugging; the
//! bring-up tools `status|enable|disable|zero|profile` are in [`super::motor_tools`].
//!
//! `encode` prints the 8 command bytes exactly as the driver puts them on the wire (the
//! variant's axis direction applied, values clamped to its ranges, with a note on stderr
//! when something was clamped, the torque rounded towards zero so the motor never decodes
//! more than asked; `--reference` prints the reference driver's bit-exact truncation); `decode` prints position, velocity and torque (and
//! temperature and error code for 8-byte replies) as the driver reads them.

use super::CliError;
use crate::actuator::{MotorCommand, MotorSpec};
use crate::hardware::decode_reply;
use crate::hardware::protocol::{encode_command, encode_command_bounded};
use clap::{Args, Subcommand};
use serde_json::json;
use std::process::ExitCode;

/// Arguments of `pendulum motor`.
#[derive(Debug, Clone, Args)]
pub struct MotorArgs {
    /// encode or decode.
    #[command(subcommand)]
    pub action: MotorAction,
}

/// The motor tools.
#[derive(Debug, Clone, Subcommand)]
pub enum MotorAction {
    /// Print the 8 command bytes for P V KP KD TAU (rad, rad/s, N·m/rad, N·m·s/rad, N·m).
    #[command(allow_negative_numbers = true)]
    Encode {
        /// Desired position, rad.
        p: f64,
        /// Desired velocity, rad/s.
        v: f64,
        /// Position gain.
        kp: f64,
        /// Velocity gain.
        kd: f64,
        /// Feed-forward torque, N·m.
        tau: f64,
        /// Motor variant (a file stem in hardware/motors/).
        #[arg(long, default_value = "ak80-6-v1p1")]
        motor: String,
        /// The reference driver's bytes (truncation in code space, which can decode one LSB
        /// above the requested torque) instead of the driver's bounded rounding.
        #[arg(long)]
        reference: bool,
    },
    /// Decode a 6- or 8-byte reply given in hex ("01 85 20 80 07 FF", "018520 8007ff", "01:85:…").
    Decode {
        /// The reply bytes in hex (may be split over several arguments).
        #[arg(required = true, num_args = 1..)]
        hex: Vec<String>,
        /// Motor variant.
        #[arg(long, default_value = "ak80-6-v1p1")]
        motor: String,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Read the motor's state without entering motor mode: id, position, velocity, torque,
    /// temperature and error code where the variant reports them, round-trip time.
    Status(super::motor_tools::ToolArgs),
    /// Enable with the safe sequence, hold zero torque while printing the replies, then disable.
    Enable {
        /// Profile, backend flags, `--json`.
        #[command(flatten)]
        tool: super::motor_tools::ToolArgs,
        /// How long to hold zero torque, s.
        #[arg(long, default_value_t = 1.0, value_parser = super::motor_tools::parse_hold)]
        hold: f64,
    },
    /// The disable sequence (zero command, exit motor mode), verified by the replies.
    Disable(super::motor_tools::ToolArgs),
    /// Set the encoder zero at the current pose (refused while the pendulum moves) and verify it.
    Zero(super::motor_tools::ToolArgs),
    /// Take whole turns off the angle for good: re-zero at a rest whole turns from the zero
    /// (refused while moving or off a whole turn).
    Unwind(super::motor_tools::ToolArgs),
    /// The link profiler: N zero-torque exchanges as fast as possible; rate, round trip, misses.
    Profile {
        /// Profile, backend flags, `--json`.
        #[command(flatten)]
        tool: super::motor_tools::ToolArgs,
        /// Exchanges to send.
        #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
        exchanges: u64,
    },
}

fn spec(name: &str) -> Result<&'static MotorSpec, CliError> {
    MotorSpec::by_name(name).ok_or_else(|| {
        CliError::Input(format!("--motor '{name}' is not a known motor (accepted: {})", MotorSpec::names().join(", ")))
    })
}

/// Parse hex bytes, ignoring spaces, colons and an optional 0x prefix per group.
pub fn parse_hex(parts: &[String]) -> Result<Vec<u8>, CliError> {
    let joined: String = parts
        .iter()
        .map(|p| p.trim_start_matches("0x"))
        .collect::<String>()
        .chars()
        .filter(|c| !matches!(c, ' ' | ':' | '-' | ','))
        .collect();
    if !joined.len().is_multiple_of(2) || !joined.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(CliError::Input(format!(
            "'{}' is not a sequence of hex bytes (e.g. 01 85 20 80 07 FF)",
            parts.join(" ")
        )));
    }
    (0..joined.len()).step_by(2).map(|i| u8::from_str_radix(&joined[i..i + 2], 16).map_err(CliError::input)).collect()
}

/// Run `pendulum motor`.
pub fn run(a: &MotorArgs) -> Result<ExitCode, CliError> {
    use super::motor_tools as tools;
    match &a.action {
        MotorAction::Status(t) => return tools::status(t),
        MotorAction::Enable { tool, hold } => return tools::enable(tool, *hold),
        MotorAction::Disable(t) => return tools::disable(t),
        MotorAction::Zero(t) => return tools::zero(t),
        MotorAction::Unwind(t) => return tools::unwind(t),
        MotorAction::Profile { tool, exchanges } => return tools::profile(tool, *exchanges),
        MotorAction::Encode { p, v, kp, kd, tau, motor, reference } => {
            let s = spec(motor)?;
            for (name, x) in [("P", p), ("V", v), ("KP", kp), ("KD", kd), ("TAU", tau)] {
                if !x.is_finite() {
                    return Err(CliError::Input(format!("{name} = {x} is not a finite number")));
                }
            }
            let ranges = [("P", *p, s.p_max_rad), ("V", *v, s.v_max_rad_s), ("TAU", *tau, s.t_max_nm)];
            for (name, x, max) in ranges {
                if x.abs() > max {
                    errln!("note: {name} = {x} is outside ±{max} of {} and is clamped", s.name);
                }
            }
            for (name, x, max) in [("KP", *kp, s.kp_max), ("KD", *kd, s.kd_max)] {
                if !(0.0..=max).contains(&x) {
                    errln!("note: {name} = {x} is outside 0…{max} of {} and is clamped", s.name);
                }
            }
            let cmd = MotorCommand { pos_rad: *p, vel_rad_s: *v, kp: *kp, kd: *kd, torque_nm: *tau };
            let bytes = if *reference { encode_command(&cmd, s) } else { encode_command_bounded(&cmd, s) };
            outln!("{}", bytes.iter().map(|b| format!("{b:02X}")).collect::<Vec<_>>().join(" "));
        }
        MotorAction::Decode { hex, motor, json } => {
            let s = spec(motor)?;
            let data = parse_hex(hex)?;
            let r = decode_reply(&data, s).map_err(CliError::input)?;
            if *json {
                let v = json!({
                    "motor_id": r.motor_id, "pos_rad": r.pos_rad, "vel_rad_s": r.vel_rad_s, "torque_nm": r.torque_nm,
                    "temperature_c": r.temperature_c, "error_code": r.error_code, "motor": s.name,
                });
                outln!("{v}");
            } else {
                out!(
                    "motor {}  pos {:.6} rad  vel {:.6} rad/s  torque {:.6} N·m",
                    r.motor_id,
                    r.pos_rad,
                    r.vel_rad_s,
                    r.torque_nm
                );
                if let (Some(t), Some(f)) = (r.temperature_c, r.fault()) {
                    out!("  temperature {t:.0} °C  error {f}");
                }
                outln!();
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_forms() {
        let want = vec![0x01, 0x85, 0x20, 0x80, 0x07, 0xFF];
        assert_eq!(parse_hex(&["01 85 20 80 07 FF".into()]).unwrap(), want);
        assert_eq!(parse_hex(&["018520".into(), "8007ff".into()]).unwrap(), want);
        assert_eq!(parse_hex(&["01:85:20:80:07:FF".into()]).unwrap(), want);
        assert!(parse_hex(&["0x1".into()]).is_err());
        assert!(parse_hex(&["zz".into()]).unwrap_err().to_string().contains("not a sequence of hex bytes"));
    }
}
