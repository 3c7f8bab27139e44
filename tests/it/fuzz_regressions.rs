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
        for e in std::fs::read_dir(crate::at(&dir)).unwrap_or_else(|e| panic!("{dir}: {e}")) {
            target(&std::fs::read(crate::at(e.unwrap().path())).unwrap());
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
    assert!(loaded
        .diagnostics
        .iter()
        .any(|d| d.code == hexa::diag::Code::Syntax));
    fuzz_harness::front(b"\xc3\x28automaton\xf0\x28\x8c\xbc");
}

// ---- crashes ------------------------------------------------------------------------------------

/// `check`: the interval sine and cosine of a thin interval around 10²⁰ looped forever (issue 8
/// "Hangs"): `k += 1.0` did not move `k` past 2⁵³ in `Interval::periodic`, reached through `cos`
/// and through `rotate` (its sine). Found by the `check` target; fixed in crates/hexa-core/src/interval.rs.
#[test]
fn fuzz_check_trigonometry_of_a_huge_thin_interval_ends() {
    fuzz_harness::check(
        b"automaton a\nvar x: real = 0\nbehaviour b { der x = cos(max(x, 1e20)) }\ninitial b\n",
    );
    fuzz_harness::check(
        b"automaton a\nvar x: real = 0\nbehaviour b { der x = angle(rotate([1, 0], max(x, 1e20))) }\ninitial b\n",
    );
}

// ---- found by the targets' grammar in the property tests ------------------------------------------

/// `hexa::load` gives a model, with its error, for a file whose vec2 parameter has no finite
/// value; sema gave that parameter the value `Real(NaN)`, and `ir::compile` panicked on its `.x`
/// ("sema types `.x` on vec2 only").
#[test]
fn fuzz_a_vec2_parameter_without_a_value_keeps_its_type() {
    let src = "automaton a\nparam k: vec2 = [1, 1] / 0\nvar x: real = 0\n\
               behaviour b { der x = k.x }\ninitial b\nb -> b when k.y > 0\n";
    let loaded = hexa::load(src, &[]);
    assert!(loaded.has_errors());
    let m = loaded.model.expect("a model with its error");
    assert_eq!(m.params[0].value.ty(), hexa_syntax::ast::Type::Vec2);
    let _ = hexa_core::ir::compile(&m, hexa_core::ir::CompileOptions::default());
}

/// `hexa::load` gives a model, with its `missing-output` error, for a behaviour that sets no
/// value for an output without a default; `ir::compile` on it panics ("sema guarantees every
/// output has a value or a default"). `hexa run` refuses such a model, but a library user who
/// compiles it gets a panic.
#[test]
fn fuzz_compiling_a_model_with_a_missing_output_does_not_panic() {
    let src = "automaton a\ninput p: vec2 from robot.reference\n\
               output v: vec2 to robot.reference_velocity\nbehaviour b { }\ninitial b\n";
    let loaded = hexa::load(src, &[]);
    assert!(loaded.has_errors());
    let m = loaded.model.expect("a model with its error");
    let _ = hexa_core::ir::compile(&m, hexa_core::ir::CompileOptions::default());
}
