//! `fuse`: a peephole pass over the executor's step programs: jumps threaded past the jumps and
//! the tests their way decides ([`thread_known`]), pairs of ops replaced by the table's
//! superinstructions (`ops::Op::SubNorm`, `DivScale2`, `MulAdd`, `MulMul`, `SubMul`, `DivNeg`,
//! `RotateKDot`: the shapes of vector-field laws such as `k(|e|) / |e| · e`), and a branch on a constant slot given the constant as an immediate
//! (`BranchK`, `BranchWithinK`: a guard's comparison with a parameter), and the arithmetic the
//! compiler hoisted sunk to where its results are needed ([`sink`]). Each op of a step program
//! costs a dispatch and a round trip through the frame; on navigation.ha the pairs, immediates
//! and sinking took the ops a step runs from 24.5 to 18.5 and the finiteness checks of constants
//! away, and `thread_known` a few more (762 to 728 instructions per step on simulation I).
//!
//! **Invariant:** a fused program gives what the program gave, bit for bit: the edge that fired,
//! the trap, and, when no edge fired, the outputs and flows. A superinstruction writes every slot
//! the pair wrote, by the same floating-point operations in the same order, and is formed only
//! when the second op reads the first one's result and nothing else the first wrote, and no jump
//! lands between them; a sunk op reads the values it read. Only `CBehaviour::step` is fused: the
//! checker reads the other programs by their shapes (`analysis::interp`'s tight enclosures).

use super::vm::{Op, Slot};
use super::{Code, Out};
use crate::ops::{Form, Operand, Relation};
use std::collections::{HashMap, HashSet};

/// `code` with its fusable pairs fused, its branches on constants given them as immediates, its
/// arithmetic sunk to where it is needed and its jumps threaded. `fired` is the step's result slot
/// (the edge that fired, or −1), and `results` what the executor reads when no edge fired (the
/// outputs and the flows).
pub fn fuse(code: &Code, fired: Slot, results: &[Out]) -> Code {
    let ops = code.ops().to_vec();
    let n = ops.len();
    let mut target = vec![false; n + 1];
    for op in &ops {
        if let Some(to) = op.target() {
            target[to as usize] = true;
        }
    }
    // The new index of each old op (an op fused into the one before maps to that one's).
    let mut at = vec![0u32; n + 1];
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        at[i] = out.len() as u32;
        let pair = (i >= code.start() && i + 1 < n && !target[i + 1])
            .then(|| pair(ops[i], ops[i + 1]))
            .flatten();
        match pair {
            Some(op) => {
                at[i + 1] = out.len() as u32;
                out.push(op);
                i += 2;
            }
            None => {
                out.push(ops[i]);
                i += 1;
            }
        }
    }
    at[n] = out.len() as u32;
    let mut out: Vec<Op> = out
        .into_iter()
        .map(|op| op.retarget(|to| at[to as usize]))
        .collect();
    let start = at[code.start()] as usize;
    inline_constants(&mut out, start);
    let mut out = sink(out, start, fired, results);
    thread_known(&mut out);
    Code::new(out, start)
}

/// What a conditional jump tests: a boolean slot's truth (`JumpIfFalse`, `JumpIfTrue`), or a
/// fused branch's comparison (`Branch`, `BranchK`, `BranchWithin`, `BranchWithinK`: its
/// operands and relation, `ops::Comparison`).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Cond {
    Truth(Slot),
    Test(Slot, Operand, Relation),
}

impl Cond {
    /// The test of a conditional jump, and its truth where the jump is taken.
    fn of(op: &Op) -> Option<(Cond, bool)> {
        if let Some(c) = op.comparison() {
            // A branch jumps where its comparison is false; a comparison's value is no jump.
            return matches!(c.form, Form::Branch(_))
                .then_some((Cond::Test(c.a, c.b, c.relation), false));
        }
        match *op {
            Op::JumpIfFalse(c, _) => Some((Cond::Truth(c), false)),
            Op::JumpIfTrue(c, _) => Some((Cond::Truth(c), true)),
            _ => None,
        }
    }

    fn reads(&self, d: Slot, w: u8) -> bool {
        let hit = |s: Slot| d <= s && s < d + w as Slot;
        let operand = |o: Operand| o.slot().is_some_and(hit);
        match *self {
            Cond::Truth(a) => hit(a),
            Cond::Test(a, b, Relation::Order(..)) => hit(a) || operand(b),
            Cond::Test(a, b, Relation::Within(c)) => hit(a) || operand(b) || operand(c),
        }
    }

    /// The truth of `self` where `known` has the truth `holds`, when that decides it: the same
    /// test, or a comparison of the same slot with the same bound (`x > 0` false: `x <= 0`).
    fn given(&self, known: Cond, holds: bool) -> Option<bool> {
        if *self == known {
            return Some(holds);
        }
        // Two orders of one slot and one constant bound (`BranchK`).
        let (
            Cond::Test(a, Operand::Imm(k1), Relation::Order(c1, 0.0)),
            Cond::Test(b, Operand::Imm(k2), Relation::Order(c2, 0.0)),
        ) = (known, *self)
        else {
            return None;
        };
        if a != b || k1 != k2 {
            return None;
        }
        // A finite x (the known test did not trap) is below, at or above the bound: the
        // query's truth over the positions where the known test has its truth.
        let mut truth = None;
        for x in [-1.0, 0.0, 1.0] {
            if c1.holds(x, 0.0) == holds {
                let t = c2.holds(x, 0.0);
                if truth.is_some_and(|u| u != t) {
                    return None;
                }
                truth = Some(t);
            }
        }
        truth
    }
}

/// A conditional jump whose test is decided by the tests on the way to it goes where that
/// decides, and so does a jump to it: the tests known on each edge (a forward pass over the
/// program's forward jumps, the tests common to every way into an op, a test forgotten where
/// an op writes a slot it reads) thread each jump past the decided tests it lands on.
/// navigation.ha's guards test `sensed` and the boundary band again in each conjunction that
/// reads them; a conjunction that failed on `blocked` goes straight to the next one's test that
/// is not yet decided.
///
/// **Invariant:** a test skipped is one whose outcome is known from a test of the same slots,
/// unwritten since, on every way to it: that test did not trap (its operands were finite), so
/// the skipped one would not have, and it would have gone where the jump now goes.
fn thread_known(ops: &mut [Op]) {
    type Known = Vec<(Cond, bool)>;
    // The tests kept per edge, the latest, and the hops of one jump's walk: both bounded, so
    // that the pass is linear in the program (a guard of 10,000 conjuncts).
    const KEPT: usize = 8;
    const HOPS: usize = 64;
    let push = |k: &mut Known, c: (Cond, bool)| {
        if k.len() == KEPT {
            k.remove(0);
        }
        k.push(c);
    };
    let n = ops.len();
    let meet = |at: &mut Option<Known>, k: &Known| match at {
        None => *at = Some(k.clone()),
        Some(a) => a.retain(|x| k.contains(x)),
    };
    // The tests known where each op starts, and on each jump's taken edge.
    let mut into: Vec<Option<Known>> = vec![None; n + 1];
    let mut taken: Vec<Option<Known>> = vec![None; n];
    into[0] = Some(Vec::new());
    for pc in 0..n {
        let Some(mut k) = into[pc].clone() else {
            continue;
        };
        let op = ops[pc];
        if let Some((c, t)) = Cond::of(&op) {
            let mut on = k.clone();
            push(&mut on, (c, t));
            push(&mut k, (c, !t));
            taken[pc] = Some(on);
        } else if op.target().is_some() {
            taken[pc] = Some(k.clone());
        }
        if let Some((d, w)) = op.writes() {
            k.retain(|(c, _)| !c.reads(d, w));
            if let Some(t) = &mut taken[pc] {
                t.retain(|(c, _)| !c.reads(d, w));
            }
        }
        if let (Some(to), Some(t)) = (op.target(), &taken[pc]) {
            meet(&mut into[to as usize], t);
        }
        if !matches!(op, Op::Jump(_)) {
            meet(&mut into[pc + 1], &k);
        }
    }
    // Each jump lands past the jumps and decided tests at its target.
    for pc in 0..n {
        let (Some(to), Some(known)) = (ops[pc].target(), &taken[pc]) else {
            continue;
        };
        let mut at = to as usize;
        for _ in 0..HOPS {
            if at >= n {
                break;
            }
            let next = match ops[at] {
                Op::Jump(to) => to as usize,
                op => {
                    let Some((c, t)) = Cond::of(&op) else { break };
                    let decided = known.iter().find_map(|&(k, h)| c.given(k, h));
                    match decided {
                        Some(truth) if truth == t => op.target().unwrap_or(0) as usize,
                        Some(_) => at + 1,
                        None => break,
                    }
                }
            };
            if next <= at {
                break;
            }
            at = next;
        }
        if at != to as usize {
            ops[pc] = ops[pc].retarget(|_| at as u32);
        }
    }
}

/// Moves each op of the arithmetic the compiler hoisted to the top of the step (`ops[start..]`
/// up to the first op that is not total: arithmetic, and the deferred logic of shared names)
/// down to the latest point that every use of its
/// result passes through (the nearest common dominator of its uses, in the graph of forward
/// jumps): a value that only one guard's later conjunct or one branch reads is computed only
/// where that runs. A result the executor reads counts as used where no edge fired (after the
/// last write of `fired`). Ops that would move past a write of a slot they read or write stay.
///
/// **Invariant:** every op still reads the values it read, and every result the executor reads
/// is computed on every path that reaches its reading: the step's observable results (`fired`,
/// the trap, and, when no edge fired, `results`) are the same, bit for bit. Temporaries no one
/// reads may be left uncomputed.
fn sink(ops: Vec<Op>, start: usize, fired: Slot, results: &[Out]) -> Vec<Op> {
    let n = ops.len();
    let end = start
        + ops[start..]
            .iter()
            .position(|op| !op.is_total())
            .unwrap_or(n - start);
    if end == start || end == n {
        return ops;
    }
    // The graph of the ops after the arithmetic, `end..=n` (`n`: the program's end).
    let mut preds: Vec<Vec<usize>> = vec![Vec::new(); n + 1];
    for (pc, op) in ops.iter().enumerate().skip(end) {
        if !matches!(op, Op::Jump(_)) {
            preds[pc + 1].push(pc);
        }
        if let Some(to) = op.target() {
            preds[to as usize].push(pc);
        }
    }
    // Immediate dominators: a node's predecessors come before it, so one pass in order.
    let mut idom: Vec<Option<usize>> = vec![None; n + 1];
    idom[end] = Some(end);
    let meet = |idom: &[Option<usize>], mut a: usize, mut b: usize| {
        while a != b {
            if a > b {
                a = idom[a].expect("a reached node has a dominator");
            } else {
                b = idom[b].expect("a reached node has a dominator");
            }
        }
        a
    };
    for pc in end + 1..=n {
        let mut d = None;
        for &p in &preds[pc] {
            if idom[p].is_some() {
                d = Some(d.map_or(p, |d| meet(&idom, d, p)));
            }
        }
        idom[pc] = d;
    }
    // No edge fired after the last write of `fired`. Where that is not reached, nothing moves.
    let settled = ops
        .iter()
        .rposition(|op| op.writes().is_some_and(|(d, _)| d == fired))
        .map_or(n, |pc| pc + 1);
    if idom[settled].is_none() {
        return ops;
    }
    // Who writes and who reads each slot (by slot, so that long programs stay linear).
    let mut writers: HashMap<Slot, Vec<usize>> = HashMap::new();
    let mut readers: HashMap<Slot, Vec<usize>> = HashMap::new();
    for (pc, op) in ops.iter().enumerate().skip(start) {
        if let Some((d, w)) = op.writes() {
            for s in d..d + w as Slot {
                writers.entry(s).or_default().push(pc);
            }
        }
        for (r, w) in op.reads().iter() {
            for s in r..r + w as Slot {
                readers.entry(s).or_default().push(pc);
            }
        }
    }
    let results: HashSet<Slot> = results
        .iter()
        .flat_map(|r| r.slot..r.slot + r.width as Slot)
        .collect();
    // Where each arithmetic op goes: before the op at that index (`end` is where it is now).
    let mut at = vec![end; end];
    for i in (start..end).rev() {
        let Some((d, w)) = ops[i].writes() else {
            continue;
        };
        let written = d..d + w as Slot;
        // Another writer of its result, or a later writer of what it reads: it stays.
        let pinned = written.clone().any(|s| writers[&s].iter().any(|&k| k != i))
            || ops[i].reads().iter().any(|(r, w)| {
                (r..r + w as Slot)
                    .any(|s| writers.get(&s).is_some_and(|k| k.iter().any(|&k| k > i)))
            });
        if pinned {
            continue;
        }
        let mut point: Option<usize> = None;
        let mut used_at = |pc: usize| point = Some(point.map_or(pc, |p| meet(&idom, p, pc)));
        for s in written.clone() {
            for &pc in readers.get(&s).map_or(&[][..], Vec::as_slice) {
                if pc >= end {
                    if idom[pc].is_some() {
                        used_at(pc);
                    }
                } else if pc > i {
                    used_at(at[pc]);
                }
            }
        }
        if written.clone().any(|s| results.contains(&s)) {
            used_at(settled);
        }
        at[i] = point.unwrap_or(end);
    }
    // The program again, each moved op just before its point, in their first order; a jump to a
    // point lands on the first op moved there.
    let mut placed: Vec<Vec<Op>> = vec![Vec::new(); n + 1];
    for i in start..end {
        placed[at[i]].push(ops[i]);
    }
    let mut index = vec![0u32; n + 1];
    let mut out = Vec::with_capacity(n);
    out.extend_from_slice(&ops[..start]);
    for pc in end..=n {
        index[pc] = out.len() as u32;
        out.append(&mut placed[pc]);
        if pc < n {
            out.push(ops[pc]);
        }
    }
    for op in &mut out[start..] {
        *op = op.retarget(|to| index[to as usize]);
    }
    out
}

/// Branches on a constant operand take it as an immediate (`BranchK`, `BranchWithinK`): the
/// constant loads before `start` set a slot that nothing else writes, to a finite value, so its
/// finiteness check passes and its value is known.
fn inline_constants(ops: &mut [Op], start: usize) {
    // The constant loads' values by slot, and how many ops write each slot.
    let mut loads: HashMap<Slot, f64> = HashMap::new();
    for op in &ops[..start] {
        if let Op::Const(d, v) = *op {
            loads.insert(d, v);
        }
    }
    let mut writers: HashMap<Slot, u32> = HashMap::new();
    for (d, w) in ops.iter().filter_map(Op::writes) {
        for s in d..d + w as Slot {
            if loads.contains_key(&s) {
                *writers.entry(s).or_default() += 1;
            }
        }
    }
    let known = |s: Slot| {
        let v = *loads.get(&s)?;
        (writers[&s] == 1 && v.is_finite()).then_some(v)
    };
    for op in &mut ops[start..] {
        *op = match *op {
            Op::Branch(a, b, cmp, tol, site, to) => match known(b) {
                Some(y) => Op::BranchK(a, cmp, cmp.bound(y, tol), site, to),
                None => continue,
            },
            Op::BranchWithin(a, b, w, site, to) => match (known(b), known(w)) {
                (Some(y), Some(w)) => Op::BranchWithinK(a, y, w, site, to),
                _ => continue,
            },
            _ => continue,
        };
    }
}

/// The superinstruction doing `a` then `b`, if there is one.
fn pair(a: Op, b: Op) -> Option<Op> {
    match (a, b) {
        // e = x − y; n = norm(e), with n right after e.
        (Op::Sub2(e, x, y), Op::Norm(n, v)) if v == e && n == e + 2 => Some(Op::SubNorm(e, x, y)),
        // s = k / n; d = s · v, with d right after s, v not s (else it read the new s).
        (Op::Div(s, k, n), Op::Scale2(d, s2, v))
            if s2 == s && d == s + 1 && v != s && v + 1 != s =>
        {
            Some(Op::DivScale2(s, k, n, v))
        }
        // m = a · b; m + c, with c not m.
        (Op::Mul(m, a, b), Op::Add(d, m2, c)) if m2 == m && d == m + 1 && c != m => {
            Some(Op::MulAdd(m, a, b, c))
        }
        // m = a · b; c · m.
        (Op::Mul(m, a, b), Op::Mul(d, c, m2)) if m2 == m && d == m + 1 && c != m => {
            Some(Op::MulMul(m, a, b, c))
        }
        // s = a − b; c · s.
        (Op::Sub(s, a, b), Op::Mul(d, c, s2)) if s2 == s && d == s + 1 && c != s => {
            Some(Op::SubMul(s, a, b, c))
        }
        // q = a / b; −q.
        (Op::Div(q, a, b), Op::Neg(d, q2)) if q2 == q && d == q + 1 => Some(Op::DivNeg(q, a, b)),
        // r = rotate(v) by a constant angle; dot(r, b), with b not overlapping r.
        (Op::RotateK(r, v, c, s), Op::Dot(d, r2, b))
            if r2 == r && d == r + 2 && b + 1 != r && b != r && b != r + 1 =>
        {
            Some(Op::RotateKDot(r, v, b, c, s))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_fuse_and_jumps_follow() {
        let code = Code::new(
            vec![
                Op::Const(9, 2.0),
                Op::Sub2(10, 0, 2),
                Op::Norm(12, 10),
                Op::Div(13, 9, 12),
                Op::Scale2(14, 13, 10),
                Op::JumpIfFalse(4, 7),
                Op::Const(16, 1.0),
                Op::JumpIfFalse(4, 9),
                Op::Const(16, 2.0),
                Op::Const(17, 3.0),
            ],
            1,
        );
        let fused = fuse(&code, 99, &[]);
        assert_eq!(
            fused.ops(),
            [
                Op::Const(9, 2.0),
                Op::SubNorm(10, 0, 2),
                Op::DivScale2(13, 9, 12, 10),
                Op::JumpIfFalse(4, 7),
                Op::Const(16, 1.0),
                Op::JumpIfFalse(4, 7),
                Op::Const(16, 2.0),
                Op::Const(17, 3.0),
            ]
        );
        for sensed in [0.0, 1.0] {
            let mut a = vec![0.0; 18];
            a[..5].copy_from_slice(&[1.5, -2.0, 0.25, 7.0, sensed]);
            let mut b = a.clone();
            code.run(&mut a).unwrap();
            fused.run(&mut b).unwrap();
            assert_eq!(a, b, "bit for bit");
        }
    }

    #[test]
    fn a_pair_split_by_a_jump_target_or_reading_the_new_value_stays() {
        // The Norm is a jump target: it runs without the Sub2.
        let split = vec![Op::JumpIfFalse(0, 2), Op::Sub2(10, 0, 2), Op::Norm(12, 10)];
        assert_eq!(fuse(&Code::new(split.clone(), 0), 99, &[]).ops(), split);
        // The Scale2 reads the slot the Div wrote as part of its vector.
        let overlap = vec![Op::Div(13, 9, 12), Op::Scale2(14, 13, 12)];
        assert_eq!(fuse(&Code::new(overlap.clone(), 0), 99, &[]).ops(), overlap);
    }

    #[test]
    fn a_jump_lands_past_the_tests_its_way_decides() {
        use crate::ops::Cmp;
        // Two conjunctions on `s` (slot 0) and x (slot 1), as a guard's: `s and x > 0 and
        // x < 5`, then `s and x <= 0`. A failed `x > 0` knows s and x <= 0: it goes straight to
        // the second edge; a failed `x < 5` knows s and x > 0: past the second conjunction.
        let mut ops = vec![
            Op::JumpIfFalse(0, 5),              // 0
            Op::BranchK(1, Cmp::Gt, 0.0, 0, 5), // 1
            Op::BranchK(1, Cmp::Lt, 5.0, 1, 5), // 2
            Op::Const(9, 1.0),                  // 3: the first edge
            Op::Jump(10),                       // 4
            Op::JumpIfFalse(0, 9),              // 5
            Op::BranchK(1, Cmp::Le, 0.0, 2, 9), // 6
            Op::Const(9, 2.0),                  // 7: the second edge
            Op::Jump(10),                       // 8
            Op::Const(9, -1.0),                 // 9: none
        ];
        let plain = Code::new(ops.clone(), 0);
        thread_known(&mut ops);
        assert_eq!(ops[0], Op::JumpIfFalse(0, 9), "s false: no edge");
        assert_eq!(ops[1], Op::BranchK(1, Cmp::Gt, 0.0, 0, 7), "s, x <= 0");
        assert_eq!(ops[2], Op::BranchK(1, Cmp::Lt, 5.0, 1, 9), "s, x > 0");
        let threaded = Code::new(ops, 0);
        for (s, x) in [(0.0, 1.0), (1.0, -1.0), (1.0, 0.0), (1.0, 3.0), (1.0, 7.0)] {
            let mut a = vec![0.0; 10];
            a[..2].copy_from_slice(&[s, x]);
            let mut b = a.clone();
            plain.run(&mut a).unwrap();
            threaded.run(&mut b).unwrap();
            assert_eq!(a, b, "s = {s}, x = {x}");
        }
        // A write of x between forgets what was known of it: the jump at 2 does not know
        // x > 0 any more; the one at 0, whose way has no write, does know x <= 0.
        let mut ops = vec![
            Op::BranchK(1, Cmp::Gt, 0.0, 0, 3),
            Op::Const(1, -4.0),
            Op::JumpIfFalse(0, 3),
            Op::BranchK(1, Cmp::Gt, 0.0, 1, 5),
            Op::Const(9, 2.0),
        ];
        thread_known(&mut ops);
        assert_eq!(ops[0], Op::BranchK(1, Cmp::Gt, 0.0, 0, 5));
        assert_eq!(ops[2], Op::JumpIfFalse(0, 3));
    }
}
