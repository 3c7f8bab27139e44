//! The state space the checker searches: the box of every state slot, the predicates that carve
//! a behaviour's domain out of it, and the branch-and-bound search that proves a predicate
//! empty or finds a point where it holds.
//!
//! A slot of the compiled frame is a dimension: each input, variable (two slots for a vec2),
//! `entry(...)` value, `t` and `dwell`. Each slot has two ranges. Proofs cover its *domain*: the
//! declared range (a variable's only where the file keeps it, `ranges`), or, where none is
//! declared or the file can break it, every finite number (`t` and `dwell`: every time
//! from 0), since a run can take a variable anywhere. Witnesses are sampled from its *sample
//! box*: the declared range, or the documented defaults below. A search first works inside the
//! sample boxes (where it samples, and bisects for witnesses), and where that proves the
//! predicate empty but the domain is larger, proves it again over the domain; a result that
//! holds only inside the defaults is never a proof. An input from `sensor.detected` is a boolean
//! dimension, split into its two values instead of bisected.

pub mod repair;

use super::facts::{Facts, Numbering, Prepared, Under, Vn};
use hexa_core::interp::{self, Cmp, Dual, Hooks, Val};
use hexa_core::interval::{Interval, Tri};
use hexa_core::ir::{vm, Compiled};
use hexa_core::ops::Slot;
use hexa_core::sema::model::*;
use hexa_diag::finding::SampledRange;
use hexa_diag::Witness;
use hexa_exec::surface::Dynamics;
use hexa_syntax::ast::Type;
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Where witnesses of positions are sampled (every vec2 variable without a range, and every
/// vec2 input without one whose port declares no sample range), m per axis.
pub const DEFAULT_POSITION: [f64; 2] = [-10.0, 10.0];
/// Where witnesses of a real variable or input without a range are sampled (an input's port
/// may declare its own, `PortDecl::sample`: the hexapod's heading is sampled in [−π, π]).
pub const DEFAULT_REAL: [f64; 2] = [-100.0, 100.0];
/// The domain of a slot without a declared range: every finite number.
pub const UNBOUNDED: [f64; 2] = [-f64::MAX, f64::MAX];

/// Zero, one and the unknown rate of an input whose port declares no motion, over boxes
/// (`surface::Dynamics::flow_dir`): every finite rate, so that a proof along a flow holds for
/// each.
const BOX_DIR: [Interval; 3] = [
    Interval {
        lo: 0.0,
        hi: 0.0,
        nan: false,
    },
    Interval {
        lo: 1.0,
        hi: 1.0,
        nan: false,
    },
    Interval {
        lo: -f64::MAX,
        hi: f64::MAX,
        nan: false,
    },
];

/// What stops the searches before their budgets: a deadline and a flag another thread may set.
#[derive(Debug, Clone, Copy, Default)]
pub struct Stop<'a> {
    pub deadline: Option<Instant>,
    pub cancel: Option<&'a AtomicBool>,
}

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
pub fn mark_reads(code: &hexa_core::ir::Code, r: &mut [bool]) {
    let n = r.len() as u32;
    for op in code.ops() {
        for (s, w) in op.reads().iter() {
            for k in s..(s + w as u32).min(n) {
                r[k as usize] = true;
            }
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
    /// No point of the sample box qualifies, but the proof over the larger domain did not
    /// finish (or found boxes where the predicate holds): the result rests on the sample box,
    /// and is no proof.
    Sampled,
}

/// What one search may spend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// Boxes evaluated per stage of the branch and bound.
    pub boxes: usize,
    /// Random points tried first.
    pub samples: usize,
    /// Also try the low and high corners of each box as witnesses, for predicates that may
    /// hold on the edge of the domain only (a guard `x >= 1` with x in [0, 1]).
    pub corners: bool,
}

/// The search's deterministic generator for sampling: the project's one generator, PCG
/// (`rand_pcg::Pcg64`), seeded through `SeedableRng::seed_from_u64`.
#[derive(Debug, Clone)]
pub struct Rng(rand_pcg::Pcg64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(rand::SeedableRng::seed_from_u64(seed))
    }
    pub fn next_u64(&mut self) -> u64 {
        rand::Rng::next_u64(&mut self.0)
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
    /// Per state slot, its domain: what proofs cover (the declared range, else every finite
    /// number; `t` and `dwell` from 0).
    pub base: Vec<Interval>,
    /// Per state slot, its sample box: where witnesses are sampled and first searched for (the
    /// declared range, else the defaults; `t` and `dwell` up to the horizon). Inside `base`.
    pub sampled: Vec<Interval>,
    /// Per state slot: a boolean (two values).
    pub boolean: Vec<bool>,
    /// Per state slot: a declared range the file can break, so not its domain (`ranges`).
    pub broken: Vec<bool>,
    /// Per state slot: a name for witnesses (`p.x`, `h`, `entry#1`, `dwell`).
    pub names: Vec<String>,
    /// The slots searched over (every state slot whose domain is not a point).
    pub free: Vec<usize>,
    /// How the state moves (the flows' directions, gradients over the free real slots).
    pub dy: Dynamics<'a>,
    pub state_len: usize,
    /// When searches must stop (`Options::time_budget`, a cancellation): a search that reaches
    /// it ends undecided.
    stop: Stop<'a>,
    /// Some search reached the deadline.
    timed_out: std::cell::Cell<bool>,
    /// Frames given back by `Frame`s, for the next `point_frame` and `interval_frame`.
    points: FramePool<f64>,
    boxes: FramePool<Interval>,
    /// The value numbers of every program (`facts`), and each edge's guard and each
    /// behaviour's invariant prepared for learning facts from.
    pub numbering: Numbering,
    guards: Vec<Prepared<'a>>,
    invariants: Vec<Prepared<'a>>,
    /// Each behaviour's flows, prepared for running under facts.
    flows: Vec<Prepared<'a>>,
    /// Per edge, what its jump does to the facts: the state slots it writes (resets, `dwell`,
    /// the entry values) and the number each entry slot then holds.
    jumps: Vec<JumpFacts>,
    /// Groups of free vec2 slots (each the slot of its x component) with one sample box, for
    /// `clustered_sample`; groups of one are left out.
    clusters: Vec<Vec<usize>>,
    /// The magnitudes of the nonzero constants the guards and invariants read.
    scales: Vec<f64>,
    /// The clusters that every program reads only by differences of their points (`shifts`):
    /// proofs may move the first point to the origin (`reduce`).
    shifted: Vec<Vec<usize>>,
    /// The sample box in the coordinates of `reduce`, where the branch and bound splits: the
    /// scale its splits are measured in.
    split_box: Vec<Interval>,
    /// The boxes the last stage of branch and bound found empty (in the coordinates of
    /// `reduce`): after a proof, its certificate (`take_cover`).
    cover: RefCell<Vec<Vec<Interval>>>,
}

/// What a jump does to the facts (`Facts::after_jump`): the state slots it writes, and the
/// value number each entry slot holds after it.
type JumpFacts = (Vec<bool>, Vec<(Slot, Vn)>);

/// Clustered samples per uniform sample (`Space::clustered_sample`).
const CLUSTERED_PER_SAMPLE: usize = 4;
/// Random points `find` moves onto a predicate (`repair`) when the branch and bound ended
/// within its budget with no witness.
const REPAIR_STARTS: usize = 32;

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

/// The (domain, sample box) of each component of a declared or undeclared range; an undeclared
/// one is `domain` (a port's, `PortDecl::domain`, else every finite number) sampled in `default`
/// (met with the domain).
fn range_parts(
    r: Option<Range>,
    ty: Type,
    domain: Option<[f64; 2]>,
    default: [f64; 2],
) -> Vec<([f64; 2], [f64; 2])> {
    match (r, ty) {
        (Some(Range::Real { lo, hi }), _) => vec![([lo, hi], [lo, hi])],
        (Some(Range::Vec2 { x, y }), _) => vec![(x, x), (y, y)],
        (None, Type::Bool) => vec![([0.0, 1.0], [0.0, 1.0])],
        (None, _) => {
            let d = domain.unwrap_or(UNBOUNDED);
            let sample = [default[0].max(d[0]), default[1].min(d[1])];
            let w = if ty == Type::Vec2 { 2 } else { 1 };
            vec![(d, sample); w]
        }
    }
}

/// An interval from bounds in either order.
fn ordered([lo, hi]: [f64; 2]) -> Interval {
    Interval::new(lo.min(hi), hi.max(lo))
}

impl<'a> Space<'a> {
    pub fn new(model: &'a Model, code: &'a Compiled, horizon_s: f64) -> Space<'a> {
        let broken = vec![false; code.layout.state_len as usize];
        Space::with_broken(model, code, horizon_s, &broken)
    }

    /// The space where the declared range of each slot marked in `broken` is no assumption
    /// (the file can break it, `ranges`): its domain is every finite number, its range the
    /// sample box.
    pub fn with_broken(
        model: &'a Model,
        code: &'a Compiled,
        horizon_s: f64,
        broken: &[bool],
    ) -> Space<'a> {
        let n = code.layout.state_len as usize;
        let mut base = vec![Interval::point(0.0); n];
        let mut sampled = vec![Interval::point(0.0); n];
        let mut boolean = vec![false; n];
        let mut names = vec![String::new(); n];
        let comp = |name: &str, k: usize, w: usize| -> String {
            if w == 2 {
                format!("{name}.{}", if k == 0 { "x" } else { "y" })
            } else {
                name.to_string()
            }
        };
        let declared = model
            .inputs
            .iter()
            .enumerate()
            .map(|(i, inp)| {
                let port = model.ports.decl(inp.port);
                let default = match port.sample {
                    Some(sample) => sample,
                    None if inp.ty == Type::Vec2 => DEFAULT_POSITION,
                    None => DEFAULT_REAL,
                };
                let domain = port.domain;
                (
                    code.layout.input[i],
                    inp.range,
                    inp.ty,
                    &inp.name,
                    domain,
                    default,
                )
            })
            .chain(model.vars.iter().enumerate().map(|(i, v)| {
                let default = if v.ty == Type::Vec2 {
                    DEFAULT_POSITION
                } else {
                    DEFAULT_REAL
                };
                (code.layout.var[i], v.range, v.ty, &v.name, None, default)
            }));
        for (s, range, ty, name, domain, default) in declared {
            let s = s as usize;
            let parts = range_parts(range, ty, domain, default);
            let w = parts.len();
            for (k, (domain, sample)) in parts.into_iter().enumerate() {
                let domain = if broken[s + k] { UNBOUNDED } else { domain };
                base[s + k] = ordered(domain);
                sampled[s + k] = ordered(sample);
                boolean[s + k] = ty == Type::Bool;
                names[s + k] = comp(name, k, w);
            }
        }
        let t = code.layout.time as usize;
        let d = code.layout.dwell as usize;
        for (s, name) in [(t, "t"), (d, "dwell")] {
            base[s] = Interval::new(0.0, f64::MAX);
            sampled[s] = Interval::new(0.0, horizon_s);
            names[s] = name.into();
        }
        // Entry values range over what their expressions take on each box: in a run they are
        // finite (a non-finite one stops it), so the domain is that range's finite part.
        let entries = |bx: &[Interval]| {
            let mut frame = vec![Interval::point(0.0); code.frame_len];
            frame[..n].copy_from_slice(bx);
            let _ = interp::run(
                code.entry_capture.ops(),
                &mut frame,
                &mut Proving::default(),
            );
            frame
        };
        let (in_base, in_sampled) = (entries(&base), entries(&sampled));
        for (i, e) in model.entries.iter().enumerate() {
            let s = code.layout.entry[i] as usize;
            let w = if e.expr.ty == Type::Vec2 { 2 } else { 1 };
            for k in 0..w {
                let all = ordered(UNBOUNDED);
                let domain = in_base[s + k].meet(all).unwrap_or(all);
                let iv = in_sampled[s + k];
                let sample = if iv.maybe_nonfinite() {
                    ordered(DEFAULT_REAL)
                } else {
                    iv
                };
                base[s + k] = Interval::new(domain.lo, domain.hi);
                sampled[s + k] = sample
                    .meet(domain)
                    .map_or(Interval::point(domain.mid()), |m| Interval::new(m.lo, m.hi));
                boolean[s + k] = e.expr.ty == Type::Bool;
                names[s + k] = comp(&format!("entry#{}", i + 1), k, w);
            }
        }
        let free: Vec<usize> = (0..n).filter(|&s| base[s].width() > 0.0).collect();
        let moving = free.iter().copied().filter(|&s| !boolean[s]).collect();
        let numbering = Numbering::new(n);
        let guards = code
            .edges
            .iter()
            .map(|e| Prepared::new(&numbering, &e.guard))
            .collect();
        let invariants = code
            .behaviours
            .iter()
            .map(|b| Prepared::new(&numbering, &b.invariant))
            .collect();
        let flows = code
            .behaviours
            .iter()
            .map(|b| Prepared::new(&numbering, &b.flows))
            .collect();
        let captured = numbering.number(&code.entry_capture).out;
        let jumps = code
            .edges
            .iter()
            .map(|ce| {
                let mut written = vec![false; n];
                for op in ce.resets.ops().iter().chain(code.entry_capture.ops()) {
                    if let Some((d, w)) = op.writes() {
                        for k in d..d + w as u32 {
                            if let Some(m) = written.get_mut(k as usize) {
                                *m = true;
                            }
                        }
                    }
                }
                written[d] = true;
                (written, captured.clone())
            })
            .collect();
        let mut clusters: Vec<Vec<usize>> = Vec::new();
        for s in 0..n.saturating_sub(1) {
            let pair = names[s].ends_with(".x")
                && names[s + 1].ends_with(".y")
                && !boolean[s]
                && (sampled[s].width() > 0.0 || sampled[s + 1].width() > 0.0);
            if !pair {
                continue;
            }
            let same =
                |g: &Vec<usize>| sampled[g[0]] == sampled[s] && sampled[g[0] + 1] == sampled[s + 1];
            match clusters.iter_mut().find(|g| same(g)) {
                Some(g) => g.push(s),
                None => clusters.push(vec![s]),
            }
        }
        clusters.retain(|g| g.len() > 1);
        let mut scales: Vec<f64> = code
            .edges
            .iter()
            .map(|e| &e.guard)
            .chain(code.behaviours.iter().map(|b| &b.invariant))
            .flat_map(|c| c.ops().iter())
            .filter_map(|op| match *op {
                hexa_core::ops::Op::Const(_, v) if v.is_finite() && v != 0.0 => Some(v.abs()),
                _ => None,
            })
            .collect();
        scales.sort_by(f64::total_cmp);
        scales.dedup();
        let shifted = shifts(code, &clusters);
        let mut sp = Space {
            numbering,
            guards,
            invariants,
            flows,
            jumps,
            clusters,
            scales,
            shifted,
            split_box: Vec::new(),
            cover: RefCell::default(),
            dy: Dynamics::new(model, code, moving),
            model,
            code,
            base,
            sampled,
            boolean,
            broken: broken.to_vec(),
            names,
            free,
            state_len: n,
            stop: Stop::default(),
            timed_out: std::cell::Cell::new(false),
            points: RefCell::default(),
            boxes: RefCell::default(),
        };
        sp.split_box = sp.reduce(&sp.sampled);
        sp
    }

    /// The space with searches stopped by `stop`.
    pub fn with_stop(mut self, stop: Stop<'a>) -> Space<'a> {
        self.stop = stop;
        self
    }

    /// Whether the searches must stop: the deadline has passed, or the analysis was cancelled
    /// (noted for `timed_out`). Every search loop asks it before each unit of its work (a box,
    /// a sample, a comparison), each at most one run of a program or a few: so a check ends
    /// within about its time budget, compile included, at any size of file.
    pub fn out_of_time(&self) -> bool {
        if self.timed_out.get() {
            return true;
        }
        let late = self.stop.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
            || self.stop.deadline.is_some_and(|d| Instant::now() >= d);
        if late {
            self.timed_out.set(true);
        }
        late
    }

    /// The boxes the last proof rests on (`Found::Never` of the search just made): per box,
    /// per state slot, `[lo, hi]`, in the coordinates of `reduce` (`shifted`).
    pub fn take_cover(&self) -> Vec<Vec<[f64; 2]>> {
        let boxes = std::mem::take(&mut *self.cover.borrow_mut());
        boxes
            .into_iter()
            .map(|b| b.iter().map(|i| [i.lo, i.hi]).collect())
            .collect()
    }

    /// The groups of vec2 slots proofs give relative to their first point (`reduce`).
    pub fn shifted(&self) -> &[Vec<usize>] {
        &self.shifted
    }

    /// Whether some search was cut short by the deadline (or a cancellation).
    pub fn timed_out(&self) -> bool {
        self.timed_out.get()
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

    /// The truth of `pred` over a box frame. Each step's program runs under the facts the
    /// steps before it give (`facts`: a guard that must be false, an invariant that holds), so
    /// that a value they compared is known there.
    pub fn eval_box_frame(&self, pred: &[Step], f: &mut [Interval]) -> Tri {
        self.eval_box_facts(pred, f, &mut Facts::default())
    }

    /// `eval_box_frame`, leaving in `facts` what the predicate's steps give.
    pub fn eval_box_facts(&self, pred: &[Step], f: &mut [Interval], facts: &mut Facts) -> Tri {
        let mut acc = Tri::True;
        let mut h = Proving::default();
        for step in pred {
            let t = match *step {
                Step::Inv(b) => {
                    let cb = &self.code.behaviours[b.index()];
                    self.run_learning(&self.invariants[b.index()], f, cb.holds, true, facts)
                }
                Step::Guard(e, want) => {
                    let out = self.code.edges[e.index()].guard_out;
                    let g = self.run_learning(&self.guards[e.index()], f, out, want, facts);
                    if want {
                        g
                    } else {
                        g.not()
                    }
                }
                Step::Flows(b) => {
                    let mut t = Tri::True;
                    for &e in &self.code.behaviours[b.index()].edges {
                        let out = self.code.edges[e.index()].guard_out;
                        let g = self.run_learning(&self.guards[e.index()], f, out, false, facts);
                        t = t.and(g.not());
                        if t == Tri::False {
                            break;
                        }
                    }
                    t
                }
                Step::Near(e, pc, lo, hi) => {
                    let ce = &self.code.edges[e.index()];
                    let mut at = SurfaceAt::new(pc);
                    let _ = interp::run(ce.guard.ops(), f, &mut at);
                    let t = match at.s {
                        None => Tri::Unknown,
                        Some(s) if s.nan => Tri::Unknown,
                        Some(s) if s.hi < lo || s.lo > hi => Tri::False,
                        Some(s) if s.lo >= lo && s.hi <= hi => Tri::True,
                        Some(_) => Tri::Unknown,
                    };
                    if t != Tri::False {
                        self.guards[e.index()].learn_near_after(facts, f, pc, lo, hi);
                    }
                    t
                }
                Step::Jump(e) => {
                    // What was known of the slots the jump writes is of the state before it.
                    let (written, captured) = &self.jumps[e.index()];
                    facts.after_jump(&self.numbering, written, captured);
                    let ce = &self.code.edges[e.index()];
                    let _ = interp::run(ce.resets.ops(), f, &mut h);
                    f[self.code.layout.dwell as usize] = Interval::point(0.0);
                    let _ = interp::run(self.code.entry_capture.ops(), f, &mut h);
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

    /// Runs a guard or invariant under `facts` and, unless its result is then known to be
    /// the other truth, learns what its result being `holds` says. The truth of the result;
    /// False where the facts leave no point.
    fn run_learning(
        &self,
        p: &Prepared,
        f: &mut [Interval],
        out: u32,
        holds: bool,
        facts: &mut Facts,
    ) -> Tri {
        let mut h = Under::new(facts, p.numbers());
        h.run(p.code.ops(), f);
        if h.empty {
            facts.empty = true;
            return Tri::from_bool(!holds);
        }
        let t = f[out as usize].truth();
        if t != Tri::from_bool(!holds) {
            p.learn_truth_after(facts, f, out, holds);
        }
        t
    }

    /// The prepared guard of an edge (`facts`).
    pub fn prepared_guard(&self, e: EdgeId) -> &Prepared<'a> {
        &self.guards[e.index()]
    }

    /// The prepared invariant of a behaviour (`facts`).
    pub fn prepared_invariant(&self, b: BehaviourId) -> &Prepared<'a> {
        &self.invariants[b.index()]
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
                    interp::run(ce.guard.ops(), f, &mut at).ok()?;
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
        vm::run(ce.guard.ops(), f).ok()?;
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
    /// each input's declared rate (NaN where it is unknown), 1 for `t` and `dwell`
    /// (`surface::Dynamics`).
    pub fn flow_point(&self, b: BehaviourId, f: &mut [f64]) -> Option<Vec<f64>> {
        self.dy.flow_point(b, f)
    }

    /// The same over a box (the flows code run on intervals).
    pub fn flow_box(&self, b: BehaviourId, f: &mut [Interval]) -> Vec<Interval> {
        let cb = &self.code.behaviours[b.index()];
        let _ = interp::run(cb.flows.ops(), f, &mut Proving::default());
        self.dy.flow_dir(b, f, BOX_DIR)
    }

    /// `flow_box` over the reals (`over_reals`): an input's undeclared rate is every real
    /// rate, unbounded, not every finite one.
    pub fn flow_box_over_reals(&self, b: BehaviourId, f: &mut [Interval]) -> Vec<Interval> {
        let cb = &self.code.behaviours[b.index()];
        let _ = interp::run(cb.flows.ops(), f, &mut Proving::default());
        let [zero, one, _] = BOX_DIR;
        self.dy.flow_dir(b, f, [zero, one, Interval::ENTIRE])
    }

    /// `bx` with every end at the float range's (±f64::MAX: a slot without a declared range,
    /// `t`, `dwell`, or a box the search cut there) taken to ±∞, for the numbers a certificate
    /// states (a rate, a gap). Over floats such a slot is bounded by f64::MAX, and a rate
    /// computed from it is a bound of the float format, not of the model: a value a reset
    /// grows without limit reaches any magnitude before it overflows. Over the reals an
    /// unbounded value gives an unbounded (or undefined) result, and no certificate.
    pub fn over_reals(&self, bx: &[Interval]) -> Vec<Interval> {
        (bx.iter().enumerate())
            .map(|(s, &v)| {
                if self.boolean.get(s).copied().unwrap_or(false) {
                    return v;
                }
                let lo = if v.lo <= -f64::MAX {
                    f64::NEG_INFINITY
                } else {
                    v.lo
                };
                let hi = if v.hi >= f64::MAX {
                    f64::INFINITY
                } else {
                    v.hi
                };
                Interval { lo, hi, nan: v.nan }
            })
            .collect()
    }

    /// `flow_box` over the part of the box where `pred` holds: the flows run under the facts
    /// `pred` gives (`facts`); `None` where no point of the box satisfies it.
    pub fn flow_box_where(
        &self,
        b: BehaviourId,
        pred: &[Step],
        f: &mut [Interval],
    ) -> Option<Vec<Interval>> {
        self.flow_box_facts(b, pred, f).map(|(dir, _)| dir)
    }

    /// `flow_box_where`, with the facts `pred` gives.
    pub fn flow_box_facts(
        &self,
        b: BehaviourId,
        pred: &[Step],
        f: &mut [Interval],
    ) -> Option<(Vec<Interval>, Facts)> {
        let mut facts = Facts::default();
        let mut g = f.to_vec();
        if self.eval_box_facts(pred, &mut g, &mut facts) == Tri::False || facts.empty {
            return None;
        }
        let cb = &self.code.behaviours[b.index()];
        let mut h = Under::new(&facts, self.flows[b.index()].numbers());
        h.run(cb.flows.ops(), f);
        if h.empty {
            return None;
        }
        let dir = self.dy.flow_dir(b, f, BOX_DIR);
        Some((dir, facts))
    }

    /// A random point of the sample box.
    pub fn sample(&self, rng: &mut Rng) -> Vec<f64> {
        (0..self.state_len)
            .map(|s| {
                let b = self.sampled[s];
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

    /// A random point of the sample box widened by `scale` about its middle, within the domain,
    /// in each slot whose domain is larger (a broken declared range's among them): where a
    /// proof over the domain failed, witnesses may lie out there.
    pub fn sample_widened(&self, rng: &mut Rng, scale: f64) -> Vec<f64> {
        let mut x = self.sample(rng);
        for (s, v) in x.iter_mut().enumerate() {
            let (b, d) = (self.sampled[s], self.base[s]);
            if self.boolean[s] || b == d {
                continue;
            }
            let (c, half) = (0.5 * b.lo + 0.5 * b.hi, (0.5 * b.width()).max(1.0) * scale);
            let (lo, hi) = ((c - half).max(d.lo), (c + half).min(d.hi));
            // Not lo + (hi - lo)·u: the width of every finite number overflows.
            let u = rng.unit();
            *v = lo * (1.0 - u) + hi * u;
        }
        x
    }

    /// A sample where points lie near each other: guards of a robot compare distances
    /// between positions (the goal, the sensed obstacle, the reference point) with the
    /// automaton's constants, thin sets that a uniform sample of a wide box misses. The
    /// first point of each group of vec2 slots with one sample box is uniform; each other
    /// one is at the same place, at a distance near one of the constants the guards and
    /// invariants read (within 10 % or a factor of two), or at a log-uniform distance, in a
    /// uniform direction. Only where a search wants witnesses: the exact machine decides.
    pub fn clustered_sample(&self, rng: &mut Rng) -> Vec<f64> {
        let mut x = self.sample(rng);
        for group in &self.clusters {
            let [bx, by] = [group[0], group[0] + 1].map(|s| x[s]);
            for &s in &group[1..] {
                let w = 0.5 * self.sampled[s].width().max(self.sampled[s + 1].width());
                let pick = rng.unit();
                let r = if pick < 0.25 || w == 0.0 {
                    0.0
                } else if pick < 0.75 && !self.scales.is_empty() {
                    let c = self.scales[(rng.next_u64() % self.scales.len() as u64) as usize];
                    // Half within 10 % of the constant (a band around it), half within a
                    // factor of two.
                    if rng.unit() < 0.5 {
                        c * (0.9 + 0.2 * rng.unit())
                    } else {
                        c * 10f64.powf(0.6 * rng.unit() - 0.3)
                    }
                } else {
                    w * 10f64.powf(-7.0 * rng.unit())
                };
                let a = std::f64::consts::TAU * rng.unit();
                let (px, py) = (bx + r * a.cos(), by + r * a.sin());
                let (ix, iy) = (self.sampled[s], self.sampled[s + 1]);
                x[s] = px.clamp(ix.lo, ix.hi);
                x[s + 1] = py.clamp(iy.lo, iy.hi);
            }
        }
        x
    }

    /// `bx` in the coordinates of a proof: in each group of `shifted` the first point at the
    /// origin and each other one ranging over its differences from it (an enclosure of
    /// `m − a` over the box). Every program reads the group only by such differences, and each
    /// difference the machine computes in `bx` is a value the moved box holds (the machine's
    /// `d − 0` is `d`), so what is proved over the moved box holds over `bx`. The moved box
    /// holds more combinations of differences than `bx` has: a point found there is a witness
    /// only where `restore` takes it back into `bx`.
    pub fn reduce(&self, bx: &[Interval]) -> Vec<Interval> {
        let mut out = bx.to_vec();
        for g in &self.shifted {
            let a = g[0];
            for k in 0..2 {
                for &m in &g[1..] {
                    let d = bx[m + k].sub(bx[a + k]);
                    out[m + k] = Interval::new(d.lo, d.hi);
                }
                out[a + k] = Interval::point(0.0);
            }
        }
        out
    }

    /// A point of the moved box (`reduce`) back in `bx`: each group's first point where every
    /// point of it, at its difference, lies in `bx` (the origin when it can), checked with the
    /// machine's sums; `None` when there is no such place.
    pub fn restore(&self, y: &[f64], bx: &[Interval]) -> Option<Vec<f64>> {
        let mut x = y.to_vec();
        for g in &self.shifted {
            let a = g[0];
            for k in 0..2 {
                let (mut lo, mut hi) = (bx[a + k].lo, bx[a + k].hi);
                for &m in &g[1..] {
                    lo = lo.max(bx[m + k].lo - y[m + k]);
                    hi = hi.min(bx[m + k].hi - y[m + k]);
                }
                if lo.partial_cmp(&hi).is_none_or(|o| o.is_gt()) {
                    return None;
                }
                let at = 0.0f64.clamp(lo, hi);
                x[a + k] = at;
                for &m in &g[1..] {
                    x[m + k] = at + y[m + k];
                }
            }
        }
        (0..self.state_len)
            .all(|s| bx[s].contains(x[s]))
            .then_some(x)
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

    /// `m` with every free real slot moved to the low (or high) end of the box `bx`.
    fn corner(&self, bx: &[Interval], m: &[f64], high: bool) -> Vec<f64> {
        let mut c = m.to_vec();
        for &s in &self.free {
            if !self.boolean[s] {
                c[s] = if high { bx[s].hi } else { bx[s].lo };
            }
        }
        c
    }

    /// The state slots a predicate reads (through every program its steps run).
    pub fn relevant(&self, pred: &[Step]) -> Vec<bool> {
        let mut r = vec![false; self.state_len];
        let mut code = |c: &hexa_core::ir::Code| mark_reads(c, &mut r);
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

    /// The centre and half width of slot `s`'s sample box (1 for a point), the units of
    /// `scaled`.
    fn sample_scale(&self, s: usize) -> (f64, f64) {
        let sm = self.split_box[s];
        let r = if sm.width() > 0.0 {
            0.5 * sm.width()
        } else {
            1.0
        };
        (sm.mid(), r)
    }

    /// A slot's value in units of its sample box: linear inside it (−1 to 1 across it), and
    /// logarithmic outside, so that bisection reaches the far ends of an unbounded domain
    /// (±1.8·10³⁰⁸) in a few dozen splits.
    fn scaled(&self, s: usize, x: f64) -> f64 {
        let (c, r) = self.sample_scale(s);
        let y = (x - c) / r;
        if y.abs() <= 1.0 {
            y
        } else {
            y.signum() * (1.0 + y.abs().ln())
        }
    }

    /// The inverse of `scaled`.
    fn unscaled(&self, s: usize, u: f64) -> f64 {
        let (c, r) = self.sample_scale(s);
        let y = if u.abs() <= 1.0 {
            u
        } else {
            u.signum() * (u.abs() - 1.0).exp()
        };
        c + r * y
    }

    /// How wide `b` is in slot `s`, relative to the slot's sample box (in `scaled` units
    /// outside it); 0 when it is too narrow to split.
    fn split_weight(&self, s: usize, b: Interval) -> f64 {
        if self.boolean[s] {
            return if b.lo < b.hi { 1.0 } else { 0.0 };
        }
        if b.width() <= 1e-12 * (1.0 + b.mag()) {
            return 0.0;
        }
        let sm = self.split_box[s];
        if b.lo >= sm.lo && b.hi <= sm.hi {
            b.width() / sm.width().max(1e-300)
        } else {
            0.5 * (self.scaled(s, b.hi) - self.scaled(s, b.lo))
        }
    }

    /// Where `b` is split in slot `s`: its midpoint inside the sample box, the midpoint in
    /// `scaled` units outside it.
    fn split_point(&self, s: usize, b: Interval) -> f64 {
        let sm = self.split_box[s];
        if b.lo >= sm.lo && b.hi <= sm.hi {
            return b.mid();
        }
        let m = self.unscaled(s, 0.5 * (self.scaled(s, b.lo) + self.scaled(s, b.hi)));
        if m > b.lo && m < b.hi {
            m
        } else {
            b.mid()
        }
    }

    /// Splits a box in two along its relatively widest free dimension among the slots marked in
    /// `relevant` (all free slots when `None`); `None` when it is too small to split.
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
            let w = self.split_weight(s, bx[s]);
            if w > best_w {
                best_w = w;
                best = Some(s);
            }
        }
        Some(self.split_at(bx, best?))
    }

    /// The free slots marked in `relevant` that `bx` can be split along, widest first, with their widths (`split_weight`).
    fn split_order(&self, bx: &[Interval], relevant: &[bool]) -> Vec<(usize, f64)> {
        let mut dims: Vec<(usize, f64)> = self
            .free
            .iter()
            .filter(|&&s| relevant[s])
            .map(|&s| (s, self.split_weight(s, bx[s])))
            .filter(|&(_, w)| w > 0.0)
            .collect();
        // Stable: among equal weights the first slot comes first, as in `bisect_among`.
        dims.sort_by(|a, b| b.1.total_cmp(&a.1));
        dims
    }

    /// `bx` split in two along slot `s`.
    fn split_at(&self, bx: &[Interval], s: usize) -> (Vec<Interval>, Vec<Interval>) {
        let (mut l, mut r) = (bx.to_vec(), bx.to_vec());
        if self.boolean[s] {
            l[s] = Interval::point(0.0);
            r[s] = Interval::point(1.0);
        } else {
            let m = self.split_point(s, bx[s]);
            l[s] = Interval::new(bx[s].lo, m);
            r[s] = Interval::new(m, bx[s].hi);
        }
        (l, r)
    }

    /// Proves `pred` empty on `start`, or finds a point where the exact machine says it holds,
    /// within `budget` boxes per stage (after `samples` random points).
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

    /// `search`, trying the corners of the boxes as witnesses too (`Budget::corners`).
    pub fn search_to_the_edges(
        &self,
        pred: &[Step],
        start: &[Interval],
        budget: usize,
        samples: usize,
        rng: &mut Rng,
    ) -> Found {
        self.search_to_the_edges_with(pred, start, budget, samples, rng, |_| true)
    }

    /// `search_to_the_edges` with an extra condition a witness must meet at the exact machine.
    pub fn search_to_the_edges_with(
        &self,
        pred: &[Step],
        start: &[Interval],
        budget: usize,
        samples: usize,
        rng: &mut Rng,
        accept: impl Fn(&[f64]) -> bool,
    ) -> Found {
        let budget = Budget {
            boxes: budget,
            samples,
            corners: true,
        };
        self.search_within(pred, start, budget, rng, accept)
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
        let budget = Budget {
            boxes: budget,
            samples,
            corners: false,
        };
        self.search_within(pred, start, budget, rng, accept)
    }

    fn search_within(
        &self,
        pred: &[Step],
        start: &[Interval],
        budget: Budget,
        rng: &mut Rng,
        accept: impl Fn(&[f64]) -> bool,
    ) -> Found {
        self.find(
            start,
            &self.relevant(pred),
            budget,
            rng,
            Some(pred),
            &mut |bx| self.eval_box(pred, bx),
            &mut |x| self.eval_point(pred, x) == Some(true) && accept(x),
        )
    }

    /// The search every proof and witness goes through. `test` decides a box by interval
    /// evaluation (`False`: no point of it qualifies; `True`: every point does); `holds` checks a
    /// point with the exact machine; only the slots marked in `relevant` are split.
    ///
    /// 1. `samples` random points of the sample box (inside `start`);
    /// 2. branch and bound over `start` within the sample box, each undecided box's midpoint
    ///    tried as a witness (at most `budget.boxes` boxes);
    /// 3. when that ends within the budget with neither, and `pred` (the predicate `holds`
    ///    tests, where the caller has one) is given, `REPAIR_STARTS` random points moved onto
    ///    it one comparison at a time (`repair`);
    /// 4. when the branch and bound proves no point qualifies, but `start` is larger than the
    ///    sample box in a relevant slot, branch and bound over the whole of `start` (again at
    ///    most `budget.boxes` evaluations), which proves it or ends undecided (`Sampled`); it
    ///    looks for no witness out there.
    #[allow(clippy::too_many_arguments)]
    pub fn find(
        &self,
        start: &[Interval],
        relevant: &[bool],
        budget: Budget,
        rng: &mut Rng,
        pred: Option<&[Step]>,
        test: &mut dyn FnMut(&[Interval]) -> Tri,
        holds: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Found {
        let inside = |x: &[f64]| (0..self.state_len).all(|s| start[s].contains(x[s]));
        for _ in 0..budget.samples {
            if self.out_of_time() {
                return Found::Budget;
            }
            let x = self.sample(rng);
            if inside(&x) && holds(&x) {
                return Found::Witness(x);
            }
        }
        if !self.clusters.is_empty() {
            for _ in 0..CLUSTERED_PER_SAMPLE * budget.samples {
                if self.out_of_time() {
                    return Found::Budget;
                }
                let x = self.clustered_sample(rng);
                if inside(&x) && holds(&x) {
                    return Found::Witness(x);
                }
            }
        }
        let local = self.within_sample(start);
        // The branch and bound works in the coordinates of `reduce`; its points come back
        // through `restore`.
        let orig = start;
        let start = &self.reduce(orig)[..];
        let local = local.map(|l| self.reduce(&l));
        let mut back = |y: &[f64]| self.restore(y, orig).filter(|x| holds(x));
        let mut moved = |y: &[f64]| back(y).is_some();
        if let Some(local) = &local {
            match self.witness_search(local, relevant, budget, test, &mut moved) {
                Found::Never => {}
                Found::Witness(y) => return back(&y).map_or(Found::Budget, Found::Witness),
                Found::Budget if pred.is_some() && !self.out_of_time() => {
                    let pred = pred.unwrap_or_default();
                    for _ in 0..REPAIR_STARTS {
                        let x = if self.clusters.is_empty() {
                            self.sample(rng)
                        } else {
                            self.clustered_sample(rng)
                        };
                        if let Some(y) = repair::repair(self, pred, &x) {
                            if inside(&y) && holds(&y) {
                                return Found::Witness(y);
                            }
                        }
                    }
                    return Found::Budget;
                }
                other => return other,
            }
            if !Self::larger(local, start, relevant) {
                return Found::Never;
            }
        }
        match self.prove(start, relevant, budget.boxes, test) {
            Found::Never => Found::Never,
            _ => match &local {
                Some(local) => {
                    match self.beyond_sample(start, local, relevant, budget, test, &mut moved) {
                        Some(y) => back(&y).map_or(Found::Sampled, Found::Witness),
                        None => Found::Sampled,
                    }
                }
                None => Found::Budget,
            },
        }
    }

    /// A witness outside the sample box, where the proof over the whole domain did not finish:
    /// the witness search again on the sample box widened by `10^k` (k = 1, 2, 4, …, 256) in
    /// each relevant slot whose domain is larger (a declared range the file breaks is no
    /// domain: a witness may lie outside it), at most a quarter of the budget each, the last
    /// pass (k = 512) over the whole domain. `None` when none finds one.
    fn beyond_sample(
        &self,
        start: &[Interval],
        local: &[Interval],
        relevant: &[bool],
        budget: Budget,
        test: &mut dyn FnMut(&[Interval]) -> Tri,
        holds: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Option<Vec<f64>> {
        let wide: Vec<usize> = (0..local.len())
            .filter(|&s| relevant[s] && local[s] != start[s])
            .collect();
        if wide.is_empty() {
            return None;
        }
        let pass = Budget {
            boxes: (budget.boxes / 4).max(1),
            ..budget
        };
        let mut k = 1i32;
        loop {
            let scale = 10f64.powi(k);
            let mut bx = local.to_vec();
            let mut whole = true;
            for &s in &wide {
                let (c, half) = (
                    0.5 * local[s].lo + 0.5 * local[s].hi,
                    (0.5 * local[s].width()).max(1.0) * scale,
                );
                let (lo, hi) = ((c - half).max(start[s].lo), (c + half).min(start[s].hi));
                whole &= lo == start[s].lo && hi == start[s].hi;
                bx[s] = Interval::new(lo, hi);
            }
            if self.out_of_time() {
                return None;
            }
            if let Found::Witness(y) = self.witness_search(&bx, relevant, pass, test, holds) {
                return Some(y);
            }
            if whole {
                return None;
            }
            k *= 2;
        }
    }

    /// A proof for a question that has no witness to look for, by the branch and bound that
    /// proves (in the coordinates of `reduce`, at most `budget` evaluations of `test` per
    /// stage): over `start` within the sample box, then, where `start` is larger in a
    /// relevant slot, over the whole of it. `Never` when proved, `Sampled` when proved within
    /// the sample box only, else `Budget`.
    pub fn prove_everywhere(
        &self,
        start: &[Interval],
        relevant: &[bool],
        budget: usize,
        test: &mut dyn FnMut(&[Interval]) -> Tri,
    ) -> Found {
        let local = self.within_sample(start);
        let whole = self.reduce(start);
        if let Some(local) = local.map(|l| self.reduce(&l)) {
            if self.prove(&local, relevant, budget, test) != Found::Never {
                return Found::Budget;
            }
            if !Self::larger(&local, &whole, relevant) {
                return Found::Never;
            }
            return match self.prove(&whole, relevant, budget, test) {
                Found::Never => Found::Never,
                _ => Found::Sampled,
            };
        }
        match self.prove(&whole, relevant, budget, test) {
            Found::Never => Found::Never,
            _ => Found::Budget,
        }
    }

    /// `start` within the sample box; `None` where they do not meet.
    fn within_sample(&self, start: &[Interval]) -> Option<Vec<Interval>> {
        (start.iter().zip(&self.sampled))
            .map(|(a, b)| a.meet(*b).map(|m| Interval::new(m.lo, m.hi)))
            .collect()
    }

    /// Whether `whole` is larger than `local` in a slot marked in `relevant`.
    fn larger(local: &[Interval], whole: &[Interval], relevant: &[bool]) -> bool {
        (0..local.len()).any(|s| relevant[s] && local[s] != whole[s])
    }

    /// The sample boxes a `Found::Sampled` rests on: each slot marked in `relevant` whose
    /// domain is larger than its sample box.
    pub fn sampled_ranges(&self, relevant: &[bool]) -> Vec<SampledRange> {
        (0..self.state_len)
            .filter(|&s| relevant[s] && self.sampled[s] != self.base[s])
            .map(|s| SampledRange {
                name: self.names[s].clone(),
                lo: self.sampled[s].lo,
                hi: self.sampled[s].hi,
            })
            .collect()
    }

    /// Depth-first branch and bound over `start` for a witness, at most `budget` boxes: each
    /// box not proved empty has its midpoint (and with `budget.corners` its low and high
    /// corners) tried, then is split along its widest slot.
    fn witness_search(
        &self,
        start: &[Interval],
        relevant: &[bool],
        budget: Budget,
        test: &mut dyn FnMut(&[Interval]) -> Tri,
        holds: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Found {
        let mut stack = vec![start.to_vec()];
        let mut used = 0usize;
        let mut dropped = false;
        self.cover.borrow_mut().clear();
        while let Some(bx) = stack.pop() {
            used += 1;
            if used > budget.boxes || self.out_of_time() {
                return Found::Budget;
            }
            if test(&bx) == Tri::False {
                self.cover.borrow_mut().push(bx);
                continue;
            }
            let m = self.mid(&bx);
            if holds(&m) {
                return Found::Witness(m);
            }
            if budget.corners {
                for corner in [self.corner(&bx, &m, false), self.corner(&bx, &m, true)] {
                    if holds(&corner) {
                        return Found::Witness(corner);
                    }
                }
            }
            match self.bisect_among(&bx, Some(relevant)) {
                Some((l, r)) => {
                    // Depth first, alternating sides so witnesses are found on both.
                    if used.is_multiple_of(2) {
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

    /// Depth-first branch and bound over `start` for a proof that no point qualifies, at most
    /// `budget` evaluations of `test`. An undecided box is split along the widest slot whose
    /// split proves one half empty (among those at least an eighth as wide as the widest),
    /// else the widest: on an unbounded domain, splitting a slot
    /// that decides nothing would double the boxes at every level. A box where `test` is `True`
    /// ends it undecided (the predicate holds there).
    fn prove(
        &self,
        start: &[Interval],
        relevant: &[bool],
        budget: usize,
        test: &mut dyn FnMut(&[Interval]) -> Tri,
    ) -> Found {
        if budget == 0 || self.out_of_time() {
            return Found::Budget;
        }
        let mut used = 1usize;
        self.cover.borrow_mut().clear();
        let mut stack = vec![(start.to_vec(), test(start))];
        let mut dropped = false;
        while let Some((bx, t)) = stack.pop() {
            match t {
                Tri::False => {
                    self.cover.borrow_mut().push(bx);
                    continue;
                }
                Tri::True => return Found::Budget,
                Tri::Unknown => {}
            }
            let mut dims = self.split_order(&bx, relevant);
            if dims.is_empty() {
                dropped = true;
                continue;
            }
            // Among the slots at least an eighth as wide as the widest: one that decides half
            // of the box along a slot that is already narrow would lead the search down to a
            // point in that slot while the others stay wide.
            let widest = dims[0].1;
            dims.retain(|&(_, w)| w >= widest / 8.0);
            let mut chosen = None;
            for (s, _) in dims {
                if used + 2 > budget || self.out_of_time() {
                    return Found::Budget;
                }
                let (l, r) = self.split_at(&bx, s);
                let (tl, tr) = (test(&l), test(&r));
                used += 2;
                if tl == Tri::True || tr == Tri::True {
                    return Found::Budget;
                }
                let decides = tl == Tri::False || tr == Tri::False;
                if chosen.is_none() || decides {
                    chosen = Some([(l, tl), (r, tr)]);
                }
                if decides {
                    break;
                }
            }
            stack.extend(chosen.into_iter().flatten());
        }
        if dropped {
            Found::Budget
        } else {
            Found::Never
        }
    }

    /// The witness at point `x` in behaviour `b`: the inputs and variables by name, with their
    /// types; `t` and `dwell` too where `reads` marks them (the slots the question depends on).
    pub fn witness(&self, x: &[f64], b: Option<BehaviourId>, reads: Option<&[bool]>) -> Witness {
        let l = &self.code.layout;
        let value = |s: u32, ty: Type| {
            let s = s as usize;
            match ty {
                Type::Real => Value::Real(x[s]),
                Type::Vec2 => Value::Vec2([x[s], x[s + 1]]),
                Type::Bool => Value::Bool(x[s] != 0.0),
            }
        };
        let mut state: Vec<(String, Value)> = Vec::new();
        for (i, inp) in self.model.inputs.iter().enumerate() {
            state.push((inp.name.clone(), value(l.input[i], inp.ty)));
        }
        for (i, var) in self.model.vars.iter().enumerate() {
            state.push((var.name.clone(), value(l.var[i], var.ty)));
        }
        let read = |slot: u32| {
            reads
                .is_some_and(|r| r[slot as usize])
                .then(|| x[slot as usize])
        };
        Witness {
            behaviour: b.map(|b| self.model.behaviours[b.index()].name.clone()),
            t_s: read(l.time),
            dwell_s: read(l.dwell),
            state,
            ..Witness::default()
        }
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

pub use hexa_diag::fmt_num;

/// The groups of `clusters` that the checker's programs read only by differences of their
/// points (`a - b`, `norm(a - b)`, or a component of one): translating every point of such a
/// group by one vector changes no value a program computes from them. A group some program
/// writes, or reads in any other way, is left out.
fn shifts(code: &Compiled, clusters: &[Vec<usize>]) -> Vec<Vec<usize>> {
    use hexa_core::ops::Op;
    let mut programs: Vec<&hexa_core::ir::Code> = vec![&code.entry_capture, &code.var_init];
    programs.push(&code.initial_resets);
    for b in &code.behaviours {
        programs.extend([&b.step, &b.guards, &b.flows, &b.invariant]);
    }
    for e in &code.edges {
        programs.extend([&e.guard, &e.resets]);
    }
    let differences = |g: &[usize]| {
        let of = |s: u32| {
            g.iter()
                .position(|&m| s as usize == m || s as usize == m + 1)
        };
        let point = |s: u32| g.contains(&(s as usize));
        let touches = |(s, w): (u32, u8)| (s..s + w as u32).any(|k| of(k).is_some());
        programs.iter().flat_map(|c| c.ops()).all(|op| {
            if op.writes().is_some_and(touches) {
                return false;
            }
            if !op.reads().iter().any(touches) {
                return true;
            }
            match *op {
                Op::Sub2(_, a, b) | Op::SubNorm(_, a, b) => point(a) && point(b),
                Op::Sub(_, a, b) => {
                    let axis = |s: u32| of(s).map(|i| s as usize - g[i]);
                    of(a).is_some() && of(b).is_some() && axis(a) == axis(b)
                }
                _ => false,
            }
        })
    };
    clusters
        .iter()
        .filter(|g| differences(g))
        .cloned()
        .collect()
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
