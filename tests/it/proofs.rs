//! No false proof: random automata of the two classes that once drew false `[proved]` results —
//! resets that grow a rate (a non-Zeno certificate whose bound came from the float range) and
//! resets or flows that leave a declared range (dead edges, shadowed edges and unreachable
//! behaviours proved on a range the file breaks) — and of ordinary ones (the same shapes with
//! resets that keep the rate and the ranges, and guards through `sign`, `min` and `abs`), with
//! every proof the checker gives held against a run of the executor from the declared initial
//! state: a proved non-Zeno cycle is not stopped as Zeno, a proved dead or shadowed edge never
//! fires, a proved unreachable behaviour is never entered, a range proved kept is never left. A
//! proof that holds only if the declared ranges hold (`Assumed`) is held so against a run that
//! keeps them. And each proof's claim as the checker states it (`recheck::Claim`: a predicate no
//! state of its domain satisfies, a program that cannot trap, a rate within its bounds) is held
//! against the states the run reaches (the trace's rows, each a state of the run in its
//! behaviour; only those inside the claim's domain — the declared ranges — say anything of it),
//! by the machine (`recheck::first_counterexample`). The counts are printed (`--nocapture`);
//! `HEXA_PROOF_CASES` sets the cases per class (16 by default) for a longer fuzz.

use hexa::diag::finding::Certificate;
use hexa::diag::{Code, Standing};
use hexa::exec::{DetectorAction, End, Event, Executor, NoPlant, Observer, ZenoOptions};
use hexa_check::recheck::{self, Question};
use hexa_check::{self as analysis, Options, Report};
use hexa_core::sema::model::{BehaviourId, EdgeId, Model};
use proptest::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The cases per class: `HEXA_PROOF_CASES`, else `default` (sized so that the class runs in
/// seconds in a debug build).
fn cases(default: u32) -> u32 {
    std::env::var("HEXA_PROOF_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// What a run did: the edges that fired, the behaviours entered, the values that left their
/// ranges, and states it reached (the frame's state part of rows: each row after a switch, and
/// every `EVERY`-th row besides, at most `MAX_STATES`).
#[derive(Default)]
struct Seen {
    fired: Vec<EdgeId>,
    entered: Vec<BehaviourId>,
    out_of_range: Vec<String>,
    states: Vec<Vec<f64>>,
    rows: usize,
    switched: bool,
}

/// Every how many rows a state is kept, besides the row after each switch.
const EVERY: usize = 25;
/// The most states kept of one run.
const MAX_STATES: usize = 240;

impl Observer<()> for Seen {
    fn record(&mut self, r: &hexa::exec::Record<'_, ()>) {
        if (self.switched || self.rows.is_multiple_of(EVERY)) && self.states.len() < MAX_STATES {
            self.states.push(r.state_slots().to_vec());
        }
        self.switched = false;
        self.rows += 1;
    }
    fn event(&mut self, e: &Event) {
        match e {
            Event::Transition(t) => {
                self.fired.push(t.edge);
                self.entered.push(t.to);
                self.switched = true;
            }
            Event::OutOfRange { name, .. } => self.out_of_range.push(name.clone()),
            _ => {}
        }
    }
    /// A run whose switches grow without end (a shuttle whose reset adds to its speed) is held
    /// as far as the checker's own runs go.
    fn stop_requested(&mut self) -> bool {
        self.fired.len() as u64 >= hexa_check::confirm::MAX_RUN_SWITCHES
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
    /// Claims as the checker states them, each held against the states a run reached.
    stated: AtomicUsize,
    /// The states they were held against (summed over claims).
    states: AtomicUsize,
}

/// What holding one report against its run found.
#[derive(Default)]
struct Held {
    /// Findings and certificates held against the run.
    claims: usize,
    /// Claims as stated held against the run's states, and those states (summed over claims).
    stated: usize,
    states: usize,
    bad: Vec<String>,
}

/// Every proof of the report against the run: the claims held, and the contradictions, as
/// text.
fn contradictions(model: &Model, r: &Report) -> Held {
    let (end, seen) = run(model);
    let mut claims = 0;
    let mut bad = Vec::new();
    // A proof resting on the declared ranges says nothing of a run that leaves them.
    let kept = seen.out_of_range.is_empty();
    let proved =
        |s: Option<Standing>| s == Some(Standing::Proved) || (kept && s == Some(Standing::Assumed));
    for s in &r.searches {
        if !proved(Some(s.standing)) {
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
    // The claims as stated, at the states the run reached.
    let code = hexa_core::ir::compile(model, hexa_core::ir::CompileOptions::default());
    let (mut stated, mut states) = (0, 0);
    for c in &r.claims {
        if matches!(
            c.question,
            Question::Unreached(_) | Question::NoSliding(_) | Question::Needs(..)
        ) {
            continue;
        }
        stated += 1;
        states += seen.states.len();
        if let Some(i) = recheck::first_counterexample(model, &code, c, &seen.states) {
            bad.push(format!(
                "{} claim at {:?} is contradicted by the run's state {:?}",
                c.kind.as_str(),
                c.span,
                seen.states[i]
            ));
        }
    }
    Held {
        claims,
        stated,
        states,
        bad,
    }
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
    let held = contradictions(model, &r);
    tally.automata.fetch_add(1, Ordering::Relaxed);
    tally.claims.fetch_add(held.claims, Ordering::Relaxed);
    tally.stated.fetch_add(held.stated, Ordering::Relaxed);
    tally.states.fetch_add(held.states, Ordering::Relaxed);
    tally
        .contradicted
        .fetch_add(held.bad.len(), Ordering::Relaxed);
    prop_assert!(held.bad.is_empty(), "{src}\n{:#?}", held.bad);
    Ok(())
}

fn report(name: &str, tally: &Tally) {
    eprintln!(
        "no false proof, {name}: {} automata, {} proof claims held against runs, \
         {} claims as stated held against {} states the runs reached, {} contradicted",
        tally.automata.load(Ordering::Relaxed),
        tally.claims.load(Ordering::Relaxed),
        tally.stated.load(Ordering::Relaxed),
        tally.states.load(Ordering::Relaxed),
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

/// Resets of the ordinary class: they keep v in (0, 2] and x and n in their ranges.
const KEPT_RESETS: [&str; 6] = [
    "v := v",
    "v := 0.5 * v + 0.5",
    "v := 2",
    "v := min(2 * v, 2)",
    "n := min(n + 1, 3)",
    "x := 0.5",
];

/// Guards of the ordinary class's third edge: some dead while the ranges hold (which they
/// do), some live, some through `sign`, `abs` or `min`, some overlapping an earlier one.
const ORDINARY_GUARDS: [&str; 8] = [
    "x > 2",
    "sign(x - 0.5) > 0.5 and n >= 3",
    "abs(x - 0.5) < 0.1 and dwell > 0.2",
    "min(x, n) > 4",
    "x >= 1",
    "n > 3",
    "sign(x) < 0",
    "x <= 0 and v > 1.5",
];

/// Ordinary automata: the shuttle (x in [0, 1] between `a` and `b` at speed v) and the clock of
/// `growth`, with resets that keep v and the ranges, and a third edge to `c` of a guard of
/// `ORDINARY_GUARDS` (from `a` or `b`), `c` going back to `a` after a pause or not.
fn ordinary() -> impl Strategy<Value = String> {
    (
        (0usize..2, 0..KEPT_RESETS.len(), 0..KEPT_RESETS.len()),
        (0..ORDINARY_GUARDS.len(), 0usize..2, 0usize..3),
    )
        .prop_map(|((shape, r1, r2), (g, from, back))| {
            let (r1, r2) = (KEPT_RESETS[r1], KEPT_RESETS[r2]);
            let g = ORDINARY_GUARDS[g];
            let from = ["a", "b"][from];
            let back = ["", "c -> a when dwell >= 0.25 do x := 0\n", "c -> b when x >= 0.9\n"][back];
            let (da, db, ta, tb) = match shape {
                0 => ("v", "-v", "x >= 1", "x <= 0"),
                _ => ("v", "v", "x >= 1", "dwell >= 0.5"),
            };
            let reset_a = if shape == 1 && !r1.starts_with('x') {
                "x := 0, "
            } else {
                ""
            };
            format!(
                "automaton o\nvar x: real = 0 in [0, 1]\nvar v: real = 1 in [0.5, 2]\nvar n: real = 0 in [0, 3]\n\
                 behaviour a {{ der x = {da} }}\nbehaviour b {{ der x = {db} }}\nbehaviour c {{ der x = 1 - x }}\ninitial a\n\
                 a -> b when {ta} do {reset_a}{r1}\nb -> a when {tb} do {r2}\n{from} -> c when {g}\n{back}"
            )
        })
}

/// Runs `cases()` automata of `class` (a deterministic generator) through `hold`, and prints the
/// counts.
fn fuzz(name: &str, class: impl Strategy<Value = String>, default_cases: u32) {
    use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};
    let config = ProptestConfig {
        cases: cases(default_cases),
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
    let held = tally.claims.load(Ordering::Relaxed) + tally.stated.load(Ordering::Relaxed);
    assert!(held > 0, "no proof to hold");
}

#[test]
fn proofs_of_automata_whose_resets_grow_a_rate_hold_in_runs() {
    fuzz("resets that grow a rate", growth(), 16);
}

#[test]
fn proofs_of_automata_that_can_leave_a_declared_range_hold_in_runs() {
    fuzz("resets and flows that leave a range", ranges(), 16);
}

#[test]
fn proofs_of_ordinary_automata_hold_in_runs() {
    fuzz("ordinary automata", ordinary(), 16);
}

/// A guard `sign(x) > 0.5 or y > 2` in a cycle whose reset halves how far x starts below 0:
/// round n takes 2^-n s (x climbs from −2^-n at 1 per second and `sign` jumps to 1 as it passes
/// 0), so the switching times accumulate at t* = 1 + 1/2 + 1/4 + … = 2 s and the run is Zeno,
/// while y never reaches 2. A surface function through `sign` is not moved by the flow's rate
/// (its derivative is 0 wherever it is defined) but jumps, so a hysteresis bound may not take
/// that comparison's rate as 0: no non-Zeno certificate may rest on y's gap alone.
const SIGN_ZENO: &str =
    "automaton sign_zeno\nvar x: real = -1\nvar y: real = 0\nvar k: real = 1 in [0, 1]\n\
     behaviour b { der x = 1  der y = 1 }\ninitial b\n\
     b -> b when sign(x) > 0.5 or y > 2 do x := -0.5 * k, y := 0, k := 0.5 * k\n";

#[test]
fn a_comparison_through_sign_may_jump_so_it_bounds_no_hysteresis_dwell() {
    let loaded = hexa::load(SIGN_ZENO, &[]);
    assert!(!loaded.has_errors(), "{:#?}", loaded.diagnostics);
    let model = loaded.model.as_ref().unwrap();
    let r = analysis::analyse(model, &Options::default());
    let certified: Vec<String> = (r.searches.iter())
        .filter(|s| {
            s.standing == Standing::Proved
                && matches!(s.certificate, Some(Certificate::NonZeno { .. }))
        })
        .map(|s| s.to_string())
        .collect();
    assert!(certified.is_empty(), "{certified:#?}");
    // The run accumulates: Zeno, by t* = 2 s (the detector sees it before).
    let (end, _) = run(model);
    assert!(matches!(end, End::Zeno(_)), "{end:?}");
}
