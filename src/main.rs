//! The `pendulum` binary: parse the command line and hand over to [`pendulum::cli`].

fn main() -> std::process::ExitCode {
    pendulum::cli::main()
}
