//! The command-line interface: one module per subcommand, each handing the work to the library.
//! Only this part of hexa prints, reads files and decides exit codes.

pub mod analysis;
pub mod check;
pub mod gait;
pub mod graph;
pub mod leg;
pub mod output;
pub mod run;

/// How a command ended; the process exits with this code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Exit {
    /// 0: no finding is an error.
    Ok = 0,
    /// 1: a finding is an error (or a target is unreachable, a run failed).
    Findings = 1,
    /// 2: the input could not be read, parsed or typed, or the command line is wrong.
    Usage = 2,
    /// 130 (128 + SIGINT): a run was interrupted (SIGINT or SIGTERM) and ended after a whole step.
    Interrupted = 130,
}

/// `print!` that returns the `io::Result` instead of panicking, so that a closed pipe reaches
/// `main` (with `?`) and ends the program quietly.
macro_rules! out {
    ($($arg:tt)*) => {
        std::io::Write::write_fmt(&mut std::io::stdout().lock(), format_args!($($arg)*))
    };
}

/// `println!` that returns the `io::Result` (see [`out!`]).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::out!("{}\n", format_args!($($arg)*))
    };
}

/// `eprint!` that returns the `io::Result` (see [`out!`]).
macro_rules! eout {
    ($($arg:tt)*) => {
        std::io::Write::write_fmt(&mut std::io::stderr().lock(), format_args!($($arg)*))
    };
}

/// `eprintln!` that returns the `io::Result` (see [`out!`]).
macro_rules! eoutln {
    ($($arg:tt)*) => {
        $crate::cli::eout!("{}\n", format_args!($($arg)*))
    };
}

pub(crate) use {eout, eoutln, out, outln};

/// Whether an error comes from writing to a pipe whose reader has gone (`hexa … | head -1`):
/// the program then ends quietly, as a filter does.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
