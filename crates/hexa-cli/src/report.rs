//! `hexa run`'s summary for people: the text of a [`RunReport`], the value its JSON is written
//! from (`--format json`), so that everything the text says the JSON holds.

use hexa::report::{OriginReport, RunReport, SlideReport};
use hexa_exec::fmt_quantity as quantity;

fn metres(x: Option<f64>) -> String {
    match x {
        Some(x) => format!("{} m", quantity(x, 4)),
        None => "none".into(),
    }
}

/// Where a setting came from, in words.
fn origin(o: &OriginReport) -> String {
    match o {
        OriginReport::Default => "default".into(),
        OriginReport::CommandLine { option } => option.clone(),
        OriginReport::Scenario { line, .. } => format!("the scenario, line {line}"),
        OriginReport::Study { line, column, .. } => {
            format!("the study file's line {line}, column {column}")
        }
    }
}

/// A sliding interval in words: `a|b from t = … s to … s (… s), left into `a``.
fn slide_text(sl: &SlideReport) -> String {
    format!(
        "{} from t = {:.6} s to {:.6} s ({:.6} s), {}",
        sl.mode, sl.from_t_s, sl.to_t_s, sl.duration_s, sl.exit
    )
}

/// The summary of a run in words: how it ended, time and steps, the mode sequence, the
/// switches that fired, a robot run's statistics and goal, the sliding intervals, the
/// detectors' findings, the error, the time, the configuration.
pub fn text(r: &RunReport) -> String {
    let mut h = String::new();
    h.push_str(&format!("run of `{}`: {}\n", r.automaton, r.end.message));
    h.push_str(&format!(
        "  simulated time   {} s in {} steps\n",
        quantity(r.t_end_s, 3),
        r.steps
    ));
    let names: Vec<&str> = r.sequence.iter().map(|e| e.behaviour.as_str()).collect();
    let sequence = match r.sequence_omitted {
        0 => compress(&names),
        // The first modes and the last, the sequence's bound (`exec::SEQUENCE_HEAD`) apart.
        n => {
            let (head, tail) = names.split_at(names.len().min(hexa_exec::SEQUENCE_HEAD));
            format!(
                "{} → … {n} modes not kept … → {}",
                compress(head),
                compress(tail)
            )
        }
    };
    h.push_str(&format!("  behaviours       {sequence}\n"));
    let fired: Vec<_> = r.switches.iter().filter(|s| s.count > 0).collect();
    if fired.is_empty() {
        h.push_str("  switches         none\n");
    } else {
        h.push_str("  switches\n");
        let width = (fired.iter().map(|s| s.count.to_string().len()))
            .max()
            .unwrap_or(1);
        for s in fired {
            h.push_str(&format!("    {:>width$} × {}\n", s.count, s.label));
        }
    }
    if let Some(st) = &r.robot {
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
        let (leg, joint, t_s) = st
            .fastest_joint
            .map_or((1, "α", 0.0), |f| (f.leg, f.joint.symbol(), f.t_s));
        h.push_str(&format!(
            "  fastest joint    {} rad/s (leg {leg}, {joint}) at t = {} s\n",
            quantity(st.fastest_joint_radps, 3),
            quantity(t_s, 2)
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
        }
        if let Some(d) = st.goal_distance_m {
            let verdict = match (st.goal_reached, st.goal_radius_m) {
                (Some(true), r) => format!("reached: within the goal radius {}", metres(r)),
                (Some(false), r) => format!("not reached: outside the goal radius {}", metres(r)),
                _ => "the scenario declares no goal_radius to judge arrival by".to_string(),
            };
            h.push_str(&format!(
                "  goal             {} from it at the end (reference point); {verdict}\n",
                metres(Some(d))
            ));
        }
    }
    // The first intervals in words (all in the JSON).
    const SHOWN: usize = 10;
    for (i, sl) in r.slides.iter().enumerate() {
        if i < SHOWN {
            h.push_str(&format!("  sliding          {}\n", slide_text(sl)));
        } else if i == SHOWN {
            h.push_str(&format!(
                "  sliding          … {} more intervals\n",
                r.slides.len() - SHOWN
            ));
        }
    }
    if !r.slides.is_empty() {
        let total: f64 = r.slides.iter().map(|sl| sl.duration_s).sum();
        h.push_str(&format!(
            "  sliding total    {total:.3} s in {} interval{}\n",
            r.slides.len(),
            if r.slides.len() == 1 { "" } else { "s" }
        ));
    }
    if r.findings.is_empty() {
        h.push_str("  detectors        nothing found\n");
    }
    for f in &r.findings {
        h.push_str(&format!("  detector         {f}\n"));
    }
    if let Some(e) = &r.error {
        h.push_str(&format!("  error[{}]        {}\n", e.code, e.message));
    }
    if let Some(t) = &r.timing {
        let p = t.phases;
        h.push_str(&format!(
            "  wall time        {} s ({} steps/s): setup {} s, run {} s, files {} s; CPU {}\n",
            quantity(t.wall_s, 3),
            quantity(t.steps_per_s, 0),
            quantity(p.setup_s, 3),
            quantity(p.run_s, 3),
            quantity(p.files_s, 3),
            t.cpu_s
                .map_or("unknown".to_string(), |c| format!("{} s", quantity(c, 3)))
        ));
    }
    if let Some(c) = &r.config {
        h.push_str(&format!(
            "  step             dt = {} s ({}), time limit {} s ({})\n",
            hexa_exec::fmt_real(c.dt_s.value),
            origin(&c.dt_s.origin),
            hexa_exec::fmt_real(c.until_s.value),
            origin(&c.until_s.origin)
        ));
        // The overrides, by where they came from: the scenario's `[params]`, then `--set`.
        let mut groups: Vec<(String, Vec<String>)> = Vec::new();
        for p in &c.params {
            let from = match &p.origin {
                OriginReport::Scenario { .. } => "the scenario's [params]".to_string(),
                OriginReport::CommandLine { .. } => "--set".to_string(),
                OriginReport::Default => "default".to_string(),
                study @ OriginReport::Study { .. } => origin(study),
            };
            let value = format!("{} = {}", p.name, hexa_exec::fmt_value(&p.value));
            match groups.last_mut() {
                Some((f, values)) if *f == from => values.push(value),
                _ => groups.push((from, vec![value])),
            }
        }
        if !groups.is_empty() {
            let groups: Vec<String> = (groups.iter())
                .map(|(from, values)| format!("{} ({from})", values.join(", ")))
                .collect();
            h.push_str(&format!("  parameters       {}\n", groups.join("; ")));
        }
    }
    if let Some(n) = &r.noise {
        let from = match &n.origin {
            OriginReport::CommandLine { option } => format!("seed from {option}"),
            OriginReport::Scenario { line, .. } => format!("the scenario's [noise], line {line}"),
            OriginReport::Default => "default".to_string(),
            study @ OriginReport::Study { .. } => origin(study),
        };
        h.push_str(&format!(
            "  noise            obstacle points σ {} m, missed with p {}, position σ {} m, seed {} ({from})\n",
            n.obstacle_sigma_m, n.miss_probability, n.reference_sigma_m, n.seed
        ));
    }
    h
}

/// The mode sequence (behaviours, and sliding modes `a|b`) with repeats folded
/// (`a ×3 → (b → c) ×40 → d`) and, past 24 parts, its middle elided.
fn compress(names: &[&str]) -> String {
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
