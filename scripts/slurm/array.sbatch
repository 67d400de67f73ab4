#!/usr/bin/env bash
# One shard of an advpr run per SLURM array task (docs/distributed.md);
# scripts/slurm/submit.sh submits it with the merge job. By hand:
#
#   ADVPR_SHARDS=8 sbatch --export=ALL --array=1-8 scripts/slurm/array.sbatch MANIFEST [key=value ...]
#
# Task id K is shard K of ADVPR_SHARDS (N), whatever subset of 1..N is
# submitted, so `--array=3,5` recomputes exactly shards 3 and 5. Every task
# needs the manifest and data (any mount path: parts do not depend on paths,
# caches or threads) and writes its parts to the output folder; the merge
# needs all parts in one folder (a shared filesystem, or `advpr merge OUT
# FOLDER...`). A task that dies loses only the unit it was computing.
#SBATCH --job-name=advpr
#SBATCH --output=advpr-%A_%a.log
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run under sbatch --array (or set SLURM_ARRAY_TASK_ID and ADVPR_SHARDS)}"
manifest=${1:?usage: array.sbatch MANIFEST [key=value ...]}
shift
advpr=${ADVPR:-advpr}
n=${ADVPR_SHARDS:-${SLURM_ARRAY_TASK_MAX:-}}
: "${n:?set ADVPR_SHARDS=N, the number of shards (scripts/slurm/submit.sh does)}"
k=$SLURM_ARRAY_TASK_ID
if [ "$k" -lt 1 ] || [ "$k" -gt "$n" ]; then
  echo "array task $k is not a shard of $n: submit --array within 1-$n" >&2; exit 2
fi
# The task's CPUs are its threads (threads=0 would take every core of a shared node).
threads=()
[ -n "${SLURM_CPUS_PER_TASK:-}" ] && threads=("threads=$SLURM_CPUS_PER_TASK")
exec "$advpr" run "$manifest" "$@" "${threads[@]}" --shard "$k/$n"
