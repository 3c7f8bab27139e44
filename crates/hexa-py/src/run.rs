//! `Automaton.run`: the run `hexa run` makes — the same configuration (`config::Config::resolve`
//! with the caller's settings), the same plant, executor and observers — with the trace
//! gathered by column instead of written as text: `exec::trace::Capture` takes each row, as it
//! does for `--out`, into a block, and full blocks are turned into one `Vec<f64>` per column
//! (a `column::Column` each, which NumPy reads in place),
//! the behaviour a code per row with the names by code (a sliding pair is `a|b`, as in the
//! CSV), and the names of `record=` after the variables, as `--record` writes them. A closed
//! automaton's drawings are `hexa::closed`'s, a robot run's `sim::stats`'. While it runs the
//! GIL is released; every `SIGNAL_STEPS` steps the run takes it back for Python's signal
//! handlers, and a `KeyboardInterrupt` (or any error they raise) ends the run after that step
//! and is raised.

use crate::column::{self, Column};
use crate::errors::{self, config_error, fail, Kind};
use crate::Automaton;
use hexa::closed::VariableTracks;
use hexa::config::{Config, Request, Setting};
use hexa::exec::named::{Key, Named, Raw};
use hexa::exec::trace::{Capture, Columns, Mode, Rows};
use hexa::exec::{Event, Executor, NoPlant, Observer, Plant, Probe, Record, Sequence, Summary};
use hexa::model::BehaviourId;
use hexa::report::{Findings, Phases, RunEvent, RunReport, Timing};
use hexa::sim::stats::{ReplayTracks, StatsObserver, TrackParts, Tracks};
use hexa::{compile, CompileOptions, Model};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Steps between two looks at Python's signals (a look takes the GIL: well under a
/// microsecond when no other thread holds it, against a step's few microseconds).
const SIGNAL_STEPS: u64 = 1024;
/// Rows per block taken from the run before they go into the columns: few enough that a block
/// stays in cache while it is read by column.
const BLOCK_ROWS: usize = 64;
/// The most rows a trace's columns are made for before the run (2 MiB of address space a
/// column, which a system that commits memory strictly counts): past it they grow as they fill.
const RESERVE_ROWS: usize = 1 << 18;

/// A run: its summary, its trace by column, its events and its drawings.
#[pyclass(module = "hexa._hexa", frozen)]
pub struct Run {
    summary: String,
    names: Vec<String>,
    /// `t_s`, the behaviour codes, then the value columns, in `names`' order.
    columns: Vec<Py<Column>>,
    modes: Vec<String>,
    events: Vec<String>,
    paths_svg: Option<String>,
    series_svg: Option<String>,
    replay_html: Option<String>,
    /// The first recorded name with no finite value at a row, and the row's time, as a
    /// warning's text.
    undefined: Option<String>,
}

#[pymethods]
impl Run {
    /// The run's report as `hexa run --format json` prints it (a JSON text).
    #[getter]
    fn summary_json(&self) -> String {
        self.summary.clone()
    }

    /// The trace's column names: `t_s`, `behaviour`, the plant's columns, the variables, the
    /// recorded names.
    #[getter]
    fn column_names(&self) -> Vec<String> {
        let mut names = vec!["t_s".to_string(), "behaviour".to_string()];
        names.extend(self.names.iter().cloned());
        names
    }

    /// The behaviours' names by code (the `behaviour` column's categories).
    #[getter]
    fn behaviour_names(&self) -> Vec<String> {
        self.modes.clone()
    }

    /// The trace's columns in `column_names`' order, each for `numpy.asarray`: `t_s`
    /// (float64), the behaviour codes (uint32), the others (float64).
    fn buffers(&self, py: Python<'_>) -> Vec<Py<Column>> {
        self.columns.iter().map(|c| c.clone_ref(py)).collect()
    }

    /// The events as `hexa run --events` writes them (JSON lines): transitions, detector
    /// findings, sliding intervals, the end.
    #[getter]
    fn events_json(&self) -> Vec<String> {
        self.events.clone()
    }

    /// The paths (reference point and CoG, coloured by behaviour) as SVG, as `--plot` draws
    /// them; a closed automaton's phase portrait of its first two real variables (or vector
    /// components).
    #[getter]
    fn paths_svg(&self) -> Option<String> {
        self.paths_svg.clone()
    }

    /// The series against time as `--plot-series` draws them: a robot run's v, ω, the
    /// reference point's speed and the distance to the goal, a closed automaton's variables;
    /// then the recorded names.
    #[getter]
    fn series_svg(&self) -> Option<String> {
        self.series_svg.clone()
    }

    /// The replay page (`--html`): robot runs run with `replay=True`.
    #[getter]
    fn replay_html(&self) -> Option<String> {
        self.replay_html.clone()
    }

    /// Why a recorded column holds NaN (its first row with no finite value), if one does.
    #[getter]
    fn undefined(&self) -> Option<String> {
        self.undefined.clone()
    }
}

/// What a run gathers besides the plant's observers: the trace by column, the findings, the
/// behaviour sequence, the events; and the signal a look at Python found.
pub struct Gather<'a, P> {
    plant: &'a P,
    model: &'a Model,
    src: &'a str,
    capture: Capture,
    block: Rows,
    t_s: Vec<f64>,
    modes: Vec<Mode>,
    columns: Vec<Vec<f64>>,
    findings: Findings<'a>,
    sequence: Sequence,
    events: Option<Vec<String>>,
    /// The recorded names' columns.
    recorded: Vec<String>,
    /// Whether the rows are kept.
    trace: bool,
    steps: u64,
    signal: Option<PyErr>,
}

impl<'a, P> Gather<'a, P> {
    pub fn new<S>(
        plant: &'a P,
        (model, code, src): (&'a Model, &'a hexa::Compiled, &'a str),
        (dt_s, until_s): (f64, f64),
        (events, trace): (bool, bool),
        recorded: &[(String, Probe)],
    ) -> Gather<'a, P>
    where
        P: Columns<S>,
    {
        // The columns are made for the rows on the grid to the time limit (address space that
        // the rows not taken never touch), so that they are not copied as they grow; from the
        // memory of freed columns where there is some.
        let rows = if trace {
            ((until_s / dt_s).min(RESERVE_ROWS as f64) as usize).saturating_add(2)
        } else {
            0
        };
        let probes: Vec<Probe> = recorded.iter().map(|(_, p)| *p).collect();
        let capture =
            Capture::new(model, code, dt_s, 1, plant.names().len()).recording(model, &probes);
        let width = capture.block(1).width();
        Gather {
            plant,
            model,
            src,
            block: capture.block(BLOCK_ROWS),
            capture,
            t_s: column::take(1, rows).pop().unwrap_or_default(),
            modes: Vec::with_capacity(rows),
            columns: column::take(width, rows),
            findings: Findings::new(model),
            sequence: Sequence::new(code.initial, 0.0),
            events: events.then(Vec::new),
            recorded: hexa::probes::columns(model, recorded),
            trace,
            steps: 0,
            signal: None,
        }
    }

    /// Moves the block's rows into the columns.
    fn drain(&mut self) {
        let w = self.block.width();
        self.t_s.extend_from_slice(self.block.times());
        self.modes.extend_from_slice(self.block.modes());
        let values = self.block.values();
        for (j, column) in self.columns.iter_mut().enumerate() {
            column.extend(values.chunks_exact(w).map(|row| row[j]));
        }
        self.block.clear();
    }

    /// The run has ended: the last row, the end event.
    fn finish(&mut self, summary: &Summary) {
        self.capture.finish(&mut self.block);
        self.drain();
        if let Some(events) = &mut self.events {
            events.push(hexa::diag::json::line(&RunEvent::end(self.model, summary)));
        }
    }

    /// The behaviour codes by row and the names by code: a behaviour's code is its index, and
    /// each sliding pair gets the next code, `a|b`.
    fn codes(&self) -> (Vec<u32>, Vec<String>) {
        let mut names: Vec<String> = (self.model.behaviours.iter())
            .map(|b| b.name.clone())
            .collect();
        let mut pairs: Vec<((BehaviourId, BehaviourId), u32)> = Vec::new();
        let codes = (self.modes.iter())
            .map(|&(a, b)| match b {
                None => a.index() as u32,
                Some(b) => match pairs.iter().find(|(p, _)| *p == (a, b)) {
                    Some((_, c)) => *c,
                    None => {
                        let c = names.len() as u32;
                        names.push(format!("{}|{}", names[a.index()], names[b.index()]));
                        pairs.push(((a, b), c));
                        c
                    }
                },
            })
            .collect();
        (codes, names)
    }
}

impl<S, P: Columns<S>> Observer<S> for Gather<'_, P> {
    fn record(&mut self, r: &Record<'_, S>) {
        if !self.trace {
            return;
        }
        self.capture.row(r, self.plant, &mut self.block);
        if self.block.is_full() {
            self.drain();
        }
    }

    fn event(&mut self, e: &Event) {
        Observer::<S>::event(&mut self.findings, e);
        Observer::<S>::event(&mut self.sequence, e);
        if let Some(events) = &mut self.events {
            events.push(hexa::diag::json::line(&RunEvent::new(
                self.model, self.src, e,
            )));
        }
    }

    fn stop_requested(&mut self) -> bool {
        self.steps += 1;
        if !self.steps.is_multiple_of(SIGNAL_STEPS) {
            return false;
        }
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            self.signal = Some(e);
            return true;
        }
        false
    }
}

/// Runs `f` with the GIL released on another thread while this one looks at Python's signals
/// every 50 ms; a signal's error sets `cancel` (which `f` polls), and is raised once `f` ends.
pub fn with_signals<R: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    f: impl FnOnce() -> R + Send,
) -> PyResult<R> {
    let mut signal = None;
    let result = py.detach(|| {
        std::thread::scope(|s| {
            // The worker wakes this thread when it is done: else the result waits for the next
            // look at the signals, up to 50 ms of wall time on every call.
            let waiter = std::thread::current();
            let worker = s.spawn(move || {
                let r = f();
                waiter.unpark();
                r
            });
            while !worker.is_finished() {
                std::thread::park_timeout(Duration::from_millis(50));
                if signal.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        cancel.store(true, Ordering::Relaxed);
                        signal = Some(e);
                    }
                }
            }
            worker.join()
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    result.map_err(|_| {
        errors::plain(
            py,
            Kind::Internal,
            "internal error: the analysis panicked",
            "check",
            None,
        )
    })
}

/// The process's CPU time (user and system), as `hexa run` reports it.
pub fn cpu_time() -> Option<Duration> {
    #[cfg(unix)]
    {
        // SAFETY: getrusage writes the struct it is given; a zeroed rusage is a valid value.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } != 0 {
            return None;
        }
        let d = |t: libc::timeval| {
            Duration::from_secs(t.tv_sec as u64) + Duration::from_micros(t.tv_usec as u64)
        };
        Some(d(usage.ru_utime) + d(usage.ru_stime))
    }
    #[cfg(not(unix))]
    None
}

/// One executor option given by keyword (`max_jumps=64`, `on_chatter="slide"`), read as a
/// study file's key is.
fn option(py: Python<'_>, name: &str, value: &Bound<'_, PyAny>) -> PyResult<Setting<Named>> {
    let bad = |message: String| errors::plain(py, Kind::Config, &message, name, None);
    let key = Key::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Key::ALL.iter().map(|k| k.name()).collect();
        bad(format!(
            "`{name}` is no option of a run (they are dt, until, noise_seed, set, scenario, {})",
            names.join(", ")
        ))
    })?;
    let text: String;
    let raw = if value.is_instance_of::<pyo3::types::PyBool>() {
        Raw::Other("a boolean")
    } else if let Ok(i) = value.extract::<i64>() {
        Raw::Integer(i)
    } else if let Ok(x) = value.extract::<f64>() {
        Raw::Float(x)
    } else if let Ok(s) = value.extract::<String>() {
        text = s;
        Raw::String(&text)
    } else {
        Raw::Other("another kind of value")
    };
    let named = key.read(raw).map_err(|e| bad(format!("{name} {e}")))?;
    Ok(Setting::command_line(name, named))
}

/// The run's arguments besides the automaton.
pub struct RunArgs {
    pub scenario: Option<(String, String)>,
    pub set: Vec<String>,
    pub dt: Option<f64>,
    pub until: Option<f64>,
    pub noise_seed: Option<u64>,
    pub exec: Vec<Setting<Named>>,
    pub record: Vec<String>,
    pub events: bool,
    pub trace: bool,
    pub plots: bool,
    pub replay: bool,
}

/// Runs the automaton as `hexa run` does (`scenario`: a scenario's name and text; none: a robot
/// automaton runs in the embedded simulation I).
#[pyfunction]
#[pyo3(signature = (automaton, scenario = None, set = Vec::new(), dt = None, until = None,
    noise_seed = None, options = Vec::new(), events = true, trace = true, plots = true,
    replay = false, record = Vec::new()))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    automaton: &Automaton,
    scenario: Option<(String, String)>,
    set: Vec<String>,
    dt: Option<f64>,
    until: Option<f64>,
    noise_seed: Option<u64>,
    options: Vec<(String, Bound<'_, PyAny>)>,
    events: bool,
    trace: bool,
    plots: bool,
    replay: bool,
    record: Vec<String>,
) -> PyResult<Run> {
    let exec = (options.iter())
        .map(|(k, v)| option(py, k, v))
        .collect::<PyResult<Vec<_>>>()?;
    let args = RunArgs {
        scenario,
        set,
        dt,
        until,
        noise_seed,
        exec,
        record,
        events,
        trace,
        plots,
        replay,
    };
    run_with(py, automaton, &args)
}

fn run_with(py: Python<'_>, a: &Automaton, args: &RunArgs) -> PyResult<Run> {
    let started = Instant::now();
    let cpu = cpu_time();
    let set = crate::overrides(py, &args.set)?;
    let scenario = args
        .scenario
        .as_ref()
        .map(|(n, t)| (n.as_str(), t.as_str()));
    let request = Request {
        automaton: &a.src,
        scenario: scenario.map(|s| s.1),
        default_world: true,
        dt: args.dt.map(|dt| Setting::command_line("dt", dt)),
        until: args.until.map(|u| Setting::command_line("until", u)),
        exec: args.exec.clone(),
        set: &set,
        noise_seed: args.noise_seed,
        safety_param_given: false,
    };
    let config = py
        .detach(|| Config::resolve(&request))
        .map_err(|e| config_error(py, scenario, &e))?;
    let Some(model) = config
        .model()
        .filter(|_| config.outcome(false) == hexa::Outcome::Clean)
    else {
        let mut diagnostics: Vec<_> = (config.problems.iter())
            .map(|l| l.diagnostic.clone())
            .collect();
        diagnostics.extend(config.loaded.diagnostics.iter().cloned());
        return Err(fail(
            py,
            Kind::Config,
            &format!("`{}` has errors with these settings; it cannot run", a.name),
            &a.name,
            &a.src,
            &diagnostics,
        ));
    };
    let code = compile(model, CompileOptions::default());
    let recorded = hexa::probes::resolve(model, &code, &args.record).map_err(|e| {
        errors::plain(
            py,
            Kind::Config,
            &format!("record {}: {e}", e.name),
            "record",
            None,
        )
    })?;
    let options = config.options();
    let (dt_s, until_s) = (options.dt_s, options.until_s);
    let setup_error = |py: Python<'_>, e: hexa::exec::SetupError| {
        errors::plain(py, Kind::Run, &e.to_string(), &a.name, None)
    };
    let ctx = (model, &code, a.src.as_str());
    let (summary, gather, robot, ran) = match config.robot_scenario() {
        Some(s) => {
            let (mut plant, state) = hexa::sim::prepare(s, dt_s)
                .map_err(|e| errors::plain(py, Kind::Run, &e.to_string(), &a.name, None))?;
            plant.noise = config.noise.value;
            let ex = Executor::new(model, &code, &plant, state, options)
                .map_err(|e| setup_error(py, e))?;
            let run_started = Instant::now();
            let (summary, mut gather, stats, drawn) = py.detach(|| {
                let mut gather = Gather::new(
                    &plant,
                    ctx,
                    (dt_s, until_s),
                    (args.events, args.trace),
                    &recorded,
                );
                let mut stats = StatsObserver::new(&plant);
                let parts = TrackParts {
                    paths: args.plots,
                    series: args.plots,
                    snapshot_every_s: None,
                };
                let mut tracks = Tracks::new(&plant, parts).recording(model, &recorded);
                let mut replay = (args.replay)
                    .then(|| ReplayTracks::new(&plant, until_s).recording(model, &recorded));
                let summary = ex.run(&mut (&mut gather, (&mut stats, (&mut tracks, &mut replay))));
                tracks.finish();
                if let Some(replay) = &mut replay {
                    replay.finish();
                }
                let drawn = draw(model, s, &plant, &tracks, replay.as_ref(), args.plots);
                (summary, gather, stats.stats, drawn)
            });
            let ran = [run_started, Instant::now()];
            gather.finish(&summary);
            (
                summary,
                Gathered::of(gather),
                Ok((stats, s.goal_radius_m, drawn)),
                ran,
            )
        }
        None => {
            let ex = Executor::new(model, &code, &NoPlant, (), options)
                .map_err(|e| setup_error(py, e))?;
            let run_started = Instant::now();
            let (summary, mut gather, drawn) = py.detach(|| {
                let mut gather = Gather::new(
                    &NoPlant,
                    ctx,
                    (dt_s, until_s),
                    (args.events, args.trace),
                    &recorded,
                );
                let mut vars = VariableTracks::new(model, &code, &recorded);
                let phase = vars.default_phase().filter(|_| args.plots);
                vars.draw(args.plots, phase);
                let summary = ex.run(&mut (&mut gather, &mut vars));
                vars.finish();
                let (series, paths) = vars.svgs(model, args.plots, args.plots);
                let drawn = Drawn {
                    paths,
                    series,
                    replay: None,
                };
                (summary, gather, drawn)
            });
            let ran = [run_started, Instant::now()];
            gather.finish(&summary);
            (summary, Gathered::of(gather), Err(drawn), ran)
        }
    };
    if let Some(e) = gather.signal {
        return Err(e);
    }
    let now = Instant::now();
    let secs = |a: Instant, b: Instant| b.duration_since(a).as_secs_f64();
    let phases = Phases {
        setup_s: secs(started, ran[0]),
        run_s: secs(ran[0], ran[1]),
        files_s: secs(ran[1], now),
    };
    let cpu_s = (cpu_time().zip(cpu)).map(|(n, s)| n.saturating_sub(s).as_secs_f64());
    let timing = Timing::new(summary.steps, secs(started, now), cpu_s, phases);
    let mut report = RunReport::new(model, &summary, &gather.sequence, &gather.found);
    let drawings = match robot {
        Ok((stats, goal_radius, drawn)) => {
            report = report.with_robot(&stats, goal_radius);
            drawn
        }
        Err(drawn) => drawn,
    };
    let undefined = gather.undefined.map(|(k, t_s)| {
        format!(
            "record {}: it has no finite value at t = {} s (its columns hold NaN where it has none)",
            recorded[k].0,
            hexa::exec::fmt_real(t_s)
        )
    });
    let report = report.with_config(&config).with_timing(timing);
    Ok(Run {
        summary: hexa::diag::json::line(&report),
        names: gather.names,
        columns: columns(py, gather.t_s, gather.codes, gather.columns)?,
        modes: gather.modes,
        events: gather.events,
        paths_svg: drawings.paths,
        series_svg: drawings.series,
        replay_html: drawings.replay,
        undefined,
    })
}

/// The columns of `Run::buffers`, as Python objects.
fn columns(
    py: Python<'_>,
    t_s: Vec<f64>,
    codes: Vec<u32>,
    values: Vec<Vec<f64>>,
) -> PyResult<Vec<Py<Column>>> {
    let mut out = vec![
        Py::new(py, Column::f64(t_s))?,
        Py::new(py, Column::u32(codes))?,
    ];
    for v in values {
        out.push(Py::new(py, Column::f64(v))?);
    }
    Ok(out)
}

/// What a run's observer leaves, without its borrows.
struct Gathered {
    names: Vec<String>,
    t_s: Vec<f64>,
    codes: Vec<u32>,
    modes: Vec<String>,
    columns: Vec<Vec<f64>>,
    events: Vec<String>,
    sequence: Sequence,
    found: Vec<String>,
    signal: Option<PyErr>,
    undefined: Option<(usize, f64)>,
}

impl Gathered {
    fn of<S, P: Columns<S>>(g: Gather<'_, P>) -> Gathered {
        let (codes, modes) = g.codes();
        let mut names = column_names(g.model, g.plant.names());
        names.extend(g.recorded);
        Gathered {
            undefined: g.capture.undefined(),
            names,
            t_s: g.t_s,
            codes,
            modes,
            columns: g.columns,
            events: g.events.unwrap_or_default(),
            sequence: g.sequence,
            found: g.findings.found,
            signal: g.signal,
        }
    }
}

/// The trace's value columns: the plant's, then the variables' (a vec2 `p` is `p.x`, `p.y`).
fn column_names(model: &Model, mut names: Vec<String>) -> Vec<String> {
    for v in &model.vars {
        match v.ty {
            hexa::Type::Vec2 => {
                names.push(format!("{}.x", v.name));
                names.push(format!("{}.y", v.name));
            }
            _ => names.push(v.name.clone()),
        }
    }
    names
}

/// A robot run's drawings.
#[derive(Debug, Clone, Default)]
struct Drawn {
    paths: Option<String>,
    series: Option<String>,
    replay: Option<String>,
}

/// The paths and series of a robot run as `hexa run --plot` and `--plot-series` draw them, and
/// its replay page.
fn draw(
    model: &Model,
    s: &hexa::world::scenario::Scenario,
    plant: &hexa::sim::RobotPlant,
    tracks: &Tracks<'_>,
    replay: Option<&ReplayTracks<'_>>,
    plots: bool,
) -> Drawn {
    use hexa::plot;
    let safety = (s.plot.safety_param.as_deref())
        .and_then(|name| hexa::sim::stats::safety_circle(model, name));
    let title = format!("{} on {}", model.name, s.name);
    let mut drawn = Drawn::default();
    if plots {
        drawn.paths = Some(plot::trajectory_svg(&tracks.trajectory_plot(
            model,
            s,
            title.clone(),
            safety.clone(),
        )));
        drawn.series = Some(tracks.series_svg(model, &title));
    }
    if let Some(replay) = replay {
        let (radius, label) = safety.unwrap_or_default();
        drawn.replay = Some(plot::replay::replay_html(&replay.page(
            title,
            model,
            plant,
            s,
            (radius, label),
        )));
    }
    drawn
}

/// A run against a plant of the caller's, for `plant::run_python_plant`.
pub fn run_plant<P: Plant + Columns<P::State>>(
    py: Python<'_>,
    a: &Automaton,
    model: &Model,
    plant: &P,
    state: P::State,
    (dt_s, until_s): (f64, f64),
) -> PyResult<Run> {
    let code = compile(model, CompileOptions::default());
    let options = hexa::exec::Options {
        dt_s,
        until_s,
        ..hexa::exec::Options::default()
    };
    let ex = Executor::new(model, &code, plant, state, options)
        .map_err(|e| errors::plain(py, Kind::Run, &e.to_string(), &a.name, None))?;
    let ctx = (model, &code, a.src.as_str());
    let mut gather = Gather::new(plant, ctx, (dt_s, until_s), (true, true), &[]);
    // The plant calls Python at every step: the GIL stays held, and it looks at signals itself.
    let summary = ex.run(&mut gather);
    gather.finish(&summary);
    let g = Gathered::of(gather);
    if let Some(e) = g.signal {
        return Err(e);
    }
    let report = RunReport::new(model, &summary, &g.sequence, &g.found);
    Ok(Run {
        summary: hexa::diag::json::line(&report),
        names: g.names,
        columns: columns(py, g.t_s, g.codes, g.columns)?,
        modes: g.modes,
        events: g.events,
        paths_svg: None,
        series_svg: None,
        replay_html: None,
        undefined: None,
    })
}
