#!/bin/sh
# How run, check and a study grow with the automaton: a ring of N behaviours and N edges (each
# behaviour moves `x` up and steps to the next at `x >= 1`, driving the robot straight on), at
# N = 1,000, 10,000 and 100,000. Per command, the CPU time (user + system, of the whole process,
# by /usr/bin/time) at each size and the exponent fitted to them (the least-squares slope of
# log CPU against log N): 1.0 is linear. The study's runs (two worlds, one thread, 10 s each) are
# short, so that its cost is the automaton's, not the robot's steps.
#
#   benches/scaling.sh [HEXA] [SIZES...]
#   benches/scaling.sh target/release/hexa 1000 10000 100000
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
cpu() { # cpu COMMAND...: its CPU time in seconds (its exit code is the command's own)
    /usr/bin/time -f "%U %S" -o "$work/time" "$@" >/dev/null 2>"$work/err" || true
    tail -1 "$work/time" | awk '{ print $1 + $2 }'
}
for n in $sizes; do
    ring "$n" >"$work/ring$n.ha"
    cat >"$work/study$n.toml" <<TOML
name = "ring$n"
seed = 1
until = 10
[[automata]]
file = "ring$n.ha"
[[worlds]]
generate = "rooms"
count = 2
seed = 1
TOML
done
printf '%-22s' command
for n in $sizes; do printf '%12s' "N=$n"; done
echo "   exponent"
for c in "run" "check --no-analysis" "check" "study"; do
    printf '%-22s' "$c"
    for n in $sizes; do
        case $c in
        study) t=$(RAYON_NUM_THREADS=1 cpu "$hexa" study "$work/study$n.toml" --out "$work/ring$n.jsonl") ;;
        *) t=$(cpu "$hexa" $c "$work/ring$n.ha") ;;
        esac
        printf '%11.2fs' "$t"
        echo "$n $t" >>"$work/fit.$c"
    done
    awk '{ x = log($1); y = log($2 > 0 ? $2 : 0.005); sx += x; sy += y; sxx += x * x; sxy += x * y; k++ }
        END { printf "   %.2f\n", (k * sxy - sx * sy) / (k * sxx - sx * sx) }' "$work/fit.$c"
done
