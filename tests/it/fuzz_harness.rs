//! What each fuzz target does with its input, as plain functions: the targets in `fuzz/` call
//! them (through `#[path]`), and `fuzz_regressions` replays the crashes they found and the seed
//! corpora through the very same code.
//!
//! A target's input is a byte string. A clean error (a finding, a run that stops with an error, a
//! scenario error) is a fine outcome; only a panic, an abort or a hang is a crash.

use super::random_automaton::{self, Kind};
use hexa::analysis;
use hexa::exec::{Discard, End, Executor, NoPlant, Options};
use hexa::ir::{compile, CompileOptions};
use hexa::world::scenario::Scenario;
use std::borrow::Cow;

/// The input as text: itself when it is UTF-8, otherwise with each invalid sequence replaced by
/// U+FFFD (the file reader refuses such a file; the library only ever sees text).
pub fn text(data: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(data)
}

/// The `--set` overrides a fuzz input carries: lines `//set NAME=VALUE` (comments to the parser).
pub fn overrides(src: &str) -> Vec<hexa::Override> {
    src.lines()
        .filter_map(|l| l.strip_prefix("//set "))
        .filter_map(|s| s.parse().ok())
        .collect()
}

/// The automaton a `check` or `run` input stands for: the input itself when it is the text of a
/// `.ha` file (it begins with `automaton` or a comment: the seed files and their mutations),
/// otherwise the random automaton its bytes describe, closed or robot by the first byte.
pub fn automaton_source(data: &[u8]) -> String {
    match std::str::from_utf8(data) {
        Ok(s) if s.starts_with("automaton") || s.starts_with("//") => s.to_string(),
        _ => {
            let (kind, rest) = match data.split_first() {
                Some((b, rest)) if b % 2 == 1 => (Kind::Robot, rest),
                Some((_, rest)) => (Kind::Closed, rest),
                None => (Kind::Closed, data),
            };
            random_automaton::automaton(rest, kind)
        }
    }
}

/// Everything the front end gives a user: the findings rendered both ways, and the graph's DOT
/// and JSON when there is a model.
fn front_outputs(loaded: &hexa::Loaded, src: &str) {
    let _ = hexa::diag::render_human(&loaded.diagnostics, "fuzz.ha", src, false);
    let _ = hexa::diag::render_json(&loaded.diagnostics, "fuzz.ha", src);
    if let Some(m) = &loaded.model {
        let g = hexa::graph::BehaviourGraph::new(m);
        let _ = (g.to_dot(m), g.to_json(m));
    }
}

/// Target `front`: parse and check arbitrary text (`hexa::load`), render what it found.
pub fn front(data: &[u8]) {
    let src = text(data);
    let loaded = hexa::load(&src, &overrides(&src));
    front_outputs(&loaded, &src);
}

/// The analysis options of the `check` target: a small budget and short confirming runs.
pub fn check_options() -> analysis::Options {
    analysis::Options {
        budget: 60,
        samples: 4,
        horizon_s: 2.0,
        ..analysis::Options::default()
    }
}

/// Target `check`: `hexa check` on an automaton, the analysis included.
pub fn check(data: &[u8]) {
    let src = automaton_source(data);
    let mut loaded = hexa::load(&src, &overrides(&src));
    if let (Some(m), false) = (&loaded.model, loaded.has_errors()) {
        let report = analysis::analyse(m, &check_options());
        loaded.diagnostics.extend(report.diagnostics);
    }
    front_outputs(&loaded, &src);
}

/// The scenarios a robot automaton runs on in the `run` target.
const SCENARIOS: [&str; 4] = [
    hexa::world::scenario::SIM1_TOML,
    include_str!("../../examples/scenarios/sim2.toml"),
    include_str!("../../examples/scenarios/maze.toml"),
    include_str!("../../examples/scenarios/deadlock.toml"),
];

/// The run set-up of the `run` target, chosen by the input's last byte: 0.05 s of simulated
/// time in steps of 0.01, 0.001, 0.02 or 0.05 s (at most 50 steps), at most 64 or 2 jumps at
/// an instant, at most 1,000 events a step, and the scenario of a robot automaton.
pub fn run_setup(data: &[u8]) -> (Options, &'static str) {
    let b = data.last().copied().unwrap_or(0) as usize;
    let options = Options {
        dt_s: [0.01, 0.001, 0.02, 0.05][b % 4],
        until_s: 0.05,
        max_jumps: [64, 2][(b >> 2) % 2],
        max_events_per_step: 1000,
        ..Options::default()
    };
    (options, SCENARIOS[(b >> 3) % SCENARIOS.len()])
}

/// Target `run`: `hexa run` on an automaton that checks clean, closed or, when it uses ports, on
/// one of the example scenarios (its world and robot; its `[params]` name the navigation
/// automaton's parameters and are not applied), for a short time.
pub fn run(data: &[u8]) {
    let src = automaton_source(data);
    let loaded = hexa::load(&src, &overrides(&src));
    if loaded.outcome(false) != hexa::Outcome::Clean {
        return;
    }
    let Some(model) = loaded.model else { return };
    let code = compile(&model, CompileOptions::default());
    let (options, scenario) = run_setup(data);
    let summary = if model.inputs.is_empty() && model.outputs.is_empty() {
        match Executor::new(&model, &code, &NoPlant, (), options) {
            Ok(ex) => ex.run(&mut Discard),
            Err(e) => {
                let _ = e.message(&model);
                return;
            }
        }
    } else {
        let scenario = Scenario::from_toml(scenario).expect("the example scenarios read");
        match hexa::sim::run_scenario(&model, &code, &scenario, options, &mut Discard) {
            Ok((_, summary)) => summary,
            Err(e) => {
                let _ = e.to_string();
                return;
            }
        }
    };
    // What `hexa run` prints of a failed run.
    if let End::Error(e) = &summary.end {
        let _ = e.message(&model);
    }
}

/// The most obstacle points the `scenario` target builds a map of: the R-tree of the largest maps
/// a scenario may have (`MAX_OBSTACLE_POINTS`) takes seconds by design (`benches/sensing.rs`).
const MAX_MAP_POINTS: usize = 100_000;

/// Target `scenario`: read arbitrary text as a scenario file; a scenario that reads writes back
/// to the same scenario (`to_toml` promises it) and sets up the robot plant (or says why it
/// cannot); an error renders with its line.
pub fn scenario(data: &[u8]) {
    let src = text(data);
    match Scenario::from_toml(&src) {
        Ok(s) => {
            let again = Scenario::from_toml(&s.to_toml());
            assert_eq!(again.as_ref(), Ok(&s), "to_toml does not read back");
            if s.point_count() <= MAX_MAP_POINTS {
                let _ = hexa::sim::prepare(&s, s.dt);
            }
        }
        Err(e) => {
            let _ = e.to_string();
            let _ = hexa::diag::render_human(&[e.to_diagnostic()], "fuzz.toml", &src, false);
        }
    }
}
