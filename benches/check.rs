//! How the analysis time grows with the automaton: generated automata of 10, 100 and 1,000
//! behaviours (a ring with forward and backward edges, timers and a hysteresis variable), every
//! analysis and confirming run included; and a chain of 10, 100 and 1,000 guards each using the
//! one before in both branches (`generate::doubling_chain`, whose inline code doubled per level):
//! its compiled size (ops) and its compile and check time, which must grow linearly. Before the
//! benches, a table of the chain's ops, ops per level, wall and CPU time (rusage) per level, and
//! each size's ratio to the one before (1.0: linear).
//!
//! Run with `cargo bench --bench check`.

use hexa_check::{analyse, Options};
use hexa_core::ir::{compile, CompileOptions};
use std::time::Duration;

#[path = "shared/cpu.rs"]
mod cpu;

// The generated automata, shared with the tests (some shapes are the tests' only).
#[allow(dead_code)]
#[path = "../tests/it/generate.rs"]
mod generate;
use generate::doubling_chain;

/// The chain lengths the benches and the table measure.
const LEVELS: [usize; 3] = [10, 100, 1000];

fn main() {
    chain_table();
    divan::main();
}

fn chain_model(n: usize) -> hexa_core::sema::model::Model {
    hexa::load(&doubling_chain(n), &[])
        .model
        .expect("the chain is well-formed")
}

/// The fastest of five runs of `f`: wall and CPU time.
fn timed(mut f: impl FnMut()) -> (Duration, Duration) {
    (0..5).map(|_| cpu::time(&mut f)).min().expect("five runs")
}

/// The chain's growth: ops, and compile + check (`analyse`, which compiles) per level, each
/// size against the one before.
fn chain_table() {
    println!("doubling chain: compile size and compile + check time per level");
    println!("levels       ops  ops/level   wall/level    cpu/level   ratio (wall, cpu, ops)");
    let mut last: Option<(f64, f64, f64)> = None;
    for n in LEVELS {
        let model = chain_model(n);
        let ops = compile(&model, CompileOptions::default()).op_count();
        let (wall, cpu) = timed(|| {
            divan::black_box(analyse(&model, &Options::default()));
        });
        let per = |d: Duration| d.as_secs_f64() / n as f64;
        let now = (per(wall), per(cpu), ops as f64 / n as f64);
        let ratio = last.map_or(String::new(), |(w, c, o)| {
            format!("{:.2}, {:.2}, {:.3}", now.0 / w, now.1 / c, now.2 / o)
        });
        println!(
            "{n:>6} {ops:>9} {:>10.2} {:>10.1} µs {:>9.1} µs   {ratio}",
            now.2,
            now.0 * 1e6,
            now.1 * 1e6
        );
        last = Some(now);
    }
}

#[divan::bench(args = LEVELS, sample_count = 5, sample_size = 1)]
fn chain_compile(bencher: divan::Bencher, n: usize) {
    let model = chain_model(n);
    bencher.bench(|| compile(&model, CompileOptions::default()));
}

#[divan::bench(args = LEVELS, sample_count = 2, sample_size = 1)]
fn chain_check(bencher: divan::Bencher, n: usize) {
    let model = chain_model(n);
    bencher.bench(|| analyse(&model, &Options::default()));
}

/// A ring of `n` behaviours: each moves `x` up and steps forward at `x >= 1` (resetting it),
/// and steps back on a timer; every pair of neighbours switches both ways.
fn generate(n: usize) -> String {
    let mut s = String::from("automaton ring\n\nvar x: real = 0 in [0, 2]\n\n");
    for i in 0..n {
        s.push_str(&format!(
            "behaviour b{i} {{ der x = {}\n invariant x <= 1.5 }}\n",
            1 + i % 3
        ));
    }
    s.push_str("\ninitial b0\n\n");
    for i in 0..n {
        let next = (i + 1) % n;
        let prev = (i + n - 1) % n;
        s.push_str(&format!("b{i} -> b{next} when x >= 1 do x := 0\n"));
        s.push_str(&format!("b{i} -> b{prev} when dwell >= 2 and x < 0.5\n"));
    }
    s
}

#[divan::bench(args = [10, 100, 1000], sample_count = 2, sample_size = 1)]
fn check(bencher: divan::Bencher, n: usize) {
    let src = generate(n);
    let loaded = hexa::load(&src, &[]);
    let model = loaded
        .model
        .expect("the generated automaton is well-formed");
    bencher.bench(|| analyse(&model, &Options::default()));
}
