//! The command line: one file per subcommand. `main.rs` only calls [`main`].

#[macro_use]
mod out;

pub mod bench;
pub mod common;
pub mod console;
pub mod console_plan;
pub mod console_tune;
pub mod controllers;
pub mod filter;
pub mod funnel;
pub mod leaderboard;
pub mod motor;
pub mod motor_tools;
pub mod paths;
pub mod plan;
pub mod plot;
pub mod preflight;
pub mod replay;
pub mod roa;
pub mod run;
pub mod script;
pub mod sim;
pub mod sysid;
pub mod train;
pub mod virtual_motor;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Operator console and toolkit for the torque-limited simple pendulum bench.
#[derive(Debug, Parser)]
#[command(name = "pendulum", version, about, long_about = None)]
pub struct Cli {
    /// What to do (no subcommand: the console on the built-in simulation profile).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Open the operator console (the default): select controllers, arm, e-stop, live telemetry.
    Console(console::ConsoleArgs),
    /// Simulate offline, as fast as possible, and write the run as CSV/JSON.
    Sim(sim::SimArgs),
    /// List the controller presets with kind and description.
    Controllers(controllers::ControllersArgs),
    /// Plan a trajectory with a planner preset (planners/*.toml) and write it as CSV.
    Plan(plan::PlanArgs),
    /// Benchmark controller presets with the reference's eight criteria.
    Bench(bench::BenchArgs),
    /// The reference's simulation and robustness leaderboards (Markdown and CSV).
    Leaderboard(leaderboard::LeaderboardArgs),
    /// PNG plots: a run's time series, a controller's policy, benchmark bar charts.
    Plot(plot::PlotArgs),
    /// Run a whole headless session: arm, run, stop, disable.
    Run(run::RunArgs),
    /// Run a scenario headless and check its assertions (exit 0 iff all hold).
    Script(script::ScriptArgs),
    /// Summarise a recording and re-run a controller against it offline.
    Replay(replay::ReplayArgs),
    /// Bring-up tools (status, enable, disable, zero, profile) and the MIT codecs (encode, decode).
    Motor(motor::MotorArgs),
    /// Pre-flight checks of the profile's motor, link, limits and paths (exit 0 iff all pass).
    Preflight(preflight::PreflightArgs),
    /// Emulate the AK80-6 and its pendulum on a (v)CAN interface.
    VirtualMotor(virtual_motor::VirtualMotorArgs),
    /// Filter columns of a trajectory CSV (Butterworth, moving average, Savitzky–Golay, FFT, low-pass).
    Filter(filter::FilterArgs),
    /// Identify J, m·cₓ, friction and torque offset from a recording (the reference's model).
    Sysid(sysid::SysidArgs),
    /// Region of attraction of an LQR preset: sampling or the SOS programs, as the reference.
    Roa(roa::RoaArgs),
    /// The funnel (time-varying region of attraction) of a TVLQR preset along its trajectory.
    Funnel(funnel::FunnelArgs),
    /// Train a learned swing-up policy (SAC or DDPG) on the reference's gym environment.
    Train(train::TrainArgs),
}

/// Parse arguments, run, and map errors to exit codes (2: bad input, 1: failure).
pub fn main() -> ExitCode {
    // A file-size limit (`ulimit -f`) must fail a write (EFBIG), which the recorder reports and
    // which stops the session, rather than kill the process with the motor enabled (SIGXFSZ's
    // default action). A registered handler replaces that default.
    let _ = signal_hook::flag::register(
        signal_hook::consts::SIGXFSZ,
        std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false)),
    );
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Console(a)) => console::run(&a),
        Some(Command::Sim(a)) => sim::run(&a),
        Some(Command::Controllers(a)) => controllers::run(&a),
        Some(Command::Plan(a)) => plan::run(&a),
        Some(Command::Bench(a)) => bench::run(&a),
        Some(Command::Leaderboard(a)) => leaderboard::run(&a),
        Some(Command::Plot(a)) => plot::run(&a),
        Some(Command::Run(a)) => run::run(&a),
        Some(Command::Script(a)) => script::run(&a),
        Some(Command::Replay(a)) => replay::run(&a),
        Some(Command::Motor(a)) => motor::run(&a),
        Some(Command::Preflight(a)) => preflight::run(&a),
        Some(Command::VirtualMotor(a)) => virtual_motor::run(&a),
        Some(Command::Filter(a)) => filter::run(&a),
        Some(Command::Sysid(a)) => sysid::run(&a),
        Some(Command::Roa(a)) => roa::run(&a),
        Some(Command::Funnel(a)) => funnel::run(&a),
        Some(Command::Train(a)) => train::run(&a),
        None => console::run(&console::ConsoleArgs::default()),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            errln!("error: {e:#}");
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
