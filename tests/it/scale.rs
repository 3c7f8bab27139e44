//! Input at scale: chains of definitions and named guards as long as the file, long flat
//! expressions, many behaviours, a very long name and many findings. Each ends in a result or a
//! clean error, never an overflow or an abort: through the library on a test thread's 2 MiB
//! stack, and through the binary. Nothing here is timed (the speed is in `benches/frontend.rs`).

use hexa::exec::{End, Event, Executor, NoPlant, Observer, Options, Record, Summary};
use hexa::Outcome;
use hexa_check as analysis;
use hexa_core::ir::{compile, CompileOptions, Compiled};
use hexa_core::sema::model::Model;

use crate::cli::{run as hexa, temp_file};
use crate::generate::{doubling_chain, endless_chain, generated, guard_chains, let_chain};

/// The stack of a test thread (2 MiB), asked for explicitly so that the bound holds whatever the
/// harness's default.
const TEST_STACK: usize = 2 << 20;

fn in_test_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(TEST_STACK)
        .spawn(f)
        .unwrap()
        .join()
        .expect("the library must not panic or overflow its stack")
}

/// The last value of slot `slot` and the transitions.
#[derive(Default)]
struct Keep {
    slot: usize,
    last: f64,
    transitions: Vec<(f64, String)>,
    model: Option<Model>,
}

impl Observer<()> for Keep {
    fn record(&mut self, r: &Record<'_, ()>) {
        self.last = r.state_slots()[self.slot];
    }
    fn event(&mut self, e: &Event) {
        if let (Event::Transition(t), Some(m)) = (e, &self.model) {
            self.transitions.push((t.t_s, m.edge_label(t.edge)));
        }
    }
}

/// Loads (no error expected) and compiles `src`.
fn load_compile(src: &str) -> (Model, Compiled) {
    let loaded = hexa::load(src, &[]);
    let errors: Vec<_> = loaded.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{:#?}", &errors[..errors.len().min(3)]);
    let model = loaded.model.expect("a model");
    let code = compile(&model, CompileOptions::default());
    (model, code)
}

/// Loads, compiles and runs the closed automaton `src` for `until_s`, keeping variable `x`.
fn load_compile_run(src: &str, until_s: f64) -> (Model, Compiled, Summary, Keep) {
    let (model, code) = load_compile(src);
    let x = model.vars.iter().position(|v| v.name == "x").unwrap();
    let mut keep = Keep {
        slot: code.layout.var[x] as usize,
        model: Some(model.clone()),
        ..Keep::default()
    };
    let options = Options {
        until_s,
        ..Options::default()
    };
    let summary = Executor::new(&model, &code, &NoPlant, (), options)
        .expect("start")
        .run(&mut keep);
    (model, code, summary, keep)
}

/// The analysis with a small budget: enough to walk every program, not to search long.
fn quick_analysis(model: &Model) -> analysis::Report {
    let options = analysis::Options {
        budget: 8,
        samples: 2,
        confirm: false,
        ..analysis::Options::default()
    };
    analysis::analyse(model, &options)
}

#[test]
fn scale_a_chain_of_100_000_lets_checks_compiles_and_runs_in_a_test_stack() {
    let (x, steps, end) = in_test_stack(|| {
        let (_, _, summary, keep) = load_compile_run(&let_chain(100_000), 0.05);
        (keep.last, summary.steps, summary.end)
    });
    assert_eq!(end, End::TimeLimit);
    assert_eq!(steps, 5);
    // RK4 on x' = x over 5 steps of 0.01 s: error far below 1e-9.
    assert!((x - 0.05f64.exp()).abs() < 1e-9, "x = {x}");
}

#[test]
fn scale_chains_of_named_guards_and_lets_in_three_shapes_fire_where_they_should() {
    // Three chains of 10,001: each far deeper than what overflowed a test stack before (about
    // 1,500 levels); the walks keep their own stacks, so the length is only a matter of time.
    let (transitions, report) = in_test_stack(|| {
        let src = guard_chains(10_001);
        let (model, _, summary, keep) = load_compile_run(&src, 0.05);
        assert_eq!(summary.end, End::TimeLimit);
        (keep.transitions, quick_analysis(&model))
    });
    let labels: Vec<&str> = transitions.iter().map(|(_, l)| l.as_str()).collect();
    assert_eq!(labels, ["a -> b", "b -> c", "c -> d"]);
    // Crossings are located to 1e-9 s; allow for the rounding of the sums of 0.01.
    for ((t, _), want) in transitions.iter().zip([0.02, 0.03, 0.04]) {
        assert!((t - want).abs() < 1e-6, "{t} against {want}");
    }
    assert!(report.diagnostics.iter().all(|d| !d.is_error()));
}

#[test]
fn scale_long_flat_expressions_are_a_clean_syntax_error_with_the_limit() {
    let cases = [
        ("der x = ", vec!["x"; 100_000].join(" + ")),
        ("invariant ", vec!["x > 0"; 10_000].join(" and ")),
        ("der x = ", vec!["x"; 10_000].join(" * ")),
    ];
    for (prefix, expr) in cases {
        let src = format!(
            "automaton flat\nvar x: real = 0\nbehaviour a {{\n    {prefix}{expr}\n}}\ninitial a\n"
        );
        let (loaded, src) = in_test_stack(move || (hexa::load(&src, &[]), src));
        assert_eq!(loaded.outcome(false), Outcome::Malformed);
        let d = &loaded.diagnostics[0];
        assert_eq!(d.code, hexa::diag::Code::Syntax);
        let limit = hexa_syntax::MAX_EXPR_DEPTH.to_string();
        assert!(d.message.contains(&limit), "{}", d.message);
        assert!(d.help.as_deref().unwrap_or("").contains("let"), "{d:?}");
        // The span starts at the expression.
        let at = hexa::diag::line_col(&src, d.span.start as usize);
        assert_eq!(at, (4, 5 + prefix.len()));
    }
}

#[test]
fn scale_many_behaviours_load_compile_and_analyse_in_a_test_stack() {
    // (100,000 behaviours are in `benches/frontend.rs`: here the shape, not the size.)
    let n = 500;
    let (behaviours, programs, searches) = in_test_stack(move || {
        let (model, code) = load_compile(&generated(n));
        let report = quick_analysis(&model);
        (
            model.behaviours.len(),
            code.behaviours.len(),
            report.searches.len(),
        )
    });
    assert_eq!((behaviours, programs), (n, n));
    // At least one search per behaviour: the analysis went through all of them.
    assert!(searches >= n, "{searches}");
}

#[test]
fn scale_a_typo_in_a_100_000_character_name_is_an_unknown_name_with_a_suggestion() {
    let name = "v".repeat(100_000);
    let typo = format!("{}w", "v".repeat(99_999));
    let src = format!(
        "automaton long\nvar {name}: real = 0\nbehaviour a {{\n    der {name} = {typo}\n}}\ninitial a\n"
    );
    let loaded = in_test_stack(move || hexa::load(&src, &[]));
    assert_eq!(loaded.outcome(false), Outcome::Malformed);
    let d = &loaded.diagnostics[0];
    assert_eq!(d.code, hexa::diag::Code::UnknownName);
    assert_eq!(
        d.help.as_deref(),
        Some(format!("did you mean `{name}`?").as_str())
    );
}

// ---- through the binary ---------------------------------------------------------------------------

#[test]
fn scale_check_and_run_end_cleanly_on_deep_chains() {
    // 20,000 levels: over three times what overflowed the binary's 8 MiB main stack before.
    let (_chain_dir, chain) = temp_file("chain.ha", let_chain(20_000).as_bytes());
    let (_guards_dir, guards) = temp_file("guards.ha", guard_chains(6_667).as_bytes());
    for file in [&chain, &guards] {
        let (code, _, err) = hexa(&["check", "--budget", "8", file]);
        assert_eq!(code, 0, "{file}: {err}");
        assert!(!err.contains("overflow"), "{err}");
        let (code, out, err) = hexa(&["run", "--until", "0.001", file]);
        assert_eq!(code, 0, "{file}: {err}");
        assert!(out.contains("time limit"), "{out}");
    }
}

#[test]
fn scale_check_and_run_report_a_long_flat_expression_with_its_place() {
    let src = format!(
        "automaton flat\nvar x: real = 0\nbehaviour a {{\n    der x = {}\n}}\ninitial a\n",
        sum_of(100_000)
    );
    let (_dir, file) = temp_file("flat.ha", src.as_bytes());
    let limit = hexa_syntax::MAX_EXPR_DEPTH;
    for args in [vec!["check", &file], vec!["run", "--until", "0.001", &file]] {
        let (code, _, err) = hexa(&args);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("error[syntax]"),
            "{}",
            &err[..err.len().min(500)]
        );
        assert!(
            err.contains(&format!("more than {limit}")),
            "{}",
            &err[..500]
        );
        assert!(err.contains(&format!("{file}:4:13")), "{}", &err[..500]);
    }
}

#[test]
fn scale_check_finds_a_typo_in_a_100_000_character_name() {
    let name = "v".repeat(100_000);
    let typo = format!("w{}", "v".repeat(99_999));
    let src = format!(
        "automaton long\nvar {name}: real = 0\nbehaviour a {{\n    der {name} = {typo}\n}}\ninitial a\n"
    );
    let (_dir, file) = temp_file("long.ha", src.as_bytes());
    let (code, _, err) = hexa(&["check", &file]);
    assert_eq!(code, 2);
    assert!(err.contains("error[unknown-name]"));
    assert!(err.contains("did you mean"));
}

#[test]
fn scale_check_json_gives_one_record_per_finding_with_its_line_and_column() {
    // Unused definitions, three on a line after a message with non-ASCII characters: the
    // columns count characters, not bytes.
    let n = 3_000;
    let mut src = String::from("automaton many\nvar x: real = 0\n");
    let mut want = Vec::new();
    for j in 0..n / 3 {
        let names: Vec<String> = (3 * j..3 * j + 3).map(|i| format!("u{i}")).collect();
        let line = format!(
            "require 1 < 2, \"é→ü\" let {} = x let {} = x let {} = x",
            names[0], names[1], names[2]
        );
        for name in names {
            let at = line.find(&format!("let {name} ")).unwrap() + 4;
            let column = line[..at].chars().count() + 1;
            want.push((name, 3 + j, column));
        }
        src.push_str(&line);
        src.push('\n');
    }
    src.push_str("behaviour a {\n    der x = 1\n}\ninitial a\n");
    let (_dir, file) = temp_file("many.ha", src.as_bytes());
    let (code, out, err) = hexa(&["check", "--format", "json", "--no-analysis", &file]);
    assert_eq!(code, 0, "{err}");
    let records: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    assert_eq!(records.len(), n);
    for (r, (name, line, column)) in records.iter().zip(&want) {
        assert_eq!(r["code"], "unused");
        assert_eq!(r["file"], file.as_str());
        assert!(
            r["message"]
                .as_str()
                .unwrap()
                .contains(&format!("`{name}`")),
            "{r}"
        );
        let at = |k: &str| r[k].as_u64().map(|v| v as usize);
        assert_eq!(
            (at("line"), at("column")),
            (Some(*line), Some(*column)),
            "{r}"
        );
        assert_eq!(
            (at("end_line"), at("end_column")),
            (Some(*line), Some(column + name.len())),
            "{r}"
        );
    }
}

/// `x + x + ... + x` with `terms` terms: as deep as it has terms.
fn sum_of(terms: usize) -> String {
    vec!["x"; terms].join(" + ")
}

#[test]
fn scale_the_deepest_expressions_accepted_go_through_every_phase_in_a_test_stack() {
    // Every recursive walk over one expression (typing, constant evaluation, printing) is
    // bounded by `MAX_EXPR_DEPTH`; this holds them to it in every place an expression stands.
    let d = hexa_syntax::MAX_EXPR_DEPTH as usize;
    let params = vec!["1"; d].join(" + ");
    // A chain of `else if`, each link a level: d - 2 links, the comparisons a level below.
    let chain = format!("{}1", "if x < 0 then 2 else ".repeat(d - 2));
    let src = format!(
        "automaton deepest\nparam p = {params}\nvar x: real = 0\n\
         let l = {sum}\nguard g = {conj}\nlet c = {chain}\n\
         behaviour a {{\n    der x = {sum}\n    invariant {conj}\n}}\n\
         behaviour b {{\n    der x = 0\n}}\ninitial a\n\
         a -> b when g and l > p and c > 0 do x := {sum}\n",
        sum = sum_of(d),
        conj = vec!["x >= 0"; d - 1].join(" and "),
    );
    let (dot, errors, end) = in_test_stack(move || {
        let (model, _, summary, _) = load_compile_run(&src, 0.05);
        let report = quick_analysis(&model);
        let dot = hexa_core::graph::BehaviourGraph::new(&model).to_dot(&model);
        let errors = report.diagnostics.iter().filter(|d| d.is_error()).count();
        (dot, errors, summary.end)
    });
    assert!(dot.contains("l > p"), "{dot}");
    assert_eq!((errors, end), (0, End::TimeLimit));
    // One level more is refused.
    let src = format!(
        "automaton deeper\nvar x: real = 0\nbehaviour a {{\n    der x = {}\n}}\ninitial a\n",
        sum_of(d + 1)
    );
    let loaded = in_test_stack(move || hexa::load(&src, &[]));
    assert_eq!(loaded.outcome(false), Outcome::Malformed);
}

#[test]
fn scale_a_chain_of_guards_each_using_the_last_twice_compiles_to_code_linear_in_it() {
    // Inline, `k{i}` held two copies of `k{i-1}`: 2^n. Shared, each level adds the same ops
    // (the count per level is in `benches/check.rs`).
    let sizes: Vec<usize> = [20, 40, 80]
        .into_iter()
        .map(|n| load_compile(&doubling_chain(n)).1.op_count())
        .collect();
    assert_eq!(sizes[2] - sizes[1], 2 * (sizes[1] - sizes[0]), "{sizes:?}");
    assert!(sizes[2] < 40 * 80, "{sizes:?}");
}

/// How long a command of these tests may run before it counts as hung: a guard, not a timing
/// assertion.
const PATIENCE: std::time::Duration = std::time::Duration::from_secs(60);

/// The analysis of `model` with `options` (cancelled before it starts, with `cancelled`), in a
/// thread waited for with the test's patience: a hang fails the test instead of stalling it.
fn analyse_within(model: Model, options: analysis::Options, cancelled: bool) -> analysis::Report {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let cancel = std::sync::atomic::AtomicBool::new(cancelled);
        let _ = tx.send(analysis::analyse_unless(&model, &options, Some(&cancel)));
    });
    rx.recv_timeout(PATIENCE).expect("the analysis ends")
}

/// The 40-level chain through the binary: `check` with and without the analysis, `run` to the
/// edge at t = 40 (every level's guard evaluated at every step). Before shared names each of
/// these took longer than a test may (the compiled code doubled per level); here they end.
#[test]
fn scale_a_chain_of_40_doubling_guards_checks_and_runs_through_the_binary() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("chain.ha");
    std::fs::write(&file, doubling_chain(40)).unwrap();
    let f = file.to_str().unwrap();
    for extra in [&[][..], &["--no-analysis"][..]] {
        let (code, _, err) = crate::cli::run_within(&[&["check", f][..], extra].concat(), PATIENCE);
        assert_eq!(code, 0, "{extra:?}: {err}");
        let want = if extra.is_empty() {
            "0 errors, 0 warnings; every search decided"
        } else {
            "0 errors, 0 warnings; not analysed"
        };
        assert!(err.contains(want), "{extra:?}: {err}");
    }
    let events = dir.path().join("events.jsonl");
    let args = [
        "run",
        f,
        "--until",
        "45",
        "--events",
        events.to_str().unwrap(),
    ];
    let (code, _, err) = crate::cli::run_within(&args, PATIENCE);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(crate::at(&events)).unwrap();
    let fired: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|e| e["event"] == "transition")
        .collect();
    assert_eq!(fired.len(), 1, "{text}");
    assert_eq!(fired[0]["edge"], "a -> b");
    // x = t reaches 40 at t = 40: crossings are located to 1e-9 s.
    let t = fired[0]["t"].as_f64().unwrap();
    assert!((t - 40.0).abs() < 1e-6, "{t}");
}

#[test]
fn scale_a_time_budget_bounds_a_check_that_would_not_end_without_it() {
    // 200 levels of the doubling chain, and searches that stay open (`endless_chain`): at a
    // billion boxes per proof the check would run for hours. Under a time budget the check,
    // its compile included, ends soon after it (a check that does not end fails the test after
    // its patience, no clock is read).
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("chain.ha");
    std::fs::write(&file, endless_chain(200)).unwrap();
    let f = file.to_str().unwrap();
    let args = ["check", f, "--budget", "1000000000", "--time-budget", "1s"];
    let (code, _, err) = crate::cli::run_within(&args, PATIENCE);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(
            "(the time budget of 1 s ran out in the first round, at `--budget 1000000000`"
        ),
        "{err}"
    );
    assert!(err.contains("not decided within the budget"), "{err}");
}

#[test]
fn scale_a_cancelled_analysis_stops_at_once() {
    // The same never-ending check, with an hour's time budget, cancelled before it starts:
    // every search polls the flag as it polls the deadline, so the analysis ends (in a thread,
    // waited for with the test's patience) with its first round cut short.
    let (model, _) = load_compile(&endless_chain(200));
    let options = analysis::Options {
        budget: 1_000_000_000,
        time_budget: Some(std::time::Duration::from_secs(3600)),
        ..analysis::Options::default()
    };
    let report = analyse_within(model, options, true);
    assert!(report.effort.cut_short, "{:?}", report.effort);
    assert_eq!((report.effort.round, report.effort.rounds), (1, 1));
    assert!(report.has_open_searches());
}

/// A shuttle whose reset adds 1 to its speed every round: round n takes 2/n s, so the switching
/// times do not accumulate (the sum diverges), but a minute of its run takes ~10¹³ switches.
const GROWING_SHUTTLE: &str = "automaton g\nvar x: real = 0\nvar v: real = 1\n\
     behaviour up { der x = v }\nbehaviour down { der x = -v }\ninitial up\n\
     up -> down when x >= 1 do v := v\ndown -> up when x <= 0 do v := v + 1\n";

/// The report's one Zeno search, undecided, and what it says.
fn open_zeno_search(report: &analysis::Report) -> &str {
    let zeno: Vec<_> = (report.searches.iter())
        .filter(|s| s.code == hexa::diag::Code::Zeno)
        .collect();
    assert_eq!(zeno.len(), 1, "{:#?}", report.searches);
    assert_eq!(zeno[0].standing, hexa::diag::Standing::Undecided);
    &zeno[0].subject
}

#[test]
fn scale_a_run_whose_switches_grow_without_end_is_stopped_by_the_checker() {
    // The checker's run for the Zeno question stops at its switch budget and says so; without
    // it the check took as long as its events took to locate (minutes, even under a time
    // budget).
    let (model, _) = load_compile(GROWING_SHUTTLE);
    let report = analyse_within(model, analysis::Options::default(), false);
    let subject = open_zeno_search(&report);
    assert!(
        subject.contains("where the checker stops a run"),
        "{subject}"
    );
    assert!(report.runs.iter().all(|r| r.rows.len() <= 5000));
}

#[test]
fn scale_a_time_budget_stops_the_checkers_own_runs() {
    // The same shuttle under a time budget that has already run out: the confirming run stops
    // after its first step (cancelled here, so that no clock decides), and the search stays
    // open, saying why.
    let (model, _) = load_compile(GROWING_SHUTTLE);
    let options = analysis::Options {
        time_budget: Some(std::time::Duration::from_secs(3600)),
        ..analysis::Options::default()
    };
    let report = analyse_within(model, options, true);
    assert!(report.effort.cut_short, "{:?}", report.effort);
    let subject = open_zeno_search(&report);
    assert!(subject.contains("stopped by the time budget"), "{subject}");
}
