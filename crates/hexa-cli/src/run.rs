//! `hexa run`: resolve the run's configuration (`hexa_sim::config`), compile the automaton, run it
//! (on its own, or driving the hexapod in a scenario's world) and print its summary. This module
//! is the arguments and the order of things; the files are fed by `observe` (each written by its
//! module: `trace`, `events`, `output`), the run's statistics and its summary are the library's
//! (`hexa_sim::stats`, `hexa::report::RunReport`), the summary's words `report`'s.

mod observe;

use super::output::Placed;
use super::report;
use super::{color, eout, eoutln, out, AfterWork, Exit};
use anyhow::{anyhow, bail};
use clap::{Args, ValueEnum};
use hexa::closed::VariableTracks;
use hexa::report::{Phases, Refused, RunReport, Timing};
use hexa_core::ir::{compile, CompileOptions};
use hexa_core::sema::Override;
use hexa_diag::{Code, Diagnostic};
use hexa_exec::named::{ChatterMode, Key, Named};
use hexa_exec::{
    DetectorAction, End, Executor, NoPlant, Observer, OptionError, Options, Probe, SetupError,
    MAX_JUMPS_LIMIT, MIN_CHATTER_COUNT, MIN_STALL_SWITCHES,
};
use hexa_sim::config::{Config, ConfigError, Origin, Render, Request, Setting, Sources};
use hexa_sim::stats::{ReplayTracks, StatsObserver, TrackParts, Tracks};
use hexa_sim::StartError;
use observe::{RobotRows, RunObserver};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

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
    after_help = "Examples:\n  hexa run automata/navigation.ha                      # the paper's simulation I (embedded)\n  hexa run automata/navigation.ha --scenario examples/scenarios/sim2.toml --plot sim2.svg\n  hexa run automata/navigation.ha --html run.html --plot-series series.svg   # the replay page\n  hexa run automata/navigation.ha --html run.html --out run.csv --record on_boundary,blocked   # why a guard fired\n  hexa run examples/findings/bouncing_ball.ha --out ball.csv --events ball.jsonl\n  hexa run examples/findings/hard_switch.ha --on-chatter warn --until 30\n  hexa run examples/findings/hard_switch.ha --on-chatter slide --plot slide.svg\n\nFiles are written as FILE.PID.partial and renamed to FILE when the run ends (through a symbolic link, its target); an interrupted run keeps them as FILE.partial. A FIFO, a device and `-` (stdout; the summary then goes to stderr) are written straight through.\n\nExit codes: 0 the run reached its time limit or came to rest, 1 it stopped on an error or a detector, or its files could not be written whole, or stdout or stderr cannot be written after it, 2 the automaton or the scenario cannot be read, parsed or typed, or the command line is wrong (nothing ran), 130 interrupted (SIGINT, SIGTERM) after a whole step, with its summary and end event."
)]
pub struct RunArgs {
    /// The `.ha` file to run.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// A scenario (TOML): robot, goal, sensor, obstacles, walls, parameter overrides. A robot
    /// automaton without one runs on the embedded default, the paper's simulation I, its
    /// `[params]` included.
    #[arg(help_heading = "Inputs", long, value_name = "S.toml")]
    pub scenario: Option<PathBuf>,
    /// Override a parameter: `NAME=VALUE` (repeatable; wins over the scenario's `[params]`).
    #[arg(help_heading = "Inputs", long = "set", value_name = "NAME=VALUE", value_parser = super::parse_override)]
    pub set: Vec<Override>,
    /// The control and output step, s (default: the scenario's, else 0.01; at least 1e-9).
    #[arg(
        help_heading = "Inputs",
        long,
        value_name = "S",
        allow_negative_numbers = true
    )]
    pub dt: Option<f64>,
    /// The time limit, s (default: the scenario's duration, else 60; at least 1e-9).
    #[arg(
        help_heading = "Inputs",
        long,
        value_name = "S",
        allow_negative_numbers = true
    )]
    pub until: Option<f64>,
    /// The seed of the scenario's noise (its `[noise]` table; no effect without noise).
    #[arg(help_heading = "Inputs", long, value_name = "N")]
    pub noise_seed: Option<u64>,
    /// Write the trace as CSV, one row per step: t_s, behaviour, the robot's columns (cog_x_m,
    /// theta_rad, v_mps, …, units in the names), the variables, the names of --record; as an
    /// Arrow IPC file (Feather v2: pandas, polars, pyarrow) when the name ends in .feather,
    /// .arrow or .ipc. `-` is stdout (as for each of the run's files; the summary then goes to
    /// stderr).
    #[arg(help_heading = "Outputs", long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Record these inputs (by name or port), outputs, lets and named guards too: extra columns
    /// after the variables in the trace (a guard 0 or 1, a vec2 `NAME.x`, `NAME.y`), panels
    /// under the series plot and plots under the replay page's timeline.
    #[arg(
        help_heading = "Outputs",
        long,
        value_name = "NAME,…",
        value_delimiter = ','
    )]
    pub record: Vec<String>,
    /// Write one step's row in N to the trace (and the last row); at least 1.
    #[arg(help_heading = "Outputs", long, value_name = "N", default_value_t = 1, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub out_every: u64,
    /// Write a trace row every S seconds, a multiple of dt (and the last row): --out-every
    /// S/dt.
    #[arg(
        help_heading = "Outputs",
        long,
        value_name = "S",
        conflicts_with = "out_every",
        allow_negative_numbers = true
    )]
    pub out_dt: Option<f64>,
    /// Write the events (transitions, detector findings, the end) as JSON lines.
    #[arg(help_heading = "Outputs", long, value_name = "FILE.jsonl")]
    pub events: Option<PathBuf>,
    /// Draw the paths (reference point and CoG, coloured by behaviour) as SVG; for a closed
    /// automaton, a phase portrait of two variables (`--phase`).
    #[arg(help_heading = "Outputs", long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Draw v, ω, the reference point's speed and the distance to the goal against time as
    /// SVG, shaded by behaviour; for a closed automaton, its variables.
    #[arg(
        help_heading = "Outputs",
        long = "plot-series",
        value_name = "FILE.svg"
    )]
    pub plot_series: Option<PathBuf>,
    /// Write the replay page: one self-contained HTML file (world, path, the hexapod and its
    /// feet, the sensor, a time slider, the automaton's graph with its guards, v/ω, the names
    /// of --record; zoom, pan and keys). Robot runs.
    #[arg(help_heading = "Outputs", long, value_name = "FILE.html")]
    pub html: Option<PathBuf>,
    /// The automaton's parameter (m) drawn as each obstacle's safety circle (default: the
    /// scenario's `plot.safety_param`; none: no circles).
    #[arg(help_heading = "Outputs", long = "safety-param", value_name = "NAME")]
    pub safety_param: Option<String>,
    /// Draw the body and feet on the `--plot` at the start, after each transition and every S
    /// seconds (positive; at most 1000 snapshots over the run).
    #[arg(
        help_heading = "Outputs",
        long = "plot-body",
        value_name = "S",
        allow_negative_numbers = true
    )]
    pub plot_body: Option<f64>,
    /// The two variables of a closed automaton's `--plot` (phase portrait): `X,Y`, each a real
    /// variable or a component `p.x`, `p.y` of a vector (default: the first two).
    #[arg(help_heading = "Outputs", long, value_name = "X,Y")]
    pub phase: Option<String>,
    /// No progress bar.
    #[arg(help_heading = "Display", long)]
    pub quiet: bool,
    /// Each scenario `[params]` entry the automaton does not declare as a warning of its own,
    /// at its line (else one line names them all).
    #[arg(help_heading = "Display", long)]
    pub verbose: bool,
    /// The summary on stdout: human or JSON.
    #[arg(help_heading = "Display", long, value_enum, default_value_t = SummaryFormat::Human)]
    pub format: SummaryFormat,
    #[command(flatten)]
    pub exec: ExecArgs,
}

/// A real default as the help shows it: as messages write numbers (`1e-9`, not `0.000000001`).
fn real(x: f64) -> String {
    hexa_exec::fmt_real(x)
}

/// The executor's options as flags. Their defaults are `Options::default()`'s, shown in the
/// help; a flag given is a setting of the command line ([`ExecArgs`]).
#[derive(Debug, Args)]
#[command(next_help_heading = "Executor and detectors")]
struct ExecFlags {
    /// Jumps allowed at one instant before an `instantaneous-cycle` error (1 to 1000000).
    #[arg(long, default_value_t = Options::default().max_jumps, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_JUMPS_LIMIT)))]
    max_jumps: u32,
    /// Crossing times are located to this, s (positive, below dt).
    #[arg(long, default_value = real(Options::default().event_tol_s), allow_negative_numbers = true)]
    event_tol: f64,
    /// How far an invariant may be violated before it fails (finite, at least 0).
    #[arg(long, default_value = real(CompileOptions::default().inv_tol), allow_negative_numbers = true)]
    inv_tol: f64,
    /// What the chattering detector does.
    #[arg(long, value_enum, default_value_t = default_chatter())]
    on_chatter: ChatterAction,
    /// Switches in a row, each within the window of the last, that make chattering (at least 2).
    #[arg(long, default_value_t = Options::default().chatter.count, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(i64::from(MIN_CHATTER_COUNT)..))]
    chatter_count: u32,
    /// The chattering window, s (default: dt; positive).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    chatter_window: Option<f64>,
    /// What the Zeno detector does.
    #[arg(long, value_enum, default_value_t = Options::default().zeno.action.into())]
    on_zeno: Action,
    /// What the stall detector does (switching while no variable or input moves).
    #[arg(long, value_enum, default_value_t = Options::default().stall.action.into())]
    on_stall: Action,
    /// The stall window, s: switching over this long with nothing moving is a stall (positive).
    #[arg(long, value_name = "S", default_value = real(Options::default().stall.window_s),
          allow_negative_numbers = true)]
    stall_window: f64,
    /// The fewest switches within the window that make a stall (at least 2).
    #[arg(long, default_value_t = Options::default().stall.switches, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(i64::from(MIN_STALL_SWITCHES)..))]
    stall_switches: u32,
    /// How far a value may move, relative to its magnitude (absolute below 1), and still be
    /// standing still (at least 0).
    #[arg(long, default_value = real(Options::default().stall.tol), allow_negative_numbers = true)]
    stall_tol: f64,
}

/// The executor's options the command line gives (a flag left at its default sets nothing:
/// the scenario's `[detectors]` or hexa's default then holds), and `--inv-tol`.
#[derive(Debug, Clone)]
pub struct ExecArgs {
    /// Each flag given, as `--max-jumps` names it.
    pub given: Vec<Setting<Named>>,
    pub inv_tol: f64,
}

impl clap::FromArgMatches for ExecArgs {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<ExecArgs, clap::Error> {
        let f = ExecFlags::from_arg_matches(m)?;
        let values = [
            Named::MaxJumps(f.max_jumps),
            Named::EventTol(f.event_tol),
            Named::OnChatter(f.on_chatter.into()),
            Named::ChatterCount(f.chatter_count),
            Named::ChatterWindow(f.chatter_window),
            Named::OnZeno(f.on_zeno.into()),
            Named::OnStall(f.on_stall.into()),
            Named::StallWindow(f.stall_window),
            Named::StallSwitches(f.stall_switches),
            Named::StallTol(f.stall_tol),
        ];
        let given = values
            .into_iter()
            .filter(|n| {
                let source = m.value_source(n.key().name());
                source == Some(clap::parser::ValueSource::CommandLine)
            })
            .map(|n| Setting::command_line(n.key().flag(), n))
            .collect();
        Ok(ExecArgs {
            given,
            inv_tol: f.inv_tol,
        })
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = ExecArgs::from_arg_matches(m)?;
        Ok(())
    }
}

impl Args for ExecArgs {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        ExecFlags::augment_args(cmd)
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        ExecFlags::augment_args_for_update(cmd)
    }
}

/// The chattering detector's default action, `Options::default()`'s.
fn default_chatter() -> ChatterAction {
    match Key::OnChatter.of(&Options::default()) {
        Named::OnChatter(ChatterMode::Warn) => ChatterAction::Warn,
        Named::OnChatter(ChatterMode::Slide) => ChatterAction::Slide,
        _ => ChatterAction::Stop,
    }
}

impl From<ChatterAction> for ChatterMode {
    fn from(a: ChatterAction) -> ChatterMode {
        match a {
            ChatterAction::Warn => ChatterMode::Warn,
            ChatterAction::Stop => ChatterMode::Stop,
            ChatterAction::Slide => ChatterMode::Slide,
        }
    }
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
pub(super) fn install_interrupt_handler() -> std::io::Result<()> {
    let installed = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(i32::from(Exit::Interrupted.code()));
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
            ("--html", &self.html),
        ]
        .into_iter()
        .filter_map(|(opt, p)| p.as_deref().map(|p| (opt, p)))
        .collect()
    }
}

/// The names of `--record`, each with what it is: an input (by name or port), output, `let` or
/// named guard of `model`, each once (`hexa::probes`).
fn recorded(
    args: &RunArgs,
    model: &hexa_core::sema::model::Model,
    code: &hexa_core::ir::Compiled,
) -> anyhow::Result<Vec<(String, Probe)>> {
    hexa::probes::resolve(model, code, &args.record)
        .map_err(|e| anyhow!("--record {}: {e}", e.name))
}

/// One grid row in how many the trace writes: `--out-every`, or `--out-dt` over the step.
fn out_every(args: &RunArgs, dt_s: f64) -> anyhow::Result<u64> {
    let Some(s) = args.out_dt else {
        return Ok(args.out_every);
    };
    let n = (s / dt_s).round();
    // A multiple of dt to within a millionth of a step.
    if !(s.is_finite() && (1.0..9e15).contains(&n) && (s / dt_s - n).abs() <= 1e-6) {
        bail!(
            "--out-dt must be a multiple of the step dt = {} s (at least dt), not {}",
            hexa_exec::fmt_real(dt_s),
            hexa_exec::fmt_real(s)
        );
    }
    Ok(n as u64)
}

/// An option outside its range, in the command line's words.
/// Why the executor refused the run, as `hexa run` says it: an option by its flag.
fn setup_error(e: SetupError) -> anyhow::Error {
    match e {
        SetupError::Options(e) => option_error(e),
        SetupError::Ports(e) => anyhow!("{e}"),
    }
}

fn option_error(e: OptionError) -> anyhow::Error {
    anyhow!(
        "--{} must be {}, not {}",
        e.field.name().replace('_', "-"),
        e.expected,
        hexa_exec::fmt_real(e.value)
    )
}

/// A run refused before it started: the messages are printed on stderr, and `--format json`
/// prints this on stdout in place of the summary.
struct Refusal {
    refused: Refused,
    exit: Exit,
}

/// How `start` ended: the run ran (its summary printed), or it was refused before it started.
enum Started {
    Ran(Exit),
    Refused(Refusal),
}

/// A file that could not be read: code `io`.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct Unreadable(String);

/// The wall clock of the command and the process's CPU time at its start.
#[derive(Debug, Clone, Copy)]
struct Clock {
    started: Instant,
    cpu: Option<std::time::Duration>,
}

impl Clock {
    fn start() -> Clock {
        Clock {
            started: Instant::now(),
            cpu: super::cpu_time(),
        }
    }

    /// The command's time now: wall and CPU time since its start, and its phases, the run
    /// between `run` (its start and end).
    fn timing(&self, steps: u64, run: [Instant; 2]) -> Timing {
        let now = Instant::now();
        let secs = |a: Instant, b: Instant| b.duration_since(a).as_secs_f64();
        let phases = Phases {
            setup_s: secs(self.started, run[0]),
            run_s: secs(run[0], run[1]),
            files_s: secs(run[1], now),
        };
        let cpu_s = (super::cpu_time().zip(self.cpu))
            .map(|(now, start)| now.saturating_sub(start).as_secs_f64());
        Timing::new(steps, secs(self.started, now), cpu_s, phases)
    }
}

/// What a caller of [`run_tapped`] sees of a run: each record's time, after every observer
/// `hexa run` attaches has seen it (the allocation test counts a steady run's allocations by
/// it, with every output the command line writes).
pub trait Tap {
    fn record(&mut self, t_s: f64);
}

/// No tap: `hexa run` itself.
impl Tap for () {
    fn record(&mut self, _: f64) {}
}

/// A [`Tap`] as the last of a run's observers.
struct Tapped<'p>(&'p mut dyn Tap);

impl<S> Observer<S> for Tapped<'_> {
    fn record(&mut self, r: &hexa_exec::Record<'_, S>) {
        self.0.record(r.t_s);
    }
}

pub fn run(args: RunArgs) -> anyhow::Result<Exit> {
    run_tapped(args, &mut ())
}

/// `hexa run` with `tap` told of every record.
pub fn run_tapped(args: RunArgs, tap: &mut dyn Tap) -> anyhow::Result<Exit> {
    let clock = Clock::start();
    let refusal = match start(&args, clock, tap) {
        Ok(Started::Ran(exit)) => return Ok(exit),
        Ok(Started::Refused(r)) => r,
        // An error after the run is the run's; one before it refuses the run.
        Err(e) if e.is::<AfterWork>() || super::is_broken_pipe(&e) => return Err(e),
        Err(e) if args.format == SummaryFormat::Json => {
            eoutln!("error: {e:#}")?;
            let io = e
                .chain()
                .any(|c| c.is::<Unreadable>() || c.is::<std::io::Error>());
            Refusal {
                refused: Refused {
                    code: if io { Code::Io } else { Code::Options },
                    message: format!("{e:#}"),
                    diagnostics: Vec::new(),
                },
                exit: Exit::BadInput,
            }
        }
        Err(e) => return Err(e),
    };
    if args.format == SummaryFormat::Json {
        out!("{}", hexa_diag::json::line(&refusal.refused))?;
    }
    Ok(refusal.exit)
}

/// The run, or why it did not start (the messages printed).
fn start(args: &RunArgs, clock: Clock, tap: &mut dyn Tap) -> anyhow::Result<Started> {
    // The outputs must be distinct files, and none an input, before anything is read or written.
    let mut inputs = vec![("automaton", args.file.as_path())];
    if let Some(s) = &args.scenario {
        inputs.push(("scenario", s.as_path()));
    }
    super::output::check_distinct(&args.outputs(), &inputs)?;
    let inv_tol = args.exec.inv_tol;
    if !(inv_tol.is_finite() && inv_tol >= 0.0) {
        bail!(
            "--inv-tol must be a finite number, at least 0, not {}",
            hexa_exec::fmt_real(inv_tol)
        );
    }
    let name = args.file.display().to_string();
    let src = super::read_source(&args.file).map_err(Unreadable)?;
    let scenario_name = args.scenario.as_ref().map(|p| p.display().to_string());
    let scenario_text = match &args.scenario {
        Some(path) => Some(super::read_scenario(path).map_err(Unreadable)?),
        None => None,
    };
    let sources = Sources {
        automaton: (&name, &src),
        scenario: scenario_name.as_deref().zip(scenario_text.as_deref()),
        verbose: args.verbose,
    };
    let how = Render::Human { color: color() };

    // The run's configuration: scenario (or the embedded one), dt, time limit, the executor's
    // options, parameters.
    let request = Request {
        automaton: &src,
        scenario: scenario_text.as_deref(),
        default_world: true,
        dt: args.dt.map(|dt| Setting::command_line("--dt", dt)),
        until: args
            .until
            .map(|until| Setting::command_line("--until", until)),
        exec: args.exec.given.clone(),
        set: &args.set,
        noise_seed: args.noise_seed,
        safety_param_given: args.safety_param.is_some(),
    };
    let config = match Config::resolve(&request) {
        Ok(c) => c,
        Err(e) => {
            eout!("{}", super::render_error(&sources, &e, how))?;
            let code = match &e {
                ConfigError::Scenario { .. } => Code::Scenario,
                ConfigError::Setting { origin, .. } => match origin {
                    Origin::Scenario { .. } => Code::Scenario,
                    _ => Code::Options,
                },
            };
            return Ok(Started::Refused(Refusal {
                refused: Refused {
                    code,
                    message: e.to_string(),
                    diagnostics: vec![super::error_record(&sources, &e)],
                },
                exit: Exit::BadInput,
            }));
        }
    };
    let shown = sources.render(&config, &config.loaded.diagnostics, how, |d| {
        d.is_error() || !args.quiet
    });
    eout!("{shown}")?;
    let outcome = config.outcome(false);
    let Some(model) = config
        .model()
        .filter(|_| outcome == hexa_core::Outcome::Clean)
    else {
        eoutln!("error: `{name}` has errors; it cannot run")?;
        let errors = |d: &Diagnostic| d.is_error();
        let first = (config.problems.iter().map(|l| &l.diagnostic))
            .chain(&config.loaded.diagnostics)
            .find(|d| d.is_error());
        return Ok(Started::Refused(Refusal {
            refused: Refused {
                code: first.map_or(Code::Options, |d| d.code),
                message: format!("`{name}` has errors; it cannot run"),
                diagnostics: sources.records(&config, &config.loaded.diagnostics, errors),
            },
            exit: Exit::from(outcome).max(Exit::Findings),
        }));
    };

    let code = compile(
        model,
        CompileOptions {
            inv_tol,
            ..CompileOptions::default()
        },
    );
    let options = config.options();
    let safety = safety_distance(args, &config, model)?;
    if let Some(every) = args.plot_body {
        if !(every.is_finite() && every > 0.0 && options.until_s / every <= 1000.0) {
            bail!(
                "--plot-body must be a positive number of seconds, at least the time limit / 1000 ({}), not {}",
                hexa_exec::fmt_real(options.until_s / 1000.0),
                hexa_exec::fmt_real(every)
            );
        }
    }
    let recorded = recorded(args, model, &code)?;
    let (dt, until) = (options.dt_s, options.until_s);
    let times = (dt, until, out_every(args, dt)?);
    if options.steps() > MANY_STEPS {
        eoutln!(
            "warning: this run takes {:.1e} steps (until {until} s / dt {dt} s); it may not end \
             for a long time (--until and --dt set them)",
            options.steps()
        )?;
    }

    // The run starts (plant, initial state) before any file is created: a run that cannot start
    // leaves nothing behind. From the run on, the work is done: the files are drawn and put in
    // place, and an error after that is one after the work (`finish`).
    let (summary, mut obs, stats, ran) = match config.robot_scenario() {
        Some(s) => {
            let (mut plant, state) = match hexa_sim::prepare(s, dt) {
                Ok(p) => p,
                Err(e) => return start_error(&sources, &config, &e),
            };
            plant.noise = config.noise.value;
            let ex = Executor::new(model, &code, &plant, state, options).map_err(setup_error)?;
            if args.phase.is_some() {
                eoutln!(
                    "note: `{}` drives the robot; --phase is for closed automata (its --plot draws the paths)",
                    model.name
                )?;
            }
            install_interrupt_handler()?;
            let columns = hexa_exec::trace::Columns::names(&plant);
            let mut obs =
                RunObserver::create(args, model, &code, &src, times, (Some(columns), &recorded))?;
            let mut stats = StatsObserver::new(&plant);
            let parts = TrackParts {
                paths: obs.plot.is_some(),
                series: obs.series.is_some(),
                snapshot_every_s: args.plot_body.filter(|_| obs.plot.is_some()),
            };
            let mut tracks = Tracks::new(&plant, parts).recording(model, &recorded);
            let mut replay = obs
                .html
                .is_some()
                .then(|| ReplayTracks::new(&plant, until).recording(model, &recorded));
            let mut rows = RobotRows {
                obs: &mut obs,
                plant: &plant,
            };
            let started = Instant::now();
            let mut tapped = Tapped(tap);
            let summary = ex.run(&mut (
                &mut rows,
                (&mut stats, (&mut tracks, (&mut replay, &mut tapped))),
            ));
            let ran = [started, Instant::now()];
            tracks.finish();
            obs.draw(model, s, &tracks, safety.clone());
            if let Some(replay) = &mut replay {
                replay.finish();
                obs.draw_replay(model, s, &plant, replay, safety);
            }
            (summary, obs, Some((stats.stats, s.goal_radius_m)), ran)
        }
        None => {
            let ex = Executor::new(model, &code, &NoPlant, (), options).map_err(setup_error)?;
            let mut vars = VariableTracks::new(model, &code, &recorded);
            let phase = match &args.phase {
                Some(spec) => Some(
                    vars.phase(spec)
                        .map_err(|e| anyhow!("--phase {spec}: {e}"))?,
                ),
                None => vars.default_phase(),
            };
            if args.plot.is_some() && phase.is_none() {
                bail!(
                    "--plot of `{}` draws a phase portrait of two variables, and it has fewer than two real ones",
                    model.name
                );
            }
            for (opt, given) in [
                ("--html", args.html.is_some()),
                ("--plot-body", args.plot_body.is_some()),
            ] {
                if given {
                    eoutln!(
                        "note: `{}` drives no robot; {opt} is for robot runs",
                        model.name
                    )?;
                }
            }
            install_interrupt_handler()?;
            let mut obs = RunObserver::create(args, model, &code, &src, times, (None, &recorded))?;
            vars.draw(obs.series.is_some(), phase.filter(|_| obs.plot.is_some()));
            let started = Instant::now();
            let summary = {
                let mut all = (&mut obs, (&mut vars, Tapped(tap)));
                ex.run(&mut all)
            };
            let ran = [started, Instant::now()];
            vars.finish();
            obs.draw_closed(model, &vars);
            (summary, obs, None, ran)
        }
    };
    let interrupted = summary.end == End::Interrupted;
    let undefined = obs.undefined();
    let written = obs.finish(&summary, interrupted);
    if let Some((k, t_s)) = undefined {
        eoutln!(
            "warning: --record {}: it has no finite value at t = {} s (its columns hold NaN where it has none)",
            recorded[k].0,
            hexa_exec::fmt_real(t_s)
        )?;
    }
    // The files are closed: the command's time is taken now.
    let timing = clock.timing(summary.steps, ran);
    let mut report = RunReport::new(model, &summary, &obs.sequence, &obs.findings.found);
    if let Some((st, goal_radius)) = &stats {
        report = report.with_robot(st, *goal_radius);
    }
    let report = report.with_config(&config).with_timing(timing);
    let kept = match &written {
        Ok(files) if !files.is_empty() => {
            let names: Vec<String> = files
                .iter()
                .map(|p| format!("`{}`", p.path.display()))
                .collect();
            format!("the run ended; its files are written: {}", names.join(", "))
        }
        Ok(_) => "the run ended; it wrote no file".to_string(),
        Err(_) => "the run ended; its files could not be written whole".to_string(),
    };
    finish(args, &report, written, Exit::of_run(&summary.end))
        .map(Started::Ran)
        .map_err(|e| AfterWork::wrap(e, kept))
}

/// The run is over: prints its summary (on stdout, or on stderr where an output is stdout)
/// and what became of its files; a run whose files are not whole failed.
fn finish(
    args: &RunArgs,
    report: &RunReport,
    written: anyhow::Result<Vec<Placed>>,
    exit: Exit,
) -> anyhow::Result<Exit> {
    let interrupted = exit == Exit::Interrupted;
    let summary = match args.format {
        SummaryFormat::Human => report::text(report),
        SummaryFormat::Json => hexa_diag::json::line(report),
    };
    let on_stdout = args
        .outputs()
        .iter()
        .any(|(_, p)| super::output::is_stdout(p));
    if on_stdout {
        eout!("{summary}")?;
    } else {
        out!("{summary}")?;
    }
    match written {
        Ok(kept) => {
            let names = |streamed: bool| -> Vec<String> {
                kept.iter()
                    .filter(|p| p.streamed == streamed)
                    .map(|p| format!("`{}`", p.path.display()))
                    .collect()
            };
            let (files, streams) = (names(false), names(true));
            if interrupted && !files.is_empty() {
                eoutln!(
                    "note: interrupted; the files are kept as {}",
                    files.join(", ")
                )?;
            }
            if interrupted && !streams.is_empty() {
                eoutln!(
                    "note: interrupted; {} got the rows up to the interruption (written straight through, nothing to rename)",
                    streams.join(", ")
                )?;
            }
            Ok(exit)
        }
        // The run ended, but the files it was to leave are not whole: a run that failed.
        Err(e) => {
            eoutln!("error: {e:#}")?;
            Ok(exit.max(Exit::RunFailed))
        }
    }
}

/// The safety distance the plots draw: the parameter `--safety-param` names, else the one the
/// scenario's `plot.safety_param` names (where the automaton has it), with its label.
fn safety_distance(
    args: &RunArgs,
    config: &Config,
    model: &hexa_core::sema::model::Model,
) -> anyhow::Result<Option<(f64, String)>> {
    use hexa_sim::stats::safety_circle;
    if let Some(name) = &args.safety_param {
        let Some(circle) = safety_circle(model, name) else {
            let names: Vec<String> = model
                .params
                .iter()
                .filter(|p| p.ty == hexa_syntax::ast::Type::Real)
                .map(|p| format!("`{}`", p.name))
                .collect();
            let have = if names.is_empty() {
                "it has no real parameters".to_string()
            } else {
                format!("its real parameters: {}", names.join(", "))
            };
            bail!(
                "--safety-param {name}: `{}` has no real parameter `{name}` ({have})",
                model.name
            );
        };
        return Ok(Some(circle));
    }
    let from_scenario = config
        .robot_scenario()
        .and_then(|s| s.plot.safety_param.as_deref());
    Ok(from_scenario.and_then(|name| safety_circle(model, name)))
}

/// A robot run that cannot start: the robot the scenario describes, or a step too long for its
/// gait (shown where the step was set).
fn start_error(sources: &Sources, config: &Config, e: &StartError) -> anyhow::Result<Started> {
    let mut r = Refused {
        code: Code::Options,
        message: e.to_string(),
        diagnostics: Vec::new(),
    };
    match (e, &config.dt.origin) {
        (StartError::Step { .. }, Origin::CommandLine(flag)) => eoutln!(
            "error: {flag} {}: {e}",
            hexa_exec::fmt_real(config.dt.value)
        )?,
        (StartError::Step { .. }, Origin::Scenario { span, .. }) => {
            let span = hexa_syntax::ast::Span::new(span.start, span.end);
            let d = hexa_diag::Diagnostic::error(hexa_diag::Code::Scenario, span, e.to_string());
            eout!(
                "{}",
                sources.render_one(&d, config, Render::Human { color: color() })
            )?;
            r.code = Code::Scenario;
            r.diagnostics = vec![sources.scenario_record(&d, config)];
        }
        (StartError::Robot { .. }, _) => {
            eoutln!("error: {e}")?;
            r.code = Code::Scenario;
        }
        _ => eoutln!("error: {e}")?,
    }
    Ok(Started::Refused(Refusal {
        refused: r,
        exit: Exit::BadInput,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Run {
        #[command(flatten)]
        run: RunArgs,
    }

    fn given(args: &[&str]) -> Vec<Setting<Named>> {
        let argv = ["hexa", "f.ha"].iter().chain(args);
        Run::try_parse_from(argv).unwrap().run.exec.given
    }

    #[test]
    fn a_flag_given_is_a_setting_of_the_command_line_even_at_its_default() {
        assert!(given(&[]).is_empty(), "the defaults set nothing");
        let every = [
            "--max-jumps=64",
            "--event-tol=1e-9",
            "--on-chatter=stop",
            "--chatter-count=50",
            "--chatter-window=0.01",
            "--on-zeno=stop",
            "--on-stall=stop",
            "--stall-window=10",
            "--stall-switches=10",
            "--stall-tol=1e-6",
        ];
        let settings = given(&every);
        let keys: Vec<Key> = settings.iter().map(|s| s.value.key()).collect();
        assert_eq!(keys, Key::ALL);
        for (s, flag) in settings.iter().zip(every) {
            let flag = &flag[..flag.find('=').unwrap()];
            assert_eq!(s.origin, Origin::CommandLine(flag.into()));
            if s.value.key() != Key::ChatterWindow {
                assert_eq!(s.value, s.value.key().of(&Options::default()), "{flag}");
            }
        }
        let slide = given(&["--on-chatter", "slide"]);
        assert_eq!(slide[0].value, Named::OnChatter(ChatterMode::Slide));
    }
}
