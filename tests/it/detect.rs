//! The run-time detectors against closed forms: chattering is Filippov's condition at a switch
//! (the count of switches only makes the detector look), and a run whose switching accumulates
//! ends as Zeno with its accumulation time, whichever other end comes first.
//!
//! Tolerances: switch times within 1e-6 s of their closed forms (each crossing is located to
//! `event_tol` = 1e-9 s, and the resets start the next interval there), accumulation times
//! within 1e-6 s, normal components within 1e-9.

use super::exec::model_of;
use hexa::config::{Config, Request};
use hexa::exec::{DetectorAction, End, Event, ExecError, Executor, NoPlant, Observer, Options};
use hexa::exec::{Record, Summary, ZenoFinding};
use hexa::sim::run_scenario;
use hexa_core::ir::{compile, CompileOptions};

/// The transition times of a run.
#[derive(Default)]
struct Times(Vec<f64>);

impl<S> Observer<S> for Times {
    fn record(&mut self, _: &Record<'_, S>) {}
    fn event(&mut self, e: &Event) {
        if let Event::Transition(t) = e {
            self.0.push(t.t_s);
        }
    }
}

fn run(src: &str, options: Options) -> (Summary, Vec<f64>) {
    let model = model_of(src);
    let code = compile(&model, CompileOptions::default());
    let mut times = Times::default();
    let summary = Executor::new(&model, &code, &NoPlant, (), options)
        .expect("options")
        .run(&mut times);
    (summary, times.0)
}

/// Switches whose intervals are 1, 1/2, 1/3, …: a clock `c` against a threshold 1/k that each
/// switch lowers, k := k + 1. Switch n is at the harmonic number H(n); the intervals shrink but
/// their sum diverges (not Zeno), and at every switch both flows move `c` the same way, so no
/// flow points back into the surface: no chattering.
pub const HARMONIC: &str = "automaton harmonic\nvar c: real = 0\nvar k: real = 1\n\
    behaviour up { der c = 1 }\nbehaviour down { der c = 1 }\ninitial up\n\
    up -> down when c >= 1 / k do c := 0, k := k + 1\n\
    down -> up when c >= 1 / k do c := 0, k := k + 1\n";

#[test]
fn switching_intervals_that_shrink_like_one_over_k_are_not_chattering_and_the_run_goes_on() {
    let options = Options {
        until_s: 8.0,
        ..Options::default()
    };
    let (summary, times) = run(HARMONIC, options);
    assert_eq!(summary.end, End::TimeLimit);
    assert!(summary.chattering.is_empty(), "{:?}", summary.chattering);
    assert!(summary.zeno.is_none(), "{:?}", summary.zeno);
    // Switch n at H(n) = 1 + 1/2 + … + 1/n, every one up to t = 8 s.
    let mut h = 0.0;
    let mut expected = Vec::new();
    for n in 1.. {
        h += 1.0 / n as f64;
        if h > 8.0 {
            break;
        }
        expected.push(h);
    }
    assert_eq!(times.len(), expected.len());
    for (n, (t, h)) in times.iter().zip(&expected).enumerate() {
        assert!((t - h).abs() < 1e-6, "switch {}: {t} s, H = {h} s", n + 1);
    }
    // The count alone would have stopped it: 50 switches in a row, each within a step (10 ms)
    // of the one before, from k = 101 on, the 50th at H(150) ≈ 5.59 s. The trigger fired
    // every 50 switches from there, and each time the test found no sliding.
    let dt = Options::default().dt_s;
    let run_of_50 = (1..times.len())
        .scan(0, |run, i| {
            *run = if times[i] - times[i - 1] <= dt {
                *run + 1
            } else {
                1
            };
            Some((*run, times[i]))
        })
        .find(|&(run, _)| run >= 50)
        .map(|(_, t)| t)
        .expect("a run of 50 close switches");
    assert!((run_of_50 - 5.59).abs() < 0.01, "{run_of_50}");
}

/// x' = −sign(x) as two behaviours: the textbook sliding mode at x = 0.
const SIGN: &str = "automaton sign\nvar x: real = 1\nbehaviour pos { der x = -1 }\n\
    behaviour neg { der x = 1 }\ninitial pos\npos -> neg when x < 0\nneg -> pos when x > 0\n";

#[test]
fn minus_sign_of_x_chatters_with_normal_components_that_point_into_the_surface() {
    let (summary, _) = run(SIGN, Options::default());
    let End::Chattering(f) = &summary.end else {
        panic!("expected chattering, got {:?}", summary.end)
    };
    // n = ±1 along x, f_pos = −1 and f_neg = 1: n·f_A and n·f_B are −1 and 1 (or 1 and −1
    // for the switch neg -> pos), both towards x = 0.
    let [na, nb] = f.normal_components;
    assert!(na * nb < 0.0, "{na}, {nb}");
    assert!((na.abs() - 1.0).abs() < 1e-9 && (nb.abs() - 1.0).abs() < 1e-9);
    assert!(f.edges.contains(&f.surface));
    // x reaches 0 at t = 1 s, and the run switches there until the trigger.
    assert!((f.first_t_s - 1.0).abs() < 1e-6, "{}", f.first_t_s);
    assert!(
        f.at_t_s >= f.first_t_s && f.at_t_s - 1.0 < 0.01,
        "{}",
        f.at_t_s
    );
    let model = model_of(SIGN);
    let text = f.describe(&model);
    assert!(text.contains("both flows push into the surface"), "{text}");
}

#[test]
fn hard_switch_on_simulation_one_chatters_on_the_safety_circle_with_its_normal_components() {
    // Fig. 8's automaton: at |e_oa| = d_o the goal attraction pushes the robot into the safety
    // circle and the obstacle avoidance pushes it back out: n·f of opposite signs.
    let src = std::fs::read_to_string(crate::at(format!(
        "{}/examples/findings/hard_switch.ha",
        root!()
    )))
    .unwrap();
    let config = Config::resolve(&Request {
        automaton: &src,
        default_world: true,
        ..Request::default()
    })
    .unwrap();
    let (model, s) = (config.model().unwrap(), config.robot_scenario().unwrap());
    let code = compile(model, CompileOptions::default());
    let run = config.options();
    let options = Options {
        dt_s: run.dt_s,
        until_s: run.until_s,
        ..Options::default()
    };
    let (_, summary) = run_scenario(model, &code, s, options, &mut Times::default()).unwrap();
    let End::Chattering(f) = &summary.end else {
        panic!("expected chattering, got {:?}", summary.end)
    };
    let names: Vec<&str> = (f.behaviours.iter())
        .map(|b| model.behaviours[b.index()].name.as_str())
        .collect();
    assert_eq!(names, ["goal_attraction", "avoid_obstacle"]);
    let [na, nb] = f.normal_components;
    assert!(na * nb < 0.0, "{na}, {nb}");
}

/// A tiny random number generator (SplitMix64), seeded: the same cases every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Runs `src` and expects a Zeno end within 1e-6 s of `t_star`; returns the finding.
fn zeno_at(src: &str, t_star: f64) -> ZenoFinding {
    let options = Options {
        until_s: t_star + 10.0,
        ..Options::default()
    };
    let (summary, _) = run(src, options);
    assert!(
        summary.chattering.is_empty(),
        "{src}{:?}",
        summary.chattering
    );
    let End::Zeno(z) = summary.end else {
        panic!("{src}expected a zeno end, got {:?}", summary.end)
    };
    assert!(
        (z.accumulation_t_s - t_star).abs() < 1e-6,
        "{src}estimated {} s, closed form {t_star} s",
        z.accumulation_t_s
    );
    assert_eq!(summary.zeno.as_ref(), Some(&z));
    z
}

#[test]
fn random_bouncing_balls_end_as_zeno_at_the_closed_form() {
    // Dropped from h0 with restitution e: the first impact at t1 = √(2 h0 / g), then flights
    // of 2 e^k v1 / g, so t* = t1 + 2 e v1 / (g (1 − e)), v1 = g t1.
    let mut rng = Rng(24);
    for _ in 0..40 {
        let (e, h0, g) = (rng.uniform(0.2, 0.9), rng.uniform(0.5, 5.0), 9.81);
        let src = format!(
            "automaton ball\nparam g = {g}\nparam e = {e}\nvar h: real = {h0}\nvar v: real = 0\n\
             behaviour fall {{ der h = v\n der v = -g }}\ninitial fall\n\
             fall -> fall when h <= 0 and v < 0 do v := -e * v\n"
        );
        let t1 = (2.0 * h0 / g).sqrt();
        let z = zeno_at(&src, t1 + 2.0 * e * g * t1 / (g * (1.0 - e)));
        assert!(z.instead_of.is_none(), "{src}{z:?}");
        // The mean of 8 ratios of flights down to e^8 · 2 v1 / g, each end located to 1e-9 s.
        assert!((z.ratio - e).abs() < 1e-3, "{src}{}", z.ratio);
    }
}

#[test]
fn random_tank_pairs_end_as_zeno_at_the_closed_form() {
    // tests/check/unequal_tanks.ha with random rates: inflow w = 1 to one tank, outflows v1, v2
    // in (1/2, 0.9); the water falls at v1 + v2 − w in either behaviour, so both tanks are empty
    // at t* = (x1 + x2) / (v1 + v2 − w), and a round takes (w − v1)(w − v2)/(v1 v2) of the one
    // before, at least 1/81. Rounds that shrink by less than 1/10 are below the event
    // tolerance within 9 rounds: the run ends by an error there before the rule's eight
    // ratios, and is named Zeno.
    let mut rng = Rng(7);
    let mut cut_short = 0;
    for _ in 0..40 {
        let (v1, v2) = (rng.uniform(0.52, 0.9), rng.uniform(0.52, 0.9));
        let (x1, x2) = (rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0));
        let src = format!(
            "automaton tanks\nparam w = 1\nparam v1 = {v1}\nparam v2 = {v2}\n\
             var x1: real = {x1}\nvar x2: real = {x2}\n\
             behaviour fill1 {{ der x1 = w - v1\n der x2 = -v2\n invariant x2 >= 0 }}\n\
             behaviour fill2 {{ der x1 = -v1\n der x2 = w - v2\n invariant x1 >= 0 }}\n\
             initial fill1\nfill1 -> fill2 when x2 <= 0\nfill2 -> fill1 when x1 <= 0\n"
        );
        let z = zeno_at(&src, (x1 + x2) / (v1 + v2 - 1.0));
        // Rounds of the cycle, or of two of its rounds where the last rounds are too short for
        // the cycle's own fit.
        assert!(z.period == 2 || z.period == 4, "{src}{}", z.period);
        let rho = ((1.0 - v1) * (1.0 - v2) / (v1 * v2)).powi(z.period as i32 / 2);
        // Within 5 % where the rule's eight ratios fitted; a run cut short fitted rounds that
        // may be a few event tolerances long, and only its accumulation time is held.
        if z.instead_of.is_some() {
            cut_short += 1;
        } else {
            assert!(
                (z.ratio - rho).abs() < 0.05 * rho,
                "{src}{} against {rho}",
                z.ratio
            );
        }
    }
    assert!(cut_short > 0, "no run ended by another cause first");
}

/// A shuttle between x = 0 and x = 1 whose speed each switch multiplies by 1/r (so each
/// interval is r times the one before, from 1 s: t* = 1/(1 − r)), and `w` by `grow`.
fn shuttle(r: f64, grow: f64) -> String {
    format!(
        "automaton shuttle\nparam r = {r}\nparam grow = {grow:e}\nvar x: real = 0\nvar v: real = 1\n\
         var w: real = 1\nbehaviour right {{ der x = v }}\nbehaviour left {{ der x = -v }}\n\
         initial right\nright -> left when x >= 1 do v := v / r, w := w * grow\n\
         left -> right when x <= 0 do v := v / r, w := w * grow\n"
    )
}

#[test]
fn random_shuttles_whose_resets_overflow_first_end_as_zeno_with_the_error_noted() {
    // `w` overflows at the reset of switch ⌈308.25 / log10(grow)⌉, the 11th to 18th for grow
    // in [1e18, 1e30]: after the 3 ratios of evidence (rounds of two switches: 9 switches),
    // before the rule's 8 (19 switches). A round takes r² of the one before.
    let mut rng = Rng(1);
    for _ in 0..40 {
        let r = rng.uniform(0.4, 0.8);
        let grow = 10f64.powf(rng.uniform(18.0, 30.0));
        let src = shuttle(r, grow);
        let z = zeno_at(&src, 1.0 / (1.0 - r));
        assert_eq!(z.period, 2, "{src}");
        // Rounds down to r^16 ≥ 4e-7 s, their ends located to 1e-9 s: the ratio within 1 %.
        assert!((z.ratio - r * r).abs() < 0.01 * r * r, "{src}{}", z.ratio);
        let Some(End::Error(ExecError::NonFinite { .. })) = z.instead_of.as_deref() else {
            panic!("{src}the overflow is not noted: {z:?}")
        };
        let model = model_of(&src);
        let text = z.describe(&model);
        assert!(text.contains("error[undefined-value]"), "{text}");
    }
}

#[test]
fn random_shuttles_whose_rounds_fall_below_the_event_tolerance_end_as_zeno() {
    // Intervals of r^k s, rounds of two switches shrinking by r²: for r in [0.1, 0.3] the
    // rounds are below the event tolerance (1e-9 s) before the rule's eight ratios (r^18 <
    // 1e-9) but not before the evidence's three (r^8 > 1e-9); the crossings then overshoot,
    // the speed overflows within a few hundred switches of about 1e-9 s, and the run is named
    // Zeno at t* = 1/(1 − r).
    let mut rng = Rng(3);
    let mut cut_short = 0;
    for _ in 0..40 {
        let r = rng.uniform(0.1, 0.3);
        let z = zeno_at(&shuttle(r, 1.0), 1.0 / (1.0 - r));
        cut_short += usize::from(z.instead_of.is_some());
    }
    assert!(
        cut_short > 20,
        "{cut_short} of 40 ended by another cause first"
    );
}

#[test]
fn a_run_that_errs_far_from_an_accumulation_is_not_named_zeno() {
    // The shuttle keeps 1 s intervals (r = 1) and its `w` overflows at the 11th switch, at
    // t = 11 s: no accumulation, the error stands.
    let (summary, _) = run(&shuttle(1.0, 1e30), Options::default());
    assert!(
        matches!(summary.end, End::Error(ExecError::NonFinite { .. })),
        "{:?}",
        summary.end
    );
    // With the Zeno detector warning only, an error near an accumulation stands too.
    let mut options = Options::default();
    options.zeno.action = DetectorAction::Warn;
    let (summary, _) = run(&shuttle(0.5, 1e25), options);
    assert!(
        matches!(summary.end, End::Error(ExecError::NonFinite { .. })),
        "{:?}",
        summary.end
    );
}
