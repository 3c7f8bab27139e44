//! The unified diff of `hexa fmt --check` (`hexa::diag::unified_diff`) on two texts whose every
//! line differs (`param pI=I` against `param pI = I`, 16 bytes a line), against `similar`'s
//! Myers line diff (what it was), in the same run.
//!
//! Before divan's samples, `main` times each size once and prints wall and CPU time (the
//! process's, by `getrusage`: `benches/shared/cpu.rs`), the ratio of Myers to the diff, and the
//! diff's growth from one size to the next (linear: the ratio of the sizes). Myers is timed up
//! to 1 MB only: its time grows with the square of the size (a minute at 1 MB).
//!
//! `cargo bench --bench diff`.

use divan::{black_box, Bencher};
use std::time::Duration;

#[path = "shared/cpu.rs"]
mod cpu;

/// The texts' sizes `main` times, MB, and those it times Myers at too.
const REPORT_MB: [f64; 4] = [0.25, 1.0, 5.0, 50.0];
const MYERS_MB: [f64; 2] = [0.25, 1.0];
/// The sizes of divan's samples, MB (Myers' at 1 MB take a minute each).
const SAMPLE_MB: [f64; 2] = [1.0, 5.0];
const SAMPLE_MYERS_MB: [f64; 1] = [0.25];

fn main() {
    report();
    divan::main();
}

/// Two texts of about `mb` MB whose every line differs.
fn texts(mb: f64) -> (String, String) {
    let lines = (mb * 1e6 / 16.0) as usize;
    let old = (0..lines).map(|i| format!("param p{i}={i}\n")).collect();
    let new = (0..lines).map(|i| format!("param p{i} = {i}\n")).collect();
    (old, new)
}

fn myers(old: &str, new: &str) -> String {
    similar::TextDiff::from_lines(old, new)
        .unified_diff()
        .context_radius(3)
        .header("a/f.ha", "b/f.ha")
        .to_string()
}

fn report() {
    let mut ours = Vec::new();
    for mb in &REPORT_MB {
        let (old, new) = texts(*mb);
        let (wall, cpu) = cpu::time(|| hexa::diag::unified_diff("f.ha", &old, &new));
        let theirs = MYERS_MB
            .contains(mb)
            .then(|| cpu::time(|| myers(&old, &new)));
        let mut line = format!(
            "diff of {mb} MB, every line changed: {:.3} s wall, {:.3} s CPU",
            wall.as_secs_f64(),
            cpu.as_secs_f64()
        );
        if let Some((w, c)) = theirs {
            line.push_str(&format!(
                "; Myers {:.3} s wall, {:.3} s CPU: {:.1}x the diff's wall time, {:.1}x its CPU time",
                w.as_secs_f64(),
                c.as_secs_f64(),
                w.as_secs_f64() / wall.as_secs_f64(),
                c.as_secs_f64() / cpu.as_secs_f64().max(1e-9)
            ));
        }
        if let Some((last_mb, last_cpu)) = ours.last() {
            line.push_str(&format!(
                "; {:.1}x the CPU time of {last_mb} MB for {:.1}x the size",
                cpu.as_secs_f64() / f64::max(1e-9, Duration::as_secs_f64(last_cpu)),
                mb / last_mb
            ));
        }
        println!("{line}");
        ours.push((*mb, cpu));
    }
}

#[divan::bench(args = SAMPLE_MB, sample_count = 3, sample_size = 1)]
fn unified_diff(b: Bencher, mb: f64) {
    let (old, new) = texts(mb);
    b.bench(|| hexa::diag::unified_diff("f.ha", black_box(&old), black_box(&new)));
}

#[divan::bench(args = SAMPLE_MYERS_MB, sample_count = 3, sample_size = 1)]
fn similar_myers(b: Bencher, mb: f64) {
    let (old, new) = texts(mb);
    b.bench(|| myers(black_box(&old), black_box(&new)));
}
