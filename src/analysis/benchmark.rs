//! The controller benchmark: the reference's eight criteria (`docs/reference.md#criteria`), seeded, in parallel.
//!
//! | key | definition (reference `benchmarker.benchmark`) |
//! |---|---|
//! | `frequency` | calls per second of the controller at 1000 random states θ ~ U[−π, π), θ̇ ~ U[−2π, 2π) |
//! | `swingup_time` | mean over the regular runs that touched the goal of their touch time (`inf` if none) |
//! | `energy` | mean over the regular runs of Σ \|E(x_{k+1}) − E(zero-torque step from x_k)\|, J |
//! | `smoothness` | mean over the regular runs of std(diff(τ)), N·m |
//! | `consistency` | runs from θ ~ U[−π, π), θ̇ ~ U[−3π, 3π) that touch the goal within max_time |
//! | `robustness` | runs from [0, 0] with four 1 s pushes U[−2, 2] N·m at t > 0, 2.67, 5.33, 8 s that touch the goal |
//! | `sensitivity` | runs on a plant with m, l, b, F_c, I each set to (p + U·0.1)·(U + 0.5) that touch the goal |
//! | `reduced_torque_limit` | how many of 10, 5, 2.5, 2, 1.5, 1, 0.5, 0.25, 0.1 N·m, in order, allow a touch within 10·max_time (stops at the first failure) |
//! | `min_successful_torque` | the last successful limit of that list (`inf` if none) |
//!
//! The `_stay` keys repeat swing-up time, consistency, robustness, sensitivity and the torque
//! limits with the strict success "inside the goal region from some step until the end of the
//! run" (see [`super::criteria`]); those runs go on to their time limit instead of stopping at
//! the first touch, so late pushes and slow drifts count.
//!
//! **Random numbers** come from numpy's MT19937 seeded like `np.random.seed(seed)`, drawn in the
//! reference's order: 1000 positions then 1000 velocities for the speed test, 2 per
//! consistency run, 1 per push started before the touch, 10 per sensitivity run. All draws
//! except the pushes' are made up front; the robustness runs (whose draw count depends on their
//! outcome) run one after another on one thread while the other checks run in parallel (rayon),
//! so results do not depend on the thread count. Pushes that start after the touch (needed only
//! by `robustness_stay`) draw from a second generator seeded with `seed ^ 0x5eed`.

use super::criteria::{
    EpisodeSpec, Pushes, RegularOutcome, RunOutcome, RunSetup, controller_frequency_hz, episode, modified_plant,
    regular_execution,
};
use super::npmath::mean;
use super::progress::Progress;
use crate::controllers::Controller;
use crate::plant::{ReferencePlant, State};
use crate::rng::Mt19937;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::Mutex;
use thiserror::Error;

/// The reduced-torque-limit check's limits, N·m, in the order tried.
pub const TORQUE_LIMITS_NM: [f64; 9] = [10.0, 5.0, 2.5, 2.0, 1.5, 1.0, 0.5, 0.25, 0.1];
/// Controller calls timed by the frequency check.
pub const SPEED_CALLS: usize = 1000;
/// Timed passes of the frequency check (the fastest counts).
pub const SPEED_PASSES: usize = 5;

/// Builds a fresh controller (goal already set); called once per worker thread.
pub type ControllerFactory<'a> = dyn Fn() -> Result<Box<dyn Controller>, String> + Sync + 'a;

/// Settings of one benchmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchConfig {
    /// The simulated plant (the reference model with its torque clip).
    pub plant: ReferencePlant,
    /// Step, s.
    pub dt_s: f64,
    /// Duration of a run, s.
    pub max_time_s: f64,
    /// Runs per check.
    pub iterations: usize,
    /// Seed of the random numbers (`np.random.seed`).
    pub seed: u32,
    /// Also compute the strict `_stay` variants (runs then go on to their time limit).
    pub stay: bool,
    /// Run the frequency check (its 2000 draws come first; off, as in the robustness
    /// leaderboard, the other draws start at the beginning of the stream and `frequency` is NaN).
    pub speed: bool,
}

/// Why a benchmark could not run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BenchError {
    /// A setting is out of range.
    #[error("'{name}' = {value} is out of range (accepted: {accepted})")]
    Setting {
        /// Setting name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The accepted range.
        accepted: &'static str,
    },
    /// The controller could not be built.
    #[error("cannot build the controller: {0}")]
    Build(String),
}

impl BenchConfig {
    /// The reference example's setup: dt 0.01 s, max time 10 s, 100 iterations, seed 0.
    pub fn reference(plant: ReferencePlant) -> Self {
        Self { plant, dt_s: 0.01, max_time_s: 10.0, iterations: 100, seed: 0, stay: true, speed: true }
    }

    /// Check the settings.
    pub fn validate(&self) -> Result<(), BenchError> {
        let bad = |name, value, accepted| Err(BenchError::Setting { name, value, accepted });
        if !(self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= 1.0) {
            return bad("dt", self.dt_s, "0 < dt ≤ 1 s");
        }
        if !(self.max_time_s.is_finite() && self.max_time_s >= self.dt_s && self.max_time_s <= 1e4) {
            return bad("max_time", self.max_time_s, "dt ≤ max_time ≤ 10000 s");
        }
        if 10.0 * self.max_time_s / self.dt_s > 1e8 {
            return bad("max_time/dt", self.max_time_s / self.dt_s, "at most 1e7 steps per run");
        }
        if self.iterations == 0 || self.iterations > 1_000_000 {
            return bad("iterations", self.iterations as f64, "1 ≤ iterations ≤ 1000000");
        }
        Ok(())
    }

    fn setup(&self) -> RunSetup {
        RunSetup { plant: self.plant, dt_s: self.dt_s, max_time_s: self.max_time_s }
    }

    fn episode(&self, plant: ReferencePlant, x0: State, limit_s: f64, clip_nm: f64) -> EpisodeSpec {
        EpisodeSpec { plant, x0, dt_s: self.dt_s, limit_s, clip_nm, stop_at_touch: !self.stay }
    }

    /// Runs a benchmark performs (for the progress bar; the torque-limit list counts fully).
    pub fn total_runs(&self) -> usize {
        4 * self.iterations + TORQUE_LIMITS_NM.len()
    }
}

/// The strict variants: success means "inside the goal region until the end of the run".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StayResult {
    /// Mean start time of the final stay over the regular runs that stayed, s (`inf` if none).
    pub swingup_time_stay: f64,
    /// Random starts that end inside the goal region.
    pub consistency_stay: u32,
    /// Pushed runs that end inside the goal region (all four pushes happen).
    pub robustness_stay: u32,
    /// Modified plants that end inside the goal region.
    pub sensitivity_stay: u32,
    /// Torque limits, in order, whose 10·max_time run ends inside the goal region.
    pub reduced_torque_limit_stay: u32,
    /// The last of those limits (`inf` if none).
    pub min_successful_torque_stay: f64,
}

/// The outcome of one benchmark, with the reference's `benchmark.yml` keys.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchResult {
    /// Controller calls per second.
    pub frequency: f64,
    /// Mean touch time of the regular runs, s (`inf` if none touched).
    pub swingup_time: f64,
    /// Mean energy criterion, J.
    pub energy: f64,
    /// Mean std of the torque differences, N·m.
    pub smoothness: f64,
    /// Successful random starts.
    pub consistency: u32,
    /// Successful pushed runs.
    pub robustness: u32,
    /// Successful modified plants.
    pub sensitivity: u32,
    /// Successful torque limits before the first failure.
    pub reduced_torque_limit: u32,
    /// Smallest successful torque limit, N·m (`inf` if none).
    pub min_successful_torque: f64,
    /// Runs per check.
    pub iterations: u32,
    /// Regular runs that touched the goal.
    pub swingup_successes: u32,
    /// Runs ended by a controller error (counted as failures).
    pub controller_errors: u32,
    /// The strict variants, when computed.
    pub stay: Option<StayResult>,
}

/// Controllers for the worker threads, built on demand and reused (reset before each run).
struct Pool<'a> {
    make: &'a ControllerFactory<'a>,
    free: Mutex<Vec<Box<dyn Controller>>>,
}

impl<'a> Pool<'a> {
    fn new(make: &'a ControllerFactory<'a>) -> Self {
        Self { make, free: Mutex::new(Vec::new()) }
    }

    fn with<R>(&self, f: impl FnOnce(&mut dyn Controller) -> R) -> Result<R, BenchError> {
        let taken = self.free.lock().unwrap_or_else(|e| e.into_inner()).pop();
        let mut c = match taken {
            Some(c) => c,
            None => (self.make)().map_err(BenchError::Build)?,
        };
        let r = f(c.as_mut());
        self.free.lock().unwrap_or_else(|e| e.into_inner()).push(c);
        Ok(r)
    }
}

/// Run the benchmark for the controllers `make` builds.
pub fn run_benchmark(
    cfg: &BenchConfig,
    make: &ControllerFactory<'_>,
    progress: &Progress,
) -> Result<BenchResult, BenchError> {
    cfg.validate()?;
    let pool = Pool::new(make);
    let mut rng = Mt19937::new(cfg.seed);
    let frequency = if cfg.speed { frequency(&pool, &mut rng)? } else { f64::NAN };
    let starts: Vec<State> = (0..cfg.iterations)
        .map(|_| {
            let p = rng.rand() * 2.0 * PI - PI;
            State::new(p, rng.rand() * 6.0 * PI - 3.0 * PI)
        })
        .collect();
    let (chain, rest) = rayon::join(
        || robustness_then_sensitivity(cfg, &pool, &mut rng, progress),
        || {
            rayon::join(
                || par_runs(&pool, cfg.iterations, progress, |_, c| regular_execution(&cfg.setup(), c)),
                || rayon::join(|| consistency(cfg, &pool, &starts, progress), || torque_limits(cfg, &pool, progress)),
            )
        },
    );
    let (robust, sens) = chain?;
    let (regular, (consist, torque)) = rest;
    Ok(aggregate(cfg, frequency, &regular?, &consist?, &robust, &sens, torque?))
}

/// `check_speed`: 1000 positions, then 1000 velocities, then the timed calls.
fn frequency(pool: &Pool<'_>, rng: &mut Mt19937) -> Result<f64, BenchError> {
    let pos: Vec<f64> = (0..SPEED_CALLS).map(|_| rng.rand() * 2.0 * PI - PI).collect();
    let vel: Vec<f64> = (0..SPEED_CALLS).map(|_| rng.rand() * 4.0 * PI - 2.0 * PI).collect();
    let states: Vec<State> = pos.iter().zip(&vel).map(|(&p, &v)| State::new(p, v)).collect();
    pool.with(|c| controller_frequency_hz(c, &states, SPEED_PASSES))
}

fn par_runs<R: Send>(
    pool: &Pool<'_>,
    n: usize,
    progress: &Progress,
    f: impl Fn(usize, &mut dyn Controller) -> R + Sync,
) -> Result<Vec<R>, BenchError> {
    (0..n)
        .into_par_iter()
        .map(|i| {
            let r = pool.with(|c| f(i, c));
            progress.tick();
            r
        })
        .collect()
}

fn consistency(
    cfg: &BenchConfig,
    pool: &Pool<'_>,
    starts: &[State],
    progress: &Progress,
) -> Result<Vec<RunOutcome>, BenchError> {
    par_runs(pool, starts.len(), progress, |i, c| {
        episode(&cfg.episode(cfg.plant, starts[i], cfg.max_time_s, f64::INFINITY), c, &mut |_, _| 0.0)
    })
}

type Chain = Result<(Vec<RunOutcome>, Vec<RunOutcome>), BenchError>;

/// Robustness one run after another (its draw count depends on the outcomes), then the
/// sensitivity plants from the same stream, run in parallel.
fn robustness_then_sensitivity(cfg: &BenchConfig, pool: &Pool<'_>, rng: &mut Mt19937, progress: &Progress) -> Chain {
    let mut aux = Mt19937::new(cfg.seed ^ 0x5eed);
    let spec = cfg.episode(cfg.plant, State::DOWN, cfg.max_time_s, f64::INFINITY);
    let robust = pool.with(|c| {
        (0..cfg.iterations)
            .map(|_| {
                let mut pushes = Pushes::new(cfg.max_time_s);
                let mut push = |t: f64, touched: bool| pushes.at(t, || if touched { aux.rand() } else { rng.rand() });
                let o = episode(&spec, c, &mut push);
                progress.tick();
                o
            })
            .collect::<Vec<_>>()
    })?;
    let plants: Vec<ReferencePlant> = (0..cfg.iterations).map(|_| modified_plant(&cfg.plant, || rng.rand())).collect();
    let sens = par_runs(pool, plants.len(), progress, |i, c| {
        episode(&cfg.episode(plants[i], State::DOWN, cfg.max_time_s, f64::INFINITY), c, &mut |_, _| 0.0)
    })?;
    Ok((robust, sens))
}

/// Successful limits before the first failure: (touch count, stay count).
fn torque_limits(cfg: &BenchConfig, pool: &Pool<'_>, progress: &Progress) -> Result<(u32, u32), BenchError> {
    pool.with(|c| {
        let (mut touch, mut stay, mut stay_going) = (0, 0, true);
        for &tl in &TORQUE_LIMITS_NM {
            let o = episode(&cfg.episode(cfg.plant, State::DOWN, 10.0 * cfg.max_time_s, tl), c, &mut |_, _| 0.0);
            progress.tick();
            stay_going &= o.stayed();
            stay += u32::from(stay_going);
            if !o.touched() {
                break;
            }
            touch += 1;
        }
        (touch, stay)
    })
}

fn count(runs: &[RunOutcome], f: impl Fn(&RunOutcome) -> bool) -> u32 {
    runs.iter().filter(|r| f(r)).count() as u32
}

fn mean_finite(times: impl Iterator<Item = Option<f64>>) -> f64 {
    let v: Vec<f64> = times.flatten().collect();
    if v.is_empty() { f64::INFINITY } else { mean(&v) }
}

fn min_torque(n: u32) -> f64 {
    n.checked_sub(1).map_or(f64::INFINITY, |i| TORQUE_LIMITS_NM[i as usize])
}

fn aggregate(
    cfg: &BenchConfig,
    frequency: f64,
    regular: &[RegularOutcome],
    consist: &[RunOutcome],
    robust: &[RunOutcome],
    sens: &[RunOutcome],
    (rtl, rtl_stay): (u32, u32),
) -> BenchResult {
    let ok = |r: &RegularOutcome| !r.run.controller_error;
    let all = regular.iter().map(|r| &r.run).chain(consist).chain(robust).chain(sens);
    let stay = cfg.stay.then(|| StayResult {
        swingup_time_stay: mean_finite(regular.iter().filter(|r| ok(r)).map(|r| r.run.goal.stay_s)),
        consistency_stay: count(consist, RunOutcome::stayed),
        robustness_stay: count(robust, RunOutcome::stayed),
        sensitivity_stay: count(sens, RunOutcome::stayed),
        reduced_torque_limit_stay: rtl_stay,
        min_successful_torque_stay: min_torque(rtl_stay),
    });
    BenchResult {
        frequency,
        swingup_time: mean_finite(regular.iter().filter(|r| ok(r)).map(|r| r.run.goal.touch_s)),
        energy: mean(&regular.iter().map(|r| r.energy_j).collect::<Vec<_>>()),
        smoothness: mean(&regular.iter().map(|r| r.smoothness_nm).collect::<Vec<_>>()),
        consistency: count(consist, RunOutcome::touched),
        robustness: count(robust, RunOutcome::touched),
        sensitivity: count(sens, RunOutcome::touched),
        reduced_torque_limit: rtl,
        min_successful_torque: min_torque(rtl),
        iterations: cfg.iterations as u32,
        swingup_successes: regular.iter().filter(|r| r.run.touched()).count() as u32,
        controller_errors: all.filter(|r| r.controller_error).count() as u32,
        stay,
    }
}
