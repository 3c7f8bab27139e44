//! What changes a document: the uses of a declared name (references, the highlights of the
//! name under the cursor, rename) and the quick fixes of a finding. The uses are the words that
//! `Document::meaning` resolves to one declaration, the same resolution that hover, go to
//! definition and highlighting use, so they cannot disagree.

use super::lex::{self, Lex};
use super::{kind_keyword, Document, Meaning, TYPES};
use hexa_core::ops::Func;
use hexa_core::sema::{DeclKind, BUILTIN_NAMES};
use hexa_diag::Code;
use hexa_syntax::ast::{self, Span};

/// How a use touches its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Where it is declared.
    Declaration,
    /// Set: `der x = ...`, `x := ...`, `u = ...` in a behaviour.
    Write,
    Read,
}

/// One use of a declared name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Use {
    pub span: Span,
    pub access: Access,
}

/// A declared name and every use of it, the declaration included, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Uses {
    pub name: String,
    pub kind: DeclKind,
    pub declaration: Span,
    pub uses: Vec<Use>,
}

/// Why a name cannot be renamed, or not to the name asked for.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenameError {
    #[error("no declared name here: a behaviour, guard, let, param, var, input or output is renamed where it is declared or used")]
    NoName,
    #[error("`{0}` is not a name: a name begins with a letter or `_` and goes on with letters, digits and `_`")]
    NotAName(String),
    #[error("`{0}` is a keyword of the language: pick another name")]
    Keyword(String),
    #[error("`{name}` is the built-in {what}: a declaration of that name would hide it in the whole file; pick another name")]
    BuiltIn { name: String, what: &'static str },
    #[error("`{name}` is already declared ({kind} `{name}`, line {line}): the two would clash; pick another name")]
    Clash {
        name: String,
        kind: &'static str,
        line: u32,
    },
    #[error("`{name}` is already written at line {line} (a name the file does not declare): after the rename it would mean the renamed one; pick another name")]
    Taken { name: String, line: u32 },
}

/// A quick fix: a title for the editor's menu, and the edits (byte spans of the document's text
/// and their new text), none overlapping.
#[derive(Debug, Clone, PartialEq)]
pub struct Fix {
    pub title: String,
    pub edits: Vec<(Span, String)>,
    /// The fix to apply when the editor applies "the" fix of a finding.
    pub preferred: bool,
}

impl Document {
    /// The index in `pieces` of the piece under the cursor at `offset` (`piece_at`'s).
    fn piece_index(&self, offset: usize) -> Option<usize> {
        let p = self.piece_at(offset)?;
        self.pieces.iter().position(|q| q.start == p.start)
    }

    /// The declared name under the cursor at `offset`, and every use of it.
    pub fn uses(&self, offset: usize) -> Option<Uses> {
        let names = self.names();
        let i = self.piece_index(offset)?;
        let Meaning::Declared(kind, declaration) = self.meaning(&self.pieces[i], &names)? else {
            return None;
        };
        let word = |p: &lex::Piece| &self.text[p.start..p.end];
        let uses = (self.pieces.iter().enumerate())
            .filter(|(_, p)| p.lex == Lex::Word)
            .filter(|(_, p)| self.meaning(p, &names) == Some(Meaning::Declared(kind, declaration)))
            .map(|(j, p)| {
                let span = Document::span(p);
                let next = self.pieces.get(j + 1).map(word);
                let before = j.checked_sub(1).map(|k| word(&self.pieces[k]));
                let access = if span == declaration {
                    Access::Declaration
                } else if matches!(next, Some(":=" | "=")) || before == Some("der") {
                    Access::Write
                } else {
                    Access::Read
                };
                Use { span, access }
            })
            .collect();
        Some(Uses {
            name: self.text[declaration.range()].to_string(),
            kind,
            declaration,
            uses,
        })
    }

    /// The span of the name a rename at `offset` would change (the word under the cursor).
    pub fn prepare_rename(&self, offset: usize) -> Result<Span, RenameError> {
        let i = self.piece_index(offset).ok_or(RenameError::NoName)?;
        self.uses(offset).ok_or(RenameError::NoName)?;
        Ok(Document::span(&self.pieces[i]))
    }

    /// The spans to replace by `new_name` to rename the name at `offset`: every use. Refused
    /// for a word that is no declared name, and for a new name that is not one, is a keyword,
    /// a type, a built-in or the start of a port's name, or is written anywhere in the file
    /// already (declared, or an unknown name that would come to mean the renamed one).
    pub fn rename(&self, offset: usize, new_name: &str) -> Result<Vec<Span>, RenameError> {
        let uses = self.uses(offset).ok_or(RenameError::NoName)?;
        if new_name == uses.name {
            return Ok(Vec::new());
        }
        let name = || new_name.to_string();
        let mut chars = new_name.chars();
        let first = chars.next();
        if !first.is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            || !chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            return Err(RenameError::NotAName(name()));
        }
        if hexa_syntax::KEYWORDS.contains(&new_name)
            || hexa_syntax::CONTEXTUAL_KEYWORDS.contains(&new_name)
        {
            return Err(RenameError::Keyword(name()));
        }
        let what = if Func::from_name(new_name).is_some() {
            Some("function")
        } else if BUILTIN_NAMES.contains(&new_name) {
            Some("name")
        } else if TYPES.iter().any(|t| t.to_string() == new_name) {
            Some("type")
        } else if lex::port_root(&self.ports, new_name) {
            Some("start of port names (`NAME.…` would read as a port)")
        } else {
            None
        };
        if let Some(what) = what {
            return Err(RenameError::BuiltIn { name: name(), what });
        }
        let line = |span: Span| self.position(span.start as usize).0 + 1;
        if let Some((kind, span)) = self.names().get(new_name) {
            return Err(RenameError::Clash {
                name: name(),
                kind: kind_keyword(*kind),
                line: line(*span),
            });
        }
        let written = (self.pieces.iter())
            .find(|p| p.lex == Lex::Word && &self.text[p.start..p.end] == new_name);
        if let Some(p) = written {
            return Err(RenameError::Taken {
                name: name(),
                line: line(Document::span(p)),
            });
        }
        Ok(uses.uses.into_iter().map(|u| u.span).collect())
    }

    /// The quick fixes of a finding with `code` at `span`: the suggested name of a "did you
    /// mean" (`replacement`, when the span is one word or port of the text), and for an
    /// `overlapping-edges` warning (on the guard of the edge that wins), `allow
    /// overlapping-edges` on a line of its own before that edge.
    pub fn fixes(&self, code: Code, span: Span, replacement: Option<&str>) -> Vec<Fix> {
        let mut out = Vec::new();
        let written = self.text.get(span.range()).unwrap_or("");
        let one_word = !written.is_empty()
            && written
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-'));
        if let Some(r) = replacement.filter(|r| one_word && *r != written) {
            out.push(Fix {
                title: format!("replace `{written}` with `{r}`"),
                edits: vec![(span, r.to_string())],
                preferred: true,
            });
        }
        if code == Code::OverlappingEdges {
            let edge = self
                .tree
                .iter()
                .flat_map(|t| &t.items)
                .find_map(|i| match i {
                    ast::Item::Edge(e) if e.guard.span == span => Some(e),
                    _ => None,
                });
            if let Some(e) = edge {
                let start = e.span.start as usize;
                let line_start = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
                let indent = &self.text[line_start..start];
                let indent = if indent.trim().is_empty() { indent } else { "" };
                let at = if indent.is_empty() { start } else { line_start };
                out.push(Fix {
                    title: "allow the overlap: `allow overlapping-edges` before the edge".into(),
                    edits: vec![(
                        Span::new(at, at),
                        format!("{indent}allow {}\n", Code::OverlappingEdges.as_str()),
                    )],
                    preferred: false,
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAV: &str = include_str!("../../automata/navigation.ha");

    fn renamed(doc: &Document, offset: usize, new: &str) -> String {
        let mut text = doc.text().to_string();
        let mut spans = doc.rename(offset, new).unwrap();
        spans.sort_by_key(|s| std::cmp::Reverse(s.start));
        for s in spans {
            text.replace_range(s.range(), new);
        }
        text
    }

    #[test]
    fn the_uses_of_a_name_are_its_declaration_and_every_word_that_means_it() {
        let doc = Document::new(NAV.to_string());
        let u = doc.uses(NAV.find("follow_cw ").unwrap()).unwrap();
        assert_eq!(u.kind, DeclKind::Behaviour);
        assert_eq!(u.uses[0].access, Access::Declaration);
        let whole_words = NAV
            .match_indices("follow_cw")
            .filter(|(i, _)| {
                let after = NAV.as_bytes()[i + "follow_cw".len()];
                !(after.is_ascii_alphanumeric() || after == b'_')
            })
            .filter(|(i, _)| {
                let line = &NAV[NAV[..*i].rfind('\n').map_or(0, |n| n + 1)..*i];
                !line.contains("//")
            })
            .count();
        assert_eq!(u.uses.len(), whole_words, "{u:?}");
        // A variable's writes: `x := ...` and `der x = ...`.
        let text = "automaton a\nvar x: real = 0\nbehaviour b { der x = -x }\ninitial b\nb -> b when x < 0 do x := 1\n";
        let doc = Document::new(text.to_string());
        let u = doc.uses(text.find("x <").unwrap()).unwrap();
        let access: Vec<Access> = u.uses.iter().map(|u| u.access).collect();
        use Access::*;
        assert_eq!(access, [Declaration, Write, Read, Read, Write]);
        assert!(doc.uses(text.find("behaviour").unwrap()).is_none());
    }

    #[test]
    fn a_rename_changes_every_use_and_the_file_checks_as_before() {
        let doc = Document::new(NAV.to_string());
        for (word, new) in [
            ("on_boundary", "at_boundary"),
            ("follow_cw", "cw_follow"),
            ("u_oa", "u_away"),
            ("settle", "settle_s"),
        ] {
            let at = NAV.find(&format!("{word} ")).unwrap();
            let spans = doc.rename(at, new).unwrap();
            let text = renamed(&doc, at, new);
            assert_eq!(text.matches(new).count(), spans.len(), "{word}");
            // What is left of the old name is in comments.
            let left = Document::new(text.clone());
            assert!(left.uses(text.find(new).unwrap()).is_some());
            let loaded = hexa_core::load(&text, &[], hexa_sim::ports::hexapod());
            assert!(
                !loaded.has_errors(),
                "{word} -> {new}: {:?}",
                loaded.diagnostics
            );
            assert_eq!(
                loaded.diagnostics.len(),
                hexa_core::load(NAV, &[], hexa_sim::ports::hexapod())
                    .diagnostics
                    .len()
            );
        }
        // The automaton's own name is no use of a behaviour of that name.
        let text = "automaton b\nvar x: real = 0\nbehaviour b { der x = 1 }\ninitial b\n";
        let doc = Document::new(text.to_string());
        let out = renamed(&doc, text.find("initial b").unwrap() + 8, "c");
        assert_eq!(out, text.replace("ur b", "ur c").replace("l b", "l c"));
    }

    #[test]
    fn a_rename_refuses_a_name_that_would_clash_or_is_the_languages() {
        let doc = Document::new(NAV.to_string());
        let at = NAV.find("e_ga").unwrap();
        let err = |new: &str| doc.rename(at, new).unwrap_err();
        assert_eq!(err("1x"), RenameError::NotAName("1x".into()));
        assert_eq!(err(""), RenameError::NotAName("".into()));
        assert_eq!(err("when"), RenameError::Keyword("when".into()));
        assert_eq!(err("allow"), RenameError::Keyword("allow".into()));
        for (new, what) in [("norm", "function"), ("pi", "name"), ("vec2", "type")] {
            assert!(
                matches!(err(new), RenameError::BuiltIn { what: w, .. } if w == what),
                "{new}"
            );
        }
        assert!(matches!(err("robot"), RenameError::BuiltIn { .. }));
        let clash = err("e_oa");
        assert_eq!(
            clash.to_string(),
            "`e_oa` is already declared (let `e_oa`, line 28): the two would clash; pick another name"
        );
        assert_eq!(doc.rename(at, "e_ga"), Ok(Vec::new()));
        assert_eq!(
            doc.prepare_rename(NAV.find("norm").unwrap()),
            Err(RenameError::NoName)
        );
        assert_eq!(
            doc.prepare_rename(at + 2).map(|s| &NAV[s.range()]),
            Ok("e_ga")
        );
        // An unknown name written in the file would come to mean the renamed one.
        let text = "automaton a\nvar x: real = 0\nbehaviour b { der x = y }\ninitial b\n";
        let doc = Document::new(text.to_string());
        assert_eq!(
            doc.rename(text.find("x:").unwrap(), "y"),
            Err(RenameError::Taken {
                name: "y".into(),
                line: 3
            })
        );
    }

    #[test]
    fn the_fixes_of_did_you_mean_and_of_overlapping_edges() {
        let text = "automaton a\nparam speed = 1\nvar x: real = 0\nbehaviour b { der x = sped }\ninitial b\n";
        let loaded = hexa_core::load(text, &[], hexa_sim::ports::hexapod());
        let d = loaded
            .diagnostics
            .iter()
            .find(|d| d.code == Code::UnknownName)
            .unwrap();
        let doc = Document::new(text.to_string());
        let fixes = doc.fixes(d.code, d.span, d.replacement.as_deref());
        assert_eq!(fixes.len(), 1, "{fixes:?}");
        assert_eq!(fixes[0].edits, [(d.span, "speed".to_string())]);
        assert_eq!(fixes[0].title, "replace `sped` with `speed`");
        // No replacement for a span that is not one word.
        assert!(doc.fixes(d.code, Span::new(0, 11), Some("x")).is_empty());

        let text = "automaton a\nvar x: real = 0\nbehaviour b { der x = 1 }\nbehaviour c { der x = 1 }\ninitial b\n  b -> c when x > 1\nb -> b when x > 2 do x := 0\n";
        let doc = Document::new(text.to_string());
        let guard = text.find("x > 1").unwrap();
        let fixes = doc.fixes(Code::OverlappingEdges, Span::new(guard, guard + 5), None);
        assert_eq!(fixes.len(), 1, "{fixes:?}");
        let (span, new) = &fixes[0].edits[0];
        let mut fixed = text.to_string();
        fixed.replace_range(span.range(), new);
        assert!(fixed.contains("initial b\n  allow overlapping-edges\n  b -> c when x > 1\n"));
        let loaded = hexa_core::load(&fixed, &[], hexa_sim::ports::hexapod());
        assert!(!loaded.has_errors(), "{:?}", loaded.diagnostics);
    }
}
