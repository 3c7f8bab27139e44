//! The range sensor: what the robot perceives of the obstacle map from its CoG, as the ports
//! `sensor.detected`, `sensor.obstacle` and `sensor.nearest` of `docs/language.md`, with the small
//! memory those ports need (obstacles do not move, so the last points seen stay valid).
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
//! one. Before the first detection they are a point `FAR_DISTANCE` (10⁹ m) straight behind the
//! CoG: cog − 10⁹ (−sin θ, cos θ), or (0, −10⁹) if the pose is not finite.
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
pub const FAR_DISTANCE: f64 = 1e9;

/// One sensor reading: the values of the sensor ports at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// `sensor.detected`: some obstacle point lies within range of the CoG.
    pub detected: bool,
    /// `sensor.obstacle`: the equivalent obstacle point, global frame, m (see the module docs).
    pub obstacle_global: [f64; 2],
    /// `sensor.nearest`: the nearest point in range, global frame, m, with the same memory rule.
    pub nearest_global: [f64; 2],
    /// How many points are in range now.
    pub in_range: usize,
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
    range2: f64,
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
}

impl Fold {
    fn new(spec: &SensorSpec, cog: [f64; 2], heading_rad: f64) -> Fold {
        let heading = [-heading_rad.sin(), heading_rad.cos()];
        Fold {
            cog,
            heading,
            heading_valid: heading_rad.is_finite(),
            range2: spec.range * spec.range,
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

    /// Forgets the points seen, as at the start of a run.
    pub fn reset(&mut self) {
        self.last_obstacle_global = None;
        self.last_nearest_global = None;
    }

    /// Reads the sensor at CoG position `cog_global` (m) and heading `heading` (θ, rad, from the
    /// global Y axis, counter-clockwise), through the map's spatial index.
    pub fn sense(&mut self, map: &ObstacleMap, cog_global: [f64; 2], heading: f64) -> Reading {
        self.sense_at(map, cog_global, heading, cog_global)
    }

    /// Reads the sensor at CoG position `cog_global` (m): the points within range of the CoG,
    /// ranked and weighted by their distance from `focus_global` (m, global frame); see the module
    /// docs.
    pub fn sense_at(
        &mut self,
        map: &ObstacleMap,
        cog_global: [f64; 2],
        heading: f64,
        focus_global: [f64; 2],
    ) -> Reading {
        let mut fold = Fold::new(&self.spec, focus_global, heading);
        let range = if self.spec.range.is_finite() {
            self.spec.range
        } else {
            -1.0
        };
        for p in map.within(cog_global, range) {
            fold.add(*p);
        }
        self.finish(&fold, cog_global, heading)
    }

    /// The same reading by a linear scan over `points_global`: the reference the index is
    /// tested and benchmarked against. O(n).
    pub fn sense_linear(
        &mut self,
        points_global: &[[f64; 2]],
        cog_global: [f64; 2],
        heading: f64,
    ) -> Reading {
        let mut fold = Fold::new(&self.spec, cog_global, heading);
        for p in points_global {
            let dx = p[0] - cog_global[0];
            let dy = p[1] - cog_global[1];
            if dx * dx + dy * dy <= fold.range2 {
                fold.add(*p);
            }
        }
        self.finish(&fold, cog_global, heading)
    }

    fn finish(&mut self, fold: &Fold, cog_global: [f64; 2], heading: f64) -> Reading {
        if fold.count > 0 {
            self.last_obstacle_global = Some(fold.obstacle());
            self.last_nearest_global = Some(fold.nearest);
        }
        let far = far_point(cog_global, heading);
        Reading {
            detected: fold.count > 0,
            obstacle_global: self.last_obstacle_global.unwrap_or(far),
            nearest_global: self.last_nearest_global.unwrap_or(far),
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
