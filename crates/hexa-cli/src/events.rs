//! `hexa run --events`: JSON lines (`hexa::report::RunEvent`), one per transition, detector
//! finding and sliding interval's start and end, and the end of the run (or its error), last,
//! written through `output`.

use super::output::Output;
use hexa::report::RunEvent;
use hexa_core::sema::model::Model;
use hexa_exec::{Event, Summary};

/// The events being written.
pub struct Events<'a> {
    model: &'a Model,
    /// The automaton's text, for the guards' text.
    src: &'a str,
    output: Output,
}

impl<'a> Events<'a> {
    pub fn new(output: Output, model: &'a Model, src: &'a str) -> Events<'a> {
        Events { model, src, output }
    }

    fn write(&mut self, event: &RunEvent) {
        self.output.push(hexa_diag::json::line(event).as_bytes());
    }

    /// Writes an event into the buffer.
    pub fn event(&mut self, e: &Event) {
        self.write(&RunEvent::new(self.model, self.src, e));
    }

    /// Writes the run's end (or its error), the last event.
    pub fn end(&mut self, summary: &Summary) {
        self.write(&RunEvent::end(self.model, summary));
    }

    /// The output, to sync, commit or keep.
    pub fn output(&mut self) -> &mut Output {
        &mut self.output
    }

    pub fn into_output(self) -> Output {
        self.output
    }
}
