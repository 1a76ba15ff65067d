//! Printing that never panics: `outln!` and `errln!` write a line to stdout / stderr and
//! ignore a closed or broken stream (`pendulum run … | head -1`, a dead SSH terminal).
//! `println!` panics there, and a panic on the main thread while a session runs must not be
//! the way a command ends; the session's own outcome (exit code, JSON, recording) is what
//! reports it.

/// `println!` that ignores a closed stdout.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// `eprintln!` that ignores a closed stderr.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// `print!` that ignores a closed stdout.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}
