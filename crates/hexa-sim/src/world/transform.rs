//! Rigid transforms of a world: everything in it turned about the origin by an angle and then
//! shifted, the robot's start pose, its goal, every point obstacle and every wall's ends, so
//! that a run in the moved world is, up to rounding, the same run moved. A study repeats its
//! worlds so (`study`, `[robustness]`) to find the outcomes that hinge on the last bits.
//!
//! A world is obstacle *points* (walls are rows of points laid out from their ends), so a turn by
//! any angle is representable: a generated or imported grid world turned by 37° is the same set
//! of points turned, and the range sensor, which reads points within a radius, sees the same
//! configuration turned. Only the optimal length's occupancy grid (`world::grid`) is
//! axis-aligned; a study gives a moved world its original's optimal length, which a rigid
//! transform keeps.

use super::scenario::{ParamValue, Scenario};

/// A turn about the origin by `turn_rad` (counter-clockwise), then a shift by `shift_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rigid {
    /// m, global frame.
    pub shift_m: [f64; 2],
    /// rad, counter-clockwise.
    pub turn_rad: f64,
}

/// A named rigid transform of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Transform {
    pub name: String,
    pub rigid: Rigid,
}

/// The presets a study names: `small`, a shift of a few tenths of a metre and a turn of 3°;
/// `large`, 16 m along each axis and a turn of 137°. Neither is a multiple of a grid's cell or
/// of 90°: nothing lines up with the world as it was.
pub const PRESETS: [(&str, Rigid); 2] = [
    (
        "small",
        Rigid {
            shift_m: [0.37, -0.23],
            turn_rad: 3.0 * std::f64::consts::PI / 180.0,
        },
    ),
    (
        "large",
        Rigid {
            shift_m: [16.0, 16.0],
            turn_rad: 137.0 * std::f64::consts::PI / 180.0,
        },
    ),
];

/// The preset named `name`.
pub fn preset(name: &str) -> Option<Rigid> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, r)| *r)
}

/// Why a world cannot be moved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransformError {
    /// A `[params]` vec2 could be a position or a direction: a transform would have to guess.
    #[error("its `[params]` set the vec2 `{name}`, which a transform cannot tell a position from a direction of: set it in the automaton, or leave the world out of `robustness`")]
    Vec2Param { name: String },
    #[error("a transform's shift and turn must be finite")]
    NotFinite,
}

/// θ in (−π, π].
fn wrap(theta: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let t = theta - TAU * (theta / TAU).round();
    if t <= -PI {
        t + TAU
    } else if t > PI {
        t - TAU
    } else {
        t
    }
}

impl Rigid {
    /// The identity.
    pub const IDENTITY: Rigid = Rigid {
        shift_m: [0.0, 0.0],
        turn_rad: 0.0,
    };

    /// A point moved, m.
    pub fn point(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.turn_rad.sin_cos();
        [
            c * p[0] - s * p[1] + self.shift_m[0],
            s * p[0] + c * p[1] + self.shift_m[1],
        ]
    }

    /// A heading θ (from the global Y axis, counter-clockwise) turned, in (−π, π].
    pub fn heading(&self, theta_rad: f64) -> f64 {
        wrap(theta_rad + self.turn_rad)
    }

    /// The scenario moved: its start pose, goal, point obstacles and walls' ends (the walls'
    /// spacing, and so their points' count, kept). Its name and everything else unchanged.
    pub fn scenario(&self, s: &Scenario) -> Result<Scenario, TransformError> {
        if !(self.shift_m.iter().all(|x| x.is_finite()) && self.turn_rad.is_finite()) {
            return Err(TransformError::NotFinite);
        }
        if let Some((name, _)) = (s.params.iter()).find(|(_, v)| matches!(v, ParamValue::Vec2(_))) {
            return Err(TransformError::Vec2Param { name: name.clone() });
        }
        let mut out = s.clone();
        out.goal_global = self.point(s.goal_global);
        out.obstacles_global = s.obstacles_global.iter().map(|p| self.point(*p)).collect();
        for w in &mut out.walls {
            w.from = self.point(w.from);
            w.to = self.point(w.to);
        }
        let start = &mut out.robot.start;
        [start.x, start.y] = self.point([start.x, start.y]);
        start.theta = self.heading(start.theta);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::scenario::Wall;

    #[test]
    fn a_transform_keeps_distances_and_turns_the_heading_with_the_world() {
        let r = preset("large").unwrap();
        let (a, b) = ([1.0, 2.0], [-3.0, 0.5]);
        let d = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
        assert!((d(r.point(a), r.point(b)) - d(a, b)).abs() < 1e-12);
        // The robot facing a point still faces it: (−sin θ, cos θ) turns with the world.
        let theta: f64 = 0.3;
        let ahead = [-theta.sin(), theta.cos()];
        let moved = r.point(ahead);
        let origin = r.point([0.0, 0.0]);
        let t = r.heading(theta);
        assert!((moved[0] - origin[0] + t.sin()).abs() < 1e-12);
        assert!((moved[1] - origin[1] - t.cos()).abs() < 1e-12);
        assert!(t > -std::f64::consts::PI && t <= std::f64::consts::PI);
        assert_eq!(Rigid::IDENTITY.point(a), a);
    }

    #[test]
    fn a_moved_scenario_moves_everything_in_it_and_refuses_a_vec2_parameter() {
        let mut s = Scenario::from_toml("name = \"w\"\ngoal = [1.0, 2.0]\nobstacles = [[0.5, 0.5]]\n[robot]\nstart = { x = 0.1, y = 0.2, theta = 3.0 }\n[[walls]]\nfrom = [0.0, 1.0]\nto = [1.0, 1.0]\nspacing = 0.05\n").unwrap();
        let r = preset("small").unwrap();
        let m = r.scenario(&s).unwrap();
        assert_eq!(m.goal_global, r.point([1.0, 2.0]));
        assert_eq!(m.obstacles_global, vec![r.point([0.5, 0.5])]);
        assert_eq!(
            m.walls,
            vec![Wall {
                from: r.point([0.0, 1.0]),
                to: r.point([1.0, 1.0]),
                spacing: 0.05
            }]
        );
        assert_eq!([m.robot.start.x, m.robot.start.y], r.point([0.1, 0.2]));
        assert_eq!(m.robot.start.theta, r.heading(3.0));
        assert_eq!(m.obstacle_points().len(), s.obstacle_points().len());
        s.params.insert("p".into(), ParamValue::Vec2([1.0, 0.0]));
        assert_eq!(
            r.scenario(&s),
            Err(TransformError::Vec2Param { name: "p".into() })
        );
    }
}
