//! `syntax`: the `.ha` text to the tree of `ast`, through the pest grammar in `grammar/hexa.pest`.
//!
//! **Invariant:** only this module (and within it only `parser` and `build`) sees pest's `Pair`s.
//! Parsing never fails outright: `parse` returns the tree it could build together with every syntax
//! error it found, recovering at the next item after each one. Nesting is bounded before pest sees
//! the text (`MAX_BRACKET_DEPTH`) and while the tree is built (`MAX_EXPR_DEPTH`), so that no input
//! can overflow the stack of the parser, the builders or the later walkers.

pub mod ast;
mod build;
mod parser;

use crate::diag::{Code, Diagnostic};
use ast::Span;

/// The deepest nesting of `(`, `[` and `{` the parser accepts.
pub const MAX_BRACKET_DEPTH: usize = 48;
/// The deepest expression tree the parser builds (every operator and call counts one level).
pub const MAX_EXPR_DEPTH: u32 = 200;
/// After this many syntax errors the parser stops looking for more.
const MAX_SYNTAX_ERRORS: usize = 50;

/// Parses a whole file. Returns the tree (`None` when the file has no usable `automaton NAME`
/// header) and every syntax error found; the tree holds only the items that parsed.
pub fn parse(src: &str) -> (Option<ast::File>, Vec<Diagnostic>) {
    if let Some(diag) = check_bracket_depth(src) {
        return (None, vec![diag]);
    }
    parser::parse_file(src, MAX_SYNTAX_ERRORS)
}

/// Scans brackets outside comments and strings; reports the first one past `MAX_BRACKET_DEPTH`.
fn check_bracket_depth(src: &str) -> Option<Diagnostic> {
    let bytes = src.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                    if bytes[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                if depth > MAX_BRACKET_DEPTH {
                    return Some(
                        Diagnostic::error(
                            Code::Syntax,
                            Span::new(i, i + 1),
                            format!("brackets nest more than {MAX_BRACKET_DEPTH} levels deep"),
                        )
                        .with_label("this bracket is one level too deep")
                        .with_help("name a part of the expression with `let`"),
                    );
                }
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bracket_depth_ignores_comments_and_strings() {
        let deep = "(".repeat(MAX_BRACKET_DEPTH + 1);
        assert!(check_bracket_depth(&format!("// {deep}\nrequire 1 < 2, \"{deep}\"")).is_none());
        let d = check_bracket_depth(&format!("x = {deep}")).unwrap();
        assert_eq!(d.span.start as usize, 4 + MAX_BRACKET_DEPTH);
    }

    #[test]
    fn spans_do_not_take_trailing_blanks_or_comments() {
        let src = "automaton a\ninitial b   // start here\n\nb -> b when true\n";
        let (file, d) = parse(src);
        assert!(d.is_empty(), "{d:?}");
        let item = &file.unwrap().items[0];
        assert_eq!(&src[item.span().range()], "initial b");
    }
}
