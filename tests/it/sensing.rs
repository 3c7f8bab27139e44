//! The robot's sensing ports beyond the paper's: `sensor.blocked` and TangentBug's two ends of
//! the boundary that blocks the way to the goal, read by an automaton in a run; and
//! automata/tangent.ha, which reads them, on two imported maps (`examples/maps/`,
//! `tests/data/maps/`) where an end that jumps and a maze's long way round once stopped it.

use hexa::config::{Config, Request};
use hexa::exec::{Observer, Record};
use hexa::sim::{run_scenario, PlantState};
use hexa::Value;
use hexa::{compile, CompileOptions};

const PROBE: &str = "automaton probe
input p: vec2 from robot.reference
input blocked: bool from sensor.blocked
input left: vec2 from sensor.tangent_left
input right: vec2 from sensor.tangent_right
output velocity: vec2 to robot.reference_velocity = [0, 0]
behaviour still { }
initial still
";

/// The first row's values of the probe's inputs.
struct First(Vec<Option<Value>>);

impl Observer<PlantState> for First {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        if self.0.is_empty() {
            self.0 = ["p", "blocked", "left", "right"].map(|n| r.value(n)).into();
        }
    }
}

fn first(scenario: &str) -> Vec<Option<Value>> {
    let config = Config::resolve(&Request {
        automaton: PROBE,
        scenario: Some(scenario),
        default_world: true,
        ..Request::default()
    })
    .unwrap();
    let model = config.model().unwrap();
    let code = compile(model, CompileOptions::default());
    let mut seen = First(Vec::new());
    let s = config.robot_scenario().unwrap();
    run_scenario(model, &code, s, config.options(), &mut seen).unwrap();
    seen.0
}

fn vec2(v: &Option<Value>) -> [f64; 2] {
    match v {
        Some(Value::Vec2(p)) => *p,
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_wall_across_the_way_blocks_it_and_its_visible_ends_are_the_tangents() {
    // A wall across the way at y = 0.45 from x = −0.5 to 0.2: within the 0.5 m range of the
    // CoG at the origin are its points with |x| ≤ 0.218, so its right end (0.2, 0.45) is seen
    // and its left is cut by the range at (−0.2, 0.45).
    let wall = "name = \"w\"\nduration = 0.05\ngoal = [0.0, 2.0]\n[[walls]]\nfrom = [-0.5, 0.45]\nto = [0.2, 0.45]\nspacing = 0.05\n";
    let v = first(wall);
    assert_eq!(vec2(&v[0]), [0.0, 0.1], "the reference point");
    assert_eq!(v[1], Some(Value::Bool(true)));
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-9;
    assert!(close(vec2(&v[2]), [-0.2, 0.45]), "{:?}", v[2]);
    assert!(close(vec2(&v[3]), [0.2, 0.45]), "{:?}", v[3]);
    // The goal off to the side: the way keeps 0.35 m from the wall, more than b = 0.15 m: not
    // blocked, and both ends are the goal.
    let v = first(&wall.replace("goal = [0.0, 2.0]", "goal = [2.0, 0.1]"));
    assert_eq!(v[1], Some(Value::Bool(false)));
    assert_eq!((vec2(&v[2]), vec2(&v[3])), ([2.0, 0.1], [2.0, 0.1]));
    // With b = 0.4 m the wall blocks that way too.
    let v = first(&format!(
        "{}\n[sensor]\nblock = 0.4\n",
        wall.replace("goal = [0.0, 2.0]", "goal = [2.0, 0.1]")
    ));
    assert_eq!(v[1], Some(Value::Bool(true)));
}

/// The scenario of problem `row` of the Moving AI-format map `MAP` (and `MAP.scen`), at 0.5 m
/// a cell, written into `dir`.
fn imported(dir: &std::path::Path, map: &str, scen: &str, row: &str) -> String {
    let world = dir.join("world.toml").display().to_string();
    let (code, _, err) = crate::cli::run(&[
        "world", "--import", map, "--scen", scen, "--row", row, "--cell", "0.5", "-o", &world,
    ]);
    assert_eq!(code, 0, "{err}");
    world
}

/// `hexa run automata/tangent.ha` on `world` for at most `until_s`, with the overrides `set`:
/// its summary (`--format json`), and how it ended (`end.kind`, `end.behaviour`).
fn tangent(world: &str, until_s: &str, set: &[&str]) -> (serde_json::Value, [String; 2]) {
    let args = [
        &[
            "run",
            "automata/tangent.ha",
            "--scenario",
            world,
            "--until",
            until_s,
            "--quiet",
            "--format",
            "json",
        ][..],
        set,
    ]
    .concat();
    let (code, out, err) = crate::cli::run(&args);
    assert_eq!(code, 0, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    let end = ["kind", "behaviour"].map(|k| summary["end"][k].as_str().unwrap().to_string());
    (summary, end)
}

/// tangent.ha on problem 9 of examples/maps/random.map (20 % of its 0.5 m cells blocked): at
/// about t = 80 s the right end the sensor reports jumps between two points at every step, and
/// skirting toward each in turn holds the robot in place, its command reversed at every step.
/// Skirting that lasts `skirt_max` turns into following, and the robot arrives (in 419 s);
/// without that bound the run is still skirting at 600 s.
#[test]
fn tangent_skirting_an_end_that_jumps_between_two_points_turns_into_following() {
    let dir = tempfile::tempdir().unwrap();
    let world = imported(
        dir.path(),
        "examples/maps/random.map",
        "examples/maps/random.map.scen",
        "9",
    );
    assert_eq!(tangent(&world, "600", &[]).1, ["at-rest", "arrived"]);
    let unbounded = tangent(&world, "600", &["--set", "skirt_max=1e9"]).1;
    assert_eq!(unbounded, ["time-limit", "skirt"]);
}

/// tangent.ha in a 16 m maze of 1 m corridors (the maze of `examples/maps/generate.py` at seed
/// 101), 15.8 m from start to goal the shortest way: the way round leads more than 1.5 m
/// farther from the goal than where following began, and a leash of 1.5 m alone turned back
/// there (the run had not arrived at 1,000 s; it takes 4,091 s, 12.6 times the optimal). The
/// leash's share of the goal's distance (`leash_share`) lets it walk on: it arrives in under
/// 1.5 times the optimal.
#[test]
fn tangent_walks_on_where_the_way_round_a_larger_maze_leads_away_for_a_while() {
    let dir = tempfile::tempdir().unwrap();
    let world = imported(
        dir.path(),
        "tests/data/maps/maze_corridors2.map",
        "tests/data/maps/maze_corridors2.scen",
        "0",
    );
    let (shared, end) = tangent(&world, "1000", &[]);
    assert_eq!(end, ["at-rest", "arrived"]);
    let path_m = shared["path_length_m"].as_f64().unwrap();
    assert!(path_m < 1.5 * 15.828, "{path_m} m");
    let fixed = tangent(&world, "1000", &["--set", "leash_share=0"]).1;
    assert_eq!(fixed[0], "time-limit");
}
