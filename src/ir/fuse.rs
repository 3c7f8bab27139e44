//! `fuse`: a peephole pass over the executor's step programs: jumps threaded, pairs of ops
//! replaced by the table's superinstructions (`ops::Op::SubNorm`, `DivScale2`, `MulAdd`,
//! `MulMul`, `SubMul`, `DivNeg`, `RotateKDot`: the shapes of vector-field laws such as
//! `k(|e|) / |e| · e`), and a branch on a constant slot given the constant as an immediate
//! (`BranchK`, `BranchWithinK`: a guard's comparison with a parameter). Each op of a step program
//! costs a dispatch and a round trip through the frame; the pass removes about a fifth of the
//! ops navigation.ha's steps run, and the finiteness checks of constants.
//!
//! **Invariant:** a fused program computes what the program did, bit for bit: a superinstruction
//! writes every slot the pair wrote, by the same floating-point operations in the same order, and
//! is formed only when the second op reads the first one's result and nothing else the first
//! wrote, and no jump lands between them. Only `CBehaviour::step` is fused: the checker reads the
//! other programs by their shapes (`analysis::interp`'s tight enclosures).

use super::vm::{Op, Slot};
use super::Code;

/// `code` with its jumps threaded and its fusable pairs fused.
pub fn fuse(code: &Code) -> Code {
    let mut ops = code.ops().to_vec();
    thread(&mut ops);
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
    Code::new(out, start)
}

/// Branches on a constant operand take it as an immediate (`BranchK`, `BranchWithinK`): the
/// constant loads before `start` set a slot that nothing else writes, to a finite value, so its
/// finiteness check passes and its value is known.
fn inline_constants(ops: &mut [Op], start: usize) {
    // The constant loads' slots and values, and how many ops write each slot.
    let loads: Vec<(Slot, f64)> = ops[..start]
        .iter()
        .filter_map(|op| match *op {
            Op::Const(d, v) if v.is_finite() => Some((d, v)),
            _ => None,
        })
        .collect();
    let mut writers = vec![0u32; loads.len()];
    for (d, w) in ops.iter().filter_map(Op::writes) {
        for (k, &(s, _)) in loads.iter().enumerate() {
            writers[k] += u32::from((d..d + w as Slot).contains(&s));
        }
    }
    let known = |s: Slot| {
        let k = loads.iter().position(|&(c, _)| c == s)?;
        (writers[k] == 1).then_some(loads[k].1)
    };
    for op in &mut ops[start..] {
        *op = match *op {
            Op::Branch(a, b, cmp, tol, site, to) => match known(b) {
                Some(y) if known(a).is_none() => Op::BranchK(a, cmp, cmp.bound(y, tol), site, to),
                _ => continue,
            },
            Op::BranchWithin(a, b, w, site, to) => match (known(a), known(b), known(w)) {
                (None, Some(y), Some(w)) => Op::BranchWithinK(a, y, w, site, to),
                _ => continue,
            },
            _ => continue,
        };
    }
}

/// A jump to a jump that must go on (an unconditional one, or one on the same slot and the same
/// truth) goes straight to where that one goes. Targets are forward, so this ends.
fn thread(ops: &mut [Op]) {
    for i in 0..ops.len() {
        loop {
            let next = match (
                ops[i],
                ops.get(ops[i].target().unwrap_or(u32::MAX) as usize),
            ) {
                (Op::Jump(_), Some(&Op::Jump(to))) => Op::Jump(to),
                (Op::JumpIfFalse(c, _), Some(&Op::JumpIfFalse(c2, to))) if c == c2 => {
                    Op::JumpIfFalse(c, to)
                }
                (Op::JumpIfTrue(c, _), Some(&Op::JumpIfTrue(c2, to))) if c == c2 => {
                    Op::JumpIfTrue(c, to)
                }
                _ => break,
            };
            ops[i] = next;
        }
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
        let fused = fuse(&code);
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
        assert_eq!(fuse(&Code::new(split.clone(), 0)).ops(), split);
        // The Scale2 reads the slot the Div wrote as part of its vector.
        let overlap = vec![Op::Div(13, 9, 12), Op::Scale2(14, 13, 12)];
        assert_eq!(fuse(&Code::new(overlap.clone(), 0)).ops(), overlap);
    }
}
