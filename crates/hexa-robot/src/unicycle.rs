//! The unicycle model and the reference point (Eq. 24–27, Eq. 27 in the corrected order of
//! docs/paper.md), the exact motion of the CoG on its arc over a step (Eq. 20), and the support-phase
//! foot in the moving body frame (Eq. 21). θ is measured from the global Y axis, counter-clockwise:
//! the heading is (−sin θ, cos θ). Positions in m, angles in rad, velocities in m/s and rad/s.

use nalgebra::{Matrix2, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// The planar pose of the CoG in the global frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// x of the CoG, global frame (m).
    pub x_m: f64,
    /// y of the CoG, global frame (m).
    pub y_m: f64,
    /// Heading θ from the global Y axis, counter-clockwise (rad); not wrapped.
    pub theta_rad: f64,
}

impl Pose {
    /// A pose.
    pub fn new(x_m: f64, y_m: f64, theta_rad: f64) -> Pose {
        Pose {
            x_m,
            y_m,
            theta_rad,
        }
    }
    /// The CoG position, global frame (m).
    pub fn position(&self) -> Vector2<f64> {
        Vector2::new(self.x_m, self.y_m)
    }
    /// The unit heading (−sin θ, cos θ).
    pub fn heading(&self) -> Vector2<f64> {
        Vector2::new(-self.theta_rad.sin(), self.theta_rad.cos())
    }
    /// A body-frame point in the global frame (m); the body origin is at height `body_height_m`.
    #[inline]
    pub fn to_global(&self, p_body: &Vector3<f64>, body_height_m: f64) -> Vector3<f64> {
        self.to_global_turned(p_body, body_height_m, self.theta_rad.sin_cos())
    }
    /// [`Pose::to_global`] with θ's sine and cosine given (`theta_rad.sin_cos()`).
    #[inline]
    pub fn to_global_turned(
        &self,
        p_body: &Vector3<f64>,
        body_height_m: f64,
        (s, c): (f64, f64),
    ) -> Vector3<f64> {
        Vector3::new(
            self.x_m + c * p_body.x - s * p_body.y,
            self.y_m + s * p_body.x + c * p_body.y,
            body_height_m + p_body.z,
        )
    }
    /// A global-frame point in the body frame (m).
    #[inline]
    pub fn to_body(&self, p_global: &Vector3<f64>, body_height_m: f64) -> Vector3<f64> {
        self.to_body_turned(p_global, body_height_m, self.theta_rad.sin_cos())
    }
    /// [`Pose::to_body`] with θ's sine and cosine given (`theta_rad.sin_cos()`).
    #[inline]
    pub fn to_body_turned(
        &self,
        p_global: &Vector3<f64>,
        body_height_m: f64,
        (s, c): (f64, f64),
    ) -> Vector3<f64> {
        let (dx, dy) = (p_global.x - self.x_m, p_global.y - self.y_m);
        Vector3::new(
            c * dx + s * dy,
            -s * dx + c * dy,
            p_global.z - body_height_m,
        )
    }
}

/// A = [[−sin θ, −cos θ], [cos θ, −sin θ]] of Eq. 26 (orthogonal).
#[inline]
pub fn a_matrix(theta_rad: f64) -> Matrix2<f64> {
    a_matrix_turned(theta_rad.sin_cos())
}

/// [`a_matrix`] from θ's sine and cosine.
#[inline]
pub fn a_matrix_turned((s, c): (f64, f64)) -> Matrix2<f64> {
    Matrix2::new(-s, -c, c, -s)
}

/// Eq. 24: the reference point, a distance `l_m` ahead of the CoG along the heading (behind when
/// negative), global frame (m).
#[inline]
pub fn reference_point(pose: &Pose, l_m: f64) -> Vector2<f64> {
    reference_point_turned(pose, l_m, pose.theta_rad.sin_cos())
}

/// [`reference_point`] with θ's sine and cosine given (`theta_rad.sin_cos()`).
#[inline]
pub fn reference_point_turned(pose: &Pose, l_m: f64, (s, c): (f64, f64)) -> Vector2<f64> {
    pose.position() + Vector2::new(-s, c) * l_m
}

/// Eq. 26: the reference point's velocity (m/s, global) from the unicycle's v (m/s) and ω (rad/s).
#[inline]
pub fn reference_velocity(theta_rad: f64, l_m: f64, v_mps: f64, omega_radps: f64) -> Vector2<f64> {
    a_matrix(theta_rad) * Vector2::new(v_mps, l_m * omega_radps)
}

/// Eq. 27 corrected: (v, ω) = diag(1, 1/L) · Aᵀ · dX̃, from the reference velocity (m/s, global).
/// `l_m` must be non-zero (with L = 0 the reference point is the CoG, which cannot turn by moving).
#[inline]
pub fn unicycle_from_reference(theta_rad: f64, l_m: f64, dref_mps: Vector2<f64>) -> (f64, f64) {
    unicycle_from_reference_turned(theta_rad.sin_cos(), l_m, dref_mps)
}

/// [`unicycle_from_reference`] with θ's sine and cosine given (`theta_rad.sin_cos()`).
#[inline]
pub fn unicycle_from_reference_turned(
    sin_cos: (f64, f64),
    l_m: f64,
    dref_mps: Vector2<f64>,
) -> (f64, f64) {
    let w = a_matrix_turned(sin_cos).transpose() * dref_mps;
    (w[0], w[1] / l_m)
}

/// The pose after moving for `dt_s` (s, may be negative) with constant v and ω, exactly on the arc
/// (Eq. 20), a straight line when ω = 0.
#[inline]
pub fn advance(pose: &Pose, v_mps: f64, omega_radps: f64, dt_s: f64) -> Pose {
    let dtheta = omega_radps * dt_s;
    let theta2 = pose.theta_rad + dtheta;
    // Chord of the arc: |Δ| = v dt · sin(dθ/2)/(dθ/2) along the mid-heading θ + dθ/2; this is
    // R_CoG (cos θ₂ − cos θ₁, sin θ₂ − sin θ₁) of Eq. 20 without its cancellation at small ω.
    let half = 0.5 * dtheta;
    let k = if half.abs() < 1e-4 {
        1.0 - half * half / 6.0
    } else {
        half.sin() / half
    };
    let (sm, cm) = (pose.theta_rad + half).sin_cos();
    let d = v_mps * dt_s * k;
    let (dx, dy) = (-d * sm, d * cm);
    Pose::new(pose.x_m + dx, pose.y_m + dy, theta2)
}

/// Eq. 21 (with Eq. 20), in this crate's frames: a foot fixed on the ground at `foot_body1_m` in the
/// body frame B₁, seen from the body frame B₂ after the robot moved `dt_s` with v and ω.
pub fn support_foot_body(
    foot_body1_m: &Vector3<f64>,
    v_mps: f64,
    omega_radps: f64,
    dt_s: f64,
) -> Vector3<f64> {
    let moved = advance(&Pose::default(), v_mps, omega_radps, dt_s);
    moved.to_body(foot_body1_m, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_eq_27_is_not_the_inverse_but_the_corrected_one_is() {
        let (theta, l, v, w) = (0.7, 0.1, 0.03, 0.4);
        let d = reference_velocity(theta, l, v, w);
        let (v2, w2) = unicycle_from_reference(theta, l, d);
        assert!((v2 - v).abs() < 1e-15 && (w2 - w).abs() < 1e-14);
        // As printed: Aᵀ · diag(1, 1/L) · dX̃.
        let printed = a_matrix(theta).transpose() * Vector2::new(d[0], d[1] / l);
        assert!((printed[0] - v).abs() > 1e-3 || (printed[1] - w).abs() > 1e-3);
    }

    #[test]
    fn advance_matches_eq_20_and_the_straight_line() {
        let p = Pose::new(0.1, -0.2, 0.3);
        let (v, w, dt) = (0.05, 0.7, 0.4);
        let a = advance(&p, v, w, dt);
        let r = v / w;
        let (t1, t2) = (p.theta_rad, p.theta_rad + w * dt);
        let want = Vector2::new(
            p.x_m + r * (t2.cos() - t1.cos()),
            p.y_m + r * (t2.sin() - t1.sin()),
        );
        assert!((a.position() - want).norm() < 1e-14);
        assert!((a.theta_rad - t2).abs() < 1e-15);
        let s = advance(&p, v, 0.0, dt);
        assert!((s.position() - (p.position() + p.heading() * v * dt)).norm() < 1e-15);
        // The series branch (|dθ/2| < 1e-4) agrees with Eq. 20 evaluated directly.
        let w = 0.99e-4 * 2.0 / dt;
        let b = advance(&p, v, w, dt);
        let r = v / w;
        let t2 = t1 + w * dt;
        let want = Vector2::new(
            p.x_m + r * (t2.cos() - t1.cos()),
            p.y_m + r * (t2.sin() - t1.sin()),
        );
        assert!((b.position() - want).norm() < 1e-12);
    }
}
