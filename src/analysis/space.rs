//! The state space the checker searches: the box of every state slot, the predicates that carve
//! a behaviour's domain out of it, and the branch-and-bound search that proves a predicate
//! empty or finds a point where it holds.
//!
//! A slot of the compiled frame is a dimension: each input, variable (two slots for a vec2),
//! `entry(...)` value, `t` and `dwell`. Declared ranges bound them; where none is declared, the
//! documented defaults below apply. An input from `sensor.detected` is a boolean dimension, split
//! into its two values instead of bisected.

use super::interp::{self, Cmp, Dual, Hooks, Val};
use super::interval::{Interval, Tri};
use crate::ir::{vm, Compiled};
use crate::sema::model::*;
use crate::syntax::ast::Type;
use std::cell::RefCell;

/// Positions (every vec2 port and vec2 variable without a range), m per axis.
pub const DEFAULT_POSITION: [f64; 2] = [-10.0, 10.0];
/// A real variable or input without a range.
pub const DEFAULT_REAL: [f64; 2] = [-100.0, 100.0];
/// `robot.heading` without a range, rad.
pub const DEFAULT_HEADING: [f64; 2] = [-std::f64::consts::PI, std::f64::consts::PI];

/// Hooks for proofs: comparisons by interval, possible traps noted and passed over.
#[derive(Default)]
pub struct Proving {
    /// Some checked value may be non-finite.
    pub maybe_trap: bool,
    /// The first site that may trap.
    pub site: Option<u32>,
}

impl Hooks<Interval> for Proving {
    fn decide(&mut self, _: usize, cmp: Cmp, s: Interval, _: f64) -> Tri {
        cmp.on_interval(s)
    }
    fn trap(&mut self, _: usize, site: u32) -> bool {
        self.maybe_trap = true;
        self.site.get_or_insert(site);
        true
    }
}

impl Hooks<Dual<Interval>> for Proving {
    fn decide(&mut self, _: usize, cmp: Cmp, s: Dual<Interval>, _: f64) -> Tri {
        cmp.on_interval(s.v)
    }
    fn trap(&mut self, _: usize, site: u32) -> bool {
        self.maybe_trap = true;
        self.site.get_or_insert(site);
        true
    }
}

/// Records the surface function of one comparison (hull over every time it is met).
pub struct SurfaceAt {
    pc: usize,
    pub s: Option<Interval>,
}

impl SurfaceAt {
    pub fn new(pc: usize) -> SurfaceAt {
        SurfaceAt { pc, s: None }
    }
}

impl Hooks<Interval> for SurfaceAt {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Interval, _: f64) -> Tri {
        if pc == self.pc {
            self.s = Some(self.s.map_or(s, |o| o.hull(s)));
        }
        cmp.on_interval(s)
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

impl Hooks<f64> for SurfaceAt {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: f64, _: f64) -> Tri {
        if pc == self.pc {
            let i = Interval::point(s);
            self.s = Some(self.s.map_or(i, |o| o.hull(i)));
        }
        Tri::from_bool(cmp.holds(s))
    }
}

/// Marks the state slots an op list reads.
pub fn mark_reads(code: &crate::ir::Code, r: &mut [bool]) {
    use crate::ir::vm::Op::*;
    let n = r.len() as u32;
    let mut mark = |s: u32, w: u32| {
        for k in 0..w {
            if s + k < n {
                r[(s + k) as usize] = true;
            }
        }
    };
    for op in &code.ops {
        match *op {
            Const(..) => {}
            Copy(_, a)
            | Neg(_, a)
            | Not(_, a)
            | Abs(_, a)
            | Sqrt(_, a)
            | Exp(_, a)
            | Ln(_, a)
            | Sin(_, a)
            | Cos(_, a)
            | Tan(_, a)
            | Sign(_, a) => mark(a, 1),
            JumpIfFalse(a, _) | JumpIfTrue(a, _) => mark(a, 1),
            Jump(_) => {}
            Branch(_, a, b, ..) => {
                mark(a, 1);
                mark(b, 1)
            }
            BranchWithin(a, b, c, ..) => {
                mark(a, 1);
                mark(b, 1);
                mark(c, 1)
            }
            RotateK(_, v, ..) => mark(v, 2),
            Add(_, a, b)
            | Sub(_, a, b)
            | Mul(_, a, b)
            | Div(_, a, b)
            | Pow(_, a, b)
            | And(_, a, b)
            | Or(_, a, b)
            | Atan2(_, a, b)
            | Min(_, a, b)
            | Max(_, a, b) => {
                mark(a, 1);
                mark(b, 1)
            }
            Lt(_, a, b, ..)
            | Le(_, a, b, ..)
            | Gt(_, a, b, ..)
            | Ge(_, a, b, ..)
            | Eq(_, a, b, _)
            | Ne(_, a, b, _) => {
                mark(a, 1);
                mark(b, 1)
            }
            Within(_, a, b, c, _) | Clamp(_, a, b, c) => {
                mark(a, 1);
                mark(b, 1);
                mark(c, 1)
            }
            Add2(_, a, b) | Sub2(_, a, b) | Dot(_, a, b) | Cross(_, a, b) | Dist(_, a, b) => {
                mark(a, 2);
                mark(b, 2)
            }
            Scale2(_, s, v) => {
                mark(s, 1);
                mark(v, 2)
            }
            Div2(_, v, s) => {
                mark(v, 2);
                mark(s, 1)
            }
            Neg2(_, a) | Norm(_, a) | Unit(_, a) | Angle(_, a) => mark(a, 2),
            Rotate(_, v, a) => {
                mark(v, 2);
                mark(a, 1)
            }
            CheckFinite(a, w, _) => mark(a, w as u32),
        }
    }
}

/// One conjunct of a predicate over the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// The invariant of a behaviour holds (relaxed by `inv_tol`, as the executor tests it).
    Inv(BehaviourId),
    /// The guard of an edge holds (`true`) or does not (`false`).
    Guard(EdgeId, bool),
    /// No edge tried from the behaviour holds: the behaviour's flow domain.
    Flows(BehaviourId),
    /// The edge fires: its resets apply, `dwell` restarts, `entry` values are taken. Later steps
    /// see the state after the jump.
    Jump(EdgeId),
    /// The surface function of the comparison at op index `pc` of the guard of the edge lies in
    /// `[lo, hi]` (the guard need not hold).
    Near(EdgeId, usize, f64, f64),
}

/// A conjunction of steps, evaluated in order.
pub type Pred = Vec<Step>;

/// The outcome of a search.
#[derive(Debug, Clone, PartialEq)]
pub enum Found {
    /// Proved: no point of the box satisfies the predicate.
    Never,
    /// A point (a full frame's state part) where it holds, checked with the exact machine.
    Witness(Vec<f64>),
    /// Neither within the budget.
    Budget,
}

/// A small deterministic generator (SplitMix64) for sampling.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The analysed automaton with its state box.
pub struct Space<'a> {
    pub model: &'a Model,
    pub code: &'a Compiled,
    /// Per state slot, its range.
    pub base: Vec<Interval>,
    /// Per state slot: a boolean (two values).
    pub boolean: Vec<bool>,
    /// Per state slot: a name for witnesses (`p.x`, `h`, `entry#1`, `dwell`).
    pub names: Vec<String>,
    /// The slots searched over (every state slot whose range is not a point).
    pub free: Vec<usize>,
    /// The first slot of the `robot.reference` input, whose flow is the commanded velocity.
    pub reference: Option<usize>,
    /// The output sent to `robot.reference_velocity`.
    pub velocity: Option<usize>,
    pub state_len: usize,
    /// Frames given back by `Frame`s, for the next `point_frame` and `interval_frame`.
    points: FramePool<f64>,
    boxes: FramePool<Interval>,
}

/// Frames to reuse: a frame is as long as the whole code's (the constant region grows with the
/// automaton), so making and clearing one per evaluation would cost the automaton's size each
/// time.
type FramePool<T> = RefCell<Vec<Vec<T>>>;

/// A frame on loan from a `Space`: the state as given, and the rest of the frame left as the
/// last evaluation left it. That is safe because every program loads the constants it reads and
/// writes each temporary before reading it, as on the executor's one shared frame. It goes back
/// to the space when dropped.
pub struct Frame<'s, T> {
    buf: Vec<T>,
    pool: &'s FramePool<T>,
}

impl<T> Frame<'_, T> {
    fn take(pool: &FramePool<T>, len: usize, fill: T) -> Frame<'_, T>
    where
        T: Copy,
    {
        let mut buf = pool.borrow_mut().pop().unwrap_or_default();
        // Only a new frame is filled; a reused one has the length already.
        buf.resize(len, fill);
        Frame { buf, pool }
    }
}

impl<T> std::ops::Deref for Frame<'_, T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.buf
    }
}

impl<T> std::ops::DerefMut for Frame<'_, T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.buf
    }
}

impl<T: Copy> Clone for Frame<'_, T> {
    fn clone(&self) -> Self {
        let mut buf = self.pool.borrow_mut().pop().unwrap_or_default();
        buf.clear();
        buf.extend_from_slice(&self.buf);
        Frame {
            buf,
            pool: self.pool,
        }
    }
}

impl<T> Drop for Frame<'_, T> {
    fn drop(&mut self) {
        self.pool.borrow_mut().push(std::mem::take(&mut self.buf));
    }
}

fn range_parts(r: Option<Range>, ty: Type, default: [f64; 2]) -> Vec<[f64; 2]> {
    match (r, ty) {
        (Some(Range::Real { lo, hi }), _) => vec![[lo, hi]],
        (Some(Range::Vec2 { x, y }), _) => vec![x, y],
        (None, Type::Vec2) => vec![DEFAULT_POSITION, DEFAULT_POSITION],
        (None, Type::Bool) => vec![[0.0, 1.0]],
        (None, _) => vec![default],
    }
}

impl<'a> Space<'a> {
    pub fn new(model: &'a Model, code: &'a Compiled, horizon_s: f64) -> Space<'a> {
        let n = code.layout.state_len as usize;
        let mut base = vec![Interval::point(0.0); n];
        let mut boolean = vec![false; n];
        let mut names = vec![String::new(); n];
        let comp = |name: &str, k: usize, w: usize| -> String {
            if w == 2 {
                format!("{name}.{}", if k == 0 { "x" } else { "y" })
            } else {
                name.to_string()
            }
        };
        for (i, inp) in model.inputs.iter().enumerate() {
            let s = code.layout.input[i] as usize;
            let default = if inp.port == Port::RobotHeading {
                DEFAULT_HEADING
            } else {
                DEFAULT_REAL
            };
            let parts = range_parts(inp.range, inp.ty, default);
            let w = parts.len();
            for (k, [lo, hi]) in parts.into_iter().enumerate() {
                base[s + k] = Interval::new(lo.min(hi), hi.max(lo));
                boolean[s + k] = inp.ty == Type::Bool;
                names[s + k] = comp(&inp.name, k, w);
            }
        }
        for (i, v) in model.vars.iter().enumerate() {
            let s = code.layout.var[i] as usize;
            let parts = range_parts(v.range, v.ty, DEFAULT_REAL);
            let w = parts.len();
            for (k, [lo, hi]) in parts.into_iter().enumerate() {
                base[s + k] = Interval::new(lo.min(hi), hi.max(lo));
                boolean[s + k] = v.ty == Type::Bool;
                names[s + k] = comp(&v.name, k, w);
            }
        }
        let t = code.layout.time as usize;
        let d = code.layout.dwell as usize;
        base[t] = Interval::new(0.0, horizon_s);
        base[d] = Interval::new(0.0, horizon_s);
        names[t] = "t".into();
        names[d] = "dwell".into();
        // Entry values range over what their expressions take on the box.
        let mut frame = vec![Interval::point(0.0); code.frame_len];
        frame[..n].copy_from_slice(&base);
        let _ = interp::run(&code.entry_capture.ops, &mut frame, &mut Proving::default());
        for (i, e) in model.entries.iter().enumerate() {
            let s = code.layout.entry[i] as usize;
            let w = if e.expr.ty == Type::Vec2 { 2 } else { 1 };
            for k in 0..w {
                let mut iv = frame[s + k];
                if iv.maybe_nonfinite() {
                    iv = Interval::new(DEFAULT_REAL[0], DEFAULT_REAL[1]);
                }
                base[s + k] = Interval::new(iv.lo, iv.hi);
                boolean[s + k] = e.expr.ty == Type::Bool;
                names[s + k] = comp(&format!("entry#{}", i + 1), k, w);
            }
        }
        let free = (0..n).filter(|&s| base[s].width() > 0.0).collect();
        let reference = model
            .input_for(Port::RobotReference)
            .map(|i| code.layout.input[i.index()] as usize);
        let velocity = model
            .output_for(Port::RobotReferenceVelocity)
            .map(|o| o.index());
        Space {
            model,
            code,
            base,
            boolean,
            names,
            free,
            reference,
            velocity,
            state_len: n,
            points: RefCell::default(),
            boxes: RefCell::default(),
        }
    }

    /// A frame for the code with the state box `bx` (see `Frame` for the rest of it).
    pub fn interval_frame(&self, bx: &[Interval]) -> Frame<'_, Interval> {
        let mut f = Frame::take(&self.boxes, self.code.frame_len, Interval::point(0.0));
        f[..self.state_len].copy_from_slice(bx);
        f
    }

    /// A frame for the code with the state `x` (see `Frame` for the rest of it).
    pub fn point_frame(&self, x: &[f64]) -> Frame<'_, f64> {
        let mut f = Frame::take(&self.points, self.code.frame_len, 0.0);
        f[..self.state_len].copy_from_slice(&x[..self.state_len]);
        f
    }

    /// The truth of `pred` over a box.
    pub fn eval_box(&self, pred: &[Step], bx: &[Interval]) -> Tri {
        let mut f = self.interval_frame(bx);
        self.eval_box_frame(pred, &mut f)
    }

    pub fn eval_box_frame(&self, pred: &[Step], f: &mut [Interval]) -> Tri {
        let mut acc = Tri::True;
        let mut h = Proving::default();
        for step in pred {
            let t = match *step {
                Step::Inv(b) => {
                    let cb = &self.code.behaviours[b.index()];
                    let _ = interp::run(&cb.invariant.ops, f, &mut h);
                    f[cb.holds as usize].truth()
                }
                Step::Guard(e, want) => {
                    let g = self.guard_box(e, f, &mut h);
                    if want {
                        g
                    } else {
                        g.not()
                    }
                }
                Step::Flows(b) => {
                    let mut t = Tri::True;
                    for &e in &self.code.behaviours[b.index()].edges {
                        t = t.and(self.guard_box(e, f, &mut h).not());
                        if t == Tri::False {
                            break;
                        }
                    }
                    t
                }
                Step::Near(e, pc, lo, hi) => {
                    let ce = &self.code.edges[e.index()];
                    let mut at = SurfaceAt::new(pc);
                    let _ = interp::run(&ce.guard.ops, f, &mut at);
                    match at.s {
                        None => Tri::Unknown,
                        Some(s) if s.nan => Tri::Unknown,
                        Some(s) if s.hi < lo || s.lo > hi => Tri::False,
                        Some(s) if s.lo >= lo && s.hi <= hi => Tri::True,
                        Some(_) => Tri::Unknown,
                    }
                }
                Step::Jump(e) => {
                    let ce = &self.code.edges[e.index()];
                    let _ = interp::run(&ce.resets.ops, f, &mut h);
                    f[self.code.layout.dwell as usize] = Interval::point(0.0);
                    let _ = interp::run(&self.code.entry_capture.ops, f, &mut h);
                    // The state after the jump must be finite to go on.
                    if f[..self.state_len].iter().any(|v| v.nan) {
                        Tri::Unknown
                    } else {
                        Tri::True
                    }
                }
            };
            acc = acc.and(t);
            if acc == Tri::False {
                return Tri::False;
            }
        }
        acc
    }

    fn guard_box(&self, e: EdgeId, f: &mut [Interval], h: &mut Proving) -> Tri {
        let ce = &self.code.edges[e.index()];
        let _ = interp::run(&ce.guard.ops, f, h);
        f[ce.guard_out as usize].truth()
    }

    /// The truth of `pred` at a point with the exact machine; `None` where the code traps.
    pub fn eval_point(&self, pred: &[Step], x: &[f64]) -> Option<bool> {
        let mut f = self.point_frame(x);
        self.eval_point_frame(pred, &mut f)
    }

    pub fn eval_point_frame(&self, pred: &[Step], f: &mut [f64]) -> Option<bool> {
        for step in pred {
            let ok = match *step {
                Step::Inv(b) => {
                    let cb = &self.code.behaviours[b.index()];
                    cb.invariant.run(f).ok()?;
                    f[cb.holds as usize] != 0.0
                }
                Step::Guard(e, want) => self.guard_point(e, f)? == want,
                Step::Flows(b) => {
                    let mut none = true;
                    for &e in &self.code.behaviours[b.index()].edges {
                        if self.guard_point(e, f)? {
                            none = false;
                            break;
                        }
                    }
                    none
                }
                Step::Near(e, pc, lo, hi) => {
                    let ce = &self.code.edges[e.index()];
                    let mut at = SurfaceAt::new(pc);
                    interp::run(&ce.guard.ops, f, &mut at).ok()?;
                    at.s.is_some_and(|s| s.lo >= lo && s.hi <= hi)
                }
                Step::Jump(e) => {
                    self.code.edges[e.index()].resets.run(f).ok()?;
                    f[self.code.layout.dwell as usize] = 0.0;
                    self.code.entry_capture.run(f).ok()?;
                    true
                }
            };
            if !ok {
                return Some(false);
            }
        }
        Some(true)
    }

    pub fn guard_point(&self, e: EdgeId, f: &mut [f64]) -> Option<bool> {
        let ce = &self.code.edges[e.index()];
        vm::run(&ce.guard.ops, f).ok()?;
        Some(f[ce.guard_out as usize] != 0.0)
    }

    /// The first edge of `b` whose guard holds at the frame (file order), as the executor picks.
    pub fn first_enabled(&self, b: BehaviourId, f: &mut [f64]) -> Option<Option<EdgeId>> {
        let cb = &self.code.behaviours[b.index()];
        cb.guards.run(f).ok()?;
        let k = f[cb.fired as usize];
        Some(if k < 0.0 {
            None
        } else {
            Some(cb.edges[k as usize])
        })
    }

    /// The direction the state moves in behaviour `b` at the frame: `der` values for variables,
    /// the commanded velocity for `robot.reference`, 1 for `t` and `dwell`, 0 elsewhere.
    pub fn flow_point(&self, b: BehaviourId, f: &mut [f64]) -> Option<Vec<f64>> {
        let cb = &self.code.behaviours[b.index()];
        cb.flows.run(f).ok()?;
        Some(self.flow_dir(b, f, 0.0, 1.0))
    }

    /// The same over a box (the flows code run on intervals).
    pub fn flow_box(&self, b: BehaviourId, f: &mut [Interval]) -> Vec<Interval> {
        let cb = &self.code.behaviours[b.index()];
        let _ = interp::run(&cb.flows.ops, f, &mut Proving::default());
        self.flow_dir(b, f, Interval::point(0.0), Interval::point(1.0))
    }

    /// The flow direction read off a frame where `b`'s flows code has run, in any value domain.
    fn flow_dir<T: Copy>(&self, b: BehaviourId, f: &[T], zero: T, one: T) -> Vec<T> {
        let cb = &self.code.behaviours[b.index()];
        let mut dir = vec![zero; self.state_len];
        for (vi, d) in cb.ders.iter().enumerate() {
            if let Some(d) = d {
                let at = self.code.layout.var[vi] as usize;
                for k in 0..d.width as usize {
                    dir[at + k] = f[d.slot as usize + k];
                }
            }
        }
        if let (Some(r), Some(o)) = (self.reference, self.velocity) {
            let out = cb.outputs[o];
            dir[r] = f[out.slot as usize];
            dir[r + 1] = f[out.slot as usize + 1];
        }
        dir[self.code.layout.time as usize] = one;
        dir[self.code.layout.dwell as usize] = one;
        dir
    }

    pub fn sample(&self, rng: &mut Rng) -> Vec<f64> {
        (0..self.state_len)
            .map(|s| {
                let b = self.base[s];
                if self.boolean[s] {
                    if b.lo == b.hi {
                        b.lo
                    } else {
                        (rng.next_u64() & 1) as f64
                    }
                } else {
                    b.lo + (b.hi - b.lo) * rng.unit()
                }
            })
            .collect()
    }

    pub fn mid(&self, bx: &[Interval]) -> Vec<f64> {
        bx.iter()
            .enumerate()
            .map(|(s, b)| {
                if self.boolean[s] {
                    b.hi.round()
                } else {
                    b.mid()
                }
            })
            .collect()
    }

    /// The state slots a predicate reads (through every program its steps run).
    pub fn relevant(&self, pred: &[Step]) -> Vec<bool> {
        let mut r = vec![false; self.state_len];
        let mut code = |c: &crate::ir::Code| mark_reads(c, &mut r);
        for step in pred {
            match *step {
                Step::Inv(b) => code(&self.code.behaviours[b.index()].invariant),
                Step::Guard(e, _) | Step::Near(e, ..) => code(&self.code.edges[e.index()].guard),
                Step::Flows(b) => {
                    for &e in &self.code.behaviours[b.index()].edges {
                        code(&self.code.edges[e.index()].guard);
                    }
                }
                Step::Jump(e) => {
                    code(&self.code.edges[e.index()].resets);
                    code(&self.code.entry_capture);
                }
            }
        }
        r
    }

    /// Splits a box in two along its relatively widest free dimension; `None` when it is too
    /// small to split.
    pub fn bisect(&self, bx: &[Interval]) -> Option<(Vec<Interval>, Vec<Interval>)> {
        self.bisect_among(bx, None)
    }

    /// `bisect` among the slots marked in `relevant` (all free slots when `None`).
    pub fn bisect_among(
        &self,
        bx: &[Interval],
        relevant: Option<&[bool]>,
    ) -> Option<(Vec<Interval>, Vec<Interval>)> {
        let mut best = None;
        let mut best_w = 0.0;
        for &s in &self.free {
            if relevant.is_some_and(|r| !r[s]) {
                continue;
            }
            let b = bx[s];
            let w = if self.boolean[s] {
                if b.lo < b.hi {
                    1.0
                } else {
                    0.0
                }
            } else {
                let full = self.base[s].width().max(1e-300);
                if b.width() <= 1e-12 * (1.0 + b.mag()) {
                    0.0
                } else {
                    b.width() / full
                }
            };
            if w > best_w {
                best_w = w;
                best = Some(s);
            }
        }
        let s = best?;
        let (mut l, mut r) = (bx.to_vec(), bx.to_vec());
        if self.boolean[s] {
            l[s] = Interval::point(0.0);
            r[s] = Interval::point(1.0);
        } else {
            let m = bx[s].mid();
            l[s] = Interval::new(bx[s].lo, m);
            r[s] = Interval::new(m, bx[s].hi);
        }
        Some((l, r))
    }

    /// Branch and bound: proves `pred` empty on `start`, or finds a point where the exact machine
    /// says it holds, within `budget` boxes (after `samples` random points).
    pub fn search(
        &self,
        pred: &[Step],
        start: &[Interval],
        budget: usize,
        samples: usize,
        rng: &mut Rng,
    ) -> Found {
        self.search_with(pred, start, budget, samples, rng, |_| true)
    }

    /// `search` with an extra condition a witness must meet at the exact machine.
    pub fn search_with(
        &self,
        pred: &[Step],
        start: &[Interval],
        budget: usize,
        samples: usize,
        rng: &mut Rng,
        accept: impl Fn(&[f64]) -> bool,
    ) -> Found {
        let ok = |x: &[f64]| self.eval_point(pred, x) == Some(true) && accept(x);
        let inside = |x: &[f64]| (0..self.state_len).all(|s| start[s].contains(x[s]));
        for _ in 0..samples {
            let x = self.sample(rng);
            if inside(&x) && ok(&x) {
                return Found::Witness(x);
            }
        }
        let relevant = self.relevant(pred);
        let mut stack = vec![start.to_vec()];
        let mut used = 0usize;
        let mut dropped = false;
        while let Some(bx) = stack.pop() {
            used += 1;
            if used > budget {
                return Found::Budget;
            }
            let t = self.eval_box(pred, &bx);
            if t == Tri::False {
                continue;
            }
            let m = self.mid(&bx);
            if ok(&m) {
                return Found::Witness(m);
            }
            match self.bisect_among(&bx, Some(&relevant)) {
                Some((l, r)) => {
                    // Depth first, alternating sides so witnesses are found on both.
                    if used % 2 == 0 {
                        stack.push(l);
                        stack.push(r);
                    } else {
                        stack.push(r);
                        stack.push(l);
                    }
                }
                None => dropped = true,
            }
        }
        if dropped {
            Found::Budget
        } else {
            Found::Never
        }
    }

    /// A witness as text: `name = value` for the named slots.
    pub fn describe(&self, x: &[f64], slots: impl Iterator<Item = usize>) -> String {
        let mut parts = Vec::new();
        for s in slots {
            if self.names[s].is_empty() {
                continue;
            }
            let v = x[s];
            if self.boolean[s] {
                parts.push(format!("{} = {}", self.names[s], v != 0.0));
            } else {
                parts.push(format!("{} = {}", self.names[s], fmt_num(v)));
            }
        }
        parts.join(", ")
    }

    /// The slots of the inputs and variables (not `t`, `dwell` or entry values).
    pub fn io_slots(&self) -> Vec<usize> {
        let l = &self.code.layout;
        let mut v: Vec<usize> = Vec::new();
        for (i, inp) in self.model.inputs.iter().enumerate() {
            let w = if inp.ty == Type::Vec2 { 2 } else { 1 };
            v.extend((0..w).map(|k| l.input[i] as usize + k));
        }
        for (i, var) in self.model.vars.iter().enumerate() {
            let w = if var.ty == Type::Vec2 { 2 } else { 1 };
            v.extend((0..w).map(|k| l.var[i] as usize + k));
        }
        v
    }
}

/// A number for messages: short, but exact enough to reproduce.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.4e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rng_is_uniform_enough() {
        let mut r = Rng::new(7);
        let n = 10_000;
        let mean: f64 = (0..n).map(|_| r.unit()).sum::<f64>() / n as f64;
        // the standard error of the mean of U(0,1) over 10⁴ draws is 0.0029
        assert!((mean - 0.5).abs() < 0.015, "{mean}");
    }

    #[test]
    fn numbers_print_short() {
        assert_eq!(fmt_num(0.2), "0.2");
        assert_eq!(fmt_num(-3.0), "-3");
        assert_eq!(fmt_num(1e-9), "1.0000e-9");
    }
}
