//! The plant interface: what an automaton's environment gives it and gets from it, by port.
//!
//! A plant declares its ports ([`Plant::ports`], a `PortTable`); an automaton checked against
//! that table binds them (its `input ... from PORT` and `output ... to PORT`), and the executor
//! resolves, once at the start of a run, the ports it reads and writes to the slots their values
//! live in. At every instant it hands the plant an [`Inputs`] writer over the frame's input
//! slots, and while the state flows an [`Outputs`] view of what the current behaviour sends; the
//! plant reads and writes by its table's [`PortId`]s, never by name or slot. Neither allocates.

use hexa_core::ports::{PortId, PortTable};
use hexa_core::sema::model::{Model, OutputId, Value};
use hexa_syntax::ast::Type;
use std::sync::Arc;

/// The environment an automaton runs in.
///
/// A plant of one's own: declare its ports (`ports`), sense those the automaton reads
/// (`inputs.fill(|port| ...)`, or `inputs.set(port, value)` for each), and advance under what it
/// sends (`outputs.vec2(port)`), each port by its id in the table. `examples/diff_drive.rs`
/// drives automata with plants written there.
pub trait Plant {
    /// The plant's ports: what an automaton it runs must have been checked against.
    fn ports(&self) -> &PortTable;
    /// The plant's state at one instant. `Copy`: the executor keeps the state at a step's start
    /// and flows again from it to locate an event, and a copy never touches the heap, so that a
    /// step does no allocation. What does not change during a run (a map, the robot's geometry)
    /// belongs to the plant itself.
    type State: Copy;
    /// Writes, at `state`, the value of every port the automaton reads into `inputs` (the
    /// sensor's memory lives in the state, hence `&mut`). A port read but not written is an
    /// error ([`PlantError::MissingInput`]), as is a value of the wrong type.
    fn sense(&self, state: &mut Self::State, inputs: &mut Inputs<'_>) -> Result<(), PlantError>;
    /// The state `dt_s` later under `outputs` held constant over the interval. Pure: the
    /// executor calls it again from the same state with shorter intervals to locate an event.
    fn advance(
        &self,
        state: &Self::State,
        dt_s: f64,
        outputs: &Outputs<'_>,
    ) -> Result<Self::State, PlantError>;
    /// [`Plant::advance`] into `next`, which the executor calls: a plant with a large state
    /// writes it in place rather than returning it (each copy of the robot's kilobyte of state
    /// costs the step). On an error, `next` may hold anything; the executor does not use it.
    fn advance_into(
        &self,
        state: &Self::State,
        dt_s: f64,
        outputs: &Outputs<'_>,
        next: &mut Self::State,
    ) -> Result<(), PlantError> {
        *next = self.advance(state, dt_s, outputs)?;
        Ok(())
    }
    /// Where the plant is at `state`, m: what must move for a run to make progress (the stall
    /// detector). `None`, the default: the detector watches the real and vector inputs instead.
    fn position(&self, _state: &Self::State) -> Option<[f64; 2]> {
        None
    }
    /// What the plant is called in a message about its failure ("the robot model fails at …").
    fn name(&self) -> &str {
        "the plant"
    }
}

/// The environment of a closed automaton: no ports (`PortTable::none`). The executor refuses an
/// automaton that binds a port with it.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoPlant;

impl Plant for NoPlant {
    type State = ();
    fn ports(&self) -> &PortTable {
        PortTable::none()
    }
    fn sense(&self, _: &mut (), _: &mut Inputs<'_>) -> Result<(), PlantError> {
        Ok(())
    }
    fn advance(&self, _: &(), _: f64, _: &Outputs<'_>) -> Result<(), PlantError> {
        Ok(())
    }
}

/// Why a plant refused to sense or to step: the interface's errors, or the plant's own.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// The automaton reads a port (by name) the plant gave no value for.
    #[error("the plant gives no value for `{port}`, which the automaton reads")]
    MissingInput { port: String },
    /// The plant gave a port a value of another type than the port's.
    #[error("the plant gives `{port}` a {}, but the port carries a {expected}", value.ty())]
    PortType {
        port: String,
        expected: Type,
        value: Value,
    },
    /// The plant named a port by an id its table does not have (an id of another table).
    #[error("the plant names port #{index}, but its table has {len} ports")]
    NoSuchPort { index: usize, len: usize },
    /// The plant refused, with an error of its own type ([`PlantError::plant`]).
    #[error(transparent)]
    Plant(PlantFault),
}

impl PlantError {
    /// A plant's own error.
    pub fn plant(error: impl std::error::Error + Send + Sync + 'static) -> PlantError {
        PlantError::Plant(PlantFault(Arc::new(error)))
    }

    /// The plant's own error, when it is one of type `E`.
    pub fn downcast_ref<E: std::error::Error + 'static>(&self) -> Option<&E> {
        match self {
            PlantError::Plant(f) => f.0.downcast_ref(),
            _ => None,
        }
    }
}

/// A plant's own error, shared so that a run's result can be cloned. Two are equal when they
/// are the same error or say the same.
#[derive(Debug, Clone)]
pub struct PlantFault(Arc<dyn std::error::Error + Send + Sync>);

impl PartialEq for PlantFault {
    fn eq(&self, other: &PlantFault) -> bool {
        Arc::ptr_eq(&self.0, &other.0) || self.0.to_string() == other.0.to_string()
    }
}

impl std::fmt::Display for PlantFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for PlantFault {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

/// A port, its type and the first slot of its value: in the frame for an input, in the
/// executor's output buffer for an output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PortSlot {
    pub port: PortId,
    pub ty: Type,
    pub slot: u32,
}

/// The number of slots a value of type `ty` takes.
pub(crate) fn width(ty: Type) -> usize {
    if ty == Type::Vec2 {
        2
    } else {
        1
    }
}

/// The value of type `ty` whose first slot is `at`.
pub(crate) fn read_value(slots: &[f64], at: usize, ty: Type) -> Value {
    match ty {
        Type::Real => Value::Real(slots[at]),
        Type::Vec2 => Value::Vec2([slots[at], slots[at + 1]]),
        Type::Bool => Value::Bool(slots[at] != 0.0),
    }
}

/// Writes `value` into the slots from `at`.
pub(crate) fn write_value(slots: &mut [f64], at: usize, value: Value) {
    match value {
        Value::Real(x) => slots[at] = x,
        Value::Vec2([x, y]) => {
            slots[at] = x;
            slots[at + 1] = y;
        }
        Value::Bool(b) => slots[at] = if b { 1.0 } else { 0.0 },
    }
}

/// The writer a plant senses into: the ports the automaton reads, in the order it declares its
/// inputs (a port two inputs read appears twice), and their slots in the frame.
pub struct Inputs<'a> {
    table: &'a PortTable,
    ports: &'a [PortSlot],
    frame: &'a mut [f64],
    /// Per entry of `ports`: whether this sensing wrote it.
    written: &'a mut [bool],
}

impl<'a> Inputs<'a> {
    pub(crate) fn new(
        table: &'a PortTable,
        ports: &'a [PortSlot],
        frame: &'a mut [f64],
        written: &'a mut [bool],
    ) -> Inputs<'a> {
        written.iter_mut().for_each(|w| *w = false);
        Inputs {
            table,
            ports,
            frame,
            written,
        }
    }

    /// The ports the automaton reads.
    pub fn ports(&self) -> impl Iterator<Item = PortId> + '_ {
        self.ports.iter().map(|p| p.port)
    }

    /// Whether the automaton reads `port`.
    pub fn reads(&self, port: PortId) -> bool {
        self.ports.iter().any(|p| p.port == port)
    }

    /// The error of a value of the wrong type for `port`.
    fn wrong_type(&self, port: PortId, expected: Type, value: Value) -> PlantError {
        PlantError::PortType {
            port: self.table.decl(port).name.clone(),
            expected,
            value,
        }
    }

    /// Sets `port` (every input that reads it) to `value`. A port the automaton does not read
    /// is left alone; a value of another type than the port's, or an id the table does not
    /// have, is an error.
    pub fn set(&mut self, port: PortId, value: Value) -> Result<(), PlantError> {
        let Some(decl) = self.table.get(port) else {
            return Err(PlantError::NoSuchPort {
                index: port.index(),
                len: self.table.len(),
            });
        };
        if value.ty() != decl.ty {
            return Err(self.wrong_type(port, decl.ty, value));
        }
        for (i, p) in self.ports.iter().enumerate() {
            if p.port == port {
                write_value(self.frame, p.slot as usize, value);
                self.written[i] = true;
            }
        }
        Ok(())
    }

    /// Sets every port the automaton reads to `value(port)`. `None` (a port this plant gives
    /// no value) and a value of the wrong type are errors.
    pub fn fill(
        &mut self,
        mut value: impl FnMut(PortId) -> Option<Value>,
    ) -> Result<(), PlantError> {
        for i in 0..self.ports.len() {
            let p = self.ports[i];
            let Some(v) = value(p.port) else {
                return Err(self.missing_error(p.port));
            };
            if v.ty() != p.ty {
                return Err(self.wrong_type(p.port, p.ty, v));
            }
            write_value(self.frame, p.slot as usize, v);
            self.written[i] = true;
        }
        Ok(())
    }

    /// The value written for `port` in this sensing, if the automaton reads it (a plant that
    /// wraps another, adding noise for instance, reads what the inner one sensed).
    pub fn get(&self, port: PortId) -> Option<Value> {
        self.ports
            .iter()
            .zip(self.written.iter())
            .find(|(p, w)| p.port == port && **w)
            .map(|(p, _)| read_value(self.frame, p.slot as usize, p.ty))
    }

    /// The error of `port` read but not written.
    fn missing_error(&self, port: PortId) -> PlantError {
        PlantError::MissingInput {
            port: self.table.decl(port).name.clone(),
        }
    }

    /// The error of the first port read but not written, if one is.
    pub(crate) fn missing(&self) -> Option<PlantError> {
        self.ports
            .iter()
            .zip(self.written.iter())
            .find(|(_, w)| !**w)
            .map(|(p, _)| self.missing_error(p.port))
    }
}

/// What the automaton sends at one instant, by port: the outputs of the current behaviour, held
/// over the step (or the part of it until an event).
#[derive(Debug, Clone, Copy)]
pub struct Outputs<'a> {
    ports: &'a [PortSlot],
    values: &'a [f64],
}

impl<'a> Outputs<'a> {
    /// No outputs (a closed automaton's).
    pub const NONE: Outputs<'static> = Outputs {
        ports: &[],
        values: &[],
    };

    pub(crate) fn new(ports: &'a [PortSlot], values: &'a [f64]) -> Outputs<'a> {
        Outputs { ports, values }
    }

    /// The value sent to `port`; `None` when the automaton writes no output to it.
    pub fn get(&self, port: PortId) -> Option<Value> {
        self.ports
            .iter()
            .find(|p| p.port == port)
            .map(|p| read_value(self.values, p.slot as usize, p.ty))
    }

    /// The vector sent to `port`; `None` when nothing is sent to it or it is not a vec2 port.
    pub fn vec2(&self, port: PortId) -> Option<[f64; 2]> {
        match self.get(port)? {
            Value::Vec2(v) => Some(v),
            _ => None,
        }
    }

    /// The number sent to `port`; `None` when nothing is sent to it or it is not a real port.
    pub fn real(&self, port: PortId) -> Option<f64> {
        match self.get(port)? {
            Value::Real(x) => Some(x),
            _ => None,
        }
    }

    /// The value of type `ty` from slot `at` of the output buffer.
    pub(crate) fn at(&self, at: usize, ty: Type) -> Value {
        read_value(self.values, at, ty)
    }

    /// Every output port with its value, in the order the automaton declares them.
    pub fn iter(&self) -> impl Iterator<Item = (PortId, Value)> + 'a {
        let values = self.values;
        self.ports
            .iter()
            .map(move |p| (p.port, read_value(values, p.slot as usize, p.ty)))
    }
}

/// The slots of the automaton's inputs (in the frame) and outputs (in an output buffer, packed
/// in declaration order), by port; and the output buffer's length.
pub(crate) fn port_slots(
    model: &Model,
    code: &hexa_core::ir::Compiled,
) -> (Vec<PortSlot>, Vec<PortSlot>, usize) {
    let inputs = model
        .inputs
        .iter()
        .enumerate()
        .map(|(i, x)| PortSlot {
            port: x.port,
            ty: x.ty,
            slot: code.layout.input[i],
        })
        .collect();
    let outputs = (0..model.outputs.len())
        .map(|o| PortSlot {
            port: model.outputs[o].port,
            ty: model.outputs[o].ty,
            slot: output_offset(model, OutputId(o as u32)),
        })
        .collect();
    let len = output_offset(model, OutputId(model.outputs.len() as u32));
    (inputs, outputs, len as usize)
}

/// The first slot of output `o` in the output buffer, where the outputs are packed in the order
/// the automaton declares them (for one past the last, the buffer's length).
pub(crate) fn output_offset(model: &Model, o: OutputId) -> u32 {
    model.outputs[..o.index()]
        .iter()
        .map(|x| width(x.ty) as u32)
        .sum()
}
