//! "A step does no allocation" (ARCHITECTURE.md), checked with a counting global allocator: its
//! own test binary, since a global allocator is one per binary. Allocations are counted per
//! thread, so that the test harness's other threads do not count.
//!
//! An observer reads the count at every row of the trace: from the first row on (the start is
//! done) to the last, through edges firing, the count does not move. (Reverting `settle`'s
//! buffer of fired edges to a `Vec` made per call makes both tests fail.) A traced run is counted
//! on its own thread, where `hexa run --out` takes its rows; the writer thread formats them.
//! (Making a block anew at each send, instead of reusing those the writer sends back, makes the
//! traced test fail.)

use hexa::cli::output::Output;
use hexa::cli::trace::Trace;
use hexa::config::{Config, Request};
use hexa::exec::trace::Columns;
use hexa::exec::{Event, Executor, NoPlant, Observer, Options, Record};
use hexa::sim::{PlantState, RobotPlant};
use hexa::{compile, CompileOptions};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|n| n.get())
}

/// The steps that allocated: the count at each row against the row before. Keeps nothing that
/// grows: the observer itself does not allocate.
#[derive(Default)]
struct Count {
    rows: u64,
    last: Option<u64>,
    /// Steps (after the first row) in which something was allocated.
    moved: u64,
    /// The end of the first such step, s.
    moved_at_s: Option<f64>,
    transitions: u64,
    /// Rows recorded while sliding, and those of them whose step allocated though no slide
    /// started or ended in it.
    sliding_rows: u64,
    sliding_moved: u64,
    sliding_moved_at_s: Option<f64>,
    /// A slide started or ended since the last row.
    slide_event: bool,
}

impl<S> Observer<S> for Count {
    fn record(&mut self, r: &Record<'_, S>) {
        let n = allocations();
        self.rows += 1;
        let moved = self.last.is_some_and(|last| n != last);
        if moved {
            self.moved += 1;
            self.moved_at_s.get_or_insert(r.t_s);
        }
        if r.sliding.is_some() {
            self.sliding_rows += 1;
            if moved && !self.slide_event {
                self.sliding_moved += 1;
                self.sliding_moved_at_s.get_or_insert(r.t_s);
            }
        }
        self.slide_event = false;
        self.last = Some(n);
    }
    fn event(&mut self, e: &Event) {
        match e {
            Event::Transition(_) => self.transitions += 1,
            Event::SlideStart { .. } | Event::SlideEnd(_) => self.slide_event = true,
            _ => {}
        }
    }
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// A run of the automaton at `rel` on the embedded simulation I, as `hexa run` runs it, with
/// `base` under the scenario's options, counted.
fn on_sim1(rel: &str, base: Options) -> (Count, hexa::exec::Summary) {
    let src = read(rel);
    let config = Config::resolve(&Request {
        automaton: &src,
        default_world: true,
        ..Request::default()
    })
    .unwrap();
    let (model, scenario) = (config.model().unwrap(), config.robot_scenario().unwrap());
    let code = compile(model, CompileOptions::default());
    let options = config.options(base).unwrap();
    let mut count = Count::default();
    let (_, summary) =
        hexa::sim::run_scenario(model, &code, scenario, options, &mut count).unwrap();
    (count, summary)
}

#[test]
fn a_robot_runs_steps_allocate_nothing_after_the_start() {
    // navigation.ha on the embedded simulation I, as `hexa run automata/navigation.ha` runs it:
    // five transitions, 3,277 steps, the hexapod's stepper and the sensor's R-tree every step.
    let (count, summary) = on_sim1("automata/navigation.ha", Options::default());
    assert!(
        matches!(summary.end, hexa::exec::End::AtRest(_)),
        "{:?}",
        summary.end
    );
    assert_eq!(count.transitions, 5);
    assert_eq!(count.rows, summary.steps + 1);
    assert_eq!(
        count.moved, 0,
        "allocations in {} of {} steps, the first at t = {:?} s",
        count.moved, summary.steps, count.moved_at_s
    );
}

#[test]
fn a_closed_automaton_with_resets_allocates_nothing_after_the_start() {
    // The bouncing ball until 3.5 s: nine bounces, each a located event and a reset, before
    // the Zeno detector (whose finding, once per run, is the one thing a detector allocates)
    // sees its tenth.
    let loaded = hexa::load(&read("automata/bouncing_ball.ha"), &[]);
    let model = loaded.model.unwrap();
    let code = compile(&model, CompileOptions::default());
    let options = Options {
        until_s: 3.5,
        ..Options::default()
    };
    let ex = Executor::new(&model, &code, &NoPlant, (), options).unwrap();
    let mut count = Count::default();
    let summary = ex.run(&mut count);
    assert_eq!(summary.end, hexa::exec::End::TimeLimit);
    assert_eq!(count.transitions, 9);
    assert_eq!(
        count.moved, 0,
        "allocations in {} of {} steps, the first at t = {:?} s",
        count.moved, summary.steps, count.moved_at_s
    );
}

#[test]
fn a_sliding_step_allocates_nothing_after_the_slide_starts() {
    // x' = −sign(x) from 0.7 as two behaviours, `--on-chatter slide`: it reaches the surface
    // x = 0 at t = 0.7 s and slides on it (α = 1/2) to the end, 4.3 s of sliding steps.
    let src = "automaton sign\nvar x: real = 0.7\nbehaviour pos { der x = -1 }\n\
               behaviour neg { der x = 1 }\ninitial pos\npos -> neg when x < 0\n\
               neg -> pos when x > 0\n";
    let loaded = hexa::load(src, &[]);
    let model = loaded.model.unwrap();
    let code = compile(&model, CompileOptions::default());
    let mut options = Options {
        until_s: 5.0,
        ..Options::default()
    };
    options.chatter.slide = true;
    let ex = Executor::new(&model, &code, &NoPlant, (), options).unwrap();
    let mut count = Count::default();
    let summary = ex.run(&mut count);
    assert_eq!(summary.end, hexa::exec::End::TimeLimit);
    assert_eq!(summary.slides.len(), 1);
    assert!(count.sliding_rows > 400, "{}", count.sliding_rows);
    assert_eq!(
        count.sliding_moved, 0,
        "allocations in {} of {} sliding steps, the first at t = {:?} s",
        count.sliding_moved, count.sliding_rows, count.sliding_moved_at_s
    );
}

#[test]
fn hard_switch_sliding_round_the_safety_circles_allocates_only_where_a_slide_starts_or_ends() {
    // hard_switch.ha on simulation I with `--on-chatter slide`: two slides of more than 10 s
    // each along the obstacles' safety circles, the hexapod's stepper and the sensor every step.
    let mut options = Options::default();
    options.chatter.slide = true;
    let (count, summary) = on_sim1("automata/hard_switch.ha", options);
    assert_eq!(summary.slides.len(), 2, "{:?}", summary.slides);
    assert!(count.sliding_rows > 2000, "{}", count.sliding_rows);
    assert_eq!(
        count.sliding_moved, 0,
        "allocations in {} of {} sliding steps, the first at t = {:?} s",
        count.sliding_moved, count.sliding_rows, count.sliding_moved_at_s
    );
}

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
    // navigation.ha on the embedded simulation I with its trace, as `hexa run --out` writes it:
    // the formatting is on the writer thread (not counted); the run's thread only fills and
    // sends blocks it gets back.
    let src = read("automata/navigation.ha");
    let config = Config::resolve(&Request {
        automaton: &src,
        default_world: true,
        ..Request::default()
    })
    .unwrap();
    let (model, scenario) = (config.model().unwrap(), config.robot_scenario().unwrap());
    let code = compile(model, CompileOptions::default());
    let options = config.options(Options::default()).unwrap();
    let (plant, state) = hexa::sim::prepare(scenario, options.dt_s).unwrap();
    let path = std::env::temp_dir().join(format!("hexa-alloc-{}.csv", std::process::id()));
    let output = Output::create(&path).unwrap();
    let trace = Trace::new(output, model, &code, (options.dt_s, 1), plant.names()).unwrap();
    let mut traced = Traced {
        trace,
        plant: &plant,
    };
    let mut count = Count::default();
    let ex = Executor::new(model, &code, &plant, state, options).unwrap();
    let summary = ex.run(&mut (&mut count, &mut traced));
    let (output, error) = traced.trace.finish();
    assert_eq!(error, None);
    let written = output.unwrap().commit().unwrap();
    let text = std::fs::read_to_string(&written).unwrap();
    std::fs::remove_file(&written).unwrap();
    // Every row is in the file, after the header.
    assert_eq!(text.lines().count() as u64, summary.steps + 2);
    assert_eq!(count.rows, summary.steps + 1);
    assert_eq!(
        count.moved, 0,
        "allocations in {} of {} steps, the first at t = {:?} s",
        count.moved, summary.steps, count.moved_at_s
    );
}
