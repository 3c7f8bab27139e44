//! `hexa check --suggest`: the hysteresis band suggested for each chattering automaton of
//! `tests/check/` and `automata/`, and its check.

use crate::cli::run;
use hexa::diag::Code;
use hexa_check::suggest::{self, Failed, NoBand, MARGIN};
use hexa_check::{self as analysis, Options};

fn root(rel: &str) -> String {
    format!("{}/{rel}", root!())
}

/// The file's text, its suggestions, and the patched text.
fn suggested(path: &str) -> (String, Vec<suggest::Suggestion>, String, Options) {
    let src = std::fs::read_to_string(crate::at(root(path))).unwrap();
    let loaded = hexa::load(&src, &[]);
    assert!(!loaded.has_errors(), "{path}");
    let options = Options::default();
    let report = analysis::analyse(loaded.model.as_ref().unwrap(), &options);
    let chattering = report
        .diagnostics
        .iter()
        .filter(|d| d.code == Code::Chattering)
        .count();
    assert!(chattering > 0, "{path} does not chatter");
    let patched = suggest::patch(&src, &report.suggestions);
    (src, report.suggestions, patched, options)
}

fn check_the_band(path: &str, pairs: usize) {
    let (src, suggestions, patched, options) = suggested(path);
    assert_eq!(suggestions.len(), pairs, "{path}: {suggestions:#?}");
    for s in &suggestions {
        assert!(s.refused.is_none(), "{path}: {:?}", s.refused);
        assert_eq!(s.edits.len(), 2);
        // δ: MARGIN times the smallest half-width one step cannot cross, rounded up to two
        // significant digits (at most 10 % more).
        let least = s.rate_per_s * s.dt_s / 2.0;
        assert!(
            s.delta >= MARGIN * least && s.delta <= 1.1 * MARGIN * least,
            "{path}: δ = {} for r·dt/2 = {least}",
            s.delta
        );
    }
    assert_ne!(src, patched);
    // The pipeline: patched, loaded again as the file was, verified.
    let checked = suggest::check(&src, &suggestions, &options, |text| {
        Some(hexa::load(text, &[]))
    });
    assert_eq!(checked.patched, patched);
    assert_eq!(checked.usable, suggestions);
    checked
        .verdict
        .unwrap_or_else(|why| panic!("{path}: {why}\n{patched}"));
    // The diff replaces lines, each with a stricter guard.
    let diff = hexa::diag::unified_diff(path, &src, &patched);
    assert!(
        diff.starts_with(&format!("--- a/{path}\n+++ b/{path}\n@@ ")),
        "{diff}"
    );
    let minus = diff
        .lines()
        .filter(|l| l.starts_with("-") && !l.starts_with("---"));
    let plus = diff
        .lines()
        .filter(|l| l.starts_with("+") && !l.starts_with("+++"));
    assert_eq!(minus.count(), plus.count());
}

#[test]
fn hard_switch_gets_a_band_on_the_safety_circle_that_checks_clean() {
    check_the_band("examples/findings/hard_switch.ha", 1);
    let (_, s, patched, _) = suggested("examples/findings/hard_switch.ha");
    // |u| ≤ v0 = 0.05 m/s moves |e_oa| by at most 0.0005 m per 10 ms step.
    assert!((s[0].delta - 0.0005).abs() < 1e-12, "{}", s[0].delta);
    assert!(patched.contains("norm(e_oa) < d_o - 0.0005"), "{patched}");
    assert!(patched.contains("norm(e_oa) >= d_o + 0.0005"), "{patched}");
}

#[test]
fn each_chattering_automaton_of_the_corpus_gets_a_band_that_checks_clean() {
    check_the_band("tests/check/sign.ha", 1);
    check_the_band("tests/check/thermostat_no_hysteresis.ha", 1);
    // Three pairs; the corner finding goes with them.
    check_the_band("tests/check/corner.ha", 3);
}

#[test]
fn a_band_too_narrow_fails_its_check() {
    // Half the smallest half-width: a step crosses the band, and the run from the witness
    // switches ten times a step (a stay takes 2δ/r = dt/10). That is no chattering (the two
    // surfaces are apart, Filippov's condition holds at no switch), but the band fails.
    let (src, mut suggestions, _, options) = suggested("tests/check/sign.ha");
    let s = &mut suggestions[0];
    let narrow = s.rate_per_s * s.dt_s / 20.0;
    for e in &mut s.edits {
        e.text = e.text.replace("0.01", &format!("{narrow}"));
    }
    s.delta = narrow;
    let patched = suggest::patch(&src, &suggestions);
    assert!(patched.contains(&format!("{narrow}")), "{patched}");
    let model = hexa::load(&patched, &[]).model.unwrap();
    let why = suggest::verify(&model, &suggestions, &options).unwrap_err();
    assert!(
        matches!(&why, Failed::RunSwitchesEveryStep { edge, switches, steps }
            if edge == "pos -> neg" && *switches >= 5 * *steps),
        "{why:?}"
    );
    assert!(
        why.to_string().contains("narrower than one step's motion"),
        "{why}"
    );
}

#[test]
fn the_pipelines_verdicts_are_data() {
    let (src, suggestions, _, options) = suggested("tests/check/sign.ha");
    let reload_as = |text: &str| Some(hexa::load(text, &[]));
    // The patched text that does not configure, or does not type, as the file was.
    let checked = suggest::check(&src, &suggestions, &options, |_| None);
    assert_eq!(checked.verdict, Err(Failed::DoesNotLoad));
    let broken = |_: &str| Some(hexa::load("automaton broken\nbehaviour b {", &[]));
    let verdict = suggest::check(&src, &suggestions, &options, broken).verdict;
    assert_eq!(verdict, Err(Failed::Errors));
    let untyped = |text: &str| Some(hexa::load(&format!("{text}\nparam q = true + 1\n"), &[]));
    let verdict = suggest::check(&src, &suggestions, &options, untyped).verdict;
    assert_eq!(verdict, Err(Failed::Errors));
    // Every band refused: nothing to patch, nothing reloaded.
    let mut refused = suggestions.clone();
    refused[0].refused = Some(NoBand::NoPlace);
    let checked = suggest::check(&src, &refused, &options, |_| panic!("nothing to reload"));
    assert_eq!(
        (checked.verdict, checked.patched.as_str()),
        (Err(Failed::NoBand), src.as_str())
    );
    assert!(checked.usable.is_empty());
    // A patched automaton whose run from the witness fails.
    let fails = |text: &str| reload_as(&text.replace("der x = -1", "der x = -1 / 0"));
    let verdict = suggest::check(&src, &suggestions, &options, fails).verdict;
    assert!(
        matches!(&verdict, Err(Failed::RunFailed { edge, .. }) if *edge == suggestions[0].edges[0]),
        "{verdict:?}"
    );
}

#[test]
fn a_comparison_in_a_shared_definition_is_not_edited() {
    let src = "automaton shared\nvar x: real = 1 in [-2, 2]\nguard below = x < 0\nbehaviour pos { der x = -1 }\nbehaviour neg { der x = 1 }\ninitial pos\npos -> neg when below\nneg -> pos when x > 0\n";
    let loaded = hexa::load(src, &[]);
    let report = analysis::analyse(loaded.model.as_ref().unwrap(), &Options::default());
    assert_eq!(report.suggestions.len(), 1);
    let why = report.suggestions[0].refused.as_ref().expect("refused");
    assert_eq!(
        why,
        &NoBand::Shared {
            edge: "pos -> neg".into()
        }
    );
    assert!(why.to_string().contains("outside its guard"), "{why}");
    assert_eq!(suggest::patch(src, &report.suggestions), src);
}

#[test]
fn hexa_check_suggest_prints_the_diff_and_writes_the_patched_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sign.ha");
    let file = file.to_str().unwrap();
    let (code, stdout, stderr) = run(&[
        "check",
        "tests/check/sign.ha",
        "--suggest",
        "--suggest-write",
        file,
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("-pos -> neg when x < 0\n"), "{stdout}");
    assert!(stdout.contains("+pos -> neg when x < -0.01\n"), "{stdout}");
    assert!(stdout.contains("+neg -> pos when x > 0.01\n"), "{stdout}");
    assert!(stderr.contains("suggestion checked"), "{stderr}");
    // The written automaton checks free of chattering.
    let (code, stdout, _) = run(&["check", "--format", "json", file]);
    assert!(!stdout.contains("\"chattering\""), "{stdout}");
    assert_eq!(code, 0);
    // JSON: one suggestion object with its band.
    let (_, stdout, _) = run(&[
        "check",
        "tests/check/sign.ha",
        "--suggest",
        "--format",
        "json",
    ]);
    let line = stdout
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .find(|v| v["kind"] == "suggestion")
        .expect("a suggestion object");
    assert_eq!(line["shown"], true);
    assert_eq!(line["bands"][0]["delta"], 0.01);
    assert!(line["diff"].as_str().unwrap().contains("x < -0.01"));
    // Two files and one --suggest-write: refused.
    let (code, _, _) = run(&[
        "check",
        "tests/check/sign.ha",
        "examples/findings/hard_switch.ha",
        "--suggest-write",
        file,
    ]);
    assert_eq!(code, 2);
}

#[test]
fn hexa_check_suggest_says_why_a_band_is_not_shown() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("shared.ha");
    std::fs::write(
        &file,
        "automaton shared\nvar x: real = 1 in [-2, 2]\nguard below = x < 0\nbehaviour pos { der x = -1 }\nbehaviour neg { der x = 1 }\ninitial pos\npos -> neg when below\nneg -> pos when x > 0\n",
    )
    .unwrap();
    let name = file.to_str().unwrap();
    let out = crate::cli::hexa()
        .args(["check", name, "--suggest"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.stdout.is_empty(), "no diff");
    assert!(
        err.contains(&format!("{name}: suggestion: no band between `pos` and `neg`: the comparison `pos -> neg` switches on is written outside its guard"))
            && err.contains(&format!("{name}: suggestion not shown: it fails its check: no chattering finding has a band to suggest")),
        "{err}"
    );
    let json = crate::cli::hexa()
        .args(["check", name, "--suggest", "--format", "json"])
        .output()
        .unwrap();
    let line = String::from_utf8_lossy(&json.stdout)
        .lines()
        .find(|l| l.contains("\"suggestion\""))
        .map(str::to_string)
        .expect("a suggestion object");
    let v: serde_json::Value = serde_json::from_str(&line).unwrap();
    assert_eq!(v["shown"], false);
    assert_eq!(v["why_not"], "no chattering finding has a band to suggest");
    assert!(v["bands"][0]["refused"]
        .as_str()
        .unwrap()
        .contains("outside its guard"));
}
