//! Confirming runs: the executor started from a witness, with a point-mass plant.
//!
//! For a robot automaton the plant is a point mass whose reference point follows the commanded
//! velocity exactly (the unicycle transform of the paper's Eq. 27 makes the real reference point
//! do so) and whose other readings are the witness's inputs, held constant. A closed automaton
//! runs with the same plant; it reads no ports. The run starts in the witness's behaviour with
//! its variables at the witness's values ([`Executor::from_state`], on the checked automaton's
//! own compiled code); `entry(...)` values are taken there, and `t` and `dwell` start at 0.

use super::space::{fmt_num, Space};
use hexa_core::sema::model::*;
use hexa_diag::finding::{RunEnd, RunResult};
use hexa_exec::{
    self as exec, DetectorAction, End, Event, ExecError, Executor, Inputs, Observer, Outputs,
    Plant, PlantError, Record, StartState, Summary,
};
use hexa_syntax::ast::Type;

/// The ports a point mass holds constant: at most one value per port.
const HELD: usize = Port::ALL.len();

/// The plant of a confirming run.
#[derive(Debug, Clone, Copy)]
pub struct PointMass {
    /// The witness's value of every port read but `robot.reference`, held constant.
    held: [Option<(Port, Value)>; HELD],
}

impl Plant for PointMass {
    /// The reference point X̃, global frame, m.
    type State = [f64; 2];
    fn sense(&self, state: &mut [f64; 2], inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        inputs.fill(|port| match port {
            Port::RobotReference => Some(Value::Vec2(*state)),
            _ => self
                .held
                .iter()
                .flatten()
                .find(|(p, _)| *p == port)
                .map(|(_, v)| *v),
        })
    }
    fn advance(
        &self,
        s: &[f64; 2],
        dt_s: f64,
        outputs: &Outputs<'_>,
    ) -> Result<[f64; 2], PlantError> {
        let v = outputs
            .vec2(Port::RobotReferenceVelocity)
            .unwrap_or([0.0, 0.0]);
        if !(v[0].is_finite() && v[1].is_finite()) {
            return Err(PlantError::plant(VelocityNotFinite(v)));
        }
        Ok([s[0] + dt_s * v[0], s[1] + dt_s * v[1]])
    }
}

/// The point mass's own error: the commanded velocity, m/s, is not finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the commanded velocity [{}, {}] m/s is not finite", hexa_exec::fmt_real(.0[0]), hexa_exec::fmt_real(.0[1]))]
pub struct VelocityNotFinite(pub [f64; 2]);

/// The options of a run that confirms chattering from a witness: 200 steps (within the
/// horizon), stopped by the chattering detector, Zeno only reported.
pub fn chatter_options(options: &super::Options) -> exec::Options {
    exec::Options {
        dt_s: options.dt_s,
        until_s: (200.0 * options.dt_s).min(options.horizon_s),
        chatter: exec::ChatterOptions {
            action: DetectorAction::Stop,
            ..Default::default()
        },
        zeno: exec::ZenoOptions {
            action: DetectorAction::Warn,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// One confirming run, as a table for `--witness DIR` (the CLI writes it as CSV).
#[derive(Debug, Clone, PartialEq)]
pub struct WitnessRun {
    /// A file-name stem: `chattering-1`, `zeno-2`.
    pub name: String,
    pub columns: Vec<String>,
    /// The behaviours' names, by index (`WitnessRow::behaviour`).
    pub behaviours: Vec<String>,
    pub rows: Vec<WitnessRow>,
    /// The last step recorded (a zeno finding's state near the accumulation point).
    pub last: Option<LastStep>,
}

/// One row of a confirming run: a recorded step (`edge` empty) or a transition (`values`
/// empty), kept as numbers; `WitnessRun::text_rows` formats them when they are written.
#[derive(Debug, Clone, PartialEq)]
pub struct WitnessRow {
    pub t_s: f64,
    pub behaviour: BehaviourId,
    /// The edge taken, for a transition's row.
    pub edge: Option<String>,
    /// The inputs, variables and outputs (`WitnessRun::columns` after the first three).
    pub values: Vec<f64>,
}

impl WitnessRun {
    /// The rows as text, in the order of `columns`: a step's time to six decimals, a
    /// transition's exactly; a value in Rust's shortest round-trip form.
    pub fn text_rows(&self) -> impl Iterator<Item = Vec<String>> + '_ {
        let width = self.columns.len().saturating_sub(3);
        self.rows.iter().map(move |r| {
            let mut row = Vec::with_capacity(3 + width);
            match &r.edge {
                None => row.push(fmt_num(r.t_s)),
                Some(_) => row.push(format!("{}", r.t_s)),
            }
            row.push(self.behaviours[r.behaviour.index()].clone());
            row.push(r.edge.clone().unwrap_or_default());
            match &r.edge {
                None => row.extend(r.values.iter().map(|v| format!("{v}"))),
                Some(_) => row.extend((0..width).map(|_| String::new())),
            }
            row
        })
    }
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
        End::Stall(_) => RunEnd::Stall,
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

/// The value of type `ty` at slot `s` of witness `x` (a vec2 past the end reads 0).
fn value_at(x: &[f64], s: usize, ty: Type) -> Value {
    match ty {
        Type::Vec2 => Value::Vec2([x[s], x.get(s + 1).copied().unwrap_or(0.0)]),
        Type::Bool => Value::Bool(x[s] != 0.0),
        Type::Real => Value::Real(x[s]),
    }
}

/// The plant a witness implies (its inputs held), and the point-mass state (its reference point).
pub fn plant_for(sp: &Space, x: &[f64]) -> (PointMass, [f64; 2]) {
    let mut held = [None; HELD];
    let mut p = [0.0, 0.0];
    for (i, inp) in sp.model.inputs.iter().enumerate() {
        let value = value_at(x, sp.code.layout.input[i] as usize, inp.ty);
        match (inp.port, value) {
            (Port::RobotReference, Value::Vec2(v)) => p = v,
            (port, value) => {
                // One value per port: of two inputs of a port, the last one's.
                if let Some(at) = held
                    .iter()
                    .position(|h: &Option<(Port, Value)>| h.is_none_or(|(q, _)| q == port))
                {
                    held[at] = Some((port, value));
                }
            }
        }
    }
    (PointMass { held }, p)
}

/// The state a confirming run starts from: behaviour `start`, the variables at the witness's
/// values, `t` and `dwell` at 0, the point mass at `p0`.
pub fn start_from(sp: &Space, x: &[f64], start: BehaviourId, p0: [f64; 2]) -> StartState<[f64; 2]> {
    StartState {
        behaviour: start,
        vars: (sp.model.vars.iter().enumerate())
            .map(|(i, v)| value_at(x, sp.code.layout.var[i] as usize, v.ty))
            .collect(),
        t_s: 0.0,
        dwell_s: 0.0,
        plant: p0,
    }
}

struct Table<'a> {
    model: &'a Model,
    slots: Vec<usize>,
    rows: Vec<WitnessRow>,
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
        last.state
            .extend_from_slice(&r.state_slots()[..self.state_len]);
        if self.rows.len() >= self.max_rows {
            return;
        }
        let state = r.state_slots();
        self.rows.push(WitnessRow {
            t_s: r.t_s,
            behaviour: r.behaviour,
            edge: None,
            values: self.slots.iter().map(|&s| state[s]).collect(),
        });
    }
    fn event(&mut self, e: &Event) {
        if self.rows.len() >= self.max_rows {
            return;
        }
        if let Event::Transition(tr) = e {
            self.rows.push(WitnessRow {
                t_s: tr.t_s,
                behaviour: tr.to,
                edge: Some(self.model.edge_label(tr.edge)),
                values: Vec::new(),
            });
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
    let (plant, p0) = plant_for(sp, x);
    let slots = sp.io_slots();
    let mut columns = vec!["t".to_string(), "behaviour".into(), "edge".into()];
    columns.extend(slots.iter().map(|&s| sp.names[s].clone()));
    let mut table = Table {
        model: sp.model,
        slots,
        rows: Vec::new(),
        max_rows: 5000,
        state_len: sp.state_len,
        last: None,
    };
    let state = start_from(sp, x, start, p0);
    let summary = match Executor::from_state(sp.model, sp.code, &plant, state, options) {
        Ok(ex) => ex.run(&mut table),
        Err(e) => Summary {
            end: End::Error(ExecError::from(e)),
            ..Summary::new(sp.model)
        },
    };
    (
        summary,
        WitnessRun {
            name,
            columns,
            behaviours: sp.model.behaviours.iter().map(|b| b.name.clone()).collect(),
            rows: table.rows,
            last: table.last,
        },
    )
}
