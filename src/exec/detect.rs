//! The run-time detectors: chattering (many switches in a row, each soon after the last, among
//! the same few behaviours) and Zeno (switching intervals that shrink geometrically).
//!
//! Both look only at the stream of transitions, so they cost nothing between events.

use super::Transition;
use crate::sema::model::{BehaviourId, EdgeId, Model};

/// The behaviours and edges a run of switches involved, each once, in order of appearance.
#[derive(Debug, Clone, Default)]
struct Involved {
    behaviours: Vec<BehaviourId>,
    edges: Vec<EdgeId>,
}

impl Involved {
    /// Room for every behaviour and edge of `model`: adding never allocates.
    fn for_model(model: &Model) -> Involved {
        Involved {
            behaviours: Vec::with_capacity(model.behaviours.len()),
            edges: Vec::with_capacity(model.edges.len()),
        }
    }

    fn add(&mut self, tr: &Transition) {
        for b in [tr.from, tr.to] {
            if !self.behaviours.contains(&b) {
                self.behaviours.push(b);
            }
        }
        if !self.edges.contains(&tr.edge) {
            self.edges.push(tr.edge);
        }
    }

    fn clear(&mut self) {
        self.behaviours.clear();
        self.edges.clear();
    }

    /// The behaviours sorted, and the edges, for a finding.
    fn finding(&self) -> (Vec<BehaviourId>, Vec<EdgeId>) {
        let mut behaviours = self.behaviours.clone();
        behaviours.sort();
        (behaviours, self.edges.clone())
    }
}

/// The edges as `` `a -> b`, `c -> d` ``.
fn edge_list(model: &Model, edges: &[EdgeId]) -> String {
    edges
        .iter()
        .map(|e| format!("`{}`", model.edge_label(*e)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What a detector does when it fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DetectorAction {
    /// Report, then take events at step ends only (which bounds the work), and go on.
    Warn,
    /// Report and end the run.
    Stop,
}

/// The chattering rule: `count` switches in a row, each within `window_s` of the one before,
/// among at most `max_behaviours` behaviours. OpenModelica's rule is 100 state events closer
/// together than the output step; the default here is 50 switches within one `dt` of each other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChatterOptions {
    pub count: u32,
    /// `None`: the run's `dt`.
    pub window_s: Option<f64>,
    pub max_behaviours: usize,
    pub action: DetectorAction,
}

impl Default for ChatterOptions {
    fn default() -> Self {
        ChatterOptions {
            count: 50,
            window_s: None,
            max_behaviours: 3,
            action: DetectorAction::Stop,
        }
    }
}

/// Switching that looks like Filippov sliding on a surface, found at run time.
#[derive(Debug, Clone, PartialEq)]
pub struct ChatterFinding {
    pub behaviours: Vec<BehaviourId>,
    pub edges: Vec<EdgeId>,
    /// The time of the first switch of the run, s.
    pub first_t_s: f64,
    pub count: u32,
    /// Switches per second over the run.
    pub rate_per_s: f64,
}

impl ChatterFinding {
    pub fn describe(&self, model: &Model) -> String {
        let names: Vec<&str> = self
            .behaviours
            .iter()
            .map(|b| model.behaviours[b.index()].name.as_str())
            .collect();
        format!(
            "chattering between {}: {} switches from t = {:.6} s ({:.0} per second) on {}",
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(" and "),
            self.count,
            self.first_t_s,
            self.rate_per_s,
            edge_list(model, &self.edges)
        )
    }
}

pub(super) struct Chatter {
    options: ChatterOptions,
    window_s: f64,
    run: u32,
    first_t: f64,
    last_t: f64,
    involved: Involved,
    reported: bool,
}

impl Chatter {
    pub fn new(options: ChatterOptions, dt_s: f64, model: &Model) -> Chatter {
        Chatter {
            options,
            window_s: options.window_s.unwrap_or(dt_s),
            run: 0,
            first_t: 0.0,
            last_t: f64::NEG_INFINITY,
            involved: Involved::for_model(model),
            reported: false,
        }
    }

    pub fn observe(&mut self, tr: &Transition) -> Option<ChatterFinding> {
        if self.reported {
            return None;
        }
        let gap = tr.t_s - self.last_t;
        if gap <= 0.0 {
            // Jumps at one instant are the instantaneous-cycle rule's business.
            return None;
        }
        let close = gap <= self.window_s;
        self.last_t = tr.t_s;
        if !close {
            self.run = 1;
            self.first_t = tr.t_s;
            self.involved.clear();
        } else {
            self.run += 1;
        }
        self.involved.add(tr);
        if self.involved.behaviours.len() > self.options.max_behaviours {
            // Not the same few behaviours: start over from this switch.
            self.run = 1;
            self.first_t = tr.t_s;
            self.involved.clear();
            self.involved.add(tr);
        }
        if self.run >= self.options.count {
            self.reported = true;
            let span = (tr.t_s - self.first_t).max(f64::MIN_POSITIVE);
            let (behaviours, edges) = self.involved.finding();
            return Some(ChatterFinding {
                behaviours,
                edges,
                first_t_s: self.first_t,
                count: self.run,
                rate_per_s: self.run as f64 / span,
            });
        }
        None
    }
}

/// The Zeno rule: `ratios` successive interval ratios Δᵢ/Δᵢ₋₁, all below `max_ratio` and within
/// `spread` of each other: the intervals shrink geometrically, and their sum converges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZenoOptions {
    pub ratios: usize,
    pub max_ratio: f64,
    pub spread: f64,
    pub action: DetectorAction,
}

impl Default for ZenoOptions {
    fn default() -> Self {
        ZenoOptions {
            ratios: 8,
            max_ratio: 0.95,
            spread: 0.02,
            action: DetectorAction::Stop,
        }
    }
}

/// Switching times that accumulate.
#[derive(Debug, Clone, PartialEq)]
pub struct ZenoFinding {
    pub behaviours: Vec<BehaviourId>,
    pub edges: Vec<EdgeId>,
    /// The estimated accumulation time, s: t_last + Δ_last·r/(1 − r).
    pub accumulation_t_s: f64,
    /// The mean ratio of successive intervals.
    pub ratio: f64,
    pub events: u32,
    /// The last event time, s.
    pub last_t_s: f64,
}

impl ZenoFinding {
    pub fn describe(&self, model: &Model) -> String {
        format!(
            "zeno: switching intervals shrink by a factor {:.4} per switch on {}; the switching times accumulate at t ≈ {:.6} s",
            self.ratio,
            edge_list(model, &self.edges),
            self.accumulation_t_s
        )
    }
}

pub(super) struct Zeno {
    options: ZenoOptions,
    last_t: Option<f64>,
    last_dt: Option<f64>,
    ratios: Vec<f64>,
    involved: Involved,
    events: u32,
    reported: bool,
}

impl Zeno {
    pub fn new(options: ZenoOptions, model: &Model) -> Zeno {
        Zeno {
            options,
            last_t: None,
            last_dt: None,
            ratios: Vec::with_capacity(options.ratios + 1),
            involved: Involved::for_model(model),
            events: 0,
            reported: false,
        }
    }

    pub fn observe(&mut self, tr: &Transition) -> Option<ZenoFinding> {
        if self.reported {
            return None;
        }
        self.events += 1;
        let last_t = self.last_t.replace(tr.t_s)?;
        let d = tr.t_s - last_t;
        if d <= 0.0 {
            // Jumps at one instant are the instantaneous-cycle rule's business.
            return None;
        }
        if let Some(prev) = self.last_dt.replace(d) {
            let r = d / prev;
            if r < self.options.max_ratio {
                self.ratios.push(r);
                self.involved.add(tr);
                if self.ratios.len() > self.options.ratios {
                    self.ratios.remove(0);
                }
            } else {
                self.ratios.clear();
                self.involved.clear();
            }
        }
        if self.ratios.len() >= self.options.ratios {
            let lo = self.ratios.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = self
                .ratios
                .iter()
                .cloned()
                .fold(f64::NEG_INFINITY, f64::max);
            if hi - lo <= self.options.spread {
                let r = self.ratios.iter().sum::<f64>() / self.ratios.len() as f64;
                self.reported = true;
                let (behaviours, edges) = self.involved.finding();
                return Some(ZenoFinding {
                    behaviours,
                    edges,
                    accumulation_t_s: tr.t_s + d * r / (1.0 - r),
                    ratio: r,
                    events: self.events,
                    last_t_s: tr.t_s,
                });
            }
        }
        None
    }
}
