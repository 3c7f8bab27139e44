#!/bin/sh
# What `hexa run --out` costs per step, by CPU: simulation I on `benches/far_goal.toml` (dt =
# 0.01 s) for SHORT and LONG seconds of simulated time, without an output, with the CSV trace
# and with the Arrow file, each ROUNDS times, alternating; per case the fewest CPU seconds (user
# + system of every thread: the child's rusage, by wait4). The marginal CPU of the longer run
# over the shorter, per step, cancels the start-up; each output's is printed against the run
# without one. With CALLGRIND=1, the instructions per step too, the same difference of two runs
# (SHORT and 2·SHORT) counted by callgrind over every thread: a measure the load does not move.
#
#   benches/out_cpu.sh [HEXA] [ROUNDS] [SHORT] [LONG]
#   CALLGRIND=1 benches/out_cpu.sh target/release/hexa 5 100 1000
set -eu
hexa=$(realpath "${1:-target/release/hexa}")
rounds=${2:-5}
short=${3:-100}
long=${4:-1000}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$root"
args="automata/navigation.ha --scenario benches/far_goal.toml"
out_of() { # out_of CASE: the arguments that write CASE's output
    case $1 in
    none) ;;
    csv) echo "--out $work/t.csv" ;;
    feather) echo "--out $work/t.feather" ;;
    esac
}
measure() { # measure CASE UNTIL: appends "CASE UNTIL cpu" to $work/times
    # shellcheck disable=SC2046
    python3 -c '
import os, subprocess, sys
child = subprocess.Popen(sys.argv[3:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
_, status, use = os.wait4(child.pid, 0)
if status != 0:
    sys.exit("the run failed: " + " ".join(sys.argv[3:]))
print(sys.argv[1], sys.argv[2], "%.6f" % (use.ru_utime + use.ru_stime))
' "$1" "$2" "$hexa" run --quiet $args --until "$2" $(out_of "$1") >>"$work/times"
}
: >"$work/times"
i=1
while [ "$i" -le "$rounds" ]; do
    for c in none csv feather; do
        measure $c "$short"
        measure $c "$long"
    done
    i=$((i + 1))
done
echo "== --out on far_goal.toml, $short s and $long s, the fewest CPU seconds of $rounds rounds"
awk -v short="$short" -v long="$long" '
    { k = $1 " " $2; if (!(k in cpu) || $3 < cpu[k]) cpu[k] = $3 }
    END {
        steps = (long - short) / 0.01
        printf "%-8s %12s %12s %10s %10s\n", "output", "cpu short", "cpu long", "us/step", "ratio"
        base = (cpu["none " long] - cpu["none " short]) / steps * 1e6
        split("none csv feather", cases, " ")
        for (i = 1; i <= 3; i++) {
            c = cases[i]
            us = (cpu[c " " long] - cpu[c " " short]) / steps * 1e6
            printf "%-8s %12.4f %12.4f %10.3f %10.2f\n", c, cpu[c " " short], cpu[c " " long], us, us / base
        }
    }' "$work/times"
if [ "${CALLGRIND:-0}" = 1 ] && command -v valgrind >/dev/null; then
    echo "== instructions per step (callgrind, ${short} s against $((2 * short)) s)"
    printf "%-8s %14s %10s\n" output "instr/step" ratio
    for c in none csv feather; do
        for u in "$short" "$((2 * short))"; do
            # shellcheck disable=SC2046
            valgrind --tool=callgrind --callgrind-out-file="$work/cg.$c.$u" "$hexa" run --quiet \
                $args --until "$u" $(out_of "$c") 2>"$work/cg.$c.$u.log" >/dev/null
            grep -o 'Collected : [0-9]*' "$work/cg.$c.$u.log" | awk '{ print $3 }' >"$work/ir.$c.$u"
        done
        awk -v c="$c" -v steps="$(echo "$short / 0.01" | bc)" -v a="$(cat "$work/ir.$c.$short")" \
            -v b="$(cat "$work/ir.$c.$((2 * short))")" 'BEGIN { printf "%-8s %14.0f\n", c, (b - a) / steps }' \
            >>"$work/ir"
    done
    awk 'NR == 1 { base = $2 } { printf "%-8s %14.0f %10.2f\n", $1, $2, $2 / base }' "$work/ir"
fi
