//! Training presets (`planners/train/*.toml`, `docs/training.md`): the pendulum, the
//! environment, the agent and the run, every key optional with the reference's defaults
//! (`reinforcement_learning/sac/sac.py`, `examples/train_sac.py`, `examples/train_ddpg.py`).
//! Unknown keys are refused; every value is range-checked with its file, line and column named.

use super::env::{EnvSettings, RandomInit};
use super::reward::{REWARD_NAMES, RewardType};
use super::sac::SacConfig;
use crate::config::check::{Bound, integer, invalid, number};
use crate::config::raw::Field;
use crate::config::{ConfigError, SourceText};
use crate::controllers::observation::StateRepresentation;
use crate::plant::{PendulumParams, ReferencePlant, Scheme};
use serde::Deserialize;
use std::f64::consts::PI;
use std::path::Path;

pub use crate::controllers::policy_file::Algorithm;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPendulum {
    mass_kg: Option<Field<f64>>,
    length_m: Option<Field<f64>>,
    damping_nms: Option<Field<f64>>,
    coulomb_nm: Option<Field<f64>>,
    gravity_m_s2: Option<Field<f64>>,
    torque_limit_nm: Option<Field<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEnv {
    dt_s: Option<Field<f64>>,
    integrator: Option<Field<String>>,
    max_steps: Option<Field<i64>>,
    reward: Option<Field<String>>,
    state_representation: Option<Field<i64>>,
    target: Option<Field<[f64; 2]>>,
    target_epsilon: Option<Field<[f64; 2]>>,
    random_init: Option<Field<String>>,
    validation_limit: Option<Field<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAgent {
    hidden: Option<Field<i64>>,
    learning_rate: Option<Field<f64>>,
    actor_learning_rate: Option<Field<f64>>,
    batch_size: Option<Field<i64>>,
    gamma: Option<Field<f64>>,
    tau: Option<Field<f64>>,
    learning_starts: Option<Field<i64>>,
    buffer_size: Option<Field<i64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRun {
    steps: Option<Field<i64>>,
    seed: Option<Field<i64>>,
    eval_every: Option<Field<i64>>,
    eval_episodes: Option<Field<i64>>,
    eval_init: Option<Field<String>>,
    reward_threshold: Option<Field<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrain {
    algorithm: Option<Field<String>>,
    description: Option<Field<String>>,
    #[serde(default)]
    pendulum: RawPendulum,
    #[serde(default)]
    environment: RawEnv,
    #[serde(default)]
    agent: RawAgent,
    #[serde(default)]
    run: RawRun,
}

/// A validated training preset.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainSettings {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// One line.
    pub description: String,
    /// The environment.
    pub env: EnvSettings,
    /// The agent.
    pub agent: SacConfig,
    /// Environment steps in all.
    pub steps: usize,
    /// The seed.
    pub seed: u32,
    /// Steps between evaluations.
    pub eval_every: usize,
    /// Evaluation episodes.
    pub eval_episodes: usize,
    /// How evaluation episodes start.
    pub eval_init: RandomInit,
    /// SAC: stop when the mean evaluation return exceeds this (SB3's
    /// `StopTrainingOnRewardThreshold`, the reference's 1000); `None`: the validation criterion.
    pub reward_threshold: Option<f64>,
}

impl TrainSettings {
    /// Load and validate a training preset.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::from_source(&SourceText::read(path)?)
    }

    /// Validate preset text.
    pub fn from_source(src: &SourceText) -> Result<Self, ConfigError> {
        let raw: RawTrain = src.parse()?;
        let loc: &dyn crate::config::check::Locator = src;
        let algorithm = match &raw.algorithm {
            None => Algorithm::Sac,
            Some(f) => match f.get_ref().as_str() {
                "sac" => Algorithm::Sac,
                "ddpg" => Algorithm::Ddpg,
                _ => return Err(invalid(loc, "algorithm", f, "is not a learner (accepted: sac, ddpg)".into())),
            },
        };
        let sac = algorithm == Algorithm::Sac;
        let num = |name: &str, f: &Option<Field<f64>>, d: f64, lo: Bound, hi: Bound, unit: &str| {
            f.as_ref().map_or(Ok(d), |f| number(loc, name, f, lo, hi, unit))
        };
        let int = |name: &str, f: &Option<Field<i64>>, d: i64, lo: i64, hi: i64| {
            f.as_ref().map_or(Ok(d), |f| integer(loc, name, f, lo, hi, "")).map(|v| v as usize)
        };
        let p = &raw.pendulum;
        let (pos, big) = (Bound::Open(0.0), Bound::Closed(1e3));
        let params = PendulumParams::new(
            num("pendulum.mass_kg", &p.mass_kg, 0.57288, pos, big, "kg")?,
            num("pendulum.length_m", &p.length_m, 0.5, pos, big, "m")?,
            num("pendulum.damping_nms", &p.damping_nms, 0.15, Bound::Closed(0.0), big, "N·m·s")?,
            num("pendulum.coulomb_nm", &p.coulomb_nm, 0.0, Bound::Closed(0.0), big, "N·m")?,
            num("pendulum.gravity_m_s2", &p.gravity_m_s2, 9.81, Bound::Closed(0.0), big, "m/s²")?,
            None,
        );
        let limit = num("pendulum.torque_limit_nm", &p.torque_limit_nm, 2.0, pos, Bound::Closed(12.0), "N·m")?;
        let e = &raw.environment;
        let choose = |name: &str, f: &Option<Field<String>>, names: &[&str]| -> Result<Option<String>, ConfigError> {
            match f {
                None => Ok(None),
                Some(f) if names.contains(&f.get_ref().as_str()) => Ok(Some(f.get_ref().clone())),
                Some(f) => Err(invalid(loc, name, f, format!("is not accepted (accepted: {})", names.join(", ")))),
            }
        };
        let scheme = match choose("environment.integrator", &e.integrator, &["runge_kutta", "euler"])?.as_deref() {
            Some("euler") => Scheme::Euler,
            _ => Scheme::Rk4,
        };
        let reward_names: Vec<&str> = REWARD_NAMES.iter().map(|(n, _)| *n).collect();
        let reward = choose("environment.reward", &e.reward, &reward_names)?
            .and_then(|n| RewardType::from_name(&n))
            .unwrap_or(if sac { RewardType::SoftBinaryWithRepellor } else { RewardType::OpenAiGym });
        let inits: Vec<&str> = RandomInit::NAMES.iter().map(|(n, _)| *n).collect();
        let random_init = choose("environment.random_init", &e.random_init, &inits)?
            .and_then(|n| RandomInit::from_name(&n))
            // the reference's DDPG trainer resets "everywhere"; SB3 calls its SAC env's reset()
            // without arguments, whose default is start_vicinity whatever random_init says
            .unwrap_or(if sac { RandomInit::StartVicinity } else { RandomInit::Everywhere });
        let representation = match &e.state_representation {
            None => StateRepresentation::Two,
            Some(f) => StateRepresentation::from_int(*f.get_ref())
                .ok_or_else(|| invalid(loc, "environment.state_representation", f, "(accepted: 2, 3)".into()))?,
        };
        let pair = |name: &str, f: &Option<Field<[f64; 2]>>, d: [f64; 2], lo: f64| -> Result<(f64, f64), ConfigError> {
            let Some(f) = f else { return Ok((d[0], d[1])) };
            let v = *f.get_ref();
            if v.iter().all(|x| x.is_finite() && *x >= lo) {
                Ok((v[0], v[1]))
            } else {
                Err(invalid(loc, name, f, format!("(accepted: two finite numbers ≥ {lo})")))
            }
        };
        let env = EnvSettings {
            plant: ReferencePlant::new(params, limit),
            dt_s: num("environment.dt_s", &e.dt_s, 0.01, pos, Bound::Closed(0.1), "s")?,
            scheme,
            max_steps: int("environment.max_steps", &e.max_steps, 1000, 1, 1_000_000)?,
            reward,
            representation,
            target: pair("environment.target", &e.target, [PI, 0.0], f64::NEG_INFINITY)?,
            target_epsilon: pair("environment.target_epsilon", &e.target_epsilon, [1e-2, 1e-2], 0.0)?,
            random_init,
            validation_limit: num(
                "environment.validation_limit",
                &e.validation_limit,
                -150.0,
                Bound::Unbounded,
                Bound::Unbounded,
                "",
            )?,
        };
        let a = &raw.agent;
        let d = SacConfig::default();
        let agent = SacConfig {
            hidden: int("agent.hidden", &a.hidden, 256, 1, 512)?,
            learning_rate: num(
                "agent.learning_rate",
                &a.learning_rate,
                if sac { 3e-4 } else { 1e-3 },
                pos,
                Bound::Closed(1.0),
                "",
            )? as f32,
            batch_size: int("agent.batch_size", &a.batch_size, if sac { 256 } else { 64 }, 1, 65_536)?,
            gamma: num("agent.gamma", &a.gamma, 0.99, Bound::Closed(0.0), Bound::Closed(1.0), "")? as f32,
            tau: num("agent.tau", &a.tau, 0.005, pos, Bound::Closed(1.0), "")? as f32,
            learning_starts: int(
                "agent.learning_starts",
                &a.learning_starts,
                d.learning_starts as i64,
                0,
                1_000_000_000,
            )?,
            buffer_size: int(
                "agent.buffer_size",
                &a.buffer_size,
                if sac { 1_000_000 } else { 50_000 },
                1,
                100_000_000,
            )?,
            actor_learning_rate: num(
                "agent.actor_learning_rate",
                &a.actor_learning_rate,
                5e-4,
                pos,
                Bound::Closed(1.0),
                "",
            )? as f32,
        };
        if sac && let Some(f) = &a.actor_learning_rate {
            return Err(invalid(
                loc,
                "agent.actor_learning_rate",
                f,
                "is DDPG's (SAC uses agent.learning_rate for all its networks)".into(),
            ));
        }
        let r = &raw.run;
        let eval_init = choose("run.eval_init", &r.eval_init, &inits)?
            .and_then(|n| RandomInit::from_name(&n))
            .unwrap_or(RandomInit::StartVicinity);
        if !sac && let Some(f) = &r.eval_init {
            return Err(invalid(
                loc,
                "run.eval_init",
                f,
                "is SAC's (DDPG validates from rest and its vicinity, as the reference)".into(),
            ));
        }
        if !sac && let Some(f) = &r.reward_threshold {
            return Err(invalid(
                loc,
                "run.reward_threshold",
                f,
                "is SAC's (DDPG stops on the validation criterion)".into(),
            ));
        }
        if !sac && let Some(f) = &a.learning_starts {
            return Err(invalid(
                loc,
                "agent.learning_starts",
                f,
                "is SAC's (DDPG learns once the buffer holds a batch)".into(),
            ));
        }
        let reward_threshold = r
            .reward_threshold
            .as_ref()
            .map(|f| number(loc, "run.reward_threshold", f, Bound::Unbounded, Bound::Unbounded, ""))
            .transpose()?;
        Ok(Self {
            algorithm,
            description: raw.description.map_or_else(String::new, |d| d.into_inner()),
            env,
            agent,
            steps: int("run.steps", &r.steps, 1_000_000, 1, 100_000_000)?,
            seed: int("run.seed", &r.seed, 0, 0, i64::from(u32::MAX))? as u32,
            eval_every: int("run.eval_every", &r.eval_every, 10_000, 1, 100_000_000)?,
            eval_episodes: int("run.eval_episodes", &r.eval_episodes, 20, 1, 10_000)?,
            eval_init,
            reward_threshold,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn src(text: &str) -> SourceText {
        SourceText { name: "t.toml".into(), text: text.into() }
    }

    #[test]
    fn defaults_are_the_references_and_bad_values_are_located() {
        let s = TrainSettings::from_source(&src("")).expect("empty is valid");
        assert_eq!(s.algorithm, Algorithm::Sac);
        assert_eq!((s.agent.hidden, s.agent.batch_size, s.agent.buffer_size), (256, 256, 1_000_000));
        assert_eq!((s.env.max_steps, s.env.reward), (1000, RewardType::SoftBinaryWithRepellor));
        let d = TrainSettings::from_source(&src("algorithm = \"ddpg\"\n")).expect("valid");
        assert_eq!((d.agent.batch_size, d.agent.buffer_size), (64, 50_000));
        for (text, needle) in [
            ("[agent]\nhidden = 0\n", "t.toml:2:10: 'agent.hidden' = 0 is out of range (accepted: 1 ≤ x ≤ 512)"),
            ("[environment]\nreward = \"nice\"\n", "accepted: continuous, discrete, soft_binary"),
            ("[environment]\nrandom_init = \"maybe\"\n", "accepted: False, start_vicinity, everywhere"),
            ("[run]\nseed = -1\n", "'run.seed' = -1"),
            ("[pendulum]\nmass = 1.0\n", "unknown field `mass`"),
            ("algorithm = \"ppo\"\n", "accepted: sac, ddpg"),
        ] {
            let e = TrainSettings::from_source(&src(text)).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
