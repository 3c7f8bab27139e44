//! A study's `[robustness]`: each world repeated moved and turned by a rigid transform, the moved
//! runs seeded as their originals, and the summary's count of the runs whose outcome changed.

use hexa::study::summary::{moved_name, world_kind, world_label, Summary};
use hexa::study::{parse_spec, AutomatonInput, Noise, Plan, Row, RunEnd, Settings, WorldInput};

const NAVIGATION: &str = include_str!("../../automata/navigation.ha");

/// An empty world, the goal straight ahead: the shortest way is the straight segment from the
/// reference point's start (0, 0.1) to the goal, 0.8 m, and the automaton walks it.
const OPEN: &str = "name = \"open\"\nduration = 60.0\ngoal = [0.0, 0.9]\n";

fn plan(study: &str, worlds: &[(&str, &str)]) -> Result<Plan, hexa::study::StudyError> {
    let spec = parse_spec(study)?;
    let automata = vec![AutomatonInput {
        name: "navigation".into(),
        text: NAVIGATION.into(),
        params: vec![Vec::new()],
    }];
    let worlds = (worlds.iter())
        .map(|(name, text)| WorldInput {
            name: name.to_string(),
            text: text.to_string(),
            published_optimal_m: None,
        })
        .collect();
    let noise = Noise::from_tables(&spec.noise)?;
    Plan::new(automata, worlds, noise, Settings::from_spec(&spec)?)
}

#[test]
fn a_moved_world_with_a_closed_form_path_gives_the_same_run_moved() {
    let p = plan(
        "seed = 3\n[robustness]\ntransforms = [\"small\", \"large\", { name = \"quarter\", shift = [-2.5, 7.0], turn = 1.5707963267948966 }]\n",
        &[("open", OPEN)],
    )
    .unwrap();
    // The world, then its copies, each named by its transform, with the original's optimal
    // length (0.8 m, the straight way, to the grid's rounding) and seed.
    let names: Vec<&str> = p.worlds.iter().map(|w| w.input.name.as_str()).collect();
    assert_eq!(names, ["open", "open@small", "open@large", "open@quarter"]);
    let optimal = p.worlds[0].optimal_m.unwrap();
    assert!((optimal - 0.8).abs() < 0.05, "{optimal}");
    assert!(p.worlds.iter().all(|w| w.optimal_m == Some(optimal)));
    assert_eq!(p.len(), 4);
    let seeds: Vec<u64> = (0..4).map(|i| p.spec(i).seed).collect();
    assert!(seeds.iter().all(|s| *s == seeds[0]), "{seeds:?}");
    let rows: Vec<Row> = (0..4).map(|i| p.run(i, &|| false).unwrap()).collect();
    for r in &rows {
        assert_eq!(r.end, RunEnd::Arrived, "{}: {}", r.world, r.message);
        // The same walk moved: the path agrees to well under a millimetre (rounding only).
        let d = (r.path_reference_m - rows[0].path_reference_m).abs();
        assert!(
            d < 1e-6,
            "{}: {} against {}",
            r.world,
            r.path_reference_m,
            rows[0].path_reference_m
        );
        assert!(
            (r.sim_time_s - rows[0].sim_time_s).abs() <= 0.011,
            "{}",
            r.world
        );
        // The straight way to within the arrival radius of the goal: the path and what is left
        // of the way add up to its 0.8 m within 1 % (the gait sways the reference point).
        let left = r.goal_distance_m.unwrap();
        let walked = r.path_reference_m + left;
        assert!((walked - 0.8).abs() < 0.008, "{}: {walked}", r.world);
    }
    let mut s = Summary::new(0);
    for r in &rows {
        s.add(r);
    }
    let robust = s.robustness();
    assert_eq!(robust.len(), 3);
    for r in &robust {
        assert_eq!(
            (r.compared, r.arrival_changed, r.ratio_changed),
            (1, 0, 0),
            "{r:?}"
        );
    }
    // One kind of world: a moved world is of its original's.
    assert_eq!(s.kinds.get("navigation").unwrap().len(), 1);
    let table = s.robustness_table();
    assert!(
        table.contains("| navigation | large | 1 | 0 | 0 | 0.0 % |"),
        "{table}"
    );
    assert!(s.report().contains("In the moved worlds"));
}

#[test]
fn the_summary_counts_the_moved_runs_whose_outcome_changed() {
    let row = |index: u64, world: &str, seed: u64, end: RunEnd, ratio: f64| Row {
        index,
        automaton: "a".into(),
        world: world.into(),
        seed,
        end,
        optimal_m: Some(1.0),
        path_reference_m: ratio,
        ratio: Some(ratio),
        ..Row::default()
    };
    let mut s = Summary::new(0);
    s.tolerance = 0.1;
    let rows = [
        // maze-1: arrived, and moved arrived within the tolerance (1.05 against 1.0).
        row(0, "maze-1", 7, RunEnd::Arrived, 1.0),
        row(1, "maze-1@small", 7, RunEnd::Arrived, 1.05),
        row(2, "maze-1@large", 7, RunEnd::TimeLimit, 3.0),
        // maze-2: moved, the ratio 1.2 against 1.0: more than 10 %.
        row(3, "maze-2", 8, RunEnd::Arrived, 1.0),
        row(4, "maze-2@small", 8, RunEnd::Arrived, 1.2),
        row(5, "maze-2@large", 8, RunEnd::Arrived, 0.95),
        // maze-3: failed, and failed moved too (no change); moved, arrived once (a change).
        row(6, "maze-3", 9, RunEnd::Stall, 5.0),
        row(7, "maze-3@small", 9, RunEnd::AtRest, 5.0),
        row(8, "maze-3@large", 9, RunEnd::Arrived, 1.5),
        // A moved run whose original is not in the rows is not compared.
        row(9, "maze-4@small", 10, RunEnd::Arrived, 1.0),
    ];
    // In any order.
    for r in rows.iter().rev() {
        s.add(r);
    }
    let robust = s.robustness();
    let get = |t: &str| robust.iter().find(|r| r.transform == t).unwrap();
    let large = get("large");
    assert_eq!(
        (large.compared, large.arrival_changed, large.ratio_changed),
        (3, 2, 0)
    );
    let small = get("small");
    assert_eq!(
        (small.compared, small.arrival_changed, small.ratio_changed),
        (3, 0, 1)
    );
    assert!((large.changed_share() - 2.0 / 3.0).abs() < 1e-12);
    let table = s.robustness_table();
    assert!(table.contains("ratio changed by > 10 %"), "{table}");
    assert!(
        table.contains("| a | large | 3 | 2 | 0 | 66.7 % |"),
        "{table}"
    );
    assert!(
        table.contains("| a | small | 3 | 0 | 1 | 33.3 % |"),
        "{table}"
    );
    // No moved world, no table.
    let mut plain = Summary::new(0);
    plain.add(&rows[0]);
    assert!(plain.robustness().is_empty() && plain.robustness_table().is_empty());
    // Names: a moved world is its original's and the transform's.
    assert_eq!(moved_name("maze-3@large"), ("maze-3", Some("large")));
    assert_eq!(moved_name("a@b/c.toml"), ("a@b/c.toml", None));
    assert_eq!(world_kind("maze-3@large"), "maze");
    assert_eq!(
        world_label("examples/scenarios/sim1.toml@small"),
        "sim1@small"
    );
}

#[test]
fn a_bad_transform_is_refused_at_its_place_in_the_study_file() {
    let at = |study: &str| {
        let e = plan(study, &[("open", OPEN)]).unwrap_err();
        (e.place(study), e.to_string())
    };
    let (place, message) = at("[robustness]\ntransforms = [\"small\", \"huge\"]\n");
    assert_eq!(place, Some((2, 24)));
    assert!(
        message.contains("`huge` is no preset (small, large)"),
        "{message}"
    );
    let (place, message) = at("[robustness]\ntransforms = [{ name = \"x\", turn = 1.0 }]\n");
    assert_eq!(place, Some((2, 15)));
    assert!(message.contains("give both `shift`"), "{message}");
    let (_, message) = at("[robustness]\ntransforms = [\"small\", { name = \"small\" }]\n");
    assert!(
        message.contains("two transforms have this name"),
        "{message}"
    );
    let (place, message) = at("[robustness]\ntolerance = -0.5\n");
    assert_eq!(place, Some((2, 13)));
    assert!(message.contains("`robustness.tolerance`"), "{message}");
    let (_, message) = at("[robustness]\ntransforms = [\"small\"]\nmoves = 2\n");
    assert!(message.contains("unknown field `moves`"), "{message}");
    // A world whose parameters set a vec2: named, with what to do.
    let world = "name = \"v\"\ngoal = [0.0, 1.0]\n[params]\np = [1.0, 0.0]\n";
    let e = plan("[robustness]\ntransforms = [\"small\"]\n", &[("v", world)]).unwrap_err();
    assert!(e.to_string().contains("world `v` cannot be moved"), "{e}");
    // Without `[robustness]`, the worlds are as they were.
    let p = plan("", &[("open", OPEN)]).unwrap();
    assert_eq!(p.worlds.len(), 1);
    assert_eq!(p.worlds[0].moved, None);
}

#[test]
fn the_robustness_study_on_its_maze_scenario_changes_as_docs_studies_says() {
    // A small case of `examples/studies/robustness.toml` (docs/studies.md, "Robustness"): its
    // two navigation sets on `examples/scenarios/maze.toml`, where moving the world changes
    // both: navigation.ha arrives by a path ratio of 2.02 instead of 1.14, navigation_plus.ha
    // does not arrive.
    let study = std::fs::read_to_string(crate::at("examples/studies/robustness.toml")).unwrap();
    let head = &study[..study.find("[[automata]]").unwrap()];
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("maze.toml");
    let path = |rel: &str| crate::at(rel).display().to_string();
    std::fs::write(
        &file,
        format!(
            "{head}[[automata]]\nfile = \"{}\"\n[[automata]]\nfile = \"{}\"\n[[worlds]]\nfiles = [\"{}\"]\n",
            path("automata/navigation.ha"),
            path("automata/navigation_plus.ha"),
            path("examples/scenarios/maze.toml"),
        ),
    )
    .unwrap();
    let out = dir.path().join("maze.jsonl");
    let (code, table, err) = crate::cli::run(&[
        "study",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    for row in [
        "| navigation | large | 1 | 0 | 1 | 100 % |",
        "| navigation | small | 1 | 0 | 1 | 100 % |",
        "| navigation_plus | large | 1 | 1 | 0 | 100 % |",
        "| navigation_plus | small | 1 | 1 | 0 | 100 % |",
    ] {
        assert!(table.contains(row), "{row}\n{table}");
    }
    let docs = std::fs::read_to_string(crate::at("docs/studies.md")).unwrap();
    assert!(docs.contains("<!-- study robustness robustness -->"));
}
