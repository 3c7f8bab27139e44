//! SVG drawings of a run, as text: the trajectory plot (the paper's Fig. 15, 22: obstacles with
//! their safety circles, start, goal, the CoG and reference-point paths coloured by behaviour,
//! transition markers, legend, metre axes at equal aspect ratio) and the time-series plot
//! (Fig. 18: v, ω and the distance to the goal against time, three stacked panels), and a
//! gait's schedule (Fig. 4).
//!
//! Hand-written SVG, no plotting crate, no I/O: each function returns the document as a
//! `String`. **Invariant:** every coordinate written is finite, whatever the input (empty,
//! single-sample, all-equal, NaN or huge values): non-finite samples, and samples beyond
//! ±10¹⁵⁰, are left out, and degenerate ranges are widened.

use crate::robot::gait::{Gait, SLOTS};
use crate::robot::geometry::LEGS;
use std::fmt::Write as _;

/// Values beyond this magnitude are not drawn (their differences could overflow).
const HUGE: f64 = 1e150;

/// A white outline behind label text, so that labels stay readable over paths.
const HALO: &str = r#"stroke="white" stroke-width="3" paint-order="stroke""#;

/// A path sampled in time with the behaviour active at each sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BehaviourPath {
    /// Positions, global frame, m.
    pub points_global: Vec<[f64; 2]>,
    /// Index into `TrajectoryPlot::behaviours`, one per sample (extra samples on either side
    /// are ignored).
    pub behaviour: Vec<usize>,
}

/// The input of `trajectory_svg`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrajectoryPlot {
    pub title: String,
    /// Behaviour names, by index; each gets one colour.
    pub behaviours: Vec<String>,
    /// The CoG path, drawn solid.
    pub cog_path: BehaviourPath,
    /// The reference point's path, drawn dashed.
    pub reference_path: BehaviourPath,
    /// Obstacle points, global frame, m.
    pub obstacles_global: Vec<[f64; 2]>,
    /// Safety distance d_O, m: the radius of the dashed circle around each obstacle (none if
    /// not positive).
    pub safety_radius: f64,
    /// Start and goal, global frame, m.
    pub start_global: [f64; 2],
    pub goal_global: [f64; 2],
    /// Transitions: where (global frame, m) and a label (e.g. "goal_attraction -> follow_cw").
    pub transitions: Vec<([f64; 2], String)>,
}

/// The input of `series_svg`: time series sampled at the same instants (the shortest slice
/// sets the length).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SeriesPlot<'a> {
    pub title: &'a str,
    /// Time, s.
    pub time: &'a [f64],
    /// Longitudinal speed of the CoG v, m/s.
    pub speed: &'a [f64],
    /// Angular velocity ω, rad/s.
    pub angular_velocity: &'a [f64],
    /// Distance from the reference point to the goal |e_GA|, m.
    pub goal_distance: &'a [f64],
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

/// Tick positions at 1, 2 or 5 × 10ᵏ, about `target` of them, and the decimals to print.
fn ticks(range: Range, target: f64) -> (Vec<f64>, usize) {
    let width = range.width();
    if !(width > 0.0 && width.is_finite()) {
        return (vec![range.lo], 2);
    }
    let raw = width / target.max(1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    if !(step > 0.0 && step.is_finite()) {
        return (vec![range.lo], 2);
    }
    let decimals = (-step.log10().floor()).clamp(0.0, 12.0) as usize;
    let first = (range.lo / step).ceil();
    let mut out = Vec::new();
    for k in 0..200 {
        let t = (first + k as f64) * step;
        if t > range.hi + step * 1e-9 {
            break;
        }
        out.push(t);
    }
    (out, decimals)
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

    fn point(&self, p: [f64; 2]) -> String {
        format!("{},{}", n(self.px(p[0])), n(self.py(p[1])))
    }

    /// The frame, ticks with grid lines, tick labels and axis labels.
    fn axes(&self, svg: &mut String, x_label: &str, y_label: &str, x_ticks: bool) {
        let _ = writeln!(
            svg,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="white" stroke="#333" stroke-width="1"/>"##,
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
                    r#"<text x="{}" y="{}" font-size="11" text-anchor="middle">{}</text>"#,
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
                r##"<line x1="{l}" y1="{y}" x2="{r}" y2="{y}" stroke="#ddd" stroke-width="0.5"/><line x1="{l5}" y1="{y}" x2="{l}" y2="{y}" stroke="#333"/><text x="{lt}" y="{yt}" font-size="11" text-anchor="end">{label}</text>"##,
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

/// Groups a path's samples into runs of one behaviour; each run also holds the first sample of
/// the next run, so that the drawn path has no gaps. Unusable samples are left out.
fn behaviour_runs(path: &BehaviourPath) -> Vec<(usize, Vec<[f64; 2]>)> {
    let mut runs: Vec<(usize, Vec<[f64; 2]>)> = Vec::new();
    for (p, b) in path.points_global.iter().zip(&path.behaviour) {
        if !usable2(*p) {
            continue;
        }
        match runs.last_mut() {
            Some((last, points)) if *last == *b => points.push(*p),
            Some((_, points)) => {
                points.push(*p);
                runs.push((*b, vec![*p]));
            }
            None => runs.push((*b, vec![*p])),
        }
    }
    runs
}

fn draw_path(svg: &mut String, frame: &Frame, path: &BehaviourPath, class: &str, dashed: bool) {
    let (width, dash) = if dashed {
        ("1.3", r#" stroke-dasharray="5 3""#)
    } else {
        ("2.2", "")
    };
    for (b, points) in behaviour_runs(path) {
        let colour = behaviour_colour(b);
        if points.len() == 1 {
            let _ = writeln!(
                svg,
                r#"<circle class="{class}" data-behaviour="{b}" cx="{}" cy="{}" r="2.5" fill="{colour}" stroke="{colour}"/>"#,
                n(frame.px(points[0][0])),
                n(frame.py(points[0][1]))
            );
            continue;
        }
        let coords: Vec<String> = points.iter().map(|p| frame.point(*p)).collect();
        let _ = writeln!(
            svg,
            r#"<polyline class="{class}" data-behaviour="{b}" fill="none" stroke="{colour}" stroke-width="{width}"{dash} stroke-linejoin="round" points="{}"/>"#,
            coords.join(" ")
        );
    }
}

/// The trajectory plot (Fig. 15, 22) as an SVG document.
pub fn trajectory_svg(plot: &TrajectoryPlot) -> String {
    let d_o = if plot.safety_radius.is_finite() && plot.safety_radius > 0.0 {
        plot.safety_radius.min(HUGE)
    } else {
        0.0
    };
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
    {
        add(*p, 0.0);
    }
    add(plot.start_global, 0.0);
    add(plot.goal_global, 0.0);
    let xr = xr.settle((-1.0, 1.0), 0.2).pad(0.06);
    let yr = yr.settle((-1.0, 1.0), 0.2).pad(0.06);

    // Equal aspect ratio: the plot area takes the data's aspect (kept within 1:2 .. 2:1) and
    // the shorter data range is widened to match it exactly.
    let aspect = (yr.width() / xr.width()).clamp(0.5, 2.0);
    let base = 600.0;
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
    let frame = Frame {
        x: widen(xr, pw),
        y: widen(yr, ph),
        left: 70.0,
        top: 40.0,
        width: pw,
        height: ph,
    };
    // Room on the right for labels that run past the plot area, then the legend.
    let legend_left = frame.left + pw + 140.0;
    let total_w = legend_left + 230.0;
    let used: Vec<usize> = {
        let mut u: Vec<usize> = plot
            .cog_path
            .behaviour
            .iter()
            .chain(&plot.reference_path.behaviour)
            .copied()
            .collect();
        u.sort_unstable();
        u.dedup();
        u
    };
    // Every behaviour, and the sliding modes (`a|b`) the paths show.
    let mut legend_entries: Vec<(usize, String)> = plot
        .behaviours
        .iter()
        .enumerate()
        .filter(|(i, s)| !s.contains('|') || used.contains(i))
        .map(|(i, s)| (i, s.clone()))
        .collect();
    for &b in &used {
        if b >= plot.behaviours.len() {
            legend_entries.push((b, format!("behaviour {b}")));
        }
    }
    let legend_h = 30.0 + 20.0 * (legend_entries.len() as f64 + 7.0);
    let total_h = (frame.top + ph + 55.0).max(frame.top + legend_h);

    let mut svg = open_svg(total_w, total_h, &plot.title);
    frame.axes(&mut svg, "x (m)", "y (m)", true);
    let _ = writeln!(
        svg,
        r#"<clipPath id="area"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath><g clip-path="url(#area)">"#,
        n(frame.left),
        n(frame.top),
        n(pw),
        n(ph)
    );
    let scale = pw / frame.x.width();
    let _ = writeln!(svg, r#"<g class="obstacles">"#);
    for p in plot.obstacles_global.iter().filter(|p| usable2(**p)) {
        let (cx, cy) = (n(frame.px(p[0])), n(frame.py(p[1])));
        if d_o > 0.0 {
            let _ = writeln!(
                svg,
                r##"<circle cx="{cx}" cy="{cy}" r="{}" fill="none" stroke="#aaa" stroke-width="0.7" stroke-dasharray="3 3"/>"##,
                n(d_o * scale)
            );
        }
        let _ = writeln!(
            svg,
            r##"<circle cx="{cx}" cy="{cy}" r="3" fill="#b22222"/>"##
        );
    }
    let _ = writeln!(svg, "</g>");
    draw_path(&mut svg, &frame, &plot.reference_path, "reference", true);
    draw_path(&mut svg, &frame, &plot.cog_path, "cog", false);
    let mut labels = String::new();
    for (p, label) in plot.transitions.iter().filter(|(p, _)| usable2(*p)) {
        let (x, y) = (frame.px(p[0]), frame.py(p[1]));
        let _ = writeln!(
            svg,
            r##"<circle class="transition" cx="{}" cy="{}" r="4" fill="white" stroke="black" stroke-width="1.5"/>"##,
            n(x),
            n(y)
        );
        let _ = writeln!(
            labels,
            r#"<text x="{}" y="{}" font-size="10" {HALO}>{}</text>"#,
            n(x + 6.0),
            n(y - 6.0),
            esc(label)
        );
    }
    if usable2(plot.start_global) {
        let (x, y) = (
            frame.px(plot.start_global[0]),
            frame.py(plot.start_global[1]),
        );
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
        let _ = writeln!(
            labels,
            r#"<text x="{}" y="{}" font-size="11" {HALO}>start</text>"#,
            n(x + 9.0),
            n(y + 14.0)
        );
    }
    if usable2(plot.goal_global) {
        let (x, y) = (frame.px(plot.goal_global[0]), frame.py(plot.goal_global[1]));
        let _ = writeln!(
            svg,
            r##"<rect class="goal" x="{}" y="{}" width="10" height="10" fill="#2e8b57" stroke="black"/>"##,
            n(x - 5.0),
            n(y - 5.0)
        );
        let _ = writeln!(
            labels,
            r#"<text x="{}" y="{}" font-size="11" {HALO}>goal</text>"#,
            n(x + 9.0),
            n(y - 7.0)
        );
    }
    let _ = writeln!(svg, "</g>");
    // Labels go over everything and are not clipped to the plot area.
    svg.push_str(&labels);

    // Legend.
    let mut y = frame.top + 14.0;
    let _ = writeln!(
        svg,
        r#"<g class="legend"><text x="{}" y="{}" font-size="12" font-weight="bold">behaviours</text>"#,
        n(legend_left),
        n(y)
    );
    for (b, name) in &legend_entries {
        y += 20.0;
        let _ = writeln!(
            svg,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="3"/><text x="{}" y="{}" font-size="11">{}</text>"#,
            n(legend_left),
            n(y - 4.0),
            n(legend_left + 24.0),
            n(y - 4.0),
            behaviour_colour(*b),
            n(legend_left + 30.0),
            n(y),
            esc(name)
        );
    }
    y += 30.0;
    let _ = writeln!(
        svg,
        r##"<line x1="{l}" y1="{a}" x2="{l2}" y2="{a}" stroke="#555" stroke-width="2.2"/><text x="{t}" y="{b}" font-size="11">CoG path</text>"##,
        l = n(legend_left),
        l2 = n(legend_left + 24.0),
        a = n(y - 4.0),
        t = n(legend_left + 30.0),
        b = n(y)
    );
    y += 20.0;
    let _ = writeln!(
        svg,
        r##"<line x1="{l}" y1="{a}" x2="{l2}" y2="{a}" stroke="#555" stroke-width="1.3" stroke-dasharray="5 3"/><text x="{t}" y="{b}" font-size="11">reference point path</text>"##,
        l = n(legend_left),
        l2 = n(legend_left + 24.0),
        a = n(y - 4.0),
        t = n(legend_left + 30.0),
        b = n(y)
    );
    y += 20.0;
    let _ = writeln!(
        svg,
        r##"<circle cx="{c}" cy="{a}" r="3" fill="#b22222"/><circle cx="{c}" cy="{a}" r="8" fill="none" stroke="#999" stroke-dasharray="3 3"/><text x="{t}" y="{b}" font-size="11">obstacle, safety distance {d}</text>"##,
        c = n(legend_left + 12.0),
        a = n(y - 4.0),
        t = n(legend_left + 30.0),
        b = n(y),
        d = esc(&format!("{d_o} m"))
    );
    y += 20.0;
    let _ = writeln!(
        svg,
        r##"<circle cx="{c}" cy="{a}" r="4" fill="white" stroke="black" stroke-width="1.5"/><text x="{t}" y="{b}" font-size="11">transition</text>"##,
        c = n(legend_left + 12.0),
        a = n(y - 4.0),
        t = n(legend_left + 30.0),
        b = n(y)
    );
    let _ = writeln!(svg, "</g>");
    svg.push_str("</svg>\n");
    svg
}

/// The time-series plot (Fig. 18) as an SVG document: v, ω and |e_GA| against t.
pub fn series_svg(plot: &SeriesPlot<'_>) -> String {
    let len = plot
        .time
        .len()
        .min(plot.speed.len())
        .min(plot.angular_velocity.len())
        .min(plot.goal_distance.len());
    let time = &plot.time[..len];
    let mut tr = Range::empty();
    for t in time {
        tr.add(*t);
    }
    let tr = tr.settle((0.0, 1.0), 1e-6);
    let width = 760.0;
    let left = 80.0;
    let pw = width - left - 30.0;
    let ph = 170.0;
    let gap = 45.0;
    let top0 = 40.0;
    let panels: [(&[f64], &str, usize); 3] = [
        (&plot.speed[..len], "v (m/s)", 0),
        (&plot.angular_velocity[..len], "ω (rad/s)", 1),
        (&plot.goal_distance[..len], "distance to goal (m)", 2),
    ];
    let height = top0 + 3.0 * ph + 2.0 * gap + 50.0;
    let mut svg = open_svg(width, height, plot.title);
    for (k, (values, label, colour)) in panels.iter().enumerate() {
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
        let last = k == panels.len() - 1;
        frame.axes(&mut svg, if last { "t (s)" } else { "" }, label, true);
        let colour = behaviour_colour(*colour);
        // Polylines of pixel positions, broken where a sample is unusable.
        let mut current: Vec<[f64; 2]> = Vec::new();
        let flush = |current: &mut Vec<[f64; 2]>, svg: &mut String| {
            if let [p] = current.as_slice() {
                let _ = writeln!(
                    svg,
                    r#"<circle class="series" cx="{}" cy="{}" r="2" fill="{colour}"/>"#,
                    n(p[0]),
                    n(p[1])
                );
            } else if current.len() > 1 {
                let coords: Vec<String> = current
                    .iter()
                    .map(|p| format!("{},{}", n(p[0]), n(p[1])))
                    .collect();
                let _ = writeln!(
                    svg,
                    r#"<polyline class="series" fill="none" stroke="{colour}" stroke-width="1.6" points="{}"/>"#,
                    coords.join(" ")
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
