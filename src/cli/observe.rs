//! The command line's observer of a run: it feeds the trace (`trace`), the events (`events`),
//! the detectors' findings (`report::Findings`) and the behaviour sequence as the run goes,
//! sends the buffers to the files at row boundaries (the events first, so that they are never
//! behind the trace), moves the progress bar, answers a signal's request to stop, draws the
//! plots at the end and puts the files in place.

use super::events::Events;
use super::output::Output;
use super::report::Findings;
use super::run::{interrupted, RunArgs};
use super::trace::{self, Trace};
use crate::exec::{Event, Observer, Record, Sequence, Summary};
use crate::ir::Compiled;
use crate::plot::{self, SeriesPlot, TrajectoryPlot};
use crate::sema::model::{Model, Value};
use crate::sim::stats::Tracks;
use crate::sim::{PlantState, RobotPlant};
use crate::world::scenario::Scenario;
use anyhow::bail;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The buffered text that makes the files be written at the next row boundary, bytes.
const SYNC_BYTES: usize = 64 * 1024;
/// The longest the files lag the run, checked every 64 rows.
const SYNC_INTERVAL: Duration = Duration::from_secs(1);

/// The command line's observer of a run: the files as they are written, the detectors'
/// findings, the progress bar, and whether a signal asked the run to stop.
pub struct RunObserver<'a> {
    trace: Option<Trace<'a>>,
    events: Option<Events<'a>>,
    /// The plots (robot runs only), created with the other files and drawn at the end.
    pub plot: Option<Output>,
    pub series: Option<Output>,
    /// The first error writing a file: the run goes on, and its files are kept as `FILE.partial`.
    io_error: Option<String>,
    pub findings: Findings<'a>,
    /// The behaviours in the order the run entered them.
    pub sequence: Sequence,
    progress: Option<indicatif::ProgressBar>,
    progress_allowed: bool,
    pub started: Instant,
    /// When the buffers last went to the files.
    synced: Instant,
    until_s: f64,
    records: u64,
}

impl<'a> RunObserver<'a> {
    /// Creates the output files (as `FILE.PID.partial`, see `cli::output`), all or none; the
    /// plots only for a robot run.
    pub fn create(
        args: &RunArgs,
        model: &'a Model,
        code: &'a Compiled,
        src: &'a str,
        until_s: f64,
        robot: bool,
    ) -> anyhow::Result<Self> {
        let drawn = |p: &Option<PathBuf>| p.clone().filter(|_| robot);
        let paths = [
            args.out.clone(),
            args.events.clone(),
            drawn(&args.plot),
            drawn(&args.plot_series),
        ];
        let mut files: Vec<Option<Output>> = Vec::new();
        for p in &paths {
            match p.as_deref().map(Output::create).transpose() {
                Ok(f) => files.push(f),
                Err(e) => {
                    // All or none: a file that cannot be created leaves no other behind.
                    files.into_iter().flatten().for_each(Output::discard);
                    return Err(e);
                }
            }
        }
        let mut files = files.into_iter();
        let mut next = || files.next().flatten();
        let columns = if robot {
            trace::robot_columns()
        } else {
            Vec::new()
        };
        Ok(RunObserver {
            trace: next().map(|f| Trace::new(f, model, code, columns)),
            events: next().map(|f| Events::new(f, model, src)),
            plot: next(),
            series: next(),
            io_error: None,
            findings: Findings::new(model),
            sequence: Sequence::new(code.initial, 0.0),
            progress: None,
            progress_allowed: !args.quiet && std::io::stderr().is_terminal(),
            started: Instant::now(),
            synced: Instant::now(),
            until_s,
            records: 0,
        })
    }

    fn failed(&mut self, e: impl std::fmt::Display) {
        self.io_error.get_or_insert(e.to_string());
    }

    /// Writes the buffered events, then the buffered rows, to their files.
    fn sync(&mut self) {
        self.synced = Instant::now();
        let events = self.events.as_mut().map(|e| e.output().sync());
        let trace = self.trace.as_mut().map(|t| t.output().sync());
        for result in [events, trace].into_iter().flatten() {
            if let Err(e) = result {
                self.failed(e);
            }
        }
    }

    /// At the start of a record (the buffers end in a whole row and event): the buffers go to
    /// the files when they have grown or a second has passed, the events first, so that the
    /// events on disk are never behind the trace; and the progress bar moves.
    fn tick(&mut self, t_s: f64) {
        let pending = self.trace.as_mut().map_or(0, |t| t.output().pending())
            + self.events.as_mut().map_or(0, |e| e.output().pending());
        if pending >= SYNC_BYTES
            || (self.records % 64 == 0 && self.synced.elapsed() >= SYNC_INTERVAL)
        {
            self.sync();
        }
        self.records += 1;
        if self.records % 64 != 0 {
            return;
        }
        if self.progress.is_none()
            && self.progress_allowed
            && self.started.elapsed().as_secs_f64() > 1.0
        {
            let bar = indicatif::ProgressBar::new((self.until_s * 1000.0) as u64)
                .with_elapsed(self.started.elapsed());
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {msg} simulated, {elapsed} wall")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            self.progress = Some(bar);
        }
        if let Some(bar) = &self.progress {
            bar.set_position((t_s * 1000.0) as u64);
            bar.set_message(format!("{t_s:.1} s"));
        }
    }

    /// A row of the trace, with the plant's columns that `plant` pushes.
    fn row<S>(&mut self, r: &Record<'_, S>, plant: impl FnOnce(&mut Vec<String>)) {
        self.tick(r.t_s);
        if self.io_error.is_some() {
            return;
        }
        if let Some(Err(e)) = self.trace.as_mut().map(|t| t.row(r, plant)) {
            self.failed(e);
        }
    }

    fn on_event(&mut self, e: &Event) {
        Observer::<()>::event(&mut self.findings, e);
        Observer::<()>::event(&mut self.sequence, e);
        if let Some(events) = &mut self.events {
            events.event(e);
            if events.output().pending() >= SYNC_BYTES {
                if let Err(err) = events.output().sync() {
                    self.failed(err);
                }
            }
        }
    }

    /// Draws the plots asked for, from the run's tracks.
    pub fn draw(&mut self, model: &Model, s: &Scenario, tracks: &Tracks<'_>) {
        let title = format!("{} on {}", model.name, s.name);
        let name = |b: crate::sema::model::BehaviourId| &model.behaviours[b.index()].name;
        if let Some(f) = &mut self.plot {
            let svg = plot::trajectory_svg(&TrajectoryPlot {
                title: title.clone(),
                behaviours: crate::exec::mode_names(model),
                cog_path: tracks.cog.clone(),
                reference_path: tracks.reference.clone(),
                obstacles_global: s.obstacle_points(),
                safety_radius: param(model, "d_o").unwrap_or(0.0),
                start_global: [s.robot.start.x, s.robot.start.y],
                goal_global: s.goal_global,
                transitions: tracks
                    .transitions
                    .iter()
                    .map(|t| {
                        (
                            t.reference_global,
                            format!("{} -> {}", name(t.from), name(t.to)),
                        )
                    })
                    .collect(),
            });
            f.push(svg.as_bytes());
        }
        if let Some(f) = &mut self.series {
            let svg = plot::series_svg(&SeriesPlot {
                title: &title,
                time: &tracks.time_s,
                speed: &tracks.v_mps,
                angular_velocity: &tracks.omega_radps,
                goal_distance: &tracks.goal_distance_m,
            });
            f.push(svg.as_bytes());
        }
    }

    /// Writes the end event and puts every file in place, or, for an interrupted run, keeps
    /// them as `FILE.partial`. Returns the paths the files now have; an error when a file could
    /// not be written whole (the files are then kept as `FILE.partial`).
    pub fn finish(&mut self, summary: &Summary, interrupted: bool) -> anyhow::Result<Vec<PathBuf>> {
        if let Some(bar) = self.progress.take() {
            bar.finish_and_clear();
        }
        if let Some(events) = &mut self.events {
            events.end(summary);
        }
        self.sync();
        let files: Vec<Output> = [
            self.events.take().map(Events::into_output),
            self.trace.take().map(Trace::into_output),
            self.plot.take(),
            self.series.take(),
        ]
        .into_iter()
        .flatten()
        .collect();
        // A file that could not be written whole is kept as `FILE.partial`, with the others.
        let keep = interrupted || self.io_error.is_some();
        let placed: Vec<anyhow::Result<PathBuf>> = files
            .into_iter()
            .map(|f| if keep { f.keep_partial() } else { f.commit() })
            .collect();
        let mut problems: Vec<String> = self.io_error.take().into_iter().collect();
        let mut kept = Vec::new();
        for p in placed {
            match p {
                Ok(path) => kept.push(path),
                Err(e) => problems.push(format!("{e:#}")),
            }
        }
        if problems.is_empty() {
            return Ok(kept);
        }
        let names: Vec<String> = kept.iter().map(|p| format!("`{}`", p.display())).collect();
        if !names.is_empty() {
            problems.push(format!("what was written is kept as {}", names.join(", ")));
        }
        bail!("writing the run's files failed: {}", problems.join("; "))
    }
}

impl Observer<()> for RunObserver<'_> {
    fn record(&mut self, r: &Record<'_, ()>) {
        self.row(r, |_| {});
    }
    fn event(&mut self, e: &Event) {
        self.on_event(e);
    }
    fn stop_requested(&mut self) -> bool {
        interrupted()
    }
}

/// The command line's observer of a robot run: the same, with the plant's columns.
pub struct RobotRows<'o, 'a, 'p> {
    pub obs: &'o mut RunObserver<'a>,
    pub plant: &'p RobotPlant,
}

impl Observer<PlantState> for RobotRows<'_, '_, '_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        let plant = self.plant;
        self.obs.row(r, |row| trace::robot_values(plant, r, row));
    }
    fn event(&mut self, e: &Event) {
        self.obs.on_event(e);
    }
    fn stop_requested(&mut self) -> bool {
        Observer::<()>::stop_requested(self.obs)
    }
}

fn param(model: &Model, name: &str) -> Option<f64> {
    model
        .params
        .iter()
        .find(|p| p.name == name)
        .and_then(|p| match p.value {
            Value::Real(x) => Some(x),
            _ => None,
        })
}
