//! `sema`: names, types and ports (a plant's, `crate::ports`); the syntax tree to a checked
//! `Model`.
//!
//! `check` reports every problem it finds. It returns a `Model` unless the file is malformed
//! (an error whose code `is_malformed`: a name, type, port, duplicate, cycle or context error, or
//! a bad `--set`): findings that leave
//! the automaton well-formed (`missing-output`, `require`, `unused`, `exact-equality`) come with a
//! model. **Invariant:** `sema` reads only the tree; it never sees text or pest.

mod check;
pub mod eval;
pub mod model;
mod order;
pub mod print;

pub use check::{builtins, namespace, DeclKind, BUILTIN_NAMES};
use hexa_diag::Diagnostic;
use hexa_syntax::ast::{self, Span};
use model::{Model, Value};
pub use order::Definition;
use std::fmt;
use std::str::FromStr;

/// A `--set NAME=VALUE` from the command line: VALUE is a real, `[x, y]`, `true` or `false`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub name: String,
    pub value: Value,
}

/// Why a `--set NAME=VALUE` does not read as an override.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OverrideParseError {
    #[error("`{0}` is not of the form NAME=VALUE")]
    NotAnAssignment(String),
    #[error("`{0}` is not a parameter name")]
    NotAName(String),
    #[error("`{0}` is not a real, `[x, y]`, `true` or `false`")]
    NotAValue(String),
}

impl FromStr for Override {
    type Err = OverrideParseError;

    fn from_str(s: &str) -> Result<Override, OverrideParseError> {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| OverrideParseError::NotAnAssignment(s.to_string()))?;
        let name = name.trim();
        let valid = name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !valid {
            return Err(OverrideParseError::NotAName(name.to_string()));
        }
        let value = parse_value(value.trim())
            .ok_or_else(|| OverrideParseError::NotAValue(value.trim().to_string()))?;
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

/// Why an override cannot be applied: data about the file, for the caller to report where the
/// value came from (the command line or a scenario; see `config`).
#[derive(Debug, Clone, PartialEq)]
pub struct OverrideError {
    /// Which override, by its position in the slice given to [`check`].
    pub index: usize,
    pub kind: OverrideErrorKind,
}

#[derive(Debug, Clone, PartialEq)]
pub enum OverrideErrorKind {
    /// Nothing in the file has the name.
    Unknown,
    /// The name is declared, but not as a parameter: `what` it is ("a variable"), and where.
    NotAParameter { what: &'static str, declared: Span },
    /// The parameter is of another type than the value.
    WrongType { expected: ast::Type, declared: Span },
}

/// What [`check`] made of a file.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The model, unless the file is malformed or an override cannot be applied.
    pub model: Option<Model>,
    pub diagnostics: Vec<Diagnostic>,
    pub override_errors: Vec<OverrideError>,
}

/// Resolves names, checks types, ports (against the plant's `ports`, which the model keeps) and
/// contexts, evaluates parameters (with `overrides`; the last of a name wins) and `require`s.
/// Returns the model unless the file is malformed or an override cannot be applied, every
/// finding, and the overrides that cannot be applied.
pub fn check(
    file: &ast::File,
    overrides: &[Override],
    ports: &std::sync::Arc<crate::ports::PortTable>,
) -> Checked {
    check::Checker::new(file, overrides, ports).run()
}

/// The names of the parameters a file declares, in file order.
pub fn param_names(file: &ast::File) -> impl Iterator<Item = &str> {
    file.items.iter().filter_map(|item| match item {
        ast::Item::Param(p) => Some(p.name.name.as_str()),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hexa_diag::Code;

    #[test]
    fn overrides_parse_reals_vectors_and_bools() {
        let o: Override = "v0=0.01".parse().unwrap();
        assert_eq!(
            o,
            Override {
                name: "v0".into(),
                value: Value::Real(0.01)
            }
        );
        let o: Override = "goal=[1, -2.5]".parse().unwrap();
        assert_eq!(o.value, Value::Vec2([1.0, -2.5]));
        assert_eq!(
            "zeta=10_000".parse::<Override>().unwrap().value,
            Value::Real(1e4)
        );
        assert_eq!(
            "f=true".parse::<Override>().unwrap().value,
            Value::Bool(true)
        );
    }

    #[test]
    fn overrides_reject_what_is_not_a_value() {
        for bad in [
            "v0",
            "=1",
            "v0=",
            "v0=fast",
            "v0=inf",
            "v0=NaN",
            "1x=2",
            "g=[1]",
            "g=[1,2,3]",
        ] {
            assert!(bad.parse::<Override>().is_err(), "{bad}");
        }
    }

    #[test]
    fn const_evaluation_follows_the_language() {
        let src = "automaton a\nparam a = 2 ^ 3 ^ 2\nparam b = -2 ^ 2\nparam c = norm(rotate([3, 4], pi / 2))\nparam d: vec2 = 2 * [1, 2] / 4\n";
        let (file, d) = hexa_syntax::parse(src);
        assert!(d.is_empty());
        let diags = check(&file.unwrap(), &[], crate::ports::PortTable::none()).diagnostics;
        // Only `missing-initial` and `unused`: the values are right if the model were built.
        assert!(diags
            .iter()
            .all(|d| matches!(d.code, Code::MissingInitial | Code::Unused)));
        let src = format!(
            "{src}var x: real = a + b + c\nvar y: vec2 = d\nbehaviour m {{ }}\ninitial m\n"
        );
        let (file, _) = hexa_syntax::parse(&src);
        let m = check(&file.unwrap(), &[], crate::ports::PortTable::none())
            .model
            .unwrap();
        let vals: Vec<Value> = m.params.iter().map(|p| p.value).collect();
        assert_eq!(vals[0], Value::Real(512.0));
        assert_eq!(vals[1], Value::Real(-4.0));
        let Value::Real(c) = vals[2] else { panic!() };
        assert!((c - 5.0).abs() < 1e-12);
        assert_eq!(vals[3], Value::Vec2([0.5, 1.0]));
    }
}
