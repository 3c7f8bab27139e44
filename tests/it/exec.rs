//! The compiler and the executor on closed automata: closed forms, convergence order, the traps.

use hexa::exec::{
    DetectorAction, End, Event, ExecError, Executor, Handle, NoPlant, Observer, Options, Record,
    StallOptions, Summary, ZenoOptions,
};
use hexa_core::ir::{compile, CompileOptions, Compiled};
use hexa_core::sema::model::{Model, Value};

pub fn model_of(src: &str) -> Model {
    let loaded = hexa::load(src, &[]);
    let errors: Vec<_> = loaded.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:#?}");
    loaded.model.expect("a model")
}

/// The text of the automaton at `rel`, relative to the repository.
fn automaton(rel: &str) -> String {
    let path = format!("{}/{rel}", root!());
    std::fs::read_to_string(crate::at(path)).expect("automaton file")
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
    let model = model_of(&automaton("examples/findings/bouncing_ball.ha"));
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
        End::Zeno(z) => {
            assert!(
                (z.accumulation_t_s - accumulation).abs() < 1e-6,
                "estimated {} s, closed form {accumulation} s",
                z.accumulation_t_s
            );
            // One switch per round: the consecutive-interval rule.
            assert_eq!(z.period, 1);
        }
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

fn corpus(name: &str) -> String {
    let path = format!("{}/tests/check/{name}", root!());
    std::fs::read_to_string(crate::at(path)).expect("corpus file")
}

/// Runs `tests/check/{name}` to its Zeno end: the finding and the switch times.
fn zeno_run(name: &str, options: Options) -> (hexa::exec::ZenoFinding, Vec<(f64, String)>, Model) {
    let model = model_of(&corpus(name));
    let code = compile(&model, CompileOptions::default());
    let mut keep = Keep {
        model: Some(model.clone()),
        ..Keep::default()
    };
    let summary = run(&model, &code, options, &mut keep);
    assert!(summary.chattering.is_empty(), "{:?}", summary.chattering);
    match summary.end {
        End::Zeno(z) => (z, keep.transitions, model),
        other => panic!("{name}: expected a zeno end, got {other:?}"),
    }
}

/// The ratios of successive intervals between switches.
fn interval_ratios(transitions: &[(f64, String)]) -> Vec<f64> {
    let gaps: Vec<f64> = transitions.windows(2).map(|w| w[1].0 - w[0].0).collect();
    gaps.windows(2).map(|g| g[1] / g[0]).collect()
}

#[test]
fn a_ball_that_squashes_is_zeno_over_rounds_of_three_switches_at_the_closed_form() {
    let (z, transitions, model) = zeno_run("squash_ball.ha", Options::default());
    let (g, e, k, h0) = (9.81f64, 0.8f64, 0.02f64, 1.0f64);
    let t0 = (2.0 * h0 / g).sqrt();
    let u0 = (2.0 * g * h0).sqrt();
    let t_star = t0 + u0 * (k + 2.0 * e / g) / (1.0 - e);
    // Crossings located to 1e-9 s (RK4 is exact on these polynomial flows), the series
    // extrapolated from rounds of at least 0.8^9 · 0.8 s: 1e-6 s.
    assert!(
        (z.accumulation_t_s - t_star).abs() < 1e-6,
        "estimated {} s, closed form {t_star} s",
        z.accumulation_t_s
    );
    assert_eq!(z.period, 3);
    assert!((z.ratio - e).abs() < 1e-6, "{}", z.ratio);
    let labels: Vec<String> = z.edges.iter().map(|e| model.edge_label(*e)).collect();
    assert_eq!(labels, ["fall -> squash", "squash -> rise", "rise -> fall"]);
    // The intervals between switches do not shrink by one factor: e/(g k), 1, g k in turn.
    let ratios = interval_ratios(&transitions);
    let spread = ratios.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - ratios.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 3.0, "{ratios:?}");
    // The consecutive-interval rule alone (one switch per round) does not see it, nor has it
    // evidence (its intervals do not shrink by one factor). The ball then switches faster than
    // the step, which is no chattering (at no switch does a flow point back into the surface),
    // and the run floods with events at the accumulation point.
    let options = Options {
        zeno: ZenoOptions {
            max_period: 1,
            ..ZenoOptions::default()
        },
        ..Options::default()
    };
    let model = model_of(&corpus("squash_ball.ha"));
    let code = compile(&model, CompileOptions::default());
    let summary = run(&model, &code, options, &mut Keep::default());
    assert!(summary.chattering.is_empty(), "{:?}", summary.chattering);
    let End::Error(ExecError::EventFlood { t_s, .. }) = summary.end else {
        panic!("{:?}", summary.end)
    };
    // Past t* by at most the flood's 100,000 events, each located to 1e-9 s: 1e-4 s.
    assert!((t_s - t_star).abs() < 1e-4, "{t_s} s, t* = {t_star} s");
}

#[test]
fn two_tanks_with_unequal_rates_are_zeno_at_five_seconds() {
    let (z, transitions, _) = zeno_run("unequal_tanks.ha", Options::default());
    // The water falls at v1 + v2 − w = 0.3 m³/s from 1.5 m³: t* = 5 s. Crossings of linear
    // flows located to 1e-9 s, extrapolated over rounds of 2/7: 1e-6 s.
    assert!(
        (z.accumulation_t_s - 5.0).abs() < 1e-6,
        "estimated {} s",
        z.accumulation_t_s
    );
    assert_eq!(z.period, 2);
    // Each round takes (w − v2)/v2 · (w − v1)/v1 = 3/7 · 2/3 of the one before.
    assert!((z.ratio - 2.0 / 7.0).abs() < 1e-6, "{}", z.ratio);
    // The intervals between switches (the first in fill2) alternate between 3/7 and 2/3 of the
    // one before.
    for (i, r) in interval_ratios(&transitions).iter().enumerate() {
        let expected = if i % 2 == 0 { 3.0 / 7.0 } else { 2.0 / 3.0 };
        assert!((r - expected).abs() < 1e-4, "ratio {i}: {r}");
    }
    assert!(z.last_t_s < 5.0);
}

/// Two behaviours that hand over to each other every `period` s, with flows `da` and `db`.
fn back_and_forth(da: &str, db: &str) -> String {
    format!(
        "automaton back_and_forth
         var x: real = 1
         behaviour a {{ der x = {da} }}
         behaviour b {{ der x = {db} }}
         initial a
         a -> b when dwell >= 0.5
         b -> a when dwell >= 0.5"
    )
}

#[test]
fn switching_while_nothing_moves_is_a_stall_with_its_behaviours_and_span() {
    let model = model_of(&back_and_forth("0", "0"));
    let code = compile(&model, CompileOptions::default());
    let summary = run(&model, &code, Options::default(), &mut Keep::default());
    // The defaults: 10 switches over 10 s with x still. A switch every 0.5 s from t = 0.5 s:
    // the 20th, at t = 10 s, makes the window (times on the 10 ms grid to 1e-9 s).
    let f = match &summary.end {
        End::Stall(f) => f,
        other => panic!("expected a stall, got {other:?}"),
    };
    assert_eq!(summary.stall.as_ref(), Some(f));
    assert!(
        f.from_t_s.abs() < 1e-9 && (f.to_t_s - 10.0).abs() < 1e-9,
        "{f:?}"
    );
    assert_eq!(f.switches, 20);
    let names: Vec<&str> = f
        .behaviours
        .iter()
        .map(|b| model.behaviours[b.index()].name.as_str())
        .collect();
    assert_eq!(names, ["a", "b"]);
    assert_eq!(f.edges.len(), 2);
    assert!(summary.zeno.is_none() && summary.chattering.is_empty());
    // As a warning the run goes on to its time limit.
    let mut options = Options::default();
    options.stall.action = DetectorAction::Warn;
    let summary = run(&model, &code, options, &mut Keep::default());
    assert_eq!(summary.end, End::TimeLimit);
    assert!(summary.stall.is_some());
    // A longer window than the run: none.
    options.stall.window_s = 100.0;
    let summary = run(&model, &code, options, &mut Keep::default());
    assert!(summary.stall.is_none(), "{:?}", summary.stall);
}

#[test]
fn switching_with_progress_is_no_stall() {
    // x rises through the run; and x going up and down (a sawtooth back to 1 at every other
    // switch) is motion too: the values are compared at every step, not only at switches.
    for (da, db) in [("1", "1"), ("1", "-1"), ("1e-3", "0")] {
        let model = model_of(&back_and_forth(da, db));
        let code = compile(&model, CompileOptions::default());
        let summary = run(&model, &code, Options::default(), &mut Keep::default());
        assert_eq!(summary.end, End::TimeLimit, "{da}, {db}");
        assert!(summary.stall.is_none(), "{da}, {db}: {:?}", summary.stall);
    }
}

#[test]
fn thermostat_follows_its_exponentials_and_is_not_called_chattering() {
    let model = model_of(&automaton("automata/thermostat.ha"));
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
fn if_picks_its_branch_in_flows_guards_and_resets() {
    // y' = 2 until t = 1, then −1; v' switches from [1, 0] to [0, 1], so w' = v.x + v.y = t.
    // At t = 1.5 the guard's `if` holds and the reset's `if` negates y.
    let model = model_of(
        "automaton choose
var y: real = 0
var v: vec2 = [0, 0]
var w: real = 0
         behaviour a { der y = if t < 1 then 2 else -1
 der v = if t < 1 then [1, 0] else [0, 1]
 der w = v.x + v.y }
         behaviour b { }
initial a
         a -> b when if t < 1.5 then false else true do y := if y > 0 then -y else y
",
    );
    let code = compile(&model, CompileOptions::default());
    let mut keep = Keep {
        var: var_handle(&model, &code, "y"),
        model: Some(model.clone()),
        ..Keep::default()
    };
    let options = Options {
        until_s: 2.0,
        ..Options::default()
    };
    let summary = run(&model, &code, options, &mut keep);
    assert!(!matches!(summary.end, End::Error(_)), "{:?}", summary.end);
    let [(t, label)] = &keep.transitions[..] else {
        panic!("{:?}", keep.transitions)
    };
    assert_eq!(label, "a -> b");
    // Event location is to 1e-9 s; a step that straddles t = 1 errs by at most its length
    // (dt = 0.01 s) times the jump of y' (3).
    assert!((t - 1.5).abs() < 1e-6, "{t}");
    let &(_, y_end) = keep.samples.last().unwrap();
    assert!((y_end + 1.5).abs() < 0.03, "y = {y_end} after the reset");
    let &(_, y_mid) = keep
        .samples
        .iter()
        .find(|(t, _)| (t - 1.0).abs() < 1e-9)
        .unwrap();
    assert!((y_mid - 2.0).abs() < 0.03, "y(1) = {y_mid}");
}

#[test]
fn if_evaluates_only_the_branch_it_picks() {
    // At x = 0, 1 / x is infinite and ln(x) > 0 compares −∞: neither is reached, so the run
    // goes on; without the `if`, the first step stops it.
    let guarded = "automaton lazy
var x: real = 0
var y: real = 0
                   behaviour a { der x = 1
 der y = if x > 0 then (if ln(x) > 0 then 1 / x else 0) else 1 }
                   initial a
";
    let model = model_of(guarded);
    let code = compile(&model, CompileOptions::default());
    let options = Options {
        until_s: 2.0,
        ..Options::default()
    };
    let summary = run(&model, &code, options, &mut Keep::default());
    assert!(matches!(summary.end, End::TimeLimit), "{:?}", summary.end);
    let unguarded = guarded.replace(
        "if x > 0 then (if ln(x) > 0 then 1 / x else 0) else 1",
        "1 / x",
    );
    let model = model_of(&unguarded);
    let code = compile(&model, CompileOptions::default());
    let summary = run(&model, &code, options, &mut Keep::default());
    let End::Error(e) = &summary.end else {
        panic!("expected an error, got {:?}", summary.end)
    };
    assert_eq!(e.t_s(), 0.0, "{}", e.message(&model));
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
    let model = model_of(&automaton("automata/thermostat.ha"));
    let code = compile(&model, CompileOptions::default());
    let ok = Options::default();
    let mut no_count = ok;
    no_count.chatter.count = 0;
    let mut no_window = ok;
    no_window.chatter.window_s = Some(f64::NAN);
    let zeno = |set: fn(&mut ZenoOptions)| {
        let mut o = ok;
        set(&mut o.zeno);
        o
    };
    let stall = |set: fn(&mut StallOptions)| {
        let mut o = ok;
        set(&mut o.stall);
        o
    };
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
        (zeno(|z| z.ratios = 0), OptionField::ZenoRatios),
        (zeno(|z| z.ratios = 100_000), OptionField::ZenoRatios),
        (zeno(|z| z.max_ratio = 1.0), OptionField::ZenoMaxRatio),
        (zeno(|z| z.max_ratio = f64::NAN), OptionField::ZenoMaxRatio),
        (zeno(|z| z.spread = -0.1), OptionField::ZenoSpread),
        (zeno(|z| z.spread = f64::INFINITY), OptionField::ZenoSpread),
        (zeno(|z| z.max_period = 0), OptionField::ZenoMaxPeriod),
        (zeno(|z| z.max_period = 65), OptionField::ZenoMaxPeriod),
        (stall(|s| s.window_s = 0.0), OptionField::StallWindow),
        (stall(|s| s.window_s = f64::NAN), OptionField::StallWindow),
        (stall(|s| s.switches = 1), OptionField::StallSwitches),
        (stall(|s| s.tol = -1e-6), OptionField::StallTol),
        (stall(|s| s.tol = f64::INFINITY), OptionField::StallTol),
    ] {
        match Executor::new(&model, &code, &NoPlant, (), options) {
            Err(hexa::exec::SetupError::Options(e)) => {
                assert_eq!(e.field, field, "{e}");
                assert!(e.to_string().contains(field.name()), "{e}");
            }
            Err(e) => panic!("{field:?}: {e}"),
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
    let model = model_of(&automaton("automata/thermostat.ha"));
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

/// The names each level of `(x > i or k{i-1}) and not (x < i and k{i-1})` uses twice are
/// compiled once and shared; a comparison inside one that would trap is reported as inline code
/// reports it: where the guard evaluates it first, at that comparison, as part of the guard that
/// uses it, with the values it reads.
#[test]
fn a_comparison_in_a_shared_name_traps_where_and_as_inline_code_traps() {
    let src = "automaton t\nvar x: real = 0\nvar y: real = 0\nguard k0 = x > 0\n\
               guard k1 = (x > 1 or k0) and not (x < 1 and k0)\n\
               guard k2 = (x / y > 2 or k1) and not (x < 2 and k1)\n\
               guard k3 = (x > 3 or k2) and not (x < 3 and k2)\n\
               behaviour a { der x = 1 }\nbehaviour b { der x = 1 }\ninitial a\na -> b when k3\n";
    let model = model_of(src);
    let code = compile(&model, CompileOptions::default());
    let checks = |ops: &[hexa_core::ir::vm::Op]| {
        ops.iter()
            .filter(|op| matches!(op, hexa_core::ir::vm::Op::CheckTrap(..)))
            .count()
    };
    assert!(checks(code.edges[0].guard.ops()) > 0, "k2 is shared");
    let summary = run(&model, &code, Options::default(), &mut Keep::default());
    let End::Error(e @ ExecError::NonFinite { t_s, span, .. }) = &summary.end else {
        panic!("{:?}", summary.end)
    };
    assert_eq!(*t_s, 0.0);
    assert_eq!(&src[span.start as usize..span.end as usize], "x / y > 2");
    let msg = e.message(&model);
    assert!(
        msg.starts_with("the guard (`k3`) of edge `a -> b` is not a finite number")
            && msg.ends_with("(with x = 0, y = 0)"),
        "{msg}"
    );
}

/// A shared name is computed before the short circuits that use it, but a comparison in it
/// traps only where the language evaluates it: `bad` (x / 0, infinite from t > 0) is read only
/// on branches that `x > 1` and `x < 1` skip once `x > 5`.
#[test]
fn a_shared_name_on_a_branch_not_taken_does_not_trap() {
    let src = "automaton t\nvar x: real = 0\nvar y: real = 0\nguard bad = x / y > 2\n\
               guard k1 = (x > 1 or bad) and not (x < 1 and bad)\n\
               behaviour a { der x = 1 }\nbehaviour b { der x = 1 }\ninitial a\n\
               a -> b when x > 5 and k1\n";
    let model = model_of(src);
    let code = compile(&model, CompileOptions::default());
    let mut keep = Keep {
        model: Some(model.clone()),
        ..Keep::default()
    };
    let options = Options {
        until_s: 6.0,
        ..Options::default()
    };
    let summary = run(&model, &code, options, &mut keep);
    assert_eq!(summary.end, End::TimeLimit);
    assert_eq!(keep.transitions.len(), 1, "{:?}", keep.transitions);
    let (t, label) = &keep.transitions[0];
    assert_eq!(label, "a -> b");
    // Crossings are located to 1e-9 s.
    assert!((t - 5.0).abs() < 1e-6, "{t}");
}

/// The out-of-range events of a run, and the transitions' times.
#[derive(Default)]
struct Ranges {
    out: Vec<(f64, String, Value)>,
    jumps: Vec<f64>,
}

impl Observer<()> for Ranges {
    fn record(&mut self, _: &Record<'_, ()>) {}
    fn event(&mut self, e: &Event) {
        match e {
            Event::OutOfRange { t_s, name, value } => self.out.push((*t_s, name.clone(), *value)),
            Event::Transition(t) => self.jumps.push(t.t_s),
            _ => {}
        }
    }
}

fn ranges_of(src: &str, dt_s: f64, until_s: f64) -> Ranges {
    let model = model_of(src);
    let code = compile(&model, CompileOptions::default());
    let options = Options {
        dt_s,
        until_s,
        ..Options::default()
    };
    let mut r = Ranges::default();
    Executor::new(&model, &code, &NoPlant, (), options)
        .expect("start")
        .run(&mut r);
    r
}

fn real(v: &Value) -> f64 {
    match v {
        Value::Real(x) => *x,
        v => panic!("not a real: {v:?}"),
    }
}

/// The event tolerance (`Options::default().event_tol_s`, 10⁻⁹ s) on a value moving at 1/s,
/// with room for rounding.
const AT_CROSSING: f64 = 2e-9;

#[test]
fn a_value_leaving_its_range_is_reported_where_it_crosses_with_the_value_there() {
    // x = t leaves [0, 1] at t = 1, inside the step from 0.9 to 1.2.
    let r = ranges_of(
        "automaton up\nvar x: real = 0 in [0, 1]\nbehaviour a { der x = 1 }\ninitial a\n",
        0.3,
        3.0,
    );
    assert_eq!(r.out.len(), 1, "once per value: {:?}", r.out);
    let (t, name, v) = &r.out[0];
    assert_eq!(name, "x");
    assert!(
        (t - 1.0).abs() < AT_CROSSING,
        "at t = {t}, not the step's end"
    );
    let x = real(v);
    assert!(
        x > 1.0 && x - 1.0 < AT_CROSSING,
        "the value at the crossing: {x}"
    );

    // A vec2 input-free variable leaving by its second component, at t = 0.5.
    let r = ranges_of(
        "automaton up2\nvar p: vec2 = [0, 0] in [-1, 1] [-1, 0.5]\nbehaviour a { der p = [0.1, 1] }\ninitial a\n",
        0.4,
        2.0,
    );
    assert_eq!(r.out.len(), 1, "{:?}", r.out);
    let (t, _, v) = &r.out[0];
    assert!((t - 0.5).abs() < AT_CROSSING, "{t}");
    match v {
        Value::Vec2([a, b]) => {
            assert!(
                (a - 0.05).abs() < 1e-9 && *b > 0.5 && b - 0.5 < AT_CROSSING,
                "{v:?}"
            )
        }
        v => panic!("{v:?}"),
    }
}

#[test]
fn a_value_out_of_range_only_between_two_jumps_of_a_step_is_reported_and_a_reset_at_the_jump() {
    // x leaves [0, 1.1] at t = 1.1 and is reset to 0 at 1.25, both inside the step from 1.0
    // to 1.5: at the step's end it is back in range (a check there sees nothing).
    let r = ranges_of(
        "automaton saw\nvar x: real = 0 in [0, 1.1]\nbehaviour a { der x = 1 }\ninitial a\n\
         a -> a when x >= 1.25 do x := 0\n",
        0.5,
        2.0,
    );
    assert!((r.jumps[0] - 1.25).abs() < AT_CROSSING, "{:?}", r.jumps);
    assert_eq!(r.out.len(), 1, "{:?}", r.out);
    let (t, _, v) = &r.out[0];
    assert!((t - 1.1).abs() < AT_CROSSING, "{t}");
    assert!(real(v) > 1.1 && real(v) - 1.1 < AT_CROSSING, "{v:?}");

    // A reset that puts the value out of range is reported at the jump, with the value the
    // reset gave (not at the step's end, not with a value it flows to after).
    let r = ranges_of(
        "automaton kick\nvar x: real = 0 in [0, 1]\nbehaviour a { der x = 1 }\n\
         behaviour b { der x = -1 }\ninitial a\na -> b when x >= 0.5 do x := 5\n",
        0.3,
        1.0,
    );
    assert_eq!(r.out.len(), 1, "{:?}", r.out);
    let (t, _, v) = &r.out[0];
    assert!(
        (t - 0.5).abs() < AT_CROSSING && (t - r.jumps[0]).abs() == 0.0,
        "{t}"
    );
    assert_eq!(real(v), 5.0);
}

#[test]
fn a_value_that_leaves_and_reenters_its_range_before_a_located_event_is_reported() {
    // x = 4.8·(t − t²) leaves [-1, 1] at t = (1 − √(1 − 1/1.2))/2 ≈ 0.2959 and is back at
    // ≈ 0.7041, inside the step from 0 to 0.9; the guard's event at t = 0.8 is located, and its
    // bisection's first state (t = 0.45) has x out of range. RK4 integrates the quadratic
    // exactly, so the crossing is found to the event tolerance.
    let r = ranges_of(
        "automaton hump\nvar x: real = 0 in [-1, 1]\nbehaviour a { der x = 4.8 * (1 - 2 * t) }\n\
         behaviour b { der x = 0 }\ninitial a\na -> b when t >= 0.8\n",
        0.9,
        1.0,
    );
    let crossing = (1.0 - (1.0f64 - 1.0 / 1.2).sqrt()) / 2.0;
    assert!((r.jumps[0] - 0.8).abs() < AT_CROSSING, "{:?}", r.jumps);
    assert_eq!(r.out.len(), 1, "{:?}", r.out);
    let (t, _, v) = &r.out[0];
    assert!((t - crossing).abs() < 1e-8, "{t} against {crossing}");
    assert!(real(v) > 1.0 && real(v) - 1.0 < 1e-8, "{v:?}");
    // Without the event, the step's interpolated path (exact on a quadratic) has its peak of
    // 1.2 at t = 0.5: the state flowed there is out, and the crossing is located the same way.
    let r = ranges_of(
        "automaton hump\nvar x: real = 0 in [-1, 1]\nbehaviour a { der x = 4.8 * (1 - 2 * t) }\n\
         initial a\n",
        0.9,
        0.9,
    );
    assert_eq!(r.out.len(), 1, "{:?}", r.out);
    let (t, _, v) = &r.out[0];
    assert!((t - crossing).abs() < 1e-8, "{t} against {crossing}");
    assert!(real(v) > 1.0 && real(v) - 1.0 < 1e-8, "{v:?}");
}

/// x = A sin(10 t) as `der x = v`, `der v = −100 x`, with x in [−1, 1]; and the same motion as
/// the first component of a vec2 turning at 10 rad/s, the second's range wide.
fn oscillator(amplitude: f64) -> String {
    format!(
        "automaton swing\nvar x: real = 0 in [-1, 1]\nvar v: real = {v}\n\
         var p: vec2 = [0, -{amplitude}] in [-1, 1] [-2, 2]\n\
         behaviour a {{ der x = v  der v = -100 * x  der p = 10 * rotate(p, pi / 2) }}\n\
         initial a\n",
        v = 10.0 * amplitude
    )
}

/// The values of the real `x` at each record of a run.
#[derive(Default)]
struct Samples(Vec<f64>, Option<Handle>);

impl Observer<()> for Samples {
    fn record(&mut self, r: &Record<'_, ()>) {
        if let Some(Value::Real(x)) = self.1.map(|h| r.get(h)) {
            self.0.push(x);
        }
    }
}

#[test]
fn an_oscillation_that_leaves_and_reenters_its_range_inside_one_step_is_reported() {
    // With A = 1.0001, x is over 1 from asin(1/A)/10 ≈ 0.155665 s to ≈ 0.158494 s, inside the
    // step from 0.15 to 0.16 at the default dt: both of its ends, like every step's end, are
    // in range, and a check there sees nothing.
    let a = 1.0001f64;
    let src = oscillator(a);
    let model = model_of(&src);
    let code = compile(&model, CompileOptions::default());
    let mut samples = Samples(Vec::new(), Handle::find(&model, &code, "x"));
    let options = Options {
        until_s: 0.3,
        ..Options::default()
    };
    Executor::new(&model, &code, &NoPlant, (), options)
        .expect("start")
        .run(&mut samples);
    assert_eq!(samples.0.len(), 31);
    assert!(samples.0.iter().all(|x| x.abs() < 1.0), "{:?}", samples.0);

    let r = ranges_of(&src, Options::default().dt_s, 0.3);
    assert_eq!(r.out.len(), 2, "x and p, each once: {:?}", r.out);
    let crossing = (1.0 / a).asin() / 10.0;
    for (t, name, v) in &r.out {
        // RK4 at ωh = 0.1 loses about (ωh)⁶/144 ≈ 7·10⁻⁹ of the amplitude a step: over the 15
        // steps before, 10⁻⁷, which at the crossing's slope of 0.14 /s moves it by 7·10⁻⁷ s.
        assert!(
            (t - crossing).abs() < 2e-6,
            "{name} at {t} against {crossing}"
        );
        // The value there, within the event tolerance at that slope.
        let x = match v {
            Value::Real(x) => *x,
            Value::Vec2([x, y]) => {
                // On its circle of radius A, less RK4's loss.
                assert!((x.hypot(*y) - a).abs() < 1e-6 && *y < 0.0, "{v:?}");
                *x
            }
            v => panic!("{v:?}"),
        };
        assert!(x > 1.0 && x - 1.0 < 1e-9, "{name}: {v:?}");
    }
    // Both at one time: the same state, located by the same bisection.
    assert_eq!(r.out[0].0, r.out[1].0);

    // With A = 0.9999 the peaks stay inside: nothing is reported over ten periods.
    let r = ranges_of(&oscillator(0.9999), Options::default().dt_s, 6.3);
    assert!(r.out.is_empty(), "{:?}", r.out);
    // Nor with A = 1.0001 and a range that holds it.
    let wide = oscillator(a).replace("in [-1, 1]\n", "in [-1.0002, 1.0002]\n");
    let wide = wide.replace("in [-1, 1] [-2, 2]", "in [-1.0002, 1.0002] [-2, 2]");
    let r = ranges_of(&wide, Options::default().dt_s, 6.3);
    assert!(r.out.is_empty(), "{:?}", r.out);
}

#[test]
fn an_event_that_overshoots_a_range_by_its_location_alone_is_not_reported() {
    // The bouncing ball with h in [0, 10]: each bounce is located just past h = 0 (within the
    // event tolerance); the ball never leaves [0, 10] but there, and nothing is reported.
    let src = automaton("examples/findings/bouncing_ball.ha")
        .replace("var h: real = 1", "var h: real = 1 in [0, 10]");
    let r = ranges_of(&src, 0.01, 3.0);
    assert!(r.jumps.len() >= 5, "{:?}", r.jumps);
    assert!(r.out.is_empty(), "{:?}", r.out);
}
