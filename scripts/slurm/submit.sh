#!/usr/bin/env bash
# Submits an advpr run as a SLURM array of N shards plus a dependent merge job:
#   scripts/slurm/submit.sh N MANIFEST OUTPUT [key=value ...]
# OUTPUT (on the shared filesystem) replaces the manifest's output folder.
set -euo pipefail
usage="usage: submit.sh N MANIFEST OUTPUT [key=value ...]"
n=${1:?$usage}
manifest=${2:?$usage}
output=${3:?$usage}
shift 3
here=$(cd "$(dirname "$0")" && pwd)
array=$(sbatch --parsable --array=1-"$n" "$here/array.sbatch" "$manifest" output="$output" "$@")
merge=$(sbatch --parsable --dependency=afterok:"${array%%;*}" "$here/merge.sbatch" "$output")
echo "array job $array ($n shards), merge job $merge, results in $output"
