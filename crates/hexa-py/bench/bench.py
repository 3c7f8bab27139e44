"""The package's benchmark: a study of 200 runs from Python (`hexa.study`) against `hexa study`
of the same study file, and a robot run of 100,000 steps with its trace into NumPy against the
same run without its trace; by CPU time (rusage: of this process for Python, of the child for
the CLI; user and system, every thread) and wall time, the two sides of each case run
alternately in one process, medians. Build both in release first:

    cargo build --release -p hexa-cli && pip install ./crates/hexa-py
    python3 crates/hexa-py/bench/bench.py [--reps N] [--write]

It prints the README's table (README "Python"); `--write` also puts it there, between the
markers. `--against DIR` compares the trace's cost with another build's instead (DIR a copy
of that build's installed `hexa` directory), the two alternately in one process. `--small`
runs a small case of each (a test compares its table's shape with the README's).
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


def trace_pair(module, until_s):
    """One pair: simulation I at dt = 0.3 ms (about 100,000 steps to its goal) without its trace
    and with it into NumPy (every column taken as an array), each (CPU s, wall s); and the run.
    The caller keeps the run until the next pair's runs are done, as a notebook that runs a
    cell again does (`r = nav.run(...)` frees the old run only once the new one is there)."""
    nav = module.load(os.path.join(ROOT, "automata", "navigation.ha"))
    args = dict(dt=0.0003, until=until_s, events=False, plots=False)
    w, c = time.perf_counter(), cpu_self()
    nav.run(trace=False, **args)
    bare = (cpu_self() - c, time.perf_counter() - w)
    w, c = time.perf_counter(), cpu_self()
    r = nav.run(trace=True, **args)
    t = r.trace
    columns = [t[n] for n in t.keys()]
    full = (cpu_self() - c, time.perf_counter() - w)
    return bare, full, r


def trace_cost(reps, until_s):
    bare, full = [], []
    for _ in range(reps):
        b, f, r = trace_pair(hexa, until_s)
        bare.append(b)
        full.append(f)
    steps, cols = r.summary["steps"], len(r.trace.keys())
    # The cost is the median of each pair's difference: a pair's two runs are next to each
    # other in time, so a change in the machine's load moves both.
    cost = [statistics.median(f[i] - b[i] for f, b in zip(full, bare)) for i in (0, 1)]
    sides = [med(full, i) for i in (0, 1)], [med(bare, i) for i in (0, 1)]
    return (steps, cols) + sides + (cost,)


def against(reps, until_s, other):
    """The trace's cost of the installed package and of another build's (`other`: a copy of
    that build's installed `hexa` directory), their pairs alternating in one process, so that
    the machine's changing speed moves both alike."""
    import importlib
    import shutil

    d = tempfile.mkdtemp(prefix="hexa-against-")
    shutil.copytree(other, os.path.join(d, "hexa_against"))
    sys.path.insert(0, d)
    builds = [("installed", hexa), (other, importlib.import_module("hexa_against"))]
    costs = {name: [] for name, _ in builds}
    kept = {}
    for _ in range(reps):
        for name, module in builds:
            b, f, kept[name] = trace_pair(module, until_s)
            costs[name].append(f[0] - b[0])
    lines = []
    for name, _ in builds:
        c = sorted(costs[name])
        lines.append(
            "{}: the trace costs +{:.1f} ms of CPU (median of {} pairs; quartiles {:.1f} to {:.1f})".format(
                name, 1e3 * statistics.median(c), reps, 1e3 * c[len(c) // 4], 1e3 * c[(3 * len(c)) // 4]
            )
        )
    return "\n".join(lines)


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
    ap.add_argument(
        "--against",
        metavar="DIR",
        help="compare the trace's cost with another build's package (a copy of its installed"
        " hexa directory), alternately in this process; no table",
    )
    args = ap.parse_args()
    runs, until_s, reps = (10, 0.3, 1) if args.small else (200, 60.0, args.reps)
    if args.against:
        print(against(reps, until_s, args.against))
        return
    study = study_cost(reps, args.hexa, runs)
    trace = trace_cost(reps, until_s)
    text = (
        "{}\n\nMedians of {} alternate runs of each side; the trace's cost is the median of\n"
        "the differences within each pair."
    ).format(table((runs,) + tuple(study), trace), reps)
    print(text)
    if args.write and not args.small:
        write(text)


if __name__ == "__main__":
    sys.exit(main())
