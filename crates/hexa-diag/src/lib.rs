//! Diagnostics as plain data: what every phase reports, and what the CLI renders.
//!
//! A diagnostic carries byte spans only; line and column are computed when it is rendered
//! (`render_human` through codespan-reporting, `render_json` as one JSON object per line). What
//! a checker finding rests on (`finding`: its standing, witnesses, certificate) is data too; the
//! notes that describe it are made by the renderers.

pub mod code;
mod diff;
pub mod finding;
mod suggest;
mod value;

pub use code::Code;
pub use diff::unified_diff;
pub use finding::{fmt_num, Certificate, Search, Standing, Witness};
pub use suggest::closest;
pub use value::{boolean, truth, Span, Type, Value};

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    Warning,
    Error,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        }
    }
}

/// A secondary place in the source, with what it has to do with the finding.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

/// One finding, as plain data.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    /// A stable code from the table of `docs/language.md` (`syntax`, `type`, `chattering`, ...).
    pub code: Code,
    pub message: String,
    /// The primary span, with an optional label under the caret.
    pub span: Span,
    pub label: Option<String>,
    pub secondary: Vec<Label>,
    /// Free notes; those on the standing, the witnesses and the certificate are made from the
    /// data when rendered (`all_notes`).
    pub notes: Vec<String>,
    pub help: Option<String>,
    /// How an analysis finding stands; `None` for the front end, whose findings follow from the
    /// language's rules rather than from a search.
    pub standing: Option<Standing>,
    /// How the standing was reached, for its note ("interval evaluation over ...").
    pub basis: String,
    /// The points the finding rests on: one for most codes, one per later edge for
    /// `overlapping-edges`.
    pub witnesses: Vec<Witness>,
    pub certificate: Option<Certificate>,
}

impl Diagnostic {
    pub fn error(code: Code, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            span,
            label: None,
            secondary: Vec::new(),
            notes: Vec::new(),
            help: None,
            standing: None,
            basis: String::new(),
            witnesses: Vec::new(),
            certificate: None,
        }
    }

    pub fn warning(code: Code, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, span, message)
        }
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Diagnostic {
        self.label = Some(label.into());
        self
    }

    pub fn with_secondary(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.secondary.push(Label {
            span,
            message: message.into(),
        });
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help = Some(help.into());
        self
    }

    /// How the finding stands, and `how` it was decided ("interval evaluation over ...").
    pub fn with_standing(mut self, standing: Standing, how: impl Into<String>) -> Diagnostic {
        self.standing = Some(standing);
        self.basis = how.into();
        self
    }

    pub fn with_witness(mut self, w: Witness) -> Diagnostic {
        self.witnesses.push(w);
        self
    }

    pub fn with_certificate(mut self, c: Certificate) -> Diagnostic {
        self.certificate = Some(c);
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// Every note as rendered: the witnesses', the free notes, the certificate's, then the
    /// standing's (`status: proved (how)`).
    pub fn all_notes(&self) -> Vec<String> {
        let mut notes: Vec<String> = self.witnesses.iter().flat_map(Witness::notes).collect();
        notes.extend(self.notes.iter().cloned());
        if let Some(c) = &self.certificate {
            notes.push(format!("certificate: {c}"));
        }
        if let Some(s) = self.standing {
            notes.push(format!("status: {} ({})", s.describe(), self.basis));
        }
        notes
    }
}

/// Renders findings as rustc does: `error[code]: message`, ` --> file:line:column`, the source
/// line with a caret under the span, then notes and help. ANSI colours when `color`.
pub fn render_human(diags: &[Diagnostic], file_name: &str, source: &str, color: bool) -> String {
    let r = Renderer::new(file_name, source, color);
    diags.iter().map(|d| r.human(d)).collect()
}

/// A file's findings rendered one at a time, each in time linear in its own size: the line
/// starts are found once, and a line and column by binary search. `render_human` and
/// `render_json` render a whole list; a caller that streams findings renders each as it goes.
pub struct Renderer<'s> {
    file: SimpleFile<&'s str, &'s str>,
    lines: LineIndex,
    config: term::Config,
    color: bool,
}

impl<'s> Renderer<'s> {
    pub fn new(file_name: &'s str, source: &'s str, color: bool) -> Renderer<'s> {
        Renderer {
            file: SimpleFile::new(file_name, source),
            lines: LineIndex::new(source),
            config: term::Config {
                chars: term::Chars::ascii(),
                ..term::Config::default()
            },
            color,
        }
    }

    /// One finding for people (see `render_human`).
    pub fn human(&self, d: &Diagnostic) -> String {
        let cd = to_codespan(d, self.file.source().len());
        if self.color {
            let mut buf = term::termcolor::Buffer::ansi();
            match term::emit_to_write_style(&mut buf, &self.config, &self.file, &cd) {
                Ok(()) => String::from_utf8_lossy(buf.as_slice()).into_owned(),
                Err(_) => String::new(),
            }
        } else {
            term::emit_into_string(&self.config, &self.file, &cd).unwrap_or_default()
        }
    }

    /// One finding for machines: a JSON object and a newline (see `render_json`).
    pub fn json(&self, d: &Diagnostic) -> String {
        let source = *self.file.source();
        let at = |offset: u32| self.lines.line_col(source, offset as usize);
        let (line, column) = at(d.span.start);
        let (end_line, end_column) = at(d.span.end);
        let labels: Vec<serde_json::Value> = d
            .secondary
            .iter()
            .map(|l| {
                let (line, column) = at(l.span.start);
                serde_json::json!({"line": line, "column": column, "message": l.message})
            })
            .collect();
        let obj = serde_json::json!({
            "kind": "finding",
            "code": d.code,
            "severity": d.severity.as_str(),
            "message": d.message,
            "file": self.file.name(),
            "line": line,
            "column": column,
            "end_line": end_line,
            "end_column": end_column,
            "label": d.label,
            "notes": d.all_notes(),
            "help": d.help,
            "labels": labels,
            "standing": d.standing,
            "witness": d.witnesses,
            "certificate": d.certificate,
        });
        let mut out = obj.to_string();
        out.push('\n');
        out
    }

    /// One search that is no finding, for machines (see `render_json_searches`).
    pub fn json_search(&self, s: &Search) -> String {
        let source = *self.file.source();
        let at = |offset: u32| self.lines.line_col(source, offset as usize);
        let (line, column) = at(s.span.start);
        let (end_line, end_column) = at(s.span.end);
        let obj = serde_json::json!({
            "kind": "search",
            "code": s.code,
            "standing": s.standing,
            "subject": s.subject,
            "message": s.to_string(),
            "file": self.file.name(),
            "line": line,
            "column": column,
            "end_line": end_line,
            "end_column": end_column,
            "sampled": s.sampled,
            "witness": s.witness,
            "certificate": s.certificate,
        });
        let mut out = obj.to_string();
        out.push('\n');
        out
    }
}

fn clamp_span(span: Span, len: usize) -> std::ops::Range<usize> {
    let start = (span.start as usize).min(len);
    let end = (span.end as usize).clamp(start, len);
    start..end
}

fn to_codespan(d: &Diagnostic, len: usize) -> cs::Diagnostic<()> {
    let severity = match d.severity {
        Severity::Error => cs::Severity::Error,
        Severity::Warning => cs::Severity::Warning,
    };
    let mut primary = cs::Label::primary((), clamp_span(d.span, len));
    if let Some(l) = &d.label {
        primary = primary.with_message(l);
    }
    let mut labels = vec![primary];
    labels.extend(
        d.secondary
            .iter()
            .map(|l| cs::Label::secondary((), clamp_span(l.span, len)).with_message(&l.message)),
    );
    let mut notes: Vec<String> = d.all_notes().iter().map(|n| format!("note: {n}")).collect();
    if let Some(h) = &d.help {
        notes.push(format!("help: {h}"));
    }
    cs::Diagnostic::new(severity)
        .with_code(d.code.as_str())
        .with_message(&d.message)
        .with_labels(labels)
        .with_notes(notes)
}

/// The start of every line of a source, and whether the line is ASCII (where a column in
/// characters is a difference of byte offsets).
struct LineIndex {
    starts: Vec<usize>,
    ascii: Vec<bool>,
}

impl LineIndex {
    fn new(source: &str) -> LineIndex {
        let mut starts = vec![0];
        starts.extend(source.match_indices('\n').map(|(i, _)| i + 1));
        let ascii = starts
            .iter()
            .zip(starts.iter().skip(1).chain([&(source.len() + 1)]))
            .map(|(&a, &b)| source.as_bytes()[a..b - 1].is_ascii())
            .collect();
        LineIndex { starts, ascii }
    }

    /// The 1-based line and column (in characters) of byte `offset` in `source`.
    fn line_col(&self, source: &str, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(source.len());
        while !source.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let start = self.starts[line];
        let column = if self.ascii[line] {
            offset - start
        } else {
            source[start..offset].chars().count()
        };
        (line + 1, column + 1)
    }
}

/// The 1-based line and column (in characters) of byte `offset` in `source` (for one position;
/// `Renderer` keeps the line starts for many).
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    LineIndex::new(source).line_col(source, offset)
}

/// Renders findings for machines: one JSON object per finding and line, with `kind` (`"finding"`), `code`, `severity`,
/// `message`, `file`, `line`, `column`, `end_line`, `end_column` (1-based, columns in
/// characters, the end exclusive), `label`, `notes`, `help`, the secondary `labels`, and the
/// analysis's data: `standing` (null for the front end), `witness` (a list) and `certificate`.
pub fn render_json(diags: &[Diagnostic], file_name: &str, source: &str) -> String {
    let r = Renderer::new(file_name, source, false);
    diags.iter().map(|d| r.json(d)).collect()
}

/// Renders the searches that are no finding for machines, one JSON object per line, told apart
/// from findings by `"kind": "search"`: `code`, `standing`, `subject` (what was searched),
/// `message` (the line `--explain CODE FILE` prints), `file`, `line`, `column`, `end_line`,
/// `end_column`, `sampled` (the sampled ranges a `rests-on-sampled-ranges` result rests on, each
/// `name`, `lo`, `hi`), `witness` and `certificate` (as for findings, `null` where there is none).
pub fn render_json_searches<'a>(
    searches: impl IntoIterator<Item = &'a Search>,
    file_name: &str,
    source: &str,
) -> String {
    let r = Renderer::new(file_name, source, false);
    searches.into_iter().map(|s| r.json_search(s)).collect()
}
