//! Planner benchmarks (divan): the reference's trajectory-optimisation cases and one
//! warm-started MPC step. Figures go to docs/planners.md.
//!
//! Run: `cargo bench --bench planners`.

#![allow(missing_docs, clippy::unwrap_used)]

use divan::{Bencher, black_box};
use pendulum::config::{Override, Profile};
use pendulum::controllers::ilqr_mpc::{IlqrMpc, IlqrMpcSettings};
use pendulum::controllers::{Controller, Measurement};
use pendulum::planners::preset::PlanPreset;
use pendulum::plant::State;

fn main() {
    divan::main();
}

/// Plan `preset`; a failed solve panics (it is never timed), and direct collocation must also
/// meet its stopping test (iLQR and Box-FDDP run their iteration budgets, as the reference's do).
fn run(preset: &str, sets: &[String]) -> f64 {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let overrides: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("planners/{preset}.toml"));
    let loaded = PlanPreset::load(&path, &overrides).unwrap();
    let mut planner = loaded.planner(&profile.pendulum, profile.torque_limit).unwrap();
    let plan = planner.plan(&mut |_| {}).unwrap_or_else(|e| panic!("{preset} {sets:?}: {e}"));
    assert!(plan.converged || !preset.starts_with("dircol"), "{preset} {sets:?}: {}", plan.info.status);
    plan.cost
}

/// Drake DirectCollocation (SNOPT): N = 20 0.28 s, N = 50 2.6 s, N = 100 failed. Warm-started
/// from a Box-FDDP swing-up (our default).
#[divan::bench(args = [20, 50, 100], sample_count = 5)]
fn dircol(b: Bencher, n: usize) {
    b.bench(|| run("dircol-swingup", &[format!("plan.n={n}")]));
}

/// The same, started cold from the straight line with zero torque, as Drake's example starts:
/// like for like with the reference's figures above.
#[divan::bench(args = [20, 50, 100], sample_count = 5)]
fn dircol_cold(b: Bencher, n: usize) {
    b.bench(|| run("dircol-swingup", &[format!("plan.n={n}"), "plan.warm_start=false".into()]));
}

/// Crocoddyl Box-FDDP, 300 × 0.01 s: 0.24 s.
#[divan::bench(sample_count = 10)]
fn box_fddp_300(b: Bencher) {
    b.bench(|| run("boxfddp-swingup", &[]));
}

/// Python iLQR, N = 300 / 1000, 100 iterations: 4.3–6.6 s / 14–21 s.
#[divan::bench(args = ["ilqr-swingup", "ilqr-n1000"], sample_count = 10)]
fn ilqr(b: Bencher, preset: &str) {
    b.bench(|| run(preset, &[]));
}

/// One warm-started MPC step, horizon 50, one iteration (Crocoddyl FDDP MPC: 0.78 ms median).
#[divan::bench]
fn ilqr_mpc_step(b: Bencher) {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let mut c = IlqrMpc::new(&profile.pendulum, profile.torque_limit, IlqrMpcSettings::reference_benchmark()).unwrap();
    c.set_goal(&State::UPRIGHT);
    c.reset(&State::DOWN);
    let mut t: f64 = 0.0;
    b.bench_local(|| {
        t += 0.02;
        let x = State::new((t * 1.7).sin() * 2.0, (t * 0.9).cos());
        c.control(&black_box(Measurement::of_state(&x, t))).unwrap()
    });
}

/// The top LQR of the region-of-attraction cases (m 0.57288, l 0.5, b 0.15, Q diag(10, 1),
/// R 1, τmax 1 N·m) and the true plant.
fn roa_case() -> (pendulum::plant::ReferencePlant, pendulum::controllers::lqr::Lqr) {
    let profile = Profile::builtin_sim(&["pendulum.damping_nms=0.15".parse().unwrap()]).unwrap();
    let limit = pendulum::actuator::TorqueLimit::new(1.0);
    let lqr = pendulum::roa::clipped_lqr(profile.pendulum, limit, Default::default()).unwrap();
    (pendulum::plant::ReferencePlant::new(profile.pendulum, 1.0), lqr)
}

/// Najafi's sampling, 10 000 samples (the reference's `najafi_based_sampling`: 0.41–0.50 s on
/// this machine, data/golden/roa/najafi.json).
#[divan::bench(sample_count = 10)]
fn roa_sampling(b: Bencher) {
    let (plant, lqr) = roa_case();
    b.bench(|| pendulum::roa::najafi(&plant, &lqr, 10_000, 0).unwrap().rho);
}

/// The SOS estimates (the reference's, drake 1.22 + CSDP, data/golden/roa/sos.json:
/// `SOSequalityConstrained` 0.455–0.474 s, `SOSlineSearch` 0.70–1.04 s). The line search with
/// and without the counterexample screen.
#[cfg(feature = "sos")]
#[divan::bench(args = ["sos-equality", "sos-line-search", "sos-line-search-unscreened"], sample_count = 5)]
fn roa_sos(b: Bencher, method: &str) {
    use pendulum::roa::sos;
    let (_, lqr) = roa_case();
    let (s, k) = (lqr.s(), lqr.k());
    let p = Profile::builtin_sim(&["pendulum.damping_nms=0.15".parse().unwrap()]).unwrap().pendulum;
    let cl = sos::ClosedLoop::new(&p, 1.0, [k[0], k[1]], [s[(0, 0)], s[(0, 1)], s[(1, 0)], s[(1, 1)]]);
    b.bench(|| match method {
        "sos-equality" => sos::equality(&cl).unwrap().rho,
        "sos-line-search" => sos::line_search(&cl, true).unwrap().rho,
        _ => sos::line_search(&cl, false).unwrap().rho,
    });
}
