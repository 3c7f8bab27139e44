//! Benchmarks of the compiler's code and the executor.
//!
//! 1. `navigation_step`: the compiled navigation automaton, one step (the current behaviour's
//!    guards in file order, then its output) on inputs recorded from a run of simulation I, against
//!    `navigation_step_native`, a hand-written Rust function computing the same guards and outputs
//!    on the same recorded inputs (and checked against it at every one). Each sample is one
//!    pass over the recorded steps. The ratio of the two is the interpreter's overhead.
//! 2. `sim1`: the whole of simulation I with the hexapod (sense, automaton, Eq. 27, stepper),
//!    the plant built in each iteration. `sim1_untraced` is the same run with the plant built
//!    once, against `sim1_trace`, which also writes its trace (`hexa run --out`'s rows, into a
//!    buffer emptied at 64 KiB as the CLI's is): the ratio is what `--out` costs; and the same
//!    pair as `hexa run` runs them, with the run's statistics (`sim1_stats`, `sim1_stats_trace`).
//!    Those two format the rows on the run's thread (`exec::trace::Csv`); `sim1_trace_threaded`
//!    and `sim1_stats_trace_threaded` write the trace as `hexa run --out` does (`cli::trace`:
//!    the rows copied into blocks, formatted by a writer thread and written to a file in the
//!    temporary directory, the thread started and joined and the file put in place in each
//!    iteration; its removal after, which no run does, is not timed), and
//!    `sim1_trace_threaded_feather` the same as an Arrow IPC file (`--out FILE.feather`). On a
//!    machine whose other cores are busy, the writer competes with the run for a core. Whole
//!    processes' CPU time: `benches/trace.sh`.
//!
//! Run with `cargo bench --bench exec`.

use divan::{black_box, Bencher};
use hexa::config::{Config, Request};
use hexa::exec::trace::{Columns, Csv};
use hexa::exec::Executor;
use hexa::exec::{Discard, Observer, Record};
use hexa::sim::stats::StatsObserver;
use hexa::sim::{prepare, run_scenario, PlantState, RobotPlant};
use hexa_cli::output::Output;
use hexa_cli::trace::{Format, Trace};
use hexa_core::ir::{compile, CompileOptions, Compiled};
use hexa_core::sema::model::Model;
use std::path::PathBuf;

fn main() {
    divan::main();
}

fn navigation() -> (Model, Compiled) {
    let model = sim1_config().model().unwrap().clone();
    let code = compile(&model, CompileOptions::default());
    (model, code)
}

/// navigation.ha in the embedded simulation I, as `hexa run automata/navigation.ha` resolves it.
fn sim1_config() -> Config {
    config_of("automata/navigation.ha")
}

/// The automaton at `rel` (relative to the repository) in the embedded simulation I.
fn config_of(rel: &str) -> Config {
    let src = std::fs::read_to_string(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    Config::resolve(&Request {
        automaton: &src,
        default_world: true,
        ..Request::default()
    })
    .unwrap()
}

/// The state part of the frame and the behaviour at every step of simulation I.
struct Recorder(Vec<(Vec<f64>, usize)>);

impl Observer<PlantState> for Recorder {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        self.0.push((r.state_slots().to_vec(), r.behaviour.index()));
    }
}

fn recorded() -> (Model, Compiled, Vec<(Vec<f64>, usize)>) {
    let (model, code) = navigation();
    let config = sim1_config();
    let options = config.options();
    let s = config.robot_scenario().unwrap();
    let mut rec = Recorder(Vec::new());
    run_scenario(&model, &code, s, options, &mut rec).unwrap();
    (model, code, rec.0)
}

/// The states simulation I records (its 3,277 steps of 10 ms, and the start): a sample of the two
/// navigation-step benches runs each once, so that every sample times the same mix of states
/// (with samples of a few hundred steps, the medians of the two sides came from different parts
/// of the run, and the hand-written side's alone varied by a factor of two).
const SIM1_STEPS: u32 = 3278;

#[divan::bench(sample_size = SIM1_STEPS)]
fn navigation_step(bencher: Bencher) {
    let (_, code, steps) = recorded();
    assert_eq!(steps.len(), SIM1_STEPS as usize, "simulation I's steps");
    let mut frame = code.frame();
    let n = code.layout.state_len as usize;
    let mut i = 0;
    bencher.bench_local(|| {
        let (state, b) = &steps[i];
        i = (i + 1) % steps.len();
        frame[..n].copy_from_slice(state);
        let cb = &code.behaviours[*b];
        cb.step.run_loaded(&mut frame).unwrap();
        black_box(frame[cb.fired as usize]);
        black_box(&frame);
    });
}

/// The inputs of navigation.ha, read from the recorded frame by the layout's slots.
struct In {
    p: [f64; 2],
    goal: [f64; 2],
    obstacle: [f64; 2],
    sensed: bool,
    /// entry(norm(e_ga)).
    entry: f64,
    /// Time in the behaviour, s.
    dwell: f64,
}

/// navigation.ha by hand: the first enabled edge (by its index among the behaviour's edges), or
/// the output. Parameters as in the file.
#[inline(never)]
fn native(b: usize, x: &In) -> (i32, [f64; 2]) {
    let (v0, zeta, c, eps, lambda, d_o, delta, arrive, settle) =
        (0.05, 10000.0, 0.5, 10.0, 1.0, 0.2, 0.01, 0.01, 0.5);
    let e_ga = [x.goal[0] - x.p[0], x.goal[1] - x.p[1]];
    let e_oa = [x.obstacle[0] - x.p[0], x.obstacle[1] - x.p[1]];
    let n_ga = e_ga[0].hypot(e_ga[1]);
    let n_oa = e_oa[0].hypot(e_oa[1]);
    let k_ga = v0 * (1.0 - (-zeta * n_ga * n_ga).exp()) / n_ga;
    let u_ga = [k_ga * e_ga[0], k_ga * e_ga[1]];
    let k_oa = -(c / (n_oa * n_oa + eps)) / n_oa;
    let u_oa = [k_oa * e_oa[0], k_oa * e_oa[1]];
    let u_cw = [lambda * u_oa[1], -lambda * u_oa[0]];
    let u_ccw = [-lambda * u_oa[1], lambda * u_oa[0]];
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let at_goal = n_ga < arrive;
    let on_boundary = x.sensed && (n_oa - d_o).abs() < delta;
    let too_close = x.sensed && n_oa < d_o - delta;
    let blocked = dot(u_oa, u_ga) <= 0.0;
    let progress = n_ga < x.entry;
    let clear_shot = dot(u_oa, u_ga) > 0.0;
    let guards: [bool; 4] = match b {
        0 => [
            at_goal,
            on_boundary && blocked && dot(u_cw, u_ga) > 0.0,
            on_boundary && blocked && dot(u_cw, u_ga) <= 0.0,
            too_close,
        ],
        1 => [
            at_goal,
            on_boundary && dot(u_cw, u_ga) > 0.0,
            on_boundary,
            false,
        ],
        2 | 3 => {
            let settled = x.dwell >= settle;
            [
                at_goal,
                progress && clear_shot && settled,
                too_close && settled,
                false,
            ]
        }
        _ => [false; 4],
    };
    if let Some(k) = guards.iter().position(|g| *g) {
        return (k as i32, [0.0; 2]);
    }
    let out = match b {
        0 => u_ga,
        1 => u_oa,
        2 => u_cw,
        3 => u_ccw,
        _ => [0.0, 0.0],
    };
    (-1, out)
}

#[divan::bench(sample_size = SIM1_STEPS)]
fn navigation_step_native(bencher: Bencher) {
    let (model, code, steps) = recorded();
    assert_eq!(steps.len(), SIM1_STEPS as usize, "simulation I's steps");
    let slot = |name: &str| {
        code.layout.input[model.inputs.iter().position(|i| i.name == name).unwrap()] as usize
    };
    let (sp, sg, so, ss) = (slot("p"), slot("goal"), slot("obstacle"), slot("sensed"));
    let se = code.layout.entry[0] as usize;
    let sd = code.layout.dwell as usize;
    let inputs: Vec<(In, usize)> = steps
        .iter()
        .map(|(f, b)| {
            (
                In {
                    p: [f[sp], f[sp + 1]],
                    goal: [f[sg], f[sg + 1]],
                    obstacle: [f[so], f[so + 1]],
                    sensed: f[ss] != 0.0,
                    entry: f[se],
                    dwell: f[sd],
                },
                *b,
            )
        })
        .collect();
    // What is timed computes what the compiled step does, at every recorded step: the same
    // edge, and where none fires the same velocity (to 1e-15 m/s: the two orders of the same
    // operations differ by roundings).
    let mut frame = code.frame();
    let n = code.layout.state_len as usize;
    for ((f, b), (x, _)) in steps.iter().zip(&inputs) {
        frame[..n].copy_from_slice(f);
        let cb = &code.behaviours[*b];
        cb.step.run_loaded(&mut frame).unwrap();
        let (k, out) = native(*b, x);
        assert_eq!(frame[cb.fired as usize], f64::from(k), "behaviour {b}");
        if k < 0 {
            let o = cb.step_outputs[0].slot as usize;
            for (j, v) in out.iter().enumerate() {
                assert!((frame[o + j] - v).abs() <= 1e-15, "behaviour {b}: {v}");
            }
        }
    }
    let mut i = 0;
    bencher.bench_local(|| {
        let (x, b) = &inputs[i];
        i = (i + 1) % inputs.len();
        black_box(native(black_box(*b), black_box(x)));
    });
}

/// The whole of simulation I with the hexapod: about 3,300 steps of 10 ms.
#[divan::bench(sample_count = 10)]
fn sim1(bencher: Bencher) {
    let (model, code) = navigation();
    let config = sim1_config();
    let options = config.options();
    let s = config.robot_scenario().unwrap();
    bencher.bench_local(|| {
        let (_, summary) = run_scenario(&model, &code, s, options, &mut Discard).unwrap();
        black_box(summary.steps)
    });
}

#[divan::bench(sample_count = 5, args = ["stop", "warn", "slide"])]
fn hard_switch(bencher: Bencher, action: &str) {
    let config = config_of("examples/findings/hard_switch.ha");
    let model = config.model().unwrap().clone();
    let code = compile(&model, CompileOptions::default());
    let mut options = config.options();
    match action {
        "warn" => options.chatter.action = hexa::exec::DetectorAction::Warn,
        "slide" => options.chatter.slide = true,
        _ => {}
    }
    let s = config.robot_scenario().unwrap();
    bencher.bench_local(|| {
        let (_, summary) = run_scenario(&model, &code, s, options, &mut Discard).unwrap();
        black_box(summary.steps)
    });
}

/// The trace's rows of a robot run into a buffer, emptied at 64 KiB as `hexa run` sends it to
/// its file.
struct TraceRows<'a> {
    csv: Csv,
    plant: &'a RobotPlant,
    text: Vec<u8>,
    bytes: usize,
}

impl Observer<PlantState> for TraceRows<'_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        self.csv.row(r, self.plant, &mut self.text);
        if self.text.len() >= 64 * 1024 {
            self.bytes += self.text.len();
            self.text.clear();
        }
    }
}

/// `sim1` with the plant built once, outside the timing, as in the three below: the baseline
/// of `sim1_trace`.
#[divan::bench(sample_count = 10)]
fn sim1_untraced(bencher: Bencher) {
    sim1_observed(bencher, false, false);
}

/// `sim1` writing its trace, every row.
#[divan::bench(sample_count = 10)]
fn sim1_trace(bencher: Bencher) {
    sim1_observed(bencher, true, false);
}

/// `sim1` as `hexa run` runs it without `--out`: with the run's statistics.
#[divan::bench(sample_count = 10)]
fn sim1_stats(bencher: Bencher) {
    sim1_observed(bencher, false, true);
}

/// `sim1` as `hexa run --out` runs it: the statistics and the trace.
#[divan::bench(sample_count = 10)]
fn sim1_stats_trace(bencher: Bencher) {
    sim1_observed(bencher, true, true);
}

fn sim1_observed(bencher: Bencher, trace: bool, stats: bool) {
    let (model, code) = navigation();
    let config = sim1_config();
    let options = config.options();
    let s = config.robot_scenario().unwrap();
    let (plant, state) = prepare(s, options.dt_s).unwrap();
    bencher.bench_local(|| {
        let mut rows = trace.then(|| TraceRows {
            csv: Csv::new(&model, &code, options.dt_s, 1, plant.names()),
            plant: &plant,
            text: Vec::with_capacity(64 * 1024 + 4096),
            bytes: 0,
        });
        let mut statistics = stats.then(|| StatsObserver::new(&plant));
        let ex = Executor::new(&model, &code, &plant, state, options).unwrap();
        let summary = ex.run(&mut (&mut rows, &mut statistics));
        let bytes = rows.map_or(0, |r| r.bytes + r.text.len());
        black_box((summary.steps, bytes, statistics.map(|s| s.stats)))
    });
}

/// `hexa run --out`'s trace (`cli::trace`) as the run's observer drives it: each row copied into
/// a block, a full block sent to the writer thread.
struct Threaded<'p> {
    trace: Trace,
    plant: &'p RobotPlant,
}

impl Observer<PlantState> for Threaded<'_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        if self.trace.row(r, self.plant) {
            self.trace.send(false);
        }
    }
}

/// `sim1_trace` as `hexa run --out` writes it: the writer thread, the file.
#[divan::bench(sample_count = 10)]
fn sim1_trace_threaded(bencher: Bencher) {
    sim1_threaded(bencher, false);
}

/// `sim1_stats_trace` as `hexa run --out` writes it: the writer thread, the file.
#[divan::bench(sample_count = 10)]
fn sim1_stats_trace_threaded(bencher: Bencher) {
    sim1_threaded(bencher, true);
}

/// A trace a bench put in place, removed when dropped: divan drops what a bench returns after
/// timing it.
struct Written(PathBuf);

impl Drop for Written {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn sim1_threaded(bencher: Bencher, stats: bool) {
    sim1_threaded_as(bencher, stats, "csv");
}

/// `sim1_trace_threaded` writing an Arrow IPC file (`--out FILE.feather`).
#[divan::bench(sample_count = 10)]
fn sim1_trace_threaded_feather(bencher: Bencher) {
    sim1_threaded_as(bencher, false, "feather");
}

fn sim1_threaded_as(bencher: Bencher, stats: bool, extension: &str) {
    let (model, code) = navigation();
    let config = sim1_config();
    let options = config.options();
    let s = config.robot_scenario().unwrap();
    let (plant, state) = prepare(s, options.dt_s).unwrap();
    let mut iteration = 0;
    bencher.bench_local(|| {
        // A path of its own, so that putting it in place removes no earlier file.
        iteration += 1;
        let name = format!("hexa-bench-{}-{iteration}.{extension}", std::process::id());
        let path = std::env::temp_dir().join(name);
        let output = (Output::create(&path).unwrap(), Format::of(&path));
        let trace =
            Trace::new(output, &model, &code, (options.dt_s, 1), plant.names(), &[]).unwrap();
        let mut rows = Threaded {
            trace,
            plant: &plant,
        };
        let mut statistics = stats.then(|| StatsObserver::new(&plant));
        let ex = Executor::new(&model, &code, &plant, state, options).unwrap();
        let summary = ex.run(&mut (&mut rows, &mut statistics));
        let (output, error) = rows.trace.finish();
        assert!(error.is_none(), "{error:?}");
        let written = Written(output.unwrap().commit().unwrap().path);
        black_box((summary.steps, statistics.map(|s| s.stats)));
        written
    });
}
