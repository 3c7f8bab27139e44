//! The run-time detectors: chattering (many switches in a row, each soon after the last, among
//! the same few behaviours), Zeno (the rounds of a cycle of switches shrink geometrically) and
//! stall (switching goes on while nothing moves: a livelock).
//!
//! Chattering and Zeno look only at the stream of transitions, so they cost nothing between
//! events; the stall detector also compares the variables and inputs at every step end.

use super::Transition;
use hexa_core::sema::model::{BehaviourId, EdgeId, Model};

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

/// The behaviours as `` `a` and `b` ``.
fn behaviour_list(model: &Model, behaviours: &[BehaviourId]) -> String {
    behaviours
        .iter()
        .map(|b| format!("`{}`", model.behaviours[b.index()].name))
        .collect::<Vec<_>>()
        .join(" and ")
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
    /// Slide (Filippov) where a switch reaches a surface that both flows push into, instead of
    /// switching (`--on-chatter slide`; the executor's `slide` module); chattering that does not
    /// slide (more than two behaviours, or the condition does not hold) is then reported and
    /// acted on by `action`.
    pub slide: bool,
}

impl Default for ChatterOptions {
    fn default() -> Self {
        ChatterOptions {
            count: 50,
            window_s: None,
            max_behaviours: 3,
            action: DetectorAction::Stop,
            slide: false,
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
    /// Why the run did not slide through it, when it was to (`ChatterOptions::slide`).
    pub no_slide: Option<&'static str>,
}

impl ChatterFinding {
    pub fn describe(&self, model: &Model) -> String {
        format!(
            "chattering between {}: {} switches from t = {:.6} s ({} per second) on {}{}",
            behaviour_list(model, &self.behaviours),
            self.count,
            self.first_t_s,
            super::fmt_quantity(self.rate_per_s, 0),
            edge_list(model, &self.edges),
            self.no_slide
                .map_or(String::new(), |why| format!("; it cannot slide: {why}"))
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
            let many = behaviours.len() > 2;
            return Some(ChatterFinding {
                behaviours,
                edges,
                first_t_s: self.first_t,
                count: self.run,
                rate_per_s: self.run as f64 / span,
                no_slide: self.options.slide.then_some(if many {
                    "more than two behaviours meet (sliding on the intersection of surfaces is not simulated)"
                } else {
                    "Filippov's condition does not hold where they switch, or an edge between them has resets"
                }),
            });
        }
        None
    }
}

/// The Zeno rule, over rounds of a cycle: the last switches repeat one cycle of `period` edges
/// (any `period` from 1 to `max_period`), and `ratios` successive ratios Rⱼ/Rⱼ₋₁ of the
/// durations of its rounds are all below `max_ratio` and within `spread` of each other: the
/// rounds shrink geometrically, and their sum converges. Within a round the intervals between
/// switches may shrink by different factors (a bouncing ball that squashes, two tanks with
/// unequal rates); a round of one switch is the consecutive-interval rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZenoOptions {
    pub ratios: usize,
    pub max_ratio: f64,
    pub spread: f64,
    /// The longest cycle looked for, in switches per round.
    pub max_period: usize,
    pub action: DetectorAction,
}

/// The most ratios of rounds, and the longest cycle, the Zeno detector may look at (it keeps
/// `(ratios + 1)·max_period + 1` switches).
pub const MAX_ZENO_RATIOS: usize = 1000;
pub const MAX_ZENO_PERIOD: usize = 64;

impl Default for ZenoOptions {
    /// 8 ratios below 0.95 within 0.02 of each other, cycles of up to 6 switches (the checker's
    /// longest cycle, `analysis::zeno::MAX_LEN`).
    fn default() -> Self {
        ZenoOptions {
            ratios: 8,
            max_ratio: 0.95,
            spread: 0.02,
            max_period: 6,
            action: DetectorAction::Stop,
        }
    }
}

/// Switching times that accumulate.
#[derive(Debug, Clone, PartialEq)]
pub struct ZenoFinding {
    pub behaviours: Vec<BehaviourId>,
    /// The edges of the cycle, each once, in the order of a round from the one of least id.
    pub edges: Vec<EdgeId>,
    /// Switches per round of the cycle.
    pub period: u32,
    /// The estimated accumulation time, s: t_last + R_last·r/(1 − r) for the last round's
    /// duration R_last.
    pub accumulation_t_s: f64,
    /// The mean ratio of successive rounds' durations.
    pub ratio: f64,
    pub events: u32,
    /// The last event time, s.
    pub last_t_s: f64,
}

impl ZenoFinding {
    pub fn describe(&self, model: &Model) -> String {
        let r = format!("{:.4}", self.ratio);
        let what = if self.period == 1 {
            format!("switching intervals shrink by a factor {r} per switch")
        } else {
            let n = self.period;
            format!("rounds of {n} switches shrink by a factor {r} per round")
        };
        format!(
            "zeno: {what} on {}; the switching times accumulate at t ≈ {:.6} s",
            edge_list(model, &self.edges),
            self.accumulation_t_s
        )
    }
}

/// One switch as the Zeno detector keeps it.
#[derive(Debug, Clone, Copy)]
struct Switch {
    t_s: f64,
    edge: EdgeId,
    from: BehaviourId,
    to: BehaviourId,
}

pub(super) struct Zeno {
    options: ZenoOptions,
    /// The last switches, a ring of `(ratios + 1)·max_period + 1`; `next` is where the next goes.
    ring: Vec<Switch>,
    keep: usize,
    next: usize,
    /// The ratios of the cycle being tried (room for `ratios`).
    ratios: Vec<f64>,
    involved: Involved,
    events: u32,
    reported: bool,
}

impl Zeno {
    pub fn new(options: ZenoOptions, model: &Model) -> Zeno {
        let keep = (options.ratios + 1) * options.max_period + 1;
        Zeno {
            options,
            ring: Vec::with_capacity(keep),
            keep,
            next: 0,
            ratios: Vec::with_capacity(options.ratios),
            involved: Involved::for_model(model),
            events: 0,
            reported: false,
        }
    }

    /// The switch `j` switches ago (0: the last); `j` below the number kept.
    fn back(&self, j: usize) -> &Switch {
        let n = self.ring.len();
        &self.ring[(self.next + n - 1 - j) % n]
    }

    pub fn observe(&mut self, tr: &Transition) -> Option<ZenoFinding> {
        if self.reported {
            return None;
        }
        self.events += 1;
        let sw = Switch {
            t_s: tr.t_s,
            edge: tr.edge,
            from: tr.from,
            to: tr.to,
        };
        if self.ring.len() < self.keep {
            self.ring.push(sw);
        } else {
            self.ring[self.next] = sw;
        }
        self.next = (self.next + 1) % self.keep;
        // The shortest cycle that repeats and whose rounds shrink geometrically.
        (1..=self.options.max_period).find_map(|period| self.try_period(period))
    }

    /// The finding if the last rounds of `period` switches repeat one cycle and shrink
    /// geometrically. Round q (0: the last) ends `q·period` switches ago.
    fn try_period(&mut self, period: usize) -> Option<ZenoFinding> {
        let rounds = self.options.ratios + 1;
        if self.ring.len() < rounds * period + 1 {
            return None;
        }
        // Every round fires the same edges (the first round's start included).
        if !(0..=(rounds - 1) * period).all(|j| self.back(j).edge == self.back(j + period).edge) {
            return None;
        }
        self.ratios.clear();
        let duration = |z: &Zeno, q: usize| z.back(q * period).t_s - z.back((q + 1) * period).t_s;
        let last = duration(self, 0);
        let mut later = last;
        for q in 1..rounds {
            let d = duration(self, q);
            // A round at one instant is the instantaneous-cycle rule's business.
            if !(later > 0.0 && d > 0.0) {
                return None;
            }
            let r = later / d;
            if r >= self.options.max_ratio {
                return None;
            }
            self.ratios.push(r);
            later = d;
        }
        let lo = self.ratios.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = self
            .ratios
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        if hi - lo > self.options.spread {
            return None;
        }
        let r = self.ratios.iter().sum::<f64>() / self.ratios.len() as f64;
        // The last round's switches in order, from the edge of least id.
        let first = (0..period).min_by_key(|&j| self.back(j).edge).unwrap_or(0);
        self.involved.clear();
        for i in 0..period {
            let s = *self.back((first + period - i) % period);
            self.involved.add(&Transition {
                t_s: s.t_s,
                edge: s.edge,
                from: s.from,
                to: s.to,
            });
        }
        self.reported = true;
        let (behaviours, edges) = self.involved.finding();
        let t = self.back(0).t_s;
        Some(ZenoFinding {
            behaviours,
            edges,
            period: period as u32,
            accumulation_t_s: t + last * r / (1.0 - r),
            ratio: r,
            events: self.events,
            last_t_s: t,
        })
    }
}

/// The stall rule (a livelock): at least `switches` switches over at least `window_s` seconds
/// while no variable and not the plant's position ([`super::Plant::position`], the robot's
/// reference point) moves by more than `tol` relative to its value at the window's start
/// (absolute for values below 1 in magnitude). A plant without a position has its real and
/// vector inputs watched instead. Values are compared at every step end and switch, so a
/// periodic motion is progress; sensor readings that flip between two points are not watched
/// where the plant has a position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallOptions {
    pub window_s: f64,
    pub switches: u32,
    pub tol: f64,
    pub action: DetectorAction,
}

pub const MIN_STALL_SWITCHES: u32 = 2;

impl Default for StallOptions {
    /// 10 switches over 10 s with every value still to 10⁻⁶ (six digits).
    fn default() -> Self {
        StallOptions {
            window_s: 10.0,
            switches: 10,
            tol: 1e-6,
            action: DetectorAction::Stop,
        }
    }
}

/// Switching that goes on while nothing moves.
#[derive(Debug, Clone, PartialEq)]
pub struct StallFinding {
    pub behaviours: Vec<BehaviourId>,
    pub edges: Vec<EdgeId>,
    /// Since when nothing moved, s.
    pub from_t_s: f64,
    /// The switch that made the stall, s.
    pub to_t_s: f64,
    pub switches: u32,
}

impl StallFinding {
    pub fn describe(&self, model: &Model) -> String {
        format!(
            "stall: {} switches between {} from t = {:.6} s to t = {:.6} s while nothing moved, on {}",
            self.switches,
            behaviour_list(model, &self.behaviours),
            self.from_t_s,
            self.to_t_s,
            edge_list(model, &self.edges)
        )
    }
}

pub(super) struct Stall {
    options: StallOptions,
    /// The frame slots watched: every variable's, and every real and vector input's when the
    /// plant has no position.
    slots: Vec<usize>,
    /// Whether the plant's position is watched (after the slots).
    position: bool,
    /// The values at the window's start.
    anchor: Vec<f64>,
    /// When the window started (`None`: not yet).
    anchor_t: Option<f64>,
    switches: u32,
    involved: Involved,
    reported: bool,
}

impl Stall {
    /// `position`: whether the plant gives one.
    pub fn new(
        options: StallOptions,
        model: &Model,
        layout: &hexa_core::ir::Layout,
        position: bool,
    ) -> Stall {
        use hexa_syntax::ast::Type;
        let width = |ty| if ty == Type::Vec2 { 2 } else { 1 };
        let mut slots = Vec::new();
        for (x, s) in model.vars.iter().zip(&layout.var) {
            slots.extend((0..width(x.ty)).map(|k| *s as usize + k));
        }
        if !position {
            for (x, s) in model.inputs.iter().zip(&layout.input) {
                if x.ty != Type::Bool {
                    slots.extend((0..width(x.ty)).map(|k| *s as usize + k));
                }
            }
        }
        Stall {
            options,
            anchor: vec![0.0; slots.len() + if position { 2 } else { 0 }],
            slots,
            position,
            anchor_t: None,
            switches: 0,
            involved: Involved::for_model(model),
            reported: false,
        }
    }

    /// Compares the watched values in `frame` (and the plant's `position`) at `t_s` with the
    /// window's start; a move starts a new window there.
    pub fn watch(&mut self, t_s: f64, frame: &[f64], position: Option<[f64; 2]>) {
        let tol = self.options.tol;
        let pos = position.filter(|_| self.position).unwrap_or([0.0; 2]);
        let n = self.slots.len();
        let value = |k: usize| {
            if k < n {
                frame[self.slots[k]]
            } else {
                pos[k - n]
            }
        };
        // NaN is no standing still.
        let still = |x: f64, a: f64| (x - a).abs() <= tol * a.abs().max(1.0);
        let moved = self.anchor_t.is_none()
            || (0..self.anchor.len()).any(|k| !still(value(k), self.anchor[k]));
        if moved {
            for k in 0..self.anchor.len() {
                self.anchor[k] = value(k);
            }
            self.anchor_t = Some(t_s);
            self.switches = 0;
            self.involved.clear();
        }
    }

    /// A switch, with the frame after it.
    pub fn observe(
        &mut self,
        tr: &Transition,
        frame: &[f64],
        position: Option<[f64; 2]>,
    ) -> Option<StallFinding> {
        if self.reported {
            return None;
        }
        self.watch(tr.t_s, frame, position);
        self.switches += 1;
        self.involved.add(tr);
        let from = self.anchor_t?;
        if self.switches >= self.options.switches && tr.t_s - from >= self.options.window_s {
            self.reported = true;
            let (behaviours, edges) = self.involved.finding();
            return Some(StallFinding {
                behaviours,
                edges,
                from_t_s: from,
                to_t_s: tr.t_s,
                switches: self.switches,
            });
        }
        None
    }
}
