//! Interval arithmetic with outward rounding, for the checker's proofs.
//!
//! An `Interval` is a closed set `[lo, hi]` of reals (bounds may be infinite) plus a flag `nan`
//! that says the exact value may be undefined (NaN: 0/0, ln of a negative, ...). Every operation
//! returns an enclosure of all exact results: the four basic operations are correctly rounded in
//! IEEE 754, so one step of `next_down` / `next_up` makes them outward; the library functions
//! (`exp`, `ln`, `sin`, ...) are not guaranteed correctly rounded, so their results are widened
//! by `LIB_ULPS` steps, more than the error of any common libm (glibc documents at most 1–2 ulp
//! for the functions used here).

// `add`, `mul`, `not`, ... are the interval and three-valued operations, by value; the std
// operator traits would add nothing but `use` lines at every call.
#![allow(clippy::should_implement_trait)]

/// How many ulps the results of library functions are widened by.
const LIB_ULPS: u32 = 4;

/// A closed interval of reals, with an undefinedness flag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
    /// The exact value may be NaN (the enclosure then says nothing about it).
    pub nan: bool,
}

/// The next float above a finite `x` (`f64::next_up`, stable only from Rust 1.86; the crate
/// supports 1.85): step the bit pattern away from or towards zero.
pub fn next_up(x: f64) -> f64 {
    if x == 0.0 {
        return f64::from_bits(1); // the smallest subnormal, for +0 and −0
    }
    let b = x.to_bits();
    f64::from_bits(if x > 0.0 { b + 1 } else { b - 1 })
}

/// The next float below a finite `x`.
pub fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// The lower bound of a rounded result: one ulp down (see `up` for −f64::MAX).
fn down(x: f64) -> f64 {
    -up(-x)
}

/// The upper bound of a rounded result: one ulp up, except that f64::MAX stays. Rounding to
/// nearest gives MAX only for an exact value below MAX + ulp/2, which the machine, computing the
/// same rounded value, holds as the finite MAX: the bound still encloses every value the machine
/// computes, and a domain of every finite number, [−MAX, MAX], plus a constant is not taken for
/// an overflow.
fn up(x: f64) -> f64 {
    if x.is_finite() && x != f64::MAX {
        next_up(x)
    } else {
        x
    }
}

/// Below this magnitude a product's or quotient's rounding error may itself be rounded
/// (underflow), so the error-free residuals below are not trusted there (2⁻⁹⁰⁰ ≈ 1.2·10⁻²⁷¹).
const TINY: f64 = 1.1868238913561442e-271;

/// Above this magnitude a divisor's or quotient's residual may overflow (2⁹⁰⁰).
const HUGE: f64 = 8.452712498170644e270;

/// Bounds of an exact result `r + err` whose rounded value is `r` and whose rounding error has
/// the sign of `err` (an error-free transformation): `r` itself on the side the error does not
/// go, one ulp out on the side it goes. An exact operation (err = 0) keeps its result.
fn tight(r: f64, err: f64) -> (f64, f64) {
    if err > 0.0 {
        (r, up(r))
    } else if err < 0.0 {
        (down(r), r)
    } else {
        (r, r)
    }
}

/// Bounds of the exact sum `a + b`: the rounded sum and, by Knuth's TwoSum, the sign of its
/// error; one ulp out on both sides where the sum overflows.
fn sum_bounds(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    if !s.is_finite() || !a.is_finite() || !b.is_finite() {
        return (down(s), up(s));
    }
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    tight(s, err)
}

/// Bounds of the exact product `a · b` from the FMA residual `a·b − p`, exact unless the
/// product underflows or overflows (then one ulp out).
fn product_bounds(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    if p.is_finite() && p.abs() >= TINY && p.abs() <= HUGE {
        tight(p, a.mul_add(b, -p))
    } else if p == 0.0 && (a == 0.0 || b == 0.0) {
        (0.0, 0.0)
    } else {
        (down(p), up(p))
    }
}

/// Bounds of the exact quotient `a / b` from the residual `a − q·b` (exact for operands and
/// quotient away from underflow and overflow): the exact quotient is `q + r/b`.
fn quotient_bounds(a: f64, b: f64) -> (f64, f64) {
    let q = a / b;
    let normal = |x: f64| x.is_finite() && x.abs() >= TINY && x.abs() <= HUGE;
    if normal(a) && normal(b) && normal(q) {
        let r = (-q).mul_add(b, a);
        tight(q, if b > 0.0 { r } else { -r })
    } else if q == 0.0 && a == 0.0 && b != 0.0 {
        (0.0, 0.0)
    } else {
        (down(q), up(q))
    }
}

/// Bounds of the exact square root of `x ≥ 0` from the residual `x − s²`.
fn sqrt_bounds(x: f64) -> (f64, f64) {
    let s = x.sqrt();
    if x == 0.0 || x == f64::INFINITY {
        (s, s)
    } else if (TINY..=HUGE).contains(&x) {
        tight(s, (-s).mul_add(s, x))
    } else {
        (down(s), up(s))
    }
}

fn down_n(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = down(x);
    }
    x
}

fn up_n(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = up(x);
    }
    x
}

impl Interval {
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        nan: false,
    };

    /// The interval `[lo, hi]`; bounds in the wrong order or NaN give the entire line, undefined.
    pub fn new(lo: f64, hi: f64) -> Interval {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return Interval::ENTIRE.with_nan(true);
        }
        Interval { lo, hi, nan: false }
    }

    pub fn point(x: f64) -> Interval {
        Interval::new(x, x)
    }

    pub fn with_nan(mut self, nan: bool) -> Interval {
        self.nan |= nan;
        self
    }

    fn widen(lo: f64, hi: f64, n: u32, nan: bool) -> Interval {
        Interval::new(down_n(lo, n), up_n(hi, n)).with_nan(nan)
    }

    pub fn mid(&self) -> f64 {
        if self.lo.is_finite() && self.hi.is_finite() {
            0.5 * self.lo + 0.5 * self.hi
        } else if self.lo.is_finite() {
            self.lo.max(0.0)
        } else if self.hi.is_finite() {
            self.hi.min(0.0)
        } else {
            0.0
        }
    }

    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// The value may be NaN or infinite.
    pub fn maybe_nonfinite(&self) -> bool {
        self.nan || self.lo == f64::NEG_INFINITY || self.hi == f64::INFINITY
    }

    pub fn hull(self, o: Interval) -> Interval {
        Interval {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
            nan: self.nan || o.nan,
        }
    }

    /// The intersection, `None` when empty.
    pub fn meet(self, o: Interval) -> Option<Interval> {
        let (lo, hi) = (self.lo.max(o.lo), self.hi.min(o.hi));
        (lo <= hi).then_some(Interval {
            lo,
            hi,
            nan: self.nan && o.nan,
        })
    }

    /// The largest absolute value.
    pub fn mag(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    pub fn add(self, o: Interval) -> Interval {
        // ∞ + (−∞) is NaN: possible when one operand reaches +∞ and the other −∞.
        let opposite =
            |a: Interval, b: Interval| a.hi == f64::INFINITY && b.lo == f64::NEG_INFINITY;
        let nan = self.nan || o.nan || opposite(self, o) || opposite(o, self);
        if (self.lo + o.lo).is_nan() || (self.hi + o.hi).is_nan() {
            return Interval::ENTIRE.with_nan(true);
        }
        // The bounds are rounded only where the sum is inexact (a sum that rounds to 0 is
        // exactly 0, so a sum of squares that starts at 0 is not taken below it).
        let (lo, _) = sum_bounds(self.lo, o.lo);
        let (_, hi) = sum_bounds(self.hi, o.hi);
        Interval::new(lo, hi).with_nan(nan)
    }

    /// The bounds the sign of an exact product or quotient imposes on its rounded enclosure:
    /// operands of one sign give a result of that sign's product, and rounding to nearest
    /// keeps it (a rounded 0 stays on its side).
    fn signed(self, a: Interval, b: Interval) -> Interval {
        let nonneg = |x: Interval| x.lo >= 0.0;
        let nonpos = |x: Interval| x.hi <= 0.0;
        let mut r = self;
        if (nonneg(a) && nonneg(b)) || (nonpos(a) && nonpos(b)) {
            r.lo = r.lo.max(0.0);
        } else if (nonneg(a) && nonpos(b)) || (nonpos(a) && nonneg(b)) {
            r.hi = r.hi.min(0.0);
        }
        if r.hi < r.lo {
            // Only a point 0 can be both: keep it.
            r.lo = r.lo.min(0.0);
            r.hi = r.hi.max(0.0);
        }
        r
    }

    pub fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
            nan: self.nan,
        }
    }

    pub fn sub(self, o: Interval) -> Interval {
        self.add(o.neg())
    }

    pub fn mul(self, o: Interval) -> Interval {
        // 0 · ∞ is NaN: possible when one operand contains 0 and the other reaches ±∞.
        let unbounded = |a: Interval| a.lo == f64::NEG_INFINITY || a.hi == f64::INFINITY;
        let nan = self.nan
            || o.nan
            || (self.contains(0.0) && unbounded(o))
            || (o.contains(0.0) && unbounded(self));
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut undefined = false;
        for a in [self.lo, self.hi] {
            for b in [o.lo, o.hi] {
                if (a * b).is_nan() {
                    // 0 · ∞: the product of a zero and an unbounded factor.
                    undefined = true;
                    continue;
                }
                let (l, h) = product_bounds(a, b);
                lo = lo.min(l);
                hi = hi.max(h);
            }
        }
        if undefined {
            // A bound is ±∞ and the other factor contains 0: products take any value.
            return Interval::ENTIRE.with_nan(true);
        }
        Interval::new(lo, hi).with_nan(nan).signed(self, o)
    }

    pub fn sqr(self) -> Interval {
        let nan = self.nan;
        let (a, b) = (
            product_bounds(self.lo, self.lo),
            product_bounds(self.hi, self.hi),
        );
        if self.lo <= 0.0 && self.hi >= 0.0 {
            Interval::new(0.0, a.1.max(b.1)).with_nan(nan)
        } else {
            Interval::new(a.0.min(b.0).max(0.0), a.1.max(b.1)).with_nan(nan)
        }
    }

    pub fn recip(self) -> Interval {
        if self.lo <= 0.0 && self.hi >= 0.0 {
            // 1/0 is infinite; 0/0 (when the numerator may be 0 too) is NaN: the caller decides.
            if self.lo == 0.0 && self.hi > 0.0 {
                return Interval::new(down(1.0 / self.hi), f64::INFINITY).with_nan(self.nan);
            }
            if self.hi == 0.0 && self.lo < 0.0 {
                return Interval::new(f64::NEG_INFINITY, up(1.0 / self.lo)).with_nan(self.nan);
            }
            return Interval::ENTIRE.with_nan(self.nan);
        }
        Interval::new(
            quotient_bounds(1.0, self.hi).0,
            quotient_bounds(1.0, self.lo).1,
        )
        .with_nan(self.nan)
    }

    pub fn div(self, o: Interval) -> Interval {
        if o.contains(0.0) {
            // x/0 is ±∞, 0/0 is NaN.
            let nan = self.contains(0.0) || self.nan || o.nan;
            if o.lo == 0.0 && o.hi == 0.0 {
                return Interval::ENTIRE.with_nan(nan);
            }
            return self.mul(o.recip()).hull(Interval::ENTIRE).with_nan(nan);
        }
        let nan = self.nan || o.nan;
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for a in [self.lo, self.hi] {
            for b in [o.lo, o.hi] {
                if (a / b).is_nan() {
                    return Interval::ENTIRE.with_nan(true);
                }
                let (l, h) = quotient_bounds(a, b);
                lo = lo.min(l);
                hi = hi.max(h);
            }
        }
        Interval::new(lo, hi).with_nan(nan).signed(self, o)
    }

    /// The value bounded to `[-m, m]`, its undefinedness kept: for a quantity known by its
    /// shape to be at most `m` in magnitude where it is defined (a component of `e/|e|`).
    pub fn bounded(self, m: f64) -> Interval {
        if m.is_nan() || self.lo >= -m && self.hi <= m {
            return self;
        }
        let lo = self.lo.max(-m);
        let hi = self.hi.min(m);
        if lo > hi {
            // Disjoint only through the rounding of m: the nearer end.
            let x = if self.lo > m { m } else { -m };
            return Interval {
                lo: x,
                hi: x,
                nan: self.nan,
            };
        }
        Interval {
            lo,
            hi,
            nan: self.nan,
        }
    }

    /// A component of the unit vector `e/|e|` as the machine computes it: `|e_i|` is at most
    /// `hypot(e)` (which never rounds below a component), and the quotient of a number by one
    /// at least as large rounds to at most 1; bounded with a few ulps to spare for a libm whose
    /// `hypot` is faithful only.
    pub fn unit_component(self) -> Interval {
        self.bounded(up_n(1.0, LIB_ULPS))
    }

    /// `k/|e| · e_i`, with `n` the enclosure of `|e|`, is `k · (e_i/|e|)` rounded twice: at
    /// most `|k|` (plus those roundings and the unit component's slack) in magnitude where it
    /// is defined, unless `k/|e|` overflows (|e| below |k|/10³⁰⁰), where the machine's ∞ · e_i
    /// is infinite: that may-be-infinite is flagged undefined, which every use of the value
    /// takes as "anything".
    pub fn scaled_unit(self, k: Interval, n: Interval) -> Interval {
        if k.maybe_nonfinite() || n.nan {
            return self;
        }
        let overflow = n.lo * 1e300 <= k.mag();
        self.bounded(up_n(k.mag(), 2 * LIB_ULPS)).with_nan(overflow)
    }

    pub fn abs(self) -> Interval {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            self.neg()
        } else {
            Interval::new(0.0, self.mag()).with_nan(self.nan)
        }
    }

    pub fn sqrt(self) -> Interval {
        let nan = self.nan || self.lo < 0.0;
        if self.hi < 0.0 {
            return Interval::ENTIRE.with_nan(true);
        }
        let (lo, _) = sqrt_bounds(self.lo.max(0.0));
        let (_, hi) = sqrt_bounds(self.hi);
        Interval::new(lo, hi).with_nan(nan).clamp_lo(0.0)
    }

    fn clamp_lo(mut self, m: f64) -> Interval {
        self.lo = self.lo.max(m);
        if self.hi < self.lo {
            self.hi = self.lo;
        }
        self
    }

    fn clamp_range(mut self, lo: f64, hi: f64) -> Interval {
        self.lo = self.lo.max(lo);
        self.hi = self.hi.min(hi);
        if self.hi < self.lo {
            self.hi = self.lo;
        }
        self
    }

    pub fn exp(self) -> Interval {
        Interval::widen(self.lo.exp(), self.hi.exp(), LIB_ULPS, self.nan).clamp_lo(0.0)
    }

    pub fn ln(self) -> Interval {
        let nan = self.nan || self.lo < 0.0;
        if self.hi < 0.0 {
            return Interval::ENTIRE.with_nan(true);
        }
        let lo = if self.lo <= 0.0 {
            f64::NEG_INFINITY
        } else {
            self.lo.ln()
        };
        Interval::widen(lo, self.hi.ln(), LIB_ULPS, nan)
    }

    /// sin over the interval: the endpoints, and ±1 where a peak lies inside.
    pub fn sin(self) -> Interval {
        self.periodic(f64::sin, std::f64::consts::FRAC_PI_2)
    }

    pub fn cos(self) -> Interval {
        self.periodic(f64::cos, 0.0)
    }

    /// For sin (peak_at = π/2) and cos (peak_at = 0): maxima at peak_at + 2kπ, minima at
    /// peak_at + π + 2kπ.
    ///
    /// No loop and no search: a wide argument, or one so large that the slack for the rounding
    /// of the reduction spans a half period (|x| ≳ 10¹²), gives [−1, 1] at once; otherwise at
    /// most one extremum k·π + peak_at lies in the (slightly widened) interval, and its parity
    /// says which.
    fn periodic(self, f: fn(f64) -> f64, peak_at: f64) -> Interval {
        use std::f64::consts::{PI, TAU};
        let full = Interval::new(-1.0, 1.0).with_nan(self.nan);
        if !(self.lo.is_finite() && self.hi.is_finite()) {
            // sin(±∞) and cos(±∞) are NaN.
            return full.with_nan(true);
        }
        if self.width() >= TAU {
            return full;
        }
        let (a, b) = (f(self.lo), f(self.hi));
        let mut lo = a.min(b);
        let mut hi = a.max(b);
        // Does [lo, hi] (widened a hair for the rounding of the reduction) contain peak_at + kπ?
        // The slack, 10⁻¹² relative, is far above the error of (x − peak_at)/π in floating point
        // (a few 10⁻¹⁶ relative, and π's own rounding, 4·10⁻¹⁷).
        let slack = 1e-12 * (1.0 + self.mag());
        let k0 = ((self.lo - slack - peak_at) / PI).ceil();
        let k1 = ((self.hi + slack - peak_at) / PI).floor();
        if !(k0.is_finite() && k1.is_finite()) || k1 > k0 {
            // Two or more extrema inside (a maximum and a minimum), or the reduction is too
            // coarse to tell.
            return full;
        }
        if k1 == k0 {
            // |k0| < 10¹² here (the slack is below π/2), so the conversion is exact.
            if (k0 as i64).rem_euclid(2) == 0 {
                hi = 1.0;
            } else {
                lo = -1.0;
            }
        }
        Interval::widen(lo, hi, LIB_ULPS, self.nan).clamp_range(-1.0, 1.0)
    }

    pub fn tan(self) -> Interval {
        use std::f64::consts::{FRAC_PI_2, PI};
        if !(self.lo.is_finite() && self.hi.is_finite()) {
            return Interval::ENTIRE.with_nan(true); // tan(±∞) is NaN
        }
        if self.width() >= PI {
            return Interval::ENTIRE.with_nan(self.nan);
        }
        // A pole at π/2 + kπ inside (with slack) makes the range unbounded.
        let slack = 1e-12 * (1.0 + self.mag());
        let k0 = ((self.lo - slack - FRAC_PI_2) / PI).ceil();
        if FRAC_PI_2 + k0 * PI <= self.hi + slack {
            return Interval::ENTIRE.with_nan(self.nan);
        }
        Interval::widen(self.lo.tan(), self.hi.tan(), LIB_ULPS, self.nan)
    }

    /// atan2(self = y, x): exact at the corners when the box avoids the origin and the cut along
    /// the negative x axis; otherwise [−π, π].
    pub fn atan2(self, x: Interval) -> Interval {
        use std::f64::consts::PI;
        let nan = self.nan || x.nan;
        let full = Interval::new(-PI, PI).with_nan(nan).widen_lib();
        let crosses_cut = x.lo < 0.0 && self.lo <= 0.0 && self.hi >= 0.0;
        let has_origin = x.contains(0.0) && self.contains(0.0);
        if crosses_cut || has_origin || !self.lo.is_finite() || !self.hi.is_finite() {
            return full;
        }
        if !x.lo.is_finite() || !x.hi.is_finite() {
            return full;
        }
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for yy in [self.lo, self.hi] {
            for xx in [x.lo, x.hi] {
                let a = yy.atan2(xx);
                lo = lo.min(a);
                hi = hi.max(a);
            }
        }
        // With x straddling 0 and y of one sign, the extremes are still at corners.
        Interval::widen(lo, hi, LIB_ULPS, nan)
    }

    fn widen_lib(self) -> Interval {
        Interval::widen(self.lo, self.hi, LIB_ULPS, self.nan)
    }

    pub fn sign(self) -> Interval {
        let lo = if self.lo > 0.0 {
            1.0
        } else if self.lo == 0.0 {
            0.0
        } else {
            -1.0
        };
        let hi = if self.hi < 0.0 {
            -1.0
        } else if self.hi == 0.0 {
            0.0
        } else {
            1.0
        };
        Interval::new(lo, hi).with_nan(self.nan)
    }

    pub fn min(self, o: Interval) -> Interval {
        Interval::new(self.lo.min(o.lo), self.hi.min(o.hi)).with_nan(self.nan || o.nan)
    }

    pub fn max(self, o: Interval) -> Interval {
        Interval::new(self.lo.max(o.lo), self.hi.max(o.hi)).with_nan(self.nan || o.nan)
    }

    /// clamp(self, lo, hi) = max(lo, min(self, hi)), undefined where lo > hi. The formula is
    /// nondecreasing in each operand, so its values at the lower and upper corners bound it over
    /// the box (the points with lo ≤ hi among them); `nan` when some lo may exceed some hi.
    pub fn clamp(self, lo: Interval, hi: Interval) -> Interval {
        let nan = self.nan || lo.nan || hi.nan || lo.hi > hi.lo;
        let at = |x: f64, l: f64, h: f64| l.max(x.min(h));
        Interval::new(at(self.lo, lo.lo, hi.lo), at(self.hi, lo.hi, hi.hi)).with_nan(nan)
    }

    /// self^e. A point integer exponent is exact (even powers of an interval around 0 start at
    /// 0); otherwise exp(e·ln(self)), undefined where the base may be negative (where the values
    /// that are defined, ±|self|^e, are enclosed too).
    pub fn pow(self, e: Interval) -> Interval {
        if e.lo == e.hi && e.lo.fract() == 0.0 && e.lo.abs() <= 64.0 {
            let n = e.lo as i32;
            if n == 0 {
                return Interval::point(1.0).with_nan(self.nan || e.nan);
            }
            if n == 2 {
                return self.sqr().with_nan(e.nan);
            }
            let m = n.unsigned_abs();
            if n < 0 && self.lo <= 0.0 && self.hi >= 0.0 {
                // A box that holds 0 may hold +0 and −0 (an interval does not tell them
                // apart): x ^ −m is +∞ at both for an even m, ±∞ for an odd one.
                let nan = self.nan || e.nan;
                return if m.is_multiple_of(2) {
                    Interval::new(0.0, f64::INFINITY).with_nan(nan)
                } else {
                    Interval::ENTIRE.with_nan(nan)
                };
            }
            let base = if n < 0 { self.recip() } else { self };
            let (a, b) = (base.lo.powi(m as i32), base.hi.powi(m as i32));
            let nan = self.nan || e.nan;
            let r = if m.is_multiple_of(2) {
                if base.lo <= 0.0 && base.hi >= 0.0 {
                    Interval::new(0.0, a.max(b))
                } else {
                    Interval::new(a.min(b), a.max(b))
                }
            } else {
                Interval::new(a, b)
            };
            // powi rounds once per multiplication: widen by the number of them.
            return Interval::widen(r.lo, r.hi, m + 1, nan || r.nan);
        }
        let nan = self.nan || e.nan || self.lo < 0.0;
        let pos = Interval::new(self.lo.max(0.0), self.hi.max(0.0));
        let r = e.mul(pos.ln()).exp();
        if self.lo < 0.0 {
            // A negative base has a real power ±|x|^e at an integer exponent, and at −∞ (IEEE
            // `pow(−∞, y)` is 0 or ±∞ for every y); elsewhere it is NaN.
            let m = e.mul(self.abs().ln()).exp();
            return r.hull(m).hull(m.neg()).with_nan(true);
        }
        r.with_nan(nan)
    }

    /// hypot(x, y) = sqrt(x² + y²), as the machine computes it (`f64::hypot`, no overflow in
    /// the squares). It is nondecreasing in |x| and |y|, so its values at the corners of
    /// (|x|, |y|) bound it, widened for the library's rounding; never negative, and not NaN
    /// unless an operand may be.
    pub fn hypot(self, o: Interval) -> Interval {
        let (a, b) = (self.abs(), o.abs());
        let lo = f64::hypot(a.lo, b.lo);
        let hi = f64::hypot(a.hi, b.hi);
        Interval::widen(lo, hi, LIB_ULPS, self.nan || o.nan).clamp_lo(0.0)
    }
}

/// Three-valued truth: what an interval comparison can say.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tri {
    False,
    True,
    Unknown,
}

impl Tri {
    pub fn from_bool(b: bool) -> Tri {
        if b {
            Tri::True
        } else {
            Tri::False
        }
    }
    pub fn not(self) -> Tri {
        match self {
            Tri::False => Tri::True,
            Tri::True => Tri::False,
            Tri::Unknown => Tri::Unknown,
        }
    }
    pub fn and(self, o: Tri) -> Tri {
        match (self, o) {
            (Tri::False, _) | (_, Tri::False) => Tri::False,
            (Tri::True, Tri::True) => Tri::True,
            _ => Tri::Unknown,
        }
    }
    pub fn or(self, o: Tri) -> Tri {
        match (self, o) {
            (Tri::True, _) | (_, Tri::True) => Tri::True,
            (Tri::False, Tri::False) => Tri::False,
            _ => Tri::Unknown,
        }
    }
    pub fn possible(self) -> bool {
        self != Tri::False
    }
}

/// `a < b` on intervals.
pub fn lt(a: Interval, b: Interval) -> Tri {
    if a.nan || b.nan {
        return Tri::Unknown;
    }
    if a.hi < b.lo {
        Tri::True
    } else if a.lo >= b.hi {
        Tri::False
    } else {
        Tri::Unknown
    }
}

/// `a <= b` on intervals.
pub fn le(a: Interval, b: Interval) -> Tri {
    if a.nan || b.nan {
        return Tri::Unknown;
    }
    if a.hi <= b.lo {
        Tri::True
    } else if a.lo > b.hi {
        Tri::False
    } else {
        Tri::Unknown
    }
}

/// `a == b` on intervals.
pub fn eq(a: Interval, b: Interval) -> Tri {
    if a.nan || b.nan {
        return Tri::Unknown;
    }
    if a.lo == a.hi && b.lo == b.hi && a.lo == b.lo {
        Tri::True
    } else if a.hi < b.lo || b.hi < a.lo {
        Tri::False
    } else {
        Tri::Unknown
    }
}

/// Whether the op of partiality `p` is undefined at every point of its operands' enclosures in
/// `f` (`Partial::holds` over a box: each condition of some case holds throughout; a point an
/// enclosure leaves undefined is undefined already).
pub fn undefined_throughout(p: &crate::ops::Partial, f: &[Interval]) -> bool {
    use crate::ops::Where;
    let r = |s: u32| f[s as usize];
    let point = |s: u32| (r(s).lo == r(s).hi).then_some(r(s).lo);
    let zero = |s: u32| r(s).lo == 0.0 && r(s).hi == 0.0;
    let holds = |w: Where| match w {
        Where::Zero(x) => zero(x),
        Where::Negative(x) => r(x).hi < 0.0,
        Where::NonPositive(x) => r(x).hi <= 0.0,
        Where::Fraction(x) => point(x).is_some_and(|v| v.fract() != 0.0),
        Where::ZeroVec(v) => zero(v) && zero(v + 1),
        Where::Equal(a, b) => {
            point(a).is_some()
                && point(a) == point(b)
                && point(a + 1).is_some()
                && point(a + 1) == point(b + 1)
        }
        Where::Above(a, b) => r(a).lo > r(b).hi,
    };
    p.cases().any(|c| c.iter().all(|&w| holds(w)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_op_is_undefined_throughout_a_box_only_where_every_point_is() {
        use crate::ops::Op;
        let f = |x: [f64; 2], y: [f64; 2]| [Interval::new(x[0], x[1]), Interval::new(y[0], y[1])];
        let ln = Op::Ln(2, 0).undefined();
        assert!(undefined_throughout(&ln, &f([-2.0, -1.0], [0.0, 0.0])));
        assert!(undefined_throughout(&ln, &f([-2.0, 0.0], [0.0, 0.0])));
        assert!(!undefined_throughout(&ln, &f([-2.0, 1e-300], [0.0, 0.0])));
        let sqrt = Op::Sqrt(2, 0).undefined();
        assert!(!undefined_throughout(&sqrt, &f([-2.0, 0.0], [0.0, 0.0])));
        let div = Op::Div(2, 1, 0).undefined();
        assert!(undefined_throughout(&div, &f([0.0, 0.0], [1.0, 2.0])));
        assert!(!undefined_throughout(&div, &f([-0.0, 1e-300], [1.0, 2.0])));
        // pow: a negative base to a fractional point power, not to a box of powers.
        let pow = Op::Pow(2, 0, 1).undefined();
        assert!(undefined_throughout(&pow, &f([-2.0, -1.0], [0.5, 0.5])));
        assert!(!undefined_throughout(&pow, &f([-2.0, -1.0], [0.5, 2.0])));
        let add = Op::Add(2, 0, 1).undefined();
        assert!(!undefined_throughout(&add, &f([0.0, 0.0], [0.0, 0.0])));
    }

    fn encloses(i: Interval, x: f64) -> bool {
        i.lo <= x && x <= i.hi
    }

    #[test]
    fn basic_operations_enclose_sampled_results() {
        let xs = [-3.0, -1.5, -0.25, 0.0, 0.1, 0.7, 2.0, 5.5];
        for w in xs.windows(2) {
            for v in xs.windows(2) {
                let a = Interval::new(w[0], w[1]);
                let b = Interval::new(v[0], v[1]);
                for k in 0..=10 {
                    let x = w[0] + (w[1] - w[0]) * k as f64 / 10.0;
                    for j in 0..=10 {
                        let y = v[0] + (v[1] - v[0]) * j as f64 / 10.0;
                        assert!(encloses(a.add(b), x + y));
                        assert!(encloses(a.sub(b), x - y));
                        assert!(encloses(a.mul(b), x * y));
                        if y != 0.0 {
                            assert!(encloses(a.div(b), x / y) || a.div(b).maybe_nonfinite());
                        }
                        assert!(encloses(a.hypot(b), x.hypot(y)));
                        assert!(encloses(b.atan2(a), y.atan2(x)));
                        assert!(encloses(a.min(b), x.min(y)));
                    }
                    assert!(encloses(a.sqr(), x * x));
                    assert!(encloses(a.exp(), x.exp()));
                    assert!(encloses(a.sin(), x.sin()));
                    assert!(encloses(a.cos(), x.cos()));
                    assert!(encloses(a.abs(), x.abs()));
                    assert!(encloses(a.sign(), x.signum() * (x != 0.0) as i32 as f64));
                    assert!(encloses(a.pow(Interval::point(3.0)), x.powi(3)));
                }
            }
        }
    }

    #[test]
    #[allow(clippy::incompatible_msrv)] // the toolchain's own, for comparison
    fn next_up_steps_one_ulp() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            -3.5e-300,
            1e300,
            f64::MAX / 2.0,
            5e-324,
        ] {
            assert_eq!(up(x), x.next_up(), "{x}");
            assert_eq!(down(x), x.next_down(), "{x}");
        }
        assert_eq!(up(f64::MAX), f64::MAX);
        assert_eq!(down(-f64::MAX), -f64::MAX);
        assert_eq!(up(-f64::MAX), -f64::MAX.next_down());
        assert_eq!(up(f64::INFINITY), f64::INFINITY);
    }

    #[test]
    fn rounding_is_outward() {
        let third = Interval::point(1.0).div(Interval::point(3.0));
        assert!(third.lo < third.hi);
        assert!(third.lo <= 1.0 / 3.0 && 1.0 / 3.0 <= third.hi);
        let s = Interval::point(0.1).add(Interval::point(0.2));
        assert!(s.lo < 0.30000000000000004 && s.hi > 0.3);
    }

    #[test]
    fn exact_results_are_not_widened() {
        // Each bound is rounded only on the side its operation's error goes.
        let p = Interval::point;
        assert_eq!(p(1.0).add(p(2.0)), p(3.0));
        assert_eq!(p(1.5).mul(p(-4.0)), p(-6.0));
        assert_eq!(p(1.0).div(p(4.0)), p(0.25));
        assert_eq!(p(9.0).sqrt(), p(3.0));
        // 0.2 − 0.01 is exactly a little above the double 0.19: 0.19 is its lower bound, so
        // `x ≥ 0.2 − 0.01` and `x < 0.19` are seen to exclude each other.
        let d = p(0.2).sub(p(0.01));
        assert_eq!(d.lo, 0.19);
        assert!(d.hi > 0.19);
        // Inexact: one ulp on the error's side only.
        let s = p(0.1).add(p(0.2));
        assert_eq!((s.lo, s.hi), (0.3, 0.30000000000000004));
        let third = p(1.0).div(p(3.0));
        assert_eq!(third.hi - third.lo, 1.0 / 3.0 - down(1.0 / 3.0));
        let r = p(2.0).sqrt();
        assert!(
            r.lo < r.hi && r.lo <= std::f64::consts::SQRT_2 && r.hi >= std::f64::consts::SQRT_2
        );
    }

    #[test]
    fn undefined_results_are_flagged() {
        let z = Interval::new(-1.0, 1.0);
        assert!(z.div(z).nan, "0/0 may happen");
        assert!(
            !Interval::new(1.0, 2.0).div(z).nan,
            "1/0 is infinite, not NaN"
        );
        assert!(Interval::new(1.0, 2.0).div(z).maybe_nonfinite());
        assert!(Interval::new(-1.0, 4.0).sqrt().nan);
        assert!(!Interval::new(0.0, 4.0).sqrt().nan);
        assert!(Interval::new(0.0, 4.0).ln().maybe_nonfinite());
        assert!(!Interval::new(0.5, 4.0).ln().maybe_nonfinite());
    }

    #[test]
    fn trig_of_huge_or_wide_arguments_is_the_whole_range_at_once() {
        // Each of these once looped forever: the extremum counter, near 10¹⁹ or more, could
        // not be stepped by 1.
        for x in [1e20, -3e19, 1e300, f64::MAX, 4.5e15] {
            for i in [Interval::point(x), Interval::new(x, x + x.abs() * 1e-15)] {
                // (MAX + a little is ∞, whose sine is NaN.)
                let full = Interval::new(-1.0, 1.0).with_nan(i.hi == f64::INFINITY);
                assert_eq!(i.sin(), full, "{i:?}");
                assert_eq!(i.cos(), full, "{i:?}");
            }
        }
        let wide = Interval::new(-1e300, 1e300);
        assert_eq!(wide.sin(), Interval::new(-1.0, 1.0));
        assert!(Interval::point(1e20).tan().maybe_nonfinite());
        // A moderate argument is still narrow: sin(1000) = 0.8269904807.
        let s = Interval::point(1000.0).sin();
        assert!(s.contains(1000f64.sin()) && s.width() < 1e-12, "{s:?}");
    }

    #[test]
    fn the_edges_of_f64_are_enclosed_as_the_machine_computes_them() {
        use crate::ops::Domain;
        let inf = f64::INFINITY;
        // hypot does not overflow in the squares.
        let h = Interval::point(-1e300).hypot(Interval::point(3.0));
        assert!(h.contains(Domain::hypot(-1e300, 3.0)) && !h.nan, "{h:?}");
        // sin, cos and tan of ±∞ are NaN.
        for i in [Interval::point(-inf), Interval::new(0.0, inf)] {
            assert!(i.sin().nan && i.cos().nan && i.tan().nan, "{i:?}");
        }
        // ∞ − ∞ and 0 · ∞ are NaN.
        assert!(Interval::new(0.0, inf).sub(Interval::point(inf)).nan);
        assert!(Interval::new(-1.0, 1.0).mul(Interval::point(inf)).nan);
        // pow(−∞, y) and (−2)^3 are defined, and enclosed beside the NaN of other negatives.
        let p = Interval::point(-inf).pow(Interval::point(-1e-300));
        assert!(p.contains(Domain::pow(-inf, -1e-300)) && p.nan, "{p:?}");
        let p = Interval::new(-2.0, -1.0).pow(Interval::new(2.5, 3.5));
        assert!(p.contains(-8.0) && p.nan, "{p:?}");
        // An undefined exponent stays undefined, also for x².
        let nan_two = Interval::point(2.0).with_nan(true);
        assert!(Interval::point(3.0).pow(nan_two).nan);
        // clamp: undefined where lo may exceed hi, and bounded by its corners.
        let c = Interval::new(0.0, 10.0).clamp(Interval::point(2.0), Interval::new(1.0, 3.0));
        assert!(
            c.nan && c.contains(2.0) && c.contains(3.0) && !c.contains(3.5),
            "{c:?}"
        );
        let c = Interval::new(0.0, 10.0).clamp(Interval::point(1.0), Interval::point(3.0));
        assert!(!c.nan && c.lo == 1.0 && c.hi == 3.0, "{c:?}");
    }

    #[test]
    fn signs_known_exactly_are_not_rounded_across_zero() {
        let sq = Interval::new(-5.0, 5.0).sqr();
        let sum = sq.add(sq);
        assert_eq!(sum.lo, 0.0, "{sum:?}");
        assert!(!sum.sqrt().nan);
        // Non-negative factors and quotients stay non-negative, mixed signs non-positive.
        let p = Interval::new(0.0, 3.0).mul(Interval::new(1e-300, 1e-10));
        assert!(p.lo == 0.0 && p.contains(3e-10), "{p:?}");
        let n = Interval::new(-2.0, -1e-300).mul(Interval::new(1e-300, 4.0));
        assert!(n.hi == 0.0 && n.contains(-8.0), "{n:?}");
        let q = Interval::new(0.0, 1.0).div(Interval::new(2.0, 4.0));
        assert!(q.lo == 0.0 && q.contains(0.5), "{q:?}");
        // A sum that is not exact is still rounded outward, on its error's side; 0.1 − 0.3 is
        // exact, 0.1 − 0.7 a little above the double it rounds to.
        let s = Interval::point(0.1).add(Interval::point(-0.3));
        assert!(s.lo == 0.1 - 0.3 && s.hi == 0.1 - 0.3, "{s:?}");
        let s = Interval::point(0.1).add(Interval::point(-0.7));
        assert!(s.lo == 0.1 - 0.7 && s.hi > 0.1 - 0.7, "{s:?}");
    }

    #[test]
    fn shape_bounds_keep_undefinedness() {
        let u = Interval::ENTIRE.with_nan(true).unit_component();
        assert!(u.nan && u.mag() <= 1.0 + 1e-15, "{u:?}");
        let k = Interval::new(-0.5, 0.25);
        let v = Interval::ENTIRE.scaled_unit(k, Interval::new(1e-3, 2.0));
        assert!(
            !v.nan && v.mag() <= 0.5 * (1.0 + 1e-14) && v.contains(-0.5),
            "{v:?}"
        );
        // k/|e| may overflow for a tiny |e|: then the value may be infinite.
        assert!(
            Interval::ENTIRE
                .scaled_unit(k, Interval::new(1e-310, 2.0))
                .nan
        );
    }

    #[test]
    fn hypot_around_the_origin_is_defined() {
        let u = Interval::new(-1.0, 1.0);
        let h = u.hypot(u);
        assert!(!h.nan && h.lo == 0.0 && h.contains(2f64.sqrt()), "{h:?}");
    }

    #[test]
    fn trig_finds_interior_extremes() {
        let s = Interval::new(1.0, 2.0).sin();
        assert_eq!(s.hi, 1.0);
        assert!(s.lo <= 1.0f64.sin());
        let c = Interval::new(3.0, 3.5).cos();
        assert_eq!(c.lo, -1.0);
        assert!(Interval::new(1.0, 2.0).tan().maybe_nonfinite());
    }

    #[test]
    fn comparisons_are_three_valued() {
        let a = Interval::new(0.0, 1.0);
        let b = Interval::new(2.0, 3.0);
        assert_eq!(lt(a, b), Tri::True);
        assert_eq!(lt(b, a), Tri::False);
        assert_eq!(lt(a, Interval::new(0.5, 0.6)), Tri::Unknown);
        assert_eq!(le(Interval::point(1.0), Interval::point(1.0)), Tri::True);
        assert_eq!(lt(Interval::point(1.0), Interval::point(1.0)), Tri::False);
        assert_eq!(Tri::Unknown.and(Tri::False), Tri::False);
        assert_eq!(Tri::Unknown.or(Tri::True), Tri::True);
    }
}
