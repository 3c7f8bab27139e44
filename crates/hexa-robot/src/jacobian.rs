//! The leg Jacobian, derived from Eq. 2 (not copied from the paper's Appendix 1, whose J₁₂ and
//! several signs are wrong), its time derivative, joint rates (Eq. 11), joint accelerations
//! q̈ = J⁻¹(Ẍ − J̇q̇) (Eq. 12 as corrected in docs/paper.md) and the distance to the singularities of
//! Eq. 13. Everything is in the leg frame: X in m, q = (α, β, γ) in rad.

use super::kinematics::{radial_reach_from, radial_reach_m, LegDims, LegTrig};
use nalgebra::{Matrix3, Vector3};

/// J = ∂X/∂q of Eq. 2 at q (m/rad). With c = l₃cos(γ−β) + l₂cos β + l₁ and s = sin(γ−β):
///
/// ```text
/// [ c cos α   (l₃s − l₂ sin β) sin α   −l₃ s sin α ]
/// [ −c sin α  (l₃s − l₂ sin β) cos α   −l₃ s cos α ]
/// [ 0         l₂ cos β + l₃ cos(γ−β)   −l₃ cos(γ−β)]
/// ```
#[inline]
pub fn jacobian(dims: &LegDims, q: &Vector3<f64>) -> Matrix3<f64> {
    jacobian_of(dims, &LegTrig::of(q))
}

/// [`jacobian`] from the pose's sines and cosines.
#[inline]
pub fn jacobian_of(dims: &LegDims, t: &LegTrig) -> Matrix3<f64> {
    let (sa, ca, sb, cb, s, co) = (t.sa, t.ca, t.sb, t.cb, t.sgb, t.cgb);
    let (l2, l3) = (dims.l2_m, dims.l3_m);
    let c = radial_reach_from(dims, co, cb);
    let dc_db = l3 * s - l2 * sb;
    let dc_dg = -l3 * s;
    let dz_db = l2 * cb + l3 * co;
    let dz_dg = -l3 * co;
    Matrix3::new(
        c * ca,
        dc_db * sa,
        dc_dg * sa,
        -c * sa,
        dc_db * ca,
        dc_dg * ca,
        0.0,
        dz_db,
        dz_dg,
    )
}

/// dJ/dt at q moving with rates qd (m/(rad·s)).
#[inline]
pub fn jacobian_dot(dims: &LegDims, q: &Vector3<f64>, qd: &Vector3<f64>) -> Matrix3<f64> {
    let (sa, ca) = q[0].sin_cos();
    let (sb, cb) = q[1].sin_cos();
    let (s, co) = (q[2] - q[1]).sin_cos();
    let (l1, l2, l3) = (dims.l1_m, dims.l2_m, dims.l3_m);
    let (ad, bd) = (qd[0], qd[1]);
    let pd = qd[2] - qd[1]; // d(γ − β)/dt
    let c = l3 * co + l2 * cb + l1;
    let c_dot = -l3 * s * pd - l2 * sb * bd;
    let dc_db = l3 * s - l2 * sb;
    let dc_db_dot = l3 * co * pd - l2 * cb * bd;
    let dc_dg = -l3 * s;
    let dc_dg_dot = -l3 * co * pd;
    let dz_db_dot = -l2 * sb * bd - l3 * s * pd;
    let dz_dg_dot = l3 * s * pd;
    Matrix3::new(
        c_dot * ca - c * sa * ad,
        dc_db_dot * sa + dc_db * ca * ad,
        dc_dg_dot * sa + dc_dg * ca * ad,
        -c_dot * sa - c * ca * ad,
        dc_db_dot * ca - dc_db * sa * ad,
        dc_dg_dot * ca - dc_dg * sa * ad,
        0.0,
        dz_db_dot,
        dz_dg_dot,
    )
}

/// det J = c · l₂ l₃ sin γ: zero exactly on the singularities of Eq. 13 (m³/rad³).
#[inline]
pub fn jacobian_det(dims: &LegDims, q: &Vector3<f64>) -> f64 {
    radial_reach_m(dims, q) * dims.l2_m * dims.l3_m * q[2].sin()
}

/// How far a leg pose is from the singularities of Eq. 13.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SingularityDistance {
    /// |sin γ| (Eq. 13a: 0 with the knee straight or folded), dimensionless in [0, 1].
    pub sin_gamma: f64,
    /// |c|, the foot's horizontal distance from the hip axis (Eq. 13b: 0 on it), m.
    pub radial_m: f64,
    /// |det J| / (l₂ l₃ (l₁ + l₂ + l₃)): the product of the two, scaled to at most 1.
    pub normalised: f64,
}

/// The distance of q to the singularities of Eq. 13.
pub fn singularity_distance(dims: &LegDims, q: &Vector3<f64>) -> SingularityDistance {
    singularity_distance_of(dims, &LegTrig::of(q))
}

/// [`singularity_distance`] from the pose's sines and cosines.
#[inline]
pub fn singularity_distance_of(dims: &LegDims, t: &LegTrig) -> SingularityDistance {
    let sin_gamma = t.sg.abs();
    let radial_m = radial_reach_from(dims, t.cgb, t.cb).abs();
    SingularityDistance {
        sin_gamma,
        radial_m,
        normalised: sin_gamma * radial_m / (dims.l1_m + dims.l2_m + dims.l3_m),
    }
}

/// Below this |det J| / (l₂ l₃ (l₁+l₂+l₃)) the leg counts as singular.
pub const SINGULAR_EPS: f64 = 1e-9;

/// Solves J x = b with the closed-form inverse; `None` when J is singular.
#[inline]
fn solve(singularity: f64, j: &Matrix3<f64>, b: &Vector3<f64>) -> Option<Vector3<f64>> {
    if singularity < SINGULAR_EPS {
        return None;
    }
    let x = j.try_inverse()? * b;
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Joint rates q̇ = J⁻¹ Ẋ (Eq. 11), rad/s, from the foot velocity in the leg frame (m/s).
/// `None` at a singularity.
#[inline]
pub fn joint_rates(
    dims: &LegDims,
    q: &Vector3<f64>,
    foot_vel_leg: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    let trig = LegTrig::of(q);
    let singularity = singularity_distance_of(dims, &trig).normalised;
    joint_rates_away_from(dims, &trig, singularity, foot_vel_leg)
}

/// [`joint_rates`] where the caller has the pose's sines and cosines ([`LegTrig::of`]) and its
/// normalised singularity distance ([`singularity_distance_of`]`.normalised`): neither is
/// computed twice.
#[inline]
pub fn joint_rates_away_from(
    dims: &LegDims,
    trig: &LegTrig,
    singularity: f64,
    foot_vel_leg: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    solve(singularity, &jacobian_of(dims, trig), foot_vel_leg)
}

/// Joint accelerations q̈ = J⁻¹ (Ẍ − J̇ q̇) (rad/s²) from the foot acceleration in the leg frame
/// (m/s²) and the joint rates (rad/s). `None` at a singularity.
pub fn joint_accelerations(
    dims: &LegDims,
    q: &Vector3<f64>,
    qd: &Vector3<f64>,
    foot_acc_leg: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    let rhs = foot_acc_leg - jacobian_dot(dims, q, qd) * qd;
    let trig = LegTrig::of(q);
    let singularity = singularity_distance_of(dims, &trig).normalised;
    solve(singularity, &jacobian_of(dims, &trig), &rhs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn determinant_formula_matches_nalgebra() {
        let dims = LegDims {
            l1_m: 0.01,
            ..LegDims::TABLE_1
        };
        let q = Vector3::new(0.3, 0.5, 1.9);
        let det = jacobian(&dims, &q).determinant();
        assert!((det - jacobian_det(&dims, &q)).abs() < 1e-15, "{det}");
    }

    #[test]
    fn straight_knee_is_singular() {
        let q = Vector3::new(0.0, 0.2, 0.0);
        assert!(joint_rates(&LegDims::TABLE_1, &q, &Vector3::new(0.0, 1.0, 0.0)).is_none());
    }
}
