//! Tidy: the invariants of ARCHITECTURE.md that a look at the source tree can check (as
//! rust-analyzer's `tidy` tests do): which crate may depend on which, no import cycle between a
//! crate's modules, where pest and I/O may appear, module headers, and a code map that names
//! every crate and module. Each reads the repository's own files, never a file outside it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const ROOT: &str = root!();

/// The workspace's crates as (name, directory), the facade first.
fn crates() -> Vec<(String, String)> {
    let mut v = vec![("hexa".to_string(), String::new())];
    let mut dirs: Vec<_> = std::fs::read_dir(crate::at("crates"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    dirs.sort();
    v.extend(
        dirs.into_iter()
            .map(|d| (d.clone(), format!("crates/{d}/"))),
    );
    v
}

/// The source directories of the workspace's crates: `src` (the facade) and `crates/*/src`.
fn source_dirs() -> Vec<String> {
    crates()
        .into_iter()
        .map(|(_, dir)| format!("{dir}src"))
        .collect()
}

/// Every `.rs` file of every crate's sources, as (relative path, text).
fn all_sources() -> Vec<(String, String)> {
    source_dirs().iter().flat_map(|d| rust_files(d)).collect()
}

/// A crate's normal dependencies (`[dependencies]`, not dev or build), by name.
fn dependencies(dir: &str) -> BTreeSet<String> {
    let text = std::fs::read_to_string(crate::at(format!("{dir}Cargo.toml"))).unwrap();
    let manifest: toml::Table = toml::from_str(&text).unwrap();
    manifest
        .get("dependencies")
        .and_then(|d| d.as_table())
        .map(|t| t.keys().cloned().collect())
        .unwrap_or_default()
}

/// The layers: each crate of the workspace and the crates of it that it may depend on. The
/// facade has no command-line crate below it; only the binary reaches everything.
const LAYERS: &[(&str, &[&str])] = &[
    ("hexa-diag", &[]),
    ("hexa-syntax", &["hexa-diag"]),
    ("hexa-core", &["hexa-diag", "hexa-syntax"]),
    ("hexa-exec", &["hexa-diag", "hexa-syntax", "hexa-core"]),
    (
        "hexa-check",
        &["hexa-diag", "hexa-syntax", "hexa-core", "hexa-exec"],
    ),
    ("hexa-robot", &[]),
    (
        "hexa-sim",
        &[
            "hexa-diag",
            "hexa-syntax",
            "hexa-core",
            "hexa-exec",
            "hexa-robot",
        ],
    ),
    (
        "hexa",
        &[
            "hexa-diag",
            "hexa-syntax",
            "hexa-core",
            "hexa-exec",
            "hexa-check",
            "hexa-robot",
            "hexa-sim",
        ],
    ),
    (
        "hexa-cli",
        &[
            "hexa",
            "hexa-diag",
            "hexa-syntax",
            "hexa-core",
            "hexa-exec",
            "hexa-check",
            "hexa-robot",
            "hexa-sim",
        ],
    ),
    // The Python package: on the facade alone, no CLI crate.
    ("hexa-py", &["hexa"]),
];

/// What only the binary links: the command line, the language server, the progress bar, the
/// signal handler and `anyhow` (library errors are typed).
const CLI_ONLY: &[&str] = &[
    "clap",
    "clap_complete",
    "lsp-server",
    "lsp-types",
    "indicatif",
    "ctrlc",
    "anyhow",
];

/// ARCHITECTURE.md: the crate graph is the layering. Every crate depends only on the crates
/// below it in `LAYERS`, only `hexa-syntax` links pest, only `hexa-cli` links what `CLI_ONLY`
/// names, and nothing the facade depends on, however far down, links those either.
#[test]
fn tidy_the_crates_depend_only_on_the_layers_below() {
    let crates = crates();
    let layer = |name: &str| -> BTreeSet<String> {
        let (_, below) = LAYERS
            .iter()
            .find(|(n, _)| *n == name)
            .unwrap_or_else(|| panic!("{name} is not in LAYERS"));
        below.iter().map(|s| s.to_string()).collect()
    };
    let mut deps = BTreeMap::new();
    let mut bad = Vec::new();
    for (name, dir) in &crates {
        let d = dependencies(dir);
        let ours: BTreeSet<String> = d
            .iter()
            .filter(|n| n.starts_with("hexa"))
            .cloned()
            .collect();
        for n in ours.difference(&layer(name)) {
            bad.push(format!(
                "{name} depends on {n}, which LAYERS does not allow"
            ));
        }
        for n in &d {
            if n.starts_with("pest") && name != "hexa-syntax" {
                bad.push(format!("{name} links {n}: only hexa-syntax may"));
            }
            if CLI_ONLY.contains(&n.as_str()) && name != "hexa-cli" {
                bad.push(format!("{name} links {n}: only hexa-cli may"));
            }
        }
        deps.insert(name.clone(), ours);
    }
    assert_eq!(crates.len(), LAYERS.len(), "LAYERS names every crate");
    // What the facade pulls in, however far down, is free of the binary's crates.
    let mut seen = BTreeSet::new();
    let mut todo = vec!["hexa".to_string()];
    while let Some(c) = todo.pop() {
        if seen.insert(c.clone()) {
            todo.extend(deps[&c].iter().cloned());
        }
    }
    assert!(!seen.contains("hexa-cli"), "{seen:?}");
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The top-level modules of a crate whose sources are `files`, and which of them each uses
/// (through `crate::NAME` or, in a top-level file, `super::NAME`; a name the crate's root
/// re-exports from a module counts as that module). The root itself (`lib.rs`, `main.rs`),
/// which declares the modules and re-exports them, is not among them: a module may use what its
/// crate's root defines.
fn module_graph(files: &[(String, String)], src: &str) -> BTreeMap<String, BTreeSet<String>> {
    let top = |path: &str| -> Option<String> {
        let rel = path.strip_prefix(src)?.trim_start_matches('/');
        let first = rel.split('/').next()?;
        let name = first.trim_end_matches(".rs");
        (name != "lib" && name != "main").then(|| name.to_string())
    };
    let modules: BTreeSet<String> = files.iter().filter_map(|(p, _)| top(p)).collect();
    // The root's re-exports: `pub use MODULE::{A, B}` makes `crate::A` a use of MODULE.
    let mut reexported: BTreeMap<String, String> = BTreeMap::new();
    for (p, text) in files {
        if top(p).is_some() {
            continue;
        }
        for line in text.lines().map(code_of) {
            let Some(used) = line.trim().strip_prefix("pub use ") else {
                continue;
            };
            let (module, list) = used.split_once("::").unwrap_or((used, ""));
            let module = module.trim();
            if !modules.contains(module) {
                continue;
            }
            let list = list.trim_end_matches(';');
            let list = list.trim_start_matches('{').trim_end_matches('}');
            for part in list.split(',') {
                let name = part
                    .rsplit(" as ")
                    .next()
                    .unwrap()
                    .rsplit("::")
                    .next()
                    .unwrap();
                reexported.insert(name.trim().to_string(), module.to_string());
            }
        }
    }
    let mut graph: BTreeMap<String, BTreeSet<String>> = modules
        .iter()
        .map(|m| (m.clone(), BTreeSet::new()))
        .collect();
    for (p, text) in files {
        let Some(from) = top(p) else { continue };
        let top_level = !p[src.len()..].trim_start_matches('/').contains('/');
        let mut prefixes = vec!["crate::"];
        if top_level {
            prefixes.push("super::");
        }
        for line in text.lines().map(code_of) {
            for prefix in &prefixes {
                for (at, _) in line.match_indices(prefix) {
                    let before = line[..at].chars().next_back();
                    if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                        continue;
                    }
                    let rest = &line[at + prefix.len()..];
                    let names: Vec<&str> = match rest.strip_prefix('{') {
                        Some(list) => list[..list.find('}').unwrap_or(list.len())]
                            .split(',')
                            .map(|n| n.trim().split("::").next().unwrap())
                            .collect(),
                        None => {
                            let end = rest
                                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                                .unwrap_or(rest.len());
                            vec![&rest[..end]]
                        }
                    };
                    for name in names {
                        let to = if modules.contains(name) {
                            Some(name.to_string())
                        } else {
                            reexported.get(name).cloned()
                        };
                        if let Some(to) = to.filter(|t| *t != from) {
                            graph.get_mut(&from).unwrap().insert(to);
                        }
                    }
                }
            }
        }
    }
    graph
}

/// A cycle in `graph`, as its modules in order, if there is one.
fn cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == m) {
            return Some(path[i..].to_vec());
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.to_string());
        for next in &graph[m] {
            if let Some(c) = visit(next, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|m| visit(m, graph, &mut Vec::new(), &mut done))
}

#[test]
fn tidy_the_module_graph_sees_uses_and_cycles() {
    let files = [
        (
            "c/src/lib.rs".to_string(),
            "pub mod a;\npub use b::{Thing, other as Other};\n".to_string(),
        ),
        (
            "c/src/a.rs".to_string(),
            "use crate::b::X; use super::Thing;\n".to_string(),
        ),
        (
            "c/src/b/mod.rs".to_string(),
            "use crate::{a, c::Y}; // crate::d\n".to_string(),
        ),
        (
            "c/src/b/inner.rs".to_string(),
            "use super::Z; use crate::Other;\n".to_string(),
        ),
        (
            "c/src/c.rs".to_string(),
            "fn f() { hexa_core::crate::a(); }\n".to_string(),
        ),
    ];
    let g = module_graph(&files, "c/src");
    let set = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<BTreeSet<_>>();
    assert_eq!(g["a"], set(&["b"]));
    assert_eq!(g["b"], set(&["a", "c"]));
    assert_eq!(g["c"], set(&[]));
    assert_eq!(cycle(&g), Some(vec!["a".to_string(), "b".to_string()]));
}

/// ARCHITECTURE.md: no import cycle between the top-level modules of a crate (a module's own
/// submodules are part of it).
#[test]
fn tidy_no_crate_has_an_import_cycle_between_its_modules() {
    let mut found = Vec::new();
    for (name, dir) in crates() {
        let src = format!("{dir}src");
        let graph = module_graph(&rust_files(&src), &src);
        if let Some(c) = cycle(&graph) {
            found.push(format!("{name}: {}", c.join(" -> ")));
        }
    }
    assert!(found.is_empty(), "import cycles:\n{}", found.join("\n"));
}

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

/// ARCHITECTURE.md: `hexa-syntax` is the only crate that knows pest.
#[test]
fn tidy_only_syntax_names_pest() {
    let found = uses(
        &all_sources(),
        |p| p.starts_with("crates/hexa-syntax/"),
        &["pest", "pest_derive"],
    );
    assert!(
        found.is_empty(),
        "pest outside crates/hexa-syntax/:\n{}",
        found.join("\n")
    );
}

/// ARCHITECTURE.md: the library does no I/O; only `hexa-cli` (and the Python package,
/// `hexa-py`, a front end too) prints, reads files, exits and looks at the environment, and the
/// facade's `input` reads the files the two are given, each kind within its limit. `std::io::Write` is not on the list: the library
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
    // The front ends: the binary, and the Python package, which reads the files its caller
    // names (a study's automata and worlds); and the reader both read them through.
    let front = |p: &str| {
        p.starts_with("crates/hexa-cli/") || p.starts_with("crates/hexa-py/") || p == "src/input.rs"
    };
    let found = uses(&all_sources(), front, IO);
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
    for dir in source_dirs()
        .iter()
        .map(String::as_str)
        .chain(["tests/it", "benches"])
    {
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

/// ARCHITECTURE.md's code map has an entry per crate, `` `crates/NAME/` `` (the facade's is
/// `` `src/` ``), that names each of its modules as `` `NAME` ``, `` `PARENT::NAME` `` or
/// `` `NAME.rs` ``.
#[test]
fn tidy_the_code_map_names_every_crate_and_module() {
    let arch = std::fs::read_to_string(crate::at("ARCHITECTURE.md")).unwrap();
    let map = arch.split("## Code map").nth(1).expect("a code map");
    let map = &map[..map.find("\n## ").unwrap_or(map.len())];
    let entries: Vec<&str> = map.split("\n- ").skip(1).collect();
    let mut missing = Vec::new();
    for (name, dir) in crates() {
        let head = if dir.is_empty() {
            "src/".to_string()
        } else {
            dir.clone()
        };
        let Some(e) = entries.iter().find(|e| e.starts_with(&format!("`{head}`"))) else {
            missing.push(format!("{name} ({head})"));
            continue;
        };
        for (path, _) in rust_files(&format!("{dir}src")) {
            let p = Path::new(&path);
            let module = p.file_stem().unwrap().to_str().unwrap();
            let parent = p.parent().unwrap().file_name().unwrap().to_str().unwrap();
            if ["lib", "main", "mod"].contains(&module) {
                continue;
            }
            let named = e.contains(&format!("`{module}`"))
                || e.contains(&format!("`{parent}::{module}`"))
                || e.contains(&format!("`{module}.rs`"));
            if !named {
                missing.push(path);
            }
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
        "src", "crates", "tests", "benches", "examples", "automata", "docs", "grammar",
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

/// The `pub` fields of `pub struct NAME` in `src`.
fn pub_fields(src: &str, name: &str) -> Vec<String> {
    let start = src
        .find(&format!("pub struct {name} {{"))
        .unwrap_or_else(|| panic!("no `pub struct {name}`"));
    let body = &src[start..];
    let body = &body[..body.find("\n}").unwrap()];
    body.lines()
        .filter_map(|l| l.trim().strip_prefix("pub "))
        .filter_map(|l| l.split_once(':').map(|(f, _)| f.trim().to_string()))
        .collect()
}

/// What `text` reads of a `model.` or `code.` (by those names, or `self.model.`) that is no
/// method call: the fields it reads.
fn fields_read(text: &str, receiver: &str) -> Vec<String> {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = Vec::new();
    for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
        let pat = format!("{receiver}.");
        for (i, _) in line.match_indices(&pat) {
            if line[..i].chars().next_back().is_some_and(ident) {
                continue;
            }
            let rest = &line[i + pat.len()..];
            let name: String = rest.chars().take_while(|&c| ident(c)).collect();
            if !name.is_empty() && !rest[name.len()..].starts_with('(') {
                out.push(name);
            }
        }
    }
    out
}

/// src/lib.rs ("What is API"): an embedder reads a `Model` and a `Compiled` through their
/// methods, not their fields, which are the layers' own; the examples, the allocation tests and
/// the fuzz harness do (a model by the name `model`, its code by `code`).
#[test]
fn tidy_embedders_read_a_model_and_its_code_through_methods() {
    let read = |p: &str| std::fs::read_to_string(crate::at(Path::new(ROOT).join(p))).unwrap();
    let model = pub_fields(&read("crates/hexa-core/src/sema/model.rs"), "Model");
    let code = pub_fields(&read("crates/hexa-core/src/ir/mod.rs"), "Compiled");
    assert!(model.contains(&"behaviours".to_string()) && code.contains(&"initial".to_string()));
    assert_eq!(
        fields_read(
            "let n = model.behaviours[code.initial().index()].name; model.edge_label(e)",
            "model"
        ),
        ["behaviours"]
    );
    let mut files = rust_files("examples");
    for path in [
        "tests/alloc.rs",
        "tests/alloc_cli.rs",
        "tests/it/fuzz_harness.rs",
        "tests/it/random_automaton.rs",
    ] {
        files.push((path.to_string(), read(path)));
    }
    let mut read_fields = Vec::new();
    for (path, text) in &files {
        for (receiver, fields) in [("model", &model), ("code", &code)] {
            for f in fields_read(text, receiver) {
                if fields.contains(&f) {
                    read_fields.push(format!("{path}: {receiver}.{f}"));
                }
            }
        }
    }
    assert!(
        read_fields.is_empty(),
        "fields read:\n{}",
        read_fields.join("\n")
    );
}

/// The repository paths that `text` cites: words with a `/` (or a top-level file's name) that
/// end in one of the project's file kinds, without a placeholder in capitals (`FILE.csv`,
/// `DIR/NAME.ha`), a glob or a URL. A path in double quotes is a value (a test's file that must
/// not exist, an example's input), not a citation.
fn cited_paths(text: &str) -> Vec<String> {
    let unquoted: String = text
        .lines()
        .map(|line| line.split('"').step_by(2).collect::<Vec<_>>().join(" "))
        .collect::<Vec<_>>()
        .join("\n");
    let text = unquoted.as_str();
    const KINDS: &[&str] = &[
        ".rs", ".md", ".ha", ".toml", ".pest", ".html", ".sh", ".svg", ".json", ".scen", ".map",
    ];
    const TOP: &[&str] = &["README.md", "ARCHITECTURE.md", "Cargo.toml"];
    let mut found = Vec::new();
    let is_path_char = |c: char| c.is_alphanumeric() || "_-./".contains(c);
    for word in text.split(|c: char| !is_path_char(c)) {
        let word = word.trim_start_matches("./").trim_end_matches('.');
        const DIRS: &[&str] = &[
            "src/",
            "crates/",
            "tests/",
            "docs/",
            "examples/",
            "automata/",
            "benches/",
            "grammar/",
        ];
        let directory = word.ends_with('/') && DIRS.iter().any(|d| word.starts_with(d));
        if !KINDS.iter().any(|k| word.ends_with(k)) && !directory {
            continue;
        }
        let top_level = TOP.contains(&word);
        if !(word.contains('/') || top_level)
            || word.starts_with('/')
            || word.starts_with('.')
            || word.contains("//")
            || word
                .split('/')
                .any(|part| part.chars().any(|c| c.is_ascii_uppercase()) && !TOP.contains(&part))
        {
            continue;
        }
        found.push(word.to_string());
    }
    found
}

#[test]
fn tidy_cited_paths_are_read_as_paths() {
    let text = "see `crates/hexa-core/src/ir/mod.rs` and docs/paper.md. FILE.csv, out/RUN.csv, \
                README.md, https://example.org/x.md, ./automata/a.ha, /tmp/x.ha, docs/*.md, \
                import = \"maps/arena.map\", the checker (src/analysis/), out/";
    assert_eq!(
        cited_paths(text),
        [
            "crates/hexa-core/src/ir/mod.rs",
            "docs/paper.md",
            "README.md",
            "automata/a.ha",
            "docs/",
            "src/analysis/",
        ]
    );
}

/// Every path that the docs, the comments and the manifests cite exists (relative to the
/// repository, or to the citing file's directory for a Markdown link).
#[test]
fn tidy_every_cited_path_exists() {
    let mut files = Vec::new();
    for dir in [
        "src", "crates", "tests", "benches", "examples", "docs", "automata", ".ci",
    ] {
        files.extend(text_files(dir, |p| {
            p.extension()
                .is_some_and(|x| ["rs", "md", "ha", "toml", "sh"].contains(&x.to_str().unwrap()))
                || p.file_name().is_some_and(|n| n == "run")
        }));
    }
    for doc in ["README.md", "ARCHITECTURE.md", "Cargo.toml"] {
        files.push((
            doc.to_string(),
            std::fs::read_to_string(crate::at(doc)).unwrap(),
        ));
    }
    let mut missing = Vec::new();
    for (path, text) in files.iter().filter(|(p, _)| p != "tests/it/tidy.rs") {
        let dir = Path::new(path).parent().unwrap();
        for cited in cited_paths(text) {
            let exists = crate::at(&cited).exists() || crate::at(dir.join(&cited)).exists();
            if !exists {
                missing.push(format!("{path}: {cited}"));
            }
        }
    }
    missing.sort();
    missing.dedup();
    assert!(
        missing.is_empty(),
        "cited but not there:\n{}",
        missing.join("\n")
    );
}

/// ARCHITECTURE.md: ports belong to plants. The layers below the robot plant name none of the
/// hexapod's ports in their code (a comment may mention one as an example).
#[test]
fn tidy_the_generic_layers_name_no_hexapod_port() {
    let names: Vec<String> = hexa_sim::ports::hexapod()
        .iter()
        .map(|(_, decl)| decl.name.clone())
        .collect();
    assert!(names.iter().any(|n| n == "robot.reference"), "{names:?}");
    let files: Vec<(String, String)> = ["hexa-core", "hexa-exec", "hexa-check"]
        .iter()
        .flat_map(|c| rust_files(&format!("crates/{c}/src")))
        .collect();
    let words: Vec<&str> = names.iter().map(String::as_str).collect();
    let found = uses(&files, |_| false, &words);
    assert!(
        found.is_empty(),
        "hexapod ports below hexa-sim:\n{}",
        found.join("\n")
    );
}
