//! `hexa-core`: the language's middle: the op table (`ops`, with the interval and dual-number
//! domains `interval` and `interp`), the port tables plants declare (`ports`), names and types
//! (`sema`), the behaviour graph (`graph`) and the compiled form (`ir`); `load` runs the front
//! end in one call, against a plant's ports.
//!
//! **Invariant:** no I/O, and nothing of the executor, the checker or the robot.

pub mod graph;
pub mod interp;
pub mod interval;
pub mod ir;
pub mod ops;
pub mod ports;
pub mod sema;

use hexa_syntax as syntax;
pub use sema::{Override, OverrideError, OverrideErrorKind, OverrideParseError};

use hexa_diag as diag;
use ports::PortTable;
use std::sync::Arc;

/// What `load` made of a file: the model when the file is well-formed, every finding, and the
/// overrides that cannot be applied (`config` reports them where their values came from).
#[derive(Debug, Clone)]
pub struct Loaded {
    pub model: Option<sema::model::Model>,
    pub diagnostics: Vec<diag::Diagnostic>,
    pub override_errors: Vec<sema::OverrideError>,
}

/// What a check came to, for the exit code: 0, 1 or 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// No finding is an error.
    Clean,
    /// A finding is an error, but the file is well-formed.
    Findings,
    /// The file could not be parsed or typed: no model.
    Malformed,
}

impl Loaded {
    /// Whether some finding is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(|d| d.is_error())
    }

    /// The outcome; with `deny_warnings`, warnings count as errors. An override that cannot be
    /// applied leaves no model: the automaton asked for is not there.
    pub fn outcome(&self, deny_warnings: bool) -> Outcome {
        if self.model.is_none() {
            Outcome::Malformed
        } else if self
            .diagnostics
            .iter()
            .any(|d| d.is_error() || (deny_warnings && d.is_warning()))
        {
            Outcome::Findings
        } else {
            Outcome::Clean
        }
    }
}

/// Sema's findings on a file with syntax errors (`syntax`), without those a lost item could
/// explain: a name that is unknown or unused when the text that did not parse names it, a
/// missing `initial` when that text has the word, and anything in an item that a syntax error
/// follows with nothing between (the error may be that item's continuation, as in a line ending
/// in `and`). The text that did not parse: what lies outside the header and the items that did,
/// without comments.
fn after_syntax_errors(
    src: &str,
    file: &syntax::ast::File,
    syntax: &[diag::Diagnostic],
    found: Vec<diag::Diagnostic>,
) -> Vec<diag::Diagnostic> {
    let mut parsed: Vec<syntax::ast::Span> = file.items.iter().map(|i| i.span()).collect();
    parsed.push(file.name.span);
    parsed.sort_by_key(|s| s.start);
    let blank = |text: &str| {
        text.lines()
            .all(|l| l.split("//").next().unwrap_or("").trim().is_empty())
    };
    let suspect: Vec<syntax::ast::Span> = parsed
        .iter()
        .copied()
        .filter(|item| {
            syntax.iter().any(|e| {
                e.span.start >= item.end
                    && src
                        .get(item.end as usize..e.span.start as usize)
                        .is_some_and(blank)
            })
        })
        .collect();
    let mut lost = String::new();
    let mut at = 0usize;
    for s in &parsed {
        lost.push_str(src.get(at..s.start as usize).unwrap_or(""));
        lost.push('\n');
        at = at.max(s.end as usize);
    }
    lost.push_str(src.get(at..).unwrap_or(""));
    // Comments declare nothing.
    let lost: String = lost
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let mentions = |word: &str| {
        let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
        lost.match_indices(word).any(|(i, _)| {
            let before = lost[..i].chars().next_back();
            let after = lost[i + word.len()..].chars().next();
            !before.is_some_and(ident) && !after.is_some_and(ident)
        })
    };
    found
        .into_iter()
        .filter(|d| {
            let inside = |i: &syntax::ast::Span| i.start <= d.span.start && d.span.end <= i.end;
            if suspect.iter().any(inside) {
                return false;
            }
            let word = src.get(d.span.range()).unwrap_or("");
            match d.code {
                diag::Code::UnknownName | diag::Code::Unused => !mentions(word),
                diag::Code::MissingInitial => !mentions("initial"),
                _ => true,
            }
        })
        .collect()
}

/// Parses and checks `src` with `overrides` against the plant's `ports`, and adds the behaviour
/// graph's structural findings: the front end in one call. After a syntax error, sema checks the
/// items that parsed (and no model is built).
pub fn load(src: &str, overrides: &[Override], ports: &Arc<PortTable>) -> Loaded {
    let (file, diagnostics) = syntax::parse(src);
    load_parsed(src, file.as_ref(), diagnostics, overrides, ports)
}

/// [`load`] after the parse of `src`: `file` and the parser's `diagnostics`. After a syntax
/// error, sema still checks the items that parsed, and its findings that a lost item could
/// explain are left out (`after_syntax_errors`); there is then no model.
pub fn load_parsed(
    src: &str,
    file: Option<&syntax::ast::File>,
    mut diagnostics: Vec<diag::Diagnostic>,
    overrides: &[Override],
    ports: &Arc<PortTable>,
) -> Loaded {
    let mut override_errors = Vec::new();
    let model = match file {
        Some(file) if diagnostics.is_empty() => {
            let checked = sema::check(file, overrides, ports);
            diagnostics.extend(checked.diagnostics);
            override_errors = checked.override_errors;
            if let Some(m) = &checked.model {
                diagnostics.extend(graph::BehaviourGraph::new(m).findings(m));
            }
            checked.model
        }
        Some(file) => {
            let checked = sema::check(file, &[], ports);
            let kept = after_syntax_errors(src, file, &diagnostics, checked.diagnostics);
            diagnostics.extend(kept);
            None
        }
        None => None,
    };
    diagnostics.sort_by_key(|d| (d.span.start, d.span.end));
    Loaded {
        model,
        diagnostics,
        override_errors,
    }
}
