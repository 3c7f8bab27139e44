//! Confirming runs: the executor started from a witness, with a point-mass plant.
//!
//! For a robot automaton the plant is a point mass whose reference point follows the commanded
//! velocity exactly (the unicycle transform of the paper's Eq. 27 makes the real reference point
//! do so) and whose other readings are the witness's inputs, held constant. A closed automaton
//! runs with the same plant; it reads no ports. The run starts in the witness's behaviour with
//! its variables at the witness's values (a copy of the model with those initial values);
//! `entry(...)` values are taken there, and `t` and `dwell` start at 0.

use super::space::{fmt_num, Space};
use crate::diag::finding::{RunEnd, RunResult};
use crate::exec::{
    self, Command, End, Event, Executor, Observer, Plant, PlantError, Readings, Record, Summary,
};
use crate::ir::{self, CompileOptions};
use crate::sema::model::*;
use crate::syntax::ast::Type;

/// The plant of a confirming run.
#[derive(Debug, Clone, Copy)]
pub struct PointMass {
    /// Every reading but the reference point, held constant.
    pub readings: Readings,
}

impl Plant for PointMass {
    /// The reference point X̃, global frame, m.
    type State = [f64; 2];
    fn sense(&self, state: &mut [f64; 2]) -> Readings {
        let mut r = self.readings;
        r.reference_global = *state;
        r
    }
    fn advance(&self, s: &[f64; 2], dt_s: f64, command: &Command) -> Result<[f64; 2], PlantError> {
        let v = command.reference_velocity.unwrap_or([0.0, 0.0]);
        if !(v[0].is_finite() && v[1].is_finite()) {
            return Err(PlantError::Velocity { velocity_mps: v });
        }
        Ok([s[0] + dt_s * v[0], s[1] + dt_s * v[1]])
    }
}

/// One confirming run, as a table for `--witness DIR` (the CLI writes it as CSV).
#[derive(Debug, Clone, PartialEq)]
pub struct WitnessRun {
    /// A file-name stem: `chattering-1`, `zeno-2`.
    pub name: String,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// The last step recorded (a zeno finding's state near the accumulation point).
    pub last: Option<LastStep>,
}

/// A recorded step of a confirming run.
#[derive(Debug, Clone, PartialEq)]
pub struct LastStep {
    pub t_s: f64,
    pub behaviour: BehaviourId,
    /// The state slots of the frame (the analysis's point layout).
    pub state: Vec<f64>,
}

/// How a run ended, as the findings report it.
pub fn run_end(end: &End) -> RunEnd {
    match end {
        End::TimeLimit => RunEnd::TimeLimit,
        End::AtRest(_) => RunEnd::AtRest,
        End::Zeno(_) => RunEnd::Zeno,
        End::Chattering(_) => RunEnd::Chattering,
        End::Interrupted => RunEnd::Interrupted,
        End::Error(e) => RunEnd::Error(e.code()),
    }
}

/// A run that did not show what the finding says.
pub fn unconfirmed(summary: &Summary) -> RunResult {
    RunResult {
        confirmed: false,
        end: run_end(&summary.end),
        switches: summary.events,
        window_s: None,
        last_switch_t_s: None,
        t_end_s: summary.t_end_s,
    }
}

/// The readings a witness implies, and the point-mass state.
pub fn plant_for(sp: &Space, x: &[f64]) -> (PointMass, [f64; 2]) {
    let mut r = Readings::default();
    let mut p = [0.0, 0.0];
    for (i, inp) in sp.model.inputs.iter().enumerate() {
        let s = sp.code.layout.input[i] as usize;
        let v2 = [x[s], x.get(s + 1).copied().unwrap_or(0.0)];
        match inp.port {
            Port::RobotReference => p = v2,
            Port::RobotPosition => r.position_global = v2,
            Port::RobotHeading => r.heading_rad = x[s],
            Port::ScenarioGoal => r.goal_global = v2,
            Port::SensorDetected => r.detected = x[s] != 0.0,
            Port::SensorObstacle => r.obstacle_global = v2,
            Port::SensorNearest => r.nearest_global = v2,
            Port::RobotReferenceVelocity => {}
        }
    }
    if sp.model.input_for(Port::RobotPosition).is_none() {
        r.position_global = p;
    }
    (PointMass { readings: r }, p)
}

/// A copy of the model that starts in `start` with the variables at the witness's values.
pub fn model_from(sp: &Space, x: &[f64], start: BehaviourId) -> Model {
    let mut m = sp.model.clone();
    for (i, v) in m.vars.iter_mut().enumerate() {
        let s = sp.code.layout.var[i] as usize;
        let value = match v.ty {
            Type::Vec2 => Value::Vec2([x[s], x[s + 1]]),
            Type::Bool => Value::Bool(x[s] != 0.0),
            Type::Real => Value::Real(x[s]),
        };
        v.init = TExpr {
            kind: TExprKind::Const(value),
            ty: v.ty,
            span: v.init.span,
        };
    }
    m.initial = start;
    m.initial_resets.clear();
    m
}

struct Table<'a> {
    model: &'a Model,
    slots: Vec<usize>,
    rows: Vec<Vec<String>>,
    max_rows: usize,
    state_len: usize,
    last: Option<LastStep>,
}

impl<S> Observer<S> for Table<'_> {
    fn record(&mut self, r: &Record<'_, S>) {
        let last = self.last.get_or_insert_with(|| LastStep {
            t_s: 0.0,
            behaviour: r.behaviour,
            state: Vec::with_capacity(self.state_len),
        });
        last.t_s = r.t_s;
        last.behaviour = r.behaviour;
        last.state.clear();
        last.state.extend_from_slice(&r.frame[..self.state_len]);
        if self.rows.len() >= self.max_rows {
            return;
        }
        let mut row = vec![
            fmt_num(r.t_s),
            self.model.behaviours[r.behaviour.index()].name.clone(),
            String::new(),
        ];
        row.extend(self.slots.iter().map(|&s| format!("{}", r.frame[s])));
        self.rows.push(row);
    }
    fn event(&mut self, e: &Event) {
        if self.rows.len() >= self.max_rows {
            return;
        }
        if let Event::Transition(tr) = e {
            let mut row = vec![
                format!("{}", tr.t_s),
                self.model.behaviours[tr.to.index()].name.clone(),
                self.model.edge_label(tr.edge),
            ];
            row.extend(self.slots.iter().map(|_| String::new()));
            self.rows.push(row);
        }
    }
}

/// Runs the executor from witness `x` in behaviour `start`; the summary and the run as a table.
pub fn run_from(
    sp: &Space,
    x: &[f64],
    start: BehaviourId,
    options: exec::Options,
    name: String,
) -> (Summary, WitnessRun) {
    let model = model_from(sp, x, start);
    let code = ir::compile(&model, CompileOptions::default());
    let (plant, p0) = plant_for(sp, x);
    let slots = sp.io_slots();
    let mut columns = vec!["t".to_string(), "behaviour".into(), "edge".into()];
    columns.extend(slots.iter().map(|&s| sp.names[s].clone()));
    let mut table = Table {
        model: &model,
        slots,
        rows: Vec::new(),
        max_rows: 5000,
        state_len: sp.state_len,
        last: None,
    };
    let summary = match Executor::new(&model, &code, &plant, p0, options) {
        Ok(ex) => ex.run(&mut table),
        Err(e) => Summary {
            end: exec::End::Error(exec::ExecError::Options(e)),
            t_end_s: 0.0,
            steps: 0,
            switches: vec![0; model.edges.len()],
            sequence: vec![(start, 0.0)],
            chattering: Vec::new(),
            zeno: None,
            events: 0,
        },
    };
    (
        summary,
        WitnessRun {
            name,
            columns,
            rows: table.rows,
            last: table.last,
        },
    )
}
