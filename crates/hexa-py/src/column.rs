//! A trace column that NumPy reads in place: `Column` owns the run's `Vec` of values and shows
//! it through NumPy's array interface (read-only), so `numpy.asarray` makes a view and no value
//! is copied on the way to Python; the view keeps the column alive.

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// One column of a trace: `f64` values, or the `u32` behaviour codes.
#[pyclass(module = "hexa._hexa", frozen)]
pub struct Column {
    values: Values,
}

enum Values {
    F64(Vec<f64>),
    U32(Vec<u32>),
}

impl Column {
    pub fn f64(values: Vec<f64>) -> Column {
        Column {
            values: Values::F64(values),
        }
    }

    pub fn u32(values: Vec<u32>) -> Column {
        Column {
            values: Values::U32(values),
        }
    }
}

#[pymethods]
impl Column {
    /// NumPy's array interface (version 3): the length, the type and where the values are.
    #[getter]
    fn __array_interface__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (len, kind, data) = match &self.values {
            Values::F64(v) => (v.len(), "f8", v.as_ptr() as usize),
            Values::U32(v) => (v.len(), "u4", v.as_ptr() as usize),
        };
        let order = if cfg!(target_endian = "little") {
            "<"
        } else {
            ">"
        };
        let d = PyDict::new(py);
        d.set_item("version", 3)?;
        d.set_item("shape", (len,))?;
        d.set_item("typestr", format!("{order}{kind}"))?;
        d.set_item("data", (data, true))?;
        Ok(d)
    }

    fn __len__(&self) -> usize {
        match &self.values {
            Values::F64(v) => v.len(),
            Values::U32(v) => v.len(),
        }
    }
}
