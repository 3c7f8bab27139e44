//! No false proof: random automata of the two classes that once drew false `[proved]` results —
//! resets that grow a rate (a non-Zeno certificate whose bound came from the float range) and
//! resets or flows that leave a declared range (dead edges, shadowed edges and unreachable
//! behaviours proved on a range the file breaks) — with every proof the checker gives held
//! against a run of the executor from the declared initial state: a proved non-Zeno cycle is
//! not stopped as Zeno, a proved dead or shadowed edge never fires, a proved unreachable
//! behaviour is never entered, a range proved kept is never left. The counts are printed
//! (`--nocapture`); `HEXA_PROOF_CASES` sets the cases per class (default 40) for a longer fuzz.

use hexa::diag::finding::Certificate;
use hexa::diag::{Code, Standing};
use hexa::exec::{DetectorAction, End, Event, Executor, NoPlant, Observer, ZenoOptions};
use hexa_check::{self as analysis, Options, Report};
use hexa_core::sema::model::{BehaviourId, EdgeId, Model};
use proptest::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

fn cases() -> u32 {
    std::env::var("HEXA_PROOF_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40)
}

/// What a run did: the edges that fired, the behaviours entered, the values that left their
/// ranges.
#[derive(Default)]
struct Seen {
    fired: Vec<EdgeId>,
    entered: Vec<BehaviourId>,
    out_of_range: Vec<String>,
}

impl Observer<()> for Seen {
    fn event(&mut self, e: &Event) {
        match e {
            Event::Transition(t) => {
                self.fired.push(t.edge);
                self.entered.push(t.to);
            }
            Event::OutOfRange { name, .. } => self.out_of_range.push(name.clone()),
            _ => {}
        }
    }
}

/// The run of `model` from its declared initial state, 40 s, with the Zeno detector stopping it.
fn run(model: &Model) -> (End, Seen) {
    let code = hexa_core::ir::compile(model, hexa_core::ir::CompileOptions::default());
    let options = hexa::exec::Options {
        dt_s: 0.01,
        until_s: 40.0,
        zeno: ZenoOptions {
            action: DetectorAction::Stop,
            max_period: 6,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut seen = Seen::default();
    let ex = Executor::new(model, &code, &NoPlant, (), options).expect("start");
    let summary = ex.run(&mut seen);
    (summary.end, seen)
}

/// Proof claims held, and contradicted, over all cases of a class.
#[derive(Default)]
struct Tally {
    claims: AtomicUsize,
    contradicted: AtomicUsize,
    automata: AtomicUsize,
}

/// Every proof of the report against the run: the contradictions, as text, and the claims held.
fn contradictions(model: &Model, r: &Report) -> (usize, Vec<String>) {
    let (end, seen) = run(model);
    let mut claims = 0;
    let mut bad = Vec::new();
    let proved = |s: Option<Standing>| s == Some(Standing::Proved);
    for s in &r.searches {
        if s.standing != Standing::Proved {
            continue;
        }
        match (&s.certificate, s.code) {
            (Some(Certificate::NonZeno { cycle, .. }), _) => {
                claims += 1;
                if matches!(end, End::Zeno(_)) {
                    bad.push(format!(
                        "non-Zeno proved for {cycle:?}, the run is Zeno: {s}"
                    ));
                }
            }
            (_, Code::RangeBroken) => {
                claims += 1;
                let var = s.subject.split('`').nth(1).unwrap_or_default();
                if seen.out_of_range.iter().any(|n| n == var) {
                    bad.push(format!("`{var}` proved kept in its range, the run left it"));
                }
            }
            _ => {}
        }
    }
    for d in &r.diagnostics {
        if !proved(d.standing) {
            continue;
        }
        match d.code {
            Code::DeadEdge | Code::ShadowedEdge => {
                claims += 1;
                let e = (0..model.edges.len()).map(|i| EdgeId(i as u32)).find(|&e| {
                    model.edges[e.index()].guard.span == d.span
                        || model.edges[e.index()].span == d.span
                });
                if let Some(e) = e.filter(|e| seen.fired.contains(e)) {
                    bad.push(format!(
                        "{} proved, the run fires `{}`",
                        d.code,
                        model.edge_label(e)
                    ));
                }
            }
            Code::UnreachableBehaviour => {
                claims += 1;
                let b = (0..model.behaviours.len())
                    .find(|&b| model.behaviours[b].name_span == d.span)
                    .map(|b| BehaviourId(b as u32));
                if let Some(b) = b.filter(|b| seen.entered.contains(b)) {
                    bad.push(format!(
                        "unreachable proved, the run enters `{}`",
                        model.behaviours[b.index()].name
                    ));
                }
            }
            _ => {}
        }
    }
    (claims, bad)
}

fn hold(tally: &Tally, src: &str) -> Result<(), TestCaseError> {
    let loaded = hexa::load(src, &[]);
    prop_assert!(!loaded.has_errors(), "{src}\n{:#?}", loaded.diagnostics);
    let model = loaded.model.as_ref().unwrap();
    let options = Options {
        confirm: false,
        ..Default::default()
    };
    let r = analysis::analyse(model, &options);
    let (claims, bad) = contradictions(model, &r);
    tally.automata.fetch_add(1, Ordering::Relaxed);
    tally.claims.fetch_add(claims, Ordering::Relaxed);
    tally.contradicted.fetch_add(bad.len(), Ordering::Relaxed);
    prop_assert!(bad.is_empty(), "{src}\n{bad:#?}");
    Ok(())
}

fn report(name: &str, tally: &Tally) {
    eprintln!(
        "no false proof, {name}: {} automata, {} proof claims held against runs, {} contradicted",
        tally.automata.load(Ordering::Relaxed),
        tally.claims.load(Ordering::Relaxed),
        tally.contradicted.load(Ordering::Relaxed)
    );
}

/// A reset of the rate `v`: ones that grow it, keep it, shrink it, or set it.
const RATE_RESETS: [&str; 8] = [
    "v := 3 * v",
    "v := 2 * v",
    "v := v",
    "v := 0.5 * v",
    "v := v + 1",
    "v := 2",
    "v := min(2 * v, 8)",
    "v := 1.5 * v + 0.5",
];

/// Automata whose cycles may grow a rate: a shuttle between x = 0 and x = 1 at speed v, with a
/// pause in `mid` of `dwell >= D` or none, or a clock c at rate v reset each round; v with a
/// range (that growth breaks) or without.
fn growth() -> impl Strategy<Value = String> {
    (0usize..3, 0..RATE_RESETS.len(), 0..RATE_RESETS.len(), 0usize..3, 0usize..3).prop_map(
        |(shape, r1, r2, range, pause)| {
            let range = ["", " in [0.5, 10]", " in [0.1, 100]"][range];
            let (r1, r2) = (RATE_RESETS[r1], RATE_RESETS[r2]);
            let d = ["0", "0.05", "0.5"][pause];
            match shape {
                0 => format!(
                    "automaton g\nvar x: real = 0\nvar v: real = 1{range}\n\
                     behaviour up {{ der x = v }}\nbehaviour down {{ der x = -v }}\ninitial up\n\
                     up -> down when x >= 1 do {r1}\ndown -> up when x <= 0 do {r2}\n"
                ),
                1 => format!(
                    "automaton g\nvar x: real = 0\nvar v: real = 1{range}\n\
                     behaviour up {{ der x = v }}\nbehaviour mid {{ der x = 0 }}\nbehaviour down {{ der x = -v }}\ninitial up\n\
                     up -> mid when x >= 1 do {r1}\nmid -> down when dwell >= {d}\ndown -> up when x <= 0 do {r2}\n"
                ),
                _ => format!(
                    "automaton g\nvar c: real = 0\nvar v: real = 1{range}\n\
                     behaviour tick {{ der c = v }}\nbehaviour tock {{ der c = v }}\ninitial tick\n\
                     tick -> tock when c >= 0 do c := 0, {r1}\ntock -> tick when c >= 1 do {r2}\n"
                ),
            }
        },
    )
}

/// Resets of x (in [0, 1]) and n (in [0, N]): inside, outside, climbing, or kept by `min`.
const RANGE_RESETS: [&str; 8] = [
    "n := n + 1",
    "x := 3",
    "x := 0.5",
    "n := min(n + 1, N)",
    "x := x + 0.25",
    "n := 2 * n + 1",
    "n := 0",
    "x := min(x, 1)",
];

/// Guards of the edge into `c`: dead while the ranges hold, live where they break.
const FAR_GUARDS: [&str; 6] = [
    "x > 2",
    "n > N",
    "x > 1.5 or n > N",
    "x < -1",
    "n < 0",
    "x > 1.2 and n >= 1",
];

/// Automata whose resets or flows may leave a declared range: x in [0, 1] shuttles between
/// `a` and `b` (turning at x >= T, T 1 or 2: at 2 the flow leaves the range), n in [0, N]
/// counts, and an edge to `c` (from `a` or `b`, after an earlier edge or not) that only a
/// broken range lets fire.
fn ranges() -> impl Strategy<Value = String> {
    (
        (0..RANGE_RESETS.len(), 0..RANGE_RESETS.len(), 0..FAR_GUARDS.len()),
        (0usize..2, 0usize..2, 0usize..3, 0usize..2, 0usize..2),
    )
        .prop_map(|((r1, r2, g), (turn, from, rate, n, earlier))| {
            let n = ["3", "5"][n];
            let (r1, r2) = (
                RANGE_RESETS[r1].replace('N', n),
                RANGE_RESETS[r2].replace('N', n),
            );
            let g = FAR_GUARDS[g].replace('N', n);
            let turn = ["1", "2"][turn];
            let from = ["a", "b"][from];
            let ra = ["1", "0.5", "2"][rate];
            let shadow = if earlier == 1 {
                format!("{from} -> a when x > 5\n")
            } else {
                String::new()
            };
            format!(
                "automaton r\nvar x: real = 0 in [0, 1]\nvar n: real = 0 in [0, {n}]\n\
                 behaviour a {{ der x = {ra} }}\nbehaviour b {{ der x = -1 }}\nbehaviour c {{ der x = 0 }}\ninitial a\n\
                 a -> b when x >= {turn} do {r1}\nb -> a when x <= 0 do {r2}\n{shadow}{from} -> c when {g}\n"
            )
        })
}

/// Runs `cases()` automata of `class` (a deterministic generator) through `hold`, and prints the
/// counts.
fn fuzz(name: &str, class: impl Strategy<Value = String>) {
    use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};
    let config = ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    let rng = TestRng::deterministic_rng(RngAlgorithm::ChaCha);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let tally = Tally::default();
    let result = runner.run(&class, |src| hold(&tally, &src));
    report(name, &tally);
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(tally.claims.load(Ordering::Relaxed) > 0, "no proof to hold");
}

#[test]
fn proofs_of_automata_whose_resets_grow_a_rate_hold_in_runs() {
    fuzz("resets that grow a rate", growth());
}

#[test]
fn proofs_of_automata_that_can_leave_a_declared_range_hold_in_runs() {
    fuzz("resets and flows that leave a range", ranges());
}
