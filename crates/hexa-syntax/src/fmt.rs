//! `hexa fmt`'s layout: a file's tokens, in their order, re-spaced in the canonical style of
//! `docs/language.md` ("Layout"), with every comment kept where it was.
//!
//! The formatter works on pest's token stream, not on the tree: it changes only the blanks between
//! tokens, so the result parses to the same tree by construction. Line breaks are the author's
//! (a break inside an item stays, with a continuation indent), items each start a line, runs of
//! blank lines shrink to one, and consecutive one-line items of one kind align their columns.

use super::grammar::{HexaParser, Rule};
use hexa_diag::{Code, Diagnostic};
use pest::Parser;

/// The indentation of one level: a behaviour's body, a continued line.
const INDENT: &str = "    ";

/// The canonical layout of `src`, or the syntax errors that stop it (the file is then left as it
/// is). A formatted file parses to the same tree as `src`, and formatting it again changes nothing.
pub fn format(src: &str) -> Result<String, Vec<Diagnostic>> {
    let (file, diags) = super::parse(src);
    if file.is_none() || !diags.is_empty() {
        return Err(diags);
    }
    let tokens = tokens(src).map_err(|d| vec![*d])?;
    let mut layout = Layout::default();
    let mut prev: Option<&Token> = None;
    let mut prev_end = 0;
    for t in &tokens {
        layout
            .gap(&src[prev_end..t.start], prev, Some(t))
            .map_err(|d| vec![*d])?;
        layout.token(t, &src[t.start..t.end], prev);
        prev_end = t.end;
        prev = Some(t);
    }
    layout
        .gap(&src[prev_end..], prev, None)
        .map_err(|d| vec![*d])?;
    Ok(layout.render())
}

/// One token: a leaf of pest's tree, with what the layout needs of its place.
#[derive(Debug)]
struct Token {
    rule: Rule,
    start: usize,
    end: usize,
    /// The item it belongs to (the header is item 0) and that item's rule.
    item: usize,
    kind: Rule,
    /// It begins its item, or a line of a behaviour's body.
    starts_item: bool,
    starts_line: bool,
    /// Open braces before it (a `}` counts its own).
    depth: usize,
}

/// Rules whose pairs are single tokens although pest shows their parts.
fn is_token(rule: Rule) -> bool {
    matches!(rule, Rule::field | Rule::string | Rule::port)
}

/// The tokens of a file that parses: the header's, then each item's.
fn tokens(src: &str) -> Result<Vec<Token>, Box<Diagnostic>> {
    let internal = |at: usize| {
        Box::new(
            Diagnostic::error(
                Code::Syntax,
                super::ast::Span::new(at, at),
                "the formatter could not read this file, although it parses",
            )
            .with_help("please report it with the file"),
        )
    };
    let mut out = Vec::new();
    let mut depth = 0;
    let header = HexaParser::parse(Rule::header, src)
        .map_err(|_| internal(0))?
        .next()
        .ok_or_else(|| internal(0))?;
    let mut pos = header.as_span().end();
    push_item(header, 0, 0, &mut depth, &mut out);
    let mut item = 1;
    while pos + super::parser::first_token(&src[pos..]) < src.len() {
        let one = HexaParser::parse(Rule::one_item, &src[pos..])
            .map_err(|_| internal(pos))?
            .next()
            .ok_or_else(|| internal(pos))?;
        let end = one.as_span().end();
        let pair = one.into_inner().next().ok_or_else(|| internal(pos))?;
        push_item(pair, pos, item, &mut depth, &mut out);
        item += 1;
        pos += end;
    }
    Ok(out)
}

/// Pushes the tokens of `pair`, an item (or the header) at `base` in the file, onto `out`; `depth`
/// counts the open braces.
fn push_item(
    pair: pest::iterators::Pair<Rule>,
    base: usize,
    item: usize,
    depth: &mut usize,
    out: &mut Vec<Token>,
) {
    let kind = pair.as_rule();
    let mut end = 0;
    let mut starts_line = false;
    let mut first = true;
    for p in pair.into_inner().flatten() {
        let span = p.as_span();
        let rule = p.as_rule();
        if matches!(rule, Rule::der_line | Rule::invariant_line | Rule::set_line) {
            starts_line = true;
        }
        if span.start() < end || (!is_token(rule) && p.clone().into_inner().next().is_some()) {
            continue;
        }
        end = span.end();
        if rule == Rule::lbrace {
            *depth += 1;
        }
        out.push(Token {
            rule,
            start: base + span.start(),
            end: base + span.end(),
            item,
            kind,
            starts_item: first,
            starts_line,
            depth: *depth,
        });
        if rule == Rule::rbrace {
            *depth -= 1;
        }
        first = false;
        starts_line = false;
    }
}

/// Which tokens of an item of `kind` start an aligned column.
fn is_stop(kind: Rule, rule: Rule) -> bool {
    match kind {
        Rule::param_item | Rule::let_item | Rule::guard_item => rule == Rule::equals,
        Rule::input_item | Rule::output_item | Rule::var_item => rule == Rule::type_name,
        Rule::behaviour_item => rule == Rule::lbrace,
        Rule::edge_item => matches!(rule, Rule::arrow | Rule::kw_when),
        _ => false,
    }
}

/// Whether `a` and `b`, on one line, are written with a blank between them.
fn spaced(a: Rule, b: Rule) -> bool {
    let tight_after = matches!(a, Rule::lparen | Rule::lbracket | Rule::neg | Rule::pow_op);
    let tight_before = matches!(
        b,
        Rule::rparen | Rule::rbracket | Rule::comma | Rule::field | Rule::colon | Rule::pow_op
    );
    // A call's name and its `(`: the only place a name meets a `(`.
    let call = a == Rule::ident && b == Rule::lparen;
    !(tight_after || tight_before || call)
}

#[derive(Debug, Default)]
struct Line {
    /// Levels of indentation.
    indent: usize,
    code: String,
    comment: Option<String>,
    blank_before: bool,
    /// The item this line begins, when the line begins one.
    item: Option<(usize, Rule)>,
    /// Where the item's aligned columns begin in `code`.
    stops: Vec<usize>,
}

#[derive(Debug, Default)]
struct Layout {
    lines: Vec<Line>,
    current: Line,
    /// Lines each item spans, by item.
    spans: Vec<usize>,
    /// For each open brace, the number of lines ended before it.
    braces: Vec<usize>,
}

impl Layout {
    fn end_line(&mut self) {
        if !self.current.code.is_empty() || self.current.comment.is_some() {
            let line = std::mem::take(&mut self.current);
            self.lines.push(line);
        }
    }

    /// The indentation of a line that begins with `t`.
    fn indent(t: &Token) -> usize {
        if t.rule == Rule::rbrace {
            t.depth - 1
        } else if t.starts_item || t.starts_line {
            t.depth
        } else {
            t.depth + 1
        }
    }

    fn start_line(&mut self, indent: usize, blank: bool) {
        self.end_line();
        self.current.indent = indent;
        self.current.blank_before = blank && !self.lines.is_empty();
    }

    /// The blanks and comments between `prev` and `next` (`None` at the ends of the file).
    fn gap(
        &mut self,
        gap: &str,
        prev: Option<&Token>,
        next: Option<&Token>,
    ) -> Result<(), Box<Diagnostic>> {
        let comment_indent = next.map_or(0, |t| {
            if t.rule == Rule::rbrace {
                t.depth
            } else {
                Self::indent(t)
            }
        });
        let mut newlines = 0;
        let mut rest = gap;
        let mut broke = false;
        loop {
            let blank = rest
                .find(|c: char| !c.is_whitespace() && c != '\u{feff}')
                .unwrap_or(rest.len());
            newlines += rest[..blank].matches('\n').count();
            rest = &rest[blank..];
            if rest.is_empty() {
                break;
            }
            if !rest.starts_with("//") {
                let at = prev.map_or(0, |t| t.end) + gap.len() - rest.len();
                return Err(Box::new(
                    Diagnostic::error(
                        Code::Syntax,
                        super::ast::Span::new(at, at + 1),
                        "the formatter found text outside its tokens",
                    )
                    .with_help("please report it with the file"),
                ));
            }
            let len = rest.find('\n').unwrap_or(rest.len());
            let text = rest[..len].trim_end().to_string();
            rest = &rest[len..];
            if newlines == 0 && !self.current.code.is_empty() {
                self.current.comment = Some(text);
            } else {
                self.start_line(comment_indent, newlines >= 2);
                self.current.comment = Some(text);
            }
            self.end_line();
            broke = true;
            newlines = 0;
        }
        let Some(t) = next else {
            self.end_line();
            return Ok(());
        };
        // A body that spans lines closes on a line of its own.
        let close = t.rule == Rule::rbrace && self.braces.last() != Some(&self.lines.len());
        if prev.is_none() || t.starts_item || newlines > 0 || broke || close {
            self.start_line(Self::indent(t), newlines >= 2);
        }
        Ok(())
    }

    fn token(&mut self, t: &Token, text: &str, prev: Option<&Token>) {
        if self.spans.len() <= t.item {
            self.spans.resize(t.item + 1, 0);
        }
        if self.current.code.is_empty() {
            self.spans[t.item] += 1;
            if t.starts_item {
                self.current.item = Some((t.item, t.kind));
            }
        } else if t.starts_line && prev.is_some_and(|p| p.rule != Rule::lbrace) {
            // Lines of a body written on one line: two spaces between them.
            self.current.code.push_str("  ");
        } else if prev.is_some_and(|p| spaced(p.rule, t.rule)) {
            self.current.code.push(' ');
        }
        if is_stop(t.kind, t.rule) && self.current.item.is_some_and(|(i, _)| i == t.item) {
            self.current.stops.push(self.current.code.len());
        }
        self.current.code.push_str(text);
        match t.rule {
            Rule::lbrace => self.braces.push(self.lines.len()),
            Rule::rbrace => {
                self.braces.pop();
            }
            _ => {}
        }
    }

    /// Aligns the columns of each run of one-line items of one kind, and their trailing comments.
    fn align(&mut self) {
        let mut i = 0;
        while i < self.lines.len() {
            let mut j = i + 1;
            if let Some((_, kind)) = self.lines[i].item.filter(|(n, _)| self.spans[*n] == 1) {
                while j < self.lines.len()
                    && !self.lines[j].blank_before
                    && self.lines[j]
                        .item
                        .is_some_and(|(n, k)| k == kind && self.spans[n] == 1)
                {
                    j += 1;
                }
            }
            let group = &mut self.lines[i..j];
            let columns = group.iter().map(|l| l.stops.len()).max().unwrap_or(0);
            for c in 0..columns {
                let at = group
                    .iter()
                    .filter_map(|l| l.stops.get(c))
                    .max()
                    .copied()
                    .unwrap_or(0);
                for line in group.iter_mut() {
                    if let Some(&s) = line.stops.get(c) {
                        let pad = at - s;
                        line.code.insert_str(s, &" ".repeat(pad));
                        for later in &mut line.stops[c..] {
                            *later += pad;
                        }
                    }
                }
            }
            let width = group
                .iter()
                .filter(|l| l.comment.is_some() && !l.code.is_empty())
                .map(|l| l.code.len())
                .max()
                .unwrap_or(0);
            for line in group.iter_mut() {
                if line.comment.is_some() && !line.code.is_empty() {
                    let pad = width - line.code.len() + 2;
                    line.code.push_str(&" ".repeat(pad));
                }
            }
            i = j;
        }
    }

    fn render(mut self) -> String {
        self.end_line();
        self.align();
        let mut out = String::new();
        for line in &self.lines {
            if line.blank_before {
                out.push('\n');
            }
            for _ in 0..line.indent {
                out.push_str(INDENT);
            }
            out.push_str(&line.code);
            if let Some(c) = &line.comment {
                out.push_str(c);
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::format;

    #[test]
    fn respaces_aligns_and_keeps_comments() {
        let src = "// top\nautomaton a\nparam x=1 // one\nparam long_name = 2*x // two\n\n\n\
                   behaviour b {\n  der x = -x^ 2\n// inner\n  invariant x>=0 }\nbehaviour c { der x = 1 invariant x < 2 }\ninitial b\n\
                   b->b when f( x , 1 )<2 and\n   x > 0\n";
        let want = "// top\nautomaton a\nparam x         = 1      // one\n\
                    param long_name = 2 * x  // two\n\nbehaviour b {\n    der x = -x^2\n    \
                    // inner\n    invariant x >= 0\n}\nbehaviour c { der x = 1  invariant x < 2 }\ninitial b\nb -> b when f(x, 1) < 2 and\n    \
                    x > 0\n";
        let got = format(src).unwrap();
        assert_eq!(got, want);
        assert_eq!(format(&got).unwrap(), got);
    }

    #[test]
    fn line_ends_marks_tabs_and_strings() {
        // CRLF, a byte-order mark and tabs are blanks; `//` in a string is no comment; a comment
        // at the end of the file without a line end is kept.
        let src = "\u{feff}automaton a\r\n\trequire 1 < 2,\t\"a // b\"\r\n\r\n\r\n// end";
        let want = "automaton a\nrequire 1 < 2, \"a // b\"\n\n// end\n";
        assert_eq!(format(src).unwrap(), want);
    }

    #[test]
    fn refuses_a_file_that_does_not_parse() {
        let errs = format("automaton a\nparam x = \n").unwrap_err();
        assert!(!errs.is_empty());
    }
}
