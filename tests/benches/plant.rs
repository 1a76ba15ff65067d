//! Plant, simulator and controller-call benchmarks (divan). Figures go to docs/performance.md.
//!
//! Run: `cargo bench --bench plant`.

#![allow(missing_docs, clippy::unwrap_used)]

use divan::{Bencher, black_box};
use pendulum::config::Profile;
use pendulum::controllers::{Measurement, build_controller};
use pendulum::plant::{PendulumParams, Scheme, State};
use pendulum::sim::{NoHooks, SimSpec, simulate};

fn main() {
    divan::main();
}

#[divan::bench]
fn rk4_step(b: Bencher) {
    let p = PendulumParams::reference_benchmark();
    let x = State::new(1.0, 0.3);
    b.bench(|| Scheme::Rk4.step(black_box(&p), black_box(&x), black_box(0.5), 1e-3));
}

#[divan::bench(args = ["none", "energy-shaping-lqr"])]
fn simulate_10s_dt_1ms(b: Bencher, controller: &str) {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let spec = SimSpec { t0_s: 0.0, tf_s: 10.0, dt_s: 1e-3, integrator: Scheme::Rk4 };
    b.bench_local(|| {
        let (mut c, _) = build_controller(controller, &profile).unwrap();
        simulate(&profile.reference_plant(), State::DOWN, &spec, c.as_mut(), &mut NoHooks).unwrap()
    });
}

const CONTROLLERS: &[&str] = &[
    "none",
    "open-loop",
    "open-loop-rows",
    "pid",
    "tvlqr",
    "gravity-compensation",
    "energy-shaping",
    "lqr",
    "energy-shaping-lqr",
    "open-loop-lqr",
    "tvlqr-lqr",
    "sac-reference",
    "sac-reference-sampling",
];

/// One controller call at pseudo-random states, as the reference's `check_speed`
/// (θ ∈ [−π, π), θ̇ ∈ [−2π, 2π)); time advances by 1 ms per call and wraps every 10 s.
#[divan::bench(args = CONTROLLERS)]
fn controller_call(b: Bencher, name: &str) {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let (mut c, _) = build_controller(name, &profile).unwrap();
    let states: Vec<(f64, f64)> = (0..1024u64)
        .map(|i| {
            let h = (i.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11) as f64 / (1u64 << 53) as f64;
            let g = (i.wrapping_mul(0xD1B5_4A32_D192_ED03) >> 11) as f64 / (1u64 << 53) as f64;
            (
                h * 2.0 * std::f64::consts::PI - std::f64::consts::PI,
                g * 4.0 * std::f64::consts::PI - 2.0 * std::f64::consts::PI,
            )
        })
        .collect();
    let mut k = 0usize;
    b.bench_local(|| {
        k = k.wrapping_add(1);
        let (pos, vel) = states[k & 1023];
        let t = (k % 10_000) as f64 * 1e-3;
        if k.is_multiple_of(10_000) {
            c.reset(&State::DOWN);
        }
        black_box(c.control(&Measurement { pos_rad: pos, vel_rad_s: vel, torque_nm: 0.0, time_s: t }).unwrap())
    });
}

/// TVLQR setup: load the 10 s iLQR trajectory and solve the Riccati equation along it.
#[divan::bench]
fn tvlqr_setup(b: Bencher) {
    let profile = Profile::builtin_sim(&[]).unwrap();
    b.bench(|| build_controller("tvlqr", &profile).unwrap());
}
