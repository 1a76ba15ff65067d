//! The command line: one file per subcommand. `main.rs` only calls [`main`].

pub mod common;
pub mod controllers;
pub mod demo;
pub mod motor;
pub mod replay;
pub mod run;
pub mod script;
pub mod sim;
pub mod virtual_motor;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Operator console and toolkit for the torque-limited simple pendulum bench.
#[derive(Debug, Parser)]
#[command(name = "pendulum", version, about, long_about = None)]
pub struct Cli {
    /// What to do (no subcommand: a headless demo on the built-in simulation profile).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate offline, as fast as possible, and write the run as CSV/JSON.
    Sim(sim::SimArgs),
    /// List the controller presets with kind and description.
    Controllers(controllers::ControllersArgs),
    /// The headless demo run when no subcommand is given.
    Demo(demo::DemoArgs),
    /// Run a whole headless session: arm, run, stop, disable.
    Run(run::RunArgs),
    /// Run a scenario headless and check its assertions (exit 0 iff all hold).
    Script(script::ScriptArgs),
    /// Summarise a recording and re-run a controller against it offline.
    Replay(replay::ReplayArgs),
    /// Encode MIT commands and decode motor replies (bench debugging).
    Motor(motor::MotorArgs),
    /// Emulate the AK80-6 and its pendulum on a (v)CAN interface.
    VirtualMotor(virtual_motor::VirtualMotorArgs),
}

/// Parse arguments, run, and map errors to exit codes (2: bad input, 1: failure).
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Sim(a)) => sim::run(&a),
        Some(Command::Controllers(a)) => controllers::run(&a),
        Some(Command::Demo(a)) => demo::run(&a),
        Some(Command::Run(a)) => run::run(&a),
        Some(Command::Script(a)) => script::run(&a),
        Some(Command::Replay(a)) => replay::run(&a),
        Some(Command::Motor(a)) => motor::run(&a),
        Some(Command::VirtualMotor(a)) => virtual_motor::run(&a),
        None => demo::run(&demo::DemoArgs::default()),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// A CLI failure with its exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: arguments, profiles, presets, files.
    #[error("{0}")]
    Input(String),
    /// The run itself failed.
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    /// 2 for bad input, 1 for failures.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failed(_) => 1,
        }
    }
    /// Wrap any error as bad input.
    pub fn input(e: impl std::fmt::Display) -> Self {
        CliError::Input(e.to_string())
    }
    /// Wrap any error as a failure.
    pub fn failed(e: impl std::fmt::Display) -> Self {
        CliError::Failed(e.to_string())
    }
}
