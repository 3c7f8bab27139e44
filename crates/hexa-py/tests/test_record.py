"""`record=`: the names `hexa run --record` adds to the trace (inputs by name or port, outputs,
lets, named guards; a vec2 as NAME.x and NAME.y, a guard as 0 or 1), bit for bit the CLI's CSV;
an unknown name refused with the CLI's suggestion. And a closed automaton's drawings, the CLI's
`--plot-series` and `--plot`."""

import csv

import numpy as np
import pytest

import hexa

RECORD = ["sensor.obstacle", "u_ga", "on_boundary", "blocked", "velocity", "clear_of_obstacle"]


def _same_bits(a, b):
    """Equal bit for bit, but that any NaN equals any NaN (the CSV writes NaN without its sign
    or payload)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    nan = np.isnan(a)
    return a.shape == b.shape and np.array_equal(nan, np.isnan(b)) and np.array_equal(
        a[~nan].view(np.uint64), b[~nan].view(np.uint64)
    )


def test_recorded_columns_are_the_clis_csv_bit_for_bit(cli, root, tmp_path):
    out = tmp_path / "t.csv"
    cli("run", "automata/navigation.ha", "--until", "20", "--quiet", "--out", out,
        "--record", ",".join(RECORD))
    run = hexa.load(root / "automata" / "navigation.ha").run(until=20, record=RECORD)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    assert run.trace.keys() == header
    for name in ("sensor.obstacle.x", "sensor.obstacle.y", "u_ga.x", "u_ga.y", "on_boundary",
                 "blocked", "velocity.x", "velocity.y", "clear_of_obstacle"):
        assert name in header, name
    assert header[-9:] == ["sensor.obstacle.x", "sensor.obstacle.y", "u_ga.x", "u_ga.y",
                           "on_boundary", "blocked", "velocity.x", "velocity.y",
                           "clear_of_obstacle"]
    for j, name in enumerate(header[2:], start=2):
        expected = [float(r[j]) for r in rows]
        assert _same_bits(run.trace[name], expected), name
    guards = np.concatenate([run.trace["on_boundary"], run.trace["blocked"]])
    assert set(np.unique(guards)) <= {0.0, 1.0}
    assert run.trace["blocked"].max() == 1.0, "simulation I is blocked at some row"
    # The series plot draws the recorded names too, as `--plot-series` does.
    assert "on_boundary" in run.series().text


def test_one_text_of_names_is_split_at_commas(root):
    nav = hexa.load(root / "automata" / "navigation.ha")
    run = nav.run(until=0.5, record="blocked,u_ga", events=False, plots=False)
    assert run.trace.keys()[-3:] == ["blocked", "u_ga.x", "u_ga.y"]


def test_an_unknown_name_is_refused_with_the_clis_suggestion(cli, root):
    p = cli("run", "automata/navigation.ha", "--until", "0.1", "--record", "blokced", check=False)
    assert p.returncode == 2
    nav = hexa.load(root / "automata" / "navigation.ha")
    with pytest.raises(hexa.ConfigError) as e:
        nav.run(until=0.1, record=["blokced"])
    message = str(e.value)
    assert message.startswith("record blokced: ")
    assert "did you mean `blocked`?" in message
    # The same words as the CLI's, but for the option's name.
    assert message[len("record "):] in p.stderr.replace("--record ", "")
    with pytest.raises(hexa.ConfigError) as e:
        nav.run(until=0.1, record=["done"])
    assert "is a variable" in str(e.value) or "has no input" in str(e.value)


def test_a_closed_automatons_series_are_the_clis(cli, root, tmp_path):
    path = "automata/thermostat.ha"
    series = tmp_path / "s.svg"
    cli("run", path, "--until", "120", "--quiet", "--plot-series", series)
    run = hexa.load(root / path).run(until=120)
    assert run.series().text == series.read_text()
    # One real variable: no phase portrait, as `--plot` draws none.
    p = cli("run", path, "--until", "1", "--quiet", "--plot", tmp_path / "p.svg", check=False)
    assert p.returncode == 2 and "fewer than two real ones" in p.stderr
    with pytest.raises(hexa.RunError):
        run.plot()
    assert run._repr_svg_() is None


def test_a_closed_automaton_with_two_variables_draws_its_phase_portrait(cli, root, tmp_path):
    path = "examples/findings/bouncing_ball.ha"
    series, phase = tmp_path / "s.svg", tmp_path / "p.svg"
    cli("run", path, "--quiet", "--plot-series", series, "--plot", phase)
    run = hexa.load(root / path).run()
    assert run.series().text == series.read_text()
    assert run.plot().text == phase.read_text()
    assert run._repr_svg_() == run.plot().text
