//! `range-broken`: a variable's declared range (`in [lo, hi]`) is an assumption every proof over
//! the domain uses, so the file is held to it before anything rests on it.
//!
//! Induction over a run, with every declared range assumed to hold before the step: the initial
//! value lies in the range; each reset of the variable, where its edge fires, gives a value in
//! it; and at each point of the range's edge where a behaviour flows (its invariant holds and
//! none of its guards does: an edge fires instead elsewhere) the `der` of the component does not
//! point out (Nagumo's condition for the exact flow). A point where one fails is the finding,
//! checked with the exact machine; a range with no such point and no proof either is treated as
//! broken too. The induction assumed the broken ranges as well, so the check runs again with
//! them widened until no other range breaks. A broken range is assumed no more, so a witness
//! may lie outside it, beyond the sample box (`y := x` where x's range is broken and y's is
//! not), here and in every later analysis: a guard the run takes past a broken bound is
//! witnessed there, not left resting on the range. Where a reset's value or a rate is
//! undefined the run stops there, so only its defined values need stay inside.
//!
//! A broken range is no assumption: the rest of the analysis runs on a space whose domain for
//! that slot is every finite number (`Space::with_broken`), its range still the sample box, so
//! that a proof needing the range ends `Found::Sampled` and stands `Standing::Assumed`
//! (`assumed`). Inputs' ranges are the plant's promise, which the automaton cannot break: used
//! as declared.
//!
//! The condition is on the exact flow; a step of the executor's integration that overshoots a
//! bound the exact flow keeps is a matter of `dt`, reported by the run.

use super::space::{fmt_num, Budget, Found, Proving, Rng, Space, Step};
use super::Ctx;
use hexa_core::interp;
use hexa_core::interval::{Interval, Tri};
use hexa_core::ir::{Code as Program, Compiled};
use hexa_core::ops::{Op, Slot};
use hexa_core::sema::model::*;
use hexa_diag::{Code, Diagnostic, Search, Standing};
use hexa_syntax::ast::Span;

/// One declared range of a state slot: the variable, its component and bounds.
#[derive(Debug, Clone)]
struct Ranged {
    var: usize,
    slot: usize,
    lo: f64,
    hi: f64,
}

/// What must stay inside: the value of a slot after a program, or the sign of a `der`.
#[derive(Clone, Copy)]
enum Probe {
    /// The slot's value after the predicate (which ends with the jump) is outside [lo, hi].
    Value,
    /// Behaviour `b`'s `der` of the slot, read at `der`, points out of the face (`up`: the
    /// face at hi, the `der` positive).
    Rate {
        b: BehaviourId,
        der: usize,
        up: bool,
    },
}

fn ranged(sp: &Space) -> Vec<Ranged> {
    let mut out = Vec::new();
    for (vi, v) in sp.model.vars.iter().enumerate() {
        let slot = sp.code.layout.var[vi] as usize;
        match v.range {
            Some(Range::Real { lo, hi }) => out.push(Ranged {
                var: vi,
                slot,
                lo,
                hi,
            }),
            Some(Range::Vec2 { x, y }) => {
                for (k, [lo, hi]) in [x, y].into_iter().enumerate() {
                    out.push(Ranged {
                        var: vi,
                        slot: slot + k,
                        lo,
                        hi,
                    });
                }
            }
            None => {}
        }
    }
    out
}

/// Whether the probe says the point `f` (after the predicate ran on it) leaves the range.
fn out_at_point(sp: &Space, r: &Ranged, probe: Probe, f: &mut [f64]) -> bool {
    match probe {
        Probe::Value => {
            let v = f[r.slot];
            v.is_finite() && (v < r.lo || v > r.hi)
        }
        Probe::Rate { b, der, up } => {
            if sp.code.behaviours[b.index()].flows.run(f).is_err() {
                return false;
            }
            let d = f[der];
            d.is_finite() && if up { d > 0.0 } else { d < 0.0 }
        }
    }
}

/// The truth of "the probe leaves the range" over a box frame (after the predicate ran on it).
fn out_on_box(sp: &Space, r: &Ranged, probe: Probe, f: &mut [Interval]) -> Tri {
    // (every point leaves, no point does)
    let (out, kept) = match probe {
        Probe::Value => {
            let v = f[r.slot];
            (v.hi < r.lo || v.lo > r.hi, v.lo >= r.lo && v.hi <= r.hi)
        }
        Probe::Rate { b, der, up } => {
            let _ = interp::run(
                sp.code.behaviours[b.index()].flows.ops(),
                f,
                &mut Proving::default(),
            );
            let v = f[der];
            if up {
                (v.lo > 0.0, v.hi <= 0.0)
            } else {
                (v.hi < 0.0, v.lo >= 0.0)
            }
        }
    };
    let (nan, code, at) = match probe {
        Probe::Value => (f[r.slot].nan, None, r.slot),
        Probe::Rate { b, der, .. } => (f[der].nan, Some(&sp.code.behaviours[b.index()].flows), der),
    };
    // A rate undefined at every point of the box stops every run there.
    if nan && code.is_some_and(|c| undefined_throughout(c, f, at as Slot, c.ops().len(), 0)) {
        return Tri::False;
    }
    // Where the reset's value or the rate is undefined the run stops (no non-finite value
    // passes), so only the defined values, which the enclosure bounds, can leave the range.
    if kept {
        Tri::False
    } else if nan {
        Tri::Unknown
    } else if out {
        Tri::True
    } else {
        Tri::Unknown
    }
}

/// Whether the value `code` leaves in `slot` (as op `at` reads it) is undefined at every
/// point of the box whose frame after the program is `f`: its writer, on every path, is
/// undefined throughout its operands' enclosures (`interval::undefined_throughout`), or is
/// arithmetic that is NaN wherever an operand is, one operand undefined throughout.
fn undefined_throughout(code: &Program, f: &[Interval], slot: Slot, at: usize, depth: u32) -> bool {
    use super::facts::{last_writer, on_every_path, reads_kept};
    let Some(w) = last_writer(code, slot, at) else {
        return false;
    };
    let op = code.ops()[w];
    // Every path to `at` runs the writer, and its operands still hold in `f` what it read.
    if !on_every_path(code, w, at) || !reads_kept(code, w) || depth > 16 {
        return false;
    }
    if hexa_core::interval::undefined_throughout(&op.undefined(), f) {
        return true;
    }
    let nan_in_nan_out = matches!(
        op,
        Op::Add(..)
            | Op::Sub(..)
            | Op::Mul(..)
            | Op::Div(..)
            | Op::Neg(..)
            | Op::Abs(..)
            | Op::Sqrt(..)
            | Op::Exp(..)
            | Op::Ln(..)
            | Op::Sin(..)
            | Op::Cos(..)
            | Op::Tan(..)
            | Op::Copy(..)
    );
    nan_in_nan_out
        && (op.reads().iter()).any(|(s, _)| undefined_throughout(code, f, s, w, depth + 1))
}

/// Searches `start` for a point of `pred` where the probe leaves the range.
fn search(
    sp: &Space,
    cx: &mut Ctx,
    rng: &mut Rng,
    r: &Ranged,
    pred: &[Step],
    probe: Probe,
    start: &[Interval],
) -> Found {
    let mut relevant = sp.relevant(pred);
    if let Probe::Rate { b, .. } = probe {
        super::space::mark_reads(&sp.code.behaviours[b.index()].flows, &mut relevant);
    }
    relevant[r.slot] = true;
    cx.count_search();
    let budget = Budget {
        boxes: cx.options.budget,
        samples: cx.options.samples,
        corners: true,
    };
    sp.find(
        start,
        &relevant,
        budget,
        rng,
        Some(pred),
        &mut |bx| {
            let mut f = sp.interval_frame(bx);
            let t = sp.eval_box_frame(pred, &mut f);
            if t == Tri::False {
                return Tri::False;
            }
            t.and(out_on_box(sp, r, probe, &mut f))
        },
        &mut |x| {
            let mut f = sp.point_frame(x);
            sp.eval_point_frame(pred, &mut f) == Some(true) && out_at_point(sp, r, probe, &mut f)
        },
    )
}

/// The range of `r` as text: `[0, 1]`.
fn range_text(r: &Ranged) -> String {
    format!("[{}, {}]", fmt_num(r.lo), fmt_num(r.hi))
}

/// Checks every declared range of a variable not in `broken` (the slots already known broken,
/// widened in `sp`), assuming the others hold: how each ended, with its finding or search.
fn check(sp: &Space, cx: &mut Ctx, rng: &mut Rng, broken: &[bool]) -> Vec<Outcome> {
    let model = sp.model;
    let mut outcomes = Vec::new();
    for r in ranged(sp) {
        if broken[r.slot] {
            continue;
        }
        let var = &model.vars[r.var];
        let what = range_text(&r);
        // The first way out found: (span, message, behaviour, point); and the first question
        // left open.
        let mut open: Option<(Span, String)> = None;
        let mut out = None;
        // The initial value, over the inputs' ranges.
        {
            let mut f = sp.interval_frame(&sp.base);
            let _ = interp::run(sp.code.var_init.ops(), &mut f, &mut Proving::default());
            let _ = interp::run(
                sp.code.initial_resets.ops(),
                &mut f,
                &mut Proving::default(),
            );
            let v = f[r.slot];
            if v.nan || v.lo < r.lo || v.hi > r.hi {
                // A point: the declared initial state at a sample of the inputs.
                let x = sp.sample(rng);
                let mut p = sp.point_frame(&x);
                let ok = sp.code.var_init.run(&mut p).is_ok()
                    && sp.code.initial_resets.run(&mut p).is_ok();
                let v = p[r.slot];
                if ok && v.is_finite() && (v < r.lo || v > r.hi) {
                    out = Some((
                        var.span,
                        format!(
                            "`{}` starts at {}, outside its declared range {what}",
                            var.name,
                            fmt_num(v)
                        ),
                        None,
                        x,
                    ));
                } else {
                    open = Some((
                        var.span,
                        format!("the initial value of `{}` is in {what}", var.name),
                    ));
                }
            }
        }
        // Each reset of the variable, from every behaviour its edge is tried in.
        for (bi, cb) in sp.code.behaviours.iter().enumerate() {
            if out.is_some() {
                break;
            }
            let b = BehaviourId(bi as u32);
            for &e in &cb.edges {
                let edge = &model.edges[e.index()];
                let Some(reset) = edge.resets.iter().find(|rs| rs.var.index() == r.var) else {
                    continue;
                };
                let pred = [Step::Inv(b), Step::Guard(e, true), Step::Jump(e)];
                let label = model.edge_label(e);
                match search(sp, cx, rng, &r, &pred, Probe::Value, &sp.base) {
                    Found::Never => {}
                    Found::Witness(x) => {
                        let mut f = sp.point_frame(&x);
                        let _ = sp.eval_point_frame(&pred, &mut f);
                        out = Some((
                            reset.span,
                            format!(
                                "`{label}` can set `{}` to {}, outside its declared range {what}",
                                sp.names[r.slot],
                                fmt_num(f[r.slot])
                            ),
                            Some(b),
                            x,
                        ));
                        break;
                    }
                    _ => {
                        open.get_or_insert((
                            reset.span,
                            format!(
                                "`{label}` keeps `{}` in {what}, tried in `{}`",
                                sp.names[r.slot], model.behaviours[bi].name
                            ),
                        ));
                    }
                }
            }
        }
        // Each flow of it, at both faces of the range.
        for (bi, cb) in sp.code.behaviours.iter().enumerate() {
            if out.is_some() {
                break;
            }
            let Some(d) = cb.ders[r.var] else { continue };
            let der = d.slot as usize + (r.slot - sp.code.layout.var[r.var] as usize);
            let b = BehaviourId(bi as u32);
            let binfo = &model.behaviours[bi];
            let span = (binfo.flows.iter())
                .find(|fl| fl.var.index() == r.var)
                .map_or(binfo.name_span, |fl| fl.span);
            for (up, face) in [(true, r.hi), (false, r.lo)] {
                let mut start = sp.base.clone();
                start[r.slot] = Interval::point(face);
                let pred = [Step::Inv(b), Step::Flows(b)];
                let probe = Probe::Rate { b, der, up };
                match search(sp, cx, rng, &r, &pred, probe, &start) {
                    Found::Never => {}
                    Found::Witness(x) => {
                        let mut f = sp.point_frame(&x);
                        let _ = cb.flows.run(&mut f);
                        out = Some((
                            span,
                            format!(
                                "the flow of `{}` can take `{}` out of its declared range {what}: at {} = {}, where no edge of `{}` holds, its rate is {}",
                                binfo.name,
                                sp.names[r.slot],
                                sp.names[r.slot],
                                fmt_num(face),
                                binfo.name,
                                fmt_num(f[der])
                            ),
                            Some(b),
                            x,
                        ));
                        break;
                    }
                    _ => {
                        open.get_or_insert((
                            span,
                            format!(
                                "the flow of `{}` keeps `{}` in {what} at {}",
                                binfo.name,
                                sp.names[r.slot],
                                fmt_num(face)
                            ),
                        ));
                    }
                }
            }
        }
        match (out, open) {
            (Some((span, message, b, x)), _) => outcomes.push(Outcome::Broken(
                r.slot,
                Ok(Diagnostic::warning(Code::RangeBroken, span, message)
                        .with_label("can leave the declared range")
                        .with_witness(sp.witness(&x, b, None))
                        .with_standing(
                            Standing::Witnessed,
                            "a point where every other declared range not found broken holds, checked with the exact machine; whether a run reaches it is not established",
                        )
                        .with_note(
                            "proofs do not assume this range: a proof that needs it is \"proved only if the declared ranges hold\"",
                        )
                        .with_help(
                            "widen the range to what the automaton does, or keep the variable inside it (a guard that leaves first, a `clamp` in the reset)",
                        ),
                ),
            )),
            (None, Some((span, subject))) => outcomes.push(Outcome::Broken(
                r.slot,
                Err(Search::new(
                    Code::RangeBroken,
                    span,
                    Standing::Undecided,
                    subject,
                )),
            )),
            (None, None) => outcomes.push(Outcome::Kept(Search::new(
                Code::RangeBroken,
                var.span,
                Standing::Proved,
                format!(
                    "`{}` stays in its declared range {what}: its initial value, every reset and every flow of it stay inside while the declared ranges hold",
                    sp.names[r.slot]
                ),
            ))),
        }
    }
    outcomes
}

/// How one range's check ended: kept (proved), or broken with its finding or open search.
enum Outcome {
    Kept(Search),
    Broken(usize, Result<Diagnostic, Search>),
}

/// The slots whose declared range the file can break, the ranges checked assuming the others
/// hold, again with each broken one widened until none more breaks; the findings and searches
/// go to `cx`.
pub fn analyse(
    model: &Model,
    code: &Compiled,
    stop: super::space::Stop,
    cx: &mut Ctx,
    rng: &mut Rng,
) -> Vec<bool> {
    let n = code.layout.state_len as usize;
    let mut broken = vec![false; n];
    // No range to check: no space to build.
    if model.vars.iter().all(|v| v.range.is_none()) {
        return broken;
    }
    loop {
        let sp = Space::with_broken(model, code, cx.options.horizon_s, &broken).with_stop(stop);
        let mut done = true;
        let mut kept = Vec::new();
        for o in check(&sp, cx, rng, &broken) {
            match o {
                Outcome::Kept(s) => kept.push(s),
                Outcome::Broken(slot, record) => {
                    done = false;
                    broken[slot] = true;
                    match record {
                        Ok(d) => cx.push(d),
                        Err(s) => cx.record(s),
                    }
                }
            }
        }
        // A range proved kept while another was assumed is checked again without it.
        if done {
            for s in kept {
                cx.record(s);
            }
            return broken;
        }
    }
}

/// A search that rests on the sampled ranges where every one of them is a declared range the
/// file can break: it is proved over the declared ranges, so it stands `Assumed`.
pub fn assumed(sp: &Space, searches: &mut [Search]) {
    for s in searches.iter_mut() {
        if s.standing != Standing::Sampled || s.sampled.is_empty() {
            continue;
        }
        let all_broken = s
            .sampled
            .iter()
            .all(|r| (0..sp.state_len).any(|k| sp.broken[k] && sp.names[k] == r.name));
        if all_broken {
            s.standing = Standing::Assumed;
        }
    }
}
