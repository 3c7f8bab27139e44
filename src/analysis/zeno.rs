//! `zeno` and `instantaneous-cycle`: switching times that accumulate.
//!
//! The cycles of the graph of live edges are enumerated (at most `MAX_CYCLES`, of at most
//! `MAX_LEN` edges). For each cycle:
//! - *instantaneous*: if two consecutive edges cannot fire at one instant (the guard of the
//!   second cannot hold right after the first's resets; proved by interval search), the cycle
//!   takes time. Otherwise a point where every guard holds in turn, resets included, is searched
//!   for and replayed with the exact machine for `max_jumps` (64) jumps; the executor started there
//!   confirms it with its `instantaneous-cycle` error.
//! - *non-Zeno certificate*: a positive lower bound on the dwell in one behaviour of the cycle
//!   makes every round take that long. Two bounds: a timer guard (the guard is proved false for
//!   `dwell` below τ), and a hysteresis gap (right after entering, each comparison of the next
//!   guard has its surface function at distance ≥ g from zero, and along the flow it changes at
//!   most R per second — interval dual numbers — so it needs g/R seconds to switch).
//! - *contracting*: otherwise the executor runs (from the declared initial state when the cycle
//!   holds the initial behaviour, else from a point where the cycle's first behaviour flows) with
//!   its Zeno detector; a detection on the cycle's edges is a finding with the estimated
//!   accumulation time and the state near the accumulation point.

use super::chatter::{describe_end, Pair};
use super::confirm;
use super::interp::{self, Cmp, Dual, Hooks};
use super::interval::{Interval, Tri};
use super::space::{fmt_num, Found, Rng, Space, Step};
use super::{edges::Live, status_note, Ctx, Status};
use crate::diag::Diagnostic;
use crate::exec::{self, DetectorAction, End, Summary};
use crate::ir::vm::Op;
use crate::sema::model::*;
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

fn cycle_text(sp: &Space, c: &Cycle) -> String {
    let mut names: Vec<&str> = c
        .iter()
        .map(|(b, _)| sp.model.behaviours[b.index()].name.as_str())
        .collect();
    names.push(&sp.model.behaviours[c[0].0.index()].name);
    names.join(" -> ")
}

/// Records the hull of each comparison's surface function (and its derivative) by op index.
#[derive(Default)]
struct Hulls {
    s: HashMap<usize, Interval>,
}

impl Hooks<Interval> for Hulls {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Interval, _: f64) -> Tri {
        self.s.entry(pc).and_modify(|h| *h = h.hull(s)).or_insert(s);
        cmp.on_interval(s)
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

impl Hooks<Dual<Interval>> for Hulls {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Dual<Interval>, _: f64) -> Tri {
        self.s
            .entry(pc)
            .and_modify(|h| *h = h.hull(s.d))
            .or_insert(s.d);
        cmp.on_interval(s.v)
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

/// The boxes of a branch and bound over `pred` that are not proved empty (at most `budget`
/// evaluations; the undecided boxes left at the end are kept).
pub fn leaves(sp: &Space, pred: &[Step], budget: usize) -> Vec<Vec<Interval>> {
    let relevant = sp.relevant(pred);
    let mut queue = std::collections::VecDeque::from([sp.base.clone()]);
    let mut used = 0;
    let mut keep = Vec::new();
    while let Some(bx) = queue.pop_front() {
        used += 1;
        match sp.eval_box(pred, &bx) {
            Tri::False => continue,
            Tri::True => keep.push(bx),
            Tri::Unknown => {
                if used + queue.len() >= budget {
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
    keep
}

fn reads_dwell(sp: &Space, e: EdgeId) -> bool {
    let d = sp.code.layout.dwell;
    sp.code.edges[e.index()]
        .guard
        .ops
        .iter()
        .any(|op| match *op {
            Op::Copy(_, a) | Op::Neg(_, a) => a == d,
            Op::Branch(_, a, b, ..) | Op::BranchWithin(a, b, ..) => a == d || b == d,
            Op::Lt(_, a, b, ..)
            | Op::Le(_, a, b, ..)
            | Op::Gt(_, a, b, ..)
            | Op::Ge(_, a, b, ..)
            | Op::Add(_, a, b)
            | Op::Sub(_, a, b)
            | Op::Mul(_, a, b)
            | Op::Div(_, a, b) => a == d || b == d,
            _ => false,
        })
}

/// A lower bound on the time spent in the behaviour entered by `cin` (from `a`) before `cout` can fire,
/// with how it was obtained.
fn min_dwell(
    sp: &Space,
    cx: &mut Ctx,
    rng: &mut Rng,
    a: BehaviourId,
    cin: EdgeId,
    cout: EdgeId,
) -> Option<(f64, String)> {
    let b = sp.model.edges[cin.index()].target;
    let budget = cx.options.budget;
    // Timer: the guard cannot hold for dwell < τ.
    if reads_dwell(sp, cout) {
        let d = sp.code.layout.dwell as usize;
        let (mut lo, mut hi) = (0.0, cx.options.horizon_s);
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
            } else {
                hi = tau;
            }
        }
        if lo > 0.0 {
            return Some((
                lo,
                format!(
                    "the guard of `{}` is proved false while dwell < {} s",
                    sp.model.edge_label(cout),
                    fmt_num(lo)
                ),
            ));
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
    let code = &sp.code.edges[cout.index()].guard;
    let mut gaps = Hulls::default();
    for bx in leaves(sp, &entry_pred, budget) {
        let mut f = sp.interval_frame(&bx);
        if sp.eval_box_frame(&entry_pred, &mut f) == Tri::False {
            continue;
        }
        let _ = interp::run(&code.ops, &mut f, &mut gaps);
    }
    let mut rates = Hulls::default();
    for bx in leaves(sp, &[Step::Inv(b), Step::Flows(b)], budget) {
        let mut f = sp.interval_frame(&bx);
        let dir = sp.flow_box(b, &mut f);
        let mut df: Vec<Dual<Interval>> = f
            .iter()
            .enumerate()
            .map(|(i, v)| Dual::new(*v, dir.get(i).copied().unwrap_or(Interval::point(0.0))))
            .collect();
        let _ = interp::run(&code.ops, &mut df, &mut rates);
    }
    let atoms = super::surface::comparisons(code);
    let mut bound = f64::INFINITY;
    let mut why = String::new();
    for pc in atoms {
        let (Some(s), Some(r)) = (gaps.s.get(&pc), rates.s.get(&pc)) else {
            return None;
        };
        if s.nan || r.maybe_nonfinite() {
            return None;
        }
        let gap = if s.lo > 0.0 {
            s.lo
        } else if s.hi < 0.0 {
            -s.hi
        } else {
            0.0
        };
        let rate = r.mag();
        let t = if rate == 0.0 {
            f64::INFINITY
        } else {
            gap / rate
        };
        if t < bound {
            bound = t;
            why = format!(
                "right after `{}`, each comparison of the guard of `{}` is at least {} from its surface, which the flow of `{}` moves at most {} per second",
                sp.model.edge_label(cin),
                sp.model.edge_label(cout),
                fmt_num(gap),
                sp.model.behaviours[b.index()].name,
                fmt_num(rate)
            );
        }
    }
    (bound > 0.0 && bound.is_finite()).then_some((bound, why))
}

fn instantaneous(sp: &Space, cx: &mut Ctx, rng: &mut Rng, c: &Cycle) -> Result<(), Vec<f64>> {
    let budget = cx.options.budget;
    let k = c.len();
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
        if sp.search(&pred, &sp.base, budget, 0, rng) == Found::Never {
            return Ok(());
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
    match sp.search_with(&pred, &sp.base, budget, cx.options.samples, rng, replay) {
        Found::Witness(x) => Err(x),
        _ => Ok(()),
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
            ..Default::default()
        },
        ..Default::default()
    }
}

pub fn analyse(sp: &Space, live: &Live, pairs: &[Pair], cx: &mut Ctx, rng: &mut Rng) {
    let model = sp.model;
    let all = cycles(sp, live);
    let mut reported: Vec<Vec<EdgeId>> = Vec::new();
    let mut initial_run: Option<(Summary, confirm::WitnessRun)> = None;
    let mut k = 0;
    for c in &all {
        let text = cycle_text(sp, c);
        // Instantaneous cycles.
        if let Err(x) = instantaneous(sp, cx, rng, c) {
            k += 1;
            let (summary, run) = confirm::run_from(
                sp,
                &x,
                c[0].0,
                run_options(cx),
                format!("instantaneous-cycle-{k}"),
            );
            cx.report.runs.push(run);
            let confirmed = match &summary.end {
                End::Error(exec::ExecError::InstantaneousCycle { .. }) => {
                    "confirmed: the executor, started at the witness, stops with `instantaneous-cycle`".to_string()
                }
                other => format!("could not confirm: the run ended with {}", describe_end(other)),
            };
            let e = &model.edges[c[0].1.index()];
            cx.push(
                Diagnostic::error(
                    "instantaneous-cycle",
                    e.span,
                    format!("the cycle {text} can fire at one instant, without end"),
                )
                .with_label("first edge of the cycle")
                .with_note(format!(
                    "witness: {}",
                    sp.describe(&x, sp.io_slots().into_iter())
                ))
                .with_note(confirmed)
                .with_note(
                    "this is the extreme Zeno behaviour: infinitely many switches at one instant",
                )
                .with_note(status_note(
                    Status::Witnessed,
                    "every guard holds in turn, resets applied, for 64 jumps",
                )),
            );
            continue;
        }
        // Certificates.
        let n = c.len();
        let mut cert = None;
        for i in 0..n {
            let (a, cin) = c[i];
            let cout = c[(i + 1) % n].1;
            if let Some(b) = min_dwell(sp, cx, rng, a, cin, cout) {
                cert = Some(b);
                break;
            }
        }
        if let Some((tau, why)) = cert {
            cx.claim(
                "zeno",
                Status::Proved,
                format!(
                    "non-Zeno certificate for {text}: every round takes at least {} s ({why}), so at most T/{} switches happen in T s",
                    fmt_num(tau),
                    fmt_num(tau)
                ),
            );
            continue;
        }
        // Chattering pairs are reported as chattering.
        let edges: Vec<EdgeId> = c.iter().map(|x| x.1).collect();
        if pairs
            .iter()
            .any(|p| edges.iter().all(|e| *e == p.2 || *e == p.3))
        {
            continue;
        }
        // A run that may show contraction.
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
            cx.claim(
                "zeno",
                Status::Budget,
                format!("{text}: no start point for a run"),
            );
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
                let near = last_state(&run);
                cx.report.runs.push(run);
                let e = &model.edges[c[0].1.index()];
                cx.push(
                    Diagnostic::warning(
                        "zeno",
                        e.span,
                        format!(
                            "the switching times of {text} accumulate at t ≈ {} s: each interval between switches is {} times the one before",
                            fmt_num(z.accumulation_t_s),
                            fmt_num(z.ratio)
                        ),
                    )
                    .with_label("on this cycle")
                    .with_note(format!(
                        "confirmed: the executor's Zeno detector fired after {} switches, the last at t = {} s",
                        z.events,
                        fmt_num(z.last_t_s)
                    ))
                    .with_note(format!("state near the accumulation point: {near}"))
                    .with_note(status_note(
                        Status::Witnessed,
                        "a run whose switching intervals shrink geometrically",
                    ))
                    .with_help("bound the number of switches (a minimum dwell, a reset that ends the cycle)"),
                );
            }
            _ => cx.claim(
                "zeno",
                Status::Budget,
                format!(
                    "{text}: no certificate, and a run of {} s shows no accumulation ({} switches)",
                    fmt_num(summary.t_end_s),
                    summary.events
                ),
            ),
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

fn last_state(run: &confirm::WitnessRun) -> String {
    let Some(row) = run.rows.iter().rev().find(|r| r[2].is_empty()) else {
        return "unknown".into();
    };
    run.columns
        .iter()
        .zip(row)
        .skip(3)
        .map(|(c, v)| {
            let v: f64 = v.parse().unwrap_or(f64::NAN);
            format!("{c} = {}", fmt_num(v))
        })
        .collect::<Vec<_>>()
        .join(", ")
}
