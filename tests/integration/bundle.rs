//! Every shipped preset, profile and trajectory is bundled in the binary, with the same bytes.

use crate::repo;

#[test]
fn every_shipped_file_is_bundled_as_it_is() {
    let mut shipped = Vec::new();
    for (dir, ext) in [
        ("controllers", "toml"),
        ("planners", "toml"),
        ("planners/train", "toml"),
        ("profiles", "toml"),
        ("data/reference/trajectories", "csv"),
        ("data/leaderboard", "csv"),
        ("data/sysid", "csv"),
        ("data/funnel", "csv"),
    ] {
        for e in std::fs::read_dir(repo(dir)).unwrap().flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == ext) {
                shipped.push(format!("{dir}/{}", p.file_name().unwrap().to_string_lossy()));
            }
        }
    }
    shipped.sort();
    let mut bundled: Vec<String> = pendulum::bundle::FILES.iter().map(|(p, _)| p.to_string()).collect();
    bundled.sort();
    assert_eq!(bundled, shipped, "src/bundle.rs lists exactly the shipped files");
    for (p, bytes) in pendulum::bundle::BINARY_FILES {
        assert_eq!(std::fs::read(repo(p)).unwrap(), bytes, "{p}");
    }
    for (p, text) in pendulum::bundle::FILES {
        assert_eq!(std::fs::read_to_string(repo(p)).unwrap(), text, "{p}");
    }
}
