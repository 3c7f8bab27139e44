//! Diagnostics as plain data: what every phase reports, and what the CLI renders.
//!
//! A diagnostic carries byte spans only; line and column are computed when it is rendered
//! (`render_human` through codespan-reporting, `render_json` as one JSON object per line). What
//! a checker finding rests on (`finding`: its standing, witnesses, certificate) is data too; the
//! notes that describe it are made by the renderers.

pub mod code;
mod diff;
pub mod finding;
pub mod json;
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Information that is no problem: never an error, not even under `--deny warnings`.
    Note,
    Warning,
    Error,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Note => "note",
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

/// One finding, as plain data. Its `Serialize` gives the fields of its JSON record that need
/// no text ([`json::Finding`] adds the place, the labels and the notes as rendered).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Diagnostic {
    pub severity: Severity,
    /// A stable code from the table of `docs/language.md` (`syntax`, `type`, `chattering`, ...).
    pub code: Code,
    pub message: String,
    /// The primary span, with an optional label under the caret.
    #[serde(skip)]
    pub span: Span,
    pub label: Option<String>,
    /// Placed by the renderer, as the record's `labels`.
    #[serde(skip)]
    pub secondary: Vec<Label>,
    /// Free notes; those on the standing, the witnesses and the certificate are made from the
    /// data when rendered (`all_notes`, the record's `notes`).
    #[serde(skip)]
    pub notes: Vec<String>,
    pub help: Option<String>,
    /// The text the help suggests in place of the primary span's ("did you mean `speed`?"):
    /// an editor's quick fix ([`Diagnostic::with_suggestion`]).
    #[serde(skip)]
    pub replacement: Option<String>,
    /// How an analysis finding stands; `None` for the front end, whose findings follow from the
    /// language's rules rather than from a search.
    pub standing: Option<Standing>,
    /// How the standing was reached, for its note ("interval evaluation over ...").
    #[serde(skip)]
    pub basis: String,
    /// The points the finding rests on: one for most codes, one per later edge for
    /// `overlapping-edges`.
    #[serde(rename = "witness")]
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
            replacement: None,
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

    pub fn note(code: Code, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Note,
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

    /// The help "did you mean `NAME`?", where `name` is to replace the whole primary span.
    pub fn with_suggestion(mut self, name: &str) -> Diagnostic {
        self.help = Some(format!("did you mean `{name}`?"));
        self.replacement = Some(name.to_string());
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

    pub fn is_warning(&self) -> bool {
        self.severity == Severity::Warning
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

    /// One finding for people (see `render_human`). A line of its snippet longer than
    /// `MAX_SNIPPET_LINE` is cut around the place the finding points at, with `…` where it is
    /// cut, and a carriage return inside a line is shown as `␍`; the place and the caret stay
    /// those of the whole line.
    pub fn human(&self, d: &Diagnostic) -> String {
        let source = *self.file.source();
        let len = source.len();
        match View::of(d, self.file.name(), source, &self.lines) {
            None => self.emit(&self.file, &to_codespan(d, |s| clamp_span(s, len))),
            Some(view) => self.emit(&view, &to_codespan(d, |s| view.map(s))),
        }
    }

    fn emit<'f>(
        &self,
        files: &'f impl codespan_reporting::files::Files<'f, FileId = ()>,
        cd: &cs::Diagnostic<()>,
    ) -> String {
        if self.color {
            let mut buf = term::termcolor::Buffer::ansi();
            match term::emit_to_write_style(&mut buf, &self.config, files, cd) {
                Ok(()) => String::from_utf8_lossy(buf.as_slice()).into_owned(),
                Err(_) => String::new(),
            }
        } else {
            term::emit_into_string(&self.config, files, cd).unwrap_or_default()
        }
    }

    /// The place of `span` in the file.
    fn place(&self, span: Span) -> json::Place {
        let source = *self.file.source();
        let at = |offset: u32| self.lines.line_col(source, offset as usize);
        let (line, column) = at(span.start);
        let (end_line, end_column) = at(span.end);
        json::Place {
            line: Some(line),
            column: Some(column),
            end_line: Some(end_line),
            end_column: Some(end_column),
        }
    }

    /// A finding's JSON record, at its place in the file.
    pub fn finding(&self, d: &Diagnostic) -> json::Finding {
        let source = *self.file.source();
        let labels = (d.secondary.iter())
            .map(|l| {
                let (line, column) = self.lines.line_col(source, l.span.start as usize);
                json::LabelAt {
                    line,
                    column,
                    message: l.message.clone(),
                }
            })
            .collect();
        json::Finding {
            file: self.file.name().to_string(),
            place: self.place(d.span),
            diagnostic: d.clone(),
            labels,
            notes: d.all_notes(),
        }
    }

    /// A search's JSON record, at its place in the file.
    pub fn search(&self, s: &Search) -> json::SearchAt {
        json::SearchAt {
            file: self.file.name().to_string(),
            place: self.place(s.span),
            search: s.clone(),
            message: s.to_string(),
        }
    }

    /// One finding for machines: its record as a line of JSON (see `render_json`).
    pub fn json(&self, d: &Diagnostic) -> String {
        json::line(&self.finding(d))
    }

    /// One search that is no finding, for machines (see `render_json_searches`).
    pub fn json_search(&self, s: &Search) -> String {
        json::line(&self.search(s))
    }
}

fn clamp_span(span: Span, len: usize) -> std::ops::Range<usize> {
    let start = (span.start as usize).min(len);
    let end = (span.end as usize).clamp(start, len);
    start..end
}

/// The finding for codespan-reporting, each span placed by `at` in the text it renders.
fn to_codespan(d: &Diagnostic, at: impl Fn(Span) -> std::ops::Range<usize>) -> cs::Diagnostic<()> {
    let severity = match d.severity {
        Severity::Error => cs::Severity::Error,
        Severity::Warning => cs::Severity::Warning,
        Severity::Note => cs::Severity::Note,
    };
    let mut primary = cs::Label::primary((), at(d.span));
    if let Some(l) = &d.label {
        primary = primary.with_message(l);
    }
    let mut labels = vec![primary];
    labels.extend(
        d.secondary
            .iter()
            .map(|l| cs::Label::secondary((), at(l.span)).with_message(&l.message)),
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

/// The longest line a snippet shows whole, bytes; a longer one is cut.
const MAX_SNIPPET_LINE: usize = 512;
/// What a cut line shows before the place the finding points at on it, bytes.
const CUT_BEFORE: usize = 80;
/// What a cut line shows in all, bytes.
const CUT_WIDTH: usize = 240;
/// The mark where a line is cut.
const CUT_MARK: &str = "…";
/// How a carriage return inside a line is shown (one column, where a CR would send the
/// terminal's cursor back to the start of the line).
const CR_SHOWN: &str = "␍";

/// One line of a [`View`]: the part of the source shown, and where it is in the view's text.
struct Shown {
    /// The line's index (from 0).
    line: usize,
    /// Where the line starts in the view's text.
    at: usize,
    /// Its length there, without the line end.
    len: usize,
    /// The bytes of the source shown.
    real: std::ops::Range<usize>,
    /// The length of the mark before them (0 where the line is not cut at its start).
    mark: usize,
}

/// The text codespan-reporting renders for a finding whose snippet has a line too long to show
/// whole or with a carriage return inside: the lines it shows, each cut to a window around the
/// place the finding points at there, marked where cut, with places and line numbers those of
/// the source.
struct View<'s> {
    name: &'s str,
    source: &'s str,
    lines: &'s LineIndex,
    text: String,
    shown: Vec<Shown>,
}

impl<'s> View<'s> {
    /// The view for `d`, or `None` when every line its snippet shows is shown whole as it is.
    fn of(
        d: &Diagnostic,
        name: &'s str,
        source: &'s str,
        lines: &'s LineIndex,
    ) -> Option<View<'s>> {
        let len = source.len();
        let spans: Vec<std::ops::Range<usize>> = std::iter::once(d.span)
            .chain(d.secondary.iter().map(|l| l.span))
            .map(|s| clamp_span(s, len))
            .collect();
        // The lines codespan-reporting shows (with its default context: three lines after the
        // start of a span over several lines, one before its end, and a single line between
        // two shown).
        let mut show = std::collections::BTreeSet::new();
        for s in &spans {
            let (a, b) = (lines.line_of(s.start), lines.line_of(s.end));
            show.insert(a);
            show.insert(b);
            show.extend((a + 1..b).filter(|&l| l - a <= 3 || b - l <= 1));
        }
        let listed: Vec<usize> = show.iter().copied().collect();
        for w in listed.windows(2) {
            if w[1] == w[0] + 2 {
                show.insert(w[0] + 1);
            }
        }
        let content = |l: usize| {
            let r = lines.content(source, l);
            (r.len() > MAX_SNIPPET_LINE || source[r.clone()].contains('\r')).then_some(r)
        };
        if !show.iter().any(|&l| content(l).is_some()) {
            return None;
        }
        let primary = spans[0].start;
        let mut view = View {
            name,
            source,
            lines,
            text: String::new(),
            shown: Vec::new(),
        };
        for l in show {
            let r = lines.content(source, l);
            let (start, end) = if r.len() <= MAX_SNIPPET_LINE {
                (r.start, r.end)
            } else {
                // Around the primary span's start where it is on this line, else the first
                // place a span starts or ends on it.
                let focus = if r.contains(&primary) || primary == r.end {
                    primary
                } else {
                    spans
                        .iter()
                        .flat_map(|s| [s.start, s.end])
                        .filter(|&o| r.start <= o && o <= r.end)
                        .min()
                        .unwrap_or(r.start)
                };
                let mut start = focus.saturating_sub(CUT_BEFORE).max(r.start);
                while !source.is_char_boundary(start) {
                    start -= 1;
                }
                let mut end = (start + CUT_WIDTH).min(r.end);
                while !source.is_char_boundary(end) {
                    end -= 1;
                }
                (start, end)
            };
            let at = view.text.len();
            let mark = if start > r.start { CUT_MARK.len() } else { 0 };
            if mark > 0 {
                view.text.push_str(CUT_MARK);
            }
            view.text
                .push_str(&source[start..end].replace('\r', CR_SHOWN));
            if end < r.end {
                view.text.push_str(CUT_MARK);
            }
            view.shown.push(Shown {
                line: l,
                at,
                len: view.text.len() - at,
                real: start..end,
                mark,
            });
            view.text.push('\n');
        }
        Some(view)
    }

    /// The line shown that holds the source's byte `offset`.
    fn shown_at(&self, offset: usize) -> &Shown {
        let line = self.lines.line_of(offset);
        let i = self.shown.partition_point(|s| s.line < line);
        &self.shown[i.min(self.shown.len() - 1)]
    }

    /// Where the source's byte `offset` is in the view's text (at the cut for one outside what
    /// its line shows).
    fn offset(&self, offset: usize) -> usize {
        let s = self.shown_at(offset);
        let o = offset.clamp(s.real.start, s.real.end);
        let crs = self.source[s.real.start..o].matches('\r').count();
        s.at + s.mark + (o - s.real.start) + crs * (CR_SHOWN.len() - 1)
    }

    /// A span of the source as a range of the view's text (the lines shown are in order, so
    /// the end is not before the start).
    fn map(&self, span: Span) -> std::ops::Range<usize> {
        let r = clamp_span(span, self.source.len());
        self.offset(r.start)..self.offset(r.end)
    }

    /// The source's byte offset of a byte of the view's text.
    fn real(&self, at: usize) -> usize {
        let i = self.shown.partition_point(|s| s.at <= at).saturating_sub(1);
        let s = &self.shown[i];
        let mut left = at.saturating_sub(s.at + s.mark);
        for (o, c) in self.source[s.real.clone()].char_indices() {
            let shown = if c == '\r' {
                CR_SHOWN.len()
            } else {
                c.len_utf8()
            };
            if left < shown {
                return s.real.start + o;
            }
            left -= shown;
        }
        s.real.end
    }
}

impl<'a> codespan_reporting::files::Files<'a> for View<'_> {
    type FileId = ();
    type Name = &'a str;
    type Source = &'a str;

    fn name(&'a self, (): ()) -> Result<&'a str, codespan_reporting::files::Error> {
        Ok(self.name)
    }

    fn source(&'a self, (): ()) -> Result<&'a str, codespan_reporting::files::Error> {
        Ok(&self.text)
    }

    fn line_index(&'a self, (): (), at: usize) -> Result<usize, codespan_reporting::files::Error> {
        let i = self.shown.partition_point(|s| s.at <= at).saturating_sub(1);
        Ok(self.shown[i].line)
    }

    fn line_range(
        &'a self,
        (): (),
        line: usize,
    ) -> Result<std::ops::Range<usize>, codespan_reporting::files::Error> {
        // A line not shown (inside a span over many lines) is never sliced.
        let i = self.shown.partition_point(|s| s.line < line);
        Ok(match self.shown.get(i).filter(|s| s.line == line) {
            Some(s) => s.at..s.at + s.len + 1,
            None => self.text.len()..self.text.len(),
        })
    }

    fn location(
        &'a self,
        (): (),
        at: usize,
    ) -> Result<codespan_reporting::files::Location, codespan_reporting::files::Error> {
        let (line_number, column_number) = self.lines.line_col(self.source, self.real(at));
        Ok(codespan_reporting::files::Location {
            line_number,
            column_number,
        })
    }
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

    /// The line (from 0) that holds byte `offset`.
    fn line_of(&self, offset: usize) -> usize {
        self.starts.partition_point(|&s| s <= offset) - 1
    }

    /// The bytes of line `line` (from 0) of `source`, without its line end (LF or CRLF).
    fn content(&self, source: &str, line: usize) -> std::ops::Range<usize> {
        let start = self.starts[line];
        let end = self.starts.get(line + 1).map_or(source.len(), |&n| n - 1);
        let end = if end > start && source.as_bytes()[end - 1] == b'\r' && end < source.len() {
            end - 1
        } else {
            end
        };
        start..end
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
