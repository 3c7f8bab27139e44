#!/usr/bin/env bash
# The README's Slurm job array on a real scheduler: installs Debian's slurm-wlm and munge when
# absent (as root), writes a one-node slurm.conf for localhost in a temporary directory, starts
# munged, slurmctld and slurmd there itself, submits the README's script (extracted from the
# README: the one a user copies) as `sbatch --array=0-2 --wait` over a small study, merges the
# shards with `hexa study merge --complete`, and compares the merged rows with the whole study
# run directly: equal bit for bit but `wall_s`. It stops the daemons it started (trap EXIT) and
# prints their logs when it fails. Elsewhere (not Linux, not root, no apt-get) it skips with a
# message. Usage: tests/slurm/run.sh [HEXA_BINARY]   (default: target/debug/hexa, built)
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD

skip() { echo "slurm test skipped: $*"; exit 0; }
[ "$(uname -s)" = Linux ] || skip "not Linux"
[ "$(id -u)" = 0 ] || skip "not root (it installs and starts slurmctld, slurmd and munged)"
if ! command -v sbatch >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  command -v apt-get >/dev/null || skip "no slurm-wlm or munge, and no apt-get to install them"
  started_install=$(date +%s)
  # The package lists may be there from CI's other installs; updated only when they are not.
  apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null \
    || { apt-get update >/dev/null && apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null; }
  echo "slurm test: installed slurm-wlm and munge in $(( $(date +%s) - started_install )) s"
fi

HEXA=${1:-}
if [ -z "$HEXA" ]; then
  cargo build --quiet --locked -p hexa-cli
  HEXA=$ROOT/target/debug/hexa
fi
HEXA=$(cd "$(dirname "$HEXA")" && pwd)/$(basename "$HEXA")

D=$(mktemp -d /tmp/hexa-slurm.XXXXXX)
PIDS=()
ok=0
stop() {
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  if [ "$ok" != 1 ]; then
    for log in "$D"/*.log; do [ -f "$log" ] && { echo "---- $log"; tail -n 40 "$log"; }; done
  fi
  rm -rf "$D"
}
trap stop EXIT
started=$(date +%s)

# Ports of this test's own (another test's daemons may hold the defaults).
PORT=$(( 20000 + RANDOM % 20000 ))
mkdir -p "$D/state" "$D/spool" "$D/work/results"
mungekey --create --keyfile="$D/munge.key" 2>/dev/null || dd if=/dev/urandom of="$D/munge.key" bs=1024 count=1 status=none
chmod 600 "$D/munge.key"
munged --foreground --force --key-file="$D/munge.key" --socket="$D/munge.sock" \
  --pid-file="$D/munged.pid" --log-file="$D/munged.log" --seed-file="$D/munge.seed" >"$D/munged.out.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$D/munge.sock" ] && break; sleep 0.2; done
[ -S "$D/munge.sock" ] || { echo "munged did not start" >&2; exit 1; }

# The node as slurmd sees the machine (CPUs, memory), named localhost.
NODE=$(slurmd -C | head -n 1 | sed -E 's/^NodeName=[^ ]+/NodeName=localhost NodeAddr=127.0.0.1/')
cat > "$D/slurm.conf" <<CONF
ClusterName=hexa-test
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$D/munge.sock
SlurmctldPort=$PORT
SlurmdPort=$(( PORT + 1 ))
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
SwitchType=switch/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
$NODE State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$D/slurm.conf
slurmctld -D -f "$SLURM_CONF" >"$D/slurmctld.out.log" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" -N localhost >"$D/slurmd.out.log" 2>&1 &
PIDS+=($!)
idle=
for _ in $(seq 120); do
  if sinfo -h -o %t 2>/dev/null | grep -qx idle; then idle=1; break; fi
  sleep 0.5
done
[ -n "$idle" ] || { echo "the node did not become idle in 60 s: $(sinfo 2>&1)" >&2; exit 1; }
echo "slurm test: slurmctld and slurmd up in $(( $(date +%s) - started )) s"

# A small study: two automata on three generated worlds, six runs.
cat > "$D/work/small.toml" <<TOML
name = "small"
seed = 1
until = 30

[[automata]]
file = "$ROOT/automata/navigation.ha"

[[automata]]
file = "$ROOT/automata/bug2.ha"

[[worlds]]
generate = "clutter"
count = 3
seed = 1
size = 4
TOML

# The README's job script, as a user copies it.
awk '/^```bash$/ { inside = 1; text = ""; next }
     inside && /^```$/ { if (text ~ /#SBATCH --job-name=compare/) { printf "%s", text; exit } inside = 0; next }
     inside { text = text $0 "\n" }' "$ROOT/README.md" > "$D/work/compare.sbatch"
grep -q 'shard env/' "$D/work/compare.sbatch" || { echo "no job script with --shard env/ in the README" >&2; exit 1; }
cd "$D/work"
# The study and the binary for the array: three shards on this node's CPUs.
export STUDY=$D/work/small.toml PATH=$(dirname "$HEXA"):$PATH
timeout 600 sbatch --wait --array=0-2 --cpus-per-task=1 --output="$D/job-%a.log" compare.sbatch
"$HEXA" study merge results/compare.*.jsonl -o merged.jsonl --complete
"$HEXA" study "$STUDY" --out whole.jsonl --quiet >/dev/null
python3 - merged.jsonl whole.jsonl <<'PY'
import json, sys
def rows(path):
    out = []
    for line in open(path):
        r = json.loads(line)
        r.pop("wall_s")
        out.append(r)
    return sorted(out, key=lambda r: r["index"])
merged, whole = rows(sys.argv[1]), rows(sys.argv[2])
assert len(whole) == 6, len(whole)
assert merged == whole, "the merged shards differ from the whole study"
print("slurm test: {} runs in 3 shards merged, equal to the whole study but wall_s".format(len(merged)))
PY
ok=1
echo "slurm test: passed in $(( $(date +%s) - started )) s"
