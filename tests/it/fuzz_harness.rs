//! What each fuzz target does with its input, as plain functions: the targets in `fuzz/` call
//! them (through `#[path]`), and `fuzz_regressions` replays the crashes they found and the seed
//! corpora through the very same code.
//!
//! A target's input is a byte string. A clean error (a finding, a run that stops with an error, a
//! scenario error) is a fine outcome; only a panic, an abort or a hang is a crash.

use super::random_automaton::{self, Kind};
use hexa::config::{Config, Render, Request, Setting, Sources};
use hexa::exec::named::Named;
use hexa::exec::{Discard, End, Executor, NoPlant, Options};
use hexa::world::scenario::Scenario;
use hexa::{analyse, CheckOptions};
use hexa::{compile, CompileOptions};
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
        let g = hexa::BehaviourGraph::new(m);
        let _ = (g.to_dot(m), g.to_json(m));
    }
}

/// A configuration's findings as `hexa check` and `hexa run` print them, both ways.
fn config_outputs(config: &Config, sources: &Sources<'_>) {
    for how in [Render::Human { color: false }, Render::Json] {
        let _ = sources.render(config, &config.loaded.diagnostics, how, |_| true);
    }
}

/// Target `front`: parse and check arbitrary text (`hexa::load`), render what it found.
pub fn front(data: &[u8]) {
    let src = text(data);
    let loaded = hexa::load(&src, &overrides(&src));
    front_outputs(&loaded, &src);
}

/// The analysis options of the `check` target: a small budget and short confirming runs.
pub fn check_options() -> CheckOptions {
    CheckOptions {
        budget: 60,
        samples: 4,
        horizon_s: 2.0,
        ..CheckOptions::default()
    }
}

/// Target `check`: `hexa check` on an automaton (its configuration, then the analysis when the
/// file has no errors), with what it prints: the findings, the searches left open, the graph.
pub fn check(data: &[u8]) {
    let src = automaton_source(data);
    let set = overrides(&src);
    let request = Request {
        automaton: &src,
        set: &set,
        ..Request::default()
    };
    let Ok(mut config) = Config::resolve(&request) else {
        return;
    };
    if let (Some(m), false) = (&config.loaded.model, config.loaded.has_errors()) {
        let options = CheckOptions {
            dt_s: config.dt.value,
            ..check_options()
        };
        let report = analyse(m, &options);
        for s in &report.searches {
            let _ = (s.to_string(), s.denied());
        }
        config.loaded.diagnostics.extend(report.diagnostics);
    }
    let sources = Sources {
        automaton: ("fuzz.ha", &src),
        scenario: None,
        verbose: false,
    };
    config_outputs(&config, &sources);
    front_outputs(&config.loaded, &src);
}

/// The scenarios a robot automaton runs in, in the `run` target.
const SCENARIOS: [&str; 4] = [
    hexa::world::scenario::SIM1_TOML,
    include_str!("../../examples/scenarios/sim2.toml"),
    include_str!("../../examples/scenarios/maze.toml"),
    include_str!("../../examples/scenarios/deadlock.toml"),
];

/// The most events a step of the `run` target may have.
const MAX_EVENTS_PER_STEP: u32 = 1000;

/// The run set-up of the `run` target, chosen by the input's last byte: 0.05 s of simulated
/// time in steps of 0.01, 0.001, 0.02 or 0.05 s (at most 50 steps), at most 64 or 2 jumps at
/// an instant (and at most [`MAX_EVENTS_PER_STEP`] events a step), and the scenario of a robot
/// automaton.
pub fn run_setup(data: &[u8]) -> Request<'static> {
    let b = data.last().copied().unwrap_or(0) as usize;
    let max_jumps = Named::MaxJumps([64, 2][(b >> 2) % 2]);
    Request {
        scenario: Some(SCENARIOS[(b >> 3) % SCENARIOS.len()]),
        default_world: true,
        dt: Some(Setting::command_line(
            "--dt",
            [0.01, 0.001, 0.02, 0.05][b % 4],
        )),
        until: Some(Setting::command_line("--until", 0.05)),
        exec: vec![Setting::command_line("--max-jumps", max_jumps)],
        ..Request::default()
    }
}

/// Target `run`: `hexa run --scenario S --dt DT --until 0.05` on an automaton that checks clean,
/// closed or, when it uses ports, in one of the example scenarios; what it prints of the end.
pub fn run(data: &[u8]) {
    let src = automaton_source(data);
    let set = overrides(&src);
    let request = run_setup(data);
    let request = Request {
        automaton: &src,
        set: &set,
        ..request
    };
    let Ok(config) = Config::resolve(&request) else {
        return;
    };
    config_outputs(
        &config,
        &Sources {
            automaton: ("fuzz.ha", &src),
            scenario: request.scenario.map(|s| ("fuzz.toml", s)),
            verbose: false,
        },
    );
    if config.outcome(false) != hexa::Outcome::Clean {
        return;
    }
    let Some(model) = config.model() else {
        return;
    };
    let options = Options {
        max_events_per_step: MAX_EVENTS_PER_STEP,
        ..config.options()
    };
    let code = compile(model, CompileOptions::default());
    let summary = match config.robot_scenario() {
        Some(s) => {
            let Ok((plant, state)) = hexa::sim::prepare(s, options.dt_s) else {
                return;
            };
            match Executor::new(model, &code, &plant, state, options) {
                Ok(ex) => ex.run(&mut Discard),
                Err(_) => return,
            }
        }
        None => match Executor::new(model, &code, &NoPlant, (), options) {
            Ok(ex) => ex.run(&mut Discard),
            Err(_) => return,
        },
    };
    // What `hexa run` prints of a failed run.
    if let End::Error(e) = &summary.end {
        let _ = e.message(model);
    }
}

/// The most obstacle points the `scenario` target builds a map of: the R-tree of the largest maps
/// a scenario may have (`MAX_OBSTACLE_POINTS`) takes seconds by design (`benches/sensing.rs`).
const MAX_MAP_POINTS: usize = 100_000;

/// The automaton the `scenario` target runs a scenario's configuration for.
const NAVIGATION: &str = include_str!("../../automata/navigation.ha");

/// Target `scenario`: read arbitrary text as a scenario file; a scenario that reads writes back
/// to the same scenario (`to_toml` promises it), configures a run of the navigation automaton
/// (`hexa run automata/navigation.ha --scenario S`: its `[params]`, `dt`, `duration`) and sets
/// up the robot plant (or says why it cannot); an error renders with its line.
pub fn scenario(data: &[u8]) {
    let src = text(data);
    match Scenario::from_toml(&src) {
        Ok(s) => {
            let again = Scenario::from_toml(&s.to_toml());
            assert_eq!(again.as_ref(), Ok(&s), "to_toml does not read back");
            let request = Request {
                automaton: NAVIGATION,
                scenario: Some(&src),
                default_world: true,
                ..Request::default()
            };
            let sources = Sources {
                automaton: ("navigation.ha", NAVIGATION),
                scenario: Some(("fuzz.toml", &src)),
                verbose: false,
            };
            if let Ok(config) = Config::resolve(&request) {
                config_outputs(&config, &sources);
                let _ = config.options();
            }
            if s.point_count() <= MAX_MAP_POINTS {
                let _ = hexa::sim::prepare(&s, s.dt.unwrap_or(hexa::exec::DEFAULT_DT_S));
            }
        }
        Err(e) => {
            let _ = e.to_string();
            let _ = hexa::diag::render_human(&[e.to_diagnostic()], "fuzz.toml", &src, false);
        }
    }
}
