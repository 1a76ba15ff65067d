//! The validated bench profile: pendulum, motor, loop, safety envelope, simulated motor and
//! recording settings. See `docs/profiles.md` for every key and its accepted range.

use super::check::Bound;
use super::check::{Locator, integer, invalid, number, required};
use super::error::ConfigError;
use super::overrides::Override;
use super::raw::{Field, RawProfile};
use super::source::SourceText;
use crate::actuator::spec::MotorSpec;
use crate::actuator::{TorqueEnvelope, TorqueLimit};
use crate::plant::{PendulumParams, ReferencePlant, Scheme, State};
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The built-in simulation profile (`profiles/sim.toml`), so `pendulum` works anywhere.
pub const BUILTIN_SIM_PROFILE: &str = include_str!("../../profiles/sim.toml");

/// Which motor backend a session drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MotorBackend {
    /// The simulated pendulum.
    Sim,
    /// The real motor over SocketCAN.
    Can,
    /// The AK80-6 firmware emulator on an in-process CAN bus, through the real driver and
    /// codec (`[virtual]`): the CAN path without hardware.
    Virtual,
}

impl MotorBackend {
    /// The profile's spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            MotorBackend::Sim => "sim",
            MotorBackend::Can => "can",
            MotorBackend::Virtual => "virtual",
        }
    }
}

/// `[motor]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotorConfig {
    /// Backend.
    pub backend: MotorBackend,
    /// Motor variant (see `hardware/motors/`).
    pub model: String,
    /// CAN interface name.
    pub interface: String,
    /// CAN id, 0–127.
    pub can_id: u8,
    /// Axis direction, +1 or −1 (default: the variant's).
    pub direction: i8,
    /// Motor-side position gain for controllers that output a desired position.
    pub kp: f64,
    /// Motor-side velocity gain for controllers that output a desired velocity.
    pub kd: f64,
}

/// `[loop]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoopConfig {
    /// Control rate, Hz.
    pub rate_hz: f64,
    /// Ask the OS for real-time (SCHED_FIFO) scheduling of the control thread.
    pub realtime: bool,
}

impl LoopConfig {
    /// The control period, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

/// `[safety]`: the envelope the runtime enforces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SafetyLimits {
    /// Trip above this |θ̇|, rad/s.
    pub max_velocity_rad_s: f64,
    /// Trip above this |θ| (multi-turn), rad.
    pub max_position_rad: f64,
    /// Trip after this many consecutive missed replies.
    pub max_missed_replies: u32,
    /// How long to wait for a reply, s.
    pub reply_timeout_s: f64,
    /// Trip after this many consecutive deadline overruns.
    pub max_overruns: u32,
    /// kd of the damping stop after a trip.
    pub stop_damping_kd: f64,
    /// Duration of the damping stop, s.
    pub stop_damping_s: f64,
    /// Trip when the RMS torque over `rms_window_s` exceeds this (the motor's continuous
    /// rating by default), N·m; a warning from [`RMS_WARNING_SHARE`] of it.
    pub rms_torque_limit_nm: f64,
    /// Window of the RMS (thermal) torque estimate, s.
    pub rms_window_s: f64,
    /// The shadow model compares its prediction with the measurement every this long, s.
    pub shadow_window_s: f64,
    /// The shadow model's RMS angle residual above which the session warns, rad.
    pub shadow_warn_rad: f64,
    /// The predictive guard's horizon, s (0: off).
    pub guard_horizon_s: f64,
}

/// The share of `rms_torque_limit_nm` above which the thermal estimate warns.
pub const RMS_WARNING_SHARE: f64 = 0.9;

/// `[sim]`: the simulated motor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimMotorConfig {
    /// Scheme of the simulated plant.
    pub integrator: Scheme,
    /// Scheme substeps per loop period.
    pub substeps: u32,
    /// Quantise replies like the CAN encoding.
    pub quantize: bool,
    /// Reply delay, loop periods.
    pub reply_delay_ticks: u32,
    /// Initial state of the simulated pendulum.
    pub x0: State,
    /// Sensor noise and disturbance (`None`: not set in the profile; the console's dry runs
    /// then use [`SimNoise::CONSOLE_DEFAULT`], everything else none).
    pub noise: Option<SimNoise>,
    /// The simulated pendulum when it differs from `[pendulum]` (`sim.mass_kg`,
    /// `sim.damping_nms`, `sim.coulomb_nm`): a model mismatch the controllers and the shadow
    /// model do not know about. `None`: the profile's pendulum.
    pub plant: Option<PendulumParams>,
}

/// The simulated motor's imperfections: Gaussian noise on the replied angle and velocity and a
/// random external torque held for each period (seeded: reproducible).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimNoise {
    /// σ of the angle noise, rad.
    pub pos_rad: f64,
    /// σ of the velocity noise, rad/s.
    pub vel_rad_s: f64,
    /// σ of the disturbance torque, N·m.
    pub disturbance_nm: f64,
    /// Seed of the stream.
    pub seed: u32,
}

impl SimNoise {
    /// What the console's dry runs add unless the profile says otherwise: 0.5 mrad of angle
    /// noise, 5 mrad/s of velocity noise (below the AK80-6's 11 mrad/s velocity step, so the
    /// rest checks of reset, unwind and zero still pass at rest) and 0.02 N·m of disturbance —
    /// enough that an unpowered pendulum balanced at the top falls, as a real one does.
    pub const CONSOLE_DEFAULT: SimNoise = SimNoise { pos_rad: 0.0005, vel_rad_s: 0.005, disturbance_nm: 0.02, seed: 0 };
}

/// `[console]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConsoleConfig {
    /// How long building a controller (⏎ on a preset) may take before the console gives up
    /// on it, s; the keys and signals are never blocked by it.
    pub build_budget_s: f64,
}

/// `[recording]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingConfig {
    /// Directory for recordings.
    pub directory: PathBuf,
}

/// A validated bench profile.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Profile {
    /// Profile name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The pendulum model (controllers' model; the simulated plant by default).
    pub pendulum: PendulumParams,
    /// The actuator's torque limit (`[pendulum] torque_limit_nm`): the controllers' clamp, the
    /// motor loop's bound and the simulated plant's clip.
    #[serde(rename = "torque_limit_nm")]
    pub torque_limit: TorqueLimit,
    /// The inertia as written (None = m·l²).
    pub inertia_given_kgm2: Option<f64>,
    /// Motor.
    pub motor: MotorConfig,
    /// Loop.
    #[serde(rename = "loop")]
    pub loop_: LoopConfig,
    /// Safety envelope.
    pub safety: SafetyLimits,
    /// Simulated motor.
    pub sim: SimMotorConfig,
    /// The firmware emulator of the virtual backend.
    #[serde(rename = "virtual")]
    pub virtual_: super::virtual_section::VirtualConfig,
    /// The controllers' velocity estimate.
    pub estimation: super::estimation::Estimation,
    /// Recording.
    pub recording: RecordingConfig,
    /// Console.
    pub console: ConsoleConfig,
    /// Where it was loaded from (not part of the hash).
    #[serde(skip)]
    pub source: String,
    /// Overrides applied (not part of the hash; their effect is).
    #[serde(skip)]
    pub overrides: Vec<String>,
}

struct Ctx<'a> {
    src: &'a SourceText,
    overridden: HashMap<String, String>,
}

impl Locator for Ctx<'_> {
    fn locate(&self, field: &str, span: &std::ops::Range<usize>) -> String {
        match self.overridden.get(field) {
            Some(text) => format!("--set {text}"),
            None => self.src.locate(span),
        }
    }
    fn file(&self) -> &str {
        &self.src.name
    }
}

impl Profile {
    /// Load a profile file and apply overrides.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<Self, ConfigError> {
        Self::from_source(&SourceText::read(path)?, overrides)
    }

    /// The built-in simulation profile with overrides.
    pub fn builtin_sim(overrides: &[Override]) -> Result<Self, ConfigError> {
        Self::from_source(&SourceText::inline("<built-in profiles/sim.toml>", BUILTIN_SIM_PROFILE), overrides)
    }

    /// Load `path`, or the built-in sim profile when `None`.
    pub fn load_or_builtin(path: Option<&Path>, overrides: &[Override]) -> Result<Self, ConfigError> {
        match path {
            Some(p) => Self::load(p, overrides),
            None => Self::builtin_sim(overrides),
        }
    }

    /// Parse, merge overrides, validate.
    pub fn from_source(src: &SourceText, overrides: &[Override]) -> Result<Self, ConfigError> {
        let mut raw: RawProfile = src.parse()?;
        let mut overridden = HashMap::new();
        for o in overrides {
            for field in raw.merge(o.to_patch()?) {
                overridden.insert(field, o.text.clone());
            }
        }
        let ctx = Ctx { src, overridden };
        let mut profile = validate(&ctx, &raw)?;
        profile.source = src.name.clone();
        profile.overrides = overrides.iter().map(|o| o.text.clone()).collect();
        Ok(profile)
    }

    /// Stable content hash (SHA-256 of the canonical JSON of the validated values, 16 hex
    /// digits): independent of comments, key order and formatting, changed by any override.
    pub fn hash(&self) -> String {
        let canonical = serde_json::to_string(self).unwrap_or_default();
        let digest = Sha256::digest(canonical.as_bytes());
        digest.iter().take(8).map(|b| format!("{b:02x}")).collect()
    }

    /// The plant the offline simulator and the benchmark integrate: the pendulum with the
    /// profile's torque limit as its clip (the reference's `PendulumPlant(torque_limit=…)`).
    pub fn reference_plant(&self) -> ReferencePlant {
        ReferencePlant::new(self.pendulum, self.torque_limit.nm())
    }

    /// The motor variant's spec.
    pub fn motor_spec(&self) -> Option<&'static MotorSpec> {
        MotorSpec::by_name(&self.motor.model)
    }

    /// The figures of the torque bound (`crate::actuator::bound`) for this profile: its torque
    /// limit, pendulum, period, reply timeout and the variant's quantisation.
    pub fn torque_envelope(&self) -> TorqueEnvelope {
        // A validated profile always names a shipped variant; the fallback only avoids a panic.
        let spec = self.motor_spec().unwrap_or(&MotorSpec::all()[0]);
        envelope(&self.pendulum, self.torque_limit, &self.loop_, &self.safety, &self.sim, &self.motor, spec)
    }
}

fn envelope(
    p: &PendulumParams,
    limit: TorqueLimit,
    loop_: &LoopConfig,
    safety: &SafetyLimits,
    sim: &SimMotorConfig,
    motor: &MotorConfig,
    spec: &MotorSpec,
) -> TorqueEnvelope {
    TorqueEnvelope {
        limit_nm: limit.nm(),
        mgl_nm: p.mgl(),
        inertia_kgm2: p.inertia_kgm2,
        damping_nms: p.damping_nms,
        coulomb_nm: p.coulomb_nm,
        period_s: loop_.period_s(),
        delay_periods: if motor.backend == MotorBackend::Sim { sim.reply_delay_ticks } else { 0 },
        reply_timeout_s: safety.reply_timeout_s,
        pos_lsb_rad: spec.pos_lsb_rad(),
        vel_lsb_rad_s: spec.vel_lsb_rad_s(),
        torque_lsb_nm: spec.torque_lsb_nm(),
        vel_range_rad_s: spec.v_max_rad_s,
        kp_lsb: spec.kp_max / 4095.0,
        kd_lsb: spec.kd_max / 4095.0,
    }
}

fn validate(ctx: &Ctx<'_>, raw: &RawProfile) -> Result<Profile, ConfigError> {
    let motor_spec = validate_model(ctx, raw)?;
    let (pendulum, inertia_given_kgm2, torque_limit) = validate_pendulum(ctx, raw, motor_spec)?;
    let motor = validate_motor(ctx, raw, motor_spec)?;
    let loop_ = validate_loop(ctx, raw, motor_spec)?;
    let safety = validate_safety(ctx, raw, motor_spec)?;
    let sim = validate_sim(ctx, raw, &pendulum)?;
    let virtual_ = super::virtual_section::validate_virtual(ctx, &raw.virtual_)?;
    let estimation = super::estimation::validate_estimation(ctx, &raw.estimation)?;
    validate_gains(
        ctx,
        raw,
        &envelope(&pendulum, torque_limit, &loop_, &safety, &sim, &motor, motor_spec),
        &motor,
        &safety,
    )?;
    Ok(Profile {
        name: super::check::text(ctx, "name", &raw.name)?.unwrap_or_else(|| "unnamed".to_string()),
        description: super::check::text(ctx, "description", &raw.description)?.unwrap_or_default(),
        pendulum,
        torque_limit,
        inertia_given_kgm2,
        motor,
        loop_,
        safety,
        sim,
        virtual_,
        estimation,
        recording: RecordingConfig {
            directory: raw.recording.directory.as_ref().map_or_else(|| "recordings".into(), |d| d.get_ref().into()),
        },
        console: ConsoleConfig {
            build_budget_s: raw.console.build_budget_s.as_ref().map_or(Ok(2.0), |f| {
                number(ctx, "console.build_budget_s", f, Bound::Closed(0.1), Bound::Closed(600.0), "s")
            })?,
        },
        source: String::new(),
        overrides: Vec::new(),
    })
}

fn validate_model(ctx: &Ctx<'_>, raw: &RawProfile) -> Result<&'static MotorSpec, ConfigError> {
    let model = required(ctx, "motor.model", &raw.motor.model, "a motor variant, e.g. \"ak80-6-v1p1\"")?;
    MotorSpec::by_name(model.get_ref()).ok_or_else(|| {
        let names = MotorSpec::all().iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ");
        invalid(ctx, "motor.model", model, format!("is not a known motor (accepted: {names})"))
    })
}

/// The smallest pendulum the plant model accepts: below these the dynamics divide by almost
/// nothing (a mass of 5e-324 kg turns the state into NaN within one step).
pub const MIN_MASS_KG: f64 = 1e-3;
/// Smallest `pendulum.length_m`, m.
pub const MIN_LENGTH_M: f64 = 1e-3;
/// Smallest `pendulum.gravity_m_s2`, m/s² (the Moon has 1.6).
pub const MIN_GRAVITY_M_S2: f64 = 0.1;
/// Smallest inertia, given or m·l², kg·m².
pub const MIN_INERTIA_KGM2: f64 = 1e-6;

fn validate_pendulum(
    ctx: &Ctx<'_>,
    raw: &RawProfile,
    spec: &MotorSpec,
) -> Result<(PendulumParams, Option<f64>, TorqueLimit), ConfigError> {
    let p = &raw.pendulum;
    let num = |field: &str, f: &Option<Field<f64>>, lo: Bound, hi: Bound, unit: &str| {
        let name = format!("pendulum.{field}");
        number(ctx, &name, required(ctx, &name, f, unit)?, lo, hi, unit)
    };
    let mass = num("mass_kg", &p.mass_kg, Bound::Closed(MIN_MASS_KG), Bound::Closed(100.0), "kg")?;
    let length = num("length_m", &p.length_m, Bound::Closed(MIN_LENGTH_M), Bound::Closed(10.0), "m")?;
    let damping = num("damping_nms", &p.damping_nms, Bound::Closed(0.0), Bound::Closed(100.0), "N·m·s/rad")?;
    let coulomb = num("coulomb_nm", &p.coulomb_nm, Bound::Closed(0.0), Bound::Closed(100.0), "N·m")?;
    let gravity = num("gravity_m_s2", &p.gravity_m_s2, Bound::Closed(MIN_GRAVITY_M_S2), Bound::Closed(100.0), "m/s²")?;
    let limit_field = required(ctx, "pendulum.torque_limit_nm", &p.torque_limit_nm, "N·m")?;
    let limit = number(ctx, "pendulum.torque_limit_nm", limit_field, Bound::Open(0.0), Bound::Unbounded, "N·m")?;
    if limit > spec.peak_torque_nm {
        let peak = spec.peak_torque_nm;
        return Err(invalid(
            ctx,
            "pendulum.torque_limit_nm",
            limit_field,
            format!("is above the {} peak of {peak} N·m (accepted: 0 < x ≤ {peak})", spec.name),
        ));
    }
    let inertia = match &p.inertia_kgm2 {
        Some(f) => Some(number(
            ctx,
            "pendulum.inertia_kgm2",
            f,
            Bound::Closed(MIN_INERTIA_KGM2),
            Bound::Closed(100.0),
            "kg·m²",
        )?),
        None => {
            let point_mass = mass * length * length;
            if point_mass < MIN_INERTIA_KGM2 {
                // `length_m` is present: `num` above required it.
                let f = required(ctx, "pendulum.length_m", &p.length_m, "m")?;
                return Err(invalid(
                    ctx,
                    "pendulum.length_m",
                    f,
                    format!(
                        "with mass {mass} kg gives the point-mass inertia m·l² = {} kg·m², too small \
                         (accepted: m·l² ≥ {MIN_INERTIA_KGM2:e} kg·m², or give pendulum.inertia_kgm2)",
                        super::check::fmt_sig(point_mass)
                    ),
                ));
            }
            None
        }
    };
    Ok((PendulumParams::new(mass, length, damping, coulomb, gravity, inertia), inertia, TorqueLimit::new(limit)))
}

fn validate_motor(ctx: &Ctx<'_>, raw: &RawProfile, spec: &MotorSpec) -> Result<MotorConfig, ConfigError> {
    let m = &raw.motor;
    let backend = match &m.backend {
        None => MotorBackend::Sim,
        Some(f) => match f.get_ref().as_str() {
            "sim" => MotorBackend::Sim,
            "can" => MotorBackend::Can,
            "virtual" => MotorBackend::Virtual,
            _ => {
                let accepted = "is not a backend (accepted: \"sim\", \"can\", \"virtual\")";
                return Err(invalid(ctx, "motor.backend", f, accepted.into()));
            }
        },
    };
    let can_id = m.can_id.as_ref().map_or(Ok(1), |f| integer(ctx, "motor.can_id", f, 0, 127, ""))?;
    let direction = match &m.direction {
        None => spec.axis_direction,
        Some(f) if *f.get_ref() == 1 || *f.get_ref() == -1 => *f.get_ref() as i8,
        Some(f) => {
            return Err(invalid(ctx, "motor.direction", f, "is not an axis direction (accepted: 1 or -1)".into()));
        }
    };
    let gain = |field: &str, f: &Option<Field<f64>>, max: f64| {
        f.as_ref().map_or(Ok(0.0), |f| number(ctx, field, f, Bound::Closed(0.0), Bound::Closed(max), ""))
    };
    Ok(MotorConfig {
        backend,
        model: spec.name.clone(),
        interface: m.interface.as_ref().map_or_else(|| "can0".into(), |f| f.get_ref().clone()),
        can_id: can_id as u8,
        direction,
        kp: gain("motor.kp", &m.kp, spec.kp_max)?,
        kd: gain("motor.kd", &m.kd, spec.kd_max)?,
    })
}

fn validate_loop(ctx: &Ctx<'_>, raw: &RawProfile, spec: &MotorSpec) -> Result<LoopConfig, ConfigError> {
    let max_hz = spec.max_exchange_rate_hz();
    let rate_hz = match &raw.loop_.rate_hz {
        None => 200.0,
        Some(f) => {
            let v = *f.get_ref();
            if !(v.is_finite() && (1.0..=max_hz).contains(&v)) {
                let why = format!(
                    "is above what one {} can exchange on a 1 Mbit/s bus or below 1 Hz (accepted: 1 ≤ x ≤ {max_hz:.0} Hz)",
                    spec.name
                );
                return Err(invalid(ctx, "loop.rate_hz", f, why));
            }
            v
        }
    };
    Ok(LoopConfig { rate_hz, realtime: raw.loop_.realtime.as_ref().is_none_or(|f| *f.get_ref()) })
}

/// The firmware PD gains the runtime may send (`motor.kp`/`motor.kd`, and the stop's kd) must
/// be boundable inside the envelope (`crate::actuator::bound`), or the profile is refused.
fn validate_gains(
    ctx: &Ctx<'_>,
    raw: &RawProfile,
    env: &TorqueEnvelope,
    motor: &MotorConfig,
    safety: &SafetyLimits,
) -> Result<(), ConfigError> {
    let v_max = safety.max_velocity_rad_s;
    if let Err(e) = env.check_gains(motor.kp, motor.kd, v_max) {
        let (field, f) = match (&raw.motor.kp, &raw.motor.kd) {
            (Some(f), _) if motor.kp > 0.0 => ("motor.kp", f),
            (_, Some(f)) => ("motor.kd", f),
            (Some(f), None) => ("motor.kp", f),
            // Neither given: both are 0, which always passes.
            (None, None) => return Ok(()),
        };
        return Err(invalid(ctx, field, f, e.to_string()));
    }
    if let (Err(e), Some(f)) = (env.check_gains(0.0, safety.stop_damping_kd, v_max), &raw.safety.stop_damping_kd) {
        return Err(invalid(ctx, "safety.stop_damping_kd", f, e.to_string()));
    }
    Ok(())
}

fn validate_safety(ctx: &Ctx<'_>, raw: &RawProfile, spec: &MotorSpec) -> Result<SafetyLimits, ConfigError> {
    let s = &raw.safety;
    let num = |field: &str, f: &Option<Field<f64>>, default: f64, lo: Bound, hi: f64, unit: &str| {
        f.as_ref().map_or(Ok(default), |f| number(ctx, &format!("safety.{field}"), f, lo, Bound::Closed(hi), unit))
    };
    let int = |field: &str, f: &Option<Field<i64>>, default: i64, hi: i64| {
        f.as_ref().map_or(Ok(default), |f| integer(ctx, &format!("safety.{field}"), f, 1, hi, ""))
    };
    Ok(SafetyLimits {
        max_velocity_rad_s: num(
            "max_velocity_rad_s",
            &s.max_velocity_rad_s,
            20.0,
            Bound::Open(0.0),
            spec.v_max_rad_s,
            "rad/s",
        )?,
        max_position_rad: num(
            "max_position_rad",
            &s.max_position_rad,
            3.5 * std::f64::consts::PI,
            Bound::Open(0.0),
            1000.0,
            "rad",
        )?,
        max_missed_replies: int("max_missed_replies", &s.max_missed_replies, 5, 1000)? as u32,
        reply_timeout_s: num("reply_timeout_ms", &s.reply_timeout_ms, 2.0, Bound::Closed(0.1), 1000.0, "ms")? / 1000.0,
        max_overruns: int("max_overruns", &s.max_overruns, 20, 100_000)? as u32,
        stop_damping_kd: num("stop_damping_kd", &s.stop_damping_kd, 0.5, Bound::Closed(0.0), spec.kd_max, "N·m·s/rad")?,
        stop_damping_s: num("stop_damping_s", &s.stop_damping_s, 1.0, Bound::Closed(0.0), 10.0, "s")?,
        rms_torque_limit_nm: num(
            "rms_torque_limit_nm",
            &s.rms_torque_limit_nm,
            spec.rated_torque_nm.unwrap_or(spec.peak_torque_nm),
            Bound::Open(0.0),
            spec.rated_torque_nm.unwrap_or(spec.peak_torque_nm),
            "N·m",
        )?,
        rms_window_s: num("rms_window_s", &s.rms_window_s, 30.0, Bound::Closed(0.1), 3600.0, "s")?,
        shadow_window_s: num("shadow_window_s", &s.shadow_window_s, 0.25, Bound::Closed(0.01), 10.0, "s")?,
        shadow_warn_rad: num("shadow_warn_rad", &s.shadow_warn_rad, 0.02, Bound::Open(0.0), 10.0, "rad")?,
        guard_horizon_s: num("guard_horizon_s", &s.guard_horizon_s, 0.0, Bound::Closed(0.0), 2.0, "s")?,
    })
}

fn validate_sim(ctx: &Ctx<'_>, raw: &RawProfile, pendulum: &PendulumParams) -> Result<SimMotorConfig, ConfigError> {
    let s = &raw.sim;
    let integrator = match &s.integrator {
        None => Scheme::Rk4,
        Some(f) => f.get_ref().parse().map_err(|e: String| invalid(ctx, "sim.integrator", f, e))?,
    };
    let state = |field: &str, f: &Option<Field<f64>>, hi: f64, unit: &str| {
        f.as_ref()
            .map_or(Ok(0.0), |f| number(ctx, &format!("sim.{field}"), f, Bound::Closed(-hi), Bound::Closed(hi), unit))
    };
    Ok(SimMotorConfig {
        integrator,
        substeps: s.substeps.as_ref().map_or(Ok(1), |f| integer(ctx, "sim.substeps", f, 1, 1000, ""))? as u32,
        quantize: s.quantize.as_ref().is_some_and(|f| *f.get_ref()),
        reply_delay_ticks: s
            .reply_delay_ticks
            .as_ref()
            .map_or(Ok(0), |f| integer(ctx, "sim.reply_delay_ticks", f, 0, 100, "ticks"))?
            as u32,
        x0: State::new(
            state("theta0_rad", &s.theta0_rad, 100.0, "rad")?,
            state("omega0_rad_s", &s.omega0_rad_s, 100.0, "rad/s")?,
        ),
        plant: if s.mass_kg.is_none() && s.damping_nms.is_none() && s.coulomb_nm.is_none() {
            None
        } else {
            let over = |field: &str, f: &Option<Field<f64>>, lo: f64, hi: f64, unit: &str| {
                f.as_ref()
                    .map(|f| number(ctx, &format!("sim.{field}"), f, Bound::Closed(lo), Bound::Closed(hi), unit))
                    .transpose()
            };
            let base = pendulum;
            let mass_kg = over("mass_kg", &s.mass_kg, MIN_MASS_KG, 100.0, "kg")?;
            let inertia_kgm2 = mass_kg.map_or(base.inertia_kgm2, |m| base.inertia_kgm2 * m / base.mass_kg);
            Some(PendulumParams {
                mass_kg: mass_kg.unwrap_or(base.mass_kg),
                inertia_kgm2,
                damping_nms: over("damping_nms", &s.damping_nms, 0.0, 100.0, "N·m·s/rad")?.unwrap_or(base.damping_nms),
                coulomb_nm: over("coulomb_nm", &s.coulomb_nm, 0.0, 100.0, "N·m")?.unwrap_or(base.coulomb_nm),
                ..*base
            })
        },
        noise: if s.noise_pos_rad.is_none()
            && s.noise_vel_rad_s.is_none()
            && s.disturbance_nm.is_none()
            && s.seed.is_none()
        {
            None
        } else {
            let sigma = |field: &str, f: &Option<Field<f64>>, hi: f64, unit: &str| {
                f.as_ref().map_or(Ok(0.0), |f| {
                    number(ctx, &format!("sim.{field}"), f, Bound::Closed(0.0), Bound::Closed(hi), unit)
                })
            };
            Some(SimNoise {
                pos_rad: sigma("noise_pos_rad", &s.noise_pos_rad, 0.1, "rad")?,
                vel_rad_s: sigma("noise_vel_rad_s", &s.noise_vel_rad_s, 1.0, "rad/s")?,
                disturbance_nm: sigma("disturbance_nm", &s.disturbance_nm, 1.0, "N·m")?,
                seed: s.seed.as_ref().map_or(Ok(0), |f| integer(ctx, "sim.seed", f, 0, i64::from(u32::MAX), ""))?
                    as u32,
            })
        },
    })
}
