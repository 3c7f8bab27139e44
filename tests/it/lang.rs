//! The language's helpers in use: Bug2 with its m-line (`line_dist`, `if`), a potential field
//! with its command limited in length (`limit`) and Bug0 with its leave condition
//! (`angle_between`, `sensor.goal_clearance`), written in `tests/lang/` with the helpers and no
//! workaround. Each loads without a diagnostic, checks without a finding, and reaches the goal
//! of simulation I. And a declaration that takes a built-in's name, which shadows it.

use super::baselines::{assert_arrives, assert_checks_clean};
use hexa::config::{Config, Request};

/// Each file and the helpers it must use.
const FILES: [(&str, &[&str]); 3] = [
    ("bug2", &["line_dist(", "if ", "limit("]),
    ("potential_field", &["limit(", "sensor.repulsion"]),
    (
        "bug0",
        &["angle_between(", "sensor.goal_clearance", "limit("],
    ),
];

#[test]
fn the_classic_algorithms_are_written_with_the_helpers_check_clean_and_arrive() {
    for (name, helpers) in FILES {
        let path = format!("{}/tests/lang/{name}.ha", root!());
        let src = std::fs::read_to_string(crate::at(&path)).unwrap();
        for h in helpers {
            assert!(src.contains(h), "{name}: does not use `{h}`");
        }
        assert_checks_clean(name, &src);
        // On the embedded scenario, simulation I. Some of its `[params]` (`c`, `zeta`, ...) are
        // not these files' parameters: left out.
        let config = Config::resolve(&Request {
            automaton: &src,
            default_world: true,
            ..Request::default()
        })
        .unwrap();
        assert_arrives(name, &config);
    }
}

// ---- a declaration shadows a built-in -------------------------------------------------------

/// The transitions of a run: when, and from which behaviour.
#[derive(Default)]
struct Switches(Vec<(f64, hexa::exec::Transition)>);

impl<S> hexa::exec::Observer<S> for Switches {
    fn record(&mut self, _: &hexa::exec::Record<'_, S>) {}
    fn event(&mut self, e: &hexa::exec::Event) {
        if let hexa::exec::Event::Transition(t) = e {
            self.0.push((t.t_s, t.clone()));
        }
    }
}

/// An automaton that declares `name` as `kind`, and whose first switch, from `a` (or from the
/// behaviour `name`) to `b`, comes at t = 0.5 s exactly when `name` means the declaration. With
/// `input` or `output`, it drives the robot.
fn declaring(kind: &str, name: &str) -> String {
    let one = "der x = 1".to_string();
    let (decl, flow, guard, start) = match kind {
        "param" => (
            format!("param {name} = 0.5"),
            one,
            format!("x >= {name}"),
            "a",
        ),
        "let" => (
            format!("let {name} = 0.25 + 0.25"),
            one,
            format!("x >= {name}"),
            "a",
        ),
        "var" => (
            format!("var {name}: real = 0"),
            format!("der x = 1\n    der {name} = 2"),
            format!("{name} >= 1"),
            "a",
        ),
        "guard" => (
            format!("guard {name} = x >= 0.5"),
            one,
            name.to_string(),
            "a",
        ),
        "behaviour" => (String::new(), one, "x >= 0.5".to_string(), name),
        "input" => (
            format!("input {name}: vec2 from scenario.goal"),
            one,
            format!("x >= {name}.x + 0.5"),
            "a",
        ),
        "output" => (String::new(), one, "x >= 0.5".to_string(), "a"),
        _ => unreachable!(),
    };
    let velocity = if kind == "output" { name } else { "velocity" };
    let robot = if kind == "input" || kind == "output" {
        format!("output {velocity}: vec2 to robot.reference_velocity = [0, 0]\n")
    } else {
        String::new()
    };
    let init = if kind == "input" {
        format!(" do x := {name}.x")
    } else {
        String::new()
    };
    format!(
        "automaton shadows\n{decl}\n{robot}var x: real = 0\n\
         behaviour {start} {{\n    {flow}\n}}\nbehaviour b {{ der x = 0 }}\n\
         initial {start}{init}\n{start} -> b when {guard}\n"
    )
}

/// A declaration of each built-in name and function (as `sema` lists them: a new built-in is
/// covered by itself) as each kind of declaration loads with one note, `shadowed-builtin`, at
/// the declaration, and runs with the declaration's meaning: its first switch at t = 0.5 s
/// (within one step, dt = 0.01 s).
#[test]
fn lang_a_declaration_of_every_builtin_name_shadows_it_and_runs_with_its_meaning() {
    use hexa::diag::{Code, Severity};
    let kinds = [
        "param",
        "let",
        "var",
        "guard",
        "behaviour",
        "input",
        "output",
    ];
    let names: Vec<&str> = hexa_core::sema::builtins().collect();
    assert!(names.contains(&"limit") && names.contains(&"pi") && names.contains(&"t"));
    for name in &names {
        for kind in kinds {
            let src = declaring(kind, name);
            let what = format!("{kind} {name}:\n{src}");
            let config = Config::resolve(&Request {
                automaton: &src,
                default_world: true,
                ..Request::default()
            })
            .unwrap_or_else(|e| panic!("{what}{e}"));
            let diags = &config.loaded.diagnostics;
            assert_eq!(diags.len(), 1, "{what}{diags:#?}");
            assert_eq!(diags[0].code, Code::ShadowedBuiltin, "{what}");
            assert_eq!(diags[0].severity, Severity::Note, "{what}");
            let at = &src[diags[0].span.start as usize..diags[0].span.end as usize];
            assert_eq!(at, *name, "{what}");
            assert_eq!(config.outcome(true), hexa::Outcome::Clean, "{what}");
            let model = config.model().unwrap();
            let code = hexa::compile(model, hexa::CompileOptions::default());
            let options = hexa::exec::Options {
                until_s: 1.0,
                ..config.options()
            };
            let mut switches = Switches::default();
            if let Some(s) = config.robot_scenario() {
                hexa::sim::run_scenario(model, &code, s, options, &mut switches)
                    .unwrap_or_else(|e| panic!("{what}{e}"));
            } else {
                let plant = &hexa::exec::NoPlant;
                hexa::exec::Executor::new(model, &code, plant, (), options)
                    .unwrap()
                    .run(&mut switches);
            }
            let first = switches
                .0
                .first()
                .unwrap_or_else(|| panic!("{what}no switch"));
            assert!((first.0 - 0.5).abs() <= 0.01 + 1e-9, "{what}{}", first.0);
            assert_eq!(model.behaviours[first.1.to.index()].name, "b", "{what}");
            if kind == "behaviour" {
                assert_eq!(model.behaviours[first.1.from.index()].name, *name);
            }
        }
    }
}

/// The two files of issue 27 that broke when `limit` became a function (a `param limit`, a
/// behaviour named `limit`) check with `--deny warnings` (the note stays a note) and run.
#[test]
fn lang_files_that_name_a_later_builtin_check_under_deny_warnings_and_run() {
    for file in [
        "tests/ui/shadowed_param.ha",
        "tests/ui/shadowed_behaviour.ha",
    ] {
        let (code, _, err) = crate::cli::run(&["check", file, "--deny", "warnings"]);
        assert_eq!(code, 0, "{file}: {err}");
        assert!(err.contains("note[shadowed-builtin]"), "{err}");
        assert!(!err.contains("makes this warning an error"), "{err}");
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("run.csv");
        let args = ["run", file, "--until", "2", "--out", out.to_str().unwrap()];
        let (code, _, err) = crate::cli::run(&args);
        assert_eq!(code, 0, "{file}: {err}");
        assert!(std::fs::read_to_string(&out)
            .unwrap()
            .starts_with("t_s,behaviour,"));
    }
}
