//! `hexa run`: load, check and compile an automaton, run it (on its own, or driving the hexapod in
//! a scenario's world), write the trace, the events and the plots as the run goes, and print a
//! summary.

use super::check::{read_source, Source};
use super::output::{Buffer, Output};
use super::{eout, eoutln, out, outln, Exit};
use anyhow::{anyhow, bail};
use clap::{Args, ValueEnum};
use hexa::diag::{render_human, Severity};
use hexa::exec::{
    Command, DetectorAction, End, Event, Executor, NoPlant, Observer, OptionError, Options, Record,
    Summary, MAX_JUMPS_LIMIT, MIN_CHATTER_COUNT,
};
use hexa::ir::{compile, CompileOptions, Compiled};
use hexa::plot::{self, BehaviourPath, SeriesPlot, TrajectoryPlot};
use hexa::sema::model::{Model, Value};
use hexa::sim::{PlantState, RobotPlant};
use hexa::syntax::ast::Type;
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
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = super::check::parse_override)]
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
    #[arg(long, default_value_t = 64, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_JUMPS_LIMIT)))]
    pub max_jumps: u32,
    /// Crossing times are located to this, s (positive, below dt).
    #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
    pub event_tol: f64,
    /// How far an invariant may be violated before it fails (finite, at least 0).
    #[arg(long, default_value_t = 1e-6, allow_negative_numbers = true)]
    pub inv_tol: f64,
    /// What the chattering detector does.
    #[arg(long, value_enum, default_value_t = Action::Stop)]
    pub on_chatter: Action,
    /// Switches in a row, each within the window of the last, that make chattering (at least 2).
    #[arg(long, default_value_t = 50, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(i64::from(MIN_CHATTER_COUNT)..))]
    pub chatter_count: u32,
    /// The chattering window, s (default: dt; positive).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub chatter_window: Option<f64>,
    /// What the Zeno detector does.
    #[arg(long, value_enum, default_value_t = Action::Stop)]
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
    let src = match read_source(&args.file) {
        Source::Text(s) => s,
        Source::Problem(msg) => bail!("{msg}"),
    };
    let scenario = match &args.scenario {
        Some(path) => {
            let shown = path.display().to_string();
            let text = match read_source(path) {
                Source::Text(s) => s,
                Source::Problem(msg) => bail!("{msg}"),
            };
            match Scenario::from_toml(&text) {
                Ok(s) => Some(s),
                Err(e) => {
                    eout!(
                        "{}",
                        render_human(&[e.to_diagnostic()], &shown, &text, color())
                    )?;
                    return Ok(Exit::Usage);
                }
            }
        }
        None => None,
    };

    // Parameter overrides: the scenario's, then the command line's (which win).
    let mut overrides: Vec<Override> = scenario
        .as_ref()
        .map(hexa::sim::scenario_overrides)
        .unwrap_or_default();
    overrides.retain(|o| !args.set.iter().any(|c| c.name == o.name));
    overrides.extend(args.set.iter().cloned());

    let loaded = hexa::load(&src, &overrides);
    let shown: Vec<_> = loaded
        .diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error || !args.quiet)
        .cloned()
        .collect();
    if !shown.is_empty() {
        eout!("{}", render_human(&shown, &name, &src, color()))?;
    }
    let outcome = loaded.outcome(false);
    let Some(model) = loaded.model.filter(|_| outcome == hexa::Outcome::Clean) else {
        eoutln!("error: `{name}` has errors; it cannot run")?;
        return Ok(Exit::from(outcome).max(Exit::Findings));
    };

    let code = compile(
        &model,
        CompileOptions {
            inv_tol: args.inv_tol,
        },
    );
    let uses_ports = !model.inputs.is_empty() || !model.outputs.is_empty();
    let scenario = match scenario {
        Some(s) => Some(s),
        None if uses_ports => Some(Scenario::default_sim1()),
        None => None,
    };
    let mut options = Options {
        dt_s: args.dt.or(scenario.as_ref().map(|s| s.dt)).unwrap_or(0.01),
        until_s: args
            .until
            .or(scenario.as_ref().map(|s| s.duration))
            .unwrap_or(60.0),
        max_jumps: args.max_jumps,
        event_tol_s: args.event_tol,
        ..Options::default()
    };
    options.chatter.action = args.on_chatter.into();
    options.chatter.count = args.chatter_count;
    options.chatter.window_s = args.chatter_window;
    options.zeno.action = args.on_zeno.into();
    options.check().map_err(option_error)?;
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
    let (mut obs, summary) = match &scenario {
        Some(s) if uses_ports => {
            let (plant, state) = hexa::sim::prepare(s, dt)?;
            let ex = Executor::new(&model, &code, &plant, state, options)
                .map_err(|e| anyhow!("{}", e.message(&model)))?;
            let view = RobotView {
                safety_radius: param(&model, "d_o").unwrap_or(0.0),
                obstacles: s.obstacle_points(),
                start: [s.robot.start.x, s.robot.start.y],
                goal: s.goal_global,
                title: format!("{} on {}", model.name, s.name),
            };
            install_interrupt_handler()?;
            let mut obs = RunObserver::new(&args, &model, &code, &src, until, Some(view))?;
            let summary = ex.run(&mut RobotObs {
                inner: &mut obs,
                plant: &plant,
            });
            (obs, summary)
        }
        _ => {
            let ex = Executor::new(&model, &code, &NoPlant, (), options)
                .map_err(|e| anyhow!("{}", e.message(&model)))?;
            if args.plot.is_some() || args.plot_series.is_some() {
                eoutln!(
                    "note: `{}` drives no robot; --plot and --plot-series draw robot runs only",
                    model.name
                )?;
            }
            install_interrupt_handler()?;
            let mut obs = RunObserver::new(&args, &model, &code, &src, until, None)?;
            let summary = ex.run(&mut obs);
            (obs, summary)
        }
    };
    let wall_s = obs.started.elapsed().as_secs_f64();
    let interrupted = summary.end == End::Interrupted;
    let kept = obs.finish(&summary, interrupted)?;
    let exit = match summary.end {
        End::TimeLimit | End::AtRest(_) => Exit::Ok,
        End::Interrupted => Exit::Interrupted,
        _ => Exit::Findings,
    };
    let report = obs.report(&summary, wall_s);
    match args.format {
        SummaryFormat::Human => out!("{}", report.human)?,
        SummaryFormat::Json => outln!("{}", report.json)?,
    }
    if interrupted && !kept.is_empty() {
        let names: Vec<String> = kept.iter().map(|p| format!("`{}`", p.display())).collect();
        eoutln!(
            "note: interrupted; the files are kept as {}",
            names.join(", ")
        )?;
    }
    Ok(exit)
}

fn color() -> bool {
    std::io::stderr().is_terminal()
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

/// What a robot run draws and reports besides the trace.
struct RobotView {
    safety_radius: f64,
    obstacles: Vec<[f64; 2]>,
    start: [f64; 2],
    goal: [f64; 2],
    title: String,
}

/// Statistics gathered from the robot rows.
#[derive(Default)]
struct RobotStats {
    path_length_m: f64,
    last_cog: Option<[f64; 2]>,
    closest_reference_m: f64,
    closest_cog_m: f64,
    lowest_margin_m: f64,
    fastest_joint: (f64, usize, usize, f64),
    limited_steps: u64,
    cog: BehaviourPath,
    reference: BehaviourPath,
    time: Vec<f64>,
    v: Vec<f64>,
    omega: Vec<f64>,
    goal_distance: Vec<f64>,
    transitions: Vec<([f64; 2], String)>,
    last_reference: [f64; 2],
    /// The reference point's distance to the goal at the last row, m.
    last_goal_distance_m: Option<f64>,
}

struct RunObserver<'a> {
    model: &'a Model,
    code: &'a Compiled,
    src: &'a str,
    trace: Option<Output>,
    /// Formats the trace's rows into its buffer, a whole row at a time.
    csv: Option<csv::Writer<Buffer>>,
    events: Option<Output>,
    /// The plots (robot runs only), created with the other files and drawn at the end.
    plot: Option<Output>,
    plot_series: Option<Output>,
    header_written: bool,
    io_error: Option<String>,
    robot: Option<RobotView>,
    stats: RobotStats,
    progress: Option<indicatif::ProgressBar>,
    progress_allowed: bool,
    started: Instant,
    /// When the buffers last went to the files.
    synced: Instant,
    until_s: f64,
    records: u64,
    row: Vec<String>,
    findings: Vec<String>,
}

/// The buffered text that makes the files be written at the next row boundary, bytes.
const SYNC_BYTES: usize = 64 * 1024;
/// The longest the files lag the run, checked every 64 rows.
const SYNC_INTERVAL: Duration = Duration::from_secs(1);

impl<'a> RunObserver<'a> {
    /// Creates the output files (as `FILE.PID.partial`, see `cli::output`); the plots only for
    /// a robot run.
    fn new(
        args: &RunArgs,
        model: &'a Model,
        code: &'a Compiled,
        src: &'a str,
        until_s: f64,
        robot: Option<RobotView>,
    ) -> anyhow::Result<Self> {
        let drawn = |p: &Option<PathBuf>| robot.as_ref().and(p.clone());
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
        let trace = next();
        Ok(RunObserver {
            model,
            code,
            src,
            csv: trace.as_ref().map(|t| csv::Writer::from_writer(t.buffer())),
            trace,
            events: next(),
            plot: next(),
            plot_series: next(),
            header_written: false,
            io_error: None,
            robot,
            stats: RobotStats {
                closest_reference_m: f64::INFINITY,
                closest_cog_m: f64::INFINITY,
                lowest_margin_m: f64::INFINITY,
                ..RobotStats::default()
            },
            progress: None,
            progress_allowed: !args.quiet && std::io::stderr().is_terminal(),
            started: Instant::now(),
            synced: Instant::now(),
            until_s,
            records: 0,
            row: Vec::new(),
            findings: Vec::new(),
        })
    }

    /// Between records the buffers hold whole rows and events. They go to the files when
    /// they have grown or a second has passed, the events first, so that the events on disk are
    /// never behind the trace.
    fn row_done(&mut self) {
        let pending = self.trace.as_ref().map_or(0, Output::pending)
            + self.events.as_ref().map_or(0, Output::pending);
        if pending >= SYNC_BYTES
            || (self.records % 64 == 0 && self.synced.elapsed() >= SYNC_INTERVAL)
        {
            self.sync();
        }
    }

    /// Writes the buffered events, then the buffered rows, to their files.
    fn sync(&mut self) {
        self.synced = Instant::now();
        if let Some(e) = &mut self.events {
            if let Err(err) = e.sync() {
                self.io_error.get_or_insert(err.to_string());
            }
        }
        if let Some(t) = &mut self.trace {
            if let Err(err) = t.sync() {
                self.io_error.get_or_insert(err.to_string());
            }
        }
    }

    fn var_columns(&self) -> Vec<String> {
        let mut cols = Vec::new();
        for v in &self.model.vars {
            match v.ty {
                Type::Vec2 => {
                    cols.push(format!("{}.x", v.name));
                    cols.push(format!("{}.y", v.name));
                }
                _ => cols.push(v.name.clone()),
            }
        }
        cols
    }

    fn push_vars(&mut self, frame: &[f64]) {
        for (i, v) in self.model.vars.iter().enumerate() {
            let s = self.code.layout.var[i] as usize;
            let w = if v.ty == Type::Vec2 { 2 } else { 1 };
            for k in 0..w {
                self.row.push(fmt(frame[s + k]));
            }
        }
    }

    fn write_row(&mut self, header: impl FnOnce(&Self) -> Vec<String>) {
        if self.io_error.is_some() {
            return;
        }
        if self.csv.is_none() {
            return;
        }
        if !self.header_written {
            self.header_written = true;
            let h = header(self);
            let csv = self.csv.as_mut().unwrap();
            if let Err(e) = csv.write_record(&h) {
                self.io_error = Some(e.to_string());
            }
        }
        let csv = self.csv.as_mut().unwrap();
        // The flush moves the whole row into the output's buffer; no file is written.
        if let Err(e) = csv.write_record(&self.row).and_then(|()| Ok(csv.flush()?)) {
            self.io_error = Some(e.to_string());
        }
    }

    /// At the start of a record (the buffers end in a whole row): syncs when due, and moves the
    /// progress bar.
    fn tick(&mut self, t_s: f64) {
        self.row_done();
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

    fn write_event(&mut self, value: serde_json::Value) {
        if let Some(w) = &mut self.events {
            let mut line = value.to_string();
            line.push('\n');
            w.push(line.as_bytes());
            if w.pending() >= SYNC_BYTES {
                if let Err(e) = w.sync() {
                    self.io_error.get_or_insert(e.to_string());
                }
            }
        }
    }

    fn on_event(&mut self, e: &Event) {
        let m = self.model;
        let bname = |b: hexa::sema::model::BehaviourId| m.behaviours[b.index()].name.clone();
        let value = match e {
            Event::Transition(tr) => {
                let guard = &m.edges[tr.edge.index()].guard;
                let text = self.src.get(guard.span.range()).unwrap_or("").to_string();
                if self.robot.is_some() && self.plot.is_some() {
                    let label = format!("{} -> {}", bname(tr.from), bname(tr.to));
                    self.stats
                        .transitions
                        .push((self.stats.last_reference, label));
                }
                serde_json::json!({"t": tr.t_s, "event": "transition", "edge": m.edge_label(tr.edge),
                    "from": bname(tr.from), "to": bname(tr.to), "guard": text})
            }
            Event::Chattering(f) => {
                self.findings.push(f.describe(m));
                serde_json::json!({"t": f.first_t_s, "event": "chattering", "message": f.describe(m),
                    "behaviours": f.behaviours.iter().map(|b| bname(*b)).collect::<Vec<_>>(),
                    "edges": f.edges.iter().map(|e| m.edge_label(*e)).collect::<Vec<_>>(),
                    "count": f.count, "rate_per_s": finite(f.rate_per_s)})
            }
            Event::Zeno(z) => {
                self.findings.push(z.describe(m));
                serde_json::json!({"t": z.last_t_s, "event": "zeno", "message": z.describe(m),
                    "accumulation_t": z.accumulation_t_s, "ratio": z.ratio, "events": z.events})
            }
            Event::OutOfRange { t_s, name, value } => {
                let msg = format!(
                    "`{name}` = {} left its declared range at t = {t_s:.6} s",
                    hexa::exec::fmt_value(value)
                );
                self.findings.push(format!("warning: {msg}"));
                serde_json::json!({"t": t_s, "event": "out-of-range", "name": name, "message": msg})
            }
        };
        self.write_event(value);
    }

    /// Writes the end event and the plots, and puts every file in place, or, for an interrupted
    /// run, keeps them as `FILE.partial`. Returns the paths the files now have.
    fn finish(&mut self, summary: &Summary, interrupted: bool) -> anyhow::Result<Vec<PathBuf>> {
        if let Some(bar) = self.progress.take() {
            bar.finish_and_clear();
        }
        let end = match &summary.end {
            End::Error(e) => serde_json::json!({"t": e.t_s(), "event": "error", "code": e.code(),
                "message": e.message(self.model)}),
            other => {
                serde_json::json!({"t": summary.t_end_s, "event": "end", "reason": end_text(self.model, other)})
            }
        };
        self.write_event(end);
        self.sync();
        if let Some(e) = &self.io_error {
            // The outputs, dropped, are kept as `FILE.partial`.
            bail!("writing the run's files failed: {e}");
        }
        let mut files: Vec<Output> = Vec::new();
        files.extend(self.events.take());
        self.csv = None;
        files.extend(self.trace.take());
        if let Some(view) = &self.robot {
            let behaviours: Vec<String> = self
                .model
                .behaviours
                .iter()
                .map(|b| b.name.clone())
                .collect();
            if let Some(mut f) = self.plot.take() {
                let svg = plot::trajectory_svg(&TrajectoryPlot {
                    title: view.title.clone(),
                    behaviours: behaviours.clone(),
                    cog_path: self.stats.cog.clone(),
                    reference_path: self.stats.reference.clone(),
                    obstacles_global: view.obstacles.clone(),
                    safety_radius: view.safety_radius,
                    start_global: view.start,
                    goal_global: view.goal,
                    transitions: self.stats.transitions.clone(),
                });
                f.push(svg.as_bytes());
                files.push(f);
            }
            if let Some(mut f) = self.plot_series.take() {
                let svg = plot::series_svg(&SeriesPlot {
                    title: &view.title,
                    time: &self.stats.time,
                    speed: &self.stats.v,
                    angular_velocity: &self.stats.omega,
                    goal_distance: &self.stats.goal_distance,
                });
                f.push(svg.as_bytes());
                files.push(f);
            }
        }
        files
            .into_iter()
            .map(|f| {
                if interrupted {
                    f.keep_partial()
                } else {
                    f.commit()
                }
            })
            .collect()
    }

    fn report(&self, s: &Summary, wall_s: f64) -> Report {
        let m = self.model;
        let seq = compress(m, &s.sequence);
        let mut h = String::new();
        let end = end_text(m, &s.end);
        h.push_str(&format!("run of `{}`: {end}\n", m.name));
        h.push_str(&format!(
            "  simulated time   {:.3} s in {} steps\n",
            s.t_end_s, s.steps
        ));
        h.push_str(&format!("  behaviours       {seq}\n"));
        let mut switches = serde_json::Map::new();
        for (i, n) in s.switches.iter().enumerate() {
            if *n > 0 {
                let label = m.edge_label(hexa::sema::model::EdgeId(i as u32));
                h.push_str(&format!("  switches         {n:>6} × {label}\n"));
                switches.insert(format!("{i}: {label}"), (*n).into());
            }
        }
        let mut json = serde_json::json!({
            "automaton": m.name, "end": end, "t_end": s.t_end_s, "steps": s.steps,
            "sequence": seq, "switches": switches, "events": s.events,
            "wall_s": wall_s, "steps_per_s": s.steps as f64 / wall_s.max(1e-9),
            "findings": self.findings,
        });
        if let End::Error(e) = &s.end {
            json["error"] = serde_json::json!({"code": e.code(), "message": e.message(m)});
        }
        if self.robot.is_some() {
            let st = &self.stats;
            let (rate, leg, joint, t) = st.fastest_joint;
            let joint_name = ["α", "β", "γ"][joint.min(2)];
            h.push_str(&format!(
                "  path length      {:.3} m (CoG)\n",
                st.path_length_m
            ));
            h.push_str(&format!(
                "  closest approach {} (reference point), {} (CoG) to any obstacle\n",
                metres(st.closest_reference_m),
                metres(st.closest_cog_m)
            ));
            h.push_str(&format!(
                "  lowest margin    {} (static stability)\n",
                metres(st.lowest_margin_m)
            ));
            h.push_str(&format!(
                "  fastest joint    {rate:.3} rad/s (leg {}, {joint_name}) at t = {t:.2} s\n",
                leg + 1
            ));
            if st.limited_steps > 0 {
                h.push_str(&format!(
                    "  limited          {} steps had (v, ω) limited by the gait\n",
                    st.limited_steps
                ));
            }
            if let Some(d) = st.last_goal_distance_m {
                h.push_str(&format!(
                    "  goal distance    {d:.4} m at the end (reference point)\n"
                ));
            }
            json["path_length_m"] = finite(st.path_length_m);
            json["closest_reference_m"] = finite(st.closest_reference_m);
            json["closest_cog_m"] = finite(st.closest_cog_m);
            json["lowest_margin_m"] = finite(st.lowest_margin_m);
            json["fastest_joint_radps"] = finite(rate);
            json["goal_distance_m"] = finite(st.last_goal_distance_m.unwrap_or(f64::NAN));
            json["limited_steps"] = st.limited_steps.into();
        }
        if self.findings.is_empty() {
            h.push_str("  detectors        nothing found\n");
        }
        for f in &self.findings {
            h.push_str(&format!("  detector         {f}\n"));
        }
        if let End::Error(e) = &s.end {
            h.push_str(&format!("  error[{}]        {}\n", e.code(), e.message(m)));
        }
        h.push_str(&format!(
            "  wall time        {:.3} s ({:.0} steps/s)\n",
            wall_s,
            s.steps as f64 / wall_s.max(1e-9)
        ));
        Report { human: h, json }
    }
}

struct Report {
    human: String,
    json: serde_json::Value,
}

fn finite(x: f64) -> serde_json::Value {
    if x.is_finite() {
        x.into()
    } else {
        serde_json::Value::Null
    }
}

fn metres(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4} m")
    } else {
        "none".into()
    }
}

fn fmt(x: f64) -> String {
    format!("{x}")
}

fn end_text(m: &Model, end: &End) -> String {
    match end {
        End::TimeLimit => "time limit".into(),
        End::AtRest(b) => format!("arrived: at rest in `{}`", m.behaviours[b.index()].name),
        End::Zeno(z) => format!(
            "zeno: stopped at t = {:.6} s, accumulation at t ≈ {:.6} s",
            z.last_t_s, z.accumulation_t_s
        ),
        End::Chattering(c) => format!("chattering: stopped ({})", c.describe(m)),
        End::Interrupted => "interrupted".into(),
        End::Error(e) => format!("error[{}]: {}", e.code(), e.message(m)),
    }
}

/// The behaviour sequence with repeats folded (`a ×3 → (b → c) ×40 → d`) and, past 24 parts,
/// its middle elided.
fn compress(m: &Model, seq: &[(hexa::sema::model::BehaviourId, f64)]) -> String {
    let names: Vec<&str> = seq
        .iter()
        .map(|(b, _)| m.behaviours[b.index()].name.as_str())
        .collect();
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    'outer: while i < names.len() {
        // The shortest period p (1 to 4) that repeats at least three times from here.
        for p in 1..=4usize {
            let mut reps = 1;
            while i + (reps + 1) * p <= names.len()
                && names[i + reps * p..i + (reps + 1) * p] == names[i..i + p]
            {
                reps += 1;
            }
            if reps >= 3 || (p == 1 && reps >= 2) {
                let unit = names[i..i + p].join(" → ");
                parts.push(if p == 1 {
                    format!("{unit} ×{reps}")
                } else {
                    format!("({unit}) ×{reps}")
                });
                i += reps * p;
                continue 'outer;
            }
        }
        parts.push(names[i].to_string());
        i += 1;
    }
    if parts.len() > 24 {
        let n = parts.len();
        let mut short: Vec<String> = parts[..12].to_vec();
        short.push(format!("… {} more …", n - 20));
        short.extend_from_slice(&parts[n - 8..]);
        parts = short;
    }
    parts.join(" → ")
}

impl Observer<()> for RunObserver<'_> {
    fn record(&mut self, r: &Record<'_, ()>) {
        self.tick(r.t_s);
        if self.trace.is_some() {
            self.row.clear();
            self.row.push(fmt(r.t_s));
            self.row
                .push(self.model.behaviours[r.behaviour.index()].name.clone());
            self.push_vars(r.frame);
            self.write_row(|me| {
                let mut h = vec!["t".to_string(), "behaviour".to_string()];
                h.extend(me.var_columns());
                h
            });
        }
    }
    fn event(&mut self, e: &Event) {
        self.on_event(e);
    }
    fn stop_requested(&mut self) -> bool {
        INTERRUPTED.load(Ordering::SeqCst)
    }
}

/// The observer of a robot run: the same, with the plant at hand.
struct RobotObs<'o, 'a> {
    inner: &'o mut RunObserver<'a>,
    plant: &'o RobotPlant,
}

impl Observer<PlantState> for RobotObs<'_, '_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        let o = &mut *self.inner;
        o.tick(r.t_s);
        let st = r.plant;
        let pose = st.robot.pose;
        let cog = [pose.x_m, pose.y_m];
        let reference = self.plant.reference_global(st);
        let b = r.behaviour.index();
        let s = &mut o.stats;
        if let Some(last) = s.last_cog {
            s.path_length_m += (cog[0] - last[0]).hypot(cog[1] - last[1]);
        }
        s.last_cog = Some(cog);
        s.last_reference = reference;
        if let Some(d) = self.plant.map.nearest_distance(reference) {
            s.closest_reference_m = s.closest_reference_m.min(d);
        }
        if let Some(d) = self.plant.map.nearest_distance(cog) {
            s.closest_cog_m = s.closest_cog_m.min(d);
        }
        s.lowest_margin_m = s.lowest_margin_m.min(st.robot.stability_margin_m);
        for (leg, rates) in st.robot.joint_rates_radps.iter().enumerate() {
            for j in 0..3 {
                if rates[j].abs() > s.fastest_joint.0 {
                    s.fastest_joint = (rates[j].abs(), leg, j, r.t_s);
                }
            }
        }
        if st.limited {
            s.limited_steps += 1;
        }
        let g = self.plant.goal_global;
        let goal_distance = (g[0] - reference[0]).hypot(g[1] - reference[1]);
        s.last_goal_distance_m = Some(goal_distance);
        // The paths and series are kept only for the plots asked for.
        if o.plot.is_some() {
            s.cog.points_global.push(cog);
            s.cog.behaviour.push(b);
            s.reference.points_global.push(reference);
            s.reference.behaviour.push(b);
        }
        if o.plot_series.is_some() {
            s.time.push(r.t_s);
            s.v.push(st.v_mps);
            s.omega.push(st.omega_radps);
            s.goal_distance.push(goal_distance);
        }
        if o.trace.is_some() {
            let velocity = command_velocity(&r.command);
            o.row.clear();
            o.row.push(fmt(r.t_s));
            o.row.push(o.model.behaviours[b].name.clone());
            for x in [
                reference[0],
                reference[1],
                cog[0],
                cog[1],
                pose.theta_rad,
                st.v_mps,
                st.omega_radps,
                velocity[0],
                velocity[1],
            ] {
                o.row.push(fmt(x));
            }
            for leg in 0..6 {
                let f = st.robot.feet_global[leg];
                let q = st.robot.joints_rad[leg];
                for x in [f.x, f.y, f.z] {
                    o.row.push(fmt(x));
                }
                o.row.push(if st.robot.contacts[leg] {
                    "1".into()
                } else {
                    "0".into()
                });
                for x in [q.x, q.y, q.z] {
                    o.row.push(fmt(x));
                }
            }
            o.row.push(fmt(st.robot.stability_margin_m));
            o.push_vars(r.frame);
            o.write_row(|me| {
                let mut h: Vec<String> = [
                    "t",
                    "behaviour",
                    "ref_x",
                    "ref_y",
                    "cog_x",
                    "cog_y",
                    "theta",
                    "v",
                    "omega",
                    "ref_vx",
                    "ref_vy",
                ]
                .iter()
                .map(|s| s.to_string())
                .collect();
                for leg in 1..=6 {
                    for c in [
                        "foot_x", "foot_y", "foot_z", "contact", "alpha", "beta", "gamma",
                    ] {
                        h.push(format!("leg{leg}_{c}"));
                    }
                }
                h.push("margin".into());
                h.extend(me.var_columns());
                h
            });
        }
    }
    fn event(&mut self, e: &Event) {
        self.inner.on_event(e);
    }
    fn stop_requested(&mut self) -> bool {
        self.inner.stop_requested()
    }
}

fn command_velocity(c: &Command) -> [f64; 2] {
    c.reference_velocity.unwrap_or([0.0, 0.0])
}
