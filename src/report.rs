//! What a run did, as one value: [`RunReport`], built once from the executor's [`Summary`], the
//! behaviour sequence, the detectors' findings, the robot's statistics and the run's
//! configuration. `hexa run` renders it as its summary, in words and as JSON (serde), both from
//! the value, so that the two cannot disagree; the JSON reads back into the same value. Also the
//! lines of `hexa run --events` ([`RunEvent`]) and the JSON of a run refused before it starts
//! ([`Refused`]). `docs/json.md` lists the shapes, and a test holds the list to these types.
//! No I/O: the caller measures the wall and CPU time ([`Timing`]) and writes the text.

use hexa_core::sema::model::{BehaviourId, Model, Source, Value};
use hexa_diag::finding::RunEnd;
use hexa_diag::Code;
use hexa_exec::{End, Event, Observer, Record, Sequence, SlideExit, SlideInterval, Summary};
use hexa_sim::config::{Config, Origin};
use hexa_sim::stats::Stats;
use serde::{Deserialize, Serialize};

/// How a run ended, in words.
pub fn end_text(m: &Model, end: &End) -> String {
    match end {
        End::TimeLimit => "time limit".into(),
        End::AtRest(b) => format!("arrived: at rest in `{}`", behaviour(m, *b)),
        End::Zeno(z) => format!(
            "zeno: stopped at t = {} s, accumulation at t ≈ {} s{}",
            hexa_exec::fmt_quantity(z.last_t_s, 6),
            hexa_exec::fmt_quantity(z.accumulation_t_s, 6),
            z.instead_of
                .as_deref()
                .map_or(String::new(), |first| format!(
                    " (the run ended first there: {})",
                    end_text(m, first)
                ))
        ),
        End::Chattering(c) => format!("chattering: stopped ({})", c.describe(m)),
        End::Stall(f) => format!("stall: stopped ({})", f.describe(m)),
        End::Interrupted => "interrupted".into(),
        End::Error(e) => format!("error[{}]: {}", e.code(), e.message(m)),
    }
}

/// What a detector event says, in words (`None` for a transition and the sliding mode's
/// events).
pub fn finding_text(m: &Model, e: &Event) -> Option<String> {
    match e {
        Event::Transition(_) | Event::SlideStart { .. } | Event::SlideEnd(_) => None,
        Event::Chattering(f) => Some(f.describe(m)),
        Event::Zeno(z) => Some(z.describe(m)),
        Event::Stall(f) => Some(f.describe(m)),
        Event::OutOfRange { t_s, name, value } => Some(format!(
            "`{name}` = {} left its declared range at t = {t_s:.6} s",
            hexa_exec::fmt_value(value)
        )),
    }
}

/// A sliding mode's name, `a|b`.
pub fn mode_name(m: &Model, behaviours: [BehaviourId; 2]) -> String {
    let [a, b] = behaviours;
    format!("{}|{}", behaviour(m, a), behaviour(m, b))
}

/// How a sliding mode ended, in words.
pub fn exit_text(m: &Model, exit: SlideExit) -> String {
    match exit {
        SlideExit::Into(b) => format!("left into `{}`", behaviour(m, b)),
        SlideExit::Edge(e) => format!("`{}` fired", m.edge_label(e)),
        SlideExit::RunEnd => "the run ended sliding".into(),
    }
}

fn behaviour(m: &Model, b: BehaviourId) -> &str {
    &m.behaviours[b.index()].name
}

/// The detectors' findings of a run, in words, in the order they came: an observer to run
/// beside the others. A value that left its declared range is a warning (`warning: …`).
pub struct Findings<'a> {
    model: &'a Model,
    pub found: Vec<String>,
}

impl<'a> Findings<'a> {
    pub fn new(model: &'a Model) -> Findings<'a> {
        Findings {
            model,
            found: Vec::new(),
        }
    }
}

impl<S> Observer<S> for Findings<'_> {
    fn record(&mut self, _: &Record<'_, S>) {}
    fn event(&mut self, e: &Event) {
        if let Some(text) = finding_text(self.model, e) {
            let warning = matches!(e, Event::OutOfRange { .. });
            self.found.push(if warning {
                format!("warning: {text}")
            } else {
                text
            });
        }
    }
}

/// A run's summary: how it ended, what it did, what the detectors found, the robot's
/// statistics, the configuration it ran with, and (where the caller measured it) its time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// The automaton's name.
    pub automaton: String,
    pub end: EndReport,
    /// When the run ended, s.
    #[serde(rename = "t_end")]
    pub t_end_s: f64,
    pub steps: u64,
    /// The modes entered, in order: the behaviours, and a sliding mode `a|b` from where the
    /// run slides to where it leaves; of a run that entered more than `exec::SEQUENCE_HEAD` +
    /// `exec::SEQUENCE_TAIL`, the first and the last, `sequence_omitted` left out between them.
    pub sequence: Vec<Entered>,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub sequence_omitted: u64,
    /// Every edge's switches, in file order; in JSON an object keyed by the edge's label.
    #[serde(with = "by_label")]
    pub switches: Vec<EdgeSwitches>,
    /// The events the run reported (transitions and findings).
    pub events: u64,
    /// The detectors' findings, in words ([`Findings`]).
    pub findings: Vec<String>,
    /// The error a run ended on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<ErrorReport>,
    /// A robot run's statistics (their fields are the summary's own).
    #[serde(flatten)]
    pub robot: Option<RobotReport>,
    pub slides: Vec<SlideReport>,
    /// A robot run's noise, where it has some.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseReport>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<ConfigReport>,
    /// The command's time, where the caller measured it (its fields are the summary's own).
    #[serde(flatten)]
    pub timing: Option<Timing>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EndReport {
    /// `time-limit`, `at-rest`, `zeno`, `chattering`, `stall`, `interrupted` or an error's code,
    /// as in `hexa check`'s confirming runs.
    pub kind: RunEnd,
    /// The behaviour the run ended in.
    pub behaviour: String,
    /// When, s (an error's own time).
    pub t_s: f64,
    /// The words of the summary ([`end_text`]).
    pub message: String,
    /// `zeno`: the estimated accumulation time, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accumulation_t_s: Option<f64>,
    /// `zeno`: the last switch the detector saw, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub last_switch_t_s: Option<f64>,
}

/// A mode the run entered, and when, s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entered {
    pub behaviour: String,
    pub t_s: f64,
}

/// How often one edge fired: its index in the file, its label (`a -> b`, `a -> b (2nd)` where
/// edges join the same two behaviours), its ends (`any` for an `any` edge).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EdgeSwitches {
    pub edge: usize,
    #[serde(skip)]
    pub label: String,
    pub source: String,
    pub target: String,
    pub count: u64,
}

/// The error a run ended on: its code and message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorReport {
    pub code: Code,
    pub message: String,
}

/// What a robot run did (`hexa_sim::stats::Stats`), and whether it reached the goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotReport {
    /// The CoG's path, m.
    pub path_length_m: f64,
    /// The reference point's and the CoG's least distance to an obstacle, m (`None`: the world
    /// has no obstacle).
    pub closest_reference_m: Option<f64>,
    pub closest_cog_m: Option<f64>,
    /// The lowest static stability margin, m.
    pub lowest_margin_m: Option<f64>,
    /// The fastest joint's rate, rad/s (0 without one).
    pub fastest_joint_radps: f64,
    pub fastest_joint: Option<JointReport>,
    /// The steps whose (v, ω) the gait limited.
    pub limited_steps: u64,
    /// The CoG's pose at the end (global frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_pose: Option<PoseReport>,
    /// The reference point's distance to the goal at the end, m.
    pub goal_distance_m: Option<f64>,
    /// The scenario's `goal_radius`, m, and whether the run ended within it (`None` without
    /// one: nothing to judge arrival by).
    pub goal_radius_m: Option<f64>,
    pub goal_reached: Option<bool>,
}

/// The fastest joint of a run: which, its rate and when.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointReport {
    /// The leg, 1 to 6.
    pub leg: usize,
    pub joint: Joint,
    pub rate_radps: f64,
    pub t_s: f64,
}

/// A leg's joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Joint {
    /// α, the coxa.
    Alpha,
    /// β, the femur.
    Beta,
    /// γ, the tibia.
    Gamma,
}

impl Joint {
    /// The joint's letter: α, β or γ.
    pub fn symbol(self) -> &'static str {
        match self {
            Joint::Alpha => "α",
            Joint::Beta => "β",
            Joint::Gamma => "γ",
        }
    }
}

/// A pose in the global frame: the CoG, m, and the heading from the Y axis, rad.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseReport {
    pub x_m: f64,
    pub y_m: f64,
    pub theta_rad: f64,
}

/// A sliding interval: the mode `a|b`, from and to, s, and how it ended, in words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlideReport {
    pub mode: String,
    #[serde(rename = "from_t")]
    pub from_t_s: f64,
    #[serde(rename = "to_t")]
    pub to_t_s: f64,
    pub duration_s: f64,
    pub exit: String,
}

/// The noise on what the robot perceives, and where it came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseReport {
    pub obstacle_sigma_m: f64,
    pub miss_probability: f64,
    pub reference_sigma_m: f64,
    pub seed: u64,
    pub origin: OriginReport,
}

/// The configuration a run had, each setting with where it came from (`hexa_sim::config`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConfigReport {
    pub dt_s: SettingReport,
    pub until_s: SettingReport,
    /// The parameter overrides applied, the scenario's first.
    pub params: Vec<ParamReport>,
}

/// A setting's value and where it came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SettingReport {
    pub value: f64,
    pub origin: OriginReport,
}

/// A parameter override: the parameter, its value and where it came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamReport {
    pub name: String,
    pub value: Value,
    pub origin: OriginReport,
}

/// Where a setting came from: hexa's default, the command line (the option as given), the
/// scenario (the entry's line and column), or a study file (its key, line and column).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum OriginReport {
    Default,
    CommandLine {
        option: String,
    },
    Scenario {
        line: usize,
        column: usize,
    },
    Study {
        key: String,
        line: usize,
        column: usize,
    },
}

impl From<&Origin> for OriginReport {
    fn from(o: &Origin) -> OriginReport {
        match o {
            Origin::Default => OriginReport::Default,
            Origin::CommandLine(option) => OriginReport::CommandLine {
                option: option.clone(),
            },
            Origin::Scenario { line, column, .. } => OriginReport::Scenario {
                line: *line,
                column: *column,
            },
            Origin::Study {
                key, line, column, ..
            } => OriginReport::Study {
                key: key.clone(),
                line: *line,
                column: *column,
            },
        }
    }
}

/// The time a command took, as its caller measured it: the wall time from its start until its
/// files were closed, the CPU time the process used meanwhile (every thread; `None` where the
/// system does not say), and the wall time's phases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    pub wall_s: f64,
    pub cpu_s: Option<f64>,
    /// The run's steps over the wall time.
    pub steps_per_s: f64,
    pub phases: Phases,
}

/// Where a command's wall time went, s, one phase after the other: up to the run's start
/// (reading, checking, compiling, creating the files), the run, and after it (the plots drawn,
/// the trace drained, the files put in place).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Phases {
    pub setup_s: f64,
    pub run_s: f64,
    pub files_s: f64,
}

impl Timing {
    /// The timing of a command of `steps` steps that took `wall_s` (s) and `cpu_s` of CPU
    /// time, in `phases`.
    pub fn new(steps: u64, wall_s: f64, cpu_s: Option<f64>, phases: Phases) -> Timing {
        Timing {
            wall_s,
            cpu_s,
            steps_per_s: steps as f64 / wall_s.max(1e-9),
            phases,
        }
    }
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// `Some(x)` where `x` is finite.
fn finite(x: f64) -> Option<f64> {
    Some(x).filter(|x| x.is_finite())
}

impl RunReport {
    /// The report of a run of `m`: its summary, the modes it `entered` (`exec::Sequence`) and
    /// the detectors' `findings` ([`Findings`]).
    pub fn new(m: &Model, s: &Summary, entered: &Sequence, findings: &[String]) -> RunReport {
        let last = entered.last().map_or(BehaviourId(0), |(m, _)| m.behaviour);
        let mut end = EndReport {
            kind: hexa_check::confirm::run_end(&s.end),
            behaviour: behaviour(m, last).to_string(),
            t_s: s.t_end_s,
            message: end_text(m, &s.end),
            accumulation_t_s: None,
            last_switch_t_s: None,
        };
        let mut error = None;
        match &s.end {
            End::Zeno(z) => {
                end.accumulation_t_s = Some(z.accumulation_t_s);
                end.last_switch_t_s = Some(z.last_t_s);
            }
            End::Error(e) => {
                end.t_s = e.t_s();
                error = Some(ErrorReport {
                    code: e.code(),
                    message: e.message(m),
                });
            }
            _ => {}
        }
        let switches = (s.switches.iter().enumerate())
            .map(|(i, &count)| {
                let edge = &m.edges[i];
                EdgeSwitches {
                    edge: i,
                    label: m.edge_label(hexa_core::sema::model::EdgeId(i as u32)),
                    source: match edge.source {
                        Source::Any => "any".to_string(),
                        Source::Behaviour(b) => behaviour(m, b).to_string(),
                    },
                    target: behaviour(m, edge.target).to_string(),
                    count,
                }
            })
            .collect();
        let slides = (s.slides.iter())
            .map(|sl: &SlideInterval| SlideReport {
                mode: mode_name(m, sl.behaviours),
                from_t_s: sl.t_start_s,
                to_t_s: sl.t_end_s,
                duration_s: sl.duration_s(),
                exit: exit_text(m, sl.exit),
            })
            .collect();
        RunReport {
            automaton: m.name.clone(),
            end,
            t_end_s: s.t_end_s,
            steps: s.steps,
            sequence: (entered.head().iter().chain(entered.tail()))
                .map(|(mode, t_s)| Entered {
                    behaviour: mode.name(m),
                    t_s: *t_s,
                })
                .collect(),
            sequence_omitted: entered.omitted(),
            switches,
            events: s.events,
            findings: findings.to_vec(),
            error,
            robot: None,
            slides,
            noise: None,
            config: None,
            timing: None,
        }
    }

    /// With a robot run's statistics, judged against the scenario's `goal_radius_m`.
    pub fn with_robot(mut self, st: &Stats, goal_radius_m: Option<f64>) -> RunReport {
        let fastest = st.fastest_joint.map(|f| JointReport {
            leg: f.leg + 1,
            joint: match f.joint {
                0 => Joint::Alpha,
                1 => Joint::Beta,
                _ => Joint::Gamma,
            },
            rate_radps: f.rate_radps,
            t_s: f.t_s,
        });
        let goal_distance_m = st.goal_distance_m.and_then(finite);
        self.robot = Some(RobotReport {
            path_length_m: st.path_length_m,
            closest_reference_m: finite(st.closest_reference_m),
            closest_cog_m: finite(st.closest_cog_m),
            lowest_margin_m: finite(st.lowest_margin_m),
            fastest_joint_radps: fastest.map_or(0.0, |f| f.rate_radps),
            fastest_joint: fastest,
            limited_steps: st.limited_steps,
            final_pose: st.final_pose.map(|p| PoseReport {
                x_m: p.x_m,
                y_m: p.y_m,
                theta_rad: p.theta_rad,
            }),
            goal_distance_m,
            goal_radius_m,
            goal_reached: goal_radius_m.zip(goal_distance_m).map(|(r, d)| d <= r),
        });
        self
    }

    /// With the configuration the run had; a robot run's noise where it has some.
    pub fn with_config(mut self, config: &Config) -> RunReport {
        self.config = Some(ConfigReport {
            dt_s: SettingReport {
                value: config.dt.value,
                origin: (&config.dt.origin).into(),
            },
            until_s: SettingReport {
                value: config.until.value,
                origin: (&config.until.origin).into(),
            },
            params: (config.params.iter())
                .map(|p| ParamReport {
                    name: p.name.clone(),
                    value: p.value,
                    origin: (&p.origin).into(),
                })
                .collect(),
        });
        let n = config.noise.value;
        self.noise = (config.robot_scenario().is_some() && !n.is_none()).then(|| NoiseReport {
            obstacle_sigma_m: n.obstacle_sigma_m,
            miss_probability: n.miss_probability,
            reference_sigma_m: n.reference_sigma_m,
            seed: n.seed,
            origin: (&config.noise.origin).into(),
        });
        self
    }

    /// With the command's time.
    pub fn with_timing(mut self, timing: Timing) -> RunReport {
        self.timing = Some(timing);
        self
    }
}

/// The switches as an object keyed by the edges' labels (read back in file order).
mod by_label {
    use super::EdgeSwitches;
    use serde::ser::SerializeMap;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(switches: &[EdgeSwitches], s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(switches.len()))?;
        for e in switches {
            map.serialize_entry(&e.label, e)?;
        }
        map.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<EdgeSwitches>, D::Error> {
        let map = std::collections::BTreeMap::<String, EdgeSwitches>::deserialize(d)?;
        let mut switches: Vec<EdgeSwitches> = (map.into_iter())
            .map(|(label, e)| EdgeSwitches { label, ..e })
            .collect();
        switches.sort_by_key(|e| e.edge);
        Ok(switches)
    }
}

/// One line of `hexa run --events`, told apart by `event`: a transition (its edge and the
/// guard's text), a detector's finding, the sliding mode's start and end, a value out of its
/// declared range, and last the run's end or its error. Times `t` in s.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "kebab-case")]
pub enum RunEvent {
    Transition {
        t: f64,
        edge: String,
        from: String,
        to: String,
        guard: String,
    },
    Chattering {
        t: f64,
        message: String,
        behaviours: Vec<String>,
        edges: Vec<String>,
        count: u32,
        rate_per_s: f64,
        /// The edge at whose switch Filippov's condition held, and n·f of its two behaviours'
        /// flows there.
        surface: String,
        normal_components: [f64; 2],
    },
    Zeno {
        t: f64,
        message: String,
        accumulation_t: f64,
        ratio: f64,
        period: u32,
        events: u32,
    },
    Stall {
        t: f64,
        message: String,
        behaviours: Vec<String>,
        edges: Vec<String>,
        from_t: f64,
        switches: u32,
    },
    SlideStart {
        t: f64,
        mode: String,
        edges: Vec<String>,
        normal_components: [f64; 2],
    },
    SlideEnd {
        t: f64,
        mode: String,
        from_t: f64,
        duration_s: f64,
        exit: String,
    },
    OutOfRange {
        t: f64,
        name: String,
        message: String,
    },
    Error {
        t: f64,
        code: Code,
        message: String,
    },
    End {
        t: f64,
        reason: String,
    },
}

impl RunEvent {
    /// The line of event `e` of a run of `m`, whose text is `src` (for the guards' text).
    pub fn new(m: &Model, src: &str, e: &Event) -> RunEvent {
        let names = |bs: &[BehaviourId]| bs.iter().map(|b| behaviour(m, *b).to_string()).collect();
        let labels =
            |es: &[hexa_core::sema::model::EdgeId]| es.iter().map(|e| m.edge_label(*e)).collect();
        let message = || finding_text(m, e).unwrap_or_default();
        match e {
            Event::Transition(tr) => {
                let guard = &m.edges[tr.edge.index()].guard;
                RunEvent::Transition {
                    t: tr.t_s,
                    edge: m.edge_label(tr.edge),
                    from: behaviour(m, tr.from).to_string(),
                    to: behaviour(m, tr.to).to_string(),
                    guard: src.get(guard.span.range()).unwrap_or("").to_string(),
                }
            }
            Event::Chattering(f) => RunEvent::Chattering {
                t: f.first_t_s,
                message: message(),
                behaviours: names(&f.behaviours),
                edges: labels(&f.edges),
                count: f.count,
                rate_per_s: f.rate_per_s,
                surface: m.edge_label(f.surface),
                normal_components: f.normal_components,
            },
            Event::Zeno(z) => RunEvent::Zeno {
                t: z.last_t_s,
                message: message(),
                accumulation_t: z.accumulation_t_s,
                ratio: z.ratio,
                period: z.period,
                events: z.events,
            },
            Event::Stall(f) => RunEvent::Stall {
                t: f.to_t_s,
                message: message(),
                behaviours: names(&f.behaviours),
                edges: labels(&f.edges),
                from_t: f.from_t_s,
                switches: f.switches,
            },
            Event::SlideStart {
                t_s,
                behaviours,
                edges,
                normal_components,
            } => RunEvent::SlideStart {
                t: *t_s,
                mode: mode_name(m, *behaviours),
                edges: labels(edges),
                normal_components: *normal_components,
            },
            Event::SlideEnd(sl) => RunEvent::SlideEnd {
                t: sl.t_end_s,
                mode: mode_name(m, sl.behaviours),
                from_t: sl.t_start_s,
                duration_s: sl.duration_s(),
                exit: exit_text(m, sl.exit),
            },
            Event::OutOfRange { t_s, name, .. } => RunEvent::OutOfRange {
                t: *t_s,
                name: name.clone(),
                message: message(),
            },
        }
    }

    /// The last line: how the run of `m` ended, or its error.
    pub fn end(m: &Model, s: &Summary) -> RunEvent {
        match &s.end {
            End::Error(e) => RunEvent::Error {
                t: e.t_s(),
                code: e.code(),
                message: e.message(m),
            },
            other => RunEvent::End {
                t: s.t_end_s,
                reason: end_text(m, other),
            },
        }
    }
}

/// A run refused before it started, as `hexa run --format json` prints it in place of the
/// summary: the code of the first error, the message, and the diagnostics as `hexa check
/// --format json` gives them.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename = "error")]
pub struct Refused {
    pub code: Code,
    pub message: String,
    pub diagnostics: Vec<hexa_diag::json::Finding>,
}
