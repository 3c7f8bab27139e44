//! What a checker finding rests on, as data: how it stands, the witness, the certificate, and the
//! record of a search that is no finding. Text is made from these only when a diagnostic is
//! rendered (`notes` for people, the `standing`, `witness` and `certificate` fields of the JSON).
//!
//! **Invariant:** nothing here is parsed back from text: tests, `--deny` filters and the JSON read
//! the fields.

use super::Code;
use crate::{Span, Value};
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;
use std::fmt;

/// How a finding of the analysis, or a search, stands. Front-end findings have none: they follow
/// from the language's rules, not from a search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Standing {
    /// Proved over the whole domain: every value a run can take (declared ranges, else every
    /// finite number), by interval arithmetic with outward rounding.
    Proved,
    /// Rests on a witness: a point checked with the exact machine.
    Witnessed,
    /// The search found nothing either way within its budget.
    Undecided,
    /// Holds inside the sample boxes (the declared ranges, or the defaults where none is
    /// declared), but was not proved for every value a run can take: no proof.
    Sampled,
    /// Proved over the declared ranges, but some of them the file can break (`range-broken`:
    /// a reset or a flow can take the variable outside), and not proved without them: no
    /// proof until the ranges are kept. Open, as `Sampled` is.
    Assumed,
}

impl Standing {
    /// The stable string of `--format json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Standing::Proved => "proved",
            Standing::Witnessed => "witnessed",
            Standing::Undecided => "undecided-within-budget",
            Standing::Sampled => "rests-on-sampled-ranges",
            Standing::Assumed => "proved-if-the-declared-ranges-hold",
        }
    }

    /// The words of the human output.
    pub fn describe(self) -> &'static str {
        match self {
            Standing::Proved => "proved",
            Standing::Witnessed => "witnessed",
            Standing::Undecided => "not decided within the budget",
            Standing::Sampled => "not proved: it rests on the sampled ranges",
            Standing::Assumed => {
                "proved only if the declared ranges hold, which the file can break"
            }
        }
    }

    /// Proved or witnessed: the question has an answer.
    pub fn is_decided(self) -> bool {
        matches!(self, Standing::Proved | Standing::Witnessed)
    }
}

impl Serialize for Standing {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

/// A point at which a finding happens: the state and inputs, where and when, what the flows do
/// there, and the run of the executor started from it.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Witness {
    /// The behaviour the automaton is in at the point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub behaviour: Option<String>,
    /// For `overlapping-edges`: the later edge whose guard holds there too (`a -> c`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub edge: Option<String>,
    /// `t` at the point, s: the time of a run, or the value of `t` where a guard reads it.
    #[serde(rename = "t", skip_serializing_if = "Option::is_none")]
    pub t_s: Option<f64>,
    /// `dwell` at the point, s, where a guard reads it.
    #[serde(rename = "dwell", skip_serializing_if = "Option::is_none")]
    pub dwell_s: Option<f64>,
    /// The inputs and variables by name, in declaration order.
    #[serde(rename = "values", serialize_with = "values_map")]
    pub state: Vec<(String, Value)>,
    /// `chattering`: the component of each behaviour's flow along the surface's unit normal
    /// n = ∇s/|∇s| over the moving state, by behaviour.
    #[serde(skip_serializing_if = "Vec::is_empty", serialize_with = "numbers_map")]
    pub normal_components: Vec<(String, f64)>,
    /// `chattering` into a corner: the two switching surfaces that meet at the point, and
    /// each behaviour's flow along their unit normals.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub corner: Option<Corner>,
    /// `thin-fat-guard`: how far one step moves the compared quantity.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band_step: Option<BandStep>,
    /// `zeno`: where the switching times accumulate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accumulation: Option<Accumulation>,
    /// The executor's run from the point, where one confirms the finding.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run: Option<Confirmation>,
}

/// `chattering`: where the switching surfaces of several behaviours meet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Corner {
    /// The edges whose guards' surfaces meet there (`a -> b`, `b -> c`).
    pub surfaces: Vec<String>,
    /// Per behaviour, its flow's components along the surfaces' unit normals n₁, n₂ (over the
    /// moving state), in the order of `surfaces`.
    #[serde(serialize_with = "vectors_map")]
    pub normal_components: Vec<(String, Vec<f64>)>,
}

/// `thin-fat-guard`: one step of `dt_s` at `rate_per_s` against a band `band` wide.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BandStep {
    /// |d(a − b)/dt| at the witness, per second.
    pub rate_per_s: f64,
    /// The step, s.
    pub dt_s: f64,
    /// The band's width, 2·`within`.
    pub band: f64,
}

/// `zeno`: the accumulation point estimated from the durations of the run's rounds of the cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Accumulation {
    /// The estimated accumulation time, s.
    pub t_s: f64,
    /// Each round of the cycle's duration over the one before.
    pub ratio: f64,
    /// Switches per round (1: each interval between switches over the one before).
    pub period: u32,
}

/// The executor's run from a witness.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Confirmation {
    /// Confirming runs were turned off.
    Off,
    /// A run was made.
    Run(RunResult),
}

/// How a confirming run went.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult {
    /// Whether the run shows what the finding says.
    pub confirmed: bool,
    /// How the run ended.
    pub end: RunEnd,
    /// Switches: the detector's count where one fired, else the run's transitions.
    pub switches: u64,
    /// `chattering`: the time the counted switches took, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window_s: Option<f64>,
    /// `zeno`: the time of the last switch the detector saw, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub last_switch_t_s: Option<f64>,
    /// When the run ended, s.
    pub t_end_s: f64,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunEnd {
    TimeLimit,
    AtRest,
    Zeno,
    Chattering,
    /// The stall detector stopped it.
    Stall,
    /// The observer asked the run to stop.
    Interrupted,
    /// An error of the executor, by its code.
    Error(Code),
}

impl RunEnd {
    /// The stable string of `--format json`: `time-limit`, `at-rest`, `zeno`, `chattering`,
    /// `stall`, `interrupted`, or the error's code.
    pub fn as_str(self) -> &'static str {
        match self {
            RunEnd::TimeLimit => "time-limit",
            RunEnd::AtRest => "at-rest",
            RunEnd::Zeno => "zeno",
            RunEnd::Chattering => "chattering",
            RunEnd::Stall => "stall",
            RunEnd::Interrupted => "interrupted",
            RunEnd::Error(c) => c.as_str(),
        }
    }

    fn describe(self) -> String {
        match self {
            RunEnd::TimeLimit => "its time limit".into(),
            RunEnd::AtRest => "the automaton at rest".into(),
            RunEnd::Zeno => "the Zeno detector".into(),
            RunEnd::Chattering => "the chattering detector".into(),
            RunEnd::Stall => "the stall detector".into(),
            RunEnd::Interrupted => "an interruption".into(),
            RunEnd::Error(c) => format!("the error `{c}`"),
        }
    }
}

impl Serialize for RunEnd {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> serde::Deserialize<'de> for RunEnd {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<RunEnd, D::Error> {
        let s = String::deserialize(d)?;
        let plain = [
            RunEnd::TimeLimit,
            RunEnd::AtRest,
            RunEnd::Zeno,
            RunEnd::Chattering,
            RunEnd::Stall,
            RunEnd::Interrupted,
        ];
        match plain.into_iter().find(|e| e.as_str() == s) {
            Some(e) => Ok(e),
            None => s
                .parse()
                .map(RunEnd::Error)
                .map_err(serde::de::Error::custom),
        }
    }
}

/// A proof that something cannot happen, with the numbers it rests on.
///
/// What each rests on (every domain is the declared ranges the file keeps, `range-broken`, and
/// every finite number elsewhere):
/// - `NonZeno` by `Timer`: a proof over the domain that the guard is false for dwell < τ, τ on a
///   grid of the horizon (not a number of the float range);
/// - by `Hysteresis`: the gap at entry and the rate across the band, both bounded over the reals
///   (a slot without a range is unbounded there, so a rate that grows with it bounds nothing and
///   gives no certificate);
/// - by `Clock`: the reset's constant, the rate over the reals as for `Hysteresis`, and a proof
///   that the guard is false until the clock has travelled D;
/// - `BandHolds`: a rate over the domain whose step must be below the band (a rate of the float
///   range fails that, it cannot pass it);
/// - `Cut`, `CycleTakesTime` and `NoSliding`: truths and signs over the domain, no magnitude; a
///   run's values are finite floats, and a value that overflows stops it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Certificate {
    /// Not Zeno: every round of `cycle` (behaviour names, the first repeated at the end) takes
    /// at least `min_round_s`, so at most T/`min_round_s` switches happen in T s.
    NonZeno {
        cycle: Vec<String>,
        min_round_s: f64,
        dwell: DwellBound,
    },
    /// Not Zeno: `cycle` goes round once at most. Right after `entry` fires, a comparison of the
    /// guard of `edge` has the truth the guard cannot hold with, and wherever `behaviour` flows
    /// near that comparison's surface its flow moves it only away from the other truth: the
    /// cycle is never left by `edge` after that entry.
    OnceAtMost {
        cycle: Vec<String>,
        entry: String,
        edge: String,
        behaviour: String,
    },
    /// Not Zeno: `cycle` goes round once at most, by cases on `variable`, which no edge of the
    /// cycle sets and no behaviour of it moves: over each case's part of its domain, the
    /// argument of `OnceAtMost` for the case's edges.
    OnceAtMostByCases {
        cycle: Vec<String>,
        variable: String,
        cases: Vec<OnceCase>,
    },
    /// No `thin-fat-guard`: one step of `dt_s` moves the compared quantity at most `max_step`,
    /// less than the band's width `band`.
    BandHolds { band: f64, max_step: f64, dt_s: f64 },
    /// `unreachable-behaviour`: every path from `initial` to the behaviour takes one of `edges`,
    /// and each of them is proved dead or shadowed where it is tried.
    Cut { edges: Vec<String> },
    /// No `chattering` between `behaviours` (A, B): wherever the guard of an edge of `edges`
    /// (A → B) and one back can both switch with `dwell` near 0, every comparison of one of the
    /// two guards on its surface is moved by both flows one way (or not at all), or, where it
    /// is the whole guard, is never turned by the flows the ways a sliding turns it (true by the
    /// flow that leaves by the guard, false by the other), so no run slides there.
    /// `surfaces`: the comparisons of those guards.
    NoSliding {
        behaviours: Vec<String>,
        edges: Vec<String>,
        surfaces: usize,
    },
    /// No `instantaneous-cycle`: right after `first` fires (and then the edges `between`, in
    /// turn, at the same instant), the guard of `next` cannot hold, so a round of `cycle` takes
    /// time.
    CycleTakesTime {
        cycle: Vec<String>,
        first: String,
        between: Vec<String>,
        next: String,
    },
}

/// One case of [`Certificate::OnceAtMostByCases`]: while the variable lies in `[lo, hi]`, right
/// after `entry` fires `behaviour` is never left by `edge`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OnceCase {
    pub lo: f64,
    pub hi: f64,
    pub entry: String,
    pub edge: String,
    pub behaviour: String,
}

/// Why a behaviour of a cycle is left no sooner than some time after it is entered.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum DwellBound {
    /// The guard of `edge` is proved false while `dwell` is below the bound.
    Timer { edge: String },
    /// Right after `entry`, each comparison of the guard of `edge` is at least `gap` from its
    /// surface, and while `behaviour` flows across that band it moves at most `rate_per_s`.
    Hysteresis {
        entry: String,
        edge: String,
        behaviour: String,
        gap: f64,
        rate_per_s: f64,
    },
    /// A clock: `reset` sets `variable` to `value`, no other edge of the cycle sets it, every
    /// behaviour of the cycle moves it one way at most `rate_per_s`, and the guard of `edge`
    /// is proved false until it has travelled `travel` from `value`.
    Clock {
        variable: String,
        reset: String,
        value: f64,
        edge: String,
        travel: f64,
        rate_per_s: f64,
    },
}

/// A search of the analysis whose outcome is no finding: a certificate (proved), a priority
/// overlap of an `any` edge (witnessed), or a question left open (undecided within the budget,
/// or resting on the sampled ranges). `hexa check --explain CODE FILE` lists those of a code.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Search {
    pub code: Code,
    /// Where in the file the question is (an edge, a guard, an expression).
    #[serde(skip)]
    pub span: Span,
    pub standing: Standing,
    /// What was searched, as a clause: "the guard of `a -> b` cannot hold in `a`",
    /// "`on` ⇄ `off`: no sliding point found among 32 sampled surface points per comparison".
    pub subject: String,
    /// For `Sampled`: the slots read whose range was sampled from defaults, not declared; for
    /// `Assumed`: the declared ranges it rests on that the file can break.
    pub sampled: Vec<SampledRange>,
    /// `null` where there is none, as `certificate`.
    pub witness: Option<Witness>,
    pub certificate: Option<Certificate>,
}

impl Search {
    pub fn new(code: Code, span: Span, standing: Standing, subject: impl Into<String>) -> Search {
        Search {
            code,
            span,
            standing,
            subject: subject.into(),
            sampled: Vec::new(),
            witness: None,
            certificate: None,
        }
    }

    pub fn with_sampled(mut self, ranges: Vec<SampledRange>) -> Search {
        self.sampled = ranges;
        self
    }

    pub fn with_witness(mut self, w: Witness) -> Search {
        self.witness = Some(w);
        self
    }

    pub fn with_certificate(mut self, c: Certificate) -> Search {
        self.certificate = Some(c);
        self
    }

    /// The search as an error finding, for `hexa check --deny undecided`: at its place, with its
    /// standing (undecided, or resting on the sampled ranges) and how to decide it.
    pub fn denied(&self) -> super::Diagnostic {
        let basis = match self.standing {
            Standing::Sampled => "no proof covers every value a run can take",
            Standing::Assumed => "the proof rests on declared ranges the file can break",
            _ => "neither a proof nor a witness was found within the budget",
        };
        super::Diagnostic::error(self.code, self.span, self.to_string())
            .with_label("not decided")
            .with_note("`--deny undecided` makes a search that is not decided an error")
            .with_standing(self.standing, basis)
            .with_help(
                "give the search more effort (`--budget N`, `--time-budget T`), declare the ranges the automaton keeps to (`in [lo, hi]`), or change the automaton so that the question is decided",
            )
    }
}

/// A state slot's sample range (`p.x in [-10, 10]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledRange {
    pub name: String,
    pub lo: f64,
    pub hi: f64,
}

/// A number for messages: short, but exact enough to reproduce.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.4e}")
    }
}

fn fmt_value(v: Value) -> String {
    match v {
        Value::Real(x) => fmt_num(x),
        Value::Vec2([x, y]) => format!("[{}, {}]", fmt_num(x), fmt_num(y)),
        Value::Bool(b) => b.to_string(),
    }
}

fn values_map<S: Serializer>(values: &[(String, Value)], s: S) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_map(Some(values.len()))?;
    for (name, v) in values {
        m.serialize_entry(name, v)?;
    }
    m.end()
}

fn vectors_map<S: Serializer>(values: &[(String, Vec<f64>)], s: S) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_map(Some(values.len()))?;
    for (name, v) in values {
        m.serialize_entry(name, v)?;
    }
    m.end()
}

fn numbers_map<S: Serializer>(values: &[(String, f64)], s: S) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_map(Some(values.len()))?;
    for (name, v) in values {
        m.serialize_entry(name, v)?;
    }
    m.end()
}

impl Witness {
    /// The state as `name = value` pairs: `p = [1, 2], sensed = true`.
    pub fn state_text(&self) -> String {
        let mut parts: Vec<String> = self
            .state
            .iter()
            .map(|(n, v)| format!("{n} = {}", fmt_value(*v)))
            .collect();
        if let Some(t) = self.t_s {
            parts.push(format!("t = {}", fmt_num(t)));
        }
        if let Some(d) = self.dwell_s {
            parts.push(format!("dwell = {}", fmt_num(d)));
        }
        parts.join(", ")
    }

    /// The witness's notes, as the human output and the JSON `notes` show them.
    pub fn notes(&self) -> Vec<String> {
        let mut head = String::from(if self.accumulation.is_some() {
            "state near the accumulation point"
        } else {
            "witness"
        });
        if let Some(e) = &self.edge {
            head.push_str(&format!(" for `{e}`"));
        }
        if let Some(b) = &self.behaviour {
            head.push_str(&format!(" in `{b}`"));
        }
        let mut notes = vec![format!("{head}: {}", self.state_text())];
        if !self.normal_components.is_empty() {
            let parts: Vec<String> = self
                .normal_components
                .iter()
                .map(|(b, v)| format!("n·f_{b} = {}", fmt_num(*v)))
                .collect();
            notes.push(format!(
                "normal components (n = ∇s/|∇s| over the moving state): {}",
                parts.join(", ")
            ));
        }
        if let Some(c) = &self.corner {
            let surfaces: Vec<String> = c.surfaces.iter().map(|e| format!("`{e}`")).collect();
            let parts: Vec<String> = c
                .normal_components
                .iter()
                .map(|(b, v)| {
                    let v: Vec<String> = v.iter().map(|x| fmt_num(*x)).collect();
                    format!("f_{b}: ({})", v.join(", "))
                })
                .collect();
            notes.push(format!(
                "the surfaces of {} meet here; each flow along their unit normals (over the moving state): {}",
                surfaces.join(" and "),
                parts.join(", ")
            ));
        }
        if let Some(s) = &self.band_step {
            notes.push(format!(
                "one step of {} s moves the compared quantity {} (at {} per second), the band is {} wide",
                fmt_num(s.dt_s),
                fmt_num(s.rate_per_s * s.dt_s),
                fmt_num(s.rate_per_s),
                fmt_num(s.band)
            ));
        }
        if let Some(r) = &self.run {
            notes.push(r.to_string());
        }
        notes
    }
}

impl fmt::Display for Confirmation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = match self {
            Confirmation::Off => return f.write_str("not confirmed: confirming runs are off"),
            Confirmation::Run(r) => r,
        };
        match (r.confirmed, r.end) {
            (true, RunEnd::Chattering) => write!(
                f,
                "confirmed: {} switches in {} s (the executor, started at the witness, stopped at its chattering detector)",
                r.switches,
                fmt_num(r.window_s.unwrap_or(0.0))
            ),
            (true, RunEnd::Zeno) => write!(
                f,
                "confirmed: the executor's Zeno detector fired after {} switches, the last at t = {} s",
                r.switches,
                fmt_num(r.last_switch_t_s.unwrap_or(r.t_end_s))
            ),
            (true, end) => write!(
                f,
                "confirmed: the executor, started at the witness, stops with `{}` at t = {} s",
                end.as_str(),
                fmt_num(r.t_end_s)
            ),
            (false, end) => write!(
                f,
                "could not confirm: the run from the witness ended with {} at t = {} s after {} switches",
                end.describe(),
                fmt_num(r.t_end_s),
                r.switches
            ),
        }
    }
}

impl fmt::Display for Certificate {
    /// The certificate as a clause after what it is about (the cycle, the band).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Certificate::NonZeno {
                min_round_s, dwell, ..
            } => {
                let why = match dwell {
                    DwellBound::Timer { edge } => format!(
                        "the guard of `{edge}` is proved false while dwell < {} s",
                        fmt_num(*min_round_s)
                    ),
                    DwellBound::Hysteresis {
                        entry,
                        edge,
                        behaviour,
                        gap,
                        rate_per_s,
                    } => format!(
                        "right after `{entry}`, each comparison of the guard of `{edge}` is at least {} from its surface, and crossing that band the flow of `{behaviour}` moves it at most {} per second",
                        fmt_num(*gap),
                        fmt_num(*rate_per_s)
                    ),
                    DwellBound::Clock {
                        variable,
                        reset,
                        value,
                        edge,
                        travel,
                        rate_per_s,
                    } => format!(
                        "`{reset}` sets `{variable}` to {}, the guard of `{edge}` is proved false until it has moved {} from there, and the cycle's flows move it one way at most {} per second",
                        fmt_num(*value),
                        fmt_num(*travel),
                        fmt_num(*rate_per_s)
                    ),
                };
                write!(
                    f,
                    "non-Zeno certificate: every round takes at least {} s ({why}), so at most T/{} switches happen in T s",
                    fmt_num(*min_round_s),
                    fmt_num(*min_round_s)
                )
            }
            Certificate::OnceAtMost {
                entry,
                edge,
                behaviour,
                ..
            } => write!(
                f,
                "non-Zeno certificate: the cycle goes round once at most (right after `{entry}` fires, the guard of `{edge}` needs a comparison to change that the flow of `{behaviour}` moves only away from its other truth, so `{edge}` never fires after that entry)"
            ),
            Certificate::OnceAtMostByCases {
                variable, cases, ..
            } => {
                write!(
                    f,
                    "non-Zeno certificate: the cycle goes round once at most, by cases on `{variable}`, which the cycle neither sets nor moves:"
                )?;
                for (i, c) in cases.iter().enumerate() {
                    write!(
                        f,
                        "{} for {variable} in [{}, {}], right after `{}` fires, the guard of `{}` needs a comparison to change that the flow of `{}` moves only away from its other truth",
                        if i == 0 { "" } else { ";" },
                        fmt_num(c.lo),
                        fmt_num(c.hi),
                        c.entry,
                        c.edge,
                        c.behaviour
                    )?;
                }
                Ok(())
            }
            Certificate::BandHolds {
                band,
                max_step,
                dt_s,
            } => write!(
                f,
                "{} wide, and one step of {} s moves it at most {}",
                fmt_num(*band),
                fmt_num(*dt_s),
                fmt_num(*max_step)
            ),
            Certificate::Cut { edges } => {
                let names: Vec<String> = edges.iter().map(|e| format!("`{e}`")).collect();
                let (which, each) = if names.len() == 1 {
                    ("", "which is")
                } else {
                    ("one of ", "each")
                };
                write!(
                    f,
                    "every path to it takes {which}{}, {each} proved never to fire from the behaviours a run reaches",
                    names.join(", ")
                )
            }
            Certificate::NoSliding {
                behaviours,
                edges,
                surfaces,
            } => {
                let names: Vec<String> = edges.iter().map(|e| format!("`{e}`")).collect();
                let (a, b) = (&behaviours[0], &behaviours[1]);
                write!(
                    f,
                    "no sliding point: wherever {} and an edge back can both switch with dwell near 0, every comparison of one of the two guards that is on its surface there is moved by the flows of `{a}` and `{b}` one way (or not at all), so a run crosses each surface at most once instead of sliding on it, or is a whole guard that the flow leaving by it never turns true or the other flow never turns false there, or the guard back cannot hold where a comparison of the first is on its surface, or no one share of the time in `{a}` holds a comparison of each guard on its surface (the switching then accumulates, as Zeno, and does not slide) ({} of `{a} -> {b}`)",
                    names.join(" or "),
                    if *surfaces == 1 {
                        "1 comparison".to_string()
                    } else {
                        format!("{surfaces} comparisons")
                    }
                )
            }
            Certificate::CycleTakesTime {
                first,
                between,
                next,
                ..
            } => {
                write!(f, "a round takes time: right after `{first}` fires")?;
                if !between.is_empty() {
                    let then: Vec<String> = between.iter().map(|e| format!("`{e}`")).collect();
                    write!(f, " and then {}", then.join(", "))?;
                }
                write!(f, ", the guard of `{next}` cannot hold")
            }
        }
    }
}

impl fmt::Display for Search {
    /// One line: what was searched, what it rests on, and how it stands in brackets.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.subject)?;
        if let Some(c) = &self.certificate {
            write!(f, ": {c}")?;
        }
        if let Some(w) = &self.witness {
            write!(f, ", e.g. at {}", w.state_text())?;
        }
        let ranges = || -> String {
            let r: Vec<String> = (self.sampled.iter())
                .map(|r| format!("{} in [{}, {}]", r.name, fmt_num(r.lo), fmt_num(r.hi)))
                .collect();
            r.join(", ")
        };
        match self.standing {
            Standing::Sampled => write!(
                f,
                " with {} (the sampled ranges), but that is not proved for every value a run can take; declare the ranges (`in [lo, hi]`) if they bound the automaton",
                ranges()
            )?,
            Standing::Assumed => write!(
                f,
                " with {} (declared ranges), but the file can take them outside (`range-broken`), and without them it is not proved",
                ranges()
            )?,
            _ => {}
        }
        write!(f, " [{}]", self.standing.describe())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn witness() -> Witness {
        Witness {
            behaviour: Some("a".into()),
            state: vec![
                ("p".into(), Value::Vec2([1.0, -2.5])),
                ("x".into(), Value::Real(0.25)),
                ("sensed".into(), Value::Bool(true)),
            ],
            ..Witness::default()
        }
    }

    #[test]
    fn a_witness_renders_its_state_and_serialises_it_by_name() {
        let w = witness();
        assert_eq!(
            w.notes(),
            ["witness in `a`: p = [1, -2.5], x = 0.25, sensed = true"]
        );
        let j = serde_json::to_value(&w).unwrap();
        assert_eq!(
            j,
            serde_json::json!({"behaviour": "a", "values": {"p": [1.0, -2.5], "x": 0.25, "sensed": true}})
        );
    }

    #[test]
    fn a_sampled_search_names_its_ranges_and_its_standing() {
        let s = Search {
            code: Code::DeadEdge,
            span: Span::new(0, 1),
            standing: Standing::Sampled,
            subject: "the guard of `a -> b` cannot hold in `a`".into(),
            sampled: vec![SampledRange {
                name: "x".into(),
                lo: -100.0,
                hi: 100.0,
            }],
            witness: None,
            certificate: None,
        };
        let t = s.to_string();
        assert!(
            t.starts_with("the guard of `a -> b` cannot hold in `a` with x in [-100, 100]"),
            "{t}"
        );
        assert!(
            t.ends_with("[not proved: it rests on the sampled ranges]"),
            "{t}"
        );
        let j = serde_json::to_value(&s).unwrap();
        assert_eq!(j["standing"], "rests-on-sampled-ranges");
        assert_eq!(j["code"], "dead-edge");
        assert_eq!(j["sampled"][0]["lo"], -100.0);
    }

    #[test]
    fn standings_have_distinct_strings() {
        let all = [
            Standing::Proved,
            Standing::Witnessed,
            Standing::Undecided,
            Standing::Sampled,
            Standing::Assumed,
        ];
        for (i, s) in all.iter().enumerate() {
            assert!(all[..i].iter().all(|o| o.as_str() != s.as_str()));
            assert_eq!(s.is_decided(), i < 2);
        }
    }
}
