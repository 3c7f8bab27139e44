#!/bin/sh
# What the workspace crates' opt-level does to `cargo test` from a clean checkout: for each
# round and each LEVEL, the checkout's HEAD (exported, so edits made meanwhile do not count)
# built from an empty target directory with `cargo test --no-run`, then `cargo test` run on
# it, with CARGO_PROFILE_DEV_OPT_LEVEL=LEVEL (dependencies keep Cargo.toml's
# `[profile.dev.package."*"]`). Levels alternate within a round, so that each sees the same
# machine. Prints one line per step: wall and CPU (user + system, from /usr/bin/time: cargo,
# rustc and the test binaries) in seconds, and the exit code; a step that fails keeps its log
# in target/test_profile/. With SEED=DIR, each build starts from a copy of the target directory
# DIR instead of an empty one (dependencies built there already, so only the workspace's crates,
# whose opt-level is what differs, are compiled).
#
#   benches/test_profile.sh [ROUNDS] [LEVEL...]
#   benches/test_profile.sh 2 0 1
set -u
rounds=${1:-2}
[ $# -gt 0 ] && shift
[ $# -gt 0 ] || set -- 0 1
root=$(git rev-parse --show-toplevel)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir "$work/src"
git -C "$root" archive HEAD | tar -x -C "$work/src"
echo "# $(git -C "$root" rev-parse --short HEAD), $(nproc) cores, $(rustc --version)"
echo "# round level step wall_s cpu_s exit"
timed() { # LABEL COMMAND...: one line of figures for COMMAND, run in the exported tree
    label=$1
    shift
    code=0
    (cd "$work/src" && /usr/bin/time -f "%e %U %S" -o "$work/time" "$@" >"$work/log" 2>&1) || code=$?
    # With a failure, time(1) writes a line about it first.
    tail -1 "$work/time" | awk -v l="$label" -v c="$code" '{ printf "%s %.1f %.1f %s\n", l, $1, $2 + $3, c }'
    if [ "$code" -ne 0 ]; then
        mkdir -p "$root/target/test_profile"
        cp "$work/log" "$root/target/test_profile/$(echo "$label" | tr ' ' -).log"
    fi
}
i=1
while [ "$i" -le "$rounds" ]; do
    for level in "$@"; do
        export CARGO_TARGET_DIR="$work/target" CARGO_PROFILE_DEV_OPT_LEVEL="$level"
        rm -rf "$work/target"
        if [ -n "${SEED:-}" ]; then cp -r "$SEED" "$work/target"; fi
        timed "$i $level build" cargo test --no-run
        timed "$i $level run" cargo test
        rm -rf "$work/target"
    done
    i=$((i + 1))
done
