//! A plant written in Python: an object with `ports` (declarations: name, type, direction,
//! motion, unit, meaning), `initial()`, `sense(state) -> dict` and `advance(state, dt,
//! outputs) -> state`, run as an `exec::Plant`. The executor's plant state is `Copy` (it keeps
//! a step's start and flows again from it to locate an event), so the state it holds is an
//! index into the wrapper's store of the Python states; the store keeps each state `advance`
//! made, since the executor may go back to any of the step's.

use crate::errors::{self, fail, Kind};
use crate::run::{run_plant, Run};
use crate::Automaton;
use hexa::exec::trace::Columns;
use hexa::exec::{Inputs, Outputs, PlantError};
use hexa::exec::{Plant, Record};
use hexa::{Direction, Motion, PortDecl, PortTable, Type, Value};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::cell::RefCell;
use std::sync::Arc;

/// What a Python plant's method raised, carried through the executor as the plant's error.
#[derive(Debug)]
struct Raised(String);

impl std::fmt::Display for Raised {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Raised {}

struct PyPlant<'py> {
    py: Python<'py>,
    object: Bound<'py, PyAny>,
    ports: Arc<PortTable>,
    states: RefCell<Vec<Bound<'py, PyAny>>>,
    /// The first Python error a method raised, to raise again after the run.
    error: RefCell<Option<PyErr>>,
}

impl<'py> PyPlant<'py> {
    fn raised(&self, e: PyErr) -> PlantError {
        let text = e.to_string();
        self.error.borrow_mut().get_or_insert(e);
        PlantError::plant(Raised(text))
    }

    fn state(&self, i: usize) -> Bound<'py, PyAny> {
        self.states.borrow()[i].clone()
    }
}

fn value_of(ty: Type, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    Ok(match ty {
        Type::Real => Value::Real(v.extract::<f64>()?),
        Type::Bool => Value::Bool(v.extract::<bool>()?),
        Type::Vec2 => {
            let [x, y]: [f64; 2] = v.extract()?;
            Value::Vec2([x, y])
        }
    })
}

impl<'py> Plant for PyPlant<'py> {
    fn ports(&self) -> &PortTable {
        &self.ports
    }
    type State = usize;

    fn sense(&self, state: &mut usize, inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        let sensed = (self.object.call_method1("sense", (self.state(*state),)))
            .and_then(|d| d.cast_into::<PyDict>().map_err(PyErr::from))
            .map_err(|e| self.raised(e))?;
        for (id, decl) in self.ports.iter() {
            if decl.direction != Direction::In {
                continue;
            }
            let Some(v) = sensed.get_item(&decl.name).map_err(|e| self.raised(e))? else {
                continue;
            };
            let value = value_of(decl.ty, &v).map_err(|e| self.raised(e))?;
            inputs.set(id, value)?;
        }
        Ok(())
    }

    fn advance(
        &self,
        state: &usize,
        dt_s: f64,
        outputs: &Outputs<'_>,
    ) -> Result<usize, PlantError> {
        let sent = PyDict::new(self.py);
        for (id, decl) in self.ports.iter() {
            if decl.direction != Direction::Out {
                continue;
            }
            let set = match outputs.get(id) {
                Some(Value::Real(x)) => sent.set_item(&decl.name, x),
                Some(Value::Bool(b)) => sent.set_item(&decl.name, b),
                Some(Value::Vec2([x, y])) => sent.set_item(&decl.name, (x, y)),
                None => Ok(()),
            };
            set.map_err(|e| self.raised(e))?;
        }
        let next = (self.object)
            .call_method1("advance", (self.state(*state), dt_s, sent))
            .map_err(|e| self.raised(e))?;
        let mut states = self.states.borrow_mut();
        states.push(next);
        Ok(states.len() - 1)
    }

    fn name(&self) -> &str {
        self.ports.plant()
    }
}

/// The trace of a Python plant has no columns of its own: its state is Python's.
impl Columns<usize> for PyPlant<'_> {
    fn names(&self) -> Vec<String> {
        Vec::new()
    }
    fn values(&self, _: &Record<'_, usize>, _: &mut Vec<f64>) {}
}

/// A port declaration as Python gives it: a dict with `name`, `type` (`real`, `vec2`, `bool`),
/// `direction` (`in`, `out`), and optionally `motion` (`held`, `integral:OUTPUT`), `unit`,
/// `meaning`, `domain` and `sample` (`[lo, hi]`).
fn decl(d: &Bound<'_, PyAny>) -> PyResult<PortDecl> {
    let text = |key: &str| -> PyResult<Option<String>> {
        match d.get_item(key) {
            Ok(v) if !v.is_none() => Ok(Some(v.extract()?)),
            _ => Ok(None),
        }
    };
    let bad = |m: String| pyo3::exceptions::PyValueError::new_err(m);
    let name = text("name")?.ok_or_else(|| bad("a port without `name`".into()))?;
    let ty = match text("type")?.as_deref() {
        Some("real") => Type::Real,
        Some("vec2") => Type::Vec2,
        Some("bool") => Type::Bool,
        other => {
            return Err(bad(format!(
                "port `{name}`: `type` must be real, vec2 or bool, not {other:?}"
            )))
        }
    };
    let mut p = match text("direction")?.as_deref() {
        Some("in") => PortDecl::input(&name, ty),
        Some("out") => PortDecl::output(&name, ty),
        other => {
            return Err(bad(format!(
                "port `{name}`: `direction` must be in or out, not {other:?}"
            )))
        }
    };
    p.unit = text("unit")?.unwrap_or_default();
    p.meaning = text("meaning")?.unwrap_or_default();
    let range = |key: &str| -> PyResult<Option<[f64; 2]>> {
        match d.get_item(key) {
            Ok(v) if !v.is_none() => Ok(Some(v.extract()?)),
            _ => Ok(None),
        }
    };
    p.domain = range("domain")?;
    p.sample = range("sample")?;
    p.motion = match text("motion")?.as_deref() {
        None => Motion::Undeclared,
        Some("held") => Motion::Held,
        Some(m) => match m.strip_prefix("integral:") {
            Some(out) => Motion::Integral(out.to_string()),
            None => {
                return Err(bad(format!(
                    "port `{name}`: `motion` must be held or integral:OUTPUT, not {m:?}"
                )))
            }
        },
    };
    Ok(p)
}

/// Loads `text` against the ports of the Python plant `plant` (its `ports` and `name`), and runs
/// it from `plant.initial()` for `until` s in steps of `dt`.
#[pyfunction]
#[pyo3(signature = (text, name, plant, dt, until))]
pub fn run_python_plant(
    py: Python<'_>,
    text: String,
    name: String,
    plant: Bound<'_, PyAny>,
    dt: f64,
    until: f64,
) -> PyResult<Run> {
    let plant_name: String = match plant.getattr("name") {
        Ok(n) => n.extract()?,
        Err(_) => "the Python plant".to_string(),
    };
    let decls = (plant.getattr("ports")?.try_iter()?)
        .map(|d| decl(&d?))
        .collect::<PyResult<Vec<_>>>()?;
    let ports = PortTable::new(plant_name, decls).map_err(|e| {
        errors::plain(
            py,
            Kind::Run,
            &format!("the plant's ports: {e}"),
            &name,
            None,
        )
    })?;
    let ports = Arc::new(ports);
    let loaded = hexa::load_with(&text, &[], &ports);
    if loaded.model.is_none() || loaded.has_errors() {
        return Err(fail(
            py,
            Kind::Model,
            &format!("`{name}` has errors"),
            &name,
            &text,
            &loaded.diagnostics,
        ));
    }
    let a = Automaton {
        name,
        src: text,
        loaded,
    };
    let initial = plant.call_method0("initial")?;
    let wrapper = PyPlant {
        py,
        object: plant,
        ports,
        states: RefCell::new(vec![initial]),
        error: RefCell::new(None),
    };
    let model = a.model();
    let run = run_plant(py, &a, model, &wrapper, 0, (dt, until));
    if let Some(e) = wrapper.error.borrow_mut().take() {
        // The plant raised: that error, not the run's account of it.
        return Err(e);
    }
    run
}
