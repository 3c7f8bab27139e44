//! Confirming runs: the executor started from a witness, with a point-mass plant.
//!
//! The point mass has the checked automaton's own port table and moves each input as the table
//! declares: an input whose port is the integral of an output follows the value the automaton
//! sends there exactly (the hexapod's reference point follows the commanded velocity, as the
//! unicycle transform of the paper's Eq. 27 makes the real one do), and every other input stays
//! at the witness's value: held, and one whose motion is not declared too, which no plant need
//! do (`zeno` makes no run that would rest on it). A closed automaton runs with the same plant;
//! it reads no ports. The run starts in the witness's behaviour with its variables at the
//! witness's values ([`Executor::from_state`], on the checked automaton's own compiled code);
//! `entry(...)` values are taken there, and `t` and `dwell` start at 0.

use super::space::{fmt_num, Space};
use hexa_core::ports::{PortId, PortTable, Rate, MAX_INTEGRAL_SLOTS};
use hexa_core::sema::model::*;
use hexa_diag::finding::{RunEnd, RunResult};
use hexa_exec::{
    self as exec, DetectorAction, End, Event, ExecError, Executor, Inputs, Observer, Outputs,
    Plant, PlantError, Record, StartState, Summary,
};
use hexa_syntax::ast::Type;
use std::sync::Arc;

/// The state of a point mass: the values of its integrated ports, packed in the order of
/// `PointMass::integrals` (the table bounds them, [`MAX_INTEGRAL_SLOTS`]).
pub type Integrals = [f64; MAX_INTEGRAL_SLOTS];

/// The plant of a confirming run.
#[derive(Debug, Clone)]
pub struct PointMass {
    ports: Arc<PortTable>,
    /// Per port of the table: the witness's value, held (ports read that do not integrate).
    held: Vec<Option<Value>>,
    /// Per port of the table that the automaton reads and that integrates an output: the
    /// port, its first slot in the state, its type, and the output port.
    integrals: Vec<(PortId, usize, Type, PortId)>,
}

impl Plant for PointMass {
    type State = Integrals;
    fn ports(&self) -> &PortTable {
        &self.ports
    }
    fn sense(&self, state: &mut Integrals, inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        inputs.fill(|port| match self.integrals.iter().find(|i| i.0 == port) {
            Some(&(_, at, ty, _)) => Some(match ty {
                Type::Vec2 => Value::Vec2([state[at], state[at + 1]]),
                _ => Value::Real(state[at]),
            }),
            None => self.held.get(port.index()).copied().flatten(),
        })
    }
    fn advance(
        &self,
        s: &Integrals,
        dt_s: f64,
        outputs: &Outputs<'_>,
    ) -> Result<Integrals, PlantError> {
        let mut next = *s;
        for &(port, at, ty, of) in &self.integrals {
            let (rate, w) = match (ty, outputs.get(of)) {
                (Type::Vec2, Some(Value::Vec2(v))) => (v, 2),
                (_, Some(Value::Real(x))) => ([x, 0.0], 1),
                // The automaton sends nothing there: the port is held.
                (Type::Vec2, _) => ([0.0, 0.0], 2),
                _ => ([0.0, 0.0], 1),
            };
            if !rate[..w].iter().all(|r| r.is_finite()) {
                return Err(PlantError::plant(RateNotFinite {
                    port: self.ports.decl(port).name.clone(),
                    output: self.ports.decl(of).name.clone(),
                    value: rate[..w].to_vec(),
                }));
            }
            for k in 0..w {
                next[at + k] = s[at + k] + dt_s * rate[k];
            }
        }
        Ok(next)
    }
}

/// The point mass's own error: the value sent to an output that a port integrates is not
/// finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{port}` integrates `{output}`, and the value sent there, [{}], is not finite", value.iter().map(|v| hexa_exec::fmt_real(*v)).collect::<Vec<_>>().join(", "))]
pub struct RateNotFinite {
    pub port: String,
    pub output: String,
    pub value: Vec<f64>,
}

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

/// The plant a witness implies (its inputs held, or integrating as their ports declare), and
/// the point mass's state there.
pub fn plant_for(sp: &Space, x: &[f64]) -> (PointMass, Integrals) {
    let ports = &sp.model.ports;
    let mut held = vec![None; ports.len()];
    let mut integrals: Vec<(PortId, usize, Type, PortId)> = Vec::new();
    let mut state = [0.0; MAX_INTEGRAL_SLOTS];
    // Of two inputs of a port, the last one's value.
    for (i, inp) in sp.model.inputs.iter().enumerate() {
        let value = value_at(x, sp.code.layout.input[i] as usize, inp.ty);
        let Rate::Output(of) = ports.rate(inp.port) else {
            held[inp.port.index()] = Some(value);
            continue;
        };
        let at = match integrals.iter().find(|g| g.0 == inp.port) {
            Some(g) => g.1,
            None => {
                let at = integrals
                    .iter()
                    .map(|g| g.1 + if g.2 == Type::Vec2 { 2 } else { 1 })
                    .max()
                    .unwrap_or(0);
                integrals.push((inp.port, at, inp.ty, of));
                at
            }
        };
        match value {
            Value::Vec2([a, b]) => state[at..at + 2].copy_from_slice(&[a, b]),
            Value::Real(a) => state[at] = a,
            Value::Bool(_) => {}
        }
    }
    let plant = PointMass {
        ports: ports.clone(),
        held,
        integrals,
    };
    (plant, state)
}

/// The inputs of `sp`'s automaton whose ports declare no motion: a confirming run holds them
/// at the witness's values, which no plant need do.
pub fn undeclared_inputs<'a>(sp: &Space<'a>) -> Vec<&'a str> {
    sp.model
        .inputs
        .iter()
        .filter(|i| sp.model.ports.rate(i.port) == Rate::Unknown)
        .map(|i| i.name.as_str())
        .collect()
}

/// The state a confirming run starts from: behaviour `start`, the variables at the witness's
/// values, `t` and `dwell` at 0, the point mass at `p0`.
pub fn start_from(
    sp: &Space,
    x: &[f64],
    start: BehaviourId,
    p0: Integrals,
) -> StartState<Integrals> {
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

/// The switches one confirming run may take before the checker stops it (after the step in
/// which it reached them): a run that does not show its finding by then is no evidence either
/// way, and says so (`End::Interrupted`, its time and switches as they stood). Every finding's
/// evidence takes far fewer (a Zeno fit, 55 switches; the chattering rule, 50); a run whose
/// switches grow without end within finite time (a rate that each round's reset grows) would
/// otherwise take as long as its events take to locate.
pub const MAX_RUN_SWITCHES: u64 = 50_000;

struct Table<'a> {
    sp: &'a Space<'a>,
    model: &'a Model,
    switches: u64,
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
        if matches!(e, Event::Transition(_)) {
            self.switches += 1;
        }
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
    /// The checker's budget of switches, and its time budget or cancellation.
    fn stop_requested(&mut self) -> bool {
        self.switches >= MAX_RUN_SWITCHES || self.sp.out_of_time()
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
        sp,
        model: sp.model,
        switches: 0,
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
