//! `config`: a run's configuration, resolved once.
//!
//! A run is an automaton in a world: the automaton's text, a scenario (a file, the embedded
//! simulation I, or none), the step `dt`, the time limit, the executor's options and the
//! parameter overrides. Each setting comes from one place — the caller (the command line, or a
//! study file), the scenario or hexa's default — and keeps that origin, so that a message about
//! it points there (`--set v0=0.01`, the scenario's line and column, the study file's). `hexa
//! run`, `hexa check`, `hexa graph` and a study's runs resolve their configuration here, and so
//! can the library's users. No I/O: the caller reads the files and hands in their text.
//!
//! The rules:
//! - the scenario: the one given; else, when [`Request::default_world`] is set (`hexa run`), an
//!   automaton that declares ports runs in the embedded simulation I
//!   ([`Scenario::default_sim1`]); else none. Its step (or [`DEFAULT_DT_S`]) must not exceed
//!   its duration (or [`DEFAULT_UNTIL_S`]);
//! - `dt`: the caller's, else the scenario's, else [`DEFAULT_DT_S`]; the time limit: the
//!   caller's, else the scenario's `duration`, else [`DEFAULT_UNTIL_S`];
//! - each executor option of `exec::named` (`max_jumps`, `event_tol`, the detectors'): the
//!   caller's, else the scenario's `[detectors]`, else [`Options::default`]'s; all of them,
//!   with `dt` and the time limit, in their ranges ([`Options::check`]), an error naming the
//!   one that is not where it came from;
//! - parameters: the scenario's `[params]`, then the command line's `--set`, which win (the last
//!   `--set` of a name wins). A scenario is a world that many automata run in: an entry that the
//!   automaton does not declare as a parameter is a warning at its line, and the run goes on. A
//!   `--set` of a name that is no parameter is an error, and so is a value of the wrong type from
//!   either place.

use crate::world::noise::NoiseSettings;
use crate::world::scenario::{
    step_too_long, ParamValue, Places, Scenario, ScenarioError, SIM1_TOML,
};
use hexa_core::sema::model::{Model, Value};
use hexa_core::sema::Override;
use hexa_core::sema::{OverrideError, OverrideErrorKind};
use hexa_core::{Loaded, Outcome};
use hexa_diag::json;
use hexa_diag::{line_col, render_human, Code, Diagnostic, Renderer};
use hexa_exec::named::{Key, Named};
use hexa_exec::{check_time, OptionField, Options, DEFAULT_DT_S, DEFAULT_UNTIL_S};
use hexa_syntax::ast::{self, Span};
use std::ops::Range;

/// Where the embedded scenario comes from, for messages about it.
pub const SIM1_NAME: &str = "examples/scenarios/sim1.toml (embedded)";

/// Where a setting's value came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// hexa's default.
    Default,
    /// The command line: the option as given (`--dt`, `--set v0=0.01`).
    CommandLine(String),
    /// The scenario: the entry's byte span in its text, and its 1-based line and column.
    Scenario {
        span: Range<usize>,
        line: usize,
        column: usize,
    },
    /// A study file: the key's path (`detectors.max_jumps`), its value's byte span in the file,
    /// and its 1-based line and column.
    Study {
        key: String,
        span: Range<usize>,
        line: usize,
        column: usize,
    },
}

impl std::fmt::Display for Origin {
    /// Where, in words: `hexa's default`, `--dt`, `the scenario's line 4, column 6`, `the study
    /// file's line 3, column 9`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::Default => write!(f, "hexa's default"),
            Origin::CommandLine(text) => write!(f, "{text}"),
            Origin::Scenario { line, column, .. } => {
                write!(f, "the scenario's line {line}, column {column}")
            }
            Origin::Study { line, column, .. } => {
                write!(f, "the study file's line {line}, column {column}")
            }
        }
    }
}

/// A setting's value and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting<T> {
    pub value: T,
    pub origin: Origin,
}

impl<T> Setting<T> {
    /// A value the command line gives with `flag` (`--dt`).
    pub fn command_line(flag: impl Into<String>, value: T) -> Setting<T> {
        Setting {
            value,
            origin: Origin::CommandLine(flag.into()),
        }
    }
}

/// What the caller knows of a run: texts, and the settings it gives (from its command line, or
/// a study file), each with where it comes from.
#[derive(Debug, Clone, Default)]
pub struct Request<'a> {
    /// The automaton's text.
    pub automaton: &'a str,
    /// The scenario's text, when one is given.
    pub scenario: Option<&'a str>,
    /// Whether an automaton that declares ports, with no scenario given, runs in the embedded
    /// simulation I (`hexa run`; `hexa check` checks the file's own values then).
    pub default_world: bool,
    /// The step, s (`--dt`, a study's `dt`).
    pub dt: Option<Setting<f64>>,
    /// The time limit, s (`--until`, a study's `until`).
    pub until: Option<Setting<f64>>,
    /// The executor's options (`--max-jumps`, a study's `[detectors]`); of one given twice, the
    /// last.
    pub exec: Vec<Setting<Named>>,
    /// `--set`, in the order given.
    pub set: &'a [Override],
    /// `--noise-seed`: the seed of the run's noise, over the scenario's `[noise] seed`.
    pub noise_seed: Option<u64>,
    /// `--safety-param` is given: the plots draw its circles, and the scenario's
    /// `plot.safety_param` is not used (nor warned about).
    pub safety_param_given: bool,
}

/// The scenario a run uses.
#[derive(Debug, Clone, PartialEq)]
pub struct ChosenScenario {
    pub scenario: Scenario,
    /// Where its settings and parameters are in its text.
    pub places: Places,
    /// The embedded simulation I (no scenario was given).
    pub embedded: bool,
}

/// A parameter override that was applied, and where its value came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSetting {
    pub name: String,
    pub value: Value,
    pub origin: Origin,
}

/// Which text a configuration diagnostic's span is in.
#[derive(Debug, Clone, PartialEq)]
pub enum Place {
    /// The scenario's text (the file given, or the embedded one).
    Scenario,
    /// This text: the command-line option the diagnostic is about, as given.
    CommandLine(String),
}

/// A diagnostic about the configuration, with the text it is about.
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    pub place: Place,
    pub diagnostic: Diagnostic,
    /// The scenario's `[params]` entry this warning says the automaton does not declare: such
    /// warnings are shown as one line unless `Sources::verbose`.
    pub unused_entry: Option<String>,
}

/// A run's configuration, resolved.
#[derive(Debug, Clone)]
pub struct Config {
    /// The automaton with the applied overrides: its model (unless it is malformed or an
    /// override cannot be applied) and its findings.
    pub loaded: Loaded,
    /// Whether the automaton declares ports (it drives the robot).
    pub uses_ports: bool,
    pub scenario: Option<ChosenScenario>,
    pub dt: Setting<f64>,
    pub until: Setting<f64>,
    /// Every executor option a run sets by name, in the order of `named::Key::ALL`.
    pub exec: Vec<Setting<Named>>,
    /// The executor's options: `dt`, the time limit and `exec`, checked.
    options: Options,
    /// The noise on what the robot perceives (`world::noise`): the scenario's `[noise]` (none
    /// without one), its seed replaced by `--noise-seed`; the origin is the command line when
    /// that is given, else the scenario's `[noise]` table, else the default (no noise).
    pub noise: Setting<NoiseSettings>,
    /// The overrides applied, scenario's first.
    pub params: Vec<ParamSetting>,
    /// Overrides that cannot be applied (errors), scenario entries that are not used
    /// (warnings).
    pub problems: Vec<Located>,
}

/// A configuration that cannot be resolved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The scenario's text is not a scenario (`embedded`: the built-in one, a broken build).
    #[error("{error}")]
    Scenario {
        embedded: bool,
        error: ScenarioError,
    },
    /// A setting is out of its range (`dt`, the time limit, an executor option): named as its
    /// origin names it (the command line's flag, else the key), with the range in words.
    #[error("{} must be {expected}, not {}", shown(name, origin), hexa_exec::fmt_real(*value))]
    Setting {
        /// The key where it was given (`dt`, `until`, `max_jumps`, a file's
        /// `detectors.max_jumps`).
        name: String,
        value: f64,
        expected: String,
        origin: Origin,
    },
}

/// A setting as its origin names it: the command line's flag, else its key, quoted.
fn shown(name: &str, origin: &Origin) -> String {
    match origin {
        Origin::CommandLine(flag) => flag.clone(),
        _ => format!("`{name}`"),
    }
}

impl Origin {
    /// The place of `span` in the scenario `text`.
    pub fn in_scenario(text: &str, span: Range<usize>) -> Origin {
        let (line, column) = line_col(text, span.start);
        Origin::Scenario { span, line, column }
    }

    /// The place of `key`'s value at `span` in the study file `text`.
    pub fn in_study(text: &str, key: impl Into<String>, span: Range<usize>) -> Origin {
        let (line, column) = line_col(text, span.start);
        Origin::Study {
            key: key.into(),
            span,
            line,
            column,
        }
    }

    /// The key of a setting called `name` where it came from: a study file's path, a
    /// scenario's key (`in_scenario`: `duration`, `detectors.max_jumps`), else `name`.
    fn key(&self, name: &str, in_scenario: &str) -> String {
        match self {
            Origin::Study { key, .. } => key.clone(),
            Origin::Scenario { .. } => in_scenario.to_string(),
            _ => name.to_string(),
        }
    }
}

/// A scenario's text read as a run reads it: [`Scenario::from_toml_with_places`], and its step
/// (or [`DEFAULT_DT_S`]) no longer than its duration (or [`DEFAULT_UNTIL_S`]), the error at the
/// one the file gives.
pub fn read_scenario(text: &str) -> Result<(Scenario, Places), ScenarioError> {
    let (scenario, places) = Scenario::from_toml_with_places(text)?;
    let dt = scenario.dt.unwrap_or(DEFAULT_DT_S);
    let duration = scenario.duration.unwrap_or(DEFAULT_UNTIL_S);
    if dt > duration {
        return Err(step_too_long(text, &places, dt, duration));
    }
    Ok((scenario, places))
}

/// The executor's options of `dt`, `until` and `exec` (over [`Options::default`]), checked; the
/// error names the setting out of its range where it came from (a default's origin for the
/// rest).
pub fn executor_options(
    dt: &Setting<f64>,
    until: &Setting<f64>,
    exec: &[Setting<Named>],
) -> Result<Options, ConfigError> {
    let mut options = Options {
        dt_s: dt.value,
        until_s: until.value,
        ..Options::default()
    };
    for s in exec {
        s.value.apply(&mut options);
    }
    options.check().map_err(|e| {
        let (name, origin) = match e.field {
            OptionField::Dt => (dt.origin.key("dt", "dt"), dt.origin.clone()),
            OptionField::Until => (until.origin.key("until", "duration"), until.origin.clone()),
            field => {
                let name = field.name();
                let given = (Key::of_field(field))
                    .and_then(|k| exec.iter().rev().find(|s| s.value.key() == k));
                let origin = given.map_or(Origin::Default, |s| s.origin.clone());
                (origin.key(name, &format!("detectors.{name}")), origin)
            }
        };
        ConfigError::Setting {
            name,
            value: e.value,
            expected: e.expected,
            origin,
        }
    })?;
    Ok(options)
}

impl Config {
    /// Resolves a run's configuration (see the module's rules).
    pub fn resolve(req: &Request<'_>) -> Result<Config, ConfigError> {
        let (parsed, syntax) = hexa_syntax::parse(req.automaton);
        // The items that parsed are still checked (`load_parsed`); nothing else reads a file
        // with syntax errors.
        let file = parsed.as_ref().filter(|_| syntax.is_empty());
        let uses_ports = file.as_ref().is_some_and(|f| {
            f.items
                .iter()
                .any(|i| matches!(i, ast::Item::Input(_) | ast::Item::Output(_)))
        });
        let scenario = match req.scenario {
            Some(text) => Some((text, false)),
            None if req.default_world && uses_ports => Some((SIM1_TOML, true)),
            None => None,
        };
        let scenario = scenario
            .map(|(text, embedded)| {
                read_scenario(text)
                    .map(|(scenario, places)| {
                        let chosen = ChosenScenario {
                            scenario,
                            places,
                            embedded,
                        };
                        (chosen, text)
                    })
                    .map_err(|error| ConfigError::Scenario { embedded, error })
            })
            .transpose()?;

        let given = Given {
            dt: req.dt.clone(),
            until: req.until.clone(),
            exec: &req.exec,
        };
        let in_scenario = (scenario.as_ref()).map(|(s, text)| (&s.scenario, &s.places, *text));
        let RunSettings {
            dt,
            until,
            exec,
            options,
        } = settings(given, in_scenario)?;

        let noise = {
            let from_scenario = scenario.as_ref().map(|(s, text)| {
                let origin = s
                    .places
                    .noise
                    .clone()
                    .map_or(Origin::Default, |span| Origin::in_scenario(text, span));
                (s.scenario.noise, origin)
            });
            let (mut value, origin) =
                from_scenario.unwrap_or((NoiseSettings::NONE, Origin::Default));
            match req.noise_seed {
                Some(seed) => {
                    value.seed = seed;
                    Setting {
                        value,
                        origin: Origin::CommandLine(format!("--noise-seed {seed}")),
                    }
                }
                None => Setting { value, origin },
            }
        };

        let mut problems = Vec::new();
        let mut given: Vec<(Override, Origin, Place)> = Vec::new();
        if let (Some(file), Some((s, text))) = (file, &scenario) {
            // In the order of the scenario's lines.
            let mut entries: Vec<(&String, &ParamValue)> = s.scenario.params.iter().collect();
            entries.sort_by_key(|(name, _)| s.places.params.get(*name).map(|r| r.start));
            for (name, value) in entries {
                if req.set.iter().any(|o| &o.name == name) {
                    continue;
                }
                let span = s.places.params.get(name).cloned().unwrap_or(0..0);
                if !hexa_core::sema::param_names(file).any(|p| p == name) {
                    // The embedded simulation I is the paper's world, chosen for the user: its
                    // parameters are the paper's, and another automaton is not told of them.
                    if !s.embedded {
                        problems.push(unused_scenario_param(file, name, span));
                    }
                    continue;
                }
                let value = match *value {
                    ParamValue::Real(x) => Value::Real(x),
                    ParamValue::Vec2(v) => Value::Vec2(v),
                };
                let o = Override {
                    name: name.clone(),
                    value,
                };
                given.push((o, Origin::in_scenario(text, span), Place::Scenario));
            }
            if let Some(name) = &s.scenario.plot.safety_param {
                let used = !s.embedded && !req.safety_param_given;
                if used && !hexa_core::sema::param_names(file).any(|p| p == name) {
                    let span = s.places.safety_param.clone().unwrap_or(0..0);
                    problems.push(unknown_safety_param(file, name, span));
                }
            }
        }
        for o in req.set {
            let text = format!("--set {o}");
            given.push((
                o.clone(),
                Origin::CommandLine(text.clone()),
                Place::CommandLine(text),
            ));
        }
        let overrides: Vec<Override> = given.iter().map(|(o, _, _)| o.clone()).collect();
        let loaded = hexa_core::load_parsed(
            req.automaton,
            parsed.as_ref(),
            syntax,
            &overrides,
            crate::ports::hexapod(),
        );

        let mut errors = loaded.override_errors.clone();
        errors.sort_by_key(|e| e.index);
        if let Some(file) = file {
            for e in &errors {
                let (o, origin, place) = &given[e.index];
                problems.push(override_problem(req.automaton, file, o, origin, place, e));
            }
        }
        // The scenario's in the order of its lines, then the command line's as given.
        problems.sort_by_key(|l| match l.place {
            Place::Scenario => (0, l.diagnostic.span.start),
            Place::CommandLine(_) => (1, 0),
        });
        let params = given
            .iter()
            .enumerate()
            .filter(|(i, (o, _, _))| {
                errors.iter().all(|e| e.index != *i)
                    && !given[i + 1..]
                        .iter()
                        .any(|(later, _, _)| later.name == o.name)
            })
            .map(|(_, (o, origin, _))| ParamSetting {
                name: o.name.clone(),
                value: o.value,
                origin: origin.clone(),
            })
            .collect();
        Ok(Config {
            loaded,
            uses_ports,
            scenario: scenario.map(|(s, _)| s),
            dt,
            until,
            exec,
            options,
            noise,
            params,
            problems,
        })
    }

    /// The model, when the automaton is well-formed and every override applies.
    pub fn model(&self) -> Option<&Model> {
        self.loaded.model.as_ref()
    }

    /// The scenario of a robot run: the automaton declares ports and a scenario was chosen.
    pub fn robot_scenario(&self) -> Option<&Scenario> {
        self.scenario
            .as_ref()
            .filter(|_| self.uses_ports)
            .map(|s| &s.scenario)
    }

    /// What the configuration comes to, for the exit code: the automaton's outcome (an override
    /// that cannot be applied makes it malformed); with `deny_warnings`, a warning about the
    /// configuration counts as an error finding.
    pub fn outcome(&self, deny_warnings: bool) -> Outcome {
        let own = if deny_warnings && !self.problems.is_empty() {
            Outcome::Findings
        } else {
            Outcome::Clean
        };
        self.loaded.outcome(deny_warnings).max(own)
    }

    /// The executor's options: `dt`, the time limit and every option of `exec`, in their
    /// ranges.
    pub fn options(&self) -> Options {
        self.options
    }

    /// Where the executor option `key` came from.
    pub fn origin(&self, key: Key) -> &Origin {
        (self.exec.iter().find(|s| s.value.key() == key)).map_or(&Origin::Default, |s| &s.origin)
    }
}

/// The settings a caller gives a run (its command line's, or a study's), each with its origin.
#[derive(Debug, Clone, Default)]
pub struct Given<'a> {
    pub dt: Option<Setting<f64>>,
    pub until: Option<Setting<f64>>,
    /// Of an option given twice, the last.
    pub exec: &'a [Setting<Named>],
}

/// A run's step, time limit and executor options, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    pub dt: Setting<f64>,
    pub until: Setting<f64>,
    /// Every executor option a run sets by name, in the order of `named::Key::ALL`.
    pub exec: Vec<Setting<Named>>,
    /// All of them, checked.
    pub options: Options,
}

/// The step, the time limit and each executor option: the caller's, else the scenario's (its
/// value, its places and its text), else the default; then checked together.
pub fn settings(
    given: Given<'_>,
    scenario: Option<(&Scenario, &Places, &str)>,
) -> Result<RunSettings, ConfigError> {
    let in_scenario = |value: Option<f64>, span: Option<&Range<usize>>| {
        let (_, _, text) = scenario?;
        value.map(|v| Setting {
            value: v,
            origin: Origin::in_scenario(text, span.cloned().unwrap_or(0..0)),
        })
    };
    let (dt_given, duration_given) = match scenario {
        Some((s, places, _)) => (
            in_scenario(s.dt, places.dt.as_ref()),
            in_scenario(s.duration, places.duration.as_ref()),
        ),
        None => (None, None),
    };
    let dt = setting(("dt", "dt"), given.dt, dt_given, DEFAULT_DT_S)?;
    let until = setting(
        ("until", "duration"),
        given.until,
        duration_given,
        DEFAULT_UNTIL_S,
    )?;
    let defaults = Options::default();
    let exec: Vec<Setting<Named>> = Key::ALL
        .into_iter()
        .map(|key| {
            let by_caller = given.exec.iter().rev().find(|s| s.value.key() == key);
            let from_scenario = scenario.and_then(|(s, places, text)| {
                let value = *s.detectors.iter().find(|n| n.key() == key)?;
                let span = places.detectors.get(&key).cloned().unwrap_or(0..0);
                let origin = Origin::in_scenario(text, span);
                Some(Setting { value, origin })
            });
            by_caller.cloned().or(from_scenario).unwrap_or(Setting {
                value: key.of(&defaults),
                origin: Origin::Default,
            })
        })
        .collect();
    let options = executor_options(&dt, &until, &exec)?;
    Ok(RunSettings {
        dt,
        until,
        exec,
        options,
    })
}

/// A time setting: the caller's, else the scenario's, else the default; in its range.
/// `(name, in_scenario)`: its name, and its key in a scenario.
fn setting(
    (name, in_scenario): (&str, &str),
    given: Option<Setting<f64>>,
    scenario: Option<Setting<f64>>,
    default: f64,
) -> Result<Setting<f64>, ConfigError> {
    let s = given.or(scenario).unwrap_or(Setting {
        value: default,
        origin: Origin::Default,
    });
    match check_time(s.value) {
        Ok(()) => Ok(s),
        Err(expected) => Err(ConfigError::Setting {
            name: s.origin.key(name, in_scenario),
            value: s.value,
            expected: expected.to_string(),
            origin: s.origin,
        }),
    }
}

/// The name the command line's diagnostics are shown in.
pub const COMMAND_LINE: &str = "command line";

/// How diagnostics are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Render {
    /// As rustc does, colours when `color`.
    Human { color: bool },
    /// One JSON object a line.
    Json,
}

/// The texts a run's configuration reads, by name, for its diagnostics: the diagnostics of
/// a [`Config`] as text (the CLI prints it; the tests compare it).
pub struct Sources<'a> {
    /// The automaton's path, as shown, and its text.
    pub automaton: (&'a str, &'a str),
    /// `--scenario`: its path, as shown, and its text.
    pub scenario: Option<(&'a str, &'a str)>,
    /// `--verbose`: each scenario entry the automaton does not declare as a warning of its own,
    /// not one line for them all.
    pub verbose: bool,
}

impl Sources<'_> {
    /// The scenario's name and text: the one given, or the embedded one.
    pub fn scenario(&self, embedded: bool) -> (&str, &str) {
        match self.scenario {
            Some(given) if !embedded => given,
            _ => (SIM1_NAME, SIM1_TOML),
        }
    }

    /// `d`, shown in the text `name` with `text`.
    pub fn one(&self, d: &Diagnostic, (name, text): (&str, &str), how: Render) -> String {
        match how {
            Render::Human { color } => render_human(std::slice::from_ref(d), name, text, color),
            Render::Json => json::line(&self.one_record(d, (name, text))),
        }
    }

    /// `d`'s JSON record, placed in the text `name` with `text`.
    pub fn one_record(&self, d: &Diagnostic, (name, text): (&str, &str)) -> json::Finding {
        Renderer::new(name, text, false).finding(d)
    }

    /// A diagnostic about the scenario `config` chose, shown in its text.
    pub fn render_one(&self, d: &Diagnostic, config: &Config, how: Render) -> String {
        let embedded = config.scenario.as_ref().is_some_and(|s| s.embedded);
        self.one(d, self.scenario(embedded), how)
    }

    /// The JSON record of a diagnostic about the scenario `config` chose, placed in its text.
    pub fn scenario_record(&self, d: &Diagnostic, config: &Config) -> json::Finding {
        let embedded = config.scenario.as_ref().is_some_and(|s| s.embedded);
        self.one_record(d, self.scenario(embedded))
    }

    /// The configuration's diagnostics (about the command line and the scenario) that `keep`
    /// keeps, each shown in its text, then the automaton's `diagnostics`.
    pub fn render(
        &self,
        config: &Config,
        diagnostics: &[Diagnostic],
        how: Render,
        keep: impl Fn(&Diagnostic) -> bool,
    ) -> String {
        let Render::Human { color } = how else {
            let records = self.records(config, diagnostics, keep);
            return (records.into_iter()).map(|r| json::line(&r)).collect();
        };
        let mut out = String::new();
        let kept = config.problems.iter().filter(|l| keep(&l.diagnostic));
        let collapse = |l: &Located| !self.verbose && l.unused_entry.is_some();
        let unused: Vec<&str> = (kept
            .clone()
            .filter(|l| collapse(l) && l.diagnostic.is_warning()))
        .filter_map(|l| l.unused_entry.as_deref())
        .collect();
        let mut said = false;
        for l in kept {
            if collapse(l) && l.diagnostic.is_warning() {
                if !said {
                    said = true;
                    out.push_str(&unused_line(&unused, self.text_of(config, &l.place).0));
                }
                continue;
            }
            out.push_str(&self.one(&l.diagnostic, self.text_of(config, &l.place), how));
        }
        let kept: Vec<Diagnostic> = diagnostics.iter().filter(|d| keep(d)).cloned().collect();
        let (name, src) = self.automaton;
        out.push_str(&render_human(&kept, name, src, color));
        out
    }

    /// The JSON records of what [`Sources::render`] shows, in its order.
    pub fn records(
        &self,
        config: &Config,
        diagnostics: &[Diagnostic],
        keep: impl Fn(&Diagnostic) -> bool,
    ) -> Vec<json::Finding> {
        let problems = config.problems.iter().filter(|l| keep(&l.diagnostic));
        let mut out: Vec<json::Finding> = problems
            .map(|l| self.one_record(&l.diagnostic, self.text_of(config, &l.place)))
            .collect();
        let (name, src) = self.automaton;
        let r = Renderer::new(name, src, false);
        out.extend(diagnostics.iter().filter(|d| keep(d)).map(|d| r.finding(d)));
        out
    }

    /// The name and text a configuration diagnostic's span is in.
    fn text_of<'t>(&'t self, config: &Config, place: &'t Place) -> (&'t str, &'t str) {
        let embedded = config.scenario.as_ref().is_some_and(|s| s.embedded);
        match place {
            Place::Scenario => self.scenario(embedded),
            Place::CommandLine(text) => (COMMAND_LINE, text.as_str()),
        }
    }
}

/// The one line that stands for the warnings of the scenario entries `unused` (`--verbose` shows
/// each).
fn unused_line(unused: &[&str], scenario: &str) -> String {
    let (entries, are) = match unused.len() {
        1 => ("entry", "is not a parameter"),
        _ => ("entries", "are not parameters"),
    };
    let names: Vec<String> = unused.iter().map(|n| format!("`{n}`")).collect();
    format!(
        "warning[override]: {n} {entries} of `{scenario}`'s `[params]` {are} of this automaton, \
         left out: {} (`--verbose` shows each)\n",
        names.join(", "),
        n = unused.len()
    )
}

/// The warning for a scenario's `[params]` entry that the automaton does not declare.
fn unused_scenario_param(file: &ast::File, name: &str, span: Range<usize>) -> Located {
    let mut d = Diagnostic::warning(
        Code::Override,
        Span::new(span.start, span.end),
        format!(
            "`params.{name}`: `{}` has no parameter `{name}`; this value is not used",
            file.name.name
        ),
    )
    .with_label("not a parameter of this automaton")
    .with_note("a scenario is a world many automata run in: an entry of `[params]` that an automaton does not declare is left out");
    d = with_candidates(d, file, name);
    Located {
        place: Place::Scenario,
        diagnostic: d,
        unused_entry: Some(name.to_string()),
    }
}

fn unknown_safety_param(file: &ast::File, name: &str, span: Range<usize>) -> Located {
    let d = Diagnostic::warning(
        Code::Override,
        Span::new(span.start, span.end),
        format!(
            "`plot.safety_param`: `{}` has no parameter `{name}`; the plot draws no safety circles",
            file.name.name
        ),
    )
    .with_label("not a parameter of this automaton");
    Located {
        place: Place::Scenario,
        diagnostic: with_candidates(d, file, name),
        unused_entry: None,
    }
}

/// "did you mean", or the automaton's parameters.
fn with_candidates(d: Diagnostic, file: &ast::File, name: &str) -> Diagnostic {
    let names: Vec<&str> = hexa_core::sema::param_names(file).collect();
    if let Some(s) = hexa_diag::closest(name, names.iter().copied()) {
        d.with_help(format!("did you mean `{s}`?"))
    } else if names.is_empty() {
        d.with_note(format!("`{}` has no parameters", file.name.name))
    } else {
        d.with_note(format!("its parameters: {}", names.join(", ")))
    }
}

/// The error for an override that cannot be applied, where its value came from.
fn override_problem(
    src: &str,
    file: &ast::File,
    o: &Override,
    origin: &Origin,
    place: &Place,
    e: &OverrideError,
) -> Located {
    let automaton = &file.name.name;
    let name = &o.name;
    // The entry (in the scenario), or on the command line the name or, for a wrong type, the
    // value.
    let (span, what) = match origin {
        Origin::Scenario { span, .. } => {
            (Span::new(span.start, span.end), format!("`params.{name}`"))
        }
        _ => {
            let text = format!("--set {o}");
            let name_at = "--set ".len();
            let span = match e.kind {
                OverrideErrorKind::WrongType { .. } => {
                    Span::new(name_at + name.len() + 1, text.len())
                }
                _ => Span::new(name_at, name_at + name.len()),
            };
            (span, format!("`{text}`"))
        }
    };
    let declared_at = |declared: Span| {
        let (line, column) = line_col(src, declared.start as usize);
        format!("`{name}` is declared at line {line}, column {column} of `{automaton}`")
    };
    let d = match &e.kind {
        OverrideErrorKind::Unknown => with_candidates(
            Diagnostic::error(
                Code::Override,
                span,
                format!("{what}: `{automaton}` has no parameter `{name}`"),
            )
            .with_label("no such parameter"),
            file,
            name,
        ),
        OverrideErrorKind::NotAParameter {
            what: kind,
            declared,
        } => with_candidates(
            Diagnostic::error(
                Code::Override,
                span,
                format!("{what}: `{name}` is {kind} of `{automaton}`, not a parameter"),
            )
            .with_label("not a parameter")
            .with_note(declared_at(*declared)),
            file,
            name,
        ),
        OverrideErrorKind::WrongType { expected, declared } => Diagnostic::error(
            Code::Override,
            span,
            format!(
                "{what} gives a `{}`, but `{name}` is a `{expected}` parameter of `{automaton}`",
                o.value.ty()
            ),
        )
        .with_label(format!("a `{}`", o.value.ty()))
        .with_note(declared_at(*declared)),
    };
    Located {
        place: place.clone(),
        diagnostic: d,
        unused_entry: None,
    }
}
