//! `chattering`: two behaviours that switch into each other on one surface with both flows
//! pushing into it (Filippov sliding).
//!
//! For every pair A ⇄ B (edges A → B and B → A, directly or through `any`), candidate points are
//! sampled in the box and projected (Newton, with dual-number gradients) onto the surface of each
//! comparison in the guard of A → B. A candidate is a witness when Filippov's condition holds
//! at it (`surface::filippov`, the executor's sliding mode's test too).
//!
//! The normal components n·f_A and n·f_B (n the unit normal of the surface) are reported, and the
//! executor, started at the witness, confirms it when its chattering detector fires.

use super::confirm;
use super::recheck::{Claim, Kind, Question, Slide};
use super::sliding;
use super::space::{Found, Rng, Space, Step};
use super::{edges::Live, Ctx};
use hexa_core::sema::model::*;
use hexa_diag::finding::{Confirmation, Corner, RunEnd, RunResult};
use hexa_diag::{Certificate, Code, Diagnostic, Search, Standing, Witness};
use hexa_exec::surface::{self, comparisons, dot, first_along, unit_moving, Filippov};
use hexa_exec::End;

/// A pair found chattering: (A, B, A → B, B → A).
pub type Pair = (BehaviourId, BehaviourId, EdgeId, EdgeId);

/// What was found chattering: the pairs, and the three behaviours of each corner.
#[derive(Default)]
pub struct Chattering {
    pub pairs: Vec<Pair>,
    pub corners: Vec<[BehaviourId; 3]>,
}

struct Sliding {
    x: Vec<f64>,
    /// The test's result there.
    f: Filippov,
}

fn check(sp: &Space, a: BehaviourId, e1: EdgeId, x: &[f64]) -> Option<Sliding> {
    let f = sp.point_frame(x);
    surface::filippov(&sp.dy, sp.model, a, e1, &f).map(|f| Sliding { x: x.to_vec(), f })
}

fn search(
    sp: &Space,
    cx: &mut Ctx,
    rng: &mut Rng,
    a: BehaviourId,
    e1: EdgeId,
    scale: f64,
) -> Option<Sliding> {
    let code = &sp.code.edges[e1.index()].guard;
    let atoms = comparisons(code);
    if atoms.is_empty() {
        return None;
    }
    cx.count_search();
    for _ in 0..cx.options.samples {
        let x0 = if scale > 1.0 {
            sp.sample_widened(rng, scale)
        } else {
            sp.sample(rng)
        };
        for &pc in &atoms {
            if sp.out_of_time() {
                return None;
            }
            let Some(x) = super::space::repair::project(sp, code, pc, &x0) else {
                continue;
            };
            if let Some(w) = check(sp, a, e1, &x) {
                return Some(w);
            }
        }
    }
    None
}

fn confirm_run(sp: &Space, cx: &mut Ctx, x: &[f64], a: BehaviourId, name: String) -> Confirmation {
    let options = confirm::chatter_options(&cx.options);
    let (summary, run) = confirm::run_from(sp, x, a, options, name);
    cx.report.runs.push(run);
    Confirmation::Run(match &summary.end {
        End::Chattering(f) => RunResult {
            confirmed: true,
            end: RunEnd::Chattering,
            switches: u64::from(f.count),
            window_s: Some(if f.rate_per_s > 0.0 {
                f.count as f64 / f.rate_per_s
            } else {
                0.0
            }),
            last_switch_t_s: None,
            t_end_s: summary.t_end_s,
        },
        _ => confirm::unconfirmed(&summary),
    })
}

/// The pairs A ⇄ B of behaviours with live edges both ways (A before B), in file order of A's
/// first edge to B.
fn pairs(sp: &Space, live: &Live) -> Vec<(BehaviourId, BehaviourId)> {
    let model = sp.model;
    let mut out: Vec<(BehaviourId, BehaviourId)> = Vec::new();
    for (ai, from) in live.from.iter().enumerate() {
        for &e1 in from {
            let b = model.edges[e1.index()].target;
            let a = BehaviourId(ai as u32);
            let back = live.from[b.index()]
                .iter()
                .any(|e| model.edges[e.index()].target == a);
            let pair = (a.min(b), a.max(b));
            if b != a && back && !out.contains(&pair) {
                out.push(pair);
            }
        }
    }
    out
}

/// The live edges from `a` to `b`.
fn edges_between(sp: &Space, live: &Live, a: BehaviourId, b: BehaviourId) -> Vec<EdgeId> {
    live.from[a.index()]
        .iter()
        .copied()
        .filter(|e| sp.model.edges[e.index()].target == b)
        .collect()
}

pub fn analyse(sp: &Space, live: &Live, cx: &mut Ctx, rng: &mut Rng) -> Chattering {
    let model = sp.model;
    let mut found: Vec<Pair> = Vec::new();
    let mut slid: Vec<(BehaviourId, EdgeId, Sliding)> = Vec::new();
    for (a, b) in pairs(sp, live) {
        let (e12, e21) = (edges_between(sp, live, a, b), edges_between(sp, live, b, a));
        let (an, bn) = (
            &model.behaviours[a.index()].name,
            &model.behaviours[b.index()].name,
        );
        let span = model.edges[e12[0].index()].guard.span;
        // First the proof that no sliding point exists; where it fails, the witness search.
        cx.count_search();
        let proof = sliding::prove(sp, cx.options.budget, a, b, &e12, &e21);
        if proof.found == Found::Never {
            // The certificate, per edge out of `a`: its cover, with why each box holds no
            // sliding point; `dwell` is 0 at a sliding point.
            let d = sp.code.layout.dwell as usize;
            for (e1, boxes, why) in proof.certificate {
                cx.report.claims.push(Claim {
                    kind: Kind::NoSliding,
                    span: model.edges[e1.index()].guard.span,
                    question: Question::NoSliding(Slide {
                        a,
                        b,
                        e1,
                        e12: e12.clone(),
                        e21: e21.clone(),
                        why,
                    }),
                    within: vec![(d, [0.0, 0.0])],
                    over_reals: true,
                    shifted: sp.shifted().to_vec(),
                    boxes,
                });
            }
            cx.record(
                Search::new(
                    Code::Chattering,
                    span,
                    Standing::Proved,
                    format!("`{an}` ⇄ `{bn}`"),
                )
                .with_certificate(Certificate::NoSliding {
                    behaviours: vec![an.clone(), bn.clone()],
                    edges: e12.iter().map(|&e| model.edge_label(e)).collect(),
                    surfaces: proof.surfaces,
                }),
            );
            continue;
        }
        // Inside the sample box; where the proof failed only outside it, out there too (the
        // box widened by 10^k, k = 1, 2, 4, …, 256, then every finite number).
        let scales: Vec<f64> = std::iter::once(1.0)
            .chain(
                (proof.found == Found::Sampled)
                    .then(|| (0..=9).map(|i| 10f64.powi(1 << i)))
                    .into_iter()
                    .flatten(),
            )
            .collect();
        let witness = scales.iter().find_map(|&scale| {
            e12.iter()
                .map(|&e| (a, e))
                .chain(e21.iter().map(|&e| (b, e)))
                .find_map(|(from, e1)| search(sp, cx, rng, from, e1, scale).map(|w| (from, e1, w)))
        });
        let Some((from, e1, w)) = witness else {
            let subject = format!(
                "`{an}` ⇄ `{bn}`: no sliding point found among {} sampled surface points per comparison, and none proved absent",
                cx.options.samples
            );
            let mut s = Search::new(
                Code::Chattering,
                span,
                if proof.found == Found::Sampled {
                    Standing::Sampled
                } else {
                    Standing::Undecided
                },
                subject,
            );
            if proof.found == Found::Sampled {
                s = s.with_sampled(sp.sampled_ranges(&proof.relevant));
            }
            cx.record(s);
            continue;
        };
        let to = model.edges[e1.index()].target;
        let k = found.len() + 1;
        found.push((from, to, e1, w.f.e2));
        let run = if cx.options.confirm {
            confirm_run(sp, cx, &w.x, from, format!("chattering-{k}"))
        } else {
            Confirmation::Off
        };
        let (an, bn) = (
            &model.behaviours[from.index()].name,
            &model.behaviours[to.index()].name,
        );
        let g1 = &model.edges[e1.index()].guard;
        let d = Diagnostic::warning(
            Code::Chattering,
            g1.span,
            format!(
                "`{an}` and `{bn}` chatter on the surface of `{}`: the flow of `{an}` pushes into this guard and the flow of `{bn}` pushes back (Filippov sliding)",
                model.expr_text(g1)
            ),
        )
        .with_label("the switching surface")
        .with_secondary(
            model.edges[w.f.e2.index()].guard.span,
            format!("switches back to `{an}`"),
        )
        .with_witness(Witness {
            normal_components: vec![(an.clone(), w.f.normal_a), (bn.clone(), w.f.normal_b)],
            run: Some(run),
            ..sp.witness(&w.x, Some(from), None)
        })
        .with_standing(
            Standing::Witnessed,
            "a point of the surface where both flows push into it",
        )
        .with_help(format!(
            "add a sliding behaviour on the surface, or a hysteresis band or a fat guard between `{an}` and `{bn}`"
        ));
        cx.push(d);
        let band = super::suggest::hysteresis(sp, from, e1, &w.x, &w.f, cx.options.dt_s);
        cx.report.suggestions.push(band);
        slid.push((from, e1, w));
    }
    let corners = corners(sp, cx, &slid);
    Chattering {
        pairs: found,
        corners,
    }
}

/// Three behaviours that chatter pairwise: where two of their surfaces meet, if all three flows
/// leave their behaviours there at once, one finding for the corner. The corners found.
fn corners(
    sp: &Space,
    cx: &mut Ctx,
    slid: &[(BehaviourId, EdgeId, Sliding)],
) -> Vec<[BehaviourId; 3]> {
    let mut out = Vec::new();
    let model = sp.model;
    let target = |e: EdgeId| model.edges[e.index()].target;
    let pair = |p: BehaviourId, q: BehaviourId| {
        slid.iter()
            .find(|(from, e, _)| (*from == p && target(*e) == q) || (*from == q && target(*e) == p))
    };
    let nb = model.behaviours.len() as u32;
    let mut k = 0;
    for a in (0..nb).map(BehaviourId) {
        for b in (a.0 + 1..nb).map(BehaviourId) {
            for c in (b.0 + 1..nb).map(BehaviourId) {
                let (Some(ab), Some(bc), Some(ac)) = (pair(a, b), pair(b, c), pair(a, c)) else {
                    continue;
                };
                let sides = [ab, bc, ac];
                let mean: Vec<f64> = (0..sp.state_len)
                    .map(|i| sides.iter().map(|s| s.2.x[i]).sum::<f64>() / 3.0)
                    .collect();
                let found = [(0, 1), (0, 2), (1, 2)].iter().find_map(|&(i, j)| {
                    let (s1, s2) = (sides[i], sides[j]);
                    let starts = std::iter::once(&mean).chain(sides.iter().map(|s| &s.2.x));
                    starts
                        .filter_map(|x0| meet(sp, (s1.1, s1.2.f.pc), (s2.1, s2.2.f.pc), x0))
                        .find_map(|x| {
                            corner_at(sp, [a, b, c], [s1, s2], &x).map(|n| (s1, s2, x, n))
                        })
                });
                let Some((s1, s2, x, normals)) = found else {
                    continue;
                };
                k += 1;
                out.push([a, b, c]);
                let run = if cx.options.confirm {
                    confirm_run(sp, cx, &x, a, format!("corner-{k}"))
                } else {
                    Confirmation::Off
                };
                let name = |b: BehaviourId| model.behaviours[b.index()].name.clone();
                let (e1, e2) = (s1.1, s2.1);
                let d = Diagnostic::warning(
                    Code::Chattering,
                    model.edges[e1.index()].guard.span,
                    format!(
                        "`{}`, `{}` and `{}` chatter into the corner where the surfaces of `{}` and `{}` meet: each flow there leaves its behaviour at once",
                        name(a),
                        name(b),
                        name(c),
                        model.edge_label(e1),
                        model.edge_label(e2)
                    ),
                )
                .with_label("one surface of the corner")
                .with_secondary(model.edges[e2.index()].guard.span, "the other surface")
                .with_witness(Witness {
                    corner: Some(Corner {
                        surfaces: vec![model.edge_label(e1), model.edge_label(e2)],
                        normal_components: normals,
                    }),
                    run: Some(run),
                    ..sp.witness(&x, Some(a), None)
                })
                .with_standing(
                    Standing::Witnessed,
                    "a point on both surfaces where every flow of the three leaves its behaviour",
                )
                .with_help(format!(
                    "add a behaviour for the corner, or hysteresis between `{}`, `{}` and `{}`",
                    name(a),
                    name(b),
                    name(c)
                ));
                cx.push(d);
            }
        }
    }
    out
}

/// A point on the surfaces of two comparisons (edge, op index) near `x0`: Gauss–Newton steps
/// x ← x − Jᵀ(JJᵀ)⁻¹s for s = (s₁, s₂), inside the sample box.
fn meet(
    sp: &Space,
    (e1, pc1): (EdgeId, usize),
    (e2, pc2): (EdgeId, usize),
    x0: &[f64],
) -> Option<Vec<f64>> {
    let (c1, c2) = (
        &sp.code.edges[e1.index()].guard,
        &sp.code.edges[e2.index()].guard,
    );
    let mut x = x0.to_vec();
    for _ in 0..20 {
        let f = sp.point_frame(&x);
        let (v1, g1) = surface::gradient(&sp.dy, c1, pc1, &f)?;
        let (v2, g2) = surface::gradient(&sp.dy, c2, pc2, &f)?;
        let scale = 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if v1.abs().max(v2.abs()) <= surface::SURFACE_TOL * scale {
            return Some(x);
        }
        let (a, b, d) = (dot(&g1, &g1), dot(&g1, &g2), dot(&g2, &g2));
        let det = a * d - b * b;
        if !det.is_finite() || det <= 1e-12 * a * d {
            return None;
        }
        let l1 = (d * v1 - b * v2) / det;
        let l2 = (a * v2 - b * v1) / det;
        for (i, xi) in x.iter_mut().enumerate().take(sp.state_len) {
            let bound = sp.sampled[i];
            *xi = (*xi - l1 * g1[i] - l2 * g2[i]).clamp(bound.lo, bound.hi);
        }
    }
    None
}

/// At `x`, where the surfaces of `sides` meet: whether every one of `bs` holds its invariant and
/// leaves at once along its flow for another of them, with the surfaces not parallel; then each
/// flow's components along the two unit normals.
fn corner_at(
    sp: &Space,
    bs: [BehaviourId; 3],
    sides: [&(BehaviourId, EdgeId, Sliding); 2],
    x: &[f64],
) -> Option<Vec<(String, Vec<f64>)>> {
    let mut x = x.to_vec();
    x[sp.code.layout.dwell as usize] = 0.0;
    let f = sp.point_frame(&x);
    let mut flows = Vec::new();
    for &b in &bs {
        if sp.eval_point(&[Step::Inv(b)], &x) != Some(true) {
            return None;
        }
        let fb = sp.flow_point(b, &mut f.clone())?;
        let e = first_along(&sp.dy, b, &f, &fb)??;
        if !bs.contains(&sp.model.edges[e.index()].target) {
            return None;
        }
        flows.push(fb);
    }
    let refs: Vec<&[f64]> = flows.iter().map(|v| v.as_slice()).collect();
    let normal = |(e, pc): (EdgeId, usize)| {
        let (_, g) = surface::gradient(&sp.dy, &sp.code.edges[e.index()].guard, pc, &f)?;
        unit_moving(&g, &refs)
    };
    let n1 = normal((sides[0].1, sides[0].2.f.pc))?;
    let n2 = normal((sides[1].1, sides[1].2.f.pc))?;
    if dot(&n1, &n2).abs() >= 0.999 {
        return None;
    }
    Some(
        bs.iter()
            .zip(&flows)
            .map(|(b, fl)| {
                (
                    sp.model.behaviours[b.index()].name.clone(),
                    vec![dot(&n1, fl), dot(&n2, fl)],
                )
            })
            .collect(),
    )
}
