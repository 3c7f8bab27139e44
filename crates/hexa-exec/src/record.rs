//! What a run shows as it goes: a [`Record`] per step, read by name or through a [`Handle`]
//! resolved once, and the [`Observer`]s that receive the records and events.

use super::plant::{output_offset, read_value, width, Outputs};
use super::{Event, SlideExit};
use hexa_core::ir::Compiled;
use hexa_core::sema::eval::{eval_with, finite};
use hexa_core::sema::model::{
    BehaviourId, GuardId, InputId, LetId, Model, OutputId, TExpr, TExprKind, Value, VarId,
};
use hexa_syntax::ast::Type;

/// One row of the trace: the state at a multiple of `dt` (from the run's start).
#[derive(Debug)]
pub struct Record<'a, S> {
    pub t_s: f64,
    /// The time since the behaviour was entered, s.
    pub dwell_s: f64,
    pub behaviour: BehaviourId,
    /// While the run slides between `behaviour` and another (`ChatterOptions::slide`): the
    /// other; the outputs are then the sliding combination of the two behaviours'.
    pub sliding: Option<BehaviourId>,
    /// The plant's state.
    pub plant: &'a S,
    /// What the behaviour sends during the step that starts here.
    outputs: Outputs<'a>,
    /// The frame's state part; see `Compiled::layout`.
    frame: &'a [f64],
    pub(crate) model: &'a Model,
    code: &'a Compiled,
}

impl<'a, S> Record<'a, S> {
    pub(crate) fn new(
        (t_s, dwell_s): (f64, f64),
        (behaviour, sliding): (BehaviourId, Option<BehaviourId>),
        plant: &'a S,
        outputs: Outputs<'a>,
        frame: &'a [f64],
        model: &'a Model,
        code: &'a Compiled,
    ) -> Record<'a, S> {
        Record {
            t_s,
            dwell_s,
            behaviour,
            sliding,
            plant,
            outputs,
            frame,
            model,
            code,
        }
    }

    /// The mode's index among [`mode_names`]: the behaviour's, or a sliding mode's after them.
    pub fn mode(&self) -> usize {
        let nb = self.model.behaviours.len();
        match self.sliding {
            None => self.behaviour.index(),
            Some(b) => nb + self.behaviour.index() * nb + b.index(),
        }
    }

    /// The behaviour the run slides toward from `behaviour`, while it slides.
    pub fn sliding(&self) -> Option<BehaviourId> {
        self.sliding
    }

    /// The mode's name: the behaviour's, or `a|b` while sliding between `a` and `b`.
    pub fn mode_name(&self) -> String {
        Mode {
            behaviour: self.behaviour,
            sliding: self.sliding,
        }
        .name(self.model)
    }

    /// What the behaviour sends during the step that starts here, by port.
    pub fn outputs(&self) -> &Outputs<'a> {
        &self.outputs
    }

    /// The value of an input, output or variable found once ([`Handle::find`]).
    pub fn get(&self, handle: Handle) -> Value {
        match handle.place {
            Place::Frame(s) => read_value(self.frame, s as usize, handle.ty),
            Place::Output(at) => self.outputs.at(at as usize, handle.ty),
        }
    }

    /// The value of the input, output or variable named `name`; `None` when the automaton has
    /// none of that name. It looks the name up on every call: an observer that reads a value at
    /// every row finds its [`Handle`] once.
    pub fn value(&self, name: &str) -> Option<Value> {
        Handle::find(self.model, self.code, name).map(|h| self.get(h))
    }

    /// The value of a recorded name ([`Probe`]) at this record: an input's or output's as it is,
    /// a `let`'s or named guard's evaluated on this record's state with the machine's ops (the
    /// value the run's code computes from the same state). `None` when it has no finite value
    /// here (a `let` that divides by zero in a behaviour that does not use it, say).
    pub fn probe(&self, probe: Probe) -> Option<Value> {
        let value = match probe {
            Probe::Value(h) => self.get(h),
            Probe::Let(l) => self.eval(&self.model.lets[l.index()].value)?,
            Probe::Guard(g) => self.eval(&self.model.guards[g.index()].value)?,
        };
        finite(value).then_some(value)
    }

    /// `e` at this record's state.
    fn eval(&self, e: &TExpr) -> Option<Value> {
        eval_with(e, &|x| self.leaf(x))
    }

    /// The value of a name an expression reads, at this record.
    fn leaf(&self, e: &TExpr) -> Option<Value> {
        let m = self.model;
        Some(match &e.kind {
            TExprKind::Param(p) => m.params[p.index()].value,
            TExprKind::Input(i) => self.get(Handle::input(m, self.code, *i)),
            TExprKind::Var(v) => self.get(Handle::var(m, self.code, *v)),
            TExprKind::Let(l) => self.eval(&m.lets[l.index()].value)?,
            TExprKind::Guard(g) => self.eval(&m.guards[g.index()].value)?,
            TExprKind::Time => Value::Real(self.t_s),
            TExprKind::Dwell => Value::Real(self.dwell_s),
            TExprKind::Entry(id) => {
                let slot = *self.code.layout.entry.get(id.index())? as usize;
                let ty = m.entries[id.index()].expr.ty;
                (slot + width(ty) <= self.frame.len()).then(|| read_value(self.frame, slot, ty))?
            }
            _ => return None,
        })
    }

    /// The state slots of the frame as the compiled code lays them out (`Compiled::layout`):
    /// for tools that work on the compiled code (the checker, benchmarks). Observers read values
    /// by name or handle.
    pub fn state_slots(&self) -> &'a [f64] {
        self.frame
    }
}

/// Where a value of a run is: found once by name, read at every record ([`Record::get`]). A
/// handle belongs to the automaton (and its compiled code) it was found in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Handle {
    place: Place,
    ty: Type,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Place {
    /// A state slot of the frame (an input or a variable).
    Frame(u32),
    /// An output: its first slot in the output buffer.
    Output(u32),
}

impl Handle {
    /// The input, output or variable named `name` (one namespace: at most one has it).
    pub fn find(model: &Model, code: &Compiled, name: &str) -> Option<Handle> {
        if let Some(i) = model.inputs.iter().position(|x| x.name == name) {
            return Some(Handle::input(model, code, InputId(i as u32)));
        }
        if let Some(o) = model.outputs.iter().position(|x| x.name == name) {
            return Some(Handle::output(model, OutputId(o as u32)));
        }
        let v = model.vars.iter().position(|x| x.name == name)?;
        Some(Handle::var(model, code, VarId(v as u32)))
    }

    /// Variable `v`.
    pub fn var(model: &Model, code: &Compiled, v: VarId) -> Handle {
        Handle {
            place: Place::Frame(code.layout.var[v.index()]),
            ty: model.vars[v.index()].ty,
        }
    }

    /// Input `i`.
    pub fn input(model: &Model, code: &Compiled, i: InputId) -> Handle {
        Handle {
            place: Place::Frame(code.layout.input[i.index()]),
            ty: model.inputs[i.index()].ty,
        }
    }

    /// Output `o`.
    pub fn output(model: &Model, o: OutputId) -> Handle {
        Handle {
            place: Place::Output(output_offset(model, o)),
            ty: model.outputs[o.index()].ty,
        }
    }

    /// The value's type.
    pub fn ty(&self) -> Type {
        self.ty
    }

    /// The number of components: 2 for a vec2, else 1.
    pub fn width(&self) -> usize {
        width(self.ty)
    }
}

/// A name a run records besides its variables (`hexa run --record`): an input (by its name or
/// its port's), an output, a `let` or a named guard.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Probe {
    /// An input or output, read as it is.
    Value(Handle),
    /// A `let`, evaluated at each record.
    Let(LetId),
    /// A named guard, evaluated at each record.
    Guard(GuardId),
}

impl Probe {
    /// The input (named, or by its port: `sensor.detected`), output, `let` or named guard
    /// called `name`; `None` for any other name, a variable's among them (the trace has them).
    pub fn find(model: &Model, code: &Compiled, name: &str) -> Option<Probe> {
        if let Some(l) = model.lets.iter().position(|x| x.name == name) {
            return Some(Probe::Let(LetId(l as u32)));
        }
        if let Some(g) = model.guards.iter().position(|x| x.name == name) {
            return Some(Probe::Guard(GuardId(g as u32)));
        }
        if let Some(port) = model.ports.id(name) {
            if let Some(i) = model.inputs.iter().position(|x| x.port == port) {
                return Some(Probe::Value(Handle::input(model, code, InputId(i as u32))));
            }
        }
        if model.vars.iter().any(|v| v.name == name) {
            return None;
        }
        Handle::find(model, code, name).map(Probe::Value)
    }

    /// The names [`Probe::find`] takes, in file order by kind (inputs, outputs, lets, guards):
    /// what an error offers instead of a name it does not know.
    pub fn names(model: &Model) -> Vec<&str> {
        let inputs = model.inputs.iter().map(|x| x.name.as_str());
        let outputs = model.outputs.iter().map(|x| x.name.as_str());
        let lets = model.lets.iter().map(|x| x.name.as_str());
        let guards = model.guards.iter().map(|x| x.name.as_str());
        inputs.chain(outputs).chain(lets).chain(guards).collect()
    }

    /// The value's type.
    pub fn ty(&self, model: &Model) -> Type {
        match self {
            Probe::Value(h) => h.ty(),
            Probe::Let(l) => model.lets[l.index()].value.ty,
            Probe::Guard(_) => Type::Bool,
        }
    }

    /// The trace's columns of the probe recorded as `name`: `name`, or `name.x` and `name.y`
    /// for a vec2.
    pub fn columns(&self, model: &Model, name: &str) -> Vec<String> {
        match self.ty(model) {
            Type::Vec2 => vec![format!("{name}.x"), format!("{name}.y")],
            _ => vec![name.to_string()],
        }
    }
}

/// Receives the trace and the events as the run goes (the CLI writes them to files).
pub trait Observer<S> {
    fn record(&mut self, _record: &Record<'_, S>) {}
    fn event(&mut self, _event: &Event) {}
    /// Asked after every step: `true` ends the run there with [`super::End::Interrupted`] (the
    /// CLI answers from its signal handler).
    fn stop_requested(&mut self) -> bool {
        false
    }
}

/// An observer that keeps nothing.
pub struct Discard;
impl<S> Observer<S> for Discard {}

impl<S, O: Observer<S> + ?Sized> Observer<S> for &mut O {
    fn record(&mut self, record: &Record<'_, S>) {
        (**self).record(record);
    }
    fn event(&mut self, event: &Event) {
        (**self).event(event);
    }
    fn stop_requested(&mut self) -> bool {
        (**self).stop_requested()
    }
}

/// Two observers of one run: each gets every record and event, in order; the run stops when
/// either asks.
impl<S, A: Observer<S>, B: Observer<S>> Observer<S> for (A, B) {
    fn record(&mut self, record: &Record<'_, S>) {
        self.0.record(record);
        self.1.record(record);
    }
    fn event(&mut self, event: &Event) {
        self.0.event(event);
        self.1.event(event);
    }
    fn stop_requested(&mut self) -> bool {
        // Both are asked: each may count the steps.
        let a = self.0.stop_requested();
        self.1.stop_requested() || a
    }
}

/// An observer that may be absent.
impl<S, O: Observer<S>> Observer<S> for Option<O> {
    fn record(&mut self, record: &Record<'_, S>) {
        if let Some(o) = self {
            o.record(record);
        }
    }
    fn event(&mut self, event: &Event) {
        if let Some(o) = self {
            o.event(event);
        }
    }
    fn stop_requested(&mut self) -> bool {
        self.as_mut().is_some_and(|o| o.stop_requested())
    }
}

/// A mode of a run: a behaviour, or the sliding mode between `behaviour` and `sliding`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Mode {
    pub behaviour: BehaviourId,
    pub sliding: Option<BehaviourId>,
}

impl Mode {
    /// The mode of behaviour `b`, not sliding.
    pub fn of(b: BehaviourId) -> Mode {
        Mode {
            behaviour: b,
            sliding: None,
        }
    }

    /// The behaviour's name, or `a|b` while sliding between `a` and `b`.
    pub fn name(&self, model: &Model) -> String {
        let name = |b: BehaviourId| model.behaviours[b.index()].name.as_str();
        match self.sliding {
            None => name(self.behaviour).to_string(),
            Some(b) => format!("{}|{}", name(self.behaviour), name(b)),
        }
    }

    /// The behaviours of the mode: one, or the two it slides between.
    pub fn behaviours(&self) -> impl Iterator<Item = BehaviourId> {
        std::iter::once(self.behaviour).chain(self.sliding)
    }
}

/// The most modes a [`Sequence`] keeps: the first [`SEQUENCE_HEAD`] a run entered and the last
/// [`SEQUENCE_TAIL`], with the number left out between them.
pub const SEQUENCE_HEAD: usize = 1 << 11;
pub const SEQUENCE_TAIL: usize = 1 << 11;

/// The modes in the order a run entered them (its behaviours, and the sliding modes `a|b`
/// where it slides), with the time of entry, s: an observer, since the sequence grows with the
/// switches (the executor's summary has a fixed size, so that a step allocates nothing). It
/// keeps the first [`SEQUENCE_HEAD`] and the last [`SEQUENCE_TAIL`] and counts those between,
/// so that its memory is bounded however many switches a run makes.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequence {
    head: Vec<(Mode, f64)>,
    /// The modes after the head, the last [`SEQUENCE_TAIL`] of them, a ring: the oldest at
    /// `next` once it is full.
    tail: Vec<(Mode, f64)>,
    next: usize,
    omitted: u64,
}

impl Sequence {
    /// The sequence of a run that starts in `behaviour` at `t_s` (`Compiled::initial` at 0 for
    /// [`super::Executor::new`]).
    pub fn new(behaviour: BehaviourId, t_s: f64) -> Sequence {
        Sequence {
            head: vec![(Mode::of(behaviour), t_s)],
            tail: Vec::new(),
            next: 0,
            omitted: 0,
        }
    }

    /// A mode entered at `t_s`.
    pub fn push(&mut self, mode: Mode, t_s: f64) {
        if self.head.len() < SEQUENCE_HEAD {
            self.head.push((mode, t_s));
        } else if self.tail.len() < SEQUENCE_TAIL {
            self.tail.push((mode, t_s));
        } else {
            self.tail[self.next] = (mode, t_s);
            self.next = (self.next + 1) % SEQUENCE_TAIL;
            self.omitted += 1;
        }
    }

    /// The first modes entered (all of them when none is left out).
    pub fn head(&self) -> &[(Mode, f64)] {
        &self.head
    }

    /// How many modes were entered after the head and before the tail, and left out.
    pub fn omitted(&self) -> u64 {
        self.omitted
    }

    /// The last modes entered after the head, in order.
    pub fn tail(&self) -> impl Iterator<Item = &(Mode, f64)> {
        self.tail[self.next..].iter().chain(&self.tail[..self.next])
    }

    /// The last mode entered.
    pub fn last(&self) -> Option<&(Mode, f64)> {
        match self.next {
            0 => self.tail.last().or(self.head.last()),
            n => self.tail.get(n - 1),
        }
    }
}

impl<S> Observer<S> for Sequence {
    fn event(&mut self, e: &Event) {
        match e {
            Event::Transition(tr) => self.push(Mode::of(tr.to), tr.t_s),
            Event::SlideStart {
                t_s,
                behaviours: [a, b],
                ..
            } => self.push(
                Mode {
                    behaviour: *a,
                    sliding: Some(*b),
                },
                *t_s,
            ),
            // Leaving into B, or by another edge, is a transition (its event follows); leaving
            // into A is none.
            Event::SlideEnd(sl) if sl.exit == SlideExit::Into(sl.behaviours[0]) => {
                self.push(Mode::of(sl.behaviours[0]), sl.t_end_s);
            }
            _ => {}
        }
    }
}

/// The modes that `paths` (lists of [`Record::mode`]s) hold, by index, with their names:
/// every behaviour at its own index, then each sliding mode `a|b` that occurs, in the order it
/// first does; the sliding modes in `paths` are renumbered to match. (A run of `n` behaviours
/// could slide in any of `n²` modes: only those it used are listed.)
pub fn modes(model: &Model, paths: &mut [&mut Vec<usize>]) -> Vec<(Mode, String)> {
    let n = model.behaviours.len();
    let mut modes: Vec<(Mode, String)> = (0..n)
        .map(|b| {
            let m = Mode::of(BehaviourId(b as u32));
            (m, m.name(model))
        })
        .collect();
    let mut renumbered: std::collections::HashMap<usize, usize> = Default::default();
    for path in paths.iter_mut() {
        for mode in path.iter_mut().filter(|m| **m >= n) {
            let next = modes.len();
            let index = *renumbered.entry(*mode).or_insert(next);
            if index == next {
                let (a, b) = ((*mode - n) / n, (*mode - n) % n);
                let m = Mode {
                    behaviour: BehaviourId(a as u32),
                    sliding: Some(BehaviourId(b as u32)),
                };
                modes.push((m, m.name(model)));
            }
            *mode = index;
        }
    }
    modes
}

/// The names of the modes that `paths` hold, by index ([`modes`]).
pub fn mode_names(model: &Model, paths: &mut [&mut Vec<usize>]) -> Vec<String> {
    modes(model, paths).into_iter().map(|(_, n)| n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sequence keeps its first and last modes in order, and counts those between.
    #[test]
    fn a_sequence_keeps_its_head_and_tail_and_counts_the_rest() {
        let mode = |k: usize| Mode::of(BehaviourId((k % 7) as u32));
        let mut seq = Sequence::new(BehaviourId(0), 0.0);
        let entered = SEQUENCE_HEAD + SEQUENCE_TAIL + 1000;
        let mut all = vec![(Mode::of(BehaviourId(0)), 0.0)];
        for k in 1..entered {
            seq.push(mode(k), k as f64);
            all.push((mode(k), k as f64));
            assert_eq!(seq.last(), all.last());
            if k < SEQUENCE_HEAD + SEQUENCE_TAIL {
                let kept: Vec<_> = seq.head().iter().chain(seq.tail()).copied().collect();
                if k % 997 == 0 {
                    assert_eq!(kept, all);
                }
            }
        }
        assert_eq!(seq.head(), &all[..SEQUENCE_HEAD]);
        assert_eq!(seq.omitted(), 1000);
        let tail: Vec<_> = seq.tail().copied().collect();
        assert_eq!(tail, all[entered - SEQUENCE_TAIL..]);
    }
}
