//! The Moving AI Lab's grid-map benchmarks (Sturtevant 2012): `.map` files (a header of `type`,
//! `height H`, `width W`, `map`, then H rows of W characters; `.`, `G` and `S` free, every other
//! character blocked) and `.scen` files (`version 1`, then per line, tab-separated: bucket, map
//! file, map width, map height, start x, start y, goal x, goal y, optimal length). A cell is
//! (x, y) = (column, row), (0, 0) the top-left character; the optimal length is octile (straight
//! step 1, diagonal √2, no cut corners).
//!
//! [`to_scenario`] lays a map out as a world: cell (x, y) is the square
//! [x·c, (x + 1)·c] × [−(y + 1)·c, −y·c] (global frame, m, c the cell size: +X to the right, +Y
//! up, row 0 at the top), and every edge between a free cell and a blocked one (or the map's
//! border) becomes a wall, a row of points; collinear neighbouring edges are joined into one
//! wall. The robot starts at the centre of the start cell facing the goal's centre.
//!
//! Errors name the line and column (1-based) of what is wrong.

use super::grid::Grid;
use super::scenario::{Pose, RobotSpec, Scenario, SensorSpec, Wall, MAX_OBSTACLE_POINTS};

/// A grid map: its cells, free or blocked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GridMap {
    pub grid: Grid,
}

/// One problem of a `.scen` file.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The problem's line in the file (1-based).
    pub line: usize,
    pub bucket: u64,
    /// The map file the problem is for, as written.
    pub map: String,
    pub map_width: usize,
    pub map_height: usize,
    pub start: (usize, usize),
    pub goal: (usize, usize),
    /// The published optimal length, in cells (octile).
    pub optimal_cells: f64,
}

/// A `.map` or `.scen` text that cannot be read, with where.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{line}:{column}: {message}")]
pub struct FormatError {
    pub line: usize,
    pub column: usize,
    pub message: String,
}

fn err(line: usize, column: usize, message: impl Into<String>) -> FormatError {
    FormatError {
        line,
        column,
        message: message.into(),
    }
}

/// The most cells a map may have.
pub const MAX_MAP_CELLS: usize = 64_000_000;

/// Reads a `.map` text.
pub fn parse_map(text: &str) -> Result<GridMap, FormatError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let mut header = |key: &str| -> Result<(usize, String), FormatError> {
        // A header cut short: the line after the text's last one.
        let end = text.lines().count() + 1;
        let (n, line) = lines
            .next()
            .ok_or_else(|| err(end, 1, format!("the header ends before `{key}`")))?;
        let mut words = line.split_whitespace();
        if words.next() != Some(key) {
            return Err(err(n, 1, format!("expected `{key}` here (the header is `type octile`, `height H`, `width W`, `map`)")));
        }
        Ok((n, words.collect::<Vec<_>>().join(" ")))
    };
    header("type")?;
    let number = |(n, v): (usize, String), key: &str| -> Result<usize, FormatError> {
        v.parse::<usize>().ok().filter(|&x| x > 0).ok_or_else(|| {
            err(
                n,
                key.len() + 2,
                format!("`{key}` must be a positive whole number, not `{v}`"),
            )
        })
    };
    let height_line = header("height")?;
    let height_at = height_line.0;
    let height = number(height_line, "height")?;
    let width_line = header("width")?;
    let width_at = width_line.0;
    let width = number(width_line, "width")?;
    if width.saturating_mul(height) > MAX_MAP_CELLS {
        return Err(err(
            width_at,
            "width".len() + 2,
            format!(
                "a map of {width} × {height} cells (height at line {height_at}) is larger than \
                 {MAX_MAP_CELLS} cells"
            ),
        ));
    }
    header("map")?;
    let mut grid = Grid::new(width, height);
    let mut y = 0;
    for (n, line) in lines {
        let line = line.trim_end_matches('\r');
        if y == height {
            if line.trim().is_empty() {
                continue;
            }
            return Err(err(
                n,
                1,
                format!("the map has more than its {height} rows"),
            ));
        }
        let cells: Vec<char> = line.chars().collect();
        if cells.len() != width {
            return Err(err(
                n,
                cells.len().min(width) + 1,
                format!(
                    "row {y} has {} cells, not the map's width {width}",
                    cells.len()
                ),
            ));
        }
        for (x, c) in cells.into_iter().enumerate() {
            let blocked = match c {
                '.' | 'G' | 'S' => false,
                '@' | 'O' | 'T' | 'W' => true,
                other => {
                    return Err(err(n, x + 1, format!("`{other}` is no cell of the format (`.`, `G`, `S` free; `@`, `O`, `T`, `W` blocked)")))
                }
            };
            grid.set_blocked(x, y, blocked);
        }
        y += 1;
    }
    if y < height {
        return Err(err(
            text.lines().count(),
            1,
            format!("the map has {y} rows, not its height {height}"),
        ));
    }
    Ok(GridMap { grid })
}

/// Reads a `.scen` text: its problems, in file order.
pub fn parse_scen(text: &str) -> Result<Vec<Problem>, FormatError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    match lines.next() {
        Some((_, l)) if l.split_whitespace().collect::<Vec<_>>() == ["version", "1"] => {}
        Some((_, l)) if l.starts_with("version") => {
            return Err(err(1, 9, format!("only `version 1` is read, not `{l}`")))
        }
        _ => return Err(err(1, 1, "a .scen file begins with `version 1`")),
    }
    let mut problems = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() != 9 {
            return Err(err(n, 1, format!("a problem has 9 tab-separated fields (bucket, map, width, height, start x, start y, goal x, goal y, optimal length), not {}", fields.len())));
        }
        let column = |k: usize| {
            1 + fields[..k]
                .iter()
                .map(|f| f.chars().count() + 1)
                .sum::<usize>()
        };
        let whole = |k: usize, what: &str| -> Result<usize, FormatError> {
            fields[k].trim().parse::<usize>().map_err(|_| {
                err(
                    n,
                    column(k),
                    format!(
                        "the {what} must be a whole number at least 0, not `{}`",
                        fields[k]
                    ),
                )
            })
        };
        let optimal: f64 = fields[8]
            .trim()
            .parse()
            .ok()
            .filter(|x: &f64| x.is_finite() && *x >= 0.0)
            .ok_or_else(|| {
                err(
                    n,
                    column(8),
                    format!(
                        "the optimal length must be a finite number at least 0, not `{}`",
                        fields[8]
                    ),
                )
            })?;
        problems.push(Problem {
            line: n,
            bucket: whole(0, "bucket")? as u64,
            map: fields[1].to_string(),
            map_width: whole(2, "map width")?,
            map_height: whole(3, "map height")?,
            start: (whole(4, "start x")?, whole(5, "start y")?),
            goal: (whole(6, "goal x")?, whole(7, "goal y")?),
            optimal_cells: optimal,
        });
    }
    Ok(problems)
}

/// A problem of a `.scen` file that does not fit its map, at the problem's line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ProblemError {
    #[error("line {line}: the problem is for a map of {} × {} cells, the map has {} × {}", problem.0, problem.1, map.0, map.1)]
    Size {
        line: usize,
        /// Width and height, in cells.
        problem: (usize, usize),
        map: (usize, usize),
    },
    #[error("line {line}: the {what} ({}, {}) is not a free cell of the map", cell.0, cell.1)]
    NotFree {
        line: usize,
        /// `start` or `goal`.
        what: &'static str,
        cell: (usize, usize),
    },
}

/// Whether a problem fits a map: the sizes agree and start and goal are free cells. The error
/// says which does not.
pub fn check_problem(map: &GridMap, p: &Problem) -> Result<(), ProblemError> {
    let g = &map.grid;
    if (p.map_width, p.map_height) != (g.width(), g.height()) {
        return Err(ProblemError::Size {
            line: p.line,
            problem: (p.map_width, p.map_height),
            map: (g.width(), g.height()),
        });
    }
    for (what, (x, y)) in [("start", p.start), ("goal", p.goal)] {
        if !g.is_free(x as i64, y as i64) {
            return Err(ProblemError::NotFree {
                line: p.line,
                what,
                cell: (x, y),
            });
        }
    }
    Ok(())
}

/// The centre of cell (x, y), global frame, m.
pub fn cell_centre(cell_m: f64, (x, y): (usize, usize)) -> [f64; 2] {
    [(x as f64 + 0.5) * cell_m, -(y as f64 + 0.5) * cell_m]
}

/// The heading θ (rad from +Y, counter-clockwise) that faces from `from` to `to` (0 when they
/// coincide).
pub fn heading_towards(from: [f64; 2], to: [f64; 2]) -> f64 {
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    if dx == 0.0 && dy == 0.0 {
        0.0
    } else {
        (-dx).atan2(dy)
    }
}

/// The walls along every edge between a free cell and a blocked one or the border, joined
/// where collinear and adjacent; `spacing_m` is the walls' point spacing.
pub fn boundary_walls(map: &GridMap, cell_m: f64, spacing_m: f64) -> Vec<Wall> {
    let g = &map.grid;
    let (w, h) = (g.width() as i64, g.height() as i64);
    let free = |x: i64, y: i64| g.is_free(x, y);
    let mut walls = Vec::new();
    let mut wall = |from: [f64; 2], to: [f64; 2]| {
        walls.push(Wall {
            from,
            to,
            spacing: spacing_m,
        })
    };
    // Horizontal edges: the line between row y − 1 and row y (y = 0..=h), at global
    // Y = −y·c; an edge at column x where exactly one side is free.
    for y in 0..=h {
        let mut run: Option<i64> = None;
        for x in 0..=w {
            let edge = x < w && free(x, y - 1) != free(x, y);
            match (edge, run) {
                (true, None) => run = Some(x),
                (false, Some(x0)) => {
                    let yy = -(y as f64) * cell_m;
                    wall([x0 as f64 * cell_m, yy], [x as f64 * cell_m, yy]);
                    run = None;
                }
                _ => {}
            }
        }
    }
    // Vertical edges: the line between column x − 1 and column x, at global X = x·c.
    for x in 0..=w {
        let mut run: Option<i64> = None;
        for y in 0..=h {
            let edge = y < h && free(x - 1, y) != free(x, y);
            match (edge, run) {
                (true, None) => run = Some(y),
                (false, Some(y0)) => {
                    let xx = x as f64 * cell_m;
                    wall([xx, -(y0 as f64) * cell_m], [xx, -(y as f64) * cell_m]);
                    run = None;
                }
                _ => {}
            }
        }
    }
    walls
}

/// A world of more obstacle points than a scenario may have ([`MAX_OBSTACLE_POINTS`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct TooManyPoints {
    /// The points the walls expand to.
    pub points: usize,
    /// The walls' spacing, m.
    pub spacing_m: f64,
    /// The least spacing at which the walls fit, m (`None`: they do not at any, having more
    /// ends than the limit allows points).
    pub least_spacing_m: Option<f64>,
}

impl TooManyPoints {
    fn describe(&self) -> String {
        let spacing = hexa_exec::fmt_real(self.spacing_m);
        let points = if self.points == usize::MAX {
            "too many to count".to_string()
        } else {
            format!("{} points", self.points)
        };
        let what = format!(
            "with a point spacing of {spacing} m the map's walls are {points}, more than the \
             {MAX_OBSTACLE_POINTS} a scenario may have"
        );
        match self.least_spacing_m {
            Some(s) => format!(
                "{what}: give a spacing of {} m or more",
                hexa_exec::fmt_real(s)
            ),
            None => format!("{what}, at any spacing: the map has too many walls"),
        }
    }
}

/// Whether the world `s` (made by [`to_scenario`], its walls of one spacing) is one that
/// `Scenario::from_toml` reads: at most [`MAX_OBSTACLE_POINTS`] points.
pub fn check_points(s: &Scenario) -> Result<(), TooManyPoints> {
    let points = s.point_count();
    if points <= MAX_OBSTACLE_POINTS {
        return Ok(());
    }
    let spacing_m = s.walls.first().map_or(0.0, |w| w.spacing);
    // A wall of length l at spacing d has at most l / d + 2 points (`Wall::point_count`): the
    // walls fit from d = Σl / (limit − 2·walls − obstacles) on; rounded up to three digits.
    let length: f64 = s.walls.iter().map(Wall::length).sum();
    let ends = 2.0 * s.walls.len() as f64 + s.obstacles_global.len() as f64;
    let room = MAX_OBSTACLE_POINTS as f64 - ends;
    let least_spacing_m = Some(length / room)
        .filter(|d| room >= 1.0 && *d > 0.0 && d.is_finite())
        .map(|d| {
            let unit = 10f64.powi(d.log10().floor() as i32 - 2);
            (d / unit).ceil() * unit
        });
    Err(TooManyPoints {
        points,
        spacing_m,
        least_spacing_m,
    })
}

/// How a map becomes a world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImportSettings {
    /// The side of a cell, m (> 0).
    pub cell_m: f64,
    /// The walls' point spacing, m (> 0).
    pub spacing_m: f64,
    /// The run's time limit, s.
    pub duration_s: f64,
}

/// A world of the map with the robot at `start` facing `goal` (cells; see the module's layout).
/// `name` and `description` are the scenario's.
pub fn to_scenario(
    map: &GridMap,
    start: (usize, usize),
    goal: (usize, usize),
    settings: ImportSettings,
    name: &str,
    description: &str,
) -> Scenario {
    let c = settings.cell_m;
    let s = cell_centre(c, start);
    let g = cell_centre(c, goal);
    Scenario {
        name: name.to_string(),
        description: description.to_string(),
        duration: Some(settings.duration_s),
        // The file says its step.
        dt: Some(hexa_exec::DEFAULT_DT_S),
        robot: RobotSpec {
            start: Pose {
                x: s[0],
                y: s[1],
                theta: heading_towards(s, g),
            },
            ..RobotSpec::default()
        },
        goal_global: g,
        sensor: SensorSpec::default(),
        obstacles_global: Vec::new(),
        walls: boundary_walls(map, c, settings.spacing_m),
        params: Default::default(),
        noise: super::noise::NoiseSettings::NONE,
        goal_radius_m: None,
        detectors: Vec::new(),
        plot: Default::default(),
    }
}
