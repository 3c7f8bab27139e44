//! How the analysis time grows with the automaton: generated automata of 10, 100 and 1,000
//! behaviours (a ring with forward and backward edges, timers and a hysteresis variable), every
//! analysis and confirming run included.

use hexa_check::{analyse, Options};

fn main() {
    divan::main();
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
