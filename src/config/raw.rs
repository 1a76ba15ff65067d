//! Raw, span-carrying serde shapes of the profile file. Every value is optional here so that
//! the same types hold a file and a `--set` patch; the validator reports missing fields.

use serde::Deserialize;

/// A value with its byte span in the source text.
pub type Field<T> = toml::Spanned<T>;

macro_rules! raw_section {
    ($(#[$doc:meta])* $name:ident { $($(#[$fdoc:meta])* $field:ident : $ty:ty),* $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Default, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($(#[$fdoc])* #[serde(default)] pub $field: Option<Field<$ty>>,)*
        }
        impl $name {
            /// Overwrite every field that `other` sets; returns the names that were set.
            pub fn merge(&mut self, other: $name) -> Vec<&'static str> {
                let mut set = Vec::new();
                $(if other.$field.is_some() { self.$field = other.$field; set.push(stringify!($field)); })*
                set
            }
        }
    };
}

raw_section!(
    /// `[pendulum]`: the plant model (the interface scripts rely on).
    RawPendulum {
        /// kg
        mass_kg: f64,
        /// m
        length_m: f64,
        /// N·m·s/rad
        damping_nms: f64,
        /// N·m
        coulomb_nm: f64,
        /// m/s²
        gravity_m_s2: f64,
        /// N·m
        torque_limit_nm: f64,
        /// kg·m² (absent = m·l²)
        inertia_kgm2: f64,
    }
);

raw_section!(
    /// `[motor]`: which actuator and how it is reached.
    RawMotor {
        /// "sim" or "can"
        backend: String,
        /// motor variant name from `hardware/motors/`
        model: String,
        /// CAN interface, e.g. "can0"
        interface: String,
        /// CAN id of the motor
        can_id: i64,
        /// axis direction override (+1/−1)
        direction: i64,
        /// motor-side position gain used by trajectory followers
        kp: f64,
        /// motor-side velocity gain used by trajectory followers
        kd: f64,
    }
);

raw_section!(
    /// `[loop]`: the control loop.
    RawLoop {
        /// Hz
        rate_hz: f64,
        /// ask for SCHED_FIFO for the control thread
        realtime: bool,
    }
);

raw_section!(
    /// `[safety]`: the envelope.
    RawSafety {
        /// rad/s
        max_velocity_rad_s: f64,
        /// rad
        max_position_rad: f64,
        /// count
        max_missed_replies: i64,
        /// ms
        reply_timeout_ms: f64,
        /// count of consecutive deadline overruns
        max_overruns: i64,
        /// kd of the damping stop
        stop_damping_kd: f64,
        /// s of the damping stop
        stop_damping_s: f64,
        /// N·m, RMS torque over the thermal window that trips (default: the motor's rated torque)
        rms_torque_limit_nm: f64,
        /// s, window of the RMS torque estimate
        rms_window_s: f64,
        /// s, the shadow model's comparison window
        shadow_window_s: f64,
        /// rad, the shadow model's RMS residual that warns
        shadow_warn_rad: f64,
        /// s, the predictive guard's horizon (0: off)
        guard_horizon_s: f64,
    }
);

raw_section!(
    /// `[sim]`: the simulated motor.
    RawSim {
        /// "rk4" or "euler"
        integrator: String,
        /// integrator substeps per loop period
        substeps: i64,
        /// quantise replies like the CAN encoding
        quantize: bool,
        /// reply delay in loop periods
        reply_delay_ticks: i64,
        /// initial angle, rad
        theta0_rad: f64,
        /// initial velocity, rad/s
        omega0_rad_s: f64,
        /// standard deviation of the angle noise in replies, rad
        noise_pos_rad: f64,
        /// standard deviation of the velocity noise in replies, rad/s
        noise_vel_rad_s: f64,
        /// standard deviation of a random external torque, held for each period, N·m
        disturbance_nm: f64,
        /// seed of the noise and disturbance stream
        seed: i64,
        /// the simulated pendulum's mass if it differs from `[pendulum]` (model mismatch), kg
        mass_kg: f64,
        /// the simulated pendulum's damping if it differs, N·m·s/rad
        damping_nms: f64,
        /// the simulated pendulum's Coulomb friction if it differs, N·m
        coulomb_nm: f64,
    }
);

raw_section!(
    /// `[virtual]`: the firmware emulator of `motor.backend = "virtual"`.
    RawVirtual {
        /// drop every k-th reply
        drop_every: i64,
        /// send every k-th reply late
        late_every: i64,
        /// corrupt every k-th reply
        corrupt_every: i64,
        /// another motor's id in every k-th reply
        wrong_id_every: i64,
        /// no reply from this frame on
        silence_after: i64,
        /// error code reported from `error_code_after` on
        error_code: i64,
        /// the frame the error code starts at
        error_code_after: i64,
        /// firmware command watchdog, ms
        watchdog_ms: i64,
        /// physics with wall time instead of one period per command
        realtime: bool,
    }
);

raw_section!(
    /// `[estimation]`: the controllers' velocity estimate.
    RawEstimation {
        /// "raw", "running_mean", "lowpass" or "kalman"
        velocity: String,
        /// running mean: replies averaged
        window: i64,
        /// lowpass: cut-off, Hz
        cutoff_hz: f64,
        /// kalman: process noise of θ, rad²/s
        kalman_q_pos: f64,
        /// kalman: process noise of θ̇, rad²/s³
        kalman_q_vel: f64,
        /// kalman: measurement σ of θ, rad
        kalman_r_pos: f64,
        /// kalman: measurement σ of θ̇, rad/s
        kalman_r_vel: f64,
    }
);

raw_section!(
    /// `[console]`.
    RawConsole {
        /// s a controller build may take before the console gives up on it
        build_budget_s: f64,
    }
);

raw_section!(
    /// `[recording]`.
    RawRecording {
        /// where recordings go (relative to the working directory)
        directory: String,
    }
);

/// The whole profile file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawProfile {
    /// Profile name.
    #[serde(default)]
    pub name: Option<Field<String>>,
    /// One-line description.
    #[serde(default)]
    pub description: Option<Field<String>>,
    /// `[pendulum]`
    #[serde(default)]
    pub pendulum: RawPendulum,
    /// `[motor]`
    #[serde(default)]
    pub motor: RawMotor,
    /// `[loop]`
    #[serde(default, rename = "loop")]
    pub loop_: RawLoop,
    /// `[safety]`
    #[serde(default)]
    pub safety: RawSafety,
    /// `[sim]`
    #[serde(default)]
    pub sim: RawSim,
    /// `[virtual]`
    #[serde(default, rename = "virtual")]
    pub virtual_: RawVirtual,
    /// `[estimation]`
    #[serde(default)]
    pub estimation: RawEstimation,
    /// `[recording]`
    #[serde(default)]
    pub recording: RawRecording,
    /// `[console]`
    #[serde(default)]
    pub console: RawConsole,
}

impl RawProfile {
    /// Merge a patch; returns the dotted names of the fields it set.
    pub fn merge(&mut self, other: RawProfile) -> Vec<String> {
        let mut set: Vec<String> = Vec::new();
        if other.name.is_some() {
            self.name = other.name;
            set.push("name".into());
        }
        if other.description.is_some() {
            self.description = other.description;
            set.push("description".into());
        }
        let mut add =
            |section: &str, names: Vec<&'static str>| set.extend(names.into_iter().map(|n| format!("{section}.{n}")));
        add("pendulum", self.pendulum.merge(other.pendulum));
        add("motor", self.motor.merge(other.motor));
        add("loop", self.loop_.merge(other.loop_));
        add("safety", self.safety.merge(other.safety));
        add("sim", self.sim.merge(other.sim));
        add("virtual", self.virtual_.merge(other.virtual_));
        add("estimation", self.estimation.merge(other.estimation));
        add("console", self.console.merge(other.console));
        add("recording", self.recording.merge(other.recording));
        set
    }
}
