//! What `hexa run` says about a run: the summary (for people and as JSON), how the run ended and
//! what the detectors found, in words.

use hexa_core::sema::model::{BehaviourId, EdgeId, Model, Source};
use hexa_exec::{End, Event, Mode, Observer, Record, SlideExit, SlideInterval, Summary};
use hexa_sim::stats::Stats;

/// How a run ended, in words.
pub fn end_text(m: &Model, end: &End) -> String {
    match end {
        End::TimeLimit => "time limit".into(),
        End::AtRest(b) => format!("arrived: at rest in `{}`", m.behaviours[b.index()].name),
        End::Zeno(z) => format!(
            "zeno: stopped at t = {} s, accumulation at t ≈ {} s",
            quantity(z.last_t_s, 6),
            quantity(z.accumulation_t_s, 6)
        ),
        End::Chattering(c) => format!("chattering: stopped ({})", c.describe(m)),
        End::Stall(f) => format!("stall: stopped ({})", f.describe(m)),
        End::Interrupted => "interrupted".into(),
        End::Error(e) => format!("error[{}]: {}", e.code(), e.message(m)),
    }
}

/// What a detector event says, in words (`None` for a transition).
pub fn finding_text(m: &Model, e: &Event) -> Option<String> {
    match e {
        Event::Transition(_) | Event::SlideStart { .. } | Event::SlideEnd(_) => None,
        Event::Chattering(f) => Some(f.describe(m)),
        Event::Zeno(z) => Some(z.describe(m)),
        Event::Stall(f) => Some(f.describe(m)),
        Event::OutOfRange { t_s, name, value } => Some(format!(
            "`{name}` = {} left its declared range at t = {t_s:.6} s",
            hexa_exec::fmt_value(value)
        )),
    }
}

/// A sliding mode's name, `a|b`.
pub fn mode_name(m: &Model, sl: &SlideInterval) -> String {
    let [a, b] = sl.behaviours;
    format!(
        "{}|{}",
        m.behaviours[a.index()].name,
        m.behaviours[b.index()].name
    )
}

/// How a sliding mode ended, in words.
pub fn exit_text(m: &Model, exit: SlideExit) -> String {
    match exit {
        SlideExit::Into(b) => format!("left into `{}`", m.behaviours[b.index()].name),
        SlideExit::Edge(e) => format!("`{}` fired", m.edge_label(e)),
        SlideExit::RunEnd => "the run ended sliding".into(),
    }
}

/// A sliding interval in words: `a|b from t = … s to … s (… s), left into `a``.
pub fn slide_text(m: &Model, sl: &SlideInterval) -> String {
    format!(
        "{} from t = {:.6} s to {:.6} s ({:.6} s), {}",
        mode_name(m, sl),
        sl.t_start_s,
        sl.t_end_s,
        sl.duration_s(),
        exit_text(m, sl.exit)
    )
}

/// The detectors' findings of a run, in words, in the order they came.
pub struct Findings<'a> {
    model: &'a Model,
    pub found: Vec<String>,
}

impl<'a> Findings<'a> {
    pub fn new(model: &'a Model) -> Findings<'a> {
        Findings {
            model,
            found: Vec::new(),
        }
    }
}

impl<S> Observer<S> for Findings<'_> {
    fn record(&mut self, _: &Record<'_, S>) {}
    fn event(&mut self, e: &Event) {
        if let Some(text) = finding_text(self.model, e) {
            let warning = matches!(e, Event::OutOfRange { .. });
            self.found.push(if warning {
                format!("warning: {text}")
            } else {
                text
            });
        }
    }
}

/// The summary, for people and as JSON.
pub struct Report {
    pub human: String,
    pub json: serde_json::Value,
}

fn finite(x: f64) -> serde_json::Value {
    if x.is_finite() {
        x.into()
    } else {
        serde_json::Value::Null
    }
}

use hexa_exec::fmt_quantity as quantity;

fn metres(x: f64) -> String {
    if x.is_finite() {
        format!("{} m", quantity(x, 4))
    } else {
        "none".into()
    }
}

/// How the run ended, as data: its `kind` (the `--format json` string of `hexa check`'s
/// confirming runs: `time-limit`, `at-rest`, `zeno`, `chattering`, `stall`, `interrupted` or an
/// error's code), the behaviour it was in, the time, its words, and what the kind adds.
fn end_json(m: &Model, s: &Summary, behaviour: BehaviourId) -> serde_json::Value {
    let mut end = serde_json::json!({
        "kind": hexa_check::confirm::run_end(&s.end).as_str(),
        "behaviour": m.behaviours[behaviour.index()].name,
        "t_s": finite(s.t_end_s),
        "message": end_text(m, &s.end),
    });
    match &s.end {
        End::Zeno(z) => {
            end["accumulation_t_s"] = finite(z.accumulation_t_s);
            end["last_switch_t_s"] = finite(z.last_t_s);
        }
        End::Error(e) => end["t_s"] = finite(e.t_s()),
        _ => {}
    }
    end
}

/// Each edge's switches, keyed by its label (`Model::edge_label`: `a -> b`, and `a -> b (2nd)`
/// where edges join the same two behaviours): `{"edge": index, "source", "target", "count"}`.
fn switches_json(m: &Model, s: &Summary) -> serde_json::Map<String, serde_json::Value> {
    let mut switches = serde_json::Map::new();
    for (i, n) in s.switches.iter().enumerate() {
        let key = m.edge_label(EdgeId(i as u32));
        let edge = &m.edges[i];
        let source = match edge.source {
            Source::Any => "any",
            Source::Behaviour(b) => m.behaviours[b.index()].name.as_str(),
        };
        switches.insert(
            key,
            serde_json::json!({
                "edge": i, "source": source,
                "target": m.behaviours[edge.target.index()].name, "count": n,
            }),
        );
    }
    switches
}

/// The summary of a run of `m`: how it ended, time and steps, the mode `sequence`, the
/// switches per edge, for a robot run its `stats` and whether it reached the goal (within
/// `goal_radius_m`, where the scenario declares one), the detectors' `findings`, the error, the
/// wall time.
pub fn report(
    m: &Model,
    s: &Summary,
    sequence: &[(Mode, f64)],
    robot: Option<(&Stats, Option<f64>)>,
    findings: &[String],
    wall_s: f64,
) -> Report {
    let seq = compress(m, sequence);
    let last = sequence.last().map_or(BehaviourId(0), |(m, _)| m.behaviour);
    let steps_per_s = s.steps as f64 / wall_s.max(1e-9);
    let mut h = String::new();
    let end = end_text(m, &s.end);
    h.push_str(&format!("run of `{}`: {end}\n", m.name));
    h.push_str(&format!(
        "  simulated time   {} s in {} steps\n",
        quantity(s.t_end_s, 3),
        s.steps
    ));
    h.push_str(&format!("  behaviours       {seq}\n"));
    let fired: Vec<(usize, u64)> = s
        .switches
        .iter()
        .enumerate()
        .filter(|(_, n)| **n > 0)
        .map(|(i, n)| (i, *n))
        .collect();
    if fired.is_empty() {
        h.push_str("  switches         none\n");
    } else {
        h.push_str("  switches\n");
        let width = fired
            .iter()
            .map(|(_, n)| n.to_string().len())
            .max()
            .unwrap_or(1);
        for (i, n) in fired {
            let label = m.edge_label(EdgeId(i as u32));
            h.push_str(&format!("    {n:>width$} × {label}\n"));
        }
    }
    let sequence_json: Vec<serde_json::Value> = sequence
        .iter()
        .map(|(mode, t)| serde_json::json!({"behaviour": mode.name(m), "t_s": finite(*t)}))
        .collect();
    let mut json = serde_json::json!({
        "automaton": m.name, "end": end_json(m, s, last), "t_end": s.t_end_s, "steps": s.steps,
        "sequence": sequence_json, "switches": switches_json(m, s), "events": s.events,
        "wall_s": wall_s, "steps_per_s": steps_per_s,
        "findings": findings,
    });
    if let End::Error(e) = &s.end {
        json["error"] = serde_json::json!({"code": e.code(), "message": e.message(m)});
    }
    if let Some((st, goal_radius)) = robot {
        let fastest = st.fastest_joint.unwrap_or(hexa_sim::stats::FastestJoint {
            rate_radps: 0.0,
            leg: 0,
            joint: 0,
            t_s: 0.0,
        });
        let joint_name = ["α", "β", "γ"][fastest.joint.min(2)];
        h.push_str(&format!(
            "  path length      {} m (CoG)\n",
            quantity(st.path_length_m, 3)
        ));
        h.push_str(&format!(
            "  closest approach {} (reference point), {} (CoG) to any obstacle\n",
            metres(st.closest_reference_m),
            metres(st.closest_cog_m)
        ));
        h.push_str(&format!(
            "  lowest margin    {} (static stability)\n",
            metres(st.lowest_margin_m)
        ));
        h.push_str(&format!(
            "  fastest joint    {} rad/s (leg {}, {joint_name}) at t = {} s\n",
            quantity(fastest.rate_radps, 3),
            fastest.leg + 1,
            quantity(fastest.t_s, 2)
        ));
        if st.limited_steps > 0 {
            h.push_str(&format!(
                "  limited          {} steps had (v, ω) limited by the gait\n",
                st.limited_steps
            ));
        }
        if let Some(p) = st.final_pose {
            h.push_str(&format!(
                "  final pose       x = {} m, y = {} m, θ = {} rad (CoG, global frame)\n",
                quantity(p.x_m, 4),
                quantity(p.y_m, 4),
                quantity(p.theta_rad, 4)
            ));
            json["final_pose"] = serde_json::json!({
                "x_m": finite(p.x_m), "y_m": finite(p.y_m), "theta_rad": finite(p.theta_rad),
            });
        }
        if let Some(d) = st.goal_distance_m {
            let reached = goal_radius.map(|r| d <= r);
            let verdict = match (reached, goal_radius) {
                (Some(true), Some(r)) => format!("reached: within the goal radius {}", metres(r)),
                (Some(false), Some(r)) => {
                    format!("not reached: outside the goal radius {}", metres(r))
                }
                _ => "the scenario declares no goal_radius to judge arrival by".to_string(),
            };
            h.push_str(&format!(
                "  goal             {} from it at the end (reference point); {verdict}\n",
                metres(d)
            ));
            json["goal_reached"] = reached.map_or(serde_json::Value::Null, Into::into);
            json["goal_radius_m"] = goal_radius.map_or(serde_json::Value::Null, finite);
        }
        json["path_length_m"] = finite(st.path_length_m);
        json["closest_reference_m"] = finite(st.closest_reference_m);
        json["closest_cog_m"] = finite(st.closest_cog_m);
        json["lowest_margin_m"] = finite(st.lowest_margin_m);
        json["fastest_joint_radps"] = finite(fastest.rate_radps);
        json["goal_distance_m"] = finite(st.goal_distance_m.unwrap_or(f64::NAN));
        json["limited_steps"] = st.limited_steps.into();
    }
    let mut slides = Vec::new();
    // The first intervals in words (all in the JSON).
    const SHOWN: usize = 10;
    for (i, sl) in s.slides.iter().enumerate() {
        if i < SHOWN {
            h.push_str(&format!("  sliding          {}\n", slide_text(m, sl)));
        } else if i == SHOWN {
            h.push_str(&format!(
                "  sliding          … {} more intervals\n",
                s.slides.len() - SHOWN
            ));
        }
        slides.push(serde_json::json!({
            "mode": mode_name(m, sl), "from_t": sl.t_start_s, "to_t": sl.t_end_s,
            "duration_s": sl.duration_s(), "exit": exit_text(m, sl.exit),
        }));
    }
    if !s.slides.is_empty() {
        let total: f64 = s.slides.iter().map(|sl| sl.duration_s()).sum();
        h.push_str(&format!(
            "  sliding total    {total:.3} s in {} interval{}\n",
            s.slides.len(),
            if s.slides.len() == 1 { "" } else { "s" }
        ));
    }
    json["slides"] = slides.into();
    if findings.is_empty() {
        h.push_str("  detectors        nothing found\n");
    }
    for f in findings {
        h.push_str(&format!("  detector         {f}\n"));
    }
    if let End::Error(e) = &s.end {
        h.push_str(&format!("  error[{}]        {}\n", e.code(), e.message(m)));
    }
    h.push_str(&format!(
        "  wall time        {} s ({} steps/s)\n",
        quantity(wall_s, 3),
        quantity(steps_per_s, 0)
    ));
    Report { human: h, json }
}

/// The mode sequence (behaviours, and sliding modes `a|b`) with repeats folded
/// (`a ×3 → (b → c) ×40 → d`) and, past 24 parts, its middle elided.
fn compress(m: &Model, seq: &[(Mode, f64)]) -> String {
    let owned: Vec<String> = seq.iter().map(|(mode, _)| mode.name(m)).collect();
    let names: Vec<&str> = owned.iter().map(String::as_str).collect();
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    'outer: while i < names.len() {
        // The shortest period p (1 to 4) that repeats at least three times from here.
        for p in 1..=4usize {
            let mut reps = 1;
            while i + (reps + 1) * p <= names.len()
                && names[i + reps * p..i + (reps + 1) * p] == names[i..i + p]
            {
                reps += 1;
            }
            if reps >= 3 || (p == 1 && reps >= 2) {
                let unit = names[i..i + p].join(" → ");
                parts.push(if p == 1 {
                    format!("{unit} ×{reps}")
                } else {
                    format!("({unit}) ×{reps}")
                });
                i += reps * p;
                continue 'outer;
            }
        }
        parts.push(names[i].to_string());
        i += 1;
    }
    if parts.len() > 24 {
        let n = parts.len();
        let mut short: Vec<String> = parts[..12].to_vec();
        short.push(format!("… {} more …", n - 20));
        short.extend_from_slice(&parts[n - 8..]);
        parts = short;
    }
    parts.join(" → ")
}
