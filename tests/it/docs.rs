//! The language reference, `docs/language.md`, says what the language does: its `.ha` code blocks
//! load as its text says, and its code table lists every finding code; and `--explain port`
//! names the hexapod's ports.
//!
//! The fence convention (stated at the top of the page): ```` ```ha ```` blocks that start with
//! `automaton` are whole files that load with no error; ```` ```ha,error=CODE ```` and
//! ```` ```ha,warning=CODE ```` blocks are whole files that give a finding with that code and
//! severity; other ```` ```ha ```` blocks are fragments and are not loaded.

use hexa::diag::{Code, Severity};

const DOC: &str = "docs/language.md";

pub(crate) fn doc() -> String {
    std::fs::read_to_string(crate::at(std::path::Path::new(root!()).join(DOC)))
        .expect("docs/language.md exists")
}

/// A fenced block: its info string (after the backticks), its text, and the line of its fence.
pub(crate) struct Block {
    pub(crate) info: String,
    pub(crate) text: String,
    line: usize,
}

pub(crate) fn blocks(doc: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<Block> = None;
    for (n, line) in doc.lines().enumerate() {
        match (&mut open, line.strip_prefix("```")) {
            (None, Some(info)) => {
                open = Some(Block {
                    info: info.trim().to_string(),
                    text: String::new(),
                    line: n + 1,
                })
            }
            (Some(_), Some(rest)) if rest.trim().is_empty() => out.push(open.take().unwrap()),
            (Some(b), _) => {
                b.text.push_str(line);
                b.text.push('\n');
            }
            (None, None) => {}
        }
    }
    assert!(open.is_none(), "{DOC}: a code block is not closed");
    out
}

/// Whether a block is a whole file: its first line that is no comment or blank is `automaton …`.
fn is_whole_file(text: &str) -> bool {
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with("//"))
        .is_some_and(|l| l.starts_with("automaton"))
}

/// What an `.ha` block must give: `None` for a clean file, else the severity and code.
fn expectation(info: &str) -> Option<(Severity, Code)> {
    let (_, rest) = info.split_once(',')?;
    let (severity, code) = rest
        .split_once('=')
        .unwrap_or_else(|| panic!("{DOC}: fence `{info}`: expected `ha,error=CODE`"));
    let severity = match severity.trim() {
        "error" => Severity::Error,
        "warning" => Severity::Warning,
        other => panic!("{DOC}: fence `{info}`: `{other}` is neither `error` nor `warning`"),
    };
    let code = Code::ALL
        .iter()
        .copied()
        .find(|c| c.as_str() == code.trim())
        .unwrap_or_else(|| panic!("{DOC}: fence `{info}`: no code `{code}`"));
    Some((severity, code))
}

#[test]
fn docs_every_ha_block_loads_as_the_reference_says() {
    let doc = doc();
    let mut clean = 0;
    let mut failing = 0;
    for b in blocks(&doc) {
        if b.info != "ha" && !b.info.starts_with("ha,") {
            continue;
        }
        let expected = expectation(&b.info);
        if !is_whole_file(&b.text) {
            assert!(
                expected.is_none(),
                "{DOC}:{}: a block that expects a finding must be a whole file",
                b.line
            );
            continue;
        }
        let loaded = hexa::load(&b.text, &[]);
        let found: Vec<_> = loaded
            .diagnostics
            .iter()
            .map(|d| (d.severity, d.code))
            .collect();
        match expected {
            None => {
                assert!(
                    !found.iter().any(|(s, _)| *s == Severity::Error),
                    "{DOC}:{}: the block should load with no error, found {:#?}",
                    b.line,
                    loaded.diagnostics
                );
                assert!(loaded.model.is_some(), "{DOC}:{}: no model", b.line);
                clean += 1;
            }
            Some(want) => {
                assert!(
                    found.contains(&want),
                    "{DOC}:{}: the block should give {}[{}], found {:#?}",
                    b.line,
                    want.0.as_str(),
                    want.1.as_str(),
                    loaded.diagnostics
                );
                failing += 1;
            }
        }
    }
    // The page shows whole files of both kinds: a test that found none would check nothing.
    assert!(
        clean >= 3 && failing >= 3,
        "{clean} clean and {failing} failing blocks"
    );
}

#[test]
fn docs_the_code_table_lists_every_code() {
    let doc = doc();
    let rows: Vec<&str> = doc
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once('`').map(|(code, _)| code))
        .collect();
    let missing: Vec<&str> = Code::ALL
        .iter()
        .map(|c| c.as_str())
        .filter(|c| !rows.contains(c))
        .collect();
    assert!(missing.is_empty(), "{DOC}'s code table lacks {missing:?}");
}

/// `hexa check --explain port` lists the hexapod's ports, each with its direction.
#[test]
fn docs_the_port_explanation_names_every_hexapod_port() {
    let text = Code::Port.explanation();
    let (inputs, output) = text
        .split_once("; output")
        .expect("inputs, then the output");
    for (_, p) in hexa::sim::ports::hexapod().iter() {
        let named = format!("`{}`", p.name);
        let place = match p.direction {
            hexa::Direction::In => inputs,
            hexa::Direction::Out => output,
        };
        assert!(place.contains(&named), "{} in: {text}", p.name);
    }
}

#[test]
fn docs_blocks_are_recognised() {
    // The extraction itself: a fence with an info string opens a block, a bare fence closes it.
    let text = "x\n```ha,error=type\nautomaton a\n```\n```text\nparam p = 1\n```\n";
    let b = blocks(text);
    assert_eq!(b.len(), 2);
    assert_eq!(b[0].info, "ha,error=type");
    assert_eq!(b[0].line, 2);
    assert!(is_whole_file(&b[0].text));
    assert!(!is_whole_file(&b[1].text));
    assert_eq!(expectation(&b[0].info), Some((Severity::Error, Code::Type)));
    assert_eq!(expectation("ha"), None);
}
