//! The checker's analyses (`hexa_check`) on the corpus in `tests/check/` and on the paper's
//! automata in `automata/`: each case must or must not be flagged with a code. The tests read a
//! finding's data (its standing, witness, certificate), never its notes.

use crate::cli::{run as hexa, Ran};
use hexa::diag::finding::{Certificate, Confirmation, DwellBound, RunEnd, RunResult};
use hexa::diag::{Code, Diagnostic, Search, Standing, Witness};
use hexa_check::{self as analysis, Options, Report};
use hexa_core::sema::model::Value;

fn analyse_with(path: &str, options: &Options) -> Report {
    let src = std::fs::read_to_string(crate::at(path)).unwrap();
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

fn with_code(r: &Report, code: Code) -> Vec<&Diagnostic> {
    r.diagnostics.iter().filter(|d| d.code == code).collect()
}

fn searches(r: &Report, code: Code) -> Vec<&Search> {
    r.searches.iter().filter(|s| s.code == code).collect()
}

/// The finding's one witness.
fn witness(d: &Diagnostic) -> &Witness {
    assert_eq!(d.witnesses.len(), 1, "{d:#?}");
    &d.witnesses[0]
}

/// The value of `name` in a witness.
fn value(w: &Witness, name: &str) -> Value {
    w.state
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no `{name}` in {w:#?}"))
        .1
}

fn real(w: &Witness, name: &str) -> f64 {
    match value(w, name) {
        Value::Real(x) => x,
        other => panic!("`{name}` is {other:?}"),
    }
}

fn vec2(w: &Witness, name: &str) -> [f64; 2] {
    match value(w, name) {
        Value::Vec2(v) => v,
        other => panic!("`{name}` is {other:?}"),
    }
}

/// The confirming run of a witness, which must have been made.
fn run(w: &Witness) -> &RunResult {
    match &w.run {
        Some(Confirmation::Run(r)) => r,
        other => panic!("no confirming run: {other:?}"),
    }
}

/// The codes the analysis reports.
fn analysis_codes() -> impl Iterator<Item = Code> {
    Code::ALL.iter().copied().filter(|c| c.is_analysis())
}

/// (file, codes that must be reported, codes that must not).
const CORPUS: &[(&str, &[Code], &[Code])] = &[
    (
        "thermostat_hysteresis",
        &[],
        &[Code::Chattering, Code::Zeno],
    ),
    (
        "thermostat_no_hysteresis",
        &[Code::Chattering],
        &[Code::Zeno],
    ),
    ("sign", &[Code::Chattering], &[Code::InstantaneousCycle]),
    (
        "bouncing_ball",
        &[Code::Zeno],
        &[Code::InstantaneousCycle, Code::Chattering],
    ),
    (
        "water_tanks",
        &[Code::Zeno, Code::InstantaneousCycle],
        &[Code::Chattering],
    ),
    (
        "squash_ball",
        &[Code::Zeno],
        &[Code::Chattering, Code::InstantaneousCycle],
    ),
    (
        "unequal_tanks",
        &[Code::Zeno, Code::InstantaneousCycle],
        &[Code::Chattering],
    ),
    (
        "climb_once",
        &[],
        &[Code::Zeno, Code::Chattering, Code::InstantaneousCycle],
    ),
    (
        "tangent_square",
        &[Code::UndefinedValue],
        &[Code::Zeno, Code::Chattering, Code::InstantaneousCycle],
    ),
    (
        "empty_corner",
        &[Code::InstantaneousCycle],
        &[Code::Chattering, Code::Zeno],
    ),
    (
        "corner_round",
        &[Code::InstantaneousCycle],
        &[Code::Chattering, Code::Zeno],
    ),
    (
        "full_corner",
        &[Code::InstantaneousCycle],
        &[Code::Chattering, Code::Zeno],
    ),
    (
        "transversal",
        &[],
        &[
            Code::Chattering,
            Code::Zeno,
            Code::InstantaneousCycle,
            Code::OverlappingEdges,
        ],
    ),
    (
        "dead_edge",
        &[Code::DeadEdge, Code::UnreachableBehaviour],
        &[Code::ShadowedEdge],
    ),
    (
        "shadowed_edge",
        &[Code::ShadowedEdge, Code::UnreachableBehaviour],
        &[Code::DeadEdge],
    ),
    (
        "overlap",
        &[Code::OverlappingEdges],
        &[
            Code::DeadEdge,
            Code::ShadowedEdge,
            Code::UnreachableBehaviour,
        ],
    ),
    (
        "instantaneous",
        &[Code::InstantaneousCycle],
        &[Code::Chattering],
    ),
    (
        "instantaneous_reset",
        &[],
        &[Code::InstantaneousCycle, Code::Zeno],
    ),
    (
        "timer",
        &[],
        &[Code::Zeno, Code::Chattering, Code::InstantaneousCycle],
    ),
    ("thin_guard", &[Code::ThinFatGuard], &[]),
    ("wide_guard", &[], &[Code::ThinFatGuard]),
    ("undefined", &[Code::UndefinedValue], &[]),
    ("undefined_guarded", &[], &[Code::UndefinedValue]),
    ("clearance_domain", &[], &[Code::UndefinedValue]),
    ("undefined_no_domain", &[Code::UndefinedValue], &[]),
    (
        "huge_trig",
        &[Code::DeadEdge, Code::UnreachableBehaviour],
        &[Code::UndefinedValue],
    ),
    (
        "unbounded_far_edge",
        &[],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "unbounded_dead_edge",
        &[
            Code::DeadEdge,
            Code::ShadowedEdge,
            Code::UnreachableBehaviour,
            // `a -> timer` with `a -> first` and `a -> late` at t > 100; `x * x` overflowing.
            Code::OverlappingEdges,
            Code::UndefinedValue,
        ],
        &[],
    ),
    // Decided only with a larger budget (see `check_more_effort_decides_what_the_default_leaves_open`).
    (
        "needs_budget",
        &[],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "no_sliding_apart",
        &[],
        &[Code::Chattering, Code::Zeno, Code::InstantaneousCycle],
    ),
    ("no_sliding_still", &[], &[Code::Chattering, Code::Zeno]),
    ("no_sliding_unbounded", &[], &[Code::Chattering, Code::Zeno]),
    ("sliding_far_away", &[Code::Chattering], &[Code::DeadEdge]),
    (
        "tangent",
        &[Code::UndefinedValue],
        &[Code::Chattering, Code::Zeno],
    ),
    (
        "overlap_allowed",
        &[],
        &[Code::OverlappingEdges, Code::InstantaneousCycle],
    ),
    ("corner", &[Code::Chattering], &[Code::OverlappingEdges]),
    (
        "if_dead_edge",
        &[Code::DeadEdge, Code::UnreachableBehaviour],
        &[Code::ShadowedEdge],
    ),
    ("if_guarded", &[], &[Code::UndefinedValue]),
    (
        "norm_in_box",
        &[Code::DeadEdge, Code::UnreachableBehaviour],
        &[Code::UndefinedValue, Code::ShadowedEdge],
    ),
    (
        "unit_shape",
        &[Code::ShadowedEdge, Code::UnreachableBehaviour],
        &[Code::UndefinedValue],
    ),
    ("point_undefined", &[Code::UndefinedValue], &[]),
    ("limit_undefined", &[Code::UndefinedValue], &[]),
    (
        "line_dist_undefined",
        &[Code::UndefinedValue, Code::OverlappingEdges],
        &[],
    ),
    ("facts_domain", &[], &[Code::UndefinedValue]),
    ("clock", &[], &[Code::Zeno, Code::InstantaneousCycle]),
    ("lag", &[], &[Code::Zeno, Code::InstantaneousCycle]),
    (
        "progress_at_entry",
        &[],
        &[Code::InstantaneousCycle, Code::Zeno],
    ),
    (
        "facts_across_jump",
        &[],
        &[Code::InstantaneousCycle, Code::Zeno],
    ),
    (
        "overlap_near",
        &[Code::OverlappingEdges],
        &[Code::InstantaneousCycle, Code::UnreachableBehaviour],
    ),
    (
        "complement",
        &[],
        &[Code::OverlappingEdges, Code::DeadEdge, Code::ShadowedEdge],
    ),
    ("apart_after_reset", &[], &[Code::Chattering, Code::Zeno]),
    ("grow_rate", &[Code::Zeno], &[Code::InstantaneousCycle]),
    ("grow_heating", &[Code::Zeno], &[Code::InstantaneousCycle]),
    ("grow_clock", &[Code::Zeno], &[Code::InstantaneousCycle]),
    (
        "range_reset_const",
        &[Code::RangeBroken],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "range_climb",
        &[Code::RangeBroken, Code::OverlappingEdges],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "range_flow_out",
        &[Code::RangeBroken],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "range_trap_entry",
        &[Code::RangeBroken],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "range_kept",
        &[Code::DeadEdge, Code::UnreachableBehaviour],
        &[Code::RangeBroken],
    ),
    // Rounds proved to take time by a stretch longer than two edges (`check_stretches_…`).
    (
        "stretch_clock",
        &[],
        &[Code::InstantaneousCycle, Code::Zeno],
    ),
    ("stretch_away", &[], &[Code::InstantaneousCycle, Code::Zeno]),
    ("stretch_four", &[], &[Code::InstantaneousCycle, Code::Zeno]),
    ("stretch_back", &[], &[Code::InstantaneousCycle, Code::Zeno]),
    ("stretch_sign", &[], &[Code::InstantaneousCycle, Code::Zeno]),
    (
        "stretch_two_resets",
        &[],
        &[Code::InstantaneousCycle, Code::Zeno],
    ),
    ("stretch_late", &[], &[Code::InstantaneousCycle, Code::Zeno]),
    // Answers that lie beyond the sample box (`check_witnesses_beyond_the_sample_box_…`).
    (
        "far_live_edge",
        &[],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "far_negative",
        &[],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "far_both",
        &[],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "far_chain",
        &[],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "far_timer",
        &[],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    (
        "far_dwell",
        &[],
        &[Code::DeadEdge, Code::UnreachableBehaviour, Code::Zeno],
    ),
    (
        "far_vec2",
        &[Code::UndefinedValue],
        &[Code::DeadEdge, Code::UnreachableBehaviour],
    ),
    ("far_undefined", &[Code::UndefinedValue], &[Code::DeadEdge]),
    ("far_overflow", &[Code::UndefinedValue], &[Code::Zeno]),
    (
        "far_overlap",
        &[Code::OverlappingEdges],
        &[Code::DeadEdge, Code::ShadowedEdge],
    ),
    (
        "far_shadowed",
        &[Code::OverlappingEdges],
        &[
            Code::DeadEdge,
            Code::ShadowedEdge,
            Code::UnreachableBehaviour,
        ],
    ),
    ("far_sliding", &[Code::Chattering], &[Code::DeadEdge]),
    (
        "far_instant",
        &[Code::InstantaneousCycle],
        &[Code::DeadEdge],
    ),
];

#[test]
fn check_complementary_comparisons_at_one_state_are_proved_exclusive() {
    // Every overlap search decided, none a finding: `abs(h) < 0.5` against its negation and
    // `x * y > 0` against `x * y <= 0` cannot hold together (a strict order leaves a float's
    // step); without the step each box that holds the boundary is undecided.
    let r = analyse("tests/check/complement.ha");
    assert!(r.diagnostics.is_empty(), "{:#?}", r.diagnostics);
    assert!(!r.has_open_searches(), "{:#?}", r.searches);
}

#[test]
fn check_a_way_back_that_reads_what_the_way_in_sets_is_taken_after_the_jump() {
    // `b -> a` compares x with `mark`, which `a -> b` sets: the pair is ruled out after the
    // jump, where x is still near the surface x = 1 and `back` needs x < 0.5. Bug2's `leave`
    // (it reads `hit_d`) the same way.
    for path in ["tests/check/apart_after_reset.ha", "automata/bug2.ha"] {
        let r = analyse(path);
        let found = searches(&r, Code::Chattering);
        assert_eq!(found.len(), 1, "{path}: {found:#?}");
        assert_eq!(found[0].standing, Standing::Proved, "{path}: {found:#?}");
        assert!(
            matches!(found[0].certificate, Some(Certificate::NoSliding { .. })),
            "{path}: {found:#?}"
        );
    }
}

#[test]
fn check_the_behaviour_sets_decide_every_search() {
    // The gate of CI: `hexa check automata/*.ha --deny warnings --deny undecided` exits 0.
    let mut files: Vec<String> = std::fs::read_dir(crate::at("automata"))
        .unwrap()
        .map(|e| e.unwrap().path().display().to_string())
        .filter(|p| p.ends_with(".ha"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "{files:?}");
    for path in &files {
        let r = analyse(path);
        assert!(r.diagnostics.is_empty(), "{path}: {:#?}", r.diagnostics);
        let open: Vec<&Search> = r
            .searches
            .iter()
            .filter(|s| !s.standing.is_decided())
            .collect();
        assert!(open.is_empty(), "{path}: {open:#?}");
    }
    let mut args: Vec<&str> = files.iter().map(String::as_str).collect();
    args.extend(["--deny", "warnings", "--deny", "undecided"]);
    let (code, _, err) = hexa_check(&args);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        err.matches("every search decided").count(),
        files.len(),
        "{err}"
    );
}

#[test]
fn check_corpus_flags_what_it_must_and_nothing_it_must_not() {
    assert!(CORPUS.len() >= 27);
    for (name, must, must_not) in CORPUS {
        let path = format!("tests/check/{name}.ha");
        let r = analyse(&path);
        for &code in *must {
            assert!(
                !with_code(&r, code).is_empty(),
                "{path}: expected `{code}`, got {:#?}",
                r.diagnostics
            );
        }
        for &code in *must_not {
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
    for code in analysis_codes() {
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
            assert!(d.code.is_analysis(), "{name}: unexpected code {}", d.code);
            assert!(
                d.standing.is_some_and(|s| s.is_decided()),
                "{name}: {:?}",
                d.standing
            );
            if d.code == Code::UnreachableBehaviour {
                assert!(
                    matches!(&d.certificate, Some(Certificate::Cut { edges }) if !edges.is_empty()),
                    "{name}: {d:#?}"
                );
            }
            // A witnessed finding carries its witness as data.
            assert_eq!(
                d.standing == Some(Standing::Witnessed),
                !d.witnesses.is_empty(),
                "{name}: {d:#?}"
            );
        }
        // What is no finding is a search record with its standing; none is "witnessed" but for
        // the priority overlaps of `any` edges, which carry their witness.
        for s in &r.searches {
            assert!(s.code.is_analysis(), "{name}: {s:?}");
            assert_eq!(
                matches!(s.standing, Standing::Sampled | Standing::Assumed),
                !s.sampled.is_empty(),
                "{name}: {s:?}"
            );
            if s.standing == Standing::Witnessed {
                assert!(s.witness.is_some(), "{name}: {s:?}");
            }
        }
    }
}

#[test]
fn check_instantaneous_cycles_are_proved_through_entry_values_resets_and_exact_bounds() {
    // Each needs one of: an entry value known to equal its expression right after the jump,
    // what a guard said of a value the reset does not touch, bounds not widened where an
    // operation is exact.
    for name in ["progress_at_entry", "facts_across_jump"] {
        let r = analyse(&format!("tests/check/{name}.ha"));
        let found = searches(&r, Code::InstantaneousCycle);
        assert!(!found.is_empty(), "{name}");
        for s in found {
            assert_eq!(s.standing, Standing::Proved, "{name}: {s:?}");
        }
    }
    // navigation.ha's eight cycles: each passes `follow_* -> goal_attraction` (progress since
    // entry) or the boundary band and `too_close` at its lower edge.
    let r = analyse("automata/navigation.ha");
    let found = searches(&r, Code::InstantaneousCycle);
    assert_eq!(found.len(), 8);
    assert!(
        found.iter().all(|s| s.standing == Standing::Proved),
        "{found:#?}"
    );
}

#[test]
fn check_navigation_is_free_of_chattering_zeno_and_unreachable_behaviours() {
    let r = analyse("automata/navigation.ha");
    for code in [
        Code::Chattering,
        Code::Zeno,
        Code::UnreachableBehaviour,
        Code::InstantaneousCycle,
    ] {
        assert!(
            with_code(&r, code).is_empty(),
            "navigation: {code}: {:#?}",
            with_code(&r, code)
        );
    }
    // Every search is decided: the absence of chattering proved for each pair, and each cycle
    // passes a boundary following that lasts `settle` (the timer certificate).
    assert!(!r.has_open_searches(), "{:#?}", r.searches);
    let chattering = searches(&r, Code::Chattering);
    assert_eq!(chattering.len(), 4, "{chattering:#?}");
    assert!(chattering.iter().all(|s| s.standing == Standing::Proved));
    let zeno = searches(&r, Code::Zeno);
    assert_eq!(zeno.len(), 8, "{zeno:#?}");
    for s in zeno {
        assert_eq!(s.standing, Standing::Proved, "{s:?}");
        assert!(
            // The timer bound: `settle`, 0.5 s, from below by a bisection on `dwell` (14
            // halvings of 60 s: within 4 ms).
            matches!(&s.certificate, Some(Certificate::NonZeno { dwell: DwellBound::Timer { .. }, min_round_s, .. }) if (0.496..=0.5).contains(min_round_s)),
            "{s:?}"
        );
    }
    // The paper's automaton (`settle = 0`): the same findings, but the searches for chattering
    // and Zeno are left undecided, and say so.
    let src = std::fs::read_to_string(crate::at("automata/navigation.ha")).unwrap();
    let loaded = hexa::load(&src, &["settle=0".parse().unwrap()]);
    let r = analysis::analyse(loaded.model.as_ref().unwrap(), &Options::default());
    assert!(r.diagnostics.is_empty(), "{:#?}", r.diagnostics);
    for code in [Code::Chattering, Code::Zeno] {
        assert!(
            searches(&r, code)
                .iter()
                .any(|s| s.standing == Standing::Undecided),
            "{code}"
        );
    }
}

#[test]
fn check_hard_switch_chatters_on_the_safety_circle_with_a_confirmed_witness() {
    let r = analyse("examples/findings/hard_switch.ha");
    let ch = with_code(&r, Code::Chattering);
    assert_eq!(ch.len(), 1, "{:#?}", r.diagnostics);
    let w = witness(ch[0]);
    assert_eq!(w.behaviour.as_deref(), Some("goal_attraction"));
    // The witness lies on the safety circle |obstacle − p| = d_o = 0.2 m (Newton projection to
    // a relative 1e-9 of coordinates up to 10 m: 1e-7 m).
    let (o, p) = (vec2(w, "obstacle"), vec2(w, "p"));
    let d = (o[0] - p[0]).hypot(o[1] - p[1]);
    assert!((d - 0.2).abs() < 1e-7, "{d}");
    assert_eq!(value(w, "sensed"), Value::Bool(true));
    // Goal attraction pushes in (the normal points outward), obstacle avoidance pushes out.
    let n: Vec<(&str, f64)> = w
        .normal_components
        .iter()
        .map(|(b, v)| (b.as_str(), *v))
        .collect();
    assert_eq!(n.len(), 2, "{n:?}");
    assert_eq!((n[0].0, n[1].0), ("goal_attraction", "avoid_obstacle"));
    let (na, nb) = (n[0].1, n[1].1);
    assert!(na * nb < 0.0, "{n:?}");
    // Obstacle avoidance moves radially at |u_oa| = c/(d_o² + eps) = 0.5/10.04 m/s.
    assert!((nb - 0.5 / 10.04).abs() < 1e-6, "{n:?}");
    assert!((-0.05 - 1e-9..0.0).contains(&na), "{n:?}");
    let run = run(w);
    assert!(run.confirmed && run.end == RunEnd::Chattering, "{run:?}");
    // The executor's detector counts 50 switches in a row (its default), each within dt.
    assert_eq!(run.switches, 50);
    assert!(run.window_s.is_some_and(|s| s <= 50.0 * 0.01), "{run:?}");
    assert!(r
        .runs
        .iter()
        .any(|run| run.name.starts_with("chattering") && !run.rows.is_empty()));
}

fn accumulation(d: &Diagnostic) -> f64 {
    witness(d)
        .accumulation
        .unwrap_or_else(|| panic!("no accumulation: {d:#?}"))
        .t_s
}

#[test]
fn check_bouncing_ball_accumulates_where_the_closed_form_says() {
    let r = analyse("tests/check/bouncing_ball.ha");
    let z = with_code(&r, Code::Zeno);
    assert_eq!(z.len(), 1);
    let (g, e, h0) = (9.81f64, 0.8, 1.0);
    let t_star = (2.0 * h0 / g).sqrt() * (1.0 + 2.0 * e / (1.0 - e));
    // The detector extrapolates from 8 ratios of located events (event_tol 1e-9 s): 0.1 %.
    assert!(
        (accumulation(z[0]) - t_star).abs() < 1e-3 * t_star,
        "{}",
        accumulation(z[0])
    );
    let w = witness(z[0]);
    let run = run(w);
    assert!(run.confirmed && run.end == RunEnd::Zeno, "{run:?}");
    // The state near the accumulation point: the ball is low and slow, in `fall`, after the
    // detector's last switch is within one step.
    assert_eq!(w.behaviour.as_deref(), Some("fall"));
    assert!(
        real(w, "h").abs() < 0.05 && real(w, "v").abs() < 1.0,
        "{w:?}"
    );
    let last = run.last_switch_t_s.unwrap();
    assert!(
        last < t_star && w.t_s.is_some_and(|t| (t - last).abs() <= 0.01 + 1e-9),
        "{w:?}"
    );
}

#[test]
fn check_water_tanks_accumulate_at_eight_seconds() {
    let r = analyse("tests/check/water_tanks.ha");
    let z = with_code(&r, Code::Zeno);
    assert_eq!(z.len(), 1);
    assert!(
        (accumulation(z[0]) - 8.0).abs() < 8e-3,
        "{}",
        accumulation(z[0])
    );
}

/// The one `zeno` finding of `tests/check/{name}.ha`: its accumulation, with a confirmed run.
fn zeno_accumulation(name: &str) -> hexa::diag::finding::Accumulation {
    let r = analyse(&format!("tests/check/{name}.ha"));
    let z = with_code(&r, Code::Zeno);
    assert_eq!(z.len(), 1, "{name}: {:#?}", r.diagnostics);
    let w = witness(z[0]);
    let run = run(w);
    assert!(run.confirmed && run.end == RunEnd::Zeno, "{name}: {run:?}");
    w.accumulation
        .unwrap_or_else(|| panic!("{name}: no accumulation"))
}

#[test]
fn check_a_ball_that_squashes_accumulates_over_rounds_of_three_switches() {
    let a = zeno_accumulation("squash_ball");
    let (g, e, k, h0) = (9.81f64, 0.8, 0.02, 1.0);
    let t_star = (2.0 * h0 / g).sqrt() + (2.0 * g * h0).sqrt() * (k + 2.0 * e / g) / (1.0 - e);
    // As for the bouncing ball: the detector's extrapolation over 8 ratios of rounds, 0.1 %.
    assert!((a.t_s - t_star).abs() < 1e-3 * t_star, "{a:?}");
    assert_eq!(a.period, 3, "{a:?}");
    assert!((a.ratio - e).abs() < 1e-3, "{a:?}");
}

#[test]
fn check_two_tanks_with_unequal_rates_accumulate_at_five_seconds() {
    let a = zeno_accumulation("unequal_tanks");
    // (x1 + x2)(0) / (v1 + v2 − w) = 1.5 / 0.3 = 5 s, 0.1 %.
    assert!((a.t_s - 5.0).abs() < 5e-3, "{a:?}");
    assert_eq!(a.period, 2, "{a:?}");
    assert!((a.ratio - 2.0 / 7.0).abs() < 1e-3, "{a:?}");
}

#[test]
fn check_the_tanks_both_empty_are_an_instantaneous_cycle_where_their_zeno_accumulates() {
    // Both guards hold only where both tanks are empty, x1 = x2 = 0, a corner of their ranges
    // and the point the Zeno run accumulates at: there `fill1 -> fill2` and `fill2 -> fill1`
    // fire in turn without end, and the executor started there stops with
    // `instantaneous-cycle` at t = 0. The Zeno finding of the run from the initial state stays.
    for name in ["water_tanks", "unequal_tanks"] {
        let r = analyse(&format!("tests/check/{name}.ha"));
        let d = with_code(&r, Code::InstantaneousCycle);
        assert_eq!(d.len(), 1, "{name}: {:#?}", r.diagnostics);
        assert_eq!(d[0].standing, Some(Standing::Witnessed), "{name}");
        let w = witness(d[0]);
        assert_eq!((real(w, "x1"), real(w, "x2")), (0.0, 0.0), "{name}: {w:?}");
        let run = run(w);
        assert!(run.confirmed && run.t_end_s == 0.0, "{name}: {run:?}");
        assert_eq!(with_code(&r, Code::Zeno).len(), 1, "{name}");
        // Its Zeno question is answered by the cycle: no search of it is left open.
        assert!(
            !r.searches
                .iter()
                .any(|s| matches!(s.code, Code::Zeno | Code::InstantaneousCycle)
                    && !s.standing.is_decided()),
            "{name}: {:#?}",
            r.searches
        );
    }
}

#[test]
fn check_the_tanks_do_not_chatter_where_their_switching_accumulates() {
    // Near the corner x1 = x2 = 0, where the switching accumulates, `x2 <= 0` is held on its
    // surface only with the share of time in `fill1` α where 0 = α·(−v2) + (1 − α)·(w − v2),
    // α = (w − v2)/w, and `x1 <= 0` only where 0 = α·(w − v1) + (1 − α)·(−v1), α = v1/w: 1/3
    // and 2/3 for the water tanks, 0.3 and 0.6 for the unequal ones. No one share does both: no
    // sliding, proved (the switching only accumulates, as Zeno), and the proof's claims are
    // re-checked.
    for name in ["water_tanks", "unequal_tanks"] {
        let r = analyse(&format!("tests/check/{name}.ha"));
        assert!(with_code(&r, Code::Chattering).is_empty(), "{name}");
        let s = searches(&r, Code::Chattering);
        assert_eq!(s.len(), 1, "{name}: {s:#?}");
        assert_eq!(s[0].standing, Standing::Proved, "{name}: {s:#?}");
        assert!(!r.has_open_searches(), "{name}: {:#?}", r.searches);
        let slides = r
            .claims
            .iter()
            .filter(|c| c.kind == analysis::recheck::Kind::NoSliding)
            .count();
        assert!(slides >= 1, "{name}");
        assert!(
            r.recheck.failures.is_empty(),
            "{name}: {:#?}",
            r.recheck.failures
        );
        let (_, confirmed, _) = r
            .recheck
            .counts
            .iter()
            .find(|c| c.0 == analysis::recheck::Kind::NoSliding)
            .copied()
            .unwrap_or_else(|| panic!("{name}: {:?}", r.recheck.counts));
        assert_eq!(confirmed, slides, "{name}: {:?}", r.recheck.counts);
    }
}

#[test]
fn check_guards_that_hold_together_only_at_a_corner_of_the_ranges_are_witnessed_there() {
    // Each file's run reaches the corner at t = 2 s and stops there with `instantaneous-cycle`
    // (the files' comments); the checker's witness is the corner, its run stops at t = 0, and
    // nothing is left open.
    for (name, corner) in [
        ("empty_corner", 0.0),
        ("corner_round", 0.0),
        ("full_corner", 2.0),
    ] {
        let path = format!("tests/check/{name}.ha");
        let r = analyse(&path);
        let d = with_code(&r, Code::InstantaneousCycle);
        assert_eq!(d.len(), 1, "{name}: {:#?}", r.diagnostics);
        let w = witness(d[0]);
        assert_eq!(
            (real(w, "x"), real(w, "y")),
            (corner, corner),
            "{name}: {w:?}"
        );
        let run = run(w);
        assert!(run.confirmed && run.t_end_s == 0.0, "{name}: {run:?}");
        assert!(!r.has_open_searches(), "{name}: {:#?}", r.searches);
        let (code, out, err) = crate::cli::run(&["run", &path]);
        assert_eq!(code, 1, "{name}: {err}");
        assert!(
            out.contains("instantaneous cycle at t = 2.000000 s"),
            "{name}: {out}"
        );
    }
}

#[test]
fn check_a_cycle_that_goes_round_once_at_most_is_proved_not_zeno() {
    // Right after the first edge the guard back needs a comparison changed that the flow moves
    // only away from: |p| < 1 under p' = p (d|p|/dt = |p|), x < 1 under x' = 0.5, x² + y² < 4
    // under (x, y)' = (x, y). The runs switch once (climb_once, at t = 1 s) or never.
    for (name, entry, edge, behaviour) in [
        ("tangent", "spin -> drift", "drift -> spin", "drift"),
        ("climb_once", "slow -> fast", "fast -> slow", "fast"),
        ("tangent_square", "spin -> drift", "drift -> spin", "drift"),
    ] {
        let r = analyse(&format!("tests/check/{name}.ha"));
        assert!(with_code(&r, Code::Zeno).is_empty(), "{name}");
        // Every search decided: none rests on a range a flow breaks (the tangent files
        // declare none).
        assert!(
            r.searches.iter().all(|s| s.standing.is_decided()),
            "{name}: {:#?}",
            r.searches
        );
        let z = searches(&r, Code::Zeno);
        assert_eq!(z.len(), 1, "{name}: {z:#?}");
        assert_eq!(z[0].standing, Standing::Proved, "{name}");
        match &z[0].certificate {
            Some(Certificate::OnceAtMost {
                entry: e,
                edge: g,
                behaviour: b,
                cycle,
            }) => {
                assert_eq!(
                    (e.as_str(), g.as_str(), b.as_str()),
                    (entry, edge, behaviour)
                );
                assert_eq!(cycle.len(), 3, "{name}: {cycle:?}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    // A cycle whose flow does bring the guard back is not so proved: the bouncing ball's
    // reset turns v up and the flow brings h back to 0 (witnessed Zeno).
    let r = analyse("tests/check/bouncing_ball.ha");
    assert!(!searches(&r, Code::Zeno)
        .iter()
        .any(|s| matches!(s.certificate, Some(Certificate::OnceAtMost { .. }))));
    assert_eq!(with_code(&r, Code::Zeno).len(), 1);
}

#[test]
fn check_a_cycle_that_goes_round_once_at_most_by_cases_is_proved_not_zeno() {
    // A variable no edge of the cycle sets and no behaviour moves keeps its value while the run
    // goes round: over each part of its domain one behaviour, once entered, is never left. In
    // facts_across_jump s = x·y − 0.01 moves at −y in both behaviours. The parts are cut at 0.
    let (name, variable, low, high) = (
        "facts_across_jump",
        "y",
        ("a -> b", "b -> a", "b"),
        ("b -> a", "a -> b", "a"),
    );
    {
        let r = analyse(&format!("tests/check/{name}.ha"));
        assert!(with_code(&r, Code::Zeno).is_empty(), "{name}");
        let z = searches(&r, Code::Zeno);
        let s = z
            .iter()
            .find(|s| s.subject.starts_with("a -> b -> a"))
            .unwrap_or_else(|| panic!("{name}: {z:#?}"));
        assert_eq!(s.standing, Standing::Proved, "{name}: {s:#?}");
        let Some(Certificate::OnceAtMostByCases {
            variable: v, cases, ..
        }) = &s.certificate
        else {
            panic!("{name}: {s:#?}")
        };
        assert_eq!(v, variable, "{name}");
        let got: Vec<(f64, f64, &str, &str, &str)> = cases
            .iter()
            .map(|c| {
                (
                    c.lo,
                    c.hi,
                    c.entry.as_str(),
                    c.edge.as_str(),
                    c.behaviour.as_str(),
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                (-1.0, 0.0, low.0, low.1, low.2),
                (0.0, 1.0, high.0, high.1, high.2)
            ],
            "{name}"
        );
        // Its claims are re-checked: none fails.
        assert!(
            r.recheck.failures.is_empty(),
            "{name}: {:#?}",
            r.recheck.failures
        );
    }
    // The run that confirms the comment: from (0.5, 0.1) it switches twice (`b -> a` at
    // t = 0.4 s, where x·y = 0.01) and never again.
    let (code, out, err) = crate::cli::run(&["run", "tests/check/facts_across_jump.ha"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("1 × a -> b") && out.contains("1 × b -> a"),
        "{out}"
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
        let cert = searches(&r, Code::Zeno)
            .into_iter()
            .find(|s| s.standing == Standing::Proved)
            .unwrap_or_else(|| panic!("{name}: no certificate: {:#?}", r.searches));
        match &cert.certificate {
            Some(Certificate::NonZeno {
                cycle, min_round_s, ..
            }) => {
                assert!(*min_round_s >= tau, "{name}: {cert:?}");
                assert_eq!(cycle.first(), cycle.last(), "{name}: {cycle:?}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// The clock certificate of the one cycle of a file: (variable, reset value, travel, rate,
/// min_round_s).
fn clock_certificate(path: &str) -> (String, f64, f64, f64, f64) {
    let r = analyse(path);
    let zeno = searches(&r, Code::Zeno);
    assert_eq!(zeno.len(), 1, "{zeno:#?}");
    assert_eq!(zeno[0].standing, Standing::Proved);
    match &zeno[0].certificate {
        Some(Certificate::NonZeno {
            min_round_s,
            dwell:
                DwellBound::Clock {
                    variable,
                    value,
                    travel,
                    rate_per_s,
                    ..
                },
            ..
        }) => (variable.clone(), *value, *travel, *rate_per_s, *min_round_s),
        other => panic!("{path}: {other:#?}"),
    }
}

#[test]
fn check_clocks_reset_on_one_edge_give_non_zeno_certificates() {
    // c := 0, der c = 1, guard c >= 1: a round takes 1 s (the bisection stops 2⁻²⁰ of the
    // variable's room short of it).
    let (v, k, d, r, t) = clock_certificate("tests/check/clock.ha");
    assert_eq!((v.as_str(), k, r), ("c", 0.0, 1.0));
    assert!((d - 1.0).abs() < 1e-4 && (t - 1.0).abs() < 1e-4, "{d} {t}");
    // lag := -1, rates 0.5 and 1, guard lag >= 1: a travel of 2 at rate 1 at most.
    let (v, k, d, r, t) = clock_certificate("tests/check/lag.ha");
    assert_eq!((v.as_str(), k, r), ("lag", -1.0, 1.0));
    assert!((d - 2.0).abs() < 1e-4 && (t - 2.0).abs() < 1e-4, "{d} {t}");
}

#[test]
fn check_undefined_value_witness_traps_and_guarded_one_is_proved() {
    let r = analyse("tests/check/undefined.ha");
    let d = with_code(&r, Code::UndefinedValue);
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].standing, Some(Standing::Witnessed));
    assert!(real(witness(d[0]), "x") <= 0.0);
    // y's range: broken at -100 (ln 0.5 < 0 there), and decided at 100, where ln x, at most 0
    // where it is defined, is undefined throughout the boxes of negative x.
    let broken = with_code(&r, Code::RangeBroken);
    assert_eq!(broken.len(), 1, "{broken:#?}");
    assert!(
        broken[0].message.contains("at y = -100"),
        "{}",
        broken[0].message
    );
    assert!(!r.has_open_searches(), "{:#?}", r.searches);
    let r = analyse("tests/check/undefined_guarded.ha");
    // Proved defined: no finding, and no search left open.
    assert!(
        searches(&r, Code::UndefinedValue).is_empty(),
        "{:#?}",
        r.searches
    );
}

#[test]
fn check_norms_and_sums_of_squares_over_a_box_are_proved_bounded_and_defined() {
    let r = analyse("tests/check/norm_in_box.ha");
    let dead = with_code(&r, Code::DeadEdge);
    assert_eq!(dead.len(), 2, "{dead:#?}");
    assert!(dead.iter().all(|d| d.standing == Some(Standing::Proved)));
    assert!(!r.has_open_searches(), "{:#?}", r.searches);
    // k/|e|·e is bounded by |k| however small |e| is; the edge is shadowed (proved), and the
    // flows, 0/0 only inside the disk an earlier edge leaves by, are proved defined.
    let r = analyse("tests/check/unit_shape.ha");
    let sh = with_code(&r, Code::ShadowedEdge);
    assert_eq!(sh.len(), 1);
    assert_eq!(sh[0].standing, Some(Standing::Proved));
    assert!(
        searches(&r, Code::UndefinedValue).is_empty(),
        "{:#?}",
        r.searches
    );
}

#[test]
fn check_undefined_value_at_a_single_point_is_found_by_newton_steps() {
    let r = analyse("tests/check/point_undefined.ha");
    let d = with_code(&r, Code::UndefinedValue);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].standing, Some(Standing::Witnessed));
    let w = witness(d[0]);
    assert_eq!(w.behaviour.as_deref(), Some("push"));
    // Exactly the point: the machine's 0/0.
    assert_eq!(vec2(w, "p"), vec2(w, "obstacle"));
    let help = d[0].help.as_deref().unwrap_or_default();
    assert!(
        help.contains("invariant") && help.contains("guard"),
        "{help}"
    );
    // `held`'s invariant excludes the point: proved defined there (what the invariant
    // compares is known where its flows run).
    assert!(
        searches(&r, Code::UndefinedValue).is_empty(),
        "{:#?}",
        r.searches
    );
}

#[test]
fn check_limit_and_line_dist_are_searched_where_their_column_says_they_are_undefined() {
    // Each a single point no sample lands on, found by Newton steps onto the case its
    // partiality column gives (before the column, each search ended undecided): limit([0, 0],
    // 0) at p = goal, line_dist(goal, start, p) at p = start; where an edge leaves before, or
    // an `if` reads it only apart, proved defined.
    // The point is a parameter's (`goal`, `start`), which no sample of p lands on.
    for name in ["limit_undefined", "line_dist_undefined"] {
        let path = format!("tests/check/{name}.ha");
        let r = analyse(&path);
        let d = with_code(&r, Code::UndefinedValue);
        assert_eq!(d.len(), 1, "{path}: {d:#?}");
        assert_eq!(d[0].standing, Some(Standing::Witnessed), "{path}");
        let w = witness(d[0]);
        assert_eq!(w.behaviour.as_deref(), Some("seek"), "{path}");
        // Exactly the point: the machine's 0/0.
        assert_eq!(vec2(w, "p"), [1.0, 2.0], "{path}");
        // The other behaviour's program is proved defined: no search left open.
        assert!(!r.has_open_searches(), "{path}: {:#?}", r.searches);
    }
}

#[test]
fn check_what_a_domain_compares_is_known_where_its_programs_run() {
    // u divides by norm(goal - p), two inputs: only the facts of the flow domain (`near`
    // false) and of the guard's path (`norm(e) > 1` passed) make it provably defined.
    let r = analyse("tests/check/facts_domain.ha");
    assert!(with_code(&r, Code::UndefinedValue).is_empty());
    assert!(!r.has_open_searches(), "{:#?}", r.searches);
    // The navigation automaton: every program is proved defined where it runs, and no step
    // jumps a fat guard's band (the rate of norm(e_oa) along u_ga is at most |u_x| + |u_y| ≤ 2 v0,
    // by the unit-vector bound and the domain's facts).
    let r = analyse("automata/navigation.ha");
    for code in [Code::UndefinedValue, Code::ThinFatGuard] {
        assert!(with_code(&r, code).is_empty());
        let open: Vec<_> = searches(&r, code)
            .into_iter()
            .filter(|s| !s.standing.is_decided())
            .collect();
        assert!(open.is_empty(), "{open:#?}");
    }
    let bands = searches(&r, Code::ThinFatGuard);
    assert_eq!(bands.len(), 4);
    assert!(bands.iter().all(|s| matches!(
        s.certificate,
        Some(Certificate::BandHolds { max_step, band, .. }) if max_step <= 2.0 * 0.05 * 0.01 * (1.0 + 1e-9) && band == 0.02
    )), "{bands:#?}");
}

#[test]
fn check_overlap_names_the_overlapping_pair_only() {
    let r = analyse("tests/check/overlap.ha");
    let d = with_code(&r, Code::OverlappingEdges);
    assert_eq!(d.len(), 1);
    assert!(d[0].message.contains("`a -> b`") && d[0].message.contains("`a -> c`"));
    assert!(!d[0].message.contains("`b -> "), "{}", d[0].message);
    let w = witness(d[0]);
    assert_eq!(
        (w.edge.as_deref(), w.behaviour.as_deref()),
        (Some("a -> c"), Some("a"))
    );
    let x = real(w, "x");
    assert!(x > 0.0 && x < 1.0, "{x}");
}

#[test]
fn check_instantaneous_cycle_is_an_error_confirmed_by_a_run() {
    let r = analyse("tests/check/instantaneous.ha");
    let d = with_code(&r, Code::InstantaneousCycle);
    assert_eq!(d.len(), 1);
    assert!(d[0].is_error());
    let run = run(witness(d[0]));
    assert!(run.confirmed, "{run:?}");
    assert_eq!(run.end, RunEnd::Error(Code::InstantaneousCycle));
    assert_eq!(run.t_end_s, 0.0);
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
    assert_eq!(
        with_code(&r, Code::DeadEdge).len(),
        1,
        "{:#?}",
        r.diagnostics
    );
    assert_eq!(
        with_code(&r, Code::InstantaneousCycle).len(),
        1,
        "{:#?}",
        r.diagnostics
    );
    assert_eq!(
        with_code(&r, Code::UnreachableBehaviour).len(),
        1,
        "{:#?}",
        r.diagnostics
    );
}

#[test]
fn check_far_edge_of_an_unbounded_variable_is_not_proved_dead_and_a_run_takes_it() {
    let path = "tests/check/unbounded_far_edge.ha";
    let r = analyse(path);
    assert!(
        with_code(&r, Code::DeadEdge).is_empty(),
        "{:#?}",
        r.diagnostics
    );
    assert!(with_code(&r, Code::UnreachableBehaviour).is_empty());
    // The guard cannot hold where x is sampled; a point beyond, x > 1000, decides the search.
    assert!(searches(&r, Code::DeadEdge).is_empty(), "{:#?}", r.searches);
    assert!(!r.has_open_searches(), "{:#?}", r.searches);
    // A run takes the edge at t = 1000 s: x = t (RK4 is exact here), the crossing is located to
    // event_tol = 1e-9 s; 1e-6 s leaves room for the rounding of t.
    let src = std::fs::read_to_string(crate::at(path)).unwrap();
    let model = hexa::load(&src, &[]).model.unwrap();
    let code = hexa_core::ir::compile(&model, hexa_core::ir::CompileOptions::default());
    let options = hexa::exec::Options {
        dt_s: 1.0,
        until_s: 1001.0,
        ..Default::default()
    };
    let ex = hexa::exec::Executor::new(&model, &code, &hexa::exec::NoPlant, (), options).unwrap();
    let mut sequence = hexa::exec::Sequence::new(code.initial, 0.0);
    ex.run(&mut sequence);
    assert_eq!(sequence.head().len(), 2, "{:?}", sequence.head());
    let (b, t) = sequence.head()[1];
    assert_eq!(model.behaviours[b.behaviour.index()].name, "b");
    assert!((t - 1000.0).abs() < 1e-6, "{t}");
}

#[test]
fn check_proofs_over_unbounded_variables_hold_for_every_value() {
    let r = analyse("tests/check/unbounded_dead_edge.ha");
    let dead = with_code(&r, Code::DeadEdge);
    assert_eq!(dead.len(), 1, "{:#?}", r.diagnostics);
    assert!(
        dead[0].message.contains("`a -> never`"),
        "{}",
        dead[0].message
    );
    let shadowed = with_code(&r, Code::ShadowedEdge);
    assert_eq!(shadowed.len(), 1, "{:#?}", r.diagnostics);
    assert!(shadowed[0].message.contains("`a -> late`"));
    for d in dead.iter().chain(&shadowed) {
        assert_eq!(d.standing, Some(Standing::Proved));
    }
    // `t > 100` is live (t has no upper bound), so only `never` and `late` are unreachable.
    let src = std::fs::read_to_string(crate::at("tests/check/unbounded_dead_edge.ha")).unwrap();
    let mut unreachable: Vec<(&str, Vec<String>)> = with_code(&r, Code::UnreachableBehaviour)
        .iter()
        .map(|d| {
            assert_eq!(d.standing, Some(Standing::Proved));
            // The certificate: the edges every path to it takes, each proved never to fire.
            let Some(Certificate::Cut { edges }) = &d.certificate else {
                panic!("{d:#?}")
            };
            (
                &src[d.span.start as usize..d.span.end as usize],
                edges.clone(),
            )
        })
        .collect();
    unreachable.sort();
    assert_eq!(
        unreachable,
        [
            ("late", vec!["a -> late".to_string()]),
            ("never", vec!["a -> never".to_string()])
        ]
    );
}

#[test]
fn check_cli_ends_on_huge_angles_and_unbounded_variables() {
    // `hexa check` once hung (over 150 s, no output) on the first file.
    let (code, _, err) = hexa_check(&[
        "tests/check/huge_trig.ha",
        "tests/check/unbounded_far_edge.ha",
        "tests/check/unbounded_dead_edge.ha",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("huge_trig.ha:20:20"), "{err}");
    assert!(
        !err.contains("--> tests/check/unbounded_far_edge.ha:"),
        "{err}"
    );
}

#[test]
fn check_nonfinite_initial_value_is_an_error_at_its_line_and_run_refuses() {
    for cmd in ["check", "run"] {
        let (code, _, err) = hexa(&[cmd, "tests/ui/undefined_initial.ha"]);
        assert_eq!(code, 1, "{cmd}: {err}");
        assert!(
            err.contains("error[undefined-value]: the initial value of `x` is not a finite number")
                && err.contains("tests/ui/undefined_initial.ha:7:15"),
            "{cmd}: {err}"
        );
    }
}

#[test]
fn check_tiny_budgets_end_undecided_without_panicking() {
    let options = Options {
        budget: 1,
        samples: 1,
        ..Default::default()
    };
    let r = analyse_with("automata/navigation.ha", &options);
    // With one box per proof nothing is proved dead or shadowed.
    assert!(with_code(&r, Code::DeadEdge).is_empty());
    assert!(with_code(&r, Code::ShadowedEdge).is_empty());
    // Unless the facts decide it in one box: where `x > 0` is false, x ≤ 0, so `x > 1`
    // cannot hold.
    let r = analyse_with("tests/check/shadowed_edge.ha", &options);
    let sh = with_code(&r, Code::ShadowedEdge);
    assert_eq!(sh.len(), 1);
    assert_eq!(sh[0].standing, Some(Standing::Proved));
}

#[test]
fn check_cli_explains_codes_and_writes_witness_runs() {
    let (code, text, _) = hexa_check(&["--explain", "chattering"]);
    assert_eq!(code, 0);
    assert!(text.starts_with("chattering:") && text.contains("pos -> neg"));
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("witness");
    let (code, _, err) = hexa_check(&["tests/check/sign.ha", "--witness", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("sign-chattering-1.csv")).unwrap();
    assert!(csv.starts_with("t,behaviour,edge,x"));
    assert!(csv.lines().filter(|l| l.contains("pos -> neg")).count() >= 10);
    let (_, out, _) = hexa_check(&["tests/check/thermostat_hysteresis.ha", "--explain", "zeno"]);
    assert!(out.contains("non-Zeno certificate"), "{out}");
}

#[test]
fn check_cli_explains_every_code_and_refuses_unknown_ones() {
    // `--explain exact-equality` once answered "no explanation": only analysis codes had one.
    for code in Code::ALL {
        let (status, text, err) = hexa_check(&["--explain", code.as_str()]);
        assert_eq!(status, 0, "{code}: {err}");
        assert_eq!(text.trim_end(), code.explanation(), "{code}");
    }
    let (code, _, err) = hexa_check(&["--explain", "exact-equalty"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("`exact-equalty` is not a finding code") && err.contains("exact-equality"),
        "{err}"
    );
}

#[test]
fn check_json_carries_standing_witness_and_certificate_as_fields() {
    let (code, out, err) = hexa_check(&[
        "--format",
        "json",
        "tests/check/sign.ha",
        "tests/ui/unused.ha",
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let ch = lines
        .iter()
        .find(|j| j["code"] == "chattering")
        .expect("a chattering finding");
    // The notes stay, as the human output shows them (tests/it/front.rs checks every field is
    // there).
    assert!(ch["notes"].as_array().unwrap().len() >= 3, "{ch}");
    assert_eq!(ch["standing"], "witnessed");
    assert!(ch["certificate"].is_null());
    let w = &ch["witness"][0];
    assert_eq!(w["behaviour"], "pos");
    assert_eq!(w["values"]["x"], 0.0);
    assert_eq!(w["normal_components"]["pos"], -1.0);
    assert_eq!(w["normal_components"]["neg"], 1.0);
    assert_eq!(w["run"]["kind"], "run");
    assert_eq!(w["run"]["confirmed"], true);
    assert_eq!(w["run"]["end"], "chattering");
    // A front-end finding has no standing and no witness.
    let unused = lines.iter().find(|j| j["code"] == "unused").unwrap();
    assert!(unused["standing"].is_null(), "{unused}");
    assert_eq!(unused["witness"], serde_json::json!([]));
}

#[test]
fn check_no_sliding_where_the_guard_back_is_one_comparison_its_flow_does_not_turn() {
    // At the band's lower edge x = 0.19, `c -> a` (x < 0.19, its whole guard) would have to be
    // turned true by `c`, which raises x (x' = 1): no sliding point. Both pairs are proved.
    let path = "tests/check/facts_across_jump.ha";
    let r = analyse(path);
    assert!(with_code(&r, Code::Chattering).is_empty(), "{path}");
    let s = searches(&r, Code::Chattering);
    assert_eq!(s.len(), 2, "{s:#?}");
    for pair in ["`a` ⇄ `b`", "`a` ⇄ `c`"] {
        let s = s.iter().find(|s| s.subject.starts_with(pair)).expect(pair);
        // `a`'s flow takes x out of [-1, 1] (range-broken), so a proof whose box is bounded by
        // that range stands only if the ranges hold, and carries no certificate.
        match s.standing {
            Standing::Assumed => {}
            Standing::Proved => assert!(
                matches!(&s.certificate, Some(Certificate::NoSliding { surfaces, .. }) if *surfaces >= 1),
                "{pair}: {s:#?}"
            ),
            _ => panic!("{pair}: {s:#?}"),
        }
    }
}

/// The chattering search of a file: exactly one, for the pair `a` ⇄ `b`.
fn chattering_search<'r>(r: &'r Report, path: &str, a: &str, b: &str) -> &'r Search {
    let s = searches(r, Code::Chattering);
    assert_eq!(s.len(), 1, "{path}: {s:#?}");
    assert!(
        s[0].subject.starts_with(&format!("`{a}` ⇄ `{b}`")),
        "{path}: {s:#?}"
    );
    s[0]
}

#[test]
fn check_absence_of_chattering_is_proved_with_a_certificate() {
    // Apart (the two guards never switch near one point), by the directions (both flows move
    // the comparison one way, or one not at all), by the reset (x := 0 never comes back to the
    // surface), over an unbounded variable, and at an instantaneous cycle (not a sliding).
    for (path, a, b) in [
        ("tests/check/thermostat_hysteresis.ha", "on", "off"),
        ("tests/check/timer.ha", "push", "pull"),
        ("tests/check/transversal.ha", "up", "more"),
        ("tests/check/instantaneous.ha", "a", "b"),
        ("tests/check/no_sliding_apart.ha", "up", "down"),
        ("tests/check/no_sliding_still.ha", "push", "hold"),
        ("tests/check/no_sliding_unbounded.ha", "on", "off"),
        ("automata/thermostat.ha", "on", "off"),
        // A guard that is one comparison, which the flow leaving by it does not move towards
        // true, or the other flow not towards false: a flow tangent to the surface (`spin`
        // keeps |p|, `drift` moves it out, d|p|/dt = |p| > 0).
        ("tests/check/tangent.ha", "spin", "drift"),
    ] {
        let r = analyse(path);
        assert!(with_code(&r, Code::Chattering).is_empty(), "{path}");
        let s = chattering_search(&r, path, a, b);
        assert_eq!(s.standing, Standing::Proved, "{path}: {s:#?}");
        match &s.certificate {
            Some(Certificate::NoSliding {
                behaviours,
                edges,
                surfaces,
            }) => {
                assert_eq!(behaviours, &[a.to_string(), b.to_string()], "{path}");
                assert!(
                    edges.iter().all(|e| e.starts_with(&format!("{a} -> "))),
                    "{path}: {edges:?}"
                );
                assert!(*surfaces >= 1, "{path}");
            }
            other => panic!("{path}: {other:?}"),
        }
    }
}

#[test]
fn check_chattering_proof_that_fails_says_so_and_the_search_goes_on() {
    // Sliding exists where y > 200, outside y's sampled range: inside it the proof holds,
    // over the whole line it cannot; the witness search widened beyond the sample box finds
    // it there (`check_witnesses_beyond_the_sample_box_decide_what_rested_on_it`).
    let path = "tests/check/sliding_far_away.ha";
    let r = analyse(path);
    let d = with_code(&r, Code::Chattering);
    assert_eq!(d.len(), 1, "{:#?}", r.diagnostics);
    assert!(real(witness(d[0]), "y") > 200.0, "{d:#?}");
    // Declared wide enough, the sliding at y > 200 is witnessed the same way.
    let src = std::fs::read_to_string(crate::at(path))
        .unwrap()
        .replace("var y: real = 0\n", "var y: real = 0 in [-300, 300]\n");
    let loaded = hexa::load(&src, &[]);
    let r = analysis::analyse(loaded.model.as_ref().unwrap(), &Options::default());
    let d = with_code(&r, Code::Chattering);
    assert_eq!(d.len(), 1, "{:#?}", r.diagnostics);
    let w = witness(d[0]);
    assert!(real(w, "y") > 200.0 && real(w, "x").abs() < 1e-9, "{w:?}");
    // Two tanks whose flows hold both floors with half the time in each (`x2 <= 0` and
    // `x1 <= 0` each held by α = 1/2): near the corner the run goes round in rounds of twice
    // the distance from it, neither accumulating nor shown to slide, and the corner itself is
    // an instantaneous cycle. The search stays undecided.
    let src = "automaton balanced_tanks\nvar x1: real = 1 in [0, 5]\nvar x2: real = 1 in [0, 5]\n\
        behaviour fill1 { der x1 = 1  der x2 = -1  invariant x2 >= 0 }\n\
        behaviour fill2 { der x1 = -1  der x2 = 1  invariant x1 >= 0 }\n\
        initial fill1\nfill1 -> fill2 when x2 <= 0\nfill2 -> fill1 when x1 <= 0\n";
    let loaded = hexa::load(src, &[]);
    let r = analysis::analyse(loaded.model.as_ref().unwrap(), &Options::default());
    assert!(with_code(&r, Code::Chattering).is_empty());
    let s = chattering_search(&r, "balanced_tanks", "fill1", "fill2");
    assert_eq!(s.standing, Standing::Undecided, "{s:#?}");
    assert!(s.certificate.is_none());
}

#[test]
fn check_three_behaviours_sliding_into_a_corner_are_reported_where_they_meet() {
    let r = analyse("tests/check/corner.ha");
    let ch = with_code(&r, Code::Chattering);
    let (corners, pairs): (Vec<&&Diagnostic>, Vec<&&Diagnostic>) =
        ch.iter().partition(|d| witness(d).corner.is_some());
    assert_eq!(pairs.len(), 3, "{ch:#?}");
    assert_eq!(corners.len(), 1, "{ch:#?}");
    let w = witness(corners[0]);
    // The origin, to the Gauss-Newton tolerance (1e-9 relative to coordinates up to 2).
    assert!(
        real(w, "x").abs() < 3e-9 && real(w, "y").abs() < 3e-9,
        "{w:?}"
    );
    let c = w.corner.as_ref().unwrap();
    assert_eq!(c.surfaces, ["a -> b", "b -> c"]);
    // Each flow along the unit normals of x = 0 and y = 0 (the flows' components, exactly).
    let components: Vec<(&str, Vec<f64>)> = c
        .normal_components
        .iter()
        .map(|(b, v)| (b.as_str(), v.clone()))
        .collect();
    assert_eq!(
        components,
        [
            ("a", vec![-1.0, 0.0]),
            ("b", vec![1.0, -1.0]),
            ("c", vec![1.0, 1.0])
        ]
    );
    let run = run(w);
    assert!(run.confirmed && run.end == RunEnd::Chattering, "{run:?}");
    // The overlaps the file allows are listed, each with its witness.
    let allowed = searches(&r, Code::OverlappingEdges);
    assert_eq!(
        allowed
            .iter()
            .filter(|s| s.standing == Standing::Witnessed && s.witness.is_some())
            .count(),
        2,
        "{allowed:#?}"
    );
}

#[test]
fn check_allowed_overlaps_are_listed_not_warned_about() {
    let r = analyse("tests/check/overlap_allowed.ha");
    assert!(with_code(&r, Code::OverlappingEdges).is_empty());
    let listed: Vec<(&str, f64)> = searches(&r, Code::OverlappingEdges)
        .iter()
        .map(|s| {
            assert_eq!(s.standing, Standing::Witnessed, "{s:#?}");
            let w = s.witness.as_ref().unwrap();
            (w.behaviour.as_deref().unwrap(), real(w, "x"))
        })
        .collect();
    assert_eq!(listed.len(), 2, "{listed:?}");
    // `a -> b` and `a -> c` hold together for 0 < x < 1, `b -> a` and `b -> c` for x < -2.
    assert!(
        listed[0].0 == "a" && listed[0].1 > 0.0 && listed[0].1 < 1.0,
        "{listed:?}"
    );
    assert!(listed[1].0 == "b" && listed[1].1 < -2.0, "{listed:?}");
    // Without the `allow`s, the same file is warned about.
    let src = std::fs::read_to_string(crate::at("tests/check/overlap_allowed.ha"))
        .unwrap()
        .replace("allow overlapping-edges\n", "");
    let loaded = hexa::load(&src, &[]);
    let r = analysis::analyse(loaded.model.as_ref().unwrap(), &Options::default());
    assert_eq!(with_code(&r, Code::OverlappingEdges).len(), 2);
}

#[test]
fn check_more_effort_decides_what_the_default_leaves_open() {
    let path = "tests/check/needs_budget.ha";
    let r = analyse(path);
    assert!(with_code(&r, Code::DeadEdge).is_empty());
    let open: Vec<&Search> = r
        .searches
        .iter()
        .filter(|s| !s.standing.is_decided())
        .collect();
    assert_eq!(open.len(), 1, "{open:#?}");
    assert_eq!(
        (open[0].code, open[0].standing),
        (Code::DeadEdge, Standing::Undecided)
    );
    assert!(r.has_open_searches());
    // 16000 boxes prove it.
    let more = analyse_with(
        path,
        &Options {
            budget: 16000,
            ..Default::default()
        },
    );
    let dead = with_code(&more, Code::DeadEdge);
    assert_eq!(dead.len(), 1);
    assert_eq!(dead[0].standing, Some(Standing::Proved));
    assert_eq!(with_code(&more, Code::UnreachableBehaviour).len(), 1);
    assert!(!more.has_open_searches(), "{:#?}", more.searches);
    // So does a time budget, in rounds of 1000, 4000 and 16000 boxes; then nothing is open and
    // the rounds stop. (600 s is far more than the three rounds take on any machine.)
    let timed = analyse_with(
        path,
        &Options {
            time_budget: Some(std::time::Duration::from_secs(600)),
            ..Default::default()
        },
    );
    assert_eq!(
        (
            timed.effort.budget,
            timed.effort.round,
            timed.effort.rounds,
            timed.effort.cut_short
        ),
        (16000, 3, 3, false)
    );
    assert_eq!(timed.diagnostics, more.diagnostics);
}

/// `hexa check` with `args`, by the tests' one runner.
fn hexa_check(args: &[&str]) -> Ran {
    hexa(&[&["check"], args].concat())
}

/// An automaton one of whose searches rests on the sampled ranges: `a -> b` holds only for x
/// in (2499, 2500], beyond x's sample box [-100, 100], next to where its `sqrt` traps (x >
/// 2500), a band too thin for the witness search widened beyond the box within the default
/// budget; the proof over every finite x fails, since the band is there. Written into `dir`.
fn rests_on_the_sample_box(dir: &std::path::Path) -> String {
    let path = dir.join("thin_far_band.ha");
    std::fs::write(
        &path,
        "automaton thin_far_band\n\nvar x: real = 0\n\nbehaviour a { der x = 1 }\nbehaviour b { der x = 0 }\n\ninitial a\n\na -> b when sqrt(2500 - x) < 1\n",
    )
    .unwrap();
    path.display().to_string()
}

#[test]
fn check_cli_ends_each_file_with_its_account() {
    let dir = tempfile::tempdir().unwrap();
    let far = rests_on_the_sample_box(dir.path());
    let (code, _, err) = hexa_check(&[
        "tests/check/needs_budget.ha",
        "tests/check/timer.ha",
        &far,
        "tests/ui/cycle.ha",
    ]);
    assert_eq!(code, 2, "{err}");
    let accounts: Vec<&str> = err
        .lines()
        .filter(|l| l.contains(".ha: ") && l.contains(" errors, ") || l.contains(" error, "))
        .collect();
    assert_eq!(
        accounts,
        [
            "tests/check/needs_budget.ha: 0 errors, 0 warnings; 1 search not decided within the budget (dead-edge 1): `hexa check --explain CODE tests/check/needs_budget.ha` lists them",
            "tests/check/timer.ha: 0 errors, 0 warnings; every search decided",
            &format!("{far}: 0 errors, 1 warning; 1 rests on the sampled ranges (dead-edge 1): `hexa check --explain CODE {far}` lists them"),
            "tests/ui/cycle.ha: 3 errors, 0 warnings; not analysed: the file has errors",
        ],
        "{err}"
    );
    let (_, _, err) = hexa_check(&["tests/check/needs_budget.ha", "--no-analysis"]);
    assert_eq!(
        err.trim_end(),
        "tests/check/needs_budget.ha: 0 errors, 0 warnings; not analysed (`--no-analysis`)"
    );
    // Under a time budget the account says which budget the result is that of.
    let (code, _, err) = hexa_check(&["tests/check/needs_budget.ha", "--time-budget", "600s"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("every search decided (within the time budget of 600 s: the result of `--budget 16000`, round 3 of 3)"),
        "{err}"
    );
}

#[test]
fn check_cli_deny_undecided_makes_open_searches_errors() {
    let (code, _, err) = hexa_check(&["tests/check/needs_budget.ha", "--deny", "undecided"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("error[dead-edge]: the guard of `a -> b` cannot hold in `a` [not decided within the budget]")
            && err.contains("--> tests/check/needs_budget.ha:21:13")
            && err.contains("`--deny undecided` makes a search that is not decided an error"),
        "{err}"
    );
    // More effort decides it; the warnings alone do not fail without `--deny warnings`.
    let args = [
        "tests/check/needs_budget.ha",
        "--budget",
        "16000",
        "--deny",
        "undecided",
    ];
    assert_eq!(hexa_check(&args).0, 0);
    let args = [&args[..], &["--deny", "warnings"]].concat();
    assert_eq!(hexa_check(&args).0, 1);
    // What rests on the sampled ranges is no proof: it counts as undecided.
    let dir = tempfile::tempdir().unwrap();
    let far = rests_on_the_sample_box(dir.path());
    let (code, _, err) = hexa_check(&[&far, "--deny", "undecided"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("error[dead-edge]") && err.contains("rests on the sampled ranges"),
        "{err}"
    );
    // A file where every search is decided passes.
    assert_eq!(
        hexa_check(&["tests/check/timer.ha", "--deny", "undecided"]).0,
        0
    );
}

#[test]
fn check_cli_json_carries_open_searches_as_their_own_kind() {
    let dir = tempfile::tempdir().unwrap();
    let far = rests_on_the_sample_box(dir.path());
    let (code, out, _) = hexa_check(&["--format", "json", "tests/check/needs_budget.ha", &far]);
    assert_eq!(code, 0);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(lines
        .iter()
        .all(|j| j["kind"] == "search" || j["kind"] == "finding"));
    let open: Vec<&serde_json::Value> = lines.iter().filter(|j| j["kind"] == "search").collect();
    assert_eq!(open.len(), 1 + 1, "{open:#?}");
    let s = open[0];
    assert_eq!(s["file"], "tests/check/needs_budget.ha");
    assert_eq!(
        (s["code"].as_str(), s["standing"].as_str()),
        (Some("dead-edge"), Some("undecided-within-budget"))
    );
    assert_eq!(
        (s["line"].as_u64(), s["column"].as_u64()),
        (Some(21), Some(13))
    );
    assert_eq!(s["subject"], "the guard of `a -> b` cannot hold in `a`");
    assert!(s["witness"].is_null() && s["certificate"].is_null());
    let dead = open[1];
    assert_eq!(dead["code"], "dead-edge");
    assert_eq!(dead["standing"], "rests-on-sampled-ranges");
    assert_eq!(
        dead["sampled"],
        serde_json::json!([{"name": "x", "lo": -100.0, "hi": 100.0}])
    );
}

#[test]
fn check_cli_time_budget_takes_seconds_or_milliseconds() {
    for bad in ["0s", "-1s", "2x", "1e9s", "nan", "ms"] {
        let (code, _, err) = hexa_check(&["tests/check/timer.ha", "--time-budget", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(
            err.contains("--time-budget") && err.contains("`2s` or `500ms`"),
            "{bad}: {err}"
        );
    }
    // A budget too short for the first round ends it all the same, and the account says so.
    let (code, _, err) = hexa_check(&["automata/navigation.ha", "--time-budget", "1ms"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("time budget of 0.001 s"), "{err}");
    // Milliseconds are read too; the budget is generous so that no load can cut round 1 short.
    let (code, _, err) = hexa_check(&["tests/check/timer.ha", "--time-budget", "600000ms"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("every search decided (within the time budget of 600 s: the result of `--budget 1000`, round 1 of 1)"), "{err}");
}

pub(crate) mod fuzz {
    //! Random small automata, from a grammar of flows, guards and resets (`automaton`) and from
    //! the fuzz targets' grammar (`random_automaton`): the analysis ends, within its budget,
    //! without a panic.
    use super::*;
    use crate::random_automaton::{self, Kind};
    use proptest::prelude::*;

    fn real_expr() -> impl Strategy<Value = String> {
        let leaf = prop_oneof![
            Just("x".to_string()),
            Just("y".to_string()),
            Just("1".to_string()),
            Just("0.5".to_string()),
            Just("dwell".to_string()),
            // Huge arguments for the trigonometry (these once hung the interval sine).
            Just("1e20".to_string()),
        ];
        leaf.prop_recursive(3, 12, 2, |inner| {
            prop_oneof![
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} + {b})")),
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} - {b})")),
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} * {b})")),
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} / {b})")),
                inner.clone().prop_map(|a| format!("ln({a})")),
                inner.clone().prop_map(|a| format!("sqrt({a})")),
                inner.clone().prop_map(|a| format!("sign({a})")),
                inner.clone().prop_map(|a| format!("sin({a})")),
                inner.clone().prop_map(|a| format!("cos({a})")),
                inner.prop_map(|a| format!("exp({a})")),
            ]
        })
    }

    fn guard() -> impl Strategy<Value = String> {
        let cmp = prop_oneof![
            (real_expr(), real_expr()).prop_map(|(a, b)| format!("{a} < {b}")),
            (real_expr(), real_expr()).prop_map(|(a, b)| format!("{a} >= {b}")),
            (real_expr(), real_expr()).prop_map(|(a, b)| format!("{a} == {b} within 0.1")),
            Just("norm(goal - p) < 0.5".to_string()),
        ];
        cmp.prop_recursive(2, 4, 2, |inner| {
            prop_oneof![
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("{a} and {b}")),
                (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("{a} or {b}")),
                inner.prop_map(|a| format!("not ({a})")),
            ]
        })
    }

    pub(crate) fn automaton() -> impl Strategy<Value = String> {
        let behaviour = (real_expr(), real_expr(), proptest::bool::ANY, 0usize..5);
        let edge = (
            0usize..4,
            0usize..4,
            guard(),
            proptest::option::of(real_expr()),
            proptest::bool::ANY,
        );
        (
            proptest::collection::vec(behaviour, 1..4),
            proptest::collection::vec(edge, 0..6),
            proptest::bool::ANY,
        )
            .prop_map(|(bs, es, ranged)| {
                let n = bs.len();
                let mut s = String::from("automaton fuzz\n");
                s.push_str(
                    "input p: vec2 from robot.reference\ninput goal: vec2 from scenario.goal\n",
                );
                s.push_str("output velocity: vec2 to robot.reference_velocity = [0, 0]\n");
                let r = if ranged { " in [-3, 3]" } else { "" };
                s.push_str(&format!("var x: real = 0{r}\nvar y: real = 1{r}\n"));
                let vels = [
                    "goal - p",
                    "rotate(goal - p, 1)",
                    "unit(goal - p)",
                    "[x, y]",
                    "rotate(goal - p, max(x, 1e300))",
                ];
                for (i, (fx, fy, inv, v)) in bs.iter().enumerate() {
                    s.push_str(&format!(
                        "behaviour b{i} {{ der x = {fx}\n der y = {fy}\n velocity = {}\n{} }}\n",
                        vels[*v],
                        if *inv { "invariant x <= 2" } else { "" }
                    ));
                }
                s.push_str("initial b0\n");
                for (a, b, g, reset, any) in es {
                    let src = if any {
                        "any".to_string()
                    } else {
                        format!("b{}", a % n)
                    };
                    let tgt = b % n;
                    if any && n == 1 {
                        continue;
                    }
                    let reset = reset.map_or(String::new(), |e| format!(" do x := {e}"));
                    s.push_str(&format!("{src} -> b{tgt} when {g}{reset}\n"));
                }
                s
            })
    }

    /// Automata of the shared grammar (`random_automaton`, also the fuzz targets'): closed and
    /// robot ones, with every item, every built-in function and extreme literals.
    pub(crate) fn random_automaton() -> impl Strategy<Value = String> {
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
        let strategies = [automaton().boxed(), random_automaton().boxed()];
        for strategy in strategies {
            let ok = (0..40)
                .filter(|_| {
                    let src = strategy.new_tree(&mut runner).unwrap().current();
                    let l = hexa::load(&src, &[]);
                    l.model.is_some() && !l.has_errors()
                })
                .count();
            assert!(ok >= 20, "only {ok} of 40 generated automata load");
        }
    }

    /// Two behaviours on one real, with constant flows and one comparison each way: the source
    /// for a start value and behaviour, and the starts to run from.
    fn pair_automaton() -> impl Strategy<Value = (String, Vec<f64>)> {
        let rate = prop_oneof![Just(-1.0), Just(-0.5), Just(0.0), Just(0.5), Just(1.0)];
        let op = prop_oneof![Just("<"), Just("<="), Just(">"), Just(">=")];
        let at = prop_oneof![Just(-1.0), Just(0.0), Just(1.0)];
        (
            (rate.clone(), rate),
            (op.clone(), at.clone()),
            (op, at),
            proptest::collection::vec(-4.0f64..4.0, 4),
        )
            .prop_map(|((ka, kb), (o1, c1), (o2, c2), starts)| {
                let src = format!(
                    "automaton pair\nvar x: real = X0 in [-5, 5]\n\
                     behaviour a {{ der x = {ka} }}\nbehaviour b {{ der x = {kb} }}\ninitial START\n\
                     a -> b when x {o1} {c1}\nb -> a when x {o2} {c2}\n"
                );
                (src, starts)
            })
    }

    #[test]
    fn check_fuzz_pairs_are_often_proved_free_of_sliding_and_sometimes_chatter() {
        use proptest::strategy::ValueTree;
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        let strategy = pair_automaton();
        let (mut proved, mut chatter) = (0, 0);
        for _ in 0..48 {
            let (template, _) = strategy.new_tree(&mut runner).unwrap().current();
            let src = template.replace("X0", "0").replace("START", "a");
            let model = hexa::load(&src, &[]).model.unwrap();
            let options = Options {
                confirm: false,
                ..Default::default()
            };
            let r = analysis::analyse(&model, &options);
            proved += usize::from(
                r.searches
                    .iter()
                    .any(|s| s.code == Code::Chattering && s.standing == Standing::Proved),
            );
            chatter += usize::from(!with_code(&r, Code::Chattering).is_empty());
        }
        assert!(
            proved >= 10 && chatter >= 1,
            "proved {proved}, chatter {chatter} of 48"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
        /// Where the analysis proves `a` ⇄ `b` free of sliding, no run chatters: the executor,
        /// started at points of either behaviour, never stops on its chattering detector.
        #[test]
        fn check_proved_absence_of_chattering_holds_in_runs((template, starts) in pair_automaton()) {
            let at = |x0: f64, start: &str| {
                template.replace("X0", &format!("{x0}")).replace("START", start)
            };
            let src = at(0.0, "a");
            let loaded = hexa::load(&src, &[]);
            let model = loaded.model.as_ref().unwrap();
            let options = Options { confirm: false, ..Default::default() };
            let r = analysis::analyse(model, &options);
            let proved = r
                .searches
                .iter()
                .any(|s| s.code == Code::Chattering && s.standing == Standing::Proved);
            if proved {
                prop_assert!(with_code(&r, Code::Chattering).is_empty());
                for (k, x0) in starts.iter().enumerate() {
                    let src = at(*x0, ["a", "b"][k % 2]);
                    let m = hexa::load(&src, &[]).model.unwrap();
                    let code = hexa_core::ir::compile(&m, hexa_core::ir::CompileOptions::default());
                    let run = hexa::exec::Options { dt_s: 0.01, until_s: 10.0, ..Default::default() };
                    let ex = hexa::exec::Executor::new(&m, &code, &hexa::exec::NoPlant, (), run).unwrap();
                    let summary = ex.run(&mut hexa::exec::Discard);
                    prop_assert!(
                        !matches!(summary.end, hexa::exec::End::Chattering(_)),
                        "{src}: {:?}", summary.end
                    );
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
        #[test]
        fn check_analysis_ends_without_panic_on_random_automata(
            src in prop_oneof![automaton(), random_automaton()]
        ) {
            let loaded = hexa::load(&src, &[]);
            if let (Some(m), false) = (&loaded.model, loaded.has_errors()) {
                let r = analysis::analyse(m, &crate::fuzz_harness::check_options());
                for d in &r.diagnostics {
                    prop_assert!(d.code.is_analysis());
                }
            }
        }
    }
}

#[test]
fn check_repair_finds_a_witness_on_a_thin_set() {
    // The overlap of a 0.2 mm band about a circle with a quadrant, 5 km out: a witness by
    // repair, which the exact machine confirms (tolerance: the band's own, 1e-4 m).
    let path = "tests/check/thin_overlap.ha";
    let r = analyse(path);
    let found = with_code(&r, Code::OverlappingEdges);
    assert_eq!(found.len(), 1, "{:#?}", r.diagnostics);
    let w = witness(found[0]);
    let (p, q) = (vec2(w, "p"), vec2(w, "q"));
    let d = [p[0] - q[0], p[1] - q[1]];
    assert!((d[0].hypot(d[1]) - 0.2).abs() <= 1e-4, "{w:#?}");
    assert!(d[0] > 0.1 && d[1] > 0.1 && p[0] > 5000.0, "{w:#?}");
    assert!(
        r.searches
            .iter()
            .all(|s| s.standing == Standing::Proved || s.standing == Standing::Witnessed),
        "{:#?}",
        r.searches
    );
}

#[test]
fn check_the_baselines_decide_every_search() {
    // Bug0 and the wall follower have their chattering proved absent (under the facts of the
    // hit surface, the leave guard's band cannot hold) and their cycle non-Zeno (a hysteresis
    // gap the leave guard needs to cross), in coordinates relative to the reference point.
    let (code, _, err) = hexa_check(&[
        "automata/bug0.ha",
        "automata/wall_follower.ha",
        "automata/potential_field.ha",
        "automata/thermostat.ha",
        "--deny",
        "warnings",
        "--deny",
        "undecided",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(err.matches("every search decided").count(), 4, "{err}");
    for path in ["automata/bug0.ha", "automata/wall_follower.ha"] {
        let r = analyse(path);
        let chattering = searches(&r, Code::Chattering);
        assert!(!chattering.is_empty(), "{path}");
        for s in chattering.iter().chain(&searches(&r, Code::Zeno)) {
            assert_eq!(s.standing, Standing::Proved, "{path}: {s:#?}");
            assert!(s.certificate.is_some(), "{path}: {s:#?}");
        }
    }
}

#[test]
fn check_parallel_edges_are_named_apart() {
    let r = analyse("tests/check/parallel_edges.ha");
    let shadowed = with_code(&r, Code::ShadowedEdge);
    assert_eq!(shadowed.len(), 1, "{:#?}", r.diagnostics);
    assert!(
        shadowed[0].message.contains("`a -> b (2nd)` never fires")
            && shadowed[0].message.contains("(`a -> b (1st)`)"),
        "{:#?}",
        shadowed[0]
    );
    assert_eq!(shadowed[0].standing, Some(Standing::Proved));
    // An automaton with one edge between two behaviours keeps the plain name.
    let r = analyse("tests/check/shadowed_edge.ha");
    let shadowed = with_code(&r, Code::ShadowedEdge);
    assert_eq!(shadowed.len(), 1, "{:#?}", r.diagnostics);
    assert!(
        shadowed[0].message.contains("`a -> late` never fires")
            && shadowed[0].message.contains("(`a -> b`)"),
        "{:#?}",
        shadowed[0]
    );
}

#[test]
fn check_a_rate_that_resets_grow_gives_no_certificate_and_its_zeno_is_witnessed() {
    // Closed forms in each file's comment: t* = 1.5 s, 16 s, 4/3 s. Tolerance: the detector's
    // estimate from a geometric series over rounds, 1 %.
    for (name, t_star) in [
        ("grow_rate", 1.5),
        ("grow_heating", 16.0),
        ("grow_clock", 4.0 / 3.0),
    ] {
        let r = analyse(&format!("tests/check/{name}.ha"));
        let zeno = with_code(&r, Code::Zeno);
        assert_eq!(zeno.len(), 1, "{name}: {:#?}", r.diagnostics);
        assert_eq!(zeno[0].standing, Some(Standing::Witnessed));
        let acc = witness(zeno[0]).accumulation.expect("accumulation");
        assert!(
            (acc.t_s - t_star).abs() < 0.01 * t_star,
            "{name}: {} s against {t_star} s",
            acc.t_s
        );
        assert!(
            !r.searches
                .iter()
                .any(|s| matches!(s.certificate, Some(Certificate::NonZeno { .. }))),
            "{name}: {:#?}",
            r.searches
        );
    }
}

#[test]
fn check_a_range_the_file_breaks_is_a_finding_and_no_proof_rests_on_it() {
    for name in [
        "range_reset_const",
        "range_climb",
        "range_flow_out",
        "range_trap_entry",
    ] {
        let path = format!("tests/check/{name}.ha");
        let r = analyse(&path);
        let broken = with_code(&r, Code::RangeBroken);
        assert!(!broken.is_empty(), "{name}");
        for d in &broken {
            assert_eq!(d.standing, Some(Standing::Witnessed), "{name}: {d:#?}");
        }
        // The edge the run takes is not dead, nor said to be dead on the ranges: its guard
        // holds at a witness outside the broken range.
        assert!(
            with_code(&r, Code::DeadEdge).is_empty(),
            "{name}: {:#?}",
            r.diagnostics
        );
        let open = (r.searches.iter())
            .filter(|s| matches!(s.standing, Standing::Assumed | Standing::Sampled))
            .collect::<Vec<_>>();
        assert!(open.is_empty(), "{name}: {open:#?}");
        // The run takes the edge into `c` and ends there.
        let (code, out, err) = hexa(&["run", &crate::at(&path).display().to_string()]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains("at rest in `c`"), "{name}: {out}");
        // Every search is decided: none rests on the broken ranges.
        let (code, _, err) = hexa_check(&[&path, "--deny", "undecided"]);
        assert_eq!(code, 0, "{err}");
        assert!(err.contains("every search decided"), "{err}");
    }
    // A range the file keeps: proved kept, and the proofs on it stand.
    let r = analyse("tests/check/range_kept.ha");
    let kept = searches(&r, Code::RangeBroken);
    assert_eq!(kept.len(), 2, "{kept:#?}");
    assert!(kept.iter().all(|s| s.standing == Standing::Proved));
    let dead = with_code(&r, Code::DeadEdge);
    assert_eq!(dead.len(), 1);
    assert_eq!(dead[0].standing, Some(Standing::Proved));
}

/// Whether a line of `hexa check`'s stderr is a file's account line.
fn is_account(line: &str) -> bool {
    line.split_once(".ha: ")
        .is_some_and(|(_, r)| r.starts_with(|c: char| c.is_ascii_digit()) && r.contains(" warning"))
}

/// docs/checker.md's table of the searches left open over `automata/`, `examples/findings/` and
/// `tests/check/`, by code, from the account lines of one `hexa check` over them.
fn open_searches_table(err: &str) -> String {
    use std::collections::BTreeMap;
    // code → ([not decided, sampled, proved only if the ranges hold], file stem → count)
    let mut by: BTreeMap<String, ([usize; 3], BTreeMap<String, usize>)> = BTreeMap::new();
    for line in err.lines().filter(|l| is_account(l)) {
        let Some((path, rest)) = line.split_once(".ha: ") else {
            continue;
        };
        let Some((_, account)) = rest.split_once("; ") else {
            continue;
        };
        let stem = path.rsplit('/').next().unwrap_or(path).to_string();
        let account = account.split(": `hexa check").next().unwrap_or(account);
        for part in account.split("), ") {
            let column = if part.contains("sampled ranges") {
                1
            } else if part.contains("only if the declared ranges hold") {
                2
            } else {
                0
            };
            let Some((_, counts)) = part.split_once(" (") else {
                continue;
            };
            for c in counts.trim_end_matches(')').split(", ") {
                let (code, n) = c.rsplit_once(' ').expect("`code count`");
                let n: usize = n.parse().expect("a count");
                let e = by.entry(code.to_string()).or_default();
                e.0[column] += n;
                *e.1.entry(stem.clone()).or_default() += n;
            }
        }
    }
    let mut out = String::from(
        "| code | not decided within the budget | rest on the sampled ranges | proved only if the declared ranges hold | in |\n\
         |------|------:|------:|------:|----|\n",
    );
    let mut total = [0; 3];
    for (code, (counts, files)) in &by {
        let files: Vec<String> = files
            .iter()
            .map(|(f, n)| {
                if *n > 1 {
                    format!("{f} ({n})")
                } else {
                    f.clone()
                }
            })
            .collect();
        let [undecided, sampled, assumed] = *counts;
        out.push_str(&format!(
            "| `{code}` | {undecided} | {sampled} | {assumed} | {} |\n",
            files.join(", ")
        ));
        for (t, c) in total.iter_mut().zip(counts) {
            *t += c;
        }
    }
    out.push_str(&format!(
        "| all | {} | {} | {} | |\n",
        total[0], total[1], total[2]
    ));
    out
}

#[test]
fn check_readme_counts_the_open_searches() {
    let mut files: Vec<String> = Vec::new();
    for dir in ["automata", "examples/findings", "tests/check"] {
        let mut here: Vec<String> = std::fs::read_dir(crate::at(dir))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".ha"))
            .map(|n| format!("{dir}/{n}"))
            .collect();
        here.sort();
        files.extend(here);
    }
    let args: Vec<&str> = files.iter().map(String::as_str).collect();
    let (_, _, err) = hexa_check(&args);
    assert_eq!(
        err.lines().filter(|l| is_account(l)).count(),
        files.len(),
        "one account line per file: {err}"
    );
    let table = open_searches_table(&err);
    let path = crate::at("docs/checker.md");
    let readme = std::fs::read_to_string(&path).unwrap();
    let (begin, end) = ("<!-- open-searches -->\n", "<!-- /open-searches -->");
    let a = readme
        .find(begin)
        .expect("docs/checker.md's open-searches block")
        + begin.len();
    let b = a + readme[a..].find(end).expect("its end");
    if std::env::var_os("HEXA_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, format!("{}{table}{}", &readme[..a], &readme[b..])).unwrap();
        return;
    }
    assert_eq!(
        readme[a..b],
        table,
        "docs/checker.md's table of open searches (HEXA_BLESS=1 rewrites it)"
    );
}

/// The cycles whose rounds only a stretch of more than two edges proves to take time.
const STRETCHES: &[&str] = &[
    "stretch_clock",
    "stretch_away",
    "stretch_four",
    "stretch_back",
    "stretch_sign",
    "stretch_two_resets",
    "stretch_late",
    "lag",
    "squash_ball",
];

#[test]
fn check_stretches_of_a_round_prove_it_takes_time() {
    // No two consecutive guards exclude each other in these cycles; a longer stretch of the
    // round does (a reset that a guard two or three edges on excludes, or the first guard once
    // more): the certificate names the edges fired between.
    for name in STRETCHES {
        let r = analyse(&format!("tests/check/{name}.ha"));
        let found = searches(&r, Code::InstantaneousCycle);
        assert_eq!(found.len(), 1, "{name}: {found:#?}");
        assert_eq!(found[0].standing, Standing::Proved, "{name}: {found:#?}");
        let Some(Certificate::CycleTakesTime {
            cycle,
            first,
            between,
            next,
        }) = &found[0].certificate
        else {
            panic!("{name}: {found:#?}")
        };
        assert!(!between.is_empty(), "{name}: {found:#?}");
        // At most the whole round between the first edge and the last (back to the first).
        let edges = cycle.len() - 1;
        assert!(between.len() < edges, "{name}: {between:?}");
        assert!(!first.is_empty() && !next.is_empty(), "{name}");
        // Every other search decided (lag and the ball break declared ranges: those stand
        // as witnessed `range-broken` findings or open range searches, not counted here).
        let open: Vec<&Search> = r
            .searches
            .iter()
            .filter(|s| !s.standing.is_decided() && s.code != Code::RangeBroken)
            .collect();
        assert!(open.is_empty(), "{name}: {open:#?}");
    }
    // The round back to its first guard: `a -> b` needs v < -1 and sets v := 0.
    let r = analyse("tests/check/stretch_back.ha");
    let s = searches(&r, Code::InstantaneousCycle);
    assert!(
        matches!(&s[0].certificate, Some(Certificate::CycleTakesTime { first, between, next, .. })
            if first == "a -> b" && next == "a -> b" && between == &["b -> c", "c -> a"]),
        "{s:#?}"
    );
    // A stretch from the middle of the round: `c -> d` sets q := 7, `a -> b` needs q < 6.
    let r = analyse("tests/check/stretch_late.ha");
    let s = searches(&r, Code::InstantaneousCycle);
    assert!(
        matches!(&s[0].certificate, Some(Certificate::CycleTakesTime { first, between, next, .. })
            if first == "c -> d" && next == "a -> b" && between == &["d -> a"]),
        "{s:#?}"
    );
    // The non-Zeno certificates, each a clock: (variable, reset value, least round in s).
    for (name, var, k, round) in [
        ("stretch_clock", "c", 0.0, 2.0),
        ("stretch_away", "z", 5.0, 1.0),
        ("stretch_four", "m", -3.0, 3.0),
        ("stretch_back", "v", 0.0, 1.0),
        ("stretch_two_resets", "w", 0.0, 1.0),
        ("stretch_late", "q", 7.0, 1.0),
    ] {
        let (v, value, travel, rate, t) = clock_certificate(&format!("tests/check/{name}.ha"));
        assert_eq!((v.as_str(), value, rate), (var, k, 1.0), "{name}");
        // The bisection stops within 2⁻²⁰ of the room it searched (60 s at rate 1).
        assert!(
            (travel - round).abs() < 1e-3 && t <= round,
            "{name}: {travel} {t}"
        );
    }
}

/// Every search of `tests/check/{name}.ha` decided, the report returned.
fn decided(name: &str) -> Report {
    let r = analyse(&format!("tests/check/{name}.ha"));
    let open: Vec<&Search> = r
        .searches
        .iter()
        .filter(|s| !s.standing.is_decided())
        .collect();
    assert!(open.is_empty(), "{name}: {open:#?}");
    r
}

#[test]
fn check_witnesses_beyond_the_sample_box_decide_what_rested_on_it() {
    // Live edges whose guards hold only beyond the sample boxes ([-100, 100] per real,
    // [-10, 10] per position axis, t and dwell up to the horizon, 60 s): no dead edge and no
    // unreachable behaviour, where the search once rested on the sampled ranges.
    for name in [
        "far_live_edge",
        "far_negative",
        "far_both",
        "far_chain",
        "far_timer",
        "far_dwell",
        "far_vec2",
        "unbounded_far_edge",
    ] {
        let r = decided(name);
        for code in [Code::DeadEdge, Code::UnreachableBehaviour] {
            assert!(
                with_code(&r, code).is_empty(),
                "{name}: {:#?}",
                r.diagnostics
            );
        }
    }
    // Findings whose witnesses lie out there, each checked with the exact machine.
    let r = decided("far_undefined");
    let d = with_code(&r, Code::UndefinedValue);
    assert_eq!(d.len(), 1, "{:#?}", r.diagnostics);
    assert!(real(witness(d[0]), "x") > 2500.0, "{d:#?}");
    let r = decided("far_overflow");
    let d = with_code(&r, Code::UndefinedValue);
    assert_eq!(d.len(), 1, "{:#?}", r.diagnostics);
    // 1e300 · v overflows where |v| > f64::MAX / 1e300.
    assert!(real(witness(d[0]), "v").abs() > f64::MAX / 1e300, "{d:#?}");
    let r = decided("far_vec2");
    let d = with_code(&r, Code::UndefinedValue);
    assert_eq!(d.len(), 1, "{:#?}", r.diagnostics);
    let p = vec2(witness(d[0]), "p");
    assert!(p[0].hypot(p[1]).is_infinite(), "{p:?}");
    let r = decided("far_overlap");
    let d = with_code(&r, Code::OverlappingEdges);
    assert_eq!(d.len(), 1, "{:#?}", r.diagnostics);
    assert!(d[0].witnesses.iter().all(|w| {
        let x = real(w, "x");
        x > 200.0 && x < 300.0
    }));
    let r = decided("far_shadowed");
    let d = with_code(&r, Code::OverlappingEdges);
    assert_eq!(d.len(), 1, "{:#?}", r.diagnostics);
    assert!(d[0]
        .witnesses
        .iter()
        .all(|w| real(w, "x") > 800.0 && real(w, "y") < 0.0));
    // Sliding only where z < -500, confirmed by a run from the witness.
    for (name, var, beyond) in [
        ("far_sliding", "z", -500.0f64),
        ("sliding_far_away", "y", 200.0),
    ] {
        let r = decided(name);
        let d = with_code(&r, Code::Chattering);
        assert_eq!(d.len(), 1, "{name}: {:#?}", r.diagnostics);
        let w = witness(d[0]);
        let v = real(w, var);
        assert!(
            v.abs() > beyond.abs() && v.signum() == beyond.signum(),
            "{name}: {w:?}"
        );
        assert!(real(w, "x").abs() < 1e-9, "{name}: {w:?}");
        assert!(run(w).confirmed, "{name}: {w:?}");
    }
    // An instantaneous cycle where x > 1000, confirmed by a run from the witness.
    let r = decided("far_instant");
    let d = with_code(&r, Code::InstantaneousCycle);
    assert_eq!(d.len(), 1, "{:#?}", r.diagnostics);
    let w = witness(d[0]);
    assert!(real(w, "x") > 1000.0 && run(w).confirmed, "{w:?}");
    // The growing rates: each reset overflows far out, a point the run's Zeno approaches.
    for (name, var) in [
        ("grow_rate", "v"),
        ("grow_heating", "r"),
        ("grow_clock", "w"),
    ] {
        let r = decided(name);
        let d = with_code(&r, Code::UndefinedValue);
        assert!(!d.is_empty(), "{name}: {:#?}", r.diagnostics);
        for d in d {
            assert!(real(witness(d), var).abs() > 1e300, "{name}: {d:#?}");
        }
    }
}

#[test]
fn check_a_range_broken_through_a_broken_one_is_witnessed_outside_its_sample_box() {
    // A reset that reads a variable whose range the file breaks: that range is no assumption,
    // so the witness may lie outside it, beyond the sample box. (file, the read variable and
    // the side of its range the witness must be past: a reset needing x ≥ 2 to set y := x > 1;
    // `mark := x` above 10; `u := -v` above 10.)
    for (name, read, past) in [
        ("range_trap_entry", "x", 2.0),
        ("apart_after_reset", "x", 10.0),
        ("squash_ball", "v", -10.0),
    ] {
        let r = analyse(&format!("tests/check/{name}.ha"));
        let broken = with_code(&r, Code::RangeBroken);
        assert!(
            broken.iter().any(|d| {
                let x = real(witness(d), read);
                d.standing == Some(Standing::Witnessed)
                    && if past > 0.0 { x >= past } else { x < past }
            }),
            "{name}: {broken:#?}"
        );
        let open = searches(&r, Code::RangeBroken);
        assert!(
            open.iter().all(|s| s.standing != Standing::Undecided),
            "{name}: {open:#?}"
        );
    }
}

#[test]
fn check_a_hysteresis_gap_a_short_circuit_skips_at_entry_still_bounds_the_round() {
    // `down -> up when y > 0 and x > 0.5`, entered where x < -0.5 and y < 0: the short circuit
    // does not reach x > 0.5 at entry, but x must still cross the band from -0.5 to 0.5 at
    // rate 1 (der x = 1 in `down`): every round takes 1 s at least (closed form: 1 s exactly).
    let r = analyse("tests/check/no_sliding_apart.ha");
    let zeno = searches(&r, Code::Zeno);
    assert_eq!(zeno.len(), 1, "{zeno:#?}");
    assert_eq!(zeno[0].standing, Standing::Proved, "{zeno:#?}");
    assert!(
        matches!(
            &zeno[0].certificate,
            Some(Certificate::NonZeno { dwell: DwellBound::Hysteresis { .. }, min_round_s, .. })
                if (0.999..=1.0).contains(min_round_s)
        ),
        "{zeno:#?}"
    );
}

#[test]
fn check_the_cycles_through_a_chattering_corner_are_its_chattering() {
    // corner.ha: a, b and c chatter pairwise into the corner x = y = 0 (witnessed, confirmed
    // by runs). The rounds a -> b -> c -> a and a -> c -> b -> a take only edges of those
    // pairs: they are the corner's chattering, neither a Zeno finding nor an open search.
    let r = analyse("tests/check/corner.ha");
    let corner = with_code(&r, Code::Chattering)
        .into_iter()
        .filter(|d| witness(d).corner.is_some())
        .count();
    assert_eq!(corner, 1, "{:#?}", r.diagnostics);
    assert!(with_code(&r, Code::Zeno).is_empty(), "{:#?}", r.diagnostics);
    let zeno = searches(&r, Code::Zeno);
    assert!(
        zeno.iter().all(|s| s.standing == Standing::Proved),
        "{zeno:#?}"
    );
}

/// Each edge finding (`dead-edge`, `shadowed-edge`, `overlapping-edges`,
/// `unreachable-behaviour`) of `r` on `src`, and each of their open searches: the code, the
/// line and column it points at (1-based), the standing, and for a finding the edges it names
/// besides its own (its secondary labels, as line numbers).
fn edge_findings(src: &str, r: &Report) -> Vec<(Code, usize, usize, Standing, Vec<usize>)> {
    let at = |offset: u32| {
        let before = &src[..offset as usize];
        let line = before.matches('\n').count() + 1;
        (
            line,
            before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1,
        )
    };
    let codes = [
        Code::DeadEdge,
        Code::ShadowedEdge,
        Code::OverlappingEdges,
        Code::UnreachableBehaviour,
    ];
    let mut out: Vec<_> = r
        .diagnostics
        .iter()
        .filter(|d| codes.contains(&d.code))
        .map(|d| {
            let (line, column) = at(d.span.start);
            let named = d.secondary.iter().map(|l| at(l.span.start).0).collect();
            (d.code, line, column, d.standing.unwrap(), named)
        })
        .chain(
            r.searches
                .iter()
                .filter(|s| codes.contains(&s.code) && s.standing != Standing::Proved)
                .map(|s| {
                    let (line, column) = at(s.span.start);
                    (s.code, line, column, s.standing, Vec::new())
                }),
        )
        .collect();
    out.sort_by_key(|f| (f.1, f.2, f.0.as_str()));
    out
}

fn analyse_text(src: &str) -> Report {
    let loaded = hexa::load(src, &[]);
    assert!(!loaded.has_errors(), "{:#?}", loaded.diagnostics);
    analysis::analyse(loaded.model.as_ref().unwrap(), &Options::default())
}

/// The edge findings the search over every pair of edges (and every earlier edge in a shadowing
/// predicate) made on a small fan, on the bench's fan of 300 edges over 100 behaviours and on
/// its ring of 10: the same now that a shadowing predicate negates only the live edges before
/// and a shadowed edge is named by those (the only ones that can fire first).
#[test]
fn check_edge_findings_on_a_fan_and_a_ring_are_those_of_every_pair() {
    use Standing::{Proved, Witnessed};
    let src = std::fs::read_to_string(crate::at("tests/check/fan_small.ha")).unwrap();
    let (shadowed, dead, overlap) = (Code::ShadowedEdge, Code::DeadEdge, Code::OverlappingEdges);
    // Lines 16 to 21 are the edges out of `a`; 20 is `a -> c when y > 1`, which every `a -> b`
    // overlaps (at 16, 17 and 18: the secondary label on 20).
    assert_eq!(
        edge_findings(&src, &analyse_text(&src)),
        vec![
            (overlap, 16, 13, Witnessed, vec![20]),
            (shadowed, 17, 1, Proved, vec![16]),
            (overlap, 17, 13, Witnessed, vec![20]),
            (shadowed, 18, 1, Proved, vec![16]),
            (overlap, 18, 13, Witnessed, vec![20]),
            (dead, 19, 13, Proved, vec![]),
            (shadowed, 21, 1, Proved, vec![16, 20]),
        ]
    );
    // The fan: out of each behaviour, every edge after the first is shadowed by the first
    // (edge e on line 206 + e; behaviour e mod 100's first edge on line 206 + e mod 100).
    let src = crate::generate::fan(300);
    let expected: Vec<_> = (100..300)
        .map(|e| (shadowed, 206 + e, 1, Proved, vec![206 + e % 100]))
        .collect();
    assert_eq!(edge_findings(&src, &analyse_text(&src)), expected);
    let src = crate::generate::ring(10);
    assert_eq!(edge_findings(&src, &analyse_text(&src)), vec![]);
}

/// A behaviour whose edges all hold together at one state has as many pairs to search as the
/// square of its edges: beyond `PAIRS_PER_EDGE` searches per edge the nearest earlier partners
/// are searched and a search record, undecided, counts the pairs left out (none below it).
#[test]
fn check_overlap_pairs_over_the_bound_are_counted_undecided() {
    let per_edge = hexa_check::edges::PAIRS_PER_EDGE;
    // n edges, n·(n−1)/2 pairs: the most within the bound, then one edge more.
    let n = 2 * per_edge + 1;
    for (edges, cut) in [(n, 0), (n + 1, (n + 1) * n / 2 - per_edge * (n + 1))] {
        let src = crate::generate::ladder(edges);
        let r = analyse_text(&src);
        let findings = edge_findings(&src, &r);
        let undecided: Vec<_> = findings
            .iter()
            .filter(|f| f.3 == Standing::Undecided)
            .collect();
        let witnessed: usize = r
            .diagnostics
            .iter()
            .filter(|d| d.code == Code::OverlappingEdges)
            .map(|d| d.witnesses.len())
            .sum();
        assert_eq!(witnessed, edges * (edges - 1) / 2 - cut, "{edges} edges");
        if cut == 0 {
            assert!(undecided.is_empty(), "{undecided:?}");
            continue;
        }
        // At `a`'s name, line 3.
        assert_eq!(undecided.len(), 1, "{findings:?}");
        assert_eq!(
            (undecided[0].0, undecided[0].1),
            (Code::OverlappingEdges, 3)
        );
        let subject = &r
            .searches
            .iter()
            .find(|s| s.standing == Standing::Undecided)
            .unwrap()
            .subject;
        assert!(subject.starts_with(&format!("{cut} pairs ")), "{subject}");
        assert!(
            r.diagnostics
                .iter()
                .all(|d| d.code != Code::ShadowedEdge && d.code != Code::DeadEdge),
            "every edge of the ladder fires somewhere"
        );
    }
}
