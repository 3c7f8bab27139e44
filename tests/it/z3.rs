//! hexa's polynomial dead-edge, shadowing and overlap queries cross-checked with z3, a solver
//! nobody here wrote: random automata of that fragment (polynomial guards over declared ranges:
//! `+`, `−`, `·`, orderings, `and`, `or`, `not`; no tolerances), each query with hexa's answer
//! (proved, witnessed, undecided), decided again by `tests/z3/check.py`. Proved must be unsat,
//! witnessed sat, and an overlap's witness must satisfy both guards in rationals.

use hexa::diag::{Code, Standing};
use hexa_check::recheck::Question;
use hexa_check::space::{Rng, Step};
use hexa_check::{self as analysis, Options};
use hexa_core::sema::model::{BehaviourId, EdgeId, Value};
use serde_json::{json, Value as Json};

/// The z3 the comparison was made with (`.ci/run` installs it).
const Z3: &str = "z3-solver==5.5.0.0";

/// A random polynomial guard: the text and the formula.
struct Gen(Rng);

const VARS: [&str; 2] = ["x", "y"];

impl Gen {
    fn pick(&mut self, n: u64) -> u64 {
        self.0.next_u64() % n
    }

    /// A constant hexa parses exactly: a multiple of 0.5 in [−3, 3].
    fn num(&mut self) -> f64 {
        (self.pick(13) as f64 - 6.0) * 0.5
    }

    fn poly(&mut self, depth: u32) -> (String, Json) {
        let k = if depth == 0 {
            self.pick(2)
        } else {
            self.pick(5)
        };
        match k {
            0 => {
                let v = VARS[self.pick(2) as usize];
                (v.to_string(), json!(["var", v]))
            }
            1 => {
                let c = self.num();
                (format!("{c}"), json!(["num", c]))
            }
            2 | 3 => {
                let (a, fa) = self.poly(depth - 1);
                let (b, fb) = self.poly(depth - 1);
                let (op, name) = [("+", "+"), ("-", "-"), ("*", "*")][self.pick(3) as usize];
                (format!("({a} {op} {b})"), json!([name, fa, fb]))
            }
            _ => {
                let (a, fa) = self.poly(depth - 1);
                (format!("(-{a})"), json!(["neg", fa]))
            }
        }
    }

    fn guard(&mut self, depth: u32) -> (String, Json) {
        match if depth == 0 { 0 } else { self.pick(5) } {
            0..=2 => {
                let (a, fa) = self.poly(2);
                let c = self.num();
                let op = ["<", "<=", ">", ">="][self.pick(4) as usize];
                (format!("{a} {op} {c}"), json!([op, fa, ["num", c]]))
            }
            3 => {
                let (a, fa) = self.guard(depth - 1);
                (format!("not ({a})"), json!(["not", fa]))
            }
            _ => {
                let (a, fa) = self.guard(depth - 1);
                let (b, fb) = self.guard(depth - 1);
                let op = ["and", "or"][self.pick(2) as usize];
                (format!("({a}) {op} ({b})"), json!([op, fa, fb]))
            }
        }
    }
}

/// One random automaton: its text, the ranges, and per edge (source, guard formula).
fn automaton(g: &mut Gen, n: usize) -> (String, Json, Vec<Json>) {
    let mut text = format!("automaton z3_{n}\n\n");
    let mut ranges = serde_json::Map::new();
    for v in VARS {
        let lo = g.num() - 1.0;
        let hi = lo + 0.5 * (1 + g.pick(8)) as f64;
        text.push_str(&format!("var {v}: real = {lo} in [{lo}, {hi}]\n"));
        ranges.insert(v.into(), json!([lo, hi]));
    }
    let names = ["a", "b", "c", "d"];
    text.push('\n');
    for b in names {
        text.push_str(&format!("behaviour {b} {{ der x = 0  der y = 0 }}\n"));
    }
    text.push_str("\ninitial a\n\n");
    let mut formulas = Vec::new();
    for (i, b) in names.iter().enumerate() {
        // Edges to distinct targets, so that a label names one edge.
        let k = 1 + g.pick(3) as usize;
        for j in 1..=k {
            let (guard, f) = g.guard(2);
            text.push_str(&format!("{b} -> {} when {guard}\n", names[(i + j) % 4]));
            formulas.push(f);
        }
    }
    (text, Json::Object(ranges), formulas)
}

fn and(a: Json, b: Json) -> Json {
    json!(["and", a, b])
}

fn not(a: Json) -> Json {
    json!(["not", a])
}

#[test]
fn z3_decides_the_polynomial_queries_as_hexa_does() {
    let has_z3 = std::process::Command::new("python3")
        .args(["-c", "import z3"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_z3 {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but z3 is missing: `pip install {Z3}`"
        );
        println!("skipped: python3 cannot import z3 (`pip install {Z3}` to run this test)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gen(Rng::new(0x2324));
    let mut queries = Vec::new();
    let mut n = 0;
    while queries.len() < 520 {
        n += 1;
        let (text, ranges, formulas) = automaton(&mut g, n);
        let file = format!("z3_{n}.ha");
        std::fs::write(dir.path().join(&file), &text).unwrap();
        let loaded = hexa::load(&text, &[]);
        assert!(!loaded.has_errors(), "{text}\n{:#?}", loaded.diagnostics);
        let model = loaded.model.as_ref().unwrap();
        let report = analysis::analyse(model, &Options::default());
        let claimed = |pred: &[Step]| {
            report
                .claims
                .iter()
                .any(|c| c.question == Question::Empty(pred.to_vec()))
        };
        let open = |code: Code, span| {
            report
                .searches
                .iter()
                .any(|s| s.code == code && s.span == span && !s.standing.is_decided())
        };
        let mut push = |kind: &str, what: String, formula: Json, hexa: &str, witness: Json| {
            queries.push(json!({
                "file": file, "kind": kind, "what": what, "ranges": ranges.clone(),
                "formula": formula, "hexa": hexa, "witness": witness,
            }));
        };
        for bi in 0..model.behaviours.len() {
            let b = BehaviourId(bi as u32);
            let edges: Vec<EdgeId> = model
                .edges
                .iter()
                .enumerate()
                .filter(|(_, e)| e.source == hexa_core::sema::model::Source::Behaviour(b))
                .map(|(i, _)| EdgeId(i as u32))
                .collect();
            let mut earlier: Vec<EdgeId> = Vec::new();
            for &e in &edges {
                let f = formulas[e.index()].clone();
                let label = model.edge_label(e);
                let ed = &model.edges[e.index()];
                // Dead.
                let dead = claimed(&[Step::Inv(b), Step::Guard(e, true)]);
                let answer = if dead {
                    "proved"
                } else if open(Code::DeadEdge, ed.guard.span) {
                    "undecided"
                } else {
                    "witnessed"
                };
                push("dead-edge", label.clone(), f.clone(), answer, Json::Null);
                if dead {
                    continue;
                }
                // Shadowed by the earlier edges not proved dead.
                let mut shadowed = false;
                if !earlier.is_empty() {
                    // The proof may rule out only the earlier edges that can still fire (one
                    // shadowed itself holds only where an edge before it does): the claim's
                    // own edges, then, each of them earlier; z3 is asked about those.
                    let by = report.claims.iter().find_map(|c| match &c.question {
                        Question::Empty(steps)
                            if steps.len() >= 2
                                && steps[0] == Step::Inv(b)
                                && steps[steps.len() - 1] == Step::Guard(e, true) =>
                        {
                            steps[1..steps.len() - 1]
                                .iter()
                                .map(|s| match s {
                                    Step::Guard(j, false) if earlier.contains(j) => Some(*j),
                                    _ => None,
                                })
                                .collect::<Option<Vec<EdgeId>>>()
                                .filter(|by| !by.is_empty())
                        }
                        _ => None,
                    });
                    shadowed = by.is_some();
                    let answer = if shadowed {
                        "proved"
                    } else if open(Code::ShadowedEdge, ed.span) {
                        "undecided"
                    } else {
                        "witnessed"
                    };
                    let formula = by
                        .as_ref()
                        .unwrap_or(&earlier)
                        .iter()
                        .fold(f.clone(), |acc, j| {
                            and(acc, not(formulas[j.index()].clone()))
                        });
                    push("shadowed-edge", label.clone(), formula, answer, Json::Null);
                }
                if !shadowed {
                    // Overlaps with each earlier edge.
                    for &j in &earlier {
                        let pred = [Step::Inv(b), Step::Guard(j, true), Step::Guard(e, true)];
                        let jd = &model.edges[j.index()];
                        let witness =
                            loaded_witness(&loaded.diagnostics, &report, jd.guard.span, &label);
                        let answer = if claimed(&pred) {
                            "proved"
                        } else if witness.is_some() {
                            "witnessed"
                        } else {
                            "undecided"
                        };
                        let formula = and(formulas[j.index()].clone(), f.clone());
                        let what = format!("{} / {label}", model.edge_label(j));
                        push(
                            "overlap",
                            what,
                            formula,
                            answer,
                            witness.unwrap_or(Json::Null),
                        );
                    }
                }
                earlier.push(e);
            }
        }
    }
    let path = dir.path().join("queries.json");
    std::fs::write(&path, serde_json::to_string(&queries).unwrap()).unwrap();
    let out = std::process::Command::new("python3")
        .arg(crate::at("tests/z3/check.py"))
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let count = |kind: &str, answer: &str| {
        queries
            .iter()
            .filter(|q| q["kind"] == kind && q["hexa"] == answer)
            .count()
    };
    // The generator must reach every answer of every kind the comparison is about.
    for kind in ["dead-edge", "shadowed-edge", "overlap"] {
        assert!(
            count(kind, "proved") > 0 && count(kind, "witnessed") > 0,
            "{kind}"
        );
    }
    assert!(queries.len() >= 500);
}

/// The witness of an overlap of the edge whose guard is at `span` with `later`: from the
/// `overlapping-edges` finding, or the search that lists a priority.
fn loaded_witness(
    diagnostics: &[hexa::diag::Diagnostic],
    report: &analysis::Report,
    span: hexa::diag::Span,
    later: &str,
) -> Option<Json> {
    let from_findings = report
        .diagnostics
        .iter()
        .chain(diagnostics)
        .filter(|d| d.code == Code::OverlappingEdges && d.span == span)
        .flat_map(|d| d.witnesses.iter())
        .find(|w| w.edge.as_deref() == Some(later));
    let from_searches = report
        .searches
        .iter()
        .filter(|s| s.code == Code::OverlappingEdges && s.span == span)
        .filter(|s| s.standing == Standing::Witnessed && s.subject.contains(&format!("`{later}`")))
        .filter_map(|s| s.witness.as_ref());
    let w = from_findings.or(from_searches.into_iter().next())?;
    let values: serde_json::Map<String, Json> = w
        .state
        .iter()
        .filter_map(|(n, v)| match v {
            Value::Real(x) => Some((n.clone(), json!(x))),
            _ => None,
        })
        .collect();
    Some(Json::Object(values))
}
