//! The range sensor: what the robot perceives of the obstacle map from its CoG, as the ports
//! `sensor.detected`, `sensor.obstacle`, `sensor.nearest`, `sensor.goal_clearance` and
//! `sensor.repulsion` of `docs/language.md`, with the small memory the first three need
//! (obstacles do not move, so the last points seen stay valid).
//!
//! # Models (Fig. 7)
//!
//! The points in range are those p with |p − cog| ≤ range (m, inclusive). Of them:
//!
//! * `nearest`: the equivalent obstacle point is the nearest point in range.
//! * `weighted`: the equivalent obstacle point is the weighted vector sum
//!   X_O = Σ wᵢ pᵢ / Σ wᵢ, with
//!
//!   wᵢ = exp(−ρᵢ / s) · (r + (1 − r) · (1 + cos φᵢ) / 2)
//!
//!   where ρᵢ = |pᵢ − cog| (m), φᵢ the angle between pᵢ − cog and the heading
//!   (−sin θ, cos θ), s = `distance_scale` (m, > 0, default 0.1) and r = `rear_weight`
//!   (in (0, 1], default 0.1). A point straight ahead has angular factor 1, one abeam
//!   (1 + r)/2, one straight behind r; and the weight falls by a factor e every s metres.
//!   (It is computed as exp(−(ρᵢ − ρ_min)/s), the same ratios, so that it never underflows to
//!   0/0; a point at the CoG itself, or a non-finite heading, counts as straight ahead.)
//!
//! # Memory
//!
//! When no point is in range, `obstacle` and `nearest` keep the values of the last call that had
//! one. Before the first detection they are a point `FAR_DISTANCE` (1 km) straight behind the
//! CoG: cog − 10³ (−sin θ, cos θ), or (0, −10³) if the pose is not finite. A kilometre is far
//! beyond any sensor's range, and inside the ±10 km the automata of `automata/` declare for
//! their positions (a run in a world near the origin keeps to its declared ranges).
//!
//! # Aggregates over every point in range
//!
//! Two ports read every point in range, not one; both are measured from the focus f (below) and
//! have no memory: with nothing in range they take their "nothing seen" values.
//!
//! * `goal_clearance` (m): how far the straight way from f toward a target point g (the goal)
//!   stays from the points in range, as far as the sensor reaches. The way is the segment from
//!   f of length ℓ = min(|g − f|, range) toward g (the point f itself when g = f); the value is
//!   min(range, minᵢ dist(pᵢ, segment)). It lies in [0, range]; `range` when nothing is in range.
//!   Since the segment starts at f, it is never more than the distance from f to the nearest
//!   point in range, so `goal_clearance > d` also says that no point in range is within d of f.
//! * `repulsion` (m⁻³): the sum of the repulsion vectors of the points in range, the negative
//!   gradient of Khatib's potential U = Σᵢ ½ (1/ρᵢ − 1/ρ₀)² for ρᵢ < ρ₀:
//!
//!   Σᵢ k(ρᵢ) (f − pᵢ) / |f − pᵢ|,  k(ρ) = (1/ρ − 1/ρ₀) / ρ² for ρ < ρ₀, else 0,
//!
//!   with ρᵢ = max(|f − pᵢ|, `REPULSION_FLOOR`) (10⁻³ m, so that one point gives at most
//!   k(10⁻³ m) < 10⁹ m⁻³ and the sum stays finite) and ρ₀ = the sensor's `influence`
//!   (m, default 0.3). A point at f itself has no direction and adds nothing. k falls
//!   continuously to 0 at ρ₀; a point enters the sum only once it is in range of the CoG, so the
//!   sum is continuous along a path when influence + |L| ≤ range (L the reference offset: the
//!   defaults 0.3 + 0.1 ≤ 0.5 are). It is `[0, 0]` when nothing is within ρ₀.
//!
//! # Noise
//!
//! `sense_noisy` reads the same ports through a perturbation of each point in range (see
//! `world::noise`): a point may be missed, or seen displaced. Every port, the memory and
//! `in_range` are then of the points seen.
//!
//! `sense` does not allocate: it folds the R-tree's within-distance iterator in one pass.
//!
//! # Focus
//!
//! `sense_at` keeps the range around the CoG (where the sensor sits) but ranks and weights the
//! points in range by their distance from a *focus* point: a robot run uses the reference point
//! X̃, because the controllers and the safety distance d_O are defined on |X̃ − X_O| (the paper's
//! nomenclature: "the minimum allowed distance between the reference point and the point
//! obstacle"). Along a wall, the point nearest the CoG is not the one nearest X̃, which sits
//! L ahead; ranking by the CoG would hide the wall points X̃ is closest to. `sense` is
//! `sense_at` with the CoG as its own focus.

use super::map::ObstacleMap;
use super::scenario::{SensorModel, SensorSpec};

/// How far away the placeholder obstacle is before the first detection, m.
pub const FAR_DISTANCE: f64 = 1e3;

/// The smallest distance the repulsion kernel is evaluated at, m (see the module docs).
pub const REPULSION_FLOOR: f64 = 1e-3;

/// The repulsion kernel k(ρ) of the module docs, m⁻³: (1/ρ − 1/ρ₀)/ρ² for ρ < ρ₀ (ρ floored at
/// `REPULSION_FLOOR`), else 0.
pub fn repulsion_kernel(rho_m: f64, influence_m: f64) -> f64 {
    // NaN (either side) is beyond the reach too.
    if rho_m.partial_cmp(&influence_m) != Some(std::cmp::Ordering::Less) {
        return 0.0;
    }
    let rho = rho_m.max(REPULSION_FLOOR);
    (1.0 / rho - 1.0 / influence_m) / (rho * rho)
}

/// One sensor reading: the values of the sensor ports at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// `sensor.detected`: some obstacle point lies within range of the CoG.
    pub detected: bool,
    /// `sensor.obstacle`: the equivalent obstacle point, global frame, m (see the module docs).
    pub obstacle_global: [f64; 2],
    /// `sensor.nearest`: the nearest point in range, global frame, m, with the same memory rule.
    pub nearest_global: [f64; 2],
    /// `sensor.goal_clearance`: how far the straight way toward the target stays from the
    /// points in range, m, in [0, range] (see the module docs).
    pub goal_clearance_m: f64,
    /// `sensor.repulsion`: the sum of the points' repulsion vectors, global frame, m⁻³.
    pub repulsion: [f64; 2],
    /// How many points are in range now (and seen, under noise).
    pub in_range: usize,
}

/// What a reading is taken from: where the sensor is and what it measures from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    /// The CoG, where the sensor sits: the range is around it, m, global frame.
    pub cog_global: [f64; 2],
    /// θ, rad, from the global Y axis, counter-clockwise.
    pub heading_rad: f64,
    /// The focus f the points are ranked, weighted and measured from, m, global frame.
    pub focus_global: [f64; 2],
    /// The target g of `goal_clearance`, m, global frame.
    pub toward_global: [f64; 2],
}

impl Query {
    /// A query with the CoG as its own focus and target.
    pub fn at(cog_global: [f64; 2], heading_rad: f64) -> Query {
        Query {
            cog_global,
            heading_rad,
            focus_global: cog_global,
            toward_global: cog_global,
        }
    }
}

/// The sensor and its memory of the last points seen: plain `Copy` data, part of a plant's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    spec: SensorSpec,
    last_obstacle_global: Option<[f64; 2]>,
    last_nearest_global: Option<[f64; 2]>,
}

/// The one-pass fold over the points in range.
struct Fold {
    cog: [f64; 2],
    heading: [f64; 2],
    heading_valid: bool,
    model: SensorModel,
    scale: f64,
    rear: f64,
    count: usize,
    nearest: [f64; 2],
    nearest_d2: f64,
    /// ρ_min so far (m), the shift of the weights' exponent.
    rho_min: f64,
    sum_w: f64,
    /// Σ wᵢ (pᵢ − cog), m.
    sum_wp: [f64; 2],
    /// The clearance segment: its direction (unit, or zero) and length, m.
    way_dir: [f64; 2],
    way_len: f64,
    /// The least squared distance of a point from the segment so far, m².
    clearance2: f64,
    range: f64,
    influence: f64,
    /// Σ k(ρᵢ) (f − pᵢ)/|f − pᵢ|, m⁻³.
    repulsion: [f64; 2],
}

impl Fold {
    fn new(spec: &SensorSpec, q: &Query) -> Fold {
        let cog = q.focus_global;
        let heading_rad = q.heading_rad;
        let heading = [-heading_rad.sin(), heading_rad.cos()];
        let range = if spec.range.is_finite() && spec.range > 0.0 {
            spec.range
        } else {
            0.0
        };
        let to = [q.toward_global[0] - cog[0], q.toward_global[1] - cog[1]];
        let to_len = to[0].hypot(to[1]);
        let (way_dir, way_len) = if to_len > 0.0 && to_len.is_finite() {
            ([to[0] / to_len, to[1] / to_len], to_len.min(range))
        } else {
            ([0.0, 0.0], 0.0)
        };
        Fold {
            way_dir,
            way_len,
            clearance2: f64::INFINITY,
            range,
            influence: if spec.influence > 0.0 && spec.influence.is_finite() {
                spec.influence
            } else {
                super::scenario::DEFAULT_INFLUENCE
            },
            repulsion: [0.0, 0.0],
            cog,
            heading,
            heading_valid: heading_rad.is_finite(),
            model: spec.model,
            scale: if spec.distance_scale > 0.0 && spec.distance_scale.is_finite() {
                spec.distance_scale
            } else {
                super::scenario::DEFAULT_DISTANCE_SCALE
            },
            rear: if spec.rear_weight > 0.0 && spec.rear_weight <= 1.0 {
                spec.rear_weight
            } else {
                super::scenario::DEFAULT_REAR_WEIGHT
            },
            count: 0,
            nearest: [0.0, 0.0],
            nearest_d2: f64::INFINITY,
            rho_min: f64::INFINITY,
            sum_w: 0.0,
            sum_wp: [0.0, 0.0],
        }
    }

    #[inline]
    fn add(&mut self, p: [f64; 2]) {
        let dx = p[0] - self.cog[0];
        let dy = p[1] - self.cog[1];
        let d2 = dx * dx + dy * dy;
        self.count += 1;
        if d2 < self.nearest_d2 {
            self.nearest_d2 = d2;
            self.nearest = p;
        }
        // The clearance: the distance from p to the segment f + s·dir, s ∈ [0, len].
        let s = (dx * self.way_dir[0] + dy * self.way_dir[1]).clamp(0.0, self.way_len);
        let (ex, ey) = (dx - s * self.way_dir[0], dy - s * self.way_dir[1]);
        self.clearance2 = self.clearance2.min(ex * ex + ey * ey);
        // The repulsion, along f − p.
        let rho = d2.sqrt();
        if rho > 0.0 {
            let k = repulsion_kernel(rho, self.influence) / rho;
            self.repulsion[0] -= k * dx;
            self.repulsion[1] -= k * dy;
        }
        if self.model == SensorModel::Weighted {
            let rho = d2.sqrt();
            if rho < self.rho_min {
                // Re-base the sums on the new minimum; the factor is ≤ 1 (0 for the first point).
                let k = (-(self.rho_min - rho) / self.scale).exp();
                self.sum_w *= k;
                self.sum_wp = [self.sum_wp[0] * k, self.sum_wp[1] * k];
                self.rho_min = rho;
            }
            let cos_phi = if rho > 0.0 && self.heading_valid {
                (dx * self.heading[0] + dy * self.heading[1]) / rho
            } else {
                1.0
            };
            let angular = self.rear + (1.0 - self.rear) * (1.0 + cos_phi.clamp(-1.0, 1.0)) / 2.0;
            let w = (-(rho - self.rho_min) / self.scale).exp() * angular;
            self.sum_w += w;
            self.sum_wp[0] += w * dx;
            self.sum_wp[1] += w * dy;
        }
    }

    fn clearance(&self) -> f64 {
        self.clearance2.sqrt().min(self.range)
    }

    fn obstacle(&self) -> [f64; 2] {
        match self.model {
            SensorModel::Nearest => self.nearest,
            SensorModel::Weighted if self.sum_w > 0.0 => [
                self.cog[0] + self.sum_wp[0] / self.sum_w,
                self.cog[1] + self.sum_wp[1] / self.sum_w,
            ],
            SensorModel::Weighted => self.nearest,
        }
    }
}

impl Sensor {
    /// A sensor with no memory yet.
    pub fn new(spec: SensorSpec) -> Sensor {
        Sensor {
            spec,
            last_obstacle_global: None,
            last_nearest_global: None,
        }
    }

    pub fn spec(&self) -> &SensorSpec {
        &self.spec
    }

    /// The nearest point in range at the last reading that had one (noise included), global
    /// frame, m; `None` before the first.
    pub fn nearest_global(&self) -> Option<[f64; 2]> {
        self.last_nearest_global
    }

    /// Forgets the points seen, as at the start of a run.
    pub fn reset(&mut self) {
        self.last_obstacle_global = None;
        self.last_nearest_global = None;
    }

    /// Reads the sensor at CoG position `cog_global` (m) and heading `heading` (θ, rad, from the
    /// global Y axis, counter-clockwise), through the map's spatial index, with the CoG as focus
    /// and target ([`Query::at`]).
    pub fn sense(&mut self, map: &ObstacleMap, cog_global: [f64; 2], heading: f64) -> Reading {
        self.sense_query(map, &Query::at(cog_global, heading))
    }

    /// Reads the sensor at CoG position `cog_global` (m): the points within range of the CoG,
    /// ranked and weighted by their distance from `focus_global` (m, global frame); see the module
    /// docs. The clearance is that of the focus itself.
    pub fn sense_at(
        &mut self,
        map: &ObstacleMap,
        cog_global: [f64; 2],
        heading: f64,
        focus_global: [f64; 2],
    ) -> Reading {
        let q = Query {
            focus_global,
            toward_global: focus_global,
            ..Query::at(cog_global, heading)
        };
        self.sense_query(map, &q)
    }

    /// Reads every port for the query `q` through the map's spatial index.
    pub fn sense_query(&mut self, map: &ObstacleMap, q: &Query) -> Reading {
        self.sense_noisy(map, q, Some)
    }

    /// Reads every port for `q`, each point in range passed through `seen` first: `None` is a
    /// missed point, `Some(p)` the point as seen (m, global frame). The range test is on the true
    /// point. The points come in the index's order, which is fixed for a given map.
    pub fn sense_noisy(
        &mut self,
        map: &ObstacleMap,
        q: &Query,
        mut seen: impl FnMut([f64; 2]) -> Option<[f64; 2]>,
    ) -> Reading {
        let mut fold = Fold::new(&self.spec, q);
        let range = if self.spec.range.is_finite() {
            self.spec.range
        } else {
            -1.0
        };
        for p in map.within(q.cog_global, range) {
            if let Some(p) = seen(*p) {
                fold.add(p);
            }
        }
        self.finish(&fold, q)
    }

    /// The same reading by a linear scan over `points_global`: the reference the index is
    /// tested and benchmarked against. O(n).
    pub fn sense_linear(
        &mut self,
        points_global: &[[f64; 2]],
        cog_global: [f64; 2],
        heading: f64,
    ) -> Reading {
        self.sense_linear_query(points_global, &Query::at(cog_global, heading))
    }

    /// [`Sensor::sense_query`] by a linear scan over `points_global`. O(n).
    pub fn sense_linear_query(&mut self, points_global: &[[f64; 2]], q: &Query) -> Reading {
        let mut fold = Fold::new(&self.spec, q);
        let r2 = self.spec.range * self.spec.range;
        for p in points_global {
            let dx = p[0] - q.cog_global[0];
            let dy = p[1] - q.cog_global[1];
            if dx * dx + dy * dy <= r2 {
                fold.add(*p);
            }
        }
        self.finish(&fold, q)
    }

    fn finish(&mut self, fold: &Fold, q: &Query) -> Reading {
        if fold.count > 0 {
            self.last_obstacle_global = Some(fold.obstacle());
            self.last_nearest_global = Some(fold.nearest);
        }
        let far = far_point(q.cog_global, q.heading_rad);
        Reading {
            detected: fold.count > 0,
            obstacle_global: self.last_obstacle_global.unwrap_or(far),
            nearest_global: self.last_nearest_global.unwrap_or(far),
            goal_clearance_m: fold.clearance(),
            repulsion: fold.repulsion,
            in_range: fold.count,
        }
    }
}

/// The placeholder before the first detection: `FAR_DISTANCE` straight behind the CoG.
fn far_point(cog_global: [f64; 2], heading: f64) -> [f64; 2] {
    let p = [
        cog_global[0] + FAR_DISTANCE * heading.sin(),
        cog_global[1] - FAR_DISTANCE * heading.cos(),
    ];
    if p[0].is_finite() && p[1].is_finite() {
        p
    } else {
        [0.0, -FAR_DISTANCE]
    }
}
