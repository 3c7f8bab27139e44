//! The independent re-check of the checker's proofs (`hexa_check::recheck`): every claim of the
//! corpus (`automata/`, `tests/check/`, `examples/findings/`) re-checked, and corrupted
//! certificates failing it.

use hexa_check::recheck::{self, Kind, Question, Verdict, Way, Why};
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
    // No-sliding claims with a box whose reason is that the guards back are apart from the
    // surface or that a guard is its one comparison, and those of them confirmed.
    let (mut apart_alone, mut apart_alone_confirmed) = (0, 0);
    for path in corpus() {
        let Some((loaded, report)) = analysed(&path) else {
            continue;
        };
        let model = loaded.model.as_ref().unwrap();
        let code = hexa_core::ir::compile(model, Default::default());
        for c in (report.claims.iter())
            .filter(|c| match &c.question {
                Question::NoSliding(s) => s.why.iter().any(|w| match w {
                    Why::Apart => true,
                    Why::Still(ways) => ways.iter().any(|x| x.1 == Way::Alone),
                    Why::NoReturn(backs) => backs.iter().any(|b| {
                        matches!(b, recheck::Back::Still(ways) if ways.iter().any(|x| x.1 == Way::Alone))
                    }),
                    _ => false,
                }),
                _ => false,
            })
        {
            apart_alone += 1;
            apart_alone_confirmed += usize::from(recheck::check(model, &code, c) == Verdict::Confirmed);
        }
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
    println!(
        "no-sliding claims with a box whose reason is apart or alone: {apart_alone}, {apart_alone_confirmed} confirmed"
    );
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
        let k = c
            .boxes
            .iter()
            .min_by(|a, b| far(a).total_cmp(&far(b)))
            .unwrap();
        let keep: Vec<bool> = (c.boxes.iter())
            .map(|b| b.iter().zip(k).filter(|(x, y)| x != y).count() > 1)
            .collect();
        out.push(("a box removed from the cover", kept(c, |i| keep[i])));
        if c.boxes.len() > 1 {
            out.push(("a split dropped", kept(c, |i| i < c.boxes.len() / 2)));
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
        Question::NoSliding(sl) => {
            // The first way a flow moves a comparison stated the other way; and a reason
            // that a flow stops given to a box where it flows (the first box said to hold a
            // comparison still).
            let flipped = |w: &Way| match w {
                Way::Up => Some(Way::Down),
                Way::Down => Some(Way::Up),
                _ => None,
            };
            let still = sl.why.iter().position(|w| match w {
                Why::Still(ways) => ways.iter().any(|x| flipped(&x.1).is_some()),
                _ => false,
            });
            if let Some(i) = still {
                let mut flip = c.clone();
                let Question::NoSliding(s) = &mut flip.question else {
                    unreachable!()
                };
                if let Why::Still(ways) = &mut s.why[i] {
                    let j = ways.iter().position(|x| flipped(&x.1).is_some()).unwrap();
                    ways[j].1 = flipped(&ways[j].1).unwrap();
                }
                out.push(("a sign of a flow's normal component flipped", flip));
                let mut stops = c.clone();
                let Question::NoSliding(s) = &mut stops.question else {
                    unreachable!()
                };
                s.why[i] = Why::Stops;
                out.push(("a box's reason replaced by one that does not hold", stops));
            }
        }
        _ => {}
    }
    out
}

/// `c` with only the boxes (and, of a no-sliding claim, their reasons) that `keep` keeps.
fn kept(c: &recheck::Claim, keep: impl Fn(usize) -> bool) -> recheck::Claim {
    let mut m = c.clone();
    m.boxes = (c.boxes.iter().enumerate())
        .filter(|(i, _)| keep(*i))
        .map(|(_, b)| b.clone())
        .collect();
    if let Question::NoSliding(s) = &mut m.question {
        s.why = (s.why.iter().enumerate())
            .filter(|(i, _)| keep(*i))
            .map(|(_, w)| w.clone())
            .collect();
    }
    m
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

/// Both behaviours move x up (x' = x (2 − x), in [0, 2], which the flow keeps) on each side of
/// x = 1 where they switch: no sliding point, since both flows move the surface function the
/// same way (a comparison that cannot switch twice). The range bounds the domain: over the reals
/// an unbounded value may jump for this checker's dual numbers, which then confirm no sign.
const ONE_WAY: &str = "automaton one_way\nvar x: real = 0.5 in [0, 2]\n\
     behaviour a { der x = x * (2 - x) }\nbehaviour b { der x = x * (2 - x) }\ninitial a\n\
     a -> b when x > 1\nb -> a when x < 1\n";

/// `ONE_WAY` with flows that push x into x = 1 from both sides: it slides there.
const SLIDES: &str = "automaton one_way\nvar x: real = 0.5 in [0, 2]\n\
     behaviour a { der x = 1 }\nbehaviour b { der x = -1 }\ninitial a\n\
     a -> b when x > 1\nb -> a when x < 1\n";

#[test]
fn every_kind_of_certificate_corrupted_fails_the_recheck() {
    let mut per_kind: Vec<(Kind, usize, usize, usize)> = Vec::new();
    let mut accepted = Vec::new();
    // No-sliding claims whose sign of a normal component was flipped.
    let mut flips = 0;
    let one_way = || {
        let loaded = hexa::load(ONE_WAY, &[]);
        let report = analysis::analyse(loaded.model.as_ref().unwrap(), &Options::default());
        (loaded, report)
    };
    let files = MUTATED.iter().map(|p| (*p, analysed(&crate::at(p))));
    for (path, analysed) in files.chain([("ONE_WAY", Some(one_way()))]) {
        let Some((loaded, report)) = analysed else {
            panic!("{path} does not load")
        };
        let model = loaded.model.as_ref().unwrap();
        let code = hexa_core::ir::compile(model, Default::default());
        for c in &report.claims {
            if matches!(c.question, Question::Unreached(_))
                // ONE_WAY is there for its signs to flip: its claims are always corrupted.
                || (path != "ONE_WAY" && per_kind.iter().any(|k| k.0 == c.kind && k.1 >= 3))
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
                flips += usize::from(what.contains("flipped") && c.kind == Kind::NoSliding);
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
    // The reasons that rest on the guards back (apart from the surface), on a guard that is
    // its one comparison (alone) and on the shares of time (unbalanced), given where they are
    // false: `x > 1` and `x < 1` hold together near x = 1 (so they are not apart), and where
    // the flows push x into x = 1 from both sides (`SLIDES`, the same file but for them) a
    // sliding turns the guard both ways, with half the time in each behaviour.
    let (loaded, report) = one_way();
    let model = loaded.model.as_ref().unwrap();
    let code = hexa_core::ir::compile(model, Default::default());
    let slides = hexa::load(SLIDES, &[]);
    let slides_model = slides.model.as_ref().unwrap();
    let slides_code = hexa_core::ir::compile(slides_model, Default::default());
    let claim = (report.claims.iter())
        .find(|c| c.kind == Kind::NoSliding)
        .expect("ONE_WAY's no-sliding claim");
    let with_reasons = |f: &dyn Fn(&Why) -> Why| {
        let mut m = claim.clone();
        let Question::NoSliding(s) = &mut m.question else {
            unreachable!()
        };
        s.why = s.why.iter().map(f).collect();
        m
    };
    let apart = with_reasons(&|_| Why::Apart);
    let unbalanced = with_reasons(&|_| Why::Unbalanced);
    let alone = with_reasons(&|w| match w {
        Why::Still(ways) => Why::Still(ways.iter().map(|x| (x.0, Way::Alone)).collect()),
        other => other.clone(),
    });
    assert!(
        alone != *claim,
        "ONE_WAY's claim has no comparison held still"
    );
    // Where both flows move x up, a guard alone is not turned both ways: that reason holds.
    assert_eq!(recheck::check(model, &code, &alone), Verdict::Confirmed);
    let row = per_kind
        .iter()
        .position(|k| k.0 == Kind::NoSliding)
        .unwrap();
    for (what, m, model, code) in [
        ("every box's reason made apart", &apart, model, &code),
        (
            "a comparison said alone where the flows slide",
            &alone,
            slides_model,
            &slides_code,
        ),
        (
            "every box's reason made unbalanced where the flows slide (with α = 1/2)",
            &unbalanced,
            slides_model,
            &slides_code,
        ),
    ] {
        match recheck::check(model, code, m) {
            Verdict::Failed(_) => per_kind[row].2 += 1,
            Verdict::Unconfirmed => per_kind[row].3 += 1,
            Verdict::Confirmed => accepted.push(format!("ONE_WAY: no-sliding {what}")),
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
    assert!(flips > 0, "no no-sliding claim had a sign to flip");
}
