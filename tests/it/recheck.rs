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
