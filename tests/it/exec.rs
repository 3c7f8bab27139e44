//! The compiler and the executor on closed automata: closed forms, convergence order, the traps.

use hexa::exec::{
    DetectorAction, End, Event, ExecError, Executor, Handle, NoPlant, Observer, Options, Record,
    Summary,
};
use hexa::ir::{compile, CompileOptions, Compiled};
use hexa::sema::model::{Model, Value};

pub fn model_of(src: &str) -> Model {
    let loaded = hexa::load(src, &[]);
    let errors: Vec<_> = loaded.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:#?}");
    loaded.model.expect("a model")
}

fn automaton(name: &str) -> String {
    let path = format!("{}/automata/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path).expect("automaton file")
}

/// Keeps the transition times and the value of the real `var` at every record.
#[derive(Default)]
struct Keep {
    transitions: Vec<(f64, String)>,
    samples: Vec<(f64, f64)>,
    var: Option<Handle>,
    model: Option<Model>,
}

impl Observer<()> for Keep {
    fn record(&mut self, r: &Record<'_, ()>) {
        match self.var.map(|h| r.get(h)) {
            Some(Value::Real(x)) => self.samples.push((r.t_s, x)),
            Some(v) => panic!("the kept variable is not a real: {v:?}"),
            None => {}
        }
    }
    fn event(&mut self, e: &Event) {
        if let Event::Transition(t) = e {
            let label = self
                .model
                .as_ref()
                .map(|m| m.edge_label(t.edge))
                .unwrap_or_default();
            self.transitions.push((t.t_s, label));
        }
    }
}

fn run(model: &Model, code: &Compiled, options: Options, keep: &mut Keep) -> Summary {
    let ex = Executor::new(model, code, &NoPlant, (), options).expect("start");
    ex.run(keep)
}

fn var_handle(model: &Model, code: &Compiled, name: &str) -> Option<Handle> {
    Some(Handle::find(model, code, name).expect("var"))
}

#[test]
fn bouncing_ball_bounce_times_match_the_closed_form_and_zeno_is_reported() {
    let model = model_of(&automaton("bouncing_ball.ha"));
    let code = compile(&model, CompileOptions::default());
    let mut keep = Keep {
        var: var_handle(&model, &code, "h"),
        model: Some(model.clone()),
        ..Keep::default()
    };
    let summary = run(&model, &code, Options::default(), &mut keep);
    let (g, e, h0) = (9.81f64, 0.8f64, 1.0f64);
    let t1 = (2.0 * h0 / g).sqrt();
    let v1 = g * t1;
    let mut expected = t1;
    assert!(keep.transitions.len() >= 8, "{:?}", keep.transitions);
    for (k, (t, label)) in keep.transitions.iter().enumerate() {
        assert_eq!(label, "fall -> fall");
        assert!(
            (t - expected).abs() < 1e-6,
            "bounce {k}: {t} s against the closed form {expected} s"
        );
        expected += 2.0 * e.powi(k as i32 + 1) * v1 / g;
    }
    // The run ends cleanly at the accumulation point, t1 + 2 e v1 / (g (1 − e)).
    let accumulation = t1 + 2.0 * e * v1 / (g * (1.0 - e));
    match &summary.end {
        End::Zeno(z) => assert!(
            (z.accumulation_t_s - accumulation).abs() < 1e-6,
            "estimated {} s, closed form {accumulation} s",
            z.accumulation_t_s
        ),
        other => panic!("expected a zeno end, got {other:?}"),
    }
    assert!(
        summary.events < 100,
        "no flood of events: {}",
        summary.events
    );
    // Between bounces the height follows h0 − g t²/2 until the first impact.
    for (t, h) in keep.samples.iter().filter(|(t, _)| *t < t1) {
        assert!((h - (h0 - 0.5 * g * t * t)).abs() < 1e-9, "h({t}) = {h}");
    }
}

#[test]
fn thermostat_follows_its_exponentials_and_is_not_called_chattering() {
    let model = model_of(&automaton("thermostat.ha"));
    let code = compile(&model, CompileOptions::default());
    let mut keep = Keep {
        var: var_handle(&model, &code, "x"),
        model: Some(model.clone()),
        ..Keep::default()
    };
    let options = Options {
        until_s: 200.0,
        ..Options::default()
    };
    let summary = run(&model, &code, options, &mut keep);
    assert_eq!(summary.end, End::TimeLimit);
    assert!(summary.chattering.is_empty(), "{:?}", summary.chattering);
    assert!(summary.zeno.is_none());
    let (k, h, a, lo, hi, x0) = (0.1f64, 30.0f64, 10.0f64, 19.0f64, 21.0f64, 18.0f64);
    // Heating from x0 to hi, then cooling from hi to lo, then heating from lo to hi, ...
    let t_heat0 = ((h - x0) / (h - hi)).ln() / k;
    let t_cool = ((hi - a) / (lo - a)).ln() / k;
    let t_heat = ((h - lo) / (h - hi)).ln() / k;
    let mut expected = t_heat0;
    for (i, (t, label)) in keep.transitions.iter().enumerate() {
        assert!(
            (t - expected).abs() < 1e-6,
            "switch {i} ({label}) at {t}, expected {expected}"
        );
        expected += if i % 2 == 0 { t_cool } else { t_heat };
    }
    assert!(keep.transitions.len() > 20);
    // The first heating phase, sampled on the grid: x(t) = h − (h − x0) e^(−k t).
    for (t, x) in keep.samples.iter().filter(|(t, _)| *t <= t_heat0) {
        let exact = h - (h - x0) * (-k * t).exp();
        assert!((x - exact).abs() < 1e-9, "x({t}) = {x}, exact {exact}");
    }
}

#[test]
fn rk4_converges_with_fourth_order() {
    // A harmonic oscillator: x(t) = cos t.
    let model = model_of(
        "automaton osc\nvar x: real = 1\nvar y: real = 0\nbehaviour run { der x = y\n der y = -x }\ninitial run\n",
    );
    let code = compile(&model, CompileOptions::default());
    let var = var_handle(&model, &code, "x");
    let err = |dt: f64| {
        let mut keep = Keep {
            var,
            ..Keep::default()
        };
        let options = Options {
            dt_s: dt,
            until_s: 2.0,
            ..Options::default()
        };
        run(&model, &code, options, &mut keep);
        let (t, x) = *keep.samples.last().unwrap();
        assert!((t - 2.0).abs() < 1e-9);
        (x - t.cos()).abs()
    };
    let (e1, e2, e3) = (err(0.2), err(0.1), err(0.05));
    let order1 = (e1 / e2).log2();
    let order2 = (e2 / e3).log2();
    assert!(
        (order1 - 4.0).abs() < 0.3,
        "observed order {order1} ({e1} / {e2})"
    );
    assert!(
        (order2 - 4.0).abs() < 0.3,
        "observed order {order2} ({e2} / {e3})"
    );
}

#[test]
fn a_nan_stops_the_run_naming_the_expression_the_behaviour_the_time_and_the_values() {
    let model = model_of(
        "automaton trap\nvar x: real = 2\nbehaviour sink { der x = -1\n invariant x >= -10 }\nbehaviour bad { der x = ln(x - 1) }\ninitial sink\nsink -> bad when x <= 0.5\n",
    );
    let code = compile(&model, CompileOptions::default());
    let mut keep = Keep {
        var: var_handle(&model, &code, "x"),
        ..Keep::default()
    };
    let summary = run(&model, &code, Options::default(), &mut keep);
    let End::Error(e) = &summary.end else {
        panic!("expected an error, got {:?}", summary.end)
    };
    let msg = e.message(&model);
    assert!(matches!(e, ExecError::NonFinite { .. }), "{e:?}");
    assert!(msg.contains("der x") && msg.contains("`bad`"), "{msg}");
    assert!(
        msg.contains("x = 0.4999") || msg.contains("x = 0.5"),
        "{msg}"
    );
    assert!((e.t_s() - 1.5).abs() < 1e-6, "{msg}");
    // Rows up to the failure were recorded.
    assert!(keep.samples.len() >= 150);
}

#[test]
fn clamp_with_lo_above_hi_is_undefined_at_run_time_as_in_sema() {
    // Once clamp(5, 3, 1) was 1 as a parameter and 3 here (docs/semantics.md: it is NaN).
    let model = model_of(
        "automaton clamped\nvar b: real = 0\nbehaviour a { der b = clamp(5 + 0 * b, 3, 1) }\ninitial a\n",
    );
    let code = compile(&model, CompileOptions::default());
    let summary = run(&model, &code, Options::default(), &mut Keep::default());
    let End::Error(e) = &summary.end else {
        panic!("expected an error, got {:?}", summary.end)
    };
    assert!(matches!(e, ExecError::NonFinite { .. }), "{e:?}");
    assert!(e.message(&model).contains("der b"), "{}", e.message(&model));
    assert_eq!(e.t_s(), 0.0);
}

#[test]
fn a_nan_at_the_start_ends_the_run_at_t_0_as_one_a_step_later_does() {
    // An `initial … do` reset and an `entry` capture that are not finite (initial values are
    // constants, checked by sema): each
    // is a run that fails at t = 0 (the executor starts; its run ends with the error), the same
    // kind of end as a NaN one step later.
    for (src, names) in [
        (
            "automaton n\nvar x: real = 0\nvar y: real = -1\nbehaviour a { der x = 1 }\ninitial a do x := ln(y)\n",
            "the reset of `x` at `initial`",
        ),
        (
            "automaton n\nvar x: real = -1\nbehaviour a { der x = 1\n invariant entry(ln(x)) <= 0 }\ninitial a\n",
            "an `entry(...)` value",
        ),
        (
            "automaton n\nvar x: real = -1\nbehaviour a { der x = 1 }\nbehaviour b { der x = 1 }\ninitial a\na -> b when ln(x) > 0\n",
            "the guard of edge `a -> b`",
        ),
    ] {
        let model = model_of(src);
        let code = compile(&model, CompileOptions::default());
        let ex = Executor::new(&model, &code, &NoPlant, (), Options::default())
            .unwrap_or_else(|e| panic!("{names}: the run starts: {e}"));
        let mut keep = Keep::default();
        let summary = ex.run(&mut keep);
        let End::Error(e @ ExecError::NonFinite { t_s, .. }) = &summary.end else {
            panic!("{names}: {:?}", summary.end)
        };
        assert_eq!(*t_s, 0.0, "{names}");
        assert_eq!((summary.t_end_s, summary.steps), (0.0, 0), "{names}");
        let msg = e.message(&model);
        assert!(msg.contains(names) && msg.contains("t = 0.000000 s"), "{msg}");
    }
}

#[test]
fn max_jumps_stops_an_instantaneous_cycle_and_names_it() {
    let model = model_of(
        "automaton ping\nvar x: real = 0\nbehaviour a { der x = 1 }\nbehaviour b { der x = 1 }\ninitial a\na -> b when x > 0.5\nb -> a when x > 0.5\n",
    );
    let code = compile(&model, CompileOptions::default());
    let summary = run(&model, &code, Options::default(), &mut Keep::default());
    let End::Error(e @ ExecError::InstantaneousCycle { cycle, edges, t_s }) = &summary.end else {
        panic!("expected an instantaneous cycle, got {:?}", summary.end)
    };
    assert_eq!(edges.len(), 2);
    assert_eq!(cycle.len(), 3);
    assert!((t_s - 0.5).abs() < 1e-6);
    let msg = e.message(&model);
    assert!(
        msg.contains("a -> b -> a") || msg.contains("b -> a -> b"),
        "{msg}"
    );
}

#[test]
fn an_invariant_that_fails_with_no_edge_enabled_blocks() {
    let model = model_of(
        "automaton fall\nvar h: real = 1\nbehaviour down { der h = -1\n invariant h >= 0 }\ninitial down\n",
    );
    let code = compile(&model, CompileOptions::default());
    let summary = run(&model, &code, Options::default(), &mut Keep::default());
    let End::Error(ExecError::Blocked { t_s, .. }) = &summary.end else {
        panic!("expected blocked, got {:?}", summary.end)
    };
    // Relaxed by inv_tol = 1e-6: it fails on the first grid point past h = −1e-6.
    assert!((t_s - 1.01).abs() < 1e-9, "{t_s}");
}

#[test]
fn a_rest_behaviour_ends_the_run() {
    let model = model_of(
        "automaton stop\nvar x: real = 0\nbehaviour go { der x = 1 }\nbehaviour done { der x = 0 }\ninitial go\ngo -> done when x >= 0.25\n",
    );
    let code = compile(&model, CompileOptions::default());
    let summary = run(&model, &code, Options::default(), &mut Keep::default());
    assert_eq!(
        summary.end,
        End::AtRest(model.behaviour_named("done").unwrap())
    );
    assert!((summary.t_end_s - 0.25).abs() < 1e-6, "{}", summary.t_end_s);
}

#[test]
fn sign_flow_chatters_and_the_detector_stops_it() {
    // x' = −sign(x) written as two behaviours: the textbook sliding mode at x = 0.
    let model = model_of(
        "automaton sign\nvar x: real = 1\nbehaviour pos { der x = -1 }\nbehaviour neg { der x = 1 }\ninitial pos\npos -> neg when x < 0\nneg -> pos when x > 0\n",
    );
    let code = compile(&model, CompileOptions::default());
    let summary = run(&model, &code, Options::default(), &mut Keep::default());
    let End::Chattering(f) = &summary.end else {
        panic!("expected chattering, got {:?}", summary.end)
    };
    assert_eq!(f.behaviours.len(), 2);
    assert!((f.first_t_s - 1.0).abs() < 1e-6, "{}", f.first_t_s);
    assert!(summary.events <= 100);
    // With `warn` the run goes on, switching once a step at most.
    let mut options = Options::default();
    options.chatter.action = DetectorAction::Warn;
    options.until_s = 3.0;
    let summary = run(&model, &code, options, &mut Keep::default());
    assert_eq!(summary.end, End::TimeLimit);
    assert_eq!(summary.chattering.len(), 1);
    assert!(summary.events < 50 + 250, "{}", summary.events);
}

#[test]
fn a_state_that_overflows_stops_the_run_naming_the_variable_the_behaviour_and_the_time() {
    // Each flow value is finite; the integrated state is not, from x > f64::MAX on: x = 1e308 t
    // passes 1.797e308 in the step that ends at t = 1.8 s.
    let model =
        model_of("automaton big\nvar x: real = 0\nbehaviour a { der x = 1e308 }\ninitial a\n");
    let code = compile(&model, CompileOptions::default());
    let mut keep = Keep {
        var: var_handle(&model, &code, "x"),
        ..Keep::default()
    };
    let summary = run(&model, &code, Options::default(), &mut keep);
    let End::Error(e @ ExecError::NonFinite { t_s, .. }) = &summary.end else {
        panic!("expected a non-finite state, got {:?}", summary.end)
    };
    assert!((t_s - 1.8).abs() < 1e-9, "{t_s}");
    let msg = e.message(&model);
    assert!(
        msg.contains("`x`") && msg.contains("der x") && msg.contains("`a`"),
        "{msg}"
    );
    assert!(
        msg.contains("t = 1.800000 s") && msg.contains("inf"),
        "{msg}"
    );
    assert!(msg.contains("der x there = 1e308"), "{msg}");
    // Every recorded state is finite; the last is the step before the overflow.
    assert!(keep.samples.iter().all(|(_, x)| x.is_finite()));
    assert!((keep.samples.last().unwrap().0 - 1.79).abs() < 1e-9);
}

#[test]
fn a_vector_state_that_overflows_is_named_and_event_location_does_not_hide_it() {
    // The guard becomes true within the step that overflows: the crossing search flows the
    // interval again, and the state it reaches must be finite too.
    let model = model_of(
        "automaton big\nvar p: vec2 = [0, 0]\nbehaviour a { der p = [1, 1e308] }\nbehaviour b { der p = [0, 0] }\ninitial a\na -> b when p.x > 1.795\n",
    );
    let code = compile(&model, CompileOptions::default());
    let summary = run(&model, &code, Options::default(), &mut Keep::default());
    let End::Error(e @ ExecError::NonFinite { t_s, .. }) = &summary.end else {
        panic!("expected a non-finite state, got {:?}", summary.end)
    };
    let msg = e.message(&model);
    assert!(msg.contains("`p`") && msg.contains("`a`"), "{msg}");
    assert!((t_s - 1.8).abs() < 1e-9, "{msg}");
}

#[test]
fn the_executor_refuses_options_outside_their_ranges() {
    use hexa::exec::OptionField;
    let model = model_of(&automaton("thermostat.ha"));
    let code = compile(&model, CompileOptions::default());
    let ok = Options::default();
    let mut no_count = ok;
    no_count.chatter.count = 0;
    let mut no_window = ok;
    no_window.chatter.window_s = Some(f64::NAN);
    for (options, field) in [
        (Options { dt_s: -1.0, ..ok }, OptionField::Dt),
        (Options { dt_s: 1e-20, ..ok }, OptionField::Dt),
        (
            Options {
                dt_s: f64::NAN,
                ..ok
            },
            OptionField::Dt,
        ),
        (
            Options {
                until_s: 1e-17,
                ..ok
            },
            OptionField::Until,
        ),
        (
            Options {
                until_s: f64::INFINITY,
                ..ok
            },
            OptionField::Until,
        ),
        (Options { max_jumps: 0, ..ok }, OptionField::MaxJumps),
        (
            Options {
                max_jumps: u32::MAX,
                ..ok
            },
            OptionField::MaxJumps,
        ),
        (
            Options {
                event_tol_s: 10.0,
                ..ok
            },
            OptionField::EventTol,
        ),
        (
            Options {
                event_tol_s: 0.0,
                ..ok
            },
            OptionField::EventTol,
        ),
        (
            Options {
                event_tol_s: 1e-300,
                ..ok
            },
            OptionField::EventTol,
        ),
        (
            Options {
                event_tol_s: f64::NAN,
                ..ok
            },
            OptionField::EventTol,
        ),
        (
            Options {
                max_events_per_step: 0,
                ..ok
            },
            OptionField::MaxEventsPerStep,
        ),
        (no_count, OptionField::ChatterCount),
        (no_window, OptionField::ChatterWindow),
    ] {
        match Executor::new(&model, &code, &NoPlant, (), options) {
            Err(e) => {
                assert_eq!(e.field, field, "{e}");
                assert!(e.to_string().contains(field.name()), "{e}");
            }
            Ok(_) => panic!("{field:?}: {options:?} was accepted"),
        }
    }
    assert!(ok.check().is_ok());
}

#[test]
fn event_location_ends_where_time_cannot_be_resolved_to_the_tolerance() {
    // Around t = 1e6 s neighbouring times are 1.2e-10 s apart: bisection to 1e-12 s stops at
    // neighbouring numbers instead of going round for ever.
    let model = model_of(
        "automaton sign\nvar x: real = 1e6\nbehaviour pos { der x = -1 }\nbehaviour neg { der x = 1 }\ninitial pos\npos -> neg when x < 0\nneg -> pos when x > 0\n",
    );
    let code = compile(&model, CompileOptions::default());
    let options = Options {
        dt_s: 1e5,
        until_s: 3e6,
        event_tol_s: 1e-12,
        max_events_per_step: 1000,
        ..Options::default()
    };
    let summary = run(&model, &code, options, &mut Keep::default());
    // The sliding at x = 0 then switches without time advancing: the event backstop ends it.
    let End::Error(ExecError::EventFlood { t_s, count }) = summary.end else {
        panic!("expected an event flood, got {:?}", summary.end)
    };
    assert!((t_s - 1e6).abs() < 1e-3, "{t_s}");
    assert_eq!(count, 1001);
}

/// Asks the run to stop after `after` records.
struct StopAfter {
    after: usize,
    records: usize,
}

impl Observer<()> for StopAfter {
    fn record(&mut self, _: &Record<'_, ()>) {
        self.records += 1;
    }
    fn stop_requested(&mut self) -> bool {
        self.records > self.after
    }
}

#[test]
fn a_stop_request_ends_the_run_after_a_whole_step() {
    let model = model_of(&automaton("thermostat.ha"));
    let code = compile(&model, CompileOptions::default());
    let mut obs = StopAfter {
        after: 10,
        records: 0,
    };
    let ex = Executor::new(&model, &code, &NoPlant, (), Options::default()).unwrap();
    let summary = ex.run(&mut obs);
    assert_eq!(summary.end, End::Interrupted);
    // The initial record and ten steps, each recorded before the request was seen.
    assert_eq!(summary.steps, 10);
    assert_eq!(obs.records, 11);
    assert!((summary.t_end_s - 0.1).abs() < 1e-12, "{}", summary.t_end_s);
}
