//! `hexa check`: read each file, run the front end (`hexa::load`), print the findings, and decide
//! the exit code.

use super::Exit;
use clap::{Args, ValueEnum};
use hexa::diag::{render_human, render_json, render_json_searches};
use hexa::Override;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// As rustc prints them, to stderr.
    Human,
    /// One JSON object per finding and line, to stdout.
    Json,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Deny {
    /// Treat warnings as errors.
    Warnings,
    /// Treat a search left open (not decided within the budget, or resting on the sampled
    /// ranges) as an error.
    Undecided,
}

/// Check `.ha` files: syntax, names, types, ports, requirements and the behaviour graph.
#[derive(Debug, Args)]
#[command(
    after_help = "Each file ends with a line on stderr: its errors and warnings, and how many searches of the analysis were left open (not decided within the budget, or resting on the sampled ranges), by code; `--explain CODE FILE` lists them. With `--format json` each open search is also a line on stdout, `\"kind\": \"search\"` (findings are `\"kind\": \"finding\"`).\n\nExamples:\n  hexa check automata/navigation.ha\n  hexa check automata/*.ha --deny warnings --deny undecided\n  hexa check automata/navigation.ha --time-budget 2s\n  hexa check automata/navigation.ha --set v0=0.01 --format json\n\nExit codes: 0 no finding is an error, 1 one is (with `--deny undecided`, also an open search), 2 a file cannot be read, parsed or typed."
)]
pub struct CheckArgs {
    /// The `.ha` files to check.
    #[arg(required_unless_present = "explain", value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Override a parameter: `NAME=VALUE`, VALUE a real or `[x, y]` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_override)]
    pub set: Vec<Override>,
    /// How to print findings.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
    /// `--deny warnings` makes every warning an error; `--deny undecided` makes every search
    /// left open an error (one not decided within the budget, and one resting on the sampled
    /// ranges, which is no proof). Repeatable.
    #[arg(long, value_enum, value_name = "warnings|undecided")]
    pub deny: Vec<Deny>,
    #[command(flatten)]
    pub analysis: super::analysis::AnalysisArgs,
}

pub(super) fn parse_override(s: &str) -> Result<Override, String> {
    s.parse()
}

pub fn run(args: CheckArgs) -> anyhow::Result<Exit> {
    if args.files.is_empty() {
        return super::analysis::explain_only(&args.analysis);
    }
    let color = args.format == Format::Human && std::io::stderr().is_terminal();
    let mut exit = Exit::Ok;
    let (mut out, mut err) = (String::new(), String::new());
    for path in &args.files {
        let name = path.display().to_string();
        let src = match read_source(path) {
            Source::Text(s) => s,
            Source::Problem(msg) => {
                match args.format {
                    Format::Human => err.push_str(&format!("error: {msg}\n")),
                    Format::Json => out.push_str(&format!(
                        "{}\n",
                        serde_json::json!({"kind": "finding", "code": hexa::diag::Code::Io, "severity": "error", "message": msg, "file": name,
                            "line": null, "column": null, "end_line": null, "end_column": null, "label": null,
                            "notes": [], "help": null, "labels": [], "standing": null, "witness": [], "certificate": null})
                    )),
                }
                exit = exit.max(Exit::Usage);
                continue;
            }
        };
        let mut loaded = hexa::load(&src, &args.set);
        // Explanations and searches go where the findings do not: stdout for people, stderr for JSON.
        let text_out = match args.format {
            Format::Human => &mut out,
            Format::Json => &mut err,
        };
        let analysed = super::analysis::extend(&args.analysis, path, &mut loaded, text_out)?;
        if let (Ok(a), true) = (&analysed, args.deny.contains(&Deny::Undecided)) {
            loaded.diagnostics.extend(a.open().map(|s| s.denied()));
            loaded
                .diagnostics
                .sort_by_key(|d| (d.span.start, d.span.end));
        }
        let deny = args.deny.contains(&Deny::Warnings);
        exit = exit.max(Exit::from(loaded.outcome(deny)));
        if deny {
            for d in &mut loaded.diagnostics {
                if !d.is_error() {
                    d.severity = hexa::diag::Severity::Error;
                    d.notes
                        .push("`--deny warnings` makes this warning an error".into());
                }
            }
        }
        let errors = loaded.diagnostics.iter().filter(|d| d.is_error()).count();
        let warnings = loaded.diagnostics.len() - errors;
        match args.format {
            Format::Human => {
                err.push_str(&render_human(&loaded.diagnostics, &name, &src, color));
            }
            Format::Json => {
                out.push_str(&render_json(&loaded.diagnostics, &name, &src));
                if let Ok(a) = &analysed {
                    out.push_str(&render_json_searches(a.open(), &name, &src));
                }
            }
        }
        let account =
            super::analysis::account(&name, errors, warnings, analysed.as_ref().map_err(|e| *e));
        err.push_str(&account);
        err.push('\n');
    }
    std::io::stdout().write_all(out.as_bytes())?;
    std::io::stderr().write_all(err.as_bytes())?;
    Ok(exit)
}

impl From<hexa::Outcome> for Exit {
    fn from(o: hexa::Outcome) -> Exit {
        match o {
            hexa::Outcome::Clean => Exit::Ok,
            hexa::Outcome::Findings => Exit::Findings,
            hexa::Outcome::Malformed => Exit::Usage,
        }
    }
}

/// A `.ha` file as read from disk (shared with `hexa graph`), or why it could not be.
pub(crate) enum Source {
    Text(String),
    Problem(String),
}

/// Reads `path` as UTF-8 text; a missing file, a directory, bytes that are not UTF-8 and an empty
/// file each get their own message.
pub(crate) fn read_source(path: &std::path::Path) -> Source {
    let shown = path.display();
    if path.is_dir() {
        return Source::Problem(format!("`{shown}` is a directory, not a `.ha` file"));
    }
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Source::Problem(format!("cannot read `{shown}`: no such file"))
        }
        Err(e) => return Source::Problem(format!("cannot read `{shown}`: {e}")),
    };
    if bytes.is_empty() {
        return Source::Problem(format!(
            "`{shown}` is empty; a `.ha` file begins with `automaton NAME`"
        ));
    }
    match String::from_utf8(bytes) {
        Ok(s) => Source::Text(s),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let text = String::from_utf8_lossy(&e.as_bytes()[..at]);
            let line = text.matches('\n').count() + 1;
            Source::Problem(format!(
                "`{shown}` is not UTF-8 text: invalid byte at offset {at} (line {line})"
            ))
        }
    }
}
