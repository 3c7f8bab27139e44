//! A closed automaton's run drawn, as `hexa run --plot-series` and `--plot` draw it and
//! `Run.series()` and `Run.plot()` in Python: [`VariableTracks`] observes the run (its real
//! variables, a vector's components, and the names recorded besides), and
//! [`VariableTracks::svgs`] draws the series against time and the phase portrait of two of them.

use crate::exec::{Event, Handle, Observer, Probe, Record};
use crate::plot::stream::{MarkBuffer, PathBuffer, SeriesBuffer};
use crate::plot::{self, Panel, SeriesPlot, TrajectoryPlot};
use crate::{Compiled, Model, Type, Value};

/// The real values of a closed automaton's variables (a vector's components as `p.x`, `p.y`)
/// against time and the behaviour, and the phase portrait of two of them with where each
/// transition fired, for its plots: only what is drawn, in bounded buffers (`plot::stream`).
pub struct VariableTracks {
    handles: Vec<(Handle, usize)>,
    /// The names recorded besides (`--record`): drawn in the series plot after the variables,
    /// each column (a guard 0 or 1); never in the phase portrait.
    recorded: Vec<(Probe, usize)>,
    /// Each series' name.
    pub names: Vec<String>,
    /// The series against time (only with `series` drawn) and the transitions' times.
    pub series: SeriesBuffer,
    /// The two series of the phase portrait, and their path.
    pub phase: Option<[usize; 2]>,
    pub phase_path: PathBuffer,
    /// Each transition: the phase portrait's point at the row before it, from, to.
    pub transitions: MarkBuffer,
    /// Transitions before the first row (at t = 0): placed at the first row's point.
    early: Vec<(usize, usize)>,
    draw_series: bool,
    /// Whether each edge resets a variable (its transition is a jump of the state: the phase
    /// portrait breaks its line there).
    edge_resets: Vec<bool>,
    /// The values at the last row.
    last: Vec<f64>,
    rows: u64,
    /// How many of `names` are variables' (the phase portrait's choice); recorded ones follow.
    phase_names: usize,
}

impl VariableTracks {
    pub fn new(model: &Model, code: &Compiled, recorded: &[(String, Probe)]) -> VariableTracks {
        let mut handles = Vec::new();
        let mut names = Vec::new();
        for (i, v) in model.vars.iter().enumerate() {
            let h = Handle::var(model, code, hexa_core::sema::model::VarId(i as u32));
            match v.ty {
                Type::Real => {
                    handles.push((h, 0));
                    names.push(v.name.clone());
                }
                Type::Vec2 => {
                    for (k, c) in ["x", "y"].iter().enumerate() {
                        handles.push((h, k));
                        names.push(format!("{}.{c}", v.name));
                    }
                }
                Type::Bool => {}
            }
        }
        let phase_names = names.len();
        let mut probes = Vec::new();
        for (name, p) in recorded {
            let columns = p.columns(model, name);
            probes.push((*p, columns.len()));
            names.extend(columns);
        }
        VariableTracks {
            series: SeriesBuffer::new(0),
            last: vec![f64::NAN; names.len()],
            handles,
            recorded: probes,
            phase_names,
            names,
            phase: None,
            phase_path: PathBuffer::default(),
            transitions: MarkBuffer::default(),
            early: Vec::new(),
            draw_series: false,
            edge_resets: model.edges.iter().map(|e| !e.resets.is_empty()).collect(),
            rows: 0,
        }
    }

    /// Keeps what is drawn: the series against time, the phase portrait of `phase`.
    pub fn draw(&mut self, series: bool, phase: Option<[usize; 2]>) {
        self.draw_series = series;
        self.series = SeriesBuffer::new(if series { self.names.len() } else { 0 });
        self.phase = phase;
    }

    /// At the run's end, before drawing: the buffers reduced once more (`PathBuffer::finish`).
    pub fn finish(&mut self) {
        self.series.finish();
        self.phase_path.finish();
    }

    /// The series `X,Y` names.
    pub fn phase(&self, spec: &str) -> Result<[usize; 2], String> {
        let find = |name: &str| {
            self.names[..self.phase_names]
                .iter()
                .position(|n| n == name.trim())
                .ok_or_else(|| {
                    format!(
                        "`{}` is no real variable or vector component (the automaton has {})",
                        name.trim(),
                        if self.phase_names == 0 {
                            "none".to_string()
                        } else {
                            self.names[..self.phase_names]
                                .iter()
                                .map(|n| format!("`{n}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        }
                    )
                })
        };
        match spec.split(',').collect::<Vec<_>>().as_slice() {
            [x, y] => Ok([find(x)?, find(y)?]),
            _ => Err("give two names, `X,Y`".to_string()),
        }
    }

    /// The first two series, if there are two.
    pub fn default_phase(&self) -> Option<[usize; 2]> {
        (self.phase_names >= 2).then_some([0, 1])
    }

    /// The drawings, as SVG: the series against time (when `series`, and `draw` kept them) and
    /// the phase portrait (when `phase`, and `draw` was given its two names). The two share
    /// the behaviours' names and colours.
    pub fn svgs(
        &self,
        model: &Model,
        series: bool,
        phase: bool,
    ) -> (Option<String>, Option<String>) {
        let buffer = &self.series;
        let mut modes = buffer.behaviour.clone();
        let mut phase_modes = self.phase_path.path().behaviour.clone();
        let names = crate::exec::mode_names(model, &mut [&mut modes, &mut phase_modes]);
        let series_svg = (series && self.draw_series).then(|| {
            let panels: Vec<Panel<'_>> = (self.names.iter())
                .zip(&buffer.values)
                .map(|(label, values)| Panel { label, values })
                .collect();
            plot::series_svg(&SeriesPlot {
                title: &model.name,
                time: &buffer.time_s,
                panels: &panels,
                behaviour: &modes,
                behaviours: &names,
                transitions_s: &buffer.transitions_s,
            })
        });
        let phase_svg = match (phase, self.phase) {
            (true, Some([x, y])) => {
                let path = plot::BehaviourPath {
                    points_global: self.phase_path.path().points_global.clone(),
                    behaviour: phase_modes,
                };
                let name = |b: usize| &model.behaviours[b].name;
                let transitions = (self.transitions.marks())
                    .map(|&(p, from, to)| (p, format!("{} -> {}", name(from), name(to))))
                    .collect();
                Some(plot::trajectory_svg(&TrajectoryPlot {
                    title: format!(
                        "{}: {} against {}",
                        model.name, self.names[y], self.names[x]
                    ),
                    behaviours: names,
                    cog_path: path,
                    transitions,
                    start_global: None,
                    goal_global: None,
                    x_label: self.names[x].clone(),
                    y_label: self.names[y].clone(),
                    free_aspect: true,
                    ..TrajectoryPlot::default()
                }))
            }
            _ => None,
        };
        (series_svg, phase_svg)
    }
}

impl Observer<()> for VariableTracks {
    fn record(&mut self, r: &Record<'_, ()>) {
        if !self.draw_series && self.phase.is_none() {
            return;
        }
        for ((h, k), value) in self.handles.iter().zip(&mut self.last) {
            *value = match r.get(*h) {
                Value::Real(x) => x,
                Value::Vec2(p) => p[*k],
                Value::Bool(b) => f64::from(u8::from(b)),
            };
        }
        let mut at = self.handles.len();
        for &(p, w) in &self.recorded {
            let value = r.probe(p);
            for (k, slot) in self.last[at..at + w].iter_mut().enumerate() {
                *slot = match value {
                    Some(Value::Real(x)) => x,
                    Some(Value::Vec2(v)) => v[k],
                    Some(Value::Bool(b)) => f64::from(u8::from(b)),
                    None => f64::NAN,
                };
            }
            at += w;
        }
        let mode = r.mode();
        if self.draw_series {
            self.series.push(r.t_s, mode, self.last.iter().copied());
        }
        if let Some([x, y]) = self.phase {
            let p = [self.last[x], self.last[y]];
            self.phase_path.push(p, mode);
            if self.rows == 0 {
                for (from, to) in self.early.drain(..) {
                    self.transitions.push((p, from, to));
                }
            }
        }
        self.rows += 1;
    }

    fn event(&mut self, e: &Event) {
        if let Event::Transition(t) = e {
            if let Some([x, y]) = self.phase {
                let (from, to) = (t.from.index(), t.to.index());
                if self.rows > 0 {
                    self.transitions
                        .push(([self.last[x], self.last[y]], from, to));
                } else {
                    self.early.push((from, to));
                }
                if self.edge_resets[t.edge.index()] {
                    self.phase_path.push_break();
                }
            }
            if self.draw_series {
                self.series.transition(t.t_s);
            }
        }
    }
}
