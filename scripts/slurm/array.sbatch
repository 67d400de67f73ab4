#!/usr/bin/env bash
# One shard of an advpr run per SLURM array task (docs/distributed.md).
#
#   sbatch --array=1-8 scripts/slurm/array.sbatch experiments/table2-nordland.yaml [key=value ...]
#   sbatch --dependency=afterok:<array job id> scripts/slurm/merge.sbatch <output folder>
# (scripts/slurm/submit.sh does both.) Every task needs the same view of the
# manifest, the data, the feature cache and the output folder: a shared
# filesystem. A task that dies loses only its own unfinished work unit;
# resubmitting the array (or one task: --array=3) resumes from the parts on disk.
#SBATCH --job-name=advpr
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --output=advpr-%A_%a.log
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run under sbatch --array (or set SLURM_ARRAY_TASK_ID/MIN/COUNT)}"
: "${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT is not set}"
manifest=${1:?usage: array.sbatch MANIFEST [key=value ...]}
shift
advpr=${ADVPR:-advpr}
# Array ids may start anywhere (--array=0-7 or 1-8): the shard is the task's position.
k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-1} + 1))
# The task's CPUs are its threads (threads=0 would take every core of a shared node).
threads=()
[ -n "${SLURM_CPUS_PER_TASK:-}" ] && threads=("threads=$SLURM_CPUS_PER_TASK")
exec "$advpr" run "$manifest" "$@" "${threads[@]}" --shard "$k/$SLURM_ARRAY_TASK_COUNT"
