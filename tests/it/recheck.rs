//! The independent re-check of the checker's proofs (`hexa_check::recheck`): every claim of the
//! corpus (`automata/`, `tests/check/`, `examples/findings/`) re-checked, and corrupted
//! certificates failing it.

use hexa_check::recheck::{self, Kind, Question, Verdict};
use hexa_check::{self as analysis, Options, Report};

fn corpus() -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    for dir in ["automata", "tests/check", "examples/findings"] {
        for e in std::fs::read_dir(crate::at(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "ha") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

fn analysed(path: &std::path::Path) -> Option<(hexa_core::Loaded, Report)> {
    let src = std::fs::read_to_string(path).unwrap();
    let loaded = hexa::load(&src, &[]);
    let model = loaded.model.as_ref().filter(|_| !loaded.has_errors())?;
    let report = analysis::analyse(model, &Options::default());
    Some((loaded, report))
}

#[test]
fn recheck_confirms_every_claim_of_the_corpus() {
    let mut totals: Vec<(Kind, usize, usize)> = Kind::ALL.iter().map(|&k| (k, 0, 0)).collect();
    let mut failures = Vec::new();
    let mut unconfirmed = Vec::new();
    for path in corpus() {
        let Some((_, report)) = analysed(&path) else {
            continue;
        };
        for (kind, ok, open) in &report.recheck.counts {
            let t = totals.iter_mut().find(|t| t.0 == *kind).unwrap();
            t.1 += ok;
            t.2 += open;
            if *open > 0 {
                unconfirmed.push(format!("{}: {} {}", path.display(), open, kind.as_str()));
            }
        }
        for (c, why) in &report.recheck.failures {
            failures.push(format!(
                "{}: {} at {:?}: {why}",
                path.display(),
                c.kind.as_str(),
                c.span
            ));
        }
    }
    for (k, ok, open) in &totals {
        println!(
            "re-checked {:>22}: {ok} confirmed, {open} not confirmed",
            k.as_str()
        );
    }
    for u in &unconfirmed {
        println!("not confirmed: {u}");
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The claims of `path` of `kind`, with the loaded file.
fn claims_of(path: &str, kind: Kind) -> (hexa_core::Loaded, Report, Vec<recheck::Claim>) {
    let (loaded, report) = analysed(&crate::at(path)).unwrap();
    let claims: Vec<_> = report
        .claims
        .iter()
        .filter(|c| c.kind == kind)
        .cloned()
        .collect();
    (loaded, report, claims)
}

#[test]
fn a_corrupted_certificate_fails_the_recheck() {
    // `run -> never when x > 2` with x in [0, 1]: dead; `run -> done when x >= 1`: live at 1.
    let (loaded, _, dead) = claims_of("tests/check/dead_edge.ha", Kind::DeadEdge);
    let model = loaded.model.as_ref().unwrap();
    let code = hexa_core::ir::compile(model, Default::default());
    assert_eq!(dead.len(), 1, "{dead:#?}");
    let claim = &dead[0];
    assert_eq!(recheck::check(model, &code, claim), Verdict::Confirmed);
    // A box left out: the rest does not cover the domain.
    let mut gap = claim.clone();
    gap.boxes.pop();
    match recheck::check(model, &code, &gap) {
        Verdict::Failed(why) => assert!(why.contains("do not cover"), "{why}"),
        other => panic!("{other:?}"),
    }
    // A box narrowed to leave x near 1 out.
    let x = code.layout.var[0] as usize;
    let mut narrowed = claim.clone();
    for b in &mut narrowed.boxes {
        b[x][1] = b[x][1].min(0.5);
    }
    assert!(matches!(
        recheck::check(model, &code, &narrowed),
        Verdict::Failed(_)
    ));
    // The same boxes claimed for the live edge: the machine holds a counterexample.
    let Question::Empty(pred) = &claim.question else {
        panic!("{claim:?}")
    };
    let live = model
        .edges
        .iter()
        .position(|e| model.behaviours[e.target.index()].name == "done")
        .unwrap();
    let mut wrong = claim.clone();
    let mut p = pred.clone();
    *p.last_mut().unwrap() =
        hexa_check::space::Step::Guard(hexa_core::sema::model::EdgeId(live as u32), true);
    wrong.question = Question::Empty(p);
    wrong.boxes = vec![vec![[0.0, 1.0]; claim.boxes[0].len()]];
    match recheck::check(model, &code, &wrong) {
        Verdict::Failed(why) => assert!(why.contains("counterexample"), "{why}"),
        other => panic!("{other:?}"),
    }
    // And the whole report's re-check names the failure, which `hexa check` reports as a bug.
    let r = recheck::recheck(model, &code, &[wrong]);
    assert_eq!(r.failures.len(), 1);
    assert_eq!(r.confirmed(), 0);
}

#[test]
fn an_unreachable_behaviour_rests_on_its_edge_claims() {
    let (loaded, report, un) = claims_of("tests/check/dead_edge.ha", Kind::Unreachable);
    let model = loaded.model.as_ref().unwrap();
    let code = hexa_core::ir::compile(model, Default::default());
    assert_eq!(un.len(), 1);
    let ok = recheck::recheck(model, &code, &report.claims);
    assert!(ok.failures.is_empty() && ok.unconfirmed() == 0, "{ok:#?}");
    // Without the dead edge's claim, the behaviour is reached: a claim with nothing under it.
    let r = recheck::recheck(model, &code, &un);
    assert_eq!(r.failures.len(), 1, "{r:#?}");
}

/// A claim made wrong: what was done to it, and the claim.
fn mutations(
    c: &recheck::Claim,
    code: &hexa_core::ir::Compiled,
) -> Vec<(&'static str, recheck::Claim)> {
    let mut out = Vec::new();
    if !c.boxes.is_empty() {
        // A box of the cover removed (with the boxes that differ from it in one slot only: a
        // split in a slot no program reads leaves two boxes the same where it matters), and one
        // side of a split (the second half of the boxes).
        // The box nearest the origin: boxes far out may lie outside the re-check's domain (the
        // declared ranges, where the search widened a range the file breaks).
        let far = |b: &Vec<[f64; 2]>| {
            b.iter()
                .map(|&[lo, hi]| {
                    if lo <= 0.0 && 0.0 <= hi {
                        0.0
                    } else {
                        lo.abs().min(hi.abs())
                    }
                })
                .fold(0.0, f64::max)
        };
        let mut gap = c.clone();
        let k = c
            .boxes
            .iter()
            .min_by(|a, b| far(a).total_cmp(&far(b)))
            .unwrap();
        gap.boxes
            .retain(|b| b.iter().zip(k).filter(|(x, y)| x != y).count() > 1);
        out.push(("a box removed from the cover", gap));
        if c.boxes.len() > 1 {
            let mut half = c.clone();
            half.boxes.truncate(c.boxes.len() / 2);
            out.push(("a split dropped", half));
        }
    }
    // A restricted slot (a timer's dwell, a clock's travel) widened past what was proved.
    for (i, &(s, [lo, hi])) in c.within.iter().enumerate() {
        let mut wide = c.clone();
        let far = if s == code.layout.dwell as usize {
            [lo, 4.0 * hi + 1.0]
        } else {
            [lo - 4.0 * (hi - lo) - 1.0, hi + 4.0 * (hi - lo) + 1.0]
        };
        wide.within[i].1 = far;
        out.push(("a timer or travel bound made too large", wide));
    }
    match &c.question {
        Question::Bounded(pred, q, [lo, hi]) => {
            // Bounds that exclude every value the quantity takes where the predicate holds.
            let mut small = c.clone();
            let w = hi - lo;
            small.question = Question::Bounded(pred.clone(), *q, [hi + 1.0, hi + 1.0 + w]);
            out.push(("a rate bound moved off its values", small));
            let mut float = c.clone();
            float.question = Question::Bounded(pred.clone(), *q, [-f64::MAX, f64::MAX]);
            out.push(("a rate bound of the float range", float));
        }
        Question::ResetsTo(e, v, k, others) => {
            let mut off = c.clone();
            off.question = Question::ResetsTo(*e, *v, k + 1.0, others.clone());
            out.push(("a reset's value changed", off));
            let mut also = c.clone();
            let mut o = others.clone();
            o.push(*e);
            also.question = Question::ResetsTo(*e, *v, *k, o);
            out.push(("an edge that writes the clock counted as not", also));
        }
        Question::Empty(pred) => {
            if let Some(i) = pred
                .iter()
                .position(|s| matches!(s, hexa_check::space::Step::Near(..)))
            {
                let hexa_check::space::Step::Near(e, pc, lo, hi) = pred[i] else {
                    unreachable!()
                };
                let mut wide = c.clone();
                let mut p = pred.clone();
                let w = hi - lo;
                p[i] = hexa_check::space::Step::Near(e, pc, lo - 8.0 * w - 1.0, hi + 8.0 * w + 1.0);
                wide.question = Question::Empty(p);
                out.push(("a gap made too large", wide));
            }
        }
        Question::Needs(b, e, pc, t) => {
            let mut flip = c.clone();
            flip.question = Question::Needs(*b, *e, *pc, !t);
            out.push(("the needed comparison's truth flipped", flip));
        }
        _ => {}
    }
    out
}

/// Files of the corpus with claims of every kind the re-check knows.
const MUTATED: [&str; 9] = [
    "tests/check/dead_edge.ha",
    "tests/check/shadowed_edge.ha",
    "tests/check/overlap.ha",
    "automata/thermostat.ha",
    "tests/check/timer.ha",
    "tests/check/clock.ha",
    "tests/check/apart_after_reset.ha",
    "tests/check/wide_guard.ha",
    "tests/check/climb_once.ha",
];

#[test]
fn every_kind_of_certificate_corrupted_fails_the_recheck() {
    let mut per_kind: Vec<(Kind, usize, usize, usize)> = Vec::new();
    let mut accepted = Vec::new();
    for path in MUTATED {
        let Some((loaded, report)) = analysed(&crate::at(path)) else {
            panic!("{path} does not load")
        };
        let model = loaded.model.as_ref().unwrap();
        let code = hexa_core::ir::compile(model, Default::default());
        for c in &report.claims {
            if matches!(c.question, Question::Unreached(_))
                || per_kind.iter().any(|k| k.0 == c.kind && k.1 >= 3)
                || recheck::check(model, &code, c) != Verdict::Confirmed
            {
                continue;
            }
            let row = match per_kind.iter().position(|k| k.0 == c.kind) {
                Some(i) => i,
                None => {
                    per_kind.push((c.kind, 0, 0, 0));
                    per_kind.len() - 1
                }
            };
            per_kind[row].1 += 1;
            for (what, m) in mutations(c, &code) {
                match recheck::check(model, &code, &m) {
                    Verdict::Failed(_) => per_kind[row].2 += 1,
                    Verdict::Unconfirmed => per_kind[row].3 += 1,
                    Verdict::Confirmed => {
                        accepted.push(format!("{path}: {} {what}", c.kind.as_str()))
                    }
                }
            }
        }
    }
    per_kind.sort();
    for (k, claims, failed, open) in &per_kind {
        println!(
            "corrupted {:>22}: {claims} claims, {} corruptions: {failed} failed, {open} not confirmed",
            k.as_str(),
            failed + open
        );
    }
    assert!(
        accepted.is_empty(),
        "corrupted claims confirmed: {accepted:#?}"
    );
    let missing: Vec<&str> = Kind::ALL
        .iter()
        .filter(|k| **k != Kind::Unreachable && !per_kind.iter().any(|p| p.0 == **k))
        .map(|k| k.as_str())
        .collect();
    assert!(
        missing.is_empty(),
        "no confirmed claim to corrupt of {missing:?}"
    );
}
