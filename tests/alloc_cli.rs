//! "A step does no allocation" for a run with its trace as `hexa run --out` writes it
//! (`cli::trace`), counted on the run's thread, where the rows are taken; the writer thread
//! formats them. Its own binary (the counting allocator is one per binary; `counting`), apart
//! from `alloc.rs`, which uses the library's facade alone. (Making a block anew at each send,
//! instead of reusing those the writer sends back, makes the test fail.)

mod counting;

use counting::{on_embedded_sim1, Count};
use hexa::exec::trace::Columns;
use hexa::exec::{Executor, Observer, Record};
use hexa::sim::{PlantState, RobotPlant};
use hexa::{compile, CompileOptions};
use hexa_cli::output::Output;
use hexa_cli::trace::{Format, Trace};

/// `hexa run --out`'s trace (`cli::trace`), as the run's observer drives it: each row copied
/// into a block, full blocks sent to the writer thread, which sends them back.
struct Traced<'p> {
    trace: Trace,
    plant: &'p RobotPlant,
}

impl Observer<PlantState> for Traced<'_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        if self.trace.row(r, self.plant) {
            self.trace.send(false);
        }
    }
}

#[test]
fn a_traced_robot_runs_steps_allocate_nothing_on_its_thread_after_the_start() {
    traced_run_allocates_nothing("trace.csv");
}

#[test]
fn a_robot_run_traced_as_an_arrow_file_allocates_nothing_on_its_thread_after_the_start() {
    traced_run_allocates_nothing("trace.feather");
}

/// The long runs count every thread's allocations: no other test of this binary runs with them.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn traced_run_allocates_nothing(name: &str) {
    let _serial = serial();
    // navigation.ha on the embedded simulation I with its trace, as `hexa run --out` writes it:
    // the formatting is on the writer thread (not counted); the run's thread only fills and
    // sends blocks it gets back.
    let config = on_embedded_sim1("automata/navigation.ha");
    let (model, scenario) = (config.model().unwrap(), config.robot_scenario().unwrap());
    let code = compile(model, CompileOptions::default());
    let options = config.options();
    let (plant, state) = hexa::sim::prepare(scenario, options.dt_s).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    let output = (Output::create(&path).unwrap(), Format::of(&path));
    let trace = Trace::new(output, model, &code, (options.dt_s, 1), plant.names(), &[]).unwrap();
    let mut traced = Traced {
        trace,
        plant: &plant,
    };
    let mut count = Count::default();
    let ex = Executor::new(model, &code, &plant, state, options).unwrap();
    let summary = ex.run(&mut (&mut count, &mut traced));
    let (output, error) = traced.trace.finish();
    assert_eq!(error, None);
    let written = output.unwrap().commit().unwrap().path;
    let bytes = std::fs::read(&written).unwrap();
    if output_is_csv(name) {
        // Every row is in the file, after the header.
        let text = String::from_utf8(bytes).unwrap();
        assert_eq!(text.lines().count() as u64, summary.steps + 2);
    } else {
        assert!(bytes.starts_with(b"ARROW1") && bytes.ends_with(b"ARROW1"));
    }
    assert_eq!(count.rows, summary.steps + 1);
    assert_eq!(
        count.moved, 0,
        "allocations in {} of {} steps, the first at t = {:?} s",
        count.moved, summary.steps, count.moved_at_s
    );
}

fn output_is_csv(name: &str) -> bool {
    name.ends_with(".csv")
}

/// The allocations of every thread (the run's, the trace's writer, the events') at the records
/// where a steady run's windows start and end: the first record at or after each mark, s.
struct Windows {
    marks_s: [f64; 3],
    at: [Option<u64>; 3],
    records: u64,
    last: u64,
    /// The first records after the first mark whose step allocated: when, s, and how many.
    moved: [(f64, u64); 8],
    moves: usize,
}

impl hexa_cli::run::Tap for Windows {
    fn record(&mut self, t_s: f64) {
        self.records += 1;
        let now = counting::all_allocations();
        if self.at[0].is_some() && now != self.last && self.moves < self.moved.len() {
            self.moved[self.moves] = (t_s, now - self.last);
            self.moves += 1;
        }
        self.last = now;
        for (mark, at) in self.marks_s.iter().zip(&mut self.at) {
            if t_s >= *mark && at.is_none() {
                *at = Some(counting::all_allocations());
            }
        }
    }
}

#[derive(clap::Parser)]
struct Command {
    #[command(flatten)]
    run: hexa_cli::run::RunArgs,
}

/// The most allocations in a window of a steady run: the bounded buffers' growth. Each of the
/// plots' buffers (`plot::stream`: the two paths' points and behaviours, the series' times,
/// behaviours and four values) doubles at a power of two of rows up to its bound, 12
/// allocations at once, and the replay page's frames at a power of two of frames up to theirs;
/// nothing else allocates, so that a window twice as long allocates no more.
const BUFFERS_GROWTH: u64 = 32;

/// A long robot run (20,000 steps: simulation I's automaton on the wall's end, 200 s at
/// 0.01 s) as `hexa run` makes it, with every output it writes — the trace (`out`), the events,
/// both plots and the replay page — and its detectors: after the first 50 s (the events of the
/// approach written), the next 50 s (5,000 steps) and the 100 s after them (10,000 steps, a
/// record batch of an Arrow file among them) allocate, on every thread, no more than the plots'
/// buffers' growth ([`BUFFERS_GROWTH`]), the longer window no more than the shorter: a step, a
/// block of the trace, a batch and an event allocate nothing.
fn a_long_run_with_every_output_allocates_only_its_buffers_growth_when_steady(out: &str) {
    use clap::Parser;
    let _serial = serial();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str| dir.path().join(name).display().to_string();
    let args = [
        "hexa".to_string(),
        format!("{root}/automata/navigation.ha"),
        "--scenario".into(),
        format!("{root}/examples/scenarios/wall_end.toml"),
        "--until".into(),
        "200".into(),
        "--quiet".into(),
        "--out".into(),
        file(out),
        "--events".into(),
        file("events.jsonl"),
        "--plot".into(),
        file("plot.svg"),
        "--plot-series".into(),
        file("series.svg"),
        "--html".into(),
        file("replay.html"),
    ];
    let args = Command::try_parse_from(args).unwrap().run;
    let mut windows = Windows {
        marks_s: [50.0, 100.0, 200.0],
        at: [None; 3],
        records: 0,
        last: 0,
        moved: [(0.0, 0); 8],
        moves: 0,
    };
    let exit = hexa_cli::run::run_tapped(args, &mut windows).unwrap();
    assert_eq!(exit, hexa_cli::Exit::Clean);
    assert!(windows.records > 20_000, "{} records", windows.records);
    let [Some(a), Some(b), Some(c)] = windows.at else {
        panic!("the run ended before 200 s: {:?}", windows.at);
    };
    let (first, second) = (b - a, c - b);
    assert!(
        first <= BUFFERS_GROWTH && second <= first,
        "{first} allocations from 50 s to 100 s, {second} from 100 s to 200 s; the first steps \
         that allocated (s, allocations): {:?}",
        &windows.moved[..windows.moves]
    );
    for name in [out, "events.jsonl", "plot.svg", "series.svg", "replay.html"] {
        assert!(
            dir.path().join(name).metadata().unwrap().len() > 0,
            "{name}"
        );
    }
}

#[test]
fn a_long_run_written_as_csv_with_every_output_allocates_only_its_buffers_growth_when_steady() {
    a_long_run_with_every_output_allocates_only_its_buffers_growth_when_steady("trace.csv");
}

#[test]
fn a_long_run_written_as_arrow_with_every_output_allocates_only_its_buffers_growth_when_steady() {
    a_long_run_with_every_output_allocates_only_its_buffers_growth_when_steady("trace.feather");
}
