//! TangentBug's view of the way to the goal: whether the points in range block the straight way
//! from the focus toward the goal and, if they do, the two ends of the boundary that blocks it:
//! the ports `sensor.blocked`, `sensor.tangent_left` and `sensor.tangent_right`.
//!
//! The way is the segment from the focus f toward the goal g of length min(|g − f|, range), the
//! segment of `sensor.goal_clearance`. It is blocked when a point in range lies closer to it than
//! the sensor's `block` distance b (m): the robot, which keeps b from the points, would not pass.
//! The boundary that blocks it is the set of points in range joined to the point nearest the way
//! by steps shorter than 2b (a gap the robot cannot pass, since it needs b on either side). Its
//! ends are its points at the extreme bearings seen from f, measured from the bearing of the
//! point nearest the way: `tangent_left` the farthest counter-clockwise (left of the way toward
//! the goal), `tangent_right` the farthest clockwise; of points at one bearing, the nearer to f.
//! A bearing is taken within half a turn of the nearest point's, so a boundary that wraps round
//! f further than that on one side is cut there. When the way is not blocked, nothing is in
//! range, or f is at the goal, both ends are the goal itself.
//!
//! The search is over the points in range alone (a few hundred at most with the usual ranges and
//! wall spacings): O(k²) for k points, allocation-free once the scratch buffers have grown.

/// What the ports say.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tangents {
    /// `sensor.blocked`.
    pub blocked: bool,
    /// `sensor.tangent_left`, m, global frame.
    pub left_global: [f64; 2],
    /// `sensor.tangent_right`, m, global frame.
    pub right_global: [f64; 2],
}

/// Buffers the search reuses.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    joined: Vec<bool>,
    stack: Vec<usize>,
}

/// The ports for the points in range `points` (m, global frame), seen from `focus` toward
/// `goal`, for a sensor of range `range_m` and block distance `block_m` (see the module docs).
pub fn tangents(
    points: &[[f64; 2]],
    focus: [f64; 2],
    goal: [f64; 2],
    range_m: f64,
    block_m: f64,
    scratch: &mut Scratch,
) -> Tangents {
    let clear = Tangents {
        blocked: false,
        left_global: goal,
        right_global: goal,
    };
    let to = [goal[0] - focus[0], goal[1] - focus[1]];
    let length = to[0].hypot(to[1]);
    if !(length > 0.0 && length.is_finite() && block_m > 0.0 && range_m >= 0.0) {
        return clear;
    }
    let dir = [to[0] / length, to[1] / length];
    let way = length.min(range_m);
    let mut nearest: Option<(usize, f64)> = None;
    for (i, p) in points.iter().enumerate() {
        let (dx, dy) = (p[0] - focus[0], p[1] - focus[1]);
        let s = (dx * dir[0] + dy * dir[1]).clamp(0.0, way);
        let (ex, ey) = (dx - s * dir[0], dy - s * dir[1]);
        let d2 = ex * ex + ey * ey;
        if nearest.is_none_or(|(_, best)| d2 < best) {
            nearest = Some((i, d2));
        }
    }
    let Some((first, _)) = nearest.filter(|(_, d2)| *d2 < block_m * block_m) else {
        return clear;
    };
    let bearing = |p: [f64; 2]| (p[1] - focus[1]).atan2(p[0] - focus[0]);
    let p0 = points[first];
    let reference = if p0 == focus {
        dir[1].atan2(dir[0])
    } else {
        bearing(p0)
    };
    let link2 = 4.0 * block_m * block_m;
    let Scratch { joined, stack } = scratch;
    joined.clear();
    joined.resize(points.len(), false);
    stack.clear();
    joined[first] = true;
    stack.push(first);
    // (bearing from the reference, distance²) of the ends so far.
    let key = |p: [f64; 2]| {
        use std::f64::consts::{PI, TAU};
        let mut phi = bearing(p) - reference;
        if phi > PI {
            phi -= TAU;
        } else if phi <= -PI {
            phi += TAU;
        }
        let d2 = (p[0] - focus[0]).powi(2) + (p[1] - focus[1]).powi(2);
        (phi, d2)
    };
    let (mut left, mut right) = ((key(p0), p0), (key(p0), p0));
    while let Some(i) = stack.pop() {
        let p = points[i];
        let k = key(p);
        if k.0 > left.0 .0 || (k.0 == left.0 .0 && k.1 < left.0 .1) {
            left = (k, p);
        }
        if k.0 < right.0 .0 || (k.0 == right.0 .0 && k.1 < right.0 .1) {
            right = (k, p);
        }
        for (j, q) in points.iter().enumerate() {
            if !joined[j] && (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) < link2 {
                joined[j] = true;
                stack.push(j);
            }
        }
    }
    Tangents {
        blocked: true,
        left_global: left.1,
        right_global: right.1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall across the way, x from −0.3 to 0.2 at y = 0.3, points every 0.05 m.
    fn wall() -> Vec<[f64; 2]> {
        (0..=10).map(|i| [-0.3 + 0.05 * i as f64, 0.3]).collect()
    }

    #[test]
    fn a_wall_across_the_way_has_its_two_ends_as_the_tangents() {
        let mut s = Scratch::default();
        let t = tangents(&wall(), [0.0, 0.0], [0.0, 1.0], 0.5, 0.15, &mut s);
        assert!(t.blocked);
        // Left of the way toward +y is −x.
        assert!((t.left_global[0] + 0.3).abs() < 1e-12, "{t:?}");
        assert!((t.right_global[0] - 0.2).abs() < 1e-12, "{t:?}");
        // A post off the wall by more than 2b is another boundary: not an end of this one.
        let mut points = wall();
        points.push([0.6, 0.3]);
        assert_eq!(
            tangents(&points, [0.0, 0.0], [0.0, 1.0], 0.8, 0.15, &mut s),
            t
        );
        // Turned toward a goal the wall does not block: clear, both ends the goal.
        let t = tangents(&wall(), [0.0, 0.0], [1.0, 0.0], 0.5, 0.15, &mut s);
        assert_eq!(
            t,
            Tangents {
                blocked: false,
                left_global: [1.0, 0.0],
                right_global: [1.0, 0.0]
            }
        );
        // Nothing in range, or at the goal: clear.
        assert!(!tangents(&[], [0.0, 0.0], [0.0, 1.0], 0.5, 0.15, &mut s).blocked);
        assert!(!tangents(&wall(), [0.0, 1.0], [0.0, 1.0], 0.5, 0.15, &mut s).blocked);
    }

    #[test]
    fn a_wall_beyond_the_goal_or_the_range_blocks_nothing() {
        let mut s = Scratch::default();
        // The goal before the wall: the way ends 0.1 m short of it, within b = 0.15 m.
        assert!(tangents(&wall(), [0.0, 0.0], [0.0, 0.2], 0.5, 0.15, &mut s).blocked);
        // With b = 0.05 m it passes.
        assert!(!tangents(&wall(), [0.0, 0.0], [0.0, 0.2], 0.5, 0.05, &mut s).blocked);
    }
}
