//! The world: scenario files and their errors, wall expansion, the spatial index against a
//! brute-force scan, the sensor's memory and models, and the SVG plots.

use std::collections::BTreeSet;

use hexa::plot::{
    behaviour_colour, series_svg, trajectory_svg, BehaviourPath, Panel, SeriesPlot, TrajectoryPlot,
};
use hexa::robot::GaitPreset;
use hexa::world::scenario::SIM1_TOML;
use hexa::world::sensor::REPULSION_FLOOR;
use hexa::world::{
    Gait, ObstacleMap, ParamValue, Query, Reading, Scenario, ScenarioErrorKind, Sensor,
    SensorModel, SensorSpec, Wall, FAR_DISTANCE,
};
use proptest::prelude::*;

const SIM2: &str = include_str!("../../examples/scenarios/sim2.toml");
const DEADLOCK: &str = include_str!("../../examples/scenarios/deadlock.toml");
const MAZE: &str = include_str!("../../examples/scenarios/maze.toml");

// ---------------------------------------------------------------- scenarios

#[test]
fn all_four_example_scenarios_parse() {
    for (file, src) in [
        ("sim1", SIM1_TOML),
        ("sim2", SIM2),
        ("deadlock", DEADLOCK),
        ("maze", MAZE),
    ] {
        let s = Scenario::from_toml(src).unwrap_or_else(|e| panic!("{file}.toml:{e}"));
        assert_eq!(s.name, file);
        assert!(!s.description.is_empty(), "{file} has a description");
        assert!(src.starts_with('#'), "{file} opens with a comment");
        assert!(!s.obstacle_points().is_empty(), "{file} has obstacles");
    }
}

#[test]
fn the_embedded_scenario_parses_and_is_sim1() {
    // `hexa run` of a robot automaton without `--scenario` runs here; a broken file is an error.
    let s = Scenario::default_sim1().unwrap_or_else(|e| panic!("sim1.toml:{e}"));
    assert_eq!(s, Scenario::from_toml(SIM1_TOML).unwrap());
    assert_eq!(s.name, "sim1");
    assert_eq!(
        SIM1_TOML,
        std::fs::read_to_string(crate::at("examples/scenarios/sim1.toml")).unwrap()
    );
}

#[test]
fn sim1_matches_table_2() {
    let s = Scenario::default_sim1().unwrap();
    assert_eq!(s.goal_global, [0.0, 1.4]);
    assert_eq!(s.robot.gait, Gait::Preset(GaitPreset::Tripod));
    assert_eq!(s.robot.cycle_time, 1.0);
    assert_eq!(s.robot.reference_offset, 0.1);
    assert_eq!(
        (s.robot.start.x, s.robot.start.y, s.robot.start.theta),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(s.obstacles_global.len(), 2);
    assert_eq!(s.params.get("v0"), Some(&ParamValue::Real(0.05)));
    assert_eq!(s.params.get("d_o"), Some(&ParamValue::Real(0.2)));
}

#[test]
fn sim2_and_fig23_parameters() {
    let s2 = Scenario::from_toml(SIM2).unwrap();
    assert_eq!(s2.robot.gait, Gait::Preset(GaitPreset::Diagonal));
    assert_eq!(s2.goal_global, [1.0, -1.8]);
    for (k, v) in [("c", 0.4), ("v0", 0.04), ("d_o", 0.25)] {
        assert_eq!(s2.params.get(k), Some(&ParamValue::Real(v)), "sim2 {k}");
    }
    for src in [DEADLOCK, MAZE] {
        let s = Scenario::from_toml(src).unwrap();
        assert_eq!(s.robot.gait, Gait::Preset(GaitPreset::Tripod));
        for (k, v) in [("v0", 0.05), ("c", 0.05), ("eps", 1.0), ("d_o", 0.2)] {
            assert_eq!(
                s.params.get(k),
                Some(&ParamValue::Real(v)),
                "{} {k}",
                s.name
            );
        }
    }
}

#[test]
fn defaults_are_the_documented_ones() {
    let text = "name = \"x\"\ngoal = [1, 2]\n";
    let (s, places) = Scenario::from_toml_with_places(text).unwrap();
    // The file says no step and no duration: a run's configuration gives hexa's defaults.
    assert_eq!((s.dt, s.duration), (None, None));
    let run = hexa::config::settings(Default::default(), Some((&s, &places, text))).unwrap();
    assert_eq!((run.dt.value, run.until.value), (0.01, 60.0));
    assert_eq!(run.dt.origin, hexa::config::Origin::Default);
    assert!(run
        .exec
        .iter()
        .all(|e| e.origin == hexa::config::Origin::Default));
    assert_eq!(run.options, hexa::exec::Options::default());
    assert_eq!(s.sensor.range, 0.5);
    assert_eq!(s.sensor.model, SensorModel::Nearest);
    assert_eq!(s.robot.reference_offset, 0.1);
    assert_eq!(s.robot.cycle_time, 1.0);
    assert_eq!(s.robot.gait, Gait::Preset(GaitPreset::Tripod));
    assert_eq!(s.robot.a, None);
    assert_eq!(s.robot.step_height, None);
    assert_eq!(s.goal_global, [1.0, 2.0]);
    assert!(s.obstacles_global.is_empty() && s.walls.is_empty() && s.params.is_empty());
}

const FULL: &str = r#"
name = "full \"quoted\""
description = "every key"
duration = 12.5
dt = 0.005
goal = [-1.5, 2e-1]
obstacles = [[0.1, 0.2], [-3, 4]]

[robot]
a = 0.07
b = 0.16
h = 0.08
l1 = 0
l2 = 0.06
l3 = 0.11
d = 0.04
duty = 0.75
cycle_time = 2
reference_offset = -0.12
step_height = 0.02
start = { x = 0.5, y = -0.25, theta = 3.0 }

[sensor]
range = 0.8
model = "weighted"
distance_scale = 0.2
rear_weight = 0.3

[[walls]]
from = [0, 0]
to = [1, 0]
spacing = 0.1

[params]
v0 = 0.04
target = [1, -2]
"#;

#[test]
fn every_key_is_read_and_round_trips() {
    let s = Scenario::from_toml(FULL).unwrap();
    assert_eq!(s.name, "full \"quoted\"");
    assert_eq!(s.goal_global, [-1.5, 0.2]);
    assert_eq!(s.obstacles_global, vec![[0.1, 0.2], [-3.0, 4.0]]);
    assert_eq!(s.robot.l1, Some(0.0));
    assert_eq!(s.robot.l3, Some(0.11));
    assert_eq!(s.robot.gait, Gait::Duty(0.75));
    assert_eq!(s.robot.gait.duty(), 0.75);
    assert_eq!(s.robot.reference_offset, -0.12);
    assert_eq!(s.robot.start.theta, 3.0);
    assert_eq!(s.sensor.model, SensorModel::Weighted);
    assert_eq!(s.sensor.rear_weight, 0.3);
    assert_eq!(
        s.walls,
        vec![Wall {
            from: [0.0, 0.0],
            to: [1.0, 0.0],
            spacing: 0.1
        }]
    );
    assert_eq!(s.params.get("target"), Some(&ParamValue::Vec2([1.0, -2.0])));
    let again = Scenario::from_toml(&s.to_toml()).unwrap();
    assert_eq!(again, s);
}

#[test]
fn a_scenarios_detectors_are_read_in_the_options_order_and_written_back() {
    use hexa::exec::named::{ChatterMode, Key, Named};
    let src = "name = \"d\"\ngoal = [0, 1]\n[detectors]\nstall_tol = 0.5\non_chatter = \"slide\"\nmax_jumps = 3\nevent_tol = 1\n";
    let (s, places) = Scenario::from_toml_with_places(src).unwrap();
    assert_eq!(
        s.detectors,
        [
            Named::MaxJumps(3),
            Named::EventTol(1.0),
            Named::OnChatter(ChatterMode::Slide),
            Named::StallTol(0.5),
        ]
    );
    let value = |key| &src[places.detectors[&key].clone()];
    assert_eq!(
        (value(Key::MaxJumps), value(Key::OnChatter)),
        ("3", "\"slide\"")
    );
    let again = Scenario::from_toml(&s.to_toml()).unwrap();
    assert_eq!(again, s);
    assert!(
        s.to_toml().contains("[detectors]\nmax_jumps = 3\n"),
        "{}",
        s.to_toml()
    );
}

#[test]
fn point_count_counts_the_points_without_building_them() {
    for src in [SIM1_TOML, SIM2, DEADLOCK, MAZE] {
        let s = Scenario::from_toml(src).unwrap();
        assert_eq!(s.point_count(), s.obstacle_points().len());
    }
    let mut s = Scenario::from_toml(MAZE).unwrap();
    s.walls[0].spacing = 0.0;
    assert_eq!(s.point_count(), usize::MAX);
}

#[test]
fn example_scenarios_round_trip() {
    for src in [SIM1_TOML, SIM2, DEADLOCK, MAZE] {
        let s = Scenario::from_toml(src).unwrap();
        assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s);
    }
}

proptest! {
    #[test]
    fn random_scenarios_round_trip(
        dt in 1e-4f64..0.1,
        extra in 0.0f64..100.0,
        goal in prop::array::uniform2(-1e3f64..1e3),
        obstacles in prop::collection::vec(prop::array::uniform2(-10f64..10.0), 0..8),
        eta in 0.5f64..=(5.0 / 6.0),
        offset in prop_oneof![-1.0f64..-1e-3, 1e-3f64..1.0],
        theta in -10f64..10.0,
        weighted in any::<bool>(),
        name in "[a-z \"\\\\é]{0,12}",
    ) {
        let src = format!(
            "name = \"n\"\nduration = {:?}\ndt = {:?}\ngoal = [{:?}, {:?}]\n\n[robot]\nduty = {:?}\nreference_offset = {:?}\nstart = {{ theta = {:?} }}\n",
            dt + extra, dt, goal[0], goal[1], eta, offset, theta
        );
        let mut s = Scenario::from_toml(&src).unwrap();
        s.name = name;
        s.obstacles_global = obstacles;
        if weighted {
            s.sensor.model = SensorModel::Weighted;
        }
        let back = Scenario::from_toml(&s.to_toml()).unwrap();
        prop_assert_eq!(back, s);
    }
}

/// Parses `src`, expects an error, and checks its kind, position and key path.
fn expect_error(
    src: &str,
    kind: ScenarioErrorKind,
    line: usize,
    column: usize,
    key_path: &str,
) -> String {
    let e = Scenario::from_toml(src).expect_err("the scenario must be rejected");
    assert_eq!(
        (e.kind, e.line, e.column, e.key_path.as_str()),
        (kind, line, column, key_path),
        "error: {e}"
    );
    assert!(
        e.to_string().starts_with(&format!("{line}:{column}: ")),
        "display: {e}"
    );
    e.message
}

const HEAD: &str = "name = \"t\"\ngoal = [0, 1]\n";

#[test]
fn unknown_key_with_path_and_position() {
    let src =
        "name = \"t\"\ngoal = [0, 1]\n\n[robot]\ncycle_time = 1\n# a comment\ngaits = \"tripod\"\n";
    let e = Scenario::from_toml(src).unwrap_err();
    assert_eq!(e.kind, ScenarioErrorKind::UnknownKey);
    let shown = format!("scenario.toml:{e}");
    assert!(
        shown.starts_with("scenario.toml:7:1: unknown key `robot.gaits`; expected one of `a`, `b`"),
        "{shown}"
    );
    assert!(
        shown.contains("`gait`") && shown.contains("`duty`"),
        "{shown}"
    );
    assert_eq!(e.key_path, "robot.gaits");
    assert_eq!(&src[e.span.clone()], "gaits");
}

#[test]
fn unknown_keys_in_nested_tables() {
    expect_error(
        &format!("{HEAD}[robot]\nstart = {{ x = 0, z = 1 }}\n"),
        ScenarioErrorKind::UnknownKey,
        4,
        18,
        "robot.start.z",
    );
    expect_error(
        &format!("{HEAD}[[walls]]\nfrom = [0, 0]\nto = [1, 0]\nspacing = 0.1\ncolour = 1\n"),
        ScenarioErrorKind::UnknownKey,
        7,
        1,
        "walls[0].colour",
    );
    let m = expect_error(
        &format!("{HEAD}[sensor]\nrange = 1\nobstacles = [[0, 0]]\n"),
        ScenarioErrorKind::UnknownKey,
        5,
        1,
        "sensor.obstacles",
    );
    assert!(m.contains("must come before the first [table]"), "{m}");
    expect_error("nme = \"t\"\n", ScenarioErrorKind::UnknownKey, 1, 1, "nme");
}

#[test]
fn syntax_errors_have_a_position() {
    let e = Scenario::from_toml("name = \"t\"\ngoal = [0, 1\n").unwrap_err();
    assert_eq!(e.kind, ScenarioErrorKind::Syntax);
    assert_eq!(e.line, 2, "{e}");
    assert_eq!(e.key_path, "");
    let e = Scenario::from_toml("name = \"t\"\nname = \"u\"\n").unwrap_err();
    assert_eq!((e.kind, e.line), (ScenarioErrorKind::Syntax, 2), "{e}");
}

#[test]
fn wrong_types() {
    expect_error(
        &format!("{HEAD}dt = \"fast\"\n"),
        ScenarioErrorKind::WrongType,
        3,
        6,
        "dt",
    );
    expect_error(
        "name = 3\ngoal = [0, 1]\n",
        ScenarioErrorKind::WrongType,
        1,
        8,
        "name",
    );
    expect_error(
        "name = \"t\"\ngoal = [0]\n",
        ScenarioErrorKind::WrongType,
        2,
        8,
        "goal",
    );
    expect_error(
        &format!("{HEAD}obstacles = [[0, 0], [\"a\", 1]]\n"),
        ScenarioErrorKind::WrongType,
        3,
        23,
        "obstacles[1][0]",
    );
    expect_error(
        &format!("{HEAD}robot = 1\n"),
        ScenarioErrorKind::WrongType,
        3,
        9,
        "robot",
    );
    expect_error(
        &format!("{HEAD}[params]\nv0 = true\n"),
        ScenarioErrorKind::WrongType,
        4,
        6,
        "params.v0",
    );
}

#[test]
fn bad_values() {
    let m = expect_error(
        &format!("{HEAD}dt = -0.01\n"),
        ScenarioErrorKind::BadValue,
        3,
        6,
        "dt",
    );
    assert!(m.contains("at least 1e-9"), "{m}");
    // A step too short for the executor's grid (it would not flow) is refused where it is set.
    let m = expect_error(
        &format!("{HEAD}dt = 1e-12\n"),
        ScenarioErrorKind::BadValue,
        3,
        6,
        "dt",
    );
    assert!(
        m.contains("at least 1e-9") && m.contains("not 1e-12"),
        "{m}"
    );
    expect_error(
        &format!("{HEAD}duration = 1e-17\ndt = 1e-20\n"),
        ScenarioErrorKind::BadValue,
        3,
        12,
        "duration",
    );
    expect_error(
        &format!("{HEAD}dt = nan\n"),
        ScenarioErrorKind::BadValue,
        3,
        6,
        "dt",
    );
    expect_error(
        &format!("{HEAD}duration = inf\n"),
        ScenarioErrorKind::BadValue,
        3,
        12,
        "duration",
    );
    expect_error(
        &format!("{HEAD}duration = 1\ndt = 2\n"),
        ScenarioErrorKind::BadValue,
        4,
        6,
        "dt",
    );
    // Shorter than hexa's default step: the file says no more than its duration, and a run
    // (whose step is the scenario's, or the default) refuses it at the duration.
    let short = format!("{HEAD}duration = 0.001\n");
    assert_eq!(Scenario::from_toml(&short).unwrap().duration, Some(0.001));
    let e = hexa::config::read_scenario(&short).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.column, e.key_path.as_str()),
        (ScenarioErrorKind::BadValue, 3, 12, "duration"),
        "{e}"
    );
    assert!(e.to_string().contains("must not exceed"), "{e}");
    expect_error(
        &format!("{HEAD}[[walls]]\nfrom = [0, 0]\nto = [1, 0]\nspacing = 0\n"),
        ScenarioErrorKind::BadValue,
        6,
        11,
        "walls[0].spacing",
    );
    expect_error(
        &format!("{HEAD}[[walls]]\nfrom = [0, 0]\nto = [1e6, 0]\nspacing = 1e-3\n"),
        ScenarioErrorKind::BadValue,
        6,
        11,
        "walls[0].spacing",
    );
    let m = expect_error(
        &format!("{HEAD}[robot]\nduty = 0.9\n"),
        ScenarioErrorKind::BadValue,
        4,
        8,
        "robot.duty",
    );
    assert!(m.contains("[1/2, 5/6]"), "{m}");
    expect_error(
        &format!("{HEAD}[robot]\nduty = 0.49\n"),
        ScenarioErrorKind::BadValue,
        4,
        8,
        "robot.duty",
    );
    expect_error(
        &format!("{HEAD}[robot]\ngait = \"gallop\"\n"),
        ScenarioErrorKind::BadValue,
        4,
        8,
        "robot.gait",
    );
    expect_error(
        &format!("{HEAD}[robot]\nreference_offset = 0.0\n"),
        ScenarioErrorKind::BadValue,
        4,
        20,
        "robot.reference_offset",
    );
    expect_error(
        &format!("{HEAD}[robot]\nl2 = -0.05\n"),
        ScenarioErrorKind::BadValue,
        4,
        6,
        "robot.l2",
    );
    expect_error(
        &format!("{HEAD}[sensor]\nmodel = \"sonar\"\n"),
        ScenarioErrorKind::BadValue,
        4,
        9,
        "sensor.model",
    );
    expect_error(
        &format!("{HEAD}[sensor]\nrange = 0\n"),
        ScenarioErrorKind::BadValue,
        4,
        9,
        "sensor.range",
    );
    expect_error(
        &format!("{HEAD}[sensor]\nrear_weight = 0\n"),
        ScenarioErrorKind::BadValue,
        4,
        15,
        "sensor.rear_weight",
    );
    expect_error(
        &format!("{HEAD}[robot]\nstart = {{ x = nan }}\n"),
        ScenarioErrorKind::BadValue,
        4,
        15,
        "robot.start.x",
    );
    expect_error(
        &format!("{HEAD}[params]\n\"not a name\" = 1\n"),
        ScenarioErrorKind::BadValue,
        4,
        1,
        "params.not a name",
    );
}

#[test]
fn missing_keys_and_conflicts() {
    expect_error("name = \"t\"\n", ScenarioErrorKind::Missing, 1, 1, "goal");
    expect_error("goal = [0, 0]\n", ScenarioErrorKind::Missing, 1, 1, "name");
    expect_error(
        &format!("{HEAD}[[walls]]\nfrom = [0, 0]\nto = [1, 0]\n"),
        ScenarioErrorKind::Missing,
        3,
        1,
        "walls[0].spacing",
    );
    let m = expect_error(
        &format!("{HEAD}[robot]\ngait = \"wave\"\nduty = 0.6\n"),
        ScenarioErrorKind::Conflict,
        5,
        8,
        "robot.duty",
    );
    assert!(m.contains("not both"), "{m}");
}

#[test]
fn columns_count_characters_not_bytes() {
    // "é" is two bytes; the value starts at character 21 of line 1.
    let e = Scenario::from_toml("description = \"é\"; dt = -1").unwrap_err();
    assert_eq!(e.kind, ScenarioErrorKind::Syntax);
    let e = Scenario::from_toml("name = \"é\"\ngoal = [0, 1]\ndt = -1 # é\n").unwrap_err();
    assert_eq!((e.line, e.column), (3, 6));
    let e = Scenario::from_toml(
        "name = \"t\"\ngoal = [0, 1]\nobstacles = [[\"é\", 0], [\"é\", \"x\"]]\n",
    )
    .unwrap_err();
    assert_eq!(
        (e.line, e.column, e.key_path.as_str()),
        (3, 15, "obstacles[0][0]")
    );
}

// ---------------------------------------------------------------- walls

fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

#[test]
fn wall_expansion_includes_both_ends() {
    let wall = Wall {
        from: [0.0, 0.0],
        to: [1.0, 0.0],
        spacing: 0.25,
    };
    let points = wall.points();
    assert_eq!(points.len(), 5);
    assert_eq!(points[0], [0.0, 0.0]);
    assert_eq!(points[4], [1.0, 0.0]);
    for w in points.windows(2) {
        assert!((dist(w[0], w[1]) - 0.25).abs() < 1e-12);
    }
    // A length that is not a multiple: intervals shrink, never grow.
    let wall = Wall {
        from: [0.0, 0.0],
        to: [0.0, 1.0],
        spacing: 0.3,
    };
    let points = wall.points();
    assert_eq!(points.len(), 5, "ceil(1/0.3) = 4 intervals");
    assert!((dist(points[0], points[1]) - 0.25).abs() < 1e-12);
    // A zero-length wall is one point.
    let wall = Wall {
        from: [2.0, 3.0],
        to: [2.0, 3.0],
        spacing: 0.1,
    };
    assert_eq!(wall.points(), vec![[2.0, 3.0]]);
    // 0.6 / 0.05 is 11.999... in floating point: still 12 intervals, not 13.
    let wall = Wall {
        from: [-0.3, 0.0],
        to: [0.3, 0.0],
        spacing: 0.05,
    };
    assert_eq!(wall.point_count(), 13);
}

#[test]
fn scenario_obstacle_points_expand_walls() {
    let s = Scenario::from_toml(SIM2).unwrap();
    // The U: 0.8 m bottom and two 0.8 m sides at 0.05 m: 17 points each.
    assert_eq!(s.walls.len(), 3);
    assert_eq!(s.obstacle_points().len(), 3 * 17);
    let map = ObstacleMap::from_scenario(&s);
    assert_eq!(map.len(), 51);
}

proptest! {
    #[test]
    fn walls_keep_their_spacing(
        from in prop::array::uniform2(-5f64..5.0),
        to in prop::array::uniform2(-5f64..5.0),
        spacing in 0.01f64..2.0,
    ) {
        let wall = Wall { from, to, spacing };
        let points = wall.points();
        let length = dist(from, to);
        prop_assert_eq!(points.len(), wall.point_count());
        prop_assert!(points.len() as f64 >= length / spacing + 1.0 - 1e-6);
        prop_assert_eq!(points[0], from);
        prop_assert!(dist(*points.last().unwrap(), to) < 1e-12);
        for w in points.windows(2) {
            let gap = dist(w[0], w[1]);
            prop_assert!(gap <= spacing * (1.0 + 1e-9) + 1e-12, "gap {} > {}", gap, spacing);
            // Fewer points would leave a gap wider than the spacing.
            prop_assert!(gap > spacing * (points.len() as f64 - 2.0) / (points.len() as f64 - 1.0) - 1e-9);
        }
    }
}

// ---------------------------------------------------------------- index

fn brute_within(points: &[[f64; 2]], q: [f64; 2], r: f64) -> Vec<[f64; 2]> {
    let mut v: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) <= r * r)
        .collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

proptest! {
    #[test]
    fn index_agrees_with_brute_force(
        points in prop::collection::vec(prop::array::uniform2(-5f64..5.0), 0..300),
        queries in prop::collection::vec((prop::array::uniform2(-6f64..6.0), 0f64..3.0, -7f64..7.0), 1..8),
        weighted in any::<bool>(),
    ) {
        let map = ObstacleMap::new(points.clone());
        prop_assert_eq!(map.len(), points.len());
        let spec = SensorSpec {
            range: 0.8,
            model: if weighted { SensorModel::Weighted } else { SensorModel::Nearest },
            ..SensorSpec::default()
        };
        let mut indexed = Sensor::new(spec);
        let mut linear = Sensor::new(spec);
        for (q, r, theta) in queries {
            let mut found: Vec<[f64; 2]> = map.within(q, r).copied().collect();
            found.sort_by(|a, b| a.partial_cmp(b).unwrap());
            prop_assert_eq!(found, brute_within(&points, q, r));
            let brute_nearest = points
                .iter()
                .map(|p| dist(*p, q))
                .fold(f64::INFINITY, f64::min);
            match map.nearest_distance(q) {
                None => prop_assert!(points.is_empty()),
                Some(d) => prop_assert!((d - brute_nearest).abs() <= 1e-12, "{} vs {}", d, brute_nearest),
            }
            // Same reading through the index and by a scan (the points in range may come in
            // another order: the weighted sum agrees to rounding, 1e-12 m).
            let a = indexed.sense(&map, q, theta);
            let b = linear.sense_linear(&points, q, theta);
            prop_assert_eq!(a.detected, b.detected);
            prop_assert_eq!(a.in_range, b.in_range);
            prop_assert!(dist(a.nearest_global, b.nearest_global) <= 1e-12);
            prop_assert!(dist(a.obstacle_global, b.obstacle_global) <= 1e-12);
        }
    }
}

#[test]
fn queries_never_panic_on_bad_input() {
    let map = ObstacleMap::new(vec![
        [0.0, 0.0],
        [f64::NAN, 1.0],
        [1.0, f64::INFINITY],
        [1.0, 1.0],
    ]);
    assert_eq!(map.len(), 2, "non-finite points are dropped");
    assert_eq!(map.within([f64::NAN, 0.0], 1.0).count(), 0);
    assert_eq!(map.within([0.0, 0.0], f64::NAN).count(), 0);
    assert_eq!(map.within([0.0, 0.0], -1.0).count(), 0);
    assert_eq!(map.within([0.0, 0.0], f64::INFINITY).count(), 0);
    assert_eq!(map.nearest([f64::INFINITY, 0.0]), None);
    assert_eq!(map.nearest_distance([0.0, 0.0]), Some(0.0));
    assert_eq!(ObstacleMap::default().nearest([0.0, 0.0]), None);
    let mut sensor = Sensor::new(SensorSpec::default());
    let r = sensor.sense(&map, [f64::NAN, f64::NAN], f64::NAN);
    assert!(!r.detected);
    assert!(r.obstacle_global.iter().all(|x| x.is_finite()));
}

#[test]
fn big_map_queries_match_a_scan() {
    // 100,000 points on a jittered grid; a few queries checked against the scan.
    let mut points = Vec::with_capacity(100_000);
    for i in 0..100_000u64 {
        let h = i.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let jx = (h >> 40) as f64 / (1u64 << 24) as f64;
        let jy = ((h >> 16) & 0xFF_FFFF) as f64 / (1u64 << 24) as f64;
        points.push([
            (i % 316) as f64 * 0.1 + 0.05 * jx,
            (i / 316) as f64 * 0.1 + 0.05 * jy,
        ]);
    }
    let map = ObstacleMap::new(points.clone());
    let mut indexed = Sensor::new(SensorSpec::default());
    let mut linear = Sensor::new(SensorSpec::default());
    for q in [[0.0, 0.0], [15.3, 15.7], [31.0, 31.0], [-3.0, 2.0]] {
        let a = indexed.sense(&map, q, 0.3);
        let b = linear.sense_linear(&points, q, 0.3);
        // The repulsion sums the points in another order: equal to rounding, relative 1e-12.
        for k in 0..2 {
            let scale = a.repulsion[k].abs().max(1.0);
            assert!((a.repulsion[k] - b.repulsion[k]).abs() <= 1e-12 * scale);
        }
        assert_eq!(
            Reading {
                repulsion: b.repulsion,
                ..a
            },
            b
        );
    }
}

// ---------------------------------------------------------------- sensor

#[test]
fn before_the_first_detection_the_obstacle_is_far_away() {
    let map = ObstacleMap::new(vec![[0.0, 2.0]]);
    let mut sensor = Sensor::new(SensorSpec::default());
    let cog = [0.3, -0.2];
    let theta = 0.7;
    let r = sensor.sense(&map, cog, theta);
    assert!(!r.detected);
    assert_eq!(r.in_range, 0);
    for p in [r.obstacle_global, r.nearest_global] {
        assert!((dist(p, cog) - FAR_DISTANCE).abs() <= 1e-6, "{p:?}");
        // Straight behind: along −(−sin θ, cos θ).
        let back = [theta.sin(), -theta.cos()];
        let along = (p[0] - cog[0]) * back[0] + (p[1] - cog[1]) * back[1];
        assert!((along - FAR_DISTANCE).abs() <= 1e-6);
    }
}

#[test]
fn after_losing_sight_the_last_point_is_kept() {
    let map = ObstacleMap::new(vec![[0.0, 1.0], [0.0, 1.3]]);
    let mut sensor = Sensor::new(SensorSpec::default());
    let r = sensor.sense(&map, [0.0, 0.9], 0.0);
    assert!(r.detected);
    assert_eq!(r.in_range, 2);
    assert_eq!(r.nearest_global, [0.0, 1.0]);
    assert_eq!(r.obstacle_global, [0.0, 1.0]);
    // Walk away: nothing in range, the last points stay.
    let r = sensor.sense(&map, [5.0, 5.0], 1.0);
    assert!(!r.detected);
    assert_eq!(r.in_range, 0);
    assert_eq!(r.nearest_global, [0.0, 1.0]);
    assert_eq!(r.obstacle_global, [0.0, 1.0]);
    // A new detection replaces them.
    let r = sensor.sense(&map, [0.0, 1.6], 0.0);
    assert_eq!(r.nearest_global, [0.0, 1.3]);
    let r = sensor.sense(&map, [5.0, 5.0], 0.0);
    assert_eq!(r.nearest_global, [0.0, 1.3]);
    // Reset forgets.
    sensor.reset();
    let r = sensor.sense(&map, [5.0, 5.0], 0.0);
    assert!((dist(r.nearest_global, [5.0, 5.0]) - FAR_DISTANCE).abs() < 1e-6);
}

#[test]
fn range_is_inclusive() {
    let map = ObstacleMap::new(vec![[0.0, 0.5]]);
    let mut sensor = Sensor::new(SensorSpec::default());
    assert!(sensor.sense(&map, [0.0, 0.0], 0.0).detected);
    assert!(!sensor.sense(&map, [0.0, -1e-9], 0.0).detected);
}

fn weighted(rear: f64, scale: f64) -> Sensor {
    Sensor::new(SensorSpec {
        range: 1.0,
        model: SensorModel::Weighted,
        distance_scale: scale,
        rear_weight: rear,
        ..SensorSpec::default()
    })
}

#[test]
fn weighted_model_gives_low_weight_behind() {
    // Heading θ = 0 faces +Y. One point 0.4 m ahead, one 0.4 m behind: equal distance, so the
    // weights are 1 and r = 0.1 and X_O = (1·ahead + 0.1·behind) / 1.1.
    let ahead = [0.0, 0.4];
    let behind = [0.0, -0.4];
    let map = ObstacleMap::new(vec![ahead, behind]);
    let mut sensor = weighted(0.1, 0.1);
    let r = sensor.sense(&map, [0.0, 0.0], 0.0);
    let expected_y = (0.4 - 0.1 * 0.4) / 1.1;
    assert!(
        (r.obstacle_global[1] - expected_y).abs() < 1e-12,
        "{:?}",
        r.obstacle_global
    );
    assert!(r.obstacle_global[0].abs() < 1e-12);
    assert!(dist(r.obstacle_global, ahead) < 0.1 * dist(r.obstacle_global, behind) + 0.08);
    // Turned round (θ = π), the other point dominates.
    let r = sensor.sense(&map, [0.0, 0.0], std::f64::consts::PI);
    assert!(
        (r.obstacle_global[1] + expected_y).abs() < 1e-12,
        "{:?}",
        r.obstacle_global
    );
    // Abeam points get the middle weight (1 + r) / 2 = 0.55 against 1 ahead.
    let map = ObstacleMap::new(vec![[0.0, 0.3], [0.3, 0.0]]);
    let r = sensor.sense(&map, [0.0, 0.0], 0.0);
    let (wa, wb) = (1.0, 0.55);
    let expect = [wb * 0.3 / (wa + wb), wa * 0.3 / (wa + wb)];
    assert!(
        dist(r.obstacle_global, expect) < 1e-12,
        "{:?}",
        r.obstacle_global
    );
}

#[test]
fn weighted_model_weights_fall_with_distance() {
    // Both ahead; at 0.2 m and 0.5 m with s = 0.1 m the weights are 1 and e^-3.
    let near = [0.0, 0.2];
    let far = [0.0, 0.5];
    let map = ObstacleMap::new(vec![near, far]);
    let mut sensor = weighted(0.1, 0.1);
    let r = sensor.sense(&map, [0.0, 0.0], 0.0);
    let w = (-3.0f64).exp();
    let expected = (0.2 + w * 0.5) / (1.0 + w);
    assert!((r.obstacle_global[1] - expected).abs() < 1e-12);
    assert_eq!(r.nearest_global, near);
    // A tiny scale makes distant weights underflow; the reading is still the nearest point.
    let mut sensor = weighted(1e-3, 1e-6);
    let r = sensor.sense(&map, [0.0, 0.0], 0.0);
    assert!(dist(r.obstacle_global, near) < 1e-12);
    assert!(r.obstacle_global.iter().all(|x| x.is_finite()));
}

// ---------------------------------------------------------------- plots

/// Every number in an attribute that holds coordinates parses as a finite float.
fn assert_no_nan(svg: &str) {
    let lower = svg.to_ascii_lowercase();
    assert!(!lower.contains("nan"), "NaN in SVG");
    assert!(!lower.contains("inf"), "inf in SVG");
    for attr in [
        "x=", "y=", "x1=", "y1=", "x2=", "y2=", "cx=", "cy=", "r=", "width=", "height=", "points=",
    ] {
        for part in svg.split(&format!(" {attr}\"")).skip(1) {
            let value = &part[..part.find('"').unwrap()];
            for number in value.split([' ', ',']).filter(|s| !s.is_empty()) {
                let x: f64 = number.parse().unwrap_or_else(|_| panic!("{attr}{value}"));
                assert!(x.is_finite(), "{attr}{value}");
            }
        }
    }
    assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"));
}

/// The stroke colours of the paths (polylines and single-sample dots) of one class.
fn path_colours(svg: &str, class: &str) -> BTreeSet<String> {
    let mut colours = BTreeSet::new();
    for part in svg.split(&format!("class=\"{class}\"")).skip(1) {
        let element = &part[..part.find("/>").unwrap()];
        let stroke = element.split("stroke=\"").nth(1).unwrap();
        colours.insert(stroke[..stroke.find('"').unwrap()].to_string());
    }
    colours
}

fn sample_plot() -> TrajectoryPlot {
    let cog: Vec<[f64; 2]> = (0..200)
        .map(|i| [0.1 * (i as f64 * 0.05).sin(), i as f64 * 0.007])
        .collect();
    let behaviour: Vec<usize> = (0..200)
        .map(|i| {
            if i < 60 {
                0
            } else if i < 120 {
                2
            } else if i < 199 {
                0
            } else {
                4
            }
        })
        .collect();
    let reference: Vec<[f64; 2]> = cog.iter().map(|p| [p[0], p[1] + 0.1]).collect();
    TrajectoryPlot {
        title: "sim1 <test> & more".to_string(),
        behaviours: [
            "goal_attraction",
            "avoid_obstacle",
            "follow_cw",
            "follow_ccw",
            "arrived",
        ]
        .map(String::from)
        .to_vec(),
        cog_path: BehaviourPath {
            points_global: cog,
            behaviour: behaviour.clone(),
        },
        reference_path: BehaviourPath {
            points_global: reference,
            behaviour,
        },
        obstacles_global: vec![[0.05, 0.45], [-0.08, 1.0]],
        safety_radius: 0.2,
        safety_label: "d_o = 0.2 m".to_string(),
        start_global: Some([0.0, 0.0]),
        goal_global: Some([0.0, 1.4]),
        transitions: vec![([0.0, 0.42], "goal_attraction -> follow_cw".to_string())],
        ..TrajectoryPlot::default()
    }
}

#[test]
fn trajectory_plot_has_one_colour_per_behaviour_used() {
    let plot = sample_plot();
    let svg = trajectory_svg(&plot);
    assert_no_nan(&svg);
    // Behaviours 0, 2 and 4 are used (4 only at the last sample).
    let expected: BTreeSet<String> = [0, 2, 4].iter().map(|b| behaviour_colour(*b)).collect();
    assert_eq!(path_colours(&svg, "cog"), expected);
    assert_eq!(path_colours(&svg, "reference"), expected);
    // Runs: 0, 2, 0, 4 → one element per behaviour for the CoG, behaviour 0's of two runs.
    assert_eq!(svg.matches("class=\"cog\"").count(), 3);
    let first = svg
        .split("class=\"cog\" data-behaviour=\"0\"")
        .nth(1)
        .unwrap();
    let d = &first[first.find(" d=\"").unwrap() + 4..];
    assert_eq!(d[..d.find('"').unwrap()].matches('M').count(), 2);
    // The legend lists the behaviours the run entered, and only those.
    for name in ["goal_attraction", "follow_cw", "arrived"] {
        assert!(svg.contains(&format!(">{name}<")), "legend names {name}");
    }
    for name in ["avoid_obstacle", "follow_ccw"] {
        assert!(!svg.contains(name), "{name} was never entered");
    }
    assert!(svg.contains("safety distance d_o = 0.2 m"));
    assert!(svg.contains("sim1 &lt;test&gt; &amp; more"));
    assert_eq!(svg.matches("class=\"transition\"").count(), 1);
    assert!(
        svg.contains("stroke-dasharray=\"3 3\""),
        "dashed safety circles"
    );
    assert!(svg.contains(">x (m)<") && svg.contains(">y (m)<"));
}

#[test]
fn trajectory_plot_has_equal_aspect_ratio() {
    // Obstacles at (0, 0), (1, 0) and (0, 1) m, in a wide scene: one metre must be as many
    // pixels across as up. Tolerance: the two decimals written, 0.02 px.
    for extra in [[4.0, 0.5], [0.5, 3.0]] {
        let plot = TrajectoryPlot {
            obstacles_global: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            goal_global: Some(extra),
            ..TrajectoryPlot::default()
        };
        let svg = trajectory_svg(&plot);
        // The obstacles' path: one zero-length segment `Mx yh0` per point.
        let d = svg
            .split("class=\"obstacle\" d=\"")
            .nth(1)
            .map(|rest| &rest[..rest.find('"').unwrap()])
            .unwrap();
        let dots: Vec<(f64, f64)> = d
            .split('M')
            .filter(|s| !s.is_empty())
            .map(|s| {
                let s = s.trim_end_matches("h0");
                let (x, y) = s.split_once(' ').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        assert_eq!(dots.len(), 3);
        let across = dots[1].0 - dots[0].0;
        let up = dots[0].1 - dots[2].1;
        assert!(
            across > 10.0 && (across - up).abs() < 0.02,
            "{across} vs {up}"
        );
    }
}

#[test]
fn trajectory_plot_survives_degenerate_input() {
    assert_no_nan(&trajectory_svg(&TrajectoryPlot::default()));
    let one = TrajectoryPlot {
        cog_path: BehaviourPath {
            points_global: vec![[1.0, 1.0]],
            behaviour: vec![0],
        },
        start_global: Some([1.0, 1.0]),
        goal_global: Some([1.0, 1.0]),
        safety_radius: f64::NAN,
        ..TrajectoryPlot::default()
    };
    let svg = trajectory_svg(&one);
    assert_no_nan(&svg);
    assert_eq!(path_colours(&svg, "cog").len(), 1);
    let bad = TrajectoryPlot {
        behaviours: vec!["a".into()],
        cog_path: BehaviourPath {
            points_global: vec![
                [f64::NAN, 0.0],
                [0.0, f64::INFINITY],
                [1e300, 0.0],
                [0.0, 0.0],
                [0.0, 0.0],
            ],
            behaviour: vec![0, 0, 0, 7],
        },
        obstacles_global: vec![[f64::NAN, f64::NAN], [0.0, 0.0]],
        safety_radius: 1e308,
        start_global: Some([f64::NAN, 0.0]),
        goal_global: Some([f64::NEG_INFINITY, 0.0]),
        transitions: vec![([f64::NAN, 0.0], "x".into())],
        ..TrajectoryPlot::default()
    };
    let svg = trajectory_svg(&bad);
    assert_no_nan(&svg);
    assert!(
        svg.contains("behaviour 7"),
        "an unnamed behaviour is still in the legend"
    );
}

/// Panels of a series plot over `time`.
fn panels<'a>(series: &'a [(&'a str, &'a [f64])]) -> Vec<Panel<'a>> {
    series
        .iter()
        .map(|(label, values)| Panel { label, values })
        .collect()
}

#[test]
fn series_plot_has_a_panel_per_series_shaded_by_behaviour_and_no_nan() {
    let t: Vec<f64> = (0..500).map(|i| i as f64 * 0.1).collect();
    let v: Vec<f64> = t.iter().map(|t| 0.05 * (1.0 - (-t).exp())).collect();
    let w: Vec<f64> = t.iter().map(|t| 0.3 * (-t).exp()).collect();
    let e: Vec<f64> = t.iter().map(|t| (1.4 - 0.05 * t).max(0.0)).collect();
    let behaviour: Vec<usize> = (0..500).map(|i| usize::from(i >= 250)).collect();
    let names = ["goal_attraction".to_string(), "follow_cw".to_string()];
    let series = [
        ("v (m/s)", &v[..]),
        ("ω (rad/s)", &w),
        ("distance to goal (m)", &e),
    ];
    let p = panels(&series);
    let svg = series_svg(&SeriesPlot {
        title: "Fig. 18",
        time: &t,
        panels: &p,
        behaviour: &behaviour,
        behaviours: &names,
        transitions_s: &[25.0, 25.0, f64::NAN],
    });
    assert_no_nan(&svg);
    assert_eq!(svg.matches("<polyline class=\"series\"").count(), 3);
    // One transition tick per panel (the two at one time share a column).
    assert_eq!(svg.matches("v6").count(), 3);
    for label in [
        "v (m/s)",
        "ω (rad/s)",
        "distance to goal (m)",
        "t (s)",
        ">follow_cw<",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    // Each panel is shaded: two runs of behaviour, one rectangle each, in every panel.
    assert_eq!(svg.matches("<g class=\"shading\">").count(), 3);
    for part in svg.split("<g class=\"shading\">").skip(1) {
        let group = &part[..part.find("</g>").unwrap()];
        assert_eq!(group.matches("<rect").count(), 2, "{group}");
    }
}

#[test]
fn series_plot_survives_degenerate_input() {
    let empty: [f64; 0] = [];
    assert_no_nan(&series_svg(&SeriesPlot::default()));
    let zero = [0.0];
    assert_no_nan(&series_svg(&SeriesPlot {
        time: &[1.0],
        panels: &panels(&[("a", &zero), ("b", &zero)]),
        ..SeriesPlot::default()
    }));
    let flat = [2.0; 10];
    let t: Vec<f64> = (0..10).map(f64::from).collect();
    assert_no_nan(&series_svg(&SeriesPlot {
        title: "flat",
        time: &t,
        panels: &panels(&[("a", &flat), ("b", &flat)]),
        behaviour: &[3; 10],
        ..SeriesPlot::default()
    }));
    let bad = [1.0, f64::INFINITY, 1e300, -1e-300];
    let nan = [f64::NAN; 4];
    assert_no_nan(&series_svg(&SeriesPlot {
        title: "bad",
        time: &[f64::NAN, 1.0, 1.0, 2.0],
        panels: &panels(&[("a", &bad), ("b", &nan), ("c", &empty)]),
        ..SeriesPlot::default()
    }));
    assert_no_nan(&series_svg(&SeriesPlot {
        title: "mismatched",
        time: &t,
        panels: &panels(&[("a", &flat[..3]), ("b", &flat)]),
        behaviour: &[0, 1],
        ..SeriesPlot::default()
    }));
}

#[test]
fn scenario_errors_become_diagnostics() {
    let src = format!("{HEAD}[robot]\ngaits = 1\n");
    let e = Scenario::from_toml(&src).unwrap_err();
    let d = e.to_diagnostic();
    assert_eq!(d.code, hexa::diag::Code::Scenario);
    assert!(d.is_error());
    assert_eq!(
        (d.span.start as usize, d.span.end as usize),
        (e.span.start, e.span.end)
    );
    assert_eq!(&src[e.span.clone()], "gaits");
    assert_eq!(d.label.as_deref(), Some("`robot.gaits`"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Any text, and any one-character edit of a valid file, gives a scenario or an error
    /// whose position lies inside the text; never a panic.
    #[test]
    fn scenario_parsing_never_panics(
        junk in "\\PC{0,80}",
        at in 0usize..2000,
        with in prop::sample::select(vec!["", "=", "[", "]", "\"", "-", "nan", "\n", "{", "é", "[[walls]]\n", "0"]),
    ) {
        for src in [junk.clone(), {
            let mut s = SIM1_TOML.to_string();
            let mut i = at % s.len();
            while !s.is_char_boundary(i) { i -= 1; }
            let end = s[i..].chars().next().map_or(i, |c| i + c.len_utf8());
            s.replace_range(i..end, with);
            s
        }] {
            if let Err(e) = Scenario::from_toml(&src) {
                prop_assert!(e.line >= 1 && e.column >= 1);
                prop_assert!(e.line <= src.lines().count().max(1) + 1, "{}", e);
                prop_assert!(e.span.start <= src.len());
            }
        }
    }
}

// ---------------------------------------------------------------- aggregates: clearance, repulsion

/// A query from the origin (CoG, focus) toward `toward`, heading +Y.
fn from_origin(toward: [f64; 2]) -> Query {
    Query {
        toward_global: toward,
        ..Query::at([0.0, 0.0], 0.0)
    }
}

#[test]
fn goal_clearance_is_the_distance_of_the_nearest_point_from_the_way_toward_the_goal() {
    // Range 0.5: the way toward (0, 2) is the segment (0, 0)–(0, 0.5). (0.2, 0.3) projects onto
    // it at 0.3 and is 0.2 m from it; (-0.1, -0.3) lies behind, 0.316 m from its start.
    let map = ObstacleMap::new(vec![[0.2, 0.3], [-0.1, -0.3]]);
    let mut sensor = Sensor::new(SensorSpec::default());
    let r = sensor.sense_query(&map, &from_origin([0.0, 2.0]));
    assert_eq!(r.in_range, 2);
    assert!(
        (r.goal_clearance_m - 0.2).abs() < 1e-12,
        "{}",
        r.goal_clearance_m
    );
    // Turned toward (0, -2), the second point is on the way, 0.1 m from it.
    let r = sensor.sense_query(&map, &from_origin([0.0, -2.0]));
    assert!(
        (r.goal_clearance_m - 0.1).abs() < 1e-12,
        "{}",
        r.goal_clearance_m
    );
    // The way ends at the goal: a point 0.25 m beyond a goal 0.2 m away is 0.25 m from it.
    let map = ObstacleMap::new(vec![[0.0, 0.45]]);
    let r = sensor.sense_query(&map, &from_origin([0.0, 0.2]));
    assert!(
        (r.goal_clearance_m - 0.25).abs() < 1e-12,
        "{}",
        r.goal_clearance_m
    );
    // A goal at the focus: the way is the point itself.
    let r = sensor.sense_query(&map, &from_origin([0.0, 0.0]));
    assert!((r.goal_clearance_m - 0.45).abs() < 1e-12);
    // Nothing in range: the range, and no repulsion.
    let r = sensor.sense_query(&map, &Query::at([5.0, 5.0], 0.0));
    assert!(!r.detected);
    assert_eq!(r.goal_clearance_m, 0.5);
    assert_eq!(r.repulsion, [0.0, 0.0]);
}

#[test]
fn goal_clearance_is_capped_at_the_range() {
    // A point in range of the CoG but more than the range from the way (the focus is ahead).
    let map = ObstacleMap::new(vec![[0.0, -0.45]]);
    let mut sensor = Sensor::new(SensorSpec::default());
    let q = Query {
        cog_global: [0.0, 0.0],
        heading_rad: 0.0,
        focus_global: [0.0, 0.1],
        toward_global: [0.0, 2.0],
    };
    let r = sensor.sense_query(&map, &q);
    assert!(r.detected);
    assert_eq!(r.goal_clearance_m, 0.5, "0.55 m from the way, capped");
}

#[test]
fn repulsion_sums_khatib_kernels_within_the_influence() {
    // Influence 0.3 m. (0.1, 0): k = (1/0.1 - 1/0.3)/0.1² = 666.67 m⁻³ along -X; (0, 0.25):
    // k = (1/0.25 - 1/0.3)/0.25² = 10.667 along -Y; (0, 0.35) is in range but beyond the
    // influence and adds nothing.
    let map = ObstacleMap::new(vec![[0.1, 0.0], [0.0, 0.25], [0.0, 0.35]]);
    let mut sensor = Sensor::new(SensorSpec::default());
    let r = sensor.sense_query(&map, &from_origin([0.0, 2.0]));
    assert_eq!(r.in_range, 3);
    let kx = (10.0 - 1.0 / 0.3) / 0.01;
    let ky = (4.0 - 1.0 / 0.3) / 0.0625;
    assert!((r.repulsion[0] + kx).abs() < 1e-9, "{:?}", r.repulsion);
    assert!((r.repulsion[1] + ky).abs() < 1e-9, "{:?}", r.repulsion);
    // Symmetric points cancel.
    let map = ObstacleMap::new(vec![[0.2, 0.0], [-0.2, 0.0]]);
    let r = sensor.sense_query(&map, &from_origin([0.0, 2.0]));
    assert!(r.repulsion[0].abs() < 1e-9 && r.repulsion[1].abs() < 1e-9);
    // Another influence is another reach.
    let mut wide = Sensor::new(SensorSpec {
        influence: 0.4,
        ..SensorSpec::default()
    });
    let map = ObstacleMap::new(vec![[0.0, 0.35]]);
    let r = wide.sense_query(&map, &from_origin([0.0, 2.0]));
    let k = (1.0 / 0.35 - 1.0 / 0.4) / (0.35 * 0.35);
    assert!((r.repulsion[1] + k).abs() < 1e-9, "{:?}", r.repulsion);
}

#[test]
fn repulsion_is_finite_at_and_next_to_a_point() {
    // A point at the focus has no direction; one 1 µm away is taken at the floor, 1 mm.
    let map = ObstacleMap::new(vec![[0.0, 0.0], [1e-6, 0.0]]);
    let mut sensor = Sensor::new(SensorSpec::default());
    let r = sensor.sense_query(&map, &from_origin([0.0, 2.0]));
    let k = hexa::world::sensor::repulsion_kernel(1e-6, 0.3);
    assert_eq!(
        k,
        (1.0 / REPULSION_FLOOR - 1.0 / 0.3) / REPULSION_FLOOR.powi(2)
    );
    assert!((r.repulsion[0] + k).abs() <= 1e-6 * k, "{:?}", r.repulsion);
    assert_eq!(r.repulsion[1], 0.0);
    assert_eq!(r.goal_clearance_m, 0.0);
}

proptest! {
    #[test]
    fn aggregates_through_the_index_agree_with_a_scan(
        points in prop::collection::vec(prop::array::uniform2(-2f64..2.0), 0..200),
        queries in prop::collection::vec(
            (prop::array::uniform2(-2f64..2.0), prop::array::uniform2(-0.2f64..0.2),
             prop::array::uniform2(-3f64..3.0), -4f64..4.0), 1..6),
    ) {
        let map = ObstacleMap::new(points.clone());
        let mut indexed = Sensor::new(SensorSpec::default());
        let mut linear = Sensor::new(SensorSpec::default());
        for (cog, off, toward, theta) in queries {
            let q = Query {
                cog_global: cog,
                heading_rad: theta,
                focus_global: [cog[0] + off[0], cog[1] + off[1]],
                toward_global: toward,
            };
            let a = indexed.sense_query(&map, &q);
            let b = linear.sense_linear_query(&points, &q);
            prop_assert_eq!(a.in_range, b.in_range);
            prop_assert!((a.goal_clearance_m - b.goal_clearance_m).abs() <= 1e-12);
            prop_assert!((0.0..=0.5).contains(&a.goal_clearance_m));
            // Sums in another order agree to rounding, relative 1e-9.
            let scale = 1.0 + a.repulsion[0].abs().max(a.repulsion[1].abs());
            prop_assert!((a.repulsion[0] - b.repulsion[0]).abs() <= 1e-9 * scale);
            prop_assert!((a.repulsion[1] - b.repulsion[1]).abs() <= 1e-9 * scale);
            // The clearance is never more than the nearest point's distance from the focus.
            if a.detected {
                prop_assert!(a.goal_clearance_m <= dist(q.focus_global, a.nearest_global) + 1e-12);
            }
        }
    }
}
