//! The baseline behaviour sets of `automata/` (Bug0, Bug2, a potential field, a wall follower):
//! each loads, checks without an error or a warning (what `hexa check --deny warnings` asks),
//! and reaches the goal of simulation I, the open world of two point obstacles; and the failure of
//! navigation.ha in a concave corner (`examples/scenarios/corner.toml`) that navigation_plus.ha
//! fixes, reaching every goal navigation.ha reaches too; and the end of a wall the other way
//! (`examples/scenarios/wall_end.toml`), where navigation_plus.ha turns back on its leash.

use hexa::config::{Config, Request};
use hexa::exec::{End, Sequence, Summary};
use hexa::sim::run_scenario;
use hexa::CheckOptions;
use hexa::{compile, CompileOptions};

pub const BASELINES: [&str; 4] = ["bug0", "bug2", "potential_field", "wall_follower"];

fn root(rel: &str) -> String {
    format!("{}/{rel}", root!())
}

/// The configuration of `automata/NAME.ha` on `examples/scenarios/SCENARIO.toml`.
pub fn config(name: &str, scenario: &str) -> Config {
    config_with(name, scenario, &[])
}

/// `config` with parameter overrides (`--set`).
fn config_with(name: &str, scenario: &str, set: &[hexa::Override]) -> Config {
    let src = std::fs::read_to_string(crate::at(root(&format!("automata/{name}.ha")))).unwrap();
    let text = std::fs::read_to_string(crate::at(root(&format!(
        "examples/scenarios/{scenario}.toml"
    ))))
    .unwrap();
    Config::resolve(&Request {
        automaton: &src,
        scenario: Some(&text),
        default_world: true,
        set,
        ..Request::default()
    })
    .unwrap()
}

/// `src` loads and checks (default options) without a diagnostic: every diagnostic is a
/// warning or an error, and none may be left.
pub fn assert_checks_clean(name: &str, src: &str) {
    let loaded = hexa::load(src, &[]);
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

/// Runs `config` on its scenario and asserts that it comes to rest in `arrived`; its summary.
pub fn assert_arrives(name: &str, config: &Config) -> Summary {
    let model = config.model().unwrap();
    let code = compile(model, CompileOptions::default());
    let options = config.options();
    let mut seq = Sequence::new(model.initial, 0.0);
    let s = config.robot_scenario().unwrap();
    let (_, summary) = run_scenario(model, &code, s, options, &mut seq).unwrap();
    let End::AtRest(b) = summary.end else {
        panic!("{name}: ended {:?}", summary.end);
    };
    assert_eq!(model.behaviours[b.index()].name, "arrived", "{name}");
    summary
}

#[test]
fn baselines_load_and_check_clean() {
    for name in BASELINES {
        let src = std::fs::read_to_string(crate::at(root(&format!("automata/{name}.ha")))).unwrap();
        assert_checks_clean(name, &src);
    }
}

#[test]
fn baselines_reach_the_goal_of_simulation_one() {
    for name in BASELINES {
        let summary = assert_arrives(name, &config(name, "sim1"));
        assert!(summary.stall.is_none(), "{name}");
    }
}

/// The farthest the CoG got from where it started, m, and how a run of `automata/NAME.ha` on
/// `examples/scenarios/SCENARIO.toml` ended (the behaviour's name when at rest).
fn excursion(name: &str, scenario: &str, until_s: Option<f64>) -> (f64, String, u64) {
    excursion_with(name, scenario, until_s, &[])
}

/// `excursion` with parameter overrides (`--set`).
fn excursion_with(
    name: &str,
    scenario: &str,
    until_s: Option<f64>,
    set: &[&str],
) -> (f64, String, u64) {
    struct Far {
        start: Option<[f64; 2]>,
        max_m: f64,
    }
    impl hexa::exec::Observer<hexa::sim::PlantState> for Far {
        fn record(&mut self, r: &hexa::exec::Record<'_, hexa::sim::PlantState>) {
            let p = r.plant.robot.pose;
            let s = *self.start.get_or_insert([p.x_m, p.y_m]);
            self.max_m = self.max_m.max((p.x_m - s[0]).hypot(p.y_m - s[1]));
        }
    }
    let set: Vec<_> = set.iter().map(|s| s.parse().unwrap()).collect();
    let config = config_with(name, scenario, &set);
    let model = config.model().unwrap();
    let code = compile(model, CompileOptions::default());
    let mut options = config.options();
    if let Some(u) = until_s {
        options.until_s = u;
    }
    let mut far = Far {
        start: None,
        max_m: 0.0,
    };
    let s = config.robot_scenario().unwrap();
    let (_, summary) = run_scenario(model, &code, s, options, &mut far).unwrap();
    let end = match summary.end {
        End::AtRest(b) => model.behaviours[b.index()].name.clone(),
        End::TimeLimit => "time limit".into(),
        other => format!("{other:?}"),
    };
    let switches = summary.switches.iter().sum();
    (far.max_m, end, switches)
}

#[test]
fn the_papers_navigation_is_pinned_in_a_concave_corner_and_settling_gets_it_out() {
    // The paper's automaton (`settle = 0`), 100 s of the corner: thousands of switches, the CoG
    // never 0.3 m from where it began.
    let (far, end, switches) = excursion_with("navigation", "corner", Some(100.0), &["settle=0"]);
    assert_eq!(end, "time limit");
    assert!(switches > 1000, "{switches} switches");
    assert!(far < 0.3, "the CoG got {far} m away");
    // With its default `settle` (boundary following lasts 0.5 s at least), it gets out of the
    // corner and arrives, switching far less.
    let (far, end, switches) = excursion("navigation", "corner", None);
    assert_eq!(end, "arrived");
    assert!(switches < 100, "{switches} switches");
    assert!(far > 0.5, "the CoG got only {far} m away");
}

#[test]
fn navigation_plus_leaves_the_corner_and_arrives_where_navigation_does() {
    let src = std::fs::read_to_string(crate::at(root("automata/navigation_plus.ha"))).unwrap();
    let loaded = hexa::load(&src, &[]);
    assert!(loaded.diagnostics.is_empty(), "{:#?}", loaded.diagnostics);
    let report = hexa::analyse(loaded.model.as_ref().unwrap(), &CheckOptions::default());
    assert!(report.diagnostics.is_empty(), "{:#?}", report.diagnostics);
    for scenario in ["corner", "sim1", "sim2", "deadlock", "maze"] {
        let (far, end, _) = excursion("navigation_plus", scenario, None);
        assert_eq!(end, "arrived", "{scenario}");
        assert!(far > 0.5, "{scenario}: {far}");
    }
}

/// The CoG's path length over a whole run of `automata/NAME.ha` on `SCENARIO`, m, and whether
/// it arrived.
fn path(name: &str, scenario: &str) -> (f64, bool) {
    let config = config(name, scenario);
    let model = config.model().unwrap();
    let code = compile(model, CompileOptions::default());
    let options = config.options();
    let s = config.robot_scenario().unwrap();
    let (plant, state) = hexa::sim::prepare(s, options.dt_s).unwrap();
    let mut stats = hexa::sim::stats::StatsObserver::new(&plant);
    let summary = hexa::exec::Executor::new(model, &code, &plant, state, options)
        .unwrap()
        .run(&mut stats);
    (
        stats.stats.path_length_m,
        matches!(summary.end, End::AtRest(_)),
    )
}

#[test]
fn navigation_takes_the_long_way_round_a_wall_that_bug0_takes_short() {
    // long_way.toml: navigation.ha's direction choice at the hit sends it 3 m out to the far
    // end; Bug0's fixed counter-clockwise direction takes the 0.5 m side. Paths 7.0 m against
    // 2.0 m: more than twice.
    let (long, arrived) = path("navigation", "long_way");
    assert!(arrived);
    let (short, arrived) = path("bug0", "long_way");
    assert!(arrived);
    assert!(long > 2.0 * short, "{long} m against {short} m");
}

#[test]
fn navigation_plus_turns_back_on_its_leash_where_the_wall_ends_the_other_way() {
    let (_, end, _) = excursion("navigation", "wall_end", None);
    assert_eq!(end, "time limit");
    let config = config("navigation_plus", "wall_end");
    let summary = assert_arrives("navigation_plus", &config);
    let model = config.model().unwrap();
    let turned: u64 = (0..model.edges.len())
        .filter(|&i| {
            model.edge_label(hexa_core::sema::model::EdgeId(i as u32)) == "follow -> follow"
        })
        .map(|i| summary.switches[i])
        .sum();
    assert_eq!(turned, 1, "one turn back");
}
