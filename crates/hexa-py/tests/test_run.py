"""Automaton.run: the run `hexa run` makes, bit for bit — the trace of simulation I against
the CLI's CSV (every value column parsed with float(), which round-trips) and Arrow file (the
time column, which the CSV writes as the grid's decimal k·dt), the summary against `--format
json` (but the timing), the events against `--events`; NumPy, pandas, polars; the drawings."""

import csv
import json

import numpy as np
import pytest

import hexa


@pytest.fixture(scope="module")
def sim1(tmp_path_factory, hexa_bin, root):
    import subprocess

    d = tmp_path_factory.mktemp("sim1")
    p = subprocess.run(
        [str(hexa_bin), "run", "automata/navigation.ha", "--out", d / "t.csv", "--events",
         d / "e.jsonl", "--format", "json", "--quiet"],
        cwd=root, capture_output=True, text=True, check=True,
    )
    subprocess.run(
        [str(hexa_bin), "run", "automata/navigation.ha", "--out", d / "t.feather", "--quiet"],
        cwd=root, capture_output=True, check=True,
    )
    run = hexa.load(root / "automata" / "navigation.ha").run()
    return d, json.loads(p.stdout), run


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def test_the_trace_of_simulation_i_is_the_clis_csv_bit_for_bit(sim1):
    d, _, run = sim1
    with open(d / "t.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    trace = run.trace
    assert trace.keys() == header
    assert len(trace) == len(rows)
    for j, name in enumerate(header):
        if name in ("t_s", "behaviour"):
            continue
        expected = np.array([float(r[j]) for r in rows])
        assert np.array_equal(bits(trace[name]), bits(expected)), name
    assert trace.behaviours() == [r[1] for r in rows]
    # The CSV writes the grid time as the decimal k·dt: the f64 nearest it.
    t_csv = np.array([float(r[0]) for r in rows])
    assert np.allclose(trace["t_s"], t_csv, rtol=1e-15, atol=0)


def test_the_time_column_is_the_arrow_files_bit_for_bit(sim1):
    pa = pytest.importorskip("pyarrow.feather")
    d, _, run = sim1
    table = pa.read_table(d / "t.feather")
    assert table.column_names == run.trace.keys()
    assert np.array_equal(bits(table.column("t_s").to_numpy()), bits(run.trace["t_s"]))


def test_the_trace_is_numpy_arrays(sim1):
    _, _, run = sim1
    t = run.trace
    assert isinstance(t["t_s"], np.ndarray) and t["t_s"].dtype == np.float64
    assert t["behaviour"].dtype == np.uint32
    assert t["behaviour"].max() < len(t.behaviour_names)
    assert t["cog_x_m"].shape == t["t_s"].shape


def test_a_trace_column_is_a_read_only_view_that_outlives_its_run(root):
    import gc

    run = hexa.load(root / "automata" / "navigation.ha").run(until=2.0)
    t = run.trace
    x, codes = t["cog_x_m"], t["behaviour"]
    # A view of the run's memory (NumPy's array interface), not a copy of it.
    assert x.base is not None and not x.flags.owndata
    assert not x.flags.writeable and not codes.flags.writeable
    with pytest.raises(ValueError):
        x[0] = 1.0
    expected, expected_codes = x.copy(), codes.copy()
    del run, t
    gc.collect()
    # Memory freed too early would be reused by these.
    junk = [np.full(len(expected), 7.0) for _ in range(200)]
    assert np.array_equal(bits(x), bits(expected)) and np.array_equal(codes, expected_codes)
    assert len(junk) == 200


def test_a_run_made_in_a_freed_runs_memory_holds_only_its_own_values(root):
    import gc

    nav = hexa.load(root / "automata" / "navigation.ha")
    # Columns of at least 64 KiB (8,192 rows) go back to the pool when freed.
    first = nav.run(dt=0.001, until=9.0).trace
    expected = {n: first[n].copy() for n in first.keys()}
    del first
    gc.collect()
    longer = nav.run(dt=0.001, until=12.0).trace
    assert len(longer) > len(expected["t_s"])
    used = {longer[n].ctypes.data for n in longer.keys()}
    del longer
    gc.collect()
    again = nav.run(dt=0.001, until=9.0).trace
    # The case this test is for: columns in the memory the longer run left (past their end,
    # its values), as the pool of freed columns makes them.
    assert len({again[n].ctypes.data for n in again.keys()} & used) > len(used) // 2
    assert again.keys() == list(expected)
    for n, values in expected.items():
        assert np.array_equal(bits(again[n]), bits(values)), n


def test_a_run_without_its_trace_has_empty_columns(root):
    t = hexa.load(root / "automata" / "navigation.ha").run(until=0.5, trace=False).trace
    assert len(t) == 0 and t["t_s"].dtype == np.float64 and t["behaviour"].dtype == np.uint32
    assert all(t[n].shape == (0,) for n in t.keys())


TIMING = ("wall_s", "cpu_s", "steps_per_s", "phases")


def _without_timing(summary):
    return {k: v for k, v in summary.items() if k not in TIMING}


def test_the_summary_is_the_clis_json_but_the_timing(sim1):
    _, cli_summary, run = sim1
    assert _without_timing(run.summary) == _without_timing(cli_summary)
    assert run.summary["wall_s"] > 0 and run.summary["phases"]["run_s"] > 0
    assert run.end == cli_summary["end"]["kind"]


def test_the_events_are_the_clis(sim1):
    d, _, run = sim1
    cli_events = [json.loads(l) for l in (d / "e.jsonl").read_text().splitlines()]
    assert run.events == cli_events
    assert run.events[-1]["event"] == "end"


def test_pandas_and_polars_frames(sim1):
    _, _, run = sim1
    pd = pytest.importorskip("pandas")
    df = run.trace.to_pandas()
    assert list(df.columns) == run.trace.keys()
    assert isinstance(df["behaviour"].dtype, pd.CategoricalDtype)
    assert list(df["behaviour"].astype(str)) == run.trace.behaviours()
    assert np.array_equal(df["cog_x_m"].to_numpy(), run.trace["cog_x_m"])
    pl = pytest.importorskip("polars")
    pf = run.trace.to_polars()
    assert pf.columns == run.trace.keys()
    assert pf["behaviour"].cast(pl.Utf8).to_list() == run.trace.behaviours()
    assert np.array_equal(pf["v_mps"].to_numpy(), run.trace["v_mps"])


def test_plots_show_inline(sim1, root):
    _, _, run = sim1
    svg = run._repr_svg_()
    assert svg.startswith("<svg") or "<svg" in svg[:200]
    assert run.plot()._repr_svg_() == svg
    assert "<svg" in run.series()._repr_svg_()[:200]
    assert run._repr_html_() is None
    with pytest.raises(hexa.RunError):
        run.replay()
    short = hexa.load(root / "automata" / "navigation.ha").run(until=2.0, replay=True)
    html = short._repr_html_()
    assert html.startswith("<iframe srcdoc=") and "&lt;" in html


def test_settings_are_the_clis(cli, root, tmp_path):
    args = ["--scenario", "examples/scenarios/sim2.toml", "--set", "v0=0.045", "--dt", "0.02",
            "--until", "5", "--on-chatter", "warn"]
    p = cli("run", "automata/navigation.ha", *args, "--format", "json", "--quiet",
            "--out", tmp_path / "t.csv")
    run = hexa.load(root / "automata" / "navigation.ha").run(
        scenario=root / "examples" / "scenarios" / "sim2.toml",
        set={"v0": 0.045}, dt=0.02, until=5, on_chatter="warn",
    )
    cli_summary = json.loads(p.stdout)
    ours = _without_timing(run.summary)
    theirs = _without_timing(cli_summary)
    # The origins name each setting as its front end was given it (`--dt`, `dt`): the rest is
    # the same.
    for key in theirs:
        if key != "config":
            assert ours[key] == theirs[key], key
    assert _values(ours["config"]) == _values(theirs["config"])
    with open(tmp_path / "t.csv", newline="") as f:
        rows = list(csv.reader(f))
    j = rows[0].index("cog_x_m")
    assert np.array_equal(bits(run.trace["cog_x_m"]), bits([float(r[j]) for r in rows[1:]]))


def _values(config):
    """A report's configuration without the origins' words."""
    if isinstance(config, dict):
        return {k: _values(v) for k, v in config.items() if k != "origin"}
    if isinstance(config, list):
        return [_values(v) for v in config]
    return config


def test_a_closed_automaton_runs_without_a_plant(cli, root, tmp_path):
    path = "examples/findings/bouncing_ball.ha"
    p = cli("run", path, "--format", "json", "--quiet", "--out", tmp_path / "b.csv")
    run = hexa.load(root / path).run()
    assert _without_timing(run.summary)["end"] == json.loads(p.stdout)["end"]
    with open(tmp_path / "b.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert run.trace.keys() == rows[0]
    for j, name in enumerate(rows[0][2:], start=2):
        assert np.array_equal(bits(run.trace[name]), bits([float(r[j]) for r in rows[1:]])), name
    # Its drawing is the phase portrait of h and v (`--plot`): test_record.py compares it.
    assert "<svg" in run._repr_svg_()[:200]


def test_bad_options_are_config_errors(root):
    nav = hexa.load(root / "automata" / "navigation.ha")
    with pytest.raises(hexa.ConfigError) as e:
        nav.run(dt=-1.0)
    assert "dt" in str(e.value)
    with pytest.raises(hexa.ConfigError):
        nav.run(on_chatter="sometimes")
    with pytest.raises(hexa.ConfigError) as e:
        nav.run(no_such_option=3)
    assert "no_such_option" in str(e.value)
    with pytest.raises(hexa.ConfigError):
        nav.run(scenario="no/such/file.toml")
