//! The robot's memory and the replanner over it (`world::memory`): the map's ports in a run,
//! the anchor (`reference = "replanner"`) in a study beside an automaton, its determinism, and
//! the errors of its settings.

use crate::cli::run;
use hexa::study::{
    param_sets, parse_spec, AutomatonInput, AutomatonSpec, Noise, Plan, Row, RunEnd, Settings,
    WorldInput, REFERENCES,
};
use hexa::world::generate::{generate, Kind, Spec};
use std::path::{Path, PathBuf};

const BUG2: &str = include_str!("../../automata/bug2.ha");

/// Writes `text` to `dir/name`.
fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn replanner() -> &'static str {
    REFERENCES
        .iter()
        .find(|(name, _)| *name == "replanner")
        .map(|(_, text)| *text)
        .expect("the replanner is a reference")
}

fn maze(seed: u64) -> WorldInput {
    let g = generate(Spec {
        kind: Kind::Maze,
        seed,
        size_m: 4.0,
    })
    .unwrap();
    WorldInput {
        name: format!("maze-{seed}"),
        text: g.scenario.to_toml(),
        published_optimal_m: None,
    }
}

fn entry(name: &str, text: &str, i: usize) -> AutomatonInput {
    AutomatonInput {
        name: name.into(),
        text: text.into(),
        params: param_sets(&AutomatonSpec::default(), 1, i).unwrap(),
    }
}

/// The replanner and Bug2 on the maze of `seed`, with the study's `extra` settings.
fn rows(seed: u64, extra: &str) -> Vec<Row> {
    let settings =
        Settings::from_spec(&parse_spec(&format!("seed = 1\n{extra}")).unwrap()).unwrap();
    let plan = Plan::new(
        vec![entry("replanner", replanner(), 0), entry("bug2", BUG2, 1)],
        vec![maze(seed)],
        Noise::from_tables(&[]).unwrap(),
        settings,
    )
    .unwrap();
    (0..plan.len())
        .map(|i| plan.run(i, &|| false).unwrap())
        .collect()
}

/// The anchor gets through a maze, on a shorter way than Bug2 (or where Bug2 does not arrive
/// in the world's time limit), and the same study gives the same rows again.
#[test]
fn memory_the_replanner_arrives_in_a_maze_before_bug2_and_runs_the_same_twice() {
    let first = rows(MAZE_SEED, "");
    let (anchor, bug2) = (&first[0], &first[1]);
    assert_eq!(anchor.end, RunEnd::Arrived, "{anchor:?}");
    let ratio = anchor.ratio.unwrap();
    assert!(
        ratio < 2.0,
        "the replanner's path is {ratio} times the optimal"
    );
    if bug2.end == RunEnd::Arrived {
        assert!(
            anchor.sim_time_s < bug2.sim_time_s && ratio < bug2.ratio.unwrap(),
            "replanner {} s, {ratio}; bug2 {} s, {:?}",
            anchor.sim_time_s,
            bug2.sim_time_s,
            bug2.ratio
        );
    }
    let again = rows(MAZE_SEED, "");
    let bits = |r: &[Row]| -> Vec<String> {
        r.iter()
            .map(|r| serde_json::to_string(&r.without_wall_time()).unwrap())
            .collect()
    };
    assert_eq!(bits(&first), bits(&again));
}

/// The generated maze the test above runs (size 4 m), one where Bug2 takes the long way.
const MAZE_SEED: u64 = 2;

/// A study file lists the replanner beside an automaton, and its summary has a row for each;
/// an entry with both `file` and `reference`, or a reference hexa has not, is refused at its
/// line.
#[test]
fn memory_a_study_runs_the_reference_beside_the_automata_and_refuses_bad_entries() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("maze.toml");
    std::fs::write(&world, maze(MAZE_SEED).text).unwrap();
    let bug2 = crate::at("automata/bug2.ha");
    let study = dir.path().join("anchor.toml");
    std::fs::write(
        &study,
        format!(
            "name = \"anchor\"\n[[automata]]\nreference = \"replanner\"\n[[automata]]\nfile = \"{}\"\n[[worlds]]\nfiles = [\"maze.toml\"]\n",
            bug2.display()
        ),
    )
    .unwrap();
    let out = dir.path().join("anchor.jsonl");
    let (code, stdout, stderr) = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("| replanner") || l.starts_with("| bug2"))
        .collect();
    assert!(
        rows.iter().any(|l| l.starts_with("| replanner | 1 |")),
        "{stdout}"
    );
    assert!(
        rows.iter().any(|l| l.starts_with("| bug2 | 1 |")),
        "{stdout}"
    );

    for (entry, line, says) in [
        (
            "[[automata]]\nreference = \"replanner\"\nfile = \"a.ha\"\n",
            1,
            "give exactly one of `file`",
        ),
        (
            "[[automata]]\nreference = \"oracle\"\n",
            2,
            "`oracle` is no reference",
        ),
        (
            "[[automata]]\nname = \"x\"\n",
            1,
            "give exactly one of `file`",
        ),
    ] {
        let bad = write(
            dir.path(),
            "bad.toml",
            &format!("{entry}[[worlds]]\nfiles = [\"maze.toml\"]\n"),
        );
        let (code, _, stderr) = run(&["study", bad.to_str().unwrap(), "--out", "-"]);
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains(says), "{stderr}");
        assert!(stderr.contains(&format!("bad.toml:{line}:")), "{stderr}");
    }
}

/// A cell the scenario's reader refuses, and one so fine that the world's map would be too
/// large, are errors naming `cell`; the replanner checks clean.
#[test]
fn memory_bad_cells_are_refused_naming_the_key_and_the_replanner_checks_clean() {
    let dir = tempfile::tempdir().unwrap();
    let ha = write(dir.path(), "replanner.ha", replanner());
    let (code, _, stderr) = run(&[
        "check",
        ha.to_str().unwrap(),
        "--deny",
        "warnings",
        "--deny",
        "undecided",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let zero = write(
        dir.path(),
        "zero.toml",
        "name = \"zero\"\ngoal = [0.0, 1.0]\n[sensor]\ncell = 0.0\n",
    );
    let (code, _, stderr) = run(&[
        "run",
        ha.to_str().unwrap(),
        "--scenario",
        zero.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("zero.toml:4:8") && stderr.contains("`sensor.cell` must be positive"),
        "{stderr}"
    );
    let fine = write(
        dir.path(),
        "fine.toml",
        "name = \"fine\"\ngoal = [0.0, 1.0]\nduration = 1.0\nobstacles = [[500.0, 500.0]]\n[sensor]\ncell = 0.01\n",
    );
    // The run fails at its start, and its summary says why.
    let (code, stdout, stderr) = run(&[
        "run",
        ha.to_str().unwrap(),
        "--scenario",
        fine.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stdout.contains("sensor.cell: the world's map needs") && stdout.contains("coarser `cell`"),
        "{stdout}"
    );
}
