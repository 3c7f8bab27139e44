//! The executor as others embed it: a plant of one's own (ports by their ids in its table,
//! errors of the interface), observers reading values by name, runs that start from a given
//! state; and plants that declare ports of their own, which automata are checked and run
//! against.

use super::exec::model_of;
use hexa::exec::{
    End, Event, ExecError, Executor, Handle, Inputs, NoPlant, Observer, Options, Outputs, Plant,
    PlantError, Record, SetupError, StartState, StateError,
};
use hexa::sim::ports::{self as hexapod, GOAL, OBSTACLE, REFERENCE, REFERENCE_VELOCITY};
use hexa::{Motion, PortDecl, PortTable};
use hexa_core::ir::{compile, CompileOptions, Compiled};
use hexa_core::sema::model::{BehaviourId, Model, Value};
use hexa_syntax::ast::Type;
use std::sync::Arc;

/// A point that moves with the commanded velocity, held over each interval (exact for a held
/// command), toward a fixed goal.
struct Point {
    goal: [f64; 2],
}

impl Plant for Point {
    type State = [f64; 2];
    fn ports(&self) -> &PortTable {
        hexapod::hexapod()
    }
    fn sense(&self, p: &mut [f64; 2], inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        inputs.fill(|port| match port {
            REFERENCE => Some(Value::Vec2(*p)),
            GOAL => Some(Value::Vec2(self.goal)),
            _ => None,
        })
    }
    fn advance(
        &self,
        p: &[f64; 2],
        dt_s: f64,
        outputs: &Outputs<'_>,
    ) -> Result<[f64; 2], PlantError> {
        let v = outputs.vec2(REFERENCE_VELOCITY).unwrap_or([0.0, 0.0]);
        Ok([p[0] + dt_s * v[0], p[1] + dt_s * v[1]])
    }
}

const SEEK: &str = "automaton seek
param k = 1
input p: vec2 from robot.reference
input goal: vec2 from scenario.goal
output velocity: vec2 to robot.reference_velocity
var travelled: real = 0
behaviour far { velocity = k * (goal - p)
  der travelled = norm(k * (goal - p)) }
behaviour near { velocity = k * (goal - p)
  der travelled = norm(k * (goal - p)) }
initial far
far -> near when norm(goal - p) < 0.5
";

fn seek() -> (Model, Compiled) {
    let model = model_of(SEEK);
    let code = compile(&model, CompileOptions::default());
    (model, code)
}

/// Keeps each row's time, behaviour, `p` (by a handle found once), the velocity sent (by port)
/// and the transitions.
struct Rows {
    p: Handle,
    rows: Vec<(f64, BehaviourId, [f64; 2], [f64; 2])>,
    transitions: Vec<f64>,
}

impl<S> Observer<S> for Rows {
    fn record(&mut self, r: &Record<'_, S>) {
        let Value::Vec2(p) = r.get(self.p) else {
            panic!("p is a vec2")
        };
        let v = r
            .outputs()
            .vec2(REFERENCE_VELOCITY)
            .expect("the automaton sends a velocity");
        self.rows.push((r.t_s, r.behaviour, p, v));
    }
    fn event(&mut self, e: &Event) {
        if let Event::Transition(t) = e {
            self.transitions.push(t.t_s);
        }
    }
}

#[test]
fn a_plant_of_ones_own_drives_an_automaton_by_port_and_the_switch_is_where_the_closed_form_says() {
    let (model, code) = seek();
    let plant = Point { goal: [3.0, 4.0] };
    let options = Options {
        until_s: 3.0,
        ..Options::default()
    };
    let ex = Executor::new(&model, &code, &plant, [0.0, 0.0], options).unwrap();
    let mut rows = Rows {
        p: Handle::find(&model, &code, "p").unwrap(),
        rows: Vec::new(),
        transitions: Vec::new(),
    };
    let summary = ex.run(&mut rows);
    assert_eq!(summary.end, End::TimeLimit);
    // With the velocity k (goal − p) held over each step, the distance to the goal shrinks by
    // (1 − k dt) per step, and within a step linearly: d(s) = d_n (1 − k s). It crosses 0.5 m
    // in the step where d_n ≥ 0.5 > d_{n+1}, at s = (1 − 0.5 / d_n) / k.
    let (k, dt) = (1.0, 0.01);
    let mut d = 5.0f64;
    let mut n = 0;
    while d * (1.0 - k * dt) >= 0.5 {
        d *= 1.0 - k * dt;
        n += 1;
    }
    let expected = n as f64 * dt + (1.0 - 0.5 / d) / k;
    assert_eq!(rows.transitions.len(), 1, "{:?}", rows.transitions);
    assert!(
        (rows.transitions[0] - expected).abs() < 1e-6,
        "the switch at {} s, the closed form {expected} s",
        rows.transitions[0]
    );
    // Every row: what the plant sensed (p, by its handle) and what the automaton sent (by port).
    for (t, _, p, v) in &rows.rows {
        let want = [k * (3.0 - p[0]), k * (4.0 - p[1])];
        assert!(
            (v[0] - want[0]).abs() < 1e-12 && (v[1] - want[1]).abs() < 1e-12,
            "t = {t}: sent {v:?}, k (goal − p) = {want:?}"
        );
    }
    let after: Vec<_> = rows.rows.iter().filter(|r| r.0 > expected).collect();
    assert!(after
        .iter()
        .all(|r| model.behaviours[r.1.index()].name == "near"));
}

#[test]
fn a_record_reads_inputs_outputs_and_variables_by_name() {
    let (model, code) = seek();
    let plant = Point { goal: [3.0, 4.0] };
    struct ByName(Vec<String>);
    impl Observer<[f64; 2]> for ByName {
        fn record(&mut self, r: &Record<'_, [f64; 2]>) {
            if !self.0.is_empty() {
                return;
            }
            for name in ["p", "goal", "velocity", "travelled", "k", "nothing"] {
                self.0.push(format!("{name} = {:?}", r.value(name)));
            }
        }
    }
    let mut seen = ByName(Vec::new());
    let options = Options {
        until_s: 0.5,
        ..Options::default()
    };
    Executor::new(&model, &code, &plant, [1.0, 2.0], options)
        .unwrap()
        .run(&mut seen);
    // The first row, at t = 0: p from the plant, the velocity k (goal − p), the variable's
    // initial value; a parameter or an unknown name is no value of the run.
    assert_eq!(
        seen.0,
        [
            "p = Some(Vec2([1.0, 2.0]))",
            "goal = Some(Vec2([3.0, 4.0]))",
            "velocity = Some(Vec2([2.0, 2.0]))",
            "travelled = Some(Real(0.0))",
            "k = None",
            "nothing = None",
        ]
    );
    let h = Handle::find(&model, &code, "velocity").unwrap();
    assert_eq!((h.ty(), h.width()), (Type::Vec2, 2));
}

/// A plant around another that adds a bias to one port: it reads what the inner plant sensed
/// and sets it again (as a study's sensor noise would).
struct Biased<'p> {
    inner: &'p Point,
    bias: [f64; 2],
}

impl Plant for Biased<'_> {
    type State = [f64; 2];
    fn ports(&self) -> &PortTable {
        self.inner.ports()
    }
    fn sense(&self, p: &mut [f64; 2], inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        self.inner.sense(p, inputs)?;
        if let Some(Value::Vec2(g)) = inputs.get(GOAL) {
            let biased = [g[0] + self.bias[0], g[1] + self.bias[1]];
            inputs.set(GOAL, Value::Vec2(biased))?;
        }
        Ok(())
    }
    fn advance(&self, p: &[f64; 2], dt_s: f64, o: &Outputs<'_>) -> Result<[f64; 2], PlantError> {
        self.inner.advance(p, dt_s, o)
    }
}

#[test]
fn a_plant_can_wrap_another_and_change_what_it_sensed() {
    let (model, code) = seek();
    let inner = Point { goal: [3.0, 4.0] };
    let plant = Biased {
        inner: &inner,
        bias: [-3.0, -4.0],
    };
    let options = Options {
        until_s: 20.0,
        ..Options::default()
    };
    let mut rows = Rows {
        p: Handle::find(&model, &code, "p").unwrap(),
        rows: Vec::new(),
        transitions: Vec::new(),
    };
    Executor::new(&model, &code, &plant, [1.0, 1.0], options)
        .unwrap()
        .run(&mut rows);
    // The automaton sees the goal at the origin and goes there.
    let (_, _, p, _) = rows.rows.last().unwrap();
    assert!(p[0].hypot(p[1]) < 1e-6, "{p:?}");
}

/// A plant's own error type.
#[derive(Debug, PartialEq)]
struct MotorOff;

impl std::fmt::Display for MotorOff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the motor is off")
    }
}

impl std::error::Error for MotorOff {}

/// A plant that gives what it is told to, wrongly.
struct Wrong(fn(&mut Inputs<'_>) -> Result<(), PlantError>);

impl Plant for Wrong {
    type State = ();
    fn ports(&self) -> &PortTable {
        hexapod::hexapod()
    }
    fn sense(&self, _: &mut (), inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        (self.0)(inputs)
    }
    fn advance(&self, _: &(), _: f64, _: &Outputs<'_>) -> Result<(), PlantError> {
        Err(PlantError::plant(MotorOff))
    }
}

#[test]
fn a_plant_that_gives_no_value_or_a_wrong_one_or_fails_stops_the_run_with_a_typed_error() {
    let (model, code) = seek();
    let run = |plant: &Wrong| {
        let ex = Executor::new(&model, &code, plant, (), Options::default()).unwrap();
        let summary = ex.run(&mut hexa::exec::Discard);
        match summary.end {
            End::Error(ExecError::Plant { t_s, error, .. }) => (t_s, error),
            other => panic!("expected a plant error, got {other:?}"),
        }
    };
    // Nothing sensed: the first port the automaton reads is missing, at t = 0.
    let (t, e) = run(&Wrong(|_| Ok(())));
    assert_eq!(t, 0.0);
    assert_eq!(
        e,
        PlantError::MissingInput {
            port: "robot.reference".into()
        }
    );
    // `fill` with a port the plant does not have.
    let (_, e) = run(&Wrong(|i| {
        i.fill(|port| (port == REFERENCE).then_some(Value::Vec2([0.0; 2])))
    }));
    assert_eq!(
        e,
        PlantError::MissingInput {
            port: "scenario.goal".into()
        }
    );
    // A real for a vec2 port.
    let (_, e) = run(&Wrong(|i| i.set(GOAL, Value::Real(1.0))));
    assert_eq!(
        e.to_string(),
        "the plant gives `scenario.goal` a real, but the port carries a vec2"
    );
    // An id past the table's end.
    // (Its length from the table, so that a port added to the hexapod does not move the test.)
    let len = hexapod::hexapod().len();
    let (_, e) = run(&Wrong(|i| {
        let past = u32::try_from(hexapod::hexapod().len()).unwrap();
        i.set(hexa::PortId::new(past), Value::Real(1.0))
    }));
    assert_eq!(e, PlantError::NoSuchPort { index: len, len });
    // Sensing works; the step fails in the plant's own words, after the first step's flow.
    let (t, e) = run(&Wrong(|i| {
        i.set(REFERENCE, Value::Vec2([0.0; 2]))?;
        i.set(GOAL, Value::Vec2([1.0; 2]))?;
        // A port the automaton does not read is left alone.
        i.set(hexapod::DETECTED, Value::Bool(true))
    }));
    assert_eq!((t, e.to_string()), (0.01, "the motor is off".to_string()));
    // The plant's own error comes back as its own type.
    assert_eq!(e.downcast_ref::<MotorOff>(), Some(&MotorOff));
    // A closed automaton's plant has no ports: an automaton that reads one is refused.
    let Err(SetupError::Ports(e)) = Executor::new(&model, &code, &NoPlant, (), Options::default())
    else {
        panic!("an automaton of the hexapod's ports ran with no plant")
    };
    assert_eq!(
        e.to_string(),
        "`seek` was checked against the ports of the hexapod, and the plant's ports are another table, the plant of a closed automaton's: check it against its plant's table"
    );
}

fn ball() -> (Model, Compiled) {
    let src = std::fs::read_to_string(crate::at(concat!(
        root!(),
        "/examples/findings/bouncing_ball.ha"
    )))
    .unwrap();
    let model = model_of(&src);
    let code = compile(&model, CompileOptions::default());
    (model, code)
}

/// Keeps the transition times and the rows' times and heights.
#[derive(Default)]
struct Ball {
    h: Option<Handle>,
    rows: Vec<(f64, f64)>,
    bounces: Vec<f64>,
}

impl Observer<()> for Ball {
    fn record(&mut self, r: &Record<'_, ()>) {
        let h = self.h.expect("a handle for h");
        let Value::Real(x) = r.get(h) else {
            panic!("h is a real")
        };
        self.rows.push((r.t_s, x));
    }
    fn event(&mut self, e: &Event) {
        if let Event::Transition(t) = e {
            self.bounces.push(t.t_s);
        }
    }
}

#[test]
fn a_run_from_a_given_state_starts_there_and_follows_the_closed_form() {
    let (model, code) = ball();
    let fall = model.behaviour_named("fall").unwrap();
    // Dropped from 2 m at rest at t = 5 s: the first bounce at 5 + √(2 h / g).
    let start = StartState {
        behaviour: fall,
        vars: vec![Value::Real(2.0), Value::Real(0.0)],
        t_s: 5.0,
        dwell_s: 0.0,
        plant: (),
    };
    let options = Options {
        until_s: 6.0,
        ..Options::default()
    };
    let ex = Executor::from_state(&model, &code, &NoPlant, start, options).unwrap();
    let mut ball = Ball {
        h: Handle::find(&model, &code, "h"),
        ..Ball::default()
    };
    let summary = ex.run(&mut ball);
    assert_eq!(summary.end, End::TimeLimit);
    let g = 9.81f64;
    let first = 5.0 + (2.0 * 2.0 / g).sqrt();
    assert!(
        (ball.bounces[0] - first).abs() < 1e-6,
        "{:?} against {first}",
        ball.bounces
    );
    // Rows from the start on, on its grid: 5 s + k dt, up to the limit.
    assert_eq!(ball.rows.len(), 101);
    for (k, (t, h)) in ball.rows.iter().enumerate() {
        assert!(
            (t - (5.0 + k as f64 * 0.01)).abs() < 1e-12,
            "row {k} at {t}"
        );
        if *t < first {
            let s = t - 5.0;
            assert!((h - (2.0 - 0.5 * g * s * s)).abs() < 1e-9, "h({t}) = {h}");
        }
    }
}

#[test]
fn a_run_from_a_state_another_run_reached_goes_on_as_that_run_does() {
    // The seek automaton from where a run was at t = 1 s (behaviour, variables, time, dwell and
    // the plant's state, all from that row): the rest of both runs agree.
    let (model, code) = seek();
    let plant = Point { goal: [3.0, 4.0] };
    let options = Options {
        until_s: 4.0,
        ..Options::default()
    };
    struct Keep {
        travelled: Handle,
        rows: Vec<(f64, f64, BehaviourId, [f64; 2], f64)>,
    }
    impl Observer<[f64; 2]> for Keep {
        fn record(&mut self, r: &Record<'_, [f64; 2]>) {
            let Value::Real(x) = r.get(self.travelled) else {
                panic!("a real")
            };
            self.rows.push((r.t_s, r.dwell_s, r.behaviour, *r.plant, x));
        }
    }
    let travelled = Handle::find(&model, &code, "travelled").unwrap();
    let mut whole = Keep {
        travelled,
        rows: Vec::new(),
    };
    Executor::new(&model, &code, &plant, [0.0, 0.0], options)
        .unwrap()
        .run(&mut whole);
    let at = whole.rows.iter().position(|r| r.0 >= 1.0 - 1e-9).unwrap();
    let (t, dwell, b, p, x) = whole.rows[at];
    let start = StartState {
        behaviour: b,
        vars: vec![Value::Real(x)],
        t_s: t,
        dwell_s: dwell,
        plant: p,
    };
    let mut rest = Keep {
        travelled,
        rows: Vec::new(),
    };
    Executor::from_state(&model, &code, &plant, start, options)
        .unwrap()
        .run(&mut rest);
    assert_eq!(rest.rows.len(), whole.rows.len() - at);
    for (a, b) in whole.rows[at..].iter().zip(&rest.rows) {
        // The grids are t0 + k dt and (k0 + k) dt: equal to rounding.
        assert!((a.0 - b.0).abs() < 1e-12, "{a:?} {b:?}");
        assert_eq!(a.2, b.2, "{a:?} {b:?}");
        assert!((a.3[0] - b.3[0]).abs() < 1e-9 && (a.3[1] - b.3[1]).abs() < 1e-9);
        assert!((a.4 - b.4).abs() < 1e-9, "{a:?} {b:?}");
    }
}

#[test]
fn a_start_state_that_does_not_fit_the_automaton_is_refused_and_a_nan_in_it_fails_at_its_start() {
    let (model, code) = ball();
    let fall = model.behaviour_named("fall").unwrap();
    let state = |vars: Vec<Value>, b: u32, t_s: f64| StartState {
        behaviour: BehaviourId(b),
        vars,
        t_s,
        dwell_s: 0.0,
        plant: (),
    };
    let refuse = |s: StartState<()>| {
        Executor::from_state(&model, &code, &NoPlant, s, Options::default())
            .err()
            .expect("refused")
    };
    let ok = vec![Value::Real(1.0), Value::Real(0.0)];
    assert_eq!(
        refuse(state(ok.clone(), 7, 0.0)),
        StateError::Behaviour { index: 7, count: 1 }
    );
    assert_eq!(
        refuse(state(vec![Value::Real(1.0)], fall.0, 0.0)),
        StateError::VarCount {
            expected: 2,
            got: 1
        }
    );
    let e = refuse(state(
        vec![Value::Real(1.0), Value::Bool(true)],
        fall.0,
        0.0,
    ));
    assert_eq!(
        e.to_string(),
        "the start state gives variable `v` a bool; it is a real"
    );
    assert!(matches!(
        refuse(state(ok.clone(), fall.0, f64::NAN)),
        StateError::Time { .. }
    ));
    assert!(matches!(
        refuse(state(ok.clone(), fall.0, -1.0)),
        StateError::Time { .. }
    ));
    let bad_options = Options {
        dt_s: 0.0,
        ..Options::default()
    };
    assert!(matches!(
        Executor::from_state(&model, &code, &NoPlant, state(ok, fall.0, 0.0), bad_options),
        Err(StateError::Options(_))
    ));
    // A NaN value: the run starts and ends at once, at the state's time, naming the variable.
    let ex = Executor::from_state(
        &model,
        &code,
        &NoPlant,
        state(vec![Value::Real(f64::NAN), Value::Real(0.0)], fall.0, 2.0),
        Options::default(),
    )
    .unwrap();
    let summary = ex.run(&mut hexa::exec::Discard);
    let End::Error(e @ ExecError::NonFinite { t_s, .. }) = &summary.end else {
        panic!("{:?}", summary.end)
    };
    assert_eq!(*t_s, 2.0);
    let msg = e.message(&model);
    assert!(msg.contains("`h`") && msg.contains("h = NaN"), "{msg}");
}

/// A robot stuck in a corner: its position never moves, while the nearest obstacle point it
/// senses flips between two walls every 0.5 s. `position`: whether it tells the executor where
/// it is (`Plant::position`).
struct Corner {
    position: bool,
}

impl Plant for Corner {
    /// The time, s.
    type State = f64;
    fn ports(&self) -> &PortTable {
        hexapod::hexapod()
    }
    fn sense(&self, t: &mut f64, inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        let wall = if (*t / 0.5).floor() as i64 % 2 == 0 {
            [1.0, 0.0]
        } else {
            [-1.0, 0.0]
        };
        inputs.fill(|port| match port {
            OBSTACLE => Some(Value::Vec2(wall)),
            _ => None,
        })
    }
    fn advance(&self, t: &f64, dt_s: f64, _: &Outputs<'_>) -> Result<f64, PlantError> {
        Ok(t + dt_s)
    }
    fn position(&self, _: &f64) -> Option<[f64; 2]> {
        self.position.then_some([2.0, 3.0])
    }
}

#[test]
fn a_robot_that_switches_in_a_corner_without_moving_is_a_stall() {
    let model = model_of(
        "automaton corner
         input obstacle: vec2 from sensor.obstacle
         behaviour avoid { }
         behaviour follow { }
         initial avoid
         avoid -> follow when dot(obstacle, [1, 0]) > 0
         follow -> avoid when dot(obstacle, [1, 0]) < 0",
    );
    let code = compile(&model, CompileOptions::default());
    let options = Options {
        until_s: 30.0,
        ..Options::default()
    };
    let run = |position| {
        Executor::new(&model, &code, &Corner { position }, 0.0, options)
            .expect("start")
            .run(&mut hexa::exec::Discard)
    };
    // The position stands still: 10 switches over 10 s (the defaults) make a stall, whatever
    // the sensor reads.
    let s = run(true);
    match &s.end {
        End::Stall(f) => {
            assert_eq!(f.from_t_s, 0.0, "{f:?}");
            assert!(f.to_t_s >= 10.0 && f.to_t_s < 10.5 + 1e-9, "{f:?}");
            assert!(f.switches >= 10, "{f:?}");
            assert_eq!(f.behaviours.len(), 2, "{f:?}");
        }
        other => panic!("expected a stall, got {other:?}"),
    }
    // Without a position the sensed point is watched, and it moves: no stall.
    let s = run(false);
    assert_eq!(s.end, End::TimeLimit);
    assert!(s.stall.is_none(), "{:?}", s.stall);
}

// ---- plants with ports of their own ------------------------------------------------------------

/// The point mass's table: `mass.position` moves as `position` says (the integral of
/// `mass.velocity` for the plant below), `mass.goal` is held; both within 100 m of the origin
/// on each axis.
fn mass_table(position: Motion) -> Arc<PortTable> {
    let p = PortDecl::input("mass.position", Type::Vec2)
        .unit("m")
        .meaning("where the mass is")
        .domain(-100.0, 100.0);
    let ports = vec![
        PortDecl {
            motion: position,
            ..p
        },
        PortDecl::input("mass.goal", Type::Vec2)
            .unit("m")
            .meaning("where it is sent")
            .domain(-100.0, 100.0)
            .held(),
        PortDecl::output("mass.velocity", Type::Vec2)
            .unit("m/s")
            .meaning("its velocity"),
    ];
    Arc::new(PortTable::new("the point mass", ports).unwrap())
}

fn integral() -> Motion {
    Motion::Integral("mass.velocity".into())
}

/// A point mass that moves at the velocity it is sent, toward a goal it holds: its ids are its
/// table's places.
struct Mass {
    ports: Arc<PortTable>,
    goal: [f64; 2],
}

const MASS_POSITION: hexa::PortId = hexa::PortId::new(0);
const MASS_GOAL: hexa::PortId = hexa::PortId::new(1);
const MASS_VELOCITY: hexa::PortId = hexa::PortId::new(2);

impl Plant for Mass {
    type State = [f64; 2];
    fn ports(&self) -> &PortTable {
        &self.ports
    }
    fn sense(&self, p: &mut [f64; 2], inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        inputs.fill(|port| match port {
            MASS_POSITION => Some(Value::Vec2(*p)),
            MASS_GOAL => Some(Value::Vec2(self.goal)),
            _ => None,
        })
    }
    fn advance(&self, p: &[f64; 2], dt_s: f64, o: &Outputs<'_>) -> Result<[f64; 2], PlantError> {
        let v = o.vec2(MASS_VELOCITY).unwrap_or([0.0, 0.0]);
        Ok([p[0] + dt_s * v[0], p[1] + dt_s * v[1]])
    }
}

/// Cruises toward the goal at `v` (at most), and brakes (a velocity proportional to the
/// distance) within `near` of it; it cruises again beyond `2 near`.
const MASS_SEEK: &str = "automaton seek
param v = 0.5
param near = 0.2
input p: vec2 from mass.position
input goal: vec2 from mass.goal
output u: vec2 to mass.velocity
behaviour cruise { u = v * (goal - p) / max(dist(p, goal), near) }
behaviour brake { u = goal - p }
initial cruise
cruise -> brake when dist(p, goal) < near
brake -> cruise when dist(p, goal) > 2 * near
";

/// The searches of `code` in a report, with their standings.
fn searches(report: &hexa::CheckReport, code: hexa::diag::Code) -> Vec<hexa::diag::Standing> {
    report
        .searches
        .iter()
        .filter(|s| s.code == code)
        .map(|s| s.standing)
        .collect()
}

#[test]
fn an_automaton_is_checked_and_run_against_a_plant_of_its_own_ports() {
    use hexa::diag::{Code, Standing};
    let table = mass_table(integral());
    let loaded = hexa::load_with(MASS_SEEK, &[], &table);
    assert!(loaded.diagnostics.is_empty(), "{:#?}", loaded.diagnostics);
    let model = loaded.model.unwrap();
    assert_eq!(*model.ports, *table);
    assert_eq!(model.inputs[0].port, MASS_POSITION);
    assert_eq!(model.outputs[0].port, MASS_VELOCITY);
    // The checker: no finding, `cruise ⇄ brake` proved not to chatter, and the cycle proved
    // not Zeno: each round takes time, the hysteresis gap over the fastest rate of the
    // distance along the integrated position (at most the commanded speed).
    let report = hexa::analyse(&model, &hexa::CheckOptions::default());
    assert!(report.diagnostics.is_empty(), "{:#?}", report.diagnostics);
    assert_eq!(searches(&report, Code::Chattering), [Standing::Proved]);
    assert!(!report.has_open_searches(), "{:#?}", report.searches);
    // And the run: cruise to 0.2 m of the goal, brake in.
    let code = compile(&model, CompileOptions::default());
    let plant = Mass {
        ports: table.clone(),
        goal: [3.0, 4.0],
    };
    let options = Options {
        until_s: 30.0,
        ..Options::default()
    };
    let mut seq = hexa::exec::Sequence::new(code.initial, 0.0);
    struct Last(Option<[f64; 2]>);
    impl Observer<[f64; 2]> for Last {
        fn record(&mut self, r: &Record<'_, [f64; 2]>) {
            self.0 = Some(*r.plant);
        }
    }
    let mut last = Last(None);
    let summary = Executor::new(&model, &code, &plant, [0.0, 0.0], options)
        .unwrap()
        .run(&mut (&mut seq, &mut last));
    assert_eq!(summary.end, End::TimeLimit);
    let names: Vec<&str> = seq
        .head()
        .iter()
        .map(|(m, _)| model.behaviours[m.behaviour.index()].name.as_str())
        .collect();
    assert_eq!(names, ["cruise", "brake"]);
    // 4.8 m at 0.5 m/s, then 20 s of e^(−t) from 0.2 m: within 1e-9 m.
    let p = last.0.unwrap();
    assert!((p[0] - 3.0).hypot(p[1] - 4.0) < 1e-8, "{p:?}");
}

#[test]
fn a_port_the_plant_does_not_declare_is_an_unknown_name_among_its_own_ports() {
    let table = mass_table(integral());
    let render = |src: &str| {
        let loaded = hexa::load_with(src, &[], &table);
        assert!(loaded.model.is_none());
        hexa::diag::render_human(&loaded.diagnostics, "a.ha", src, false)
    };
    let near = render("automaton a\ninput q: vec2 from mass.positon\n");
    assert!(
        near.contains("error[unknown-name]: there is no port `mass.positon`"),
        "{near}"
    );
    assert!(near.contains("did you mean `mass.position`?"), "{near}");
    // A hexapod port is none of this plant's: the message lists the plant's input ports.
    let far = render("automaton a\ninput q: vec2 from robot.reference\n");
    assert!(
        far.contains("the input ports: mass.position, mass.goal"),
        "{far}"
    );
    let out = render("automaton a\noutput u: vec2 to sensor.obstacle\n");
    assert!(out.contains("the output ports: mass.velocity"), "{out}");
    // The wrong direction or type, as for the hexapod.
    let wrong = render("automaton a\ninput v: vec2 from mass.velocity\n");
    assert!(
        wrong.contains("error[port]: `mass.velocity` is an output port"),
        "{wrong}"
    );
    let ty = render("automaton a\ninput g: real from mass.goal\n");
    assert!(
        ty.contains("the port `mass.goal` carries a `vec2`, not a `real`"),
        "{ty}"
    );
    // A plant of no ports says so.
    let src = "automaton a\ninput q: real from a.b\n";
    let loaded = hexa::load_with(src, &[], PortTable::none());
    let unknown = loaded
        .diagnostics
        .iter()
        .find(|d| d.code == hexa::diag::Code::UnknownName)
        .unwrap();
    assert_eq!(
        unknown.notes,
        ["the plant of a closed automaton declares no input ports"]
    );
}

#[test]
fn an_automaton_runs_only_with_a_plant_of_the_table_it_was_checked_against() {
    let table = mass_table(integral());
    let model = hexa::load_with(MASS_SEEK, &[], &table).model.unwrap();
    let code = compile(&model, CompileOptions::default());
    // The hexapod's plant of the tests above, for the mass's automaton: refused.
    let robot = Point { goal: [3.0, 4.0] };
    let Err(SetupError::Ports(e)) =
        Executor::new(&model, &code, &robot, [0.0; 2], Options::default())
    else {
        panic!("a point mass's automaton ran on the hexapod's ports")
    };
    assert_eq!(
        e,
        hexa::exec::PortsMismatch {
            automaton: "seek".into(),
            checked: "the point mass".into(),
            plant: "the hexapod".into(),
        }
    );
    let start = StartState {
        behaviour: model.initial,
        vars: Vec::new(),
        t_s: 0.0,
        dwell_s: 0.0,
        plant: [0.0; 2],
    };
    assert!(matches!(
        Executor::from_state(&model, &code, &robot, start, Options::default()),
        Err(StateError::Ports(_))
    ));
    // The hexapod's automaton on the mass: refused too.
    let (seek, seek_code) = seek();
    let mass = Mass {
        ports: table.clone(),
        goal: [3.0, 4.0],
    };
    assert!(matches!(
        Executor::new(&seek, &seek_code, &mass, [0.0; 2], Options::default()),
        Err(SetupError::Ports(_))
    ));
    // A table equal to the one checked against (another instance) is the same table.
    let again = Mass {
        ports: mass_table(integral()),
        goal: [3.0, 4.0],
    };
    assert!(Executor::new(&model, &code, &again, [0.0; 2], Options::default()).is_ok());
    // A table that declares another motion is another table.
    let held = Mass {
        ports: mass_table(Motion::Held),
        goal: [3.0, 4.0],
    };
    assert!(Executor::new(&model, &code, &held, [0.0; 2], Options::default()).is_err());
    // A closed automaton binds no port: it runs with any plant.
    let (ball, ball_code) = ball();
    assert!(Executor::new(&ball, &ball_code, &mass, [0.0; 2], Options::default()).is_ok());
}

/// Toward the goal outside the circle of radius `r` and away from it inside, so that both flows
/// push the distance onto `r`: it chatters, for a mass whose position integrates its velocity.
const HOVER: &str = "automaton hover
param v = 0.5
param r = 1
input p: vec2 from mass.position
input goal: vec2 from mass.goal
output u: vec2 to mass.velocity
let out = (p - goal) / max(dist(p, goal), 0.01)
behaviour toward { u = -v * out }
behaviour away { u = v * out }
initial toward
toward -> away when dist(p, goal) < r
away -> toward when dist(p, goal) > r
";

#[test]
fn the_checker_moves_each_input_as_its_port_declares() {
    use hexa::diag::{Code, Standing};
    let check = |motion: Motion| {
        let model = hexa::load_with(HOVER, &[], &mass_table(motion))
            .model
            .unwrap();
        hexa::analyse(&model, &hexa::CheckOptions::default())
    };
    let chattering = |r: &hexa::CheckReport| {
        r.diagnostics
            .iter()
            .filter(|d| d.code == Code::Chattering)
            .map(|d| d.standing)
            .collect::<Vec<_>>()
    };
    // The integral of the velocity: both flows push the distance onto r, a sliding point,
    // confirmed by the point mass, which integrates the position as the table says.
    let r = check(integral());
    assert_eq!(chattering(&r), [Some(Standing::Witnessed)]);
    let d = r
        .diagnostics
        .iter()
        .find(|d| d.code == Code::Chattering)
        .unwrap();
    let run = match &d.witnesses[0].run {
        Some(hexa::diag::finding::Confirmation::Run(run)) => run.clone(),
        other => panic!("{other:?}"),
    };
    assert!(run.confirmed, "{run:?}");
    // Held: the position does not move along a flow, so the distance cannot cross r by
    // flowing: proved not to chatter.
    let r = check(Motion::Held);
    assert!(chattering(&r).is_empty(), "{:#?}", r.diagnostics);
    assert_eq!(searches(&r, Code::Chattering), [Standing::Proved]);
    // Not declared: the rate is unknown, so neither the proof nor a witness holds: the search
    // stays open.
    let r = check(Motion::Undeclared);
    assert!(chattering(&r).is_empty(), "{:#?}", r.diagnostics);
    assert_eq!(searches(&r, Code::Chattering), [Standing::Undecided]);
}

#[test]
fn a_proof_that_needs_a_rate_holds_for_a_declared_integral_and_stays_open_without_one() {
    use hexa::diag::{Code, Standing};
    let zeno = |motion: Motion| {
        let model = hexa::load_with(MASS_SEEK, &[], &mass_table(motion))
            .model
            .unwrap();
        let r = hexa::analyse(&model, &hexa::CheckOptions::default());
        assert!(r.diagnostics.is_empty(), "{:#?}", r.diagnostics);
        r.searches
            .into_iter()
            .filter(|s| s.code == Code::Zeno)
            .collect::<Vec<_>>()
    };
    // The integral: a round of `cruise -> brake -> cruise` takes at least the gap (0.2 m) over
    // the fastest the distance changes, which the velocity bounds: certified.
    let s = zeno(integral());
    assert_eq!(s.len(), 1, "{s:#?}");
    assert_eq!(s[0].standing, Standing::Proved);
    assert!(s[0].certificate.is_some(), "{s:#?}");
    // Not declared: no rate bounds the dwell, and no run may stand for the mass (it would hold
    // the position): open, saying why.
    let s = zeno(Motion::Undeclared);
    assert_eq!(s.len(), 1, "{s:#?}");
    assert_eq!(s[0].standing, Standing::Undecided);
    assert!(
        s[0].subject
            .contains("it would hold `p`, whose motion the point mass does not declare"),
        "{}",
        s[0].subject
    );
}

#[test]
fn a_table_that_could_not_be_bound_or_moved_by_is_refused_with_the_port_at_fault() {
    use hexa::PortTableError as E;
    let v = |name: &str| PortDecl::input(name, Type::Vec2);
    let out = |name: &str| PortDecl::output(name, Type::Vec2);
    let table = |ports: Vec<PortDecl>| PortTable::new("t", ports).err();
    assert_eq!(
        table(vec![v("position")]),
        Some(E::Name {
            name: "position".into()
        })
    );
    assert!(table(vec![v("a.in")]).is_some(), "a keyword");
    assert!(table(vec![v("a.1b")]).is_some());
    assert_eq!(
        table(vec![v("a.b"), out("a.b")]),
        Some(E::Duplicate { name: "a.b".into() })
    );
    assert_eq!(
        table(vec![v("a.p").integral_of("a.q")]),
        Some(E::NoSuchOutput {
            name: "a.p".into(),
            of: "a.q".into()
        })
    );
    assert!(matches!(
        table(vec![
            v("a.p").integral_of("a.v"),
            PortDecl::output("a.v", Type::Real)
        ]),
        Some(E::IntegralType { .. })
    ));
    assert!(matches!(
        table(vec![v("a.p").integral_of("a.q"), v("a.q")]),
        Some(E::NoSuchOutput { .. })
    ));
    assert!(matches!(
        table(vec![out("a.v").held()]),
        Some(E::OutputMotion { .. })
    ));
    assert!(matches!(
        table(vec![v("a.p").domain(1.0, 0.0)]),
        Some(E::Range { what: "domain", .. })
    ));
    assert!(matches!(
        table(vec![v("a.p").sample(0.0, f64::INFINITY)]),
        Some(E::Range {
            what: "sample range",
            ..
        })
    ));
    assert!(matches!(
        table(vec![PortDecl::input("a.b", Type::Bool).domain(0.0, 1.0)]),
        Some(E::BoolRange { .. })
    ));
    // Five vec2 integrals are ten slots: more than the point mass keeps.
    let mut many: Vec<PortDecl> = (0..5)
        .map(|i| v(&format!("a.p{i}")).integral_of("a.v"))
        .collect();
    many.push(out("a.v"));
    assert_eq!(table(many), Some(E::TooManyIntegrals { slots: 10 }));
    assert_eq!(hexa::MAX_INTEGRAL_SLOTS, 8);
    let e = PortTable::new("t", vec![v("position")]).unwrap_err();
    assert!(e.to_string().contains("`position`"), "{e}");
}

/// The embedding example is a plant of its own: it names no hexapod port, no robot plant and
/// nothing of `hexa::sim`.
#[test]
fn the_embedding_example_names_nothing_of_the_hexapod() {
    let text =
        std::fs::read_to_string(crate::at(concat!(root!(), "/examples/diff_drive.rs"))).unwrap();
    let mut found: Vec<String> = hexapod::hexapod()
        .iter()
        .map(|(_, p)| p.name.clone())
        .filter(|n| text.contains(n.as_str()))
        .collect();
    for word in ["hexa::sim", "RobotPlant", "hexapod", "robot."] {
        if text.contains(word) {
            found.push(word.to_string());
        }
    }
    assert!(found.is_empty(), "examples/diff_drive.rs names {found:?}");
}
