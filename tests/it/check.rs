//! The checker's analyses (`hexa::analysis`) on the corpus in `tests/check/` and on the paper's
//! automata in `automata/`: each case must or must not be flagged with a code.

use hexa::analysis::{self, Options, Report, Status};
use hexa::diag::Diagnostic;

fn analyse_with(path: &str, options: &Options) -> Report {
    let src = std::fs::read_to_string(path).unwrap();
    let loaded = hexa::load(&src, &[]);
    assert!(
        !loaded.has_errors(),
        "{path} does not load: {:#?}",
        loaded.diagnostics
    );
    analysis::analyse(loaded.model.as_ref().unwrap(), options)
}

fn analyse(path: &str) -> Report {
    analyse_with(path, &Options::default())
}

fn with_code<'a>(r: &'a Report, code: &str) -> Vec<&'a Diagnostic> {
    r.diagnostics.iter().filter(|d| d.code == code).collect()
}

fn note<'a>(d: &'a Diagnostic, prefix: &str) -> &'a str {
    d.notes
        .iter()
        .find(|n| n.starts_with(prefix))
        .unwrap_or_else(|| panic!("no note `{prefix}` in {d:#?}"))
}

/// `name = value` pairs of a witness note.
fn witness_value(d: &Diagnostic, name: &str) -> f64 {
    let w = note(d, "witness");
    let key = format!("{name} = ");
    let at = w.find(&key).unwrap_or_else(|| panic!("no {name} in {w}")) + key.len();
    let rest = &w[at..];
    let end = rest.find(',').unwrap_or(rest.len());
    rest[..end].trim().parse().unwrap()
}

const CODES: [&str; 9] = [
    "unreachable-behaviour",
    "dead-edge",
    "shadowed-edge",
    "overlapping-edges",
    "thin-fat-guard",
    "instantaneous-cycle",
    "chattering",
    "zeno",
    "undefined-value",
];

/// (file, codes that must be reported, codes that must not).
const CORPUS: &[(&str, &[&str], &[&str])] = &[
    ("thermostat_hysteresis", &[], &["chattering", "zeno"]),
    ("thermostat_no_hysteresis", &["chattering"], &["zeno"]),
    ("sign", &["chattering"], &["instantaneous-cycle"]),
    (
        "bouncing_ball",
        &["zeno"],
        &["instantaneous-cycle", "chattering"],
    ),
    (
        "water_tanks",
        &["zeno"],
        &["chattering", "instantaneous-cycle"],
    ),
    (
        "transversal",
        &[],
        &[
            "chattering",
            "zeno",
            "instantaneous-cycle",
            "overlapping-edges",
        ],
    ),
    (
        "dead_edge",
        &["dead-edge", "unreachable-behaviour"],
        &["shadowed-edge"],
    ),
    (
        "shadowed_edge",
        &["shadowed-edge", "unreachable-behaviour"],
        &["dead-edge"],
    ),
    (
        "overlap",
        &["overlapping-edges"],
        &["dead-edge", "shadowed-edge", "unreachable-behaviour"],
    ),
    ("instantaneous", &["instantaneous-cycle"], &["chattering"]),
    ("instantaneous_reset", &[], &["instantaneous-cycle", "zeno"]),
    ("timer", &[], &["zeno", "chattering", "instantaneous-cycle"]),
    ("thin_guard", &["thin-fat-guard"], &[]),
    ("wide_guard", &[], &["thin-fat-guard"]),
    ("undefined", &["undefined-value"], &[]),
    ("undefined_guarded", &[], &["undefined-value"]),
];

#[test]
fn check_corpus_flags_what_it_must_and_nothing_it_must_not() {
    assert!(CORPUS.len() >= 15);
    for (name, must, must_not) in CORPUS {
        let path = format!("tests/check/{name}.ha");
        let r = analyse(&path);
        for code in *must {
            assert!(
                !with_code(&r, code).is_empty(),
                "{path}: expected `{code}`, got {:#?}",
                r.diagnostics
            );
        }
        for code in *must_not {
            assert!(
                with_code(&r, code).is_empty(),
                "{path}: unexpected `{code}`: {:#?}",
                with_code(&r, code)
            );
        }
    }
}

#[test]
fn check_corpus_covers_every_analysis_code_both_ways() {
    for code in CODES {
        assert!(
            CORPUS.iter().any(|c| c.1.contains(&code)),
            "{code} never must"
        );
        assert!(
            CORPUS.iter().any(|c| c.2.contains(&code)),
            "{code} never must-not"
        );
    }
}

#[test]
fn check_every_finding_says_how_it_stands() {
    for (name, ..) in CORPUS {
        let r = analyse(&format!("tests/check/{name}.ha"));
        for d in &r.diagnostics {
            assert!(CODES.contains(&d.code), "{name}: unknown code {}", d.code);
            let s = note(d, "status: ");
            assert!(
                s.starts_with("status: proved") || s.starts_with("status: witnessed"),
                "{name}: {s}"
            );
        }
    }
}

#[test]
fn check_navigation_is_free_of_chattering_zeno_and_unreachable_behaviours() {
    let r = analyse("automata/navigation.ha");
    for code in [
        "chattering",
        "zeno",
        "unreachable-behaviour",
        "instantaneous-cycle",
    ] {
        assert!(
            with_code(&r, code).is_empty(),
            "navigation: {code}: {:#?}",
            with_code(&r, code)
        );
    }
    // The searches that could not decide say so.
    assert!(r
        .claims
        .iter()
        .any(|c| c.code == "chattering" && c.status == Status::Budget));
}

#[test]
fn check_hard_switch_chatters_on_the_safety_circle_with_a_confirmed_witness() {
    let r = analyse("automata/hard_switch.ha");
    let ch = with_code(&r, "chattering");
    assert_eq!(ch.len(), 1, "{:#?}", r.diagnostics);
    let d = ch[0];
    // The witness lies on the safety circle |obstacle − p| = d_o = 0.2 m (Newton projection to
    // a relative 1e-9; the printed witness has 6 decimals: 1e-5 m).
    let dx = witness_value(d, "obstacle.x") - witness_value(d, "p.x");
    let dy = witness_value(d, "obstacle.y") - witness_value(d, "p.y");
    assert!((dx.hypot(dy) - 0.2).abs() < 1e-5, "{}", dx.hypot(dy));
    assert!(note(d, "witness").contains("sensed = true"));
    // Goal attraction pushes in (the normal points outward), obstacle avoidance pushes out.
    let n = note(d, "normal components");
    let vals: Vec<f64> = n[n.find("): ").unwrap()..]
        .split(" = ")
        .skip(1)
        .map(|s| s.split(',').next().unwrap().trim().parse().unwrap())
        .collect();
    assert_eq!(vals.len(), 2, "{n}");
    assert!(vals[0] * vals[1] < 0.0, "{n}");
    // Obstacle avoidance moves radially at |u_oa| = c/(d_o² + eps) = 0.5/10.04 m/s.
    assert!((vals[1] - 0.5 / 10.04).abs() < 1e-6, "{n}");
    assert!(vals[0] < 0.0 && vals[0] >= -0.05 - 1e-9, "{n}");
    let c = note(d, "confirmed: ");
    assert!(c.contains("switches in"), "{c}");
    assert!(r
        .runs
        .iter()
        .any(|run| run.name.starts_with("chattering") && !run.rows.is_empty()));
}

fn accumulation(d: &Diagnostic) -> f64 {
    let m = &d.message;
    let at = m.find("t ≈ ").unwrap() + "t ≈ ".len();
    m[at..].split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn check_bouncing_ball_accumulates_where_the_closed_form_says() {
    let r = analyse("tests/check/bouncing_ball.ha");
    let z = with_code(&r, "zeno");
    assert_eq!(z.len(), 1);
    let (g, e, h0) = (9.81f64, 0.8, 1.0);
    let t_star = (2.0 * h0 / g).sqrt() * (1.0 + 2.0 * e / (1.0 - e));
    // The detector extrapolates from 8 ratios of located events (event_tol 1e-9 s): 0.1 %.
    assert!(
        (accumulation(z[0]) - t_star).abs() < 1e-3 * t_star,
        "{}",
        accumulation(z[0])
    );
    assert!(note(z[0], "confirmed: ").contains("Zeno detector"));
}

#[test]
fn check_water_tanks_accumulate_at_eight_seconds() {
    let r = analyse("tests/check/water_tanks.ha");
    let z = with_code(&r, "zeno");
    assert_eq!(z.len(), 1);
    assert!(
        (accumulation(z[0]) - 8.0).abs() < 8e-3,
        "{}",
        accumulation(z[0])
    );
}

#[test]
fn check_hysteresis_and_timers_get_non_zeno_certificates() {
    for (name, tau) in [
        ("thermostat_hysteresis", 2.0 / 30.0),
        ("timer", 0.99),
        ("transversal", 0.99),
    ] {
        let r = analyse(&format!("tests/check/{name}.ha"));
        let cert = r
            .claims
            .iter()
            .find(|c| c.code == "zeno" && c.status == Status::Proved)
            .unwrap_or_else(|| panic!("{name}: no certificate: {:#?}", r.claims));
        let at = cert.text.find("at least ").unwrap() + "at least ".len();
        let t: f64 = cert.text[at..].split(' ').next().unwrap().parse().unwrap();
        assert!(t >= tau, "{name}: {}", cert.text);
    }
}

#[test]
fn check_undefined_value_witness_traps_and_guarded_one_is_proved() {
    let r = analyse("tests/check/undefined.ha");
    let d = with_code(&r, "undefined-value");
    assert_eq!(d.len(), 1);
    assert!(witness_value(d[0], "x") <= 0.0);
    let r = analyse("tests/check/undefined_guarded.ha");
    assert!(
        !r.claims.iter().any(|c| c.code == "undefined-value"),
        "{:#?}",
        r.claims
    );
}

#[test]
fn check_overlap_names_the_overlapping_pair_only() {
    let r = analyse("tests/check/overlap.ha");
    let d = with_code(&r, "overlapping-edges");
    assert_eq!(d.len(), 1);
    assert!(d[0].message.contains("`a -> b`") && d[0].message.contains("`a -> c`"));
    assert!(!d[0].message.contains("`b -> "), "{}", d[0].message);
    let x = witness_value(d[0], "x");
    assert!(x > 0.0 && x < 1.0, "{x}");
}

#[test]
fn check_instantaneous_cycle_is_an_error_confirmed_by_a_run() {
    let r = analyse("tests/check/instantaneous.ha");
    let d = with_code(&r, "instantaneous-cycle");
    assert_eq!(d.len(), 1);
    assert!(d[0].is_error());
    assert!(note(d[0], "confirmed: ").contains("instantaneous-cycle"));
}

#[test]
fn check_constant_guards_are_decided_and_end() {
    // Guards that fold to constants: `false` is dead, `true` both ways is an instantaneous cycle.
    // (A constant-true guard once compiled to an unpatched backward jump and hung the checker.)
    let src = "automaton k\nvar x: real = 0 in [0, 1]\nbehaviour a { der x = 1 }\n\
               behaviour b { der x = 1 }\nbehaviour c { der x = 0 }\ninitial a\n\
               a -> c when false\na -> b when true\nb -> a when true\n";
    let loaded = hexa::load(src, &[]);
    assert!(!loaded.has_errors(), "{:#?}", loaded.diagnostics);
    let r = analysis::analyse(loaded.model.as_ref().unwrap(), &Options::default());
    assert_eq!(with_code(&r, "dead-edge").len(), 1, "{:#?}", r.diagnostics);
    assert_eq!(
        with_code(&r, "instantaneous-cycle").len(),
        1,
        "{:#?}",
        r.diagnostics
    );
    assert_eq!(
        with_code(&r, "unreachable-behaviour").len(),
        1,
        "{:#?}",
        r.diagnostics
    );
}

#[test]
fn check_tiny_budgets_end_undecided_without_panicking() {
    let options = Options {
        budget: 1,
        samples: 1,
        ..Default::default()
    };
    for path in ["automata/navigation.ha", "tests/check/shadowed_edge.ha"] {
        let r = analyse_with(path, &options);
        // With one box per proof nothing is proved dead or shadowed.
        assert!(with_code(&r, "dead-edge").is_empty());
        assert!(with_code(&r, "shadowed-edge").is_empty());
    }
}

#[test]
fn check_cli_explains_codes_and_writes_witness_runs() {
    let exe = env!("CARGO_BIN_EXE_hexa");
    let out = std::process::Command::new(exe)
        .args(["check", "--explain", "chattering"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("chattering:") && text.contains("pos -> neg"));
    let dir = std::env::temp_dir().join(format!("hexa-check-witness-{}", std::process::id()));
    let out = std::process::Command::new(exe)
        .args(["check", "tests/check/sign.ha", "--witness"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("sign-chattering-1.csv")).unwrap();
    assert!(csv.starts_with("t,behaviour,edge,x"));
    assert!(csv.lines().filter(|l| l.contains("pos -> neg")).count() >= 10);
    let _ = std::fs::remove_dir_all(&dir);
    let out = std::process::Command::new(exe)
        .args([
            "check",
            "tests/check/thermostat_hysteresis.ha",
            "--explain",
            "zeno",
        ])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("non-Zeno certificate"));
}

mod fuzz {
    //! Random small automata from the shared grammar (`random_automaton`, also the fuzz targets'):
    //! the analysis ends, within its budget, without a panic.
    use super::*;
    use crate::random_automaton::{self, Kind};
    use proptest::prelude::*;

    fn automaton() -> impl Strategy<Value = String> {
        (
            proptest::collection::vec(any::<u8>(), 0..600),
            any::<bool>(),
        )
            .prop_map(|(bytes, robot)| {
                let kind = if robot { Kind::Robot } else { Kind::Closed };
                random_automaton::automaton(&bytes, kind)
            })
    }

    #[test]
    fn check_fuzz_grammar_mostly_makes_well_formed_automata() {
        use proptest::strategy::ValueTree;
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        let strategy = automaton();
        let ok = (0..40)
            .filter(|_| {
                let src = strategy.new_tree(&mut runner).unwrap().current();
                let l = hexa::load(&src, &[]);
                l.model.is_some() && !l.has_errors()
            })
            .count();
        assert!(ok >= 20, "only {ok} of 40 generated automata load");
    }

    proptest! {
        // A fixed seed: the same 24 automata every run (the fuzz target `check` explores).
        #![proptest_config(ProptestConfig {
            cases: 24,
            rng_seed: proptest::test_runner::RngSeed::Fixed(8),
            ..ProptestConfig::default()
        })]
        #[test]
        fn check_analysis_ends_without_panic_on_random_automata(src in automaton()) {
            let loaded = hexa::load(&src, &[]);
            if let (Some(m), false) = (&loaded.model, loaded.has_errors()) {
                let r = analysis::analyse(m, &crate::fuzz_harness::check_options());
                for d in &r.diagnostics {
                    prop_assert!(CODES.contains(&d.code));
                }
            }
        }
    }
}
