//! `hexa run --events`: JSON lines, one per transition (its edge and guard text), detector
//! finding, and the end of the run (or its error), last.

use super::output::Output;
use super::report::{end_text, finding_text};
use hexa_core::sema::model::{BehaviourId, Model};
use hexa_exec::{End, Event, Summary};

/// The events being written.
pub struct Events<'a> {
    model: &'a Model,
    /// The automaton's text, for the guards' text.
    src: &'a str,
    output: Output,
}

fn finite(x: f64) -> serde_json::Value {
    if x.is_finite() {
        x.into()
    } else {
        serde_json::Value::Null
    }
}

impl<'a> Events<'a> {
    pub fn new(output: Output, model: &'a Model, src: &'a str) -> Events<'a> {
        Events { model, src, output }
    }

    fn write(&mut self, value: serde_json::Value) {
        let mut line = value.to_string();
        line.push('\n');
        self.output.push(line.as_bytes());
    }

    /// Writes an event into the buffer.
    pub fn event(&mut self, e: &Event) {
        let m = self.model;
        let bname = |b: BehaviourId| m.behaviours[b.index()].name.clone();
        let message = finding_text(m, e);
        let value = match e {
            Event::Transition(tr) => {
                let guard = &m.edges[tr.edge.index()].guard;
                let text = self.src.get(guard.span.range()).unwrap_or("");
                serde_json::json!({"t": tr.t_s, "event": "transition", "edge": m.edge_label(tr.edge),
                    "from": bname(tr.from), "to": bname(tr.to), "guard": text})
            }
            Event::Chattering(f) => {
                serde_json::json!({"t": f.first_t_s, "event": "chattering", "message": message,
                    "behaviours": f.behaviours.iter().map(|b| bname(*b)).collect::<Vec<_>>(),
                    "edges": f.edges.iter().map(|e| m.edge_label(*e)).collect::<Vec<_>>(),
                    "count": f.count, "rate_per_s": finite(f.rate_per_s)})
            }
            Event::Zeno(z) => {
                serde_json::json!({"t": z.last_t_s, "event": "zeno", "message": message,
                    "accumulation_t": z.accumulation_t_s, "ratio": z.ratio, "period": z.period,
                    "events": z.events})
            }
            Event::Stall(f) => {
                serde_json::json!({"t": f.to_t_s, "event": "stall", "message": message,
                    "behaviours": f.behaviours.iter().map(|b| bname(*b)).collect::<Vec<_>>(),
                    "edges": f.edges.iter().map(|e| m.edge_label(*e)).collect::<Vec<_>>(),
                    "from_t": f.from_t_s, "switches": f.switches})
            }
            Event::SlideStart {
                t_s,
                behaviours,
                edges,
                normal_components,
            } => {
                let [a, b] = *behaviours;
                serde_json::json!({"t": t_s, "event": "slide-start",
                    "mode": format!("{}|{}", bname(a), bname(b)),
                    "edges": edges.iter().map(|e| m.edge_label(*e)).collect::<Vec<_>>(),
                    "normal_components": [finite(normal_components[0]), finite(normal_components[1])]})
            }
            Event::SlideEnd(sl) => {
                serde_json::json!({"t": sl.t_end_s, "event": "slide-end",
                    "mode": super::report::mode_name(m, sl), "from_t": sl.t_start_s,
                    "duration_s": sl.duration_s(), "exit": super::report::exit_text(m, sl.exit)})
            }
            Event::OutOfRange { t_s, name, .. } => {
                serde_json::json!({"t": t_s, "event": "out-of-range", "name": name, "message": message})
            }
        };
        self.write(value);
    }

    /// Writes the run's end (or its error), the last event.
    pub fn end(&mut self, summary: &Summary) {
        let m = self.model;
        let value = match &summary.end {
            End::Error(e) => serde_json::json!({"t": e.t_s(), "event": "error", "code": e.code(),
                "message": e.message(m)}),
            other => {
                serde_json::json!({"t": summary.t_end_s, "event": "end", "reason": end_text(m, other)})
            }
        };
        self.write(value);
    }

    /// The output, to sync, commit or keep.
    pub fn output(&mut self) -> &mut Output {
        &mut self.output
    }

    pub fn into_output(self) -> Output {
        self.output
    }
}
