//! Seeded noise on what the robot perceives (`hexa::world::noise`): its statistics against the
//! settings, determinism (same seed, same trace), zero noise as no noise, the scenario's
//! `[noise]` table and the configuration's origin of it.

use super::baselines;
use hexa::config::{Config, Origin, Request};
use hexa::exec::{End, Executor, Observer, Options, Record};
use hexa::sim::{prepare, PlantState};
use hexa::world::{
    NoiseSettings, ObstacleMap, Query, Scenario, ScenarioErrorKind, Sensor, SensorSpec,
};
use hexa::{compile, CompileOptions};

/// Each row's time, behaviour, the true reference point (m) and the one the automaton read (m).
struct Trace {
    reference_offset_m: f64,
    rows: Vec<(f64, usize, [f64; 2], [f64; 2])>,
}

impl Observer<PlantState> for Trace {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        let pose = r.plant.robot.pose;
        let l = self.reference_offset_m;
        let truth = [
            pose.x_m - l * pose.theta_rad.sin(),
            pose.y_m + l * pose.theta_rad.cos(),
        ];
        let read = match r.value("p") {
            Some(hexa::Value::Vec2(v)) => v,
            other => panic!("p: {other:?}"),
        };
        self.rows.push((r.t_s, r.behaviour.index(), truth, read));
    }
}

/// Runs `automata/NAME.ha` on `examples/scenarios/SCENARIO.toml` for `until_s` with `noise`
/// (the scenario's when `None`).
fn run(name: &str, scenario: &str, noise: Option<NoiseSettings>, until_s: f64) -> (Trace, End) {
    let config = baselines::config(name, scenario);
    let model = config.model().unwrap();
    let code = compile(model, CompileOptions::default());
    let options = Options {
        until_s,
        ..config.options()
    };
    let (mut plant, state) = prepare(config.robot_scenario().unwrap(), options.dt_s).unwrap();
    if let Some(n) = noise {
        plant.noise = n;
    }
    let mut trace = Trace {
        reference_offset_m: config.robot_scenario().unwrap().robot.reference_offset,
        rows: Vec::new(),
    };
    let summary = Executor::new(model, &code, &plant, state, options)
        .unwrap()
        .run(&mut trace);
    (trace, summary.end)
}

const NOISY: NoiseSettings = NoiseSettings {
    obstacle_sigma_m: 0.01,
    miss_probability: 0.2,
    reference_sigma_m: 0.005,
    seed: 7,
};

#[test]
fn noise_same_seed_gives_the_same_trace_and_another_seed_another() {
    let (a, end_a) = run("bug0", "sim1", Some(NOISY), 20.0);
    let (b, end_b) = run("bug0", "sim1", Some(NOISY), 20.0);
    assert_eq!(end_a, end_b);
    assert_eq!(a.rows, b.rows, "bit for bit");
    let (c, _) = run(
        "bug0",
        "sim1",
        Some(NoiseSettings { seed: 8, ..NOISY }),
        20.0,
    );
    assert_ne!(a.rows, c.rows, "another seed draws other noise");
}

#[test]
fn noise_of_zero_is_no_noise_whatever_the_seed() {
    let (quiet, end_quiet) = run("navigation", "sim1", None, 60.0);
    let zero = NoiseSettings {
        seed: 12345,
        ..NoiseSettings::NONE
    };
    let (zeroed, end_zeroed) = run("navigation", "sim1", Some(zero), 60.0);
    assert!(matches!(end_quiet, End::AtRest(_)), "{end_quiet:?}");
    assert_eq!(end_quiet, end_zeroed);
    assert_eq!(quiet.rows, zeroed.rows);
}

#[test]
fn noise_on_the_read_position_has_the_deviation_asked_for() {
    // The automaton's reading against the true reference point over a run: mean 0, σ 5 mm per
    // axis. Over n ≈ 2,000 rows the mean is within 4σ/√n, the deviation within 10 %.
    let (trace, _) = run(
        "bug0",
        "sim1",
        Some(NoiseSettings {
            obstacle_sigma_m: 0.0,
            miss_probability: 0.0,
            ..NOISY
        }),
        20.0,
    );
    let errors: Vec<[f64; 2]> = trace
        .rows
        .iter()
        .map(|(_, _, truth, read)| [read[0] - truth[0], read[1] - truth[1]])
        .collect();
    assert!(errors.len() > 1900, "{} rows", errors.len());
    let sigma = 0.005;
    for (mean, sd) in moments(&errors) {
        assert!(
            mean.abs() < 4.0 * sigma / (errors.len() as f64).sqrt(),
            "mean {mean}"
        );
        assert!((sd / sigma - 1.0).abs() < 0.1, "deviation {sd}");
    }
}

/// Senses one point many times at successive ticks through the noise.
fn sense_one_point(noise: &NoiseSettings, n: u64) -> (usize, Vec<[f64; 2]>) {
    let point = [0.0, 0.3];
    let map = ObstacleMap::new(vec![point]);
    let mut sensor = Sensor::new(SensorSpec::default());
    let q = Query::at([0.0, 0.0], 0.0);
    let mut missed = 0;
    let mut seen = Vec::new();
    for tick in 0..n {
        let mut draws = noise.draws(tick).unwrap();
        let r = sensor.sense_noisy(&map, &q, |p| draws.point(p));
        if r.detected {
            seen.push([
                r.nearest_global[0] - point[0],
                r.nearest_global[1] - point[1],
            ]);
        } else {
            missed += 1;
        }
    }
    (missed, seen)
}

/// The mean and the standard deviation of each axis.
fn moments(xs: &[[f64; 2]]) -> [(f64, f64); 2] {
    let n = xs.len() as f64;
    [0, 1].map(|k| {
        let mean = xs.iter().map(|x| x[k]).sum::<f64>() / n;
        let var = xs.iter().map(|x| (x[k] - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt())
    })
}

#[test]
fn noise_on_the_points_has_the_statistics_asked_for() {
    // Seed 7, 20,000 sensings of one point: missed with q = 0.2 (the fraction's standard error
    // is √(q(1−q)/n) = 0.0028; tolerance 0.012, over 4 of them), seen displaced by N(0, σ²)
    // per axis, σ = 10 mm (the mean within 4σ/√n_seen, the deviation within 3 %).
    let n = 20_000;
    let (missed, seen) = sense_one_point(&NOISY, n);
    let q = missed as f64 / n as f64;
    assert!((q - 0.2).abs() < 0.012, "miss fraction {q}");
    let sigma = NOISY.obstacle_sigma_m;
    for (mean, sd) in moments(&seen) {
        assert!(
            mean.abs() < 4.0 * sigma / (seen.len() as f64).sqrt(),
            "mean {mean}"
        );
        assert!((sd / sigma - 1.0).abs() < 0.03, "deviation {sd}");
    }
    // The reference offsets: the same distribution, σ = 5 mm.
    let offsets: Vec<[f64; 2]> = (0..n)
        .map(|tick| NOISY.draws(tick).unwrap().reference_offset())
        .collect();
    for (mean, sd) in moments(&offsets) {
        assert!(mean.abs() < 4.0 * 0.005 / (n as f64).sqrt(), "mean {mean}");
        assert!((sd / 0.005 - 1.0).abs() < 0.03, "deviation {sd}");
    }
    // Every point missed, and none.
    let all = NoiseSettings {
        miss_probability: 1.0,
        ..NOISY
    };
    assert_eq!(sense_one_point(&all, 100).0, 100);
    let none = NoiseSettings {
        miss_probability: 0.0,
        ..NOISY
    };
    assert_eq!(sense_one_point(&none, 100).0, 0);
}

#[test]
fn noise_settings_are_checked_and_none_draws_nothing() {
    assert!(NoiseSettings::NONE.draws(3).is_none());
    assert!(NOISY.check().is_ok());
    for bad in [
        NoiseSettings {
            obstacle_sigma_m: -1.0,
            ..NOISY
        },
        NoiseSettings {
            reference_sigma_m: f64::NAN,
            ..NOISY
        },
        NoiseSettings {
            miss_probability: 1.5,
            ..NOISY
        },
    ] {
        assert!(bad.check().is_err(), "{bad:?}");
    }
}

const WITH_NOISE: &str = r#"name = "noisy"
goal = [0.0, 1.0]

[noise]
obstacle_sigma = 0.01
miss_probability = 0.2
reference_sigma = 0.005
seed = 7
"#;

#[test]
fn noise_is_read_from_the_scenario_and_written_back() {
    let s = Scenario::from_toml(WITH_NOISE).unwrap();
    assert_eq!(s.noise, NOISY);
    assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s);
    // Without a table, no noise.
    let quiet = Scenario::from_toml("name = \"q\"\ngoal = [0.0, 1.0]\n").unwrap();
    assert_eq!(quiet.noise, NoiseSettings::NONE);
    for (text, key) in [
        ("miss_probability = 1.5", "noise.miss_probability"),
        ("obstacle_sigma = -0.1", "noise.obstacle_sigma"),
        ("seed = -1", "noise.seed"),
        ("seed = 1.5", "noise.seed"),
        ("sigma = 1", "noise.sigma"),
    ] {
        let src = format!("name = \"bad\"\ngoal = [0.0, 1.0]\n\n[noise]\n{text}\n");
        let e = Scenario::from_toml(&src).unwrap_err();
        assert_eq!(e.key_path, key, "{text}: {e}");
        assert_eq!(e.line, 5, "{text}: {e}");
        assert!(matches!(
            e.kind,
            ScenarioErrorKind::BadValue
                | ScenarioErrorKind::WrongType
                | ScenarioErrorKind::UnknownKey
        ));
    }
}

#[test]
fn noise_origin_is_the_scenario_or_the_command_line() {
    let src = std::fs::read_to_string(crate::at(format!("{}/automata/bug0.ha", root!()))).unwrap();
    let resolve = |scenario: Option<&str>, noise_seed| {
        Config::resolve(&Request {
            automaton: &src,
            scenario,
            default_world: true,
            noise_seed,
            ..Request::default()
        })
        .unwrap()
    };
    let c = resolve(Some(WITH_NOISE), None);
    assert_eq!(c.noise.value, NOISY);
    assert!(
        matches!(c.noise.origin, Origin::Scenario { line: 4, .. }),
        "{:?}",
        c.noise.origin
    );
    let c = resolve(Some(WITH_NOISE), Some(9));
    assert_eq!(c.noise.value, NoiseSettings { seed: 9, ..NOISY });
    assert_eq!(c.noise.origin, Origin::CommandLine("--noise-seed 9".into()));
    let c = resolve(None, None);
    assert_eq!(c.noise.value, NoiseSettings::NONE);
    assert_eq!(c.noise.origin, Origin::Default);
}

#[test]
fn noise_cli_runs_say_it_and_a_seed_repeats_its_trace() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let scenario = dir.join("noisy.toml");
    let sim1 = std::fs::read_to_string(crate::at(format!(
        "{}/examples/scenarios/sim1.toml",
        root!()
    )))
    .unwrap();
    let noisy = sim1.replace(
        "\n[params]",
        "\n[noise]\nobstacle_sigma = 0.01\nmiss_probability = 0.2\nreference_sigma = 0.005\nseed = 7\n\n[params]",
    );
    assert_ne!(noisy, sim1);
    std::fs::write(&scenario, noisy).unwrap();
    let run = |seed: Option<&str>, out: &str| {
        let mut c = crate::cli::hexa();
        c.current_dir(root!())
            .args(["run", "automata/bug0.ha", "--until", "5", "--scenario"])
            .arg(&scenario)
            .arg("--out")
            .arg(dir.join(out));
        if let Some(s) = seed {
            c.args(["--noise-seed", s]);
        }
        let (code, summary, err) = crate::cli::output(&mut c);
        assert_eq!(code, 0, "{err}");
        (
            summary,
            std::fs::read_to_string(crate::at(dir.join(out))).unwrap(),
        )
    };
    let (summary, a) = run(None, "a.csv");
    assert!(
        summary.contains("seed 7 (the scenario's [noise], line"),
        "{summary}"
    );
    let (_, b) = run(Some("7"), "b.csv");
    assert_eq!(
        a, b,
        "seed 7 from the command line is the scenario's seed 7"
    );
    let (summary, c) = run(Some("8"), "c.csv");
    assert!(
        summary.contains("seed 8 (seed from --noise-seed 8)"),
        "{summary}"
    );
    assert_ne!(a, c);
}
