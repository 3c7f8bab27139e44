//! Witnesses by repair: a point that misses a predicate is moved onto it, one comparison at a
//! time.
//!
//! A search's random points miss thin sets: `norm(obstacle - p) == d_o within delta` is a
//! shell 2 cm thick in a box kilometres wide, and a guard that needs it together with a sign
//! and a second distance is met by no sample. Repair starts from a sample and, while the
//! predicate fails, takes the first of its programs (an invariant, a guard wanted true or
//! false) that gives the wrong truth, and the comparisons in it whose outcome, flipped alone,
//! would give the right one, or else get the program further (an `and` past one more term);
//! a boolean slot it reads may be toggled instead. The nearest such comparison's surface (by
//! |s| / |∇s|, with dual-number gradients) is where the point goes: Newton steps onto it, then
//! a step past it (a fraction of the way it came, else a hair), to where that comparison has
//! its other outcome and the programs before it still give their truth. The steps move first
//! only the slots those earlier programs do not read (an obstacle put at the safety distance
//! from a point kept at the goal), then every slot, and as a last resort a move may undo an
//! earlier program, which a later round moves back onto (alternating projections). Rounds go
//! on until the predicate holds, a round finds no move, or `ROUNDS` are spent.
//!
//! Repair only proposes points: a witness is what the exact machine says holds, as for every
//! search. It works on predicates of invariants and guards (`Inv`, `Guard`, `Flows`); one with
//! a jump or a surface step is left to the other stages.

use super::{mark_reads, Space, Step};
use hexa_core::interp::{self, Cmp, Hooks};
use hexa_core::interval::{Interval, Tri};
use hexa_core::ir::{vm, Code};
use hexa_exec::surface;

/// Rounds of one repair (one comparison or boolean moved per round).
const ROUNDS: usize = 16;
/// The steps past a surface that are tried: first fractions of the way the projection went
/// (deep past a half-plane's edge, where the next round's move does not undo it), then
/// lengths relative to the point's magnitude (1 + max |x|), for a thin band.
const DEEP: [f64; 3] = [0.5, 0.1, 0.01];
const PUSHES: [f64; 5] = [1e-10, 1e-8, 1e-6, 1e-4, 1e-2];
/// The comparisons a move tries flipping: the last ones the program reached (where its
/// evaluation was decided: the conjunct an `and` failed at). Each try runs the program, so
/// that a move costs a bounded number of runs of it, however many comparisons it has.
const FLIPS: usize = 64;

/// One program of a predicate: its code, the slot of its truth, and the truth wanted.
type Program<'a> = (&'a Code, u32, bool);

/// The programs `pred` runs, in order; `None` when it has a step repair does not handle.
fn programs<'a>(sp: &Space<'a>, pred: &[Step]) -> Option<Vec<Program<'a>>> {
    let code = sp.code;
    let mut out = Vec::new();
    for step in pred {
        match *step {
            Step::Inv(b) => {
                let cb = &code.behaviours[b.index()];
                out.push((&cb.invariant, cb.holds, true));
            }
            Step::Guard(e, want) => {
                let ce = &code.edges[e.index()];
                out.push((&ce.guard, ce.guard_out, want));
            }
            Step::Flows(b) => {
                for &e in &code.behaviours[b.index()].edges {
                    let ce = &code.edges[e.index()];
                    out.push((&ce.guard, ce.guard_out, false));
                }
            }
            Step::Jump(_) | Step::Near(..) => return None,
        }
    }
    Some(out)
}

/// Whether a program gives its wanted truth at `x` (false where it traps).
fn gives(sp: &Space, (code, out, want): Program, x: &[f64]) -> bool {
    let mut f = sp.point_frame(x);
    vm::run(code.ops(), &mut f).is_ok() && (f[out as usize] != 0.0) == want
}

/// Decides every comparison by its value but the one at `flip`, whose outcome it flips; notes
/// the comparisons reached and their outcomes by value.
struct Flip {
    flip: Option<usize>,
    reached: Vec<(usize, bool)>,
}

impl Hooks<f64> for Flip {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: f64, _: f64) -> Tri {
        let holds = cmp.holds(s);
        self.reached.push((pc, holds));
        Tri::from_bool(holds != (self.flip == Some(pc)))
    }
}

/// A run of a program with the comparison at `flip` flipped: whether it gives its wanted
/// truth, and the comparisons it reached with their outcomes; `None` where it traps.
fn trace(sp: &Space, (code, out, want): Program, x: &[f64], flip: Option<usize>) -> Option<Run> {
    let mut f = sp.point_frame(x);
    let mut h = Flip {
        flip,
        reached: Vec::new(),
    };
    interp::run(code.ops(), &mut f, &mut h).ok()?;
    Some(Run {
        gives: (f[out as usize] != 0.0) == want,
        reached: h.reached,
    })
}

struct Run {
    gives: bool,
    reached: Vec<(usize, bool)>,
}

impl Run {
    fn outcome(&self, pc: usize) -> Option<bool> {
        self.reached.iter().find(|r| r.0 == pc).map(|r| r.1)
    }

    /// Closer to the wanted truth than `from`: it gives it, or reaches more comparisons (an
    /// `and` passed one more of its terms).
    fn better_than(&self, from: &Run) -> bool {
        self.gives || (!from.gives && self.reached.len() > from.reached.len())
    }
}

/// `x` moved until `pred` holds there by the programs' own truth (the caller checks it with
/// the exact machine); `None` when a round finds no move, or after `ROUNDS`.
pub fn repair(sp: &Space, pred: &[Step], x: &[f64]) -> Option<Vec<f64>> {
    let progs = programs(sp, pred)?;
    let mut x = x.to_vec();
    for _ in 0..ROUNDS {
        if sp.out_of_time() {
            return None;
        }
        let Some(k) = progs.iter().position(|&p| !gives(sp, p, &x)) else {
            return Some(x);
        };
        let before = |y: &[f64]| progs[..k].iter().all(|&p| gives(sp, p, y));
        // Slots the programs that already give their truth do not read move first.
        let mut kept = vec![false; sp.state_len];
        for &(code, ..) in &progs[..k] {
            mark_reads(code, &mut kept);
        }
        let free: Vec<bool> = kept.iter().map(|k| !k).collect();
        let all = vec![true; sp.state_len];
        // A move that undoes an earlier program is the last resort: the next rounds move back
        // onto it (alternating projections, which meet where the sets do).
        x = toggled(sp, progs[k], &x, &before)
            .or_else(|| moved(sp, progs[k], &x, &free, &before))
            .or_else(|| moved(sp, progs[k], &x, &all, &before))
            .or_else(|| moved(sp, progs[k], &x, &all, &|_| true))?;
    }
    progs.iter().all(|&p| gives(sp, p, &x)).then_some(x)
}

/// `x` with one boolean slot the program reads toggled, where that brings the program closer
/// to its truth and the programs `before` it still give theirs.
fn toggled(
    sp: &Space,
    prog: Program,
    x: &[f64],
    before: &dyn Fn(&[f64]) -> bool,
) -> Option<Vec<f64>> {
    let from = trace(sp, prog, x, None)?;
    let mut reads = vec![false; sp.state_len];
    mark_reads(prog.0, &mut reads);
    (0..sp.state_len)
        .filter(|&s| reads[s] && sp.boolean[s] && sp.sampled[s].lo < sp.sampled[s].hi)
        .find_map(|s| {
            let mut y = x.to_vec();
            y[s] = 1.0 - y[s].round();
            let better = trace(sp, prog, &y, None).is_some_and(|r| r.better_than(&from));
            (better && before(&y)).then_some(y)
        })
}

/// `x` moved, along the slots marked in `moving`, across the nearest surface whose
/// comparison, flipped, fixes the program: to where that comparison has the other outcome and
/// the programs `before` it still give their truth (another comparison of the program may
/// then fail, for the next round).
fn moved(
    sp: &Space,
    prog: Program,
    x: &[f64],
    moving: &[bool],
    before: &dyn Fn(&[f64]) -> bool,
) -> Option<Vec<f64>> {
    let code = prog.0;
    let from = trace(sp, prog, x, None)?;
    let last = from.reached.len().saturating_sub(FLIPS);
    let mut flips: Vec<(usize, Run)> = Vec::new();
    for &(pc, _) in &from.reached[last..] {
        if sp.out_of_time() {
            return None;
        }
        if let Some(r) = trace(sp, prog, x, Some(pc)).filter(|r| r.better_than(&from)) {
            flips.push((pc, r));
        }
    }
    // The flips that give the truth, else those that get further.
    let fixing = flips.iter().any(|(_, r)| r.gives);
    let mut near: Vec<(f64, usize)> = (flips.iter())
        .filter(|(_, r)| r.gives || !fixing)
        .filter_map(|&(pc, _)| {
            let (s, g) = gradient_along(sp, code, pc, x, moving)?;
            let g = surface::norm(&g);
            (g > 0.0 && g.is_finite()).then(|| (s.abs() / g, pc))
        })
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    near.into_iter().find_map(|(_, pc)| {
        let was = from.outcome(pc)?;
        let crossed = |y: &[f64]| {
            before(y) && trace(sp, prog, y, None).is_some_and(|r| r.outcome(pc) == Some(!was))
        };
        let on = project_along(sp, code, pc, x, moving)?;
        let (_, g) = gradient_along(sp, code, pc, &on, moving)?;
        let n = surface::norm(&g);
        if !(n > 0.0 && n.is_finite()) {
            return None;
        }
        let scale = 1.0 + on.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let went = surface::norm(&on.iter().zip(x).map(|(a, b)| a - b).collect::<Vec<_>>());
        let lengths = (DEEP.iter().map(|f| f * went)).chain(PUSHES.iter().map(|p| p * scale));
        lengths.filter(|l| *l > 0.0).find_map(|length| {
            [1.0, -1.0].into_iter().find_map(|side| {
                let y: Vec<f64> = (on.iter().zip(&g))
                    .enumerate()
                    .map(|(i, (&v, &d))| {
                        let b = sp.sampled[i];
                        (v + side * length * d / n).clamp(b.lo, b.hi)
                    })
                    .collect();
                crossed(&y).then_some(y)
            })
        })
    })
}

/// Newton steps x ← x − s ∇s / |∇s|² onto the surface of the comparison at `pc`, inside the
/// box; the point when |s| ends within the surface tolerance.
pub fn project(sp: &Space, code: &Code, pc: usize, x: &[f64]) -> Option<Vec<f64>> {
    project_along(sp, code, pc, x, &vec![true; sp.state_len])
}

/// The value and gradient of the surface at `pc` at the point `x`, the gradient kept to the
/// slots marked in `moving`.
pub fn gradient_along(
    sp: &Space,
    code: &Code,
    pc: usize,
    x: &[f64],
    moving: &[bool],
) -> Option<(f64, Vec<f64>)> {
    let (s, mut g) = surface::gradient(&sp.dy, code, pc, &sp.point_frame(x))?;
    for (d, &m) in g.iter_mut().zip(moving) {
        if !m {
            *d = 0.0;
        }
    }
    Some((s, g))
}

/// `project` moving only the slots marked in `moving`.
pub fn project_along(
    sp: &Space,
    code: &Code,
    pc: usize,
    x: &[f64],
    moving: &[bool],
) -> Option<Vec<f64>> {
    // Kept to the sample box, but for the slots where `x` starts outside it (a point of
    // `Space::sample_widened`): to the domain there.
    let keep: Vec<Interval> = (0..sp.state_len)
        .map(|i| {
            if sp.sampled[i].contains(x[i]) {
                sp.sampled[i]
            } else {
                sp.base[i]
            }
        })
        .collect();
    let mut x = x.to_vec();
    let scale = |x: &[f64]| 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for _ in 0..12 {
        let (s, g) = gradient_along(sp, code, pc, &x, moving)?;
        if s.abs() <= 0.1 * surface::SURFACE_TOL * scale(&x) {
            return Some(x);
        }
        let g2: f64 = g.iter().map(|v| v * v).sum();
        if g2.is_nan() || g2 <= 0.0 || !g2.is_finite() {
            return None;
        }
        for (i, xi) in x.iter_mut().enumerate().take(sp.state_len) {
            let b = keep[i];
            *xi = (*xi - s * g[i] / g2).clamp(b.lo, b.hi);
        }
    }
    let (s, _) = gradient_along(sp, code, pc, &x, moving)?;
    (s.abs() <= surface::SURFACE_TOL * scale(&x)).then_some(x)
}
