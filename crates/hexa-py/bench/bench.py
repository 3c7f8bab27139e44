"""The package's benchmark: the trace of a 100,000-step run into NumPy beyond the run itself,
and a study of 200 runs from Python against `hexa study`, CPU (rusage) and wall time, the two
sides repeated alternately in one process, medians. Build both in release first:

    cargo build --release -p hexa-cli && pip install ./crates/hexa-py
    python3 crates/hexa-py/bench/bench.py [--reps N]

It prints the README's lines (README "Python").
"""

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import hexa

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
ROOT = os.path.abspath(ROOT)


def cpu_self():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def trace_cost(reps):
    """A robot run of about 100,000 steps (simulation I at dt = 0.3 ms, to its end) with and
    without its trace into NumPy."""
    nav = hexa.load(os.path.join(ROOT, "automata", "navigation.ha"))
    args = dict(dt=0.0003, until=60.0, events=False, plots=False)
    bare, full = [], []
    steps = None
    for _ in range(reps):
        w, c = time.perf_counter(), cpu_self()
        r = nav.run(trace=False, **args)
        bare.append((time.perf_counter() - w, cpu_self() - c))
        w, c = time.perf_counter(), cpu_self()
        r = nav.run(trace=True, **args)
        t = r.trace
        _ = [t[n] for n in t.keys()]
        full.append((time.perf_counter() - w, cpu_self() - c))
        steps = r.summary["steps"]
        rows = len(t)
    med = lambda xs, i: statistics.median(x[i] for x in xs)
    return steps, rows, len(t.keys()), [med(full, i) - med(bare, i) for i in (0, 1)], [med(bare, i) for i in (0, 1)]


STUDY = """name = "bench200"
seed = 1
until = 10

[[automata]]
file = "{root}/automata/navigation.ha"

[[automata]]
file = "{root}/automata/bug2.ha"

[[worlds]]
generate = "clutter"
count = 100
seed = 1
size = 4
"""


def study_cost(reps, binary):
    d = tempfile.mkdtemp(prefix="hexa-bench-")
    path = os.path.join(d, "bench200.toml")
    with open(path, "w") as f:
        f.write(STUDY.format(root=ROOT))
    cli, py = [], []
    for i in range(reps):
        out = os.path.join(d, "r{}.jsonl".format(i))
        w, c = time.perf_counter(), cpu_children()
        subprocess.run([binary, "study", path, "--out", out, "--quiet"], check=True, capture_output=True)
        cli.append((time.perf_counter() - w, cpu_children() - c))
        w, c = time.perf_counter(), cpu_self()
        s = hexa.study(path)
        py.append((time.perf_counter() - w, cpu_self() - c))
        assert len(s) == 200
    med = lambda xs, i: statistics.median(x[i] for x in xs)
    return [med(cli, i) for i in (0, 1)], [med(py, i) for i in (0, 1)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--hexa", default=os.path.join(ROOT, "target", "release", "hexa"))
    args = ap.parse_args()
    steps, rows, cols, (dw, dc), (bw, bc) = trace_cost(args.reps)
    print(
        "- the trace of a {:,}-step run ({:,} rows × {} columns) into NumPy: {:.1f} ms of wall and "
        "{:.1f} ms of CPU beyond the run itself ({:.2f} s wall, {:.2f} s CPU), medians of {} alternate runs".format(
            steps, rows, cols, dw * 1e3, dc * 1e3, bw, bc, args.reps
        )
    )
    (cw, cc), (pw, pc) = study_cost(args.reps, args.hexa)
    print(
        "- a study of 200 runs: `hexa.study` {:.2f} s wall, {:.2f} s CPU; `hexa study` {:.2f} s wall, "
        "{:.2f} s CPU: {:.3f} and {:.3f} of the CLI's, medians of {} alternate runs".format(
            pw, pc, cw, cc, pw / cw, pc / cc, args.reps
        )
    )


if __name__ == "__main__":
    sys.exit(main())
