//! Invalid profile and preset fixtures: each file's first line is `# expect: <message part>`.

use crate::repo;
use pendulum::config::Profile;
use pendulum::controllers::build::build_from_preset;
use pendulum::controllers::preset::Preset;
use std::path::PathBuf;

fn fixtures(dir: &str) -> Vec<(PathBuf, String)> {
    let mut out: Vec<_> = std::fs::read_dir(repo(dir))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            let first = text.lines().next().unwrap_or_default();
            let expect =
                first.strip_prefix("# expect: ").unwrap_or_else(|| panic!("{}: no '# expect:' line", p.display()));
            (p, expect.to_string())
        })
        .collect();
    out.sort();
    assert!(out.len() >= 3, "fixtures in {dir}");
    out
}

#[test]
fn every_invalid_profile_is_rejected_with_its_message() {
    for (path, expect) in fixtures("tests/invalid_profiles") {
        let err = Profile::load(&path, &[]).expect_err(&format!("{} must be rejected", path.display()));
        let msg = err.to_string();
        assert!(msg.contains(&expect), "{}:\n  got:      {msg}\n  expected: …{expect}…", path.display());
        assert!(msg.contains(&*path.file_name().unwrap().to_string_lossy()), "message names the file: {msg}");
    }
}

#[test]
fn every_invalid_preset_is_rejected_with_its_message() {
    for (path, expect) in fixtures("tests/invalid_presets") {
        let err = Preset::load(&path).expect_err(&format!("{} must be rejected", path.display()));
        let msg = err.to_string();
        assert!(msg.contains(&expect), "{}:\n  got:      {msg}\n  expected: …{expect}…", path.display());
    }
}

#[test]
fn presets_that_parse_but_cannot_be_built_say_why() {
    let profile = Profile::builtin_sim(&[]).unwrap();
    for (path, expect) in fixtures("tests/invalid_presets/build_errors") {
        let preset = Preset::load(&path).unwrap();
        let msg = build_from_preset(&preset, &profile.pendulum, profile.torque_limit, 0)
            .err()
            .expect("must fail")
            .to_string();
        assert!(msg.contains(&expect), "{}: {msg}", path.display());
    }
    // the NaN trajectory names its file and line
    let p = Preset::load(&repo("tests/invalid_presets/build_errors/nan_trajectory.toml")).unwrap();
    let msg = build_from_preset(&p, &profile.pendulum, profile.torque_limit, 0).err().unwrap().to_string();
    assert!(msg.contains("nan.csv:3") && msg.contains("'pos'"), "{msg}");
}
