#!/usr/bin/env bash
# Runs `mfcalib validate` as a Slurm job array on a single-node Slurm brought up here, merges the
# shards in a dependent job, and checks that the merged report equals a single-process run of the
# same plan bit for bit (apart from the per-trial timings and the command line).
#
#   scripts/slurm-validate.sh [--mfcalib BIN] [--shards N] [--keep] [--work DIR] -- VALIDATE_ARGS...
#   scripts/slurm-validate.sh -- office --trials 2 --time 1 --width 320 --height 256 --spp 1
#
# Debian's slurm-wlm and munge, configured in a temporary folder: munged on its own socket and key,
# slurmctld and slurmd on free ports, no accounting, no cgroups; nothing under /etc is touched and
# every daemon started here is stopped on exit. Needs root (slurmd runs jobs as their user). The
# same job on a real cluster: docs/validation.md, "Running a large sweep on a cluster".
set -euo pipefail

MFCALIB="$(cd "$(dirname "$0")/.." && pwd)/build/tools/mfcalib"
SHARDS=3
KEEP=0
WORK=""
while [ $# -gt 0 ]; do
  case "$1" in
    --mfcalib) MFCALIB="$2"; shift 2 ;;
    --shards) SHARDS="$2"; shift 2 ;;
    --keep) KEEP=1; shift ;;
    --work) WORK="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "slurm-validate.sh: unknown option $1 (validate's arguments go after --)" >&2; exit 2 ;;
  esac
done
[ $# -gt 0 ] || { echo "slurm-validate.sh: give validate's arguments after --" >&2; exit 2; }
VALIDATE_ARGS=("$@")

say() { echo "slurm-validate: $*"; }
die() { echo "slurm-validate: error: $*" >&2; exit 1; }

for c in munged slurmctld slurmd sbatch squeue scontrol sinfo python3; do
  command -v "$c" >/dev/null || die "$c not found (Debian: apt-get install slurm-wlm munge)"
done
[ -x "$MFCALIB" ] || die "$MFCALIB is not built"
if [ "$(id -u)" -ne 0 ]; then
  # slurmd starts jobs as their user, which takes root; CI machines give it through sudo.
  if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
    exec sudo -n -E bash "$0" --mfcalib "$MFCALIB" --shards "$SHARDS" ${WORK:+--work "$WORK"} \
      $([ "$KEEP" -eq 1 ] && echo --keep) -- "${VALIDATE_ARGS[@]}"
  fi
  die "slurmd must run as root to start jobs: run this as root (or with passwordless sudo)"
fi

[ -n "$WORK" ] || WORK=$(mktemp -d /tmp/mfcalib-slurm.XXXXXX)
mkdir -p "$WORK"
chmod 700 "$WORK"
PIDS=()
cleanup() {
  local rc=$?
  # Stop only the daemons this script started, by their pid files, newest first.
  for name in slurmd slurmctld munged; do
    local pf="$WORK/run/$name.pid"
    if [ -s "$pf" ]; then
      local pid
      pid=$(cat "$pf")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
  done
  if [ $rc -ne 0 ]; then
    for log in "$WORK"/run/*.log "$WORK"/logs/*.out; do
      [ -f "$log" ] && { echo "---- $log (last lines)"; tail -n 15 "$log"; }
    done
  fi
  if [ "$KEEP" -eq 0 ] && [ $rc -eq 0 ]; then rm -rf "$WORK"; else echo "slurm-validate: files kept in $WORK"; fi
  exit $rc
}
trap cleanup EXIT
mkdir -p "$WORK/run" "$WORK/munge" "$WORK/state" "$WORK/spool" "$WORK/logs" "$WORK/shards"
chmod 700 "$WORK/run" "$WORK/munge"

# 1. munge: its own key and socket.
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$WORK/munge/munge.key"
SOCKET="$WORK/munge/munge.socket"
munged --force --key-file="$WORK/munge/munge.key" --socket="$SOCKET" --pid-file="$WORK/run/munged.pid" \
  --log-file="$WORK/run/munged.log" --seed-file="$WORK/munge/munged.seed"
for _ in $(seq 50); do [ -S "$SOCKET" ] && break; sleep 0.1; done
[ -S "$SOCKET" ] || die "munged did not start (see $WORK/run/munged.log)"

# 2. Slurm: one node (this machine), one partition, free ports.
read -r CTLD_PORT SLURMD_PORT < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
NODE=$(hostname -s)
CPUS=$(nproc)
export SLURM_CONF="$WORK/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=mfcalib-ci
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/run/slurmctld.pid
SlurmdPidFile=$WORK/run/slurmd.pid
SlurmctldLogFile=$WORK/run/slurmctld.log
SlurmdLogFile=$WORK/run/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
DependencyParameters=kill_invalid_depend
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=ci Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -i
slurmd
for _ in $(seq 100); do
  state=$(sinfo -h -N -o %T 2>/dev/null | head -1 || true)
  [ "$state" = "idle" ] && break
  sleep 0.2
done
[ "$state" = "idle" ] || die "the Slurm node did not come up (state '${state:-none}')"
say "single-node Slurm up on $NODE ($CPUS CPUs, ports $CTLD_PORT/$SLURMD_PORT, in $WORK)"

# 3. The single-process run; it also simulates the captures into the cache the shards share (so
#    that no two shards simulate the same capture at once: the cache is not locked).
T0=$(date +%s)
"$MFCALIB" -q validate "${VALIDATE_ARGS[@]}" --cache "$WORK/cache" -o "$WORK/single" > "$WORK/logs/single.out"
T1=$(date +%s)
say "single run: $(tail -1 "$WORK/logs/single.out") ($((T1 - T0)) s)"

# 4. The job array (one task per shard) and the merge, which runs only when every shard succeeded.
ARGS_QUOTED=$(printf ' %q' "${VALIDATE_ARGS[@]}")
cat > "$WORK/shard.sbatch" <<JOB
#!/bin/bash
#SBATCH --job-name=mfcalib-validate
#SBATCH --cpus-per-task=1
#SBATCH --output=$WORK/logs/shard-%a.out
exec $(printf %q "$MFCALIB") -q validate$ARGS_QUOTED --jobs 1 --cache $(printf %q "$WORK/cache") \
  --shard \${SLURM_ARRAY_TASK_ID}/$SHARDS -o $(printf %q "$WORK/shards")/shard-\${SLURM_ARRAY_TASK_ID}
JOB
cat > "$WORK/merge.sbatch" <<JOB
#!/bin/bash
#SBATCH --job-name=mfcalib-merge
#SBATCH --output=$WORK/logs/merge.out
exec $(printf %q "$MFCALIB") -q merge -o $(printf %q "$WORK/merged") $(printf %q "$WORK/shards")/shard-*
JOB
ARRAY=$(sbatch --parsable --array=0-$((SHARDS - 1)) "$WORK/shard.sbatch")
MERGE=$(sbatch --parsable --dependency=afterok:"$ARRAY" "$WORK/merge.sbatch")
say "submitted job array $ARRAY ($SHARDS shards) and merge job $MERGE (afterok:$ARRAY)"
deadline=$(( $(date +%s) + 3600 ))
while squeue -h -j "$ARRAY,$MERGE" 2>/dev/null | grep -q .; do
  [ "$(date +%s)" -lt "$deadline" ] || die "the jobs did not finish within an hour"
  sleep 1
done
merge_state=$(scontrol show job "$MERGE" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1)
[ "$merge_state" = "COMPLETED" ] || die "merge job $MERGE ended $merge_state (a shard failed? see $WORK/logs)"
T2=$(date +%s)
say "array and merge done ($((T2 - T1)) s): $(tail -1 "$WORK/logs/merge.out")"

# 5. The merged report against the single run: every file, byte for byte, except the trials' own
#    run times (time_s in trials.csv / trials.jsonl) and the command line report.md quotes.
python3 - "$WORK/single" "$WORK/merged" <<'PY'
import csv, io, json, os, re, sys

single, merged = sys.argv[1], sys.argv[2]

def files(root):
    out = set()
    for d, dirs, names in os.walk(root):
        dirs[:] = [x for x in dirs if x != "captures"]
        out |= {os.path.relpath(os.path.join(d, n), root) for n in names}
    return out

def normal(name, data):
    if name == "trials.jsonl":
        rows = [json.loads(l) for l in data.decode().splitlines()]
        for r in rows:
            r.pop("time_s", None)
        return json.dumps(rows, sort_keys=True).encode()
    if name == "trials.csv":
        rows = list(csv.reader(io.StringIO(data.decode())))
        k = rows[0].index("time_s")
        return json.dumps([r[:k] + r[k + 1:] for r in rows]).encode()
    if name == "report.md":
        return re.sub(rb"Command:\n\n```\n.*?\n```\n", b"", data, count=1, flags=re.S)
    return data

a, b = files(single), files(merged)
if a != b:
    sys.exit("slurm-validate: error: the merged report's files differ: only single %s, only merged %s"
             % (sorted(a - b), sorted(b - a)))
for name in sorted(a):
    x = normal(name, open(os.path.join(single, name), "rb").read())
    y = normal(name, open(os.path.join(merged, name), "rb").read())
    if x != y:
        sys.exit("slurm-validate: error: %s differs between the single run and the merged shards" % name)
print("slurm-validate: the merged report equals the single run: %d files (%s), apart from time_s and the command line"
      % (len(a), ", ".join(sorted(a))))
PY
