//! `hexa fmt`: the layout keeps the tree and every comment, and is a fixed point; the command
//! rewrites files, checks them for CI and refuses files with syntax errors.

use crate::random_automaton::{self, Kind};
use proptest::prelude::*;
use std::path::Path;

/// The tree of `src` without its spans (which the layout moves), as text.
fn tree(src: &str) -> Result<String, String> {
    let (file, diags) = hexa_syntax::parse(src);
    if !diags.is_empty() {
        return Err(format!("{diags:?}"));
    }
    let debug = format!("{:?}", file.ok_or("no tree")?);
    // `Span { start: 12, end: 15 }` → `Span`.
    let mut out = String::with_capacity(debug.len());
    let mut rest = debug.as_str();
    while let Some(at) = rest.find("Span { start: ") {
        out.push_str(&rest[..at + 4]);
        let end = rest[at..].find('}').expect("a span closes") + at + 1;
        rest = &rest[end..];
    }
    out.push_str(rest);
    Ok(out)
}

/// The text of every comment of `src`, in order (`//` outside strings, to the end of its line,
/// without trailing blanks).
fn comments(src: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in src.lines() {
        let mut in_string = false;
        let mut chars = line.char_indices();
        while let Some((i, c)) = chars.next() {
            match c {
                '"' => in_string = !in_string,
                '\\' if in_string => {
                    chars.next();
                }
                '/' if !in_string && line[i..].starts_with("//") => {
                    out.push(line[i..].trim_end().to_string());
                    break;
                }
                _ => {}
            }
        }
    }
    out
}

/// The layout's three promises on `src` (which parses): same tree, same comments, a fixed point.
fn promises(src: &str) -> Result<(), TestCaseError> {
    let once = hexa_syntax::format(src)
        .map_err(|d| TestCaseError::fail(format!("refused a file that parses: {d:?}\n{src}")))?;
    prop_assert_eq!(
        tree(&once),
        tree(src),
        "the tree changed:\n{}\n---\n{}",
        src,
        once
    );
    prop_assert_eq!(
        comments(&once),
        comments(src),
        "comments changed:\n{}",
        once
    );
    let twice = hexa_syntax::format(&once).map_err(|d| TestCaseError::fail(format!("{d:?}")))?;
    prop_assert_eq!(&twice, &once, "not a fixed point:\n{}", src);
    Ok(())
}

/// Every `.ha` file of the repository's corpus (`automata/`, `examples/findings/`, `tests/check/`,
/// `tests/ui/` files that parse) and the whole-file examples of `docs/language.md`.
fn corpus() -> &'static [(String, String)] {
    static CORPUS: std::sync::OnceLock<Vec<(String, String)>> = std::sync::OnceLock::new();
    CORPUS.get_or_init(read_corpus)
}

fn read_corpus() -> Vec<(String, String)> {
    let root = Path::new(root!());
    let mut out = Vec::new();
    for dir in ["automata", "examples/findings", "tests/check", "tests/ui"] {
        let mut paths: Vec<_> = std::fs::read_dir(crate::at(root.join(dir)))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "ha"))
            .collect();
        paths.sort();
        for p in paths {
            let src = std::fs::read_to_string(crate::at(&p)).unwrap();
            if tree(&src).is_ok() {
                out.push((p.display().to_string(), src));
            }
        }
    }
    for (n, b) in crate::docs::blocks(&crate::docs::doc())
        .into_iter()
        .enumerate()
    {
        if b.info.starts_with("ha") && tree(&b.text).is_ok() {
            out.push((format!("docs block {n}"), b.text));
        }
    }
    out
}

/// `src` with comments added: one after the ends of the lines that `ends` picks, and one on a
/// line of its own before the lines that `owns` picks.
fn with_comments(src: &str, ends: &[usize], owns: &[usize]) -> String {
    let mut out = String::new();
    for (n, line) in src.lines().enumerate() {
        if owns.contains(&n) {
            out.push_str(&format!("   // own {n}\n"));
        }
        out.push_str(line);
        if ends.contains(&n) {
            out.push_str(&format!(" // end {n}"));
        }
        out.push('\n');
    }
    out
}

#[test]
fn fmt_corpus_keeps_tree_and_comments_and_is_a_fixed_point() {
    let corpus = corpus();
    assert!(corpus.len() > 40, "the corpus is {} files", corpus.len());
    for (name, src) in corpus {
        promises(src).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn fmt_automata_are_formatted() {
    let shown = |n: &str| n.contains("automata/") || n.contains("examples/findings/");
    for (name, src) in corpus().iter().filter(|(n, _)| shown(n)) {
        assert_eq!(
            &hexa_syntax::format(src).unwrap(),
            src,
            "{name}: run `hexa fmt {name}`"
        );
    }
}

#[test]
fn fmt_docs_layout_example_is_canonical() {
    let blocks = crate::docs::blocks(&crate::docs::doc());
    let b = blocks
        .iter()
        .find(|b| b.text.contains("automaton layout"))
        .expect("docs/language.md shows a formatted file under Layout");
    assert_eq!(hexa_syntax::format(&b.text).unwrap(), b.text);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, .. ProptestConfig::default() })]

    #[test]
    fn fmt_corpus_with_comments_anywhere(
        which in any::<prop::sample::Index>(),
        ends in prop::collection::vec(0usize..80, 0..6),
        owns in prop::collection::vec(0usize..80, 0..6),
    ) {
        let corpus = corpus();
        let (_, src) = &corpus[which.index(corpus.len())];
        promises(&with_comments(src, &ends, &owns))?;
    }

    #[test]
    fn fmt_random_automata(
        bytes in prop::collection::vec(any::<u8>(), 0..400),
        robot in any::<bool>(),
        ends in prop::collection::vec(0usize..60, 0..6),
        owns in prop::collection::vec(0usize..60, 0..6),
    ) {
        let kind = if robot { Kind::Robot } else { Kind::Closed };
        let src = random_automaton::automaton(&bytes, kind);
        let src = with_comments(&src, &ends, &owns);
        promises(&src)?;
    }
}

use crate::cli::{finish, hexa, output, run};

#[test]
fn fmt_cli_check_rewrite_stdout_and_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let messy = dir.join("messy.ha");
    let tidy = dir.join("tidy.ha");
    let broken = dir.join("broken.ha");
    let messy_src = "automaton a // name\nvar x:real=1\nbehaviour b{der x=-x}\ninitial b\n";
    let want = "automaton a  // name\nvar x: real = 1\nbehaviour b { der x = -x }\ninitial b\n";
    std::fs::write(&messy, messy_src).unwrap();
    std::fs::write(&tidy, want).unwrap();
    std::fs::write(&broken, "automaton a\nparam x = )\n").unwrap();
    let s = |p: &Path| p.display().to_string();

    // --check: the diff of each file that would change, exit 1, nothing else; no file changes.
    let (code, out, err) = run(&["fmt", "--check", &s(&messy), &s(&tidy)]);
    assert_eq!(code, 1);
    let diff = |path: &str| {
        format!(
            "--- a/{path}\n+++ b/{path}\n@@ -1,4 +1,4 @@\n\
             -automaton a // name\n-var x:real=1\n-behaviour b{{der x=-x}}\n\
             +automaton a  // name\n+var x: real = 1\n+behaviour b {{ der x = -x }}\n initial b\n"
        )
    };
    assert_eq!(out, diff(&s(&messy)));
    assert!(err.is_empty(), "{err}");
    assert_eq!(
        std::fs::read_to_string(crate::at(&messy)).unwrap(),
        messy_src
    );
    let (code, out, err) = run(&["fmt", "--check", &s(&tidy)]);
    assert_eq!(code, 0);
    assert!(out.is_empty() && err.is_empty(), "{out}{err}");
    // A directory: its `.ha` files, in their subdirectories too (one apart from `dir`, whose
    // files are counted at the end).
    let other = tempfile::tempdir().unwrap();
    let sub = other.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(sub.join("deep.ha"), messy_src).unwrap();
    std::fs::write(sub.join("notes.txt"), "not a .ha file").unwrap();
    let (code, out, _) = run(&["fmt", "--check", &s(&sub)]);
    assert_eq!(code, 1);
    let deep = s(&sub.join("deep.ha"));
    assert_eq!(out, diff(&deep));

    // --stdout and `-` print, and change nothing.
    let (code, out, _) = run(&["fmt", "--stdout", &s(&messy)]);
    assert_eq!(code, 0);
    assert_eq!(out, want);
    assert_eq!(
        std::fs::read_to_string(crate::at(&messy)).unwrap(),
        messy_src
    );
    let mut child = hexa()
        .args(["fmt", "-"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(messy_src.as_bytes())
        .unwrap();
    let (code, out, _) = finish(child);
    assert_eq!(code, 0);
    assert_eq!(out, want);

    // A syntax error: where it is, exit 2, the file untouched; the other files are formatted.
    let (code, _, err) = run(&["fmt", &s(&broken), &s(&messy)]);
    assert_eq!(code, 2);
    assert!(err.contains(&format!("{}:2:11", s(&broken))), "{err}");
    assert!(err.contains("left as it is"), "{err}");
    assert_eq!(
        std::fs::read_to_string(crate::at(&broken)).unwrap(),
        "automaton a\nparam x = )\n"
    );
    assert_eq!(std::fs::read_to_string(crate::at(&messy)).unwrap(), want);
    // Rewritten in place, with no temporary file left beside it.
    assert_eq!(
        crate::cli::names_in(dir),
        ["broken.ha", "messy.ha", "tidy.ha"]
    );
}

#[test]
fn fmt_check_of_a_file_whose_every_line_changes_prints_one_hunk_of_them_all() {
    // About 1 MB of parameters, each written without the layout's spaces. The diff's time is
    // linear in the file (the library's own test runs one of 5 MB); a hang here is the
    // test's failure, after its patience.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("big.ha");
    let n = 60_000;
    let old: String = std::iter::once("automaton big\n".to_string())
        .chain((0..n).map(|i| format!("param p{i}={i}\n")))
        .collect();
    assert!(old.len() > 1_000_000);
    std::fs::write(&file, &old).unwrap();
    let mut child = hexa()
        .args(["fmt", "--check"])
        .arg(&file)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut text).unwrap();
        let _ = tx.send(text);
    });
    let Ok(diff) = rx.recv_timeout(std::time::Duration::from_secs(300)) else {
        child.kill().unwrap();
        panic!("hexa fmt --check did not end within 300 s");
    };
    assert_eq!(finish(child).0, 1);
    let (_, tidy, _) = output(hexa().args(["fmt", "--stdout"]).arg(&file));
    let mut lines = diff.lines();
    let name = file.display();
    assert_eq!(lines.next(), Some(format!("--- a/{name}").as_str()));
    assert_eq!(lines.next(), Some(format!("+++ b/{name}").as_str()));
    assert_eq!(
        lines.next(),
        Some(format!("@@ -1,{} +1,{} @@", n + 1, n + 1).as_str())
    );
    assert_eq!(lines.next(), Some(" automaton big"));
    let (removed, added): (Vec<&str>, Vec<&str>) = lines.partition(|l| l.starts_with('-'));
    let text = |ls: &[&str]| {
        ls.iter()
            .map(|l| format!("{}\n", &l[1..]))
            .collect::<String>()
    };
    assert_eq!(format!("automaton big\n{}", text(&removed)), old);
    assert_eq!(format!("automaton big\n{}", text(&added)), tidy);
}
