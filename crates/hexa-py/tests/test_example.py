"""examples/python/compare.py: two behaviour sets over generated worlds, the table and the plot
(matplotlib's where it is installed, else the study's own comparison plot)."""

import subprocess
import sys

import hexa


def test_the_example_compares_two_sets_and_plots(root, tmp_path):
    out = tmp_path / "compare.svg"
    p = subprocess.run(
        [sys.executable, str(root / "examples" / "python" / "compare.py"), "--count", "2", "--out", str(out)],
        capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0].split() == ["automaton", "worlds", "runs", "success", "median", "ratio"]
    body = [l.split() for l in lines[1:-1]]
    assert {(r[0], r[1]) for r in body} == {
        (a, k) for a in ("navigation", "bug2") for k in ("rooms", "clutter", "maze")
    }
    assert all(r[2] == "2" for r in body)
    assert out.read_text().lstrip().startswith(("<?xml", "<svg"))


def test_a_studys_plot_is_the_clis_comparison(root):
    s = hexa.study({"seed": 1, "until": 3, "base": str(root),
                    "automata": [{"file": "automata/navigation.ha"}],
                    "worlds": [{"generate": "maze", "count": 1, "size": 4}]})
    svg = s._repr_svg_()
    assert "<svg" in svg[:300] and "navigation" in svg
