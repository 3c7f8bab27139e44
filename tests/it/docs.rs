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

/// The README's tutorial as written: each ```` ```ha ```` block after a `tutorial-file: PATH`
/// marker is a run of lines of that file (the whole file, or the lines the fix changes), and each
/// command of the `tutorial-commands` block, run in a fresh directory with its `examples/` paths
/// read from the repository, exits with the code its comment starts with.
#[test]
fn docs_the_readme_tutorial_runs_as_written() {
    let readme = std::fs::read_to_string(crate::at("README.md")).unwrap();
    let mut files = 0;
    for (at, _) in readme.match_indices("<!-- tutorial-file: ") {
        let rest = &readme[at + "<!-- tutorial-file: ".len()..];
        let path = &rest[..rest.find(" -->").unwrap()];
        let fence = rest.find("```ha\n").unwrap() + "```ha\n".len();
        let shown = &rest[fence..fence + rest[fence..].find("```").unwrap()];
        let file = std::fs::read_to_string(crate::at(path)).unwrap();
        let lines: Vec<&str> = file.lines().collect();
        let want: Vec<&str> = shown.lines().collect();
        assert!(
            lines.windows(want.len()).any(|w| w == want),
            "README shows lines that are not {path} as it is:\n{shown}"
        );
        files += 1;
    }
    assert_eq!(files, 2);
    let start = readme.find("<!-- tutorial-commands -->").unwrap();
    let end = readme.find("<!-- /tutorial-commands -->").unwrap();
    let block = &readme[start..end];
    let block = &block[block.find("```\n").unwrap() + 4..block.rfind("```").unwrap()];
    let tmp = tempfile::tempdir().unwrap();
    let mut ran = 0;
    for line in block.lines() {
        let (command, comment) = line.split_once('#').unwrap();
        let expected: i32 = comment.trim().split(':').next().unwrap().parse().unwrap();
        let words: Vec<&str> = command.split_whitespace().collect();
        assert_eq!(words[0], "hexa", "{line}");
        let args: Vec<std::ffi::OsString> = (words[1..].iter())
            .map(|w| match w.starts_with("examples/") {
                true => crate::at(w).into_os_string(),
                false => w.into(),
            })
            .collect();
        let (code, _, err) =
            crate::cli::output(crate::cli::hexa().args(&args).current_dir(tmp.path()));
        assert_eq!(code, expected, "{line}\n{err}");
        ran += 1;
    }
    assert_eq!(ran, 5);
    let csv = std::fs::read_to_string(tmp.path().join("room.csv")).unwrap();
    assert!(csv.starts_with("t_s,behaviour,temp\n"), "{csv:.80}");
    // Kept between 19 °C and 21 °C once heated (within a step's rise, 0.03 °C).
    let temps: Vec<f64> = (csv.lines().skip(1))
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    let heated = temps.iter().position(|t| *t >= 19.0).unwrap();
    assert!(temps[heated..].iter().all(|t| (18.97..=21.03).contains(t)));
    let svg = std::fs::read_to_string(tmp.path().join("room.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("temp"));
}
