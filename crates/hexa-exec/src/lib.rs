//! `exec`: runs a compiled automaton with the semantics of `docs/language.md` "Execution".
//!
//! Edges are tried in file order at every instant (with `any` edges), resets are evaluated on the
//! state before the edge, at most `max_jumps` jumps happen at one instant; `der` variables are
//! integrated with RK4; a guard that becomes true within a step has its crossing located by
//! bisection to `event_tol`, and the rest of the step flows in the new behaviour, so the output
//! grid stays on multiples of `dt`. Three detectors watch the switching: `chattering`, `zeno` and
//! `stall`.
//!
//! The environment is a [`Plant`]: it declares its ports, senses those the automaton reads and is
//! advanced with what it sends, by port (`plant`); an automaton runs only with a plant of the
//! table it was checked against. A closed automaton runs with [`NoPlant`]. Nothing here does
//! I/O: records and events go to an [`Observer`], which reads values by name (`record`). A run
//! starts at the automaton's `initial` ([`Executor::new`]) or at a given state
//! ([`Executor::from_state`]). After the start, a step allocates nothing.

mod detect;
mod excursion;
pub mod feather;
pub mod named;
mod plant;
mod record;
mod slide;
pub mod surface;
pub mod trace;

pub use detect::{
    ChatterFinding, ChatterOptions, DetectorAction, StallFinding, StallOptions, ZenoFinding,
    ZenoOptions, MAX_ZENO_PERIOD, MAX_ZENO_RATIOS, MIN_STALL_SWITCHES,
};
pub use plant::{Inputs, NoPlant, Outputs, Plant, PlantError};
pub use record::{
    mode_names, modes, Discard, Handle, Mode, Observer, Probe, Record, Sequence, SEQUENCE_HEAD,
    SEQUENCE_TAIL,
};

use detect::{Chatter, SlidingAt, Stall, SwitchStates, Zeno, TESTED_SWITCHES};
use hexa_core::ir::{vm, Compiled, NameValue, SiteContext};
use hexa_core::sema::model::*;
use hexa_syntax::ast::Span;

/// Run options (docs/language.md "Execution" names and defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The control and output step, s.
    pub dt_s: f64,
    /// The time limit, s.
    pub until_s: f64,
    pub max_jumps: u32,
    /// Crossing times are located to this, s.
    pub event_tol_s: f64,
    /// A backstop: more events than this within one step stop the run.
    pub max_events_per_step: u32,
    pub chatter: ChatterOptions,
    pub zeno: ZenoOptions,
    pub stall: StallOptions,
}

/// The default step of a run (and of the checker's), s: the paper's 10 ms.
pub const DEFAULT_DT_S: f64 = 0.01;
/// The default time limit of a run, s.
pub const DEFAULT_UNTIL_S: f64 = 60.0;

impl Default for Options {
    /// The defaults of `docs/language.md`: `dt` [`DEFAULT_DT_S`], `until` [`DEFAULT_UNTIL_S`],
    /// 64 jumps at one instant, crossings located to 1 ns.
    fn default() -> Self {
        Options {
            dt_s: DEFAULT_DT_S,
            until_s: DEFAULT_UNTIL_S,
            max_jumps: 64,
            event_tol_s: 1e-9,
            max_events_per_step: 100_000,
            chatter: ChatterOptions::default(),
            zeno: ZenoOptions::default(),
            stall: StallOptions::default(),
        }
    }
}

/// Two times closer than this, s, are one instant to the executor's grid.
const TIME_SLACK_S: f64 = 1e-12;
/// The shortest step and the shortest run, s: a thousand times the executor's time slack, at
/// and below which a step would not flow at all.
pub const MIN_DT_S: f64 = 1000.0 * TIME_SLACK_S;
/// The most jumps one instant may allow (the executor keeps the edges fired at one instant).
pub const MAX_JUMPS_LIMIT: u32 = 1_000_000;
/// The fewest switches that can make chattering (one switch is no chattering).
pub const MIN_CHATTER_COUNT: u32 = 2;

/// Whether `time_s` can be a run's step or its length: finite and at least [`MIN_DT_S`]. Shared
/// by the options and the scenario reader; the error is the range, for a message.
pub fn check_time(time_s: f64) -> Result<(), &'static str> {
    if time_s.is_finite() && time_s >= MIN_DT_S {
        Ok(())
    } else {
        Err("a finite number of seconds, at least 1e-9")
    }
}

/// A run option that the executor cannot work with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OptionField {
    Dt,
    Until,
    MaxJumps,
    EventTol,
    MaxEventsPerStep,
    ChatterCount,
    ChatterWindow,
    ZenoRatios,
    ZenoMaxRatio,
    ZenoSpread,
    ZenoMaxPeriod,
    StallWindow,
    StallSwitches,
    StallTol,
}

impl OptionField {
    /// The option's name in docs/language.md "Execution" (and, with dashes, on the command line).
    pub fn name(self) -> &'static str {
        match self {
            OptionField::Dt => "dt",
            OptionField::Until => "until",
            OptionField::MaxJumps => "max_jumps",
            OptionField::EventTol => "event_tol",
            OptionField::MaxEventsPerStep => "max_events_per_step",
            OptionField::ChatterCount => "chatter_count",
            OptionField::ChatterWindow => "chatter_window",
            OptionField::ZenoRatios => "zeno_ratios",
            OptionField::ZenoMaxRatio => "zeno_max_ratio",
            OptionField::ZenoSpread => "zeno_spread",
            OptionField::ZenoMaxPeriod => "zeno_max_period",
            OptionField::StallWindow => "stall_window",
            OptionField::StallSwitches => "stall_switches",
            OptionField::StallTol => "stall_tol",
        }
    }
}

/// An option outside its meaningful range: which, its value, and the range (as text).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{}` must be {expected}, not {}", field.name(), fmt_real(*value))]
pub struct OptionError {
    pub field: OptionField,
    pub value: f64,
    pub expected: String,
}

impl Options {
    /// Checks every option against its meaningful range: `dt` and `until` finite and at least
    /// [`MIN_DT_S`], `max_jumps` in 1 to [`MAX_JUMPS_LIMIT`],
    /// `event_tol` from the executor's time slack (10⁻¹² s; finer, two located crossings would be
    /// one instant) up to `dt` (a crossing is located within a step; at `dt` or above, none is
    /// and switching is only seen at step ends), `max_events_per_step` at least
    /// 1, the chattering count at least 2 and its window finite and positive, the Zeno rule's
    /// ratios from 1 to [`MAX_ZENO_RATIOS`], its largest ratio in (0, 1), its spread finite and
    /// not negative, its longest cycle from 1 to [`MAX_ZENO_PERIOD`] switches, the stall
    /// window finite and positive, its switches at least 2 and its tolerance finite and not
    /// negative.
    pub fn check(&self) -> Result<(), OptionError> {
        let err = |field, value: f64, expected: &str| {
            Err(OptionError {
                field,
                value,
                expected: expected.to_string(),
            })
        };
        if let Err(range) = check_time(self.dt_s) {
            return err(OptionField::Dt, self.dt_s, range);
        }
        if let Err(range) = check_time(self.until_s) {
            return err(OptionField::Until, self.until_s, range);
        }
        if !(1..=MAX_JUMPS_LIMIT).contains(&self.max_jumps) {
            return err(
                OptionField::MaxJumps,
                self.max_jumps.into(),
                "a whole number from 1 to 1000000",
            );
        }
        if !(self.event_tol_s >= TIME_SLACK_S && self.event_tol_s < self.dt_s) {
            return err(
                OptionField::EventTol,
                self.event_tol_s,
                &format!(
                    "a number of seconds from 1e-12 up to, not including, the step dt = {} s",
                    fmt_real(self.dt_s)
                ),
            );
        }
        if self.max_events_per_step < 1 {
            return err(
                OptionField::MaxEventsPerStep,
                self.max_events_per_step.into(),
                "at least 1",
            );
        }
        if self.chatter.count < MIN_CHATTER_COUNT {
            return err(
                OptionField::ChatterCount,
                self.chatter.count.into(),
                "a whole number, at least 2",
            );
        }
        if let Some(w) = self.chatter.window_s {
            if !(w.is_finite() && w > 0.0) {
                return err(
                    OptionField::ChatterWindow,
                    w,
                    "a finite, positive number of seconds",
                );
            }
        }
        let z = &self.zeno;
        if !(1..=MAX_ZENO_RATIOS).contains(&z.ratios) {
            return err(
                OptionField::ZenoRatios,
                z.ratios as f64,
                "a whole number from 1 to 1000",
            );
        }
        if !(z.max_ratio > 0.0 && z.max_ratio < 1.0) {
            return err(
                OptionField::ZenoMaxRatio,
                z.max_ratio,
                "a number above 0 and below 1",
            );
        }
        if !(z.spread.is_finite() && z.spread >= 0.0) {
            return err(
                OptionField::ZenoSpread,
                z.spread,
                "a finite number, at least 0",
            );
        }
        if !(1..=MAX_ZENO_PERIOD).contains(&z.max_period) {
            return err(
                OptionField::ZenoMaxPeriod,
                z.max_period as f64,
                "a whole number from 1 to 64",
            );
        }
        let st = &self.stall;
        if !(st.window_s.is_finite() && st.window_s > 0.0) {
            return err(
                OptionField::StallWindow,
                st.window_s,
                "a finite, positive number of seconds",
            );
        }
        if st.switches < MIN_STALL_SWITCHES {
            return err(
                OptionField::StallSwitches,
                st.switches.into(),
                "a whole number, at least 2",
            );
        }
        if !(st.tol.is_finite() && st.tol >= 0.0) {
            return err(OptionField::StallTol, st.tol, "a finite number, at least 0");
        }
        Ok(())
    }

    /// The number of steps a run to the time limit takes.
    pub fn steps(&self) -> f64 {
        (self.until_s / self.dt_s).ceil()
    }
}

/// A transition that fired.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition {
    pub t_s: f64,
    pub edge: EdgeId,
    pub from: BehaviourId,
    pub to: BehaviourId,
}

/// Something the run reports as it goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    Transition(Transition),
    Chattering(ChatterFinding),
    Zeno(ZenoFinding),
    Stall(StallFinding),
    /// The sliding mode started (`ChatterOptions::slide`): the run, in A, reached the surface of
    /// the guard of A → B where both flows push into it; n·f_A and n·f_B there.
    SlideStart {
        t_s: f64,
        behaviours: [BehaviourId; 2],
        edges: [EdgeId; 2],
        normal_components: [f64; 2],
    },
    /// The sliding mode ended.
    SlideEnd(SlideInterval),
    /// A value left its declared range (reported once per name).
    OutOfRange {
        t_s: f64,
        name: String,
        value: Value,
    },
}

/// What a non-finite value is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Culprit {
    /// An expression: an output, guard, invariant, flow, reset, `entry` or initial value.
    Expression(SiteContext),
    /// A variable whose flow is finite but whose integrated value is not (it overflowed over a
    /// step).
    State(VarId),
}

/// Why a run stopped early with an error.
#[derive(Debug, Clone, PartialEq)]
pub enum ExecError {
    /// An output, guard, invariant, flow or reset evaluated to NaN or an infinity, or a state
    /// integrated to one.
    NonFinite {
        t_s: f64,
        behaviour: BehaviourId,
        span: Span,
        culprit: Culprit,
        /// What the expression reads (for a state: its value before the step, its flow there
        /// and its value after), with their values.
        values: Vec<(String, Value)>,
    },
    /// More than `max_jumps` jumps at one instant.
    InstantaneousCycle {
        t_s: f64,
        edges: Vec<EdgeId>,
        cycle: Vec<BehaviourId>,
    },
    /// An invariant failed with no edge enabled.
    Blocked {
        t_s: f64,
        behaviour: BehaviourId,
        span: Span,
    },
    /// Too many events within one step.
    EventFlood { t_s: f64, count: u32 },
    /// The plant refused to sense or to step; `plant` is what it calls itself
    /// ([`Plant::name`]).
    Plant {
        t_s: f64,
        plant: String,
        error: PlantError,
    },
    /// The run's options are outside their ranges ([`Options::check`]); the run did not start.
    Options(OptionError),
    /// The start state does not fit the automaton ([`Executor::from_state`]); the run did not
    /// start.
    Start(StateError),
}

impl From<SetupError> for StateError {
    fn from(e: SetupError) -> StateError {
        match e {
            SetupError::Options(e) => StateError::Options(e),
            SetupError::Ports(e) => StateError::Ports(e),
        }
    }
}

impl From<SetupError> for ExecError {
    fn from(e: SetupError) -> ExecError {
        ExecError::from(StateError::from(e))
    }
}

impl From<StateError> for ExecError {
    fn from(e: StateError) -> ExecError {
        match e {
            StateError::Options(e) => ExecError::Options(e),
            e => ExecError::Start(e),
        }
    }
}

impl ExecError {
    pub fn t_s(&self) -> f64 {
        match self {
            ExecError::NonFinite { t_s, .. }
            | ExecError::InstantaneousCycle { t_s, .. }
            | ExecError::Blocked { t_s, .. }
            | ExecError::EventFlood { t_s, .. }
            | ExecError::Plant { t_s, .. } => *t_s,
            ExecError::Options(_) | ExecError::Start(_) => 0.0,
        }
    }

    /// The error's code.
    pub fn code(&self) -> hexa_diag::Code {
        use hexa_diag::Code;
        match self {
            ExecError::NonFinite { .. } => Code::UndefinedValue,
            ExecError::InstantaneousCycle { .. } => Code::InstantaneousCycle,
            ExecError::Blocked { .. } => Code::Blocked,
            ExecError::EventFlood { .. } => Code::EventFlood,
            ExecError::Plant { .. } => Code::Robot,
            ExecError::Options(_) | ExecError::Start(_) => Code::Options,
        }
    }

    /// A one-paragraph message in the language of the file.
    pub fn message(&self, model: &Model) -> String {
        let bname = |b: &BehaviourId| model.behaviours[b.index()].name.as_str();
        match self {
            ExecError::NonFinite {
                t_s,
                behaviour,
                culprit,
                values,
                ..
            } => {
                let context = match *culprit {
                    Culprit::Expression(site) => site.describe(model),
                    Culprit::State(v) => {
                        let var = &model.vars[v.index()].name;
                        format!(
                            "`{var}`, integrated by `der {var}` in behaviour `{}`,",
                            bname(behaviour)
                        )
                    }
                };
                let vals: Vec<String> = values
                    .iter()
                    .map(|(n, v)| format!("{n} = {}", fmt_value(v)))
                    .collect();
                let b = format!("`{}`", bname(behaviour));
                format!(
                    "{context} is not a finite number at t = {t_s:.6} s{}{}",
                    if context.contains(&b) {
                        String::new()
                    } else {
                        format!(" in behaviour {b}")
                    },
                    if vals.is_empty() {
                        String::new()
                    } else {
                        format!(" (with {})", vals.join(", "))
                    }
                )
            }
            ExecError::InstantaneousCycle { t_s, cycle, .. } => {
                let names: Vec<&str> = cycle.iter().map(bname).collect();
                format!(
                    "instantaneous cycle at t = {t_s:.6} s: {} switch at one instant without end",
                    names.join(" -> ")
                )
            }
            ExecError::Blocked { t_s, behaviour, .. } => format!(
                "blocked at t = {t_s:.6} s: the invariant of `{}` fails and no edge is enabled",
                bname(behaviour)
            ),
            ExecError::EventFlood { t_s, count } => format!(
                "{count} events within one step at t = {t_s:.6} s; the switching does not settle"
            ),
            ExecError::Plant { t_s, plant, error } => {
                format!("{plant} failed at t = {t_s:.6} s: {error}")
            }
            ExecError::Options(e) => e.to_string(),
            ExecError::Start(e) => e.to_string(),
        }
    }
}

/// A sliding interval of a run: behaviours A and B (the run was in A and reached the surface of
/// A → B), the edges A → B and B → A, when it started and ended, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct SlideInterval {
    pub behaviours: [BehaviourId; 2],
    pub edges: [EdgeId; 2],
    pub t_start_s: f64,
    /// The end, s: the run's end time while the run ended sliding.
    pub t_end_s: f64,
    pub exit: SlideExit,
}

impl SlideInterval {
    pub fn duration_s(&self) -> f64 {
        self.t_end_s - self.t_start_s
    }
}

/// How a sliding mode ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SlideExit {
    /// A normal component changed sign: the state left into this behaviour.
    Into(BehaviourId),
    /// Another edge's guard held; it fired.
    Edge(EdgeId),
    /// The run ended while sliding.
    RunEnd,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// The time limit was reached.
    TimeLimit,
    /// A behaviour with no outgoing edges and all outputs and flows zero.
    AtRest(BehaviourId),
    /// The Zeno detector stopped the run at its estimate of the accumulation point.
    Zeno(ZenoFinding),
    /// The chattering detector stopped the run.
    Chattering(ChatterFinding),
    /// The stall detector stopped the run.
    Stall(StallFinding),
    /// The observer asked the run to stop ([`Observer::stop_requested`]), after a whole step.
    Interrupted,
    Error(ExecError),
}

/// What a run did. Its size is fixed at the start (the behaviour sequence, which grows with the
/// switches, is an observer's: [`Sequence`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub end: End,
    pub t_end_s: f64,
    pub steps: u64,
    /// How often each edge fired, by `EdgeId`.
    pub switches: Vec<u64>,
    pub chattering: Vec<ChatterFinding>,
    pub zeno: Option<ZenoFinding>,
    pub stall: Option<StallFinding>,
    pub events: u64,
    /// The sliding intervals (`ChatterOptions::slide`), in order; the one list that grows, once
    /// per interval.
    pub slides: Vec<SlideInterval>,
}

impl Summary {
    /// The summary of a run of `model` that has not taken a step.
    pub fn new(model: &Model) -> Summary {
        Summary {
            end: End::TimeLimit,
            t_end_s: 0.0,
            steps: 0,
            switches: vec![0; model.edges.len()],
            // The chattering detector reports once per run.
            chattering: Vec::with_capacity(1),
            zeno: None,
            stall: None,
            events: 0,
            slides: Vec::new(),
        }
    }
}

/// A state to start a run from, other than the automaton's `initial`: the behaviour, every
/// variable's value, the time, the time in the behaviour, and the plant's state. The behaviour is
/// entered there: its `entry(...)` values are taken at that state; no `initial ... do` reset is
/// applied. The trace's rows then fall on `t_s` plus multiples of `dt`, up to the time limit.
#[derive(Debug, Clone, PartialEq)]
pub struct StartState<S> {
    pub behaviour: BehaviourId,
    /// One value per variable, by `VarId`, of the variable's type.
    pub vars: Vec<Value>,
    /// `t`, s: finite, at least 0.
    pub t_s: f64,
    /// `dwell`, s: finite, at least 0.
    pub dwell_s: f64,
    pub plant: S,
}

/// The plant's port table is not the one the automaton was checked against: the automaton's
/// port ids would name other ports. Each table by what its plant is called.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{automaton}` was checked against the ports of {checked}, and the plant's ports are another table, {plant}'s: check it against its plant's table")]
pub struct PortsMismatch {
    pub automaton: String,
    pub checked: String,
    pub plant: String,
}

/// Why [`Executor::new`] refuses a run: options out of their ranges, or a plant of another
/// port table than the automaton's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    #[error(transparent)]
    Options(#[from] OptionError),
    #[error(transparent)]
    Ports(#[from] PortsMismatch),
}

/// A start state that does not fit the automaton, options out of their ranges, or a plant of
/// another port table than the automaton's: the run cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    #[error(transparent)]
    Options(#[from] OptionError),
    #[error(transparent)]
    Ports(#[from] PortsMismatch),
    #[error("the start state's behaviour #{index} is not one of the automaton's {count}")]
    Behaviour { index: usize, count: usize },
    #[error("the start state has {got} variable values; the automaton has {expected} variables")]
    VarCount { expected: usize, got: usize },
    #[error("the start state gives variable `{name}` a {got}; it is a {expected}")]
    VarType {
        var: VarId,
        name: String,
        expected: hexa_syntax::ast::Type,
        got: hexa_syntax::ast::Type,
    },
    #[error("the start state's t = {} s and dwell = {} s must be finite and at least 0", fmt_real(*t_s), fmt_real(*dwell_s))]
    Time { t_s: f64, dwell_s: f64 },
}

/// The executor: a compiled automaton, its plant and the run's state.
pub struct Executor<'m, P: Plant> {
    model: &'m Model,
    code: &'m Compiled,
    plant: &'m P,
    options: Options,
    frame: Vec<f64>,
    plant_state: P::State,
    /// The plant's state at the end of the interval flowed last (`flow`), not yet committed.
    flowed_state: P::State,
    behaviour: BehaviourId,
    t: f64,
    dwell: f64,
    /// The start time: the trace's rows fall on it plus multiples of `dt`.
    t_start: f64,
    /// Contiguous slots of the variables.
    vars: std::ops::Range<usize>,
    /// The ports the automaton reads, with their frame slots, and which a sensing wrote.
    in_ports: Vec<plant::PortSlot>,
    written: Vec<bool>,
    /// The ports it writes, with their slots in `outputs`: what the current behaviour sends.
    out_ports: Vec<plant::PortSlot>,
    outputs: Vec<f64>,
    /// The edges fired at the current instant (for an instantaneous cycle's report).
    fired: Vec<EdgeId>,
    scratch: Scratch,
    chatter: Chatter,
    zeno: Zeno,
    stall: Stall,
    /// After a detector warned, events are taken at step ends only, which bounds the work.
    sampled: bool,
    summary: Summary,
    /// The inputs, then the variables, with a declared range: the index into
    /// `out_of_range_reported`, the range and the frame slot.
    ranged: Vec<(usize, Range, usize)>,
    out_of_range_reported: Vec<bool>,
    /// The components of the ranged variables, whose path inside a step is interpolated.
    ranged_parts: Vec<RangedPart>,
    /// The initial values, resets or `entry` captures failed: the run ends at once with this.
    start_error: Option<ExecError>,
    /// How the state moves, for Filippov's test (the chattering detector's, and the sliding
    /// mode's).
    dynamics: crate::surface::Dynamics<'m>,
    /// The last switches' states, where the chattering detector tests Filippov's condition.
    switch_states: SwitchStates,
    /// The sliding mode, while the run slides.
    sliding: Option<slide::Sliding>,
    /// The time of the last record (−∞ before the first).
    recorded_t: f64,
    /// The frame is at a state being tried inside an interval (`flow`), not at `t`.
    flowing: bool,
}

#[derive(Default)]
struct Scratch {
    /// The variables at the start of the interval being flowed.
    y0: Vec<f64>,
    /// An RK4 stage.
    y: Vec<f64>,
    k: [Vec<f64>; 4],
    /// The variables at the end of the last flow.
    y_end: Vec<f64>,
    /// Sliding: B's flow at an RK4 stage, and A's and B's outputs at the step's start.
    kb: Vec<f64>,
    out_a: Vec<f64>,
    out_b: Vec<f64>,
    /// The buffers of Filippov's test and of the normal components' germs, sized once.
    surface: crate::surface::Scratch,
    /// Per ranged value (as `Executor::ranged`), the earliest time in the interval just flowed,
    /// from its start, at which its interpolated path is outside its range, if any is.
    excursions: Vec<Option<f64>>,
    /// Whether any of `excursions` is set.
    any_excursion: bool,
}

/// One component of a ranged variable: where it is among the ranged values (`Executor::ranged`),
/// its variable, its offset in the variables' slots, and its bounds.
#[derive(Debug, Clone, Copy)]
struct RangedPart {
    j: usize,
    var: usize,
    component: usize,
    at: usize,
    bounds: [f64; 2],
}

impl<'m, P: Plant> Executor<'m, P> {
    /// Prepares a run from the automaton's `initial`: senses, sets the variables, enters the
    /// initial behaviour at t = 0. Refuses options outside their ranges ([`Options::check`]) and
    /// a plant whose port table is not the one the automaton was checked against (unless it
    /// binds no port: a closed automaton runs with any plant). An
    /// initial value, an `initial … do` reset or an `entry` value that is not finite, or a plant
    /// that cannot sense, is a run that fails at t = 0: [`Executor::run`] then ends at once with
    /// that error, as it would one step later.
    pub fn new(
        model: &'m Model,
        code: &'m Compiled,
        plant: &'m P,
        plant_state: P::State,
        options: Options,
    ) -> Result<Self, SetupError> {
        let mut ex = Executor::prepare(
            model,
            code,
            plant,
            options,
            (code.initial, 0.0, 0.0, plant_state),
        )?;
        ex.start_error = ex
            .sense()
            .and_then(|()| ex.run_code(|c| &c.var_init))
            .and_then(|()| ex.run_code(|c| &c.initial_resets))
            .and_then(|()| ex.run_code(|c| &c.entry_capture))
            .err();
        Ok(ex)
    }

    /// Prepares a run from `start` (the checker's confirming runs start at a witness): senses
    /// there, sets the variables to the state's values and enters its behaviour. Refuses what
    /// [`Executor::new`] refuses and a state that does not fit the automaton ([`StateError`]); a value
    /// that is not finite, an `entry` value that is not, or a plant that cannot sense, is a run
    /// that fails at its start, as in [`Executor::new`].
    pub fn from_state(
        model: &'m Model,
        code: &'m Compiled,
        plant: &'m P,
        start: StartState<P::State>,
        options: Options,
    ) -> Result<Self, StateError> {
        let count = model.behaviours.len();
        if start.behaviour.index() >= count {
            return Err(StateError::Behaviour {
                index: start.behaviour.index(),
                count,
            });
        }
        if start.vars.len() != model.vars.len() {
            return Err(StateError::VarCount {
                expected: model.vars.len(),
                got: start.vars.len(),
            });
        }
        for (i, (v, info)) in start.vars.iter().zip(&model.vars).enumerate() {
            if v.ty() != info.ty {
                return Err(StateError::VarType {
                    var: VarId(i as u32),
                    name: info.name.clone(),
                    expected: info.ty,
                    got: v.ty(),
                });
            }
        }
        let (t, dwell) = (start.t_s, start.dwell_s);
        if !(t.is_finite() && t >= 0.0 && dwell.is_finite() && dwell >= 0.0) {
            return Err(StateError::Time {
                t_s: t,
                dwell_s: dwell,
            });
        }
        let mut ex = Executor::prepare(
            model,
            code,
            plant,
            options,
            (start.behaviour, t, dwell, start.plant),
        )?;
        ex.start_error = ex
            .sense()
            .and_then(|()| ex.set_vars(&start.vars))
            .and_then(|()| ex.run_code(|c| &c.entry_capture))
            .err();
        Ok(ex)
    }

    /// The executor at `behaviour`, `t`, `dwell` and the plant's state, before sensing and the
    /// variables' values.
    fn prepare(
        model: &'m Model,
        code: &'m Compiled,
        plant: &'m P,
        options: Options,
        (behaviour, t, dwell, plant_state): (BehaviourId, f64, f64, P::State),
    ) -> Result<Self, SetupError> {
        options.check()?;
        let table = plant.ports();
        if model.binds_ports() && !(std::ptr::eq(&*model.ports, table) || *model.ports == *table) {
            return Err(SetupError::Ports(PortsMismatch {
                automaton: model.name.clone(),
                checked: model.ports.plant().to_string(),
                plant: table.plant().to_string(),
            }));
        }
        let (vstart, vend) = (
            code.layout.vars.start as usize,
            code.layout.vars.end as usize,
        );
        let n = vend - vstart;
        let (in_ports, out_ports, out_len) = plant::port_slots(model, code);
        let ranged = ranged_values(model, code);
        let mut ex = Executor {
            model,
            code,
            plant,
            options,
            frame: code.frame(),
            plant_state,
            flowed_state: plant_state,
            behaviour,
            t,
            dwell,
            t_start: t,
            vars: vstart..vend,
            written: vec![false; in_ports.len()],
            in_ports,
            out_ports,
            outputs: vec![0.0; out_len],
            // At most `max_jumps` edges fire at one instant, and the one past them.
            fired: Vec::with_capacity(options.max_jumps as usize + 1),
            scratch: Scratch {
                y0: vec![0.0; n],
                y: vec![0.0; n],
                k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
                y_end: vec![0.0; n],
                kb: vec![0.0; n],
                out_a: vec![0.0; out_len],
                out_b: vec![0.0; out_len],
                surface: Default::default(),
                excursions: vec![None; ranged.len()],
                any_excursion: false,
            },
            chatter: Chatter::new(options.chatter, options.dt_s, model),
            zeno: Zeno::new(options.zeno, model),
            stall: Stall::new(
                options.stall,
                model,
                &code.layout,
                plant.position(&plant_state).is_some(),
            ),
            sampled: false,
            summary: Summary::new(model),
            ranged_parts: ranged_parts(model, code, &ranged),
            ranged,
            out_of_range_reported: vec![false; model.inputs.len() + model.vars.len()],
            start_error: None,
            dynamics: crate::surface::Dynamics::of_run(model, code),
            switch_states: SwitchStates::new(TESTED_SWITCHES, code.frame().len()),
            sliding: None,
            recorded_t: f64::NEG_INFINITY,
            flowing: false,
        };
        ex.scratch.surface = ex.dynamics.scratch();
        ex.set_clock();
        Ok(ex)
    }

    /// Sets the variables to `values` (one per variable, of its type); a value that is not
    /// finite is an error, as a non-finite initial value is.
    fn set_vars(&mut self, values: &[Value]) -> Result<(), ExecError> {
        for (i, v) in values.iter().enumerate() {
            let s = self.code.layout.var[i] as usize;
            plant::write_value(&mut self.frame, s, *v);
            let finite = match v {
                Value::Real(x) => x.is_finite(),
                Value::Vec2([x, y]) => x.is_finite() && y.is_finite(),
                Value::Bool(_) => true,
            };
            if !finite {
                let var = &self.model.vars[i];
                return Err(ExecError::NonFinite {
                    t_s: self.t,
                    behaviour: self.behaviour,
                    span: var.init.span,
                    culprit: Culprit::Expression(SiteContext::Init(VarId(i as u32))),
                    values: vec![(var.name.clone(), *v)],
                });
            }
        }
        Ok(())
    }

    pub fn behaviour(&self) -> BehaviourId {
        self.behaviour
    }
    pub fn time_s(&self) -> f64 {
        self.t
    }
    /// The frame's state slots, as the compiled code lays them out (`Compiled::layout`).
    pub fn state_slots(&self) -> &[f64] {
        &self.frame[..self.code.layout.state_len as usize]
    }
    pub fn plant_state(&self) -> &P::State {
        &self.plant_state
    }

    fn set_clock(&mut self) {
        self.frame[self.code.layout.time as usize] = self.t;
        self.frame[self.code.layout.dwell as usize] = self.dwell;
    }

    /// Senses the plant at its current state into the frame's input slots.
    fn sense(&mut self) -> Result<(), ExecError> {
        // A sensing that fails leaves the state (the sensor's memory) as it was.
        let before = self.plant_state;
        self.sense_at(false, self.t)
            .inspect_err(|_| self.plant_state = before)
    }

    /// Senses the plant at its committed state (or, `flowed`, at `flowed_state`), at time
    /// `t_s`, into the frame's input slots: every port the automaton reads must be written.
    fn sense_at(&mut self, flowed: bool, t_s: f64) -> Result<(), ExecError> {
        let plant = &self.plant;
        let state = if flowed {
            &mut self.flowed_state
        } else {
            &mut self.plant_state
        };
        let mut inputs = Inputs::new(
            plant.ports(),
            &self.in_ports,
            &mut self.frame,
            &mut self.written,
        );
        plant
            .sense(state, &mut inputs)
            .and_then(|()| inputs.missing().map_or(Ok(()), Err))
            .map_err(|error| ExecError::Plant {
                t_s,
                plant: plant.name().to_string(),
                error,
            })
    }

    /// The error of a trap: the span of the comparison or check that found it, what the
    /// expression is part of and the values it reads.
    fn trap(&self, trap: vm::Trap) -> ExecError {
        let site = &self.code.sites[trap.site as usize];
        let values = site
            .names
            .iter()
            .map(|nv| match nv {
                NameValue::Slot { name, slot, width } => {
                    let s = *slot as usize;
                    let v = if *width == 2 {
                        Value::Vec2([self.frame[s], self.frame[s + 1]])
                    } else {
                        Value::Real(self.frame[s])
                    };
                    (name.clone(), v)
                }
                NameValue::Const { name, value } => (name.clone(), *value),
            })
            .collect();
        ExecError::NonFinite {
            t_s: self.t,
            behaviour: self.behaviour,
            span: self.code.sites[trap.at as usize].span,
            culprit: Culprit::Expression(site.context),
            values,
        }
    }

    fn run_code(
        &mut self,
        pick: impl Fn(&'m Compiled) -> &'m hexa_core::ir::Code,
    ) -> Result<(), ExecError> {
        let code = pick(self.code);
        code.run_loaded(&mut self.frame).map_err(|t| self.trap(t))
    }

    /// The first enabled edge of the current behaviour at the current frame.
    fn enabled(&mut self) -> Result<Option<EdgeId>, ExecError> {
        let b = &self.code.behaviours[self.behaviour.index()];
        b.guards
            .run_loaded(&mut self.frame)
            .map_err(|t| self.trap(t))?;
        let k = self.frame[b.fired as usize];
        Ok(if k < 0.0 {
            None
        } else {
            Some(b.edges[k as usize])
        })
    }

    fn fire(&mut self, e: EdgeId, obs: &mut impl Observer<P::State>) -> Result<(), Halt> {
        let from = self.behaviour;
        self.switch_states.push(&self.frame, from, e, self.t);
        let edge = &self.code.edges[e.index()];
        edge.resets
            .run_loaded(&mut self.frame)
            .map_err(|t| self.trap(t))?;
        self.behaviour = edge.target;
        self.dwell = 0.0;
        self.set_clock();
        self.run_code(|c| &c.entry_capture)?;
        self.check_resets(e, obs);
        self.summary.switches[e.index()] += 1;
        self.summary.events += 1;
        let tr = Transition {
            t_s: self.t,
            edge: e,
            from,
            to: edge.target,
        };
        obs.event(&Event::Transition(tr.clone()));
        if self.chatter.observe(&tr) {
            let Some(at) = self.sliding_at_a_switch() else {
                self.chatter.rearm(&tr);
                return self.observe_zeno_and_stall(&tr, obs);
            };
            let f = self.chatter.report(&tr, at);
            self.summary.chattering.push(f.clone());
            obs.event(&Event::Chattering(f.clone()));
            match self.options.chatter.action {
                DetectorAction::Stop => return Err(self.stop(End::Chattering(f))),
                DetectorAction::Warn => self.sampled = true,
            }
        }
        self.observe_zeno_and_stall(&tr, obs)
    }

    /// Filippov's condition (`surface::filippov`) at the states of the last switches of the
    /// chattering detector's run of them, most recent first: where it first holds. Allocates
    /// nothing.
    fn sliding_at_a_switch(&mut self) -> Option<SlidingAt> {
        let (dy, sc) = (&self.dynamics, &mut self.scratch.surface);
        let tested = self.chatter.run().min(self.switch_states.len());
        (0..tested).find_map(|j| {
            let (a, e, t_s, frame) = self.switch_states.back(j);
            dy.switch_point(a, e, frame, sc)?;
            let w = surface::filippov_in(dy, self.model, a, e, &sc.point, &mut sc.filippov)?;
            Some(SlidingAt {
                t_s,
                edge: e,
                normal_components: [w.normal_a, w.normal_b],
            })
        })
    }

    fn observe_zeno_and_stall(
        &mut self,
        tr: &Transition,
        obs: &mut impl Observer<P::State>,
    ) -> Result<(), Halt> {
        if let Some(f) = self.zeno.observe(tr) {
            self.summary.zeno = Some(f.clone());
            obs.event(&Event::Zeno(f.clone()));
            match self.options.zeno.action {
                DetectorAction::Stop => return Err(self.stop(End::Zeno(f))),
                DetectorAction::Warn => self.sampled = true,
            }
        }
        let position = self.plant.position(&self.plant_state);
        if let Some(f) = self.stall.observe(tr, &self.frame, position) {
            self.summary.stall = Some(f.clone());
            obs.event(&Event::Stall(f.clone()));
            // Slow switching: a warning needs no bound on the work.
            if self.options.stall.action == DetectorAction::Stop {
                return Err(self.stop(End::Stall(f)));
            }
        }
        Ok(())
    }

    /// Marks the run ended by a detector and unwinds.
    fn stop(&mut self, end: End) -> Halt {
        self.summary.end = end;
        Halt::Detector
    }

    /// The discrete phase at the current instant: fire edges until none is enabled; then the
    /// outputs of the behaviour reached (into `outputs`), and whether it is at rest. One `step`
    /// program does both (the guards, then the flows when no guard holds).
    fn settle(&mut self, obs: &mut impl Observer<P::State>) -> Result<bool, Halt> {
        self.settle_from(obs, false)
    }

    /// [`Executor::settle`]; with `none_enabled`, the caller ran the current behaviour's guards
    /// at this frame and none held, so its outputs alone are computed (the `flows` program)
    /// instead of the guards a second time.
    fn settle_from(
        &mut self,
        obs: &mut impl Observer<P::State>,
        none_enabled: bool,
    ) -> Result<bool, Halt> {
        if none_enabled {
            let b = &self.code.behaviours[self.behaviour.index()];
            b.flows
                .run_loaded(&mut self.frame)
                .map_err(|t| self.trap(t))?;
            return Ok(self.load_outputs(false));
        }
        self.fired.clear();
        let mut jumps = 0u32;
        loop {
            let b = &self.code.behaviours[self.behaviour.index()];
            b.step
                .run_loaded(&mut self.frame)
                .map_err(|t| self.trap(t))?;
            let k = self.frame[b.fired as usize];
            if k < 0.0 {
                return Ok(self.load_outputs(true));
            }
            let e = b.edges[k as usize];
            if self.options.chatter.slide && self.sliding.is_none() && self.try_slide(e, obs)? {
                return Ok(false);
            }
            // `fired` holds at most `max_jumps + 1` edges: its capacity, so it never grows.
            self.fired.push(e);
            if jumps >= self.options.max_jumps {
                return Err(self.cycle_error(&self.fired).into());
            }
            self.fire(e, obs)?;
            jumps += 1;
        }
    }

    fn cycle_error(&self, fired: &[EdgeId]) -> ExecError {
        // The cycle: the shortest repeating tail of the edges fired.
        let n = fired.len();
        let mut period = n;
        for p in 1..=n / 2 {
            if (0..p).all(|i| fired[n - 1 - i] == fired[n - 1 - i - p]) {
                period = p;
                break;
            }
        }
        let edges: Vec<EdgeId> = fired[n - period..].to_vec();
        let mut cycle: Vec<BehaviourId> = edges
            .iter()
            .map(|e| match self.model.edges[e.index()].source {
                Source::Behaviour(b) => b,
                Source::Any => self.behaviour,
            })
            .collect();
        if let Some(last) = edges.last() {
            cycle.push(self.model.edges[last.index()].target);
        }
        ExecError::InstantaneousCycle {
            t_s: self.t,
            edges,
            cycle,
        }
    }

    /// Copies what the current behaviour sends, from the results of its `step` program (with
    /// `step`, else of its `flows` program), into `outputs`; returns whether it is at rest (no
    /// edges out, every output and flow zero).
    fn load_outputs(&mut self, step: bool) -> bool {
        let b = &self.code.behaviours[self.behaviour.index()];
        let (outs, ders) = if step {
            (&b.step_outputs, &b.step_ders)
        } else {
            (&b.outputs, &b.ders)
        };
        let mut zero = true;
        for (out, port) in outs.iter().zip(&self.out_ports) {
            let (s, w, at) = (out.slot as usize, out.width as usize, port.slot as usize);
            let values = &self.frame[s..s + w];
            zero &= values.iter().all(|x| *x == 0.0);
            self.outputs[at..at + w].copy_from_slice(values);
        }
        for d in ders.iter().flatten() {
            let s = d.slot as usize;
            zero &= self.frame[s..s + d.width as usize]
                .iter()
                .all(|x| *x == 0.0);
        }
        zero && b.edges.is_empty()
    }

    /// Evaluates the flows of the current behaviour (sliding: the combination of the two) at
    /// variables `y`, time `t` and `dwell` into RK4 stage `which`.
    fn deriv(&mut self, y: &[f64], t: f64, dwell: f64, which: usize) -> Result<(), ExecError> {
        let Some(sl) = self.sliding else {
            return self.deriv_of(self.behaviour, y, t, dwell, which);
        };
        let ((a, b), alpha) = (sl.pair(), sl.alpha);
        self.deriv_of(b, y, t, dwell, which)?;
        self.scratch.kb.copy_from_slice(&self.scratch.k[which]);
        self.deriv_of(a, y, t, dwell, which)?;
        for (k, kb) in self.scratch.k[which].iter_mut().zip(&self.scratch.kb) {
            *k = alpha * *k + (1.0 - alpha) * kb;
        }
        Ok(())
    }

    /// Evaluates the flows of behaviour `b` at variables `y`, time `t` and `dwell` into RK4
    /// stage `which`.
    fn deriv_of(
        &mut self,
        b: BehaviourId,
        y: &[f64],
        t: f64,
        dwell: f64,
        which: usize,
    ) -> Result<(), ExecError> {
        self.frame[self.vars.clone()].copy_from_slice(y);
        self.frame[self.code.layout.time as usize] = t;
        self.frame[self.code.layout.dwell as usize] = dwell;
        let b = &self.code.behaviours[b.index()];
        b.flows
            .run_loaded(&mut self.frame)
            .map_err(|tr| self.trap(tr))?;
        let vstart = self.vars.start;
        let k = &mut self.scratch.k[which];
        k.iter_mut().for_each(|x| *x = 0.0);
        for (vi, d) in b.ders.iter().enumerate() {
            if let Some(d) = d {
                let at = self.code.layout.var[vi] as usize - vstart;
                for w in 0..d.width as usize {
                    k[at + w] = self.frame[d.slot as usize + w];
                }
            }
        }
        Ok(())
    }

    /// The error for a variable whose integrated value (`scratch.y_end`, element `i`) is not a
    /// finite number at `t1` although its flow was: it overflowed in the step from `t0`.
    fn state_overflow(&self, i: usize, t0: f64, t1: f64) -> ExecError {
        let model = self.model;
        let layout = &self.code.layout;
        let at = i + self.vars.start;
        let width = |v: usize| match model.vars[v].ty {
            hexa_syntax::ast::Type::Vec2 => 2,
            _ => 1,
        };
        let v = (0..model.vars.len())
            .find(|&v| (layout.var[v] as usize..layout.var[v] as usize + width(v)).contains(&at))
            .unwrap_or(0);
        let var = &model.vars[v];
        let first = layout.var[v] as usize - self.vars.start;
        let width = width(v);
        let show = |ys: &[f64]| {
            if width == 2 {
                Value::Vec2([ys[first], ys[first + 1]])
            } else {
                Value::Real(ys[first])
            }
        };
        let b = &model.behaviours[self.behaviour.index()];
        let span = b
            .flows
            .iter()
            .find(|f| f.var.index() == v)
            .map_or(var.span, |f| f.span);
        ExecError::NonFinite {
            t_s: t1,
            behaviour: self.behaviour,
            span,
            culprit: Culprit::State(VarId(v as u32)),
            values: vec![
                (
                    format!("{} at t = {t0:.6} s", var.name),
                    show(&self.scratch.y0),
                ),
                (format!("der {} there", var.name), show(&self.scratch.k[0])),
                (
                    format!("{} at t = {t1:.6} s", var.name),
                    show(&self.scratch.y_end),
                ),
            ],
        }
    }

    /// RK4 from `y0` (at t0, dwell0) over `h` into `scratch.y_end`, with `y` the stages' scratch:
    /// stage k + 1 is evaluated at y0 + c·h·k_k, with c = 1/2, 1/2, 1.
    fn rk4(
        &mut self,
        y0: &[f64],
        y: &mut [f64],
        (t0, dwell0): (f64, f64),
        h: f64,
    ) -> Result<(), ExecError> {
        let stages = [0.5, 0.5, 1.0];
        self.deriv(y0, t0, dwell0, 0)?;
        for (stage, &c_next) in stages.iter().enumerate() {
            for i in 0..y0.len() {
                y[i] = y0[i] + c_next * h * self.scratch.k[stage][i];
            }
            self.deriv(y, t0 + c_next * h, dwell0 + c_next * h, stage + 1)?;
        }
        let k = &self.scratch.k;
        for i in 0..y0.len() {
            let mut y1 = y0[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
            if !y1.is_finite() {
                // Slopes near f64::MAX overflow in the sum: weighted first, they may not.
                let (sixth, third) = (h / 6.0, h / 3.0);
                y1 =
                    y0[i] + (sixth * k[0][i] + third * k[1][i] + third * k[2][i] + sixth * k[3][i]);
            }
            self.scratch.y_end[i] = y1;
        }
        Ok(())
    }

    /// Flows the state `h` seconds from the start-of-interval state (`scratch.y0`, the plant's
    /// state, t0, dwell0) into `scratch.y_end` and the plant's `flowed_state`, leaving the frame
    /// at the end state (sensed), without committing `t` or the plant's state (an interval's
    /// flows all start from it, read in place rather than copied).
    fn flow(&mut self, t0: f64, dwell0: f64, h: f64) -> Result<(), ExecError> {
        if !self.vars.is_empty() {
            let mut y = std::mem::take(&mut self.scratch.y);
            let y0 = std::mem::take(&mut self.scratch.y0);
            let integrated = self.rk4(&y0, &mut y, (t0, dwell0), h);
            // Back in place whether or not it failed: a run that ends here records y0.
            self.scratch.y0 = y0;
            self.scratch.y = y;
            integrated?;
            if let Some(i) = self.scratch.y_end.iter().position(|x| !x.is_finite()) {
                return Err(self.state_overflow(i, t0, t0 + h));
            }
        }
        let outputs = Outputs::new(&self.out_ports, &self.outputs);
        self.plant
            .advance_into(&self.plant_state, h, &outputs, &mut self.flowed_state)
            .map_err(|error| ExecError::Plant {
                t_s: t0 + h,
                plant: self.plant.name().to_string(),
                error,
            })?;
        self.frame[self.vars.clone()].copy_from_slice(&self.scratch.y_end);
        self.frame[self.code.layout.time as usize] = t0 + h;
        self.frame[self.code.layout.dwell as usize] = dwell0 + h;
        self.sense_at(true, t0 + h)
    }

    /// Runs to the end, handing records and events to `obs`.
    pub fn run(mut self, obs: &mut impl Observer<P::State>) -> Summary {
        if let Some(e) = self.start_error.take() {
            self.summary.end = End::Error(e);
            return self.summary;
        }
        let end = self.run_inner(obs);
        match end {
            Ok(end) => self.summary.end = end,
            Err(Halt::Detector) => self.record_end(obs),
            Err(Halt::Error(e)) => {
                self.record_end(obs);
                self.summary.end = End::Error(e);
            }
        }
        self.zeno_first(obs);
        if let Some(sl) = self.sliding.take() {
            let (a, b) = sl.pair();
            let interval = SlideInterval {
                behaviours: [a, b],
                edges: sl.edges(),
                t_start_s: sl.t_start(),
                t_end_s: self.t,
                exit: SlideExit::RunEnd,
            };
            obs.event(&Event::SlideEnd(interval.clone()));
            self.summary.slides.push(interval);
        }
        self.summary.t_end_s = self.t;
        self.summary
    }

    /// A run that ended by an error or the stall detector before the accumulation time of
    /// switching that the Zeno detector has evidence for ([`Zeno::accumulating`]; a step of
    /// slack after it) ends as Zeno there, with the other end noted, when the Zeno detector
    /// stops runs. Chattering is not overridden: where both flows push into the surface the
    /// run slides, it does not accumulate.
    fn zeno_first(&mut self, obs: &mut impl Observer<P::State>) {
        if self.options.zeno.action != DetectorAction::Stop {
            return;
        }
        let t_s = match &self.summary.end {
            End::Error(ExecError::Options(_) | ExecError::Start(_)) => return,
            End::Error(e) => e.t_s(),
            End::Stall(f) => f.to_t_s,
            _ => return,
        };
        let within = self.options.dt_s;
        if let Some(f) = self.zeno.accumulating(&self.summary.end, t_s, within) {
            self.summary.zeno = Some(f.clone());
            obs.event(&Event::Zeno(f.clone()));
            self.summary.end = End::Zeno(f);
        }
    }

    /// A run that ends inside a step (an error or a detector between grid points) records its
    /// last state: the one at the end's instant, or, for an end while flowing an interval, the
    /// state the interval starts from (the frame goes back to it), if that is later than the
    /// last record.
    fn record_end(&mut self, obs: &mut impl Observer<P::State>) {
        if self.t <= self.recorded_t {
            return;
        }
        if self.flowing {
            self.frame[self.vars.clone()].copy_from_slice(&self.scratch.y0);
            self.set_clock();
            if self.sense().is_err() {
                return;
            }
        }
        self.record(obs);
    }

    fn record(&mut self, obs: &mut impl Observer<P::State>) {
        self.recorded_t = self.t;
        self.check_ranges(obs);
        let position = self.plant.position(&self.plant_state);
        self.stall.watch(self.t, &self.frame, position);
        obs.record(&Record::new(
            (self.t, self.dwell),
            (self.behaviour, self.sliding.map(|s| s.pair().1)),
            &self.plant_state,
            Outputs::new(&self.out_ports, &self.outputs),
            &self.frame[..self.code.layout.state_len as usize],
            self.model,
            self.code,
        ));
    }

    /// The name of ranged value `k` (an index into `out_of_range_reported`: the inputs, then
    /// the variables).
    fn range_name(&self, k: usize) -> &'m str {
        let model = self.model;
        match k.checked_sub(model.inputs.len()) {
            None => &model.inputs[k].name,
            Some(v) => &model.vars[v].name,
        }
    }

    /// The value in `slot` of the frame, of `range`'s shape, and whether it is inside the range.
    fn range_value(&self, range: Range, slot: usize) -> (bool, Value) {
        match range {
            Range::Real { lo, hi } => {
                let x = self.frame[slot];
                (x >= lo && x <= hi, Value::Real(x))
            }
            Range::Vec2 { x, y } => {
                let (a, b) = (self.frame[slot], self.frame[slot + 1]);
                (
                    a >= x[0] && a <= x[1] && b >= y[0] && b <= y[1],
                    Value::Vec2([a, b]),
                )
            }
        }
    }

    /// Whether a value not reported yet is out of its range at the frame.
    fn any_out_of_range(&self) -> bool {
        self.ranged.iter().any(|&(k, range, slot)| {
            !self.out_of_range_reported[k] && !self.range_value(range, slot).0
        })
    }

    /// Reports value `k` out of its range at `t_s` with `value` (once per value).
    fn report_range(
        &mut self,
        k: usize,
        name: &str,
        t_s: f64,
        value: Value,
        obs: &mut impl Observer<P::State>,
    ) {
        self.out_of_range_reported[k] = true;
        obs.event(&Event::OutOfRange {
            t_s,
            name: name.to_string(),
            value,
        });
    }

    /// Reports the values not reported yet that are out of their ranges at the frame, at `t`.
    fn check_ranges(&mut self, obs: &mut impl Observer<P::State>) {
        if !self.any_out_of_range() {
            return;
        }
        for j in 0..self.ranged.len() {
            let (k, range, slot) = self.ranged[j];
            let (inside, value) = self.range_value(range, slot);
            if !self.out_of_range_reported[k] && !inside {
                self.report_range(k, self.range_name(k), self.t, value, obs);
            }
        }
    }

    /// After edge `e`'s resets: a variable it resets to a value out of its range is reported at
    /// the jump, with the value the reset gave.
    fn check_resets(&mut self, e: EdgeId, obs: &mut impl Observer<P::State>) {
        let model = self.model;
        for reset in &model.edges[e.index()].resets {
            let (i, var) = (reset.var.index(), &model.vars[reset.var.index()]);
            let k = model.inputs.len() + i;
            let Some(range) = var.range else { continue };
            if self.out_of_range_reported[k] {
                continue;
            }
            let (inside, value) = self.range_value(range, self.code.layout.var[i] as usize);
            if !inside {
                self.report_range(k, &var.name, self.t, value, obs);
            }
        }
    }

    /// After an interval of `h` flowed in the current behaviour (or sliding, in the pair's
    /// combination with the weight the interval flowed with), from
    /// `scratch.y0` to `scratch.y_end` with the frame at its end: the ranged variables, in range
    /// at both ends and not reported yet, whose interpolated path leaves their ranges inside it
    /// ([`excursion::excursion`], on the values and flows at the ends), into
    /// `scratch.excursions`. The flows at the end are the behaviour's `flows` program run there
    /// (as the next step's first RK4 stage is; sliding, the combination's slope there), only
    /// when some such variable's RK4 stages were
    /// not all equal (a path they all agree on is a line). A flow that cannot be evaluated at
    /// the end (a state past the guard that protects it) leaves the interval unchecked so.
    fn find_excursions(&mut self, h: f64) {
        let sc = &mut self.scratch;
        if sc.any_excursion {
            sc.excursions.fill(None);
            sc.any_excursion = false;
        }
        if self.ranged_parts.is_empty() {
            return;
        }
        let code = self.code;
        let b = &code.behaviours[self.behaviour.index()];
        // Sliding, the flow is the pair's combination: a variable moves where either flows it.
        let pair = self.sliding.map(|s| s.pair());
        let flowed = |var: usize| match pair {
            Some((a, bb)) => [a, bb]
                .iter()
                .any(|x| code.behaviours[x.index()].ders[var].is_some()),
            None => b.ders[var].is_some(),
        };
        let candidate = |p: &RangedPart, sc: &Scratch, reported: &[bool], k: usize| {
            let i = p.at;
            let inside = |y: f64| y >= p.bounds[0] && y <= p.bounds[1];
            !reported[k]
                && flowed(p.var)
                && sc.k[1..].iter().any(|stage| stage[i] != sc.k[0][i])
                && inside(sc.y0[i])
                && inside(sc.y_end[i])
        };
        let (ranged, reported) = (&self.ranged, &self.out_of_range_reported);
        if !(self.ranged_parts.iter()).any(|p| candidate(p, &self.scratch, reported, ranged[p.j].0))
        {
            return;
        }
        if pair.is_some() {
            // The combination's slope at the end, into the last RK4 stage (spent by now).
            let y = std::mem::take(&mut self.scratch.y_end);
            let l = &code.layout;
            let (t, dwell) = (self.frame[l.time as usize], self.frame[l.dwell as usize]);
            let ok = self.deriv(&y, t, dwell, 3).is_ok();
            self.scratch.y_end = y;
            if !ok {
                return;
            }
        } else if b.flows.run_loaded(&mut self.frame).is_err() {
            return;
        }
        let (ranged, reported) = (&self.ranged, &self.out_of_range_reported);
        let sc = &mut self.scratch;
        for p in &self.ranged_parts {
            if !candidate(p, sc, reported, ranged[p.j].0) {
                continue;
            }
            let end = match b.ders[p.var] {
                _ if pair.is_some() => sc.k[3][p.at],
                Some(der) => self.frame[der.slot as usize + p.component],
                None => continue,
            };
            let ends = excursion::Ends {
                y: [sc.y0[p.at], sc.y_end[p.at]],
                f: [sc.k[0][p.at], end],
            };
            if let Some(s) = excursion::excursion(ends, h, p.bounds) {
                let t = s * h;
                let e = &mut sc.excursions[p.j];
                *e = Some(e.map_or(t, |u| u.min(t)));
                sc.any_excursion = true;
            }
        }
    }

    /// The values out of their ranges at the end of an interval flowed from `t0` (the frame, at
    /// `t0 + h`, not committed), or at `t0 + hint` (a state before the interval's event at which
    /// the event's location found a value out of its range: one that left it and came back
    /// inside the interval), or at the time of its excursion (`scratch.excursions`: where its
    /// interpolated path is out, and the state flowed there is): each is reported where it left
    /// its range, located by bisection as a guard's event is, re-flowing from the interval's
    /// start, with its value there. At an
    /// event located at `t0 + h` (`event_lo`: the last time before it at which no guard held),
    /// a value still in range at `event_lo` left it only in the location's last bracket: that
    /// is the location's overshoot, not reported (the jump's resets are checked on their own).
    /// Leaves the frame at `t0 + h`. Nothing is flowed again unless a value is out of range.
    fn locate_ranges(
        &mut self,
        (t0, dwell0, h): (f64, f64, f64),
        (event_lo, hint): (Option<f64>, Option<f64>),
        obs: &mut impl Observer<P::State>,
    ) -> Result<(), ExecError> {
        if hint.is_none() && !self.scratch.any_excursion && !self.any_out_of_range() {
            return Ok(());
        }
        // Where the frame is, as a time from t0.
        let mut at = h;
        for j in 0..self.ranged.len() {
            let (k, range, slot) = self.ranged[j];
            let name = self.range_name(k);
            if self.out_of_range_reported[k] {
                continue;
            }
            // One in the location's last bracket is its overshoot, as a value out at its end is.
            let excursion =
                (self.scratch.excursions[j]).filter(|&m| event_lo.is_none_or(|lo| m < lo));
            let located = self.locate_range(
                (t0, dwell0, h),
                &mut at,
                (range, slot),
                (event_lo, hint, excursion),
            );
            match located {
                Ok(None) => {}
                Ok(Some((t, value))) => self.report_range(k, name, t0 + t, value, obs),
                // A state between that cannot be reached (the plant refuses it): reported at the
                // interval's end, as the run reached it.
                Err(_) => {
                    self.flow(t0, dwell0, h)?;
                    at = h;
                    let (inside, value) = self.range_value(range, slot);
                    if !inside {
                        self.report_range(k, name, t0 + h, value, obs);
                    }
                }
            }
        }
        if at != h {
            self.flow(t0, dwell0, h)?;
        }
        Ok(())
    }

    /// Where one value (`range`, `slot`) left its range in the interval of
    /// [`Executor::locate_ranges`], as a time from `t0`, and its value there; `None` when it did
    /// not, or only in an event's overshoot. `at` is where the frame is, kept up to date. The
    /// hints (the event location's and the value's excursion) are tried earliest first; one at
    /// which the state flowed is in range is no evidence, and the interval's end decides then.
    fn locate_range(
        &mut self,
        (t0, dwell0, h): (f64, f64, f64),
        at: &mut f64,
        (range, slot): (Range, usize),
        (event_lo, hint, excursion): (Option<f64>, Option<f64>, Option<f64>),
    ) -> Result<Option<(f64, Value)>, ExecError> {
        let mut go = |ex: &mut Self, to: f64| -> Result<(bool, Value), ExecError> {
            if *at != to {
                ex.flow(t0, dwell0, to)?;
                *at = to;
            }
            Ok(ex.range_value(range, slot))
        };
        let hints = match (hint, excursion) {
            (Some(a), Some(b)) if b < a => [Some(b), Some(a)],
            (a, b) => [a, b],
        };
        let mut out_at = None;
        for m in hints.into_iter().flatten() {
            if !go(self, m)?.0 {
                out_at = Some(m);
                break;
            }
        }
        // The earliest time known to be out of range.
        let mut hi = match out_at {
            Some(m) => m,
            None => {
                if go(self, h)?.0 {
                    return Ok(None);
                }
                match event_lo {
                    // The whole interval is the location's last bracket.
                    Some(lo) if lo <= 0.0 => return Ok(None),
                    Some(lo) if go(self, lo)?.0 => return Ok(None),
                    Some(lo) => lo,
                    None => h,
                }
            }
        };
        let mut lo = 0.0;
        while hi - lo > self.options.event_tol_s {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if go(self, mid)?.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (_, value) = go(self, hi)?;
        Ok(Some((hi, value)))
    }

    /// Adds the events since `before` to the step's count; too many are an event flood.
    fn count_events(&self, events_in_step: &mut u32, before: u64) -> Result<(), ExecError> {
        *events_in_step += (self.summary.events - before) as u32;
        if *events_in_step > self.options.max_events_per_step {
            return Err(ExecError::EventFlood {
                t_s: self.t,
                count: *events_in_step,
            });
        }
        Ok(())
    }

    /// The start of an interval to flow: `t` and `dwell`, with the variables kept in
    /// `scratch.y0` (and the plant's state in place until the interval's end is committed).
    fn interval_start(&mut self) -> (f64, f64) {
        self.scratch
            .y0
            .copy_from_slice(&self.frame[self.vars.clone()]);
        self.flowing = true;
        (self.t, self.dwell)
    }

    fn run_inner(&mut self, obs: &mut impl Observer<P::State>) -> Result<End, Halt> {
        let dt = self.options.dt_s;
        let until = self.options.until_s;
        let tol = self.options.event_tol_s;
        let mut step: u64 = 0;
        let mut at_rest = self.settle(obs)?;
        self.record(obs);
        loop {
            if at_rest {
                return Ok(End::AtRest(self.behaviour));
            }
            let t_next = (self.t_start + (step + 1) as f64 * dt).min(until);
            if self.t >= until - TIME_SLACK_S {
                return Ok(End::TimeLimit);
            }
            let mut events_in_step = 0u32;
            // Flow to the next grid point, splitting the interval at located events.
            while self.t < t_next - TIME_SLACK_S {
                if self.sliding.is_some() {
                    let before = self.summary.events;
                    at_rest = self.slide_step(t_next, obs)?;
                    self.count_events(&mut events_in_step, before)?;
                    if at_rest {
                        break;
                    }
                    continue;
                }
                let h = t_next - self.t;
                let (t0, dwell0) = self.interval_start();
                self.flow(t0, dwell0, h)?;
                let mut h_hi = h;
                // Whether the guards ran at the interval's end and none held: then `settle`
                // needs only the outputs (the state does not change until it runs).
                let mut none_enabled = false;
                // The last time before the interval's end at which no guard held, when the
                // interval ends at a located event.
                let mut event_lo = None;
                // A state before it at which a value was out of its range.
                let mut range_hint = None;
                if !self.sampled && self.enabled()?.is_some() {
                    // Locate the crossing: no guard holds at lo, one holds at hi.
                    let mut lo = 0.0;
                    while h_hi - lo > tol {
                        let mid = 0.5 * (lo + h_hi);
                        if mid <= lo || mid >= h_hi {
                            // lo and h_hi are neighbouring numbers: located as far as f64 goes.
                            break;
                        }
                        self.flow(t0, dwell0, mid)?;
                        if self.enabled()?.is_some() {
                            h_hi = mid;
                        } else {
                            lo = mid;
                            if range_hint.is_none() && self.any_out_of_range() {
                                range_hint = Some(mid);
                            }
                        }
                    }
                    // Leave the frame (and `flowed_state`) at the located state.
                    self.flow(t0, dwell0, h_hi)?;
                    event_lo = Some(lo);
                } else {
                    none_enabled = !self.sampled;
                }
                self.find_excursions(h_hi);
                // It leaves the frame and `flowed_state` at `h_hi`, as it found them.
                self.locate_ranges((t0, dwell0, h_hi), (event_lo, range_hint), obs)?;
                self.plant_state = self.flowed_state;
                self.t = t0 + h_hi;
                self.dwell = dwell0 + h_hi;
                self.set_clock();
                self.flowing = false;
                // Invariants at the new state: a failure with no edge enabled blocks.
                let b = &self.code.behaviours[self.behaviour.index()];
                b.invariant
                    .run_loaded(&mut self.frame)
                    .map_err(|t| self.trap(t))?;
                let holds = self.frame[b.holds as usize] != 0.0;
                let before = self.summary.events;
                if !holds && (none_enabled || self.enabled()?.is_none()) {
                    let span = self.model.behaviours[self.behaviour.index()]
                        .invariants
                        .first()
                        .map_or(Span::default(), |i| i.span);
                    return Err(ExecError::Blocked {
                        t_s: self.t,
                        behaviour: self.behaviour,
                        span,
                    }
                    .into());
                }
                at_rest = self.settle_from(obs, none_enabled)?;
                self.count_events(&mut events_in_step, before)?;
                if at_rest {
                    break;
                }
            }
            step += 1;
            self.t = t_next.max(self.t);
            self.summary.steps = step;
            self.record(obs);
            if obs.stop_requested() {
                return Ok(End::Interrupted);
            }
        }
    }
}

/// The inputs, then the variables, with a declared range: each one's index among them all
/// (inputs first), its range and its frame slot.
fn ranged_values(model: &Model, code: &Compiled) -> Vec<(usize, Range, usize)> {
    let layout = &code.layout;
    let inputs = (model.inputs.iter().enumerate()).map(|(i, x)| (i, x.range, layout.input[i]));
    let vars = (model.vars.iter().enumerate())
        .map(|(i, x)| (model.inputs.len() + i, x.range, layout.var[i]));
    inputs
        .chain(vars)
        .filter_map(|(k, range, slot)| Some((k, range?, slot as usize)))
        .collect()
}

/// The components of the ranged variables among `ranged` (as [`ranged_values`] lists them).
fn ranged_parts(
    model: &Model,
    code: &Compiled,
    ranged: &[(usize, Range, usize)],
) -> Vec<RangedPart> {
    let vars = code.layout.vars.start as usize;
    let mut parts = Vec::new();
    for (j, &(k, range, slot)) in ranged.iter().enumerate() {
        let Some(var) = k.checked_sub(model.inputs.len()) else {
            continue;
        };
        let part = |component: usize, bounds: [f64; 2]| RangedPart {
            j,
            var,
            component,
            at: slot - vars + component,
            bounds,
        };
        match range {
            Range::Real { lo, hi } => parts.push(part(0, [lo, hi])),
            Range::Vec2 { x, y } => parts.extend([part(0, x), part(1, y)]),
        }
    }
    parts
}

/// Why the inner loop unwinds: an error, or a detector that ended the run (the end is in the
/// summary already).
#[derive(Debug)]
enum Halt {
    Error(ExecError),
    Detector,
}

impl From<ExecError> for Halt {
    fn from(e: ExecError) -> Halt {
        Halt::Error(e)
    }
}

pub fn fmt_value(v: &Value) -> String {
    match v {
        Value::Real(x) => fmt_real(*x),
        Value::Bool(b) => format!("{b}"),
        Value::Vec2([x, y]) => format!("[{}, {}]", fmt_real(*x), fmt_real(*y)),
    }
}

/// A quantity for people: `decimals` places, or, when that would be very long or show nothing
/// (at least 10⁶, or below half a unit of the last place), four significant digits with an
/// exponent (`1.406e9`, not `1405914209`; `3.200e-7`, not `0.0000`).
pub fn fmt_quantity(x: f64, decimals: usize) -> String {
    let a = x.abs();
    if !x.is_finite() || a == 0.0 || (a < 1e6 && a >= 0.5 * 10f64.powi(-(decimals as i32))) {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// A number for a message: the shortest text that reads back as `x`, with an exponent when it
/// is very large or very small (`1e308`, not 309 digits).
pub fn fmt_real(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}
