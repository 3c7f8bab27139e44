//! The names a run records besides its variables (`hexa run --record`, `record=` from Python):
//! each resolved once to what it is ([`exec::Probe`](crate::exec::Probe): an input, output,
//! `let` or named guard), and the one message for a name that is none of them, with the closest
//! name it has. A front end puts its own words for the option before the message.

use crate::exec::Probe;
use crate::{Compiled, Model};

/// A name the run cannot record, and why: [`std::fmt::Display`] is the message, which names
/// the automaton and offers the closest name it has and the names it has.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unrecordable {
    /// The name as given (trimmed).
    pub name: String,
    message: String,
}

impl std::fmt::Display for Unrecordable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Unrecordable {}

/// The names `names` of `model` (compiled as `code`), each with what it is, each once, in the
/// order given; the first that is none of them is an error.
pub fn resolve(
    model: &Model,
    code: &Compiled,
    names: &[String],
) -> Result<Vec<(String, Probe)>, Unrecordable> {
    let mut recorded: Vec<(String, Probe)> = Vec::new();
    for name in names {
        let name = name.trim();
        if let Some(probe) = Probe::find(model, code, name) {
            if !recorded.iter().any(|(n, _)| n == name) {
                recorded.push((name.to_string(), probe));
            }
            continue;
        }
        let message = if model.vars.iter().any(|v| v.name == name) {
            format!(
                "`{name}` is a variable of `{}`, and the trace has its column already; only its inputs, outputs, lets and named guards are recorded besides",
                model.name
            )
        } else {
            let names = Probe::names(model);
            let hint = match crate::diag::closest(name, names.iter().copied()) {
                Some(n) => format!("did you mean `{n}`? "),
                None => String::new(),
            };
            let there = if names.is_empty() {
                "it has none".to_string()
            } else {
                let listed: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
                format!("it has {}", listed.join(", "))
            };
            format!(
                "`{}` has no input, output, let or named guard `{name}`; {hint}({there})",
                model.name
            )
        };
        return Err(Unrecordable {
            name: name.to_string(),
            message,
        });
    }
    Ok(recorded)
}

/// The trace's columns of `recorded`, in order: a vec2 `p` as `p.x` and `p.y`.
pub fn columns(model: &Model, recorded: &[(String, Probe)]) -> Vec<String> {
    (recorded.iter())
        .flat_map(|(name, p)| p.columns(model, name))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLOSED: &str = "automaton t\nparam lo = 19\nvar x: real = 18\nlet cold = x - lo\nguard low = x <= lo\nbehaviour on { der x = 1 }\nbehaviour off { der x = -1 }\ninitial on\non -> off when x >= 21\noff -> on when low\n";

    #[test]
    fn a_name_is_recorded_once_and_an_unknown_one_is_refused_with_the_closest() {
        let loaded = crate::load(CLOSED, &[]);
        assert!(!loaded.has_errors(), "{:?}", loaded.diagnostics);
        let model = loaded.model.expect("it loads");
        let code = crate::compile(&model, crate::CompileOptions::default());
        let given = ["cold".to_string(), " cold".to_string(), "low".to_string()];
        let ok = resolve(&model, &code, &given).unwrap();
        let names: Vec<&str> = ok.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["cold", "low"]);
        assert_eq!(columns(&model, &ok), ["cold", "low"]);
        let err = resolve(&model, &code, &["colt".to_string()]).unwrap_err();
        assert_eq!(err.name, "colt");
        let message = err.to_string();
        assert!(message.contains("did you mean `cold`?"), "{message}");
        assert!(message.contains("it has `cold`, `low`"), "{message}");
        let err = resolve(&model, &code, &["x".to_string()]).unwrap_err();
        assert!(err.to_string().contains("is a variable of `t`"), "{err}");
    }
}
