//! A study's summary, gathered row by row (a few numbers per run, no traces): per automaton its
//! SPL, the success rate, the median path ratio over all runs (a run that did not arrive counts
//! as an infinite ratio), the median and 90th-percentile path ratio and the median time of the
//! arrived runs, the runs cut by the time limit and the runs that stopped, by cause; per swept
//! parameter, the same against its value; and the worst runs (failures first, by their distance
//! to the goal at the end, then the highest path ratios), to be drawn again.
//!
//! SPL is success weighted by path length (Anderson et al. 2018, "On evaluation of embodied
//! navigation agents"): the mean over runs of S·ℓ/max(p, ℓ), S 1 for a run that arrived and 0
//! else, ℓ the optimal length and p the reference point's path; 1 only for a set that arrives
//! everywhere by the shortest way. It and the median over all runs compare sets that solve
//! different worlds; the median over the arrived runs does not (a set that only gets through
//! the easy worlds has a low one). The paired comparison puts two automata on the same footing
//! too: over the worlds (a world and a noise setting) that both solved — every run of each
//! there arrived — each one's median ratio, with the median of its runs' ratios per world.
//!
//! A study with `[robustness]` runs each world again moved (`WORLD@TRANSFORM`, with the
//! original's seed); [`Summary::robustness`] pairs each such run with its original's (the same
//! automaton, parameters, seed and noise setting) and counts, per automaton and transform, the
//! pairs whose outcome changed: one arrived and the other did not, or both arrived and the path
//! ratios differ by more than the tolerance (a share of the original's).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::{Row, RunEnd};
use crate::plot::{ComparisonBar, SweepSeries};
use crate::world::generate::{optimal_time_s, REFERENCE_SPEED_M_S};

/// Runs that arrived and their path ratios and times.
#[derive(Debug, Clone, PartialEq)]
pub struct Tally {
    pub runs: u64,
    pub arrived: u64,
    /// The path ratios of the arrived runs (with an optimal length).
    pub ratios: Vec<f64>,
    /// The simulated times of the arrived runs, s.
    pub times_s: Vec<f64>,
    /// The runs that did not arrive, by how they ended (`time-limit`: cut by the time limit;
    /// the others stopped).
    pub failures: BTreeMap<String, u64>,
    /// Each run's S·ℓ/max(p, ℓ), for the runs with an optimal length ([`Tally::spl`]).
    pub scores: Vec<f64>,
    /// Each run's path ratio, infinite for a run that did not arrive (runs with an optimal
    /// length).
    pub all_ratios: Vec<f64>,
    /// The arrived runs' times over their world's optimal time (`generate::optimal_time_s`),
    /// for runs with a positive optimal length: what a time limit must leave room for.
    pub time_ratios: Vec<f64>,
    /// The least run number seen (runs are numbered automaton by automaton: the study's order).
    pub first_index: u64,
}

/// The `q`-quantile (0–1) of `values` by the nearest rank; `None` when empty.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
    Some(v[rank - 1])
}

impl Default for Tally {
    fn default() -> Tally {
        Tally {
            runs: 0,
            arrived: 0,
            ratios: Vec::new(),
            times_s: Vec::new(),
            failures: BTreeMap::new(),
            scores: Vec::new(),
            all_ratios: Vec::new(),
            time_ratios: Vec::new(),
            first_index: u64::MAX,
        }
    }
}

impl Tally {
    /// The table's columns after the name, `|`-separated.
    fn columns(&self) -> String {
        let num = |v: Option<f64>, d: usize| v.map_or("–".to_string(), |v| format!("{v:.d$}"));
        let stopped: Vec<String> = self.stopped().map(|(k, n)| format!("{k} {n}")).collect();
        format!(
            "{} | {} | {} | {} | {} | {} | {} | {} | {}",
            self.runs,
            ratio_text(self.spl()),
            percent(self.success_rate()),
            ratio_text(self.median_all()),
            ratio_text(quantile(&self.ratios, 0.5)),
            ratio_text(quantile(&self.ratios, 0.9)),
            num(quantile(&self.times_s, 0.5), 1),
            self.cut(),
            if stopped.is_empty() {
                "–".to_string()
            } else {
                stopped.join(", ")
            }
        )
    }

    fn add(&mut self, row: &Row) {
        self.runs += 1;
        self.first_index = self.first_index.min(row.index);
        if row.end == RunEnd::Arrived {
            self.arrived += 1;
            if let Some(r) = row.ratio {
                self.ratios.push(r);
            }
            self.times_s.push(row.sim_time_s);
            if let Some(l) = row.optimal_m.filter(|l| *l > 0.0) {
                self.time_ratios.push(row.sim_time_s / optimal_time_s(l));
            }
        } else {
            *self.failures.entry(row.end.name().to_string()).or_default() += 1;
        }
        if let Some(score) = score(row) {
            self.scores.push(score);
            let arrived = row.end == RunEnd::Arrived;
            self.all_ratios.push(match row.ratio {
                Some(r) if arrived => r,
                // An optimal length of 0 (the start at the goal): an arrived run's ratio is 1.
                None if arrived => 1.0,
                _ => f64::INFINITY,
            });
        }
    }

    /// SPL: the mean of [`Tally::scores`] (summed in increasing order, so that the rows' order
    /// does not change the last bits); `None` without a run with an optimal length.
    pub fn spl(&self) -> Option<f64> {
        if self.scores.is_empty() {
            return None;
        }
        let mut v = self.scores.clone();
        v.sort_by(f64::total_cmp);
        Some(v.iter().sum::<f64>() / v.len() as f64)
    }

    /// The median path ratio over every run with an optimal length, a run that did not arrive
    /// counted as infinite: infinite when half the runs or more did not arrive.
    pub fn median_all(&self) -> Option<f64> {
        quantile(&self.all_ratios, 0.5)
    }

    /// The runs the time limit cut (`time-limit`).
    pub fn cut(&self) -> u64 {
        self.failures
            .get(RunEnd::TimeLimit.name())
            .copied()
            .unwrap_or(0)
    }

    /// The runs that stopped before the time limit away from the goal, by how they ended.
    pub fn stopped(&self) -> impl Iterator<Item = (&str, u64)> {
        (self.failures.iter())
            .filter(|(k, _)| k.as_str() != RunEnd::TimeLimit.name())
            .map(|(k, n)| (k.as_str(), *n))
    }

    pub fn success_rate(&self) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            self.arrived as f64 / self.runs as f64
        }
    }
}

/// A run's S·ℓ/max(p, ℓ) (SPL's term): 0 for a run that did not arrive; `None` for a run
/// with no optimal length (no way keeps the clearance).
pub fn score(row: &Row) -> Option<f64> {
    let l = row.optimal_m?;
    if row.end != RunEnd::Arrived {
        return Some(0.0);
    }
    let p = row.path_reference_m;
    Some(if l <= 0.0 { 1.0 } else { l / p.max(l) })
}

/// A ratio as the tables write it: three decimals, `∞` for a median over failures, `–` for
/// none.
fn ratio_text(v: Option<f64>) -> String {
    match v {
        None => "–".to_string(),
        Some(v) if v.is_infinite() => "∞".to_string(),
        Some(v) => format!("{v:.3}"),
    }
}

/// A share as the tables write it: `88.5 %`, `100 %`.
fn percent(share: f64) -> String {
    if share == 1.0 {
        "100 %".to_string()
    } else {
        format!("{:.1} %", 100.0 * share)
    }
}

/// How a run ended, for the table of runs: `arrived, 32.8 s, 1.44 m` (the time and the
/// CoG's path), else how it ended and how far from the goal (`time limit, 1.68 m left`).
fn run_cell(row: &Row) -> String {
    let left = row
        .goal_distance_m
        .map_or(String::new(), |d| format!(", {d:.2} m left"));
    match row.end {
        RunEnd::Arrived => format!("arrived, {:.1} s, {:.2} m", row.sim_time_s, row.path_cog_m),
        RunEnd::TimeLimit => format!("time limit{left}"),
        end => format!("{}{left}", end.name()),
    }
}

/// The tables a study writes into a Markdown file ([`fill_markdown`]), by the name its marker
/// gives.
pub const MARKDOWN_TABLES: [&str; 7] = [
    "summary",
    "kinds",
    "paired",
    "time-limit",
    "arrival",
    "runs",
    "robustness",
];

/// The default tolerance of [`Summary::robustness`]: a moved world's path ratio that differs
/// from its original's by more than this share of it is a change.
pub const DEFAULT_TOLERANCE: f64 = 0.1;

/// Why a Markdown file's markers cannot be filled: the line (1-based) of the marker.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MarkdownError {
    #[error("no marker `<!-- study {study} TABLE -->` names this study (TABLE one of {})", MARKDOWN_TABLES.join(", "))]
    NoMarker { study: String },
    #[error("line {line}: no table `{name}` (one of {})", MARKDOWN_TABLES.join(", "))]
    UnknownTable { line: usize, name: String },
    #[error("line {line}: the marker has no `<!-- end study -->` after it")]
    Unclosed { line: usize },
}

/// The marker that ends a table a study writes.
pub const MARKDOWN_END: &str = "<!-- end study -->";

/// `text` (Markdown) with what lies between each marker line `<!-- study STUDY TABLE -->` of
/// this study and the next `<!-- end study -->` line replaced by the summary's table TABLE (one
/// of [`MARKDOWN_TABLES`]); other studies' markers, and everything else, kept byte for byte.
pub fn fill_markdown(text: &str, study: &str, s: &Summary) -> Result<String, MarkdownError> {
    let mut out = String::with_capacity(text.len());
    let mut lines = text.split_inclusive('\n').enumerate();
    let mut found = false;
    while let Some((i, line)) = lines.next() {
        out.push_str(line);
        let marker = (line.trim().strip_prefix("<!-- study "))
            .and_then(|m| m.strip_suffix("-->"))
            .map(|m| m.split_whitespace().collect::<Vec<_>>());
        let Some([name, table]) = marker.as_deref() else {
            continue;
        };
        if *name != study {
            continue;
        }
        let body = match *table {
            "summary" => s.table(),
            "kinds" => s.kinds_table(),
            "paired" => s.paired_table(),
            "time-limit" => format!("{}\n", s.time_limit_text()),
            "arrival" => s.arrival_table(),
            "runs" => s.runs_table(),
            "robustness" => s.robustness_table(),
            other => {
                return Err(MarkdownError::UnknownTable {
                    line: i + 1,
                    name: other.to_string(),
                })
            }
        };
        found = true;
        if !line.ends_with('\n') {
            out.push('\n');
        }
        out.push_str(&body);
        match lines.find(|(_, l)| l.trim() == MARKDOWN_END) {
            Some((_, end)) => out.push_str(end),
            None => return Err(MarkdownError::Unclosed { line: i + 1 }),
        }
    }
    if found {
        Ok(out)
    } else {
        Err(MarkdownError::NoMarker {
            study: study.to_string(),
        })
    }
}

/// The summary of a study's rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Per automaton, in the study's order (by the least run number seen), whatever order the
    /// rows come in.
    pub automata: Vec<(String, Tally)>,
    /// Per parameter name, per automaton, per value (as written in the rows).
    pub sweeps: BTreeMap<String, BTreeMap<String, BTreeMap<String, Tally>>>,
    /// The worst runs: (badness, run number), worst first, at most `keep_worst`.
    pub worst: Vec<(f64, u64)>,
    keep_worst: usize,
    /// Per automaton (as in `automata`), per world and noise setting: whether every run there
    /// arrived, and the ratios of those that did (for `paired`).
    worlds: BTreeMap<String, BTreeMap<WorldKey, (bool, Vec<f64>)>>,
    /// Per automaton, per kind of world ([`world_kind`]).
    pub kinds: BTreeMap<String, BTreeMap<String, Tally>>,
    /// Per automaton, per world: the least run number there and the cell of the table of runs
    /// ([`Summary::runs_table`]) of each of its runs.
    cells: BTreeMap<String, BTreeMap<String, (u64, Vec<String>)>>,
    /// The study's time limit, where the caller knows it (a merge of results files does not):
    /// [`Summary::report`] says it with the runs it cut.
    pub time_limit: Option<TimeLimit>,
    /// Per automaton, per run of an original world (its world, parameters, seed and noise
    /// setting): its outcome and its moved copies', by transform.
    outcomes: BTreeMap<String, BTreeMap<RunKey, Pair>>,
    /// [`Summary::robustness`]'s tolerance, a share ([`DEFAULT_TOLERANCE`] unless the caller
    /// sets the study's).
    pub tolerance: f64,
}

/// A run of an original world: its world, parameters, seed and noise setting.
type RunKey = (String, String, u64, String);

/// Whether a run arrived, and its path ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Outcome {
    arrived: bool,
    ratio: Option<f64>,
}

/// A run of an original world and its moved copies'.
#[derive(Debug, Clone, Default, PartialEq)]
struct Pair {
    original: Option<Outcome>,
    moved: BTreeMap<String, Outcome>,
}

/// How often an automaton's outcome changed when its worlds were moved by one transform.
#[derive(Debug, Clone, PartialEq)]
pub struct Robustness {
    pub automaton: String,
    pub transform: String,
    /// The moved runs whose original's run is in the rows.
    pub compared: u64,
    /// Those of which one arrived and the other did not.
    pub arrival_changed: u64,
    /// Those of which both arrived and the ratios differ by more than the tolerance.
    pub ratio_changed: u64,
}

impl Robustness {
    /// The share of the compared runs whose outcome changed (either way).
    pub fn changed_share(&self) -> f64 {
        if self.compared == 0 {
            0.0
        } else {
            (self.arrival_changed + self.ratio_changed) as f64 / self.compared as f64
        }
    }
}

/// A world's name split into its original's and the transform that moved it
/// (`maze-3@small`: `maze-3` and `small`); the name itself and `None` for an original world.
pub fn moved_name(name: &str) -> (&str, Option<&str>) {
    match name.rsplit_once('@') {
        Some((world, t))
            if !world.is_empty()
                && !t.is_empty()
                && t.chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') =>
        {
            (world, Some(t))
        }
        _ => (name, None),
    }
}

/// A study's time limit: the study's `until`, or each world's own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeLimit {
    /// The study's `until`, s, where it sets one.
    pub study_s: Option<f64>,
    /// The least and the greatest of the runs' limits, s.
    pub least_s: f64,
    pub greatest_s: f64,
}

/// A world's name as the tables show it: a scenario file's stem (`sim1` for
/// `examples/scenarios/sim1.toml`), else the name.
pub fn world_label(name: &str) -> String {
    let (world, moved) = moved_name(name);
    let file = world.rsplit('/').next().unwrap_or(world);
    let file = file.strip_suffix(".toml").unwrap_or(file);
    match moved {
        Some(t) => format!("{file}@{t}"),
        None => file.to_string(),
    }
}

/// The kind of a world for the table by kind: its name without a last `-SEED` (`maze-17` is a
/// `maze`), else the name; a moved world is of its original's kind.
pub fn world_kind(name: &str) -> String {
    let name = world_label(moved_name(name).0);
    match name.rsplit_once('-') {
        Some((kind, seed)) if !seed.is_empty() && seed.bytes().all(|b| b.is_ascii_digit()) => {
            kind.to_string()
        }
        _ => name,
    }
}

/// A world of the paired comparison: its name and the noise setting's.
type WorldKey = (String, String);

/// Two automata on the worlds both solved ([`Summary::paired`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    pub a: String,
    pub b: String,
    /// The worlds (world and noise setting) both solved, with a ratio for each.
    pub worlds: usize,
    /// The median over those worlds of each one's per-world median ratio.
    pub a_median: f64,
    pub b_median: f64,
    /// The worlds where a's path was the shorter (ratio strictly less).
    pub a_shorter: usize,
}

impl Summary {
    /// An empty summary that keeps the `keep_worst` worst runs.
    pub fn new(keep_worst: usize) -> Summary {
        Summary {
            automata: Vec::new(),
            sweeps: BTreeMap::new(),
            worst: Vec::new(),
            keep_worst,
            worlds: BTreeMap::new(),
            kinds: BTreeMap::new(),
            cells: BTreeMap::new(),
            time_limit: None,
            outcomes: BTreeMap::new(),
            tolerance: DEFAULT_TOLERANCE,
        }
    }

    pub fn add(&mut self, row: &Row) {
        let i = match self.automata.iter().position(|(a, _)| *a == row.automaton) {
            Some(i) => i,
            None => {
                self.automata
                    .push((row.automaton.clone(), Tally::default()));
                self.automata.len() - 1
            }
        };
        self.automata[i].1.add(row);
        self.automata.sort_by_key(|(_, t)| t.first_index);
        let cell = (self.cells.entry(row.automaton.clone()).or_default())
            .entry(row.world.clone())
            .or_insert((row.index, Vec::new()));
        cell.0 = cell.0.min(row.index);
        cell.1.push(run_cell(row));
        self.kinds
            .entry(row.automaton.clone())
            .or_default()
            .entry(world_kind(&row.world))
            .or_default()
            .add(row);
        let (world, moved) = moved_name(&row.world);
        let key = (
            world.to_string(),
            row.params.clone(),
            row.seed,
            row.noise.clone(),
        );
        let outcome = Outcome {
            arrived: row.end == RunEnd::Arrived,
            ratio: row.ratio,
        };
        let pair = (self.outcomes.entry(row.automaton.clone()).or_default())
            .entry(key)
            .or_default();
        match moved {
            Some(t) => {
                pair.moved.insert(t.to_string(), outcome);
            }
            None => pair.original = Some(outcome),
        }
        let world = self
            .worlds
            .entry(row.automaton.clone())
            .or_default()
            .entry((row.world.clone(), row.noise.clone()))
            .or_insert((true, Vec::new()));
        match (row.end == RunEnd::Arrived, row.ratio) {
            (true, Some(r)) => world.1.push(r),
            _ => world.0 = false,
        }
        for pair in row.params.split(' ').filter(|p| !p.is_empty()) {
            if let Some((name, value)) = pair.split_once('=') {
                self.sweeps
                    .entry(name.to_string())
                    .or_default()
                    .entry(row.automaton.clone())
                    .or_default()
                    .entry(value.to_string())
                    .or_default()
                    .add(row);
            }
        }
        // Failures rank above every arrived run, farthest from the goal first.
        let badness = if row.end == RunEnd::Arrived {
            row.ratio.unwrap_or(0.0)
        } else {
            1e12 + row.goal_distance_m.unwrap_or(1e6)
        };
        if self.keep_worst > 0 {
            let at = self.worst.partition_point(|(b, i)| {
                (*b, std::cmp::Reverse(*i)) > (badness, std::cmp::Reverse(row.index))
            });
            self.worst.insert(at, (badness, row.index));
            self.worst.truncate(self.keep_worst);
        }
    }

    /// The table per automaton, as Markdown: SPL first, then the success rate, the median
    /// ratio over all runs (failures infinite), the median and 90th percentile over the arrived
    /// runs, their median time, the runs the time limit cut, and those that stopped, by cause.
    pub fn table(&self) -> String {
        let mut out = String::from(
            "| automaton | runs | SPL | success | median ratio, all runs | median ratio, arrived | p90 ratio, arrived | median time (s) | cut by the time limit | stopped |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n",
        );
        for (name, t) in &self.automata {
            let _ = writeln!(out, "| {name} | {} |", t.columns());
        }
        out
    }

    /// The table per automaton and kind of world ([`world_kind`]: SPL, success, median ratio
    /// over all runs), as Markdown; empty when every world is of one kind.
    pub fn kinds_table(&self) -> String {
        let mut kinds: Vec<&str> = Vec::new();
        for per in self.kinds.values() {
            for k in per.keys() {
                if !kinds.contains(&k.as_str()) {
                    kinds.push(k);
                }
            }
        }
        if kinds.len() < 2 {
            return String::new();
        }
        kinds.sort();
        let mut out = String::from("| automaton |");
        for k in &kinds {
            let _ = write!(out, " {k} |");
        }
        out.push_str("\n|---|");
        out.push_str(&"---|".repeat(kinds.len()));
        out.push('\n');
        for (name, _) in &self.automata {
            let _ = write!(out, "| {name} |");
            let per = self.kinds.get(name);
            for k in &kinds {
                match per.and_then(|p| p.get(*k)) {
                    Some(t) => {
                        let _ = write!(
                            out,
                            " {}, {}, {} |",
                            ratio_text(t.spl()),
                            percent(t.success_rate()),
                            ratio_text(t.median_all())
                        );
                    }
                    None => out.push_str(" – |"),
                }
            }
            out.push('\n');
        }
        out
    }

    /// Per automaton, the arrived runs' times over their world's optimal time (the optimal
    /// length at `generate::REFERENCE_SPEED_M_S`): its median, 90th and 99th percentiles and
    /// greatest, as Markdown. A world's time limit must leave room for the tail.
    pub fn arrival_table(&self) -> String {
        let mut out = format!(
            "| automaton | arrived | time / optimal time (at {REFERENCE_SPEED_M_S} m/s): median | p90 | p99 | greatest |\n|---|---:|---:|---:|---:|---:|\n"
        );
        let num = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.2}"));
        for (name, t) in &self.automata {
            let r = &t.time_ratios;
            let _ = writeln!(
                out,
                "| {name} | {} | {} | {} | {} | {} |",
                r.len(),
                num(quantile(r, 0.5)),
                num(quantile(r, 0.9)),
                num(quantile(r, 0.99)),
                num(quantile(r, 1.0)),
            );
        }
        out
    }

    /// Per automaton and world (in the study's order), how its run ended (`arrived, 32.8 s,
    /// 1.44 m`: the time and the CoG's path; else the end and the distance left), as Markdown;
    /// the cells of several runs `; `-separated.
    pub fn runs_table(&self) -> String {
        let mut worlds: BTreeMap<&str, u64> = BTreeMap::new();
        for per in self.cells.values() {
            for (w, (i, _)) in per {
                let least = worlds.entry(w).or_insert(*i);
                *least = (*least).min(*i);
            }
        }
        let mut order: Vec<(&str, u64)> = worlds.into_iter().collect();
        // Runs are numbered world by world within an automaton: the least run number of each
        // orders the worlds as the study lists them.
        order.sort_by_key(|(w, i)| (*i, *w));
        let mut out = String::from("| automaton |");
        for (w, _) in &order {
            let _ = write!(out, " {} |", world_label(w));
        }
        out.push_str("\n|---|");
        out.push_str(&"---|".repeat(order.len()));
        out.push('\n');
        for (name, _) in &self.automata {
            let _ = write!(out, "| {name} |");
            let per = self.cells.get(name);
            for (w, _) in &order {
                match per.and_then(|p| p.get(*w)) {
                    Some((_, cells)) => {
                        let _ = write!(out, " {} |", cells.join("; "));
                    }
                    None => out.push_str(" – |"),
                }
            }
            out.push('\n');
        }
        out
    }

    /// Per automaton (in the study's order) and transform (by name), how often the outcome
    /// changed in the moved worlds; empty when no row is of a moved world.
    pub fn robustness(&self) -> Vec<Robustness> {
        let mut out = Vec::new();
        for (name, _) in &self.automata {
            let mut per: BTreeMap<&str, Robustness> = BTreeMap::new();
            for pair in self.outcomes.get(name).into_iter().flat_map(|o| o.values()) {
                for (t, m) in &pair.moved {
                    let r = per.entry(t).or_insert_with(|| Robustness {
                        automaton: name.clone(),
                        transform: t.clone(),
                        compared: 0,
                        arrival_changed: 0,
                        ratio_changed: 0,
                    });
                    let Some(o) = pair.original else { continue };
                    r.compared += 1;
                    if o.arrived != m.arrived {
                        r.arrival_changed += 1;
                    } else if let (true, Some(a), Some(b)) = (o.arrived, o.ratio, m.ratio) {
                        if (b - a).abs() > self.tolerance * a {
                            r.ratio_changed += 1;
                        }
                    }
                }
            }
            out.extend(per.into_values());
        }
        out
    }

    /// [`Summary::robustness`] as Markdown; empty without moved worlds.
    pub fn robustness_table(&self) -> String {
        let rows = self.robustness();
        if rows.is_empty() {
            return String::new();
        }
        let tol = 100.0 * self.tolerance;
        let mut out = format!(
            "| automaton | transform | runs compared | arrival changed | ratio changed by > {tol} % | changed |\n|---|---|---:|---:|---:|---:|\n"
        );
        for r in rows {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} |",
                r.automaton,
                r.transform,
                r.compared,
                r.arrival_changed,
                r.ratio_changed,
                percent(r.changed_share())
            );
        }
        out
    }

    /// The time limit and the runs it cut, in words.
    pub fn time_limit_text(&self) -> String {
        let runs: u64 = self.automata.iter().map(|(_, t)| t.runs).sum();
        let cut: u64 = self.automata.iter().map(|(_, t)| t.cut()).sum();
        let limit = match self.time_limit {
            None => "The time limit".to_string(),
            Some(TimeLimit {
                study_s: Some(s), ..
            }) => format!("The study's time limit ({s} s)"),
            Some(TimeLimit {
                least_s,
                greatest_s,
                ..
            }) if least_s == greatest_s => format!("The worlds' time limit ({least_s} s)"),
            Some(TimeLimit {
                least_s,
                greatest_s,
                ..
            }) => format!("The worlds' time limits ({least_s} to {greatest_s} s)"),
        };
        format!("{limit} cut {cut} of the {runs} runs.")
    }

    /// Every pair of automata (in the study's order, the earlier one first) on the worlds both
    /// solved; pairs with no such world are left out.
    pub fn paired(&self) -> Vec<Paired> {
        let solved = |name: &str| -> BTreeMap<&WorldKey, f64> {
            self.worlds
                .get(name)
                .into_iter()
                .flatten()
                .filter(|(_, (all, ratios))| *all && !ratios.is_empty())
                .filter_map(|(k, (_, ratios))| Some((k, quantile(ratios, 0.5)?)))
                .collect()
        };
        let mut out = Vec::new();
        for (i, (a, _)) in self.automata.iter().enumerate() {
            let sa = solved(a);
            for (b, _) in &self.automata[i + 1..] {
                let sb = solved(b);
                let both: Vec<(f64, f64)> = sa
                    .iter()
                    .filter_map(|(k, ra)| Some((*ra, *sb.get(k)?)))
                    .collect();
                let (ra, rb): (Vec<f64>, Vec<f64>) = both.iter().copied().unzip();
                let (Some(a_median), Some(b_median)) = (quantile(&ra, 0.5), quantile(&rb, 0.5))
                else {
                    continue;
                };
                out.push(Paired {
                    a: a.clone(),
                    b: b.clone(),
                    worlds: both.len(),
                    a_median,
                    b_median,
                    a_shorter: both.iter().filter(|(x, y)| x < y).count(),
                });
            }
        }
        out
    }

    /// The paired comparison ([`Summary::paired`]) as Markdown; empty for fewer than two
    /// automata.
    pub fn paired_table(&self) -> String {
        let pairs = self.paired();
        if pairs.is_empty() {
            return String::new();
        }
        let mut out = String::from(
            "| automaton | against | worlds both solved | its median ratio | the other's | its path shorter |\n|---|---|---:|---:|---:|---:|\n",
        );
        for p in pairs {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {:.3} | {:.3} | {:.1} % |",
                p.a,
                p.b,
                p.worlds,
                p.a_median,
                p.b_median,
                100.0 * p.a_shorter as f64 / p.worlds as f64
            );
        }
        out
    }

    /// What a study prints at its end: the table per automaton and, for two automata or more,
    /// the paired comparison under its heading.
    pub fn report(&self) -> String {
        let mut out = format!(
            "{}\n{}\n\nThe arrived runs' times, over their world's optimal time:\n\n{}",
            self.table(),
            self.time_limit_text(),
            self.arrival_table()
        );
        let kinds = self.kinds_table();
        if !kinds.is_empty() {
            let _ = write!(
                out,
                "\nBy kind of world (SPL, success, median ratio over all runs):\n\n{kinds}"
            );
        }
        let robust = self.robustness_table();
        if !robust.is_empty() {
            let _ = write!(
                out,
                "\nIn the moved worlds (each run against its original's, the same seed):\n\n{robust}"
            );
        }
        let paired = self.paired_table();
        if !paired.is_empty() {
            let _ = write!(
                out,
                "\nOn the worlds both solved (per automaton, the median of its ratios there):\n\n{paired}"
            );
        }
        out
    }

    /// The bars of the comparison plot.
    pub fn bars(&self) -> Vec<ComparisonBar> {
        self.automata
            .iter()
            .map(|(name, t)| ComparisonBar {
                name: name.clone(),
                success_rate: t.success_rate(),
                ratio_median: quantile(&t.ratios, 0.5),
                ratio_p90: quantile(&t.ratios, 0.9),
            })
            .collect()
    }

    /// The series of a swept parameter's plot (values that do not read as numbers left out).
    pub fn sweep(&self, parameter: &str) -> Vec<SweepSeries> {
        self.sweeps
            .get(parameter)
            .into_iter()
            .flat_map(|per| per.iter())
            .map(|(name, values)| SweepSeries {
                name: name.clone(),
                points: values
                    .iter()
                    .filter_map(|(v, t)| {
                        let x: f64 = v.parse().ok()?;
                        Some((x, t.success_rate(), quantile(&t.ratios, 0.5)))
                    })
                    .collect(),
            })
            .collect()
    }
}
