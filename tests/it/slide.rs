//! The sliding mode (`--on-chatter slide`): runs through Filippov sliding against closed forms.
//! Tolerances: the state on the surface within 1e-9, times within 1e-6 s.

use super::exec::model_of;
use hexa::config::{Config, Request, Setting};
use hexa::exec::{
    End, Event, Executor, NoPlant, Observer, Options, Record, Sequence, SlideExit, Summary,
};
use hexa::sim::{run_scenario, PlantState};
use hexa_core::ir::{compile, CompileOptions};
use hexa_core::sema::model::{Model, Value};

/// The records (t, mode name, the named reals) and the events of a run.
#[derive(Default)]
struct Keep {
    names: Vec<&'static str>,
    rows: Vec<(f64, String, Vec<f64>)>,
    starts: Vec<(f64, [f64; 2])>,
    ends: Vec<f64>,
    transitions: Vec<f64>,
    /// The out-of-range events: when, and the value then (a real).
    out: Vec<(f64, f64)>,
}

impl<S> Observer<S> for Keep {
    fn record(&mut self, r: &Record<'_, S>) {
        let vals = self
            .names
            .iter()
            .map(|n| match r.value(n) {
                Some(Value::Real(x)) => x,
                v => panic!("{n}: {v:?}"),
            })
            .collect();
        self.rows.push((r.t_s, r.mode_name(), vals));
    }
    fn event(&mut self, e: &Event) {
        match e {
            Event::SlideStart {
                t_s,
                normal_components,
                ..
            } => self.starts.push((*t_s, *normal_components)),
            Event::SlideEnd(sl) => self.ends.push(sl.t_end_s),
            Event::Transition(tr) => self.transitions.push(tr.t_s),
            Event::OutOfRange {
                t_s,
                value: Value::Real(v),
                ..
            } => self.out.push((*t_s, *v)),
            _ => {}
        }
    }
}

fn sliding() -> Options {
    let mut o = Options::default();
    o.chatter.slide = true;
    o
}

fn run_closed(src: &str, names: &[&'static str], options: Options) -> (Model, Keep, Summary) {
    let model = model_of(src);
    let code = compile(&model, CompileOptions::default());
    let mut keep = Keep {
        names: names.to_vec(),
        ..Keep::default()
    };
    let summary = Executor::new(&model, &code, &NoPlant, (), options)
        .expect("options")
        .run(&mut keep);
    (model, keep, summary)
}

const SIGN: &str = "automaton sign\nvar x: real = 0.7\nbehaviour pos { der x = -1 }\nbehaviour neg { der x = 1 }\ninitial pos\npos -> neg when x < 0\nneg -> pos when x > 0\n";

#[test]
fn minus_sign_of_x_reaches_zero_at_x0_and_stays_there() {
    // x' = −sign(x), x(0) = 0.7: x = 0.7 − t until t = 0.7, then 0 for ever (α = 1/2).
    let options = Options {
        until_s: 3.0,
        ..sliding()
    };
    let (_, keep, summary) = run_closed(SIGN, &["x"], options);
    assert_eq!(summary.end, End::TimeLimit);
    assert!(keep.transitions.is_empty(), "{:?}", keep.transitions);
    assert_eq!(keep.starts.len(), 1);
    let (t0, normals) = keep.starts[0];
    assert!((t0 - 0.7).abs() < 1e-6, "{t0}");
    assert_eq!(normals, [-1.0, 1.0]);
    for (t, mode, v) in &keep.rows {
        let x = v[0];
        if *t < 0.7 - 1e-6 {
            assert_eq!(mode, "pos");
            assert!((x - (0.7 - t)).abs() < 1e-9, "t = {t}: {x}");
        } else if *t > 0.7 + 1e-6 {
            assert_eq!(mode, "pos|neg", "t = {t}");
            assert!(x.abs() < 1e-9, "t = {t}: x = {x}");
        }
    }
    assert_eq!(summary.slides.len(), 1);
    let sl = &summary.slides[0];
    assert_eq!(sl.exit, SlideExit::RunEnd);
    assert!((sl.duration_s() - 2.3).abs() < 1e-6, "{}", sl.duration_s());
    assert_eq!(keep.ends, vec![sl.t_end_s]);
}

#[test]
fn the_openmodelica_example_slides_along_x_equals_y_to_31_over_34() {
    // der x = −2 when x > y else 2, der y = −3 when y > x else 1.5, from (1.5, 1): x − y falls
    // at 3.5 /s, reaching 0 at t = 1/7; then α = 10/17 and x' = y' = −6/17, so
    // x(1) = y(1) = 17/14 − (6/17)(6/7) = 31/34.
    let src = "automaton om\nvar x: real = 1.5\nvar y: real = 1\nbehaviour above { der x = -2\n der y = 1.5 }\nbehaviour below { der x = 2\n der y = -3 }\ninitial above\nabove -> below when x < y\nbelow -> above when x > y\n";
    let options = Options {
        until_s: 2.0,
        ..sliding()
    };
    let (_, keep, summary) = run_closed(src, &["x", "y"], options);
    assert_eq!(summary.end, End::TimeLimit);
    assert!(keep.transitions.is_empty());
    let t0 = keep.starts[0].0;
    assert!((t0 - 1.0 / 7.0).abs() < 1e-6, "{t0}");
    for (t, mode, v) in &keep.rows {
        let (x, y) = (v[0], v[1]);
        if *t > 1.0 / 7.0 + 1e-6 {
            assert_eq!(mode, "above|below");
            assert!((x - y).abs() < 1e-9, "t = {t}: x − y = {}", x - y);
            let closed = 17.0 / 14.0 - 6.0 / 17.0 * (t - 1.0 / 7.0);
            assert!((x - closed).abs() < 1e-9, "t = {t}: x = {x}, {closed}");
        }
    }
    let (_, _, at1) = keep
        .rows
        .iter()
        .find(|(t, _, _)| (t - 1.0).abs() < 1e-9)
        .expect("a row at t = 1");
    assert!((at1[0] - 31.0 / 34.0).abs() < 1e-9, "x(1) = {}", at1[0]);
    assert!((at1[1] - 31.0 / 34.0).abs() < 1e-9, "y(1) = {}", at1[1]);
}

#[test]
fn a_value_that_leaves_and_reenters_its_range_inside_a_sliding_step_is_reported() {
    // SIGN's slide on x = 0 from t = 0.7, with z' = 4.8 (1 − 2 (t − 0.9)) in both behaviours
    // (so in their combination too) and z(0) = −8.208: z = 4.8 (u − u²), u = t − 0.9. In the
    // sliding step from 0.9 to 1.8 z leaves [−10, 1] at u = (1 − √(1/6))/2 (z = 1) and is back
    // at u = (1 + √(1/6))/2; z(0.9) = 0 and z(1.8) = 0.432 are inside, so a check at the steps'
    // ends sees nothing. RK4 integrates the quadratic exactly: the crossing is located to the
    // event tolerance (1e-9 s).
    let src = SIGN
        .replace(
            "var x: real = 0.7\n",
            "var x: real = 0.7\nvar z: real = -8.208 in [-10, 1]\n",
        )
        .replace(
            "{ der x = -1 }",
            "{ der x = -1\n der z = 4.8 * (1 - 2 * (t - 0.9)) }",
        )
        .replace(
            "{ der x = 1 }",
            "{ der x = 1\n der z = 4.8 * (1 - 2 * (t - 0.9)) }",
        );
    let options = Options {
        dt_s: 0.9,
        until_s: 1.8,
        ..sliding()
    };
    let (_, keep, summary) = run_closed(&src, &["x", "z"], options);
    assert_eq!(summary.end, End::TimeLimit);
    assert_eq!(summary.slides.len(), 1, "{:?}", summary.slides);
    assert!((summary.slides[0].t_start_s - 0.7).abs() < 1e-6);
    for (t, _, v) in &keep.rows {
        assert!(
            v[1] <= 1.0,
            "in range at the record at t = {t}: z = {}",
            v[1]
        );
    }
    let crossing = 0.9 + (1.0 - (1.0f64 / 6.0).sqrt()) / 2.0;
    assert_eq!(keep.out.len(), 1, "{:?}", keep.out);
    let (t, z) = keep.out[0];
    assert!((t - crossing).abs() < 1e-8, "{t} against {crossing}");
    assert!(z > 1.0 && z - 1.0 < 1e-8, "{z}");
}

/// Slides on x = 0 from t = 0.5 s to t = 2 s, and leaves into `neg` there.
const ENDS: &str = "automaton ends\nvar x: real = 0.5\nbehaviour pos { der x = -1 }\nbehaviour neg { der x = 1 - t / 2 }\ninitial pos\npos -> neg when x < 0\nneg -> pos when x > 0\n";

#[test]
fn a_sliding_mode_ends_where_a_normal_component_changes_sign() {
    // der x = −1 when x ≥ 0 (`pos`), 1 − t/2 when x < 0 (`neg`), x(0) = 0.5: x reaches 0 at
    // t = 0.5 and slides while neg's flow points up, to t = 2; there it leaves into `neg`, and
    // x = −(t − 2)²/4 after.
    let src = ENDS;
    let options = Options {
        until_s: 3.0,
        ..sliding()
    };
    let (model, keep, summary) = run_closed(src, &["x"], options);
    assert_eq!(summary.slides.len(), 1, "{:?}", summary.slides);
    let sl = &summary.slides[0];
    assert!((sl.t_start_s - 0.5).abs() < 1e-6, "{}", sl.t_start_s);
    assert!((sl.t_end_s - 2.0).abs() < 1e-6, "{}", sl.t_end_s);
    let neg = model
        .behaviours
        .iter()
        .position(|b| b.name == "neg")
        .unwrap();
    assert!(
        matches!(sl.exit, SlideExit::Into(b) if b.index() == neg),
        "{:?}",
        sl.exit
    );
    for (t, mode, v) in &keep.rows {
        let x = v[0];
        if *t > 0.5 + 1e-6 && *t < 2.0 - 1e-6 {
            assert_eq!(mode, "pos|neg");
            assert!(x.abs() < 1e-9, "t = {t}: {x}");
        } else if *t > 2.0 + 1e-6 {
            assert_eq!(mode, "neg");
            // The exit time is located to 1e-9 s; x(t) stays within 1e-9 of the closed form.
            let closed = -(t - 2.0).powi(2) / 4.0;
            assert!((x - closed).abs() < 1e-9, "t = {t}: {x} against {closed}");
        }
    }
}

#[test]
fn three_behaviours_meeting_in_a_corner_stop_the_run_with_the_reason() {
    // tests/check/corner.ha: `a` | `b` slide on x = 0 down to the origin, where `c` meets them;
    // sliding on the intersection of two surfaces is not simulated: the detector stops there.
    let src =
        std::fs::read_to_string(crate::at(format!("{}/tests/check/corner.ha", root!()))).unwrap();
    let options = Options {
        until_s: 5.0,
        ..sliding()
    };
    let (model, _, summary) = run_closed(&src, &["x", "y"], options);
    let End::Chattering(f) = &summary.end else {
        panic!("{:?}", summary.end)
    };
    assert_eq!(f.behaviours.len(), 3);
    assert!((summary.t_end_s - 3.0).abs() < 1e-6, "{}", summary.t_end_s);
    let text = f.describe(&model);
    assert!(text.contains("more than two behaviours"), "{text}");
    // Until the corner, `a` | `b` slid from t = 1 s: x = 0, y = 1 − (t − 1)/2.
    let first = &summary.slides[0];
    assert!((first.t_start_s - 1.0).abs() < 1e-6);
    assert!((first.t_end_s - 3.0).abs() < 1e-6, "{}", first.t_end_s);
}

#[test]
fn without_slide_the_same_automaton_chatters() {
    let (_, _, summary) = run_closed(SIGN, &["x"], Options::default());
    assert!(
        matches!(summary.end, End::Chattering(_)),
        "{:?}",
        summary.end
    );
    assert!(summary.slides.is_empty());
}

/// hard_switch.ha on the paper's simulation I (the embedded scenario), as `hexa run` resolves it.
fn hard_switch(base: Options, until_s: Option<f64>) -> (Model, Summary, Vec<SlideRow>) {
    let src = std::fs::read_to_string(crate::at(format!(
        "{}/examples/findings/hard_switch.ha",
        root!()
    )))
    .unwrap();
    let config = Config::resolve(&Request {
        automaton: &src,
        default_world: true,
        until: until_s.map(|u| Setting::command_line("--until", u)),
        ..Request::default()
    })
    .unwrap();
    let (model, s) = (config.model().unwrap(), config.robot_scenario().unwrap());
    let code = compile(model, CompileOptions::default());
    let run = config.options();
    let options = Options {
        dt_s: run.dt_s,
        until_s: run.until_s,
        ..base
    };
    let mut rows = Rows::default();
    let (_, summary) = run_scenario(model, &code, s, options, &mut rows).unwrap();
    (model.clone(), summary, rows.0)
}

/// While sliding: the distance from the safety circle, and the commanded velocity as
/// α·u_ga + (1 − α)·u_oa (α, and the residual of that fit).
struct SlideRow {
    circle_m: f64,
    alpha: f64,
    residual_mps: f64,
}

#[derive(Default)]
struct Rows(Vec<SlideRow>);

impl Observer<PlantState> for Rows {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        if r.sliding.is_none() {
            return;
        }
        let v2 = |n: &str| match r.value(n) {
            Some(Value::Vec2(v)) => v,
            v => panic!("{n}: {v:?}"),
        };
        let (p, goal, obs, u) = (v2("p"), v2("goal"), v2("obstacle"), v2("velocity"));
        // The automaton's u_ga and u_oa (Table 2: v0 = 0.05, ζ = 10⁴, c = 0.5, ε = 10).
        let e_ga = [goal[0] - p[0], goal[1] - p[1]];
        let e_oa = [obs[0] - p[0], obs[1] - p[1]];
        let (nga, noa) = (e_ga[0].hypot(e_ga[1]), e_oa[0].hypot(e_oa[1]));
        let k_ga = 0.05 * (1.0 - (-1e4 * nga * nga).exp()) / nga;
        let k_oa = -(0.5 / (noa * noa + 10.0)) / noa;
        let uga = [k_ga * e_ga[0], k_ga * e_ga[1]];
        let uoa = [k_oa * e_oa[0], k_oa * e_oa[1]];
        let d = [uga[0] - uoa[0], uga[1] - uoa[1]];
        let alpha = ((u[0] - uoa[0]) * d[0] + (u[1] - uoa[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]);
        let fit = [uoa[0] + alpha * d[0], uoa[1] + alpha * d[1]];
        self.0.push(SlideRow {
            circle_m: noa - 0.2,
            alpha,
            residual_mps: (u[0] - fit[0]).hypot(u[1] - fit[1]),
        });
    }
}

#[test]
fn hard_switch_slides_along_the_safety_circle_on_a_convex_combination() {
    let (_, summary, rows) = hard_switch(sliding(), None);
    // Fig. 8's automaton on simulation I: it slides round both obstacles' safety circles, never
    // chatters, and ends the 60 s still on its way (it arrives at about 66 s).
    assert_eq!(summary.end, End::TimeLimit);
    assert!(summary.chattering.is_empty());
    assert_eq!(summary.slides.len(), 2, "{:?}", summary.slides);
    assert!(summary.slides.iter().all(|s| s.duration_s() > 10.0));
    assert!(rows.len() > 4000, "{}", rows.len());
    for r in &rows {
        assert!(
            r.circle_m.abs() < 1e-9,
            "off the circle by {} m",
            r.circle_m
        );
        assert!((-1e-9..=1.0 + 1e-9).contains(&r.alpha), "α = {}", r.alpha);
        assert!(r.residual_mps < 1e-12, "{}", r.residual_mps);
    }
    let (model, summary, _) = hard_switch(sliding(), Some(120.0));
    let End::AtRest(b) = summary.end else {
        panic!("{:?}", summary.end)
    };
    assert_eq!(model.behaviours[b.index()].name, "arrived");
}

#[test]
fn hexa_run_on_chatter_slide_names_the_mode_in_the_trace_events_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, events) = (dir.path().join("slide.csv"), dir.path().join("slide.jsonl"));
    let (code, out, err) = crate::cli::run(&[
        "run",
        "examples/findings/hard_switch.ha",
        "--on-chatter",
        "slide",
        "--quiet",
        "--format",
        "json",
        "--out",
        csv.to_str().unwrap(),
        "--events",
        events.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let slides = v["slides"].as_array().unwrap();
    assert_eq!(slides.len(), 2, "{v}");
    assert_eq!(slides[0]["mode"], "goal_attraction|avoid_obstacle");
    assert!((slides[0]["from_t"].as_f64().unwrap() - 3.127).abs() < 1e-3);
    assert_eq!(slides[0]["exit"], "left into `goal_attraction`");
    // The summary's sequence names the sliding mode where the run slides, from when it does.
    let sequence: Vec<(&str, f64)> = v["sequence"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["behaviour"].as_str().unwrap(), e["t_s"].as_f64().unwrap()))
        .collect();
    let (ga, slide) = ("goal_attraction", "goal_attraction|avoid_obstacle");
    let names: Vec<&str> = sequence.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, [ga, slide, ga, slide, ga]);
    for (k, sl) in slides.iter().enumerate() {
        assert_eq!(sequence[1 + 2 * k].1, sl["from_t"].as_f64().unwrap());
        assert_eq!(sequence[2 + 2 * k].1, sl["to_t"].as_f64().unwrap());
    }
    let trace = std::fs::read_to_string(crate::at(&csv)).unwrap();
    let sliding_rows = trace
        .lines()
        .filter(|l| l.split(',').nth(1) == Some("goal_attraction|avoid_obstacle"))
        .count();
    assert!(sliding_rows > 4000, "{sliding_rows}");
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(crate::at(&events))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let kinds: Vec<&str> = lines.iter().map(|e| e["event"].as_str().unwrap()).collect();
    assert_eq!(
        kinds,
        [
            "slide-start",
            "slide-end",
            "slide-start",
            "slide-end",
            "end"
        ]
    );
    let n = lines[0]["normal_components"].as_array().unwrap();
    // Goal attraction pushes into the circle, avoidance out of it.
    assert!(
        n[0].as_f64().unwrap() * n[1].as_f64().unwrap() < 0.0,
        "{n:?}"
    );
}

/// Slides on x = 0 from t = 0.5 s to t = 2 s, where `pos -> stop` fires.
const LEAVE: &str = "automaton leave\nvar x: real = 0.5\nvar y: real = 0\nbehaviour pos { der x = -1\n der y = 1 }\nbehaviour neg { der x = 1\n der y = 1 }\nbehaviour stop { }\ninitial pos\npos -> stop when y > 2\npos -> neg when x < 0\nneg -> pos when x > 0\n";

#[test]
fn a_sliding_mode_ends_where_another_edge_holds_and_that_edge_fires() {
    // Sliding on x = 0 from t = 0.5 s while y = t grows; `pos -> stop when y > 2` holds from
    // t = 2 s: the mode ends there, the edge fires, and `stop` is at rest.
    let src = LEAVE;
    let options = Options {
        until_s: 5.0,
        ..sliding()
    };
    let (model, keep, summary) = run_closed(src, &["x", "y"], options);
    let End::AtRest(b) = summary.end else {
        panic!("{:?}", summary.end)
    };
    assert_eq!(model.behaviours[b.index()].name, "stop");
    let sl = &summary.slides[0];
    assert!((sl.t_start_s - 0.5).abs() < 1e-6);
    assert!((sl.t_end_s - 2.0).abs() < 1e-6, "{}", sl.t_end_s);
    assert!(
        matches!(sl.exit, SlideExit::Edge(e) if model.edge_label(e) == "pos -> stop"),
        "{:?}",
        sl.exit
    );
    // The one transition, at the slide's end; at rest from there (the run ends on the grid).
    assert_eq!(keep.transitions.len(), 1);
    assert!(
        (keep.transitions[0] - 2.0).abs() < 1e-6,
        "{:?}",
        keep.transitions
    );
    let (_, _, last) = keep.rows.last().unwrap();
    assert!(
        last[0].abs() < 1e-9 && (last[1] - 2.0).abs() < 1e-6,
        "{last:?}"
    );
}

/// The modes a run of `src` entered, by name, and when.
fn sequence_of(src: &str, until_s: f64) -> Vec<(String, f64)> {
    let model = model_of(src);
    let code = compile(&model, CompileOptions::default());
    let options = Options {
        until_s,
        ..sliding()
    };
    let mut seq = Sequence::new(model.initial, 0.0);
    Executor::new(&model, &code, &NoPlant, (), options)
        .expect("options")
        .run(&mut seq);
    seq.head()
        .iter()
        .map(|(m, t)| (m.name(&model), *t))
        .collect()
}

#[test]
fn the_mode_sequence_names_the_sliding_mode_and_how_it_ended() {
    // Times within 1e-6 s of the closed forms.
    let close = |seq: &[(String, f64)], want: &[(&str, f64)]| {
        assert_eq!(seq.len(), want.len(), "{seq:?}");
        for ((n, t), (wn, wt)) in seq.iter().zip(want) {
            assert_eq!(n, wn, "{seq:?}");
            assert!((t - wt).abs() < 1e-6, "{seq:?}");
        }
    };
    // Into B (a transition), by another edge (a transition from A), and to the run's end.
    close(
        &sequence_of(ENDS, 3.0),
        &[("pos", 0.0), ("pos|neg", 0.5), ("neg", 2.0)],
    );
    close(
        &sequence_of(LEAVE, 5.0),
        &[("pos", 0.0), ("pos|neg", 0.5), ("stop", 2.0)],
    );
    close(&sequence_of(SIGN, 2.0), &[("pos", 0.0), ("pos|neg", 0.7)]);
}
