//! A trace column that NumPy reads in place: `Column` owns the run's `Vec` of values and shows
//! it through NumPy's array interface (read-only), so `numpy.asarray` makes a view and no value
//! is copied on the way to Python; the view keeps the column alive.
//!
//! A column's memory goes back to a small pool when the column is freed, and the next run's
//! columns are made from it ([`take`]): a notebook that runs a cell again, or a sweep, then
//! writes its trace into memory the process already has, instead of asking the system for fresh
//! pages (a page fault for every 4 KiB). The pool keeps at most [`POOL_BYTES`] of capacity; the
//! rest is freed as usual.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;

/// The most capacity (bytes) the pool keeps.
const POOL_BYTES: usize = 128 << 20;
/// Columns smaller than this (bytes) are not kept: their pages are cheap to get again.
const POOL_MIN_BYTES: usize = 64 << 10;

/// Freed columns' buffers, empty, with their capacity, and the sum of their capacities (bytes).
static POOL: Mutex<(Vec<Vec<f64>>, usize)> = Mutex::new((Vec::new(), 0));

/// `n` empty buffers with room for `rows` values each, from the pool while it has some (none
/// is taken for no rows: a run without its trace).
pub fn take(n: usize, rows: usize) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(n);
    if rows == 0 {
        out.resize_with(n, Vec::new);
        return out;
    }
    if let Ok(mut pool) = POOL.lock() {
        let (buffers, bytes) = &mut *pool;
        while out.len() < n {
            let Some(v) = buffers.pop() else { break };
            *bytes -= v.capacity() * size_of::<f64>();
            out.push(v);
        }
    }
    for v in &mut out {
        v.reserve(rows);
    }
    out.resize_with(n, || Vec::with_capacity(rows));
    out
}

/// Keeps `v`'s memory for a later [`take`], if the pool has room.
fn give(mut v: Vec<f64>) {
    let size = v.capacity() * size_of::<f64>();
    if size < POOL_MIN_BYTES {
        return;
    }
    if let Ok(mut pool) = POOL.lock() {
        let (buffers, bytes) = &mut *pool;
        if *bytes + size <= POOL_BYTES {
            v.clear();
            buffers.push(v);
            *bytes += size;
        }
    }
}

/// One column of a trace: `f64` values, or the `u32` behaviour codes.
#[pyclass(module = "hexa._hexa", frozen)]
pub struct Column {
    values: Values,
}

enum Values {
    F64(Vec<f64>),
    U32(Vec<u32>),
}

impl Drop for Column {
    fn drop(&mut self) {
        if let Values::F64(v) = &mut self.values {
            give(std::mem::take(v));
        }
    }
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
