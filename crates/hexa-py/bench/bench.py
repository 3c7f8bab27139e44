"""The package's benchmark: a study of 200 runs from Python (`hexa.study`) against `hexa study`
of the same study file, and a robot run of 100,000 steps with its trace into NumPy against the
same run without its trace; by CPU time (rusage: of this process for Python, of the child for
the CLI; user and system, every thread) and wall time, the two sides of each case run
alternately in one process, medians. Build both in release first:

    cargo build --release -p hexa-cli && pip install ./crates/hexa-py
    python3 crates/hexa-py/bench/bench.py [--reps N] [--write]

It prints the README's table (README "Python"); `--write` also puts it there, between the
markers. `--small` runs a small case of each (a test compares its table's shape with the
README's).
"""

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import hexa

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
ROOT = os.path.abspath(ROOT)
README = os.path.join(ROOT, "README.md")
BEGIN, END = "<!-- python-bench -->", "<!-- /python-bench -->"

HEADER = [
    "case",
    "size",
    "from Python: CPU (s)",
    "wall (s)",
    "against: CPU (s)",
    "wall (s)",
    "Python's cost",
    "target",
]
STUDY_CASE = "`hexa.study` against `hexa study` of the same file"
TRACE_CASE = "a robot run with its trace into NumPy against the run without"


def cpu_self():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def med(xs, i):
    return statistics.median(x[i] for x in xs)


def trace_cost(reps, until_s):
    """Simulation I at dt = 0.3 ms (about 100,000 steps to its goal) with and without its trace
    into NumPy (every column taken as an array)."""
    nav = hexa.load(os.path.join(ROOT, "automata", "navigation.ha"))
    args = dict(dt=0.0003, until=until_s, events=False, plots=False)
    bare, full = [], []
    for _ in range(reps):
        w, c = time.perf_counter(), cpu_self()
        r = nav.run(trace=False, **args)
        bare.append((cpu_self() - c, time.perf_counter() - w))
        w, c = time.perf_counter(), cpu_self()
        r = nav.run(trace=True, **args)
        t = r.trace
        columns = [t[n] for n in t.keys()]
        full.append((cpu_self() - c, time.perf_counter() - w))
    steps = r.summary["steps"]
    # The cost is the median of each pair's difference: a pair's two runs are next to each
    # other in time, so a change in the machine's load moves both.
    cost = [statistics.median(f[i] - b[i] for f, b in zip(full, bare)) for i in (0, 1)]
    sides = [med(full, i) for i in (0, 1)], [med(bare, i) for i in (0, 1)]
    return (steps, len(columns)) + sides + (cost,)


STUDY = """name = "bench"
seed = 1
until = 10

[[automata]]
file = "{root}/automata/navigation.ha"

[[automata]]
file = "{root}/automata/bug2.ha"

[[worlds]]
generate = "clutter"
count = {count}
seed = 1
size = 4
"""


def study_cost(reps, binary, runs):
    d = tempfile.mkdtemp(prefix="hexa-bench-")
    path = os.path.join(d, "bench.toml")
    with open(path, "w") as f:
        f.write(STUDY.format(root=ROOT, count=runs // 2))
    cli, py = [], []
    for i in range(reps):
        out = os.path.join(d, "r{}.jsonl".format(i))
        w, c = time.perf_counter(), cpu_children()
        subprocess.run([binary, "study", path, "--out", out, "--quiet"], check=True, capture_output=True)
        cli.append((cpu_children() - c, time.perf_counter() - w))
        w, c = time.perf_counter(), cpu_self()
        s = hexa.study(path)
        py.append((cpu_self() - c, time.perf_counter() - w))
        assert len(s) == runs, (len(s), runs)
    return [med(py, i) for i in (0, 1)], [med(cli, i) for i in (0, 1)]


def table(study, trace):
    """The README's table of the two cases' medians."""
    runs, (pc, pw), (cc, cw) = study
    steps, cols, (fc, fw), (bc, bw), (dc, dw) = trace
    rows = [
        HEADER,
        ["---", "---", "---:", "---:", "---:", "---:", "---:", "---"],
        [
            STUDY_CASE,
            "{} runs".format(runs),
            "{:.2f}".format(pc),
            "{:.2f}".format(pw),
            "{:.2f}".format(cc),
            "{:.2f}".format(cw),
            "CPU ×{:.3f}, wall ×{:.3f}".format(pc / cc, pw / cw),
            "within 5 %",
        ],
        [
            TRACE_CASE,
            "{:,} steps × {} columns".format(steps, cols),
            "{:.3f}".format(fc),
            "{:.3f}".format(fw),
            "{:.3f}".format(bc),
            "{:.3f}".format(bw),
            "CPU +{:.1f} ms, wall +{:.1f} ms".format(dc * 1e3, dw * 1e3),
            "under 50 ms of CPU",
        ],
    ]
    return "\n".join("| " + " | ".join(r) + " |" for r in rows)


def write(text):
    with open(README, encoding="utf-8") as f:
        readme = f.read()
    block = re.compile(re.escape(BEGIN) + ".*?" + re.escape(END), re.S)
    if not block.search(readme):
        sys.exit("README.md has no {} … {} block".format(BEGIN, END))
    readme = block.sub(lambda _: "{}\n{}\n{}".format(BEGIN, text, END), readme, count=1)
    with open(README, "w", encoding="utf-8") as f:
        f.write(readme)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--hexa", default=os.path.join(ROOT, "target", "release", "hexa"))
    ap.add_argument("--small", action="store_true", help="10 runs and 1,000 steps, once")
    ap.add_argument("--write", action="store_true", help="put the table in README.md")
    args = ap.parse_args()
    runs, until_s, reps = (10, 0.3, 1) if args.small else (200, 60.0, args.reps)
    study = study_cost(reps, args.hexa, runs)
    trace = trace_cost(reps, until_s)
    text = "{}\n\nMedians of {} alternate runs of each side; the trace's cost is the median of\nthe differences within each pair.".format(
        table((runs,) + tuple(study), trace), reps
    )
    print(text)
    if args.write and not args.small:
        write(text)


if __name__ == "__main__":
    sys.exit(main())
