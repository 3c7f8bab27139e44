//! The editor set-up of `editors/vscode/`: its JSON files are valid JSON, the extension starts
//! `hexa lsp` for `.ha` files, and its TextMate grammar highlights every keyword of the language
//! (`syntax::KEYWORDS`, the one list), every built-in function and name, and the ports.

use serde_json::Value;
use std::path::Path;

const DIR: &str = concat!(root!(), "/editors/vscode");

fn json(file: &str) -> Value {
    let text = std::fs::read_to_string(crate::at(Path::new(DIR).join(file)))
        .unwrap_or_else(|e| panic!("{file}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{file} is not valid JSON: {e}"))
}

/// Every `match` and `begin` regex of the grammar, anywhere in it.
fn regexes(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, v) in m {
                match (k.as_str(), v) {
                    ("match" | "begin", Value::String(s)) => out.push(s.clone()),
                    _ => regexes(v, out),
                }
            }
        }
        Value::Array(a) => a.iter().for_each(|v| regexes(v, out)),
        _ => {}
    }
}

/// The words of the grammar's `\b(a|b|c)` alternations.
fn words(grammar: &Value) -> Vec<String> {
    let mut res = Vec::new();
    regexes(grammar, &mut res);
    let mut out = Vec::new();
    for r in res {
        for group in r.split("\\b(").skip(1) {
            let inner = group.split(')').next().unwrap();
            out.extend(inner.split('|').map(str::to_string));
        }
    }
    out
}

#[test]
fn editors_the_json_files_are_valid_and_start_hexa_lsp_for_ha_files() {
    let package = json("package.json");
    json("language-configuration.json");
    let grammar = json("syntaxes/ha.tmLanguage.json");
    let lang = &package["contributes"]["languages"][0];
    assert_eq!(lang["extensions"][0], ".ha");
    assert_eq!(lang["configuration"], "./language-configuration.json");
    let g = &package["contributes"]["grammars"][0];
    assert_eq!(g["path"], "./syntaxes/ha.tmLanguage.json");
    assert_eq!(g["scopeName"], grammar["scopeName"]);
    assert!(package["dependencies"]["vscode-languageclient"].is_string());
    assert_eq!(package["main"], "./extension.js");
    let js = std::fs::read_to_string(crate::at(Path::new(DIR).join("extension.js"))).unwrap();
    assert!(js.contains("['lsp'"), "the extension starts `hexa lsp`");
    assert!(
        js.contains("'server.path'")
            && package["contributes"]["configuration"]["properties"]["hexa.server.path"]
                .is_object()
    );
    // `npm install` fills node_modules/, which is not committed.
    let ignored = std::fs::read_to_string(crate::at(Path::new(DIR).join(".gitignore"))).unwrap();
    assert!(ignored.lines().any(|l| l.trim() == "node_modules/"));
}

#[test]
fn editors_the_textmate_grammar_has_every_keyword_function_and_built_in_name() {
    let grammar = json("syntaxes/ha.tmLanguage.json");
    let words = words(&grammar);
    let missing: Vec<&str> = hexa_syntax::KEYWORDS
        .iter()
        .chain(hexa_syntax::CONTEXTUAL_KEYWORDS)
        .copied()
        .chain(hexa_core::ops::Func::ALL.iter().map(|f| f.name()))
        .chain(hexa_core::sema::BUILTIN_NAMES)
        .chain(["real", "vec2", "bool"])
        .filter(|w| !words.iter().any(|x| x == w))
        .collect();
    assert!(
        missing.is_empty(),
        "not in editors/vscode/syntaxes/ha.tmLanguage.json: {missing:?}"
    );
    for (_, port) in hexa::sim::ports::hexapod().iter() {
        let root = port.name.split('.').next().unwrap();
        assert!(words.iter().any(|w| w == root), "port {}", port.name);
    }
    // And nothing the grammar calls a keyword is not one of the language's.
    let keyword = grammar["repository"]["keyword"]["patterns"]
        .as_array()
        .unwrap();
    for p in keyword {
        let w = self::words(p);
        for w in w {
            assert!(
                hexa_syntax::KEYWORDS.contains(&w.as_str()),
                "`{w}` is no keyword"
            );
        }
    }
}

#[test]
fn editors_names_take_scopes_that_themes_colour_in_declarations_edges_and_initial() {
    for file in ["LICENSE", "LICENSE-APACHE", ".vscodeignore"] {
        assert!(Path::new(DIR).join(file).is_file(), "{file}");
    }
    let ignore = std::fs::read_to_string(crate::at(Path::new(DIR).join(".vscodeignore"))).unwrap();
    assert!(
        !ignore
            .lines()
            .any(|l| ["node_modules", "node_modules/", "node_modules/**"].contains(&l.trim())),
        "the package keeps vscode-languageclient"
    );

    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a.ha");
    let text = "automaton bounce\nparam g = 9.81\ninput p: vec2 from robot.reference\n\
                var h: real = 1\nlet k = g * 2\nguard ground = h <= 0\n\
                behaviour fall { der h = -k }\nbehaviour rest { der h = 0 }\ninitial fall\n\
                fall -> rest when ground\nany -> fall when t > 1\n";
    std::fs::write(&file, text).unwrap();
    let scopes = std::process::Command::new("node")
        .arg(crate::at(
            Path::new(root!()).join("tests/it/vscode/scopes.js"),
        ))
        .arg(crate::at(
            Path::new(DIR).join("syntaxes/ha.tmLanguage.json"),
        ))
        .arg(&file)
        .output();
    let Ok(out) = scopes else {
        println!("skipped: no `node` to apply the grammar with");
        return;
    };
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pieces: Vec<(u64, String, String)> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let scope = |line: u64, text: &str| {
        pieces
            .iter()
            .filter(|p| p.0 == line && p.1 == text)
            .map(|p| p.2.as_str())
            .collect::<Vec<_>>()
    };
    let behaviour = "entity.name.function.behaviour.ha";
    assert_eq!(scope(0, "bounce"), ["entity.name.type.automaton.ha"]);
    assert_eq!(scope(1, "g"), ["variable.other.constant.param.ha"]);
    assert_eq!(scope(2, "p"), ["variable.other.property.port.ha"]);
    assert_eq!(scope(3, "h"), ["variable.other.var.ha"]);
    assert_eq!(scope(4, "k"), ["variable.other.constant.let.ha"]);
    assert_eq!(scope(5, "ground"), ["entity.name.function.guard.ha"]);
    assert_eq!(scope(6, "fall"), [behaviour]);
    assert_eq!(scope(8, "fall"), [behaviour], "initial");
    assert_eq!(scope(9, "fall"), [behaviour], "an edge's source");
    assert_eq!(scope(9, "rest"), [behaviour], "an edge's target");
    assert_eq!(scope(9, "when"), ["keyword.control.ha"]);
    assert_eq!(scope(10, "any"), ["keyword.control.ha"]);
    assert_eq!(scope(10, "fall"), [behaviour]);
    assert_eq!(scope(2, "robot.reference"), ["support.variable.port.ha"]);
}
