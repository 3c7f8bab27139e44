//! The command line as a user meets it: option values out of range, a pipe closed early,
//! outputs that name one file, files written only once a run can start, and a run interrupted
//! by a signal. Every test drives the binary.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

/// The `hexa` binary, to run in the repository's root (the other test modules share it).
pub fn hexa() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_hexa"));
    c.current_dir(root!());
    c
}

/// What a run of the binary gave: its exit code, its stdout and its stderr, as text.
pub type Ran = (i32, String, String);

/// Runs `hexa` with `args` in the repository's root, to its end. With [`output`] (a command set
/// up otherwise: stdin, environment, a shell around it) and [`finish`] (a child a test spawned),
/// the one way every test reads how a run of the binary ended.
pub fn run(args: &[&str]) -> Ran {
    output(hexa().args(args))
}

/// Runs the command (`hexa()` with what the test gives it) to its end.
pub fn output(command: &mut Command) -> Ran {
    ran(command.output().expect("run hexa"))
}

/// Waits for a child the test spawned (its stdout and stderr piped, or not read) to end.
pub fn finish(child: Child) -> Ran {
    ran(child.wait_with_output().expect("wait for hexa"))
}

/// The exit code and the output as text; a run that a signal ended (no code) fails the test.
fn ran(out: Output) -> Ran {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let Some(code) = out.status.code() else {
        panic!("hexa ended by a signal ({}): {stderr}", out.status)
    };
    (
        code,
        String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr,
    )
}

/// Runs `hexa` with `args` as `run` does, but kills it and fails once it has run for about
/// `patience` (counted in the sleeps between polls, no clock read): a guard against a hang, not
/// a timing assertion.
pub fn run_within(args: &[&str], patience: Duration) -> Ran {
    let mut child = hexa()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run hexa");
    fn drain(mut r: impl std::io::Read + Send + 'static) -> std::thread::JoinHandle<Vec<u8>> {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            v
        })
    }
    let stdout = drain(child.stdout.take().unwrap());
    let stderr = drain(child.stderr.take().unwrap());
    let poll = Duration::from_millis(20);
    let mut waited = Duration::ZERO;
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if waited >= patience {
            let _ = child.kill();
            let _ = child.wait();
            panic!("`hexa {}` did not end within {patience:?}", args.join(" "));
        }
        std::thread::sleep(poll);
        waited += poll;
    };
    ran(Output {
        status,
        stdout: stdout.join().unwrap(),
        stderr: stderr.join().unwrap(),
    })
}

/// A file named `name` holding `bytes`, in a temporary directory of its own, and its path: the
/// directory lasts as long as the `TempDir` returned.
pub fn temp_file(name: &str, bytes: &[u8]) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    let path = path.to_str().unwrap().to_string();
    (dir, path)
}

pub fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(crate::at(dir))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn numeric_options_out_of_range_are_refused_naming_the_option_and_its_range() {
    let ball = "examples/findings/bouncing_ball.ha";
    // (arguments, the option named, a word of the range)
    let cases: &[(&[&str], &str, &str)] = &[
        (
            &["run", ball, "--inv-tol", "nan"],
            "--inv-tol",
            "at least 0",
        ),
        (&["run", ball, "--inv-tol=-1"], "--inv-tol", "at least 0"),
        (
            &["run", ball, "--max-jumps", "0"],
            "--max-jumps",
            "1..=1000000",
        ),
        (
            &["run", ball, "--max-jumps", "-1"],
            "--max-jumps",
            "1..=1000000",
        ),
        (
            &["run", ball, "--chatter-count", "0"],
            "--chatter-count",
            "2..=",
        ),
        (
            &["run", ball, "--chatter-window", "0"],
            "--chatter-window",
            "positive",
        ),
        (
            &["run", ball, "--stall-window", "-1"],
            "--stall-window",
            "positive",
        ),
        (
            &["run", ball, "--stall-window", "inf"],
            "--stall-window",
            "finite",
        ),
        (
            &["run", ball, "--stall-switches", "1"],
            "--stall-switches",
            "2..=",
        ),
        (
            &["run", ball, "--stall-tol", "nan"],
            "--stall-tol",
            "at least 0",
        ),
        (
            &["run", ball, "--event-tol", "10"],
            "--event-tol",
            "dt = 0.01 s",
        ),
        (&["run", ball, "--event-tol", "0"], "--event-tol", "1e-12"),
        (
            &["run", ball, "--dt", "1e-12", "--until", "1"],
            "--dt",
            "at least 1e-9",
        ),
        (
            &["run", ball, "--dt", "1e-20", "--until", "1e-17"],
            "--dt",
            "at least 1e-9",
        ),
        (&["run", ball, "--dt", "-1"], "--dt", "at least 1e-9"),
        (&["run", ball, "--dt", "inf"], "--dt", "finite"),
        (&["run", ball, "--until", "-5"], "--until", "at least 1e-9"),
        (&["run", ball, "--until", "nan"], "--until", "finite"),
        (&["check", ball, "--budget", "0"], "--budget", "1..="),
        (&["check", ball, "--budget", "-1"], "--budget", "1..="),
        (
            &["gait", "tripod", "--duty", "-1"],
            "duty",
            "1/2 <= eta <= 5/6",
        ),
        (
            &["gait", "tripod", "--duty", "nan"],
            "duty",
            "1/2 <= eta <= 5/6",
        ),
        (
            &["leg", "fk", "--angles", "0,0,0", "--leg", "-1"],
            "--leg",
            "1..=6",
        ),
    ];
    for (args, option, range) in cases {
        let (code, out, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains(option) && err.contains(range),
            "{args:?}: {err}"
        );
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: nothing ran");
    }
}

#[test]
fn a_scenario_step_out_of_range_is_refused_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("tiny.toml");
    std::fs::write(&s, "name = \"tiny\"\ngoal = [0, 1]\ndt = 1e-12\n").unwrap();
    let (code, _, err) = run(&[
        "run",
        "automata/navigation.ha",
        "--scenario",
        s.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("tiny.toml:3:6") && err.contains("`dt`"),
        "{err}"
    );
    assert!(err.contains("at least 1e-9"), "{err}");
}

#[test]
fn a_run_of_more_than_1e8_steps_is_announced_before_it_starts() {
    // At rest at once, so the run itself is short whatever its step count.
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("still.ha");
    std::fs::write(
        &src,
        "automaton still\nvar x: real = 0\nbehaviour a { der x = 0 }\ninitial a\n",
    )
    .unwrap();
    let src = src.to_str().unwrap();
    let args = [
        "run",
        src,
        "--dt",
        "1e-9",
        "--event-tol",
        "1e-10",
        "--until",
        "1",
    ];
    let (code, _, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning") && err.contains("1.0e9 steps"),
        "{err}"
    );
    // 1e6 steps: no warning.
    let (_, _, err) = run(&["run", src, "--dt", "1e-3", "--until", "1000"]);
    assert!(!err.contains("steps"), "{err}");
}

#[test]
fn two_outputs_naming_one_file_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let f = dir.join("f");
    let svg = dir.join("f.svg");
    let same_by_another_name = dir.join(".").join("f.svg");
    let f_partial = dir.join("f.partial");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "--out",
                f.to_str().unwrap(),
                "--events",
                f.to_str().unwrap(),
            ],
            "--out",
        ),
        (
            vec![
                "--out",
                svg.to_str().unwrap(),
                "--plot",
                same_by_another_name.to_str().unwrap(),
            ],
            "--plot",
        ),
        (
            vec![
                "--out",
                f.to_str().unwrap(),
                "--events",
                f_partial.to_str().unwrap(),
            ],
            "interrupted",
        ),
    ];
    for (extra, word) in cases {
        let mut args = vec!["run", "automata/navigation.ha", "--quiet"];
        args.extend(&extra);
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(word), "{extra:?}: {err}");
        assert!(names_in(dir).is_empty(), "{extra:?}: {:?}", names_in(dir));
    }
    // An output that is the automaton itself.
    let ha = dir.join("ball.ha");
    std::fs::copy(crate::at("examples/findings/bouncing_ball.ha"), &ha).unwrap();
    let before = std::fs::read(crate::at(&ha)).unwrap();
    let (code, _, err) = run(&["run", ha.to_str().unwrap(), "--out", ha.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("automaton"), "{err}");
    assert_eq!(std::fs::read(crate::at(&ha)).unwrap(), before);
    assert_eq!(names_in(dir), ["ball.ha"]);
}

#[test]
fn no_file_is_created_before_the_run_can_start() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let csv = dir.join("nav.csv");
    let events = dir.join("nav.jsonl");
    for bad in [
        &["--dt", "0.9"][..],                             // longer than the gait allows
        &["--max-jumps", "0"][..],                        // out of range
        &["--event-tol", "1"][..],                        // not below dt
        &["--set", "nope=1"][..],                         // no such parameter
        &["--plot", "/nonexistent-hexa-dir/nav.svg"][..], // cannot be created
    ] {
        let mut args = vec![
            "run",
            "automata/navigation.ha",
            "--quiet",
            "--out",
            csv.to_str().unwrap(),
            "--events",
            events.to_str().unwrap(),
        ];
        args.extend(bad);
        let (code, _, _) = run(&args);
        assert_ne!(code, 0, "{bad:?}");
        assert!(names_in(dir).is_empty(), "{bad:?}: {:?}", names_in(dir));
    }
}

#[test]
fn outputs_are_put_in_place_whole_when_the_run_ends() {
    // Two runs of different lengths write the same files at the same time; each file is then
    // one run's whole output (the last to end wins), never a mixture, and no temporary is left.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let csv = dir.join("t.csv");
    let events = dir.join("t.jsonl");
    let spawn = |until: &str| {
        hexa()
            .args([
                "run",
                "automata/thermostat.ha",
                "--quiet",
                "--format",
                "json",
            ])
            .args(["--until", until, "--out", csv.to_str().unwrap()])
            .args(["--events", events.to_str().unwrap()])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn("3000"), spawn("2000"));
    let steps = |c: Child| -> u64 {
        let (code, out, err) = finish(c);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        v["steps"].as_u64().unwrap()
    };
    let (sa, sb) = (steps(a), steps(b));
    let rows = csv::Reader::from_path(&csv).unwrap().records().count() as u64;
    assert!(
        rows == sa + 1 || rows == sb + 1,
        "{rows} rows; runs of {sa} and {sb} steps"
    );
    let text = std::fs::read_to_string(crate::at(&events)).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert_eq!(last["event"], "end");
    assert!(last["t"] == 3000.0 || last["t"] == 2000.0, "{last}");
    assert_eq!(names_in(dir), ["t.csv", "t.jsonl"]);
}

/// The write end of a pipe whose read end is already closed: every write to it fails with
/// `EPIPE`, deterministically (a helper process holds the read end as its stdin and exits).
#[cfg(unix)]
fn closed_pipe() -> std::os::fd::OwnedFd {
    let mut helper = hexa()
        .arg("--version")
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let write_end = helper.stdin.take().unwrap();
    helper.wait().unwrap();
    write_end.into()
}

#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_every_command_quietly() {
    let ball = "examples/findings/bouncing_ball.ha";
    let commands: &[&[&str]] = &[
        &["gait", "tripod"],
        &["gait", "wave", "--duty", "0.8"],
        &["leg", "fk", "--angles", "0,0.63,2.11"],
        &["leg", "ik", "--foot", "0,0.05,-0.07", "--json"],
        &["leg", "jacobian", "--angles", "0.1,0.6,2.1"],
        &["graph", ball],
        &["graph", ball, "--format", "json"],
        &["check", ball, "--format", "json"],
        &["check", "tests/check/dead_edge.ha"],
        &["check", "--explain", "zeno"],
        &["run", ball, "--quiet"],
        &["run", ball, "--quiet", "--format", "json"],
        &["run", "automata/navigation.ha", "--quiet", "--until", "1"],
        &["--help"],
        &["run", "--help"],
    ];
    for args in commands {
        // stdout closed; stderr captured.
        let (code, _, err) = output(hexa().args(*args).stdout(closed_pipe()));
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
        assert_ne!(code, 101, "{args:?}: {err}");
        // Both closed, as with `2>&1 | head -1`.
        let (code, _, _) = output(
            hexa()
                .args(*args)
                .stdout(closed_pipe())
                .stderr(closed_pipe()),
        );
        assert_ne!(code, 101, "{args:?}");
    }
    // A pipe that closes after the first line, as `head -1` does, on a large output.
    let dir = tempfile::tempdir().unwrap();
    let many = dir.path().join("many.ha");
    let mut src = String::from("automaton many\n");
    for i in 0..4000 {
        src.push_str(&format!("param p{i} = {i}\n"));
    }
    src.push_str("var x: real = 0\nbehaviour a { der x = 1 }\ninitial a\n");
    std::fs::write(&many, src).unwrap();
    for format in ["json", "human"] {
        let mut child = hexa()
            .args(["check", many.to_str().unwrap(), "--format", format])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Human findings go to stderr: read one line of that stream, and close it.
        let mut line = String::new();
        let err_text = if format == "json" {
            let mut r = BufReader::new(child.stdout.take().unwrap());
            r.read_line(&mut line).unwrap();
            drop(r);
            let mut e = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut e).unwrap();
            e
        } else {
            let mut r = BufReader::new(child.stderr.take().unwrap());
            r.read_line(&mut line).unwrap();
            drop(r);
            String::new()
        };
        assert!(!line.is_empty(), "{format}");
        let (code, _, _) = finish(child);
        assert_eq!(code, 0, "{format}: {err_text}");
        assert!(!err_text.contains("panicked"), "{format}: {err_text}");
    }
}

/// A robot run that lasts: the paper's simulation I with the goal 1 km away, so that it meets
/// both obstacles (four transitions in the first 22 s) and then walks on.
#[cfg(unix)]
fn long_run(dir: &Path) -> (std::process::Child, PathBuf, PathBuf) {
    let sim1 = std::fs::read_to_string(crate::at("examples/scenarios/sim1.toml")).unwrap();
    let far = sim1.replace("goal = [0.0, 1.4]", "goal = [0.0, 1000.0]");
    assert_ne!(far, sim1);
    let scenario = dir.join("far.toml");
    std::fs::write(&scenario, far).unwrap();
    let csv = dir.join("nav.csv");
    let events = dir.join("nav.jsonl");
    let child = hexa()
        .args([
            "run",
            "automata/navigation.ha",
            "--until",
            "100000",
            "--quiet",
        ])
        .args(["--format", "json", "--scenario", scenario.to_str().unwrap()])
        .args([
            "--out",
            csv.to_str().unwrap(),
            "--events",
            events.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    (child, csv, events)
}

/// Waits (polling) until the trace the run is writing has a row past `t_s`. The run writes
/// `FILE.PID.partial` until it ends. No clock bounds the wait: the run has a row past `t_s`
/// long before its time limit, so the wait ends either with that row or, should the run stop
/// first, with a failure that shows how it ended.
#[cfg(unix)]
fn wait_for_row_past(child: &mut std::process::Child, trace: &Path, t_s: f64) {
    loop {
        let text = std::fs::read_to_string(crate::at(trace)).unwrap_or_default();
        let past = text.lines().skip(1).any(|l| {
            l.split(',')
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .is_some_and(|t| t > t_s)
        });
        if past {
            return;
        }
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            if let Some(e) = child.stderr.as_mut() {
                std::io::Read::read_to_string(e, &mut err).ok();
            }
            panic!(
                "the run ended ({status}) with no row past t = {t_s} s in {}: {err}",
                trace.display()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The CSV holds whole rows only (each with the header's field count, the last ended), and
/// every transition it shows (a change of the behaviour column) is in the events, in order.
/// Returns the number of rows.
///
/// After `kill -9` (`killed`), the kernel may have cut the last `write` short (Linux stops a
/// write to a regular file between pages when a fatal signal is pending), so a trailing piece
/// after the last newline of either file is dropped before the check: no program can prevent it.
#[cfg(unix)]
fn check_trace_against_events(trace: &str, events: &str, killed: bool) -> usize {
    let whole = |s: &'static str, text: &str| -> String {
        if killed {
            text[..text.rfind('\n').map_or(0, |i| i + 1)].to_string()
        } else {
            assert!(text.is_empty() || text.ends_with('\n'), "{s}");
            text.to_string()
        }
    };
    let trace = whole("the trace ends in a partial row", trace);
    let events = whole("an event line is cut", events);
    assert!(trace.ends_with('\n'), "the trace has no whole row");
    let mut r = csv::Reader::from_reader(trace.as_bytes());
    let width = r.headers().unwrap().len();
    let rows: Vec<csv::StringRecord> = r.records().map(|r| r.unwrap()).collect();
    assert!(rows.iter().all(|row| row.len() == width));
    let mut changes = Vec::new();
    for w in rows.windows(2) {
        if w[0][1] != w[1][1] {
            changes.push(w[1][1].to_string());
        }
    }
    let targets: Vec<String> = events
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|e| e["event"] == "transition")
        .map(|e| e["to"].as_str().unwrap().to_string())
        .collect();
    assert!(
        changes.len() >= 4,
        "the run got past its transitions: {changes:?}"
    );
    assert!(
        targets.len() >= changes.len() && targets[..changes.len()] == changes[..],
        "transitions in the trace {changes:?}, in the events {targets:?}"
    );
    rows.len()
}

#[cfg(unix)]
#[test]
fn sigint_and_sigterm_end_the_run_after_a_whole_step_with_its_summary_and_end_event() {
    for signal in ["-INT", "-TERM"] {
        interrupt_a_run(signal);
    }
}

#[cfg(unix)]
fn interrupt_a_run(signal: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let (mut child, csv, events) = long_run(dir);
    let pid = child.id();
    let partial_csv = dir.join(format!("nav.csv.{pid}.partial"));
    wait_for_row_past(&mut child, &partial_csv, 25.0);
    let kill = Command::new("kill")
        .args([signal, &pid.to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let (code, out, err) = finish(child);
    assert_eq!(code, 130, "{signal}: {err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["end"]["kind"], "interrupted", "{summary}");
    let steps = summary["steps"].as_u64().unwrap();
    assert!(steps > 2500, "{steps}");
    // The files are kept under names that say they are partial; none is in place.
    assert_eq!(
        names_in(dir),
        ["far.toml", "nav.csv.partial", "nav.jsonl.partial"]
    );
    assert!(!csv.exists() && !events.exists());
    assert!(err.contains("nav.csv.partial"), "{err}");
    let trace = std::fs::read_to_string(crate::at(dir.join("nav.csv.partial"))).unwrap();
    let events = std::fs::read_to_string(crate::at(dir.join("nav.jsonl.partial"))).unwrap();
    let rows = check_trace_against_events(&trace, &events, false);
    // Every step is in the trace, and the events end with the interruption.
    assert_eq!(rows as u64, steps + 1);
    let last: serde_json::Value = serde_json::from_str(events.lines().last().unwrap()).unwrap();
    assert_eq!(last["event"], "end");
    assert_eq!(last["reason"], "interrupted");
    assert_eq!(last["t"], summary["t_end"]);
}

#[cfg(unix)]
#[test]
fn after_kill_9_the_files_hold_whole_rows_and_the_events_are_not_behind() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // A trace of an earlier run stays as it is until the new run ends.
    std::fs::write(dir.join("nav.csv"), "an earlier run\n").unwrap();
    let (mut child, csv, _) = long_run(dir);
    let pid = child.id();
    let partial_csv = dir.join(format!("nav.csv.{pid}.partial"));
    wait_for_row_past(&mut child, &partial_csv, 25.0);
    assert_eq!(
        std::fs::read_to_string(crate::at(&csv)).unwrap(),
        "an earlier run\n"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(
        std::fs::read_to_string(crate::at(&csv)).unwrap(),
        "an earlier run\n"
    );
    let trace = std::fs::read_to_string(crate::at(&partial_csv)).unwrap();
    let events =
        std::fs::read_to_string(crate::at(dir.join(format!("nav.jsonl.{pid}.partial")))).unwrap();
    check_trace_against_events(&trace, &events, true);
}

/// How a case of the exit-code table is run.
enum How {
    /// The arguments, as they are.
    Args(Vec<String>),
    /// Writes to regular files beyond 512 bytes fail (RLIMIT_FSIZE, with SIGXFSZ ignored);
    /// stderr says the words given.
    #[cfg(unix)]
    SmallDisk(Vec<String>, &'static str),
    /// Stdout is a regular file no byte can be written to (RLIMIT_FSIZE 0, SIGXFSZ ignored).
    #[cfg(unix)]
    StdoutFull(Vec<String>),
    /// Stderr is such a file (nothing can be read of what was said on it).
    #[cfg(unix)]
    StderrFull(Vec<String>),
    /// The long robot run, sent SIGINT once its trace is past t = 25 s.
    #[cfg(unix)]
    Interrupted,
}

#[test]
fn every_row_of_the_readmes_exit_code_table_holds() {
    // The table: code, then what it means.
    let readme = std::fs::read_to_string(crate::at("README.md")).unwrap();
    let section = readme.split("## Exit codes").nth(1).unwrap();
    // The section ends at the next heading of its level (a later table is another's).
    let table = section.split("\n## ").next().unwrap();
    let rows: Vec<(i32, String)> = table
        .lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let code = cells.get(1)?.parse().ok()?;
            Some((code, cells.get(2)?.to_string()))
        })
        .collect();
    assert!(rows.len() >= 4, "{rows:?}");

    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let later = write(
        "later.ha",
        "automaton later\nvar x: real = 1\nbehaviour a { der x = -1 }\nbehaviour b { der x = sqrt(x) }\ninitial a\na -> b when x < -0.5\n",
    );
    let at_start = write(
        "start.ha",
        "automaton start\nvar x: real = 0\nvar y: real = -1\nbehaviour a { der x = 1 }\ninitial a do x := ln(y)\n",
    );
    let broken = write("broken.toml", "name = \n");
    let wrong = write(
        "wrong.toml",
        "name = \"w\"\ngoal = [0, 1]\n[params]\nv0 = [1, 2]\n",
    );
    let csv = dir.join("out.csv").to_str().unwrap().to_string();
    let nav = "automata/navigation.ha";
    let results = dir.join("results.jsonl").to_str().unwrap().to_string();
    let locked = dir.join("locked.jsonl").to_str().unwrap().to_string();
    let merged = dir.join("merged.jsonl").to_str().unwrap().to_string();
    // A path under a file: nothing can be made there.
    let under_a_file = format!("{later}/x");
    let no_such_param = write(
        "grid.toml",
        &format!(
            "[[automata]]\nfile = \"{}/automata/navigation.ha\"\ngrid = {{ nope = [1.0] }}\n\
             [[worlds]]\ngenerate = \"rooms\"\n",
            root!()
        ),
    );
    // One row of a study of two runs.
    let one_of_two = write(
        "one.jsonl",
        "{\"index\":0,\"study\":\"x\",\"automaton\":\"a\",\"world\":\"w\",\"params\":\"\",\"seed\":0,\"noise\":\"none\",\"end\":\"arrived\",\"sim_time_s\":1.0,\"path_cog_m\":0.0,\"path_reference_m\":0.0,\"optimal_m\":null,\"ratio\":null,\"clearance_reference_m\":null,\"clearance_cog_m\":null,\"goal_distance_m\":null,\"switches\":\"\",\"transitions\":0,\"findings\":\"\",\"message\":\"\",\"wall_s\":0.0,\"runs\":2}\n",
    );
    // A study of one short run.
    let study: Vec<&str> = [
        "study",
        "--automata",
        nav,
        "--generate",
        "rooms:1",
        "--until",
        "1",
        "--quiet",
    ]
    .to_vec();
    let args = |a: &[&str]| How::Args(a.iter().map(|s| s.to_string()).collect());
    // (the code, words of its row, how)
    let mut cases: Vec<(i32, &str, How)> = vec![
        (0, "no finding is an error", args(&["check", nav])),
        (
            0,
            "no finding is an error",
            args(&["check", "tests/ui/unused.ha"]),
        ),
        (0, "no finding is an error", args(&["graph", nav])),
        (
            0,
            "time limit",
            args(&["run", "automata/thermostat.ha", "--until", "10"]),
        ),
        (0, "came to rest", args(&["run", nav])),
        (
            1,
            "a finding is an error",
            args(&["check", "tests/ui/require.ha"]),
        ),
        (
            1,
            "`--deny warnings` counts warnings",
            args(&["check", "tests/ui/unused.ha", "--deny", "warnings"]),
        ),
        (
            1,
            "`--deny undecided` the searches left open",
            args(&[
                "check",
                "tests/check/needs_budget.ha",
                "--deny",
                "undecided",
            ]),
        ),
        (1, "a run stopped on an error", args(&["run", &later])),
        (
            1,
            "a NaN in an `initial … do` reset",
            args(&["run", &at_start, "--out", &csv]),
        ),
        (
            1,
            "or a detector",
            args(&["run", "examples/findings/hard_switch.ha"]),
        ),
        (
            1,
            "or a detector",
            args(&["run", "examples/findings/bouncing_ball.ha"]),
        ),
        (
            1,
            "an unreachable leg target",
            args(&["leg", "ik", "--foot", "1,1,1"]),
        ),
        (
            2,
            "could not be read",
            args(&["check", "tests/ui/no-such-file.ha"]),
        ),
        (
            2,
            "could not be read",
            args(&["run", nav, "--scenario", "no-such.toml"]),
        ),
        (2, "parsed", args(&["check", "tests/ui/syntax_errors.ha"])),
        (2, "typed", args(&["run", "tests/ui/type_errors.ha"])),
        (
            2,
            "the scenario",
            args(&["run", nav, "--scenario", &broken]),
        ),
        (
            2,
            "a scenario's value of the wrong type",
            args(&["run", nav, "--scenario", &wrong]),
        ),
        (
            2,
            "an option's value out of its range",
            args(&["run", nav, "--dt", "-1"]),
        ),
        (
            2,
            "an option's value out of its range",
            args(&["check", nav, "--budget", "0"]),
        ),
        (2, "the command line is wrong", args(&["frobnicate"])),
        (
            2,
            "a `--set` of no parameter",
            args(&["check", nav, "--set", "nope=1"]),
        ),
        (
            2,
            "a `--set` of no parameter",
            args(&["run", nav, "--set", "nope=1"]),
        ),
        (
            2,
            "a step too long for the gait",
            args(&["run", nav, "--dt", "0.9"]),
        ),
        (
            2,
            "an output file that cannot be created before the run starts",
            args(&["run", nav, "--plot", "/nonexistent-hexa-dir/x.svg"]),
        ),
        (
            2,
            "a study's `grid` or `ranges` name of no parameter",
            args(&["study", &no_such_param, "--out", &results]),
        ),
        (
            2,
            "a results file another study is writing",
            args(&[&study[..], &["--out", &locked]].concat()),
        ),
        (
            1,
            "`hexa study merge --complete` with runs of the study absent",
            args(&["study", "merge", &one_of_two, "-o", &merged, "--complete"]),
        ),
        (
            1,
            "or its plots",
            args(&[&study[..], &["--out", &results, "--plots", &under_a_file]].concat()),
        ),
        (
            1,
            "`hexa check --witness`",
            args(&[
                "check",
                "examples/findings/hard_switch.ha",
                "--witness",
                &under_a_file,
            ]),
        ),
        (
            1,
            "`--suggest-write` files",
            args(&[
                "check",
                "examples/findings/hard_switch.ha",
                "--suggest-write",
                &under_a_file,
            ]),
        ),
        (
            1,
            "`hexa world`'s file",
            args(&["world", "--kind", "maze", "-o", &under_a_file]),
        ),
        (
            1,
            "`hexa gait --svg`'s file",
            args(&["gait", "tripod", "--svg", &under_a_file]),
        ),
    ];
    // The results file's lock, held as a study would hold it.
    let _held = {
        let f = std::fs::File::create(format!("{locked}.lock")).unwrap();
        f.lock().unwrap();
        f
    };
    #[cfg(unix)]
    {
        let thermostat = [
            "run",
            "automata/thermostat.ha",
            "--until",
            "1000",
            "--out",
            &csv,
        ];
        cases.push((
            1,
            "could not be written whole",
            How::SmallDisk(
                thermostat.iter().map(|s| s.to_string()).collect(),
                "writing the run's files failed",
            ),
        ));
        let full = dir.join("full.jsonl").to_str().unwrap().to_string();
        cases.push((
            1,
            "a study's results file that cannot be written (a full disk: it keeps the whole rows written)",
            How::SmallDisk(
                [&study[..], &["--generate", "rooms:3", "--out", &full]]
                    .concat()
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
                "in whole rows; run the same command again to go on",
            ),
        ));
        let stdout_full = |a: &[&str]| How::StdoutFull(a.iter().map(|s| s.to_string()).collect());
        for a in [
            &["graph", nav][..],
            &["check", "tests/ui/unused.ha", "--format", "json"],
            &["run", "automata/thermostat.ha", "--until", "10"],
        ] {
            cases.push((
                1,
                "or stdout or stderr that cannot be written",
                stdout_full(a),
            ));
        }
        // A run whose summary goes to stderr (its trace is on stdout), and a check's findings.
        let stderr_full = |a: &[&str]| How::StderrFull(a.iter().map(|s| s.to_string()).collect());
        for a in [
            &[
                "run",
                "automata/thermostat.ha",
                "--until",
                "1",
                "--out",
                "-",
            ][..],
            &["check", "tests/ui/unused.ha"],
        ] {
            cases.push((
                1,
                "or stdout or stderr that cannot be written",
                stderr_full(a),
            ));
        }
        cases.push((130, "interrupted", How::Interrupted));
    }
    for (code, words, how) in cases.iter() {
        let row = rows.iter().find(|(c, _)| c == code);
        let (_, meaning) = row.unwrap_or_else(|| panic!("no row {code} in the README's table"));
        assert!(
            meaning.contains(words),
            "row {code} does not say {words:?}: {meaning}"
        );
        let (status, err) = match how {
            How::Args(a) => {
                let (code, _, err) = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
                (code, err)
            }
            #[cfg(unix)]
            How::SmallDisk(a, says) => {
                let (code, out, err) = output(
                    Command::new("sh")
                        .arg("-c")
                        .arg("trap '' XFSZ; ulimit -f 1; exec \"$@\"")
                        .arg("sh")
                        .arg(env!("CARGO_BIN_EXE_hexa"))
                        .args(a)
                        .current_dir(root!()),
                );
                assert!(err.contains(says), "{err}");
                if a[0] == "run" {
                    assert!(!out.is_empty(), "the run ended: its summary is printed");
                }
                (code, err)
            }
            #[cfg(unix)]
            How::StdoutFull(a) => {
                let (code, _, err) = output(
                    Command::new("sh")
                        .arg("-c")
                        .arg("trap '' XFSZ; ulimit -f 0; exec \"$@\" > \"$STDOUT_FILE\"")
                        .arg("sh")
                        .arg(env!("CARGO_BIN_EXE_hexa"))
                        .args(a)
                        .env("STDOUT_FILE", dir.join("stdout.txt"))
                        .current_dir(root!()),
                );
                assert!(
                    err.contains("error: cannot write to stdout: File too large"),
                    "{err}"
                );
                (code, err)
            }
            #[cfg(unix)]
            How::StderrFull(a) => {
                let (code, _, err) = output(
                    Command::new("sh")
                        .arg("-c")
                        .arg("trap '' XFSZ; ulimit -f 0; exec \"$@\" 2> \"$STDERR_FILE\"")
                        .arg("sh")
                        .arg(env!("CARGO_BIN_EXE_hexa"))
                        .args(a)
                        .env("STDERR_FILE", dir.join("stderr.txt"))
                        .current_dir(root!()),
                );
                assert!(err.is_empty(), "{err}");
                (code, err)
            }
            #[cfg(unix)]
            How::Interrupted => {
                let sub = tempfile::tempdir().unwrap();
                let (mut child, _, _) = long_run(sub.path());
                let pid = child.id();
                wait_for_row_past(
                    &mut child,
                    &sub.path().join(format!("nav.csv.{pid}.partial")),
                    25.0,
                );
                Command::new("kill")
                    .args(["-INT", &pid.to_string()])
                    .status()
                    .unwrap();
                let (code, _, err) = finish(child);
                (code, err)
            }
        };
        assert_eq!(status, *code, "{words}: {err}");
        assert!(!err.contains("panicked"), "{words}: {err}");
        // An error after the work says what of it was kept.
        #[cfg(unix)]
        let said = !matches!(how, How::StderrFull(_));
        #[cfg(not(unix))]
        let said = true;
        if *code == 1
            && meaning.contains("an error after the work was done")
            && words.contains("cannot")
            && said
        {
            assert!(err.contains("note: "), "{words}: {err}");
        }
        let _ = std::fs::remove_file(&csv);
    }
    for (code, _) in &rows {
        assert!(
            cases.iter().any(|(c, _, _)| c == code),
            "no case for row {code}"
        );
    }
}

#[test]
fn cli_version_and_completions_for_each_shell() {
    let (code, text, _) = run(&["--version"]);
    assert_eq!(code, 0);
    assert_eq!(text.trim(), format!("hexa {}", env!("CARGO_PKG_VERSION")));
    for (shell, mark) in [
        ("bash", "_hexa()"),
        ("zsh", "#compdef hexa"),
        ("fish", "complete -c hexa"),
    ] {
        let (code, text, err) = run(&["completions", shell]);
        assert_eq!(code, 0, "{shell}: {err}");
        assert!(text.contains(mark), "{shell}: no `{mark}`");
        // The subcommands and their options are completed.
        for word in ["check", "run", "scenario", "color"] {
            assert!(text.contains(word), "{shell}: no `{word}`");
        }
    }
    let (code, _, err) = run(&["completions", "tcsh"]);
    assert_eq!(code, 2);
    assert!(err.contains("possible values"), "{err}");
}

/// `hexa check --explain <TAB>` offers the finding codes (every one, in each shell's script),
/// not files: bash's completion function run as bash runs it.
#[test]
fn cli_completions_offer_finding_codes_after_explain() {
    for shell in ["bash", "zsh", "fish"] {
        let (_, text, _) = run(&["completions", shell]);
        for code in hexa::diag::Code::ALL {
            assert!(text.contains(code.as_str()), "{shell}: no `{code}`");
        }
    }
    let (_, script, _) = run(&["completions", "bash"]);
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("hexa.bash");
    std::fs::write(&path, script).unwrap();
    let probe = format!(
        "source {}; COMP_WORDS=(hexa check --explain ov); COMP_CWORD=3; \
         _hexa hexa ov --explain; printf '%s\\n' \"${{COMPREPLY[@]}}\"",
        path.display()
    );
    let out = Command::new("bash")
        .arg("-c")
        .arg(&probe)
        .current_dir(tmp.path())
        .output()
        .unwrap();
    let offered = String::from_utf8(out.stdout).unwrap();
    let offered: Vec<&str> = offered.lines().collect();
    assert_eq!(
        offered,
        ["override", "overlapping-edges"],
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `hexa run --help` groups its options, shows `--html` in an example and writes real defaults
/// as messages do (`1e-9`).
#[test]
fn cli_run_help_groups_its_options_and_writes_defaults_as_numbers() {
    let (code, text, err) = run(&["run", "--help"]);
    assert_eq!(code, 0, "{err}");
    let at = |s: &str| {
        text.find(s)
            .unwrap_or_else(|| panic!("no `{s}` in\n{text}"))
    };
    assert!(at("\nInputs:\n") < at("--scenario <S.toml>"));
    assert!(at("\nOutputs:\n") < at("--out <FILE.csv>") && at("--scenario") < at("\nOutputs:"));
    assert!(at("\nDisplay:\n") < at("--quiet"));
    assert!(at("\nExecutor and detectors:\n") < at("--event-tol"));
    assert!(text.contains("[default: 1e-9]"), "{text}");
    assert!(!text.contains("0.000000001"), "{text}");
    let examples = &text[at("Examples:")..];
    assert!(examples.contains(" --html "), "{examples}");
}

#[test]
fn cli_color_follows_the_flag_in_every_position() {
    let file = "tests/ui/type_errors.ha";
    let esc = |(_, _, err): Ran| err.contains('\u{1b}');
    // The tests' stderr is no terminal: `auto` does not colour; `always` does, even with
    // NO_COLOR set; `never` does not.
    assert!(!esc(run(&["check", file])));
    let always = output(
        hexa()
            .args(["--color", "always", "check", file])
            .env("NO_COLOR", "1"),
    );
    assert!(esc(always));
    assert!(esc(run(&["check", file, "--color", "always"])));
    assert!(!esc(run(&["check", "--color", "never", file])));
    let (_, _, err) = run(&["run", "--color=always", "tests/ui/type_errors.ha"]);
    assert!(err.contains('\u{1b}'), "{err}");
    let (code, _, _) = run(&["--color", "sometimes", "check", file]);
    assert_eq!(code, 2);
}
