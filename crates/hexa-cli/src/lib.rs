//! The command-line interface: one module per subcommand, each handing the work to the library,
//! and one per file a run writes (`trace`, `events`, through `output`) and its summary (`report`);
//! here, what they share. Only this part of hexa prints, reads files and decides exit codes.

pub mod analysis;
pub mod check;
pub mod events;
pub mod fmt;
pub mod gait;
pub mod graph;
pub mod input;
pub mod leg;
pub mod lock;
pub mod lsp;
pub mod output;
pub mod report;
pub mod run;
pub mod study;
pub mod trace;
pub mod world;

use hexa_core::sema::Override;
use hexa_diag::{Code, Diagnostic};
use hexa_sim::config::{ConfigError, Origin, Render, Sources, COMMAND_LINE};
use std::io::IsTerminal;

pub use input::{read_scenario, read_source};

/// How a command ended; the process exits with this code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Exit {
    /// 0: no finding is an error.
    Ok = 0,
    /// 1: a finding is an error (or a target is unreachable, a run failed, an error came after
    /// the work was done: [`AfterWork`], [`StdoutError`]).
    Findings = 1,
    /// 2: the input could not be read, parsed or typed, or the command line is wrong; nothing
    /// ran.
    Usage = 2,
    /// 130 (128 + SIGINT): a run was interrupted (SIGINT or SIGTERM) and ended after a whole step.
    Interrupted = 130,
}

/// An error after the command did its work (runs done, a check made, a world built): the
/// process exits 1, not 2, and says what of the work is kept.
#[derive(Debug)]
pub struct AfterWork {
    pub error: anyhow::Error,
    /// What is kept, as a sentence: "the 6 runs done are in `runs.jsonl`".
    pub kept: String,
}

impl AfterWork {
    pub fn wrap(error: anyhow::Error, kept: impl Into<String>) -> anyhow::Error {
        anyhow::Error::new(AfterWork {
            error,
            kept: kept.into(),
        })
    }
}

impl std::fmt::Display for AfterWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:#}", self.error)
    }
}

impl std::error::Error for AfterWork {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(self.error.as_ref())
    }
}

/// Writing stdout failed (other than a closed pipe, which ends quietly): a command prints its
/// results after its work, so this is an error after work was done (exit 1).
#[derive(Debug, thiserror::Error)]
#[error("cannot write to stdout")]
pub struct StdoutError(#[source] pub std::io::Error);

/// Writes `bytes` to stdout; an error is a [`StdoutError`].
pub fn write_stdout(bytes: &[u8]) -> Result<(), StdoutError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(bytes)
        .and_then(|()| out.flush())
        .map_err(StdoutError)
}

/// The exit code and the message of a command's error: an error after work was done exits 1
/// and says what was kept; any other is bad input, and nothing ran (exit 2).
pub fn error_exit(e: &anyhow::Error) -> (Exit, String) {
    if let Some(a) = e.downcast_ref::<AfterWork>() {
        return (Exit::Findings, format!("error: {a}\nnote: {}", a.kept));
    }
    if e.chain().any(|c| c.is::<StdoutError>()) {
        let note = "note: the command's work is done; stdout holds only what was written before";
        return (Exit::Findings, format!("error: {e:#}\n{note}"));
    }
    (Exit::Usage, format!("error: {e:#}"))
}

/// `print!` that returns the error instead of panicking, so that a closed pipe reaches `main`
/// (with `?`) and ends the program quietly; any other error is a [`StdoutError`].
macro_rules! out {
    ($($arg:tt)*) => {
        std::io::Write::write_fmt(&mut std::io::stdout().lock(), format_args!($($arg)*))
            .map_err($crate::StdoutError)
    };
}

/// `println!` that returns the error (see [`out!`]).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::out!("{}\n", format_args!($($arg)*))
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
        $crate::eout!("{}\n", format_args!($($arg)*))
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

impl From<hexa_core::Outcome> for Exit {
    fn from(o: hexa_core::Outcome) -> Exit {
        match o {
            hexa_core::Outcome::Clean => Exit::Ok,
            hexa_core::Outcome::Findings => Exit::Findings,
            hexa_core::Outcome::Malformed => Exit::Usage,
        }
    }
}

/// When diagnostics on stderr get colours: `--color auto|always|never`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ColorWhen {
    /// When stderr is a terminal and `NO_COLOR` is unset or empty.
    #[default]
    Auto,
    Always,
    Never,
}

impl ColorWhen {
    /// Whether to colour, for a stderr that is a terminal or not and the value of `NO_COLOR`
    /// (no-color.org: set and not empty turns colours off; `--color always` still colours).
    pub fn colors(self, terminal: bool, no_color: Option<&std::ffi::OsStr>) -> bool {
        match self {
            ColorWhen::Always => true,
            ColorWhen::Never => false,
            ColorWhen::Auto => terminal && no_color.is_none_or(|v| v.is_empty()),
        }
    }
}

/// The `--color` of this run, set once by the binary.
static COLOR_WHEN: std::sync::OnceLock<ColorWhen> = std::sync::OnceLock::new();

/// Sets `--color` for the run (the first call wins).
pub fn set_color(when: ColorWhen) {
    let _ = COLOR_WHEN.set(when);
}

/// Whether diagnostics on stderr get colours (`ColorWhen::colors` for this run).
pub fn color() -> bool {
    let when = COLOR_WHEN.get().copied().unwrap_or_default();
    when.colors(
        std::io::stderr().is_terminal(),
        std::env::var_os("NO_COLOR").as_deref(),
    )
}

/// `--set NAME=VALUE`.
pub fn parse_override(s: &str) -> Result<Override, hexa_core::sema::OverrideParseError> {
    s.parse()
}

/// A configuration that cannot be resolved, shown where it is wrong.
pub fn render_error(sources: &Sources, e: &ConfigError, how: Render) -> String {
    match e {
        ConfigError::Scenario { embedded, error } => {
            sources.one(&error.to_diagnostic(), sources.scenario(*embedded), how)
        }
        ConfigError::Setting {
            name,
            value,
            expected,
            origin,
        } => {
            let value = hexa_exec::fmt_real(*value);
            match origin {
                Origin::Scenario { span, .. } => {
                    let span = hexa_syntax::ast::Span::new(span.start, span.end);
                    let message = format!("`{name}` must be {expected}, not {value}");
                    let d = Diagnostic::error(Code::Scenario, span, message);
                    sources.one(&d, sources.scenario(false), how)
                }
                Origin::CommandLine(flag) => {
                    let message = format!("{flag} must be {expected}, not {value}");
                    let d = Diagnostic::error(Code::Options, Default::default(), &message);
                    match how {
                        Render::Human { .. } => format!("error: {message}\n"),
                        Render::Json => sources.one(&d, (COMMAND_LINE, ""), how),
                    }
                }
                Origin::Default => format!("error: {e} (hexa's default)\n"),
                Origin::Study { .. } => format!("error: {e} ({origin})\n"),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ColorWhen;
    use std::ffi::OsStr;

    #[test]
    fn colours_follow_the_flag_then_no_color_then_the_terminal() {
        let set = Some(OsStr::new("1"));
        let empty = Some(OsStr::new(""));
        assert!(ColorWhen::Auto.colors(true, None));
        assert!(
            ColorWhen::Auto.colors(true, empty),
            "an empty NO_COLOR is unset"
        );
        assert!(!ColorWhen::Auto.colors(true, set));
        assert!(!ColorWhen::Auto.colors(false, None));
        assert!(ColorWhen::Always.colors(false, set));
        assert!(!ColorWhen::Never.colors(true, None));
    }
}
