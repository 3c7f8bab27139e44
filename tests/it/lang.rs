//! The language's helpers in use: Bug2 with its m-line (`line_dist`, `if`), a potential field
//! with its command limited in length (`limit`) and Bug0 with its leave condition
//! (`angle_between`, `sensor.goal_clearance`), written in `tests/lang/` with the helpers and no
//! workaround. Each loads without a diagnostic, checks without a finding, and reaches the goal
//! of simulation I.

use hexa::config::{Config, Request};
use hexa::exec::{End, Options, Sequence};
use hexa::sim::run_scenario;
use hexa::{compile, CheckOptions, CompileOptions};

/// Each file and the helpers it must use.
const FILES: [(&str, &[&str]); 3] = [
    ("bug2", &["line_dist(", "if ", "limit("]),
    ("potential_field", &["limit(", "sensor.repulsion"]),
    (
        "bug0",
        &["angle_between(", "sensor.goal_clearance", "limit("],
    ),
];

#[test]
fn the_classic_algorithms_are_written_with_the_helpers_check_clean_and_arrive() {
    for (name, helpers) in FILES {
        let path = format!("{}/tests/lang/{name}.ha", env!("CARGO_MANIFEST_DIR"));
        let src = std::fs::read_to_string(&path).unwrap();
        for h in helpers {
            assert!(src.contains(h), "{name}: does not use `{h}`");
        }
        let loaded = hexa::load(&src, &[]);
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
        // On the embedded scenario, simulation I (its `[params]` name none of these files'
        // parameters but `v0`: the warnings about the others are not errors).
        let config = Config::resolve(&Request {
            automaton: &src,
            default_world: true,
            ..Request::default()
        })
        .unwrap();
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
    }
}
