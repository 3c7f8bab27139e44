"""The benchmark's table in the README: a small case of `bench/bench.py` reruns, and its table
has the README's shape — the same header, cases and targets, row by row (the figures are the
machine's, never compared)."""

import pathlib
import re
import subprocess
import sys

BENCH = pathlib.Path(__file__).resolve().parents[1] / "bench" / "bench.py"


def _table(text):
    """The table's rows as cells, the separator row left out."""
    rows = [
        [c.strip() for c in line.strip().strip("|").split("|")]
        for line in text.splitlines()
        if line.startswith("|")
    ]
    return [r for r in rows if not all(set(c) <= set("-:") for c in r)]


def _shape(rows):
    """What does not depend on the figures: the header, and each row's case and target."""
    return [rows[0]] + [(r[0], r[-1], len(r)) for r in rows[1:]]


def test_the_readmes_benchmark_table_has_the_shape_a_small_run_of_the_bench_prints(root, hexa_bin):
    readme = (root / "README.md").read_text()
    block = re.search(r"<!-- python-bench -->\n(.*?)<!-- /python-bench -->", readme, re.S)
    assert block, "README.md has the python-bench block"
    written = _table(block.group(1))
    assert len(written) == 3, written
    p = subprocess.run(
        [sys.executable, str(BENCH), "--small", "--hexa", str(hexa_bin)],
        cwd=root, capture_output=True, text=True, check=True,
    )
    printed = _table(p.stdout)
    assert _shape(printed) == _shape(written)
    # The figures are numbers, finite and not negative.
    for row in printed[1:]:
        for cell in row[2:6]:
            x = float(cell)
            assert 0.0 <= x < float("inf"), row
    assert re.fullmatch(r"CPU ×\d+\.\d{3}, wall ×\d+\.\d{3}", printed[1][6]), printed[1]
    assert re.fullmatch(r"CPU [+-]-?\d+\.\d ms, wall [+-]-?\d+\.\d ms", printed[2][6]), printed[2]
