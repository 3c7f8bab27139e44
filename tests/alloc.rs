//! "A step does no allocation" (ARCHITECTURE.md), checked with a counting global allocator: its
//! own test binary, since a global allocator is one per binary. Allocations are counted per
//! thread, so that the test harness's other threads do not count.
//!
//! An observer reads the count at every row of the trace: from the first row on (the start is
//! done) to the last, through edges firing, the count does not move. (Reverting `settle`'s
//! buffer of fired edges to a `Vec` made per call makes both tests fail.)
//!
//! The counting allocator and the observer are in `counting`, shared with `alloc_cli.rs`.

mod counting;

use counting::{on_embedded_sim1, read, Count};
use hexa::exec::{Executor, NoPlant, Options};
use hexa::{compile, CompileOptions};

/// A run of the automaton at `rel` on the embedded simulation I, as `hexa run` runs it, with
/// `base`'s options but the run's step and time limit, counted.
fn on_sim1(rel: &str, base: Options) -> (Count, hexa::exec::Summary) {
    let config = on_embedded_sim1(rel);
    let (model, scenario) = (config.model().unwrap(), config.robot_scenario().unwrap());
    let code = compile(model, CompileOptions::default());
    let run = config.options();
    let options = Options {
        dt_s: run.dt_s,
        until_s: run.until_s,
        ..base
    };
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
    let loaded = hexa::load(&read("examples/findings/bouncing_ball.ha"), &[]);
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
fn a_ranged_oscillator_whose_path_is_interpolated_each_step_allocates_only_to_report() {
    // x = A sin(10 t) in [-1, 1] (tests/it/exec.rs's `oscillator`): every step runs the flows
    // at its end and interpolates x. With A = 0.9999 nothing is out, over ten periods; with
    // A = 1.0001 the peak inside the step to 0.16 s is flowed to, located and reported, and
    // the report (once per value) is that step's one allocation.
    let run = |amplitude: f64| {
        let src = format!(
            "automaton swing\nvar x: real = 0 in [-1, 1]\nvar v: real = {}\n\
             behaviour a {{ der x = v  der v = -100 * x }}\ninitial a\n",
            10.0 * amplitude
        );
        let loaded = hexa::load(&src, &[]);
        let model = loaded.model.unwrap();
        let code = compile(&model, CompileOptions::default());
        let options = Options {
            until_s: 6.3,
            ..Options::default()
        };
        let ex = Executor::new(&model, &code, &NoPlant, (), options).unwrap();
        let mut count = Count::default();
        let summary = ex.run(&mut count);
        assert_eq!(summary.end, hexa::exec::End::TimeLimit);
        count
    };
    let inside = run(0.9999);
    assert_eq!(
        inside.moved, 0,
        "allocations in {} steps, the first at t = {:?} s",
        inside.moved, inside.moved_at_s
    );
    let over = run(1.0001);
    assert_eq!(over.moved, 1, "the first at t = {:?} s", over.moved_at_s);
    assert!(
        (over.moved_at_s.unwrap() - 0.16).abs() < 1e-9,
        "{:?}",
        over.moved_at_s
    );
}

#[test]
fn the_chattering_detectors_test_allocates_nothing_where_it_finds_no_sliding() {
    // Switching intervals of 1/k s (tests/it/detect.rs's `harmonic`): from t ≈ 5.59 s the
    // count triggers every 50 switches, and Filippov's condition is tested at the last 8
    // switches' states each time; it never holds, and the run goes on.
    let src = "automaton harmonic\nvar c: real = 0\nvar k: real = 1\n\
               behaviour up { der c = 1 }\nbehaviour down { der c = 1 }\ninitial up\n\
               up -> down when c >= 1 / k do c := 0, k := k + 1\n\
               down -> up when c >= 1 / k do c := 0, k := k + 1\n";
    let loaded = hexa::load(src, &[]);
    let model = loaded.model.unwrap();
    let code = compile(&model, CompileOptions::default());
    let options = Options {
        until_s: 7.0,
        ..Options::default()
    };
    let ex = Executor::new(&model, &code, &NoPlant, (), options).unwrap();
    let mut count = Count::default();
    let summary = ex.run(&mut count);
    assert_eq!(summary.end, hexa::exec::End::TimeLimit);
    assert!(summary.chattering.is_empty());
    // About 615 switches to t = 7 s (H(615) ≈ 7.0), some 465 after the first trigger.
    assert!(count.transitions > 600, "{}", count.transitions);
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
    let (count, summary) = on_sim1("examples/findings/hard_switch.ha", options);
    assert_eq!(summary.slides.len(), 2, "{:?}", summary.slides);
    assert!(count.sliding_rows > 2000, "{}", count.sliding_rows);
    assert_eq!(
        count.sliding_moved, 0,
        "allocations in {} of {} sliding steps, the first at t = {:?} s",
        count.sliding_moved, count.sliding_rows, count.sliding_moved_at_s
    );
}

/// A point mass whose table declares its position the integral of its velocity: a plant of its
/// own ports, senses and is advanced by its ids.
struct Mass {
    ports: hexa::PortTable,
}

const POSITION: hexa::PortId = hexa::PortId::new(0);
const VELOCITY: hexa::PortId = hexa::PortId::new(1);

impl hexa::exec::Plant for Mass {
    type State = [f64; 2];
    fn ports(&self) -> &hexa::PortTable {
        &self.ports
    }
    fn sense(
        &self,
        p: &mut [f64; 2],
        inputs: &mut hexa::exec::Inputs<'_>,
    ) -> Result<(), hexa::exec::PlantError> {
        inputs.fill(|port| (port == POSITION).then_some(hexa::Value::Vec2(*p)))
    }
    fn advance(
        &self,
        p: &[f64; 2],
        dt_s: f64,
        o: &hexa::exec::Outputs<'_>,
    ) -> Result<[f64; 2], hexa::exec::PlantError> {
        let v = o.vec2(VELOCITY).unwrap_or([0.0, 0.0]);
        Ok([p[0] + dt_s * v[0], p[1] + dt_s * v[1]])
    }
}

#[test]
fn a_plant_of_its_own_ports_slides_allocating_only_where_the_slide_starts() {
    // Steered inward outside the unit circle and outward inside it, along the tangent in both:
    // from (0, −3) it reaches the circle and slides round it to the end (the sliding mode's
    // normal components from the position's declared motion).
    let ports = hexa::PortTable::new(
        "a point mass",
        vec![
            hexa::PortDecl::input("mass.position", hexa::Type::Vec2).integral_of("mass.velocity"),
            hexa::PortDecl::output("mass.velocity", hexa::Type::Vec2),
        ],
    )
    .unwrap();
    let src = "automaton patrol\ninput p: vec2 from mass.position\n\
               output u: vec2 to mass.velocity\n\
               let out = p / max(norm(p), 0.01)\nlet along = rotate(out, pi / 2)\n\
               behaviour inward { u = 0.5 * (along - out) }\n\
               behaviour outward { u = 0.5 * (along + out) }\ninitial inward\n\
               inward -> outward when norm(p) < 1\noutward -> inward when norm(p) > 1\n";
    let table = std::sync::Arc::new(ports.clone());
    let loaded = hexa::load_with(src, &[], &table);
    let model = loaded.model.unwrap();
    let code = compile(&model, CompileOptions::default());
    let mut options = Options {
        until_s: 20.0,
        ..Options::default()
    };
    options.chatter.slide = true;
    let plant = Mass { ports };
    let ex = Executor::new(&model, &code, &plant, [0.0, -3.0], options).unwrap();
    let mut count = Count::default();
    let summary = ex.run(&mut count);
    assert_eq!(summary.end, hexa::exec::End::TimeLimit);
    assert_eq!(summary.slides.len(), 1, "{:?}", summary.slides);
    assert!(count.sliding_rows > 1000, "{}", count.sliding_rows);
    // The one step that may allocate is the one in which the slide starts.
    assert!(
        count.moved <= 1,
        "allocations in {} of {} steps, the first at t = {:?} s",
        count.moved,
        summary.steps,
        count.moved_at_s
    );
    assert_eq!(
        count.sliding_moved, 0,
        "allocations in {} of {} sliding steps, the first at t = {:?} s",
        count.sliding_moved, count.sliding_rows, count.sliding_moved_at_s
    );
}
