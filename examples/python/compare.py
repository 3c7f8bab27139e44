"""Compares two behaviour sets over generated worlds and plots the result.

    python examples/python/compare.py [--count N] [--out compare.svg]

navigation.ha (the paper's automaton) and bug2.ha (a baseline) run on N rooms, N clutter and N
mazes (seeds 1 to N) as one study; the success rate and the median path ratio per automaton and
kind of world are printed and drawn: with matplotlib when it is installed, else as the study's
own comparison plot (`hexa study --plots`, comparison.svg).
"""

import argparse
import os
import statistics
import sys

import hexa

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=5, help="worlds of each kind")
    ap.add_argument("--out", default="compare.svg", help="the plot (SVG)")
    args = ap.parse_args(argv)
    spec = {
        "name": "two-sets",
        "seed": 1,
        "base": ROOT,
        "automata": [{"file": "automata/navigation.ha"}, {"file": "automata/bug2.ha"}],
        "worlds": [
            {"generate": kind, "count": args.count, "seed": 1} for kind in ("rooms", "clutter", "maze")
        ],
    }
    study = hexa.study(spec)
    # The kind of world is the generated world's name before its seed (`maze-3`).
    table = {}
    for row in study.rows:
        kind = row["world"].split("-")[0]
        cell = table.setdefault((row["automaton"], kind), {"runs": 0, "reached": 0, "ratios": []})
        cell["runs"] += 1
        if row["end"] == "arrived":
            cell["reached"] += 1
            if row.get("ratio") is not None:
                cell["ratios"].append(row["ratio"])
    print("{:<12} {:<8} {:>5} {:>8} {:>12}".format("automaton", "worlds", "runs", "success", "median ratio"))
    for (automaton, kind), c in sorted(table.items()):
        ratio = statistics.median(c["ratios"]) if c["ratios"] else float("nan")
        print("{:<12} {:<8} {:>5} {:>7.0%} {:>12.3f}".format(automaton, kind, c["runs"], c["reached"] / c["runs"], ratio))
    draw(study, table, args.out)
    print("plot: {}".format(args.out))
    return 0


def draw(study, table, out):
    automata = sorted({a for a, _ in table})
    kinds = sorted({k for _, k in table})
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        plt = None
    if plt is not None:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        width = 0.8 / len(automata)
        for i, a in enumerate(automata):
            rates = [table[(a, k)]["reached"] / table[(a, k)]["runs"] for k in kinds]
            ax.bar([j + i * width for j in range(len(kinds))], rates, width, label=a)
        ax.set_xticks([j + 0.4 - width / 2 for j in range(len(kinds))], kinds)
        ax.set_ylabel("success rate")
        ax.set_ylim(0, 1)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out, format="svg")
        return
    # Without matplotlib: the study's own comparison plot (`hexa study --plots`).
    study.plot().save(out)


if __name__ == "__main__":
    sys.exit(main())
