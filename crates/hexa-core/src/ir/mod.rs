//! `ir`: a checked `Model` lowered to register code for the executor and the checker.
//!
//! Every input, variable, `entry(...)` value, `t` and `dwell` gets a fixed slot in a flat `f64`
//! frame; parameters are folded in as constants; `let`s and named guards are inlined with common
//! subexpressions shared, so a step does no name look-up and no allocation, and a name that one
//! expression would lower twice is compiled once per program and shared, in a deferred form that
//! records the trap it would make for its uses to make (`Prog::shares`, `Prog::defer`). Per
//! behaviour there are three programs: `guards` (which edge fires first), `flows` (outputs and
//! `der` values) and `invariant`; per edge one `resets` program. Non-finite values trap at a
//! *site* that names the expression, so the executor can report it.

mod fuse;
pub mod vm;

use crate::ops::{self, Binary, Kind};
use crate::sema::model::*;
use hexa_syntax::ast::{Axis, BinaryOp, Span, Type, UnaryOp};
use std::collections::{HashMap, HashSet};
use std::sync::Arc;
use vm::{Op, Slot};

/// Where each piece of state lives in the frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// First slot of each input (two slots for a vec2).
    pub input: Vec<Slot>,
    /// First slot of each variable.
    pub var: Vec<Slot>,
    /// First slot of each captured `entry(...)` value.
    pub entry: Vec<Slot>,
    /// `t`, s.
    pub time: Slot,
    /// `dwell`, s.
    pub dwell: Slot,
    /// Slots below this hold state; temporaries follow.
    pub state_len: u32,
    /// The variables' slots, contiguous.
    pub vars: std::ops::Range<u32>,
}

/// A value a program produced: its first slot and its width (1, or 2 for a vec2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Out {
    pub slot: Slot,
    pub width: u8,
}

/// A straight-line (with forward jumps) piece of code.
///
/// `ops[..start]` load the constants it reads (each into its own slot of the constant region);
/// then come the total ops (the arithmetic and the deferred code of shared names: they never
/// trap, so they run unconditionally and are shared across short circuits), then the
/// comparisons, jumps and checks. In a behaviour's fused `step`, `fuse` has moved each total op
/// down to where its result is needed.
///
/// **Invariant:** validated when made and never changed after: every jump target is at most the
/// number of ops, and `reach` is one past the highest slot an op reads or writes (the machine
/// checks a frame's length against it once, not each slot access).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Code {
    ops: Vec<Op>,
    /// Where the constant loads end.
    start: usize,
    reach: usize,
}

impl Code {
    /// Validates `ops`, whose constant loads end at `start`. Panics on a jump target past the
    /// end or a `start` past it (the compiler makes neither).
    pub fn new(ops: Vec<Op>, start: usize) -> Code {
        assert!(
            start <= ops.len(),
            "constant loads end at {start} of {}",
            ops.len()
        );
        let mut reach = 0;
        for (pc, op) in ops.iter().enumerate() {
            if let Some(to) = op.target() {
                assert!(
                    to as usize <= ops.len(),
                    "op {pc} ({op:?}) jumps past the end"
                );
            }
            let reads = op.reads();
            for (s, w) in reads.iter().chain(op.writes()) {
                reach = reach.max(s as usize + w as usize);
            }
        }
        Code { ops, start, reach }
    }

    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// Where the constant loads end.
    pub fn start(&self) -> usize {
        self.start
    }

    /// One past the highest slot the code reads or writes: the shortest frame it runs on.
    pub fn reach(&self) -> usize {
        self.reach
    }

    /// Runs the whole code, constant loads included: works on any frame of `frame_len` slots.
    pub fn run(&self, frame: &mut [f64]) -> Result<(), vm::Trap> {
        vm::run_code(self, 0, frame)
    }

    /// Runs the code without its constant loads: for a frame made by `Compiled::frame`, whose
    /// constant region is loaded once (constant slots are never written by any code).
    pub fn run_loaded(&self, frame: &mut [f64]) -> Result<(), vm::Trap> {
        vm::run_code(self, self.start, frame)
    }
}

/// What a trap site is part of, for the error message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SiteContext {
    Guard(EdgeId),
    Output(BehaviourId, OutputId),
    Flow(BehaviourId, VarId),
    Invariant(BehaviourId),
    Reset(Option<EdgeId>, VarId),
    Entry(EntryId),
    Init(VarId),
}

impl SiteContext {
    /// What the site is part of, in the language of the file: "the guard (`g`) of edge `a -> b`",
    /// "output `v` of behaviour `b`", ... (shared by the executor's errors and the checker).
    pub fn describe(self, model: &Model) -> String {
        let b = |b: BehaviourId| &model.behaviours[b.index()].name;
        let var = |v: VarId| &model.vars[v.index()].name;
        match self {
            SiteContext::Guard(e) => {
                let named = match &model.edges[e.index()].guard.kind {
                    TExprKind::Guard(g) => format!(" (`{}`)", model.guards[g.index()].name),
                    _ => String::new(),
                };
                format!("the guard{named} of edge `{}`", model.edge_label(e))
            }
            SiteContext::Output(bi, o) => {
                format!(
                    "output `{}` of behaviour `{}`",
                    model.outputs[o.index()].name,
                    b(bi)
                )
            }
            SiteContext::Flow(bi, v) => format!("`der {}` in behaviour `{}`", var(v), b(bi)),
            SiteContext::Invariant(bi) => format!("the invariant of behaviour `{}`", b(bi)),
            SiteContext::Reset(Some(e), v) => {
                format!(
                    "the reset of `{}` on edge `{}`",
                    var(v),
                    model.edge_label(e)
                )
            }
            SiteContext::Reset(None, v) => format!("the reset of `{}` at `initial`", var(v)),
            SiteContext::Entry(_) => "an `entry(...)` value".into(),
            SiteContext::Init(v) => format!("the initial value of `{}`", var(v)),
        }
    }
}

/// A name an expression reads, and where its value is, for error messages.
#[derive(Debug, Clone, PartialEq)]
pub enum NameValue {
    Slot { name: String, slot: Slot, width: u8 },
    Const { name: String, value: Value },
}

/// An expression that can trap.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    pub span: Span,
    pub context: SiteContext,
    /// The names the whole expression reads (through `let`s and guards, to the leaves); shared
    /// by every site of one expression.
    pub names: Arc<[NameValue]>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CBehaviour {
    /// The edges tried from this behaviour, in file order.
    pub edges: Vec<EdgeId>,
    /// One instant of the behaviour: `guards`, then, when no edge fired, `flows` (sharing the
    /// arithmetic of both); the results are in `fired`, `step_outputs` and `step_ders`.
    pub step: Code,
    pub step_outputs: Vec<Out>,
    pub step_ders: Vec<Option<Out>>,
    /// Writes into `fired` the position in `edges` of the first edge whose guard holds, or −1.
    pub guards: Code,
    pub fired: Slot,
    /// Computes every output and every `der` value.
    pub flows: Code,
    pub outputs: Vec<Out>,
    /// One per variable, `None` when this behaviour has no `der` for it (a zero flow).
    pub ders: Vec<Option<Out>>,
    /// Writes 1 into `holds` when every invariant holds (relaxed by `inv_tol`).
    pub invariant: Code,
    pub holds: Slot,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CEdge {
    pub target: BehaviourId,
    /// The guard alone, for the checker: writes its value to `guard_out`.
    pub guard: Code,
    pub guard_out: Slot,
    /// Evaluates every reset on the state before the edge, then writes the variables.
    pub resets: Code,
}

/// The executable form of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Compiled {
    pub layout: Layout,
    /// Length of the frame every program runs on.
    pub frame_len: usize,
    /// The constant region: every constant any code reads, by slot.
    pub consts: Vec<(Slot, f64)>,
    pub sites: Vec<Site>,
    pub behaviours: Vec<CBehaviour>,
    pub edges: Vec<CEdge>,
    /// Writes the initial value of every variable.
    pub var_init: Code,
    /// The `initial ... do` resets.
    pub initial_resets: Code,
    /// Captures every `entry(...)` value into its slot (run on entering a behaviour).
    pub entry_capture: Code,
    pub initial: BehaviourId,
}

impl Compiled {
    /// The behaviour a run starts in (an embedder's way in; the fields are the executor's).
    pub fn initial(&self) -> BehaviourId {
        self.initial
    }

    /// The ops of every program: the compiled size that must grow linearly with the file.
    pub fn op_count(&self) -> usize {
        let b = self.behaviours.iter().map(|b| {
            b.step.ops().len()
                + b.guards.ops().len()
                + b.flows.ops().len()
                + b.invariant.ops().len()
        });
        let e = self
            .edges
            .iter()
            .map(|e| e.guard.ops().len() + e.resets.ops().len());
        b.chain(e).sum::<usize>()
            + self.var_init.ops().len()
            + self.initial_resets.ops().len()
            + self.entry_capture.ops().len()
    }

    /// A frame for this code: zero state, the constant region loaded.
    pub fn frame(&self) -> Vec<f64> {
        let mut f = vec![0.0; self.frame_len];
        for &(slot, v) in &self.consts {
            f[slot as usize] = v;
        }
        f
    }
}

/// Options that change the code.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompileOptions {
    /// How far an invariant may be violated before it fails (docs/language.md: `inv_tol`).
    pub inv_tol: f64,
    /// Whether the executor's step programs go through `fuse` (superinstructions, threaded
    /// jumps, constant operands as immediates, arithmetic sunk to its uses). On by default; off
    /// only to compare the two.
    pub fuse: bool,
}

impl Default for CompileOptions {
    fn default() -> Self {
        CompileOptions {
            inv_tol: 1e-6,
            fuse: true,
        }
    }
}

fn width(ty: Type) -> u8 {
    match ty {
        Type::Vec2 => 2,
        _ => 1,
    }
}

/// Lowers a checked model. Compilation cannot fail on a model `sema` accepted.
///
/// Two passes (rarely more): the first finds the constants, so that the second can place the
/// constant region right after the state and the temporaries after it, and the names to share
/// (a `let` or guard whose body one top-level expression would lower twice), so that the
/// second lowers every use of them as a use of their one shared value. A pass that finds more
/// of either than the one before runs again with them.
pub fn compile(model: &Model, options: CompileOptions) -> Compiled {
    let (first, mut shared) = compile_with(model, options, None, HashSet::new());
    let mut consts = first.consts;
    loop {
        let known = shared.len();
        let (code, found) = compile_with(model, options, Some(&consts), shared);
        if code.consts.len() <= consts.len() && found.len() == known {
            return code;
        }
        consts = code.consts;
        shared = found;
    }
}

fn compile_with(
    model: &Model,
    options: CompileOptions,
    known: Option<&[(Slot, f64)]>,
    shared: HashSet<NameKey>,
) -> (Compiled, HashSet<NameKey>) {
    let mut next = 0u32;
    let mut alloc = |ty: Type| {
        let s = next;
        next += width(ty) as u32;
        s
    };
    let input: Vec<Slot> = model.inputs.iter().map(|i| alloc(i.ty)).collect();
    let var: Vec<Slot> = model.vars.iter().map(|v| alloc(v.ty)).collect();
    let entry = model.entries.iter().map(|e| alloc(e.expr.ty)).collect();
    let time = alloc(Type::Real);
    let dwell = alloc(Type::Real);
    let vars_start = var.first().copied().unwrap_or(0);
    let vars_len: u32 = model.vars.iter().map(|v| width(v.ty) as u32).sum();
    let vars = vars_start..vars_start + vars_len;
    let layout = Layout {
        input,
        var,
        entry,
        time,
        dwell,
        state_len: next,
        vars,
    };
    let n_consts = known.map_or(1 << 24, |k| k.len() as u32);
    let mut cx = Ctx {
        model,
        layout: &layout,
        sites: Vec::new(),
        frame_len: layout.state_len as usize,
        consts: HashMap::new(),
        const_list: Vec::new(),
        temp_base: layout.state_len + n_consts,
        names_of: HashMap::new(),
        shared,
    };

    let mut behaviours = Vec::with_capacity(model.behaviours.len());
    let tried = model.edges_by_behaviour();
    for ((bi, b), edges) in model.behaviours.iter().enumerate().zip(tried) {
        let bid = BehaviourId(bi as u32);

        // guards, alone (for locating crossings) and followed by the flows (one instant)
        let (guards, fired) = cx.guards(&edges, None);
        let mut step_parts = None;
        let (step, step_fired) = cx.guards(&edges, Some((b, bid, &mut step_parts)));
        let (step_outputs, step_ders) = step_parts.expect("the step program lowers the flows");
        let step = if options.fuse {
            let results: Vec<Out> = step_outputs
                .iter()
                .chain(step_ders.iter().flatten())
                .copied()
                .collect();
            fuse::fuse(&step, step_fired, &results)
        } else {
            step
        };

        // flows and outputs
        let mut p = cx.program(0.0);
        let (outputs, ders) = p.flows(b, bid);
        let flows = p.finish();

        // invariants, relaxed
        let mut p = cx.program(options.inv_tol);
        let holds = p.temp(1);
        p.ops.push(Op::Const(holds, 1.0));
        let mut patch = Vec::new();
        for inv in &b.invariants {
            p.root(SiteContext::Invariant(bid), inv.span, inv);
            let v = p.lower(inv);
            let s = p.slot_of(v);
            p.ops.push(Op::Copy(holds, s));
            patch.push(p.ops.len());
            p.ops.push(Op::JumpIfFalse(holds, 0));
        }
        let end = p.ops.len() as u32;
        for i in patch {
            if let Op::JumpIfFalse(s, _) = p.ops[i] {
                p.ops[i] = Op::JumpIfFalse(s, end);
            }
        }
        let invariant = p.finish();

        behaviours.push(CBehaviour {
            edges,
            step,
            step_outputs,
            step_ders,
            guards,
            fired,
            flows,
            outputs,
            ders,
            invariant,
            holds,
        });
    }

    let edges = model
        .edges
        .iter()
        .enumerate()
        .map(|(ei, e)| {
            let id = EdgeId(ei as u32);
            let mut p = cx.program(0.0);
            p.root(SiteContext::Guard(id), e.guard.span, &e.guard);
            let v = p.lower(&e.guard);
            let guard_out = p.slot_of(v);
            let guard = p.finish();
            CEdge {
                target: e.target,
                guard,
                guard_out,
                resets: cx.resets(&e.resets, Some(id)),
            }
        })
        .collect();
    let initial_resets = cx.resets(&model.initial_resets, None);

    let mut p = cx.program(0.0);
    let mut writes = Vec::new();
    for (vi, v) in model.vars.iter().enumerate() {
        p.root(SiteContext::Init(VarId(vi as u32)), v.init.span, &v.init);
        let val = p.lower(&v.init);
        let out = p.materialize(val, v.ty);
        writes.push((layout.var[vi], out));
    }
    for (dst, out) in writes {
        for k in 0..out.width as u32 {
            p.ops.push(Op::Copy(dst + k, out.slot + k));
        }
    }
    let var_init = p.finish();

    let mut p = cx.program(0.0);
    let mut writes = Vec::new();
    for (ei, e) in model.entries.iter().enumerate() {
        p.root(SiteContext::Entry(EntryId(ei as u32)), e.span, &e.expr);
        let val = p.lower(&e.expr);
        let out = p.materialize(val, e.expr.ty);
        writes.push((layout.entry[ei], out));
    }
    for (dst, out) in writes {
        for k in 0..out.width as u32 {
            p.ops.push(Op::Copy(dst + k, out.slot + k));
        }
    }
    let entry_capture = p.finish();

    let frame_len = cx.frame_len;
    let sites = cx.sites;
    let consts = cx.const_list;
    let shared = cx.shared;
    let code = Compiled {
        layout,
        frame_len,
        consts,
        sites,
        behaviours,
        edges,
        var_init,
        initial_resets,
        entry_capture,
        initial: model.initial,
    };
    (code, shared)
}

struct Ctx<'m> {
    model: &'m Model,
    layout: &'m Layout,
    sites: Vec<Site>,
    frame_len: usize,
    /// Constant slots by value bits (x, y, width).
    consts: HashMap<(u64, u64, u8), Slot>,
    const_list: Vec<(Slot, f64)>,
    /// Temporaries start here, after the constant region.
    temp_base: u32,
    /// The names each top-level expression reads, by the expression's address.
    names_of: HashMap<usize, Arc<[NameValue]>>,
    /// The names whose uses are lowered as uses of their shared value (`Prog::shares`).
    shared: HashSet<NameKey>,
}

impl<'m> Ctx<'m> {
    /// The guards of `edges` in file order: writes into the returned slot the position of the
    /// first that holds, or −1. With `flows`, the behaviour's flows follow when none holds.
    #[allow(clippy::type_complexity)]
    fn guards(
        &mut self,
        edges: &[EdgeId],
        flows: Option<(
            &'m BehaviourInfo,
            BehaviourId,
            &mut Option<(Vec<Out>, Vec<Option<Out>>)>,
        )>,
    ) -> (Code, Slot) {
        let model = self.model;
        let mut p = self.program(0.0);
        let fired = p.temp(1);
        let mut to_end = Vec::new();
        for (k, &e) in edges.iter().enumerate() {
            let guard = &model.edges[e.index()].guard;
            p.root(SiteContext::Guard(e), guard.span, guard);
            let mut falses = Vec::new();
            let mark = p.mark();
            p.cond(guard, &mut falses);
            p.ops.push(Op::Const(fired, k as f64));
            to_end.push(p.ops.len());
            p.ops.push(Op::Jump(0));
            // What the guard's later conjuncts computed is not known when it failed early.
            p.undo(mark);
            let next = p.ops.len() as u32;
            p.patch(&falses, next);
        }
        p.ops.push(Op::Const(fired, -1.0));
        if let Some((b, bid, parts)) = flows {
            *parts = Some(p.flows(b, bid));
        }
        let end = p.ops.len() as u32;
        p.patch(&to_end, end);
        (p.finish(), fired)
    }

    fn program<'c>(&'c mut self, tol: f64) -> Prog<'c, 'm> {
        let next = self.temp_base;
        Prog {
            cx: self,
            ops: Vec::new(),
            prefix: Vec::new(),
            pre: Vec::new(),
            pre_cse: HashMap::new(),
            late: HashSet::new(),
            next,
            cse: Scoped::default(),
            names: Scoped::default(),
            inlined: HashSet::new(),
            deferred: HashMap::new(),
            tol,
            site_context: None,
            site_of: HashMap::new(),
        }
    }

    fn resets(&mut self, resets: &'m [Reset], edge: Option<EdgeId>) -> Code {
        let layout = self.layout;
        let mut p = self.program(0.0);
        let mut writes = Vec::new();
        for r in resets {
            p.root(SiteContext::Reset(edge, r.var), r.value.span, &r.value);
            let v = p.lower(&r.value);
            let out = p.materialize(v, r.value.ty);
            writes.push((layout.var[r.var.index()], out));
        }
        for (dst, out) in writes {
            for k in 0..out.width as u32 {
                p.ops.push(Op::Copy(dst + k, out.slot + k));
            }
        }
        p.finish()
    }
}

/// A value during lowering: known at compile time, or in a slot.
#[derive(Debug, Clone, Copy, PartialEq)]
enum V {
    K(Value),
    S(Slot),
}

/// A key for sharing common subexpressions: an op's (`ops::Key`), a vec2 made of two slots, a
/// constant slot's load, a deferred comparison (by its op and its span, so that the trap it
/// records is its own comparison's), or the check of a deferred trap slot.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    Op(ops::Key),
    Vec2(Slot, Slot),
    Load(Slot),
    Try(ops::Key, u32, u32),
    Check(Slot),
}

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum NameKey {
    Let(u32),
    Guard(u32),
}

/// A map that can forget what was inserted since a mark (an undo log, so that leaving a branch
/// costs what the branch added, not the size of the map).
struct Scoped<K, T> {
    map: HashMap<K, T>,
    /// Each insertion, with the value it replaced.
    log: Vec<(K, Option<T>)>,
}

impl<K, T> Default for Scoped<K, T> {
    fn default() -> Self {
        Scoped {
            map: HashMap::new(),
            log: Vec::new(),
        }
    }
}

impl<K: Copy + Eq + std::hash::Hash, T> Scoped<K, T> {
    fn get(&self, k: &K) -> Option<&T> {
        self.map.get(k)
    }

    fn insert(&mut self, k: K, v: T) {
        let old = self.map.insert(k, v);
        self.log.push((k, old));
    }

    fn mark(&self) -> usize {
        self.log.len()
    }

    /// Forgets every insertion made since `mark`.
    fn undo(&mut self, mark: usize) {
        while self.log.len() > mark {
            let (k, old) = self.log.pop().expect("the log is longer than the mark");
            match old {
                Some(v) => self.map.insert(k, v),
                None => self.map.remove(&k),
            };
        }
    }
}

/// A step of `Prog::lower`'s walk.
enum Task<'m> {
    /// Lower this expression (its value ends on the value stack).
    Lower(&'m TExpr),
    /// The value on top of the stack is this name's.
    Name(NameKey),
    /// Combine the operands of this operator, on top of the stack.
    Combine(&'m TExpr),
    /// The left side of an `and`/`or` is on top of the stack; its right side follows.
    Logic(BinaryOp, &'m TExpr),
    /// The right side is on top: join it (the result slot and the jump to patch, unless the
    /// left side was a constant) and forget the branch back to the mark.
    LogicEnd(BinaryOp, Option<(Slot, usize)>, (usize, usize)),
    /// The condition of this `if` is on top of the stack; its branches follow.
    IfThen(&'m TExpr),
    /// The `then` branch is on top: the condition's slot, the index of the jump to the `else`
    /// branch, and the mark to forget the branch back to.
    IfElse(&'m TExpr, Slot, usize, (usize, usize)),
    /// The `else` branch is on top, the `then` branch under it: join them (the condition's slot,
    /// the index of the jump over the `else` branch, that of the jump to it if there is one, the
    /// mark).
    IfEnd(&'m TExpr, Slot, usize, Option<usize>, (usize, usize)),
}

struct Prog<'c, 'm> {
    cx: &'c mut Ctx<'m>,
    /// Comparisons, jumps, checks and writes, in order.
    ops: Vec<Op>,
    /// Constant loads.
    prefix: Vec<Op>,
    /// Total arithmetic, shared program-wide.
    pre: Vec<Op>,
    pre_cse: HashMap<Key, Slot>,
    /// The slots written by `ops` rather than `pre` (a comparison's truth, the value an `if`
    /// chose, and what is computed from them): arithmetic reading one stays in `ops`, after it.
    late: HashSet<Slot>,
    next: u32,
    /// What the code so far computed that is not total (comparisons and their like), and the
    /// values of the names lowered so far: both forgotten at the end of a branch.
    cse: Scoped<Key, Slot>,
    names: Scoped<NameKey, V>,
    /// The names whose bodies the top-level expression being lowered has lowered inline.
    inlined: HashSet<NameKey>,
    /// The deferred values of the names lowered so far (in `pre`, program-wide).
    deferred: HashMap<NameKey, D>,
    /// Tolerance applied to ordering comparisons (invariants only).
    tol: f64,
    /// The top-level expression being lowered, for trap sites.
    site_context: Option<(SiteContext, Span, &'m TExpr)>,
    /// Sites made by this program, by span (reused while the context is the same).
    site_of: HashMap<(u32, u32), u32>,
}

impl<'c, 'm> Prog<'c, 'm> {
    fn finish(self) -> Code {
        self.cx.frame_len = self.cx.frame_len.max(self.next as usize);
        let start = self.prefix.len();
        let offset = (start + self.pre.len()) as u32;
        let mut ops = self.prefix;
        ops.extend(self.pre);
        ops.extend(self.ops.into_iter().map(|op| op.retarget(|to| to + offset)));
        Code::new(ops, start)
    }

    /// Starts lowering the top-level expression `expr` (for trap sites: what it is part of, and
    /// its span where a site has none of its own).
    fn root(&mut self, context: SiteContext, span: Span, expr: &'m TExpr) {
        self.site_context = Some((context, span, expr));
        self.inlined.clear();
    }

    /// Whether a use of the name `key`, whose value this branch does not know, is lowered as a
    /// use of the name's shared value: the name is shared, or becomes so now, where the
    /// top-level expression being lowered has lowered its body once already (a branch that
    /// used it forgot its value). Otherwise its body is lowered here, inline. So each top-level
    /// expression lowers each name's body at most once, and code is linear in the file
    /// however the names nest: `guard k2 = (x > 2 or k1) and not (x < 2 and k1)` would
    /// double per level.
    fn shares(&mut self, key: NameKey) -> bool {
        if self.cx.shared.contains(&key) {
            return true;
        }
        if self.inlined.insert(key) {
            return false;
        }
        self.cx.shared.insert(key);
        true
    }

    /// A use of the shared name `e`: its deferred value (`defer`), checked here, where the
    /// expression evaluates it: a comparison inside it that would have trapped traps now, at
    /// this use, as it would have where the body was inline.
    fn use_shared(&mut self, e: &'m TExpr) -> V {
        let d = self.defer(e);
        if let Some(p) = d.trap {
            let key = Key::Check(p);
            if self.cse.get(&key).is_none() {
                let site = self.site(Some(e.span));
                self.ops.push(Op::CheckTrap(p, site));
                self.cse.insert(key, p);
            }
        }
        d.v
    }

    /// Where the branch-local tables stand, to forget a branch with `undo`.
    fn mark(&self) -> (usize, usize) {
        (self.cse.mark(), self.names.mark())
    }

    /// Forgets what was computed and named since `mark`: it was in a branch that may not run.
    fn undo(&mut self, (cse, names): (usize, usize)) {
        self.cse.undo(cse);
        self.names.undo(names);
    }

    /// Points the jumps at `at` (indices into `ops`) to `to`.
    fn patch(&mut self, at: &[usize], to: u32) {
        for &i in at {
            self.ops[i] = self.ops[i].retarget(|_| to);
        }
    }

    /// Emits a jump (to be patched, its index pushed on `falses`) taken when the boolean `e` is
    /// false, and falls through when it holds: conjunctions become a row of fused
    /// compare-and-branch ops, with `and`'s short circuit as control flow. The conjuncts are
    /// taken from a work list, not by recursion, so a chain of named guards of any length
    /// lowers in constant stack.
    fn cond(&mut self, e: &'m TExpr, falses: &mut Vec<usize>) {
        let model = self.cx.model;
        let mut todo = vec![e];
        while let Some(e) = todo.pop() {
            match &e.kind {
                TExprKind::Binary(BinaryOp::And, a, b) => {
                    todo.push(b);
                    todo.push(a);
                }
                TExprKind::Guard(_) | TExprKind::Let(_) => {
                    let (key, value) = name_of(model, e);
                    if self.names.get(&key).is_none() && !self.shares(key) {
                        todo.push(value);
                    } else {
                        let v = self.lower(e);
                        self.cond_value(v, falses);
                    }
                }
                TExprKind::Binary(
                    op @ (BinaryOp::Lt
                    | BinaryOp::Le
                    | BinaryOp::Gt
                    | BinaryOp::Ge
                    | BinaryOp::Eq
                    | BinaryOp::Ne),
                    a,
                    b,
                ) => {
                    let (l, r) = (self.lower(a), self.lower(b));
                    if let (V::K(_), V::K(_)) = (l, r) {
                        let v = self.lower(e);
                        self.cond_value(v, falses);
                        continue;
                    }
                    let cmp = ops::Cmp::of(*op).expect("a comparison operator");
                    let (sl, sr) = (self.slot_of(l), self.slot_of(r));
                    let site = self.site(Some(e.span));
                    falses.push(self.ops.len());
                    self.ops.push(Op::Branch(sl, sr, cmp, self.tol, site, 0));
                }
                TExprKind::Within(a, b, t) => {
                    let (x, y, w) = (self.lower(a), self.lower(b), self.lower(t));
                    let (sx, sy, sw) = (self.slot_of(x), self.slot_of(y), self.slot_of(w));
                    let site = self.site(Some(e.span));
                    falses.push(self.ops.len());
                    self.ops.push(Op::BranchWithin(sx, sy, sw, site, 0));
                }
                _ => {
                    let v = self.lower(e);
                    self.cond_value(v, falses)
                }
            }
        }
    }

    fn cond_value(&mut self, v: V, falses: &mut Vec<usize>) {
        match v {
            V::K(Value::Bool(true)) => {}
            V::K(_) => {
                falses.push(self.ops.len());
                self.ops.push(Op::Jump(0));
            }
            V::S(s) => {
                falses.push(self.ops.len());
                self.ops.push(Op::JumpIfFalse(s, 0));
            }
        }
    }

    fn temp(&mut self, w: u8) -> Slot {
        let s = self.next;
        self.next += w as u32;
        s
    }

    /// The outputs and `der` values of behaviour `b`, each in a checked slot.
    fn flows(&mut self, b: &'m BehaviourInfo, bid: BehaviourId) -> (Vec<Out>, Vec<Option<Out>>) {
        let model = self.cx.model;
        let mut outputs = Vec::with_capacity(model.outputs.len());
        for (oi, o) in b.outputs.iter().enumerate() {
            let oid = OutputId(oi as u32);
            // An output with neither a line nor a default (sema reports `missing-output`, and
            // the CLI compiles no model with errors) is undefined: it traps when sent.
            let expr = o.as_ref().or(model.outputs[oi].default.as_ref()).unwrap_or(
                match model.outputs[oi].ty {
                    Type::Vec2 => &MISSING_VEC2,
                    _ => &MISSING_REAL,
                },
            );
            self.root(SiteContext::Output(bid, oid), b.name_span, expr);
            let v = self.lower(expr);
            outputs.push(self.materialize(v, expr.ty));
        }
        let mut ders = vec![None; model.vars.len()];
        for flow in &b.flows {
            self.root(
                SiteContext::Flow(bid, flow.var),
                flow.value.span,
                &flow.value,
            );
            let v = self.lower(&flow.value);
            ders[flow.var.index()] = Some(self.materialize(v, flow.value.ty));
        }
        (outputs, ders)
    }

    /// A slot holding `v`: a constant gets a slot of the constant region (shared by all code,
    /// never written) and a load in this code's prefix.
    fn slot_of(&mut self, v: V) -> Slot {
        match v {
            V::S(s) => s,
            V::K(k) => {
                let (x, y) = match k {
                    Value::Real(x) => (x, None),
                    Value::Bool(b) => (if b { 1.0 } else { 0.0 }, None),
                    Value::Vec2([x, y]) => (x, Some(y)),
                };
                let w = if y.is_some() { 2 } else { 1 };
                let key = (x.to_bits(), y.map_or(0, f64::to_bits), w);
                let cx = &mut *self.cx;
                let s = match cx.consts.get(&key) {
                    Some(&s) => s,
                    None => {
                        let s = cx.layout.state_len + cx.const_list.len() as u32;
                        cx.const_list.push((s, x));
                        if let Some(y) = y {
                            cx.const_list.push((s + 1, y));
                        }
                        cx.consts.insert(key, s);
                        s
                    }
                };
                if self.pre_cse.insert(Key::Load(s), s).is_none() {
                    self.prefix.push(Op::Const(s, x));
                    if let Some(y) = y {
                        self.prefix.push(Op::Const(s + 1, y));
                    }
                }
                s
            }
        }
    }

    /// Puts `v` in a slot of its own type width, for a result the executor reads.
    fn materialize(&mut self, v: V, ty: Type) -> Out {
        let slot = self.slot_of(v);
        let w = width(ty);
        let site = self.site(None);
        self.ops.push(Op::CheckFinite(slot, w, site));
        Out { slot, width: w }
    }

    /// The trap site for the expression being lowered (one per top-level expression and span).
    fn site(&mut self, span: Option<Span>) -> u32 {
        let (context, top_span, expr) = self
            .site_context
            .expect("a site context is set before lowering");
        let span = span.unwrap_or(top_span);
        let key = (span.start, span.end);
        if let Some(&s) = self.site_of.get(&key) {
            if self.cx.sites[s as usize].context == context {
                return s;
            }
        }
        let cx = &mut *self.cx;
        // One list per top-level expression, shared by all its sites (by the expression's
        // address: the model outlives the compilation).
        let names = cx
            .names_of
            .entry(expr as *const TExpr as usize)
            .or_insert_with(|| names_of(cx.model, cx.layout, expr).into())
            .clone();
        let id = self.cx.sites.len() as u32;
        self.cx.sites.push(Site {
            span,
            context,
            names,
        });
        self.site_of.insert(key, id);
        id
    }

    /// Emits `make(dst, slots)` reading `args`, sharing an identical earlier op, or folds it
    /// when every argument is a constant (by running the op as the machine does: `ops::fold`).
    fn emit(&mut self, args: &[V], out_ty: Type, make: impl Fn(Slot, &[Slot]) -> Op) -> V {
        let w = width(out_ty);
        if let Some(k) = fold(&make, args, out_ty) {
            return V::K(k);
        }
        let slots: Vec<Slot> = args.iter().map(|a| self.slot_of(*a)).collect();
        let op = make(0, &slots);
        let key = Key::Op(op.key());
        // Total arithmetic runs unconditionally (it cannot trap, so evaluating it early is
        // invisible) and is shared program-wide, unless it reads a value computed behind the
        // jumps; the rest keeps its place behind the jumps.
        let total = op.is_total() && !self.reads_late(&op);
        let known = if total {
            self.pre_cse.get(&key)
        } else {
            self.cse.get(&key)
        };
        if let Some(&s) = known {
            return V::S(s);
        }
        let d = self.temp(w);
        if total {
            self.pre.push(make(d, &slots));
            self.pre_cse.insert(key, d);
        } else {
            self.ops.push(make(d, &slots));
            self.cse.insert(key, d);
            self.mark_late(d, w);
        }
        V::S(d)
    }

    /// Whether `op` reads a slot written behind the jumps.
    fn reads_late(&self, op: &Op) -> bool {
        op.reads()
            .iter()
            .any(|(s, w)| (s..s + w as u32).any(|k| self.late.contains(&k)))
    }

    fn mark_late(&mut self, d: Slot, w: u8) {
        self.late.extend(d..d + w as u32);
    }

    /// Lowers `e` to a value. The tree is walked with an explicit work list rather than by
    /// recursion: a `let` or guard is inlined where it is used, so a chain of definitions each
    /// using the one before is as deep as it is long, and must not cost stack. The ops come out
    /// in the order a left-to-right post-order walk gives them.
    fn lower(&mut self, e: &'m TExpr) -> V {
        let mut tasks = vec![Task::Lower(e)];
        let mut vals: Vec<V> = Vec::new();
        while let Some(task) = tasks.pop() {
            match task {
                Task::Lower(e) => self.lower_node(e, &mut tasks, &mut vals),
                Task::Name(key) => {
                    let v = *vals.last().expect("a name's value was lowered");
                    self.names.insert(key, v);
                }
                Task::Combine(e) => {
                    let v = self.combine(e, &mut vals);
                    vals.push(v);
                }
                Task::Logic(op, rhs) => {
                    let l = vals.pop().expect("the left side was lowered");
                    let jump = match (op, l) {
                        (BinaryOp::And, V::K(Value::Bool(false))) => {
                            vals.push(V::K(Value::Bool(false)));
                            continue;
                        }
                        (BinaryOp::Or, V::K(Value::Bool(true))) => {
                            vals.push(V::K(Value::Bool(true)));
                            continue;
                        }
                        (_, V::K(_)) => None,
                        (_, V::S(ls)) => {
                            // d = l; if (d is decided) skip; d = r
                            let d = self.temp(1);
                            self.ops.push(Op::Copy(d, ls));
                            let at = self.ops.len();
                            self.ops.push(Op::JumpIfFalse(d, 0));
                            Some((d, at))
                        }
                    };
                    // The right side is a branch that may not run: what it computes is not
                    // shared with what follows.
                    let mark = self.mark();
                    tasks.push(Task::LogicEnd(op, jump, mark));
                    tasks.push(Task::Lower(rhs));
                }
                Task::LogicEnd(op, jump, mark) => {
                    let r = vals.pop().expect("the right side was lowered");
                    self.undo(mark);
                    let Some((d, at)) = jump else {
                        vals.push(r);
                        continue;
                    };
                    let rs = self.slot_of(r);
                    self.ops.push(if op == BinaryOp::And {
                        Op::And(d, d, rs)
                    } else {
                        Op::Or(d, d, rs)
                    });
                    let end = self.ops.len() as u32;
                    self.ops[at] = if op == BinaryOp::And {
                        Op::JumpIfFalse(d, end)
                    } else {
                        Op::JumpIfTrue(d, end)
                    };
                    vals.push(V::S(d));
                }
                Task::IfThen(e) => {
                    let TExprKind::If(_, then, els) = &e.kind else {
                        unreachable!("an `if` task is made for an `if`")
                    };
                    let c = match vals.pop().expect("the condition was lowered") {
                        // A constant condition: only its branch is lowered.
                        V::K(Value::Bool(c)) => {
                            tasks.push(Task::Lower(if c { then } else { els }));
                            continue;
                        }
                        V::K(_) => unreachable!("sema types the condition of `if` as a bool"),
                        V::S(c) => c,
                    };
                    // if not c: jump to the `else` branch; what the `then` branch computes is
                    // not shared with what follows.
                    let at = self.ops.len();
                    self.ops.push(Op::JumpIfFalse(c, 0));
                    tasks.push(Task::IfElse(e, c, at, self.mark()));
                    tasks.push(Task::Lower(then));
                }
                Task::IfElse(e, c, at, mark) => {
                    let TExprKind::If(_, _, els) = &e.kind else {
                        unreachable!("an `if` task is made for an `if`")
                    };
                    self.undo(mark);
                    // A `then` branch without code of its own needs no jump to skip it.
                    let then_empty = self.ops.len() == at + 1;
                    if then_empty {
                        self.ops.pop();
                    }
                    let over = self.ops.len();
                    self.ops.push(if then_empty {
                        Op::JumpIfTrue(c, 0)
                    } else {
                        Op::Jump(0)
                    });
                    let to_else = (!then_empty).then_some(at);
                    tasks.push(Task::IfEnd(e, c, over, to_else, self.mark()));
                    tasks.push(Task::Lower(els));
                }
                Task::IfEnd(e, c, over, to_else, mark) => {
                    let (b, a) = (vals.pop(), vals.pop());
                    let (a, b) = (a.expect("the `then` branch"), b.expect("the `else` branch"));
                    self.undo(mark);
                    // An `else` branch without code of its own needs no jump over it: the jump
                    // to it goes to the end.
                    let else_start = if self.ops.len() == over + 1 {
                        self.ops.pop();
                        over
                    } else {
                        let end = self.ops.len() as u32;
                        self.patch(&[over], end);
                        over + 1
                    };
                    if let Some(at) = to_else {
                        self.patch(&[at], else_start as u32);
                    }
                    if a == b {
                        vals.push(a);
                        continue;
                    }
                    let (sa, sb) = (self.slot_of(a), self.slot_of(b));
                    let d = self.temp(width(e.ty));
                    self.ops.push(match e.ty {
                        Type::Vec2 => Op::Select2(d, c, sa, sb),
                        _ => Op::Select(d, c, sa, sb),
                    });
                    self.mark_late(d, width(e.ty));
                    vals.push(V::S(d));
                }
            }
        }
        debug_assert_eq!(vals.len(), 1);
        vals.pop().expect("an expression lowers to one value")
    }

    /// The first step of lowering `e`: a leaf's value, a name already lowered, or the tasks that
    /// lower the operands (left first) and then combine them.
    fn lower_node(&mut self, e: &'m TExpr, tasks: &mut Vec<Task<'m>>, vals: &mut Vec<V>) {
        let model = self.cx.model;
        let layout = self.cx.layout;
        let leaf = match &e.kind {
            TExprKind::Const(v) => V::K(*v),
            TExprKind::Param(p) => V::K(model.params[p.index()].value),
            TExprKind::Input(i) => V::S(layout.input[i.index()]),
            TExprKind::Var(v) => V::S(layout.var[v.index()]),
            TExprKind::Entry(x) => V::S(layout.entry[x.index()]),
            TExprKind::Time => V::S(layout.time),
            TExprKind::Dwell => V::S(layout.dwell),
            TExprKind::Let(_) | TExprKind::Guard(_) => {
                let (key, value) = name_of(model, e);
                match self.names.get(&key).copied() {
                    Some(v) => v,
                    None if self.shares(key) => {
                        let v = self.use_shared(e);
                        self.names.insert(key, v);
                        v
                    }
                    None => {
                        tasks.push(Task::Name(key));
                        tasks.push(Task::Lower(value));
                        return;
                    }
                }
            }
            TExprKind::Binary(op @ (BinaryOp::And | BinaryOp::Or), a, b) => {
                tasks.push(Task::Logic(*op, b));
                tasks.push(Task::Lower(a));
                return;
            }
            TExprKind::Vec2(a, b) | TExprKind::Binary(_, a, b) => {
                tasks.extend([Task::Combine(e), Task::Lower(b), Task::Lower(a)]);
                return;
            }
            TExprKind::If(c, ..) => {
                tasks.push(Task::IfThen(e));
                tasks.push(Task::Lower(c));
                return;
            }
            TExprKind::Within(a, b, t) => {
                tasks.extend([
                    Task::Combine(e),
                    Task::Lower(t),
                    Task::Lower(b),
                    Task::Lower(a),
                ]);
                return;
            }
            TExprKind::Field(a, _) | TExprKind::Unary(_, a) => {
                tasks.extend([Task::Combine(e), Task::Lower(a)]);
                return;
            }
            TExprKind::Call(_, args) => {
                tasks.push(Task::Combine(e));
                tasks.extend(args.iter().rev().map(Task::Lower));
                return;
            }
        };
        vals.push(leaf);
    }

    /// Combines the operand values of `e` (on top of `vals`, the last operand on top).
    fn combine(&mut self, e: &'m TExpr, vals: &mut Vec<V>) -> V {
        let mut pop = || vals.pop().expect("an operand was lowered");
        match &e.kind {
            TExprKind::Vec2(..) => {
                let (y, x) = (pop(), pop());
                if let (V::K(Value::Real(x)), V::K(Value::Real(y))) = (x, y) {
                    return V::K(Value::Vec2([x, y]));
                }
                let (sx, sy) = (self.slot_of(x), self.slot_of(y));
                let key = Key::Vec2(sx, sy);
                let late = self.late.contains(&sx) || self.late.contains(&sy);
                let known = if late {
                    self.cse.get(&key)
                } else {
                    self.pre_cse.get(&key)
                };
                if let Some(&s) = known {
                    return V::S(s);
                }
                let d = self.temp(2);
                let copies = [Op::Copy(d, sx), Op::Copy(d + 1, sy)];
                if late {
                    self.ops.extend(copies);
                    self.cse.insert(key, d);
                    self.mark_late(d, 2);
                } else {
                    self.pre.extend(copies);
                    self.pre_cse.insert(key, d);
                }
                V::S(d)
            }
            TExprKind::Field(_, axis) => {
                let k = match axis {
                    Axis::X => 0,
                    Axis::Y => 1,
                };
                match pop() {
                    V::K(Value::Vec2(v)) => V::K(Value::Real(v[k])),
                    V::K(_) => unreachable!("sema types `.x` on vec2 only"),
                    V::S(s) => V::S(s + k as u32),
                }
            }
            TExprKind::Unary(op, a) => {
                let v = pop();
                let make = ops::unary(*op, a.ty).expect("sema types every operator");
                self.emit(&[v], e.ty, |d, s| make(d, s[0]))
            }
            TExprKind::Binary(op, a, b) => {
                let (r, l) = (pop(), pop());
                self.binary(*op, (l, a.ty), (r, b.ty), e.span)
            }
            TExprKind::Within(..) => {
                let (w, y, x) = (pop(), pop(), pop());
                let site = self.site(Some(e.span));
                self.emit(&[x, y, w], Type::Bool, |d, s| {
                    Op::Within(d, s[0], s[1], s[2], site)
                })
            }
            TExprKind::Call(f, args) => {
                let at = vals.len() - args.len();
                let vals: Vec<V> = vals.split_off(at);
                self.call(*f, &vals)
            }
            _ => unreachable!("only operators are combined"),
        }
    }

    /// `op` applied to lowered operands.
    fn emit_kind(&mut self, kind: Kind, args: &[V], out_ty: Type) -> V {
        self.emit(args, out_ty, |d, s| kind.make(d, s, &[]))
    }

    /// A call of a built-in function on lowered arguments.
    fn call(&mut self, f: Func, vals: &[V]) -> V {
        let (_, ret) = f.signature();
        if let (Func::Rotate, [v @ V::S(_), V::K(Value::Real(a))]) = (f, vals) {
            // A constant angle: its cosine and sine are computed once, here.
            let (sin, cos) = ops::Domain::sin_cos(*a);
            return self.emit(&[*v], ret, |d, s| Op::RotateK(d, s[0], cos, sin));
        }
        self.emit_kind(f.kind(), vals, ret)
    }

    /// An arithmetic or comparison operator on lowered operands (`and` and `or` are control flow,
    /// in `lower`), each with its type, as `ops::binary` says.
    fn binary(&mut self, op: BinaryOp, (l, lty): (V, Type), (r, rty): (V, Type), span: Span) -> V {
        // x * 1 and 1 * x are x; x ^ 2 is x * x (exactly, as `Pow` computes it).
        let one = V::K(Value::Real(1.0));
        match op {
            BinaryOp::Mul if r == one => return l,
            BinaryOp::Mul if l == one => return r,
            BinaryOp::Pow if r == V::K(Value::Real(2.0)) => {
                return self.emit(&[l, l], Type::Real, |d, s| Op::Mul(d, s[0], s[1]))
            }
            _ => {}
        }
        match ops::binary(op, lty, rty).expect("sema types every operator") {
            Binary::Arith { kind, swap, ty } => {
                let args = if swap { [r, l] } else { [l, r] };
                self.emit_kind(kind, &args, ty)
            }
            Binary::Compare(cmp) => {
                let site = self.site(Some(span));
                let tol = self.tol;
                self.emit(&[l, r], Type::Bool, move |d, s| {
                    Op::Compare(d, s[0], s[1], cmp, tol, site)
                })
            }
            Binary::Logic => unreachable!("`and` and `or` are lowered as control flow"),
        }
    }
}

/// The key and the body of the name `e` refers to (a `let` or a named guard).
fn name_of<'m>(model: &'m Model, e: &TExpr) -> (NameKey, &'m TExpr) {
    match &e.kind {
        TExprKind::Let(l) => (NameKey::Let(l.0), &model.lets[l.index()].value),
        TExprKind::Guard(g) => (NameKey::Guard(g.0), &model.guards[g.index()].value),
        _ => unreachable!("a name is a let or a guard"),
    }
}

/// A deferred value (`Prog::defer`): its value, and the slot of its trap (0, or the trap code of
/// the comparison that would have trapped first: `ops::trap_code`), `None` where none can. A
/// boolean with a trap slot is a deferred boolean, its truth in `v` and its trap in the slot
/// after.
#[derive(Debug, Clone, Copy, PartialEq)]
struct D {
    v: V,
    trap: Option<Slot>,
}

impl D {
    fn plain(v: V) -> D {
        D { v, trap: None }
    }
    fn pair(d: Slot) -> D {
        D {
            v: V::S(d),
            trap: Some(d + 1),
        }
    }
}

/// A step of `Prog::defer`'s walk.
enum DTask<'m> {
    /// Lower this expression (its value ends on the value stack).
    Lower(&'m TExpr),
    /// The value on top of the stack is this name's.
    Name(NameKey),
    /// Combine the operands of this operator, on top of the stack.
    Combine(&'m TExpr),
    /// The condition of this `if` is on top of the stack: its branches follow.
    If(&'m TExpr),
    /// The condition and the two branches of this `if` are on top of the stack.
    IfEnd(&'m TExpr),
}

impl<'c, 'm> Prog<'c, 'm> {
    /// Lowers `e` in *deferred* form, for a shared name: all of it unconditionally, in `pre`,
    /// so that it is computed once and every use reads it, and nothing in it traps. A
    /// comparison records the trap it would make in a trap slot instead (`TryCompare`), and
    /// `and`, `or`, `not`, `if` and every operation combine their operands' trap slots in the
    /// order the language evaluates them, short circuits included: the trap slot names the
    /// comparison that inline code would have trapped at, if any (`ops::Class::Deferred`). The
    /// arithmetic is the same ops as inline, shared with it (`pre_cse`). Every name met is
    /// lowered so once per program (`deferred`); the walk keeps its own stack.
    fn defer(&mut self, e: &'m TExpr) -> D {
        let model = self.cx.model;
        let layout = self.cx.layout;
        let mut tasks = vec![DTask::Lower(e)];
        let mut vals: Vec<D> = Vec::new();
        while let Some(task) = tasks.pop() {
            match task {
                DTask::Lower(e) => {
                    let leaf = match &e.kind {
                        TExprKind::Const(v) => V::K(*v),
                        TExprKind::Param(p) => V::K(model.params[p.index()].value),
                        TExprKind::Input(i) => V::S(layout.input[i.index()]),
                        TExprKind::Var(v) => V::S(layout.var[v.index()]),
                        TExprKind::Entry(x) => V::S(layout.entry[x.index()]),
                        TExprKind::Time => V::S(layout.time),
                        TExprKind::Dwell => V::S(layout.dwell),
                        TExprKind::Let(_) | TExprKind::Guard(_) => {
                            let (key, value) = name_of(model, e);
                            if let Some(d) = self.deferred.get(&key) {
                                vals.push(*d);
                            } else {
                                tasks.push(DTask::Name(key));
                                tasks.push(DTask::Lower(value));
                            }
                            continue;
                        }
                        TExprKind::If(c, ..) => {
                            tasks.push(DTask::If(e));
                            tasks.push(DTask::Lower(c));
                            continue;
                        }
                        TExprKind::Vec2(a, b) | TExprKind::Binary(_, a, b) => {
                            tasks.extend([DTask::Combine(e), DTask::Lower(b), DTask::Lower(a)]);
                            continue;
                        }
                        TExprKind::Within(a, b, t) => {
                            tasks.extend([
                                DTask::Combine(e),
                                DTask::Lower(t),
                                DTask::Lower(b),
                                DTask::Lower(a),
                            ]);
                            continue;
                        }
                        TExprKind::Field(a, _) | TExprKind::Unary(_, a) => {
                            tasks.extend([DTask::Combine(e), DTask::Lower(a)]);
                            continue;
                        }
                        TExprKind::Call(_, args) => {
                            tasks.push(DTask::Combine(e));
                            tasks.extend(args.iter().rev().map(DTask::Lower));
                            continue;
                        }
                    };
                    vals.push(D::plain(leaf));
                }
                DTask::Name(key) => {
                    let d = *vals.last().expect("a name's value was lowered");
                    self.deferred.insert(key, d);
                }
                DTask::If(e) => {
                    let TExprKind::If(_, then, els) = &e.kind else {
                        unreachable!("an `if` task is made for an `if`")
                    };
                    let c = *vals.last().expect("the condition was lowered");
                    match c.v {
                        V::K(Value::Bool(c)) => {
                            vals.pop();
                            tasks.push(DTask::Lower(if c { then } else { els }));
                        }
                        V::K(_) => unreachable!("sema types the condition of `if` as a bool"),
                        V::S(_) => {
                            tasks.extend([DTask::IfEnd(e), DTask::Lower(els), DTask::Lower(then)]);
                        }
                    }
                }
                DTask::IfEnd(e) => {
                    let b = vals.pop().expect("the `else` branch");
                    let a = vals.pop().expect("the `then` branch");
                    let c = vals.pop().expect("the condition");
                    let d = self.if_deferred(e.ty, c, a, b);
                    vals.push(d);
                }
                DTask::Combine(e) => {
                    let d = self.combine_deferred(e, &mut vals);
                    vals.push(d);
                }
            }
        }
        debug_assert_eq!(vals.len(), 1);
        vals.pop().expect("an expression lowers to one value")
    }

    /// Combines the deferred operands of `e` (on top of `vals`, the last operand on top).
    fn combine_deferred(&mut self, e: &'m TExpr, vals: &mut Vec<D>) -> D {
        let n = match &e.kind {
            TExprKind::Vec2(..) | TExprKind::Binary(..) => 2,
            TExprKind::Within(..) => 3,
            TExprKind::Field(..) | TExprKind::Unary(..) => 1,
            TExprKind::Call(_, args) => args.len(),
            _ => unreachable!("only operators are combined"),
        };
        let args = vals.split_off(vals.len() - n);
        match &e.kind {
            TExprKind::Binary(BinaryOp::And, ..) => self.and_deferred(args[0], args[1]),
            TExprKind::Binary(BinaryOp::Or, ..) => self.or_deferred(args[0], args[1]),
            TExprKind::Unary(UnaryOp::Not, ..) => match args[0].v {
                V::K(Value::Bool(b)) => D::plain(V::K(Value::Bool(!b))),
                _ => {
                    let a = self.pair_of(args[0]);
                    self.deferred_op(Key::Op(Op::NotT(0, a).key()), 2, |d| Op::NotT(d, a))
                }
            },
            TExprKind::Binary(op, ..) if ops::Cmp::of(*op).is_some() => {
                let cmp = ops::Cmp::of(*op).expect("a comparison");
                let tol = self.tol;
                self.try_deferred(
                    &args,
                    e.span,
                    move |d, s| Op::Compare(d, s[0], s[1], cmp, tol, 0),
                    move |d, s, site| Op::TryCompare(d, s[0], s[1], cmp, tol, site),
                )
            }
            TExprKind::Within(..) => self.try_deferred(
                &args,
                e.span,
                |d, s| Op::Within(d, s[0], s[1], s[2], 0),
                |d, s, site| Op::TryWithin(d, s[0], s[1], s[2], site),
            ),
            // The rest is arithmetic, lowered as inline (its operands are never behind jumps);
            // it records the first of its operands' traps.
            _ => {
                let mut plain: Vec<V> = args.iter().map(|a| a.v).collect();
                let v = self.combine(e, &mut plain);
                let trap = self.first_trap(args.iter().map(|a| a.trap));
                D { v, trap }
            }
        }
    }

    /// The first of some trap slots, in order (`None` where none can trap).
    fn first_trap(&mut self, traps: impl IntoIterator<Item = Option<Slot>>) -> Option<Slot> {
        let mut first: Option<Slot> = None;
        for t in traps.into_iter().flatten() {
            first = Some(match first {
                None => t,
                Some(f) => self
                    .deferred_op(Key::Op(Op::FirstTrap(0, f, t).key()), 1, |d| {
                        Op::FirstTrap(d, f, t)
                    })
                    .v
                    .slot(),
            });
        }
        first
    }

    /// A deferred op writing `w` slots, shared by `key` program-wide: a deferred boolean for
    /// two slots, a plain value otherwise.
    fn deferred_op(&mut self, key: Key, w: u8, make: impl FnOnce(Slot) -> Op) -> D {
        let d = match self.pre_cse.get(&key) {
            Some(&d) => d,
            None => {
                let d = self.temp(w);
                self.pre.push(make(d));
                self.pre_cse.insert(key, d);
                d
            }
        };
        if w == 2 {
            D::pair(d)
        } else {
            D::plain(V::S(d))
        }
    }

    /// A boolean as a deferred boolean's first slot (a plain slot or a constant lifted, with no
    /// trap).
    fn pair_of(&mut self, b: D) -> Slot {
        match (b.v, b.trap) {
            (V::S(s), Some(t)) if t == s + 1 => s,
            (v, trap) => {
                let s = self.slot_of(v);
                let lifted = self.deferred_op(Key::Op(Op::Lift(0, s).key()), 2, |d| Op::Lift(d, s));
                match trap {
                    None => lifted.v.slot(),
                    Some(t) => {
                        let l = lifted.v.slot();
                        let key = Key::Op(Op::AfterTrap(0, t, l).key());
                        self.deferred_op(key, 2, |d| Op::AfterTrap(d, t, l))
                            .v
                            .slot()
                    }
                }
            }
        }
    }

    fn and_deferred(&mut self, a: D, b: D) -> D {
        match (a.v, b.v) {
            (V::K(Value::Bool(false)), _) => a,
            (V::K(Value::Bool(true)), _) => b,
            (_, V::K(Value::Bool(true))) => a,
            _ => {
                let (x, y) = (self.pair_of(a), self.pair_of(b));
                self.deferred_op(Key::Op(Op::AndT(0, x, y).key()), 2, |d| Op::AndT(d, x, y))
            }
        }
    }

    fn or_deferred(&mut self, a: D, b: D) -> D {
        match (a.v, b.v) {
            (V::K(Value::Bool(true)), _) => a,
            (V::K(Value::Bool(false)), _) => b,
            (_, V::K(Value::Bool(false))) => a,
            _ => {
                let (x, y) = (self.pair_of(a), self.pair_of(b));
                self.deferred_op(Key::Op(Op::OrT(0, x, y).key()), 2, |d| Op::OrT(d, x, y))
            }
        }
    }

    /// A deferred comparison of `args` (`make`: the op, given its destination, operand slots and
    /// site): folded as the comparison `inline` (which traps) where every operand is a constant
    /// and the machine would not trap on them; after the operands' traps.
    fn try_deferred(
        &mut self,
        args: &[D],
        span: Span,
        inline: impl Fn(Slot, &[Slot]) -> Op,
        make: impl Fn(Slot, &[Slot], u32) -> Op,
    ) -> D {
        let values: Vec<V> = args.iter().map(|a| a.v).collect();
        if let Some(k) = fold(inline, &values, Type::Bool) {
            return D::plain(V::K(k));
        }
        let slots: Vec<Slot> = values.iter().map(|v| self.slot_of(*v)).collect();
        let key = Key::Try(make(0, &slots, 0).key(), span.start, span.end);
        let site = self.site(Some(span));
        let test = self.deferred_op(key, 2, |d| make(d, &slots, site)).v.slot();
        match self.first_trap(args.iter().map(|a| a.trap)) {
            None => D::pair(test),
            Some(t) => {
                let key = Key::Op(Op::AfterTrap(0, t, test).key());
                self.deferred_op(key, 2, |d| Op::AfterTrap(d, t, test))
            }
        }
    }

    /// `if c then a else b` of type `ty`, deferred, `c` not a constant.
    fn if_deferred(&mut self, ty: Type, c: D, a: D, b: D) -> D {
        if a == b {
            // Its trap is the condition's, then the branch's.
            let trap = self.first_trap([c.trap, a.trap]);
            return D { v: a.v, trap };
        }
        let cp = self.pair_of(c);
        if ty == Type::Bool {
            let (x, y) = (self.pair_of(a), self.pair_of(b));
            let key = Key::Op(Op::SelectT(0, cp, x, y).key());
            return self.deferred_op(key, 2, |d| Op::SelectT(d, cp, x, y));
        }
        let v = if a.v == b.v {
            a.v
        } else {
            let (x, y) = (self.slot_of(a.v), self.slot_of(b.v));
            let (op, w): (Op, u8) = match ty {
                Type::Vec2 => (Op::Pick2(0, cp, x, y), 2),
                _ => (Op::Pick(0, cp, x, y), 1),
            };
            let d = self.deferred_op(Key::Op(op.key()), w, |d| match ty {
                Type::Vec2 => Op::Pick2(d, cp, x, y),
                _ => Op::Pick(d, cp, x, y),
            });
            d.v
        };
        let trap = match (a.trap, b.trap) {
            (None, None) => c.trap,
            (ta, tb) => {
                let zero = self.slot_of(V::K(Value::Real(0.0)));
                let (x, y) = (ta.unwrap_or(zero), tb.unwrap_or(zero));
                let key = Key::Op(Op::PickTrap(0, cp, x, y).key());
                Some(
                    self.deferred_op(key, 1, |d| Op::PickTrap(d, cp, x, y))
                        .v
                        .slot(),
                )
            }
        };
        D { v, trap }
    }
}

impl V {
    /// The slot of a value known to be in one.
    fn slot(self) -> Slot {
        match self {
            V::S(s) => s,
            V::K(k) => unreachable!("{k:?} is a constant, not in a slot"),
        }
    }
}

/// The value of an output that a behaviour of a model with errors leaves without one.
static MISSING_REAL: TExpr = TExpr {
    kind: TExprKind::Const(Value::Real(f64::NAN)),
    ty: Type::Real,
    span: Span { start: 0, end: 0 },
};
static MISSING_VEC2: TExpr = TExpr {
    kind: TExprKind::Const(Value::Vec2([f64::NAN, f64::NAN])),
    ty: Type::Vec2,
    span: Span { start: 0, end: 0 },
};

/// Folds `make` on constant arguments as the machine computes it: `None` when an argument is not
/// a constant, or the machine would trap on them (the op is then left to trap at run time).
fn fold(make: impl Fn(Slot, &[Slot]) -> Op, args: &[V], out_ty: Type) -> Option<Value> {
    let mut vals = Vec::with_capacity(args.len());
    for a in args {
        match a {
            V::K(v) => vals.push(*v),
            V::S(_) => return None,
        }
    }
    fold_value(make, &vals, out_ty)
}

/// The leaf names an expression reads, following `let`s and guards, each once, in the order a
/// pre-order walk meets them. The walk keeps its own stack: a chain of definitions is as deep as
/// it is long.
fn names_of(model: &Model, layout: &Layout, e: &TExpr) -> Vec<NameValue> {
    let mut out = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut todo = vec![e];
    while let Some(x) = todo.pop() {
        let (key, nv) = match &x.kind {
            TExprKind::Param(p) => (
                (0, p.0),
                NameValue::Const {
                    name: model.params[p.index()].name.clone(),
                    value: model.params[p.index()].value,
                },
            ),
            TExprKind::Input(i) => (
                (1, i.0),
                NameValue::Slot {
                    name: model.inputs[i.index()].name.clone(),
                    slot: layout.input[i.index()],
                    width: width(model.inputs[i.index()].ty),
                },
            ),
            TExprKind::Var(v) => (
                (2, v.0),
                NameValue::Slot {
                    name: model.vars[v.index()].name.clone(),
                    slot: layout.var[v.index()],
                    width: width(model.vars[v.index()].ty),
                },
            ),
            TExprKind::Entry(n) => (
                (3, n.0),
                NameValue::Slot {
                    name: format!("entry#{}", n.0 + 1),
                    slot: layout.entry[n.index()],
                    width: width(model.entries[n.index()].expr.ty),
                },
            ),
            TExprKind::Time => (
                (4, 0),
                NameValue::Slot {
                    name: "t".into(),
                    slot: layout.time,
                    width: 1,
                },
            ),
            TExprKind::Dwell => (
                (4, 1),
                NameValue::Slot {
                    name: "dwell".into(),
                    slot: layout.dwell,
                    width: 1,
                },
            ),
            TExprKind::Let(l) => {
                if seen.insert((5, l.0)) {
                    todo.push(&model.lets[l.index()].value);
                }
                continue;
            }
            TExprKind::Guard(g) => {
                if seen.insert((6, g.0)) {
                    todo.push(&model.guards[g.index()].value);
                }
                continue;
            }
            TExprKind::Const(_) => continue,
            TExprKind::Vec2(a, b) | TExprKind::Binary(_, a, b) => {
                todo.extend([&**b, &**a]);
                continue;
            }
            TExprKind::Field(a, _) | TExprKind::Unary(_, a) => {
                todo.push(a);
                continue;
            }
            TExprKind::Within(a, b, c) | TExprKind::If(a, b, c) => {
                todo.extend([&**c, &**b, &**a]);
                continue;
            }
            TExprKind::Call(_, args) => {
                todo.extend(args.iter().rev());
                continue;
            }
        };
        if seen.insert(key) {
            out.push(nv);
        }
    }
    out
}
