//! Seeded noise on what the robot perceives, so that robustness can be studied: position noise
//! and missed detections on the sensed obstacle points, and noise on the robot's position that
//! the automaton reads (`robot.reference`, `robot.position`).
//!
//! # Model
//!
//! At every sensing, independently:
//!
//! * each obstacle point in the sensor's range is missed with probability `miss_probability`,
//!   and otherwise seen displaced by (σₒ z₁, σₒ z₂), z standard normal, σₒ = `obstacle_sigma_m`
//!   (global frame, m). Every sensor port is computed from the points seen (`world::sensor`); the
//!   range test is on the true point, and the sensor's memory keeps the points as seen.
//! * the robot reads its position displaced by (σᵣ z₁, σᵣ z₂), σᵣ = `reference_sigma_m`: the
//!   same offset on `robot.reference` and `robot.position` (a localisation error moves the
//!   whole estimate). The sensor still measures from the true reference point, and the
//!   robot's motion, the statistics and the stall detector use the true state.
//!
//! # Determinism
//!
//! A sensing's draws come from a PCG generator (`rand_pcg::Pcg64`) seeded by the run's `seed`
//! and the plant's tick (the number of times the plant has been advanced; see
//! `sim::PlantState::tick`): first the reference's two normals, then per point in range, in the
//! map's order, one uniform for the miss and two normals. The same seed and the same run give the
//! same draws, bit for bit; sensing the same state twice gives the same reading. Zero noise
//! ([`NoiseSettings::is_none`]) draws nothing and reads exactly what a run without noise does.

use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

/// The noise of one run. `Default` is no noise, seed 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoiseSettings {
    /// The standard deviation of a seen obstacle point's displacement, per axis, m (≥ 0).
    pub obstacle_sigma_m: f64,
    /// The probability that a point in range is not seen, in [0, 1].
    pub miss_probability: f64,
    /// The standard deviation of the position the automaton reads, per axis, m (≥ 0).
    pub reference_sigma_m: f64,
    /// The seed of the run's draws.
    pub seed: u64,
}

/// A noise setting outside its range: the field's name and what it must be.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("noise `{field}` = {value} must be {expected}")]
pub struct NoiseError {
    pub field: &'static str,
    pub value: f64,
    pub expected: &'static str,
}

/// A range test: `Err` says what the value must be.
type RangeCheck = fn(f64) -> Result<(), &'static str>;

/// The generator of one sensing, and what it perturbs.
pub struct Draws<'a> {
    settings: &'a NoiseSettings,
    rng: Pcg64,
}

impl NoiseSettings {
    /// No noise, seed 0.
    pub const NONE: NoiseSettings = NoiseSettings {
        obstacle_sigma_m: 0.0,
        miss_probability: 0.0,
        reference_sigma_m: 0.0,
        seed: 0,
    };

    /// Whether nothing is perturbed (the seed does not matter then).
    pub fn is_none(&self) -> bool {
        self.obstacle_sigma_m == 0.0
            && self.miss_probability == 0.0
            && self.reference_sigma_m == 0.0
    }

    /// The range of a deviation, m: finite and at least 0 (`Err` says what it must be).
    pub fn check_sigma(sigma_m: f64) -> Result<(), &'static str> {
        if sigma_m.is_finite() && sigma_m >= 0.0 {
            Ok(())
        } else {
            Err("finite and at least 0 (m)")
        }
    }

    /// The range of the miss probability: [0, 1].
    pub fn check_probability(p: f64) -> Result<(), &'static str> {
        if (0.0..=1.0).contains(&p) {
            Ok(())
        } else {
            Err("in [0, 1]")
        }
    }

    /// The ranges ([`NoiseSettings::check_sigma`], [`NoiseSettings::check_probability`]); the
    /// error names the field as a scenario's `[noise]` table does.
    pub fn check(&self) -> Result<(), NoiseError> {
        let fields: [(&'static str, f64, RangeCheck); 3] = [
            ("obstacle_sigma", self.obstacle_sigma_m, Self::check_sigma),
            (
                "miss_probability",
                self.miss_probability,
                Self::check_probability,
            ),
            ("reference_sigma", self.reference_sigma_m, Self::check_sigma),
        ];
        for (field, value, check) in fields {
            check(value).map_err(|expected| NoiseError {
                field,
                value,
                expected,
            })?;
        }
        Ok(())
    }

    /// The draws of the sensing at `tick`; `None` when there is no noise.
    pub fn draws(&self, tick: u64) -> Option<Draws<'_>> {
        if self.is_none() {
            return None;
        }
        // Two levels, so that neighbouring seeds do not share ticks' streams.
        let key = Pcg64::seed_from_u64(self.seed).random::<u64>();
        Some(Draws {
            settings: self,
            rng: Pcg64::seed_from_u64(key ^ tick),
        })
    }
}

impl Draws<'_> {
    fn normal2(&mut self, sigma: f64) -> [f64; 2] {
        let z1: f64 = self.rng.sample(StandardNormal);
        let z2: f64 = self.rng.sample(StandardNormal);
        [sigma * z1, sigma * z2]
    }

    /// The offset of the position the automaton reads, m. Drawn first.
    pub fn reference_offset(&mut self) -> [f64; 2] {
        self.normal2(self.settings.reference_sigma_m)
    }

    /// A point in range as seen: `None` when missed.
    pub fn point(&mut self, p_global: [f64; 2]) -> Option<[f64; 2]> {
        let u: f64 = self.rng.random();
        let d = self.normal2(self.settings.obstacle_sigma_m);
        (u >= self.settings.miss_probability).then_some([p_global[0] + d[0], p_global[1] + d[1]])
    }
}
