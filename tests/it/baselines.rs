//! The baseline behaviour sets of `automata/` (Bug0, Bug2, a potential field, a wall follower):
//! each loads, checks without an error or a warning (what `hexa check --deny warnings` asks),
//! and reaches the goal of simulation I, the open world of two point obstacles.

use hexa::config::{Config, Request};
use hexa::exec::{End, Options, Sequence};
use hexa::sim::run_scenario;
use hexa::CheckOptions;
use hexa::{compile, CompileOptions};

pub const BASELINES: [&str; 4] = ["bug0", "bug2", "potential_field", "wall_follower"];

fn root(rel: &str) -> String {
    format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// The configuration of `automata/NAME.ha` on `examples/scenarios/SCENARIO.toml`.
pub fn config(name: &str, scenario: &str) -> Config {
    let src = std::fs::read_to_string(root(&format!("automata/{name}.ha"))).unwrap();
    let text =
        std::fs::read_to_string(root(&format!("examples/scenarios/{scenario}.toml"))).unwrap();
    Config::resolve(&Request {
        automaton: &src,
        scenario: Some(&text),
        default_world: true,
        ..Request::default()
    })
    .unwrap()
}

#[test]
fn baselines_load_and_check_clean() {
    for name in BASELINES {
        let src = std::fs::read_to_string(root(&format!("automata/{name}.ha"))).unwrap();
        let loaded = hexa::load(&src, &[]);
        // Every diagnostic is a warning or an error: none may be left.
        assert!(
            loaded.diagnostics.is_empty(),
            "{name}: {:#?}",
            loaded.diagnostics
        );
        let report = hexa::analyse(loaded.model.as_ref().unwrap(), &CheckOptions::default());
        assert!(
            report.diagnostics.is_empty(),
            "{name}: {:#?}",
            report.diagnostics
        );
    }
}

#[test]
fn baselines_reach_the_goal_of_simulation_one() {
    for name in BASELINES {
        let config = config(name, "sim1");
        let model = config.model().unwrap();
        let code = compile(model, CompileOptions::default());
        let options = config.options(Options::default()).unwrap();
        let mut seq = Sequence::new(model.initial, 0.0);
        let s = config.robot_scenario().unwrap();
        let (_, summary) = run_scenario(model, &code, s, options, &mut seq).unwrap();
        let End::AtRest(b) = summary.end else {
            panic!("{name}: ended {:?}", summary.end);
        };
        assert_eq!(model.behaviours[b.index()].name, "arrived", "{name}");
        assert!(summary.stall.is_none(), "{name}");
    }
}
