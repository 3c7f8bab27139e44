//! What the fuzz targets (`fuzz/`, README "Fuzzing") found, kept as tests: each minimized input
//! replayed through the target's own code (`fuzz_harness`), which must end without a panic, an
//! abort or a hang. An input a target crashes on today is `#[ignore]`d with the crash and the area
//! that owns it; `cargo test -- --ignored fuzz_` runs them. The seed corpora are replayed too.

use crate::fuzz_harness;

/// What a fuzz target does with one input.
type Target = fn(&[u8]);

/// The targets by name, as `fuzz/run.sh` and `fuzz/corpus/` name them.
const TARGETS: [(&str, Target); 4] = [
    ("front", fuzz_harness::front),
    ("check", fuzz_harness::check),
    ("run", fuzz_harness::run),
    ("scenario", fuzz_harness::scenario),
];

#[test]
fn fuzz_seed_corpora_replay() {
    for (name, target) in TARGETS {
        let dir = format!("fuzz/corpus/{name}");
        let mut n = 0;
        for e in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{dir}: {e}")) {
            target(&std::fs::read(e.unwrap().path()).unwrap());
            n += 1;
        }
        assert!(n > 0, "{dir} is empty");
    }
}

#[test]
fn fuzz_inputs_that_are_not_utf8_are_read_as_text() {
    // The harness hands the library text; invalid bytes become U+FFFD and a syntax error.
    let loaded = hexa::load(&fuzz_harness::text(b"automaton a\xff\n"), &[]);
    assert!(loaded.model.is_none());
    assert!(loaded.diagnostics.iter().any(|d| d.code == "syntax"));
    fuzz_harness::front(b"\xc3\x28automaton\xf0\x28\x8c\xbc");
}

// ---- crashes ------------------------------------------------------------------------------------

/// `check`: the interval sine and cosine of a thin interval around 10²⁰ loop forever (issue 8
/// "Hangs"): `k += 1.0` does not move `k` past 2⁵³ (`Interval::periodic` in
/// src/analysis/interval.rs), reached through `cos` and through `rotate` (its sine).
#[test]
#[ignore = "fuzz crash: hang in interval sin/cos of a huge thin interval, owned by the checker (src/analysis)"]
fn fuzz_check_trigonometry_of_a_huge_thin_interval_ends() {
    fuzz_harness::check(
        b"automaton a\nvar x: real = 0\nbehaviour b { der x = cos(max(x, 1e20)) }\ninitial b\n",
    );
    fuzz_harness::check(
        b"automaton a\nvar x: real = 0\nbehaviour b { der x = angle(rotate([1, 0], max(x, 1e20))) }\ninitial b\n",
    );
}
