//! Occupancy grids and the shortest way across them: the optimal path length a study compares
//! each run's path with.
//!
//! A [`Grid`] is a rectangle of cells, each free or blocked; outside it everything is blocked.
//! [`Grid::shortest`] is A* with the octile heuristic over 8-connected moves: a straight step
//! costs 1 cell, a diagonal step √2, and a diagonal step may not cut the corner of a blocked
//! cell (both cells beside it must be free), the rule of the Moving AI benchmarks
//! (`world::movingai`), whose published lengths it reproduces. The graph is implicit (a cell's
//! neighbours are computed, not stored), which is why this is a search of its own rather than
//! one of petgraph's, which need the graph built.
//!
//! [`optimal_length`] puts a world of obstacle points (global frame, m) on a grid of a given
//! resolution, blocks every cell whose centre lies closer than the robot's clearance to an
//! obstacle point (the world inflated by the clearance), finds the 8-connected way from the
//! start's cell to the goal's, and then shortens it by line of sight (string pulling): from the
//! start point, straight on to the last cell centre of the way (or the goal point) that a
//! straight segment reaches, each one before it too, through free cells only (sampled every eighth of a cell), and so on. The
//! length is that of these segments, in metres: a way the robot could walk, without the octile
//! metric's excess (up to 8 % at angles between the grid's eight directions). The start's and
//! the goal's own cells count as free (the robot is there whatever the inflation says). What is
//! left is of the order of the resolution: the way bends at cell centres, and the greedy
//! shortening is not always the shortest. The grid covers the obstacles, the start and the
//! goal with a margin of the clearance plus two cells, so a way around the outside of the
//! obstacles is found too.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::map::ObstacleMap;

/// The most cells `optimal_length` builds (a finer resolution is refused).
pub const MAX_CELLS: usize = 16_000_000;

/// A rectangle of free and blocked cells, addressed (x, y) with 0 ≤ x < width, 0 ≤ y < height.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Grid {
    width: usize,
    height: usize,
    /// Row-major: index y·width + x.
    blocked: Vec<bool>,
}

/// √2, the cost of a diagonal step in cells.
const DIAGONAL: f64 = std::f64::consts::SQRT_2;

impl Grid {
    /// A grid of `width` × `height` cells, all free.
    pub fn new(width: usize, height: usize) -> Grid {
        Grid {
            width,
            height,
            blocked: vec![false; width.saturating_mul(height)],
        }
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    /// Blocks or frees a cell inside the grid (cells outside are ignored).
    pub fn set_blocked(&mut self, x: usize, y: usize, blocked: bool) {
        if x < self.width && y < self.height {
            self.blocked[y * self.width + x] = blocked;
        }
    }

    /// Whether (x, y) is a free cell of the grid (outside the grid is blocked).
    pub fn is_free(&self, x: i64, y: i64) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.width
            && (y as usize) < self.height
            && !self.blocked[y as usize * self.width + x as usize]
    }

    /// The length of the shortest 8-connected way from `start` to `goal`, in cells (straight
    /// step 1, diagonal √2, no cut corners); `None` when either cell is blocked or outside, or
    /// no way joins them. A* with the octile distance, which never overestimates, so the
    /// length is exact.
    pub fn shortest(&self, start: (usize, usize), goal: (usize, usize)) -> Option<f64> {
        self.shortest_path(start, goal).map(|(length, _)| length)
    }

    /// [`Grid::shortest`] with the way itself: its cells from `start` to `goal`.
    pub fn shortest_path(
        &self,
        start: (usize, usize),
        goal: (usize, usize),
    ) -> Option<(f64, Vec<(usize, usize)>)> {
        if !self.is_free(start.0 as i64, start.1 as i64)
            || !self.is_free(goal.0 as i64, goal.1 as i64)
        {
            return None;
        }
        let w = self.width;
        let mut search = Search::default();
        let length = search.run((self.width, self.height), start, goal, |_, next| {
            !self.blocked[next]
        })?;
        let mut way = Vec::new();
        search.way(goal.1 * w + goal.0, &mut way);
        Some((length, way.iter().map(|&c| (c % w, c / w)).collect()))
    }
}

/// A* over the 8-connected cells of a `width` × `height` rectangle, with buffers kept between
/// searches (sized once per rectangle, so a search allocates only when its open list outgrows
/// the last one's). Which moves are allowed is the caller's: `passable(from, to)` on cell
/// indices (y·width + x), asked of each straight move and of both straight moves beside a
/// diagonal one (no cut corners); outside the rectangle nothing is. A straight step costs 1, a
/// diagonal √2; the octile heuristic never overestimates, so the length found is the least.
/// Ties are broken by the least cell index, so a search is deterministic.
#[derive(Debug, Clone, Default)]
pub struct Search {
    best: Vec<f64>,
    parent: Vec<u32>,
    /// The search that last reached a cell (`stamp`), so that nothing is cleared between
    /// searches; `closed` the one that closed it.
    reached: Vec<u32>,
    closed: Vec<u32>,
    stamp: u32,
    open: BinaryHeap<Open>,
}

impl Search {
    /// The length of the shortest way from `start` to `goal` (cells (x, y)) in cells, `None`
    /// when none joins them or either is outside. The start itself is never asked about.
    pub fn run(
        &mut self,
        (width, height): (usize, usize),
        start: (usize, usize),
        goal: (usize, usize),
        passable: impl Fn(usize, usize) -> bool,
    ) -> Option<f64> {
        let cells = width.saturating_mul(height);
        if start.0 >= width || start.1 >= height || goal.0 >= width || goal.1 >= height {
            return None;
        }
        if self.best.len() != cells {
            self.best = vec![f64::INFINITY; cells];
            self.parent = vec![u32::MAX; cells];
            self.reached = vec![0; cells];
            self.closed = vec![0; cells];
            self.stamp = 0;
        }
        if self.stamp == u32::MAX {
            self.reached.iter_mut().for_each(|r| *r = 0);
            self.closed.iter_mut().for_each(|r| *r = 0);
            self.stamp = 0;
        }
        self.stamp += 1;
        let stamp = self.stamp;
        let (sx, sy) = (start.0 as i64, start.1 as i64);
        let (gx, gy) = (goal.0 as i64, goal.1 as i64);
        let w = width;
        let index = |x: i64, y: i64| y as usize * w + x as usize;
        let inside =
            |x: i64, y: i64| x >= 0 && y >= 0 && (x as usize) < width && (y as usize) < height;
        let heuristic = |x: i64, y: i64| {
            let (dx, dy) = ((x - gx).abs() as f64, (y - gy).abs() as f64);
            dx.max(dy) + (DIAGONAL - 1.0) * dx.min(dy)
        };
        self.open.clear();
        let s = index(sx, sy);
        self.best[s] = 0.0;
        self.parent[s] = u32::MAX;
        self.reached[s] = stamp;
        self.open.push(Open {
            f: heuristic(sx, sy),
            g: 0.0,
            cell: s,
        });
        while let Some(Open { g, cell, .. }) = self.open.pop() {
            if self.closed[cell] == stamp {
                continue;
            }
            self.closed[cell] = stamp;
            let (x, y) = ((cell % w) as i64, (cell / w) as i64);
            if (x, y) == (gx, gy) {
                return Some(g);
            }
            let step_ok = |nx: i64, ny: i64| inside(nx, ny) && passable(cell, index(nx, ny));
            for (dx, dy) in NEIGHBOURS {
                let (nx, ny) = (x + dx, y + dy);
                if !step_ok(nx, ny) {
                    continue;
                }
                let diagonal = dx != 0 && dy != 0;
                if diagonal && !(step_ok(x + dx, y) && step_ok(x, y + dy)) {
                    continue;
                }
                let step = if diagonal { DIAGONAL } else { 1.0 };
                let next = index(nx, ny);
                let g_next = g + step;
                if self.reached[next] != stamp || g_next < self.best[next] {
                    self.reached[next] = stamp;
                    self.best[next] = g_next;
                    self.parent[next] = cell as u32;
                    self.open.push(Open {
                        f: g_next + heuristic(nx, ny),
                        g: g_next,
                        cell: next,
                    });
                }
            }
        }
        None
    }

    /// The cells of the way the last [`Search::run`] found, from its start to `goal` (its goal's
    /// index), into `out` (cleared first).
    pub fn way(&self, goal: usize, out: &mut Vec<usize>) {
        out.clear();
        let mut at = goal as u32;
        while at != u32::MAX {
            out.push(at as usize);
            at = self.parent[at as usize];
        }
        out.reverse();
    }
}

/// The eight moves, in a fixed order (the search is deterministic).
const NEIGHBOURS: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// An entry of A*'s open list: least `f` first, then least cell index (deterministic ties).
#[derive(Debug, Clone, Copy)]
struct Open {
    f: f64,
    g: f64,
    cell: usize,
}

impl PartialEq for Open {
    fn eq(&self, other: &Open) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Open {}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Open) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Open {
    fn cmp(&self, other: &Open) -> Ordering {
        // BinaryHeap is a max-heap: reverse.
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.cell.cmp(&self.cell))
    }
}

/// How the optimal length is measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimalSettings {
    /// The robot's clearance, m: cells whose centre is closer than this to an obstacle point
    /// are blocked (≥ 0).
    pub clearance_m: f64,
    /// The grid's cell size, m (> 0).
    pub resolution_m: f64,
}

/// The default clearance, m: the navigation automaton's safety distance d_O minus a margin
/// for the arc it follows at d_O (the robot keeps about d_O from every point it follows).
pub const DEFAULT_CLEARANCE_M: f64 = 0.15;
/// The default resolution, m.
pub const DEFAULT_RESOLUTION_M: f64 = 0.05;

impl Default for OptimalSettings {
    fn default() -> OptimalSettings {
        OptimalSettings {
            clearance_m: DEFAULT_CLEARANCE_M,
            resolution_m: DEFAULT_RESOLUTION_M,
        }
    }
}

/// Where a grid lies: its lower-left corner (m, global frame) and its columns and rows.
pub(crate) struct Extent {
    pub origin: [f64; 2],
    pub cols: usize,
    pub rows: usize,
}

/// Why a world has no grid.
pub(crate) enum ExtentError {
    /// A point, the start or the goal is not finite.
    NotFinite,
    /// The grid would need this many cells (NaN: too many to count), more than allowed.
    TooManyCells(f64),
}

/// The grid of square cells of side `cell_m` (m, > 0) over the box that holds the start, the
/// goal and every point (m, global frame), widened by `margin_m` on every side: at most
/// `max_cells` cells.
pub(crate) fn extent<'p>(
    points_global: impl Iterator<Item = &'p [f64; 2]>,
    start_global: [f64; 2],
    goal_global: [f64; 2],
    margin_m: f64,
    cell_m: f64,
    max_cells: usize,
) -> Result<Extent, ExtentError> {
    let finite = |p: [f64; 2]| p[0].is_finite() && p[1].is_finite();
    if !finite(start_global) || !finite(goal_global) {
        return Err(ExtentError::NotFinite);
    }
    let mut lo = [
        start_global[0].min(goal_global[0]),
        start_global[1].min(goal_global[1]),
    ];
    let mut hi = [
        start_global[0].max(goal_global[0]),
        start_global[1].max(goal_global[1]),
    ];
    for p in points_global {
        if !finite(*p) {
            return Err(ExtentError::NotFinite);
        }
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let origin = [lo[0] - margin_m, lo[1] - margin_m];
    let cols = ((hi[0] + margin_m - origin[0]) / cell_m).ceil() + 1.0;
    let rows = ((hi[1] + margin_m - origin[1]) / cell_m).ceil() + 1.0;
    let cells = cols * rows;
    // NaN (a span too wide to count) is refused too.
    if cells.is_nan() || cells > max_cells as f64 {
        return Err(ExtentError::TooManyCells(cells));
    }
    Ok(Extent {
        origin,
        cols: cols as usize,
        rows: rows as usize,
    })
}

/// Why there is no optimal length.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimalError {
    #[error("the clearance must be finite and at least 0 m, and the resolution finite and positive (m), not {clearance_m} and {resolution_m}")]
    Settings { clearance_m: f64, resolution_m: f64 },
    #[error("the world needs {cells} cells at a resolution of {resolution_m} m (at most {MAX_CELLS}): choose a coarser resolution")]
    TooManyCells { cells: f64, resolution_m: f64 },
    #[error("the start or the goal is not a finite point")]
    NotFinite,
    #[error("no way from the start to the goal keeps the clearance")]
    Unreachable,
}

/// The shortest way from `start_global` to `goal_global` (m) among `obstacles` that keeps the
/// clearance, on a grid of the given resolution (see the module's description).
pub fn optimal_length(
    obstacles: &ObstacleMap,
    start_global: [f64; 2],
    goal_global: [f64; 2],
    settings: OptimalSettings,
) -> Result<f64, OptimalError> {
    let OptimalSettings {
        clearance_m,
        resolution_m: res,
    } = settings;
    if !(clearance_m.is_finite() && clearance_m >= 0.0 && res.is_finite() && res > 0.0) {
        return Err(OptimalError::Settings {
            clearance_m,
            resolution_m: res,
        });
    }
    let Extent { origin, cols, rows } = extent(
        obstacles.points(),
        start_global,
        goal_global,
        clearance_m + 2.0 * res,
        res,
        MAX_CELLS,
    )
    .map_err(|e| match e {
        ExtentError::NotFinite => OptimalError::NotFinite,
        ExtentError::TooManyCells(cells) => OptimalError::TooManyCells {
            cells,
            resolution_m: res,
        },
    })?;
    let centre = |x: usize, y: usize| {
        [
            origin[0] + (x as f64 + 0.5) * res,
            origin[1] + (y as f64 + 0.5) * res,
        ]
    };
    let cell_of = |p: [f64; 2]| {
        (
            (((p[0] - origin[0]) / res).floor() as usize).min(cols - 1),
            (((p[1] - origin[1]) / res).floor() as usize).min(rows - 1),
        )
    };
    // Each point blocks the cells whose centres lie within the clearance of it.
    let mut grid = Grid::new(cols, rows);
    let reach = (clearance_m / res).ceil() as i64 + 1;
    for p in obstacles.points() {
        let (cx, cy) = cell_of(*p);
        for y in (cy as i64 - reach).max(0)..=(cy as i64 + reach).min(rows as i64 - 1) {
            for x in (cx as i64 - reach).max(0)..=(cx as i64 + reach).min(cols as i64 - 1) {
                let c = centre(x as usize, y as usize);
                if (c[0] - p[0]).hypot(c[1] - p[1]) < clearance_m {
                    grid.set_blocked(x as usize, y as usize, true);
                }
            }
        }
    }
    let (s, g) = (cell_of(start_global), cell_of(goal_global));
    grid.set_blocked(s.0, s.1, false);
    grid.set_blocked(g.0, g.1, false);
    let (_, way) = grid.shortest_path(s, g).ok_or(OptimalError::Unreachable)?;
    // The way's points: the start, the centres of the cells between, the goal.
    let mut points = vec![start_global];
    if way.len() > 2 {
        points.extend(way[1..way.len() - 1].iter().map(|&(x, y)| centre(x, y)));
    }
    points.push(goal_global);
    let sees = |a: [f64; 2], b: [f64; 2]| {
        let steps = ((a[0] - b[0]).hypot(a[1] - b[1]) / res * 8.0)
            .ceil()
            .max(1.0) as usize;
        (0..=steps).all(|k| {
            let t = k as f64 / steps as f64;
            let (x, y) = cell_of([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            grid.is_free(x as i64, y as i64)
        })
    };
    let dist = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    let (mut length, mut i) = (0.0, 0);
    while i + 1 < points.len() {
        // On along the way while point i sees the next point; the neighbour is always taken
        // (neighbouring free cells, or the start's or goal's own cell).
        let mut j = i + 1;
        while j + 1 < points.len() && sees(points[i], points[j + 1]) {
            j += 1;
        }
        length += dist(points[i], points[j]);
        i = j;
    }
    Ok(length)
}
