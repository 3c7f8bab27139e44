//! The robot's geometry: the serde-deserialisable description (Table 1 by default, per-leg
//! overrides), its validation, and the resolved per-leg model (hip, leg frame, home foothold).
//!
//! # Frames, layout and numbering
//!
//! - Body frame Σ_B: origin at the CoG, at height `h_m` above the ground; y_B forward (the heading),
//!   x_B to the right, z_B up. At θ = 0 it is parallel to the global frame (the heading is global +Y).
//! - The platform is an `a_m` × `b_m` rectangle: the hips sit on its two long edges, x_B = ±a/2, at
//!   y_B = +b/2 (front), 0 (middle) and −b/2 (rear). With Table 1 (a = 0.06, b = 0.15) the body is
//!   0.15 m long and 0.06 m wide, the usual hexapod shape, and the hips are 0.075 m apart along a side.
//!   (The figure that fixes this is missing from the paper; this reading is a choice.)
//! - Numbering: 1 front-left, 2 front-right, 3 middle-right, 4 middle-left, 5 rear-left,
//!   6 rear-right. Then {1, 3, 5} and {2, 4, 6} are each two legs on one side and one on the other:
//!   stable tripods with the CoG inside.
//! - The side sign σᵢ (+1 right, −1 left) is Eq. 5's (−1)ⁱ: the coxa of leg i points along σᵢ x_B at
//!   α = 0. It equals (−1)ⁱ for the corner legs 1, 2, 5, 6; no numbering can make it (−1)ⁱ for all six
//!   *and* keep {1, 3, 5} a stable tripod (alternating sides put 1, 3, 5 on one side), so the middle
//!   pair is crossed over and the code uses σᵢ, never the literal parity.
//! - Leg frame Σ_L of leg i: origin at its hip, z up, y_L = σᵢ x_B (outward), x_L = −σᵢ y_B
//!   (a proper rotation: forward on the left, backward on the right).
//! - Home foothold: in the leg frame (0, d, −h): a lateral distance d from the platform edge, on the
//!   ground.

use super::kinematics::{ik_leg, IkError, JointLimits, LegDims};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Number of legs.
pub const LEGS: usize = 6;

/// Side sign σᵢ of legs 1–6 (+1 right, −1 left): the paper's (−1)ⁱ, see the module header.
pub const SIDE: [f64; LEGS] = [-1.0, 1.0, 1.0, -1.0, -1.0, 1.0];
/// Row of each hip along the body: +1 front, 0 middle, −1 rear (times b/2).
const ROW: [f64; LEGS] = [1.0, 1.0, 0.0, 0.0, -1.0, -1.0];
/// Leg names, for messages.
pub const LEG_NAMES: [&str; LEGS] = [
    "front-left",
    "front-right",
    "middle-right",
    "middle-left",
    "rear-left",
    "rear-right",
];

/// Per-leg overrides of the symbols the paper indexes by leg (hᵢ, l₁ᵢ, l₂ᵢ, l₃ᵢ) and of d.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegOverride {
    /// Leg number, 1–6.
    pub leg: usize,
    /// Hip height hᵢ above the ground (m).
    pub h_m: Option<f64>,
    /// Coxa length l₁ᵢ (m).
    pub l1_m: Option<f64>,
    /// Femur length l₂ᵢ (m).
    pub l2_m: Option<f64>,
    /// Tibia length l₃ᵢ (m).
    pub l3_m: Option<f64>,
    /// Lateral foot distance dᵢ from the platform at home (m).
    pub d_m: Option<f64>,
}

/// The geometry description (Table 1 by default), as read from a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Geometry {
    /// Platform width a, across the body between the two rows of hips (m).
    pub a_m: f64,
    /// Platform length b, front hips to rear hips (m).
    pub b_m: f64,
    /// Height h of the hips (and CoG) above the ground (m).
    pub h_m: f64,
    /// Coxa length l₁ (m), ≥ 0.
    pub l1_m: f64,
    /// Femur length l₂ (m).
    pub l2_m: f64,
    /// Tibia length l₃ (m).
    pub l3_m: f64,
    /// Lateral distance d of the home foothold from the platform (m).
    pub d_m: f64,
    /// Per-leg overrides.
    pub legs: Vec<LegOverride>,
}

impl Default for Geometry {
    fn default() -> Self {
        Geometry::TABLE_1
    }
}

/// Why a geometry is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A length is NaN, infinite, or not positive where it must be.
    #[error("{what} must be {rule}, got {value_m} m")]
    BadLength {
        /// Which length (with the leg, for a per-leg one).
        what: String,
        /// "> 0" or ">= 0".
        rule: &'static str,
        /// The value given (m).
        value_m: f64,
    },
    /// An override names a leg outside 1–6, or the same leg twice.
    #[error("leg override {leg}: {reason}")]
    BadOverride {
        /// The leg number given.
        leg: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A home foothold cannot be reached.
    #[error("home foothold unreachable: {0}")]
    HomeUnreachable(IkError),
    /// The joint limits are not ordered ranges.
    #[error("joint limits must satisfy min <= max for every joint")]
    BadLimits,
}

/// One leg, resolved: lengths, hip, frames and home foothold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegModel {
    /// Link lengths (m).
    pub dims: LegDims,
    /// Side sign σ (+1 right, −1 left).
    pub side: f64,
    /// The hip in the body frame (m).
    pub hip_body: Vector3<f64>,
    /// Rotation taking body-frame vectors to leg-frame vectors.
    pub leg_from_body: Matrix3<f64>,
    /// Rotation taking leg-frame vectors to body-frame vectors.
    pub body_from_leg: Matrix3<f64>,
    /// The home foothold in the body frame (m).
    pub home_body: Vector3<f64>,
    /// The home foothold in the leg frame (m).
    pub home_leg: Vector3<f64>,
}

impl LegModel {
    /// A body-frame point in this leg's frame (m).
    #[inline]
    pub fn to_leg(&self, p_body: &Vector3<f64>) -> Vector3<f64> {
        self.leg_from_body * (p_body - self.hip_body)
    }
    /// A leg-frame point in the body frame (m).
    #[inline]
    pub fn to_body(&self, p_leg: &Vector3<f64>) -> Vector3<f64> {
        self.body_from_leg * p_leg + self.hip_body
    }
}

impl Geometry {
    /// Table 1: a 0.06, b 0.15, h 0.07, d 0.05 m, and the leg lengths of [`LegDims::TABLE_1`].
    pub const TABLE_1: Geometry = Geometry {
        a_m: 0.06,
        b_m: 0.15,
        h_m: 0.07,
        l1_m: LegDims::TABLE_1.l1_m,
        l2_m: LegDims::TABLE_1.l2_m,
        l3_m: LegDims::TABLE_1.l3_m,
        d_m: 0.05,
        legs: Vec::new(),
    };

    fn override_of(&self, leg: usize) -> Option<&LegOverride> {
        self.legs.iter().find(|o| o.leg == leg + 1)
    }

    /// (h, l₁, l₂, l₃, d) of leg index 0–5 after overrides (m).
    fn lengths(&self, leg: usize) -> [f64; 5] {
        let o = self.override_of(leg);
        let pick = |f: fn(&LegOverride) -> Option<f64>, dflt| o.and_then(f).unwrap_or(dflt);
        [
            pick(|o| o.h_m, self.h_m),
            pick(|o| o.l1_m, self.l1_m),
            pick(|o| o.l2_m, self.l2_m),
            pick(|o| o.l3_m, self.l3_m),
            pick(|o| o.d_m, self.d_m),
        ]
    }

    /// Checks lengths and overrides, and that every home foothold is within reach (no joint
    /// limits; `Robot::new` also checks them).
    pub fn validate(&self) -> Result<(), GeometryError> {
        self.validate_with(&JointLimits::NONE).map(|_| ())
    }

    /// Validates and resolves the six legs, checking the home footholds against `limits`.
    pub fn validate_with(&self, limits: &JointLimits) -> Result<[LegModel; LEGS], GeometryError> {
        if !limits.is_valid() {
            return Err(GeometryError::BadLimits);
        }
        let positive = |what: String, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(GeometryError::BadLength {
                    what,
                    rule: "> 0",
                    value_m: v,
                })
            }
        };
        positive("a".into(), self.a_m)?;
        positive("b".into(), self.b_m)?;
        for (k, o) in self.legs.iter().enumerate() {
            if !(1..=LEGS).contains(&o.leg) {
                return Err(GeometryError::BadOverride {
                    leg: o.leg,
                    reason: "the leg number must be 1 to 6",
                });
            }
            if self.legs[..k].iter().any(|p| p.leg == o.leg) {
                return Err(GeometryError::BadOverride {
                    leg: o.leg,
                    reason: "the leg is overridden twice",
                });
            }
        }
        let mut out = [LegModel {
            dims: LegDims::TABLE_1,
            side: 1.0,
            hip_body: Vector3::zeros(),
            leg_from_body: Matrix3::identity(),
            body_from_leg: Matrix3::identity(),
            home_body: Vector3::zeros(),
            home_leg: Vector3::zeros(),
        }; LEGS];
        for (i, model) in out.iter_mut().enumerate() {
            let [h, l1, l2, l3, d] = self.lengths(i);
            let n = i + 1;
            positive(format!("h of leg {n}"), h)?;
            positive(format!("l2 of leg {n}"), l2)?;
            positive(format!("l3 of leg {n}"), l3)?;
            positive(format!("d of leg {n}"), d)?;
            if !(l1.is_finite() && l1 >= 0.0) {
                return Err(GeometryError::BadLength {
                    what: format!("l1 of leg {n}"),
                    rule: ">= 0",
                    value_m: l1,
                });
            }
            let side = SIDE[i];
            let leg_from_body = Matrix3::new(0.0, -side, 0.0, side, 0.0, 0.0, 0.0, 0.0, 1.0);
            let hip_body =
                Vector3::new(side * self.a_m / 2.0, ROW[i] * self.b_m / 2.0, h - self.h_m);
            let home_leg = Vector3::new(0.0, d, -h);
            let dims = LegDims {
                l1_m: l1,
                l2_m: l2,
                l3_m: l3,
            };
            ik_leg(&dims, limits, &home_leg)
                .map_err(|e| GeometryError::HomeUnreachable(IkError { leg: Some(n), ..e }))?;
            *model = LegModel {
                dims,
                side,
                hip_body,
                leg_from_body,
                body_from_leg: leg_from_body.transpose(),
                home_body: leg_from_body.transpose() * home_leg + hip_body,
                home_leg,
            };
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_1_resolves_with_home_on_the_ground() {
        let legs = Geometry::TABLE_1
            .validate_with(&JointLimits::default())
            .unwrap();
        for (i, leg) in legs.iter().enumerate() {
            // Home is on the ground (z_B = −h), a distance d outside the platform edge.
            assert!((leg.home_body.z + 0.07).abs() < 1e-15);
            assert!((leg.home_body.x - SIDE[i] * 0.08).abs() < 1e-15, "{i}");
            assert!((leg.to_leg(&leg.home_body) - leg.home_leg).norm() < 1e-15);
            // The coxa at α = 0 points along σ x_B (Eq. 5's side rule).
            let coxa_body = leg.body_from_leg * Vector3::new(0.0, 1.0, 0.0);
            assert!((coxa_body - Vector3::new(SIDE[i], 0.0, 0.0)).norm() < 1e-15);
        }
    }

    #[test]
    fn bad_lengths_are_named() {
        let g = Geometry {
            legs: vec![LegOverride {
                leg: 3,
                l3_m: Some(-0.1),
                ..Default::default()
            }],
            ..Geometry::TABLE_1
        };
        assert!(g
            .validate()
            .unwrap_err()
            .to_string()
            .contains("l3 of leg 3"));
        let far = Geometry {
            d_m: 0.2,
            ..Geometry::TABLE_1
        };
        assert!(matches!(
            far.validate(),
            Err(GeometryError::HomeUnreachable(_))
        ));
    }
}
