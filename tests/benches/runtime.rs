//! Control-loop timing on the simulated motor: paced sessions of ~2 s at 200 Hz, 1 kHz and
//! 4 kHz (the one-motor CAN limit), printing start jitter p50/p99/max and compute time per
//! tick from the session's own statistics, then a divan benchmark of unpaced ticks.
//! Figures go to docs/performance.md.
//!
//! Run: `cargo bench --bench runtime` (`PENDULUM_BENCH_SECONDS` changes the 2 s). In test mode
//! (`cargo test --all-targets` runs it without `--bench`) each paced session lasts 0.05 s and
//! only its tick count is checked.

#![allow(missing_docs, clippy::unwrap_used)]

use divan::Bencher;
use pendulum::config::Profile;
use pendulum::controllers::build_controller;
use pendulum::hardware::sim_motor::SimMotor;
use pendulum::plant::State;
use pendulum::runtime::{Command, SessionBuilder, SessionConfig};
use pendulum::telemetry::LoopStats;

fn main() {
    // divan's own rule: benchmarking needs `--bench` (cargo bench passes it); otherwise test mode.
    let test = !std::env::args().any(|a| a == "--bench") || std::env::args().any(|a| a == "--test");
    let default_s = if test { 0.05 } else { 2.0 };
    let seconds: f64 = std::env::var("PENDULUM_BENCH_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(default_s);
    println!("paced control loop, simulated motor, energy-shaping-lqr, {seconds} s each");
    println!(
        "{:>8} {:>7} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9}",
        "rate_hz", "ticks", "rate", "jit_p50", "jit_p99", "jit_max", "cmp_p50", "cmp_p99", "overruns"
    );
    for rate_hz in [200.0, 1000.0, 4000.0] {
        let s = paced(rate_hz, seconds);
        assert_eq!(s.ticks, (rate_hz * seconds) as u64, "the session ran its ticks");
        let us = |v: f64| format!("{:.1}µs", v * 1e6);
        println!(
            "{:>8} {:>7} {:>10.1} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9}",
            rate_hz,
            s.ticks,
            s.rate_hz,
            us(s.jitter_p50_s),
            us(s.jitter_p99_s),
            us(s.jitter_max_s),
            us(s.compute_p50_s),
            us(s.compute_p99_s),
            s.overruns
        );
    }
    divan::main();
}

fn session(rate_hz: f64, ticks: u64, fast: bool) -> LoopStats {
    let profile = Profile::builtin_sim(&[format!("loop.rate_hz={rate_hz}").parse().unwrap()]).unwrap();
    let motor = SimMotor::from_profile(&profile).unwrap().with_state(State::new(0.2, 0.0));
    let (controller, _) = build_controller("energy-shaping-lqr", &profile).unwrap();
    let mut b = SessionBuilder::new(SessionConfig::from_profile(&profile))
        .at(0, Command::Arm)
        .at(1, Command::Start)
        .at(ticks, Command::Quit);
    if fast {
        b = b.fast();
    }
    b.spawn(Box::new(motor), controller).unwrap().join().unwrap().stats
}

fn paced(rate_hz: f64, seconds: f64) -> LoopStats {
    session(rate_hz, (rate_hz * seconds) as u64, false)
}

/// 1000 unpaced ticks (thread start, arm, run, quit): the loop's own cost per tick.
#[divan::bench]
fn fast_session_1000_ticks(b: Bencher) {
    b.bench(|| session(1000.0, 1000, true));
}

/// One predictive-guard check (0.3 s at 200 Hz: 60 RK4 steps of the MIT law) on a safe state.
#[divan::bench]
fn guard_check(b: Bencher) {
    use pendulum::actuator::MotorCommand;
    use pendulum::runtime::guard::Guard;
    let p = Profile::builtin_sim(&[]).unwrap();
    let g = Guard::new(p.pendulum, 12.0, 0.005, 0.3, 20.0, 11.0).unwrap();
    let cmd = MotorCommand::torque(1.0);
    b.bench(|| g.check(divan::black_box(&State::new(0.5, 1.0)), divan::black_box(&cmd)));
}

/// One shadow-model update (one RK4 step of the MIT law and the residual).
#[divan::bench]
fn shadow_update(b: Bencher) {
    use pendulum::actuator::MotorCommand;
    use pendulum::runtime::shadow::Shadow;
    let p = Profile::builtin_sim(&[]).unwrap();
    let mut s = Shadow::new(p.pendulum, 12.0, 0.005, 0.25, 0.02);
    let cmd = MotorCommand::torque(1.0);
    let x = State::new(0.5, 1.0);
    b.bench_local(|| s.update(Some(divan::black_box(&x)), Some(divan::black_box(&cmd))));
}

/// One Kalman-filter velocity estimate (predict with the MIT law, update with θ and θ̇).
#[divan::bench]
fn estimate_kalman(b: Bencher) {
    use pendulum::actuator::MotorCommand;
    use pendulum::config::Estimation;
    use pendulum::runtime::estimate::Estimator;
    let p = Profile::builtin_sim(&[]).unwrap();
    let kind = Estimation::Kalman { q_pos: 1e-6, q_vel: 1e-2, r_pos: 0.001, r_vel: 0.05 };
    let mut e = Estimator::new(kind, p.pendulum, 12.0, 0.005);
    let cmd = MotorCommand::torque(1.0);
    let x = State::new(0.5, 1.0);
    b.bench_local(|| e.update(Some(divan::black_box(&x)), Some(divan::black_box(&cmd))));
}
