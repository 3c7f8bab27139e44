//! `syntax`: the `.ha` text to the tree of `ast`, through the pest grammar in `grammar/hexa.pest`.
//!
//! **Invariant:** only this module (and within it only `parser` and `build`) sees pest's `Pair`s.
//! Parsing never fails outright: `parse` returns the tree it could build together with every syntax
//! error it found, recovering at the next item after each one. Nesting is bounded before pest sees
//! the text (`MAX_BRACKET_DEPTH`) and while the tree is built (`MAX_EXPR_DEPTH`), so that no input
//! can overflow the stack of the parser, the builders or the later walkers over one expression
//! (walks through `let`s and guards, whose chains have no bound, keep their own stacks).

pub mod ast;
mod build;
mod fmt;
mod parser;

pub use fmt::format;
pub use parser::{CONTEXTUAL_KEYWORDS, KEYWORDS};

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
    if let Some(diag) = check_line_ends(src).or_else(|| check_bracket_depth(src)) {
        return (None, vec![diag]);
    }
    parser::parse_file(src, MAX_SYNTAX_ERRORS)
}

/// Reports the first carriage return that is not part of a CRLF line end. Lines end with LF or
/// CRLF; a CR alone (the line end of old Mac files) would be a blank to the grammar but no line
/// end to a `//` comment, which would then run on to the end of the file.
fn check_line_ends(src: &str) -> Option<Diagnostic> {
    let bytes = src.as_bytes();
    let at = (0..bytes.len()).find(|&i| bytes[i] == b'\r' && bytes.get(i + 1) != Some(&b'\n'))?;
    Some(
        Diagnostic::error(
            Code::Syntax,
            Span::new(at, at + 1),
            "a carriage return (CR) without a line feed: `.ha` lines end with LF or CRLF",
        )
        .with_label("this CR ends no line")
        .with_help("convert the file's line ends to LF, e.g. `tr '\\r' '\\n' < OLD > NEW` for one whose lines end with CR alone"),
    )
}

/// Scans brackets and `if`s outside comments and strings; reports the first one past
/// `MAX_BRACKET_DEPTH`. An `if` nests pest's rules as a bracket does, until its expression ends:
/// at the close of the bracket around it, at a `,` beside it, or at a line that starts an item
/// or a behaviour line (which no expression continues into). An `if` right after `else` is a
/// link of a chain, which the grammar repeats without nesting.
fn check_bracket_depth(src: &str) -> Option<Diagnostic> {
    let bytes = src.as_bytes();
    let mut depth = 0usize;
    // The bracket depth at which each open `if` stands.
    let mut ifs: Vec<usize> = Vec::new();
    let mut last_word: &str = "";
    let too_deep = |i: usize, len: usize, what: &str| {
        Diagnostic::error(
            Code::Syntax,
            Span::new(i, i + len),
            format!("brackets and `if`s nest more than {MAX_BRACKET_DEPTH} levels deep"),
        )
        .with_label(format!("this {what} is one level too deep"))
        .with_help("name a part of the expression with `let`")
    };
    let ident = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let mut i = 0;
    while i < bytes.len() {
        if !ident(bytes[i]) && !bytes[i].is_ascii_whitespace() {
            // `else (if …)` nests: only `else if` is a link of a chain.
            last_word = "";
        }
        match bytes[i] {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'\n' if ends_expressions(&src[i + 1..]) => ifs.clear(),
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
                if depth + ifs.len() > MAX_BRACKET_DEPTH {
                    return Some(too_deep(i, 1, "bracket"));
                }
            }
            b')' | b']' | b'}' => {
                depth = depth.saturating_sub(1);
                while ifs.last().is_some_and(|&d| d > depth) {
                    ifs.pop();
                }
            }
            b',' => {
                while ifs.last() == Some(&depth) {
                    ifs.pop();
                }
            }
            b if ident(b) && (i == 0 || !ident(bytes[i - 1])) => {
                let end = bytes[i..]
                    .iter()
                    .position(|&b| !ident(b))
                    .map_or(bytes.len(), |n| i + n);
                let word = &src[i..end];
                if word == "if" && last_word != "else" {
                    ifs.push(depth);
                    if depth + ifs.len() > MAX_BRACKET_DEPTH {
                        return Some(too_deep(i, 2, "`if`"));
                    }
                }
                last_word = word;
                i = end;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    None
}

/// Whether a line that starts so ends any expression before it: it starts an item
/// (`parser::starts_item`), a behaviour line (`der`, `invariant`, `NAME =`) or closes a brace.
fn ends_expressions(line: &str) -> bool {
    if parser::starts_item(line) {
        return true;
    }
    let line = line.trim_start_matches([' ', '\t']);
    let word_end = line
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(line.len());
    let (word, rest) = line.split_at(word_end);
    let rest = rest.trim_start();
    line.starts_with('}')
        || word == "der"
        || word == "invariant"
        || (!word.is_empty() && rest.starts_with('=') && !rest.starts_with("=="))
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
    fn an_if_nests_until_its_expression_ends() {
        let n = MAX_BRACKET_DEPTH;
        // Nested in conditions and branches: each `if` a level.
        let nested = |k| format!("let a = {}1{}", "if c then ".repeat(k), " else 2".repeat(k));
        assert!(check_bracket_depth(&nested(n)).is_none());
        let d = check_bracket_depth(&nested(n + 1)).expect("one level too deep");
        assert_eq!(d.span.start as usize, 8 + 10 * n);
        // Brackets and `if`s add up; `else (if …)` nests.
        let mixed = format!(
            "let a = {}{}1",
            "(".repeat(n / 2),
            "if c then 1 else (".repeat(n)
        );
        assert!(check_bracket_depth(&mixed).is_some());
        // A chain of `else if` does not nest; nor do `if`s that ended: at a `,`, at the close
        // of their bracket, at the next item or behaviour line.
        let chain = format!("let a = {}3", "if c then 1 else ".repeat(10 * n));
        assert!(check_bracket_depth(&chain).is_none());
        let ended = [
            format!("let a = [{}]", "if c then 1 else 2, ".repeat(n + 1)),
            format!("let a = {}", "(if c then 1 else 2) + ".repeat(n + 1)),
            "let a = if c then 1 else 2\n".repeat(n + 1),
            format!(
                "behaviour b {{\n{}}}",
                "  der x = if c then 1 else 2\n".repeat(n + 1)
            ),
            format!(
                "behaviour b {{\n{}}}",
                "  o = if c then 1 else 2\n".repeat(n + 1)
            ),
        ];
        for src in ended {
            assert!(check_bracket_depth(&src).is_none(), "{src}");
        }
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
