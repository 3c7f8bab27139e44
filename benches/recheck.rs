//! What the independent re-check of the proofs (`hexa_check::recheck`) costs against the
//! analysis that makes them: per file of `automata/`, `examples/findings/` and a few of
//! `tests/check/`, the fastest of five runs of `analyse` (which re-checks every claim) and of the
//! re-check alone on the same claims, wall and CPU time (rusage), and the re-check's share.
//!
//! Run with `cargo bench --bench recheck`.

use hexa_check::{analyse, recheck, Options};
use hexa_core::ir::{compile, CompileOptions};
use std::time::Duration;

#[path = "shared/cpu.rs"]
mod cpu;

fn timed(mut f: impl FnMut()) -> (Duration, Duration) {
    (0..5).map(|_| cpu::time(&mut f)).min().expect("five runs")
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["automata", "examples/findings", "tests/check"] {
        for e in std::fs::read_dir(root.join(dir)).expect("the corpus") {
            let p = e.expect("a file").path();
            if p.extension().is_some_and(|x| x == "ha") {
                files.push(p);
            }
        }
    }
    files.sort();
    println!("file                                  claims   analyse wall/cpu      re-check wall/cpu    share (cpu)");
    let (mut all_a, mut all_r) = (0.0, 0.0);
    for path in files {
        let src = std::fs::read_to_string(&path).expect("readable");
        let loaded = hexa::load(&src, &[]);
        let Some(model) = loaded.model.as_ref().filter(|_| !loaded.has_errors()) else {
            continue;
        };
        let report = analyse(model, &Options::default());
        let code = compile(model, CompileOptions::default());
        let (aw, ac) = timed(|| {
            divan::black_box(analyse(model, &Options::default()));
        });
        let (rw, rc) = timed(|| {
            divan::black_box(recheck::recheck(model, &code, &report.claims));
        });
        all_a += ac.as_secs_f64();
        all_r += rc.as_secs_f64();
        let name = path
            .strip_prefix(root)
            .unwrap_or(&path)
            .display()
            .to_string();
        println!(
            "{name:<38} {:>6} {:>9.1} / {:>7.1} ms {:>9.1} / {:>7.1} ms   {:>5.1} %",
            report.claims.len(),
            aw.as_secs_f64() * 1e3,
            ac.as_secs_f64() * 1e3,
            rw.as_secs_f64() * 1e3,
            rc.as_secs_f64() * 1e3,
            100.0 * rc.as_secs_f64() / ac.as_secs_f64()
        );
    }
    println!(
        "all files: the re-check is {:.1} % of the analysis's CPU time",
        100.0 * all_r / all_a
    );
}
