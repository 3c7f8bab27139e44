#!/bin/sh
# What `hexa run`'s outputs cost: simulation I (3,278 steps) and a 60,000-step run (wall_end,
# `--until 600`), each without an output, with `--out` as CSV, as CSV every 10th row, as an
# Arrow IPC file (`.feather`), and with `--events`. Per case the fewest CPU seconds of ROUNDS
# runs (user + system of every thread of the process: the rusage of the child, by wait4, to
# the microsecond) and the wall seconds of that run, and each against the run without an
# output; the cases alternate within each round, so that all see the same machine. The
# `_null` cases write to /dev/null (through a symbolic link with the format's extension): the
# format's cost without the file system's.
#
#   benches/trace.sh [HEXA] [ROUNDS]
#   benches/trace.sh target/release/hexa 5
set -eu
hexa=$(realpath "${1:-target/release/hexa}")
rounds=${2:-5}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ln -s /dev/null "$work/null.csv"
ln -s /dev/null "$work/null.feather"
cd "$root"
measure() { # measure NAME ARGS...: appends "NAME cpu wall" per round to $work/times
    name=$1
    shift
    python3 -c '
import os, subprocess, sys, time
start = time.perf_counter()
child = subprocess.Popen(sys.argv[2:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
_, _, use = os.wait4(child.pid, 0)
print(sys.argv[1], "%.4f" % (use.ru_utime + use.ru_stime), "%.4f" % (time.perf_counter() - start))
' "$name" "$hexa" run --quiet "$@" >>"$work/times"
}
for run in sim1 long; do
    case $run in
    sim1) args="automata/navigation.ha" ;;
    long) args="automata/navigation.ha --scenario examples/scenarios/wall_end.toml --until 600" ;;
    esac
    : >"$work/times"
    i=1
    while [ "$i" -le "$rounds" ]; do
        # shellcheck disable=SC2086
        {
            measure none $args
            measure csv $args --out "$work/t.csv"
            measure csv_every_10 $args --out "$work/t.csv" --out-every 10
            measure feather $args --out "$work/t.feather"
            measure csv_null $args --out "$work/null.csv"
            measure feather_null $args --out "$work/null.feather"
            measure events $args --events "$work/e.jsonl"
        }
        i=$((i + 1))
    done
    echo "== $run ($args), the fewest CPU seconds of $rounds rounds"
    awk '
        { if (!($1 in cpu) || $2 < cpu[$1]) { cpu[$1] = $2; wall[$1] = $3 }; if (!($1 in seen)) { seen[$1] = 1; order[n++] = $1 } }
        END {
            printf "%-14s %9s %9s %10s %10s\n", "output", "cpu (s)", "wall (s)", "cpu ratio", "wall ratio"
            for (i = 0; i < n; i++) {
                k = order[i]
                printf "%-14s %9.4f %9.4f %10.2f %10.2f\n", k, cpu[k], wall[k], cpu[k] / cpu["none"], wall[k] / wall["none"]
            }
        }' "$work/times"
done
