//! A study's drawings: the comparison per automaton (success rate and path ratio side by
//! side), a parameter sweep, and a grid of small trajectory plots (the worst runs).

use super::TrajectoryPlot;
use super::{behaviour_colour, esc, n, open_svg, trajectory_svg, usable, usable2, Frame, Range};
use std::fmt::Write as _;

/// One group of a study's comparison: an automaton's success rate (0–1) and its path ratios'
/// median and 90th percentile (none without an arrived run).
#[derive(Debug, Clone, PartialEq)]
pub struct ComparisonBar {
    pub name: String,
    pub success_rate: f64,
    pub ratio_median: Option<f64>,
    pub ratio_p90: Option<f64>,
}

/// The panel frame of a study plot at column `col` (0 or 1) of a two-panel row.
fn panel(col: usize, x: Range, y: Range) -> Frame {
    Frame {
        x,
        y,
        left: 80.0 + col as f64 * 420.0,
        top: 50.0,
        width: 320.0,
        height: 260.0,
    }
}

/// A study's comparison as SVG: the success rate per automaton (bars, left) and the path ratio
/// (median bar, 90th percentile whisker, right), side by side.
pub fn comparison_svg(title: &str, bars: &[ComparisonBar]) -> String {
    // Room below the panels for the automata's names, slanted so that long ones do not collide.
    let mut svg = open_svg(840.0, 450.0, title);
    let k = bars.len().max(1) as f64;
    let xr = Range { lo: 0.0, hi: k };
    let mut rr = Range::empty();
    rr.add(1.0);
    for b in bars {
        for v in [b.ratio_median, b.ratio_p90].into_iter().flatten() {
            rr.add(v);
        }
    }
    let rr = Range {
        lo: 0.0,
        hi: rr.settle((0.0, 2.0), 0.5).hi * 1.1,
    };
    let left = panel(0, xr, Range { lo: 0.0, hi: 1.0 });
    let right = panel(1, xr, rr);
    left.axes(&mut svg, "", "success rate", false);
    right.axes(&mut svg, "", "path length / optimal", false);
    for (i, b) in bars.iter().enumerate() {
        let colour = behaviour_colour(i);
        let (x0, x1) = (i as f64 + 0.15, i as f64 + 0.85);
        let rect = |f: &Frame, v: f64| {
            let v = if usable(v) { v } else { 0.0 };
            format!(
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{colour}"/>"#,
                n(f.px(x0)),
                n(f.py(v.max(0.0))),
                n(f.px(x1) - f.px(x0)),
                n(f.py(0.0) - f.py(v.max(0.0)))
            )
        };
        let _ = writeln!(svg, "{}", rect(&left, b.success_rate.clamp(0.0, 1.0)));
        if let Some(m) = b.ratio_median {
            let _ = writeln!(svg, "{}", rect(&right, m));
        }
        if let Some(p) = b.ratio_p90.filter(|p| usable(*p)) {
            let xc = right.px(i as f64 + 0.5);
            let _ = writeln!(
                svg,
                r##"<line x1="{x}" y1="{a}" x2="{x}" y2="{b}" stroke="#333" stroke-width="1.5"/><line x1="{l}" y1="{b}" x2="{r}" y2="{b}" stroke="#333" stroke-width="1.5"/>"##,
                x = n(xc),
                a = n(right.py(b.ratio_median.unwrap_or(p))),
                b = n(right.py(p)),
                l = n(xc - 8.0),
                r = n(xc + 8.0)
            );
        }
        for f in [&left, &right] {
            let (x, y) = (n(f.px(i as f64 + 0.5)), n(f.top + f.height + 14.0));
            let _ = writeln!(
                svg,
                r#"<text x="{x}" y="{y}" font-size="11" text-anchor="end" transform="rotate(-35 {x} {y})">{}</text>"#,
                esc(&b.name)
            );
        }
    }
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="440" font-size="11" text-anchor="middle">bars: median of the arrived runs; whiskers: 90th percentile</text>"#,
        n(right.left + right.width / 2.0)
    );
    svg.push_str("</svg>\n");
    svg
}

/// One automaton's points of a parameter sweep: (parameter value, success rate 0–1, median
/// path ratio of its arrived runs).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSeries {
    pub name: String,
    pub points: Vec<(f64, f64, Option<f64>)>,
}

/// Success rate (left) and median path ratio (right) against a swept parameter, a line per
/// automaton.
pub fn sweep_svg(title: &str, parameter: &str, series: &[SweepSeries]) -> String {
    let mut svg = open_svg(1000.0, 380.0, title);
    let mut xr = Range::empty();
    let mut rr = Range::empty();
    rr.add(1.0);
    for s in series {
        for (x, _, r) in &s.points {
            xr.add(*x);
            if let Some(r) = r {
                rr.add(*r);
            }
        }
    }
    let xr = xr.settle((0.0, 1.0), 1e-6).pad(0.05);
    let rr = rr.settle((0.0, 2.0), 0.5).pad(0.1);
    let left = panel(0, xr, Range { lo: 0.0, hi: 1.05 });
    let right = panel(1, xr, rr);
    left.axes(&mut svg, parameter, "success rate", true);
    right.axes(&mut svg, parameter, "median path length / optimal", true);
    for (i, s) in series.iter().enumerate() {
        let colour = behaviour_colour(i);
        let mut pts = s.points.clone();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (f, values) in [
            (
                &left,
                pts.iter().map(|p| Some([p.0, p.1])).collect::<Vec<_>>(),
            ),
            (&right, pts.iter().map(|p| p.2.map(|r| [p.0, r])).collect()),
        ] {
            let line: Vec<String> = values
                .iter()
                .flatten()
                .filter(|p| usable2(**p))
                .map(|p| format!("{},{}", n(f.px(p[0])), n(f.py(p[1]))))
                .collect();
            let _ = writeln!(
                svg,
                r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="1.5"/>"#,
                line.join(" ")
            );
            for p in &line {
                let (x, y) = p.split_once(',').unwrap_or(("0", "0"));
                let _ = writeln!(svg, r#"<circle cx="{x}" cy="{y}" r="3" fill="{colour}"/>"#);
            }
        }
        // The key, in the 160 px the drawing keeps right of the panels.
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" font-size="11" fill="{colour}">{}</text>"#,
            n(right.left + right.width + 10.0),
            n(right.top + 14.0 + 16.0 * i as f64),
            esc(&s.name)
        );
    }
    svg.push_str("</svg>\n");
    svg
}

/// Trajectory plots side by side, `columns` to a row, each drawn small (`trajectory_svg`).
pub fn trajectory_grid_svg(title: &str, plots: &[TrajectoryPlot], columns: usize) -> String {
    let columns = columns.max(1);
    let rows = plots.len().div_ceil(columns).max(1);
    let (cell_w, cell_h) = (320.0, 300.0);
    let mut svg = open_svg(cell_w * columns as f64, 40.0 + cell_h * rows as f64, title);
    for (i, p) in plots.iter().enumerate() {
        let inner = trajectory_svg(p);
        // The drawing's own `<svg ...>` tag keeps its viewBox and is placed in its cell.
        let Some(at) = inner.find("viewBox=") else {
            continue;
        };
        let (x, y) = (
            (i % columns) as f64 * cell_w,
            40.0 + (i / columns) as f64 * cell_h,
        );
        let _ = write!(
            svg,
            r#"<svg x="{}" y="{}" width="{}" height="{}" "#,
            n(x),
            n(y),
            n(cell_w),
            n(cell_h)
        );
        svg.push_str(&inner[at..]);
    }
    svg.push_str("</svg>\n");
    svg
}
