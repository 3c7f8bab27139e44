//! `hexa run`: resolve the run's configuration (`hexa::config`), compile the automaton, run it
//! (on its own, or driving the hexapod in a scenario's world) and print its summary. This module
//! is the command line's part: the arguments, the order of things, the files (each written by
//! its module: `trace`, `events`, `output`) and the progress bar; the run's statistics are the
//! library's (`hexa::sim::stats`), its summary's words `report`'s.

use super::events::Events;
use super::output::Output;
use super::report::{self, Findings};
use super::trace::{self, Trace};
use super::{color, eout, eoutln, out, outln, Exit};
use anyhow::{anyhow, bail};
use clap::{Args, ValueEnum};
use hexa::config::{Config, Origin, Render, Request, Sources};
use hexa::exec::{
    DetectorAction, End, Event, Executor, NoPlant, Observer, OptionError, Options, Record, Summary,
    MAX_JUMPS_LIMIT, MIN_CHATTER_COUNT,
};
use hexa::ir::{compile, CompileOptions};
use hexa::plot::{self, SeriesPlot, TrajectoryPlot};
use hexa::sema::model::{Model, Value};
use hexa::sim::stats::{StatsObserver, Tracks};
use hexa::sim::{PlantState, RobotPlant, StartError};
use hexa::world::scenario::Scenario;
use hexa::Override;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Action {
    /// Report and go on (events are then taken at step ends only).
    Warn,
    /// Report and end the run.
    Stop,
}

impl From<Action> for DetectorAction {
    fn from(a: Action) -> DetectorAction {
        match a {
            Action::Warn => DetectorAction::Warn,
            Action::Stop => DetectorAction::Stop,
        }
    }
}

impl From<DetectorAction> for Action {
    fn from(a: DetectorAction) -> Action {
        match a {
            DetectorAction::Warn => Action::Warn,
            DetectorAction::Stop => Action::Stop,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SummaryFormat {
    Human,
    Json,
}

/// Run an automaton: on its own, or driving the hexapod through a scenario's world.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  hexa run automata/navigation.ha                      # the paper's simulation I (embedded)\n  hexa run automata/navigation.ha --scenario examples/scenarios/sim2.toml --plot sim2.svg\n  hexa run automata/bouncing_ball.ha --out ball.csv --events ball.jsonl\n  hexa run automata/hard_switch.ha --on-chatter warn --until 30\n\nFiles are written as FILE.PID.partial and renamed to FILE when the run ends; an interrupted run keeps them as FILE.partial.\n\nExit codes: 0 the run reached its time limit or came to rest, 1 it stopped on an error or a detector, 2 the input cannot be read, parsed or typed, or an option is out of range, 130 interrupted (SIGINT, SIGTERM) after a whole step, with its summary and end event."
)]
pub struct RunArgs {
    /// The `.ha` file to run.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// A scenario (TOML): robot, goal, sensor, obstacles, walls, parameter overrides. A robot
    /// automaton without one runs on the embedded default, the paper's simulation I.
    #[arg(long, value_name = "S.toml")]
    pub scenario: Option<PathBuf>,
    /// Override a parameter: `NAME=VALUE` (repeatable; wins over the scenario's `[params]`).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = super::parse_override)]
    pub set: Vec<Override>,
    /// The control and output step, s (default: the scenario's, else 0.01; at least 1e-9).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// The time limit, s (default: the scenario's duration, else 60; at least 1e-9).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub until: Option<f64>,
    /// Write the trace as CSV, one row per step.
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write the events (transitions, detector findings, the end) as JSON lines.
    #[arg(long, value_name = "FILE.jsonl")]
    pub events: Option<PathBuf>,
    /// Draw the paths (reference point and CoG, coloured by behaviour) as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Draw v, ω and the distance to the goal against time as SVG.
    #[arg(long = "plot-series", value_name = "FILE.svg")]
    pub plot_series: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// The summary on stdout: human or JSON.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Human)]
    pub format: SummaryFormat,
    /// Jumps allowed at one instant before an `instantaneous-cycle` error (1 to 1000000).
    #[arg(long, default_value_t = Options::default().max_jumps, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_JUMPS_LIMIT)))]
    pub max_jumps: u32,
    /// Crossing times are located to this, s (positive, below dt).
    #[arg(long, default_value_t = Options::default().event_tol_s, allow_negative_numbers = true)]
    pub event_tol: f64,
    /// How far an invariant may be violated before it fails (finite, at least 0).
    #[arg(long, default_value_t = CompileOptions::default().inv_tol, allow_negative_numbers = true)]
    pub inv_tol: f64,
    /// What the chattering detector does.
    #[arg(long, value_enum, default_value_t = Options::default().chatter.action.into())]
    pub on_chatter: Action,
    /// Switches in a row, each within the window of the last, that make chattering (at least 2).
    #[arg(long, default_value_t = Options::default().chatter.count, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(i64::from(MIN_CHATTER_COUNT)..))]
    pub chatter_count: u32,
    /// The chattering window, s (default: dt; positive).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub chatter_window: Option<f64>,
    /// What the Zeno detector does.
    #[arg(long, value_enum, default_value_t = Options::default().zeno.action.into())]
    pub on_zeno: Action,
}

/// A run of more steps than this gets a warning before it starts.
const MANY_STEPS: f64 = 1e8;

/// Set by the first SIGINT or SIGTERM: the run ends after the step it is in.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler of SIGINT and SIGTERM (and SIGHUP): the first asks the run to stop after
/// its current step; a second ends the process at once (the files then stay `FILE.PID.partial`).
fn install_interrupt_handler() -> std::io::Result<()> {
    let installed = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(Exit::Interrupted as i32);
        }
    });
    if let Err(e) = installed {
        eoutln!("warning: Ctrl-C will end the run without its summary ({e})")?;
    }
    Ok(())
}

impl RunArgs {
    /// The files the run writes, with the option that names each.
    fn outputs(&self) -> Vec<(&'static str, &Path)> {
        [
            ("--out", &self.out),
            ("--events", &self.events),
            ("--plot", &self.plot),
            ("--plot-series", &self.plot_series),
        ]
        .into_iter()
        .filter_map(|(opt, p)| p.as_deref().map(|p| (opt, p)))
        .collect()
    }
}

/// An option outside its range, in the command line's words.
fn option_error(e: OptionError) -> anyhow::Error {
    anyhow!(
        "--{} must be {}, not {}",
        e.field.name().replace('_', "-"),
        e.expected,
        hexa::exec::fmt_real(e.value)
    )
}

pub fn run(args: RunArgs) -> anyhow::Result<Exit> {
    // The outputs must be distinct files, and none an input, before anything is read or written.
    let mut inputs = vec![("automaton", args.file.as_path())];
    if let Some(s) = &args.scenario {
        inputs.push(("scenario", s.as_path()));
    }
    super::output::check_distinct(&args.outputs(), &inputs)?;
    if !(args.inv_tol.is_finite() && args.inv_tol >= 0.0) {
        bail!(
            "--inv-tol must be a finite number, at least 0, not {}",
            hexa::exec::fmt_real(args.inv_tol)
        );
    }
    let name = args.file.display().to_string();
    let src = super::read_source(&args.file).map_err(|msg| anyhow!("{msg}"))?;
    let scenario_name = args.scenario.as_ref().map(|p| p.display().to_string());
    let scenario_text = match &args.scenario {
        Some(path) => Some(super::read_scenario(path).map_err(|msg| anyhow!("{msg}"))?),
        None => None,
    };
    let sources = Sources {
        automaton: (&name, &src),
        scenario: scenario_name.as_deref().zip(scenario_text.as_deref()),
    };
    let how = Render::Human { color: color() };

    // The run's configuration: scenario (or the embedded one), dt, time limit, parameters.
    let request = Request {
        automaton: &src,
        scenario: scenario_text.as_deref(),
        default_world: true,
        dt_s: args.dt,
        until_s: args.until,
        set: &args.set,
    };
    let config = match Config::resolve(&request) {
        Ok(c) => c,
        Err(e) => {
            eout!("{}", super::render_error(&sources, &e, how))?;
            return Ok(Exit::Usage);
        }
    };
    let shown = sources.render(&config, &config.loaded.diagnostics, how, |d| {
        d.is_error() || !args.quiet
    });
    eout!("{shown}")?;
    let outcome = config.outcome(false);
    let Some(model) = config.model().filter(|_| outcome == hexa::Outcome::Clean) else {
        eoutln!("error: `{name}` has errors; it cannot run")?;
        return Ok(Exit::from(outcome).max(Exit::Findings));
    };

    let code = compile(
        model,
        CompileOptions {
            inv_tol: args.inv_tol,
        },
    );
    let mut base = Options {
        max_jumps: args.max_jumps,
        event_tol_s: args.event_tol,
        ..Options::default()
    };
    base.chatter.action = args.on_chatter.into();
    base.chatter.count = args.chatter_count;
    base.chatter.window_s = args.chatter_window;
    base.zeno.action = args.on_zeno.into();
    let options = config.options(base).map_err(option_error)?;
    let (dt, until) = (options.dt_s, options.until_s);
    if options.steps() > MANY_STEPS {
        eoutln!(
            "warning: this run takes {:.1e} steps (until {until} s / dt {dt} s); it may not end \
             for a long time (--until and --dt set them)",
            options.steps()
        )?;
    }

    // The run starts (plant, initial state) before any file is created: a run that cannot start
    // leaves nothing behind.
    let (summary, mut obs, stats) = match config.robot_scenario() {
        Some(s) => {
            let (plant, state) = match hexa::sim::prepare(s, dt) {
                Ok(p) => p,
                Err(e) => return start_error(&sources, &config, &e),
            };
            let ex = Executor::new(model, &code, &plant, state, options).map_err(option_error)?;
            install_interrupt_handler()?;
            let mut obs = RunObserver::create(&args, model, &code, &src, until, true)?;
            let mut stats = StatsObserver::new(&plant);
            let mut tracks = Tracks::new(&plant, obs.plot.is_some(), obs.series.is_some());
            let mut rows = RobotRows {
                obs: &mut obs,
                plant: &plant,
            };
            let summary = ex.run(&mut (&mut rows, (&mut stats, &mut tracks)));
            obs.draw(model, s, &tracks);
            (summary, obs, Some(stats.stats))
        }
        None => {
            let ex = Executor::new(model, &code, &NoPlant, (), options).map_err(option_error)?;
            if args.plot.is_some() || args.plot_series.is_some() {
                eoutln!(
                    "note: `{}` drives no robot; --plot and --plot-series draw robot runs only",
                    model.name
                )?;
            }
            install_interrupt_handler()?;
            let mut obs = RunObserver::create(&args, model, &code, &src, until, false)?;
            let summary = ex.run(&mut obs);
            (summary, obs, None)
        }
    };
    let wall_s = obs.started.elapsed().as_secs_f64();
    let interrupted = summary.end == End::Interrupted;
    let written = obs.finish(&summary, interrupted);
    let exit = match summary.end {
        End::TimeLimit | End::AtRest(_) => Exit::Ok,
        End::Interrupted => Exit::Interrupted,
        _ => Exit::Findings,
    };
    let report = report::report(model, &summary, stats.as_ref(), &obs.findings.found, wall_s);
    match args.format {
        SummaryFormat::Human => out!("{}", report.human)?,
        SummaryFormat::Json => outln!("{}", report.json)?,
    }
    match written {
        Ok(kept) => {
            if interrupted && !kept.is_empty() {
                let names: Vec<String> =
                    kept.iter().map(|p| format!("`{}`", p.display())).collect();
                eoutln!(
                    "note: interrupted; the files are kept as {}",
                    names.join(", ")
                )?;
            }
            Ok(exit)
        }
        // The run ended, but the files it was to leave are not whole: a run that failed.
        Err(e) => {
            eoutln!("error: {e:#}")?;
            Ok(exit.max(Exit::Findings))
        }
    }
}

/// A robot run that cannot start: the robot the scenario describes, or a step too long for its
/// gait (shown where the step was set).
fn start_error(sources: &Sources, config: &Config, e: &StartError) -> anyhow::Result<Exit> {
    match (e, &config.dt.origin) {
        (StartError::Step { .. }, Origin::CommandLine(flag)) => eoutln!(
            "error: {flag} {}: {e}",
            hexa::exec::fmt_real(config.dt.value)
        )?,
        (StartError::Step { .. }, Origin::Scenario { span, .. }) => {
            let span = hexa::syntax::ast::Span::new(span.start, span.end);
            let d = hexa::diag::Diagnostic::error("scenario", span, e.to_string());
            eout!(
                "{}",
                sources.render_one(&d, config, Render::Human { color: color() })
            )?
        }
        _ => eoutln!("error: {e}")?,
    }
    Ok(Exit::Usage)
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

/// The buffered text that makes the files be written at the next row boundary, bytes.
const SYNC_BYTES: usize = 64 * 1024;
/// The longest the files lag the run, checked every 64 rows.
const SYNC_INTERVAL: Duration = Duration::from_secs(1);

/// The command line's observer of a run: the files as they are written, the detectors'
/// findings, the progress bar, and whether a signal asked the run to stop.
struct RunObserver<'a> {
    trace: Option<Trace<'a>>,
    events: Option<Events<'a>>,
    /// The plots (robot runs only), created with the other files and drawn at the end.
    plot: Option<Output>,
    series: Option<Output>,
    /// The first error writing a file: the run goes on, and its files are kept as `FILE.partial`.
    io_error: Option<String>,
    findings: Findings<'a>,
    progress: Option<indicatif::ProgressBar>,
    progress_allowed: bool,
    started: Instant,
    /// When the buffers last went to the files.
    synced: Instant,
    until_s: f64,
    records: u64,
}

impl<'a> RunObserver<'a> {
    /// Creates the output files (as `FILE.PID.partial`, see `cli::output`), all or none; the
    /// plots only for a robot run.
    fn create(
        args: &RunArgs,
        model: &'a Model,
        code: &'a hexa::ir::Compiled,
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
    fn draw(&mut self, model: &Model, s: &Scenario, tracks: &Tracks<'_>) {
        let title = format!("{} on {}", model.name, s.name);
        let name = |b: hexa::sema::model::BehaviourId| &model.behaviours[b.index()].name;
        if let Some(f) = &mut self.plot {
            let svg = plot::trajectory_svg(&TrajectoryPlot {
                title: title.clone(),
                behaviours: model.behaviours.iter().map(|b| b.name.clone()).collect(),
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
    fn finish(&mut self, summary: &Summary, interrupted: bool) -> anyhow::Result<Vec<PathBuf>> {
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
        INTERRUPTED.load(Ordering::SeqCst)
    }
}

/// The command line's observer of a robot run: the same, with the plant's columns.
struct RobotRows<'o, 'a, 'p> {
    obs: &'o mut RunObserver<'a>,
    plant: &'p RobotPlant,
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
