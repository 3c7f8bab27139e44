//! Robot runs: the paper's scenarios end to end, the hexapod's invariants along a run, and the
//! `hexa run` command's files.

use super::exec::model_of;
use crate::cli::run as hexa;
use hexa::config::{Config, Request};
use hexa::exec::{End, Event, Observer, Options, Record};
use hexa::sim::{run_scenario, PlantState};
use hexa_core::ir::{compile, CompileOptions};
use hexa_core::sema::model::{Model, Value};

fn root(rel: &str) -> String {
    format!("{}/{rel}", root!())
}

/// The configuration of navigation.ha on an example scenario, as `hexa run` resolves it.
fn config(name: &str) -> Config {
    let text = std::fs::read_to_string(crate::at(root(&format!("examples/scenarios/{name}.toml"))))
        .unwrap();
    let src = std::fs::read_to_string(crate::at(root("automata/navigation.ha"))).unwrap();
    let config = Config::resolve(&Request {
        automaton: &src,
        scenario: Some(&text),
        default_world: true,
        ..Request::default()
    })
    .unwrap();
    assert!(
        !config.loaded.has_errors(),
        "{:?}",
        config.loaded.diagnostics
    );
    assert!(config.problems.is_empty(), "{:?}", config.problems);
    config
}

/// Checks the hexapod's invariants at every row and keeps the behaviour sequence.
struct Watch {
    l_m: f64,
    /// Where each foot touched down, while it is in contact.
    stance: [Option<[f64; 3]>; 6],
    max_slip_m: f64,
    max_l_error_m: f64,
    rows: usize,
    sequence: Vec<String>,
    names: Vec<String>,
    chattering: bool,
}

impl Watch {
    fn new(model: &Model, l_m: f64) -> Watch {
        Watch {
            l_m,
            stance: [None; 6],
            max_slip_m: 0.0,
            max_l_error_m: 0.0,
            rows: 0,
            sequence: vec![model.behaviours[model.initial.index()].name.clone()],
            names: model.behaviours.iter().map(|b| b.name.clone()).collect(),
            chattering: false,
        }
    }
}

impl Observer<PlantState> for Watch {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        self.rows += 1;
        let st = &r.plant.robot;
        for leg in 0..6 {
            let f = st.feet_global[leg];
            let f = [f.x, f.y, f.z];
            if st.contacts[leg] {
                match self.stance[leg] {
                    Some(p) => {
                        let d =
                            ((f[0] - p[0]).powi(2) + (f[1] - p[1]).powi(2) + (f[2] - p[2]).powi(2))
                                .sqrt();
                        self.max_slip_m = self.max_slip_m.max(d);
                    }
                    None => self.stance[leg] = Some(f),
                }
            } else {
                self.stance[leg] = None;
            }
        }
        // The reference point (the input `p`) sits L ahead of the CoG along the heading
        // (−sin θ, cos θ).
        let pose = st.pose;
        let ahead = [
            pose.x_m - self.l_m * pose.theta_rad.sin(),
            pose.y_m + self.l_m * pose.theta_rad.cos(),
        ];
        let Some(Value::Vec2(p)) = r.value("p") else {
            panic!("the automaton reads no vec2 `p`")
        };
        let err = (p[0] - ahead[0]).hypot(p[1] - ahead[1]);
        self.max_l_error_m = self.max_l_error_m.max(err);
    }
    fn event(&mut self, e: &Event) {
        match e {
            Event::Transition(t) => self.sequence.push(self.names[t.to.index()].clone()),
            Event::Chattering(_) => self.chattering = true,
            _ => {}
        }
    }
}

fn run(name: &str) -> (Watch, hexa::exec::Summary) {
    run_with(name, Options::default())
}

fn run_with(name: &str, base: Options) -> (Watch, hexa::exec::Summary) {
    let config = config(name);
    let (model, s) = (config.model().unwrap(), config.robot_scenario().unwrap());
    let code = compile(model, CompileOptions::default());
    let mut watch = Watch::new(model, s.robot.reference_offset);
    let run = config.options();
    let options = Options {
        dt_s: run.dt_s,
        until_s: run.until_s,
        ..base
    };
    let (_, summary) = run_scenario(model, &code, s, options, &mut watch).unwrap();
    (watch, summary)
}

fn assert_arrived(name: &str, w: &Watch, s: &hexa::exec::Summary, sequence: &[&str]) {
    assert!(
        matches!(s.end, End::AtRest(_)),
        "{name}: ended {:?} after {:?}",
        s.end,
        w.sequence
    );
    assert_eq!(w.sequence, sequence, "{name}");
    assert!(!w.chattering, "{name}");
    assert!(s.stall.is_none(), "{name}: {:?}", s.stall);
    // Stance feet never slip: a foot in contact keeps its touch-down point (global frame).
    assert!(
        w.max_slip_m < 1e-9,
        "{name}: a stance foot moved {} m",
        w.max_slip_m
    );
    // The reference point stays at distance L ahead of the CoG.
    assert!(
        w.max_l_error_m < 1e-12,
        "{name}: reference point off by {} m",
        w.max_l_error_m
    );
    assert!(w.rows > 100);
}

#[test]
fn sim1_shows_the_papers_sequence_and_arrives() {
    let (w, s) = run("sim1");
    assert_arrived(
        "sim1",
        &w,
        &s,
        &[
            "goal_attraction",
            "follow_cw",
            "goal_attraction",
            "follow_ccw",
            "goal_attraction",
            "arrived",
        ],
    );
}

#[test]
fn sim2_turns_round_follows_the_u_and_arrives() {
    let (w, s) = run("sim2");
    assert_arrived(
        "sim2",
        &w,
        &s,
        &[
            "goal_attraction",
            "follow_ccw",
            "goal_attraction",
            "arrived",
        ],
    );
}

#[test]
fn deadlock_and_maze_reach_their_goals() {
    let (w, s) = run("deadlock");
    assert_arrived(
        "deadlock",
        &w,
        &s,
        // Straight at a wall point: boundary following at once (before navigation.ha wrote
        // the second edge's test as the first's complement, neither held by a rounding and the
        // robot went on to `too_close` and obstacle avoidance first).
        &[
            "goal_attraction",
            "follow_ccw",
            "goal_attraction",
            "arrived",
        ],
    );
    let (w, s) = run("maze");
    assert_arrived(
        "maze",
        &w,
        &s,
        &[
            "goal_attraction",
            "follow_ccw",
            "goal_attraction",
            "follow_cw",
            "goal_attraction",
            "arrived",
        ],
    );
}

#[test]
fn navigation_raises_no_stall_on_the_scenarios_even_with_a_short_window() {
    // The robot moves at every step until it arrives: two switches within 1 s with nothing
    // moving (to 10⁻⁶) is already too much for it.
    let mut options = Options::default();
    options.stall.switches = 2;
    options.stall.window_s = 1.0;
    for name in ["sim1", "sim2", "deadlock", "maze"] {
        let (w, s) = run_with(name, options);
        assert!(matches!(s.end, End::AtRest(_)), "{name}: {:?}", s.end);
        assert!(
            s.stall.is_none(),
            "{name}: {:?} after {:?}",
            s.stall,
            w.sequence
        );
    }
}

#[test]
fn hard_switch_chatters_on_the_safety_circle_and_navigation_does_not() {
    let (code, out, err) = hexa(&[
        "run",
        "examples/findings/hard_switch.ha",
        "--quiet",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["end"]["kind"], "chattering");
    let end = v["end"]["message"].as_str().unwrap();
    assert!(end.starts_with("chattering"), "{end}");
    assert!(
        end.contains("goal_attraction") && end.contains("avoid_obstacle"),
        "{end}"
    );
    let (code, out, err) = hexa(&[
        "run",
        "automata/navigation.ha",
        "--quiet",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["findings"].as_array().unwrap().is_empty(), "{v}");
}

#[test]
fn the_trace_and_the_events_round_trip() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let csv_path = dir.join("sim1.csv");
    let events_path = dir.join("sim1.jsonl");
    let plot = dir.join("sim1.svg");
    let series = dir.join("sim1-series.svg");
    let (code, out, err) = hexa(&[
        "run",
        "automata/navigation.ha",
        "--quiet",
        "--format",
        "json",
        "--out",
        csv_path.to_str().unwrap(),
        "--events",
        events_path.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--plot-series",
        series.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    let mut reader = csv::Reader::from_path(&csv_path).unwrap();
    let headers = reader.headers().unwrap().clone();
    assert_eq!(&headers[0], "t_s");
    for unit in [
        "cog_x_m",
        "theta_rad",
        "v_mps",
        "leg6_gamma_rad",
        "margin_m",
    ] {
        assert!(headers.iter().any(|h| h == unit), "{unit}: {headers:?}");
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    // One row per step, plus the initial state.
    assert_eq!(rows.len() as u64, summary["steps"].as_u64().unwrap() + 1);
    let last = rows.last().unwrap();
    let t_last: f64 = last[0].parse().unwrap();
    assert!((t_last - summary["t_end"].as_f64().unwrap()).abs() < 1e-9);
    assert_eq!(&last[1], "arrived");
    for row in &rows {
        for (h, field) in headers.iter().zip(row.iter()) {
            if h != "behaviour" {
                let x: f64 = field.parse().unwrap_or_else(|_| panic!("{h} = {field}"));
                assert!(x.is_finite(), "{h} = {field}");
            }
        }
    }
    let events: Vec<serde_json::Value> = std::fs::read_to_string(crate::at(&events_path))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let transitions: Vec<&serde_json::Value> = events
        .iter()
        .filter(|e| e["event"] == "transition")
        .collect();
    assert_eq!(transitions.len(), 5);
    assert_eq!(
        transitions[0]["guard"],
        "on_boundary and blocked and dot(u_cw, u_ga) > 0"
    );
    assert_eq!(events.last().unwrap()["event"], "end");
    // The behaviour column changes exactly at the transitions, in order.
    let mut changes = Vec::new();
    for w in rows.windows(2) {
        if w[0][1] != w[1][1] {
            changes.push(w[1][1].to_string());
        }
    }
    let targets: Vec<String> = transitions
        .iter()
        .map(|e| e["to"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(changes, targets);
    for svg in [&plot, &series] {
        let text = std::fs::read_to_string(crate::at(svg)).unwrap();
        assert!(text.starts_with("<svg") && !text.contains("NaN"));
    }
}

#[test]
fn a_failed_run_keeps_its_rows_and_ends_its_events_with_the_error() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let src = dir.join("trap.ha");
    std::fs::write(
        &src,
        "automaton trap\nvar x: real = 1\nbehaviour a { der x = -1 }\nbehaviour b { der x = sqrt(x) }\ninitial a\na -> b when x < -0.5\n",
    )
    .unwrap();
    let csv_path = dir.join("trap.csv");
    let events_path = dir.join("trap.jsonl");
    let (code, _, err) = hexa(&[
        "run",
        src.to_str().unwrap(),
        "--quiet",
        "--out",
        csv_path.to_str().unwrap(),
        "--events",
        events_path.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    let rows: Vec<csv::StringRecord> = csv::Reader::from_path(&csv_path)
        .unwrap()
        .records()
        .map(|r| r.unwrap())
        .collect();
    assert_eq!(
        rows.len(),
        151,
        "the rows of t = 0 to 1.49 s, before the failure, are kept, and the last state"
    );
    // The last row is the state the failing flow started from: `b` just entered, between
    // grid points, x = -0.5 (to the bisection's 1e-9 s).
    let last = rows.last().unwrap();
    let t: f64 = last[0].parse().unwrap();
    assert!(t > 1.49 && t < 1.5 + 1e-6, "{last:?}");
    assert_eq!(&last[1], "b");
    assert!(
        (last[2].parse::<f64>().unwrap() + 0.5).abs() < 1e-6,
        "{last:?}"
    );
    let text = std::fs::read_to_string(crate::at(&events_path)).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert_eq!(last["event"], "error");
    assert_eq!(last["code"], "undefined-value");
    let msg = last["message"].as_str().unwrap();
    assert!(
        msg.contains("der x") && msg.contains("`b`") && msg.contains("t = 1.5"),
        "{msg}"
    );
}

#[test]
fn the_compiled_navigation_step_matches_a_direct_evaluation() {
    // The compiled outputs agree with the closed-form controllers of Eq. 16 and 18.
    let model =
        model_of(&std::fs::read_to_string(crate::at(root("automata/navigation.ha"))).unwrap());
    let code = compile(&model, CompileOptions::default());
    let mut frame = vec![0.0; code.frame_len];
    let slot = |name: &str| {
        code.layout.input[model.inputs.iter().position(|i| i.name == name).unwrap()] as usize
    };
    let (p, goal, obstacle): ([f64; 2], [f64; 2], [f64; 2]) =
        ([0.1, 0.2], [0.0, 1.4], [0.05, 0.45]);
    frame[slot("p")..slot("p") + 2].copy_from_slice(&p);
    frame[slot("goal")..slot("goal") + 2].copy_from_slice(&goal);
    frame[slot("obstacle")..slot("obstacle") + 2].copy_from_slice(&obstacle);
    frame[slot("sensed")] = 1.0;
    for (name, expect) in [
        ("goal_attraction", {
            let e = [goal[0] - p[0], goal[1] - p[1]];
            let n = e[0].hypot(e[1]);
            let k = 0.05 * (1.0 - (-10000.0 * n * n).exp()) / n;
            [k * e[0], k * e[1]]
        }),
        ("avoid_obstacle", {
            let e = [obstacle[0] - p[0], obstacle[1] - p[1]];
            let n = e[0].hypot(e[1]);
            let k = -(0.5 / (n * n + 10.0)) / n;
            [k * e[0], k * e[1]]
        }),
    ] {
        let b = &code.behaviours[model.behaviour_named(name).unwrap().index()];
        b.flows.run(&mut frame).unwrap();
        let out = b.outputs[0].slot as usize;
        for k in 0..2 {
            assert!(
                (frame[out + k] - expect[k]).abs() < 1e-15,
                "{name}: {} vs {}",
                frame[out + k],
                expect[k]
            );
        }
    }
}

#[test]
fn an_overflowing_state_ends_hexa_run_with_an_error_not_a_time_limit() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let src = dir.join("big.ha");
    std::fs::write(
        &src,
        "automaton big\nvar x: real = 0\nbehaviour a { der x = 1e308 }\ninitial a\n",
    )
    .unwrap();
    let events = dir.join("big.jsonl");
    let (code, out, err) = hexa(&[
        "run",
        src.to_str().unwrap(),
        "--quiet",
        "--format",
        "json",
        "--events",
        events.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["error"]["code"], "undefined-value", "{v}");
    let msg = v["error"]["message"].as_str().unwrap();
    assert!(
        msg.contains("`x`") && msg.contains("`a`") && msg.contains("t = 1.800000 s"),
        "{msg}"
    );
    let text = std::fs::read_to_string(crate::at(&events)).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert_eq!(last["event"], "error");
}

#[test]
fn a_command_that_overflows_eq_27_is_a_robot_error_not_a_standstill() {
    // 1e308 m/s over L = 0.1 m is an infinite turn rate; the limiter would stop the robot.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let src = dir.join("fast.ha");
    std::fs::write(
        &src,
        "automaton fast\ninput p: vec2 from robot.reference\noutput velocity: vec2 to robot.reference_velocity\nbehaviour go { velocity = [1e308, 1e308] }\ninitial go\n",
    )
    .unwrap();
    let (code, out, err) = hexa(&["run", src.to_str().unwrap(), "--quiet", "--format", "json"]);
    assert_eq!(code, 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["error"]["code"], "robot", "{v}");
    let msg = v["error"]["message"].as_str().unwrap();
    assert!(
        msg.contains("Eq. 27") && msg.contains("[1e308, 1e308]") && msg.contains("inf"),
        "{msg}"
    );
}

/// The closest approach `StatsObserver` keeps without a query at every row against the least
/// of a query at every row: exactly equal, on the four scenarios.
#[test]
fn the_closest_approach_is_the_least_distance_of_every_row() {
    struct Exact<'p> {
        plant: &'p hexa::sim::RobotPlant,
        reference: f64,
        cog: f64,
    }
    impl Observer<PlantState> for Exact<'_> {
        fn record(&mut self, r: &Record<'_, PlantState>) {
            let pose = r.plant.robot.pose;
            let reference = self.plant.reference_global(r.plant);
            if let Some(d) = self.plant.map.nearest_distance(reference) {
                self.reference = self.reference.min(d);
            }
            if let Some(d) = self.plant.map.nearest_distance([pose.x_m, pose.y_m]) {
                self.cog = self.cog.min(d);
            }
        }
    }
    for name in ["sim1", "sim2", "deadlock", "maze"] {
        let config = config(name);
        let model = config.model().unwrap();
        let code = compile(model, CompileOptions::default());
        let options = config.options();
        let s = config.robot_scenario().unwrap();
        let (plant, state) = hexa::sim::prepare(s, options.dt_s).unwrap();
        let mut stats = hexa::sim::stats::StatsObserver::new(&plant);
        let mut exact = Exact {
            plant: &plant,
            reference: f64::INFINITY,
            cog: f64::INFINITY,
        };
        let ex = hexa::exec::Executor::new(model, &code, &plant, state, options).unwrap();
        ex.run(&mut (&mut stats, &mut exact));
        assert_eq!(stats.stats.closest_reference_m, exact.reference, "{name}");
        assert_eq!(stats.stats.closest_cog_m, exact.cog, "{name}");
        assert!(exact.reference.is_finite(), "{name}");
    }
}
