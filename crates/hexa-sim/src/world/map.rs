//! The obstacle map: every obstacle point (point obstacles and expanded walls, global frame, m)
//! in an R*-tree (`rstar`), with the queries the sensor and the run's statistics need: the
//! points within a radius, the nearest point, and the distance to it (closest approach).
//!
//! Points with a NaN or infinite coordinate are dropped when the map is built; queries at a
//! non-finite position or with a non-finite or negative radius find nothing. No query panics.

use rstar::RTree;

use super::scenario::Scenario;

/// Obstacle points in a spatial index. Built once (bulk load, O(n log n)); queries are
/// O(log n + k) for k points found.
#[derive(Debug, Clone, Default)]
pub struct ObstacleMap {
    tree: RTree<[f64; 2]>,
}

fn finite(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

impl ObstacleMap {
    /// A map of the given points (global frame, m); non-finite points are dropped.
    pub fn new(mut points_global: Vec<[f64; 2]>) -> ObstacleMap {
        points_global.retain(|p| finite(*p));
        ObstacleMap {
            tree: RTree::bulk_load(points_global),
        }
    }

    /// The map of a scenario's point obstacles and walls.
    pub fn from_scenario(scenario: &Scenario) -> ObstacleMap {
        ObstacleMap::new(scenario.obstacle_points())
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.tree.size()
    }

    pub fn is_empty(&self) -> bool {
        self.tree.size() == 0
    }

    /// Every point, in no particular order.
    pub fn points(&self) -> impl Iterator<Item = &[f64; 2]> + '_ {
        self.tree.iter()
    }

    /// The points within `radius` (m, inclusive: |p − position| ≤ radius) of `position_global`,
    /// in no particular order. Allocation-free for trees of usual depth.
    pub fn within(
        &self,
        position_global: [f64; 2],
        radius: f64,
    ) -> impl Iterator<Item = &[f64; 2]> + '_ {
        let valid = finite(position_global) && radius.is_finite() && radius >= 0.0;
        // An invalid query searches an empty envelope far away instead: same iterator type.
        let (centre, r2) = if valid {
            (position_global, radius * radius)
        } else {
            ([f64::MAX, f64::MAX], -1.0)
        };
        self.tree
            .locate_within_distance(centre, r2)
            .filter(move |_| valid)
    }

    /// The nearest point to `position_global`, if the map has any.
    pub fn nearest(&self, position_global: [f64; 2]) -> Option<[f64; 2]> {
        if !finite(position_global) {
            return None;
        }
        self.tree.nearest_neighbor(position_global).copied()
    }

    /// The distance from `position_global` to the nearest point, m; `None` for an empty map
    /// or a non-finite position.
    pub fn nearest_distance(&self, position_global: [f64; 2]) -> Option<f64> {
        self.nearest(position_global)
            .map(|p| (p[0] - position_global[0]).hypot(p[1] - position_global[1]))
    }
}
