#!/bin/sh
# The peak memory of `hexa run` with the plots and the replay page (`--plot --plot-series
# --html`), against the same run without them, on runs of growing length: simulation I with
# the goal 1,000 km away (benches/far_goal.toml), as long as `--until` (STEPS × dt). Per run
# the peak resident set (the child's ru_maxrss, by wait4; what `/usr/bin/time -v` reports as
# "Maximum resident set size"), its CPU seconds (user + system, every thread) and wall
# seconds; and the growth of each case's peak from the shortest run to the longest. Prints
# the README's table.
#
#   benches/plot_memory.sh [HEXA] [STEPS...]
#   benches/plot_memory.sh target/release/hexa 100000 1000000 10000000
set -eu
hexa=$(realpath "${1:-target/release/hexa}")
[ $# -gt 0 ] && shift
[ $# -gt 0 ] || set -- 100000 1000000 10000000
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$root"
: >"$work/rows"
for steps in "$@"; do
    until_s=$(python3 -c "import sys; print(int(sys.argv[1]) / 100)" "$steps")
    for case in none plots; do
        case $case in
        none) extra="" ;;
        plots) extra="--plot $work/p.svg --plot-series $work/s.svg --html $work/r.html" ;;
        esac
        # shellcheck disable=SC2086
        python3 -c '
import os, subprocess, sys, time
start = time.perf_counter()
child = subprocess.Popen(sys.argv[3:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
_, status, use = os.wait4(child.pid, 0)
if os.waitstatus_to_exitcode(status) != 0:
    sys.exit("%s failed: exit %d" % (" ".join(sys.argv[3:]), os.waitstatus_to_exitcode(status)))
print(sys.argv[1], sys.argv[2], "%.1f" % (use.ru_maxrss / 1024), "%.2f" % (use.ru_utime + use.ru_stime), "%.2f" % (time.perf_counter() - start))
' "$steps" "$case" "$hexa" run --quiet automata/navigation.ha --scenario benches/far_goal.toml \
            --until "$until_s" $extra >>"$work/rows"
        rm -f "$work/p.svg" "$work/s.svg" "$work/r.html"
    done
done
awk '
    BEGIN {
        print "| steps | peak, no output (MiB) | peak, `--plot --plot-series --html` (MiB) | CPU, no output (s) | CPU, with them (s) | wall, with them (s) |"
        print "|---:|---:|---:|---:|---:|---:|"
    }
    { peak[$1, $2] = $3; cpu[$1, $2] = $4; wall[$1, $2] = $5; if (!($1 in seen)) { seen[$1] = 1; order[n++] = $1 } }
    END {
        for (i = 0; i < n; i++) {
            s = order[i]
            printf "| %d | %.1f | %.1f | %.2f | %.2f | %.2f |\n", s, peak[s, "none"], peak[s, "plots"], cpu[s, "none"], cpu[s, "plots"], wall[s, "plots"]
        }
        a = order[0]; b = order[n - 1]
        printf "\nfrom %d to %d steps the peak grows by %.1f MiB without outputs, %.1f MiB with the plots\n", a, b, peak[b, "none"] - peak[a, "none"], peak[b, "plots"] - peak[a, "plots"]
    }' "$work/rows"
