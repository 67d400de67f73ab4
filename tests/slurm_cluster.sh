#!/usr/bin/env bash
# The SLURM workflow on a real cluster (issue 24): a one-node cluster on this
# machine (munged, slurmctld and slurmd from Debian's slurm-wlm, localhost
# only, its own ports, config and state in a temporary folder), the project's
# scripts/slurm/submit.sh for the default experiment as an array of 3 tasks,
# task 2 cancelled; the merge job (afterany) fails naming shard 2 and prints
# the resubmission command; that command, run as printed, completes the run,
# byte-identical to one process. Stops every daemon it started.
# Skips (77) without slurm-wlm/munge or without root (slurmd runs jobs as their users).
# Usage: slurm_cluster.sh ADVPR SRC
set -euo pipefail
advpr=$(realpath "$1"); src=$(cd "$2" && pwd)
for tool in munged slurmctld slurmd sbatch scontrol scancel squeue; do
  command -v "$tool" >/dev/null || { echo "skip: $tool not installed (apt-get install slurm-wlm munge)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "skip: a one-node SLURM cluster needs root here (slurmd runs jobs as their users)"; exit 77; }
work=$(mktemp -d /tmp/advpr-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  sleep 0.5
  for pid in "${pids[@]}"; do kill -9 "$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$work"/*.log "$work"/run/*.log; do [ -f "$f" ] && { echo "== $f"; tail -20 "$f"; }; done; exit 1; }
# The machine cannot host a cluster (daemons refuse to start, the node never
# comes up): a skip that says why, not a failure of advpr.
no_cluster() { echo "skip: no one-node SLURM cluster here: $*"; tail -5 "$work/slurmctld.log" "$work/slurmd.log" 2>/dev/null; exit 77; }

# munge: its own key and socket.
mkdir -p "$work/munge"; chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 2>/dev/null; chmod 400 "$work/munge/munge.key"
munged --key-file="$work/munge/munge.key" --socket="$work/munge/socket" --pid-file="$work/munge/pid" \
  --log-file="$work/munge.log" --seed-file="$work/munge/seed" -f 2>>"$work/munge.log" \
  || { echo "skip: munged does not start here ($(tail -1 "$work/munge.log"))"; exit 77; }
pids+=("$(cat "$work/munge/pid")")

# slurm: one node, this machine's CPUs and memory, ports away from a real cluster's.
cpus=$(nproc); memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
host=$(hostname -s)
mkdir -p "$work/state" "$work/spool" "$work/run"
cat >"$work/slurm.conf" <<CONF
ClusterName=advpr-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=300
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -i 2>>"$work/slurmctld.log" || no_cluster "slurmctld did not start"
for _ in $(seq 1 50); do [ -s "$work/slurmctld.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/slurmctld.pid")")
slurmd -N "$host" 2>>"$work/slurmd.log" || no_cluster "slurmd did not start"
for _ in $(seq 1 50); do [ -s "$work/slurmd.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/slurmd.pid")")
for _ in $(seq 1 100); do
  sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)' && break
  sleep 0.2
done
sinfo -h -o %t | grep -qE '^(idle|mix|alloc)' || no_cluster "the node did not come up: $(sinfo 2>&1)"
echo "cluster up: $(sinfo -h -o '%P %D %t %c')"

wait_for() {  # JOB...: until none of them is pending or running
  for _ in $(seq 1 600); do
    [ -z "$(squeue -h -j "$(IFS=,; echo "$*")" 2>/dev/null)" ] && return 0
    sleep 0.5
  done
  fail "jobs $* did not finish"
}

"$advpr" generate-route "$work/route" frames=80 >/dev/null
export ADVPR_ROUTE="$work/route" ADVPR="$advpr"
manifest="$src/experiments/default.yaml"
args=(trials=12 report=false "cache_dir=$work/cache")
"$advpr" run "$manifest" "${args[@]}" "output=$work/single" >/dev/null 2>&1

# 3 tasks, held so that task 2 is cancelled before it can run.
cd "$work/run"
out=$("$src/scripts/slurm/submit.sh" --hold --cpus-per-task=1 -- 3 "$manifest" "$work/out" "${args[@]}")
echo "$out"
array=$(sed -n 's/^array job \([0-9]*\).*/\1/p' <<<"$out"); merge=$(sed -n 's/.*merge job \([0-9]*\).*/\1/p' <<<"$out")
[ -n "$array" ] && [ -n "$merge" ] || fail "submit.sh printed no job ids"
# No --time given: the plan's estimate (3x the largest shard, at least 10 minutes).
limit=$(squeue -h -j "$array" -o %l | head -1)
[ "$limit" = "10:00" ] || fail "the array's time limit is '$limit', not the plan's 10:00"
scancel "${array}_2"
scontrol release "${array}_1" "${array}_3" "$merge"
wait_for "$array" "$merge"
log="$work/run/advpr-merge-$merge.log"
[ -f "$log" ] || fail "no merge log $log"
grep -q "^missing shards: 2 (of 3)" "$log" || fail "the merge job does not name shard 2"
resubmit=$(sed -n 's/^  \(ADVPR_TASKS=2 .*\)/\1/p' "$log")
[ -n "$resubmit" ] || fail "the merge job printed no resubmission command"
echo "merge job: shard 2 missing; resubmitting as printed: $resubmit"
out=$(eval "$resubmit")
array=$(sed -n 's/^array job \([0-9]*\).*/\1/p' <<<"$out"); merge=$(sed -n 's/.*merge job \([0-9]*\).*/\1/p' <<<"$out")
scontrol release "${array}_2" "$merge" 2>/dev/null || scontrol release "$array" "$merge"
wait_for "$array" "$merge"
test -s "$work/out/record.json" || fail "the resubmitted shard and merge left no results"
python3 "$src/tests/distributed_compare.py" --across-setups "$work/single" "$work/out" || fail "SLURM results differ from one process"
echo "slurm cluster: 3 tasks, one cancelled and resubmitted as printed: identical to one process"
