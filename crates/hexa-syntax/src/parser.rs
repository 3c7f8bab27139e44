//! The pest parser and its error recovery: runs the grammar item by item, turns pest's failures
//! into diagnostics that speak the language of the file, and skips to the next item to go on.

use super::ast::{File, Item, Span};
use super::build;
use super::grammar::{HexaParser, Rule};
use hexa_diag::{Code, Diagnostic};
use pest::Parser;

/// Parses `src`, recovering after each syntax error at the next line that starts an item.
pub(super) fn parse_file(src: &str, max_errors: usize) -> (Option<File>, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    if src.trim().is_empty() {
        let d = Diagnostic::error(Code::Syntax, Span::new(0, src.len()), "the file is empty")
            .with_help("a `.ha` file begins with `automaton NAME`");
        return (None, vec![d]);
    }

    // The header.
    let (name, mut pos) = match HexaParser::parse(Rule::header, src) {
        Ok(mut pairs) => {
            let header = pairs.next().expect("header rule yields a pair");
            let end = header.as_span().end();
            let ident = header
                .into_inner()
                .find(|p| p.as_rule() == Rule::ident)
                .expect("header has a name");
            (Some(build::build_ident(ident, 0)), end)
        }
        Err(e) => {
            let at = error_pos(&e);
            let found = found_at(src, at);
            let msg = if at == first_token(src) {
                format!("expected `automaton NAME` at the start of the file, found {found}")
            } else {
                format!("expected the automaton's name after `automaton`, found {found}")
            };
            diags.push(
                Diagnostic::error(Code::Syntax, token_span(src, at), msg)
                    .with_help("a `.ha` file begins with `automaton NAME`"),
            );
            // Go on with the items, so that their errors are reported too.
            let start = first_token(src);
            (None, recover_from(src, start, at).unwrap_or(src.len()))
        }
    };

    let mut items: Vec<Item> = Vec::new();
    loop {
        if diags.len() >= max_errors {
            break;
        }
        // The longest run of items from `pos`, one at a time; `last` is where its last item
        // starts.
        let mut last = pos;
        while let Ok(mut pairs) = HexaParser::parse(Rule::one_item, &src[pos..]) {
            let one = pairs.next().expect("one_item rule yields a pair");
            let end = pos + one.as_span().end();
            let pair = one.into_inner().next().expect("one_item holds the item");
            last = pos + pair.as_span().start();
            match build::build_item(pair, pos) {
                Ok(item) => items.push(item),
                Err(d) => diags.push(*d),
            }
            pos = end;
        }
        if HexaParser::parse(Rule::end, &src[pos..]).is_ok() {
            break;
        }
        // Something that is not an item stops the run at `stop`. Parsing on to the end of the
        // file from the last good item finds the furthest point pest reached, and what it
        // expected there (the error may continue that item, as in `when x < 0 and`).
        let stop = pos + first_token(&src[pos..]);
        match HexaParser::parse(Rule::items_eoi, &src[last..]) {
            Ok(_) => {
                diags.push(Diagnostic::error(
                    Code::Syntax,
                    token_span(src, stop),
                    "this item could not be read",
                ));
                break;
            }
            Err(e) => {
                let at = (last + error_pos(&e)).max(stop);
                let positives = match &e.variant {
                    pest::error::ErrorVariant::ParsingError { positives, .. } => positives.clone(),
                    pest::error::ErrorVariant::CustomError { .. } => Vec::new(),
                };
                let context = if starts_item(&src[stop..]) || last == stop {
                    stop
                } else {
                    last
                };
                diags.push(syntax_error(src, context, at, &positives));
                match recover_from(src, stop, at) {
                    Some(next) => pos = next,
                    None => break,
                }
            }
        }
    }
    (name.map(|name| File { name, items }), diags)
}

fn error_pos(e: &pest::error::Error<Rule>) -> usize {
    match e.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    }
}

/// The offset of the first token at or after the start (past blanks and comments).
pub(super) fn first_token(src: &str) -> usize {
    let bytes = src.as_bytes();
    let mut i = 0;
    loop {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        // A byte-order mark counts as a blank.
        if bytes[i..].starts_with("\u{feff}".as_bytes()) {
            i += 3;
            continue;
        }
        if bytes[i..].starts_with(b"//") {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
        } else {
            return i;
        }
    }
}

/// The span of the token that starts at `at` (a name, a number, or one character).
fn token_span(src: &str, at: usize) -> Span {
    let rest = &src[at..];
    let mut chars = rest.char_indices();
    let Some((_, c)) = chars.next() else {
        return Span::new(at, at);
    };
    let len = if c.is_ascii_alphanumeric() || c == '_' || c == '.' {
        rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.'))
            .unwrap_or(rest.len())
            .max(1)
    } else {
        for op in ["->", ":=", "<=", ">=", "==", "!="] {
            if rest.starts_with(op) {
                return Span::new(at, at + 2);
            }
        }
        c.len_utf8()
    };
    Span::new(at, at + len)
}

/// What the parser found at `at`, for a message: "`wen`", "the end of the file".
fn found_at(src: &str, at: usize) -> String {
    let span = token_span(src, at);
    if span.start == span.end {
        return "the end of the file".to_string();
    }
    let text = &src[span.range()];
    if text.chars().all(|c| c.is_ascii_graphic()) {
        format!("`{text}`")
    } else {
        format!("{text:?}")
    }
}

/// Defines the keywords once: `KEYWORDS` (the words, the ten that begin an item first) and
/// `QUOTED` (each in backquotes, as messages name them). The grammar cannot import them: its
/// `keyword` rule and `kw_*` rules are checked against `KEYWORDS` by a test below.
macro_rules! keywords {
    ($($k:literal),* $(,)?) => {
        /// The language's keywords, the ten that begin an item first.
        pub const KEYWORDS: &[&str] = &[$($k),*];
        const QUOTED: &[&str] = &[$(concat!("`", $k, "`")),*];
    };
}

keywords![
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
    "when",
    "do",
    "der",
    "invariant",
    "from",
    "to",
    "in",
    "within",
    "and",
    "or",
    "not",
    "true",
    "false",
    "if",
    "then",
    "else",
];

/// Words that are keywords only where the grammar expects them, and names elsewhere: `allow`
/// before an edge (a behaviour may be called `allow`). Each has its `kw_*` rule too.
pub const CONTEXTUAL_KEYWORDS: &[&str] = &["allow"];

/// The keywords that begin an item: the first ten of `KEYWORDS`.
const ITEM_KEYWORDS: &[&str] = KEYWORDS.split_at(10).0;

/// Whether `word` begins an item: an item keyword, `any` (an edge from any behaviour) or
/// `allow` (an annotation before an edge).
fn begins_item(word: &str) -> bool {
    ITEM_KEYWORDS.contains(&word) || word == "any" || CONTEXTUAL_KEYWORDS.contains(&word)
}

/// The index in `KEYWORDS` of the keyword a `kw_*` rule matches (`Rule::kw_param` matches
/// `param`): the rules are named after their keywords.
fn keyword(rule: Rule) -> Option<usize> {
    let name = format!("{rule:?}");
    let word = name.strip_prefix("kw_")?;
    KEYWORDS.iter().position(|k| *k == word)
}

/// Whether the line starting at `line` begins an item: an item keyword, `any`, `allow` (before an
/// edge), or `NAME ->`.
pub(super) fn starts_item(line: &str) -> bool {
    let line = line.trim_start_matches([' ', '\t']);
    let word_end = line
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(line.len());
    let word = &line[..word_end];
    if word.is_empty() {
        return false;
    }
    if begins_item(word) {
        return true;
    }
    line[word_end..].trim_start().starts_with("->")
}

/// Where to go on after an error at `at` in the item that starts at `item_start`: the first line
/// after the item's start, not before the error's line, that starts an item.
fn recover_from(src: &str, item_start: usize, at: usize) -> Option<usize> {
    let at = at.min(src.len());
    let error_line = src[..at].rfind('\n').map_or(0, |i| i + 1);
    let mut line = src[item_start..].find('\n').map(|i| item_start + i + 1)?;
    loop {
        if line >= error_line && line > item_start && starts_item(&src[line..]) {
            return Some(line);
        }
        line = line + src[line..].find('\n')? + 1;
    }
}

/// The name-like word `text` starts with (empty if none).
fn first_word(text: &str) -> &str {
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    &text[..end]
}

/// The word of the item that starts at `item_start`, to give the message its context.
fn item_kind(src: &str, item_start: usize) -> &'static str {
    let rest = &src[item_start..];
    let word_end = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    let word = &rest[..word_end];
    if let Some(k) = ITEM_KEYWORDS.iter().find(|k| **k == word) {
        return k;
    }
    if rest[word_end..].trim_start().starts_with("->") || word == "any" || word == "allow" {
        "edge"
    } else {
        ""
    }
}

/// How a rule is called in a message.
fn describe(rule: Rule) -> &'static str {
    // `if` begins an expression (after `else`, the grammar expects either).
    if rule == Rule::kw_if {
        return "an expression";
    }
    if let Some(i) = keyword(rule) {
        return QUOTED[i];
    }
    match rule {
        Rule::ident | Rule::name => "a name",
        Rule::number => "a number",
        Rule::string | Rule::string_body => "a message in double quotes",
        Rule::expr
        | Rule::and_expr
        | Rule::not_expr
        | Rule::cmp_expr
        | Rule::sum
        | Rule::product
        | Rule::unary
        | Rule::power
        | Rule::postfix
        | Rule::if_expr
        | Rule::vec_lit
        | Rule::call
        | Rule::paren => "an expression",
        Rule::kw_allow => "`allow`",
        Rule::allow | Rule::code_name => "a finding code such as `overlapping-edges`",
        Rule::equals => "`=`",
        Rule::colon => "`:`",
        Rule::comma => "`,`",
        Rule::arrow => "`->`",
        Rule::walrus => "`:=`",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
        Rule::lparen => "`(`",
        Rule::rparen => "`)`",
        Rule::lbracket => "`[`",
        Rule::rbracket => "`]`",
        Rule::type_name => "a type (`real`, `vec2` or `bool`)",
        Rule::port => "a port such as `robot.reference`",
        Rule::cmp_op => "a comparison",
        Rule::add_op => "`+` or `-`",
        Rule::mul_op => "`*` or `/`",
        Rule::pow_op => "`^`",
        Rule::neg => "`-`",
        Rule::field | Rule::axis => "`.x` or `.y`",
        Rule::range | Rule::interval => "a range `in [lo, hi]`",
        Rule::der_line | Rule::invariant_line | Rule::set_line => {
            "a behaviour line (`der VAR = ...`, `OUTPUT = ...` or `invariant ...`)"
        }
        Rule::assignments | Rule::assignment => "an assignment `VAR := EXPR`",
        Rule::param_item
        | Rule::require_item
        | Rule::input_item
        | Rule::output_item
        | Rule::var_item
        | Rule::let_item
        | Rule::guard_item
        | Rule::behaviour_item
        | Rule::initial_item
        | Rule::edge_item
        | Rule::edge_source
        | Rule::items_eoi
        | Rule::one_item
        | Rule::header => "an item",
        Rule::keyword => "a keyword",
        Rule::EOI | Rule::end => "the end of the file",
        _ => "something else",
    }
}

/// Joins descriptions: "A", "A or B", "A, B or C".
fn one_of(mut words: Vec<&'static str>) -> String {
    words.dedup();
    let mut seen = Vec::new();
    for w in words {
        if !seen.contains(&w) {
            seen.push(w);
        }
    }
    match seen.len() {
        0 => "something else".to_string(),
        1 => seen[0].to_string(),
        n => format!("{} or {}", seen[..n - 1].join(", "), seen[n - 1]),
    }
}

/// The diagnostic for a failure at `at` in the item starting at `item_start`.
fn syntax_error(src: &str, item_start: usize, at: usize, positives: &[Rule]) -> Diagnostic {
    let span = token_span(src, at);
    let found = found_at(src, at);
    let kind = item_kind(src, item_start);
    let only = |r: Rule| positives.len() == 1 && positives[0] == r;
    let has = |r: Rule| positives.contains(&r);
    let found_word = &src[span.range()];

    let mut help = None;
    let expected = if at == item_start || has(Rule::EOI) && positives.len() == 1 {
        help = Some(
            "an item is `param`, `require`, `input`, `output`, `var`, `let`, `guard`, \
             `behaviour`, `initial` or an edge `SOURCE -> TARGET when EXPR`",
        );
        "an item".to_string()
    } else if kind == "edge" && has(Rule::kw_allow) {
        "an edge `SOURCE -> TARGET when EXPR` after `allow CODE`".to_string()
    } else if kind == "edge" && only(Rule::kw_when) {
        "`when` after the edge's target".to_string()
    } else if kind == "edge" && only(Rule::arrow) {
        "`->` after the edge's source".to_string()
    } else if kind == "edge" && (has(Rule::ident) || has(Rule::name)) && !has(Rule::expr) {
        "the edge's target behaviour after `->`".to_string()
    } else if kind == "behaviour" && has(Rule::rbrace) {
        "a behaviour line (`der VAR = ...`, `OUTPUT = ...` or `invariant ...`) or `}`".to_string()
    } else if kind == "require" && only(Rule::comma) {
        "`,` and a message after the requirement".to_string()
    } else if (kind == "input" && only(Rule::kw_from)) || (kind == "output" && only(Rule::kw_to)) {
        format!("{} and a port after the type", describe(positives[0]))
    } else {
        let item_like = |r: &Rule| {
            describe(*r) == "an item"
                || *r == Rule::EOI
                // A keyword that begins an item, other than the header's.
                || keyword(*r)
                    .map(|i| KEYWORDS[i])
                    .is_some_and(|w| w != "automaton" && begins_item(w))
        };
        let operator_like = |r: &Rule| {
            matches!(
                r,
                Rule::cmp_op
                    | Rule::add_op
                    | Rule::mul_op
                    | Rule::pow_op
                    | Rule::field
                    | Rule::kw_and
                    | Rule::kw_or
                    | Rule::kw_within
                    | Rule::kw_do
                    | Rule::lparen
            )
        };
        let items = positives.iter().any(item_like);
        let operators = positives.iter().any(operator_like);
        let rest: Vec<&'static str> = positives
            .iter()
            .filter(|r| !item_like(r) && !operator_like(r))
            .map(|r| describe(*r))
            .collect();
        let mut words = rest;
        if operators {
            words.push("an operator");
        }
        if items {
            words.push("a new item");
        }
        one_of(words)
    };
    if found_word == "->" && at != item_start {
        help = Some(
            "an edge's source stands at the start of an item: did the line before end with an \
             operator, such as a trailing `and`?",
        );
    }
    if has(Rule::kw_then) || has(Rule::kw_else) {
        help = Some("an `if` has both branches: `if CONDITION then A else B`");
    }
    let names_expected = has(Rule::ident) || has(Rule::name);
    if KEYWORDS.contains(&found_word) && names_expected && !expected.starts_with("the edge's") {
        help = Some("keywords cannot be used as names");
    }
    let mut d = Diagnostic::error(
        Code::Syntax,
        span,
        format!("expected {expected}, found {found}"),
    );
    match suggestion(src, item_start, at, found_word, positives) {
        Some(s) => d = d.with_help(s),
        None => {
            if let Some(h) = help {
                d = d.with_help(h);
            }
        }
    }
    d
}

/// A suggestion where the intent is clear: an operator or keyword of another language (`&&`,
/// `||`, `!`, `elif`), or a misspelt keyword that the parser expects here (at the start of an
/// item, the item keywords).
fn suggestion(
    src: &str,
    item_start: usize,
    at: usize,
    found: &str,
    positives: &[Rule],
) -> Option<String> {
    let before = src[..at].trim_end();
    // `2.`: a number's `.` read as a component's.
    if positives
        .iter()
        .any(|r| matches!(r, Rule::field | Rule::axis))
    {
        if let Some(int) = before.strip_suffix('.') {
            let digits = int.len()
                - int
                    .trim_end_matches(|c: char| c.is_ascii_digit() || c == '_')
                    .len();
            if digits > 0 {
                let n = &int[int.len() - digits..];
                return Some(format!(
                    "a number does not end with `.`: write `{n}.0` (or `{n}`); after a `.`, \
                     a `vec2`'s component is `.x` or `.y`"
                ));
            }
        }
    }
    // `[1, 2, 3]`: a third component.
    if found == "," && positives.contains(&Rule::rbracket) {
        return Some("a `vec2` has two components: `[x, y]`".to_string());
    }
    // `u := p` in a behaviour.
    if found == ":=" && item_kind(src, item_start) == "behaviour" {
        return Some(
            "`:=` is for resets, after `do` on an edge or `initial`; in a behaviour an output is \
             set with `OUTPUT = ...` and a variable flows with `der VAR = ...`"
                .to_string(),
        );
    }
    // `behavior go {`: a word at the start of the line that is no keyword, read as an edge's
    // source.
    let line = src[..at].rfind('\n').map_or(0, |i| i + 1);
    let first = first_word(src[line..].trim_start());
    if positives == [Rule::arrow] && !KEYWORDS.contains(&first) {
        if let Some(k) = hexa_diag::closest(first, ITEM_KEYWORDS.iter().copied().skip(1)) {
            return Some(format!("did you mean `{k}`? (`{first}` begins no item)"));
        }
    }
    let rest = &src[at..];
    let foreign = [("&&", "and"), ("||", "or"), ("elif", "else if")]
        .into_iter()
        .find(|(w, _)| rest.starts_with(w) && (found == *w || !w.starts_with('e')));
    if let Some((w, k)) = foreign {
        return Some(format!("`{w}` is written `{k}` in a `.ha` file"));
    }
    if rest.starts_with('!') && !rest.starts_with("!=") {
        return Some("`!` is written `not` in a `.ha` file".to_string());
    }
    let word = found.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !word || found.is_empty() || KEYWORDS.contains(&found) {
        return None;
    }
    let expected = positives
        .iter()
        .filter_map(|r| keyword(*r))
        .map(|i| KEYWORDS[i]);
    let items = ITEM_KEYWORDS
        .iter()
        .copied()
        .skip(1)
        .filter(|_| at == item_start);
    hexa_diag::closest(found, expected.chain(items)).map(|k| format!("did you mean `{k}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRAMMAR: &str = include_str!("../../../grammar/hexa.pest");

    /// The words quoted in the grammar's rule `name = @{ ... }` (up to its closing brace).
    fn quoted_in_rule(name: &str) -> Vec<&'static str> {
        let start = GRAMMAR
            .find(&format!("\n{name} "))
            .unwrap_or_else(|| panic!("no rule `{name}` in the grammar"));
        let body = &GRAMMAR[start..];
        let body = &body[..body.find('}').expect("the rule ends")];
        body.split('"').skip(1).step_by(2).collect()
    }

    #[test]
    fn the_grammars_keyword_rule_lists_the_keywords() {
        assert_eq!(quoted_in_rule("keyword"), KEYWORDS);
    }

    #[test]
    fn each_keyword_has_its_kw_rule_and_nothing_else_does() {
        let mut kw_rules: Vec<&str> = GRAMMAR
            .lines()
            .filter_map(|l| l.strip_prefix("kw_"))
            .map(|l| l.split_whitespace().next().unwrap())
            .filter(|k| !CONTEXTUAL_KEYWORDS.contains(k))
            .collect();
        assert_eq!(kw_rules, KEYWORDS);
        for k in CONTEXTUAL_KEYWORDS {
            assert_eq!(quoted_in_rule(&format!("kw_{k}")), [*k], "kw_{k}");
            assert!(
                HexaParser::parse(Rule::ident, k).is_ok(),
                "`{k}` is a name elsewhere"
            );
        }
        for k in KEYWORDS {
            assert_eq!(quoted_in_rule(&format!("kw_{k}")), [*k], "kw_{k}");
        }
        kw_rules.sort_unstable();
        kw_rules.dedup();
        assert_eq!(kw_rules.len(), KEYWORDS.len());
    }

    #[test]
    fn every_keyword_is_refused_as_a_name_and_its_rule_is_described_by_it() {
        for (k, quoted) in KEYWORDS.iter().zip(QUOTED) {
            assert!(HexaParser::parse(Rule::keyword, k).is_ok(), "{k}");
            let ident = HexaParser::parse(Rule::ident, k);
            assert!(ident.is_err(), "`{k}` parses as a name");
            assert_eq!(*quoted, format!("`{k}`"));
        }
        assert_eq!(describe(Rule::kw_within), "`within`");
        assert_eq!(keyword(Rule::ident), None);
        assert!(HexaParser::parse(Rule::ident, "automatons").is_ok());
    }

    #[test]
    fn the_item_keywords_begin_items() {
        for w in ["param", "behaviour", "initial", "any", "automaton"] {
            assert!(begins_item(w), "{w}");
        }
        for w in ["when", "der", "within", "x"] {
            assert!(!begins_item(w), "{w}");
        }
        assert_eq!(item_kind("guard g = true", 0), "guard");
        assert_eq!(item_kind("any -> b when g", 0), "edge");
        assert_eq!(item_kind("a -> b when g", 0), "edge");
        assert_eq!(item_kind("when", 0), "");
    }
}
