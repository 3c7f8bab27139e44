//! `hexa.Error` and its kinds: each raised error carries the rendered diagnostics (`diagnostic`,
//! as `hexa check` shows them), the first error's `code`, `file`, `line` and `column`, and every
//! diagnostic as a JSON record (`diagnostics`, dicts as `hexa check --format json` writes them).

use hexa::config::{ConfigError as Unresolved, Origin};
use hexa::diag::{render_human, Diagnostic, Renderer};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    hexa,
    Error,
    PyException,
    "An error of hexa: bad input, or a run that cannot go on."
);
create_exception!(
    hexa,
    ParseError,
    Error,
    "The text is not an automaton: a syntax error."
);
create_exception!(
    hexa,
    ModelError,
    Error,
    "The automaton parses but is not well-formed: names, types, ports."
);
create_exception!(
    hexa,
    ConfigError,
    Error,
    "A scenario, an option or a parameter override is wrong."
);
create_exception!(
    hexa,
    RunError,
    Error,
    "A run cannot start (its plant or its options refuse it)."
);
create_exception!(
    hexa,
    WorldError,
    Error,
    "A world cannot be generated or imported."
);
create_exception!(
    hexa,
    StudyError,
    Error,
    "A study file (or dict) is wrong, or a study cannot run."
);
create_exception!(
    hexa,
    ReadError,
    Error,
    "A file cannot be read as its kind: a directory, longer than the kind's limit, or not UTF-8."
);
create_exception!(
    hexa,
    InternalError,
    Error,
    "A bug in hexa (a failed re-check of a proof): please report it."
);

/// Which kind of `hexa.Error` to raise.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    Parse,
    Model,
    Config,
    Run,
    World,
    Study,
    Read,
    Internal,
}

fn new(kind: Kind, message: String) -> PyErr {
    match kind {
        Kind::Parse => ParseError::new_err(message),
        Kind::Model => ModelError::new_err(message),
        Kind::Config => ConfigError::new_err(message),
        Kind::Run => RunError::new_err(message),
        Kind::World => WorldError::new_err(message),
        Kind::Study => StudyError::new_err(message),
        Kind::Read => ReadError::new_err(message),
        Kind::Internal => InternalError::new_err(message),
    }
}

/// Sets the error's attributes; an attribute that cannot be set leaves the error as it is.
fn with(
    py: Python<'_>,
    err: PyErr,
    (code, file, place): (&str, &str, Option<(usize, usize)>),
    rendered: &str,
    records: &[String],
) -> PyErr {
    let value = err.value(py);
    let records = super::json_lines(py, records).map(|l| l.into_any().unbind());
    let _ = value.setattr("code", code);
    let _ = value.setattr("file", file);
    let _ = value.setattr("line", place.map(|p| p.0));
    let _ = value.setattr("column", place.map(|p| p.1));
    let _ = value.setattr("diagnostic", rendered);
    if let Ok(records) = records {
        let _ = value.setattr("diagnostics", records);
    }
    err
}

/// An error about a text: `message`, with the text's error diagnostics rendered, the first
/// error's place.
pub fn fail(
    py: Python<'_>,
    kind: Kind,
    message: &str,
    name: &str,
    src: &str,
    diagnostics: &[Diagnostic],
) -> PyErr {
    let errors: Vec<Diagnostic> = diagnostics
        .iter()
        .filter(|d| d.is_error())
        .cloned()
        .collect();
    let rendered = render_human(&errors, name, src, false);
    let r = Renderer::new(name, src, false);
    let records: Vec<String> = (errors.iter())
        .map(|d| hexa::diag::json::line(&r.finding(d)))
        .collect();
    // A syntax error comes first: the rest may follow from it.
    let syntax = errors.iter().find(|d| d.code == hexa::diag::Code::Syntax);
    let first = syntax.or(errors.first());
    let code = first.map_or("error", |d| d.code.as_str());
    let place = first.map(|d| hexa::diag::line_col(src, d.span.start as usize));
    let text = match first {
        Some(d) => {
            let (line, column) = place.unwrap_or((1, 1));
            format!(
                "{name}:{line}:{column}: {message}: {}\n{rendered}",
                d.message
            )
        }
        None => message.to_string(),
    };
    with(
        py,
        new(kind, text),
        (code, name, place),
        &rendered,
        &records,
    )
}

/// An error with no diagnostic: the message, what it is about (`file`: a file, or the argument)
/// and where in it, if anywhere.
pub fn plain(
    py: Python<'_>,
    kind: Kind,
    message: &str,
    file: &str,
    place: Option<(usize, usize)>,
) -> PyErr {
    let code = match kind {
        Kind::Config => "options",
        Kind::World => "world",
        Kind::Study => "study",
        Kind::Read => "read",
        Kind::Internal => "internal",
        _ => "error",
    };
    with(
        py,
        new(kind, message.to_string()),
        (code, file, place),
        message,
        &[],
    )
}

/// A configuration that cannot be resolved: a scenario's error at its line, or a setting out of
/// its range named where it was given (the keyword argument, the scenario's key).
pub fn config_error(py: Python<'_>, scenario: Option<(&str, &str)>, e: &Unresolved) -> PyErr {
    match e {
        Unresolved::Scenario { embedded, error } => {
            let (file, text) = match (embedded, scenario) {
                (false, Some(s)) => s,
                _ => (
                    hexa::config::SIM1_NAME,
                    hexa::sim::world::scenario::SIM1_TOML,
                ),
            };
            fail(
                py,
                Kind::Config,
                "the scenario is wrong",
                file,
                text,
                &[error.to_diagnostic()],
            )
        }
        Unresolved::Setting { origin, .. } => match (origin, scenario) {
            (Origin::Scenario { line, column, .. }, Some((file, _))) => plain(
                py,
                Kind::Config,
                &format!("{file}:{line}:{column}: {e}"),
                file,
                Some((*line, *column)),
            ),
            (Origin::CommandLine(arg), _) => plain(py, Kind::Config, &e.to_string(), arg, None),
            _ => plain(
                py,
                Kind::Config,
                &format!("{e} ({origin})"),
                "options",
                None,
            ),
        },
    }
}

pub fn add(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("ParseError", py.get_type::<ParseError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add("WorldError", py.get_type::<WorldError>())?;
    m.add("StudyError", py.get_type::<StudyError>())?;
    m.add("ReadError", py.get_type::<ReadError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    Ok(())
}
