//! The checked automaton: every name resolved to an index, every expression typed.
//!
//! This is what `sema` hands to the compiler (`ir`), the behaviour graph and the checker
//! (`analysis`). It holds no source text and no pest types; spans point into the file it came from.

pub use crate::ports::{Direction, PortId, PortTable};
use hexa_diag::Code;
pub use hexa_diag::Value;
use hexa_syntax::ast::{Axis, BinaryOp, Span, Type, UnaryOp};
use std::sync::Arc;

macro_rules! id_type {
    ($($(#[$m:meta])* $name:ident),* $(,)?) => {$(
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub u32);
        impl $name {
            pub fn index(self) -> usize { self.0 as usize }
        }
    )*};
}

id_type!(
    /// Index into `Model::params`.
    ParamId,
    /// Index into `Model::inputs`.
    InputId,
    /// Index into `Model::outputs`.
    OutputId,
    /// Index into `Model::vars`.
    VarId,
    /// Index into `Model::lets`.
    LetId,
    /// Index into `Model::guards`.
    GuardId,
    /// Index into `Model::behaviours`.
    BehaviourId,
    /// Index into `Model::edges`.
    EdgeId,
    /// Index into `Model::entries`: one per `entry(...)` written in the file.
    EntryId,
);

/// The op that `make` builds, run on the constants `args` as the machine runs it
/// (`ops::fold`), for a result of type `ty`: `None` where the machine would trap.
pub fn fold_value(
    make: impl FnOnce(crate::ops::Slot, &[crate::ops::Slot]) -> crate::ops::Op,
    args: &[Value],
    ty: Type,
) -> Option<Value> {
    let mut slots = [([0.0; 2], 0); 3];
    for (s, a) in slots.iter_mut().zip(args) {
        *s = a.slots();
    }
    let refs = slots.each_ref().map(|(s, n)| &s[..*n]);
    let w = if ty == Type::Vec2 { 2 } else { 1 };
    crate::ops::fold(make, &refs[..args.len()], w).map(|s| Value::from_slots(ty, s))
}

/// A checked range: per component `[lo, hi]`, evaluated from parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    Real { lo: f64, hi: f64 },
    Vec2 { x: [f64; 2], y: [f64; 2] },
}

#[derive(Debug, Clone, PartialEq)]
pub struct ParamInfo {
    pub name: String,
    pub ty: Type,
    /// The value after `--set` overrides.
    pub value: Value,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct InputInfo {
    pub name: String,
    pub ty: Type,
    /// The port, an id of `Model::ports`.
    pub port: PortId,
    pub range: Option<Range>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct OutputInfo {
    pub name: String,
    pub ty: Type,
    /// The port, an id of `Model::ports`.
    pub port: PortId,
    pub default: Option<TExpr>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct VarInfo {
    pub name: String,
    pub ty: Type,
    pub init: TExpr,
    pub range: Option<Range>,
    pub span: Span,
}

/// A `let` definition. `Model::lets` is in dependency order: a definition only refers to earlier
/// ones (directly or through named guards). `Model::definition_order` interleaves definitions and
/// guards for evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct LetInfo {
    pub name: String,
    pub value: TExpr,
    pub span: Span,
}

/// A named guard. `Model::guards` is in dependency order, like `Model::lets`.
#[derive(Debug, Clone, PartialEq)]
pub struct GuardInfo {
    pub name: String,
    pub value: TExpr,
    pub span: Span,
}

/// One `entry(EXPR)` occurrence: hidden state captured when a behaviour is entered.
#[derive(Debug, Clone, PartialEq)]
pub struct EntryInfo {
    pub expr: TExpr,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Flow {
    pub var: VarId,
    pub value: TExpr,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct BehaviourInfo {
    pub name: String,
    /// The `der` lines; a variable with none has a zero flow here.
    pub flows: Vec<Flow>,
    /// One entry per output, in `Model::outputs` order: the behaviour's own line, else the
    /// output's default. `None` only when neither exists (sema reports `missing-output`).
    pub outputs: Vec<Option<TExpr>>,
    pub invariants: Vec<TExpr>,
    pub span: Span,
    /// The span of the name in `behaviour NAME`.
    pub name_span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Reset {
    pub var: VarId,
    pub value: TExpr,
    pub span: Span,
}

/// Where an edge leaves from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Source {
    /// `any`: every behaviour except the target.
    Any,
    Behaviour(BehaviourId),
}

#[derive(Debug, Clone, PartialEq)]
pub struct EdgeInfo {
    pub source: Source,
    pub target: BehaviourId,
    pub guard: TExpr,
    pub resets: Vec<Reset>,
    pub span: Span,
    /// The findings the author states are intended for this edge (`allow CODE`), each one of
    /// `ALLOWABLE`.
    pub allows: Vec<Code>,
    /// Its place among the edges that join the same two behaviours, in file order: `(k, of)`,
    /// the k-th (from 1) of `of`. Counted once, when the model is made.
    pub parallel: (u32, u32),
}

/// The codes `allow` may name before an edge: what an author can intend. An overlap of two
/// edges is resolved by file order, which the author may want; the other findings are wrong
/// or unknown behaviour, and stay findings.
pub const ALLOWABLE: &[Code] = &[Code::OverlappingEdges];

#[derive(Debug, Clone, PartialEq)]
pub struct RequireInfo {
    pub cond: TExpr,
    pub message: String,
    pub span: Span,
}

/// A checked automaton.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub name: String,
    pub params: Vec<ParamInfo>,
    pub requires: Vec<RequireInfo>,
    pub inputs: Vec<InputInfo>,
    pub outputs: Vec<OutputInfo>,
    pub vars: Vec<VarInfo>,
    pub lets: Vec<LetInfo>,
    pub guards: Vec<GuardInfo>,
    pub entries: Vec<EntryInfo>,
    pub behaviours: Vec<BehaviourInfo>,
    pub initial: BehaviourId,
    pub initial_resets: Vec<Reset>,
    /// Every edge in file order.
    pub edges: Vec<EdgeInfo>,
    /// The ports of the plant the automaton was checked against: its inputs' and outputs' ids
    /// are this table's, and it runs only with a plant of this table.
    pub ports: Arc<PortTable>,
}

/// What an embedder reads of a model (`hexa::Model`): its name, behaviours, edges, parameters
/// and ports, through these methods. The fields are the layers' own (the compiler's, the
/// executor's, the checker's).
impl Model {
    /// The automaton's name (`automaton NAME`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// How many behaviours it has: their ids are `BehaviourId(0)` up to this, in file order.
    pub fn behaviour_count(&self) -> usize {
        self.behaviours.len()
    }

    /// The name of behaviour `b`.
    pub fn behaviour_name(&self, b: BehaviourId) -> &str {
        &self.behaviours[b.index()].name
    }

    /// The `initial` behaviour.
    pub fn initial(&self) -> BehaviourId {
        self.initial
    }

    /// How many edges it has: their ids are `EdgeId(0)` up to this, in file order.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Where edge `e` leaves from and where it goes.
    pub fn edge_ends(&self, e: EdgeId) -> (Source, BehaviourId) {
        let edge = &self.edges[e.index()];
        (edge.source, edge.target)
    }

    /// The value of parameter `name` (after `--set` and a scenario's `[params]`), if it has one.
    pub fn param_value(&self, name: &str) -> Option<Value> {
        self.params.iter().find(|p| p.name == name).map(|p| p.value)
    }

    /// The port table it was checked against (a plant's `Plant::ports`).
    pub fn ports(&self) -> &PortTable {
        &self.ports
    }
}

impl Model {
    /// Per behaviour, the edges tried from it, in file order, `any` edges included (but not an
    /// `any` edge whose target is that behaviour). One pass over the edges, then a merge per
    /// behaviour: linear in the number of behaviours, edges and `any` edges tried.
    pub fn edges_by_behaviour(&self) -> Vec<Vec<EdgeId>> {
        let mut own: Vec<Vec<EdgeId>> = vec![Vec::new(); self.behaviours.len()];
        let mut any: Vec<(EdgeId, BehaviourId)> = Vec::new();
        for (i, e) in self.edges.iter().enumerate() {
            let id = EdgeId(i as u32);
            match e.source {
                Source::Any => any.push((id, e.target)),
                Source::Behaviour(s) => own[s.index()].push(id),
            }
        }
        let any_len = any.len();
        own.into_iter()
            .enumerate()
            .map(|(b, own)| {
                let b = BehaviourId(b as u32);
                let mut any = any
                    .iter()
                    .filter(|(_, t)| *t != b)
                    .map(|(e, _)| *e)
                    .peekable();
                let mut own = own.into_iter().peekable();
                let mut out = Vec::with_capacity(own.len() + any_len);
                loop {
                    let next = match (own.peek(), any.peek()) {
                        (Some(o), Some(a)) if o < a => own.next(),
                        (Some(_), Some(_)) | (None, Some(_)) => any.next(),
                        (Some(_), None) => own.next(),
                        (None, None) => break,
                    };
                    out.extend(next);
                }
                out
            })
            .collect()
    }

    /// The first input bound to `port`, if any.
    pub fn input_for(&self, port: PortId) -> Option<InputId> {
        self.inputs
            .iter()
            .position(|i| i.port == port)
            .map(|i| InputId(i as u32))
    }

    /// The output bound to `port`, if any.
    pub fn output_for(&self, port: PortId) -> Option<OutputId> {
        self.outputs
            .iter()
            .position(|o| o.port == port)
            .map(|o| OutputId(o as u32))
    }

    /// Whether the automaton binds a port (else it is closed: it runs with any plant).
    pub fn binds_ports(&self) -> bool {
        !self.inputs.is_empty() || !self.outputs.is_empty()
    }

    pub fn behaviour_named(&self, name: &str) -> Option<BehaviourId> {
        self.behaviours
            .iter()
            .position(|b| b.name == name)
            .map(|i| BehaviourId(i as u32))
    }

    /// A human name for an edge: `source -> target`, and, where several edges join the same
    /// two behaviours, its place among them in the file: `avoid -> follow (2nd)`.
    pub fn edge_label(&self, e: EdgeId) -> String {
        let edge = &self.edges[e.index()];
        let src = match edge.source {
            Source::Any => "any",
            Source::Behaviour(b) => &self.behaviours[b.index()].name,
        };
        let label = format!("{} -> {}", src, self.behaviours[edge.target.index()].name);
        let (k, of) = edge.parallel;
        if of < 2 {
            return label;
        }
        let suffix = match (k % 10, k % 100) {
            (1, 11) | (2, 12) | (3, 13) => "th",
            (1, _) => "st",
            (2, _) => "nd",
            (3, _) => "rd",
            _ => "th",
        };
        format!("{label} ({k}{suffix})")
    }
}

/// The built-in functions: each an op of the table in `crate::ops`.
pub use crate::ops::Func;

/// A typed expression.
#[derive(Debug, Clone, PartialEq)]
pub struct TExpr {
    pub kind: TExprKind,
    pub ty: Type,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum TExprKind {
    /// A literal (numbers, `true`, `false`, `pi`).
    Const(Value),
    Param(ParamId),
    Input(InputId),
    Var(VarId),
    Let(LetId),
    Guard(GuardId),
    /// `t`: the time since the run began, s.
    Time,
    /// `dwell`: the time since the current behaviour was entered, s.
    Dwell,
    /// `entry(EXPR)`; the expression itself is `Model::entries[id].expr`.
    Entry(EntryId),
    Vec2(Box<TExpr>, Box<TExpr>),
    Field(Box<TExpr>, Axis),
    Unary(UnaryOp, Box<TExpr>),
    Binary(BinaryOp, Box<TExpr>, Box<TExpr>),
    /// |lhs − rhs| < tol, on reals.
    Within(Box<TExpr>, Box<TExpr>, Box<TExpr>),
    /// `if cond then a else b`: only the branch the condition picks is evaluated.
    If(Box<TExpr>, Box<TExpr>, Box<TExpr>),
    Call(Func, Vec<TExpr>),
}

impl TExpr {
    /// Calls `f` on this expression and every sub-expression, pre-order (not through names).
    pub fn walk<'a>(&'a self, f: &mut impl FnMut(&'a TExpr)) {
        f(self);
        match &self.kind {
            TExprKind::Vec2(a, b) | TExprKind::Binary(_, a, b) => {
                a.walk(f);
                b.walk(f);
            }
            TExprKind::Field(a, _) | TExprKind::Unary(_, a) => a.walk(f),
            TExprKind::Within(a, b, c) | TExprKind::If(a, b, c) => {
                a.walk(f);
                b.walk(f);
                c.walk(f);
            }
            TExprKind::Call(_, args) => args.iter().for_each(|a| a.walk(f)),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_by_behaviour_keep_file_order_with_any_edges_interleaved() {
        let src = "automaton e\nvar x: real = 0\n\
                   behaviour a { der x = 1 }\nbehaviour b { der x = 1 }\nbehaviour c { der x = 1 }\n\
                   initial a\n\
                   a -> b when x > 1\nany -> c when x > 2\nb -> a when x > 3\n\
                   a -> c when x > 4\nany -> a when x > 5\nc -> b when x > 6\n";
        let (file, d) = hexa_syntax::parse(src);
        assert!(d.is_empty(), "{d:?}");
        let checked = crate::sema::check(&file.unwrap(), &[], crate::ports::PortTable::none());
        let tried = checked.model.unwrap().edges_by_behaviour();
        let ids = |v: &[EdgeId]| v.iter().map(|e| e.0).collect::<Vec<_>>();
        // a: its own edges 0 and 3 and `any -> c` (1); not `any -> a` (4).
        assert_eq!(ids(&tried[0]), [0, 1, 3]);
        assert_eq!(ids(&tried[1]), [1, 2, 4]);
        // c: not `any -> c`.
        assert_eq!(ids(&tried[2]), [4, 5]);
    }
}
