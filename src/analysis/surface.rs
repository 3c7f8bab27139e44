//! Guard surfaces at a point, with dual numbers: which side of each comparison the state is on
//! an instant later along a flow, the gradient of a surface function, and Newton projection of a
//! point onto a surface.
//!
//! A comparison whose surface function `s` is within `SURFACE_TOL` (relative to its operands) of
//! zero is *on* its surface; there its truth an instant later along a direction `d` is decided by
//! the sign of the derivative `∇s·d`. A derivative within `DIR_TOL` (relative to the operands and
//! to |d|) counts as tangent: the state slides along the surface and the comparison keeps the
//! value it has on the surface itself.

use super::interp::{self, Cmp, Dual, Hooks};
use super::interval::Tri;
use super::space::Space;
use crate::ir::Code;
use crate::sema::model::{BehaviourId, EdgeId};

/// |s| ≤ SURFACE_TOL·(1 + operands) is on the surface.
pub const SURFACE_TOL: f64 = 1e-9;
/// |∇s·d| ≤ DIR_TOL·(1 + operands)·|d|∞ is tangent.
pub const DIR_TOL: f64 = 1e-9;

/// A comparison met during a germ evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atom {
    pub pc: usize,
    pub cmp: Cmp,
    pub s: f64,
    /// ∇s·d.
    pub ds: f64,
    pub on_surface: bool,
}

struct Germ {
    dmag: f64,
    atoms: Vec<Atom>,
}

impl Hooks<Dual<f64>> for Germ {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Dual<f64>, scale: f64) -> Tri {
        let on = s.v.abs() <= SURFACE_TOL * (1.0 + scale);
        self.atoms.push(Atom {
            pc,
            cmp,
            s: s.v,
            ds: s.d,
            on_surface: on,
        });
        if !on {
            return Tri::from_bool(cmp.holds(s.v));
        }
        let tangent = s.d.abs() <= DIR_TOL * (1.0 + scale) * self.dmag.max(1e-300);
        let future = if tangent { 0.0 } else { s.d };
        Tri::from_bool(match cmp {
            Cmp::Neg | Cmp::NonPos if future < 0.0 => true,
            Cmp::Neg | Cmp::NonPos if future > 0.0 => false,
            Cmp::NonZero if future != 0.0 => true,
            Cmp::Zero if future != 0.0 => false,
            _ => cmp.holds(0.0),
        })
    }
}

fn dual_frame(sp: &Space, f: &[f64], dir: &[f64]) -> Vec<Dual<f64>> {
    let mut d: Vec<Dual<f64>> = f.iter().map(|&v| Dual::new(v, 0.0)).collect();
    for (i, &t) in dir.iter().enumerate().take(sp.state_len) {
        d[i].d = t;
    }
    d
}

/// The truth of a boolean program an instant later along `dir`, and the comparisons it met;
/// `None` where the code traps.
pub fn germ(
    sp: &Space,
    code: &Code,
    out: u32,
    f: &[f64],
    dir: &[f64],
) -> Option<(bool, Vec<Atom>)> {
    let mut frame = dual_frame(sp, f, dir);
    let dmag = dir.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut h = Germ {
        dmag,
        atoms: Vec::new(),
    };
    interp::run(&code.ops, &mut frame, &mut h).ok()?;
    Some((frame[out as usize].v != 0.0, h.atoms))
}

/// The guard of `e` an instant later along `dir`.
pub fn guard_germ(sp: &Space, e: EdgeId, f: &[f64], dir: &[f64]) -> Option<(bool, Vec<Atom>)> {
    let ce = &sp.code.edges[e.index()];
    germ(sp, &ce.guard, ce.guard_out, f, dir)
}

/// The value and the gradient (over the state slots) of the surface function of the comparison
/// at `pc` of `code`; `None` when the comparison is not reached or the code traps.
pub fn gradient(sp: &Space, code: &Code, pc: usize, f: &[f64]) -> Option<(f64, Vec<f64>)> {
    let mut grad = vec![0.0; sp.state_len];
    let mut value = None;
    let slots: Vec<usize> = sp
        .free
        .iter()
        .copied()
        .filter(|&s| !sp.boolean[s])
        .collect();
    let mut dir = vec![0.0; sp.state_len];
    // One pass for the value even when nothing is free.
    let passes: Vec<Option<usize>> = if slots.is_empty() {
        vec![None]
    } else {
        slots.iter().map(|&s| Some(s)).collect()
    };
    for s in passes {
        if let Some(s) = s {
            dir[s] = 1.0;
        }
        let (_, atoms) = germ(sp, code, 0, f, &dir)?;
        if let Some(s) = s {
            dir[s] = 0.0;
        }
        let a = atoms.iter().find(|a| a.pc == pc)?;
        value = Some(a.s);
        if let Some(s) = s {
            grad[s] = a.ds;
        }
    }
    Some((value?, grad))
}

/// Newton steps x ← x − s ∇s / |∇s|² onto the surface of the comparison at `pc`, inside the
/// box; the point when |s| ends within the surface tolerance.
pub fn project(sp: &Space, code: &Code, pc: usize, x: &[f64]) -> Option<Vec<f64>> {
    let mut x = x.to_vec();
    for _ in 0..12 {
        let f = sp.point_frame(&x);
        let (s, g) = gradient(sp, code, pc, &f)?;
        let scale = 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if s.abs() <= 0.1 * SURFACE_TOL * scale {
            return Some(x);
        }
        let g2: f64 = g.iter().map(|v| v * v).sum();
        if g2.is_nan() || g2 <= 0.0 || !g2.is_finite() {
            return None;
        }
        for (i, xi) in x.iter_mut().enumerate().take(sp.state_len) {
            let b = sp.sampled[i];
            *xi = (*xi - s * g[i] / g2).clamp(b.lo, b.hi);
        }
    }
    let f = sp.point_frame(&x);
    let (s, _) = gradient(sp, code, pc, &f)?;
    let scale = 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (s.abs() <= SURFACE_TOL * scale).then_some(x)
}

/// The op indices of the comparisons in a program (value comparisons and fused branches).
pub fn comparisons(code: &Code) -> Vec<usize> {
    code.ops
        .iter()
        .enumerate()
        .filter(|(_, op)| op.is_comparison())
        .map(|(i, _)| i)
        .collect()
}

pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// The first edge of `b` whose guard holds an instant later along `dir`; `None` on a trap.
pub fn first_along(sp: &Space, b: BehaviourId, f: &[f64], dir: &[f64]) -> Option<Option<EdgeId>> {
    for &e in &sp.code.behaviours[b.index()].edges {
        let (holds, _) = guard_germ(sp, e, f, dir)?;
        if holds {
            return Some(Some(e));
        }
    }
    Some(None)
}
