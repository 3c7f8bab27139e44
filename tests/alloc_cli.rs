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

fn traced_run_allocates_nothing(name: &str) {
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
