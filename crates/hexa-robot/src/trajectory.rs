//! Foot trajectories of the transfer phase: the quartic of Eq. 23 (a "quadratic" in the paper, but
//! five conditions per axis fix five coefficients: start, middle and end position, start and end
//! velocity). Positions in m, velocities in m/s, time in s; the frame is the caller's.

use nalgebra::Vector3;

/// p(t) = a₀ + a₁s + a₂s² + a₃s³ + a₄s⁴ with s = t / duration, per axis (Eq. 23).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quartic {
    /// Coefficients in the normalised time s ∈ [0, 1] (m).
    pub coeffs: [Vector3<f64>; 5],
    /// Duration of the segment (s), > 0.
    pub duration_s: f64,
}

impl Quartic {
    /// The quartic with p(0) = `start_m`, ṗ(0) = `start_vel_mps`, p(T/2) = `middle_m`,
    /// p(T) = `end_m`, ṗ(T) = `end_vel_mps`, T = `duration_s` > 0.
    #[inline]
    pub fn through(
        start_m: Vector3<f64>,
        start_vel_mps: Vector3<f64>,
        middle_m: Vector3<f64>,
        end_m: Vector3<f64>,
        end_vel_mps: Vector3<f64>,
        duration_s: f64,
    ) -> Quartic {
        // In s, velocities scale by the duration.
        let v0 = start_vel_mps * duration_s;
        let v1 = end_vel_mps * duration_s;
        let a = end_m - start_m - v0; // a2 + a3 + a4
        let b = v1 - v0; // 2a2 + 3a3 + 4a4
        let c = middle_m - start_m - v0 * 0.5; // a2/4 + a3/8 + a4/16
        let a4 = b * 2.0 - a * 8.0 + c * 16.0;
        let a3 = b - a * 2.0 - a4 * 2.0;
        let a2 = a - a3 - a4;
        Quartic {
            coeffs: [start_m, v0, a2, a3, a4],
            duration_s,
        }
    }

    /// Position at `t_s` ∈ [0, duration] (m).
    #[inline]
    pub fn position(&self, t_s: f64) -> Vector3<f64> {
        let s = t_s / self.duration_s;
        let [a0, a1, a2, a3, a4] = &self.coeffs;
        a0 + (a1 + (a2 + (a3 + a4 * s) * s) * s) * s
    }

    /// Velocity at `t_s` (m/s).
    #[inline]
    pub fn velocity(&self, t_s: f64) -> Vector3<f64> {
        let s = t_s / self.duration_s;
        let [_, a1, a2, a3, a4] = &self.coeffs;
        (a1 + (a2 * 2.0 + (a3 * 3.0 + a4 * (4.0 * s)) * s) * s) / self.duration_s
    }

    /// Acceleration at `t_s` (m/s²).
    #[inline]
    pub fn acceleration(&self, t_s: f64) -> Vector3<f64> {
        let s = t_s / self.duration_s;
        let [_, _, a2, a3, a4] = &self.coeffs;
        (a2 * 2.0 + (a3 * 6.0 + a4 * (12.0 * s)) * s) / (self.duration_s * self.duration_s)
    }
}

/// The swing of a foot over still ground: from `liftoff_m` to `touchdown_m` in `duration_s`, at
/// rest at both ends (the ground's velocity), raised `step_height_m` above the chord's middle.
#[inline]
pub fn swing(
    liftoff_m: Vector3<f64>,
    touchdown_m: Vector3<f64>,
    step_height_m: f64,
    duration_s: f64,
) -> Quartic {
    let middle = (liftoff_m + touchdown_m) * 0.5 + Vector3::new(0.0, 0.0, step_height_m);
    Quartic::through(
        liftoff_m,
        Vector3::zeros(),
        middle,
        touchdown_m,
        Vector3::zeros(),
        duration_s,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertical_profile_is_the_textbook_bump() {
        let q = swing(Vector3::zeros(), Vector3::zeros(), 0.02, 1.0);
        for k in 0..=10 {
            let s = k as f64 / 10.0;
            let want = 16.0 * 0.02 * s * s * (1.0 - s) * (1.0 - s);
            assert!((q.position(s).z - want).abs() < 1e-15);
        }
    }
}
