//! The one rule for driving real hardware: on a profile whose `motor.backend` is `"can"`, a
//! command drives the motor only with `--hardware` (and the front end asks for a confirmation
//! on a terminal); without it the command refuses, naming the flag and the dry-run
//! alternative. The simulated and the virtual backend need no flag, and `--hardware` on them
//! is an error; `--sim` runs any profile on the simulated motor.

use crate::config::{MotorBackend, Profile};

/// The backend a command drives, given the `--hardware` and `--sim` flags.
pub fn choose_backend(profile: &Profile, hardware: bool, sim: bool) -> Result<MotorBackend, String> {
    match (profile.motor.backend, hardware, sim) {
        (_, true, true) => Err("--hardware and --sim exclude each other".into()),
        (MotorBackend::Can, true, false) => Ok(MotorBackend::Can),
        (_, false, true) => Ok(MotorBackend::Sim),
        (MotorBackend::Can, false, false) => Err(format!(
            "profile '{}' drives the real motor ('motor.backend' = \"can\", {} on {}): add --hardware to drive \
             it, or --sim for a dry run on the simulated motor",
            profile.name, profile.motor.model, profile.motor.interface
        )),
        (b, true, false) => Err(format!(
            "--hardware needs a profile with 'motor.backend' = \"can\"; '{}' has \"{}\" (accepted: a can profile, \
             or no --hardware)",
            profile.name,
            b.as_str()
        )),
        (b, false, false) => Ok(b),
    }
}

/// Whether the chosen backend is the real motor.
pub fn drives_hardware(profile: &Profile, hardware: bool, sim: bool) -> Result<bool, String> {
    choose_backend(profile, hardware, sim).map(|b| b == MotorBackend::Can)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_can_profile_needs_the_flag_and_a_sim_profile_refuses_it() {
        let can = Profile::builtin_sim(&["motor.backend=can".parse().unwrap()]).unwrap();
        let sim = Profile::builtin_sim(&[]).unwrap();
        let virt = Profile::builtin_sim(&["motor.backend=virtual".parse().unwrap()]).unwrap();
        assert!(choose_backend(&can, false, false).unwrap_err().contains("add --hardware"));
        assert_eq!(choose_backend(&can, true, false), Ok(MotorBackend::Can));
        assert_eq!(choose_backend(&can, false, true), Ok(MotorBackend::Sim));
        assert!(choose_backend(&can, true, true).is_err());
        assert_eq!(choose_backend(&sim, false, false), Ok(MotorBackend::Sim));
        assert!(choose_backend(&sim, true, false).unwrap_err().contains("needs a profile"));
        assert_eq!(choose_backend(&virt, false, false), Ok(MotorBackend::Virtual));
        assert_eq!(choose_backend(&virt, false, true), Ok(MotorBackend::Sim));
        assert!(choose_backend(&virt, true, false).unwrap_err().contains("has \"virtual\""));
    }
}
