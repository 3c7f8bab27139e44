//! Studies: how runs are numbered and seeded, parameter sets, determinism over thread counts
//! and orders, resumption of an interrupted results file, shards merged against the unsharded
//! study, and the files `hexa world` and `hexa study` write.

use crate::cli::{finish, output, Ran};
use std::os::unix::fs::FileTypeExt;
use std::path::Path;
use std::process::Command;

use hexa::study::summary::{quantile, Summary};
use hexa::study::{
    param_sets, parse_spec, run_seed, AutomatonInput, AutomatonSpec, Noise, Plan, Row, RunEnd,
    Settings, Shard, WorldInput,
};

const NAVIGATION: &str = include_str!("../../automata/navigation.ha");

/// Two small worlds: an obstacle off the way to a goal 0.6 m ahead, and a wall across.
const NEAR: &str = r#"name = "near"
duration = 30.0
goal = [0.0, 0.6]
obstacles = [[0.3, 0.3]]
"#;
const WALL: &str = r#"name = "wall"
duration = 30.0
goal = [0.0, 0.9]
[[walls]]
from = [-0.3, 0.45]
to = [0.3, 0.45]
spacing = 0.05
"#;

fn settings(seeds: u32) -> Settings {
    Settings::from_spec(&parse_spec(&format!("seed = 5\nseeds = {seeds}\nuntil = 12.0\n")).unwrap())
        .unwrap()
}

fn worlds() -> Vec<WorldInput> {
    [("near", NEAR), ("wall", WALL)]
        .into_iter()
        .map(|(name, text)| WorldInput {
            name: name.into(),
            text: text.into(),
            published_optimal_m: None,
        })
        .collect()
}

/// navigation.ha with v0 at two values, and once with its own values.
fn automata() -> Vec<AutomatonInput> {
    let grid = AutomatonSpec {
        file: Some("navigation.ha".into()),
        grid: [("v0".to_string(), vec![0.05, 0.06])].into(),
        ..AutomatonSpec::default()
    };
    vec![
        AutomatonInput {
            name: "swept".into(),
            text: NAVIGATION.into(),
            params: param_sets(&grid, 5, 0).unwrap(),
        },
        AutomatonInput {
            name: "plain".into(),
            text: NAVIGATION.into(),
            params: param_sets(&AutomatonSpec::default(), 5, 1).unwrap(),
        },
    ]
}

fn plan(seeds: u32) -> Plan {
    Plan::new(
        automata(),
        worlds(),
        Noise::from_tables(&[]).unwrap(),
        settings(seeds),
    )
    .unwrap()
}

#[test]
fn runs_are_numbered_by_automaton_parameters_world_seed_and_noise() {
    let p = plan(2);
    // (2 parameter sets + 1) × 2 worlds × 2 seeds × 1 noise setting.
    assert_eq!(p.len(), 12);
    let mut seen = std::collections::BTreeSet::new();
    for i in 0..p.len() {
        let r = p.spec(i);
        assert_eq!(r.index, i);
        assert_eq!(r.seed, run_seed(5, i));
        assert!(seen.insert((r.automaton, r.params, r.world, r.seed_no, r.noise)));
    }
    assert_eq!(seen.len(), 12);
    // The last fastest: seed, then world, then parameters, then automaton.
    let r = p.spec(5);
    assert_eq!((r.automaton, r.params, r.world, r.seed_no), (0, 1, 0, 1));
    let r = p.spec(8);
    assert_eq!((r.automaton, r.params, r.world, r.seed_no), (1, 0, 0, 0));
    // Seeds differ between runs and do not depend on anything but the study's seed and index.
    let seeds: std::collections::BTreeSet<u64> = (0..12).map(|i| run_seed(5, i)).collect();
    assert_eq!(seeds.len(), 12);
    assert_ne!(run_seed(5, 0), run_seed(6, 0));
    // In the range of a scenario's noise seed.
    assert!((0..1000).all(|i| run_seed(u64::MAX, i) < 1 << 63));
}

#[test]
fn parameter_sets_are_the_grid_crossed_with_reproducible_samples() {
    let spec = AutomatonSpec {
        file: Some("a.ha".into()),
        grid: [
            ("a".to_string(), vec![1.0, 2.0]),
            ("b".to_string(), vec![3.0, 4.0, 5.0]),
        ]
        .into(),
        samples: 4,
        ranges: [("c".to_string(), [0.5, 0.75])].into(),
        ..AutomatonSpec::default()
    };
    let sets = param_sets(&spec, 9, 0).unwrap();
    assert_eq!(sets.len(), 2 * 3 * 4);
    let again = param_sets(&spec, 9, 0).unwrap();
    assert_eq!(sets, again);
    let other = param_sets(&spec, 9, 1).unwrap();
    assert_ne!(sets, other, "each automaton draws its own samples");
    for set in &sets {
        let names: Vec<&str> = set.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["a", "b", "c"]);
        match set[2].value {
            hexa::Value::Real(c) => assert!((0.5..0.75).contains(&c)),
            _ => panic!(),
        }
    }
    // No grid, no samples: one set, empty.
    assert_eq!(
        param_sets(&AutomatonSpec::default(), 0, 0).unwrap(),
        vec![Vec::new()]
    );
    for (bad, word) in [
        (
            AutomatonSpec {
                grid: [("a".to_string(), vec![])].into(),
                ..AutomatonSpec::default()
            },
            "grid.a",
        ),
        (
            AutomatonSpec {
                samples: 3,
                ..AutomatonSpec::default()
            },
            "samples",
        ),
        (
            AutomatonSpec {
                samples: 1,
                ranges: [("a".to_string(), [2.0, 1.0])].into(),
                ..AutomatonSpec::default()
            },
            "ranges.a",
        ),
    ] {
        let e = param_sets(&bad, 0, 3).unwrap_err().to_string();
        assert!(e.contains("automata[3]") && e.contains(word), "{e}");
    }
}

/// Every row of `plan` run on `threads` threads, in `order`, sorted by index.
fn run_all(plan: &Plan, threads: usize, order: Vec<u64>) -> Vec<Row> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut rows: Vec<Row> = pool.install(|| {
        order
            .par_iter()
            .map(|i| plan.run(*i, &|| false).unwrap())
            .collect()
    });
    rows.sort_by_key(|r| r.index);
    rows
}

/// Rows as JSON text without their wall time: equal text is equal bits (shortest round-trip
/// numbers).
fn bits(rows: &[Row]) -> Vec<String> {
    rows.iter()
        .map(|r| serde_json::to_string(&r.without_wall_time()).unwrap())
        .collect()
}

#[test]
fn a_study_gives_the_same_rows_bit_for_bit_on_one_thread_or_two_in_any_order() {
    let p = plan(1);
    let forward: Vec<u64> = (0..p.len()).collect();
    let one = run_all(&p, 1, forward.clone());
    let two = run_all(&p, 2, forward.into_iter().rev().collect());
    assert_eq!(bits(&one), bits(&two));
    // The runs did something, and the parameter reached them: the two v0 differ.
    assert_eq!(one.len(), 6);
    assert!(one
        .iter()
        .all(|r| r.sim_time_s > 0.0 && r.path_reference_m > 0.0));
    assert_ne!(one[0].path_reference_m, one[2].path_reference_m);
    assert_eq!(one[0].params, "v0=0.05");
    assert_eq!(one[4].params, "");
    // The worlds' optimal lengths: near is a straight way (0.6 m less the reference offset
    // 0.1 m, within two cells); wall is longer.
    let near = one[0].optimal_m.unwrap();
    assert!((near - 0.5).abs() < 0.1, "{near}");
    assert!(one[1].optimal_m.unwrap() > 0.8);
    for r in &one {
        assert_eq!(r.ratio.unwrap(), r.path_reference_m / r.optimal_m.unwrap());
    }
}

#[test]
fn a_run_stopped_by_its_observer_gives_no_row() {
    let p = plan(1);
    assert!(p.run(0, &|| true).is_none());
}

#[test]
fn a_bad_automaton_or_parameter_is_a_row_that_says_so() {
    let mut a = automata();
    a[1].params = vec![vec![hexa::Override {
        name: "nonesuch".into(),
        value: hexa::Value::Real(1.0),
    }]];
    a[0].text = "automaton broken\nbehaviour b {".into();
    let p = Plan::new(a, worlds(), Noise::from_tables(&[]).unwrap(), settings(1)).unwrap();
    let broken = p.run(0, &|| false).unwrap();
    assert_eq!(broken.end, RunEnd::Error);
    assert!(broken.message.contains("cannot run"), "{}", broken.message);
    let unknown = p.run(p.len() - 1, &|| false).unwrap();
    assert_eq!(unknown.end, RunEnd::Error);
    assert!(unknown.message.contains("nonesuch"), "{}", unknown.message);
}

#[test]
fn the_summary_counts_successes_ratios_and_failures_per_automaton() {
    let row = |automaton: &str, end: &str, ratio: f64, index: u64| Row {
        automaton: automaton.into(),
        end: RunEnd::from_name(end).unwrap(),
        ratio: Some(ratio),
        index,
        params: format!("k={}", index % 2),
        ..Row::default()
    };
    let mut s = Summary::new(2);
    // The rows of automaton y's first run come first: the table keeps the study's order.
    let mut late = row("y", "time-limit", 2.0, 7);
    late.params = String::new();
    s.add(&late);
    for (i, (a, end, ratio)) in [
        ("x", "arrived", 1.1),
        ("x", "arrived", 1.3),
        ("x", "stall", 9.0),
        ("y", "arrived", 1.0),
        ("y", "time-limit", 2.0),
        ("y", "time-limit", 2.0),
    ]
    .into_iter()
    .enumerate()
    {
        s.add(&row(a, end, ratio, i as u64));
    }
    let (ref name, ref x) = s.automata[0];
    assert_eq!(name, "x");
    assert_eq!((x.runs, x.arrived), (3, 2));
    assert_eq!(x.ratios, vec![1.1, 1.3]);
    assert_eq!(x.failures.get("stall"), Some(&1));
    assert_eq!(s.automata[1].1.failures.get("time-limit"), Some(&3));
    let table = s.table();
    // No optimal length in these rows: no SPL and no median over all runs.
    assert!(
        table.contains("| x | 3 | – | 66.7 % | – | 1.100 | 1.300 | 0.0 | 0 | stall 1 |"),
        "{table}"
    );
    assert!(
        table.contains("| y | 4 | – | 25.0 % | – | 1.000 | 1.000 | 0.0 | 3 | – |"),
        "{table}"
    );
    // The two worst: failures, farthest from the goal first (equal here: by index).
    assert_eq!(s.worst.iter().map(|w| w.1).collect::<Vec<_>>(), vec![2, 4]);
    // The sweep of k: k=0 holds runs 0, 2, 4.
    let sweep = s.sweep("k");
    assert_eq!(sweep.len(), 2);
    assert_eq!(sweep[0].points[0].0, 0.0);
    assert!((sweep[0].points[0].1 - 0.5).abs() < 1e-12);
    assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5), Some(2.0));
    assert_eq!(
        quantile(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0], 0.9),
        Some(9.0)
    );
    assert_eq!(quantile(&[], 0.5), None);
}

#[test]
fn spl_and_the_median_over_all_runs_count_failures_and_cut_runs_apart() {
    // (automaton, end, optimal ℓ, path p): SPL's term is S·ℓ/max(p, ℓ).
    let rows = [
        ("x", "arrived", Some(2.0), 2.5),    // 0.8, ratio 1.25
        ("x", "arrived", Some(1.0), 1.0),    // 1, ratio 1
        ("x", "time-limit", Some(3.0), 9.0), // 0, ∞
        ("x", "stall", Some(1.0), 0.2),      // 0, ∞
        ("x", "arrived", None, 1.0),         // no optimal length: in neither
        ("y", "arrived", Some(1.0), 0.98),   // within the arrival radius short of ℓ: 1
        ("y", "arrived", Some(4.0), 8.0),    // 0.5, ratio 2
        ("y", "at-rest", Some(2.0), 1.0),    // 0, ∞
        ("z", "time-limit", Some(1.0), 5.0), // 0, ∞
        ("z", "time-limit", Some(1.0), 5.0), // 0, ∞
        ("z", "arrived", Some(1.0), 1.5),    // 2/3, ratio 1.5
    ];
    let mut s = Summary::new(0);
    for (i, (a, end, optimal_m, path)) in rows.into_iter().enumerate() {
        s.add(&Row {
            index: i as u64,
            automaton: a.into(),
            world: format!("maze-{}", i % 2),
            end: RunEnd::from_name(end).unwrap(),
            optimal_m,
            path_reference_m: path,
            ratio: optimal_m.map(|o| path / o),
            ..Row::default()
        });
    }
    let t = |i: usize| &s.automata[i].1;
    let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-12;
    assert!(close(t(0).spl(), (0.8 + 1.0) / 4.0), "{:?}", t(0).spl());
    assert!(close(t(1).spl(), 1.5 / 3.0), "{:?}", t(1).spl());
    assert!(close(t(2).spl(), (2.0 / 3.0) / 3.0), "{:?}", t(2).spl());
    // The nearest-rank median of [1, 1.25, ∞, ∞] is the second, of [0.98, 2, ∞] the second,
    // and of [1.5, ∞, ∞] infinite: most of z's runs failed.
    assert_eq!(t(0).median_all(), Some(1.25));
    assert_eq!(t(1).median_all(), Some(2.0));
    assert_eq!(t(2).median_all(), Some(f64::INFINITY));
    assert_eq!((t(0).cut(), t(1).cut(), t(2).cut()), (1, 0, 2));
    assert_eq!(t(0).stopped().collect::<Vec<_>>(), vec![("stall", 1)]);
    assert_eq!(t(1).stopped().collect::<Vec<_>>(), vec![("at-rest", 1)]);
    let table = s.table();
    for line in [
        "| x | 5 | 0.450 | 60.0 % | 1.250 | 1.000 | 1.250 | 0.0 | 1 | stall 1 |",
        "| y | 3 | 0.500 | 66.7 % | 2.000 | 0.980 | 2.000 | 0.0 | 0 | at-rest 1 |",
        "| z | 3 | 0.222 | 33.3 % | ∞ | 1.500 | 1.500 | 0.0 | 2 | – |",
    ] {
        assert!(table.contains(line), "{line}\n{table}");
    }
    // The time limit and how many runs it cut: 3 of the 11.
    let report = s.report();
    assert!(
        report.contains("The time limit cut 3 of the 11 runs."),
        "{report}"
    );
    s.time_limit = Some(hexa::study::summary::TimeLimit {
        study_s: None,
        least_s: 70.0,
        greatest_s: 410.0,
    });
    let report = s.report();
    assert!(
        report.contains("The worlds' time limits (70 to 410 s) cut 3 of the 11 runs."),
        "{report}"
    );
    // One kind of world: no table by kind.
    assert_eq!(s.kinds_table(), "");
    // The same runs in another order: the same scores, bit for bit.
    let mut reversed = Summary::new(0);
    for (i, (a, end, optimal_m, path)) in rows.into_iter().enumerate().rev() {
        reversed.add(&Row {
            index: i as u64,
            automaton: a.into(),
            world: format!("rooms-{i}"),
            end: RunEnd::from_name(end).unwrap(),
            optimal_m,
            path_reference_m: path,
            ratio: optimal_m.map(|o| path / o),
            ..Row::default()
        });
    }
    for i in 0..3 {
        assert_eq!(reversed.automata[i].1.spl(), t(i).spl());
    }
}

#[test]
fn the_table_by_kind_of_world_groups_worlds_by_their_name_without_the_seed() {
    use hexa::study::summary::world_kind;
    assert_eq!(world_kind("maze-17"), "maze");
    assert_eq!(world_kind("den009d-3"), "den009d");
    assert_eq!(world_kind("near"), "near");
    assert_eq!(world_kind("wall-end"), "wall-end");
    let mut s = Summary::new(0);
    for (i, (world, end, path)) in [
        ("maze-1", "arrived", 2.0),
        ("maze-2", "time-limit", 9.0),
        ("rooms-1", "arrived", 1.0),
    ]
    .into_iter()
    .enumerate()
    {
        s.add(&Row {
            index: i as u64,
            automaton: "x".into(),
            world: world.into(),
            end: RunEnd::from_name(end).unwrap(),
            optimal_m: Some(1.0),
            path_reference_m: path,
            ratio: Some(path),
            ..Row::default()
        });
    }
    let table = s.kinds_table();
    assert!(table.starts_with("| automaton | maze | rooms |"), "{table}");
    // maze: SPL (0.5 + 0)/2, one of two arrived, nearest-rank median of [2, ∞] is 2.
    assert!(
        table.contains("| x | 0.250, 50.0 %, 2.000 | 1.000, 100 %, 1.000 |"),
        "{table}"
    );
}

#[test]
fn the_paired_comparison_is_over_the_worlds_both_solved() {
    let row = |automaton: &str, world: &str, end: &str, ratio: f64, index: u64| Row {
        automaton: automaton.into(),
        world: world.into(),
        end: RunEnd::from_name(end).unwrap(),
        ratio: Some(ratio),
        index,
        ..Row::default()
    };
    let mut s = Summary::new(0);
    // x solves w1, w2, w3 (w3 with two runs: median of 1.2 and 1.4 is 1.2 by nearest rank);
    // y solves w1, w3 and the easy w4, and fails w2.
    for (i, (a, w, end, ratio)) in [
        ("x", "w1", "arrived", 1.1),
        ("x", "w2", "arrived", 1.5),
        ("x", "w3", "arrived", 1.2),
        ("x", "w3", "arrived", 1.4),
        ("x", "w4", "time-limit", 9.0),
        ("y", "w1", "arrived", 1.3),
        ("y", "w2", "time-limit", 9.0),
        ("y", "w3", "arrived", 1.0),
        ("y", "w4", "arrived", 1.0),
    ]
    .into_iter()
    .enumerate()
    {
        s.add(&row(a, w, end, ratio, i as u64));
    }
    // y's own median (1.0 over w1, w3, w4) is below x's (1.2 over 1.1, 1.5, 1.2, 1.4); on w1
    // and w3, which both solved, x has 1.1 and 1.2 and y 1.3 and 1.0.
    let p = s.paired();
    assert_eq!(p.len(), 1);
    let p = &p[0];
    assert_eq!((p.a.as_str(), p.b.as_str(), p.worlds), ("x", "y", 2));
    assert_eq!((p.a_median, p.b_median, p.a_shorter), (1.1, 1.0, 1));
    let report = s.report();
    assert!(report.contains("On the worlds both solved"), "{report}");
    assert!(
        report.contains("| x | y | 2 | 1.100 | 1.000 | 50.0 % |"),
        "{report}"
    );
    // One automaton: no paired table.
    let mut one = Summary::new(0);
    one.add(&row("x", "w1", "arrived", 1.1, 0));
    assert!(!one.report().contains("both solved"), "{}", one.report());
}

#[test]
fn shards_parse_and_split_the_runs_disjointly() {
    let s: Shard = "1/3".parse().unwrap();
    assert_eq!((s.index, s.count), (1, 3));
    for bad in ["3/3", "1", "a/3", "0/0", "-1/3"] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
    let shards: Vec<Shard> = (0..3).map(|k| format!("{k}/3").parse().unwrap()).collect();
    for run in 0..20 {
        assert_eq!(shards.iter().filter(|s| s.contains(run)).count(), 1);
    }
}

#[test]
fn noise_settings_reach_the_world_as_its_noise_table_with_the_runs_seed() {
    let table: toml::Table =
        toml::from_str("name = \"jitter\"\nobstacle_sigma = 0.01\nreference_sigma = 0.01").unwrap();
    let n = &Noise::from_tables(&[table]).unwrap()[0];
    assert_eq!(n.name, "jitter");
    let text = n.apply(NEAR, 42);
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let noise = doc["noise"].as_table().unwrap();
    assert_eq!(noise["seed"].as_integer(), Some(42));
    assert_eq!(noise["obstacle_sigma"].as_float(), Some(0.01));
    // A run with the noise runs (the scenario reads the table) and differs from one without.
    let mut noisy = Noise::from_tables(&[]).unwrap();
    noisy.push(n.clone());
    let p = Plan::new(automata(), worlds(), noisy, settings(1)).unwrap();
    let (quiet, jitter) = (p.run(0, &|| false).unwrap(), p.run(1, &|| false).unwrap());
    assert_eq!(
        (quiet.noise.as_str(), jitter.noise.as_str()),
        ("none", "jitter")
    );
    assert!(jitter.message.is_empty(), "{}", jitter.message);
    assert_ne!(quiet.path_reference_m, jitter.path_reference_m);
    // No noise keys: the world as it is.
    let none = &Noise::from_tables(&[]).unwrap()[0];
    assert_eq!(none.apply(NEAR, 1), NEAR);
    let seeded: toml::Table = toml::from_str("name = \"x\"\nseed = 1").unwrap();
    assert!(Noise::from_tables(&[seeded])
        .unwrap_err()
        .to_string()
        .contains("seed"));
}

// ---------------------------------------------------------------- the command line

/// `hexa` with `args` in `dir`, no shard given by the environment.
fn hexa(dir: &Path, args: &[&str]) -> Ran {
    output(
        crate::cli::hexa()
            .current_dir(dir)
            .args(args)
            .env_remove("JOB_COMPLETION_INDEX")
            .env_remove("SLURM_ARRAY_TASK_ID"),
    )
}

/// The stderr of a run that succeeded.
fn ok((code, _, err): &Ran) -> String {
    assert_eq!(*code, 0, "{err}");
    err.clone()
}

/// A temporary study directory (see [`study_files`]), removed when dropped.
fn study_temp() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    study_files(dir.path());
    dir
}

/// Writes the worlds, navigation.ha and a study file of 6 runs (`s.toml`) into `dir`.
fn study_files(dir: &Path) {
    std::fs::create_dir_all(dir.join("worlds")).unwrap();
    std::fs::write(dir.join("worlds/near.toml"), NEAR).unwrap();
    std::fs::write(dir.join("worlds/wall.toml"), WALL).unwrap();
    std::fs::write(dir.join("navigation.ha"), NAVIGATION).unwrap();
    std::fs::write(
        dir.join("s.toml"),
        r#"seed = 5
until = 12.0
[[automata]]
file = "navigation.ha"
grid = { v0 = [0.05, 0.06] }
[[automata]]
file = "navigation.ha"
name = "plain"
[[worlds]]
files = "worlds/*.toml"
"#,
    )
    .unwrap();
}

/// The rows of a results file, by index, as JSON without wall time.
fn rows_of(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(crate::at(path)).unwrap();
    let mut rows: Vec<Row> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    rows.sort_by_key(|r| r.index);
    bits(&rows)
}

#[test]
fn three_shards_merged_are_the_unsharded_study_and_a_resumed_study_skips_what_is_done() {
    let tmp = study_temp();
    let dir = tmp.path();
    let err = ok(&hexa(dir, &["study", "s.toml", "--out", "all.jsonl"]));
    assert!(err.contains("6 runs"), "{err}");
    let all = rows_of(&dir.join("all.jsonl"));
    assert_eq!(all.len(), 6);
    for k in 0..3 {
        let shard = format!("{k}/3");
        let out = format!("part{k}.jsonl");
        ok(&hexa(
            dir,
            &["study", "s.toml", "--shard", &shard, "--out", &out],
        ));
        assert_eq!(rows_of(&dir.join(&out)).len(), 2);
    }
    let merged = hexa(
        dir,
        &[
            "study",
            "merge",
            "part0.jsonl",
            "part1.jsonl",
            "part2.jsonl",
            "-o",
            "merged.jsonl",
        ],
    );
    let err = ok(&merged);
    assert!(merged.1.contains("| navigation | 4 |"));
    assert!(
        err.contains("6 of 6 runs merged into `merged.jsonl`; none is absent"),
        "{err}"
    );
    assert_eq!(rows_of(&dir.join("merged.jsonl")), all);
    // And as bytes: each merged line is its shard's line, every number's digits the same (a
    // number read back one unit in the last place off would print differently).
    let lines = |files: &[&str]| {
        let mut lines: Vec<(u64, String)> = Vec::new();
        for f in files {
            let text = std::fs::read_to_string(crate::at(dir.join(f))).unwrap();
            for l in text.lines() {
                let r: Row = serde_json::from_str(l).unwrap();
                lines.push((r.index, l.to_string()));
            }
        }
        lines.sort();
        lines
    };
    assert_eq!(
        lines(&["merged.jsonl"]),
        lines(&["part0.jsonl", "part1.jsonl", "part2.jsonl"])
    );
    let complete = ["--complete", "-o", "complete.jsonl"];
    let parts = [
        "study",
        "merge",
        "part0.jsonl",
        "part1.jsonl",
        "part2.jsonl",
    ];
    ok(&hexa(dir, &[&parts[..], &complete].concat()));

    // Two of the three shards: the merge says which runs are absent, and which shard they
    // look like; with --complete that is an error (exit 1), the merged file written all the same.
    for (flags, code) in [(&["-o", "two.jsonl"][..], 0), (&complete[..], 1)] {
        let two = hexa(dir, &[&parts[..3], &parts[4..], flags].concat());
        let err = &two.2;
        assert_eq!(two.0, code, "{err}");
        assert!(
            err.contains("4 of 6 runs merged into")
                && err.contains("2 absent: runs 1, 4 (shard 1/3?)"),
            "{err}"
        );
        assert_eq!(
            err.contains("error: the merge is not complete"),
            code == 1,
            "{err}"
        );
        let out = dir.join(flags[flags.len() - 1]);
        assert_eq!(rows_of(&out).len(), 4);
    }

    // Resume: a results file with shard 0's rows and a row cut short by a kill; the study
    // runs the other four, and its file ends up with the six whole rows.
    let mut partial = std::fs::read(crate::at(dir.join("part0.jsonl"))).unwrap();
    partial.extend_from_slice(b"{\"index\":3,\"study\":\"");
    std::fs::write(dir.join("resumed.jsonl"), partial).unwrap();
    let err = ok(&hexa(dir, &["study", "s.toml", "--out", "resumed.jsonl"]));
    assert!(err.contains("2 done, 4 to run"), "{err}");
    assert_eq!(rows_of(&dir.join("resumed.jsonl")), all);
    // Again: nothing left to run.
    let err = ok(&hexa(dir, &["study", "s.toml", "--out", "resumed.jsonl"]));
    assert!(err.contains("6 done, 0 to run"), "{err}");

    // The shard from the environment, as a Kubernetes Indexed Job or a Slurm array sets it.
    let env = output(
        crate::cli::hexa()
            .current_dir(dir)
            .args(["study", "s.toml", "--shard", "env/3", "--out", "env1.jsonl"])
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env("JOB_COMPLETION_INDEX", "1"),
    );
    ok(&env);
    assert_eq!(
        rows_of(&dir.join("env1.jsonl")),
        rows_of(&dir.join("part1.jsonl"))
    );
    let none = hexa(dir, &["study", "s.toml", "--shard", "env/3"]);
    assert_eq!(none.0, 2);
    assert!(none.2.contains("JOB_COMPLETION_INDEX"));

    // A results file of another study is refused, not mixed in.
    std::fs::write(
        dir.join("s2.toml"),
        std::fs::read_to_string(crate::at(dir.join("s.toml")))
            .unwrap()
            .replace("seed = 5", "seed = 6"),
    )
    .unwrap();
    let other = hexa(dir, &["study", "s2.toml", "--out", "all.jsonl"]);
    assert_eq!(other.0, 2);
    assert!(other.2.contains("another study"));
}

#[test]
fn the_short_form_writes_csv_and_plots() {
    let tmp = study_temp();
    let dir = tmp.path();
    let args = [
        "study",
        "--automata",
        "navigation.ha",
        "--worlds",
        "worlds/n*.toml",
        "--until",
        "6",
        "--out",
        "runs.csv",
    ];
    ok(&hexa(dir, &[&args[..], &["--plots", "plots"]].concat()));
    let csv = std::fs::read_to_string(crate::at(dir.join("runs.csv"))).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 2, "{csv}");
    assert!(lines[0].starts_with("index,study,automaton,world,params,seed,noise,end,"));
    assert!(lines[1].contains(",navigation,worlds/near.toml,"));
    // Resumable from CSV too.
    let again = hexa(dir, &args);
    assert!(ok(&again).contains("1 done, 0 to run"));
    for plot in ["comparison.svg", "worst.svg"] {
        let svg = std::fs::read_to_string(crate::at(dir.join("plots").join(plot))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{plot}"
        );
    }
    let bad = hexa(
        dir,
        &[
            "study",
            "--automata",
            "navigation.ha",
            "--worlds",
            "nothing/*.toml",
        ],
    );
    assert_eq!(bad.0, 2);
    assert!(bad.2.contains("names no file"));
}

#[test]
fn hexa_world_writes_the_same_scenario_for_the_same_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    for (file, seed) in [("a.toml", "3"), ("b.toml", "3"), ("c.toml", "4")] {
        ok(&hexa(
            dir,
            &["world", "--kind", "maze", "--seed", seed, "-o", file],
        ));
    }
    let read = |f: &str| std::fs::read_to_string(crate::at(dir.join(f))).unwrap();
    assert_eq!(read("a.toml"), read("b.toml"));
    assert_ne!(read("a.toml"), read("c.toml"));
    hexa::world::Scenario::from_toml(&read("a.toml")).unwrap();
    // An imported problem.
    std::fs::write(
        dir.join("m.map"),
        "type octile\nheight 4\nwidth 6\nmap\n@@@@@@\n@....@\n@.@@.@\n@@@@@@\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("m.scen"),
        "version 1\n0\tm.map\t6\t4\t1\t1\t4\t2\t4.00000000\n",
    )
    .unwrap();
    ok(&hexa(
        dir,
        &[
            "world", "--import", "m.map", "--scen", "m.scen", "--cell", "0.5", "-o", "m.toml",
        ],
    ));
    let m = read("m.toml");
    assert!(m.contains("Published optimal length: 2 m"), "{m}");
    let s = hexa::world::Scenario::from_toml(&m).unwrap();
    assert_eq!(s.goal_global, [2.25, -1.25]);
    let bad = hexa(
        dir,
        &[
            "world", "--import", "m.map", "--scen", "m.scen", "--row", "1",
        ],
    );
    assert_eq!(bad.0, 2);
    assert!(bad.2.contains("--row 1"));
    // A problem that does not fit the map, and a line that is no problem: each at its line.
    std::fs::write(
        dir.join("blocked.scen"),
        "version 1\n0\tm.map\t6\t4\t1\t1\t0\t0\t4.0\n0\tm.map\t6\t4\t1\t1\t4\t2\t4.0\n",
    )
    .unwrap();
    std::fs::write(dir.join("short.scen"), "version 1\n0\tm.map\t6\n").unwrap();
    for (scen, said) in [
        (
            "blocked.scen",
            "error: blocked.scen: line 2: the goal (0, 0) is not a free cell of the map",
        ),
        (
            "short.scen",
            "error: short.scen:2:1: a problem has 9 tab-separated fields",
        ),
    ] {
        let (code, _, err) = hexa(dir, &["world", "--import", "m.map", "--scen", scen]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(said), "{err}");
    }
    let bad = hexa(dir, &["world", "--kind", "maze", "--size", "0.1"]);
    assert_eq!(bad.0, 2);
    assert!(bad.2.contains("--size"));
}

#[test]
fn the_example_studies_read_and_name_files_that_exist() {
    let root = Path::new(root!());
    let mut seen = 0;
    for entry in std::fs::read_dir(crate::at(root.join("examples/studies"))).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        seen += 1;
        let spec = parse_spec(&std::fs::read_to_string(crate::at(&path)).unwrap())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        Settings::from_spec(&spec).unwrap();
        let base = path.parent().unwrap();
        for (i, a) in spec.automata.iter().enumerate() {
            if let hexa::study::AutomatonSource::File(file) = a.source(i).unwrap() {
                assert!(base.join(file).is_file(), "{}: {file}", path.display(),);
            }
            param_sets(a, spec.seed, i).unwrap();
        }
        for (i, w) in spec.worlds.iter().enumerate() {
            w.source(i).unwrap();
        }
    }
    assert!(seen >= 2);
}

#[test]
fn an_interrupted_study_keeps_whole_rows_and_goes_on_when_started_again() {
    let tmp = study_temp();
    let dir = tmp.path();
    // Long runs (3 m straight at most 0.06 m/s), one at a time, so that SIGINT comes while runs
    // are left.
    let args = ["study", "long.toml", "--out", "runs.jsonl"];
    std::fs::write(
        dir.join("far.toml"),
        "name = \"far\"\nduration = 100.0\ngoal = [0.0, 3.0]\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("long.toml"),
        "seeds = 3\n[[automata]]\nfile = \"navigation.ha\"\ngrid = { v0 = [0.05, 0.06] }\n\
         [[worlds]]\nfiles = \"far.toml\"\n",
    )
    .unwrap();
    let mut child = crate::cli::hexa()
        .current_dir(dir)
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the first row (the study ends with its rows or with the signal's end).
    let results = dir.join("runs.jsonl");
    while std::fs::read_to_string(crate::at(&results)).map_or(true, |t| t.lines().next().is_none())
    {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let (code, _, err) = finish(child);
    let kept = rows_of(&results).len();
    if code == 130 {
        assert!(err.contains("run the same command again"), "{err}");
        assert!(kept < 6, "{kept}");
    } else {
        // The study had ended before the signal came.
        assert_eq!(code, 0, "{err}");
    }
    // Every row whole; started again, the study runs the rest and ends with all six.
    let again = ok(&hexa(dir, &args));
    assert!(
        again.contains(&format!("{kept} done, {} to run", 6 - kept)),
        "{again}"
    );
    assert_eq!(rows_of(&results).len(), 6);
}

#[test]
fn the_reference_offset_is_swept_as_a_robot_setting_of_every_world() {
    let spec = AutomatonSpec {
        file: Some("navigation.ha".into()),
        grid: [("robot.reference_offset".to_string(), vec![0.05, 0.2])].into(),
        ..AutomatonSpec::default()
    };
    let a = vec![AutomatonInput {
        name: "navigation".into(),
        text: NAVIGATION.into(),
        params: param_sets(&spec, 5, 0).unwrap(),
    }];
    let near = worlds().into_iter().take(1).collect();
    let p = Plan::new(a, near, Noise::from_tables(&[]).unwrap(), settings(1)).unwrap();
    assert_eq!(p.len(), 2);
    let rows = run_all(&p, 1, vec![0, 1]);
    assert_eq!(rows[0].params, "robot.reference_offset=0.05");
    assert_eq!(rows[1].params, "robot.reference_offset=0.2");
    for r in &rows {
        assert_ne!(r.end, RunEnd::Error, "{}", r.message);
    }
    // The reference point starts L ahead of the CoG, toward the goal 0.6 m ahead: its shortest
    // way is 0.15 m shorter with L = 0.2 than with L = 0.05 (the grid's length, to 2 cells).
    let (o0, o1) = (rows[0].optimal_m.unwrap(), rows[1].optimal_m.unwrap());
    assert!(((o0 - o1) - 0.15).abs() < 0.1, "{o0} {o1}");
    // And the runs differ: the reference point the automaton steers is another point.
    assert_ne!(rows[0].path_reference_m, rows[1].path_reference_m);

    // A value the robot refuses, and a key it does not have, are errors naming the entry.
    let zero = AutomatonSpec {
        grid: [("robot.reference_offset".to_string(), vec![0.0])].into(),
        ..spec.clone()
    };
    let e = param_sets(&zero, 5, 0).unwrap_err().to_string();
    assert!(
        e.starts_with("automata[0].grid.robot.reference_offset: 0"),
        "{e}"
    );
    let across = AutomatonSpec {
        grid: Default::default(),
        ranges: [("robot.reference_offset".to_string(), [-0.1, 0.1])].into(),
        samples: 2,
        ..spec.clone()
    };
    let e = param_sets(&across, 5, 0).unwrap_err().to_string();
    assert!(e.contains("must be non-zero"), "{e}");
    let unknown = AutomatonSpec {
        grid: [("robot.legs".to_string(), vec![6.0])].into(),
        ..spec
    };
    let e = param_sets(&unknown, 5, 0).unwrap_err().to_string();
    assert!(e.contains("not a robot setting"), "{e}");
}

#[test]
fn absent_runs_are_named_as_shards_when_they_are_whole_shards() {
    use hexa::study::absent_shards;
    // 24 runs, shard 2/3 missing: 2, 5, …, 23.
    let third: Vec<u64> = (2..24).step_by(3).collect();
    assert_eq!(absent_shards(24, &third), Some((vec![2], 3)));
    // Two of four missing: 1/4 and 3/4 are all the odd runs, shard 1/2.
    let odd: Vec<u64> = (1..24).step_by(2).collect();
    assert_eq!(absent_shards(24, &odd), Some((vec![1], 2)));
    // 0/4 and 3/4.
    let two: Vec<u64> = (0..24).filter(|i| i % 4 == 0 || i % 4 == 3).collect();
    assert_eq!(absent_shards(24, &two), Some((vec![0, 3], 4)));
    // A shard cut short (its last run there) is no whole shard; nor is one run alone (a
    // shard of one run is not guessed), nor everything or nothing.
    assert_eq!(absent_shards(24, &third[..third.len() - 1]), None);
    assert_eq!(absent_shards(24, &[23]), None);
    assert_eq!(absent_shards(24, &(0..24).collect::<Vec<_>>()), None);
    assert_eq!(absent_shards(24, &[]), None);
}

/// Holds the lock of `results` as a study would, with `pid` in its lock file.
fn hold_lock(results: &Path, pid: &str) -> std::fs::File {
    use std::io::Write;
    let mut name = results.file_name().unwrap().to_os_string();
    name.push(".lock");
    let mut f = std::fs::File::create(results.with_file_name(name)).unwrap();
    f.lock().unwrap();
    writeln!(f, "{pid}").unwrap();
    f
}

#[test]
fn a_results_file_has_one_writer_and_a_second_study_names_the_first() {
    let dir = study_temp();
    let dir = dir.path();
    let results = dir.join("runs.jsonl");
    // Another process holds the lock: the study exits 2 naming its pid, and runs nothing.
    let held = hold_lock(&results, "4242");
    for args in [
        &["study", "s.toml", "--out", "runs.jsonl"][..],
        &["study", "merge", "s.toml", "-o", "runs.jsonl"],
    ] {
        let second = hexa(dir, args);
        let err = &second.2;
        assert_eq!(second.0, 2, "{err}");
        assert!(
            err.contains("`runs.jsonl` is being written by another study (pid 4242;")
                && err.contains("runs.jsonl.lock")
                && err.contains("--wait"),
            "{err}"
        );
        assert!(!results.exists());
    }
    // With --wait it waits (it says so), and goes on once the holder lets go.
    let mut waiting = crate::cli::hexa()
        .current_dir(dir)
        .args(["study", "s.toml", "--out", "runs.jsonl", "--wait"])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut stderr = std::io::BufReader::new(waiting.stderr.take().unwrap());
    let mut line = String::new();
    std::io::BufRead::read_line(&mut stderr, &mut line).unwrap();
    assert!(
        line.contains("waiting for the study writing `runs.jsonl` (pid 4242)"),
        "{line}"
    );
    assert!(!results.exists(), "nothing is written while it waits");
    drop(held);
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    assert_eq!(finish(waiting).0, 0, "{rest}");
    assert_eq!(rows_of(&results).len(), 6);
    // The lock file is gone with its study.
    assert!(!dir.join("runs.jsonl.lock").exists());

    // A lock file left by a study that was killed (no process holds it) blocks nothing.
    std::fs::write(dir.join("stale.jsonl.lock"), "999999\n").unwrap();
    ok(&hexa(dir, &["study", "s.toml", "--out", "stale.jsonl"]));
    assert_eq!(rows_of(&dir.join("stale.jsonl")).len(), 6);
    assert!(!dir.join("stale.jsonl.lock").exists());
}

#[test]
fn a_study_started_twice_at_once_runs_once_and_the_second_names_the_first() {
    let dir = study_temp();
    let dir = dir.path();
    // Many long runs on one thread: the first study is still running when the second starts
    // (it is interrupted after).
    std::fs::write(
        dir.join("far.toml"),
        "name = \"far\"\nduration = 100.0\ngoal = [0.0, 3.0]\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("long.toml"),
        "seeds = 500\n[[automata]]\nfile = \"navigation.ha\"\n[[worlds]]\nfiles = \"far.toml\"\n",
    )
    .unwrap();
    let args = ["study", "long.toml", "--out", "runs.jsonl", "--quiet"];
    let mut first = crate::cli::hexa()
        .current_dir(dir)
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let pid = first.id().to_string();
    // The first holds the lock once its pid is in the lock file.
    let lock = dir.join("runs.jsonl.lock");
    while std::fs::read_to_string(crate::at(&lock)).map_or(true, |t| t.trim() != pid) {
        assert!(first.try_wait().unwrap().is_none(), "the first study ended");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = hexa(dir, &args);
    let err = &second.2;
    assert_eq!(second.0, 2, "{err}");
    assert!(err.contains(&format!("(pid {pid};")), "{err}");
    // Another study on the same file is refused the same way (before its rows could mix in).
    let other = hexa(dir, &["study", "s.toml", "--out", "runs.jsonl"]);
    assert_eq!(other.0, 2);
    assert!(other.2.contains(&format!("(pid {pid};")));
    let kill = Command::new("kill").args(["-INT", &pid]).status().unwrap();
    assert!(kill.success());
    let (end, _, _) = finish(first);
    assert!(end == 130 || end == 0, "{end}");
    // Each run at most once.
    let rows = rows_of(&dir.join("runs.jsonl"));
    let indices: std::collections::BTreeSet<u64> = rows
        .iter()
        .map(|r| serde_json::from_str::<Row>(r).unwrap().index)
        .collect();
    assert_eq!(indices.len(), rows.len());
}

#[test]
fn a_study_naming_no_parameter_of_its_automaton_is_refused_before_any_run() {
    let dir = study_temp();
    let dir = dir.path();
    // Line 4 names one it has and one it has not; line 7 a range of none; line 8 a variable.
    std::fs::write(
        dir.join("bad.toml"),
        "seed = 5\n[[automata]]\nfile = \"navigation.ha\"\ngrid = { v0 = [0.05], nonesuch = [1.0] }\n\
         samples = 2\n[automata.ranges]\ngoal_tol = [0.1, 0.2]\n\"robot.reference_offset\" = [0.1, 0.2]\n\
         [[worlds]]\nfiles = \"worlds/*.toml\"\n",
    )
    .unwrap();
    let out = hexa(dir, &["study", "bad.toml", "--out", "runs.jsonl"]);
    let err = &out.2;
    assert_eq!(out.0, 2, "{err}");
    assert!(
        err.contains("bad.toml:4:23: automata[0].grid.nonesuch: `navigation` has no parameter `nonesuch` (its real parameters: `v0`,"),
        "{err}"
    );
    assert!(
        err.contains(
            "bad.toml:7:1: automata[0].ranges.goal_tol: `navigation` has no parameter `goal_tol`"
        ),
        "{err}"
    );
    assert!(!err.contains("v0:") && !err.contains("robot."), "{err}");
    assert!(!dir.join("runs.jsonl").exists(), "nothing ran");
    // A parameter of another type, and a name that is no parameter.
    std::fs::write(
        dir.join("typed.ha"),
        "automaton typed\nparam home: vec2 = [0, 0]\nparam k = 1\nvar x: real = 0\n\
         behaviour b { der x = k }\ninitial b\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("typed.toml"),
        "[[automata]]\nfile = \"typed.ha\"\ngrid = { home = [1.0], x = [2.0], k = [3.0] }\n\
         [[worlds]]\nfiles = \"worlds/*.toml\"\n",
    )
    .unwrap();
    let out = hexa(dir, &["study", "typed.toml"]);
    let err = &out.2;
    assert_eq!(out.0, 2, "{err}");
    assert!(
        err.contains("typed.toml:3:10: automata[0].grid.home: `home` is a `vec2` parameter"),
        "{err}"
    );
    assert!(
        err.contains(
            "typed.toml:3:24: automata[0].grid.x: `x` is a variable of `typed`, not a parameter"
        ),
        "{err}"
    );
    assert!(!err.contains("grid.k"), "{err}");
}

#[test]
fn a_study_that_fails_after_its_runs_exits_1_and_keeps_its_rows_whole() {
    let dir = study_temp();
    let dir = dir.path();
    // The plots' directory cannot be made (its parent is a file): found only after the runs.
    std::fs::write(dir.join("afile"), "").unwrap();
    let out = hexa(
        dir,
        &[
            "study",
            "s.toml",
            "--out",
            "runs.jsonl",
            "--plots",
            "afile/plots",
        ],
    );
    let err = &out.2;
    assert_eq!(out.0, 1, "{err}");
    assert!(
        err.contains("error: cannot create `afile/plots`")
            && err
                .contains("note: 6 of the study's 6 runs are in `runs.jsonl` (6 of them run now)"),
        "{err}"
    );
    assert_eq!(rows_of(&dir.join("runs.jsonl")).len(), 6);

    // The results file cannot grow past 1 KiB (a full disk, as far as the study can tell; the
    // signal the limit raises is ignored, so writes fail with EFBIG): the study stops, cuts off
    // the row written in part and says how many rows it keeps.
    let (code, _, err) = output(Command::new("sh").current_dir(dir).args([
        "-c",
        "trap '' XFSZ; ulimit -f 2; exec \"$0\" \"$@\"",
        env!("CARGO_BIN_EXE_hexa"),
        "study",
        "s.toml",
        "--out",
        "full.jsonl",
    ]));
    assert_eq!(code, 1, "{err}");
    let kept = rows_of(&dir.join("full.jsonl")).len();
    assert!((1..6).contains(&kept), "{kept}");
    assert!(
        err.contains("error: cannot write `full.jsonl`")
            && err.contains(&format!(
                "note: {kept} of the study's 6 runs are in `full.jsonl` ({kept} of them run now), in whole rows; run the same command again to go on"
            )),
        "{err}"
    );
    // Started again without the limit, it runs the rest.
    let again = ok(&hexa(dir, &["study", "s.toml", "--out", "full.jsonl"]));
    assert!(
        again.contains(&format!("{kept} done, {} to run", 6 - kept)),
        "{again}"
    );
    assert_eq!(
        rows_of(&dir.join("full.jsonl")),
        rows_of(&dir.join("runs.jsonl"))
    );
}

#[test]
fn a_csv_results_file_of_other_columns_is_refused_not_appended_to() {
    let dir = study_temp();
    let dir = dir.path();
    ok(&hexa(
        dir,
        &["study", "s.toml", "--out", "runs.csv", "--shard", "0/2"],
    ));
    // The same rows without the `runs` column, as a hexa before it wrote them.
    let text = std::fs::read_to_string(crate::at(dir.join("runs.csv"))).unwrap();
    let old: String = text
        .lines()
        .map(|l| format!("{}\n", &l[..l.rfind(',').unwrap()]))
        .collect();
    assert!(old.starts_with("index,study,") && !old.lines().next().unwrap().ends_with(",runs"));
    std::fs::write(dir.join("old.csv"), &old).unwrap();
    let out = hexa(dir, &["study", "s.toml", "--out", "old.csv"]);
    let err = &out.2;
    assert_eq!(out.0, 2, "{err}");
    assert!(err.contains("`old.csv` has other columns"), "{err}");
    assert_eq!(
        std::fs::read_to_string(crate::at(dir.join("old.csv"))).unwrap(),
        old
    );
    // Its rows still merge (the merge cannot tell what is absent from them).
    let merged = hexa(dir, &["study", "merge", "old.csv", "-o", "new.jsonl"]);
    let err = ok(&merged);
    assert!(
        err.contains("3 runs merged into `new.jsonl` (how many runs the study has is unknown"),
        "{err}"
    );
}

#[test]
fn results_files_through_links_and_fifos() {
    let dir = study_temp();
    let dir = dir.path();
    ok(&hexa(
        dir,
        &["study", "s.toml", "--out", "runs.jsonl", "--shard", "0/3"],
    ));
    std::os::unix::fs::symlink("runs.jsonl", dir.join("link.jsonl")).unwrap();
    // The lock is beside the link's target: a holder of `runs.jsonl.lock` blocks a study that
    // names the file by its link.
    let held = hold_lock(&dir.join("runs.jsonl"), "77");
    let blocked = hexa(dir, &["study", "s.toml", "--out", "link.jsonl"]);
    assert_eq!(blocked.0, 2);
    assert!(blocked.2.contains("(pid 77;"));
    drop(held);
    // Resumed through the link: the target gets the rows, the link stays a link.
    let err = ok(&hexa(dir, &["study", "s.toml", "--out", "link.jsonl"]));
    assert!(err.contains("2 done, 4 to run"), "{err}");
    assert!(std::fs::symlink_metadata(dir.join("link.jsonl"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(rows_of(&dir.join("runs.jsonl")).len(), 6);
    // The merge writes through a link too.
    std::os::unix::fs::symlink("merged.jsonl", dir.join("mlink.jsonl")).unwrap();
    std::fs::write(dir.join("merged.jsonl"), "old\n").unwrap();
    ok(&hexa(
        dir,
        &["study", "merge", "runs.jsonl", "-o", "mlink.jsonl"],
    ));
    assert!(std::fs::symlink_metadata(dir.join("mlink.jsonl"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(
        rows_of(&dir.join("merged.jsonl")),
        rows_of(&dir.join("runs.jsonl"))
    );

    // A FIFO cannot be read back: a study refuses it as its results file, and runs nothing.
    let fifo = dir.join("fifo");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let refused = hexa(dir, &["study", "s.toml", "--out", "fifo"]);
    let err = &refused.2;
    assert_eq!(refused.0, 2, "{err}");
    assert!(err.contains("`fifo` is not a regular file"), "{err}");
    // The merge writes into it as it is (not replaced by a file), unlocked.
    let reader = std::thread::spawn(move || std::fs::read_to_string(crate::at(fifo)).unwrap());
    ok(&hexa(dir, &["study", "merge", "runs.jsonl", "-o", "fifo"]));
    let through = reader.join().unwrap();
    assert_eq!(
        through,
        std::fs::read_to_string(crate::at(dir.join("merged.jsonl"))).unwrap()
    );
    assert!(std::fs::symlink_metadata(dir.join("fifo"))
        .unwrap()
        .file_type()
        .is_fifo());
    assert!(!dir.join("fifo.lock").exists());
}

/// A study with failing runs beside the one of [`study_files`] (`e.toml`): an automaton that
/// does not load, and a noise setting that gives a world with its own `[noise]` two.
fn failing_study_files(dir: &Path) {
    std::fs::create_dir_all(dir.join("noisy")).unwrap();
    std::fs::write(dir.join("broken.ha"), "automaton broken\nbehaviour b {").unwrap();
    std::fs::write(
        dir.join("noisy/noisy.toml"),
        "name = \"noisy\"\nduration = 30.0\ngoal = [0.0, 0.6]\nobstacles = [[0.3, 0.3]]\n[noise]\nobstacle_sigma = 0.01\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("e.toml"),
        r#"seed = 2
until = 4.0
[[automata]]
file = "navigation.ha"
[[automata]]
file = "broken.ha"
[[worlds]]
files = ["worlds/near.toml", "noisy/noisy.toml"]
[[noise]]
name = "none"
[[noise]]
name = "some"
obstacle_sigma = 0.01
"#,
    )
    .unwrap();
}

/// The rows of a results file (CSV or JSON lines), by index, as JSON without wall time.
fn rows_in(path: &Path) -> Vec<String> {
    let bytes = std::fs::read(crate::at(path)).unwrap();
    let mut rows: Vec<Row> = if path.extension().is_some_and(|e| e == "csv") {
        csv::Reader::from_reader(&bytes[..])
            .deserialize()
            .map(Result::unwrap)
            .collect()
    } else {
        String::from_utf8(bytes)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    rows.sort_by_key(|r| r.index);
    bits(&rows)
}

#[test]
fn results_files_written_by_an_earlier_hexa_are_resumed_and_merged() {
    // `tests/data/study/`: the results of `s.toml` and `e.toml` as the hexa of before the rows'
    // ends were typed wrote them, in both formats. This one finds them done, resumes them cut
    // short with the same rows, and merges them.
    let dir = study_temp();
    let dir = dir.path();
    failing_study_files(dir);
    for (study, old, runs) in [
        ("s.toml", "all.jsonl", 6),
        ("s.toml", "all.csv", 6),
        ("e.toml", "e.jsonl", 8),
        ("e.toml", "e.csv", 8),
    ] {
        let data = crate::at(format!("tests/data/study/{old}"));
        let text = std::fs::read_to_string(&data).unwrap();
        let expected = rows_in(&data);
        assert_eq!(expected.len(), runs, "{old}");
        std::fs::write(dir.join(old), &text).unwrap();
        let err = ok(&hexa(dir, &["study", study, "--out", old, "--quiet"]));
        assert!(
            err.contains(&format!("{runs} done, 0 to run")),
            "{old}: {err}"
        );
        assert_eq!(std::fs::read_to_string(dir.join(old)).unwrap(), text);

        // Its first rows and one cut short by a kill: the rest are run again, to the same rows.
        let cut = format!("cut-{old}");
        let keep: usize = if old.ends_with(".csv") { 4 } else { 3 };
        let mut partial: String = text.lines().take(keep).map(|l| format!("{l}\n")).collect();
        partial.push_str(&text.lines().nth(keep).unwrap()[..20]);
        std::fs::write(dir.join(&cut), partial).unwrap();
        let err = ok(&hexa(dir, &["study", study, "--out", &cut, "--quiet"]));
        assert!(
            err.contains(&format!("3 done, {} to run", runs - 3)),
            "{cut}: {err}"
        );
        assert_eq!(rows_in(&dir.join(&cut)), expected, "{cut}");

        let merged = format!("merged-{old}");
        let err = ok(&hexa(dir, &["study", "merge", old, "-o", &merged]));
        assert!(
            err.contains(&format!(
                "{runs} of {runs} runs merged into `{merged}`; none is absent"
            )),
            "{err}"
        );
        assert_eq!(rows_in(&dir.join(&merged)), expected, "{merged}");
    }
}

#[test]
fn a_study_sets_its_runs_detectors_and_a_bad_setting_is_refused_at_its_line() {
    let dir = study_temp();
    let dir = dir.path();
    // hard_switch chatters in simulation I and stops there; the study's `on_chatter = "warn"`
    // lets its run go on to the time limit, over the world's own (stop).
    std::fs::write(
        dir.join("hard.ha"),
        std::fs::read_to_string(crate::at("examples/findings/hard_switch.ha")).unwrap(),
    )
    .unwrap();
    std::fs::write(
        dir.join("sim1.toml"),
        std::fs::read_to_string(crate::at("examples/scenarios/sim1.toml")).unwrap(),
    )
    .unwrap();
    let head = "until = 5.0\n[[automata]]\nfile = \"hard.ha\"\n[[worlds]]\nfiles = \"sim1.toml\"\n";
    let study = |name: &str, rest: &str| {
        std::fs::write(dir.join(name), format!("{head}{rest}")).unwrap();
    };
    study("stop.toml", "");
    study("warn.toml", "[detectors]\non_chatter = \"warn\"\n");
    let mut ends = Vec::new();
    for name in ["stop", "warn"] {
        let out = format!("{name}.jsonl");
        ok(&hexa(
            dir,
            &["study", &format!("{name}.toml"), "--out", &out, "--quiet"],
        ));
        let rows = rows_of(&dir.join(&out));
        let row: Row = serde_json::from_str(&rows[0]).unwrap();
        ends.push((row.end, row.study));
    }
    assert_eq!(ends[0].0, RunEnd::Chattering);
    assert_eq!(ends[1].0, RunEnd::TimeLimit);
    assert_ne!(
        ends[0].1, ends[1].1,
        "the settings are the study's: its fingerprint"
    );

    // Out of its range, of the wrong kind, no such option; `event_tol` above a world's step.
    // Each refused before any run (exit 2), at the study file's line and column.
    for (rest, said) in [
        (
            "[detectors]\nmax_jumps = 0\n",
            "bad.toml:7:13: `detectors.max_jumps` must be a whole number from 1 to 1000000, not 0",
        ),
        (
            "[detectors]\non_chatter = 1\n",
            "bad.toml:7:14: `detectors.on_chatter` must be \"warn\", \"stop\" or \"slide\", not 1",
        ),
        (
            "[detectors]\nmax_jump = 1\n",
            "bad.toml:7:1: `detectors.max_jump`: not an option a study sets (known: max_jumps, event_tol,",
        ),
        (
            "[detectors]\nevent_tol = 0.5\n",
            "bad.toml:7:13: world `sim1.toml`: `detectors.event_tol` must be a number of seconds from 1e-12 up to, not including, the step dt = 0.01 s, not 0.5",
        ),
        (
            "[[noise]]\nobstacle_sigma = 0.01\n",
            "bad.toml:6:1: noise[0]: give its `name` (a string)",
        ),
    ] {
        study("bad.toml", rest);
        let (code, _, err) = hexa(dir, &["study", "bad.toml", "--out", "bad.jsonl"]);
        assert_eq!(code, 2, "{rest}: {err}");
        assert!(err.contains(said), "{rest}: {err}");
        assert!(!dir.join("bad.jsonl").exists(), "{rest}: nothing ran");
    }
    // Of the worlds' entries, the entry.
    std::fs::write(
        dir.join("bad.toml"),
        "[[automata]]\nfile = \"hard.ha\"\n[[worlds]]\nfiles = \"sim1.toml\"\ngenerate = \"maze\"\n",
    )
    .unwrap();
    let (_, _, err) = hexa(dir, &["study", "bad.toml"]);
    assert!(
        err.contains("bad.toml:3:1: worlds[0]: give exactly one of"),
        "{err}"
    );
}

#[test]
fn a_results_file_a_merge_or_a_shard_that_cannot_be_read_is_refused_at_its_place() {
    let dir = study_temp();
    let dir = dir.path();
    ok(&hexa(
        dir,
        &["study", "s.toml", "--out", "a.jsonl", "--shard", "0/2"],
    ));
    let text = std::fs::read_to_string(dir.join("a.jsonl")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let refused = |args: &[&str], said: &str| {
        let (code, _, err) = hexa(dir, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(said), "{args:?}: {err}");
    };
    // A row that is no row, at its line; in a resume and in a merge.
    let bad: String = [lines[0].as_str(), "{\"index\": \"x\"}", lines[1].as_str()]
        .iter()
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.join("bad.jsonl"), bad).unwrap();
    refused(
        &["study", "s.toml", "--out", "bad.jsonl"],
        "error: bad.jsonl:2: ",
    );
    refused(
        &["study", "merge", "bad.jsonl", "-o", "m.jsonl"],
        "error: bad.jsonl:2: ",
    );
    // A run in two files with two results.
    let mut row: Row = serde_json::from_str(&lines[0]).unwrap();
    row.sim_time_s += 1.0;
    lines[0] = serde_json::to_string(&row).unwrap();
    std::fs::write(dir.join("other.jsonl"), format!("{}\n", lines[0])).unwrap();
    refused(
        &["study", "merge", "a.jsonl", "other.jsonl", "-o", "m.jsonl"],
        &format!(
            "error: run {} is in two files with different results (`other.jsonl`)",
            row.index
        ),
    );
    // Another study's rows.
    row.study = "0123456789abcdef".into();
    std::fs::write(
        dir.join("other.jsonl"),
        serde_json::to_string(&row).unwrap() + "\n",
    )
    .unwrap();
    refused(
        &["study", "merge", "a.jsonl", "other.jsonl", "-o", "m.jsonl"],
        "error: `other.jsonl` holds runs of another study (fingerprint 0123456789abcdef, not ",
    );
    refused(
        &["study", "s.toml", "--out", "other.jsonl"],
        "error: `other.jsonl` holds runs of another study (fingerprint 0123456789abcdef, this study's ",
    );
    // A shard that is none.
    refused(
        &["study", "s.toml", "--shard", "3/3"],
        "error: --shard: a shard K/N needs 0 <= K < N, not 3/3",
    );
    refused(
        &["study", "s.toml", "--shard", "x/3"],
        "error: --shard: the shard's K must be a whole number, not `x`",
    );
}

#[test]
fn a_study_fills_its_own_markers_of_a_markdown_file_and_keeps_the_rest() {
    use hexa::study::summary::{fill_markdown, MarkdownError};
    let mut s = Summary::new(0);
    s.add(&Row {
        automaton: "x".into(),
        world: "examples/scenarios/sim1.toml".into(),
        end: RunEnd::Arrived,
        optimal_m: Some(1.0),
        path_reference_m: 1.25,
        path_cog_m: 1.5,
        sim_time_s: 32.84,
        ratio: Some(1.25),
        ..Row::default()
    });
    let text = "# T\n\nbefore\n<!-- study a summary -->\nstale\n<!-- end study -->\nbetween\n<!-- study b summary -->\nother's\n<!-- end study -->\n<!-- study a runs -->\n<!-- end study -->\nafter";
    let filled = fill_markdown(text, "a", &s).unwrap();
    let expected = format!(
        "# T\n\nbefore\n<!-- study a summary -->\n{}<!-- end study -->\nbetween\n<!-- study b summary -->\nother's\n<!-- end study -->\n<!-- study a runs -->\n| automaton | sim1 |\n|---|---|\n| x | arrived, 32.8 s, 1.50 m |\n<!-- end study -->\nafter",
        s.table()
    );
    assert_eq!(filled, expected);
    // Filled again: the same.
    assert_eq!(fill_markdown(&filled, "a", &s).unwrap(), filled);
    assert_eq!(
        fill_markdown(text, "c", &s),
        Err(MarkdownError::NoMarker { study: "c".into() })
    );
    assert_eq!(
        fill_markdown(
            "x\n<!-- study a nonesuch -->\n<!-- end study -->\n",
            "a",
            &s
        ),
        Err(MarkdownError::UnknownTable {
            line: 2,
            name: "nonesuch".into()
        })
    );
    assert_eq!(
        fill_markdown("<!-- study a summary -->\nno end\n", "a", &s),
        Err(MarkdownError::Unclosed { line: 1 })
    );
}

#[test]
fn a_markdown_file_without_the_studys_markers_is_refused_before_any_run() {
    let dir = study_temp();
    let dir = dir.path();
    study_files(dir);
    std::fs::write(dir.join("notes.md"), "# Notes\n\nno markers\n").unwrap();
    let (code, _, err) = hexa(
        dir,
        &["study", "s.toml", "--markdown", "notes.md", "--quiet"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--markdown `notes.md`: no marker `<!-- study s TABLE -->`"),
        "{err}"
    );
    assert!(!dir.join("s.jsonl").exists(), "nothing ran");
}

/// Runs `study` (a file of examples/studies/) with `--markdown` into a copy of the page `docs`
/// and holds the copy to the page: the page's tables between `marker` and the rest are what the
/// study writes, so its figures cannot go stale.
fn assert_the_page_is_the_study_rerun(study: &str, docs: &str, marker: &str) {
    let dir = tempfile::tempdir().unwrap();
    let docs = crate::at(docs);
    let page = dir.path().join(docs.file_name().unwrap());
    std::fs::copy(&docs, &page).unwrap();
    let out = dir.path().join("rows.jsonl");
    let (code, _, err) = crate::cli::run(&[
        "study",
        study,
        "--out",
        out.to_str().unwrap(),
        "--markdown",
        page.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let written = std::fs::read_to_string(&page).unwrap();
    assert!(written.contains(marker), "{written}");
    assert_eq!(
        written,
        std::fs::read_to_string(&docs).unwrap(),
        "{}'s tables are not the study's: rerun `hexa study {study} --markdown` into it",
        docs.display()
    );
}

#[test]
fn the_tables_of_docs_baselines_are_the_baselines_study_rerun() {
    assert_the_page_is_the_study_rerun(
        "examples/studies/baselines.toml",
        "docs/baselines.md",
        "<!-- study baselines summary -->",
    );
}

#[test]
fn the_tables_of_docs_reactive_are_the_reactive_robustness_study_rerun() {
    // The small study of docs/reactive.md (automata/tangent.ha on ten worlds, each also moved
    // and turned). The full comparison's tables (`reactive`, 2,700 runs) are left as they are
    // by this study.
    assert_the_page_is_the_study_rerun(
        "examples/studies/reactive_robustness.toml",
        "docs/reactive.md",
        "<!-- study reactive_robustness robustness -->",
    );
}

/// Three problems of the study of larger worlds (`examples/studies/moving_ai.toml`, 864 runs:
/// docs/reactive.md, "Larger worlds"), one on each map, run again: each of its 18 runs ends as
/// the study's did, at the same time, with the same path and switches
/// (`tests/data/study/moving_ai_three.jsonl`, those rows of the study behind the page). A
/// change to a behaviour set or the plant that moves them leaves the page's tables stale: rerun
/// the study into it and these rows from it.
#[test]
fn three_problems_of_the_larger_worlds_study_run_as_the_page_s_study_ran_them() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(root!());
    let full = std::fs::read_to_string(crate::at("examples/studies/moving_ai.toml")).unwrap();
    let automata = &full[full.find("[[automata]]").unwrap()..full.find("[[worlds]]").unwrap()];
    let mut spec = format!(
        "name = \"three\"\nseed = 1\n{}",
        automata.replace("../../", &format!("{}/", root.display()))
    );
    for (map, row) in [("random", 0), ("maze", 37), ("rooms", 0)] {
        let maps = root.join("examples/maps");
        spec += &format!(
            "[[worlds]]\nimport = \"{0}/{map}.map\"\nscen = \"{0}/{map}.map.scen\"\n\
             rows = [{row}]\ncell = 0.5\n",
            maps.display()
        );
    }
    std::fs::write(dir.path().join("three.toml"), spec).unwrap();
    let out = dir.path().join("rows.jsonl");
    let (code, _, err) = crate::cli::run(&[
        "study",
        dir.path().join("three.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let key = |r: &serde_json::Value| {
        [
            "automaton",
            "world",
            "end",
            "sim_time_s",
            "path_cog_m",
            "switches",
        ]
        .map(|k| r[k].clone())
    };
    let read = |text: String| {
        let mut rows: Vec<_> = text
            .lines()
            .map(|l| key(&serde_json::from_str(l).unwrap()))
            .collect();
        rows.sort_by_key(|r| (r[1].to_string(), r[0].to_string()));
        rows
    };
    let ran = read(std::fs::read_to_string(&out).unwrap());
    let kept =
        read(std::fs::read_to_string(crate::at("tests/data/study/moving_ai_three.jsonl")).unwrap());
    assert_eq!((ran.len(), kept.len()), (18, 18));
    for (r, k) in ran.iter().zip(&kept) {
        assert_eq!(r, k, "a run of examples/studies/moving_ai.toml ends otherwise than the study behind docs/reactive.md");
    }
}

#[test]
fn the_anchor_tables_of_docs_studies_are_the_anchor_study_rerun() {
    // The replanner, automata/memory.ha, the paper's automaton and Bug2 on 10 mazes and 10
    // rooms: 80 runs.
    assert_the_page_is_the_study_rerun(
        "examples/studies/anchor.toml",
        "docs/studies.md",
        "<!-- study anchor summary -->",
    );
}
