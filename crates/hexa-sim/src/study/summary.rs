//! A study's summary, gathered row by row (a few numbers per run, no traces): per automaton the
//! success rate, the median and 90th-percentile path ratio and the median time of the arrived
//! runs, and the failures by cause; per swept parameter, the same against its value; and the
//! worst runs (failures first, by their distance to the goal at the end, then the highest path
//! ratios), to be drawn again.
//!
//! Each automaton's median ratio is over the runs *it* completed, so an automaton that only
//! gets through the easy worlds has a low one. The paired comparison puts two automata on the
//! same footing: over the worlds (a world and a noise setting) that both solved — every run of
//! each there arrived — each one's median ratio, with the median of its runs' ratios per world.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::{Row, RunEnd};
use crate::plot::{ComparisonBar, SweepSeries};

/// Runs that arrived and their path ratios and times.
#[derive(Debug, Clone, PartialEq)]
pub struct Tally {
    pub runs: u64,
    pub arrived: u64,
    /// The path ratios of the arrived runs (with an optimal length).
    pub ratios: Vec<f64>,
    /// The simulated times of the arrived runs, s.
    pub times_s: Vec<f64>,
    /// The runs that did not arrive, by how they ended.
    pub failures: BTreeMap<String, u64>,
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
            first_index: u64::MAX,
        }
    }
}

impl Tally {
    fn add(&mut self, row: &Row) {
        self.runs += 1;
        self.first_index = self.first_index.min(row.index);
        if row.end == RunEnd::Arrived {
            self.arrived += 1;
            if let Some(r) = row.ratio {
                self.ratios.push(r);
            }
            self.times_s.push(row.sim_time_s);
        } else {
            *self.failures.entry(row.end.name().to_string()).or_default() += 1;
        }
    }

    pub fn success_rate(&self) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            self.arrived as f64 / self.runs as f64
        }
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

    /// The table per automaton, as Markdown.
    pub fn table(&self) -> String {
        let mut out = String::from(
            "| automaton | runs | success | median ratio | p90 ratio | median time (s) | failures |\n|---|---:|---:|---:|---:|---:|---|\n",
        );
        let num = |v: Option<f64>, d: usize| v.map_or("–".to_string(), |v| format!("{v:.d$}"));
        for (name, t) in &self.automata {
            let failures: Vec<String> =
                t.failures.iter().map(|(k, n)| format!("{k} {n}")).collect();
            let _ = writeln!(
                out,
                "| {name} | {} | {:.1} % | {} | {} | {} | {} |",
                t.runs,
                100.0 * t.success_rate(),
                num(quantile(&t.ratios, 0.5), 3),
                num(quantile(&t.ratios, 0.9), 3),
                num(quantile(&t.times_s, 0.5), 1),
                if failures.is_empty() {
                    "–".to_string()
                } else {
                    failures.join(", ")
                }
            );
        }
        out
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
        let paired = self.paired_table();
        if paired.is_empty() {
            self.table()
        } else {
            format!(
                "{}\nOn the worlds both solved (per automaton, the median of its ratios there):\n\n{paired}",
                self.table()
            )
        }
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
