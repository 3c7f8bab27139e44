//! What helps while writing: the signature of the call the cursor is in, the hints shown inline
//! (the type of each `let`, the parameter names of a built-in's arguments), and the regions an
//! editor can fold (a multi-line item, a run of comment lines).

use super::lex::Lex;
use super::{reference, Document};
use hexa_core::ops::Func;
use hexa_core::sema::DeclKind;
use hexa_syntax::ast::{self, Span};

/// The signature of the call at the cursor: its label (`rotate(v: vec2, a: real) -> vec2`),
/// each parameter's byte range in it, the one the cursor is at, and the reference's words.
#[derive(Debug, Clone, PartialEq)]
pub struct Signature {
    pub label: String,
    pub parameters: Vec<(usize, usize)>,
    pub active: usize,
    pub documentation: Option<String>,
}

/// A hint shown inline before `offset`: `label` (`: vec2` after a `let`'s name, `v:` before
/// an argument).
#[derive(Debug, Clone, PartialEq)]
pub struct Inlay {
    pub offset: usize,
    pub label: String,
    pub kind: InlayKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InlayKind {
    Type,
    Parameter,
}

/// A region an editor can fold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fold {
    pub span: Span,
    pub comment: bool,
}

/// The parameter names of a built-in function, from the reference's `rotate(v, a)`; `x1`, `x2`,
/// … where it has none.
fn parameter_names(f: Func) -> Vec<String> {
    let n = f.signature().0.len();
    let written = reference::function(f).map(|d| d.written);
    let names: Vec<String> = written
        .as_deref()
        .and_then(|w| w.split_once('('))
        .map(|(_, args)| args.trim_end_matches(')'))
        .map(|args| args.split(',').map(|a| a.trim().to_string()).collect())
        .unwrap_or_default();
    if names.len() == n && names.iter().all(|a| !a.is_empty()) {
        names
    } else {
        (1..=n).map(|i| format!("x{i}")).collect()
    }
}

impl Document {
    /// The signature of the innermost built-in call whose parentheses hold `offset`, and which
    /// argument the cursor is in (the commas before it at the call's own depth).
    pub fn signature_help(&self, offset: usize) -> Option<Signature> {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        // Whether byte `i` is in a comment or a string (the pieces are in order and apart).
        let in_text = |i: usize| {
            let k = self.pieces.partition_point(|p| p.end <= i);
            (self.pieces.get(k))
                .is_some_and(|p| matches!(p.lex, Lex::Comment | Lex::String) && p.start <= i)
        };
        let bytes = self.text.as_bytes();
        let (mut depth, mut commas) = (0usize, 0usize);
        let mut open = None;
        for i in (0..offset).rev() {
            if in_text(i) {
                continue;
            }
            match bytes[i] {
                b')' | b']' => depth += 1,
                b'[' if depth > 0 => depth -= 1,
                b'(' if depth > 0 => depth -= 1,
                b'(' => {
                    open = Some(i);
                    break;
                }
                b',' if depth == 0 => commas += 1,
                // A call does not reach past its item's braces.
                b'{' | b'}' | b'[' => return None,
                _ => {}
            }
        }
        let open = open?;
        let before = self.text[..open].trim_end();
        let name_start = before
            .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .map_or(0, |i| i + 1);
        let name = &before[name_start..];
        if self.names().contains_key(name) {
            return None;
        }
        let (params, end, documentation) = if let Some(f) = Func::from_name(name) {
            let (types, ret) = f.signature();
            let params: Vec<String> = (parameter_names(f).iter().zip(types))
                .map(|(n, t)| format!("{n}: {t}"))
                .collect();
            let doc = reference::function(f).map(|d| d.meaning);
            (params, format!(") -> {ret}"), doc)
        } else if name == "entry" {
            let doc = reference::builtin_name("entry");
            (vec!["x".to_string()], ")".to_string(), doc)
        } else {
            return None;
        };
        let mut text = format!("{name}(");
        let mut parameters = Vec::new();
        for (i, p) in params.iter().enumerate() {
            if i > 0 {
                text.push_str(", ");
            }
            parameters.push((text.len(), text.len() + p.len()));
            text.push_str(p);
        }
        text.push_str(&end);
        Some(Signature {
            label: text,
            active: commas.min(parameters.len().saturating_sub(1)),
            parameters,
            documentation,
        })
    }

    /// The hints within `range`: each `let`'s type after its name, as the model has it (none
    /// for a file that does not check), and the parameter names before the arguments of a
    /// built-in function that takes more than one (none before an argument that is that name).
    pub fn inlays(&self, range: Span) -> Vec<Inlay> {
        let mut out = Vec::new();
        let within = |o: usize| range.start as usize <= o && o <= range.end as usize;
        if let Some(tree) = &self.tree {
            for item in &tree.items {
                if let ast::Item::Let(l) = item {
                    let at = l.name.span.end as usize;
                    if !within(at) {
                        continue;
                    }
                    let item = self.declaring(l.name.span);
                    if let Some((ty, _)) = self.type_of(DeclKind::Let, &l.name.name, item) {
                        out.push(Inlay {
                            offset: at,
                            label: format!(": {ty}"),
                            kind: InlayKind::Type,
                        });
                    }
                }
            }
        }
        let names = self.names();
        for p in &self.pieces {
            let word = &self.text[p.start..p.end];
            let Some(f) = Func::from_name(word).filter(|_| p.lex == Lex::Word) else {
                continue;
            };
            if names.contains_key(word) || !self.text[p.end..].starts_with('(') {
                continue;
            }
            let params = parameter_names(f);
            if params.len() < 2 {
                continue;
            }
            for (i, start) in self.arguments(p.end).into_iter().enumerate() {
                let Some(name) = params.get(i) else { break };
                let arg = &self.text[start..];
                let same = arg.starts_with(name.as_str())
                    && !arg[name.len()..]
                        .starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_');
                if within(start) && !same {
                    out.push(Inlay {
                        offset: start,
                        label: format!("{name}:"),
                        kind: InlayKind::Parameter,
                    });
                }
            }
        }
        out.sort_by_key(|i| i.offset);
        out
    }

    /// Where each argument of the call whose `(` is at `open` starts (past blanks), to its `)`.
    fn arguments(&self, open: usize) -> Vec<usize> {
        let bytes = self.text.as_bytes();
        let skip = |mut i: usize| {
            while i < bytes.len() && bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            i
        };
        let mut out = vec![skip(open + 1)];
        let mut depth = 0usize;
        for (i, &b) in bytes.iter().enumerate().skip(open + 1) {
            match b {
                b'(' | b'[' => depth += 1,
                b')' | b']' if depth == 0 => {
                    if out.last() == Some(&i) {
                        out.pop();
                    }
                    return out;
                }
                b')' | b']' => depth -= 1,
                b',' if depth == 0 => out.push(skip(i + 1)),
                // A call does not reach past its item's braces.
                b'{' | b'}' => return Vec::new(),
                _ => {}
            }
        }
        // An unclosed call: no hints.
        Vec::new()
    }

    /// The regions to fold: every item of more than one line, and every run of two or more
    /// lines that hold only a comment.
    pub fn folds(&self) -> Vec<Fold> {
        let mut out = Vec::new();
        let line = |o: u32| self.position(o as usize).0;
        if let Some(tree) = &self.tree {
            for item in &tree.items {
                let span = item.span();
                if line(span.start) < line(span.end) {
                    out.push(Fold {
                        span,
                        comment: false,
                    });
                }
            }
        }
        let mut run: Option<(Span, u32)> = None;
        for p in self.pieces.iter().filter(|p| p.lex == Lex::Comment) {
            let start_line = self.lines.starts[self.position(p.start).0 as usize];
            let alone = self.text[start_line..p.start].trim().is_empty();
            let l = self.position(p.start).0;
            match &mut run {
                Some((span, last)) if alone && *last + 1 == l => {
                    span.end = p.end as u32;
                    *last = l;
                }
                _ => {
                    if let Some((span, _)) = run.take() {
                        if line(span.start) < line(span.end) {
                            out.push(Fold {
                                span,
                                comment: true,
                            });
                        }
                    }
                    run = alone.then(|| (Document::span(p), l));
                }
            }
        }
        if let Some((span, _)) = run {
            if line(span.start) < line(span.end) {
                out.push(Fold {
                    span,
                    comment: true,
                });
            }
        }
        out.sort_by_key(|f| f.span.start);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAV: &str = include_str!("../../automata/navigation.ha");

    #[test]
    fn the_signature_of_the_call_at_the_cursor_and_its_argument() {
        let doc = Document::new(NAV.to_string());
        let at = NAV.find("rotate(u_oa, -pi").unwrap();
        let s = doc.signature_help(at + "rotate(u_o".len()).unwrap();
        assert_eq!(s.label, "rotate(v: vec2, a: real) -> vec2");
        assert_eq!(s.active, 0);
        let (a, b) = s.parameters[1];
        assert_eq!(&s.label[a..b], "a: real");
        let s = doc.signature_help(at + "rotate(u_oa, -p".len()).unwrap();
        assert_eq!(s.active, 1);
        // Inside a nested call the inner one counts.
        let at = NAV.find("exp(-zeta").unwrap();
        let s = doc.signature_help(at + 6).unwrap();
        assert!(s.label.starts_with("exp("), "{}", s.label);
        assert!(doc.signature_help(NAV.find("param v0").unwrap()).is_none());
    }

    #[test]
    fn inlay_hints_give_the_types_of_lets_and_the_names_of_arguments() {
        let doc = Document::new(NAV.to_string());
        let all = doc.inlays(Span::new(0, NAV.len()));
        let after = |needle: &str| {
            let o = NAV.find(needle).unwrap() + needle.len();
            all.iter()
                .filter(|i| i.offset == o)
                .map(|i| i.label.as_str())
                .collect::<Vec<_>>()
        };
        assert_eq!(after("let e_ga"), [": vec2"]);
        assert_eq!(after("let clear_of_obstacle"), [": bool"]);
        assert_eq!(after("rotate("), ["v:"]);
        assert_eq!(after("rotate(u_oa, "), ["a:"]);
        assert!(after("norm(").is_empty(), "one argument: no name");
        // Only within the range asked for.
        let first = NAV.find("let e_ga").unwrap();
        let some = doc.inlays(Span::new(first, first + 10));
        assert_eq!(some.len(), 1, "{some:?}");
    }

    #[test]
    fn items_of_several_lines_and_comment_runs_fold() {
        let text = "// one\n// two\nautomaton a\nvar x: real = 0 // alone\nbehaviour b {\n  der x = 1\n}\ninitial b\n";
        let doc = Document::new(text.to_string());
        let folds = doc.folds();
        let shown: Vec<(&str, bool)> = folds
            .iter()
            .map(|f| (&text[f.span.range()], f.comment))
            .collect();
        assert_eq!(
            shown,
            [
                ("// one\n// two", true),
                ("behaviour b {\n  der x = 1\n}", false)
            ]
        );
    }
}
