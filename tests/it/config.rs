//! A run's configuration, resolved once (`hexa::config`): which scenario, `dt`, the time limit
//! and the parameter overrides, each with where it came from; and the commands that use it
//! (`hexa run`, `hexa check --scenario --dt`).

use super::cli::{run as hexa, Ran};
use hexa::config::{Config, ConfigError, Origin, Place, Request, Setting};
use hexa_core::sema::model::{Model, Value};

fn text(path: &str) -> String {
    std::fs::read_to_string(crate::at(format!("{}/{path}", root!()))).unwrap()
}

fn param(model: &Model, name: &str) -> Value {
    model.params.iter().find(|p| p.name == name).unwrap().value
}

/// A robot automaton whose own `v0` breaks its `require`; Table 2's (sim1's) `v0 = 0.05` keeps it.
const FAST: &str = "automaton fast\nparam v0 = 0.9\nrequire v0 <= 0.06, \"too fast\"\ninput p: vec2 from robot.reference\noutput velocity: vec2 to robot.reference_velocity\nbehaviour go { velocity = [0, v0] }\ninitial go\n";

#[test]
fn the_embedded_scenario_sets_its_params_dt_and_duration_with_their_lines() {
    let config = Config::resolve(&Request {
        automaton: FAST,
        default_world: true,
        ..Request::default()
    })
    .unwrap();
    let s = config.scenario.as_ref().unwrap();
    assert!(s.embedded && s.scenario.name == "sim1");
    let model = config.model().expect("sim1's v0 = 0.05 meets the require");
    assert_eq!(param(model, "v0"), Value::Real(0.05));
    let v0 = config.params.iter().find(|p| p.name == "v0").unwrap();
    let sim1 = text("examples/scenarios/sim1.toml");
    let line = sim1.lines().position(|l| l.starts_with("v0 =")).unwrap() + 1;
    assert!(
        matches!(v0.origin, Origin::Scenario { line: l, column: 1, .. } if l == line),
        "{:?}",
        v0.origin
    );
    assert!(matches!(config.dt.origin, Origin::Scenario { .. }));
    assert_eq!((config.dt.value, config.until.value), (0.01, 60.0));
    // `hexa check` without `--scenario` checks the file's own values.
    let own = Config::resolve(&Request {
        automaton: FAST,
        ..Request::default()
    })
    .unwrap();
    assert!(own.scenario.is_none() && own.loaded.has_errors());
    assert_eq!(own.dt.origin, Origin::Default);
}

#[test]
fn the_command_line_wins_over_the_scenario_and_says_so() {
    let set = ["v0=0.02".parse().unwrap()];
    let sim2 = text("examples/scenarios/sim2.toml");
    let config = Config::resolve(&Request {
        automaton: &text("automata/navigation.ha"),
        scenario: Some(&sim2),
        default_world: true,
        dt: Some(Setting::command_line("--dt", 0.005)),
        set: &set,
        ..Request::default()
    })
    .unwrap();
    let model = config.model().unwrap();
    assert_eq!(param(model, "v0"), Value::Real(0.02));
    assert_eq!(param(model, "c"), Value::Real(0.4), "sim2's c");
    let origin = |name: &str| {
        &config
            .params
            .iter()
            .find(|p| p.name == name)
            .unwrap()
            .origin
    };
    assert_eq!(origin("v0"), &Origin::CommandLine("--set v0=0.02".into()));
    assert!(matches!(origin("c"), Origin::Scenario { .. }));
    assert_eq!(config.params.iter().filter(|p| p.name == "v0").count(), 1);
    assert_eq!(config.dt.value, 0.005);
    assert_eq!(config.dt.origin, Origin::CommandLine("--dt".into()));
    assert_eq!(config.until.value, 150.0, "sim2's duration");
    let options = config.options();
    assert_eq!((options.dt_s, options.until_s), (0.005, 150.0));
}

#[test]
fn a_scenario_param_the_automaton_does_not_declare_is_a_warning_at_its_line() {
    // sim1 sets `lambda`; hard_switch has none. The run goes on in sim1 with the rest.
    let sim1 = text("examples/scenarios/sim1.toml");
    let config = Config::resolve(&Request {
        automaton: &text("examples/findings/hard_switch.ha"),
        scenario: Some(&sim1),
        ..Request::default()
    })
    .unwrap();
    assert!(config.model().is_some());
    assert_eq!(config.problems.len(), 1, "{:?}", config.problems);
    let p = &config.problems[0];
    assert_eq!(p.place, Place::Scenario);
    assert_eq!(p.unused_entry.as_deref(), Some("lambda"));
    assert!(!p.diagnostic.is_error());
    assert!(
        p.diagnostic.message.contains("`lambda`"),
        "{:?}",
        p.diagnostic
    );
    assert!(config.params.iter().all(|p| p.name != "lambda"));
    assert!(config.params.iter().any(|p| p.name == "v0"));
    assert_eq!(config.outcome(false), hexa::Outcome::Clean);
    assert_eq!(config.outcome(true), hexa::Outcome::Findings);
}

/// The embedded simulation I is chosen for the user: an automaton that is not the paper's is
/// not told of the paper's parameters it does not declare.
#[test]
fn the_embedded_scenario_warns_of_no_param_the_automaton_does_not_declare() {
    for file in ["examples/findings/hard_switch.ha", "tests/lang/bug2.ha"] {
        let config = Config::resolve(&Request {
            automaton: &text(file),
            default_world: true,
            ..Request::default()
        })
        .unwrap();
        assert!(config.scenario.as_ref().unwrap().embedded);
        assert!(config.problems.is_empty(), "{file}: {:?}", config.problems);
        assert_eq!(config.outcome(true), hexa::Outcome::Clean, "{file}");
    }
}

/// A given scenario's entries that the automaton does not declare: one line naming them all,
/// in the order of the scenario's lines; `--verbose` shows each as a warning at its line, in
/// that order.
#[test]
fn unused_scenario_params_are_one_line_and_each_at_its_line_with_verbose() {
    // sim1's `[params]`: zeta, c, eps, lambda, v0, d_o; bug2 declares v0 and d_o only.
    let args = [
        "tests/lang/bug2.ha",
        "--scenario",
        "examples/scenarios/sim1.toml",
    ];
    let (code, _, err) = crate::cli::run(&[&["check"], &args[..]].concat());
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("warning[override]"))
        .collect();
    assert_eq!(
        lines,
        [
            "warning[override]: 4 entries of `examples/scenarios/sim1.toml`'s `[params]` are not \
          parameters of this automaton, left out: `zeta`, `c`, `eps`, `lambda` (`--verbose` \
          shows each)"
        ],
        "{err}"
    );
    let (code, _, err) = crate::cli::run(&[&["check"], &args[..], &["--verbose"]].concat());
    assert_eq!(code, 0, "{err}");
    let at: Vec<&str> = (err.lines())
        .filter_map(|l| l.trim().strip_prefix("--> examples/scenarios/sim1.toml:"))
        .collect();
    assert_eq!(at, ["28:1", "29:1", "30:1", "31:1"], "{err}");
    assert_eq!(err.matches("warning[override]").count(), 4, "{err}");
    // The run says the same; with the embedded scenario, nothing.
    let (code, _, err) = crate::cli::run(&["run", args[0], args[1], args[2], "--until", "0.1"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(err.matches("warning[override]").count(), 1, "{err}");
    let (code, _, err) = crate::cli::run(&["run", args[0], "--until", "0.1"]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "{err}");
}

#[test]
fn an_override_that_cannot_apply_is_an_error_where_its_value_came_from() {
    let set = ["lambda=[1, 2]".parse().unwrap(), "nope=1".parse().unwrap()];
    let scenario = "name = \"s\"\ngoal = [0, 1]\n\n[params]\nv0 = [1, 2]\nzeta = 5\n";
    let config = Config::resolve(&Request {
        automaton: &text("automata/navigation.ha"),
        scenario: Some(scenario),
        set: &set,
        ..Request::default()
    })
    .unwrap();
    assert!(config.model().is_none());
    assert_eq!(config.outcome(false), hexa::Outcome::Malformed);
    let places: Vec<&Place> = config.problems.iter().map(|l| &l.place).collect();
    assert_eq!(
        places,
        [
            &Place::Scenario,
            &Place::CommandLine("--set lambda=[1, 2]".into()),
            &Place::CommandLine("--set nope=1".into()),
        ]
    );
    let d = &config.problems[0].diagnostic;
    assert_eq!(
        &scenario[d.span.start as usize..d.span.end as usize],
        "v0 = [1, 2]"
    );
    assert!(
        d.message.contains("`params.v0`") && d.message.contains("`real`"),
        "{d:?}"
    );
    let d = &config.problems[2].diagnostic;
    assert!(d.message.contains("no parameter `nope`"), "{d:?}");
    assert!(config.problems.iter().all(|l| l.diagnostic.is_error()));
}

#[test]
fn a_broken_scenario_or_setting_is_an_error_with_its_origin() {
    let nav = text("automata/navigation.ha");
    let e = Config::resolve(&Request {
        automaton: &nav,
        scenario: Some("name = 3\n"),
        ..Request::default()
    })
    .unwrap_err();
    assert!(
        matches!(
            e,
            ConfigError::Scenario {
                embedded: false,
                ..
            }
        ),
        "{e:?}"
    );
    let e = Config::resolve(&Request {
        automaton: &nav,
        dt: Some(Setting::command_line("--dt", -1.0)),
        ..Request::default()
    })
    .unwrap_err();
    let ConfigError::Setting { name, origin, .. } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(
        (name.as_str(), origin),
        ("dt", &Origin::CommandLine("--dt".into()))
    );
}

#[test]
fn hexa_run_in_the_embedded_scenario_is_the_run_with_sim1_given() {
    // Before, the embedded scenario's `[params]` were never applied: hard_switch ran (and
    // chattered, exit 1) without `--scenario`, and was refused (exit 2) with sim1.toml given.
    let embedded = hexa(&[
        "run",
        "examples/findings/hard_switch.ha",
        "--format",
        "json",
    ]);
    let given = hexa(&[
        "run",
        "examples/findings/hard_switch.ha",
        "--format",
        "json",
        "--scenario",
        "examples/scenarios/sim1.toml",
    ]);
    assert_eq!(embedded.0, 1, "{}", embedded.2);
    assert_eq!(given.0, 1, "{}", given.2);
    let summary = |(_, out, _): &Ran| {
        let mut v: serde_json::Value = serde_json::from_str(out).unwrap();
        // All but the command's time.
        for key in ["wall_s", "cpu_s", "steps_per_s", "phases"] {
            v.as_object_mut().unwrap().remove(key);
        }
        v
    };
    assert_eq!(summary(&embedded), summary(&given));
    assert_eq!(summary(&given)["end"]["kind"], "chattering");
    // The given scenario warns that `lambda` is not used (in one line); the embedded one,
    // chosen for the user, does not.
    assert!(!embedded.2.contains("warning[override]"), "{}", embedded.2);
    assert!(
        given
            .2
            .contains("warning[override]: 1 entry of `examples/scenarios/sim1.toml`'s")
            && given.2.contains("`lambda`"),
        "{}",
        given.2
    );
    for (_, _, err) in [&embedded, &given] {
        assert!(!err.contains("--set"), "{err}");
    }
    // The robot automaton whose own v0 breaks its require runs with sim1's.
    let (_dir, fast) = super::cli::temp_file("fast.ha", FAST.as_bytes());
    let (code, _, err) = hexa(&["run", &fast, "--quiet", "--until", "1"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn an_unknown_set_is_an_error_on_the_command_line_and_a_bad_scenario_param_at_its_line() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let csv = dir.join("nav.csv");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"bad\"\ngoal = [0, 1]\n\n[params]\nv0 = [1, 2]\n",
    )
    .unwrap();
    let (code, _, err) = hexa(&[
        "run",
        "automata/navigation.ha",
        "--set",
        "lamda=1",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`--set lamda=1`: `navigation` has no parameter `lamda`")
            && err.contains("command line:1:7")
            && err.contains("did you mean `lambda`?"),
        "{err}"
    );
    let (code, _, err) = hexa(&[
        "run",
        "automata/navigation.ha",
        "--scenario",
        bad.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.toml:5:1") && err.contains("`params.v0` gives a `vec2`"),
        "{err}"
    );
    // Nothing is written for a run whose configuration is not valid.
    assert!(!csv.exists());
    assert_eq!(super::cli::names_in(dir), ["bad.toml"]);
}

#[test]
fn a_step_too_long_for_the_gait_is_shown_where_it_was_set() {
    let (_dir, slow) =
        super::cli::temp_file("slow.toml", b"name = \"slow\"\ngoal = [0, 1]\ndt = 0.9\n");
    let (code, _, err) = hexa(&["run", "automata/navigation.ha", "--dt", "0.9"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--dt 0.9") && err.contains("gait"), "{err}");
    let (code, _, err) = hexa(&["run", "automata/navigation.ha", "--scenario", &slow]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("slow.toml:3:6") && err.contains("gait"),
        "{err}"
    );
}

#[test]
fn hexa_check_checks_the_automaton_that_runs_in_the_scenario_with_its_dt() {
    let (_dir, slow) = super::cli::temp_file(
        "slow.toml",
        b"name = \"slow\"\ngoal = [0, 1]\n\n[params]\nv0 = 0.01\nlambda = 1\nkappa = 2\n",
    );
    let slow = slow.as_str();
    // The file's own values are clean; the scenario's v0 breaks the require.
    assert_eq!(hexa(&["check", "automata/navigation.ha"]).0, 0);
    let (code, _, err) = hexa(&["check", "automata/navigation.ha", "--scenario", slow]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("error[require]") && err.contains("v0 = 0.01"),
        "{err}"
    );
    assert!(
        err.contains("warning[override]: 1 entry of") && err.contains("`kappa`"),
        "{err}"
    );
    let args = [
        "check",
        "automata/navigation.ha",
        "--scenario",
        slow,
        "--verbose",
    ];
    let (_, _, err) = hexa(&args);
    assert!(
        err.contains("warning[override]") && err.contains("slow.toml:7:1"),
        "{err}"
    );
    // `--set` wins over the scenario.
    let (code, _, err) = hexa(&[
        "check",
        "automata/navigation.ha",
        "--scenario",
        slow,
        "--set",
        "v0=0.05",
    ]);
    assert_eq!(code, 0, "{err}");
    // JSON: the warning names the scenario file and its line.
    let (_, out, _) = hexa(&[
        "check",
        "automata/navigation.ha",
        "--scenario",
        slow,
        "--set",
        "v0=0.05",
        "--format",
        "json",
    ]);
    // The searches the analysis left open follow as lines of their own kind.
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|j| j["kind"] == "finding")
        .collect();
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert_eq!(lines[0]["file"], slow);
    assert_eq!(
        (lines[0]["line"].as_u64(), lines[0]["severity"].as_str()),
        (Some(7), Some("warning"))
    );
    // `--dt` is the checker's step: a long one can jump over navigation.ha's fat guard.
    let (_, _, err) = hexa(&["check", "automata/navigation.ha", "--dt", "1"]);
    assert!(err.contains("warning[thin-fat-guard]"), "{err}");
    let (_, _, err) = hexa(&["check", "automata/navigation.ha"]);
    assert!(!err.contains("warning[thin-fat-guard]"), "{err}");
    let (code, _, err) = hexa(&["check", "automata/navigation.ha", "--dt", "-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("--dt must be"), "{err}");
}

/// A scenario's `[detectors]`: the executor's options of a world, under the command line's.
const DETECTORS: &str = "name = \"d\"\ngoal = [0, 1]\n\n[detectors]\nmax_jumps = 7\non_chatter = \"warn\"\nstall_window = 2.5\n";

#[test]
fn every_executor_option_is_resolved_once_with_its_origin() {
    use hexa::exec::named::{ChatterMode, Key, Named};
    use hexa::exec::DetectorAction;
    let nav = text("automata/navigation.ha");
    let config = Config::resolve(&Request {
        automaton: &nav,
        scenario: Some(DETECTORS),
        exec: vec![Setting::command_line(
            "--on-chatter",
            Named::OnChatter(ChatterMode::Slide),
        )],
        ..Request::default()
    })
    .unwrap();
    // Every option once, in the table's order: the command line's, the scenario's, the default.
    let keys: Vec<Key> = config.exec.iter().map(|s| s.value.key()).collect();
    assert_eq!(keys, Key::ALL);
    // At the value: line and column.
    let at = |key: &str, o: &Origin| {
        let line = DETECTORS.lines().position(|l| l.starts_with(key)).unwrap() + 1;
        matches!(o, Origin::Scenario { line: l, column, .. } if *l == line && *column == key.len() + 4)
    };
    assert!(at("max_jumps", config.origin(Key::MaxJumps)));
    assert!(at("stall_window", config.origin(Key::StallWindow)));
    assert_eq!(
        config.origin(Key::OnChatter),
        &Origin::CommandLine("--on-chatter".into())
    );
    assert_eq!(config.origin(Key::ChatterCount), &Origin::Default);
    let o = config.options();
    assert_eq!((o.max_jumps, o.stall.window_s), (7, 2.5));
    assert!(o.chatter.slide && o.chatter.action == DetectorAction::Stop);
    assert_eq!(
        o.chatter.count,
        hexa::exec::Options::default().chatter.count
    );

    // Out of its range: an error where it was given, by the key the file has.
    let zero = DETECTORS.replace("max_jumps = 7", "max_jumps = 0");
    let e = Config::resolve(&Request {
        automaton: &nav,
        scenario: Some(&zero),
        ..Request::default()
    })
    .unwrap_err();
    let ConfigError::Setting { name, origin, .. } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(name, "detectors.max_jumps");
    assert!(at("max_jumps", origin), "{origin:?}");
    assert_eq!(
        e.to_string(),
        "`detectors.max_jumps` must be a whole number from 1 to 1000000, not 0"
    );
    // `event_tol` is checked against the run's step, wherever that came from.
    let e = Config::resolve(&Request {
        automaton: &nav,
        scenario: Some(DETECTORS),
        dt: Some(Setting::command_line("--dt", 1e-9)),
        exec: vec![Setting::command_line("--event-tol", Named::EventTol(1e-6))],
        ..Request::default()
    })
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "--event-tol must be a number of seconds from 1e-12 up to, not including, the step dt = 1e-9 s, not 1e-6"
    );
}

#[test]
fn a_scenarios_detectors_reach_hexa_run_and_check_and_a_bad_one_is_shown_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    // hard_switch chatters on sim1 and stops there; the scenario's `on_chatter = "warn"` lets it
    // run on, and the command line's `--on-chatter stop` wins over that.
    let sim1 = text("examples/scenarios/sim1.toml");
    std::fs::write(
        path("warn.toml"),
        format!("{sim1}\n[detectors]\non_chatter = \"warn\"\n"),
    )
    .unwrap();
    let hard = "examples/findings/hard_switch.ha";
    let end = |args: &[&str]| {
        let (_, out, _) =
            hexa(&[&["run", hard, "--format", "json", "--until", "5"][..], args].concat());
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        v["end"]["kind"].as_str().unwrap().to_string()
    };
    assert_eq!(end(&[]), "chattering");
    assert_eq!(end(&["--scenario", &path("warn.toml")]), "time-limit");
    assert_eq!(
        end(&["--scenario", &path("warn.toml"), "--on-chatter", "stop"]),
        "chattering"
    );

    // A value out of its range, and one of the wrong kind: refused by `hexa run` and `hexa
    // check` alike, at its line and column, before anything runs (exit 2).
    for (entry, said) in [
        (
            "stall_switches = 1",
            "`detectors.stall_switches` must be a whole number, at least 2, not 1",
        ),
        (
            "max_jumps = 2.5",
            "`detectors.max_jumps` must be a whole number, not 2.5",
        ),
        (
            "on_zeno = \"slide\"",
            "`detectors.on_zeno` must be \"warn\" or \"stop\", not \"slide\"",
        ),
    ] {
        let scenario = path("bad.toml");
        std::fs::write(
            &scenario,
            format!("name = \"b\"\ngoal = [0, 1]\n[detectors]\n{entry}\n"),
        )
        .unwrap();
        let column = entry.find('=').unwrap() + 3;
        for command in ["run", "check"] {
            let (code, _, err) =
                hexa(&[command, "automata/navigation.ha", "--scenario", &scenario]);
            assert_eq!(code, 2, "{command} {entry}: {err}");
            assert!(
                err.contains(said) && err.contains(&format!("bad.toml:4:{column}")),
                "{command} {entry}: {err}"
            );
        }
    }
    // A key the table does not have: the keys it has.
    std::fs::write(
        path("bad.toml"),
        "name = \"b\"\ngoal = [0, 1]\n[detectors]\nmax_jump = 3\n",
    )
    .unwrap();
    let (code, _, err) = hexa(&[
        "run",
        "automata/navigation.ha",
        "--scenario",
        &path("bad.toml"),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("unknown key `detectors.max_jump`") && err.contains("`max_jumps`"),
        "{err}"
    );
}
