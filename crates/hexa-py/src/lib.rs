//! `hexa._hexa`, the extension module of the Python package `hexa` (its pure-Python parts are
//! in `python/hexa/`): an automaton loaded from text, its check, its run with the trace as
//! column buffers, worlds and studies, all through the facade `hexa`. Records go to Python as
//! the JSON lines `hexa` writes (`diag::json::line`), so a summary, a finding or a study's row
//! is the CLI's own value; the trace's columns go as `column::Column`s, which NumPy reads in
//! place, without a copy or a Python object per value. The GIL is released while Rust works.

mod column;
mod errors;
mod plant;
mod run;
mod study;

use errors::{config_error, fail, Kind};
use hexa::config::{Config, Request, Setting, Sources};
use hexa::diag::{Renderer, Severity};
use hexa::{CheckOptions, Loaded, Override};
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::sync::atomic::AtomicBool;

/// A loaded automaton: its text, the name its messages use, and the front end's result (no
/// errors: [`loads`] raises on them).
#[pyclass(module = "hexa._hexa", frozen)]
pub struct Automaton {
    pub(crate) name: String,
    pub(crate) src: String,
    pub(crate) loaded: Loaded,
}

/// Parses `text` into a robot automaton (the hexapod's ports), `name` naming it in messages;
/// raises `hexa.Error` (`ParseError` for syntax, `ModelError` for names, types and ports) with
/// the rendered diagnostics.
#[pyfunction]
#[pyo3(signature = (text, name = "<string>".to_string()))]
fn loads(py: Python<'_>, text: String, name: String) -> PyResult<Automaton> {
    let loaded = py.detach(|| hexa::load(&text, &[]));
    if loaded.model.is_none() || loaded.has_errors() {
        let syntax = (loaded.diagnostics.iter()).any(|d| d.code == hexa::diag::Code::Syntax);
        let kind = if syntax { Kind::Parse } else { Kind::Model };
        return Err(fail(
            py,
            kind,
            &format!("`{name}` has errors"),
            &name,
            &text,
            &loaded.diagnostics,
        ));
    }
    Ok(Automaton {
        name,
        src: text,
        loaded,
    })
}

/// The text of the file at `path` of the input kind `kind` (`ha`, `scenario` or `study`), read
/// as the CLI reads it (`hexa::input`: within the kind's limit, UTF-8). A file that cannot be
/// opened raises Python's `OSError` (`FileNotFoundError`, …); one that is a directory, too long
/// or not UTF-8 raises `hexa.ReadError` naming the file (and the limit).
#[pyfunction]
fn read_input(py: Python<'_>, path: std::path::PathBuf, kind: &str) -> PyResult<String> {
    use hexa::input;
    let kind = match kind {
        "ha" => input::HA,
        "scenario" => input::SCENARIO,
        "study" => input::STUDY,
        _ => {
            let message = format!("`{kind}` is no kind of input (ha, scenario, study)");
            return Err(errors::plain(py, Kind::Internal, &message, "kind", None));
        }
    };
    // Python's own error for a file that cannot be opened, as `open` raises it.
    if let Err(e) = std::fs::metadata(&path) {
        return Err(e.into());
    }
    let shown = path.display().to_string();
    py.detach(|| input::read_text(&path, &kind))
        .map_err(|e| errors::plain(py, Kind::Read, &e, &shown, None))
}

/// The overrides `NAME=VALUE` as `--set` reads them, each error naming its text.
pub(crate) fn overrides(py: Python<'_>, set: &[String]) -> PyResult<Vec<Override>> {
    set.iter()
        .map(|s| {
            s.parse::<Override>()
                .map_err(|e| errors::plain(py, Kind::Config, &format!("set {s}: {e}"), "set", None))
        })
        .collect()
}

#[pymethods]
impl Automaton {
    /// The automaton's name (its `automaton NAME` line).
    #[getter]
    fn name(&self) -> String {
        self.model().name.clone()
    }

    /// The name of the file (or text) it was loaded from.
    #[getter]
    fn file(&self) -> String {
        self.name.clone()
    }

    /// The source text.
    #[getter]
    fn text(&self) -> String {
        self.src.clone()
    }

    /// The behaviours' names, in file order.
    #[getter]
    fn behaviours(&self) -> Vec<String> {
        let m = self.model();
        m.behaviours.iter().map(|b| b.name.clone()).collect()
    }

    /// The parameters and their values, as the file gives them.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.model();
        let map: serde_json::Map<String, serde_json::Value> = (m.params.iter())
            .map(|p| {
                let v = match p.value {
                    hexa::Value::Real(x) => serde_json::json!(x),
                    hexa::Value::Vec2(v) => serde_json::json!(v),
                    hexa::Value::Bool(b) => serde_json::json!(b),
                };
                (p.name.clone(), v)
            })
            .collect();
        json(py, &serde_json::Value::Object(map).to_string())
    }

    /// The front end's warnings, as JSON records (dicts).
    #[getter]
    fn warnings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let r = Renderer::new(&self.name, &self.src, false);
        let lines: Vec<String> = (self.loaded.diagnostics.iter())
            .filter(|d| d.severity != Severity::Error)
            .map(|d| hexa::diag::json::line(&r.finding(d)))
            .collect();
        json_lines(py, &lines)
    }

    /// Checks the automaton (`hexa check`): returns `(findings, searches)`, each a list of
    /// JSON records (dicts) as `hexa check --format json` writes them, the searches those left
    /// open (undecided, or resting on the sampled ranges).
    #[pyo3(signature = (budget = None, time_budget = None, dt = None, set = Vec::new()))]
    fn check<'py>(
        &self,
        py: Python<'py>,
        budget: Option<usize>,
        time_budget: Option<f64>,
        dt: Option<f64>,
        set: Vec<String>,
    ) -> PyResult<(Bound<'py, PyList>, Bound<'py, PyList>)> {
        let set = overrides(py, &set)?;
        if let Some(t) = time_budget {
            if !(t.is_finite() && t > 0.0 && t <= 3600.0) {
                return Err(errors::plain(
                    py,
                    Kind::Config,
                    &format!("time_budget must be more than 0 s and at most 3600 s, not {t}"),
                    "time_budget",
                    None,
                ));
            }
        }
        let request = Request {
            automaton: &self.src,
            dt: dt.map(|dt| Setting::command_line("dt", dt)),
            set: &set,
            ..Request::default()
        };
        let mut config = Config::resolve(&request).map_err(|e| config_error(py, None, &e))?;
        let defaults = CheckOptions::default();
        let options = CheckOptions {
            budget: budget.unwrap_or(defaults.budget),
            time_budget: time_budget.map(std::time::Duration::from_secs_f64),
            started: Some(std::time::Instant::now()),
            dt_s: config.dt.value,
            ..defaults
        };
        // Ctrl-C: a thread of this call polls Python's signals while the analysis runs and sets
        // the analysis' cancel flag.
        let cancel = AtomicBool::new(false);
        let report = run::with_signals(py, &cancel, || {
            hexa::analyse_loaded_unless(&mut config.loaded, &options, Some(&cancel))
                .map(|report| (report, config))
        })?;
        let Some((report, config)) = report else {
            // The front end found errors with these overrides.
            return Err(fail(
                py,
                Kind::Model,
                &format!("`{}` has errors", self.name),
                &self.name,
                &self.src,
                &hexa::load(&self.src, &set).diagnostics,
            ));
        };
        if let Some((claim, why)) = report.recheck.failures.first() {
            let (line, column) = hexa::diag::line_col(&self.src, claim.span.start as usize);
            return Err(errors::plain(
                py,
                Kind::Internal,
                &format!(
                    "internal error: {}:{line}:{column}: the independent re-check of a `{}` proof failed: {why}; this is a bug in hexa, not a finding about the file: please report it with the file",
                    self.name,
                    claim.kind.as_str()
                ),
                &self.name,
                Some((line, column)),
            ));
        }
        let sources = Sources {
            automaton: (&self.name, &self.src),
            scenario: None,
            verbose: false,
        };
        let findings: Vec<String> = sources
            .records(&config, &config.loaded.diagnostics, |_| true)
            .iter()
            .map(hexa::diag::json::line)
            .collect();
        let r = Renderer::new(&self.name, &self.src, false);
        let searches: Vec<String> = (report.searches.iter())
            .filter(|s| !s.standing.is_decided())
            .map(|s| hexa::diag::json::line(&r.search(s)))
            .collect();
        Ok((json_lines(py, &findings)?, json_lines(py, &searches)?))
    }

    fn __repr__(&self) -> String {
        let m = self.model();
        format!(
            "<hexa.Automaton {} from {:?}: {} behaviours>",
            m.name,
            self.name,
            m.behaviours.len()
        )
    }
}

impl Automaton {
    pub(crate) fn model(&self) -> &hexa::Model {
        self.loaded.model.as_ref().expect("loads keeps only models")
    }
}

/// A JSON text as Python values (`json.loads`).
pub(crate) fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// JSON lines as a list of Python values.
pub(crate) fn json_lines<'py>(py: Python<'py>, lines: &[String]) -> PyResult<Bound<'py, PyList>> {
    let loads = py.import("json")?.getattr("loads")?;
    let items = lines
        .iter()
        .map(|l| loads.call1((l.as_str(),)))
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}

#[pymodule]
fn _hexa(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Automaton>()?;
    m.add_class::<run::Run>()?;
    m.add_class::<column::Column>()?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    m.add_function(wrap_pyfunction!(read_input, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(study::generate, m)?)?;
    m.add_function(wrap_pyfunction!(study::import_movingai, m)?)?;
    m.add_function(wrap_pyfunction!(study::study, m)?)?;
    m.add_function(wrap_pyfunction!(study::summary, m)?)?;
    m.add_function(wrap_pyfunction!(study::plan_runs, m)?)?;
    m.add_function(wrap_pyfunction!(study::comparison_svg, m)?)?;
    m.add_function(wrap_pyfunction!(plant::run_python_plant, m)?)?;
    errors::add(m)
}
