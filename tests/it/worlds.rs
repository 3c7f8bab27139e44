//! Worlds made for studies: the occupancy grid's shortest paths on hand-written maps of known
//! lengths, the Moving AI importer on maps written from the format's description, and the
//! seeded generator (stable output, reachable start and goal).

use hexa::world::generate::{generate, Kind, Spec};
use hexa::world::grid::{optimal_length, Grid, OptimalError, OptimalSettings};
use hexa::world::movingai::{
    boundary_walls, check_problem, heading_towards, parse_map, parse_scen, to_scenario,
    ImportSettings, ProblemError,
};
use hexa::world::{ObstacleMap, Scenario, Wall};

const SQRT2: f64 = std::f64::consts::SQRT_2;

/// A grid from rows of `.` (free) and `#` (blocked), row 0 first.
fn grid(rows: &[&str]) -> Grid {
    let mut g = Grid::new(rows[0].len(), rows.len());
    for (y, r) in rows.iter().enumerate() {
        for (x, c) in r.chars().enumerate() {
            g.set_blocked(x, y, c == '#');
        }
    }
    g
}

// ---------------------------------------------------------------- the grid

#[test]
fn shortest_paths_on_hand_written_grids_have_their_known_lengths() {
    // (grid, start, goal, length in cells; exact up to 1e-12)
    let open = grid(&[".....", ".....", ".....", ".....", "....."]);
    type Case = (Grid, (usize, usize), (usize, usize), Option<f64>);
    let cases: Vec<Case> = vec![
        // Straight along a row, and the diagonal of a square.
        (open.clone(), (0, 0), (4, 0), Some(4.0)),
        (open.clone(), (0, 0), (4, 4), Some(4.0 * SQRT2)),
        // A knight-like offset: one diagonal step and one straight.
        (open.clone(), (0, 0), (2, 1), Some(1.0 + SQRT2)),
        (open, (2, 2), (2, 2), Some(0.0)),
        // A wall across with a gap at the end: around it.
        (
            grid(&[".....", "####.", "....."]),
            (0, 0),
            (0, 2),
            // (0,0) → (3,0) 3, diagonal to (4,1)? cuts (3,1) and (4,0): (4,0) is free but
            // (3,1) is blocked, so no: (0,0)→(4,0) 4, (4,0)→(4,1) 1, (4,1)→(4,2) 1, back 4.
            Some(10.0),
        ),
        // Sealed off.
        (grid(&["..#..", "..#..", "..#.."]), (0, 0), (4, 0), None),
        // Two blocked cells touching at a corner: the diagonal between them is cut.
        (grid(&[".#", "#."]), (0, 0), (1, 1), None),
        // The start itself blocked.
        (grid(&["#..", "..."]), (0, 0), (2, 1), None),
    ];
    for (i, (g, s, t, want)) in cases.into_iter().enumerate() {
        let got = g.shortest(s, t);
        match (got, want) {
            (Some(a), Some(b)) => assert!((a - b).abs() < 1e-12, "case {i}: {a} != {b}"),
            (a, b) => assert_eq!(a, b, "case {i}"),
        }
    }
}

#[test]
fn the_optimal_length_in_open_space_is_the_straight_line_within_the_resolution() {
    let empty = ObstacleMap::new(Vec::new());
    let settings = OptimalSettings {
        clearance_m: 0.2,
        resolution_m: 0.05,
    };
    // Along an axis the octile way is straight: within a cell of the distance.
    let l = optimal_length(&empty, [0.01, 0.01], [3.01, 0.01], settings).unwrap();
    assert!((l - 3.0).abs() <= 0.05 + 1e-9, "{l}");
    // At any angle: the way shortened by line of sight is the straight line (no octile excess,
    // which would be 5 % here).
    for goal in [[2.0, 2.0], [3.0, 1.2], [-0.7, 2.9]] {
        let l = optimal_length(&empty, [0.0, 0.0], goal, settings).unwrap();
        let straight = goal[0].hypot(goal[1]);
        assert!(
            (l - straight).abs() <= 1e-9,
            "{goal:?}: {l} against {straight}"
        );
    }
}

#[test]
fn the_optimal_length_goes_round_a_wall_and_through_gaps_wider_than_the_clearance() {
    let wall = |from: [f64; 2], to: [f64; 2]| {
        Wall {
            from,
            to,
            spacing: 0.02,
        }
        .points()
    };
    let settings = OptimalSettings {
        clearance_m: 0.2,
        resolution_m: 0.02,
    };
    // A wall across x in [-1, 1] at y = 1, from (0, 0) to (0, 2): round the disc of radius c
    // about an end, (1, 1), at d = √2 from start and goal: two tangents √(d² − c²) and the arc
    // between their points, of 2·(3π/4 − acos(c/d)) about the end. The way is at most 2 %
    // longer (it bends at cell centres), and shorter by a cell at most (the clearance is
    // measured from cell centres).
    let map = ObstacleMap::new(wall([-1.0, 1.0], [1.0, 1.0]));
    let l = optimal_length(&map, [0.0, 0.0], [0.0, 2.0], settings).unwrap();
    let (c, d) = (0.2f64, std::f64::consts::SQRT_2);
    let arc = 2.0 * (3.0 * std::f64::consts::FRAC_PI_4 - (c / d).acos());
    let exact = 2.0 * (d * d - c * c).sqrt() + arc * c;
    assert!((3.17..3.175).contains(&exact), "{exact}");
    assert!(
        l >= exact - 0.02 && l <= exact * 1.02,
        "{l} against {exact}"
    );
    // A gap of 0.3 m (narrower than 2c = 0.4 m) in a closed ring of walls is shut; 0.6 m is open.
    for (gap, open) in [(0.3, false), (0.6, true)] {
        let mut points = Vec::new();
        points.extend(wall([-1.0, 1.0], [-gap / 2.0, 1.0]));
        points.extend(wall([gap / 2.0, 1.0], [1.0, 1.0]));
        points.extend(wall([1.0, 1.0], [1.0, -1.0]));
        points.extend(wall([1.0, -1.0], [-1.0, -1.0]));
        points.extend(wall([-1.0, -1.0], [-1.0, 1.0]));
        let map = ObstacleMap::new(points);
        let got = optimal_length(&map, [0.0, 0.0], [0.0, 2.0], settings);
        if open {
            let l = got.unwrap();
            assert!((l - 2.0).abs() < 0.05, "gap {gap}: {l}");
        } else {
            assert_eq!(got, Err(OptimalError::Unreachable), "gap {gap}");
        }
    }
}

#[test]
fn optimal_length_settings_out_of_range_are_errors_not_panics() {
    let empty = ObstacleMap::new(vec![[0.0, 0.0]]);
    for (c, r) in [
        (-1.0, 0.05),
        (0.1, 0.0),
        (f64::NAN, 0.05),
        (0.1, f64::INFINITY),
    ] {
        let s = OptimalSettings {
            clearance_m: c,
            resolution_m: r,
        };
        assert!(matches!(
            optimal_length(&empty, [1.0, 1.0], [2.0, 2.0], s),
            Err(OptimalError::Settings { .. })
        ));
    }
    let fine = OptimalSettings {
        clearance_m: 0.1,
        resolution_m: 1e-6,
    };
    assert!(matches!(
        optimal_length(&empty, [0.0, 0.0], [100.0, 100.0], fine),
        Err(OptimalError::TooManyCells { .. })
    ));
    assert_eq!(
        optimal_length(
            &empty,
            [f64::NAN, 0.0],
            [1.0, 1.0],
            OptimalSettings::default()
        ),
        Err(OptimalError::NotFinite)
    );
}

// ---------------------------------------------------------------- Moving AI

/// A map written for this test from the format's description: a room with a pillar and a
/// pocket, every kind of cell character.
const MAP: &str = "type octile
height 6
width 8
map
@@@@@@@@
@..G...@
@.S.@@.@
@...@..@
@T.....@
@@@@OWW@
";

/// Problems on MAP with their octile lengths, worked out by hand (below).
const SCEN: &str = "version 1
0\ttest.map\t8\t6\t1\t1\t6\t1\t5.00000000
0\ttest.map\t8\t6\t1\t1\t6\t3\t7.00000000
1\ttest.map\t8\t6\t2\t4\t6\t4\t4.00000000
1\ttest.map\t8\t6\t1\t3\t5\t3\t5.41421356
";
// Row 0: five steps east along row 1.
// Row 1: (1,1) to (6,3) past the pillar (4,2), (5,2), (4,3). Over it: east to (6,1), 5, and
//   south 2: 7; the diagonal (5,1)→(6,2) would cut (5,2). Under it: (1,1)→(2,2)→(3,3) 2√2,
//   (3,3)→(3,4) 1 ((3,3)→(4,4) cuts (4,3)), (3,4)→(5,4) 2, (5,4)→(6,3) √2: 3 + 3√2 ≈ 7.24.
// Row 2: four steps east along row 4.
// Row 3: (1,3)→(2,3) 1, (2,3)→(3,4) √2 ((1,3)→(2,4) cuts the tree at (1,4)), (3,4)→(5,4) 2,
//   (5,4)→(5,3) 1 ((4,4)→(5,3) cuts (4,3)): 4 + √2.

#[test]
fn a_hand_written_map_and_its_problems_are_read_and_searched() {
    let map = parse_map(MAP).unwrap();
    assert_eq!((map.grid.width(), map.grid.height()), (8, 6));
    // `.`, `G`, `S` free; `@`, `O`, `T`, `W` blocked.
    assert!(map.grid.is_free(3, 1) && map.grid.is_free(2, 2));
    assert!(!map.grid.is_free(1, 4) && !map.grid.is_free(4, 5) && !map.grid.is_free(5, 5));
    let problems = parse_scen(SCEN).unwrap();
    assert_eq!(problems.len(), 4);
    assert_eq!(problems[1].start, (1, 1));
    assert_eq!(problems[1].goal, (6, 3));
    assert_eq!(problems[1].optimal_cells, 7.0);
    assert_eq!(problems[2].line, 4);
    let searched: Vec<f64> = problems
        .iter()
        .map(|p| {
            check_problem(&map, p).unwrap();
            map.grid.shortest(p.start, p.goal).unwrap()
        })
        .collect();
    // The published lengths have eight decimals.
    for (got, p) in searched.iter().zip(&problems) {
        assert!((got - p.optimal_cells).abs() < 1e-8, "{searched:?}");
    }
}

#[test]
fn the_formats_example_has_its_published_length() {
    let map =
        parse_map("type octile\nheight 4\nwidth 6\nmap\n@@@@@@\n@....@\n@.@@.@\n@@@@@@\n").unwrap();
    let p = &parse_scen("version 1\n0\texample.map\t6\t4\t1\t1\t4\t2\t4.00000000\n").unwrap()[0];
    let l = map.grid.shortest(p.start, p.goal).unwrap();
    assert!((l - p.optimal_cells).abs() < 1e-9, "{l}");
}

#[test]
fn bad_maps_and_scenarios_are_errors_with_their_line_and_column() {
    let cases: &[(&str, usize, usize, &str)] = &[
        (
            "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n",
            6,
            2,
            "`x`",
        ),
        (
            "type octile\nheight 2\nwidth 3\nmap\n...\n..\n",
            6,
            3,
            "width",
        ),
        (
            "type octile\nheight 3\nwidth 3\nmap\n...\n...\n",
            6,
            1,
            "height",
        ),
        ("type octile\nheight two\nwidth 3\nmap\n", 2, 8, "height"),
        ("type octile\nwidth 3\nheight 2\nmap\n", 2, 1, "height"),
        // Too large: at the width (the line that makes it so), naming the height's line.
        (
            "type octile\nheight 100000\nwidth 100000\nmap\n",
            3,
            7,
            "100000 × 100000 cells (height at line 2) is larger than 64000000",
        ),
        // A header cut short: the line after the last.
        ("type octile\nheight 4\n", 3, 1, "ends before `width`"),
        ("", 1, 1, "ends before `type`"),
    ];
    for (text, line, column, word) in cases {
        let e = parse_map(text).unwrap_err();
        assert_eq!((e.line, e.column), (*line, *column), "{text:?}: {e}");
        assert!(e.message.contains(word), "{e}");
    }
    let scens: &[(&str, usize, usize, &str)] = &[
        ("version 2\n", 1, 9, "version 1"),
        ("0\ta.map\n", 1, 1, "version 1"),
        ("version 1\n0\ta.map\t8\t6\t1\n", 2, 1, "9 tab-separated"),
        (
            "version 1\n0\ta.map\t8\t6\t1\tx\t6\t1\t5\n",
            2,
            15,
            "start y",
        ),
        (
            "version 1\n0\ta.map\t8\t6\t1\t1\t6\t1\tnan\n",
            2,
            21,
            "optimal",
        ),
    ];
    for (text, line, column, word) in scens {
        let e = parse_scen(text).unwrap_err();
        assert_eq!((e.line, e.column), (*line, *column), "{text:?}: {e}");
        assert!(e.message.contains(word), "{e}");
    }
    // A problem that does not fit its map.
    let map = parse_map(MAP).unwrap();
    let mut p = parse_scen(SCEN).unwrap()[0].clone();
    p.goal = (0, 0);
    let e = check_problem(&map, &p).unwrap_err();
    let line = p.line;
    assert_eq!(
        e,
        ProblemError::NotFree {
            line,
            what: "goal",
            cell: (0, 0)
        }
    );
    assert_eq!(
        e.to_string(),
        format!("line {line}: the goal (0, 0) is not a free cell of the map")
    );
    p.map_width = 9;
    let e = check_problem(&map, &p).unwrap_err();
    assert!(
        matches!(
            e,
            ProblemError::Size {
                problem: (9, 6),
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("9 × 6"), "{e}");
}

#[test]
fn an_imported_world_has_walls_on_the_cell_boundaries_and_faces_its_goal() {
    // One free cell: its four sides are the walls.
    let one = parse_map("type octile\nheight 3\nwidth 3\nmap\n@@@\n@.@\n@@@\n").unwrap();
    let walls = boundary_walls(&one, 1.0, 0.25);
    assert_eq!(walls.len(), 4);
    let mut ends: Vec<[f64; 4]> = walls
        .iter()
        .map(|w| [w.from[0], w.from[1], w.to[0], w.to[1]])
        .collect();
    ends.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(
        ends,
        vec![
            [1.0, -2.0, 2.0, -2.0],
            [1.0, -1.0, 1.0, -2.0],
            [1.0, -1.0, 2.0, -1.0],
            [2.0, -1.0, 2.0, -2.0],
        ]
    );
    // A free row of the map's width: its border is the map's edge, joined into long walls.
    let row = parse_map("type octile\nheight 1\nwidth 4\nmap\n....\n").unwrap();
    assert_eq!(boundary_walls(&row, 0.5, 0.1).len(), 4);
    // Every obstacle point lies on a cell boundary (a multiple of the cell in x or y), and no
    // free cell's centre is within half a cell of one.
    let map = parse_map(MAP).unwrap();
    let settings = ImportSettings {
        cell_m: 0.25,
        spacing_m: 0.05,
        duration_s: 100.0,
    };
    let s = to_scenario(&map, (1, 1), (6, 3), settings, "t", "");
    let points = s.obstacle_points();
    assert!(!points.is_empty());
    for p in &points {
        let on = |v: f64| ((v / 0.25).round() * 0.25 - v).abs() < 1e-9;
        assert!(on(p[0]) || on(p[1]), "{p:?}");
    }
    let index = ObstacleMap::new(points);
    for y in 0..6 {
        for x in 0..8 {
            if map.grid.is_free(x as i64, y as i64) {
                let c = hexa::world::movingai::cell_centre(0.25, (x, y));
                assert!(index.nearest_distance(c).unwrap() >= 0.125 - 1e-9);
            }
        }
    }
    // The start at the start cell's centre, facing the goal's: (0.375, −0.375) to
    // (1.625, −0.875).
    let st = s.robot.start;
    assert_eq!([st.x, st.y], [0.375, -0.375]);
    assert_eq!(s.goal_global, [1.625, -0.875]);
    let heading = [-st.theta.sin(), st.theta.cos()];
    let d = [1.25, -0.5];
    let cross = heading[0] * d[1] - heading[1] * d[0];
    assert!(cross.abs() < 1e-12 && heading[0] * d[0] + heading[1] * d[1] > 0.0);
    assert_eq!(heading_towards([0.0, 0.0], [0.0, 1.0]), 0.0);
    // The scenario file reads back to the same world.
    assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s);
}

// ---------------------------------------------------------------- the generator

#[test]
fn a_generated_world_is_the_same_for_the_same_seed_and_differs_for_another() {
    for kind in Kind::ALL {
        let spec = |seed| Spec {
            kind,
            seed,
            size_m: kind.default_size_m(),
        };
        let a = generate(spec(7)).unwrap();
        let b = generate(spec(7)).unwrap();
        assert_eq!(a.scenario.to_toml(), b.scenario.to_toml(), "{kind:?}");
        assert_eq!(a.optimal_m.to_bits(), b.optimal_m.to_bits());
        let c = generate(spec(8)).unwrap();
        assert_ne!(a.scenario.to_toml(), c.scenario.to_toml(), "{kind:?}");
        assert_eq!(a.scenario.name, format!("{}-7", kind.name()));
        // What `hexa world` writes reads back to the same world.
        assert_eq!(
            Scenario::from_toml(&a.scenario.to_toml()).unwrap(),
            a.scenario
        );
    }
}

#[test]
fn generated_worlds_stay_what_they_were() {
    // The generator's output is part of a study's reproducibility: a change to it (or to the
    // pinned generator) shows here. The maze of seed 1 is a perfect maze of 5 × 5 cells of
    // 0.8 m: 4 border walls and 16 inner walls (40 inner edges, 24 joined by the tree).
    let maze = generate(Spec {
        kind: Kind::Maze,
        seed: 1,
        size_m: 4.0,
    })
    .unwrap();
    assert_eq!(maze.scenario.walls.len(), 4 + 40 - 24);
    assert_eq!(maze.scenario.robot.start.x, 0.4);
    assert_eq!(maze.scenario.goal_global, [3.6, 3.6]);
    // Of the scenario's values (its `Debug` text: every number's shortest round trip), not of
    // the TOML it is written as.
    let fingerprint = |s: &Scenario| {
        format!("{s:?}")
            .bytes()
            .fold(0xCBF2_9CE4_8422_2325u64, |h, b| {
                (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3)
            })
    };
    let prints: Vec<u64> = Kind::ALL
        .iter()
        .map(|&kind| {
            fingerprint(
                &generate(Spec {
                    kind,
                    seed: 1,
                    size_m: kind.default_size_m(),
                })
                .unwrap()
                .scenario,
            )
        })
        .collect();
    assert_eq!(prints, GOLDEN, "the generated worlds changed: {prints:x?}");
}

/// The FNV-1a hashes of the scenarios (their `Debug` text) of rooms, clutter and maze of seed 1,
/// default sizes (the time limit at 50 × the optimal time; the sensor's `block` distance and
/// its map's `cell` in the text since they became scenario settings).
const GOLDEN: [u64; 3] = [0xde907bad641b22ca, 0xda1b4b3aae053651, 0x8d8e6a9f8376f41c];

#[test]
fn generated_worlds_have_a_reachable_goal_and_keep_clear_of_start_and_goal() {
    for kind in Kind::ALL {
        for seed in 0..6 {
            let g = generate(Spec {
                kind,
                seed,
                size_m: kind.default_size_m(),
            })
            .unwrap();
            let s = &g.scenario;
            let map = ObstacleMap::from_scenario(s);
            let start = [s.robot.start.x, s.robot.start.y];
            let l = optimal_length(&map, start, s.goal_global, OptimalSettings::default())
                .unwrap_or_else(|e| panic!("{kind:?} {seed}: {e}"));
            assert_eq!(l.to_bits(), g.optimal_m.to_bits());
            let straight = (s.goal_global[0] - start[0]).hypot(s.goal_global[1] - start[1]);
            assert!(l >= straight - 0.1, "{kind:?} {seed}: {l} < {straight}");
            for p in [start, s.goal_global] {
                let d = map.nearest_distance(p).unwrap();
                assert!(d >= 0.3, "{kind:?} {seed}: {p:?} is {d} m from an obstacle");
            }
            // Inside the walled square.
            let size = kind.default_size_m();
            for p in [start, s.goal_global] {
                assert!(p.iter().all(|v| (0.0..=size).contains(v)));
            }
            assert!(s.duration.unwrap() >= 60.0 + 5.0 * l / 0.05 - 1e-9);
        }
    }
}

#[test]
fn sizes_out_of_range_are_errors() {
    for size in [0.5, -1.0, f64::NAN, 1000.0] {
        assert!(generate(Spec {
            kind: Kind::Maze,
            seed: 0,
            size_m: size,
        })
        .is_err());
    }
}

#[test]
fn an_import_whose_walls_a_scenario_cannot_hold_is_refused_when_written() {
    use hexa::world::movingai::{check_points, ImportSettings};
    use hexa::world::scenario::MAX_OBSTACLE_POINTS;
    let map =
        parse_map("type octile\nheight 4\nwidth 6\nmap\n@@@@@@\n@....@\n@.@@.@\n@@@@@@\n").unwrap();
    let world = |spacing_m: f64| {
        let settings = ImportSettings {
            cell_m: 0.5,
            spacing_m,
            duration_s: 100.0,
        };
        to_scenario(&map, (1, 1), (4, 2), settings, "m", "")
    };
    let e = check_points(&world(1e-7)).unwrap_err();
    assert!(e.points > MAX_OBSTACLE_POINTS, "{e}");
    let least = e.least_spacing_m.unwrap();
    assert!(e.to_string().contains("give a spacing of"), "{e}");
    // The least spacing said fits, and what fits reads back as a scenario; a little less does
    // not fit (the bound is within 1 % here).
    let fits = world(least);
    check_points(&fits).unwrap();
    assert!(fits.point_count() <= MAX_OBSTACLE_POINTS);
    hexa::world::Scenario::from_toml(&fits.to_toml()).unwrap();
    assert!(check_points(&world(least * 0.99)).is_err());
    assert!(hexa::world::Scenario::from_toml(&world(least * 0.99).to_toml()).is_err());

    // Through the binary: `hexa world` refuses it naming --spacing, and writes nothing; so
    // does a study importing it, naming its entry.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("m.map"),
        "type octile\nheight 4\nwidth 6\nmap\n@@@@@@\n@....@\n@.@@.@\n@@@@@@\n",
    )
    .unwrap();
    std::fs::write(
        d.join("m.scen"),
        "version 1\n0\tm.map\t6\t4\t1\t1\t4\t2\t4.00000000\n",
    )
    .unwrap();
    let hexa = |args: &[&str]| crate::cli::output(crate::cli::hexa().current_dir(d).args(args));
    let import = [
        "world", "--import", "m.map", "--scen", "m.scen", "--cell", "0.5",
    ];
    let (code, _, err) = hexa(&[&import[..], &["--spacing", "1e-7", "-o", "w.toml"]].concat());
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--spacing 1e-7: `m.map`: with a point spacing of 1e-7 m the map's walls are")
            && err.contains(&format!(
                "more than the {MAX_OBSTACLE_POINTS} a scenario may have"
            )),
        "{err}"
    );
    assert!(!d.join("w.toml").exists());
    let (code, _, err) = hexa(&[&import[..], &["--spacing", "1e-6", "-o", "w.toml"]].concat());
    assert_eq!(code, 0, "{err}");
    hexa::world::Scenario::from_toml(
        &std::fs::read_to_string(crate::at(d.join("w.toml"))).unwrap(),
    )
    .unwrap();
    std::fs::write(
        d.join("s.toml"),
        format!(
            "[[automata]]\nfile = \"{}/automata/navigation.ha\"\n[[worlds]]\nimport = \"m.map\"\nscen = \"m.scen\"\ncell = 0.5\nspacing = 1e-7\n",
            root!()
        ),
    )
    .unwrap();
    let (code, _, err) = hexa(&["study", "s.toml", "--out", "r.jsonl"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("worlds[0].spacing 1e-7: `m.map`:"), "{err}");
    assert!(!d.join("r.jsonl").exists());
}

/// The Moving AI-format maps of `examples/maps/` (docs/reactive.md, "Larger worlds") are what
/// `examples/maps/generate.py` writes, byte for byte, 48 problems each that the importer accepts.
#[test]
fn the_example_maps_are_what_their_generator_writes() {
    let root = std::path::Path::new(root!());
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new("python3")
        .arg(root.join("examples/maps/generate.py"))
        .arg(dir.path())
        .output()
        .expect("python3 runs examples/maps/generate.py");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["random", "maze", "rooms"] {
        for file in [format!("{name}.map"), format!("{name}.map.scen")] {
            let written = std::fs::read(dir.path().join(&file)).unwrap();
            let kept = std::fs::read(root.join("examples/maps").join(&file)).unwrap();
            assert!(
                written == kept,
                "examples/maps/{file} is not what generate.py writes"
            );
        }
        let read = |file: String| std::fs::read_to_string(root.join("examples/maps").join(file));
        let map = parse_map(&read(format!("{name}.map")).unwrap()).unwrap();
        let problems = parse_scen(&read(format!("{name}.map.scen")).unwrap()).unwrap();
        assert_eq!(problems.len(), 48, "{name}");
        for p in &problems {
            check_problem(&map, p).unwrap();
        }
    }
}
