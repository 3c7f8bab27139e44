//! The language's helpers in use: Bug2 with its m-line (`line_dist`, `if`), a potential field
//! with its command limited in length (`limit`) and Bug0 with its leave condition
//! (`angle_between`, `sensor.goal_clearance`), written in `tests/lang/` with the helpers and no
//! workaround. Each loads without a diagnostic, checks without a finding, and reaches the goal
//! of simulation I.

use super::baselines::{assert_arrives, assert_checks_clean};
use hexa::config::{Config, Request};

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
        let path = format!("{}/tests/lang/{name}.ha", root!());
        let src = std::fs::read_to_string(crate::at(&path)).unwrap();
        for h in helpers {
            assert!(src.contains(h), "{name}: does not use `{h}`");
        }
        assert_checks_clean(name, &src);
        // On the embedded scenario, simulation I. Some of its `[params]` (`c`, `zeta`, ...) are
        // not these files' parameters: warnings at their lines, not errors.
        let config = Config::resolve(&Request {
            automaton: &src,
            default_world: true,
            ..Request::default()
        })
        .unwrap();
        assert_arrives(name, &config);
    }
}
