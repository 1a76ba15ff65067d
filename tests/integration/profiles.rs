//! Shipped profiles and presets load; overrides are validated like the file.

use crate::repo;
use pendulum::config::{MotorBackend, Override, Profile};
use pendulum::controllers::build::{build_from_preset, list_presets};
use pendulum::controllers::preset::Preset;

fn ov(s: &str) -> Override {
    s.parse().unwrap()
}

#[test]
fn every_shipped_profile_loads() {
    let mut n = 0;
    for e in std::fs::read_dir(repo("profiles")).unwrap().flatten() {
        let p = Profile::load(&e.path(), &[]).unwrap_or_else(|err| panic!("{err}"));
        assert!(!p.name.is_empty());
        n += 1;
    }
    assert!(n >= 2);
    let bench = Profile::load(&repo("profiles/dfki-bench.toml"), &[]).unwrap();
    assert_eq!(bench.motor.backend, MotorBackend::Can);
    assert_eq!(bench.pendulum.damping_nms, 0.35);
    assert_eq!(bench.torque_limit.nm(), 1.0);
    assert_eq!(bench.loop_.rate_hz, 200.0);
}

#[test]
fn builtin_profile_equals_the_file_and_defaults_inertia() {
    let builtin = Profile::builtin_sim(&[]).unwrap();
    let file = Profile::load(&repo("profiles/sim.toml"), &[]).unwrap();
    assert_eq!(builtin.hash(), file.hash(), "the compiled-in copy is the file");
    assert!((builtin.pendulum.inertia_kgm2 - 0.57288 * 0.25).abs() < 1e-15);
    assert_eq!(builtin.inertia_given_kgm2, None);
}

#[test]
fn hash_is_stable_and_sensitive() {
    let a = Profile::builtin_sim(&[]).unwrap();
    let reformatted = pendulum::config::SourceText::inline(
        "x.toml",
        &pendulum::config::BUILTIN_SIM_PROFILE.replace("mass_kg = 0.57288", "mass_kg   =   0.57288   # same value"),
    );
    let b = Profile::from_source(&reformatted, &[]).unwrap();
    assert_eq!(a.hash(), b.hash(), "formatting and comments do not change the hash");
    assert_eq!(a.hash().len(), 16);
    let c = Profile::builtin_sim(&[ov("pendulum.mass_kg=0.6755")]).unwrap();
    assert_ne!(a.hash(), c.hash());
    assert_eq!(c.pendulum.mass_kg, 0.6755);
}

#[test]
fn overrides_are_validated_and_named() {
    let e = Profile::builtin_sim(&[ov("pendulum.torque_limit_nm=50")]).unwrap_err().to_string();
    assert!(e.starts_with("--set pendulum.torque_limit_nm=50: 'pendulum.torque_limit_nm' = 50.0 is above"), "{e}");
    let e = Profile::builtin_sim(&[ov("pendulum.colomb_nm=0.1")]).unwrap_err().to_string();
    assert!(e.contains("--set pendulum.colomb_nm=0.1") && e.contains("unknown field `colomb_nm`"), "{e}");
    let e = Profile::builtin_sim(&[ov("loop.rate_hz=fast")]).unwrap_err().to_string();
    assert!(e.contains("invalid type"), "{e}");
    let p = Profile::builtin_sim(&[ov("motor.interface=vcan0"), ov("loop.rate_hz=1000")]).unwrap();
    assert_eq!(p.motor.interface, "vcan0");
    assert_eq!(p.loop_.rate_hz, 1000.0);
}

#[test]
fn every_shipped_preset_builds() {
    let profile = Profile::builtin_sim(&[]).unwrap();
    let presets = list_presets();
    assert!(presets.len() >= 15, "{presets:?}");
    for path in presets {
        let p = Preset::load(&path).unwrap_or_else(|e| panic!("{e}"));
        if p.kind == pendulum::controllers::Kind::Gamepad {
            continue; // validated above; it opens its device when built (tests/integration/gamepad.rs, the VM)
        }
        build_from_preset(&p, &profile.pendulum, profile.torque_limit, 0)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    for name in ["energy-shaping-lqr", "energy-shaping", "lqr", "gravity-compensation", "pid", "tvlqr"] {
        assert!(repo(&format!("controllers/{name}.toml")).is_file(), "{name}.toml is shipped");
    }
}
