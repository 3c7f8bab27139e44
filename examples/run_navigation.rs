//! Loads, checks, compiles and runs an automaton through the library API: the paper's navigation
//! automaton on its simulation I, printing each transition and the end of the run.
//!
//! `cargo run --example run_navigation [FILE.ha [SCENARIO.toml]]`

use hexa::exec::{Event, Observer};
use hexa::ir::{compile, CompileOptions};
use hexa::sim::{run_scenario, scenario_options, PlantState};
use hexa::world::scenario::Scenario;

/// Prints the transitions as they happen.
struct Transitions<'m>(&'m hexa::sema::model::Model);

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
    let scenario = match args.next() {
        Some(p) => Scenario::from_toml(&std::fs::read_to_string(p)?).map_err(|e| e.to_string())?,
        None => Scenario::default_sim1()?,
    };
    let src = std::fs::read_to_string(&path)?;
    // The scenario's `[params]` override the automaton's parameters, as in `hexa run`.
    let loaded = hexa::load(&src, &hexa::sim::scenario_overrides(&scenario));
    if loaded.has_errors() {
        eprint!(
            "{}",
            hexa::diag::render_human(&loaded.diagnostics, &path, &src, false)
        );
        return Err("the automaton has errors".into());
    }
    let model = loaded.model.ok_or("no model")?;
    let code = compile(&model, CompileOptions::default());
    let (_, summary) = run_scenario(
        &model,
        &code,
        &scenario,
        scenario_options(&scenario),
        &mut Transitions(&model),
    )?;
    println!(
        "ended: {:?} at t = {:.3} s after {} steps",
        summary.end, summary.t_end_s, summary.steps
    );
    Ok(())
}
