//! The gamepad controller without a gamepad (this machine has no input devices): the preset is
//! listed and validated, a session that needs it is refused before arming with the device and
//! the fix named, and bad mapping keys are refused with their line. The end-to-end run with a
//! real kernel input device (uinput) is `vcan::inside_vm_gamepad_…`, inside the VM.

use std::process::{Command, Output};

fn pendulum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).current_dir(crate::repo(".")).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn without_a_gamepad_the_preset_lists_but_a_session_is_refused_before_arming() {
    let o = pendulum(&["controllers"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o)
            .lines()
            .any(|l| l.starts_with("gamepad ") && l.contains("its device is opened when a session loads it"))
    );
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("s.json");
    for device in [None, Some("/dev/input/event99"), Some("Some Pad That Is Not Here")] {
        let preset = dir.path().join("pad.toml");
        let body = match device {
            Some(d) => format!("kind = \"gamepad\"\ndevice = \"{d}\"\n"),
            None => "kind = \"gamepad\"\n".into(),
        };
        std::fs::write(&preset, body).unwrap();
        let o = pendulum(&[
            "run",
            "--controller",
            preset.to_str().unwrap(),
            "--duration",
            "1",
            "--fast",
            "--json",
            json.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{device:?}: {}", text(&o));
        let t = text(&o);
        match device {
            Some(p) if p.starts_with('/') => assert!(t.contains("/dev/input/event99"), "{t}"),
            Some(n) => assert!(t.contains(n) && t.contains("input` group"), "{t}"),
            None => assert!(t.contains("no gamepad with axis") && t.contains("70-pendulum-gamepad.rules"), "{t}"),
        }
        assert!(!json.exists(), "no session ran, nothing was armed");
    }
}

#[test]
fn bad_gamepad_keys_are_named_with_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("pad.toml");
    for (body, needle) in [
        ("kind = \"gamepad\"\naxis = \"ABS_NOPE\"\n", "pad.toml:2:8: 'axis' = \"ABS_NOPE\" is not an absolute axis"),
        ("kind = \"gamepad\"\ntake_over = [\"BTN_TL\", \"FOO\"]\n", "names 'FOO', not an input button"),
        ("kind = \"gamepad\"\nestop_button = \"ABS_X\"\n", "'estop_button' = \"ABS_X\" is not an input button"),
        ("kind = \"gamepad\"\ndead_zone = 1.0\n", "'dead_zone' = 1.0"),
        ("kind = \"gamepad\"\ntake_over = [\"BTN_TL\", \"BTN_TL\"]\n", "names one button twice"),
        ("kind = \"gamepad\"\nestop_button = \"BTN_TR\"\n", "is also a take-over button"),
        (
            "kind = \"gamepad\"\nestop_button = \"BTN_SOUTH\"\nenable_button = \"BTN_SOUTH\"\n",
            "'enable_button' = \"BTN_SOUTH\" is also a take-over or the e-stop button",
        ),
        ("kind = \"gamepad\"\ndevice = \" \"\n", "'device' = \" \" is empty"),
        ("kind = \"gamepad\"\nmodel = \"x\"\n", "'model' = … is not used by kind 'gamepad'"),
        ("kind = \"lqr\"\ndevice = \"/dev/input/event3\"\n", "'device' = … is not used by kind 'lqr'"),
        ("kind = \"lqr\"\nmodel = \"x.zip\"\n", "'model' = … is not used by kind 'lqr'"),
    ] {
        std::fs::write(&preset, body).unwrap();
        let o = pendulum(&["run", "--controller", preset.to_str().unwrap(), "--duration", "1", "--fast"]);
        assert_eq!(o.status.code(), Some(2), "{body}: {}", text(&o));
        assert!(text(&o).contains(needle), "{body}: {}", text(&o));
    }
}
