//! The command-line interface: one module per subcommand, each handing the work to the library,
//! and one per file a run writes (`trace`, `events`, through `output`) and its summary (`report`);
//! here, what they share. Only this part of hexa prints and decides exit codes; it reads files
//! through the facade's `input`, as the Python package does.

pub mod analysis;
pub mod check;
pub mod events;
pub mod fmt;
pub mod gait;
pub mod graph;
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

pub use hexa::input::{self, read_scenario, read_source};

/// How a command ended. Each command decides it (`Ok` of its result, or [`error_exit`] for an
/// error), the worst of several parts wins (`max`), and [`Exit::code`] is the one place that
/// makes it the process's exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Exit {
    /// 0: the work is done and no finding is an error (a run reached its time limit or came
    /// to rest).
    Clean,
    /// 1: a finding is an error (`--deny` counts warnings or open searches; a file `fmt
    /// --check` would change; a leg target that is unreachable).
    Findings,
    /// 1: a run stopped on an error or a detector, or its files could not be written whole.
    RunFailed,
    /// 1: an error after the work was done ([`AfterWork`], [`StdoutError`]), which says what
    /// of the work is kept.
    FailedAfterWork,
    /// 2: the input could not be read, parsed or typed, or the command line is wrong; nothing
    /// ran.
    BadInput,
    /// 70 (`EX_SOFTWARE`): a bug in hexa: the independent re-check of a proof the checker made
    /// failed (`hexa_check::recheck`). Never a finding about the file.
    Bug,
    /// 130 (128 + SIGINT): interrupted (SIGINT or SIGTERM), ended after a whole step (a run)
    /// or the runs under way (a study).
    Interrupted,
}

impl Exit {
    /// The process's exit code.
    pub fn code(self) -> u8 {
        match self {
            Exit::Clean => 0,
            Exit::Findings | Exit::RunFailed | Exit::FailedAfterWork => 1,
            Exit::BadInput => 2,
            Exit::Bug => 70,
            Exit::Interrupted => 130,
        }
    }

    /// How a command that ran an automaton to `end` ended.
    pub fn of_run(end: &hexa_exec::End) -> Exit {
        match end {
            hexa_exec::End::TimeLimit | hexa_exec::End::AtRest(_) => Exit::Clean,
            hexa_exec::End::Interrupted => Exit::Interrupted,
            _ => Exit::RunFailed,
        }
    }
}

/// How a command's result ends the process: its `Exit`, or for an error, the one
/// [`error_exit`] decides, after its message is written to stderr (a reader of stdout or
/// stderr that has gone ends it quietly, as a filter does).
pub fn outcome(result: anyhow::Result<Exit>) -> Exit {
    use std::io::Write;
    match result {
        Ok(exit) => exit,
        Err(e) if is_broken_pipe(&e) => Exit::Clean,
        Err(e) => {
            let (exit, message) = error_exit(&e);
            // Nothing more can be said if stderr itself is closed.
            let _ = writeln!(std::io::stderr(), "{message}");
            exit
        }
    }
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
/// and says what was kept; any other is bad input, and nothing ran (exit 2). A command wraps
/// every error that comes after its work in an [`AfterWork`].
pub fn error_exit(e: &anyhow::Error) -> (Exit, String) {
    if let Some(a) = e.downcast_ref::<AfterWork>() {
        return (
            Exit::FailedAfterWork,
            format!("error: {a}\nnote: {}", a.kept),
        );
    }
    if e.chain().any(|c| c.is::<StdoutError>()) {
        let note = "note: the command's work is done; stdout holds only what was written before";
        return (Exit::FailedAfterWork, format!("error: {e:#}\n{note}"));
    }
    (Exit::BadInput, format!("error: {e:#}"))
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
            hexa_core::Outcome::Clean => Exit::Clean,
            hexa_core::Outcome::Findings => Exit::Findings,
            hexa_core::Outcome::Malformed => Exit::BadInput,
        }
    }
}

/// The CPU time this process has used so far (user and system, every thread); `None` where
/// the system does not say.
pub fn cpu_time() -> Option<std::time::Duration> {
    #[cfg(unix)]
    {
        use nix::sys::resource::{getrusage, UsageWho};
        let usage = getrusage(UsageWho::RUSAGE_SELF).ok()?;
        let d = |t: nix::sys::time::TimeVal| {
            let secs = u64::try_from(t.tv_sec()).ok()?;
            let micros = u64::try_from(t.tv_usec()).ok()?;
            Some(std::time::Duration::from_secs(secs) + std::time::Duration::from_micros(micros))
        };
        Some(d(usage.user_time())? + d(usage.system_time())?)
    }
    #[cfg(not(unix))]
    None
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

/// A configuration that cannot be resolved, as a diagnostic in the text it is about.
struct ConfigProblem<'s> {
    diagnostic: Diagnostic,
    /// The name and text it is shown in.
    text: (&'s str, &'s str),
    /// For people it is one line, `error: message` (it is about the command line).
    plain: bool,
}

fn config_problem<'s>(sources: &'s Sources, e: &ConfigError) -> ConfigProblem<'s> {
    match e {
        ConfigError::Scenario { embedded, error } => ConfigProblem {
            diagnostic: error.to_diagnostic(),
            text: sources.scenario(*embedded),
            plain: false,
        },
        ConfigError::Setting {
            name,
            value,
            expected,
            origin,
        } => {
            let value = hexa_exec::fmt_real(*value);
            let (code, span, message, text, plain) = match origin {
                Origin::Scenario { span, .. } => (
                    Code::Scenario,
                    hexa_syntax::ast::Span::new(span.start, span.end),
                    format!("`{name}` must be {expected}, not {value}"),
                    sources.scenario(false),
                    false,
                ),
                Origin::CommandLine(flag) => (
                    Code::Options,
                    Default::default(),
                    format!("{flag} must be {expected}, not {value}"),
                    (COMMAND_LINE, ""),
                    true,
                ),
                Origin::Default => (
                    Code::Options,
                    Default::default(),
                    format!("{e} (hexa's default)"),
                    (COMMAND_LINE, ""),
                    true,
                ),
                Origin::Study { .. } => (
                    Code::Options,
                    Default::default(),
                    format!("{e} ({origin})"),
                    (COMMAND_LINE, ""),
                    true,
                ),
            };
            ConfigProblem {
                diagnostic: Diagnostic::error(code, span, message),
                text,
                plain,
            }
        }
    }
}

/// A configuration that cannot be resolved, shown where it is wrong.
pub fn render_error(sources: &Sources, e: &ConfigError, how: Render) -> String {
    let p = config_problem(sources, e);
    match how {
        Render::Human { .. } if p.plain => format!("error: {}\n", p.diagnostic.message),
        _ => sources.one(&p.diagnostic, p.text, how),
    }
}

/// A configuration that cannot be resolved, as `--format json`'s record of it.
pub fn error_record(sources: &Sources, e: &ConfigError) -> hexa_diag::json::Finding {
    let p = config_problem(sources, e);
    sources.one_record(&p.diagnostic, p.text)
}

#[cfg(test)]
mod tests {
    use super::{error_exit, AfterWork, ColorWhen, Exit, StdoutError};
    use std::ffi::OsStr;

    #[test]
    fn each_outcome_has_its_code_and_the_worst_of_two_wins() {
        let codes = [
            (Exit::Clean, 0),
            (Exit::Findings, 1),
            (Exit::RunFailed, 1),
            (Exit::FailedAfterWork, 1),
            (Exit::BadInput, 2),
            (Exit::Bug, 70),
            (Exit::Interrupted, 130),
        ];
        for (exit, code) in codes {
            assert_eq!(exit.code(), code, "{exit:?}");
        }
        // In order of codes: a part that was bad input outweighs one that failed after work.
        for w in codes.windows(2) {
            assert!(w[0].0 < w[1].0 && w[0].1 <= w[1].1, "{w:?}");
        }
        assert_eq!(Exit::Findings.max(Exit::BadInput), Exit::BadInput);
        assert_eq!(Exit::of_run(&hexa_exec::End::TimeLimit), Exit::Clean);
        assert_eq!(
            Exit::of_run(&hexa_exec::End::Interrupted),
            Exit::Interrupted
        );
    }

    #[test]
    fn an_error_after_the_work_exits_1_and_says_what_was_kept_any_other_2() {
        let io = || std::io::Error::other("disk full");
        let (exit, message) = error_exit(&AfterWork::wrap(io().into(), "the runs are kept"));
        assert_eq!(exit, Exit::FailedAfterWork);
        assert_eq!(message, "error: disk full\nnote: the runs are kept");
        let stdout = anyhow::Error::new(StdoutError(io())).context("the summary");
        assert_eq!(error_exit(&stdout).0, Exit::FailedAfterWork);
        let (exit, message) = error_exit(&anyhow::anyhow!("--dt must be positive"));
        assert_eq!(
            (exit, message.as_str()),
            (Exit::BadInput, "error: --dt must be positive")
        );
    }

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
