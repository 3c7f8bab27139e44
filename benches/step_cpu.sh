#!/bin/sh
# The CPU time of one step of simulation I: `hexa run automata/navigation.ha` on
# `benches/far_goal.toml` (simulation I with the goal 1,000 km away, dt = 0.01 s) for SHORT and
# LONG seconds of simulated time, each ROUNDS times, alternating; per length the fewest CPU
# seconds (user + system of the whole process: the child's rusage, by wait4, to the
# microsecond). The marginal CPU of the longer run over the shorter one, per step, is the
# step's cost with the start-up (reading, checking, compiling) cancelled: printed in µs per
# step, so that it can be compared with another implementation's (PEER_US, if given, prints
# the ratio). With BASE (another hexa binary) the same is measured for it in the same rounds,
# and the ratio of the two. With valgrind installed, the instructions per step, the same
# difference of two runs counted by callgrind (500 and 1,000 s): a second measure that does
# not depend on the machine's load.
#
#   benches/step_cpu.sh [HEXA] [ROUNDS] [SHORT] [LONG]
#   BASE=/tmp/hexa-before PEER_US=141 benches/step_cpu.sh target/release/hexa 5
set -eu
hexa=$(realpath "${1:-target/release/hexa}")
rounds=${2:-5}
short=${3:-200}
long=${4:-2000}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$root"
dt=0.01
measure() { # measure NAME BINARY UNTIL: appends "NAME cpu" to $work/times
    python3 -c '
import os, subprocess, sys
child = subprocess.Popen(sys.argv[2:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
_, status, use = os.wait4(child.pid, 0)
if status != 0:
    sys.exit("the run failed: " + " ".join(sys.argv[2:]))
print(sys.argv[1], "%.6f" % (use.ru_utime + use.ru_stime))
' "$1" "$2" run --quiet automata/navigation.ha --scenario benches/far_goal.toml --until "$3" \
        >>"$work/times"
}
: >"$work/times"
i=1
while [ "$i" -le "$rounds" ]; do
    measure hexa_short "$hexa" "$short"
    measure hexa_long "$hexa" "$long"
    if [ -n "${BASE:-}" ]; then
        measure base_short "$(realpath "$BASE")" "$short"
        measure base_long "$(realpath "$BASE")" "$long"
    fi
    i=$((i + 1))
done
echo "== the step of simulation I (far_goal.toml), the fewest CPU seconds of $rounds rounds"
awk -v short="$short" -v long="$long" -v dt="$dt" -v peer="${PEER_US:-}" '
    { if (!($1 in cpu) || $2 < cpu[$1]) cpu[$1] = $2 }
    END {
        steps = (long - short) / dt
        printf "%-6s %12s %12s %12s\n", "binary", "cpu " short " s", "cpu " long " s", "us/step"
        for (b = 0; b < 2; b++) {
            name = b == 0 ? "hexa" : "base"
            if (!((name "_short") in cpu)) continue
            us[name] = (cpu[name "_long"] - cpu[name "_short"]) / steps * 1e6
            printf "%-6s %12.4f %12.4f %12.3f\n", name, cpu[name "_short"], cpu[name "_long"], us[name]
        }
        if ("base" in us) printf "hexa / base CPU per step: %.3f\n", us["hexa"] / us["base"]
        if (peer != "") printf "the peer (%s us/step) / hexa: %.0fx\n", peer, peer / us["hexa"]
    }' "$work/times"
if command -v valgrind >/dev/null 2>&1; then
    count() { # count BINARY UNTIL: the instructions callgrind counts
        valgrind --tool=callgrind --callgrind-out-file="$work/cg" "$1" run --quiet \
            automata/navigation.ha --scenario benches/far_goal.toml --until "$2" 2>&1 >/dev/null |
            awk '/Collected/ { print $NF }'
    }
    echo "== instructions per step (callgrind, 500 s against 1000 s)"
    for b in hexa ${BASE:+base}; do
        bin=$hexa
        [ "$b" = base ] && bin=$(realpath "$BASE")
        a=$(count "$bin" 500)
        z=$(count "$bin" 1000)
        echo "$b $a $z" | awk -v dt="$dt" '{ printf "%-6s %10.0f instructions/step\n", $1, ($3 - $2) / (500 / dt) }'
    done
fi
