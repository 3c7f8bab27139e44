//! Tidy: the invariants of ARCHITECTURE.md that a look at the source tree can check (as
//! rust-analyzer's `tidy` tests do): where pest and I/O may appear, module headers, and a code
//! map that names every module. Each reads the repository's own files, never a file outside it.

use std::path::{Path, PathBuf};

const ROOT: &str = root!();

/// Every `.rs` file under `dir` (relative to the repository), sorted, as (relative path, text).
fn rust_files(dir: &str) -> Vec<(String, String)> {
    let files = text_files(dir, |p| p.extension().is_some_and(|x| x == "rs"));
    assert!(!files.is_empty(), "no Rust files under {dir}");
    files
}

/// Every UTF-8 text file under `dir` (relative to the repository) that `keep` accepts, sorted,
/// as (relative path, text).
fn text_files(dir: &str, keep: fn(&Path) -> bool) -> Vec<(String, String)> {
    fn walk(dir: &Path, keep: fn(&Path) -> bool, out: &mut Vec<PathBuf>) {
        for e in
            std::fs::read_dir(crate::at(dir)).unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, keep, out);
            } else if keep(&p) {
                out.push(p);
            }
        }
    }
    let root = Path::new(ROOT);
    let mut paths = Vec::new();
    walk(&root.join(dir), keep, &mut paths);
    paths.sort();
    paths
        .into_iter()
        .filter_map(|p| {
            let rel = p
                .strip_prefix(root)
                .unwrap()
                .to_str()
                .unwrap()
                .replace('\\', "/");
            Some((rel, std::fs::read_to_string(crate::at(&p)).ok()?))
        })
        .collect()
}

/// The code of a line: what comes before a `//` comment (a `//` inside a string literal ends it
/// early, which can only hide code, so a check may miss a use but never invents one).
fn code_of(line: &str) -> &str {
    line.find("//").map_or(line, |i| &line[..i])
}

/// Whether `word` occurs in `text` with no identifier character just before it.
fn has_word(text: &str, word: &str) -> bool {
    text.match_indices(word).any(|(i, _)| {
        !text[..i]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

/// The places (`path:line: text`) where a file outside `allowed` has one of `words` in its code.
fn uses(files: &[(String, String)], allowed: impl Fn(&str) -> bool, words: &[&str]) -> Vec<String> {
    let mut found = Vec::new();
    for (path, text) in files.iter().filter(|(p, _)| !allowed(p)) {
        for (n, line) in text.lines().enumerate() {
            let code = code_of(line);
            if words.iter().any(|w| has_word(code, w)) {
                found.push(format!("{path}:{}: {}", n + 1, line.trim()));
            }
        }
    }
    found
}

#[test]
fn tidy_the_checks_see_what_they_look_for() {
    let files = [(
        "src/x.rs".to_string(),
        "use pest::Parser; // pest\n// println!(\"no\")\nlet f = SimpleFile::new();\nprintln!(\"x\");\n"
            .to_string(),
    )];
    assert_eq!(
        uses(&files, |_| false, &["pest"]),
        ["src/x.rs:1: use pest::Parser; // pest"]
    );
    assert_eq!(
        uses(&files, |_| false, &["println!", "File::"]),
        ["src/x.rs:4: println!(\"x\");"]
    );
    assert!(uses(&files, |p| p == "src/x.rs", &["pest"]).is_empty());
}

/// ARCHITECTURE.md: `syntax` is the only module that knows pest.
#[test]
fn tidy_only_syntax_names_pest() {
    let found = uses(
        &rust_files("src"),
        |p| p.starts_with("src/syntax/"),
        &["pest", "pest_derive"],
    );
    assert!(
        found.is_empty(),
        "pest outside src/syntax/:\n{}",
        found.join("\n")
    );
}

/// ARCHITECTURE.md: the library does no I/O; only `src/cli/` and `src/main.rs` print, read
/// files, exit and look at the environment. `std::io::Write` is not on the list: the library
/// writes into in-memory buffers (`String`, `Vec<u8>`, a codespan `Buffer`) through it.
#[test]
fn tidy_only_the_cli_does_io() {
    const IO: &[&str] = &[
        "std::fs",
        "fs::",
        "File::",
        "OpenOptions",
        "stdout()",
        "stderr()",
        "stdin()",
        "println!",
        "eprintln!",
        "print!",
        "eprint!",
        "dbg!",
        "process::exit",
        "std::env",
        "env::var",
        "std::net",
        "std::thread::sleep",
    ];
    let found = uses(
        &rust_files("src"),
        |p| p == "src/main.rs" || p.starts_with("src/cli/"),
        IO,
    );
    assert!(
        found.is_empty(),
        "I/O in the library:\n{}",
        found.join("\n")
    );
}

/// Every module (and every test module) opens with a `//!` header that says what it owns.
#[test]
fn tidy_every_module_opens_with_what_it_owns() {
    let mut bad = Vec::new();
    for dir in ["src", "tests/it", "benches"] {
        for (path, text) in rust_files(dir) {
            let header: String = text
                .lines()
                .take_while(|l| l.starts_with("//!"))
                .map(|l| l.trim_start_matches("//!"))
                .collect::<Vec<_>>()
                .join(" ");
            if header.split_whitespace().count() < 4 {
                bad.push(path);
            }
        }
    }
    assert!(
        bad.is_empty(),
        "no `//!` header saying what the module owns: {bad:?}"
    );
}

/// ARCHITECTURE.md's code map names every module under `src/`: a top-level module as
/// `` `src/NAME.rs` `` or `` `src/NAME/` ``, and each module inside a directory, as `` `NAME` ``
/// or `` `PARENT::NAME` ``, in the entry of its directory.
#[test]
fn tidy_the_code_map_names_every_module() {
    let arch = std::fs::read_to_string(crate::at(Path::new(ROOT).join("ARCHITECTURE.md"))).unwrap();
    let map = arch.split("## Code map").nth(1).expect("a code map");
    let map = &map[..map.find("\n## ").unwrap_or(map.len())];
    let entries: Vec<&str> = map.split("\n- ").skip(1).collect();
    let entry = |name: &str| entries.iter().find(|e| e.starts_with(&format!("`{name}`")));
    let mut missing = Vec::new();
    let mut names: Vec<_> = std::fs::read_dir(crate::at(Path::new(ROOT).join("src")))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    names.sort();
    for p in names {
        let name = p.file_name().unwrap().to_str().unwrap().to_string();
        if p.is_dir() {
            // A directory's entry is `src/NAME/`, or `src/NAME.rs` when the module is a file.
            let e = entry(&format!("src/{name}/")).or_else(|| entry(&format!("src/{name}.rs")));
            let Some(e) = e else {
                missing.push(format!("src/{name}/"));
                continue;
            };
            for (sub, _) in rust_files(&format!("src/{name}")) {
                let module = Path::new(&sub).file_stem().unwrap().to_str().unwrap();
                let named = e.contains(&format!("`{module}`"))
                    || e.contains(&format!("`{name}::{module}`"))
                    || e.contains(&format!("`{module}.rs`"));
                if module != "mod" && !named {
                    missing.push(sub);
                }
            }
        } else if entry(&format!("src/{name}")).is_none()
            && !entries.iter().any(|e| e.contains(&format!("`src/{name}`")))
        {
            missing.push(format!("src/{name}"));
        }
    }
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md's code map does not name: {missing:?}"
    );
}

/// The repository stands alone: no source, test, bench, example, automaton, grammar or document
/// refers to a file outside it (such as the design notes the project was written from), nor to
/// the language by a notes file's name (`LANGUAGE.md`) instead of its reference,
/// `docs/language.md`.
#[test]
fn tidy_nothing_reads_outside_the_repository() {
    let mut files = Vec::new();
    for dir in [
        "src", "tests", "benches", "examples", "automata", "docs", "grammar",
    ] {
        if Path::new(ROOT).join(dir).is_dir() {
            files.extend(text_files(dir, |_| true));
        }
    }
    for doc in ["README.md", "ARCHITECTURE.md"] {
        files.push((
            doc.to_string(),
            std::fs::read_to_string(crate::at(Path::new(ROOT).join(doc))).unwrap(),
        ));
    }
    assert!(files.iter().any(|(p, _)| p == "automata/navigation.ha"));
    let mut found = Vec::new();
    for (path, text) in files.iter().filter(|(p, _)| p != "tests/it/tidy.rs") {
        for (n, line) in text.lines().enumerate() {
            if ["../shared", "shared/design", "LANGUAGE.md"]
                .iter()
                .any(|w| line.contains(w))
            {
                found.push(format!("{path}:{}: {}", n + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "outside the repository (the language's reference is docs/language.md):\n{}",
        found.join("\n")
    );
}

/// The names the library's facade offers: its public modules and what `lib.rs` re-exports (a
/// module hidden from the docs — the phases public only under the `internals` feature, and the
/// `cli` — is not among them).
fn facade_names(lib: &str) -> Vec<String> {
    let mut names = vec![
        "load".to_string(),
        "Loaded".to_string(),
        "Outcome".to_string(),
    ];
    let mut rest = lib;
    while let Some(at) = rest.find("\npub ") {
        rest = &rest[at + 5..];
        let item = &rest[..rest.find(';').unwrap_or(rest.len())];
        let before = &lib[..lib.len() - rest.len() - 5];
        let hidden = before.ends_with("#[doc(hidden)]");
        if let Some(module) = item.strip_prefix("mod ") {
            if !hidden {
                names.push(module.trim().to_string());
            }
        } else if let Some(used) = item.strip_prefix("use ") {
            let list = used
                .split_once('{')
                .map_or(used, |(_, l)| l.trim_end_matches('}'));
            for part in list.split(',').map(str::trim).filter(|p| !p.is_empty()) {
                let name = part.rsplit(" as ").next().unwrap();
                names.push(name.rsplit("::").next().unwrap().trim().to_string());
            }
        }
    }
    names
}

/// The names after `hexa::` in `text` (a path's first segment, or each name of a `use hexa::{…}`
/// list's top level).
fn hexa_paths(text: &str) -> Vec<String> {
    let mut found = Vec::new();
    for line in text.lines().map(code_of) {
        let mut rest = line;
        while let Some(at) = rest.find("hexa::") {
            rest = &rest[at + 6..];
            if let Some(list) = rest.strip_prefix('{') {
                let list = &list[..list.find('}').unwrap_or(list.len())];
                found.extend(
                    list.split(',')
                        .map(|p| p.trim().split("::").next().unwrap().to_string())
                        .filter(|p| !p.is_empty()),
                );
            } else {
                let end = rest
                    .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len());
                found.push(rest[..end].to_string());
            }
        }
    }
    found
}

/// ARCHITECTURE.md: the examples embed hexa through the facade alone, and so does the fuzz crate
/// (the project's tests and benches may reach the phases behind it through the `internals`
/// feature).
#[test]
fn tidy_the_examples_use_only_the_facade() {
    let lib = std::fs::read_to_string(crate::at(Path::new(ROOT).join("src/lib.rs"))).unwrap();
    let facade = facade_names(&lib);
    for name in [
        "exec",
        "compile",
        "Model",
        "analyse",
        "CheckReport",
        "Override",
    ] {
        assert!(facade.contains(&name.to_string()), "{name} in {facade:?}");
    }
    for name in ["ir", "sema", "syntax", "analysis", "ops", "graph", "cli"] {
        assert!(!facade.contains(&name.to_string()), "{name} in {facade:?}");
    }
    assert_eq!(
        hexa_paths("use hexa::{compile, exec::Options};\nlet m: hexa::ir::Code; // hexa::ops"),
        ["compile", "exec", "ir"]
    );
    let mut outside = Vec::new();
    // The examples, the allocation test and the fuzz harness (the fuzz crate depends on hexa
    // without the `internals` feature).
    let mut files = rust_files("examples");
    for path in [
        "tests/alloc.rs",
        "tests/counting/mod.rs",
        "tests/it/fuzz_harness.rs",
        "tests/it/random_automaton.rs",
    ] {
        let text = std::fs::read_to_string(crate::at(Path::new(ROOT).join(path))).unwrap();
        files.push((path.to_string(), text));
    }
    for (path, text) in files {
        for name in hexa_paths(&text) {
            if !facade.contains(&name) {
                outside.push(format!("{path}: hexa::{name}"));
            }
        }
    }
    assert!(
        outside.is_empty(),
        "behind the facade:\n{}",
        outside.join("\n")
    );
}
