//! Studies: many automata over many worlds, parameters, seeds and noise settings, one run per
//! combination, one [`Row`] per run. No I/O: the CLI reads the study file, the automata and the
//! worlds, hands their texts in ([`AutomatonInput`], [`WorldInput`]), runs [`Plan::run`] in
//! parallel and writes the rows as they come.
//!
//! # The study file
//!
//! ```toml
//! name = "compare"            # optional: the file's stem
//! seed = 1                    # the study's seed (default 0)
//! seeds = 1                   # runs of each combination, each with its own seed (default 1)
//! until = 300.0               # optional time limit, s (default: each world's duration)
//! dt = 0.01                   # optional step, s (default: each world's)
//! clearance = 0.15            # the optimal length's clearance, m (world::grid)
//! resolution = 0.05           # the optimal length's grid resolution, m
//! arrive = 0.05               # m: a run has arrived if it ends this close to the goal
//!
//! [detectors]                 # optional: the executor's options of every run, over each
//! max_jumps = 64              # world's `[detectors]` (the scenario's keys, exec::named)
//! on_chatter = "warn"
//!
//! [[automata]]
//! file = "automata/navigation.ha"   # relative to the study file
//! # reference = "replanner"         # or, instead of `file`, a controller of hexa's own
//! name = "navigation"               # optional: the file's stem (a reference's own name)
//! grid = { zeta = [1000.0, 10000.0] }   # every combination of these values
//! samples = 4                       # and/or this many random points in `ranges`
//! ranges = { v0 = [0.03, 0.07] }    # uniform, per automaton, from the study's seed
//! # A name `robot.KEY` or `sensor.KEY` in the grid or the ranges sets the robot's or the
//! # sensor's KEY in every world's scenario instead: `robot.reference_offset` (L, m,
//! # non-zero), `sensor.range`, `sensor.block` and `sensor.cell` (m, positive), e.g.
//! # grid = { "robot.reference_offset" = [0.05, 0.1, 0.2] }
//!
//! [[worlds]]
//! files = ["worlds/*.toml"]         # scenario files or globs
//! [[worlds]]
//! generate = "maze"                 # rooms, clutter or maze: `count` worlds, seeds seed..
//! count = 10
//! seed = 1
//! size = 4.0                        # m, optional
//! [[worlds]]
//! import = "maps/arena.map"         # a Moving AI map and its problems
//! scen = "maps/arena.scen"
//! rows = [0, 1]                     # optional: which problems (0-based), default all
//! cell = 0.25                       # m, the side of a cell
//!
//! [[noise]]                         # optional: default one setting, no noise
//! name = "none"
//!
//! [robustness]                      # optional: each world repeated moved and turned
//! transforms = ["small", "large", { name = "mine", shift = [1.0, 0.5], turn = 0.3 }]
//! tolerance = 0.1                   # a path ratio that moves by more than this share changed
//! ```
//!
//! Runs are numbered automaton by automaton, then parameter set, world, seed number and noise
//! setting (the last fastest). A run's seed is [`run_seed`] of the study's seed and its number,
//! so a run gives the same row whatever runs before or beside it. A noise setting's keys other
//! than `name` are handed to the world as its `[noise]` table with `seed` the run's seed (the
//! noise model is the scenario's).
//!
//! With `[robustness]`, each world is followed by its copies moved by each transform
//! (`world::transform`: a preset, or a turn about the origin, rad, then a shift, m), named
//! `WORLD@TRANSFORM`, with the original's optimal length; a copy's run has the seed of the
//! original's, so that the two differ by the transform alone, and the summary counts the runs
//! whose outcome changes (`summary::Robustness`). A study without it keeps its runs' numbers.
//!
//! A `reference` entry is an automaton of hexa's own ([`REFERENCES`]): `replanner`, the robot
//! driven straight toward `map.waypoint` (`world::memory`), the anchor a study sets its
//! automata beside. It runs as any entry does (the same robot, sensor, time limit and rows),
//! and a `grid` or `ranges` may set its parameters.
//!
//! A study's settings (`until`, `dt`, `[detectors]`) are a run's caller's, resolved with each
//! world's by `config` as `hexa run`'s command line is: each keeps its place in the study file,
//! and one out of its range is refused before any run ([`Settings::from_spec`], [`Plan::new`]).

pub mod results;
pub mod summary;

use std::collections::BTreeMap;
use std::ops::Range;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::config::{self, Config, ConfigError, Given, Origin, Request, Setting};
use crate::plot::TrajectoryPlot;
use crate::stats::{StatsObserver, Tracks};
use crate::world::grid::{optimal_length, OptimalSettings};
use crate::world::map::ObstacleMap;
use crate::world::scenario::{Scenario, ScenarioError};
use crate::world::transform::Transform;
use crate::StartError;
use hexa_core::ir::{compile, CompileOptions};
use hexa_core::sema::model::{Model, Value};
use hexa_core::sema::{Override, OverrideErrorKind};
use hexa_diag::Diagnostic;
use hexa_exec::named::{Key, KindError, Named, Raw};
use hexa_exec::{End, ExecError, SetupError};

/// A study file that cannot be read, or a study that cannot be planned: what is wrong, with
/// the key it is about as its path in the study file ([`StudyError::place`] finds its line).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// Not TOML, or not a study file (an unknown key, a value of the wrong type); the error
    /// says where.
    #[error("{0}")]
    Toml(Box<toml::de::Error>),
    #[error("worlds[{world}]: give exactly one of `files`, `generate` and `import`")]
    WorldKinds { world: usize },
    #[error("worlds[{world}]: `{key}` does not apply to this kind of entry")]
    StrayKey { world: usize, key: &'static str },
    #[error("worlds[{world}].generate: `{kind}` is no kind of world (rooms, clutter, maze)")]
    WorldKind { world: usize, kind: String },
    #[error("worlds[{world}]: an imported map needs its `scen` file (the problems)")]
    NoScen { world: usize },
    #[error("automata[{automaton}]: give exactly one of `file` (an automaton) and `reference` (a controller of hexa's own: {})", reference_names())]
    AutomatonKinds { automaton: usize },
    #[error(
        "automata[{automaton}].reference: `{name}` is no reference controller (known: {})",
        reference_names()
    )]
    Reference { automaton: usize, name: String },
    #[error("automata[{automaton}].grid.{name}: give one finite value at least")]
    EmptyGrid { automaton: usize, name: String },
    #[error(
        "automata[{automaton}].ranges.{name}: the range must be [lo, hi] with finite lo <= hi"
    )]
    BadRange { automaton: usize, name: String },
    #[error("automata[{automaton}].ranges.{name}: `{name}` is in the grid too")]
    InGridToo { automaton: usize, name: String },
    #[error("automata[{automaton}]: `samples` and `ranges` go together (samples > 0 draws from the ranges)")]
    SamplesAndRanges { automaton: usize },
    /// A `robot.KEY` name that is no robot setting a study sweeps.
    #[error(
        "automata[{automaton}].{table}.{name}: not a robot setting a study can sweep (known: {})",
        robot_setting_names()
    )]
    RobotSetting {
        automaton: usize,
        /// `grid` or `ranges`.
        table: &'static str,
        name: String,
    },
    #[error("automata[{automaton}].{table}.{name}: {value} is not a value of `{name}`: it must be {what}")]
    RobotValue {
        automaton: usize,
        table: &'static str,
        name: String,
        value: f64,
        what: &'static str,
    },
    #[error("noise[{noise}]: give its `name` (a string)")]
    NoiseName { noise: usize },
    #[error("noise[{noise}].seed: the seed is each run's own (from the study's seed)")]
    NoiseSeed { noise: usize },
    #[error("`seeds` must be at least 1")]
    Seeds,
    #[error("`{key}` must be a finite positive number (m or s), not {value}")]
    NotPositive { key: &'static str, value: f64 },
    #[error(
        "`detectors.{key}`: not an option a study sets (known: {})",
        option_names()
    )]
    UnknownOption { key: String },
    #[error("`detectors.{key}` {error}")]
    OptionKind { key: String, error: KindError },
    /// A setting out of its range, where it was given.
    #[error("{0}")]
    Setting(Box<ConfigError>),
    #[error("the study has no automaton")]
    NoAutomaton,
    #[error("the study has no world")]
    NoWorld,
    /// A world whose text is no scenario.
    #[error("world `{name}`: {error}")]
    World {
        name: String,
        error: Box<ScenarioError>,
    },
    #[error("robustness.transforms[{transform}]: `{name}` is no preset ({}); give `shift` (m) and `turn` (rad) for a transform of its own", transform_presets())]
    TransformPreset { transform: usize, name: String },
    #[error("robustness.transforms[{transform}]: {what}")]
    TransformSpec {
        transform: usize,
        what: &'static str,
    },
    #[error("`robustness.tolerance` must be a finite share of at least 0, not {value}")]
    Tolerance { value: f64 },
    /// A world a transform cannot move.
    #[error("world `{name}` cannot be moved by `robustness.transforms`: {error}")]
    WorldTransform {
        name: String,
        error: crate::world::transform::TransformError,
    },
    /// A setting out of its range in a world: the study's (`event_tol` above the world's
    /// step), or the world's own.
    #[error("world `{name}`: {error}")]
    WorldSetting {
        name: String,
        error: Box<ConfigError>,
    },
}

/// One step of a key's path in a study file: a key, or an entry of an array of tables.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Step {
    Key(String),
    Index(usize),
}

impl StudyError {
    /// The path of the key the error is about in the study file (`worlds[1].generate`), when
    /// it is about one there.
    pub fn path(&self) -> Option<Vec<Step>> {
        use Step::{Index, Key};
        let k = |s: &str| Key(s.to_string());
        Some(match self {
            StudyError::WorldKinds { world } | StudyError::NoScen { world } => {
                vec![k("worlds"), Index(*world)]
            }
            StudyError::StrayKey { world, key } => vec![k("worlds"), Index(*world), k(key)],
            StudyError::WorldKind { world, .. } => {
                vec![k("worlds"), Index(*world), k("generate")]
            }
            StudyError::AutomatonKinds { automaton } => vec![k("automata"), Index(*automaton)],
            StudyError::Reference { automaton, .. } => {
                vec![k("automata"), Index(*automaton), k("reference")]
            }
            StudyError::EmptyGrid { automaton, name } => {
                vec![k("automata"), Index(*automaton), k("grid"), k(name)]
            }
            StudyError::BadRange { automaton, name }
            | StudyError::InGridToo { automaton, name } => {
                vec![k("automata"), Index(*automaton), k("ranges"), k(name)]
            }
            StudyError::SamplesAndRanges { automaton } => vec![k("automata"), Index(*automaton)],
            StudyError::RobotSetting {
                automaton,
                table,
                name,
            }
            | StudyError::RobotValue {
                automaton,
                table,
                name,
                ..
            } => vec![k("automata"), Index(*automaton), k(table), k(name)],
            StudyError::NoiseName { noise } => vec![k("noise"), Index(*noise)],
            StudyError::NoiseSeed { noise } => vec![k("noise"), Index(*noise), k("seed")],
            StudyError::Seeds => vec![k("seeds")],
            StudyError::TransformPreset { transform, .. }
            | StudyError::TransformSpec { transform, .. } => {
                vec![k("robustness"), k("transforms"), Index(*transform)]
            }
            StudyError::Tolerance { .. } => vec![k("robustness"), k("tolerance")],
            StudyError::NotPositive { key, .. } => vec![k(key)],
            StudyError::UnknownOption { key } | StudyError::OptionKind { key, .. } => {
                vec![k("detectors"), k(key)]
            }
            StudyError::Toml(_)
            | StudyError::Setting(_)
            | StudyError::NoAutomaton
            | StudyError::NoWorld
            | StudyError::World { .. }
            | StudyError::WorldTransform { .. }
            | StudyError::WorldSetting { .. } => return None,
        })
    }

    /// Where in the study file `text` the error is (1-based line and column): its key's, or
    /// the place its setting came from; `None` when it is about no place there.
    pub fn place(&self, text: &str) -> Option<(usize, usize)> {
        if let StudyError::Toml(e) = self {
            let span = e.span()?;
            return Some(hexa_diag::line_col(text, span.start));
        }
        if let StudyError::Setting(e) | StudyError::WorldSetting { error: e, .. } = self {
            return match &**e {
                ConfigError::Setting {
                    origin: Origin::Study { line, column, .. },
                    ..
                } => Some((*line, *column)),
                _ => None,
            };
        }
        // At the value where it is the value that is wrong, else at the key.
        let at_value = matches!(
            self,
            StudyError::WorldKind { .. }
                | StudyError::EmptyGrid { .. }
                | StudyError::BadRange { .. }
                | StudyError::RobotValue { .. }
                | StudyError::Seeds
                | StudyError::NotPositive { .. }
                | StudyError::OptionKind { .. }
                | StudyError::TransformPreset { .. }
                | StudyError::TransformSpec { .. }
                | StudyError::Tolerance { .. }
        );
        let span = key_span(text, &self.path()?, at_value)?;
        Some(hexa_diag::line_col(text, span.start))
    }
}

fn robot_setting_names() -> String {
    let known: Vec<&str> = ROBOT_SETTINGS.iter().map(|r| r.name).collect();
    known.join(", ")
}

fn transform_presets() -> String {
    crate::world::transform::PRESETS.map(|(n, _)| n).join(", ")
}

fn option_names() -> String {
    Key::ALL.map(Key::name).join(", ")
}

/// The span of the key at `path` in a study file's text (of the entry, for an index; of its
/// value, with `value`), if the text is TOML and has it.
pub fn key_span(text: &str, path: &[Step], value: bool) -> Option<Range<usize>> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let mut span = None;
    let mut at: &DeValue<'_> = &DeValue::Table(doc.get_ref().clone());
    for step in path {
        let (next, s) = match (step, at) {
            (Step::Key(key), DeValue::Table(t)) => {
                let (k, v) = t.iter().find(|(k, _)| k.get_ref().as_ref() == key)?;
                (v.get_ref(), if value { v.span() } else { k.span() })
            }
            (Step::Index(i), DeValue::Array(items)) => {
                let item = items.get(*i)?;
                (item.get_ref(), item.span())
            }
            _ => return None,
        };
        span = Some(s);
        at = next;
    }
    span
}

/// The span of the value at the key `path` in a study file's text.
fn value_span(text: &str, path: &[&str]) -> Option<Range<usize>> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let (last, tables) = path.split_last()?;
    let mut table = doc.get_ref();
    for key in tables {
        let (_, v) = table.iter().find(|(k, _)| k.get_ref().as_ref() == *key)?;
        let DeValue::Table(t) = v.get_ref() else {
            return None;
        };
        table = t;
    }
    let (_, v) = table.iter().find(|(k, _)| k.get_ref().as_ref() == *last)?;
    Some(v.span())
}

/// The study file, as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    pub name: Option<String>,
    #[serde(default)]
    pub seed: u64,
    pub seeds: Option<u32>,
    pub until: Option<f64>,
    pub dt: Option<f64>,
    pub clearance: Option<f64>,
    pub resolution: Option<f64>,
    pub arrive: Option<f64>,
    #[serde(default)]
    pub automata: Vec<AutomatonSpec>,
    #[serde(default)]
    pub worlds: Vec<WorldSpec>,
    #[serde(default)]
    pub noise: Vec<toml::Table>,
    /// The executor's options of every run, by key (`exec::named`).
    #[serde(default)]
    pub detectors: toml::Table,
    /// Each world repeated moved and turned.
    pub robustness: Option<RobustnessSpec>,
    /// Where the settings are in the study file (`until`, `dt`, `detectors.KEY`), as
    /// [`parse_spec`] found them; without, a setting comes from the command line (the short
    /// form's options).
    #[serde(skip)]
    pub places: BTreeMap<String, Origin>,
}

impl StudySpec {
    /// Where the setting at `key` (`until`, `detectors.max_jumps`) was given: its place in the
    /// study file, else the command line's `flag`.
    fn origin(&self, key: &str, flag: String) -> Origin {
        self.places
            .get(key)
            .cloned()
            .unwrap_or(Origin::CommandLine(flag))
    }
}

/// The `[robustness]` table.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustnessSpec {
    #[serde(default)]
    pub transforms: Vec<TransformSpec>,
    /// The share by which a path ratio may move before the run counts as changed
    /// (default [`summary::DEFAULT_TOLERANCE`]).
    pub tolerance: Option<f64>,
}

/// One entry of `robustness.transforms`: a preset's name, or a table.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum TransformSpec {
    Preset(String),
    Table(TransformTable),
}

/// A transform as a table: a preset's `name` alone, or a `name` with a `turn` (rad,
/// counter-clockwise about the origin) and a `shift` (m) after it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformTable {
    pub name: String,
    pub shift: Option<[f64; 2]>,
    pub turn: Option<f64>,
}

/// The transforms of a `[robustness]` table, checked: presets known, names distinct and usable
/// in a world's name.
fn transforms(spec: &RobustnessSpec) -> Result<Vec<Transform>, StudyError> {
    use crate::world::transform::{preset, Rigid};
    let mut out: Vec<Transform> = Vec::new();
    for (i, t) in spec.transforms.iter().enumerate() {
        let bad = |what| StudyError::TransformSpec { transform: i, what };
        let (name, rigid) = match t {
            TransformSpec::Preset(name)
            | TransformSpec::Table(TransformTable {
                name,
                shift: None,
                turn: None,
            }) => {
                let r = preset(name).ok_or_else(|| StudyError::TransformPreset {
                    transform: i,
                    name: name.clone(),
                })?;
                (name, r)
            }
            TransformSpec::Table(TransformTable {
                name,
                shift: Some(shift),
                turn: Some(turn),
            }) => {
                if !(shift.iter().all(|x| x.is_finite()) && turn.is_finite()) {
                    return Err(bad("`shift` and `turn` must be finite"));
                }
                let r = Rigid {
                    shift_m: *shift,
                    turn_rad: *turn,
                };
                (name, r)
            }
            TransformSpec::Table(_) => {
                return Err(bad(
                    "give both `shift` (m) and `turn` (rad), or neither for a preset",
                ))
            }
        };
        let usable = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if name.is_empty() || !name.chars().all(usable) {
            return Err(bad(
                "a transform's name is letters, digits, `_` and `-` (it ends its worlds' names)",
            ));
        }
        if out.iter().any(|o| o.name == *name) {
            return Err(bad("two transforms have this name"));
        }
        out.push(Transform {
            name: name.clone(),
            rigid,
        });
    }
    Ok(out)
}

/// One `[[automata]]` entry: an automaton's `file`, or a `reference` controller of hexa's own
/// ([`REFERENCES`]).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutomatonSpec {
    pub file: Option<String>,
    pub reference: Option<String>,
    pub name: Option<String>,
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<f64>>,
    #[serde(default)]
    pub samples: u32,
    #[serde(default)]
    pub ranges: BTreeMap<String, [f64; 2]>,
}

/// The reference controllers a study may list beside its automata (`reference = "NAME"`), each
/// an automaton of hexa's own: its name and its text.
pub const REFERENCES: &[(&str, &str)] = &[("replanner", include_str!("replanner.ha"))];

/// What an `[[automata]]` entry runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AutomatonSource<'a> {
    /// An automaton's file, as written (relative to the study file).
    File(&'a str),
    /// A reference controller: its name and its automaton's text.
    Reference(&'static str, &'static str),
}

impl AutomatonSpec {
    /// What the `i`-th entry runs: exactly one of `file` and `reference`, a reference known.
    pub fn source(&self, i: usize) -> Result<AutomatonSource<'_>, StudyError> {
        match (&self.file, &self.reference) {
            (Some(f), None) => Ok(AutomatonSource::File(f)),
            (None, Some(r)) => REFERENCES
                .iter()
                .find(|(name, _)| name == r)
                .map(|&(name, text)| AutomatonSource::Reference(name, text))
                .ok_or_else(|| StudyError::Reference {
                    automaton: i,
                    name: r.clone(),
                }),
            _ => Err(StudyError::AutomatonKinds { automaton: i }),
        }
    }
}

fn reference_names() -> String {
    let names: Vec<String> = REFERENCES.iter().map(|(n, _)| format!("`{n}`")).collect();
    names.join(", ")
}

/// One path or several.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum Paths {
    One(String),
    Many(Vec<String>),
}

impl Paths {
    pub fn list(&self) -> Vec<String> {
        match self {
            Paths::One(p) => vec![p.clone()],
            Paths::Many(v) => v.clone(),
        }
    }
}

/// One `[[worlds]]` entry: `files`, `generate` or `import`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    pub files: Option<Paths>,
    pub generate: Option<String>,
    pub count: Option<u32>,
    pub seed: Option<u64>,
    pub size: Option<f64>,
    pub import: Option<String>,
    pub scen: Option<String>,
    pub rows: Option<Vec<usize>>,
    pub cell: Option<f64>,
    pub spacing: Option<f64>,
}

/// What a `[[worlds]]` entry is.
pub enum WorldSource<'a> {
    Files(Vec<String>),
    Generate(crate::world::generate::Kind, &'a WorldSpec),
    Import { map: &'a str, scen: &'a str },
}

impl WorldSpec {
    /// Which kind of entry this is, the `i`-th; an error for none or more than one, or keys of
    /// another kind.
    pub fn source(&self, i: usize) -> Result<WorldSource<'_>, StudyError> {
        let kinds = [
            self.files.is_some(),
            self.generate.is_some(),
            self.import.is_some(),
        ];
        if kinds.iter().filter(|k| **k).count() != 1 {
            return Err(StudyError::WorldKinds { world: i });
        }
        let stray = |keys: &[(&'static str, bool)]| -> Result<(), StudyError> {
            match keys.iter().find(|(_, given)| *given) {
                Some((key, _)) => Err(StudyError::StrayKey { world: i, key }),
                None => Ok(()),
            }
        };
        let gen_keys = [
            ("count", self.count.is_some()),
            ("seed", self.seed.is_some()),
            ("size", self.size.is_some()),
        ];
        let import_keys = [
            ("scen", self.scen.is_some()),
            ("rows", self.rows.is_some()),
            ("cell", self.cell.is_some()),
            ("spacing", self.spacing.is_some()),
        ];
        if let Some(files) = &self.files {
            stray(&gen_keys)?;
            stray(&import_keys)?;
            return Ok(WorldSource::Files(files.list()));
        }
        if let Some(kind) = &self.generate {
            stray(&import_keys)?;
            let k = crate::world::generate::Kind::from_name(kind).ok_or_else(|| {
                StudyError::WorldKind {
                    world: i,
                    kind: kind.clone(),
                }
            })?;
            return Ok(WorldSource::Generate(k, self));
        }
        stray(&gen_keys)?;
        let map = self.import.as_deref().unwrap_or_default();
        let scen = (self.scen.as_deref()).ok_or(StudyError::NoScen { world: i })?;
        Ok(WorldSource::Import { map, scen })
    }
}

/// Reads a study file's text, with the places of its settings; the error says where (line
/// and column) and what.
pub fn parse_spec(text: &str) -> Result<StudySpec, StudyError> {
    let mut spec: StudySpec = toml::from_str(text).map_err(|e| StudyError::Toml(Box::new(e)))?;
    let keys = ["until", "dt"].map(|k| (k.to_string(), vec![k]));
    let options = (spec.detectors.keys()).map(|k| (format!("detectors.{k}"), vec!["detectors", k]));
    let places: BTreeMap<String, Origin> = (keys.into_iter().chain(options))
        .filter_map(|(key, path)| {
            let span = value_span(text, &path)?;
            Some((key.clone(), Origin::in_study(text, key, span)))
        })
        .collect();
    spec.places = places;
    Ok(spec)
}

/// An automaton of a study: its name, text and parameter sets (each a list of overrides; one
/// empty set when none is swept).
#[derive(Debug, Clone, PartialEq)]
pub struct AutomatonInput {
    pub name: String,
    pub text: String,
    pub params: Vec<Vec<Override>>,
}

/// A world of a study: its name, its scenario text, and a published optimal length (m) where
/// the world has one (an imported benchmark problem); otherwise the grid's is used.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldInput {
    pub name: String,
    pub text: String,
    pub published_optimal_m: Option<f64>,
}

/// A robot setting a study may sweep, as `robot.KEY` in a grid or ranges.
struct RobotSetting {
    name: &'static str,
    /// What its values must be, for the error.
    what: &'static str,
    admits: fn(f64) -> bool,
    set: fn(&mut crate::world::Scenario, f64),
}

/// The robot settings a study may sweep: the one table the checks and the runs read.
const ROBOT_SETTINGS: &[RobotSetting] = &[
    RobotSetting {
        name: "robot.reference_offset",
        what: "non-zero (L, m)",
        admits: |v| v != 0.0,
        set: |s, v| s.robot.reference_offset = v,
    },
    RobotSetting {
        name: "sensor.range",
        what: "positive (the sensor's range, m)",
        admits: |v| v > 0.0 && v.is_finite(),
        set: |s, v| s.sensor.range = v,
    },
    RobotSetting {
        name: "sensor.block",
        what: "positive (b, m)",
        admits: |v| v > 0.0 && v.is_finite(),
        set: |s, v| s.sensor.block = v,
    },
    RobotSetting {
        name: "sensor.cell",
        what: "positive (the map's cell, m)",
        admits: |v| v > 0.0 && v.is_finite(),
        set: |s, v| s.sensor.cell = v,
    },
];

/// Whether a name of a grid or ranges is a setting of every world's robot or sensor
/// (`robot.KEY`, `sensor.KEY`) rather than an automaton's parameter (whose names have no dot).
fn is_world_setting(name: &str) -> bool {
    name.starts_with("robot.") || name.starts_with("sensor.")
}

fn robot_setting(name: &str) -> Option<&'static RobotSetting> {
    ROBOT_SETTINGS.iter().find(|r| r.name == name)
}

/// A robot setting's name and values checked, in the `table` of the `automaton`-th entry;
/// nothing to check for an automaton parameter.
fn check_robot_setting(
    automaton: usize,
    table: &'static str,
    name: &str,
    values: &[f64],
) -> Result<(), StudyError> {
    if !is_world_setting(name) {
        return Ok(());
    }
    let Some(r) = robot_setting(name) else {
        return Err(StudyError::RobotSetting {
            automaton,
            table,
            name: name.to_string(),
        });
    };
    match values.iter().find(|v| !(r.admits)(**v)) {
        Some(v) => Err(StudyError::RobotValue {
            automaton,
            table,
            name: name.to_string(),
            value: *v,
            what: r.what,
        }),
        None => Ok(()),
    }
}

/// Applies the robot settings of `set` (`robot.KEY`, checked by `param_sets`) to `scenario`.
fn apply_robot_settings(scenario: &mut crate::world::Scenario, set: &[Override]) {
    for o in set {
        if let (Some(r), Value::Real(v)) = (robot_setting(&o.name), &o.value) {
            (r.set)(scenario, *v);
        }
    }
}

/// The parameter sets of the `automaton`-th entry: the grid's combinations (names in order)
/// crossed with `samples` uniform draws from `ranges` (drawn from the study's seed and the
/// automaton's position, so adding a world changes no sample).
pub fn param_sets(
    spec: &AutomatonSpec,
    study_seed: u64,
    automaton: usize,
) -> Result<Vec<Vec<Override>>, StudyError> {
    let named = |name: &String| name.clone();
    for (name, values) in &spec.grid {
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            let name = named(name);
            return Err(StudyError::EmptyGrid { automaton, name });
        }
        check_robot_setting(automaton, "grid", name, values)?;
    }
    for (name, [lo, hi]) in &spec.ranges {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            let name = named(name);
            return Err(StudyError::BadRange { automaton, name });
        }
        if spec.grid.contains_key(name) {
            let name = named(name);
            return Err(StudyError::InGridToo { automaton, name });
        }
        // A range of a robot setting must not cross a value it refuses (L = 0).
        let crosses = is_world_setting(name) && *lo <= 0.0 && *hi >= 0.0;
        let ends = if crosses { vec![0.0] } else { vec![*lo, *hi] };
        check_robot_setting(automaton, "ranges", name, &ends)?;
    }
    if spec.ranges.is_empty() != (spec.samples == 0) {
        return Err(StudyError::SamplesAndRanges { automaton });
    }
    let mut sets: Vec<Vec<Override>> = vec![Vec::new()];
    for (name, values) in &spec.grid {
        sets = sets
            .iter()
            .flat_map(|set| {
                values.iter().map(move |v| {
                    let mut s = set.clone();
                    s.push(Override {
                        name: name.clone(),
                        value: Value::Real(*v),
                    });
                    s
                })
            })
            .collect();
    }
    if spec.samples > 0 {
        let mut rng = Pcg64::seed_from_u64(run_seed(study_seed, u64::MAX - automaton as u64));
        let draws: Vec<Vec<Override>> = (0..spec.samples)
            .map(|_| {
                spec.ranges
                    .iter()
                    .map(|(name, [lo, hi])| Override {
                        name: name.clone(),
                        value: Value::Real(if lo == hi {
                            *lo
                        } else {
                            rng.random_range(*lo..*hi)
                        }),
                    })
                    .collect()
            })
            .collect();
        sets = sets
            .iter()
            .flat_map(|set| {
                draws.iter().map(move |d| {
                    let mut s = set.clone();
                    s.extend(d.iter().cloned());
                    s.sort_by(|a, b| a.name.cmp(&b.name));
                    s
                })
            })
            .collect();
    }
    Ok(sets)
}

/// A name of an automaton's `grid` or `ranges` that no run could set.
#[derive(Debug, Clone, PartialEq)]
pub struct Unsettable {
    /// `grid` or `ranges`.
    pub table: &'static str,
    pub name: String,
    /// The automaton's name.
    pub automaton: String,
    /// Why its override fails.
    pub kind: OverrideErrorKind,
    /// The automaton's real parameters, by name.
    pub reals: Vec<String>,
}

impl std::fmt::Display for Unsettable {
    /// Why, in words: "`navigation` has no parameter `zetta` (its real parameters: …)".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (automaton, name) = (&self.automaton, &self.name);
        let theirs = if self.reals.is_empty() {
            "it has no real parameter".to_string()
        } else {
            let quoted: Vec<String> = self.reals.iter().map(|r| format!("`{r}`")).collect();
            format!("its real parameters: {}", quoted.join(", "))
        };
        match &self.kind {
            OverrideErrorKind::Unknown => {
                write!(f, "`{automaton}` has no parameter `{name}` ({theirs})")
            }
            OverrideErrorKind::NotAParameter { what, .. } => write!(
                f,
                "`{name}` is {what} of `{automaton}`, not a parameter ({theirs})"
            ),
            OverrideErrorKind::WrongType { expected, .. } => write!(
                f,
                "`{name}` is a `{expected}` parameter of `{automaton}`; a study sweeps reals"
            ),
        }
    }
}

/// The names of `spec`'s `grid` and `ranges` that the automaton `text` has no real parameter
/// of, in the study file's order of tables (grid, then ranges) and names; `robot.KEY` names
/// are the robot's (`param_sets` checks them). Empty when the automaton does not load: its runs
/// then say why.
pub fn unsettable(spec: &AutomatonSpec, text: &str) -> Vec<Unsettable> {
    let names: Vec<(&'static str, &String)> = (spec.grid.keys().map(|n| ("grid", n)))
        .chain(spec.ranges.keys().map(|n| ("ranges", n)))
        .filter(|(_, n)| !is_world_setting(n))
        .collect();
    if names.is_empty() {
        return Vec::new();
    }
    let Some(model) = hexa_core::load(text, &[], crate::ports::hexapod()).model else {
        return Vec::new();
    };
    let overrides: Vec<Override> = names
        .iter()
        .map(|(_, name)| Override {
            name: (*name).clone(),
            value: Value::Real(0.0),
        })
        .collect();
    let reals: Vec<String> = (model.params.iter())
        .filter(|p| p.ty == hexa_syntax::ast::Type::Real)
        .map(|p| p.name.clone())
        .collect();
    let mut errors = hexa_core::load(text, &overrides, crate::ports::hexapod()).override_errors;
    errors.sort_by_key(|e| e.index);
    errors.dedup_by_key(|e| e.index);
    errors
        .into_iter()
        .filter_map(|e| {
            let (table, name) = *names.get(e.index)?;
            Some(Unsettable {
                table,
                name: name.clone(),
                automaton: model.name.clone(),
                kind: e.kind,
                reals: reals.clone(),
            })
        })
        .collect()
}

/// Where the name `name` of table `table` (`grid`, `ranges`) of the `automaton`-th
/// `[[automata]]` entry is in a study file's text (its key's byte span), if it is there.
pub fn spec_key_span(
    text: &str,
    automaton: usize,
    table: &str,
    name: &str,
) -> Option<std::ops::Range<usize>> {
    let path = [
        Step::Key("automata".into()),
        Step::Index(automaton),
        Step::Key(table.into()),
        Step::Key(name.into()),
    ];
    key_span(text, &path, false)
}

/// A run's seed from the study's seed and the run's number: a hash of the two (SplitMix64's mixing
/// step; the draws themselves come from PCG, the project's one generator), so
/// neighbouring runs get unrelated seeds; 63 bits, the range of a scenario's noise seed (the
/// run's noise is drawn from it: `hexa run --noise-seed SEED` repeats a row's run).
pub fn run_seed(study_seed: u64, index: u64) -> u64 {
    let mut z = study_seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) >> 1
}

/// A noise setting: its name and the keys handed to the world's `[noise]` table (none: no
/// noise).
#[derive(Debug, Clone, PartialEq)]
pub struct Noise {
    pub name: String,
    pub table: toml::Table,
}

impl Noise {
    /// The settings of a study file's `[[noise]]` entries (one without noise when there are
    /// none).
    pub fn from_tables(tables: &[toml::Table]) -> Result<Vec<Noise>, StudyError> {
        if tables.is_empty() {
            return Ok(vec![Noise {
                name: "none".into(),
                table: toml::Table::new(),
            }]);
        }
        tables
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let mut table = t.clone();
                let name = match table.remove("name") {
                    Some(toml::Value::String(s)) => s,
                    _ => return Err(StudyError::NoiseName { noise: i }),
                };
                if table.contains_key("seed") {
                    return Err(StudyError::NoiseSeed { noise: i });
                }
                Ok(Noise { name, table })
            })
            .collect()
    }

    /// The world's text with this noise at `seed`: unchanged without noise keys, else with a
    /// `[noise]` table appended (the scenario's keys: `obstacle_sigma`, `miss_probability`,
    /// `reference_sigma`; `world::noise`), its `seed` the run's seed (which the run also sets as
    /// its noise seed, over any world's own). A world
    /// with a `[noise]` table of its own then has two, which the scenario reader refuses: the
    /// run's row says so.
    pub fn apply(&self, world_text: &str, seed: u64) -> String {
        if self.table.is_empty() {
            return world_text.to_string();
        }
        let mut table = self.table.clone();
        table.insert("seed".into(), toml::Value::Integer(seed as i64));
        let mut doc = toml::Table::new();
        doc.insert("noise".into(), toml::Value::Table(table));
        format!(
            "{world_text}\n{}",
            toml::to_string(&doc).unwrap_or_default()
        )
    }
}

/// The study-wide settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub seed: u64,
    /// Runs of each combination.
    pub seeds: u32,
    /// Every run's time limit, s, where the study gives it (else each world's).
    pub until: Option<Setting<f64>>,
    /// Every run's step, s, where the study gives it (else each world's).
    pub dt: Option<Setting<f64>>,
    /// The executor's options of every run (`[detectors]`), over each world's.
    pub exec: Vec<Setting<Named>>,
    pub optimal: OptimalSettings,
    /// A run has arrived if its reference point ends within this of the goal, m.
    pub arrive_m: f64,
    /// The transforms each world is repeated under (`[robustness]`), none by default.
    pub transforms: Vec<Transform>,
    /// The share by which a moved world's path ratio may differ from the original's before
    /// the run counts as changed.
    pub tolerance: f64,
}

/// The default arrival radius, m.
pub const DEFAULT_ARRIVE_M: f64 = 0.05;

impl Settings {
    /// The settings a study file gives, with the defaults for the rest; checked (an option of
    /// `[detectors]` against its range with hexa's step: `event_tol`, whose range is below
    /// the step, against each world's in [`Plan::new`]).
    pub fn from_spec(spec: &StudySpec) -> Result<Settings, StudyError> {
        let d = OptimalSettings::default();
        let time = |key: &str, value: Option<f64>| {
            let origin = spec.origin(key, format!("--{key}"));
            value.map(|value| Setting { value, origin })
        };
        let mut exec = Vec::new();
        for (key, value) in &spec.detectors {
            let k = Key::from_name(key)
                .ok_or_else(|| StudyError::UnknownOption { key: key.clone() })?;
            let raw = match value {
                toml::Value::Integer(i) => Raw::Integer(*i),
                toml::Value::Float(x) => Raw::Float(*x),
                toml::Value::String(s) => Raw::String(s),
                toml::Value::Boolean(_) => Raw::Other("a boolean"),
                toml::Value::Datetime(_) => Raw::Other("a datetime"),
                toml::Value::Array(_) => Raw::Other("an array"),
                toml::Value::Table(_) => Raw::Other("a table"),
            };
            let value = k.read(raw).map_err(|error| StudyError::OptionKind {
                key: key.clone(),
                error,
            })?;
            let origin = spec.origin(&format!("detectors.{key}"), k.flag());
            exec.push(Setting { value, origin });
        }
        // In the options' order, whatever the file's: the fingerprint hashes them so.
        exec.sort_by_key(|o: &Setting<Named>| o.value.key());
        let s = Settings {
            seed: spec.seed,
            seeds: spec.seeds.unwrap_or(1),
            until: time("until", spec.until),
            dt: time("dt", spec.dt),
            exec,
            optimal: OptimalSettings {
                clearance_m: spec.clearance.unwrap_or(d.clearance_m),
                resolution_m: spec.resolution.unwrap_or(d.resolution_m),
            },
            arrive_m: spec.arrive.unwrap_or(DEFAULT_ARRIVE_M),
            transforms: spec
                .robustness
                .as_ref()
                .map_or(Ok(Vec::new()), transforms)?,
            tolerance: (spec.robustness.as_ref())
                .and_then(|r| r.tolerance)
                .unwrap_or(summary::DEFAULT_TOLERANCE),
        };
        if s.seeds == 0 {
            return Err(StudyError::Seeds);
        }
        if !(s.tolerance.is_finite() && s.tolerance >= 0.0) {
            return Err(StudyError::Tolerance { value: s.tolerance });
        }
        let value = |t: &Option<Setting<f64>>| t.as_ref().map_or(1.0, |t| t.value);
        for (key, v, ok) in [
            (
                "clearance",
                s.optimal.clearance_m,
                s.optimal.clearance_m >= 0.0,
            ),
            (
                "resolution",
                s.optimal.resolution_m,
                s.optimal.resolution_m > 0.0,
            ),
            ("arrive", s.arrive_m, s.arrive_m > 0.0),
            ("until", value(&s.until), value(&s.until) > 0.0),
            ("dt", value(&s.dt), value(&s.dt) > 0.0),
        ] {
            if !(ok && v.is_finite()) {
                return Err(StudyError::NotPositive { key, value: v });
            }
        }
        let fixed: Vec<Setting<Named>> = (s.exec.iter())
            .filter(|o| o.value.key() != Key::EventTol)
            .cloned()
            .collect();
        let default = |value| Setting {
            value,
            origin: Origin::Default,
        };
        config::executor_options(
            &default(hexa_exec::DEFAULT_DT_S),
            &default(hexa_exec::DEFAULT_UNTIL_S),
            &fixed,
        )
        .map_err(|e| StudyError::Setting(Box::new(e)))?;
        Ok(s)
    }

    /// The text the study's fingerprint hashes of the settings: what a hexa before `[detectors]`
    /// hashed, then each option the study sets, so that the results of a study that sets none
    /// keep their fingerprint.
    fn fingerprinted(&self) -> String {
        let value = |t: &Option<Setting<f64>>| t.as_ref().map(|t| t.value);
        let mut text = format!(
            "Settings {{ seed: {:?}, seeds: {:?}, until_s: {:?}, dt_s: {:?}, optimal: {:?}, arrive_m: {:?} }}",
            self.seed,
            self.seeds,
            value(&self.until),
            value(&self.dt),
            self.optimal,
            self.arrive_m
        );
        for o in &self.exec {
            text.push_str(&format!(" {:?}", o.value));
        }
        text
    }
}

/// A world ready to run: its input, its optimal length (m; `None` when no way keeps the
/// clearance, or the text is no scenario) and its runs' time limit (s: the study's `until`, else
/// the world's `duration`, else hexa's default).
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub input: WorldInput,
    pub optimal_m: Option<f64>,
    pub until_s: f64,
    /// For a world moved by a transform of `[robustness]`: the original's number in
    /// [`Plan::worlds`] and the transform's in [`Settings::transforms`].
    pub moved: Option<(usize, usize)>,
}

/// Every run of a study.
#[derive(Debug, Clone)]
pub struct Plan {
    pub automata: Vec<AutomatonInput>,
    pub worlds: Vec<World>,
    pub noise: Vec<Noise>,
    pub settings: Settings,
    /// Each automaton's first run number.
    offsets: Vec<u64>,
    total: u64,
    /// A hash of everything the rows depend on: a results file of another study is refused.
    pub fingerprint: String,
}

/// What run `index` is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSpec {
    pub index: u64,
    pub automaton: usize,
    pub params: usize,
    pub world: usize,
    /// The seed's number, 0..seeds.
    pub seed_no: u32,
    pub noise: usize,
    pub seed: u64,
}

/// FNV-1a, 64 bits: a stable hash (the standard library's is not stable across releases).
fn fnv(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(0x0000_0100_0000_01B3);
    }
    // A separator, so that ("ab", "c") and ("a", "bc") differ.
    *hash ^= 0xFF;
    *hash = hash.wrapping_mul(0x0000_0100_0000_01B3);
}

/// The reference point of a scenario's start pose, global frame, m (Eq. 24).
pub fn start_reference(s: &Scenario) -> [f64; 2] {
    let p = s.robot.start;
    let l = s.robot.reference_offset;
    [p.x - l * p.theta.sin(), p.y + l * p.theta.cos()]
}

/// A world's optimal length from the reference point's start to the goal (`world::grid`).
pub fn world_optimal(s: &Scenario, settings: OptimalSettings) -> Option<f64> {
    let map = ObstacleMap::from_scenario(s);
    optimal_length(&map, start_reference(s), s.goal_global, settings).ok()
}

/// A moved world's original's number and its transform's (`World::moved`).
type Moved = Option<(usize, usize)>;

/// The worlds of a study with their moved copies: each world, then its copy under each
/// transform (named `WORLD@TRANSFORM`), with the original's number and the transform's.
fn moved_worlds(
    worlds: Vec<WorldInput>,
    transforms: &[Transform],
) -> Result<Vec<(WorldInput, Moved)>, StudyError> {
    if transforms.is_empty() {
        return Ok(worlds.into_iter().map(|w| (w, None)).collect());
    }
    let mut out = Vec::with_capacity(worlds.len() * (1 + transforms.len()));
    for input in worlds {
        let (scenario, _) =
            config::read_scenario(&input.text).map_err(|error| StudyError::World {
                name: input.name.clone(),
                error: Box::new(error),
            })?;
        let base = out.len();
        let copies = transforms
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let moved =
                    t.rigid
                        .scenario(&scenario)
                        .map_err(|error| StudyError::WorldTransform {
                            name: input.name.clone(),
                            error,
                        })?;
                let name = format!("{}@{}", input.name, t.name);
                let copy = WorldInput {
                    name,
                    text: moved.to_toml(),
                    published_optimal_m: input.published_optimal_m,
                };
                Ok((copy, Some((base, k))))
            })
            .collect::<Result<Vec<_>, StudyError>>()?;
        out.push((input, None));
        out.extend(copies);
    }
    Ok(out)
}

impl Plan {
    /// The plan of the given automata, worlds and noise settings; the worlds' optimal lengths
    /// are computed here. An error for no automaton or no world, or a world that is no scenario
    /// (named).
    pub fn new(
        automata: Vec<AutomatonInput>,
        worlds: Vec<WorldInput>,
        noise: Vec<Noise>,
        settings: Settings,
    ) -> Result<Plan, StudyError> {
        if automata.is_empty() {
            return Err(StudyError::NoAutomaton);
        }
        if worlds.is_empty() {
            return Err(StudyError::NoWorld);
        }
        let worlds = moved_worlds(worlds, &settings.transforms)?;
        // The optimal lengths, one search per world (a moved world's is its original's, set
        // below), on every core; each world's settings resolved with the study's, as its runs
        // resolve them.
        use rayon::prelude::*;
        let mut worlds = worlds
            .into_par_iter()
            .map(|(input, moved)| {
                let name = || input.name.clone();
                let (scenario, places) =
                    config::read_scenario(&input.text).map_err(|error| StudyError::World {
                        name: name(),
                        error: Box::new(error),
                    })?;
                let given = Given {
                    dt: settings.dt.clone(),
                    until: settings.until.clone(),
                    exec: &settings.exec,
                };
                let run = config::settings(given, Some((&scenario, &places, &input.text)))
                    .map_err(|error| StudyError::WorldSetting {
                        name: name(),
                        error: Box::new(error),
                    })?;
                let optimal_m = match moved {
                    Some(_) => None,
                    None => input
                        .published_optimal_m
                        .or_else(|| world_optimal(&scenario, settings.optimal)),
                };
                Ok(World {
                    input,
                    optimal_m,
                    until_s: run.until.value,
                    moved,
                })
            })
            .collect::<Result<Vec<World>, StudyError>>()?;
        for i in 0..worlds.len() {
            if let Some((base, _)) = worlds[i].moved {
                worlds[i].optimal_m = worlds[base].optimal_m;
            }
        }
        let per_set = worlds.len() as u64 * u64::from(settings.seeds) * noise.len() as u64;
        let mut offsets = Vec::with_capacity(automata.len());
        let mut total = 0u64;
        for a in &automata {
            offsets.push(total);
            total += a.params.len().max(1) as u64 * per_set;
        }
        let mut h = 0xCBF2_9CE4_8422_2325u64;
        for a in &automata {
            fnv(&mut h, a.name.as_bytes());
            fnv(&mut h, a.text.as_bytes());
            for set in &a.params {
                for o in set {
                    fnv(&mut h, o.to_string().as_bytes());
                }
                fnv(&mut h, b";");
            }
        }
        for w in &worlds {
            fnv(&mut h, w.input.name.as_bytes());
            fnv(&mut h, w.input.text.as_bytes());
            fnv(&mut h, format!("{:?}", w.optimal_m).as_bytes());
        }
        for n in &noise {
            fnv(&mut h, n.name.as_bytes());
            fnv(&mut h, n.table.to_string().as_bytes());
        }
        fnv(&mut h, settings.fingerprinted().as_bytes());
        Ok(Plan {
            automata,
            worlds,
            noise,
            settings,
            offsets,
            total,
            fingerprint: format!("{h:016x}"),
        })
    }

    /// The runs' time limit: the study's, and the least and greatest of the worlds'.
    pub fn time_limit(&self) -> summary::TimeLimit {
        let limits = self.worlds.iter().map(|w| w.until_s);
        summary::TimeLimit {
            study_s: self.settings.until.as_ref().map(|u| u.value),
            least_s: limits.clone().fold(f64::INFINITY, f64::min),
            greatest_s: limits.fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// The number of runs.
    pub fn len(&self) -> u64 {
        self.total
    }

    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// The number of the run of these indices (the inverse of [`Plan::spec`]).
    fn index_of(
        &self,
        automaton: usize,
        params: usize,
        world: usize,
        seed_no: u32,
        noise: usize,
    ) -> u64 {
        let seeds = u64::from(self.settings.seeds);
        let per_world = seeds * self.noise.len() as u64;
        self.offsets[automaton]
            + (params as u64 * self.worlds.len() as u64 + world as u64) * per_world
            + u64::from(seed_no) * self.noise.len() as u64
            + noise as u64
    }

    /// What run `index` (< `len()`) is.
    pub fn spec(&self, index: u64) -> RunSpec {
        let automaton = self.offsets.partition_point(|&o| o <= index) - 1;
        let mut rest = index - self.offsets[automaton];
        let noise = (rest % self.noise.len() as u64) as usize;
        rest /= self.noise.len() as u64;
        let seed_no = (rest % u64::from(self.settings.seeds)) as u32;
        rest /= u64::from(self.settings.seeds);
        let world = (rest % self.worlds.len() as u64) as usize;
        let params = (rest / self.worlds.len() as u64) as usize;
        // A moved world's run has its original's seed: the two differ by the transform alone.
        let seeded = match self.worlds[world].moved {
            Some((base, _)) => self.index_of(automaton, params, base, seed_no, noise),
            None => index,
        };
        RunSpec {
            index,
            automaton,
            params,
            world,
            seed_no,
            noise,
            seed: run_seed(self.settings.seed, seeded),
        }
    }

    /// The overrides of a run, and its world's text with its noise.
    fn inputs(&self, r: &RunSpec) -> (&[Override], String) {
        let set = self.automata[r.automaton]
            .params
            .get(r.params)
            .map_or(&[][..], |s| &s[..]);
        let text = self.noise[r.noise].apply(&self.worlds[r.world].input.text, r.seed);
        (set, text)
    }

    /// Runs run `index`. `stop` is asked after every step; a run it stops gives no row (`None`).
    pub fn run(&self, index: u64, stop: &(dyn Fn() -> bool + Sync)) -> Option<Row> {
        let started = Instant::now();
        let r = self.spec(index);
        let a = &self.automata[r.automaton];
        let world = &self.worlds[r.world];
        let (set, text) = self.inputs(&r);
        let mut row = Row {
            index,
            study: self.fingerprint.clone(),
            automaton: a.name.clone(),
            world: world.input.name.clone(),
            params: params_text(set),
            seed: r.seed,
            noise: self.noise[r.noise].name.clone(),
            end: RunEnd::Error,
            optimal_m: world.optimal_m,
            runs: self.total,
            ..Row::default()
        };
        match self.execute(&r, set, &text, &mut row, stop) {
            Ok(()) => {}
            Err(RowEnd::Interrupted) => return None,
            Err(RowEnd::Error(e)) => row.message = e.to_string(),
        }
        row.wall_s = started.elapsed().as_secs_f64();
        Some(row)
    }

    /// A run's configuration: the world's text with the run's noise, the study's settings over
    /// it, the run's parameters; an automaton that can drive the robot.
    fn configure(
        &self,
        set: &[Override],
        text: &str,
        automaton: &str,
        seed: u64,
    ) -> Result<Config, RunError> {
        let request = Request {
            automaton,
            scenario: Some(text),
            default_world: true,
            dt: self.settings.dt.clone(),
            until: self.settings.until.clone(),
            exec: self.settings.exec.clone(),
            set,
            noise_seed: Some(seed),
            safety_param_given: false,
        };
        let config = Config::resolve(&request).map_err(|error| RunError::Config {
            error: Box::new(error),
        })?;
        if config.model().is_none() || config.loaded.has_errors() {
            let first = (config.loaded.diagnostics.iter())
                .chain(config.problems.iter().map(|p| &p.diagnostic))
                .find(|d| d.is_error())
                .map(|d| Box::new(d.clone()));
            return Err(RunError::CannotRun { first });
        }
        if !config.uses_ports {
            return Err(RunError::NoPorts);
        }
        Ok(config)
    }

    /// The run itself.
    fn execute(
        &self,
        r: &RunSpec,
        set: &[Override],
        text: &str,
        row: &mut Row,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<(), RowEnd> {
        let a = &self.automata[r.automaton];
        // `robot.KEY` names set the world's robot; the rest are the automaton's parameters.
        let (robot, params): (Vec<Override>, Vec<Override>) =
            set.iter().cloned().partition(|o| is_world_setting(&o.name));
        let config = self.configure(&params, text, &a.text, r.seed)?;
        let options = config.options();
        let model = config.model().expect("checked in configure");
        let world_scenario = config
            .robot_scenario()
            .expect("a robot automaton has a scenario");
        // The world's scenario as it is, or a copy with the run's robot settings.
        let scenario: std::borrow::Cow<crate::world::Scenario> = if robot.is_empty() {
            std::borrow::Cow::Borrowed(world_scenario)
        } else {
            let mut s = world_scenario.clone();
            apply_robot_settings(&mut s, &robot);
            std::borrow::Cow::Owned(s)
        };
        let moves_start = robot.iter().any(|o| o.name.starts_with("robot."));
        if moves_start && self.worlds[r.world].input.published_optimal_m.is_none() {
            // Another L starts the reference point elsewhere: its own shortest way.
            row.optimal_m = world_optimal(&scenario, self.settings.optimal);
        }
        let code = compile(model, CompileOptions::default());
        let (plant, state) = crate::prepare(&scenario, options.dt_s).map_err(RunError::Start)?;
        let ex = hexa_exec::Executor::new(model, &code, &plant, state, options)
            .map_err(RunError::Setup)?;
        let mut stats = StatsObserver::new(&plant);
        let summary = ex.run(&mut (&mut stats, &mut Stop(stop)));
        if summary.end == End::Interrupted {
            return Err(RowEnd::Interrupted);
        }
        let s = stats.stats;
        row.sim_time_s = summary.t_end_s;
        row.path_cog_m = s.path_length_m;
        row.path_reference_m = s.reference_path_length_m;
        row.ratio = row
            .optimal_m
            .filter(|o| *o > 0.0)
            .map(|o| s.reference_path_length_m / o);
        let finite = |x: f64| Some(x).filter(|x| x.is_finite());
        row.clearance_reference_m = finite(s.closest_reference_m);
        row.clearance_cog_m = finite(s.closest_cog_m);
        row.goal_distance_m = s.goal_distance_m;
        row.transitions = summary.switches.iter().sum();
        row.switches = summary
            .switches
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(i, n)| {
                format!(
                    "{}={n}",
                    model.edge_label(hexa_core::sema::model::EdgeId(i as u32))
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        row.findings = findings(model, &summary);
        let near = s
            .goal_distance_m
            .is_some_and(|d| d <= self.settings.arrive_m);
        row.end = match &summary.end {
            End::AtRest(_) | End::TimeLimit if near => RunEnd::Arrived,
            End::TimeLimit => RunEnd::TimeLimit,
            End::AtRest(_) => RunEnd::AtRest,
            End::Chattering(_) => RunEnd::Chattering,
            End::Stall(_) => RunEnd::Stall,
            End::Zeno(_) => RunEnd::Zeno,
            End::Error(ExecError::Blocked { .. }) => RunEnd::Blocked,
            End::Error(_) | End::Interrupted => RunEnd::Error,
        };
        if let End::Error(e) = &summary.end {
            row.message = e.message(model);
        }
        Ok(())
    }

    /// Runs run `index` again and returns its trajectory plot (the study's worst runs are drawn
    /// so: the rows keep no traces).
    pub fn trajectory(
        &self,
        index: u64,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Option<TrajectoryPlot> {
        let r = self.spec(index);
        let (set, text) = self.inputs(&r);
        let config = self
            .configure(set, &text, &self.automata[r.automaton].text, r.seed)
            .ok()?;
        let options = config.options();
        let model = config.model()?;
        let scenario = config.robot_scenario()?;
        let code = compile(model, CompileOptions::default());
        let (plant, state) = crate::prepare(scenario, options.dt_s).ok()?;
        let ex = hexa_exec::Executor::new(model, &code, &plant, state, options).ok()?;
        let parts = crate::stats::TrackParts {
            paths: true,
            series: false,
            snapshot_every_s: None,
        };
        let mut tracks = Tracks::new(&plant, parts);
        ex.run(&mut (&mut tracks, &mut Stop(stop)));
        tracks.finish();
        let title = format!(
            "#{index} {} on {}",
            self.automata[r.automaton].name, self.worlds[r.world].input.name
        );
        let safety = (scenario.plot.safety_param.as_deref())
            .and_then(|name| crate::stats::safety_circle(model, name));
        Some(tracks.trajectory_plot(model, scenario, title, safety))
    }
}

/// Why a run gave no result of its own: its row's `message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The world with the run's noise and settings is no run's configuration.
    #[error("configuration: {error}{}", setting_origin(error))]
    Config { error: Box<ConfigError> },
    /// The automaton has errors with the run's parameters; the first.
    #[error("the automaton cannot run: {}", first.as_ref().map_or("the automaton has errors", |d| d.message.as_str()))]
    CannotRun { first: Option<Box<Diagnostic>> },
    #[error("the automaton drives no robot (it declares no ports)")]
    NoPorts,
    /// The robot cannot start in the world.
    #[error("{0}")]
    Start(StartError),
    /// The executor refused the run.
    #[error("{0}")]
    Setup(SetupError),
}

/// Where a setting out of its range was given, for a row's message: ` (the study file's line
/// 3, column 9)`.
fn setting_origin(e: &ConfigError) -> String {
    match e {
        ConfigError::Setting { origin, .. } if *origin != Origin::Default => format!(" ({origin})"),
        _ => String::new(),
    }
}

/// How a run ended without a result: interrupted (no row), or an error (its row says which).
#[derive(Debug, Clone, PartialEq)]
pub enum RowEnd {
    Interrupted,
    Error(RunError),
}

impl From<RunError> for RowEnd {
    fn from(e: RunError) -> RowEnd {
        RowEnd::Error(e)
    }
}

/// An observer that asks the run to stop when `stop` says so.
struct Stop<'a>(&'a (dyn Fn() -> bool + Sync));

impl<S> hexa_exec::Observer<S> for Stop<'_> {
    fn record(&mut self, _: &hexa_exec::Record<'_, S>) {}
    fn stop_requested(&mut self) -> bool {
        (self.0)()
    }
}

/// The detectors' findings of a run, in words, `; `-separated.
fn findings(model: &Model, s: &hexa_exec::Summary) -> String {
    let mut out: Vec<String> = s.chattering.iter().map(|c| c.describe(model)).collect();
    out.extend(s.zeno.iter().map(|z| z.describe(model)));
    out.extend(s.stall.iter().map(|z| z.describe(model)));
    out.join("; ")
}

/// A parameter set as text: `name=value` by name, space-separated (values as Rust prints them:
/// the shortest text that reads back to the same number).
pub fn params_text(set: &[Override]) -> String {
    let mut v: Vec<String> = set.iter().map(|o| o.to_string()).collect();
    v.sort();
    v.join(" ")
}

/// How a run ended, as its row says it (`time-limit`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunEnd {
    /// Within the study's `arrive` of the goal, at rest or at the time limit.
    Arrived,
    TimeLimit,
    /// At rest away from the goal.
    AtRest,
    /// An invariant failed with no edge enabled.
    Blocked,
    Chattering,
    Stall,
    Zeno,
    /// Another error, or no run (the row's `message` says why).
    #[default]
    Error,
}

impl RunEnd {
    /// As the row writes it.
    pub fn name(self) -> &'static str {
        match self {
            RunEnd::Arrived => "arrived",
            RunEnd::TimeLimit => "time-limit",
            RunEnd::AtRest => "at-rest",
            RunEnd::Blocked => "blocked",
            RunEnd::Chattering => "chattering",
            RunEnd::Stall => "stall",
            RunEnd::Zeno => "zeno",
            RunEnd::Error => "error",
        }
    }
    /// The end a row writes as `name`.
    pub fn from_name(name: &str) -> Option<RunEnd> {
        use RunEnd::*;
        [
            Arrived, TimeLimit, AtRest, Blocked, Chattering, Stall, Zeno, Error,
        ]
        .into_iter()
        .find(|e| e.name() == name)
    }
}

/// One run's record: a row of the results file (CSV or JSON lines). Lengths in m, times in s.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The run's number in the study.
    pub index: u64,
    /// The study's fingerprint ([`Plan::fingerprint`]).
    pub study: String,
    pub automaton: String,
    pub world: String,
    /// The parameter overrides ([`params_text`]).
    pub params: String,
    pub seed: u64,
    pub noise: String,
    /// How it ended.
    pub end: RunEnd,
    pub sim_time_s: f64,
    /// The CoG's and the reference point's path lengths.
    pub path_cog_m: f64,
    pub path_reference_m: f64,
    /// The world's optimal length (reference point's start to the goal).
    pub optimal_m: Option<f64>,
    /// path_reference_m / optimal_m.
    pub ratio: Option<f64>,
    /// The least distance from the reference point, and from the CoG, to an obstacle point
    /// (none without obstacles).
    pub clearance_reference_m: Option<f64>,
    pub clearance_cog_m: Option<f64>,
    /// The reference point's distance to the goal at the end.
    pub goal_distance_m: Option<f64>,
    /// Switches per edge (`from -> to=count`, `; `-separated, edges that fired).
    pub switches: String,
    pub transitions: u64,
    /// The detectors' findings.
    pub findings: String,
    /// The error, for a run that ended in one.
    pub message: String,
    /// Wall-clock time of the run (not part of the determinism).
    pub wall_s: f64,
    /// The study's number of runs ([`Plan::len`]), so that a merge of shards can tell which are
    /// absent; 0 in a row written before rows held it.
    #[serde(default)]
    pub runs: u64,
}

impl Row {
    /// The row with its wall time zeroed: what must agree bit for bit between two runs.
    pub fn without_wall_time(&self) -> Row {
        Row {
            wall_s: 0.0,
            ..self.clone()
        }
    }
}

/// A shard: the runs whose number is `index` modulo `count` (0 ≤ index < count).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    pub fn contains(self, run: u64) -> bool {
        run % self.count == self.index
    }
}

/// The most shards [`absent_shards`] considers.
pub const MAX_SHARD_GUESS: u64 = 64;

/// Which shards of a study of `total` runs the runs `absent` (increasing, each < `total`) are,
/// when they are whole shards: the residues K of the fewest shards N (2 ≤ N ≤
/// [`MAX_SHARD_GUESS`], each shard of 2 runs at least) such that the absent runs are exactly those
/// of shards K/N. `None` when no N makes them so (or none is absent): runs missing from
/// shards cut short, say.
pub fn absent_shards(total: u64, absent: &[u64]) -> Option<(Vec<u64>, u64)> {
    if absent.is_empty() || absent.len() as u64 >= total {
        return None;
    }
    (2..=MAX_SHARD_GUESS.min(total / 2)).find_map(|n| {
        let mut count = vec![0u64; n as usize];
        for &i in absent {
            count[(i % n) as usize] += 1;
        }
        // Shard K/N holds the runs K, K + N, …: ⌈(total − K) / N⌉ of them.
        let whole = |k: u64| count[k as usize] == (total - k).div_ceil(n);
        let shards: Vec<u64> = (0..n).filter(|&k| count[k as usize] > 0).collect();
        shards.iter().all(|&k| whole(k)).then_some((shards, n))
    })
}

/// A shard that is no `K/N` with 0 ≤ K < N.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    #[error("a shard is K/N (0 <= K < N), not `{0}`")]
    Form(String),
    #[error("the shard's K must be a whole number, not `{0}`")]
    K(String),
    #[error("the shard's N must be a whole number, not `{0}`")]
    N(String),
    #[error("a shard K/N needs 0 <= K < N, not {k}/{n}")]
    Range { k: u64, n: u64 },
}

impl std::str::FromStr for Shard {
    type Err = ShardError;

    /// `K/N` with 0 ≤ K < N.
    fn from_str(s: &str) -> Result<Shard, ShardError> {
        let (k, n) = (s.split_once('/')).ok_or_else(|| ShardError::Form(s.to_string()))?;
        let k: u64 = (k.trim().parse()).map_err(|_| ShardError::K(k.to_string()))?;
        let n: u64 = (n.trim().parse()).map_err(|_| ShardError::N(n.to_string()))?;
        if n == 0 || k >= n {
            return Err(ShardError::Range { k, n });
        }
        Ok(Shard { index: k, count: n })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAVIGATION: &str = include_str!("../../../../automata/navigation.ha");
    const NEAR: &str = "name = \"near\"\nduration = 30.0\ngoal = [0.0, 0.6]\n";
    const NOISY: &str = "name = \"noisy\"\ngoal = [0.0, 0.6]\n[noise]\nobstacle_sigma = 0.01\n";

    fn plan(automata: &[(&str, &str)], noise: &str) -> Plan {
        let spec = parse_spec(&format!("until = 1.0\n{noise}")).unwrap();
        let automata = (automata.iter())
            .map(|(name, text)| AutomatonInput {
                name: name.to_string(),
                text: text.to_string(),
                params: vec![Vec::new()],
            })
            .collect();
        let worlds = [("near", NEAR), ("noisy", NOISY)]
            .map(|(name, text)| WorldInput {
                name: name.into(),
                text: text.into(),
                published_optimal_m: None,
            })
            .into();
        let noise = Noise::from_tables(&spec.noise).unwrap();
        Plan::new(automata, worlds, noise, Settings::from_spec(&spec).unwrap()).unwrap()
    }

    /// The typed end of run `index` of `plan`, and its row's message.
    fn end(plan: &Plan, index: u64, stop: bool) -> (Result<(), RowEnd>, Option<String>) {
        let r = plan.spec(index);
        let (set, text) = plan.inputs(&r);
        let mut row = Row::default();
        let end = plan.execute(&r, set, &text, &mut row, &|| stop);
        (end, plan.run(index, &|| stop).map(|row| row.message))
    }

    #[test]
    fn a_runs_end_is_typed_and_its_row_says_it_in_words() {
        let p = plan(
            &[
                ("navigation", NAVIGATION),
                ("broken", "automaton broken\nbehaviour b {"),
                (
                    "closed",
                    "automaton c\nvar x: real = 0\nbehaviour a { der x = 1 }\ninitial a\n",
                ),
            ],
            "[[noise]]\nname = \"none\"\n[[noise]]\nname = \"some\"\nobstacle_sigma = 0.01\n",
        );
        // navigation: in `near` with and without noise, in `noisy` without; stopped.
        for i in 0..3 {
            assert_eq!(end(&p, i, false), (Ok(()), Some(String::new())), "run {i}");
        }
        assert_eq!(end(&p, 0, true), (Err(RowEnd::Interrupted), None));
        // `noisy` with the noise setting: two `[noise]` tables, no configuration.
        let (e, message) = end(&p, 3, false);
        let Err(RowEnd::Error(RunError::Config { error })) = &e else {
            panic!("{e:?}")
        };
        let ConfigError::Scenario { error, .. } = &**error else {
            panic!("{error:?}")
        };
        assert_eq!(error.kind, crate::world::ScenarioErrorKind::Syntax);
        assert_eq!(message.unwrap(), format!("configuration: {error}"));
        // broken: its first error.
        let (e, message) = end(&p, 4, false);
        let Err(RowEnd::Error(RunError::CannotRun { first: Some(d) })) = &e else {
            panic!("{e:?}")
        };
        assert_eq!(
            message.unwrap(),
            format!("the automaton cannot run: {}", d.message)
        );
        // closed: no robot to drive.
        let (e, message) = end(&p, 8, false);
        assert_eq!(e, Err(RowEnd::Error(RunError::NoPorts)));
        assert_eq!(
            message.unwrap(),
            "the automaton drives no robot (it declares no ports)"
        );
    }

    #[test]
    fn a_study_error_is_at_its_key_or_its_value_in_the_study_file() {
        let text = "seeds = 0\n[[automata]]\nfile = \"a.ha\"\ngrid = { v0 = [] }\n[[worlds]]\ngenerate = \"mazes\"\n[detectors]\nmax_jumps = \"many\"\nmax_jump = 2\n";
        let spec = parse_spec(text).unwrap();
        let at = |e: StudyError| e.place(text);
        assert_eq!(at(Settings::from_spec(&spec).unwrap_err()), Some((8, 13)));
        let e = param_sets(&spec.automata[0], 0, 0).unwrap_err();
        assert_eq!(
            e,
            StudyError::EmptyGrid {
                automaton: 0,
                name: "v0".into()
            }
        );
        assert_eq!(at(e), Some((4, 15)));
        let e = spec.worlds[0].source(0).err().unwrap();
        assert_eq!(at(e), Some((6, 12)));
        assert_eq!(at(StudyError::Seeds), Some((1, 9)));
        assert_eq!(
            at(StudyError::UnknownOption {
                key: "max_jump".into()
            }),
            Some((9, 1))
        );
        assert_eq!(
            at(StudyError::NoiseName { noise: 0 }),
            None,
            "no [[noise]] here"
        );
        assert_eq!(at(StudyError::NoWorld), None);
        // TOML's own errors say their place.
        let e = parse_spec("seed = \"x\"\n").unwrap_err();
        assert_eq!(at(e), Some((1, 8)));
    }

    #[test]
    fn a_shard_that_is_no_k_of_n_says_why() {
        assert_eq!("2/3".parse(), Ok(Shard { index: 2, count: 3 }));
        assert_eq!("3".parse::<Shard>(), Err(ShardError::Form("3".into())));
        assert_eq!("x/3".parse::<Shard>(), Err(ShardError::K("x".into())));
        assert_eq!("1/y".parse::<Shard>(), Err(ShardError::N("y".into())));
        assert_eq!(
            "3/3".parse::<Shard>(),
            Err(ShardError::Range { k: 3, n: 3 })
        );
    }
}
