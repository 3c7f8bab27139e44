//! `docs/json.md` lists every JSON shape hexa writes, and this test holds the list to the types
//! they are serialised from: it serialises samples of each (every field set, and where a field
//! may be absent or `null`, a sample without it) and compares each ```` ```shape NAME ````
//! block of the page with the shape of its samples. `HEXA_BLESS=1` rewrites the blocks.
//!
//! A shape is a line per field: its path (`a.b`, `a[]` for an array's items, `<name>` for the
//! key of an object keyed by names), `?` where some sample lacks it, and the JSON types the
//! samples give it. A value of a type with a block of its own is named by it (`<witness>`) and
//! not expanded.

use hexa::diag::finding::{
    Accumulation, BandStep, Certificate, Confirmation, Corner, DwellBound, OnceCase, RunEnd,
    RunResult, SampledRange, Search, Standing, Witness,
};
use hexa::diag::json::{Finding, LabelAt, Place, SearchAt};
use hexa::diag::{Code, Diagnostic, Severity, Span, Value};
use hexa::report::*;
use serde_json::Value as Json;
use std::collections::{BTreeMap, BTreeSet};

const DOC: &str = "docs/json.md";

/// Where a value has a block of its own: the path within a block, and the block's name.
type Refs = &'static [(&'static str, &'static str)];

/// The shape of `samples`: per path, its types, and whether some sample lacks it.
fn shape(samples: &[Json], refs: Refs) -> String {
    let mut types: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    // How many samples have each object (a path's parent), to tell an absent field.
    let mut parents: BTreeMap<String, usize> = BTreeMap::new();
    fn walk(
        v: &Json,
        path: &str,
        refs: Refs,
        types: &mut BTreeMap<String, BTreeSet<String>>,
        seen: &mut BTreeMap<String, usize>,
        parents: &mut BTreeMap<String, usize>,
    ) {
        let ty = |name: &str| name.to_string();
        let named = refs.iter().find(|(p, _)| *p == path).map(|(_, n)| *n);
        let t = match (v, named) {
            (Json::Null, _) => ty("null"),
            (_, Some(name)) => format!("<{name}>"),
            (Json::Bool(_), _) => ty("boolean"),
            (Json::Number(n), _) if n.is_f64() => ty("number"),
            (Json::Number(_), _) => ty("integer"),
            // The tag of a variant is itself.
            (Json::String(tag), _) if path == "kind" || path == "event" => format!("{tag:?}"),
            (Json::String(_), _) => ty("string"),
            (Json::Array(items), _) => {
                for x in items {
                    walk(x, &format!("{path}[]"), refs, types, seen, parents);
                }
                ty("array")
            }
            (Json::Object(fields), _) => {
                *parents.entry(path.to_string()).or_default() += 1;
                for (k, x) in fields {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    *seen.entry(p.clone()).or_default() += 1;
                    walk(x, &p, refs, types, seen, parents);
                }
                ty("object")
            }
        };
        if !path.is_empty() {
            types.entry(path.to_string()).or_default().insert(t);
        }
    }
    for s in samples {
        walk(s, "", refs, &mut types, &mut seen, &mut parents);
    }
    let mut out = String::new();
    for (path, ts) in &types {
        // Only an object's own fields can be absent (an array's items are counted apart).
        let parent = match path.rfind('.') {
            Some(i) if !path.ends_with("[]") => &path[..i],
            None if !path.ends_with("[]") => "",
            _ => {
                out.push_str(&format!("{path}: {}\n", join(ts)));
                continue;
            }
        };
        let optional =
            seen.get(path).copied().unwrap_or(0) < parents.get(parent).copied().unwrap_or(0);
        let mark = if optional { "?" } else { "" };
        out.push_str(&format!("{path}{mark}: {}\n", join(ts)));
    }
    out
}

fn join(ts: &BTreeSet<String>) -> String {
    ts.iter().cloned().collect::<Vec<_>>().join(" | ")
}

fn json(v: &impl serde::Serialize) -> Json {
    hexa::diag::json::to_value(v)
}

fn witness() -> Witness {
    Witness {
        behaviour: Some("<behaviour>".into()),
        edge: Some("a -> c".into()),
        t_s: Some(1.5),
        dwell_s: Some(0.25),
        state: vec![("<name>".into(), Value::Real(0.5))],
        normal_components: vec![("<behaviour>".into(), -0.5)],
        corner: Some(Corner {
            surfaces: vec!["a -> b".into(), "b -> c".into()],
            normal_components: vec![("<behaviour>".into(), vec![0.5, -0.5])],
        }),
        band_step: Some(BandStep {
            rate_per_s: 2.0,
            dt_s: 0.01,
            band: 0.05,
        }),
        accumulation: Some(Accumulation {
            t_s: 4.06,
            ratio: 0.8,
            period: 1,
        }),
        run: Some(Confirmation::Off),
    }
}

fn diagnostic() -> Diagnostic {
    Diagnostic {
        severity: Severity::Warning,
        code: Code::Chattering,
        message: "`a` and `b` chatter".into(),
        span: Span::new(3, 9),
        label: Some("here".into()),
        secondary: Vec::new(),
        notes: Vec::new(),
        help: Some("add a band".into()),
        replacement: None,
        standing: Some(Standing::Witnessed),
        basis: "a confirming run".into(),
        witnesses: vec![witness()],
        certificate: Some(Certificate::Cut {
            edges: vec!["a -> b".into()],
        }),
    }
}

fn place() -> Place {
    Place {
        line: Some(3),
        column: Some(5),
        end_line: Some(3),
        end_column: Some(9),
    }
}

fn search(standing: Standing) -> Search {
    Search {
        code: Code::DeadEdge,
        span: Span::new(0, 1),
        standing,
        subject: "the guard of `a -> b` cannot hold in `a`".into(),
        sampled: vec![SampledRange {
            name: "x".into(),
            lo: -100.0,
            hi: 100.0,
        }],
        witness: Some(witness()),
        certificate: None,
    }
}

fn report() -> RunReport {
    let origin = OriginReport::Scenario { line: 3, column: 1 };
    RunReport {
        automaton: "navigation".into(),
        end: EndReport {
            kind: RunEnd::Zeno,
            behaviour: "fall".into(),
            t_s: 3.5,
            message: "zeno: stopped".into(),
            accumulation_t_s: Some(4.06),
            last_switch_t_s: Some(3.5),
        },
        t_end_s: 3.5,
        steps: 350,
        sequence: vec![Entered {
            behaviour: "fall".into(),
            t_s: 0.0,
        }],
        sequence_omitted: 2,
        switches: vec![EdgeSwitches {
            edge: 0,
            label: "<label>".into(),
            source: "fall".into(),
            target: "fall".into(),
            count: 10,
        }],
        events: 10,
        findings: vec!["zeno: …".into()],
        error: Some(ErrorReport {
            code: Code::UndefinedValue,
            message: "the guard is not a finite number".into(),
        }),
        robot: Some(RobotReport {
            path_length_m: 1.4,
            closest_reference_m: Some(0.21),
            closest_cog_m: Some(0.19),
            lowest_margin_m: Some(0.012),
            fastest_joint_radps: 3.5,
            fastest_joint: Some(JointReport {
                leg: 5,
                joint: Joint::Beta,
                rate_radps: 3.5,
                t_s: 16.6,
            }),
            limited_steps: 1886,
            final_pose: Some(PoseReport {
                x_m: 0.04,
                y_m: 1.3,
                theta_rad: 0.33,
            }),
            goal_distance_m: Some(0.01),
            goal_radius_m: Some(0.01),
            goal_reached: Some(true),
        }),
        slides: vec![SlideReport {
            mode: "a|b".into(),
            from_t_s: 3.1,
            to_t_s: 19.1,
            duration_s: 16.0,
            exit: "left into `a`".into(),
        }],
        noise: Some(NoiseReport {
            obstacle_sigma_m: 0.01,
            miss_probability: 0.2,
            reference_sigma_m: 0.005,
            seed: 7,
            origin: origin.clone(),
        }),
        config: Some(ConfigReport {
            dt_s: SettingReport {
                value: 0.01,
                origin: origin.clone(),
            },
            until_s: SettingReport {
                value: 60.0,
                origin: OriginReport::Default,
            },
            params: vec![
                ParamReport {
                    name: "v0".into(),
                    value: Value::Real(0.05),
                    origin: origin.clone(),
                },
                ParamReport {
                    name: "goal".into(),
                    value: Value::Vec2([0.0, 1.3]),
                    origin: OriginReport::CommandLine {
                        option: "--set goal=[0, 1.3]".into(),
                    },
                },
                ParamReport {
                    name: "on".into(),
                    value: Value::Bool(true),
                    origin,
                },
            ],
        }),
        timing: Some(Timing::new(
            350,
            0.02,
            Some(0.02),
            Phases {
                setup_s: 0.005,
                run_s: 0.01,
                files_s: 0.005,
            },
        )),
    }
}

/// A robot run in a world without obstacles or a goal radius, whose statistics have no value,
/// on a system that does not tell the CPU time.
fn bare_robot_report() -> RunReport {
    let r = report();
    let robot = r.robot.clone().map(|st| RobotReport {
        closest_reference_m: None,
        closest_cog_m: None,
        lowest_margin_m: None,
        fastest_joint_radps: 0.0,
        fastest_joint: None,
        final_pose: None,
        goal_distance_m: None,
        goal_radius_m: None,
        goal_reached: None,
        ..st
    });
    let timing = r.timing.map(|t| Timing { cpu_s: None, ..t });
    RunReport { robot, timing, ..r }
}

/// A closed automaton's run that reached its time limit, as the library builds it (no robot,
/// no noise, no configuration, no timing).
fn plain_report() -> RunReport {
    RunReport {
        end: EndReport {
            kind: RunEnd::TimeLimit,
            accumulation_t_s: None,
            last_switch_t_s: None,
            ..report().end
        },
        error: None,
        robot: None,
        noise: None,
        config: None,
        timing: None,
        ..report()
    }
}

fn events() -> Vec<(&'static str, RunEvent)> {
    let names = || vec!["a".to_string(), "b".to_string()];
    vec![
        (
            "transition",
            RunEvent::Transition {
                t: 2.9,
                edge: "a -> b".into(),
                from: "a".into(),
                to: "b".into(),
                guard: "x > 1".into(),
            },
        ),
        (
            "chattering",
            RunEvent::Chattering {
                t: 3.1,
                message: "chattering between …".into(),
                behaviours: names(),
                edges: names(),
                count: 50,
                rate_per_s: 1.4e9,
                surface: "b -> a".into(),
                normal_components: [-0.05, 0.048],
            },
        ),
        (
            "zeno",
            RunEvent::Zeno {
                t: 3.5,
                message: "zeno: …".into(),
                accumulation_t: 4.06,
                ratio: 0.8,
                period: 1,
                events: 10,
            },
        ),
        (
            "stall",
            RunEvent::Stall {
                t: 10.0,
                message: "stall: …".into(),
                behaviours: names(),
                edges: names(),
                from_t: 0.0,
                switches: 200,
            },
        ),
        (
            "slide-start",
            RunEvent::SlideStart {
                t: 3.1,
                mode: "a|b".into(),
                edges: names(),
                normal_components: [-0.5, 0.5],
            },
        ),
        (
            "slide-end",
            RunEvent::SlideEnd {
                t: 19.1,
                mode: "a|b".into(),
                from_t: 3.1,
                duration_s: 16.0,
                exit: "left into `a`".into(),
            },
        ),
        (
            "out-of-range",
            RunEvent::OutOfRange {
                t: 1.0,
                name: "x".into(),
                message: "`x` = 1.01 left its declared range".into(),
            },
        ),
        (
            "error",
            RunEvent::Error {
                t: 0.99,
                code: Code::UndefinedValue,
                message: "the guard is not a finite number".into(),
            },
        ),
        (
            "end",
            RunEvent::End {
                t: 60.0,
                reason: "time limit".into(),
            },
        ),
    ]
}

/// Every block the page has, by name, with the shape of its samples.
fn shapes() -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut add = |name: &str, samples: Vec<Json>, refs: Refs| {
        out.insert(name.to_string(), shape(&samples, refs));
    };
    let finding = Finding {
        file: "FILE.ha".into(),
        place: place(),
        diagnostic: diagnostic(),
        labels: vec![LabelAt {
            line: 4,
            column: 1,
            message: "the other edge".into(),
        }],
        notes: vec!["status: witnessed (a confirming run)".into()],
    };
    let front = Diagnostic::error(Code::Io, Span::default(), "cannot read `FILE.ha`");
    let finding_refs: Refs = &[("witness[]", "witness"), ("certificate", "certificate")];
    add(
        "finding",
        vec![json(&finding), json(&Finding::unplaced("FILE.ha", front))],
        finding_refs,
    );
    let proved = Search {
        sampled: Vec::new(),
        witness: None,
        certificate: Some(Certificate::Cut {
            edges: vec!["a -> b".into()],
        }),
        ..search(Standing::Proved)
    };
    let at = |s: Search| SearchAt {
        file: "FILE.ha".into(),
        place: place(),
        message: s.to_string(),
        search: s,
    };
    add(
        "search",
        vec![json(&at(search(Standing::Sampled))), json(&at(proved))],
        &[("witness", "witness"), ("certificate", "certificate")],
    );
    // A value of each type, and a witness with none of the optional fields.
    let with = |v: Value| Witness {
        state: vec![("<name>".into(), v)],
        ..witness()
    };
    add(
        "witness",
        vec![
            json(&witness()),
            json(&with(Value::Vec2([1.0, -2.5]))),
            json(&with(Value::Bool(true))),
            json(&Witness::default()),
        ],
        &[("run", "confirmation")],
    );
    add("confirmation off", vec![json(&Confirmation::Off)], &[]);
    let result = RunResult {
        confirmed: true,
        end: RunEnd::Chattering,
        switches: 50,
        window_s: Some(1e-8),
        last_switch_t_s: Some(3.5),
        t_end_s: 3.1,
    };
    let plain = RunResult {
        window_s: None,
        last_switch_t_s: None,
        ..result.clone()
    };
    add(
        "confirmation run",
        vec![
            json(&Confirmation::Run(result)),
            json(&Confirmation::Run(plain)),
        ],
        &[],
    );
    let cycle = || vec!["a".to_string(), "b".to_string(), "a".to_string()];
    let certificates = [
        (
            "non-zeno",
            Certificate::NonZeno {
                cycle: cycle(),
                min_round_s: 0.5,
                dwell: DwellBound::Timer {
                    edge: "a -> b".into(),
                },
            },
        ),
        (
            "once-at-most",
            Certificate::OnceAtMost {
                cycle: cycle(),
                entry: "a -> b".into(),
                edge: "b -> a".into(),
                behaviour: "b".into(),
            },
        ),
        (
            "once-at-most-by-cases",
            Certificate::OnceAtMostByCases {
                cycle: cycle(),
                variable: "y".into(),
                cases: vec![OnceCase {
                    lo: -1.0,
                    hi: 0.0,
                    entry: "a -> b".into(),
                    edge: "b -> a".into(),
                    behaviour: "b".into(),
                }],
            },
        ),
        (
            "band-holds",
            Certificate::BandHolds {
                band: 0.05,
                max_step: 0.01,
                dt_s: 0.01,
            },
        ),
        (
            "cut",
            Certificate::Cut {
                edges: vec!["a -> b".into()],
            },
        ),
        (
            "no-sliding",
            Certificate::NoSliding {
                behaviours: vec!["a".into(), "b".into()],
                edges: vec!["a -> b".into()],
                surfaces: 1,
            },
        ),
        (
            "cycle-takes-time",
            Certificate::CycleTakesTime {
                cycle: ["a", "b", "c", "a"].map(String::from).to_vec(),
                first: "a -> b".into(),
                between: vec!["b -> c".into()],
                next: "c -> a".into(),
            },
        ),
    ];
    for (name, c) in certificates {
        add(
            &format!("certificate {name}"),
            vec![json(&c)],
            &[("dwell", "dwell")],
        );
    }
    let dwells = [
        (
            "timer",
            DwellBound::Timer {
                edge: "a -> b".into(),
            },
        ),
        (
            "hysteresis",
            DwellBound::Hysteresis {
                entry: "b -> a".into(),
                edge: "a -> b".into(),
                behaviour: "a".into(),
                gap: 0.1,
                rate_per_s: 2.0,
            },
        ),
        (
            "clock",
            DwellBound::Clock {
                variable: "c".into(),
                reset: "b -> a".into(),
                value: 0.0,
                edge: "a -> b".into(),
                travel: 1.0,
                rate_per_s: 1.0,
            },
        ),
    ];
    for (name, d) in dwells {
        add(&format!("dwell {name}"), vec![json(&d)], &[]);
    }
    add(
        "run summary",
        vec![
            json(&report()),
            json(&bare_robot_report()),
            json(&plain_report()),
        ],
        &[
            ("config.dt_s.origin", "origin"),
            ("config.until_s.origin", "origin"),
            ("config.params[].origin", "origin"),
            ("noise.origin", "origin"),
        ],
    );
    let origins = [
        ("default", OriginReport::Default),
        (
            "command-line",
            OriginReport::CommandLine {
                option: "--dt".into(),
            },
        ),
        ("scenario", OriginReport::Scenario { line: 3, column: 1 }),
    ];
    for (name, o) in origins {
        add(&format!("origin {name}"), vec![json(&o)], &[]);
    }
    let refused = Refused {
        code: Code::Require,
        message: "`FILE.ha` has errors; it cannot run".into(),
        diagnostics: vec![Finding::unplaced(
            "FILE.ha",
            Diagnostic::error(Code::Require, Span::default(), "…"),
        )],
    };
    add(
        "run refused",
        vec![json(&refused)],
        &[("diagnostics[]", "finding")],
    );
    for (name, e) in events() {
        add(&format!("event {name}"), vec![json(&e)], &[]);
    }
    let graph = hexa::GraphDocument {
        automaton: "thermostat".into(),
        initial: "off".into(),
        behaviours: vec![hexa::GraphBehaviour {
            id: 0,
            name: "off".into(),
            initial: true,
            reachable: true,
        }],
        edges: vec![hexa::GraphEdge {
            id: 0,
            source: "any".into(),
            target: "off".into(),
            guard: "t > 1".into(),
            resets: vec![hexa::GraphReset {
                var: "x".into(),
                value: "0".into(),
            }],
        }],
        transitions: vec![hexa::GraphTransition {
            edge: 0,
            from: "on".into(),
            to: "off".into(),
        }],
    };
    add("graph", vec![json(&graph)], &[]);
    let foot = hexa_cli::leg::FootJson {
        frame: "body",
        leg: Some(3),
        x_m: 0.1,
        y_m: 0.05,
        z_m: -0.07,
    };
    let in_leg_frame = hexa_cli::leg::FootJson {
        frame: "leg",
        leg: None,
        ..foot
    };
    add("leg fk", vec![json(&foot), json(&in_leg_frame)], &[]);
    let angles = hexa_cli::leg::AnglesJson {
        frame: "leg",
        leg: None,
        alpha_rad: 0.0,
        beta_rad: 0.63,
        gamma_rad: 2.11,
    };
    add("leg ik", vec![json(&angles)], &[]);
    let jacobian = hexa_cli::leg::JacobianJson {
        frame: "leg",
        leg: None,
        jacobian: vec![[0.1, 0.2, 0.3]; 3],
        det: -1e-4,
        singularity: hexa::robot::jacobian::SingularityDistance {
            sin_gamma: 0.85,
            radial_m: 0.05,
            normalised: 0.28,
        },
    };
    add("leg jacobian", vec![json(&jacobian)], &[]);
    out
}

#[test]
fn json_every_shape_hexa_writes_is_the_one_docs_json_lists() {
    let path = crate::at(DOC);
    let doc = std::fs::read_to_string(&path).expect("docs/json.md exists");
    let shapes = shapes();
    let bless = std::env::var_os("HEXA_BLESS").is_some_and(|v| v == "1");
    let mut documented = BTreeMap::new();
    for b in super::docs::blocks(&doc) {
        if let Some(name) = b.info.strip_prefix("shape ") {
            documented.insert(name.trim().to_string(), b.text);
        }
    }
    if bless {
        // Each block's text replaced by its shape; a block with no shape is left for the
        // comparison below to name.
        let mut out = String::new();
        let mut open: Option<String> = None;
        for line in doc.lines() {
            match (&open, line.strip_prefix("```")) {
                (None, Some(info)) if info.starts_with("shape ") => {
                    let name = info["shape ".len()..].trim().to_string();
                    out.push_str(line);
                    out.push('\n');
                    if let Some(text) = shapes.get(&name) {
                        out.push_str(text);
                    }
                    open = Some(name);
                }
                (Some(name), Some("")) => {
                    if !shapes.contains_key(name) {
                        out.push_str(&documented[name]);
                    }
                    out.push_str(line);
                    out.push('\n');
                    open = None;
                }
                (Some(_), _) => {}
                (None, _) => {
                    out.push_str(line);
                    out.push('\n');
                }
            }
        }
        std::fs::write(&path, &out).unwrap();
        documented = BTreeMap::new();
        for b in super::docs::blocks(&out) {
            if let Some(name) = b.info.strip_prefix("shape ") {
                documented.insert(name.trim().to_string(), b.text);
            }
        }
    }
    let names = |m: &BTreeMap<String, String>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        names(&documented),
        names(&shapes),
        "{DOC}'s ```shape blocks, and the shapes of the samples"
    );
    for (name, text) in &shapes {
        assert_eq!(
            &documented[name], text,
            "{DOC}: ```shape {name} (HEXA_BLESS=1 rewrites it)"
        );
    }
}

/// What hexa writes has the shapes the samples have: the check's records and a run's summary,
/// events and refusal, as the binary writes them, have only fields the page lists, of the types
/// it lists.
#[test]
fn json_what_the_binary_writes_has_the_documented_fields() {
    let dir = tempfile::tempdir().unwrap();
    let events = dir.path().join("ev.jsonl");
    let run = |args: &[&str]| super::cli::run(args);
    let lines = |text: &str| -> Vec<Json> {
        text.lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    let shapes = shapes();
    // Every path and type of `got` is among those of the block `name`, the keys of the objects
    // keyed by names as the page writes them (a type with a block of its own is not expanded
    // in `got` either).
    let check = |name: &str, got: &[Json], refs: Refs| {
        let documented = pairs(&shapes[name]);
        for (path, ty) in pairs(&shape(got, refs)) {
            let path = placeholders(&path);
            let known = documented
                .iter()
                .any(|(p, t)| *p == path && t.contains(&ty));
            assert!(known, "{name}: `{path}: {ty}` is not in {DOC}");
        }
    };
    let out = run(&[
        "check",
        "tests/check/corner.ha",
        "tests/check/needs_budget.ha",
        "examples/findings/hard_switch.ha",
        "examples/findings/bouncing_ball.ha",
        "--format",
        "json",
    ]);
    let records = lines(&out.1);
    let (findings, searches): (Vec<Json>, Vec<Json>) =
        records.into_iter().partition(|r| r["kind"] == "finding");
    assert!(
        findings.len() >= 3 && !searches.is_empty(),
        "{findings:?} {searches:?}"
    );
    check(
        "finding",
        &findings,
        &[("witness[]", "witness"), ("certificate", "certificate")],
    );
    check(
        "search",
        &searches,
        &[("witness", "witness"), ("certificate", "certificate")],
    );
    let witnesses: Vec<Json> = (findings.iter())
        .flat_map(|f| f["witness"].as_array().unwrap().clone())
        .collect();
    check("witness", &witnesses, &[("run", "confirmation")]);
    for w in &witnesses {
        let run = &w["run"];
        check(
            &format!("confirmation {}", run["kind"].as_str().unwrap()),
            std::slice::from_ref(run),
            &[],
        );
    }
    let out = run(&[
        "run",
        "examples/findings/hard_switch.ha",
        "--on-chatter",
        "slide",
        "--quiet",
        "--format",
        "json",
        "--events",
        events.to_str().unwrap(),
    ]);
    let summary = lines(&out.1);
    check(
        "run summary",
        &summary,
        &[
            ("config.dt_s.origin", "origin"),
            ("config.until_s.origin", "origin"),
            ("config.params[].origin", "origin"),
            ("noise.origin", "origin"),
        ],
    );
    for e in lines(&std::fs::read_to_string(&events).unwrap()) {
        let name = format!("event {}", e["event"].as_str().unwrap());
        check(&name, &[e], &[]);
    }
    let out = run(&[
        "run",
        "automata/navigation.ha",
        "--set",
        "v0=0.01",
        "--format",
        "json",
    ]);
    check(
        "run refused",
        &lines(&out.1),
        &[("diagnostics[]", "finding")],
    );
    let out = run(&["graph", "automata/navigation.ha", "--format", "json"]);
    check("graph", &[serde_json::from_str(&out.1).unwrap()], &[]);
    for (name, args) in [
        (
            "leg fk",
            &["leg", "fk", "--angles", "0,0.63,2.11", "--leg", "3"][..],
        ),
        ("leg ik", &["leg", "ik", "--foot", "0,0.05,-0.07"]),
        (
            "leg jacobian",
            &["leg", "jacobian", "--angles", "0.1,0.6,2.1"],
        ),
    ] {
        let out = run(&[args, &["--json"]].concat());
        check(name, &lines(&out.1), &[]);
    }
}

/// The objects keyed by names, and the placeholder of their keys on the page.
const KEYED: &[(&str, &str)] = &[
    ("values", "<name>"),
    ("normal_components", "<behaviour>"),
    ("corner.normal_components", "<behaviour>"),
    ("switches", "<label>"),
];

/// `path` with the key after an object keyed by names replaced by its placeholder.
fn placeholders(path: &str) -> String {
    for (keyed, placeholder) in KEYED {
        if let Some(rest) = path.strip_prefix(&format!("{keyed}.")) {
            let end = rest.find(['.', '[']).unwrap_or(rest.len());
            return format!("{keyed}.{placeholder}{}", &rest[end..]);
        }
    }
    path.to_string()
}

/// The pairs (path, types) of a shape's lines, the `?` left out.
fn pairs(shape: &str) -> BTreeSet<(String, String)> {
    shape
        .lines()
        .filter_map(|l| l.split_once(": "))
        .map(|(p, t)| (p.trim_end_matches('?').to_string(), t.to_string()))
        .collect()
}
