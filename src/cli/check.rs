//! `hexa check`: read each file, run the front end (`hexa::load`), print the findings, and decide
//! the exit code.

use super::Exit;
use clap::{Args, ValueEnum};
use hexa::diag::Renderer;
use hexa::Override;
use std::io::{BufWriter, IsTerminal, Write};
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
}

/// Check `.ha` files: syntax, names, types, ports, requirements and the behaviour graph.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  hexa check automata/navigation.ha\n  hexa check automata/*.ha --deny warnings\n  hexa check automata/navigation.ha --set v0=0.01 --format json\n\nExit codes: 0 no finding is an error, 1 one is, 2 a file cannot be read, parsed or typed."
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
    /// `--deny warnings` makes every warning an error.
    #[arg(long, value_enum, value_name = "warnings")]
    pub deny: Option<Deny>,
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
    // Findings are written as they are rendered, through buffers: a file with many findings
    // shows the first at once and never holds them all as text.
    let mut out = BufWriter::new(std::io::stdout().lock());
    let mut err = BufWriter::new(std::io::stderr().lock());
    let mut explained = false;
    for path in &args.files {
        let name = path.display().to_string();
        let src = match read_source(path) {
            Source::Text(s) => s,
            Source::Problem(msg) => {
                match args.format {
                    Format::Human => writeln!(err, "error: {msg}")?,
                    Format::Json => writeln!(
                        out,
                        "{}",
                        serde_json::json!({"code": "io", "severity": "error", "message": msg, "file": name,
                            "line": null, "column": null, "end_line": null, "end_column": null, "notes": []})
                    )?,
                }
                exit = exit.max(Exit::Usage);
                continue;
            }
        };
        let mut loaded = hexa::load(&src, &args.set);
        // Explanations and claims go where the findings do not: stdout for people, stderr for JSON.
        let mut text = String::new();
        super::analysis::extend(&args.analysis, path, &mut loaded, &mut text, &mut explained)?;
        match args.format {
            Format::Human => out.write_all(text.as_bytes())?,
            Format::Json => err.write_all(text.as_bytes())?,
        }
        let deny = args.deny.is_some();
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
        let renderer = Renderer::new(&name, &src, color);
        match args.format {
            Format::Human => {
                for d in &loaded.diagnostics {
                    err.write_all(renderer.human(d).as_bytes())?;
                }
                if errors + warnings > 0 {
                    writeln!(err, "{name}: {}", summary(errors, warnings))?;
                }
            }
            Format::Json => {
                for d in &loaded.diagnostics {
                    out.write_all(renderer.json(d).as_bytes())?;
                }
            }
        }
    }
    out.flush()?;
    err.flush()?;
    Ok(exit)
}

fn summary(errors: usize, warnings: usize) -> String {
    let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
    match (errors, warnings) {
        (0, w) => plural(w, "warning"),
        (e, 0) => plural(e, "error"),
        (e, w) => format!("{}, {}", plural(e, "error"), plural(w, "warning")),
    }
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
