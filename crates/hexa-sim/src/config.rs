//! `config`: a run's configuration, resolved once.
//!
//! A run is an automaton in a world: the automaton's text, a scenario (a file, the embedded
//! simulation I, or none), the step `dt`, the time limit and the parameter overrides. Each
//! setting comes from one place — the command line, the scenario or hexa's default — and keeps
//! that origin, so that a message about it points there (`--set v0=0.01`, or the scenario's line
//! and column). `hexa run`, `hexa check` and `hexa graph` resolve their configuration here, and
//! so can the library's users. No I/O: the caller reads the files and hands in their text.
//!
//! The rules:
//! - the scenario: the one given; else, when [`Request::default_world`] is set (`hexa run`), an
//!   automaton that declares ports runs in the embedded simulation I
//!   ([`Scenario::default_sim1`]); else none;
//! - `dt`: the command line's, else the scenario's, else [`DEFAULT_DT_S`]; the time limit: the
//!   command line's, else the scenario's `duration`, else [`DEFAULT_UNTIL_S`];
//! - parameters: the scenario's `[params]`, then the command line's `--set`, which win (the last
//!   `--set` of a name wins). A scenario is a world that many automata run in: an entry that the
//!   automaton does not declare as a parameter is a warning at its line, and the run goes on. A
//!   `--set` of a name that is no parameter is an error, and so is a value of the wrong type from
//!   either place.

use crate::world::noise::NoiseSettings;
use crate::world::scenario::{ParamValue, Places, Scenario, ScenarioError, SIM1_TOML};
use hexa_core::sema::model::{Model, Value};
use hexa_core::sema::Override;
use hexa_core::sema::{OverrideError, OverrideErrorKind};
use hexa_core::{Loaded, Outcome};
use hexa_diag::json;
use hexa_diag::{line_col, render_human, Code, Diagnostic, Renderer};
use hexa_exec::{check_time, OptionError, Options, DEFAULT_DT_S, DEFAULT_UNTIL_S};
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
}

/// A setting's value and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting<T> {
    pub value: T,
    pub origin: Origin,
}

/// What the caller knows of a run: texts and the command line's settings.
#[derive(Debug, Clone, Copy, Default)]
pub struct Request<'a> {
    /// The automaton's text.
    pub automaton: &'a str,
    /// The scenario's text, when one is given.
    pub scenario: Option<&'a str>,
    /// Whether an automaton that declares ports, with no scenario given, runs in the embedded
    /// simulation I (`hexa run`; `hexa check` checks the file's own values then).
    pub default_world: bool,
    /// `--dt`, s.
    pub dt_s: Option<f64>,
    /// `--until`, s.
    pub until_s: Option<f64>,
    /// `--set`, in the order given.
    pub set: &'a [Override],
    /// `--noise-seed`: the seed of the run's noise, over the scenario's `[noise] seed`.
    pub noise_seed: Option<u64>,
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
    /// `dt` or the time limit is out of its range.
    #[error("`{name}` must be {expected}, not {}", hexa_exec::fmt_real(*value))]
    Setting {
        /// `dt` or `until`.
        name: &'static str,
        value: f64,
        expected: &'static str,
        origin: Origin,
    },
}

impl Origin {
    fn in_scenario(text: &str, span: Range<usize>) -> Origin {
        let (line, column) = line_col(text, span.start);
        Origin::Scenario { span, line, column }
    }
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
                Scenario::from_toml_with_places(text)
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

        let in_scenario = |place: fn(&Places) -> Option<Range<usize>>,
                           value: fn(&Scenario) -> f64| {
            scenario.as_ref().and_then(|(s, text)| {
                place(&s.places).map(|span| (value(&s.scenario), Origin::in_scenario(text, span)))
            })
        };
        let dt = setting(
            "dt",
            "--dt",
            req.dt_s,
            in_scenario(|p| p.dt.clone(), |s| s.dt),
            DEFAULT_DT_S,
        )?;
        let until = setting(
            "until",
            "--until",
            req.until_s,
            in_scenario(|p| p.duration.clone(), |s| s.duration),
            DEFAULT_UNTIL_S,
        )?;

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
            for (name, value) in &s.scenario.params {
                if req.set.iter().any(|o| &o.name == name) {
                    continue;
                }
                let span = s.places.params.get(name).cloned().unwrap_or(0..0);
                if !hexa_core::sema::param_names(file).any(|p| p == name) {
                    problems.push(unused_scenario_param(file, name, span));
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
                if !hexa_core::sema::param_names(file).any(|p| p == name) {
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

    /// The executor's options: `base` (the options the command line sets) with this run's `dt`
    /// and time limit, checked ([`Options::check`]).
    pub fn options(&self, base: Options) -> Result<Options, OptionError> {
        let options = Options {
            dt_s: self.dt.value,
            until_s: self.until.value,
            ..base
        };
        options.check()?;
        Ok(options)
    }
}

/// A time setting: the command line's, else the scenario's, else the default; in its range.
fn setting(
    name: &'static str,
    flag: &str,
    given: Option<f64>,
    scenario: Option<(f64, Origin)>,
    default: f64,
) -> Result<Setting<f64>, ConfigError> {
    let (value, origin) = match (given, scenario) {
        (Some(v), _) => (v, Origin::CommandLine(flag.to_string())),
        (None, Some(from_scenario)) => from_scenario,
        (None, None) => (default, Origin::Default),
    };
    match check_time(value) {
        Ok(()) => Ok(Setting { value, origin }),
        Err(expected) => Err(ConfigError::Setting {
            name,
            value,
            expected,
            origin,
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
        for Located { place, diagnostic } in config.problems.iter().filter(|l| keep(&l.diagnostic))
        {
            out.push_str(&self.one(diagnostic, self.text_of(config, place), how));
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
    }
}
