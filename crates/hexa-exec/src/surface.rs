//! Guard surfaces at a point, with dual numbers: which side of each comparison the state is on
//! an instant later along a flow, the gradient of a surface function, and Newton projection of a
//! point onto a surface.
//!
//! A comparison whose surface function `s` is within `SURFACE_TOL` (relative to its operands) of
//! zero is *on* its surface; there its truth an instant later along a direction `d` is decided by
//! the sign of the derivative `∇s·d`. A derivative within `DIR_TOL` (relative to the operands and
//! to |d|) counts as tangent: the state slides along the surface and the comparison keeps the
//! value it has on the surface itself.

use hexa_core::interp::{self, Cmp, Dual, Hooks};
use hexa_core::interval::Tri;
use hexa_core::ir::{Code, Compiled};
use hexa_core::ports::Rate;
use hexa_core::sema::model::{BehaviourId, EdgeId, Model};
use hexa_syntax::ast::Type;

/// Zero, one and the unknown rate in `f64`, for [`Dynamics::flow_dir`]: NaN, which a
/// derivative that depends on it carries.
pub const F64_DIR: [f64; 3] = [0.0, 1.0, f64::NAN];

/// How the state moves at a point, as the checker models it and the executor's sliding mode
/// tests it: the variables by their `der` values, `t` and `dwell` at 1 s/s, and each input as
/// its port's declared motion (`hexa_core::ports::Rate`): held, the integral of an output port
/// (at the value the behaviour sends there; held when no output of the automaton is bound to
/// that port), or unknown; and which state slots a gradient is taken over.
///
/// An unknown rate is a value of the direction's domain that stands for every rate: an
/// interval of every finite number, so that what is proved holds for each; NaN in `f64`, so
/// that a derivative that depends on it is NaN and nothing is decided from it ([`germ`]).
pub struct Dynamics<'a> {
    pub code: &'a Compiled,
    pub state_len: usize,
    /// The real state slots that gradients are taken over.
    pub moving: Vec<usize>,
    /// Per input whose port integrates an output the automaton writes: its first slot, the
    /// output's index and the width.
    integrals: Vec<(usize, usize, usize)>,
    /// Per input whose port declares no motion: its first slot and width.
    unknown: Vec<(usize, usize)>,
}

impl<'a> Dynamics<'a> {
    /// The dynamics of `model` with gradients over `moving`.
    pub fn new(model: &Model, code: &'a Compiled, moving: Vec<usize>) -> Dynamics<'a> {
        let mut integrals = Vec::new();
        let mut unknown = Vec::new();
        for (i, x) in model.inputs.iter().enumerate() {
            let at = code.layout.input[i] as usize;
            let w = if x.ty == Type::Vec2 { 2 } else { 1 };
            match model.ports.rate(x.port) {
                Rate::Zero => {}
                Rate::Output(of) => {
                    if let Some(o) = model.output_for(of) {
                        integrals.push((at, o.index(), w));
                    }
                }
                Rate::Unknown => unknown.push((at, w)),
            }
        }
        Dynamics {
            code,
            state_len: code.layout.state_len as usize,
            moving,
            integrals,
            unknown,
        }
    }

    /// The dynamics of a run: gradients over every real state slot (inputs, variables, entry
    /// values, `t`, `dwell`).
    pub fn of_run(model: &Model, code: &'a Compiled) -> Dynamics<'a> {
        let l = &code.layout;
        let mut boolean = vec![false; l.state_len as usize];
        for (i, x) in model.inputs.iter().enumerate() {
            boolean[l.input[i] as usize] = x.ty == Type::Bool;
        }
        for (i, x) in model.vars.iter().enumerate() {
            boolean[l.var[i] as usize] = x.ty == Type::Bool;
        }
        for (i, x) in model.entries.iter().enumerate() {
            boolean[l.entry[i] as usize] = x.expr.ty == Type::Bool;
        }
        let moving = (0..boolean.len()).filter(|&s| !boolean[s]).collect();
        Dynamics::new(model, code, moving)
    }

    /// The direction read off a frame where `b`'s flows code has run, in any value domain:
    /// `zero`, `one` and `unknown` (an unknown rate, see [`Dynamics`]) of the domain.
    pub fn flow_dir<T: Copy>(
        &self,
        b: BehaviourId,
        f: &[T],
        [zero, one, unknown]: [T; 3],
    ) -> Vec<T> {
        let mut dir = vec![zero; self.state_len];
        self.flow_dir_into(b, f, [zero, one, unknown], &mut dir);
        dir
    }

    /// [`Dynamics::flow_dir`] into `dir` (`state_len` long), allocating nothing.
    pub fn flow_dir_into<T: Copy>(
        &self,
        b: BehaviourId,
        f: &[T],
        [zero, one, unknown]: [T; 3],
        dir: &mut [T],
    ) {
        let cb = &self.code.behaviours[b.index()];
        dir.fill(zero);
        for (vi, d) in cb.ders.iter().enumerate() {
            if let Some(d) = d {
                let at = self.code.layout.var[vi] as usize;
                for k in 0..d.width as usize {
                    dir[at + k] = f[d.slot as usize + k];
                }
            }
        }
        for &(at, o, w) in &self.integrals {
            let out = cb.outputs[o];
            for k in 0..w {
                dir[at + k] = f[out.slot as usize + k];
            }
        }
        for &(at, w) in &self.unknown {
            dir[at..at + w].fill(unknown);
        }
        dir[self.code.layout.time as usize] = one;
        dir[self.code.layout.dwell as usize] = one;
    }

    /// The direction the state moves in behaviour `b` at the frame (its flows code runs on it).
    pub fn flow_point(&self, b: BehaviourId, f: &mut [f64]) -> Option<Vec<f64>> {
        let mut dir = vec![0.0; self.state_len];
        self.flow_point_into(b, f, &mut dir)?;
        Some(dir)
    }

    /// [`Dynamics::flow_point`] into `dir` (`state_len` long), allocating nothing.
    pub fn flow_point_into(&self, b: BehaviourId, f: &mut [f64], dir: &mut [f64]) -> Option<()> {
        let cb = &self.code.behaviours[b.index()];
        cb.flows.run(f).ok()?;
        self.flow_dir_into(b, f, F64_DIR, dir);
        Some(())
    }

    /// Buffers for the germs and flow directions at frames of this code, sized once: with them
    /// [`Dynamics::rate_along`] and [`germ_into`] allocate nothing.
    pub fn scratch(&self) -> Scratch {
        let n = self.code.frame().len();
        let comparisons = self
            .code
            .edges
            .iter()
            .map(|e| e.guard.ops().len())
            .max()
            .unwrap_or(0);
        Scratch {
            frame: vec![0.0; n],
            dir: vec![0.0; self.state_len],
            germ: GermScratch::with_capacity(n, comparisons),
            point: vec![0.0; n],
            filippov: FilippovScratch::with_capacity(n, self.state_len, comparisons),
        }
    }

    /// ∇s·f_b at the frame `f`: how fast `b`'s flow there moves the surface function of the
    /// comparison at `pc` of the guard of `e`, per second; `None` when the code traps or the
    /// comparison is not reached. Allocates nothing (the buffers are `sc`'s).
    pub fn rate_along(
        &self,
        b: BehaviourId,
        e: EdgeId,
        pc: usize,
        f: &[f64],
        sc: &mut Scratch,
    ) -> Option<f64> {
        sc.frame.copy_from_slice(f);
        self.flow_point_into(b, &mut sc.frame, &mut sc.dir)?;
        let ce = &self.code.edges[e.index()];
        germ_into(self, &ce.guard, ce.guard_out, f, &sc.dir, &mut sc.germ)?;
        let ds = sc.germ.atoms.iter().find(|x| x.pc == pc)?.ds;
        (!ds.is_nan()).then_some(ds)
    }

    /// The point where the run switching from `a` by `e` at the frame `f` meets the guard's
    /// surface, into `sc.point`: `f` moved back along `a`'s flow by the first-order distance
    /// to the comparison nearest its surface (the run locates a crossing in time, to
    /// `event_tol`, not onto the surface). An input whose rate is unknown stays where it is.
    /// `None` when the code traps. Allocates nothing.
    pub fn switch_point(
        &self,
        a: BehaviourId,
        e: EdgeId,
        f: &[f64],
        sc: &mut Scratch,
    ) -> Option<()> {
        sc.frame.copy_from_slice(f);
        self.flow_point_into(a, &mut sc.frame, &mut sc.dir)?;
        let ce = &self.code.edges[e.index()];
        germ_into(self, &ce.guard, ce.guard_out, f, &sc.dir, &mut sc.germ)?;
        sc.point.clear();
        sc.point.extend_from_slice(f);
        let crossed = (sc.germ.atoms.iter())
            .filter(|x| x.ds != 0.0 && x.ds.is_finite())
            .min_by(|x, y| x.s.abs().total_cmp(&y.s.abs()));
        if let Some(at) = crossed {
            let back = at.s / at.ds;
            for (i, d) in sc.dir.iter().enumerate().filter(|(_, d)| !d.is_nan()) {
                sc.point[i] -= back * d;
            }
        }
        Some(())
    }

    /// Whether the invariants of `b` hold at the frame; `None` on a trap.
    pub fn invariant_holds(&self, b: BehaviourId, f: &mut [f64]) -> Option<bool> {
        let cb = &self.code.behaviours[b.index()];
        cb.invariant.run(f).ok()?;
        Some(f[cb.holds as usize] != 0.0)
    }

    /// The frame after the jump of `e` from the frame `f`: its resets, `dwell` 0, the `entry`
    /// values taken.
    pub fn after_jump(&self, e: EdgeId, f: &[f64]) -> Option<Vec<f64>> {
        let mut g = Vec::with_capacity(f.len());
        self.after_jump_into(e, f, &mut g)?;
        Some(g)
    }

    /// [`Dynamics::after_jump`] into `g`, which allocates nothing once it has room for a frame.
    pub fn after_jump_into(&self, e: EdgeId, f: &[f64], g: &mut Vec<f64>) -> Option<()> {
        g.clear();
        g.extend_from_slice(f);
        self.code.edges[e.index()].resets.run(g).ok()?;
        g[self.code.layout.dwell as usize] = 0.0;
        self.code.entry_capture.run(g).ok()?;
        Some(())
    }

    /// The direction `b`'s flow moves the frame `f` in, into `dir` (`state_len` long), with `run`
    /// the frame its flows code runs on (a copy of `f`); neither allocates once it has room.
    fn flow_at(
        &self,
        b: BehaviourId,
        f: &[f64],
        run: &mut Vec<f64>,
        dir: &mut Vec<f64>,
    ) -> Option<()> {
        run.clear();
        run.extend_from_slice(f);
        dir.clear();
        dir.resize(self.state_len, 0.0);
        self.flow_point_into(b, run, dir)
    }
}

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

/// The buffers of [`Dynamics::rate_along`] (a frame, a direction, a germ's), of a test point
/// (`point`, a frame) and of [`filippov_in`].
#[derive(Default)]
pub struct Scratch {
    pub frame: Vec<f64>,
    pub dir: Vec<f64>,
    pub germ: GermScratch,
    pub point: Vec<f64>,
    pub filippov: FilippovScratch,
}

/// The buffers of [`germ_into`]: the dual-number frame and the comparisons met (after a call,
/// those of that call).
#[derive(Default)]
pub struct GermScratch {
    dual: Vec<Dual<f64>>,
    pub atoms: Vec<Atom>,
}

impl GermScratch {
    /// Room for a frame of `n` slots and `comparisons` comparisons met.
    pub fn with_capacity(n: usize, comparisons: usize) -> GermScratch {
        GermScratch {
            dual: Vec::with_capacity(n),
            atoms: Vec::with_capacity(comparisons),
        }
    }
}

/// The buffers of [`filippov_in`]: frames (a copy to run code on, the frames after the first
/// and the second jump), directions (f_A, −f_A, f_B, f_A after the second jump, a gradient's
/// pass), the gradients of the two crossings and the unit normal, and a germ's.
#[derive(Default)]
pub struct FilippovScratch {
    run: Vec<f64>,
    f2: Vec<f64>,
    f3: Vec<f64>,
    fa: Vec<f64>,
    back: Vec<f64>,
    fb: Vec<f64>,
    fa3: Vec<f64>,
    dir: Vec<f64>,
    n1: Vec<f64>,
    n2: Vec<f64>,
    unit: Vec<f64>,
    germ: GermScratch,
}

impl FilippovScratch {
    /// Room for frames of `n` slots, `state_len` state slots and `comparisons` comparisons per
    /// guard: [`filippov_in`] then allocates nothing.
    pub fn with_capacity(n: usize, state_len: usize, comparisons: usize) -> FilippovScratch {
        let frame = || Vec::with_capacity(n);
        let state = || Vec::with_capacity(state_len);
        FilippovScratch {
            run: frame(),
            f2: frame(),
            f3: frame(),
            fa: state(),
            back: state(),
            fb: state(),
            fa3: state(),
            dir: state(),
            n1: state(),
            n2: state(),
            unit: state(),
            germ: GermScratch::with_capacity(n, comparisons),
        }
    }
}

struct Germ<'s> {
    dmag: f64,
    atoms: &'s mut Vec<Atom>,
    /// A comparison on its surface whose derivative is NaN (it depends on an unknown rate): its
    /// truth an instant later is not decided, nor is the program's.
    undecided: bool,
}

impl Hooks<Dual<f64>> for Germ<'_> {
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
        if s.d.is_nan() {
            self.undecided = true;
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

/// The dual-number frame at `f` moving along `dir` (over the state slots), into `d`.
fn dual_frame_into(dy: &Dynamics, f: &[f64], dir: &[f64], d: &mut Vec<Dual<f64>>) {
    d.clear();
    d.extend(f.iter().map(|&v| Dual::new(v, 0.0)));
    for (i, &t) in dir.iter().enumerate().take(dy.state_len) {
        d[i].d = t;
    }
}

/// The truth of a boolean program an instant later along `dir`, and the comparisons it met;
/// `None` where the code traps, or where a comparison on its surface moves at a rate that is
/// not known (its derivative is NaN: it reads an input whose motion is not declared).
pub fn germ(
    dy: &Dynamics,
    code: &Code,
    out: u32,
    f: &[f64],
    dir: &[f64],
) -> Option<(bool, Vec<Atom>)> {
    let mut sc = GermScratch::default();
    let holds = germ_into(dy, code, out, f, dir, &mut sc)?;
    Some((holds, sc.atoms))
}

/// [`germ`] with its buffers in `sc` (the comparisons met in `sc.atoms`): allocates nothing once
/// they are as large as the frame and the comparisons ([`Dynamics::scratch`]).
pub fn germ_into(
    dy: &Dynamics,
    code: &Code,
    out: u32,
    f: &[f64],
    dir: &[f64],
    sc: &mut GermScratch,
) -> Option<bool> {
    dual_frame_into(dy, f, dir, &mut sc.dual);
    let dmag = dir.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    sc.atoms.clear();
    let mut h = Germ {
        dmag,
        atoms: &mut sc.atoms,
        undecided: false,
    };
    interp::run(code.ops(), &mut sc.dual, &mut h).ok()?;
    if h.undecided {
        return None;
    }
    Some(sc.dual[out as usize].v != 0.0)
}

/// The guard of `e` an instant later along `dir`.
pub fn guard_germ(dy: &Dynamics, e: EdgeId, f: &[f64], dir: &[f64]) -> Option<(bool, Vec<Atom>)> {
    let ce = &dy.code.edges[e.index()];
    germ(dy, &ce.guard, ce.guard_out, f, dir)
}

/// The value and the gradient (over the state slots) of the surface function of the comparison
/// at `pc` of `code`; `None` when the comparison is not reached or the code traps.
pub fn gradient(dy: &Dynamics, code: &Code, pc: usize, f: &[f64]) -> Option<(f64, Vec<f64>)> {
    let (mut grad, mut dir) = (Vec::new(), Vec::new());
    let value = gradient_into(
        dy,
        code,
        pc,
        f,
        (&mut grad, &mut dir),
        &mut GermScratch::default(),
    )?;
    Some((value, grad))
}

/// [`gradient`]: the value, with the gradient into `grad` (`dir` a pass's direction); allocates
/// nothing once the buffers have room for the state and the germ's.
pub fn gradient_into(
    dy: &Dynamics,
    code: &Code,
    pc: usize,
    f: &[f64],
    (grad, dir): (&mut Vec<f64>, &mut Vec<f64>),
    sc: &mut GermScratch,
) -> Option<f64> {
    for v in [&mut *grad, &mut *dir] {
        v.clear();
        v.resize(dy.state_len, 0.0);
    }
    let mut value = None;
    // One pass for the value even when nothing is free.
    let passes = dy.moving.len().max(1);
    for k in 0..passes {
        let s = dy.moving.get(k).copied();
        if let Some(s) = s {
            dir[s] = 1.0;
        }
        germ_into(dy, code, 0, f, dir, sc)?;
        if let Some(s) = s {
            dir[s] = 0.0;
        }
        let a = sc.atoms.iter().find(|a| a.pc == pc)?;
        value = Some(a.s);
        if let Some(s) = s {
            grad[s] = a.ds;
        }
    }
    value
}

/// The op indices of the comparisons in a program (value comparisons and fused branches).
pub fn comparisons(code: &Code) -> Vec<usize> {
    code.ops()
        .iter()
        .enumerate()
        .filter(|(_, op)| op.is_comparison())
        .map(|(i, _)| i)
        .collect()
}

/// a·b; a term whose one factor is 0 and the other NaN (a gradient that does not depend on a
/// slot, along an unknown rate of it) is left out: it is 0 whatever the rate.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .filter(|(x, y)| !((**x == 0.0 && y.is_nan()) || (x.is_nan() && **y == 0.0)))
        .map(|(x, y)| x * y)
        .sum()
}

pub fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// The first edge of `b` whose guard holds an instant later along `dir`; `None` on a trap.
pub fn first_along(
    dy: &Dynamics,
    b: BehaviourId,
    f: &[f64],
    dir: &[f64],
) -> Option<Option<EdgeId>> {
    first_along_in(dy, b, f, dir, &mut GermScratch::default())
}

/// [`first_along`] with a germ's buffers.
pub fn first_along_in(
    dy: &Dynamics,
    b: BehaviourId,
    f: &[f64],
    dir: &[f64],
    sc: &mut GermScratch,
) -> Option<Option<EdgeId>> {
    for &e in &dy.code.behaviours[b.index()].edges {
        let ce = &dy.code.edges[e.index()];
        if germ_into(dy, &ce.guard, ce.guard_out, f, dir, sc)? {
            return Some(Some(e));
        }
    }
    Some(None)
}

/// The surface the guard of `e` crosses at `f` along `dir`: the comparison (op index) on its
/// surface with the fastest non-tangent derivative, with its gradient into `grad` (`gdir` a
/// gradient pass's direction).
fn crossing_normal_in(
    dy: &Dynamics,
    e: EdgeId,
    (f, dir): (&[f64], &[f64]),
    (grad, gdir): (&mut Vec<f64>, &mut Vec<f64>),
    sc: &mut GermScratch,
) -> Option<usize> {
    let ce = &dy.code.edges[e.index()];
    germ_into(dy, &ce.guard, ce.guard_out, f, dir, sc)?;
    let pc = sc
        .atoms
        .iter()
        .filter(|a| a.on_surface && a.ds != 0.0)
        .max_by(|x, y| x.ds.abs().total_cmp(&y.ds.abs()))?
        .pc;
    gradient_into(dy, &ce.guard, pc, f, (grad, gdir), sc)?;
    (norm(grad) > 0.0).then_some(pc)
}

/// The unit normal within the state that moves along one of `flows` (inputs held constant do
/// not); `None` when the gradient has no such component.
pub fn unit_moving(grad: &[f64], flows: &[&[f64]]) -> Option<Vec<f64>> {
    let mut out = Vec::with_capacity(grad.len());
    unit_moving_into(grad, flows, &mut out)?;
    Some(out)
}

/// [`unit_moving`] into `out`, which allocates nothing once it has room for the gradient.
fn unit_moving_into(grad: &[f64], flows: &[&[f64]], out: &mut Vec<f64>) -> Option<()> {
    out.clear();
    out.extend(grad.iter().enumerate().map(|(i, g)| {
        if flows.iter().any(|f| f[i] != 0.0) {
            *g
        } else {
            0.0
        }
    }));
    let n = norm(out);
    if !(n.is_finite() && n > 0.0) {
        return None;
    }
    out.iter_mut().for_each(|g| *g /= n);
    Some(())
}

/// Filippov's condition at a point of the guard surface of `A -> B`, as found by [`filippov`].
#[derive(Debug, Clone, PartialEq)]
pub struct Filippov {
    /// The edge back, `B -> A`.
    pub e2: EdgeId,
    /// The comparison of the guard of `A -> B` whose surface the flows push into (op index).
    pub pc: usize,
    /// The comparison of the guard of `B -> A` crossed back (op index).
    pub pc2: usize,
    /// n·f_A and n·f_B, n the unit normal of the surface (within the state that moves).
    pub normal_a: f64,
    pub normal_b: f64,
    /// ∇s·f_A and ∇s·f_B, s the surface function of the comparison at `pc`: how fast each flow
    /// moves it, per second.
    pub rate_a: f64,
    pub rate_b: f64,
}

/// Filippov's condition for sliding between `a` and the target B of `e1` at the frame `f` (on
/// the surface of the guard of `e1`), the test of the checker's `chattering` and of the
/// executor's sliding mode:
/// 1. A flows there: no edge of A holds an instant before (along −f_A), A's invariant holds, and
///    an instant later along f_A the first edge of A that holds is A → B;
/// 2. after the jump (resets, entry values), no edge of B holds an instant after the crossing
///    (along f_A), and an instant later along f_B the first that holds leads back to A;
/// 3. after that jump A again flows into A → B, and the surfaces that the two guards cross are
///    one surface (their gradients are parallel, |cos| ≥ 0.999).
pub fn filippov(
    dy: &Dynamics,
    model: &Model,
    a: BehaviourId,
    e1: EdgeId,
    f: &[f64],
) -> Option<Filippov> {
    filippov_in(dy, model, a, e1, f, &mut FilippovScratch::default())
}

/// [`filippov`] with its buffers in `sc`: allocates nothing once they have room
/// ([`FilippovScratch::with_capacity`], as [`Dynamics::scratch`] sizes them), so that the
/// executor's chattering detector can test at a switch without allocating.
pub fn filippov_in(
    dy: &Dynamics,
    model: &Model,
    a: BehaviourId,
    e1: EdgeId,
    f: &[f64],
    sc: &mut FilippovScratch,
) -> Option<Filippov> {
    let b = model.edges[e1.index()].target;
    sc.run.clear();
    sc.run.extend_from_slice(f);
    if !dy.invariant_holds(a, &mut sc.run)? {
        return None;
    }
    dy.flow_at(a, f, &mut sc.run, &mut sc.fa)?;
    // 1. A flows into A -> B here.
    sc.back.clear();
    sc.back.extend(sc.fa.iter().map(|x| -x));
    if first_along_in(dy, a, f, &sc.back, &mut sc.germ)?.is_some() {
        return None;
    }
    if first_along_in(dy, a, f, &sc.fa, &mut sc.germ)? != Some(e1) {
        return None;
    }
    // 2. B, entered here, flows back.
    dy.after_jump_into(e1, f, &mut sc.f2)?;
    dy.flow_at(b, &sc.f2, &mut sc.run, &mut sc.fb)?;
    if first_along_in(dy, b, &sc.f2, &sc.fa, &mut sc.germ)?.is_some() {
        return None;
    }
    let e2 = first_along_in(dy, b, &sc.f2, &sc.fb, &mut sc.germ)??;
    if model.edges[e2.index()].target != a {
        return None;
    }
    // 3. ... into A, which flows into A -> B again.
    dy.after_jump_into(e2, &sc.f2, &mut sc.f3)?;
    dy.flow_at(a, &sc.f3, &mut sc.run, &mut sc.fa3)?;
    if first_along_in(dy, a, &sc.f3, &sc.fb, &mut sc.germ)?.is_some()
        || first_along_in(dy, a, &sc.f3, &sc.fa3, &mut sc.germ)? != Some(e1)
    {
        return None;
    }
    let pc = crossing_normal_in(dy, e1, (f, &sc.fa), (&mut sc.n1, &mut sc.dir), &mut sc.germ)?;
    let pc2 = crossing_normal_in(
        dy,
        e2,
        (&sc.f2, &sc.fb),
        (&mut sc.n2, &mut sc.dir),
        &mut sc.germ,
    )?;
    let cos = dot(&sc.n1, &sc.n2) / (norm(&sc.n1) * norm(&sc.n2));
    if cos.abs() < 0.999 {
        return None;
    }
    unit_moving_into(&sc.n1, &[&sc.fa, &sc.fb], &mut sc.unit)?;
    Some(Filippov {
        e2,
        pc,
        pc2,
        normal_a: dot(&sc.unit, &sc.fa),
        normal_b: dot(&sc.unit, &sc.fb),
        rate_a: dot(&sc.n1, &sc.fa),
        rate_b: dot(&sc.n1, &sc.fb),
    })
}
