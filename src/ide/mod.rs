//! `ide`: what an editor is told about one `.ha` document, without I/O and without the protocol:
//! the findings of `hexa check` (`diagnostics`), and, on a `Document`, hover text, the place a
//! name is declared, completions, the outline, highlighting and the formatted text. Positions
//! are byte offsets; `Document::position` and `Document::offset` translate them to lines and
//! UTF-16 columns (what the Language Server Protocol counts in). The CLI's `lsp` speaks the
//! protocol and runs the diagnostics off its message loop.
//!
//! A document that does not parse still answers: the scanner (`lex`) reads any text, names
//! resolve in the namespace of the items that parsed (`sema::namespace`, the checker's own), and
//! types and values come from the model only when the file is well-formed.

mod assist;
mod lex;
mod refactor;
mod reference;

pub use assist::{Fold, Inlay, InlayKind, Signature};
pub use refactor::{Access, Fix, RenameError, Use, Uses};

use hexa_core::ops::Func;
use hexa_core::ports::{Direction, Motion, PortDecl, PortId, PortTable};
use hexa_core::sema::model::{Model, Value};
use hexa_core::sema::{DeclKind, BUILTIN_NAMES};
use hexa_diag::Diagnostic;
use hexa_sim::config::{Config, Request};
use hexa_syntax::ast::{self, Span, Type};
use lex::Lex;
use std::collections::HashMap;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The findings of `hexa check FILE --time-budget TIME` on `text` (its own parameter values,
/// no scenario): the front end through `Config::resolve`, then the analysis step of a check
/// (as `hexa_check::extend_unless`) at the check's default budget, in rounds within `time_budget` (counted
/// from this call: the front end and compile are within it); with no time budget, those of
/// `hexa check --no-analysis`. Where another thread sets `cancel` (an edit made the text
/// stale), the analysis stops as at its deadline: what it returns then is of no use.
pub fn diagnostics(
    text: &str,
    time_budget: Option<Duration>,
    cancel: Option<&AtomicBool>,
) -> Vec<Diagnostic> {
    let mut last = Vec::new();
    diagnostics_as_decided(text, time_budget, cancel, &mut |_, found, _| {
        last = found.to_vec();
    });
    last
}

/// What [`diagnostics_as_decided`] reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The front end's findings: the analysis has not begun.
    FrontEnd,
    /// The front end's and the analysis's findings so far.
    Analysis,
    /// All of them: the analysis is over (or did not run, for a file with errors or without a
    /// time budget).
    Done,
}

/// The checked fix of a `chattering` finding (that of `hexa check --suggest`): the finding's
/// span, a title, and the edits of the hysteresis band.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    pub span: Span,
    pub title: String,
    pub edits: Vec<(Span, String)>,
}

/// What [`diagnostics_as_decided`] tells: how far it is, the findings so far, the bands.
pub type Report<'a> = dyn FnMut(Stage, &[Diagnostic], &[Band]) + 'a;

/// The findings of [`diagnostics`] as they are decided: `report` is told the front end's at
/// once, then, while the analysis runs, the front end's and the analysis's so far after each
/// of its analyses and rounds that changes them (in span order), and last all of them, with
/// the bands of `hexa check --suggest` for the chattering ones when they pass their check
/// (within a time budget of their own, `time_budget`). Where `cancel` is set the analysis
/// stops and nothing more is reported.
pub fn diagnostics_as_decided(
    text: &str,
    time_budget: Option<Duration>,
    cancel: Option<&AtomicBool>,
    report: &mut Report<'_>,
) {
    let started = Instant::now();
    let request = Request {
        automaton: text,
        ..Request::default()
    };
    let Ok(config) = Config::resolve(&request) else {
        let front = hexa_core::load(text, &[], hexa_sim::ports::hexapod()).diagnostics;
        report(Stage::FrontEnd, &front, &[]);
        report(Stage::Done, &front, &[]);
        return;
    };
    report(Stage::FrontEnd, &config.loaded.diagnostics, &[]);
    let loaded = &config.loaded;
    let model = loaded.model.as_ref().filter(|_| !loaded.has_errors());
    let (Some(time_budget), Some(model)) = (time_budget, model) else {
        report(Stage::Done, &config.loaded.diagnostics, &[]);
        return;
    };
    let options = hexa_check::Options {
        time_budget: Some(time_budget),
        started: Some(started),
        dt_s: config.dt.value,
        ..Default::default()
    };
    let cancelled = || cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
    let front = &config.loaded.diagnostics;
    let mut last: Option<Vec<Diagnostic>> = None;
    let merged = |found: &[Diagnostic]| {
        let mut all: Vec<Diagnostic> = front.iter().chain(found).cloned().collect();
        all.sort_by_key(|d| (d.span.start, d.span.end));
        all
    };
    let whole = hexa_check::analyse_as_decided(model, &options, cancel, &mut |found| {
        if cancelled() || found.is_empty() && last.is_none() {
            return;
        }
        let all = merged(found);
        if last.as_ref() != Some(&all) {
            report(Stage::Analysis, &all, &[]);
            last = Some(all);
        }
    });
    if cancelled() {
        return;
    }
    let mut bands = Vec::new();
    if !whole.suggestions.is_empty() {
        let own = hexa_check::Options {
            started: None,
            ..options
        };
        let checked = hexa_check::suggest::check(text, &whole.suggestions, &own, |patched| {
            let request = Request {
                automaton: patched,
                ..Request::default()
            };
            Config::resolve(&request).ok().map(|c| c.loaded)
        });
        if checked.verdict.is_ok() {
            bands = (checked.usable.iter())
                .map(|s| Band {
                    span: s.span,
                    title: format!("add a hysteresis band (checked): {}", s.describe()),
                    edits: (s.edits.iter()).map(|e| (e.span, e.text.clone())).collect(),
                })
                .collect();
        }
    }
    if !cancelled() {
        report(Stage::Done, &merged(&whole.diagnostics), &bands);
    }
}

/// Hover text: markdown, and the span it is about.
#[derive(Debug, Clone, PartialEq)]
pub struct Hover {
    pub span: Span,
    pub markdown: String,
}

/// What a completion offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompletionKind {
    Declared(DeclKind),
    Port,
    Function,
    BuiltinName,
    Keyword,
    Type,
}

/// One completion: the text to put in, what it is, a line of detail, and documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct Completion {
    pub label: String,
    pub kind: CompletionKind,
    pub detail: String,
    pub documentation: Option<String>,
}

/// What an outline entry is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SymbolKind {
    Declared(DeclKind),
    Edge,
}

/// An entry of the outline: the item's whole span, and the span of its name (for an edge,
/// `SOURCE -> TARGET`); a behaviour's children are the edges from it.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbol {
    pub name: String,
    pub kind: SymbolKind,
    pub detail: Option<String>,
    pub span: Span,
    pub name_span: Span,
    pub children: Vec<Symbol>,
}

/// What a highlighted piece of text is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Highlight {
    Keyword,
    Comment,
    String,
    Number,
    Operator,
    Type,
    Param,
    Input,
    Output,
    Var,
    Let,
    Guard,
    Behaviour,
    Port,
    Function,
    BuiltinName,
    Field,
}

impl Highlight {
    /// Every kind, in a fixed order (a protocol's legend indexes it).
    pub const ALL: [Highlight; 17] = [
        Highlight::Keyword,
        Highlight::Comment,
        Highlight::String,
        Highlight::Number,
        Highlight::Operator,
        Highlight::Type,
        Highlight::Param,
        Highlight::Input,
        Highlight::Output,
        Highlight::Var,
        Highlight::Let,
        Highlight::Guard,
        Highlight::Behaviour,
        Highlight::Port,
        Highlight::Function,
        Highlight::BuiltinName,
        Highlight::Field,
    ];

    fn of(kind: DeclKind) -> Highlight {
        match kind {
            DeclKind::Param => Highlight::Param,
            DeclKind::Input => Highlight::Input,
            DeclKind::Output => Highlight::Output,
            DeclKind::Var => Highlight::Var,
            DeclKind::Let => Highlight::Let,
            DeclKind::Guard => Highlight::Guard,
            DeclKind::Behaviour => Highlight::Behaviour,
        }
    }
}

/// A highlighted piece: its span (never more than one line), what it is, and whether it is the
/// declaration of its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Highlighted {
    pub span: Span,
    pub kind: Highlight,
    pub declaration: bool,
}

/// What a word of the text stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Meaning {
    Declared(DeclKind, Span),
    Port(PortId),
    Function(Func),
    BuiltinName(&'static str),
    Keyword,
    Type(Type),
    Field,
}

const TYPES: [Type; 3] = [Type::Real, Type::Vec2, Type::Bool];

/// Where a completion is asked for (`Document::place`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Place {
    /// The start of an item: its keyword, or an edge's source.
    Item,
    /// An edge's target, or `initial`'s.
    Behaviour,
    /// After `der`.
    Var,
    /// First in a behaviour's braces: an output, `der` or `invariant`.
    Body,
    Expression,
}

/// Where the lines of a text start, to turn byte offsets into lines and UTF-16 columns and
/// back.
#[derive(Debug, Clone)]
pub struct Lines {
    starts: Vec<usize>,
}

impl Lines {
    pub fn new(text: &str) -> Lines {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Lines { starts }
    }

    /// The line (from 0) and UTF-16 column of byte `offset` of `text` (the text `self` was made
    /// of); inside a character: its start; past the end: the end.
    pub fn position(&self, text: &str, offset: usize) -> (u32, u32) {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let col: usize = text[self.starts[line]..offset]
            .chars()
            .map(char::len_utf16)
            .sum();
        (line as u32, col as u32)
    }

    /// The byte offset in `text` of a line (from 0) and UTF-16 column; a column past the line's
    /// end (or inside a character) is the end of the line (the start of the character), a line
    /// past the last is the end of the text.
    pub fn offset(&self, text: &str, line: u32, column: u32) -> usize {
        let Some(&start) = self.starts.get(line as usize) else {
            return text.len();
        };
        let mut left = column as usize;
        for (i, c) in text[start..].char_indices() {
            if c == '\n' || c == '\r' || left < c.len_utf16() {
                return start + i;
            }
            left -= c.len_utf16();
        }
        text.len()
    }
}

/// One document: its text, the ports of the plant it is checked against, the tree of what
/// parsed, the model when it is well-formed, and the scanner's pieces.
#[derive(Debug, Clone)]
pub struct Document {
    text: String,
    ports: Arc<PortTable>,
    lines: Lines,
    tree: Option<ast::File>,
    model: Option<Model>,
    pieces: Vec<lex::Piece>,
}

impl Document {
    /// Reads `text` as a robot automaton: [`Document::with_ports`] of the hexapod's ports.
    pub fn new(text: String) -> Document {
        Document::with_ports(text, hexa_sim::ports::hexapod().clone())
    }

    /// Reads `text` against a plant's `ports`: the front end (`load`, without the analysis)
    /// and the scanner; hover and completion describe that table's ports.
    pub fn with_ports(text: String, ports: Arc<PortTable>) -> Document {
        let (tree, syntax) = hexa_syntax::parse(&text);
        let model = hexa_core::load_parsed(&text, tree.as_ref(), syntax, &[], &ports).model;
        let lines = Lines::new(&text);
        let pieces = lex::scan(&text, &ports);
        Document {
            text,
            ports,
            lines,
            tree,
            model,
            pieces,
        }
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    /// The line (from 0) and UTF-16 column of byte `offset` ([`Lines::position`]).
    pub fn position(&self, offset: usize) -> (u32, u32) {
        self.lines.position(&self.text, offset)
    }

    /// The byte offset of a line and UTF-16 column ([`Lines::offset`]).
    pub fn offset(&self, line: u32, column: u32) -> usize {
        self.lines.offset(&self.text, line, column)
    }

    /// The span of `piece`.
    fn span(piece: &lex::Piece) -> Span {
        Span::new(piece.start, piece.end)
    }

    /// The piece under the cursor at `offset`: the one it is in, else a word it ends.
    fn piece_at(&self, offset: usize) -> Option<&lex::Piece> {
        let i = self.pieces.partition_point(|p| p.end <= offset);
        let inside = self.pieces.get(i).filter(|p| p.start <= offset);
        let before = i
            .checked_sub(1)
            .and_then(|j| self.pieces.get(j))
            .filter(|p| p.end == offset && matches!(p.lex, Lex::Word | Lex::Port | Lex::Field));
        inside.or(before)
    }

    /// The namespace of the items that parsed.
    fn names(&self) -> HashMap<&str, (DeclKind, Span)> {
        self.tree
            .as_ref()
            .map(hexa_core::sema::namespace)
            .unwrap_or_default()
    }

    /// What the word `piece` stands for.
    fn meaning(
        &self,
        piece: &lex::Piece,
        names: &HashMap<&str, (DeclKind, Span)>,
    ) -> Option<Meaning> {
        let word = &self.text[piece.start..piece.end];
        match piece.lex {
            Lex::Port => return self.ports.id(word).map(Meaning::Port),
            Lex::Field => return Some(Meaning::Field),
            Lex::Word => {}
            _ => return None,
        }
        if hexa_syntax::KEYWORDS.contains(&word) {
            return Some(Meaning::Keyword);
        }
        // The automaton's own name names nothing the file declares.
        let i = self.pieces.partition_point(|p| p.start < piece.start);
        if i > 0 && &self.text[self.pieces[i - 1].start..self.pieces[i - 1].end] == "automaton" {
            return None;
        }
        // `allow` is a keyword where it stands before an edge's `allow CODE`: first on its line,
        // and not the source of an edge (`allow -> b`).
        if hexa_syntax::CONTEXTUAL_KEYWORDS.contains(&word) {
            let line_start = self.text[..piece.start].rfind('\n').map_or(0, |i| i + 1);
            let first = self.text[line_start..piece.start].trim().is_empty();
            let next = self.pieces.iter().find(|p| p.start >= piece.end);
            let arrow = next.is_some_and(|p| &self.text[p.start..p.end] == "->");
            if first && !arrow {
                return Some(Meaning::Keyword);
            }
        }
        if let Some(&(kind, span)) = names.get(word) {
            return Some(Meaning::Declared(kind, span));
        }
        if let Some(f) = Func::from_name(word) {
            return Some(Meaning::Function(f));
        }
        if let Some(n) = BUILTIN_NAMES.iter().find(|n| **n == word) {
            return Some(Meaning::BuiltinName(n));
        }
        TYPES
            .into_iter()
            .find(|t| t.to_string() == word)
            .map(Meaning::Type)
    }

    /// The item that declares the name at `name_span`.
    fn declaring(&self, name_span: Span) -> Option<&ast::Item> {
        self.tree.as_ref()?.items.iter().find(|item| {
            let name = match item {
                ast::Item::Param(x) => &x.name,
                ast::Item::Input(x) => &x.name,
                ast::Item::Output(x) => &x.name,
                ast::Item::Var(x) => &x.name,
                ast::Item::Let(x) => &x.name,
                ast::Item::Guard(x) => &x.name,
                ast::Item::Behaviour(x) => &x.name,
                _ => return false,
            };
            name.span == name_span
        })
    }

    /// Where the name at `offset` is declared.
    pub fn definition(&self, offset: usize) -> Option<Span> {
        let names = self.names();
        match self.meaning(self.piece_at(offset)?, &names)? {
            Meaning::Declared(_, span) => Some(span),
            _ => None,
        }
    }

    /// The comment that documents the item at `span`: the comment lines just above it (no blank
    /// line between), then the comment that ends its last line.
    fn doc_comment(&self, span: Span) -> Option<String> {
        let mut above = Vec::new();
        let start_line = self.position(span.start as usize).0 as usize;
        for line in (0..start_line).rev() {
            let end = self.lines.starts[line + 1] - 1;
            let text = self.text[self.lines.starts[line]..end].trim();
            match text.strip_prefix("//") {
                Some(c) => above.push(c.trim()),
                None => break,
            }
        }
        above.reverse();
        let end_line = self.position(span.end as usize).0 as usize;
        let line_end = self
            .lines
            .starts
            .get(end_line + 1)
            .map_or(self.text.len(), |s| s - 1);
        let after = self.text[span.end as usize..line_end.max(span.end as usize)].trim();
        if let Some(c) = after.strip_prefix("//") {
            above.push(c.trim());
        }
        let text = above.join(" ");
        (!text.is_empty()).then_some(text)
    }

    /// The type (and value, for a parameter) that the model gives a declared name; without a
    /// model, the type as written, if it is.
    fn type_of(
        &self,
        kind: DeclKind,
        name: &str,
        item: Option<&ast::Item>,
    ) -> Option<(Type, Option<Value>)> {
        if let Some(m) = &self.model {
            let found = match kind {
                DeclKind::Param => m
                    .params
                    .iter()
                    .find(|p| p.name == name)
                    .map(|p| (p.ty, Some(p.value))),
                DeclKind::Input => m
                    .inputs
                    .iter()
                    .find(|p| p.name == name)
                    .map(|p| (p.ty, None)),
                DeclKind::Output => m
                    .outputs
                    .iter()
                    .find(|p| p.name == name)
                    .map(|p| (p.ty, None)),
                DeclKind::Var => m.vars.iter().find(|p| p.name == name).map(|p| (p.ty, None)),
                DeclKind::Let => m
                    .lets
                    .iter()
                    .find(|p| p.name == name)
                    .map(|p| (p.value.ty, None)),
                DeclKind::Guard => m
                    .guards
                    .iter()
                    .find(|p| p.name == name)
                    .map(|p| (p.value.ty, None)),
                DeclKind::Behaviour => None,
            };
            if found.is_some() {
                return found;
            }
        }
        match item? {
            ast::Item::Param(x) => x.ty.map(|t| (t.ty, None)),
            ast::Item::Input(x) => Some((x.ty.ty, None)),
            ast::Item::Output(x) => Some((x.ty.ty, None)),
            ast::Item::Var(x) => Some((x.ty.ty, None)),
            ast::Item::Guard(_) => Some((Type::Bool, None)),
            _ => None,
        }
    }

    /// The hover text of what is at `offset`.
    pub fn hover(&self, offset: usize) -> Option<Hover> {
        let names = self.names();
        let piece = self.piece_at(offset)?;
        let word = &self.text[piece.start..piece.end];
        let markdown = match self.meaning(piece, &names)? {
            Meaning::Declared(kind, span) => self.hover_declared(kind, word, span),
            Meaning::Port(p) => port_text(self.ports.decl(p)),
            Meaning::Function(f) => function_text(f),
            Meaning::BuiltinName(n) => {
                let doc = reference::builtin_name(n).unwrap_or_default();
                format!("```ha\n{n}\n```\nbuilt-in name: {doc}")
            }
            Meaning::Keyword | Meaning::Type(_) | Meaning::Field => return None,
        };
        Some(Hover {
            span: Self::span(piece),
            markdown,
        })
    }

    fn hover_declared(&self, kind: DeclKind, name: &str, span: Span) -> String {
        let item = self.declaring(span);
        let what = match kind {
            DeclKind::Param => "parameter",
            DeclKind::Input => "input",
            DeclKind::Output => "output",
            DeclKind::Var => "variable",
            DeclKind::Let => "definition",
            DeclKind::Guard => "named guard",
            DeclKind::Behaviour => "behaviour",
        };
        let header = match item {
            Some(ast::Item::Behaviour(_)) | None => format!("{} {name}", kind_keyword(kind)),
            Some(item) => {
                let text = &self.text[item.span().range()];
                let lines: Vec<&str> = text.lines().take(12).collect();
                lines.join("\n")
            }
        };
        let mut out = format!("```ha\n{header}\n```\n{what}");
        if let Some((ty, value)) = self.type_of(kind, name, item) {
            out.push_str(&format!(": `{ty}`"));
            if let Some(v) = value {
                out.push_str(&format!(", value `{}`", show_value(v)));
            }
        }
        if let Some(doc) = item.and_then(|i| self.doc_comment(i.span())) {
            out.push_str(&format!("\n\n{doc}"));
        }
        let port = match item {
            Some(ast::Item::Input(x)) => self.ports.id(&x.port.path),
            Some(ast::Item::Output(x)) => self.ports.id(&x.port.path),
            _ => None,
        };
        if let Some(p) = port {
            out.push_str("\n\n---\n");
            out.push_str(&port_text(self.ports.decl(p)));
        }
        if let (Some(ast::Item::Behaviour(_)), Some(tree)) = (item, &self.tree) {
            out.push_str(&self.behaviour_edges(tree, name));
        }
        out
    }

    /// A behaviour's place in the automaton: whether it is initial, and the edges tried from it.
    fn behaviour_edges(&self, tree: &ast::File, name: &str) -> String {
        let mut out = String::new();
        for item in &tree.items {
            match item {
                ast::Item::Initial(x) if x.target.name == name => {
                    out.push_str("\n\nthe initial behaviour");
                }
                _ => {}
            }
        }
        let edges: Vec<String> = tree
            .items
            .iter()
            .filter_map(|item| match item {
                ast::Item::Edge(e) => {
                    let from = match &e.source {
                        ast::EdgeSource::Any(_) => e.target.name != name,
                        ast::EdgeSource::Named(s) => s.name == name,
                    };
                    let text = self.text[e.span.range()].lines().next().unwrap_or("");
                    from.then(|| {
                        format!(
                            "- `{}`",
                            text.split_whitespace().collect::<Vec<_>>().join(" ")
                        )
                    })
                }
                _ => None,
            })
            .collect();
        if !edges.is_empty() {
            out.push_str("\n\nedges tried from it, in order:\n");
            out.push_str(&edges.join("\n"));
        }
        out
    }

    /// The completions at `offset`, and the span of the text they replace (the name or port
    /// written so far). After `from` only input ports, after `to` only output ports, after a
    /// type's `:` only types; elsewhere names, functions, built-in names and keywords.
    pub fn completions(&self, offset: usize) -> (Span, Vec<Completion>) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let start = self.text[..offset]
            .char_indices()
            .rev()
            .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '.'))
            .map_or(0, |(i, c)| i + c.len_utf8());
        let replace = Span::new(start, offset);
        let in_text = self.pieces.iter().any(|p| {
            matches!(p.lex, Lex::Comment | Lex::String) && p.start < offset && offset <= p.end
        });
        if in_text {
            return (replace, Vec::new());
        }
        let before = self.text[..start].trim_end();
        let last_word = before
            .rsplit(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .next()
            .unwrap_or("");
        let ports = |dir: Option<Direction>| {
            self.ports
                .iter()
                .filter(move |(_, p)| dir.is_none_or(|d| p.direction == d))
                .map(|(_, p)| Completion {
                    label: p.name.clone(),
                    kind: CompletionKind::Port,
                    detail: format!("{}, {} ({})", p.ty, p.direction.as_str(), p.unit),
                    documentation: (!p.meaning.is_empty()).then(|| p.meaning.clone()),
                })
        };
        let types = || {
            TYPES.into_iter().map(|t| Completion {
                label: t.to_string(),
                kind: CompletionKind::Type,
                detail: "type".into(),
                documentation: None,
            })
        };
        let out: Vec<Completion> = if last_word == "from" && before.ends_with("from") {
            ports(Some(Direction::In)).collect()
        } else if last_word == "to" && before.ends_with("to") {
            ports(Some(Direction::Out)).collect()
        } else if self.text[start..offset].contains('.') {
            ports(None).collect()
        } else if before.ends_with(':') {
            types().collect()
        } else {
            let place = self.place(start, before, last_word);
            let names = self.names();
            let mut declared: Vec<(&str, DeclKind, Span)> =
                names.iter().map(|(n, (k, s))| (*n, *k, *s)).collect();
            declared.sort_by_key(|d| d.2);
            let fits = |kind: DeclKind| match place {
                Place::Item => kind == DeclKind::Behaviour,
                Place::Behaviour => kind == DeclKind::Behaviour,
                Place::Var => kind == DeclKind::Var,
                Place::Body => kind == DeclKind::Output,
                Place::Expression => kind != DeclKind::Behaviour,
            };
            let mut out: Vec<Completion> = declared
                .into_iter()
                .filter(|d| fits(d.1))
                .map(|(name, kind, span)| {
                    let item = self.declaring(span);
                    let detail = match self.type_of(kind, name, item) {
                        Some((ty, _)) => format!("{} {name}: {ty}", kind_keyword(kind)),
                        None => format!("{} {name}", kind_keyword(kind)),
                    };
                    Completion {
                        label: name.to_string(),
                        kind: CompletionKind::Declared(kind),
                        detail,
                        documentation: item.and_then(|i| self.doc_comment(i.span())),
                    }
                })
                .collect();
            let keywords: &[&str] = match place {
                Place::Item => &[
                    "automaton",
                    "param",
                    "require",
                    "input",
                    "output",
                    "var",
                    "let",
                    "guard",
                    "behaviour",
                    "initial",
                    "any",
                    "allow",
                ],
                Place::Body => &["der", "invariant"],
                Place::Behaviour | Place::Var => &[],
                Place::Expression => &[
                    "and", "or", "not", "if", "then", "else", "true", "false", "within", "when",
                    "do", "in",
                ],
            };
            if place == Place::Expression {
                out.extend(Func::ALL.iter().map(|&f| Completion {
                    label: f.name().to_string(),
                    kind: CompletionKind::Function,
                    detail: signature(f),
                    documentation: reference::function(f).map(|d| d.meaning),
                }));
                out.extend(BUILTIN_NAMES.iter().map(|n| Completion {
                    label: n.to_string(),
                    kind: CompletionKind::BuiltinName,
                    detail: "built-in name".into(),
                    documentation: reference::builtin_name(n),
                }));
            }
            out.extend(keywords.iter().map(|k| Completion {
                label: k.to_string(),
                kind: CompletionKind::Keyword,
                detail: "keyword".into(),
                documentation: None,
            }));
            if place == Place::Expression {
                out.extend(ports(None));
            }
            out
        };
        (replace, out)
    }

    /// What may be written at a word that starts at `start`, `before` the text before it
    /// (trimmed) and `last_word` its last word: a behaviour after `->` and `initial`, a
    /// variable after `der`, an expression after an operator or a keyword that an expression
    /// follows (or after an operand on the same line), an output or `der` first in a
    /// behaviour's braces, else an item.
    fn place(&self, start: usize, before: &str, last_word: &str) -> Place {
        let ends_word = |w: &str| last_word == w && before.ends_with(w);
        if before.ends_with("->") || ends_word("initial") {
            return Place::Behaviour;
        }
        if ends_word("der") {
            return Place::Var;
        }
        let operator = before.ends_with(|c: char| "=+-*/^<>(,[!:".contains(c));
        let opens = [
            "when",
            "and",
            "or",
            "not",
            "if",
            "then",
            "else",
            "within",
            "invariant",
            "require",
            "in",
            "do",
        ];
        if operator || opens.iter().any(|w| ends_word(w)) {
            return Place::Expression;
        }
        // The open braces before the word, outside comments and strings.
        let mut depth = 0i32;
        let mut at = 0;
        let texts = (self.pieces.iter())
            .filter(|p| matches!(p.lex, Lex::Comment | Lex::String) && p.start < start);
        for p in texts.chain(std::iter::once(&lex::Piece {
            lex: Lex::Comment,
            start,
            end: start,
        })) {
            for c in self.text[at..p.start].chars() {
                depth += i32::from(c == '{') - i32::from(c == '}');
            }
            at = p.end.min(start).max(at);
        }
        let line_start = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
        let first_on_line = self.text[line_start..start].trim().is_empty();
        if depth > 0 && (first_on_line || before.ends_with('{')) {
            return Place::Body;
        }
        if first_on_line {
            Place::Item
        } else {
            Place::Expression
        }
    }

    /// The outline: every declaration that parsed, in file order, each edge from a behaviour
    /// the file declares under that behaviour, and the other edges (`any -> ...`, or from a
    /// name that is no behaviour) where they are.
    pub fn symbols(&self) -> Vec<Symbol> {
        let flat = self.flat_symbols();
        let behaviour = |name: &str| {
            flat.iter()
                .position(|s| s.kind == SymbolKind::Declared(DeclKind::Behaviour) && s.name == name)
        };
        let source = |s: &Symbol| s.name.split(" -> ").next().unwrap_or("").to_string();
        let owners: Vec<Option<usize>> = (flat.iter())
            .map(|s| match s.kind {
                SymbolKind::Edge => behaviour(&source(s)),
                _ => None,
            })
            .collect();
        let mut out: Vec<Symbol> = Vec::new();
        let mut place: Vec<Option<usize>> = vec![None; flat.len()];
        for (i, s) in flat.iter().enumerate() {
            if owners[i].is_none() {
                place[i] = Some(out.len());
                out.push(s.clone());
            }
        }
        for (i, s) in flat.into_iter().enumerate() {
            if let Some(owner) = owners[i].and_then(|o| place[o]) {
                out[owner].children.push(s);
            }
        }
        out
    }

    /// Every declaration and edge that parsed, in file order.
    fn flat_symbols(&self) -> Vec<Symbol> {
        let Some(tree) = &self.tree else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for item in &tree.items {
            let (kind, name) = match item {
                ast::Item::Param(x) => (DeclKind::Param, &x.name),
                ast::Item::Input(x) => (DeclKind::Input, &x.name),
                ast::Item::Output(x) => (DeclKind::Output, &x.name),
                ast::Item::Var(x) => (DeclKind::Var, &x.name),
                ast::Item::Let(x) => (DeclKind::Let, &x.name),
                ast::Item::Guard(x) => (DeclKind::Guard, &x.name),
                ast::Item::Behaviour(x) => (DeclKind::Behaviour, &x.name),
                ast::Item::Edge(e) => {
                    let name_span = e.source.span().to(e.target.span);
                    out.push(Symbol {
                        name: self.text[name_span.range()]
                            .split_whitespace()
                            .collect::<Vec<_>>()
                            .join(" "),
                        kind: SymbolKind::Edge,
                        detail: Some(
                            self.text[e.guard.span.range()]
                                .split_whitespace()
                                .collect::<Vec<_>>()
                                .join(" "),
                        ),
                        span: e.span,
                        name_span,
                        children: Vec::new(),
                    });
                    continue;
                }
                ast::Item::Require(_) | ast::Item::Initial(_) => continue,
            };
            // A duplicate declaration enters no namespace; it is still in the outline.
            out.push(Symbol {
                name: name.name.clone(),
                kind: SymbolKind::Declared(kind),
                detail: self
                    .type_of(kind, &name.name, Some(item))
                    .map(|(t, _)| t.to_string()),
                span: item.span(),
                name_span: name.span,
                children: Vec::new(),
            });
        }
        out
    }

    /// The highlighting: every piece the scanner found that means something, in order.
    pub fn highlights(&self) -> Vec<Highlighted> {
        let names = self.names();
        self.pieces
            .iter()
            .filter_map(|p| {
                let plain = |kind| Some((kind, false));
                let (kind, declaration) = match p.lex {
                    Lex::Comment => plain(Highlight::Comment),
                    Lex::String => plain(Highlight::String),
                    Lex::Number => plain(Highlight::Number),
                    Lex::Operator => plain(Highlight::Operator),
                    Lex::Port | Lex::Field | Lex::Word => match self.meaning(p, &names)? {
                        Meaning::Declared(kind, span) => {
                            Some((Highlight::of(kind), span == Self::span(p)))
                        }
                        Meaning::Port(_) => plain(Highlight::Port),
                        Meaning::Function(_) => plain(Highlight::Function),
                        Meaning::BuiltinName(_) => plain(Highlight::BuiltinName),
                        Meaning::Keyword => plain(Highlight::Keyword),
                        Meaning::Type(_) => plain(Highlight::Type),
                        Meaning::Field => plain(Highlight::Field),
                    },
                }?;
                Some(Highlighted {
                    span: Self::span(p),
                    kind,
                    declaration,
                })
            })
            .collect()
    }

    /// The text in `hexa fmt`'s layout, when the file parses and the layout changes it; `None`
    /// for a file with syntax errors (no edit rather than a broken one) or already formatted.
    pub fn formatted(&self) -> Option<String> {
        hexa_syntax::format(&self.text)
            .ok()
            .filter(|f| *f != self.text)
    }
}

/// The keyword that declares a name of `kind`.
fn kind_keyword(kind: DeclKind) -> &'static str {
    match kind {
        DeclKind::Param => "param",
        DeclKind::Input => "input",
        DeclKind::Output => "output",
        DeclKind::Var => "var",
        DeclKind::Let => "let",
        DeclKind::Guard => "guard",
        DeclKind::Behaviour => "behaviour",
    }
}

fn show_value(v: Value) -> String {
    let r = hexa_exec::fmt_real;
    match v {
        Value::Real(x) => r(x),
        Value::Vec2([x, y]) => format!("[{}, {}]", r(x), r(y)),
        Value::Bool(b) => b.to_string(),
    }
}

/// `norm(vec2) -> real`, from the op table.
fn signature(f: Func) -> String {
    let (params, ret) = f.signature();
    let ps: Vec<String> = params.iter().map(|t| t.to_string()).collect();
    format!("{}({}) -> {ret}", f.name(), ps.join(", "))
}

/// A port as its plant declares it: name, type, direction, unit, meaning, and for an input how
/// the checker takes it to move along a flow.
fn port_text(p: &PortDecl) -> String {
    let mut out = format!(
        "port `{}`: {}, {}{}",
        p.name,
        p.ty,
        p.direction.as_str(),
        if p.unit.is_empty() {
            String::new()
        } else {
            format!(", {}", p.unit)
        },
    );
    if !p.meaning.is_empty() {
        out.push_str(&format!("\n\n{}", p.meaning));
    }
    if p.direction == Direction::In {
        out.push_str(&format!("\n\nalong a flow: {}", motion_text(p)));
    }
    out
}

/// How the checker takes an input of port `p` to move along a flow, in words.
fn motion_text(p: &PortDecl) -> String {
    match &p.motion {
        Motion::Held => "held".into(),
        Motion::Integral(of) => format!("the integral of `{of}`"),
        Motion::Undeclared => "not declared (every rate)".into(),
    }
}

fn function_text(f: Func) -> String {
    let mut out = format!("```ha\n{}\n```\nbuilt-in function", signature(f));
    if let Some(d) = reference::function(f) {
        out.push_str(&format!(
            ": `{}`: {} → {}: {}",
            d.written, d.arguments, d.result, d.meaning
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAV: &str = include_str!("../../automata/navigation.ha");

    fn at(doc: &Document, needle: &str, nth: usize) -> usize {
        doc.text()
            .match_indices(needle)
            .nth(nth)
            .unwrap_or_else(|| panic!("no {needle}"))
            .0
    }

    #[test]
    fn positions_count_utf16_columns_and_round_trip() {
        let doc = Document::new("// X̃ é 𝔸\nab\r\ncd".to_string());
        let a = doc.text().find("ab").unwrap();
        assert_eq!(doc.position(a), (1, 0));
        // `// X̃ é ` is 8 UTF-16 units (X̃ is two characters), 𝔸 two more.
        let sharp = doc.text().find('𝔸').unwrap();
        assert_eq!(doc.position(sharp), (0, 8));
        assert_eq!(doc.position(sharp + 4), (0, 10));
        assert_eq!(doc.position(sharp + 1), (0, 8), "inside a character");
        for off in [0, sharp, a, a + 1, doc.text().len()] {
            let (l, c) = doc.position(off);
            assert_eq!(doc.offset(l, c), off);
        }
        assert_eq!(doc.offset(1, 99), a + 2, "a column past the line's end");
        assert_eq!(doc.offset(9, 0), doc.text().len());
        assert_eq!(doc.position(usize::MAX), (2, 2));
    }

    #[test]
    fn hover_gives_a_parameters_value_and_unit_and_a_ports_meaning() {
        let doc = Document::new(NAV.to_string());
        let h = doc.hover(at(&doc, "v0 *", 0)).unwrap();
        assert!(h.markdown.contains("param v0     = 0.05"), "{}", h.markdown);
        assert!(
            h.markdown.contains("parameter: `real`, value `0.05`"),
            "{}",
            h.markdown
        );
        assert!(
            h.markdown.contains("critical velocity, m/s"),
            "{}",
            h.markdown
        );
        let h = doc.hover(at(&doc, "e_ga)", 0)).unwrap();
        assert!(h.markdown.contains("definition: `vec2`"), "{}", h.markdown);
        let h = doc.hover(at(&doc, "robot.reference ", 0) + 3).unwrap();
        assert!(
            h.markdown
                .starts_with("port `robot.reference`: vec2, in, m, global"),
            "{}",
            h.markdown
        );
        let h = doc.hover(at(&doc, "sensed", 0)).unwrap();
        assert!(
            h.markdown.contains("port `sensor.detected`: bool, in"),
            "{}",
            h.markdown
        );
        let h = doc.hover(at(&doc, "rotate(", 0)).unwrap();
        assert!(
            h.markdown.contains("rotate(vec2, real) -> vec2"),
            "{}",
            h.markdown
        );
        let h = doc.hover(at(&doc, "follow_cw ", 0)).unwrap();
        assert!(
            h.markdown.contains(
                "- `follow_cw -> goal_attraction when progress and clear_shot and dwell >= settle`"
            ),
            "{}",
            h.markdown
        );
        assert!(doc.hover(at(&doc, "behaviour", 0)).is_none(), "a keyword");
        assert!(doc.hover(at(&doc, "critical", 0)).is_none(), "a comment");
    }

    #[test]
    fn definitions_symbols_and_highlights_follow_the_namespace() {
        let doc = Document::new(NAV.to_string());
        let decl = at(&doc, "u_oa  =", 0);
        assert_eq!(
            doc.definition(at(&doc, "u_oa,", 0)),
            Some(Span::new(decl, decl + 4))
        );
        let cw = at(&doc, "behaviour follow_cw", 0) + 10;
        assert_eq!(
            doc.definition(at(&doc, "-> follow_cw", 0) + 3),
            Some(Span::new(cw, cw + 9))
        );
        assert_eq!(doc.definition(at(&doc, "norm", 0)), None);
        let symbols = doc.symbols();
        assert_eq!(
            symbols
                .iter()
                .filter(|s| s.kind == SymbolKind::Declared(DeclKind::Behaviour))
                .count(),
            5
        );
        let edge = symbols.iter().find(|s| s.kind == SymbolKind::Edge).unwrap();
        assert_eq!(
            edge.name, "any -> arrived",
            "an `any` edge stays at the top"
        );
        let cw = symbols.iter().find(|s| s.name == "follow_cw").unwrap();
        let from: Vec<&str> = cw.children.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            from,
            [
                "follow_cw -> goal_attraction",
                "follow_cw -> avoid_obstacle"
            ]
        );
        let hl = doc.highlights();
        let kinds = |word: &str| {
            hl.iter()
                .filter(|h| &doc.text()[h.span.range()] == word)
                .map(|h| (h.kind, h.declaration))
                .collect::<Vec<_>>()
        };
        assert_eq!(kinds("on_boundary")[0], (Highlight::Guard, true));
        assert_eq!(kinds("on_boundary")[1], (Highlight::Guard, false));
        assert_eq!(
            kinds("robot.reference_velocity"),
            [(Highlight::Port, false)]
        );
        assert!(kinds("dot")
            .iter()
            .all(|k| *k == (Highlight::Function, false)));
    }

    #[test]
    fn completions_follow_the_context() {
        let text =
            "automaton a\ninput p: vec2 from rob\noutput u: vec2 to \nvar x: \nlet k = p.x + no\n";
        let doc = Document::new(text.to_string());
        let labels = |off: usize| {
            doc.completions(off)
                .1
                .into_iter()
                .map(|c| c.label)
                .collect::<Vec<_>>()
        };
        let after_from = labels(text.find(" rob").unwrap() + 4);
        assert!(after_from.contains(&"robot.reference".to_string()));
        assert!(!after_from.contains(&"robot.reference_velocity".to_string()));
        assert_eq!(
            labels(text.find("to ").unwrap() + 3),
            ["robot.reference_velocity"]
        );
        assert_eq!(
            labels(text.find("x: ").unwrap() + 3),
            ["real", "vec2", "bool"]
        );
        let end = text.find("no\n").unwrap() + 2;
        let (span, items) = doc.completions(end);
        assert_eq!(&text[span.range()], "no");
        assert!(items
            .iter()
            .any(|c| c.label == "norm" && c.detail == "norm(vec2) -> real"));
        let text = "automaton a\ninput p: vec2 from robot.reference\nlet k = p.x + n\n";
        let doc = Document::new(text.to_string());
        let (_, items) = doc.completions(text.len() - 1);
        assert!(items
            .iter()
            .any(|c| c.label == "p" && c.detail == "input p: vec2"));
        assert!(doc
            .completions(text.find("automaton").unwrap())
            .1
            .iter()
            .any(|c| c.label == "behaviour"));
    }

    #[test]
    fn completions_offer_what_may_be_written_there() {
        let text = "automaton a\n\nvar x: real = 0\noutput u: vec2 to robot.reference_velocity\nbehaviour b { der x = x + n  u = [0, 0] }\nbehaviour c { der  }\ninitial \nb -> \n";
        let doc = Document::new(text.to_string());
        let labels = |needle: &str, skip: usize| {
            let (_, items) = doc.completions(text.find(needle).unwrap() + skip);
            items.into_iter().map(|c| c.label).collect::<Vec<_>>()
        };
        let expression = labels("x + n", 5);
        for want in ["norm", "x", "u", "pi", "and", "robot.reference"] {
            assert!(
                expression.contains(&want.to_string()),
                "{want}: {expression:?}"
            );
        }
        for not in ["param", "automaton", "b", "behaviour"] {
            assert!(
                !expression.contains(&not.to_string()),
                "{not}: {expression:?}"
            );
        }
        // `c` does not parse (`der` without its variable): not a behaviour the file declares.
        assert_eq!(labels("initial ", 8), ["b"]);
        assert_eq!(labels("b -> ", 5), ["b"]);
        assert_eq!(labels("der  }", 4), ["x"]);
        assert_eq!(labels("{ der x", 2), ["u", "der", "invariant"]);
        let item = labels("a\n\n", 2);
        for want in ["param", "behaviour", "b", "any"] {
            assert!(item.contains(&want.to_string()), "{want}: {item:?}");
        }
        assert!(!item.contains(&"norm".to_string()), "{item:?}");
    }

    #[test]
    fn a_file_with_a_syntax_error_still_answers() {
        let text = "automaton a\nparam k = 2 // gain\nvar x: real = 0\nbehaviour b { der x = -k * x }\ninitial b\nb -> b when x >\n";
        let doc = Document::new(text.to_string());
        assert!(
            doc.formatted().is_none(),
            "no edit for a file that does not parse"
        );
        let h = doc.hover(text.find("k * x").unwrap()).unwrap();
        assert!(h.markdown.contains("gain"), "{}", h.markdown);
        assert_eq!(
            doc.definition(text.find("x }").unwrap())
                .map(|s| &text[s.range()]),
            Some("x")
        );
        assert!(!doc.highlights().is_empty());
        let symbols = doc.symbols();
        let names: Vec<_> = symbols.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["k", "x", "b"]);
        assert_eq!(
            symbols[2].children[0].name, "b -> b",
            "an edge under its behaviour"
        );
        let d = diagnostics(text, Some(Duration::from_secs(1)), None);
        assert!(d.iter().any(|d| d.code == hexa_diag::Code::Syntax));
        // Any text at all, and any offset.
        for text in [
            "",
            "\u{feff}",
            "\"",
            "automaton",
            "é.é",
            "a.",
            "->",
            "robot.",
        ] {
            let doc = Document::new(text.to_string());
            for off in 0..=text.len() + 1 {
                doc.hover(off);
                doc.definition(off);
                doc.completions(off);
            }
            doc.highlights();
            doc.symbols();
        }
    }

    #[test]
    fn the_diagnostics_come_as_decided_and_end_as_the_checks() {
        let text = "automaton ball\nparam g = 9.81\nparam unused_k = 1\nvar h: real = 1\nvar v: real = 0\n\
                    behaviour fall { der h = v  der v = -g }\ninitial fall\n\
                    fall -> fall when h <= 0 and v < 0 do v := -0.8 * v\n\
                    fall -> fall when h <= 0 do v := 0\n";
        // Round 1 decides every finding here; the rounds after it, to the budget, none.
        let mut stages = Vec::new();
        let mut last = Vec::new();
        diagnostics_as_decided(text, Some(Duration::from_secs(10)), None, &mut |s, d, _| {
            stages.push(s);
            last = d.to_vec();
        });
        assert_eq!(stages[0], Stage::FrontEnd);
        assert_eq!(stages.last(), Some(&Stage::Done));
        assert!(
            stages.iter().filter(|s| **s == Stage::Analysis).count() >= 2,
            "{stages:?}"
        );
        // The end is `hexa check`'s: the front end, then the analysis step.
        let mut loaded = hexa_core::load(text, &[], hexa_sim::ports::hexapod());
        let options = hexa_check::Options {
            time_budget: Some(Duration::from_secs(10)),
            ..Default::default()
        };
        hexa_check::extend(&mut loaded, &options);
        let codes = |d: &[Diagnostic]| d.iter().map(|d| (d.code, d.span)).collect::<Vec<_>>();
        assert_eq!(codes(&last), codes(&loaded.diagnostics));
        // A cancelled analysis reports the front end's, and nothing after.
        let cancel = AtomicBool::new(true);
        let mut stages = Vec::new();
        diagnostics_as_decided(
            text,
            Some(Duration::from_secs(10)),
            Some(&cancel),
            &mut |s, _, _| stages.push(s),
        );
        assert_eq!(stages, [Stage::FrontEnd]);
    }

    #[test]
    fn the_diagnostics_are_the_checks() {
        let text = "automaton a\nvar x: real = true\nbehaviour b { der x = 1 }\ninitial b\n";
        let d = diagnostics(text, Some(Duration::from_secs(1)), None);
        let codes: Vec<_> = d.iter().map(|d| d.code).collect();
        assert_eq!(codes, [hexa_diag::Code::Type]);
        assert_eq!(&text[d[0].span.range()], "true");
    }
}
