//! What a run leaves to look at: the plots at any length (size, rendering, labels, ticks,
//! legend, safety circles, snapshots, closed automata) and the replay page in a real browser.
//!
//! Rendering checks use `rsvg-convert` (Debian's librsvg2-bin) and the page test headless
//! Chromium (Debian's chromium); `.ci/run` installs both. Without them, and only outside CI
//! (`CI` unset), those checks are skipped with a message on stderr.

use super::cli::run as hexa;
use hexa::plot::replay::{replay_html, ReplayFrame, ReplayPage};
use hexa::plot::{series_svg, trajectory_svg, BehaviourPath, Panel, SeriesPlot, TrajectoryPlot};
use std::path::Path;
use std::process::Command;

/// The size every drawing stays under, bytes.
const MAX_SVG_BYTES: usize = 2_000_000;

/// Runs hexa, checks its exit code, and returns its stderr.
fn exits(args: &[&str], code: i32) -> String {
    let (status, _, err) = hexa(args);
    assert_eq!(status, code, "hexa {args:?}: {err}");
    err
}

/// Whether `tool` can run; outside CI its absence skips the check (loudly), under CI it fails.
fn have(tool: &str, package: &str) -> bool {
    let found = Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "`{tool}` is missing under CI: .ci/run installs Debian's {package}"
        );
        eprintln!(
            "SKIPPED: `{tool}` is not installed (Debian package {package}); this check did not run"
        );
    }
    found
}

/// Renders an SVG with rsvg-convert (which refuses documents of more than a million elements
/// or that do not parse) and checks that a PNG came out.
fn renders(svg: &Path) {
    if !have("rsvg-convert", "librsvg2-bin") {
        return;
    }
    let png = svg.with_extension("png");
    let out = Command::new("rsvg-convert")
        .arg(svg)
        .arg("-o")
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "rsvg-convert {}: {}",
        svg.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::metadata(crate::at(&png)).unwrap().len() > 1000);
}

/// Numbers of an attribute `name="..."` in one element's text.
fn attr(element: &str, name: &str) -> Option<String> {
    let rest = element.split(&format!(" {name}=\"")).nth(1)?;
    Some(rest[..rest.find('"')?].to_string())
}

fn numbers(s: &str) -> Vec<f64> {
    s.split([' ', ','])
        .filter(|x| !x.is_empty())
        .map(|x| x.parse().unwrap())
        .collect()
}

/// The label boxes (x, y, w, h, px) and the plot area of a trajectory plot.
fn label_boxes(svg: &str) -> (Vec<Vec<f64>>, Vec<f64>) {
    let boxes = svg
        .split("<g class=\"label\"")
        .skip(1)
        .map(|e| numbers(&attr(e, "data-box").unwrap()))
        .collect();
    let area_el = svg.split("class=\"plot-area\"").nth(1).unwrap();
    let area = ["x", "y", "width", "height"]
        .iter()
        .map(|a| attr(area_el, a).unwrap().parse().unwrap())
        .collect();
    (boxes, area)
}

/// Checks that the label boxes lie inside the plot area and do not overlap; returns how many.
fn labels_apart_inside(svg: &str) -> usize {
    let (boxes, area) = label_boxes(svg);
    // Tolerance: the two decimals written, 0.01 px.
    let eps = 0.01;
    for (i, a) in boxes.iter().enumerate() {
        assert!(
            a[0] >= area[0] - eps
                && a[1] >= area[1] - eps
                && a[0] + a[2] <= area[0] + area[2] + eps
                && a[1] + a[3] <= area[1] + area[3] + eps,
            "label {a:?} leaves the plot area {area:?}"
        );
        for b in &boxes[i + 1..] {
            let apart = a[0] + a[2] <= b[0] + eps
                || b[0] + b[2] <= a[0] + eps
                || a[1] + a[3] <= b[1] + eps
                || b[1] + b[3] <= a[1] + eps;
            assert!(apart, "labels {a:?} and {b:?} overlap");
        }
    }
    boxes.len()
}

/// Every axis of every panel has at least three ticks at round values: equally spaced by 1, 2
/// or 5 × 10ᵏ, each a multiple of the step. Returns the number of axes checked.
fn ticks_are_round(svg: &str) -> usize {
    let mut axes = 0;
    for group in svg.split("<g class=\"axes\"").skip(1) {
        let group = &group[..group.find("</g>").unwrap()];
        for class in ["tick-x", "tick-y"] {
            let values: Vec<f64> = group
                .split(&format!("class=\"{class}\""))
                .skip(1)
                .map(|t| {
                    let text = &t[t.find('>').unwrap() + 1..t.find('<').unwrap()];
                    text.parse().unwrap_or_else(|_| panic!("tick `{text}`"))
                })
                .collect();
            assert!(values.len() >= 3, "{class}: {values:?} in {}", &group[..80]);
            let step = values[1] - values[0];
            let mag = 10f64.powf(step.log10().floor());
            let m = step / mag;
            assert!(
                [1.0, 2.0, 5.0, 10.0].iter().any(|r| (m - r).abs() < 1e-6),
                "{class}: step {step} in {values:?}"
            );
            for w in values.windows(2) {
                assert!(((w[1] - w[0]) - step).abs() < 1e-6 * step, "{values:?}");
            }
            for v in &values {
                let k = v / step;
                assert!((k - k.round()).abs() < 1e-6, "{v} is no multiple of {step}");
            }
            axes += 1;
        }
    }
    axes
}

/// The legend's behaviour names of a trajectory plot.
fn legend_behaviours(svg: &str) -> Vec<String> {
    let legend = svg.split("<g class=\"legend\">").nth(1).unwrap();
    legend
        .split("stroke-width=\"3\"/></g><text")
        .skip(1)
        .map(|t| t[t.find('>').unwrap() + 1..t.find('<').unwrap()].to_string())
        .collect()
}

/// Runs navigation.ha on a scenario with every drawing, and checks what every scenario's
/// drawings must satisfy.
fn check_scenario(name: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let plot = dir.join("plot.svg");
    let series = dir.join("series.svg");
    let events = dir.join("events.jsonl");
    let scenario = format!("examples/scenarios/{name}.toml");
    exits(
        &[
            "run",
            "automata/navigation.ha",
            "--scenario",
            &scenario,
            "--quiet",
            "--plot",
            plot.to_str().unwrap(),
            "--plot-series",
            series.to_str().unwrap(),
            "--events",
            events.to_str().unwrap(),
        ],
        0,
    );
    let svg = std::fs::read_to_string(crate::at(&plot)).unwrap();
    let series_text = std::fs::read_to_string(crate::at(&series)).unwrap();
    assert!(svg.len() < MAX_SVG_BYTES && series_text.len() < MAX_SVG_BYTES);
    // Start, goal and one label per transition, none overlapping, all inside.
    let transitions: Vec<serde_json::Value> = std::fs::read_to_string(crate::at(&events))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .filter(|e: &serde_json::Value| e["event"] == "transition")
        .collect();
    assert_eq!(labels_apart_inside(&svg), 2 + transitions.len(), "{name}");
    // The trajectory's two axes and the series' four panels.
    assert_eq!(ticks_are_round(&svg), 2);
    assert_eq!(ticks_are_round(&series_text), 8);
    // The legend: the behaviours the run was in at a row, each once.
    // (A behaviour passed through at an instant has no stretch of path to colour.)
    let mut entered = vec!["goal_attraction".to_string()];
    for (i, t) in transitions.iter().enumerate() {
        let to = t["to"].as_str().unwrap().to_string();
        let left = transitions
            .get(i + 1)
            .map_or(f64::INFINITY, |n| n["t"].as_f64().unwrap());
        // A row (at a multiple of dt = 0.01 s, after the transitions at its instant) falls
        // within its stay.
        let first_row = (t["t"].as_f64().unwrap() / 0.01 - 1e-9).ceil() * 0.01;
        if first_row < left && !entered.contains(&to) {
            entered.push(to);
        }
    }
    let legend = legend_behaviours(&svg);
    let mut sorted = entered.clone();
    sorted.sort();
    let mut shown = legend.clone();
    shown.sort();
    assert_eq!(shown, sorted, "{name}: legend {legend:?}");
    // The scenario names d_o as the safety distance.
    assert!(svg.contains("safety distance d_o = 0."), "{name}");
    // The series: four panels, each shaded.
    for label in [
        "v (m/s)",
        "ω (rad/s)",
        "reference point speed (m/s)",
        "distance to goal (m)",
    ] {
        assert!(series_text.contains(label), "{label}");
    }
    assert_eq!(series_text.matches("<g class=\"shading\">").count(), 4);
    renders(&plot);
    renders(&series);
}

#[test]
fn sim1_plots_keep_labels_apart_ticks_round_and_the_legend_to_what_ran() {
    check_scenario("sim1");
}

#[test]
fn sim2_plots_keep_labels_apart_ticks_round_and_the_legend_to_what_ran() {
    check_scenario("sim2");
}

#[test]
fn maze_plots_keep_labels_apart_ticks_round_and_the_legend_to_what_ran() {
    check_scenario("maze");
}

#[test]
fn deadlock_plots_keep_labels_apart_ticks_round_and_the_legend_to_what_ran() {
    check_scenario("deadlock");
}

/// A million samples (9,200 s at 9.2 ms) that wander in loops and switch behaviour fast in
/// stretches: what a long run hands the drawings.
fn long_trace() -> (Vec<f64>, BehaviourPath, Vec<f64>) {
    let n = 1_000_000;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * 0.0092).collect();
    let points = time
        .iter()
        .map(|t| {
            let loops = 0.4 * (t * 0.05).cos() + 0.02 * (t * 3.0).sin();
            [loops + 0.0001 * t, 0.4 * (t * 0.05).sin() + 0.0002 * t]
        })
        .collect();
    let behaviour = (0..n)
        .map(|i| {
            if (i / 50_000) % 2 == 0 {
                (i / 100_000) % 4
            } else {
                i % 2 // fast switching: a new behaviour every sample
            }
        })
        .collect();
    let noisy = (0..n)
        .map(|i| if i % 2 == 0 { 0.05 } else { -0.05 } * (i as f64 * 1e-5).cos())
        .collect();
    (
        time,
        BehaviourPath {
            points_global: points,
            behaviour,
        },
        noisy,
    )
}

#[test]
fn a_long_trace_draws_under_two_megabytes_and_renders() {
    let (time, path, noisy) = long_trace();
    let names: Vec<String> = ["a", "b", "c", "d"].map(String::from).to_vec();
    let reference = BehaviourPath {
        points_global: path
            .points_global
            .iter()
            .map(|p| [p[0] + 0.1, p[1]])
            .collect(),
        behaviour: path.behaviour.clone(),
    };
    // 2,000 transitions of four edges, and 100 one-off edges.
    let transitions = (0..2100)
        .map(|i| {
            let label = if i < 2000 {
                format!("a -> {}", ["b", "c", "d", "a"][i % 4])
            } else {
                format!("edge {i}")
            };
            (path.points_global[i * 470], label)
        })
        .collect();
    let plot = TrajectoryPlot {
        title: "long".into(),
        behaviours: names.clone(),
        cog_path: path.clone(),
        reference_path: reference,
        obstacles_global: vec![[0.0, 0.0]],
        safety_radius: 0.2,
        safety_label: "0.2 m".into(),
        start_global: Some([0.4, 0.0]),
        goal_global: Some([1.0, 1.0]),
        transitions,
        ..TrajectoryPlot::default()
    };
    let svg = trajectory_svg(&plot);
    assert!(svg.len() < MAX_SVG_BYTES, "{} bytes", svg.len());
    assert!(svg.matches('<').count() < 10_000, "elements");
    // Start, goal, and at most 40 edges labelled where they first fired.
    assert_eq!(labels_apart_inside(&svg), 42);
    let xs: Vec<f64> = path.points_global.iter().map(|p| p[0]).collect();
    let switches: Vec<f64> = path
        .behaviour
        .windows(2)
        .zip(&time)
        .filter(|(w, _)| w[0] != w[1])
        .map(|(_, t)| *t)
        .collect();
    assert!(switches.len() > 400_000);
    let series = series_svg(&SeriesPlot {
        title: "long",
        time: &time,
        panels: &[
            Panel {
                label: "x (m)",
                values: &xs,
            },
            Panel {
                label: "noise",
                values: &noisy,
            },
        ],
        behaviour: &path.behaviour,
        behaviours: &names,
        transitions_s: &switches,
    });
    assert!(series.len() < MAX_SVG_BYTES, "{} bytes", series.len());
    // Half a million switches: at most one tick per pixel column and panel.
    assert!(series.matches("v6").count() <= 2 * 700);
    assert_eq!(ticks_are_round(&series), 4);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("long.svg"), &svg).unwrap();
    std::fs::write(dir.join("series.svg"), &series).unwrap();
    renders(&dir.join("long.svg"));
    renders(&dir.join("series.svg"));
}

/// A world of 1,000,000 points: a 1,000 × 1,000 grid 1 cm apart with a cross-shaped
/// corridor cut out.
fn million_points() -> Vec<[f64; 2]> {
    let mut points = Vec::with_capacity(1_000_000);
    for i in 0..1000 {
        for j in 0..1000 {
            let (x, y) = (i as f64 * 0.01 - 5.0, j as f64 * 0.01 - 5.0);
            if x.abs() < 0.5 || y.abs() < 0.5 {
                points.push([x + 20.0, y]); // kept in the world, beside it
            } else {
                points.push([x, y]);
            }
        }
    }
    points
}

#[test]
fn a_world_of_a_million_points_draws_under_two_megabytes_and_renders() {
    let obstacles = million_points();
    assert_eq!(obstacles.len(), 1_000_000);
    let plot = TrajectoryPlot {
        title: "a million points".into(),
        behaviours: vec!["a".into()],
        cog_path: BehaviourPath {
            points_global: vec![[-4.0, 0.0], [4.0, 0.0]],
            behaviour: vec![0, 0],
        },
        obstacles_global: obstacles.clone(),
        safety_radius: 0.05,
        safety_label: "0.05 m".into(),
        start_global: Some([-4.0, 0.0]),
        goal_global: Some([4.0, 0.0]),
        ..TrajectoryPlot::default()
    };
    let svg = trajectory_svg(&plot);
    assert!(svg.len() < MAX_SVG_BYTES, "{} bytes", svg.len());
    assert!(
        svg.matches('<').count() < 1000,
        "dense obstacles are one path element"
    );
    let page = replay_html(&ReplayPage {
        title: "a million points".into(),
        behaviours: vec!["a".into()],
        obstacles_global: obstacles,
        frames: vec![ReplayFrame::default(); 10],
        ..ReplayPage::default()
    });
    assert!(page.len() < 3_000_000, "page of {} bytes", page.len());
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("world.svg"), &svg).unwrap();
    renders(&dir.join("world.svg"));
}

#[test]
fn a_replay_page_of_a_long_run_stays_small() {
    let (time, path, _) = long_trace();
    // Frames as the observer keeps them: at most `MAX_FRAMES` by time and as many after
    // transitions.
    let frames: Vec<ReplayFrame> = (0..2 * hexa::plot::replay::MAX_FRAMES)
        .map(|i| {
            let k = i * 150;
            ReplayFrame {
                t_s: time[k],
                mode: path.behaviour[k],
                pose: [path.points_global[k][0], path.points_global[k][1], 0.3],
                margin_m: 0.03,
                ..ReplayFrame::default()
            }
        })
        .collect();
    let page = replay_html(&ReplayPage {
        title: "long".into(),
        behaviours: ["a", "b", "c", "d"].map(String::from).to_vec(),
        edges: vec![(0, 1), (1, 0), (1, 2), (2, 3), (3, 3)],
        path,
        frames,
        hips_body: vec![[0.1, 0.1]; 6],
        ..ReplayPage::default()
    });
    assert!(page.len() < 3_000_000, "page of {} bytes", page.len());
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// An automaton that leaves its initial behaviour at t = 0, in a world that starts away from the
/// origin.
const JUMP: &str = "automaton jump\n\
input p: vec2 from robot.reference\n\
output velocity: vec2 to robot.reference_velocity\n\
behaviour a { velocity = [0, 0] }\n\
behaviour b { velocity = [0, 0.02] }\n\
initial a\n\
a -> b when p.x > 0\n";

const AWAY: &str = "name = \"away\"\nduration = 2.0\ngoal = [1.0, 2.0]\nobstacles = [[1.3, 1.0]]\n\
[robot]\nstart = { x = 1.0, y = 1.0, theta = 0.0 }\n";

#[test]
fn a_transition_at_t0_is_drawn_at_the_start_and_no_safety_circle_is_guessed() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let ha = write(dir, "jump.ha", JUMP);
    let scenario = write(dir, "away.toml", AWAY);
    let plot = dir.join("jump.svg");
    exits(
        &[
            "run",
            &ha,
            "--scenario",
            &scenario,
            "--quiet",
            "--plot",
            plot.to_str().unwrap(),
        ],
        0,
    );
    let svg = std::fs::read_to_string(crate::at(&plot)).unwrap();
    let marker = svg.split("class=\"transition\"").nth(1).unwrap();
    let (cx, cy): (f64, f64) = (
        attr(marker, "cx").unwrap().parse().unwrap(),
        attr(marker, "cy").unwrap().parse().unwrap(),
    );
    // The start triangle's tip is 7 px above the start.
    let start = svg.split("class=\"start\" d=\"M ").nth(1).unwrap();
    let tip = numbers(&start[..start.find(" L").unwrap()]);
    // The reference point is L = 0.1 m ahead of the start (θ = 0: along +Y), a few px up.
    assert!((cx - tip[0]).abs() < 0.02, "{cx} vs {}", tip[0]);
    assert!(
        cy < tip[1] + 7.0 && cy > tip[1] - 60.0,
        "{cy} vs {}",
        tip[1]
    );
    assert!(svg.contains(">a -&gt; b<"));
    // No declared safety distance: no circles, and the legend does not claim one.
    assert!(!svg.contains("safety-circles") && !svg.contains("safety distance"));
    // A named one: drawn, with its source.
    let with = format!(
        "automaton jump\nparam d_safe = 0.15\n{}",
        &JUMP["automaton jump\n".len()..]
    );
    let ha2 = write(dir, "jump2.ha", &with);
    exits(
        &[
            "run",
            &ha2,
            "--scenario",
            &scenario,
            "--quiet",
            "--plot",
            plot.to_str().unwrap(),
            "--safety-param",
            "d_safe",
        ],
        0,
    );
    let svg = std::fs::read_to_string(crate::at(&plot)).unwrap();
    assert!(svg.contains("safety-circles") && svg.contains("safety distance d_safe = 0.15 m"));
    // A name that is no parameter: refused before the run, with the parameters there are.
    let err = exits(
        &[
            "run",
            &ha2,
            "--scenario",
            &scenario,
            "--quiet",
            "--safety-param",
            "d_o",
        ],
        2,
    );
    assert!(
        err.contains("--safety-param d_o") && err.contains("`d_safe`"),
        "{err}"
    );
    // The scenario's key naming no parameter: a warning at its line, and the run goes on.
    let keyed = write(
        dir,
        "keyed.toml",
        &format!("{AWAY}[plot]\nsafety_param = \"d_o\"\n"),
    );
    let err = exits(
        &[
            "run",
            &ha2,
            "--scenario",
            &keyed,
            "--plot",
            plot.to_str().unwrap(),
        ],
        0,
    );
    assert!(
        err.contains("plot.safety_param") && err.contains("keyed.toml:8"),
        "{err}"
    );
    // With `--safety-param`, the scenario's key is not used: no warning that no circles are
    // drawn, and the circles are the flag's.
    let err = exits(
        &[
            "run",
            &ha2,
            "--scenario",
            &keyed,
            "--plot",
            plot.to_str().unwrap(),
            "--safety-param",
            "d_safe",
        ],
        0,
    );
    assert!(
        !err.contains("plot.safety_param") && !err.contains("no safety circles"),
        "{err}"
    );
    let svg = std::fs::read_to_string(crate::at(&plot)).unwrap();
    assert!(svg.contains("safety-circles") && svg.contains("safety distance d_safe = 0.15 m"));
}

#[test]
fn body_snapshots_are_drawn_on_request() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let plot = dir.join("sim1.svg");
    exits(
        &[
            "run",
            "automata/navigation.ha",
            "--quiet",
            "--until",
            "4",
            "--plot",
            plot.to_str().unwrap(),
            "--plot-body",
            "1",
        ],
        0,
    );
    let svg = std::fs::read_to_string(crate::at(&plot)).unwrap();
    let group = svg.split("<g class=\"snapshots\">").nth(1).unwrap();
    let body = attr(group, "d").unwrap();
    // t = 0, 1, 2, 3, 4 s and after the transition at 2.9 s: six outlines.
    assert_eq!(body.matches('Z').count(), 6, "{body}");
    let stance = group.split("class=\"stance\" d=\"").nth(1).unwrap();
    let feet = stance[..stance.find('"').unwrap()].matches("h0").count();
    let swing = group.split("class=\"swing\" d=\"").nth(1).unwrap();
    let lifted = swing[..swing.find('"').unwrap()].matches("h0").count();
    assert_eq!(feet + lifted, 36);
    assert!(
        feet >= 15,
        "a tripod keeps at least three feet down: {feet}"
    );
    renders(&plot);
    for bad in ["0", "-1", "nan", "0.001"] {
        let args = [
            "run",
            "automata/navigation.ha",
            "--quiet",
            "--plot-body",
            bad,
        ];
        assert!(exits(&args, 2).contains("--plot-body"));
    }
}

#[test]
fn a_closed_automaton_plots_its_variables_and_a_phase_portrait() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let plot = dir.join("ball.svg");
    let series = dir.join("ball-series.svg");
    exits(
        &[
            "run",
            "examples/findings/bouncing_ball.ha",
            "--quiet",
            "--on-zeno",
            "stop",
            "--plot",
            plot.to_str().unwrap(),
            "--plot-series",
            series.to_str().unwrap(),
        ],
        1,
    );
    let text = std::fs::read_to_string(crate::at(&series)).unwrap();
    assert_eq!(text.matches("<g class=\"axes\"").count(), 2);
    assert!(text.contains("data-label=\"h\"") && text.contains("data-label=\"v\""));
    assert_eq!(ticks_are_round(&text), 4);
    assert!(
        text.contains("class=\"transitions\""),
        "the bounces are marked"
    );
    let phase = std::fs::read_to_string(crate::at(&plot)).unwrap();
    assert!(phase.contains("<path class=\"cog\""));
    assert!(
        phase.contains(">h<") && phase.contains(">v<"),
        "axis labels"
    );
    assert!(phase.contains("class=\"transition\""));
    labels_apart_inside(&phase);
    renders(&plot);
    renders(&series);
    // The thermostat's variables by name; a name it lacks is refused before the run.
    exits(
        &[
            "run",
            "automata/thermostat.ha",
            "--quiet",
            "--until",
            "20",
            "--plot-series",
            series.to_str().unwrap(),
        ],
        0,
    );
    let err = exits(
        &[
            "run",
            "examples/findings/bouncing_ball.ha",
            "--quiet",
            "--phase",
            "h,w",
            "--plot",
            plot.to_str().unwrap(),
        ],
        2,
    );
    assert!(
        err.contains("--phase h,w") && err.contains("`w`") && err.contains("`v`"),
        "{err}"
    );
}

/// Headless Chromium with the flags that keep it off the network and out of the user's profile.
fn chromium(profile: &Path) -> Command {
    let mut c = Command::new("chromium");
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--hide-scrollbars",
    ]);
    c.arg(format!("--user-data-dir={}", profile.display()));
    c
}

/// The text of the page's `#status` once Chromium has loaded it.
fn page_status(dir: &Path, url: &str) -> String {
    let out = chromium(&dir.join("profile"))
        .args(["--virtual-time-budget=5000", "--dump-dom", url])
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&out.stdout);
    match dom.split("<div id=\"status\">").nth(1) {
        Some(s) => s[..s.find('<').unwrap_or(s.len())].to_string(),
        None => panic!(
            "no status in the page: {}",
            String::from_utf8_lossy(&out.stderr)
        ),
    }
}

#[test]
fn the_replay_page_runs_in_a_browser() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let page = dir.join("replay.html");
    exits(
        &[
            "run",
            "automata/navigation.ha",
            "--quiet",
            "--html",
            page.to_str().unwrap(),
        ],
        0,
    );
    let html = std::fs::read_to_string(crate::at(&page)).unwrap();
    // Self-contained: no file or address it would load.
    for needle in [
        "src=",
        "href=\"http",
        "url(http",
        "@import",
        "fetch(",
        "XMLHttpRequest",
    ] {
        assert!(!html.contains(needle), "the page loads something: {needle}");
    }
    assert!(html.len() < 3_000_000);
    if !have("chromium", "chromium") {
        return;
    }
    let url = format!("file://{}#selftest", page.display());
    // The page moves its slider through the run, plays and pauses, and writes how it went.
    let status = page_status(dir, &url);
    assert!(status.starts_with("selftest ok"), "{status}");
    // A script error is what the status shows: the same page with a call of nothing.
    let broken = dir.join("broken.html");
    std::fs::write(
        &broken,
        html.replacen("show(0);", "show(0); noSuchFunction();", 1),
    )
    .unwrap();
    let shown = page_status(dir, &format!("file://{}#selftest", broken.display()));
    assert!(
        shown.starts_with("error: ") && shown.contains("noSuchFunction"),
        "{shown}"
    );
    assert!(status.contains("4 modes (0 sliding)"), "{status}");
    let shot = dir.join("replay.png");
    let out = chromium(&dir.join("profile"))
        .args([
            "--window-size=1120,1000",
            &format!("--screenshot={}", shot.display()),
            &url,
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::metadata(crate::at(&shot)).unwrap().len() > 10_000);
}

/// Every robot automaton of `automata/` on simulation I: its page passes its self-test in a
/// browser, which among the rest checks that each guard on the graph is drawn inside the box it
/// was placed in (the boxes are apart by construction, `replay::graph_layout`) and covers no
/// behaviour's name, and that each value axis has more than one round tick.
#[test]
fn the_replay_page_of_every_robot_automaton_passes_its_self_test() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    if !have("chromium", "chromium") {
        return;
    }
    let mut seen = 0;
    for entry in std::fs::read_dir(crate::at(Path::new("automata"))).unwrap() {
        let path = entry.unwrap().path();
        let src = std::fs::read_to_string(&path).unwrap();
        // The closed automata (no robot ports) have no replay page.
        if path.extension().is_none_or(|e| e != "ha") || !src.contains("robot.") {
            continue;
        }
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        let page = dir.join(format!("{name}.html"));
        exits(
            &[
                "run",
                path.to_str().unwrap(),
                "--quiet",
                "--html",
                page.to_str().unwrap(),
            ],
            0,
        );
        let status = page_status(dir, &format!("file://{}#selftest", page.display()));
        assert!(status.starts_with("selftest ok"), "{name}: {status}");
        seen += 1;
    }
    assert!(seen >= 8, "{seen} robot automata");
}

/// The page's DOM once Chromium has loaded `url` (its scripts run for up to 5 s of virtual time).
fn page_dom(dir: &Path, url: &str) -> String {
    let out = chromium(&dir.join("profile"))
        .args(["--virtual-time-budget=5000", "--dump-dom", url])
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// The page explains a run: at a time asked for (`#at=T`), what it shows (`#readout`, which
/// the page fills from the frame it draws) is the trace's row at that frame's time, the
/// recorded guard, let and input (`--record`) among it; the self-test drives the keyboard, the
/// wheel and the slider and checks the axes' round ticks, the scale bar and the fired edge, with
/// no console error; and screenshots of the page, whole and zoomed, go to the tests' output
/// directory (`CARGO_TARGET_TMPDIR/replay/`) to look at.
#[test]
fn the_replay_page_shows_what_the_trace_says() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let page = dir.join("replay.html");
    let csv = dir.join("trace.csv");
    exits(
        &[
            "run",
            "automata/navigation.ha",
            "--quiet",
            "--record",
            "on_boundary,e_oa,sensed",
            "--html",
            page.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
        ],
        0,
    );
    let mut r = csv::Reader::from_path(crate::at(&csv)).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    if !have("chromium", "chromium") {
        return;
    }
    let status = page_status(dir, &format!("file://{}#selftest", page.display()));
    assert!(status.starts_with("selftest ok"), "{status}");
    assert!(status.contains("4 signals"), "{status}");
    // Times across the run (it arrives at 32.77 s): in goal attraction, following the
    // boundary, near the end.
    for asked in [3.0, 14.37, 20.0, 27.5, 32.5] {
        let dom = page_dom(dir, &format!("file://{}#at={asked}", page.display()));
        let shown = dom
            .split("<div id=\"readout\" hidden=\"\">")
            .nth(1)
            .and_then(|s| s.split("</div>").next())
            .unwrap_or_else(|| panic!("no readout at {asked} s: {dom}"));
        let shown: serde_json::Value = serde_json::from_str(shown).unwrap();
        let t = shown["t"].as_f64().unwrap();
        // The frame at or before the time asked, within the frames' stride (60 s / 3000).
        assert!(
            t <= asked + 1e-9 && asked - t <= 0.02 + 1e-9,
            "{asked} s: frame at {t}"
        );
        let row = rows
            .iter()
            .find(|row| (row[0].parse::<f64>().unwrap() - t).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no row at t = {t}"));
        let value = |name: &str| row[col(name)].parse::<f64>().unwrap();
        assert_eq!(shown["behaviour"], row[1], "{asked} s");
        // The page keeps 5 decimals of a length or speed (1e-5 m), 4 of an angle.
        for (key, name, tol) in [
            ("x", "cog_x_m", 1e-5),
            ("y", "cog_y_m", 1e-5),
            ("theta", "theta_rad", 1e-4),
            ("v", "v_mps", 1e-5),
            ("omega", "omega_radps", 1e-5),
        ] {
            let got = shown[key].as_f64().unwrap();
            assert!(
                (got - value(name)).abs() <= tol,
                "{asked} s, {key}: {got} against {}",
                value(name)
            );
        }
        // Recorded values in full: 1e-12 relative.
        for name in ["on_boundary", "e_oa.x", "e_oa.y", "sensed"] {
            let got = shown["signals"][name].as_f64().unwrap();
            let want = value(name);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{asked} s, {name}: {got} against {want}"
            );
        }
    }
    // Screenshots: the whole run at 20 s, and zoomed in on the robot there.
    let shots = Path::new(env!("CARGO_TARGET_TMPDIR")).join("replay");
    std::fs::create_dir_all(&shots).unwrap();
    for (name, hash) in [("whole", "at=20"), ("zoomed", "at=20&zoom=6")] {
        let shot = shots.join(format!("replay_{name}.png"));
        let _ = std::fs::remove_file(&shot);
        let out = chromium(&dir.join("profile"))
            .args([
                "--window-size=1120,1360",
                &format!("--screenshot={}", shot.display()),
                &format!("file://{}#{hash}", page.display()),
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(std::fs::metadata(&shot).unwrap().len() > 10_000, "{name}");
    }
}

#[test]
fn the_replay_page_of_a_sliding_run_shows_the_sliding_mode() {
    // hard_switch.ha on simulation I with `--on-chatter slide`: two slides round the safety
    // circles, goal_attraction|avoid_obstacle on the page's frames, path and graph.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let page = dir.join("slide.html");
    exits(
        &[
            "run",
            "examples/findings/hard_switch.ha",
            "--on-chatter",
            "slide",
            "--quiet",
            "--html",
            page.to_str().unwrap(),
        ],
        0,
    );
    let html = std::fs::read_to_string(crate::at(&page)).unwrap();
    let data = html
        .split("const D = ")
        .nth(1)
        .and_then(|s| s.split(";\n").next())
        .expect("the page's data");
    let d: serde_json::Value = serde_json::from_str(data).unwrap();
    let modes: Vec<&str> = d["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    let slide = modes
        .iter()
        .position(|m| *m == "goal_attraction|avoid_obstacle")
        .unwrap_or_else(|| panic!("{modes:?}"));
    let behaviours = d["behaviours"].as_array().unwrap();
    let node = |name: &str| behaviours.iter().position(|b| b == name).unwrap();
    assert_eq!(
        d["mode_nodes"][slide],
        serde_json::json!([node("goal_attraction"), node("avoid_obstacle")])
    );
    // Frames (column 1) and path runs (element 0) in the sliding mode: most of the run.
    let frames = d["frames"].as_array().unwrap();
    let sliding = frames
        .iter()
        .filter(|f| f[1].as_f64() == Some(slide as f64))
        .count();
    assert!(2 * sliding > frames.len(), "{sliding} of {}", frames.len());
    assert!(d["path"]
        .as_array()
        .unwrap()
        .iter()
        .any(|run| run[0].as_f64() == Some(slide as f64)));
    if !have("chromium", "chromium") {
        return;
    }
    let status = page_status(dir, &format!("file://{}#selftest", page.display()));
    assert!(status.starts_with("selftest ok"), "{status}");
    assert!(status.contains("2 modes (1 sliding)"), "{status}");
}

/// The safety circle is the parameter a user names, never one guessed from its name: a study's
/// worst runs and `hexa run --plot` both take it from `sim::stats::safety_circle`.
#[test]
fn the_safety_circle_is_the_named_real_parameter_only() {
    let src = "automaton a\nparam d_o = 0.2\nparam on = true\nvar x: real = 0\n\
               behaviour b { der x = 1 }\ninitial b\n";
    let loaded = hexa::load(src, &[]);
    let model = loaded.model.expect("a model");
    assert_eq!(
        hexa::sim::stats::safety_circle(&model, "d_o"),
        Some((0.2, "d_o = 0.2 m".to_string()))
    );
    assert_eq!(hexa::sim::stats::safety_circle(&model, "on"), None);
    assert_eq!(hexa::sim::stats::safety_circle(&model, "r"), None);
}

/// The legend is as wide as its longest text: a long safety-parameter label ends inside the
/// document (at 0.6 em a character, 11 px text, wider than DejaVu Sans's average), where a fixed
/// 260 px column cut it off.
#[test]
fn the_legend_is_sized_from_its_text() {
    let label = "d_safety_distance_of_the_obstacle_avoidance_behaviour = 0.2 m";
    let plot = TrajectoryPlot {
        title: "long".into(),
        behaviours: vec!["a".into()],
        cog_path: BehaviourPath {
            points_global: vec![[-1.0, 0.0], [1.0, 0.0]],
            behaviour: vec![0, 0],
        },
        obstacles_global: vec![[0.0, 0.5]],
        safety_radius: 0.2,
        safety_label: label.into(),
        ..TrajectoryPlot::default()
    };
    let svg = trajectory_svg(&plot);
    let width: f64 = attr(&svg[..svg.find('>').unwrap()], "width")
        .unwrap()
        .trim_end_matches("px")
        .parse()
        .unwrap();
    let text = format!("obstacle, safety distance {label}");
    let element = svg
        .split("<text ")
        .find(|e| e.contains(&text))
        .expect("the safety entry");
    let x: f64 = attr(&format!(" {element}"), "x").unwrap().parse().unwrap();
    let end = x + 0.6 * 11.0 * text.chars().count() as f64;
    assert!(
        end <= width,
        "text from {x} to {end} in a document {width} px wide"
    );
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("long.svg");
    std::fs::write(&path, &svg).unwrap();
    renders(&path);
}

/// A reset is a jump, not a flow: the bouncing ball's phase portrait (h, v) is broken at each
/// bounce, where v jumps from −v to e·v, so no drawn segment joins a falling sample to a rising
/// one near the ground.
#[test]
fn the_phase_portrait_breaks_its_line_at_a_reset() {
    let tmp = tempfile::tempdir().unwrap();
    let plot = tmp.path().join("ball.svg");
    let args = [
        "run",
        "examples/findings/bouncing_ball.ha",
        "--quiet",
        "--phase",
        "h,v",
    ];
    exits(
        &[&args[..], &["--plot", plot.to_str().unwrap()]].concat(),
        1,
    );
    let svg = std::fs::read_to_string(&plot).unwrap();
    let paths: Vec<&str> = svg
        .split("<path ")
        .filter(|e| e.starts_with("class=\"cog\""))
        .collect();
    assert_eq!(paths.len(), 1, "one behaviour, one path element");
    let d = attr(&format!(" {}", paths[0]), "d").unwrap();
    // The run bounces 10 times before the Zeno detector stops it: 11 pieces.
    let pieces = d.matches('M').count();
    assert!(pieces >= 11, "{pieces} pieces: {d:.300}");
    renders(&plot);
}

/// The peak resident set of `hexa ARGS` (KiB, `/usr/bin/time -v`); `None` (the check skipped,
/// loudly, outside CI) without GNU time.
fn peak_kib(args: &[&str]) -> Option<u64> {
    if !have("/usr/bin/time", "time") {
        return None;
    }
    let (code, _, err) = super::cli::output(
        Command::new("/usr/bin/time")
            .arg("-v")
            .arg(env!("CARGO_BIN_EXE_hexa"))
            .args(args)
            .current_dir(crate::at(".")),
    );
    assert_eq!(code, 0, "hexa {args:?}: {err}");
    let line = err
        .lines()
        .find(|l| l.contains("Maximum resident set size (kbytes)"))
        .unwrap_or_else(|| panic!("no peak in {err}"));
    Some(line.rsplit(' ').next().unwrap().trim().parse().unwrap())
}

/// Memory does not grow with a run's length once the plots' buffers are full (`plot::stream`):
/// a closed automaton's series and phase portrait at 3·10⁵ and 10⁶ steps, and a robot's
/// trajectory, series and replay page at 2·10⁵ and 5·10⁵ steps (all buffers full from 175,000
/// rows), each pair within 4 MiB of each other (with every row kept, the longer runs hold tens
/// of megabytes more). Per transition, nothing grows either: the next test.
#[test]
fn the_plots_memory_does_not_grow_with_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let osc = dir.join("osc.ha");
    std::fs::write(
        &osc,
        "automaton oscillator\nvar x: real = 1\nvar v: real = 0\n\
         behaviour push { der x = v  der v = -x + 0.5 }\n\
         behaviour pull { der x = v  der v = -x - 0.5 }\ninitial push\n\
         push -> pull when v <= 0 and x > 0.5\npull -> push when v >= 0 and x < -0.5\n",
    )
    .unwrap();
    let out = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let (plot, series, html) = (out("p.svg"), out("s.svg"), out("r.html"));
    let osc = osc.to_str().unwrap();
    let closed = |until: &str| {
        let args = ["run", "--quiet", osc, "--dt", "0.01", "--until", until];
        peak_kib(&[&args[..], &["--plot", &plot, "--plot-series", &series]].concat())
    };
    let robot = |until: &str| {
        let args = [
            "run",
            "--quiet",
            "automata/navigation.ha",
            "--scenario",
            "benches/far_goal.toml",
            "--until",
            until,
        ];
        let outputs = ["--plot", &plot, "--plot-series", &series, "--html", &html];
        peak_kib(&[&args[..], &outputs].concat())
    };
    for (name, short, long) in [
        ("closed", closed("3000"), closed("10000")),
        ("robot", robot("2000"), robot("5000")),
    ] {
        let (Some(short), Some(long)) = (short, long) else {
            return;
        };
        assert!(
            long <= short + 4096,
            "{name}: the longer run peaks at {long} KiB, the shorter at {short} KiB"
        );
    }
}

/// Memory does not grow with a run's transitions: an oscillator that switches about 6 times a
/// second (ω = 20 rad/s), 19,000 transitions at 3·10⁵ steps and 64,000 at 10⁶, with its series
/// and phase portrait, peaks within 2 MiB as well; the summary's behaviour sequence keeps its
/// first and last modes (`exec::Sequence`) and the portrait its marks in a bounded buffer
/// (`plot::stream::MarkBuffer`), where, kept whole, the 45,000 more transitions peaked 14 MiB
/// higher (26.1 against 40.1 MiB, release).
#[test]
fn the_plots_memory_does_not_grow_with_the_transitions() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let osc = dir.join("fast.ha");
    std::fs::write(
        &osc,
        "automaton oscillator\nvar x: real = 1\nvar v: real = 0\n\
         behaviour push { der x = v  der v = -400 * x + 200 }\n\
         behaviour pull { der x = v  der v = -400 * x - 200 }\ninitial push\n\
         push -> pull when v <= 0 and x > 0.5\npull -> push when v >= 0 and x < -0.5\n",
    )
    .unwrap();
    let out = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let (plot, series, events) = (out("p.svg"), out("s.svg"), out("e.jsonl"));
    let osc = osc.to_str().unwrap();
    let run = |until: &str| {
        let args = ["run", "--quiet", osc, "--dt", "0.01", "--until", until];
        peak_kib(&[&args[..], &["--plot", &plot, "--plot-series", &series]].concat())
    };
    // The transitions, counted by the events of a shorter run, whose summary keeps the first
    // and last modes of its sequence and counts those between.
    let (code, text, err) = crate::cli::run(&[
        "run", osc, "--dt", "0.01", "--until", "1000", "--events", &events,
    ]);
    assert_eq!(code, 0, "{err}");
    let transitions = std::fs::read_to_string(&events)
        .unwrap()
        .lines()
        .filter(|l| l.contains("\"event\":\"transition\""))
        .count();
    assert!(
        (5000..8000).contains(&transitions),
        "{transitions} transitions in 1000 s"
    );
    let omitted = transitions + 1 - hexa::exec::SEQUENCE_HEAD - hexa::exec::SEQUENCE_TAIL;
    assert!(
        text.contains(&format!(" → … {omitted} modes not kept … → ")),
        "{text}"
    );
    let (Some(short), Some(long)) = (run("3000"), run("10000")) else {
        return;
    };
    assert!(
        long <= short + 2048,
        "the longer run peaks at {long} KiB, the shorter at {short} KiB"
    );
}
