//! `hexa run --out`: the trace as CSV (`crate::exec::trace`, which formats the rows), one row per
//! step (and the start, and a last partial step), or one grid row in `--out-every`, into the
//! output's buffer, a whole row at a time; the run says when the buffer goes to the file
//! (`Output::sync`).

use super::output::Output;
use crate::exec::trace::{Columns, Csv};
use crate::exec::Record;
use crate::ir::Compiled;
use crate::sema::model::Model;

/// The trace being written.
pub struct Trace<'a> {
    csv: Csv<'a>,
    output: Output,
}

impl<'a> Trace<'a> {
    /// A trace into `output` of a run with step `dt_s`, one grid row in `every`, with the
    /// plant's columns `plant_names`.
    pub fn new(
        output: Output,
        model: &'a Model,
        code: &'a Compiled,
        (dt_s, every): (f64, u64),
        plant_names: Vec<String>,
    ) -> Trace<'a> {
        Trace {
            csv: Csv::new(model, code, dt_s, every, plant_names),
            output,
        }
    }

    /// Writes one row into the buffer (the header first).
    pub fn row<S>(&mut self, r: &Record<'_, S>, plant: &impl Columns<S>) {
        self.csv.row(r, plant, self.output.text());
    }

    /// The output, to sync, commit or keep.
    pub fn output(&mut self) -> &mut Output {
        &mut self.output
    }

    /// The output, its last row written.
    pub fn into_output(mut self) -> Output {
        self.csv.finish(self.output.text());
        self.output
    }
}
