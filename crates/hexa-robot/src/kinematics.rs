//! One leg's kinematics in its own leg frame: forward kinematics (Eq. 2), the paper's geometric
//! inverse kinematics (Eq. 3–10), joint limits, and the error a failed inverse reports.
//!
//! The leg frame Σ_L has its origin at the hip (the coxa joint), z up, and y along the leg's home
//! direction (outward from the body); α turns the leg from +y towards +x, as Eq. 2 implies
//! (x = c sin α, y = c cos α). The coxa is horizontal, so the knee sits at the hip's height and the
//! angle φ of Eq. 10 is identically zero: nothing divides by l₁, and l₁ = 0 (Table 1) is ordinary.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt;

/// The three link lengths of one leg (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegDims {
    /// Coxa length l₁ (m), ≥ 0.
    pub l1_m: f64,
    /// Femur length l₂ (m), > 0.
    pub l2_m: f64,
    /// Tibia length l₃ (m), > 0.
    pub l3_m: f64,
}

impl LegDims {
    /// The lengths of Table 1: l₁ = 0, l₂ = 0.05, l₃ = 0.1 m.
    pub const TABLE_1: LegDims = LegDims {
        l1_m: 0.0,
        l2_m: 0.05,
        l3_m: 0.1,
    };
}

/// A closed interval of joint angle (rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointRange {
    /// Lower bound (rad).
    pub min_rad: f64,
    /// Upper bound (rad).
    pub max_rad: f64,
}

impl JointRange {
    fn contains(&self, q: f64) -> bool {
        q >= self.min_rad && q <= self.max_rad
    }
}

/// Joint limits of every leg (rad). The paper gives none; the defaults keep the leg off the
/// straight-knee and folded singularities (sin γ = 0, Eq. 13a) and α within ±1.3 rad of home.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointLimits {
    /// Coxa angle α (rad).
    pub alpha: JointRange,
    /// Femur angle β (rad).
    pub beta: JointRange,
    /// Tibia angle γ (rad).
    pub gamma: JointRange,
}

impl Default for JointLimits {
    fn default() -> Self {
        JointLimits {
            alpha: JointRange {
                min_rad: -1.3,
                max_rad: 1.3,
            },
            beta: JointRange {
                min_rad: -1.5,
                max_rad: 1.5,
            },
            gamma: JointRange {
                min_rad: 0.05,
                max_rad: PI - 0.05,
            },
        }
    }
}

impl JointLimits {
    /// No limits at all (every angle accepted).
    pub const NONE: JointLimits = JointLimits {
        alpha: JointRange {
            min_rad: f64::NEG_INFINITY,
            max_rad: f64::INFINITY,
        },
        beta: JointRange {
            min_rad: f64::NEG_INFINITY,
            max_rad: f64::INFINITY,
        },
        gamma: JointRange {
            min_rad: f64::NEG_INFINITY,
            max_rad: f64::INFINITY,
        },
    };

    /// The first joint of `q` = (α, β, γ) outside its range, if any.
    pub fn violation(&self, q: &Vector3<f64>) -> Option<IkFailure> {
        let ranges = [
            (Joint::Alpha, self.alpha),
            (Joint::Beta, self.beta),
            (Joint::Gamma, self.gamma),
        ];
        for (k, (joint, range)) in ranges.into_iter().enumerate() {
            if !range.contains(q[k]) {
                return Some(IkFailure::JointLimit {
                    joint,
                    value_rad: q[k],
                    min_rad: range.min_rad,
                    max_rad: range.max_rad,
                });
            }
        }
        None
    }

    /// Whether every bound is finite-or-infinite and ordered (min ≤ max, no NaN).
    pub fn is_valid(&self) -> bool {
        [self.alpha, self.beta, self.gamma]
            .iter()
            .all(|r| r.min_rad <= r.max_rad)
    }
}

/// A joint of a leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Joint {
    /// The coxa (hip) angle α.
    Alpha,
    /// The femur (knee) angle β.
    Beta,
    /// The tibia (ankle) angle γ.
    Gamma,
}

impl fmt::Display for Joint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Joint::Alpha => "alpha (coxa)",
            Joint::Beta => "beta (femur)",
            Joint::Gamma => "gamma (tibia)",
        })
    }
}

/// Why an inverse kinematics failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkFailure {
    /// The knee-to-foot distance l′ is outside [|l₂ − l₃|, l₂ + l₃].
    OutOfReach {
        /// Knee-to-foot distance l′ (m).
        distance_m: f64,
        /// Smallest reachable distance |l₂ − l₃| (m).
        min_m: f64,
        /// Largest reachable distance l₂ + l₃ (m).
        max_m: f64,
    },
    /// The foot is on the vertical axis of the hip, where α is undefined (Eq. 13b).
    OnHipAxis,
    /// The solution exists but a joint is past its limit.
    JointLimit {
        /// Which joint.
        joint: Joint,
        /// Its angle (rad).
        value_rad: f64,
        /// Lower limit (rad).
        min_rad: f64,
        /// Upper limit (rad).
        max_rad: f64,
    },
    /// The target has a NaN or infinite coordinate.
    NonFinite,
}

impl fmt::Display for IkFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            IkFailure::OutOfReach {
                distance_m,
                min_m,
                max_m,
            } => write!(
                f,
                "out of reach: knee-to-foot distance {distance_m:.6} m is outside [{min_m:.6}, {max_m:.6}] m"
            ),
            IkFailure::OnHipAxis => {
                f.write_str("on the hip's vertical axis, where the coxa angle is undefined")
            }
            IkFailure::JointLimit {
                joint,
                value_rad,
                min_rad,
                max_rad,
            } => write!(
                f,
                "joint {joint} would be {value_rad:.6} rad, outside its limits [{min_rad:.6}, {max_rad:.6}] rad"
            ),
            IkFailure::NonFinite => f.write_str("the target is not finite"),
        }
    }
}

/// A failed inverse kinematics: which leg (1–6, if known), the target in the leg frame, and why.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{}target ({:.6}, {:.6}, {:.6}) m in the leg frame: {reason}",
    leg.map(|n| format!("leg {n}: ")).unwrap_or_default(), target_leg_m[0], target_leg_m[1], target_leg_m[2])]
pub struct IkError {
    /// The leg number, 1–6, when the call concerned a leg of the robot.
    pub leg: Option<usize>,
    /// The requested foot position in the leg frame (m).
    pub target_leg_m: [f64; 3],
    /// Why it failed.
    pub reason: IkFailure,
}

/// What the angles of a leg pose are computed from, as [`ik_leg_trig`] computes them: the
/// stepper keeps these and takes the angles (two atan2 and an acos a leg) only when they are
/// read ([`JointAngles::rad`]), the same numbers to the bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAngles {
    /// The foot's x and y in the leg frame: α = atan2(x, y).
    pub foot_xy_m: [f64; 2],
    /// sin β, cos β: β = atan2(sin β, cos β), in (−π, π].
    pub sb: f64,
    pub cb: f64,
    /// cos ψ₁ of Eq. 7a: γ = π − acos(cos ψ₁) (Eq. 9).
    pub cos_psi1: f64,
}

impl JointAngles {
    /// The pose q = 0.
    pub const ZERO: JointAngles = JointAngles {
        foot_xy_m: [0.0, 1.0],
        sb: 0.0,
        cb: 1.0,
        cos_psi1: -1.0,
    };

    /// q = (α, β, γ) (rad), each correctly rounded (pxfm's atan2 and acos: the same bits on every
    /// platform, where the system's libm may be a unit in the last place off).
    #[inline]
    pub fn rad(&self) -> Vector3<f64> {
        Vector3::new(self.alpha(), self.beta(), self.gamma())
    }
    #[inline]
    fn alpha(&self) -> f64 {
        pxfm::f_atan2(self.foot_xy_m[0], self.foot_xy_m[1])
    }
    #[inline]
    fn beta(&self) -> f64 {
        let beta = pxfm::f_atan2(self.sb, self.cb);
        if beta <= -PI {
            beta + 2.0 * PI
        } else {
            beta
        }
    }
    #[inline]
    fn gamma(&self) -> f64 {
        PI - pxfm::f_acos(self.cos_psi1)
    }
}

/// One joint's range made ready for [`LimitFilter`]: the sine and cosine of its ends, when it
/// is narrower than a half turn inside [−π, π].
#[derive(Debug, Clone, Copy, PartialEq)]
enum RangeTest {
    /// No bound at all: every angle is inside.
    All,
    /// The ends and their sines and cosines (lo, then hi).
    Arc { lo: (f64, f64), hi: (f64, f64) },
    /// No quick test: the angle is computed and compared.
    Exact,
}

/// Joint limits tested on the sines and cosines an inverse kinematics has, without its angles:
/// an angle φ = atan2(s, c) is inside (lo, hi) when s cos lo − c sin lo and c sin hi − s cos hi
/// (r sin(φ − lo) and r sin(hi − φ)) both exceed `ARC_MARGIN` (|s| + |c|), for a range narrower
/// than a half turn; that leaves φ more than about 1e-9 rad inside, far more than the rounding
/// of the sums or of atan2 and acos. Otherwise (near an end, or a range without the quick
/// test) the angle is computed and compared with the range as [`JointLimits::violation`] does:
/// the same verdict on every pose, the angles taken only near a limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitFilter {
    limits: JointLimits,
    tests: [RangeTest; 3],
}

/// The least r sin(angle to an end) / (|s| + |c|) of the quick test (see [`LimitFilter`]).
const ARC_MARGIN: f64 = 1e-9;

impl LimitFilter {
    /// The filter of `limits`.
    pub fn new(limits: &JointLimits) -> LimitFilter {
        let test = |r: JointRange| {
            let (lo, hi) = (r.min_rad, r.max_rad);
            if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
                RangeTest::All
            } else if lo >= -PI && hi <= PI && lo <= hi && hi - lo < PI - 1e-6 {
                RangeTest::Arc {
                    lo: lo.sin_cos(),
                    hi: hi.sin_cos(),
                }
            } else {
                RangeTest::Exact
            }
        };
        LimitFilter {
            limits: *limits,
            tests: [test(limits.alpha), test(limits.beta), test(limits.gamma)],
        }
    }

    /// The first joint of `q` outside its range, as [`JointLimits::violation`] of `q.rad()`.
    #[inline]
    pub fn violation(&self, q: &JointAngles) -> Option<IkFailure> {
        if self.surely_inside(q) {
            return None;
        }
        self.limits.violation(&q.rad())
    }

    /// Whether the quick test finds every joint of `q` inside its range.
    #[inline]
    fn surely_inside(&self, q: &JointAngles) -> bool {
        let inside = |k: usize, (s, c): (f64, f64)| match self.tests[k] {
            RangeTest::All => true,
            RangeTest::Arc { lo, hi } => {
                let m = ARC_MARGIN * (s.abs() + c.abs());
                s * lo.1 - c * lo.0 > m && c * hi.0 - s * hi.1 > m
            }
            RangeTest::Exact => false,
        };
        let sg = ((1.0 - q.cos_psi1) * (1.0 + q.cos_psi1)).sqrt();
        inside(0, (q.foot_xy_m[0], q.foot_xy_m[1]))
            && inside(1, (q.sb, q.cb))
            && inside(2, (sg, -q.cos_psi1))
    }
}

/// The sines and cosines of a leg pose q = (α, β, γ) that the Jacobian and the singularity
/// distance read (`robot::jacobian`): from q ([`LegTrig::of`]), or from the geometry the
/// inverse kinematics solved ([`ik_leg_trig`]), which has them without a sine or a cosine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegTrig {
    /// sin α, cos α.
    pub sa: f64,
    pub ca: f64,
    /// sin β, cos β.
    pub sb: f64,
    pub cb: f64,
    /// sin(γ − β), cos(γ − β).
    pub sgb: f64,
    pub cgb: f64,
    /// sin γ.
    pub sg: f64,
}

impl LegTrig {
    /// The sines and cosines of q.
    #[inline]
    pub fn of(q: &Vector3<f64>) -> LegTrig {
        let (sa, ca) = q[0].sin_cos();
        let (sb, cb) = q[1].sin_cos();
        let (sgb, cgb) = (q[2] - q[1]).sin_cos();
        LegTrig {
            sa,
            ca,
            sb,
            cb,
            sgb,
            cgb,
            sg: q[2].sin(),
        }
    }
}

/// The horizontal reach c = l₃ cos(γ − β) + l₂ cos β + l₁ of Eq. 2 (m).
#[inline]
pub fn radial_reach_m(dims: &LegDims, q: &Vector3<f64>) -> f64 {
    radial_reach_from(dims, (q[2] - q[1]).cos(), q[1].cos())
}

/// [`radial_reach_m`] from cos(γ − β) and cos β.
#[inline]
pub fn radial_reach_from(dims: &LegDims, cos_gb: f64, cos_b: f64) -> f64 {
    dims.l3_m * cos_gb + dims.l2_m * cos_b + dims.l1_m
}

/// Forward kinematics, Eq. 2: the foot tip in the leg frame (m) from q = (α, β, γ) (rad).
#[inline]
pub fn fk_leg(dims: &LegDims, q: &Vector3<f64>) -> Vector3<f64> {
    let (sa, ca) = q[0].sin_cos();
    let (sb, cb) = q[1].sin_cos();
    let (sgb, cgb) = (q[2] - q[1]).sin_cos();
    let c = dims.l3_m * cgb + dims.l2_m * cb + dims.l1_m;
    Vector3::new(c * sa, c * ca, dims.l2_m * sb - dims.l3_m * sgb)
}

/// Inverse kinematics, Eq. 3–10, in the leg frame: q = (α, β, γ) (rad) with the knee up, such that
/// `fk_leg(dims, &q) == foot_leg_m`. Fails with the reason when the target is out of reach, on the
/// hip axis, not finite, or past a joint limit; never returns NaN.
#[inline]
pub fn ik_leg(
    dims: &LegDims,
    limits: &JointLimits,
    foot_leg_m: &Vector3<f64>,
) -> Result<Vector3<f64>, IkError> {
    ik_leg_trig(dims, limits, foot_leg_m).map(|(q, _)| q)
}

/// [`ik_leg`], with the sines and cosines of the solution from the triangle it solved (its
/// sides and the cosines of the law of cosines, Eq. 7): sin α = x/r, cos α = y/r,
/// cos γ = −cos ψ₁, sin γ = sin ψ₁, β = ψ₂ − ρ by the angle-difference formulas (and β itself
/// as the atan2 of its sine and cosine). Each agrees with `LegTrig::of(&q)` to a few units in
/// the last place (the test below), and costs no sine or cosine.
#[inline]
pub fn ik_leg_trig(
    dims: &LegDims,
    limits: &JointLimits,
    foot_leg_m: &Vector3<f64>,
) -> Result<(Vector3<f64>, LegTrig), IkError> {
    let (angles, trig) = ik_leg_solve(dims, foot_leg_m)?;
    let q = angles.rad();
    match limits.violation(&q) {
        Some(reason) => Err(ik_error(foot_leg_m, reason)),
        None => Ok((q, trig)),
    }
}

/// [`ik_leg_trig`] with the limits of `filter`, and the angles as what they are computed from
/// ([`JointAngles`]): a successful solve takes no atan2 and no acos unless a joint is within
/// about 1e-9 rad of a limit.
#[inline]
pub fn ik_leg_filtered(
    dims: &LegDims,
    filter: &LimitFilter,
    foot_leg_m: &Vector3<f64>,
) -> Result<(JointAngles, LegTrig), IkError> {
    let (angles, trig) = ik_leg_solve(dims, foot_leg_m)?;
    match filter.violation(&angles) {
        Some(reason) => Err(ik_error(foot_leg_m, reason)),
        None => Ok((angles, trig)),
    }
}

fn ik_error(foot_leg_m: &Vector3<f64>, reason: IkFailure) -> IkError {
    IkError {
        leg: None,
        target_leg_m: [foot_leg_m[0], foot_leg_m[1], foot_leg_m[2]],
        reason,
    }
}

/// The inverse kinematics without the joint limits: what the angles are computed from, and
/// their sines and cosines (see [`ik_leg_trig`]).
#[inline]
fn ik_leg_solve(
    dims: &LegDims,
    foot_leg_m: &Vector3<f64>,
) -> Result<(JointAngles, LegTrig), IkError> {
    let fail = |reason| ik_error(foot_leg_m, reason);
    if !(foot_leg_m[0].is_finite() && foot_leg_m[1].is_finite() && foot_leg_m[2].is_finite()) {
        return Err(fail(IkFailure::NonFinite));
    }
    let (l2, l3) = (dims.l2_m, dims.l3_m);
    // First loop closure (Eq. 3–4): the hip-to-foot vector gives α = atan2(x, y).
    // sqrt, not hypot (a sixth of the IK's time): a foot the leg can reach is within a metre of
    // the hip, and one whose squares overflow is out of reach either way.
    let r = (foot_leg_m[0] * foot_leg_m[0] + foot_leg_m[1] * foot_leg_m[1]).sqrt();
    if r < 1e-12 {
        return Err(fail(IkFailure::OnHipAxis));
    }
    // Second and third closures (Eq. 5–6): knee-to-foot vector in the leg's vertical plane,
    // u along the leg (horizontal), w vertical; the coxa is horizontal so h' = -w and φ = 0.
    let u = r - dims.l1_m;
    let w = foot_leg_m[2];
    let lp = (u * u + w * w).sqrt();
    let (min_m, max_m) = ((l2 - l3).abs(), l2 + l3);
    let tol = 1e-12 * max_m;
    if lp > max_m + tol || lp < min_m - tol || lp < 1e-12 {
        return Err(fail(IkFailure::OutOfReach {
            distance_m: lp,
            min_m,
            max_m,
        }));
    }
    // Fourth closure (Eq. 7a, 7b), clamped against rounding at the reach boundary.
    let cos_psi1 = ((l2 * l2 + l3 * l3 - lp * lp) / (2.0 * l2 * l3)).clamp(-1.0, 1.0);
    let cos_psi2 = ((l2 * l2 + lp * lp - l3 * l3) / (2.0 * l2 * lp)).clamp(-1.0, 1.0);
    // ψ₁, ψ₂ ∈ [0, π]: their sines are not negative.
    let sin_of = |c: f64| ((1.0 - c) * (1.0 + c)).sqrt();
    let (sg, cg) = (sin_of(cos_psi1), -cos_psi1);
    let (sp2, cp2) = (sin_of(cos_psi2), cos_psi2);
    // Eq. 10: ρ is the depression of the knee-to-foot line below the horizontal, by its sine
    // and cosine.
    let (sr, cr) = (-w / lp, u / lp);
    // Eq. 8 with φ = 0: β = ψ₂ − ρ, by the angle-difference formulas, and β itself from them
    // (one atan2 where ψ₂ and ρ took an acos and an atan2), in (−π, π] (near ±π when the foot is
    // inside the coxa). γ = π − ψ₁ (Eq. 9).
    let (sb, cb) = (sp2 * cr - cp2 * sr, cp2 * cr + sp2 * sr);
    let angles = JointAngles {
        foot_xy_m: [foot_leg_m[0], foot_leg_m[1]],
        sb,
        cb,
        cos_psi1,
    };
    let trig = LegTrig {
        sa: foot_leg_m[0] / r,
        ca: foot_leg_m[1] / r,
        sb,
        cb,
        sgb: sg * cb - cg * sb,
        cgb: cg * cb + sg * sb,
        sg,
    };
    Ok((angles, trig))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn home_pose_of_table_1_round_trips() {
        let foot = Vector3::new(0.0, 0.05, -0.07);
        let q = ik_leg(&LegDims::TABLE_1, &JointLimits::default(), &foot).unwrap();
        assert!((fk_leg(&LegDims::TABLE_1, &q) - foot).norm() < 1e-12);
        assert!(q[0].abs() < 1e-15);
    }

    #[test]
    fn out_of_reach_names_the_distance() {
        let foot = Vector3::new(0.0, 0.2, -0.07);
        let e = ik_leg(&LegDims::TABLE_1, &JointLimits::NONE, &foot).unwrap_err();
        assert!(
            matches!(e.reason, IkFailure::OutOfReach { max_m, .. } if (max_m - 0.15).abs() < 1e-15)
        );
        assert!(e.to_string().contains("out of reach"), "{e}");
    }

    #[test]
    fn coxa_offset_is_honoured() {
        let dims = LegDims {
            l1_m: 0.02,
            l2_m: 0.05,
            l3_m: 0.1,
        };
        let foot = Vector3::new(0.03, 0.06, -0.06);
        let q = ik_leg(&dims, &JointLimits::NONE, &foot).unwrap();
        assert!((fk_leg(&dims, &q) - foot).norm() < 1e-12);
    }

    /// The sines and cosines the IK derives agree with those of its angles to 1e-14 (they are
    /// of order 1), over the reachable workspace of two legs, the wrapped β included.
    #[test]
    fn the_ik_trig_is_that_of_its_angles() {
        let legs = [
            LegDims::TABLE_1,
            LegDims {
                l1_m: 0.02,
                l2_m: 0.05,
                l3_m: 0.06,
            },
        ];
        let mut checked = 0;
        for dims in legs {
            for i in -10..=10 {
                for j in -10..=10 {
                    for k in -10..=10 {
                        let s = 0.012 * (dims.l1_m + dims.l2_m + dims.l3_m);
                        let foot = Vector3::new(i as f64 * s, j as f64 * s, k as f64 * s);
                        let Ok((q, t)) = ik_leg_trig(&dims, &JointLimits::NONE, &foot) else {
                            continue;
                        };
                        let want = LegTrig::of(&q);
                        let pairs = [
                            (t.sa, want.sa),
                            (t.ca, want.ca),
                            (t.sb, want.sb),
                            (t.cb, want.cb),
                            (t.sgb, want.sgb),
                            (t.cgb, want.cgb),
                            (t.sg, want.sg),
                        ];
                        for (k, (a, b)) in pairs.into_iter().enumerate() {
                            assert!(
                                (a - b).abs() < 1e-14,
                                "{foot:?} {q:?}: #{k} {a} against {b}"
                            );
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 1000, "{checked} poses");
    }

    /// The filtered limits give the verdict of the angles' on poses everywhere in reach and
    /// on poses within 1e-7 rad of every limit (where the quick test must defer to the angles),
    /// and the quick test passes poses well inside.
    #[test]
    fn the_limit_filter_agrees_with_the_angles() {
        let dims = LegDims::TABLE_1;
        let limits = JointLimits::default();
        let filter = LimitFilter::new(&limits);
        let mut poses = Vec::new();
        for i in -12..=12 {
            for j in -12..=12 {
                for k in -12..=12 {
                    let s = 0.0125;
                    poses.push(Vector3::new(i as f64 * s, j as f64 * s, k as f64 * s));
                }
            }
        }
        let ranges = [limits.alpha, limits.beta, limits.gamma];
        let middle = Vector3::new(0.0, 0.3, 1.6);
        for (joint, r) in ranges.iter().enumerate() {
            for end in [r.min_rad, r.max_rad] {
                for d in -20..=20 {
                    let mut q = middle;
                    q[joint] = end + d as f64 * 5e-9;
                    poses.push(fk_leg(&dims, &q));
                }
            }
        }
        let (mut solved, mut quick, mut refused) = (0, 0, 0);
        for foot in &poses {
            let Ok((angles, _)) = ik_leg_solve(&dims, foot) else {
                continue;
            };
            solved += 1;
            let want = limits.violation(&angles.rad());
            assert_eq!(filter.violation(&angles), want, "{foot:?}");
            if filter.surely_inside(&angles) {
                assert!(want.is_none());
                quick += 1;
            }
            refused += usize::from(want.is_some());
            assert_eq!(
                ik_leg_filtered(&dims, &filter, foot).map(|(a, _)| a.rad()),
                ik_leg(&dims, &limits, foot)
            );
        }
        assert!(solved > 1000 && refused > 100, "{solved} {refused}");
        assert!(quick > solved / 4, "{quick} of {solved}");
        // The home pose passes quickly; no bound at all passes every pose.
        let (home, _) = ik_leg_solve(&dims, &Vector3::new(0.0, 0.05, -0.07)).unwrap();
        assert!(filter.surely_inside(&home));
        assert!(LimitFilter::new(&JointLimits::NONE).surely_inside(&home));
        assert_eq!(JointAngles::ZERO.rad(), Vector3::zeros());
    }

    #[test]
    fn joint_angles_are_correctly_rounded() {
        // Arguments where glibc 2.36's atan2 or acos is a unit in the last place off; each
        // expected value is the exact one rounded to the nearest double (mpmath at 200 bits).
        let b = f64::from_bits;
        for (y, x, want) in [
            (0xbfa9eec18c8ba5a1, 0x3fc920d1e99e74d5, 0xbfd028e8d1ed89da),
            (0x3f9e519c8760ecbd, 0x3fc16bec3b473bb2, 0x3fcb6aebeb99bedb),
            (0xbfb105acd4486714, 0x3fc7d82172f725bf, 0xbfd5f139d041eed1),
        ] {
            let q = JointAngles {
                foot_xy_m: [b(y), b(x)],
                sb: b(y),
                cb: b(x),
                cos_psi1: -1.0,
            }
            .rad();
            assert_eq!(
                (q.x.to_bits(), q.y.to_bits()),
                (want, want),
                "atan2({y:#x}, {x:#x})"
            );
        }
        for (c, acos) in [
            (0xbfb8cc463ea8fc20_u64, 0x3ffaaf5f3d65442f_u64),
            (0x3fc399440d3c9fd0, 0x3ff6ac58c649a383),
            (0x3fe49f0bc78e7202, 0x3febdb73bcc9b853),
        ] {
            let q = JointAngles {
                cos_psi1: b(c),
                ..JointAngles::ZERO
            }
            .rad();
            assert_eq!(q.z.to_bits(), (PI - b(acos)).to_bits(), "acos({c:#x})");
        }
    }

    #[test]
    fn beta_is_wrapped_when_the_foot_is_inside_the_coxa() {
        // r < l₁: the knee-to-foot line points back towards the hip, ρ ≈ −π.
        let dims = LegDims {
            l1_m: 0.02,
            l2_m: 0.05,
            l3_m: 0.06,
        };
        let foot = Vector3::new(0.0, 0.005, 0.001);
        let q = ik_leg(&dims, &JointLimits::NONE, &foot).unwrap();
        assert!(q[1] > -PI && q[1] <= PI, "{q:?}");
        assert!((fk_leg(&dims, &q) - foot).norm() < 1e-12);
    }
}
