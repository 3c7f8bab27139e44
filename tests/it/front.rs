//! The front end: parsing, checking, diagnostics, the behaviour graph, and the CLI commands
//! `check` and `graph`. The snapshot cases live in `tests/ui/`.

use crate::cli::{run as hexa, temp_file};
use hexa::config::{Config, Render, Request, Sources};
use hexa::diag::Code;
use hexa_core::sema::model::{Source, TExprKind, Value};
use hexa_syntax::ast::Type;

fn load_clean(path: &str) -> hexa_core::sema::model::Model {
    let src = std::fs::read_to_string(crate::at(path)).unwrap();
    let loaded = hexa::load(&src, &[]);
    assert!(
        loaded.diagnostics.is_empty(),
        "{path}: {:#?}",
        loaded.diagnostics
    );
    loaded.model.expect("a clean file gives a model")
}

// The language's two introductory examples are the repository's `automata/navigation.ha` and
// `examples/findings/bouncing_ball.ha`; the tests below read them from there and fail if they are
// missing.

#[test]
fn front_navigation_example_builds_the_model_language_md_describes() {
    let m = load_clean("automata/navigation.ha");
    assert_eq!(m.name, "navigation");
    // The paper's eight (Table 2 and the thresholds), and `settle`, this file's one addition.
    assert_eq!(m.params.len(), 9);
    assert!(m.params.iter().any(|p| p.name == "settle"));
    assert_eq!(m.behaviours.len(), 5);
    assert_eq!(m.edges.len(), 10);
    assert_eq!(m.edges[0].source, Source::Any);
    assert_eq!(m.behaviours[m.initial.index()].name, "goal_attraction");
    // Checked against the hexapod's ports: it drives the robot.
    assert_eq!(*m.ports, **hexa::sim::ports::hexapod());
    assert!(m.output_for(hexa::sim::ports::REFERENCE_VELOCITY).is_some());
    assert_eq!(
        m.inputs[m.input_for(hexa::sim::ports::DETECTED).unwrap().index()].ty,
        Type::Bool
    );
    // `progress` holds one `entry(...)`.
    assert_eq!(m.entries.len(), 1);
    let zeta = m.params.iter().find(|p| p.name == "zeta").unwrap();
    assert_eq!(zeta.value, Value::Real(10000.0));
    // Definitions refer only to earlier ones.
    for (i, l) in m.lets.iter().enumerate() {
        l.value.walk(&mut |e| {
            if let TExprKind::Let(id) = e.kind {
                assert!(id.index() < i, "{} uses a later definition", l.name);
            }
        });
    }
}

#[test]
fn front_bouncing_ball_example_builds_its_model() {
    let m = load_clean("examples/findings/bouncing_ball.ha");
    assert_eq!(m.vars.len(), 2);
    assert_eq!(m.behaviours[0].flows.len(), 2);
    assert_eq!(m.behaviours[0].invariants.len(), 1);
    assert_eq!(m.edges[0].resets.len(), 1);
    assert!(!m.binds_ports());
}

/// Every automaton of `automata/` (the behaviour sets) and of `examples/findings/` (the
/// demonstrations of a finding: their warnings are the analysis's, not the front end's) loads
/// without a diagnostic.
#[test]
fn front_every_automaton_checks_clean() {
    for (dir, expected) in [
        ("automata", &["navigation.ha", "thermostat.ha"][..]),
        (
            "examples/findings",
            &["bouncing_ball.ha", "hard_switch.ha"][..],
        ),
    ] {
        let mut found = Vec::new();
        for entry in std::fs::read_dir(crate::at(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "ha") {
                load_clean(path.to_str().unwrap());
                found.push(path.file_name().unwrap().to_str().unwrap().to_string());
            }
        }
        for name in expected {
            assert!(found.iter().any(|f| f == name), "{dir}/{name} is missing");
        }
    }
}

// ---- the snapshot cases in tests/ui ---------------------------------------------------------------

/// Each `tests/ui/NAME.ha` is checked (with the overrides listed in `NAME.set`, one a line) and
/// its findings are compared with `NAME.stderr` (human) and `NAME.jsonl` (JSON). `HEXA_BLESS=1`
/// rewrites the expected files.
#[test]
fn front_ui_snapshots() {
    let bless = std::env::var_os("HEXA_BLESS").is_some_and(|v| v == "1");
    let dir = std::path::Path::new("tests/ui");
    let mut cases: Vec<_> = std::fs::read_dir(crate::at(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ha"))
        .collect();
    cases.sort();
    assert!(!cases.is_empty());
    let mut failures = Vec::new();
    for case in &cases {
        let src = std::fs::read_to_string(crate::at(case)).unwrap();
        let set_file = case.with_extension("set");
        let overrides: Vec<hexa::Override> = std::fs::read_to_string(crate::at(&set_file))
            .map(|s| s.lines().map(|l| l.parse().unwrap()).collect())
            .unwrap_or_default();
        // Through the configuration, as `hexa check --set` does: an override's error is shown
        // on the command line, where its value came from.
        let request = Request {
            automaton: &src,
            set: &overrides,
            ..Request::default()
        };
        let config = Config::resolve(&request).unwrap();
        let name = format!("tests/ui/{}", case.file_name().unwrap().to_str().unwrap());
        let sources = Sources {
            automaton: (&name, &src),
            scenario: None,
            verbose: false,
        };
        let diagnostics = &config.loaded.diagnostics;
        let human = sources.render(&config, diagnostics, Render::Human { color: false }, |_| {
            true
        });
        let human = format!("{human}exit: {:?}\n", config.outcome(false));
        let json = sources.render(&config, diagnostics, Render::Json, |_| true);
        for (ext, actual) in [("stderr", human), ("jsonl", json)] {
            let path = case.with_extension(ext);
            if bless {
                std::fs::write(&path, &actual).unwrap();
                continue;
            }
            match std::fs::read_to_string(crate::at(&path)) {
                Ok(expected) if expected == actual => {}
                Ok(expected) => failures.push(format!(
                    "{}: differs\n--- expected\n{expected}\n--- actual\n{actual}",
                    path.display()
                )),
                Err(_) => failures.push(format!(
                    "{}: missing (run with HEXA_BLESS=1)",
                    path.display()
                )),
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every code the front end reports (`Code::is_front_end`) has a case that produces it; the
/// `_clean`, `_default`, `_free` and `_override` cases produce no error.
#[test]
fn front_ui_cases_cover_every_code() {
    let mut seen = std::collections::HashSet::new();
    let mut clean_ok = 0;
    for e in std::fs::read_dir(crate::at("tests/ui")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|e| e != "ha") {
            continue;
        }
        let src = std::fs::read_to_string(crate::at(&p)).unwrap();
        let overrides: Vec<hexa::Override> =
            std::fs::read_to_string(crate::at(p.with_extension("set")))
                .map(|s| s.lines().map(|l| l.parse().unwrap()).collect())
                .unwrap_or_default();
        let request = Request {
            automaton: &src,
            set: &overrides,
            ..Request::default()
        };
        let config = Config::resolve(&request).unwrap();
        let loaded = &config.loaded;
        let stem = p.file_stem().unwrap().to_str().unwrap();
        if ["_clean", "_default", "_free", "_override"]
            .iter()
            .any(|s| stem.ends_with(s))
        {
            assert!(
                loaded.diagnostics.is_empty(),
                "{stem}: {:#?}",
                loaded.diagnostics
            );
            clean_ok += 1;
        }
        seen.extend(loaded.diagnostics.iter().map(|d| d.code));
        seen.extend(config.problems.iter().map(|l| l.diagnostic.code));
    }
    for code in Code::ALL.iter().filter(|c| c.is_front_end()) {
        assert!(seen.contains(code), "no ui case produces `{code}`");
    }
    assert!(clean_ok >= 5);
}

// ---- syntax errors: positions and messages --------------------------------------------------------

fn first_error(src: &str) -> (String, String) {
    let (_, diags) = hexa_syntax::parse(src);
    let d = diags.first().expect("a syntax error");
    let (l, c) = hexa::diag::line_col(src, d.span.start as usize);
    (format!("{l}:{c}"), d.message.clone())
}

#[test]
fn front_syntax_errors_speak_the_language_of_the_file() {
    let e = first_error("automaton a\nbehaviour b { }\nb -> b whan true\n");
    assert_eq!(
        e,
        (
            "3:8".into(),
            "expected `when` after the edge's target, found `whan`".into()
        )
    );
    let e = first_error("automaton a\nparam x =\n");
    assert_eq!(
        e,
        (
            "3:1".into(),
            "expected an expression, found the end of the file".into()
        )
    );
    let e = first_error("automaton a\nb -> c when x < y < z\n");
    assert_eq!(e.1, "comparisons do not chain");
    let e = first_error("param x = 1\n");
    assert_eq!(
        e,
        (
            "1:1".into(),
            "expected `automaton NAME` at the start of the file, found `param`".into()
        )
    );
    let (_, diags) = hexa_syntax::parse("");
    assert_eq!(diags[0].message, "the file is empty");
}

#[test]
fn front_byte_order_mark_and_crlf_are_blanks() {
    let src = "\u{feff}automaton a\r\nvar x: real = 0\r\nbehaviour m {\r\n\tder x = 1\r\n}\r\ninitial m\r\n";
    let loaded = hexa::load(src, &[]);
    assert!(loaded.diagnostics.is_empty(), "{:?}", loaded.diagnostics);
}

#[test]
fn front_every_syntax_error_is_reported_not_only_the_first() {
    let src = "automaton a\nparam = 1\nparam y = 2\nlet z = (1\nlet w = 3\nvar q real = 0\n";
    let (file, diags) = hexa_syntax::parse(src);
    assert_eq!(diags.len(), 3, "{diags:#?}");
    // The good items between the bad ones are kept.
    assert_eq!(file.unwrap().items.len(), 2);
}

#[test]
fn front_precedence_and_associativity_follow_the_table() {
    use hexa_syntax::ast::{BinaryOp, ExprKind, Item, UnaryOp};
    let (file, diags) = hexa_syntax::parse(
        "automaton a\nlet e = -2 ^ 3 ^ 2 - 1 - 1\nguard g = not a < b and c or d\n",
    );
    assert!(diags.is_empty(), "{diags:#?}");
    let items = file.unwrap().items;
    let Item::Let(l) = &items[0] else { panic!() };
    // ((-(2 ^ (3 ^ 2))) - 1) - 1
    let ExprKind::Binary {
        op: BinaryOp::Sub,
        lhs,
        ..
    } = &l.value.kind
    else {
        panic!("{:?}", l.value)
    };
    let ExprKind::Binary {
        op: BinaryOp::Sub,
        lhs,
        ..
    } = &lhs.kind
    else {
        panic!()
    };
    let ExprKind::Unary {
        op: UnaryOp::Neg,
        operand,
    } = &lhs.kind
    else {
        panic!()
    };
    let ExprKind::Binary {
        op: BinaryOp::Pow,
        rhs,
        ..
    } = &operand.kind
    else {
        panic!()
    };
    assert!(matches!(
        rhs.kind,
        ExprKind::Binary {
            op: BinaryOp::Pow,
            ..
        }
    ));
    let Item::Guard(g) = &items[1] else { panic!() };
    // ((not (a < b)) and c) or d
    let ExprKind::Binary {
        op: BinaryOp::Or,
        lhs,
        ..
    } = &g.value.kind
    else {
        panic!()
    };
    let ExprKind::Binary {
        op: BinaryOp::And,
        lhs,
        ..
    } = &lhs.kind
    else {
        panic!()
    };
    let ExprKind::Unary {
        op: UnaryOp::Not,
        operand,
    } = &lhs.kind
    else {
        panic!()
    };
    assert!(matches!(
        operand.kind,
        ExprKind::Binary {
            op: BinaryOp::Lt,
            ..
        }
    ));
}

// ---- bad input: depth, time, no panics ------------------------------------------------------------

fn load_in_small_stack(src: String) -> hexa::Loaded {
    // The default stack of a test thread is 2 MiB; ask for that explicitly so the bound holds.
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || hexa::load(&src, &[]))
        .unwrap()
        .join()
        .expect("the front end must not panic or overflow")
}

#[test]
fn front_deep_nesting_is_a_syntax_error_not_an_overflow() {
    // Its speed is measured in `benches/frontend.rs` (`deep_nesting`), not here: a wall-clock
    // bound fails on a loaded machine.
    let n = 100_000;
    let cases = [
        format!(
            "automaton d\nparam x = {}1{}\n",
            "(".repeat(n),
            ")".repeat(n)
        ),
        format!(
            "automaton d\nparam x = {}1{}\n",
            "[".repeat(n),
            "]".repeat(n)
        ),
        format!("automaton d\nparam x = {}1\n", "- ".repeat(n)),
        format!("automaton d\nguard g = {}true\n", "not ".repeat(n)),
        format!("automaton d\nparam x = 2{}\n", " ^ 2".repeat(n)),
        format!("automaton d\nparam x = 1{}\n", " + 1".repeat(n)),
        format!(
            "automaton d\nparam x = {}1{}\n",
            "abs(".repeat(n),
            ")".repeat(n)
        ),
        format!(
            "automaton d\nparam x = {}1{}\n",
            "if true then ".repeat(n),
            " else 2".repeat(n)
        ),
        format!(
            "automaton d\nparam x = {}1\n",
            "if true then 0 else ".repeat(n)
        ),
        format!("automaton d\nparam x = {}1\n", "if if ".repeat(n)),
    ];
    // (How fast: `benches/frontend.rs`, `deep_nesting`.)
    for src in cases {
        let loaded = load_in_small_stack(src);
        assert_eq!(loaded.outcome(false), hexa::Outcome::Malformed);
        // The syntax error, and the items that parsed checked (these files have no `initial`).
        let syntax: Vec<_> = loaded
            .diagnostics
            .iter()
            .filter(|d| d.code == Code::Syntax)
            .collect();
        assert_eq!(syntax.len(), 1, "{:#?}", loaded.diagnostics);
        assert!(syntax[0].message.contains("deep"), "{}", syntax[0].message);
    }
}

#[test]
fn front_nesting_just_inside_the_limits_is_accepted_in_a_small_stack() {
    let d = hexa_syntax::MAX_BRACKET_DEPTH - 1;
    let src = format!(
        "automaton d\nparam x = {}{}1{}\nvar y: real = x\nbehaviour m {{ der y = 1 }}\ninitial m\n",
        "abs(".repeat(d),
        "-".repeat(100),
        ")".repeat(d)
    );
    let loaded = load_in_small_stack(src);
    assert!(loaded.diagnostics.is_empty(), "{:#?}", loaded.diagnostics);
    // `if`s nest like brackets; a chain of `else if` does not nest in the parser, and it is a
    // level of the tree per link.
    let src = format!(
        "automaton d\nparam x = {}{}1{}{}\nvar y: real = x\nbehaviour m {{ der y = 1 }}\n\
         initial m\n",
        "abs(".repeat(d / 2),
        "if pi < 1 then ".repeat(d - d / 2),
        " else 2".repeat(d - d / 2),
        ")".repeat(d / 2),
    );
    let loaded = load_in_small_stack(src);
    assert!(loaded.diagnostics.is_empty(), "{:#?}", loaded.diagnostics);
    let src = format!(
        "automaton d\nvar y: real = 0\nbehaviour m {{ der y = {}1 }}\ninitial m\n",
        "if y < 1 then 0 else ".repeat(hexa_syntax::MAX_EXPR_DEPTH as usize / 2 - 1),
    );
    let loaded = load_in_small_stack(src);
    assert!(loaded.diagnostics.is_empty(), "{:#?}", loaded.diagnostics);
}

mod props {
    use proptest::prelude::*;

    fn automata() -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(crate::at("automata"))
            .unwrap()
            .map(|e| std::fs::read_to_string(crate::at(e.unwrap().path())).unwrap())
            .collect();
        v.sort();
        v
    }

    /// Applies edits to `src`: each `(op, i, j)` deletes, duplicates or swaps lines (ops 0 to 2)
    /// or tokens (ops 3 to 5; a token is a run between spaces, line breaks kept as tokens).
    fn mutate(src: &str, ops: &[(u8, usize, usize)]) -> String {
        fn edit(v: &mut Vec<String>, op: u8, i: usize, j: usize) {
            if v.is_empty() {
                return;
            }
            let (i, j) = (i % v.len(), j % v.len());
            match op % 3 {
                0 => {
                    v.remove(i);
                }
                1 => {
                    let x = v[i].clone();
                    v.insert(j, x);
                }
                _ => v.swap(i, j),
            }
        }
        let mut text = src.to_string();
        for &(op, i, j) in ops {
            if op < 3 {
                let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
                edit(&mut lines, op, i, j);
                text = lines.join("\n");
            } else {
                let mut toks: Vec<String> = Vec::new();
                for (n, line) in text.split('\n').enumerate() {
                    if n > 0 {
                        toks.push("\n".to_string());
                    }
                    toks.extend(
                        line.split(' ')
                            .filter(|t| !t.is_empty())
                            .map(str::to_string),
                    );
                }
                edit(&mut toks, op, i, j);
                text = toks.join(" ");
            }
        }
        text
    }

    #[test]
    fn front_mutations_change_the_file() {
        let src = "a b\nc d";
        assert_eq!(mutate(src, &[(0, 0, 0)]), "c d");
        assert_eq!(mutate(src, &[(2, 0, 1)]), "c d\na b");
        assert_eq!(mutate(src, &[(3, 0, 0)]), "b \n c d");
        assert_eq!(mutate(src, &[(5, 0, 4)]), "d b \n c a");
    }

    /// The exit code `hexa check` gives `src`, after checking what must hold of any input: the
    /// renderers and the graph do not panic, every span lies in the text, on character
    /// boundaries, and there is no model exactly when a finding makes the file malformed.
    fn exit_of(src: &str) -> Result<u8, TestCaseError> {
        let loaded = hexa::load(src, &[]);
        let _ = hexa::diag::render_human(&loaded.diagnostics, "x.ha", src, false);
        let _ = hexa::diag::render_json(&loaded.diagnostics, "x.ha", src);
        if let Some(m) = &loaded.model {
            let g = hexa_core::graph::BehaviourGraph::new(m);
            let _ = (g.to_dot(m), g.to_json(m));
        }
        for d in &loaded.diagnostics {
            let spans = std::iter::once(d.span).chain(d.secondary.iter().map(|l| l.span));
            for span in spans {
                let (a, b) = (span.start as usize, span.end as usize);
                prop_assert!(
                    a <= b && b <= src.len() && src.is_char_boundary(a) && src.is_char_boundary(b),
                    "{:?}: span {a}..{b} outside the {} bytes of the text",
                    d.code,
                    src.len()
                );
            }
        }
        let malformed = loaded.diagnostics.iter().any(|d| d.code.is_malformed());
        prop_assert_eq!(
            loaded.model.is_none(),
            malformed,
            "{:#?}",
            &loaded.diagnostics
        );
        let code = loaded.outcome(false) as u8;
        if code == 2 {
            // A malformed file says why.
            prop_assert!(loaded.has_errors(), "exit 2 without an error");
        }
        Ok(code)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

        /// A file begins with `automaton NAME`: text without the word is malformed (exit 2).
        #[test]
        fn front_random_strings_are_malformed_without_a_header(s in "\\PC{0,200}") {
            prop_assume!(!s.contains("automaton"));
            prop_assert_eq!(exit_of(&s)?, 2);
        }

        #[test]
        fn front_random_token_soup_never_panics(
            toks in proptest::collection::vec(prop_oneof![
                Just("automaton"), Just("a"), Just("param"), Just("="), Just("1"), Just("("),
                Just(")"), Just("["), Just("]"), Just(","), Just("->"), Just("when"), Just("do"),
                Just(":="), Just("behaviour"), Just("{"), Just("}"), Just("der"), Just("-"),
                Just("^"), Just("not"), Just("within"), Just("=="), Just("entry"), Just("\n"),
                Just("initial"), Just("any"), Just("var"), Just(":"), Just("real"), Just("\""),
                Just("//"), Just(".x"), Just("x"), Just("true"),
            ], 0..60)
        ) {
            let code = exit_of(&toks.join(" "))?;
            if !toks.contains(&"automaton") {
                // No header: malformed.
                prop_assert_eq!(code, 2);
            }
        }

        #[test]
        fn front_mutated_automata_never_panic(
            which in 0usize..4,
            ops in proptest::collection::vec((0u8..6, 0usize..1000, 0usize..1000), 1..6)
        ) {
            let files = automata();
            let src = &files[which % files.len()];
            let mutated = mutate(src, &ops);
            let code = exit_of(&mutated)?;
            let words = |t: &str| -> Vec<Vec<String>> {
                t.lines().map(|l| l.split_whitespace().map(str::to_string).collect()).collect()
            };
            if words(&mutated) == words(src) {
                // The same words on the same lines (a swap of equal lines or tokens): still the
                // clean automaton.
                prop_assert_eq!(code, 0);
            }
        }
    }
}

// ---- the commands ---------------------------------------------------------------------------------

#[test]
fn front_check_exit_codes_follow_the_findings() {
    // No finding: each file's account only (what the analysis left open is said there).
    let (code, _, err) = hexa(&["check", "automata/navigation.ha", "automata/thermostat.ha"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(lines[0].starts_with("automata/navigation.ha: 0 errors, 0 warnings; "));
    assert!(lines[1].starts_with("automata/thermostat.ha: 0 errors, 0 warnings; "));
    // An error finding in a well-formed file: 1.
    assert_eq!(hexa(&["check", "tests/ui/require.ha"]).0, 1);
    // A malformed file: 2, and the worst file decides.
    assert_eq!(
        hexa(&["check", "automata/navigation.ha", "tests/ui/type_errors.ha"]).0,
        2
    );
    // Warnings alone: 0, or 1 with `--deny warnings`.
    assert_eq!(hexa(&["check", "tests/ui/unused.ha"]).0, 0);
    let (code, _, err) = hexa(&["check", "tests/ui/unused.ha", "--deny", "warnings"]);
    assert_eq!(code, 1);
    assert!(err.contains("error[unused]"), "{err}");
}

/// The `.ha` files of `dir`, sorted.
fn ha_files(dir: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(crate::at(dir))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|name| name.ends_with(".ha"))
        .map(|name| format!("{dir}/{name}"))
        .collect();
    v.sort();
    v
}

#[test]
fn front_check_the_findings_warn_on_purpose_and_the_behaviour_sets_do_not() {
    // `hexa check automata/*.ha --deny warnings`: no warning in any behaviour set.
    let automata = ha_files("automata");
    let args: Vec<&str> = ["check"]
        .into_iter()
        .chain(automata.iter().map(String::as_str))
        .chain(["--deny", "warnings"])
        .collect();
    let (code, _, err) = hexa(&args);
    assert_eq!(code, 0, "{err}");
    for f in &automata {
        assert!(
            err.contains(&format!("{f}: 0 errors, 0 warnings; ")),
            "{err}"
        );
    }
    // `hexa check examples/findings/*.ha`: each warns with its finding, decided; 1 if denied.
    let findings = ha_files("examples/findings");
    assert_eq!(
        findings,
        [
            "examples/findings/bouncing_ball.ha",
            "examples/findings/hard_switch.ha"
        ]
    );
    let (code, _, err) = hexa(&["check", &findings[0], &findings[1]]);
    assert_eq!(code, 0, "{err}");
    for (f, finding) in findings
        .iter()
        .zip(["warning[zeno]", "warning[chattering]"])
    {
        assert!(err.contains(&format!("{finding}: ")), "{err}");
        assert!(
            err.contains(&format!("{f}: 0 errors, 1 warning; every search decided")),
            "{err}"
        );
    }
    let (code, _, err) = hexa(&["check", &findings[0], &findings[1], "--deny", "warnings"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("error[zeno]") && err.contains("error[chattering]"),
        "{err}"
    );
}

#[test]
fn front_check_set_overrides_parameters_and_rejects_unknown_ones() {
    assert_eq!(
        hexa(&["check", "tests/ui/require.ha", "--set", "c=0.5"]).0,
        0
    );
    let (code, _, err) = hexa(&["check", "automata/navigation.ha", "--set", "v0=0.01"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("error[require]: obstacle avoidance must not outrun"),
        "{err}"
    );
    let (code, _, err) = hexa(&["check", "automata/navigation.ha", "--set", "vo=0.01"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("no parameter `vo`") && err.contains("did you mean `v0`?"),
        "{err}"
    );
    // A value that is no real, vec2 or bool is a command-line error.
    assert_eq!(
        hexa(&["check", "automata/navigation.ha", "--set", "v0=fast"]).0,
        2
    );
}

#[test]
fn front_check_human_output_is_rustc_like() {
    let (_, out, err) = hexa(&["check", "tests/ui/missing_output.ha"]);
    assert!(out.is_empty());
    assert!(
        err.starts_with(
            "error[missing-output]: the behaviour `still` sets no value for the output `u`\n"
        ),
        "{err}"
    );
    assert!(
        err.contains(" --> tests/ui/missing_output.ha:8:11\n"),
        "{err}"
    );
    assert!(err.contains("^^^^^"), "{err}");
    assert!(err.contains("= help: add `u = ...`"), "{err}");
}

#[test]
fn front_check_json_is_one_object_per_finding_and_line() {
    let (code, out, _) = hexa(&[
        "check",
        "--format",
        "json",
        "tests/ui/unused.ha",
        "tests/ui/cycle.ha",
        "no/such/file.ha",
    ]);
    assert_eq!(code, 2);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // The searches the analysis left open are lines of their own kind (tests/it/check.rs).
    let lines: Vec<serde_json::Value> = lines
        .into_iter()
        .filter(|v| v["kind"] != "search")
        .collect();
    assert!(lines.len() >= 7);
    assert!(lines.iter().any(|v| v["code"] == "io"));
    // Every object has the same keys, an unreadable file's too.
    for v in &lines {
        assert_eq!(v["kind"], "finding", "{v}");
        for key in [
            "code",
            "severity",
            "message",
            "file",
            "line",
            "column",
            "end_line",
            "end_column",
            "label",
            "labels",
            "notes",
            "help",
            "standing",
            "witness",
            "certificate",
        ] {
            assert!(v.get(key).is_some(), "{key} missing in {v}");
        }
    }
    let spare = lines
        .iter()
        .find(|v| v["message"] == "the parameter `spare` is never used")
        .unwrap();
    assert_eq!(
        (spare["line"].as_u64(), spare["column"].as_u64()),
        (Some(5), Some(7))
    );
    assert_eq!(
        (spare["end_line"].as_u64(), spare["end_column"].as_u64()),
        (Some(5), Some(12))
    );
    assert_eq!(spare["severity"], "warning");
}

#[test]
fn front_unreadable_input_gets_its_own_message_and_exit_2() {
    let missing = hexa(&["check", "no/such/file.ha"]);
    assert_eq!(missing.0, 2);
    assert!(missing.2.contains("no such file"), "{}", missing.2);
    let dir = hexa(&["check", "automata"]);
    assert_eq!(dir.0, 2);
    assert!(dir.2.contains("is a directory"), "{}", dir.2);
    let (_binary_dir, binary) = temp_file("binary.ha", b"automaton a\n\xff\xfe\n");
    let binary = hexa(&["check", &binary]);
    assert_eq!(binary.0, 2);
    assert!(
        binary.2.contains("not UTF-8") && binary.2.contains("offset 12"),
        "{}",
        binary.2
    );
    let (_empty_dir, empty) = temp_file("empty.ha", b"");
    let empty = hexa(&["check", &empty]);
    assert_eq!(empty.0, 2);
    assert!(empty.2.contains("is empty"), "{}", empty.2);
    // A wrong command line is 2 as well.
    assert_eq!(
        hexa(&["check", "--format", "xml", "automata/navigation.ha"]).0,
        2
    );
    assert_eq!(hexa(&["check"]).0, 2);
}

#[test]
fn front_help_has_an_example_for_each_command() {
    for cmd in ["check", "graph"] {
        let (code, out, _) = hexa(&[cmd, "--help"]);
        assert_eq!(code, 0);
        assert!(
            out.contains("Examples:") && out.contains(&format!("hexa {cmd} automata/")),
            "{out}"
        );
    }
}

#[test]
fn front_graph_dot_marks_initial_and_labels_edges_by_guard() {
    let (code, dot, _) = hexa(&["graph", "automata/navigation.ha"]);
    assert_eq!(code, 0);
    assert!(dot.starts_with("digraph navigation {"));
    assert!(
        dot.contains("b0 [label=\"goal_attraction\", peripheries=2];"),
        "{dot}"
    );
    assert!(dot.contains("__start -> b0"), "{dot}");
    // Named guards by name, the rest as written; `any` expands to every other behaviour.
    assert!(dot.contains("b0 -> b1 [label=\"too_close\"];"), "{dot}");
    assert!(dot.contains("b1 -> b3 [label=\"on_boundary\"];"), "{dot}");
    assert!(
        dot.contains("[label=\"on_boundary and blocked and dot(u_cw, u_ga) > 0\"]"),
        "{dot}"
    );
    assert_eq!(dot.matches("any: at_goal").count(), 4);
    let (_, dot, _) = hexa(&["graph", "examples/findings/bouncing_ball.ha"]);
    assert!(
        dot.contains("b0 -> b0 [label=\"h <= 0 and v < 0\\ndo v := -e * v\"];"),
        "{dot}"
    );
}

#[test]
fn front_graph_json_lists_behaviours_edges_and_reachability() {
    let (code, json, _) = hexa(&["graph", "--format", "json", "tests/ui/unreachable.ha"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["initial"], "start");
    let reach: Vec<bool> = v["behaviours"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["reachable"].as_bool().unwrap())
        .collect();
    assert_eq!(reach, [true, true, false, false]);
    assert_eq!(v["edges"][0]["guard"], "x > 1");
    let (code, _, err) = hexa(&["graph", "tests/ui/cycle.ha"]);
    assert_eq!(code, 2);
    assert!(err.contains("error[cycle]"));
}

#[test]
fn front_graph_reachability_follows_any_edges() {
    let src = "automaton a\nvar x: real = 0\nbehaviour s { der x = 1 }\nbehaviour u { }\nbehaviour w { }\ninitial s\nany -> u when x > 1\n";
    let loaded = hexa::load(src, &[]);
    let m = loaded.model.unwrap();
    let g = hexa_core::graph::BehaviourGraph::new(&m);
    assert_eq!(g.reachable, [true, true, false]);
    assert_eq!(g.graph.edge_count(), 2);
    let codes: Vec<_> = loaded.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, [Code::UnreachableBehaviour]);
}

#[test]
fn front_printed_guards_parse_back_to_the_same_tree() {
    let m = load_clean("tests/ui/syntax_clean.ha");
    for l in &m.lets {
        let text = m.expr_text(&l.value);
        let src = format!("automaton a\nlet e = {text}\n");
        let (file, diags) = hexa_syntax::parse(&src);
        assert!(diags.is_empty(), "{text}: {diags:?}");
        let hexa_syntax::ast::Item::Let(reparsed) = &file.unwrap().items[0] else {
            panic!()
        };
        let orig_src = std::fs::read_to_string(crate::at("tests/ui/syntax_clean.ha")).unwrap();
        let (orig, _) = hexa_syntax::parse(&orig_src);
        let orig = orig.unwrap();
        let original = orig
            .items
            .iter()
            .find_map(|i| match i {
                hexa_syntax::ast::Item::Let(x) if x.name.name == l.name => Some(x),
                _ => None,
            })
            .unwrap();
        assert_eq!(strip(&reparsed.value), strip(&original.value), "{text}");
    }
}

/// The tree without spans, for comparing shapes.
fn strip(e: &hexa_syntax::ast::Expr) -> String {
    use hexa_syntax::ast::ExprKind::*;
    match &e.kind {
        Number(x) => format!("{x}"),
        Bool(b) => format!("{b}"),
        Vec2(a, b) => format!("[{} {}]", strip(a), strip(b)),
        Name(i) => i.name.clone(),
        Call { func, args } => format!(
            "{}({})",
            func.name,
            args.iter().map(strip).collect::<Vec<_>>().join(" ")
        ),
        Field { base, axis } => format!("({}.{axis:?})", strip(base)),
        Unary { op, operand } => format!("({op:?} {})", strip(operand)),
        Binary { op, lhs, rhs } => format!("({op:?} {} {})", strip(lhs), strip(rhs)),
        Within { lhs, rhs, tol } => {
            format!("(within {} {} {})", strip(lhs), strip(rhs), strip(tol))
        }
        If { cond, then, els } => {
            format!("(if {} {} {})", strip(cond), strip(then), strip(els))
        }
    }
}

#[test]
fn front_definition_order_puts_every_definition_after_what_it_names() {
    use hexa_core::sema::Definition;
    let src = "automaton a\nvar x: real = 0\nlet l2 = g1 and x > 1\nguard g2 = l2\nguard g1 = l1 > 0\nlet l1 = x * 2\nbehaviour m { der x = 1 }\ninitial m\nm -> m when g2\n";
    let m = hexa::load(src, &[]).model.unwrap();
    let order = m.definition_order();
    let name = |d: &Definition| match d {
        Definition::Let(l) => m.lets[l.index()].name.clone(),
        Definition::Guard(g) => m.guards[g.index()].name.clone(),
    };
    let names: Vec<String> = order.iter().map(name).collect();
    assert_eq!(names, ["l1", "g1", "l2", "g2"]);
}

#[test]
fn front_allow_is_a_keyword_only_before_a_finding_code() {
    // `allow` stays a name: a behaviour may be called so, and an edge may leave from it.
    let src = "automaton a\nvar x: real = 0 in [0, 1]\nbehaviour allow { der x = 1 }\n\
               behaviour b { der x = 0 }\ninitial allow\nallow -> b when x > 0.5\n\
               allow overlapping-edges\nallow -> b when x > 0.25\nany -> allow when x < 0\n";
    let loaded = hexa::load(src, &[]);
    assert!(loaded.diagnostics.is_empty(), "{:#?}", loaded.diagnostics);
    let m = loaded.model.unwrap();
    let allows: Vec<&[hexa::diag::Code]> = m.edges.iter().map(|e| e.allows.as_slice()).collect();
    assert_eq!(
        allows,
        [&[][..], &[hexa::diag::Code::OverlappingEdges][..], &[][..]]
    );
    // The edge's span starts at its source, after the `allow`.
    let second = &m.edges[1];
    assert!(src[second.span.start as usize..].starts_with("allow -> b when x > 0.25"));
}

/// The one diagnostic of `src`, rendered for people and as JSON.
fn one_rendered(src: &str) -> (hexa::diag::Diagnostic, String, serde_json::Value) {
    let loaded = hexa::load(src, &[]);
    let d = loaded
        .diagnostics
        .iter()
        .find(|d| d.is_error())
        .expect("an error")
        .clone();
    let human = hexa::diag::render_human(std::slice::from_ref(&d), "x.ha", src, false);
    let json = hexa::diag::render_json(std::slice::from_ref(&d), "x.ha", src);
    (d, human, serde_json::from_str(json.trim()).unwrap())
}

#[test]
fn front_a_carriage_return_alone_is_refused_by_name_where_it_is() {
    // Lines ended with CR alone (old Mac files): a `//` comment would run to the end of the
    // file; the file is refused at its first CR, whose line and column are those of the text.
    let cr_only =
        "automaton a\r// the state\rvar x: real = 1\rbehaviour b { der x = -x }\rinitial b\r";
    let loaded = hexa::load(cr_only, &[]);
    assert_eq!(loaded.diagnostics.len(), 1, "{:#?}", loaded.diagnostics);
    let (d, human, json) = one_rendered(cr_only);
    assert_eq!(d.code, Code::Syntax);
    assert_eq!((d.span.start, d.span.end), (11, 12));
    assert!(
        d.message
            .contains("carriage return (CR) without a line feed"),
        "{}",
        d.message
    );
    assert_eq!((&json["line"], &json["column"]), (&1.into(), &12.into()));
    // The snippet shows each CR as `␍` (a CR would send the terminal back to the line's start),
    // the caret under the first.
    assert!(human.contains("--> x.ha:1:12"), "{human}");
    assert!(!human.contains('\r'), "{human:?}");
    let shown = human.lines().find(|l| l.starts_with("1 | ")).unwrap();
    let caret = human
        .lines()
        .find(|l| l.trim_start().starts_with("| ") && l.contains('^'))
        .unwrap();
    let at = caret.chars().position(|c| c == '^').unwrap();
    assert_eq!(shown.chars().nth(at), Some('␍'), "{human}");
    // A CR alone in a comment of an LF file, on line 2; CRLF line ends are fine.
    let stray = "automaton a\n// a note\r that goes on\nvar x: real = 1\nbehaviour b { der x = -x }\ninitial b\n";
    let (d, _, json) = one_rendered(stray);
    assert_eq!(d.code, Code::Syntax);
    assert_eq!((&json["line"], &json["column"]), (&2.into(), &10.into()));
    let crlf = stray.replace("\r that", " that").replace('\n', "\r\n");
    assert!(hexa::load(&crlf, &[]).diagnostics.is_empty());
}

#[test]
fn front_a_finding_on_a_very_long_line_shows_a_window_of_it_with_the_caret_in_place() {
    // A 1 MB line with an unknown name near its end.
    let pad = " ".repeat(1_000_000);
    let src = format!(
        "automaton a\nvar x: real = 1\nbehaviour b {{ der x = 1 +{pad}zz_unknown * 2 }}\ninitial b\n"
    );
    let (d, human, json) = one_rendered(&src);
    assert_eq!(d.code, Code::UnknownName);
    assert!(
        human.len() < 2_000,
        "{} bytes: {}",
        human.len(),
        &human[..2_000]
    );
    let column = json["column"].as_u64().unwrap();
    let line3 = src.lines().nth(2).unwrap();
    assert_eq!(column as usize, line3.find("zz_unknown").unwrap() + 1);
    assert!(human.contains(&format!("--> x.ha:3:{column}")), "{human}");
    // The line is cut on both sides, and the caret is under the name.
    let shown = human.lines().find(|l| l.starts_with("3 | ")).unwrap();
    assert!(
        shown.starts_with("3 | …") && shown.ends_with("* 2 }"),
        "{shown}"
    );
    // Columns on the screen are characters (`…` is one).
    let caret = human.lines().find(|l| l.contains("^^^")).unwrap();
    let at = caret.chars().position(|c| c == '^').unwrap();
    let width = caret.chars().skip(at).take_while(|&c| c == '^').count();
    let under: String = shown.chars().skip(at).take(width).collect();
    assert_eq!(under, "zz_unknown", "{shown}\n{caret}");
    // A line under the limit is shown whole, as it was.
    let short = src.replace(&pad, &" ".repeat(100));
    let (_, human, _) = one_rendered(&short);
    assert!(
        human.contains(&format!(
            "3 | behaviour b {{ der x = 1 +{}zz_unknown * 2 }}",
            " ".repeat(100)
        )),
        "{human}"
    );
}
