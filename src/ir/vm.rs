//! The register machine that runs compiled code: a flat slice of `f64` slots and a list of ops.
//!
//! Booleans are 0.0 and 1.0; a vec2 takes two consecutive slots (x, then y). An op reads and
//! writes slots by index; the compiler guarantees every index is inside the frame, so a run does
//! no allocation and no name look-up.

/// A slot index into the frame.
pub type Slot = u32;

/// Why a run of code stopped early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trap {
    /// Index into `Compiled::sites`: the expression that produced the non-finite value.
    pub site: u32,
}

/// An ordering or equality test, for the fused compare-and-branch op.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cmp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl Cmp {
    /// Whether `x cmp y` holds, relaxed by `tol` for orderings.
    #[inline(always)]
    pub fn holds(self, x: f64, y: f64, tol: f64) -> bool {
        match self {
            Cmp::Lt => x < y + tol,
            Cmp::Le => x <= y + tol,
            Cmp::Gt => x > y - tol,
            Cmp::Ge => x >= y - tol,
            Cmp::Eq => x == y,
            Cmp::Ne => x != y,
        }
    }
}

/// One instruction. `d` is the destination slot; vec2 destinations write `d` and `d + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    Const(Slot, f64),
    Copy(Slot, Slot),
    Add(Slot, Slot, Slot),
    Sub(Slot, Slot, Slot),
    Mul(Slot, Slot, Slot),
    Div(Slot, Slot, Slot),
    Pow(Slot, Slot, Slot),
    Neg(Slot, Slot),
    Add2(Slot, Slot, Slot),
    Sub2(Slot, Slot, Slot),
    /// d = s * v (real times vec2).
    Scale2(Slot, Slot, Slot),
    /// d = v / s.
    Div2(Slot, Slot, Slot),
    Neg2(Slot, Slot),
    Not(Slot, Slot),
    /// d = a and b / a or b, after a short-circuit jump did not skip the right side (in exact
    /// arithmetic `a` is then known; a three-valued interpreter needs both).
    And(Slot, Slot, Slot),
    Or(Slot, Slot, Slot),
    /// Comparisons: d = (a op b + tol), trapping at `site` when an operand is not finite.
    /// `tol` relaxes invariants (`inv_tol`); it is 0 in guards.
    Lt(Slot, Slot, Slot, f64, u32),
    Le(Slot, Slot, Slot, f64, u32),
    Gt(Slot, Slot, Slot, f64, u32),
    Ge(Slot, Slot, Slot, f64, u32),
    Eq(Slot, Slot, Slot, u32),
    Ne(Slot, Slot, Slot, u32),
    /// d = |a − b| < tol (slots a, b, tol).
    Within(Slot, Slot, Slot, Slot, u32),
    /// Jump to op index when the slot is 0 / is not 0.
    JumpIfFalse(Slot, u32),
    JumpIfTrue(Slot, u32),
    Jump(u32),
    /// Jump to the op index unless `a cmp b` (relaxed by `tol`) holds; traps at `site` when an
    /// operand is not finite. A guard's conjunctions compile to a row of these.
    Branch(Cmp, Slot, Slot, f64, u32, u32),
    /// Jump to the op index unless |a − b| < tol (slots a, b, tol); traps like `Within`.
    BranchWithin(Slot, Slot, Slot, u32, u32),
    Abs(Slot, Slot),
    Sqrt(Slot, Slot),
    Exp(Slot, Slot),
    Ln(Slot, Slot),
    Sin(Slot, Slot),
    Cos(Slot, Slot),
    Tan(Slot, Slot),
    Sign(Slot, Slot),
    Atan2(Slot, Slot, Slot),
    Min(Slot, Slot, Slot),
    Max(Slot, Slot, Slot),
    Clamp(Slot, Slot, Slot, Slot),
    Norm(Slot, Slot),
    Dot(Slot, Slot, Slot),
    Cross(Slot, Slot, Slot),
    Dist(Slot, Slot, Slot),
    Unit(Slot, Slot),
    Angle(Slot, Slot),
    Rotate(Slot, Slot, Slot),
    /// Rotation by a constant angle, given by its cosine and sine.
    RotateK(Slot, Slot, f64, f64),
    /// Trap at `site` unless the `n` slots from `a` are finite.
    CheckFinite(Slot, u8, u32),
}

#[inline(always)]
fn b(x: bool) -> f64 {
    if x {
        1.0
    } else {
        0.0
    }
}

impl Op {
    /// Whether the op compares reals (a value comparison, a fat comparison, or a fused
    /// compare-and-branch): the places a guard's surface can be.
    pub fn is_comparison(&self) -> bool {
        matches!(
            self,
            Op::Lt(..)
                | Op::Le(..)
                | Op::Gt(..)
                | Op::Ge(..)
                | Op::Eq(..)
                | Op::Ne(..)
                | Op::Within(..)
                | Op::Branch(..)
                | Op::BranchWithin(..)
        )
    }

    /// Whether the op is total arithmetic: it never traps and reads no comparison result, so it
    /// may run before the jumps around it.
    pub fn is_total(&self) -> bool {
        !self.is_comparison()
            && !matches!(
                self,
                Op::Not(..)
                    | Op::And(..)
                    | Op::Or(..)
                    | Op::JumpIfFalse(..)
                    | Op::JumpIfTrue(..)
                    | Op::Jump(..)
                    | Op::CheckFinite(..)
                    | Op::Const(..)
                    | Op::Copy(..)
            )
    }
}

/// Runs `code` on `frame`. Returns a trap when a checked value is NaN or infinite.
pub fn run(code: &[Op], frame: &mut [f64]) -> Result<(), Trap> {
    run_from(code, 0, frame)
}

/// Runs `code` from op `start` on.
pub fn run_from(code: &[Op], start: usize, frame: &mut [f64]) -> Result<(), Trap> {
    let mut pc = start;
    let f = frame;
    macro_rules! r {
        ($s:expr) => {
            f[$s as usize]
        };
    }
    macro_rules! cmp {
        ($d:expr, $a:expr, $b:expr, $site:expr, $e:expr) => {{
            let (x, y) = (r!($a), r!($b));
            if !(x.is_finite() && y.is_finite()) {
                return Err(Trap { site: $site });
            }
            r!($d) = b($e(x, y));
        }};
    }
    while pc < code.len() {
        match code[pc] {
            Op::Const(d, v) => r!(d) = v,
            Op::Copy(d, a) => r!(d) = r!(a),
            Op::Add(d, a, c) => r!(d) = r!(a) + r!(c),
            Op::Sub(d, a, c) => r!(d) = r!(a) - r!(c),
            Op::Mul(d, a, c) => r!(d) = r!(a) * r!(c),
            Op::Div(d, a, c) => r!(d) = r!(a) / r!(c),
            Op::Pow(d, a, c) => {
                let (x, y) = (r!(a), r!(c));
                r!(d) = if y == 2.0 { x * x } else { x.powf(y) };
            }
            Op::Neg(d, a) => r!(d) = -r!(a),
            Op::Add2(d, a, c) => {
                let (x, y) = (r!(a) + r!(c), r!(a + 1) + r!(c + 1));
                r!(d) = x;
                r!(d + 1) = y;
            }
            Op::Sub2(d, a, c) => {
                let (x, y) = (r!(a) - r!(c), r!(a + 1) - r!(c + 1));
                r!(d) = x;
                r!(d + 1) = y;
            }
            Op::Scale2(d, s, v) => {
                let k = r!(s);
                let (x, y) = (k * r!(v), k * r!(v + 1));
                r!(d) = x;
                r!(d + 1) = y;
            }
            Op::Div2(d, v, s) => {
                let k = r!(s);
                let (x, y) = (r!(v) / k, r!(v + 1) / k);
                r!(d) = x;
                r!(d + 1) = y;
            }
            Op::Neg2(d, a) => {
                let (x, y) = (-r!(a), -r!(a + 1));
                r!(d) = x;
                r!(d + 1) = y;
            }
            Op::Not(d, a) => r!(d) = b(r!(a) == 0.0),
            Op::And(d, a, c) => r!(d) = b(r!(a) != 0.0 && r!(c) != 0.0),
            Op::Or(d, a, c) => r!(d) = b(r!(a) != 0.0 || r!(c) != 0.0),
            Op::Lt(d, a, c, tol, site) => cmp!(d, a, c, site, |x: f64, y: f64| x < y + tol),
            Op::Le(d, a, c, tol, site) => cmp!(d, a, c, site, |x: f64, y: f64| x <= y + tol),
            Op::Gt(d, a, c, tol, site) => cmp!(d, a, c, site, |x: f64, y: f64| x > y - tol),
            Op::Ge(d, a, c, tol, site) => cmp!(d, a, c, site, |x: f64, y: f64| x >= y - tol),
            Op::Eq(d, a, c, site) => cmp!(d, a, c, site, |x: f64, y: f64| x == y),
            Op::Ne(d, a, c, site) => cmp!(d, a, c, site, |x: f64, y: f64| x != y),
            Op::Within(d, a, c, t, site) => {
                let (x, y, w) = (r!(a), r!(c), r!(t));
                if !(x.is_finite() && y.is_finite() && w.is_finite()) {
                    return Err(Trap { site });
                }
                r!(d) = b((x - y).abs() < w);
            }
            Op::JumpIfFalse(c, to) => {
                if r!(c) == 0.0 {
                    pc = to as usize;
                    continue;
                }
            }
            Op::JumpIfTrue(c, to) => {
                if r!(c) != 0.0 {
                    pc = to as usize;
                    continue;
                }
            }
            Op::Jump(to) => {
                pc = to as usize;
                continue;
            }
            Op::Branch(cmp, a, c, tol, site, to) => {
                let (x, y) = (r!(a), r!(c));
                if !(x.is_finite() && y.is_finite()) {
                    return Err(Trap { site });
                }
                if !cmp.holds(x, y, tol) {
                    pc = to as usize;
                    continue;
                }
            }
            Op::BranchWithin(a, c, t, site, to) => {
                let (x, y, w) = (r!(a), r!(c), r!(t));
                if !(x.is_finite() && y.is_finite() && w.is_finite()) {
                    return Err(Trap { site });
                }
                if (x - y).abs() >= w {
                    pc = to as usize;
                    continue;
                }
            }
            Op::Abs(d, a) => r!(d) = r!(a).abs(),
            Op::Sqrt(d, a) => r!(d) = r!(a).sqrt(),
            Op::Exp(d, a) => r!(d) = r!(a).exp(),
            Op::Ln(d, a) => r!(d) = r!(a).ln(),
            Op::Sin(d, a) => r!(d) = r!(a).sin(),
            Op::Cos(d, a) => r!(d) = r!(a).cos(),
            Op::Tan(d, a) => r!(d) = r!(a).tan(),
            Op::Sign(d, a) => {
                let x = r!(a);
                r!(d) = if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    x // 0, -0 or NaN
                };
            }
            Op::Atan2(d, y, x) => r!(d) = r!(y).atan2(r!(x)),
            Op::Min(d, a, c) => r!(d) = min_nan(r!(a), r!(c)),
            Op::Max(d, a, c) => r!(d) = max_nan(r!(a), r!(c)),
            Op::Clamp(d, x, lo, hi) => r!(d) = max_nan(r!(lo), min_nan(r!(x), r!(hi))),
            Op::Norm(d, v) => r!(d) = r!(v).hypot(r!(v + 1)),
            Op::Dot(d, a, c) => r!(d) = r!(a) * r!(c) + r!(a + 1) * r!(c + 1),
            Op::Cross(d, a, c) => r!(d) = r!(a) * r!(c + 1) - r!(a + 1) * r!(c),
            Op::Dist(d, a, c) => r!(d) = (r!(a) - r!(c)).hypot(r!(a + 1) - r!(c + 1)),
            Op::Unit(d, v) => {
                let (x, y) = (r!(v), r!(v + 1));
                let n = x.hypot(y);
                r!(d) = x / n;
                r!(d + 1) = y / n;
            }
            Op::Angle(d, v) => r!(d) = r!(v + 1).atan2(r!(v)),
            Op::Rotate(d, v, a) => {
                let (s, c) = r!(a).sin_cos();
                let (x, y) = (r!(v), r!(v + 1));
                r!(d) = c * x - s * y;
                r!(d + 1) = s * x + c * y;
            }
            Op::RotateK(d, v, c, s) => {
                let (x, y) = (r!(v), r!(v + 1));
                r!(d) = c * x - s * y;
                r!(d + 1) = s * x + c * y;
            }
            Op::CheckFinite(a, n, site) => {
                for k in 0..n as u32 {
                    if !r!(a + k).is_finite() {
                        return Err(Trap { site });
                    }
                }
            }
        }
        pc += 1;
    }
    Ok(())
}

/// `min` that passes a NaN on instead of hiding it (f64::min drops NaN operands).
fn min_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

fn max_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}
