//! Recorder throughput: samples/s into `.rrd` + CSV (and each alone), and the memory a long
//! 4 kHz session needs. First a table from one long in-process run (default 240 000 samples =
//! 4 kHz × 60 s; `PENDULUM_BENCH_SAMPLES=2400000` is 4 kHz × 10 min) with the peak RSS growth,
//! then divan benchmarks of 4 000-sample bursts. Figures go to docs/recording.md and
//! docs/performance.md.
//!
//! Run: `cargo bench --bench record`. In test mode (`cargo test --all-targets` runs it without
//! `--bench`, as divan decides) it runs once with 4 000 samples.

#![allow(missing_docs, clippy::unwrap_used)]

use divan::Bencher;
use pendulum::config::Profile;
use pendulum::record::{Recorder, RecorderConfig, RecordingMeta};
use pendulum::telemetry::{SessionState, Telemetry};
use std::path::Path;
use std::time::Instant;

fn sample(tick: u64) -> Telemetry {
    let t = tick as f64 / 4000.0;
    Telemetry {
        tick,
        time_s: t,
        pos_rad: (0.7 * t).sin() * 3.0,
        vel_rad_s: (0.7 * t).cos() * 2.1,
        torque_nm: (3.0 * t).sin(),
        des_torque_nm: (3.0 * t).sin(),
        energy_j: 1.4 + 0.1 * t.sin(),
        controller: "lqr",
        state: SessionState::Running,
        motor_enabled: true,
        compute_s: 3e-6,
        ..Telemetry::default()
    }
}

fn config(dir: &Path, rrd: bool, csv: bool) -> RecorderConfig {
    RecorderConfig {
        rrd: rrd.then(|| dir.join("b.rrd")),
        csv: csv.then(|| dir.join("b.csv")),
        connect: None,
        no_rrd_footer: std::env::var_os("PENDULUM_BENCH_NO_FOOTER").is_some(),
    }
}

fn meta() -> RecordingMeta {
    RecordingMeta::new(&Profile::builtin_sim(&["loop.rate_hz=4000".parse().unwrap()]).unwrap(), "lqr")
}

/// Peak resident set size of this process, KiB (Linux).
fn peak_rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

fn long_run(n: u64, rrd: bool, csv: bool) {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path(), rrd, csv);
    let rss0 = peak_rss_kib();
    let t0 = Instant::now();
    let mut rec = Recorder::open(&cfg, &meta()).unwrap();
    for k in 0..n {
        rec.push(&sample(k));
    }
    let s = rec.finish(None);
    let wall = t0.elapsed().as_secs_f64();
    let size =
        |p: &Option<std::path::PathBuf>| p.as_ref().and_then(|p| std::fs::metadata(p).ok()).map_or(0, |m| m.len());
    let bytes = size(&cfg.rrd) + size(&cfg.csv);
    println!(
        "{:>10} {:>10} {:>12.0} {:>8.2} {:>10.1} {:>10.1} {:>10}",
        match (rrd, csv) {
            (true, true) => "rrd+csv",
            (true, false) => "rrd",
            _ => "csv",
        },
        s.samples,
        s.samples as f64 / wall,
        wall,
        bytes as f64 / 1e6,
        bytes as f64 / s.samples as f64,
        (peak_rss_kib().saturating_sub(rss0)) / 1024
    );
    assert!(s.errors.is_empty(), "{:?}", s.errors);
}

fn main() {
    // divan's own rule: benchmarking needs `--bench` (cargo bench passes it); otherwise test mode.
    let test = !std::env::args().any(|a| a == "--bench") || std::env::args().any(|a| a == "--test");
    let default = if test { 4_000 } else { 240_000 };
    let n = std::env::var("PENDULUM_BENCH_SAMPLES").ok().and_then(|s| s.parse().ok()).unwrap_or(default);
    println!("recorder throughput, {n} synthetic 4 kHz samples in one process, as fast as possible");
    println!(
        "{:>10} {:>10} {:>12} {:>8} {:>10} {:>10} {:>10}",
        "sinks", "samples", "samples/s", "wall_s", "MB", "B/sample", "ΔpeakMiB"
    );
    long_run(n, true, true);
    long_run(n, false, true);
    long_run(n, true, false);
    divan::main();
}

fn burst(bencher: Bencher, rrd: bool, csv: bool) {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path(), rrd, csv);
    let mut rec = Recorder::open(&cfg, &meta()).unwrap();
    let mut tick = 0u64;
    bencher.counter(divan::counter::ItemsCount::new(4000usize)).bench_local(|| {
        for _ in 0..4000 {
            rec.push(&sample(tick));
            tick += 1;
        }
    });
    rec.finish(None);
}

/// One second of 4 kHz samples into `.rrd` + CSV.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn rrd_and_csv_4000(bencher: Bencher) {
    burst(bencher, true, true);
}

/// One second of 4 kHz samples into the CSV only.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn csv_4000(bencher: Bencher) {
    burst(bencher, false, true);
}

/// One second of 4 kHz samples into the `.rrd` only.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn rrd_4000(bencher: Bencher) {
    burst(bencher, true, false);
}
