//! A study's inputs made into its `study::Plan`: the study file's (or the short form's)
//! automata, their parameter sets, and its worlds — scenario files by glob, generated worlds
//! (in parallel), Moving AI problems (`import`) — read through the caller's [`Files`], so that
//! `hexa study` and the Python package build the same plan from the same spec, and no I/O
//! happens here. Errors are the messages `hexa study` prints, at the study file's line and
//! column where the study file names the key.

use hexa_sim::study::{
    param_sets, spec_key_span, unsettable, AutomatonInput, AutomatonSource, Noise, Plan, Settings,
    StudyError, StudySpec, Unsettable, WorldInput, WorldSource,
};
use hexa_sim::world::generate;
use hexa_sim::world::movingai::{self, ImportSettings};
use hexa_sim::world::scenario::Scenario;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// How a caller reads a study's files: each reader's error is its message (`cannot read …`).
pub trait Files: Sync {
    /// A `.ha` file's text.
    fn automaton(&self, path: &Path) -> Result<String, String>;
    /// A scenario file's text.
    fn scenario(&self, path: &Path) -> Result<String, String>;
    /// A Moving AI `.map` or `.scen` file's text.
    fn movingai(&self, path: &Path) -> Result<String, String>;
    /// The files a glob names, sorted; an error when it names none.
    fn expand(&self, pattern: &str) -> Result<Vec<PathBuf>, String>;
}

/// Why a study cannot be planned: the message, as `hexa study` prints it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct PlanError(pub String);

fn err(message: impl Into<String>) -> PlanError {
    PlanError(message.into())
}

/// A positive, finite length setting (`flag` names it).
pub fn positive(flag: &str, v: f64) -> Result<f64, PlanError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(err(format!(
            "{flag} must be a finite length above 0 m, not {v}"
        )))
    }
}

/// The default point spacing of walls imported with cells of `cell_m`.
pub fn default_spacing(cell_m: f64) -> f64 {
    (cell_m / 5.0).min(generate::WALL_SPACING_M)
}

/// The file's name without its extension.
pub fn stem(p: &Path) -> String {
    p.file_stem().map_or_else(
        || p.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

/// The world of problem `row` of a `.scen` file on its map (each a path and its text), with
/// its published optimal length (m). `spacing_from` names the setting the spacing came from
/// (`--spacing`, `worlds[0].spacing`): a world of more points than a scenario may have is
/// refused here, as `hexa run` would refuse it.
pub fn import(
    (map_path, map_text): (&Path, &str),
    (scen_path, scen_text): (&Path, &str),
    row: usize,
    cell_m: f64,
    (spacing_m, spacing_from): (f64, &str),
) -> Result<(Scenario, f64), PlanError> {
    let map =
        movingai::parse_map(map_text).map_err(|e| err(format!("{}:{e}", map_path.display())))?;
    let problems =
        movingai::parse_scen(scen_text).map_err(|e| err(format!("{}:{e}", scen_path.display())))?;
    let p = problems.get(row).ok_or_else(|| {
        err(format!(
            "`{}` has {} problems; --row {row} is not one of them (0-based)",
            scen_path.display(),
            problems.len()
        ))
    })?;
    movingai::check_problem(&map, p).map_err(|e| err(format!("{}: {e}", scen_path.display())))?;
    let optimal_m = p.optimal_cells * cell_m;
    let map_stem = map_path
        .file_stem()
        .map_or("map".into(), |s| s.to_string_lossy().into_owned());
    let scenario = movingai::to_scenario(
        &map,
        p.start,
        p.goal,
        ImportSettings {
            cell_m,
            spacing_m,
            duration_s: generate::time_limit_s(optimal_m),
        },
        &format!("{map_stem}-{row}"),
        &format!(
            "imported: {} problem {row} (line {}), cell {cell_m} m; published optimal length {} cells = {optimal_m} m",
            scen_path.display(),
            p.line,
            p.optimal_cells
        ),
    );
    movingai::check_points(&scenario).map_err(|e| {
        err(format!(
            "{spacing_from} {}: `{}`: {e}",
            hexa_exec::fmt_real(spacing_m),
            map_path.display()
        ))
    })?;
    Ok((scenario, optimal_m))
}

/// Where a study file names `u` of its `automaton`-th entry: `FILE:LINE:COLUMN: ` (or
/// `FILE: ` where the name's key cannot be found in the text).
fn spec_place(path: &Path, text: &str, automaton: usize, u: &Unsettable) -> String {
    match spec_key_span(text, automaton, u.table, &u.name) {
        Some(span) => {
            let (line, column) = hexa_diag::line_col(text, span.start);
            format!("{}:{line}:{column}: ", path.display())
        }
        None => format!("{}: ", path.display()),
    }
}

/// A study's error, at its place in the study file (`FILE:LINE:COLUMN: `) when it has one there
/// (TOML's own errors say their line).
pub fn study_error(source: Option<(&Path, &str)>, e: StudyError) -> PlanError {
    match (source, &e) {
        (Some((path, _)), StudyError::Toml(_)) => err(format!("{}: {e}", path.display())),
        (Some((path, text)), _) => match e.place(text) {
            Some((line, column)) => err(format!("{}:{line}:{column}: {e}", path.display())),
            None => err(e.to_string()),
        },
        (None, _) => err(e.to_string()),
    }
}

/// The plan of `spec`: its files named relative to `base`, read through `files`; `source`, the
/// study file and its text, places the errors.
pub fn plan(
    spec: &StudySpec,
    source: Option<(&Path, &str)>,
    base: &Path,
    files: &impl Files,
) -> Result<Plan, PlanError> {
    let error = |e| study_error(source, e);
    let settings = Settings::from_spec(spec).map_err(error)?;
    let mut automata: Vec<AutomatonInput> = Vec::new();
    for (i, a) in spec.automata.iter().enumerate() {
        let (text, stem_name) = match a.source(i).map_err(error)? {
            AutomatonSource::File(file) => {
                let path = base.join(file);
                let text = files
                    .automaton(&path)
                    .map_err(|e| err(format!("automata[{i}]: {e}")))?;
                (text, stem(&path))
            }
            AutomatonSource::Reference(name, text) => (text.to_string(), name.to_string()),
        };
        let name = a.name.clone().unwrap_or(stem_name);
        if automata.iter().any(|b| b.name == name) {
            return Err(err(format!(
                "automata[{i}]: two automata are named `{name}`; give each its `name`"
            )));
        }
        let params = param_sets(a, spec.seed, i).map_err(error)?;
        // A name no run could set would make every run of the entry an error: refused here,
        // before any run, where the study file names it.
        let unset = unsettable(a, &text);
        if !unset.is_empty() {
            let lines: Vec<String> = unset
                .iter()
                .map(|u| {
                    let at = source
                        .map_or_else(String::new, |(path, text)| spec_place(path, text, i, u));
                    format!("{at}automata[{i}].{}.{}: {u}", u.table, u.name)
                })
                .collect();
            return Err(err(lines.join("\n")));
        }
        automata.push(AutomatonInput { name, text, params });
    }
    let mut worlds: Vec<WorldInput> = Vec::new();
    for (i, w) in spec.worlds.iter().enumerate() {
        match w.source(i).map_err(error)? {
            WorldSource::Files(patterns) => {
                for pattern in patterns {
                    let full = base.join(&pattern);
                    for file in files.expand(&full.to_string_lossy()).map_err(err)? {
                        let text = files
                            .scenario(&file)
                            .map_err(|e| err(format!("worlds[{i}]: {e}")))?;
                        worlds.push(WorldInput {
                            name: file.display().to_string(),
                            text,
                            published_optimal_m: None,
                        });
                    }
                }
            }
            WorldSource::Generate(kind, w) => {
                let size = w.size.unwrap_or(kind.default_size_m());
                let first = w.seed.unwrap_or(0);
                let seeds: Vec<u64> = (first..first + u64::from(w.count.unwrap_or(1))).collect();
                let generated = seeds
                    .par_iter()
                    .map(|&seed| {
                        let spec = generate::Spec {
                            kind,
                            seed,
                            size_m: size,
                        };
                        let g = generate::generate(spec).map_err(|e| {
                            err(format!("worlds[{i}] ({} seed {seed}): {e}", kind.name()))
                        })?;
                        Ok(WorldInput {
                            name: g.scenario.name.clone(),
                            text: g.scenario.to_toml(),
                            published_optimal_m: None,
                        })
                    })
                    .collect::<Result<Vec<WorldInput>, PlanError>>()?;
                worlds.extend(generated);
            }
            WorldSource::Import { map, scen } => {
                let (map, scen) = (base.join(map), base.join(scen));
                let cell = positive(&format!("worlds[{i}].cell"), w.cell.unwrap_or(0.25))?;
                let spacing = positive(
                    &format!("worlds[{i}].spacing"),
                    w.spacing.unwrap_or(default_spacing(cell)),
                )?;
                // In the order `hexa study` has always read them: the problems first when
                // their count is needed, else the map first.
                let (map_text, scen_text) = if w.rows.is_none() {
                    let scen_text = files.movingai(&scen).map_err(err)?;
                    (files.movingai(&map).map_err(err)?, scen_text)
                } else {
                    let map_text = files.movingai(&map).map_err(err)?;
                    (map_text, files.movingai(&scen).map_err(err)?)
                };
                let rows = match &w.rows {
                    Some(rows) => rows.clone(),
                    None => {
                        let n = movingai::parse_scen(&scen_text)
                            .map_err(|e| err(format!("{}:{e}", scen.display())))?
                            .len();
                        (0..n).collect()
                    }
                };
                let spacing_from = format!("worlds[{i}].spacing");
                for row in rows {
                    let (s, optimal) = import(
                        (&map, &map_text),
                        (&scen, &scen_text),
                        row,
                        cell,
                        (spacing, &spacing_from),
                    )?;
                    worlds.push(WorldInput {
                        name: s.name.clone(),
                        text: s.to_toml(),
                        published_optimal_m: Some(optimal),
                    });
                }
            }
        }
    }
    let noise = Noise::from_tables(&spec.noise).map_err(error)?;
    Plan::new(automata, worlds, noise, settings).map_err(error)
}
