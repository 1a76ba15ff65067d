//! The one rule for driving real hardware: on a profile whose `motor.backend` is `"can"`, a
//! command drives the motor only with `--hardware` (and the front end asks for a confirmation
//! on a terminal); without it the command refuses, naming the flag and the dry-run
//! alternative. The simulated backend needs no flag, and `--hardware` on it is an error.

use crate::config::{MotorBackend, Profile};

/// Whether to drive the profile's real motor, given the `--hardware` and `--sim` flags.
pub fn drives_hardware(profile: &Profile, hardware: bool, sim: bool) -> Result<bool, String> {
    match (profile.motor.backend, hardware, sim) {
        (MotorBackend::Can, true, true) => Err("--hardware and --sim exclude each other".into()),
        (MotorBackend::Can, true, false) => Ok(true),
        (MotorBackend::Can, false, true) => Ok(false),
        (MotorBackend::Can, false, false) => Err(format!(
            "profile '{}' drives the real motor ('motor.backend' = \"can\", {} on {}): add --hardware to drive \
             it, or --sim for a dry run on the simulated motor",
            profile.name, profile.motor.model, profile.motor.interface
        )),
        (MotorBackend::Sim, true, _) => Err(format!(
            "--hardware needs a profile with 'motor.backend' = \"can\"; '{}' has \"sim\" (accepted: a can profile, \
             or no --hardware)",
            profile.name
        )),
        (MotorBackend::Sim, false, _) => Ok(false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_can_profile_needs_the_flag_and_a_sim_profile_refuses_it() {
        let can = Profile::builtin_sim(&["motor.backend=can".parse().unwrap()]).unwrap();
        let sim = Profile::builtin_sim(&[]).unwrap();
        assert!(drives_hardware(&can, false, false).unwrap_err().contains("add --hardware"));
        assert_eq!(drives_hardware(&can, true, false), Ok(true));
        assert_eq!(drives_hardware(&can, false, true), Ok(false));
        assert!(drives_hardware(&can, true, true).is_err());
        assert_eq!(drives_hardware(&sim, false, false), Ok(false));
        assert!(drives_hardware(&sim, true, false).unwrap_err().contains("needs a profile"));
    }
}
