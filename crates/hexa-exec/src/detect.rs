//! The run-time detectors: chattering (a switch at which both flows push into the guard's
//! surface, Filippov's condition, looked for when many switches come in a row, each soon after
//! the last, among the same few behaviours), Zeno (the rounds of a cycle of switches shrink
//! geometrically) and stall (switching goes on while nothing moves: a livelock).
//!
//! Chattering and Zeno look only at the stream of transitions (and chattering, when its count
//! triggers, at the states of the last switches), so they cost nothing between events; the
//! stall detector also compares the variables and inputs at every step end.

use super::{End, Transition};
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

/// The chattering rule's trigger: `count` switches in a row, each within `window_s` of the one
/// before, among at most `max_behaviours` behaviours (OpenModelica's rule is 100 state events
/// closer together than the output step; the default here is 50 switches within one `dt` of
/// each other). The trigger only makes the detector look: chattering is reported where
/// Filippov's condition (`surface::filippov`, the checker's definition) holds at the state of
/// one of the last switches; otherwise the count starts over and the run goes on.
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

/// Switching on a surface that both flows push into (Filippov's condition), found at run time.
#[derive(Debug, Clone, PartialEq)]
pub struct ChatterFinding {
    pub behaviours: Vec<BehaviourId>,
    pub edges: Vec<EdgeId>,
    /// The time of the first switch of the run of switches, s.
    pub first_t_s: f64,
    pub count: u32,
    /// Switches per second over the run.
    pub rate_per_s: f64,
    /// The switch at which Filippov's condition held: its time, s, and its edge A → B, whose
    /// guard's surface both flows push into.
    pub at_t_s: f64,
    pub surface: EdgeId,
    /// n·f_A and n·f_B there, n the unit normal of the surface: of opposite signs.
    pub normal_components: [f64; 2],
    /// Why the run did not slide through it, when it was to (`ChatterOptions::slide`).
    pub no_slide: Option<&'static str>,
}

impl ChatterFinding {
    pub fn describe(&self, model: &Model) -> String {
        let [na, nb] = self.normal_components;
        format!(
            "chattering between {}: {} switches from t = {:.6} s ({} per second) on {}; at t = {:.6} s both flows push into the surface of `{}` (n·f = {} and {}){}",
            behaviour_list(model, &self.behaviours),
            self.count,
            self.first_t_s,
            super::fmt_quantity(self.rate_per_s, 0),
            edge_list(model, &self.edges),
            self.at_t_s,
            model.edge_label(self.surface),
            super::fmt_quantity(na, 4),
            super::fmt_quantity(nb, 4),
            self.no_slide
                .map_or(String::new(), |why| format!("; it cannot slide: {why}"))
        )
    }
}

/// Where Filippov's condition held at a switch (what [`ChatterFinding`] reports of it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SlidingAt {
    pub t_s: f64,
    pub edge: EdgeId,
    pub normal_components: [f64; 2],
}

/// The most switching states the chattering detector tests Filippov's condition at when its
/// count triggers: the last switches, most recent first.
pub(super) const TESTED_SWITCHES: usize = 8;

/// The last switches' states (the frame before the jump, the behaviour left and the edge), a
/// ring sized once: where the chattering detector tests Filippov's condition.
pub(super) struct SwitchStates {
    width: usize,
    frames: Vec<f64>,
    at: Vec<(BehaviourId, EdgeId, f64)>,
    next: usize,
}

impl SwitchStates {
    /// Room for the last `keep` switches of frames `width` long.
    pub fn new(keep: usize, width: usize) -> SwitchStates {
        SwitchStates {
            width,
            frames: vec![0.0; keep * width],
            at: Vec::with_capacity(keep),
            next: 0,
        }
    }

    /// The switch from `from` by `edge` at `t_s`, at the frame before its jump.
    pub fn push(&mut self, frame: &[f64], from: BehaviourId, edge: EdgeId, t_s: f64) {
        let keep = self.at.capacity();
        if keep == 0 {
            return;
        }
        let k = self.next;
        self.frames[k * self.width..(k + 1) * self.width].copy_from_slice(frame);
        if self.at.len() < keep {
            self.at.push((from, edge, t_s));
        } else {
            self.at[k] = (from, edge, t_s);
        }
        self.next = (k + 1) % keep;
    }

    pub fn len(&self) -> usize {
        self.at.len()
    }

    /// The switch `j` switches ago (0: the last), `j` below [`SwitchStates::len`]: the behaviour
    /// left, the edge, the time and the frame.
    pub fn back(&self, j: usize) -> (BehaviourId, EdgeId, f64, &[f64]) {
        let n = self.at.len();
        let k = (self.next + n - 1 - j) % n;
        let (b, e, t) = self.at[k];
        (b, e, t, &self.frames[k * self.width..(k + 1) * self.width])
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

    /// Counts the switch `tr`; returns whether the count triggers, so that the caller tests
    /// Filippov's condition at the last switches' states ([`Chatter::run`] of them) and then
    /// [`Chatter::report`]s or [`Chatter::rearm`]s.
    pub fn observe(&mut self, tr: &Transition) -> bool {
        if self.reported {
            return false;
        }
        let gap = tr.t_s - self.last_t;
        if gap <= 0.0 {
            // Jumps at one instant are the instantaneous-cycle rule's business.
            return false;
        }
        let close = gap <= self.window_s;
        self.last_t = tr.t_s;
        if !close {
            self.start_over(tr);
        } else {
            self.run += 1;
            self.involved.add(tr);
        }
        if self.involved.behaviours.len() > self.options.max_behaviours {
            // Not the same few behaviours: start over from this switch.
            self.start_over(tr);
        }
        self.run >= self.options.count
    }

    fn start_over(&mut self, tr: &Transition) {
        self.run = 1;
        self.first_t = tr.t_s;
        self.involved.clear();
        self.involved.add(tr);
    }

    /// The switches in the current run of them.
    pub fn run(&self) -> usize {
        self.run as usize
    }

    /// The trigger fired at `tr` and Filippov's condition does not hold at the switches tested:
    /// the count starts over from this switch.
    pub fn rearm(&mut self, tr: &Transition) {
        self.start_over(tr);
    }

    /// The trigger fired at `tr` and Filippov's condition holds `at` a switch: the finding (once
    /// per run).
    pub fn report(&mut self, tr: &Transition, at: SlidingAt) -> ChatterFinding {
        self.reported = true;
        let span = (tr.t_s - self.first_t).max(f64::MIN_POSITIVE);
        let (behaviours, edges) = self.involved.finding();
        let many = behaviours.len() > 2;
        ChatterFinding {
            behaviours,
            edges,
            first_t_s: self.first_t,
            count: self.run,
            rate_per_s: self.run as f64 / span,
            at_t_s: at.t_s,
            surface: at.edge,
            normal_components: at.normal_components,
            no_slide: self.options.slide.then_some(if many {
                "more than two behaviours meet (sliding on the intersection of surfaces is not simulated)"
            } else {
                "an edge between them has resets, or the condition does not hold at the switch it would slide from"
            }),
        }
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
    /// How the run ended first, before the accumulation, when it ended by another cause (an
    /// error, the stall detector) before the Zeno rule's evidence was complete: the run
    /// accumulates, and is named Zeno (`Zeno::accumulating`).
    pub instead_of: Option<Box<End>>,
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
            "zeno: {what} on {}; the switching times accumulate at t ≈ {:.6} s{}",
            edge_list(model, &self.edges),
            self.accumulation_t_s,
            self.instead_of
                .as_deref()
                .map_or(String::new(), |end| format!(
                    "; there the run ended first: {}",
                    cut_short(model, end)
                ))
        )
    }
}

/// The end a Zeno run reached first, in words.
fn cut_short(model: &Model, end: &End) -> String {
    match end {
        End::Error(e) => format!("error[{}]: {}", e.code(), e.message(model)),
        End::Stall(f) => f.describe(model),
        End::Chattering(f) => f.describe(model),
        other => format!("{other:?}"),
    }
}

/// The fewest ratios of rounds that are evidence of an accumulation for a run that ends by
/// another cause ([`Zeno::accumulating`]).
pub const EVIDENCE_RATIOS: usize = 3;

/// A geometric fit of the last rounds of a cycle: `period` switches per round, the mean ratio,
/// the last round's duration and the last switch's time.
#[derive(Debug, Clone, Copy)]
struct Fit {
    period: usize,
    ratio: f64,
    last_round_s: f64,
    last_t_s: f64,
    events: u32,
}

impl Fit {
    fn accumulation_t_s(&self) -> f64 {
        let r = self.ratio;
        self.last_t_s + self.last_round_s * r / (1.0 - r)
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
    /// The last fit of [`EVIDENCE_RATIOS`] ratios below `max_ratio`, and its cycle's
    /// behaviours and edges: the evidence [`Zeno::accumulating`] goes on.
    evidence: Option<Fit>,
    evidence_involved: Involved,
    /// The time of the last switch, s.
    latest_t: f64,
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
            evidence: None,
            evidence_involved: Involved::for_model(model),
            latest_t: f64::NEG_INFINITY,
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
        let (ratios, max_ratio) = (self.options.ratios, self.options.max_ratio);
        if let Some(fit) =
            (1..=self.options.max_period).find_map(|period| self.fit(period, ratios, max_ratio))
        {
            self.reported = true;
            Zeno::cycle(&self.ring, self.next, fit.period, &mut self.involved);
            return Some(self.finding(fit, &self.involved, None));
        }
        self.latest_t = tr.t_s;
        let few = EVIDENCE_RATIOS.min(ratios);
        if let Some(fit) =
            (1..=self.options.max_period).find_map(|period| self.fit(period, few, max_ratio))
        {
            self.evidence = Some(fit);
            Zeno::cycle(
                &self.ring,
                self.next,
                fit.period,
                &mut self.evidence_involved,
            );
        }
        None
    }

    /// For a run that ends by another cause (`end`, at `t_s`) before the rule's evidence is
    /// complete: the finding, with that end noted, when the last switches that fitted a
    /// geometric series of rounds ([`EVIDENCE_RATIOS`] ratios below `max_ratio` within
    /// `spread` of each other) predict an accumulation time that every later switch and the
    /// end come before (or within `slack_s` after: event location and the resolution of `t`
    /// blur the last rounds): the switching accumulates there, and the run could not pass it.
    /// `None` when the rule has reported already.
    pub fn accumulating(&self, end: &End, t_s: f64, slack_s: f64) -> Option<ZenoFinding> {
        let fit = self.evidence.filter(|_| !self.reported)?;
        let t_acc = fit.accumulation_t_s() + slack_s;
        let before = self.latest_t <= t_acc && t_s >= fit.last_t_s && t_s <= t_acc;
        before.then(|| self.finding(fit, &self.evidence_involved, Some(Box::new(end.clone()))))
    }

    fn finding(&self, fit: Fit, involved: &Involved, instead_of: Option<Box<End>>) -> ZenoFinding {
        let (behaviours, edges) = involved.finding();
        ZenoFinding {
            behaviours,
            edges,
            period: fit.period as u32,
            accumulation_t_s: fit.accumulation_t_s(),
            ratio: fit.ratio,
            events: fit.events,
            last_t_s: fit.last_t_s,
            instead_of,
        }
    }

    /// The last round's switches of the ring (`next` where its next goes) into `involved`, in
    /// order, from the edge of least id.
    fn cycle(ring: &[Switch], next: usize, period: usize, involved: &mut Involved) {
        let n = ring.len();
        let back = |j: usize| &ring[(next + n - 1 - j) % n];
        let first = (0..period).min_by_key(|&j| back(j).edge).unwrap_or(0);
        involved.clear();
        for i in 0..period {
            let s = *back((first + period - i) % period);
            involved.add(&Transition {
                t_s: s.t_s,
                edge: s.edge,
                from: s.from,
                to: s.to,
            });
        }
    }

    /// The fit if the last `ratios + 1` rounds of `period` switches repeat one cycle and shrink
    /// geometrically: every ratio below `max_ratio`, all within `spread` of each other. Round q
    /// (0: the last) ends `q·period` switches ago.
    fn fit(&mut self, period: usize, ratios: usize, max_ratio: f64) -> Option<Fit> {
        let rounds = ratios + 1;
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
            if r >= max_ratio {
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
        Some(Fit {
            period,
            ratio: self.ratios.iter().sum::<f64>() / self.ratios.len() as f64,
            last_round_s: last,
            last_t_s: self.back(0).t_s,
            events: self.events,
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
