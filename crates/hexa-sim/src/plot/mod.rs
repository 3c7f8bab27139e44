//! Drawings of runs, as text: the trajectory plot (the paper's Fig. 15, 22: obstacles with
//! their safety circles, start, goal, the CoG and reference-point paths coloured by behaviour,
//! transition markers, body snapshots, legend, metre axes at equal aspect ratio), the phase
//! portrait of a closed automaton (the same drawing, two variables, free aspect), the
//! time-series plot (Fig. 18: one panel per series, behaviour shading on each), a gait's
//! schedule (Fig. 4), and the replay page (`replay`: one HTML file).
//!
//! Hand-written SVG, no plotting crate, no I/O: each function returns the document as a
//! `String`. **Invariants:** every coordinate written is finite, whatever the input (empty,
//! single-sample, all-equal, NaN or huge values): non-finite samples, and samples beyond
//! ±10¹⁵⁰, are left out, and degenerate ranges are widened. The size is bounded whatever the
//! run's length or the world's number of points (`decimate`: paths at a fraction of a pixel,
//! series at four samples per pixel column, dense obstacles as runs of cells in one path
//! element); labels do not overlap and stay inside the plot area (`labels`).

pub mod decimate;
pub mod labels;
pub mod replay;
pub mod stream;
pub mod study;

pub use study::{comparison_svg, sweep_svg, trajectory_grid_svg, ComparisonBar, SweepSeries};

use hexa_robot::gait::{Gait, SLOTS};
use hexa_robot::geometry::LEGS;
use labels::{Label, LabelBox};
use std::fmt::Write as _;

/// Values beyond this magnitude are not drawn (their differences could overflow).
const HUGE: f64 = 1e150;

/// A white outline behind label text, so that labels stay readable over paths.
const HALO: &str = r#"stroke="white" stroke-width="3" paint-order="stroke""#;

/// The most points one drawn path keeps: past it, the simplification's tolerance doubles
/// until the path fits (about 14 bytes a point).
const PATH_POINT_BUDGET: usize = 25_000;

/// More obstacle points than this are drawn as runs of occupied cells, not one by one.
const EXACT_OBSTACLES: usize = 4_000;
/// At most this many obstacles get a dashed safety circle each (the shaded band is drawn for
/// any number).
const DASHED_CIRCLES: usize = 100;
/// The most transition labels a plot shows (one per edge, where it first fired).
const MAX_LABELS: usize = 40;
/// The cell of dense obstacles, px.
const OBSTACLE_CELL_PX: f64 = 2.0;
/// The radius of an obstacle's dot, px.
const OBSTACLE_DOT_PX: f64 = 3.0;

/// A path sampled in time with the behaviour active at each sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BehaviourPath {
    /// Positions, global frame, m (or, in a phase portrait, the two variables' values).
    pub points_global: Vec<[f64; 2]>,
    /// Index into `TrajectoryPlot::behaviours`, one per sample (extra samples on either side
    /// are ignored).
    pub behaviour: Vec<usize>,
}

/// The robot at one instant, seen from above: the body's outline and the feet.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BodySnapshot {
    /// The body's outline (the hips, in order around it), global frame, m.
    pub outline_global: Vec<[f64; 2]>,
    /// Each leg's hip and foot, global frame, m, and whether the foot is in support.
    pub legs: Vec<([f64; 2], [f64; 2], bool)>,
}

/// The input of `trajectory_svg`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrajectoryPlot {
    pub title: String,
    /// Behaviour names, by index; each gets one colour. The legend lists the behaviours the
    /// paths pass through.
    pub behaviours: Vec<String>,
    /// The CoG path, drawn solid.
    pub cog_path: BehaviourPath,
    /// The reference point's path, drawn dashed.
    pub reference_path: BehaviourPath,
    /// Obstacle points, global frame, m.
    pub obstacles_global: Vec<[f64; 2]>,
    /// The safety distance, m: the radius of the dashed circle around each obstacle (none if
    /// not positive), and where it comes from, for the legend (e.g. "d_o = 0.2 m").
    pub safety_radius: f64,
    pub safety_label: String,
    /// Start and goal, global frame, m.
    pub start_global: Option<[f64; 2]>,
    pub goal_global: Option<[f64; 2]>,
    /// Transitions: where (global frame, m) and a label (e.g. "goal_attraction -> follow_cw").
    pub transitions: Vec<([f64; 2], String)>,
    /// The robot's body and feet at some instants.
    pub snapshots: Vec<BodySnapshot>,
    /// Axis labels; empty: "x (m)" and "y (m)".
    pub x_label: String,
    pub y_label: String,
    /// The axes' scales are free (a phase portrait); otherwise a metre is as long across as up.
    pub free_aspect: bool,
}

/// One panel of a series plot: a label and the values at the plot's times.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Panel<'a> {
    pub label: &'a str,
    pub values: &'a [f64],
}

/// The input of `series_svg`: series sampled at the same instants (the shortest slice sets
/// the length), one panel each, and the behaviour at each sample (shading; empty for none).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SeriesPlot<'a> {
    pub title: &'a str,
    /// Time, s.
    pub time: &'a [f64],
    pub panels: &'a [Panel<'a>],
    /// Index into `behaviours`, one per sample.
    pub behaviour: &'a [usize],
    pub behaviours: &'a [String],
    /// When transitions fired, s: a tick at the top of each panel (at most one per pixel
    /// column), so that a behaviour re-entering itself shows too.
    pub transitions_s: &'a [f64],
}

/// The colour of behaviour `index`: a ten-colour palette, then golden-angle hues.
pub fn behaviour_colour(index: usize) -> String {
    const PALETTE: [&str; 10] = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
        "#bcbd22", "#7f7f7f",
    ];
    match PALETTE.get(index) {
        Some(c) => (*c).to_string(),
        None => {
            let hue = (index as f64 * 137.507_764) % 360.0;
            format!("hsl({:.1},65%,40%)", hue)
        }
    }
}

/// A coordinate or length for the SVG text: two decimals, never NaN.
fn n(x: f64) -> String {
    if x.is_finite() {
        let s = format!("{x:.2}");
        if s == "-0.00" {
            "0.00".to_string()
        } else {
            s
        }
    } else {
        "0".to_string()
    }
}

fn usable(x: f64) -> bool {
    x.is_finite() && x.abs() <= HUGE
}

fn usable2(p: [f64; 2]) -> bool {
    usable(p[0]) && usable(p[1])
}

/// Escapes text for SVG content and attributes.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out
}

/// A closed interval that grows to hold values.
#[derive(Debug, Clone, Copy)]
struct Range {
    lo: f64,
    hi: f64,
}

impl Range {
    fn empty() -> Range {
        Range {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }

    fn add(&mut self, x: f64) {
        if usable(x) {
            self.lo = self.lo.min(x);
            self.hi = self.hi.max(x);
        }
    }

    /// A usable, non-degenerate range: `fallback` if nothing was added, widened about its
    /// centre if too thin.
    fn settle(self, fallback: (f64, f64), min_width: f64) -> Range {
        if self.lo > self.hi {
            return Range {
                lo: fallback.0,
                hi: fallback.1,
            };
        }
        let width = self.hi - self.lo;
        let min_width = min_width.max(1e-9 * self.lo.abs().max(self.hi.abs()));
        if width < min_width {
            let centre = 0.5 * (self.lo + self.hi);
            Range {
                lo: centre - 0.5 * min_width,
                hi: centre + 0.5 * min_width,
            }
        } else {
            self
        }
    }

    fn pad(self, fraction: f64) -> Range {
        let p = (self.hi - self.lo) * fraction;
        Range {
            lo: self.lo - p,
            hi: self.hi + p,
        }
    }

    fn width(self) -> f64 {
        self.hi - self.lo
    }
}

/// Tick positions at round values (1, 2 or 5 × 10ᵏ apart), about `target` of them and at least
/// three, and the decimals to print them with.
fn ticks(range: Range, target: f64) -> (Vec<f64>, usize) {
    let width = range.width();
    if !(width > 0.0 && width.is_finite()) {
        return (vec![range.lo], 2);
    }
    let raw = width / target.max(3.0);
    let mut exp = raw.log10().floor() as i32;
    let mut mantissa = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|m| m * 10f64.powi(exp) >= raw)
        .unwrap_or(10.0);
    if mantissa == 10.0 {
        mantissa = 1.0;
        exp += 1;
    }
    loop {
        let step = mantissa * 10f64.powi(exp);
        if !(step > 0.0 && step.is_finite()) {
            return (vec![range.lo], 2);
        }
        let first = (range.lo / step).ceil();
        let mut out = Vec::new();
        for k in 0..400 {
            let t = (first + k as f64) * step;
            if t > range.hi + step * 1e-9 {
                break;
            }
            out.push(t);
        }
        if out.len() >= 3 || exp < -300 {
            return (out, (-exp).clamp(0, 300) as usize);
        }
        // Too few: the next rounder step below (5 → 2 → 1 → 0.5 ...).
        (mantissa, exp) = match mantissa as u8 {
            5 => (2.0, exp),
            2 => (1.0, exp),
            _ => (5.0, exp - 1),
        };
    }
}

fn tick_label(t: f64, decimals: usize) -> String {
    let s = format!("{t:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Maps data coordinates to SVG pixels.
#[derive(Debug, Clone, Copy)]
struct Frame {
    x: Range,
    y: Range,
    left: f64,
    top: f64,
    width: f64,
    height: f64,
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        self.left + (x - self.x.lo) / self.x.width() * self.width
    }

    fn py(&self, y: f64) -> f64 {
        self.top + (self.y.hi - y) / self.y.width() * self.height
    }

    /// The frame, ticks with grid lines, tick labels and axis labels.
    fn axes(&self, svg: &mut String, x_label: &str, y_label: &str, x_ticks: bool) {
        let _ = writeln!(svg, r#"<g class="axes" data-label="{}">"#, esc(y_label));
        let _ = writeln!(
            svg,
            r##"<rect class="plot-area" x="{}" y="{}" width="{}" height="{}" fill="white" stroke="#333" stroke-width="1"/>"##,
            n(self.left),
            n(self.top),
            n(self.width),
            n(self.height)
        );
        let bottom = self.top + self.height;
        let right = self.left + self.width;
        let (xt, xd) = ticks(self.x, self.width / 80.0);
        for t in xt {
            let x = self.px(t);
            let _ = writeln!(
                svg,
                r##"<line x1="{x}" y1="{t0}" x2="{x}" y2="{b}" stroke="#ddd" stroke-width="0.5"/><line x1="{x}" y1="{b}" x2="{x}" y2="{b5}" stroke="#333"/>"##,
                x = n(x),
                t0 = n(self.top),
                b = n(bottom),
                b5 = n(bottom + 5.0)
            );
            if x_ticks {
                let _ = writeln!(
                    svg,
                    r#"<text class="tick-x" x="{}" y="{}" font-size="11" text-anchor="middle">{}</text>"#,
                    n(x),
                    n(bottom + 17.0),
                    tick_label(t, xd)
                );
            }
        }
        let (yt, yd) = ticks(self.y, self.height / 50.0);
        for t in yt {
            let y = self.py(t);
            let _ = writeln!(
                svg,
                r##"<line x1="{l}" y1="{y}" x2="{r}" y2="{y}" stroke="#ddd" stroke-width="0.5"/><line x1="{l5}" y1="{y}" x2="{l}" y2="{y}" stroke="#333"/><text class="tick-y" x="{lt}" y="{yt}" font-size="11" text-anchor="end">{label}</text>"##,
                l = n(self.left),
                r = n(right),
                l5 = n(self.left - 5.0),
                y = n(y),
                lt = n(self.left - 8.0),
                yt = n(y + 4.0),
                label = tick_label(t, yd)
            );
        }
        if !x_label.is_empty() {
            let _ = writeln!(
                svg,
                r#"<text x="{}" y="{}" font-size="12" text-anchor="middle">{}</text>"#,
                n(self.left + self.width / 2.0),
                n(bottom + 36.0),
                esc(x_label)
            );
        }
        let cy = self.top + self.height / 2.0;
        let cx = self.left - 48.0;
        let _ = writeln!(
            svg,
            r#"<text x="{x}" y="{y}" font-size="12" text-anchor="middle" transform="rotate(-90 {x} {y})">{}</text>"#,
            esc(y_label),
            x = n(cx),
            y = n(cy)
        );
        let _ = writeln!(svg, "</g>");
    }

    /// The plot area as a box, px.
    fn area(&self) -> LabelBox {
        LabelBox {
            x: self.left,
            y: self.top,
            w: self.width,
            h: self.height,
        }
    }
}

fn open_svg(width: f64, height: f64, title: &str) -> String {
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif">"#,
        w = n(width),
        h = n(height)
    );
    let _ = writeln!(svg, "<title>{}</title>", esc(title));
    let _ = writeln!(
        svg,
        r#"<rect x="0" y="0" width="{}" height="{}" fill="white"/>"#,
        n(width),
        n(height)
    );
    if !title.is_empty() {
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="22" font-size="15" font-weight="bold" text-anchor="middle">{}</text>"#,
            n(width / 2.0),
            esc(title)
        );
    }
    svg
}

/// A path's samples in pixels, grouped into runs of one behaviour and simplified to `tol` px.
/// Each run also holds the first sample of the next, so that the drawn path has no gaps; a run
/// that covers less than four tolerances when the next behaviour starts is continued instead
/// (the switch could not be seen), so that fast switching draws in the colour of the behaviour
/// that started it. Unusable samples are left out, and break the line: the samples either side
/// of one are not joined (a phase portrait's jumps are marked so).
fn pixel_runs(
    path: &BehaviourPath,
    map: &impl Fn([f64; 2]) -> [f64; 2],
    tol: f64,
) -> Vec<(usize, Vec<[f64; 2]>)> {
    let mut runs: Vec<(usize, Vec<[f64; 2]>)> = Vec::new();
    let min_extent = 4.0 * tol;
    let mut broken = false;
    for (p, b) in path.points_global.iter().zip(&path.behaviour) {
        if !usable2(*p) {
            broken = true;
            continue;
        }
        let q = map(*p);
        match runs.last_mut() {
            _ if std::mem::take(&mut broken) => runs.push((*b, vec![q])),
            Some((last, points)) if *last == *b => points.push(q),
            Some((_, points)) => {
                let o = points[0];
                let small = points
                    .iter()
                    .all(|r| (r[0] - o[0]).abs() < min_extent && (r[1] - o[1]).abs() < min_extent);
                points.push(q);
                if !small {
                    runs.push((*b, vec![q]));
                }
            }
            None => runs.push((*b, vec![q])),
        }
    }
    for (_, points) in &mut runs {
        *points = decimate::simplify(points, tol);
    }
    runs
}

/// The runs of a path (mapped by `map`) at the finest tolerance from `tol` up that keeps it
/// within `budget` points (the tolerance doubles, up to `max_tol`).
fn budget_runs(
    path: &BehaviourPath,
    map: impl Fn([f64; 2]) -> [f64; 2],
    mut tol: f64,
    max_tol: f64,
    budget: usize,
) -> Vec<(usize, Vec<[f64; 2]>)> {
    loop {
        let runs = pixel_runs(path, &map, tol);
        let points: usize = runs.iter().map(|(_, p)| p.len()).sum();
        if points <= budget || tol > max_tol {
            return runs;
        }
        tol *= 2.0;
    }
}

/// Pixel points as polyline text.
fn coords(points: &[[f64; 2]]) -> String {
    let mut s = String::with_capacity(points.len() * 14);
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{},{}", n(p[0]), n(p[1]));
    }
    s
}

/// A path drawn as one element per behaviour: each run a subpath (`M x,y L x,y ...`; a run of one
/// point a dot, by the round caps).
fn draw_path(svg: &mut String, frame: &Frame, path: &BehaviourPath, class: &str, dashed: bool) {
    let (width, dash) = if dashed {
        ("1.3", r#" stroke-dasharray="5 3""#)
    } else {
        ("2.2", "")
    };
    let map = |p: [f64; 2]| [frame.px(p[0]), frame.py(p[1])];
    let runs = budget_runs(path, map, decimate::PATH_TOL_PX, 64.0, PATH_POINT_BUDGET);
    let mut by_behaviour: Vec<(usize, String)> = Vec::new();
    for (b, points) in runs {
        let at = match by_behaviour.iter().position(|(x, _)| *x == b) {
            Some(i) => i,
            None => {
                by_behaviour.push((b, String::new()));
                by_behaviour.len() - 1
            }
        };
        let d = &mut by_behaviour[at].1;
        for (i, p) in points.iter().enumerate() {
            let sep = match i {
                0 => "M",
                1 => "L",
                _ => " ",
            };
            let _ = write!(d, "{sep}{},{}", n(p[0]), n(p[1]));
        }
        if points.len() == 1 {
            d.push_str("h0");
        }
    }
    by_behaviour.sort_by_key(|(b, _)| *b);
    for (b, d) in by_behaviour {
        let colour = behaviour_colour(b);
        let _ = writeln!(
            svg,
            r#"<path class="{class}" data-behaviour="{b}" fill="none" stroke="{colour}" stroke-width="{width}"{dash} stroke-linejoin="round" stroke-linecap="round" d="{d}"/>"#
        );
    }
}

/// Path data of the obstacles (pixels): each point as a zero-length segment, or, past
/// `EXACT_OBSTACLES`, each run of occupied cells as one horizontal segment. Drawn with round
/// caps, a stroke of width 2r paints the disc of radius r around every point.
fn obstacle_path(frame: &Frame, obstacles: &[[f64; 2]], margin_px: f64) -> String {
    let mut d = String::new();
    let usable_points = obstacles.iter().filter(|p| usable2(**p));
    let in_view = |q: [f64; 2]| {
        q[0] >= frame.left - margin_px
            && q[0] <= frame.left + frame.width + margin_px
            && q[1] >= frame.top - margin_px
            && q[1] <= frame.top + frame.height + margin_px
    };
    if obstacles.len() <= EXACT_OBSTACLES {
        for p in usable_points {
            let q = [frame.px(p[0]), frame.py(p[1])];
            if in_view(q) {
                let _ = write!(d, "M{} {}h0", n(q[0]), n(q[1]));
            }
        }
        return d;
    }
    let origin = [frame.left - margin_px, frame.top - margin_px];
    let size = [
        frame.width + 2.0 * margin_px,
        frame.height + 2.0 * margin_px,
    ];
    let cells = usable_points.map(|p| [frame.px(p[0]) - origin[0], frame.py(p[1]) - origin[1]]);
    for [x, y, len] in decimate::cell_runs(cells, size, OBSTACLE_CELL_PX) {
        let _ = write!(d, "M{} {}h{}", n(x + origin[0]), n(y + origin[1]), n(len));
    }
    d
}

/// The behaviours a path passes through, sorted.
fn used_behaviours<'a>(paths: impl Iterator<Item = &'a BehaviourPath>) -> Vec<usize> {
    let mut used: Vec<usize> = Vec::new();
    for p in paths {
        let len = p.points_global.len().min(p.behaviour.len());
        used.extend(&p.behaviour[..len]);
        used.sort_unstable();
        used.dedup();
    }
    used
}

fn behaviour_name(names: &[String], b: usize) -> String {
    names
        .get(b)
        .cloned()
        .unwrap_or_else(|| format!("behaviour {b}"))
}

/// Writes the placed labels: a leader line where set off, the text, and the box as data
/// (`data-box="x y w h"`, px), which tests check for overlaps.
fn write_labels(svg: &mut String, placed: &[labels::Placed], size: f64) {
    for p in placed {
        let b = p.bbox;
        let _ = write!(
            svg,
            r#"<g class="label" data-box="{} {} {} {}">"#,
            n(b.x),
            n(b.y),
            n(b.w),
            n(b.h)
        );
        if let Some(a) = p.leader {
            // From the anchor to the box's nearest point.
            let tx = a[0].clamp(b.x, b.x + b.w);
            let ty = a[1].clamp(b.y, b.y + b.h);
            let _ = write!(
                svg,
                r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#666" stroke-width="0.7"/>"##,
                n(a[0]),
                n(a[1]),
                n(tx),
                n(ty)
            );
        }
        let weight = if p.key.is_some() {
            r#" font-weight="bold""#
        } else {
            ""
        };
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" font-size="{}"{weight} {HALO}>{}</text></g>"#,
            n(b.x + 1.0),
            n(b.y + 0.95 * size),
            n(size),
            esc(&p.shown)
        );
    }
}

/// The trajectory plot (Fig. 15, 22), or a phase portrait (`free_aspect`), as an SVG document.
pub fn trajectory_svg(plot: &TrajectoryPlot) -> String {
    let d_o = if plot.safety_radius.is_finite() && plot.safety_radius > 0.0 {
        plot.safety_radius.min(HUGE)
    } else {
        0.0
    };
    let start = plot.start_global.filter(|p| usable2(*p));
    let goal = plot.goal_global.filter(|p| usable2(*p));
    let mut xr = Range::empty();
    let mut yr = Range::empty();
    let mut add = |p: [f64; 2], r: f64| {
        if usable2(p) {
            xr.add(p[0] - r);
            xr.add(p[0] + r);
            yr.add(p[1] - r);
            yr.add(p[1] + r);
        }
    };
    for p in &plot.obstacles_global {
        add(*p, d_o);
    }
    for p in plot
        .cog_path
        .points_global
        .iter()
        .chain(&plot.reference_path.points_global)
        .chain(plot.transitions.iter().map(|(p, _)| p))
        .chain(start.iter())
        .chain(goal.iter())
    {
        add(*p, 0.0);
    }
    for s in &plot.snapshots {
        for (hip, foot, _) in &s.legs {
            add(*hip, 0.0);
            add(*foot, 0.0);
        }
    }
    let min_width = if plot.free_aspect { 1e-9 } else { 0.2 };
    let xr = xr.settle((-1.0, 1.0), min_width).pad(0.06);
    let yr = yr.settle((-1.0, 1.0), min_width).pad(0.06);

    // Equal aspect ratio: the plot area takes the data's aspect (kept within 1:2 .. 2:1) and
    // the shorter data range is widened to match it exactly.
    let base = 600.0;
    let (pw, ph, x, y) = if plot.free_aspect {
        (base, base * 0.75, xr, yr)
    } else {
        let aspect = (yr.width() / xr.width()).clamp(0.5, 2.0);
        let (pw, ph) = if aspect >= 1.0 {
            (base / aspect, base)
        } else {
            (base, base * aspect)
        };
        let metres_per_px = (xr.width() / pw).max(yr.width() / ph);
        let widen = |r: Range, px: f64| {
            let c = 0.5 * (r.lo + r.hi);
            let half = 0.5 * metres_per_px * px;
            Range {
                lo: c - half,
                hi: c + half,
            }
        };
        (pw, ph, widen(xr, pw), widen(yr, ph))
    };
    let frame = Frame {
        x,
        y,
        left: 70.0,
        top: 40.0,
        width: pw,
        height: ph,
    };
    let scale = pw / frame.x.width();

    // The labels, placed clear of the markers and of each other, inside the plot area.
    let mut markers: Vec<LabelBox> = Vec::new();
    let mut wanted: Vec<Label> = Vec::new();
    let at = |p: [f64; 2]| [frame.px(p[0]), frame.py(p[1])];
    for (name, p) in [("start", start), ("goal", goal)] {
        if let Some(p) = p {
            markers.push(LabelBox::around(at(p), 7.0));
            wanted.push(Label {
                anchor: at(p),
                text: name.to_string(),
                size: 11.0,
            });
        }
    }
    let transitions: Vec<&([f64; 2], String)> = plot
        .transitions
        .iter()
        .filter(|(p, _)| usable2(*p))
        .collect();
    // Each edge is labelled where it first fired, up to `MAX_LABELS` edges; the other
    // transitions have their markers only.
    let mut labelled: Vec<&str> = Vec::new();
    for (p, label) in &transitions {
        if labelled.len() < MAX_LABELS && !labelled.contains(&label.as_str()) {
            labelled.push(label);
            markers.push(LabelBox::around(at(*p), 6.0));
            wanted.push(Label {
                anchor: at(*p),
                text: label.clone(),
                size: 10.0,
            });
        }
    }
    let placed = labels::place(&wanted, &frame.area(), &markers);
    let keyed: Vec<(usize, &str)> = placed
        .iter()
        .zip(&wanted)
        .filter_map(|(p, w)| p.key.map(|k| (k, w.text.as_str())))
        .collect();

    let used = used_behaviours([&plot.cog_path, &plot.reference_path].into_iter());
    let legend_left = frame.left + pw + 30.0;
    let rows = used.len() + keyed.len() + 9;
    let legend_h = 30.0 + 20.0 * rows as f64;
    let safety_text = format!("obstacle, safety distance {}", plot.safety_label);
    let texts = (used.iter().map(|b| behaviour_name(&plot.behaviours, *b)))
        .chain(keyed.iter().map(|(k, text)| format!("{k}  {text}")))
        .chain([
            safety_text,
            "body; feet in support, in transfer".to_string(),
        ]);
    let total_w = legend_left + legend_width(texts);
    let total_h = (frame.top + ph + 55.0).max(frame.top + legend_h);

    let mut svg = open_svg(total_w, total_h, &plot.title);
    let x_label = if plot.x_label.is_empty() {
        "x (m)"
    } else {
        &plot.x_label
    };
    let y_label = if plot.y_label.is_empty() {
        "y (m)"
    } else {
        &plot.y_label
    };
    frame.axes(&mut svg, x_label, y_label, true);
    let _ = writeln!(
        svg,
        r#"<clipPath id="area"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath><g clip-path="url(#area)">"#,
        n(frame.left),
        n(frame.top),
        n(pw),
        n(ph)
    );
    let r_px = d_o * scale;
    let margin = r_px.min(frame.width) + OBSTACLE_DOT_PX;
    let obstacles = obstacle_path(&frame, &plot.obstacles_global, margin);
    let _ = writeln!(svg, r#"<g class="obstacles">"#);
    if !obstacles.is_empty() {
        if r_px > 0.0 {
            let _ = writeln!(
                svg,
                r##"<path class="safety" d="{obstacles}" fill="none" stroke="#ededed" stroke-width="{}" stroke-linecap="round"/>"##,
                n(2.0 * r_px)
            );
            if plot.obstacles_global.len() <= DASHED_CIRCLES {
                let mut circles = String::new();
                for p in plot.obstacles_global.iter().filter(|p| usable2(**p)) {
                    let q = at(*p);
                    let _ = write!(
                        circles,
                        "M{} {}a{r} {r} 0 1 0 {d} 0a{r} {r} 0 1 0 -{d} 0",
                        n(q[0] - r_px),
                        n(q[1]),
                        r = n(r_px),
                        d = n(2.0 * r_px)
                    );
                }
                let _ = writeln!(
                    svg,
                    r##"<path class="safety-circles" d="{circles}" fill="none" stroke="#999" stroke-width="0.7" stroke-dasharray="3 3"/>"##
                );
            }
        }
        let _ = writeln!(
            svg,
            r##"<path class="obstacle" d="{obstacles}" fill="none" stroke="#b22222" stroke-width="{}" stroke-linecap="round"/>"##,
            n(2.0 * OBSTACLE_DOT_PX)
        );
    }
    let _ = writeln!(svg, "</g>");
    draw_snapshots(&mut svg, &frame, &plot.snapshots);
    draw_path(&mut svg, &frame, &plot.reference_path, "reference", true);
    draw_path(&mut svg, &frame, &plot.cog_path, "cog", false);
    for (p, _) in &transitions {
        let q = at(*p);
        let _ = writeln!(
            svg,
            r##"<circle class="transition" cx="{}" cy="{}" r="4" fill="white" stroke="black" stroke-width="1.5"/>"##,
            n(q[0]),
            n(q[1])
        );
    }
    if let Some(p) = start {
        let [x, y] = at(p);
        let _ = writeln!(
            svg,
            r##"<path class="start" d="M {} {} L {} {} L {} {} Z" fill="black"/>"##,
            n(x),
            n(y - 7.0),
            n(x - 6.0),
            n(y + 5.0),
            n(x + 6.0),
            n(y + 5.0)
        );
    }
    if let Some(p) = goal {
        let [x, y] = at(p);
        let _ = writeln!(
            svg,
            r##"<rect class="goal" x="{}" y="{}" width="10" height="10" fill="#2e8b57" stroke="black"/>"##,
            n(x - 5.0),
            n(y - 5.0)
        );
    }
    let _ = writeln!(svg, "</g>");
    write_labels(&mut svg, &placed[..], 10.0);

    // Legend.
    let mut legend = Legend::new(&mut svg, legend_left, frame.top + 14.0, "behaviours");
    for b in &used {
        legend.line(
            &behaviour_colour(*b),
            "3",
            "",
            &behaviour_name(&plot.behaviours, *b),
        );
    }
    if !keyed.is_empty() {
        legend.gap();
        for (k, text) in &keyed {
            legend.text(&format!("{k}  {text}"));
        }
    }
    legend.gap();
    if !plot.reference_path.points_global.is_empty() && !plot.cog_path.points_global.is_empty() {
        legend.line("#555", "2.2", "", "CoG path");
        legend.line("#555", "1.3", "5 3", "reference point path");
    }
    if !plot.obstacles_global.is_empty() {
        let text = if d_o > 0.0 {
            format!("obstacle, safety distance {}", plot.safety_label)
        } else {
            "obstacle".to_string()
        };
        legend.symbol(
            r##"<circle cx="12" cy="-4" r="3" fill="#b22222"/><circle cx="12" cy="-4" r="8" fill="none" stroke="#999" stroke-dasharray="3 3"/>"##,
            &text,
        );
    }
    if !transitions.is_empty() {
        legend.symbol(
            r##"<circle cx="12" cy="-4" r="4" fill="white" stroke="black" stroke-width="1.5"/>"##,
            "transition",
        );
    }
    if !plot.snapshots.is_empty() {
        legend.symbol(
            r##"<circle cx="6" cy="-4" r="2.2" fill="#333"/><circle cx="18" cy="-4" r="2.2" fill="white" stroke="#333"/>"##,
            "body; feet in support, in transfer",
        );
    }
    legend.end();
    svg.push_str("</svg>\n");
    svg
}

/// The body outlines and legs of the snapshots.
fn draw_snapshots(svg: &mut String, frame: &Frame, snapshots: &[BodySnapshot]) {
    if snapshots.is_empty() {
        return;
    }
    let at = |p: [f64; 2]| [frame.px(p[0]), frame.py(p[1])];
    let mut body = String::new();
    let mut legs = String::new();
    let mut stance = String::new();
    let mut swing = String::new();
    for s in snapshots {
        let outline: Vec<[f64; 2]> = s
            .outline_global
            .iter()
            .filter(|p| usable2(**p))
            .map(|p| at(*p))
            .collect();
        for (i, q) in outline.iter().enumerate() {
            let _ = write!(
                body,
                "{}{} {}",
                if i == 0 { "M" } else { "L" },
                n(q[0]),
                n(q[1])
            );
        }
        if !outline.is_empty() {
            body.push('Z');
        }
        for (hip, foot, support) in s.legs.iter().filter(|(h, f, _)| usable2(*h) && usable2(*f)) {
            let (h, f) = (at(*hip), at(*foot));
            let _ = write!(legs, "M{} {}L{} {}", n(h[0]), n(h[1]), n(f[0]), n(f[1]));
            let feet = if *support { &mut stance } else { &mut swing };
            let _ = write!(feet, "M{} {}h0", n(f[0]), n(f[1]));
        }
    }
    let _ = writeln!(
        svg,
        r##"<g class="snapshots"><path d="{body}" fill="#d0d8e8" fill-opacity="0.5" stroke="#334" stroke-width="0.8"/><path d="{legs}" fill="none" stroke="#556" stroke-width="0.6"/><path class="stance" d="{stance}" stroke="#333" stroke-width="4.4" stroke-linecap="round"/><path class="swing" d="{swing}" stroke="#333" stroke-width="4.4" stroke-linecap="round"/><path d="{swing}" stroke="white" stroke-width="2.6" stroke-linecap="round"/></g>"##
    );
}

/// The width a legend of these entry texts takes, px: its symbols' column, the longest text at
/// 11 px (a generous 0.62 em a character, so that no font's text runs past the edge) and a
/// margin; at least 260.
fn legend_width(texts: impl Iterator<Item = String>) -> f64 {
    let longest = texts.map(|t| t.chars().count()).max().unwrap_or(0);
    (30.0 + 0.62 * 11.0 * longest as f64 + 16.0).max(260.0)
}

/// A legend, a column of entries: a symbol and a text each.
struct Legend<'s> {
    svg: &'s mut String,
    left: f64,
    y: f64,
}

impl<'s> Legend<'s> {
    fn new(svg: &'s mut String, left: f64, top: f64, title: &str) -> Legend<'s> {
        let _ = writeln!(
            svg,
            r#"<g class="legend"><text x="{}" y="{}" font-size="12" font-weight="bold">{}</text>"#,
            n(left),
            n(top),
            esc(title)
        );
        Legend { svg, left, y: top }
    }

    fn gap(&mut self) {
        self.y += 10.0;
    }

    /// A line sample, `width` px, dashed by `dash` (empty: solid).
    fn line(&mut self, colour: &str, width: &str, dash: &str, text: &str) {
        let dash = if dash.is_empty() {
            String::new()
        } else {
            format!(r#" stroke-dasharray="{dash}""#)
        };
        self.symbol(
            &format!(
                r#"<line x1="0" y1="-4" x2="24" y2="-4" stroke="{colour}" stroke-width="{width}"{dash}/>"#
            ),
            text,
        );
    }

    /// A symbol drawn in coordinates relative to the entry's baseline start.
    fn symbol(&mut self, symbol: &str, text: &str) {
        self.y += 20.0;
        let _ = writeln!(
            self.svg,
            r#"<g transform="translate({} {})">{symbol}</g><text x="{}" y="{}" font-size="11">{}</text>"#,
            n(self.left),
            n(self.y),
            n(self.left + 30.0),
            n(self.y),
            esc(text)
        );
    }

    fn text(&mut self, text: &str) {
        self.y += 16.0;
        let _ = writeln!(
            self.svg,
            r#"<text x="{}" y="{}" font-size="11">{}</text>"#,
            n(self.left),
            n(self.y),
            esc(text)
        );
    }

    fn end(self) {
        let _ = writeln!(self.svg, "</g>");
    }
}

/// The behaviour at each pixel column of `frame`'s x axis, as runs (first px, last px,
/// behaviour): at most one run per column, whatever the number of switches.
fn shading_runs(time: &[f64], behaviour: &[usize], frame: &Frame) -> Vec<(f64, f64, usize)> {
    let mut runs: Vec<(f64, f64, usize)> = Vec::new();
    for (t, b) in time.iter().zip(behaviour) {
        if !usable(*t) {
            continue;
        }
        let x = frame.px(*t).clamp(frame.left, frame.left + frame.width);
        match runs.last_mut() {
            Some(last) if last.2 == *b => last.1 = x,
            // A switch within the current run's first pixel: the column keeps its behaviour
            // until the next column starts.
            Some(last) if x - last.0 < 1.0 => last.1 = x,
            Some(last) => {
                last.1 = x;
                runs.push((x, x, *b));
            }
            None => runs.push((x, x, *b)),
        }
    }
    runs
}

/// The time-series plot (Fig. 18) as an SVG document: one panel per series against t, each
/// shaded by the behaviour active at the time.
pub fn series_svg(plot: &SeriesPlot<'_>) -> String {
    let len = plot
        .panels
        .iter()
        .map(|p| p.values.len())
        .fold(plot.time.len(), usize::min);
    let time = &plot.time[..len];
    let behaviour = &plot.behaviour[..plot.behaviour.len().min(len)];
    let mut tr = Range::empty();
    for t in time {
        tr.add(*t);
    }
    let tr = tr.settle((0.0, 1.0), 1e-6);
    let width = 760.0;
    let left = 80.0;
    let pw = width - left - 30.0;
    let ph = 150.0;
    let gap = 40.0;
    let used = {
        let mut u = behaviour.to_vec();
        u.sort_unstable();
        u.dedup();
        u
    };
    let legend_h = if used.is_empty() { 0.0 } else { 24.0 };
    let top0 = 40.0 + legend_h;
    let count = plot.panels.len().max(1) as f64;
    let height = top0 + count * ph + (count - 1.0) * gap + 50.0;
    let mut svg = open_svg(width, height, plot.title);
    // The behaviours' legend, in a row above the panels.
    let mut x = left;
    for b in &used {
        let name = behaviour_name(plot.behaviours, *b);
        let _ = writeln!(
            svg,
            r#"<g class="shading-legend"><rect x="{}" y="{}" width="14" height="10" fill="{}" fill-opacity="0.25"/><text x="{}" y="{}" font-size="11">{}</text></g>"#,
            n(x),
            n(top0 - 22.0),
            behaviour_colour(*b),
            n(x + 18.0),
            n(top0 - 13.0),
            esc(&name)
        );
        x += 30.0 + labels::text_box_size(&name, 11.0)[0];
    }
    for (k, panel) in plot.panels.iter().enumerate() {
        let values = &panel.values[..len];
        let mut vr = Range::empty();
        vr.add(0.0);
        for (t, v) in time.iter().zip(values.iter()) {
            if usable(*t) {
                vr.add(*v);
            }
        }
        let vr = vr.settle((0.0, 1.0), 1e-6).pad(0.05);
        let frame = Frame {
            x: tr,
            y: vr,
            left,
            top: top0 + k as f64 * (ph + gap),
            width: pw,
            height: ph,
        };
        let last = k + 1 == plot.panels.len();
        frame.axes(&mut svg, if last { "t (s)" } else { "" }, panel.label, true);
        let _ = write!(svg, r#"<g class="shading">"#);
        for (x0, x1, b) in shading_runs(time, behaviour, &frame) {
            let _ = write!(
                svg,
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}" fill-opacity="0.15"/>"#,
                n(x0),
                n(frame.top),
                n((x1 - x0).max(0.0)),
                n(ph),
                behaviour_colour(b)
            );
        }
        let _ = writeln!(svg, "</g>");
        let mut ticks = String::new();
        let mut last_column = f64::NEG_INFINITY;
        for t in plot.transitions_s.iter().filter(|t| usable(**t)) {
            let x = frame.px(*t);
            if x.floor() != last_column && x >= frame.left && x <= frame.left + frame.width {
                last_column = x.floor();
                let _ = write!(ticks, "M{} {}v6", n(x), n(frame.top));
            }
        }
        if !ticks.is_empty() {
            let _ = writeln!(
                svg,
                r##"<path class="transitions" d="{ticks}" stroke="#333" stroke-width="1"/>"##
            );
        }
        // Polylines of pixel positions, broken where a sample is unusable.
        let mut current: Vec<[f64; 2]> = Vec::new();
        let flush = |current: &mut Vec<[f64; 2]>, svg: &mut String| {
            if let [p] = current.as_slice() {
                let _ = writeln!(
                    svg,
                    r##"<circle class="series" cx="{}" cy="{}" r="2" fill="#222"/>"##,
                    n(p[0]),
                    n(p[1])
                );
            } else if current.len() > 1 {
                let reduced =
                    decimate::simplify(&decimate::columns(current), decimate::PATH_TOL_PX);
                let _ = writeln!(
                    svg,
                    r##"<polyline class="series" fill="none" stroke="#222" stroke-width="1.4" stroke-linejoin="round" points="{}"/>"##,
                    coords(&reduced)
                );
            }
            current.clear();
        };
        for (t, v) in time.iter().zip(values.iter()) {
            if usable(*t) && usable(*v) {
                current.push([frame.px(*t), frame.py(*v)]);
            } else {
                flush(&mut current, &mut svg);
            }
        }
        flush(&mut current, &mut svg);
    }
    svg.push_str("</svg>\n");
    svg
}

/// A gait's 12-slot schedule (Fig. 4) as a small SVG diagram: legs down, slots across, support
/// filled black.
pub fn gait_schedule_svg(gait: &Gait) -> String {
    const CELL: usize = 30;
    const LEFT: usize = 70;
    const TOP: usize = 40;
    let width = LEFT + SLOTS * CELL + 20;
    let height = TOP + LEGS * CELL + 40;
    let s = gait.schedule();
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
         viewBox=\"0 0 {width} {height}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{LEFT}\" y=\"20\">duty factor {:.4}: black = support, white = transfer</text>\n",
        gait.duty()
    );
    for leg in 0..LEGS {
        let y = TOP + leg * CELL;
        let _ = writeln!(
            out,
            "<text x=\"10\" y=\"{}\">leg {}</text>",
            y + CELL / 2 + 4,
            leg + 1
        );
        for (slot, row) in s.iter().enumerate() {
            let x = LEFT + slot * CELL;
            let fill = if row[leg] { "black" } else { "white" };
            let _ = writeln!(
                out,
                "<rect x=\"{x}\" y=\"{y}\" width=\"{CELL}\" height=\"{CELL}\" fill=\"{fill}\" stroke=\"gray\"/>"
            );
        }
    }
    let y = TOP + LEGS * CELL + 20;
    for slot in 0..SLOTS {
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{y}\" text-anchor=\"middle\">{}</text>",
            LEFT + slot * CELL + CELL / 2,
            slot + 1
        );
    }
    out.push_str("</svg>\n");
    out
}
