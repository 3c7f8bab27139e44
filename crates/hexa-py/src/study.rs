//! Worlds and studies from Python: `hexa.world.generate` (`world::generate`, the scenario as
//! `hexa world` writes it), `import_movingai`, and `hexa.study`: the plan `hexa::studies` makes
//! of a study file or a dict of its shape, its runs in parallel, the rows as the results file's
//! JSON lines.

use crate::errors::{self, Kind};
use hexa::input::Disk;
use hexa::studies::{self, Files};
use hexa::study::results::{self, Format, Reader, Resume};
use hexa::study::summary::Summary;
use hexa::study::{parse_spec, Plan, Row, Shard, StudySpec};
use hexa::world::generate as worlds;
use pyo3::prelude::*;
use rayon::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// A generated world: `(name, scenario TOML, optimal length m)`. `kind`: rooms, clutter or
/// maze; `size`: the side of the square, m (default: the kind's).
#[pyfunction]
#[pyo3(signature = (kind, seed = 0, size = None))]
pub fn generate(
    py: Python<'_>,
    kind: &str,
    seed: u64,
    size: Option<f64>,
) -> PyResult<(String, String, f64)> {
    let kind = worlds::Kind::from_name(kind).ok_or_else(|| {
        errors::plain(
            py,
            Kind::World,
            &format!("`{kind}` is no kind of world: give rooms, clutter or maze"),
            "kind",
            None,
        )
    })?;
    let size_m = size.unwrap_or(kind.default_size_m());
    let g = py
        .detach(|| worlds::generate(worlds::Spec { kind, seed, size_m }))
        .map_err(|e| errors::plain(py, Kind::World, &format!("size: {e}"), "size", None))?;
    Ok((g.scenario.name.clone(), g.scenario.to_toml(), g.optimal_m))
}

/// A Moving AI problem as a world: `(name, scenario TOML, published optimal length m)`.
#[pyfunction]
#[pyo3(signature = (map, scen, row = 0, cell = 0.25, spacing = None))]
pub fn import_movingai(
    py: Python<'_>,
    map: String,
    scen: String,
    row: usize,
    cell: f64,
    spacing: Option<f64>,
) -> PyResult<(String, String, f64)> {
    let world = |e: String, file: &str| errors::plain(py, Kind::World, &e, file, None);
    let cell = studies::positive("cell", cell).map_err(|e| world(e.0, "cell"))?;
    let spacing = spacing.unwrap_or(studies::default_spacing(cell));
    let spacing = studies::positive("spacing", spacing).map_err(|e| world(e.0, "spacing"))?;
    let (map_path, scen_path) = (Path::new(&map), Path::new(&scen));
    let map_text = Disk.movingai(map_path).map_err(|e| world(e, &map))?;
    let scen_text = Disk.movingai(scen_path).map_err(|e| world(e, &scen))?;
    let (s, optimal) = studies::import(
        (map_path, &map_text),
        (scen_path, &scen_text),
        row,
        cell,
        (spacing, "spacing"),
    )
    .map_err(|e| world(e.0, &scen))?;
    Ok((s.name.clone(), s.to_toml(), optimal))
}

/// A study's spec: the study file's text (`toml`, with its path `file` for the places of its
/// errors), or the JSON of a dict of the same shape (`json`).
fn spec_of(
    py: Python<'_>,
    toml: Option<&str>,
    json: Option<&str>,
    file: &str,
) -> PyResult<StudySpec> {
    let bad = |m: String| errors::plain(py, Kind::Study, &m, file, None);
    match (toml, json) {
        (Some(text), _) => parse_spec(text).map_err(|e| bad(format!("{file}: {e}"))),
        (None, Some(text)) => {
            serde_json::from_str::<StudySpec>(text).map_err(|e| bad(format!("the study: {e}")))
        }
        (None, None) => Err(bad("give a study file or a dict".to_string())),
    }
}

/// Runs a study's runs — those of `shard` (`(k, n)`: the runs whose number is k modulo n), or
/// only `runs` — in parallel, as `hexa study` does. Returns the study's name, its number of
/// runs, and the rows as the results file's JSON lines, in run order.
#[pyfunction]
#[pyo3(signature = (toml = None, json = None, file = "<study>".to_string(), base = ".".to_string(), shard = None, runs = None))]
pub fn study(
    py: Python<'_>,
    toml: Option<String>,
    json: Option<String>,
    file: String,
    base: String,
    shard: Option<(u64, u64)>,
    runs: Option<Vec<u64>>,
) -> PyResult<(String, u64, Vec<String>)> {
    let (name, plan) = planned(py, toml.as_deref(), json.as_deref(), &file, &base)?;
    let shard = shard_of(py, shard)?;
    let todo = match runs {
        Some(runs) => {
            if let Some(r) = runs.iter().find(|&&r| r >= plan.len()) {
                return Err(errors::plain(
                    py,
                    Kind::Study,
                    &format!(
                        "runs: the study has {} runs; {r} is none of them",
                        plan.len()
                    ),
                    "runs",
                    None,
                ));
            }
            runs
        }
        None => Resume::new(&plan).todo(shard).1,
    };
    let cancel = AtomicBool::new(false);
    let stop = || cancel.load(Ordering::Relaxed);
    let rows = crate::run::with_signals(py, &cancel, || {
        let mut rows: Vec<Row> = todo
            .par_iter()
            .filter_map(|&i| plan.run(i, &stop))
            .collect();
        rows.sort_by_key(|r| r.index);
        rows
    })?;
    let lines = (rows.iter())
        .map(|r| String::from_utf8_lossy(&results::row_bytes(r, Format::JsonLines)).into_owned())
        .collect();
    Ok((name, plan.len(), lines))
}

/// The study's name, its number of runs, and the runs of `shard` (`(k, n)`), as `hexa study
/// --shard k/n` runs them: what a backend sends out.
#[pyfunction]
#[pyo3(signature = (toml = None, json = None, file = "<study>".to_string(), base = ".".to_string(), shard = None))]
pub fn plan_runs(
    py: Python<'_>,
    toml: Option<String>,
    json: Option<String>,
    file: String,
    base: String,
    shard: Option<(u64, u64)>,
) -> PyResult<(String, u64, Vec<u64>)> {
    let (name, plan) = planned(py, toml.as_deref(), json.as_deref(), &file, &base)?;
    let shard = shard_of(py, shard)?;
    Ok((name, plan.len(), Resume::new(&plan).todo(shard).1))
}

/// The plan of a study and its name.
fn planned(
    py: Python<'_>,
    toml: Option<&str>,
    json: Option<&str>,
    file: &str,
    base: &str,
) -> PyResult<(String, Plan)> {
    let spec = spec_of(py, toml, json, file)?;
    let source = toml.map(|t| (Path::new(file), t));
    let plan = py
        .detach(|| studies::plan(&spec, source, Path::new(base), &Disk))
        .map_err(|e| errors::plain(py, Kind::Study, &e.0, file, None))?;
    let name = spec
        .name
        .clone()
        .unwrap_or_else(|| studies::stem(Path::new(file)));
    Ok((name, plan))
}

fn shard_of(py: Python<'_>, shard: Option<(u64, u64)>) -> PyResult<Shard> {
    match shard {
        None => Ok(Shard::ALL),
        Some((index, count)) => format!("{index}/{count}")
            .parse::<Shard>()
            .map_err(|e| errors::plain(py, Kind::Study, &format!("shard: {e}"), "shard", None)),
    }
}

/// The summary table of rows (the results file's JSON lines), as `hexa study` prints it, the
/// `worst` worst runs listed.
#[pyfunction]
#[pyo3(signature = (lines, worst = 9))]
pub fn summary(py: Python<'_>, lines: Vec<String>, worst: usize) -> PyResult<String> {
    Ok(summarised(py, &lines, worst)?.report())
}

/// The study's comparison plot (`hexa study --plots`' `comparison.svg`): the success rate and
/// the path ratio of each automaton on each kind of world.
#[pyfunction]
pub fn comparison_svg(py: Python<'_>, lines: Vec<String>, title: &str) -> PyResult<String> {
    let summary = summarised(py, &lines, 0)?;
    Ok(hexa::plot::comparison_svg(title, &summary.bars()))
}

fn summarised(py: Python<'_>, lines: &[String], worst: usize) -> PyResult<Summary> {
    let mut reader = Reader::new(Format::JsonLines);
    let mut summary = Summary::new(worst);
    for (i, line) in lines.iter().enumerate() {
        let mut bytes = line.as_bytes().to_vec();
        if !bytes.ends_with(b"\n") {
            bytes.push(b'\n');
        }
        match reader.line(&bytes) {
            Ok(Some(row)) => summary.add(&row),
            Ok(None) => {}
            Err(e) => {
                return Err(errors::plain(
                    py,
                    Kind::Study,
                    &format!("row {i}: {e}"),
                    "rows",
                    None,
                ))
            }
        }
    }
    Ok(summary)
}
