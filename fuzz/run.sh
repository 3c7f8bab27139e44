#!/usr/bin/env bash
# Runs each fuzz target for a bounded time and fails on a crash, a hang (10 s on one input) or an
# out-of-memory (2 GB):
#
#   fuzz/run.sh [SECONDS [TARGET...]]     # default: 60 s each, targets front check run scenario
#
# Needs cargo-fuzz (`cargo install cargo-fuzz --locked`); builds on the stable toolchain without a
# sanitizer (`-s none`). Each target starts from its committed seed corpus `fuzz/corpus/TARGET/`
# and keeps what it finds in `fuzz/work/TARGET/` (not committed); a crash is saved under
# `fuzz/artifacts/TARGET/` and its log is `fuzz/work/TARGET.log`. Replay a crash with
# `cargo fuzz run -s none TARGET fuzz/artifacts/TARGET/crash-...`, shrink it with
# `cargo fuzz tmin -s none TARGET FILE`, and keep it as a regression test in
# `tests/it/fuzz_regressions.rs`.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(front check run scenario)
fi
case $seconds in
  '' | *[!0-9]*)
    echo "fuzz/run.sh: SECONDS must be a whole number, not \`$seconds\`" >&2
    exit 2
    ;;
esac
if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "fuzz/run.sh: cargo-fuzz is not installed; install it with \`cargo install cargo-fuzz --locked\`" >&2
  exit 2
fi

cargo fuzz build -s none

failed=()
for t in "${targets[@]}"; do
  case $t in
    front | check | run) dict=fuzz/dict/hexa.dict ;;
    scenario) dict=fuzz/dict/scenario.dict ;;
    *)
      echo "fuzz/run.sh: no target \`$t\` (targets: front check run scenario)" >&2
      exit 2
      ;;
  esac
  mkdir -p "fuzz/work/$t" "fuzz/artifacts/$t"
  log=fuzz/work/$t.log
  if cargo fuzz run -s none "$t" "fuzz/work/$t" "fuzz/corpus/$t" -- \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -dict="$dict" \
    -print_final_stats=1 >"$log" 2>&1; then
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    echo "$t: ${execs:-?} executions in $seconds s, no crash"
  else
    echo "$t: CRASH (input under fuzz/artifacts/$t/, log $log):"
    grep -E '^(==[0-9]+== ?ERROR|thread .* panicked|SUMMARY|artifact_prefix|Test unit written)' "$log" | head -20 || true
    failed+=("$t")
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "crashed: ${failed[*]}"
  exit 1
fi
