//! The edge findings: `dead-edge` (the guard cannot hold in the source's domain),
//! `shadowed-edge` (an earlier edge always fires first), `overlapping-edges` (a witness where two
//! edges hold at once), and `unreachable-behaviour` over the graph of edges not proved dead or
//! shadowed.
//!
//! The source's domain here is its declared box and its invariant; the flow-domain condition (no
//! guard holds) is left out, since an edge is tried exactly where that condition ends.
//!
//! An edge is shadowed when its guard cannot hold where no earlier *live* edge's does: an edge
//! proved shadowed holds only where an earlier one does, so leaving it out of the later
//! predicates changes no set, and keeps them as short as the live edges before. Only when that
//! search stays open is the longer predicate with every earlier edge not proved dead tried too
//! (interval evaluation may prune on it where it cannot on the shorter). The overlap searches
//! of one behaviour are at most `PAIRS_PER_EDGE` times its edges, the earlier partners of each
//! edge nearest first; a behaviour whose pairs the bound cuts gets a search record, undecided,
//! that counts the pairs left out.

use super::recheck::{Claim, Kind, Question};
use super::space::{Found, Rng, Space, Step};
use super::Ctx;
use hexa_core::sema::model::*;
use hexa_diag::{Certificate, Code, Diagnostic, Search, Standing, Witness};
use hexa_syntax::ast::Span;

/// Which edges may fire from each behaviour (by the searches here).
#[derive(Debug, Clone)]
pub struct Live {
    /// Per behaviour, the edges tried from it that were not proved dead or shadowed there.
    pub from: Vec<Vec<EdgeId>>,
}

/// Overlap searches per edge out of a behaviour, on average, that its pairs may take.
pub const PAIRS_PER_EDGE: usize = 32;

#[derive(Clone, Copy, PartialEq)]
enum Fate {
    Dead,
    Shadowed,
    Live,
}

pub fn analyse(sp: &Space, cx: &mut Ctx, rng: &mut Rng) -> Live {
    let model = sp.model;
    let nb = model.behaviours.len();
    let mut from = vec![Vec::new(); nb];
    // Per edge, per source behaviour: its fate, and for a shadowed edge how many of the
    // source's live edges (`from`, in file order) come before it.
    let mut fates: Vec<Vec<(BehaviourId, Fate, usize)>> = vec![Vec::new(); model.edges.len()];
    let mut overlaps: Vec<(EdgeId, EdgeId, BehaviourId, Vec<f64>)> = Vec::new();
    // The pairs in `overlaps`: an `any` edge's pair is tried from every behaviour it leaves.
    let mut overlapping = std::collections::HashSet::new();
    for (bi, from_b) in from.iter_mut().enumerate() {
        let b = BehaviourId(bi as u32);
        let edges = sp.code.behaviours[bi].edges.clone();
        // The earlier edges not proved dead; those of them not proved shadowed either are
        // `from_b`.
        let mut earlier: Vec<EdgeId> = Vec::new();
        let mut pairs_left = PAIRS_PER_EDGE * edges.len();
        let mut pairs_cut = 0usize;
        for &e in edges.iter() {
            let (label, name) = (model.edge_label(e), &model.behaviours[bi].name);
            let pred = [Step::Inv(b), Step::Guard(e, true)];
            let dead =
                sp.search_to_the_edges(&pred, &sp.base, cx.options.budget, cx.options.samples, rng);
            cx.count_search();
            if matches!(dead, Found::Sampled | Found::Budget) {
                let what = format!("the guard of `{label}` cannot hold in `{name}`");
                let span = model.edges[e.index()].guard.span;
                open_search(sp, cx, &dead, Code::DeadEdge, span, &pred, what);
            }
            if dead == Found::Never {
                let span = model.edges[e.index()].guard.span;
                cx.claim(
                    sp,
                    Kind::DeadEdge,
                    span,
                    Question::Empty(pred.to_vec()),
                    Vec::new(),
                );
                fates[e.index()].push((b, Fate::Dead, 0));
                continue;
            }
            if !earlier.is_empty() {
                let shadow_pred = |by: &[EdgeId]| {
                    let mut pred = vec![Step::Inv(b)];
                    pred.extend(by.iter().map(|&j| Step::Guard(j, false)));
                    pred.push(Step::Guard(e, true));
                    pred
                };
                let mut pred = shadow_pred(from_b);
                let mut sh = sp.search_to_the_edges(&pred, &sp.base, cx.options.budget, 0, rng);
                cx.count_search();
                if sh != Found::Never && from_b.len() < earlier.len() {
                    pred = shadow_pred(&earlier);
                    sh = sp.search_to_the_edges(&pred, &sp.base, cx.options.budget, 0, rng);
                    cx.count_search();
                }
                if matches!(sh, Found::Sampled | Found::Budget) {
                    let what = format!("`{label}` is shadowed by earlier edges in `{name}`");
                    let span = model.edges[e.index()].span;
                    open_search(sp, cx, &sh, Code::ShadowedEdge, span, &pred, what);
                }
                if sh == Found::Never {
                    let span = model.edges[e.index()].span;
                    cx.claim(
                        sp,
                        Kind::ShadowedEdge,
                        span,
                        Question::Empty(pred),
                        Vec::new(),
                    );
                    // Named: the live edges before it, the ones that can fire first.
                    fates[e.index()].push((b, Fate::Shadowed, from_b.len()));
                    earlier.push(e);
                    continue;
                }
            }
            fates[e.index()].push((b, Fate::Live, 0));
            from_b.push(e);
            // Overlaps with earlier edges not proved dead: a witness only (sampling, then a
            // short search), nearest first, within the behaviour's bound.
            let searched = earlier.len().min(pairs_left);
            pairs_left -= searched;
            pairs_cut += earlier.len() - searched;
            for &j in &earlier[earlier.len() - searched..] {
                if overlapping.contains(&(j, e)) {
                    continue;
                }
                let pred = [Step::Inv(b), Step::Guard(j, true), Step::Guard(e, true)];
                let found = sp.search_to_the_edges(
                    &pred,
                    &sp.base,
                    cx.options.budget / 4,
                    cx.options.samples,
                    rng,
                );
                cx.count_search();
                match found {
                    Found::Witness(x) => {
                        overlapping.insert((j, e));
                        overlaps.push((j, e, b, x));
                    }
                    Found::Never => {
                        let span = model.edges[e.index()].guard.span;
                        cx.claim(
                            sp,
                            Kind::NoOverlap,
                            span,
                            Question::Empty(pred.to_vec()),
                            Vec::new(),
                        );
                    }
                    open => {
                        let what = format!(
                            "`{}` and `{label}` cannot hold together in `{name}`",
                            model.edge_label(j)
                        );
                        let span = model.edges[e.index()].guard.span;
                        open_search(sp, cx, &open, Code::OverlappingEdges, span, &pred, what);
                    }
                }
            }
            earlier.push(e);
        }
        if pairs_cut > 0 {
            let name = &model.behaviours[bi].name;
            cx.record(Search::new(
                Code::OverlappingEdges,
                model.behaviours[bi].name_span,
                Standing::Undecided,
                format!(
                    "{pairs_cut} pairs of edges out of `{name}` were not searched for a state where \
                     both hold: over the bound of {PAIRS_PER_EDGE} searches per edge"
                ),
            ));
        }
    }
    // One finding per earlier edge, naming every later edge it overlaps.
    let mut firsts: Vec<EdgeId> = overlaps.iter().map(|o| o.0).collect();
    firsts.sort();
    firsts.dedup();
    for j in firsts {
        let ej = &model.edges[j.index()];
        let allowed = |e: EdgeId| {
            model.edges[e.index()]
                .allows
                .contains(&Code::OverlappingEdges)
        };
        // An `any` edge written before a behaviour's own edges is a priority by construction
        // (`any -> arrived when at_goal` first), and `allow overlapping-edges` on either edge
        // states the overlap is intended: those overlaps are listed, not warned about.
        let (intended, later): (Vec<_>, Vec<_>) = overlaps
            .iter()
            .filter(|o| o.0 == j)
            .partition(|o| ej.source == Source::Any || allowed(j) || allowed(o.1));
        for o in &intended {
            let why = if ej.source == Source::Any {
                ""
            } else {
                ", as `allow overlapping-edges` states"
            };
            cx.record(
                Search::new(
                    Code::OverlappingEdges,
                    ej.guard.span,
                    Standing::Witnessed,
                    format!(
                        "`{}` takes priority over `{}` in `{}` where both hold{why}",
                        model.edge_label(j),
                        model.edge_label(o.1),
                        model.behaviours[o.2.index()].name,
                    ),
                )
                .with_witness(overlap_witness(sp, o)),
            );
        }
        if later.is_empty() {
            continue;
        }
        let names: Vec<EdgeId> = later.iter().map(|o| o.1).collect();
        let mut d = Diagnostic::warning(
            Code::OverlappingEdges,
            ej.guard.span,
            format!(
                "`{}` can hold together with {}; file order makes `{}` fire",
                model.edge_label(j),
                some_names(model, &names),
                model.edge_label(j)
            ),
        )
        .with_label("holds together with a later guard");
        for o in &later {
            let ek = &model.edges[o.1.index()];
            d = d
                .with_secondary(ek.guard.span, "holds at the same state")
                .with_witness(Witness {
                    edge: Some(model.edge_label(o.1)),
                    ..overlap_witness(sp, o)
                });
        }
        cx.push(d.with_standing(Standing::Witnessed, "both guards hold at each witness"));
    }
    // Findings per edge, over every behaviour it is tried from.
    for (ei, list) in fates.iter().enumerate() {
        let e = EdgeId(ei as u32);
        let edge = &model.edges[ei];
        if list.is_empty() {
            continue;
        }
        let all_dead = list.iter().all(|(_, f, _)| *f == Fate::Dead);
        let none_live = list.iter().all(|(_, f, _)| *f != Fate::Live);
        let src = match edge.source {
            Source::Any => "any behaviour it leaves".to_string(),
            Source::Behaviour(b) => format!("`{}`", model.behaviours[b.index()].name),
        };
        if all_dead {
            cx.push(
                Diagnostic::warning(
                    Code::DeadEdge,
                    edge.guard.span,
                    format!(
                        "the guard of `{}` can never hold in {src}",
                        model.edge_label(e)
                    ),
                )
                .with_label("never holds")
                .with_standing(
                    Standing::Proved,
                    "interval evaluation over every value the source's ranges and invariant allow",
                ),
            );
        } else if none_live {
            let mut by: Vec<EdgeId> = list
                .iter()
                .flat_map(|&(b, _, n)| from[b.index()][..n].iter().copied())
                .collect();
            by.sort();
            by.dedup();
            let mut d = Diagnostic::warning(
                Code::ShadowedEdge,
                edge.span,
                format!(
                    "`{}` never fires: wherever its guard holds, an earlier edge ({}) fires first",
                    model.edge_label(e),
                    some_names(model, &by)
                ),
            )
            .with_label("never fires")
            .with_standing(
                Standing::Proved,
                "interval evaluation: the guard and no earlier guard cannot hold together",
            );
            for j in by.iter().take(NAMED) {
                d = d.with_secondary(model.edges[j.index()].span, "fires first");
            }
            cx.push(d);
        }
    }
    let live = Live { from };
    unreachable(sp, cx, &live);
    live
}

/// The edges a message names, at most: the others are counted.
const NAMED: usize = 8;

/// `edges` as a message names them: the first `NAMED`, then how many more.
fn some_names(model: &Model, edges: &[EdgeId]) -> String {
    let mut names: Vec<String> = edges
        .iter()
        .take(NAMED)
        .map(|&e| format!("`{}`", model.edge_label(e)))
        .collect();
    if edges.len() > NAMED {
        names.push(format!("{} more", edges.len() - NAMED));
    }
    names.join(", ")
}

/// The record of a search of `pred` that ended open: undecided within the budget, or found
/// nothing inside the sample boxes but could not prove it over the whole domain.
fn open_search(
    sp: &Space,
    cx: &mut Ctx,
    found: &Found,
    code: Code,
    span: Span,
    pred: &[Step],
    what: String,
) {
    cx.record(if *found == Found::Sampled {
        Search::new(code, span, Standing::Sampled, what)
            .with_sampled(sp.sampled_ranges(&sp.relevant(pred)))
    } else {
        Search::new(code, span, Standing::Undecided, what)
    });
}

/// The point where the guards of `j` and `e` hold together in `b`, with `t` and `dwell` where
/// they read them.
fn overlap_witness(
    sp: &Space,
    &(j, e, b, ref x): &(EdgeId, EdgeId, BehaviourId, Vec<f64>),
) -> Witness {
    let reads = sp.relevant(&[Step::Inv(b), Step::Guard(j, true), Step::Guard(e, true)]);
    sp.witness(x, Some(b), Some(&reads))
}

/// Behaviours no path of live edges reaches from `initial`, among those the plain graph reaches
/// (the front end reports the others).
fn unreachable(sp: &Space, cx: &mut Ctx, live: &Live) {
    let model = sp.model;
    let n = model.behaviours.len();
    let reach = |start: usize, edges_of: &dyn Fn(usize) -> Vec<EdgeId>| {
        let mut seen = vec![false; n];
        let mut stack = vec![start];
        seen[start] = true;
        while let Some(b) = stack.pop() {
            for e in edges_of(b) {
                let t = model.edges[e.index()].target.index();
                if !seen[t] {
                    seen[t] = true;
                    stack.push(t);
                }
            }
        }
        seen
    };
    let all_edges = |b: usize| sp.code.behaviours[b].edges.clone();
    let plain = reach(model.initial.index(), &all_edges);
    let proved = reach(model.initial.index(), &|b| live.from[b].clone());
    // The edges out of the proved-reachable behaviours into the others: none of them can fire
    // (else its target would be reachable), and every path into an unreachable behaviour takes
    // one. With the behaviours the plain graph reaches from each one's target.
    let mut boundary: Vec<(EdgeId, Vec<bool>)> = Vec::new();
    for from in (0..n).filter(|&b| proved[b]) {
        for e in all_edges(from) {
            let t = model.edges[e.index()].target.index();
            if !proved[t] && !boundary.iter().any(|(x, _)| *x == e) {
                boundary.push((e, reach(t, &all_edges)));
            }
        }
    }
    for b in 0..n {
        if plain[b] && !proved[b] {
            let info = &model.behaviours[b];
            cx.report.claims.push(Claim {
                kind: Kind::Unreachable,
                span: info.name_span,
                question: Question::Unreached(BehaviourId(b as u32)),
                within: Vec::new(),
                over_reals: false,
                shifted: Vec::new(),
                boxes: Vec::new(),
            });
            let cut: Vec<String> = boundary
                .iter()
                .filter(|(_, onward)| onward[b])
                .map(|(e, _)| model.edge_label(*e))
                .collect();
            cx.push(
                Diagnostic::warning(
                    Code::UnreachableBehaviour,
                    info.name_span,
                    format!(
                        "no run from `{}` can reach `{}`: every path to it uses an edge that can never fire",
                        model.behaviours[model.initial.index()].name,
                        info.name
                    ),
                )
                .with_label("unreachable")
                .with_certificate(Certificate::Cut { edges: cut })
                .with_standing(
                    Standing::Proved,
                    "reachability over the edges not proved dead or shadowed",
                ),
            );
        }
    }
}
