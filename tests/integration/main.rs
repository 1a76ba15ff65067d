//! The one integration-test binary (one link for all integration tests).

#![allow(clippy::unwrap_used, missing_docs)]

mod analysis;
mod bringup;
mod bundle;
mod cli;
mod closed_loop;
mod console;
mod fixtures;
mod funnel;
mod gamepad;
mod golden;
mod ident;
mod inputs;
mod layering;
mod planners;
mod profiles;
mod record;
mod roa;
mod roa_sos;
mod runtime;
mod sac;
mod scenarios;
mod toolkit;
mod tools;
mod torque_bound;
mod train;
mod vcan;

/// Path inside the repository.
pub fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}
