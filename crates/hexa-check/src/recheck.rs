//! The independent re-check of the checker's proofs.
//!
//! A proof that a predicate is empty is kept as a [`Claim`]: what it says (the predicate over
//! the compiled code, as [`Step`]s, or that a program cannot trap where a predicate holds), and
//! the boxes the search split the domain into and found empty, in its own coordinates. This
//! module checks a claim with nothing of the search but the op table: its own interval type
//! ([`Enc`], enclosing what the machine's `f64` computes, through `ops::Domain`), its own
//! evaluation of the programs (forking at every undecided branch, each path narrowing the
//! operands of the comparisons it passed), its own domain of every state slot from the model's
//! declarations, its own check that the boxes cover that domain, and the machine itself for
//! counterexamples. A box it cannot decide it splits further, within a budget.
//!
//! The verdict is `Confirmed`, `Unconfirmed` (this checker is weaker than the search on some box
//! within its budget: counted, no bug) or `Failed` (the boxes leave part of the domain uncovered,
//! or a point of the domain satisfies the predicate: a bug in hexa, never a finding).

use crate::space::{Step, Stop};
use hexa_core::ir::{Code, Compiled};
use hexa_core::ops::{self, Cmp, Domain, Form, Op, Operand, Relation, Slot};
use hexa_core::sema::model::*;
use hexa_syntax::ast::{Span, Type};

/// What kind of proof a claim is, for the counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// `dead-edge`: the guard cannot hold in the source's domain.
    DeadEdge,
    /// `shadowed-edge`: the guard cannot hold where no earlier guard does.
    ShadowedEdge,
    /// No `overlapping-edges`: two guards cannot hold together.
    NoOverlap,
    /// No `undefined-value`: a program cannot trap in its domain.
    Defined,
    /// `unreachable-behaviour`: no path of edges that can fire reaches it.
    Unreachable,
    /// No `instantaneous-cycle`: right after an edge, the next guard cannot hold.
    CycleTakesTime,
    /// A non-Zeno certificate's timer bound: the guard cannot hold while `dwell` is below it.
    DwellTimer,
    /// A clock bound's reset: the edge sets the variable to the constant, and no other edge of
    /// the cycle writes it.
    ClockReset,
    /// A clock bound's travel: the guard cannot hold while the variable is within the travel
    /// of the constant, on the side it moves to.
    ClockTravel,
    /// A clock bound's rate: a behaviour of the cycle moves the variable at a rate in the
    /// bounds, over the reals.
    ClockRate,
    /// A hysteresis bound's entry: right after the edge in, the guard of the edge out is false.
    HysteresisEntry,
    /// A hysteresis bound's gap: right after the edge in, a comparison of the guard out is at
    /// least the gap from its surface, over the reals.
    HysteresisGap,
    /// A hysteresis bound's rate: where the behaviour flows with the comparison within its gap
    /// of the surface, the flow moves its surface function at most at the rate.
    HysteresisRate,
    /// A hysteresis bound's needed comparison: the guard cannot hold while the comparison keeps
    /// its truth at entry.
    HysteresisNeeds,
    /// `band-holds`: near a band the flow moves its surface function at most at the rate.
    BandRate,
    /// No `chattering`: no point where a run could slide (Filippov) between two behaviours,
    /// leaving the first by one edge.
    NoSliding,
    /// A once-at-most bound's entry: right after the edge in, a comparison of the guard out
    /// does not have the other truth.
    OnceEntry,
    /// A once-at-most bound's way: where the behaviour flows with the comparison a hair from
    /// its surface, the flow moves its surface function only one way.
    OnceAway,
    /// A once-at-most bound's needed comparison: the guard cannot hold while the comparison
    /// keeps its truth at entry.
    OnceNeeds,
}

impl Kind {
    pub const ALL: [Kind; 19] = [
        Kind::DeadEdge,
        Kind::ShadowedEdge,
        Kind::NoOverlap,
        Kind::Defined,
        Kind::Unreachable,
        Kind::CycleTakesTime,
        Kind::DwellTimer,
        Kind::ClockReset,
        Kind::ClockTravel,
        Kind::ClockRate,
        Kind::HysteresisEntry,
        Kind::HysteresisGap,
        Kind::HysteresisRate,
        Kind::HysteresisNeeds,
        Kind::BandRate,
        Kind::NoSliding,
        Kind::OnceEntry,
        Kind::OnceAway,
        Kind::OnceNeeds,
    ];

    /// The stable name in counts and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::DeadEdge => "dead-edge",
            Kind::ShadowedEdge => "shadowed-edge",
            Kind::NoOverlap => "no-overlap",
            Kind::Defined => "no-undefined-value",
            Kind::Unreachable => "unreachable-behaviour",
            Kind::CycleTakesTime => "cycle-takes-time",
            Kind::DwellTimer => "dwell-timer",
            Kind::ClockReset => "clock-reset",
            Kind::ClockTravel => "clock-travel",
            Kind::ClockRate => "clock-rate",
            Kind::HysteresisEntry => "hysteresis-entry",
            Kind::HysteresisGap => "hysteresis-gap",
            Kind::HysteresisRate => "hysteresis-rate",
            Kind::HysteresisNeeds => "hysteresis-needs",
            Kind::BandRate => "band-rate",
            Kind::NoSliding => "no-sliding",
            Kind::OnceEntry => "once-entry",
            Kind::OnceAway => "once-away",
            Kind::OnceNeeds => "once-needs",
        }
    }
}

/// A program a `Defined` claim says cannot trap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Program {
    Flows(BehaviourId),
    Guards(BehaviourId),
    Resets(EdgeId),
}

/// What a claim says is empty.
#[derive(Debug, Clone, PartialEq)]
pub enum Question {
    /// No state of the domain satisfies the predicate.
    Empty(Vec<Step>),
    /// No state of the domain that satisfies the predicate makes the program trap.
    NoTrap(Vec<Step>, Program),
    /// No path from the initial behaviour reaches the behaviour over the edges not claimed (by
    /// the other claims) never to fire from their source.
    Unreached(BehaviourId),
    /// At every state of the domain that satisfies the predicate (and where the behaviour's
    /// flows do not trap), the quantity lies in `[lo, hi]`.
    Bounded(Vec<Step>, Quantity, [f64; 2]),
    /// The edge's resets set the variable to the constant at every state of the domain, and
    /// none of the other edges writes it.
    ResetsTo(EdgeId, VarId, f64, Vec<EdgeId>),
    /// The guard of the edge cannot hold at a state of the source's domain while its
    /// comparison at the op index has the truth given (or is not reached).
    Needs(BehaviourId, EdgeId, usize, bool),
    /// No state of the domain (with `dwell` 0) is a sliding point of the pair leaving its
    /// first behaviour by the edge; per box, why (`boxes` and `why` in one order).
    NoSliding(Slide),
}

/// A no-sliding certificate for one edge `e1` from `a` to `b`: per box of the cover, the case
/// of `sliding`'s argument that leaves it no sliding point, each about a neighbourhood of the
/// box (the box widened by a hair).
#[derive(Debug, Clone, PartialEq)]
pub struct Slide {
    pub a: BehaviourId,
    pub b: BehaviourId,
    pub e1: EdgeId,
    /// Every edge of the pair each way (their resets are the jumps).
    pub e12: Vec<EdgeId>,
    pub e21: Vec<EdgeId>,
    pub why: Vec<Why>,
}

/// Why a box holds no sliding point.
#[derive(Debug, Clone, PartialEq)]
pub enum Why {
    /// `a` does not flow near the box (its invariant or an edge of it cuts every state).
    Stops,
    /// The guard of `e1` is this everywhere near the box: it does not switch there.
    Constant(bool),
    /// Near the box the guards back cannot hold where a comparison of `e1`'s is near its
    /// surface (each comparison continuous along the flows, reading nothing the jumps write).
    Apart,
    /// `b` does not flow near the box after the jump by `e1`.
    StopsAfter,
    /// Each comparison of `e1`'s guard (by op index) cannot switch infinitely often.
    Still(Vec<(usize, Way)>),
    /// No edge back (in `e21`'s order) can switch infinitely often.
    NoReturn(Vec<Back>),
    /// No one share of the time in `a` holds a comparison of `e1`'s guard and one of a guard
    /// back on their surfaces (a sliding goes on for a time: an accumulation is Zeno).
    Unbalanced,
}

/// How a comparison keeps from switching infinitely often near a box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Way {
    /// Its surface function is not 0 there.
    Off,
    /// Both flows move its surface function up (or leave it), continuously.
    Up,
    /// Both move it down (or leave it), continuously.
    Down,
    /// The guard is that comparison alone there, continuous along the flows, and a flow does
    /// not turn it the way a sliding needs (true by the flow that leaves by it, false by the
    /// other).
    Alone,
}

/// Why an edge back cannot switch infinitely often near a box (after the jump by `e1`).
#[derive(Debug, Clone, PartialEq)]
pub enum Back {
    /// Its guard is this everywhere there.
    Constant(bool),
    /// A variable the pair's edges reset does not come back to the box after it.
    Away,
    /// Each comparison of its guard cannot switch (the flows of `b`, then `a` after it).
    Still(Vec<(usize, Way)>),
}

/// A real quantity of the flow that a [`Question::Bounded`] bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// The rate the behaviour's flows give the variable (its `der`; 0 without one).
    Der(BehaviourId, VarId),
    /// The rate at which the behaviour's flow moves the surface function of the comparison at
    /// the op index of the edge's guard.
    Rate(BehaviourId, EdgeId, usize),
}

/// A proof as data: what it says, and the boxes it rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    pub kind: Kind,
    /// Where the proof's finding or search is (for the message of a failure).
    pub span: Span,
    pub question: Question,
    /// The domain restricted, per state slot listed, to `[lo, hi]` (a timer bound's `dwell`,
    /// a clock's travel).
    pub within: Vec<(usize, [f64; 2])>,
    /// The claim is about the reals, not the machine's floats (a rate, a gap, a travel that a
    /// certificate states): the enclosure rounds outward, and a slot whose domain reaches the
    /// float range's end is unbounded.
    pub over_reals: bool,
    /// The groups of vec2 slots (each its x slot) the boxes give relative to the group's first
    /// point, which they put at the origin.
    pub shifted: Vec<Vec<usize>>,
    /// The boxes the search found the question empty on: per box, per state slot, `[lo, hi]`.
    pub boxes: Vec<Vec<[f64; 2]>>,
}

/// How the re-check of one claim went.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    Confirmed,
    /// This checker could not decide some part of the domain within its budget.
    Unconfirmed,
    /// The claim is wrong or its certificate does not show it: what is wrong.
    Failed(String),
}

/// The re-check of a report's claims.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recheck {
    /// Per kind that has claims: (kind, confirmed, unconfirmed).
    pub counts: Vec<(Kind, usize, usize)>,
    /// The claims that failed, with what is wrong.
    pub failures: Vec<(Claim, String)>,
}

impl Recheck {
    pub fn confirmed(&self) -> usize {
        self.counts.iter().map(|c| c.1).sum()
    }
    pub fn unconfirmed(&self) -> usize {
        self.counts.iter().map(|c| c.2).sum()
    }
}

/// Boxes the re-check may evaluate per box of a certificate (splitting those it cannot decide).
const BOXES_PER_LEAF: usize = 64;
/// Paths one evaluation may fork into before it gives up on the box.
const MAX_PATHS: usize = 256;
/// Ops the re-check of one claim may run, over all its boxes: beyond, it is not confirmed.
const MAX_OPS: usize = 2_000_000;
/// The same for a bound on a quantity of the flow, whose every path runs the flows and (for a
/// rate) the guard again in dual numbers.
const MAX_OPS_BOUNDED: usize = 30_000;

/// Re-checks every claim.
pub fn recheck(model: &Model, code: &Compiled, claims: &[Claim]) -> Recheck {
    recheck_until(model, code, claims, Stop::default())
}

/// [`recheck`] within the analysis's time budget: what `stop` cuts short is not confirmed.
pub fn recheck_until(model: &Model, code: &Compiled, claims: &[Claim], stop: Stop) -> Recheck {
    let mut out = Recheck::default();
    let mut verdicts = Vec::with_capacity(claims.len());
    for c in claims {
        if matches!(c.question, Question::Unreached(_)) {
            continue;
        }
        verdicts.push((c, check_until(model, code, c, stop)));
    }
    // Unreachability rests on the edge claims: those confirmed, and (to tell a wrong claim
    // from one this checker could not confirm) all of them.
    let never = |all: bool| -> Vec<(BehaviourId, EdgeId)> {
        verdicts
            .iter()
            .filter(|(_, v)| all || *v == Verdict::Confirmed)
            .filter_map(|(c, _)| never_fires(code, c))
            .collect()
    };
    let (confirmed, claimed) = (never(false), never(true));
    let mut rest = Vec::new();
    for c in claims {
        if let Question::Unreached(b) = c.question {
            let v = if !reaches(code, &confirmed, b) {
                Verdict::Confirmed
            } else if !reaches(code, &claimed, b) {
                Verdict::Unconfirmed
            } else {
                Verdict::Failed(format!(
                    "`{}` is reached over edges no claim rules out",
                    model.behaviours[b.index()].name
                ))
            };
            rest.push((c, v));
        }
    }
    verdicts.extend(rest);
    for (c, v) in verdicts {
        let i = match out.counts.iter().position(|k| k.0 == c.kind) {
            Some(i) => i,
            None => {
                out.counts.push((c.kind, 0, 0));
                out.counts.len() - 1
            }
        };
        match v {
            Verdict::Confirmed => out.counts[i].1 += 1,
            Verdict::Unconfirmed => out.counts[i].2 += 1,
            Verdict::Failed(why) => out.failures.push((c.clone(), why)),
        }
    }
    out.counts.sort();
    out
}

/// The edge a confirmed claim says never fires from its source: `[Inv(b), Guard(j, false)…,
/// Guard(e, true)]` with every `j` tried before `e` in `b`.
fn never_fires(code: &Compiled, c: &Claim) -> Option<(BehaviourId, EdgeId)> {
    let Question::Empty(pred) = &c.question else {
        return None;
    };
    if !c.within.is_empty() {
        return None;
    }
    let (Some(Step::Inv(b)), Some(Step::Guard(e, true))) = (pred.first(), pred.last()) else {
        return None;
    };
    let order = &code.behaviours[b.index()].edges;
    let at = order.iter().position(|x| x == e)?;
    let earlier = pred[1..pred.len() - 1].iter().all(|s| match s {
        Step::Guard(j, false) => order[..at].contains(j),
        _ => false,
    });
    earlier.then_some((*b, *e))
}

/// Whether a path from the initial behaviour reaches `target` over the edges not in `never`.
fn reaches(code: &Compiled, never: &[(BehaviourId, EdgeId)], target: BehaviourId) -> bool {
    let n = code.behaviours.len();
    let mut seen = vec![false; n];
    let start = code.initial().index();
    seen[start] = true;
    let mut stack = vec![start];
    while let Some(b) = stack.pop() {
        for &e in &code.behaviours[b].edges {
            if never.contains(&(BehaviourId(b as u32), e)) {
                continue;
            }
            let t = code.edges[e.index()].target.index();
            if !seen[t] {
                seen[t] = true;
                stack.push(t);
            }
        }
    }
    seen[target.index()]
}

// ---------------------------------------------------------------------------------------------
// The enclosure.

/// An enclosure of what the machine computes: every finite value in `[lo, hi]`, and, where
/// `bad`, maybe a value that is not finite. The basic operations are the machine's correctly
/// rounded ones, monotone in each operand, so their bounds are the machine's values at the
/// corners; the library functions are widened by a few units in the last place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Enc {
    pub lo: f64,
    pub hi: f64,
    pub bad: bool,
}

const TOP: Enc = Enc {
    lo: -f64::MAX,
    hi: f64::MAX,
    bad: true,
};

/// Units in the last place a library function (`exp`, `sin`, `powf`, …) may be off by.
const LIBM_ULPS: usize = 4;

thread_local! {
    /// Whether the enclosures are of the reals (`Claim::over_reals`): then each correctly
    /// rounded operation's bounds move out by one unit in the last place, so that they hold
    /// the exact result as well as the machine's, and a bound at the float range's end is no
    /// bound (the value may lie beyond it).
    static REAL: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn real() -> bool {
    REAL.with(|r| r.get())
}

/// The enclosures are of the reals while this lives.
struct OverReals(bool);

impl OverReals {
    fn set(on: bool) -> OverReals {
        OverReals(REAL.with(|r| r.replace(on)))
    }
}

impl Drop for OverReals {
    fn drop(&mut self) {
        REAL.with(|r| r.set(self.0));
    }
}

/// `a + b` and the sign of its rounding error (Knuth's two-sum: exact where nothing overflows).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a · b` and its rounding error (by a fused multiply-add, exact where nothing under- or
/// overflows; an underflow's error is taken as unknown).
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let e = a.mul_add(b, -p);
    if p != 0.0 && p.abs() < 1e-290 {
        return (p, f64::NAN);
    }
    (p, e)
}

/// `a / b` and the sign of its rounding error: `a − q·b` (exact by a fused multiply-add) over b.
fn quotient(a: f64, b: f64) -> (f64, f64) {
    let q = a / b;
    if q != 0.0 && q.abs() < 1e-290 || b.abs() < 1e-290 {
        return (q, f64::NAN);
    }
    let r = (-q).mul_add(b, a);
    (q, if b > 0.0 { r } else { -r })
}

/// `[lo, hi]` of finite values: over the reals, a bound at the float range's end may stand for
/// a value beyond it, which is no finite bound.
fn finite(lo: f64, hi: f64) -> Enc {
    Enc {
        lo,
        hi,
        bad: real() && (lo <= -f64::MAX || hi >= f64::MAX),
    }
}

fn down(mut x: f64, n: usize) -> f64 {
    for _ in 0..n {
        x = x.next_down();
    }
    x
}

fn up(mut x: f64, n: usize) -> f64 {
    for _ in 0..n {
        x = x.next_up();
    }
    x
}

impl Enc {
    pub fn point(x: f64) -> Enc {
        Enc::of(x, x)
    }

    /// `[lo, hi]`: a bound that is NaN makes it unknown, one that is infinite makes it `bad`
    /// (over the reals, one at the float range's end too).
    fn of(lo: f64, hi: f64) -> Enc {
        if lo.is_nan() || hi.is_nan() {
            return TOP;
        }
        let bad =
            !lo.is_finite() || !hi.is_finite() || (real() && (lo <= -f64::MAX || hi >= f64::MAX));
        Enc {
            lo: lo.clamp(-f64::MAX, f64::MAX),
            hi: hi.clamp(-f64::MAX, f64::MAX),
            bad,
        }
    }

    /// A library function's result, widened.
    fn libm(lo: f64, hi: f64) -> Enc {
        if lo.is_nan() || hi.is_nan() {
            return TOP;
        }
        Enc::of(down(lo, LIBM_ULPS), up(hi, LIBM_ULPS))
    }

    /// The hull of a correctly rounded operation's results at the corners, each with the sign
    /// of its rounding error (exact result minus rounded, from an error-free transformation):
    /// over the reals a bound moves out by a unit in the last place where the exact result lies
    /// beyond it, and stays where the operation was exact.
    fn exact(v: &[(f64, f64)]) -> Enc {
        if v.iter().any(|x| x.0.is_nan()) {
            return TOP;
        }
        let on = real();
        let lo = v
            .iter()
            .map(|&(x, e)| {
                if on && (e.is_nan() || e < 0.0) {
                    x.next_down()
                } else {
                    x
                }
            })
            .fold(f64::INFINITY, f64::min);
        let hi = v
            .iter()
            .map(|&(x, e)| {
                if on && (e.is_nan() || e > 0.0) {
                    x.next_up()
                } else {
                    x
                }
            })
            .fold(f64::NEG_INFINITY, f64::max);
        Enc::of(lo, hi)
    }

    fn hull(self, o: Enc) -> Enc {
        Enc {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
            bad: self.bad || o.bad,
        }
    }

    fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// The truth of a boolean slot: `Some` where every value says the same.
    fn truth(self) -> Option<bool> {
        if self.bad {
            None
        } else if self.lo == 0.0 && self.hi == 0.0 {
            Some(false)
        } else if !self.contains(0.0) {
            Some(true)
        } else {
            None
        }
    }

    fn boolean(t: Option<bool>) -> Enc {
        match t {
            Some(b) => Enc::point(ops::boolean(b)),
            None => Enc::of(0.0, 1.0),
        }
    }

    fn corners(self, o: Enc, f: impl Fn(f64, f64) -> f64) -> Enc {
        let v = [
            f(self.lo, o.lo),
            f(self.lo, o.hi),
            f(self.hi, o.lo),
            f(self.hi, o.hi),
        ];
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if v.iter().any(|x| x.is_nan()) {
            return TOP;
        }
        Enc::of(lo, hi)
    }

    fn mag(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// Whether `c + 2kπ` may lie in the enclosure for some integer k (with slack).
    fn meets_period(self, c: f64, period: f64) -> bool {
        let k = ((self.lo - c) / period).floor();
        let x = c + k * period;
        let slack = 1e-9 * (1.0 + self.mag());
        [x, x + period]
            .iter()
            .any(|&x| x >= self.lo - slack && x <= self.hi + slack)
    }

    /// `sin` over `[lo, hi]` shifted by `shift` (cos is sin shifted by π/2).
    fn sine(self, cos: bool) -> Enc {
        use std::f64::consts::{FRAC_PI_2, PI, TAU};
        if self.bad {
            return TOP;
        }
        if self.hi - self.lo >= TAU || self.mag() > 1e9 {
            return Enc::of(-1.0, 1.0);
        }
        let f = |x: f64| if cos { x.cos() } else { x.sin() };
        let (a, b) = (f(self.lo), f(self.hi));
        let (max_at, min_at) = if cos {
            (0.0, PI)
        } else {
            (FRAC_PI_2, -FRAC_PI_2)
        };
        let hi = if self.meets_period(max_at, TAU) {
            1.0
        } else {
            up(a.max(b), LIBM_ULPS)
        };
        let lo = if self.meets_period(min_at, TAU) {
            -1.0
        } else {
            down(a.min(b), LIBM_ULPS)
        };
        Enc::of(lo.max(-1.0), hi.min(1.0))
    }
}

impl Domain for Enc {
    fn konst(x: f64) -> Enc {
        Enc::point(x)
    }
    fn add(self, o: Enc) -> Enc {
        // A value that is not finite makes the result one that is not finite (∞ − ∞ and
        // ∞ · 0 are NaN): the finite results are of finite operands, within these bounds.
        let bad = self.bad || o.bad;
        Enc::exact(&[two_sum(self.lo, o.lo), two_sum(self.hi, o.hi)]).with_bad(bad)
    }
    fn sub(self, o: Enc) -> Enc {
        // A value that is not finite makes the result one that is not finite (∞ − ∞ and
        // ∞ · 0 are NaN): the finite results are of finite operands, within these bounds.
        let bad = self.bad || o.bad;
        Enc::exact(&[two_sum(self.lo, -o.hi), two_sum(self.hi, -o.lo)]).with_bad(bad)
    }
    fn mul(self, o: Enc) -> Enc {
        // A value that is not finite makes the result one that is not finite (∞ − ∞ and
        // ∞ · 0 are NaN): the finite results are of finite operands, within these bounds.
        let bad = self.bad || o.bad;
        Enc::exact(&[
            two_prod(self.lo, o.lo),
            two_prod(self.lo, o.hi),
            two_prod(self.hi, o.lo),
            two_prod(self.hi, o.hi),
        ])
        .with_bad(bad)
    }
    fn div(self, o: Enc) -> Enc {
        if self.bad || o.bad || o.contains(0.0) {
            return TOP;
        }
        Enc::exact(&[
            quotient(self.lo, o.lo),
            quotient(self.lo, o.hi),
            quotient(self.hi, o.lo),
            quotient(self.hi, o.hi),
        ])
    }
    fn pow(self, e: Enc) -> Enc {
        if self.bad || e.bad {
            return TOP;
        }
        if e.lo == 2.0 && e.hi == 2.0 {
            return self.sqr();
        }
        if self.lo > 0.0 {
            let r = self.corners(e, f64::powf);
            return Enc::libm(r.lo, r.hi).with_bad(r.bad);
        }
        TOP
    }
    fn neg(self) -> Enc {
        Enc {
            lo: -self.hi,
            hi: -self.lo,
            bad: self.bad,
        }
    }
    fn sqr(self) -> Enc {
        if self.bad {
            return TOP;
        }
        let a = self.abs();
        let r = Enc::exact(&[two_prod(a.lo, a.lo), two_prod(a.hi, a.hi)]);
        Enc {
            lo: r.lo.max(0.0),
            ..r
        }
    }
    fn abs(self) -> Enc {
        if self.bad {
            return TOP;
        }
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            self.neg()
        } else {
            Enc::of(0.0, self.hi.max(-self.lo))
        }
    }
    fn sqrt(self) -> Enc {
        if self.bad || self.lo < 0.0 {
            return TOP;
        }
        let root = |x: f64| {
            let r = x.sqrt();
            (r, (-r).mul_add(r, x))
        };
        let r = Enc::exact(&[root(self.lo), root(self.hi)]);
        Enc {
            lo: r.lo.max(0.0),
            ..r
        }
    }
    fn exp(self) -> Enc {
        if self.bad {
            return TOP;
        }
        let r = Enc::libm(self.lo.exp(), self.hi.exp());
        Enc {
            lo: r.lo.max(0.0),
            ..r
        }
    }
    fn ln(self) -> Enc {
        if self.bad || self.lo <= 0.0 {
            return TOP;
        }
        Enc::libm(self.lo.ln(), self.hi.ln())
    }
    fn sin(self) -> Enc {
        self.sine(false)
    }
    fn cos(self) -> Enc {
        self.sine(true)
    }
    fn tan(self) -> Enc {
        use std::f64::consts::{FRAC_PI_2, PI};
        if self.bad {
            return TOP;
        }
        // Finite at every double, so unbounded but never bad.
        let all = Enc::of(-f64::MAX, f64::MAX);
        if self.hi - self.lo >= PI || self.mag() > 1e9 || self.meets_period(FRAC_PI_2, PI) {
            return all;
        }
        Enc::libm(self.lo.tan(), self.hi.tan())
    }
    fn sign(self) -> Enc {
        if self.bad {
            return TOP;
        }
        // The machine's `sign` is monotone (0 at ±0).
        Enc::of(
            <f64 as Domain>::sign(self.lo),
            <f64 as Domain>::sign(self.hi),
        )
    }
    fn atan2(self, x: Enc) -> Enc {
        use std::f64::consts::PI;
        if self.bad || x.bad {
            return TOP;
        }
        let all = Enc::of(down(-PI, LIBM_ULPS), up(PI, LIBM_ULPS));
        // The origin, or the cut along the negative x axis (where ±0 for y gives ±π).
        if self.contains(0.0) && x.lo <= 0.0 {
            return all;
        }
        let r = self.corners(x, f64::atan2);
        Enc::libm(r.lo, r.hi)
    }
    fn min(self, o: Enc) -> Enc {
        if self.bad || o.bad {
            return TOP;
        }
        Enc::of(self.lo.min(o.lo), self.hi.min(o.hi))
    }
    fn max(self, o: Enc) -> Enc {
        if self.bad || o.bad {
            return TOP;
        }
        Enc::of(self.lo.max(o.lo), self.hi.max(o.hi))
    }
    fn clamp(self, lo: Enc, hi: Enc) -> Enc {
        if self.bad || lo.bad || hi.bad || lo.hi > hi.lo {
            return TOP;
        }
        Enc::of(lo.lo.max(self.lo.min(hi.lo)), lo.hi.max(self.hi.min(hi.hi)))
    }
    fn hypot(self, o: Enc) -> Enc {
        if self.bad || o.bad {
            return TOP;
        }
        let (a, b) = (self.abs(), o.abs());
        let r = Enc::libm(a.lo.hypot(b.lo), a.hi.hypot(b.hi));
        Enc {
            lo: r.lo.max(0.0),
            ..r
        }
    }
    fn maybe_nonfinite(self) -> bool {
        self.bad
    }
}

impl Enc {
    fn with_bad(self, bad: bool) -> Enc {
        Enc {
            bad: self.bad || bad,
            ..self
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The evaluation of programs on boxes, by paths.

/// One path through the programs: the frame on the states that take it, a value number per
/// slot (equal numbers: equal values, whatever program computed them), and what the
/// comparisons passed say of the values by number.
#[derive(Debug, Clone, PartialEq)]
struct Path {
    f: Vec<Enc>,
    vn: Vec<u32>,
    facts: Vec<(u32, Enc)>,
}

impl Path {
    /// A frame whose every slot holds its own value.
    fn new(f: Vec<Enc>, cx: &mut Cx) -> Path {
        // The numbers below the frame's length are the slots' own values.
        cx.base = cx.base.max(f.len() as u32);
        let vn = (0..f.len() as u32).collect();
        Path {
            f,
            vn,
            facts: Vec::new(),
        }
    }

    fn fact(&self, v: u32) -> Option<Enc> {
        self.facts.iter().rev().find(|x| x.0 == v).map(|x| x.1)
    }

    /// Learns that value `v` lies in `e` (met with what was known); false where nothing is
    /// left.
    fn learn(&mut self, v: u32, e: Enc) -> bool {
        let e = match self.fact(v) {
            Some(o) => Enc {
                lo: e.lo.max(o.lo),
                hi: e.hi.min(o.hi),
                bad: e.bad && o.bad,
            },
            None => e,
        };
        self.facts.push((v, e));
        e.lo <= e.hi
    }
}

impl std::ops::Deref for Path {
    type Target = [Enc];
    fn deref(&self) -> &[Enc] {
        &self.f
    }
}

impl std::ops::DerefMut for Path {
    fn deref_mut(&mut self) -> &mut [Enc] {
        &mut self.f
    }
}

/// What a value number above the frame's slots stands for: an op's result (its kind, its
/// immediates, the numbers of what it reads, and which slot of its result), or a comparison's
/// truth, in any form (its relation and the numbers of its operands).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Shape {
    Op(std::mem::Discriminant<Op>, [u64; 3], Vec<u32>, u8),
    Truth([u64; 3], Vec<u32>),
}

/// The state of one evaluation: forks and ops left, and the value numbers.
struct Cx {
    forks: usize,
    ops: usize,
    /// A comparison (by address) whose truth is taken as given (`Question::Needs`).
    force: Option<(*const Op, bool)>,
    /// The first number that is no slot's own value.
    base: u32,
    numbers: std::collections::HashMap<Shape, u32>,
}

impl Cx {
    fn new(ops: usize) -> Cx {
        Cx {
            forks: MAX_PATHS,
            ops,
            force: None,
            base: 0,
            numbers: Default::default(),
        }
    }

    fn number(&mut self, s: Shape) -> u32 {
        let n = self.base + self.numbers.len() as u32;
        *self.numbers.entry(s).or_insert(n)
    }
}

/// The immediates of an op that change its value (the rest are slots, sites and targets).
fn immediates(op: &Op) -> [u64; 3] {
    match *op {
        Op::Const(_, v) => [v.to_bits(), 0, 0],
        Op::RotateK(_, _, c, s) | Op::RotateKDot(_, _, _, c, s) => [c.to_bits(), s.to_bits(), 0],
        _ => match op.comparison().map(|c| (c.relation, c.b)) {
            Some((Relation::Order(cmp, tol), b)) => [cmp as u64, tol.to_bits(), imm_bits(b)],
            Some((Relation::Within(w), b)) => [u64::MAX, imm_bits(w), imm_bits(b)],
            None => [0; 3],
        },
    }
}

fn imm_bits(o: Operand) -> u64 {
    match o {
        Operand::Imm(x) => x.to_bits(),
        Operand::Slot(_) => 1,
    }
}

/// The numbers of the values an op reads.
fn read_numbers(op: &Op, p: &Path) -> Vec<u32> {
    let mut v = Vec::new();
    for (s, w) in op.reads().iter() {
        for k in s..s + w as u32 {
            v.push(p.vn[k as usize]);
        }
    }
    v
}

/// Why an evaluation gave up on a box.
#[derive(Debug, Clone, Copy, PartialEq)]
enum GaveUp {
    /// More paths than `MAX_PATHS`.
    Paths,
    /// An op this checker does not know.
    Op,
}

/// The paths through `ops` from `start` that end without a trap, and whether some state may
/// trap on the way.
fn run(ops: &[Op], start: Path, cx: &mut Cx) -> Result<(Vec<Path>, bool), GaveUp> {
    let mut done = Vec::new();
    let mut trapped = false;
    let mut work = vec![(0usize, start)];
    while let Some((mut pc, mut f)) = work.pop() {
        loop {
            let Some(op) = ops.get(pc) else {
                done.push(f);
                break;
            };
            if cx.ops == 0 {
                return Err(GaveUp::Paths);
            }
            cx.ops -= 1;
            if let Some((_, t)) = cx.force.filter(|x| std::ptr::eq(x.0, op)) {
                if let Some(c) = op.comparison() {
                    let v = Enc::point(ops::boolean(t));
                    let disc = std::mem::discriminant(op);
                    let n = cx.number(Shape::Op(disc, [u64::MAX; 3], Vec::new(), 0));
                    match c.form {
                        Form::Branch(to) if !t => pc = to as usize,
                        Form::Branch(_) => pc += 1,
                        Form::Value(d) => {
                            (f[d as usize], f.vn[d as usize]) = (v, n);
                            pc += 1;
                        }
                        Form::Deferred(d) => {
                            (f[d as usize], f.vn[d as usize]) = (v, n);
                            let disc = std::mem::discriminant(op);
                            f[d as usize + 1] = Enc::point(0.0);
                            f.vn[d as usize + 1] =
                                cx.number(Shape::Op(disc, [u64::MAX; 3], Vec::new(), 1));
                            pc += 1;
                        }
                    }
                    continue;
                }
            }
            match step(op, &mut f, cx)? {
                Next::Go => pc += 1,
                Next::To(t) => pc = t as usize,
                Next::Trap => {
                    trapped = true;
                    break;
                }
                Next::Fork {
                    on,
                    off,
                    to,
                    maybe_trap,
                } => {
                    trapped |= maybe_trap;
                    if cx.forks == 0 {
                        return Err(GaveUp::Paths);
                    }
                    cx.forks -= 1;
                    // `on` goes on at pc + 1 (or is a written truth); `off` jumps to `to`.
                    let off_pc = to.map_or(pc + 1, |t| t as usize);
                    if let Some(off) = off {
                        work.push((off_pc, off));
                    }
                    match on {
                        Some(on) => {
                            f = on;
                            pc += 1;
                        }
                        None => break,
                    }
                }
                Next::Split { trap, go } => {
                    trapped |= trap;
                    match go {
                        Some(g) => {
                            f = g;
                            pc += 1;
                        }
                        None => break,
                    }
                }
            }
        }
    }
    Ok((done, trapped))
}

enum Next {
    Go,
    To(u32),
    /// Every state of the path traps here.
    Trap,
    /// The path splits on a truth: the states where it holds (going on), those where it does
    /// not (going on at `to`, or the next op); `None` where no state does. `maybe_trap`: some
    /// state of the path traps instead.
    Fork {
        on: Option<Path>,
        off: Option<Path>,
        to: Option<u32>,
        maybe_trap: bool,
    },
    /// Some states may trap (`trap`); the others go on as `go`.
    Split {
        trap: bool,
        go: Option<Path>,
    },
}

/// The states of `x cmp bound` (bound ∈ `b`), narrowed: `x` where it holds, or where it does
/// not. Both are floats, so a strict order leaves a float's step between them.
fn narrow(cmp: Cmp, x: Enc, b: Enc, holds: bool) -> Option<Enc> {
    use Cmp::*;
    let (lo, hi) = match (cmp, holds) {
        // x < bound ≤ b.hi, or x ≤ bound ≤ b.hi.
        (Lt, true) | (Ge, false) => (x.lo, x.hi.min(b.hi.next_down())),
        (Le, true) | (Gt, false) => (x.lo, x.hi.min(b.hi)),
        // x > bound ≥ b.lo, or x ≥ bound ≥ b.lo.
        (Gt, true) | (Le, false) => (x.lo.max(b.lo.next_up()), x.hi),
        (Ge, true) | (Lt, false) => (x.lo.max(b.lo), x.hi),
        (Eq, true) | (Ne, false) => (x.lo.max(b.lo), x.hi.min(b.hi)),
        (Eq, false) | (Ne, true) => (x.lo, x.hi),
    };
    (lo <= hi).then_some(finite(lo, hi))
}

/// The truth of `x cmp bound` for every bound in `b`, where it is the same for all of `x`.
fn decide(cmp: Cmp, x: Enc, b: Enc) -> Option<bool> {
    use Cmp::*;
    match cmp {
        Lt if x.hi < b.lo => Some(true),
        Lt if x.lo >= b.hi => Some(false),
        Le if x.hi <= b.lo => Some(true),
        Le if x.lo > b.hi => Some(false),
        Gt if x.lo > b.hi => Some(true),
        Gt if x.hi <= b.lo => Some(false),
        Ge if x.lo >= b.hi => Some(true),
        Ge if x.hi < b.lo => Some(false),
        Eq | Ne => {
            let same = x.lo == x.hi && b.lo == b.hi && x.lo == b.lo;
            let apart = x.hi < b.lo || x.lo > b.hi;
            let eq = if same {
                Some(true)
            } else if apart {
                Some(false)
            } else {
                None
            };
            if cmp == Eq {
                eq
            } else {
                eq.map(|t| !t)
            }
        }
        _ => None,
    }
}

fn first_trap(a: Enc, b: Enc) -> Enc {
    match a.truth() {
        Some(true) => a,
        Some(false) => b,
        None => a.hull(b),
    }
}

fn choose(c: Option<bool>, a: Enc, b: Enc) -> Enc {
    match c {
        Some(true) => a,
        Some(false) => b,
        None => a.hull(b),
    }
}

fn step(op: &Op, f: &mut Path, cx: &mut Cx) -> Result<Next, GaveUp> {
    if let Some(c) = op.comparison() {
        return Ok(compare(op, &c, f, cx));
    }
    let reads = read_numbers(op, f);
    let next = eval(op, f)?;
    // The values written get their numbers; what is known of a number narrows its slot.
    if let Some((d, w)) = op.writes() {
        let disc = std::mem::discriminant(op);
        for k in 0..w {
            let slot = (d + k as u32) as usize;
            let v = match *op {
                Op::Copy(_, a) => f.vn[a as usize],
                _ => cx.number(Shape::Op(disc, immediates(op), reads.clone(), k)),
            };
            f.vn[slot] = v;
            if let Some(e) = f.fact(v) {
                let (lo, hi) = (f[slot].lo.max(e.lo), f[slot].hi.min(e.hi));
                if lo > hi {
                    return Ok(Next::Split {
                        trap: false,
                        go: None,
                    });
                }
                if !f[slot].bad || !e.bad {
                    f[slot] = finite(lo, hi);
                }
            }
        }
    }
    Ok(next)
}

/// What an op that is no comparison does to the path.
fn eval(op: &Op, f: &mut Path) -> Result<Next, GaveUp> {
    if op.arith(&mut f.f) {
        return Ok(Next::Go);
    }
    let g = |f: &Path, s: Slot| f[s as usize];
    match *op {
        Op::Const(d, v) => f[d as usize] = Enc::konst(v),
        Op::Copy(d, a) => f[d as usize] = g(f, a),
        Op::Not(d, a) => f[d as usize] = Enc::boolean(g(f, a).truth().map(|t| !t)),
        Op::And(d, a, b) => {
            let t = match (g(f, a).truth(), g(f, b).truth()) {
                (Some(false), _) | (_, Some(false)) => Some(false),
                (Some(true), Some(true)) => Some(true),
                _ => None,
            };
            f[d as usize] = Enc::boolean(t);
        }
        Op::Or(d, a, b) => {
            let t = match (g(f, a).truth(), g(f, b).truth()) {
                (Some(true), _) | (_, Some(true)) => Some(true),
                (Some(false), Some(false)) => Some(false),
                _ => None,
            };
            f[d as usize] = Enc::boolean(t);
        }
        Op::Select(d, c, a, b) | Op::Pick(d, c, a, b) => {
            f[d as usize] = choose(g(f, c).truth(), g(f, a), g(f, b));
        }
        Op::Select2(d, c, a, b) | Op::Pick2(d, c, a, b) => {
            let t = g(f, c).truth();
            for k in 0..2 {
                f[(d + k) as usize] = choose(t, g(f, a + k), g(f, b + k));
            }
        }
        Op::JumpIfFalse(c, to) | Op::JumpIfTrue(c, to) => {
            let jump_on = matches!(op, Op::JumpIfTrue(..));
            return Ok(match g(f, c).truth() {
                Some(t) if t == jump_on => Next::To(to),
                Some(_) => Next::Go,
                None => {
                    let (mut on, mut off) = (f.clone(), f.clone());
                    on[c as usize] = Enc::point(ops::boolean(!jump_on));
                    off[c as usize] = Enc::point(ops::boolean(jump_on));
                    Next::Fork {
                        on: Some(on),
                        off: Some(off),
                        to: Some(to),
                        maybe_trap: false,
                    }
                }
            });
        }
        Op::Jump(to) => return Ok(Next::To(to)),
        Op::CheckFinite(a, n, _) => {
            if (0..n as u32).any(|k| g(f, a + k).bad) {
                let mut go = f.clone();
                for k in 0..n as u32 {
                    let v = go[(a + k) as usize];
                    go[(a + k) as usize] = finite(v.lo, v.hi);
                }
                return Ok(Next::Split {
                    trap: true,
                    go: Some(go),
                });
            }
        }
        Op::CheckTrap(p, _) => {
            let v = g(f, p);
            return Ok(match v.truth() {
                Some(false) => Next::Go,
                Some(true) => Next::Trap,
                None => {
                    let mut go = f.clone();
                    go[p as usize] = Enc::point(0.0);
                    Next::Split {
                        trap: true,
                        go: Some(go),
                    }
                }
            });
        }
        Op::Lift(d, t) => {
            f[d as usize] = g(f, t);
            f[d as usize + 1] = Enc::point(0.0);
        }
        Op::AndT(d, a, b) | Op::OrT(d, a, b) => {
            let and = matches!(op, Op::AndT(..));
            let (at, ap, bt, bp) = (g(f, a), g(f, a + 1), g(f, b), g(f, b + 1));
            let t = match (at.truth(), bt.truth(), and) {
                (Some(false), _, true) | (_, Some(false), true) => Some(false),
                (Some(true), Some(true), true) => Some(true),
                (Some(true), _, false) | (_, Some(true), false) => Some(true),
                (Some(false), Some(false), false) => Some(false),
                _ => None,
            };
            // and: b's trap counts where a is true; or: where a is false.
            let later = choose(at.truth().map(|x| x == and), bp, Enc::point(0.0));
            f[d as usize] = Enc::boolean(t);
            f[d as usize + 1] = first_trap(ap, later);
        }
        Op::NotT(d, a) => {
            let (at, ap) = (g(f, a), g(f, a + 1));
            f[d as usize] = Enc::boolean(at.truth().map(|t| !t));
            f[d as usize + 1] = ap;
        }
        Op::SelectT(d, c, a, b) => {
            let (ct, cp) = (g(f, c).truth(), g(f, c + 1));
            let t = choose(ct, g(f, a), g(f, b));
            let p = choose(ct, g(f, a + 1), g(f, b + 1));
            f[d as usize] = t;
            f[d as usize + 1] = first_trap(cp, p);
        }
        Op::PickTrap(d, c, a, b) => {
            let (ct, cp) = (g(f, c).truth(), g(f, c + 1));
            f[d as usize] = first_trap(cp, choose(ct, g(f, a), g(f, b)));
        }
        Op::FirstTrap(d, a, b) => f[d as usize] = first_trap(g(f, a), g(f, b)),
        Op::AfterTrap(d, p, a) => {
            let (p, at, ap) = (g(f, p), g(f, a), g(f, a + 1));
            f[d as usize] = at;
            f[d as usize + 1] = first_trap(p, ap);
        }
        _ => return Err(GaveUp::Op),
    }
    Ok(Next::Go)
}

/// A comparison in any form (`Op::comparison`): decided, or the path forked on it with the
/// operands narrowed on each side.
fn compare(op: &Op, c: &ops::Comparison, f: &mut Path, cx: &mut Cx) -> Next {
    let x = f[c.a as usize];
    let y = c.b.value(|s| f[s as usize]);
    let reads = read_numbers(op, f);
    let tk = cx.number(Shape::Truth(immediates(op), reads.clone()));
    let (mut truth, bound, mut maybe_nonfinite) = match c.relation {
        Relation::Order(cmp, tol) => {
            // What the machine compares `x` with: `Cmp::bound`, monotone in `y`.
            let b = Enc::of(cmp.bound(y.lo, tol), cmp.bound(y.hi, tol));
            (
                decide(cmp, x, b),
                Some((cmp, b, tol)),
                x.bad || y.bad || b.bad,
            )
        }
        Relation::Within(w) => {
            let w = w.value(|s| f[s as usize]);
            let s = ops::within_surface(x, y, w);
            let t = if s.bad {
                None
            } else if s.hi < 0.0 {
                Some(true)
            } else if s.lo >= 0.0 {
                Some(false)
            } else {
                None
            };
            (t, None, x.bad || y.bad || w.bad)
        }
    };
    // The same comparison of the same values passed before on this path (with finite operands,
    // else the path would have trapped).
    if let Some(t) = f.fact(tk).and_then(|e| e.truth()) {
        truth = Some(t);
        maybe_nonfinite = false;
    }
    // The states on one side of the comparison, its operands narrowed.
    let side = |holds: bool| -> Option<Path> {
        let mut p = f.clone();
        if !p.learn(tk, Enc::point(ops::boolean(holds))) {
            return None;
        }
        if let Some((cmp, b, tol)) = bound {
            let nx = narrow(cmp, x, b, holds)?;
            p[c.a as usize] = nx;
            if !p.learn(p.vn[c.a as usize], nx) {
                return None;
            }
            if let (Operand::Slot(s), 0.0) = (c.b, tol) {
                let flipped = match cmp {
                    Cmp::Lt => Cmp::Gt,
                    Cmp::Le => Cmp::Ge,
                    Cmp::Gt => Cmp::Lt,
                    Cmp::Ge => Cmp::Le,
                    other => other,
                };
                let xb = Enc { bad: false, ..x };
                let ny = narrow(flipped, Enc { bad: false, ..y }, xb, holds)?;
                p[s as usize] = ny;
                if !p.learn(p.vn[s as usize], ny) {
                    return None;
                }
            }
        } else {
            for s in [Some(c.a), c.b.slot()].into_iter().flatten() {
                let v = p[s as usize];
                p[s as usize] = finite(v.lo, v.hi);
            }
        }
        Some(p)
    };
    match c.form {
        Form::Value(d) => {
            let write = |p: Option<Path>, t: bool| {
                p.map(|mut p| {
                    p[d as usize] = Enc::point(ops::boolean(t));
                    p.vn[d as usize] = tk;
                    p
                })
            };
            match (truth, maybe_nonfinite) {
                (Some(t), false) => {
                    f[d as usize] = Enc::point(ops::boolean(t));
                    f.vn[d as usize] = tk;
                    Next::Go
                }
                _ => Next::Fork {
                    on: write(side(true), true),
                    off: write(side(false), false),
                    to: None,
                    maybe_trap: maybe_nonfinite,
                },
            }
        }
        Form::Branch(to) => match (truth, maybe_nonfinite) {
            (Some(true), false) => Next::Go,
            (Some(false), false) => Next::To(to),
            _ => Next::Fork {
                on: side(true),
                off: side(false),
                to: Some(to),
                maybe_trap: maybe_nonfinite,
            },
        },
        Form::Deferred(d) => {
            let trap = if maybe_nonfinite {
                Enc::of(0.0, ops::trap_code(c.site))
            } else {
                Enc::point(0.0)
            };
            // Where an operand may not be finite, the truth is of no state that goes on.
            f[d as usize] = Enc::boolean(if maybe_nonfinite { None } else { truth });
            f[d as usize + 1] = trap;
            f.vn[d as usize] = tk;
            let disc = std::mem::discriminant(op);
            f.vn[d as usize + 1] = cx.number(Shape::Op(disc, immediates(op), reads, 1));
            Next::Go
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Predicates on boxes and at points.

/// How a question stands on a box.
#[derive(Debug, Clone, PartialEq)]
enum Tri {
    /// No state of the box is a counterexample.
    Empty,
    Unknown,
    /// The certificate states something of the box that is false on all of it.
    Wrong(String),
}

fn eval_steps(
    code: &Compiled,
    pred: &[Step],
    paths: Vec<Path>,
    budget: &mut Cx,
) -> Result<Vec<Path>, GaveUp> {
    let mut paths = paths;
    for st in pred {
        let mut next = Vec::new();
        for p in paths {
            next.extend(eval_step(code, *st, p, budget)?);
        }
        paths = next;
        if paths.is_empty() {
            break;
        }
    }
    Ok(paths)
}

fn keep(paths: Vec<Path>, slot: Slot, want: bool) -> Vec<Path> {
    paths
        .into_iter()
        .filter(|p| p[slot as usize].truth() != Some(!want))
        .collect()
}

fn eval_step(code: &Compiled, st: Step, p: Path, budget: &mut Cx) -> Result<Vec<Path>, GaveUp> {
    Ok(match st {
        Step::Inv(b) => {
            let cb = &code.behaviours[b.index()];
            keep(run(cb.invariant.ops(), p, budget)?.0, cb.holds, true)
        }
        Step::Guard(e, want) => {
            let ce = &code.edges[e.index()];
            keep(run(ce.guard.ops(), p, budget)?.0, ce.guard_out, want)
        }
        Step::Flows(b) => {
            let mut paths = vec![p];
            for &e in &code.behaviours[b.index()].edges {
                let mut next = Vec::new();
                for p in paths {
                    next.extend(eval_step(code, Step::Guard(e, false), p, budget)?);
                }
                paths = next;
            }
            paths
        }
        Step::Jump(e) => {
            let ce = &code.edges[e.index()];
            let mut out = Vec::new();
            for mut p in run(ce.resets.ops(), p, budget)?.0 {
                let d = code.layout.dwell as usize;
                p[d] = Enc::point(0.0);
                p.vn[d] = budget.number(Shape::Op(
                    std::mem::discriminant(&Op::Const(0, 0.0)),
                    [0; 3],
                    Vec::new(),
                    0,
                ));
                out.extend(run(code.entry_capture.ops(), p, budget)?.0);
            }
            out
        }
        Step::Near(e, pc, lo, hi) => {
            let ce = &code.edges[e.index()];
            let ops = ce.guard.ops();
            // The surface at `pc` on each path that reaches it, then the rest of the guard.
            let (before, _) = run(&ops[..pc], p, budget)?;
            let c = ops
                .get(pc)
                .and_then(|op| op.comparison())
                .ok_or(GaveUp::Op)?;
            let mut out = Vec::new();
            for p in before {
                // Every finite value of `s` lies within its bounds (over the reals, a bound at
                // the float range's end stands for the values beyond it): one that is not
                // finite is no state near the surface either.
                let s = c.surface(|s| p[s as usize]).s;
                if s.hi < lo || s.lo > hi {
                    continue;
                }
                out.extend(near_operand(&c, p, lo, hi));
            }
            out
        }
    })
}

/// The path with the compared operand narrowed to where the surface function can lie in
/// `[lo, hi]` (`x − bound` or `bound − x` there, the subtraction's rounding allowed for), and
/// the fact learnt of its value number, so that later programs computing the same value see
/// it; `None` where no value is left. A band's comparison is left as it is.
fn near_operand(c: &ops::Comparison, mut p: Path, lo: f64, hi: f64) -> Option<Path> {
    let Relation::Order(cmp, tol) = c.relation else {
        return Some(p);
    };
    let (x, y) = (p[c.a as usize], c.b.value(|s| p[s as usize]));
    if x.bad || y.bad || !lo.is_finite() || !hi.is_finite() {
        return Some(p);
    }
    let b = Enc::of(cmp.bound(y.lo, tol), cmp.bound(y.hi, tol));
    if b.bad {
        return Some(p);
    }
    // A rounded difference in [lo, hi] is a real one within an ulp of the larger end more.
    let d = lo.abs().max(hi.abs()) * f64::EPSILON + f64::MIN_POSITIVE;
    let (s_lo, s_hi) = (lo - d, hi + d);
    let (xl, xh) = match cmp {
        Cmp::Gt | Cmp::Ge => (b.lo - s_hi, b.hi - s_lo),
        _ => (b.lo + s_lo, b.hi + s_hi),
    };
    let (xl, xh) = (down(xl, 2).max(x.lo), up(xh, 2).min(x.hi));
    if xl > xh {
        return None;
    }
    let nx = finite(xl, xh);
    p[c.a as usize] = nx;
    let v = p.vn[c.a as usize];
    p.learn(v, nx).then_some(p)
}

fn program(code: &Compiled, p: Program) -> &Code {
    match p {
        Program::Flows(b) => &code.behaviours[b.index()].flows,
        Program::Guards(b) => &code.behaviours[b.index()].guards,
        Program::Resets(e) => &code.edges[e.index()].resets,
    }
}

/// What one claim's evaluations share: the model and code, how inputs move, which slots are
/// booleans, and whether the claim is over the reals.
struct On<'a> {
    model: &'a Model,
    code: &'a Compiled,
    motion: Vec<Motion>,
    boolean: Vec<bool>,
    real: bool,
}

impl On<'_> {
    /// The frame of a box: over the reals a slot whose side is at the float range's end is
    /// unbounded.
    fn frame(&self, bx: &[Enc], budget: &mut Cx) -> Path {
        let code = self.code;
        let mut frame = vec![TOP; code.frame_len];
        for &(s, v) in &code.consts {
            frame[s as usize] = Enc::point(v);
        }
        frame[..bx.len()].copy_from_slice(bx);
        if self.real {
            for (s, v) in frame[..bx.len()].iter_mut().enumerate() {
                if !self.boolean[s] && (v.lo <= -f64::MAX || v.hi >= f64::MAX) {
                    v.bad = true;
                }
            }
        }
        Path::new(frame, budget)
    }

    /// The question on a box: `Empty` when no state of it is a counterexample.
    fn on_box(&self, q: &Question, i: usize, bx: &[Enc], ops: &mut usize) -> Tri {
        let _real = OverReals::set(self.real);
        let code = self.code;
        let mut budget = Cx::new(*ops);
        if let Question::NoSliding(s) = q {
            let r = match s.why.get(i) {
                Some(why) => self.slide_box(s, why, bx, &mut budget),
                None => Ok(Err("a box of it has no reason".into())),
            };
            *ops = budget.ops;
            return match r {
                Ok(Ok(true)) => Tri::Empty,
                Ok(Err(why)) => Tri::Wrong(why),
                _ => Tri::Unknown,
            };
        }
        let frame = self.frame(bx, &mut budget);
        let r = match q {
            Question::Empty(pred) => {
                eval_steps(code, pred, vec![frame], &mut budget).map(|p| p.is_empty())
            }
            Question::NoTrap(pred, prog) => eval_steps(code, pred, vec![frame], &mut budget)
                .and_then(|paths| {
                    let ops = program(code, *prog).ops();
                    for p in paths {
                        if run(ops, p, &mut budget)?.1 {
                            return Ok(false);
                        }
                    }
                    Ok(true)
                }),
            Question::Bounded(pred, quantity, bounds) => {
                eval_steps(code, pred, vec![frame], &mut budget).and_then(|paths| {
                    for p in paths {
                        let m = &self.motion;
                        if !quantity_on(
                            self.model,
                            code,
                            m,
                            *quantity,
                            *bounds,
                            p,
                            &mut budget,
                            false,
                        )? {
                            return Ok(false);
                        }
                    }
                    Ok(true)
                })
            }
            Question::ResetsTo(e, var, k, _) => {
                let slot = code.layout.var[var.index()] as usize;
                run(code.edges[e.index()].resets.ops(), frame, &mut budget).map(|(paths, _)| {
                    paths
                        .iter()
                        .all(|p| !p[slot].bad && p[slot].lo == *k && p[slot].hi == *k)
                })
            }
            Question::Needs(b, e, pc, truth) => {
                let ce = &code.edges[e.index()];
                budget.force = ce.guard.ops().get(*pc).map(|op| (op as *const Op, *truth));
                eval_steps(code, &[Step::Inv(*b)], vec![frame], &mut budget).and_then(|paths| {
                    for p in paths {
                        let after = run(ce.guard.ops(), p, &mut budget)?.0;
                        if !keep(after, ce.guard_out, true).is_empty() {
                            return Ok(false);
                        }
                    }
                    Ok(true)
                })
            }
            Question::Unreached(_) | Question::NoSliding(_) => Ok(false),
        };
        *ops = budget.ops;
        match r {
            Ok(true) => Tri::Empty,
            _ => Tri::Unknown,
        }
    }

    /// Whether the machine makes the state `x` a counterexample (for a bound over the reals:
    /// the state satisfies the predicate, and the quantity's enclosure there lies outside).
    fn at_point(&self, q: &Question, x: &[f64]) -> bool {
        let code = self.code;
        let mut f = code.frame();
        f[..x.len()].copy_from_slice(x);
        let (pred, prog) = match q {
            Question::Empty(p) => (p, None),
            Question::NoTrap(p, g) => (p, Some(*g)),
            Question::Bounded(pred, quantity, bounds) => {
                if point_steps(code, pred, &mut f) != Some(true) {
                    return false;
                }
                let _real = OverReals::set(self.real);
                let mut budget = Cx::new(MAX_OPS);
                let bx: Vec<Enc> = x.iter().map(|&v| Enc::point(v)).collect();
                let frame = self.frame(&bx, &mut budget);
                let Ok(paths) = eval_steps(code, pred, vec![frame], &mut budget) else {
                    return false;
                };
                return paths.into_iter().any(|p| {
                    let m = &self.motion;
                    quantity_on(
                        self.model,
                        code,
                        m,
                        *quantity,
                        *bounds,
                        p,
                        &mut budget,
                        true,
                    )
                    .unwrap_or(false)
                });
            }
            Question::ResetsTo(e, var, k, _) => {
                let slot = code.layout.var[var.index()] as usize;
                return code.edges[e.index()].resets.run(&mut f).is_ok() && f[slot] != *k;
            }
            // A point is no sliding point, nor does it show a reason false.
            Question::Needs(..) | Question::Unreached(_) | Question::NoSliding(_) => return false,
        };
        if point_steps(code, pred, &mut f) != Some(true) {
            return false;
        }
        match prog {
            None => true,
            Some(g) => program(code, g).run(&mut f).is_err(),
        }
    }
}

fn point_steps(code: &Compiled, pred: &[Step], f: &mut [f64]) -> Option<bool> {
    let guard = |e: EdgeId, f: &mut [f64]| -> Option<bool> {
        let ce = &code.edges[e.index()];
        ce.guard.run(f).ok()?;
        Some(ops::truth(f[ce.guard_out as usize]))
    };
    for st in pred {
        let ok = match *st {
            Step::Inv(b) => {
                let cb = &code.behaviours[b.index()];
                cb.invariant.run(f).ok()?;
                ops::truth(f[cb.holds as usize])
            }
            Step::Guard(e, want) => guard(e, f)? == want,
            Step::Flows(b) => {
                let mut none = true;
                for &e in &code.behaviours[b.index()].edges {
                    if guard(e, f)? {
                        none = false;
                        break;
                    }
                }
                none
            }
            Step::Jump(e) => {
                code.edges[e.index()].resets.run(f).ok()?;
                f[code.layout.dwell as usize] = 0.0;
                code.entry_capture.run(f).ok()?;
                true
            }
            Step::Near(e, pc, lo, hi) => {
                let ops = code.edges[e.index()].guard.ops();
                hexa_core::ir::vm::run(&ops[..pc], f).ok()?;
                let c = ops.get(pc)?.comparison()?;
                let s = c.surface(|s| f[s as usize]).s;
                s >= lo && s <= hi
            }
        };
        if !ok {
            return Some(false);
        }
    }
    Some(true)
}

// ---------------------------------------------------------------------------------------------
// Rates along the flow: dual numbers of enclosures.

/// A value and its derivative along the flow, each an enclosure, and whether the value may
/// jump there (an operation's discontinuity: `sign` at 0, the cut of `atan2`, a pole, a
/// divisor that may be 0, a choice that may go either way), where a derivative bounds nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dx {
    v: Enc,
    d: Enc,
    jump: bool,
}

const DX_TOP: Dx = Dx {
    v: TOP,
    d: TOP,
    jump: true,
};

impl Dx {
    fn of(v: Enc, d: Enc, jump: bool) -> Dx {
        Dx {
            v,
            d,
            jump: jump || v.bad || d.bad,
        }
    }
    fn hull(self, o: Dx) -> Dx {
        Dx::of(self.v.hull(o.v), self.d.hull(o.d), true)
    }
}

impl Domain for Dx {
    fn konst(x: f64) -> Dx {
        Dx::of(Enc::point(x), Enc::point(0.0), false)
    }
    fn add(self, o: Dx) -> Dx {
        Dx::of(self.v.add(o.v), self.d.add(o.d), self.jump || o.jump)
    }
    fn sub(self, o: Dx) -> Dx {
        Dx::of(self.v.sub(o.v), self.d.sub(o.d), self.jump || o.jump)
    }
    fn mul(self, o: Dx) -> Dx {
        let d = self.d.mul(o.v).add(self.v.mul(o.d));
        Dx::of(self.v.mul(o.v), d, self.jump || o.jump)
    }
    fn div(self, o: Dx) -> Dx {
        if o.v.bad || o.v.contains(0.0) {
            return DX_TOP;
        }
        let q = self.v.div(o.v);
        let d = self.d.sub(q.mul(o.d)).div(o.v);
        Dx::of(q, d, self.jump || o.jump)
    }
    fn pow(self, e: Dx) -> Dx {
        // A constant exponent: e·x^(e−1)·x'; x² as a square.
        if e.jump || e.d != Enc::point(0.0) || e.v.lo != e.v.hi {
            return DX_TOP;
        }
        let c = e.v.lo;
        if c == 2.0 {
            return self.sqr();
        }
        let d = Enc::point(c)
            .mul(self.v.pow(Enc::point(c - 1.0)))
            .mul(self.d);
        Dx::of(self.v.pow(e.v), d, self.jump)
    }
    fn neg(self) -> Dx {
        Dx::of(self.v.neg(), self.d.neg(), self.jump)
    }
    fn sqr(self) -> Dx {
        let d = Enc::point(2.0).mul(self.v).mul(self.d);
        Dx::of(self.v.sqr(), d, self.jump)
    }
    fn abs(self) -> Dx {
        // Continuous, its rate between ±x' where x may be 0.
        let d = if self.v.lo >= 0.0 {
            self.d
        } else if self.v.hi <= 0.0 {
            self.d.neg()
        } else {
            self.d.hull(self.d.neg())
        };
        Dx::of(self.v.abs(), d, self.jump)
    }
    fn sqrt(self) -> Dx {
        let v = self.v.sqrt();
        if v.bad || v.lo <= 0.0 {
            return Dx::of(v, TOP, true);
        }
        let d = self.d.div(Enc::point(2.0).mul(v));
        Dx::of(v, d, self.jump)
    }
    fn exp(self) -> Dx {
        let v = self.v.exp();
        Dx::of(v, v.mul(self.d), self.jump)
    }
    fn ln(self) -> Dx {
        let v = self.v.ln();
        if v.bad {
            return DX_TOP;
        }
        Dx::of(v, self.d.div(self.v), self.jump)
    }
    fn sin(self) -> Dx {
        Dx::of(self.v.sin(), self.v.cos().mul(self.d), self.jump)
    }
    fn cos(self) -> Dx {
        Dx::of(self.v.cos(), self.v.sin().neg().mul(self.d), self.jump)
    }
    fn tan(self) -> Dx {
        let v = self.v.tan();
        if v.lo <= -f64::MAX || v.hi >= f64::MAX {
            return DX_TOP;
        }
        let d = Enc::point(1.0).add(v.sqr()).mul(self.d);
        Dx::of(v, d, self.jump)
    }
    fn sign(self) -> Dx {
        Dx::of(
            self.v.sign(),
            Enc::point(0.0),
            self.jump || self.v.contains(0.0),
        )
    }
    fn atan2(self, x: Dx) -> Dx {
        let cut = self.v.contains(0.0) && x.v.lo <= 0.0;
        let r2 = x.v.sqr().add(self.v.sqr());
        if cut || r2.bad || r2.lo <= 0.0 {
            return DX_TOP;
        }
        let d = x.v.mul(self.d).sub(self.v.mul(x.d)).div(r2);
        Dx::of(self.v.atan2(x.v), d, self.jump || x.jump)
    }
    fn min(self, o: Dx) -> Dx {
        if self.v.hi <= o.v.lo {
            return Dx::of(self.v.min(o.v), self.d, self.jump || o.jump);
        }
        if o.v.hi <= self.v.lo {
            return Dx::of(self.v.min(o.v), o.d, self.jump || o.jump);
        }
        Dx::of(self.v.min(o.v), self.d.hull(o.d), self.jump || o.jump)
    }
    fn max(self, o: Dx) -> Dx {
        self.neg().min(o.neg()).neg()
    }
    fn clamp(self, lo: Dx, hi: Dx) -> Dx {
        if lo.v.bad || hi.v.bad || lo.v.hi > hi.v.lo {
            return DX_TOP;
        }
        let r = self.max(lo).min(hi);
        Dx::of(self.v.clamp(lo.v, hi.v), r.d, r.jump)
    }
    fn hypot(self, o: Dx) -> Dx {
        let v = self.v.hypot(o.v);
        if v.bad || v.lo <= 0.0 {
            return Dx::of(v, TOP, true);
        }
        let d = self.v.mul(self.d).add(o.v.mul(o.d)).div(v);
        Dx::of(v, d, self.jump || o.jump)
    }
    fn maybe_nonfinite(self) -> bool {
        self.v.bad
    }
}

/// How each input moves along a behaviour's flow, from the port table's declarations.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    Held,
    /// The integral of the output (by index) the automaton sends.
    Output(usize),
    Unknown,
}

fn motions(model: &Model) -> Vec<Motion> {
    use hexa_core::ports::Rate;
    model
        .inputs
        .iter()
        .map(|x| match model.ports.rate(x.port) {
            Rate::Zero => Motion::Held,
            Rate::Output(of) => model
                .output_for(of)
                .map_or(Motion::Held, |o| Motion::Output(o.index())),
            Rate::Unknown => Motion::Unknown,
        })
        .collect()
}

/// The direction the state moves in `b` on a path where `b`'s flows have run: the variables
/// at their `der`s, `t` and `dwell` at 1, each input as its port declares (an unknown rate:
/// every real), the rest held.
fn direction(
    model: &Model,
    code: &Compiled,
    motion: &[Motion],
    b: BehaviourId,
    p: &Path,
) -> Vec<Enc> {
    let l = &code.layout;
    let cb = &code.behaviours[b.index()];
    let mut dir = vec![Enc::point(0.0); l.state_len as usize];
    for (vi, d) in cb.ders.iter().enumerate() {
        if let Some(d) = d {
            for k in 0..d.width as usize {
                dir[l.var[vi] as usize + k] = p[d.slot as usize + k];
            }
        }
    }
    for (i, x) in model.inputs.iter().enumerate() {
        let w = if x.ty == Type::Vec2 { 2 } else { 1 };
        let at = l.input[i] as usize;
        for k in 0..w {
            dir[at + k] = match motion[i] {
                Motion::Held => Enc::point(0.0),
                Motion::Output(o) => p[cb.outputs[o].slot as usize + k],
                Motion::Unknown => TOP,
            };
        }
    }
    dir[l.time as usize] = Enc::point(1.0);
    dir[l.dwell as usize] = Enc::point(1.0);
    dir
}

/// The surface function of the comparison at `pc` of `ops` with its rate along `dir`, from the
/// state slots of `p`. The ops before it run in order whatever their jumps (the code jumps only
/// forward), and a slot written twice holds the hull of its values, which may jump: on each path
/// a slot read holds its last write before the read, which this holds.
fn rate_on(
    code: &Compiled,
    ops: &[Op],
    pc: usize,
    p: &Path,
    dir: &[Enc],
    jumps: &[bool],
) -> Option<Dx> {
    let n = dir.len();
    let mut fx = vec![DX_TOP; code.frame_len];
    for s in 0..n {
        fx[s] = Dx::of(p[s], dir[s], jumps.get(s).copied().unwrap_or(false));
    }
    for &(s, v) in &code.consts {
        fx[s as usize] = Dx::konst(v);
    }
    let mut written = vec![false; code.frame_len];
    for op in ops.get(..pc)? {
        let Some((d, w)) = op.writes() else { continue };
        let (d, w) = (d as usize, w as usize);
        let old: Vec<Dx> = fx[d..d + w].to_vec();
        if !op.arith(&mut fx) {
            let pick = |c: Dx, a: Dx, b: Dx| match c.v.truth() {
                Some(true) => a,
                Some(false) => b,
                None => a.hull(b),
            };
            match *op {
                Op::Const(_, v) => fx[d] = Dx::konst(v),
                Op::Copy(_, a) => fx[d] = fx[a as usize],
                Op::Select(_, c, a, b) | Op::Pick(_, c, a, b) => {
                    fx[d] = pick(fx[c as usize], fx[a as usize], fx[b as usize]);
                }
                Op::Select2(_, c, a, b) | Op::Pick2(_, c, a, b) => {
                    for k in 0..2 {
                        fx[d + k] = pick(fx[c as usize], fx[a as usize + k], fx[b as usize + k]);
                    }
                }
                _ => fx[d..d + w].fill(DX_TOP),
            }
        }
        for k in 0..w {
            if written[d + k] {
                fx[d + k] = fx[d + k].hull(old[k]);
            }
            written[d + k] = true;
        }
    }
    let c = ops.get(pc)?.comparison()?;
    Some(c.surface(|s| fx[s as usize]).s)
}

/// Whether the quantity on the path (after the predicate; the behaviour's flows not yet run)
/// lies in `[lo, hi]` on every path the flows take (`Some(false)`: not shown), or, with
/// `outside`, whether it lies outside on some path, sure (a counterexample).
#[allow(clippy::too_many_arguments)]
fn quantity_on(
    model: &Model,
    code: &Compiled,
    motion: &[Motion],
    q: Quantity,
    [lo, hi]: [f64; 2],
    p: Path,
    budget: &mut Cx,
    outside: bool,
) -> Result<bool, GaveUp> {
    let b = match q {
        Quantity::Der(b, _) | Quantity::Rate(b, ..) => b,
    };
    let flows = run(code.behaviours[b.index()].flows.ops(), p, budget)?.0;
    for p in flows {
        let (v, jump) = match q {
            Quantity::Der(_, var) => match code.behaviours[b.index()].ders[var.index()] {
                Some(d) => (p[d.slot as usize], false),
                None => (Enc::point(0.0), false),
            },
            Quantity::Rate(_, e, pc) => {
                // The dual run costs the guard's ops and a frame.
                let cost = code.edges[e.index()].guard.ops().len() + code.frame_len;
                budget.ops = budget.ops.checked_sub(cost).ok_or(GaveUp::Paths)?;
                let dir = direction(model, code, motion, b, &p);
                match rate_on(code, code.edges[e.index()].guard.ops(), pc, &p, &dir, &[]) {
                    Some(r) => (r.d, r.jump),
                    None => (TOP, true),
                }
            }
        };
        let unbounded = v.bad || jump || v.lo <= -f64::MAX || v.hi >= f64::MAX;
        if outside {
            if !unbounded && (v.hi < lo || v.lo > hi) {
                return Ok(true);
            }
        } else if unbounded || v.lo < lo || v.hi > hi {
            return Ok(false);
        }
    }
    Ok(!outside)
}

// ---------------------------------------------------------------------------------------------
// The no-sliding certificate.

/// Whether `within` restricts `dwell` to 0 (a sliding point's: each stay shrinks to nothing).
fn sl_dwell_zero(code: &Compiled, within: &[(usize, [f64; 2])]) -> bool {
    within == [(code.layout.dwell as usize, [0.0, 0.0])]
}

/// The relative width of the neighbourhood a box stands for (any positive width is sound: a
/// sliding point's neighbours come closer than any).
const HAIR: f64 = 1e-12;

/// `v` widened by at least [`HAIR`] relative, outward.
fn widen(v: Enc) -> Enc {
    let lo = (v.lo - HAIR * (1.0 + v.lo.abs()))
        .next_down()
        .max(-f64::MAX);
    let hi = (v.hi + HAIR * (1.0 + v.hi.abs())).next_up().min(f64::MAX);
    Enc::of(lo, hi).with_bad(v.bad)
}

/// The slots the pair's jumps write (`dwell`, the entry values, the variables the edges reset),
/// and those the edges reset.
fn jump_slots(model: &Model, code: &Compiled, s: &Slide) -> (Vec<bool>, Vec<bool>) {
    let l = &code.layout;
    let n = l.state_len as usize;
    let width = |ty: Type| if ty == Type::Vec2 { 2 } else { 1 };
    let (mut written, mut reset) = (vec![false; n], vec![false; n]);
    written[l.dwell as usize] = true;
    for (i, e) in model.entries.iter().enumerate() {
        for k in 0..width(e.expr.ty) {
            written[l.entry[i] as usize + k] = true;
        }
    }
    for e in s.e12.iter().chain(&s.e21) {
        for r in &model.edges[e.index()].resets {
            for k in 0..width(model.vars[r.var.index()].ty) {
                let at = l.var[r.var.index()] as usize + k;
                written[at] = true;
                reset[at] = true;
            }
        }
    }
    (written, reset)
}

impl On<'_> {
    /// The states near those of `p` (its state slots widened), as a fresh path.
    fn near(&self, p: &Path, budget: &mut Cx) -> Path {
        let n = self.code.layout.state_len as usize;
        let bx: Vec<Enc> = (0..n)
            .map(|s| if self.boolean[s] { p[s] } else { widen(p[s]) })
            .collect();
        self.frame(&bx, budget)
    }

    /// The paths of `paths` after the jump by `e`, each widened to the states near it.
    fn jump_near(&self, e: EdgeId, paths: &[Path], budget: &mut Cx) -> Result<Vec<Path>, GaveUp> {
        let mut out = Vec::new();
        for p in paths {
            for q in eval_steps(self.code, &[Step::Jump(e)], vec![p.clone()], budget)? {
                out.push(self.near(&q, budget));
            }
        }
        Ok(out)
    }

    /// Per path of `b`'s flows from each of `paths`: the path and the direction it moves in.
    fn flows(
        &self,
        b: BehaviourId,
        paths: &[Path],
        budget: &mut Cx,
    ) -> Result<Vec<(Path, Vec<Enc>)>, GaveUp> {
        let mut out = Vec::new();
        for p in paths {
            for q in run(
                self.code.behaviours[b.index()].flows.ops(),
                p.clone(),
                budget,
            )?
            .0
            {
                let dir = direction(self.model, self.code, &self.motion, b, &q);
                out.push((q, dir));
            }
        }
        Ok(out)
    }

    /// Whether no state of `paths` satisfies `pred`.
    fn none(&self, pred: &[Step], paths: &[Path], budget: &mut Cx) -> Result<bool, GaveUp> {
        for p in paths {
            if !eval_steps(self.code, pred, vec![p.clone()], budget)?.is_empty() {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Whether, on every path of `at`, the guard of `e` is the comparison at op `pc` itself:
    /// true wherever it holds and false wherever it does not, whatever the others are.
    fn is_alone(&self, e: EdgeId, pc: usize, at: &[Path], budget: &mut Cx) -> Result<bool, GaveUp> {
        let ce = &self.code.edges[e.index()];
        let ops = ce.guard.ops();
        let Some(op) = ops.get(pc).filter(|op| op.comparison().is_some()) else {
            return Ok(false);
        };
        let before = budget.force;
        let mut alone = true;
        for t in [true, false] {
            budget.force = Some((op as *const Op, t));
            for p in at {
                let r = run(ops, p.clone(), budget);
                let done = match r {
                    Ok((done, _)) => done,
                    Err(g) => {
                        budget.force = before;
                        return Err(g);
                    }
                };
                alone &= keep(done, ce.guard_out, !t).is_empty();
            }
        }
        budget.force = before;
        Ok(alone)
    }

    /// Whether, near the states of `here`, no guard back can hold where a comparison of the
    /// guard of `s.e1` is near its surface. A run that slides at x switches A → B where a
    /// comparison of that guard (one of finitely many, continuous: it reads nothing the jumps
    /// write and passes through no operation's jump) crosses its surface, and B → A at states
    /// that come to x (to the state after the jump, where a guard back reads what the jumps
    /// write), where that comparison's surface function comes as near 0 as one likes.
    fn apart(
        &self,
        s: &Slide,
        here: &[Path],
        jumps: &[bool],
        budget: &mut Cx,
    ) -> Result<bool, GaveUp> {
        /// How near its surface a comparison is taken to be (any positive width is sound).
        const NEAR: f64 = 1e-9;
        let g1 = &self.code.edges[s.e1.index()].guard;
        let reads_jumps =
            |c: &Code| (reads(self.code, &[c]).iter().zip(jumps)).any(|(r, j)| *r && *j);
        if reads_jumps(g1) {
            return Ok(false);
        }
        let n = self.code.layout.state_len as usize;
        let still = vec![Enc::point(0.0); n];
        for (pc, op) in g1.ops().iter().enumerate() {
            if op.comparison().is_none() {
                continue;
            }
            for p in here {
                budget.ops = (budget.ops)
                    .checked_sub(g1.ops().len() + self.code.frame_len)
                    .ok_or(GaveUp::Paths)?;
                match rate_on(self.code, g1.ops(), pc, p, &still, jumps) {
                    Some(r) if !r.jump => {}
                    _ => return Ok(false),
                }
            }
            let near = Step::Near(s.e1, pc, -NEAR, NEAR);
            for &e2 in &s.e21 {
                let back = Step::Guard(e2, true);
                let shown = if !reads_jumps(&self.code.edges[e2.index()].guard) {
                    self.none(&[near, back], here, budget)?
                } else {
                    self.none(&[near, Step::Jump(s.e1)], here, budget)? || {
                        let after = self.jump_near(s.e1, here, budget)?;
                        self.none(&[near, back], &after, budget)?
                    }
                };
                if !shown {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    /// Whether no comparison of the guard of `e` switches infinitely often near the states of
    /// `at` while the run flows along `one` (the behaviour the guard leaves, on paths within
    /// `at`'s) and `other` (the behaviour after the jump): each is off its surface, or both
    /// flows move its surface function one way, continuously (nothing the jumps write, no
    /// operation's jump), as `ways` states (a comparison it does not name: off its surface).
    /// `Err`: a way stated that is false on every state there.
    #[allow(clippy::too_many_arguments)]
    fn still(
        &self,
        e: EdgeId,
        ways: &[(usize, Way)],
        at: &[Path],
        one: &[(Path, Vec<Enc>)],
        other: &[(Path, Vec<Enc>)],
        jumps: &[bool],
        budget: &mut Cx,
    ) -> Result<Result<bool, String>, GaveUp> {
        let ops = self.code.edges[e.index()].guard.ops();
        let label = self.model.edge_label(e);
        for (pc, op) in ops.iter().enumerate() {
            if op.comparison().is_none() {
                continue;
            }
            let way = ways.iter().find(|w| w.0 == pc).map_or(Way::Off, |w| w.1);
            let Some((rates, ones)) = self.rates_both(ops, pc, at, one, other, jumps, budget)?
            else {
                return Ok(Ok(false));
            };
            let (by_one, by_other) = rates.split_at(ones);
            let ok = match way {
                Way::Off => rates
                    .iter()
                    .all(|r| !r.v.bad && (r.v.lo > 0.0 || r.v.hi < 0.0)),
                Way::Up | Way::Down => {
                    let up = way == Way::Up;
                    let sure = |r: &Dx| !r.jump && !r.d.bad;
                    // A rate sure to be the other way on every state: the stated way is false.
                    if rates
                        .iter()
                        .any(|r| sure(r) && if up { r.d.hi < 0.0 } else { r.d.lo > 0.0 })
                    {
                        return Ok(Err(format!(
                            "a flow moves the surface function of the comparison at op {pc} of `{label}` {} where it says {}",
                            if up { "down" } else { "up" },
                            if up { "up" } else { "down" }
                        )));
                    }
                    rates
                        .iter()
                        .all(|r| sure(r) && if up { r.d.lo >= 0.0 } else { r.d.hi <= 0.0 })
                }
                Way::Alone => {
                    // Continuous along both flows, the guard that comparison alone, and a
                    // flow that never turns it the way a sliding needs: `s < 0` (or `≤`)
                    // turned true by the flow that leaves by it (s down) and false by the
                    // other (s up).
                    let sure = |r: &Dx| !r.jump && !r.d.bad;
                    let test = op.comparison().map(|c| c.surface(|_| Enc::point(0.0)).test);
                    let sides = matches!(test, Some(ops::Test::Neg | ops::Test::NonPos));
                    sides
                        && rates.iter().all(sure)
                        && (by_one.iter().all(|r| r.d.lo >= 0.0)
                            || by_other.iter().all(|r| r.d.hi <= 0.0))
                        && self.is_alone(e, pc, at, budget)?
                }
            };
            if !ok {
                return Ok(Ok(false));
            }
        }
        Ok(Ok(true))
    }

    /// The rates of the surface function of the comparison at `pc` of `ops`: first along each
    /// of `one`'s directions from its own path, then along each of `other`'s from each path of
    /// `at`, with how many the first are. `None` where one is not defined.
    #[allow(clippy::too_many_arguments)]
    fn rates_both(
        &self,
        ops: &[Op],
        pc: usize,
        at: &[Path],
        one: &[(Path, Vec<Enc>)],
        other: &[(Path, Vec<Enc>)],
        jumps: &[bool],
        budget: &mut Cx,
    ) -> Result<Option<(Vec<Dx>, usize)>, GaveUp> {
        let cost = ops.len() + self.code.frame_len;
        let mut rate = |p: &Path, dir: &[Enc]| -> Result<Option<Dx>, GaveUp> {
            budget.ops = budget.ops.checked_sub(cost).ok_or(GaveUp::Paths)?;
            Ok(rate_on(self.code, ops, pc, p, dir, jumps))
        };
        let mut rates = Vec::new();
        for (p, dir) in one {
            rates.push(rate(p, dir)?);
        }
        for p in at {
            for (_, dir) in other {
                rates.push(rate(p, dir)?);
            }
        }
        Ok(rates
            .into_iter()
            .collect::<Option<Vec<Dx>>>()
            .map(|r| (r, one.len())))
    }

    /// The bins of the shares α of the time in `a` (64 of [0, 1]) at which some comparison of
    /// `e`'s guard that may be on its surface on the paths `at` is held there: 0 in α·d_a +
    /// (1 − α)·d_b, its surface function's rates along `by_a` (each path with its direction)
    /// and along `by_b`'s directions from `at`, or, with `a_from_at` false, the other way
    /// round. `None` where one may jump or reads what the jumps write.
    #[allow(clippy::too_many_arguments)]
    fn shares(
        &self,
        e: EdgeId,
        at: &[Path],
        own: &[(Path, Vec<Enc>)],
        from_at: &[(Path, Vec<Enc>)],
        own_is_a: bool,
        jumps: &[bool],
        budget: &mut Cx,
    ) -> Result<Option<u64>, GaveUp> {
        let ops = self.code.edges[e.index()].guard.ops();
        let mut bins = 0u64;
        for (pc, op) in ops.iter().enumerate() {
            if op.comparison().is_none() {
                continue;
            }
            let Some((rates, owns)) = self.rates_both(ops, pc, at, own, from_at, jumps, budget)?
            else {
                return Ok(None);
            };
            let (by_own, by_other) = rates.split_at(owns);
            if rates
                .iter()
                .all(|r| !r.v.bad && (r.v.lo > 0.0 || r.v.hi < 0.0))
            {
                continue;
            }
            if rates.iter().any(|r| r.jump || r.d.bad) {
                return Ok(None);
            }
            let hull = |rs: &[Dx]| rs.iter().map(|r| r.d).reduce(Enc::hull);
            let (Some(d_own), Some(d_other)) = (hull(by_own), hull(by_other)) else {
                continue;
            };
            let (da, db) = if own_is_a {
                (d_own, d_other)
            } else {
                (d_other, d_own)
            };
            for k in 0..64u32 {
                let share = Enc::of(f64::from(k) / 64.0, f64::from(k + 1) / 64.0);
                let moved = share.mul(da).add(Enc::point(1.0).sub(share).mul(db));
                if moved.bad || moved.contains(0.0) {
                    bins |= 1 << k;
                }
            }
        }
        Ok(Some(bins))
    }

    /// Whether the reason `why` shows the box holds no sliding point of `s` (`Err`: it states
    /// something false there).
    fn slide_box(
        &self,
        s: &Slide,
        why: &Why,
        bx: &[Enc],
        budget: &mut Cx,
    ) -> Result<Result<bool, String>, GaveUp> {
        let n = self.code.layout.state_len as usize;
        let wide: Vec<Enc> = (0..n)
            .map(|k| if self.boolean[k] { bx[k] } else { widen(bx[k]) })
            .collect();
        let here = vec![self.frame(&wide, budget)];
        let (jumps, reset) = jump_slots(self.model, self.code, s);
        let ok = |b: bool| Ok(Ok(b));
        match why {
            Why::Stops => ok(self.none(&[Step::Inv(s.a), Step::Flows(s.a)], &here, budget)?),
            Why::Constant(t) => ok(self.none(&[Step::Guard(s.e1, !t)], &here, budget)?),
            Why::Apart => ok(self.apart(s, &here, &jumps, budget)?),
            Why::StopsAfter => {
                let after = self.jump_near(s.e1, &here, budget)?;
                ok(self.none(&[Step::Inv(s.b), Step::Flows(s.b)], &after, budget)?)
            }
            Why::Still(ways) => {
                let after = self.jump_near(s.e1, &here, budget)?;
                let fa = self.flows(s.a, &here, budget)?;
                let fb = self.flows(s.b, &after, budget)?;
                self.still(s.e1, ways, &here, &fa, &fb, &jumps, budget)
            }
            Why::Unbalanced => {
                let after = self.jump_near(s.e1, &here, budget)?;
                let fa = self.flows(s.a, &here, budget)?;
                let fb = self.flows(s.b, &after, budget)?;
                let Some(by1) = self.shares(s.e1, &here, &fa, &fb, true, &jumps, budget)? else {
                    return ok(false);
                };
                let mut by2 = 0u64;
                for &e2 in &s.e21 {
                    let back = self.jump_near(e2, &after, budget)?;
                    let fa3 = self.flows(s.a, &back, budget)?;
                    let Some(bins) = self.shares(e2, &after, &fb, &fa3, false, &jumps, budget)?
                    else {
                        return ok(false);
                    };
                    by2 |= bins;
                }
                ok(by1 & by2 == 0)
            }
            Why::NoReturn(backs) => {
                if backs.len() != s.e21.len() {
                    return Ok(Err("it does not say why of every edge back".into()));
                }
                let after = self.jump_near(s.e1, &here, budget)?;
                for (&e2, back) in s.e21.iter().zip(backs) {
                    let shown = match back {
                        Back::Constant(t) => self.none(&[Step::Guard(e2, !t)], &after, budget)?,
                        Back::Away => {
                            let mut away = true;
                            for p in &after {
                                let jumped = eval_steps(
                                    self.code,
                                    &[Step::Jump(e2)],
                                    vec![p.clone()],
                                    budget,
                                )?;
                                away &= jumped.iter().all(|q| {
                                    (0..n).any(|k| {
                                        reset[k]
                                            && !q[k].bad
                                            && (q[k].hi < wide[k].lo || q[k].lo > wide[k].hi)
                                    })
                                });
                            }
                            away
                        }
                        Back::Still(ways) => {
                            let fb = self.flows(s.b, &after, budget)?;
                            let back = self.jump_near(e2, &after, budget)?;
                            let fa = self.flows(s.a, &back, budget)?;
                            match self.still(e2, ways, &after, &fb, &fa, &jumps, budget)? {
                                Ok(b) => b,
                                Err(w) => return Ok(Err(w)),
                            }
                        }
                    };
                    if !shown {
                        return ok(false);
                    }
                }
                ok(true)
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The domain, the shifted coordinates and the cover.

/// Per state slot: its domain (declared range, a port's domain, else every finite number; `t`
/// and `dwell` every time from 0; entry values what their expressions take) and whether it is
/// a boolean.
fn domain(model: &Model, code: &Compiled) -> (Vec<Enc>, Vec<bool>) {
    let l = &code.layout;
    let n = l.state_len as usize;
    let all = [-f64::MAX, f64::MAX];
    let mut d = vec![Enc::point(0.0); n];
    let mut boolean = vec![false; n];
    let mut set = |s: u32, ty: Type, range: Option<Range>, port: Option<[f64; 2]>| {
        let parts: Vec<[f64; 2]> = match (range, ty) {
            (Some(Range::Real { lo, hi }), _) => vec![[lo, hi]],
            (Some(Range::Vec2 { x, y }), _) => vec![x, y],
            (None, Type::Bool) => vec![[0.0, 1.0]],
            (None, Type::Vec2) => vec![port.unwrap_or(all); 2],
            (None, Type::Real) => vec![port.unwrap_or(all)],
        };
        for (k, [lo, hi]) in parts.into_iter().enumerate() {
            d[s as usize + k] = Enc::of(lo.min(hi), hi.max(lo));
            boolean[s as usize + k] = ty == Type::Bool;
        }
    };
    for (i, inp) in model.inputs.iter().enumerate() {
        set(
            l.input[i],
            inp.ty,
            inp.range,
            model.ports.decl(inp.port).domain,
        );
    }
    for (i, v) in model.vars.iter().enumerate() {
        set(l.var[i], v.ty, v.range, None);
    }
    d[l.time as usize] = Enc::of(0.0, f64::MAX);
    d[l.dwell as usize] = Enc::of(0.0, f64::MAX);
    // Entry values: what the capture computes over the rest, finite (a run stops otherwise).
    let mut frame = vec![TOP; code.frame_len];
    frame[..n].copy_from_slice(&d);
    let mut budget = Cx::new(MAX_OPS);
    let frame = Path::new(frame, &mut budget);
    let paths = run(code.entry_capture.ops(), frame, &mut budget).map(|r| r.0);
    for (i, e) in model.entries.iter().enumerate() {
        let s = l.entry[i] as usize;
        let w = if e.expr.ty == Type::Vec2 { 2 } else { 1 };
        for k in 0..w {
            let v = match &paths {
                Ok(ps) if !ps.is_empty() => {
                    ps.iter().map(|p| p[s + k]).reduce(Enc::hull).unwrap_or(TOP)
                }
                _ => TOP,
            };
            d[s + k] = Enc::of(v.lo, v.hi);
            boolean[s + k] = e.expr.ty == Type::Bool;
        }
    }
    (d, boolean)
}

/// The programs a question runs.
fn programs<'c>(code: &'c Compiled, q: &Question) -> Vec<&'c Code> {
    let mut v = Vec::new();
    let (pred, prog) = match q {
        Question::Empty(p) => (p, None),
        Question::NoTrap(p, g) => (p, Some(*g)),
        Question::Bounded(p, quantity, _) => {
            match *quantity {
                Quantity::Der(b, _) => v.push(&code.behaviours[b.index()].flows),
                Quantity::Rate(b, e, _) => {
                    v.push(&code.behaviours[b.index()].flows);
                    v.push(&code.edges[e.index()].guard);
                }
            }
            (p, None)
        }
        Question::ResetsTo(e, ..) => return vec![&code.edges[e.index()].resets],
        Question::Needs(b, e, ..) => {
            return vec![
                &code.behaviours[b.index()].invariant,
                &code.edges[e.index()].guard,
            ]
        }
        Question::Unreached(_) => return Vec::new(),
        Question::NoSliding(sl) => {
            for b in [sl.a, sl.b] {
                let cb = &code.behaviours[b.index()];
                v.extend([&cb.invariant, &cb.flows]);
                v.extend(cb.edges.iter().map(|e| &code.edges[e.index()].guard));
            }
            v.extend((sl.e12.iter().chain(&sl.e21)).map(|e| &code.edges[e.index()].resets));
            v.push(&code.entry_capture);
            return v;
        }
    };
    for st in pred {
        match *st {
            Step::Inv(b) => v.push(&code.behaviours[b.index()].invariant),
            Step::Guard(e, _) | Step::Near(e, ..) => v.push(&code.edges[e.index()].guard),
            Step::Flows(b) => {
                for &e in &code.behaviours[b.index()].edges {
                    v.push(&code.edges[e.index()].guard);
                }
            }
            Step::Jump(e) => {
                v.push(&code.edges[e.index()].resets);
                v.push(&code.entry_capture);
            }
        }
    }
    v.extend(prog.map(|g| program(code, g)));
    v
}

/// The state slots the programs read.
fn reads(code: &Compiled, progs: &[&Code]) -> Vec<bool> {
    let n = code.layout.state_len as usize;
    let mut r = vec![false; n];
    for op in progs.iter().flat_map(|c| c.ops()) {
        for (s, w) in op.reads().iter() {
            for k in s..s + w as u32 {
                if let Some(m) = r.get_mut(k as usize) {
                    *m = true;
                }
            }
        }
    }
    r
}

/// Whether the programs read the group's points only by their differences (`a − b` of two of
/// its points, a norm of one, or a component of one), and write none of them.
fn differences_only(progs: &[&Code], g: &[usize]) -> bool {
    let of = |s: u32| {
        g.iter()
            .position(|&m| s as usize == m || s as usize == m + 1)
    };
    let point = |s: u32| g.contains(&(s as usize));
    let touches = |(s, w): (u32, u8)| (s..s + w as u32).any(|k| of(k).is_some());
    progs.iter().flat_map(|c| c.ops()).all(|op| {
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
}

/// The domain in the shifted coordinates: each group's first point at the origin and the others
/// over the machine's differences from it.
fn shifted_domain(d: &[Enc], groups: &[Vec<usize>]) -> Vec<Enc> {
    let mut out = d.to_vec();
    for g in groups {
        let a = g[0];
        for k in 0..2 {
            for &m in &g[1..] {
                out[m + k] = d[m + k].sub(d[a + k]);
            }
            out[a + k] = Enc::point(0.0);
        }
    }
    out
}

/// A state of the domain with the shifted point `y`'s differences, where one is found.
fn unshift(y: &[f64], d: &[Enc], groups: &[Vec<usize>]) -> Option<Vec<f64>> {
    let mut x = y.to_vec();
    for g in groups {
        let a = g[0];
        for k in 0..2 {
            let (mut lo, mut hi) = (d[a + k].lo, d[a + k].hi);
            for &m in &g[1..] {
                lo = lo.max(d[m + k].lo - y[m + k]);
                hi = hi.min(d[m + k].hi - y[m + k]);
            }
            if lo.partial_cmp(&hi).is_none_or(|o| o.is_gt()) {
                return None;
            }
            let at = 0.0f64.clamp(lo, hi);
            x[a + k] = at;
            for &m in &g[1..] {
                x[m + k] = at + y[m + k];
                // The machine's difference must be the shifted coordinate.
                if x[m + k] - at != y[m + k] {
                    return None;
                }
            }
        }
    }
    (0..d.len()).all(|s| d[s].contains(x[s])).then_some(x)
}

/// Whether boxes cover a domain.
#[derive(Debug, Clone, PartialEq)]
enum Cover {
    Covered,
    /// A box of the domain no box meets.
    Gap(Vec<Enc>),
    /// Too many pieces to tell.
    TooMany,
}

/// Pieces of the domain `cover` may look at.
const MAX_PIECES: usize = 200_000;

/// Whether the boxes cover `dom` in the slots of `read`: the domain is cut, piece by piece,
/// along sides of the boxes that lie strictly inside the piece (preferring a side no box meeting
/// the piece straddles, as the splits of a bisection are), until each piece lies in one box or
/// meets none.
fn cover(dom: &[Enc], boolean: &[bool], read: &[bool], boxes: &[Vec<[f64; 2]>]) -> Cover {
    let dims: Vec<usize> = (0..dom.len()).filter(|&s| read[s]).collect();
    let all: Vec<usize> = (0..boxes.len()).collect();
    let mut work = vec![(dom.to_vec(), all)];
    let mut pieces = 0usize;
    while let Some((d, near)) = work.pop() {
        pieces += 1;
        if pieces > MAX_PIECES {
            return Cover::TooMany;
        }
        // The boxes that meet `d` in more than a face (in a slot where `d` is a point: that
        // hold the point).
        let meets = |b: &[[f64; 2]]| {
            dims.iter().all(|&s| {
                let [lo, hi] = b[s];
                if d[s].lo == d[s].hi || (boolean[s] && lo == hi) {
                    lo <= d[s].lo.max(lo) && d[s].contains(lo.max(d[s].lo)) && hi >= d[s].lo
                } else {
                    lo.max(d[s].lo) < hi.min(d[s].hi)
                }
            })
        };
        let near: Vec<usize> = near.into_iter().filter(|&i| meets(&boxes[i])).collect();
        if near.is_empty() {
            return Cover::Gap(d);
        }
        let holds = |b: &[[f64; 2]]| {
            dims.iter()
                .all(|&s| b[s][0] <= d[s].lo && d[s].hi <= b[s][1])
        };
        if near.iter().any(|&i| holds(&boxes[i])) {
            continue;
        }
        // A boolean slot of `d` that some box splits: its two values.
        if let Some(&s) = dims.iter().find(|&&s| {
            boolean[s]
                && d[s].lo < d[s].hi
                && near.iter().any(|&i| boxes[i][s][0] == boxes[i][s][1])
        }) {
            for v in [0.0, 1.0] {
                let mut p = d.clone();
                p[s] = Enc::point(v);
                work.push((p, near.clone()));
            }
            continue;
        }
        let cut = straddle_free(&d, &dims, boolean, boxes, &near).or_else(|| {
            // Any side strictly inside `d`.
            let b = &boxes[near[0]];
            dims.iter().find_map(|&s| {
                let [lo, hi] = b[s];
                if boolean[s] || d[s].lo == d[s].hi {
                    None
                } else if lo > d[s].lo {
                    Some((s, lo))
                } else if hi < d[s].hi {
                    Some((s, hi))
                } else {
                    None
                }
            })
        });
        let Some((s, c)) = cut else {
            // Every box that meets `d` holds it in every slot but those it cannot cut.
            return Cover::TooMany;
        };
        let (mut l, mut r) = (d.clone(), d.clone());
        l[s].hi = c;
        r[s].lo = c;
        work.push((l, near.clone()));
        work.push((r, near));
    }
    Cover::Covered
}

/// A cut of `d` at a side of a box, strictly inside `d`, that no box of `near` straddles.
fn straddle_free(
    d: &[Enc],
    dims: &[usize],
    boolean: &[bool],
    boxes: &[Vec<[f64; 2]>],
    near: &[usize],
) -> Option<(usize, f64)> {
    for &s in dims {
        if boolean[s] || d[s].lo == d[s].hi {
            continue;
        }
        let mut iv: Vec<(f64, f64)> = near
            .iter()
            .map(|&i| (boxes[i][s][0], boxes[i][s][1]))
            .collect();
        iv.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut end = f64::NEG_INFINITY;
        for (lo, hi) in iv {
            if lo >= end && end > d[s].lo && end < d[s].hi {
                return Some((s, end));
            }
            end = end.max(hi);
        }
    }
    None
}

/// `x` on a signed logarithmic scale, for splitting unbounded slots.
fn scale(x: f64) -> f64 {
    x.signum() * x.abs().ln_1p()
}

fn unscale(u: f64) -> f64 {
    u.signum() * u.abs().exp_m1()
}

/// Splits a box along its widest read slot (on the logarithmic scale); `None` when it is too
/// narrow to split.
fn split(bx: &[Enc], read: &[bool], boolean: &[bool]) -> Option<(Vec<Enc>, Vec<Enc>)> {
    let mut best: Option<(usize, f64)> = None;
    for s in (0..bx.len()).filter(|&s| read[s]) {
        let b = bx[s];
        let w = if boolean[s] {
            if b.lo < b.hi {
                1.0
            } else {
                0.0
            }
        } else if b.hi - b.lo <= 1e-12 * (1.0 + b.mag()) {
            0.0
        } else {
            scale(b.hi) - scale(b.lo)
        };
        if w > 0.0 && best.is_none_or(|(_, bw)| w > bw) {
            best = Some((s, w));
        }
    }
    let (s, _) = best?;
    let (mut l, mut r) = (bx.to_vec(), bx.to_vec());
    if boolean[s] {
        l[s] = Enc::point(0.0);
        r[s] = Enc::point(1.0);
    } else {
        let b = bx[s];
        let mut m = unscale(0.5 * (scale(b.lo) + scale(b.hi)));
        if !(m > b.lo && m < b.hi) {
            m = 0.5 * b.lo + 0.5 * b.hi;
        }
        l[s].hi = m;
        r[s].lo = m;
    }
    Some((l, r))
}

fn mid(bx: &[Enc], boolean: &[bool]) -> Vec<f64> {
    bx.iter()
        .zip(boolean)
        .map(|(b, &is)| {
            if is {
                b.hi.round()
            } else {
                0.5 * b.lo + 0.5 * b.hi
            }
        })
        .collect()
}

/// Re-checks one claim.
pub fn check(model: &Model, code: &Compiled, c: &Claim) -> Verdict {
    check_until(model, code, c, Stop::default())
}

/// The first of `states` (each a frame's state part, as a run reaches it) that lies in the
/// claim's domain (the declared ranges, its restriction of a slot) and that the machine makes a
/// counterexample to it: a run's states held against a proof. A state outside the domain
/// says nothing of the claim, and a no-sliding or needed-comparison claim has no
/// counterexample at a single state.
pub fn first_counterexample(
    model: &Model,
    code: &Compiled,
    c: &Claim,
    states: &[Vec<f64>],
) -> Option<usize> {
    let (mut dom, boolean) = domain(model, code);
    for &(s, [lo, hi]) in &c.within {
        let d = dom.get_mut(s)?;
        let (lo, hi) = (d.lo.max(lo), d.hi.min(hi));
        if lo.partial_cmp(&hi).is_none_or(|o| o.is_gt()) {
            return None;
        }
        *d = Enc::of(lo, hi);
    }
    let inside = |x: &[f64]| {
        x.len() == dom.len() && (x.iter().zip(&dom)).all(|(v, d)| d.lo <= *v && *v <= d.hi)
    };
    let on = On {
        model,
        code,
        motion: motions(model),
        boolean,
        real: c.over_reals,
    };
    states
        .iter()
        .position(|x| inside(x) && on.at_point(&c.question, x))
}

/// Whether the re-check must stop (the analysis's deadline, or a cancellation).
fn over(stop: Stop) -> bool {
    stop.cancel
        .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
        || stop
            .deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
}

/// [`check`], not confirmed where `stop` says to stop before it is done.
fn check_until(model: &Model, code: &Compiled, c: &Claim, stop: Stop) -> Verdict {
    if let Question::Unreached(_) = c.question {
        return Verdict::Unconfirmed;
    }
    let (mut dom, boolean) = domain(model, code);
    for &(s, [lo, hi]) in &c.within {
        let Some(d) = dom.get_mut(s) else {
            return Verdict::Failed(format!("it restricts slot {s}, which is no state slot"));
        };
        let (lo, hi) = (d.lo.max(lo), d.hi.min(hi));
        if lo.partial_cmp(&hi).is_none_or(|o| o.is_gt()) {
            return Verdict::Failed(format!("it restricts slot {s} to no value"));
        }
        *d = Enc::of(lo, hi);
    }
    if let Question::Bounded(_, _, [lo, hi]) = c.question {
        // A bound of the float range is no bound of the model's reals.
        if !(c.over_reals && lo > -f64::MAX && hi < f64::MAX && lo <= hi) {
            return Verdict::Failed(format!(
                "its bound [{lo}, {hi}] is not a finite bound over the reals"
            ));
        }
    }
    if let Question::ResetsTo(e, var, _, others) = &c.question {
        let slot = code.layout.var[var.index()];
        let writes = |e: &EdgeId| {
            code.edges[e.index()].resets.ops().iter().any(|op| {
                op.writes()
                    .is_some_and(|(d, w)| d <= slot && slot < d + w as u32)
            })
        };
        if let Some(o) = others.iter().find(|o| writes(o)) {
            return Verdict::Failed(format!(
                "`{}` writes `{}` too",
                model.edge_label(*o),
                model.vars[var.index()].name
            ));
        }
        if !writes(e) {
            return Verdict::Failed(format!(
                "`{}` does not write `{}`",
                model.edge_label(*e),
                model.vars[var.index()].name
            ));
        }
    }
    if let Question::NoSliding(sl) = &c.question {
        // The edges tried from `from` that go to `to` (`any` edges included).
        let from_to = |from: BehaviourId, to: BehaviourId| -> Vec<EdgeId> {
            let tried = &code.behaviours[from.index()].edges;
            tried
                .iter()
                .copied()
                .filter(|e| code.edges[e.index()].target == to)
                .collect()
        };
        let between =
            |e: EdgeId, from: BehaviourId, to: BehaviourId| from_to(from, to).contains(&e);
        if !sl.e12.contains(&sl.e1)
            || !sl.e12.iter().all(|&e| between(e, sl.a, sl.b))
            || !sl.e21.iter().all(|&e| between(e, sl.b, sl.a))
        {
            return Verdict::Failed("its edges are not the pair's".into());
        }
        if sl.why.len() != c.boxes.len() {
            return Verdict::Failed("it gives no reason for some box, or reasons for none".into());
        }
        if !c.over_reals || !sl_dwell_zero(code, &c.within) {
            return Verdict::Failed(
                "it is not over the reals with `dwell` at 0, where sliding points are".into(),
            );
        }
        // An edge of the pair left out (the search leaves out those it found dead) rests on
        // another claim: not confirmed here.
        let all = |from: BehaviourId, to: BehaviourId, have: &[EdgeId]| {
            from_to(from, to).iter().all(|e| have.contains(e))
        };
        if !all(sl.a, sl.b, &sl.e12) || !all(sl.b, sl.a, &sl.e21) {
            return Verdict::Unconfirmed;
        }
    }
    let on = On {
        model,
        code,
        motion: motions(model),
        boolean: boolean.clone(),
        real: c.over_reals,
    };
    let progs = programs(code, &c.question);
    let read = reads(code, &progs);
    for g in &c.shifted {
        let ok = g.len() > 1 && g.iter().all(|&s| s + 1 < dom.len()) && differences_only(&progs, g);
        if !ok {
            return Verdict::Failed(
                "its boxes are in coordinates relative to a group of points that a program reads otherwise".into(),
            );
        }
    }
    let sdom = shifted_domain(&dom, &c.shifted);
    let n = dom.len();
    if c.boxes.iter().any(|b| b.len() != n) {
        return Verdict::Failed("a box of it has the wrong number of slots".into());
    }
    match cover(&sdom, &boolean, &read, &c.boxes) {
        Cover::Covered => {}
        Cover::TooMany => return Verdict::Unconfirmed,
        Cover::Gap(g) => {
            let at: Vec<String> = (0..n)
                .filter(|&s| read[s] && g[s] != sdom[s])
                .map(|s| format!("slot {s} in [{}, {}]", g[s].lo, g[s].hi))
                .collect();
            return Verdict::Failed(format!(
                "its boxes do not cover the domain: none meets the part with {}",
                if at.is_empty() {
                    "every read slot in its domain".into()
                } else {
                    at.join(", ")
                }
            ));
        }
    }
    let mut verdict = Verdict::Confirmed;
    let mut ops = match c.question {
        Question::Bounded(..) => MAX_OPS_BOUNDED,
        _ => MAX_OPS,
    };
    for (i, b) in c.boxes.iter().enumerate() {
        // The box met with the domain (its unread slots: the whole domain).
        let mut bx: Vec<Enc> = Vec::with_capacity(n);
        for s in 0..n {
            let d = sdom[s];
            let (lo, hi) = if read[s] {
                (b[s][0].max(d.lo), b[s][1].min(d.hi))
            } else {
                (d.lo, d.hi)
            };
            if lo.partial_cmp(&hi).is_none_or(|o| o.is_gt()) {
                bx.clear();
                break;
            }
            bx.push(Enc::of(lo, hi));
        }
        if bx.is_empty() {
            continue;
        }
        let mut stack = vec![bx];
        let mut used = 0;
        while let Some(bx) = stack.pop() {
            if ops == 0 || over(stop) {
                return Verdict::Unconfirmed;
            }
            match on.on_box(&c.question, i, &bx, &mut ops) {
                Tri::Empty => continue,
                Tri::Wrong(why) => return Verdict::Failed(why),
                Tri::Unknown => {}
            }
            // Counterexamples: the box's midpoint and its two extreme corners.
            let m = mid(&bx, &boolean);
            let corner = |high: bool| -> Vec<f64> {
                (0..n)
                    .map(|s| match (read[s], high) {
                        (true, false) => bx[s].lo,
                        (true, true) => bx[s].hi,
                        _ => m[s],
                    })
                    .collect()
            };
            for y in [m.clone(), corner(false), corner(true)] {
                if let Some(x) = unshift(&y, &dom, &c.shifted) {
                    if on.at_point(&c.question, &x) {
                        return Verdict::Failed(format!(
                            "the machine gives a counterexample at state {x:?}"
                        ));
                    }
                }
            }
            used += 1;
            match split(&bx, &read, &boolean) {
                Some((l, r)) if used < BOXES_PER_LEAF => {
                    stack.push(l);
                    stack.push(r);
                }
                _ => {
                    verdict = Verdict::Unconfirmed;
                    break;
                }
            }
        }
    }
    verdict
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::Rng;

    /// A random interval of moderate or extreme magnitude, and a point of it.
    fn interval(rng: &mut Rng) -> (Enc, f64) {
        let scale = [1.0, 10.0, 1e-3, 1e6, 1e300][(rng.next_u64() % 5) as usize];
        let a = (rng.unit() * 2.0 - 1.0) * scale;
        let b = (rng.unit() * 2.0 - 1.0) * scale;
        let (lo, hi) = (a.min(b), a.max(b));
        let t = rng.unit();
        (Enc::of(lo, hi), (lo + t * (hi - lo)).clamp(lo, hi))
    }

    #[test]
    fn every_operation_encloses_what_the_machine_computes() {
        type Un = fn(Enc) -> Enc;
        type UnF = fn(f64) -> f64;
        type Bin = fn(Enc, Enc) -> Enc;
        type BinF = fn(f64, f64) -> f64;
        let unary: [(&str, Un, UnF); 9] = [
            ("neg", Domain::neg, Domain::neg),
            ("abs", Domain::abs, Domain::abs),
            ("sqrt", Domain::sqrt, Domain::sqrt),
            ("exp", Domain::exp, Domain::exp),
            ("ln", Domain::ln, Domain::ln),
            ("sin", Domain::sin, Domain::sin),
            ("cos", Domain::cos, Domain::cos),
            ("tan", Domain::tan, Domain::tan),
            ("sign", Domain::sign, Domain::sign),
        ];
        let binary: [(&str, Bin, BinF); 9] = [
            ("add", Domain::add, Domain::add),
            ("sub", Domain::sub, Domain::sub),
            ("mul", Domain::mul, Domain::mul),
            ("div", Domain::div, Domain::div),
            ("pow", Domain::pow, Domain::pow),
            ("atan2", Domain::atan2, Domain::atan2),
            ("min", Domain::min, Domain::min),
            ("max", Domain::max, Domain::max),
            ("hypot", Domain::hypot, Domain::hypot),
        ];
        let holds = |e: Enc, v: f64| if v.is_finite() { e.contains(v) } else { e.bad };
        let mut rng = Rng::new(24);
        for _ in 0..20_000 {
            let (a, x) = interval(&mut rng);
            let (b, y) = interval(&mut rng);
            for (name, f, g) in unary {
                assert!(
                    holds(f(a), g(x)),
                    "{name}({x}) = {} not in {:?} of {a:?}",
                    g(x),
                    f(a)
                );
            }
            for (name, f, g) in binary {
                let (r, v) = (f(a, b), g(x, y));
                assert!(
                    holds(r, v),
                    "{name}({x}, {y}) = {v} not in {r:?} of {a:?}, {b:?}"
                );
            }
            let (c, z) = interval(&mut rng);
            let (r, v) = (a.clamp(b, c), Domain::clamp(x, y, z));
            assert!(holds(r, v), "clamp({x}, {y}, {z}) = {v} not in {r:?}");
        }
    }

    #[test]
    fn a_branch_forks_and_narrows_its_operand() {
        // x in [0, 10]: `x < 3` then `x > 5` on the same path: no state takes both.
        let mut budget = Cx::new(MAX_OPS);
        let f = Path::new(vec![Enc::of(0.0, 10.0), Enc::point(0.0)], &mut budget);
        let ops = [
            Op::BranchK(0, Cmp::Lt, 3.0, 0, 3),
            Op::BranchK(0, Cmp::Gt, 5.0, 0, 3),
            Op::Const(1, 1.0),
        ];
        let (paths, trapped) = run(&ops, f, &mut budget).unwrap();
        assert!(!trapped);
        assert!(paths.iter().all(|p| p[1] == Enc::point(0.0)), "{paths:?}");
        let xs: Vec<Enc> = paths.iter().map(|p| p[0]).collect();
        assert_eq!(xs, [Enc::of(0.0, 3.0f64.next_down()), Enc::of(3.0, 10.0)]);
    }
}
