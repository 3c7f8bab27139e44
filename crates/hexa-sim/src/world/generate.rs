//! Generated worlds, seeded: rooms joined by doors, random clutter, and mazes. Each is a
//! [`Scenario`] (walls as rows of points), so that `hexa world` writes it as a scenario file and
//! any run in it can be repeated alone with `hexa run`. The same kind, seed and size give the
//! same world, bit for bit (the generator is PCG, `rand_pcg::Pcg64`, seeded through `SeedableRng::seed_from_u64`,
//! the versions pinned by `Cargo.lock`).
//!
//! Layout: the world is the square [0, size]² (global frame, m), walled all round.
//! - `rooms`: k × k rooms (k = round(size / room side), at least 2), every inner wall between two
//!   rooms of a random spanning tree has a door (a gap of `door_m`) at a random place, and each
//!   other inner wall one with probability 1/3, like the indoor worlds of McGuire et al.'s
//!   comparison of bug algorithms; start and goal in two different random rooms.
//! - `clutter`: point obstacles and short walls (0.2–0.8 m, any direction) at random, none
//!   within 0.5 m of the start (near one corner) or the goal (near the opposite one).
//! - `maze`: a perfect maze (depth-first, random order) of square cells of `cell_m`; start in the
//!   corner cell (0, 0), goal in the opposite one.
//!
//! Start and goal are reachable: each world is checked with `grid::optimal_length` (default
//! clearance and resolution), and a world whose goal cannot be reached is drawn again from the
//! same generator (up to 100 times; then an error). The robot starts facing the goal. The time
//! limit is 60 s plus fifty times the time the optimal length takes at 0.05 m/s (the paper's
//! v0), rounded up to 10 s.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use super::grid::{optimal_length, OptimalSettings};
use super::map::ObstacleMap;
use super::movingai::heading_towards;
use super::scenario::{Pose, RobotSpec, Scenario, SensorSpec, Wall};

/// The kinds of generated world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    Rooms,
    Clutter,
    Maze,
}

impl Kind {
    pub const ALL: [Kind; 3] = [Kind::Rooms, Kind::Clutter, Kind::Maze];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Rooms => "rooms",
            Kind::Clutter => "clutter",
            Kind::Maze => "maze",
        }
    }

    pub fn from_name(name: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The default side of the world, m.
    pub fn default_size_m(self) -> f64 {
        match self {
            Kind::Rooms => 6.0,
            Kind::Clutter => 4.0,
            Kind::Maze => 4.0,
        }
    }
}

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spec {
    pub kind: Kind,
    pub seed: u64,
    /// The side of the square world, m.
    pub size_m: f64,
}

/// The point spacing of generated walls, m.
pub const WALL_SPACING_M: f64 = 0.05;
/// A door's width in `rooms`, m.
pub const DOOR_M: f64 = 0.7;
/// A room's side in `rooms` (about), m.
pub const ROOM_M: f64 = 2.0;
/// A maze cell's side, m.
pub const MAZE_CELL_M: f64 = 0.8;
/// Obstacles (points and short walls) per square metre in `clutter`.
pub const CLUTTER_PER_M2: f64 = 0.6;
/// How far clutter keeps from the start and the goal, m.
pub const CLUTTER_KEEP_M: f64 = 0.5;

/// Why no world was generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GenerateError {
    #[error("the size must be finite and between {min} m and 100 m for `{kind}`, not {size} m")]
    Size {
        kind: &'static str,
        size: f64,
        min: f64,
    },
    #[error("no world of 100 drawn had its goal reachable from its start")]
    Unreachable,
}

/// A generated world and its optimal length (m, with the default settings).
#[derive(Debug, Clone, PartialEq)]
pub struct Generated {
    pub scenario: Scenario,
    pub optimal_m: f64,
}

/// The smallest side a kind can be laid out in, m.
fn min_size(kind: Kind) -> f64 {
    match kind {
        Kind::Rooms => 2.0 * DOOR_M + 0.6,
        Kind::Clutter => 2.0,
        Kind::Maze => 2.0 * MAZE_CELL_M,
    }
}

/// Generates the world of `spec`.
pub fn generate(spec: Spec) -> Result<Generated, GenerateError> {
    let size = spec.size_m;
    let min = min_size(spec.kind);
    if !(size.is_finite() && (min..=100.0).contains(&size)) {
        return Err(GenerateError::Size {
            kind: spec.kind.name(),
            size,
            min,
        });
    }
    let mut rng = Pcg64::seed_from_u64(spec.seed);
    for _ in 0..100 {
        let (walls, obstacles, start, goal) = match spec.kind {
            Kind::Rooms => rooms(&mut rng, size),
            Kind::Clutter => clutter(&mut rng, size),
            Kind::Maze => maze(&mut rng, size),
        };
        let mut scenario = Scenario {
            name: format!("{}-{}", spec.kind.name(), spec.seed),
            description: format!(
                "generated: hexa world --kind {} --seed {} --size {size}",
                spec.kind.name(),
                spec.seed
            ),
            // The time limit once the optimal length is known; the file says its step.
            duration: None,
            dt: Some(hexa_exec::DEFAULT_DT_S),
            robot: RobotSpec {
                start: Pose {
                    x: start[0],
                    y: start[1],
                    theta: heading_towards(start, goal),
                },
                ..RobotSpec::default()
            },
            goal_global: goal,
            sensor: SensorSpec::default(),
            obstacles_global: obstacles,
            walls,
            params: Default::default(),
            noise: super::noise::NoiseSettings::NONE,
            goal_radius_m: None,
            detectors: Vec::new(),
            plot: Default::default(),
        };
        let map = ObstacleMap::from_scenario(&scenario);
        if let Ok(optimal_m) = optimal_length(&map, start, goal, OptimalSettings::default()) {
            scenario.duration = Some(time_limit_s(optimal_m));
            return Ok(Generated {
                scenario,
                optimal_m,
            });
        }
    }
    Err(GenerateError::Unreachable)
}

/// The speed a world's optimal time is taken at, m/s: the paper's v0.
pub const REFERENCE_SPEED_M_S: f64 = 0.05;

/// A world's optimal time, s: its optimal length (m) at [`REFERENCE_SPEED_M_S`].
pub fn optimal_time_s(optimal_m: f64) -> f64 {
    optimal_m / REFERENCE_SPEED_M_S
}

/// A generated or imported world's time limit over its optimal time (docs/studies.md, "The
/// time limit", measures the arrivals it leaves room for).
pub const TIME_LIMIT_FACTOR: f64 = 50.0;

/// The time limit of a world whose optimal length is `optimal_m` (m): 60 s plus
/// [`TIME_LIMIT_FACTOR`] times its optimal time, rounded up to 10 s.
pub fn time_limit_s(optimal_m: f64) -> f64 {
    60.0 + (TIME_LIMIT_FACTOR * optimal_time_s(optimal_m) / 10.0).ceil() * 10.0
}

type Layout = (Vec<Wall>, Vec<[f64; 2]>, [f64; 2], [f64; 2]);

fn wall(from: [f64; 2], to: [f64; 2]) -> Wall {
    Wall {
        from,
        to,
        spacing: WALL_SPACING_M,
    }
}

/// The four walls round [0, size]².
fn border(size: f64) -> Vec<Wall> {
    vec![
        wall([0.0, 0.0], [size, 0.0]),
        wall([size, 0.0], [size, size]),
        wall([size, size], [0.0, size]),
        wall([0.0, size], [0.0, 0.0]),
    ]
}

/// A random spanning tree of the n × n cells by depth-first search in random order: the pairs
/// of neighbouring cells (as indices y·n + x) it joins.
fn spanning_tree(rng: &mut Pcg64, n: usize) -> Vec<(usize, usize)> {
    let mut seen = vec![false; n * n];
    let mut stack = vec![0usize];
    seen[0] = true;
    let mut joined = Vec::new();
    while let Some(&cell) = stack.last() {
        let (x, y) = (cell % n, cell / n);
        let mut next = Vec::with_capacity(4);
        if x > 0 {
            next.push(cell - 1);
        }
        if x + 1 < n {
            next.push(cell + 1);
        }
        if y > 0 {
            next.push(cell - n);
        }
        if y + 1 < n {
            next.push(cell + n);
        }
        next.retain(|c| !seen[*c]);
        if next.is_empty() {
            stack.pop();
            continue;
        }
        let c = next[rng.random_range(0..next.len())];
        seen[c] = true;
        joined.push((cell.min(c), cell.max(c)));
        stack.push(c);
    }
    joined
}

/// Two neighbouring cells (indices, lower first) and the segment between them, m.
type Edge = ((usize, usize), [f64; 2], [f64; 2]);

/// The inner edges of an n × n grid of cells of side `side`: each pair of neighbouring cells
/// (indices, lower first) and the segment between them.
fn inner_edges(n: usize, side: f64) -> Vec<Edge> {
    let mut edges = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let cell = y * n + x;
            if x + 1 < n {
                let xx = (x + 1) as f64 * side;
                edges.push((
                    (cell, cell + 1),
                    [xx, y as f64 * side],
                    [xx, (y + 1) as f64 * side],
                ));
            }
            if y + 1 < n {
                let yy = (y + 1) as f64 * side;
                edges.push((
                    (cell, cell + n),
                    [x as f64 * side, yy],
                    [(x + 1) as f64 * side, yy],
                ));
            }
        }
    }
    edges
}

fn rooms(rng: &mut Pcg64, size: f64) -> Layout {
    let n = ((size / ROOM_M).round() as usize).max(2);
    let side = size / n as f64;
    let tree = spanning_tree(rng, n);
    let mut walls = border(size);
    for (pair, a, b) in inner_edges(n, side) {
        let door = tree.contains(&pair) || rng.random_bool(1.0 / 3.0);
        if !door || side < DOOR_M + 0.2 {
            walls.push(wall(a, b));
            continue;
        }
        // The door's near edge, at least 0.1 m from either end.
        let at = rng.random_range(0.1..=(side - DOOR_M - 0.1));
        let dir = [(b[0] - a[0]) / side, (b[1] - a[1]) / side];
        let p = |s: f64| [a[0] + s * dir[0], a[1] + s * dir[1]];
        walls.push(wall(a, p(at)));
        walls.push(wall(p(at + DOOR_M), b));
    }
    let start_room = rng.random_range(0..n * n);
    let goal_room = (start_room + rng.random_range(1..n * n)) % (n * n);
    let mut place = |room: usize| {
        let (x, y) = ((room % n) as f64 * side, (room / n) as f64 * side);
        let keep = 0.4_f64.min(side / 2.0 - 0.05);
        [
            x + rng.random_range(keep..=(side - keep)),
            y + rng.random_range(keep..=(side - keep)),
        ]
    };
    let start = place(start_room);
    let goal = place(goal_room);
    (walls, Vec::new(), start, goal)
}

fn clutter(rng: &mut Pcg64, size: f64) -> Layout {
    let corner = |rng: &mut Pcg64, near: f64| {
        [
            rng.random_range(near * size..=(near * size + 0.15 * size)),
            rng.random_range(near * size..=(near * size + 0.15 * size)),
        ]
    };
    let start = corner(rng, 0.1);
    let goal = corner(rng, 0.75);
    let count = (CLUTTER_PER_M2 * size * size).round() as usize;
    let far = |p: [f64; 2]| {
        [start, goal]
            .iter()
            .all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= CLUTTER_KEEP_M)
    };
    let mut walls = border(size);
    let mut points = Vec::new();
    let mut placed = 0;
    while placed < count {
        let at = [rng.random_range(0.0..=size), rng.random_range(0.0..=size)];
        if rng.random_bool(0.5) {
            if far(at) {
                points.push(at);
                placed += 1;
            }
        } else {
            let length = rng.random_range(0.2..=0.8);
            let angle = rng.random_range(0.0..std::f64::consts::PI);
            let to = [
                (at[0] + length * angle.cos()).clamp(0.0, size),
                (at[1] + length * angle.sin()).clamp(0.0, size),
            ];
            let w = wall(at, to);
            if w.points().into_iter().all(far) {
                walls.push(w);
                placed += 1;
            }
        }
    }
    (walls, points, start, goal)
}

fn maze(rng: &mut Pcg64, size: f64) -> Layout {
    let n = ((size / MAZE_CELL_M).floor() as usize).max(2);
    let side = size / n as f64;
    let tree = spanning_tree(rng, n);
    let mut walls = border(size);
    for (pair, a, b) in inner_edges(n, side) {
        if !tree.contains(&pair) {
            walls.push(wall(a, b));
        }
    }
    let centre = |x: usize, y: usize| [(x as f64 + 0.5) * side, (y as f64 + 0.5) * side];
    (walls, Vec::new(), centre(0, 0), centre(n - 1, n - 1))
}
