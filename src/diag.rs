//! Diagnostics as plain data: what every phase reports, and what the CLI renders.
//!
//! A diagnostic carries byte spans only; line and column are computed when it is rendered
//! (`render_human` through codespan-reporting, `render_json` as one JSON object per line). What
//! a checker finding rests on (`finding`: its standing, witnesses, certificate) is data too; the
//! notes that describe it are made by the renderers.

pub mod code;
pub mod finding;

pub use code::Code;
pub use finding::{fmt_num, Certificate, Search, Standing, Witness};

use crate::syntax::ast::Span;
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
    let file = SimpleFile::new(file_name, source);
    let config = term::Config {
        chars: term::Chars::ascii(),
        ..term::Config::default()
    };
    let mut out = String::new();
    for d in diags {
        let cd = to_codespan(d, source.len());
        if color {
            let mut buf = term::termcolor::Buffer::ansi();
            if term::emit_to_write_style(&mut buf, &config, &file, &cd).is_ok() {
                out.push_str(&String::from_utf8_lossy(buf.as_slice()));
            }
        } else if let Ok(s) = term::emit_into_string(&config, &file, &cd) {
            out.push_str(&s);
        }
    }
    out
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

/// The 1-based line and column (in characters) of byte `offset` in `source`.
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(source.len());
    while !source.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = source[line_start..offset].chars().count() + 1;
    (line, column)
}

/// Renders findings for machines: one JSON object per finding and line, with `kind` (`"finding"`), `code`, `severity`,
/// `message`, `file`, `line`, `column`, `end_line`, `end_column` (1-based, columns in
/// characters, the end exclusive), `label`, `notes`, `help`, the secondary `labels`, and the
/// analysis's data: `standing` (null for the front end), `witness` (a list) and `certificate`.
pub fn render_json(diags: &[Diagnostic], file_name: &str, source: &str) -> String {
    let mut out = String::new();
    for d in diags {
        let (line, column) = line_col(source, d.span.start as usize);
        let (end_line, end_column) = line_col(source, d.span.end as usize);
        let labels: Vec<serde_json::Value> = d
            .secondary
            .iter()
            .map(|l| {
                let (line, column) = line_col(source, l.span.start as usize);
                serde_json::json!({"line": line, "column": column, "message": l.message})
            })
            .collect();
        let obj = serde_json::json!({
            "kind": "finding",
            "code": d.code,
            "severity": d.severity.as_str(),
            "message": d.message,
            "file": file_name,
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
        out.push_str(&obj.to_string());
        out.push('\n');
    }
    out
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
    let mut out = String::new();
    for s in searches {
        let (line, column) = line_col(source, s.span.start as usize);
        let (end_line, end_column) = line_col(source, s.span.end as usize);
        let obj = serde_json::json!({
            "kind": "search",
            "code": s.code,
            "standing": s.standing,
            "subject": s.subject,
            "message": s.to_string(),
            "file": file_name,
            "line": line,
            "column": column,
            "end_line": end_line,
            "end_column": end_column,
            "sampled": s.sampled,
            "witness": s.witness,
            "certificate": s.certificate,
        });
        out.push_str(&obj.to_string());
        out.push('\n');
    }
    out
}
