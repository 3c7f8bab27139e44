//! `sema`: names, types and ports; the syntax tree to a checked `Model`.
//!
//! `check` reports every problem it finds. It returns a `Model` unless the file is malformed
//! (a name, type, port, duplicate, cycle or context error, or a bad `--set`): findings that leave
//! the automaton well-formed (`missing-output`, `require`, `unused`, `exact-equality`) come with a
//! model. **Invariant:** `sema` reads only the tree; it never sees text or pest.

mod check;
pub mod eval;
pub mod model;
pub mod print;

use crate::diag::Diagnostic;
use crate::syntax::ast;
use model::{Model, Value};
use std::fmt;
use std::str::FromStr;

/// The codes of findings that make a file malformed: no `Model` is built when one is reported.
pub const MALFORMED_CODES: [&str; 9] = [
    "syntax",
    "unknown-name",
    "type",
    "duplicate",
    "cycle",
    "context",
    "port",
    "missing-initial",
    "override",
];

/// A `--set NAME=VALUE` from the command line: VALUE is a real, `[x, y]`, `true` or `false`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub name: String,
    pub value: Value,
}

impl FromStr for Override {
    type Err = String;

    fn from_str(s: &str) -> Result<Override, String> {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}` is not of the form NAME=VALUE"))?;
        let name = name.trim();
        let valid = name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !valid {
            return Err(format!("`{name}` is not a parameter name"));
        }
        let value = parse_value(value.trim()).ok_or_else(|| {
            format!(
                "`{}` is not a real, `[x, y]`, `true` or `false`",
                value.trim()
            )
        })?;
        Ok(Override {
            name: name.to_string(),
            value,
        })
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.value {
            Value::Real(x) => write!(f, "{}={x}", self.name),
            Value::Vec2([x, y]) => write!(f, "{}=[{x}, {y}]", self.name),
            Value::Bool(b) => write!(f, "{}={b}", self.name),
        }
    }
}

fn parse_real(s: &str) -> Option<f64> {
    let t: String = s.trim().chars().filter(|c| *c != '_').collect();
    // Only the language's number forms (with a sign): no `inf`, no `NaN`.
    if t.is_empty()
        || !t
            .chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-'))
    {
        return None;
    }
    t.parse::<f64>().ok().filter(|x| x.is_finite())
}

fn parse_value(s: &str) -> Option<Value> {
    match s {
        "true" => return Some(Value::Bool(true)),
        "false" => return Some(Value::Bool(false)),
        _ => {}
    }
    if let Some(inner) = s.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
        let (x, y) = inner.split_once(',')?;
        return Some(Value::Vec2([parse_real(x)?, parse_real(y)?]));
    }
    parse_real(s).map(Value::Real)
}

/// Resolves names, checks types, ports and contexts, evaluates parameters (with `overrides`) and
/// `require`s. Returns the model unless the file is malformed, and every finding.
pub fn check(file: &ast::File, overrides: &[Override]) -> (Option<Model>, Vec<Diagnostic>) {
    check::Checker::new(file, overrides).run()
}
