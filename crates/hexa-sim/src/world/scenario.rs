//! Scenario files: the TOML text that sets up one run (duration, step, robot, goal, sensor,
//! obstacles, walls, detectors, parameter overrides), its checked `Scenario` value, and its errors
//! with the key path and line:column of the offending key or value.
//!
//! The run's settings (`duration`, `dt`, `[detectors]`) are what the file says, `None` where it
//! says nothing: a run's configuration (`config`) chooses between the command line, the scenario
//! and hexa's defaults, and checks them together (`dt` no longer than `duration`, `event_tol`
//! below `dt`).
//!
//! The file is read through `toml::de::DeTable`, which keeps the byte span of every key and
//! value, and converted by hand, so that every error (unknown key, wrong type, bad value, missing
//! key) points at the place it is about.
//!
//! # Format
//!
//! Top-level keys must come before the first `[table]` header (TOML puts every key after a
//! header into that table). Units are SI: metres, seconds, radians.
//!
//! ```toml
//! name = "sim1"                  # required
//! description = "what it shows" # optional, default ""
//! duration = 60.0                # s, >= 1e-9, default 60 (exec::DEFAULT_UNTIL_S)
//! dt = 0.01                      # s, >= 1e-9 and <= duration, default 0.01 (exec::DEFAULT_DT_S)
//! goal = [0.0, 1.4]              # m, global frame, required
//! goal_radius = 0.01             # m, > 0, optional: the goal is reached within it (summary)
//! obstacles = [[0.05, 0.45]]     # point obstacles, m, default none
//!
//! [robot]                        # every key optional
//! a = 0.06                       # Table 1 geometry overrides, m: a, b, h, l1, l2, l3, d
//! gait = "tripod"                # "tripod" (eta 1/2), "diagonal" (2/3), "wave" (5/6); default tripod
//! # duty = 0.6                   # or the duty factor eta itself, in [1/2, 5/6]; not with `gait`
//! cycle_time = 1.0               # T, s, > 0, default 1
//! reference_offset = 0.1         # L, m, non-zero, may be negative, default 0.1
//! step_height = 0.03             # m, > 0, optional (the robot model's default when absent)
//! start = { x = 0.0, y = 0.0, theta = 0.0 }  # m, m, rad from global +Y, CCW; default all 0
//!
//! [sensor]                       # every key optional
//! range = 0.5                    # m, > 0, default 0.5
//! model = "nearest"              # "nearest" (default) or "weighted"
//! distance_scale = 0.1           # weighted model: s, m, > 0, default 0.1
//! rear_weight = 0.1              # weighted model: r, in (0, 1], default 0.1
//! influence = 0.3                # sensor.repulsion: the kernel's reach rho_0, m, > 0, default 0.3
//! block = 0.15                   # sensor.blocked and the tangents: b, m, > 0, default 0.15
//! cell = 0.25                    # map.waypoint: the occupancy grid's cell, m, > 0, default 0.25
//!
//! [[walls]]                      # any number; a row of point obstacles
//! from = [0.0, 0.0]              # m
//! to = [1.0, 0.0]                # m
//! spacing = 0.05                 # m, > 0: the largest gap between neighbouring points
//!
//! [noise]                        # every key optional; default no noise (world::noise)
//! obstacle_sigma = 0.01          # m, >= 0: each sensed obstacle point displaced, per axis
//! miss_probability = 0.1         # in [0, 1]: each point in range missed
//! reference_sigma = 0.005        # m, >= 0: the position the automaton reads, per axis
//! seed = 1                       # an integer in [0, 2^63), default 0
//!
//! [detectors]                    # every key optional; the executor's (exec::named), the
//! max_jumps = 64                 # command line's --max-jumps, ... win over them
//! event_tol = 1e-9               # s
//! on_chatter = "stop"            # "warn", "stop" or "slide"
//! chatter_count = 50
//! chatter_window = 0.01          # s, default the step dt
//! on_zeno = "stop"               # "warn" or "stop"
//! on_stall = "stop"
//! stall_window = 10.0            # s
//! stall_switches = 10
//! stall_tol = 1e-6
//!
//! [params]                       # automaton parameter overrides: name = number or [x, y]
//! v0 = 0.04
//!
//! [plot]                         # every key optional
//! safety_param = "d_o"           # the automaton's parameter (m) drawn as each obstacle's safety circle
//! ```
//!
//! The weighted sensor model is documented on `world::sensor::Sensor`.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;

use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::noise::NoiseSettings;
use hexa_exec::named::{Key, Named, Raw};
use hexa_robot::gait::check_duty;
use hexa_robot::GaitPreset;

/// The text of `examples/scenarios/sim1.toml`, embedded.
pub const SIM1_TOML: &str = include_str!("../../../../examples/scenarios/sim1.toml");

/// Default sensor range, m.
pub const DEFAULT_SENSOR_RANGE: f64 = 0.5;
/// Default reference offset L, m.
pub const DEFAULT_REFERENCE_OFFSET: f64 = 0.1;
/// Default cycle time T, s.
pub const DEFAULT_CYCLE_TIME: f64 = 1.0;
/// Default distance scale s of the weighted sensor model, m.
pub const DEFAULT_DISTANCE_SCALE: f64 = 0.1;
/// Default rear weight r of the weighted sensor model (dimensionless).
pub const DEFAULT_REAR_WEIGHT: f64 = 0.1;
/// The default reach ρ₀ of `sensor.repulsion`'s kernel, m.
pub const DEFAULT_INFLUENCE: f64 = 0.3;
/// The most obstacle points a scenario may expand to (points plus wall points).
pub const MAX_OBSTACLE_POINTS: usize = 10_000_000;

/// One checked scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    /// What the scenario reproduces.
    pub description: String,
    /// Run length, s, when the file gives it.
    pub duration: Option<f64>,
    /// Control time step, s, when the file gives it.
    pub dt: Option<f64>,
    pub robot: RobotSpec,
    /// The goal point, global frame, m.
    pub goal_global: [f64; 2],
    /// The distance from the goal within which the reference point has reached it, m (the
    /// summary judges arrival by it); `None`: not declared.
    pub goal_radius_m: Option<f64>,
    pub sensor: SensorSpec,
    /// Point obstacles, global frame, m.
    pub obstacles_global: Vec<[f64; 2]>,
    pub walls: Vec<Wall>,
    /// Overrides for the automaton's parameters, by name.
    pub params: BTreeMap<String, ParamValue>,
    /// The noise on what the robot perceives (`[noise]`; none by default).
    pub noise: NoiseSettings,
    /// The executor's options the file sets (`[detectors]`), in the order of `named::Key`.
    pub detectors: Vec<Named>,
    /// How the run is drawn.
    pub plot: PlotSpec,
}

/// How a run in the scenario is drawn (`[plot]`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlotSpec {
    /// The automaton's parameter whose value (m) is each obstacle's safety distance, drawn as a
    /// circle around it; `None`: no circles.
    pub safety_param: Option<String>,
}

/// The robot's set-up. Geometry overrides are by Table 1's symbols; `None` keeps the robot
/// model's own value.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Platform length a, m.
    pub a: Option<f64>,
    /// Platform width b, m.
    pub b: Option<f64>,
    /// Hip height h, m.
    pub h: Option<f64>,
    /// Coxa length l1, m (may be 0).
    pub l1: Option<f64>,
    /// Femur length l2, m.
    pub l2: Option<f64>,
    /// Tibia length l3, m.
    pub l3: Option<f64>,
    /// Lateral foot distance d, m (may be 0).
    pub d: Option<f64>,
    pub gait: Gait,
    /// Cycle time T, s.
    pub cycle_time: f64,
    /// Reference offset L, m; negative puts the reference point behind the CoG.
    pub reference_offset: f64,
    /// Swing height, m; `None` keeps the robot model's default.
    pub step_height: Option<f64>,
    pub start: Pose,
}

impl Default for RobotSpec {
    fn default() -> RobotSpec {
        RobotSpec {
            a: None,
            b: None,
            h: None,
            l1: None,
            l2: None,
            l3: None,
            d: None,
            gait: Gait::Preset(GaitPreset::Tripod),
            cycle_time: DEFAULT_CYCLE_TIME,
            reference_offset: DEFAULT_REFERENCE_OFFSET,
            step_height: None,
            start: Pose::default(),
        }
    }
}

/// A planar pose: the CoG position (global frame, m) and heading θ (rad, from the global Y axis,
/// counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// The gait, by name (Fig. 4) or by duty factor η.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Gait {
    /// `gait = "tripod"`, `"diagonal"` or `"wave"`.
    Preset(GaitPreset),
    /// `duty = η`, any η in [1/2, 5/6].
    Duty(f64),
}

impl Gait {
    /// The duty factor η (dimensionless).
    pub fn duty(self) -> f64 {
        match self {
            Gait::Preset(p) => p.duty(),
            Gait::Duty(eta) => eta,
        }
    }
}

/// The sensor's set-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSpec {
    /// Detection radius around the CoG, m.
    pub range: f64,
    pub model: SensorModel,
    /// Weighted model: distance scale s, m (weights fall as exp(−ρ/s)).
    pub distance_scale: f64,
    /// Weighted model: the angular factor of a point straight behind the robot, in (0, 1].
    pub rear_weight: f64,
    /// `sensor.repulsion`: the distance ρ₀ beyond which a point repels no more, m (> 0).
    pub influence: f64,
    /// `sensor.blocked` and the tangents (`world::tangent`): the distance b from the way to
    /// the goal within which a point blocks it, m (> 0).
    pub block: f64,
    /// `map.waypoint` and `map.unreachable` (`world::memory`): the side of the occupancy grid's
    /// cells, m (> 0).
    pub cell: f64,
}

impl Default for SensorSpec {
    fn default() -> SensorSpec {
        SensorSpec {
            range: DEFAULT_SENSOR_RANGE,
            model: SensorModel::Nearest,
            distance_scale: DEFAULT_DISTANCE_SCALE,
            rear_weight: DEFAULT_REAR_WEIGHT,
            influence: DEFAULT_INFLUENCE,
            block: super::grid::DEFAULT_CLEARANCE_M,
            cell: super::memory::DEFAULT_CELL_M,
        }
    }
}

/// How the points in range are reduced to one equivalent obstacle point (Fig. 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorModel {
    Nearest,
    Weighted,
}

/// A wall: the segment `from`–`to` (global frame, m) laid out as a row of point obstacles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    pub from: [f64; 2],
    pub to: [f64; 2],
    /// The largest gap between neighbouring points, m.
    pub spacing: f64,
}

impl Wall {
    /// The segment's length, m.
    pub fn length(&self) -> f64 {
        dist(self.from, self.to)
    }

    /// The number of points the wall expands to: n + 1 with n = ⌈length / spacing⌉ intervals
    /// (a length within 10⁻⁹ of a multiple of the spacing is not rounded up), at least 1.
    /// Returns `usize::MAX` for a spacing that is not positive and finite.
    pub fn point_count(&self) -> usize {
        if !(self.spacing > 0.0 && self.spacing.is_finite()) {
            return usize::MAX;
        }
        let length = self.length();
        if !length.is_finite() {
            return usize::MAX;
        }
        let intervals = (length / self.spacing - 1e-9).ceil().max(0.0);
        if intervals >= (usize::MAX / 2) as f64 {
            return usize::MAX;
        }
        intervals as usize + 1
    }

    /// The wall's points, both ends included, evenly spaced at length / n ≤ spacing
    /// (see `point_count`). Empty when `point_count` exceeds `MAX_OBSTACLE_POINTS`.
    pub fn points(&self) -> Vec<[f64; 2]> {
        let count = self.point_count();
        if count > MAX_OBSTACLE_POINTS {
            return Vec::new();
        }
        if count == 1 {
            return vec![self.from];
        }
        let n = (count - 1) as f64;
        (0..count)
            .map(|i| {
                let s = i as f64 / n;
                [
                    self.from[0] + s * (self.to[0] - self.from[0]),
                    self.from[1] + s * (self.to[1] - self.from[1]),
                ]
            })
            .collect()
    }
}

/// Where a scenario's run settings and parameters are in its text (byte spans), so that a
/// message about one can point at it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Places {
    /// The value of `dt`, when the scenario sets it.
    pub dt: Option<Range<usize>>,
    /// The value of `duration`, when the scenario sets it.
    pub duration: Option<Range<usize>>,
    /// Each `[params]` entry, from its key to the end of its value.
    pub params: BTreeMap<String, Range<usize>>,
    /// The value of `plot.safety_param`, when the scenario sets it.
    pub safety_param: Option<Range<usize>>,
    /// The `[noise]` table, when the scenario has one.
    pub noise: Option<Range<usize>>,
    /// The value of each `[detectors]` entry.
    pub detectors: BTreeMap<Key, Range<usize>>,
}

/// A parameter override: a real or a vec2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamValue {
    Real(f64),
    Vec2([f64; 2]),
}

/// What went wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScenarioErrorKind {
    /// The text is not TOML.
    Syntax,
    /// A key the format does not have.
    UnknownKey,
    /// A value of the wrong type (a string for a number, ...).
    WrongType,
    /// A value of the right type outside its allowed set (negative dt, NaN, ...).
    BadValue,
    /// A required key is absent.
    Missing,
    /// Two keys that exclude each other (`gait` and `duty`).
    Conflict,
}

/// A scenario error, at a key path (`robot.gaits`, `walls[2].spacing`; empty for syntax
/// errors) and a 1-based line and column (in characters) of the key or value concerned.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    pub kind: ScenarioErrorKind,
    pub line: usize,
    pub column: usize,
    pub key_path: String,
    pub message: String,
    /// Byte span in the source, for rendering with the source line.
    pub span: Range<usize>,
}

impl fmt::Display for ScenarioError {
    /// `LINE:COLUMN: MESSAGE`; the caller prefixes the file name.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.column, self.message)
    }
}

impl std::error::Error for ScenarioError {}

impl ScenarioError {
    /// The error as a diagnostic with code `scenario`, for the CLI's renderers.
    pub fn to_diagnostic(&self) -> hexa_diag::Diagnostic {
        let span = hexa_syntax::ast::Span::new(self.span.start, self.span.end);
        let diagnostic =
            hexa_diag::Diagnostic::error(hexa_diag::Code::Scenario, span, self.message.clone());
        if self.key_path.is_empty() {
            diagnostic
        } else {
            diagnostic.with_label(format!("`{}`", self.key_path))
        }
    }
}

fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

struct Ctx<'s> {
    src: &'s str,
}

impl Ctx<'_> {
    fn err(
        &self,
        kind: ScenarioErrorKind,
        span: Range<usize>,
        key_path: &str,
        message: impl Into<String>,
    ) -> ScenarioError {
        let (line, column) = hexa_diag::line_col(self.src, span.start);
        ScenarioError {
            kind,
            line,
            column,
            key_path: key_path.to_string(),
            message: message.into(),
            span,
        }
    }
}

type Entry<'a, 'i> = (
    &'a Spanned<std::borrow::Cow<'i, str>>,
    &'a Spanned<DeValue<'i>>,
);

/// A table being read: its entries, its path, and which keys the format allows.
struct TableReader<'a, 'i, 's> {
    ctx: &'a Ctx<'s>,
    entries: Vec<Entry<'a, 'i>>,
    path: String,
    span: Range<usize>,
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

impl<'a, 'i, 's> TableReader<'a, 'i, 's> {
    fn new(
        ctx: &'a Ctx<'s>,
        table: &'a DeTable<'i>,
        path: String,
        span: Range<usize>,
        allowed: &[&str],
    ) -> Result<Self, ScenarioError> {
        let mut entries: Vec<Entry<'a, 'i>> = table.iter().collect();
        entries.sort_by_key(|(k, _)| k.span().start);
        for (key, _) in &entries {
            let name: &str = key.get_ref();
            if !allowed.contains(&name) {
                let expected = allowed
                    .iter()
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let full = join(&path, name);
                let mut message = format!("unknown key `{full}`; expected one of {expected}");
                if !path.is_empty() && ROOT_KEYS.contains(&name) {
                    message.push_str(&format!(
                        " (top-level key `{name}` must come before the first [table] header)"
                    ));
                }
                return Err(ctx.err(ScenarioErrorKind::UnknownKey, key.span(), &full, message));
            }
        }
        Ok(TableReader {
            ctx,
            entries,
            path,
            span,
        })
    }

    fn get(&self, key: &str) -> Option<(String, &'a Spanned<DeValue<'i>>)> {
        self.entries
            .iter()
            .find(|(k, _)| {
                let name: &str = k.get_ref();
                name == key
            })
            .map(|(_, v)| (join(&self.path, key), *v))
    }

    fn missing(&self, key: &str) -> ScenarioError {
        let full = join(&self.path, key);
        let place = if self.path.is_empty() {
            "the file".to_string()
        } else {
            format!("`{}`", self.path)
        };
        self.ctx.err(
            ScenarioErrorKind::Missing,
            self.span.clone(),
            &full,
            format!("missing key `{full}` in {place}"),
        )
    }

    fn string(&self, key: &str) -> Result<Option<(String, String, Range<usize>)>, ScenarioError> {
        let Some((path, value)) = self.get(key) else {
            return Ok(None);
        };
        match value.get_ref() {
            DeValue::String(s) => Ok(Some((s.to_string(), path, value.span()))),
            other => Err(wrong_type(self.ctx, value, &path, "a string", other)),
        }
    }

    /// A finite number, checked by `check` (which returns what the value must be).
    fn number(
        &self,
        key: &str,
        check: fn(f64) -> Result<(), &'static str>,
    ) -> Result<Option<f64>, ScenarioError> {
        let Some((path, value)) = self.get(key) else {
            return Ok(None);
        };
        let x = number(self.ctx, value, &path)?;
        check(x).map_err(|must| {
            self.ctx.err(
                ScenarioErrorKind::BadValue,
                value.span(),
                &path,
                format!("`{path}` must be {must}, not {}", hexa_exec::fmt_real(x)),
            )
        })?;
        Ok(Some(x))
    }

    fn vec2(&self, key: &str) -> Result<Option<[f64; 2]>, ScenarioError> {
        let Some((path, value)) = self.get(key) else {
            return Ok(None);
        };
        vec2(self.ctx, value, &path).map(Some)
    }

    fn table(&self, key: &str, allowed: &[&str]) -> Result<Option<Self>, ScenarioError> {
        let Some((path, value)) = self.get(key) else {
            return Ok(None);
        };
        match value.get_ref() {
            DeValue::Table(t) => {
                TableReader::new(self.ctx, t, path, value.span(), allowed).map(Some)
            }
            other => Err(wrong_type(self.ctx, value, &path, "a table", other)),
        }
    }
}

const ROOT_KEYS: &[&str] = &[
    "name",
    "description",
    "duration",
    "dt",
    "goal",
    "goal_radius",
    "obstacles",
    "robot",
    "sensor",
    "walls",
    "noise",
    "detectors",
    "params",
    "plot",
];
const PLOT_KEYS: &[&str] = &["safety_param"];
const ROBOT_KEYS: &[&str] = &[
    "a",
    "b",
    "h",
    "l1",
    "l2",
    "l3",
    "d",
    "gait",
    "duty",
    "cycle_time",
    "reference_offset",
    "step_height",
    "start",
];
const START_KEYS: &[&str] = &["x", "y", "theta"];
const SENSOR_KEYS: &[&str] = &[
    "range",
    "model",
    "distance_scale",
    "rear_weight",
    "influence",
    "block",
    "cell",
];
const WALL_KEYS: &[&str] = &["from", "to", "spacing"];
const NOISE_KEYS: &[&str] = &[
    "obstacle_sigma",
    "miss_probability",
    "reference_sigma",
    "seed",
];

fn type_name(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a datetime",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

fn wrong_type(
    ctx: &Ctx<'_>,
    value: &Spanned<DeValue<'_>>,
    path: &str,
    expected: &str,
    found: &DeValue<'_>,
) -> ScenarioError {
    ctx.err(
        ScenarioErrorKind::WrongType,
        value.span(),
        path,
        format!("`{path}` must be {expected}, found {}", type_name(found)),
    )
}

/// A finite number (integer or float).
fn number(ctx: &Ctx<'_>, value: &Spanned<DeValue<'_>>, path: &str) -> Result<f64, ScenarioError> {
    let x = match value.get_ref() {
        DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
            .ok()
            .map(|n| n as f64),
        DeValue::Float(f) => f.as_str().parse::<f64>().ok(),
        other => return Err(wrong_type(ctx, value, path, "a number", other)),
    };
    match x {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(ctx.err(
            ScenarioErrorKind::BadValue,
            value.span(),
            path,
            format!("`{path}` must be a finite number"),
        )),
    }
}

/// An `[x, y]` pair of finite numbers.
fn vec2(
    ctx: &Ctx<'_>,
    value: &Spanned<DeValue<'_>>,
    path: &str,
) -> Result<[f64; 2], ScenarioError> {
    match value.get_ref() {
        DeValue::Array(items) if items.len() == 2 => {
            let x = number(ctx, &items[0], &format!("{path}[0]"))?;
            let y = number(ctx, &items[1], &format!("{path}[1]"))?;
            Ok([x, y])
        }
        DeValue::Array(items) => Err(ctx.err(
            ScenarioErrorKind::WrongType,
            value.span(),
            path,
            format!(
                "`{path}` must be a pair [x, y], found an array of {} elements",
                items.len()
            ),
        )),
        other => Err(wrong_type(ctx, value, path, "a pair [x, y]", other)),
    }
}

fn positive(x: f64) -> Result<(), &'static str> {
    if x > 0.0 {
        Ok(())
    } else {
        Err("positive")
    }
}

fn non_negative(x: f64) -> Result<(), &'static str> {
    if x >= 0.0 {
        Ok(())
    } else {
        Err("zero or positive")
    }
}

fn non_zero(x: f64) -> Result<(), &'static str> {
    if x != 0.0 {
        Ok(())
    } else {
        Err("non-zero (Eq. 27 divides by L)")
    }
}

fn any(_: f64) -> Result<(), &'static str> {
    Ok(())
}

fn duty(x: f64) -> Result<(), &'static str> {
    match check_duty(x) {
        Ok(_) => Ok(()),
        Err(_) => Err("in [1/2, 5/6] (steady motion)"),
    }
}

fn unit_interval_open_below(x: f64) -> Result<(), &'static str> {
    if x > 0.0 && x <= 1.0 {
        Ok(())
    } else {
        Err("in (0, 1]")
    }
}

fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

impl Scenario {
    /// Parses and checks a scenario file. The error's line and column are 1-based.
    pub fn from_toml(src: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_with_places(src).map(|(s, _)| s)
    }

    /// [`Scenario::from_toml`], with where the run's settings and the parameters are in `src`.
    pub fn from_toml_with_places(src: &str) -> Result<(Scenario, Places), ScenarioError> {
        let ctx = Ctx { src };
        let doc = DeTable::parse(src).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            ctx.err(
                ScenarioErrorKind::Syntax,
                span,
                "",
                format!("invalid TOML: {}", e.message().trim()),
            )
        })?;
        let root = TableReader::new(&ctx, doc.get_ref(), String::new(), 0..0, ROOT_KEYS)?;

        let name = match root.string("name")? {
            Some((s, _, _)) => s,
            None => return Err(root.missing("name")),
        };
        let description = root
            .string("description")?
            .map(|(s, _, _)| s)
            .unwrap_or_default();
        // The run's step and length, in the executor's range.
        let duration = root.number("duration", hexa_exec::check_time)?;
        let dt = root.number("dt", hexa_exec::check_time)?;
        let entry = |(_, v): (String, &Spanned<DeValue<'_>>)| v.span();
        let mut places = Places {
            dt: root.get("dt").map(entry),
            duration: root.get("duration").map(entry),
            params: BTreeMap::new(),
            safety_param: None,
            noise: root.get("noise").map(entry),
            detectors: BTreeMap::new(),
        };
        if let (Some(dt), Some(duration)) = (dt, duration) {
            if dt > duration {
                return Err(step_too_long(src, &places, dt, duration));
            }
        }
        let goal_global = match root.vec2("goal")? {
            Some(g) => g,
            None => return Err(root.missing("goal")),
        };
        let goal_radius_m = root.number("goal_radius", positive)?;

        let mut obstacles_global = Vec::new();
        if let Some((path, value)) = root.get("obstacles") {
            match value.get_ref() {
                DeValue::Array(items) => {
                    for (i, item) in items.iter().enumerate() {
                        obstacles_global.push(vec2(&ctx, item, &format!("{path}[{i}]"))?);
                    }
                }
                other => {
                    return Err(wrong_type(&ctx, value, &path, "an array of [x, y]", other));
                }
            }
        }

        let robot = match root.table("robot", ROBOT_KEYS)? {
            Some(t) => read_robot(&ctx, &t)?,
            None => RobotSpec::default(),
        };
        let sensor = match root.table("sensor", SENSOR_KEYS)? {
            Some(t) => read_sensor(&ctx, &t)?,
            None => SensorSpec::default(),
        };

        let noise = match root.table("noise", NOISE_KEYS)? {
            Some(t) => read_noise(&ctx, &t)?,
            None => NoiseSettings::NONE,
        };
        let detector_keys = Key::ALL.map(Key::name);
        let detectors = match root.table("detectors", &detector_keys)? {
            Some(t) => read_detectors(&ctx, &t, &mut places.detectors)?,
            None => Vec::new(),
        };

        let mut walls = Vec::new();
        let mut total_points = obstacles_global.len();
        if let Some((path, value)) = root.get("walls") {
            let DeValue::Array(items) = value.get_ref() else {
                return Err(wrong_type(
                    &ctx,
                    value,
                    &path,
                    "an array of tables ([[walls]])",
                    value.get_ref(),
                ));
            };
            for (i, item) in items.iter().enumerate() {
                let wall_path = format!("{path}[{i}]");
                let DeValue::Table(t) = item.get_ref() else {
                    return Err(wrong_type(
                        &ctx,
                        item,
                        &wall_path,
                        "a table",
                        item.get_ref(),
                    ));
                };
                let reader = TableReader::new(&ctx, t, wall_path, item.span(), WALL_KEYS)?;
                let from = reader.vec2("from")?.ok_or_else(|| reader.missing("from"))?;
                let to = reader.vec2("to")?.ok_or_else(|| reader.missing("to"))?;
                let spacing = reader
                    .number("spacing", positive)?
                    .ok_or_else(|| reader.missing("spacing"))?;
                let wall = Wall { from, to, spacing };
                total_points = total_points.saturating_add(wall.point_count());
                if total_points > MAX_OBSTACLE_POINTS {
                    let span = reader.get("spacing").map_or(item.span(), |(_, v)| v.span());
                    return Err(ctx.err(
                        ScenarioErrorKind::BadValue,
                        span,
                        &format!("{}.spacing", reader.path),
                        format!(
                            "with this spacing the obstacles exceed {MAX_OBSTACLE_POINTS} points"
                        ),
                    ));
                }
                walls.push(wall);
            }
        }

        let mut params = BTreeMap::new();
        if let Some((path, value)) = root.get("params") {
            let DeValue::Table(t) = value.get_ref() else {
                return Err(wrong_type(&ctx, value, &path, "a table", value.get_ref()));
            };
            let mut entries: Vec<_> = t.iter().collect();
            entries.sort_by_key(|(k, _)| k.span().start);
            for (key, v) in entries {
                let name: &str = key.get_ref();
                let key_path = join(&path, name);
                if !is_identifier(name) {
                    return Err(ctx.err(
                        ScenarioErrorKind::BadValue,
                        key.span(),
                        &key_path,
                        format!("`{key_path}`: `{name}` is not a parameter name"),
                    ));
                }
                let pv = match v.get_ref() {
                    DeValue::Array(_) => ParamValue::Vec2(vec2(&ctx, v, &key_path)?),
                    DeValue::Integer(_) | DeValue::Float(_) => {
                        ParamValue::Real(number(&ctx, v, &key_path)?)
                    }
                    other => {
                        return Err(wrong_type(&ctx, v, &key_path, "a number or [x, y]", other));
                    }
                };
                params.insert(name.to_string(), pv);
                places
                    .params
                    .insert(name.to_string(), key.span().start..v.span().end);
            }
        }

        let mut plot = PlotSpec::default();
        if let Some(t) = root.table("plot", PLOT_KEYS)? {
            if let Some((name, path, span)) = t.string("safety_param")? {
                if !is_identifier(&name) {
                    return Err(ctx.err(
                        ScenarioErrorKind::BadValue,
                        span,
                        &path,
                        format!("`{path}` must name a parameter, not `{name}`"),
                    ));
                }
                places.safety_param = Some(span);
                plot.safety_param = Some(name);
            }
        }

        let scenario = Scenario {
            name,
            description,
            duration,
            dt,
            robot,
            goal_global,
            goal_radius_m,
            sensor,
            obstacles_global,
            walls,
            params,
            plot,
            noise,
            detectors,
        };
        Ok((scenario, places))
    }

    /// Simulation I (Table 2), the embedded `examples/scenarios/sim1.toml`. An error only if
    /// that file, built into hexa, were broken (a test reads it): the error then says so rather
    /// than a run going on in some other world.
    pub fn default_sim1() -> Result<Scenario, ScenarioError> {
        Scenario::from_toml(SIM1_TOML)
    }

    /// How many obstacle points the scenario expands to (`obstacle_points().len()`, without
    /// building them); at most `MAX_OBSTACLE_POINTS` for a scenario `from_toml` accepted.
    pub fn point_count(&self) -> usize {
        self.walls.iter().fold(self.obstacles_global.len(), |n, w| {
            n.saturating_add(w.point_count())
        })
    }

    /// All obstacle points, global frame, m: the point obstacles, then each wall's points.
    pub fn obstacle_points(&self) -> Vec<[f64; 2]> {
        let mut points = self.obstacles_global.clone();
        for wall in &self.walls {
            points.extend(wall.points());
        }
        points
    }

    /// The scenario as TOML text that `from_toml` reads back to an equal `Scenario`, written by
    /// the `toml` crate (keys in the order `from_toml` documents them).
    pub fn to_toml(&self) -> String {
        use hexa_exec::named::Plain;
        use toml::{Table, Value};
        fn pair(p: [f64; 2]) -> Value {
            Value::Array(vec![Value::Float(p[0]), Value::Float(p[1])])
        }
        fn table(entries: impl IntoIterator<Item = (&'static str, Value)>) -> Table {
            entries
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect()
        }
        let mut out = table([
            ("name", Value::String(self.name.clone())),
            ("description", Value::String(self.description.clone())),
        ]);
        for (key, value) in [("duration", self.duration), ("dt", self.dt)] {
            if let Some(v) = value {
                out.insert(key.into(), Value::Float(v));
            }
        }
        out.insert("goal".into(), pair(self.goal_global));
        if let Some(r) = self.goal_radius_m {
            out.insert("goal_radius".into(), Value::Float(r));
        }
        out.insert(
            "obstacles".into(),
            Value::Array(self.obstacles_global.iter().map(|p| pair(*p)).collect()),
        );
        let r = &self.robot;
        let mut robot = Table::new();
        for (key, value) in [
            ("a", r.a),
            ("b", r.b),
            ("h", r.h),
            ("l1", r.l1),
            ("l2", r.l2),
            ("l3", r.l3),
            ("d", r.d),
            ("step_height", r.step_height),
        ] {
            if let Some(v) = value {
                robot.insert(key.into(), Value::Float(v));
            }
        }
        match r.gait {
            Gait::Preset(p) => robot.insert("gait".into(), Value::String(p.name().into())),
            Gait::Duty(eta) => robot.insert("duty".into(), Value::Float(eta)),
        };
        robot.insert("cycle_time".into(), Value::Float(r.cycle_time));
        robot.insert("reference_offset".into(), Value::Float(r.reference_offset));
        robot.insert(
            "start".into(),
            Value::Table(table([
                ("x", Value::Float(r.start.x)),
                ("y", Value::Float(r.start.y)),
                ("theta", Value::Float(r.start.theta)),
            ])),
        );
        out.insert("robot".into(), Value::Table(robot));
        let s = &self.sensor;
        let model = match s.model {
            SensorModel::Nearest => "nearest",
            SensorModel::Weighted => "weighted",
        };
        out.insert(
            "sensor".into(),
            Value::Table(table([
                ("range", Value::Float(s.range)),
                ("model", Value::String(model.into())),
                ("distance_scale", Value::Float(s.distance_scale)),
                ("rear_weight", Value::Float(s.rear_weight)),
                ("influence", Value::Float(s.influence)),
            ])),
        );
        // Written only where it is not the default, so that the worlds written before it was
        // a setting keep their text.
        if s.block != super::grid::DEFAULT_CLEARANCE_M {
            if let Some(Value::Table(t)) = out.get_mut("sensor") {
                t.insert("block".into(), Value::Float(s.block));
            }
        }
        if s.cell != super::memory::DEFAULT_CELL_M {
            if let Some(Value::Table(t)) = out.get_mut("sensor") {
                t.insert("cell".into(), Value::Float(s.cell));
            }
        }
        if !self.walls.is_empty() {
            let walls = self
                .walls
                .iter()
                .map(|w| {
                    Value::Table(table([
                        ("from", pair(w.from)),
                        ("to", pair(w.to)),
                        ("spacing", Value::Float(w.spacing)),
                    ]))
                })
                .collect();
            out.insert("walls".into(), Value::Array(walls));
        }
        let n = &self.noise;
        if *n != NoiseSettings::NONE {
            out.insert(
                "noise".into(),
                Value::Table(table([
                    ("obstacle_sigma", Value::Float(n.obstacle_sigma_m)),
                    ("miss_probability", Value::Float(n.miss_probability)),
                    ("reference_sigma", Value::Float(n.reference_sigma_m)),
                    ("seed", Value::Integer(n.seed as i64)),
                ])),
            );
        }
        let detectors: Table = (self.detectors.iter())
            .filter_map(|n| {
                let value = match n.plain()? {
                    Plain::Whole(w) => Value::Integer(w.into()),
                    Plain::Number(x) => Value::Float(x),
                    Plain::Name(s) => Value::String(s.into()),
                };
                Some((n.key().name().to_string(), value))
            })
            .collect();
        if !detectors.is_empty() {
            out.insert("detectors".into(), Value::Table(detectors));
        }
        if !self.params.is_empty() {
            let params = self
                .params
                .iter()
                .map(|(name, value)| {
                    let v = match value {
                        ParamValue::Real(x) => Value::Float(*x),
                        ParamValue::Vec2(p) => pair(*p),
                    };
                    (name.clone(), v)
                })
                .collect();
            out.insert("params".into(), Value::Table(params));
        }
        if let Some(name) = &self.plot.safety_param {
            out.insert(
                "plot".into(),
                Value::Table(table([("safety_param", Value::String(name.clone()))])),
            );
        }
        toml::to_string(&out).expect("a scenario's values are TOML values")
    }
}

/// `s` as a TOML string, quoted, for messages.
fn quote(s: &str) -> String {
    toml::Value::String(s.into()).to_string()
}

fn read_robot(ctx: &Ctx<'_>, t: &TableReader<'_, '_, '_>) -> Result<RobotSpec, ScenarioError> {
    let mut robot = RobotSpec {
        a: t.number("a", positive)?,
        b: t.number("b", positive)?,
        h: t.number("h", positive)?,
        l1: t.number("l1", non_negative)?,
        l2: t.number("l2", positive)?,
        l3: t.number("l3", positive)?,
        d: t.number("d", non_negative)?,
        step_height: t.number("step_height", positive)?,
        ..RobotSpec::default()
    };
    if let Some(ct) = t.number("cycle_time", positive)? {
        robot.cycle_time = ct;
    }
    if let Some(l) = t.number("reference_offset", non_zero)? {
        robot.reference_offset = l;
    }
    let gait = t.string("gait")?;
    let eta = t.number("duty", duty)?;
    robot.gait = match (gait, eta) {
        (Some(_), Some(_)) => {
            let path = join(&t.path, "duty");
            let span = t.get("duty").map_or(t.span.clone(), |(_, v)| v.span());
            return Err(ctx.err(
                ScenarioErrorKind::Conflict,
                span,
                &path,
                format!("give either `{}.gait` or `{path}`, not both", t.path),
            ));
        }
        (Some((name, path, span)), None) => match GaitPreset::from_name(&name) {
            Some(p) => Gait::Preset(p),
            None => {
                let names: Vec<String> = GaitPreset::ALL.iter().map(|p| quote(p.name())).collect();
                return Err(ctx.err(
                    ScenarioErrorKind::BadValue,
                    span,
                    &path,
                    format!(
                        "`{path}` must be one of {}, not {}",
                        names.join(", "),
                        quote(&name)
                    ),
                ));
            }
        },
        (None, Some(eta)) => Gait::Duty(check_duty(eta).unwrap_or(eta)),
        (None, None) => Gait::Preset(GaitPreset::Tripod),
    };
    if let Some(start) = t.table("start", START_KEYS)? {
        robot.start = Pose {
            x: start.number("x", any)?.unwrap_or(0.0),
            y: start.number("y", any)?.unwrap_or(0.0),
            theta: start.number("theta", any)?.unwrap_or(0.0),
        };
    }
    Ok(robot)
}

fn read_sensor(ctx: &Ctx<'_>, t: &TableReader<'_, '_, '_>) -> Result<SensorSpec, ScenarioError> {
    let mut sensor = SensorSpec::default();
    if let Some(range) = t.number("range", positive)? {
        sensor.range = range;
    }
    if let Some((model, path, span)) = t.string("model")? {
        sensor.model = match model.as_str() {
            "nearest" => SensorModel::Nearest,
            "weighted" => SensorModel::Weighted,
            other => {
                return Err(ctx.err(
                    ScenarioErrorKind::BadValue,
                    span,
                    &path,
                    format!(
                        "`{path}` must be \"nearest\" or \"weighted\", not {}",
                        quote(other)
                    ),
                ))
            }
        };
    }
    if let Some(s) = t.number("distance_scale", positive)? {
        sensor.distance_scale = s;
    }
    if let Some(r) = t.number("rear_weight", unit_interval_open_below)? {
        sensor.rear_weight = r;
    }
    if let Some(r) = t.number("influence", positive)? {
        sensor.influence = r;
    }
    if let Some(b) = t.number("block", positive)? {
        sensor.block = b;
    }
    if let Some(c) = t.number("cell", positive)? {
        sensor.cell = c;
    }
    Ok(sensor)
}

fn read_noise(ctx: &Ctx<'_>, t: &TableReader<'_, '_, '_>) -> Result<NoiseSettings, ScenarioError> {
    let mut noise = NoiseSettings::NONE;
    if let Some(x) = t.number("obstacle_sigma", NoiseSettings::check_sigma)? {
        noise.obstacle_sigma_m = x;
    }
    if let Some(x) = t.number("miss_probability", NoiseSettings::check_probability)? {
        noise.miss_probability = x;
    }
    if let Some(x) = t.number("reference_sigma", NoiseSettings::check_sigma)? {
        noise.reference_sigma_m = x;
    }
    if let Some((path, value)) = t.get("seed") {
        let seed = match value.get_ref() {
            DeValue::Integer(i) => u64::from_str_radix(i.as_str(), i.radix()).ok(),
            other => return Err(wrong_type(ctx, value, &path, "an integer", other)),
        };
        noise.seed = seed.ok_or_else(|| {
            ctx.err(
                ScenarioErrorKind::BadValue,
                value.span(),
                &path,
                format!("`{path}` must be an integer in [0, 2^63)"),
            )
        })?;
    }
    Ok(noise)
}

/// The error of a run's step `dt` longer than its `duration` (s) in the scenario `src`: at `dt`'s
/// value, else at `duration`'s (the one the file gives).
pub fn step_too_long(src: &str, places: &Places, dt: f64, duration: f64) -> ScenarioError {
    let ctx = Ctx { src };
    let (key, span) = match (&places.dt, &places.duration) {
        (Some(span), _) => ("dt", span.clone()),
        (None, Some(span)) => ("duration", span.clone()),
        (None, None) => ("dt", 0..0),
    };
    ctx.err(
        ScenarioErrorKind::BadValue,
        span,
        key,
        format!("`dt` ({dt} s) must not exceed `duration` ({duration} s)"),
    )
}

/// The `[detectors]` table: each option of the kind its key takes (its range is the run's to
/// check, `config`), in the order of `named::Key`; `places` gets each value's span.
fn read_detectors(
    ctx: &Ctx<'_>,
    t: &TableReader<'_, '_, '_>,
    places: &mut BTreeMap<Key, Range<usize>>,
) -> Result<Vec<Named>, ScenarioError> {
    let mut out = Vec::new();
    for key in Key::ALL {
        let Some((path, value)) = t.get(key.name()) else {
            continue;
        };
        let raw = match value.get_ref() {
            DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
                Ok(n) => Raw::Integer(n),
                Err(_) => Raw::Other("an integer out of range"),
            },
            DeValue::Float(f) => match f.as_str().parse::<f64>() {
                Ok(x) => Raw::Float(x),
                Err(_) => Raw::Other("a float"),
            },
            DeValue::String(s) => Raw::String(s),
            other => Raw::Other(type_name(other)),
        };
        let named = key.read(raw).map_err(|e| {
            ctx.err(
                ScenarioErrorKind::WrongType,
                value.span(),
                &path,
                format!("`{path}` {e}"),
            )
        })?;
        places.insert(key, value.span());
        out.push(named);
    }
    Ok(out)
}
