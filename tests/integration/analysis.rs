//! The benchmark criteria on controllers with known answers, seed reproducibility, the
//! reference's published seed-0 result, the leaderboard metrics, plots and bad arguments.

use pendulum::analysis::benchmark::ControllerFactory;
use pendulum::analysis::criteria::{EpisodeSpec, RunSetup, episode, in_goal, regular_execution};
use pendulum::analysis::progress::Progress;
use pendulum::analysis::{BenchConfig, BenchResult, run_benchmark};
use pendulum::config::Profile;
use pendulum::controllers::{Controller, ZeroTorque, build_controller};
use pendulum::plant::{ReferencePlant, Scheme, State};
use pendulum::rng::Mt19937;
use std::f64::consts::PI;
use std::process::{Command, Output};

fn bench(name: &str, iterations: usize, seed: u32) -> BenchResult {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let name = name.to_string();
    let make = move || -> Result<Box<dyn Controller>, String> {
        build_controller(&name, &profile).map(|(c, _)| c).map_err(|e| e.to_string())
    };
    let make: &ControllerFactory = &make;
    let mut cfg = BenchConfig::reference(ReferencePlant::reference_benchmark());
    cfg.iterations = iterations;
    cfg.seed = seed;
    run_benchmark(&cfg, make, &Progress::new(cfg.total_runs())).unwrap()
}

fn without_frequency(mut r: BenchResult) -> BenchResult {
    r.frequency = 0.0;
    r
}

#[test]
fn zero_torque_never_swings_up_and_uses_no_energy() {
    let r = bench("none", 20, 0);
    assert_eq!(r.swingup_time, f64::INFINITY);
    assert_eq!(r.swingup_successes, 0);
    assert_eq!(r.energy, 0.0, "zero torque: every step equals the zero-torque reference step");
    assert_eq!(r.smoothness, 0.0);
    assert_eq!((r.robustness, r.sensitivity), (0, 0), "free swings from [0, 0] never reach the top");
    assert_eq!((r.reduced_torque_limit, r.min_successful_torque), (0, f64::INFINITY));
    // consistency: exactly the random starts whose free motion passes through the goal region,
    // with the starts drawn as the reference (after the 2 × 1000 draws of the speed test)
    let mut rng = Mt19937::new(0);
    (0..2000).for_each(|_| {
        rng.rand();
    });
    let p = ReferencePlant::reference_benchmark();
    let mut expected = 0;
    for _ in 0..20 {
        let th = rng.rand() * 2.0 * PI - PI;
        let mut x = State::new(th, rng.rand() * 6.0 * PI - 3.0 * PI);
        let mut t = 0.0;
        while t < 10.0 {
            x = p.step(Scheme::Rk4, &x, 0.0, 0.01);
            t += 0.01;
            if in_goal(&x) {
                expected += 1;
                break;
            }
        }
    }
    assert_eq!(r.consistency, expected);
    assert_eq!(r.controller_errors, 0);
}

#[test]
fn lqr_started_at_the_top_succeeds_at_time_zero() {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let (mut c, _) = build_controller("lqr", &profile).unwrap();
    let spec = EpisodeSpec {
        plant: profile.reference_plant(),
        x0: State::UPRIGHT,
        dt_s: 0.01,
        limit_s: 10.0,
        clip_nm: f64::INFINITY,
        stop_at_touch: false,
    };
    let o = episode(&spec, c.as_mut(), &mut |_, _| 0.0);
    assert_eq!(o.goal.touch_s, Some(0.0), "the first step already lands in the goal region");
    assert_eq!(o.goal.stay_s, Some(0.0), "and it never leaves");
    assert_eq!(o.steps, 1001, "accumulated time reaches 10 s after 1001 steps");
    let stop = episode(&EpisodeSpec { stop_at_touch: true, ..spec }, c.as_mut(), &mut |_, _| 0.0);
    assert_eq!(stop.steps, 1, "the reference loop stops at the first success");
}

#[test]
fn regular_execution_of_zero_torque_runs_all_steps() {
    let setup = RunSetup { plant: ReferencePlant::reference_benchmark(), dt_s: 0.01, max_time_s: 10.0 };
    let o = regular_execution(&setup, &mut ZeroTorque);
    assert_eq!(o.run.steps, 1000, "int(max_time/dt) steps");
    assert_eq!((o.energy_j, o.smoothness_nm), (0.0, 0.0));
    assert_eq!(o.run.goal.touch_s, None);
}

#[test]
fn energy_shaping_lqr_matches_the_reference_seed_0() {
    // The reference benchmarker, seed 0, 10 iterations (`docs/reference.md#stored-results`)
    let r = bench("energy-shaping-lqr", 10, 0);
    assert_eq!((r.consistency, r.robustness, r.sensitivity), (10, 10, 7));
    assert_eq!((r.reduced_torque_limit, r.min_successful_torque), (6, 1.0));
    assert!((r.swingup_time - 1.89).abs() < 1e-9, "{}", r.swingup_time);
    assert!((r.energy - 6.350063).abs() < 1e-6, "{}", r.energy);
    assert!((r.smoothness - 0.0651227).abs() < 1e-7, "{}", r.smoothness);
    let s = r.stay.unwrap();
    assert!(s.swingup_time_stay >= r.swingup_time);
    assert!(s.consistency_stay <= r.consistency && s.robustness_stay <= r.robustness);
    assert!(s.sensitivity_stay <= r.sensitivity && s.reduced_torque_limit_stay <= r.reduced_torque_limit);
}

#[test]
fn same_seed_same_result_other_seed_differs() {
    let a = without_frequency(bench("lqr", 30, 0));
    let b = without_frequency(bench("lqr", 30, 0));
    assert_eq!(a, b);
    let c = without_frequency(bench("lqr", 30, 1));
    assert_ne!(a.consistency, c.consistency, "random starts differ with the seed");
}

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn bench_cli_is_reproducible_across_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("b{threads}.json"));
        let o = pendulum(&[
            "bench",
            "energy-shaping-lqr",
            "none",
            "--iterations",
            "12",
            "--seed",
            "3",
            "--threads",
            threads,
            "--json",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        for name in ["energy-shaping-lqr", "none"] {
            let r = v["results"][name].as_object_mut().unwrap();
            for key in ["frequency", "swingup_time", "energy", "smoothness", "consistency", "iterations"] {
                assert!(r.contains_key(key), "{key} missing");
            }
            r.remove("frequency");
        }
        assert_eq!(v["results"]["none"]["swingup_time"], "inf");
        outputs.push(v);
    }
    assert_eq!(outputs[0], outputs[1]);
}

#[test]
fn bench_rejects_bad_arguments_with_exit_2() {
    let cases: [(&[&str], &str); 4] = [
        (&["bench", "no-such-preset"], "no controller preset 'no-such-preset'"),
        (&["bench", "lqr", "--dt", "-0.01"], "'-0.01' is not a duration"),
        (&["bench", "lqr", "--iterations", "0"], "0 is not in 1..=1000000"),
        (&["bench", "lqr", "--max-time", "0.001"], "'max_time' = 0.001"),
    ];
    for (args, message) in cases {
        let o = pendulum(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
    }
}

fn is_png(path: &std::path::Path) -> bool {
    std::fs::read(path).is_ok_and(|b| b.len() > 1000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

#[test]
fn plots_are_written_as_png() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    let csv = p("run.csv");
    let o = pendulum(&["sim", "--controller", "energy-shaping-lqr", "--tf", "3", "--out", csv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = pendulum(&["plot", "run", csv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(is_png(&csv.with_extension("png")));
    let measured = crate::repo("data/reference/measured/energy_shaping.csv");
    let o = pendulum(&["plot", "run", measured.to_str().unwrap(), "--out", p("m.png").to_str().unwrap()]);
    assert!(o.status.success() && is_png(&p("m.png")), "{}", stderr(&o));
    let o = pendulum(&["plot", "policy", "lqr", "--resolution", "20", "--out", p("pol.png").to_str().unwrap()]);
    assert!(o.status.success() && is_png(&p("pol.png")), "{}", stderr(&o));
    let toml = p("b.toml");
    let o = pendulum(&["bench", "lqr", "none", "--iterations", "3", "--out", toml.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let yml = crate::repo("data/reference/benchmarks/energy_shaping/benchmark.yml");
    let o = pendulum(&[
        "plot",
        "bench",
        toml.to_str().unwrap(),
        yml.to_str().unwrap(),
        "--out",
        p("b.png").to_str().unwrap(),
    ]);
    assert!(o.status.success() && is_png(&p("b.png")), "{}", stderr(&o));
    let o = pendulum(&["plot", "run", p("missing.csv").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn leaderboard_writes_markdown_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = pendulum(&["leaderboard", "energy-shaping-lqr", "none", "--iterations", "5", "--out-dir", out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(dir.path().join("simulation_leaderboard.md")).unwrap();
    let first = md.lines().nth(2).unwrap();
    assert!(first.starts_with("| energy-shaping-lqr |") && first.contains("| 1/1 |"), "{md}");
    let csv = std::fs::read_to_string(dir.path().join("robustness_leaderboard.csv")).unwrap();
    assert!(csv.starts_with("Controller,Consistency [%],"), "{csv}");
    assert_eq!(csv.lines().count(), 3);
    assert!(dir.path().join("data/none/sim_swingup.csv").is_file());
}

/// The reference leaderboard's energy shaping + LQR entry (controller limited to 1.0 N·m) on
/// its plant (F_c 0.093, τmax 2.0, dt 0.01, 10 s, RK4) gives the reference's own row.
#[test]
fn the_leaderboard_entry_reproduces_the_reference_row() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = pendulum(&["leaderboard", "--iterations", "1", "--out-dir", out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(dir.path().join("simulation_leaderboard.md")).unwrap();
    let row = md.lines().find(|l| l.starts_with("| leaderboard-energy-shaping-lqr ")).expect("the entry is a default");
    assert!(row.ends_with("| 1/1 | 5.18 | 13.44 | 1.00 | 4.76 | 4.09 | 0.062 | 65.11 | 0.666 |"), "{row}");
}

/// Every deterministic criterion of the unmodified reference benchmarker (seed 0, 10 and 100
/// iterations, energy shaping + LQR on the benchmark plant): `data/golden/toolkit/`.
#[test]
fn every_criterion_matches_the_reference_benchmarker_at_seed_0() {
    for iterations in [10, 100] {
        let file = format!("data/golden/toolkit/benchmark_energy_shaping_lqr_seed0_it{iterations}.csv");
        let text = std::fs::read_to_string(crate::repo(&file)).unwrap();
        let r = bench("energy-shaping-lqr", iterations, 0);
        let ours = |c: &str| -> f64 {
            match c {
                "consistency" => f64::from(r.consistency),
                "robustness" => f64::from(r.robustness),
                "sensitivity" => f64::from(r.sensitivity),
                "reduced_torque_limit" => f64::from(r.reduced_torque_limit),
                "min_successful_torque" => r.min_successful_torque,
                "swingup_time" => r.swingup_time,
                "energy" => r.energy,
                "smoothness" => r.smoothness,
                "iterations" => iterations as f64,
                other => panic!("{file}: criterion {other} not compared"),
            }
        };
        let mut compared = 0;
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            if f[2] != "1" {
                continue; // `frequency` is a wall-clock measurement
            }
            let want: f64 = f[1].parse().unwrap();
            let got = ours(f[0]);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{file}: {} = {got}, the reference's {want}",
                f[0]
            );
            compared += 1;
        }
        assert_eq!(compared, 9, "{file}");
    }
}

/// The reference leaderboard's ilqr_tvlqr_lqr and dircol_tvlqr_lqr entries (TVLQR along their
/// swing-ups planned on the leaderboard plant, then LQR; controllers limited to 1.5 N·m) are
/// defaults, swing up, and keep their simulation-leaderboard rows; their TVLQR parts are not
/// entries of their own.
#[test]
fn the_tvlqr_lqr_leaderboard_entries_keep_their_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = pendulum(&["leaderboard", "--iterations", "1", "--out-dir", out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(dir.path().join("simulation_leaderboard.md")).unwrap();
    let rows = [
        ("leaderboard-ilqr-tvlqr-lqr", "| 1/1 | 4.99 | 10.44 | 1.50 | 3.44 | 3.60 | 0.057 | 36.62 | 0.712 |"),
        ("leaderboard-dircol-tvlqr-lqr", "| 1/1 | 3.36 | 9.23 | 1.50 | 4.50 | 5.69 | 0.058 | 24.12 | 0.761 |"),
    ];
    for (name, cells) in rows {
        let row = md.lines().find(|l| l.starts_with(&format!("| {name} |"))).unwrap_or_else(|| panic!("{name}: {md}"));
        assert!(row.ends_with(cells), "{row}");
    }
    assert!(!md.contains("| leaderboard-ilqr-tvlqr |") && !md.contains("| leaderboard-dircol-tvlqr |"), "{md}");
}

/// A table of `docs/benchmarks.md` that a command generates: `<!-- generated by: CMD -->` (or
/// `<!-- generated, slow, by: CMD -->`), the command's output, `<!-- end generated -->`, the same
/// command shown in the fenced block before it.
struct Generated {
    line: usize,
    end: usize,
    command: String,
    slow: bool,
    text: String,
}

const BENCHMARKS_DOC: &str = "docs/benchmarks.md";

fn generated_blocks(doc: &str) -> Vec<Generated> {
    let lines: Vec<&str> = doc.lines().collect();
    let mut blocks = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i];
        let head = l.strip_prefix("<!-- generated by: ").map(|c| (c, false));
        let Some((rest, slow)) = head.or_else(|| l.strip_prefix("<!-- generated, slow, by: ").map(|c| (c, true)))
        else {
            i += 1;
            continue;
        };
        let command = rest.strip_suffix(" -->").unwrap_or_else(|| panic!("{BENCHMARKS_DOC}:{}: {l}", i + 1));
        let end = (i + 1..lines.len())
            .find(|&j| lines[j] == "<!-- end generated -->")
            .unwrap_or_else(|| panic!("{BENCHMARKS_DOC}:{}: no <!-- end generated -->", i + 1));
        // the fenced block just before shows the command (lines joined at a trailing `\`)
        let fence_end = (0..i).rev().find(|&j| lines[j] == "```").expect("a fenced block shows the command");
        let fence_start = (0..fence_end).rev().find(|&j| lines[j].starts_with("```")).unwrap();
        let shown = lines[fence_start + 1..fence_end].join("\n").replace("\\\n", " ");
        let norm = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
        assert_eq!(norm(&shown), norm(command), "{BENCHMARKS_DOC}:{}: the command shown above differs", i + 1);
        let text = lines[i + 1..end].join("\n");
        blocks.push(Generated { line: i + 1, end: end + 1, command: command.to_string(), slow, text });
        i = end + 1;
    }
    blocks
}

/// Run a block's command from the repository root (files it would write go to `tmp`).
fn generate(block: &Generated, tmp: &std::path::Path) -> String {
    let mut args: Vec<String> = block.command.split_whitespace().map(str::to_string).collect();
    assert_eq!(args.remove(0), "pendulum", "{BENCHMARKS_DOC}:{}", block.line);
    for (k, flag) in ["--out", "--json", "--out-dir"].iter().enumerate() {
        let path = tmp.join(format!("out{k}")).to_string_lossy().into_owned();
        match args.iter().position(|a| a == flag) {
            Some(p) => args[p + 1] = path,
            None if *flag == "--out-dir" && args[0] == "leaderboard" => args.extend([flag.to_string(), path]),
            None => {}
        }
    }
    let o = Command::new(env!("CARGO_BIN_EXE_pendulum")).args(&args).current_dir(crate::repo("")).output().unwrap();
    assert!(o.status.success(), "{BENCHMARKS_DOC}:{}: {}: {}", block.line, block.command, stderr(&o));
    String::from_utf8(o.stdout).unwrap()
}

/// Compare (or, with `PENDULUM_REGENERATE_DOCS=1`, rewrite) the doc's generated tables.
fn check_generated_tables(slow: bool) {
    // the two tests may rewrite the same file: one at a time
    static DOC: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = DOC.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let path = crate::repo(BENCHMARKS_DOC);
    let doc = std::fs::read_to_string(&path).unwrap();
    let blocks = generated_blocks(&doc);
    assert!(blocks.iter().filter(|b| b.slow == slow).count() >= 1, "{BENCHMARKS_DOC}: no generated tables");
    let regenerate = std::env::var_os("PENDULUM_REGENERATE_DOCS").is_some_and(|v| v == "1");
    let tmp = tempfile::tempdir().unwrap();
    let lines: Vec<&str> = doc.lines().collect();
    let (mut new_doc, mut next) = (String::new(), 0);
    let mut drifted = Vec::new();
    for b in blocks.iter().filter(|b| b.slow == slow) {
        let now = generate(b, tmp.path());
        if now.trim() != b.text.trim() {
            drifted.push(format!(
                "{BENCHMARKS_DOC}:{}: `{}` now gives\n{now}\ninstead of\n{}\n",
                b.line, b.command, b.text
            ));
        }
        // the doc up to and including the marker, then the output between blank lines
        lines[next..b.line].iter().for_each(|l| new_doc += &format!("{l}\n"));
        new_doc += &format!("\n{}\n\n", now.trim());
        next = b.end - 1;
    }
    lines[next..].iter().for_each(|l| new_doc += &format!("{l}\n"));
    if regenerate {
        if new_doc != doc {
            std::fs::write(&path, new_doc).unwrap();
        }
        return;
    }
    assert!(
        drifted.is_empty(),
        "generated tables drifted (regenerate: PENDULUM_REGENERATE_DOCS=1 cargo test --test integration \
         analysis::benchmarks_doc -- --include-ignored):\n{}",
        drifted.join("\n")
    );
}

/// Every table of `docs/benchmarks.md` marked generated equals what its command prints now
/// (deterministic columns only; `frequency` is wall-clock and not in them). The slow ones
/// (iLQR-MPC, `leaderboard --all`) are checked by the ignored test below.
#[test]
fn benchmarks_doc_tables_are_generated() {
    check_generated_tables(false);
}

/// The slow generated tables of `docs/benchmarks.md` (≈ 50 s in a debug build):
/// `cargo test --test integration analysis::benchmarks_doc -- --include-ignored`.
#[test]
#[ignore = "slow: re-runs the iLQR-MPC benchmark and leaderboard --all (≈ 50 s in a debug build)"]
fn benchmarks_doc_slow_tables_are_generated() {
    check_generated_tables(true);
}
