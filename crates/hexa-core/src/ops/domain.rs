//! The value domains the ops compute in, and THE definition of every operation: the `f64`
//! implementation of [`Domain`].
//!
//! The executor's machine (`ir::vm`), constant folding in the compiler, the evaluation of
//! parameters and `require`s (`sema`) and the checker's `f64` interpreter all compute with these
//! functions, so they cannot disagree. The checker's other domains (intervals, dual numbers) implement
//! the same trait; each of their operations encloses what the `f64` one computes
//! (`docs/semantics.md` states the edge cases).

/// The arithmetic of a value domain: what an op needs to compute its result.
///
/// In generic code the methods are called by name (`a.add(b)`); inside an `impl` for `f64`, call
/// the inherent functions by path (`f64::min(a, b)`), since `f64::min` and `f64::clamp` differ
/// from these on NaN and on an empty range.
pub trait Domain: Copy + std::fmt::Debug {
    fn konst(x: f64) -> Self;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    /// `self ^ e`.
    fn pow(self, e: Self) -> Self;
    fn neg(self) -> Self;
    /// `self · self`: the one value squared, which an enclosure knows is never negative (a
    /// product of two operands that happen to hold the same value does not).
    fn sqr(self) -> Self {
        self.mul(self)
    }
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn tan(self) -> Self;
    /// `(sin, cos)` of the value.
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    fn sign(self) -> Self;
    /// `atan2(self, x)`: the angle of the point (x, self).
    fn atan2(self, x: Self) -> Self;
    fn min(self, o: Self) -> Self;
    fn max(self, o: Self) -> Self;
    /// `clamp(self, lo, hi)`.
    fn clamp(self, lo: Self, hi: Self) -> Self;
    /// `sqrt(self² + o²)`.
    fn hypot(self, o: Self) -> Self;
    /// Whether the value is (or, for an enclosure, may be) NaN or infinite: where the machine
    /// traps.
    fn maybe_nonfinite(self) -> bool;
}

/// The machine's arithmetic. Every operation propagates NaN: a NaN operand gives a NaN result,
/// so an undefined value is never hidden (it reaches a check and stops the run).
impl Domain for f64 {
    #[inline(always)]
    fn konst(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn add(self, o: f64) -> f64 {
        self + o
    }
    #[inline(always)]
    fn sub(self, o: f64) -> f64 {
        self - o
    }
    #[inline(always)]
    fn mul(self, o: f64) -> f64 {
        self * o
    }
    #[inline(always)]
    fn div(self, o: f64) -> f64 {
        self / o
    }
    /// IEEE `pow` (a negative base with a non-integer exponent is NaN, `0 ^ 0 = 1`), except that
    /// a NaN operand gives NaN (IEEE has `NaN ^ 0 = 1 ^ NaN = 1`); `x ^ 2` is `x * x`.
    #[inline(always)]
    fn pow(self, e: f64) -> f64 {
        if e == 2.0 {
            self * self
        } else if self.is_nan() || e.is_nan() {
            f64::NAN
        } else {
            f64::powf(self, e)
        }
    }
    #[inline(always)]
    fn neg(self) -> f64 {
        -self
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> f64 {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> f64 {
        f64::ln(self)
    }
    #[inline(always)]
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> f64 {
        f64::cos(self)
    }
    #[inline(always)]
    fn tan(self) -> f64 {
        f64::tan(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        f64::sin_cos(self)
    }
    /// 1 above 0, −1 below; 0 (of the operand's sign) at 0; NaN for NaN.
    #[inline(always)]
    fn sign(self) -> f64 {
        if self > 0.0 {
            1.0
        } else if self < 0.0 {
            -1.0
        } else {
            self // 0, −0 or NaN
        }
    }
    /// IEEE `atan2`: `atan2(0, 0) = 0`, `atan2(0, −1) = π`, `atan2(−0, −1) = −π`.
    #[inline(always)]
    fn atan2(self, x: f64) -> f64 {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn min(self, o: f64) -> f64 {
        if self.is_nan() || o.is_nan() {
            f64::NAN
        } else {
            f64::min(self, o)
        }
    }
    #[inline(always)]
    fn max(self, o: f64) -> f64 {
        if self.is_nan() || o.is_nan() {
            f64::NAN
        } else {
            f64::max(self, o)
        }
    }
    /// `max(lo, min(x, hi))` for `lo <= hi`; undefined (NaN) when `lo > hi` or an operand is NaN.
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> f64 {
        if lo <= hi {
            Domain::max(lo, Domain::min(self, hi))
        } else {
            f64::NAN // lo > hi, or lo or hi is NaN
        }
    }
    /// `sqrt(x² + y²)` without overflow or underflow in the squares (`hypot`); NaN when either
    /// operand is NaN (IEEE `hypot(∞, NaN)` is ∞).
    #[inline(always)]
    fn hypot(self, o: f64) -> f64 {
        if self.is_nan() || o.is_nan() {
            f64::NAN
        } else {
            f64::hypot(self, o)
        }
    }
    #[inline(always)]
    fn maybe_nonfinite(self) -> bool {
        !self.is_finite()
    }
}

/// `[c x − s y, s x + c y]`: `v` turned by the angle whose cosine and sine are `c`, `s`.
#[inline(always)]
pub fn turn<V: Domain>(v: [V; 2], c: V, s: V) -> [V; 2] {
    [c.mul(v[0]).sub(s.mul(v[1])), s.mul(v[0]).add(c.mul(v[1]))]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_cases_are_as_documented() {
        let nan = f64::NAN;
        assert!(Domain::clamp(5.0, 3.0, 1.0).is_nan());
        assert_eq!(Domain::clamp(5.0, 1.0, 3.0), 3.0);
        assert_eq!(Domain::clamp(2.0, 2.0, 2.0), 2.0);
        assert!(Domain::clamp(nan, 1.0, 3.0).is_nan());
        assert!(Domain::clamp(2.0, nan, 3.0).is_nan());
        assert!(Domain::min(nan, 1.0).is_nan() && Domain::min(1.0, nan).is_nan());
        assert!(Domain::max(nan, 1.0).is_nan() && Domain::max(1.0, nan).is_nan());
        assert!(Domain::sign(nan).is_nan());
        assert_eq!(Domain::sign(-0.0f64).to_bits(), (-0.0f64).to_bits());
        assert_eq!(Domain::sign(-3.0), -1.0);
        assert!(Domain::abs(nan).is_nan());
        assert_eq!(Domain::atan2(0.0, 0.0), 0.0);
        assert!(Domain::pow(-8.0, 1.0 / 3.0).is_nan());
        assert_eq!(Domain::pow(-2.0, 3.0), -8.0);
        assert_eq!(Domain::pow(0.0, 0.0), 1.0);
        assert!(Domain::pow(nan, 0.0).is_nan() && Domain::pow(1.0, nan).is_nan());
        assert_eq!(Domain::pow(0.1, 2.0), 0.1 * 0.1);
        assert!(Domain::hypot(f64::INFINITY, nan).is_nan());
        assert_eq!(Domain::hypot(3e300, 4e300), 5e300);
    }
}
