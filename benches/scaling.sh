#!/bin/sh
# How run, check and a study grow with the automaton, on two shapes of N = 1,000, 10,000 and
# 100,000: a ring of N behaviours and N edges (each behaviour moves `x` up and steps to the next
# at `x >= 1`, driving the robot straight on), and a fan of N edges over 100 behaviours (the
# ring of 100, each behaviour with N/100 edges to the next at `x >= 1 + j/(N/100)`: the first
# fires, the others are never enabled, so the checker has a finding or a search for each). Per
# shape and command, the CPU time (user + system, of the whole process: its rusage, by wait4) at
# each size and the exponent fitted to them (the least-squares slope of log CPU against log N):
# 1.0 is linear. The study's runs (two worlds, one thread, 10 s each) are short, so that its
# cost is the automaton's, not the robot's steps.
#
# SHAPES (default "ring fan") chooses the shapes.
#
#   benches/scaling.sh [HEXA] [SIZES...]
#   benches/scaling.sh target/release/hexa 1000 10000 100000
#   SHAPES=fan benches/scaling.sh target/release/hexa 1000 3000 10000
set -eu
hexa=$(realpath "${1:-target/release/hexa}")
shift $(($# < 1 ? $# : 1))
sizes=${*:-1000 10000 100000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ring() { # ring N: the automaton's text
    awk -v n="$1" 'BEGIN {
        print "automaton ring"
        print "input p: vec2 from robot.reference"
        print "output u: vec2 to robot.reference_velocity = [0, 0]"
        print "var x: real = 0 in [0, 2]"
        for (i = 0; i < n; i++) printf "behaviour b%d { der x = %d\n u = [0.05, 0] }\n", i, 1 + i % 3
        print "initial b0"
        for (i = 0; i < n; i++) printf "b%d -> b%d when x >= 1 do x := 0\n", i, (i + 1) % n
    }'
}
fan() { # fan N: the automaton's text, N edges over 100 behaviours
    awk -v n="$1" 'BEGIN {
        m = 100
        k = n / m
        print "automaton fan"
        print "input p: vec2 from robot.reference"
        print "output u: vec2 to robot.reference_velocity = [0, 0]"
        print "var x: real = 0 in [0, 2]"
        for (i = 0; i < m; i++) printf "behaviour b%d { der x = %d\n u = [0.05, 0] }\n", i, 1 + i % 3
        print "initial b0"
        for (e = 0; e < n; e++) {
            i = e % m
            j = int(e / m)
            printf "b%d -> b%d when x >= %.6f do x := 0\n", i, (i + 1) % m, 1 + j / k
        }
    }'
}
cpu() { # cpu COMMAND...: its CPU time in seconds, from its rusage to the microsecond (its exit code is the command's own)
    python3 -c '
import os, subprocess, sys
child = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
_, _, use = os.wait4(child.pid, 0)
print("%.6f" % (use.ru_utime + use.ru_stime))
' "$@"
}
for shape in ${SHAPES:-ring fan}; do
    for n in $sizes; do
        $shape "$n" >"$work/$shape$n.ha"
        cat >"$work/study$shape$n.toml" <<TOML
name = "$shape$n"
seed = 1
until = 10
[[automata]]
file = "$shape$n.ha"
[[worlds]]
generate = "rooms"
count = 2
seed = 1
TOML
    done
    echo "== $shape"
    printf '%-22s' command
    for n in $sizes; do printf '%12s' "N=$n"; done
    echo "   exponent"
    for c in "run" "check --no-analysis" "check" "study"; do
        printf '%-22s' "$c"
        fit="$work/fit.$shape.$(echo "$c" | tr -c 'a-z' _)"
        for n in $sizes; do
            case $c in
            study) t=$(RAYON_NUM_THREADS=1 cpu "$hexa" study "$work/study$shape$n.toml" --out "$work/$shape$n.jsonl") ;;
            *) t=$(cpu "$hexa" $c "$work/$shape$n.ha") ;;
            esac
            printf '%11.3fs' "$t"
            echo "$n $t" >>"$fit"
        done
        awk '{ x = log($1); y = log($2 > 0 ? $2 : 0.005); sx += x; sy += y; sxx += x * x; sxy += x * y; k++ }
            END { printf "   %.2f\n", (k * sxy - sx * sy) / (k * sxx - sx * sx) }' "$fit"
    done
done
