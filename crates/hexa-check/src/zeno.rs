//! `zeno` and `instantaneous-cycle`: switching times that accumulate.
//!
//! The cycles of the graph of live edges are enumerated (at most `MAX_CYCLES`, of at most
//! `MAX_LEN` edges). For each cycle:
//! - *instantaneous*: if two consecutive edges cannot fire at one instant (the guard of the
//!   second cannot hold right after the first's resets; proved by interval search), or a longer
//!   stretch of the round cannot (each guard in turn, resets applied), the cycle takes time.
//!   Otherwise a point where every guard holds in turn, resets included, is searched for and
//!   replayed with the exact machine for `max_jumps` (64) jumps; the executor started there
//!   confirms it with its `instantaneous-cycle` error.
//! - *non-Zeno certificate*: a positive lower bound on the dwell in one behaviour of the cycle
//!   makes every round take that long. The bounds: a timer guard (the guard is proved false for
//!   `dwell` below τ); a hysteresis gap (right after entering, under the facts the way in
//!   gives, a comparison of the next guard has its surface function at distance ≥ g from zero,
//!   and while it crosses the band |s| ≤ g in the flow domain it changes at most R per second
//!   — interval dual numbers — so it needs g/R seconds to switch; the bound holds when every
//!   comparison of the guard has such a gap (the least of their times), or for one the guard
//!   needs to change: the guard is proved false while that comparison keeps its truth at
//!   entry); and the general clock argument (`clock_bound`).
//! - *contracting*: otherwise the executor runs (from the declared initial state when the cycle
//!   holds the initial behaviour, else from a point where the cycle's first behaviour flows) with
//!   its Zeno detector, which compares successive rounds of a repeating cycle of switches (of up
//!   to `MAX_LEN` edges), not successive intervals, so that intervals which shrink by different
//!   factors within a round are found; a detection on the cycle's edges is a finding with the
//!   estimated accumulation time (the geometric series over rounds) and the state near the
//!   accumulation point.

use super::chatter;
use super::confirm;
use super::recheck::{Claim, Kind, Quantity, Question};
use super::space::{fmt_num, Found, Proving, Rng, Space, Step};
use super::{edges::Live, Ctx};
use hexa_core::interp::{self, Cmp, Dual, Hooks, Val};
use hexa_core::interval::{Interval, Tri};
use hexa_core::sema::model::*;
use hexa_diag::finding::{Accumulation, Confirmation, DwellBound, OnceCase, RunEnd, RunResult};
use hexa_diag::{Certificate, Code, Diagnostic, Search, Standing, Witness};
use hexa_exec::{self as exec, DetectorAction, End, Summary};
use std::collections::HashMap;

pub const MAX_CYCLES: usize = 64;
pub const MAX_LEN: usize = 6;
/// The most steps the enumeration of cycles takes, over all roots.
const MAX_STEPS: usize = 100_000;

/// A cycle: (source, edge) in order; the last edge leads back to the first source.
pub type Cycle = Vec<(BehaviourId, EdgeId)>;

/// The elementary cycles of the live graph, each once (rooted at its smallest behaviour).
pub fn cycles(sp: &Space, live: &Live) -> Vec<Cycle> {
    let n = sp.model.behaviours.len();
    let mut out = Vec::new();
    let mut steps = 0usize;
    // One path and one marking for every root: the search leaves both as it found them.
    let mut path: Cycle = Vec::new();
    let mut on_path = vec![false; n];
    for s in 0..n {
        dfs(
            sp,
            live,
            s,
            s,
            &mut path,
            &mut on_path,
            &mut out,
            &mut steps,
        );
        if out.len() >= MAX_CYCLES || steps > MAX_STEPS {
            break;
        }
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn dfs(
    sp: &Space,
    live: &Live,
    root: usize,
    at: usize,
    path: &mut Cycle,
    on_path: &mut [bool],
    out: &mut Vec<Cycle>,
    steps: &mut usize,
) {
    *steps += 1;
    if out.len() >= MAX_CYCLES || *steps > MAX_STEPS || path.len() >= MAX_LEN {
        return;
    }
    on_path[at] = true;
    for &e in &live.from[at] {
        let t = sp.model.edges[e.index()].target.index();
        if t < root {
            continue;
        }
        path.push((BehaviourId(at as u32), e));
        if t == root {
            out.push(path.clone());
        } else if !on_path[t] {
            dfs(sp, live, root, t, path, on_path, out, steps);
        }
        path.pop();
        if out.len() >= MAX_CYCLES {
            break;
        }
    }
    on_path[at] = false;
}

/// The behaviours of a cycle by name, the first repeated at the end.
fn cycle_names(sp: &Space, c: &Cycle) -> Vec<String> {
    let mut names: Vec<String> = c
        .iter()
        .map(|(b, _)| sp.model.behaviours[b.index()].name.clone())
        .collect();
    names.push(sp.model.behaviours[c[0].0.index()].name.clone());
    names
}

/// Records the hull of each comparison's surface function (and its derivative) by op index,
/// and its truth where every time it is met decides it one way.
#[derive(Default)]
struct Hulls {
    s: HashMap<usize, Interval>,
    truth: HashMap<usize, Option<bool>>,
    /// In dual numbers, every comparison is taken as undecided once noted, so that the run
    /// goes down every path and notes each comparison wherever it is evaluated.
    reach_all: bool,
}

impl Hooks<Interval> for Hulls {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Interval, _: f64) -> Tri {
        let t = cmp.on_interval(s);
        self.note(pc, s, t);
        t
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

impl Hulls {
    fn note(&mut self, pc: usize, s: Interval, t: Tri) {
        self.s.entry(pc).and_modify(|h| *h = h.hull(s)).or_insert(s);
        let known = (t != Tri::Unknown).then_some(t == Tri::True);
        (self.truth.entry(pc))
            .and_modify(|o| {
                if *o != known {
                    *o = None;
                }
            })
            .or_insert(known);
    }
}

impl Hooks<Dual<Interval>> for Hulls {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Dual<Interval>, _: f64) -> Tri {
        self.s
            .entry(pc)
            .and_modify(|h| *h = h.hull(s.d))
            .or_insert(s.d);
        if self.reach_all {
            Tri::Unknown
        } else {
            cmp.on_interval(s.v)
        }
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

/// The boxes of a branch and bound over `pred` that are not proved empty (at most `budget`
/// evaluations; the undecided boxes left at the end are kept), in the coordinates of
/// `Space::reduce`.
pub fn leaves(sp: &Space, pred: &[Step], budget: usize) -> Vec<Vec<Interval>> {
    leaves_cover(sp, pred, budget).0
}

/// [`leaves`], and every box the branch and bound ended on (those proved empty too): a cover
/// of the domain, for a claim (`recheck`), per box and slot `[lo, hi]`.
pub fn leaves_cover(
    sp: &Space,
    pred: &[Step],
    budget: usize,
) -> (Vec<Vec<Interval>>, Vec<Vec<[f64; 2]>>) {
    leaves_cover_in(sp, pred, budget, &sp.base)
}

/// [`leaves_cover`] over the part `from` of the domain.
fn leaves_cover_in(
    sp: &Space,
    pred: &[Step],
    budget: usize,
    from: &[Interval],
) -> (Vec<Vec<Interval>>, Vec<Vec<[f64; 2]>>) {
    let relevant = sp.relevant(pred);
    let mut queue = std::collections::VecDeque::from([sp.reduce(from)]);
    let mut used = 0;
    let mut keep = Vec::new();
    let mut cover = Vec::new();
    let as_box = |bx: &[Interval]| -> Vec<[f64; 2]> { bx.iter().map(|i| [i.lo, i.hi]).collect() };
    while let Some(bx) = queue.pop_front() {
        used += 1;
        match sp.eval_box(pred, &bx) {
            Tri::False => {
                cover.push(as_box(&bx));
                continue;
            }
            Tri::True => keep.push(bx),
            Tri::Unknown => {
                if used + queue.len() >= budget || sp.out_of_time() {
                    keep.push(bx);
                    continue;
                }
                match sp.bisect_among(&bx, Some(&relevant)) {
                    Some((l, r)) => {
                        queue.push_back(l);
                        queue.push_back(r);
                    }
                    None => keep.push(bx),
                }
            }
        }
    }
    cover.extend(keep.iter().map(|b| as_box(b)));
    (keep, cover)
}

fn reads_dwell(sp: &Space, e: EdgeId) -> bool {
    let d = sp.code.layout.dwell;
    sp.code.edges[e.index()]
        .guard
        .ops()
        .iter()
        .any(|op| op.reads().contains(d))
}

/// A lower bound on the time spent in the behaviour entered by `cin` (from `a`) before `cout` can fire,
/// with what it rests on.
fn min_dwell(
    sp: &Space,
    cx: &mut Ctx,
    rng: &mut Rng,
    a: BehaviourId,
    cin: EdgeId,
    cout: EdgeId,
) -> Option<(f64, DwellBound)> {
    let b = sp.model.edges[cin.index()].target;
    let budget = cx.options.budget;
    // Timer: the guard cannot hold for dwell < τ.
    if reads_dwell(sp, cout) {
        let d = sp.code.layout.dwell as usize;
        let (mut lo, mut hi) = (0.0, cx.options.horizon_s);
        let mut proof = None;
        for _ in 0..14 {
            let tau = 0.5 * (lo + hi);
            let mut bx = sp.base.clone();
            bx[d] = Interval::new(0.0, tau);
            cx.count_search();
            let f = sp.search(
                &[Step::Inv(b), Step::Guard(cout, true)],
                &bx,
                budget / 4,
                0,
                rng,
            );
            if f == Found::Never {
                lo = tau;
                proof = Some(sp.take_cover());
            } else {
                hi = tau;
            }
        }
        if let (true, Some(boxes)) = (lo > 0.0, proof) {
            cx.report.claims.push(Claim {
                kind: Kind::DwellTimer,
                span: sp.model.edges[cout.index()].span,
                question: Question::Empty(vec![Step::Inv(b), Step::Guard(cout, true)]),
                within: vec![(sp.code.layout.dwell as usize, [0.0, lo])],
                over_reals: false,
                shifted: sp.shifted().to_vec(),
                boxes,
            });
            let edge = sp.model.edge_label(cout);
            return Some((lo, DwellBound::Timer { edge }));
        }
    }
    // Hysteresis: the gap of every comparison of the next guard at entry, over its fastest rate.
    let entry_pred = [Step::Inv(a), Step::Guard(cin, true), Step::Jump(cin)];
    let mut at_entry = entry_pred.to_vec();
    at_entry.push(Step::Guard(cout, true));
    cx.count_search();
    if sp.search(&at_entry, &sp.base, budget, 0, rng) != Found::Never {
        return None;
    }
    let span = sp.model.edges[cout.index()].span;
    let claim =
        |kind: Kind, question: Question, boxes: Vec<Vec<[f64; 2]>>, over_reals: bool| Claim {
            kind,
            span,
            question,
            within: Vec::new(),
            over_reals,
            shifted: sp.shifted().to_vec(),
            boxes,
        };
    let entry_claim = claim(
        Kind::HysteresisEntry,
        Question::Empty(at_entry.clone()),
        sp.take_cover(),
        false,
    );
    let code = &sp.code.edges[cout.index()].guard;
    let mut gaps = Hulls::default();
    // Under the facts of the way in: the comparisons the entry's guard passed narrow what
    // the next guard computes from the same values (`hit` says how far the obstacle is).
    let numbers = sp.prepared_guard(cout).numbers();
    let (entry_leaves, entry_cover) = leaves_cover(sp, &entry_pred, budget);
    for bx in entry_leaves {
        // Every leaf or none: a gap over some of them bounds nothing.
        if sp.out_of_time() {
            return None;
        }
        let mut f = sp.interval_frame(&sp.over_reals(&bx));
        // Loose: a gap is a distance the flow must cover, not a float's step.
        let mut facts = super::facts::Facts::loose();
        if sp.eval_box_facts(&entry_pred, &mut f, &mut facts) == Tri::False {
            continue;
        }
        let mut under = super::facts::Under::new(&facts, numbers);
        under.seen = Some(Vec::new());
        // A comparison that a short circuit skips at entry still has a surface there, which
        // must cross its band before the guard can need it (`y > 0 and x > 0.5` entered
        // where y < 0 and x < -0.5).
        under.reach_all = true;
        under.run(code.ops(), &mut f);
        if under.empty {
            continue;
        }
        for (pc, s, t) in under.seen.take().unwrap_or_default() {
            gaps.note(pc, s, t);
        }
    }
    let atoms = hexa_exec::surface::comparisons(code);
    // Two arguments. If every comparison of the guard starts at a gap, none changes its truth
    // before crossing its band: the smallest of their times bounds the dwell. And a comparison
    // the guard needs to change (the guard cannot hold while it keeps its truth at entry)
    // bounds it alone: the largest of those times does.
    let mut every = Some((f64::INFINITY, None));
    let mut needed: (f64, Option<DwellBound>) = (0.0, None);
    // The claims the bound rests on: per comparison its gap and rate, and the needed one's.
    let mut every_claims = vec![entry_claim];
    let mut needed_claims = Vec::new();
    for pc in atoms {
        let gap = match gaps.s.get(&pc) {
            Some(s) if !s.nan && s.lo > 0.0 => s.lo,
            Some(s) if !s.nan && s.hi < 0.0 => -s.hi,
            _ => {
                every = None;
                continue;
            }
        };
        let entry_truth = gaps.truth.get(&pc).copied().flatten();
        // To change its truth the comparison's surface function must cross the band |s| ≤ gap
        // while `b` flows: its rate there bounds the time it takes, wherever in the band the
        // state is (the comparison reached there or not).
        let band = [
            Step::Inv(b),
            Step::Flows(b),
            Step::Near(cout, pc, -gap, gap),
        ];
        // The rate wherever the flow crosses the band, on every path of the guard: a
        // comparison the guard does not reach there still moves towards its surface.
        let mut rates = Hulls {
            reach_all: true,
            ..Hulls::default()
        };
        // A surface function that may jump across the band (through `sign`, a cut, an `if`
        // that may choose either branch) is not bounded by its rate: its derivative is 0
        // wherever it is defined, yet it changes at once.
        let mut jumps = false;
        let (band_leaves, band_cover) = leaves_cover(sp, &band, budget);
        for bx in band_leaves {
            if sp.out_of_time() {
                return None;
            }
            let mut f = sp.interval_frame(&sp.over_reals(&bx));
            let dir = sp.flow_box_over_reals(b, &mut f);
            // A leaf of the cover whose surface values all lie off the band (one the cover
            // keeps only because its flows or invariant are undecided there, at the far ends
            // of a domain widened past a broken range) holds no state of the band.
            jumps |= super::sliding::surface_at(code, &f, &dir, pc)
                .is_some_and(|(s, _, jump, _)| jump && (s.nan || (s.lo <= gap && s.hi >= -gap)));
            let mut df: Vec<Dual<Interval>> = f
                .iter()
                .enumerate()
                .map(|(i, v)| Dual::new(*v, dir.get(i).copied().unwrap_or(Interval::point(0.0))))
                .collect();
            let _ = interp::run(code.ops(), &mut df, &mut rates);
        }
        // No state of the flow domain near the band: the comparison never changes there.
        let rate = match rates.s.get(&pc) {
            None => 0.0,
            Some(_) if jumps => {
                every = None;
                continue;
            }
            Some(r) if r.maybe_nonfinite() => {
                every = None;
                continue;
            }
            Some(r) => r.mag(),
        };
        let t = if rate == 0.0 {
            f64::INFINITY
        } else {
            gap / rate
        };
        let mut gap_before = entry_pred.to_vec();
        let g = gap.next_down();
        gap_before.push(Step::Near(cout, pc, -g, g));
        let pair = [
            claim(
                Kind::HysteresisGap,
                Question::Empty(gap_before),
                entry_cover.clone(),
                true,
            ),
            claim(
                Kind::HysteresisRate,
                Question::Bounded(band.to_vec(), Quantity::Rate(b, cout, pc), [-rate, rate]),
                band_cover,
                true,
            ),
        ];
        every_claims.extend(pair.iter().cloned());
        let why = || DwellBound::Hysteresis {
            entry: sp.model.edge_label(cin),
            edge: sp.model.edge_label(cout),
            behaviour: sp.model.behaviours[b.index()].name.clone(),
            gap,
            rate_per_s: rate,
        };
        if let Some((bound, w)) = &mut every {
            if t < *bound {
                *bound = t;
                *w = Some(why());
            }
        }
        if t > needed.0 {
            if let Some(truth) = entry_truth {
                cx.count_search();
                if let Some(boxes) = needs_change(sp, cout, pc, truth, budget) {
                    needed = (t, Some(why()));
                    needed_claims = pair.to_vec();
                    needed_claims.push(claim(
                        Kind::HysteresisNeeds,
                        Question::Needs(b, cout, pc, truth),
                        boxes,
                        false,
                    ));
                    needed_claims.push(every_claims[0].clone());
                }
            }
        }
    }
    let (bound, why, claims) = match every {
        Some((t, w)) if t >= needed.0 && w.is_some() => (t, w, every_claims),
        _ => (needed.0, needed.1, needed_claims),
    };
    let why = why.filter(|_| bound > 0.0 && bound.is_finite())?;
    cx.report.claims.extend(claims);
    Some((bound, why))
}

/// Whether the behaviour entered by `cin` (from `a`) is never left by `cout`, at the states of
/// `within` (a part of the domain that the cycle's runs cannot leave, or the whole): right after
/// `cin` a comparison of the guard of `cout` that every path of the guard reaches has a truth
/// (at every state of the entry) that the guard cannot hold with (`needs_change`), and wherever
/// the behaviour flows with that comparison's surface function s within a hair of 0, the flow
/// moves s only away from the other truth, through no jump of its operations. To change its
/// truth s would have to cross 0 the other way, moving that way at states where it is as near 0
/// as one likes (the mean value theorem), where the behaviour still flows: there are none. A
/// cycle through `cin` and `cout` then goes round once at most. The claims it rests on, for the
/// re-check, where it holds.
fn never_left(
    sp: &Space,
    cx: &mut Ctx,
    a: BehaviourId,
    cin: EdgeId,
    cout: EdgeId,
    within: &[Interval],
) -> Option<Vec<Claim>> {
    let b = sp.model.edges[cin.index()].target;
    let budget = cx.options.budget;
    let entry_pred = [Step::Inv(a), Step::Guard(cin, true), Step::Jump(cin)];
    let code = &sp.code.edges[cout.index()].guard;
    let numbers = sp.prepared_guard(cout).numbers();
    let mut at_entry = Hulls::default();
    let (entry_leaves, entry_cover) = leaves_cover_in(sp, &entry_pred, budget, within);
    for bx in entry_leaves {
        if sp.out_of_time() {
            return None;
        }
        let mut f = sp.interval_frame(&bx);
        let mut facts = super::facts::Facts::default();
        if sp.eval_box_facts(&entry_pred, &mut f, &mut facts) == Tri::False {
            continue;
        }
        let mut under = super::facts::Under::new(&facts, numbers);
        under.seen = Some(Vec::new());
        under.run(code.ops(), &mut f);
        if under.empty {
            continue;
        }
        for (pc, s, t) in under.seen.take().unwrap_or_default() {
            at_entry.note(pc, s, t);
        }
    }
    // Only a comparison every path of the guard reaches: one a path jumps over at entry may
    // already have the other truth there.
    let ops = code.ops();
    let reached = |pc: usize| {
        !ops[..pc].iter().any(|op| {
            matches!(
                op,
                hexa_core::ops::Op::JumpIfFalse(..)
                    | hexa_core::ops::Op::JumpIfTrue(..)
                    | hexa_core::ops::Op::Jump(_)
            ) || op
                .comparison()
                .is_some_and(|c| matches!(c.form, hexa_core::ops::Form::Branch(_)))
        })
    };
    let span = sp.model.edges[cout.index()].span;
    let part: Vec<(usize, [f64; 2])> = (0..within.len())
        .filter(|&s| within[s] != sp.base[s])
        .map(|s| (s, [within[s].lo, within[s].hi]))
        .collect();
    let claim = |kind, question, within, over_reals, boxes| Claim {
        kind,
        span,
        question,
        within,
        over_reals,
        shifted: sp.shifted().to_vec(),
        boxes,
    };
    for pc in hexa_exec::surface::comparisons(code) {
        let Some(Some(truth)) = at_entry.truth.get(&pc).copied() else {
            continue;
        };
        if !reached(pc) {
            continue;
        }
        let near = [
            Step::Inv(b),
            Step::Flows(b),
            Step::Near(cout, pc, -NEAR_SURFACE, NEAR_SURFACE),
        ];
        let mut away = true;
        let mut test = None;
        let mut hull: Option<Interval> = None;
        let (near_leaves, near_cover) = leaves_cover_in(sp, &near, budget, within);
        for bx in near_leaves {
            if sp.out_of_time() {
                return None;
            }
            let mut f = sp.interval_frame(&bx);
            let dir = sp.flow_box(b, &mut f);
            let (d, jumps, cmp) = super::sliding::rate_at(code, &f, &dir, pc)?;
            test = Some(cmp);
            hull = Some(hull.map_or(d, |h| h.hull(d)));
            // True below the surface (s < 0, s <= 0): from false s must go down, from true up.
            away &= !jumps
                && !d.nan
                && match cmp {
                    Cmp::Neg | Cmp::NonPos if truth => d.hi <= 0.0,
                    Cmp::Neg | Cmp::NonPos => d.lo >= 0.0,
                    Cmp::Zero | Cmp::NonZero => false,
                };
            if !away {
                break;
            }
        }
        if !away {
            continue;
        }
        let test = match test {
            Some(t) => t,
            None => match ops.get(pc).and_then(|op| op.comparison()) {
                Some(c) => c.surface(|_| Interval::point(0.0)).test,
                None => continue,
            },
        };
        // The other truth at entry, and the way the flow may move s near the surface: the
        // sign is what the argument needs; the claim states it with a finite bound on the far
        // side (twice the search's, at least 1), which the re-check holds over the reals.
        let tiny = 0.0f64.next_up();
        let h = hull.unwrap_or(Interval::point(0.0));
        if h.maybe_nonfinite() {
            continue;
        }
        let down = [(2.0 * h.lo).min(-1.0), 0.0];
        let up = [0.0, (2.0 * h.hi).max(1.0)];
        let (other, rate) = match (test, truth) {
            (Cmp::Neg, true) => ([0.0, f64::MAX], down),
            (Cmp::NonPos, true) => ([tiny, f64::MAX], down),
            (Cmp::Neg, false) => ([-f64::MAX, -tiny], up),
            (Cmp::NonPos, false) => ([-f64::MAX, 0.0], up),
            _ => continue,
        };
        cx.count_search();
        if let Some(boxes) = needs_change(sp, cout, pc, truth, budget) {
            let mut entry_other = entry_pred.to_vec();
            entry_other.push(Step::Near(cout, pc, other[0], other[1]));
            return Some(vec![
                claim(
                    Kind::OnceEntry,
                    Question::Empty(entry_other),
                    part.clone(),
                    false,
                    entry_cover,
                ),
                claim(
                    Kind::OnceAway,
                    Question::Bounded(near.to_vec(), Quantity::Rate(b, cout, pc), rate),
                    part,
                    true,
                    near_cover,
                ),
                claim(
                    Kind::OnceNeeds,
                    Question::Needs(b, cout, pc, truth),
                    Vec::new(),
                    false,
                    boxes,
                ),
            ]);
        }
    }
    None
}

/// The cases of a cycle that goes round once at most only by cases: a real variable that no
/// edge of the cycle writes and no behaviour of it moves keeps its value while the run goes
/// round, so its domain may be cut into parts, each proved by [`never_left`] on its own (a
/// quantity that moves one way in both behaviours, the way its sign says: s = x·y − 0.01 under
/// x' = −1 moves at −y). Parts are cut at 0, else in the middle, to `CASE_DEPTH` halvings.
/// The variable, and per part its interval, the pair of edges (as the cycle's index) and the
/// claims.
#[allow(clippy::type_complexity)]
fn once_by_cases(
    sp: &Space,
    cx: &mut Ctx,
    c: &Cycle,
) -> Option<(VarId, Vec<([f64; 2], usize)>, Vec<Claim>)> {
    let n = c.len();
    let grouped = |slot: usize| {
        sp.shifted()
            .iter()
            .any(|g| g.iter().any(|&x| slot == x || slot == x + 1))
    };
    for (vi, var) in sp.model.vars.iter().enumerate() {
        if var.ty != hexa_syntax::ast::Type::Real {
            continue;
        }
        let slot = sp.code.layout.var[vi] as usize;
        let whole = sp.base[slot];
        if grouped(slot) || whole.lo == whole.hi || whole.nan {
            continue;
        }
        let written = c.iter().any(|&(_, e)| {
            sp.code.edges[e.index()].resets.ops().iter().any(|op| {
                op.writes()
                    .is_some_and(|(d, w)| d as usize <= slot && slot < d as usize + w as usize)
            })
        });
        if written {
            continue;
        }
        let still = c.iter().all(|&(b, _)| {
            let Some(d) = sp.code.behaviours[b.index()].ders[vi] else {
                return true;
            };
            let mut f = sp.interval_frame(&sp.base);
            let _ = interp::run(
                sp.code.behaviours[b.index()].flows.ops(),
                &mut f,
                &mut Proving::default(),
            );
            let v = f[d.slot as usize];
            !v.nan && v.lo == 0.0 && v.hi == 0.0
        });
        if !still {
            continue;
        }
        let mut parts = Vec::new();
        let mut claims = Vec::new();
        let mut todo = vec![(whole, 0usize)];
        let mut ok = true;
        while let Some((iv, depth)) = todo.pop() {
            if sp.out_of_time() {
                return None;
            }
            let mut within = sp.base.clone();
            within[slot] = iv;
            let found = (0..n).find_map(|i| {
                let (a, cin) = c[i];
                let cout = c[(i + 1) % n].1;
                never_left(sp, cx, a, cin, cout, &within).map(|cl| (i, cl))
            });
            if let Some((i, cl)) = found {
                parts.push(([iv.lo, iv.hi], i));
                claims.extend(cl);
                continue;
            }
            let cut = if iv.lo < 0.0 && 0.0 < iv.hi {
                0.0
            } else {
                iv.lo + 0.5 * (iv.hi - iv.lo)
            };
            if depth >= CASE_DEPTH || !cut.is_finite() || cut <= iv.lo || cut >= iv.hi {
                ok = false;
                break;
            }
            todo.push((Interval::new(cut, iv.hi), depth + 1));
            todo.push((Interval::new(iv.lo, cut), depth + 1));
        }
        if ok && parts.len() > 1 {
            parts.sort_by(|x, y| x.0[0].total_cmp(&y.0[0]));
            return Some((VarId(vi as u32), parts, claims));
        }
    }
    None
}

/// How many times [`once_by_cases`] halves a part of the variable's domain.
const CASE_DEPTH: usize = 2;

/// How near its surface a comparison is taken to be where `never_left` asks how the flow
/// moves it (any positive width is sound).
const NEAR_SURFACE: f64 = 1e-9;

/// Decides the comparison at one op index as given, every other by interval.
struct Forced {
    pc: usize,
    truth: bool,
}

impl Hooks<Interval> for Forced {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Interval, _: f64) -> Tri {
        if pc == self.pc {
            Tri::from_bool(self.truth)
        } else {
            cmp.on_interval(s)
        }
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

/// Whether the guard of `e` is proved false wherever its comparison at `pc` has the truth
/// `truth` (or is not reached): the guard needs it to change.
fn needs_change(
    sp: &Space,
    e: EdgeId,
    pc: usize,
    truth: bool,
    budget: usize,
) -> Option<Vec<Vec<[f64; 2]>>> {
    let ce = &sp.code.edges[e.index()];
    let relevant = sp.relevant(&[Step::Guard(e, true)]);
    let mut test = |bx: &[Interval]| {
        let mut f = sp.interval_frame(bx);
        match interp::run(ce.guard.ops(), &mut f, &mut Forced { pc, truth }) {
            Ok(()) => f[ce.guard_out as usize].truth(),
            Err(_) => Tri::Unknown,
        }
    };
    let found = sp.prove_everywhere(&sp.base, &relevant, budget, &mut test);
    (found == Found::Never).then(|| sp.take_cover())
}

/// The general clock argument for a cycle: a real variable `v` that one edge of the cycle
/// resets to a constant K (and no other edge of it sets), that every behaviour of the cycle
/// moves one way, at a rate in [r, R] with 0 < r (or the mirror), and that the guard of some
/// edge of the cycle needs to have travelled D from K (proved false for v within D of K on the
/// side it moves to): each round passes the reset and then that edge, so it takes at least
/// D / R. The largest such bound over the variables and edges.
fn clock_bound(sp: &Space, cx: &mut Ctx, rng: &mut Rng, c: &Cycle) -> Option<(f64, DwellBound)> {
    let model = sp.model;
    let budget = cx.options.budget;
    let writes = |e: EdgeId, slot: u32| {
        sp.code.edges[e.index()].resets.ops().iter().any(|op| {
            op.writes()
                .is_some_and(|(d, w)| d <= slot && slot < d + w as u32)
        })
    };
    let mut best: Option<(f64, DwellBound)> = None;
    let mut best_claims: Vec<Claim> = Vec::new();
    let whole = vec![sp
        .reduce(&sp.base)
        .iter()
        .map(|i| [i.lo, i.hi])
        .collect::<Vec<_>>()];
    let claim = |kind, span, question, within, boxes| Claim {
        kind,
        span,
        question,
        within,
        over_reals: kind == Kind::ClockRate,
        shifted: sp.shifted().to_vec(),
        boxes,
    };
    for (vi, var) in model.vars.iter().enumerate() {
        if var.ty != hexa_syntax::ast::Type::Real {
            continue;
        }
        let slot = sp.code.layout.var[vi];
        // One edge of the cycle resets it to a constant; no other edge of it writes it.
        let resetting: Vec<EdgeId> = c
            .iter()
            .map(|&(_, e)| e)
            .filter(|&e| writes(e, slot))
            .collect();
        let [reset] = resetting[..] else { continue };
        let mut f = sp.interval_frame(&sp.base);
        let _ = interp::run(
            sp.code.edges[reset.index()].resets.ops(),
            &mut f,
            &mut Proving::default(),
        );
        let k = f[slot as usize];
        if k.nan || k.lo != k.hi || !k.lo.is_finite() {
            continue;
        }
        let k = k.lo;
        let others: Vec<EdgeId> = c.iter().map(|&(_, e)| e).filter(|&e| e != reset).collect();
        let reset_claim = claim(
            Kind::ClockReset,
            model.edges[reset.index()].span,
            Question::ResetsTo(reset, VarId(vi as u32), k, others),
            Vec::new(),
            whole.clone(),
        );
        // Every behaviour of the cycle moves it one way.
        let mut rate: Option<Interval> = None;
        let mut flowing: Vec<(BehaviourId, Vec<Vec<[f64; 2]>>)> = Vec::new();
        for &(b, _) in c {
            let Some(d) = sp.code.behaviours[b.index()].ders[vi] else {
                rate = None;
                break;
            };
            let mut r: Option<Interval> = None;
            let (flow_leaves, cover) = leaves_cover(sp, &[Step::Inv(b), Step::Flows(b)], budget);
            flowing.push((b, cover));
            for bx in flow_leaves {
                // A rate over some of the leaves bounds nothing: the bounds found so far.
                if sp.out_of_time() {
                    cx.report.claims.extend(best_claims);
                    return best;
                }
                let mut f = sp.interval_frame(&sp.over_reals(&bx));
                let _ = interp::run(
                    sp.code.behaviours[b.index()].flows.ops(),
                    &mut f,
                    &mut Proving::default(),
                );
                let v = f[d.slot as usize];
                r = Some(r.map_or(v, |o| o.hull(v)));
            }
            let Some(r) = r else { continue };
            rate = Some(rate.map_or(r, |o| o.hull(r)));
        }
        let Some(rate) = rate else { continue };
        // One way: a behaviour where it holds still only slows the travel (`z := 5` … `z < 4`
        // with z' = 0 on the way and -1 after); but it must move somewhere.
        if rate.maybe_nonfinite() || (rate.lo < 0.0 && rate.hi > 0.0) || rate.mag() == 0.0 {
            continue;
        }
        let up = rate.hi > 0.0;
        let fastest = rate.mag();
        let rate_claims: Vec<Claim> = flowing
            .into_iter()
            .map(|(b, cover)| {
                claim(
                    Kind::ClockRate,
                    model.behaviours[b.index()].name_span,
                    Question::Bounded(
                        vec![Step::Inv(b), Step::Flows(b)],
                        Quantity::Der(b, VarId(vi as u32)),
                        [rate.lo, rate.hi],
                    ),
                    Vec::new(),
                    cover,
                )
            })
            .collect();
        // The edges of the cycle whose guard cannot hold until v has moved D from k.
        for &(b, e) in c {
            // Up to what the horizon's flow or the variable's domain allows, to 2⁻²⁰ of it.
            let room = if up {
                sp.base[slot as usize].hi - k
            } else {
                k - sp.base[slot as usize].lo
            };
            let (mut lo, mut hi) = (0.0, room.min(fastest * cx.options.horizon_s));
            let mut travel_proof = None;
            for _ in 0..20 {
                let d = 0.5 * (lo + hi);
                let mut bx = sp.base.clone();
                let near = if up {
                    Interval::new(k, k + d)
                } else {
                    Interval::new(k - d, k)
                };
                let Some(m) = bx[slot as usize].meet(near) else {
                    break;
                };
                bx[slot as usize] = Interval::new(m.lo, m.hi);
                cx.count_search();
                if sp.search(
                    &[Step::Inv(b), Step::Guard(e, true)],
                    &bx,
                    budget / 4,
                    0,
                    rng,
                ) == Found::Never
                {
                    lo = d;
                    travel_proof = Some(((slot as usize, [m.lo, m.hi]), sp.take_cover()));
                } else {
                    hi = d;
                }
            }
            // The bisection's box is closed at k + d: the guard is false for travel < lo.
            let t = lo / fastest;
            if lo > 0.0 && best.as_ref().is_none_or(|(b, _)| t > *b) {
                let Some((within, boxes)) = travel_proof else {
                    continue;
                };
                best_claims = vec![
                    reset_claim.clone(),
                    claim(
                        Kind::ClockTravel,
                        model.edges[e.index()].span,
                        Question::Empty(vec![Step::Inv(b), Step::Guard(e, true)]),
                        vec![within],
                        boxes,
                    ),
                ];
                best_claims.extend(rate_claims.iter().cloned());
                best = Some((
                    t,
                    DwellBound::Clock {
                        variable: var.name.clone(),
                        reset: model.edge_label(reset),
                        value: k,
                        edge: model.edge_label(e),
                        travel: lo,
                        rate_per_s: fastest,
                    },
                ));
            }
        }
    }
    cx.report.claims.extend(best_claims);
    best
}

/// Whether cycle `c` can fire at one instant without end.
enum Instant {
    /// Right after the first edge fires, and the edges of the list after it in turn, the last
    /// one's guard cannot hold (proved).
    TakesTime(EdgeId, Vec<EdgeId>, EdgeId),
    /// A point where every guard holds in turn, resets applied, for 64 jumps.
    Witness(Vec<f64>),
    /// No witness, and the first edge pair that cannot fire at one instant inside the sample
    /// boxes is not proved so over the whole domain: the slots it read.
    Sampled(EdgeId, EdgeId, Vec<bool>),
    /// Neither within the budget.
    Undecided,
}

fn instantaneous(sp: &Space, cx: &mut Ctx, rng: &mut Rng, c: &Cycle) -> Instant {
    let budget = cx.options.budget;
    let k = c.len();
    let mut sampled = None;
    for i in 0..k {
        let (b, e) = c[i];
        let (_, e2) = c[(i + 1) % k];
        let pred = [
            Step::Inv(b),
            Step::Guard(e, true),
            Step::Jump(e),
            Step::Guard(e2, true),
        ];
        cx.count_search();
        match sp.search(&pred, &sp.base, budget, 0, rng) {
            Found::Never => {
                let span = sp.model.edges[e2.index()].span;
                cx.claim(
                    sp,
                    Kind::CycleTakesTime,
                    span,
                    Question::Empty(pred.to_vec()),
                    Vec::new(),
                );
                return Instant::TakesTime(e, Vec::new(), e2);
            }
            Found::Sampled if sampled.is_none() => sampled = Some((e, e2, sp.relevant(&pred))),
            _ => {}
        }
    }
    // Longer stretches of the round, up to the whole of it and back to the first guard: a
    // reset whose value a guard further on excludes (`lag := -1` … `lag >= 1`, with an edge
    // between that does not touch it).
    for len in 3..=k + 1 {
        for i in 0..k {
            let (b, e) = c[i];
            let mut pred = vec![Step::Inv(b)];
            let mut between = Vec::new();
            for j in 0..len {
                let ej = c[(i + j) % k].1;
                pred.push(Step::Guard(ej, true));
                if j + 1 < len {
                    pred.push(Step::Jump(ej));
                    if j > 0 {
                        between.push(ej);
                    }
                }
            }
            let last = c[(i + len - 1) % k].1;
            cx.count_search();
            if sp.search(&pred, &sp.base, budget, 0, rng) == Found::Never {
                let span = sp.model.edges[last.index()].span;
                cx.claim(
                    sp,
                    Kind::CycleTakesTime,
                    span,
                    Question::Empty(pred),
                    Vec::new(),
                );
                return Instant::TakesTime(e, between, last);
            }
            if sp.out_of_time() {
                break;
            }
        }
    }
    let mut pred = vec![Step::Inv(c[0].0)];
    for &(_, e) in c {
        pred.push(Step::Guard(e, true));
        pred.push(Step::Jump(e));
    }
    pred.push(Step::Guard(c[0].1, true));
    cx.count_search();
    let start = c[0].0;
    let replay = |x: &[f64]| {
        let mut f = sp.point_frame(x);
        let mut b = start;
        for _ in 0..64 {
            match sp.first_enabled(b, &mut f) {
                Some(Some(e)) => {
                    if sp.code.edges[e.index()].resets.run(&mut f).is_err() {
                        return false;
                    }
                    f[sp.code.layout.dwell as usize] = 0.0;
                    if sp.code.entry_capture.run(&mut f).is_err() {
                        return false;
                    }
                    b = sp.model.edges[e.index()].target;
                }
                _ => return false,
            }
        }
        true
    };
    let mut found = sp.search_with(&pred, &sp.base, budget, cx.options.samples, rng, replay);
    if !matches!(found, Found::Witness(_)) && !sp.out_of_time() {
        // Where the guards hold together only on the edge of the domain (the water tanks,
        // both empty: x1 = x2 = 0, a corner of their ranges), the corners of the boxes.
        found = sp.search_to_the_edges_with(&pred, &sp.base, budget, 0, rng, replay);
    }
    match found {
        Found::Witness(x) => Instant::Witness(x),
        _ => match sampled {
            Some((e, e2, reads)) => Instant::Sampled(e, e2, reads),
            None => Instant::Undecided,
        },
    }
}

fn run_options(cx: &Ctx) -> exec::Options {
    exec::Options {
        dt_s: cx.options.dt_s,
        until_s: cx.options.horizon_s,
        chatter: exec::ChatterOptions {
            action: DetectorAction::Warn,
            ..Default::default()
        },
        zeno: exec::ZenoOptions {
            action: DetectorAction::Stop,
            max_period: MAX_LEN,
            ..Default::default()
        },
        // The checker's runs look for accumulations: a stall only warns.
        stall: exec::StallOptions {
            action: DetectorAction::Warn,
            ..Default::default()
        },
        ..Default::default()
    }
}

pub fn analyse(
    sp: &Space,
    live: &Live,
    chattering: &chatter::Chattering,
    cx: &mut Ctx,
    rng: &mut Rng,
) {
    let model = sp.model;
    let all = cycles(sp, live);
    let mut reported: Vec<Vec<EdgeId>> = Vec::new();
    let mut initial_run: Option<(Summary, confirm::WitnessRun)> = None;
    let mut k = 0;
    for c in &all {
        let names = cycle_names(sp, c);
        let text = names.join(" -> ");
        let first = &model.edges[c[0].1.index()];
        // Instantaneous cycles. One witnessed answers the Zeno question too (infinitely many
        // switches at one instant); a run from the initial state may still show the switching
        // times accumulate on the way there (the water tanks, whose accumulation point is the
        // instantaneous cycle's witness), which is reported as well.
        let mut instant = false;
        match instantaneous(sp, cx, rng, c) {
            Instant::TakesTime(e, between, next) => cx.record(
                Search::new(Code::InstantaneousCycle, first.span, Standing::Proved, &text)
                    .with_certificate(Certificate::CycleTakesTime {
                        cycle: names.clone(),
                        first: model.edge_label(e),
                        between: between.iter().map(|&b| model.edge_label(b)).collect(),
                        next: model.edge_label(next),
                    }),
            ),
            Instant::Sampled(e, next, reads) => cx.record(
                Search::new(
                    Code::InstantaneousCycle,
                    first.span,
                    Standing::Sampled,
                    format!(
                        "{text}: right after `{}` fires, the guard of `{}` cannot hold",
                        model.edge_label(e),
                        model.edge_label(next)
                    ),
                )
                .with_sampled(sp.sampled_ranges(&reads)),
            ),
            Instant::Undecided => cx.record(Search::new(
                Code::InstantaneousCycle,
                first.span,
                Standing::Undecided,
                format!("{text}: no two consecutive guards proved exclusive, and no point found where every guard holds in turn"),
            )),
            Instant::Witness(x) => {
                k += 1;
                let (summary, run) = confirm::run_from(
                    sp,
                    &x,
                    c[0].0,
                    run_options(cx),
                    format!("instantaneous-cycle-{k}"),
                );
                cx.report.runs.push(run);
                let result = match &summary.end {
                    End::Error(e @ exec::ExecError::InstantaneousCycle { .. }) => RunResult {
                        confirmed: true,
                        end: RunEnd::Error(e.code()),
                        switches: summary.events,
                        window_s: None,
                        last_switch_t_s: None,
                        t_end_s: summary.t_end_s,
                    },
                    _ => confirm::unconfirmed(&summary),
                };
                let guards: Vec<Step> = c.iter().map(|&(_, e)| Step::Guard(e, true)).collect();
                let reads = sp.relevant(&guards);
                cx.push(
                    Diagnostic::error(
                        Code::InstantaneousCycle,
                        first.span,
                        format!("the cycle {text} can fire at one instant, without end"),
                    )
                    .with_label("first edge of the cycle")
                    .with_witness(Witness {
                        run: Some(Confirmation::Run(result)),
                        ..sp.witness(&x, Some(c[0].0), Some(&reads))
                    })
                    .with_note(
                        "this is the extreme Zeno behaviour: infinitely many switches at one instant",
                    )
                    .with_standing(
                        Standing::Witnessed,
                        "every guard holds in turn, resets applied, for 64 jumps",
                    ),
                );
                instant = true;
            }
        }
        // Certificates, where no instantaneous cycle rules them out. The clock argument first:
        // it bounds a whole round; then one behaviour's dwell.
        let n = c.len();
        let mut cert = if instant {
            None
        } else {
            clock_bound(sp, cx, rng, c)
        };
        for i in 0..n {
            if cert.is_some() || instant {
                break;
            }
            let (a, cin) = c[i];
            let cout = c[(i + 1) % n].1;
            cert = min_dwell(sp, cx, rng, a, cin, cout);
        }
        if let Some((tau, dwell)) = cert {
            cx.record(
                Search::new(Code::Zeno, first.span, Standing::Proved, &text).with_certificate(
                    Certificate::NonZeno {
                        cycle: names.clone(),
                        min_round_s: tau,
                        dwell,
                    },
                ),
            );
            continue;
        }
        // A cycle that a behaviour, once entered by its edge, is never left by the next.
        let once = (0..n).find_map(|i| {
            if instant {
                return None;
            }
            let (a, cin) = c[i];
            let cout = c[(i + 1) % n].1;
            never_left(sp, cx, a, cin, cout, &sp.base).map(|claims| (i, claims))
        });
        if let Some((i, claims)) = once {
            cx.report.claims.extend(claims);
            let (cin, cout) = (c[i].1, c[(i + 1) % n].1);
            cx.record(
                Search::new(Code::Zeno, first.span, Standing::Proved, &text).with_certificate(
                    Certificate::OnceAtMost {
                        cycle: names.clone(),
                        entry: model.edge_label(cin),
                        edge: model.edge_label(cout),
                        behaviour: model.behaviours[model.edges[cin.index()].target.index()]
                            .name
                            .clone(),
                    },
                ),
            );
            continue;
        }
        // Or so by cases on a value the cycle keeps.
        if let Some((var, parts, claims)) = (!instant).then(|| once_by_cases(sp, cx, c)).flatten() {
            cx.report.claims.extend(claims);
            let cases = parts
                .iter()
                .map(|&([lo, hi], i)| {
                    let (cin, cout) = (c[i].1, c[(i + 1) % n].1);
                    OnceCase {
                        lo,
                        hi,
                        entry: model.edge_label(cin),
                        edge: model.edge_label(cout),
                        behaviour: model.behaviours[model.edges[cin.index()].target.index()]
                            .name
                            .clone(),
                    }
                })
                .collect();
            cx.record(
                Search::new(Code::Zeno, first.span, Standing::Proved, &text).with_certificate(
                    Certificate::OnceAtMostByCases {
                        cycle: names.clone(),
                        variable: model.vars[var.index()].name.clone(),
                        cases,
                    },
                ),
            );
            continue;
        }
        // Chattering pairs are reported as chattering; so is a cycle through the three
        // behaviours of a corner found chattering whose every edge is one of their pairs'
        // (its rounds are the switches into the corner, which the corner's witness shows).
        let edges: Vec<EdgeId> = c.iter().map(|x| x.1).collect();
        let pairs = &chattering.pairs;
        if pairs
            .iter()
            .any(|p| edges.iter().all(|e| *e == p.2 || *e == p.3))
        {
            continue;
        }
        let in_pairs = edges
            .iter()
            .all(|e| pairs.iter().any(|p| *e == p.2 || *e == p.3));
        if in_pairs && (chattering.corners.iter()).any(|k| c.iter().all(|(b, _)| k.contains(b))) {
            continue;
        }
        // A run that may show contraction. It holds an input whose port declares no motion,
        // which the plant need not do: what it shows would rest on that.
        let undeclared = confirm::undeclared_inputs(sp);
        if !undeclared.is_empty() {
            if instant {
                continue;
            }
            cx.record(Search::new(
                Code::Zeno,
                first.span,
                Standing::Undecided,
                format!(
                    "{text}: no run can show contraction: it would hold {}, whose motion {} does not declare",
                    undeclared
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    model.ports.plant()
                ),
            ));
            continue;
        }
        let contains_initial = c.iter().any(|(b, _)| *b == model.initial);
        let summary = if contains_initial {
            if initial_run.is_none() {
                let x = initial_state(sp, rng);
                initial_run = x.map(|x| {
                    confirm::run_from(
                        sp,
                        &x,
                        model.initial,
                        run_options(cx),
                        "zeno-initial".into(),
                    )
                });
            }
            initial_run.clone()
        } else {
            cx.count_search();
            match sp.search(
                &[Step::Inv(c[0].0), Step::Flows(c[0].0)],
                &sp.base,
                cx.options.budget / 4,
                cx.options.samples,
                rng,
            ) {
                Found::Witness(x) => Some(confirm::run_from(
                    sp,
                    &x,
                    c[0].0,
                    run_options(cx),
                    format!("zeno-{}", k + 1),
                )),
                _ => None,
            }
        };
        let Some((summary, run)) = summary else {
            if instant {
                continue;
            }
            cx.record(Search::new(
                Code::Zeno,
                first.span,
                Standing::Undecided,
                format!("{text}: no start point for a run"),
            ));
            continue;
        };
        match &summary.end {
            End::Zeno(z) if z.edges.iter().all(|e| edges.contains(e)) => {
                if reported.iter().any(|r| r == &z.edges) {
                    continue;
                }
                reported.push(z.edges.clone());
                k += 1;
                let mut run = run;
                run.name = format!("zeno-{k}");
                let mut witness = match &run.last {
                    Some(last) => Witness {
                        t_s: Some(last.t_s),
                        ..sp.witness(&last.state, Some(last.behaviour), None)
                    },
                    None => Witness::default(),
                };
                cx.report.runs.push(run);
                witness.accumulation = Some(Accumulation {
                    t_s: z.accumulation_t_s,
                    ratio: z.ratio,
                    period: z.period,
                });
                witness.run = Some(Confirmation::Run(RunResult {
                    confirmed: true,
                    end: RunEnd::Zeno,
                    switches: u64::from(z.events),
                    window_s: None,
                    last_switch_t_s: Some(z.last_t_s),
                    t_end_s: summary.t_end_s,
                }));
                cx.push(
                    Diagnostic::warning(
                        Code::Zeno,
                        first.span,
                        format!(
                            "the switching times of {text} accumulate at t ≈ {} s: {} {} times the one before",
                            fmt_num(z.accumulation_t_s),
                            if z.period == 1 {
                                "each interval between switches is".to_string()
                            } else {
                                format!("each round of {} switches takes", z.period)
                            },
                            fmt_num(z.ratio)
                        ),
                    )
                    .with_label("on this cycle")
                    .with_witness(witness)
                    .with_standing(
                        Standing::Witnessed,
                        "a run whose rounds of the cycle shrink geometrically",
                    )
                    .with_help("bound the number of switches (a minimum dwell, a reset that ends the cycle)"),
                );
            }
            _ if instant => {}
            _ => cx.record(Search::new(
                Code::Zeno,
                first.span,
                Standing::Undecided,
                format!(
                    "{text}: no certificate, and a run of {} s shows no accumulation ({} switches{})",
                    fmt_num(summary.t_end_s),
                    summary.events,
                    match summary.end {
                        End::Interrupted if summary.events >= confirm::MAX_RUN_SWITCHES => {
                            ", where the checker stops a run: its switches may grow without end"
                        }
                        End::Interrupted => ", stopped by the time budget",
                        _ => "",
                    }
                ),
            )),
        }
    }
}

/// The declared initial state, with inputs sampled from their ranges.
fn initial_state(sp: &Space, rng: &mut Rng) -> Option<Vec<f64>> {
    let x = sp.sample(rng);
    let mut f = sp.point_frame(&x);
    sp.code.var_init.run(&mut f).ok()?;
    sp.code.initial_resets.run(&mut f).ok()?;
    Some(f[..sp.state_len].to_vec())
}
