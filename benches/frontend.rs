//! The front end's speed: parse plus check (`hexa::load`) of `automata/navigation.ha`, and of
//! generated automata with 100, 1,000 and 10,000 behaviours and as many edges; the whole
//! pipeline before the checker's searches (front end, graph, compile, the analysis's state
//! space) at 1,000, 10,000 and 100,000 behaviours; chains of definitions 1,000 to 100,000 deep;
//! deep nesting refused; and findings rendered as JSON.
//!
//! Run with `cargo bench --bench frontend`. The 10,000-behaviour file must take under a second,
//! and every growth must be close to linear (about 10 times the time for 10 times the size).

use divan::{black_box, Bencher};
// The generated automata, shared with the tests (some shapes are the tests' only).
#[allow(dead_code)]
#[path = "../tests/it/generate.rs"]
mod generate;
use generate::{generated, guard_chains, let_chain};

fn main() {
    divan::main();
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
    b.bench(|| hexa_syntax::parse(black_box(&src)));
}

/// Everything `hexa check` and `hexa run` do before the per-behaviour searches or the first
/// step: parse, check, the behaviour graph's findings, compile, the analysis's state space.
fn pipeline(src: &str) -> usize {
    let loaded = hexa::load(src, &[]);
    let model = loaded.model.expect("a model");
    let code = hexa_core::ir::compile(&model, hexa_core::ir::CompileOptions::default());
    let space = hexa_check::space::Space::new(&model, &code, 60.0);
    space.free.len() + code.behaviours.len()
}

#[divan::bench(args = [1_000, 10_000, 100_000], sample_count = 3, sample_size = 1)]
fn pipeline_behaviours(b: Bencher, n: usize) {
    let src = generated(n);
    b.counter(divan::counter::ItemsCount::new(n))
        .bench(|| pipeline(black_box(&src)));
}

#[divan::bench(args = [1_000, 10_000, 100_000], sample_count = 3, sample_size = 1)]
fn pipeline_let_chain(b: Bencher, n: usize) {
    let src = let_chain(n);
    b.counter(divan::counter::ItemsCount::new(n))
        .bench(|| pipeline(black_box(&src)));
}

/// Three chains of `n` named guards and definitions (see `guard_chains`), 1,000 to 100,000 in
/// all.
#[divan::bench(args = [333, 3_333, 33_333], sample_count = 3, sample_size = 1)]
fn pipeline_guard_chains(b: Bencher, n: usize) {
    let src = guard_chains(n);
    b.counter(divan::counter::ItemsCount::new(3 * n))
        .bench(|| pipeline(black_box(&src)));
}

/// Nesting 100,000 deep, refused before any walk can overflow (the timing that used to be a
/// test's assertion).
#[divan::bench(args = ["brackets", "negations", "chain"], sample_count = 10, sample_size = 1)]
fn deep_nesting(b: Bencher, shape: &str) {
    let n = 100_000;
    let src = match shape {
        "brackets" => format!(
            "automaton d\nparam x = {}1{}\n",
            "(".repeat(n),
            ")".repeat(n)
        ),
        "negations" => format!("automaton d\nparam x = {}1\n", "- ".repeat(n)),
        _ => format!("automaton d\nparam x = 1{}\n", " + 1".repeat(n)),
    };
    b.bench(|| hexa::load(black_box(&src), &[]));
}

/// `n` unused definitions rendered as JSON lines: line and column by a line-start table.
#[divan::bench(args = [1_000, 10_000, 100_000], sample_count = 3, sample_size = 1)]
fn json_findings(b: Bencher, n: usize) {
    let mut src = String::from("automaton many\nvar x: real = 0\n");
    for i in 0..n {
        src.push_str(&format!("let u{i} = x + {i}\n"));
    }
    src.push_str("behaviour a {\n    der x = 1\n}\ninitial a\n");
    let loaded = hexa::load(&src, &[]);
    assert_eq!(loaded.diagnostics.len(), n);
    b.counter(divan::counter::ItemsCount::new(n))
        .bench(|| hexa::diag::render_json(black_box(&loaded.diagnostics), "many.ha", &src).len());
}
