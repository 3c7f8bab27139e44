//! The JSON records of `hexa check --format json`, one a line: a finding ([`Finding`]) or a
//! search that is no finding ([`SearchAt`]), told apart by `kind`, each at its place in its file. They are
//! made from a [`Diagnostic`] and a [`Search`] by the [`Renderer`](crate::Renderer), which knows
//! the file's lines, and written by [`line`]: the shapes come from these types' `Serialize`
//! derives (`docs/json.md` lists them, and a test holds the list to the types).

use crate::{Diagnostic, Search};
use serde::Serialize;

/// Where a record is in its file: 1-based line and column (columns in characters), the end
/// exclusive; all `null` for what has no place in a text (a file that cannot be read).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Place {
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub end_line: Option<usize>,
    pub end_column: Option<usize>,
}

/// A secondary place of a finding, with what it has to do with it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct LabelAt {
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// A finding at its place, `"kind": "finding"`: the diagnostic's own fields (`Diagnostic`'s
/// `Serialize`: code, severity, message, label, help, standing, witness, certificate), its
/// secondary places as `labels`, and every note as the human output shows it
/// (`Diagnostic::all_notes`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename = "finding")]
pub struct Finding {
    pub file: String,
    #[serde(flatten)]
    pub place: Place,
    #[serde(flatten)]
    pub diagnostic: Diagnostic,
    pub labels: Vec<LabelAt>,
    pub notes: Vec<String>,
}

impl Finding {
    /// A finding that has no place in a text: `line` and the rest are `null`, and it has no
    /// labels (a file that cannot be read, `io`).
    pub fn unplaced(file: &str, diagnostic: Diagnostic) -> Finding {
        Finding {
            file: file.to_string(),
            place: Place::default(),
            labels: Vec::new(),
            notes: diagnostic.all_notes(),
            diagnostic,
        }
    }
}

/// A search that is no finding, at its place, `"kind": "search"`: the search's own fields
/// (`Search`'s `Serialize`: code, standing, subject, sampled, witness, certificate) and its
/// `message`, the line `hexa check --explain CODE FILE` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename = "search")]
pub struct SearchAt {
    pub file: String,
    #[serde(flatten)]
    pub place: Place,
    #[serde(flatten)]
    pub search: Search,
    pub message: String,
}

/// `value` as one line of JSON and a newline, its objects' keys in alphabetical order (as
/// hexa's JSON has always been written), numbers in their shortest round-trip form and a value
/// that is not finite as `null`. Every JSON line hexa writes is written here.
pub fn line(value: &impl Serialize) -> String {
    let mut out = to_value(value).to_string();
    out.push('\n');
    out
}

/// `value` as a JSON value, its objects' keys in alphabetical order (see [`line`]).
pub fn to_value(value: &impl Serialize) -> serde_json::Value {
    // Only a map with keys that are no strings fails to serialise, and no record has one.
    serde_json::to_value(value).expect("hexa's records serialise: their map keys are strings")
}
