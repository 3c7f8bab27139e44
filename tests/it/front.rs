//! The front end: parsing, checking, diagnostics, the behaviour graph, and the CLI commands
//! `check` and `graph`. The snapshot cases live in `tests/ui/`.

use hexa::sema::model::{Port, Source, TExprKind, Value};
use hexa::syntax::ast::Type;

fn load_clean(path: &str) -> hexa::sema::model::Model {
    let src = std::fs::read_to_string(path).unwrap();
    let loaded = hexa::load(&src, &[]);
    assert!(
        loaded.diagnostics.is_empty(),
        "{path}: {:#?}",
        loaded.diagnostics
    );
    loaded.model.expect("a clean file gives a model")
}

#[test]
fn front_navigation_example_builds_the_model_language_md_describes() {
    let m = load_clean("automata/navigation.ha");
    assert_eq!(m.name, "navigation");
    assert_eq!(m.params.len(), 8);
    assert_eq!(m.behaviours.len(), 5);
    assert_eq!(m.edges.len(), 10);
    assert_eq!(m.edges[0].source, Source::Any);
    assert_eq!(m.behaviours[m.initial.index()].name, "goal_attraction");
    assert!(m.drives_robot());
    assert_eq!(
        m.inputs[m.input_for(Port::SensorDetected).unwrap().index()].ty,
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
    let m = load_clean("automata/bouncing_ball.ha");
    assert_eq!(m.vars.len(), 2);
    assert_eq!(m.behaviours[0].flows.len(), 2);
    assert_eq!(m.behaviours[0].invariants.len(), 1);
    assert_eq!(m.edges[0].resets.len(), 1);
    assert!(!m.drives_robot());
}

#[test]
fn front_every_automaton_checks_clean() {
    let mut n = 0;
    for entry in std::fs::read_dir("automata").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ha") {
            load_clean(path.to_str().unwrap());
            n += 1;
        }
    }
    assert!(n >= 4, "expected the four automata, found {n}");
}

#[test]
fn front_language_md_examples_parse_and_check_clean() {
    // The contract's own text, not a copy: its examples must stay valid.
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/design/LANGUAGE.md"
    ));
    let Ok(doc) = doc else {
        // Outside the project's workspace the contract is not at hand; automata/ holds copies.
        return;
    };
    let blocks: Vec<&str> = doc.split("```").skip(1).step_by(2).collect();
    assert!(blocks.len() >= 2);
    for b in blocks
        .iter()
        .filter(|b| b.trim_start().starts_with("\n") || b.contains("automaton"))
    {
        let loaded = hexa::load(b, &[]);
        assert!(
            loaded.model.is_some() && !loaded.has_errors(),
            "{:#?}",
            loaded.diagnostics
        );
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
    let mut cases: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ha"))
        .collect();
    cases.sort();
    assert!(!cases.is_empty());
    let mut failures = Vec::new();
    for case in &cases {
        let src = std::fs::read_to_string(case).unwrap();
        let set_file = case.with_extension("set");
        let overrides: Vec<hexa::Override> = std::fs::read_to_string(&set_file)
            .map(|s| s.lines().map(|l| l.parse().unwrap()).collect())
            .unwrap_or_default();
        let loaded = hexa::load(&src, &overrides);
        let name = format!("tests/ui/{}", case.file_name().unwrap().to_str().unwrap());
        let human = hexa::diag::render_human(&loaded.diagnostics, &name, &src, false);
        let human = format!("{human}exit: {:?}\n", loaded.outcome(false));
        let json = hexa::diag::render_json(&loaded.diagnostics, &name, &src);
        for (ext, actual) in [("stderr", human), ("jsonl", json)] {
            let path = case.with_extension(ext);
            if bless {
                std::fs::write(&path, &actual).unwrap();
                continue;
            }
            match std::fs::read_to_string(&path) {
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

/// Every code this part introduces has a case that produces it; the `_clean`, `_default`,
/// `_free` and `_override` cases produce no error.
#[test]
fn front_ui_cases_cover_every_code() {
    let mut seen = std::collections::HashSet::new();
    let mut clean_ok = 0;
    for e in std::fs::read_dir("tests/ui").unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|e| e != "ha") {
            continue;
        }
        let src = std::fs::read_to_string(&p).unwrap();
        let overrides: Vec<hexa::Override> = std::fs::read_to_string(p.with_extension("set"))
            .map(|s| s.lines().map(|l| l.parse().unwrap()).collect())
            .unwrap_or_default();
        let loaded = hexa::load(&src, &overrides);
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
    }
    for code in [
        "syntax",
        "unknown-name",
        "type",
        "duplicate",
        "cycle",
        "context",
        "port",
        "missing-output",
        "missing-initial",
        "require",
        "override",
        "unused",
        "exact-equality",
        "unreachable-behaviour",
        "undefined-value",
    ] {
        assert!(seen.contains(code), "no ui case produces `{code}`");
    }
    assert!(clean_ok >= 5);
}

// ---- syntax errors: positions and messages --------------------------------------------------------

fn first_error(src: &str) -> (String, String) {
    let (_, diags) = hexa::syntax::parse(src);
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
    let (_, diags) = hexa::syntax::parse("");
    assert_eq!(diags[0].message, "the file is empty");
}

#[test]
fn front_every_syntax_error_is_reported_not_only_the_first() {
    let src = "automaton a\nparam = 1\nparam y = 2\nlet z = (1\nlet w = 3\nvar q real = 0\n";
    let (file, diags) = hexa::syntax::parse(src);
    assert_eq!(diags.len(), 3, "{diags:#?}");
    // The good items between the bad ones are kept.
    assert_eq!(file.unwrap().items.len(), 2);
}

#[test]
fn front_precedence_and_associativity_follow_the_table() {
    use hexa::syntax::ast::{BinaryOp, ExprKind, Item, UnaryOp};
    let (file, diags) = hexa::syntax::parse(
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
fn front_deep_nesting_is_a_syntax_error_in_well_under_a_second() {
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
    ];
    for src in cases {
        let start = std::time::Instant::now();
        let loaded = load_in_small_stack(src);
        assert!(
            start.elapsed().as_secs_f64() < 1.0,
            "took {:?}",
            start.elapsed()
        );
        assert_eq!(loaded.outcome(false), hexa::Outcome::Malformed);
        assert!(loaded.diagnostics[0].code == "syntax");
        assert!(
            loaded.diagnostics[0].message.contains("deep"),
            "{}",
            loaded.diagnostics[0].message
        );
    }
}

#[test]
fn front_nesting_just_inside_the_limits_is_accepted_in_a_small_stack() {
    let d = hexa::syntax::MAX_BRACKET_DEPTH - 1;
    let src = format!(
        "automaton d\nparam x = {}{}1{}\nvar y: real = x\nbehaviour m {{ der y = 1 }}\ninitial m\n",
        "abs(".repeat(d),
        "-".repeat(100),
        ")".repeat(d)
    );
    let loaded = load_in_small_stack(src);
    assert!(loaded.diagnostics.is_empty(), "{:#?}", loaded.diagnostics);
}

mod props {
    use proptest::prelude::*;

    fn automata() -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir("automata")
            .unwrap()
            .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
            .collect();
        v.sort();
        v
    }

    /// Deletes, duplicates or swaps tokens or lines.
    fn mutate(src: &str, ops: &[(u8, usize, usize)]) -> String {
        let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
        for &(op, i, j) in ops {
            if lines.is_empty() {
                break;
            }
            let (li, lj) = (i % lines.len(), j % lines.len());
            match op % 6 {
                0 => {
                    lines.remove(li);
                }
                1 => {
                    let l = lines[li].clone();
                    lines.insert(lj, l);
                }
                2 => lines.swap(li, lj),
                op => {
                    let mut toks: Vec<String> = lines[li].split(' ').map(str::to_string).collect();
                    let (ti, tj) = (j % toks.len(), i % toks.len());
                    match op {
                        3 => {
                            toks.remove(ti);
                        }
                        4 => {
                            let t = toks[ti].clone();
                            toks.insert(tj, t);
                        }
                        _ => {
                            let t = toks[tj].clone();
                            let other = lj;
                            let mut other_toks: Vec<String> =
                                lines[other].split(' ').map(str::to_string).collect();
                            let k = i % other_toks.len();
                            std::mem::swap(&mut other_toks[k], &mut toks[ti]);
                            let _ = t;
                            lines[other] = other_toks.join(" ");
                        }
                    }
                    if li != lj || op != 5 {
                        lines[li] = toks.join(" ");
                    }
                }
            }
        }
        lines.join("\n")
    }

    fn exit_of(src: &str) -> u8 {
        let loaded = hexa::load(src, &[]);
        // The library's renderers must not panic either.
        let _ = hexa::diag::render_human(&loaded.diagnostics, "x.ha", src, false);
        let _ = hexa::diag::render_json(&loaded.diagnostics, "x.ha", src);
        if let Some(m) = &loaded.model {
            let g = hexa::graph::BehaviourGraph::new(m);
            let _ = (g.to_dot(m), g.to_json(m));
        }
        loaded.outcome(false) as u8
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

        #[test]
        fn front_random_strings_never_panic(s in "\\PC{0,200}") {
            prop_assert!(exit_of(&s) <= 2);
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
            prop_assert!(exit_of(&toks.join(" ")) <= 2);
        }

        #[test]
        fn front_mutated_automata_never_panic(
            which in 0usize..4,
            ops in proptest::collection::vec((0u8..6, 0usize..1000, 0usize..1000), 1..6)
        ) {
            let files = automata();
            let src = &files[which % files.len()];
            prop_assert!(exit_of(&mutate(src, &ops)) <= 2);
        }
    }
}
