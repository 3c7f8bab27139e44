//! `hexa run --out`: the trace's numbers, times, last row, columns and thinning.

use super::cli::run as hexa;
use std::path::Path;

/// Runs `hexa run FILE ARGS --out DIR/NAME.csv --format json`: the summary and the trace's
/// header and rows.
fn traced(
    dir: &Path,
    file: &str,
    args: &[&str],
) -> (serde_json::Value, Vec<String>, Vec<Vec<String>>) {
    let csv = dir.join("trace.csv");
    let mut all = vec!["run", file, "--quiet", "--format", "json"];
    all.extend(args);
    all.extend(["--out", csv.to_str().unwrap()]);
    let (code, out, err) = hexa(&all);
    assert!(matches!(code, 0 | 1), "{err}");
    let summary = serde_json::from_str(&out).unwrap();
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|row| row.unwrap().iter().map(String::from).collect())
        .collect();
    (summary, header, rows)
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn numbers_are_short_and_grid_times_exact() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = write(
        dir,
        "big.ha",
        "automaton big\nvar huge: real = 1e308\nvar tiny: real = 1e-300\nvar x: real = 0\n\
         behaviour a { der x = 1 }\ninitial a\n",
    );
    let (_, header, rows) = traced(dir, &file, &["--until", "4", "--dt", "0.01"]);
    assert_eq!(header, ["t_s", "behaviour", "huge", "tiny", "x"]);
    assert_eq!(rows.len(), 401);
    for (k, row) in rows.iter().enumerate() {
        // t is k·dt as a decimal: `3.57`, never `3.5700000000000003`.
        let t = &row[0];
        let expect = format!("{}.{:02}", k / 100, k % 100);
        let expect = expect.trim_end_matches('0').trim_end_matches('.');
        assert_eq!(t, expect, "row {k}");
        assert_eq!(row[2], "1e308");
        assert_eq!(row[3], "1e-300");
        // The integrated x round-trips and stays short.
        assert!(row[4].len() <= 22, "{row:?}");
        let x: f64 = row[4].parse().unwrap();
        assert!((x - k as f64 * 0.01).abs() < 1e-9, "{row:?}");
    }
    assert_eq!(rows[357][0], "3.57");
}

#[test]
fn a_zeno_end_between_grid_points_is_the_last_row() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let (summary, _, rows) = traced(dir, "examples/findings/bouncing_ball.ha", &[]);
    let t_end = summary["t_end"].as_f64().unwrap();
    let steps = summary["steps"].as_u64().unwrap();
    // Every step's row, and the state where the detector stopped the run, inside a step.
    assert_eq!(rows.len() as u64, steps + 2);
    let last = rows.last().unwrap();
    let t: f64 = last[0].parse().unwrap();
    assert_eq!(t, t_end, "{last:?}");
    let before: f64 = rows[rows.len() - 2][0].parse().unwrap();
    assert!(t > before && t < before + 0.01, "{t} after {before}");
    // The ball is at the floor, just bounced (to the event tolerance).
    let h: f64 = last[2].parse().unwrap();
    let v: f64 = last[3].parse().unwrap();
    assert!(h.abs() < 1e-6 && v >= 0.0, "{last:?}");
}

#[test]
fn out_every_and_out_dt_thin_the_trace_and_keep_the_last_row() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let (s, _, all) = traced(dir, "automata/thermostat.ha", &["--until", "10.05"]);
    assert_eq!(all.len() as u64, s["steps"].as_u64().unwrap() + 1);
    assert_eq!(all.last().unwrap()[0], "10.05");
    let (_, _, every) = traced(
        dir,
        "automata/thermostat.ha",
        &["--until", "10.05", "--out-every", "100"],
    );
    let times: Vec<&str> = every.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(
        times,
        ["0", "1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "10.05"]
    );
    // The rows kept are those of the full trace.
    for row in &every {
        assert!(all.contains(row), "{row:?}");
    }
    let (_, _, by_dt) = traced(
        dir,
        "automata/thermostat.ha",
        &["--until", "10.05", "--out-dt", "1"],
    );
    assert_eq!(by_dt, every);
    // The last grid row is written even when the thinning would leave it out.
    let (_, _, odd) = traced(
        dir,
        "automata/thermostat.ha",
        &["--until", "2.5", "--out-every", "100"],
    );
    let times: Vec<&str> = odd.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(times, ["0", "1", "2", "2.5"]);
}

#[test]
fn out_dt_must_be_a_multiple_of_the_step() {
    for (bad, what) in [
        (
            &["--out-dt", "0.015"][..],
            "multiple of the step dt = 0.01 s",
        ),
        (&["--out-dt", "0.001"][..], "at least dt"),
        (&["--out-every", "0"][..], "--out-every"),
        (
            &["--out-every", "2", "--out-dt", "0.02"][..],
            "cannot be used with",
        ),
    ] {
        let mut args = vec!["run", "automata/thermostat.ha", "--quiet"];
        args.extend(bad);
        let (code, _, err) = hexa(&args);
        assert_eq!(code, 2, "{bad:?}: {err}");
        assert!(err.contains(what), "{bad:?}: {err}");
    }
}

/// The trace of a run now against the one recorded in `tests/data` before the step was made
/// faster (the same rows, thinned): every number within 1e-12 (absolute, the values being
/// metres, radians and their rates of order 1), the behaviours the same.
fn same_trace_as_recorded(scenario: &str, every: &str, recorded: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let (_, header, rows) = traced(
        dir,
        "automata/navigation.ha",
        &["--scenario", scenario, "--out-every", every],
    );
    let text = std::fs::read_to_string(crate::at(recorded)).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let old_header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let old: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(header, old_header);
    assert_eq!(rows.len(), old.len());
    for (new, old) in rows.iter().zip(&old) {
        assert_eq!(new[1], old[1], "behaviour at t = {}", &old[0]);
        for ((h, a), b) in header
            .iter()
            .zip(new)
            .zip(old.iter())
            .filter(|((h, _), _)| *h != "behaviour")
        {
            let (a, b): (f64, f64) = (a.parse().unwrap(), b.parse().unwrap());
            assert!(
                (a - b).abs() <= 1e-12,
                "{h} at t = {}: {a} against {b}",
                &old[0]
            );
        }
    }
}

#[test]
fn sim1_and_sim2_keep_their_recorded_traces_to_1e_12() {
    same_trace_as_recorded(
        "examples/scenarios/sim1.toml",
        "100",
        "tests/data/sim1_every100.csv",
    );
    same_trace_as_recorded(
        "examples/scenarios/sim2.toml",
        "1000",
        "tests/data/sim2_every1000.csv",
    );
}

/// Whether `python3` imports pyarrow, pandas and polars; outside CI their absence skips the
/// check (loudly), under CI it fails (`.ci/run` installs them).
fn have_arrow_readers() -> bool {
    let found = std::process::Command::new("python3")
        .args(["-c", "import pyarrow, pandas, polars"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "python3 with pyarrow, pandas and polars is missing under CI: .ci/run installs them"
        );
        eprintln!(
            "SKIPPED: python3 with pyarrow, pandas and polars is not installed \
             (`pip install pyarrow pandas polars`); the Arrow file was not read back"
        );
    }
    found
}

/// Reads FEATHER with pyarrow (validated in full), pandas' `read_feather` and polars'
/// `read_ipc`, and compares it with CSV: the same columns and rows, the behaviours the same,
/// every value column bit for bit (the CSV's text parsed with Python's correctly rounded
/// `float`), and `t_s`, which the CSV writes as the grid's decimal `k·dt` and the file as the
/// f64 the run computed, within 1e-12 relative.
const COMPARE: &str = r#"
import csv, math, struct, sys
import pyarrow.feather, pyarrow.ipc, pandas, polars
feather, text = sys.argv[1], sys.argv[2]
table = pyarrow.ipc.open_file(feather).read_all()
table.validate(full=True)
with open(text, newline="") as f:
    rows = list(csv.reader(f))
header, rows = rows[0], rows[1:]
assert table.column_names == header, (table.column_names, header)
assert table.num_rows == len(rows), (table.num_rows, len(rows))
bits = lambda x: struct.pack("<d", x)
columns = [table.column(i).to_pylist() for i in range(len(header))]
for i, row in enumerate(rows):
    assert columns[1][i] == row[1], (i, columns[1][i], row[1])
    t = float(row[0])
    assert abs(columns[0][i] - t) <= 1e-12 * max(1.0, abs(t)), (i, columns[0][i], row[0])
    for c in range(2, len(header)):
        assert bits(columns[c][i]) == bits(float(row[c])), (i, header[c], columns[c][i], row[c])
frame = pandas.read_feather(feather)
assert list(frame.columns) == header and len(frame) == len(rows)
assert frame[header[-1]].tolist() == columns[-1]
lazy = polars.read_ipc(feather)
assert lazy.columns == header and lazy.height == len(rows)
assert lazy[header[-1]].to_list() == columns[-1]
print(table.num_rows, len(pyarrow.ipc.open_file(feather).schema), pyarrow.ipc.open_file(feather).num_record_batches)
"#;

/// `hexa run FILE ARGS --out DIR/trace.csv`, then `--out DIR/trace.feather`; the Arrow file
/// read back by three readers and compared with the CSV ([`COMPARE`]). Returns the rows and
/// the record batches the readers found.
fn feather_as_csv(file: &str, args: &[&str]) -> Option<(u64, u64)> {
    if !have_arrow_readers() {
        return None;
    }
    let tmp = tempfile::tempdir().unwrap();
    let (csv, feather) = (
        tmp.path().join("trace.csv"),
        tmp.path().join("trace.feather"),
    );
    for out in [&csv, &feather] {
        let mut all = vec!["run", file, "--quiet"];
        all.extend(args);
        all.extend(["--out", out.to_str().unwrap()]);
        let (code, _, err) = hexa(&all);
        assert!(matches!(code, 0 | 1), "{err}");
    }
    let ran = std::process::Command::new("python3")
        .args(["-c", COMPARE])
        .args([&feather, &csv])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&ran.stdout).to_string();
    assert!(
        ran.status.success(),
        "{file}: {said}{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let n: Vec<u64> = said
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    Some((n[0], n[2]))
}

#[test]
fn an_arrow_trace_holds_the_csv_values_bit_for_bit() {
    // The robot's columns on simulation I: one record batch.
    if let Some((rows, batches)) = feather_as_csv("automata/navigation.ha", &[]) {
        assert_eq!((rows, batches), (3278, 1));
    }
    // 20,001 rows: three batches, the last partial.
    if let Some((rows, batches)) = feather_as_csv("automata/thermostat.ha", &["--until", "200"]) {
        assert_eq!((rows, batches), (20_001, 3));
    }
    // Sliding rows (`a|b`), thinned, with the last row off the thinning.
    feather_as_csv(
        "examples/findings/hard_switch.ha",
        &["--on-chatter", "slide", "--out-every", "7"],
    );
}

/// `--record`: lets, named guards, inputs (by name or port) and outputs after the variables,
/// each value what the automaton computes from the row's state; the columns before them are
/// those of a run without `--record`, text for text.
#[test]
fn record_adds_lets_guards_inputs_and_outputs_after_the_variables() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let (_, plain_header, plain) = traced(dir, "automata/navigation.ha", &[]);
    let record = "on_boundary,e_oa,sensed,sensor.obstacle,velocity,at_goal,on_boundary";
    let (_, header, rows) = traced(dir, "automata/navigation.ha", &["--record", record]);
    let added = [
        "on_boundary",
        "e_oa.x",
        "e_oa.y",
        "sensed",
        "sensor.obstacle.x",
        "sensor.obstacle.y",
        "velocity.x",
        "velocity.y",
        "at_goal",
    ];
    assert_eq!(header[..plain_header.len()], plain_header[..]);
    assert_eq!(header[plain_header.len()..], added.map(String::from)[..]);
    assert_eq!(rows.len(), plain.len());
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let num = |row: &[String], name: &str| -> f64 { row[col(name)].parse().unwrap() };
    let mut sensed = 0;
    for (row, plain) in rows.iter().zip(&plain) {
        assert_eq!(row[..plain.len()], plain[..]);
        // e_oa = obstacle - p, p the reference point (no noise on simulation I).
        let e = [
            num(row, "sensor.obstacle.x") - num(row, "ref_x_m"),
            num(row, "sensor.obstacle.y") - num(row, "ref_y_m"),
        ];
        assert!((num(row, "e_oa.x") - e[0]).abs() <= 1e-12, "{row:?}");
        assert!((num(row, "e_oa.y") - e[1]).abs() <= 1e-12, "{row:?}");
        // on_boundary = sensed and norm(e_oa) == d_o within delta (0.2 m, 0.01 m), 0 or 1;
        // away from the band's edges, by 1e-9 m, it agrees with the formula.
        let g = num(row, "on_boundary");
        let s = num(row, "sensed");
        assert!(g == 0.0 || g == 1.0, "{row:?}");
        assert!(s == 0.0 || s == 1.0, "{row:?}");
        let gap = ((e[0].hypot(e[1]) - 0.2).abs() - 0.01).abs();
        if gap > 1e-9 {
            let want = s == 1.0 && (e[0].hypot(e[1]) - 0.2).abs() < 0.01;
            assert_eq!(g == 1.0, want, "{row:?}");
        }
        sensed += usize::from(s == 1.0);
    }
    assert!(sensed > 1000, "{sensed} rows sensed");
    // The guard of `any -> arrived`: false until the row the run enters `arrived`, true from
    // there on (it rests at the goal).
    let b = col("behaviour");
    let first = rows
        .iter()
        .position(|r| r[b] == "arrived")
        .expect("it arrives");
    assert!(rows[..first].iter().all(|r| r[col("at_goal")] == "0"));
    assert!(rows[first..].iter().all(|r| r[col("at_goal")] == "1"));
}

/// A name `--record` does not know is refused before anything runs (exit 2), naming the option,
/// a close name and the names there are; a variable is already in the trace.
#[test]
fn record_refuses_a_name_that_is_no_input_output_let_or_guard() {
    let (code, _, err) = hexa(&[
        "run",
        "automata/navigation.ha",
        "--quiet",
        "--record",
        "e_oa,on_bondary",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--record on_bondary"), "{err}");
    assert!(err.contains("did you mean `on_boundary`?"), "{err}");
    for name in ["`p`", "`velocity`", "`u_ga`", "`at_goal`", "`clear_shot`"] {
        assert!(err.contains(name), "{name}: {err}");
    }
    let (code, _, err) = hexa(&[
        "run",
        "examples/findings/bouncing_ball.ha",
        "--quiet",
        "--record",
        "h",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--record h") && err.contains("is a variable"),
        "{err}"
    );
}

/// A recorded `let` with no finite value at a row is NaN there, with a warning that names it
/// and the first such time; the series plot draws it as a panel of its own.
#[test]
fn record_warns_of_a_value_that_is_not_finite() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = write(
        dir,
        "inverse.ha",
        "automaton inverse\nvar x: real = 0\nlet r = 1 / x\nguard big = x > 0.5\n\
         behaviour a { der x = 1 }\ninitial a\n",
    );
    let csv = dir.join("t.csv");
    let svg = dir.join("s.svg");
    let (code, _, err) = hexa(&[
        "run",
        &file,
        "--quiet",
        "--until",
        "1",
        "--dt",
        "0.25",
        "--record",
        "r,big",
        "--out",
        csv.to_str().unwrap(),
        "--plot-series",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning: --record r: it has no finite value at t = 0 s"),
        "{err}"
    );
    let text = std::fs::read_to_string(crate::at(&csv)).unwrap();
    let want = "t_s,behaviour,x,r,big\n0,a,0,NaN,0\n0.25,a,0.25,4,0\n0.5,a,0.5,2,0\n\
                0.75,a,0.75,1.3333333333333333,1\n1,a,1,1,1\n";
    assert_eq!(text, want);
    let drawn = std::fs::read_to_string(crate::at(&svg)).unwrap();
    assert!(drawn.contains(">r<") && drawn.contains(">big<"), "{drawn}");
}

#[test]
fn an_arrow_trace_holds_the_recorded_columns_as_the_csv() {
    if let Some((rows, _)) = feather_as_csv(
        "automata/navigation.ha",
        &["--until", "20", "--record", "on_boundary,e_oa,sensed"],
    ) {
        assert_eq!(rows, 2001);
    }
}
