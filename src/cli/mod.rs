//! The command-line interface: one module per subcommand, each handing the work to the library.
//! Only this part of hexa prints, reads files and decides exit codes.

pub mod analysis;
pub mod check;
pub mod gait;
pub mod graph;
pub mod leg;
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
}
