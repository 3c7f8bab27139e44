//! Where a step's path may leave a range and come back before the step ends: the cubic Hermite
//! interpolant through the step's end values and slopes, and its extrema inside the step. The
//! executor takes an extremum outside the range as a hint only: it flows the step from its start
//! to that time and reports what that state says (`Executor::locate_ranges`).

/// The interpolant's rounding, relative to the largest of the step's magnitudes (its end values
/// and its slopes times the step): each of the cubic's coefficients is a sum of a few of them,
/// so its value is off by a few units in the last place of the largest, well under this.
pub(crate) const ROUNDING: f64 = 64.0 * f64::EPSILON;

/// One component over one step of length `h`: its values at the ends (`y`), its slopes there
/// (`f`), per second.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ends {
    pub y: [f64; 2],
    pub f: [f64; 2],
}

/// The earliest time inside the step, as a fraction of it in (0, 1), at which the cubic Hermite
/// interpolant of `ends` has an extremum outside `[lo, hi]` by more than its rounding
/// ([`ROUNDING`] of the step's magnitudes); `None` where it has none, and where a magnitude
/// overflows.
pub(crate) fn excursion(ends: Ends, h: f64, [lo, hi]: [f64; 2]) -> Option<f64> {
    let ([y0, y1], [f0, f1]) = (ends.y, ends.f);
    // p(s) = y0 + a s + c2 s² + c3 s³ on s in [0, 1]: p(0) = y0, p(1) = y1, p'(0) = h f0,
    // p'(1) = h f1.
    let (a, b, d) = (h * f0, h * f1, y1 - y0);
    let c2 = 3.0 * d - 2.0 * a - b;
    let c3 = a + b - 2.0 * d;
    let margin = ROUNDING * y0.abs().max(y1.abs()).max(a.abs()).max(b.abs());
    if !(margin.is_finite() && c2.is_finite() && c3.is_finite()) {
        return None;
    }
    // The cubic lies within the hull of its Bézier control points y0, y0 + a/3, y1 − b/3, y1:
    // where they are all inside, so is it.
    let (p1, p2) = (y0 + a / 3.0, y1 - b / 3.0);
    let (low, high) = (lo - margin, hi + margin);
    if p1 >= low
        && p1 <= high
        && p2 >= low
        && p2 <= high
        && y0 >= low
        && y0 <= high
        && y1 >= low
        && y1 <= high
    {
        return None;
    }
    // p'(s) = 3 c3 s² + 2 c2 s + a: its roots q / (3 c3) and a / q, the stable pair. A
    // quadratic term of 0 (or a root at 0) makes one of them infinite or NaN, outside (0, 1).
    let disc = c2 * c2 - 3.0 * c3 * a;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let q = -(c2 + disc.sqrt().copysign(c2));
    let p = |s: f64| y0 + s * (a + s * (c2 + s * c3));
    let outside = |s: f64| {
        let v = p(s);
        s > 0.0 && s < 1.0 && (v < lo - margin || v > hi + margin)
    };
    let (r1, r2) = (q / (3.0 * c3), a / q);
    let (first, second) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
    [first, second].into_iter().find(|&s| outside(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ends of x = A sin(ωt) over [t0, t0 + h].
    fn sine(amplitude: f64, omega: f64, t0: f64, h: f64) -> Ends {
        let (t1, a) = (t0 + h, amplitude);
        Ends {
            y: [a * (omega * t0).sin(), a * (omega * t1).sin()],
            f: [
                a * omega * (omega * t0).cos(),
                a * omega * (omega * t1).cos(),
            ],
        }
    }

    #[test]
    fn a_peak_over_the_bound_inside_the_step_is_found_near_the_peak() {
        // The peak of 1.0001 sin(10 t) at t = π/20 ≈ 0.15708 s, inside the step from 0.15 to
        // 0.16, where both ends are below 1. The interpolant's error on a sine is about
        // (ωh)⁴/384 of its amplitude, 3·10⁻⁷, far under the 10⁻⁴ excursion.
        let ends = sine(1.0001, 10.0, 0.15, 0.01);
        assert!(ends.y.iter().all(|y| *y < 1.0), "{ends:?}");
        let s = excursion(ends, 0.01, [-1.0, 1.0]).expect("an excursion");
        let t = 0.15 + s * 0.01;
        let peak = std::f64::consts::PI / 20.0;
        // The extremum of the cubic against the sine's: within 10⁻⁵ s (the cubic's slope error
        // of ~10⁻⁶ /s at the peak over its curvature of 100 /s²).
        assert!((t - peak).abs() < 1e-5, "{t} against {peak}");
        // Just under the bound, the same step has none.
        assert_eq!(
            excursion(sine(0.9999, 10.0, 0.15, 0.01), 0.01, [-1.0, 1.0]),
            None
        );
        // A trough under the low bound the same way.
        let trough = sine(-1.0001, 10.0, 0.15, 0.01);
        assert!(excursion(trough, 0.01, [-1.0, 1.0]).is_some());
    }

    #[test]
    fn a_monotone_step_a_constant_and_an_extremum_at_an_end_are_no_excursion() {
        let r = [0.0, 1.0];
        // A line, a constant, and 3s² − 2s³, from 0 to 1 with slope 0 at both ends.
        let line = Ends {
            y: [0.2, 0.8],
            f: [0.6, 0.6],
        };
        assert_eq!(excursion(line, 1.0, r), None);
        let still = Ends {
            y: [1.0, 1.0],
            f: [0.0, 0.0],
        };
        assert_eq!(excursion(still, 0.01, r), None);
        let smooth = Ends {
            y: [0.0, 1.0],
            f: [0.0, 0.0],
        };
        assert_eq!(excursion(smooth, 1.0, r), None);
    }

    #[test]
    fn a_quadratic_is_exact_and_the_earlier_of_two_extrema_comes_first() {
        // x = 4.8 (t − t²) over [0, 0.9]: a quadratic, which the cubic is, with its peak of 1.2
        // at t = 0.5.
        let f = |t: f64| 4.8 * (1.0 - 2.0 * t);
        let ends = Ends {
            y: [0.0, 4.8 * (0.9 - 0.81)],
            f: [f(0.0), f(0.9)],
        };
        let s = excursion(ends, 0.9, [-1.0, 1.0]).expect("the peak");
        assert!((s * 0.9 - 0.5).abs() < 1e-12, "{}", s * 0.9);
        // p(s) = 0.5 + 3.2 s − 9.6 s² + 6.4 s³ on [0, 1] (p' = 3.2 − 19.2 s + 19.2 s²): a peak
        // near 0.211 (over 0.8) and a trough near 0.789 (under 0.2); with [0.2, 0.8] both are
        // out, and the peak is the earlier.
        let two = Ends {
            y: [0.5, 0.5],
            f: [3.2, 3.2],
        };
        let s = excursion(two, 1.0, [0.2, 0.8]).expect("both out");
        assert!((s - (0.5 - (1.0f64 / 12.0).sqrt())).abs() < 1e-12, "{s}");
        // Only the trough out: it is found.
        let s = excursion(two, 1.0, [0.2, 0.9]).expect("the trough");
        assert!((s - (0.5 + (1.0f64 / 12.0).sqrt())).abs() < 1e-12, "{s}");
    }

    #[test]
    fn an_excursion_within_rounding_of_the_bound_and_overflowing_magnitudes_are_none() {
        // A peak 10⁻¹⁶ over a bound that both ends are at: rounding, not an excursion; 10⁻¹²
        // over it is one.
        let top = 1.0 - 1e-12;
        let at_bound = |excess: f64| Ends {
            y: [top, top],
            f: [400.0 * excess, -400.0 * excess],
        };
        assert_eq!(excursion(at_bound(1e-16), 0.01, [0.0, top]), None);
        let s = excursion(at_bound(1e-12), 0.01, [0.0, top]).expect("over by 10⁻¹²");
        assert!((s - 0.5).abs() < 1e-9, "{s}");
        let huge = Ends {
            y: [0.0, 0.0],
            f: [f64::MAX, -f64::MAX],
        };
        assert_eq!(excursion(huge, 10.0, [-1.0, 1.0]), None);
    }
}
