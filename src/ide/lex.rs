//! The editor's scanner: a `.ha` text as comments, strings, numbers, words, ports, fields and
//! operators, for highlighting and for what lies under the cursor. It reads any text, one that
//! does not parse too (the parser's tokens exist only for a file that parses), and classifies
//! nothing: `ide` resolves the words. The lexical rules are `docs/language.md`'s.

use hexa_core::ports::PortTable;

/// What a piece of the text is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lex {
    /// `// …` to the end of the line.
    Comment,
    /// `"…"`, on one line.
    String,
    Number,
    /// A name or a keyword.
    Word,
    /// A port as written, `robot.reference` (its first part one of the table's ports' own).
    Port,
    /// The name after a `.` that is not a port's: `v.x`.
    Field,
    /// An operator or other punctuation but brackets and commas.
    Operator,
}

/// A piece of the text: what it is, and its byte range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Piece {
    pub lex: Lex,
    pub start: usize,
    pub end: usize,
}

fn ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_'
}

fn ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Whether `word` is the first part of the name of some port of `ports` (the hexapod's:
/// `robot`, `sensor`, `scenario`).
pub fn port_root(ports: &PortTable, word: &str) -> bool {
    ports
        .iter()
        .any(|(_, p)| p.name.split('.').next() == Some(word))
}

/// The pieces of `src`, in order, the ports those of `ports`; blanks, brackets and commas are
/// left out.
pub fn scan(src: &str, ports: &PortTable) -> Vec<Piece> {
    let b = src.as_bytes();
    let at = |i: usize| src[i..].chars().next().unwrap_or('\0');
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = at(i);
        let start = i;
        let lex = if src[i..].starts_with("//") {
            i += src[i..].find('\n').unwrap_or(src.len() - i);
            Lex::Comment
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                i += if b[i] == b'\\' && i + 1 < b.len() && b[i + 1] != b'\n' {
                    2
                } else {
                    1
                };
            }
            if i < b.len() && b[i] == b'"' {
                i += 1;
            }
            Lex::String
        } else if c.is_ascii_digit() || (c == '.' && at(i + 1).is_ascii_digit()) {
            let digits = |i: &mut usize| {
                while *i < b.len() && (b[*i].is_ascii_digit() || b[*i] == b'_') {
                    *i += 1;
                }
            };
            digits(&mut i);
            if i < b.len() && b[i] == b'.' && at(i + 1).is_ascii_digit() {
                i += 1;
                digits(&mut i);
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    i = j;
                    digits(&mut i);
                }
            }
            Lex::Number
        } else if ident_start(c) {
            while i < b.len() && ident(at(i)) {
                i += 1;
            }
            if port_root(ports, &src[start..i]) && b.get(i) == Some(&b'.') && ident_start(at(i + 1))
            {
                // Every further `.name` is the port's too (`a.b.c`), as the grammar reads it.
                while b.get(i) == Some(&b'.') && ident_start(at(i + 1)) {
                    i += 1;
                    while i < b.len() && ident(at(i)) {
                        i += 1;
                    }
                }
                Lex::Port
            } else if out.last().is_some_and(|p: &Piece| {
                p.lex == Lex::Operator && p.end == start && &src[p.start..p.end] == "."
            }) {
                out.pop();
                Lex::Field
            } else {
                Lex::Word
            }
        } else if c.is_whitespace()
            || c == '\u{feff}'
            || matches!(c, '(' | ')' | '[' | ']' | '{' | '}' | ',')
        {
            i += c.len_utf8();
            continue;
        } else {
            let two = src.get(i..i + 2).unwrap_or("");
            i += if ["->", ":=", "==", "!=", "<=", ">="].contains(&two) {
                2
            } else {
                c.len_utf8()
            };
            Lex::Operator
        };
        out.push(Piece { lex, start, end: i });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pieces(src: &str) -> Vec<(Lex, &str)> {
        scan(src, hexa_sim::ports::hexapod())
            .into_iter()
            .map(|p| (p.lex, &src[p.start..p.end]))
            .collect()
    }

    #[test]
    fn the_scanner_reads_each_kind_of_piece() {
        use Lex::*;
        assert_eq!(
            pieces("input p: vec2 from robot.reference // X̃\nlet a = p.x * 1e-3 + .5 - 10_000"),
            [
                (Word, "input"),
                (Word, "p"),
                (Operator, ":"),
                (Word, "vec2"),
                (Word, "from"),
                (Port, "robot.reference"),
                (Comment, "// X̃"),
                (Word, "let"),
                (Word, "a"),
                (Operator, "="),
                (Word, "p"),
                (Field, "x"),
                (Operator, "*"),
                (Number, "1e-3"),
                (Operator, "+"),
                (Number, ".5"),
                (Operator, "-"),
                (Number, "10_000"),
            ]
        );
        assert_eq!(
            pieces("require a <= b, \"say \\\"so\\\"\"\na -> b when x := é"),
            [
                (Word, "require"),
                (Word, "a"),
                (Operator, "<="),
                (Word, "b"),
                (String, "\"say \\\"so\\\"\""),
                (Word, "a"),
                (Operator, "->"),
                (Word, "b"),
                (Word, "when"),
                (Word, "x"),
                (Operator, ":="),
                (Operator, "é"),
            ]
        );
        // An unterminated string ends at its line; the text need not parse.
        assert_eq!(pieces("\"open\nx"), [(String, "\"open"), (Word, "x")]);
    }
}
