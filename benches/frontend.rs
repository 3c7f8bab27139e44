//! The front end's speed: parse plus check (`hexa::load`) of `automata/navigation.ha`, and of
//! generated automata with 100, 1,000 and 10,000 behaviours and as many edges.
//!
//! `deep_nesting` times the rejection of 100,000 nested brackets or operators (a clean
//! `error[syntax]`, no stack overflow), which the tests check without a clock.
//!
//! Run with `cargo bench --bench frontend`. The 10,000-behaviour file must take under a second
//! and the growth must be close to linear.

use divan::{black_box, Bencher};

fn main() {
    divan::main();
}

/// An automaton with `n` behaviours in a ring, `n` edges, and a definition and a guard per ten
/// behaviours: the shape of a large hand-written file.
fn generated(n: usize) -> String {
    let mut s = String::with_capacity(n * 120);
    s.push_str("// generated\nautomaton generated\n\nparam k = 1\nparam step = 0.5\n");
    s.push_str(
        "input p: vec2 from robot.reference\noutput u: vec2 to robot.reference_velocity = [0, 0]\n",
    );
    s.push_str("var x: real = 0 in [0, 1000]\n\n");
    for i in 0..n.div_ceil(10) {
        s.push_str(&format!("let d{i} = norm(p) * k + {i} * step\n"));
        s.push_str(&format!("guard g{i} = x > d{i} and dwell > 0.1\n"));
    }
    for i in 0..n {
        s.push_str(&format!(
            "behaviour b{i} {{ der x = k * (1 - x / ({i} + 1))  u = rotate(unit(p), {i} * 0.01) * step }}\n"
        ));
    }
    s.push_str("\ninitial b0\n\n");
    for i in 0..n {
        s.push_str(&format!(
            "b{i} -> b{} when g{} or x > {i} + 1 do x := 0\n",
            (i + 1) % n,
            i / 10
        ));
    }
    s
}

#[divan::bench]
fn navigation(b: Bencher) {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/automata/navigation.ha"
    ))
    .expect("automata/navigation.ha");
    b.bench(|| hexa::load(black_box(&src), &[]));
}

#[divan::bench(args = [100, 1_000, 10_000], sample_count = 10, sample_size = 1)]
fn generated_behaviours(b: Bencher, n: usize) {
    let src = generated(n);
    let loaded = hexa::load(&src, &[]);
    assert!(
        loaded.diagnostics.is_empty(),
        "{:?}",
        loaded.diagnostics.first()
    );
    assert_eq!(loaded.model.as_ref().map(|m| m.behaviours.len()), Some(n));
    b.counter(divan::counter::ItemsCount::new(n))
        .bench(|| hexa::load(black_box(&src), &[]));
}

/// The syntax phase alone, to see how the time divides.
#[divan::bench(args = [1_000, 10_000], sample_count = 10, sample_size = 1)]
fn generated_parse_only(b: Bencher, n: usize) {
    let src = generated(n);
    b.bench(|| hexa::syntax::parse(black_box(&src)));
}

/// 100,000 levels of nesting of each kind the depth guard counts: rejected with a clean syntax
/// error before pest or any recursive walk sees them.
#[divan::bench(args = ["parens", "unary_minus", "not", "power", "sum", "calls"], sample_count = 10, sample_size = 1)]
fn deep_nesting(b: Bencher, kind: &str) {
    let n = 100_000;
    let src = match kind {
        "parens" => format!(
            "automaton d\nparam x = {}1{}\n",
            "(".repeat(n),
            ")".repeat(n)
        ),
        "unary_minus" => format!("automaton d\nparam x = {}1\n", "- ".repeat(n)),
        "not" => format!("automaton d\nguard g = {}true\n", "not ".repeat(n)),
        "power" => format!("automaton d\nparam x = 2{}\n", " ^ 2".repeat(n)),
        "sum" => format!("automaton d\nparam x = 1{}\n", " + 1".repeat(n)),
        _ => format!(
            "automaton d\nparam x = {}1{}\n",
            "abs(".repeat(n),
            ")".repeat(n)
        ),
    };
    let loaded = hexa::load(&src, &[]);
    assert_eq!(loaded.outcome(false), hexa::Outcome::Malformed);
    b.bench(|| hexa::load(black_box(&src), &[]));
}
