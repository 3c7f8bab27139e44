//! One interpreter of `ir::vm::Op` for every value domain the checker uses.
//!
//! The compiled code is run on a frame of `V: Val` instead of `f64`: intervals (for proofs),
//! dual numbers over `f64` (for gradients and the direction of a flow at a surface) and dual
//! numbers over intervals (for bounds on how fast a guard quantity changes). Booleans are
//! three-valued ([`Tri`]); a `JumpIfFalse`/`JumpIfTrue` on an unknown condition does not jump, so
//! the right side of `and`/`or` is evaluated and `Op::And`/`Op::Or` combine the two, and both
//! branches of an `if` are, which `Op::Select` joins (their hull).
//!
//! Every comparison is turned into a *surface function* `s` (for `a < b`, `s = a − b`; for the
//! fat guard `|a − b| < d`, `s = |a − b| − d`, which covers both band edges) and handed to a
//! [`Hooks`] implementation, which decides its truth and may record it. Where the exact machine
//! would trap (a non-finite operand), the hook is told and decides whether to go on.

use crate::interval::{Interval, Tri};
use crate::ops::{self, Domain, Form, Op};

/// The sign test of a comparison's surface function (`ops::Test`).
pub use crate::ops::Test as Cmp;

/// What the interpreter needs of a domain beyond its arithmetic ([`Domain`], whose `f64`
/// implementation is the machine's).
pub trait Val: Domain {
    /// The truth of a boolean slot (0 false, otherwise true).
    fn truth(self) -> Tri;
    fn boolean(t: Tri) -> Self;
    /// Whether `self < o` (for choosing a branch of min, max, abs in derivatives).
    fn less(self, o: Self) -> Tri;
    /// A value that covers both (for an undecided branch).
    fn hull(self, o: Self) -> Self;
    /// `if c then self else o` for a condition of truth `c`: the hull where it is unknown (a
    /// domain that tracks jumps marks that one: the choice may switch there).
    fn select(c: Tri, a: Self, b: Self) -> Self;
    /// The magnitude of the value (the largest, for an interval), for relative tolerances.
    fn mag(self) -> f64;

    /// The value, known to be a component of the unit vector `e/|e|`: an enclosure bounds it
    /// to [−1, 1] (`Interval::unit_component`). A point is returned as it is.
    fn unit_component(self) -> Self {
        self
    }
    /// The value, known to be a component of `k/|e| · e` with `n` = `|e|`: an enclosure
    /// bounds it by `|k|` (`Interval::scaled_unit`). A point is returned as it is.
    fn scaled_unit(self, _k: Self, _n: Self) -> Self {
        self
    }
    /// `self / h` for `h` = `hypot(self, other)`, as a bound on the derivative of hypot:
    /// in [−1, 1] wherever h > 0, and at h = 0 the generalized gradient of this 1-Lipschitz
    /// function lies in the same range, so an enclosure is not undefined for the 0/0 there
    /// (a point's value is the machine's quotient, NaN at 0).
    fn unit_ratio(self, h: Self) -> Self {
        self.div(h).unit_component()
    }
}

impl Val for f64 {
    fn truth(self) -> Tri {
        Tri::from_bool(ops::truth(self))
    }
    fn boolean(t: Tri) -> f64 {
        ops::boolean(t == Tri::True)
    }
    fn less(self, o: f64) -> Tri {
        Tri::from_bool(self < o)
    }
    fn hull(self, _: f64) -> f64 {
        self
    }
    fn select(c: Tri, a: f64, b: f64) -> f64 {
        if c == Tri::True {
            a
        } else {
            b
        }
    }
    fn mag(self) -> f64 {
        f64::abs(self)
    }
}

/// Intervals enclose the machine: each operation's result contains the `f64` operation's result
/// at every point of its operands (and is flagged `nan` where that may be NaN).
impl Domain for Interval {
    fn konst(x: f64) -> Interval {
        Interval::point(x)
    }
    fn add(self, o: Self) -> Self {
        Interval::add(self, o)
    }
    fn sub(self, o: Self) -> Self {
        Interval::sub(self, o)
    }
    fn mul(self, o: Self) -> Self {
        Interval::mul(self, o)
    }
    fn div(self, o: Self) -> Self {
        Interval::div(self, o)
    }
    fn pow(self, o: Self) -> Self {
        Interval::pow(self, o)
    }
    fn neg(self) -> Self {
        Interval::neg(self)
    }
    fn sqr(self) -> Self {
        Interval::sqr(self)
    }
    fn abs(self) -> Self {
        Interval::abs(self)
    }
    fn sqrt(self) -> Self {
        Interval::sqrt(self)
    }
    fn exp(self) -> Self {
        Interval::exp(self)
    }
    fn ln(self) -> Self {
        Interval::ln(self)
    }
    fn sin(self) -> Self {
        Interval::sin(self)
    }
    fn cos(self) -> Self {
        Interval::cos(self)
    }
    fn tan(self) -> Self {
        Interval::tan(self)
    }
    fn sign(self) -> Self {
        Interval::sign(self)
    }
    fn atan2(self, x: Self) -> Self {
        Interval::atan2(self, x)
    }
    fn min(self, o: Self) -> Self {
        Interval::min(self, o)
    }
    fn max(self, o: Self) -> Self {
        Interval::max(self, o)
    }
    fn clamp(self, lo: Self, hi: Self) -> Self {
        Interval::clamp(self, lo, hi)
    }
    fn hypot(self, o: Self) -> Self {
        Interval::hypot(self, o)
    }
    fn maybe_nonfinite(self) -> bool {
        Interval::maybe_nonfinite(&self)
    }
}

impl Val for Interval {
    fn truth(self) -> Tri {
        if self.nan {
            Tri::Unknown
        } else if self.lo == 0.0 && self.hi == 0.0 {
            Tri::False
        } else if !self.contains(0.0) {
            Tri::True
        } else {
            Tri::Unknown
        }
    }
    fn boolean(t: Tri) -> Self {
        match t {
            Tri::False => Interval::point(0.0),
            Tri::True => Interval::point(1.0),
            Tri::Unknown => Interval::new(0.0, 1.0),
        }
    }
    fn less(self, o: Self) -> Tri {
        crate::interval::lt(self, o)
    }
    fn hull(self, o: Self) -> Self {
        Interval::hull(self, o)
    }
    fn select(c: Tri, a: Self, b: Self) -> Self {
        match c {
            Tri::True => a,
            Tri::False => b,
            Tri::Unknown => a.hull(b),
        }
    }
    fn mag(self) -> f64 {
        Interval::mag(&self)
    }
    fn unit_component(self) -> Self {
        Interval::unit_component(self)
    }
    fn scaled_unit(self, k: Self, n: Self) -> Self {
        Interval::scaled_unit(self, k, n)
    }
    fn unit_ratio(self, h: Self) -> Self {
        let nan = self.nan || h.nan;
        let r = self.div(h).unit_component();
        Interval { nan, ..r }
    }
}

/// A dual number: a value and its derivative along one direction (forward mode).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<S> {
    pub v: S,
    pub d: S,
}

impl<S: Val> Dual<S> {
    pub fn new(v: S, d: S) -> Self {
        Dual { v, d }
    }
    fn k(x: S) -> Self {
        Dual {
            v: x,
            d: S::konst(0.0),
        }
    }
    fn chain(self, v: S, dv: S) -> Self {
        Dual {
            v,
            d: dv.mul(self.d),
        }
    }
    fn pick(c: Tri, a: Self, b: Self) -> Self {
        match c {
            Tri::True => a,
            Tri::False => b,
            Tri::Unknown => Dual {
                v: a.v.hull(b.v),
                d: a.d.hull(b.d),
            },
        }
    }
}

impl<S: Val> Domain for Dual<S> {
    fn konst(x: f64) -> Self {
        Dual::k(S::konst(x))
    }
    fn add(self, o: Self) -> Self {
        Dual::new(self.v.add(o.v), self.d.add(o.d))
    }
    fn sub(self, o: Self) -> Self {
        Dual::new(self.v.sub(o.v), self.d.sub(o.d))
    }
    fn mul(self, o: Self) -> Self {
        Dual::new(self.v.mul(o.v), self.d.mul(o.v).add(self.v.mul(o.d)))
    }
    fn div(self, o: Self) -> Self {
        let q = self.v.div(o.v);
        // (a/b)' = (a' − q b') / b
        Dual::new(q, self.d.sub(q.mul(o.d)).div(o.v))
    }
    fn pow(self, o: Self) -> Self {
        let p = self.v.pow(o.v);
        // d(x^y) = y x^(y−1) dx + x^y ln(x) dy; the second term only when y varies.
        let one = S::konst(1.0);
        let dx = o.v.mul(self.v.pow(o.v.sub(one))).mul(self.d);
        let dy_zero = matches!(o.d.less(S::konst(0.0)), Tri::False)
            && matches!(S::konst(0.0).less(o.d), Tri::False);
        let d = if dy_zero {
            dx
        } else {
            dx.add(p.mul(self.v.ln()).mul(o.d))
        };
        Dual::new(p, d)
    }
    fn neg(self) -> Self {
        Dual::new(self.v.neg(), self.d.neg())
    }
    fn sqr(self) -> Self {
        Dual::new(self.v.sqr(), self.v.mul(self.d).mul(S::konst(2.0)))
    }
    fn abs(self) -> Self {
        self.chain(self.v.abs(), self.v.sign())
    }
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, S::konst(0.5).div(r))
    }
    fn exp(self) -> Self {
        let e = self.v.exp();
        self.chain(e, e)
    }
    fn ln(self) -> Self {
        self.chain(self.v.ln(), S::konst(1.0).div(self.v))
    }
    fn sin(self) -> Self {
        self.chain(self.v.sin(), self.v.cos())
    }
    fn cos(self) -> Self {
        self.chain(self.v.cos(), self.v.sin().neg())
    }
    fn tan(self) -> Self {
        let t = self.v.tan();
        self.chain(t, S::konst(1.0).add(t.mul(t)))
    }
    fn sign(self) -> Self {
        Dual::k(self.v.sign())
    }
    fn atan2(self, x: Self) -> Self {
        let r2 = x.v.mul(x.v).add(self.v.mul(self.v));
        let d = x.v.mul(self.d).sub(self.v.mul(x.d)).div(r2);
        Dual::new(self.v.atan2(x.v), d)
    }
    fn min(self, o: Self) -> Self {
        let v = self.v.min(o.v);
        let c = self.v.less(o.v);
        Dual {
            v,
            ..Dual::pick(c, self, o)
        }
    }
    fn max(self, o: Self) -> Self {
        let v = self.v.max(o.v);
        let c = o.v.less(self.v);
        Dual {
            v,
            ..Dual::pick(c, self, o)
        }
    }
    /// The value is `clamp`'s (NaN where lo > hi); the derivative is that of
    /// `max(lo, min(x, hi))`, the one of the operand that is the value.
    fn clamp(self, lo: Self, hi: Self) -> Self {
        let m = lo.max(self.min(hi));
        Dual::new(self.v.clamp(lo.v, hi.v), m.d)
    }
    /// The derivative of |(x, y)| is (x/h)·dx + (y/h)·dy, each x/h a component of the unit
    /// vector, in [−1, 1] (undefined at the origin, where hypot has no derivative).
    fn hypot(self, o: Self) -> Self {
        let h = self.v.hypot(o.v);
        let (ux, uy) = (self.v.unit_ratio(h), o.v.unit_ratio(h));
        Dual::new(h, ux.mul(self.d).add(uy.mul(o.d)))
    }
    fn maybe_nonfinite(self) -> bool {
        self.v.maybe_nonfinite()
    }
}

impl<S: Val> Val for Dual<S> {
    fn truth(self) -> Tri {
        self.v.truth()
    }
    fn boolean(t: Tri) -> Self {
        Dual::k(S::boolean(t))
    }
    fn less(self, o: Self) -> Tri {
        self.v.less(o.v)
    }
    fn hull(self, o: Self) -> Self {
        Dual::new(self.v.hull(o.v), self.d.hull(o.d))
    }
    fn select(c: Tri, a: Self, b: Self) -> Self {
        Dual::new(S::select(c, a.v, b.v), S::select(c, a.d, b.d))
    }
    fn mag(self) -> f64 {
        self.v.mag()
    }
    fn unit_component(self) -> Self {
        Dual::new(self.v.unit_component(), self.d)
    }
    fn scaled_unit(self, k: Self, n: Self) -> Self {
        Dual::new(self.v.scaled_unit(k.v, n.v), self.d)
    }
}

impl Cmp {
    /// The truth over an interval of s.
    pub fn on_interval(self, s: Interval) -> Tri {
        if s.nan {
            return Tri::Unknown;
        }
        let t = |b: bool| Tri::from_bool(b);
        match self {
            Cmp::Neg if s.hi < 0.0 => t(true),
            Cmp::Neg if s.lo >= 0.0 => t(false),
            Cmp::NonPos if s.hi <= 0.0 => t(true),
            Cmp::NonPos if s.lo > 0.0 => t(false),
            Cmp::Zero if s.lo == 0.0 && s.hi == 0.0 => t(true),
            Cmp::Zero if !s.contains(0.0) => t(false),
            Cmp::NonZero if !s.contains(0.0) => t(true),
            Cmp::NonZero if s.lo == 0.0 && s.hi == 0.0 => t(false),
            _ => Tri::Unknown,
        }
    }
}

/// What the interpreter asks of the domain at comparisons and would-be traps.
pub trait Hooks<V> {
    /// The truth of the comparison at op index `pc` with surface value `s`; `scale` is the
    /// largest magnitude among its operands (for relative tolerances).
    fn decide(&mut self, pc: usize, cmp: Cmp, s: V, scale: f64) -> Tri;
    /// A value checked at `site` may be non-finite; return false to stop the run there.
    fn trap(&mut self, _pc: usize, _site: u32) -> bool {
        false
    }
    /// The arithmetic op at `pc` has written its result to the frame (which the hook may
    /// narrow by what it knows of the value: `facts`).
    #[inline(always)]
    fn wrote(&mut self, _pc: usize, _frame: &mut [V]) {}
}

/// Hooks that decide comparisons by the value alone and stop at a would-be trap.
pub struct Plain;

impl Hooks<Interval> for Plain {
    fn decide(&mut self, _: usize, cmp: Cmp, s: Interval, _: f64) -> Tri {
        cmp.on_interval(s)
    }
}

impl Hooks<Dual<Interval>> for Plain {
    fn decide(&mut self, _: usize, cmp: Cmp, s: Dual<Interval>, _: f64) -> Tri {
        cmp.on_interval(s.v)
    }
}

impl Hooks<f64> for Plain {
    fn decide(&mut self, _: usize, cmp: Cmp, s: f64, _: f64) -> Tri {
        Tri::from_bool(cmp.holds(s))
    }
}

/// The run stopped where the exact machine would trap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stopped {
    pub pc: usize,
    pub site: u32,
}

/// The target of a jump at `pc`. Compiled code jumps only forward (`ir::Code`), so a run takes at
/// most one pass over the ops; a backward target, a compiler bug, falls through instead of
/// looping (and fails the debug assertion).
fn forward(pc: usize, to: u32) -> usize {
    let to = to as usize;
    debug_assert!(to > pc, "a backward jump from {pc} to {to}");
    to.max(pc + 1)
}

/// The first of two trap slots (`ops::first_trap`): `a` where it is set, `b` where it is not,
/// their hull where that is unknown.
fn first_trap<V: Val>(a: V, b: V) -> V {
    V::select(a.truth(), a, b)
}

/// Whether `op` may trap on the frame `f`: an operand of a comparison or check may be
/// non-finite, or a deferred trap slot it checks may be set.
pub fn may_trap<V: Val>(op: &Op, f: &[V]) -> bool {
    match *op {
        Op::CheckTrap(p, _) => f[p as usize].truth() != Tri::False,
        _ => op
            .reads()
            .iter()
            .any(|(s, w)| (s..s + w as u32).any(|k| f[k as usize].maybe_nonfinite())),
    }
}

/// How far back `written_by` looks for the op that computed a slot.
const SHAPE_WINDOW: usize = 256;

/// The op before `pc` that last wrote `slot` (as its whole destination), if it is within
/// `SHAPE_WINDOW` ops, no jump or jump target lies between, and none of the slots it read (nor
/// those of `keep`) was written after it: then the slot holds that op's result of those
/// operands' current values.
fn written_by(code: &[Op], pc: usize, slot: u32, keep: &[(u32, u8)]) -> Option<Op> {
    let lo = pc.saturating_sub(SHAPE_WINDOW);
    let overlaps = |(a, w): (u32, u8), (b, v): (u32, u8)| a < b + v as u32 && b < a + w as u32;
    for i in (lo..pc).rev() {
        let op = code[i];
        if op.target().is_some() {
            return None;
        }
        let Some(w) = op.writes() else { continue };
        if w.0 == slot {
            // Written by an op after this one, before `pc` (scanned again: no list to keep).
            let later = code[i + 1..pc].iter().filter_map(|o| o.writes());
            let clobbered = |r: (u32, u8)| later.clone().any(|l| overlaps(l, r));
            if op.reads().iter().any(clobbered) || keep.iter().copied().any(clobbered) {
                return None;
            }
            return Some(op);
        }
        if overlaps(w, (slot, 1)) {
            return None;
        }
    }
    None
}

/// Whether no op between the one that wrote `n` and `pc` (found by `written_by`) wrote `v`,
/// and `n` is `norm(v)`.
fn is_norm_of(code: &[Op], pc: usize, n: u32, v: u32) -> bool {
    matches!(written_by(code, pc, n, &[(v, 2)]), Some(Op::Norm(_, w)) if w == v)
}

/// Whether `m` is `max(norm(v), c)` or `max(c, norm(v))` (found as by `is_norm_of`), which is
/// at least `norm(v)`: a component of `v` divided by it is at most one in magnitude too.
fn is_max_with_norm_of(code: &[Op], pc: usize, m: u32, v: u32) -> bool {
    match written_by(code, pc, m, &[(v, 2)]) {
        Some(Op::Max(_, a, b)) => is_norm_of(code, pc, a, v) || is_norm_of(code, pc, b, v),
        _ => false,
    }
}

/// The shapes whose enclosure is tighter than the op's own, by what the ops before computed:
/// `x · x` (a square, never negative), `dot(v, v)`, `v / norm(v)`, `v / max(norm(v), c)` and
/// `unit(v)` (components in [−1, 1]), and `(k / norm(v)) · v` (at most |k| in magnitude).
/// False for any other op.
fn tight<V: Val>(code: &[Op], pc: usize, f: &mut [V]) -> bool {
    macro_rules! r {
        ($s:expr) => {
            f[$s as usize]
        };
    }
    match code[pc] {
        Op::Mul(d, a, b) if a == b => r!(d) = r!(a).sqr(),
        Op::Dot(d, a, b) if a == b => r!(d) = r!(a).sqr().add(r!(a + 1).sqr()),
        Op::Unit(d, v) => {
            let [x, y] = ops::sem::Unit([r!(v), r!(v + 1)]);
            r!(d) = x.unit_component();
            r!(d + 1) = y.unit_component();
        }
        Op::Div2(d, v, n) if is_norm_of(code, pc, n, v) || is_max_with_norm_of(code, pc, n, v) => {
            let [x, y] = ops::sem::Div2([r!(v), r!(v + 1)], r!(n));
            r!(d) = x.unit_component();
            r!(d + 1) = y.unit_component();
        }
        Op::Scale2(d, s, v) => {
            let Some(Op::Div(_, k, n)) = written_by(code, pc, s, &[(v, 2)]) else {
                return false;
            };
            if !is_norm_of(code, pc, n, v)
                || written_by(code, pc, s, &[(v, 2), (k, 1), (n, 1)]).is_none()
            {
                return false;
            }
            let (kv, nv) = (r!(k), r!(n));
            let [x, y] = ops::sem::Scale2(r!(s), [r!(v), r!(v + 1)]);
            r!(d) = x.scaled_unit(kv, nv);
            r!(d + 1) = y.scaled_unit(kv, nv);
        }
        _ => return false,
    }
    true
}

/// Runs `code` on `frame` in the domain `V`. Arithmetic is the table's (`Op::arith`), with the
/// tighter enclosures of `tight` for some shapes; booleans, comparisons, jumps and checks are
/// three-valued here.
pub fn run<V: Val, H: Hooks<V>>(
    code: &[Op],
    frame: &mut [V],
    hooks: &mut H,
) -> Result<(), Stopped> {
    let mut pc = 0usize;
    // Once a jump was not taken because its condition was unknown, later unconditional jumps are
    // not taken either: the rest of the code is then evaluated as if every path ran.
    let mut uncertain = false;
    let f = frame;
    macro_rules! r {
        ($s:expr) => {
            f[$s as usize]
        };
    }
    while pc < code.len() {
        // A conditional jump on a truth: taken when it is `$jump` and no earlier jump was
        // uncertain, not taken when it is the other value; an unknown truth is not taken and
        // makes the rest uncertain.
        macro_rules! jump_if {
            ($truth:expr, $jump:expr, $to:expr) => {{
                let t = $truth;
                if t == $jump && !uncertain {
                    pc = forward(pc, $to);
                    continue;
                }
                if t == Tri::Unknown {
                    uncertain = true;
                }
            }};
        }
        let op = code[pc];
        // Every comparison, by its surface function: decided by the hooks, where its operands
        // are finite; where one may not be, a trap (the hooks decide whether to go on), or, for a
        // deferred comparison (`Op::TryCompare`), its trap slot 0 or `trap_code(site)` (the
        // hull of both where an enclosure may hold either; a point's hull is the point).
        if let Some(c) = op.comparison() {
            let sf = c.surface(|s| f[s as usize]);
            let operands = sf.operands();
            let nonfinite = operands.iter().any(|v| v.maybe_nonfinite());
            if nonfinite && !matches!(c.form, Form::Deferred(_)) && !hooks.trap(pc, c.site) {
                return Err(Stopped { pc, site: c.site });
            }
            let scale = operands.iter().fold(0.0f64, |m, v| m.max(v.mag()));
            let t = hooks.decide(pc, sf.test, sf.s, scale);
            match c.form {
                Form::Value(d) => r!(d) = V::boolean(t),
                Form::Branch(to) => jump_if!(t, Tri::False, to),
                Form::Deferred(d) => {
                    r!(d) = V::boolean(t);
                    r!(d + 1) = if nonfinite {
                        V::konst(ops::trap_code(c.site)).hull(V::konst(0.0))
                    } else {
                        V::konst(0.0)
                    };
                }
            }
            pc += 1;
            continue;
        }
        match op {
            Op::Const(d, v) => r!(d) = V::konst(v),
            Op::Copy(d, a) => r!(d) = r!(a),
            Op::Not(d, a) => r!(d) = V::boolean(r!(a).truth().not()),
            Op::And(d, a, c) => r!(d) = V::boolean(r!(a).truth().and(r!(c).truth())),
            Op::Or(d, a, c) => r!(d) = V::boolean(r!(a).truth().or(r!(c).truth())),
            Op::Select(d, c, a, b) => r!(d) = V::select(r!(c).truth(), r!(a), r!(b)),
            Op::Select2(d, c, a, b) => {
                let t = r!(c).truth();
                r!(d) = V::select(t, r!(a), r!(b));
                r!(d + 1) = V::select(t, r!(a + 1), r!(b + 1));
            }
            Op::JumpIfFalse(c, to) => jump_if!(r!(c).truth(), Tri::False, to),
            Op::JumpIfTrue(c, to) => jump_if!(r!(c).truth(), Tri::True, to),
            Op::Jump(to) => jump_if!(Tri::True, Tri::True, to),
            Op::CheckFinite(a, n, site) => {
                let bad = (0..n as u32).any(|k| r!(a + k).maybe_nonfinite());
                if bad && !hooks.trap(pc, site) {
                    return Err(Stopped { pc, site });
                }
            }
            Op::CheckTrap(p, site) => {
                if r!(p).truth() != Tri::False && !hooks.trap(pc, site) {
                    return Err(Stopped { pc, site });
                }
            }
            Op::Lift(d, t) => {
                r!(d) = r!(t);
                r!(d + 1) = V::konst(0.0);
            }
            Op::AndT(d, a, b) => {
                let (ta, ap, tb, bp) = (r!(a).truth(), r!(a + 1), r!(b).truth(), r!(b + 1));
                r!(d) = V::boolean(ta.and(tb));
                r!(d + 1) = first_trap(ap, V::select(ta, bp, V::konst(0.0)));
            }
            Op::OrT(d, a, b) => {
                let (ta, ap, tb, bp) = (r!(a).truth(), r!(a + 1), r!(b).truth(), r!(b + 1));
                r!(d) = V::boolean(ta.or(tb));
                r!(d + 1) = first_trap(ap, V::select(ta, V::konst(0.0), bp));
            }
            Op::NotT(d, a) => {
                let (ta, ap) = (r!(a).truth(), r!(a + 1));
                r!(d) = V::boolean(ta.not());
                r!(d + 1) = ap;
            }
            Op::SelectT(d, c, a, b) => {
                let (tc, cp) = (r!(c).truth(), r!(c + 1));
                let (t, trap) = (
                    V::select(tc, r!(a), r!(b)),
                    V::select(tc, r!(a + 1), r!(b + 1)),
                );
                r!(d) = t;
                r!(d + 1) = first_trap(cp, trap);
            }
            Op::Pick(d, c, a, b) => r!(d) = V::select(r!(c).truth(), r!(a), r!(b)),
            Op::Pick2(d, c, a, b) => {
                let t = r!(c).truth();
                let (x, y) = (
                    V::select(t, r!(a), r!(b)),
                    V::select(t, r!(a + 1), r!(b + 1)),
                );
                r!(d) = x;
                r!(d + 1) = y;
            }
            Op::PickTrap(d, c, a, b) => {
                let (tc, cp) = (r!(c).truth(), r!(c + 1));
                r!(d) = first_trap(cp, V::select(tc, r!(a), r!(b)));
            }
            Op::FirstTrap(d, a, b) => r!(d) = first_trap(r!(a), r!(b)),
            Op::AfterTrap(d, p, a) => {
                let (p, t, ap) = (r!(p), r!(a), r!(a + 1));
                r!(d) = t;
                r!(d + 1) = first_trap(p, ap);
            }
            _ if tight(code, pc, f) => hooks.wrote(pc, f),
            _ => {
                let done = op.arith(f);
                debug_assert!(done, "{op:?} has no meaning in the interpreter");
                hooks.wrote(pc, f);
            }
        }
        pc += 1;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::vm;
    use crate::ops::Cmp as Order;

    /// x in slot 0, y in slot 1; the code computes things into slots 2.. .
    fn sample_code() -> Vec<Op> {
        vec![
            Op::Mul(2, 0, 0), // x²
            Op::Sin(3, 1),    // sin y
            Op::Add(4, 2, 3), // x² + sin y
            Op::Exp(5, 0),    // e^x
            Op::Div(6, 4, 5), // (x² + sin y)/e^x
            Op::Copy(7, 0),   // [x, y] in 7, 8
            Op::Copy(8, 1),
            Op::Norm(9, 7),        // |(x, y)|
            Op::Const(10, 0.7),    // angle
            Op::Rotate(11, 7, 10), // rotate([x, y], 0.7) in 11, 12
            Op::Dot(13, 11, 7),    // dot
            Op::Atan2(14, 1, 0),   // atan2(y, x)
            Op::Pow(15, 9, 10),    // |v|^0.7
            Op::Mul(16, 6, 13),
            Op::Add(16, 16, 14),
            Op::Add(16, 16, 15), // the result
            Op::CheckFinite(16, 1, 0),
        ]
    }

    #[test]
    fn f64_interpreter_agrees_with_the_vm() {
        let code = sample_code();
        for &(x, y) in &[(0.3, -1.2), (1.5, 2.0), (-0.7, 0.4)] {
            let mut a = vec![0.0; 20];
            a[0] = x;
            a[1] = y;
            let mut b = a.clone();
            vm::run(&code, &mut a).unwrap();
            run(&code, &mut b, &mut Plain).unwrap();
            assert_eq!(a[16], b[16]);
        }
    }

    #[test]
    fn interval_run_encloses_point_runs() {
        let code = sample_code();
        let bx = (Interval::new(0.2, 0.5), Interval::new(-1.3, -1.0));
        let mut fi = vec![Interval::point(0.0); 20];
        fi[0] = bx.0;
        fi[1] = bx.1;
        run(&code, &mut fi, &mut Plain).unwrap();
        for i in 0..=8 {
            for j in 0..=8 {
                let mut f = vec![0.0; 20];
                f[0] = bx.0.lo + bx.0.width() * i as f64 / 8.0;
                f[1] = bx.1.lo + bx.1.width() * j as f64 / 8.0;
                vm::run(&code, &mut f).unwrap();
                assert!(fi[16].contains(f[16]), "{:?} misses {}", fi[16], f[16]);
            }
        }
    }

    #[test]
    fn dual_derivatives_match_finite_differences() {
        let code = sample_code();
        let (x, y) = (0.4, -1.1);
        for dir in [(1.0, 0.0), (0.0, 1.0), (0.6, -0.8)] {
            let mut f = vec![Dual::<f64>::konst(0.0); 20];
            f[0] = Dual::new(x, dir.0);
            f[1] = Dual::new(y, dir.1);
            run(&code, &mut f, &mut Plain).unwrap();
            let h = 1e-6;
            let eval = |s: f64| {
                let mut g = vec![0.0; 20];
                g[0] = x + s * dir.0;
                g[1] = y + s * dir.1;
                vm::run(&code, &mut g).unwrap();
                g[16]
            };
            let fd = (eval(h) - eval(-h)) / (2.0 * h);
            // central differences: error O(h²) ≈ 1e-12 plus rounding ε/h ≈ 1e-10
            assert!((f[16].d - fd).abs() < 1e-7, "{} vs {}", f[16].d, fd);
        }
    }

    impl Hooks<Dual<f64>> for Plain {
        fn decide(&mut self, _: usize, cmp: Cmp, s: Dual<f64>, _: f64) -> Tri {
            Tri::from_bool(cmp.holds(s.v))
        }
    }

    #[test]
    fn interval_dual_encloses_point_derivatives() {
        let code = sample_code();
        let mut fi = vec![Dual::<Interval>::konst(0.0); 20];
        fi[0] = Dual::new(Interval::new(0.2, 0.5), Interval::point(1.0));
        fi[1] = Dual::new(Interval::new(-1.3, -1.0), Interval::point(0.5));
        run(&code, &mut fi, &mut Plain).unwrap();
        for i in 0..=6 {
            let mut f = vec![Dual::<f64>::konst(0.0); 20];
            f[0] = Dual::new(0.2 + 0.05 * i as f64, 1.0);
            f[1] = Dual::new(-1.3 + 0.05 * i as f64, 0.5);
            run(&code, &mut f, &mut Plain).unwrap();
            assert!(fi[16].d.contains(f[16].d));
        }
    }

    #[test]
    fn unknown_conditions_evaluate_both_sides() {
        // d = (x < 1) and (y < 1), with the compiler's short-circuit shape.
        let code = vec![
            Op::Const(2, 1.0),
            Op::Compare(3, 0, 2, Order::Lt, 0.0, 0),
            Op::Copy(4, 3),
            Op::JumpIfFalse(4, 6),
            Op::Compare(5, 1, 2, Order::Lt, 0.0, 1),
            Op::And(4, 4, 5),
        ];
        let mut f = vec![Interval::point(0.0); 8];
        f[0] = Interval::new(0.0, 2.0); // x < 1 unknown
        f[1] = Interval::new(3.0, 4.0); // y < 1 false
        run(&code, &mut f, &mut Plain).unwrap();
        assert_eq!(f[4].truth(), Tri::False);
        f[1] = Interval::new(0.0, 0.5); // y < 1 true
        run(&code, &mut f, &mut Plain).unwrap();
        assert_eq!(f[4].truth(), Tri::Unknown);
        f[0] = Interval::new(2.0, 3.0); // x < 1 false: jumps
        run(&code, &mut f, &mut Plain).unwrap();
        assert_eq!(f[4].truth(), Tri::False);
    }

    #[test]
    fn an_undecided_if_is_the_hull_of_its_branches() {
        // if x < 1 then x² else −x, with both branches computed before the choice.
        let code = vec![
            Op::Const(1, 1.0),
            Op::Mul(3, 0, 0),
            Op::Neg(4, 0),
            Op::Compare(2, 0, 1, Order::Lt, 0.0, 0),
            Op::Select(5, 2, 3, 4),
        ];
        let at = |x: Interval| {
            let mut f = vec![Interval::point(0.0); 6];
            f[0] = x;
            run(&code, &mut f, &mut Plain).unwrap();
            f[5]
        };
        // Outward rounding widens by an ulp or so.
        let is = |i: Interval, lo: f64, hi: f64| {
            assert!(
                i.lo <= lo && lo - i.lo < 1e-12 && hi <= i.hi && i.hi - hi < 1e-12,
                "{i:?}"
            )
        };
        is(at(Interval::new(0.0, 0.5)), 0.0, 0.25);
        is(at(Interval::new(2.0, 3.0)), -3.0, -2.0);
        is(at(Interval::new(0.0, 2.0)), -2.0, 4.0);
        let mut f = vec![0.0; 6];
        f[0] = 3.0;
        vm::run(&code, &mut f).unwrap();
        assert_eq!(f[5], -3.0);
    }

    proptest::proptest! {
        /// sin, cos, tan and rotate on intervals enclose the machine's value at every sampled
        /// point, for angles from 10⁻³⁰ to 10³⁰⁷ in magnitude and intervals from a point to many
        /// periods wide. (Huge angles once made the interval sine loop forever.)
        #[test]
        fn trig_and_rotate_enclose_the_machine_at_every_point(
            exp in -30i32..=307,
            mant in -1.0f64..1.0,
            wexp in -20i32..=3,
            wmant in 0.0f64..1.0,
            v in (-10.0f64..10.0, -10.0f64..10.0),
            ks in proptest::collection::vec(0.0f64..=1.0, 6),
        ) {
            let lo = mant * 10f64.powi(exp);
            // Kept finite: near 10³⁰⁷ a wide interval would overflow to infinity.
            let hi = (lo + wmant * 10f64.powi(wexp) * lo.abs().max(1.0)).min(f64::MAX);
            // 0 angle, 1-2 vector, 3 sin, 4 cos, 5 tan, 6-7 rotated vector
            let code = [Op::Sin(3, 0), Op::Cos(4, 0), Op::Tan(5, 0), Op::Rotate(6, 1, 0)];
            let mut fi = vec![Interval::point(0.0); 8];
            fi[0] = Interval::new(lo, hi);
            fi[1] = Interval::point(v.0);
            fi[2] = Interval::point(v.1);
            run(&code, &mut fi, &mut Plain).unwrap();
            for k in ks.iter().chain(&[0.0, 1.0]) {
                // hi − lo may overflow; this combination stays finite and inside [lo, hi].
                let a = (lo * (1.0 - k) + hi * k).clamp(lo, hi);
                let mut f = vec![0.0; 8];
                f[0] = a;
                f[1] = v.0;
                f[2] = v.1;
                vm::run(&code, &mut f).unwrap();
                for s in 3..8 {
                    proptest::prop_assert!(
                        fi[s].contains(f[s]),
                        "slot {} at angle {:e}: {:?} misses {:e}", s, a, fi[s], f[s]
                    );
                }
            }
        }
    }

    /// The shapes `tight` encloses more closely: 0 x, 1-2 e, 3 k; 4 x·x, 5 dot(e, e), 6
    /// |e|, 7-8 e/|e|, 9 k/|e|, 10-11 (k/|e|)·e, 12-13 unit(e), 14 sqrt(x·x + dot(e, e)).
    fn shape_code() -> Vec<Op> {
        vec![
            Op::Mul(4, 0, 0),
            Op::Dot(5, 1, 1),
            Op::Norm(6, 1),
            Op::Div2(7, 1, 6),
            Op::Div(9, 3, 6),
            Op::Scale2(10, 9, 1),
            Op::Unit(12, 1),
            Op::Add(15, 4, 5),
            Op::Sqrt(14, 15),
        ]
    }

    #[test]
    fn squares_and_unit_vectors_get_their_shapes_bounds() {
        let mut f = vec![Interval::point(0.0); 16];
        f[0] = Interval::new(-5.0, 5.0);
        f[1] = Interval::new(-1.0, 2.0);
        f[2] = Interval::new(-3.0, 0.5);
        f[3] = Interval::new(0.01, 0.05);
        run(&shape_code(), &mut f, &mut Plain).unwrap();
        assert!(f[4].lo == 0.0 && f[5].lo == 0.0, "{:?} {:?}", f[4], f[5]);
        assert!(
            !f[14].nan && f[14].lo == 0.0,
            "sqrt of a sum of squares: {:?}",
            f[14]
        );
        for s in [7, 8, 12, 13] {
            assert!(f[s].mag() <= 1.0 + 1e-15 && f[s].nan, "{s}: {:?}", f[s]);
        }
        for s in [10, 11] {
            assert!(
                f[s].mag() <= 0.05 * (1.0 + 1e-14) && f[s].nan,
                "{s}: {:?}",
                f[s]
            );
        }
        // Away from e = 0 the same shapes are defined.
        f[1] = Interval::new(0.5, 2.0);
        run(&shape_code(), &mut f, &mut Plain).unwrap();
        assert!(
            !f[7].nan && !f[10].nan && !f[12].nan,
            "{:?} {:?}",
            f[7],
            f[10]
        );
        // A slot written between the norm and its use breaks the shape: no bound then.
        let code = vec![Op::Norm(6, 1), Op::Neg(1, 1), Op::Div2(7, 1, 6)];
        f[1] = Interval::new(-1.0, 2.0);
        run(&code, &mut f, &mut Plain).unwrap();
        assert!(f[7].mag() > 1.0, "{:?}", f[7]);
    }

    proptest::proptest! {
        /// The tighter enclosures of squares, sums of squares, unit vectors and k/|e|·e hold
        /// the machine's value at every sampled point of the box, near e = 0 too, where the
        /// machine's value may be NaN (then the enclosure must say so).
        #[test]
        fn shaped_enclosures_hold_the_machine_at_sampled_points(
            x in (-10.0f64..10.0, 0.0f64..5.0),
            ex in (-1.0f64..1.0, 0.0f64..2.0),
            ey in (-1.0f64..1.0, 0.0f64..2.0),
            k in (-1.0f64..1.0, 0.0f64..1.0),
            ts in proptest::collection::vec((0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..=1.0), 8),
        ) {
            let code = shape_code();
            let bx = [x, ex, ey, k].map(|(lo, w)| Interval::new(lo, lo + w));
            let mut fi = vec![Interval::point(0.0); 16];
            fi[..4].copy_from_slice(&bx);
            run(&code, &mut fi, &mut Plain).unwrap();
            let corners = [(0.0, 0.0, 0.0, 0.0), (1.0, 1.0, 1.0, 1.0)];
            for &(a, b, c, d) in ts.iter().chain(&corners) {
                let mut f = vec![0.0; 16];
                for (s, t) in [a, b, c, d].into_iter().enumerate() {
                    f[s] = (bx[s].lo + bx[s].width() * t).min(bx[s].hi);
                }
                vm::run(&code, &mut f).unwrap();
                for s in 4..16 {
                    // A value that may be undefined may be anything (every use takes it so).
                    let ok = if f[s].is_nan() { fi[s].nan } else { fi[s].nan || fi[s].contains(f[s]) };
                    proptest::prop_assert!(ok, "slot {} at {:?}: {:?} misses {:e}", s, &f[..4], fi[s], f[s]);
                }
            }
        }
    }

    #[test]
    fn possible_traps_reach_the_hooks() {
        struct Count(u32);
        impl Hooks<Interval> for Count {
            fn decide(&mut self, _: usize, c: Cmp, s: Interval, _: f64) -> Tri {
                c.on_interval(s)
            }
            fn trap(&mut self, _: usize, _: u32) -> bool {
                self.0 += 1;
                true
            }
        }
        let code = vec![Op::Div(2, 0, 1), Op::CheckFinite(2, 1, 7)];
        let mut f = vec![Interval::new(-1.0, 1.0); 3];
        let mut h = Count(0);
        run(&code, &mut f, &mut h).unwrap();
        assert_eq!(h.0, 1);
        f[1] = Interval::new(1.0, 2.0);
        assert!(run(&code, &mut f, &mut Plain).is_ok());
        f[1] = Interval::new(-1.0, 2.0);
        assert_eq!(
            run(&code, &mut f, &mut Plain),
            Err(Stopped { pc: 1, site: 7 })
        );
    }
}
