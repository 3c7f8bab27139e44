//! The replay page of a robot run: one self-contained HTML file (no network, no other file) that
//! shows the world on axes with round ticks and a scale bar (zoom and pan), the whole path faded
//! and the path so far over it, coloured by behaviour, the hexapod from above (body, legs, stance
//! and swing feet, the support polygon and the stability margin) and the sensor's range and
//! nearest point at the time a slider (or a key) picks, with play/pause and speed, the
//! automaton's graph with its guards on the edges, the current behaviour and the edge that fired
//! last highlighted, v/ω against time with a cursor, and the recorded names (`--record`) under
//! them.
//!
//! The page's data is bounded whatever the run's length: at most `MAX_FRAMES` frames (the
//! observer that gathers them, `sim::stats::ReplayTracks`, keeps one per stride and one after
//! each transition), the path simplified to a fraction of the view, and a dense world drawn as
//! runs of cells (`decimate`). No I/O: `replay_html` returns the text.
//!
//! The page reports how it stands in `#status` (and the title): `ok` once drawn, `error: …`
//! on a script error or a `console.error`. Opened as `FILE.html#selftest`, it moves its own
//! slider through the run (the events a user's drag sends), presses its keys and turns the
//! wheel, checks that the time, the behaviour, the graph, the fired edge and the view follow and
//! that the axes' ticks and the scale bar are round, plays and pauses, and writes `selftest ok`
//! or what failed; `FILE.html#at=T` shows the frame at T s and writes what it shows, as JSON,
//! into `#readout`: the browser test reads both.

use super::decimate;
use super::{behaviour_colour, BehaviourPath};
use serde::Serialize;

/// The most frames a page holds (besides the frames after transitions, at most as many again).
pub const MAX_FRAMES: usize = 3_000;
/// The most points of the drawn path.
const PATH_POINTS: usize = 20_000;
/// More obstacles than this are drawn as runs of cells.
const EXACT_OBSTACLES: usize = 4_000;
/// Cells across the world's view for dense obstacles.
const OBSTACLE_CELLS: f64 = 700.0;

/// The robot at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReplayFrame {
    pub t_s: f64,
    /// The mode, by index into [`ReplayPage::modes`]: a behaviour, or a sliding mode `a|b`.
    pub mode: usize,
    /// The CoG, global frame, m, and the heading θ, rad (from +Y, counter-clockwise).
    pub pose: [f64; 3],
    /// The reference point X̃, global frame, m.
    pub reference_global: [f64; 2],
    /// The feet, global frame, m, and whether each is in support.
    pub feet_global: [[f64; 2]; 6],
    pub contacts: [bool; 6],
    /// The static stability margin, m.
    pub margin_m: f64,
    pub v_mps: f64,
    pub omega_radps: f64,
    /// The sensor's nearest point (noise included; `None` before it saw one), global frame, m,
    /// and whether it is in range of the CoG now (else it is the last one seen).
    pub nearest_global: Option<[f64; 2]>,
    pub nearest_in_range: bool,
    /// The last transition before this frame: its edge, by index of `Model::edges`, and the
    /// behaviours it went from and to, by index.
    pub edge: Option<[usize; 3]>,
}

/// Everything the page shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplayPage {
    pub title: String,
    /// The graph's nodes.
    pub behaviours: Vec<String>,
    /// The modes that the path and the frames name, by index (`exec::modes`): the behaviours,
    /// then the sliding modes `a|b` of the run; and the behaviours (graph nodes) each is. Empty:
    /// the behaviours only.
    pub modes: Vec<String>,
    pub mode_behaviours: Vec<Vec<usize>>,
    pub initial: usize,
    /// The graph's edges (behaviour to behaviour; an `any` edge once from each other behaviour).
    pub edges: Vec<(usize, usize)>,
    pub obstacles_global: Vec<[f64; 2]>,
    /// The safety distance, m (none if not positive), and its source.
    pub safety_radius_m: f64,
    pub safety_label: String,
    pub start_global: [f64; 2],
    pub goal_global: [f64; 2],
    /// The hips in the body frame (x right, y forward), m, by leg.
    pub hips_body: Vec<[f64; 2]>,
    /// The CoG's path at every row, by mode.
    pub path: BehaviourPath,
    pub frames: Vec<ReplayFrame>,
    /// The guards of each of `edges` (named guards by name, others as text), `, `-joined.
    pub edge_guards: Vec<String>,
    /// Each edge of the file, `a -> b when GUARD`, by index of `Model::edges`.
    pub edge_texts: Vec<String>,
    /// The sensor's range around the CoG, m.
    pub sensor_range_m: f64,
    /// The recorded columns (`hexa run --record`), and their values at each frame, frame after
    /// frame (`signal_names.len()` each; NaN where one has no finite value).
    pub signal_names: Vec<String>,
    pub signals: Vec<f64>,
}

#[derive(Serialize)]
struct Data<'a> {
    title: &'a str,
    behaviours: &'a [String],
    /// The modes' names, and the behaviours each is (the graph's nodes it lights).
    modes: &'a [String],
    mode_nodes: Vec<Vec<usize>>,
    /// By mode.
    colours: Vec<String>,
    initial: usize,
    edges: &'a [(usize, usize)],
    /// Obstacles: exact points `[x, y, 0]`, or runs `[x, y, length]` along x, m.
    obstacles: Vec<[f64; 3]>,
    /// The radius of an obstacle's dot, m (half a cell for runs).
    dot_m: f64,
    safety_m: f64,
    safety_label: &'a str,
    start: [f64; 2],
    goal: [f64; 2],
    hips: Vec<[f64; 2]>,
    /// The path: runs of one mode, `[mode, x0, y0, x1, y1, ...]`.
    path: Vec<Vec<f64>>,
    /// Frames as flat rows: t, mode, x, y, θ, rx, ry, 12 foot coordinates, contact bits,
    /// margin, v, ω, the sensor's nearest point (x, y, and 1 in range, 0 the last seen, −1 none),
    /// the last transition's edge of the file and edge of the page (−1 none), then the recorded
    /// columns (null for no value).
    frames: Vec<Vec<Option<f64>>>,
    view: [f64; 4],
    /// Where the graph's nodes, edges and guards are drawn.
    graph: Graph,
    /// The graph's edges' guards, and each edge of the file as text.
    edge_guards: &'a [String],
    edge_texts: &'a [String],
    sensor_m: f64,
    signal_names: &'a [String],
}

/// The graph's box on the page, px.
const GRAPH_W: f64 = 420.0;
const GRAPH_H: f64 = 320.0;
/// A node's radius, and the font sizes of its name and of a guard, px.
const NODE_R: f64 = 26.0;
const NODE_PX: f64 = 11.0;
const GUARD_PX: f64 = 8.0;
/// The longest guard text drawn on an edge, in characters; a longer one is cut with `…` (the
/// whole text is its tooltip, and the key's when it goes there).
const GUARD_CHARS: usize = 22;

/// The automaton's graph as the page draws it, px in its box: the behaviours on a circle, each
/// edge a curve (a loop for a self edge), and each edge's guard placed by `labels::place` clear
/// of the nodes, their names and the other guards; a guard with no room is a number on its
/// edge and its text goes to the key under the graph.
#[derive(Debug, Serialize)]
struct Graph {
    nodes: Vec<[f64; 2]>,
    node_r: f64,
    /// Where each node's name is drawn (its baseline's middle), and the guards' font size, px.
    names: Vec<[f64; 2]>,
    guard_px: f64,
    edges: Vec<GraphEdge>,
    /// The guards shown as numbers: the number and the guard.
    key: Vec<(usize, String)>,
}

#[derive(Debug, Serialize)]
struct GraphEdge {
    /// The SVG path.
    path: String,
    /// The guard's box (x, y, width, height) and what it shows: the guard, or its number.
    label: [f64; 4],
    shown: String,
    /// The point on the edge a label set off from it points at.
    leader: Option<[f64; 2]>,
}

fn graph_layout(page: &ReplayPage) -> Graph {
    use super::labels::{self, Label, LabelBox};
    let n = page.behaviours.len();
    // An ellipse as wide as the box allows, its middle a little low: room for a self edge's
    // loop above the top node and for the names under the nodes.
    let (cx, cy) = (GRAPH_W / 2.0, GRAPH_H / 2.0 + 10.0);
    let (rx, ry) = if n > 1 { (155.0, 100.0) } else { (0.0, 0.0) };
    let nodes: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = -std::f64::consts::FRAC_PI_2
                + 2.0 * std::f64::consts::PI * i as f64 / n.max(1) as f64;
            [round(cx + rx * a.cos(), 2), round(cy + ry * a.sin(), 2)]
        })
        .collect();
    // The nodes and their names (drawn centred under each) are what no guard may cover.
    let mut markers: Vec<LabelBox> = Vec::new();
    let mut names = Vec::with_capacity(n);
    for (i, name) in page.behaviours.iter().enumerate() {
        let [x, y] = nodes[i];
        markers.push(LabelBox::around([x, y], NODE_R));
        let shown = if i == page.initial {
            format!("{name} (initial)")
        } else {
            name.clone()
        };
        let [w, h] = labels::text_box_size(&shown, NODE_PX);
        let baseline = y + NODE_R + 13.0;
        // Centred under the node, moved in where that would cross the box's side.
        let x = x.clamp(w / 2.0 + 2.0, (GRAPH_W - w / 2.0 - 2.0).max(w / 2.0 + 2.0));
        names.push([round(x, 2), baseline]);
        markers.push(LabelBox {
            x: x - w / 2.0,
            y: baseline - 0.95 * NODE_PX,
            w,
            h,
        });
    }
    let mut paths = Vec::with_capacity(page.edges.len());
    let mut wanted = Vec::with_capacity(page.edges.len());
    for (k, &(a, b)) in page.edges.iter().enumerate() {
        let at = |i: usize| nodes.get(i).copied().unwrap_or([cx, cy]);
        let ([x0, y0], [x1, y1]) = (at(a), at(b));
        let (path, anchor) = if a == b {
            let top = y0 - NODE_R;
            (
                format!(
                    "M{} {} C{} {} {} {} {} {}",
                    x0 - 10.0,
                    top + 2.0,
                    x0 - 30.0,
                    top - 40.0,
                    x0 + 30.0,
                    top - 40.0,
                    x0 + 10.0,
                    top + 2.0
                ),
                [x0, top - 30.0],
            )
        } else {
            let len = (x1 - x0).hypot(y1 - y0).max(1e-9);
            let (ux, uy) = ((x1 - x0) / len, (y1 - y0) / len);
            // Each direction bends to its own side, so that a -> b and b -> a do not overlap.
            let (mx, my) = ((x0 + x1) / 2.0 - uy * 18.0, (y0 + y1) / 2.0 + ux * 18.0);
            (
                format!(
                    "M{} {} Q{} {} {} {}",
                    round(x0 + ux * NODE_R, 2),
                    round(y0 + uy * NODE_R, 2),
                    round(mx, 2),
                    round(my, 2),
                    round(x1 - ux * NODE_R, 2),
                    round(y1 - uy * NODE_R, 2)
                ),
                // The curve's middle.
                [(x0 + x1) / 4.0 + mx / 2.0, (y0 + y1) / 4.0 + my / 2.0],
            )
        };
        let full = page.edge_guards.get(k).map_or("", String::as_str);
        let text = if full.chars().count() > GUARD_CHARS {
            let cut: String = full.chars().take(GUARD_CHARS - 1).collect();
            format!("{cut}…")
        } else {
            full.to_string()
        };
        paths.push(path);
        wanted.push(Label {
            anchor,
            text,
            size: GUARD_PX,
        });
    }
    let area = LabelBox {
        x: 2.0,
        y: 2.0,
        w: GRAPH_W - 4.0,
        h: GRAPH_H - 4.0,
    };
    let placed = labels::place(&wanted, &area, &markers);
    let mut key = Vec::new();
    let edges = (paths.into_iter().zip(placed).enumerate())
        .map(|(k, (path, p))| {
            if let Some(number) = p.key {
                key.push((number, page.edge_guards.get(k).cloned().unwrap_or_default()));
            }
            let b = p.bbox;
            GraphEdge {
                path,
                label: [round(b.x, 2), round(b.y, 2), round(b.w, 2), round(b.h, 2)],
                shown: p.shown,
                leader: p.leader.map(|a| [round(a[0], 2), round(a[1], 2)]),
            }
        })
        .collect();
    Graph {
        nodes,
        node_r: NODE_R,
        names,
        guard_px: GUARD_PX,
        edges,
        key,
    }
}

/// A number rounded to `digits` decimals, for the page's JSON.
fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    let r = (x * f).round() / f;
    if r.is_finite() {
        r
    } else {
        0.0
    }
}

fn finite2(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite() && p[0].abs() < 1e12 && p[1].abs() < 1e12
}

/// The replay page as HTML text.
pub fn replay_html(page: &ReplayPage) -> String {
    // The view: everything the run passes and the obstacles near it.
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    let add = |lo: &mut [f64; 2], hi: &mut [f64; 2], p: [f64; 2], r: f64| {
        if finite2(p) {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k] - r);
                hi[k] = hi[k].max(p[k] + r);
            }
        }
    };
    for p in page
        .path
        .points_global
        .iter()
        .chain([&page.start_global, &page.goal_global])
    {
        add(&mut lo, &mut hi, *p, 0.3);
    }
    for f in &page.frames {
        for p in &f.feet_global {
            add(&mut lo, &mut hi, *p, 0.05);
        }
    }
    if !lo[0].is_finite() {
        lo = [-1.0, -1.0];
        hi = [1.0, 1.0];
    }
    for p in &page.obstacles_global {
        add(&mut lo, &mut hi, *p, 0.0);
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-6);
    let cell = extent / OBSTACLE_CELLS;
    let (obstacles, dot_m) = if page.obstacles_global.len() <= EXACT_OBSTACLES {
        let points = page.obstacles_global.iter().filter(|p| finite2(**p));
        (
            points
                .map(|p| [round(p[0], 5), round(p[1], 5), 0.0])
                .collect(),
            (extent / 300.0).min(0.02),
        )
    } else {
        // Cells in a grid whose y grows with the row index, as the world's y does.
        let size = [hi[0] - lo[0], hi[1] - lo[1]];
        let points = page
            .obstacles_global
            .iter()
            .filter(|p| finite2(**p))
            .map(|p| [(p[0] - lo[0]) / cell, (p[1] - lo[1]) / cell]);
        let runs = decimate::cell_runs(points, [size[0] / cell, size[1] / cell], 1.0);
        (
            runs.iter()
                .map(|r| {
                    [
                        round(lo[0] + r[0] * cell, 5),
                        round(lo[1] + r[1] * cell, 5),
                        round(r[2] * cell, 5),
                    ]
                })
                .collect(),
            cell,
        )
    };
    // The path, simplified in metres until it fits its budget.
    let path = super::budget_runs(&page.path, |p| p, extent / 4000.0, extent, PATH_POINTS)
        .into_iter()
        .map(|(b, pts)| {
            let mut row = vec![b as f64];
            for p in pts {
                row.push(round(p[0], 5));
                row.push(round(p[1], 5));
            }
            row
        })
        .collect();
    let frames = page
        .frames
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let mut row = vec![
                round(f.t_s, 4),
                f.mode as f64,
                round(f.pose[0], 5),
                round(f.pose[1], 5),
                round(f.pose[2], 4),
                round(f.reference_global[0], 5),
                round(f.reference_global[1], 5),
            ];
            for p in &f.feet_global {
                row.push(round(p[0], 5));
                row.push(round(p[1], 5));
            }
            let bits = f
                .contacts
                .iter()
                .enumerate()
                .fold(0u32, |acc, (i, c)| acc | (u32::from(*c) << i));
            row.push(f64::from(bits));
            row.push(round(f.margin_m, 5));
            row.push(round(f.v_mps, 5));
            row.push(round(f.omega_radps, 5));
            match f.nearest_global.filter(|p| finite2(*p)) {
                Some(p) => row.extend([
                    round(p[0], 5),
                    round(p[1], 5),
                    f64::from(u8::from(f.nearest_in_range)),
                ]),
                None => row.extend([0.0, 0.0, -1.0]),
            }
            // The file's edge, and the page's edge that draws it.
            let on_page = |[_, a, b]: [usize; 3]| page.edges.iter().position(|&e| e == (a, b));
            row.push(f.edge.map_or(-1.0, |e| e[0] as f64));
            row.push(f.edge.and_then(on_page).map_or(-1.0, |k| k as f64));
            let mut row: Vec<Option<f64>> = row.into_iter().map(Some).collect();
            let w = page.signal_names.len();
            if let Some(values) = page.signals.get(i * w..(i + 1) * w) {
                // Full precision: the page's readout is compared with the trace.
                row.extend(values.iter().map(|x| x.is_finite().then_some(*x)));
            }
            row
        })
        .collect();

    let (modes, mode_nodes) = if page.modes.is_empty() {
        (
            &page.behaviours,
            (0..page.behaviours.len()).map(|b| vec![b]).collect(),
        )
    } else {
        (&page.modes, page.mode_behaviours.clone())
    };
    let data = Data {
        title: &page.title,
        behaviours: &page.behaviours,
        modes,
        mode_nodes,
        colours: (0..modes.len()).map(behaviour_colour).collect(),
        initial: page.initial,
        edges: &page.edges,
        obstacles,
        dot_m,
        safety_m: if page.safety_radius_m.is_finite() && page.safety_radius_m > 0.0 {
            page.safety_radius_m
        } else {
            0.0
        },
        safety_label: &page.safety_label,
        start: page.start_global,
        goal: page.goal_global,
        hips: page
            .hips_body
            .iter()
            .map(|p| [round(p[0], 5), round(p[1], 5)])
            .collect(),
        path,
        frames,
        view: [lo[0], lo[1], hi[0], hi[1]],
        graph: graph_layout(page),
        edge_guards: &page.edge_guards,
        edge_texts: &page.edge_texts,
        sensor_m: if page.sensor_range_m.is_finite() && page.sensor_range_m > 0.0 {
            page.sensor_range_m
        } else {
            0.0
        },
        signal_names: &page.signal_names,
    };
    // `</` cannot end the script early: JSON escapes it.
    let json = serde_json::to_string(&data)
        .unwrap_or_else(|_| "null".to_string())
        .replace("</", "<\\/");
    let mut html = String::with_capacity(json.len() + PAGE.len() + 64);
    html.push_str(&PAGE.replace("/*TITLE*/", &escape(&page.title)));
    let at = html.find("/*DATA*/").unwrap_or(html.len());
    html.replace_range(at..at + "/*DATA*/".len(), &json);
    html
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The page: markup, style and script; the data goes where `/*DATA*/` is.
const PAGE: &str = include_str!("replay.html");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::labels::{text_box_size, LabelBox};

    /// Eight behaviours, every one joined to every other both ways and to itself, with guards
    /// long and short: more than the box can hold as text.
    fn crowded() -> ReplayPage {
        let n = 8;
        let behaviours: Vec<String> = (0..n).map(|i| format!("behaviour_{i}")).collect();
        let mut edges = Vec::new();
        let mut edge_guards = Vec::new();
        for a in 0..n {
            for b in 0..n {
                edges.push((a, b));
                edge_guards.push(if (a + b) % 3 == 0 {
                    format!("g{a}{b}")
                } else {
                    format!("on_boundary_{a} and clear_of_{b} and dwell > {}", a * b)
                });
            }
        }
        ReplayPage {
            behaviours,
            edges,
            edge_guards,
            initial: 2,
            ..ReplayPage::default()
        }
    }

    #[test]
    fn the_graphs_guards_stay_apart_inside_its_box_and_off_the_nodes() {
        let page = crowded();
        let g = graph_layout(&page);
        assert_eq!(g.edges.len(), page.edges.len());
        let area = LabelBox {
            x: 0.0,
            y: 0.0,
            w: GRAPH_W,
            h: GRAPH_H,
        };
        let boxes: Vec<LabelBox> = (g.edges.iter())
            .map(|e| LabelBox {
                x: e.label[0],
                y: e.label[1],
                w: e.label[2],
                h: e.label[3],
            })
            .collect();
        // Rounding to 0.01 px may make two touching boxes share a sliver.
        let shrunk = |b: &LabelBox| LabelBox {
            x: b.x + 0.02,
            y: b.y + 0.02,
            w: b.w - 0.04,
            h: b.h - 0.04,
        };
        for (k, b) in boxes.iter().enumerate() {
            assert!(b.inside(&area), "guard {k}: {b:?}");
            for (i, at) in g.nodes.iter().enumerate() {
                let node = LabelBox::around(*at, NODE_R);
                assert!(!shrunk(b).overlaps(&node), "guard {k} on node {i}");
                let shown = match i == page.initial {
                    true => format!("{} (initial)", page.behaviours[i]),
                    false => page.behaviours[i].clone(),
                };
                let [w, h] = text_box_size(&shown, NODE_PX);
                let name = LabelBox {
                    x: g.names[i][0] - w / 2.0,
                    y: g.names[i][1] - 0.95 * NODE_PX,
                    w,
                    h,
                };
                assert!(!shrunk(b).overlaps(&name), "guard {k} on the name of {i}");
                assert!(shrunk(&name).inside(&area), "the name of {i}: {name:?}");
            }
            for (j, c) in boxes.iter().enumerate().skip(k + 1) {
                assert!(!shrunk(b).overlaps(c), "guards {k} and {j}: {b:?} {c:?}");
            }
        }
        // Every self edge's loop, the top node's too, lies inside the box (its top is 40 px
        // above the node's).
        for (i, at) in g.nodes.iter().enumerate() {
            assert!(at[1] - NODE_R - 40.0 >= 0.0, "the loop of {i} at {at:?}");
        }
        // What did not fit is a number whose guard, whole, is in the key.
        assert!(!g.key.is_empty(), "a crowded graph keys some guards");
        for (number, guard) in &g.key {
            let k = (g.edges.iter())
                .position(|e| e.shown == number.to_string())
                .expect("the number is on an edge");
            assert_eq!(guard, &page.edge_guards[k]);
        }
        // A guard shown as text is the guard, or its first characters and `…`.
        for (e, full) in g.edges.iter().zip(&page.edge_guards) {
            if e.shown.parse::<usize>().is_err() {
                let cut = e.shown.trim_end_matches('…');
                assert!(full.starts_with(cut) && cut.chars().count() < GUARD_CHARS + 1);
            }
        }
    }

    #[test]
    fn a_graph_of_one_behaviour_none_or_an_edge_to_no_behaviour_is_drawn_without_a_panic() {
        let mut page = crowded();
        page.behaviours.truncate(1);
        page.edges = vec![(0, 0)];
        page.edge_guards = vec!["tick".into()];
        page.initial = 0;
        let g = graph_layout(&page);
        assert_eq!(g.nodes, vec![[GRAPH_W / 2.0, GRAPH_H / 2.0 + 10.0]]);
        assert_eq!(g.edges[0].shown, "tick");
        // An edge naming a behaviour the page does not have, and one with no guard text.
        page.edges = vec![(0, 5), (7, 0)];
        page.edge_guards = vec!["far".into()];
        let g = graph_layout(&page);
        assert_eq!(g.edges.len(), 2);
        assert_eq!(g.edges[1].shown, "");
        let empty = graph_layout(&ReplayPage::default());
        assert!(empty.nodes.is_empty() && empty.edges.is_empty());
    }
}
