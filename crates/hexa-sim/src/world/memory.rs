//! The robot's memory of what its sensor has seen, and the free-space replanner over it: the
//! ports `map.waypoint` and `map.unreachable` of `docs/language.md`.
//!
//! # The grid
//!
//! An occupancy grid in the world (global) frame: square cells of side `cell` (the sensor's
//! `cell`, m, default [`DEFAULT_CELL_M`]), each unknown, free or occupied. Its extent is the
//! world's bounds (every obstacle point, the goal and the robot's start) widened by
//! [`MARGIN_M`] plus the sensor's range and the clearance on each side, so that a way round
//! the outside of what is there is found too; a world that needs more than [`MAX_CELLS`] cells
//! is refused (choose a coarser `cell`). Its memory is sized once, when it is made.
//!
//! Each sensing marks the grid: a cell that holds a point seen is occupied (for good: obstacles
//! do not move), and a cell wholly within the sensor's range of the CoG that holds none is free
//! (unless occupied). A cell is *blocked* for the replanner when it is occupied or its centre
//! lies closer than the clearance (the sensor's `block` b, the robot's clearance) to a point
//! seen: the seen world inflated by the clearance, the rule `world::grid`'s optimal length
//! uses on the whole world. Unknown cells are free to the replanner.
//!
//! # The replanner
//!
//! A shortest 8-connected way over the grid (A*, [`grid::Search`], no cut corners) from the
//! reference point's cell to the goal's, unknown cells taken as free, blocked cells avoided.
//! The robot may stand in a blocked cell (it walks within the clearance of a wall it follows,
//! or a cell holds the wall and the robot): the way may leave the blocked cells around its start
//! (moving from blocked cell to blocked cell, never into an occupied one) but, once on a free
//! cell, enters no blocked cell again but the goal's. The way is kept and searched again only
//! when a cell on it turns blocked or the robot's cell is not on it (with no way, when the
//! robot's cell changes: cells only turn blocked) (a free-space replanner,
//! as D* Lite is, with A* recomputed on change rather than repaired).
//!
//! The waypoint is the goal when the straight segment from the reference point to it crosses
//! no blocked cell (by the same rule: a start in blocked cells may leave them); otherwise the
//! centre of the farthest cell of the way, of the next [`LOOKAHEAD`] cells after the robot's,
//! that a straight segment reaches so, and at least the next cell's. When no way joins the
//! robot's cell to the goal's even with unknown cells free, the goal is unreachable and the
//! waypoint is the reference point itself (stand still).
//!
//! The memory is the plant's, not in its `Copy` state: it holds every sensing the executor
//! makes during a run, event location's included, in the order it makes them, so a run is
//! deterministic. No I/O; after the grid is made, a sensing allocates nothing but when a
//! search's open list or the way outgrows its longest before.

use super::grid;

/// The default side of a cell, m.
pub const DEFAULT_CELL_M: f64 = 0.25;
/// The most cells a grid may have (a world needing more is refused).
pub const MAX_CELLS: usize = 4_000_000;
/// How far the grid reaches beyond the world's bounds, m (besides the range and clearance).
pub const MARGIN_M: f64 = 2.0;
/// How many cells of the way past the robot's the waypoint looks at.
pub const LOOKAHEAD: usize = 32;

/// What the grid knows of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    Unknown,
    Free,
    Occupied,
}

/// Why a grid cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MemoryError {
    #[error("sensor.cell: the map's cell must be finite and positive (m), not {cell_m}")]
    Cell { cell_m: f64 },
    #[error("sensor.cell: the world's map needs {cells} cells of {cell_m} m (at most {MAX_CELLS}): choose a coarser `cell`")]
    TooManyCells { cells: f64, cell_m: f64 },
    #[error("the world's map has a point, a start or a goal that is not finite")]
    NotFinite,
}

/// What a replanner reads: the waypoint and whether the goal is unreachable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// `map.waypoint`, m, global frame.
    pub waypoint_global: [f64; 2],
    /// `map.unreachable`.
    pub unreachable: bool,
}

/// The occupancy grid and the replanner's state.
#[derive(Debug, Clone)]
pub struct Memory {
    origin: [f64; 2],
    cell: f64,
    cols: usize,
    rows: usize,
    clearance: f64,
    goal_global: [f64; 2],
    cells: Vec<Cell>,
    blocked: Vec<bool>,
    /// Per cell, 1 + its place on the current way, or 0.
    on_way: Vec<u32>,
    way: Vec<usize>,
    /// A cell of the way turned blocked since it was found.
    stale: bool,
    /// No way was found at the last search (until the next one).
    unreachable: bool,
    search: grid::Search,
    /// How many searches this memory has made, and the cell the last started from.
    searches: u64,
    searched_from: usize,
}

impl Memory {
    /// An empty grid over the world of `points_global` (m, global frame) with its `start_global`
    /// and `goal_global`, of cells of side `cell_m`, for a sensor of `range_m` and a robot of
    /// clearance `clearance_m`.
    pub fn new<'p>(
        points_global: impl Iterator<Item = &'p [f64; 2]>,
        start_global: [f64; 2],
        goal_global: [f64; 2],
        cell_m: f64,
        range_m: f64,
        clearance_m: f64,
    ) -> Result<Memory, MemoryError> {
        if !(cell_m.is_finite() && cell_m > 0.0) {
            return Err(MemoryError::Cell { cell_m });
        }
        let range = if range_m.is_finite() {
            range_m.max(0.0)
        } else {
            0.0
        };
        let clearance = if clearance_m.is_finite() {
            clearance_m.max(0.0)
        } else {
            0.0
        };
        let grid::Extent { origin, cols, rows } = grid::extent(
            points_global,
            start_global,
            goal_global,
            MARGIN_M + range + clearance,
            cell_m,
            MAX_CELLS,
        )
        .map_err(|e| match e {
            grid::ExtentError::NotFinite => MemoryError::NotFinite,
            grid::ExtentError::TooManyCells(cells) => MemoryError::TooManyCells { cells, cell_m },
        })?;
        let n = cols * rows;
        Ok(Memory {
            origin,
            cell: cell_m,
            cols,
            rows,
            clearance,
            goal_global,
            cells: vec![Cell::Unknown; n],
            blocked: vec![false; n],
            on_way: vec![0; n],
            way: Vec::new(),
            stale: true,
            unreachable: false,
            search: grid::Search::default(),
            searches: 0,
            searched_from: usize::MAX,
        })
    }

    /// The grid's columns and rows.
    pub fn size(&self) -> (usize, usize) {
        (self.cols, self.rows)
    }

    /// The side of a cell, m.
    pub fn cell_m(&self) -> f64 {
        self.cell
    }

    /// What the grid knows of the cell that holds `p_global` (m); `None` outside the grid.
    pub fn at(&self, p_global: [f64; 2]) -> Option<Cell> {
        self.index_of(p_global).map(|i| self.cells[i])
    }

    /// Whether the replanner avoids the cell that holds `p_global` (outside the grid: yes).
    pub fn blocked_at(&self, p_global: [f64; 2]) -> bool {
        self.index_of(p_global).is_none_or(|i| self.blocked[i])
    }

    /// How many searches the replanner has made.
    pub fn searches(&self) -> u64 {
        self.searches
    }

    /// How many cells are occupied, free and unknown.
    pub fn counts(&self) -> [usize; 3] {
        let mut n = [0; 3];
        for c in &self.cells {
            n[*c as usize] += 1;
        }
        n
    }

    /// The cell (x, y) of `p`, `None` outside the grid or not finite.
    fn xy_of(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let x = ((p[0] - self.origin[0]) / self.cell).floor();
        let y = ((p[1] - self.origin[1]) / self.cell).floor();
        let inside = x >= 0.0 && y >= 0.0 && x < self.cols as f64 && y < self.rows as f64;
        inside.then_some((x as usize, y as usize))
    }

    fn index_of(&self, p: [f64; 2]) -> Option<usize> {
        self.xy_of(p).map(|(x, y)| y * self.cols + x)
    }

    /// The cell of `p` clamped into the grid (a robot beyond its edge plans from the edge).
    fn clamped_index(&self, p: [f64; 2]) -> usize {
        let clamp = |v: f64, o: f64, n: usize| {
            let c = ((v - o) / self.cell).floor();
            if c.is_nan() {
                0
            } else {
                c.clamp(0.0, (n - 1) as f64) as usize
            }
        };
        clamp(p[1], self.origin[1], self.rows) * self.cols + clamp(p[0], self.origin[0], self.cols)
    }

    fn centre(&self, i: usize) -> [f64; 2] {
        let (x, y) = (i % self.cols, i / self.cols);
        [
            self.origin[0] + (x as f64 + 0.5) * self.cell,
            self.origin[1] + (y as f64 + 0.5) * self.cell,
        ]
    }

    /// Marks one sensing: the sensor at `cog_global` with `range_m`, and the points it saw
    /// (m, global frame).
    pub fn mark(&mut self, cog_global: [f64; 2], range_m: f64, seen_global: &[[f64; 2]]) {
        let c = self.cell;
        if range_m.is_finite() && range_m > 0.0 && cog_global.iter().all(|v| v.is_finite()) {
            // Cells whose four corners lie within range: the sensor saw all of each.
            let lo = self.xy_of_clamped([cog_global[0] - range_m, cog_global[1] - range_m]);
            let hi = self.xy_of_clamped([cog_global[0] + range_m, cog_global[1] + range_m]);
            let r2 = range_m * range_m;
            for y in lo.1..=hi.1 {
                for x in lo.0..=hi.0 {
                    let x0 = self.origin[0] + x as f64 * c - cog_global[0];
                    let y0 = self.origin[1] + y as f64 * c - cog_global[1];
                    let far_x = x0.abs().max((x0 + c).abs());
                    let far_y = y0.abs().max((y0 + c).abs());
                    let i = y * self.cols + x;
                    if far_x * far_x + far_y * far_y <= r2 && self.cells[i] == Cell::Unknown {
                        self.cells[i] = Cell::Free;
                    }
                }
            }
        }
        let reach = (self.clearance / c).ceil() as i64 + 1;
        let c2 = self.clearance * self.clearance;
        for p in seen_global {
            let Some((px, py)) = self.xy_of(*p) else {
                continue;
            };
            let i = py * self.cols + px;
            self.cells[i] = Cell::Occupied;
            self.block(i);
            let (px, py) = (px as i64, py as i64);
            for y in (py - reach).max(0)..=(py + reach).min(self.rows as i64 - 1) {
                for x in (px - reach).max(0)..=(px + reach).min(self.cols as i64 - 1) {
                    let j = y as usize * self.cols + x as usize;
                    if self.blocked[j] {
                        continue;
                    }
                    let m = self.centre(j);
                    let (dx, dy) = (m[0] - p[0], m[1] - p[1]);
                    if dx * dx + dy * dy < c2 {
                        self.block(j);
                    }
                }
            }
        }
    }

    fn xy_of_clamped(&self, p: [f64; 2]) -> (usize, usize) {
        let i = self.clamped_index(p);
        (i % self.cols, i / self.cols)
    }

    fn block(&mut self, i: usize) {
        if !self.blocked[i] {
            self.blocked[i] = true;
            if self.on_way[i] != 0 {
                self.stale = true;
            }
        }
    }

    /// Whether a way may step from cell `from` onto cell `to`, `goal` the goal's cell.
    fn passable(&self, from: usize, to: usize, goal: usize) -> bool {
        to == goal || !self.blocked[to] || (self.blocked[from] && self.cells[to] != Cell::Occupied)
    }

    /// The waypoint and whether the goal is unreachable, the reference point at `reference_global`
    /// (m): searches again if the way is stale or the robot's cell is not on it.
    pub fn plan(&mut self, reference_global: [f64; 2]) -> Plan {
        let here = self.clamped_index(reference_global);
        let goal = self.clamped_index(self.goal_global);
        // Cells only ever turn blocked, so a goal unreachable from a cell stays so from it.
        let lost = if self.unreachable {
            here != self.searched_from
        } else {
            self.on_way[here] == 0
        };
        if self.stale || lost {
            self.replan(here, goal);
        }
        if self.unreachable {
            return Plan {
                waypoint_global: reference_global,
                unreachable: true,
            };
        }
        if self.sees(reference_global, self.goal_global, here, goal) {
            return Plan {
                waypoint_global: self.goal_global,
                unreachable: false,
            };
        }
        let at = self.on_way[here] as usize - 1;
        let last = (at + LOOKAHEAD).min(self.way.len() - 1);
        let mut pick = (at + 1).min(last);
        for k in at + 2..=last {
            let target = self.centre(self.way[k]);
            if !self.sees(reference_global, target, here, goal) {
                break;
            }
            pick = k;
        }
        let waypoint_global = if self.way[pick] == goal {
            self.goal_global
        } else {
            self.centre(self.way[pick])
        };
        Plan {
            waypoint_global,
            unreachable: false,
        }
    }

    fn replan(&mut self, here: usize, goal: usize) {
        for &c in &self.way {
            self.on_way[c] = 0;
        }
        self.searches += 1;
        self.searched_from = here;
        let size = (self.cols, self.rows);
        let cols = self.cols;
        let xy = |i: usize| (i % cols, i / cols);
        let mut search = std::mem::take(&mut self.search);
        let found = search.run(size, xy(here), xy(goal), |from, to| {
            self.passable(from, to, goal)
        });
        let mut way = std::mem::take(&mut self.way);
        if found.is_some() {
            search.way(goal, &mut way);
        } else {
            way.clear();
        }
        self.search = search;
        for (k, &c) in way.iter().enumerate() {
            self.on_way[c] = k as u32 + 1;
        }
        self.unreachable = found.is_none();
        self.way = way;
        self.stale = false;
    }

    /// Whether the straight segment from `a` (in cell `from`) to `b` crosses only cells a way
    /// from `from` may step through (a walk of the cells it crosses; where it passes a corner,
    /// both cells beside it count).
    fn sees(&self, a: [f64; 2], b: [f64; 2], from: usize, goal: usize) -> bool {
        let c = self.cell;
        let (ax, ay) = ((a[0] - self.origin[0]) / c, (a[1] - self.origin[1]) / c);
        let (bx, by) = ((b[0] - self.origin[0]) / c, (b[1] - self.origin[1]) / c);
        if ![ax, ay, bx, by].iter().all(|v| v.is_finite()) {
            return false;
        }
        let (mut x, mut y) = ((from % self.cols) as i64, (from / self.cols) as i64);
        let end = self.clamped_index(b);
        let (ex, ey) = ((end % self.cols) as i64, (end / self.cols) as i64);
        let (dx, dy) = (bx - ax, by - ay);
        let (sx, sy) = (dx.signum() as i64, dy.signum() as i64);
        // The segment's parameter at the next vertical and horizontal cell boundary.
        let next = |p: f64, d: f64, cell: i64| {
            if d > 0.0 {
                ((cell + 1) as f64 - p) / d
            } else if d < 0.0 {
                (cell as f64 - p) / d
            } else {
                f64::INFINITY
            }
        };
        let mut tx = next(ax, dx, x);
        let mut ty = next(ay, dy, y);
        let (step_x, step_y) = (
            if dx != 0.0 {
                1.0 / dx.abs()
            } else {
                f64::INFINITY
            },
            if dy != 0.0 {
                1.0 / dy.abs()
            } else {
                f64::INFINITY
            },
        );
        let inside = |x: i64, y: i64| {
            x >= 0 && y >= 0 && (x as usize) < self.cols && (y as usize) < self.rows
        };
        let mut at = from;
        let budget = self.cols + self.rows + 2;
        for _ in 0..budget {
            // At the end's cell, or past both next boundaries: every cell crossed was passable.
            if (x, y) == (ex, ey) || (tx > 1.0 && ty > 1.0) {
                return true;
            }
            let to = |nx: i64, ny: i64| {
                inside(nx, ny) && self.passable(at, ny as usize * self.cols + nx as usize, goal)
            };
            if tx < ty {
                if !to(x + sx, y) {
                    return false;
                }
                x += sx;
                tx += step_x;
            } else if ty < tx {
                if !to(x, y + sy) {
                    return false;
                }
                y += sy;
                ty += step_y;
            } else {
                if !(to(x + sx, y) && to(x, y + sy) && to(x + sx, y + sy)) {
                    return false;
                }
                x += sx;
                y += sy;
                tx += step_x;
                ty += step_y;
            }
            at = y as usize * self.cols + x as usize;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall of points along x = 1 from y = −1 to y = 1, 0.05 m apart.
    fn wall() -> Vec<[f64; 2]> {
        (0..=40).map(|k| [1.0, -1.0 + k as f64 * 0.05]).collect()
    }

    #[test]
    fn a_sensing_marks_the_points_seen_occupied_and_the_cells_in_range_free() {
        let points = wall();
        let mut m = Memory::new(points.iter(), [0.0, 0.0], [2.0, 0.0], 0.25, 0.5, 0.15).unwrap();
        assert_eq!(m.at([0.6, 0.0]), Some(Cell::Unknown));
        // The sensor at (0.6, 0): the wall points within 0.5 m of it.
        let seen: Vec<[f64; 2]> = points
            .iter()
            .copied()
            .filter(|p| (p[0] - 0.6).hypot(p[1]) <= 0.5)
            .collect();
        m.mark([0.6, 0.0], 0.5, &seen);
        for p in &seen {
            assert_eq!(m.at(*p), Some(Cell::Occupied), "{p:?}");
            assert!(m.blocked_at(*p));
        }
        // The cell of the CoG is wholly within range and holds no point: free.
        assert_eq!(m.at([0.6, 0.0]), Some(Cell::Free));
        // A wall point beyond the range is not known, nor is a cell across the wall.
        assert_eq!(m.at([1.0, 0.9]), Some(Cell::Unknown));
        assert_eq!(m.at([1.6, 0.0]), Some(Cell::Unknown));
        let [occupied, free, unknown] = {
            let [u, f, o] = m.counts();
            [o, f, u]
        };
        // The points seen span y in [−0.3, 0.3] at x = 1: three cells of 0.25 m (the grid's
        // lines at y = −0.4, −0.15, 0.1, 0.35).
        assert_eq!(occupied, 3);
        assert!(free >= 1 && unknown > 100, "{free} {unknown}");
    }

    #[test]
    fn the_waypoint_is_the_goal_until_a_wall_seen_blocks_the_way_and_then_goes_round_it() {
        let points = wall();
        let (start, goal) = ([0.0, 0.0], [2.0, 0.0]);
        let mut m = Memory::new(points.iter(), start, goal, 0.25, 0.5, 0.15).unwrap();
        // Nothing seen: the straight way is clear.
        assert_eq!(m.plan(start).waypoint_global, goal);
        m.mark([0.6, 0.0], 0.5, &points);
        let p = m.plan(start);
        assert!(!p.unreachable);
        let w = p.waypoint_global;
        // Round the wall's end (|y| > 1 at x = 1), not through it: the waypoint is off the
        // straight line and the segment to it misses the wall.
        assert!(w[1].abs() > 0.2, "{w:?}");
        assert!(w[0] < 1.0 + 1e-9, "{w:?}");
        // Walking on from waypoint to waypoint reaches the goal without crossing x = 1 inside
        // the wall.
        let mut at = start;
        for _ in 0..200 {
            let next = m.plan(at).waypoint_global;
            let (dx, dy) = (next[0] - at[0], next[1] - at[1]);
            let d = dx.hypot(dy);
            if d < 1e-9 {
                break;
            }
            let step = d.min(0.05);
            let to = [at[0] + dx / d * step, at[1] + dy / d * step];
            if (at[0] - 1.0) * (to[0] - 1.0) <= 0.0 {
                let y = at[1] + (to[1] - at[1]) * (1.0 - at[0]) / (to[0] - at[0]);
                assert!(y.abs() > 1.0 + 0.1, "crossed the wall at y = {y}");
            }
            at = to;
        }
        assert!((at[0] - goal[0]).hypot(at[1] - goal[1]) < 1e-6, "{at:?}");
    }

    #[test]
    fn a_goal_walled_in_is_unreachable_and_the_waypoint_stands_still() {
        // A closed square of points round the goal.
        let mut points = Vec::new();
        for k in 0..=40 {
            let t = -1.0 + k as f64 * 0.05;
            points.extend([[3.0 + t, -1.0], [3.0 + t, 1.0], [2.0, t], [4.0, t]]);
        }
        let mut m = Memory::new(points.iter(), [0.0, 0.0], [3.0, 0.0], 0.25, 0.5, 0.15).unwrap();
        m.mark([1.5, 0.0], 0.5, &points);
        let p = m.plan([0.0, 0.0]);
        assert!(p.unreachable);
        assert_eq!(p.waypoint_global, [0.0, 0.0]);
        // Standing still, the robot is not searched for again; from another cell it is.
        let searches = m.searches();
        assert!(m.plan([0.0, 0.0]).unreachable);
        assert_eq!(m.searches(), searches);
        assert!(m.plan([0.5, 0.0]).unreachable);
        assert_eq!(m.searches(), searches + 1);
    }

    #[test]
    fn bad_cells_and_worlds_too_large_are_refused_naming_the_setting() {
        let none: Vec<[f64; 2]> = Vec::new();
        for cell in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = Memory::new(none.iter(), [0.0; 2], [1.0, 0.0], cell, 0.5, 0.15).unwrap_err();
            assert!(e.to_string().starts_with("sensor.cell:"), "{e}");
        }
        let e = Memory::new(none.iter(), [0.0; 2], [1e5, 0.0], 0.25, 0.5, 0.15).unwrap_err();
        assert!(matches!(e, MemoryError::TooManyCells { .. }), "{e}");
        assert!(e.to_string().contains("coarser `cell`"), "{e}");
    }
}
