//! `hexa run`: resolve the run's configuration (`crate::config`), compile the automaton, run it
//! (on its own, or driving the hexapod in a scenario's world) and print its summary. This module
//! is the arguments and the order of things; the files are fed by `observe` (each written by its
//! module: `trace`, `events`, `output`), the run's statistics are the library's
//! (`crate::sim::stats`), its summary's words `report`'s.

use super::observe::{RobotRows, RunObserver};
use super::report;
use super::{color, eout, eoutln, out, outln, Exit};
use crate::config::{Config, Origin, Render, Request, Sources};
use crate::exec::{
    DetectorAction, End, Executor, NoPlant, OptionError, Options, MAX_JUMPS_LIMIT,
    MIN_CHATTER_COUNT, MIN_STALL_SWITCHES,
};
use crate::ir::{compile, CompileOptions};
use crate::sim::stats::{StatsObserver, Tracks};
use crate::sim::StartError;
use crate::Override;
use anyhow::{anyhow, bail};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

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

/// What the chattering detector does: a detector action, or slide.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ChatterAction {
    /// Report and go on (events are then taken at step ends only).
    Warn,
    /// Report and end the run.
    Stop,
    /// Slide (Filippov) on a surface that both flows push into, instead of switching;
    /// chattering that cannot slide (among more than two behaviours, or where the condition does
    /// not hold) stops the run.
    Slide,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SummaryFormat {
    Human,
    Json,
}

/// Run an automaton: on its own, or driving the hexapod through a scenario's world.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  hexa run automata/navigation.ha                      # the paper's simulation I (embedded)\n  hexa run automata/navigation.ha --scenario examples/scenarios/sim2.toml --plot sim2.svg\n  hexa run automata/bouncing_ball.ha --out ball.csv --events ball.jsonl\n  hexa run automata/hard_switch.ha --on-chatter warn --until 30\n  hexa run automata/hard_switch.ha --on-chatter slide --plot slide.svg\n\nFiles are written as FILE.PID.partial and renamed to FILE when the run ends; an interrupted run keeps them as FILE.partial.\n\nExit codes: 0 the run reached its time limit or came to rest, 1 it stopped on an error or a detector, or its files could not be written whole, 2 the automaton or the scenario cannot be read, parsed or typed, or the command line is wrong (nothing ran), 130 interrupted (SIGINT, SIGTERM) after a whole step, with its summary and end event."
)]
pub struct RunArgs {
    /// The `.ha` file to run.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// A scenario (TOML): robot, goal, sensor, obstacles, walls, parameter overrides. A robot
    /// automaton without one runs on the embedded default, the paper's simulation I, its
    /// `[params]` included.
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
    /// The seed of the scenario's noise (its `[noise]` table; no effect without noise).
    #[arg(long, value_name = "N")]
    pub noise_seed: Option<u64>,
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
    #[arg(long, value_enum, default_value_t = ChatterAction::Stop)]
    pub on_chatter: ChatterAction,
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
    /// What the stall detector does (switching while no variable or input moves).
    #[arg(long, value_enum, default_value_t = Options::default().stall.action.into())]
    pub on_stall: Action,
    /// The stall window, s: switching over this long with nothing moving is a stall (positive).
    #[arg(long, value_name = "S", default_value_t = Options::default().stall.window_s,
          allow_negative_numbers = true)]
    pub stall_window: f64,
    /// The fewest switches within the window that make a stall (at least 2).
    #[arg(long, default_value_t = Options::default().stall.switches, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(i64::from(MIN_STALL_SWITCHES)..))]
    pub stall_switches: u32,
    /// How far a value may move, relative to its magnitude (absolute below 1), and still be
    /// standing still (at least 0).
    #[arg(long, default_value_t = Options::default().stall.tol, allow_negative_numbers = true)]
    pub stall_tol: f64,
}

/// A run of more steps than this gets a warning before it starts.
const MANY_STEPS: f64 = 1e8;

/// Set by the first SIGINT or SIGTERM: the run ends after the step it is in.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Whether a signal asked the run to stop.
pub(super) fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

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
        crate::exec::fmt_real(e.value)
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
            crate::exec::fmt_real(args.inv_tol)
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
        noise_seed: args.noise_seed,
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
    let Some(model) = config.model().filter(|_| outcome == crate::Outcome::Clean) else {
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
    (base.chatter.action, base.chatter.slide) = match args.on_chatter {
        ChatterAction::Warn => (DetectorAction::Warn, false),
        ChatterAction::Stop => (DetectorAction::Stop, false),
        ChatterAction::Slide => (DetectorAction::Stop, true),
    };
    base.chatter.count = args.chatter_count;
    base.chatter.window_s = args.chatter_window;
    base.zeno.action = args.on_zeno.into();
    base.stall.action = args.on_stall.into();
    base.stall.window_s = args.stall_window;
    base.stall.switches = args.stall_switches;
    base.stall.tol = args.stall_tol;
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
            let (mut plant, state) = match crate::sim::prepare(s, dt) {
                Ok(p) => p,
                Err(e) => return start_error(&sources, &config, &e),
            };
            plant.noise = config.noise.value;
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
    let mut report = report::report(
        model,
        &summary,
        &obs.sequence.entered,
        stats.as_ref(),
        &obs.findings.found,
        wall_s,
    );
    let noise = &config.noise;
    if stats.is_some() && !noise.value.is_none() {
        let n = noise.value;
        let from = match &noise.origin {
            Origin::CommandLine(flag) => format!("seed from {flag}"),
            Origin::Scenario { line, .. } => format!("the scenario's [noise], line {line}"),
            Origin::Default => "default".to_string(),
        };
        report.human.push_str(&format!(
            "  noise            obstacle points σ {} m, missed with p {}, position σ {} m, seed {} ({from})\n",
            n.obstacle_sigma_m, n.miss_probability, n.reference_sigma_m, n.seed
        ));
        report.json["noise"] = serde_json::json!({
            "obstacle_sigma_m": n.obstacle_sigma_m,
            "miss_probability": n.miss_probability,
            "reference_sigma_m": n.reference_sigma_m,
            "seed": n.seed,
        });
    }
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
            crate::exec::fmt_real(config.dt.value)
        )?,
        (StartError::Step { .. }, Origin::Scenario { span, .. }) => {
            let span = crate::syntax::ast::Span::new(span.start, span.end);
            let d =
                crate::diag::Diagnostic::error(crate::diag::Code::Scenario, span, e.to_string());
            eout!(
                "{}",
                sources.render_one(&d, config, Render::Human { color: color() })
            )?
        }
        _ => eoutln!("error: {e}")?,
    }
    Ok(Exit::Usage)
}
