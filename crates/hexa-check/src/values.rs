//! `undefined-value` and `thin-fat-guard`.
//!
//! Undefined values: each program is searched over the domain where the executor runs it — a
//! behaviour's flows (outputs and `der`s) over its flow domain (ranges, invariant, no outgoing
//! guard), its guards and invariant over its ranges and invariant, an edge's resets where its
//! guard holds. A box where interval evaluation shows no operand can be non-finite is proved; a
//! point where the exact machine traps (0/0, x/0, ln or sqrt of a negative, ...) is a witness,
//! sampled, or solved for by Newton steps onto where an op's partiality column says it is
//! undefined (`targets`: the thin sets samples miss).
//!
//! Thin fat guards: for `a == b within d` in a guard tried from B, the band |a − b| < d is 2d
//! wide; B's flow changes a − b at most R per second (interval dual numbers over B's flow domain
//! near the band), so one step moves it at most R·dt. R·dt < 2d is proved safe; a point of the
//! band's edge where |d(a − b)/dt|·dt ≥ 2d is a witness that one step can jump the band.

use super::facts::{self, Facts, Prepared, Under};
use super::recheck::{Claim, Kind, Program, Quantity, Question};
use super::space::{fmt_num, Budget, Found, Proving, Rng, Space, Step};
use super::zeno::leaves_cover;
use super::Ctx;
use hexa_core::interp::{self, Dual};
use hexa_core::interval::{Interval, Tri};
use hexa_core::ir::vm::{Op, Trap};
use hexa_core::ir::Code;
use hexa_core::ops::{Domain, Relation, Where};
use hexa_core::sema::model::*;
use hexa_diag::finding::BandStep;
use hexa_diag::{self as diag, Certificate, Diagnostic, Search, Standing, Witness};
use hexa_exec::surface;

/// Searches for a point of `pred` where `code` traps; `Never` when interval evaluation shows it
/// cannot. With the outcome, the trap (of the witness; else at the first site that interval
/// evaluation could not clear).
fn find_trap(
    sp: &Space,
    pred: &[Step],
    code: &Code,
    budget: Budget,
    rng: &mut Rng,
) -> (Found, Option<Trap>) {
    let relevant = trap_slots(sp, pred, code);
    let mut first_site = None;
    let mut witness_site = None;
    // The facts the domain gives (`facts`) decide traps that only a compared value's
    // undefinedness made possible.
    let target = Prepared::new(&sp.numbering, code);
    let found = sp.find(
        &sp.base,
        &relevant,
        budget,
        rng,
        None,
        &mut |bx| {
            let mut f = sp.interval_frame(bx);
            let mut facts = Facts::default();
            if sp.eval_box_facts(pred, &mut f, &mut facts) == Tri::False {
                return Tri::False;
            }
            let f = sp.interval_frame(bx);
            let Some(site) = facts::may_trap(&target, &f, &facts) else {
                return Tri::False;
            };
            first_site = first_site.or(Some(site));
            Tri::Unknown
        },
        &mut |x| {
            let mut f = sp.point_frame(x);
            if sp.eval_point_frame(pred, &mut f) != Some(true) {
                return false;
            }
            witness_site = code.run(&mut f).err();
            witness_site.is_some()
        },
    );
    match found {
        Found::Witness(x) => (Found::Witness(x), witness_site),
        Found::Never => (Found::Never, None),
        other => match solve_traps(sp, pred, code, budget.samples, rng) {
            Some((x, trap)) => (Found::Witness(x), Some(trap)),
            None => (other, first_site.map(Trap::new)),
        },
    }
}

/// One equation of a thin set: the value of slot `a`, less that of `b` where given, is 0, or
/// (`below`) negative.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Equation {
    a: u32,
    b: Option<u32>,
    below: bool,
}

impl Equation {
    fn zero(a: u32) -> Equation {
        Equation {
            a,
            b: None,
            below: false,
        }
    }
}

/// Where an op of `code` can be undefined at a single point or on a thin set, which samples
/// miss, as equations for Newton steps: each case of each op's partiality column
/// (`Op::undefined`: a divisor's zero, a vector's zero, a negative `sqrt` argument, an `ln`
/// argument at 0, `clamp`'s lo above hi, `line_dist`'s a = b, `limit`'s cases, …). A real that
/// is a norm (or a distance) is 0 where its vector is (its points are equal), which Newton steps
/// reach and the kink of the norm at 0 hides. A condition that holds on an open set (a
/// fraction) needs no equation; a case with none is left to the samples.
fn targets(code: &Code) -> Vec<Vec<Equation>> {
    let writer = |slot: u32| {
        code.ops()
            .iter()
            .find(|op| op.writes().is_some_and(|(d, _)| d == slot))
    };
    let vector_zero = |a: u32, b: Option<u32>| {
        let c = |k: u32| Equation {
            a: a + k,
            b: b.map(|b| b + k),
            below: false,
        };
        vec![c(0), c(1)]
    };
    let zero = |x: u32| match writer(x) {
        Some(&Op::Norm(_, v)) => vector_zero(v, None),
        Some(&Op::Dist(_, p, q)) => vector_zero(p, Some(q)),
        _ => vec![Equation::zero(x)],
    };
    let mut t = Vec::new();
    for op in code.ops() {
        for case in op.undefined().cases() {
            let mut eqs = Vec::new();
            for &w in case {
                match w {
                    Where::Zero(x) | Where::NonPositive(x) => eqs.extend(zero(x)),
                    Where::Negative(x) => eqs.push(Equation {
                        below: true,
                        ..Equation::zero(x)
                    }),
                    Where::Fraction(_) => {}
                    Where::ZeroVec(v) => eqs.extend(vector_zero(v, None)),
                    Where::Equal(p, q) => eqs.extend(vector_zero(p, Some(q))),
                    // lo > hi: hi − lo below 0.
                    Where::Above(lo, hi) => eqs.push(Equation {
                        a: hi,
                        b: Some(lo),
                        below: true,
                    }),
                }
            }
            if !eqs.is_empty() && !t.contains(&eqs) {
                t.push(eqs);
            }
        }
    }
    t
}

/// Runs every op of `code` (no jumps: its arithmetic is the same on every path) on dual
/// numbers, for a value and its derivative along one slot.
struct Through;

impl interp::Hooks<Dual<f64>> for Through {
    fn decide(&mut self, _: usize, _: interp::Cmp, _: Dual<f64>, _: f64) -> Tri {
        Tri::Unknown
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

/// The value of the equation's left side after `code` at `x`, and its derivative along each
/// free slot (by dual numbers; NaN or infinite at a kink, such as a norm's at 0); `None` where
/// the value is not finite.
fn value_and_gradient(sp: &Space, code: &Code, x: &[f64], eq: Equation) -> Option<(f64, Vec<f64>)> {
    let mut frame = vec![Dual::new(0.0, 0.0); sp.code.frame_len];
    let mut value = None;
    let mut grad = vec![0.0; sp.state_len];
    for &s in &sp.free {
        if sp.boolean[s] {
            continue;
        }
        for (k, v) in frame[..sp.state_len].iter_mut().enumerate() {
            *v = Dual::new(x[k], if k == s { 1.0 } else { 0.0 });
        }
        let _ = interp::run(code.ops(), &mut frame, &mut Through);
        let mut r = frame[eq.a as usize];
        if let Some(b) = eq.b {
            r = r.sub(frame[b as usize]);
        }
        if !r.v.is_finite() {
            return None;
        }
        value = Some(r.v);
        grad[s] = r.d;
    }
    value.map(|v| (v, grad))
}

/// Newton steps on one slot at a time (the one the value depends on most, among those `moved`
/// leaves free), from `x`, until the equation's value is exactly 0; then, for `below`, one step
/// past it. Moving one slot makes a difference of two slots exactly 0 within two steps
/// (Sterbenz), where a step along the whole gradient would stop an ulp short. Whether it holds
/// at the end; the slot moved last is added to `moved`, for the next equation to leave alone.
fn newton(sp: &Space, code: &Code, x: &mut [f64], eq: Equation, moved: &mut Vec<usize>) -> bool {
    const STEPS: usize = 12;
    let mut last = None;
    for step in 0..=STEPS {
        let Some((g, grad)) = value_and_gradient(sp, code, x, eq) else {
            return false;
        };
        if (g == 0.0 && !eq.below) || (g < 0.0 && eq.below) {
            moved.extend(last);
            return true;
        }
        if step == STEPS {
            return false;
        }
        let Some((s, d)) = grad
            .iter()
            .enumerate()
            .filter(|(s, d)| d.is_finite() && **d != 0.0 && !moved.contains(s))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map(|(s, d)| (s, *d))
        else {
            return false;
        };
        if g == 0.0 {
            // Just past the zero, on the negative side.
            let h = (x[s].abs() * 1e-9).max(1e-9);
            x[s] -= h * d.signum();
        } else {
            x[s] -= g / d;
        }
        last = Some(s);
        if !sp.base[s].contains(x[s]) {
            return false;
        }
    }
    false
}

/// A point of `pred` where `code` traps at one of its `targets`, by Newton steps from a few
/// sampled points: the witness of an undefined value at a point that sampling does not land
/// on (`u_oa` of the navigation automaton, 0/0 at `p = obstacle`).
fn solve_traps(
    sp: &Space,
    pred: &[Step],
    code: &Code,
    samples: usize,
    rng: &mut Rng,
) -> Option<(Vec<f64>, Trap)> {
    let targets = targets(code);
    if targets.is_empty() {
        return None;
    }
    for _ in 0..samples.min(8) {
        let x0 = sp.sample(rng);
        for t in &targets {
            if sp.out_of_time() {
                return None;
            }
            // The equations in turn, each by a slot the ones before did not move.
            let mut x = x0.clone();
            let mut moved = Vec::new();
            if !t.iter().all(|&eq| newton(sp, code, &mut x, eq, &mut moved)) {
                continue;
            }
            let mut f = sp.point_frame(&x);
            if sp.eval_point_frame(pred, &mut f) != Some(true) {
                continue;
            }
            if let Err(trap) = code.run(&mut f) {
                return Some((x, trap));
            }
        }
    }
    None
}

/// The state slots a trap search over `pred` and `code` depends on.
fn trap_slots(sp: &Space, pred: &[Step], code: &Code) -> Vec<bool> {
    let mut relevant = sp.relevant(pred);
    super::space::mark_reads(code, &mut relevant);
    relevant
}

fn site_text(sp: &Space, site: u32) -> String {
    sp.code.sites[site as usize].context.describe(sp.model)
}

/// Where an undecided search of behaviour `b` points: the trap it could not clear, else the
/// behaviour's name.
fn search_span(sp: &Space, b: BehaviourId, trap: Option<Trap>) -> hexa_syntax::ast::Span {
    trap.map_or(sp.model.behaviours[b.index()].name_span, |t| {
        sp.code.sites[t.at as usize].span
    })
}

fn undefined(sp: &Space, cx: &mut Ctx, rng: &mut Rng) {
    let model = sp.model;
    let mut seen_sites: Vec<Trap> = Vec::new();
    for bi in 0..model.behaviours.len() {
        let b = BehaviourId(bi as u32);
        let cb = &sp.code.behaviours[bi];
        let mut jobs: Vec<(Vec<Step>, &Code, String, Program)> = vec![
            (
                vec![Step::Inv(b), Step::Flows(b)],
                &cb.flows,
                "its flow domain".into(),
                Program::Flows(b),
            ),
            (
                vec![Step::Inv(b)],
                &cb.guards,
                "the domain where its edges are tried".into(),
                Program::Guards(b),
            ),
        ];
        for &e in &cb.edges {
            let ce = &sp.code.edges[e.index()];
            if !ce.resets.ops().is_empty() {
                jobs.push((
                    vec![Step::Inv(b), Step::Guard(e, true)],
                    &ce.resets,
                    format!("where `{}` fires", model.edge_label(e)),
                    Program::Resets(e),
                ));
            }
        }
        for (pred, code, domain, program) in jobs {
            cx.count_search();
            let budget = Budget {
                boxes: cx.options.budget,
                samples: cx.options.samples,
                corners: false,
            };
            let (found, site) = find_trap(sp, &pred, code, budget, rng);
            match (found, site) {
                (Found::Witness(x), Some(trap)) => {
                    if seen_sites.contains(&trap) {
                        continue;
                    }
                    seen_sites.push(trap);
                    let span = sp.code.sites[trap.at as usize].span;
                    let reads = trap_slots(sp, &pred, code);
                    cx.push(
                        Diagnostic::warning(
                            diag::Code::UndefinedValue,
                            span,
                            format!(
                                "{} can be NaN or infinite in `{}`, {domain}",
                                site_text(sp, trap.site),
                                model.behaviours[bi].name
                            ),
                        )
                        .with_label("not a finite number here")
                        .with_witness(sp.witness(&x, Some(b), Some(&reads)))
                        .with_standing(
                            Standing::Witnessed,
                            "the compiled code traps at this point, in the behaviour's domain; \
                             reachability not established",
                        )
                        .with_help(format!(
                            "if a run cannot get there, say so: an invariant of `{}` that \
                             excludes the point, or an edge whose guard leaves before it",
                            model.behaviours[bi].name
                        )),
                    );
                }
                (Found::Never, _) => {
                    let span = model.behaviours[bi].name_span;
                    let q = Question::NoTrap(pred, program);
                    cx.claim(sp, Kind::Defined, span, q, Vec::new());
                }
                (Found::Sampled, trap) => cx.record(
                    Search::new(
                        diag::Code::UndefinedValue,
                        search_span(sp, b, trap),
                        Standing::Sampled,
                        format!(
                            "`{}`, {domain}: {} is defined",
                            model.behaviours[bi].name,
                            trap.map_or("every value".to_string(), |t| site_text(sp, t.site)),
                        ),
                    )
                    .with_sampled(sp.sampled_ranges(&trap_slots(sp, &pred, code))),
                ),
                (_, trap) => cx.record(Search::new(
                    diag::Code::UndefinedValue,
                    search_span(sp, b, trap),
                    Standing::Undecided,
                    format!(
                        "`{}`, {domain}: {} may be undefined; no witness found",
                        model.behaviours[bi].name,
                        trap.map_or("a value".to_string(), |t| site_text(sp, t.site))
                    ),
                )),
            }
        }
    }
}

fn thin(sp: &Space, cx: &mut Ctx, rng: &mut Rng) {
    let model = sp.model;
    let dt = cx.options.dt_s;
    let mut done: Vec<(EdgeId, usize)> = Vec::new();
    for bi in 0..model.behaviours.len() {
        let b = BehaviourId(bi as u32);
        for &e in &sp.code.behaviours[bi].edges {
            let code = &sp.code.edges[e.index()].guard;
            for (pc, op) in code.ops().iter().enumerate() {
                // The bands: comparisons `within`, in any form.
                let Some(c) = op.comparison() else { continue };
                let (Relation::Within(width), site) = (c.relation, c.site) else {
                    continue;
                };
                if done.contains(&(e, pc)) {
                    continue;
                }
                let span = sp.code.sites[site as usize].span;
                let subject = format!(
                    "the band of `{}` in `{}`",
                    model.edge_label(e),
                    model.behaviours[bi].name
                );
                let out_of_time = |cx: &mut Ctx, done: &mut Vec<(EdgeId, usize)>| {
                    done.push((e, pc));
                    cx.record(Search::new(
                        diag::Code::ThinFatGuard,
                        span,
                        Standing::Undecided,
                        format!("{subject}: not decided: the analysis's time ran out"),
                    ));
                };
                if sp.out_of_time() {
                    out_of_time(cx, &mut done);
                    continue;
                }
                // The half width over the domain (usually a constant).
                let mut f = sp.interval_frame(&sp.base);
                let _ = interp::run(&code.ops()[..pc], &mut f, &mut Proving::default());
                let w = width.value(|s| f[s as usize]);
                if w.maybe_nonfinite() || w.lo <= 0.0 {
                    continue;
                }
                let band = 2.0 * w.lo;
                // Interval bound on the rate near the band.
                cx.count_search();
                let mut rate = Interval::point(0.0);
                let mut near_any = false;
                let near = [Step::Inv(b), Step::Flows(b), Step::Near(e, pc, -w.hi, band)];
                let mut cut = false;
                let (near_leaves, cover) = leaves_cover(sp, &near, cx.options.budget);
                for bx in near_leaves {
                    // A rate over some of the boxes bounds nothing.
                    if sp.out_of_time() {
                        cut = true;
                        break;
                    }
                    let mut f = sp.interval_frame(&bx);
                    let Some((dir, facts)) = sp.flow_box_facts(b, &near, &mut f) else {
                        continue;
                    };
                    let mut df: Vec<Dual<Interval>> = f
                        .iter()
                        .enumerate()
                        .map(|(i, v)| {
                            Dual::new(*v, dir.get(i).copied().unwrap_or(Interval::point(0.0)))
                        })
                        .collect();
                    let prepared = sp.prepared_guard(e);
                    let mut h = RateAt {
                        pc,
                        s: None,
                        under: Under::new(&facts, prepared.numbers()),
                    };
                    let _ = interp::run(code.ops(), &mut df, &mut h);
                    if let Some(s) = h.s {
                        // Only boxes within a band width of the band matter.
                        if s.v.lo <= band && s.v.hi >= -w.hi {
                            near_any = true;
                            rate = rate.hull(s.d.abs());
                        }
                    }
                }
                if cut {
                    out_of_time(cx, &mut done);
                    continue;
                }
                let proved = near_any && !rate.maybe_nonfinite() && rate.hi * dt < band;
                if proved || !near_any {
                    done.push((e, pc));
                    let r = if near_any { rate.hi } else { 0.0 };
                    cx.report.claims.push(Claim {
                        kind: Kind::BandRate,
                        span,
                        question: Question::Bounded(
                            near.to_vec(),
                            Quantity::Rate(b, e, pc),
                            [-r, r],
                        ),
                        within: Vec::new(),
                        over_reals: true,
                        shifted: sp.shifted().to_vec(),
                        boxes: cover,
                    });
                    cx.record(
                        Search::new(diag::Code::ThinFatGuard, span, Standing::Proved, subject)
                            .with_certificate(Certificate::BandHolds {
                                band,
                                max_step: rate.hi * dt,
                                dt_s: dt,
                            }),
                    );
                    continue;
                }
                // A witness: a point of the band's edge where the flow crosses it in one step.
                let mut witness = None;
                for _ in 0..cx.options.samples {
                    if sp.out_of_time() {
                        break;
                    }
                    let x0 = sp.sample(rng);
                    let Some(x) = super::space::repair::project(sp, code, pc, &x0) else {
                        continue;
                    };
                    if sp.eval_point(&[Step::Inv(b)], &x) != Some(true) {
                        continue;
                    }
                    let mut f = sp.point_frame(&x);
                    let Some(dir) = sp.flow_point(b, &mut f) else {
                        continue;
                    };
                    // In the flow domain an instant before (on the band's edge itself the
                    // guard may hold by a rounding).
                    let back: Vec<f64> = dir.iter().map(|v| -v).collect();
                    if surface::first_along(&sp.dy, b, &f, &back) != Some(None) {
                        continue;
                    }
                    let Some((_, atoms)) = surface::germ(&sp.dy, code, 0, &f, &dir) else {
                        continue;
                    };
                    if let Some(a) = atoms.iter().find(|a| a.pc == pc) {
                        if a.ds.abs() * dt >= band {
                            witness = Some((x, a.ds.abs()));
                            break;
                        }
                    }
                }
                done.push((e, pc));
                match witness {
                    Some((x, r)) => cx.push(
                        Diagnostic::warning(
                            diag::Code::ThinFatGuard,
                            span,
                            format!(
                                "one step of {} s can jump over this band: it is {} wide, and the flow of `{}` moves it {} per second",
                                fmt_num(dt),
                                fmt_num(band),
                                model.behaviours[bi].name,
                                fmt_num(r)
                            ),
                        )
                        .with_label("thin band")
                        .with_witness(Witness {
                            band_step: Some(BandStep {
                                rate_per_s: r,
                                dt_s: dt,
                                band,
                            }),
                            ..sp.witness(&x, Some(b), None)
                        })
                        .with_standing(
                            Standing::Witnessed,
                            "a point on the band's edge, rate by dual numbers",
                        )
                        .with_help("widen the band (`within`) or take a smaller step"),
                    ),
                    None => cx.record(Search::new(
                        diag::Code::ThinFatGuard,
                        span,
                        Standing::Undecided,
                        format!(
                            "{subject}: rate bound {} per second ({} per step against a band of {}), no witness found",
                            fmt_num(rate.hi),
                            fmt_num(rate.hi * dt),
                            fmt_num(band)
                        ),
                    )),
                }
            }
        }
    }
}

/// Records the surface function (and its rate) of one comparison.
struct RateAt<'a> {
    pc: usize,
    s: Option<Dual<Interval>>,
    /// The facts of the domain, which narrow the values (`facts`).
    under: Under<'a>,
}

impl interp::Hooks<Dual<Interval>> for RateAt<'_> {
    fn wrote(&mut self, pc: usize, f: &mut [Dual<Interval>]) {
        self.under.wrote(pc, f);
    }
    fn decide(&mut self, pc: usize, cmp: interp::Cmp, s: Dual<Interval>, _: f64) -> Tri {
        if pc == self.pc {
            self.s = Some(match self.s {
                Some(o) => Dual::new(o.v.hull(s.v), o.d.hull(s.d)),
                None => s,
            });
        }
        cmp.on_interval(s.v)
    }
    fn trap(&mut self, _: usize, _: u32) -> bool {
        true
    }
}

pub fn analyse(sp: &Space, cx: &mut Ctx, rng: &mut Rng) {
    undefined(sp, cx, rng);
    thin(sp, cx, rng);
}
