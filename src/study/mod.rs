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
//! [[automata]]
//! file = "automata/navigation.ha"   # relative to the study file
//! name = "navigation"               # optional: the file's stem
//! grid = { zeta = [1000.0, 10000.0] }   # every combination of these values
//! samples = 4                       # and/or this many random points in `ranges`
//! ranges = { v0 = [0.03, 0.07] }    # uniform, per automaton, from the study's seed
//! # A name `robot.KEY` in the grid or the ranges sets the robot's KEY in every world's
//! # scenario instead: `robot.reference_offset` (L, m, non-zero), e.g.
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
//! ```
//!
//! Runs are numbered automaton by automaton, then parameter set, world, seed number and noise
//! setting (the last fastest). A run's seed is [`run_seed`] of the study's seed and its number,
//! so a run gives the same row whatever runs before or beside it. A noise setting's keys other
//! than `name` are handed to the world as its `[noise]` table with `seed` the run's seed (the
//! noise model is the scenario's).

pub mod summary;

use std::collections::BTreeMap;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::config::{Config, Request};
use crate::exec::{End, ExecError, Options};
use crate::ir::{compile, CompileOptions};
use crate::plot::TrajectoryPlot;
use crate::sema::model::{Model, Value};
use crate::sim::stats::{StatsObserver, Tracks};
use crate::world::grid::{optimal_length, OptimalSettings};
use crate::world::map::ObstacleMap;
use crate::world::scenario::Scenario;
use crate::Override;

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
}

/// One `[[automata]]` entry.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutomatonSpec {
    pub file: String,
    pub name: Option<String>,
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<f64>>,
    #[serde(default)]
    pub samples: u32,
    #[serde(default)]
    pub ranges: BTreeMap<String, [f64; 2]>,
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
    /// Which kind of entry this is; an error (naming the entry, `worlds[i]`) for none or more
    /// than one, or keys of another kind.
    pub fn source(&self, i: usize) -> Result<WorldSource<'_>, String> {
        let at = format!("worlds[{i}]");
        let kinds = [
            self.files.is_some(),
            self.generate.is_some(),
            self.import.is_some(),
        ];
        if kinds.iter().filter(|k| **k).count() != 1 {
            return Err(format!(
                "{at}: give exactly one of `files`, `generate` and `import`"
            ));
        }
        let stray = |keys: &[(&str, bool)]| -> Result<(), String> {
            match keys.iter().find(|(_, given)| *given) {
                Some((k, _)) => Err(format!("{at}: `{k}` does not apply to this kind of entry")),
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
                format!("{at}.generate: `{kind}` is no kind of world (rooms, clutter, maze)")
            })?;
            return Ok(WorldSource::Generate(k, self));
        }
        stray(&gen_keys)?;
        let map = self.import.as_deref().unwrap_or_default();
        let scen = self
            .scen
            .as_deref()
            .ok_or_else(|| format!("{at}: an imported map needs its `scen` file (the problems)"))?;
        Ok(WorldSource::Import { map, scen })
    }
}

/// Reads a study file's text; the error says where (line and column) and what.
pub fn parse_spec(text: &str) -> Result<StudySpec, String> {
    toml::from_str(text).map_err(|e| e.to_string())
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
const ROBOT_SETTINGS: &[RobotSetting] = &[RobotSetting {
    name: "robot.reference_offset",
    what: "non-zero (L, m)",
    admits: |v| v != 0.0,
    set: |s, v| s.robot.reference_offset = v,
}];

fn robot_setting(name: &str) -> Option<&'static RobotSetting> {
    ROBOT_SETTINGS.iter().find(|r| r.name == name)
}

/// A robot setting's name and values checked: `None` for an automaton parameter.
fn robot_setting_error(at: &str, name: &str, values: &[f64]) -> Option<String> {
    if !name.starts_with("robot.") {
        return None;
    }
    let Some(r) = robot_setting(name) else {
        let known: Vec<&str> = ROBOT_SETTINGS.iter().map(|r| r.name).collect();
        return Some(format!(
            "{at}.{name}: not a robot setting a study can sweep (known: {})",
            known.join(", ")
        ));
    };
    values.iter().find(|v| !(r.admits)(**v)).map(|v| {
        format!(
            "{at}.{name}: {v} is not a value of `{name}`: it must be {}",
            r.what
        )
    })
}

/// Applies the robot settings of `set` (`robot.KEY`, checked by `param_sets`) to `scenario`.
fn apply_robot_settings(scenario: &mut crate::world::Scenario, set: &[Override]) {
    for o in set {
        if let (Some(r), Value::Real(v)) = (robot_setting(&o.name), &o.value) {
            (r.set)(scenario, *v);
        }
    }
}

/// The parameter sets of one automaton: the grid's combinations (names in order) crossed with
/// `samples` uniform draws from `ranges` (drawn from the study's seed and the automaton's
/// position, so adding a world changes no sample). `at` names the entry in errors.
pub fn param_sets(
    spec: &AutomatonSpec,
    study_seed: u64,
    automaton: usize,
    at: &str,
) -> Result<Vec<Vec<Override>>, String> {
    for (name, values) in &spec.grid {
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            return Err(format!("{at}.grid.{name}: give one finite value at least"));
        }
        if let Some(e) = robot_setting_error(&format!("{at}.grid"), name, values) {
            return Err(e);
        }
    }
    for (name, [lo, hi]) in &spec.ranges {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(format!(
                "{at}.ranges.{name}: the range must be [lo, hi] with finite lo <= hi"
            ));
        }
        if spec.grid.contains_key(name) {
            return Err(format!("{at}.ranges.{name}: `{name}` is in the grid too"));
        }
        // A range of a robot setting must not cross a value it refuses (L = 0).
        let crosses = name.starts_with("robot.") && *lo <= 0.0 && *hi >= 0.0;
        let ends = if crosses { vec![0.0] } else { vec![*lo, *hi] };
        if let Some(e) = robot_setting_error(&format!("{at}.ranges"), name, &ends) {
            return Err(e);
        }
    }
    if spec.ranges.is_empty() != (spec.samples == 0) {
        return Err(format!(
            "{at}: `samples` and `ranges` go together (samples > 0 draws from the ranges)"
        ));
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
    /// Why, in words: "`navigation` has no parameter `zetta` (its real parameters: …)".
    pub why: String,
}

/// The names of `spec`'s `grid` and `ranges` that the automaton `text` has no real parameter
/// of, in the study file's order of tables (grid, then ranges) and names; `robot.KEY` names
/// are the robot's (`param_sets` checks them). Empty when the automaton does not load: its runs
/// then say why.
pub fn unsettable(spec: &AutomatonSpec, text: &str) -> Vec<Unsettable> {
    let names: Vec<(&'static str, &String)> = (spec.grid.keys().map(|n| ("grid", n)))
        .chain(spec.ranges.keys().map(|n| ("ranges", n)))
        .filter(|(_, n)| !n.starts_with("robot."))
        .collect();
    if names.is_empty() {
        return Vec::new();
    }
    let Some(model) = crate::load(text, &[]).model else {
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
        .filter(|p| p.ty == crate::syntax::ast::Type::Real)
        .map(|p| format!("`{}`", p.name))
        .collect();
    let theirs = if reals.is_empty() {
        "it has no real parameter".to_string()
    } else {
        format!("its real parameters: {}", reals.join(", "))
    };
    let automaton = &model.name;
    let mut errors = crate::load(text, &overrides).override_errors;
    errors.sort_by_key(|e| e.index);
    errors.dedup_by_key(|e| e.index);
    errors
        .into_iter()
        .filter_map(|e| {
            let (table, name) = *names.get(e.index)?;
            use crate::sema::OverrideErrorKind as K;
            let why = match e.kind {
                K::Unknown => format!("`{automaton}` has no parameter `{name}` ({theirs})"),
                K::NotAParameter { what, .. } => {
                    format!("`{name}` is {what} of `{automaton}`, not a parameter ({theirs})")
                }
                K::WrongType { expected, .. } => format!(
                    "`{name}` is a `{expected}` parameter of `{automaton}`; a study sweeps reals"
                ),
            };
            Some(Unsettable {
                table,
                name: name.clone(),
                why,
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
    use toml::de::{DeTable, DeValue};
    fn find<'a, 'i>(
        t: &'a DeTable<'i>,
        key: &str,
    ) -> Option<(std::ops::Range<usize>, &'a DeValue<'i>)> {
        t.iter()
            .find(|(k, _)| k.get_ref().as_ref() == key)
            .map(|(k, v)| (k.span(), v.get_ref()))
    }
    let doc = DeTable::parse(text).ok()?;
    let Some((_, DeValue::Array(entries))) = find(doc.get_ref(), "automata") else {
        return None;
    };
    let DeValue::Table(entry) = entries.get(automaton)?.get_ref() else {
        return None;
    };
    let Some((_, DeValue::Table(table))) = find(entry, table) else {
        return None;
    };
    find(table, name).map(|(span, _)| span)
}

/// A run's seed from the study's seed and the run's number: SplitMix64 of their mix, so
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
    pub fn from_tables(tables: &[toml::Table]) -> Result<Vec<Noise>, String> {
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
                    _ => return Err(format!("noise[{i}]: give its `name` (a string)")),
                };
                if table.contains_key("seed") {
                    return Err(format!(
                        "noise[{i}].seed: the seed is each run's own (from the study's seed)"
                    ));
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub seed: u64,
    /// Runs of each combination.
    pub seeds: u32,
    pub until_s: Option<f64>,
    pub dt_s: Option<f64>,
    pub optimal: OptimalSettings,
    /// A run has arrived if its reference point ends within this of the goal, m.
    pub arrive_m: f64,
}

/// The default arrival radius, m.
pub const DEFAULT_ARRIVE_M: f64 = 0.05;

impl Settings {
    /// The settings a study file gives, with the defaults for the rest; checked.
    pub fn from_spec(spec: &StudySpec) -> Result<Settings, String> {
        let d = OptimalSettings::default();
        let s = Settings {
            seed: spec.seed,
            seeds: spec.seeds.unwrap_or(1),
            until_s: spec.until,
            dt_s: spec.dt,
            optimal: OptimalSettings {
                clearance_m: spec.clearance.unwrap_or(d.clearance_m),
                resolution_m: spec.resolution.unwrap_or(d.resolution_m),
            },
            arrive_m: spec.arrive.unwrap_or(DEFAULT_ARRIVE_M),
        };
        if s.seeds == 0 {
            return Err("`seeds` must be at least 1".into());
        }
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
            (
                "until",
                s.until_s.unwrap_or(1.0),
                s.until_s.unwrap_or(1.0) > 0.0,
            ),
            ("dt", s.dt_s.unwrap_or(1.0), s.dt_s.unwrap_or(1.0) > 0.0),
        ] {
            if !(ok && v.is_finite()) {
                return Err(format!(
                    "`{key}` must be a finite positive number (m or s), not {v}"
                ));
            }
        }
        Ok(s)
    }
}

/// A world ready to run: its input and its optimal length (m; `None` when no way keeps the
/// clearance, or the text is no scenario).
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub input: WorldInput,
    pub optimal_m: Option<f64>,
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

impl Plan {
    /// The plan of the given automata, worlds and noise settings; the worlds' optimal lengths
    /// are computed here. An error for no automaton or no world, or a world that is no scenario
    /// (named).
    pub fn new(
        automata: Vec<AutomatonInput>,
        worlds: Vec<WorldInput>,
        noise: Vec<Noise>,
        settings: Settings,
    ) -> Result<Plan, String> {
        if automata.is_empty() {
            return Err("the study has no automaton".into());
        }
        if worlds.is_empty() {
            return Err("the study has no world".into());
        }
        // The optimal lengths, one search per world, on every core.
        use rayon::prelude::*;
        let worlds = worlds
            .into_par_iter()
            .map(|input| {
                let scenario = Scenario::from_toml(&input.text)
                    .map_err(|e| format!("world `{}`: {e}", input.name))?;
                let optimal_m = input
                    .published_optimal_m
                    .or_else(|| world_optimal(&scenario, settings.optimal));
                Ok(World { input, optimal_m })
            })
            .collect::<Result<Vec<World>, String>>()?;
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
        fnv(&mut h, format!("{settings:?}").as_bytes());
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

    /// The number of runs.
    pub fn len(&self) -> u64 {
        self.total
    }

    pub fn is_empty(&self) -> bool {
        self.total == 0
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
        RunSpec {
            index,
            automaton,
            params,
            world,
            seed_no,
            noise,
            seed: run_seed(self.settings.seed, index),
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
            end: "error".into(),
            optimal_m: world.optimal_m,
            runs: self.total,
            ..Row::default()
        };
        let outcome = self.execute(&r, set, &text, &mut row, stop);
        if let Err(message) = outcome {
            if message.is_empty() {
                return None;
            }
            row.message = message;
        }
        row.wall_s = started.elapsed().as_secs_f64();
        Some(row)
    }

    fn configure(
        &self,
        set: &[Override],
        text: &str,
        automaton: &str,
        seed: u64,
    ) -> Result<(Config, Options), String> {
        let request = Request {
            automaton,
            scenario: Some(text),
            default_world: true,
            dt_s: self.settings.dt_s,
            until_s: self.settings.until_s,
            set,
            noise_seed: Some(seed),
        };
        let config = Config::resolve(&request).map_err(|e| format!("configuration: {e}"))?;
        if config.model().is_none() || config.loaded.has_errors() {
            let first = config
                .loaded
                .diagnostics
                .iter()
                .chain(config.problems.iter().map(|p| &p.diagnostic))
                .find(|d| d.is_error())
                .map_or_else(
                    || "the automaton has errors".to_string(),
                    |d| d.message.clone(),
                );
            return Err(format!("the automaton cannot run: {first}"));
        }
        if !config.uses_ports {
            return Err("the automaton drives no robot (it declares no ports)".into());
        }
        let options = config
            .options(Options::default())
            .map_err(|e| format!("options: {e}"))?;
        Ok((config, options))
    }

    /// The run itself; an empty error for a run `stop` ended.
    fn execute(
        &self,
        r: &RunSpec,
        set: &[Override],
        text: &str,
        row: &mut Row,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<(), String> {
        let a = &self.automata[r.automaton];
        // `robot.KEY` names set the world's robot; the rest are the automaton's parameters.
        let (robot, params): (Vec<Override>, Vec<Override>) = set
            .iter()
            .cloned()
            .partition(|o| o.name.starts_with("robot."));
        let (config, options) = self.configure(&params, text, &a.text, r.seed)?;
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
        if !robot.is_empty() && self.worlds[r.world].input.published_optimal_m.is_none() {
            // Another L starts the reference point elsewhere: its own shortest way.
            row.optimal_m = world_optimal(&scenario, self.settings.optimal);
        }
        let code = compile(model, CompileOptions::default());
        let (plant, state) =
            crate::sim::prepare(&scenario, options.dt_s).map_err(|e| e.to_string())?;
        let ex = crate::exec::Executor::new(model, &code, &plant, state, options)
            .map_err(|e| e.to_string())?;
        let mut stats = StatsObserver::new(&plant);
        let summary = ex.run(&mut (&mut stats, &mut Stop(stop)));
        if summary.end == End::Interrupted {
            return Err(String::new());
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
                    model.edge_label(crate::sema::model::EdgeId(i as u32))
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        row.findings = findings(model, &summary);
        let near = s
            .goal_distance_m
            .is_some_and(|d| d <= self.settings.arrive_m);
        row.end = match &summary.end {
            End::AtRest(_) | End::TimeLimit if near => "arrived",
            End::TimeLimit => "time-limit",
            End::AtRest(_) => "at-rest",
            End::Chattering(_) => "chattering",
            End::Stall(_) => "stall",
            End::Zeno(_) => "zeno",
            End::Error(ExecError::Blocked { .. }) => "blocked",
            End::Error(_) | End::Interrupted => "error",
        }
        .into();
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
        let (config, options) = self
            .configure(set, &text, &self.automata[r.automaton].text, r.seed)
            .ok()?;
        let model = config.model()?;
        let scenario = config.robot_scenario()?;
        let code = compile(model, CompileOptions::default());
        let (plant, state) = crate::sim::prepare(scenario, options.dt_s).ok()?;
        let ex = crate::exec::Executor::new(model, &code, &plant, state, options).ok()?;
        let parts = crate::sim::stats::TrackParts {
            paths: true,
            series: false,
            snapshot_every_s: None,
        };
        let mut tracks = Tracks::new(&plant, parts);
        ex.run(&mut (&mut tracks, &mut Stop(stop)));
        let title = format!(
            "#{index} {} on {}",
            self.automata[r.automaton].name, self.worlds[r.world].input.name
        );
        let safety = (scenario.plot.safety_param.as_deref())
            .and_then(|name| crate::sim::stats::safety_circle(model, name));
        Some(tracks.trajectory_plot(model, scenario, title, safety))
    }
}

/// An observer that asks the run to stop when `stop` says so.
struct Stop<'a>(&'a (dyn Fn() -> bool + Sync));

impl<S> crate::exec::Observer<S> for Stop<'_> {
    fn record(&mut self, _: &crate::exec::Record<'_, S>) {}
    fn stop_requested(&mut self) -> bool {
        (self.0)()
    }
}

/// The detectors' findings of a run, in words, `; `-separated.
fn findings(model: &Model, s: &crate::exec::Summary) -> String {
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
    /// How it ended: arrived, time-limit, at-rest (came to rest away from the goal), blocked,
    /// chattering, stall, zeno, error.
    pub end: String,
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

impl std::str::FromStr for Shard {
    type Err = String;

    /// `K/N` with 0 ≤ K < N.
    fn from_str(s: &str) -> Result<Shard, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("a shard is K/N (0 <= K < N), not `{s}`"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| format!("the shard's K must be a whole number, not `{k}`"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("the shard's N must be a whole number, not `{n}`"))?;
        if n == 0 || k >= n {
            return Err(format!("a shard K/N needs 0 <= K < N, not {k}/{n}"));
        }
        Ok(Shard { index: k, count: n })
    }
}
