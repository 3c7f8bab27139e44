//! The hexapod kinematic backend (the paper's sections 2 and 4): geometry, leg kinematics and
//! Jacobian, gaits, foot trajectories, the unicycle and reference point, static stability, and a pure
//! stepper. **Invariant:** no I/O here (no printing, no files); errors are values naming the leg, the
//! target and the reason; no NaN leaves a successful call. SI units throughout (m, rad, s).
//!
//! Frames (see `geometry` for the layout): global Σ_G (z up, ground at z = 0, θ from +Y
//! counter-clockwise), body Σ_B (origin at the CoG, y forward, x right), leg Σ_L (origin at a hip).
//!
//! The executor's loop: `unicycle_from_reference` (Eq. 27, corrected) then `Robot::limit`, then
//! `Robot::step`.

pub mod gait;
pub mod geometry;
pub mod jacobian;
pub mod kinematics;
pub mod stability;
pub mod stepper;
pub mod trajectory;
pub mod unicycle;

pub use gait::{Gait, GaitError, GaitPreset, LegPhase};
pub use geometry::{Geometry, GeometryError, LegModel, LegOverride, LEGS};
pub use kinematics::{IkError, IkFailure, Joint, JointAngles, JointLimits, JointRange, LegDims};
pub use stepper::{LimitFlags, Limited, RobotState};
pub use unicycle::Pose;

use serde::{Deserialize, Serialize};

/// What a robot is built from: geometry, gait, timing, swing and reference point, limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// The geometry (Table 1 by default).
    pub geometry: Geometry,
    /// Duty factor η, 1/2 ≤ η ≤ 5/6 (default 1/2, tripod).
    pub duty_factor: f64,
    /// Cycle time T (s), default 1.0 (as in Fig. 17).
    pub cycle_time_s: f64,
    /// Swing height of a foot above the ground at mid-transfer (m). The paper gives none; the
    /// default 0.02 m is 2/7 of the hip height h, enough to clear small ground bumps while keeping
    /// the raised foot well inside the workspace.
    pub step_height_m: f64,
    /// Offset L of the reference point ahead of the CoG (m), non-zero; negative puts it behind.
    /// Default 0.1 (Table 2).
    pub reference_offset_m: f64,
    /// Joint limits, the same for every leg.
    pub joint_limits: JointLimits,
    /// Joint rate above which a leg is flagged (rad/s); default 10 (a hobby servo's 0.1 s / 60°).
    pub max_joint_rate_radps: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        RobotConfig {
            geometry: Geometry::TABLE_1,
            duty_factor: 0.5,
            cycle_time_s: 1.0,
            step_height_m: 0.02,
            reference_offset_m: 0.1,
            joint_limits: JointLimits::default(),
            max_joint_rate_radps: 10.0,
        }
    }
}

/// Everything that can go wrong building or stepping a robot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotError {
    /// The geometry is invalid.
    #[error("invalid geometry: {0}")]
    Geometry(#[from] GeometryError),
    /// The duty factor is outside the stable range.
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// A scalar parameter is out of its range.
    #[error("invalid robot parameter {what} = {value}: must be {rule}")]
    BadParameter {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// A foot target cannot be reached (names the leg, the target and the reason).
    #[error("at t = {time_s:.6} s: {source}")]
    Ik {
        /// The time of the step (s).
        time_s: f64,
        /// The failure, with the leg and the target in the leg frame.
        source: IkError,
    },
    /// A leg reached a singularity (Eq. 13), where its joint rates are undefined.
    #[error("at t = {time_s:.6} s: leg {leg} is singular (Eq. 13) at joints ({:.6}, {:.6}, {:.6}) rad", joints_rad[0], joints_rad[1], joints_rad[2])]
    Singular {
        /// The time of the step (s).
        time_s: f64,
        /// The leg, 1–6.
        leg: usize,
        /// Its joint angles (rad).
        joints_rad: [f64; 3],
    },
    /// An input of the step is NaN or infinite.
    #[error("{what} is not finite: {value}")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The time step is not positive or longer than the stepper handles.
    #[error("time step {dt_s} s must be > 0 and at most {max_s} s (half the shorter gait phase)")]
    BadStep {
        /// The step asked for (s).
        dt_s: f64,
        /// The largest step allowed (s).
        max_s: f64,
    },
}

/// A built robot: resolved legs, gait, timing and the speed bounds they imply. Immutable; states
/// are separate values (`RobotState`) advanced by the pure `step`.
#[derive(Debug, Clone)]
pub struct Robot {
    config: RobotConfig,
    legs: [LegModel; LEGS],
    gait: Gait,
    /// The joint limits, made ready for the stepper's solves.
    limit_filter: kinematics::LimitFilter,
    body_height_m: f64,
    workspace_radius_m: f64,
    stride_max_m: f64,
    /// max over legs of |r_home| (horizontal distance CoG–home foothold), m.
    home_radius_max_m: f64,
}

impl Robot {
    /// Validates `config` and builds the robot. Computes the workspace radius (the largest horizontal
    /// circle around every home foothold, at ground height and at step height, that every leg can
    /// reach within its limits, sampled at 32 directions) and from it the stride bound.
    pub fn new(config: RobotConfig) -> Result<Robot, RobotError> {
        let gait = Gait::new(config.duty_factor)?;
        let check = |what, value: f64, ok: bool, rule| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(RobotError::BadParameter { what, value, rule })
            }
        };
        check(
            "cycle_time_s",
            config.cycle_time_s,
            config.cycle_time_s > 0.0,
            "> 0",
        )?;
        check(
            "step_height_m",
            config.step_height_m,
            config.step_height_m >= 0.0,
            ">= 0",
        )?;
        check(
            "reference_offset_m",
            config.reference_offset_m,
            config.reference_offset_m != 0.0,
            "non-zero",
        )?;
        check(
            "max_joint_rate_radps",
            config.max_joint_rate_radps,
            config.max_joint_rate_radps > 0.0,
            "> 0",
        )?;
        let legs = config.geometry.validate_with(&config.joint_limits)?;
        let mut workspace_radius_m = f64::INFINITY;
        // The radius depends on a leg's lengths and home foothold in its own frame only: legs
        // alike (all six, without per-leg overrides) share one search.
        let mut searched: Vec<(kinematics::LegDims, nalgebra::Vector3<f64>)> = Vec::new();
        for (i, leg) in legs.iter().enumerate() {
            let raised = leg.home_leg + nalgebra::Vector3::new(0.0, 0.0, config.step_height_m);
            kinematics::ik_leg(&leg.dims, &config.joint_limits, &raised).map_err(|e| {
                RobotError::Ik {
                    time_s: 0.0,
                    source: IkError {
                        leg: Some(i + 1),
                        ..e
                    },
                }
            })?;
            if searched.contains(&(leg.dims, leg.home_leg)) {
                continue;
            }
            searched.push((leg.dims, leg.home_leg));
            workspace_radius_m = workspace_radius_m.min(stepper::workspace_radius(
                leg,
                &config.joint_limits,
                config.step_height_m,
            ));
        }
        let home_radius_max_m = legs
            .iter()
            .map(|l| l.home_body.x.hypot(l.home_body.y))
            .fold(0.0, f64::max);
        Ok(Robot {
            body_height_m: config.geometry.h_m,
            stride_max_m: workspace_radius_m * 2.0 / 3.0,
            workspace_radius_m,
            home_radius_max_m,
            gait,
            limit_filter: kinematics::LimitFilter::new(&config.joint_limits),
            legs,
            config,
        })
    }

    /// The robot of Table 1 with the tripod gait and the defaults of `RobotConfig`.
    pub fn table_1() -> Robot {
        Robot::new(RobotConfig::default()).expect("Table 1 is a valid robot")
    }

    /// The configuration it was built from.
    pub fn config(&self) -> &RobotConfig {
        &self.config
    }
    /// The gait.
    pub fn gait(&self) -> &Gait {
        &self.gait
    }
    /// Leg `i` (0–5).
    pub fn leg(&self, i: usize) -> &LegModel {
        &self.legs[i]
    }
    /// All six legs.
    pub fn legs(&self) -> &[LegModel; LEGS] {
        &self.legs
    }
    /// Height of the body frame's origin (the CoG) above the ground (m).
    pub fn body_height_m(&self) -> f64 {
        self.body_height_m
    }
    /// Cycle time T (s).
    pub fn cycle_time_s(&self) -> f64 {
        self.config.cycle_time_s
    }
    /// Support duration η T (s).
    pub fn support_time_s(&self) -> f64 {
        self.gait.duty() * self.config.cycle_time_s
    }
    /// Transfer duration (1 − η) T (s).
    pub fn transfer_time_s(&self) -> f64 {
        (1.0 - self.gait.duty()) * self.config.cycle_time_s
    }
    /// The reference offset L (m).
    pub fn reference_offset_m(&self) -> f64 {
        self.config.reference_offset_m
    }
    /// Radius of the horizontal disc around every home foothold that all feet can reach (m).
    pub fn workspace_radius_m(&self) -> f64 {
        self.workspace_radius_m
    }
    /// The longest foot travel relative to the body over one stance (m): 2/3 of the workspace
    /// radius, so that a stance centred on home (±1/3) stays in the workspace even if the command
    /// reverses at touch-down (1/3 + 2/3).
    pub fn stride_max_m(&self) -> f64 {
        self.stride_max_m
    }
    /// The largest straight-line speed the limiter lets through (m/s): stride / (η T).
    pub fn max_speed_mps(&self) -> f64 {
        self.stride_max_m / self.support_time_s()
    }
    /// The largest turning rate on the spot the limiter lets through (rad/s).
    pub fn max_omega_radps(&self) -> f64 {
        self.max_speed_mps() / self.home_radius_max_m
    }
    /// The longest time step `step` accepts (s): half the shorter of the two gait phases.
    pub fn max_dt_s(&self) -> f64 {
        0.5 * self.support_time_s().min(self.transfer_time_s())
    }
    /// The reference point of `state` (Eq. 24), global frame (m).
    pub fn reference_point(&self, state: &RobotState) -> nalgebra::Vector2<f64> {
        unicycle::reference_point_turned(
            &state.pose,
            self.config.reference_offset_m,
            state.heading_sin_cos,
        )
    }
    /// Eq. 27 (corrected) then `limit`: the command that moves the reference point with
    /// `dref_mps` (global, m/s) at heading `theta_rad`, as far as the gait allows.
    pub fn command_from_reference(
        &self,
        theta_rad: f64,
        dref_mps: nalgebra::Vector2<f64>,
    ) -> Limited {
        let (v, omega) =
            unicycle::unicycle_from_reference(theta_rad, self.config.reference_offset_m, dref_mps);
        self.limit(v, omega)
    }
}
