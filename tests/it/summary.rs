//! `hexa run`'s summary: the JSON object (the end, the sequence, the switches by edge, errors
//! before the run) and the text for people (switches under one heading, numbers in scientific
//! notation where long, the final pose, the goal against its radius, no progress bar off a
//! terminal).

use super::cli::{run as hexa, Ran};

fn json((_, text, _): &Ran) -> serde_json::Value {
    assert_eq!(text.lines().count(), 1, "one object on stdout: {text}");
    serde_json::from_str(text).unwrap()
}

#[test]
fn the_json_summary_has_the_end_the_sequence_and_the_switches_as_data() {
    let out = hexa(&[
        "run",
        "automata/navigation.ha",
        "--quiet",
        "--format",
        "json",
    ]);
    assert_eq!(out.0, 0, "{}", out.2);
    let v = json(&out);
    let end = &v["end"];
    assert_eq!(end["kind"], "at-rest");
    assert_eq!(end["behaviour"], "arrived");
    assert_eq!(end["t_s"], v["t_end"]);
    assert_eq!(end["message"], "arrived: at rest in `arrived`");
    let sequence = v["sequence"].as_array().unwrap();
    let names: Vec<&str> = sequence
        .iter()
        .map(|e| e["behaviour"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "goal_attraction",
            "follow_cw",
            "goal_attraction",
            "follow_ccw",
            "goal_attraction",
            "arrived"
        ]
    );
    let times: Vec<f64> = sequence
        .iter()
        .map(|e| e["t_s"].as_f64().unwrap())
        .collect();
    assert_eq!(times[0], 0.0);
    assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
    // Every edge, by its label, with its source, target and count.
    let switches = v["switches"].as_object().unwrap();
    assert_eq!(switches.len(), 10);
    let cw = &switches["goal_attraction -> follow_cw"];
    assert_eq!(cw["source"], "goal_attraction");
    assert_eq!(cw["target"], "follow_cw");
    assert_eq!(cw["count"], 1);
    assert_eq!(switches["any -> arrived"]["source"], "any");
    assert_eq!(switches["goal_attraction -> avoid_obstacle"]["count"], 0);
    let total: u64 = switches
        .values()
        .map(|s| s["count"].as_u64().unwrap())
        .sum();
    assert_eq!(total as usize, sequence.len() - 1);
    assert_eq!(v["goal_reached"], true);
    assert_eq!(v["goal_radius_m"], 0.01);
    assert!(v["final_pose"]["y_m"].as_f64().unwrap() > 1.2, "{v}");
}

#[test]
fn edges_with_one_label_are_told_apart_and_zeno_ends_carry_their_times() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = dir.join("two.ha");
    std::fs::write(
        &file,
        "automaton two\nvar x: real = 0\nbehaviour a { der x = 1 }\nbehaviour b { der x = -1 }\n\
         initial a\na -> b when x > 1\na -> b when x < -1\nb -> a when x < 0\n",
    )
    .unwrap();
    let out = hexa(&[
        "run",
        file.to_str().unwrap(),
        "--quiet",
        "--format",
        "json",
        "--until",
        "5",
    ]);
    let v = json(&out);
    let switches = v["switches"].as_object().unwrap();
    assert_eq!(switches.len(), 3, "{switches:?}");
    assert_eq!(switches["a -> b (1st)"]["edge"], 0);
    assert_eq!(switches["a -> b (2nd)"]["edge"], 1);
    assert_eq!(switches["a -> b (1st)"]["count"], 2);
    assert_eq!(switches["a -> b (2nd)"]["count"], 0);
    assert_eq!(switches["b -> a"]["count"], 2);
    assert_eq!(v["end"]["kind"], "time-limit");
    let out = hexa(&[
        "run",
        "examples/findings/bouncing_ball.ha",
        "--quiet",
        "--format",
        "json",
    ]);
    let end = &json(&out)["end"];
    assert_eq!(end["kind"], "zeno");
    assert_eq!(end["behaviour"], "fall");
    let acc = end["accumulation_t_s"].as_f64().unwrap();
    assert!((acc - 4.0637).abs() < 1e-3, "{end}");
    assert!(end["last_switch_t_s"].as_f64().unwrap() < acc);
}

#[test]
fn a_run_refused_before_it_starts_is_one_json_error() {
    for (args, code, exit) in [
        (&["run", "no-such-file.ha"][..], "io", 2),
        (
            &["run", "automata/navigation.ha", "--dt", "-1"][..],
            "options",
            2,
        ),
        (
            &["run", "automata/navigation.ha", "--dt", "0.9"][..],
            "options",
            2,
        ),
        (
            &["run", "automata/thermostat.ha", "--out-dt", "0.015"][..],
            "options",
            2,
        ),
        (
            &["run", "automata/navigation.ha", "--set", "v0=0.01"][..],
            "require",
            1,
        ),
    ] {
        let mut all = args.to_vec();
        all.extend(["--format", "json"]);
        let out = hexa(&all);
        assert_eq!(out.0, exit, "{args:?}: {}", out.2);
        let v = json(&out);
        assert_eq!(v["kind"], "error", "{args:?}");
        assert_eq!(v["code"], code, "{args:?}: {v}");
        assert!(!v["message"].as_str().unwrap().is_empty());
        // The human text is still on stderr.
        assert!(out.2.contains("error"), "{args:?}");
    }
    let out = hexa(&[
        "run",
        "automata/navigation.ha",
        "--set",
        "v0=0.01",
        "--format",
        "json",
    ]);
    let d = &json(&out)["diagnostics"][0];
    assert_eq!(d["code"], "require");
    assert_eq!(d["file"], "automata/navigation.ha");
    assert_eq!(d["line"], 14);
}

#[test]
fn the_summary_for_people_lists_switches_once_and_writes_long_numbers_with_an_exponent() {
    let (_, text, _) = hexa(&["run", "examples/findings/hard_switch.ha", "--quiet"]);
    let headings = text
        .lines()
        .filter(|l| l.trim_start().starts_with("switches"))
        .count();
    assert_eq!(headings, 1, "{text}");
    assert!(
        text.contains("\n  switches\n    25 × goal_attraction -> avoid_obstacle\n"),
        "{text}"
    );
    // The chattering rate, not as a ten-digit integer.
    assert!(text.contains("e9 per second"), "{text}");
    assert!(!text.contains("1405914209"), "{text}");
    assert!(
        text.contains("not reached: outside the goal radius 0.0100 m"),
        "{text}"
    );
    assert!(text.contains("final pose       x = "), "{text}");

    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = dir.join("still.ha");
    std::fs::write(
        &file,
        "automaton still\nvar x: real = 0\nbehaviour a { der x = 1 }\ninitial a\n",
    )
    .unwrap();
    let (_, text, _) = hexa(&[
        "run",
        file.to_str().unwrap(),
        "--quiet",
        "--dt",
        "1e168",
        "--until",
        "1e170",
    ]);
    assert!(text.contains("simulated time   1.000e170 s in "), "{text}");
    assert!(text.contains("switches         none"), "{text}");
    assert!(text.lines().all(|l| l.len() < 200), "{text}");
}

#[test]
fn the_goal_is_judged_against_the_scenarios_radius_apart_from_how_the_run_ended() {
    let (_, text, _) = hexa(&["run", "automata/navigation.ha", "--quiet"]);
    assert!(text.contains("arrived: at rest in `arrived`"), "{text}");
    assert!(
        text.contains("reached: within the goal radius 0.0100 m"),
        "{text}"
    );
    // A scenario without `goal_radius`: the distance, and no verdict.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let sim1 = std::fs::read_to_string(crate::at("examples/scenarios/sim1.toml")).unwrap();
    let scenario = dir.join("no_radius.toml");
    let text: String = sim1
        .lines()
        .filter(|l| !l.starts_with("goal_radius"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&scenario, text).unwrap();
    let (_, text, _) = hexa(&[
        "run",
        "automata/navigation.ha",
        "--quiet",
        "--scenario",
        scenario.to_str().unwrap(),
        "--until",
        "5",
    ]);
    assert!(text.contains("time limit"), "{text}");
    assert!(
        text.contains("the scenario declares no goal_radius"),
        "{text}"
    );
    let out = hexa(&[
        "run",
        "automata/navigation.ha",
        "--quiet",
        "--scenario",
        scenario.to_str().unwrap(),
        "--until",
        "5",
        "--format",
        "json",
    ]);
    let v = json(&out);
    assert_eq!(v["goal_reached"], serde_json::Value::Null);
    assert!(v["goal_distance_m"].as_f64().unwrap() > 0.5);
}

/// The summary's text for people and its JSON are one value: the JSON reads back into a
/// `hexa::report::RunReport` that writes the same JSON again, and whose text is the text `hexa
/// run` prints (but for the wall-time line: two runs take different times). So everything the
/// text says, the JSON holds.
#[test]
fn the_text_and_the_json_of_a_run_are_one_value() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let sim1 = std::fs::read_to_string(crate::at("examples/scenarios/sim1.toml")).unwrap();
    let noisy = write(
        "noisy.toml",
        &format!("{sim1}\n[noise]\nobstacle_sigma = 0.01\nmiss_probability = 0.2\nseed = 7\n"),
    );
    let nan = write(
        "nan.ha",
        "automaton nan\nvar x: real = 1\nbehaviour a { der x = -1 }\ninitial a\na -> a when ln(x) > 5\n",
    );
    let out_of_range = write(
        "range.ha",
        "automaton range\nvar x: real = 0 in [0, 1]\nbehaviour a { der x = 1 }\ninitial a\n",
    );
    let cases: [&[&str]; 7] = [
        // A robot run that arrives, its settings from the embedded scenario.
        &["automata/navigation.ha"],
        // Sliding intervals.
        &["examples/findings/hard_switch.ha", "--on-chatter", "slide"],
        // Stopped by the Zeno detector.
        &["examples/findings/bouncing_ball.ha"],
        // A closed automaton, its settings from the command line.
        &["automata/thermostat.ha", "--until", "5", "--dt", "0.02"],
        // Noise, and a parameter set on the command line over the scenario's.
        &[
            "automata/navigation.ha",
            "--scenario",
            &noisy,
            "--set",
            "d_o=0.21",
            "--until",
            "5",
        ],
        // An error.
        &[&nan],
        // A warning.
        &[&out_of_range, "--until", "3"],
    ];
    let untimed = |text: &str| -> Vec<String> {
        text.lines()
            .filter(|l| !l.starts_with("  wall time"))
            .map(str::to_string)
            .collect()
    };
    for args in cases {
        let run = |extra: &[&str]| hexa(&[&["run", "--quiet"], args, extra].concat());
        let (text, json) = (run(&[]), run(&["--format", "json"]));
        assert_eq!(text.0, json.0, "{args:?}");
        let value: serde_json::Value = serde_json::from_str(&json.1).unwrap();
        let report: hexa::report::RunReport = serde_json::from_value(value.clone())
            .unwrap_or_else(|e| panic!("{args:?}: {e}: {value}"));
        assert_eq!(serde_json::to_value(&report).unwrap(), value, "{args:?}");
        let rendered = hexa_cli::report::text(&report);
        let printed = &text.1;
        assert_eq!(untimed(&rendered), untimed(printed), "{args:?}");
        // The wall-time line is the report's too.
        let timing = report.timing.expect("hexa run measures its time");
        let wall = format!(
            "  wall time        {} s (",
            hexa::exec::fmt_quantity(timing.wall_s, 3)
        );
        assert!(rendered.contains(&wall), "{rendered}");
        assert!(printed.contains("  wall time        "), "{printed}");
    }
}

/// `wall_s` is the whole command's: from its start until its files are closed, the trace
/// drained and the plots drawn. Its phases are consecutive, each measured by the same clock,
/// so their sum is the wall time; one taken before the files were closed would fall short of
/// it.
#[test]
fn the_wall_time_runs_until_the_files_are_closed() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let out = hexa(&[
        "run",
        "automata/navigation.ha",
        "--quiet",
        "--format",
        "json",
        "--out",
        &path("trace.csv"),
        "--events",
        &path("events.jsonl"),
        "--plot",
        &path("paths.svg"),
        "--html",
        &path("replay.html"),
    ]);
    assert_eq!(out.0, 0, "{}", out.2);
    let v = json(&out);
    let number = |x: &serde_json::Value| x.as_f64().unwrap_or_else(|| panic!("{v}"));
    let wall = number(&v["wall_s"]);
    let phases = ["setup_s", "run_s", "files_s"].map(|p| number(&v["phases"][p]));
    assert!(phases.iter().all(|&p| p > 0.0), "{phases:?}");
    // The sum of three roundings of the same clock's differences, to 1e-9 s.
    let sum: f64 = phases.iter().sum();
    assert!(
        (wall - sum).abs() <= 1e-9,
        "wall {wall} s, phases {phases:?}"
    );
    let cpu = number(&v["cpu_s"]);
    assert!(cpu.is_finite() && cpu >= 0.0, "{cpu}");
    let steps = number(&v["steps"]);
    assert!((number(&v["steps_per_s"]) - steps / wall).abs() <= 1e-6 * steps / wall);
    for name in ["trace.csv", "events.jsonl", "paths.svg", "replay.html"] {
        assert!(dir.path().join(name).is_file(), "{name}");
    }
}
