//! The robot state and the pure stepper (issue item 7), the command limiter, and the workspace
//! bound behind it.
//!
//! Each step: the CoG moves exactly on its arc (Eq. 20); a stance foot stays where it touched down in
//! the global frame (Eq. 20–22: in the body frame it moves by the inverse body motion); a foot in
//! transfer follows the quartic of Eq. 23 in the global frame from its lift-off point to its
//! touch-down point, at rest at both ends (the ground's velocity). The touch-down point is where the
//! home foothold will be at the middle of the coming stance if the body keeps the current (v, ω), so
//! every stance is centred on home; it is re-planned every step from the current command (constant
//! for a constant command). Joint angles come from the leg IK, rates from J⁻¹ Ẋ (Eq. 11).
//! No allocation: fixed-size nalgebra types only.

use super::geometry::{LegModel, LEGS};
use super::jacobian::{joint_rates_away_from, singularity_distance, singularity_distance_of};
use super::kinematics::{ik_leg, ik_leg_filtered, IkError, JointAngles, JointLimits};
use super::stability::stability_margin;
use super::trajectory::swing;
use super::unicycle::{advance, Pose};
use super::{LegPhase, Robot, RobotError};
use nalgebra::{Vector2, Vector3};

/// Which limits a step ran into. None of them stops the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LimitFlags {
    /// The command (v, ω) was scaled down by `Robot::limit`.
    pub command: bool,
    /// Per leg: a joint rate exceeded `max_joint_rate_radps`.
    pub joint_rate: [bool; LEGS],
    /// The CoG's projection is outside the support polygon (margin ≤ 0).
    pub unstable: bool,
}

/// The state of the robot at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// Time (s).
    pub time_s: f64,
    /// Pose of the CoG, global frame (m, rad).
    pub pose: Pose,
    /// The command applied over the last step (after limiting): v (m/s).
    pub v_mps: f64,
    /// ... and ω (rad/s).
    pub omega_radps: f64,
    /// The six foot tips, global frame (m).
    pub feet_global: [Vector3<f64>; LEGS],
    /// The six foot velocities, global frame (m/s).
    pub feet_vel_global: [Vector3<f64>; LEGS],
    /// Whether each foot is in support (on the ground).
    pub contacts: [bool; LEGS],
    /// For a foot in transfer, where it lifted off, global frame (m).
    pub liftoff_global: [Vector3<f64>; LEGS],
    /// What the joint angles (α, β, γ) of each leg are computed from: [`RobotState::joints_rad`].
    pub joint_angles: [JointAngles; LEGS],
    /// Joint rates of each leg (rad/s), Eq. 11.
    pub joint_rates_radps: [Vector3<f64>; LEGS],
    /// Normalised distance of each leg to its singularities (Eq. 13), in [0, 1].
    pub singularity: [f64; LEGS],
    /// Static stability margin (m): positive inside the support polygon.
    pub stability_margin_m: f64,
    /// Limits hit in the last step.
    pub limits: LimitFlags,
    /// θ's sine and cosine, `pose.theta_rad.sin_cos()`: the step computes them once, and what
    /// reads the heading of the state (the reference point, Eq. 27, the body frame) takes them.
    pub heading_sin_cos: (f64, f64),
}

impl RobotState {
    /// The joint angles (α, β, γ) of each leg (rad).
    pub fn joints_rad(&self) -> [Vector3<f64>; LEGS] {
        self.joint_angles.map(|q| q.rad())
    }

    /// The foot tips in the body frame (m).
    pub fn feet_body(&self, body_height_m: f64) -> [Vector3<f64>; LEGS] {
        self.feet_global.map(|p| {
            self.pose
                .to_body_turned(&p, body_height_m, self.heading_sin_cos)
        })
    }
}

/// A command after limiting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limited {
    /// Longitudinal velocity of the CoG (m/s).
    pub v_mps: f64,
    /// Angular velocity (rad/s).
    pub omega_radps: f64,
    /// Whether it was scaled down (or replaced by zero, when not finite).
    pub limited: bool,
}

/// The largest r such that the circles of radius r around the leg's home foothold, at ground height
/// and raised by the step height, are reachable within `limits` and away from singularities
/// (sampled at 32 directions; bisection to 1e-6 m).
pub(crate) fn workspace_radius(leg: &LegModel, limits: &JointLimits, step_height_m: f64) -> f64 {
    let ok = |r: f64| {
        (0..32).all(|k| {
            let phi = k as f64 * std::f64::consts::TAU / 32.0;
            [0.0, step_height_m].iter().all(|&dz| {
                let p = leg.home_leg + Vector3::new(r * phi.cos(), r * phi.sin(), dz);
                ik_leg(&leg.dims, limits, &p)
                    .map(|q| singularity_distance(&leg.dims, &q).normalised > 1e-3)
                    .unwrap_or(false)
            })
        })
    };
    let (mut lo, mut hi) = (0.0, leg.dims.l1_m + leg.dims.l2_m + leg.dims.l3_m);
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

impl Robot {
    /// Scales (v, ω) down, keeping their ratio (the path's curvature) and so the direction of the
    /// reference velocity, until no foot travels more than `stride_max_m` relative to the body over
    /// one stance. A non-finite command becomes (0, 0), flagged.
    pub fn limit(&self, v_mps: f64, omega_radps: f64) -> Limited {
        if !(v_mps.is_finite() && omega_radps.is_finite()) {
            return Limited {
                v_mps: 0.0,
                omega_radps: 0.0,
                limited: true,
            };
        }
        // Relative to the body, a ground point moves at −(v ŷ + ω ẑ × r): constant speed along a
        // circle about the turning centre, so the stance's arc length is that speed times η T.
        let mut speed = 0.0f64;
        for leg in &self.legs {
            let r = leg.home_body;
            // sqrt, not hypot: the command is finite and of the order of 1, no square overflows.
            let (x, y) = (-omega_radps * r.y, v_mps + omega_radps * r.x);
            speed = speed.max((x * x + y * y).sqrt());
        }
        let travel = speed * self.support_time_s();
        if travel <= self.stride_max_m {
            Limited {
                v_mps,
                omega_radps,
                limited: false,
            }
        } else {
            let k = self.stride_max_m / travel;
            Limited {
                v_mps: v_mps * k,
                omega_radps: omega_radps * k,
                limited: true,
            }
        }
    }

    /// The robot standing at `pose` at t = 0: every foot at its home foothold, except that a leg the
    /// gait has in mid-transfer at t = 0 (only for a duty factor between the presets) is on its swing
    /// from home back to home.
    pub fn initial_state(&self, pose: Pose) -> Result<RobotState, RobotError> {
        for (what, value) in [
            ("pose.x_m", pose.x_m),
            ("pose.y_m", pose.y_m),
            ("pose.theta_rad", pose.theta_rad),
        ] {
            if !value.is_finite() {
                return Err(RobotError::NonFinite { what, value });
            }
        }
        let home = self
            .legs
            .map(|l| pose.to_global(&l.home_body, self.body_height_m));
        let mut contacts = [false; LEGS];
        for (leg, c) in contacts.iter_mut().enumerate() {
            *c = self.gait.phase(leg, 0.0, self.cycle_time_s()).is_support();
        }
        let prev = RobotState {
            time_s: 0.0,
            pose,
            v_mps: 0.0,
            omega_radps: 0.0,
            feet_global: home,
            feet_vel_global: [Vector3::zeros(); LEGS],
            contacts,
            liftoff_global: home,
            joint_angles: [JointAngles::ZERO; LEGS],
            joint_rates_radps: [Vector3::zeros(); LEGS],
            singularity: [0.0; LEGS],
            stability_margin_m: 0.0,
            limits: LimitFlags::default(),
            heading_sin_cos: pose.theta_rad.sin_cos(),
        };
        let mut next = prev;
        self.settle(&prev, (0.0, pose), (0.0, 0.0, false), &mut next)?;
        Ok(next)
    }

    /// One step of `dt_s` (s) with the command (v, ω) held constant (m/s, rad/s): a pure function of
    /// its inputs. The command is passed through `limit` (flagged in `limits.command`). Fails on a
    /// non-finite input, a step outside (0, `max_dt_s`], or a foot target out of reach, past a joint
    /// limit or singular (naming the leg, the target and the reason).
    pub fn step(
        &self,
        state: &RobotState,
        dt_s: f64,
        v_mps: f64,
        omega_radps: f64,
    ) -> Result<RobotState, RobotError> {
        for (what, value) in [("v", v_mps), ("omega", omega_radps), ("dt", dt_s)] {
            if !value.is_finite() {
                return Err(RobotError::NonFinite { what, value });
            }
        }
        self.step_limited(state, dt_s, self.limit(v_mps, omega_radps))
    }

    /// One step of `dt_s` (s) under a command already limited ([`Robot::limit`],
    /// `command_from_reference`), as `step` takes after limiting: the limiter runs once per step.
    pub fn step_limited(
        &self,
        state: &RobotState,
        dt_s: f64,
        cmd: Limited,
    ) -> Result<RobotState, RobotError> {
        let mut next = *state;
        self.step_limited_into(state, dt_s, cmd, &mut next)?;
        Ok(next)
    }

    /// [`Robot::step_limited`] into `next`, every field of which it writes (a state of about a
    /// kilobyte, not copied). On an error `next` holds a part of the step: not a state to use.
    pub fn step_limited_into(
        &self,
        state: &RobotState,
        dt_s: f64,
        cmd: Limited,
        next: &mut RobotState,
    ) -> Result<(), RobotError> {
        let max_s = self.max_dt_s();
        if !(dt_s > 0.0 && dt_s <= max_s) {
            return Err(RobotError::BadStep { dt_s, max_s });
        }
        let time_s = state.time_s + dt_s;
        let pose = advance(&state.pose, cmd.v_mps, cmd.omega_radps, dt_s);
        self.settle(
            state,
            (time_s, pose),
            (cmd.v_mps, cmd.omega_radps, cmd.limited),
            next,
        )
    }

    /// Into `next`, the state at `time_s` with the body at `pose` moving with (v, ω) (the
    /// command `limited` or not), from the previous state.
    fn settle(
        &self,
        prev: &RobotState,
        (time_s, pose): (f64, Pose),
        (v_mps, omega_radps, limited): (f64, f64, bool),
        next: &mut RobotState,
    ) -> Result<(), RobotError> {
        let cycle_s = self.cycle_time_s();
        let (support_s, transfer_s) = (self.support_time_s(), self.transfer_time_s());
        let h = self.body_height_m;
        let (sin_t, cos_t) = pose.theta_rad.sin_cos();
        let body_vel_global = Vector3::new(-v_mps * sin_t, v_mps * cos_t, 0.0);
        next.time_s = time_s;
        next.pose = pose;
        next.v_mps = v_mps;
        next.omega_radps = omega_radps;
        next.heading_sin_cos = (sin_t, cos_t);
        next.limits = LimitFlags {
            command: limited,
            ..LimitFlags::default()
        };
        let mut stance = [Vector2::zeros(); LEGS];
        let mut n_stance = 0;
        // The body's pose `ahead_s` later and its heading's sine and cosine, for the last time
        // asked: the legs of one group of the gait are in the same phase and ask for the same
        // time (the arc costs a sine and a sine-cosine pair, the turn another pair).
        let mut ahead: Option<(f64, Pose, (f64, f64))> = None;
        for (i, leg) in self.legs.iter().enumerate() {
            // Where the home foothold will be at the middle of the coming (or just begun) stance.
            let mut touchdown = |ahead_s: f64| {
                let (mid, turn) = match ahead {
                    Some((t, mid, turn)) if t.to_bits() == ahead_s.to_bits() => (mid, turn),
                    _ => {
                        let mid = advance(&pose, v_mps, omega_radps, ahead_s);
                        let turn = mid.theta_rad.sin_cos();
                        ahead = Some((ahead_s, mid, turn));
                        (mid, turn)
                    }
                };
                mid.to_global_turned(&leg.home_body, h, turn)
            };
            let (foot, vel) = match self.gait.phase(i, time_s, cycle_s) {
                LegPhase::Support { progress } => {
                    let foot = if prev.contacts[i] {
                        prev.feet_global[i]
                    } else {
                        touchdown((0.5 - progress) * support_s)
                    };
                    next.contacts[i] = true;
                    next.liftoff_global[i] = prev.liftoff_global[i];
                    stance[n_stance] = foot.xy();
                    n_stance += 1;
                    (foot, Vector3::zeros())
                }
                LegPhase::Transfer { progress } => {
                    let liftoff = if prev.contacts[i] {
                        prev.feet_global[i]
                    } else {
                        prev.liftoff_global[i]
                    };
                    let target = touchdown((1.0 - progress) * transfer_s + 0.5 * support_s);
                    let q = swing(liftoff, target, self.config.step_height_m, transfer_s);
                    let tau = progress * transfer_s;
                    next.contacts[i] = false;
                    next.liftoff_global[i] = liftoff;
                    (q.position(tau), q.velocity(tau))
                }
            };
            next.feet_global[i] = foot;
            next.feet_vel_global[i] = vel;
            // Into the body frame: p_B = Rᵀ(p − o), ṗ_B = Rᵀ(ṗ − ȯ) − ω ẑ × p_B.
            // θ's sine and cosine of the step, not computed again per leg.
            let foot_body = pose.to_body_turned(&foot, h, (sin_t, cos_t));
            let rel = vel - body_vel_global;
            let vel_body = Vector3::new(
                cos_t * rel.x + sin_t * rel.y + omega_radps * foot_body.y,
                -sin_t * rel.x + cos_t * rel.y - omega_radps * foot_body.x,
                rel.z,
            );
            let foot_leg = leg.to_leg(&foot_body);
            let vel_leg = leg.leg_from_body * vel_body;
            // The pose (its angles taken when read) and its sines and cosines (for the
            // singularity distance and the Jacobian) from one solve.
            let (q, trig) =
                ik_leg_filtered(&leg.dims, &self.limit_filter, &foot_leg).map_err(|e| {
                    RobotError::Ik {
                        time_s,
                        source: IkError {
                            leg: Some(i + 1),
                            ..e
                        },
                    }
                })?;
            let singularity = singularity_distance_of(&leg.dims, &trig).normalised;
            let qd = joint_rates_away_from(&leg.dims, &trig, singularity, &vel_leg).ok_or_else(
                || RobotError::Singular {
                    time_s,
                    leg: i + 1,
                    joints_rad: q.rad().into(),
                },
            )?;
            next.joint_angles[i] = q;
            next.joint_rates_radps[i] = qd;
            next.singularity[i] = singularity;
            next.limits.joint_rate[i] = qd.amax() > self.config.max_joint_rate_radps;
        }
        next.stability_margin_m = stability_margin(pose.position(), &stance[..n_stance]);
        next.limits.unstable = next.stability_margin_m <= 0.0;
        Ok(())
    }
}
