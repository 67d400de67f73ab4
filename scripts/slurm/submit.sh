#!/usr/bin/env bash
# Submits an advpr run as a SLURM array of N shards plus a merge job that runs
# whatever happened to the array (afterany) -- docs/distributed.md:
#
#   scripts/slurm/submit.sh [SBATCH_OPTION ...] -- N MANIFEST OUTPUT [key=value ...]
#   scripts/slurm/submit.sh N MANIFEST OUTPUT [key=value ...]      (no sbatch options)
#
# Options before `--` go to both sbatch calls (--account, --partition,
# --cpus-per-task, --time, --mem ...): nothing is hardcoded. Without --time
# the limit is three times the plan's estimate for the largest shard (`advpr
# plan ... --shards N`, at least 10 minutes); what else you leave out is your
# site's default. Arguments after it go to advpr; OUTPUT replaces the
# manifest's output folder. With --cpus-per-task each task runs that many threads.
#
# ADVPR_TASKS=2,4 submits only those array tasks (a partial resubmission: the
# shard is always the task id of a fixed N, so any subset can be rerun); the
# merge job prints this command, filled in, when shards are missing.
set -euo pipefail
usage="usage: submit.sh [SBATCH_OPTION ...] -- N MANIFEST OUTPUT [key=value ...]"
sbatch_options=()
if [[ " $* " == *" -- "* ]]; then
  while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do sbatch_options+=("$1"); shift; done
  shift
fi
n=${1:?$usage}; manifest=${2:?$usage}; output=${3:?$usage}
shift 3
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: N must be a positive number of shards, got '$n'" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
# Absolute paths: a node without the same home or working directory finds them.
advpr=$(command -v "${ADVPR:-advpr}" || true)
[ -n "$advpr" ] || { echo "submit.sh: advpr not found (put it on PATH or set ADVPR=/path/to/advpr)" >&2; exit 2; }
advpr=$(realpath "$advpr")
manifest=$(realpath "$manifest")
case "$output" in /*) ;; *) output="$PWD/$output" ;; esac
tasks=${ADVPR_TASKS:-1-$n}
# No --time given: the plan's estimate for the largest shard, three times over
# (advpr plan; at least 10 minutes). Planning also checks the manifest, its
# plugins and data before anything is queued.
if ! printf '%s\n' "${sbatch_options[@]}" | grep -qE '^(--time(=|$)|-t)'; then
  limit=$("$advpr" plan "$manifest" output="$output" "$@" --shards "$n" | sed -n 's/^slurm_time=//p')
  [ -n "$limit" ] || { echo "submit.sh: advpr plan gave no time estimate" >&2; exit 2; }
  sbatch_options+=("--time=$limit")
fi
# What the merge job prints for a resubmission: this very command, with the missing tasks.
resubmit=$(printf '%q ' "$here/submit.sh" "${sbatch_options[@]}" -- "$n" "$manifest" "$output" "$@")
export ADVPR="$advpr" ADVPR_SHARDS="$n" ADVPR_RESUBMIT="$resubmit"
array=$(sbatch --parsable --export=ALL "${sbatch_options[@]}" --array="$tasks" "$here/array.sbatch" "$manifest" \
  output="$output" "$@")
merge=$(sbatch --parsable --export=ALL "${sbatch_options[@]}" --dependency=afterany:"${array%%;*}" \
  "$here/merge.sbatch" "$output")
echo "array job $array (tasks $tasks of $n shards), merge job $merge, results in $output"
