//! Loads, checks, compiles and runs an automaton through the library API: the paper's navigation
//! automaton on its simulation I, printing each transition and the end of the run.
//!
//! `cargo run --example run_navigation [FILE.ha [SCENARIO.toml]]`

use hexa::config::{Config, Render, Request, Sources};
use hexa::exec::{Event, Observer};
use hexa::sim::{run_scenario, PlantState};
use hexa::{compile, CompileOptions};

/// Prints the transitions as they happen.
struct Transitions<'m>(&'m hexa::Model);

impl Observer<PlantState> for Transitions<'_> {
    fn event(&mut self, e: &Event) {
        if let Event::Transition(t) = e {
            println!("{:8.3} s  {}", t.t_s, self.0.edge_label(t.edge));
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .unwrap_or_else(|| "automata/navigation.ha".into());
    let scenario_path = args.next();
    let src = std::fs::read_to_string(&path)?;
    let scenario = scenario_path
        .as_ref()
        .map(std::fs::read_to_string)
        .transpose()?;
    // As `hexa run` does: the scenario given, or the embedded simulation I, with its `[params]`
    // overriding the automaton's parameters.
    let config = Config::resolve(&Request {
        automaton: &src,
        scenario: scenario.as_deref(),
        default_world: true,
        ..Request::default()
    })?;
    let sources = Sources {
        automaton: (&path, &src),
        scenario: scenario_path.as_deref().zip(scenario.as_deref()),
        verbose: false,
    };
    let diagnostics = &config.loaded.diagnostics;
    eprint!(
        "{}",
        sources.render(&config, diagnostics, Render::Human { color: false }, |_| {
            true
        })
    );
    let (Some(model), Some(world)) = (config.model(), config.robot_scenario()) else {
        return Err("the automaton has errors, or drives no robot".into());
    };
    if config.loaded.has_errors() {
        return Err("the automaton has errors".into());
    }
    let code = compile(model, CompileOptions::default());
    let options = config.options();
    let (_, summary) = run_scenario(model, &code, world, options, &mut Transitions(model))?;
    println!(
        "ended: {:?} at t = {:.3} s after {} steps",
        summary.end, summary.t_end_s, summary.steps
    );
    Ok(())
}
