//! Gaits: the duty factor η (Eq. 14) with its stable range, the tripod, diagonal and wave presets,
//! the phase of every leg at any time, and the 12-slot schedule of Fig. 4 (as data and as a table; `plot::gait_schedule_svg` draws it).
//!
//! Each leg's cycle starts with support (η T) and ends with transfer ((1 − η) T). The legs start their
//! cycles in the order 1, 2, 3, 6, 5, 4 (front-left, front-right, middle-right, rear-right, rear-left,
//! middle-left: clockwise around the body), the k-th of them k (1 − η₀) cycles after the first, where
//! η₀ is the preset at or below η. This gives the three presets of Fig. 4: tripod, {1, 3, 5} against
//! {2, 4, 6}; diagonal, the pairs {1, 6}, {2, 5}, {3, 4} (each pair leaves four feet around the CoG);
//! wave, one leg at a time. A duty factor between presets keeps the grouping of the preset below it:
//! the groups' transfers (1 − η ≤ 1 − η₀) then never overlap, so a whole tripod (or four feet) is
//! always down. (Staggering by k (1 − η) instead lets three or four legs of mixed groups swing at
//! once for some η, e.g. η = 0.57, leaving fewer than three feet down.)

use super::geometry::LEGS;
use std::fmt::Write as _;

/// The smallest stable duty factor (tripod).
pub const DUTY_MIN: f64 = 0.5;
/// The largest stable duty factor (wave).
pub const DUTY_MAX: f64 = 5.0 / 6.0;
/// How far outside [`DUTY_MIN`, `DUTY_MAX`] a duty factor may be and still be taken (clamped) as
/// the end of the range: a rounding error in a decimal `5/6`.
const DUTY_TOL: f64 = 1e-9;
/// Slots in a cycle, as in Fig. 4.
pub const SLOTS: usize = 12;
/// Order (leg indices 0–5) in which the legs start their cycles.
const ORDER: [usize; LEGS] = [0, 1, 2, 5, 4, 3];

/// A duty factor outside the stable range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("duty factor {duty} is outside the stable range 1/2 <= eta <= 5/6 (0.5 to 0.8333)")]
pub struct GaitError {
    /// The duty factor given.
    pub duty: f64,
}

/// The named gaits of Fig. 4.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GaitPreset {
    /// η = 1/2.
    Tripod,
    /// η = 2/3.
    Diagonal,
    /// η = 5/6.
    Wave,
}

impl GaitPreset {
    /// Every preset, by increasing duty factor.
    pub const ALL: [GaitPreset; 3] = [GaitPreset::Tripod, GaitPreset::Diagonal, GaitPreset::Wave];

    /// The preset's duty factor.
    pub fn duty(self) -> f64 {
        match self {
            GaitPreset::Tripod => DUTY_MIN,
            GaitPreset::Diagonal => 2.0 / 3.0,
            GaitPreset::Wave => DUTY_MAX,
        }
    }

    /// The preset's name, as scenarios and the command line spell it.
    pub fn name(self) -> &'static str {
        match self {
            GaitPreset::Tripod => "tripod",
            GaitPreset::Diagonal => "diagonal",
            GaitPreset::Wave => "wave",
        }
    }

    /// The preset of a name (`tripod`, `diagonal`, `wave`).
    pub fn from_name(name: &str) -> Option<GaitPreset> {
        GaitPreset::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// A duty factor in the stable range 1/2 ≤ η ≤ 5/6, with a rounding error of 10⁻⁹ forgiven and
/// clamped away: the one check of the range (the gait, the robot and scenarios use it).
pub fn check_duty(duty: f64) -> Result<f64, GaitError> {
    if (DUTY_MIN - DUTY_TOL..=DUTY_MAX + DUTY_TOL).contains(&duty) {
        Ok(duty.clamp(DUTY_MIN, DUTY_MAX))
    } else {
        Err(GaitError { duty })
    }
}

/// Where a leg is in its cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegPhase {
    /// On the ground; `progress` runs from 0 (touch-down) to 1 (lift-off).
    Support {
        /// Fraction of the support phase done, in [0, 1).
        progress: f64,
    },
    /// In the air; `progress` runs from 0 (lift-off) to 1 (touch-down).
    Transfer {
        /// Fraction of the transfer phase done, in [0, 1).
        progress: f64,
    },
}

impl LegPhase {
    /// Whether the foot is on the ground.
    pub fn is_support(self) -> bool {
        matches!(self, LegPhase::Support { .. })
    }
}

/// A gait: the duty factor η and the legs' phase offsets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gait {
    duty: f64,
    /// Start of each leg's support, in cycles, in [0, 1).
    offset: [f64; LEGS],
}

impl Gait {
    /// A gait of duty factor η; an error outside 1/2 ≤ η ≤ 5/6 ([`check_duty`]).
    pub fn new(duty: f64) -> Result<Gait, GaitError> {
        let duty = check_duty(duty)?;
        // The preset at or below η.
        let base = GaitPreset::ALL
            .into_iter()
            .rev()
            .map(GaitPreset::duty)
            .find(|&d| duty >= d)
            .unwrap_or(DUTY_MIN);
        // Offsets in twelfths of a cycle, exactly: 6, 4 or 2 twelfths between successive legs.
        let step_twelfths = (12.0 * (1.0 - base)).round() as usize;
        let mut offset = [0.0; LEGS];
        for (k, &leg) in ORDER.iter().enumerate() {
            offset[leg] = ((k * step_twelfths) % SLOTS) as f64 / SLOTS as f64;
        }
        Ok(Gait { duty, offset })
    }

    /// A preset.
    pub fn preset(p: GaitPreset) -> Gait {
        Gait::new(p.duty()).expect("the presets are in the stable range")
    }

    /// The duty factor η.
    pub fn duty(&self) -> f64 {
        self.duty
    }

    /// The start of leg `leg`'s (0–5) support within the cycle, in cycles, in [0, 1).
    pub fn offset(&self, leg: usize) -> f64 {
        self.offset[leg]
    }

    /// The phase of leg `leg` (0–5) in cycles, in [0, 1): below η it is in support.
    #[inline]
    pub fn cycle_phase(&self, leg: usize, t_s: f64, cycle_s: f64) -> f64 {
        // x − ⌊x⌋ is `x.rem_euclid(1.0)` to the bit for every finite x (both round the exact
        // fraction once), without fmod's loop.
        let x = t_s / cycle_s - self.offset[leg];
        let p = x - x.floor();
        if p >= 1.0 {
            0.0
        } else {
            p
        }
    }

    /// The phase of leg `leg` (0–5) at time `t_s` (s) for a cycle of `cycle_s` (s).
    #[inline]
    pub fn phase(&self, leg: usize, t_s: f64, cycle_s: f64) -> LegPhase {
        let p = self.cycle_phase(leg, t_s, cycle_s);
        if p < self.duty {
            LegPhase::Support {
                progress: p / self.duty,
            }
        } else {
            LegPhase::Transfer {
                progress: (p - self.duty) / (1.0 - self.duty),
            }
        }
    }

    /// The 12-slot schedule of Fig. 4: `true` where a leg is in support (taken at the slot's middle).
    pub fn schedule(&self) -> [[bool; LEGS]; SLOTS] {
        let mut s = [[false; LEGS]; SLOTS];
        for (slot, row) in s.iter_mut().enumerate() {
            let t = (slot as f64 + 0.5) / SLOTS as f64;
            for (leg, cell) in row.iter_mut().enumerate() {
                *cell = self.phase(leg, t, 1.0).is_support();
            }
        }
        s
    }
}

/// The schedule as a table like Fig. 4: a row per leg, a column per slot, `#` support, `.` transfer.
pub fn schedule_table(gait: &Gait) -> String {
    let s = gait.schedule();
    let mut out = format!(
        "duty factor {:.4}; # = support, . = transfer\nleg  ",
        gait.duty()
    );
    for slot in 1..=SLOTS {
        let _ = write!(out, "{slot:>3}");
    }
    out.push('\n');
    for leg in 0..LEGS {
        let _ = write!(out, "{:<5}", leg + 1);
        for row in &s {
            out.push_str(if row[leg] { "  #" } else { "  ." });
        }
        out.push('\n');
    }
    out.push_str("sup  ");
    for row in &s {
        let _ = write!(out, "{:>3}", row.iter().filter(|&&c| c).count());
    }
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tripod_matches_fig_4a() {
        let s = Gait::preset(GaitPreset::Tripod).schedule();
        for (slot, row) in s.iter().enumerate() {
            let first_half = slot < 6;
            assert_eq!(
                row,
                &[
                    first_half,
                    !first_half,
                    first_half,
                    !first_half,
                    first_half,
                    !first_half
                ]
            );
        }
    }

    #[test]
    fn out_of_range_duty_names_the_range() {
        let e = Gait::new(0.9).unwrap_err();
        assert!(e.to_string().contains("1/2 <= eta <= 5/6"));
        assert!(Gait::new(f64::NAN).is_err());
        assert!(Gait::new(0.6).is_ok());
    }
}
