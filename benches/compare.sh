#!/bin/sh
# Before and after in one run: builds a benchmark at COMMIT (in a temporary worktree, with its own
# target directory) and in this checkout, then runs the two binaries alternately, ROUNDS times,
# so that both see the same machine. Benchmarks that exist at only one side print on that side.
#
#   benches/compare.sh COMMIT [BENCH] [ROUNDS] [FILTER...]
#   benches/compare.sh c1ca8d5 exec 3 navigation_step sim1
#
# Read ratios within one round (a busy machine slows both sides alike, a second busy core does
# not: on two cores the other core's load changes a run's time by up to a factor of two).
set -eu
base=${1:?usage: benches/compare.sh COMMIT [BENCH] [ROUNDS] [FILTER...]}
bench=${2:-exec}
rounds=${3:-2}
shift $(($# < 3 ? $# : 3))
root=$(git rev-parse --show-toplevel)
work=$(mktemp -d)
trap 'git -C "$root" worktree remove --force "$work/src" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
git -C "$root" worktree add --detach "$work/src" "$base" >/dev/null
executable() { # the bench binary that `cargo bench --no-run` built
    sed -n "s/^ *Executable benches\/$bench.rs (\(.*\))$/\1/p" | tail -1
}
before=$(cd "$work/src" && CARGO_TARGET_DIR="$work/target" cargo bench --bench "$bench" --no-run 2>&1 | executable)
after=$(cd "$root" && cargo bench --bench "$bench" --no-run 2>&1 | executable)
case $before in /*) ;; *) before=$work/src/$before ;; esac
case $after in /*) ;; *) after=$root/$after ;; esac
i=1
while [ "$i" -le "$rounds" ]; do
    echo "== round $i: before ($base)"
    (cd "$work/src" && "$before" --bench "$@")
    echo "== round $i: after ($(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet || echo '+changes'))"
    (cd "$root" && "$after" --bench "$@")
    i=$((i + 1))
done
