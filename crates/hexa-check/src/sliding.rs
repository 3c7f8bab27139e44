//! The proof that two behaviours cannot chatter: no point of the domain where a run could slide
//! (Filippov) between them.
//!
//! A *sliding point* of A ⇄ B is a state x that a run approaches while it switches A → B → A …
//! without end, flowing in both behaviours for times that shrink to 0, and goes on switching
//! so for a time (a Filippov sliding motion; switching times that accumulate at x are Zeno, a
//! finding of their own). Near x then:
//! 1. A's invariant holds and A flows (no edge of A holds), B's likewise after the jump;
//! 2. the guard g₁ of the edge A → B is false where A is entered and true where it fires: it
//!    switches in every neighbourhood of x, and so does the guard g₂ of B → A near x' = J₁(x)
//!    (the state after the jump's resets, `dwell` restarted, `entry(...)` values taken);
//! 3. `dwell` is 0 at x (each stay shrinks to nothing), and a variable reset by the pair's edges
//!    comes back to itself: x = J₂(J₁(x)) on it;
//! 4. some comparison of g₁ switches infinitely often. A comparison whose surface function s
//!    reads no slot the jumps write (reset variables, `dwell`, entry values) and passes through
//!    no jump of its operations (`sign`, the cut of `atan2` and `angle`, a value that may be
//!    infinite) changes only along the flows; if ∇s·f_A and ∇s·f_B (f_B after the jump) have
//!    one sign near x (either may be 0), s is monotone along the run, and the comparison
//!    switches twice at most. So g₁ has a comparison near x that is on its surface (0 ∈ s) and
//!    is not of that kind, and so has g₂ near x'.
//! 5. Where g₁ is one comparison `s < 0` (or `s ≤ 0`) near x — its value whichever way the
//!    others fall —, each of A's stays turns it true and each of B's stays before a stay of A
//!    turns it false again (A flows only where g₁ is false, and the jumps leave s as it is): A
//!    must move s down and B up somewhere near x. A flow that moves s only up in A (a flow
//!    tangent to the surface, or leaving it), or only down in B, leaves no sliding point; so
//!    for g₂ with B and A.
//!
//! 6. A run that chatters goes on for a time (switching times that accumulate are Zeno, a
//!    finding of their own): over it, the state moves on the slots the jumps do not write at a
//!    velocity α·f_A + (1 − α)·f_B, α its share of the time in A, while some comparison of g₁
//!    and some of g₂ are held on their surfaces, each of the kind of 4 (their surface functions'
//!    rates along that velocity are 0 almost everywhere on the times they are held). A box
//!    where no one α ∈ [0, 1] does that for a comparison of each has no sliding point: the two
//!    water tanks, whose guards `x2 <= 0` and `x1 <= 0` would hold x2 with α = 1/3 and x1
//!    with α = 2/3, only accumulate into their corner.
//!
//! Each is checked by interval evaluation (the gradients along the flows by interval dual
//! numbers) on the box widened by a hair in every real slot, which holds a neighbourhood of each
//! of its points; a box where one fails has no sliding point, and branch and bound (`Space::find`,
//! over the whole domain) proves there is none anywhere. The inputs move along the flows as
//! their ports declare (`surface::Dynamics`), as everywhere in the checker: held, the integral
//! of an output, or at every finite rate where the motion is not declared.

use super::facts::Facts;
use super::space::{mark_reads, Found, Space, Step};
use crate::recheck::{Back, Way, Why};
use hexa_core::interp::{self, Cmp, Dual, Hooks, Val};
use hexa_core::interval::{Interval, Tri};
use hexa_core::ops::Domain;
use hexa_core::sema::model::*;
use hexa_syntax::ast::Type;

/// An interval dual number that remembers whether it may not change continuously along the
/// flows: it read a slot the jumps write, or went through an operation with a jump.
///
/// **Invariant:** every operation of `Domain` that is discontinuous somewhere sets `taint` where
/// its operands reach the discontinuity; the others pass it on. Every method is written out:
/// none of `Domain`'s defaults is relied on.
#[derive(Debug, Clone, Copy)]
struct Tracked {
    v: Dual<Interval>,
    taint: bool,
}

impl Tracked {
    fn of(v: Dual<Interval>, taint: bool) -> Tracked {
        Tracked {
            v,
            taint: taint || v.v.maybe_nonfinite() || v.d.nan,
        }
    }
    fn un(self, v: Dual<Interval>) -> Tracked {
        Tracked::of(v, self.taint)
    }
    fn bin(self, o: Tracked, v: Dual<Interval>) -> Tracked {
        Tracked::of(v, self.taint || o.taint)
    }
}

impl Domain for Tracked {
    fn konst(x: f64) -> Self {
        Tracked::of(Dual::konst(x), false)
    }
    fn add(self, o: Self) -> Self {
        self.bin(o, self.v.add(o.v))
    }
    fn sub(self, o: Self) -> Self {
        self.bin(o, self.v.sub(o.v))
    }
    fn mul(self, o: Self) -> Self {
        self.bin(o, self.v.mul(o.v))
    }
    fn div(self, o: Self) -> Self {
        // A divisor that may be 0 jumps (through ±∞).
        let r = self.bin(o, self.v.div(o.v));
        Tracked::of(r.v, r.taint || o.v.v.contains(0.0))
    }
    fn pow(self, o: Self) -> Self {
        let r = self.bin(o, self.v.pow(o.v));
        Tracked::of(r.v, r.taint || self.v.v.contains(0.0))
    }
    fn neg(self) -> Self {
        self.un(self.v.neg())
    }
    fn sqr(self) -> Self {
        self.un(self.v.sqr())
    }
    fn abs(self) -> Self {
        self.un(self.v.abs())
    }
    fn sqrt(self) -> Self {
        self.un(self.v.sqrt())
    }
    fn exp(self) -> Self {
        self.un(self.v.exp())
    }
    fn ln(self) -> Self {
        self.un(self.v.ln())
    }
    fn sin(self) -> Self {
        self.un(self.v.sin())
    }
    fn cos(self) -> Self {
        self.un(self.v.cos())
    }
    fn tan(self) -> Self {
        // Across a pole the value jumps from +∞ to −∞: the enclosure is then unbounded.
        self.un(self.v.tan())
    }
    fn sign(self) -> Self {
        Tracked::of(self.v.sign(), self.taint || self.v.v.contains(0.0))
    }
    fn atan2(self, x: Self) -> Self {
        // The cut: y = 0 with x ≤ 0 (and the origin), where the angle jumps by 2π.
        let cut = self.v.v.contains(0.0) && x.v.v.lo <= 0.0;
        let r = self.bin(x, self.v.atan2(x.v));
        Tracked::of(r.v, r.taint || cut)
    }
    fn min(self, o: Self) -> Self {
        self.bin(o, self.v.min(o.v))
    }
    fn max(self, o: Self) -> Self {
        self.bin(o, self.v.max(o.v))
    }
    fn hypot(self, o: Self) -> Self {
        self.bin(o, self.v.hypot(o.v))
    }
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    fn clamp(self, lo: Self, hi: Self) -> Self {
        Tracked::of(self.v.clamp(lo.v, hi.v), self.taint || lo.taint || hi.taint)
    }
    fn maybe_nonfinite(self) -> bool {
        self.v.maybe_nonfinite()
    }
}

impl Val for Tracked {
    fn truth(self) -> Tri {
        self.v.truth()
    }
    fn boolean(t: Tri) -> Self {
        Tracked::of(Dual::boolean(t), false)
    }
    fn less(self, o: Self) -> Tri {
        self.v.less(o.v)
    }
    fn hull(self, o: Self) -> Self {
        self.bin(o, self.v.hull(o.v))
    }
    /// Where the condition is unknown, the choice may switch from one branch to the other: a
    /// jump.
    fn select(c: Tri, a: Self, b: Self) -> Self {
        match c {
            Tri::True => a,
            Tri::False => b,
            Tri::Unknown => Tracked::of(a.v.hull(b.v), true),
        }
    }
    fn mag(self) -> f64 {
        self.v.mag()
    }
}

/// Per comparison met (by op index): the hull of its surface function, of its derivative along
/// the direction, whether it may not change continuously, and its sign test.
#[derive(Default)]
struct Rates(Vec<(usize, Interval, Interval, bool, Cmp)>);

impl Hooks<Tracked> for Rates {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Tracked, _: f64) -> Tri {
        match self.0.iter_mut().find(|r| r.0 == pc) {
            Some(r) => {
                r.1 = r.1.hull(s.v.v);
                r.2 = r.2.hull(s.v.d);
                r.3 |= s.taint;
            }
            None => self.0.push((pc, s.v.v, s.v.d, s.taint, cmp)),
        }
        cmp.on_interval(s.v.v)
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

/// The comparisons of `code` on the frame `f`, with their derivatives along `dir`; `written`
/// marks the slots whose values the jumps set.
fn rates(code: &hexa_core::ir::Code, f: &[Interval], dir: &[Interval], written: &[bool]) -> Rates {
    let zero = Interval::point(0.0);
    let mut frame: Vec<Tracked> = f
        .iter()
        .enumerate()
        .map(|(i, &v)| Tracked {
            v: Dual::new(v, dir.get(i).copied().unwrap_or(zero)),
            taint: written.get(i).copied().unwrap_or(false),
        })
        .collect();
    let mut r = Rates::default();
    let _ = interp::run(code.ops(), &mut frame, &mut r);
    r
}

/// `Rates` that leave every comparison undecided, so that the code runs every path: each
/// comparison is met whichever way the others fall.
struct AllPaths(Rates);

impl Hooks<Tracked> for AllPaths {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Tracked, scale: f64) -> Tri {
        let _ = self.0.decide(pc, cmp, s, scale);
        Tri::Unknown
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

/// The derivative along `dir` of the surface function of the comparison at `pc` of `code` on
/// the frame `f`, whatever the other comparisons decide; whether it may jump there (an
/// operation with a jump: `sign`, a cut, a choice of an `if`, a value that may be infinite);
/// and its sign test. `None` where the comparison is not in the code.
pub fn rate_at(
    code: &hexa_core::ir::Code,
    f: &[Interval],
    dir: &[Interval],
    pc: usize,
) -> Option<(Interval, bool, Cmp)> {
    surface_at(code, f, dir, pc).map(|(_, d, taint, test)| (d, taint, test))
}

/// [`rate_at`] with the hull of the surface function's value on `f` first.
pub fn surface_at(
    code: &hexa_core::ir::Code,
    f: &[Interval],
    dir: &[Interval],
    pc: usize,
) -> Option<(Interval, Interval, bool, Cmp)> {
    let zero = Interval::point(0.0);
    let mut frame: Vec<Tracked> = f
        .iter()
        .enumerate()
        .map(|(i, &v)| Tracked::of(Dual::new(v, dir.get(i).copied().unwrap_or(zero)), false))
        .collect();
    let mut r = AllPaths(Rates::default());
    let _ = interp::run(code.ops(), &mut frame, &mut r);
    r.0 .0
        .into_iter()
        .find(|r| r.0 == pc)
        .map(|(_, s, d, taint, test)| (s, d, taint, test))
}

/// Whether `d1` and `d2` have one sign (0 included): s moves one way only.
fn one_way(d1: Interval, d2: Interval) -> bool {
    !d1.nan && !d2.nan && ((d1.lo >= 0.0 && d2.lo >= 0.0) || (d1.hi <= 0.0 && d2.hi <= 0.0))
}

/// Decides the comparison at `pc` as `to`, the others by their values.
struct Force {
    pc: usize,
    to: Tri,
}

impl Hooks<Interval> for Force {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Interval, _: f64) -> Tri {
        if pc == self.pc {
            self.to
        } else {
            cmp.on_interval(s)
        }
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

/// Whether the guard `code` (its truth in slot `out`) is, on the frame `f`, the comparison at
/// `pc` itself: true where it holds and false where it does not, whatever the others are.
fn is_the_comparison(code: &hexa_core::ir::Code, out: u32, f: &[Interval], pc: usize) -> bool {
    [Tri::True, Tri::False].into_iter().all(|to| {
        let mut g = f.to_vec();
        let _ = interp::run(code.ops(), &mut g, &mut Force { pc, to });
        g.get(out as usize).is_some_and(|v| v.truth() == to)
    })
}

/// Whether the flow at rate `d1` may turn the comparison `test` true and the flow at rate `d2`
/// may turn it false (condition 5 of the module's header); for `==` and `!=`, which have no
/// sides, always.
fn turned_both_ways(test: Cmp, d1: Interval, d2: Interval) -> bool {
    match test {
        // True below the surface: d1 must go down somewhere, d2 up.
        Cmp::Neg | Cmp::NonPos => (d1.nan || d1.lo < 0.0) && (d2.nan || d2.hi > 0.0),
        Cmp::Zero | Cmp::NonZero => true,
    }
}

/// Whether no comparison of the guard `code` (its truth in slot `out`) may switch infinitely
/// often near the frame `f` while the run follows `dir1` (the flow the guard's behaviour leaves
/// by it) and `dir2` (conditions 4 and 5 of the module's header): per comparison met, how it
/// keeps from switching; `None` where one may switch.
fn still_on(
    code: &hexa_core::ir::Code,
    out: u32,
    f: &[Interval],
    dir1: &[Interval],
    dir2: &[Interval],
    written: &[bool],
) -> Option<Vec<(usize, Way)>> {
    let (r1, r2) = (rates(code, f, dir1, written), rates(code, f, dir2, written));
    r1.0.iter()
        .map(|&(pc, s, d1, t1, test)| {
            let on = s.nan || s.contains(0.0);
            let (d2, t2) =
                r2.0.iter()
                    .find(|r| r.0 == pc)
                    .map_or((Interval::ENTIRE, true), |r| (r.2, r.3));
            if !on {
                return Some((pc, Way::Off));
            }
            if t1 || t2 {
                return None;
            }
            if one_way(d1, d2) {
                let up = d1.lo >= 0.0 && d2.lo >= 0.0;
                return Some((pc, if up { Way::Up } else { Way::Down }));
            }
            (!turned_both_ways(test, d1, d2) && is_the_comparison(code, out, f, pc))
                .then_some((pc, Way::Alone))
        })
        .collect()
}

/// The shares α of the time in A (condition 6 of the module's header) in `SHARES` bins of
/// [0, 1], bit k for [k, k + 1]/SHARES.
const SHARES: u32 = 64;

/// The bins of the shares α of the time in A at which some comparison of the guard `code` on
/// the frame `f` that may be on its surface is held there: 0 ∈ α·d_A + (1 − α)·d_B, its
/// surface function's rates along A's flow `dir_a` and B's `dir_b`. `None` where such a
/// comparison may jump or reads what the jumps write (no share is excluded).
fn shares(
    code: &hexa_core::ir::Code,
    f: &[Interval],
    dir_a: &[Interval],
    dir_b: &[Interval],
    written: &[bool],
) -> Option<u64> {
    let (ra, rb) = (
        rates(code, f, dir_a, written),
        rates(code, f, dir_b, written),
    );
    let mut bins = 0u64;
    for &(pc, v, da, ta, _) in &ra.0 {
        if !v.nan && !v.contains(0.0) {
            continue;
        }
        let &(_, _, db, tb, _) = rb.0.iter().find(|r| r.0 == pc)?;
        if ta || tb || da.nan || db.nan {
            return None;
        }
        for k in 0..SHARES {
            let share = Interval::new(k as f64 / SHARES as f64, (k + 1) as f64 / SHARES as f64);
            let rest = Interval::point(1.0).sub(share);
            let moved = share.mul(da).add(rest.mul(db));
            if moved.nan || moved.contains(0.0) {
                bins |= 1 << k;
            }
        }
    }
    Some(bins)
}

/// How near its surface a comparison is taken to be where `prove` asks what the other guard
/// can do there (any positive width is sound: a sliding point's neighbours come closer).
const NEAR: f64 = 1e-9;

/// `b` widened by a hair at both ends (within the finite numbers).
fn widen(b: Interval) -> Interval {
    let hair = |x: f64| 1e-9 * (1.0 + x.abs());
    let lo = (b.lo - hair(b.lo)).max(-f64::MAX);
    let hi = (b.hi + hair(b.hi)).min(f64::MAX);
    Interval { lo, hi, nan: b.nan }
}

/// How a search for a sliding point of a pair ended, and over how many comparisons.
pub struct Proof {
    pub found: Found,
    /// The comparisons of the guards of `A -> B` the proof went over.
    pub surfaces: usize,
    /// The slots the proof read (for the sampled ranges of a `Found::Sampled`).
    pub relevant: Vec<bool>,
    /// Where proved: per edge of `e12`, the boxes of its cover (`Space::take_cover`) and why
    /// each holds no sliding point.
    pub certificate: Vec<(EdgeId, Cover, Vec<Why>)>,
}

/// Boxes as `Space::take_cover` gives them: per box, per state slot, `[lo, hi]`.
pub type Cover = Vec<Vec<[f64; 2]>>;

/// Searches for a sliding point of `a` ⇄ `b` (`e12`: the live edges from `a` to `b`, `e21` back),
/// within `budget` boxes per edge of `e12` and stage; `Found::Never` proves there is none.
pub fn prove(
    sp: &Space,
    budget: usize,
    a: BehaviourId,
    b: BehaviourId,
    e12: &[EdgeId],
    e21: &[EdgeId],
) -> Proof {
    let model = sp.model;
    let layout = &sp.code.layout;
    let n = sp.state_len;
    // The slots the jumps write.
    let mut written = vec![false; n];
    written[layout.dwell as usize] = true;
    for (i, e) in model.entries.iter().enumerate() {
        let w = if e.expr.ty == Type::Vec2 { 2 } else { 1 };
        for k in 0..w {
            written[layout.entry[i] as usize + k] = true;
        }
    }
    let mut reset = vec![false; n];
    for &e in e12.iter().chain(e21) {
        for r in &model.edges[e.index()].resets {
            let w = if model.vars[r.var.index()].ty == Type::Vec2 {
                2
            } else {
                1
            };
            for k in 0..w {
                let s = layout.var[r.var.index()] as usize + k;
                written[s] = true;
                reset[s] = true;
            }
        }
    }
    // The slots the conditions read.
    let mut pred = vec![Step::Inv(a), Step::Flows(a), Step::Inv(b), Step::Flows(b)];
    pred.extend(e12.iter().chain(e21).map(|&e| Step::Jump(e)));
    let mut relevant = sp.relevant(&pred);
    mark_reads(&sp.code.behaviours[a.index()].flows, &mut relevant);
    mark_reads(&sp.code.behaviours[b.index()].flows, &mut relevant);
    let d = layout.dwell as usize;
    relevant[d] = false;
    // Where a sliding point can be: dwell 0.
    let mut start = sp.base.clone();
    start[d] = Interval::point(0.0);
    let widened = |bx: &[Interval]| -> Vec<Interval> {
        bx.iter()
            .enumerate()
            .map(|(s, &v)| if sp.boolean[s] { v } else { widen(v) })
            .collect()
    };
    let truth = |pred: &[Step], f: &[Interval]| sp.eval_box_frame(pred, &mut f.to_vec());
    let guard = |e: EdgeId, f: &[Interval]| truth(&[Step::Guard(e, true)], f);
    let after = |e: EdgeId, f: &[Interval]| -> Vec<Interval> {
        let mut g = f.to_vec();
        let _ = sp.eval_box_frame(&[Step::Jump(e)], &mut g);
        sp.interval_frame(&widened(&g[..n])).to_vec()
    };
    let mut surfaces = 0;
    let mut worst = Found::Never;
    let mut certificate = Vec::new();
    let reads_written = |code: &hexa_core::ir::Code| {
        let mut r = vec![false; n];
        mark_reads(code, &mut r);
        (0..n).any(|s| r[s] && written[s])
    };
    for &e1 in e12 {
        let g1 = &sp.code.edges[e1.index()].guard;
        let atoms = hexa_exec::surface::comparisons(g1);
        surfaces += atoms.len();
        // Where the guards read nothing the jumps write, a run that slides at x switches to B
        // where a comparison of g₁ crosses its surface, and g₂ holds at states that come to
        // x, where that comparison (one of finitely many, continuous) is as near its surface
        // as one likes: a box where, under the facts of each surface of g₁, g₂ has no point
        // has no sliding point (the wall follower's `hit` on rho = d_o − δ_hit, and its
        // `goal_free` wanting rho > d_o − δ_leave).
        // A g₂ that reads what the jump writes (Bug2's `hit_d`, set on the way in) is taken
        // after the jump: it holds at states of B's short stays after the jump at states near
        // x, which the widened frame after the jump holds (`dwell` near 0, reset variables at
        // their values after it, the rest near x), and the facts of g₁'s surface that read
        // nothing the jump writes hold there too (`Facts::after_jump` keeps only those).
        let plain1 = !reads_written(g1);
        let apart = |f: &[Interval]| {
            // A comparison through an operation with a jump need not come near its surface
            // near x: then nothing is concluded.
            let tainted = || rates(g1, f, &[], &written).0.iter().any(|r| r.3);
            // Out of time, no box is apart: the branch and bound then ends undecided.
            plain1
                && !tainted()
                && atoms.iter().all(|&pc| {
                    !sp.out_of_time()
                        && e21.iter().all(|&e2| {
                            let near = Step::Near(e1, pc, -NEAR, NEAR);
                            let mut facts = Facts::default();
                            let mut g = f.to_vec();
                            if !reads_written(&sp.code.edges[e2.index()].guard) {
                                let pred = [near, Step::Guard(e2, true)];
                                return sp.eval_box_facts(&pred, &mut g, &mut facts) == Tri::False;
                            }
                            if sp.eval_box_facts(&[near, Step::Jump(e1)], &mut g, &mut facts)
                                == Tri::False
                            {
                                return true;
                            }
                            let mut f2 = sp.interval_frame(&widened(&g[..n]));
                            let pred = [Step::Guard(e2, true)];
                            sp.eval_box_facts(&pred, &mut f2, &mut facts) == Tri::False
                        })
                })
        };
        let why_not = |bx: &[Interval]| -> Option<Why> {
            let k = widened(bx);
            let f = sp.interval_frame(&k);
            if truth(&[Step::Inv(a), Step::Flows(a)], &f) == Tri::False {
                return Some(Why::Stops);
            }
            match guard(e1, &f) {
                Tri::True => return Some(Why::Constant(true)),
                Tri::False => return Some(Why::Constant(false)),
                Tri::Unknown => {}
            }
            if apart(&f) {
                return Some(Why::Apart);
            }
            let f2 = after(e1, &f);
            if truth(&[Step::Inv(b), Step::Flows(b)], &f2) == Tri::False {
                return Some(Why::StopsAfter);
            }
            let fa = sp.flow_box(a, &mut f.clone());
            let fb = sp.flow_box(b, &mut f2.clone());
            let out1 = sp.code.edges[e1.index()].guard_out;
            if let Some(ways) = still_on(g1, out1, &f, &fa, &fb, &written) {
                return Some(Why::Still(ways));
            }
            // A's flow after each edge back, where it was needed (again by condition 6).
            let mut back_flows: Vec<Option<Vec<Interval>>> = vec![None; e21.len()];
            let backs: Option<Vec<Back>> = e21
                .iter()
                .zip(&mut back_flows)
                .map(|(&e2, back_flow)| {
                    match guard(e2, &f2) {
                        Tri::True => return Some(Back::Constant(true)),
                        Tri::False => return Some(Back::Constant(false)),
                        Tri::Unknown => {}
                    }
                    let f3 = after(e2, &f2);
                    // A reset variable comes back to itself.
                    if (0..n).any(|s| reset[s] && f3[s].meet(k[s]).is_none()) {
                        return Some(Back::Away);
                    }
                    let fa3 = back_flow.insert(sp.flow_box(a, &mut f3.clone()));
                    let ce2 = &sp.code.edges[e2.index()];
                    still_on(&ce2.guard, ce2.guard_out, &f2, &fb, fa3, &written).map(Back::Still)
                })
                .collect();
            if let Some(backs) = backs {
                return Some(Why::NoReturn(backs));
            }
            // Condition 6: one share of the time in `a` that holds a comparison of g₁ and one
            // of g₂ on their surfaces.
            let by1 = shares(g1, &f, &fa, &fb, &written)?;
            let mut by2 = 0u64;
            for (&e2, back_flow) in e21.iter().zip(back_flows) {
                let fa3 = back_flow.unwrap_or_else(|| sp.flow_box(a, &mut after(e2, &f2)));
                by2 |= shares(&sp.code.edges[e2.index()].guard, &f2, &fa3, &fb, &written)?;
            }
            (by1 & by2 == 0).then_some(Why::Unbalanced)
        };
        // Why each box the search found empty is: the cover's boxes are among them.
        let mut why: std::collections::HashMap<Vec<u64>, Why> = Default::default();
        let key = |bx: &[Interval]| -> Vec<u64> {
            bx.iter()
                .flat_map(|i| [i.lo.to_bits(), i.hi.to_bits()])
                .collect()
        };
        let mut test = |bx: &[Interval]| -> Tri {
            match why_not(bx) {
                Some(w) => {
                    why.insert(key(bx), w);
                    Tri::False
                }
                None => Tri::Unknown,
            }
        };
        // No witness is looked for (a point would be no sliding point, only undecided): the
        // branch and bound that proves, over the whole domain.
        let found = sp.prove_everywhere(&start, &relevant, budget, &mut test);
        if found == Found::Never {
            let boxes = sp.take_cover();
            let whys = boxes
                .iter()
                .map(|b| {
                    let k: Vec<u64> = b
                        .iter()
                        .flat_map(|i| [i[0].to_bits(), i[1].to_bits()])
                        .collect();
                    why.remove(&k).unwrap_or(Why::Apart)
                })
                .collect();
            certificate.push((e1, boxes, whys));
        }
        worst = match (worst, found) {
            (Found::Never, Found::Never) => Found::Never,
            (Found::Never | Found::Sampled, Found::Never | Found::Sampled) => Found::Sampled,
            // No witness is looked for: a point would be no sliding point, only undecided.
            _ => Found::Budget,
        };
        if worst == Found::Budget {
            break;
        }
    }
    Proof {
        found: worst,
        surfaces,
        relevant,
        certificate,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(lo: f64, hi: f64) -> Tracked {
        Tracked::of(
            Dual::new(Interval::new(lo, hi), Interval::point(1.0)),
            false,
        )
    }

    #[test]
    fn jumps_of_the_operations_taint_and_smooth_ones_do_not() {
        // sign and a divisor through 0, the cut of atan2 (y = 0, x <= 0): jumps.
        assert!(t(-1.0, 1.0).sign().taint);
        assert!(!t(0.5, 1.0).sign().taint);
        assert!(t(1.0, 2.0).div(t(-1.0, 1.0)).taint);
        assert!(!t(1.0, 2.0).div(t(0.5, 1.0)).taint);
        assert!(t(-0.1, 0.1).atan2(t(-2.0, -1.0)).taint);
        assert!(!t(-0.1, 0.1).atan2(t(1.0, 2.0)).taint);
        // Smooth operations pass a taint on and make none.
        let smooth = t(0.5, 1.0)
            .mul(t(-3.0, 3.0))
            .sin()
            .exp()
            .abs()
            .max(t(0.0, 1.0));
        assert!(!smooth.taint);
        assert!(t(-1.0, 1.0).sign().add(t(0.0, 1.0)).sqrt().taint);
    }

    #[test]
    fn one_way_allows_a_flow_that_does_not_move_the_comparison() {
        let (pos, neg, zero) = (
            Interval::new(0.5, 2.0),
            Interval::new(-2.0, -0.5),
            Interval::point(0.0),
        );
        assert!(one_way(pos, pos) && one_way(neg, zero) && one_way(zero, zero));
        assert!(!one_way(pos, neg) && !one_way(Interval::new(-0.1, 0.1), pos));
    }

    #[test]
    fn a_sliding_turns_a_guard_true_by_one_flow_and_false_by_the_other() {
        let (down, up, around) = (
            Interval::new(-2.0, -0.5),
            Interval::new(0.5, 2.0),
            Interval::new(-0.1, 0.1),
        );
        // `s < 0` is true below: the flow leaving by it must go down, the other up.
        assert!(turned_both_ways(Cmp::Neg, down, up));
        assert!(turned_both_ways(Cmp::NonPos, around, around));
        // A tangent flow that the other cannot undo, and one that leaves the guard's side.
        assert!(!turned_both_ways(Cmp::Neg, around, down));
        assert!(!turned_both_ways(Cmp::NonPos, up, around));
        assert!(!turned_both_ways(Cmp::Neg, Interval::point(0.0), up));
        // `==` and `!=` have no sides.
        assert!(turned_both_ways(Cmp::Zero, up, up) && turned_both_ways(Cmp::NonZero, down, up));
    }

    #[test]
    fn widening_stays_finite_and_covers_the_box() {
        let w = widen(Interval::new(-f64::MAX, f64::MAX));
        assert_eq!((w.lo, w.hi), (-f64::MAX, f64::MAX));
        let w = widen(Interval::new(1.0, 2.0));
        assert!(w.lo < 1.0 && w.hi > 2.0 && w.hi - w.lo < 1.0 + 1e-8);
    }
}
